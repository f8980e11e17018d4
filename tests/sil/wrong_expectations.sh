#!/usr/bin/env bash
# Physically wrong expectations must fail (tests/sil/README.md). For every
# tests/sil/wrong/*.json, whose first line is "// expect-failure: TEXT", the runner must
#   - run it and exit with status 1 (an expectation failed: the file itself is valid),
#   - print "FILE: expectation failed: TEXT..." on stderr,
#   - write summary.json with "passed": false.
# Then the control: the elbow file with its wrong link replaced by "isolable" passes, so the
# failure above comes from the physics check, not from a broken run.
set -uo pipefail
SIL="$1"; WRONG_DIR="$2"; WORK="$3"
rm -rf "$WORK"; mkdir -p "$WORK"
fail=0; n=0
for f in "$WRONG_DIR"/*.json; do
  n=$((n + 1))
  expected="$(head -1 "$f" | sed -n 's#^// expect-failure: ##p')"
  [[ -n "$expected" ]] || { echo "FAIL $f: no '// expect-failure:' first line"; fail=1; continue; }
  out_dir="$WORK/$(basename "$f" .json)"
  stderr="$("$SIL" "$f" --out "$out_dir" --quiet 2>&1 >/dev/null)"; rc=$?
  if [[ $rc -ne 1 ]]; then echo "FAIL $f: exit $rc, expected 1"; echo "$stderr" | sed 's/^/    /'; fail=1; fi
  if ! grep -qF -- "$f: expectation failed: $expected" <<<"$stderr"; then
    echo "FAIL $f: stderr lacks '$f: expectation failed: $expected'"; echo "$stderr" | sed 's/^/    /'; fail=1
  fi
  grep -q '"passed": false' "$out_dir/summary.json" 2>/dev/null || { echo "FAIL $f: summary.json missing or not passed=false"; fail=1; }
done
echo "physically wrong expectations: $n files checked"

control="$WORK/control_isolable.json"
sed 's/"isolated_link": "link2"/"isolated_link": "isolable"/' "$WRONG_DIR/force_through_elbow_expects_link2.json" > "$control"
grep -q '"isolated_link": "isolable"' "$control" || { echo "FAIL control: substitution did not apply"; fail=1; }
stderr="$("$SIL" "$control" --out "$WORK/control" --quiet 2>&1 >/dev/null)"; rc=$?
if [[ $rc -ne 0 ]]; then echo "FAIL control (isolable link): exit $rc, expected 0"; echo "$stderr" | sed 's/^/    /'; fail=1; fi
grep -q '"isolable_link": "link1"' "$WORK/control/summary.json" 2>/dev/null ||
  { echo "FAIL control: isolable_link is not link1 (tau_K,2 = 0 for a force through the elbow axis)"; fail=1; }
exit $fail
