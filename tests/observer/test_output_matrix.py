"""The C matrix (Table 4.10) in the project's state layout, checked against frame kinematics."""
import numpy as np
import pytest

from observer.config import ConfigError, config_path, load_yaml
from observer.estimator.output_matrix import (
    MEASUREMENT_NAMES, ROW_ROLL, ROW_U5, ROW_U6, ROW_WX, ROW_WY, ROW_WZ, TABLE_4_10_COLUMNS_1BASED,
    RearStrokeGeometry, c_matrix, c_matrix_rigid, fork_extension_from_stroke, frame_rates_at_imu,
    partial_omega_frame_a, swingarm_angle_from_stroke)
from observer.model.layout import N_STATE, x_index_q, x_index_u


def rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def frame_a(q, mu0, dmu):
    """Orientation of A: yaw q10 about ground z, roll q9 about x, pitch mu(q) nose up (about -y)."""
    mu = mu0 + dmu @ q
    return rot("z", q[9]) @ rot("x", q[8]) @ rot("y", -mu)


def test_sparsity_is_table_4_10():
    rng = np.random.default_rng(0)
    dmu = np.zeros(11)
    dmu[[0, 1, 2, 3, 10]] = rng.normal(size=5)          # pitch fixed by q1-q4 and the steer
    C = c_matrix_rigid(0.4, 0.02, dmu)
    assert C.shape == (8, N_STATE) and len(MEASUREMENT_NAMES) == 8
    cols = {c + 1 for c in np.nonzero(np.any(C != 0, axis=0))[0]}
    assert cols <= set(TABLE_4_10_COLUMNS_1BASED)
    # the direct rows: q1 col 2, q2 col 4, u5 col 9, u6 col 11, q9 col 18 (1-based)
    for row, col in ((0, 2), (1, 4), (ROW_U5, 9), (ROW_U6, 11), (ROW_ROLL, 18)):
        assert C[row, col - 1] == 1.0 and np.count_nonzero(C[row]) == 1
    assert (x_index_q(1), x_index_q(2), x_index_u(5), x_index_u(6), x_index_q(9)) == (1, 3, 8, 10, 17)
    # gyro rows as in Table 4.10: w1, w2 on u9 and u10; w3 on u1-u4, u10, u11
    assert set(np.nonzero(C[ROW_WX])[0] + 1) == {17, 19}
    assert set(np.nonzero(C[ROW_WZ])[0] + 1) == {17, 19}
    assert set(np.nonzero(C[ROW_WY])[0] + 1) == {1, 3, 5, 7, 19, 21}


def test_gyro_rows_equal_the_angular_velocity_of_frame_a():
    # independent check: omega = vee(R^T dR/dt) by finite differences of the rotation matrices
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.normal(scale=0.3, size=11)
        u = rng.normal(scale=1.0, size=11)
        dmu = np.zeros(11)
        dmu[[0, 1, 2, 3, 10]] = rng.normal(scale=0.5, size=5)
        mu0 = 0.05
        h = 1e-6
        R0, R1 = frame_a(q - h * u, mu0, dmu), frame_a(q + h * u, mu0, dmu)
        Rm = frame_a(q, mu0, dmu)
        Wskew = Rm.T @ (R1 - R0) / (2 * h)
        omega = np.array([Wskew[2, 1], Wskew[0, 2], Wskew[1, 0]])
        x = np.zeros(N_STATE)
        for r in range(1, 12):
            x[x_index_u(r)] = u[r - 1]
            x[x_index_q(r)] = q[r - 1]
        C = c_matrix_rigid(q[8], mu0 + dmu @ q, dmu)
        y = C @ x
        assert np.allclose([y[ROW_WX], y[ROW_WY], y[ROW_WZ]], omega, atol=1e-7)
        assert np.allclose(frame_rates_at_imu(q[8], mu0 + dmu @ q, u[8], u[9], dmu @ u), omega, atol=1e-7)


