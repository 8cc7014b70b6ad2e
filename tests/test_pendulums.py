"""Tests of mechanics.pendulums: equations vs. the report, conservation laws, the poles, g = 0."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, strategies as st

from mechanics.pendulums import (DoublePendulum, SphericalPendulum, double_pendulum_accelerations,
                                 double_pendulum_lagrangian, spherical_pendulum_lagrangian)


# -- equations equal to the report's (after checking them by hand) -----------------------------

def test_spherical_equations_match_report_3_1_and_3_2():
    sysm = spherical_pendulum_lagrangian()
    th, ph = sysm.coordinates
    t = sysm.t
    syms = {str(s): s for s in sysm.parameters}
    m, l, g = syms["m"], syms["l"], syms["g"]
    acc = sysm.accelerations
    # (3.1): theta'' = phi'^2 sin cos - (g/l) sin
    rhs31 = ph.diff(t) ** 2 * sp.sin(th) * sp.cos(th) - g / l * sp.sin(th)
    assert sp.simplify(acc[th] - rhs31) == 0
    # (3.2): p_phi = m l^2 sin^2(theta) phi' is conserved (phi is cyclic)
    assert sysm.cyclic_coordinates == [ph]
    assert sp.simplify(sysm.conserved_momenta[ph] - m * l ** 2 * sp.sin(th) ** 2 * ph.diff(t)) == 0
    # energy function
    E = m * l ** 2 * (th.diff(t) ** 2 + sp.sin(th) ** 2 * ph.diff(t) ** 2) / 2 - m * g * l * sp.cos(th)
    assert sp.simplify(sysm.energy - E) == 0


def _double_symbols():
    sysm = double_pendulum_lagrangian()
    s = {str(x): x for x in sysm.parameters}
    return sysm, sysm.t, sysm.coordinates, tuple(s[k] for k in ("m1", "m2", "l1", "l2", "g"))


def test_double_kinetic_energy_equals_positions():
    sysm, t, (th1, th2), (m1, m2, l1, l2, g) = _double_symbols()
    r1 = sp.Matrix([l1 * sp.sin(th1), -l1 * sp.cos(th1)])
    r2 = r1 + sp.Matrix([l2 * sp.sin(th2), -l2 * sp.cos(th2)])
    L = (m1 * r1.diff(t).dot(r1.diff(t)) + m2 * r2.diff(t).dot(r2.diff(t))) / 2 - g * (m1 * r1[1] + m2 * r2[1])
    assert sp.simplify(sysm.L - L) == 0


def test_double_equations_match_report_3_4_and_3_5():
    sysm, t, (th1, th2), (m1, m2, l1, l2, g) = _double_symbols()
    a1, a2 = sp.symbols("a1 a2")
    d = th1 - th2
    w1, w2 = th1.diff(t), th2.diff(t)
    eq34 = l1 * (m1 + m2) * a1 + l2 * m2 * sp.cos(d) * a2 + l2 * m2 * sp.sin(d) * w2 ** 2 + (m1 + m2) * g * sp.sin(th1)
    eq35 = l2 * m2 * a2 + l1 * m2 * sp.cos(d) * a1 - l1 * m2 * sp.sin(d) * w1 ** 2 + m2 * g * sp.sin(th2)
    sub = {th1.diff(t, 2): a1, th2.diff(t, 2): a2}
    e1 = sysm.equations[0].lhs.subs(sub)
    e2 = sysm.equations[1].lhs.subs(sub)
    assert sp.simplify(e1 - l1 * eq34) == 0
    assert sp.simplify(e2 - l2 * eq35) == 0


@given(st.lists(st.floats(-6, 6), min_size=4, max_size=4),
       st.lists(st.floats(0.2, 3.0), min_size=4, max_size=4))
def test_vectorised_accelerations_equal_engine(y, p):
    dp = DoublePendulum(m1=p[0], m2=p[1], l1=p[2], l2=p[3], g=9.5)
    a_engine = dp.numeric.accelerations(0.0, np.array(y))
    a_fast = double_pendulum_accelerations(*y, **dp.parameters)
    np.testing.assert_allclose(a_fast, a_engine, rtol=1e-10, atol=1e-10)


def test_vectorised_accelerations_broadcast():
    dp = DoublePendulum()
    rng = np.random.default_rng(0)
    Y = rng.uniform(-3, 3, size=(4, 7, 3))
    a1, a2 = dp.accelerations(0.0, Y)
    assert a1.shape == a2.shape == (7, 3)
    np.testing.assert_allclose([a1[2, 1], a2[2, 1]], dp.numeric.accelerations(0.0, Y[:, 2, 1]), rtol=1e-12)


# -- conservation laws ---------------------------------------------------------------------------

def test_double_pendulum_energy_conserved_chaotic():
    dp = DoublePendulum()
    y0 = [3 * np.pi / 4, np.pi / 2, 4.5, 4.5]
    tr = dp.simulate(y0, (0, 20), t_eval=np.linspace(0, 20, 401))
    E = dp.energy(tr.y)
    assert E.shape == (401,)
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-8


@pytest.mark.parametrize("y0", [[0.8, 0.3, 0.5, 2.0], [2.5, 0.0, -1.0, 0.7], [np.pi / 4, np.pi, 1.0, 1.0]])
def test_spherical_energy_and_Lz_conserved(y0):
    sp_ = SphericalPendulum(l=1.3, g=9.81, m=0.7)
    tr = sp_.simulate(y0, (0, 30), t_eval=np.linspace(0, 30, 301))
    E, Lz = sp_.energy(tr.y), sp_.angular_momentum_z(tr.y)
    scale_E = np.max(np.abs(E))
    assert np.max(np.abs(E - E[0])) / scale_E < 1e-7
    assert np.max(np.abs(Lz - Lz[0])) / abs(Lz[0]) < 1e-7
    assert np.all(np.isfinite(tr.y))


def test_long_run_conservation_with_constraint_stabilisation():
    sp_ = SphericalPendulum()
    y0 = [2.2, 0.0, 0.0, 0.7]           # above the horizontal: the unstabilised drift is ~2e-6 here
    tr = sp_.simulate(y0, (0, 120), t_eval=np.linspace(0, 120, 1201))
    E, Lz = sp_.energy(tr.y), sp_.angular_momentum_z(tr.y)
    assert np.max(np.abs(E - E[0])) / np.max(np.abs(E)) < 1e-7
    assert np.max(np.abs(Lz - Lz[0])) / abs(Lz[0]) < 1e-7
    r = np.linalg.norm(tr.info["cartesian"][:3], axis=0)
    assert np.max(np.abs(r - sp_.l)) < 1e-8


def test_cartesian_chart_equals_theta_phi_equations_away_from_poles():
    sp_ = SphericalPendulum()
    y0 = [1.0, 0.2, 0.3, 1.5]   # theta stays in a band well away from 0 and pi
    t = np.linspace(0, 10, 201)
    a = sp_.simulate(y0, (0, 10), t_eval=t)
    b = sp_.simulate_chart(y0, (0, 10), t_eval=t)
    assert 0.3 < b.y[0].min() and b.y[0].max() < 2.8
    np.testing.assert_allclose(a.y, b.y, atol=1e-7)


def test_cartesian_rhs_invariants():
    sp_ = SphericalPendulum(l=2.0, g=9.81)
    s = sp_.to_cartesian([0.7, 0.4, 1.1, -0.6])
    ds = sp_.cartesian_rhs(0.0, s)
    r, v, a = s[:3], s[3:], ds[3:]
    np.testing.assert_allclose(sp_.cartesian_rhs(0.0, s, alpha=0.0), ds, atol=1e-12)   # on the sphere
    assert np.dot(r, v) == pytest.approx(0.0, abs=1e-14)             # tangent velocity
    assert np.dot(r, a) + np.dot(v, v) == pytest.approx(0.0, abs=1e-12)  # stays on the sphere
    np.testing.assert_allclose(sp_.from_cartesian(s), [0.7, 0.4, 1.1, -0.6], rtol=1e-12)


# -- the poles -----------------------------------------------------------------------------------

@pytest.mark.parametrize("theta0", [0.0, 1e-9, 1e-4])
def test_spherical_near_and_through_pole(theta0):
    sp_ = SphericalPendulum()
    y0 = [theta0, 0.3, 1.5, 2.0]
    tr = sp_.simulate(y0, (0, 20), t_eval=np.linspace(0, 20, 2001))
    assert np.all(np.isfinite(tr.y))
    E = sp_.energy(tr.y)
    assert np.max(np.abs(E - E[0])) / np.max(np.abs(E)) < 1e-7
    Lz = sp_.angular_momentum_z(tr.y)
    L_scale = sp_.m * sp_.l ** 2 * 1.5          # |L| = m l |v| at the start
    assert np.max(np.abs(Lz - Lz[0])) / L_scale < 1e-7
    assert tr.y[0].min() < 1e-3                 # the orbit really returns close to the pole
    assert np.all((tr.y[0] >= 0) & (tr.y[0] <= np.pi))


def test_start_exactly_at_pole_moves_in_plane_of_phi0():
    sp_ = SphericalPendulum()
    phi0 = 0.7
    tr = sp_.simulate([0.0, phi0, 2.0, 5.0], (0, 5), t_eval=np.linspace(0, 5, 101))
    r = sp_.positions(tr.y)
    # L_z = 0: the motion is a planar pendulum in the vertical plane containing (cos phi0, sin phi0, 0)
    normal = np.array([-np.sin(phi0), np.cos(phi0), 0.0])
    assert np.max(np.abs(normal @ r)) < 1e-9
    assert tr.y[1, 0] == pytest.approx(phi0)
    assert tr.y[2, 0] == pytest.approx(2.0)


def test_theta_phi_chart_struggles_near_pole_but_simulate_does_not():
    """The (theta, phi) equations need phi' ~ L_z / sin^2 theta: a near-polar orbit is stiff there."""
    sp_ = SphericalPendulum()
    y0 = [1e-3, 0.0, 1.5, 1e-3]
    fast = sp_.simulate(y0, (0, 2))
    slow = sp_.simulate_chart(y0, (0, 2))
    assert fast.nfev < 1000 and slow.nfev > 5 * fast.nfev
    np.testing.assert_allclose(sp_.positions(fast.y[:, -1]), sp_.positions(slow.y[:, -1]), atol=1e-6)


