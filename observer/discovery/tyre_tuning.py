"""The thesis's own discovery as a worked example (5.4.1, Figs. 5.14-5.16), at steady-turn level.

The thesis found the model's steady steering angle at full lean about 2 deg off the measured one
(Fig. 5.14), named the front tyre's lateral force as the cause, and re-fitted the Fy parameters by golden
section (bracket 0.5-1.5 x, tolerance 0.05, six passes) on the weighted steering and suspension error
(Table 5.5, Fig. 5.16). Until the full observer runs on logs (issue 7; then this goes through
innovations.refit_by_golden_section with the suspension channels), this module does the same with the
steady-turn kinematics of 7.5 and the real MF 6.2 tyres (observer/tyre), so that the cause, the
signature and the refit are exercised on the project's tyre files:

* equilibrium of a bike leaned at roll phi in a steady turn (point contacts, no rider lean): each tyre
  carries Fy_i = -Fz_i tan(phi) (ISO: a right turn, phi > 0, needs force to the right, Fy < 0) at camber
  gamma_i = phi; the slip angle alpha_i solves MF Fy(alpha_i, gamma_i, Fz_i) = Fy_i (bisection);
* turning geometry (7.5; ISO alpha = angle from wheel heading to contact velocity, CCW positive): for the
  chassis as a rigid body in the road plane, tan(delta' + alpha_F) = tan(alpha_R) + W kappa, with signed
  path curvature kappa = -g tan(phi) / v^2 (kappa < 0 turning right), so
      delta' = atan(tan(alpha_R) + W kappa) - alpha_F
  (checked against the thesis's 7.5 case: W = 1.3789 m, alpha_F, alpha_R, R = 43.98 m give
  delta' = -18.47e-3 rad);
* handlebar steer from the ground-plane steer (Cossalter): delta = delta' cos(phi) / cos(epsilon),
  caster epsilon.

Signature: steer error (measured - model) binned against roll (residuals.bin_by), an odd function of
roll (the model steers into the turn by a growing amount). Extension: the Table 5.5 parameters re-fitted
one by one by fitting.golden_section on the training laps' steering RMSE. Gain: held-out RMSE and the
lap-block bootstrap (significance.py). The suspension half of the thesis's error function needs the
full model and is not part of this steady-turn version.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from observer.config import config_path
from observer.discovery.fitting import tune_parameters
from observer.discovery.residuals import bin_by
from observer.discovery.significance import GainTest, block_bootstrap_gain, fit_percent

#: Table 5.5: the Fy parameters the thesis changed (front, then rear), in its order
TABLE_5_5_PARAMETERS: tuple[tuple[str, str], ...] = (
    ("front", "PCY1"), ("front", "PDY1"), ("front", "PEY1"), ("front", "PEY2"), ("front", "PEY4"),
    ("front", "PKY1"), ("front", "PKY2"), ("front", "PKY6"), ("front", "PVY3"),
    ("rear", "PKY2"), ("rear", "PKY6"),
)


@dataclass(frozen=True)
class SteadyTurnBike:
    """What the steady-turn steer model needs. Defaults: thesis values where given, else estimates."""

    mass_kg: float = 270.0            # bike and rider (4.5.5)
    front_load_fraction: float = 0.48  # estimate: sports bike with a crouched rider, ~48 % on the front
    wheelbase_m: float = 1.3789       # 7.5 (W in the turning-radius example)
    caster_rad: float = float(np.radians(24.0))   # CBR600RR caster (configs/bikes README example, 24 deg)
    gravity_mps2: float = 9.81


def _tyres(which: str):
    from observer.tyre.params import load_tir
    return (load_tir(config_path("tyres", f"dunlop_d211_front_{which}.tir")),
            load_tir(config_path("tyres", f"dunlop_d211_rear_{which}.tir")))


def _solve_alpha(tyre, fz, gamma, fy_target, vx, lo=-0.35, hi=0.35, iterations=26):
    """Slip angle giving Fy = fy_target (vectorised bisection to 1e-8 rad; Fy decreases with alpha here)."""
    from observer.tyre.mf62 import mf62_steady
    a = np.full(np.shape(fy_target), lo, dtype=float)
    b = np.full(np.shape(fy_target), hi, dtype=float)
    for _ in range(iterations):
        m = 0.5 * (a + b)
        fy = mf62_steady(tyre, fz, 0.0, m, gamma, vx)["fy"]
        above = fy > fy_target          # need more alpha (Fy falls with alpha)
        a = np.where(above, m, a)
        b = np.where(above, b, m)
    return 0.5 * (a + b)


def steady_steer_rad(front, rear, roll_rad: np.ndarray, speed_mps: np.ndarray,
                     bike: SteadyTurnBike = SteadyTurnBike()) -> np.ndarray:
    """Handlebar steer angle (rad, ISO: positive left) of the steady turn at roll and speed (module
    docstring)."""
    phi = np.asarray(roll_rad, float)
    v = np.asarray(speed_mps, float)
    w = bike.mass_kg * bike.gravity_mps2
    fz_f, fz_r = w * bike.front_load_fraction, w * (1 - bike.front_load_fraction)
    t = np.tan(phi)
    a_f = _solve_alpha(front, fz_f, phi, -fz_f * t, v)
    a_r = _solve_alpha(rear, fz_r, phi, -fz_r * t, v)
    kappa = -bike.gravity_mps2 * t / np.maximum(v, 1.0) ** 2
    d_ground = np.arctan(np.tan(a_r) + bike.wheelbase_m * kappa) - a_f
    return d_ground * np.cos(phi) / np.cos(bike.caster_rad)


@dataclass
class TuningResult:
    parameters_before: dict[str, float]
    parameters_after: dict[str, float]
    rmse_before_deg: float
    rmse_after_deg: float
    fit_before_pct: float
    fit_after_pct: float
    gain: GainTest
    signature_f: float
    signature_p: float
    steer_error_vs_roll_slope_deg_per_deg: float
    curves: dict | None = None     # roll, measured, model before/after (held-out laps), for plot_steer_vs_roll


def corner_laps(n_laps: int = 8, seed: int = 0):
    """(roll, speed, lap id) of the steady parts of a lap's corners (Nutts-Corner-like: a slow hairpin,
    medium and fast corners both ways), repeated with a rider's lap-to-lap variation."""
    rng = np.random.default_rng(seed)
    corners = [(-0.75, 16.0), (0.70, 25.0), (0.82, 33.0), (-0.60, 38.0), (0.85, 30.0), (0.45, 42.0), (-0.82, 28.0)]
    roll, speed, lap = [], [], []
    for k in range(n_laps):
        for phi, v in corners:
            ph = phi + np.linspace(-0.08, 0.08, 7) * np.sign(phi) + 0.02 * rng.standard_normal(7)   # <= 53 deg
            roll.append(ph)
            speed.append(v * (1 + 0.01 * rng.standard_normal(7)))
            lap.append(np.full(7, k))
    return np.concatenate(roll), np.concatenate(speed), np.concatenate(lap)


