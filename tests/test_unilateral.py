"""One-sided constraints that let go (LagrangianSystem(..., constraints=[Ge(...)]) and simulate).

Closed forms: a particle sliding from rest at the angle theta0 from the top of a smooth sphere of
radius R leaves it where the normal force N = m g (3 cos(theta) - 2 cos(theta0)) vanishes,
cos(theta_r) = (2/3) cos(theta0), and then flies on the parabola of a projectile; a bob on a
string of length l, given the speed v0 at the bottom, goes slack where the tension
T = m (v0^2/l - 2 g + 3 g cos(phi)) vanishes (phi from the bottom), i.e. at the height
h = (v0^2 - 2 g l)/(3 g) above the pivot, with v^2 = g h there.
"""

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

from mechanics import LagrangianSystem
from mechanics.pendulums import cartesian_pendulum

G = 9.81
t = sp.Symbol("t")
m, g, R, l = sp.symbols("m g R l", positive=True)
x, y = sp.Function("x")(t), sp.Function("y")(t)
L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - m * g * y


@pytest.fixture(scope="module")
def sphere():
    system = LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(x ** 2 + y ** 2, R ** 2)])
    return system.to_numeric({m: 1.0, g: G, R: 1.0})


@pytest.fixture(scope="module")
def string():
    system = LagrangianSystem(L, [x, y], t, constraints=[sp.Le(x ** 2 + y ** 2, l ** 2)])
    return system.to_numeric({m: 1.0, g: G, l: 1.0})


def test_inequalities_are_recorded_as_one_sided_and_normalised():
    a = LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(x ** 2 + y ** 2, R ** 2)])
    b = LagrangianSystem(L, [x, y], t, constraints=[sp.Le(x ** 2 + y ** 2, l ** 2)])
    c = LagrangianSystem(L, [x, y], t, constraints=[sp.Gt(x, y ** 2)])
    d = LagrangianSystem(L, [x, y], t, constraints=[sp.Lt(y, 2 * x)])
    assert a.unilateral == [0] and sp.expand(a.constraints[0] - (x ** 2 + y ** 2 - R ** 2)) == 0
    assert b.unilateral == [0] and sp.expand(b.constraints[0] - (l ** 2 - x ** 2 - y ** 2)) == 0
    assert c.unilateral == [0] and sp.expand(c.constraints[0] - (x - y ** 2)) == 0
    assert d.unilateral == [0] and sp.expand(d.constraints[0] - (2 * x - y)) == 0
    # while active it is an equation like the others: M q'' = F + G^T lambda, G = dg/dq
    lam = a.multipliers[0]
    assert sp.expand(a.equations[0].lhs - (m * x.diff(t, 2) - 2 * lam * x)) == 0
    assert sp.expand(a.equations[1].lhs - (m * y.diff(t, 2) + m * g - 2 * lam * y)) == 0
    assert cartesian_pendulum().unilateral == []
    mixed = LagrangianSystem(L + m * sp.Function("z")(t).diff(t) ** 2 / 2,
                             [x, y, sp.Function("z")(t)], t, constraints=[sp.Function("z")(t) - 1, sp.Ge(y, 0)])
    assert mixed.unilateral == [1]


