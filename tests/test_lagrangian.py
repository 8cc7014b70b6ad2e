"""Tests of the symbolic Euler-Lagrange engine on known systems.

The equations of the spherical and double pendulum are compared with the report's
(3.1), (3.2), (3.4), (3.5); conserved quantities are checked along simulated
trajectories; the error cases of the public API are checked.
"""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy.physics.mechanics import dynamicsymbols

from mechanics import LagrangianSystem, NumericLagrangianSystem, euler_lagrange

t = sp.Symbol("t")
m, l, g, k = sp.symbols("m l g k", positive=True)


def lhs(eq):
    """Left-hand side of ``Eq(expr, 0)`` (the engine's form d/dt(dL/dq') - dL/dq)."""
    assert isinstance(eq, sp.Eq) and eq.rhs == 0
    return eq.lhs


def assert_proportional(expr, expected, factor):
    """``expr == factor * expected`` exactly, with a nonzero factor stated by the test."""
    assert factor != 0
    assert sp.simplify(expr - factor * expected) == 0


# --------------------------------------------------------------------------- known systems
def spring_mass():
    x = sp.Function("x")(t)
    return x, LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t)


def spherical_pendulum():
    theta, phi = dynamicsymbols("theta phi")
    L = m * l ** 2 * (theta.diff(t) ** 2 + phi.diff(t) ** 2 * sp.sin(theta) ** 2) / 2 + m * g * l * sp.cos(theta)
    return theta, phi, LagrangianSystem(L, [theta, phi], t)


def double_pendulum_lagrangian():
    m1, m2, l1, l2 = sp.symbols("m1 m2 l1 l2", positive=True)
    th1, th2 = dynamicsymbols("theta1 theta2")
    # Cartesian positions (report 3.1.2), so the Lagrangian is derived, not copied
    x1, y1 = l1 * sp.sin(th1), -l1 * sp.cos(th1)
    x2, y2 = x1 + l2 * sp.sin(th2), y1 - l2 * sp.cos(th2)
    T = (m1 * (x1.diff(t) ** 2 + y1.diff(t) ** 2) + m2 * (x2.diff(t) ** 2 + y2.diff(t) ** 2)) / 2
    V = m1 * g * y1 + m2 * g * y2
    return (m1, m2, l1, l2), (th1, th2), T - V


def test_spring_mass_equation_mass_matrix_energy():
    x, S = spring_mass()
    (eq,) = S.equations
    assert sp.expand(lhs(eq) - (m * x.diff(t, 2) + k * x)) == 0  # m x'' + k x = 0 (report 2.1.3)
    assert S.mass_matrix == sp.Matrix([[m]])
    assert sp.simplify(S.accelerations[x] + k * x / m) == 0
    assert sp.expand(S.energy - (m * x.diff(t) ** 2 / 2 + k * x ** 2 / 2)) == 0
    assert S.cyclic_coordinates == [] and S.conserved_momenta == {}
    assert S.parameters == {m, k}


def test_euler_lagrange_function_matches_system():
    x, S = spring_mass()
    assert euler_lagrange(S.L, [x], t) == S.equations
    assert euler_lagrange(S.L, x, t) == S.equations  # a single coordinate may be passed bare


def test_simple_pendulum():
    theta = sp.Function("theta")(t)
    S = LagrangianSystem(m * l ** 2 * theta.diff(t) ** 2 / 2 + m * g * l * sp.cos(theta), [theta], t)
    assert_proportional(lhs(S.equations[0]), theta.diff(t, 2) + g / l * sp.sin(theta), m * l ** 2)
    assert sp.simplify(S.accelerations[theta] + g / l * sp.sin(theta)) == 0


def test_spherical_pendulum_equations_are_report_3_1_and_3_2():
    theta, phi, S = spherical_pendulum()
    eq_theta, eq_phi = (lhs(e) for e in S.equations)
    # (3.1): theta'' = phi'^2 sin(theta) cos(theta) - (g/l) sin(theta), after dividing by m l^2
    report_31 = theta.diff(t, 2) - (phi.diff(t) ** 2 * sp.sin(theta) * sp.cos(theta) - g / l * sp.sin(theta))
    assert_proportional(eq_theta, report_31, m * l ** 2)
    # (3.2) in conserved form: d/dt(phi' sin^2 theta) = 0, after dividing by m l^2
    report_32 = sp.diff(phi.diff(t) * sp.sin(theta) ** 2, t)
    assert_proportional(eq_phi, report_32, m * l ** 2)
    # and the report's intermediate form d/dt(phi' - phi' cos 2 theta) = 0 carries a factor 2
    assert_proportional(eq_phi, sp.diff(phi.diff(t) - phi.diff(t) * sp.cos(2 * theta), t), m * l ** 2 / 2)


def test_spherical_pendulum_mass_matrix_cyclic_and_momentum():
    theta, phi, S = spherical_pendulum()
    assert sp.simplify(S.mass_matrix - sp.diag(m * l ** 2, m * l ** 2 * sp.sin(theta) ** 2)) == sp.zeros(2)
    assert S.cyclic_coordinates == [phi]
    assert sp.simplify(S.conserved_momenta[phi] - m * l ** 2 * sp.sin(theta) ** 2 * phi.diff(t)) == 0
    assert set(S.momenta) == {theta, phi}
    assert sp.simplify(S.energy - (m * l ** 2 * (theta.diff(t) ** 2 + sp.sin(theta) ** 2 * phi.diff(t) ** 2) / 2
                                   - m * g * l * sp.cos(theta))) == 0


def test_double_pendulum_equations_are_report_3_4_and_3_5():
    (m1, m2, l1, l2), (th1, th2), L = double_pendulum_lagrangian()
    S = LagrangianSystem(L, [th1, th2], t)
    d = th1 - th2
    report_34 = (l1 * (m1 + m2) * th1.diff(t, 2) + l2 * m2 * sp.cos(d) * th2.diff(t, 2)
                 + l2 * m2 * sp.sin(d) * th2.diff(t) ** 2 + (m1 + m2) * g * sp.sin(th1))
    report_35 = (l2 * m2 * th2.diff(t, 2) + l1 * m2 * sp.cos(d) * th1.diff(t, 2)
                 - l1 * m2 * sp.sin(d) * th1.diff(t) ** 2 + m2 * g * sp.sin(th2))
    # the engine's d/dt(dL/dq') - dL/dq equals l1 * (3.4) and l2 * (3.5)
    assert_proportional(lhs(S.equations[0]), report_34, l1)
    assert_proportional(lhs(S.equations[1]), report_35, l2)
    expected_M = sp.Matrix([[(m1 + m2) * l1 ** 2, m2 * l1 * l2 * sp.cos(d)],
                            [m2 * l1 * l2 * sp.cos(d), m2 * l2 ** 2]])
    assert sp.simplify(S.mass_matrix - expected_M) == sp.zeros(2)
    assert S.cyclic_coordinates == []
    assert S.parameters == {m1, m2, l1, l2, g}


