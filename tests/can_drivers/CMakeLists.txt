# tests/can_drivers: the ONE CanPort contract suite (can_port_contract.h) run against every
# backend, plus what only one backend can show (fake: scripted bus faults; loopback: N ports
# and threads; SocketCAN: real kernel). See README.md.
momenta_add_cpputest(can_contract_host SOURCES test_contract_host.cpp
                     LIBS momenta_can_fake momenta_can_loopback LABELS can_drivers)
momenta_add_cpputest(can_fake_port SOURCES test_fake_can_port.cpp test_can_hal.cpp
                     LIBS momenta_can_fake LABELS can_drivers)
find_package(Threads REQUIRED)
momenta_add_cpputest(can_loopback_bus SOURCES test_loopback_can_bus.cpp
                     LIBS momenta_can_loopback Threads::Threads LABELS can_drivers)

if(TARGET momenta_can_socketcan)
  momenta_add_cpputest(can_socketcan_open_failure SOURCES test_socketcan_open_failure.cpp
                       LIBS momenta_can_socketcan LABELS can_drivers)
  momenta_add_cpputest(can_socketcan_frames SOURCES test_socketcan_frames.cpp
                       LIBS momenta_can_socketcan LABELS can_drivers)
  # The SocketCAN contract has its own main (interface from argv/env, explicit skip), so
  # it does not use momenta_add_cpputest. The -static variant runs inside the QEMU VM
  # (tools/vm): Debian's libcpputest-dev ships only static archives (libCppUTest.a,
  # libCppUTestExt.a); glibc links statically for sockets and if_nametoindex (no NSS
  # involved). CppUTest's archive defines operator new/delete itself, so it must come
  # before libstdc++.a: the pkg-config line puts -lstdc++ first, which a -static link
  # turns into duplicate definitions; the archives are named directly instead.
  find_library(MOMENTA_CPPUTEST_ARCHIVE NAMES libCppUTest.a HINTS ${CPPUTEST_LIBRARY_DIRS})
  find_library(MOMENTA_CPPUTEST_EXT_ARCHIVE NAMES libCppUTestExt.a HINTS ${CPPUTEST_LIBRARY_DIRS})
  foreach(variant "" "-static")
    set(exe momenta-can-contract-socketcan${variant})
    add_executable(${exe} socketcan_contract.cpp)
    target_compile_options(${exe} PRIVATE -Wall -Wextra -Werror)
    target_include_directories(${exe} PRIVATE ${CPPUTEST_INCLUDE_DIRS})
    if(variant STREQUAL "-static")
      target_link_libraries(${exe} PRIVATE momenta_can_socketcan ${MOMENTA_CPPUTEST_EXT_ARCHIVE}
                            ${MOMENTA_CPPUTEST_ARCHIVE})
      target_link_options(${exe} PRIVATE -static)
    else()
      target_link_libraries(${exe} PRIVATE momenta_can_socketcan PkgConfig::CPPUTEST)
    endif()
    add_test(NAME can_contract_socketcan${variant} COMMAND ${exe} -c)
    # 77 = "skipped: no AF_CAN / no interface": shown as Skipped, never as Passed.
    set_tests_properties(can_contract_socketcan${variant} PROPERTIES
                         SKIP_RETURN_CODE 77 LABELS can_drivers)
  endforeach()
endif()