def test_particle_leaves_the_sphere_where_the_normal_force_vanishes(sphere):
    for th0 in (0.02, 0.3):
        y0 = [np.sin(th0), np.cos(th0), 0.0, 0.0]
        run = sphere.simulate(y0, (0.0, 3.0))
        (t_r, k), = run.info["released"]
        assert k == 0 and run.info["contact"] == []
        i = int(np.flatnonzero(run.t == t_r)[0])
        xr, yr, vxr, vyr = run.y[:, i]
        cos_r = yr / np.hypot(xr, yr)
        assert abs(cos_r - 2 / 3 * np.cos(th0)) < 1e-9
        assert abs(np.hypot(xr, yr) - 1.0) < 1e-12
        # speed from energy conservation, direction tangent to the sphere
        assert abs(vxr ** 2 + vyr ** 2 - 2 * G * (np.cos(th0) - cos_r)) < 1e-8
        assert abs(xr * vxr + yr * vyr) < 1e-10
        # the normal force N = |G^T lambda| = 2 R lambda, pushing, equals m g (3 cos - 2 cos th0)
        N = sphere.constraint_forces(run)
        before = run.t <= t_r
        theta = np.arctan2(run.y[0], run.y[1])
        N_formula = G * (3 * np.cos(theta) - 2 * np.cos(th0))
        radial = (N[0] * run.y[0] + N[1] * run.y[1]) / np.hypot(run.y[0], run.y[1])
        assert np.abs(radial[before] - N_formula[before]).max() < 1e-8
        assert np.all(sphere.multiplier_values(run)[0][before] > -1e-9)
        assert np.all(N[:, ~before] == 0.0) and np.all(sphere.multiplier_values(run)[0, ~before] == 0.0)
        assert run.info["active"].shape == (1, len(run))
        assert np.array_equal(run.info["active"][0], before)
        # after release: the parabola of a projectile, and the particle stays outside the sphere
        tau = run.t[~before] - t_r
        assert np.abs(run.y[0, ~before] - (xr + vxr * tau)).max() < 1e-9
        assert np.abs(run.y[1, ~before] - (yr + vyr * tau - G * tau ** 2 / 2)).max() < 1e-9
        assert np.abs(run.y[3, ~before] - (vyr - G * tau)).max() < 1e-9
        gap, _ = sphere.constraint_residual(run)
        assert np.all(gap[0, ~before] > 0) and np.abs(gap[0, before]).max() < 1e-12
        E = sphere.energy(run.y)
        assert np.abs(E - E[0]).max() < 1e-9


def test_t_eval_is_honoured_on_both_sides_and_paths_agree(sphere):
    th0 = 0.1
    y0 = [np.sin(th0), np.cos(th0), 0.0, 0.0]
    samples = np.linspace(0.0, 2.0, 401)
    runs = [sphere.simulate(y0, (0.0, 2.0), t_eval=samples) for _ in range(2)]  # plain, then compiled
    for run in runs:
        assert np.array_equal(run.t, samples)
        assert run.info["projected"] is True
    assert abs(runs[0].info["released"][0][0] - runs[1].info["released"][0][0]) < 1e-9
    assert np.abs(runs[0].y - runs[1].y).max() < 1e-8
    t_r = runs[0].info["released"][0][0]
    dense = sphere.simulate(y0, (0.0, 2.0))
    assert abs(dense.info["released"][0][0] - t_r) < 1e-9
    run = runs[1]
    i = int(np.flatnonzero(dense.t == t_r)[0])
    xr, yr, vxr, vyr = dense.y[:, i]
    after = samples > t_r
    tau = samples[after] - t_r
    assert np.abs(run.y[0, after] - (xr + vxr * tau)).max() < 1e-8
    assert np.abs(run.y[1, after] - (yr + vyr * tau - G * tau ** 2 / 2)).max() < 1e-8
    assert np.array_equal(run.info["active"][0], samples <= t_r)


