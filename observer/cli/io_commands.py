"""`motobs replay | decode | run | dbc load | mcap-to-csv`: the foundation I/O commands."""
from __future__ import annotations

import json
import logging
import signal
import sys
import threading
import time

from observer.config import ConfigError


def register(sub) -> None:
    p = sub.add_parser("replay", help="send a measured-log CSV as logger CAN frames (or write a candump -L log)")
    p.add_argument("log", metavar="LOG.csv")
    p.add_argument("--interface", "-i", help="python-can interface (virtual, socketcan, pcan, ...)")
    p.add_argument("--channel", "-c", help="python-can channel (vcan0, can0, any name for virtual)")
    p.add_argument("--bitrate", type=int, default=1_000_000, help="bus bitrate in bit/s (default 1000000)")
    pace = p.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=float, default=1.0, help="replay speed factor (default 1.0 = real time)")
    pace.add_argument("--max", action="store_true", help="send as fast as possible")
    p.add_argument("--write-log", metavar="FRAMES.log", help="write a candump -L log instead of sending")
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("decode", help="decode a frame log (candump -L or any can.LogReader format) into the CSV")
    p.add_argument("frames", metavar="FRAMES.log")
    p.add_argument("--out", "-o", required=True, metavar="LOG.csv")
    p.set_defaults(func=_cmd_decode)

    p = sub.add_parser("run", help="run the observer daemon on a CAN bus")
    p.add_argument("--interface", "-i", required=True, help="python-can interface")
    p.add_argument("--channel", "-c", required=True, help="python-can channel")
    p.add_argument("--config", metavar="CFG.yaml", help="daemon config (default configs/daemon.yaml)")
    p.add_argument("--mcap", metavar="OUT.mcap", help="log samples, estimates and status to MCAP")
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    p.add_argument("--replay", metavar="LOG.csv",
                   help="(virtual interface only) replay this CSV into the daemon in the same process")
    pace = p.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=float, default=1.0, help="with --replay: speed factor (default 1.0)")
    pace.add_argument("--max", action="store_true", help="with --replay: as fast as possible")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("dbc", help="DBC tools")
    dsub = p.add_subparsers(dest="dbc_command", metavar="DBC_COMMAND")
    q = dsub.add_parser("load", help="worst-case bus load of each DBC and of all together")
    q.add_argument("dbc", nargs="*", help="DBC files (default can_dbc/logger_2d.dbc can_dbc/observer.dbc)")
    q.add_argument("--bitrate", type=float, default=1_000_000.0, help="bit/s (default 1000000)")
    q.add_argument("--limit", type=float, default=0.70, help="fail (exit 1) above this total load (default 0.70)")
    q.set_defaults(func=_cmd_dbc_load)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])

    p = sub.add_parser("mcap-to-csv", help="export one MCAP topic to CSV")
    p.add_argument("mcap", metavar="IN.mcap")
    p.add_argument("--topic", "-t", required=True, help="e.g. /observer/estimate")
    p.add_argument("--out", "-o", required=True, metavar="OUT.csv")
    p.set_defaults(func=_cmd_mcap_to_csv)


def _fail(msg: str) -> int:
    print(f"motobs: error: {msg}", file=sys.stderr)
    return 1


def _open_bus(interface: str, channel: str, sender: bool = False):
    import can
    kwargs = {}
    if interface == "virtual":
        kwargs["preserve_timestamps"] = sender
    if interface == "udp_multicast":
        raise ValueError("the udp_multicast interface is not allowed (network traffic); use virtual")
    return can.Bus(interface=interface, channel=channel, **kwargs)


def _cmd_replay(args) -> int:
    from observer.io.csvlog import LogFormatError, read_log
    from observer.io.replay import encode_log, replay_to_bus, write_candump
    try:
        plan = encode_log(read_log(args.log))
    except (LogFormatError, ValueError) as exc:
        return _fail(str(exc))
    for name, k in plan.saturated.items():
        print(f"warning: {name}: {k} samples outside the DBC range were saturated", file=sys.stderr)
    if args.write_log:
        n = write_candump(plan, args.write_log, channel=args.channel or "can0", bitrate=args.bitrate)
        print(f"wrote {n} frames ({plan.n_ticks} ticks) to {args.write_log}")
        return 0
    if not (args.interface and args.channel):
        return _fail("replay needs --interface and --channel (or --write-log FRAMES.log)")
    stop = threading.Event()
    _install_stop_handlers(stop)
    try:
        bus = _open_bus(args.interface, args.channel, sender=True)
    except Exception as exc:
        return _fail(f"cannot open bus {args.interface}:{args.channel}: {exc}")
    try:
        st = replay_to_bus(plan, bus, speed=None if args.max else args.speed, stop_event=stop, bitrate=args.bitrate)
    finally:
        bus.shutdown()
    print(f"sent {st.frames_sent} frames, {st.ticks_sent} ticks, {st.log_s:.3f} s of log in {st.wall_s:.3f} s "
          f"(x{st.realtime_factor:.2f}), send errors {st.send_errors}, worst lag {st.max_lag_s * 1e3:.3f} ms")
    return 0


