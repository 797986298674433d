"""Lateral plant causes (observer/discovery/causes_lateral.py): rider_lean from the steady-turn balance.

The synthetic logs (synth.make_lap_log(rider_lean_m_per_rad=k)) are made independently of the module's
inverse: the stadium rider fixes the path (speed, yaw rate), and the bike's roll is SOLVED
(synth.balanced_lean) from the geometry phi = phi_R + theta (phi_R = atan(v psi' / g) the resultant's
lean, theta the resultant's angle in the bike frame) together with the moment balance about the
wheelbase line (eq. 4.8 plus the wheels' gyroscopic couple) for a planted hang-off A_y = -k phi. The
accelerometers then read |f| (sin theta, cos theta) and the wheels turn on their leaned rolling radii.
The cause must recover k from that log alone (roll from the log, not given).
"""
from __future__ import annotations

import numpy as np
import pytest

from observer.discovery import causes_lateral as cl
from observer.discovery.pipeline import diagnose_logs

from .synth import R_FRONT, R_REAR, make_lap_log


def lean_log(k_m_per_rad: float, seed: int = 0):
    log, _ = make_lap_log(n_laps=5.0, seed=seed, v_corner=17.0, rider_lean_m_per_rad=k_m_per_rad,
                          leaned_wheels=True)  # 26, 44 deg
    return log


def run(log):
    return diagnose_logs([log], use_observer=False, causes=["rider_lean"]).as_dict()


@pytest.mark.parametrize("k", [0.05, -0.04])
def test_rider_lean_is_found_with_its_hang_off(k):
    d = run(lean_log(k, seed=1))
    assert d["verdict"] == "effects_found", d["rejected"]
    f = d["findings"][0]
    assert f["cause"] == "rider_lean"
    assert abs(f["parameters"]["m_per_rad"] - k) <= 0.1 * abs(k), f
    g = f["gain"]
    assert g["heldout"] and g["after"] < 0.5 * g["before"] and g["p_value"] <= 0.05, g


def test_rider_on_the_centre_plane_is_clean():
    d = run(lean_log(0.0, seed=2))
    assert d["verdict"] == "clean", d["findings"]
    for r in d["rejected"]:
        if r["cause"] == "rider_lean":
            assert abs(r["parameters"]["m_per_rad"]) < 0.005, r


def test_gyroscopic_couple_is_the_clean_bias_of_eq_4_11():
    """Without the wheels' couple, eq. 4.11 reads a rider on the centre plane as hanging OUT by
    ~(sum I/r) / M_A sin(phi) cos(phi): the bias clean simulated laps showed (-0.014 m/rad)."""
    from observer.discovery.context import build_context
    from observer.discovery.settings import load_settings
    bike, st = cl.load_lateral()
    ctx = build_context([lean_log(0.0, seed=3)], load_settings())
    lc = ctx.logs[0]
    b = cl.steady_turn_balance(lc, ctx, bike, st)
    m = b.steady
    with_couple = b.body_a_offset_m(bike)[m]
    without = with_couple - bike.total_mass_kg / bike.body_a_mass_kg * b.gyro_y[m]
    k_with = -np.sum(b.roll[m] * with_couple) / np.sum(b.roll[m] ** 2)
    k_without = -np.sum(b.roll[m] * without) / np.sum(b.roll[m] ** 2)
    # couple / (M_M g) ~ (sum I/r) sin(phi) cos(phi) / M_M (a_c = g tan(phi), a_z ~ g / cos(phi)), regressed on phi
    phi = b.roll[m]
    shape = np.sum(np.sin(phi) * np.cos(phi) * phi) / np.sum(phi ** 2)
    expected = -(bike.spin_inertia_front_kgm2 / R_FRONT + bike.spin_inertia_rear_kgm2 / R_REAR) / bike.body_a_mass_kg * shape
    assert abs(k_with) < 0.003
    assert k_without == pytest.approx(expected, rel=0.25)


