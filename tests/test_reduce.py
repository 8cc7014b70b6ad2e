"""Routh's reduction (LagrangianSystem.reduce) and small oscillations about steady motions:
circular orbits on a cone, on a paraboloid and in the Kepler potential (radial frequencies
derived by hand), and the heavy symmetric top's nutation about steady precession."""

import numpy as np
import pytest
import sympy as sp

from mechanics import HeavySymmetricTop, LagrangianSystem
from mechanics.tops import nutation_frequency, steady_precession_rates
from mechanics.tops import heavy_top_lagrangian

t = sp.Symbol("t")
m, g, k, a, c, ell, r0 = sp.symbols("m g k a c ell r0", positive=True)
r, phi = sp.Function("r")(t), sp.Function("phi")(t)


def kepler():
    return LagrangianSystem(m * (r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2) / 2 + k / r, [r, phi], t)


def test_kepler_reduced_lagrangian_and_radial_frequency_equals_orbital():
    S = kepler()
    R = S.reduce({phi: ell})
    assert R.coordinates == [r] and R.cyclic_coordinates == []
    assert sp.simplify(R.L - (m * r.diff(t) ** 2 / 2 - ell ** 2 / (2 * m * r ** 2) + k / r)) == 0
    assert R.parameters == {m, k, ell}
    # the circular orbit r0 = ell^2/(m k); omega_r^2 = k/(m r0^3) = omega_phi^2 = (ell/(m r0^2))^2
    modes = R.normal_modes({r: ell ** 2 / (m * k)})
    (w2,) = modes.omega_squared
    omega_phi2 = (ell / (m * (ell ** 2 / (m * k)) ** 2)) ** 2
    assert sp.simplify(w2 - omega_phi2) == 0 and sp.simplify(w2 - m ** 2 * k ** 4 / ell ** 6) == 0
    # numerically, with the momentum a number
    num = S.reduce({"phi": 2.0}).normal_modes([4.0 / 1.5], {m: 1.0, k: 1.5})
    np.testing.assert_allclose(num.omega_squared, [1.5 ** 4 / 2.0 ** 6], rtol=1e-12)
    with pytest.raises(ValueError, match="not an equilibrium"):
        S.reduce({"phi": 2.0}).normal_modes([2.0], {m: 1.0, k: 1.5})


def test_reduced_energy_is_the_full_energy_at_that_momentum():
    S = kepler()
    R = S.reduce({phi: ell})
    h_full = S.energy.subs(phi.diff(t), ell / (m * r ** 2))
    assert sp.simplify(R.energy - h_full) == 0
    # the radial motion of the reduced system is the radial motion of the full one
    vals = {m: 1.3, k: 2.0, ell: 1.1}
    y_full = S.to_numeric({m: 1.3, k: 2.0}).simulate([1.0, 0.0, 0.2, 1.1 / 1.3], (0, 5),
                                                     t_eval=np.linspace(0, 5, 51))
    y_red = R.to_numeric(vals).simulate([1.0, 0.2], (0, 5), t_eval=np.linspace(0, 5, 51))
    np.testing.assert_allclose(y_red.y[0], y_full.y[0], rtol=1e-8, atol=1e-10)


def test_circular_orbit_on_a_cone():
    # z = c r (c = cot of the half-angle alpha), gravity along -z: L = m/2 ((1 + c^2) r'^2 + r^2 phi'^2) - m g c r
    S = LagrangianSystem(m * ((1 + c ** 2) * r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2) / 2 - m * g * c * r,
                         [r, phi], t)
    # circular orbit at r0: ell^2/(m r0^3) = m g c, and by hand omega_r^2 = 3 g c / ((1 + c^2) r0)
    R = S.reduce({phi: m * sp.sqrt(g * c * r0 ** 3)})
    (w2,) = R.normal_modes({r: r0}).omega_squared
    assert sp.simplify(w2 - 3 * g * c / ((1 + c ** 2) * r0)) == 0
    # = 3 sin^2(alpha) omega_phi^2 with omega_phi^2 = g c / r0
    alpha = sp.acot(c)
    assert sp.simplify(w2 - 3 * sp.sin(alpha) ** 2 * g * c / r0) == 0


