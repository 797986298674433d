"""The thesis's observer (4.11-4.13, 8.1): the scheduled 11-DOF model driven by the logged inputs and
kept on the real bike by the measurements, one numba kernel per 800 Hz tick.

Per tick k (dt = 1/800 s; a lost tick repeats the prediction), with x = [u1, q1, ..., u11, q11]:

0. Clutch and gear (config ``clutch_*``): the log has no clutch channel; engaged in gear g once the
   logged engine speed has matched u6 x N_g (or the logged rear wheel x N_g) within clutch_tolerance
   for clutch_engage_s, out once it has left it for clutch_disengage_s (_clutch_gear): a down-shift
   blip with the lever pulled no longer drives the rear wheel (session 3, analysis by A7).
1. Predict (Hammerstein form, 4.10): u_in from the state and the logged inputs,
     tyres   per wheel Fz = max(0, k_z q + c_z dq/dt) (q3, q4), kappa = (Omega r_e - V_x)/|V_x|,
             alpha = atan(V_sy/|V_x|), camber gamma (observer/model/tyre_law.py), from the scheduled
             kinematic tables (contact_tables.py); MF 6.2 forces at the relaxed slips (5.12, 5.16)
     forces  BikeForces' assemble_u_in: throttle % -> engine map at the engine speed (clutch engaged:
             from u6 and the gear's overall ratio; out: the logged rpm) -> gearbox -> rear wheel
             torque; brake pressures -> brake torques; fork, swing-arm, chain, crank, aero, drag
     steer   Tsteer = the gyro correction torque of the previous tick (step 3), rider offset A_y
             from eq. 4.11 (step 4)
   then dx/dt = A x + B u_in + R w (observer/model/scheduled.py sched_udot), semi-implicit Euler, the
   drivetrain inertia reflected to u6 in the engaged gear (k66_extra).
2. Correct (y = C x, output_matrix.py rows; innovations nu = y - C x^- exported with their variances):
     speed   the wheel-speed Kalman filter (wheel_speed_kf.py) on rows u5, u6: z_i = omega_i r_e,i,
             h_i = u_i r_e,i / v (the model's own wheel-to-road-speed ratio, slips included), driven by
             the model's forward acceleration; the model's ground speed (u7, u8) and wheel spins
             (u5, u6) are then scaled to the corrected v, keeping the model's slips (4.12).
     strokes fork q1 (fork_mm -> q1) and swing-arm q2 (rear stroke triangle -> q2) correct their
             (q, u) pairs in two bands (config ``suspension_correction``; the thesis's K (y - C x)
             for rows 1, 2):
                 q += L_q nu + L_q' h,  u += L_u nu + L_u' h,   h = nu - lowpass(nu, offset_tau)
             (L_q, L_u) = (2 zeta w dt, w^2 dt) at the slow bandwidth (3 Hz), (L_q + L_q', L_u + L_u')
             the same at the dynamic bandwidth (fork 20 Hz, rear 8 Hz): the 2-20 Hz stroke motion
             is followed, a constant sensor offset settles as with the slow band (so it stays in the
             innovation).
     steer   (row q11, the steering-damper stroke of 6.6.9; not in the thesis's C) a third-order
             observer of the steer with the rider's torque T_d as a random-walk disturbance state:
                 q11 += 2 zeta w dt nu,  u11 += w^2 dt nu           (soft state part, w = 2 pi 2 Hz)
                 T_d += k_i dt nu,  Tsteer += k_p f(v) nu + T_d     (torque part)
             nu = steer(stroke) - q11. The torque part puts the correction where the rider's torque
             acts, between frame A and the front assembly, so its reaction on A is in the model's
             roll equation (a pure state correction of q11 leaves it out, and the roll corrections
             then make it up: in long turns the model's w1 was 0.09 rad/s off the gyro).
     gyros   rate-gyro errors e = w_meas - w_model at the IMU (rows 3-5) drive the steering torque
             (gyro_correction.py, g1 > g2, g3), plus the roll-reference channel (row 8) and a slow
             integral of the yaw-rate and roll errors so that a steady turn needs no standing error
             (the thesis used proportional gains only; an integral is what removes the steady
             steering-torque offset with gains small enough not to amplify engine vibration).
   roll    an attitude filter phi_att' = w1 - mu w3 (the exact roll rate of a frame pitched by mu:
             w1 = cos(mu) phi' + sin(mu) psi' cos(phi) with mu nose-up, so phi' = w1 - mu w3 to first
             order), anchored to the steady-turn roll reference with phi_att += alpha (phi_ref -
             phi_att) only while |phi_att'| < anchor_max_roll_rate and |phi_att| < anchor_max_roll
             (the steady-turn relation is wrong by degrees in roll-in/out and at high lean);
             E = phi_att - q9 is the roll-error estimate of the k_roll channel and the q9/u9 correction.
   lateral velocity (config ``lateral_velocity``; not in the thesis's C, which has no accelerometer
             row): the IMU's lateral specific force, turned into the heading frame with the roll and
             pitch, integrated to the IMU point's lateral velocity and carried to the rear contact
             with the gyros and the swing-arm rate, corrects the model's lateral velocity (u7, u8
             across the heading) by its high-passed difference from the model's, only while the
             accelerometers are judged usable (4.6; otherwise the model alone, as the thesis). The
             model's lateral velocity sets both slip angles and nothing else measures it: in roll-in
             under braking it was off by up to 0.25 m/s (rear slip angle 0.75 deg, front Fy 300 N).
3. Rider CoM (4.6): accelerometer usability test; eq. 4.11 from the low-passed a_y/a_z, else the
   surrogate a'_y = -1.9 q9, a'_z; A_y -> rider_offset_m of the next prediction.
4. TC/ABS (4.13): slip ratios of the measured wheel speeds against the model's axle speeds
   (control/slip.py), TC torque reduction (target against |roll|, Ktc), ABS factors with the
   stricter target after activation and the front disabled near full fork extension.
5. Position: the model integrates T (q7, q8) and yaw q10; optionally (config ``gps_correction``)
   the GPS fixes pull the antenna point towards them (ENU of the track origin) and the GPS course
   corrects yaw: the thesis had none (Fig. 4.37 shows the drift), so it is off unless enabled.

Signs: ISO 8855 throughout (ARCHITECTURE.md); layouts observer/model/layout.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from observer.config import ConfigNode, config_path, load_yaml
from observer.control.abs import abs_step
from observer.control.slip import slip_ratio
from observer.control.tc import tc_torque_reduction
from observer.estimator import contact_tables as ctab
from observer.estimator.contact_tables import contact_outputs
from observer.estimator.gyro_correction import roll_reference_rad, steering_correction_step
from observer.estimator.rider_com import (S_AY, S_AZ, S_USABLE, N_STATE_USE, rider_offset_scalar,
                                          surrogate_accelerations, usability_step, wheelbase_line_offset_m)
from observer.estimator.wheel_speed_kf import (N_OUT as KF_NOUT, O_NEW_F, O_NEW_R, O_NIS_F, O_NIS_R, O_S_F, O_S_R, O_USED_F,
                                               O_USED_R, O_Y_F, O_Y_R, wheel_kf_step)
from observer.forces.assemble import assemble_u_in
from observer.forces.engine import RPM_PER_RADPS
from observer.model.scheduled import sched_udot
from observer.tyre.mf62_scalar import tyre_scalar
from observer.tyre.profile import profile_contact
from observer.tyre.relaxation import relax_step

# ----------------------------------------------------------------------------- layouts
#: Logged channels the kernel reads, in the order of its measurement vector.
MEAS_CHANNELS: tuple[str, ...] = (
    "throttle_pct", "gear", "rpm", "brake_front_bar", "brake_rear_bar", "wx_radps", "wy_radps", "wz_radps",
    "ax_mps2", "ay_mps2", "az_mps2", "wheel_front_radps", "wheel_rear_radps", "fork_mm", "rear_stroke_mm",
    "gps_lat_deg", "gps_lon_deg", "gps_speed_mps", "steer_stroke_mm",
)
(M_THR, M_GEAR, M_RPM, M_BF, M_BR, M_WX, M_WY, M_WZ, M_AX, M_AY, M_AZ, M_WF, M_WR, M_FORK, M_REAR,
 M_LAT, M_LON, M_GSPD, M_STEER) = range(len(MEAS_CHANNELS))
N_MEAS_IN = len(MEAS_CHANNELS)

#: Kernel outputs, in order (estimate names first: observer/api.py ESTIMATE_NAMES, truth column names).
OUT_NAMES: tuple[str, ...] = (
    "speed_mps", "roll_rad", "yaw_rad", "x_m", "y_m", "steer_rad",
    "fx_front_n", "fy_front_n", "fz_front_n", "fx_rear_n", "fy_rear_n", "fz_rear_n",
    "slip_angle_front_rad", "slip_angle_rear_rad", "slip_ratio_front", "slip_ratio_rear",
    "tc_torque_reduction_nm", "abs_front_factor", "abs_rear_factor",
    # extra estimates (MCAP / estimate CSV)
    "fy_fz_front", "fy_fz_rear", "camber_thrust_front_n", "slip_fy_front_n", "camber_thrust_rear_n",
    "slip_fy_rear_n", "camber_front_rad", "camber_rear_rad", "mz_front_nm", "mz_rear_nm",
    "fork_extension_m", "swingarm_rad", "fork_mm", "rear_stroke_q2_rad", "tyre_defl_front_m",
    "tyre_defl_rear_m", "fork_speed_mps", "swingarm_rate_radps", "pitch_rad", "yaw_rate_radps",
    "roll_rate_radps", "steer_rate_radps", "steer_torque_nm", "rider_offset_m", "accel_usable",
    "roll_reference_rad", "speed_bias_mps2", "accel_model_mps2", "slip_ratio_meas_front",
    "slip_ratio_meas_rear", "engine_rpm_model", "rear_drive_torque_nm", "wheel_front_model_radps",
    "wheel_rear_model_radps", "x_rear_contact_m", "y_rear_contact_m",
    "slip_angle_front_lagged_rad", "slip_angle_rear_lagged_rad", "slip_ratio_front_lagged",
    "slip_ratio_rear_lagged", "observer_resets", "roll_error_estimate_rad",
    # innovations nu = y - C x^- (discovery: observer/discovery/innovations.py OBSERVER_TO_LOG)
    "innov_fork", "innov_var_fork", "nis_fork", "innov_used_fork",
    "innov_swingarm", "innov_var_swingarm", "nis_swingarm", "innov_used_swingarm",
    "innov_wx", "innov_var_wx", "nis_wx", "innov_used_wx",
    "innov_wy", "innov_var_wy", "nis_wy", "innov_used_wy",
    "innov_wz", "innov_var_wz", "nis_wz", "innov_used_wz",
    "innov_wheel_front", "innov_var_wheel_front", "nis_wheel_front", "innov_used_wheel_front",
    "innov_wheel_rear", "innov_var_wheel_rear", "nis_wheel_rear", "innov_used_wheel_rear",
    "innov_roll", "innov_var_roll", "nis_roll", "innov_used_roll",
)
OUT = {n: i for i, n in enumerate(OUT_NAMES)}
N_OUT = len(OUT_NAMES)
#: What ``step()`` returns per tick to the daemon (CAN + MCAP): the estimate names, the main extra
#: estimates and every innovation with its NIS (the full OUT_NAMES set is in the batch/estimate CSV).
STEP_KEYS: tuple[str, ...] = OUT_NAMES[:19] + (
    "fy_fz_front", "fy_fz_rear", "camber_thrust_front_n", "slip_fy_front_n", "camber_thrust_rear_n",
    "slip_fy_rear_n", "fork_extension_m", "swingarm_rad", "pitch_rad", "yaw_rate_radps", "steer_torque_nm",
    "rider_offset_m", "roll_reference_rad") + tuple(
    n for n in OUT_NAMES if n.startswith(("innov_", "nis_")) and not n.startswith(("innov_var", "innov_used")))
_STEP_IDX = np.array([OUT[n] for n in STEP_KEYS], dtype=np.int64)
INNOVATION_CHANNELS = ("fork", "swingarm", "wx", "wy", "wz", "wheel_front", "wheel_rear", "roll")
_O = OUT
(O_SPEED, O_ROLL, O_YAW, O_X, O_Y, O_STEER, O_FXF, O_FYF, O_FZF, O_FXR, O_FYR, O_FZR, O_ALF, O_ALR,
 O_KAF, O_KAR, O_TC, O_ABSF, O_ABSR) = range(19)

# Parameter vector of the kernel.
PAR_NAMES: tuple[str, ...] = (
    "dt", "kz_f", "cz_f", "kz_r", "cz_r", "fork_travel", "v_min", "clutch_tol", "l1_f", "l2_f", "l1_r", "l2_r",
    "ki_yaw", "ki_roll", "int_max", "rollref_alpha", "gps_on", "gps_pos_gain", "gps_yaw_gain", "gps_vmin",
    "com_frac", "com_z", "mass_ratio", "min_az", "max_off", "sur_k", "g", "pos_x", "pos_z", "ant_x",
    "ant_z", "slip_vmin", "abs_dis_ext", "abs_tgt_f", "abs_strict_f", "abs_tgt_r", "abs_strict_r", "kabs",
    "abs_min", "ktc", "var_fork", "var_sa", "var_gyro", "var_roll", "s_fork", "s_sa", "lat0", "lon0", "alt0",
    "max_ticks", "camber_every", "q1_min", "q1_max", "q2_min", "q2_max", "rollref_vmin", "eroll_a", "k_spin", "v_ref", "fv_min", "fv_max", "l_w",
    "l_psi", "l_rq", "l_ru", "sur_geom", "roll_max",
    "steer_max", "speed_max", "z0_f", "z0_r", "gps_latency", "att_alpha", "l_sq", "l_su", "k_steer_t",
    "l_sv", "l_st", "st_int_max", "att_max_rate", "att_max_roll", "l1f_hp", "l2f_hp", "l1r_hp", "l2r_hp",
    "nu_lp_alpha", "vy_on", "vy_gain", "vy_anchor_a", "vy_hp_a", "vy_imu_dx", "vy_imu_dz", "vy_sa_len",
    "clutch_in_s", "clutch_out_s", "vy_rollsrc", "clutch_brake_bar",
)
PAR = {n: i for i, n in enumerate(PAR_NAMES)}
N_PAR = len(PAR_NAMES)
(P_DT, P_KZF, P_CZF, P_KZR, P_CZR, P_TRAVEL, P_VMIN, P_CLUTCH, P_L1F, P_L2F, P_L1R, P_L2R, P_KIY, P_KIR,
 P_INTMAX, P_RRALPHA, P_GPS_ON, P_GPS_POS, P_GPS_YAW, P_GPS_VMIN, P_COMFRAC, P_COMZ, P_MRATIO, P_MINAZ,
 P_MAXOFF, P_SURK, P_G, P_POSX, P_POSZ, P_ANTX, P_ANTZ, P_SLIPV, P_ABSDIS, P_ABSTF, P_ABSSF, P_ABSTR,
 P_ABSSR, P_KABS, P_ABSMIN, P_KTC, P_VFORK, P_VSA, P_VGYRO, P_VROLL, P_SFORK, P_SSA, P_LAT0, P_LON0,
 P_ALT0, P_MAXTICKS, P_CAMBER_EVERY, P_Q1MIN, P_Q1MAX, P_Q2MIN, P_Q2MAX, P_RRVMIN, P_ETAU_A, P_KSPIN, P_VREF, P_FVMIN,
 P_FVMAX, P_LW, P_LPSI, P_LRQ, P_LRU, P_SUR_GEOM, P_ROLL_MAX, P_STEER_MAX,
 P_SPEED_MAX, P_Z0F, P_Z0R, P_GPS_LAT, P_ATT_ALPHA, P_LSQ, P_LSU, P_KSTT, P_LSV, P_LST, P_STIMAX, P_ATT_RATE,
 P_ATT_ROLL, P_L1F_HP, P_L2F_HP, P_L1R_HP, P_L2R_HP, P_NULP, P_VY_ON, P_VY_GAIN, P_VY_ANCHOR, P_VY_HP,
 P_VY_DX, P_VY_DZ, P_VY_SA, P_CL_IN, P_CL_OUT, P_VY_ROLLSRC, P_CL_BRAKE) = range(N_PAR)

# Auxiliary state.
AUX_NAMES: tuple[str, ...] = (
    "init", "du6dt", "abs_f", "abs_r", "int_yaw", "int_roll", "roll_ref", "tsteer", "offset", "re_f", "re_r",
    "gps_have", "gps_x", "gps_y", "yaw_init", "tick", "ct_f", "ct_r", "a_model", "last_lat", "last_lon", "e_roll",
    "resets", "roll_att", "steer_prev", "steer_age", "steer_dist", "nu1_lp", "nu2_lp", "vy_kin", "vy_dlp",
    "cl_on", "cl_gear", "cl_t_in", "cl_cand", "cl_t_out",
)
AUX = {n: i for i, n in enumerate(AUX_NAMES)}
N_AUX = len(AUX_NAMES)
(A_INIT, A_DU6, A_ABSF, A_ABSR, A_INTY, A_INTR, A_RREF, A_TSTEER, A_OFFSET, A_REF, A_RER, A_GPS_HAVE,
 A_GPS_X, A_GPS_Y, A_YAW_INIT, A_TICK, A_CTF, A_CTR, A_AMODEL, A_LAST_LAT, A_LAST_LON, A_EROLL,
 A_RESETS, A_ROLL_ATT, A_STEER_PREV, A_STEER_AGE, A_STEER_DIST, A_NU1LP, A_NU2LP, A_VY_KIN,
 A_VY_DLP, A_CL_ON, A_CL_GEAR, A_CL_TIN, A_CL_CAND, A_CL_TOUT) = range(N_AUX)

# Auxiliary entries a (re)initialisation clears; the others (tick and reset counters, rolling radii, GPS
# point, contact-table indices) carry over.
_AUX_ZERO_ON_INIT = (A_DU6, A_ABSF, A_ABSR, A_INTY, A_INTR, A_TSTEER, A_OFFSET, A_GPS_HAVE, A_YAW_INIT,
                     A_AMODEL, A_EROLL, A_STEER_AGE, A_STEER_DIST, A_NU1LP, A_NU2LP, A_VY_DLP, A_CL_ON,
                     A_CL_GEAR, A_CL_TIN, A_CL_CAND, A_CL_TOUT)
_AUX_NAN_ON_INIT = (A_LAST_LAT, A_LAST_LON, A_STEER_PREV, A_VY_KIN)    # "no previous value"

# WGS84 (a physical definition, as firmware_sim/geodesy.py)
_WGS84_A = 6378137.0
_WGS84_E2 = (1.0 / 298.257223563) * (2.0 - 1.0 / 298.257223563)


@njit(cache=True)
def enu_from_geodetic(lat_deg, lon_deg, alt_m, lat0_deg, lon0_deg, alt0_m):
    """(east, north) m of a WGS84 point in the tangent frame at the origin (geodetic -> ECEF -> ENU)."""
    def ecef(la, lo, h):
        sl, cl = math.sin(la), math.cos(la)
        n = _WGS84_A / math.sqrt(1.0 - _WGS84_E2 * sl * sl)
        return (n + h) * cl * math.cos(lo), (n + h) * cl * math.sin(lo), (n * (1.0 - _WGS84_E2) + h) * sl
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    la0, lo0 = math.radians(lat0_deg), math.radians(lon0_deg)
    x, y, z = ecef(la, lo, alt_m)
    x0, y0, z0 = ecef(la0, lo0, alt0_m)
    dx, dy, dz = x - x0, y - y0, z - z0
    e = -math.sin(lo0) * dx + math.cos(lo0) * dy
    nn = -math.sin(la0) * math.cos(lo0) * dx - math.sin(la0) * math.sin(lo0) * dy + math.cos(la0) * dz
    return e, nn


@njit(cache=True)
def _point_on_a(q, px, pz):
    """Ground-plane (x, y) of a point (px, 0, pz) of A (reference-pose coordinates, rear contact at the
    origin) from T (q7, q8), yaw q10 and roll q9 (pitch neglected): T + Rz(yaw) Rx(roll) r."""
    c, s = math.cos(q[9]), math.sin(q[9])
    lat = -pz * math.sin(q[8])                   # y of the point after roll (leaning right -> y < 0)
    return q[6] + px * c - lat * s, q[7] + px * s + lat * c


@njit(cache=True)
def _wrap_pi(a):
    """a wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _interp(x, xs, ys):
    return np.interp(x, xs, ys)


