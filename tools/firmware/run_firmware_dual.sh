#!/usr/bin/env bash
# The dual-core firmware (platform/cortex_m/dual) on qemu-system-arm -M mps2-an521: builds
# core 0's image (preset cortex-m33-nofp) and core 1's (cortex-m33), runs them together four
# times and checks each run (platform/cortex_m/dual/README.md).
#
#   tools/firmware/run_firmware_dual.sh [--host-build DIR] [--cross-build DIR]
#                                       [--no-host-build] [--timeout SECONDS]
#
# 1. normal (twice: identical output): core 1's reports, printed by core 0, bit for bit vs the host float
#    reference (momenta-firmware-host-float: the same cycle source on the same inputs), no
#    watchdog trip, no lost or torn report; instructions per cycle per core (plugin
#    momenta-qemu-insn-percpu), mailbox latencies, footprint.
# 2. stall-supervisor: core 1 stops at sample 200; core 0's watchdog must trip within the
#    window the timeout allows, engage the safe stop and set fault::kWatchdog (bit 20).
# 3. stall-controller: core 0 stops before sample 200; core 1's watchdog must trip within
#    its window and assert safe torque off.
# Exit 0 when every check passes, 1 on a failed check, 2 on a usage or environment error.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
JOBS="${MOMENTA_JOBS:-$(nproc 2>/dev/null || echo 2)}"
target=cortex-m33-dual
# -icount shift=4: 16 ns of virtual time per instruction of EITHER core (round-robin TCG
# runs one vCPU at a time and the virtual clock counts them all), so a 1 ms period holds
# 62,500 instructions of the two cores together (measured need: ~22,400 on core 0 in
# software float + 9,700 on core 1, plus printing; shift 5 left 396 of 399 periods late).
ICOUNT_SHIFT=4
# sleep=off: virtual time advances only with instructions, never with host time (with the
# default sleep=on, one of a few runs interleaved the vCPUs differently: 84 instead of 80
# torn-and-retried report reads, same records), so every run is byte for byte repeatable.
# The stock board: the SSE-200 of the AN521 has no FPU on core 0 and one on core 1 (QEMU
# 7.2's sse-200: CPU0_FPU off, CPU1_FPU on), hence two images (README.md).
MACHINE=(-M mps2-an521)
# Watchdog windows (dual_shared.h: timeout 5 periods of 1 ms, stall at sample 200, checks
# once per period on core 0, continuously on core 1). Core 1's last report (199) is seen
# by core 0 at t >= 199 ms, so it cannot trip before t > 204 ms, i.e. the check of sample
# 205; it must trip by 200 + 5 + one check interval + one report delay = 207.
STALL=200 SUP_FIRST=205 SUP_LAST=207
# Core 0's last kick is at ~199 ms (after publishing sample 199); core 1 checks while it
# polls, so it trips just after 204 ms: the window is (204, 206] ms on the shared timer.
CTL_MIN_MS=204 CTL_MAX_MS=206

# log, die and the checks both runners share
source "$ROOT/tools/firmware/firmware_common.sh"

host_build="$ROOT/build/host" cross_build="" build_host=1 timeout_s=60
while (($#)); do
  case "$1" in
    --host-build) host_build="${2:-}"; shift 2 ;;
    --cross-build) cross_build="${2:-}"; shift 2 ;;
    --no-host-build) build_host=0; shift ;;
    --timeout) timeout_s="${2:-}"; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1' (try --help)" ;;
  esac
done
check_timeout_and_host_build
cross_build="${cross_build:-$host_build/firmware-$target}"
cross_build0="$cross_build-core0"
require_cross_tools

fw="$host_build/tools/firmware"
inputs="$fw/generated/momenta_firmware_inputs.h"
if ((build_host)); then
  if [[ ! -f "$host_build/build.ninja" ]]; then
    log "configuring the host build ($host_build)"
    cmake --preset host -S "$ROOT" -B "$host_build" >&2 || die "host configure failed"
  fi
  log "building the host tools (inputs, float reference, comparer, per-vCPU plugin)"
  cmake --build "$host_build" -j "$JOBS" --target momenta_firmware_inputs momenta-firmware-host-float \
    momenta-firmware-compare momenta-qemu-insn-percpu >&2 || die "host build failed"
