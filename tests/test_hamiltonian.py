"""Tests of the Legendre transform, Hamilton's equations and Poisson brackets (mechanics.hamiltonian).

Hamiltonians are compared with hand-derived ones (heavy symmetric top, charged particle in a
magnetic field), Hamilton's equations are integrated and compared with the Lagrangian motion, and
the symplectic integrator is checked to keep phase-space area.
"""

import numpy as np
import pytest
import sympy as sp

from mechanics import LagrangianSystem
from mechanics.hamiltonian import HamiltonianSystem, poisson_bracket

t = sp.Symbol("t")
m, g, l = sp.symbols("m g l", positive=True)


def zero(expr):
    return sp.simplify(expr) == 0


def pendulum():
    th = sp.Function("theta")(t)
    return th, LagrangianSystem(m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th), [th], t)


def test_pendulum_hamiltonian_and_equations():
    th, S = pendulum()
    Hs = S.hamiltonian()
    (theta,), (p,) = Hs.coordinates, Hs.momenta
    assert str(theta) == "theta" and str(p) == "p_theta"
    assert zero(Hs.H - (p ** 2 / (2 * m * l ** 2) - m * g * l * sp.cos(theta)))
    qdot, pdot = Hs.equations
    assert qdot.lhs == sp.Function("theta")(t).diff(t) and zero(qdot.rhs - sp.Function("p_theta")(t) / (m * l ** 2))
    assert zero(pdot.rhs + m * g * l * sp.sin(sp.Function("theta")(t)))
    assert Hs.cyclic_coordinates == [] and Hs.parameters == {m, g, l}


def test_heavy_symmetric_top_hamiltonian_is_the_hand_derived_one():
    I1, I3 = sp.symbols("I1 I3", positive=True)
    th, ph, ps = (sp.Function(n)(t) for n in ("theta", "phi", "psi"))
    L = (I1 / 2 * (th.diff(t) ** 2 + ph.diff(t) ** 2 * sp.sin(th) ** 2)
         + I3 / 2 * (ps.diff(t) + ph.diff(t) * sp.cos(th)) ** 2 - m * g * l * sp.cos(th))
    Hs = LagrangianSystem(L, [th, ph, ps], t).hamiltonian()
    theta, phi, psi = Hs.coordinates
    p_th, p_ph, p_ps = Hs.momenta
    expected = (p_th ** 2 / (2 * I1) + (p_ph - p_ps * sp.cos(theta)) ** 2 / (2 * I1 * sp.sin(theta) ** 2)
                + p_ps ** 2 / (2 * I3) + m * g * l * sp.cos(theta))
    assert zero(Hs.H - expected)
    assert Hs.cyclic_coordinates == [phi, psi] and Hs.conserved_momenta == [p_ph, p_ps]
    # p_phi and p_psi are conserved: their brackets with H vanish; H itself too
    assert zero(Hs.bracket(p_ph)) and zero(Hs.bracket(p_ps)) and Hs.bracket(Hs.H) == 0
    # a simulated motion keeps H, p_phi, p_psi
    N = Hs.to_numeric({I1: 1.0, I3: 0.5, m: 1.0, g: 9.81, l: 0.3})
    y0 = np.array([0.6, 0.0, 0.0, 0.0, 2.0, 5.0])
    traj = N.simulate(y0, (0.0, 20.0), t_eval=np.linspace(0.0, 20.0, 401))
    assert np.abs(N.energy(traj.y) - N.energy(y0)).max() < 1e-8 * N.energy(y0)
    np.testing.assert_allclose(traj.y[4:], np.broadcast_to(y0[4:, None], traj.y[4:].shape), rtol=0, atol=1e-10)


