#!/usr/bin/env bash
# Bad-scenario suite for momenta-sil (tests/sil/README.md). For every tests/sil/bad/*.json,
# whose first line is "// expect-error: TEXT", the runner must
#   - exit with status 2,
#   - print "FILE: TEXT..." (file, key path and reason) on stderr,
#   - create nothing: the --out directory must not exist afterwards.
# Then two contract checks of the CLI itself: a failed expectation exits 1 and names it;
# a good run writes summary.json, trace.csv and the plots, and no staging directory remains.
set -uo pipefail
SIL="$1"; BAD_DIR="$2"; GOOD="$3"; WORK="$4"
rm -rf "$WORK"; mkdir -p "$WORK"
fail=0; n=0
for f in "$BAD_DIR"/*.json; do
  n=$((n + 1))
  expected="$(head -1 "$f" | sed -n 's#^// expect-error: ##p')"
  [[ -n "$expected" ]] || { echo "FAIL $f: no '// expect-error:' first line"; fail=1; continue; }
  out_dir="$WORK/out-$(basename "$f" .json)"
  stderr="$("$SIL" "$f" --out "$out_dir" 2>&1 >/dev/null)"; rc=$?
  if [[ $rc -ne 2 ]]; then echo "FAIL $f: exit $rc, expected 2"; fail=1; fi
  if ! grep -qF -- "$f: $expected" <<<"$stderr"; then
    echo "FAIL $f: stderr lacks '$f: $expected'"; echo "$stderr" | sed 's/^/    /'; fail=1
  fi
  if [[ -e "$out_dir" ]]; then echo "FAIL $f: $out_dir was created"; fail=1; fi
done
echo "bad scenarios: $n files checked"

# A regression test must be able to fail: the good scenario with an impossible expectation.
sed 's/"max_delay_ms": 100.0/"max_delay_ms": 0.001/' "$GOOD" > "$WORK/strict.json"  # (a second key would now be a duplicate-key error)
stderr="$("$SIL" "$WORK/strict.json" --out "$WORK/strict" --quiet 2>&1 >/dev/null)"; rc=$?
if [[ $rc -ne 1 ]]; then echo "FAIL strict expectation: exit $rc, expected 1"; fail=1; fi
grep -qF "expectation failed: max_delay_ms: expected <= 0.001 ms" <<<"$stderr" ||
  { echo "FAIL strict expectation not named: $stderr"; fail=1; }
grep -q '"passed": false' "$WORK/strict/summary.json" || { echo "FAIL strict: summary.json not passed=false"; fail=1; }

# A good run: every output there, nothing half-written left behind.
"$SIL" "$GOOD" --out "$WORK/good" --quiet >/dev/null || { echo "FAIL good scenario did not pass"; fail=1; }
for o in summary.json trace.csv plots/residuals.svg plots/contact_force.svg plots/joint_velocity.svg; do
  [[ -s "$WORK/good/$o" ]] || { echo "FAIL good run: $o missing or empty"; fail=1; }
done
if compgen -G "$WORK/good/.staging-*" >/dev/null; then echo "FAIL staging directory left behind"; fail=1; fi

# Issue 13 reproducer: a scenario name that was a gnuplot command injection runs nothing; the
# run still draws its plots and the title keeps the text (newlines turned into spaces).
hostile='"name": "demo\\nsystem \\"id > '"$WORK"'/FILE\\"\\n#"'  # JSON text: demo\nsystem \"id > FILE\"\n#
awk -v name="$hostile" '{ sub(/"name": "planar2r_step_force"/, name); print }' "$GOOD" > "$WORK/hostile_name.json"
grep -qF 'demo\nsystem \"id > ' "$WORK/hostile_name.json" || { echo "FAIL hostile name: fixture not built"; fail=1; }
"$SIL" "$WORK/hostile_name.json" --out "$WORK/hostile" --quiet >/dev/null 2>&1 || { echo "FAIL hostile name: run failed"; fail=1; }
[[ ! -e "$WORK/FILE" ]] || { echo "FAIL hostile name: gnuplot ran a command from the scenario name"; fail=1; }
[[ -s "$WORK/hostile/plots/residuals.svg" ]] || { echo "FAIL hostile name: plots not drawn"; fail=1; }
grep -qF "title_base = 'demo system \"id > $WORK/FILE\" #'" "$WORK/hostile/plots.gp" ||
  { echo "FAIL hostile name: title not kept as text"; fail=1; }

# Usage errors: exit 2, nothing written.
"$SIL" "$GOOD" 2>/dev/null; rc=$?; [[ $rc -eq 2 ]] || { echo "FAIL missing --out: exit $rc"; fail=1; }
"$SIL" "$WORK/does-not-exist.json" --out "$WORK/none" 2>/dev/null; rc=$?
[[ $rc -eq 2 && ! -e "$WORK/none" ]] || { echo "FAIL missing file: exit $rc"; fail=1; }
exit $fail