@njit(cache=True)
def _tyre_pair(pv_f, pv_r, ts, lin, cfg, q, u, par, aux, dt, tyre, res):
    """Tyre forces of both wheels at the relaxed slips; advance the relaxation. tyre (10,) as
    observer.forces.assemble TYRE_NAMES; res (8,) = kappa_ss, alpha_ss, vx per wheel (front, rear), fz_f, fz_r."""
    vmin = par[P_VMIN]
    for w in range(2):
        if w == 0:
            fz = par[P_KZF] * q[2] + par[P_CZF] * u[2]
            vx = lin[ctab.L_CVF_X]
            vsy = lin[ctab.L_SVF_Y]
            spin = lin[ctab.L_SPIN_F]
            gamma = cfg[ctab.C_CAMBER_F]
            re = aux[A_REF]
            pv = pv_f
        else:
            fz = par[P_KZR] * q[3] + par[P_CZR] * u[3]
            vx = lin[ctab.L_CVR_X]
            vsy = lin[ctab.L_SVR_Y]
            spin = lin[ctab.L_SPIN_R]
            gamma = cfg[ctab.C_CAMBER_R]
            re = aux[A_RER]
            pv = pv_r
        if fz < 0.0:
            fz = 0.0
        avx = abs(vx) if abs(vx) > vmin else vmin
        # slip of a cambered tyre (5.2.11, as observer/model/tyre_law.py rolling_slip and the truth
        # plant): kappa = (Omega (r_e - rho_0) - Vsx)/|Vx|, rho_0 = z(0) - q cos(gamma); upright this is
        # MF's (Omega r_e - Vx)/|Vx|, at camber the rolling radius is r_e + z(gamma) - z(0)
        if w == 0:
            vsx = lin[ctab.L_SVF_X]
            rho0 = par[P_Z0F] - q[2] * math.cos(gamma)
        else:
            vsx = lin[ctab.L_SVR_X]
            rho0 = par[P_Z0R] - q[3] * math.cos(gamma)
        kappa = (spin * (re - rho0) - vsx) / avx
        alpha = math.atan(vsy / avx)
        k0 = ts[2 * w]
        a0 = ts[2 * w + 1]
        fx, fy, mx, my, mz, sx, sy, re_new = tyre_scalar(pv, fz, k0, a0, gamma, vx, 0.0)
        ts[2 * w] = relax_step(k0, kappa, vx, sx, dt)
        ts[2 * w + 1] = relax_step(a0, alpha, vx, sy, dt)
        if re_new > 0.05:
            if w == 0:
                aux[A_REF] = re_new
            else:
                aux[A_RER] = re_new
        tyre[3 * w] = fx
        tyre[3 * w + 1] = fy
        tyre[3 * w + 2] = fz
        tyre[6 + 2 * w] = mx
        tyre[7 + 2 * w] = mz
        res[3 * w] = kappa
        res[3 * w + 1] = alpha
        res[3 * w + 2] = vx
        res[6 + w] = fz


