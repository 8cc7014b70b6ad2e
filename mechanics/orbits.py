"""Orbits about a centre of force: Kepler elements, apsidal angles, and their measurement.

* :func:`orbital_elements`: the conic of the Kepler problem ``V = -mu m / r`` through a position and a
  velocity (semi-major axis, eccentricity, energy, angular momentum, period, periapsis, Runge-Lenz
  vector), as an :class:`OrbitalElements`.
* :func:`apsidal_angle`: the angle swept between a periapsis and the next apoapsis in any radial
  potential ``V(r)``, by quadrature of ``dphi/dr``; ``pi`` for the Kepler problem, ``pi/2`` for the
  isotropic oscillator, something else (a precessing orbit) for almost every other potential.
* :func:`measured_apsidal_angles`: the same angle read off a simulated planar orbit, to put the
  measurement beside the formula.

Conventions: SI units, angles in radians, polar angle ``phi`` counted counterclockwise from the x axis;
planar states ``(r, phi, r', phi')`` or ``(x, y, x', y')`` (``y = (q, q')`` as everywhere). Per unit mass
quantities (``energy``, ``angular_momentum``, ``runge_lenz`` of :class:`OrbitalElements`) are in J/kg,
m^2/s and m^3/s^2.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._validation import finite, finite_array, positive
from .integrate import Trajectory
from .measure import turning_points

__all__ = ["OrbitalElements", "orbital_elements", "apsidal_angle", "measured_apsidal_angles"]

#: Relative size of the energy below which an orbit counts as parabolic (|E| r / mu <= PARABOLIC_TOL).
PARABOLIC_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class OrbitalElements:
    """The Kepler conic through one state, per unit mass of the orbiting body.

    An immutable record (its vectors are read-only arrays); compare two by their fields.

    Attributes
    ----------
    a : float
        Semi-major axis (m): ``-mu / (2 energy)``; positive for an ellipse, negative for a hyperbola,
        ``inf`` for a parabola.
    e : float
        Eccentricity: 0 circle, < 1 ellipse, 1 parabola (and a radial, ``h = 0``, motion), > 1 hyperbola.
    energy : float
        ``|v|^2 / 2 - mu / r`` (J/kg).
    angular_momentum : ndarray, shape (3,)
        ``h = r x v`` (m^2/s); for a planar (2-vector) state ``(0, 0, x v_y - y v_x)``.
    period : float
        ``2 pi sqrt(a^3 / mu)`` (s) for a bound orbit, ``inf`` for an unbound one (``energy >= 0``).
    periapsis : float
        Closest distance to the centre, ``|h|^2 / (mu (1 + e))`` (m); 0 for a radial motion.
    runge_lenz : ndarray, shape (3,) or (2,)
        ``A = v x h - mu r / |r|`` (m^3/s^2), the same shape as the input vectors: it points from the
        centre to the periapsis and has length ``mu e``.

    Examples
    --------
    >>> from mechanics.orbits import orbital_elements
    >>> el = orbital_elements([2.0, 0.0], [0.0, 0.5], 1.0)     # at apoapsis 2 m of an ellipse, mu = 1 m^3/s^2
    >>> round(el.a, 12), round(el.e, 12), round(el.periapsis, 12), el.runge_lenz.round(12).tolist()
    (1.333333333333, 0.5, 0.666666666667, [-0.5, 0.0])
    """

    a: float
    e: float
    energy: float
    angular_momentum: np.ndarray
    period: float
    periapsis: float
    runge_lenz: np.ndarray


def _vector(name, value):
    arr = finite_array(name, value, ndim=1)
    if arr.shape not in ((2,), (3,)):
        raise ValueError(f"{name} must be a 3-vector, or a 2-vector in the plane of the orbit, got shape {arr.shape}")
    return arr


def orbital_elements(r, v, mu) -> OrbitalElements:
    """The Kepler orbit with position ``r`` and velocity ``v`` about a centre of parameter ``mu``.

    The body moves in ``V = -mu m / r`` (``mu = G M`` for a planet of the Sun, or ``G (M + m)`` for the
    relative coordinate of two bodies, or ``k / m_reduced`` for ``V = -k / r``). Energy, angular momentum
    and Runge-Lenz vector are per unit mass; from them ``e = |A| / mu``, ``a = -mu / (2 E)``.

    Parameters
    ----------
    r : array_like, shape (3,) or (2,)
        Position relative to the centre (m), not zero.
    v : array_like, same shape as ``r``
        Velocity (m/s).
    mu : float
        Gravitational parameter (m^3/s^2), positive.

    Returns
    -------
    OrbitalElements
        ``a``, ``e``, ``energy``, ``angular_momentum`` (always a 3-vector: ``(0, 0, h)`` for planar
        input), ``period``, ``periapsis``, ``runge_lenz`` (the shape of the input: a 2-vector for
        planar input). An orbit whose energy is zero to ``PARABOLIC_TOL`` (relative to ``mu / |r|``)
        is a parabola: ``e = 1``, ``a = inf``, ``period = inf``.

    Raises
    ------
    ValueError
        If ``r`` or ``v`` is not a finite 2- or 3-vector, they differ in shape, ``r`` is zero, or ``mu``
        is not positive.

    Examples
    --------
    A circular orbit of radius 1 m with ``mu = 1`` m^3/s^2 (speed 1 m/s), and an ellipse started at
    periapsis 1 m with speed 1.2 m/s (``e = 1.2^2 - 1 = 0.44``, ``a = 1 / (1 - e)``):

    >>> from mechanics.orbits import orbital_elements
    >>> c = orbital_elements([1.0, 0.0], [0.0, 1.0], 1.0)
    >>> round(c.a, 12), round(c.e, 12), round(c.period, 10), c.angular_momentum.tolist()
    (1.0, 0.0, 6.2831853072, [0.0, 0.0, 1.0])
    >>> el = orbital_elements([1.0, 0.0, 0.0], [0.0, 1.2, 0.0], 1.0)
    >>> round(el.e, 12), round(el.a, 12), round(el.periapsis, 12), el.runge_lenz.round(12).tolist()
    (0.44, 1.785714285714, 1.0, [0.44, 0.0, 0.0])
    """
    r = _vector("r", r)
    v = _vector("v", v)
    if r.shape != v.shape:
        raise ValueError(f"r and v must have the same shape, got {r.shape} and {v.shape}")
    mu = positive("mu", mu)
    dist = float(np.linalg.norm(r))
    if dist == 0.0:
        raise ValueError("r must not be zero (the body is at the centre of force)")
    planar = r.shape == (2,)
    r3 = np.append(r, 0.0) if planar else r
    v3 = np.append(v, 0.0) if planar else v
    h = np.cross(r3, v3)
    A3 = np.cross(v3, h) - mu * r3 / dist
    A = A3[:2] if planar else A3
    energy = float(v3 @ v3) / 2 - mu / dist
    h2 = float(h @ h)
    if abs(energy) * dist / mu <= PARABOLIC_TOL:
        a, e, period = math.inf, 1.0, math.inf
    else:
        a = -mu / (2 * energy)
        e = float(np.linalg.norm(A3)) / mu
        period = 2 * math.pi * math.sqrt(a ** 3 / mu) if energy < 0 else math.inf
    h.setflags(write=False)
    A = A.copy()
    A.setflags(write=False)
    return OrbitalElements(a=float(a), e=float(e), energy=energy, angular_momentum=h, period=float(period),
                           periapsis=h2 / (mu * (1 + e)), runge_lenz=A)


# --- the apsidal angle by quadrature -----------------------------------------------------------------

#: Radii (m) searched for the turning points of the radial motion (a geometric grid).
R_SEARCH = (1e-15, 1e15, 6001)

#: Smallest relative width (r2 - r1) / (r2 + r1) of the radial motion that apsidal_angle integrates: the
#: round-off in E - U_eff grows like 1 / width^2 (relative error of Phi about 1e-9 at a width of 1e-3,
#: 2e-8 at 1e-4, 3e-5 at 5e-6), so narrower, nearly circular motions raise ValueError.
CIRCULAR_TOL = 1e-4


def _potential_function(potential) -> Callable[[np.ndarray], np.ndarray]:
    """``V(r)`` as a numpy function of an array of radii."""
    if callable(potential) and not hasattr(potential, "free_symbols"):
        def V(rr):
            rr = np.asarray(rr, dtype=float)
            try:
                out = np.asarray(potential(rr), dtype=float)
                if out.shape == rr.shape:
                    return out
            except (TypeError, ValueError):
                pass
            return np.array([float(potential(float(x))) for x in rr.ravel()]).reshape(rr.shape)
        return V
    try:
        import sympy as sp
    except ImportError:  # pragma: no cover - sympy is a dependency
        sp = None
    if sp is None or not isinstance(potential, sp.Basic):
        raise ValueError(f"potential must be a sympy expression in r or a callable V(r), got {potential!r}")
    free = sorted(potential.free_symbols, key=str)
    others = [s for s in free if s.name != "r"]
    if others or len(free) > 1:
        raise ValueError(f"potential must depend only on the symbol r; give values for {others or free}")
    r = free[0] if free else sp.Symbol("r")
    f = sp.lambdify(r, potential, "numpy")
    return lambda rr: np.broadcast_to(np.asarray(f(np.asarray(rr, dtype=float)), dtype=float), np.shape(rr))


def _turning_radii(U, E, within):
    """The turning points ``r1 < r2`` of the well of ``U_eff`` (where ``U_eff < E``) that holds the motion.

    The wells are the intervals of a geometric grid of radii (``R_SEARCH``) where ``U_eff < E``, each
    with its bottom refined (a narrow well between two grid points is found too); a well that reaches
    an end of the grid is not a bound motion. The motion is the well around ``within`` if given, else
    the bounded well with the lowest bottom.
    """
    from scipy.optimize import brentq, minimize_scalar

    lo, hi, n = R_SEARCH
    grid = np.geomspace(lo, hi, n)
    f = lambda x: float(U(np.array([x]))[0] - E)             # noqa: E731
    with np.errstate(all="ignore"):
        u = U(grid) - E
    if not np.any(np.isfinite(u)):
        raise ValueError(f"potential gives no finite value for r in [{lo:g}, {hi:g}] m")
    u = np.where(np.isfinite(u), u, np.inf)
    if within is not None:
        if not f(within) < 0:
            raise ValueError(f"within = {within!r} m is not inside the motion (there U_eff >= energy)")
        seeds = [(within, f(within))]
    else:
        i = np.flatnonzero((u[1:-1] <= u[:-2]) & (u[1:-1] <= u[2:])) + 1
        seeds = []
        for j in i:
            res = minimize_scalar(f, bounds=(grid[j - 1], grid[j + 1]), method="bounded",
                                  options={"xatol": 1e-14 * grid[j + 1]})
            seeds.append((float(res.x), float(res.fun)) if res.fun < u[j] else (float(grid[j]), float(u[j])))
        if u[0] < 0:
            seeds.append((float(grid[0]), float(u[0])))
    wells, reasons = {}, set()
    for r_min, u_min in seeds:
        scale = abs(E) + abs(f(r_min) + E)
        if not u_min < -PARABOLIC_TOL * scale:
            if u_min <= PARABOLIC_TOL * scale:
                reasons.add("circular")
            continue
        k = int(np.searchsorted(grid, r_min))
        above = np.flatnonzero(u[k:] > 0)
        below = np.flatnonzero(u[:k] > 0)
        if above.size == 0:
            reasons.add("unbound")
        elif below.size == 0:
            reasons.add("centre")
        else:
            key = (int(below[-1]), int(k + above[0]))
            wells[key] = min(wells.get(key, (np.inf, r_min)), (u_min, r_min))
    if not wells:
        if "unbound" in reasons:
            raise ValueError(f"the motion is unbound (U_eff < energy out to r = {hi:g} m): no apoapsis")
        if "centre" in reasons:
            raise ValueError(f"the orbit falls into the centre (U_eff < energy down to r = {lo:g} m): no periapsis")
        if "circular" in reasons:
            raise ValueError("energy is the minimum of the effective potential: the orbit is circular, "
                             "it has no apsides")
        raise ValueError("energy is below the minimum of the effective potential: no motion")
    (ia, ib), (_, r_min) = min(wells.items(), key=lambda kv: kv[1])
    eps = np.finfo(float).eps
    r1 = brentq(f, grid[ia], r_min, xtol=1e-300, rtol=4 * eps, maxiter=500)
    r2 = brentq(f, r_min, grid[ib], xtol=1e-300, rtol=4 * eps, maxiter=500)
    return r1, r2


def apsidal_angle(potential, energy, angular_momentum, m=1.0, *, within=None) -> float:
    """The angle swept by the radius vector from a periapsis to the next apoapsis in a central potential.

    With the effective potential ``U_eff(r) = V(r) + L^2 / (2 m r^2)`` and the turning points
    ``r1 < r2`` (``U_eff = E``), ``Phi = int_{r1}^{r2} L dr / (r^2 sqrt(2 m (E - U_eff(r))))``. The
    substitution ``r = (r1 + r2)/2 + (r2 - r1)/2 sin(s)`` removes the inverse-square-root singularities
    at both ends, and :func:`scipy.integrate.quad` integrates the smooth remainder. The orbit closes
    when ``Phi / pi`` is rational: ``Phi = pi`` for ``V = -k/r``, ``pi/2`` for ``V = k r^2/2``; for
    ``V = -k/r + alpha/r^2`` it is ``pi / sqrt(1 + 2 m alpha / L^2)`` exactly.

    Parameters
    ----------
    potential : sympy expression or callable
        ``V(r)`` in J: a sympy expression whose only free symbol is named ``r`` (m), or a callable of
        the radius (vectorised over a numpy array, or of a float).
    energy : float
        Total energy ``E = m r'^2/2 + U_eff(r)`` (J).
    angular_momentum : float
        ``L = m r^2 phi'`` (J s), not zero (its sign, the sense of rotation, does not change ``Phi``).
    m : float
        Mass of the orbiting body (kg); the reduced mass for a two-body problem. ``potential``,
        ``energy`` and ``angular_momentum`` must belong to this same ``m``: either all for the
        body (J, J, J s) or all per unit mass (``V/m`` and ``E/m`` in J/kg, ``L/m`` in m^2/s) with
        ``m = 1``, which gives the same angle. Mixed ones (an energy per kilogram with ``L`` in J s,
        or a forgotten ``m``) describe another orbit: usually "no motion" or "falls into the
        centre", but for ``V = -k/r`` the wrong orbit still gives ``pi`` without complaint.
    within : float, optional
        A radius (m) inside the motion (``U_eff < E``), to pick one well when ``U_eff`` has several;
        by default the bounded well (one with two turning points) with the lowest bottom, on a
        geometric grid of radii from ``1e-15`` to ``1e15`` m (``R_SEARCH``), where the turning points
        are looked for. So a potential that falls to the centre, like ``-k/r - beta/r^3``, still gives
        the angle of its bounded orbits outside the barrier.

    Returns
    -------
    float
        ``Phi`` in radians, positive. On Kepler ellipses its relative error is a few ``1e-12`` up to
        ``e = 0.99`` (``5e-12`` there) and grows as ``e`` nears 1: ``4e-10`` at ``e = 0.999``, ``7e-8`` at ``0.99999``,
        ``5e-7`` at ``1 - 1e-6``. Round-off in ``E - U_eff`` makes it grow for nearly circular orbits
        too, to about ``1e-9`` at ``(r2 - r1) / (r2 + r1) = 1e-3`` and ``2e-8`` at ``1e-4`` (see
        ``CIRCULAR_TOL``).

    Raises
    ------
    ValueError
        If ``potential`` is neither a sympy expression in ``r`` alone nor a callable; ``energy`` or
        ``m`` is bad, ``angular_momentum`` is zero (a radial motion has no apsidal angle); or the motion
        has no two apsides: unbound, falling into the centre, circular (``E`` the minimum of
        ``U_eff`` to ``1e-12``), or no motion at all (``E`` below that minimum); if it is so nearly
        circular that ``(r2 - r1) / (r2 + r1) <= CIRCULAR_TOL`` (``1e-4``), where round-off in
        ``E - U_eff`` would spoil the quadrature; or if ``potential`` is nowhere finite.

    Examples
    --------
    The Kepler ellipse (``V = -1/r``, ``E = -0.3`` J, ``L = 1`` J s) and the ``alpha/r^2`` perturbation
    with ``2 m alpha / L^2 = 0.21``, whose exact angle is ``pi / 1.1``:

    >>> import numpy as np, sympy as sp
    >>> from mechanics.orbits import apsidal_angle
    >>> r = sp.Symbol("r", positive=True)
    >>> round(apsidal_angle(-1 / r, -0.3, 1.0) / np.pi, 12)
    1.0
    >>> round(apsidal_angle(-1 / r + 0.105 / r**2, -0.3, 1.0) * 1.1 / np.pi, 12)
    1.0
    >>> round(apsidal_angle(lambda x: x**2 / 2, 2.0, 1.0), 10)       # the isotropic oscillator: pi / 2
    1.5707963268
    """
    from scipy.integrate import IntegrationWarning, quad

    V = _potential_function(potential)
    E = finite("energy", energy)
    L = finite("angular_momentum", angular_momentum)
    if L == 0.0:
        raise ValueError("angular_momentum must not be zero: a radial motion has no apsidal angle")
    L = abs(L)
    m = positive("m", m)
    if within is not None:
        within = positive("within", within)

    def U(rr):
        return V(rr) + L ** 2 / (2 * m * np.asarray(rr, dtype=float) ** 2)

    r1, r2 = _turning_radii(U, E, within)
    mid, half = (r1 + r2) / 2, (r2 - r1) / 2
    if half <= CIRCULAR_TOL * mid:
        raise ValueError(f"the orbit is circular to {CIRCULAR_TOL:g} ((r2 - r1) / (r2 + r1) below that), too close for "
                         "the quadrature (round-off in E - U_eff): its apsidal angle is the small-oscillation limit "
                         "pi sqrt(L^2 / (m r0^4 U_eff''(r0))) at the circular radius r0")

    # E - U_eff = (r - r1)(r2 - r) g(r) with (r - r1)(r2 - r) = half^2 cos^2 s, so dphi/ds = L / (r^2 sqrt(2 m g)),
    # smooth. Within a layer of thickness d of an end r_i the difference E - U_eff is round-off (its relative
    # error is about eps |U| / (|U'(r_i)| |r - r_i|), with |U| / |U'| ~ r_i max(1, r_i / half)), so g is taken at
    # the layer's edge: d = sqrt(eps) r_i sqrt(max(1, r_i / half)) balances that error against the change of g
    # across the layer (about d / r_i).
    eps = np.finfo(float).eps

    def edge(r_end):
        d = math.sqrt(eps) * r_end * math.sqrt(max(1.0, r_end / half))
        return math.asin(1 - min(d / half, 1e-2))

    s_lo, s_hi = -edge(r1), edge(r2)

    def integrand(s):
        sc = min(max(s, s_lo), s_hi)
        g = (E - float(U(np.array([mid + half * math.sin(sc)]))[0])) / (half * math.cos(sc)) ** 2
        rr = mid + half * math.sin(s)
        return L / (rr ** 2 * math.sqrt(2 * m * g))

    # the integrand peaks near the periapsis end when r1 << r2 (width about sqrt(r1 / half) in s): split there
    s_peak = -math.pi / 2 + min(math.sqrt(2 * r1 / half), 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)   # round-off warnings near 1e-12: the answer stands
        value = sum(quad(integrand, a, b, epsabs=0.0, epsrel=1e-12, limit=200)[0]
                    for a, b in ((-math.pi / 2, s_peak), (s_peak, math.pi / 2)))
    return float(value)


# --- measured on a trajectory ------------------------------------------------------------------------

def _hermite_value(t0, t1, y0, y1, d0, d1, tt):
    h = t1 - t0
    s = (tt - t0) / h
    return ((2 * s ** 3 - 3 * s ** 2 + 1) * y0 + (s ** 3 - 2 * s ** 2 + s) * h * d0
            + (-2 * s ** 3 + 3 * s ** 2) * y1 + (s ** 3 - s ** 2) * h * d1)


def _polar_rows(trajectory, coordinates):
    names = trajectory.names or ()
    if coordinates is None:
        if {"r", "phi", "r_dot", "phi_dot"} <= set(names):
            coordinates = "polar"
        elif {"x", "y", "x_dot", "y_dot"} <= set(names):
            coordinates = "cartesian"
        else:
            raise ValueError("coordinates must be 'polar' or 'cartesian' for a trajectory without the state names "
                             "(r, phi, r_dot, phi_dot) or (x, y, x_dot, y_dot)")
    if coordinates not in ("polar", "cartesian"):
        raise ValueError(f"coordinates must be 'polar' or 'cartesian', got {coordinates!r}")
    keys = ("r", "phi", "r_dot", "phi_dot") if coordinates == "polar" else ("x", "y", "x_dot", "y_dot")
    if set(keys) <= set(names):
        rows = [trajectory[k] for k in keys]
    elif trajectory.n_state == 4:
        rows = list(trajectory.y)
    else:
        raise ValueError(f"trajectory must have the 4 states {keys} (by name, or as its only 4 rows), "
                         f"got {trajectory.n_state} rows")
    if coordinates == "polar":
        return rows
    x, y, vx, vy = rows
    rr = np.hypot(x, y)
    if np.any(rr == 0):
        raise ValueError("trajectory passes through the centre (r = 0): its polar angle is undefined")
    return [rr, np.unwrap(np.arctan2(y, x)), (x * vx + y * vy) / rr, (x * vy - y * vx) / rr ** 2]


def measured_apsidal_angles(trajectory, *, coordinates=None) -> np.ndarray:
    """The polar angles swept between successive apsides of a simulated planar orbit.

    The apsides are the turning points of ``r(t)``, the zeros of ``r'`` located between samples on the
    cubic Hermite interpolant of ``r`` with ``r'`` (:func:`mechanics.measure.turning_points`); the polar
    angle there is the Hermite interpolant of ``phi`` with ``phi'``. For a Cartesian state
    ``r' = (x x' + y y') / r`` and ``phi' = (x y' - y x') / r^2``, with ``phi`` unwrapped between
    samples (so sample the orbit at least a few times per turn). The error is of third order in the
    sample spacing: a few hundred samples per radial period give about ``1e-7`` rad. So pass a dense
    ``t_eval``: the solver's own steps (no ``t_eval``) are too far apart, and on a low Earth orbit of
    eccentricity 0.06 they gave the angle only to ``5e-6`` rad, ten samples per radial period to
    ``1e-4`` rad, more than 1 % of the precession that the Earth's oblateness causes there (``7.6e-3``
    rad per orbit).

    Parameters
    ----------
    trajectory : Trajectory
        A planar orbit with the states ``(r, phi, r_dot, phi_dot)`` or ``(x, y, x_dot, y_dot)`` (found
        by name, as :func:`mechanics.central_force_lagrangian`'s systems name them; an unnamed
        trajectory of 4 rows is read in that order), dense enough to resolve each radial oscillation.
    coordinates : {'polar', 'cartesian'}, optional
        Which of the two states; by default read from the trajectory's state names.

    Returns
    -------
    ndarray, shape (n_apsides - 1,)
        ``phi`` at each apsis minus ``phi`` at the one before (rad): periapsis to apoapsis, apoapsis to
        periapsis, ...; positive for a counterclockwise orbit. Each is the apsidal angle of
        :func:`apsidal_angle`; the sum of two successive ones minus ``2 pi`` is the precession per
        radial period.

    Raises
    ------
    ValueError
        If ``trajectory`` is not a :class:`~mechanics.Trajectory` with such states, ``coordinates`` is
        not one of the two names, the orbit passes through the centre, or it has fewer than two apsides.

    Examples
    --------
    A Kepler ellipse of eccentricity 0.44 (``mu = 1``), simulated in polar coordinates: the angle from
    each apsis to the next is ``pi``.

    >>> import numpy as np
    >>> from mechanics import central_force_lagrangian
    >>> from mechanics.orbits import measured_apsidal_angles
    >>> kepler = central_force_lagrangian("polar").to_numeric({"m": 1.0, "k": 1.0})
    >>> tr = kepler.simulate([1.0, 0.0, 0.0, 1.2], (0.0, 40.0), t_eval=np.linspace(0.0, 40.0, 4001))
    >>> angles = measured_apsidal_angles(tr)
    >>> len(angles), bool(np.allclose(angles, np.pi, atol=1e-7))
    (5, True)
    """
    if not isinstance(trajectory, Trajectory):
        raise ValueError(f"trajectory must be a mechanics.Trajectory, got {type(trajectory).__name__}")
    r, phi, rd, phid = _polar_rows(trajectory, coordinates)
    t = trajectory.t
    times, _, _ = turning_points(t, r, rd)
    if times.size < 2:
        raise ValueError(f"trajectory must pass at least two apsides (turning points of r), found {times.size}: "
                         "simulate longer, or the orbit is circular or unbound")
    k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    angles = _hermite_value(t[k], t[k + 1], phi[k], phi[k + 1], phid[k], phid[k + 1], times)
    return np.diff(angles)
