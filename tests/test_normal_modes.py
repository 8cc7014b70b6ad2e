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
    # a charged particle in a magnetic field: the gyroscopic term is treated, not ignored
    # (omega = sqrt(k/m + (eB/2m)^2) -+ eB/2m; tests/test_gyroscopic_modes.py has the rest)
    B, e = sp.symbols("B e", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + e * B / 2 * (x * y.diff(t) - y * x.diff(t)) - k * (x ** 2 + y ** 2) / 2
    mag = LagrangianSystem(L, [x, y], t).normal_modes([0, 0], {m: 1.0, e: 1.0, B: 1.0, k: 1.0})
    assert mag.gyroscopic and mag.stable
    np.testing.assert_allclose(mag.frequencies, np.sqrt(1.25) + np.array([-0.5, 0.5]), rtol=1e-14)
    # a total time derivative is not gyroscopic: d/dt(x^2/2) = x x'
    ok = LagrangianSystem(m * x.diff(t) ** 2 / 2 + x * x.diff(t) - k * x ** 2 / 2, [x], t)
    np.testing.assert_allclose(ok.normal_modes([0], {m: 1.0, k: 4.0}).omega_squared, [4.0])
    driven = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2 + x * sp.cos(t), [x], t)
    with pytest.raises(ValueError, match="depends explicitly on t"):
        driven.normal_modes([0], {m: 1.0, k: 1.0})
    damped = LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t, dissipation=x.diff(t) ** 2)
    with pytest.raises(ValueError, match="dissipation"):
        damped.normal_modes([0], {m: 1.0, k: 1.0})


# =========================================================== scale-free tolerances
def pendulum():
    th = sp.Function("theta")(t)
    return th, LagrangianSystem(m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th), [th], t)


def test_a_tiny_pendulum_is_still_only_in_equilibrium_at_the_bottom():
    th, S = pendulum()
    tiny = {"m": 1e-9, "l": 0.01, "g": 9.81}
    with pytest.raises(ValueError, match=r"not an equilibrium.*theta\(t\): -8.2548\de-11.*residual is 0.18"):
        S.normal_modes([1.0], tiny)
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.normal_modes([1e-6], tiny)  # 1 micro-radian is not round-off
    np.testing.assert_allclose(S.normal_modes([0.0], tiny).omega_squared, [9.81 / 0.01], rtol=1e-14)
    # an angle that is zero up to round-off (1e-17 rad) is the equilibrium, whatever the scale
    np.testing.assert_allclose(S.normal_modes([1e-17], tiny).omega_squared, [9.81 / 0.01], rtol=1e-12)
    up = S.normal_modes([np.pi], tiny)
    np.testing.assert_allclose(up.omega_squared, [-9.81 / 0.01], rtol=1e-12)


@pytest.mark.parametrize("factor", [1.0, 1e-12, 1e12, 9.109e-31])
def test_multiplying_the_lagrangian_by_a_constant_changes_no_answer(factor):
    th, S0 = hoop()
    S = LagrangianSystem(factor * S0.L, [th], t)
    vals = {m: 0.1, g: 9.81, R: 0.5, w: 6.0}
    th0 = float(np.arccos(9.81 / (0.5 * 36.0)))
    side = S.normal_modes([th0], vals)
    np.testing.assert_allclose(side.omega_squared, [36.0 * np.sin(th0) ** 2], rtol=1e-10)
    np.testing.assert_allclose(side.mass_matrix, factor * 0.1 * 0.25, rtol=1e-14)
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.normal_modes([th0 + 1e-6], vals)
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.normal_modes([1.0], vals)
    bottom = S.normal_modes([0.0], vals)
    assert not bottom.stable and bottom.zero_modes == ()
    # a harmonic oscillator in electron units: kg and J/m^2 of atomic size
    x = sp.Function("x")(t)
    osc = LagrangianSystem(factor * (9.109e-31 * x.diff(t) ** 2 / 2 - 1e-18 * x ** 2 / 2), [x], t)
    np.testing.assert_allclose(osc.normal_modes([0.0], {}).omega_squared, [1e-18 / 9.109e-31], rtol=1e-14)
    with pytest.raises(ValueError, match="not an equilibrium"):
        osc.normal_modes([1e-12], {})  # a picometre off is a force, not round-off