def test_circular_orbit_on_a_paraboloid():
    # z = r^2/(2a): L = m/2 ((1 + r^2/a^2) r'^2 + r^2 phi'^2) - m g r^2/(2a)
    S = LagrangianSystem(m * ((1 + r ** 2 / a ** 2) * r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2) / 2
                         - m * g * r ** 2 / (2 * a), [r, phi], t)
    # every radius has a circular orbit with omega_phi^2 = g/a, ell = m r0^2 sqrt(g/a); by hand
    # omega_r^2 = (3 ell^2/(m r0^4) + m g/a) / (m (1 + r0^2/a^2)) = 4 g a / (a^2 + r0^2)
    R = S.reduce({phi: m * r0 ** 2 * sp.sqrt(g / a)})
    modes = R.normal_modes({r: r0})
    (w2,) = modes.omega_squared
    assert sp.simplify(w2 - 4 * g * a / (a ** 2 + r0 ** 2)) == 0
    assert sp.simplify(modes.mass_matrix[0, 0] - m * (1 + r0 ** 2 / a ** 2)) == 0
    # near the bottom the radial frequency is twice the orbital one (an isotropic oscillator)
    num = modes.subs({"m": 0.2, "g": 9.81, "a": 0.5, "r0": 1e-3})
    np.testing.assert_allclose(num.frequencies, [2 * np.sqrt(9.81 / 0.5)], rtol=1e-5)
    # a perturbed circular orbit oscillates radially at that frequency
    vals = {m: 0.2, g: 9.81, a: 0.5}
    rr, ww = 0.3, np.sqrt(9.81 / 0.5)
    te = np.linspace(0.0, 10.0, 4001)
    tr = S.to_numeric(vals).simulate([rr, 0.0, 1e-4, ww], (0.0, 10.0), t_eval=te, rtol=1e-11, atol=1e-13)
    from mechanics.measure import oscillation_frequency
    expected = np.sqrt(4 * 9.81 * 0.5 / (0.25 + rr ** 2))
    assert oscillation_frequency(tr.t, tr.y[0]) == pytest.approx(expected, rel=1e-4)


TOP = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)


@pytest.mark.parametrize("branch", [0, 1])
def test_heavy_top_nutation_about_steady_precession(branch):
    system, s = heavy_top_lagrangian()
    th0, w3 = np.pi / 3, 100 * np.pi
    rate = steady_precession_rates(TOP, th0, w3)[branch]
    p_psi = TOP.I3 * w3
    p_phi = TOP.I1 * np.sin(th0) ** 2 * rate + p_psi * np.cos(th0)
    R = system.reduce({s["phi"]: p_phi, s["psi"]: p_psi})
    assert R.coordinates == [s["theta"]]
    values = {"I1": TOP.I1, "I3": TOP.I3, "M": TOP.M, "g": TOP.g, "l": TOP.l}
    modes = R.normal_modes([th0], values)
    assert modes.frequencies[0] == pytest.approx(nutation_frequency(TOP, th0, rate, w3), rel=1e-10)
    with pytest.raises(ValueError, match="not an equilibrium"):
        R.normal_modes([th0 + 1e-3], values)


def test_heavy_top_reduced_lagrangian_is_minus_the_effective_potential():
    system, s = heavy_top_lagrangian()
    p_phi, p_psi = sp.symbols("p_phi p_psi", real=True)
    R = system.reduce({"phi": p_phi, "psi": p_psi})
    th = s["theta"]
    I1, I3, M, gg, l = s["I1"], s["I3"], s["M"], s["g"], s["l"]
    V_eff = (p_phi - p_psi * sp.cos(th)) ** 2 / (2 * I1 * sp.sin(th) ** 2) + M * gg * l * sp.cos(th)
    assert sp.simplify(R.L - (I1 * th.diff(s["t"]) ** 2 / 2 - V_eff - p_psi ** 2 / (2 * I3))) == 0
    assert R.parameters == {I1, I3, M, gg, l, p_phi, p_psi}


