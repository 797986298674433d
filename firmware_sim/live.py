"""``motobs simulate --live``: the plant runs paced in real time as the logger's firmware and sends the
logger's frames on a CAN bus (python-can; the frame layout is the foundation's, can_dbc/logger_2d.dbc).

Loop: the plant is stepped at 1600 Hz in chunks of ``chunk_s``; each chunk goes through the streaming
logger (``LoggerStream.push``: the same samples as a batch run); the chunk's 800 Hz samples are
quantised to frames (``observer.io.replay.encode_log``, as the sensor interface would) and each tick's
burst is sent at ``start + t_tick`` against one fixed start (no accumulated drift; a late tick is sent
at once and counted). With ``collect`` the measured columns that were sent are returned, for the CLI to
write (``--out``: the measured log only; the truth is not kept in live mode).
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import can
import numpy as np

from firmware_sim.effects import Effect, apply_to_track, plant_modifications, sensor_modifications
from firmware_sim.sensors import SensorSuite
from firmware_sim.simulate import Plant, stack_truth
from firmware_sim.track import Track
from observer.io.csvlog import LogData
from observer.io.dbc import frame_bits_worst_case
from observer.io.replay import encode_log


@dataclass
class LiveStats:
    ticks_sent: int = 0
    frames_sent: int = 0
    send_errors: int = 0
    late_ticks: int = 0
    max_lag_s: float = 0.0
    wall_s: float = 0.0
    sim_s: float = 0.0


def run_live(plant: Plant, rider, track: Track, bus: can.BusABC, *, effects: list[Effect], seed: int,
             duration_s: float, chunk_s: float = 0.05, paced: bool = True,
             stop_event: threading.Event | None = None, bitrate: float = 1_000_000.0,
             collect: bool = False) -> tuple[LiveStats, dict[str, np.ndarray] | None]:
    """Run for ``duration_s`` of simulated time (or until the rider's scenario finishes / stop_event).
    Returns the stats and, with ``collect``, the measured columns that were sent."""
    ridden = apply_to_track(track, effects)
    plant.reset(rider.start_state(), plant_modifications(effects, float(track.heading(track.start_finish_s_m))),
                ridden)
    logger = SensorSuite(track.origin, seed, sensor_modifications(effects)).stream()
    dt = 1.0 / plant.rate_hz
    steps = max(2, 2 * int(round(chunk_s * plant.rate_hz / 2)))
    stats = LiveStats()
    sent: list[dict[str, np.ndarray]] = []
    start = time.perf_counter()
    k = 0
    finished = False
    codecs = None
    while not finished and k * dt < duration_s:
        samples = []
        for _ in range(steps):
            t = k * dt
            obs = plant.observation()
            cmd = rider.command(t, obs)
            samples.append(plant.truth_sample())
            if hasattr(rider, "finished") and rider.finished(obs):
                finished = True
            plant.step(cmd)
            k += 1
        t_s = (k - steps + np.arange(steps)) * dt
        chunk = stack_truth(t_s, samples, plant.ref_point_a_m, getattr(plant, "position_point_a_m", None))
        cols = logger.push(chunk)
        plan = encode_log(LogData(columns=cols, path="<live>"))
        if codecs is None:
            codecs = plan.layout.codec.by_id
        for i in range(plan.n_ticks):
            if stop_event is not None and stop_event.is_set():
                finished = True
                break
            if paced:
                target = start + float(plan.t_s[i])
                now = time.perf_counter()
                if target > now:
                    time.sleep(target - now)
                elif now - target > 1.0 / 800:
                    stats.late_ticks += 1
                    stats.max_lag_s = max(stats.max_lag_s, now - target)
            burst, acc = time.time(), 0.0
            for fid, data in plan.frames(i):
                c = codecs[fid]
                msg = can.Message(timestamp=burst + acc, arbitration_id=fid, is_extended_id=c.is_extended,
                                  dlc=len(data), data=data)
                acc += frame_bits_worst_case(c.length, c.is_extended) / bitrate
                try:
                    bus.send(msg)
                    stats.frames_sent += 1
                except can.CanError:
                    stats.send_errors += 1
            stats.ticks_sent += 1
        if collect:
            sent.append(cols)
    stats.wall_s = time.perf_counter() - start
    stats.sim_s = k * dt
    measured = {c: np.concatenate([p[c] for p in sent]) for c in sent[0]} if (collect and sent) else None
    return stats, measured