def test_double_pendulum_accelerations_match_report_elimination():
    # the report's (RS - QU)/(PS - QT), (PU - TR)/(PS - QT) with P..U of section 3.1.2
    (m1, m2, l1, l2), (th1, th2), L = double_pendulum_lagrangian()
    values = {"m1": 1.3, "m2": 0.7, "l1": 1.1, "l2": 0.8, "g": 9.81}
    N = LagrangianSystem(L, [th1, th2], t).to_numeric(values)
    M1, M2, L1, L2, G = (values[s] for s in ("m1", "m2", "l1", "l2", "g"))
    rng = np.random.default_rng(0)
    for f1, h1, f2, h2 in rng.uniform(-3, 3, size=(20, 4)):
        P, Q = L1 * (M1 + M2), L2 * M2 * np.cos(f1 - h1)
        R = -L2 * M2 * np.sin(f1 - h1) * h2 ** 2 - (M1 + M2) * G * np.sin(f1)
        S_, T = L2 * M2, L1 * M2 * np.cos(f1 - h1)
        U = L1 * M2 * np.sin(f1 - h1) * f2 ** 2 - M2 * G * np.sin(h1)
        expected = [(R * S_ - Q * U) / (P * S_ - Q * T), (P * U - T * R) / (P * S_ - Q * T)]
        np.testing.assert_allclose(N.accelerations(0.0, [f1, h1, f2, h2]), expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(N.rhs(0.0, [f1, h1, f2, h2]), [f2, h2, *expected], rtol=1e-12, atol=1e-12)


# --------------------------------------------------------------------------- symmetries
def test_central_force_in_polar_coordinates():
    r, phi = sp.Function("r")(t), sp.Function("phi")(t)
    S = LagrangianSystem(m * (r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2) / 2 + k / r, [r, phi], t)
    assert S.cyclic_coordinates == [phi]
    assert S.conserved_momenta == {phi: m * r ** 2 * phi.diff(t)}  # the angular momentum


def test_free_particle_every_coordinate_cyclic():
    xs = [sp.Function(n)(t) for n in "xyz"]
    S = LagrangianSystem(m * sum(q.diff(t) ** 2 for q in xs) / 2, xs, t)
    assert S.cyclic_coordinates == xs
    assert S.conserved_momenta == {q: m * q.diff(t) for q in xs}


def test_conserved_momenta_leave_out_cyclic_coordinates_acted_on():
    """A cyclic coordinate's momentum is conserved only if no constraint, dissipation or force acts on it."""
    a, Ic, b = sp.symbols("a I_c b", positive=True)
    x, y, phi = (sp.Function(n)(t) for n in ("x", "y", "phi"))
    # the Chaplygin sleigh: a blade at (x, y) heading phi, its centre of mass a ahead of it on the blade
    xc, yc = x + a * sp.cos(phi), y + a * sp.sin(phi)
    L = m * (xc.diff(t) ** 2 + yc.diff(t) ** 2) / 2 + Ic * phi.diff(t) ** 2 / 2
    blade = -sp.sin(phi) * x.diff(t) + sp.cos(phi) * y.diff(t)
    free = LagrangianSystem(L, [x, y, phi], t)
    assert free.cyclic_coordinates == [x, y] and set(free.conserved_momenta) == {x, y}
    sleigh = LagrangianSystem(L, [x, y, phi], t, velocity_constraints=[blade])
    assert sleigh.cyclic_coordinates == [x, y] and sleigh.conserved_momenta == {}
    # the blade's sideways push changes p_x: a run from (v, omega) = (-0.5 m/s, 2 rad/s)
    num = sleigh.to_numeric({m: 2.0, a: 0.3, Ic: 0.05})
    tr = num.simulate([0, 0, 0, -0.5, 0, 2.0], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 51))
    assert np.ptp(num.momenta(tr)[0]) > 0.1
    # a holonomic constraint on x, a drag on y, a force on z: only the untouched w keeps its momentum
    z, w = sp.Function("z")(t), sp.Function("w")(t)
    qs = [x, y, z, w, phi]
    L2 = m * sum(q.diff(t) ** 2 for q in qs) / 2
    S = LagrangianSystem(L2, qs, t, constraints=[x - sp.cos(phi)], dissipation=b * y.diff(t) ** 2 / 2,
                         forces={z: sp.cos(t)})
    assert S.cyclic_coordinates == [x, y, z, w, phi]
    assert S.conserved_momenta == {w: m * w.diff(t)}


def charged_particle(gauge):
    """L = m v^2/2 + q v.A for a uniform field B e_z, in the symmetric or Landau gauge."""
    q, B = sp.symbols("q B", real=True)
    x, y, z = (sp.Function(n)(t) for n in "xyz")
    v = sp.Matrix([x.diff(t), y.diff(t), z.diff(t)])
    A = sp.Matrix([-B * y / 2, B * x / 2, 0]) if gauge == "symmetric" else sp.Matrix([-B * y, 0, 0])
    assert sp.simplify(A[1].diff(x) - A[0].diff(y) - B) == 0  # curl A = B e_z
    return (q, B), (x, y, z), LagrangianSystem(m * v.dot(v) / 2 + q * v.dot(A), [x, y, z], t)