# -- g = 0: great circles ----------------------------------------------------------------------

def test_g0_orbits_are_great_circles():
    sp_ = SphericalPendulum(g=0.0)
    y0 = [np.pi / 4, np.pi, 1.0, 1.0]        # the report's Figure 3.5 initial conditions
    tr = sp_.simulate(y0, (0, 30), t_eval=np.linspace(0, 30, 601))
    r = sp_.positions(tr.y)
    s0 = sp_.to_cartesian(y0)
    L = np.cross(s0[:3], s0[3:])
    n = L / np.linalg.norm(L)
    assert np.max(np.abs(n @ r)) < 1e-9                 # in the plane through the pivot, normal L
    speed = np.linalg.norm(s0[3:])
    np.testing.assert_allclose(np.linalg.norm(tr.info["cartesian"][3:], axis=0), speed, rtol=1e-9)


# -- positions, shapes, validation ---------------------------------------------------------------

def test_positions_shapes():
    sp_, dp = SphericalPendulum(), DoublePendulum(l1=2.0)
    assert sp_.positions([0.1, 0.2, 0.0, 0.0]).shape == (3,)
    assert sp_.positions(np.zeros((4, 5))).shape == (3, 5)
    np.testing.assert_allclose(sp_.positions([0.0, 0.0, 0, 0]), [0, 0, -1.0])
    r1, r2 = dp.positions([np.pi / 2, 0.0, 0, 0])
    assert r1.shape == r2.shape == (2,)
    np.testing.assert_allclose(r1, [2.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(r2, [2.0, -1.0], atol=1e-15)
    r1, r2 = dp.positions(np.zeros((4, 6)))
    assert r1.shape == r2.shape == (2, 6)
    assert dp.energy(np.zeros((4, 2, 3))).shape == (2, 3)
    assert sp_.angular_momentum_z(np.ones((4, 3))).shape == (3,)
    with pytest.raises(ValueError, match="shape"):
        dp.positions([0.0, 1.0])


@pytest.mark.parametrize("kw, name", [({"m1": 0.0}, "m1"), ({"m2": -1.0}, "m2"), ({"l1": np.inf}, "l1"),
                                      ({"l2": 0}, "l2"), ({"g": np.nan}, "g")])
def test_double_bad_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        DoublePendulum(**kw)


@pytest.mark.parametrize("kw, name", [({"l": 0.0}, "l"), ({"m": -2.0}, "m"), ({"g": np.inf}, "g"),
                                      ({"l": "x"}, "l")])
def test_spherical_bad_parameters(kw, name):
    with pytest.raises(ValueError, match=name):
        SphericalPendulum(**kw)


def test_bad_initial_states():
    with pytest.raises(ValueError, match="y0"):
        SphericalPendulum().simulate([np.nan, 0, 0, 0], (0, 1))
    with pytest.raises(ValueError, match="y0"):
        DoublePendulum().simulate([0.0, 0.0, 0.0], (0, 1))


# -- explorers -----------------------------------------------------------------------------------

def test_pendulum_explorers_update_in_place_and_report_bad_values():
    from mechanics.widgets import explore_double_pendulum, explore_spherical_pendulum
    for make, key in ((explore_double_pendulum, "m1"), (explore_spherical_pendulum, "l")):
        ex = make()
        fig, n0 = ex.figure, ex.n_updates
        artists = [id(line) for ax in fig.axes for line in ax.lines]
        first = next(iter(ex.controls))
        ex.controls[first].value = ex.controls[first].value + 0.1
        assert ex.n_updates == n0 + 1 and ex.message.value == ""
        assert ex.figure is fig and [id(line) for ax in fig.axes for line in ax.lines] == artists
        ex.controls[key].value = 0.0                      # invalid: a message, no update
        assert key in ex.message.value and ex.n_updates == n0 + 1