def triatomic(scale_m=1.0, scale_k=1.0):
    """A linear triatomic molecule (CO2): masses m, M, m on a line, two springs k."""
    Mc = sp.Symbol("M", positive=True)
    x = [sp.Function(f"x{i}")(t) for i in range(3)]
    T = (m * x[0].diff(t) ** 2 + Mc * x[1].diff(t) ** 2 + m * x[2].diff(t) ** 2) / 2
    V = k / 2 * ((x[1] - x[0] - l) ** 2 + (x[2] - x[1] - l) ** 2)
    return Mc, x, LagrangianSystem(T - V, x, t)


@pytest.mark.parametrize("mv, Mv, kv, lv", [(16.0, 12.0, 1.0, 1.16), (2.66e-26, 1.99e-26, 1.68e3, 1.16e-10)])
def test_zero_mode_of_a_free_molecule_is_neutral(mv, Mv, kv, lv):
    Mc, x, S = triatomic()
    vals = {m: mv, Mc: Mv, k: kv, l: lv}
    modes = S.normal_modes([-lv, 0.0, lv], vals)
    # omega^2 = 0 (translation), k/m (symmetric stretch), k/m (1 + 2m/M) (antisymmetric stretch)
    assert modes.zero_modes == (0,) and modes.omega_squared[0] == 0.0
    np.testing.assert_allclose(modes.omega_squared[1:], [kv / mv, kv / mv * (1 + 2 * mv / Mv)], rtol=1e-12)
    assert modes.stable and modes.frequencies[0] == 0.0 and modes.periods[0] == np.inf
    np.testing.assert_allclose(modes.shapes[:, 0], np.ones(3) / np.sqrt(2 * mv + Mv), rtol=1e-12)
    # the zero mode drifts: a push of the whole molecule moves it uniformly
    lin = modes.linear_solution([0.0, 2.0], [-lv, 0.0, lv, 0.3 * lv, 0.3 * lv, 0.3 * lv])
    np.testing.assert_allclose(lin[:3, 1], [-0.4 * lv, 0.6 * lv, 1.6 * lv], rtol=1e-12)


def test_hoop_exactly_at_the_bifurcation_has_a_zero_mode():
    th, S = hoop()
    gv, Rv = 9.81, 0.5
    modes = S.normal_modes([0.0], {m: 0.1, g: gv, R: Rv, w: np.sqrt(gv / Rv)})
    assert modes.zero_modes == (0,) and modes.omega_squared[0] == 0.0
    assert modes.stable and modes.frequencies[0] == 0.0
    # a clearly negative omega^2 (just above the bifurcation) is an instability, with its growth rate
    above = S.normal_modes([0.0], {m: 0.1, g: gv, R: Rv, w: np.sqrt(gv / Rv) * (1 + 1e-6)})
    assert above.zero_modes == () and not above.stable
    rate = np.sqrt(-above.omega_squared[0])
    np.testing.assert_allclose(rate, np.sqrt(2e-6 * gv / Rv), rtol=1e-5)
    with pytest.raises(ValueError, match=rf"growth rate {rate:.6g} 1/s"):
        above.frequencies


def test_bead_on_a_rotating_rod_in_cartesian_form():
    # x = r cos(w t), y = r sin(w t): t appears in L but cancels; the bead is repelled from the axis
    r = sp.Function("r")(t)
    L = m * ((r * sp.cos(w * t)).diff(t) ** 2 + (r * sp.sin(w * t)).diff(t) ** 2) / 2
    S = LagrangianSystem(L, [r], t)
    modes = S.normal_modes([0.0], {m: 0.2, w: 3.0})
    np.testing.assert_allclose(modes.omega_squared, [-9.0], rtol=1e-14)
    with pytest.raises(ValueError, match="growth rate 3 1/s"):
        modes.frequencies
    sym = S.normal_modes([0])
    assert sym.omega_squared == [-w ** 2]


