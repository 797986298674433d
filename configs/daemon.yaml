# motobs run: the observer daemon (observer/io/daemon.py). Paths are relative to this file.
dbc:
  logger: ../can_dbc/logger_2d.dbc       # input frames (thesis ch. 6 layout)
  observer: ../can_dbc/observer.dbc      # output frames; rates = GenMsgCycleTime of each message
channels: channels.yaml

bus:
  bitrate_bps: 1000000                   # 2D modules default to 1 Mbaud (thesis 6.3)
  recv_timeout_s: 0.002                  # poll period when the bus is quiet (status, silence check)

tick:
  # A tick is opened by LOG_TICK and closed when its four fast frames are in (normal case),
  # when the next LOG_TICK arrives, or when no frame came for idle_close_s (bounded latency on a
  # lossy bus). Bus time = CAN receive timestamps.
  late_after_s: 0.001                    # frame later than this after its LOG_TICK -> late flag.
                                         # worst tick burst (8 frames) spans 0.78 ms at 1 Mbit/s
  idle_close_s: 0.005                    # close an incomplete tick after this long without frames

bus_silent_s: 0.1                        # issue 2: silent > 100 ms sets fault_bus_silent
status_period_s: 0.01                    # OBS_STATUS at 100 Hz (must match observer.dbc)
log_rate_limit_s: 1.0                    # at most one log line per error kind per this period

mcap:
  chunk_size_bytes: 262144               # chunk target size; a killed daemon loses at most the open chunk
  flush_period_s: 0.5                    # also close the open chunk this often (bounds loss on SIGKILL)
  compression: zstd                      # zstd | lz4 | none
  zstd_level: 1                          # 1: ~1.7 us/tick of 800 Hz JSON at ~7x; 3 (zstd default): ~2.8 us, ~6x
  # Log rate of each per-sample topic in ticks per message (1 = every 800 Hz sample), on the ticks
  # where floor(tick / n) advances (like the CAN schedule); log time = sample time always.
  # Estimates at the fastest CAN output rate (OBS_TC_ABS, 2.5 ms), so every output frame's estimate is
  # in the log; 1 logs every 800 Hz estimate, about 1.5-3 us a tick more (motobs estimate gives every
  # sample offline).
  raw_every_ticks: 1                     # /logger/raw: the complete input record, every sample
  estimate_every_ticks: 2                # /observer/estimate at 400 Hz (CAN: 400, 200 and 50 Hz frames)
  tc_abs_every_ticks: 2                  # /observer/tc_abs at 400 Hz = OBS_TC_ABS (2.5 ms)

observer:
  core: thesis                           # factory name in observer.api.CORE_FACTORIES: thesis = the
                                         # thesis observer (observer/estimator/thesis_observer.py);
                                         # kinematic = the baseline below
  kinematic:                             # observer/baseline.py (a baseline, not the thesis observer)
    # Effective rolling radii from the tyre sizes (120/70 ZR17 front, 180/55 ZR17 rear) on a 17 in
    # (431.8 mm) rim: 0.5*431.8 + 0.70*120 = 299.9 mm, 0.5*431.8 + 0.55*180 = 314.9 mm free radius,
    # less ~3 % deflection under load (estimate).
    rolling_radius_front_m: 0.291
    rolling_radius_rear_m: 0.305
    roll_tau_s: 0.5                      # complementary filter: gyro above 1/(2 pi tau), steady-turn roll below
    g_mps2: 9.81
    min_speed_mps: 2.0                   # below this slip ratios are NaN and roll reference is 0
    brake_reference_bar: 5.0             # front brake above this: reference speed = faster wheel
