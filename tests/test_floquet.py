"""Tests of mechanics.floquet: monodromy matrices, Floquet multipliers, periodic orbits, period doublings.

Exact cases: the free and the damped oscillator (multipliers exp((-beta +- i omega_d) T)), the
Mathieu equation (q = 0 in closed form, det M = 1 for every q, the boundaries of the first tongue
from scipy's characteristic values a_1(q), b_1(q) where tr M = -2, multipliers inside and outside
it), the damped Mathieu equation (det M = exp(-2 beta pi), Liouville), Kapitza's pendulum (the
inverted position is stable exactly above the Mathieu boundary a_0(q), and Kapitza's criterion
a^2 omega^2 > 2 g l decides on both sides), the driven oscillator's steady state, and Taylor's
first period doubling gamma_1 = 1.0663729 to 1e-6, and the pendulum driven horizontally (its first
doubling, det M = exp(-2 beta T), the period-2 split growing as sqrt(gamma - gamma_1)).
"""

import numpy as np
import pytest
from scipy.special import mathieu_a, mathieu_b

import mechanics
from mechanics import DrivenDampedPendulum, doubling_threshold, floquet_multipliers, monodromy, periodic_orbit

G, L = 9.81, 1.0


def mathieu(a, q, beta=0.0):
    """x'' + 2 beta x' + (a - 2 q cos 2t) x = 0, period pi."""
    return lambda t, y: np.array([y[1], -2 * beta * y[1] - (a - 2 * q * np.cos(2 * t)) * y[0]])


def kapitza(a, omega, g=G, l=L):
    """Pendulum (angle theta from the downward vertical) whose pivot moves vertically as a cos(omega t)."""
    return lambda t, y: np.array([y[1], -(g - a * omega ** 2 * np.cos(omega * t)) / l * np.sin(y[0])])


def test_public_names():
    for name in ("monodromy", "floquet_multipliers", "periodic_orbit", "doubling_threshold"):
        assert getattr(mechanics, name) is getattr(mechanics.floquet, name)


def test_damped_oscillator_multipliers_in_closed_form():
    beta, w0, T = 0.3, 2.0, 1.7
    wd = np.sqrt(w0 ** 2 - beta ** 2)
    rhs = lambda t, y: np.array([y[1], -2 * beta * y[1] - w0 ** 2 * y[0]])  # noqa: E731
    mu = floquet_multipliers(rhs, [0.0, 0.0], T)
    expected = np.exp((-beta + 1j * wd) * T), np.exp((-beta - 1j * wd) * T)
    assert sorted(mu, key=np.imag) == pytest.approx(sorted(expected, key=np.imag), abs=1e-9)
    assert np.abs(mu) == pytest.approx(np.exp(-beta * T), abs=1e-9)
    # the matrix itself: x(T) = e^{-beta T} (cos wd T + beta/wd sin wd T) x0 + e^{-beta T} sin(wd T)/wd v0
    M = monodromy(rhs, [0.0, 0.0], T)
    e, c, s = np.exp(-beta * T), np.cos(wd * T), np.sin(wd * T)
    np.testing.assert_allclose(M[0], [e * (c + beta / wd * s), e * s / wd], atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(M), np.exp(-2 * beta * T), rtol=1e-9)


def test_monodromy_accepts_a_system_and_a_start_time():
    p = DrivenDampedPendulum(gamma=0.0)           # no drive: the rest state is an equilibrium
    M1 = monodromy(p, [0.0, 0.0], 1.0)
    M2 = monodromy(p.rhs, [0.0, 0.0], 1.0, t0=0.37)
    np.testing.assert_allclose(M1, M2, atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(M1), np.exp(-2 * p.beta), rtol=1e-8)


