#!/bin/sh
# Test driver INSIDE the VM (tools/vm/run.sh packs it as /tests/run.sh; the guest's /init
# runs it in /tests with vcan0 = CAN FD and vcan1 = classic CAN up). One boot runs:
#   (a) can_smoke.sh: the VM's vcan buses and candump/cansend round trips;
#   (b) the SocketCAN contract test (tests/can_drivers, static binary) on vcan0 and vcan1,
#       when tests/vm/CMakeLists.txt packed it; otherwise an explicit SKIPPED line.
# Exit 0 only when (a) passed and (b) passed or was not built; its code becomes the
# marker's, which becomes ctest's.
contract=/tests/momenta-can-contract-socketcan-static
status=0

echo "vm-tests: (a) SocketCAN smoke check"
if sh /tests/can_smoke.sh; then
  echo "vm-tests: (a) passed"
else
  echo "vm-tests: (a) FAILED"
  status=1
fi

echo "vm-tests: (b) SocketCAN contract test"
if [ -f "$contract" ]; then
  out=/tmp/contract.log
  # FD-capable bus and classic-only bus (tests/can_drivers/socketcan_contract.cpp options).
  "$contract" --iface vcan0 --classic-iface vcan1 -v >"$out" 2>&1
  code=$?
  cat "$out"
  if [ "$code" -ne 0 ]; then
    # 77 = the binary skipped ("skipped: no AF_CAN ..."): inside the VM that is a failure.
    echo "vm-tests: (b) FAILED: contract test exit code $code"
    status=1
  elif ! grep -q "^SocketCAN contract on 'vcan0' (classic-only interface: vcan1)" "$out"; then
    echo "vm-tests: (b) FAILED: the contract test did not say it ran on vcan0 + vcan1"
    status=1
  else
    echo "vm-tests: (b) passed"
  fi
else
  echo "vm-tests: (b) SKIPPED: $contract was not packed (no target momenta-can-contract-socketcan-static in tests/can_drivers yet)"
fi
exit "$status"
