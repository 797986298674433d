#!/usr/bin/env python3
"""Run a command inside a small QEMU VM that has real SocketCAN (vcan0).

The development machine's kernel has no AF_CAN; Debian's kernel (package linux-image-amd64) has the
whole CAN stack as modules. This tool:

1. builds a tiny initramfs (cached under the temp dir) from busybox-static, the guest init
   (``init.sh`` beside this file) and the installed Debian kernel's modules: virtio_ring, virtio,
   virtio_pci_modern_dev, virtio_pci_legacy_dev, virtio_pci, netfs, fscache, 9pnet, 9pnet_virtio, 9p
   (to mount the host root), then can-dev, vcan, can, can-raw (dependencies before dependants);
2. boots ``qemu-system-x86_64`` with software emulation (TCG: KVM hangs at boot on this machine),
   ``-cpu max`` (numpy's wheels need instructions the default CPU model lacks), ``-nographic``, no
   network device; the host's ``/`` is the guest's root, read-only over virtio-9p, and a second,
   writable 9p share (the *output directory*) carries results out;
3. in the guest: mounts and chroots into the host root, creates and raises vcan0 with
   ``tools/setup-vcan.sh``, runs the command in the caller's working directory, with the caller's
   Python first on PATH, and writes its exit status to the share; then powers off;
4. on the host: prints the command's output (serial console, stdout and stderr merged), leaves its
   files in the output directory and exits with the command's status.

Inside the guest: ``$VCAN_VM_OUT`` (= ``/run/vcan_vm``) is the writable share; numba's cache
(``$NUMBA_CACHE_DIR``) is on a third share that persists between boots; ``$TMPDIR``
(= ``/run/tmp``) and ``$HOME`` (``/run/home``) are on a tmpfs; the rest of the host's file system,
``/tmp`` included, is visible read-only at the same paths. ``$VCAN_VM_GUEST`` is ``1``.

Exit status: the command's status; 124 if the overall timeout expired; 125 if the VM failed before
the command could report (boot, mounts, modules); 2 for bad usage or a missing package.

Example::

    tools/vcan_vm/vcan_vm.py -- sh -c 'ip link show vcan0 && cansend vcan0 123#DEADBEEF'
"""

from __future__ import annotations

import argparse
import hashlib
import os
import platform
import re
import shlex
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
INIT_SCRIPT = HERE / "init.sh"
SETUP_VCAN = REPO / "tools" / "setup-vcan.sh"

#: Loaded in this order before the host root is mounted (each after its dependencies).
ROOT_MODULES = (
    "virtio_ring", "virtio", "virtio_pci_modern_dev", "virtio_pci_legacy_dev", "virtio_pci",
    "netfs", "fscache", "9pnet", "9pnet_virtio", "9p",
)
#: Loaded after the root is mounted; vcan needs can-dev, can-raw needs can.
CAN_MODULES = ("can-dev", "vcan", "can", "can-raw")

GUEST_OUT = "/run/vcan_vm"          # where init.sh mounts the results share
GUEST_CACHE = "/run/vcan_vm_cache"  # where init.sh mounts the persistent cache share
JOB_DIR = ".job"                    # inside the share: job.sh, status
BEGIN_MARK = "@@VCAN_VM_BEGIN@@"
END_RE = re.compile(r"vcan_vm\[([0-9.]+)s\]: VCAN_VM_END status=(\d+)")
FATAL_RE = re.compile(r"VCAN_VM_FATAL (.*)")
UPTIME_RE = re.compile(r"vcan_vm\[([0-9.]+)s\]: (.*)")

EXIT_TIMEOUT = 124
EXIT_VM_FAILED = 125
EXIT_USAGE = 2


class VmError(RuntimeError):
    """The VM could not be built or booted (missing package, kernel, module)."""


# ----------------------------------------------------------------------------------------------
# Kernel and modules
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Kernel:
    version: str
    image: Path
    modules_dir: Path


