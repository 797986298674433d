"""Assemble the 21-entry input vector u_in (Table 4.9, observer/model/layout.py) from state, driver
inputs and the tyre forces the caller supplies: the Hammerstein input stage of 4.5.

    u_in = assemble(q, u, driver, tyre, omega_A)

Entries and where they come from (boundary meaning in layout.py):

    0-5   Ffwx..Frwz      tyre forces, passed through from ``tyre`` (the tyre model is the caller's)
    6, 7  Flift, Fdrag    aero.aero_forces at the forward road speed v = u7 cos q10 + u8 sin q10
    8     Ffork           front_suspension.fork_force_n(q1, u1)
    9-11  Tmfx..Tmfz      crank.crank_frame_torques (+ rider.rider_roll_torque_nm on x)
    12    Tsay            rear_suspension.swingarm_torque_nm(q2, u2) + chain.chain_swingarm_torque_nm
    13,15 Tfwx, Tfwz      front tyre Mx, Mz from ``tyre``
    14    Tfwy            brakes (front) + aero.wheel_drag_torques (front)
    16,18 Trwx, Trwz      rear tyre Mx, Mz from ``tyre``
    17    Trwy            engine drive torque + brakes (rear) + wheel drag (rear)
    19    Tsteer          driver steering torque - c_sd u11 (the bike's linear steering damper, 6.6.9)
    20    g               gravity

Driver vector ``driver`` (DRIVER_NAMES): throttle 0..1, gear (0 = neutral, 1..6), clutch (1 engaged,
0 freewheel), brake pressures (bar), steering torque (N m, + steers left), rider lateral offset of A's
mass centre (m, ISO + left), the engine's own speed when the clutch is out (rpm), a direct rear-wheel
torque command (N m, used when drive_mode = 1: the thesis's speed PI controller acts on rear torque,
4.12), drive_mode, and the previous step's du6/dt (rad/s^2) for the crank's inertial torque.

Tyre vector ``tyre`` (TYRE_NAMES): [Ffx, Ffy, Ffz, Frx, Fry, Frz, Mfx, Mfz, Mrx, Mrz] in the contact
frames (MF ISO-W). The tyre model's rolling-resistance moment My must be left out: rolling resistance is
part of the coast-down's mechanical drag Fr (4.5.5).

``omega_A``: main-frame angular velocity in A axes (rad/s), from the multibody kinematics;
``frame_angular_velocity_approx(q, u)`` gives (u9, u10 sin q9, u10 cos q9), pitch rate neglected.

Diagnostics written to ``diag`` (DIAG_NAMES): engine rpm, engine torque, rear drive torque, chain part
of Tsay.

Hot path: ``assemble_u_in`` is one numba function over packed arrays (BikeForces.packed); the Python
wrapper ``BikeForces.u_in`` allocates and is for tests and batch work.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from numba import njit

from observer.config import ConfigNode, load_yaml
from observer.forces.aero import AeroParams, aero_forces, wheel_drag_torques
from observer.forces.brakes import BrakeParams, brake_torques
from observer.forces.chain import ChainParams, chain_swingarm_torque_nm
from observer.forces.crank import CrankParams, crank_frame_torques
from observer.forces.engine import RPM_PER_RADPS, EngineParams, GearboxParams, engine_torque_nm
from observer.forces.front_suspension import FrontSuspensionParams, fork_force_n
from observer.forces.rear_suspension import RearSuspensionParams, swingarm_torque_nm
from observer.forces.rider import RiderParams, rider_roll_torque_nm
from observer.model.layout import INPUT_INDEX, N_INPUT
from observer.model.params import swingarm_length_and_angle

DRIVER_NAMES: tuple[str, ...] = (
    "throttle", "gear", "clutch", "brake_front_bar", "brake_rear_bar", "steer_torque_nm",
    "rider_offset_m", "engine_rpm_free", "rear_torque_cmd_nm", "drive_mode", "du6dt_radps2",
)
DRIVER_INDEX = {n: i for i, n in enumerate(DRIVER_NAMES)}
N_DRIVER = len(DRIVER_NAMES)
TYRE_NAMES: tuple[str, ...] = ("Ffx", "Ffy", "Ffz", "Frx", "Fry", "Frz", "Mfx", "Mfz", "Mrx", "Mrz")
N_TYRE = len(TYRE_NAMES)
DIAG_NAMES: tuple[str, ...] = ("engine_rpm", "engine_torque_nm", "rear_drive_torque_nm", "chain_tsay_nm")
N_DIAG = len(DIAG_NAMES)

# misc packed layout
M_LIMITER, M_EFF, M_CRANK_I, M_BRK_F, M_BRK_R, M_BRK_EPS, M_FRAME, M_G, M_IDLE, M_STEER_C = range(10)
M_RATIOS = 10           # overall ratios follow: misc[M_RATIOS + gear], gear 0 = neutral (0)

_I = INPUT_INDEX
_D = DRIVER_INDEX


def frame_angular_velocity_approx(q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Main-frame angular velocity in A axes from roll rate and yaw rate (pitch rate neglected)."""
    roll, droll, dyaw = q[8], u[8], u[9]
    return np.array([droll, dyaw * math.sin(roll), dyaw * math.cos(roll)])