def test_velocity_dependent_potential_cyclic_and_canonical_momentum():
    (q, B), (x, y, z), S = charged_particle("landau")
    assert S.cyclic_coordinates == [x, z]
    # the conserved momentum is the canonical one, m x' - q B y, not the mechanical m x'
    assert sp.expand(S.conserved_momenta[x] - (m * x.diff(t) - q * B * y)) == 0
    # the magnetic force does no work: the energy function is the kinetic energy alone
    assert sp.expand(S.energy - m * (x.diff(t) ** 2 + y.diff(t) ** 2 + z.diff(t) ** 2) / 2) == 0
    (q, B), (x, y, z), S2 = charged_particle("symmetric")
    assert S2.cyclic_coordinates == [z]  # x and y appear in this gauge
    assert S2.mass_matrix == m * sp.eye(3)


def test_cyclotron_motion():
    (q, B), (x, y, z), S = charged_particle("landau")
    N = S.to_numeric({"m": 2.0, "q": 0.5, "B": 3.0})
    omega = 0.5 * 3.0 / 2.0  # cyclotron frequency q B / m
    period = 2 * np.pi / omega
    y0 = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.2])
    traj = N.simulate(y0, (0.0, 5 * period), t_eval=np.linspace(0, 5 * period, 501))
    np.testing.assert_allclose(traj.y[:, -1], y0 + [0, 0, 0.2 * 5 * period, 0, 0, 0], atol=1e-7)
    radius = np.hypot(traj.y[0], traj.y[1] + 1.0 / omega)  # F = q v x B: centre (0, -v/omega)
    assert np.max(np.abs(radius - 1.0 / omega)) < 1e-8
    e = N.energy(traj.y)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8
    px = 2.0 * traj.y[3] - 0.5 * 3.0 * traj.y[1]
    assert np.max(np.abs(px - px[0])) < 1e-9


def test_cyclic_detection_without_simplify_needs_expand_only():
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + (x + y) ** 2 - x ** 2 - 2 * x * y  # = ... + y^2
    assert LagrangianSystem(L, [x, y], t).cyclic_coordinates == [x]


# --------------------------------------------------------------------------- time dependence
def test_time_dependent_lagrangian_has_no_energy_but_simulates():
    x = sp.Function("x")(t)
    w, F0 = sp.symbols("omega F0", positive=True)
    S = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2 + F0 * x * sp.cos(w * t), [x], t)
    assert S.energy is None
    N = S.to_numeric({m: 2.0, k: 8.0, w: 1.0, F0: 0.6})
    for tt in (0.0, 0.7, 2.0):
        np.testing.assert_allclose(N.rhs(tt, [0.1, 0.3]), [0.3, (-8.0 * 0.1 + 0.6 * np.cos(tt)) / 2.0])
    with pytest.raises(ValueError, match="depends explicitly on t"):
        N.energy([0.1, 0.3])
    # driven oscillator from rest: x = F0/(k - m w^2) (cos w t - cos w0 t), w0 = 2
    T = np.linspace(0, 10, 101)
    traj = N.simulate([0.0, 0.0], (0, 10), t_eval=T)
    exact = 0.6 / (8.0 - 2.0) * (np.cos(T) - np.cos(2.0 * T))
    assert np.max(np.abs(traj.y[0] - exact)) < 1e-8


def test_driven_length_pendulum():
    theta = sp.Function("theta")(t)
    length = 1 + sp.sin(t) / 10
    L = m * (length.diff(t) ** 2 + length ** 2 * theta.diff(t) ** 2) / 2 + m * g * length * sp.cos(theta)
    S = LagrangianSystem(L, [theta], t)
    assert S.energy is None and S.cyclic_coordinates == []
    N = S.to_numeric({"m": 1.0, "g": 9.81})
    # theta'' = -(2 l'/l) theta' - (g/l) sin theta
    tt, th, om = 0.4, 0.3, -0.2
    lv, ldot = 1 + np.sin(tt) / 10, np.cos(tt) / 10
    np.testing.assert_allclose(N.rhs(tt, [th, om])[1], -2 * ldot / lv * om - 9.81 / lv * np.sin(th))


# --------------------------------------------------------------------------- numeric system
def test_pendulum_energy_conserved_over_50_periods():
    theta = sp.Function("theta")(t)
    S = LagrangianSystem(m * l ** 2 * theta.diff(t) ** 2 / 2 + m * g * l * sp.cos(theta), [theta], t)
    N = S.to_numeric({"m": 1.0, "l": 1.0, "g": 9.81})
    assert isinstance(N, NumericLagrangianSystem) and N.n == 2 // 2
    period = 2 * np.pi / np.sqrt(9.81) * 1.0  # small-angle period (close enough for "many periods")
    traj = N.simulate([1.0, 0.0], (0.0, 50 * period))  # default tolerances
    e = N.energy(traj.y)
    assert e.shape == traj.t.shape
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


def test_pendulum_period_is_elliptic_integral():
    from scipy.special import ellipk

    theta = sp.Function("theta")(t)
    S = LagrangianSystem(l ** 2 * theta.diff(t) ** 2 / 2 + g * l * sp.cos(theta), [theta], t)
    N = S.to_numeric({"l": 1.0, "g": 9.81})
    theta0 = 2.0
    exact = 4 * np.sqrt(1.0 / 9.81) * ellipk(np.sin(theta0 / 2) ** 2)

    def turning(tt, y):
        return y[1]

    traj = N.simulate([theta0, 0.0], (0.0, 1.2 * exact), events=turning)
    t_turn = traj.info["t_events"][0]
    assert abs(t_turn[-1] - exact) < 1e-8  # second zero of theta' after release (one full period)


def test_spherical_pendulum_conserves_p_phi_and_energy():
    theta, phi, S = spherical_pendulum()
    N = S.to_numeric({"m": 1.0, "l": 1.0, "g": 9.81})
    traj = N.simulate([np.pi / 4, np.pi, 1.0, 1.0], (0.0, 20.0))
    p_phi = S.conserved_momenta[phi].subs({m: 1, l: 1})
    th, ph, thd, phd = traj.y
    p = np.array([float(p_phi.subs({theta.diff(t): a, phi.diff(t): b}).subs({theta: c, phi: d}))
                  for c, d, a, b in zip(th[::10], ph[::10], thd[::10], phd[::10])])
    np.testing.assert_allclose(p, np.sin(th[::10]) ** 2 * phd[::10], rtol=1e-12)
    assert np.max(np.abs(p / p[0] - 1)) < 1e-8
    e = N.energy(traj.y)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