@njit(cache=True)
def _lateral_velocity_step(x, aux, par, meas, lin, cfg, prof_r, h, v, ok):
    """Lateral velocity from the accelerometers (config ``lateral_velocity``; module docstring 2e).

    Heading frame H (yaw only), A = H Rx(phi) Ry(-mu). The IMU's specific force f and rates w (A axes)
    give the H-lateral acceleration of the IMU point P, a_Py = [Rx(phi) Ry(-mu) f]_y (gravity has no
    H-y part), and so its lateral velocity z by integration in the rotating frame,
        z' = a_Py - psi' v,   psi' = w_hz + mu' sin(phi)  (w_hz = psi' - mu' sin(phi) for A's pitch rate),
    and the rear tyre's lateral slip velocity (its material point at the contact: frame A plus the
    swing-arm's rotation relative to A) by the rigid-body transfer from P to the contact:
        w_kin = z + off,   off = -w_hz dx_P + w_hx h_P + l_sa u2 sin(phi),
    dx_P the IMU ahead of the rear axle, h_P the IMU's height above the road (axle height from the
    rear profile at the camber + the IMU above the axle), l_sa the swing-arm's x length (pivot ahead
    of the axle; q2 increasing moves the axle down). Checked on simulated laps against the truth's
    rear slip velocity: 0.02 m/s rms after a 0.3 Hz high-pass (0.06 m/s without the swing-arm term).
    z drifts (roll error x g, noise) and is anchored to the model's own value with a slow time
    constant; the model's lateral velocity (u7, u8 across the heading) is corrected by the
    high-passed difference only, so that at low frequency the model's own force balance (tyre
    slips) stays in charge and a constant accelerometer error changes nothing."""
    if not ok or not (meas[M_AX] == meas[M_AX] and meas[M_AY] == meas[M_AY] and meas[M_AZ] == meas[M_AZ]):
        aux[A_VY_KIN] = np.nan
        return
    phi = aux[A_ROLL_ATT] if par[P_VY_ROLLSRC] > 0.5 else x[17]
    mu = cfg[ctab.C_MU]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cmu, smu = math.cos(mu), math.sin(mu)
    f_hy = cphi * meas[M_AY] - sphi * (smu * meas[M_AX] + cmu * meas[M_AZ])
    w_hx = cmu * meas[M_WX] - smu * meas[M_WZ]
    w_hz = sphi * meas[M_WY] + cphi * (smu * meas[M_WX] + cmu * meas[M_WZ])
    gam = cfg[ctab.C_CAMBER_R]
    pc = profile_contact(prof_r, gam)
    h_p = pc[1] * math.cos(gam) - pc[0] * math.sin(gam) + par[P_VY_DZ] * cphi
    off = -w_hz * par[P_VY_DX] + w_hx * h_p + par[P_VY_SA] * x[2] * sphi
    vpm = lin[ctab.L_SVR_Y] - off                 # the model's lateral velocity of P
    if not aux[A_VY_KIN] == aux[A_VY_KIN]:
        aux[A_VY_KIN] = vpm
        aux[A_VY_DLP] = 0.0
    psi_rate = w_hz + lin[ctab.L_MU_RATE] * sphi  # the heading's rate: w_hz = psi' - mu' sin(phi)
    aux[A_VY_KIN] += h * (f_hy - psi_rate * v)
    aux[A_VY_KIN] += par[P_VY_ANCHOR] * h * (vpm - aux[A_VY_KIN])
    d = aux[A_VY_KIN] - vpm
    aux[A_VY_DLP] += par[P_VY_HP] * h * (d - aux[A_VY_DLP])
    dv = par[P_VY_GAIN] * (d - aux[A_VY_DLP])
    c19, s19 = math.cos(x[19]), math.sin(x[19])
    x[12] -= s19 * dv
    x[14] += c19 * dv


@njit(cache=True)
def _heading_speeds(x, u_h):
    """u (11) with (u7, u8) turned into the heading frame (the tables' frame)."""
    c, s = math.cos(x[19]), math.sin(x[19])
    for r in range(11):
        u_h[r] = x[2 * r]
    u_h[6] = c * x[12] + s * x[14]
    u_h[7] = -s * x[12] + c * x[14]


@njit(cache=True)
def _put_innov(out, base, nu, var, used):
    out[base] = nu
    out[base + 1] = var
    out[base + 2] = nu * nu / var if used else np.nan
    out[base + 3] = 1.0 if used else 0.0


@njit(cache=True)
def _initialise(x, ts, kfx, kfP, kfP0, kf_last, sc, use, aux, meas, fresh, par, qn, q_ref, q2_tab_mm,
                q2_tab_rad):
    for r in range(11):
        x[2 * r] = 0.0
        x[2 * r + 1] = q_ref[r]
    for t in range(4):
        x[2 * t + 1] = qn[t]
    q1m = par[P_TRAVEL] - meas[M_FORK] * 1e-3
    if q1m == q1m:
        x[1] = min(max(q1m, par[P_Q1MIN]), par[P_Q1MAX])
    q2m = _interp(meas[M_REAR], q2_tab_mm, q2_tab_rad)
    if q2m == q2m:
        x[3] = min(max(q2m, par[P_Q2MIN]), par[P_Q2MAX])
    wf = meas[M_WF] if meas[M_WF] == meas[M_WF] else 0.0
    wr = meas[M_WR] if meas[M_WR] == meas[M_WR] else 0.0
    v0 = wf * aux[A_REF] if wf > 0.0 else max(meas[M_GSPD], 0.0)
    x[8] = wf if wf > 0.0 else v0 / aux[A_REF]
    x[10] = wr if wr > 0.0 else v0 / aux[A_RER]
    x[12] = v0                     # heading 0 until the GPS course sets it
    x[14] = 0.0
    # roll from the steady-turn relation at the measured yaw rate
    if v0 > par[P_RRVMIN]:
        x[17] = math.atan(-v0 * meas[M_WZ] / par[P_G])
    for k in range(4):
        ts[k] = 0.0
    kfx[0] = v0
    kfx[1] = 0.0
    for i in range(2):
        for j in range(2):
            kfP[i, j] = kfP0[i, j]
    kf_last[0] = np.nan
    kf_last[1] = np.nan
    sc[0] = 0.0
    sc[1] = 0.0
    for k in range(use.shape[0]):
        use[k] = 0.0
    for k in _AUX_ZERO_ON_INIT:
        aux[k] = 0.0
    for k in _AUX_NAN_ON_INIT:
        aux[k] = np.nan
    aux[A_RREF] = x[17]
    aux[A_ROLL_ATT] = x[17]
    aux[A_INIT] = 1.0


@njit(cache=True)
def _clutch_gear(aux, par, misc, rpm_meas, u6, w_meas, braking, n_gears, dt):
    """Clutch state and engaged gear from the logged engine speed against the model's rear wheel (the log
    has no clutch channel; the gear channel is the logger's calculated gear from rpm and GPS speed, 6.6.3,
    which lags a shift and names a gear whenever the free-revving engine passes its ratio).

    e_g = |rpm - 60/(2 pi) N_g w| / max(60/(2 pi) N_g w, 1000) per gear g, the smaller of w = the model's u6
    and w = the logged rear wheel speed (the model's slip may be off under hard drive; the pulse channel
    lags a fast spin-up); tol = clutch_tolerance. While braking (``braking``: a brake pressure above
    clutch_braking_bar) only the logged wheel holds an engaged clutch in: there the clutch is pulled for
    a down-shift, and the engaged model's u6 follows the free engine (its deceleration, then the blip,
    through the engine torque and the reflected crank inertia), so the model's own u6 would keep it in.
    Engaged in gear g: stays while e_g <= tol; a jump to another gear within tol inside clutch_out_s is a
    clutchless up-shift (the ignition cut of 7.3.2: the engine is on the next ratio at once); e_g > tol for
    clutch_out_s -> out (a pulled lever: the engine runs free, blips on a down-shift). Out: engaged again
    in the best gear once it has matched within tol for clutch_in_s (a blip sweeps through the ratios in
    a few ms, the released clutch holds the engine on one). Returns (engaged, gear)."""
    tol = par[P_CLUTCH]
    best = 0
    e_best = 1e9
    for g in range(1, n_gears + 1):
        rw = RPM_PER_RADPS * misc[10 + g] * u6
        e = abs(rpm_meas - rw) / max(rw, 1000.0)
        rw = RPM_PER_RADPS * misc[10 + g] * w_meas
        e = min(e, abs(rpm_meas - rw) / max(rw, 1000.0))
        if e < e_best:
            e_best = e
            best = g
    if aux[A_CL_ON] > 0.5:
        ge = int(aux[A_CL_GEAR])
        rw = RPM_PER_RADPS * misc[10 + ge] * u6
        rm = RPM_PER_RADPS * misc[10 + ge] * w_meas
        # while braking only the logged wheel counts (docstring: the model's u6 follows a free engine)
        hold_m = abs(rpm_meas - rw) <= tol * max(rw, 1000.0) and not braking
        if abs(rpm_meas - rm) <= tol * max(rm, 1000.0) or hold_m:
            aux[A_CL_TOUT] = 0.0
        else:
            aux[A_CL_TOUT] += dt
            if e_best <= tol and best != ge and aux[A_CL_TOUT] <= par[P_CL_OUT] + 0.5 * dt:
                aux[A_CL_GEAR] = float(best)
                aux[A_CL_TOUT] = 0.0
            elif aux[A_CL_TOUT] >= par[P_CL_OUT]:
                aux[A_CL_ON] = 0.0
                aux[A_CL_TIN] = 0.0
                aux[A_CL_CAND] = 0.0
    if aux[A_CL_ON] < 0.5:
        if e_best <= tol:
            if float(best) == aux[A_CL_CAND]:
                aux[A_CL_TIN] += dt
            else:
                aux[A_CL_CAND] = float(best)
                aux[A_CL_TIN] = dt
            if aux[A_CL_TIN] >= par[P_CL_IN] - 0.5 * dt:
                aux[A_CL_ON] = 1.0
                aux[A_CL_GEAR] = float(best)
                aux[A_CL_TOUT] = 0.0
        else:
            aux[A_CL_TIN] = 0.0
            aux[A_CL_CAND] = 0.0
    if aux[A_CL_ON] > 0.5:
        return True, int(aux[A_CL_GEAR])
    return False, 0