fi
for f in "$inputs" "$fw/momenta-firmware-host-float" "$fw/momenta-firmware-compare" "$fw/libmomenta-qemu-insn-percpu.so"; do
  [[ -e "$f" ]] || die "$f is missing: build the host tree first (without --no-host-build)"
done

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# Two cross trees: core 1's image (preset cortex-m33, FPU) and core 0's (cortex-m33-nofp).
for pair in "cortex-m33:$cross_build" "cortex-m33-nofp:$cross_build0"; do
  preset="${pair%%:*}" dir="${pair#*:}"
  if [[ ! -f "$dir/build.ninja" ]] || ! grep -qx "MOMENTA_FIRMWARE_INPUTS:FILEPATH=$inputs" "$dir/CMakeCache.txt"; then
    log "$target: configuring $dir (preset $preset)"
    mkdir -p "$dir"
    cmake --preset "$preset" -S "$ROOT" -B "$dir" "${launcher[@]}" \
      -DMOMENTA_FIRMWARE_INPUTS="$inputs" >"$dir.configure.log" 2>&1 ||
      { cat "$dir.configure.log" >&2; die "$target: configure ($preset) failed"; }
  fi
  log "$target: building the image ($preset)"
  cmake --build "$dir" -j "$JOBS" --target momenta_firmware_dual_check >&2 ||
    die "$target: image build or target check failed ($preset)"
