#!/usr/bin/env bash
# ./momenta can-test and ctest can_vm_loop (tests/can/README.md): ONE VM boot runs
# momenta-sil-drives + momenta-controller over vcan0 with candump recording the bus and a
# cansend config write; the log comes back on the console between markers, is decoded on the
# host with the DBC (tools/dbc momenta-dbc-decode) and checked by check_can_log.py.
#
#   tests/can/can_test.sh --image DIR --controller BIN --drives BIN --decoder BIN --dbc FILE --out DIR
#
# Exit: 0 all checks passed; 1 a check failed (each failure named on stderr); 2 usage or a
# missing file; otherwise the VM harness's code (tools/vm/README.md: 3 host package, 4 no
# marker, 5 timeout). Everything is kept in --out (console.log, bus.log, bus.jsonl).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
die() { printf 'can_test.sh: error: %s\n' "$1" >&2; exit "${2:-2}"; }
image="" controller="" drives="" decoder="" dbc="" out=""
while (($#)); do
  case "$1" in
    --image|--controller|--drives|--decoder|--dbc|--out)
      (($# >= 2)) || die "$1 needs a value"
      declare "${1#--}=$2"
      shift 2 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
for v in image controller drives decoder dbc out; do [[ -n "${!v}" ]] || die "--$v is required"; done
for f in "$controller" "$drives" "$decoder" "$dbc"; do [[ -f "$f" ]] || die "$f does not exist (build it first)"; done
python=/usr/bin/python3
[[ -x "$python" ]] || die "Debian's /usr/bin/python3 is needed for the log checker (package python3)" 3
mkdir -p "$out" || die "cannot create $out"
rm -f "$out"/bus.log "$out"/bus.jsonl "$out"/contact.txt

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
"$python" "$here/check_can_log.py" --contact "$contact" "$out/bus.jsonl"