def find_kernel(version: str | None = None) -> Kernel:
    """The newest installed kernel image that has a matching /lib/modules tree (Debian layout)."""
    candidates = []
    for image in Path("/boot").glob("vmlinuz-*"):
        ver = image.name[len("vmlinuz-"):]
        mods = Path("/lib/modules") / ver
        if (mods / "modules.dep").is_file() and (version is None or ver == version):
            candidates.append(Kernel(ver, image, mods))
    if not candidates:
        raise VmError("no kernel image with modules in /boot and /lib/modules"
                      + (f" for version {version}" if version else "")
                      + ": apt-get install linux-image-amd64")
    return max(candidates, key=lambda k: _version_key(k.version))


def _version_key(ver: str) -> tuple:
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"[.-]", ver))


def _module_paths(kernel: Kernel) -> dict[str, Path]:
    """Map module name (dashes and underscores equivalent) -> .ko path, from modules.dep."""
    paths = {}
    for line in (kernel.modules_dir / "modules.dep").read_text().splitlines():
        rel = line.split(":", 1)[0]
        base = Path(rel).name
        name = base.split(".ko", 1)[0]
        paths[name.replace("-", "_")] = kernel.modules_dir / rel
    return paths


def _read_module(path: Path) -> bytes:
    """The module's ELF bytes; Debian ships plain .ko, other distributions .ko.xz or .ko.zst."""
    if path.suffix == ".ko":
        return path.read_bytes()
    if path.suffix == ".xz":
        import lzma
        return lzma.decompress(path.read_bytes())
    if path.suffix == ".zst":
        if not shutil.which("zstd"):
            raise VmError(f"{path} is zstd-compressed and no zstd program is installed")
        return subprocess.run(["zstd", "-dc", str(path)], check=True, capture_output=True).stdout
    if path.suffix == ".gz":
        import gzip
        return gzip.decompress(path.read_bytes())
    raise VmError(f"unknown module compression: {path}")


def find_busybox() -> Path:
    for cand in ("/bin/busybox", "/usr/bin/busybox"):
        p = Path(cand)
        if p.is_file() and _is_static_elf(p):
            return p
    raise VmError("no statically linked busybox: apt-get install busybox-static")


def _is_static_elf(path: Path) -> bool:
    """True if the ELF file has no PT_INTERP program header (no dynamic loader needed)."""
    with path.open("rb") as f:
        head = f.read(64)
        if head[:4] != b"\x7fELF" or head[4] != 2:          # 64-bit ELF only
            return False
        phoff, = struct.unpack_from("<Q", head, 32)
        phentsize, phnum = struct.unpack_from("<HH", head, 54)
        f.seek(phoff)
        table = f.read(phentsize * phnum)
    return all(struct.unpack_from("<I", table, i * phentsize)[0] != 3 for i in range(phnum))


# ----------------------------------------------------------------------------------------------
# initramfs (cpio "newc", written directly: no cpio program needed)
# ----------------------------------------------------------------------------------------------

class _Cpio:
    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.ino = 1

    def _entry(self, name: str, mode: int, data: bytes = b"", rdev: tuple[int, int] = (0, 0)) -> None:
        nameb = name.encode() + b"\0"
        fields = (self.ino, mode, 0, 0, 2 if mode & 0o040000 else 1, 0, len(data), 0, 0,
                  rdev[0], rdev[1], len(nameb), 0)
        self.ino += 1
        hdr = b"070701" + b"".join(b"%08X" % v for v in fields)
        self.parts.append(hdr + nameb + b"\0" * (-(len(hdr) + len(nameb)) % 4))
        self.parts.append(data + b"\0" * (-len(data) % 4))

    def dir(self, name: str) -> None:
        self._entry(name, 0o040755)

    def file(self, name: str, data: bytes, mode: int = 0o644) -> None:
        self._entry(name, 0o100000 | mode, data)

    def symlink(self, name: str, target: str) -> None:
        self._entry(name, 0o120777, target.encode())

    def chardev(self, name: str, major: int, minor: int) -> None:
        self._entry(name, 0o020600, rdev=(major, minor))

    def finish(self) -> bytes:
        self.ino = 0
        self._entry("TRAILER!!!", 0)
        return b"".join(self.parts)


def cache_dir() -> Path:
    d = Path(tempfile.gettempdir()) / f"vcan_vm-{os.getuid()}"
    d.mkdir(mode=0o700, exist_ok=True)
    return d


