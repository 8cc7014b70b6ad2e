"""Tests of canonical transformations and action-angle variables (mechanics.hamiltonian).

``is_canonical`` is checked on transformations whose brackets are worked out by hand (the
oscillator's action-angle pair, point transformations, a linear mixing of two degrees of
freedom) and on ones that fail. ``action_variable`` and ``orbit_frequency`` are checked against
closed forms: the oscillator's ``J = E / omega``, the pendulum's elliptic-integral formulas
(libration and rotation, near the bottom, at mid-amplitude and close to the separatrix), the
radial action of the Kepler problem, and against a simulated period.
"""

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad
from scipy.special import ellipe, ellipk

from mechanics import HamiltonianSystem, is_canonical, legendre_transform, LagrangianSystem
from mechanics.hamiltonian import action_variable, orbit_frequency, pendulum_period

q, p = sp.symbols("q p", real=True)
q1, q2, p1, p2 = sp.symbols("q1 q2 p1 p2", real=True)
m, w, g, l = sp.symbols("m omega g l", positive=True)


# ------------------------------------------------------------------------------- is_canonical
def test_oscillator_action_angle_variables_are_canonical():
    # phi = atan(m w q / p), J = (p^2 + m^2 w^2 q^2) / (2 m w): {phi, J} = 1 by hand
    phi = sp.atan(m * w * q / p)
    J = (p ** 2 + m ** 2 * w ** 2 * q ** 2) / (2 * m * w)
    assert is_canonical(phi, J, [q], [p]) is True
    assert is_canonical([phi], [J], [q], [p]) is True
    # the inverse map, in (phi, J) as the old variables: x = sqrt(2J/(m w)) sin(phi), p_x = sqrt(2 J m w) cos(phi)
    ph, Jv = sp.symbols("phi J", positive=True)
    assert is_canonical(sp.sqrt(2 * Jv / (m * w)) * sp.sin(ph), sp.sqrt(2 * Jv * m * w) * sp.cos(ph), [ph], [Jv])
    # without the 2 under the first root the bracket is 1/sqrt(2)
    assert not is_canonical(sp.sqrt(Jv / (m * w)) * sp.sin(ph), sp.sqrt(2 * Jv * m * w) * sp.cos(ph), [ph], [Jv])


def test_simple_canonical_and_non_canonical_maps():
    assert is_canonical(p, -q, [q], [p]) and not is_canonical(p, q, [q], [p])      # {p, q} = -1
    assert not is_canonical(q, 2 * p, [q], [p])                                     # {q, 2p} = 2
    assert is_canonical(2 * q, p / 2, [q], [p])
    assert is_canonical(q ** 2, p / (2 * q), [q], [p])                               # a point transformation
    assert is_canonical(sp.log(p), -q * p, [q], [p])                                # {log p, -q p} = 1
    assert is_canonical(q, p + sp.cos(q), [q], [p])                                 # p shifted by a gradient
    assert is_canonical(q + p ** 2, p, [q], [p])                                    # {q + p^2, p} = 1
    assert not is_canonical(q * p, p, [q], [p])                                     # {q p, p} = p


def test_two_degrees_of_freedom():
    Q = [q1 + q2, q1 - q2]
    P = [(p1 + p2) / 2, (p1 - p2) / 2]
    assert is_canonical(Q, P, [q1, q2], [p1, p2])
    assert not is_canonical(Q, [p1 + p2, p1 - p2], [q1, q2], [p1, p2])              # {Q_i, P_i} = 2
    assert not is_canonical([q1, p1], [q2, p2], [q1, q2], [p1, p2])                 # {Q_1, Q_2} = {q1, p1} = 1
    assert not is_canonical([q1, q2], [p1 + q2, p2 + q1 ** 2], [q1, q2], [p1, p2])  # {P_1, P_2} = 2 q1 - 1
    assert is_canonical([q1, q2], [p1 + q2, p2 + q1], [q1, q2], [p1, p2])           # {P_1, P_2} = 1 - 1 = 0
    # polar coordinates of the plane: Q = (r, theta), P = (p_r, p_theta) from (x, y, p_x, p_y)
    x, y, px, py = sp.symbols("x y p_x p_y", real=True)
    r = sp.sqrt(x ** 2 + y ** 2)
    assert is_canonical([r, sp.atan2(y, x)], [(x * px + y * py) / r, x * py - y * px], [x, y], [px, py])


