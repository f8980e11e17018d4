#!/usr/bin/env bash
# Boot the Momenta test VM once and run a test driver inside it (tools/vm/README.md).
#
#   tools/vm/run.sh --image DIR [--timeout S] [--smp N] [--log FILE] -- FILES...
#
# FILES (static binaries, scripts) are packed into /tests of a second cpio appended to the
# base image from build_image.sh; one of them must be named run.sh: the guest's /init runs
# `sh /tests/run.sh` in /tests with vcan0 (CAN FD, MTU 72) and vcan1 (classic, MTU 16) up,
# then prints `MOMENTA-VM-EXIT <code>` and powers off. The console streams to stdout and to
# the log file (default: a new file under ${TMPDIR:-/tmp}, named at the end).
#
# Exit code: the driver's code from the marker line when the VM printed one (0 = passed;
# 120 = the VM's own setup failed, 127 = no run.sh, see guest_init.sh). Harness failures,
# each with a message on stderr:
#   2  usage error, a FILE is missing, or no run.sh among FILES
#   3  a host package is missing (named in the message)
#   4  the VM ended without a MOMENTA-VM-EXIT line (kernel panic, QEMU error, ...)
#   5  timeout: the VM did not power off within S seconds
set -uo pipefail

die() { printf 'run.sh: error: %s\n' "$1" >&2; exit "${2:-2}"; }  # die MESSAGE [CODE]
log() { printf 'run.sh: %s\n' "$*" >&2; }
usage="usage: tools/vm/run.sh --image DIR [--timeout S] [--smp N] [--log FILE] -- FILES..."

image="" timeout_s=120 smp=1 logfile=""
while (($#)); do
  case "$1" in
    --image) (($# >= 2)) || die "--image needs a directory; $usage"; image="$2"; shift 2 ;;
    --timeout) (($# >= 2)) || die "--timeout needs seconds; $usage"; timeout_s="$2"; shift 2 ;;
    --smp) (($# >= 2)) || die "--smp needs a CPU count; $usage"; smp="$2"; shift 2 ;;
    --log) (($# >= 2)) || die "--log needs a file; $usage"; logfile="$2"; shift 2 ;;
    --) shift; break ;;
    *) die "unknown argument '$1'; $usage" ;;
  esac
done
files=("$@")
[[ -n "$image" ]] || die "--image is required; $usage"
[[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || die "--timeout '$timeout_s' is not a positive whole number of seconds"
[[ "$smp" =~ ^[1-9][0-9]?$ && "$smp" -le 16 ]] || die "--smp '$smp' is not a CPU count 1..16"
for f in "${image:?}/vmlinuz" "$image/initrd.cpio" "$image/image.stamp"; do
  [[ -f "$f" ]] || die "$f is missing: build the image first (tools/vm/build_image.sh $image)"
done
((${#files[@]})) || die "no FILES given (at least a run.sh driver); $usage"

missing=()
for tool in qemu-system-x86_64:qemu-system-x86 cpio:cpio timeout:coreutils; do
  command -v "${tool%%:*}" >/dev/null || missing+=("${tool#*:} (for ${tool%%:*})")
done
((${#missing[@]} == 0)) || die "missing host tools; install the Debian packages: ${missing[*]}" 3

# The guest sees each file as /tests/<basename>: two files of one name would overwrite.
declare -A seen
have_driver=0
for f in "${files[@]}"; do
  [[ -f "$f" ]] || die "FILE '$f' does not exist or is not a regular file"
  name="$(basename "$f")"
  [[ -z "${seen[$name]:-}" ]] || die "two FILES are named '$name' (${seen[$name]} and $f): /tests is flat"
  seen[$name]="$f"
  [[ "$name" == run.sh ]] && have_driver=1
done
((have_driver)) || die "no FILE is named run.sh: the guest runs /tests/run.sh as the test driver"

work="$(mktemp -d "${TMPDIR:-/tmp}/momenta-vm.XXXXXX")" || die "cannot create a work folder"
trap 'rm -rf "$work"' EXIT
if [[ -z "$logfile" ]]; then
  logfile="$(mktemp "${TMPDIR:-/tmp}/momenta-vm-console.XXXXXX.log")" || die "cannot create a log file"
fi
: >"$logfile" || die "cannot write the log file $logfile"

mkdir -p "$work/root/tests"
for f in "${files[@]}"; do
  cp -L "$f" "$work/root/tests/" || die "cannot copy $f"
done
chmod 0755 "$work/root/tests/run.sh"
# The kernel accepts concatenated cpio archives: base image first, then /tests on top.
(cd "$work/root" && find . -mindepth 1 -print0 | LC_ALL=C sort -z |
   cpio --null --create --format=newc --owner=0:0 --quiet) >"$work/tests.cpio" ||
  die "cpio failed packing the FILES"
cat "$image/initrd.cpio" "$work/tests.cpio" >"$work/initrd" || die "cannot write the initrd"

log "booting $(sed -n 's/^package \(linux-image-[^ ]*\) .*/\1/p' "$image/image.stamp") with ${#files[@]} file(s), smp $smp, timeout ${timeout_s}s"
start_s="$(date +%s.%N)"
# stdin from /dev/null: the serial console must not take the caller's terminal (raw mode).
timeout -k 5 "$timeout_s" qemu-system-x86_64 -accel tcg -cpu max -m 512M -smp "$smp" \
  -nographic -nodefaults -serial stdio -no-reboot \
  -kernel "$image/vmlinuz" -initrd "$work/initrd" \
  -append "console=ttyS0 quiet panic=-1 rdinit=/init" </dev/null 2>&1 | tee "$logfile"
statuses=("${PIPESTATUS[@]}")
qemu_rc="${statuses[0]}"
elapsed="$(awk -v a="$start_s" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')"

if ((qemu_rc == 124 || qemu_rc == 137)); then
  log "console log: $logfile"
  die "timeout: the VM did not power off within ${timeout_s}s (last console lines above)" 5
fi
# The marker is written by guest_init.sh at the start of a line; the console adds \r.
marker="$(tr -d '\r' <"$logfile" | sed -n -E 's/^MOMENTA-VM-EXIT ([0-9]+)$/\1/p' | tail -1)"
if [[ -z "$marker" ]]; then
  log "console log: $logfile"
  die "the VM ended (QEMU exit $qemu_rc) after ${elapsed}s without a MOMENTA-VM-EXIT line" 4
fi
if grep -q '^momenta-vm: init: FAILED' <(tr -d '\r' <"$logfile"); then
  log "the VM's own setup failed (see 'momenta-vm: init: FAILED' above)"
fi
log "VM exit code $marker after ${elapsed}s wall (boot + tests + power-off); console log: $logfile"
exit "$marker"
