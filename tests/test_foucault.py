"""Tests of mechanics.pendulums.FoucaultPendulum: equations from the rotating-frame Lagrangian,
the precession rate Omega sin(latitude) measured from simulations, its sign in each hemisphere."""

import numpy as np
import pytest
import sympy as sp

from mechanics import FoucaultPendulum, euler_lagrange
from mechanics.pendulums import EARTH_OMEGA, PANTHEON_LATITUDE


def test_equations_are_the_rotating_frame_lagrangian_to_first_order_in_omega():
    # L = |r' + Omega x r|^2 / 2 - omega0^2 (x^2 + y^2) / 2 per unit mass, bob in the plane z = 0,
    # Omega = Omega (0, cos lat, sin lat) in east-north-up components
    t = sp.Symbol("t", real=True)
    W, lat, w0 = sp.symbols("Omega lambda omega_0", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    r = sp.Matrix([x, y, 0])
    Om = W * sp.Matrix([0, sp.cos(lat), sp.sin(lat)])
    v = r.diff(t) + Om.cross(r)
    L = v.dot(v) / 2 - w0**2 * (x**2 + y**2) / 2
    eqs = [e.lhs for e in euler_lagrange(L, [x, y], t)]
    first = [e.subs(W, 0) + W * sp.diff(e, W).subs(W, 0) for e in eqs]   # drop the centrifugal O(Omega^2) terms
    centrifugal = [sp.simplify(e - f) for e, f in zip(eqs, first)]
    assert sp.simplify(centrifugal[0] + W**2 * x) == 0 and sp.simplify(centrifugal[1] + W**2 * sp.sin(lat)**2 * y) == 0
    ax = sp.solve(first[0], x.diff(t, 2))[0]
    ay = sp.solve(first[1], y.diff(t, 2))[0]
    assert sp.simplify(ax - (-w0**2 * x + 2 * W * sp.sin(lat) * y.diff(t))) == 0
    assert sp.simplify(ay - (-w0**2 * y - 2 * W * sp.sin(lat) * x.diff(t))) == 0
    # and numerically equal to the class's right-hand side
    p = FoucaultPendulum(l=10.0, latitude=0.7, Omega=0.05)
    state = np.array([0.3, -0.2, 0.4, 0.1])
    sub = {w0: p.omega0, W: 0.05, lat: 0.7, x: state[0], y: state[1]}
    sub_d = {x.diff(t): state[2], y.diff(t): state[3]}
    expected = [float(ax.subs(sub_d).subs(sub)), float(ay.subs(sub_d).subs(sub))]
    np.testing.assert_allclose(p.rhs(0.0, state)[2:], expected, rtol=1e-13)
    if p.rhs.compiled is not None:
        out = np.empty(4)
        p.rhs.compiled(0.0, state, out, p.rhs.params)
        np.testing.assert_allclose(out, p.rhs(0.0, state), rtol=1e-14)


def test_precession_rate_is_omega_sin_latitude():
    p = FoucaultPendulum()
    assert p.precession_rate == pytest.approx(EARTH_OMEGA * np.sin(PANTHEON_LATITUDE), rel=1e-15)
    assert p.precession_period / 3600 == pytest.approx(31.79, abs=0.01)   # Paris: about 31.8 h
    assert FoucaultPendulum(latitude=np.pi / 2).precession_period == pytest.approx(86164.1, abs=0.1)


def _measured(p, hours):
    T = 2 * np.pi / p.omega0
    t = np.arange(0.0, hours * 3600.0, T / 40)
    traj = p.simulate([1.0, 0.0, 0.0, 0.0], (0.0, t[-1]), t_eval=t)
    return p.measured_precession_rate(traj), traj


def test_measured_precession_in_paris_matches_the_rate():
    p = FoucaultPendulum()
    rate, traj = _measured(p, 2.0)
    assert rate == pytest.approx(p.precession_rate, rel=1e-3)
    E = p.energy(traj.y)
    assert np.ptp(E) / E[0] < 1e-7      # the Coriolis force does no work


def test_no_precession_at_the_equator_and_opposite_sense_in_the_south():
    rate0, _ = _measured(FoucaultPendulum(latitude=0.0), 1.0)
    assert abs(rate0) < 1e-9
    north, _ = _measured(FoucaultPendulum(latitude=np.radians(60)), 1.0)
    south, _ = _measured(FoucaultPendulum(latitude=-np.radians(60)), 1.0)
    assert north > 0 > south
    assert north == pytest.approx(EARTH_OMEGA * np.sin(np.radians(60)), rel=1e-3)
    assert south == pytest.approx(-north, rel=1e-6)


def test_exaggerated_rotation_precesses_at_exactly_omega_z():
    # in the frame turning at -Omega_z the motion is an isotropic oscillator: exact for any Omega
    p = FoucaultPendulum(l=1.0, latitude=np.radians(30), Omega=0.2)
    rate, _ = _measured(p, 0.05)
    assert rate == pytest.approx(0.1, rel=1e-3)


@pytest.mark.parametrize("kwargs, name", [({"l": 0.0}, "l"), ({"l": -1.0}, "l"), ({"latitude": 1.6}, "latitude"),
                                          ({"latitude": -2.0}, "latitude"), ({"g": 0.0}, "g"),
                                          ({"Omega": np.inf}, "Omega")])
def test_invalid_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        FoucaultPendulum(**kwargs)
