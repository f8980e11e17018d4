# tests/core/contract: every core class against the failure contract table of
# core/include/momenta/faults.h (bad parameters, bad dt_s argument, NaN input), on planar2r.
momenta_add_cpputest(test_core_contract
  SOURCES test_contract.cpp
  LIBS momenta_core momenta_robot_planar2r
  LABELS core)
target_compile_options(test_core_contract PRIVATE -Wconversion -Wshadow)