# =========================================================== closed form
def cart_pendulum():
    Mc = sp.Symbol("M", positive=True)
    x, th = sp.Function("x")(t), sp.Function("theta")(t)
    L = ((Mc + m) * x.diff(t) ** 2 / 2 + m * l * x.diff(t) * th.diff(t) * sp.cos(th)
         + m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th))
    return Mc, x, th, LagrangianSystem(L, [x, th], t)


def test_cart_pendulum_closed_form():
    Mc, x, th, S = cart_pendulum()
    modes = S.normal_modes({x: 0, th: 0})
    w2 = modes.omega_squared
    assert w2[0] == 0 and sp.simplify(w2[1] - g * (Mc + m) / (Mc * l)) == 0
    assert modes.zero_modes == (0,)
    assert modes.mass_matrix == sp.Matrix([[Mc + m, m * l], [m * l, m * l ** 2]])
    assert modes.stiffness_matrix == sp.Matrix([[0, 0], [0, g * l * m]])
    assert modes.parameters == {Mc, m, l, g}
    # the numeric modes for values agree with the closed form
    vals = {"M": 3.0, "m": 0.5, "l": 0.4, "g": 9.81}
    num = modes.subs(vals)
    np.testing.assert_allclose(num.omega_squared, [0.0, 9.81 * 3.5 / (3.0 * 0.4)], rtol=1e-12)
    np.testing.assert_allclose(num.omega_squared, S.normal_modes([0, 0], vals).omega_squared, rtol=1e-14)
    for name in ("frequencies", "periods", "shapes", "stable"):
        with pytest.raises(ValueError, match=rf"{name} needs numbers.*subs"):
            getattr(modes, name)
    with pytest.raises(ValueError, match="needs numbers"):
        modes.linear_solution([0.0], [0, 0, 0, 0])
    with pytest.raises(ValueError, match="parameters left without values"):
        modes.subs({"M": 3.0})
    with pytest.raises(ValueError, match="mapping"):
        modes.subs([3.0])


def test_double_pendulum_closed_form():
    S = double_pendulum_lagrangian()
    m1, m2, l1, l2 = sp.symbols("m1 m2 l1 l2", positive=True)
    gs = next(p for p in S.parameters if str(p) == "g")
    modes = S.normal_modes([0, 0])
    # by hand: m1 l1 l2 w^4 - (m1 + m2)(l1 + l2) g w^2 + (m1 + m2) g^2 = 0
    ps = {str(p): p for p in S.parameters}
    m1, m2, l1, l2 = ps["m1"], ps["m2"], ps["l1"], ps["l2"]
    b = (m1 + m2) * (l1 + l2)
    disc = sp.sqrt(b ** 2 - 4 * m1 * (m1 + m2) * l1 * l2)
    hand = [gs * (b - disc) / (2 * m1 * l1 * l2), gs * (b + disc) / (2 * m1 * l1 * l2)]
    rng = np.random.default_rng(1)
    for _ in range(5):
        v = dict(zip([m1, m2, l1, l2, gs], rng.uniform(0.2, 3.0, 5)))
        got = [float(e.xreplace(v)) for e in modes.omega_squared]
        np.testing.assert_allclose(got, [float(e.xreplace(v)) for e in hand], rtol=1e-12)
        np.testing.assert_allclose(got, modes.subs(v).omega_squared, rtol=1e-10)
    unit = [sp.nsimplify(e.xreplace({m1: 1, m2: 1, l1: 1, l2: 1})) for e in modes.omega_squared]
    assert [sp.simplify(u - e) for u, e in zip(unit, [(2 - sp.sqrt(2)) * gs, (2 + sp.sqrt(2)) * gs])] == [0, 0]