def test_mathieu_without_pumping_and_det_one():
    for a in (0.3, 2.5):
        mu = floquet_multipliers(mathieu(a, 0.0), [0.0, 0.0], np.pi)
        expected = np.exp(1j * np.pi * np.sqrt(a)), np.exp(-1j * np.pi * np.sqrt(a))
        assert sorted(mu, key=np.imag) == pytest.approx(sorted(expected, key=np.imag), abs=1e-9)
    for a, q in ((1.0, 0.4), (0.2, 0.9), (3.7, 1.3)):
        assert np.linalg.det(monodromy(mathieu(a, q), [0.0, 0.0], np.pi)) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("q", [0.2, 0.8])
def test_mathieu_first_tongue(q):
    a1, b1 = mathieu_a(1, q), mathieu_b(1, q)    # the tongue's edges, b_1 < a_1
    assert b1 < a1
    for edge in (a1, b1):                              # a 2 pi-periodic solution: tr M = -2 exactly
        assert np.trace(monodromy(mathieu(edge, q), [0.0, 0.0], np.pi)) == pytest.approx(-2.0, abs=1e-8)
    inside = floquet_multipliers(mathieu(0.5 * (a1 + b1), q), [0.0, 0.0], np.pi)
    assert np.all(np.abs(inside.imag) < 1e-12) and np.all(inside.real < 0)
    assert inside[0].real < -1 and inside[0] * inside[1] == pytest.approx(1.0, abs=1e-9)
    for a in (b1 - 0.05, a1 + 0.05):                   # just outside: on the unit circle, not real
        mu = floquet_multipliers(mathieu(a, q), [0.0, 0.0], np.pi)
        assert np.abs(mu) == pytest.approx([1.0, 1.0], abs=1e-8)
        assert np.all(np.abs(mu.imag) > 1e-3)


def test_damped_mathieu_liouville():
    beta = 0.05
    M = monodromy(mathieu(1.0, 0.3, beta), [0.0, 0.0], np.pi)
    assert np.linalg.det(M) == pytest.approx(np.exp(-2 * beta * np.pi), rel=1e-9)


def test_kapitza_criterion_on_both_sides():
    a = 0.05                                            # amplitude 5 cm, pendulum 1 m: a << l
    w_kapitza = np.sqrt(2 * G * L) / a                  # a^2 omega^2 = 2 g l
    for factor, stable in ((1.15, True), (0.85, False)):
        w = factor * w_kapitza
        mu = floquet_multipliers(kapitza(a, w), [np.pi, 0.0], 2 * np.pi / w)
        assert np.prod(mu).real == pytest.approx(1.0, abs=1e-8)      # undamped: det M = 1
        assert (np.max(np.abs(mu)) < 1 + 1e-7) == stable
    # the exact boundary: the linearised equation is Mathieu's with a_M = -4 g/(l omega^2), q_M = 2 a / l,
    # stable above a_0(q_M); close to Kapitza's for a << l
    q = 2 * a / L
    w_c = np.sqrt(-4 * G / (L * mathieu_a(0, q)))
    assert w_c == pytest.approx(w_kapitza, rel=2e-3)
    traces = [np.trace(monodromy(kapitza(a, w), [np.pi, 0.0], 2 * np.pi / w)) for w in (0.999 * w_c, 1.001 * w_c)]
    assert traces[0] > 2 > traces[1] > -2
    # the hanging position is always stable (multipliers on the unit circle)
    mu = floquet_multipliers(kapitza(a, w_kapitza), [0.0, 0.0], 2 * np.pi / w_kapitza)
    assert np.abs(mu) == pytest.approx([1.0, 1.0], abs=1e-8)


def test_periodic_orbit_of_the_driven_oscillator():
    beta, w0, w = 0.1, 2.0, 1.3
    rhs = lambda t, y: np.array([y[1], -2 * beta * y[1] - w0 ** 2 * y[0] + np.cos(w * t)])  # noqa: E731
    A = 1 / np.hypot(w0 ** 2 - w ** 2, 2 * beta * w)
    delta = np.arctan2(2 * beta * w, w0 ** 2 - w ** 2)
    t0 = 0.4
    y = periodic_orbit(rhs, [1.0, -1.0], 2 * np.pi / w, t0=t0)
    np.testing.assert_allclose(y, [A * np.cos(w * t0 - delta), -A * w * np.sin(w * t0 - delta)], atol=1e-9)