def test_double_pendulum_energy_conserved_while_chaotic():
    (m1, m2, l1, l2), (th1, th2), L = double_pendulum_lagrangian()
    N = LagrangianSystem(L, [th1, th2], t).to_numeric({m1: 1, m2: 1, l1: 1, l2: 1, g: 9.81})
    traj = N.simulate([3 * np.pi / 4, np.pi / 2, 4.4, 4.4], (0.0, 20.0))
    e = N.energy(traj.y)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


def test_energy_of_one_and_many_states():
    theta, phi, S = spherical_pendulum()
    N = S.to_numeric({"m": 2.0, "l": 0.5, "g": 9.81})
    Y = np.random.default_rng(1).uniform(-2, 2, size=(4, 7))
    many = N.energy(Y)
    assert many.shape == (7,)
    one = [N.energy(Y[:, j]) for j in range(7)]
    assert all(isinstance(v, float) for v in one)
    np.testing.assert_allclose(many, one, rtol=1e-14)
    th, ph, thd, phd = Y
    np.testing.assert_allclose(many, 2.0 * 0.25 * (thd ** 2 + np.sin(th) ** 2 * phd ** 2) / 2
                               - 2.0 * 9.81 * 0.5 * np.cos(th), rtol=1e-13)
    with pytest.raises(ValueError, match="shape"):
        N.energy(np.zeros(3))


def test_constant_energy_function_broadcasts():
    x = sp.Function("x")(t)
    N = LagrangianSystem(x.diff(t) ** 2 / 2 + 0 * x, [x], t).to_numeric()
    np.testing.assert_allclose(N.energy(np.vstack([np.zeros(5), np.ones(5)])), 0.5 * np.ones(5))


def test_coordinate_singularity_raises_value_error():
    theta, phi, S = spherical_pendulum()
    N = S.to_numeric({"m": 1.0, "l": 1.0, "g": 9.81})
    with pytest.raises(ValueError, match="singular"):
        N.accelerations(0.0, [0.0, 0.0, 0.0, 1.0])  # theta = 0: M = diag(1, 0)


def test_simulate_checks_y0():
    x, S = spring_mass()
    N = S.to_numeric({"m": 1.0, "k": 1.0})
    with pytest.raises(ValueError, match="y0"):
        N.simulate([0.0, 1.0, 2.0], (0, 1))
    with pytest.raises(ValueError, match="y0"):
        N.simulate([np.nan, 1.0], (0, 1))
    with pytest.raises(ValueError, match="t_span"):
        N.simulate([0.0, 1.0], (0, 0))


# --------------------------------------------------------------------------- parameters
def test_parameters_by_name_by_symbol_and_by_plain_symbol():
    theta, phi, S = spherical_pendulum()
    y = [0.7, 0.1, 0.3, -0.4]
    ref = S.to_numeric({"m": 1.0, "l": 2.0, "g": 9.81}).rhs(0.0, y)
    np.testing.assert_array_equal(S.to_numeric({m: 1.0, l: 2.0, g: 9.81}).rhs(0.0, y), ref)
    # a symbol without the assumptions (positive=True) of the Lagrangian's symbol matches by name
    plain = {sp.Symbol("m"): 1.0, sp.Symbol("l"): 2.0, sp.Symbol("g"): 9.81}
    np.testing.assert_array_equal(S.to_numeric(plain).rhs(0.0, y), ref)
    # numpy and sympy numbers are accepted
    np.testing.assert_allclose(S.to_numeric({m: np.float32(1), l: sp.Integer(2), g: sp.Float(9.81)}).rhs(0.0, y),
                               ref, rtol=1e-7)


def test_missing_parameter_named():
    theta, phi, S = spherical_pendulum()
    with pytest.raises(ValueError, match=r"without values: \['g'\]"):
        S.to_numeric({"m": 1.0, "l": 1.0})
    with pytest.raises(ValueError, match="without values"):
        S.to_numeric()


@pytest.mark.parametrize("value, message", [(np.nan, "finite"), (np.inf, "finite"), (1 + 2j, "real"),
                                            (None, "real number"), ("abc", "real number")])
def test_bad_parameter_value_named(value, message):
    theta, phi, S = spherical_pendulum()
    with pytest.raises(ValueError, match=f"parameter l.*{message}"):
        S.to_numeric({"m": 1.0, "l": value, "g": 9.81})


def test_unknown_and_duplicate_parameters():
    theta, phi, S = spherical_pendulum()
    with pytest.raises(ValueError, match="unknown parameter 'mass'"):
        S.to_numeric({"mass": 1.0, "l": 1.0, "g": 9.81})
    with pytest.raises(ValueError, match="twice"):
        S.to_numeric({"m": 1.0, m: 1.0, "l": 1.0, "g": 9.81})


def test_ambiguous_parameter_name():
    x = sp.Function("x")(t)
    a_pos, a_plain = sp.Symbol("a", positive=True), sp.Symbol("a")
    S = LagrangianSystem(a_pos * x.diff(t) ** 2 / 2 - a_plain * x ** 2 / 2, [x], t)
    with pytest.raises(ValueError, match="ambiguous"):
        S.to_numeric({"a": 1.0})
    N = S.to_numeric({a_pos: 1.0, a_plain: 4.0})
    np.testing.assert_allclose(N.rhs(0, [1.0, 0.0]), [0.0, -4.0])


# --------------------------------------------------------------------------- bad systems
def test_singular_mass_matrix():
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    with pytest.raises(ValueError, match="singular Lagrangian.*rank 1 < 2"):
        LagrangianSystem((x.diff(t) + y.diff(t)) ** 2 / 2 - x ** 2, [x, y], t)
    with pytest.raises(ValueError, match="singular"):
        LagrangianSystem(m * x.diff(t) ** 2 / 2 - y ** 2, [x, y], t)  # y' missing
    with pytest.raises(ValueError, match="singular"):
        LagrangianSystem(x.diff(t) * y - y ** 2 / 2, [x, y], t)  # linear in velocities