def test_c_matrix_takes_model_partials_and_imu_rotation():
    W = np.arange(33.0).reshape(3, 11)
    C = c_matrix(W)
    assert np.array_equal(C[ROW_WX, [x_index_u(r) for r in range(1, 12)]], W[0])
    assert np.array_equal(C[ROW_WY, [x_index_u(r) for r in range(1, 12)]], W[1])
    Rz = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    C2 = c_matrix(W, imu_rotation=Rz)
    assert np.array_equal(C2[ROW_WY, [x_index_u(r) for r in range(1, 12)]], W[0])
    with pytest.raises(ValueError):
        c_matrix(np.zeros((3, 10)))
    # the rigid form is the model-independent part; extra partials add on
    extra = np.zeros((3, 11))
    extra[0, 2] = 0.3                      # e.g. the thesis's G3 s14 entry
    assert c_matrix_rigid(0.1, 0.0, np.zeros(11), extra)[ROW_WX, x_index_u(3)] == 0.3
    assert np.allclose(partial_omega_frame_a(0.0, 0.0, np.zeros(11))[:, 8], [1, 0, 0])


def test_rear_stroke_geometry_to_swingarm_angle():
    node = load_yaml(config_path("observer.yaml")).child("measurement").child("rear_stroke")
    g = RearStrokeGeometry.from_config(node, q2_full_extension_rad=0.2)
    s = np.linspace(0, 75, 16)
    q2 = swingarm_angle_from_stroke(s, g)
    assert q2[0] == pytest.approx(0.2)
    assert np.all(np.diff(q2) < 0)                      # compression moves q2 down (layout.py)
    # law of cosines by hand at 75 mm: sensor 166 mm
    th = lambda L: np.arccos((0.485 ** 2 + 0.370 ** 2 - L ** 2) / (2 * 0.485 * 0.370))
    assert q2[-1] == pytest.approx(0.2 - (th(0.241) - th(0.166)))
    assert np.degrees(0.2 - q2[-1]) == pytest.approx(12.7, abs=0.05)
    bad = load_yaml(config_path("observer.yaml")).child("measurement").child("rear_stroke")
    bad.data = dict(bad.data, a_m=0.9)
    with pytest.raises(ConfigError, match="measurement.rear_stroke.a_m"):
        RearStrokeGeometry.from_config(bad, 0.0)


def test_fork_stroke_to_extension():
    assert fork_extension_from_stroke(0.0, 0.12) == pytest.approx(0.12)
    assert np.allclose(fork_extension_from_stroke([50.0, 120.0], 0.12), [0.07, 0.0])


def test_measurement_noise_rows():
    from observer.estimator.output_matrix import MeasurementNoise
    m = MeasurementNoise.from_config(load_yaml(config_path("observer.yaml")).child("measurement"))
    s = m.row_sigmas(0.3, 0.5)
    assert s.shape == (8,) and s[ROW_U5] == 0.3 and s[ROW_U6] == 0.5 and s[ROW_WY] == m.sigma_gyro_radps


def test_gyro_rows_match_the_multibody_model():
    """Contract with observer/model (issue 4): C's gyro rows, built from the model's pitch and its
    gradient dmu/dq, equal the model's own frame-A angular velocity (kinematic_outputs omega_A_*)."""
    from observer.model import kane
    from observer.model.params import load_bike
    bike = load_bike(config_path("bikes", "meijaard2007.yaml"))
    rng = np.random.default_rng(2)
    q_ref = bike.q_reference()
    for _ in range(4):
        q = q_ref.copy()
        q[8], q[9], q[10] = rng.uniform(-0.8, 0.8), rng.uniform(-3, 3), rng.uniform(-0.3, 0.3)
        u = rng.normal(size=11)
        kin = kane.kinematic_outputs(q, u, bike)
        mu = kin["mu_rad"]
        dmu = np.zeros(11)
        for r in range(11):                      # the pitch solver's gradient by central differences
            h = 1e-6
            qp, qm = q.copy(), q.copy()
            qp[r] += h
            qm[r] -= h
            dmu[r] = (kane.kinematic_outputs(qp, u, bike)["mu_rad"]
                      - kane.kinematic_outputs(qm, u, bike)["mu_rad"]) / (2 * h)
        x = np.zeros(N_STATE)
        for r in range(1, 12):
            x[x_index_u(r)], x[x_index_q(r)] = u[r - 1], q[r - 1]
        y = c_matrix_rigid(q[8], mu, dmu) @ x
        model = [kin["omega_A_x"], kin["omega_A_y"], kin["omega_A_z"]]
        assert np.allclose([y[ROW_WX], y[ROW_WY], y[ROW_WZ]], model, atol=1e-7)
        assert dmu @ u == pytest.approx(kin["mu_rate_radps"], abs=1e-7)
