"""mechanics.orbits and mechanics.measure.turning_points: Kepler elements, apsidal angles, apsides measured.

Exact cases: circular, elliptic, parabolic, hyperbolic and radial Kepler orbits (elements by hand); the
apsidal angle pi of V = -k/r, pi/2 of the isotropic oscillator, pi / sqrt(1 + 2 m alpha / L^2) of
V = -k/r + alpha/r^2; the same angle measured on simulated orbits in polar and Cartesian coordinates.
"""

import math

import numpy as np
import pytest
import sympy as sp

import mechanics
from mechanics import LagrangianSystem, Trajectory, central_force_lagrangian
from mechanics.measure import turning_points
from mechanics.orbits import OrbitalElements, apsidal_angle, measured_apsidal_angles, orbital_elements

R = sp.Symbol("r", positive=True)


# --- orbital_elements ---------------------------------------------------------------------------------

def test_circular_orbit():
    mu, a = 3.986e14, 7.0e6                                   # low Earth orbit
    v = math.sqrt(mu / a)
    el = orbital_elements([a, 0.0, 0.0], [0.0, v, 0.0], mu)
    assert isinstance(el, OrbitalElements)
    assert el.a == pytest.approx(a, rel=1e-12) and el.e < 1e-12
    assert el.energy == pytest.approx(-mu / (2 * a), rel=1e-12)
    assert el.period == pytest.approx(2 * math.pi * math.sqrt(a**3 / mu), rel=1e-12)
    assert el.periapsis == pytest.approx(a, rel=1e-12)
    np.testing.assert_allclose(el.angular_momentum, [0.0, 0.0, a * v], rtol=1e-14)
    assert np.linalg.norm(el.runge_lenz) < 1e-12 * mu
    with pytest.raises(ValueError):                          # read-only vectors: the record stays as computed
        el.angular_momentum[2] = 0.0


def test_ellipse_from_periapsis_by_hand():
    # at periapsis q = 1 with speed v: e = q v^2 / mu - 1, a = q / (1 - e), apoapsis q (1 + e) / (1 - e)
    mu, q, v = 2.0, 1.0, 1.8
    e = q * v**2 / mu - 1
    el = orbital_elements([0.0, q], [-v, 0.0], mu)            # 2-vectors: counterclockwise, periapsis on +y
    assert el.e == pytest.approx(e, rel=1e-13)
    assert el.a == pytest.approx(q / (1 - e), rel=1e-13)
    assert el.periapsis == pytest.approx(q, rel=1e-13)
    assert el.period == pytest.approx(2 * math.pi * math.sqrt(el.a**3 / mu), rel=1e-13)
    assert el.runge_lenz.shape == (2,) and el.angular_momentum.shape == (3,)
    np.testing.assert_allclose(el.angular_momentum, [0.0, 0.0, q * v], rtol=1e-14)
    np.testing.assert_allclose(el.runge_lenz, [0.0, mu * e], rtol=1e-13, atol=1e-15)   # points at periapsis


def test_the_elements_are_the_same_all_along_the_ellipse():
    """The conic through any point of one Kepler ellipse (position and velocity from the exact solution)."""
    mu, a, e = 1.0, 2.0, 0.6
    p = a * (1 - e**2)
    h = math.sqrt(mu * p)
    for f in np.linspace(0.0, 2 * math.pi, 7):               # true anomaly
        r = p / (1 + e * math.cos(f))
        pos = r * np.array([math.cos(f), math.sin(f), 0.0])
        vel = mu / h * np.array([-math.sin(f), e + math.cos(f), 0.0])
        el = orbital_elements(pos, vel, mu)
        assert el.a == pytest.approx(a, rel=1e-12) and el.e == pytest.approx(e, rel=1e-12)
        np.testing.assert_allclose(el.runge_lenz, [mu * e, 0.0, 0.0], atol=1e-12)
        assert el.periapsis == pytest.approx(a * (1 - e), rel=1e-12)