@pytest.mark.parametrize("make, name", [
    (lambda x: sp.Symbol("x"), "coordinate x "),
    (lambda x: sp.Function("x")(sp.Symbol("s")), r"x\(s\)"),
    (lambda x: sp.Function("x")(t, sp.Symbol("s")), r"x\(t, s\)"),
    (lambda x: sp.Function("x")(2 * t), r"x\(2\*t\)"),
    (lambda x: x.diff(t), "Derivative"),
])
def test_coordinates_must_be_functions_of_t(make, name):
    x = sp.Function("x")(t)
    with pytest.raises(ValueError, match=f"{name}.*not a function of t"):
        LagrangianSystem(x.diff(t) ** 2 / 2, [make(x)], t)
    with pytest.raises(ValueError, match="not a function of t"):
        euler_lagrange(x.diff(t) ** 2 / 2, [make(x)], t)


def test_other_bad_arguments():
    x = sp.Function("x")(t)
    with pytest.raises(ValueError, match="t must be a sympy Symbol"):
        LagrangianSystem(x.diff(t) ** 2, [x], "t")
    with pytest.raises(ValueError, match="at least one"):
        LagrangianSystem(x.diff(t) ** 2, [], t)
    with pytest.raises(ValueError, match="distinct"):
        LagrangianSystem(x.diff(t) ** 2, [x, x], t)
    with pytest.raises(ValueError, match="sympy expression"):
        LagrangianSystem([1, 2], [x], t)


def test_higher_derivatives_rejected():
    x = sp.Function("x")(t)
    with pytest.raises(ValueError, match="Derivative"):
        LagrangianSystem(x.diff(t) ** 2 / 2 + x * x.diff(t, 2), [x], t)
    with pytest.raises(ValueError, match="Derivative"):
        euler_lagrange(x.diff(t) ** 2 / 2 + x * x.diff(t, 2), [x], t)


def test_undefined_function_rejected():
    x, f = sp.Function("x")(t), sp.Function("f")(t)
    with pytest.raises(ValueError, match=r"f\(t\).*not among the coordinates"):
        LagrangianSystem(x.diff(t) ** 2 / 2 + f * x, [x], t)
    # the bare equations may still carry a prescribed, undefined f(t)
    (eq,) = euler_lagrange(x.diff(t) ** 2 / 2 + f * x, [x], t)
    assert sp.expand(lhs(eq) - (x.diff(t, 2) - f)) == 0


# --------------------------------------------------------------------------- property-based
def _spd(draw_vals, n):
    a = np.array(draw_vals[: n * n]).reshape(n, n)
    return a @ a.T + n * np.eye(n)


@settings(max_examples=8)
@given(n=st.integers(1, 3),
       vals=st.lists(st.floats(-1, 1), min_size=18, max_size=18),
       qs=st.lists(st.floats(-2, 2), min_size=6, max_size=6))
def test_quadratic_lagrangian_accelerations_and_energy(n, vals, qs):
    """L = 1/2 q'^T A q' - 1/2 q^T B q, A SPD: q'' = -A^{-1} B q and the energy is conserved."""
    A = _spd(vals, n)
    Bh = np.array(vals[9: 9 + n * n]).reshape(n, n)
    B = (Bh + Bh.T) / 2
    q = [sp.Function(f"q{i}")(t) for i in range(n)]
    qv, uv = sp.Matrix(q), sp.Matrix([qi.diff(t) for qi in q])
    As, Bs = sp.Matrix(A), sp.Matrix(B)
    L = (uv.T * As * uv)[0] / 2 - (qv.T * Bs * qv)[0] / 2
    S = LagrangianSystem(L, q, t)
    assert np.allclose(np.array(S.mass_matrix, dtype=float), A, rtol=1e-12, atol=1e-12)
    N = S.to_numeric()
    y = np.array(qs[: 2 * n])
    np.testing.assert_allclose(N.accelerations(0.0, y), -np.linalg.solve(A, B @ y[:n]), rtol=1e-9, atol=1e-9)
    traj = N.simulate(y, (0.0, 2.0))
    e = N.energy(traj.y)
    scale = max(abs(e[0]), np.abs(A).max() * np.abs(y).max() ** 2, 1e-3)
    assert np.max(np.abs(e - e[0])) / scale < 1e-8
    assert S.energy is not None and S.cyclic_coordinates == ([q[i] for i in range(n) if not np.any(B[i])])


@settings(max_examples=5)
@given(c=st.floats(0.1, 5), v=st.floats(-3, 3))
def test_free_particle_momentum_conserved(c, v):
    x = sp.Function("x")(t)
    S = LagrangianSystem(m * x.diff(t) ** 2 / 2, [x], t)
    N = S.to_numeric({"m": c})
    traj = N.simulate([0.0, v], (0.0, 2.0), t_eval=[0.0, 1.0, 2.0])
    np.testing.assert_allclose(traj.y[0], [0.0, v, 2 * v], atol=1e-10)
    np.testing.assert_allclose(traj.y[1], v, atol=1e-12)


def test_blow_up_of_a_lagrangian_system_raises_integration_error():
    # x'' = x^3 from x = 1 at rest: t = int_1^inf sqrt(2) dx / sqrt(x^4 - 1) = K(m = 1/2) = 1.854...
    from scipy.special import ellipk

    from mechanics import IntegrationError

    x = sp.Function("x")(t)
    N = LagrangianSystem(x.diff(t) ** 2 / 2 + x ** 4 / 4, [x], t).to_numeric()
    with pytest.raises(IntegrationError, match="step size") as info:
        N.simulate([1.0, 0.0], (0.0, 10.0))
    t_fail = float(str(info.value).split("t = ")[1].split(":")[0])
    assert abs(t_fail - ellipk(0.5)) < 1e-3


def test_rhs_checks_state_shape():
    x, S = spring_mass()
    N = S.to_numeric({"m": 1.0, "k": 4.0})
    np.testing.assert_allclose(N.rhs(0.0, [0.5, 1.0]), [1.0, -2.0])
    for bad in ([0.5], [0.5, 1.0, 2.0], np.zeros((2, 3))):
        with pytest.raises(ValueError, match="shape"):
            N.rhs(0.0, bad)


def test_energy_function_is_defined_also_for_time_dependent_lagrangians():
    t, m, w = sp.symbols("t m w", positive=True)
    x = sp.Function("x")(t)
    driven = LagrangianSystem(m * x.diff(t) ** 2 / 2 - m * w**2 * x**2 / 2 + x * sp.cos(t), [x], t)
    assert driven.energy is None
    expected = m * x.diff(t) ** 2 / 2 + m * w**2 * x**2 / 2 - x * sp.cos(t)
    assert sp.simplify(driven.energy_function - expected) == 0
    free = LagrangianSystem(m * x.diff(t) ** 2 / 2 - m * w**2 * x**2 / 2, [x], t)
    assert free.energy is free.energy_function


