"""One system protocol, checked over every system class of the package.

Every class with a ``simulate`` exposes ``rhs`` as a property returning the same callable
``rhs(t, y)`` on every access (a :class:`~mechanics._compiled.CompiledRHS` where the class has
compiled code), ``accelerations(t, y)`` with the time first where it exists, ``energy`` of a
state, of states and of a Trajectory, and ``simulate(y0, t_span, t_eval=None, **options)``
returning a Trajectory with named rows; ``simulate(system.rhs, ...)`` gives the answer of
``system.simulate(...)`` on the same path (``info["compiled"]`` equal).
"""

import inspect

import numpy as np
import pytest
import sympy as sp

import mechanics
from mechanics import Trajectory, simulate
from mechanics._compiled import CompiledRHS
from mechanics.hamiltonian import HamiltonianSystem, NumericHamiltonianSystem
from mechanics.lagrangian import LagrangianSystem, NumericLagrangianSystem
from mechanics.pendulums import DoublePendulum, DrivenDampedPendulum, FoucaultPendulum, SphericalPendulum
from mechanics.rigid_body import FreeRigidBody
from mechanics.tops import HeavySymmetricTop


def _lagrangian():
    t = sp.Symbol("t")
    m, k = sp.symbols("m k", positive=True)
    x = sp.Function("x")(t)
    system = LagrangianSystem(m * x.diff(t)**2 / 2 - k * x**4 / 4, [x], t)
    return NumericLagrangianSystem(system, {m: 1.5, k: 2.0}), [0.7, -0.2]


def _hamiltonian():
    q, p, g = sp.symbols("theta p_theta g")
    return NumericHamiltonianSystem(HamiltonianSystem(p**2 / 2 - g * sp.cos(q), [q], [p]), {g: 9.81}), [1.0, 0.5]


# factory -> (system, initial state for simulate(system.rhs, ...), extra arguments of system.simulate)
CASES = {
    "NumericLagrangianSystem": lambda: (*_lagrangian(), {}),
    "NumericHamiltonianSystem": lambda: (*_hamiltonian(), {}),
    "DoublePendulum": lambda: (DoublePendulum(m2=0.7, l2=1.3), [1.0, -0.5, 0.3, 0.2], {}),
    "SphericalPendulum": lambda: (SphericalPendulum(l=1.2), [1.0, 0.2, 0.1, 1.5], {}),
    "DrivenDampedPendulum": lambda: (DrivenDampedPendulum(), [0.2, 0.0], {}),
    "FoucaultPendulum": lambda: (FoucaultPendulum(l=10.0, Omega=0.05), [0.1, 0.0, 0.0, 0.02], {}),
    "HeavySymmetricTop": lambda: (HeavySymmetricTop(I1=2.0, I3=1.0, M=1.0, l=0.5),
                                  [1.0, 0.0, 0.0, 0.2, 1.0, 8.0], {}),
    "FreeRigidBody": lambda: (FreeRigidBody(1.0, 2.0, 3.0), [0.3, 1.0, 0.2, 1.0, 0.0, 0.0, 0.0], {}),
}
COMPILED = {"NumericLagrangianSystem", "NumericHamiltonianSystem", "DoublePendulum", "SphericalPendulum",
            "DrivenDampedPendulum", "FoucaultPendulum", "HeavySymmetricTop"}
LAGRANGIAN_TYPE = COMPILED - {"NumericHamiltonianSystem"}


@pytest.fixture(params=sorted(CASES), scope="module")
def case(request):
    system, y0, extra = CASES[request.param]()
    return request.param, system, np.array(y0, dtype=float), extra


def _simulate_system(name, system, y0, span, t_eval, **options):
    if name == "FreeRigidBody":   # its simulate takes omega0 and orientation0 (a quaternion here)
        return system.simulate(y0[:3], span, t_eval=t_eval, orientation0=y0[3:], **options)
    return system.simulate(y0, span, t_eval=t_eval, **options)