def test_string_goes_slack_where_the_tension_vanishes_and_stops_when_it_tightens(string):
    v0 = np.sqrt(3.5 * G)  # between sqrt(2 g l) (rises above the pivot) and sqrt(5 g l) (loops)
    run = string.simulate([0.0, -1.0, v0, 0.0], (0.0, 3.0))
    (t_r, k), = run.info["released"]
    i = int(np.flatnonzero(run.t == t_r)[0])
    xr, yr, vxr, vyr = run.y[:, i]
    h = (v0 ** 2 - 2 * G) / (3 * G)  # height above the pivot where T = 0
    assert abs(h - 0.5) < 1e-12 and abs(yr - h) < 1e-9
    assert abs(vxr ** 2 + vyr ** 2 - G * h) < 1e-8  # v^2 = g l cos(psi), psi from the upward vertical
    T = 2 * string.multiplier_values(run)[0]  # tension T = |G^T lambda| = 2 l lambda
    phi = np.arctan2(run.y[0], -run.y[1])
    before = run.t <= t_r
    T_formula = v0 ** 2 - 2 * G + 3 * G * np.cos(phi)
    assert np.abs(T[before] - T_formula[before]).max() < 1e-8
    # free flight inside the circle until the string is taut again: the parabola meets the circle
    (t_c, kc), = run.info["contact"]
    assert kc == 0

    def radius2_minus_1(tau):
        return (xr + vxr * tau) ** 2 + (yr + vyr * tau - G * tau ** 2 / 2) ** 2 - 1.0

    tau_c = brentq(radius2_minus_1, 0.05, 2.0)
    assert radius2_minus_1(0.03) < 0  # inside the circle, slack, in between
    assert abs(t_c - (t_r + tau_c)) < 1e-9
    assert run.t[-1] == t_c and abs(np.hypot(run.y[0, -1], run.y[1, -1]) - 1.0) < 1e-9
    assert not run.info["active"][0, -1]
    samples = np.linspace(0.0, 3.0, 301)
    sampled = string.simulate([0.0, -1.0, v0, 0.0], (0.0, 3.0), t_eval=samples)
    assert np.array_equal(sampled.t, samples[samples <= t_c])
    assert abs(sampled.info["contact"][0][0] - t_c) < 1e-9


def test_start_where_the_constraint_would_pull_releases_at_t0(sphere, string):
    under = sphere.simulate([0.0, -1.0, 0.0, 0.0], (0.0, 1.0), t_eval=[0.0, 0.5, 1.0])
    assert under.info["released"] == [(0.0, 0)] and under.info["contact"] == []
    assert np.allclose(under.y[1], -1.0 - G * np.array([0.0, 0.5, 1.0]) ** 2 / 2, rtol=0, atol=1e-10)
    assert not under.info["active"].any()
    # bob held at rest above the pivot by a string: falls freely through the pivot, the string
    # is taut again at the bottom after falling 2 l
    above = string.simulate([0.0, 1.0, 0.0, 0.0], (0.0, 2.0))
    assert above.info["released"] == [(0.0, 0)]
    (t_c, k), = above.info["contact"]
    assert abs(t_c - np.sqrt(4.0 / G)) < 1e-9 and abs(above.y[1, -1] + 1.0) < 1e-9


def test_free_start_and_contact(sphere):
    drop = sphere.simulate([0.0, 2.0, 0.0, 0.0], (0.0, 2.0))
    assert drop.info["released"] == [] and not drop.info["active"].any()
    (t_c, k), = drop.info["contact"]
    assert abs(t_c - np.sqrt(2.0 / G)) < 1e-9 and abs(drop.y[1, -1] - 1.0) < 1e-9
    assert abs(drop.y[3, -1] + np.sqrt(2 * G)) < 1e-8
    # touching but moving away: free from the start
    off = sphere.simulate([0.0, 1.0, 0.0, 1.0], (0.0, 0.1))
    assert off.info["released"] == [] and off.info["contact"] == [] and not off.info["active"].any()


def test_equality_constraints_unchanged():
    num = cartesian_pendulum().to_numeric({"m": 1.0, "g": G, "l": 1.0})
    run = num.simulate([np.sin(0.5), -np.cos(0.5), 0.0, 0.0], (0.0, 2.0), t_eval=np.linspace(0, 2, 11))
    assert "released" not in run.info and "active" not in run.info
    T = -num.multiplier_values(run)[0]
    theta = np.arctan2(run.y[0], -run.y[1])
    omega = run.y[0] * run.y[3] - run.y[1] * run.y[2]
    assert np.abs(T - G * (3 * np.cos(theta) - 2 * np.cos(0.5))).max() < 1e-8
    assert np.abs(omega ** 2 - 2 * G * (np.cos(theta) - np.cos(0.5))).max() < 1e-8