@njit(cache=True)
def thesis_step(x, ts, kfx, kfP, kfP0, kf_rej, kf_last, kf_out, sc, use, aux, meas, fresh, n_ticks, out,
                par, q_ref, s_roll, s_steer, s_qn, s_Mt, s_pairs, k_JT, k_CT,
                f_spring, f_dv, f_df, r_q2, r_dl, r_st, r_dv, r_dt, chain_p, aero_p,
                e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc, refl_inertia,
                pv_f, pv_r, prof_f, prof_r, kf_p, sc_gains, use_p, tc_roll, tc_tgt, q2_tab_mm, q2_tab_rad,
                st_tab_mm, st_tab_rad, lin, cfg, u_h, tyre, res, drv, u_in, diag):
    """One 800 Hz tick of the observer (module docstring). All arrays in place; ``out`` (N_OUT) receives
    the estimates. lin, cfg, u_h, tyre, res, drv, u_in, diag are scratch arrays."""
    dt = par[P_DT]
    if aux[A_INIT] == 0.0:
        # start on the first wheel-speed pulse (the channels read 0 until then), or at standstill
        moving = meas[M_WF] > 0.0
        standing = meas[M_GSPD] == meas[M_GSPD] and meas[M_GSPD] < par[P_VMIN] and meas[M_WF] == 0.0
        if not (moving or standing):
            for k in range(out.shape[0]):
                out[k] = np.nan
            return
        _initialise(x, ts, kfx, kfP, kfP0, kf_last, sc, use, aux, meas, fresh, par, s_qn, q_ref,
                    q2_tab_mm, q2_tab_rad)
    aux[A_TICK] += 1.0

    # ---------------------------------------------------------------- driver inputs (logged)
    thr = meas[M_THR] * 0.01
    if not thr == thr:
        thr = 0.0
    thr = min(max(thr, 0.0), 1.0)
    gear_f = meas[M_GEAR] if meas[M_GEAR] == meas[M_GEAR] else 0.0
    gear = int(gear_f + 0.5)
    n_gears = refl_inertia.shape[0] - 1
    if gear < 0 or gear > n_gears:
        gear = 0
    rpm_meas = meas[M_RPM] if meas[M_RPM] == meas[M_RPM] else 0.0
    if par[P_CL_IN] > 0.0:
        # clutch and gear judged from the engine speed (_clutch_gear); the gear channel only names the
        # gear while the clutch is out (no drive either way)
        w_r = meas[M_WR] if meas[M_WR] == meas[M_WR] else x[10]
        braking = meas[M_BF] > par[P_CL_BRAKE] or meas[M_BR] > par[P_CL_BRAKE]
        engaged, gear_e = _clutch_gear(aux, par, misc, rpm_meas, x[10], w_r, braking, n_gears,
                                       dt * max(n_ticks, 1.0))
        if engaged:
            gear = gear_e
        ratio = misc[10 + gear]
    else:
        ratio = misc[10 + gear]
        engaged = False
        if gear > 0:
            rpm_wheel = RPM_PER_RADPS * ratio * x[10]
            engaged = abs(rpm_meas - rpm_wheel) <= par[P_CLUTCH] * max(rpm_wheel, 1000.0)
    bf = meas[M_BF] if meas[M_BF] == meas[M_BF] else 0.0
    br = meas[M_BR] if meas[M_BR] == meas[M_BR] else 0.0
    drv[0] = thr
    drv[1] = float(gear)
    drv[2] = 1.0 if engaged else 0.0
    drv[3] = max(bf, 0.0)
    drv[4] = max(br, 0.0)
    drv[5] = aux[A_TSTEER]
    drv[6] = aux[A_OFFSET]
    drv[7] = rpm_meas
    drv[8] = 0.0
    drv[9] = 0.0
    drv[10] = aux[A_DU6]
    k66 = refl_inertia[gear] if engaged else 0.0

    # ---------------------------------------------------------------- 1. predict
    nt = int(n_ticks)
    if nt < 1:
        nt = 1
    if nt > par[P_MAXTICKS]:
        nt = int(par[P_MAXTICKS])
    q = np.empty(11)
    u = np.empty(11)
    omega = np.empty(3)
    v_before = 0.0
    for _ in range(nt):
        for r in range(11):
            u[r] = x[2 * r]
            q[r] = x[2 * r + 1]
        _heading_speeds(x, u_h)
        v_before = u_h[6]
        contact_outputs(q, u_h, s_roll, s_steer, s_qn, k_JT, k_CT, lin, cfg)
        _tyre_pair(pv_f, pv_r, ts, lin, cfg, q, u, par, aux, dt, tyre, res)
        omega[0] = lin[ctab.L_WX]
        omega[1] = lin[ctab.L_WY]
        omega[2] = lin[ctab.L_WZ]
        assemble_u_in(q, u, drv, tyre, omega, u_in, diag, f_spring, f_dv, f_df, r_q2, r_dl, r_st, r_dv,
                      r_dt, chain_p, aero_p, e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc)
        ud = sched_udot(x, u_in, s_roll, s_steer, s_qn, s_Mt, s_pairs, k66)
        for r in range(11):
            x[2 * r] += dt * ud[r]
            x[2 * r + 1] += dt * x[2 * r]
        aux[A_DU6] = ud[5]
        drv[10] = ud[5]

    # forces of this step (estimates), before the correction
    fz_f = res[6]
    fz_r = res[7]
    out[O_FXF] = tyre[0]
    out[O_FYF] = tyre[1]
    out[O_FZF] = tyre[2]
    out[O_FXR] = tyre[3]
    out[O_FYR] = tyre[4]
    out[O_FZR] = tyre[5]
    out[_MZF] = tyre[7]
    out[_MZR] = tyre[9]
    out[_ENG_RPM] = diag[0]
    out[_DRIVE_T] = diag[2]

    # ---------------------------------------------------------------- 2. correct
    for r in range(11):
        u[r] = x[2 * r]
        q[r] = x[2 * r + 1]
    _heading_speeds(x, u_h)
    contact_outputs(q, u_h, s_roll, s_steer, s_qn, k_JT, k_CT, lin, cfg)
    v_model = u_h[6]
    a_model = (v_model - v_before) / (dt * nt)
    aux[A_AMODEL] = a_model

    # 2a. wheel-speed Kalman filter (rows u5, u6)
    re_f = aux[A_REF]
    re_r = aux[A_RER]
    vm = v_model if abs(v_model) > par[P_VMIN] else par[P_VMIN]
    h_f = x[8] * re_f / vm
    h_r = x[10] * re_r / vm
    wf = meas[M_WF]
    wr = meas[M_WR]
    for _ in range(nt - 1):                      # lost ticks: predict only
        kfx[0] += dt * (a_model + kfx[1])
    wheel_kf_step(kfx, kfP, kf_rej, kf_last, kf_p, a_model, wf, wr, re_f, re_r, h_f, h_r, ts[0], ts[2],
                  kf_out)
    if abs(v_model) > par[P_VMIN]:
        sf = kfx[0] / v_model
        if sf > 0.5 and sf < 2.0:
            x[8] *= sf
            x[10] *= sf
            x[12] *= sf
            x[14] *= sf
            for r in range(ctab.L_SPIN_R + 1):   # velocity rows scale with the ground speed and spins
                lin[r] *= sf
        # wheel spins towards the (lag-compensated) new pulse-sensor values: what is left of each
        # wheel innovation after the speed correction is the model's slip error (rows u5, u6)
        ks = par[P_KSPIN]
        if ks > 0.0:
            if kf_out[O_NEW_F] > 0.5 and kf_out[O_USED_F] > 0.5:
                x[8] += ks * (kf_out[O_Y_F] / re_f - x[8] * (1.0 - 1.0 / sf))
            if kf_out[O_NEW_R] > 0.5 and kf_out[O_USED_R] > 0.5:
                x[10] += ks * (kf_out[O_Y_R] / re_r - x[10] * (1.0 - 1.0 / sf))
    else:
        kfx[0] = v_model                         # standstill: the filter follows the model
    _put_innov(out, _IN_WF, kf_out[O_Y_F] / re_f, kf_out[O_S_F] / (re_f * re_f), kf_out[O_USED_F] > 0.5)
    _put_innov(out, _IN_WR, kf_out[O_Y_R] / re_r, kf_out[O_S_R] / (re_r * re_r), kf_out[O_USED_R] > 0.5)
    if not kf_out[O_NIS_F] == kf_out[O_NIS_F]:
        out[_IN_WF + 2] = np.nan
    if not kf_out[O_NIS_R] == kf_out[O_NIS_R]:
        out[_IN_WR + 2] = np.nan

    # 2b. suspension strokes (rows q1, q2): steady-state Kalman gains on (q, u)
    q1m = par[P_TRAVEL] - meas[M_FORK] * 1e-3
    nu1 = q1m - x[1]
    use1 = nu1 == nu1 and fresh[M_FORK]
    # two bands: the slow correction on nu, and a faster one on nu's high-passed part only
    # (nu - its low-pass), so that a constant sensor offset settles as with the slow one alone and
    # stays in the innovation (what discovery fits), while the 2-20 Hz stroke motion is followed
    if use1:
        aux[A_NU1LP] += par[P_NULP] * (nu1 - aux[A_NU1LP])
        hp1 = nu1 - aux[A_NU1LP]
        x[1] += par[P_L1F] * nu1 + par[P_L1F_HP] * hp1
        x[0] += par[P_L2F] * nu1 + par[P_L2F_HP] * hp1
    else:
        nu1 = 0.0 if not nu1 == nu1 else nu1
    _put_innov(out, _IN_FORK, nu1, par[P_SFORK], use1)
    q2m = _interp(meas[M_REAR], q2_tab_mm, q2_tab_rad)
    nu2 = q2m - x[3]
    use2 = nu2 == nu2 and fresh[M_REAR]
    if use2:
        aux[A_NU2LP] += par[P_NULP] * (nu2 - aux[A_NU2LP])
        hp2 = nu2 - aux[A_NU2LP]
        x[3] += par[P_L1R] * nu2 + par[P_L1R_HP] * hp2
        x[2] += par[P_L2R] * nu2 + par[P_L2R_HP] * hp2
    else:
        nu2 = 0.0 if not nu2 == nu2 else nu2
    _put_innov(out, _IN_SA, nu2, par[P_SSA], use2)
    # steer q11 from the steering-damper potentiometer (6.6.9, logged by the thesis's bike but not in
    # its C): the same second-order correction of (q11, u11). The model alone cannot follow a rider's
    # steering torque (the gyro-error torque only reacts to what the rates already show), and its
    # steer sets the front slip angle: 0.3 deg of steer error is the whole front slip angle.
    steer_m = _interp(meas[M_STEER], st_tab_mm, st_tab_rad)
    nus = steer_m - x[21]
    aux[A_STEER_AGE] += nt
    if nus == nus and fresh[M_STEER] and par[P_LSQ] > 0.0:
        x[21] += par[P_LSQ] * nus
        x[20] += par[P_LSU] * nus
        # steer rate from the differenced stroke (the potentiometer resolves ~1e-5 rad, so the rate
        # is good to ~0.02 rad/s): a rate row damps the model's wobble instead of stiffening it
        if aux[A_STEER_PREV] == aux[A_STEER_PREV] and par[P_LSV] > 0.0:
            rate_m = (steer_m - aux[A_STEER_PREV]) / (dt * aux[A_STEER_AGE])
            x[20] += par[P_LSV] * (rate_m - x[20])
        aux[A_STEER_PREV] = steer_m
        aux[A_STEER_AGE] = 0.0
        # unknown steering torque (the rider's) as a random-walk disturbance state, driven by the
        # steer innovation: the integral part of the third-order steer observer
        lim_s = par[P_STIMAX]
        aux[A_STEER_DIST] = min(max(aux[A_STEER_DIST] + par[P_LST] * nus, -lim_s), lim_s)

    # 2c. rate gyros (rows w1-w3) and the roll reference (row q9) -> steering torque
    roll = x[17]
    e_x = meas[M_WX] - lin[ctab.L_WX]
    e_y = meas[M_WY] - lin[ctab.L_WY]
    e_z = meas[M_WZ] - lin[ctab.L_WZ]
    gy_ok = e_x == e_x and e_y == e_y and e_z == e_z
    vg = par[P_VGYRO]
    _put_innov(out, _IN_WX, e_x, vg, gy_ok and fresh[M_WX])
    _put_innov(out, _IN_WY, e_y, vg, gy_ok and fresh[M_WY])
    _put_innov(out, _IN_WZ, e_z, vg, gy_ok and fresh[M_WZ])
    v = kfx[0]
    yaw_rate_meas = math.sin(roll) * meas[M_WY] + math.cos(roll) * meas[M_WZ]
    # rider CoM (4.6): accelerometer usability and eq. 4.11 / surrogate
    ay = meas[M_AY]
    az = meas[M_AZ]
    ay_s, az_s = surrogate_accelerations(roll, v, yaw_rate_meas, par[P_SURK], par[P_G])
    # the surrogate's a'_y is the hang-off part; add the lean of the bike against the resultant that
    # the tyre profile alone gives (no rider offset: T_y + Z a_y/a_z = 0, eq. 4.11), so that a rider
    # on the centre plane (surrogate gain 0) gives A_y = 0
    yf = profile_contact(prof_f, cfg[ctab.C_CAMBER_F])[0]
    yr = profile_contact(prof_r, cfg[ctab.C_CAMBER_R])[0]
    t_y = wheelbase_line_offset_m(yf, yr, par[P_COMFRAC])
    if par[P_SUR_GEOM] > 0.5:
        ay_s -= az_s * t_y / par[P_COMZ]
    acc_ok = ay == ay and az == az
    if acc_ok:
        usability_step(use, use_p, ay, az, ay_s, az_s)
    usable = acc_ok and use[S_USABLE] > 0.5
    if usable:
        ay_u = use[S_AY]
        az_u = use[S_AZ]
    else:
        ay_u = ay_s
        az_u = az_s
    if az_u < par[P_MINAZ]:
        az_u = par[P_MINAZ]
    off = rider_offset_scalar(ay_u, az_u, t_y, par[P_COMZ], par[P_MRATIO])     # eq. 4.11
    off = min(max(off, -par[P_MAXOFF]), par[P_MAXOFF])
    aux[A_OFFSET] = off
    # roll reference: steady-turn lean of the resultant plus the bike's lean against it (gyro_correction)
    rr_ok = gy_ok and v > par[P_RRVMIN]
    if rr_ok:
        rr = roll_reference_rad(v, yaw_rate_meas, par[P_G], ay_u, az_u)
        aux[A_RREF] += par[P_RRALPHA] * (rr - aux[A_RREF])
    roll_err = aux[A_RREF] - roll
    _put_innov(out, _IN_ROLL, roll_err, par[P_VROLL], rr_ok)
    # roll error estimate E = phi_att - roll: phi_att is the roll of an attitude filter on the gyros,
    # phi' = w1 - mu w3 (rows w1, w3 with the frame pitch mu of the model, the w3 part of w1 that a
    # pitched frame A sees in a turn; checked against the plant's roll rate on simulated laps:
    # 0.005 rad/s rms, 0.009 without the mu term, whose bias alone integrates to ~14 deg in 2 min),
    # anchored to the roll reference with a slow time constant (attitude.roll_anchor_tau_s): the
    # reference is right on average but off by ~10 deg in transients (roll leads the yaw rate), the
    # integrated gyro is right in transients and drifts only with gyro bias and pitch error.
    # The anchor acts only where the steady-turn relation holds: roll rate (w1 - mu w3) below
    # att_max_rate and |roll| below att_max_roll. In roll-in/out the reference lags the roll by
    # degrees and at high lean it misses the wheels' gyroscopic and CoM-radius terms (+-2 deg on
    # simulated laps); an ungated anchor averages those into the roll (0.75 deg under-lean at 45-60 deg).
    roll_rate_att = 0.0
    if gy_ok:
        mu = cfg[ctab.C_MU]
        roll_rate_att = meas[M_WX] - mu * meas[M_WZ]
        aux[A_ROLL_ATT] += roll_rate_att * dt * nt
    if rr_ok and abs(roll_rate_att) < par[P_ATT_RATE] and abs(aux[A_ROLL_ATT]) < par[P_ATT_ROLL]:
        aux[A_ROLL_ATT] += par[P_ATT_ALPHA] * nt * (aux[A_RREF] - aux[A_ROLL_ATT])
    aux[A_EROLL] = aux[A_ROLL_ATT] - roll
    t = steering_correction_step(sc, sc_gains, e_x if gy_ok else 0.0, e_y if gy_ok else 0.0,
                                 e_z if gy_ok else 0.0, roll, aux[A_EROLL])
    if gy_ok:
        e_psi = math.sin(roll) * e_y + math.cos(roll) * e_z
        aux[A_INTY] -= par[P_KIY] * e_psi * dt * nt
    aux[A_INTR] += par[P_KIR] * aux[A_EROLL] * dt * nt
    lim = par[P_INTMAX]
    aux[A_INTY] = min(max(aux[A_INTY], -lim), lim)
    aux[A_INTR] = min(max(aux[A_INTR], -lim), lim)
    t += aux[A_INTY] + aux[A_INTR]
    # steer-angle error (row q11) as steering torque too: the torque the model's steer equation lacks
    if nus == nus and fresh[M_STEER]:
        t += par[P_KSTT] * nus
    # gains scheduled on speed: the steer-torque-to-roll response stiffens with speed (gyroscopic)
    f_v = v / par[P_VREF]
    f_v = min(max(f_v, par[P_FVMIN]), par[P_FVMAX])
    t *= f_v
    t += aux[A_STEER_DIST]                       # the estimated rider torque is not speed-scaled
    tmax = sc_gains[5]
    aux[A_TSTEER] = min(max(t, -tmax), tmax)
    # direct state correction, rows w1 (u9), q9 and the yaw rate (u10): the K (y - C x) of 4.12 for
    # the lateral states, so the model's roll cannot wander while the torque loop settles it
    if gy_ok:
        x[16] += par[P_LW] * e_x
        x[18] += par[P_LPSI] * (math.sin(roll) * e_y + math.cos(roll) * e_z)
    if rr_ok or gy_ok:
        x[17] += par[P_LRQ] * aux[A_EROLL]
        x[16] += par[P_LRU] * aux[A_EROLL]
    if par[P_VY_ON] > 0.5:
        _lateral_velocity_step(x, aux, par, meas, lin, cfg, prof_r, dt * nt, v, gy_ok and usable)

    # 2d. GPS (optional): antenna point towards the fix, yaw towards the course
    if fresh[M_LAT] and fresh[M_LON] and meas[M_LAT] == meas[M_LAT] and meas[M_LON] == meas[M_LON] \
            and (meas[M_LAT] != aux[A_LAST_LAT] or meas[M_LON] != aux[A_LAST_LON]):
        aux[A_LAST_LAT] = meas[M_LAT]
        aux[A_LAST_LON] = meas[M_LON]
        ge, gn = enu_from_geodetic(meas[M_LAT], meas[M_LON], par[P_ALT0], par[P_LAT0], par[P_LON0], par[P_ALT0])
        # initial heading and position from the first GPS course always; continuous pull only if enabled
        if par[P_GPS_ON] > 0.5 or aux[A_YAW_INIT] == 0.0:
            for r in range(11):
                q[r] = x[2 * r + 1]
            axm, aym = _point_on_a(q, par[P_ANTX], par[P_ANTZ])
            # the fix is latency_s old: compare it with where the antenna was then
            axm -= par[P_GPS_LAT] * x[12]
            aym -= par[P_GPS_LAT] * x[14]
            if aux[A_GPS_HAVE] > 0.5 and v > par[P_GPS_VMIN] and (par[P_GPS_ON] > 0.5 or aux[A_YAW_INIT] == 0.0):
                dxg = ge - aux[A_GPS_X]
                dyg = gn - aux[A_GPS_Y]
                if dxg * dxg + dyg * dyg > 0.25:
                    course = math.atan2(dyg, dxg)
                    dpsi = _wrap_pi(course - x[19])
                    gain = 1.0 if aux[A_YAW_INIT] == 0.0 else par[P_GPS_YAW]
                    dy_ = gain * dpsi
                    c, s = math.cos(dy_), math.sin(dy_)
                    u7, u8 = x[12], x[14]
                    x[12] = c * u7 - s * u8
                    x[14] = s * u7 + c * u8
                    x[19] += dy_
                    if aux[A_YAW_INIT] == 0.0:
                        aux[A_YAW_INIT] = 1.0
                        x[13] += ge - axm
                        x[15] += gn - aym
            if aux[A_YAW_INIT] > 0.5 and par[P_GPS_ON] > 0.5:
                x[13] += par[P_GPS_POS] * (ge - axm)
                x[15] += par[P_GPS_POS] * (gn - aym)
        aux[A_GPS_X] = ge
        aux[A_GPS_Y] = gn
        aux[A_GPS_HAVE] = 1.0

    # ---------------------------------------------------------------- 4. TC / ABS
    for r in range(11):
        q[r] = x[2 * r + 1]
    v_ax_f = lin[ctab.L_CVF_X]
    v_ax_r = lin[ctab.L_CVR_X]
    # rolling radius at the camber: r_e + z(gamma) - z(0) (tyre profile, 4.13 "using the roll angle and
    # tyre profile data")
    rr_f = re_f + profile_contact(prof_f, cfg[ctab.C_CAMBER_F])[1] - par[P_Z0F]
    rr_r = re_r + profile_contact(prof_r, cfg[ctab.C_CAMBER_R])[1] - par[P_Z0R]
    kf_meas = slip_ratio(wf, rr_f, v_ax_f, par[P_SLIPV]) if wf == wf else 0.0
    kr_meas = slip_ratio(wr, rr_r, v_ax_r, par[P_SLIPV]) if wr == wr else 0.0
    red = tc_torque_reduction(kr_meas, q[8], tc_roll, tc_tgt, par[P_KTC])
    ff, act_f = abs_step(kf_meas, q[0], aux[A_ABSF] > 0.5, par[P_ABSTF], par[P_ABSSF], par[P_KABS],
                         par[P_ABSMIN], par[P_ABSDIS])
    fr, act_r = abs_step(kr_meas, -1.0e9, aux[A_ABSR] > 0.5, par[P_ABSTR], par[P_ABSSR], par[P_KABS],
                         par[P_ABSMIN], 1.0e9)
    aux[A_ABSF] = 1.0 if act_f else 0.0
    aux[A_ABSR] = 1.0 if act_r else 0.0

    # ---------------------------------------------------------------- 5. outputs
    c10, s10 = math.cos(q[9]), math.sin(q[9])
    out[O_SPEED] = math.sqrt(x[12] * x[12] + x[14] * x[14])
    out[O_ROLL] = q[8]
    out[O_YAW] = _wrap_pi(q[9])
    px, py = _point_on_a(q, par[P_POSX], par[P_POSZ])
    out[O_X] = px
    out[O_Y] = py
    out[O_STEER] = q[10]
    out[O_ALF] = res[1]                 # kinematic slips (the truth's definition); relaxed ones below
    out[O_ALR] = res[4]
    out[O_KAF] = res[0]
    out[O_KAR] = res[3]
    # divergence guard: a model state outside the tables' range (or not finite) restarts the observer
    # from the measurements on the next tick; counted in observer_resets
    bad = False
    for r in range(22):
        if not (x[r] == x[r]) or abs(x[r]) > 1.0e6:
            bad = True
    if abs(x[17]) > par[P_ROLL_MAX] or abs(x[21]) > par[P_STEER_MAX] or out[O_SPEED] > par[P_SPEED_MAX]:
        bad = True
    if bad:
        aux[A_INIT] = 0.0
        aux[A_RESETS] += 1.0
    out[_RESETS] = aux[A_RESETS]
    out[_RESETS + 1] = aux[A_EROLL]
    out[_LAG] = ts[1]
    out[_LAG + 1] = ts[3]
    out[_LAG + 2] = ts[0]
    out[_LAG + 3] = ts[2]
    out[O_TC] = red
    out[O_ABSF] = ff
    out[O_ABSR] = fr
    out[_FYFZF] = tyre[1] / fz_f if fz_f > 1.0 else np.nan
    out[_FYFZR] = tyre[4] / fz_r if fz_r > 1.0 else np.nan
    # camber thrust (Fy at zero slip angle) vs slip-generated Fy, every camber_every ticks
    every = int(par[P_CAMBER_EVERY])
    if every < 1 or int(aux[A_TICK]) % every == 0:
        aux[A_CTF] = tyre_scalar(pv_f, fz_f, ts[0], 0.0, cfg[ctab.C_CAMBER_F], lin[ctab.L_CVF_X], 0.0)[1]
        aux[A_CTR] = tyre_scalar(pv_r, fz_r, ts[2], 0.0, cfg[ctab.C_CAMBER_R], lin[ctab.L_CVR_X], 0.0)[1]
    out[_CTF] = aux[A_CTF]
    out[_CTF + 1] = tyre[1] - aux[A_CTF]
    out[_CTF + 2] = aux[A_CTR]
    out[_CTF + 3] = tyre[4] - aux[A_CTR]
    out[_CAMF] = cfg[ctab.C_CAMBER_F]
    out[_CAMF + 1] = cfg[ctab.C_CAMBER_R]
    out[_SUSP] = x[1]
    out[_SUSP + 1] = x[3]
    out[_SUSP + 2] = (par[P_TRAVEL] - x[1]) * 1e3
    out[_SUSP + 3] = q2m
    out[_SUSP + 4] = x[5]
    out[_SUSP + 5] = x[7]
    out[_SUSP + 6] = x[0]
    out[_SUSP + 7] = x[2]
    out[_SUSP + 8] = cfg[ctab.C_MU]
    out[_SUSP + 9] = x[18]
    out[_SUSP + 10] = x[16]
    out[_SUSP + 11] = x[20]
    out[_SUSP + 12] = aux[A_TSTEER]
    out[_SUSP + 13] = off
    out[_SUSP + 14] = 1.0 if usable else 0.0
    out[_SUSP + 15] = aux[A_RREF]
    out[_SUSP + 16] = kfx[1]
    out[_SUSP + 17] = a_model
    out[_SUSP + 18] = kf_meas
    out[_SUSP + 19] = kr_meas
    out[_WFM] = x[8]
    out[_WFM + 1] = x[10]
    out[_WFM + 2] = x[13]
    out[_WFM + 3] = x[15]


