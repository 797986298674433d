"""The verdict as JSON and as a readable Markdown report with PNG plots.

JSON (issue 8; extra keys are additions, the required ones are exactly as the issue states):

    {"verdict": "clean" | "effects_found",
     "findings": [{"cause": NAME, "confidence": 0..1, "parameters": {...simulator names and units...},
                   "evidence": "...",
                   "gain": {"channels": [...], "metric": "rmse", "before": x, "after": y, "heldout": true,
                            "unit": ..., "relative": ..., "p_value": ..., "blocks": ...,
                            "fit_percent_before": ..., "fit_percent_after": ...}}],   most confident first
     "unexplained": [{"channel", "domain", "value", "unit", "strength", "description"}],
     "rejected": [{"cause", "parameters", "reason", "confidence"}],
     "laps": [{"log", "unit", "training", "heldout"}], "notes": [...]}

Markdown (``--report DIR``): DIR/report.md with spectra.png (IMU residual spectra), order_map.png
(amplitude over rpm x order, aliased cells hatched), lap_average.png (ax - dv/dt and innovations against
lap position) and one before_after_<n>.png per finding (held-out errors and per-block gains).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from observer.discovery.causes import IMU_CHANNELS
from observer.discovery.orders import order_map
from observer.discovery.pipeline import Diagnosis
from observer.discovery.residuals import lap_distance_average, residual_spectrum
from observer.discovery.signals import highpass, longitudinal_consistency


def write_json(diag: Diagnosis, path: str | Path) -> dict:
    d = diag.as_dict()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        json.dump(d, fh, indent=2)
    return d


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_spectra(diag: Diagnosis, path: Path) -> bool:
    lc = diag.context.logs[0]
    lg = lc.log
    chans = [c for c in IMU_CHANNELS if c in lg.columns]
    if not chans:
        return False
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for ch in chans:
        ax = axes[0] if ch.endswith("mps2") else axes[1]
        sp = residual_spectrum(highpass(lg[ch], 20.0, lc.fs_hz), lc.fs_hz)
        ax.semilogy(sp.f_hz, sp.psd, lw=0.8, label=ch)
    if "rpm" in lg.columns:
        r = np.percentile(lg["rpm"], [10, 90])
        for ax in axes:
            for o, col in ((0.5, "C3"), (1.0, "C4")):
                ax.axvspan(o * r[0] / 60, o * r[1] / 60, color=col, alpha=0.08,
                           label=f"order {o:g} band (rpm p10-p90)" if ax is axes[0] else None)
    axes[0].set_ylabel("PSD, (m/s^2)^2/Hz")
    axes[1].set_ylabel("PSD, (rad/s)^2/Hz")
    axes[1].set_xlabel("frequency, Hz (Nyquist 400 Hz at 800 Hz)")
    axes[0].set_title(f"IMU spectra above 20 Hz: {lg.source}")
    for ax in axes:
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_order_map(diag: Diagnosis, path: Path) -> bool:
    lc = diag.context.logs[0]
    lg = lc.log
    if "rpm" not in lg.columns:
        return False
    vib = [f for f in diag.findings if f.candidate.cause == "imu_engine_vibration"]
    ch = vib[0].candidate.plots.get("channel") if vib else ("az_mps2" if "az_mps2" in lg.columns else None)
    if ch is None:
        return False
    om = order_map(lg[ch], lg.t_s, lg["rpm"], fs_hz=lc.fs_hz)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 5))
    amp = np.where(np.isfinite(om.amplitude), om.amplitude, np.nan)
    ext = [om.orders[0], om.orders[-1], om.rpm_centres[0], om.rpm_centres[-1]]
    im = ax.imshow(np.log10(np.maximum(amp, 1e-6)), aspect="auto", origin="lower", extent=ext, cmap="viridis")
    inval = np.where(om.valid, np.nan, 1.0)
    ax.contourf(om.orders, om.rpm_centres, inval, levels=[0.5, 1.5], hatches=["//"], colors="none")
    rr = np.linspace(om.rpm_centres[0], om.rpm_centres[-1], 50)
    ax.plot(30 * lc.fs_hz / rr, rr, "w--", lw=1, label="Nyquist: order = 30 fs / rpm")
    ax.set_xlim(ext[0], ext[1])
    ax.set_xlabel("engine order")
    ax.set_ylabel("rpm")
    ax.set_title(f"order map of {ch} (log10 amplitude; hatched = aliased)")
    ax.legend(fontsize=8)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_lap_average(diag: Diagnosis, path: Path) -> bool:
    lc = diag.context.logs[0]
    lg = lc.log
    if lc.unit != "laps" or not lg.has("ax_mps2", "wheel_front_radps", "wheel_rear_radps"):
        return False
    series = [("ax - dv/dt, m/s^2", longitudinal_consistency(lg, diag.context.settings))]
    if lc.innovations is not None:
        for ch in list(lc.innovations.nu)[:3]:
            series.append((f"innovation {ch}", lc.innovations.nu[ch]))
    plt = _plt()
    fig, axes = plt.subplots(len(series), 1, figsize=(9, 2.6 * len(series)), squeeze=False)
    for ax, (name, x) in zip(axes[:, 0], series):
        prof = lap_distance_average(x, lc.frac, lc.lap_id, nbins=200)
        for row in prof.per_lap:
            ax.plot(prof.centres, row, lw=0.5, color="0.6")
        ax.plot(prof.centres, prof.mean, lw=1.5, color="C0", label="mean over laps")
        ax.set_ylabel(name, fontsize=8)
        ax.set_title(f"split-half correlation {prof.split_half_corr:.2f}, share of variance "
                     f"{100 * prof.repeat_fraction:.0f} %", fontsize=9)
    axes[-1, 0].set_xlabel("lap position (fraction of the lap)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def plot_before_after(finding, path: Path) -> None:
    c, g = finding.candidate, finding.gain
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    n = min(len(c.e_before), 16000)
    axes[0].plot(c.e_before[:n], lw=0.5, label=f"before (RMSE {g.before:.4g})")
    axes[0].plot(c.e_after[:n], lw=0.5, label=f"after (RMSE {g.after:.4g})")
    axes[0].set_title(f"{c.cause}: held-out error, {', '.join(c.channels)} [{c.unit}]", fontsize=9)
    axes[0].set_xlabel("held-out sample")
    axes[0].legend(fontsize=8)
    axes[1].bar(np.arange(len(g.per_block_gain)), g.per_block_gain)
    axes[1].axhline(0, color="k", lw=0.8)
    axes[1].set_title(f"per-block RMSE gain: confidence {g.confidence:.3f}, p {g.p_value:.3g}", fontsize=9)
    axes[1].set_xlabel("held-out block (lap or lap quarter)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_markdown(diag: Diagnosis, out_dir: str | Path) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    d = diag.as_dict()
    figs = []
    if plot_spectra(diag, out / "spectra.png"):
        figs.append(("IMU residual spectra", "spectra.png"))
    if plot_order_map(diag, out / "order_map.png"):
        figs.append(("Order map", "order_map.png"))
    if plot_lap_average(diag, out / "lap_average.png"):
        figs.append(("Averages against lap position", "lap_average.png"))
    lines = ["# motobs diagnose", "", f"**Verdict: {d['verdict']}**", ""]
    lines += ["Logs: " + ", ".join(f"`{lp['log']}` ({len(lp['training'])} training, {len(lp['heldout'])} "
                                   f"held-out {lp['unit']})" for lp in d["laps"]), ""]
    if d["findings"]:
        lines += ["## Findings", "", "| # | cause | confidence | parameters | held-out RMSE before -> after | fit % |",
                  "|---|---|---|---|---|---|"]
        for i, f in enumerate(d["findings"], 1):
            p = ", ".join(f"{k}={_fmt(v)}" for k, v in f["parameters"].items() if k != "lines")
            g = f["gain"]
            fit = (f"{g['fit_percent_before']} -> {g['fit_percent_after']}"
                   if g.get("fit_percent_before") is not None else "n/a")
            lines.append(f"| {i} | {f['cause']} | {f['confidence']:.3f} | {p} | {_fmt(g['before'])} -> "
                         f"{_fmt(g['after'])} {g.get('unit', '')} ({100 * g['relative']:.1f} %) | {fit} |")
        lines.append("")
        for i, (fd, f) in enumerate(zip(diag.findings, d["findings"]), 1):
            name = f"before_after_{i}.png"
            plot_before_after(fd, out / name)
            lines += [f"### {i}. {f['cause']}", "", f["evidence"], "",
                      f"Held-out gain over {f['gain']['blocks']} blocks: p = {f['gain']['p_value']:.3g}.", "",
                      f"![{f['cause']} before and after]({name})", ""]
    else:
        lines += ["No candidate cause gives a significant held-out gain.", ""]
    if d["unexplained"]:
        lines += ["## Unexplained residuals (strongest signature first)", "",
                  "| channel | domain | value | strength | description |", "|---|---|---|---|---|"]
        for u in d["unexplained"]:
            lines.append(f"| {u['channel']} | {u['domain']} | {_fmt(u['value'])} {u['unit']} | "
                         f"{_fmt(u['strength'])} | {u['description']} |")
        lines.append("")
    if d.get("residuals"):
        lines += ["## Residual statistics", "",
                  "Whiteness at twice each residual's bandwidth (Ljung-Box, 20 lags); bins: one-way ANOVA p against the binning variable; "
                  "lap repeat: correlation of even-lap and odd-lap averages against lap position; cross: peak "
                  "normalised cross-correlation (lag) with the input, bound in brackets.", "",
                  "| log | residual | rms | bias | drift z | LB p | bins p (roll / ay / speed) | lap repeat | strongest cross |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in d["residuals"]:
            bins = " / ".join(f"{r['bins'][k]['p']:.2g}" for k in ("roll_proxy_rad", "ay_mps2", "speed_mps") if k in r["bins"])
            cross = max(r["cross"].items(), key=lambda kv: abs(kv[1]["rho"]), default=None)
            cx = f"{cross[0]} {cross[1]['rho']:+.2f} at {1e3 * cross[1]['lag_s']:.0f} ms ({cross[1]['bound']:.2f})" if cross else ""
            rep = r.get("lap_split_half_corr")
            lines.append(f"| {Path(r['log']).name} | {r['channel']} | {_fmt(r['rms'])} | {_fmt(r['bias'])} | "
                         f"{r['drift_z']:.1f} | {r['ljung_box_p']:.2g} | {bins} | "
                         f"{'' if rep is None or rep != rep else f'{rep:.2f}'} | {cx} |")
        lines.append("")
    if d["rejected"]:
        lines += ["## Candidates considered and rejected", ""]
        for r in d["rejected"]:
            p = ", ".join(f"{k}={_fmt(v)}" for k, v in r["parameters"].items() if k != "lines")
            lines.append(f"- {r['cause']} ({p}): {r['reason']}")
        lines.append("")
    if d["notes"]:
        lines += ["## Notes", ""] + [f"- {n}" for n in d["notes"]] + [""]
    for title, name in figs:
        lines += [f"## {title}", "", f"![{title}]({name})", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