def test_charged_particle_in_a_magnetic_field_hamiltonian():
    # L = m v^2 / 2 + e v . A - e phi with A = B/2 (-y, x, 0) (uniform B along z) and phi = E0 z
    e, B, E0 = sp.symbols("e B E0", positive=True)
    x, y, z = (sp.Function(n)(t) for n in "xyz")
    A = sp.Matrix([-B * y / 2, B * x / 2, 0])
    v = sp.Matrix([x.diff(t), y.diff(t), z.diff(t)])
    L = m * v.dot(v) / 2 + e * v.dot(A) - e * E0 * z
    Hs = LagrangianSystem(L, [x, y, z], t).hamiltonian()
    X, Y, Z = Hs.coordinates
    px, py, pz = Hs.momenta
    expected = ((px + e * B * Y / 2) ** 2 + (py - e * B * X / 2) ** 2 + pz ** 2) / (2 * m) + e * E0 * Z
    assert sp.expand(Hs.H - expected) == 0
    assert Hs.cyclic_coordinates == []  # the symmetric gauge hides the translation symmetry
    # canonical momentum is not m v: p_x = m x' - e B y / 2; the motion is a circle at the cyclotron rate
    N = Hs.to_numeric({m: 2.0, e: 1.0, B: 3.0, E0: 0.0})
    wc = 1.0 * 3.0 / 2.0
    te = np.linspace(0.0, 10.0, 201)
    # start at the origin with velocity (1, 0, 0): p = m v + e A = (2, 0, 0)
    traj = N.simulate([0.0, 0.0, 0.0, 2.0, 0.0, 0.0], (0.0, 10.0), t_eval=te)
    r = 1.0 / wc
    np.testing.assert_allclose(traj.y[0], r * np.sin(wc * te), atol=1e-9)
    np.testing.assert_allclose(traj.y[1], -r * (1 - np.cos(wc * te)), atol=1e-9)


def test_hamilton_equations_reproduce_the_lagrangian_motion():
    from mechanics.pendulums import double_pendulum_lagrangian

    S = double_pendulum_lagrangian()
    values = {"m1": 1.0, "m2": 1.5, "l1": 1.0, "l2": 0.7, "g": 9.81}
    Hs = S.hamiltonian()
    NL, NH = S.to_numeric(values), Hs.to_numeric(values)
    y0 = np.array([1.0, -0.5, 0.3, 0.8])
    p0 = np.array([float(S.momenta[q].subs(dict(zip(S.velocities, y0[2:]))).subs(dict(zip(S.coordinates, y0[:2])))
                         .subs({sp.Symbol(k, positive=True): v for k, v in values.items()}))
                   for q in S.coordinates])
    te = np.linspace(0.0, 5.0, 51)
    a = NL.simulate(y0, (0.0, 5.0), t_eval=te)
    b = NH.simulate(np.concatenate([y0[:2], p0]), (0.0, 5.0), t_eval=te)
    np.testing.assert_allclose(b.y[:2], a.y[:2], atol=1e-8)
    np.testing.assert_allclose(NH.energy(b.y), NL.energy(a.y), atol=1e-8)


def test_gauss_legendre_is_symplectic_in_q_p():
    # the Jacobian of the Gauss-Legendre step map in (q, p) has determinant 1 (areas are kept),
    # even with a coarse step, after 100 steps; the energy error stays bounded over ~300 periods
    th, S = pendulum()
    N = S.hamiltonian().to_numeric({m: 1.0, g: 1.0, l: 1.0})

    def flow(z):
        return N.simulate(z, (0.0, 20.0), method="gauss-legendre", step=0.2).y[:, -1]

    z0, h = np.array([1.0, 0.3]), 1e-5
    J = np.column_stack([(flow(z0 + h * e) - flow(z0 - h * e)) / (2 * h) for e in np.eye(2)])
    assert abs(np.linalg.det(J) - 1) < 1e-6
    traj = N.simulate([2.0, 0.0], (0.0, 2000.0), method="gauss-legendre", step=0.05)
    E = N.energy(traj.y)
    assert np.abs(E - E[0]).max() < 1e-8  # bounded, no drift