def test_is_canonical_bad_input():
    with pytest.raises(ValueError, match="Q must hold one expression per degree of freedom"):
        is_canonical([q1], [p1, p2], [q1, q2], [p1, p2])
    with pytest.raises(ValueError, match="P must hold"):
        is_canonical([q1, q2], [p1], [q1, q2], [p1, p2])
    with pytest.raises(ValueError, match="Q must be sympy expressions"):
        is_canonical([object()], [p], [q], [p])
    with pytest.raises(ValueError, match="coordinates and momenta must pair up"):
        is_canonical(q, p, [q, q1], [p])
    with pytest.raises(ValueError, match="coordinates must be sympy Symbols"):
        is_canonical(q, p, [sp.Function("q")(sp.Symbol("t"))], [p])
    with pytest.raises(ValueError, match="both a coordinate and a momentum"):
        is_canonical(q, p, [q], [q])


# --------------------------------------------------------------- oscillator: J = E / omega
def oscillator():
    return HamiltonianSystem(p ** 2 / (2 * m) + m * w ** 2 * q ** 2 / 2, [q], [p])


@pytest.mark.parametrize("E", [1e-4, 0.37, 2.0, 55.0])
def test_oscillator_action_is_energy_over_omega(E):
    osc = oscillator()
    values = {m: 0.7, w: 2.3}
    assert action_variable(osc, E, values) == pytest.approx(E / 2.3, rel=1e-10)
    assert orbit_frequency(osc, E, values) == pytest.approx(2.3, rel=1e-9)
    num = osc.to_numeric(values)                              # its numeric form carries the values
    assert action_variable(num, E) == pytest.approx(E / 2.3, rel=1e-10)


def test_well_away_from_zero_and_the_choice_of_well():
    # the oscillator centred at q = 3: descending from q = 0 finds it
    osc = HamiltonianSystem(p ** 2 / 2 + 4 * (q - 3) ** 2 / 2, [q], [p])
    assert action_variable(osc, 1.0) == pytest.approx(0.5, rel=1e-10)
    assert orbit_frequency(osc, 1.0) == pytest.approx(2.0, rel=1e-9)
    # double well V = (q^2 - 1)^2: q = 0 is the barrier top; below it each well has the same J
    dw = HamiltonianSystem(p ** 2 / 2 + (q ** 2 - 1) ** 2, [q], [p])

    def J_ref(E, lo, hi):       # independent: closed-form turning points, plain quad
        f = lambda x: np.sqrt(max(2 * (E - (x * x - 1) ** 2), 0.0))
        return quad(f, lo, hi, limit=200, epsabs=0, epsrel=1e-12)[0] / np.pi

    E = 0.5
    inner, outer = np.sqrt(1 - np.sqrt(E)), np.sqrt(1 + np.sqrt(E))
    J_right = action_variable(dw, E)
    assert J_right == pytest.approx(J_ref(E, inner, outer), rel=1e-8)
    assert action_variable(dw, E, q0=-0.9) == pytest.approx(J_right, rel=1e-10)
    # above the barrier one libration encloses both wells
    E = 1.5
    assert action_variable(dw, E) == pytest.approx(J_ref(E, -np.sqrt(1 + np.sqrt(E)), np.sqrt(1 + np.sqrt(E))),
                                                   rel=1e-8)
    # small oscillations at the bottom of a well: V'' = 8, omega = sqrt(8)
    assert orbit_frequency(dw, 1e-4) == pytest.approx(np.sqrt(8.0), rel=1e-3)


def test_a_momentum_shift_keeps_the_area():
    # H = (p - A(q))^2 / 2 + q^2 / 2: the orbit is the oscillator's circle sheared in p, same area J = E
    H = HamiltonianSystem((p - sp.sin(q) - q ** 3 / 3) ** 2 / 2 + q ** 2 / 2, [q], [p])
    for E in (0.3, 2.0):
        assert action_variable(H, E) == pytest.approx(E, rel=1e-10)
        assert orbit_frequency(H, E) == pytest.approx(1.0, rel=1e-9)


# ------------------------------------------------------------------- the pendulum (elliptic)
PEND = dict(m=0.8, g=9.81, l=0.6)


def pendulum():
    th = sp.Function("theta")(sp.Symbol("t"))
    t = sp.Symbol("t")
    L = m * l ** 2 * th.diff(t) ** 2 / 2 + m * g * l * sp.cos(th)
    return legendre_transform(LagrangianSystem(L, [th], t))


