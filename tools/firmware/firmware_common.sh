# Sourced by run_firmware.sh and run_firmware_dual.sh: the messages and the checks both
# runners make the same way, written once.

log() { printf '\033[1m[firmware]\033[0m %s\n' "$*" >&2; }
die() { printf '[firmware] error: %s\n' "$*" >&2; exit 2; }

# The runner's timeout_s, build_host and host_build (its option variables): a whole number of
# seconds, and an existing host tree (created when this run builds it), made absolute because
# the cross tree reads the generated inputs from the host tree.
check_timeout_and_host_build() {
  [[ "$timeout_s" =~ ^[0-9]+$ ]] || die "--timeout: not a number of seconds: '$timeout_s'"
  if ((build_host)); then mkdir -p "$host_build"; fi
  [[ -d "$host_build" ]] || die "--host-build $host_build: no such directory"
  host_build="$(cd "$host_build" && pwd)"
}

# QEMU and the Arm cross toolchain, each named with the Debian package that has it.
require_cross_tools() {
  local tool
  for tool in qemu-system-arm:qemu-system-arm arm-none-eabi-g++:gcc-arm-none-eabi \
              arm-none-eabi-size:binutils-arm-none-eabi arm-none-eabi-nm:binutils-arm-none-eabi; do
    command -v "${tool%%:*}" >/dev/null || die "${tool%%:*} not found (Debian package: ${tool#*:})"
  done
}