def test_every_system_class_of_the_package_is_covered():
    with_simulate = {name for name, obj in vars(mechanics).items()
                     if inspect.isclass(obj) and callable(getattr(obj, "simulate", None))}
    for module in (mechanics.pendulums, mechanics.tops, mechanics.rigid_body, mechanics.hamiltonian,
                   mechanics.lagrangian):
        with_simulate |= {name for name, obj in vars(module).items()
                          if inspect.isclass(obj) and obj.__module__ == module.__name__
                          and callable(getattr(obj, "simulate", None))}
    assert with_simulate == set(CASES)


def test_rhs_is_a_property_returning_one_callable(case):
    name, system, y0, _ = case
    assert isinstance(inspect.getattr_static(type(system), "rhs"), property)
    rhs = system.rhs
    assert rhs is system.rhs and callable(rhs)
    dy = np.asarray(rhs(0.0, y0))
    assert dy.shape == y0.shape and np.all(np.isfinite(dy))
    assert isinstance(rhs, CompiledRHS) == (name in COMPILED)
    params = list(inspect.signature(rhs).parameters)
    assert len(params) == 2


def test_accelerations_take_the_time_first(case):
    name, system, y0, _ = case
    if name not in LAGRANGIAN_TYPE:
        assert not hasattr(system, "accelerations")
        return
    assert list(inspect.signature(system.accelerations).parameters)[:2] == ["t", "y"]
    n = y0.size // 2
    t0 = 0.3
    a = system.accelerations(t0, y0)
    assert np.shape(a) == (n,)
    np.testing.assert_allclose(a, np.asarray(system.rhs(t0, y0))[n:], rtol=1e-12, atol=1e-12)
    with pytest.raises(TypeError):
        system.accelerations(y0)   # the old one-argument form is gone


def test_energy_of_a_state_states_and_a_trajectory(case):
    name, system, y0, _ = case
    E0 = system.energy(y0)
    assert isinstance(E0, float) and np.isfinite(E0)
    tr = _simulate_system(name, system, y0, (0.0, 1.0), np.linspace(0.0, 1.0, 11))
    E = system.energy(tr)
    assert E.shape == (11,)
    np.testing.assert_allclose(E, system.energy(tr.y), rtol=1e-14)
    assert E[0] == pytest.approx(E0, rel=1e-12)
    if name != "DrivenDampedPendulum":   # the others conserve their energy function
        assert np.max(np.abs(E - E0)) < 1e-7 * max(1.0, abs(E0))
    with pytest.raises(ValueError, match="another system"):
        other = Trajectory(t=tr.t, y=tr.y, names=tuple(f"z{i}" for i in range(tr.n_state)))
        system.energy(other)


def test_simulate_signature_and_named_trajectory(case):
    name, system, y0, _ = case
    params = inspect.signature(system.simulate).parameters
    first = "omega0" if name == "FreeRigidBody" else "y0"
    assert list(params)[:3] == [first, "t_span", "t_eval"]
    assert params["t_eval"].default is None
    assert any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    tr = _simulate_system(name, system, y0, (0.0, 0.5), None)
    assert isinstance(tr, Trajectory) and tr.names is not None and len(tr.names) == tr.n_state
    for i, key in enumerate(tr.names):
        np.testing.assert_array_equal(tr[key], tr.y[i])
    if name in LAGRANGIAN_TYPE:
        n = tr.n_state // 2
        np.testing.assert_array_equal(tr.q, tr.y[:n])
        np.testing.assert_array_equal(tr.qdot, tr.y[n:])
        assert tr.names[n:] == tuple(f"{c}_dot" for c in tr.coordinates)
    else:
        with pytest.raises(ValueError, match="Lagrangian-type"):
            tr.qdot


def test_simulate_of_rhs_equals_system_simulate(case):
    name, system, y0, _ = case
    t_eval = np.linspace(0.0, 2.0, 21)
    options = dict(rtol=1e-12, atol=1e-12)
    own = _simulate_system(name, system, y0, (0.0, 2.0), t_eval, **options)
    bare = simulate(system.rhs, y0, (0.0, 2.0), t_eval=t_eval, **options)
    assert own.info["compiled"] == bare.info["compiled"]
    # the spherical pendulum integrates a Cartesian form, the free body renormalises its quaternion
    tol = 1e-7 if name in ("SphericalPendulum", "FreeRigidBody") else 1e-12
    np.testing.assert_allclose(bare.y, own.y, rtol=tol, atol=tol)
    assert bare.names == own.names
