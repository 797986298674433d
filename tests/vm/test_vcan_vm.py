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
    fsdevs = {a.split(",")[1]: a for a, b in zip(cmd[1:], cmd) if b == "-fsdev"}
    assert set(fsdevs) == {"id=hostroot", "id=vmout", "id=vmcache"}
    root = fsdevs["id=hostroot"]
    assert "path=/," in root and "readonly=on" in root and "multidevs=remap" in root
    assert f"path={tmp_path}," in fsdevs["id=vmout"] and "readonly" not in fsdevs["id=vmout"]
    assert "readonly" not in fsdevs["id=vmcache"]
    assert cmd.count("virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot") == 1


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


# -- run-integration's checks, on frame logs made here (no VM): each passes on a correct bus
# -- record and fails on a broken one.

@pytest.fixture(scope="module")
def ri():
    return _load_run_integration()


@pytest.fixture()
def bus_record(tmp_path, ri):
    """A work dir as the VM leaves it, for 50 ms of log: CSV, expected frames, and a candump log
    holding those frames plus 10 status frames whose CRC the foundation's crc8_j1850 computed."""
    import cantools
    from observer.io.csvlog import read_log, write_log
    from observer.io.dbc import crc8_j1850
    from observer.io.replay import encode_log, write_candump
    from observer.io.synthetic import synthetic_log

    write_log(tmp_path / ri.CSV_NAME, synthetic_log(0.05, seed=3))
    plan = encode_log(read_log(tmp_path / ri.CSV_NAME))
    write_candump(plan, tmp_path / ri.EXPECTED_NAME, channel="vcan0", t0=1000.0)
    status = cantools.database.load_file(str(ri.OBSERVER_DBC)).get_message_by_name("OBS_STATUS")
    lines = (tmp_path / ri.EXPECTED_NAME).read_text().splitlines()
    for k in range(10):
        values = {s.name: 0 for s in status.signals}
        values.update(obs_alive_counter=(k + 14) % 16, obs_state=1, obs_bad_frames=k)
        data = bytearray(status.encode(values))
        data[0] = crc8_j1850(bytes(data[1:]))
        lines.insert(5 * k + 3, f"(1000.{k:06d}) vcan0 {status.frame_id:03X}#{data.hex().upper()}")
    (tmp_path / ri.CANDUMP_NAME).write_text("\n".join(lines) + "\n")
    return tmp_path


def _edit_candump(work, ri, fn):
    path = work / ri.CANDUMP_NAME
    path.write_text("\n".join(fn(path.read_text().splitlines())) + "\n")


def test_crc8_agrees_with_the_foundation_implementation(ri):
    import random
    from observer.io.dbc import crc8_j1850
    rng = random.Random(5)
    for _ in range(200):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 9)))
        assert ri.crc8_sae_j1850(data) == crc8_j1850(data)


def test_checks_pass_on_a_correct_bus_record(bus_record, ri):
    for check in (ri.check_no_drops, ri.check_every_replayed_frame, ri.check_cantools_matches_csv,
                  ri.check_alive_counter, ri.check_crc):
        ok, detail = check(bus_record)
        assert ok, (check.__name__, detail)
    ok, detail = ri.check_cantools_matches_csv(bus_record)
    assert "40 samples" in detail


def test_a_lost_replayed_frame_is_caught(bus_record, ri):
    _edit_candump(bus_record, ri, lambda ls: [l for i, l in enumerate(ls) if i != 20])
    assert not ri.check_every_replayed_frame(bus_record)[0]
    assert not ri.check_cantools_matches_csv(bus_record)[0]


def test_a_changed_data_byte_is_caught(bus_record, ri):
    def flip(lines):
        i = next(i for i, l in enumerate(lines) if " 112#" in l)     # LOG_SUSPENSION
        head, data = lines[i].split("#")
        lines[i] = head + "#" + data[:2] + ("00" if data[2:4] != "00" else "FF") + data[4:]
        return lines
    _edit_candump(bus_record, ri, flip)
    assert not ri.check_every_replayed_frame(bus_record)[0]
    ok, detail = ri.check_cantools_matches_csv(bus_record)
    assert not ok and "fork_mm" in detail


def test_candump_drop_report_fails_the_drop_check(bus_record, ri):
    _edit_candump(bus_record, ri, lambda ls: ls + ["DROPCOUNT: dropped 2 CAN frames on 'vcan0' socket (total drops 2)"])
    assert not ri.check_no_drops(bus_record)[0]


def test_alive_counter_jump_and_bad_crc_are_caught(bus_record, ri):
    status_id = "201#"

    def drop_one_status(lines):
        idx = [i for i, l in enumerate(lines) if status_id in l]
        return [l for i, l in enumerate(lines) if i != idx[4]]
    _edit_candump(bus_record, ri, drop_one_status)
    ok, detail = ri.check_alive_counter(bus_record)
    assert not ok and "jump" in detail
    assert ri.check_crc(bus_record)[0]

    def corrupt(lines):
        i = next(i for i, l in enumerate(lines) if status_id in l)
        head, data = lines[i].split("#")
        lines[i] = head + "#" + data[:-2] + f"{int(data[-2:], 16) ^ 0x01:02X}"
        return lines
    _edit_candump(bus_record, ri, corrupt)
    ok, detail = ri.check_crc(bus_record)
    assert not ok and "1 of 9 bad" in detail


def test_payload_falls_back_to_the_synthetic_log_when_simulate_runs_too_long(tmp_path, ri, monkeypatch):
    """The host simulates a whole scenario to keep its first seconds: a bound keeps CI's time bounded."""
    real_run = subprocess.run

    def run(cmd, *args, **kwargs):
        if "simulate" in cmd:
            assert kwargs.get("timeout") == ri.PAYLOAD_SIM_TIMEOUT_S
            raise subprocess.TimeoutExpired(cmd, kwargs["timeout"])
        return real_run(cmd, *args, **kwargs)

    monkeypatch.setattr(ri, "has_simulate", lambda: True)
    monkeypatch.setattr(ri.subprocess, "run", run)
    how = ri.make_payload(tmp_path, 0.05)
    assert how.startswith("observer.io.synthetic.synthetic_log")
    assert (tmp_path / ri.CSV_NAME).is_file() and (tmp_path / ri.EXPECTED_NAME).stat().st_size > 0
