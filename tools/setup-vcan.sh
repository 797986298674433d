#!/bin/sh
# Create and raise a virtual CAN interface for running motobs against SocketCAN.
#
#   sudo tools/setup-vcan.sh [IFACE] [TXQUEUELEN]      # defaults: vcan0 1000
#
# Idempotent: an existing interface is left in place and only (re)configured. The queue length
# matters: the logger replays 800 Hz x several frames per tick, and with the kernel default of 10
# an unpaced `motobs replay --max` gets ENOBUFS almost at once.
set -eu

IFACE="${1:-vcan0}"
TXQUEUELEN="${2:-1000}"

if [ "$(id -u)" -ne 0 ]; then
    echo "setup-vcan.sh: needs root (modprobe, ip link add): run it with sudo" >&2
    exit 1
fi
if ! command -v ip > /dev/null 2>&1; then
    echo "setup-vcan.sh: the 'ip' command is missing: install iproute2" >&2
    exit 1
fi

# The modules may be built in or already loaded (then modprobe is a no-op); fail only if the
# kernel really lacks vcan.
if [ ! -d /sys/module/vcan ]; then
    modprobe vcan || { echo "setup-vcan.sh: cannot load the vcan module (kernel without CAN?)" >&2; exit 1; }
fi
if [ ! -d /sys/module/can_raw ]; then
    modprobe can-raw || { echo "setup-vcan.sh: cannot load the can-raw module" >&2; exit 1; }
fi

if ! ip link show dev "$IFACE" > /dev/null 2>&1; then
    ip link add dev "$IFACE" type vcan
fi
ip link set dev "$IFACE" txqueuelen "$TXQUEUELEN"
ip link set dev "$IFACE" up
ip -details link show dev "$IFACE"
