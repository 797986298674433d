"""Linearisation and modes; external validation against the Whipple benchmark (Meijaard et al. 2007)."""
import json

import numpy as np
import pytest

from observer.model.linear_tyre import LinearTyreLaw
from observer.model import linearise as L

# ../shared/reference/meijaard2007_benchmark.md, Table 2
BENCH = {
    2: (2.68234517512745 + 1.68066296590675j, -3.07158645641514, -8.67387984831735),
    3: (1.70675605663975 + 2.31582447384325j, -2.63366137253667, -10.35101467245920),
    4: (0.41325331521125 + 3.07910818603206j, -1.42944427361326, -12.15861426576450),
    5: (-0.77534188219585 + 4.46486771378823j, -0.32286642900409, -14.07838969279820),
    6: (-1.52644486584142 + 5.87673060598709j, -0.00406690076970, -16.08537123098030),
    7: (-2.13875644258362 + 7.19525913329805j, 0.10268170574766, -18.15788466125262),
    8: (-2.69348683581097 + 8.46037971396931j, 0.14327879765713, -20.27940894394569),
}
V_WEAVE, V_CAPSIZE = 4.29238253634111, 6.02426201538837


@pytest.mark.parametrize("rigid", [False, True])
def test_meijaard_eigenvalues(meijaard, rigid):
    law = LinearTyreLaw(meijaard, rigid=rigid)
    for v, (weave, capsize, castering) in BENCH.items():
        res = L.modes(meijaard, law, float(v))
        for name, ref in (("weave", weave), ("capsize", capsize), ("castering", castering)):
            lam = L.named_eigenvalue(res, name)
            assert lam is not None, (v, name, res["named"])
            # 2 % of |lambda| (issue 4) everywhere, also capsize at 6 m/s (-0.004 1/s, next to its zero
            # crossing): the vertical tyre stiffness of the no-slip limit (1e9 N/m) leaves 0.09 % there
            assert abs(lam - ref) < 0.02 * abs(ref), (v, name, lam, ref)
            if name == "weave":
                assert lam.imag > 0


def test_meijaard_capsize_converges_in_the_no_slip_limit(meijaard):
    """The 6 m/s capsize error is O(1/k_z) of the vertical tyre stiffness (the tyre's compliance, not
    slip): it drops tenfold per decade of k_z and is ~1e-6 1/s by 1e9 N/m."""
    errs = []
    for kz in (1e7, 1e8):
        law = LinearTyreLaw(meijaard, rigid=True)
        for t in (law.front, law.rear):
            t.k_z = kz
        errs.append(abs(L.named_eigenvalue(L.modes(meijaard, law, 6.0), "capsize") - BENCH[6][1]))
    assert 5.0 < errs[0] / errs[1] < 20.0, errs
    assert errs[1] < 1e-4


def test_meijaard_critical_speeds(meijaard):
    law = LinearTyreLaw(meijaard)
    vw = L.critical_speed(meijaard, law, "weave", 3.5, 5.0)
    vc = L.critical_speed(meijaard, law, "capsize", 5.0, 7.0)
    assert vw == pytest.approx(V_WEAVE, rel=0.01)
    assert vc == pytest.approx(V_CAPSIZE, rel=0.01)


def test_cli_modes_json(tmp_path, meijaard):
    from observer.cli.main import main
    out = tmp_path / "m.json"
    rc = main(["analyze", "modes", "--bike", meijaard.file, "--speeds", "3,5", "--json", str(out),
               "--plot", str(tmp_path / "m.png")])
    assert rc == 0
    data = json.loads(out.read_text())
    assert [m["speed_mps"] for m in data["modes"]] == [3.0, 5.0]
    m5 = data["modes"][1]
    assert m5["roll_deg"] == 0.0
    assert {"weave", "capsize", "castering"} <= set(m5["named"])
    assert m5["named"]["capsize"][1] == 0.0
    lam = np.array(m5["eigenvalues"])
    assert lam.shape[1] == 2
    assert (tmp_path / "m.png").stat().st_size > 0


def test_steady_turn_balances(moto):
    """A steady turn on the motorcycle fixture with its linear tyres (suspension locked): the root finder
    meets all 11 equations; a right-hand turn (roll > 0) has negative yaw rate."""
    law = LinearTyreLaw(moto)
    model = L.ReducedModel(moto, law, locked=(1, 2))
    xr, extra, info = L.steady_state(model, 20.0, np.radians(30))
    assert info["residual"] < 1e-6
    # quasi-static balance: tan(effective lean) = v omega / g, the effective lean being that of the line
    # from the contact line to the mass centre (the torus crowns move the contacts inward: less than roll)
    from observer.model import kane
    q, u, _ = model.unpack(xr)
    mu, _ = kane.solve_mu(q, moto.p, 0.0)
    pos = kane.body_kinematics(q, np.zeros(11), moto.p, mu, 0.0)[1]
    com = moto.mass @ pos[1:7] / moto.total_mass_kg
    contact_y = 0.5 * (pos[7, 1] + pos[8, 1])
    lean_eff = np.arctan2(contact_y - com[1], com[2])
    assert lean_eff < np.radians(30)
    assert info["yaw_rate_radps"] == pytest.approx(-9.81 * np.tan(lean_eff) / 20.0, rel=0.05)


def test_cbr600rr_modes_with_mf62_and_force_modules():
    """The thesis bike with its MF 6.2 tyres and force modules: every mode of the thesis's root locus
    (7.8) is found from its shape at straight running, in the physical order of frequencies."""
    from pathlib import Path

    from observer.model.linearise import frequency_damping
    from observer.model.params import load_bike
    from observer.model.tyre_law import MF62TyreLaw

    bp = load_bike(Path(__file__).resolve().parents[2] / "configs/bikes/cbr600rr.yaml")
    law = MF62TyreLaw(bp)
    res = L.modes(bp, law, 30.0)
    assert res["steady"]["residual"] < 1e-8
    assert res["steady"]["drive_torque_Nm"] > 0                  # drive balances aero and rolling drag
    lam = {n: L.named_eigenvalue(res, n) for n in ("weave", "wobble", "capsize", "wheel_hop", "suspension")}
    assert all(v is not None for v in lam.values()), res["named"]
    f = {n: frequency_damping(v)[0] for n, v in lam.items()}
    assert f["suspension"] < f["wheel_hop"] and f["weave"] < f["wobble"]
    assert lam["capsize"].imag == 0.0