done
cmake --build "$cross_build0" -j "$JOBS" --target fault_canary exit_canary >&2 || die "$target: canary build failed"
elf0="$cross_build0/platform/cortex_m/momenta_dual_core0.elf"
elf1="$cross_build/platform/cortex_m/momenta_dual_core1.elf"
run="$cross_build/run"
mkdir -p "$run"
rm -f "$run"/*
symbol() { arm-none-eabi-nm "$1" | awk -v s="$2" '$3 == s {print "0x" $1}'; }
markers=""
for elf in "$elf0" "$elf1"; do
  begin="$(symbol "$elf" momenta_fw_cycle_begin)" end="$(symbol "$elf" momenta_fw_cycle_end)"
  [[ -n "$begin" && -n "$end" ]] || die "$elf: marker functions momenta_fw_cycle_begin/end not found"
  markers+="begin=$begin,end=$end,"
done

status=0
fail() { log "$target: FAIL: $*"; status=1; }

# Canaries (platform/cortex_m/canary) on this board: a fault reports itself and exits 106,
# main's 42 comes out as the exit status -- else the checks below would be blind.
canary() {  # canary NAME EXPECTED_STATUS [EXPECTED_OUTPUT_REGEX]
  local out="$run/$1.txt" rc
  timeout "$timeout_s" qemu-system-arm "${MACHINE[@]}" -nographic -monitor none -serial none \
    -chardev file,id=semihosting,path="$out" -semihosting-config enable=on,target=native,chardev=semihosting \
    -kernel "$cross_build0/platform/cortex_m/$1.elf" 2>"$run/$1.err"
  rc=$?
  if ((rc == $2)) && { [[ -z "${3:-}" ]] || grep -qE "$3" "$out"; }; then
    log "$target: canary $1: exit $rc as expected"
  else
    fail "canary $1 exited $rc (expected $2${3:+ and output matching '$3'}): the checks are blind"
    cat "$out" "$run/$1.err" >&2
  fi
}
canary fault_canary 106 '^FAULT UsageFault exception=0x00000006 pc='
canary exit_canary 42

run_qemu() {  # run_qemu NAME MODE [plugin]: output run/NAME.txt; sets rc
  local name="$1" mode="$2" start_ns plugin=()
  [[ "${3:-}" == plugin ]] && plugin=(-plugin "$fw/libmomenta-qemu-insn-percpu.so,${markers}out=$run/insn.txt" -d plugin)
  start_ns=$(date +%s%N)
  timeout "$timeout_s" qemu-system-arm "${MACHINE[@]}" -nographic -monitor none -serial none \
    -icount shift=$ICOUNT_SHIFT,sleep=off \
    -chardev file,id=semihosting,path="$run/$name.txt" \
    -semihosting-config enable=on,target=native,chardev=semihosting,arg="$mode" \
    "${plugin[@]}" -kernel "$elf0" -device loader,file="$elf1" 2>"$run/$name.err"
  rc=$?
  log "$target: run '$name' (mode $mode): exit $rc, $(( ($(date +%s%N) - start_ns) / 1000000 )) ms wall"
  if ((rc == 124)); then fail "run '$name' timed out after ${timeout_s} s"; fi
  if ((rc >= 100)); then grep -h -E "^(FAULT|ERROR)" "$run/$name.txt" >&2; cat "$run/$name.err" >&2; fi
  return 0
}
stats() { sort -n | awk '{v[NR] = $1} END {if (NR) printf "min %d / median %d / max %d over %d cycles", v[1], v[int((NR + 1) / 2)], v[NR], NR; else printf "none"}'; }

# ---- 1. normal run ----
run_qemu normal normal plugin
((rc == 0)) || fail "normal run: exit $rc (expected 0: every report delivered, no watchdog trip)"
grep -q '^D watchdog' "$run/normal.txt" && fail "normal run: a watchdog tripped: $(grep '^D watchdog' "$run/normal.txt")"
"$fw/momenta-firmware-host-float" >"$run/host-float.txt" || fail "host float reference exited non-zero"
grep -v '^D ' "$run/normal.txt" >"$run/normal.records.txt"
log "$target: comparing (core 1's reports via core 0 vs host float: bit for bit)"
"$fw/momenta-firmware-compare" --reference "$run/host-float.txt" --target "$run/normal.records.txt" --exact >&2 ||
  fail "reports differ from the host float reference"
read -r _ _ _ s_torn _ s_missed _ r_torn _ r_missed _ gaps _ late _ hz _ period < <(grep '^D mailbox' "$run/normal.txt")
log "$target: mailbox: samples torn-and-retried ${s_torn:-?}, missed ${s_missed:-?}; reports torn-and-retried ${r_torn:-?}, missed ${r_missed:-?}; report gaps ${gaps:-?}; late periods ${late:-?}"
[[ "${s_missed:-x}" == 0 && "${r_missed:-x}" == 0 && "${gaps:-x}" == 0 ]] || fail "messages lost between the cores"
# latency: shared-timer ticks (20 MHz) -> virtual ns -> instructions (2^shift ns each)
for dir in sample_to_core1 report_to_core0; do
  read -r _ _ _ _ mn _ md _ mx _ n < <(grep "^D latency ${dir}_ticks" "$run/normal.txt")
  if [[ -z "${mx:-}" ]]; then fail "no latency record for $dir"; continue; fi
  log "$target: mailbox latency $dir: min $mn / median $md / max $mx ticks of 50 ns over $n messages = $((mn * 50)) / $((md * 50)) / $((mx * 50)) ns virtual = $((mn * 50 >> ICOUNT_SHIFT)) / $((md * 50 >> ICOUNT_SHIFT)) / $((mx * 50 >> ICOUNT_SHIFT)) instructions of the two cores"
done
if [[ ! -s "$run/insn.txt" ]] || grep -q '^error' "$run/insn.txt"; then
  fail "no per-vCPU instruction counts from the plugin"; cat "$run/normal.err" >&2
else
  log "$target: instructions per cycle, core 0 (controller: PD + gravity in software float, publish sample): $(awk '$1 == 0 {print $3}' "$run/insn.txt" | stats)"
  log "$target: instructions per cycle, core 1 (collision pipeline step, publish report): $(awk '$1 == 1 {print $3}' "$run/insn.txt" | stats)"
  log "$target:   distinct counts core 1 (cycles x instructions): $(awk '$1 == 1 {print $3}' "$run/insn.txt" | sort -n | uniq -c | awk '{printf "%s%dx%d", (NR > 1 ? ", " : ""), $1, $2}')"
  log "$target:   whole run: core 0 $(awk '$1 == "total" && $2 == 0 {print $3}' "$run/insn.txt"), core 1 $(awk '$1 == "total" && $2 == 1 {print $3}' "$run/insn.txt") instructions (mostly polling)"
  n1=$(awk '$1 == 1' "$run/insn.txt" | wc -l)
  ((n1 == 399)) || fail "core 1 counted $n1 pipeline cycles (expected 399)"
fi
# -icount + round-robin TCG make the whole two-core run deterministic: a second run (without
# the plugin, which does not change virtual time) must print the same bytes, latencies included.
run_qemu normal-2 normal
cmp -s "$run/normal.txt" "$run/normal-2.txt" || fail "two normal runs printed different records"
read -r peak0 reserve0 < <(awk '$1 == "S" {print $2, $3}' "$run/normal.txt")
read -r _ _ _ peak1 reserve1 < <(grep '^D stack core1' "$run/normal.txt")
for pair in "0:$elf0:${peak0:-?}" "1:$elf1:${peak1:-?}"; do
  core="${pair%%:*}" rest="${pair#*:}"; elf="${rest%:*}" peak="${rest##*:}"
  read -r text data bss _ < <(arm-none-eabi-size -B -d "$elf" | awk 'NR == 2')
  stack="$(arm-none-eabi-size -A -d "$elf" | awk '$1 == ".stack" {print $2}')"
  tables="$(arm-none-eabi-nm -S -C --radix=d "$elf" | awk '/momenta_firmware_inputs::/ {s += $2} END {print s + 0}')"
  log "$target: footprint core $core image: flash $((text + data)) B (scripted inputs $tables B, code+constants $((text + data - tables)) B), static RAM $((data + bss - stack)) B + stack reserve $stack B (peak $peak B)"
done
log "$target: shared block (mailboxes, watchdogs, flags): $(grep '^D shared' "$run/normal.txt" | awk '{print $3}') B of the 64 KiB SHARED region"
for p in "${peak0:-0}:${reserve0:-0}" "${peak1:-0}:${reserve1:-0}"; do
  ((${p%%:*} > 0 && ${p%%:*} < ${p#*:})) || fail "a stack peak ($p) is not within its reserve"
done

# ---- 2. the supervisor (core 1) stalls ----
run_qemu stall-supervisor stall-supervisor
((rc == 0)) || fail "stall-supervisor: exit $rc (expected 0: core 0 detected the stall and stopped safely)"
line="$(grep '^D watchdog core0 supervisor-stalled' "$run/stall-supervisor.txt")"
at="$(awk '{print $6}' <<<"$line")"
if [[ -z "$line" ]]; then
  fail "stall-supervisor: core 0 did not report the stalled supervisor"
elif ((at < SUP_FIRST || at > SUP_LAST)); then
  fail "stall-supervisor: tripped at sample $at, outside [$SUP_FIRST, $SUP_LAST]"
else
  log "$target: stall-supervisor: $line (window [$SUP_FIRST, $SUP_LAST])"
fi
grep -qE '^D control safe_stop 1 status_faults [0-9a-f]*' "$run/stall-supervisor.txt" &&
  (( 0x$(awk '$1 == "D" && $2 == "control" {print $6}' "$run/stall-supervisor.txt") & (1 << 20) )) ||
  fail "stall-supervisor: no safe stop with fault::kWatchdog (bit 20) in core 0's status"

# ---- 3. the controller (core 0) stalls ----
run_qemu stall-controller stall-controller
((rc == 0)) || fail "stall-controller: exit $rc (expected 0: core 1 detected the stall and asserted safe torque off)"
line="$(grep '^D watchdog core1 controller-stalled' "$run/stall-controller.txt")"
if [[ -z "$line" ]]; then
  fail "stall-controller: core 1 did not report the stalled controller"
else
  last="$(awk '{print $6}' <<<"$line")" ticks="$(awk '{print $8}' <<<"$line")"
  us=$((ticks / 20))
  if ((last != STALL - 1)); then fail "stall-controller: last sample $last (expected $((STALL - 1)))"; fi
  if ((us <= CTL_MIN_MS * 1000 || us > CTL_MAX_MS * 1000)); then
    fail "stall-controller: tripped at $us us, outside ($CTL_MIN_MS, $CTL_MAX_MS] ms"
  else
    log "$target: stall-controller: $line = $us us after start (window ($CTL_MIN_MS, $CTL_MAX_MS] ms)"
  fi
fi
if ((status == 0)); then log "$target: PASS"; else log "$target: FAILED"; fi
exit $status
