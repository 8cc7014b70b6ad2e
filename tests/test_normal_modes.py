"""Tests of LagrangianSystem.normal_modes (mechanics.small_oscillations) on exact cases."""

import numpy as np
import pytest
import sympy as sp

from mechanics import LagrangianSystem
from mechanics.pendulums import double_pendulum_lagrangian

t = sp.Symbol("t")
m, g, l, R, w, k = sp.symbols("m g l R omega k", positive=True)


def test_double_pendulum_modes_unit_masses_and_lengths():
    S = double_pendulum_lagrangian()
    gv = 9.81
    modes = S.normal_modes([0.0, 0.0], {"m1": 1.0, "m2": 1.0, "l1": 1.0, "l2": 1.0, "g": gv})
    np.testing.assert_allclose(modes.omega_squared, [(2 - np.sqrt(2)) * gv, (2 + np.sqrt(2)) * gv], rtol=1e-12)
    np.testing.assert_allclose(modes.frequencies, np.sqrt([(2 - np.sqrt(2)) * gv, (2 + np.sqrt(2)) * gv]),
                               rtol=1e-12)
    S_ = modes.shapes
    np.testing.assert_allclose(S_.T @ modes.mass_matrix @ S_, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(S_.T @ modes.stiffness_matrix @ S_, np.diag(modes.omega_squared), atol=1e-10)
    # slow mode in phase with theta2 / theta1 = sqrt 2, fast mode in antiphase with -sqrt 2
    np.testing.assert_allclose(S_[1, 0] / S_[0, 0], np.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(S_[1, 1] / S_[0, 1], -np.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(modes.periods, 2 * np.pi / modes.frequencies)


def test_double_pendulum_small_amplitude_motion_is_the_linear_one():
    S = double_pendulum_lagrangian()
    values = {"m1": 1.0, "m2": 0.3, "l1": 1.0, "l2": 0.8, "g": 9.81}
    modes = S.normal_modes({"theta1": 0.0, "theta2": 0.0}, values)
    y0 = np.array([1e-3, -2e-3, 0.0, 1e-3])
    te = np.linspace(0.0, 10.0, 201)
    traj = S.to_numeric(values).simulate(y0, (0.0, 10.0), t_eval=te)
    lin = modes.linear_solution(te, y0)
    # the nonlinear correction is of relative order amplitude^2: about 1e-4 of the motion here,
    # and 8 times larger at twice the amplitude (it grows like the amplitude cubed)
    err = np.abs(traj.y - lin).max()
    assert err < 1e-4 * np.abs(lin).max()
    traj2 = S.to_numeric(values).simulate(2 * y0, (0.0, 10.0), t_eval=te)
    ratio = np.abs(traj2.y - modes.linear_solution(te, 2 * y0)).max() / err
    assert 7.0 < ratio < 9.0
    # modal amplitudes of a pure mode stay in that mode
    y_mode = np.concatenate([1e-3 * modes.shapes[:, 1], [0.0, 0.0]])
    a, _ = modes.modal_coordinates(modes.linear_solution(te, y_mode))
    np.testing.assert_allclose(a[0], 0.0, atol=1e-15)


def hoop():
    th = sp.Function("theta")(t)
    L = m * R ** 2 / 2 * (th.diff(t) ** 2 + w ** 2 * sp.sin(th) ** 2) + m * g * R * sp.cos(th)
    return th, LagrangianSystem(L, [th], t)


def test_spinning_hoop_below_and_above_the_bifurcation():
    th, S = hoop()
    gv, Rv = 9.81, 0.5
    crit = gv / Rv  # omega^2 at the bifurcation
    # below: the bottom is stable with omega_0^2 = g/R - omega^2
    slow = {m: 0.1, g: gv, R: Rv, w: np.sqrt(0.5 * crit)}
    modes = S.normal_modes({th: 0.0}, slow)
    np.testing.assert_allclose(modes.omega_squared, [gv / Rv - 0.5 * crit], rtol=1e-12)
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.normal_modes([0.7], slow)
    # above: the bottom is unstable, the new equilibria cos(theta0) = g/(R omega^2) are stable with
    # omega_0^2 = omega^2 sin^2(theta0)
    ws = np.sqrt(2.0 * crit)
    fast = {m: 0.1, g: gv, R: Rv, w: ws}
    bottom = S.normal_modes([0.0], fast)
    assert not bottom.stable and bottom.omega_squared[0] < 0
    np.testing.assert_allclose(bottom.omega_squared, [gv / Rv - ws ** 2], rtol=1e-12)
    with pytest.raises(ValueError, match=r"mode 1 has omega\^2 = -19.62 < 0"):
        bottom.frequencies
    th0 = np.arccos(gv / (Rv * ws ** 2))
    side = S.normal_modes({"theta": th0}, fast)
    np.testing.assert_allclose(side.omega_squared, [ws ** 2 * np.sin(th0) ** 2], rtol=1e-10)
    assert side.stable and side.frequencies[0] > 0
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.normal_modes([th0 + 0.01], fast)
    # an unstable mode grows like cosh in the linear solution, as the simulated motion does at first
    te = np.linspace(0.0, 0.5, 11)
    lin = bottom.linear_solution(te, [1e-6, 0.0])
    np.testing.assert_allclose(lin[0], 1e-6 * np.cosh(np.sqrt(ws ** 2 - gv / Rv) * te), rtol=1e-12)


def test_inverted_pendulum_is_unstable_and_three_springs_chain():
    th = sp.Function("theta")(t)
    S = LagrangianSystem(m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th), [th], t)
    up = S.normal_modes([np.pi], {m: 1.0, g: 9.81, l: 2.0})
    np.testing.assert_allclose(up.omega_squared, [-9.81 / 2.0], rtol=1e-12)
    # three equal masses between walls on four equal springs: omega^2 = (2 - sqrt2, 2, 2 + sqrt2) k/m
    x = [sp.Function(f"x{i}")(t) for i in range(3)]
    T = sum(m * xi.diff(t) ** 2 / 2 for xi in x)
    V = k / 2 * (x[0] ** 2 + (x[1] - x[0]) ** 2 + (x[2] - x[1]) ** 2 + x[2] ** 2)
    chain = LagrangianSystem(T - V, x, t).normal_modes([0, 0, 0], {m: 2.0, k: 3.0})
    np.testing.assert_allclose(chain.omega_squared, np.array([2 - np.sqrt(2), 2, 2 + np.sqrt(2)]) * 1.5,
                               rtol=1e-12)
    # a free particle has a zero mode
    free = LagrangianSystem(m * x[0].diff(t) ** 2 / 2, [x[0]], t).normal_modes([0.3], {m: 1.0})
    assert free.omega_squared[0] == 0 and free.frequencies[0] == 0
    np.testing.assert_allclose(free.linear_solution([2.0], [0.3, 0.5])[:, 0], [1.3, 0.5])


def test_bad_input():
    th, S = hoop()
    vals = {m: 0.1, g: 9.81, R: 0.5, w: 1.0}
    with pytest.raises(ValueError, match="parameters left without values"):
        S.normal_modes([0.0], {m: 0.1, g: 9.81})
    with pytest.raises(ValueError, match="one per coordinate"):
        S.normal_modes([0.0, 0.0], vals)
    with pytest.raises(ValueError, match="not one of the coordinates"):
        S.normal_modes({"phi": 0.0}, vals)
    # a charged particle in a magnetic field: gyroscopic terms are rejected, not ignored
    B, e = sp.symbols("B e", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + e * B / 2 * (x * y.diff(t) - y * x.diff(t)) - k * (x ** 2 + y ** 2) / 2
    with pytest.raises(ValueError, match="gyroscopic"):
        LagrangianSystem(L, [x, y], t).normal_modes([0, 0], {m: 1.0, e: 1.0, B: 1.0, k: 1.0})
    # a total time derivative is not gyroscopic: d/dt(x^2/2) = x x'
    ok = LagrangianSystem(m * x.diff(t) ** 2 / 2 + x * x.diff(t) - k * x ** 2 / 2, [x], t)
    np.testing.assert_allclose(ok.normal_modes([0], {m: 1.0, k: 4.0}).omega_squared, [4.0])
    driven = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2 + x * sp.cos(t), [x], t)
    with pytest.raises(ValueError, match="depends explicitly on t"):
        driven.normal_modes([0], {m: 1.0, k: 1.0})
    damped = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t, dissipation=x.diff(t) ** 2)
    with pytest.raises(ValueError, match="dissipation"):
        damped.normal_modes([0], {m: 1.0, k: 1.0})