# =========================================================== constraints, dissipation, forces
def cartesian_pendulum():
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - m * g * y
    return x, y, LagrangianSystem(L, [x, y], t, constraints=[x ** 2 + y ** 2 - l ** 2])


def pendulum_state(theta, omega, length):
    """Cartesian state (x, y, x', y') of the bob at angle theta from the downward vertical."""
    s, c = np.sin(theta), np.cos(theta)
    return np.array([length * s, -length * c, length * c * omega, length * s * omega])


def test_cartesian_pendulum_equations_and_multiplier_is_rod_tension():
    x, y, S = cartesian_pendulum()
    (lam,) = S.multipliers
    assert lam == sp.Function("lambda_1")(t)
    ex, ey, eg = (lhs(e) for e in S.equations)
    assert sp.expand(ex - (m * x.diff(t, 2) - 2 * lam * x)) == 0
    assert sp.expand(ey - (m * y.diff(t, 2) + m * g - 2 * lam * y)) == 0
    assert sp.expand(eg - (x ** 2 + y ** 2 - l ** 2)) == 0
    assert S.constraint_jacobian == sp.Matrix([[2 * x, 2 * y]])
    # on the circle x = l sin(theta), y = -l cos(theta): the pull of the rod has magnitude
    # -2 lambda l = m (g cos(theta) + l theta'^2), the tension
    th, w = sp.symbols("theta omega")
    on_circle = {x.diff(t): l * sp.cos(th) * w, y.diff(t): l * sp.sin(th) * w}
    lam_expr = S.multiplier_expressions[lam].subs(on_circle).subs({x: l * sp.sin(th), y: -l * sp.cos(th)})
    assert sp.simplify(-2 * lam_expr * l - m * (g * sp.cos(th) + l * w ** 2)) == 0
    assert S.energy is not None and sp.expand(S.energy_rate) == 0


def test_cartesian_pendulum_tension_and_residual_over_a_long_run():
    x, y, S = cartesian_pendulum()
    mv, gv, lv = 2.0, 9.81, 1.5
    N = S.to_numeric({m: mv, g: gv, l: lv})
    y0 = pendulum_state(2.5, 0.4, lv)  # large swing, close to the top
    te = np.linspace(0.0, 2000.0, 20001)  # about 800 periods
    traj = N.simulate(y0, (0.0, 2000.0), t_eval=te)
    res, res_dot = N.constraint_residual(traj)
    assert res.shape == (1, te.size) and np.abs(res).max() < 1e-8 and np.abs(res_dot).max() < 1e-8
    X, Y, U, V = traj.y
    theta = np.arctan2(X, -Y)
    omega = (X * V - Y * U) / lv ** 2
    Q = N.constraint_forces(traj)
    assert Q.shape == (2, te.size)
    tension = mv * (gv * np.cos(theta) + lv * omega ** 2)
    np.testing.assert_allclose(np.hypot(Q[0], Q[1]), np.abs(tension), rtol=0, atol=1e-8)
    # the force points along the rod, towards the pivot where the tension is positive
    np.testing.assert_allclose(Q[0] * Y - Q[1] * X, 0.0, atol=1e-8)
    assert np.all((Q[0] * X + Q[1] * Y)[tension > 1e-6] < 0)
    np.testing.assert_allclose(N.multiplier_values(traj)[0], -tension / (2 * lv), rtol=0, atol=1e-8)
    E = N.energy(traj.y)
    assert np.ptp(E) < 2e-8 * abs(E[0])  # the constraint force does no work (integration drift only)
    # the same motion as the pendulum in its angle (theta'' = -g/l sin theta)
    th = sp.Function("theta")(t)
    P = LagrangianSystem(m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th), [th], t)
    ref = P.to_numeric({m: mv, g: gv, l: lv}).simulate([2.5, 0.4], (0.0, 20.0), t_eval=te[te <= 20])
    np.testing.assert_allclose(theta[te <= 20], ref.y[0], atol=1e-7)


def test_constrained_initial_state_must_lie_on_the_constraint():
    x, y, S = cartesian_pendulum()
    N = S.to_numeric({m: 1.0, g: 9.81, l: 1.0})
    good = pendulum_state(0.5, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"violates the constraints: residual g = \[0\.2"):
        N.simulate(good * [1.1, 1.1, 1, 1], (0, 1))
    bad_velocity = good + [0, 0, 0.3 * np.sin(0.5), -0.3 * np.cos(0.5)]  # radial velocity 0.3
    with pytest.raises(ValueError, match=r"dg/dt = \[0\.6"):
        N.simulate(bad_velocity, (0, 1))
    fixed = N.consistent_state(good * [1.1, 1.1, 1.2, 0.9])
    g_res, gd_res = N.constraint_residual(0.0, fixed)
    assert abs(g_res[0]) < 1e-14 and abs(gd_res[0]) < 1e-14
    N.simulate(fixed, (0.0, 1.0))


def test_moving_constraint_energy_rate_and_bead_on_rotating_rod():
    # a bead on a rod rotating at rate w in the plane (x, y): x sin(wt) - y cos(wt) = 0; along the
    # rod r'' = w^2 r, so r = r0 cosh(w t); the rod does work: dh/dt = -lambda dg/dt != 0
    w = sp.Symbol("w", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    S = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2, [x, y], t,
                         constraints=[sp.Eq(x * sp.sin(w * t), y * sp.cos(w * t))])
    assert S.energy is not None
    N = S.to_numeric({m: 1.0, w: 2.0})
    te = np.linspace(0.0, 2.0, 201)
    traj = N.simulate([0.5, 0.0, 0.0, 1.0], (0.0, 2.0), t_eval=te)  # r0 = 0.5, on the rod at t = 0
    r = np.hypot(traj.y[0], traj.y[1])
    np.testing.assert_allclose(r, 0.5 * np.cosh(2.0 * te), rtol=1e-8)
    E = N.energy(traj.y)
    np.testing.assert_allclose(np.gradient(E, te, edge_order=2)[5:-5], N.energy_rate(traj)[5:-5], rtol=1e-3)
    assert N.energy_rate(traj)[-1] > 1.0