_MZF, _MZR = OUT["mz_front_nm"], OUT["mz_rear_nm"]
_ENG_RPM, _DRIVE_T = OUT["engine_rpm_model"], OUT["rear_drive_torque_nm"]
_FYFZF, _FYFZR = OUT["fy_fz_front"], OUT["fy_fz_rear"]
_CTF = OUT["camber_thrust_front_n"]
_CAMF = OUT["camber_front_rad"]
_SUSP = OUT["fork_extension_m"]
_WFM = OUT["wheel_front_model_radps"]
_LAG = OUT["slip_angle_front_lagged_rad"]
_RESETS = OUT["observer_resets"]
_IN_FORK, _IN_SA, _IN_WX, _IN_WY, _IN_WZ = (OUT[f"innov_{c}"] for c in ("fork", "swingarm", "wx", "wy", "wz"))
_IN_WF, _IN_WR, _IN_ROLL = OUT["innov_wheel_front"], OUT["innov_wheel_rear"], OUT["innov_roll"]
assert OUT["slip_ratio_meas_rear"] == _SUSP + 19 and OUT["y_rear_contact_m"] == _WFM + 3
assert OUT["swingarm_rate_radps"] == _SUSP + 7 and OUT["accel_usable"] == _SUSP + 14


# ============================================================================= packed entry point
# The daemon calls the kernel once per tick from Python; numba's dispatch costs ~0.3-0.5 us per array
# argument, so the state and the 1-D constants travel packed in two flat vectors (S, C with offsets).
_S_SIZES = (("x", 22), ("ts", 4), ("kfx", 2), ("kfP", 4), ("kfP0", 4), ("kf_last", 2), ("kf_out", KF_NOUT),
            ("sc", 2), ("use", N_STATE_USE), ("aux", N_AUX))