def test_periodic_orbits_of_the_driven_pendulum():
    p = DrivenDampedPendulum(gamma=1.06)
    y = periodic_orbit(p, [-0.2, 18.0], p.period)
    strobe = p.stroboscopic([-np.pi / 2, 0.0], 300, 2)     # the attractor after a transient
    np.testing.assert_allclose(y, strobe[:, 0], atol=1e-7)
    mu = floquet_multipliers(p, y, p.period)
    assert np.max(np.abs(mu)) < 1 and np.prod(mu).real == pytest.approx(np.exp(-2 * p.beta), rel=1e-6)
    # past gamma_1 the period-1 orbit still exists, unstable with a multiplier below -1 (Newton finds it)
    q = p.with_gamma(1.07)
    y1 = periodic_orbit(q, y, q.period)
    assert floquet_multipliers(q, y1, q.period)[0].real < -1
    y2 = periodic_orbit(q, q.stroboscopic([-np.pi / 2, 0.0], 400, 1)[:, 0], 2 * q.period)
    assert np.max(np.abs(floquet_multipliers(q, y2, 2 * q.period))) < 1
    assert np.max(np.abs(y2 - y1)) > 0.05                 # a different orbit


def test_taylors_first_period_doubling():
    g1 = doubling_threshold(DrivenDampedPendulum(), 1, (1.06, 1.07))
    assert g1 == pytest.approx(1.0663729, abs=1e-6)
    # the same from a factory gamma -> system (drive period, start and angle given explicitly)
    g1f = doubling_threshold(lambda g: DrivenDampedPendulum(gamma=g), 1, (1.064, 1.068), (-np.pi / 2, 0.0),
                             drive_period=1.0, angles=(0,), tol=1e-7)
    assert g1f == pytest.approx(g1, abs=2e-7)


def test_the_threshold_lies_within_half_tol_of_the_multipliers_crossing():
    """Brent's method keeps a bracket: the critical multiplier is above -1 just below the result
    minus tol/2 and below -1 just above the result plus tol/2 (its slope here is about -40 per unit
    gamma, so 0.6 tol moves it by 2e-4, far above its finite-difference error)."""
    pendulum, tol = DrivenDampedPendulum(), 1e-5
    g1 = doubling_threshold(pendulum, 1, (1.06, 1.07), tol=tol)

    def critical(gamma):
        p = pendulum.with_gamma(gamma)
        y = periodic_orbit(p, p.stroboscopic((-np.pi / 2, 0.0), 300, 1)[:, 0], p.period)
        return float(np.min(floquet_multipliers(p, y, p.period).real))

    assert critical(g1 - 0.6 * tol) > -1 > critical(g1 + 0.6 * tol)


def test_second_doubling_and_the_orbit_below_it():
    g2 = doubling_threshold(DrivenDampedPendulum(), 2, (1.075, 1.0805), tol=1e-7)
    assert g2 == pytest.approx(1.0793139, abs=1e-6)


def horizontally_driven(gamma, omega=2 * np.pi, omega0=3 * np.pi, beta=0.75 * np.pi):
    """Pendulum whose pivot moves horizontally as A cos(omega t), gamma = A omega^2 / g, Taylor's damping."""
    return lambda t, y: np.array([y[1], -2 * beta * y[1] - omega0 ** 2 * np.sin(y[0])
                                  + gamma * omega0 ** 2 * np.cos(y[0]) * np.cos(omega * t)])