def test_bad_input(sphere, string):
    with pytest.raises(ValueError, match="depends on the velocities"):
        LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(x.diff(t), 0)])
    with pytest.raises(ValueError, match="neither an equation nor an inequality"):
        LagrangianSystem(L, [x, y], t, constraints=[sp.Ne(x ** 2 + y ** 2, R ** 2)])
    with pytest.raises(ValueError, match="truth value"):
        LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(R ** 2, 0)])
    with pytest.raises(ValueError, match="does not involve the coordinates"):
        LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(R, l)])
    with pytest.raises(ValueError, match=r"forbidden region of the one-sided constraint 1"):
        sphere.simulate([0.0, 0.5, 0.0, 0.0], (0.0, 1.0))
    with pytest.raises(ValueError, match=r"forbidden region of the one-sided constraint 1"):
        string.simulate([0.0, -1.5, 0.0, 0.0], (0.0, 1.0))
    with pytest.raises(ValueError, match="impact"):
        sphere.simulate([0.0, 1.0, 0.0, -1.0], (0.0, 1.0))
    with pytest.raises(ValueError, match="events cannot be combined"):
        sphere.simulate([0.0, 1.0, 0.0, 0.0], (0.0, 1.0), events=lambda t, y: y[1])
    with pytest.raises(ValueError, match="gauss-legendre"):
        sphere.simulate([0.0, 1.0, 0.0, 0.0], (0.0, 1.0), method="gauss-legendre")
    with pytest.raises(ValueError, match="forwards in time"):
        sphere.simulate([0.0, 1.0, 0.0, 0.0], (1.0, 0.0))
    with pytest.raises(ValueError, match="y0 must have shape"):
        sphere.simulate([0.0, 1.0, 0.0], (0.0, 1.0))
    with pytest.raises(ValueError, match="t_eval must lie within"):
        sphere.simulate([0.0, 1.0, 0.0, 0.0], (0.0, 1.0), t_eval=[0.0, 2.0])


def test_mixed_equality_and_one_sided():
    """A particle held in the plane z = d that also rests on a floor y >= 0: released when lifted."""
    d, Fy = sp.Symbol("d", positive=True), sp.Symbol("F_y")
    z = sp.Function("z")(t)
    system = LagrangianSystem(L + m * z.diff(t) ** 2 / 2 + Fy * y, [x, y, z], t,
                              constraints=[z - d, sp.Ge(y, 0)])
    assert system.unilateral == [1]
    # a constant upward force F_y larger than the weight lifts it off the floor at t0
    lifted = system.to_numeric({m: 1.0, g: G, d: 0.5, Fy: 12.0})
    samples = np.array([0.0, 0.5, 1.0])
    run = lifted.simulate([0.0, 0.0, 0.5, 1.0, 0.0, 0.0], (0.0, 1.0), t_eval=samples)
    assert run.info["released"] == [(0.0, 1)] and run.info["contact"] == []
    assert np.allclose(run.y[1], (12.0 - G) * samples ** 2 / 2, rtol=0, atol=1e-10)
    assert np.allclose(run.y[0], samples, rtol=0, atol=1e-10) and np.allclose(run.y[2], 0.5, rtol=0, atol=1e-12)
    assert np.array_equal(run.info["active"], [[True] * 3, [False] * 3])
    lam = lifted.multiplier_values(run)
    assert np.all(lam[1] == 0.0) and np.allclose(lam[0], 0.0, atol=1e-10)
    # a weaker force leaves it on the floor, which pushes with m g - F_y
    resting = system.to_numeric({m: 1.0, g: G, d: 0.5, Fy: 4.0})
    run = resting.simulate([0.0, 0.0, 0.5, 1.0, 0.0, 0.0], (0.0, 1.0), t_eval=samples)
    assert run.info["released"] == [] and run.info["active"].all()
    assert np.allclose(resting.multiplier_values(run)[1], G - 4.0, rtol=0, atol=1e-10)
    assert np.allclose(run.y[1], 0.0, atol=1e-12) and np.allclose(run.y[0], samples, atol=1e-10)
