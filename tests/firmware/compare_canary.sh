#!/usr/bin/env bash
# Proves that momenta-firmware-compare (tools/firmware/compare.cpp) catches what it must:
#   compare_canary.sh COMPARE HOST_DOUBLE HOST_FLOAT WORKDIR
# The host outputs stand in for a target run; each mutation below must make the comparer
# exit 1 (a failed check), the unmutated copy must pass, and a truncated run must be
# reported as unreadable (exit 2).
set -uo pipefail
compare="$1" host_double="$2" host_float="$3" work="$4"
mkdir -p "$work"
"$host_double" >"$work/ref.txt" || { echo "host double reference failed"; exit 1; }
"$host_float" >"$work/float.txt" || { echo "host float reference failed"; exit 1; }
failures=0
expect() {  # expect RC DESCRIPTION ARGS...
  local want="$1" what="$2"; shift 2
  "$compare" "$@" >"$work/last.log" 2>&1
  local rc=$?
  if ((rc == want)); then
    echo "ok   ($rc) $what"
  else
    echo "FAIL $what: exit $rc, expected $want"; cat "$work/last.log"; failures=$((failures + 1))
  fi
}
exact=(--reference "$work/ref.txt" --exact --target)
expect 0 "identical copy passes" "${exact[@]}" "$work/ref.txt"

# Last bit of joint 0's residual at cycle 300 flipped (one ulp).
awk '$1 == "C" && $2 == 300 { d = substr($13, 16, 1); $13 = substr($13, 1, 15) (d == "0" ? "1" : "0") } {print}' \
  "$work/ref.txt" >"$work/ulp.txt"
expect 1 "one-ulp residual change fails --exact" "${exact[@]}" "$work/ulp.txt"
# Scenario checks alone (the mutated run against itself, so --exact agrees): each must fail.
# Isolated body changed at the last cycle (isolation).
awk '$1 == "C" && $2 == 399 { $10 = 2 } {print}' "$work/ref.txt" >"$work/body.txt"
expect 1 "wrong isolated body fails" --reference "$work/body.txt" --exact --target "$work/body.txt"
# A detection before the contact: false alarm.
awk '$1 == "C" && $2 == 100 { $8 = 1 } {print}' "$work/ref.txt" >"$work/alarm.txt"
expect 1 "false alarm fails" --reference "$work/alarm.txt" --exact --target "$work/alarm.txt"
# A stage status not kOk.
awk '$1 == "C" && $2 == 50 { $4 = 1 } {print}' "$work/ref.txt" >"$work/status.txt"
expect 1 "a failed stage fails" --reference "$work/status.txt" --exact --target "$work/status.txt"
# A scripted rejected sample (the first R record's) accepted: statuses kOk, no fault bit.
awk '$1 == "R" && !k { k = $2 } $1 == "C" && $2 == k { $3 = 0; $7 = "00000000" } {print}' "$work/ref.txt" >"$work/accepted.txt"
expect 1 "a scripted rejected sample accepted fails" --reference "$work/accepted.txt" --exact --target "$work/accepted.txt"
# A rejected sample whose residual is not the cycle before's (not held).
awk '$1 == "R" && !k { k = $2 } $1 == "C" && $2 == k { $13 = "3fb999999999999a" } {print}' "$work/ref.txt" >"$work/unheld.txt"
expect 1 "a rejected sample that does not hold the residual fails" --reference "$work/unheld.txt" --exact --target "$work/unheld.txt"
# The R records dropped while the samples are still rejected: statuses not kOk.
awk '$1 != "R" {print}' "$work/ref.txt" >"$work/norecord.txt"
expect 1 "rejections the run does not declare fail" --reference "$work/norecord.txt" --exact --target "$work/norecord.txt"
# No detection at all (every level cleared): missed contact.
awk '$1 == "C" { $8 = 0 } {print}' "$work/ref.txt" >"$work/missed.txt"
expect 1 "missed contact fails" --reference "$work/missed.txt" --exact --target "$work/missed.txt"
# A residual of 0.1 Nm before the contact (bound 0.05 Nm).
awk '$1 == "C" && $2 == 100 { $13 = "3fb999999999999a" } {print}' "$work/ref.txt" >"$work/early.txt"
expect 1 "residual before the contact fails" --reference "$work/early.txt" --exact --target "$work/early.txt"
# The tracking check at the end (the inputs header's reference: r - tau_K = lag + observer
# term +- 0.05 Nm). Joint 1's residual at the last cycle set to tau_K exactly (X record): a
# residual without the filter's lag (predicted -0.74 Nm there) is wrong.
awk '$1 == "X" { t = $3 } $1 == "C" && $2 == 399 { $14 = t } {print}' "$work/ref.txt" >"$work/nolag.txt"
expect 1 "residual without the filter lag fails" --reference "$work/nolag.txt" --exact --target "$work/nolag.txt"
# Joint 4 (beyond the contact, tau_K = 0) set to 0 at the last cycle: the observer's leak
# through S^T(q,v) v (predicted -0.12 Nm) is missing. The 10 % rule (1.5 Nm) let this pass.
awk '$1 == "C" && $2 == 399 { $17 = "0000000000000000" } {print}' "$work/ref.txt" >"$work/noleak.txt"
expect 1 "residual without the observer's leak fails" --reference "$work/noleak.txt" --exact --target "$work/noleak.txt"
# The X record's tau_K changed (top mantissa digit of each non-zero entry cleared): not the
# inputs the comparer's reference belongs to, reported as such.
awk '$1 == "X" { for (i = 2; i <= NF; i++) if ($i != "0000000000000000") { e = substr($i, 1, 3); $i = e "0" substr($i, 5) } } {print}' "$work/ref.txt" >"$work/torque.txt"
expect 2 "a run of other inputs (X record) is refused" --reference "$work/torque.txt" --exact --target "$work/torque.txt"
# Truncated output (the run died): unreadable.
head -n 250 "$work/ref.txt" >"$work/truncated.txt"
expect 2 "truncated run is reported as unreadable" "${exact[@]}" "$work/truncated.txt"
# Fault line in the output.
{ head -n 5 "$work/ref.txt"; echo "FAULT HardFault exception=0x00000003"; } >"$work/fault.txt"
expect 2 "FAULT line is reported" "${exact[@]}" "$work/fault.txt"
# Float vs double: passes at the stated bound, fails at a bound below the measured error.
expect 0 "float within 1e-3 Nm / 1e-4 rad/s" --reference "$work/ref.txt" --target "$work/float.txt" --r-tol 1e-3 --v-tol 1e-4
expect 1 "float outside 1e-6 Nm" --reference "$work/ref.txt" --target "$work/float.txt" --r-tol 1e-6 --v-tol 1e-4
expect 1 "--exact refuses float against double" "${exact[@]}" "$work/float.txt"
((failures == 0)) && echo "all canaries caught" || echo "$failures canaries NOT caught"
exit $((failures == 0 ? 0 : 1))
