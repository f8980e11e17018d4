#!/bin/sh
# ctest can_budget_cli: momenta-can-budget's verdicts and exit codes (protocol/README.md).
# The figures are the hand counts of test_bus_timing.cpp (Panda, 1 kHz): classical 1 Mbit/s
# 233.14 % worst-case load -> exit 1; FD 1M/5M 57.88 % and event R = 303.8 us -> exit 0;
# bad input -> exit 2 with a message naming the option.
bin="$1"
fail() { echo "can_budget_cli: $*" >&2; exit 1; }
out=$("$bin" --rate 1000 --dof 7 --mode classic --bitrate 1000000); code=$?
[ "$code" -eq 1 ] || fail "classic 1 Mbit/s: exit $code, expected 1"
echo "$out" | grep -q "bus load worst   233.14 %" || fail "classic: worst-case load line missing: $out"
echo "$out" | grep -q "verdict: OVER BUDGET" || fail "classic: no OVER BUDGET verdict"
out=$("$bin" --rate 1000 --dof 7 --mode fd --bitrate 1000000 --data-bitrate 5000000); code=$?
[ "$code" -eq 0 ] || fail "FD 1M/5M: exit $code, expected 0"
echo "$out" | grep -q "bus load worst   57.88 %" || fail "FD: worst-case load line missing: $out"
echo "$out" | grep -q "CollisionEvent   worst-case response 303.8 us" || fail "FD: event response missing"
echo "$out" | grep -q "verdict: FITS" || fail "FD: no FITS verdict"
"$bin" --rate 1000 --dof 7 --mode fd --bitrate 1000000 --data-bitrate 5000000 --event-deadline-us 300 >/dev/null
[ $? -eq 1 ] || fail "a 300 us event deadline (R = 303.8 us) must be a miss"
err=$("$bin" --rate 1000 --dof 9 --mode classic --bitrate 1000000 2>&1 >/dev/null); code=$?
[ "$code" -eq 2 ] || fail "--dof 9: exit $code, expected 2"
echo "$err" | grep -q -- "--dof" || fail "--dof 9: the error does not name the option: $err"
"$bin" --rate 1000 --dof 7 --mode fd --bitrate 1000000 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--mode fd without --data-bitrate must be exit 2"
echo "can_budget_cli: ok"
