"""Gyroscopic normal modes (mechanics.small_oscillations): M x'' + G x' + K x = 0 with G antisymmetric,
on cases with closed forms: the isotropic oscillator in a rotating frame, a charge in a Penning-like
magnetic trap, the sleeping top's critical spin, the Foucault pendulum."""

import numpy as np
import pytest
import sympy as sp

from mechanics import FoucaultPendulum, HeavySymmetricTop, LagrangianSystem, normal_modes

t = sp.Symbol("t")
m, k, W, w0 = sp.symbols("m k Omega omega0", positive=True)
x, y, z = (sp.Function(n)(t) for n in "xyz")


def rotating_oscillator(Om=W, w=w0):
    """An isotropic oscillator (omega0) written in a frame turning at Omega about z."""
    L = m * ((x.diff(t) - Om * y) ** 2 + (y.diff(t) + Om * x) ** 2) / 2 - m * w ** 2 * (x ** 2 + y ** 2) / 2
    return LagrangianSystem(L, [x, y], t)


@pytest.mark.parametrize("Om", [0.3, 1.7, 2.0, 3.1])
def test_rotating_isotropic_oscillator_frequencies_are_omega0_plus_minus_Omega(Om):
    S = rotating_oscillator()
    modes = S.normal_modes([0.0, 0.0], {m: 0.5, W: Om, w0: 2.0})
    assert modes.gyroscopic and modes.stable
    np.testing.assert_allclose(modes.gyroscopic_matrix, [[0, -2 * 0.5 * Om], [2 * 0.5 * Om, 0]], rtol=1e-14)
    np.testing.assert_allclose(modes.frequencies, sorted([abs(2.0 - Om), 2.0 + Om]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(modes.omega_squared, modes.frequencies ** 2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(modes.eigenvalues, 1j * modes.frequencies, atol=1e-12)
    assert modes.zero_modes == ((0,) if Om == 2.0 else ())
    if Om != 2.0:
        # circular modes: s = (1, -+i)/sqrt(2m) with s^H M s = 1; each solves (lambda^2 M + lambda G + K) s = 0
        assert np.iscomplexobj(modes.shapes)
        M, G, K = modes.mass_matrix, modes.gyroscopic_matrix, modes.stiffness_matrix
        for lam, s in zip(modes.eigenvalues, modes.shapes.T):
            np.testing.assert_allclose((lam ** 2 * M + lam * G + K) @ s, 0, atol=1e-12)
            np.testing.assert_allclose(np.conj(s) @ M @ s, 1.0, rtol=1e-12)
            np.testing.assert_allclose(np.abs(s), [1.0, 1.0], rtol=1e-12)  # 1/sqrt(2 m) = 1
            np.testing.assert_allclose(s[1] / s[0], 1j * np.sign((s[1] / s[0]).imag), rtol=1e-12)


def test_rotating_oscillator_in_closed_form():
    modes = rotating_oscillator().normal_modes([0, 0])
    assert modes.gyroscopic_matrix == sp.Matrix([[0, -2 * m * W], [2 * m * W, 0]])
    assert [sp.expand(r) for r in modes.omega_squared] == [sp.expand((W - w0) ** 2), sp.expand((W + w0) ** 2)]
    num = modes.subs({"m": 1.0, "Omega": 0.5, "omega0": 1.5})
    np.testing.assert_allclose(num.frequencies, [1.0, 2.0], rtol=1e-13)


def test_the_linear_solution_is_the_motion_of_the_linear_system():
    vals = {m: 0.5, W: 0.7, w0: 2.0}
    S = rotating_oscillator()
    modes = S.normal_modes([0.0, 0.0], vals)
    y0 = np.array([0.3, -0.1, 0.2, 0.5])
    te = np.linspace(0.0, 6.0, 31)
    tr = S.to_numeric(vals).simulate(y0, (0.0, 6.0), t_eval=te, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(modes.linear_solution(te, y0), tr.y, atol=1e-8)
    # in the inertial frame the motion is the plain oscillation at omega0: rotate back by Omega t
    X = np.cos(0.7 * te) * tr.y[0] - np.sin(0.7 * te) * tr.y[1]
    vx0 = y0[2] - 0.7 * y0[1]
    np.testing.assert_allclose(X, 0.3 * np.cos(2 * te) + vx0 / 2 * np.sin(2 * te), atol=1e-8)


def penning():
    """A charge q, mass m in B along z and the quadrupole potential q V0 (2 z^2 - x^2 - y^2) / (2 d^2)."""
    q, B, V = sp.symbols("q B V", positive=True)   # V = V0 / d^2
    L = (m * (x.diff(t) ** 2 + y.diff(t) ** 2 + z.diff(t) ** 2) / 2 + q * B / 2 * (x * y.diff(t) - y * x.diff(t))
         - q * V * (2 * z ** 2 - x ** 2 - y ** 2) / 2)
    return LagrangianSystem(L, [x, y, z], t)


def test_penning_trap_frequencies_in_closed_form():
    # omega_z^2 = 2 q V / m, omega_c = q B / m, omega_+- = omega_c/2 +- sqrt(omega_c^2/4 - omega_z^2/2)
    qv, mv, Bv, Vv = 2.0, 0.5, 2.5, 0.5
    wz, wc = np.sqrt(2 * qv * Vv / mv), qv * Bv / mv
    wm, wp = wc / 2 - np.sqrt(wc ** 2 / 4 - wz ** 2 / 2), wc / 2 + np.sqrt(wc ** 2 / 4 - wz ** 2 / 2)
    modes = penning().normal_modes([0.0, 0.0, 0.0], {"q": qv, "m": mv, "B": Bv, "V": Vv})
    assert modes.stable
    np.testing.assert_allclose(modes.frequencies, sorted([wm, wz, wp]), rtol=1e-12)
    np.testing.assert_allclose(modes.frequencies[0] * modes.frequencies[2], wz ** 2 / 2, rtol=1e-12)
    # the radial potential is a maximum (K < 0 in x, y): the magnetic force alone stabilises it
    assert np.all(np.diag(modes.stiffness_matrix)[:2] < 0)
    # the axial mode is the one shape that is real; the radial ones are circular
    i_axial = int(np.argmin(np.abs(modes.frequencies - wz)))
    np.testing.assert_allclose(modes.shapes[:, i_axial], [0, 0, 1 / np.sqrt(mv)], atol=1e-14)
    assert np.all(modes.shapes[:, i_axial].imag == 0) and np.iscomplexobj(modes.shapes)
    # the closed form of omega^2: omega_+-^2 are the roots of (s + qV/m)^2 = (qB/m)^2 s, and 2 q V / m
    sym = penning().normal_modes([0, 0, 0])
    q, B, V = sp.symbols("q B V", positive=True)
    at = {q: qv, m: mv, B: Bv, V: Vv}
    num = sorted(float(r.xreplace(at)) for r in sym.omega_squared)
    np.testing.assert_allclose(num, sorted([wm ** 2, wz ** 2, wp ** 2]), rtol=1e-12)
    assert 2 * q * V / m in sym.omega_squared
    np.testing.assert_allclose(sym.subs(at).frequencies, modes.frequencies, rtol=1e-14)


def test_penning_trap_below_the_critical_field_is_unstable_and_says_how_fast():
    # omega_c^2 < 2 omega_z^2: omega = omega_c/2 +- i sqrt(omega_z^2/2 - omega_c^2/4); here omega_c = 2, omega_z = 2
    modes = penning().normal_modes([0.0, 0.0, 0.0], {"q": 1.0, "m": 1.0, "B": 2.0, "V": 2.0})
    assert not modes.stable
    rate = np.sqrt(4.0 / 2 - 1.0)
    np.testing.assert_allclose(sorted(modes.growth_rates), [0.0, rate, rate], atol=1e-12)
    np.testing.assert_allclose(modes.omega_squared, [-2j * rate, 2j * rate, 4.0], atol=1e-12)  # (1 -+ i)^2
    with pytest.raises(ValueError, match=r"growth rate 1 1/s"):
        modes.frequencies
    # the critical field is B^2 = 4 m V / q (omega_c^2 = 2 omega_z^2): stable just above it, not just below
    assert penning().normal_modes([0.0, 0.0, 0.0], {"q": 1.0, "m": 1.0, "B": 2.0 * 1.0001, "V": 1.0}).stable
    assert not penning().normal_modes([0.0, 0.0, 0.0], {"q": 1.0, "m": 1.0, "B": 2.0 * 0.9999, "V": 1.0}).stable


def sleeping_top():
    """A symmetric top tilted by alpha (about x), then beta (about y), spinning by psi about its axis:
    L = I1 (alpha'^2 cos^2 beta + beta'^2)/2 + I3 (psi' + alpha' sin beta)^2/2 - M g l cos alpha cos beta,
    regular at the upright position; psi is cyclic with p_psi = I3 omega3."""
    I1, I3, Mgl, p = sp.symbols("I1 I3 Mgl p", positive=True)
    a, b, ps = (sp.Function(n)(t) for n in ("alpha", "beta", "psi"))
    L = (I1 * (a.diff(t) ** 2 * sp.cos(b) ** 2 + b.diff(t) ** 2) / 2 + I3 * (ps.diff(t) + a.diff(t) * sp.sin(b)) ** 2 / 2
         - Mgl * sp.cos(a) * sp.cos(b))
    return LagrangianSystem(L, [a, b, ps], t).reduce({"psi": p})


def test_sleeping_top_is_stable_exactly_above_the_critical_spin():
    R = sleeping_top()
    top = HeavySymmetricTop(2.33e-3, 1.25e-4, 0.1, 0.15)
    vals = {"I1": top.I1, "I3": top.I3, "Mgl": top.mgl}
    pc = 2 * np.sqrt(top.I1 * top.mgl)   # (I3 omega3)^2 = 4 I1 M g l
    np.testing.assert_allclose(pc / top.I3, top.critical_spin, rtol=1e-14)
    for f in (1.001, 1.5, 4.0):
        modes = R.normal_modes([0.0, 0.0], {**vals, "p": f * pc})
        assert modes.stable
        # I1 omega^2 -+ p omega + M g l = 0: omega = (p -+ sqrt(p^2 - 4 I1 M g l)) / (2 I1)
        p = f * pc
        exact = (p + np.array([-1, 1]) * np.sqrt(p ** 2 - pc ** 2)) / (2 * top.I1)
        np.testing.assert_allclose(modes.frequencies, exact, rtol=1e-10)
    for f in (0.999, 0.5, 0.0):
        modes = R.normal_modes([0.0, 0.0], {**vals, "p": f * pc})
        assert not modes.stable
    # the threshold located by bisection on .stable is the closed form
    lo, hi = 0.5 * pc, 1.5 * pc
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if R.normal_modes([0.0, 0.0], {**vals, "p": mid}).stable else (mid, hi)
    np.testing.assert_allclose(hi / top.I3, top.critical_spin, rtol=1e-8)
    # closed form: omega^2 roots of (I1 s + Mgl)^2 = p^2 s; and with p = 0 the plain inverted pendulum
    sym = R.normal_modes([0, 0])
    assert sym.characteristic_polynomial.has(sp.Symbol("p", positive=True))
    assert R.normal_modes([0.0, 0.0], {**vals, "p": 0.0}).gyroscopic is False
    np.testing.assert_allclose(R.normal_modes([0.0, 0.0], {**vals, "p": 0.0}).omega_squared,
                               [-top.mgl / top.I1] * 2, rtol=1e-12)


def test_foucault_pendulum_modes_are_omega0_plus_minus_Omega_z():
    # the bob's horizontal motion in the frame of the Earth, as FoucaultPendulum models it:
    # x'' = -omega0^2 x + 2 Omega_z y', y'' = -omega0^2 y - 2 Omega_z x'
    fp = FoucaultPendulum(l=10.0, latitude=0.6, Omega=0.05)  # a fast planet, so that the split is large
    g_, l_, Wz = sp.symbols("g l Omega_z", positive=True)
    L = (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + Wz * (x * y.diff(t) - y * x.diff(t)) - g_ / l_ * (x ** 2 + y ** 2) / 2
    S = LagrangianSystem(L, [x, y], t)
    wz, om0 = fp.Omega * np.sin(fp.latitude), np.sqrt(fp.g / fp.l)
    modes = normal_modes(S, [0.0, 0.0], {"g": fp.g, "l": fp.l, "Omega_z": wz})
    np.testing.assert_allclose(modes.frequencies, np.sqrt(om0 ** 2 + wz ** 2) + np.array([-wz, wz]), rtol=1e-13)
    # the two equations are the class's right-hand side
    yv = np.array([0.1, -0.2, 0.3, 0.05])
    np.testing.assert_allclose(S.to_numeric({"g": fp.g, "l": fp.l, "Omega_z": wz}).rhs(0.0, yv), fp.rhs(0.0, yv),
                               rtol=1e-13)
    # with the centrifugal term of a frame turning about the vertical, exactly omega0 -+ Omega_z
    Lc = L + Wz ** 2 * (x ** 2 + y ** 2) / 2
    modes_c = normal_modes(LagrangianSystem(Lc, [x, y], t), [0.0, 0.0], {"g": fp.g, "l": fp.l, "Omega_z": wz})
    np.testing.assert_allclose(modes_c.frequencies, om0 + np.array([-wz, wz]), rtol=1e-13)
    # the two circular modes turn in opposite senses: the sum of two equal ones is a swing whose plane turns at Omega_z
    s_slow, s_fast = modes_c.shapes.T
    assert (s_slow[1] / s_slow[0]).imag * (s_fast[1] / s_fast[0]).imag < 0


@pytest.mark.parametrize("factor", [1e-12, 1e9])
def test_gyroscopic_modes_are_scale_free(factor):
    S = rotating_oscillator()
    big = LagrangianSystem(factor * S.L, S.coordinates, t)
    vals = {m: 0.5, W: 0.7, w0: 2.0}
    a, b = S.normal_modes([0.0, 0.0], vals), big.normal_modes([0.0, 0.0], vals)
    np.testing.assert_allclose(b.frequencies, a.frequencies, rtol=1e-12)
    np.testing.assert_allclose(b.shapes * np.sqrt(factor), a.shapes, rtol=1e-10, atol=1e-12)
    assert b.stable and b.zero_modes == ()


def test_a_charge_in_a_pure_magnetic_field_has_a_zero_mode_and_the_cyclotron_frequency():
    B = sp.Symbol("B", positive=True)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + B / 2 * (x * y.diff(t) - y * x.diff(t))
    modes = LagrangianSystem(L, [x, y], t).normal_modes([0.2, -0.1], {m: 2.0, B: 3.0})
    assert modes.stable and modes.zero_modes == (0,)
    assert modes.omega_squared[0] == 0.0
    np.testing.assert_allclose(modes.omega_squared, [0.0, 2.25], rtol=1e-14)
    np.testing.assert_allclose(modes.frequencies, [0.0, 1.5], rtol=1e-14)


def test_systems_without_gyroscopic_terms_are_unchanged():
    th = sp.Function("theta")(t)
    g, l = sp.symbols("g l", positive=True)
    S = LagrangianSystem(m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th), [th], t)
    down = S.normal_modes([0.0], {m: 1.0, g: 9.81, l: 1.0})
    up = S.normal_modes([np.pi], {m: 1.0, g: 9.81, l: 1.0})
    assert not down.gyroscopic and np.isrealobj(down.shapes) and down.omega_squared.dtype == float
    np.testing.assert_array_equal(down.gyroscopic_matrix, [[0.0]])
    np.testing.assert_allclose(down.eigenvalues, [1j * np.sqrt(9.81)], rtol=1e-15)
    np.testing.assert_allclose(up.eigenvalues, [np.sqrt(9.81)], rtol=1e-15)
    np.testing.assert_allclose(up.growth_rates, [np.sqrt(9.81)], rtol=1e-15)
    assert repr(down) == "NormalModes(omega_squared=[9.81], equilibrium=[0.])"


def test_gyroscopic_bad_input():
    vals = {m: 0.5, W: 0.7, w0: 2.0}
    modes = rotating_oscillator().normal_modes([0.0, 0.0], vals)
    with pytest.raises(ValueError, match="modal_coordinates: with gyroscopic terms"):
        modes.modal_coordinates([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"y0 must have shape \(4,\)"):
        modes.linear_solution([0.0, 1.0], [0.0, 0.0])
    # a mass matrix that is not positive definite is refused with gyroscopic terms too
    L = (x.diff(t) ** 2 - y.diff(t) ** 2) / 2 + (x * y.diff(t) - y * x.diff(t)) - (x ** 2 + y ** 2) / 2
    with pytest.raises(ValueError, match="not positive definite"):
        LagrangianSystem(L, [x, y], t).normal_modes([0.0, 0.0], {})
    # a point that is not an equilibrium is refused before any mode is computed
    with pytest.raises(ValueError, match="not an equilibrium"):
        rotating_oscillator().normal_modes([0.1, 0.0], vals)
    # dissipation stays outside normal_modes, gyroscopic or not
    S = LagrangianSystem(rotating_oscillator().L, [x, y], t, dissipation=(x.diff(t) ** 2 + y.diff(t) ** 2) / 2)
    with pytest.raises(ValueError, match="dissipation"):
        S.normal_modes([0.0, 0.0], vals)


def test_an_electron_penning_trap_resolves_the_slow_magnetron_mode():
    # B = 1 T, axial 60 MHz: omega_c = 1.76e11 rad/s and the magnetron mode at ~2e-6 of it, 64.3 kHz
    e, me = 1.602176634e-19, 9.1093837015e-31
    wz = 2 * np.pi * 60e6
    Vv = me * wz ** 2 / (2 * e)
    modes = penning().normal_modes([0.0, 0.0, 0.0], {"q": e, "m": me, "B": 1.0, "V": Vv})
    wc = e / me
    exact = sorted([wc / 2 - np.sqrt(wc ** 2 / 4 - wz ** 2 / 2), wz, wc / 2 + np.sqrt(wc ** 2 / 4 - wz ** 2 / 2)])
    assert modes.stable and modes.zero_modes == ()
    np.testing.assert_allclose(modes.frequencies, exact, rtol=1e-9)


def test_a_free_coordinate_next_to_a_strong_gyroscopic_pair_is_a_zero_mode():
    # x, y in a strong field (cyclotron 1e6), z free: omega^2 = 0 (z) and 0 (guiding centre), 1e12
    B = sp.Symbol("B", positive=True)
    L = (x.diff(t) ** 2 + y.diff(t) ** 2 + z.diff(t) ** 2) / 2 + B / 2 * (x * y.diff(t) - y * x.diff(t))
    modes = LagrangianSystem(L, [x, y, z], t).normal_modes([0.0, 0.0, 0.0], {B: 1e6})
    assert modes.stable and modes.zero_modes == (0, 1)
    np.testing.assert_allclose(modes.frequencies, [0.0, 0.0, 1e6], rtol=1e-14)