def pendulum_libration(k):
    """J and omega at k = sin(theta_0/2) < 1 (E = -m g l + 2 m g l k^2)."""
    M, G, Lg = PEND["m"], PEND["g"], PEND["l"]
    J = 8 / np.pi * np.sqrt(M ** 2 * G * Lg ** 3) * (ellipe(k * k) - (1 - k * k) * ellipk(k * k))
    return J, np.pi * np.sqrt(G / Lg) / (2 * ellipk(k * k))


def pendulum_rotation(k):
    """J and omega at k^2 = (E + m g l) / (2 m g l) > 1."""
    M, G, Lg = PEND["m"], PEND["g"], PEND["l"]
    J = 4 / np.pi * np.sqrt(M ** 2 * G * Lg ** 3) * k * ellipe(1 / k ** 2)
    T = 2 / (np.sqrt(G / Lg) * k) * ellipk(1 / k ** 2)
    return J, 2 * np.pi / T


def energy_of(k):
    mgl = PEND["m"] * PEND["g"] * PEND["l"]
    return -mgl + 2 * mgl * k * k


@pytest.mark.parametrize("k", [0.01, 0.1, 0.5, np.sin(np.pi / 4), 0.9, 0.99, 0.9999])
def test_pendulum_libration_against_elliptic_integrals(k):
    H = pendulum()
    J, omega = pendulum_libration(k)
    assert action_variable(H, energy_of(k), PEND) == pytest.approx(J, rel=1e-9)
    assert orbit_frequency(H, energy_of(k), PEND) == pytest.approx(omega, rel=1e-9)
    amplitude = 2 * np.arcsin(k)
    assert 2 * np.pi / orbit_frequency(H, energy_of(k), PEND) == pytest.approx(
        pendulum_period(amplitude, g=PEND["g"], l=PEND["l"]), rel=1e-9)


@pytest.mark.parametrize("k", [1.0001, 1.01, 1.5, 4.0])
def test_pendulum_rotation_against_elliptic_integrals(k):
    H = pendulum()
    J, omega = pendulum_rotation(k)
    assert action_variable(H, energy_of(k), PEND) == pytest.approx(J, rel=1e-9)
    assert orbit_frequency(H, energy_of(k), PEND) == pytest.approx(omega, rel=1e-9)


def test_pendulum_near_the_bottom_and_the_separatrix_limits():
    H = pendulum()
    M, G, Lg = PEND["m"], PEND["g"], PEND["l"]
    w0, mgl = np.sqrt(G / Lg), M * G * Lg
    dE = 1e-5 * mgl
    assert action_variable(H, -mgl + dE, PEND) == pytest.approx(dE / w0, rel=1e-5)    # J -> (E - E_min)/omega_0
    assert orbit_frequency(H, -mgl + dE, PEND) == pytest.approx(w0, rel=1e-5)
    # the separatrix: J -> 8 sqrt(m^2 g l^3)/pi inside, half of it outside; omega -> 0 on both sides
    Js = 8 / np.pi * np.sqrt(M ** 2 * G * Lg ** 3)
    assert action_variable(H, mgl * (1 - 1e-9), PEND) == pytest.approx(Js, rel=1e-7)
    assert action_variable(H, mgl * (1 + 1e-9), PEND) == pytest.approx(Js / 2, rel=1e-7)
    assert orbit_frequency(H, mgl * (1 - 1e-9), PEND) < 0.15 * w0
    k = np.sqrt(1 - 0.5e-6)                                                           # E = m g l (1 - 1e-6)
    assert orbit_frequency(H, energy_of(k), PEND) == pytest.approx(pendulum_libration(k)[1], rel=1e-7)
    assert action_variable(H, energy_of(k), PEND) == pytest.approx(pendulum_libration(k)[0], rel=1e-9)


def test_dJ_dE_is_one_over_omega():
    H = pendulum()
    for E in (energy_of(0.3), energy_of(0.95), energy_of(1.3)):
        h = 1e-5 * PEND["m"] * PEND["g"] * PEND["l"]
        dJdE = (action_variable(H, E + h, PEND) - action_variable(H, E - h, PEND)) / (2 * h)
        assert dJdE == pytest.approx(1 / orbit_frequency(H, E, PEND), rel=1e-6)


