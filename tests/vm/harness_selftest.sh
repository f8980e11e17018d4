#!/usr/bin/env bash
# tools/vm/run.sh must never turn a broken VM into a pass. Checks its exit code (and the
# message it prints) for: usage errors, a FILE that does not exist, no run.sh driver,
# the driver's own code passed out through the marker, a VM that powers off without the
# marker, and a driver that hangs (timeout).
#
#   tests/vm/harness_selftest.sh RUN_SH IMAGE_DIR WORK_DIR
set -uo pipefail
(($# == 3)) || { echo "usage: harness_selftest.sh RUN_SH IMAGE_DIR WORK_DIR" >&2; exit 2; }
run_sh="$1" image="$2" work="$3"
rm -rf "$work" && mkdir -p "$work/exit7" "$work/nomarker" "$work/hang" "$work/notadriver" ||
  { echo "cannot create $work" >&2; exit 2; }
failures=0

# expect NAME CODE PATTERN -- ARGS...: run.sh ARGS must exit CODE and print PATTERN (ERE).
expect() {
  local name="$1" code="$2" pattern="$3"
  shift 4
  local out="$work/$name.out" rc
  "$run_sh" "$@" >"$out" 2>&1
  rc=$?
  if ((rc != code)); then
    echo "FAIL $name: exit $rc, expected $code"; sed 's/^/    /' "$out" | tail -15
    failures=$((failures + 1))
  elif ! tr -d '\r' <"$out" | grep -q -E -e "$pattern"; then
    echo "FAIL $name: exit $rc as expected, but no line matches /$pattern/"
    sed 's/^/    /' "$out" | tail -15
    failures=$((failures + 1))
  else
    echo "ok   $name: exit $rc, $(tr -d '\r' <"$out" | grep -E -e "$pattern" | tail -1)"
  fi
}

echo 'exit 7' >"$work/exit7/run.sh"
# The driver cuts the power itself: the VM ends cleanly, but init never prints the marker.
echo 'poweroff -f' >"$work/nomarker/run.sh"
echo 'sleep 1000' >"$work/hang/run.sh"
echo 'exit 0' >"$work/notadriver/driver.sh"

expect no_image 2 "--image is required" -- -- "$work/exit7/run.sh"
expect bad_timeout 2 "is not a positive whole number" -- --image "$image" --timeout 0s -- "$work/exit7/run.sh"
expect missing_file 2 "does not exist" -- --image "$image" -- "$work/exit7/run.sh" "$work/no_such_file"
expect no_driver 2 "no FILE is named run.sh" -- --image "$image" -- "$work/notadriver/driver.sh"
expect duplicate_name 2 "two FILES are named 'run.sh'" -- --image "$image" -- "$work/exit7/run.sh" "$work/hang/run.sh"
expect driver_code 7 "^MOMENTA-VM-EXIT 7$" -- --image "$image" -- "$work/exit7/run.sh"
expect no_marker 4 "without a MOMENTA-VM-EXIT line" -- --image "$image" -- "$work/nomarker/run.sh"
expect timeout 5 "timeout: the VM did not power off within 8s" -- --image "$image" --timeout 8 -- "$work/hang/run.sh"

if ((failures)); then
  echo "harness self-test: $failures check(s) FAILED"
  exit 1
fi
echo "harness self-test: all checks passed"
