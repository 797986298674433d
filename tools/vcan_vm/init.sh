#!/bin/busybox sh
# /init of the vcan_vm initramfs (PID 1 in the guest, busybox sh).
#
# 1. loads the virtio/9p modules listed in /modules.order (dependencies first),
# 2. mounts the host's root (9p tag "hostroot", read-only) on /newroot, the results share
#    (9p tag "vmout", writable) on /newroot/run/vcan_vm and the cache share (tag "vmcache",
#    writable, kept between runs) on /newroot/run/vcan_vm_cache,
# 3. loads the CAN modules, then runs /run/vcan_vm/.job/job.sh chrooted into the host root
#    (job.sh is written by vcan_vm.py: environment, vcan setup, the user's command),
# 4. writes the command's exit status to .job/status, syncs and powers off.
#
# Anything that goes wrong before the command runs ends in "VCAN_VM_FATAL" and a power-off
# without a status file: the host reports a VM failure rather than a command result.

export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev

say() { echo "vcan_vm[$(cut -d' ' -f1 /proc/uptime)s]: $*" > /dev/console; }

halt_vm() {
    sync
    poweroff -f
    # ACPI power-off unavailable: qemu runs with -no-reboot, so a reset ends it too.
    reboot -f
}

fatal() {
    say "VCAN_VM_FATAL $*"
    halt_vm
}

say "init started"
for mod in $(cat /modules.order); do
    insmod "/lib/modules/$mod.ko" || fatal "insmod $mod failed"
done

mkdir -p /newroot
# cache=loose: the host root is read-only and does not change during a run, so the guest may
# cache pages and metadata (Python imports stat and open thousands of files).
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=512000 hostroot /newroot \
    || fatal "cannot mount the host root over 9p"
for d in proc sys dev run; do
    [ -d "/newroot/$d" ] || fatal "host root has no /$d to mount over"
done
mount -t proc proc /newroot/proc
mount -t sysfs sys /newroot/sys
mount -t devtmpfs dev /newroot/dev
mkdir -p /newroot/dev/pts /newroot/dev/shm
mount -t devpts devpts /newroot/dev/pts
mount -t tmpfs -o mode=1777 shm /newroot/dev/shm
# The host's /tmp stays visible (read-only: a checkout may live there); the guest's writable
# scratch is /run/tmp (TMPDIR), on the tmpfs over /run.
mount -t tmpfs -o mode=755 run /newroot/run
mkdir -p /newroot/run/vcan_vm /newroot/run/tmp
chmod 1777 /newroot/run/tmp
# No page cache on the results share: what the guest writes must be on the host at power-off.
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 vmout /newroot/run/vcan_vm \
    || fatal "cannot mount the results share over 9p"
[ -f /newroot/run/vcan_vm/.job/job.sh ] || fatal "no .job/job.sh in the results share"
# Persistent guest cache (numba's compiled kernels for the emulated CPU), kept across boots.
mkdir -p /newroot/run/vcan_vm_cache
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 vmcache /newroot/run/vcan_vm_cache \
    || say "no cache share; numba compiles from scratch"

for mod in $(cat /modules.can); do
    insmod "/lib/modules/$mod.ko" || fatal "insmod $mod failed"
done
ip link set lo up

say "root mounted, CAN modules loaded; running job"
chroot /newroot /bin/sh /run/vcan_vm/.job/job.sh < /dev/null > /dev/console 2>&1
status=$?
echo "$status" > /newroot/run/vcan_vm/.job/status
say "VCAN_VM_END status=$status"
sync
umount /newroot/run/vcan_vm
umount /newroot/run/vcan_vm_cache 2> /dev/null
halt_vm