@njit(cache=True)
def assemble_u_in(q, u, drv, tyre, omega_A, out, diag,
                  f_spring, f_dv, f_df,
                  r_q2, r_dl, r_st, r_dv, r_dt,
                  chain_p, aero_p,
                  e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc):
    """Fill out[0:21] (u_in) and diag[0:4]; see the module docstring for every entry."""
    for k in range(6):
        out[k] = tyre[k]
    # aero at the forward road speed
    v = u[6] * math.cos(q[9]) + u[7] * math.sin(q[9])
    lift, drag = aero_forces(v, aero_p)
    out[6] = lift
    out[7] = drag
    # front suspension
    out[8] = fork_force_n(q[0], u[0], f_spring, f_dv, f_df)
    # drive line
    gear = int(drv[1] + 0.5)
    n_gears = misc.shape[0] - M_RATIOS - 1
    if gear < 0 or gear > n_gears:
        gear = 0
    ratio = misc[M_RATIOS + gear]
    engaged = drv[2] > 0.5 and gear > 0
    if engaged:
        rpm = RPM_PER_RADPS * ratio * u[5]
        w_crank = ratio * u[5]
        a_crank = ratio * drv[10]
    else:
        rpm = drv[7] if drv[7] > 0.0 else misc[M_IDLE]
        w_crank = rpm / RPM_PER_RADPS
        a_crank = 0.0
    t_eng = engine_torque_nm(rpm, drv[0], e_wrpm, e_wtq, e_crpm, e_ctq, e_th, e_fr, misc[M_LIMITER])
    if drv[9] > 0.5:
        t_drive = drv[8]
    elif engaged:
        # efficiency on positive torque only: the closed-throttle curve is fitted at the wheel (4.7)
        t_drive = ratio * t_eng * (misc[M_EFF] if t_eng > 0.0 else 1.0)
    else:
        t_drive = 0.0
    # main-frame torques: crank + rider offset
    tx, ty, tz = crank_frame_torques(misc[M_CRANK_I], w_crank, a_crank, omega_A[0], omega_A[2])
    g = misc[M_G]
    ac = v * u[9]
    f_z = math.sqrt(g * g + ac * ac)
    tx += rider_roll_torque_nm(drv[6], misc[M_FRAME], f_z)
    out[9] = tx
    out[10] = ty
    out[11] = tz
    # swing-arm: suspension + chain
    t_chain = chain_swingarm_torque_nm(q[1], t_drive, chain_p)
    out[12] = swingarm_torque_nm(q[1], u[1], r_q2, r_dl, r_st, r_dv, r_dt) + t_chain
    # wheels
    bf, br = brake_torques(drv[3], drv[4], u[4], u[5], misc[M_BRK_F], misc[M_BRK_R], misc[M_BRK_EPS])
    df, dr = wheel_drag_torques(u[4], u[5], aero_p)
    out[13] = tyre[6]
    out[14] = bf + df
    out[15] = tyre[7]
    out[16] = tyre[8]
    out[17] = t_drive + br + dr
    out[18] = tyre[9]
    out[19] = drv[5] - misc[M_STEER_C] * u[10]
    out[20] = g
    diag[0] = rpm
    diag[1] = t_eng
    diag[2] = t_drive
    diag[3] = t_chain


