#!/bin/busybox sh
# /init of the Momenta test VM (copied into the base image by build_image.sh; runs as PID 1
# inside QEMU, never on the host). It brings up SocketCAN on virtual buses, runs the test
# driver /tests/run.sh that tools/vm/run.sh appended as a second cpio, prints
#   MOMENTA-VM-EXIT <code>
# on the console and powers the VM off. run.sh turns that line into its own exit code, so
# every path below must reach print_marker: a missing marker means "the VM broke".
#
# Codes set here (anything else is the driver's own exit code):
#   120  the VM could not be set up (module, vcan or MTU failure; reason printed above)
#   127  no /tests/run.sh in the appended cpio

PATH=/bin:/sbin:/usr/bin:/usr/sbin
export PATH

# The kernel's built-in initramfs has /dev/console, but the shell may still have started
# without a usable stdout; devtmpfs gives every device node, then stdio goes to the console.
/bin/busybox mkdir -p /dev /proc /sys /tmp /run
/bin/busybox mount -t devtmpfs devtmpfs /dev 2>/dev/null
exec </dev/console >/dev/console 2>&1

print_marker() {
  # The console is the serial port: give the UART time to drain before power is cut, or
  # the marker (and the lines before it) can be lost with the VM.
  echo "MOMENTA-VM-EXIT $1"
  sync
  sleep 0.2
  poweroff -f
  # poweroff -f does not return; if ACPI is missing, leaving PID 1 panics the kernel and
  # panic=-1 + QEMU's -no-reboot end the VM anyway.
  exit "$1"
}

setup_failed() {
  echo "momenta-vm: init: FAILED: $*"
  print_marker 120
}

mount -t proc proc /proc || setup_failed "cannot mount /proc"
mount -t sysfs sysfs /sys || setup_failed "cannot mount /sys"
mount -t tmpfs tmpfs /tmp || setup_failed "cannot mount /tmp"
echo "momenta-vm: kernel $(uname -r), $(grep -c ^processor /proc/cpuinfo) CPU(s)"

# Modules in dependency order, one path per line (build_image.sh resolved it from each
# module's depends= field: can-dev before vcan, can before can-raw).
while read -r module; do
  [ -n "$module" ] || continue
  insmod "/lib/modules/$module" || setup_failed "insmod $module"
done </etc/momenta-vm/modules

# vcan0: a new vcan has MTU 72 (CAN FD frames accepted); vcan1: classic CAN only (MTU 16),
# so a driver's FD-on-classic-bus error path can be tested.
bring_up() {  # bring_up IFACE MTU
  ip link add dev "$1" type vcan || setup_failed "ip link add dev $1 type vcan"
  ip link set "$1" mtu "$2" || setup_failed "ip link set $1 mtu $2"
  ip link set up "$1" || setup_failed "ip link set up $1"
  actual="$(cat "/sys/class/net/$1/mtu")"
  [ "$actual" = "$2" ] || setup_failed "$1 has MTU $actual, expected $2"
  echo "momenta-vm: $1 up, mtu $actual"
}
bring_up vcan0 72
bring_up vcan1 16

if [ ! -f /tests/run.sh ]; then
  echo "momenta-vm: init: no /tests/run.sh (tools/vm/run.sh must be given a run.sh driver)"
  print_marker 127
fi
cd /tests || setup_failed "cannot enter /tests"
export MOMENTA_VM=1 HOME=/tmp
sh /tests/run.sh
print_marker $?
