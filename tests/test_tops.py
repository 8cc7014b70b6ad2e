"""Tests of mechanics.tops: free symmetric tops and the heavy symmetric top."""

import numpy as np
import pytest
import sympy as sp

from mechanics.rigid_body import (FreeRigidBody, disc_inertia, euler_matrix, solid_torus_inertia,
                                  thin_hoop_inertia)
from mechanics.tops import (HeavySymmetricTop, free_symmetric_top_rates, free_top_initial_state,
                            heavy_top_lagrangian, measure_free_top_rates, simulated_period, toss)

# The report's listing A.3
I0, I_PSI, M, L_STEM = 2.33e-3, 1.25e-4, 0.1, 0.15
PSI_DOT0, THETA0 = 100 * np.pi, np.pi / 3
REPORT_CASES = [(3.0, 1.0472, 1.1993), (-3.0, 1.0472, 1.7776), (0.0, 1.0472, 1.5140)]


@pytest.fixture(scope="module")
def top():
    return HeavySymmetricTop(I0, I_PSI, M, L_STEM)


# -- free symmetric top --------------------------------------------------------------------------
def test_free_rates_formulas():
    I1, I3, w3, th = 2.0, 3.0, 5.0, 0.4
    phi_dot, psi_dot = free_symmetric_top_rates(I1, I3, w3, th)
    assert phi_dot == pytest.approx(I3 * w3 / (I1 * np.cos(th)), rel=1e-14)
    assert psi_dot == pytest.approx((I1 - I3) * w3 / I1, rel=1e-14)
    # omega3 = psi_dot + phi_dot cos(theta) (eq. 2.11) and phi_dot = |L| / I1
    assert psi_dot + phi_dot * np.cos(th) == pytest.approx(w3, rel=1e-14)
    Lmag = np.hypot(I3 * w3, I3 * w3 * np.tan(th))
    assert phi_dot == pytest.approx(Lmag / I1, rel=1e-14)


def test_feynman_plate_ratio():
    I1, _, I3 = disc_inertia(0.2, 0.1)
    for th in (1e-4, 0.1, 0.5):
        phi_dot, psi_dot = free_symmetric_top_rates(I1, I3, 7.0, th)
        assert psi_dot == pytest.approx(-7.0, rel=1e-14)       # eq. (3.13) holds for a disc
        assert phi_dot / abs(psi_dot) == pytest.approx(2 / np.cos(th), rel=1e-13)  # wobble : spin = 2 : 1
    th = np.linspace(0.0, 1.2, 7)
    phi_dot, psi_dot = free_symmetric_top_rates(I1, I3, 7.0, th)
    np.testing.assert_allclose(phi_dot / -psi_dot, 2 / np.cos(th), rtol=1e-13)


@pytest.mark.parametrize("moments", [disc_inertia(0.2, 0.1), solid_torus_inertia(0.5, 0.4, 0.1),
                                     (1.0, 1.0, 0.4)])
def test_free_rates_against_simulation(moments):
    I1, _, I3 = moments
    w3, th = 6.0, 0.35
    omega0, R0 = free_top_initial_state(I1, I3, w3, th)
    body = FreeRigidBody(I1, I1, I3)
    t = np.linspace(0.0, 4.0, 2001)
    tr = body.simulate(omega0, (0.0, 4.0), t_eval=t, orientation0=R0)
    L = body.angular_momentum_space(tr)
    np.testing.assert_allclose(L[:2], 0.0, atol=1e-10 * np.abs(L[2, 0]))  # L stays along e~3
    m = measure_free_top_rates(body.rotation_matrices(tr), t)
    phi_dot, psi_dot = free_symmetric_top_rates(I1, I3, w3, th)
    assert m["theta_mean"] == pytest.approx(th, abs=1e-10)
    assert m["theta_spread"] < 1e-9
    assert m["phi_dot"] == pytest.approx(phi_dot, rel=1e-9)
    assert m["psi_dot"] == pytest.approx(psi_dot, rel=1e-9)