def test_three_mass_chain_closed_form_and_four_masses_have_none():
    x = [sp.Function(f"x{i}")(t) for i in range(4)]
    T = sum(m * xi.diff(t) ** 2 / 2 for xi in x[:3])
    V = k / 2 * (x[0] ** 2 + (x[1] - x[0]) ** 2 + (x[2] - x[1]) ** 2 + x[2] ** 2)
    chain = LagrangianSystem(T - V, x[:3], t).normal_modes([0, 0, 0])
    expected = [(2 - sp.sqrt(2)) * k / m, 2 * k / m, (2 + sp.sqrt(2)) * k / m]
    assert [sp.simplify(a - b) for a, b in zip(chain.omega_squared, expected)] == [0, 0, 0]
    T4 = sum(m * xi.diff(t) ** 2 / 2 for xi in x)
    V4 = k / 2 * (x[0] ** 2 + sum((x[i + 1] - x[i]) ** 2 for i in range(3)) + x[3] ** 2)
    four = LagrangianSystem(T4 - V4, x, t).normal_modes([0, 0, 0, 0])
    assert four.mass_matrix == m * sp.eye(4) and four.stiffness_matrix[0, :] == sp.Matrix([[2 * k, -k, 0, 0]])
    with pytest.raises(ValueError, match="no closed form.*4 coordinates.*subs"):
        four.omega_squared
    np.testing.assert_allclose(four.subs({m: 1.0, k: 1.0}).omega_squared,
                               4 * np.sin(np.arange(1, 5) * np.pi / 10) ** 2, rtol=1e-12)


def test_symbolic_equilibrium_hoop_above_the_bifurcation():
    th, S = hoop()
    th0 = sp.Symbol("theta0", positive=True)
    # the side equilibrium cos(theta0) = g/(R omega^2): give omega through theta0
    modes = S.normal_modes({th: th0}, {w: sp.sqrt(g / (R * sp.cos(th0)))})
    (w2,) = modes.omega_squared
    assert sp.simplify(w2 - g * sp.sin(th0) ** 2 / (R * sp.cos(th0))) == 0
    assert modes.parameters == {th0, g, R, m}
    num = modes.subs({"theta0": 0.9, "g": 9.81, "R": 0.5, "m": 0.1})
    ws2 = 9.81 / (0.5 * np.cos(0.9))
    np.testing.assert_allclose(num.omega_squared, [ws2 * np.sin(0.9) ** 2], rtol=1e-12)
    # theta0 free: not an equilibrium for every theta0
    with pytest.raises(ValueError, match="not an equilibrium for all values of the parameters"):
        S.normal_modes({th: th0})
    # the exact bottom is one; a symbolic zero mode at omega^2 = g/R
    crit = S.normal_modes([0], {w: sp.sqrt(g / R)})
    assert crit.omega_squared == [0] and crit.zero_modes == (0,)


def test_symbolic_bad_input():
    th, S = hoop()
    with pytest.raises(ValueError, match="unknown parameter 'q'"):
        S.normal_modes([0], {"q": sp.Symbol("a")})
    with pytest.raises(ValueError, match="parameter m must be a real number"):
        S.normal_modes([0], {"m": "heavy"})
    with pytest.raises(ValueError, match="parameter m must be a real number or a sympy expression"):
        S.normal_modes([0], {"m": "heavy", "g": sp.Symbol("G")})
    with pytest.raises(ValueError, match="real numbers or sympy expressions"):
        S.normal_modes(["zero"])
    with pytest.raises(ValueError, match="number or an expression in parameters"):
        S.normal_modes([th])
    with pytest.raises(ValueError, match="finite real"):
        S.normal_modes([sp.nan])
    with pytest.raises(ValueError, match="parameter_values must be a mapping"):
        S.normal_modes([0], [1.0, 2.0])
    B, e = sp.symbols("B e", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + e * B / 2 * (x * y.diff(t) - y * x.diff(t)) - k * (x ** 2 + y ** 2) / 2
    sym = LagrangianSystem(L, [x, y], t).normal_modes([0, 0])  # gyroscopic: supported in closed form
    assert sym.gyroscopic_matrix == sp.Matrix([[0, -e * B], [e * B, 0]])
    with pytest.raises(ValueError, match="needs numbers"):
        sym.stable
