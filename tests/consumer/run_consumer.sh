#!/usr/bin/env bash
# CI check of the installable package (tests/consumer/README.md): installs the host build tree
# into a fresh prefix, then builds this consumer project against that prefix only
# (find_package(momenta) + momenta_add_robot) and runs its tests on the host, and builds it for
# the Cortex-M7 with the installed toolchain file.
#
#   tests/consumer/run_consumer.sh HOST_BUILD_DIR WORK_DIR [--no-cross]
#
# Exit 0 when the install, both builds and the host tests pass; 1 otherwise (the failing
# step's output is printed).
set -uo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:?host build dir}" work="${2:?work dir}" cross=1
[[ "${3:-}" == "--no-cross" ]] && cross=0
prefix="$work/prefix"
rm -rf "$work"
mkdir -p "$work"
step() {  # step NAME COMMAND...: output to WORK/NAME.log, printed on failure
  local name="$1"; shift
  if "$@" >"$work/$name.log" 2>&1; then
    echo "consumer: $name: ok"
  else
    cat "$work/$name.log"
    echo "consumer: $name: FAILED ($*)"
    exit 1
  fi
}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
step install cmake --install "$build" --prefix "$prefix"
for f in bin/momenta-codegen lib/cmake/momenta/momentaConfig.cmake lib/cmake/momenta/momentaConfigVersion.cmake \
         lib/cmake/momenta/MomentaRobot.cmake share/momenta/momenta.dbc include/momenta/trig.h \
         include/momenta/hal/can_port.h include/momenta/protocol/catalogue.h share/momenta/toolchains/cortex-m7.cmake; do
  [[ -e "$prefix/$f" ]] || { echo "consumer: install: $prefix/$f is missing"; exit 1; }
done
echo "consumer: installed prefix has the generator, headers, package files, DBC and toolchains"
# Only the prefix: no path into the source or build tree of Momenta is given to the consumer.
step host-configure cmake -S "$HERE" -B "$work/host" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}"
step host-build cmake --build "$work/host" -j 2
step host-test ctest --test-dir "$work/host" --output-on-failure
grep -h "consumer checks" "$work/host-test.log" || true
if ((cross)); then
  step cortex-m7-configure cmake -S "$HERE" -B "$work/cortex-m7" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$prefix/share/momenta/toolchains/cortex-m7.cmake" -Dmomenta_DIR="$prefix/lib/cmake/momenta" \
    "${launcher[@]}"
  step cortex-m7-build cmake --build "$work/cortex-m7" -j 2
  arm-none-eabi-size -t "$work/cortex-m7/libconsumer_checks.a" | tail -n 1 | sed 's/^/consumer: cortex-m7 object size (text data bss dec): /'
fi
echo "consumer: PASS"