def test_hula_hoop_ratio_and_torus_moments():
    x0, r, m = 0.4, 0.1, 0.5
    I1, I2, I3 = solid_torus_inertia(m, x0, r)
    # torus moments (report 3.19-3.20) against a direct quadrature of eq. (3.18)
    n = 48
    g, w = np.polynomial.legendre.leggauss(n)
    rr = 0.5 * r * (g + 1)
    wr = 0.5 * r * w
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    RR, A, B = np.meshgrid(rr, ang, ang, indexing="ij")
    W = wr[:, None, None] * (2 * np.pi / 64) ** 2 * RR * (x0 + RR * np.cos(A))
    x = (x0 + RR * np.cos(A)) * np.cos(B)
    y = (x0 + RR * np.cos(A)) * np.sin(B)
    z = RR * np.sin(A)
    V = W.sum()
    assert V == pytest.approx(2 * np.pi**2 * r**2 * x0, rel=1e-12)  # eq. (3.17)
    rho = m / V
    assert rho * np.sum(W * (y**2 + z**2)) == pytest.approx(I1, rel=1e-12)
    assert rho * np.sum(W * (x**2 + y**2)) == pytest.approx(I3, rel=1e-12)
    # wobble : spin ratio 2 (4 + 3k^2) / ((4 + k^2) cos theta), k = r / x0
    k, th = r / x0, 0.2
    phi_dot, psi_dot = free_symmetric_top_rates(I1, I3, 3.0, th)
    assert phi_dot / abs(psi_dot) == pytest.approx(2 * (4 + 3 * k**2) / ((4 + k**2) * np.cos(th)), rel=1e-13)
    assert phi_dot / 3.0 == pytest.approx(2 * (4 + 3 * k**2) / ((4 + 5 * k**2) * np.cos(th)), rel=1e-13)
    # thin hoop limit: exactly 2 : 1 at small angles
    J1, _, J3 = thin_hoop_inertia(1.0, 1.0)
    phi_dot, psi_dot = free_symmetric_top_rates(J1, J3, 3.0, 0.0)
    assert phi_dot / abs(psi_dot) == pytest.approx(2.0, rel=1e-14)


def test_free_rates_bad_input():
    with pytest.raises(ValueError, match="I1"):
        free_symmetric_top_rates(0.0, 1.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="I3"):
        free_symmetric_top_rates(1.0, -1.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="theta"):
        free_symmetric_top_rates(1.0, 1.0, 1.0, 3.5)
    with pytest.raises(ValueError, match="theta"):
        free_symmetric_top_rates(1.0, 1.0, 1.0, [0.1, -0.1])
    with pytest.raises(ValueError, match="pi/2"):
        free_symmetric_top_rates(1.0, 1.0, 1.0, np.pi / 2)
    with pytest.raises(ValueError, match="sign"):
        free_symmetric_top_rates(1.0, 1.0, -1.0, 0.1)


# -- heavy top: equations ------------------------------------------------------------------------
def test_lagrangian_and_equations_match_hand_derivation():
    system, s = heavy_top_lagrangian()
    t, I1, I3, Mg, g, l = s["t"], s["I1"], s["I3"], s["M"], s["g"], s["l"]
    th, ph, ps = s["theta"], s["phi"], s["psi"]
    thd, phd, psd = th.diff(t), ph.diff(t), ps.diff(t)
    L = (I1 * (thd**2 + sp.sin(th)**2 * phd**2) / 2 + I3 * (psd + sp.cos(th) * phd)**2 / 2
         - Mg * g * l * sp.cos(th))
    assert sp.simplify(system.L - L) == 0
    assert set(system.cyclic_coordinates) == {ph, ps}
    p = system.conserved_momenta
    w3 = psd + sp.cos(th) * phd
    assert sp.simplify(p[ps] - I3 * w3) == 0
    assert sp.simplify(p[ph] - (I1 * sp.sin(th)**2 * phd + I3 * w3 * sp.cos(th))) == 0
    # theta equation: I1 theta'' = I1 sin cos phi'^2 - I3 omega3 sin phi' + M g l sin
    eq_theta = system.equations[0].lhs
    hand = I1 * th.diff(t, 2) - (I1 * sp.sin(th) * sp.cos(th) * phd**2 - I3 * w3 * sp.sin(th) * phd
                                 + Mg * g * l * sp.sin(th))
    assert sp.simplify(eq_theta - hand) == 0


def test_rotated_chart_potential_matches_rotation():
    # V' = -M g l sin(theta') cos(phi') is M g l times the vertical component of e3
    rng = np.random.default_rng(0)
    C = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
    for _ in range(5):
        phi, theta, psi = rng.uniform(-3, 3), rng.uniform(0.1, 3), rng.uniform(-3, 3)
        R = euler_matrix(phi, theta, psi) @ C   # rows: body axes in space components
        assert R[2, 2] == pytest.approx(-np.sin(theta) * np.cos(phi), abs=1e-14)


