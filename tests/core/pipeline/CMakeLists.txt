# tests/core/pipeline: CollisionPipeline against the same stages wired by hand (bit for bit),
# default_params against the seed's rule, bad parameters and inputs.
momenta_add_cpputest(test_core_pipeline
  SOURCES test_collision_pipeline.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r
  LABELS core)
target_compile_options(test_core_pipeline PRIVATE -Wconversion -Wshadow)
# Bit-for-bit between two code paths needs the same rounding in both: no fused multiply-add
# contraction (GCC's default on aarch64 fuses a*b+c where it sees it, differently in the
# precomputed and the per-cycle path), as the firmware comparison builds do.
target_compile_options(test_core_pipeline PRIVATE -ffp-contract=off)