def test_horizontally_driven_pendulum_doubles_with_a_square_root_split():
    """Its first doubling (an orbit reached from rest) at gamma_1 = 6.449098; above it the two samples
    of the period-2 orbit split as sqrt(gamma - gamma_1), the same constant at two distances."""
    g1 = doubling_threshold(horizontally_driven, 1, (6.40, 6.46), (0.0, 0.0), drive_period=1.0, angles=(0,),
                            n_transient=300, tol=1e-7)
    assert g1 == pytest.approx(6.449098, abs=1e-6)
    y = periodic_orbit(horizontally_driven(6.40), (2.0445, -9.471), 1.0)
    mu = floquet_multipliers(horizontally_driven(6.40), y, 1.0)
    assert np.prod(mu).real == pytest.approx(np.exp(-1.5 * np.pi), rel=1e-6)     # Liouville: exp(-2 beta T)
    splits = []
    for dg in (0.003, 0.012):
        y2 = periodic_orbit(horizontally_driven(g1 + dg), y + [0.05, 0.0], 2.0)
        y1 = mechanics.simulate(horizontally_driven(g1 + dg), y2, (0.0, 1.0), t_eval=[1.0], rtol=1e-11).y[:, -1]
        splits.append(abs(y1[0] - y2[0]) / np.sqrt(dg))
    assert splits[0] == pytest.approx(splits[1], rel=0.01) and splits[0] > 1.0


def test_bad_input():
    osc = lambda t, y: np.array([y[1], -y[0]])  # noqa: E731
    with pytest.raises(ValueError, match="rhs"):
        monodromy(42, [0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="period"):
        monodromy(osc, [0.0, 0.0], 0.0)
    with pytest.raises(ValueError, match=r"rhs\(t0, y0\).*shape of y0"):      # dy/dt of the wrong size
        monodromy(lambda t, y: np.array([y[1]]), [0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match=r"rhs\(t0, y0\).*shape of y0"):      # a scalar
        floquet_multipliers(lambda t, y: 1.0, [0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="y0"):
        floquet_multipliers(osc, [np.nan, 0.0], 1.0)
    with pytest.raises(ValueError, match="y0"):
        monodromy(osc, [[0.0, 0.0]], 1.0)
    with pytest.raises(ValueError, match="eps"):
        monodromy(osc, [0.0, 0.0], 1.0, eps=0.5)
    with pytest.raises(ValueError, match="t0"):
        monodromy(osc, [0.0, 0.0], 1.0, t0=np.inf)
    with pytest.raises(ValueError, match="shift"):
        periodic_orbit(osc, [0.0, 0.0], 1.0, shift=[1.0])
    with pytest.raises(ValueError, match="max_iter"):
        periodic_orbit(osc, [0.0, 0.0], 1.0, max_iter=0)
    with pytest.raises(ValueError, match="singular"):               # x' = 1: no periodic orbit, M = 1
        periodic_orbit(lambda t, y: np.ones(1), [0.0], 1.0)
    p = DrivenDampedPendulum()
    with pytest.raises(ValueError, match="gamma_bracket"):
        doubling_threshold(p, 1, (1.07, 1.06))
    with pytest.raises(ValueError, match="gamma_bracket"):
        doubling_threshold(p, 1, 1.06)
    with pytest.raises(ValueError, match=r"below -1 \(multipliers \[-0\.8447\d*, -0\.0106\d*\]\)"):   # no doubling; by modulus
        doubling_threshold(p, 1, (1.06, 1.062))
    with pytest.raises(ValueError, match="not stable"):           # gamma_lo past the threshold
        doubling_threshold(p, 1, (1.07, 1.075))
    with pytest.raises(ValueError, match="period 1, not 2"):      # the orbit at gamma_lo has period 1
        doubling_threshold(p, 2, (1.06, 1.07))
    with pytest.raises(ValueError, match="period"):
        doubling_threshold(p, 0, (1.06, 1.07))
    with pytest.raises(ValueError, match="system"):
        doubling_threshold("pendulum", 1, (1.06, 1.07))
    with pytest.raises(ValueError, match="y0"):
        doubling_threshold(lambda g: p.with_gamma(g), 1, (1.06, 1.07))
    with pytest.raises(ValueError, match="tol"):
        doubling_threshold(p, 1, (1.06, 1.07), tol=0.0)