S_OFF: dict[str, tuple[int, int]] = {}
_o = 0
for _n, _k in _S_SIZES:
    S_OFF[_n] = (_o, _o + _k)
    _o += _k
N_S = _o
(_SX, _STS, _SKFX, _SKFP, _SKFP0, _SKFL, _SKFO, _SSC, _SUSE, _SAUX) = (S_OFF[n][0] for n, _ in _S_SIZES)
C_NAMES = ("par", "q_ref", "s_roll", "s_steer", "s_qn", "f_spring", "f_dv", "f_df", "r_q2", "r_dl", "r_st", "r_dv",
           "chain_p", "aero_p", "e_wrpm", "e_wtq", "e_crpm", "e_ctq", "e_th", "e_fr", "misc", "refl", "pv_f",
           "pv_r", "prof_f", "prof_r", "kf_p", "sc_gains", "use_p", "tc_roll", "tc_tgt", "q2_mm", "q2_rad",
           "steer_mm", "steer_rad")


@njit(cache=True)
def thesis_step_packed(S, rej, meas, fresh, n_ticks, out, C, off, Mt, pairs, JT, CT, r_dt):
    """thesis_step with the state in S (layout S_OFF) and the 1-D constants in C (C_NAMES, off)."""
    x = S[_SX:_SX + 22]
    ts = S[_STS:_STS + 4]
    kfx = S[_SKFX:_SKFX + 2]
    kfP = S[_SKFP:_SKFP + 4].reshape((2, 2))
    kfP0 = S[_SKFP0:_SKFP0 + 4].reshape((2, 2))
    kfl = S[_SKFL:_SKFL + 2]
    kfo = S[_SKFO:_SKFO + KF_NOUT]
    sc = S[_SSC:_SSC + 2]
    use = S[_SUSE:_SUSE + N_STATE_USE]
    aux = S[_SAUX:_SAUX + N_AUX]
    thesis_step(x, ts, kfx, kfP, kfP0, rej, kfl, kfo, sc, use, aux, meas, fresh, n_ticks, out,
                C[off[0]:off[1]], C[off[1]:off[2]], C[off[2]:off[3]], C[off[3]:off[4]], C[off[4]:off[5]],
                Mt, pairs, JT, CT,
                C[off[5]:off[6]], C[off[6]:off[7]], C[off[7]:off[8]], C[off[8]:off[9]], C[off[9]:off[10]],
                C[off[10]:off[11]], C[off[11]:off[12]], r_dt, C[off[12]:off[13]], C[off[13]:off[14]],
                C[off[14]:off[15]], C[off[15]:off[16]], C[off[16]:off[17]], C[off[17]:off[18]],
                C[off[18]:off[19]], C[off[19]:off[20]], C[off[20]:off[21]], C[off[21]:off[22]],
                C[off[22]:off[23]], C[off[23]:off[24]], C[off[24]:off[25]], C[off[25]:off[26]],
                C[off[26]:off[27]], C[off[27]:off[28]], C[off[28]:off[29]], C[off[29]:off[30]],
                C[off[30]:off[31]], C[off[31]:off[32]], C[off[32]:off[33]], C[off[33]:off[34]],
                C[off[34]:off[35]], np.empty(ctab.N_LIN), np.empty(ctab.N_CFG), np.empty(11), np.zeros(10), np.zeros(8),
                np.zeros(11), np.zeros(21), np.zeros(4))


@njit(cache=True)
def run_batch_packed(meas_mat, fresh_mat, nticks, out_mat, S, rej, C, off, Mt, pairs, JT, CT, r_dt):
    """thesis_step_packed over the rows of meas_mat (n, N_MEAS_IN); out_mat (n, N_OUT)."""
    for k in range(meas_mat.shape[0]):
        thesis_step_packed(S, rej, meas_mat[k], fresh_mat[k], nticks[k], out_mat[k], C, off, Mt, pairs, JT, CT,
                           r_dt)


# ============================================================================= Python side
def suspension_gains(dt: float, bandwidth_hz: float, damping_ratio: float) -> tuple[float, float]:
    """Gains (L_q per tick, L_u in 1/s per tick) of a second-order correction of a (q, u) pair,
    q += L_q nu, u += L_u nu: closed-loop error poles at s^2 + 2 zeta w s + w^2 (w = 2 pi f), i.e.
    L_q = 2 zeta w dt, L_u = w^2 dt. Kept well below the suspension modes (pitch/heave ~1.5-3 Hz,
    wheel hop ~10-15 Hz): a stiff correction of q1, q2 would make the suspension rigid in the model and
    leave the sprung mass bouncing on the tyres alone (lightly damped)."""
    w = 2.0 * math.pi * bandwidth_hz
    return 2.0 * damping_ratio * w * dt, w * w * dt


