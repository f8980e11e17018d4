#!/usr/bin/env bash
# ctest driver: `./momenta model eval` input errors. Each bad line must stop the run with
# exit 2 and a message naming the line and the reason; codegen's own errors (exit 2 and
# its message) and bad arguments pass through.
#   bad_input.sh MODEL_EVAL_SH CODEGEN WORKDIR URDF ROOT TIP LOCK  (a 3-DoF robot)
set -uo pipefail
model_eval="$1" codegen="$2" work="$3" urdf="$4" root="$5" tip="$6" lock="$7"
rm -rf "$work"
mkdir -p "$work"
export MOMENTA_CACHE="$work/cache"
failed=0
good='{"q":[0.1,0.05,0.3],"qd":[0.1,0.2,0.3],"qdd":[1,2,3]}'

# expect NAME EXPECTED_RC STDERR_REGEX STDOUT_LINES STDIN [ARGS...]
expect() {
  local name="$1" want_rc="$2" pattern="$3" want_lines="$4" input="$5"
  shift 5
  local rc=0
  printf '%s' "$input" | "$model_eval" "$codegen" "$@" >"$work/$name.out" 2>"$work/$name.err" || rc=$?
  local lines
  lines=$(wc -l <"$work/$name.out")
  if [[ $rc != "$want_rc" ]] || { [[ -n $pattern ]] && ! grep -Eq "$pattern" "$work/$name.err"; } ||
     [[ $lines != "$want_lines" ]]; then
    echo "FAIL $name: exit $rc (want $want_rc), $lines output lines (want $want_lines), stderr:" >&2
    sed 's/^/    /' "$work/$name.err" >&2
    echo "    (wanted stderr matching: $pattern)" >&2
    failed=1
  else
    echo "ok   $name: exit $rc${pattern:+, $(grep -E "$pattern" "$work/$name.err" | head -1)}"
  fi
}
model=(--urdf "$urdf" --root "$root" --tip "$tip" --lock "$lock")

expect good_lines 0 '' 2 "$good"$'\n\n'"$good"$'\n' "${model[@]}"
expect not_json 2 'line 2: not valid JSON' 1 "$good"$'\n''{"q":[0.1,0.05,0.3],'$'\n' "${model[@]}"
expect nan 2 'line 3: not valid JSON \(NaN/Infinity are not JSON numbers\)' 2 "$good"$'\n'"$good"$'\n''{"q":[NaN,0,0],"qd":[0,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect infinity 2 'line 1: not valid JSON \(NaN/Infinity are not JSON numbers\)' 0 '{"q":[0,0,0],"qd":[-Infinity,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect null_entry 2 'line 1: "qd"\[1\] is not a finite number' 0 '{"q":[0,0,0],"qd":[0,null,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect huge_entry 2 'line 1: number out of range .*1e999.*column' 0 '{"q":[0,0,1e999],"qd":[0,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect string_entry 2 'line 1: "q"\[0\] is not a finite number' 0 '{"q":["0",0,0],"qd":[0,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect short_q 2 'line 2: "q" has 2 entries, expected 3' 1 "$good"$'\n''{"q":[0,0],"qd":[0,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
expect long_qdd 2 'line 1: "qdd" has 4 entries, expected 3' 0 '{"q":[0,0,0],"qd":[0,0,0],"qdd":[0,0,0,0]}'$'\n' "${model[@]}"
expect missing_qdd 2 'line 1: missing "qdd"' 0 '{"q":[0,0,0],"qd":[0,0,0]}'$'\n' "${model[@]}"
# issue 13: a duplicate key (the last won) and a NUL byte (the rest was ignored) are errors
expect duplicate_key 2 'line 2: duplicate key "q" \(q\) \(column 27\)' 1 "$good"$'\n''{"q":[0,0,0],"qd":[0,0,0],"q":[1,1,1],"qdd":[0,0,0]}'$'\n' "${model[@]}"
rc=0
printf '%s\n{"q":[0,0,0],"qd":[0,0,0],"qdd":[0,0,0]}\0{"x":1}\n' "$good" |
  "$model_eval" "$codegen" "${model[@]}" >"$work/nul.out" 2>"$work/nul.err" || rc=$?
if [[ $rc != 2 ]] || ! grep -q 'line 2: NUL byte in the text (column 41)' "$work/nul.err" || [[ $(wc -l <"$work/nul.out") != 1 ]]; then
  echo "FAIL nul_byte: exit $rc, stderr: $(cat "$work/nul.err")" >&2; failed=1
else
  echo "ok   nul_byte: $(cat "$work/nul.err")"
fi
expect not_object 2 'line 1: not a JSON object' 0 '[1,2,3]'$'\n' "${model[@]}"
expect not_array 2 'line 1: "q" is not an array' 0 '{"q":1,"qd":[0,0,0],"qdd":[0,0,0]}'$'\n' "${model[@]}"
# Codegen's rejection passes through with exit 2 and names the problem.
expect unknown_root 2 'no_such_link' 0 "$good"$'\n' --urdf "$urdf" --root no_such_link --tip "$tip" --lock "$lock"
expect unlocked_finger 2 'finger' 0 "$good"$'\n' --urdf "$urdf" --root "$root" --tip "$tip"
expect missing_urdf 2 'cannot read URDF' 0 "$good"$'\n' --urdf "$work/none.urdf" --root "$root" --tip "$tip"
expect bad_argument 2 "unknown argument '--frobnicate'" 0 "$good"$'\n' "${model[@]}" --frobnicate
expect missing_tip 2 'required' 0 "$good"$'\n' --urdf "$urdf" --root "$root"
exit $failed
