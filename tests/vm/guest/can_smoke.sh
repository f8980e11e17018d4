#!/bin/sh
# Runs INSIDE the test VM (tests/vm/guest/run.sh calls it): is the VM's SocketCAN what the
# contract test expects? vcan0 and vcan1 exist as CAN devices (ARPHRD_CAN = 280) with MTU 72
# (CAN FD) and 16 (classic), and a classic and an FD frame sent with cansend come back
# unchanged through candump on vcan0; an FD frame on vcan1 must be refused (classic bus).
# Prints one "smoke: ok|FAIL ..." line per check; exit 0 only when every check passed.
failures=0
ok()   { echo "smoke: ok   $*"; }
fail() { echo "smoke: FAIL $*"; failures=$((failures + 1)); }

check_iface() {  # check_iface IFACE MTU
  if [ ! -d "/sys/class/net/$1" ]; then fail "$1 does not exist"; return; fi
  type="$(cat "/sys/class/net/$1/type")"; mtu="$(cat "/sys/class/net/$1/mtu")"
  state="$(cat "/sys/class/net/$1/flags")"
  [ "$type" = 280 ] && ok "$1 is a CAN device" || fail "$1 has type $type, not 280 (ARPHRD_CAN)"
  [ "$mtu" = "$2" ] && ok "$1 mtu $mtu" || fail "$1 has mtu $mtu, expected $2"
  [ $((state & 1)) = 1 ] && ok "$1 is up" || fail "$1 is down (flags $state)"
}

# round_trip IFACE FRAME EXPECTED: candump -L prints "(<time>) <iface> <frame>"; the frame
# text must come back exactly (FD: "<id>##<flags><data>").
round_trip() {
  out="/tmp/candump.$$"
  rm -f "$out"
  candump -L -n 1 -T 5000 "$1" >"$out" 2>&1 &
  dump_pid=$!
  # candump binds its socket asynchronously: resend until it has received one frame.
  tries=0
  while kill -0 "$dump_pid" 2>/dev/null && [ "$tries" -lt 40 ]; do
    if ! send_err="$(cansend "$1" "$2" 2>&1)"; then
      kill "$dump_pid" 2>/dev/null
      fail "cansend $1 $2 failed: $send_err"
      return
    fi
    tries=$((tries + 1))
    sleep 0.05
  done
  wait "$dump_pid"
  got="$(sed -n 's/^([0-9.]*) //p' "$out")"
  if [ "$got" = "$1 $3" ]; then
    ok "round trip on $1: sent $2, received $got"
  else
    fail "round trip on $1: sent $2, expected '$1 $3', candump printed '$(cat "$out")'"
  fi
}

check_iface vcan0 72
check_iface vcan1 16
round_trip vcan0 123#DEADBEEF 123#DEADBEEF
round_trip vcan0 1F334455#0011223344556677 1F334455#0011223344556677
# FD with BRS (flags 1) and 12 data bytes (a length classic CAN cannot carry). It comes back
# with flags 5: Linux >= 5.19 also sets CANFD_FDF (0x04) on every FD frame it passes on.
round_trip vcan0 456##100112233445566778899AABB 456##500112233445566778899AABB
# A classic-only bus (MTU 16) must refuse an FD frame: that is what vcan1 is for.
if err="$(cansend vcan1 456##1001122 2>&1)"; then
  fail "cansend of an FD frame on classic vcan1 succeeded"
else
  ok "FD frame refused on classic vcan1 ($err)"
fi

if [ "$failures" -ne 0 ]; then
  echo "smoke: $failures check(s) FAILED"
  exit 1
fi
echo "smoke: all checks passed"
