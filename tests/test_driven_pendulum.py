"""Tests of mechanics.pendulums.DrivenDampedPendulum and its ensemble (bifurcation-diagram) path.

Physics pinned here: the linear steady state against its closed form, the period-doubling sequence
at the drive strengths of Taylor's *Classical Mechanics* (chapter 12), the thresholds of the cascade
and Feigenbaum's ratio, chaos (a positive Lyapunov exponent), and the agreement of every fast path
with a scipy ``solve_ivp`` reference.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mechanics import doubling_threshold, largest_lyapunov
from mechanics.pendulums import (TAYLOR_BETA, TAYLOR_OMEGA, TAYLOR_OMEGA0, DrivenDampedPendulum,
                                 bifurcation_diagram, driven_damped_pendulum_lagrangian, stroboscopic_period,
                                 wrap_angle)

Y0 = np.array([-np.pi / 2, 0.0])  # Taylor's start, phi(0) = -pi/2, phi'(0) = 0


def _reference(p, y0, t_eval):
    """solve_ivp with a plain-Python right-hand side (no package code), tight tolerances."""
    w2 = p.omega0 ** 2

    def f(t, y):
        return [y[1], -2 * p.beta * y[1] - w2 * np.sin(y[0]) + p.gamma * w2 * np.cos(p.omega * t)]

    sol = solve_ivp(f, (0.0, t_eval[-1]), y0, method="DOP853", t_eval=t_eval, rtol=1e-11, atol=1e-11)
    assert sol.success
    return sol.y


def test_defaults_are_taylors_parameters():
    p = DrivenDampedPendulum()
    assert (p.omega, p.omega0, p.beta) == (TAYLOR_OMEGA, TAYLOR_OMEGA0, TAYLOR_BETA)
    assert p.omega == pytest.approx(2 * np.pi) and p.omega0 == pytest.approx(1.5 * p.omega)
    assert p.beta == pytest.approx(p.omega0 / 4) and p.period == pytest.approx(1.0)


def test_engine_equation_with_dissipation_and_drive_equals_the_class():
    import sympy as sp

    sysm = driven_damped_pendulum_lagrangian()
    (phi,) = sysm.coordinates
    t = sysm.t
    par = {str(s): s for s in sysm.parameters}
    m, l, g, beta, gamma, omega = (par[k] for k in ("m", "l", "g", "beta", "gamma", "omega"))
    w0 = sp.Symbol("omega_0", positive=True)
    # phi'' from the engine, with g = omega0^2 l, equals the class's equation of motion
    acc = sysm.accelerations[phi].subs(g, w0 ** 2 * l)
    expected = -2 * beta * phi.diff(t) - w0 ** 2 * sp.sin(phi) + gamma * w0 ** 2 * sp.cos(omega * t)
    assert sp.simplify(acc - expected) == 0
    # the dissipated power is 2 R = 2 beta m l^2 phi'^2 (friction torque -2 beta m l^2 phi')
    assert sp.simplify(sp.diff(sysm.dissipation, phi.diff(t)) - 2 * beta * m * l ** 2 * phi.diff(t)) == 0
    # numerically: the engine's compiled rhs equals the class's at random states
    p = DrivenDampedPendulum(omega0=2.0, beta=0.3, gamma=0.7, omega=1.3)
    num = sysm.to_numeric({"m": 1.7, "l": 9.81 / 4.0, "g": 9.81, "beta": 0.3, "gamma": 0.7, "omega": 1.3})
    rng = np.random.default_rng(3)
    for tt, q, v in rng.uniform(-4, 4, size=(10, 3)):
        np.testing.assert_allclose(num.rhs(tt, np.array([q, v])), p.rhs(tt, np.array([q, v])), rtol=1e-12,
                                   atol=1e-12)
    assert p.system is sysm


def test_rhs_is_the_equation_of_motion():
    p = DrivenDampedPendulum(omega0=2.0, beta=0.3, gamma=0.7, omega=1.3)
    rng = np.random.default_rng(1)
    for t, phi, v in rng.uniform(-5, 5, size=(20, 3)):
        expected = -2 * 0.3 * v - 4.0 * np.sin(phi) + 0.7 * 4.0 * np.cos(1.3 * t)
        np.testing.assert_allclose(p.rhs(t, np.array([phi, v])), [v, expected], rtol=1e-14, atol=1e-14)
        assert p.accelerations(t, [phi, v]) == pytest.approx(expected, rel=1e-14, abs=1e-14)
        f = p.rhs.compiled
        if f is not None:  # numba available: the compiled form gives the same rates
            out = np.empty(2)
            f(t, np.array([phi, v]), out, p.rhs.params)
            np.testing.assert_allclose(out, [v, expected], rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("omega", [0.5, 0.9, 1.0, 1.1, 2.0])
def test_linear_limit_matches_closed_form_steady_state(omega):
    # small drive: sin(phi) ~ phi; steady state A cos(omega t - delta)
    p = DrivenDampedPendulum(omega0=1.0, beta=0.1, gamma=1e-4, omega=omega)
    A, delta = p.linear_response()
    assert A == pytest.approx(1e-4 / np.sqrt((1 - omega ** 2) ** 2 + 4 * 0.01 * omega ** 2), rel=1e-14)
    t = np.linspace(300.0, 300.0 + 4 * np.pi / omega, 200)  # after exp(-30) of the transient
    traj = p.simulate([0.0, 0.0], (0.0, t[-1]), t_eval=t)
    steady = A * np.cos(omega * t - delta)
    # nonlinear correction ~ A^2 / 8 relative: < 1e-6 here
    np.testing.assert_allclose(traj.y[0], steady, rtol=0, atol=1e-5 * A)
    np.testing.assert_allclose(traj.y[1], -omega * A * np.sin(omega * t - delta), rtol=0, atol=1e-5 * A * omega)


def test_resonance_width_of_linear_response():
    # |A|^2 falls to half its peak at omega ~ omega0 +- beta (for beta << omega0)
    p0 = DrivenDampedPendulum(omega0=1.0, beta=0.01, gamma=1.0, omega=1.0)
    peak = p0.linear_response()[0] ** 2
    for w in (1.0 - 0.01, 1.0 + 0.01):
        half = DrivenDampedPendulum(omega0=1.0, beta=0.01, gamma=1.0, omega=w).linear_response()[0] ** 2
        assert half / peak == pytest.approx(0.5, abs=0.01)
    assert DrivenDampedPendulum(omega0=1.0, beta=0.01, gamma=1.0, omega=1.0).linear_response()[1] == \
        pytest.approx(np.pi / 2)


@pytest.mark.parametrize("gamma, period", [(1.06, 1), (1.078, 2), (1.081, 4)])
def test_period_doubling_sequence_at_taylors_drive_strengths(gamma, period):
    s = DrivenDampedPendulum(gamma=gamma).stroboscopic(Y0, 600, 64)
    assert stroboscopic_period(s, tol=1e-6) == period
    fast = bifurcation_diagram([gamma], Y0, 600, 64)[0]
    assert stroboscopic_period(fast, tol=1e-6) == period
    # the period-p orbit visits p distinct points, at least 0.01 rad/s apart
    if period > 1:
        assert np.min(np.abs(np.diff(s[1, :period]))) > 0.01


def test_chaos_at_1_105_has_no_period_and_a_positive_lyapunov_exponent():
    p = DrivenDampedPendulum(gamma=1.105)
    s = p.stroboscopic(Y0, 300, 200)
    assert stroboscopic_period(s, tol=1e-3) == 0
    _, lam = bifurcation_diagram([1.06, 1.105], Y0, 300, 200, lyapunov=True)
    assert lam[0] < -0.1          # period 1: nearby orbits converge
    assert 0.3 < lam[1] < 1.2     # chaos: about 0.7 per second
    benettin = largest_lyapunov(p, Y0, 400.0)   # the chaos module's time-dependent path
    assert benettin == pytest.approx(lam[1], rel=0.35)


def test_stroboscopic_equals_solve_ivp_reference_on_periodic_orbit():
    p = DrivenDampedPendulum(gamma=1.078)  # period 2
    t = p.stroboscopic_times(150, 20)
    np.testing.assert_allclose(t, (150 + np.arange(20)) * 2 * np.pi / p.omega)
    ref = _reference(p, Y0, t)
    assert stroboscopic_period(ref, tol=1e-6) == 2
    s = p.stroboscopic(Y0, 150, 20)
    assert s.shape == (2, 20)
    assert np.max(np.abs(s - ref)) < 1e-6
    fast = bifurcation_diagram([1.06, 1.078], Y0, 150, 20)
    assert fast.shape == (2, 2, 20)
    assert np.max(np.abs(fast[1] - ref)) < 1e-6
    assert np.max(np.abs(fast[0] - _reference(p.with_gamma(1.06), Y0, t))) < 1e-6


def test_compiled_and_numpy_ensemble_paths_agree():
    # regular orbits (on a chaotic one the two paths' different round-off would grow exponentially)
    g = np.array([0.2, 1.06, 1.078, 0.9])
    y0 = np.array([[0.0, 0.1, -1.0, 3.0], [0.0, 0.0, 2.0, -1.0]])
    a, la = bifurcation_diagram(g, y0, 20, 10, lyapunov=True)
    b, lb = bifurcation_diagram(g, y0, 20, 10, lyapunov=True, compiled=False)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(la, lb, rtol=1e-10, atol=1e-10)
    assert np.all(la < 0)
    # each orbit started from its own state: the first orbit is the same as a single run
    single = bifurcation_diagram([1.078], y0[:, 2], 20, 10)
    np.testing.assert_allclose(single[0], a[2], rtol=1e-13, atol=1e-13)
    # without the exponent, the samples are the same
    np.testing.assert_allclose(bifurcation_diagram(g, y0, 20, 10), a, rtol=0, atol=0)


def test_without_numba_a_few_orbits_run_the_kernels_own_loops_on_floats():
    from mechanics import _compiled
    from mechanics.pendulums import TAYLOR_BETA, TAYLOR_OMEGA0

    def run(f, gammas, y0, n_transient, n_samples, lyapunov=True, steps=60, beta=TAYLOR_OMEGA0 / 8):
        samples, lyap = np.empty((len(gammas), 2, n_samples)), np.empty(len(gammas))
        f(np.array(y0[0], float), np.array(y0[1], float), np.array(gammas, float), TAYLOR_OMEGA0, beta,
          2 * np.pi, n_transient, n_samples, steps, lyapunov, _compiled._drive_table(2 * np.pi, steps),
          _compiled._RK8_A, _compiled._RK8_B, samples, lyap)
        return samples, lyap

    # a chaotic orbit (gamma = 1.5): the same operations in the same order give the same bits, where a
    # different order (the numpy path) would give round-off that grows exponentially
    chaotic = ([1.5], [[-np.pi / 2], [0.0]], 0, 40)
    a, la = run(_compiled._driven_ensemble_scalar, *chaotic)
    b, lb = run(_compiled._driven_ensemble_py, *chaotic)          # the kernel's loops, not compiled
    assert np.array_equal(a, b) and np.array_equal(la, lb) and la[0] > 0
    if _compiled.numba_enabled():                                 # and the desktop's compiled kernel
        c, lc = run(_compiled._driven_ensemble_kernel(), *chaotic)
        assert np.array_equal(a, c) and np.array_equal(la, lc)
    for lyapunov in (False, True):                                # both branches of the loops
        c, _ = run(_compiled._driven_ensemble_scalar, [1.06, 1.2], [[0.0, 1.0], [0.0, -2.0]], 3, 5, lyapunov)
        d, _ = run(_compiled._driven_ensemble_py, [1.06, 1.2], [[0.0, 1.0], [0.0, -2.0]], 3, 5, lyapunov)
        assert np.array_equal(c, d)
    # the dispatch: up to SCALAR_ENSEMBLE_MAX orbits on floats, more on the numpy path (regular orbits:
    # the paths agree to round-off)
    n = _compiled.SCALAR_ENSEMBLE_MAX
    g = np.linspace(0.2, 1.06, n + 1)
    y0 = np.vstack([np.linspace(-1.0, 1.0, n + 1), np.zeros(n + 1)])
    few, lf = bifurcation_diagram(g[:n], y0[:, :n], 20, 10, lyapunov=True, compiled=False)
    ref, lr = run(_compiled._driven_ensemble_scalar, g[:n], y0[:, :n], 20, 10, steps=30, beta=TAYLOR_BETA)
    assert np.array_equal(few, ref) and np.array_equal(lf, lr)
    many, lm = bifurcation_diagram(g, y0, 20, 10, lyapunov=True, compiled=False)
    np.testing.assert_allclose(many[:n], few, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(lm[:n], lf, rtol=1e-10, atol=1e-10)


def test_thresholds_and_feigenbaum_ratio():
    p = DrivenDampedPendulum()
    g1 = doubling_threshold(p, 1, (1.06, 1.07), tol=1e-7)
    g2 = doubling_threshold(p, 2, (1.075, 1.0805), tol=1e-7)
    g3 = doubling_threshold(p, 4, (1.081, 1.0822), tol=1e-7)
    # Floquet values (issue 19); Taylor, table 12.1: 1.0663, 1.0793, 1.0821
    assert g1 == pytest.approx(1.0663729, abs=1e-6)
    assert g2 == pytest.approx(1.0793139, abs=1e-6)
    assert g3 == pytest.approx(1.0820844, abs=1e-6)
    delta = (g2 - g1) / (g3 - g2)
    assert 4.5 < delta < 4.8      # Feigenbaum's delta = 4.669...
    # the transient-watching picture agrees: period 1 just below gamma_1, period 2 just above
    S = bifurcation_diagram([g1 - 5e-4, g1 + 5e-4], (-np.pi / 2, 0.0), 1500, 8)
    assert [stroboscopic_period(s, tol=1e-4) for s in S] == [1, 2]


def test_coexisting_attractors():
    # gamma = 1.077: period 2 from phi(0) = -pi/2, period 3 from rest at phi(0) = 0
    s = bifurcation_diagram([1.077, 1.077], np.array([[-np.pi / 2, 0.0], [0.0, 0.0]]), 1000, 60)
    assert [stroboscopic_period(x, tol=1e-6) for x in s] == [2, 3]


def test_stroboscopic_period_helpers():
    k = np.arange(12)
    s = np.vstack([0.3 * (-1) ** k + 2 * np.pi * k, np.ones(12)])  # period 2, rolling a turn per period
    assert stroboscopic_period(s) == 2
    assert stroboscopic_period(s, angle=False) == 0
    np.testing.assert_allclose(wrap_angle([np.pi, -np.pi, 3 * np.pi + 0.1]), [-np.pi, -np.pi, -np.pi + 0.1])
    with pytest.raises(ValueError, match="samples"):
        stroboscopic_period(np.ones(5))


@pytest.mark.parametrize("kwargs, name", [({"omega0": 0}, "omega0"), ({"beta": -0.1}, "beta"),
                                          ({"gamma": np.nan}, "gamma"), ({"omega": -1}, "omega")])
def test_invalid_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        DrivenDampedPendulum(**kwargs)


def test_invalid_arguments():
    p = DrivenDampedPendulum()
    with pytest.raises(ValueError, match="n_transient"):
        p.stroboscopic(Y0, -1, 10)
    with pytest.raises(ValueError, match="n_samples"):
        p.stroboscopic(Y0, 10, 0)
    with pytest.raises(ValueError, match="y0"):
        p.stroboscopic([0.0], 10, 10)
    with pytest.raises(ValueError, match="y0"):
        bifurcation_diagram([1.0, 1.1], np.zeros((2, 3)), 1, 1)
    with pytest.raises(ValueError, match="steps_per_period"):
        bifurcation_diagram([1.0], Y0, 1, 1, steps_per_period=2)
    with pytest.raises(ValueError, match="gammas"):
        bifurcation_diagram([np.inf], Y0, 1, 1)
    with pytest.raises(ValueError, match="not stable"):
        doubling_threshold(p, 1, (1.07, 1.075))


def test_explorer_shows_the_period_and_messages(monkeypatch):
    from mechanics.widgets import explore_driven_pendulum

    ex = explore_driven_pendulum()
    assert ex.message.value == "" and ex.n_updates == 1
    assert ex.figure.axes[2].get_title().endswith("period 1")
    ex.controls["gamma"].value = 1.078
    assert ex.figure.axes[2].get_title().endswith("period 2")
    ex.controls["omega"].value = 0.0
    assert "omega" in ex.message.value and ex.n_updates == 2
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")   # the browser's path
    ex.controls["omega"].value = 2 * np.pi
    assert ex.message.value == "" and ex.figure.axes[2].get_title().endswith("period 2")