# ------------------------------------------------------------------------- tyre_lateral_grip (the refit)
def _toy_grip_provider(front_true: float, rear_true: float):
    """A stand-in observer whose cornering innovations vanish only with the tyres' true lateral-force scales:
    a front deficit shows as steering and yaw-rate error growing with |roll| (the understeer of Fig. 5.14),
    a rear deficit with the opposite sign and half the suspension response. rerun() takes the simulator's keys."""
    from observer.discovery import innovations as innov
    from observer.discovery.signals import lowpass

    def provider(columns, config_path):
        t = columns["t_s"]
        fs = 1.0 / np.median(np.diff(t))
        roll = lowpass(-np.arctan(columns["wz_radps"] * columns["wheel_rear_radps"] * R_REAR / 9.81), 1.0, fs)
        rng = np.random.default_rng(4)
        noise = {k: s * rng.standard_normal(len(t)) for k, s in
                 (("steer_stroke_mm", 0.1), ("fork_mm", 0.1), ("rear_stroke_mm", 0.1), ("wz_radps", 0.003),
                  ("wx_radps", 0.01))}

        def innovations(sf, sr):
            df, dr = (1 / sf - 1 / front_true), (1 / sr - 1 / rear_true)
            a = np.abs(roll)
            nu = {"steer_stroke_mm": noise["steer_stroke_mm"] - 3.0 * (df - 0.8 * dr) * a,
                  "fork_mm": noise["fork_mm"] + 1.0 * (df - 0.5 * dr) * a,
                  "rear_stroke_mm": noise["rear_stroke_mm"] + 0.5 * (df + dr) * a,
                  "wz_radps": noise["wz_radps"] + 0.05 * (df - dr) * np.sign(roll) * a,
                  "wx_radps": noise["wx_radps"] + 0.1 * df * a}
            return innov.Innovations(t_s=t, nu=nu, predicted={}, estimates={"roll_rad": roll},
                                     rerun=lambda p: innovations(sf * p.get("tyre_lateral_grip.front.scale", 1.0),
                                                                 sr * p.get("tyre_lateral_grip.rear.scale", 1.0)))
        return innovations(1.0, 1.0)
    return provider


@pytest.fixture
def grip_provider():
    from observer.discovery import innovations as innov
    yield innov.register_provider
    innov.register_provider(None)


@pytest.mark.parametrize("wheel,s", [("front", 0.85), ("rear", 0.8)])
def test_tyre_grip_refit_names_the_wheel_and_its_scale(grip_provider, wheel, s):
    log, _ = make_lap_log(4.2, seed=35)
    grip_provider(_toy_grip_provider(s if wheel == "front" else 1.0, s if wheel == "rear" else 1.0))
    cands = cl.tyre_grip_candidates(_ctx_with_innovations(log))
    assert len(cands) == 1
    c = cands[0]
    assert c.parameters["wheel"] == wheel and c.parameters["scale"] == pytest.approx(s, abs=0.01)
    assert c.practical
    assert np.sqrt(np.mean(c.e_after ** 2)) < 0.8 * np.sqrt(np.mean(c.e_before ** 2))   # held-out gain


def test_tyre_grip_refit_on_nominal_tyres_is_not_practical(grip_provider):
    log, _ = make_lap_log(4.2, seed=36)
    grip_provider(_toy_grip_provider(1.0, 1.0))
    (c,) = cl.tyre_grip_candidates(_ctx_with_innovations(log))
    assert abs(c.parameters["scale"] - 1.0) < 0.02 and not c.practical


def test_tyre_grip_without_observer_reruns_gives_nothing():
    log, _ = make_lap_log(4.2, seed=36)
    from observer.discovery.context import build_context
    from observer.discovery.settings import load_settings
    assert cl.tyre_grip_candidates(build_context([log], load_settings())) == []


def _ctx_with_innovations(log):
    from observer.discovery.context import build_context
    from observer.discovery.innovations import attach_innovations
    from observer.discovery.settings import load_settings
    ctx = build_context([log], load_settings())
    attach_innovations(ctx)
    return ctx