def thesis_tyre_case(n_laps: int = 8, seed: int = 0, steer_noise_deg: float = 0.05, passes: int = 6,
                     tol: float = 0.05, sweeps: int = 1) -> TuningResult:
    """5.4.1 end to end: 'measured' steer from a bike on the tuned tyres (Table 5.5), model on the initial
    tyres (Tables 5.1-5.4); signature, golden-section refit of the Table 5.5 parameters on the training
    laps (even), gain on the held-out laps (odd)."""
    rng = np.random.default_rng(seed + 1)
    roll, speed, lap = corner_laps(n_laps, seed)
    tuned_f, tuned_r = _tyres("tuned")
    init_f, init_r = _tyres("initial")
    measured = steady_steer_rad(tuned_f, tuned_r, roll, speed) + np.radians(steer_noise_deg) * rng.standard_normal(len(roll))
    train, held = lap % 2 == 0, lap % 2 == 1

    def model(params: dict[str, float], mask):
        f = init_f.replace(**{k.split(".")[1]: v for k, v in params.items() if k.startswith("front.")})
        r = init_r.replace(**{k.split(".")[1]: v for k, v in params.items() if k.startswith("rear.")})
        return steady_steer_rad(f, r, roll[mask], speed[mask])

    initial = {f"{w}.{k}": (init_f if w == "front" else init_r)[k] for w, k in TABLE_5_5_PARAMETERS}
    err0 = measured - model(initial, np.ones(len(roll), bool))
    sig = bin_by(np.degrees(err0[train]), np.degrees(roll[train]), 8)
    rmse = lambda p: float(np.sqrt(np.mean((measured[train] - model(p, train)) ** 2)))
    best, _ = tune_parameters(rmse, initial, rel_lo=0.5, rel_hi=1.5, tol=tol, passes=passes, sweeps=sweeps)
    e_b = measured[held] - model(initial, held)
    e_a = measured[held] - model(best, held)
    g = block_bootstrap_gain(np.degrees(e_b), np.degrees(e_a), lap[held])
    curves = {"roll_rad": roll[held], "measured_rad": measured[held], "before_rad": measured[held] - e_b,
              "after_rad": measured[held] - e_a}
    return TuningResult(initial, best, float(np.degrees(np.sqrt(np.mean(e_b ** 2)))),
                        float(np.degrees(np.sqrt(np.mean(e_a ** 2)))),
                        fit_percent(measured[held], measured[held] - e_b), fit_percent(measured[held], measured[held] - e_a),
                        g, sig.f_stat, sig.p_value, sig.slope, curves)


def plot_steer_vs_roll(res: TuningResult, path) -> None:
    """Figs. 5.14 and 5.16: steering angle against roll, measured and modelled, before and after."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    c = res.curves
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, key, title in ((axes[0], "before_rad", f"initial tyres (Tables 5.1-5.4), RMSE {res.rmse_before_deg:.2f} deg"),
                           (axes[1], "after_rad", f"after golden-section refit, RMSE {res.rmse_after_deg:.2f} deg")):
        ax.plot(np.degrees(c["roll_rad"]), np.degrees(c["measured_rad"]), ".", ms=4, label="measured (tuned tyres)")
        ax.plot(np.degrees(c["roll_rad"]), np.degrees(c[key]), "x", ms=4, label="model")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("roll, deg (positive: leaning right)")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("steering angle, deg (positive: left)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
