"""Trajectories that know their coordinates, and expressions evaluated along them.

``Trajectory[key]``, ``Trajectory.q``/``qdot``, :meth:`NumericLagrangianSystem.evaluate`,
:meth:`NumericLagrangianSystem.momenta`, ``energy`` of a Trajectory, and
:meth:`NumericHamiltonianSystem.evaluate`; the physics checks use closed forms (the pendulum's
equation of motion, the rod tension, conserved momenta).
"""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from mechanics import LagrangianSystem, Trajectory, simulate
from mechanics.hamiltonian import HamiltonianSystem, NumericHamiltonianSystem
from mechanics.integrate import UnknownStateError
from mechanics.lagrangian import NumericLagrangianSystem
from mechanics.pendulums import DoublePendulum, SphericalPendulum, spherical_pendulum_lagrangian
from mechanics.tops import HeavySymmetricTop, heavy_top_lagrangian

T = sp.Symbol("t", positive=True)
M, LEN, G = sp.symbols("m l g", positive=True)
THETA = sp.Function("theta")(T)
VALUES = {M: 2.0, LEN: 0.5, G: 9.81}


@pytest.fixture(scope="module")
def pendulum():
    """The plane pendulum ``L = m l^2 theta'^2/2 + m g l cos(theta)``, its numeric form and a run."""
    system = LagrangianSystem(M * LEN**2 * THETA.diff(T)**2 / 2 + M * G * LEN * sp.cos(THETA), [THETA], T)
    num = NumericLagrangianSystem(system, VALUES)
    tr = num.simulate([1.0, 0.3], (0.0, 3.0), t_eval=np.linspace(0.0, 3.0, 61))
    return system, num, tr


# -- the Trajectory class -------------------------------------------------------------------------

def test_named_rows_and_blocks():
    y = np.arange(12.0).reshape(4, 3)
    tr = Trajectory(t=[0.0, 1.0, 2.0], y=y, coordinates=("a", "b"))
    assert tr.names == ("a", "b", "a_dot", "b_dot")
    np.testing.assert_array_equal(tr["b"], y[1])
    np.testing.assert_array_equal(tr["a_dot"], y[2])
    assert tr.q.shape == tr.qdot.shape == (2, 3)
    np.testing.assert_array_equal(tr.qdot, y[2:])
    assert "b_dot" in tr and "c" not in tr
    np.testing.assert_array_equal(np.asarray(tr), y)
    # the existing uses are unchanged
    assert len(tr) == 3 and tr.n_state == 4 and tr.info == {} and tr.method == ""
    assert repr(tr) == "Trajectory(n_state=4, samples=3, t=[0, 2], method='')"


def test_unnamed_trajectory_still_works_and_says_it_has_no_names():
    tr = Trajectory(t=[0.0, 1.0], y=[[1.0, 2.0]])
    assert tr.names is None and tr.coordinates is None and tr.symbols is None
    with pytest.raises(KeyError, match="no state names"):
        tr["x"]
    with pytest.raises(ValueError, match="Lagrangian-type"):
        tr.q


def test_unknown_name_is_a_key_error_and_a_value_error_listing_the_names():
    tr = Trajectory(t=[0.0], y=[[1.0], [2.0]], coordinates=["x"])
    for exc in (KeyError, ValueError, UnknownStateError):
        with pytest.raises(exc, match="known names: x, x_dot"):
            tr["theta"]
    with pytest.raises(KeyError):
        tr[[1, 2]]  # unhashable: still the clear error
    assert str(UnknownStateError("plain message")) == "plain message"


def test_q_and_qdot_do_not_apply_to_other_states():
    tr = Trajectory(t=[0.0], y=[[1.0], [2.0], [3.0]], names=("w1", "w2", "w3"))
    np.testing.assert_array_equal(tr["w2"], [2.0])
    with pytest.raises(ValueError, match=r"qdot applies to Lagrangian-type states.*w1, w2, w3"):
        tr.qdot


@pytest.mark.parametrize("kwargs, match", [
    (dict(names=("a",)), "one entry per state row"),
    (dict(names=("a", "a")), "distinct"),
    (dict(names="ab"), "not the string"),
    (dict(coordinates=("a", "b")), "coordinates name 2"),
    (dict(coordinates=("a",), names=("b", "a")), "must begin with the coordinates"),
    (dict(symbols=(1,)), "one entry per state row"),
    (dict(coordinates=(1,)), "non-empty names"),
])
def test_bad_names_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Trajectory(t=[0.0], y=[[1.0], [2.0]], **kwargs)


