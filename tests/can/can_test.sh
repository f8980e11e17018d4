#!/usr/bin/env bash
# ./momenta can-test and ctest can_vm_loop (tests/can/README.md): ONE VM boot runs
# momenta-sil-drives + momenta-controller over vcan0 with candump recording the bus and a
# cansend config write; the log comes back on the console between markers, is decoded on the
# host with the DBC (tools/dbc momenta-dbc-decode) and checked by check_can_log.py.
#
#   tests/can/can_test.sh --image DIR --controller BIN --drives BIN --decoder BIN --dbc FILE --out DIR
#                         [--budget BIN]
# With --budget (momenta-can-budget), the bus load canbusload measured in the VM (nominal
# 1 Mbit/s; without stuff bits and with its worst-case estimate) is compared with the
# frame-time model's bits for the same frames (protocol bus_timing.h).
#
# Exit: 0 all checks passed; 1 a check failed (each failure named on stderr); 2 usage or a
# missing file; otherwise the VM harness's code (tools/vm/README.md: 3 host package, 4 no
# marker, 5 timeout). Everything is kept in --out (console.log, bus.log, bus.jsonl).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
die() { printf 'can_test.sh: error: %s\n' "$1" >&2; exit "${2:-2}"; }
image="" controller="" drives="" decoder="" dbc="" out="" budget=""
while (($#)); do
  case "$1" in
    --image|--controller|--drives|--decoder|--dbc|--out|--budget)
      (($# >= 2)) || die "$1 needs a value"
      declare "${1#--}=$2"
      shift 2 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
for v in image controller drives decoder dbc out; do [[ -n "${!v}" ]] || die "--$v is required"; done
for f in "$controller" "$drives" "$decoder" "$dbc" ${budget:+"$budget"}; do [[ -f "$f" ]] || die "$f does not exist (build it first)"; done
python=/usr/bin/python3
[[ -x "$python" ]] || die "Debian's /usr/bin/python3 is needed for the log checker (package python3)" 3
mkdir -p "$out" || die "cannot create $out"
rm -f "$out"/bus.log "$out"/bus.jsonl "$out"/contact.txt "$out"/canbusload-*.txt

# The binaries are copied under the names the guest script uses.
stage="$(mktemp -d)" || die "no temporary directory"
trap 'rm -rf "$stage"' EXIT
cp "$here/guest/run.sh" "$stage/run.sh"
cp "$controller" "$stage/momenta-controller-static"
cp "$drives" "$stage/momenta-sil-drives-static"
"$root/tools/vm/run.sh" --image "$image" --timeout 600 --log "$out/console.log" -- \
  "$stage/run.sh" "$stage/momenta-controller-static" "$stage/momenta-sil-drives-static" >/dev/null
code=$?
tr -d '\r' <"$out/console.log" | sed -n '/^MOMENTA-CANDUMP-BEGIN$/,/^MOMENTA-CANDUMP-END$/p' |
  sed '1d;$d' >"$out/bus.log.part" && mv "$out/bus.log.part" "$out/bus.log"
tr -d '\r' <"$out/console.log" | grep -E '^(momenta-|can-test:|MOMENTA-CONTACT)' >&2
if ((code != 0)); then
  printf 'can_test.sh: the VM run failed (exit %d); console: %s\n' "$code" "$out/console.log" >&2
  exit "$code"
fi
contact="$(tr -d '\r' <"$out/console.log" | grep '^MOMENTA-CONTACT ' | tail -n 1)"
[[ -n "$contact" ]] || { echo "can_test.sh: no MOMENTA-CONTACT line from momenta-sil-drives" >&2; exit 1; }
printf '%s\n' "$contact" >"$out/contact.txt"
[[ -s "$out/bus.log" ]] || { echo "can_test.sh: no candump log between the markers" >&2; exit 1; }
"$decoder" --dbc "$dbc" "$out/bus.log" >"$out/bus.jsonl.part" ||
  { echo "can_test.sh: momenta-dbc-decode refused lines of the log (see above)" >&2; exit 1; }
mv "$out/bus.jsonl.part" "$out/bus.jsonl"
"$python" "$here/check_can_log.py" --contact "$contact" "$out/bus.jsonl" || exit 1
# The node refuses a configuration that cannot fit the bus (guest/run.sh, before the recorded run).
budget_lines="$(tr -d '\r' <"$out/console.log" | grep '^can-test: budget ')"
grep -q '^can-test: budget classic 1M exit 1 .*does not fit the bus' <<<"$budget_lines" ||
  { echo "can_test.sh: momenta-controller --bitrate 1000000 (classic) was not refused: $budget_lines" >&2; exit 1; }
grep -q '^can-test: budget fd 1M/5M exit 0 ' <<<"$budget_lines" ||
  { echo "can_test.sh: momenta-controller --fd --bitrate 1000000 --data-bitrate 5000000 did not run: $budget_lines" >&2; exit 1; }
[[ -n "$budget" ]] || exit 0

# Measured (canbusload in the VM) vs modelled bus load of the same frames, 1 Mbit/s nominal.
# canbusload (can-utils 2020.11) counts 47 + 8n bits per classical 11-bit frame with -i and
# 55 + 10n by default; the model: 47 + 8n and 47 + 8n + floor((34 + 8n - 1)/4) = 55 + 10n
# (Davis et al. 2007), so over the same frames the totals must be equal.
for kind in NONE WORST; do
  tr -d '\r' <"$out/console.log" | sed -n "/^MOMENTA-CANBUSLOAD-$kind-BEGIN$/,/^MOMENTA-CANBUSLOAD-$kind-END$/p" |
    sed '1d;$d' >"$out/canbusload-$kind.txt"
done
sum_load() {  # frames and bits over every per-second line of one canbusload output
  awk '$1 ~ /^vcan0@/ { f += $2; b += $3 } END { printf "%d %d\n", f, b }' "$1"
}
read -r meas_frames meas_none < <(sum_load "$out/canbusload-NONE.txt")
read -r meas_frames_w meas_worst < <(sum_load "$out/canbusload-WORST.txt")
model="$("$budget" --log "$out/bus.log" --bitrate 1000000)" ||
  { echo "can_test.sh: momenta-can-budget --log refused the log" >&2; exit 1; }
model_frames="$(sed -n -E 's/^log .*: ([0-9]+) frames .* over ([0-9.]+) s$/\1/p' <<<"$model")"
span="$(sed -n -E 's/^log .*: ([0-9]+) frames .* over ([0-9.]+) s$/\2/p' <<<"$model")"
model_none="$(sed -n -E 's/^model bits: nominal ([0-9]+), worst ([0-9]+)$/\1/p' <<<"$model")"
model_worst="$(sed -n -E 's/^model bits: nominal ([0-9]+), worst ([0-9]+)$/\2/p' <<<"$model")"
awk -v f="$meas_frames" -v fw="$meas_frames_w" -v n="$meas_none" -v w="$meas_worst" -v mf="$model_frames" \
    -v mn="$model_none" -v mw="$model_worst" -v span="$span" 'BEGIN {
  printf "can-test: bus load at 1 Mbit/s over %.3f s of candump log (%d frames):\n", span, mf
  printf "can-test:   measured (canbusload -i, no stuffing)  %d frames %9d bits = %.2f %%\n", f, n, n / (span * 1e4)
  printf "can-test:   model nominal (frames x 47 + 8n bits)   %d frames %9d bits = %.2f %%\n", mf, mn, mn / (span * 1e4)
  printf "can-test:   measured (canbusload, worst stuffing)   %d frames %9d bits = %.2f %%\n", fw, w, w / (span * 1e4)
  printf "can-test:   model worst case                        %d frames %9d bits = %.2f %%\n", mf, mw, mw / (span * 1e4)
}' >&2
if [[ "$meas_frames" != "$model_frames" || "$meas_frames_w" != "$model_frames" ]]; then
  echo "can_test.sh: canbusload saw $meas_frames / $meas_frames_w frames, candump $model_frames" >&2
  exit 1
fi
if [[ "$meas_none" != "$model_none" || "$meas_worst" != "$model_worst" ]]; then
  echo "can_test.sh: measured bits differ from the frame-time model over the same frames" >&2
  exit 1
fi
echo "can-test: measured bus load equals the frame-time model (no stuffing and worst case)" >&2
