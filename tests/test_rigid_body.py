"""Tests of mechanics.rigid_body: Euler's equations, FreeRigidBody, the exact free-top period."""

import numpy as np
import pytest

from mechanics.integrate import Trajectory
from mechanics.rigid_body import (FreeRigidBody, energy_ellipsoid, euler_matrix, free_top_period,
                                  intermediate_axis_flip_period, polhode, polhode_start, quaternion_to_matrix)

BOOK = (1.0, 2.0, 3.0)


def test_rhs_equals_euler_equations_in_report_form():
    I1, I2, I3 = 1.3, 2.1, 2.9
    body = FreeRigidBody(I1, I2, I3)
    w1, w2, w3 = 0.4, -1.2, 0.7
    d1, d2, d3 = body.rhs(0.0, [w1, w2, w3])
    # report 2.2.4: I1 w1' + w2 w3 (I3 - I2) = 0, and cyclic
    assert I1 * d1 + w2 * w3 * (I3 - I2) == pytest.approx(0, abs=1e-14)
    assert I2 * d2 + w3 * w1 * (I1 - I3) == pytest.approx(0, abs=1e-14)
    assert I3 * d3 + w1 * w2 * (I2 - I1) == pytest.approx(0, abs=1e-14)
    full = body.rhs(0.0, [w1, w2, w3, 1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(full[:3], (d1, d2, d3))
    np.testing.assert_allclose(full[3:], [0, w1 / 2, w2 / 2, w3 / 2])   # q' = q (0, w)/2 at q = 1


def test_quaternion_rate_matches_matrix_kinematics():
    # R' = -hat(omega_body) R for R = quaternion_to_matrix(q)
    body = FreeRigidBody(*BOOK)
    rng = np.random.default_rng(0)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = np.array([0.3, -0.8, 1.1])
    dq = body.rhs(0.0, np.concatenate([w, q]))[3:]
    h = 1e-6
    R_dot = (quaternion_to_matrix(q + h * dq) - quaternion_to_matrix(q - h * dq)) / (2 * h)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    np.testing.assert_allclose(R_dot, -W @ quaternion_to_matrix(q), atol=1e-8)


def test_long_run_conservation_and_fixed_L():
    body = FreeRigidBody(*BOOK)
    R0 = euler_matrix(0.4, 1.0, -0.3)
    traj = body.simulate([1.0, 0.3, -0.7], (0, 400), t_eval=np.linspace(0, 400, 401), orientation0=R0)
    assert isinstance(traj, Trajectory) and traj.y.shape == (7, 401)
    E = body.energy(traj)
    Lb = np.linalg.norm(body.angular_momentum_body(traj), axis=0)
    assert np.max(np.abs(E / E[0] - 1)) < 1e-9
    assert np.max(np.abs(Lb / Lb[0] - 1)) < 1e-9
    Ls = body.angular_momentum_space(traj)
    assert np.max(np.abs(Ls - Ls[:, :1])) < 1e-9 * Lb[0]
    np.testing.assert_allclose(Ls[:, 0], R0.T @ (body.moments * [1.0, 0.3, -0.7]), atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(traj.y[3:], axis=0), 1.0, atol=1e-15)
    np.testing.assert_allclose(body.rotation_matrices(traj)[0], R0, atol=1e-14)
    # single-state helpers agree with the stacked ones
    assert body.energy(traj.y[:, 5]) == pytest.approx(E[5], rel=1e-15)
    np.testing.assert_allclose(body.angular_momentum_space(traj.y[:, 5]), Ls[:, 5], atol=1e-13)


def test_orientation0_quaternion_and_drift_correction():
    body = FreeRigidBody(*BOOK)
    traj = body.simulate([0.1, 2.0, 0.1], (0, 5), orientation0=[2.0, 0, 0, 0])
    np.testing.assert_allclose(traj.y[3:, 0], [1, 0, 0, 0])
    # an off-norm quaternion is pulled back towards |q| = 1 by the rhs
    y = np.array([0.0, 1.0, 0.0, 1.1, 0.0, 0.0, 0.0])
    dq = body.rhs(0.0, y)[3:]
    assert dq @ y[3:] < 0


def _measured_period(body, w0, n_periods=3):
    def crossing(t, y):
        return y[1]
    crossing.direction = 1.0
    T = body.period(w0)
    traj = body.simulate(w0, (0, (n_periods + 1.2) * T), events=crossing)
    te = traj.info["t_events"][0]
    return np.diff(te), T


@pytest.mark.parametrize("w0", [[0.01, 2.0, 0.01],      # near the intermediate axis, M^2 > 2 E I2
                                [0.05, 2.0, 0.001],     # near the intermediate axis, M^2 < 2 E I2
                                [1.0, 1.0, 0.0],        # circling the smallest axis
                                [0.2, 0.3, 1.0]])       # circling the largest axis
def test_flip_period_matches_simulation(w0):
    body = FreeRigidBody(*BOOK)
    periods, T = _measured_period(body, w0)
    assert len(periods) >= 2
    np.testing.assert_allclose(periods, T, rtol=1e-6)


def test_period_cases_and_limits():
    I1, I2, I3 = BOOK
    w0 = np.array([0.01, 2.0, 0.01])
    E = 0.5 * np.sum(np.array(BOOK) * w0**2)
    L = np.linalg.norm(np.array(BOOK) * w0)
    assert free_top_period(I1, I2, I3, E, L) == pytest.approx(intermediate_axis_flip_period(I1, I2, I3, w0),
                                                               rel=1e-10)
    assert free_top_period(I3, I1, I2, E, L) == free_top_period(I1, I2, I3, E, L)   # order does not matter
    # separatrix
    assert free_top_period(I1, I2, I3, 0.5 * I2, I2) == np.inf
    # small oscillation about the largest axis: T -> 2 pi / sqrt(A), A = (I3-I1)(I3-I2) w^2/(I1 I2)
    Om = 1.7
    A = (I3 - I1) * (I3 - I2) * Om**2 / (I1 * I2)
    assert intermediate_axis_flip_period(I1, I2, I3, [1e-7, 0, Om]) == pytest.approx(2 * np.pi / np.sqrt(A),
                                                                                       rel=1e-10)
    # symmetric top (I1 = I2): precession period 2 pi I1 / ((I3 - I1) w3) in the body frame
    w3 = 2.0
    T = intermediate_axis_flip_period(1.0, 1.0, 1.5, [0.3, 0.1, w3])
    assert T == pytest.approx(2 * np.pi * 1.0 / (0.5 * w3), rel=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="I2"):
        FreeRigidBody(1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="triangle"):
        FreeRigidBody(1.0, 1.0, 3.0)
    with pytest.raises(ValueError, match="L"):
        free_top_period(*BOOK, 1.0, 10.0)
    with pytest.raises(ValueError, match="energy"):
        free_top_period(*BOOK, -1.0, 1.0)
    with pytest.raises(ValueError, match="omega0"):
        FreeRigidBody(*BOOK).simulate([1.0, 2.0], (0, 1))
    with pytest.raises(ValueError, match="orientation0"):
        FreeRigidBody(*BOOK).simulate([1.0, 2.0, 0.0], (0, 1), orientation0=np.diag([1.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match="omega0"):
        intermediate_axis_flip_period(*BOOK, [0, 0, 0])
    with pytest.raises(ValueError, match="length 3"):
        FreeRigidBody(*BOOK).rhs(0.0, np.zeros(5))


def test_polhode_closes_and_lies_on_both_ellipsoids():
    I = np.array(BOOK)
    w0 = np.array([0.3, 1.0, 0.2])
    w = polhode(*BOOK, w0, n_points=200)
    assert w.shape == (3, 200)
    np.testing.assert_allclose(w[:, -1], w0, atol=1e-8)          # one exact period closes the curve
    np.testing.assert_allclose(I @ w**2, I @ w0**2, rtol=1e-9)    # energy ellipsoid
    np.testing.assert_allclose((I**2) @ w**2, (I**2) @ w0**2, rtol=1e-9)   # L^2 ellipsoid
    X, Y, Z = energy_ellipsoid(*BOOK, 0.5 * I @ w0**2, n=10)
    np.testing.assert_allclose(I[0] * X**2 + I[1] * Y**2 + I[2] * Z**2, I @ w0**2, rtol=1e-12)
    with pytest.raises(ValueError, match="separatrix"):
        polhode(*BOOK, [0.0, 1.0, 0.0])


def test_free_rigid_body_explorer_updates_and_rejects_bad_moments():
    from mechanics.widgets import explore_free_rigid_body

    ex = explore_free_rigid_body(t_max=10.0)
    assert ex.n_updates == 1 and ex.message.value == ""
    ex.controls["omega3"].value = 0.5
    assert ex.n_updates == 2
    ex.controls["I3"].value = 4.0          # 1 + 2 < 4: no rigid body
    assert ex.n_updates == 2 and "triangle" in ex.message.value


def test_period_near_the_separatrix_grows_like_the_log_of_the_error():
    # each factor 100 closer to the intermediate axis adds 4 ln(100)/k to the period (two flips, each with a
    # growth and a decay phase at the linear rate k); this needs K(k) accurate for k^2 -> 1
    I1, I2, I3 = BOOK
    Om = 2.0
    k = Om * np.sqrt((I2 - I1) * (I3 - I2) / (I1 * I3))
    T = [intermediate_axis_flip_period(I1, I2, I3, [d * Om, Om, 0.0]) for d in (1e-6, 1e-8, 1e-10, 1e-12)]
    np.testing.assert_allclose(np.diff(T), 4 * np.log(100) / k, rtol=1e-8)
    assert np.isfinite(T[-1])
    assert intermediate_axis_flip_period(1.0, 1.0, 1.0, [1.0, 2.0, 3.0]) == np.inf    # spherical top


@pytest.mark.parametrize("D", [1.05, 1.6, 1.999, 2.0, 2.001, 2.5, 2.95])
def test_polhode_start_lies_on_both_ellipsoids_and_its_polhode_closes(D):
    I = np.array(BOOK)
    E = 0.7
    L = np.sqrt(2 * E * D)
    w = polhode_start(*I, E, L)
    assert np.sum(I * w**2) == pytest.approx(2 * E, rel=1e-13)           # energy ellipsoid
    assert np.sum(I**2 * w**2) == pytest.approx(L**2, rel=1e-13)         # momentum ellipsoid
    # the crossing point lies on the principal plane of e2 and the axis the polhode circles
    if D > 2.0:
        assert w[0] == 0.0 and w[1] > 0 and w[2] > 0
    elif D < 2.0:
        assert w[2] == 0.0 and w[0] > 0 and w[1] > 0
    else:
        np.testing.assert_allclose(w, [0, np.sqrt(2 * E / 2.0), 0])       # the separatrix: steady spin about e2
        return
    # Euler's equations from it stay on the level set and return after the exact period
    p = polhode(*I, w, n_points=200)
    np.testing.assert_allclose(I @ p**2, 2 * E, rtol=1e-8)
    np.testing.assert_allclose(p[:, -1], w, atol=1e-6 * np.linalg.norm(w))


def test_polhode_start_keeps_the_order_of_the_moments():
    # moments given in the order (largest, smallest, intermediate): same point, permuted
    E, L = 0.7, np.sqrt(2 * 0.7 * 2.5)
    w_sorted = polhode_start(1.0, 2.0, 3.0, E, L)
    w_perm = polhode_start(3.0, 1.0, 2.0, E, L)
    np.testing.assert_allclose(w_perm, w_sorted[[2, 0, 1]])
    # the symmetric top (I1 = I2): a cone of half-angle atan(I3 w3 / (I1 w_perp)) about e3
    w = polhode_start(1.0, 1.0, 1.5, 1.0, np.sqrt(2 * 1.0 * 1.2))
    assert np.sum([1.0, 1.0, 1.5] * w**2) == pytest.approx(2.0)
    assert np.sum(np.array([1.0, 1.0, 1.5]) ** 2 * w**2) == pytest.approx(2.4)


@pytest.mark.parametrize("kwargs, match", [
    (dict(energy=1.0, L=np.sqrt(2 * 0.9)), "L\\^2"),       # below 2 E Imin
    (dict(energy=1.0, L=np.sqrt(2 * 3.1)), "L\\^2"),       # above 2 E Imax
    (dict(energy=-1.0, L=1.0), "energy"),
    (dict(energy=1.0, L=0.0), "L"),
])
def test_polhode_start_rejects_impossible_levels(kwargs, match):
    with pytest.raises(ValueError, match=match):
        polhode_start(*BOOK, **kwargs)
