"""Tests of mechanics.noether: total vs explicit time derivatives, Noether charges, energy balance."""

import numpy as np
import pytest
import sympy as sp

from mechanics import LagrangianSystem
from mechanics.noether import (energy_balance, energy_balance_residual, noether_charge, partial_t,
                               relative_drift, total_derivative)
from mechanics.simple_systems import central_force_lagrangian, driven_spherical_pendulum_lagrangian

t = sp.Symbol("t")
m, k = sp.symbols("m k", positive=True)
x = sp.Function("x")(t)


def test_total_and_partial_derivatives_differ():
    free = LagrangianSystem(m * x.diff(t) ** 2 / 2, [x], t)
    # x: no explicit t, not conserved; x - t x': explicit t, conserved (Galilean boost)
    assert partial_t(free, x) == 0 and total_derivative(free, x) == x.diff(t)
    boost = x - t * x.diff(t)
    assert partial_t(free, boost) == -x.diff(t)
    assert sp.simplify(total_derivative(free, boost)) == 0


def test_total_derivative_uses_the_equations_of_motion():
    spring = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t)
    # d/dt (m x'^2/2 + k x^2/2) = 0 only with x'' = -k x / m
    assert sp.simplify(total_derivative(spring, spring.energy)) == 0
    # m x' alone is not conserved: d/dt (m x') = -k x
    assert sp.simplify(total_derivative(spring, m * x.diff(t)) + k * x) == 0
    with pytest.raises(ValueError, match="system"):
        total_derivative("spring", x)


def test_noether_charge_of_rotations_is_angular_momentum():
    cart = central_force_lagrangian("cartesian")
    xc, yc = cart.coordinates
    s = sp.Symbol("s", real=True)
    charge, invariance = noether_charge(cart, [xc * sp.cos(s) - yc * sp.sin(s), xc * sp.sin(s) + yc * sp.cos(s)], s)
    mm = sp.Symbol("m", positive=True)
    assert invariance == 0
    assert sp.simplify(charge - mm * (xc * yc.diff(cart.t) - yc * xc.diff(cart.t))) == 0
    assert sp.simplify(total_derivative(cart, charge)) == 0
    # translations are not a symmetry of V = -k/r: the invariance residual is non-zero
    _, broken = noether_charge(cart, [xc + s, yc], s)
    assert broken != 0
    with pytest.raises(ValueError, match="identity"):
        noether_charge(cart, [xc + 1, yc], s)
    with pytest.raises(ValueError, match="components"):
        noether_charge(cart, [xc], s)


def test_energy_balance_identity_and_numbers():
    driven = driven_spherical_pendulum_lagrangian()
    assert partial_t(driven, driven.L) != 0
    assert energy_balance_residual(driven) == 0
    values = {"m": 1.0, "l0": 1.0, "a": 0.1, "omega": 3.0, "g": 9.81}
    tt = np.linspace(0.0, 5.0, 2001)
    traj = driven.to_numeric(values).simulate([0.8, 0.0, 0.0, 2.0], (0.0, 5.0), t_eval=tt)
    delta_h, work = energy_balance(driven, traj, values)
    assert np.max(np.abs(delta_h)) > 0.1            # the drive does work: h changes by > 0.1 J
    assert np.max(np.abs(delta_h - work)) < 1e-4 * np.max(np.abs(delta_h))
    with pytest.raises(ValueError, match="trajectory"):
        energy_balance(driven, traj.y, values)


def test_relative_drift():
    np.testing.assert_allclose(relative_drift([2.0, 2.0, 1.0, 4.0]), [0.0, 0.0, 0.25, 0.5])
    for bad in ([], [0.0, 0.0], [1.0, np.nan]):
        with pytest.raises(ValueError, match="values"):
            relative_drift(bad)


def test_numeric_energy_function_and_momentum_of_the_central_force():
    """h = m (r'^2 + r^2 phi'^2)/2 - k/r and p_phi = m r^2 phi' (by hand), conserved along an orbit."""
    import mechanics
    from mechanics.noether import energy_function, generalised_momentum

    assert mechanics.energy_function is energy_function and mechanics.generalised_momentum is generalised_momentum
    polar = central_force_lagrangian("polar")
    r, phi = polar.coordinates
    values = {"m": 2.0, "k": 3.0}
    y = np.array([[1.5, 0.7], [0.3, -1.0], [0.2, -0.4], [0.4, 1.1]])   # two states, as columns
    h, p = energy_function(polar, values), generalised_momentum(polar, phi, values)
    rr, _, rd, phid = y
    np.testing.assert_allclose(h(0.0, y), 2.0 * (rd**2 + rr**2 * phid**2) / 2 - 3.0 / rr, rtol=1e-14)
    np.testing.assert_allclose(p(0.0, y), 2.0 * rr**2 * phid, rtol=1e-14)
    traj = polar.to_numeric(values).simulate([1.0, 0.0, 0.1, 1.2], (0.0, 10.0), t_eval=np.linspace(0.0, 10.0, 201))
    assert relative_drift(h(traj.t, traj.y)).max() < 1e-7
    assert relative_drift(p(traj.t, traj.y)).max() < 1e-7


def test_numeric_helpers_refuse_what_is_not_a_system():
    from mechanics.noether import energy_function, generalised_momentum

    with pytest.raises(ValueError, match="system must be a LagrangianSystem"):
        energy_function("L = T - V")
    with pytest.raises(ValueError, match="system must be a LagrangianSystem"):
        generalised_momentum(None, x)