def build_initramfs(kernel: Kernel, *, rebuild: bool = False) -> Path:
    """Build (or reuse from the cache) the initramfs for ``kernel``; returns its path."""
    busybox = find_busybox()
    mod_paths = _module_paths(kernel)
    wanted = ROOT_MODULES + CAN_MODULES
    missing = [m for m in wanted if m.replace("-", "_") not in mod_paths]
    if missing:
        raise VmError(f"kernel {kernel.version} has no module(s) {', '.join(missing)}")
    sources = [INIT_SCRIPT, busybox] + [mod_paths[m.replace("-", "_")] for m in wanted]
    key = hashlib.sha256()
    key.update(kernel.version.encode())
    for src in sources:
        st = src.stat()
        key.update(f"{src}:{st.st_size}:{st.st_mtime_ns}\n".encode())
    key.update(INIT_SCRIPT.read_bytes())
    out = cache_dir() / f"initramfs-{kernel.version}-{key.hexdigest()[:16]}.cpio"
    if out.is_file() and not rebuild:
        return out

    cpio = _Cpio()
    for d in ("bin", "dev", "proc", "sys", "newroot", "lib", "lib/modules"):
        cpio.dir(d)
    cpio.chardev("dev/console", 5, 1)
    cpio.chardev("dev/null", 1, 3)
    cpio.file("bin/busybox", busybox.read_bytes(), 0o755)
    applets = subprocess.run([str(busybox), "--list"], check=True, capture_output=True,
                             text=True).stdout.split()
    for applet in applets:
        if applet != "busybox":
            cpio.symlink(f"bin/{applet}", "busybox")
    for m in wanted:
        cpio.file(f"lib/modules/{m}.ko", _read_module(mod_paths[m.replace("-", "_")]))
    cpio.file("modules.order", ("\n".join(ROOT_MODULES) + "\n").encode())
    cpio.file("modules.can", ("\n".join(CAN_MODULES) + "\n").encode())
    cpio.file("init", INIT_SCRIPT.read_bytes(), 0o755)
    tmp = out.with_suffix(f".tmp{os.getpid()}")
    tmp.write_bytes(cpio.finish())
    tmp.replace(out)
    return out


# ----------------------------------------------------------------------------------------------
# Job and boot
# ----------------------------------------------------------------------------------------------

def guest_path() -> str:
    """PATH for the guest: the caller's real Python first (pyenv shims are slow scripts), then
    the directories of the caller's PATH that are not shims, then the system directories."""
    dirs = [str(Path(sys.executable).parent)]
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if d and "shims" not in Path(d).parts and d not in dirs:
            dirs.append(d)
    for d in ("/usr/local/sbin", "/usr/local/bin", "/usr/sbin", "/usr/bin", "/sbin", "/bin"):
        if d not in dirs:
            dirs.append(d)
    return ":".join(dirs)


def write_job(out_dir: Path, command: list[str], *, cwd: str, interfaces: list[str],
              env: dict[str, str]) -> None:
    job = out_dir / JOB_DIR
    job.mkdir(parents=True, exist_ok=True)
    (job / "status").unlink(missing_ok=True)
    guest_env = {
        "PATH": guest_path(),
        "HOME": "/run/home",
        "LANG": "C.UTF-8",
        "TMPDIR": "/run/tmp",
        "PYTHONDONTWRITEBYTECODE": "1",      # the root is read-only
        "PYTHONUNBUFFERED": "1",             # output interleaves in order on the console
        # numba compiles slowly on the emulated CPU: keep its cache across boots (cache share).
        "NUMBA_CACHE_DIR": f"{GUEST_CACHE}/numba",
        "MPLBACKEND": "Agg",
        "VCAN_VM_GUEST": "1",
        "VCAN_VM_OUT": GUEST_OUT,
        **env,
    }
    lines = ["# written by tools/vcan_vm/vcan_vm.py; run by the guest's /init, chrooted", "set -e"]
    lines += [f"export {k}={shlex.quote(v)}" for k, v in guest_env.items()]
    lines.append('mkdir -p "$HOME"')
    lines.append(f"echo {BEGIN_MARK}")     # from here on the host shows the output
    for iface in interfaces:
        lines.append(f"sh {shlex.quote(str(SETUP_VCAN))} {shlex.quote(iface)} > /dev/null")
    lines.append(f"cd {shlex.quote(cwd)}")
    lines.append("set +e")
    lines.append("exec " + shlex.join(command))
    (job / "job.sh").write_text("\n".join(lines) + "\n")