def damped_oscillator(b_value=0.3):
    b = sp.Symbol("b", positive=True)
    x = sp.Function("x")(t)
    S = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t, dissipation=b * x.diff(t) ** 2 / 2)
    return x, b, S


def test_damped_oscillator_equation_exact_solution_and_energy_rate():
    x, b, S = damped_oscillator()
    assert sp.expand(lhs(S.equations[0]) - (m * x.diff(t, 2) + b * x.diff(t) + k * x)) == 0
    assert sp.expand(S.energy_rate + b * x.diff(t) ** 2) == 0  # = -2R
    assert sp.expand(S.energy - (m * x.diff(t) ** 2 / 2 + k * x ** 2 / 2)) == 0
    mv, kv, bv = 1.5, 6.0, 0.9
    N = S.to_numeric({m: mv, k: kv, b: bv})
    te = np.linspace(0.0, 30.0, 601)
    traj = N.simulate([1.0, 0.0], (0.0, 30.0), t_eval=te)
    gamma = bv / (2 * mv)
    wd = np.sqrt(kv / mv - gamma ** 2)
    exact = np.exp(-gamma * te) * (np.cos(wd * te) + gamma / wd * np.sin(wd * te))
    np.testing.assert_allclose(traj.y[0], exact, rtol=0, atol=1e-9)
    np.testing.assert_allclose(N.energy_rate(traj), -bv * traj.y[1] ** 2, rtol=1e-12, atol=1e-14)
    # the energy lost equals the work of friction, int 2R dt
    from scipy.integrate import trapezoid
    lost = N.energy([1.0, 0.0]) - N.energy(traj.y)[-1]
    assert abs(lost - trapezoid(bv * traj.y[1] ** 2, te)) < 1e-3 * lost


def test_driven_oscillator_against_exact_solution():
    F0, W = sp.symbols("F0 Omega", positive=True)
    x = sp.Function("x")(t)
    S = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t, forces={x: F0 * sp.cos(W * t)})
    assert sp.expand(lhs(S.equations[0]) - (m * x.diff(t, 2) + k * x - F0 * sp.cos(W * t))) == 0
    assert S.energy is not None  # L does not depend on t: the energy function is still m x'^2/2 + k x^2/2
    assert sp.expand(S.energy_rate - F0 * sp.cos(W * t) * x.diff(t)) == 0
    assert S.parameters == {m, k, F0, W}
    with pytest.raises(ValueError, match=r"parameters left without values: \['F0'\]"):
        S.to_numeric({m: 1.0, k: 4.0, W: 1.0})
    mv, kv, F, Wv, x0, v0 = 1.0, 4.0, 0.5, 1.3, 0.2, -0.1
    N = S.to_numeric({m: mv, k: kv, F0: F, W: Wv})
    te = np.linspace(0.0, 40.0, 801)
    traj = N.simulate([x0, v0], (0.0, 40.0), t_eval=te)
    w0 = np.sqrt(kv / mv)
    A = F / (mv * (w0 ** 2 - Wv ** 2))
    exact = (x0 - A) * np.cos(w0 * te) + v0 / w0 * np.sin(w0 * te) + A * np.cos(Wv * te)
    np.testing.assert_allclose(traj.y[0], exact, rtol=0, atol=1e-9)
    # forces keyed by the coordinate's name, and a force law that is not Rayleigh (dry friction)
    mu = sp.Symbol("mu", positive=True)
    S2 = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t,
                          forces={"x": -mu * sp.tanh(50 * x.diff(t))})
    assert sp.expand(lhs(S2.equations[0]) - (m * x.diff(t, 2) + k * x + mu * sp.tanh(50 * x.diff(t)))) == 0


def test_bad_constraints_dissipation_and_forces():
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    with pytest.raises(ValueError, match="does not involve the coordinates"):
        LagrangianSystem(L, [x, y], t, constraints=[l - 1])
    with pytest.raises(ValueError, match="depends on the velocities"):
        LagrangianSystem(L, [x, y], t, constraints=[x.diff(t) - y])
    with pytest.raises(ValueError, match="fewer constraints than coordinates"):
        LagrangianSystem(L, [x, y], t, constraints=[x - 1, y - 2])
    z = sp.Function("z")(t)
    with pytest.raises(ValueError, match="not independent"):
        LagrangianSystem(L + z.diff(t) ** 2, [x, y, z], t, constraints=[x - y, 2 * y - 2 * x])
    with pytest.raises(ValueError, match="not among the coordinates"):
        LagrangianSystem(L, [x, y], t, constraints=[x - z])
    b = sp.Symbol("b", positive=True)
    with pytest.raises(ValueError, match="dissipation function .* is negative"):
        LagrangianSystem(L, [x, y], t, dissipation=-b * x.diff(t) ** 2)
    with pytest.raises(ValueError, match="dissipation function .* is negative"):
        LagrangianSystem(L, [x, y], t, dissipation=x.diff(t) * y.diff(t))  # indefinite
    c = sp.Symbol("c")  # sign unknown: checked with the values
    S = LagrangianSystem(L, [x, y], t, dissipation=c * x.diff(t) ** 2 / 2)
    S.to_numeric({m: 1.0, c: 0.5})
    with pytest.raises(ValueError, match=r"negative \(R = -"):
        S.to_numeric({m: 1.0, c: -0.5})
    with pytest.raises(ValueError, match="forces: 'w' is not one of the coordinates"):
        LagrangianSystem(L, [x, y], t, forces={"w": 1})
    with pytest.raises(ValueError, match="forces must be a mapping"):
        LagrangianSystem(L, [x, y], t, forces=[1, 2])
    with pytest.raises(ValueError, match="force on x"):
        LagrangianSystem(L, [x, y], t, forces={x: x.diff(t, 2)})
    with pytest.raises(ValueError, match="baumgarte"):
        LagrangianSystem(L, [x, y], t, constraints=[x - y]).to_numeric({m: 1.0}, baumgarte=-1)


def test_no_multipliers_without_constraints():
    x, b, S = damped_oscillator()
    N = S.to_numeric({m: 1.0, k: 1.0, b: 0.1})
    assert S.multipliers == [] and S.multiplier_expressions == {}
    with pytest.raises(ValueError, match="no constraints"):
        N.multiplier_values(N.simulate([1.0, 0.0], (0, 1)))
    assert N.rhs.canonical is None  # a dissipative flow has no canonical (symplectic) form