def test_hyperbola():
    mu, q, v = 1.0, 1.0, 2.0                                  # v^2 = 4 > 2 mu / q: unbound
    el = orbital_elements([q, 0.0, 0.0], [0.0, 0.0, v], mu)   # out of the xy plane: any orientation works
    assert el.energy == pytest.approx(v**2 / 2 - mu / q) and el.energy > 0
    assert el.e == pytest.approx(q * v**2 / mu - 1, rel=1e-13)       # 3
    assert el.a == pytest.approx(-mu / (2 * el.energy), rel=1e-13) and el.a < 0
    assert el.a == pytest.approx(q / (1 - el.e), rel=1e-13)          # -1/2
    assert el.period == math.inf and el.periapsis == pytest.approx(q, rel=1e-13)
    np.testing.assert_allclose(el.angular_momentum, [0.0, -q * v, 0.0], rtol=1e-14)


def test_parabola():
    el = orbital_elements([1.0, 0.0], [0.0, math.sqrt(2.0)], 1.0)
    assert el.e == 1.0 and el.a == math.inf and el.period == math.inf
    assert el.periapsis == pytest.approx(1.0, rel=1e-12)     # h^2 / (2 mu) = 2 / 2


def test_radial_motion_is_a_degenerate_conic():
    el = orbital_elements([2.0, 0.0, 0.0], [0.5, 0.0, 0.0], 1.0)
    assert el.e == pytest.approx(1.0, rel=1e-14) and el.periapsis == 0.0
    assert el.a == pytest.approx(-1.0 / (2 * (0.125 - 0.5)), rel=1e-14)


@pytest.mark.parametrize("r, v, mu, match", [
    ([1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], 1.0, "r must be a 3-vector"),
    ([1.0, 0.0], [0.0, 1.0, 0.0], 1.0, "same shape"),
    ([0.0, 0.0], [0.0, 1.0], 1.0, "r must not be zero"),
    ([1.0, np.nan], [0.0, 1.0], 1.0, "r must contain only finite"),
    ([1.0, 0.0], [0.0, 1.0], 0.0, "mu must be positive"),
    ([1.0, 0.0], [0.0, 1.0], -1.0, "mu must be positive"),
    ([1.0, 0.0], "fast", 1.0, "v must be"),
])
def test_orbital_elements_bad_input(r, v, mu, match):
    with pytest.raises(ValueError, match=match):
        orbital_elements(r, v, mu)


def test_top_level_exports():
    assert mechanics.orbital_elements is orbital_elements and mechanics.apsidal_angle is apsidal_angle
    assert mechanics.measured_apsidal_angles is measured_apsidal_angles and mechanics.OrbitalElements is OrbitalElements


# --- apsidal_angle -------------------------------------------------------------------------------------

@pytest.mark.parametrize("E", [-0.45, -0.3, -0.1, -0.01])
def test_kepler_apsidal_angle_is_pi(E):
    assert apsidal_angle(-1 / R, E, 1.0) == pytest.approx(math.pi, rel=1e-10)


@pytest.mark.parametrize("alpha", [0.3, 0.05, -0.1, -0.3])
@pytest.mark.parametrize("E", [-0.25, -0.05])
def test_inverse_square_perturbation_closed_form(alpha, E):
    m, L, k = 2.0, 1.5, 1.0
    V = -k / R + alpha / R**2
    assert E > -k**2 * m / (2 * (L**2 + 2 * m * alpha))          # above the bottom of U_eff: a real orbit
    exact = math.pi / math.sqrt(1 + 2 * m * alpha / L**2)
    assert apsidal_angle(V, E, L, m) == pytest.approx(exact, rel=1e-10)
    assert apsidal_angle(V, E, -L, m) == pytest.approx(exact, rel=1e-10)     # sense of rotation


def test_isotropic_oscillator_and_callables():
    k = 4.0
    for V in (lambda r: k * r**2 / 2, lambda r: k * float(r)**2 / 2):     # vectorised or scalar only
        assert apsidal_angle(V, 3.0, 0.7, 1.0) == pytest.approx(math.pi / 2, rel=1e-10)
    assert apsidal_angle(k * R**2 / 2, 3.0, 0.7) == pytest.approx(math.pi / 2, rel=1e-10)


def test_nearly_circular_kepler_orbits_just_above_the_circular_limit():
    """Round-off in E - U_eff grows as the motion narrows; at (r2 - r1) / (r2 + r1) = e = 2e-4, still 1e-7."""
    for e in (2e-4, 1e-3, 1e-2):
        assert apsidal_angle(-1 / R, (e**2 - 1) / 2, 1.0) == pytest.approx(math.pi, rel=1e-7 if e < 1e-3 else 1e-8)