def steer_stroke_table(sensors_yaml) -> tuple[np.ndarray, np.ndarray]:
    """(stroke_mm, steer_rad) of the steering-damper potentiometer (6.6.9; configs/sensors.yaml
    ``steering``: rod end at arm_radius r from the steering axis, damper of length d transverse straight
    ahead): stroke = sqrt(2 r^2 (1 - cos s) + 2 r d sin s + d^2) - d, + extends steering left (ISO)."""
    s = load_yaml(sensors_yaml).child("steering")
    r, d = s.number("arm_radius_mm", gt=0), s.number("damper_length_mm", gt=0)
    steer = np.linspace(-0.6, 0.6, 1201)
    stroke = np.sqrt(2 * r * r * (1 - np.cos(steer)) + 2 * r * d * np.sin(steer) + d * d) - d
    if np.any(np.diff(stroke) <= 0):
        raise ValueError(f"{sensors_yaml}: steering: stroke not monotonic in the steer angle over +-0.6 rad")
    return stroke, steer


def combined_com(bike_root: ConfigNode) -> tuple[float, float, float, float]:
    """(x, z, total mass, mass of A) of bike + rider at the reference pose from the bike file: every
    body's mass centre, the wheels at their axles (rear contact at the origin, ISO x, z)."""
    bodies = bike_root.child("bodies")
    geo = bike_root.child("geometry")
    m_sum = mx = mz = 0.0
    for name in bodies.keys():
        b = bodies.child(name)
        m = b.number("mass_kg", ge=0)
        if "com" in b:
            c = b.array("com", ndim=1)
        elif name.startswith("rear_wheel"):
            c = geo.array("rear_axle", ndim=1)
        else:
            c = geo.array("front_axle", ndim=1)
        m_sum += m
        mx += m * c[0]
        mz += m * c[-1]
    return mx / m_sum, mz / m_sum, m_sum, bodies.child("main_frame_A").number("mass_kg", gt=0)


@dataclass
class ThesisObserverSetup:
    """Everything the kernel needs, built once from configs/observer.yaml (+ bike, tyres, tc_abs)."""
    params: tuple
    meas_channels: tuple[str, ...]
    kf_P0: np.ndarray
    source: str


