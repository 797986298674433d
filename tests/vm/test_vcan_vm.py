"""tools/vcan_vm: the initramfs builder, the integration test's helpers, the systemd unit, and (slow)
a real boot with a SocketCAN round trip on vcan0.

The full daemon integration (tools/vcan_vm/run-integration) is run by .ci/run directly, not here,
so CI boots it once.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
VM_DIR = REPO / "tools" / "vcan_vm"
sys.path.insert(0, str(VM_DIR))

import vcan_vm  # noqa: E402


def _load_run_integration():
    loader = importlib.machinery.SourceFileLoader("run_integration", str(VM_DIR / "run-integration"))
    spec = importlib.util.spec_from_loader("run_integration", loader)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["run_integration"] = mod      # dataclasses look their module up
    loader.exec_module(mod)
    return mod


def _parse_cpio(blob: bytes) -> dict[str, tuple[int, bytes]]:
    """name -> (mode, data) of a cpio newc archive (independent reader for the test)."""
    out, pos = {}, 0
    while True:
        assert blob[pos:pos + 6] == b"070701", f"bad cpio magic at {pos}"
        f = [int(blob[pos + 6 + 8 * i: pos + 14 + 8 * i], 16) for i in range(13)]
        mode, size, namesize = f[1], f[6], f[11]
        name_start = pos + 110
        name = blob[name_start:name_start + namesize - 1].decode()
        data_start = name_start + namesize + (-(110 + namesize) % 4)
        data = blob[data_start:data_start + size]
        pos = data_start + size + (-size % 4)
        if name == "TRAILER!!!":
            return out
        out[name] = (mode, data)


def _kernel_or_skip():
    try:
        kernel = vcan_vm.find_kernel()
        vcan_vm.find_busybox()
    except vcan_vm.VmError as exc:
        pytest.skip(f"VM packages not installed: {exc}")
    return kernel


def test_initramfs_has_init_busybox_and_modules_in_dependency_order():
    kernel = _kernel_or_skip()
    entries = _parse_cpio(vcan_vm.build_initramfs(kernel).read_bytes())
    assert entries["init"][1] == vcan_vm.INIT_SCRIPT.read_bytes()
    assert entries["init"][0] & 0o111
    assert entries["bin/busybox"][1] == vcan_vm.find_busybox().read_bytes()
    assert entries["bin/sh"] == (0o120777, b"busybox")
    assert entries["dev/console"][0] == 0o020600
    order = entries["modules.order"][1].decode().split()
    assert order == list(vcan_vm.ROOT_MODULES)
    can = entries["modules.can"][1].decode().split()
    assert can == list(vcan_vm.CAN_MODULES)
    # Every module is an ELF object, and each comes after the modules it depends on.
    deps = {}
    for line in (kernel.modules_dir / "modules.dep").read_text().splitlines():
        mod, _, rest = line.partition(":")
        name = lambda p: Path(p).name.split(".ko")[0].replace("-", "_")  # noqa: E731
        deps[name(mod)] = {name(p) for p in rest.split()}
    loaded: set[str] = set()
    for m in order + can:
        assert entries[f"lib/modules/{m}.ko"][1][:4] == b"\x7fELF"
        key = m.replace("-", "_")
        assert deps[key] <= loaded, f"{m} needs {deps[key] - loaded} first"
        loaded.add(key)


def test_initramfs_is_cached_and_rebuilt_on_demand():
    kernel = _kernel_or_skip()
    first = vcan_vm.build_initramfs(kernel)
    mtime = first.stat().st_mtime_ns
    assert vcan_vm.build_initramfs(kernel) == first
    assert first.stat().st_mtime_ns == mtime
    assert vcan_vm.build_initramfs(kernel, rebuild=True) == first


def test_job_script_sets_up_vcan_and_runs_the_command_in_cwd(tmp_path):
    vcan_vm.write_job(tmp_path, ["echo", "a b", "$HOME"], cwd="/work/x y", interfaces=["vcan0", "vcan1"],
                      env={"FOO": "1 2"})
    job = (tmp_path / ".job" / "job.sh").read_text()
    assert "export FOO='1 2'" in job
    assert f"sh {vcan_vm.SETUP_VCAN} vcan0" in job and f"sh {vcan_vm.SETUP_VCAN} vcan1" in job
    assert "cd '/work/x y'" in job
    assert job.rstrip().endswith("exec echo 'a b' '$HOME'")
    assert job.index(vcan_vm.BEGIN_MARK) < job.index("setup-vcan.sh")
    # Real Python first on PATH, never a pyenv shim.
    path = next(l for l in job.splitlines() if l.startswith("export PATH="))
    assert path.split("=", 1)[1].split(":")[0] == str(Path(sys.executable).parent)
    assert "shims" not in path


def test_qemu_command_has_no_network_no_kvm_and_a_readonly_root(tmp_path):
    kernel = _kernel_or_skip()
    if shutil.which("qemu-system-x86_64") is None:
        pytest.skip("qemu-system-x86 not installed")
    cmd = vcan_vm.qemu_command(kernel, tmp_path / "i.cpio", tmp_path, memory_mb=512, smp=1)
    joined = " ".join(cmd)
    assert "-nic none" in joined and "-cpu max" in joined and "accel=tcg" in joined
    assert "-enable-kvm" not in joined
    root = cmd[cmd.index("-fsdev") + 1]
    assert "path=/," in root and "readonly=on" in root and "multidevs=remap" in root
    out = cmd[len(cmd) - cmd[::-1].index("-fsdev")]
    assert f"path={tmp_path}," in out and "readonly" not in out


def test_crc8_sae_j1850_check_value_and_candump_parser(tmp_path):
    ri = _load_run_integration()
    assert ri.crc8_sae_j1850(b"123456789") == 0x4B
    assert ri.crc8_sae_j1850(b"") == 0x00
    log = tmp_path / "c.log"
    log.write_text("(1.500000) vcan0 100#0000007D\nDROPCOUNT: dropped 3 CAN frames on 'vcan0' socket\n"
                   "(1.500100) vcan0 12345678#DEADBEEF\n")
    frames, drops = ri.read_candump(log)
    assert [(f.t, f.arbitration_id, f.data) for f in frames] == [
        (1.5, 0x100, bytes.fromhex("0000007D")), (1.5001, 0x12345678, bytes.fromhex("DEADBEEF"))]
    assert len(drops) == 1


def test_systemd_unit_verifies_and_binds_to_the_interface():
    unit = REPO / "tools" / "systemd" / "motobs.service"
    text = unit.read_text()
    assert "BindsTo=sys-subsystem-net-devices-vcan0.device" in text
    assert "Restart=always" in text
    assert "--interface socketcan --channel vcan0" in text
    if shutil.which("systemd-analyze") is None:
        pytest.skip("systemd-analyze not installed")
    r = subprocess.run(["systemd-analyze", "verify", str(unit)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.slow
def test_vm_boots_and_carries_frames_on_vcan0(tmp_path):
    _kernel_or_skip()
    if shutil.which("qemu-system-x86_64") is None or shutil.which("candump") is None:
        pytest.skip("qemu-system-x86 / can-utils not installed")
    lines: list[str] = []
    script = ("candump -L -n 2 vcan0 > $VCAN_VM_OUT/dump.log & sleep 0.5; "
              "cansend vcan0 123#DEADBEEF; cansend vcan0 1ABCDEF0#0102; wait; "
              "ip -details link show vcan0; exit 7")
    res = vcan_vm.run_in_vm(["sh", "-c", script], out_dir=tmp_path, timeout_s=180, echo=lines.append)
    assert res.status == 7, (res, lines)
    dump = (tmp_path / "dump.log").read_text().split()
    assert dump[1::3] == ["vcan0", "vcan0"] and dump[2::3] == ["123#DEADBEEF", "1ABCDEF0#0102"]
    assert any("vcan0:" in l and "UP" in l for l in lines)
    assert any("qlen 1000" in l for l in lines)