def test_cubic_expansion(top):
    u, al, be, a, b = sp.symbols("u alpha beta a b")
    f = (1 - u**2) * (al - be * u) - (b - a * u)**2
    report = be * u**3 - (al + a**2) * u**2 + (2 * a * b - be) * u + (al - b**2)  # eq. (3.33)
    assert sp.expand(f - report) == 0
    th0, phd, psd, thd = 0.8, 1.5, 200.0, 0.7
    cubic = top.cubic(th0, phd, psd, thd)
    assert cubic(np.cos(th0)) == pytest.approx((np.sin(th0) * thd)**2, rel=1e-9)  # u_dot^2 = f(u)
    assert cubic(1.0) <= 0 and cubic(-1.0) <= 0


# -- heavy top: the report's table ---------------------------------------------------------------
@pytest.mark.parametrize("phi_dot0, lo, hi", REPORT_CASES)
def test_report_cases_turning_points(top, phi_dot0, lo, hi):
    th_min, th_max = top.turning_points(THETA0, phi_dot0, PSI_DOT0)
    assert th_min == pytest.approx(lo, abs=1e-4)
    assert th_max == pytest.approx(hi, abs=1e-4)
    # also against the roots of the listing's own polynomial (c3, c2, c1, c0)
    mgl = M * 9.81 * L_STEM
    p_psi = I_PSI * (PSI_DOT0 + phi_dot0 * np.cos(THETA0))
    p_phi = p_psi * np.cos(THETA0) + I0 * phi_dot0 * np.sin(THETA0)**2
    E = 0.5 * p_psi**2 / I_PSI + 0.5 * I0 * phi_dot0**2 * np.sin(THETA0)**2 + mgl * np.cos(THETA0)
    Ep = E - p_psi**2 / (2 * I_PSI)
    coeffs = [2 * I0 * mgl, -2 * I0 * Ep - p_psi**2, 2 * p_phi * p_psi - 2 * I0 * mgl, 2 * I0 * Ep - p_phi**2]
    np.testing.assert_allclose(np.array(coeffs) / I0**2, top.cubic(THETA0, phi_dot0, PSI_DOT0).coeffs,
                               rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("phi_dot0, lo, hi", REPORT_CASES)
def test_report_cases_simulation(top, phi_dot0, lo, hi):
    y0 = [THETA0, 0.0, 0.0, 0.0, phi_dot0, PSI_DOT0]
    t = np.linspace(0.0, 3.0, 6001)
    tr = top.simulate(y0, (0.0, 3.0), t_eval=t)
    assert tr.y[0].min() == pytest.approx(lo, abs=1e-4)
    assert tr.y[0].max() == pytest.approx(hi, abs=1e-4)
    E = top.energy(tr)
    p_phi, p_psi = top.conserved_momenta(tr)
    assert np.ptp(E) < 1e-9 * abs(E[0])
    assert np.ptp(p_phi) < 1e-10 and np.ptp(p_psi) < 1e-10
    # reduced energy = I1 theta_dot^2 / 2 + V_eff along the motion
    Ep = E - p_psi**2 / (2 * I_PSI)
    rhs = 0.5 * I0 * tr.y[3]**2 + top.effective_potential(tr.y[0], p_phi[0], p_psi[0])
    np.testing.assert_allclose(rhs, Ep, rtol=0, atol=1e-9)
    n = top.locus(tr)
    np.testing.assert_allclose(np.linalg.norm(n, axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(n[2], np.cos(tr.y[0]), atol=1e-12)


def test_turning_points_against_simulation_other_parameters():
    rng = np.random.default_rng(0)
    for _ in range(4):
        top = HeavySymmetricTop(rng.uniform(0.01, 0.03), rng.uniform(0.002, 0.008), rng.uniform(0.2, 1.0),
                                rng.uniform(0.03, 0.1))
        th0, phd, psd, thd = rng.uniform(0.4, 2.4), rng.uniform(-3, 3), rng.uniform(20, 80), rng.uniform(-2, 2)
        lo, hi = top.turning_points(th0, phd, psd, thd)
        assert lo <= th0 <= hi
        tr = top.simulate([th0, 0, 0, thd, phd, psd], (0.0, 4.0), t_eval=np.linspace(0, 4, 8001))
        assert tr.y[0].min() == pytest.approx(lo, abs=2e-4)
        assert tr.y[0].max() == pytest.approx(hi, abs=2e-4)


def test_steady_precession_double_root(top):
    # slow steady precession: theta_ddot = 0 at theta0 with theta_dot = 0
    th0, psd = 1.0, PSI_DOT0
    w3 = psd  # solve I1 s c phi^2 - I3 w3 s phi + mgl s = 0 for the slow root (omega3 fixed)
    A, B, Cc = I0 * np.cos(th0), -I_PSI * w3, top.mgl
    phd = (-B - np.sqrt(B * B - 4 * A * Cc)) / (2 * A)
    psd0 = w3 - phd * np.cos(th0)
    lo, hi = top.turning_points(th0, phd, psd0)
    assert lo == pytest.approx(th0, abs=1e-6) and hi == pytest.approx(th0, abs=1e-6)
    assert np.allclose(top.rhs(0.0, [th0, 0, 0, 0, phd, psd0])[3], 0.0, atol=1e-9)


# -- sleeping top --------------------------------------------------------------------------------
def test_sleeping_top_threshold(top):
    wc = top.critical_spin
    assert wc == pytest.approx(np.sqrt(4 * I0 * top.mgl / I_PSI**2), rel=1e-14)
    assert top.sleeping_top_stable(1.01 * wc) and top.sleeping_top_stable(-1.01 * wc)
    assert not top.sleeping_top_stable(0.99 * wc)
    assert top.sleeping_top_stable(PSI_DOT0)  # the report's spin is just above the threshold
    assert top.turning_points(0.0, 0.0, 1.1 * wc) == (0.0, 0.0)
    lo, hi = top.turning_points(0.0, 0.0, 0.9 * wc)
    a2_over_beta = (I_PSI * 0.9 * wc / I0)**2 / (2 * top.mgl / I0)
    assert hi == pytest.approx(np.arccos(a2_over_beta - 1), rel=1e-12)


@pytest.mark.parametrize("factor, stays_up", [(1.15, True), (0.85, False)])
def test_sleeping_top_simulation_both_sides(top, factor, stays_up):
    w = factor * top.critical_spin
    y0 = [0.0, 0.0, 0.0, 0.02, 0.0, w]   # upright, a small kick: theta = 0 is the singular point
    tr = top.simulate(y0, (0.0, 3.0), t_eval=np.linspace(0, 3, 1501))
    assert tr.y[0, 0] == 0.0
    E = top.energy(tr)
    assert np.ptp(E) < 1e-9 * abs(E[0])
    lo, hi = top.turning_points(0.0, 0.0, w, 0.02)
    assert tr.y[0].max() == pytest.approx(hi, abs=2e-4)
    if stays_up:
        assert tr.y[0].max() < 0.02
    else:
        assert tr.y[0].max() > 0.5


def test_simulate_through_vertical_matches_euler_chart(top):
    # the chart switches several times; the plain Euler-angle integration is still valid here
    y0 = [0.5, 0.3, 0.2, -8.0, 2.0, 300.0]
    t = np.linspace(0, 2, 2001)
    a = top.simulate(y0, (0, 2), t_eval=t)
    b = top.numeric.simulate(y0, (0, 2), t_eval=t)
    assert len(a.info["charts"]) > 2
    np.testing.assert_allclose(a.y, b.y, atol=1e-6)
    a2 = top.simulate(y0, (0, 2))
    assert np.all(np.diff(a2.t) > 0)


# -- bad input -----------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, name", [(dict(I1=0.0), "I1"), (dict(I3=-1.0), "I3"), (dict(M=0.0), "M"),
                                          (dict(l=-0.1), "l"), (dict(g=0.0), "g")])
def test_heavy_top_bad_parameters(kwargs, name):
    args = dict(I1=I0, I3=I_PSI, M=M, l=L_STEM)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        HeavySymmetricTop(**args)


def test_heavy_top_bad_theta(top):
    with pytest.raises(ValueError, match="theta0"):
        top.turning_points(-0.1, 0.0, 10.0)
    with pytest.raises(ValueError, match="theta0"):
        top.turning_points(3.2, 0.0, 10.0)
    with pytest.raises(ValueError, match="theta"):
        top.simulate([4.0, 0, 0, 0, 0, 10.0], (0, 1))
    with pytest.raises(ValueError, match="omega3"):
        top.sleeping_top_stable(np.nan)


def test_turning_points_at_the_poles(top):
    # hanging top (theta0 = pi) is a stable equilibrium
    assert top.turning_points(np.pi, 0.0, 50.0) == (np.pi, np.pi)
    # upright start with a kick: theta_min = 0, theta_max from the cubic, confirmed by simulation
    lo, hi = top.turning_points(0.0, 0.0, 400.0, theta_dot0=0.5)
    assert lo == 0.0 and 0.0 < hi < np.pi
    tr = top.simulate([0.0, 0.0, 0.0, 0.5, 0.0, 400.0], (0.0, 1.0), t_eval=np.linspace(0, 1, 4001))
    assert tr.y[0].max() == pytest.approx(hi, abs=2e-4)


def test_explore_heavy_top_updates_in_place():
    from mechanics.widgets import explore_heavy_top

    ex = explore_heavy_top()
    assert ex.n_updates == 1 and ex.message.value == ""
    fig_before = id(ex.figure)
    line = ex.figure.axes[2].lines[0]
    before = np.array(line.get_ydata()).copy()
    ex.controls["phi_dot0"].value = 3.0
    assert ex.n_updates == 2 and id(ex.figure) == fig_before
    after = np.array(line.get_ydata())
    assert not np.allclose(before, after)
    assert after.max() == pytest.approx(1.1993, abs=1e-3)


def test_effective_potential_bad_theta(top):
    with pytest.raises(ValueError, match="theta"):
        top.effective_potential([0.5, 3.5], 0.01, 0.02)
    # at the pole V_eff is finite only when p_phi = p_psi (the numerator vanishes)
    assert top.effective_potential(0.0, 0.02, 0.02) == pytest.approx(top.mgl)
    assert np.isinf(top.effective_potential(0.0, 0.01, 0.02))


@pytest.mark.parametrize("phi_dot0", [3.0, -3.0, 0.0])
def test_nutation_period_against_simulation(top, phi_dot0):
    T = top.nutation_period(THETA0, phi_dot0, PSI_DOT0)
    tr = top.simulate([THETA0, 0, 0, 0, phi_dot0, PSI_DOT0], (0.0, 6 * T), t_eval=np.linspace(0, 6 * T, 12001))
    th, t, dt = tr.y[0], tr.t, tr.t[1] - tr.t[0]
    k = np.where((th[1:-1] > th[:-2]) & (th[1:-1] >= th[2:]))[0] + 1
    t_max = t[k] + 0.5 * (th[k - 1] - th[k + 1]) / (th[k - 1] - 2 * th[k] + th[k + 1]) * dt
    assert np.mean(np.diff(t_max)) == pytest.approx(T, rel=1e-6)
    # fast-top limit 2 pi I1 / (I3 omega3) at a much higher spin
    w = 100 * PSI_DOT0
    assert top.nutation_period(THETA0, 0.0, w) == pytest.approx(2 * np.pi * I0 / (I_PSI * w), rel=1e-3)
    with pytest.raises(ValueError, match="equilibrium"):
        top.nutation_period(0.0, 0.0, 2 * top.critical_spin)


# -- toss and simulated_period ---------------------------------------------------------------
def test_toss_plate_rates_match_formulas():
    """A tossed disc: wobble, spin and medallion rates in the frame of L against the closed forms."""
    I1, _, I3 = disc_inertia(0.3, 0.12)
    plate = FreeRigidBody(I1, I1, I3)
    res = toss(plate, [0.9, -0.6, 12.0])
    pd, sd = free_symmetric_top_rates(I1, I3, res["omega3"], res["theta_mean"])
    assert res["theta_spread"] < 1e-9
    assert res["phi_dot"] == pytest.approx(pd, abs=1e-7)
    assert res["psi_dot"] == pytest.approx(sd, abs=1e-7) and sd == pytest.approx(-12.0)
    # tilt from |omega_perp|: tan(theta) = I1 |omega_perp| / (I3 omega3)
    assert res["theta_mean"] == pytest.approx(np.arctan2(I1 * np.hypot(0.9, 0.6), I3 * 12.0), abs=1e-10)
    # the medallion seen from the ground turns at phi_dot + psi_dot on average
    assert res["medallion"] == pytest.approx(pd + sd, abs=1e-3)
    # L is the body's angular momentum, fixed in space; the L frame puts it on the third axis
    assert np.linalg.norm(res["L"]) == pytest.approx(np.linalg.norm([I1 * 0.9, -I1 * 0.6, I3 * 12.0]))
    assert res["rotations"].shape == (4001, 3, 3) and res["t"][-1] == 4.0


def test_toss_independent_of_the_initial_orientation():
    """Rates do not depend on how L lies in space (the L frame is built from the simulation)."""
    J1, _, J3 = solid_torus_inertia(1.0, 1.0, 0.5)
    body = FreeRigidBody(J1, J1, J3)
    omega0, R0 = free_top_initial_state(J1, J3, 3.0, 0.3)
    a = toss(body, omega0, t_end=6.0, n=6001, orientation0=R0)
    b = toss(body, omega0, t_end=6.0, n=6001, orientation0=euler_matrix(0.4, 1.3, -0.8))
    for key in ("phi_dot", "psi_dot", "theta_mean", "medallion"):
        assert a[key] == pytest.approx(b[key], abs=1e-8)
    assert a["theta_mean"] == pytest.approx(0.3, abs=1e-10)


def test_toss_bad_input():
    plate = FreeRigidBody(1.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="t_end"):
        toss(plate, [0.1, 0.0, 3.0], t_end=0.0)
    with pytest.raises(ValueError, match="n must"):
        toss(plate, [0.1, 0.0, 3.0], n=5)
    with pytest.raises(ValueError, match="omega0"):
        toss(plate, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="one turn of psi"):     # psi_dot = -3 rad/s: a turn takes 2.1 s
        toss(plate, [0.1, 0.0, 3.0], t_end=1.0, n=1001)


@pytest.mark.parametrize("phi_dot0, psi_dot0", [(3.0, PSI_DOT0), (0.0, PSI_DOT0), (0.0, 10 * PSI_DOT0)])
def test_simulated_period_matches_elliptic_formula(top, phi_dot0, psi_dot0):
    T = top.nutation_period(THETA0, phi_dot0, psi_dot0)
    T_sim = simulated_period(top, [THETA0, 0, 0, 0, phi_dot0, psi_dot0], 8 * T)
    assert T_sim == pytest.approx(T, rel=1e-6)


def test_simulated_period_reference_values(top):
    """Case (c) of the report's top: T = 0.40515 s; at three times the spin 0.12726 s, near 2 pi I1/(I3 omega3)."""
    T = simulated_period(top, [THETA0, 0, 0, 0, 0.0, PSI_DOT0], 3.3)
    assert T == pytest.approx(0.40515, abs=2e-5)
    w = 3 * PSI_DOT0
    T_fast = simulated_period(top, [THETA0, 0, 0, 0, 0.0, w], 1.0)
    assert T_fast == pytest.approx(0.12726, abs=2e-5)
    assert T_fast == pytest.approx(2 * np.pi * I0 / (I_PSI * w), rel=0.03)


def test_simulated_period_bad_input(top):
    y0 = [THETA0, 0, 0, 0, 0.0, PSI_DOT0]
    with pytest.raises(ValueError, match="t_end"):
        simulated_period(top, y0, -1.0)
    with pytest.raises(ValueError, match="two maxima"):          # a period is 0.405 s
        simulated_period(top, y0, 0.5, n=2001)
    with pytest.raises(ValueError, match="n must"):
        simulated_period(top, y0, 1.0, n=3)


from hypothesis import given, strategies as st  # noqa: E402


@given(theta0=st.floats(0.05, 3.09), phi_dot0=st.floats(-20, 20), psi_dot0=st.floats(-500, 500),
       theta_dot0=st.floats(-5, 5), I3=st.floats(1e-5, 2e-3))
def test_turning_points_are_roots_bracketing_the_start(theta0, phi_dot0, psi_dot0, theta_dot0, I3):
    top = HeavySymmetricTop(I0, I3, M, L_STEM)
    lo, hi = top.turning_points(theta0, phi_dot0, psi_dot0, theta_dot0)
    assert 0.0 <= lo <= theta0 + 1e-9 and theta0 - 1e-9 <= hi <= np.pi
    f = top.cubic(theta0, phi_dot0, psi_dot0, theta_dot0)
    scale = max(np.abs(f.coeffs).max(), 1.0)
    for th in (lo, hi):
        assert abs(f(np.cos(th))) <= 1e-9 * scale
    u = np.linspace(np.cos(hi), np.cos(lo), 7)[1:-1]
    assert np.all(f(u) >= -1e-9 * scale)     # motion allowed between the turning points
