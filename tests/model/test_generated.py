"""The checked-in generated kinematics are exactly what tools/gen_eom.py produces (deterministic)."""
import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_regenerating_reproduces_checked_in_module(tmp_path):
    spec = importlib.util.spec_from_file_location("gen_eom", ROOT / "tools/gen_eom.py")
    gen = importlib.util.module_from_spec(spec)
    sys.modules["gen_eom"] = gen
    spec.loader.exec_module(gen)
    out = gen.generate(tmp_path)
    checked_in = ROOT / "observer/model/generated/kinematics_gen.py"
    assert out.read_bytes() == checked_in.read_bytes()