def guest_cache_dir() -> Path:
    """Host directory behind the guest's persistent cache share (numba cache of the guest CPU)."""
    d = cache_dir() / "guest-cache"
    d.mkdir(exist_ok=True)
    return d


def qemu_command(kernel: Kernel, initramfs: Path, out_dir: Path, *, memory_mb: int,
                 smp: int, guest_cache: Path | None = None) -> list[str]:
    qemu = shutil.which("qemu-system-x86_64")
    if qemu is None:
        raise VmError("qemu-system-x86_64 not found: apt-get install qemu-system-x86")
    append = "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init"
    return [
        qemu,
        "-machine", "pc,accel=tcg",      # software emulation: KVM hangs at boot here
        "-cpu", "max",
        "-smp", str(smp),
        "-m", str(memory_mb),
        "-nographic", "-nodefaults", "-no-user-config",
        "-serial", "stdio", "-monitor", "none",
        "-nic", "none",                  # no network device at all
        "-no-reboot",
        "-kernel", str(kernel.image),
        "-initrd", str(initramfs),
        "-append", append,
        "-fsdev", "local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap",
        "-device", "virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot",
        "-fsdev", f"local,id=vmout,path={out_dir},security_model=none,multidevs=remap",
        "-device", "virtio-9p-pci,fsdev=vmout,mount_tag=vmout",
        "-fsdev", f"local,id=vmcache,path={guest_cache or guest_cache_dir()},security_model=none,"
                  "multidevs=remap",
        "-device", "virtio-9p-pci,fsdev=vmcache,mount_tag=vmcache",
    ]


@dataclass
class Result:
    status: int                    # the command's status, or EXIT_TIMEOUT / EXIT_VM_FAILED
    boot_s: float | None           # guest uptime when the command started
    command_s: float | None        # guest uptime from command start to its end
    wall_s: float                  # host wall time, qemu start to exit
    console_log: Path


def run_in_vm(command: list[str], *, out_dir: Path, timeout_s: float = 600.0,
              cwd: str | None = None, interfaces: tuple[str, ...] = ("vcan0",),
              env: dict[str, str] | None = None, memory_mb: int = 2048, smp: int = 1,
              echo=None, kernel_version: str | None = None) -> Result:
    """Boot the VM, run ``command`` in it, return its status and timings.

    ``echo(line)`` receives every line of the command's output as it arrives (default: print).
    The full serial console, boot messages included, is saved to ``out_dir/.job/console.log``.
    """
    echo = echo or (lambda line: print(line, flush=True))
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    cwd = cwd or os.getcwd()
    kernel = find_kernel(kernel_version)
    initramfs = build_initramfs(kernel)
    write_job(out_dir, command, cwd=cwd, interfaces=list(interfaces), env=env or {})
    console_log = out_dir / JOB_DIR / "console.log"
    cmd = qemu_command(kernel, initramfs, out_dir, memory_mb=memory_mb, smp=smp)

    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    state = {"in_command": False, "boot_s": None, "end_s": None, "fatal": None}
    last_uptime = [0.0]

    def pump() -> None:
        with console_log.open("w") as log:
            for raw in proc.stdout:
                line = raw.decode(errors="replace").rstrip("\r\n").replace("\r", "")
                log.write(line + "\n")
                log.flush()
                m = UPTIME_RE.search(line)
                if m:
                    last_uptime[0] = float(m.group(1))
                end = END_RE.search(line)
                if end:
                    state["in_command"] = False
                    state["end_s"] = float(end.group(1))
                    continue
                fatal = FATAL_RE.search(line)
                if fatal:
                    state["fatal"] = fatal.group(1)
                if BEGIN_MARK in line:
                    state["in_command"] = True
                    state["boot_s"] = last_uptime[0]
                    continue
                if state["in_command"]:
                    echo(line)

    reader = threading.Thread(target=pump, daemon=True)
    reader.start()
    try:
        proc.wait(timeout=timeout_s)
        timed_out = False
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        timed_out = True
    reader.join(timeout=5)
    wall_s = time.monotonic() - t0

    status_file = out_dir / JOB_DIR / "status"
    if timed_out:
        status = EXIT_TIMEOUT
        print(f"vcan_vm: overall timeout of {timeout_s:.0f} s expired; VM killed "
              f"(console: {console_log})", file=sys.stderr)
    elif status_file.is_file():
        status = int(status_file.read_text().strip())
    else:
        status = EXIT_VM_FAILED
        why = state["fatal"] or f"qemu exited with {proc.returncode} before the command reported"
        print(f"vcan_vm: VM failed: {why}\n--- console ({console_log}) ---\n"
              + console_log.read_text()[-4000:], file=sys.stderr)
    boot_s = state["boot_s"]
    command_s = (state["end_s"] - boot_s) if (boot_s is not None and state["end_s"]) else None
    return Result(status, boot_s, command_s, wall_s, console_log)