def test_nearly_circular_limit_of_a_power_law():
    """V = k r^n: a nearly circular orbit has Phi -> pi / sqrt(n + 2) (Bertrand's closed cases n = -1, 2)."""
    for n in (-1.0, 2.0, 1.0, -0.5):
        V = sp.sign(n) * R**n
        L = 1.0
        r0 = (L**2 / abs(n)) ** (1 / (n + 2))                # U_eff'(r0) = 0 with m = 1, |k n| = 1
        U0 = float((V + L**2 / (2 * R**2)).subs(R, r0))
        E = U0 + 1e-6 * abs(U0)
        assert apsidal_angle(V, E, L) == pytest.approx(math.pi / math.sqrt(n + 2), rel=2e-3)


def test_within_picks_a_well():
    # wells at r = 0.5, 1.5, 2.5, ... separated by barriers at whole r, where U_eff > E
    V = lambda r: 5.0 * np.cos(2 * np.pi * np.asarray(r)) * np.exp(-np.asarray(r) / 10)
    E = -3.0
    inner = apsidal_angle(V, E, 0.5, within=0.5)
    outer = apsidal_angle(V, E, 0.5, within=1.5)
    assert apsidal_angle(V, E, 0.5) == pytest.approx(inner, rel=1e-10)     # by default the deepest well
    assert 0 < outer < inner < math.pi / 2                   # steep narrow wells: a small swept angle
    with pytest.raises(ValueError, match="within"):
        apsidal_angle(V, E, 0.5, within=1.0)


@pytest.mark.parametrize("args, match", [
    ((-1 / R, 0.1, 1.0), "unbound"),
    ((-1 / R, 0.0, 1.0), "unbound"),
    ((-1 / R, -0.5, 1.0), "circular"),                        # the minimum of U_eff: -k^2 m / (2 L^2)
    ((-1 / R, -0.6, 1.0), "below the minimum"),
    ((-1 / R - 1 / R**2, -0.1, 1.0), "falls into the centre"),   # L^2 + 2 m alpha < 0
    ((-1 / R, -0.3, 0.0), "angular_momentum must not be zero"),
    ((-1 / R, -0.3, 1.0, 0.0), "m must be positive"),
    ((-1 / R, math.nan, 1.0), "energy must be finite"),
    ((-sp.Symbol("k") / R, -0.3, 1.0), "only on the symbol r"),
    ((-1 / sp.Symbol("x"), -0.3, 1.0), "only on the symbol r"),
    ((3.0, -0.3, 1.0), "potential must be a sympy expression"),
    ((-1 / R, -0.5 + 1e-11, 1.0), "circular to 0.0001"),            # e = 4.5e-6: the quadrature would be 3e-5 off
    ((lambda r: np.full_like(r, np.nan), -0.3, 1.0), "no finite value"),
])
def test_apsidal_angle_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        apsidal_angle(*args)


# --- turning_points ------------------------------------------------------------------------------------

