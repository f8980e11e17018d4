#!/usr/bin/env bash
# The Q31.32 error budget (tools/firmware/fixed_point_budget.cpp) and its check in the
# comparer (--bounds) are not blind: on the host Q31.32 run against the host double run
# (both the firmware's own source; the target equals the Q31.32 one bit for bit) the stated
# budget must hold, and the same budget divided by 10 must be caught (the measured error
# uses up to a third of the stated one on the Panda run), as must a bounds file for another
# run length, and a decision that differs away from every threshold.
#   budget_canary.sh COMPARE HOST_DOUBLE HOST_Q31 BUDGET URDF ROOT TIP CONFIG SCRATCH
set -uo pipefail
compare="$1" host_double="$2" host_q31="$3" budget="$4" urdf="$5" root="$6" tip="$7" config="$8" dir="$9"
mkdir -p "$dir"
fail() { echo "budget_canary: FAIL: $*" >&2; exit 1; }
# the Q31.32 run has no scripted rejected samples (scripted_rejects.h): nor has its double reference
MOMENTA_FIRMWARE_CLEAN_INPUTS=1 "$host_double" >"$dir/double.txt" || fail "host double reference failed"
"$host_q31" >"$dir/q31.txt" || fail "host Q31.32 reference failed"
"$budget" --urdf "$urdf" --root "$root" --tip "$tip" --config "$config" --reference "$dir/double.txt" \
  --out "$dir/bounds.txt" || fail "the budget tool failed"
"$compare" --reference "$dir/double.txt" --target "$dir/q31.txt" --bounds "$dir/bounds.txt" >"$dir/ok.log" ||
  { cat "$dir/ok.log" >&2; fail "the Q31.32 run is outside its stated budget"; }
awk '{ printf "%s %s", $1, $2; for (i = 3; i <= NF; i++) printf " %.6g", $i / 10; printf "\n" }' "$dir/bounds.txt" >"$dir/tenth.txt"
if "$compare" --reference "$dir/double.txt" --target "$dir/q31.txt" --bounds "$dir/tenth.txt" >"$dir/tenth.log"; then
  fail "a budget 10 times too small was not caught"
fi
grep -q "OUTSIDE the error budget" "$dir/tenth.log" || fail "the too-small budget failed for another reason"
# a decision changed where no |r| is near a threshold (cycle 50, before the contact: |r| of a
# few mNm against thresholds of 0.6 Nm and more) must fail the comparison
awk '$1 == "C" && $2 == 50 { $8 = 1 } { print }' "$dir/q31.txt" >"$dir/decision.txt"
if "$compare" --reference "$dir/double.txt" --target "$dir/decision.txt" --bounds "$dir/bounds.txt" >"$dir/decision.log"; then
  fail "a decision changed away from any threshold was not caught"
fi
grep -q "decisions differ at cycle 50.*NOT near a threshold" "$dir/decision.log" || fail "the changed decision failed for another reason"
head -n -1 "$dir/bounds.txt" >"$dir/short.txt"
rc=0
"$compare" --reference "$dir/double.txt" --target "$dir/q31.txt" --bounds "$dir/short.txt" >"$dir/short.log" 2>&1 || rc=$?
((rc == 2)) || fail "a bounds file one cycle short: exit $rc, expected 2"
grep "error-budget comparison" "$dir/ok.log"
echo "budget_canary: PASS (budget holds; a tenth of it, a decision changed away from the thresholds and a short file are caught)"
