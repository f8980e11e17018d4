# aarch64 Linux boards (Raspberry Pi 4/5, i.MX 8, Jetson): generated models in double.
# Preset: cmake --preset aarch64 (MOMENTA_TARGET_ONLY: core/ + robots + target_check, and
# MOMENTA_CROSS_UNIT_TESTS: the tests/core CppUTest suites, run by ctest under qemu-aarch64).
# Debian 12: crossbuild-essential-arm64; qemu-user runs the binaries on an x86-64 host
# (no binfmt set up here, hence the explicit emulator; ctest uses it for add_test());
# libcpputest-dev:arm64 (dpkg --add-architecture arm64) for the unit tests.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(MOMENTA_TARGET_NAME aarch64)
set(MOMENTA_TARGET_SCALAR double)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_CROSSCOMPILING_EMULATOR "qemu-aarch64;-L;/usr/aarch64-linux-gnu")

# Libraries: the cross toolchain's own prefix, and Debian's multiarch folders of arm64
# packages (/usr/lib/aarch64-linux-gnu, e.g. libcpputest-dev:arm64), which the "/" root
# reaches; CMAKE_LIBRARY_ARCHITECTURE (aarch64-linux-gnu, from the compiler) keeps the
# x86-64 folders out of the search.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
# pkg-config: only arm64 .pc files (and architecture-independent ones), never the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Eigen (header-only) is found in the host prefix.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