def test_frequency_matches_a_simulated_period():
    H = pendulum()
    num = H.to_numeric(PEND)
    theta0 = 2.5
    E = float(num.energy([theta0, 0.0]))
    T = 2 * np.pi / orbit_frequency(H, E, PEND)
    tr = num.simulate([theta0, 0.0], (0.0, 3.2 * T), t_eval=np.linspace(0.0, 3.2 * T, 6001), rtol=1e-11, atol=1e-12)
    pth = tr.y[1]
    i = np.nonzero((pth[:-1] < 0) & (pth[1:] >= 0))[0]   # p_theta up-crossings: once a period
    tc = tr.t[i] - pth[i] * (tr.t[i + 1] - tr.t[i]) / (pth[i + 1] - pth[i])
    assert np.diff(tc).mean() == pytest.approx(T, rel=1e-6)


# --------------------------------------------------------------- Kepler: the radial action
def test_kepler_radial_action_and_frequency():
    r, pr = sp.symbols("r p_r", positive=True)
    mu, kk, Lz = 1.3, 2.0, 0.9
    H = HamiltonianSystem(pr ** 2 / (2 * mu) + Lz ** 2 / (2 * mu * r ** 2) - kk / r, [r], [pr])
    r_circ = Lz ** 2 / (mu * kk)
    for E in (-0.9 * mu * kk ** 2 / (2 * Lz ** 2), -1.0, -0.2):
        # J_r = k sqrt(m / (2|E|)) - L; T = 2 pi sqrt(m a^3 / k), a = k / (2|E|)
        assert action_variable(H, E, q0=r_circ) == pytest.approx(kk * np.sqrt(mu / (2 * abs(E))) - Lz, rel=1e-9)
        a = kk / (2 * abs(E))
        assert orbit_frequency(H, E, q0=r_circ) == pytest.approx(np.sqrt(kk / (mu * a ** 3)), rel=1e-9)
    with pytest.raises(ValueError, match="q0: H is not finite at q = 0"):
        action_variable(H, -1.0)
    with pytest.raises(ValueError, match="no bounded motion"):
        action_variable(H, 0.1, q0=r_circ)                 # E > 0: the orbit escapes


# ------------------------------------------------------------------------------- bad input
def test_action_variable_bad_input():
    osc = oscillator()
    vals = {m: 1.0, w: 1.0}
    two = HamiltonianSystem((p1 ** 2 + p2 ** 2) / 2 + (q1 ** 2 + q2 ** 2) / 2, [q1, q2], [p1, p2])
    with pytest.raises(ValueError, match="one degree of freedom, got 2"):
        action_variable(two, 1.0)
    with pytest.raises(ValueError, match="one degree of freedom, got 2"):
        orbit_frequency(two, 1.0)
    with pytest.raises(ValueError, match="system must be a HamiltonianSystem"):
        action_variable(p ** 2 / 2, 1.0)
    with pytest.raises(ValueError, match="energy must be finite"):
        action_variable(osc, np.nan, vals)
    with pytest.raises(ValueError, match="energy must be a real number"):
        action_variable(osc, "high", vals)
    with pytest.raises(ValueError, match="not above the bottom of the well"):
        action_variable(osc, -1.0, vals)
    with pytest.raises(ValueError, match="not above the bottom of the well"):
        orbit_frequency(osc, 0.0, vals)
    with pytest.raises(ValueError, match="parameters left without values"):
        action_variable(osc, 1.0, {m: 1.0})
    with pytest.raises(ValueError, match="unknown parameter"):
        action_variable(osc, 1.0, {m: 1.0, w: 1.0, "k": 2.0})
    with pytest.raises(ValueError, match="no motion passes through q0"):
        action_variable(osc, 1.0, vals, q0=5.0)
    with pytest.raises(ValueError, match="q0 must be finite"):
        action_variable(osc, 1.0, vals, q0=np.inf)
    with pytest.raises(ValueError, match="quadratic in the momentum"):
        action_variable(HamiltonianSystem(sp.sqrt(p ** 2 + 1) + q ** 2, [q], [p]), 2.0)
    with pytest.raises(ValueError, match="quadratic in the momentum"):
        action_variable(HamiltonianSystem(p ** 4 + q ** 2, [q], [p]), 2.0)
    with pytest.raises(ValueError, match="quadratic in the momentum"):
        action_variable(HamiltonianSystem(p + q ** 2, [q], [p]), 2.0)
    t = sp.Symbol("t")
    with pytest.raises(ValueError, match="depends explicitly on t"):
        action_variable(HamiltonianSystem(p ** 2 / 2 + (1 + t) * q ** 2 / 2, [q], [p], t=t), 1.0)
    with pytest.raises(ValueError, match="must be positive"):
        action_variable(HamiltonianSystem(-p ** 2 / 2 - q ** 2 / 2, [q], [p]), -1.0, q0=0.5)