# ----------------------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="vcan_vm.py",
        description="Run COMMAND inside a QEMU VM with real SocketCAN (vcan0 up); exit with its "
                    "status (124 timeout, 125 VM failure).",
        epilog="Inside: $VCAN_VM_OUT is the writable share (= --out on the host); the host root "
               "is read-only; $TMPDIR (/run/tmp) is a tmpfs.")
    ap.add_argument("--out", type=Path, default=None,
                    help="host directory shared writable with the guest (default: a new temp dir, "
                         "kept and printed)")
    ap.add_argument("--timeout", type=float, default=600.0, help="overall timeout, s (600)")
    ap.add_argument("--interface", action="append", default=None, metavar="NAME",
                    help="vcan interface to create (repeatable; default vcan0)")
    ap.add_argument("--copy-in", action="append", default=[], type=Path, metavar="FILE",
                    help="copy FILE into the share before boot (the guest sees it in $VCAN_VM_OUT)")
    ap.add_argument("--env", action="append", default=[], metavar="K=V",
                    help="extra environment variable for the command")
    ap.add_argument("--memory", type=int, default=2048, help="guest memory, MiB (2048)")
    ap.add_argument("--smp", type=int, default=1, help="guest CPUs (1)")
    ap.add_argument("--rebuild", action="store_true", help="rebuild the cached initramfs")
    ap.add_argument("--build-only", action="store_true",
                    help="build the initramfs, print its path and exit")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="-- COMMAND [ARGS...]")
    args = ap.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if platform.machine() != "x86_64":
        print("vcan_vm: only x86_64 hosts are supported", file=sys.stderr)
        return EXIT_USAGE
    try:
        if args.build_only or args.rebuild:
            path = build_initramfs(find_kernel(), rebuild=args.rebuild)
            print(path)
            if args.build_only:
                return 0
        if not command:
            ap.error("no command given (use: vcan_vm.py [options] -- COMMAND ...)")
        env = {}
        for kv in args.env:
            k, sep, v = kv.partition("=")
            if not sep or not k:
                ap.error(f"--env expects K=V, got {kv!r}")
            env[k] = v
        out = args.out or Path(tempfile.mkdtemp(prefix="vcan_vm-out-", dir=cache_dir()))
        out.mkdir(parents=True, exist_ok=True)
        for f in args.copy_in:
            shutil.copy2(f, out / f.name)
        res = run_in_vm(command, out_dir=out, timeout_s=args.timeout,
                        interfaces=tuple(args.interface or ["vcan0"]), env=env,
                        memory_mb=args.memory, smp=args.smp)
    except VmError as exc:
        print(f"vcan_vm: {exc}", file=sys.stderr)
        return EXIT_USAGE
    boot = f"{res.boot_s:.1f}" if res.boot_s is not None else "?"
    cmd_t = f"{res.command_s:.1f}" if res.command_s is not None else "?"
    print(f"vcan_vm: status {res.status}; boot {boot} s, command {cmd_t} s (guest clock), "
          f"wall {res.wall_s:.1f} s; files in {out}", file=sys.stderr)
    return res.status


if __name__ == "__main__":
    sys.exit(main())