def test_trajectory_stays_frozen_and_named_returns_a_copy():
    tr = Trajectory(t=[0.0, 1.0], y=[[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.names = ("x", "x_dot")
    named = tr.named(coordinates=("x",))
    assert tr.names is None and named.names == ("x", "x_dot")
    assert named.y is tr.y and named.t is tr.t


# -- trajectories of a Lagrangian system ---------------------------------------------------------

def test_simulate_names_rows_by_coordinate_and_symbol(pendulum):
    system, num, tr = pendulum
    assert tr.names == ("theta", "theta_dot") and tr.coordinates == ("theta",)
    np.testing.assert_array_equal(tr[THETA], tr.y[0])
    np.testing.assert_array_equal(tr[THETA.diff(T)], tr.y[1])
    np.testing.assert_array_equal(tr["theta_dot"], tr.qdot[0])
    # the same coordinate written with a time symbol of other assumptions
    other = sp.Function("theta")(sp.Symbol("t"))
    np.testing.assert_array_equal(tr[other.diff(sp.Symbol("t"))], tr.y[1])
    # a bare simulate of the system's rhs is named too
    bare = simulate(num.rhs, [1.0, 0.3], (0.0, 3.0), t_eval=tr.t)
    assert bare.names == tr.names and bare.symbols == tr.symbols


def test_constrained_simulation_keeps_names():
    t = sp.Symbol("t")
    x, z = sp.Function("x")(t), sp.Function("z")(t)
    m, l, g = sp.symbols("m l g", positive=True)
    system = LagrangianSystem(m * (x.diff(t)**2 + z.diff(t)**2) / 2 - m * g * z, [x, z], t,
                              constraints=[x**2 + z**2 - l**2])
    num = NumericLagrangianSystem(system, {m: 1.5, l: 0.8, g: 9.81})
    y0 = num.consistent_state([0.8 * np.sin(0.6), -0.8 * np.cos(0.6), 0.0, 0.0])
    tr = num.simulate(y0, (0.0, 1.5), t_eval=np.linspace(0.0, 1.5, 31))
    assert tr.names == ("x", "z", "x_dot", "z_dot") and tr.info["projected"]
    # the rod tension from the multiplier: lambda = -(m/(2 l^2)) (l^2 theta'^2 + g l cos theta)
    # (G = 2 (x, z), m r'' = (0, -m g) + 2 lambda r); theta' from the speed and cos(theta) = -z/l
    lam = num.evaluate(system.multipliers[0], tr)
    speed2 = tr["x_dot"]**2 + tr["z_dot"]**2
    tension = 1.5 * (speed2 / 0.8 + 9.81 * (-tr["z"] / 0.8))
    np.testing.assert_allclose(-2 * 0.8 * lam, tension, rtol=1e-8)
    # accelerations: m x'' = 2 lambda x
    np.testing.assert_allclose(num.evaluate(m * x.diff(t, 2), tr), 2 * lam * tr["x"], rtol=1e-8, atol=1e-10)


# -- evaluate ---------------------------------------------------------------------------------------

def test_evaluate_momentum_force_height(pendulum):
    system, num, tr = pendulum
    p = num.evaluate(system.momenta[THETA], tr)
    np.testing.assert_allclose(p, 2.0 * 0.25 * tr["theta_dot"], rtol=1e-14)
    height = num.evaluate(-LEN * sp.cos(THETA), tr)
    np.testing.assert_allclose(height, -0.5 * np.cos(tr["theta"]), rtol=1e-14)
    assert num.evaluate(M * G, tr).shape == (61,)          # a constant, broadcast
    np.testing.assert_allclose(num.evaluate(M * G, tr), 2.0 * 9.81)
    np.testing.assert_allclose(num.evaluate(sp.cos(T), tr), np.cos(tr.t))
    np.testing.assert_allclose(num.momenta(tr), p[None], rtol=1e-14)


def test_evaluate_accelerations_satisfy_the_equation_of_motion(pendulum):
    system, num, tr = pendulum
    # m l^2 theta'' + m g l sin(theta) = 0 (closed form, not the engine's equations)
    residual = num.evaluate(M * LEN**2 * THETA.diff(T, 2) + M * G * LEN * sp.sin(THETA), tr)
    assert np.max(np.abs(residual)) < 1e-12
    np.testing.assert_allclose(num.evaluate(THETA.diff(T, 2), tr), -9.81 / 0.5 * np.sin(tr["theta"]),
                               rtol=1e-12, atol=1e-12)


def test_evaluate_shapes_of_one_state_lists_matrices_dicts(pendulum):
    system, num, tr = pendulum
    assert isinstance(num.evaluate(THETA, 0.0, [0.25, 1.0]), float)
    assert num.evaluate(THETA.diff(T), 0.0, [0.25, 1.0]) == 1.0
    Y = np.array([[0.1, 0.2, 0.3], [1.0, 2.0, 3.0]])
    np.testing.assert_allclose(num.evaluate(THETA * 2, 0.0, Y), [0.2, 0.4, 0.6])
    assert num.evaluate([THETA, THETA.diff(T), M], tr).shape == (3, 61)
    assert num.evaluate(sp.Matrix([[THETA, M], [G, LEN]]), tr).shape == (2, 2, 61)
    np.testing.assert_allclose(num.evaluate(sp.Matrix([[THETA, M], [G, LEN]]), 0.0, [0.25, 1.0]),
                               [[0.25, 2.0], [9.81, 0.5]])
    d = num.evaluate({"p": system.momenta[THETA], "E": system.energy}, tr)
    np.testing.assert_allclose(d["E"], num.energy(tr), rtol=1e-14)
    assert set(d) == {"p", "E"}


def test_evaluate_matches_parameters_and_time_by_name(pendulum):
    system, num, tr = pendulum
    m_plain, t_plain = sp.Symbol("m"), sp.Symbol("t")
    np.testing.assert_allclose(num.evaluate(m_plain * t_plain, tr), 2.0 * tr.t)


def test_evaluate_compiles_each_expression_once(pendulum):
    from mechanics.lagrangian import _EVALUATORS
    system, num, tr = pendulum
    expr = M * sp.sin(THETA) ** 3
    num.evaluate(expr, tr)
    size = len(_EVALUATORS[system])
    other = NumericLagrangianSystem(system, {M: 1.0, LEN: 1.0, G: 1.0})   # another parameter set
    np.testing.assert_allclose(other.evaluate(expr, tr), np.sin(tr["theta"]) ** 3)
    assert len(_EVALUATORS[system]) == size


@pytest.mark.parametrize("expr, match", [
    (sp.Symbol("k") * THETA, r"symbols \['k'\], which are not parameters"),
    (sp.Function("phi")(T), r"phi\(t\), which are not among the coordinates"),
    (sp.Function("phi")(T).diff(T), r"Derivative\(phi\(t\), t\)"),
    (THETA.diff(T, 3), "third and higher time derivatives"),
    (sp.Eq(THETA, 1), "must be a sympy expression"),
    ("not an expression [", "must be a sympy expression"),
    ([THETA, [THETA, M]], "rectangular"),
])
def test_evaluate_bad_expressions(pendulum, expr, match):
    system, num, tr = pendulum
    with pytest.raises(ValueError, match=match):
        num.evaluate(expr, tr)


def test_evaluate_refuses_a_trajectory_of_another_system(pendulum):
    system, num, tr = pendulum
    dp = DoublePendulum()
    sph = SphericalPendulum()
    tr_dp = dp.simulate([0.1, 0.2, 0.0, 0.0], (0.0, 0.5))
    tr_sph = sph.simulate([0.5, 0.0, 0.0, 1.0], (0.0, 0.5))
    with pytest.raises(ValueError, match="has states of 4 rows.*has 2"):
        num.evaluate(THETA, tr_dp)
    # same size, other coordinates
    with pytest.raises(ValueError, match=r"another system: its state is \(theta1, theta2"):
        sph.numeric.evaluate(spherical_pendulum_lagrangian().coordinates[0], tr_dp)
    with pytest.raises(ValueError, match="another system"):
        dp.numeric.energy(tr_sph)
    with pytest.raises(ValueError, match="another system"):
        dp.energy(tr_sph)
    # a Hamiltonian trajectory (q, p) of one degree of freedom
    osc = NumericHamiltonianSystem(HamiltonianSystem(sp.Symbol("p")**2 / 2, [sp.Symbol("q")], [sp.Symbol("p")]), {})
    with pytest.raises(ValueError, match=r"its state is \(q, p\)"):
        num.evaluate(THETA, osc.simulate([0.0, 1.0], (0.0, 1.0)))
    with pytest.raises(ValueError, match="pass a Trajectory"):
        num.evaluate(THETA, tr.y)
    with pytest.raises(ValueError, match="shape"):
        num.evaluate(THETA, 0.0, [1.0, 2.0, 3.0])
    # an unnamed trajectory of the right size is accepted
    np.testing.assert_allclose(num.evaluate(THETA, Trajectory(t=tr.t, y=tr.y)), tr["theta"])


# -- energy and momenta on Trajectories ------------------------------------------------------------

def test_energy_of_state_states_and_trajectory_agree_and_is_conserved(pendulum):
    system, num, tr = pendulum
    E = num.energy(tr)
    np.testing.assert_allclose(E, num.energy(tr.y), rtol=0)
    assert isinstance(num.energy(tr.y[:, 0]), float)
    # h = m l^2 theta'^2 / 2 - m g l cos(theta), by hand
    assert num.energy([1.0, 0.3]) == pytest.approx(0.25 * 0.09 - 2.0 * 9.81 * 0.5 * np.cos(1.0), rel=1e-14)
    assert np.max(np.abs(E - E[0])) < 1e-9 * abs(E[0])


def test_heavy_top_momenta_along_a_run_are_the_conserved_momenta():
    top = HeavySymmetricTop(I1=2.3e-3, I3=1.25e-4 * 8, M=0.1, l=0.15)
    tr = top.simulate([0.6, 0.0, 0.0, 0.0, 3.0, 150.0], (0.0, 1.0), t_eval=np.linspace(0.0, 1.0, 101))
    system, s = heavy_top_lagrangian("euler")
    p = top.numeric.momenta(tr)                                # (p_theta, p_phi, p_psi)
    p_phi, p_psi = top.conserved_momenta(tr)
    np.testing.assert_allclose(p[1], p_phi, rtol=1e-12)
    np.testing.assert_allclose(p[2], p_psi, rtol=1e-12)
    np.testing.assert_allclose(p[0], top.I1 * tr["theta_dot"], rtol=1e-12)
    assert np.ptp(p[1]) < 1e-8 * abs(p[1][0]) and np.ptp(p[2]) < 1e-8 * abs(p[2][0])
    np.testing.assert_allclose(top.numeric.evaluate(system.momenta[s["psi"]], tr), p_psi, rtol=1e-12)
    with pytest.raises(ValueError, match="another system"):
        top.energy(SphericalPendulum().simulate_chart([0.5, 0.0, 0.0, 1.0], (0.0, 0.1)))
    with pytest.raises(ValueError, match="another system"):
        top.conserved_momenta(Trajectory(t=[0.0], y=np.zeros((6, 1)), coordinates=list("abc")))


# -- Hamiltonian systems -----------------------------------------------------------------------------

def test_hamiltonian_trajectory_names_energy_and_evaluate():
    q, p, k, m = sp.symbols("q p k m", positive=True)
    osc = NumericHamiltonianSystem(HamiltonianSystem(p**2 / (2 * m) + k * q**2 / 2, [q], [p]), {k: 4.0, m: 1.0})
    tr = osc.simulate([1.0, 0.0], (0.0, np.pi), t_eval=np.linspace(0.0, np.pi, 41))
    assert tr.names == ("q", "p") and tr.coordinates is None
    np.testing.assert_array_equal(tr[q], tr["q"])
    np.testing.assert_allclose(tr["q"], np.cos(2 * tr.t), atol=1e-8)       # omega = sqrt(k/m) = 2
    np.testing.assert_allclose(osc.energy(tr), 2.0, rtol=1e-9)
    np.testing.assert_allclose(osc.evaluate(-k * q, tr), -4.0 * tr["q"], rtol=1e-14)   # the force
    assert osc.evaluate([q, p, k], tr).shape == (3, 41)
    assert isinstance(osc.evaluate(p / m, 0.0, [0.0, 3.0]), float)
    with pytest.raises(ValueError, match=r"symbols \['c'\]"):
        osc.evaluate(sp.Symbol("c") * q, tr)
    with pytest.raises(ValueError, match="no functions of t"):
        osc.evaluate(sp.Function("x")(sp.Symbol("t")), tr)
    two = NumericHamiltonianSystem(HamiltonianSystem(p**2 / 2 + q**2, [p], [q]), {})  # other names
    with pytest.raises(ValueError, match="another system"):
        two.energy(tr)
    with pytest.raises(ValueError, match="shape"):
        osc.evaluate(q, 0.0, [1.0, 2.0, 3.0])
