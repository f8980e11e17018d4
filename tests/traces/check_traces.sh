#!/usr/bin/env bash
# ctest change_traces: runs momenta-traces into a fresh folder and diffs it with the committed
# traces (README.md). A difference is a behaviour change: review it, then `./momenta traces
# --update` and commit the new files with the change that caused them.
#   check_traces.sh MOMENTA_TRACES COMMITTED_DIR SCRATCH_DIR
set -euo pipefail
(($# == 3)) || { echo "usage: $0 MOMENTA_TRACES COMMITTED_DIR SCRATCH_DIR" >&2; exit 2; }
tool="$1" committed="$2" now="$3"
rm -rf "$now"
mkdir -p "$now"
"$tool" --out "$now"
status=0
shopt -s nullglob
committed_files=("$committed"/*.trace)
((${#committed_files[@]} > 0)) || { echo "change_traces: no committed traces in $committed" >&2; exit 1; }
for f in "$now"/*.trace; do
  name="$(basename "$f")"
  if [[ ! -f "$committed/$name" ]]; then
    echo "change_traces: $name is new (not committed in $committed)" >&2
    status=1
  elif ! diff -u "$committed/$name" "$f" >"$now/$name.diff"; then
    echo "change_traces: $name differs from the committed trace ($(grep -c '^[-+][^-+]' "$now/$name.diff") lines); first lines:" >&2
    head -n 40 "$now/$name.diff" >&2
    status=1
  fi
done
for f in "${committed_files[@]}"; do
  [[ -f "$now/$(basename "$f")" ]] || { echo "change_traces: $(basename "$f") is no longer produced" >&2; status=1; }
done
((status == 0)) && echo "change_traces: ${#committed_files[@]} traces identical to the committed ones"
exit $status