def test_turning_points_of_a_cosine():
    t = np.linspace(0.0, 20.0, 401)                           # 0.05 s spacing
    w = 1.3
    times, values, kinds = turning_points(t, 2 + np.cos(w * t), -w * np.sin(w * t))
    np.testing.assert_allclose(times, np.arange(len(times)) * np.pi / w, atol=5e-6)
    np.testing.assert_allclose(values, 2 + (-1.0) ** np.arange(len(times)), atol=1e-7)
    assert kinds.tolist() == [1, -1] * (len(times) // 2) + [1] * (len(times) % 2)


def test_turning_points_error_is_third_order():
    w = 1.0
    errors = []
    for h in (0.2, 0.1):
        t = np.arange(0.1, 12.0, h)
        times, _, _ = turning_points(t, np.sin(w * t), w * np.cos(w * t))
        errors.append(np.max(np.abs(times - (np.pi / 2 + np.pi * np.arange(len(times))))))
    assert 6 < errors[0] / errors[1] < 12                     # 8 for an error ~ h^3


@pytest.mark.parametrize("t, x, v, match", [
    ([0.0, 1.0], [0.0, 1.0], [0.0], "same shape"),
    ([0.0], [0.0], [1.0], "at least 2"),
    ([0.0, 0.0, 1.0], [0.0, 1.0, 2.0], [1.0, 1.0, 1.0], "increase"),
    ([0.0, np.inf], [0.0, 1.0], [1.0, 1.0], "t must contain only finite"),
])
def test_turning_points_bad_input(t, x, v, match):
    with pytest.raises(ValueError, match=match):
        turning_points(t, x, v)


# --- measured_apsidal_angles ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def perturbed():
    """V = -k/r + alpha/r^2 in polar coordinates, with m = k = 1."""
    t = sp.Symbol("t")
    r, phi = sp.Function("r")(t), sp.Function("phi")(t)
    alpha = sp.Symbol("alpha")
    L = (r.diff(t)**2 + r**2 * phi.diff(t)**2) / 2 + 1 / r - alpha / r**2
    return LagrangianSystem(L, [r, phi], t)


@pytest.mark.parametrize("alpha", [0.05, -0.08])
def test_measured_angle_of_the_inverse_square_perturbation(perturbed, alpha):
    num = perturbed.to_numeric({"alpha": alpha})
    y0 = [1.0, 0.0, 0.0, 1.1]                                 # at an apsis, L = 1.1
    times = np.linspace(0.0, 60.0, 3001)
    tr = num.simulate(y0, (0.0, 60.0), t_eval=times)
    angles = measured_apsidal_angles(tr)
    exact = math.pi / math.sqrt(1 + 2 * alpha / 1.1**2)
    assert len(angles) >= 8
    np.testing.assert_allclose(angles, exact, rtol=1e-6)       # 3001 samples: about 280 per radial period
    E = 1.1**2 / 2 - 1 + alpha
    assert apsidal_angle(-1 / R + alpha / R**2, E, 1.1) == pytest.approx(exact, rel=1e-10)


def test_measured_kepler_in_cartesian_coordinates_and_clockwise():
    num = central_force_lagrangian("cartesian").to_numeric({"m": 1.0, "k": 1.0})
    times = np.linspace(0.0, 50.0, 5001)
    tr = num.simulate([0.0, 1.0, 1.1, 0.0], (0.0, 50.0), t_eval=times)      # clockwise, e = 0.21
    angles = measured_apsidal_angles(tr)
    assert len(angles) >= 4
    np.testing.assert_allclose(angles, -math.pi, rtol=1e-7)
    unnamed = Trajectory(t=tr.t, y=tr.y)
    np.testing.assert_allclose(measured_apsidal_angles(unnamed, coordinates="cartesian"), angles, rtol=1e-14)


def test_measured_angles_bad_input():
    tr = Trajectory(t=np.linspace(0, 1, 11), y=np.ones((4, 11)))
    with pytest.raises(ValueError, match="coordinates must be 'polar' or 'cartesian'"):
        measured_apsidal_angles(tr)
    with pytest.raises(ValueError, match="coordinates must be"):
        measured_apsidal_angles(tr, coordinates="spherical")
    with pytest.raises(ValueError, match="at least two apsides"):
        measured_apsidal_angles(tr, coordinates="polar")      # r constant: no turning point
    with pytest.raises(ValueError, match="trajectory must be a mechanics.Trajectory"):
        measured_apsidal_angles(np.ones((4, 11)), coordinates="polar")
    with pytest.raises(ValueError, match="4 states"):
        measured_apsidal_angles(Trajectory(t=[0.0, 1.0], y=np.ones((6, 2))), coordinates="polar")
    centre = Trajectory(t=[0.0, 1.0], y=[[0.0, 1.0], [0.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="centre"):
        measured_apsidal_angles(centre, coordinates="cartesian")


def test_inverse_cube_attraction_first_order_precession():
    """V = -k/r - beta/r^3 falls to the centre inside a barrier; its bounded orbits advance by
    6 pi beta m^2 k / L^4 per radial period to first order (Mercury's form), to O(beta^2)."""
    m, k, L = 1.0, 1.0, 1.2
    deviations = []
    for beta in (2e-4, 1e-4):
        E = -0.3
        advance = 2 * apsidal_angle(-k / R - beta / R**3, E, L, m) - 2 * math.pi
        first = 6 * math.pi * beta * m**2 * k / L**4
        deviations.append(advance / first - 1)
    assert abs(deviations[0]) < 1e-2
    assert 1.8 < deviations[0] / deviations[1] < 2.2               # the first-order error halves with beta
    with pytest.raises(ValueError, match="within"):
        apsidal_angle(-k / R - 1e-4 / R**3, -0.3, L, m, within=1e-3)    # inside the barrier: falls in