def test_coupled_cyclic_velocity_leaves_a_gyroscopic_term():
    # z' couples to x' and y' (a magnetic-like term): the reduced system has a Coriolis force
    x, y, z = (sp.Function(n)(t) for n in "xyz")
    A = (x * y.diff(t) - y * x.diff(t)) / 2
    L = z.diff(t) ** 2 / 2 + z.diff(t) * A + (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - k * (x ** 2 + y ** 2) / 2
    p = sp.Symbol("p")
    R = LagrangianSystem(L, [x, y, z], t).reduce({z: p})
    # the Coriolis term G = [[0, -p], [p, 0]] splits sqrt(k) into sqrt(k + p^2/4) -+ p/2
    gyro = R.normal_modes([0, 0], {k: 1.0, p: 1.0})
    np.testing.assert_allclose(gyro.gyroscopic_matrix, [[0.0, -1.0], [1.0, 0.0]], rtol=1e-14)
    np.testing.assert_allclose(gyro.frequencies, np.sqrt(1.25) + np.array([-0.5, 0.5]), rtol=1e-14)
    np.testing.assert_allclose(R.normal_modes([0, 0], {k: 2.0, p: 0.0}).omega_squared, [2.0, 2.0], rtol=1e-14)


def test_cyclic_in_a_form_that_cancels():
    # phi appears as cos^2 + sin^2: still cyclic, and reducible
    L = m * (r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2 * (sp.sin(phi) ** 2 + sp.cos(phi) ** 2)) / 2 + k / r
    S = LagrangianSystem(L, [r, phi], t)
    assert S.cyclic_coordinates == [phi]
    R = S.reduce({phi: ell})
    assert phi not in R.L.atoms(sp.Function) and sp.simplify(R.L - kepler().reduce({phi: ell}).L) == 0


def test_reduce_bad_input():
    S = kepler()
    with pytest.raises(ValueError, match="mapping"):
        S.reduce([1.0])
    with pytest.raises(ValueError, match="at least one"):
        S.reduce({})
    with pytest.raises(ValueError, match="'theta' is not one of the coordinates"):
        S.reduce({"theta": 1.0})
    with pytest.raises(ValueError, match=r"r\(t\) is not cyclic.*cyclic coordinates are \['phi\(t\)'\]"):
        S.reduce({r: 1.0})
    with pytest.raises(ValueError, match="given twice"):
        S.reduce({phi: 1.0, "phi": 2.0})
    with pytest.raises(ValueError, match="real number or a sympy expression"):
        S.reduce({phi: "one"})
    with pytest.raises(ValueError, match="constant"):
        S.reduce({phi: r})
    with pytest.raises(ValueError, match="finite real"):
        S.reduce({phi: sp.oo})
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    free = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2, [x, y], t)
    with pytest.raises(ValueError, match="every coordinate"):
        free.reduce({x: 1.0, y: 2.0})
    on_line = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2, [x, y], t, constraints=[x - 2 * y])
    with pytest.raises(ValueError, match="constraint 1.*eliminated"):
        on_line.reduce({x: 1.0})
    damped = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - k * y ** 2 / 2, [x, y], t,
                              dissipation=x.diff(t) ** 2 / 2)
    with pytest.raises(ValueError, match="dissipation"):
        damped.reduce({x: 1.0})
    pushed = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - k * y ** 2 / 2, [x, y], t,
                              forces={x: sp.cos(t)})
    with pytest.raises(ValueError, match="force"):
        pushed.reduce({x: 1.0})
    # a force on a remaining coordinate that does not involve the eliminated one is kept
    kept = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - k * y ** 2 / 2, [x, y], t,
                            forces={y: sp.cos(t)}).reduce({x: 1.0})
    assert kept.forces == {y: sp.cos(t)}