class ThesisObserver:
    """The thesis observer as an ObserverCore (observer/api.py): ``step(sample) -> estimates``.

    Build: ``ThesisObserver.load(path=None)`` (configs/observer.yaml) or ``from_config(node)`` (the daemon's
    ``observer`` node: an optional ``thesis.config`` key names the observer YAML). Start-up builds the
    scheduled model and the kinematic tables (~2-10 s; numba caches the kernels on disk).
    ``run_log(log) -> dict of arrays`` runs a whole measured log in one numba loop (motobs estimate).
    """

    def __init__(self, config_file: str | Path | None = None):
        self.config_file = str(config_file or config_path("observer.yaml"))
        root = load_yaml(self.config_file)
        self._build(root)
        self._idx = None
        self.reset()
        self.warm_up()

    def warm_up(self) -> None:
        """Load (or compile) the numba kernels now, not on the first sample: a cached kernel of this
        size takes ~0.5-1 s to load, which would stall the daemon's first tick."""
        meas = np.zeros((2, N_MEAS_IN))
        fresh = np.ones((2, N_MEAS_IN), dtype=np.bool_)
        self.run_arrays(meas, fresh, np.ones(2))
        thesis_step_packed(self.S, self.kf_rej, meas[0], fresh[0], 1.0, self.out, self._C, self._off, *self._multi)
        self.reset()

    @classmethod
    def load(cls, path: str | Path | None = None) -> "ThesisObserver":
        return cls(path)

    @classmethod
    def from_config(cls, node: ConfigNode | None = None) -> "ThesisObserver":
        path = None
        if node is not None and "thesis" in node:
            t = node.child("thesis")
            if "config" in t:
                path = t.path_value("config")
        return cls(path)

    # ------------------------------------------------------------------------------------ build
    def _build(self, root: ConfigNode) -> None:
        from observer.control.crash_avoidance import CrashAvoidance
        from observer.estimator.gyro_correction import SteeringCorrection
        from observer.estimator.output_matrix import MeasurementNoise
        from observer.estimator.rider_com import AccelerometerUsability, RiderComParams
        from observer.estimator.wheel_speed_kf import WheelSpeedKFParams
        from observer.forces.assemble import BikeForces
        from observer.model.params import load_bike
        from observer.model.scheduled import ScheduledModel
        from observer.tyre.params import load_tir
        from observer.tyre.profile import TyreProfile

        th = root.child("thesis_observer")
        bike_path = Path(config_path(*Path(th.string("bike")).parts))
        self.bike = load_bike(bike_path)
        bike_root = load_yaml(bike_path)
        self.forces = BikeForces.from_config(bike_root)
        self.model = ScheduledModel(self.bike)
        self.tables = ctab.ContactTables.for_model(self.bike, self.model)
        kfp = WheelSpeedKFParams.from_config(root.child("wheel_speed_kf"))
        dt = kfp.dt_s
        self.dt = dt
        sc = SteeringCorrection.from_config(root.child("steering_correction"), dt)
        rc = RiderComParams.from_config(root.child("rider_com"))
        use = AccelerometerUsability(rc, dt)
        noise = MeasurementNoise.from_config(root.child("measurement"))
        ca = CrashAvoidance.from_config(config_path("tc_abs.yaml"))
        pv_f = load_tir(self.bike.front.tir).to_vector()
        pv_r = load_tir(self.bike.rear.tir).to_vector()
        prof_f = TyreProfile.from_tir(self.bike.front.tir).to_vector()
        prof_r = TyreProfile.from_tir(self.bike.rear.tir).to_vector()
        sus = th.child("suspension_correction")
        zeta = sus.number("damping_ratio", gt=0)
        l1f, l2f = suspension_gains(dt, sus.number("bandwidth_hz", gt=0), zeta)
        # the rear row may have its own bandwidth (config bandwidth_rear_hz; default: the same)
        bw_r = sus.number("bandwidth_rear_hz", gt=0) if "bandwidth_rear_hz" in sus else sus.number("bandwidth_hz", gt=0)
        l1r, l2r = suspension_gains(dt, bw_r, zeta)
        # dynamic band (config dynamic_bandwidth_hz, dynamic_bandwidth_rear_hz, offset_tau_s): extra gains
        # on the high-passed innovation so that above ~1/offset_tau the correction is that of the
        # dynamic bandwidth; 0 (absent) = off
        hp = [0.0, 0.0, 0.0, 0.0]
        nu_lp_alpha = 1.0
        if "dynamic_bandwidth_hz" in sus:
            gf = suspension_gains(dt, sus.number("dynamic_bandwidth_hz", gt=0), zeta)
            gr = suspension_gains(dt, sus.number("dynamic_bandwidth_rear_hz", gt=0), zeta)
            hp = [max(gf[0] - l1f, 0.0), max(gf[1] - l2f, 0.0), max(gr[0] - l1r, 0.0), max(gr[1] - l2r, 0.0)]
            nu_lp_alpha = dt / (sus.number("offset_tau_s", gt=0) + dt)
        s_fork = noise.sigma_fork_m ** 2 + sus.number("model_sigma_fork_m", gt=0) ** 2
        s_sa = noise.sigma_swingarm_rad ** 2 + sus.number("model_sigma_swingarm_rad", gt=0) ** 2
        st = th.child("steering")
        inj = th.child("state_correction")
        stc = th.child("steer_correction")
        l_sq, l_su = suspension_gains(dt, stc.number("bandwidth_hz", gt=0), stc.number("damping_ratio", gt=0))
        if not stc.boolean("enabled"):
            l_sq = l_su = 0.0
        l_rq, l_ru = suspension_gains(dt, inj.number("roll_bandwidth_hz", ge=0), inj.number("roll_damping_ratio", gt=0))
        pos = th.child("position")
        gps = th.child("gps_correction")
        track = load_yaml(config_path(*Path(pos.string("origin_track")).parts))
        org = track.child("gps_origin")
        com_x, com_z, m_tot, m_a = combined_com(bike_root)
        wheelbase = bike_root.child("geometry").array("front_axle", ndim=1)[0]
        travel = bike_root.child("front_suspension").child("spring").number("travel_m", gt=0)
        sensor = self.forces.rear.sensor
        q2_mm = np.linspace(0.0, 75.0, 751)
        q2_rad = np.asarray(sensor.q2_from_sensor_mm(q2_mm), float)
        st_mm, st_rad = steer_stroke_table(config_path("sensors.yaml"))
        gb = self.forces.gearbox
        refl = np.array([0.0] + [self.forces.rear_reflected_inertia_kgm2(g, True)
                                 for g in range(1, len(gb.overall_ratios()))])
        af, ar = ca.abs_front, ca.abs_rear
        p = np.zeros(N_PAR)
        vals = {
            "dt": dt, "kz_f": self.bike.front.vertical_stiffness_npm, "cz_f": self.bike.front.vertical_damping_nspm,
            "kz_r": self.bike.rear.vertical_stiffness_npm, "cz_r": self.bike.rear.vertical_damping_nspm,
            "fork_travel": travel, "v_min": th.number("min_speed_mps", gt=0),
            "clutch_tol": th.number("clutch_tolerance", gt=0), "l1_f": l1f, "l2_f": l2f, "l1_r": l1r, "l2_r": l2r,
            "ki_yaw": st.number("ki_yaw_nm_per_rad", ge=0), "ki_roll": st.number("ki_roll_nm_per_rad_s", ge=0),
            "int_max": st.number("integral_limit_nm", ge=0),
            "rollref_alpha": dt / (st.number("roll_reference_tau_s", ge=0) + dt),
            "gps_on": float(gps.boolean("enabled")), "gps_pos_gain": gps.number("position_gain", ge=0, le=1),
            "gps_yaw_gain": gps.number("yaw_gain", ge=0, le=1), "gps_vmin": gps.number("min_speed_mps", ge=0),
            "com_frac": com_x / wheelbase, "com_z": com_z, "mass_ratio": m_tot / m_a,
            "min_az": rc.min_az_mps2, "max_off": rc.max_offset_m, "sur_k": rc.surrogate_ay_gain_mps2_per_rad,
            "g": self.bike.gravity_mps2, "pos_x": pos.array("point_a_m", ndim=1)[0],
            "pos_z": pos.array("point_a_m", ndim=1)[-1], "ant_x": pos.array("gps_antenna_a_m", ndim=1)[0],
            "ant_z": pos.array("gps_antenna_a_m", ndim=1)[-1], "slip_vmin": ca.min_speed_mps,
            "abs_dis_ext": af.disable_extension_m, "abs_tgt_f": af.slip_target, "abs_strict_f": af.strict_slip_target,
            "abs_tgt_r": ar.slip_target, "abs_strict_r": ar.strict_slip_target, "kabs": af.kabs,
            "abs_min": af.min_factor, "ktc": ca.tc.ktc_nm, "var_fork": s_fork, "var_sa": s_sa,
            "var_gyro": noise.sigma_gyro_radps ** 2, "var_roll": noise.sigma_roll_rad ** 2,
            "s_fork": s_fork, "s_sa": s_sa, "lat0": org.number("lat_deg"), "lon0": org.number("lon_deg"),
            "alt0": org.number("alt_m") if "alt_m" in org else 0.0,
            "max_ticks": float(th.integer("max_catch_up_ticks", ge=1)),
            "camber_every": float(th.child("tyre_outputs").integer("camber_thrust_every_ticks", ge=1)),
            "q1_min": 0.0, "q1_max": travel, "q2_min": float(q2_rad.min()), "q2_max": float(q2_rad.max()),
            "rollref_vmin": st.number("roll_reference_min_speed_mps", ge=0),
            "k_spin": th.number("wheel_spin_gain", ge=0, le=1),
            "v_ref": st.number("gain_reference_speed_mps", gt=0),
            "l_w": inj.number("roll_rate_gain", ge=0, lt=1), "l_psi": inj.number("yaw_rate_gain", ge=0, lt=1),
            "l_rq": l_rq, "l_ru": l_ru,
            "gps_latency": gps.number("latency_s", ge=0),
            "z0_f": self.bike.front.upright_radius_m, "z0_r": self.bike.rear.upright_radius_m,
            "roll_max": math.radians(th.child("divergence").number("max_roll_deg", gt=0)),
            "steer_max": math.radians(th.child("divergence").number("max_steer_deg", gt=0)),
            "speed_max": th.child("divergence").number("max_speed_mps", gt=0),
            "sur_geom": float(th.child("rider_com").boolean("surrogate_adds_tyre_lean")),
            "fv_min": st.array("gain_factor_range", ndim=1, shape=(2,))[0],
            "fv_max": st.array("gain_factor_range", ndim=1, shape=(2,))[1],
            "eroll_a": st.number("roll_error_tau_s", gt=0) / (st.number("roll_error_tau_s", gt=0) + dt),
            "l_sq": l_sq, "l_su": l_su, "k_steer_t": stc.number("torque_gain_nm_per_rad", ge=0),
            "l1f_hp": hp[0], "l2f_hp": hp[1], "l1r_hp": hp[2], "l2r_hp": hp[3], "nu_lp_alpha": nu_lp_alpha,
            "l_sv": stc.number("rate_gain", ge=0, lt=1) if "rate_gain" in stc else 0.0,
            "l_st": (stc.number("torque_integral_nm_per_rad_s", ge=0) * dt
                     if "torque_integral_nm_per_rad_s" in stc else 0.0),
            "st_int_max": stc.number("torque_integral_limit_nm", ge=0) if "torque_integral_limit_nm" in stc else 0.0,
            # clutch judged from the engine speed with these confirmation times (0 / absent: the
            # single-tick test on the gear channel of session 1-2)
            "clutch_in_s": th.number("clutch_engage_s", ge=0) if "clutch_engage_s" in th else 0.0,
            "clutch_out_s": th.number("clutch_disengage_s", ge=0) if "clutch_disengage_s" in th else 0.0,
            "clutch_brake_bar": th.number("clutch_braking_bar", ge=0) if "clutch_braking_bar" in th else math.inf,
            "att_alpha": dt / (th.child("attitude").number("roll_anchor_tau_s", gt=0) + dt),
            "att_max_rate": (th.child("attitude").number("anchor_max_roll_rate_radps", gt=0)
                             if "anchor_max_roll_rate_radps" in th.child("attitude") else math.inf),
            **self._lateral_velocity_params(th, bike_root, dt),
            "att_max_roll": (math.radians(th.child("attitude").number("anchor_max_roll_deg", gt=0))
                             if "anchor_max_roll_deg" in th.child("attitude") else math.inf),
        }
        for k, v in vals.items():
            p[PAR[k]] = v
        self.par = p
        self.gains = dict(fork=(l1f, l2f), swingarm=(l1r, l2r))
        self.kf_P0 = kfp.initial_covariance()
        tc = ca.tc
        roll, steer, qn, Mt, pairs = self.model._tabs()
        fp = self.forces.packed()
        parts = dict(par=p, q_ref=self.bike.q_reference(), s_roll=roll, s_steer=steer, s_qn=qn,
                     f_spring=fp[0], f_dv=fp[1], f_df=fp[2], r_q2=fp[3], r_dl=fp[4], r_st=fp[5], r_dv=fp[6],
                     chain_p=fp[8], aero_p=fp[9], e_wrpm=fp[10], e_wtq=fp[11], e_crpm=fp[12], e_ctq=fp[13],
                     e_th=fp[14], e_fr=fp[15], misc=fp[16], refl=refl, pv_f=pv_f, pv_r=pv_r, prof_f=prof_f,
                     prof_r=prof_r, kf_p=kfp.packed(), sc_gains=sc.gains, use_p=use.p, tc_roll=tc.roll_table_rad,
                     tc_tgt=tc.slip_target_table, q2_mm=q2_mm, q2_rad=q2_rad, steer_mm=st_mm, steer_rad=st_rad)
        segs = [np.ascontiguousarray(parts[n], float).ravel() for n in C_NAMES]
        off = np.zeros(len(segs) + 1, dtype=np.int64)
        off[1:] = np.cumsum([len(a) for a in segs])
        self._C = np.concatenate(segs)
        self._off = off
        self._multi = (np.ascontiguousarray(Mt), np.ascontiguousarray(pairs), self.tables.JT, self.tables.CT,
                       np.ascontiguousarray(fp[7]))
        self._re0 = (self.bike.front.upright_radius_m, self.bike.rear.upright_radius_m)

    @staticmethod
    def _lateral_velocity_params(th: ConfigNode, bike_root: ConfigNode, dt: float) -> dict[str, float]:
        """Kernel parameters of the accelerometer lateral-velocity correction (config
        ``thesis_observer.lateral_velocity``; absent = off). Geometry from the bike file."""
        if "lateral_velocity" not in th:
            return {"vy_on": 0.0}
        lv = th.child("lateral_velocity")
        geo = bike_root.child("geometry")
        imu = geo.array("imu", ndim=1, shape=(3,))
        axle = geo.array("rear_axle", ndim=1, shape=(2,))
        pivot = geo.array("swingarm_pivot_P", ndim=1, shape=(2,))
        return {"vy_on": float(lv.boolean("enabled")), "vy_gain": lv.number("gain_per_tick", ge=0, le=1),
                "vy_anchor_a": 1.0 / lv.number("anchor_tau_s", gt=0),
                "vy_hp_a": 1.0 / lv.number("highpass_tau_s", gt=0),
                "vy_imu_dx": float(imu[0] - axle[0]), "vy_imu_dz": float(imu[2] - axle[1]),
                "vy_sa_len": float(pivot[0] - axle[0]),
                "vy_rollsrc": float(lv.boolean("attitude_roll")) if "attitude_roll" in lv else 0.0}

    # ------------------------------------------------------------------------------------ state
    def reset(self) -> None:
        self.S = np.zeros(N_S)
        v = {n: self.S[a:b] for n, (a, b) in S_OFF.items()}
        self.x, self.ts, self.kfx, self.kf_last, self.kf_out = v["x"], v["ts"], v["kfx"], v["kf_last"], v["kf_out"]
        self.sc, self.use, self.aux = v["sc"], v["use"], v["aux"]
        self.kfP = v["kfP"].reshape(2, 2)
        v["kfP0"].reshape(2, 2)[:] = self.kf_P0
        self.kfP[:] = self.kf_P0
        self.kf_last[:] = np.nan
        self.kf_rej = np.zeros(2, dtype=np.int64)
        self.aux[A_REF], self.aux[A_RER] = self._re0
        self.out = np.full(N_OUT, np.nan)
        self._last_tick = None
        self._meas = np.zeros(N_MEAS_IN)
        self._fresh = np.zeros(N_MEAS_IN, dtype=np.bool_)

    # ------------------------------------------------------------------------------------ daemon path
    def step(self, sample) -> dict[str, float]:
        if self._idx is None:
            missing = [c for c in MEAS_CHANNELS if c not in sample.index]
            if missing:
                raise ValueError(f"thesis observer: sample lacks channels {', '.join(missing)}")
            self._idx = np.array([sample.index[c] for c in MEAS_CHANNELS], dtype=np.int64)
        n = 1 if self._last_tick is None else max(1, sample.tick - self._last_tick)
        self._last_tick = sample.tick
        self._meas[:] = sample.values[self._idx]
        self._fresh[:] = sample.fresh[self._idx]
        thesis_step_packed(self.S, self.kf_rej, self._meas, self._fresh, float(n), self.out, self._C, self._off,
                           *self._multi)
        return dict(zip(STEP_KEYS, self.out[_STEP_IDX].tolist()))

    # ------------------------------------------------------------------------------------ batch path
    def run_arrays(self, meas: np.ndarray, fresh: np.ndarray, nticks: np.ndarray) -> np.ndarray:
        """(n, N_OUT) estimates for measurement rows (n, N_MEAS_IN) in MEAS_CHANNELS order."""
        meas = np.ascontiguousarray(meas, dtype=np.float64)
        fresh = np.ascontiguousarray(fresh, dtype=np.bool_)
        out = np.full((meas.shape[0], N_OUT), np.nan)
        run_batch_packed(meas, fresh, np.ascontiguousarray(nticks, dtype=np.float64), out, self.S, self.kf_rej,
                         self._C, self._off, *self._multi)
        return out

    def run_log(self, log, *, reset: bool = True) -> dict[str, np.ndarray]:
        """Estimates over a measured log (observer.io.csvlog.LogData, a path, or a dict of column arrays)
        as column arrays (t_s first).

        Channels are used at the log's values; a held slow channel (GPS) is fresh where it changes
        and at its first sample; the 800 Hz channels are fresh wherever finite."""
        from observer.io.csvlog import LogData, read_log
        if not isinstance(log, (LogData, dict)):
            log = read_log(log)
        cols = log.columns if isinstance(log, LogData) else log
        missing = [c for c in MEAS_CHANNELS if c not in cols]
        if missing:
            raise ValueError(f"{getattr(log, 'path', 'log')}: missing channels {', '.join(missing)}")
        t = np.asarray(cols["t_s"], float)
        meas = np.column_stack([np.asarray(cols[c], float) for c in MEAS_CHANNELS])
        fresh = np.isfinite(meas)
        for c in ("gps_lat_deg", "gps_lon_deg", "gps_speed_mps", "gear"):
            j = MEAS_CHANNELS.index(c)
            col = meas[:, j]
            ch = np.ones(len(col), bool)
            ch[1:] = col[1:] != col[:-1]
            fresh[:, j] &= ch
        period = self.dt
        nt = np.ones(len(t))
        if len(t) > 1:
            nt[1:] = np.maximum(1.0, np.round(np.diff(t) / period))
        if reset:
            self.reset()
        out = self.run_arrays(meas, fresh, nt)
        res = {"t_s": t}
        for i, n in enumerate(OUT_NAMES):
            res[n] = out[:, i]
        return res