# ================================================================ first result without waiting
def test_first_simulate_of_a_new_system_runs_plain_then_compiled(monkeypatch, tmp_path):
    from mechanics import _compiled

    monkeypatch.setenv("MECHANICS_BACKGROUND_COMPILE", "1")
    monkeypatch.setenv("MECHANICS_CACHE_DIR", str(tmp_path))  # an empty cache: nothing compiled yet
    a = sp.Symbol("a", positive=True)
    x = sp.Function("x")(t)
    N = LagrangianSystem(x.diff(t) ** 2 / 2 - a * x ** 4 / 4 - x ** 2 / 7, [x], t).to_numeric({a: 0.3})
    first = N.simulate([1.0, 0.0], (0.0, 5.0))
    assert first.info["compiled"] is False
    N.rhs.wait(600)  # a call never waits for the build; the test does
    second = N.simulate([1.0, 0.0], (0.0, 5.0))
    assert second.info["compiled"] is _compiled.numba_enabled()
    np.testing.assert_allclose(second.y[:, -1], first.y[:, -1], rtol=0, atol=1e-10)
    # with numba disabled: no build, everything on the plain path
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    N2 = LagrangianSystem(x.diff(t) ** 2 / 2 - a * x ** 4 / 4 - x ** 2 / 9, [x], t).to_numeric({a: 0.3})
    for _ in range(2):
        assert N2.simulate([1.0, 0.0], (0.0, 1.0)).info["compiled"] is False
    assert N2.rhs.code.state == "new" and not N2.rhs.building


def test_package_systems_compile_on_first_use_user_systems_in_the_background():
    from mechanics.hamiltonian import HamiltonianSystem
    from mechanics.pendulums import DoublePendulum, double_pendulum_lagrangian

    assert DoublePendulum().rhs.background is False  # built inside the package: compiled from the first call
    user = double_pendulum_lagrangian().to_numeric({"m1": 1, "m2": 1, "l1": 1, "l2": 1, "g": 9.81})
    assert user.rhs.background is True
    q, p = sp.symbols("q p")
    assert HamiltonianSystem(p ** 2 / 2 + q ** 2 / 2, [q], [p]).to_numeric().rhs.background is True


# =========================================================== scale-free regularity, time dependence
@pytest.mark.parametrize("factor", [1.0, 1e-12, 1e12])
def test_regularity_does_not_depend_on_the_units(factor):
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    # an electron in a harmonic trap, in SI units
    e = LagrangianSystem(factor * (9.109e-31 * x.diff(t) ** 2 / 2 - 1e-18 * x ** 2 / 2), [x], t)
    N = e.to_numeric({})
    np.testing.assert_allclose(N.rhs(0.0, [1e-10, 0.0]), [0.0, -1e-18 / 9.109e-31 * 1e-10], rtol=1e-12)
    # coordinates in very different units (a mass in kg next to a moment of inertia) are regular
    LagrangianSystem(factor * (9.109e-31 * x.diff(t) ** 2 + 1e3 * y.diff(t) ** 2) / 2, [x, y], t)
    # and a singular mass matrix is singular at every scale
    with pytest.raises(ValueError, match="singular Lagrangian.*rank 1 < 2"):
        LagrangianSystem(factor * 1e-30 * (x.diff(t) + y.diff(t)) ** 2 / 2 - x ** 2, [x, y], t)
    with pytest.raises(ValueError, match="rank 0 < 1"):
        LagrangianSystem(factor * x.diff(t) * x, [x], t)  # an all-zero mass matrix


def test_bead_on_uniformly_rotating_rod_in_cartesian_form_has_a_jacobi_integral():
    w = sp.Symbol("w", positive=True)
    r = sp.Function("r")(t)
    X, Y = r * sp.cos(w * t), r * sp.sin(w * t)
    S = LagrangianSystem(m * (X.diff(t) ** 2 + Y.diff(t) ** 2) / 2, [r], t)
    assert t in S.L.free_symbols and not S.explicit_time_dependence
    assert sp.expand(S.energy - m * (r.diff(t) ** 2 - w ** 2 * r ** 2) / 2) == 0
    plain = S.energy.xreplace({r.diff(t): sp.Symbol("v")}).xreplace({r: sp.Symbol("q")})
    assert t not in plain.free_symbols and S.energy_rate == 0
    # r'' = w^2 r: r = r0 cosh(w t) + v0/w sinh(w t); the Jacobi integral is conserved
    N = S.to_numeric({m: 0.3, w: 2.0})
    te = np.linspace(0.0, 1.5, 31)
    tr = N.simulate([0.4, 0.1], (0.0, 1.5), t_eval=te, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(tr.y[0], 0.4 * np.cosh(2 * te) + 0.05 * np.sinh(2 * te), rtol=1e-8)
    h = N.energy(tr.y)
    np.testing.assert_allclose(h, 0.15 * (0.1 ** 2 - 4 * 0.4 ** 2), rtol=1e-8)
    # a real drive is still explicit
    driven = LagrangianSystem(S.L + r * sp.cos(w * t), [r], t)
    assert driven.explicit_time_dependence and driven.energy is None


def test_cyclic_coordinate_hidden_in_an_identity_and_time_in_a_constant():
    x, phi = sp.Function("x")(t), sp.Function("phi")(t)
    L = (x.diff(t) ** 2 + phi.diff(t) ** 2) / 2 * (sp.sin(phi) ** 2 + sp.cos(phi) ** 2) - k * x ** 2 / 2
    S = LagrangianSystem(L, [x, phi], t)
    assert S.cyclic_coordinates == [phi]
    # a term that depends on t only changes nothing in the equations, but it is explicit dependence
    T = LagrangianSystem(x.diff(t) ** 2 / 2 - k * x ** 2 / 2 + sp.sin(t) ** 2 + sp.cos(t) ** 2, [x], t)
    assert not T.explicit_time_dependence and T.energy is not None
    U = LagrangianSystem(x.diff(t) ** 2 / 2 - k * x ** 2 / 2 + 1e-12 * t * x, [x], t)
    assert U.explicit_time_dependence and U.energy is None