def test_poisson_brackets():
    q, p = sp.symbols("q p")
    assert poisson_bracket(q, p, [q], [p]) == 1 and poisson_bracket(p, q, [q], [p]) == -1
    xs = sp.symbols("x y z")
    ps = sp.symbols("p_x p_y p_z")
    (x, y, z), (px, py, pz) = xs, ps
    Lx, Ly, Lz = y * pz - z * py, z * px - x * pz, x * py - y * px
    assert poisson_bracket(Lx, Ly, xs, ps) == sp.expand(Lz)
    assert poisson_bracket(Ly, Lz, xs, ps) == sp.expand(Lx)
    assert poisson_bracket(Lz, Lx, xs, ps) == sp.expand(Ly)
    # L^2 commutes with every component; a central H conserves L
    L2 = Lx ** 2 + Ly ** 2 + Lz ** 2
    assert poisson_bracket(L2, Lz, xs, ps) == 0
    H = (px ** 2 + py ** 2 + pz ** 2) / 2 - 1 / sp.sqrt(x ** 2 + y ** 2 + z ** 2)
    assert zero(poisson_bracket(Lz, H, xs, ps))
    for i in range(3):
        for j in range(3):
            assert poisson_bracket(xs[i], ps[j], xs, ps) == (1 if i == j else 0)


def test_direct_hamiltonian_system_and_bad_input():
    q, p, w = sp.symbols("q p omega", positive=True)
    Hs = HamiltonianSystem(p ** 2 / 2 + w ** 2 * q ** 2 / 2, [q], [p])
    assert Hs.t == sp.Symbol("t") and Hs.parameters == {w}
    N = Hs.to_numeric({"omega": 2.0})
    np.testing.assert_allclose(N.rhs(0.0, [1.0, 0.5]), [0.5, -4.0])
    te = np.linspace(0, 3, 31)
    traj = N.simulate([1.0, 0.0], (0.0, 3.0), t_eval=te)
    np.testing.assert_allclose(traj.y[0], np.cos(2 * te), atol=1e-9)
    with pytest.raises(ValueError, match="parameters left without values"):
        Hs.to_numeric()
    with pytest.raises(ValueError, match="pair up"):
        HamiltonianSystem(p ** 2, [q], [p, w])
    with pytest.raises(ValueError, match="Symbols"):
        HamiltonianSystem(p ** 2, [sp.Function("q")(t)], [p])
    with pytest.raises(ValueError, match="both a coordinate and a momentum"):
        poisson_bracket(q, p, [q], [q])
    with pytest.raises(ValueError, match="shape"):
        N.simulate([1.0], (0, 1))
    x = sp.Function("x")(t)
    damped = LagrangianSystem(x.diff(t) ** 2 / 2 - x ** 2 / 2, [x], t, dissipation=x.diff(t) ** 2 / 2)
    with pytest.raises(ValueError, match="Lagrangian alone"):
        damped.hamiltonian()
    # a Lagrangian with a singular mass matrix is rejected already (no Legendre transform exists)
    y = sp.Function("y")(t)
    with pytest.raises(ValueError, match="singular"):
        LagrangianSystem((x.diff(t) + y.diff(t)) ** 2 / 2 - x ** 2, [x, y], t).hamiltonian()


def test_pendulum_period_from_the_energy_integral_and_polygon_area():
    from mechanics.hamiltonian import pendulum_period, polygon_area

    assert abs(pendulum_period(1e-8, g=9.81, l=2.0) - 2 * np.pi * np.sqrt(2.0 / 9.81)) < 1e-12
    # against the simulated half period: theta' changes sign where theta is largest
    th, S = pendulum()
    N = S.hamiltonian().to_numeric({m: 1.0, g: 9.81, l: 1.0})
    for a in (0.5, 2.0, 3.0):
        def turn(t_, y):
            return y[1]
        turn.direction = 1  # p goes from negative to positive at theta = -a
        traj = N.simulate([a, 0.0], (0.0, 30.0), events=turn)
        np.testing.assert_allclose(traj.info["t_events"][0][0], pendulum_period(a) / 2, rtol=1e-9)
    assert pendulum_period(3.14159) > 6 * pendulum_period(0.0)
    with pytest.raises(ValueError, match="amplitude"):
        pendulum_period(np.pi)
    s = np.linspace(0, 2 * np.pi, 2001)[:-1]
    assert abs(polygon_area(2 * np.cos(s), 0.5 * np.sin(s)) - np.pi) < 1e-5
    assert polygon_area([0, 1, 1, 0], [0, 0, 1, 1]) == 1.0 and polygon_area([0, 0, 1, 1], [0, 1, 1, 0]) == -1.0
    with pytest.raises(ValueError, match="same length"):
        polygon_area([0, 1], [0, 1])
