"""Simulated measured logs for the hidden-effect tests, made once per test session.

``SimSpec(name, scenario, laps, seed, effects)`` names one ``motobs simulate`` run; ``ensure(specs,
cache_dir)`` makes the missing ones, two at a time (the machine has 2 cores), and returns
{name: PATH.csv}; ``diagnosed(specs, cache_dir)`` also runs ``motobs diagnose PATH.csv --json
PATH.diag.json`` on each (in the same two workers, so simulating and diagnosing overlap) and returns
{name: the JSON as a dict}. Only PATH.csv (the measured log) is handed to the diagnosis; the truth and meta files
stay where the simulator wrote them and the tests compare against the planted values of the spec.

The cache directory is the session's tmp dir, or ``$MOTOBS_SIM_CACHE`` to keep logs across sessions
(a log is reused only if its spec string, stored next to it, is the same).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class SimSpec:
    name: str
    scenario: str = "lap"
    laps: int = 2
    seed: int = 1
    effects: tuple[str, ...] = field(default_factory=tuple)

    def argv(self, out: Path) -> list[str]:
        exe = shutil.which("motobs")
        cmd = [exe] if exe else [sys.executable, "-c", "from observer.cli.main import main; main()"]
        cmd += ["simulate", "--scenario", self.scenario, "--seed", str(self.seed), "--out", str(out)]
        if self.scenario == "lap":
            cmd += ["--laps", str(self.laps)]
        for e in self.effects:
            cmd += ["--effect", e]
        return cmd

    def key(self) -> str:
        """The run's identity; an effect whose definition was revised (firmware_sim.effects EffectSpec.revision
        > 1) carries '@r<revision>', so a log made with an earlier definition is simulated again."""
        from firmware_sim.effects import CATALOGUE
        eff = []
        for e in self.effects:
            spec = CATALOGUE.get(e.partition(":")[0].strip())
            eff.append(e + (f"@r{spec.revision}" if spec is not None and spec.revision > 1 else ""))
        return f"{self.scenario}|{self.laps}|{self.seed}|{';'.join(eff)}"


def cache_dir(tmp_path_factory) -> Path:
    env = os.environ.get("MOTOBS_SIM_CACHE")
    if env:
        p = Path(env)
        p.mkdir(parents=True, exist_ok=True)
        return p
    return tmp_path_factory.getbasetemp() / "simlogs"


def _make(spec: SimSpec, root: Path) -> Path:
    out = root / f"{spec.name}.csv"
    stamp = root / f"{spec.name}.spec"
    if out.exists() and stamp.exists() and stamp.read_text() == spec.key():
        return out
    root.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(spec.argv(out), capture_output=True, text=True)
    if r.returncode != 0 or not out.exists():
        raise RuntimeError(f"simulate {spec.key()} failed (rc {r.returncode}):\n{r.stderr[-2000:]}")
    stamp.write_text(spec.key())
    return out


def _cli() -> list[str]:
    exe = shutil.which("motobs")
    return [exe] if exe else [sys.executable, "-c", "from observer.cli.main import main; main()"]


def _diagnose(spec: SimSpec, root: Path) -> dict:
    import json
    log = _make(spec, root)
    out = root / f"{spec.name}.diag.json"
    stamp = root / f"{spec.name}.diag.spec"
    if not (out.exists() and stamp.exists() and stamp.read_text() == spec.key() + "|" + _code_stamp()):
        r = subprocess.run(_cli() + ["diagnose", str(log), "--json", str(out)], capture_output=True, text=True)
        if r.returncode not in (0, 1) or not out.exists():
            raise RuntimeError(f"diagnose {log} failed (rc {r.returncode}):\n{r.stderr[-2000:]}")
        stamp.write_text(spec.key() + "|" + _code_stamp())
    return json.loads(out.read_text())


def _code_stamp() -> str:
    """Modification times of the discovery code, the observer it runs (observer/estimator, its config) and
    their configs: a cached diagnosis is redone when any of them changes."""
    import observer.discovery.pipeline as d
    here = Path(d.__file__).parent
    root = here.parents[1]
    files = (sorted(here.glob("*.py")) + sorted((here.parent / "estimator").glob("*.py"))
             + sorted((root / "configs" / "discovery").glob("*.yaml")) + [root / "configs" / "observer.yaml"])
    return str(max(int(f.stat().st_mtime) for f in files))


def diagnosed(specs: list[SimSpec], root: Path, workers: int = 2) -> dict[str, dict]:
    """Simulate (if needed) and diagnose each spec's log, ``workers`` at a time; {name: OUT.json dict}."""
    def one(s):
        try:
            return _diagnose(s, root)
        except RuntimeError as exc:      # one failed simulation must not hide the other results
            return {"error": str(exc)}
    with ThreadPoolExecutor(max_workers=workers) as ex:
        res = list(ex.map(one, specs))
    return {s.name: d for s, d in zip(specs, res)}


def ensure(specs: list[SimSpec], root: Path, workers: int = 2) -> dict[str, Path]:
    """Simulate the specs not yet in ``root`` (``workers`` at a time); {name: log path}."""
    with ThreadPoolExecutor(max_workers=workers) as ex:
        paths = list(ex.map(lambda s: _make(s, root), specs))
    return {s.name: p for s, p in zip(specs, paths)}