def test_is_canonical_undecidable_bracket_is_a_clear_error():
    # Abs and sign: {Q, P} = sign(q)^2, which simplify leaves and the numeric test cannot evaluate
    with pytest.raises(ValueError, match="cannot decide whether the bracket"):
        is_canonical(sp.Abs(q), p * sp.sign(q), [q], [p])


def test_energy_at_the_bottom_of_a_well_within_rounding():
    pend = HamiltonianSystem(p ** 2 / 2 - sp.cos(q), [q], [p])          # min H = -1, omega_0 = 1
    k2 = 0.5e-7                                                          # E = -1 + 1e-7
    assert orbit_frequency(pend, -1 + 1e-7) == pytest.approx(np.pi / (2 * ellipk(k2)), rel=1e-4)
    assert action_variable(pend, -1 + 1e-7) == pytest.approx(
        8 / np.pi * (ellipe(k2) - (1 - k2) * ellipk(k2)), rel=1e-6)
    for E in (-1 + 1e-10, -1 + 1e-12):                                  # E - H is rounding noise there
        with pytest.raises(ValueError, match="bottom of the well"):
            action_variable(pend, E)
        with pytest.raises(ValueError, match="bottom of the well"):
            orbit_frequency(pend, E)
    osc = HamiltonianSystem(p ** 2 / 2 + q ** 2 / 2, [q], [p])           # min H = 0: no rounding, any E > 0
    assert action_variable(osc, 1e-14) == pytest.approx(1e-14, rel=1e-10)


def test_no_bounded_motion():
    # the inverted oscillator: V = -q^2/2 has no minimum
    with pytest.raises(ValueError, match="no minimum"):
        action_variable(HamiltonianSystem(p ** 2 / 2 - q ** 2 / 2, [q], [p]), 1.0)
    # a cubic well: above its barrier the particle escapes to -infinity
    cubic = HamiltonianSystem(p ** 2 / 2 + q ** 2 / 2 + q ** 3 / 3, [q], [p])      # barrier 1/6 at q = -1
    assert action_variable(cubic, 0.1) > 0
    with pytest.raises(ValueError, match="runs away to -infinity"):
        action_variable(cubic, 0.2)
    # the pendulum exactly on its separatrix
    pend = HamiltonianSystem(p ** 2 / 2 - sp.cos(q), [q], [p])
    with pytest.raises(ValueError, match="separatrix"):
        orbit_frequency(pend, 1.0)
    # an attractive singularity on the way: V = -1/(q - 2)^2 near q = 2
    with pytest.raises(ValueError, match="singular"):
        action_variable(HamiltonianSystem(p ** 2 / 2 + q ** 2 - 1 / (q - 2) ** 2, [q], [p]), 50.0, q0=-0.5)


def test_double_well_separatrix_is_refused_and_the_energies_around_it_are_not():
    """H = p^2/2 + q^4/4 - q^2/2: at E = 0 (the barrier top at q = 0) the motion is the separatrix, a
    figure eight of infinite period; just below, one lobe; just above, the orbit around both wells."""
    q, p = sp.symbols("q p")
    system = HamiltonianSystem(p**2 / 2 + q**4 / 4 - q**2 / 2, [q], [p])
    with pytest.raises(ValueError, match="separatrix"):
        action_variable(system, 0.0)
    with pytest.raises(ValueError, match="separatrix"):
        action_variable(system, 0.0, q0=-1.0)
    # the separatrix's lobe has area 2 * 2 sqrt(2)/3 = (4/3) sqrt(2) ... per lobe (1/2 pi) of it:
    lobe = 2 * sp.integrate(sp.sqrt(2 * (q**2 / 2 - q**4 / 4)), (q, 0, sp.sqrt(2))) / (2 * sp.pi)
    assert abs(action_variable(system, -1e-9) - float(lobe)) < 1e-6
    assert abs(action_variable(system, +1e-9) - 2 * float(lobe)) < 1e-6