@dataclass(frozen=True)
class BikeForces:
    """All force-module parameters of one bike, from its YAML (configs/bikes/*.yaml)."""
    file: str
    front: FrontSuspensionParams
    rear: RearSuspensionParams
    chain: ChainParams
    crank: CrankParams
    gearbox: GearboxParams
    engine: EngineParams
    brakes: BrakeParams
    aero: AeroParams
    rider: RiderParams
    steering_damping_nmspr: float
    gravity_mps2: float
    frame_mass_kg: float
    total_mass_kg: float
    q2_ref_rad: float
    swingarm_length_m: float
    rolling_radius_front_m: float
    rolling_radius_rear_m: float

    @classmethod
    def from_config(cls, root: ConfigNode) -> "BikeForces":
        L_sa, q2_ref = swingarm_length_and_angle(root.child("geometry"))
        bodies = root.child("bodies")
        m_frame = bodies.child("main_frame_A").number("mass_kg", gt=0.0)
        m_total = sum(bodies.child(k).number("mass_kg", ge=0.0) for k in bodies.keys())
        i_front = bodies.child("front_wheel_G").number("spin_inertia_kgm2", gt=0.0)
        i_rear = bodies.child("rear_wheel_D").number("spin_inertia_kgm2", gt=0.0)
        dt = root.child("drivetrain")
        gearbox = GearboxParams.from_config(dt)
        rf = dt.number("rolling_radius_front_m", gt=0.0)
        rr = dt.number("rolling_radius_rear_m", gt=0.0)
        chain = ChainParams.from_config(dt.child("chain"), front_teeth=gearbox.final[0],
                                        rear_teeth=gearbox.final[1], swingarm_length_m=L_sa)
        return cls(
            file=root.file,
            front=FrontSuspensionParams.from_config(root.child("front_suspension")),
            rear=RearSuspensionParams.from_config(root.child("rear_suspension"), q2_ref_rad=q2_ref,
                                                  swingarm_length_m=L_sa),
            chain=chain,
            crank=CrankParams.from_config(root.child("engine")),
            gearbox=gearbox,
            engine=EngineParams.from_config(root.child("engine")),
            brakes=BrakeParams.from_config(root.child("brakes")),
            aero=AeroParams.from_config(root.child("aero"), spin_inertia_front_kgm2=i_front,
                                        spin_inertia_rear_kgm2=i_rear, rolling_radius_front_m=rf,
                                        rolling_radius_rear_m=rr),
            rider=RiderParams.from_config(root.child("rider")),
            steering_damping_nmspr=root.child("steering").number("damper_nms_per_rad", ge=0.0),
            gravity_mps2=root.child("environment").number("gravity_mps2", gt=0.0),
            frame_mass_kg=m_frame, total_mass_kg=float(m_total), q2_ref_rad=q2_ref,
            swingarm_length_m=L_sa, rolling_radius_front_m=rf, rolling_radius_rear_m=rr,
        )

    @classmethod
    def from_file(cls, path: str | Path) -> "BikeForces":
        return cls.from_config(load_yaml(path))

    def misc_array(self) -> np.ndarray:
        ratios = self.gearbox.overall_ratios()
        m = np.zeros(M_RATIOS + ratios.shape[0])
        m[M_LIMITER] = self.engine.limiter_rpm
        m[M_EFF] = self.gearbox.efficiency
        m[M_CRANK_I] = self.crank.signed_inertia_kgm2
        m[M_BRK_F], m[M_BRK_R], m[M_BRK_EPS] = self.brakes.front_nm_per_bar, self.brakes.rear_nm_per_bar, \
            self.brakes.hold_speed_radps
        m[M_FRAME], m[M_G], m[M_IDLE] = self.frame_mass_kg, self.gravity_mps2, self.engine.idle_rpm
        m[M_STEER_C] = self.steering_damping_nmspr
        m[M_RATIOS:] = ratios
        return m

    def packed(self) -> tuple:
        """The parameter arrays of assemble_u_in, in its argument order (after out, diag); built once."""
        return self._packed

    @cached_property
    def _packed(self) -> tuple:
        f, r, e = self.front, self.rear, self.engine
        return (f.spring_array, f.damping_speed_mps, f.damping_force_n,
                r.q2_grid, r.dL_dq2_m, r.spring_torque_nm, r.damping_speed_mps, r.damping_torque_nm,
                self.chain.as_array(), self.aero.as_array(),
                e.wot_rpm, e.wot_torque_nm, e.closed_rpm, e.closed_torque_nm, e.throttle,
                e.torque_fraction, self.misc_array())

    def driver(self, **values: float) -> np.ndarray:
        """A driver vector; unspecified entries 0 except clutch engaged (1)."""
        d = np.zeros(N_DRIVER)
        d[_D["clutch"]] = 1.0
        for k, val in values.items():
            if k not in _D:
                raise KeyError(f"unknown driver input {k!r}; expected one of {', '.join(DRIVER_NAMES)}")
            d[_D[k]] = val
        return d

    def u_in(self, q, u, driver, tyre=None, omega_A=None) -> tuple[np.ndarray, np.ndarray]:
        """(u_in[21], diag[4]) for one state; allocating wrapper of assemble_u_in."""
        q = np.ascontiguousarray(q, dtype=np.float64)
        u = np.ascontiguousarray(u, dtype=np.float64)
        tyre = np.zeros(N_TYRE) if tyre is None else np.ascontiguousarray(tyre, dtype=np.float64)
        w = frame_angular_velocity_approx(q, u) if omega_A is None else np.ascontiguousarray(omega_A, float)
        out = np.zeros(N_INPUT)
        diag = np.zeros(N_DIAG)
        assemble_u_in(q, u, np.ascontiguousarray(driver, dtype=np.float64), tyre, w, out, diag,
                      *self.packed())
        return out, diag

    def rear_reflected_inertia_kgm2(self, gear: int, clutch_engaged: bool) -> float:
        """Crank inertia at the rear wheel, for the u6 mass-matrix entry (crank.py)."""
        if not clutch_engaged or gear == 0:
            return 0.0
        return self.crank.reflected_inertia_kgm2(self.gearbox.overall_ratio(gear))

    def wheel_speed_mps(self, u6_radps):
        """Rear-wheel circumferential speed (m/s) at the effective rolling radius."""
        return np.asarray(u6_radps) * self.rolling_radius_rear_m


assert _I["Ffork"] == 8 and _I["Tsay"] == 12 and _I["Trwy"] == 17 and _I["g"] == 20