def _cmd_decode(args) -> int:
    from observer.io.decode import FrameLogError, decode_file
    try:
        s = decode_file(args.frames, args.out)
    except FrameLogError as exc:
        return _fail(str(exc))
    print(f"decoded {s['frames_in']} frames into {s['rows']} rows -> {args.out}")
    bad = {k: v for k, v in s.items() if k in ("unknown_id", "wrong_dlc", "decode_errors", "missing_frames",
                                               "late_frames", "lost_ticks", "out_of_range",
                                               "leading_ticks_skipped") and v}
    if bad:
        print("  " + ", ".join(f"{k} {v}" for k, v in bad.items()))
    return 0


def _install_stop_handlers(stop: threading.Event) -> None:
    def handler(signum, frame):
        stop.set()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, handler)


def _cmd_run(args) -> int:
    from observer.io.daemon import Daemon, load_daemon_config
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    try:
        config = load_daemon_config(args.config)
    except ConfigError as exc:
        return _fail(str(exc))
    stop = threading.Event()
    _install_stop_handlers(stop)
    if args.replay:
        if args.interface != "virtual":
            return _fail("--replay runs replay and daemon in one process and needs --interface virtual")
        from observer.io.csvlog import LogFormatError
        from observer.io.pipeline import run_pipeline
        try:
            s = run_pipeline(args.replay, args.mcap, speed=None if args.max else args.speed, config=config,
                             channel=args.channel, stop_event=stop)
        except (LogFormatError, ValueError) as exc:
            return _fail(str(exc))
        print(json.dumps(s, indent=1, default=str))
        return 0
    try:
        bus = _open_bus(args.interface, args.channel)
    except Exception as exc:
        return _fail(f"cannot open bus {args.interface}:{args.channel}: {exc}")
    daemon = Daemon(config, mcap_path=args.mcap)
    logging.getLogger("motobs.daemon").info("listening on %s:%s, core %s", args.interface, args.channel, config.core)
    try:
        daemon.run(bus, stop, max_duration_s=args.duration)
    finally:
        daemon.close()
        bus.shutdown()
    print(json.dumps(daemon.summary(), indent=1, default=str))
    return 0


def _cmd_dbc_load(args) -> int:
    from observer.io.dbc import DbcCodec, DbcError, bus_load, logger_dbc_path, observer_dbc_path
    paths = args.dbc or [str(logger_dbc_path()), str(observer_dbc_path())]
    total = 0.0
    try:
        for path in paths:
            loads = bus_load(DbcCodec(path), args.bitrate)
            sub = sum(m.load for m in loads)
            total += sub
            print(f"{path}: {100 * sub:.2f} % of {args.bitrate / 1e6:g} Mbit/s (worst-case stuffing)")
            for m in loads:
                print(f"  0x{m.frame_id:03X} {m.name:<16} DLC {m.dlc}  every {m.cycle_time_s * 1e3:7.3f} ms  "
                      f"{m.bits:3d} bits  {100 * m.load:6.2f} %")
    except DbcError as exc:
        return _fail(str(exc))
    ok = total <= args.limit + 1e-12
    print(f"together: {100 * total:.2f} % (limit {100 * args.limit:.0f} %: {'OK' if ok else 'EXCEEDED'})")
    return 0 if ok else 1


def _cmd_mcap_to_csv(args) -> int:
    from observer.io.mcap_log import mcap_to_csv
    try:
        n = mcap_to_csv(args.mcap, args.topic, args.out)
    except (OSError, ValueError) as exc:
        return _fail(str(exc))
    print(f"wrote {n} rows of {args.topic} to {args.out}")
    return 0
