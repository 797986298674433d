"""Tyre characteristic plots (PNG), like the thesis's Figs. 5.2, 5.7 and 5.13. ISO-W signs.

``plot_all(params, out_dir, fz_n=...)`` writes:
  fx_kappa.png        Fx against kappa at alpha = 0, gamma = 0, three loads (Fig. 5.2a)
  fy_alpha.png        Fy against alpha at cambers 0..50 deg (Fig. 5.7; camber thrust at alpha = 0)
  camber_thrust.png   Fy(gamma) - Fy(0) against alpha (5.2.6)
  mz_alpha.png        Mz against alpha, and pneumatic trail t (Figs. 5.2d, 5.13)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from observer.tyre.mf62 import mf62_steady
from observer.tyre.params import TyreParams


def _figure():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_all(params: TyreParams, out_dir: str | Path, fz_n: float = 1500.0, vx_mps: float = 20.0,
             cambers_deg=(0, 10, 20, 30, 40, 50), mode: int = 121) -> list[Path]:
    plt = _figure()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = Path(params.path).stem
    written = []

    kappa = np.linspace(-0.5, 0.5, 401)
    fig, ax = plt.subplots(figsize=(6, 4))
    for fz in (0.5 * fz_n, fz_n, 1.5 * fz_n):
        ax.plot(kappa, mf62_steady(params, fz, kappa, 0.0, 0.0, vx_mps, mode=mode)["fx"], label=f"Fz {fz:.0f} N")
    ax.set(xlabel="slip ratio kappa", ylabel="Fx (N)", title=f"{name}: Fx(kappa), alpha = gamma = 0")
    ax.grid(True)
    ax.legend()
    written.append(_save(fig, out / "fx_kappa.png", plt))

    alpha = np.radians(np.linspace(-15, 15, 601))
    fig, ax = plt.subplots(figsize=(6, 4))
    fy0 = mf62_steady(params, fz_n, 0.0, alpha, 0.0, vx_mps, mode=mode)["fy"]
    for g in cambers_deg:
        ax.plot(np.degrees(alpha), mf62_steady(params, fz_n, 0.0, alpha, np.radians(g), vx_mps, mode=mode)["fy"],
                label=f"gamma {g} deg")
    ax.axhline(-fz_n * np.tan(np.radians(50)), color="k", lw=0.8, ls="--", label="-Fz tan 50 deg")
    ax.set(xlabel="slip angle alpha (deg)", ylabel="Fy (N)", title=f"{name}: Fy(alpha), Fz {fz_n:.0f} N")
    ax.grid(True)
    ax.legend(fontsize=8)
    written.append(_save(fig, out / "fy_alpha.png", plt))

    fig, ax = plt.subplots(figsize=(6, 4))
    for g in cambers_deg[1:]:
        fy = mf62_steady(params, fz_n, 0.0, alpha, np.radians(g), vx_mps, mode=mode)["fy"]
        ax.plot(np.degrees(alpha), fy - fy0, label=f"gamma {g} deg")
    ax.set(xlabel="slip angle alpha (deg)", ylabel="Fy(gamma) - Fy(0) (N)", title=f"{name}: camber thrust (5.2.6)")
    ax.grid(True)
    ax.legend(fontsize=8)
    written.append(_save(fig, out / "camber_thrust.png", plt))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    for g in (0, 25, 50):
        r = mf62_steady(params, fz_n, 0.0, alpha, np.radians(g), vx_mps, mode=mode)
        a1.plot(np.degrees(alpha), r["mz"], label=f"gamma {g} deg")
        a2.plot(np.degrees(alpha), r["t"] * 1000, label=f"gamma {g} deg")
    a1.set(ylabel="Mz (N m)", title=f"{name}: aligning moment and pneumatic trail\nFz {fz_n:.0f} N")
    a2.set(xlabel="slip angle alpha (deg)", ylabel="pneumatic trail t (mm)")
    for a in (a1, a2):
        a.grid(True)
        a.legend(fontsize=8)
    written.append(_save(fig, out / "mz_alpha.png", plt))
    return written


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
