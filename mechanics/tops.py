"""Symmetric tops: the torque-free symmetric top and the heavy symmetric top (report 3.2-3.3).

Conventions
-----------
* The report's ZXZ Euler angles ``R = R3(psi) R1(theta) R3(phi)`` (rows of ``R`` are the body
  axes in space components, see :mod:`mechanics.rotations`): ``phi`` is the precession about the
  space axis ``e~3``, ``theta`` the nutation (angle between ``e~3`` and the figure axis ``e3``),
  ``psi`` the spin about ``e3``.
* Heavy top: the pivot is the origin, ``e~3`` points up (gravity ``-g e~3``), the centre of mass is
  at distance ``l`` along ``e3``; ``I1 = I2`` is the moment of inertia about an axis through the
  *pivot* perpendicular to ``e3`` and ``I3`` the moment about ``e3``.
* State vector of :class:`HeavySymmetricTop`:
  ``y = (theta, phi, psi, theta_dot, phi_dot, psi_dot)`` (rad and rad/s).

The equations of motion of the heavy top come from the symbolic engine
(:class:`mechanics.LagrangianSystem`) applied to the Lagrangian

.. math:: L = \\tfrac12 I_1(\\dot\\theta^2 + \\sin^2\\theta\\,\\dot\\phi^2)
          + \\tfrac12 I_3(\\dot\\psi + \\cos\\theta\\,\\dot\\phi)^2 - M g l \\cos\\theta

(report eq. 3.24 with its typo ``(psi_dot^2 + cos(theta) phi_dot)^2`` corrected).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from ._validation import finite, finite_array, in_range, positive
from .integrate import Trajectory, simulate as _simulate
from .lagrangian import LagrangianSystem

__all__ = ["free_symmetric_top_rates", "free_top_initial_state", "measure_free_top_rates", "toss",
           "HeavySymmetricTop", "heavy_top_lagrangian", "simulated_period"]


# ------------------------------------------------------------------------------------------------
# Torque-free symmetric top
# ------------------------------------------------------------------------------------------------
def free_symmetric_top_rates(I1, I3, omega3, theta):
    """Precession and spin rates of a torque-free symmetric top (report eqs. 3.7-3.12).

    The angular momentum ``L`` (constant) points along the space axis ``e~3`` and the symmetry
    axis ``e3`` makes the constant angle ``theta`` with it, so ``theta_dot = 0`` and, from
    ``L cos(theta) = I3 omega3`` and the components of eq. (2.11),

    * ``phi_dot = L / I1 = I3 omega3 / (I1 cos(theta))`` (the precession of ``e3`` about ``L``
      in space: the *wobble*),
    * ``psi_dot = (I1 - I3) omega3 / I1 = Omega`` (the rotation of the body about ``e3``
      relative to the precessing plane of ``e3`` and ``L``: the *spin* seen by an observer who
      follows the wobble; it is also the rate at which ``omega`` circles ``e3`` in the body).

    Parameters
    ----------
    I1, I3 : float
        Principal moments about the centre of mass (kg m^2), ``I1 = I2`` perpendicular to the
        symmetry axis, ``I3`` about it.
    omega3 : float
        Body component of the angular velocity along ``e3`` (rad/s).
    theta : float or array_like
        Angle between ``e3`` and ``L`` in ``[0, pi]`` (rad). Since ``L > 0`` along ``e~3``,
        ``omega3 cos(theta) >= 0`` is required; ``theta = pi/2`` needs ``omega3 = 0`` and then
        ``phi_dot = L/I1`` is not fixed by ``omega3`` (rejected).

    Returns
    -------
    (phi_dot, psi_dot) : floats or ndarrays (rad/s)

    Raises
    ------
    ValueError
        For non-positive moments, non-finite ``omega3``, ``theta`` outside ``[0, pi]`` or a sign of
        ``omega3`` inconsistent with ``theta`` (``L`` would point along ``-e~3``).

    Examples
    --------
    Feynman's plate (a thin disc, ``I3 = 2 I1``): for a small tilt the wobble is twice as fast as
    the spin, and in the opposite sense:

    >>> from mechanics import free_symmetric_top_rates
    >>> phi_dot, psi_dot = free_symmetric_top_rates(1.0, 2.0, 1.0, 0.1)
    >>> round(phi_dot, 6), psi_dot
    (2.010042, -1.0)
    >>> free_symmetric_top_rates(1.0, 2.0, 1.0, [0.0, 0.5])[0].round(4)
    array([2.   , 2.279])
    """
    I1 = positive("I1", I1)
    I3 = positive("I3", I3)
    omega3 = finite("omega3", omega3)
    if np.ndim(theta) == 0:
        th = np.asarray(in_range("theta", theta, 0.0, np.pi))
    else:
        th = finite_array("theta", theta)
        if np.any((th < 0) | (th > np.pi)):
            raise ValueError("theta must lie in [0, pi]")
    c = np.cos(th)
    if np.any(np.abs(c) < 1e-12):
        raise ValueError("theta = pi/2 (L perpendicular to e3) is not allowed: then omega3 = 0 and the "
                         "precession rate L/I1 is not determined by omega3")
    if np.any(omega3 * c < 0):
        raise ValueError("omega3 and cos(theta) must have the same sign (L = I3 omega3 / cos(theta) > 0 "
                         "points along +e~3)")
    phi_dot = I3 * omega3 / (I1 * c)
    psi_dot = (I1 - I3) * omega3 / I1 * np.ones_like(c)
    if np.ndim(phi_dot) == 0:
        return float(phi_dot), float(psi_dot)
    return phi_dot, psi_dot


def free_top_initial_state(I1, I3, omega3, theta):
    """Initial body angular velocity and orientation of a free symmetric top with ``L`` along ``e~3``.

    Built from geometry only (not from :func:`free_symmetric_top_rates`, which it serves to test):
    ``omega = (0, omega_perp, omega3)`` in the body with ``tan(theta) = I1 omega_perp / (I3 omega3)``,
    so ``L_body = |L| (0, sin(theta), cos(theta))``, and the orientation
    ``R0 = euler_matrix(0, theta, 0)``, which puts ``L`` along ``+e~3``.

    Parameters
    ----------
    I1, I3 : float
        Principal moments about the centre of mass (kg m^2).
    omega3 : float
        Spin component along the symmetry axis (rad/s), non-zero.
    theta : float
        Angle between ``e3`` and ``L`` in ``[0, pi/2)`` (rad) for ``omega3 > 0``, ``(pi/2, pi]`` for
        ``omega3 < 0``.

    Returns
    -------
    (omega0, R0) : ndarray (3,), ndarray (3, 3)
        For :meth:`mechanics.rigid_body.FreeRigidBody.simulate` (``omega0``, ``orientation0=R0``).

    Raises
    ------
    ValueError
        If a moment is not positive, ``omega3`` is zero or not finite, ``theta`` is outside
        ``[0, pi]`` or equal to ``pi/2``, or the sign of ``omega3`` differs from that of
        ``cos(theta)``.

    Examples
    --------
    For the plate ``I1 = I2 = 1``, ``I3 = 2`` tilted by 0.1 rad the angular momentum
    ``R0^T (I omega0)`` points straight up, with size ``I3 omega3 / cos(theta)``:

    >>> import numpy as np
    >>> from mechanics.tops import free_top_initial_state
    >>> omega0, R0 = free_top_initial_state(1.0, 2.0, 1.0, 0.1)
    >>> omega0.round(6)
    array([0.      , 0.200669, 1.      ])
    >>> (R0.T @ (np.array([1.0, 1.0, 2.0]) * omega0)).round(6) + 0.0
    array([0.      , 0.      , 2.010042])
    """
    from .rigid_body import euler_matrix

    I1 = positive("I1", I1)
    I3 = positive("I3", I3)
    omega3 = finite("omega3", omega3)
    theta = in_range("theta", theta, 0.0, np.pi)
    if omega3 == 0 or abs(np.cos(theta)) < 1e-12 or omega3 * np.cos(theta) < 0:
        raise ValueError("need omega3 != 0 with the sign of cos(theta) and theta != pi/2")
    omega_perp = I3 * omega3 * np.tan(theta) / I1
    return np.array([0.0, omega_perp, omega3]), euler_matrix(0.0, theta, 0.0)


def measure_free_top_rates(rotations, t):
    """Mean Euler-angle rates measured from sampled orientations.

    Parameters
    ----------
    rotations : array_like, shape (N, 3, 3)
        Rotation matrices (rows = body axes in space components), e.g.
        ``FreeRigidBody.rotation_matrices(trajectory)``, sampled densely enough that ``phi`` and
        ``psi`` change by less than pi between samples.
    t : array_like, shape (N,)
        Sample times (s).

    Returns
    -------
    dict
        ``phi_dot``, ``psi_dot`` (least-squares slopes of the unwrapped angles, rad/s),
        ``theta_mean``, ``theta_spread`` (max - min of ``theta``, rad).

    Raises
    ------
    ValueError
        If ``t`` is not a finite 1-D array (and as :func:`mechanics.rigid_body.euler_angles` for
        matrices that are not rotations).

    Examples
    --------
    A simulated plate measured against the closed form of :func:`free_symmetric_top_rates`:

    >>> import numpy as np
    >>> from mechanics import FreeRigidBody, free_symmetric_top_rates
    >>> from mechanics.tops import free_top_initial_state, measure_free_top_rates
    >>> plate = FreeRigidBody(1.0, 1.0, 2.0)
    >>> omega0, R0 = free_top_initial_state(1.0, 2.0, 1.0, 0.1)
    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> tr = plate.simulate(omega0, (0.0, 10.0), t_eval=t, orientation0=R0)
    >>> rates = measure_free_top_rates(plate.rotation_matrices(tr), t)
    >>> bool(np.allclose([rates["phi_dot"], rates["psi_dot"]], free_symmetric_top_rates(1.0, 2.0, 1.0, 0.1),
    ...                  rtol=1e-8))
    True
    >>> round(rates["theta_mean"], 8), rates["theta_spread"] < 1e-10
    (0.1, True)
    """
    from .rigid_body import euler_angles

    t = finite_array("t", t, ndim=1)
    phi, theta, psi = euler_angles(np.asarray(rotations, dtype=float))
    phi, psi = np.unwrap(phi), np.unwrap(psi)
    phi_dot = np.polyfit(t, phi, 1)[0]
    psi_dot = np.polyfit(t, psi, 1)[0]
    return dict(phi_dot=float(phi_dot), psi_dot=float(psi_dot), theta_mean=float(np.mean(theta)),
                theta_spread=float(np.ptp(theta)))


def toss(body, omega0, t_end=4.0, n=4001, orientation0=None):
    """Simulate a tossed free body and measure its wobble, spin and medallion rates.

    The body (a :class:`mechanics.rigid_body.FreeRigidBody` with ``I1 = I2``) is integrated from
    the body angular velocity ``omega0``. Its angular momentum ``L`` (constant in space) is taken
    from the simulation, the orientation is re-expressed relative to a frame whose third axis is
    ``L / |L|``, and the Euler angles of that relative orientation (ZXZ, ``R = R3(psi) R1(theta)
    R3(phi)``) are measured: ``phi_dot`` is the wobble (the symmetry axis ``e3`` circling ``L``),
    ``psi_dot`` the spin relative to the wobble, ``theta`` the tilt between ``e3`` and ``L``.
    The *medallion* is the body point along ``e1`` (a mark on the rim of a plate); its azimuth about
    ``L``, seen from the ground, turns at the mean rate ``medallion``, averaged over the longest
    whole number of turns of ``psi`` in the run (within one turn the azimuth rate oscillates).

    Parameters
    ----------
    body : FreeRigidBody
        The free body; its moments are principal moments about the centre of mass (kg m^2).
    omega0 : array_like, shape (3,)
        Initial angular velocity in body components (rad/s).
    t_end : float, optional
        Length of the simulation (s), > 0. It must contain at least one full turn of ``psi``.
    n : int, optional
        Number of equally spaced samples (>= 10); dense enough that ``phi`` and ``psi`` change by
        less than pi between samples.
    orientation0 : array_like, shape (3, 3), optional
        Initial rotation matrix (rows = body axes in space components); identity by default.

    Returns
    -------
    dict
        ``phi_dot``, ``psi_dot``, ``medallion`` (rad/s), ``theta_mean``, ``theta_spread`` (rad),
        ``omega3`` (initial body component of omega along e3, rad/s), ``L`` (space components of
        the angular momentum, kg m^2/s, shape (3,)), ``t`` (s, shape (n,)), and ``rotations``
        (shape (n, 3, 3): rows are the body axes in components of the ``L`` frame).

    Raises
    ------
    ValueError
        If ``t_end`` is not positive, ``n < 10``, ``omega0`` is zero or not finite, or the run is
        shorter than one turn of ``psi`` (no medallion rate can be measured).

    Examples
    --------
    Feynman's plate tossed with a slight wobble: the wobble is about twice the spin rate, and
    the medallion turns at about ``omega3``:

    >>> from mechanics import FreeRigidBody
    >>> from mechanics.tops import toss
    >>> r = toss(FreeRigidBody(1.0, 1.0, 2.0), [0.0, 0.1, 1.0], t_end=10.0, n=2001)
    >>> round(r["phi_dot"], 4), round(r["psi_dot"], 4), round(r["medallion"], 4)
    (2.0025, -1.0, 1.0025)
    >>> round(r["phi_dot"] / r["psi_dot"], 3)
    -2.002
    """
    from .rigid_body import euler_angles

    t_end = positive("t_end", t_end)
    if int(n) != n or n < 10:
        raise ValueError(f"n must be an integer >= 10, got {n!r}")
    n = int(n)
    omega0 = finite_array("omega0", omega0, shape=(3,))
    if not np.any(omega0):
        raise ValueError("omega0 must not be zero")
    tt = np.linspace(0.0, t_end, n)
    tr = body.simulate(omega0, (0.0, t_end), t_eval=tt, orientation0=orientation0)
    L = body.angular_momentum_space(tr)[:, 0]
    z = L / np.linalg.norm(L)
    helper = np.eye(3)[np.argmin(np.abs(z))]         # the space axis least aligned with L
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    Q = np.array([x, np.cross(z, x), z])             # rows: axes of the L frame in space components
    R_L = body.rotation_matrices(tr) @ Q.T           # body axes in L-frame components
    rates = measure_free_top_rates(R_L, tt)
    medallion = R_L[:, 0, :]
    azimuth = np.unwrap(np.arctan2(medallion[:, 1], medallion[:, 0]))
    psi = np.unwrap(euler_angles(R_L)[2])
    turns = np.floor(np.abs(psi - psi[0]) / (2 * np.pi))
    if turns[-1] < 1:
        raise ValueError("t_end is shorter than one turn of psi: the medallion rate needs a whole turn")
    j = int(np.argmax(turns == turns[-1]))           # first sample after the last whole turn
    rates["medallion"] = float((azimuth[j] - azimuth[0]) / (tt[j] - tt[0]))
    rates["omega3"] = float(tr.y[2, 0])
    rates.update(L=L, t=tt, rotations=R_L)
    return rates


# ------------------------------------------------------------------------------------------------
# Heavy symmetric top: the symbolic model (built once, shared by all instances)
# ------------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def heavy_top_lagrangian(chart: str = "euler"):
    """The heavy top's Lagrangian and its :class:`~mechanics.LagrangianSystem` (cached).

    Parameters
    ----------
    chart : {"euler", "rotated"}
        ``"euler"``: the report's Euler angles, potential ``V = M g l cos(theta)`` (eq. 3.22),
        singular at ``theta = 0, pi`` (figure axis vertical). ``"rotated"``: Euler angles of the
        same body relative to the auxiliary frame ``(x', y', z') = (e~1, e~3, -e~2)``, where the
        vertical ``e~3`` is ``y'`` and the potential is ``V = -M g l sin(theta') cos(phi')``;
        this chart is regular at the upright position (``theta' = pi/2, phi' = pi``) and singular
        only when the figure axis is horizontal along ``-+e~2``.

    Returns
    -------
    (LagrangianSystem, dict)
        The system (coordinates ``theta, phi, psi`` functions of ``t``, state
        ``y = (theta, phi, psi, theta', phi', psi')``) and the sympy symbols
        ``{"t", "I1", "I3", "M", "g", "l", "theta", "phi", "psi"}``.

    Raises
    ------
    ValueError
        If ``chart`` is neither ``"euler"`` nor ``"rotated"``.

    Examples
    --------
    In the Euler chart ``phi`` and ``psi`` are cyclic; ``p_psi = I3 omega3``:

    >>> import sympy as sp
    >>> from mechanics.tops import heavy_top_lagrangian
    >>> top, s = heavy_top_lagrangian()
    >>> top.cyclic_coordinates
    [phi(t), psi(t)]
    >>> sp.factor(top.conserved_momenta[s["psi"]])
    I3*(cos(theta(t))*Derivative(phi(t), t) + Derivative(psi(t), t))
    """
    t = sp.Symbol("t", real=True)
    I1, I3, M, g, l = sp.symbols("I1 I3 M g l", positive=True)
    theta, phi, psi = (sp.Function(n)(t) for n in ("theta", "phi", "psi"))
    thd, phd, psd = theta.diff(t), phi.diff(t), psi.diff(t)
    T = (sp.Rational(1, 2) * I1 * (thd**2 + sp.sin(theta)**2 * phd**2)
         + sp.Rational(1, 2) * I3 * (psd + sp.cos(theta) * phd)**2)
    if chart == "euler":
        V = M * g * l * sp.cos(theta)
    elif chart == "rotated":
        V = -M * g * l * sp.sin(theta) * sp.cos(phi)
    else:
        raise ValueError(f"chart must be 'euler' or 'rotated', got {chart!r}")
    symbols = dict(t=t, I1=I1, I3=I3, M=M, g=g, l=l, theta=theta, phi=phi, psi=psi)
    return LagrangianSystem(T - V, [theta, phi, psi], t), symbols


@lru_cache(maxsize=None)
def _momenta_function():
    """``(I1, I3, theta, phi, psi, theta_dot, phi_dot, psi_dot) -> (p_phi, p_psi)`` from the engine's momenta."""
    system, s = heavy_top_lagrangian("euler")
    p = system.conserved_momenta
    args = (s["I1"], s["I3"], *system._q, *system._u)
    exprs = [system._to_symbols(p[s["phi"]]), system._to_symbols(p[s["psi"]])]
    return sp.lambdify(args, exprs, modules="numpy")


# Rows of C are the auxiliary ("rotated") chart's axes in space components: x' = e~1, y' = e~3,
# z' = -e~2. Body components: R v = R' (C v), so R = R' C and R' = R C^T.
_C = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
_SWITCH = 0.25  # leave a chart when sin(theta) of that chart drops below this


def _euler_rates(theta, psi, omega):
    """Euler-angle rates ``(theta_dot, phi_dot, psi_dot)`` from body ``omega``: the inverse of eq. (2.11).

    At ``sin(theta) = 0`` (gimbal lock) ``phi_dot`` is undefined; there ``phi_dot = 0`` is returned
    and the whole rotation about ``e3`` goes into ``psi_dot = omega3``.
    """
    w1, w2, w3 = omega
    st, ct = np.sin(theta), np.cos(theta)
    theta_dot = w1 * np.cos(psi) - w2 * np.sin(psi)
    lock = np.abs(st) < 1e-12
    phi_dot = np.where(lock, 0.0, (w1 * np.sin(psi) + w2 * np.cos(psi)) / np.where(lock, 1.0, st))
    psi_dot = w3 - phi_dot * ct
    return theta_dot, phi_dot, psi_dot


def _change_chart(y, to_rotated: bool):
    """Convert states ``(6,)`` or ``(6, N)`` between the Euler chart and the rotated chart.

    The rotation matrix and the body angular velocity are chart independent; angles come back in
    the ranges of :func:`mechanics.rigid_body.euler_angles`.
    """
    from .rigid_body import body_angular_velocity, euler_angles, euler_matrix

    y = np.asarray(y, dtype=float)
    theta, phi, psi, thd, phd, psd = y
    R = euler_matrix(phi, theta, psi)
    omega = body_angular_velocity(phi, theta, psi, phd, thd, psd)
    R_new = R @ _C.T if to_rotated else R @ _C
    phi_n, theta_n, psi_n = euler_angles(R_new, atol=1e-6)
    thd_n, phd_n, psd_n = _euler_rates(theta_n, psi_n, omega)
    return np.array([theta_n, phi_n, psi_n, thd_n, phd_n, psd_n], dtype=float)


def _continue_angles(y, previous, dt):
    """Shift ``phi``, ``psi`` of converted samples by multiples of 2 pi to continue ``previous``.

    ``previous`` is the state before the first column of ``y``; each sample is matched to the
    prediction ``angle + rate * dt`` of the sample before it.
    """
    y = y.copy()
    prev = np.asarray(previous, dtype=float)
    for k in range(y.shape[1]):
        for i in (1, 2):
            pred = prev[i] + prev[i + 3] * dt[k]
            y[i, k] += 2 * np.pi * np.round((pred - y[i, k]) / (2 * np.pi))
        prev = y[:, k]
    return y


def _root_towards(f, u0, end):
    """The root of ``f`` between ``u0`` (where ``f > 0``) and ``end = +-1`` (where ``f <= 0``) nearest ``u0``.

    If ``f(end) = 0`` exactly (``b = +-a``: the axis may pass through the vertical) the root at ``end`` is
    divided out first: the turning point is inside if the quotient changes sign, else it is ``end``.
    """
    kw = dict(xtol=1e-15, rtol=4 * np.finfo(float).eps)
    lo, hi = sorted((u0, end))
    if f(end) < 0:
        return brentq(f, lo, hi, **kw)
    q = np.polydiv(f.coeffs, [1.0, -end])[0]
    q = np.poly1d(q)
    if np.sign(q(u0)) != np.sign(q(end)) and q(end) != 0:
        return brentq(q, lo, hi, **kw)
    return end


class HeavySymmetricTop:
    """A heavy symmetric top with a fixed pivot (report section 3.3).

    Parameters
    ----------
    I1 : float
        Moment of inertia about a horizontal axis through the pivot, kg m^2 (``I1 = I2``).
    I3 : float
        Moment of inertia about the symmetry (figure) axis ``e3``, kg m^2.
    M : float
        Mass in kg.
    l : float
        Distance from the pivot to the centre of mass, m.
    g : float, default 9.81
        Gravitational acceleration, m/s^2 (positive: the top is heavy).

    Notes
    -----
    State vector ``y = (theta, phi, psi, theta_dot, phi_dot, psi_dot)`` with the report's Euler
    angles (the row names of a :meth:`simulate` trajectory: ``tr["phi_dot"]``). Lagrangian (corrected eq. 3.24)
    ``L = I1 (theta_dot^2 + sin^2(theta) phi_dot^2)/2 + I3 (psi_dot + cos(theta) phi_dot)^2/2
    - M g l cos(theta)``; ``phi`` and ``psi`` are cyclic, so
    ``p_psi = I3 (psi_dot + cos(theta) phi_dot) = I3 omega3`` and
    ``p_phi = I1 sin^2(theta) phi_dot + p_psi cos(theta)`` are conserved, and so is the energy
    ``E = T + V``. The equations are built by :class:`mechanics.LagrangianSystem` and compiled
    with ``to_numeric``. They are singular at ``theta = 0, pi``; :meth:`simulate` switches to a
    rotated Euler chart near the vertical (see there).

    Attributes
    ----------
    I1, I3, M, l, g : float
        The validated parameters (kg m^2, kg, m, m/s^2).
    parameters : dict
        ``{"I1", "I3", "M", "g", "l"}`` with their values.
    system : LagrangianSystem
        The Euler-chart system of :func:`heavy_top_lagrangian`.
    numeric : NumericLagrangianSystem
        Its numeric form with these values.

    Raises
    ------
    ValueError
        If a moment, the mass, the length or ``g`` is not positive.

    Examples
    --------
    A toy top released at 60 degrees with spin 50 turns/s and no precession: it nutates
    between the turning points of :meth:`turning_points`, keeping its energy:

    >>> import numpy as np
    >>> from mechanics import HeavySymmetricTop
    >>> top = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)
    >>> lo, hi = top.turning_points(np.pi / 3, 0.0, 100 * np.pi)
    >>> round(lo, 6), round(hi, 6)
    (1.047198, 1.513991)
    >>> tr = top.simulate([np.pi / 3, 0.0, 0.0, 0.0, 0.0, 100 * np.pi], (0.0, 0.5))
    >>> bool(np.isclose(tr["theta"].max(), hi, atol=1e-3)), bool(tr["theta"].min() >= lo - 1e-9)
    (True, True)
    >>> bool(np.allclose(top.energy(tr), top.energy(tr)[0], rtol=1e-9))
    True
    """

    def __init__(self, I1, I3, M, l, g=9.81):
        self.I1 = positive("I1", I1)
        self.I3 = positive("I3", I3)
        self.M = positive("M", M)
        self.l = positive("l", l)
        self.g = positive("g", g)
        self.parameters = dict(I1=self.I1, I3=self.I3, M=self.M, g=self.g, l=self.l)
        self.system = heavy_top_lagrangian("euler")[0]
        self.numeric = self.system.to_numeric(self.parameters, _reference="numpy")
        self._numeric_rotated = None

    def __repr__(self) -> str:
        return (f"HeavySymmetricTop(I1={self.I1:g}, I3={self.I3:g}, M={self.M:g}, l={self.l:g}, "
                f"g={self.g:g})")

    @property
    def mgl(self) -> float:
        """``M g l`` in J (the depth of the potential)."""
        return self.M * self.g * self.l

    # -- equations and invariants --------------------------------------------------------------
    @property
    def rhs(self):
        """``rhs(t, y) -> dy/dt`` in the Euler chart (singular at ``sin(theta) = 0``).

        The engine's right-hand side itself (:attr:`NumericLagrangianSystem.rhs
        <mechanics.NumericLagrangianSystem.rhs>`), which carries compiled code, so that
        ``mechanics.simulate(top.rhs, y0, ...)`` takes the fast path.
        """
        return self.numeric.rhs

    def accelerations(self, t, y) -> np.ndarray:
        """``(theta'', phi'', psi'')`` in rad/s^2 in the Euler chart, for a state ``(6,)`` or states ``(6, N)``.

        Raises
        ------
        ValueError
            At ``sin(theta) = 0`` (the Euler chart is singular there), or for a wrong shape.

        Examples
        --------
        >>> top = HeavySymmetricTop(I1=1.0, I3=0.5, M=1.0, l=1.0, g=9.81)
        >>> a = top.accelerations(0.0, [np.pi / 2, 0.0, 0.0, 0.0, 0.0, 0.0])   # horizontal, at rest
        >>> round(float(a[0]), 12), bool(np.allclose(a[1:], 0.0))             # theta'' = M g l / I1
        (9.81, True)
        """
        y = finite_array("y", y)
        if y.ndim == 0 or y.ndim > 2 or y.shape[0] != 6:
            raise ValueError(f"y must have shape (6,) or (6, N), got {y.shape}")
        if y.ndim == 1:
            return self.numeric.accelerations(float(t), y)
        tt = np.broadcast_to(np.asarray(t, dtype=float), y.shape[1:])
        return np.column_stack([self.numeric.accelerations(float(tt[k]), y[:, k]) for k in range(y.shape[1])])

    def energy(self, y):
        """Total energy ``E = T + V`` in J for a state ``(6,)``, states ``(6, N)`` or a Trajectory.

        Examples
        --------
        >>> HeavySymmetricTop(I1=1.0, I3=0.5, M=2.0, l=0.5, g=10.0).energy([0.0, 0.0, 0.0, 0.0, 0.0, 2.0])
        11.0
        """
        return self.numeric.energy(y)

    def conserved_momenta(self, y):
        """``(p_phi, p_psi)`` in kg m^2/s for a state ``(6,)``, states ``(6, N)`` or a Trajectory.

        ``p_psi = I3 (psi_dot + cos(theta) phi_dot)``, ``p_phi = I1 sin^2(theta) phi_dot + p_psi cos(theta)``
        (report eqs. 3.25-3.26), evaluated from the engine's conserved momenta.
        """
        if isinstance(y, Trajectory):
            y = self.numeric._check_trajectory(y, "y").y
        y = np.asarray(y, dtype=float)
        p_phi, p_psi = _momenta_function()(self.I1, self.I3, *y)
        if y.ndim == 1:
            return float(p_phi), float(p_psi)
        shape = y.shape[1:]
        return np.broadcast_to(p_phi, shape).copy(), np.broadcast_to(p_psi, shape).copy()

    def effective_potential(self, theta, p_phi, p_psi):
        """``V_eff = (p_phi - p_psi cos(theta))^2 / (2 I1 sin^2(theta)) + M g l cos(theta)`` in J.

        The reduced energy is ``E' = E - p_psi^2/(2 I3) = I1 theta_dot^2 / 2 + V_eff(theta)``.
        ``theta`` in rad (array allowed); infinite at ``sin(theta) = 0`` unless the numerator vanishes.
        """
        theta = finite_array("theta", theta)
        if np.any((theta < 0) | (theta > np.pi)):
            raise ValueError("theta must lie in [0, pi]")
        p_phi = finite("p_phi", p_phi)
        p_psi = finite("p_psi", p_psi)
        s2 = np.sin(theta)**2
        num = (p_phi - p_psi * np.cos(theta))**2
        with np.errstate(divide="ignore", invalid="ignore"):
            kin = np.where(num == 0, 0.0, num / (2 * self.I1 * s2))
        out = kin + self.mgl * np.cos(theta)
        return float(out) if out.ndim == 0 else out

    def _initial(self, theta0, phi_dot0, psi_dot0, theta_dot0):
        theta0 = in_range("theta0", theta0, 0.0, np.pi)
        phi_dot0 = finite("phi_dot0", phi_dot0)
        psi_dot0 = finite("psi_dot0", psi_dot0)
        theta_dot0 = finite("theta_dot0", theta_dot0)
        return theta0, phi_dot0, psi_dot0, theta_dot0

    def cubic_parameters(self, theta0, phi_dot0, psi_dot0, theta_dot0=0.0) -> dict:
        """The constants ``alpha, kappa, a, b`` of report eq. (3.30) for the given initial state.

        ``alpha = 2 E'/I1``, ``kappa = 2 M g l / I1`` (returned under the key ``"beta"``, the report's
        name for it), ``a = p_psi / I1``, ``b = p_phi / I1``, computed without cancellation:
        ``alpha = theta_dot0^2 + sin^2(theta0) phi_dot0^2 + kappa cos(theta0)``.
        Also returned: ``u0 = cos(theta0)``, ``p_phi``, ``p_psi``.
        """
        th, phd, psd, thd = self._initial(theta0, phi_dot0, psi_dot0, theta_dot0)
        u0, s2 = np.cos(th), np.sin(th)**2
        p_psi = self.I3 * (psd + phd * u0)
        p_phi = self.I1 * s2 * phd + p_psi * u0
        beta = 2 * self.mgl / self.I1
        alpha = thd**2 + s2 * phd**2 + beta * u0
        return dict(alpha=alpha, beta=beta, a=p_psi / self.I1, b=p_phi / self.I1, u0=u0,
                    p_phi=p_phi, p_psi=p_psi)

    def cubic(self, theta0, phi_dot0, psi_dot0, theta_dot0=0.0) -> np.poly1d:
        """The cubic ``f(u) = (1 - u^2)(alpha - kappa u) - (b - a u)^2`` of report eq. (3.33).

        ``u_dot^2 = f(u)`` with ``u = cos(theta)``. Returned as a :class:`numpy.poly1d` (callable;
        ``.coeffs`` are ``(kappa, -(alpha + a^2), 2 a b - kappa, alpha - b^2)``, highest power first;
        ``kappa = 2 M g l / I1``, see :meth:`cubic_parameters`).
        """
        c = self.cubic_parameters(theta0, phi_dot0, psi_dot0, theta_dot0)
        al, be, a, b = c["alpha"], c["beta"], c["a"], c["b"]
        return np.poly1d([be, -(al + a * a), 2 * a * b - be, al - b * b])

    def turning_points(self, theta0, phi_dot0, psi_dot0, theta_dot0=0.0):
        """Nutation limits ``(theta_min, theta_max)`` in rad from the roots of ``f(u)`` in ``[-1, 1]``.

        ``f(u0) = sin^2(theta0) theta_dot0^2 >= 0`` at ``u0 = cos(theta0)`` and ``f(+-1) <= 0``, so one
        root lies on each side of ``u0``; they are found by bracketing (Brent). When ``f(u0) = 0``
        (``theta_dot0 = 0``: the start is a turning point, or ``theta0 = 0, pi``) the root ``u0``
        is divided out exactly and the other turning point is the smaller root of the remaining
        quadratic (a double root, steady precession, gives ``theta_min = theta_max``).

        For the upright start ``theta0 = 0, theta_dot0 = 0`` below the stability threshold
        (:meth:`sleeping_top_stable` false) the upright top is an unstable equilibrium; the range
        returned is ``(0, arccos(a^2/kappa - 1))``, that of the motion which leaves it under an
        arbitrarily small perturbation. Above the threshold it is ``(0, 0)``.
        """
        c = self.cubic_parameters(theta0, phi_dot0, psi_dot0, theta_dot0)
        f = self.cubic(theta0, phi_dot0, psi_dot0, theta_dot0)
        u0 = c["u0"]
        th0 = float(theta0)
        at_pole = np.sin(th0) < 1e-12
        if at_pole and theta_dot0 == 0.0:
            # f(u) = (1 -+ u)^2 (+-beta (1 +- u) - a^2): a double root at the pole, divided out exactly
            ratio = c["a"]**2 / c["beta"]
            if u0 > 0:
                return (0.0, float(np.arccos(min(ratio - 1.0, 1.0))))
            return (float(np.pi), float(np.pi))
        if theta_dot0 == 0.0 or at_pole:
            u0 = 1.0 if (at_pole and u0 > 0) else (-1.0 if at_pole else u0)
            c3, c2, c1, _ = f.coeffs
            q2 = c3
            q1 = c2 + u0 * q2
            q0 = c1 + u0 * q1
            disc = max(q1 * q1 - 4 * q2 * q0, 0.0)
            # smaller root of q2 u^2 + q1 u + q0 (q2 = beta > 0), in a cancellation-free form
            if q1 >= 0:
                u_other = (-q1 - np.sqrt(disc)) / (2 * q2)
            else:
                u_other = 2 * q0 / (-q1 + np.sqrt(disc))
            u_other = float(np.clip(u_other, -1.0, 1.0))
            th_other = float(np.arccos(u_other))
            th_start = 0.0 if (at_pole and u0 > 0) else (np.pi if at_pole else th0)
            return (min(th_start, th_other), max(th_start, th_other))
        return (float(np.arccos(_root_towards(f, u0, 1.0))), float(np.arccos(_root_towards(f, u0, -1.0))))

    def nutation_period(self, theta0, phi_dot0, psi_dot0, theta_dot0=0.0) -> float:
        """Period of the nutation ``theta(t)`` in s, exactly, from an elliptic integral.

        With the roots ``u1 <= u2`` in ``[-1, 1]`` (the turning points) and ``u3 >= 1`` of
        ``f(u) = kappa (u - u1)(u2 - u)(u3 - u)`` (``kappa = 2 M g l / I1``),
        ``T = 2 int_{u1}^{u2} du / sqrt(f) = 4 K(m) / sqrt(kappa (u3 - u1))`` with
        ``m = (u2 - u1)/(u3 - u1)`` and ``K`` the complete elliptic integral of the first kind
        (parameter convention of :func:`scipy.special.ellipk`). For steady precession (``u1 = u2``)
        this is the period of small nutations; for a fast top it tends to ``2 pi I1 / (I3 omega3)``.
        Raises ValueError for the sleeping and hanging equilibria (no nutation).
        """
        from scipy.special import ellipk

        c = self.cubic_parameters(theta0, phi_dot0, psi_dot0, theta_dot0)
        th_min, th_max = self.turning_points(theta0, phi_dot0, psi_dot0, theta_dot0)
        u2, u1 = np.cos(th_min), np.cos(th_max)
        u3 = (c["alpha"] + c["a"]**2) / c["beta"] - u1 - u2   # Vieta: u1 + u2 + u3 = (alpha + a^2)/beta
        if u3 - u1 <= 0 or np.sin(th_min) == 0 and np.sin(th_max) == 0:
            raise ValueError("no nutation: the top is at an equilibrium on the vertical")
        m = (u2 - u1) / (u3 - u1)
        return float(4.0 * ellipk(m) / np.sqrt(c["beta"] * (u3 - u1)))

    # -- stability of the sleeping top ---------------------------------------------------------
    @property
    def critical_spin(self) -> float:
        """``omega_c = 2 sqrt(I1 M g l) / I3`` (rad/s): the sleeping top is stable for ``|omega3| > omega_c``."""
        return 2.0 * np.sqrt(self.I1 * self.mgl) / self.I3

    def sleeping_top_stable(self, omega3) -> bool:
        """Whether the upright top spinning at ``omega3`` (rad/s) is stable: ``omega3^2 > 4 I1 M g l / I3^2``.

        At ``theta = 0`` (``u = 1``) with ``theta_dot = 0``, ``p_phi = p_psi``, ``alpha = kappa`` and
        ``f(u) = (1 - u)^2 (kappa (1 + u) - a^2)`` (``kappa = 2 M g l / I1``): the third root
        ``a^2/kappa - 1`` lies beyond ``u = 1`` (no motion away from the vertical) exactly when
        ``a^2 > 2 kappa``.
        """
        omega3 = finite("omega3", omega3)
        return bool(omega3 * omega3 > 4.0 * self.I1 * self.mgl / self.I3**2)

    # -- simulation ----------------------------------------------------------------------------
    def _rotated(self):
        if self._numeric_rotated is None:
            self._numeric_rotated = heavy_top_lagrangian("rotated")[0].to_numeric(self.parameters, _reference="numpy")
        return self._numeric_rotated

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (theta, phi, psi, theta_dot, phi_dot, psi_dot)``.

        The Euler-angle equations (:meth:`rhs`) are used while ``sin(theta) >= 0.25``. Near the
        vertical, and from the upright start ``theta = 0`` (the sleeping top), the integration
        continues in the rotated Euler chart of :func:`heavy_top_lagrangian`, which is regular
        there; a chart change is a terminal event of the solver, and the rotation matrix and the
        body angular velocity are carried over exactly. The trajectory returned is always in the
        report's Euler angles.

        At ``theta = 0`` exactly only ``phi + psi`` is defined; samples there have ``phi_dot = 0``
        and ``psi_dot = omega3``, and the split of the angle follows
        :func:`mechanics.rigid_body.euler_angles`, continued by multiples of 2 pi from the previous
        sample (samples taken in the rotated chart have ``phi`` and ``psi`` made continuous this way).

        Parameters
        ----------
        y0 : array_like, shape (6,)
            Initial state; ``theta`` in ``[0, pi]``.
        t_span, t_eval, **options
            As in :func:`mechanics.integrate.simulate` (``events`` is not supported here).

        Returns
        -------
        Trajectory
            ``y`` of shape (6, N), rows named ``theta, phi, psi, theta_dot, phi_dot, psi_dot``
            (the coordinates of :func:`heavy_top_lagrangian`); ``info["charts"]`` lists the segments
            as ``(t_start, chart)``, ``info["compiled"]`` is true if every segment ran compiled.
        """
        y0 = finite_array("y0", y0, shape=(6,))
        in_range("theta", y0[0], 0.0, np.pi)
        if "events" in options:
            raise ValueError("events are not supported by HeavySymmetricTop.simulate")
        if len(t_span) != 2:
            raise ValueError(f"t_span must be a pair (t0, t1), got {t_span!r}")
        t0, t1 = finite("t_span[0]", t_span[0]), finite("t_span[1]", t_span[1])
        direction = 1.0 if t1 >= t0 else -1.0
        t_eval = None if t_eval is None else finite_array("t_eval", t_eval, ndim=1)

        def leave(t, y):
            return np.sin(y[0]) - _SWITCH
        leave.terminal = True
        leave.direction = -1

        rotated = bool(np.sin(y0[0]) < _SWITCH)
        y = _change_chart(y0, True) if rotated else y0.copy()
        t_now, anchor_t, anchor = t0, t0, y0.copy()
        ts, ys, charts, nfev, compiled = [], [], [], 0, True
        for _ in range(100000):
            charts.append((t_now, "rotated" if rotated else "euler"))
            rhs = self._rotated().rhs if rotated else self.numeric.rhs
            seg_eval = None
            if t_eval is not None:
                seg_eval = t_eval[(t_eval - t_now) * direction >= 0]
                if seg_eval.size == 0:
                    seg_eval = None
            tr = _simulate(rhs, y, (t_now, t1), t_eval=seg_eval, events=leave, **options)
            nfev += tr.nfev
            compiled = compiled and bool(tr.info.get("compiled"))
            te = tr.info["t_events"][0]
            t_seg, y_seg = tr.t, tr.y
            if te.size:  # samples at and after the switch belong to the next segment
                keep = (t_seg - te[0]) * direction < 0
                t_seg, y_seg = t_seg[keep], y_seg[:, keep]
            if t_seg.size:
                if rotated:
                    y_seg = _continue_angles(_change_chart(y_seg, False), anchor, np.diff(
                        np.concatenate([[anchor_t], t_seg])))
                    if t_seg[0] == t0:
                        y_seg[:, 0] = y0
                ts.append(t_seg)
                ys.append(y_seg)
                anchor_t, anchor = t_seg[-1], y_seg[:, -1]
            if not te.size:
                break
            t_now = float(te[0])
            y_event = tr.info["y_events"][0][0]
            if rotated:  # back to Euler angles, continuous with what came before
                y = _continue_angles(_change_chart(y_event, False)[:, None], anchor,
                                     [t_now - anchor_t])[:, 0]
                anchor = y
            else:
                anchor, y = y_event, _change_chart(y_event, True)
            anchor_t = t_now
            rotated = not rotated
        else:  # pragma: no cover
            raise RuntimeError("too many chart changes")
        if not ts:
            raise ValueError("t_eval selects no sample")
        return Trajectory(t=np.concatenate(ts), y=np.concatenate(ys, axis=1), nfev=nfev,
                          method=options.get("method", "DOP853"), info={"charts": charts, "compiled": compiled},
                          **self.numeric._state_names)

    # -- geometry ------------------------------------------------------------------------------
    @staticmethod
    def locus(trajectory):
        """The trace of the figure axis ``e3`` on the unit sphere, shape (3, N), space components.

        ``e3 = (sin(theta) sin(phi), -sin(theta) cos(phi), cos(theta))``, the third row of
        :func:`mechanics.rigid_body.euler_matrix`. Accepts a Trajectory or states ``(6, N)``.
        """
        from .rigid_body import euler_matrix

        y = trajectory.y if isinstance(trajectory, Trajectory) else np.asarray(trajectory, dtype=float)
        R = euler_matrix(y[1], y[0], y[2])
        return np.moveaxis(R[..., 2, :], -1, 0)


def simulated_period(top, y0, t_end, n=20001):
    """Nutation period of a heavy top measured from a simulation: mean time between maxima of theta.

    The top is integrated over ``[0, t_end]`` on ``n`` equally spaced samples; each interior local
    maximum of ``theta(t)`` is refined by the vertex of the parabola through it and its two
    neighbours (error of order ``dt^3``), and the mean spacing of the refined maxima is returned.
    It measures what :meth:`HeavySymmetricTop.nutation_period` computes in closed form.

    Parameters
    ----------
    top : HeavySymmetricTop
        The top.
    y0 : array_like, shape (6,)
        Initial state ``(theta, phi, psi, theta_dot, phi_dot, psi_dot)`` (rad, rad/s); ``theta``
        measured from the upward vertical.
    t_end : float
        Length of the run (s), > 0; it must contain at least two maxima of ``theta``.
    n : int, optional
        Number of samples (>= 10).

    Returns
    -------
    float
        Mean time between successive maxima of ``theta`` (s).

    Raises
    ------
    ValueError
        If ``t_end`` is not positive, ``n < 10``, or fewer than two maxima of ``theta`` occur (run too
        short, or no nutation: steady precession or a sleeping top).

    Examples
    --------
    The measured period agrees with the elliptic-integral one of
    :meth:`HeavySymmetricTop.nutation_period`:

    >>> import numpy as np
    >>> from mechanics import HeavySymmetricTop
    >>> from mechanics.tops import simulated_period
    >>> top = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)
    >>> T = simulated_period(top, [np.pi / 3, 0.0, 0.0, 0.0, 0.0, 100 * np.pi], 1.0, n=2001)
    >>> round(T, 6), bool(np.isclose(T, top.nutation_period(np.pi / 3, 0.0, 100 * np.pi), rtol=1e-6))
    (0.405152, True)
    """
    t_end = positive("t_end", t_end)
    if int(n) != n or n < 10:
        raise ValueError(f"n must be an integer >= 10, got {n!r}")
    tr = top.simulate(y0, (0.0, t_end), t_eval=np.linspace(0.0, t_end, int(n)))
    th, dt = tr.y[0], tr.t[1] - tr.t[0]
    k = np.where((th[1:-1] > th[:-2]) & (th[1:-1] >= th[2:]))[0] + 1          # maxima of theta
    if len(k) < 2:
        raise ValueError("fewer than two maxima of theta in [0, t_end]: lengthen t_end (or the top "
                         "does not nutate)")
    y_a, y_b, y_c = th[k - 1], th[k], th[k + 1]
    curvature = y_a - 2 * y_b + y_c
    shift = np.where(curvature != 0, 0.5 * (y_a - y_c) / np.where(curvature != 0, curvature, 1.0), 0.0)
    t_max = tr.t[k] + shift * dt                                                # parabolic refinement
    return float(np.mean(np.diff(t_max)))


# ------------------------------------------------------------------------------------------------
# The heavy top near steady precession: the two rates, Routh's reduction and the nutation mode
# ------------------------------------------------------------------------------------------------
def steady_precession_rates(top, theta0: float, omega3: float) -> tuple:
    """The slow and the fast rate ``phi'`` (rad/s) of steady precession of a heavy top.

    Roots of ``I1 cos(theta0) phi'^2 - I3 omega3 phi' + M g l = 0`` (the ``theta`` equation with
    ``theta'' = theta' = 0``).

    Parameters
    ----------
    top : HeavySymmetricTop
        Supplies ``I1``, ``I3`` (kg m^2) and ``mgl`` (J).
    theta0 : float
        Tilt of the figure axis from the upward vertical (rad), strictly between 0 and ``pi/2``.
    omega3 : float
        Spin ``omega3 = psi' + phi' cos(theta)`` about the figure axis (rad/s).

    Returns
    -------
    (slow, fast) : tuple of float
        The two precession rates (rad/s), ordered by magnitude.

    Raises
    ------
    ValueError
        If ``theta0`` is outside ``(0, pi/2)`` or the spin is too slow for steady precession
        (``I3^2 omega3^2 < 4 I1 M g l cos(theta0)``; the message gives the least spin).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.tops import HeavySymmetricTop, steady_precession_rates
    >>> top = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)
    >>> [round(r, 4) for r in steady_precession_rates(top, np.pi / 3, 100 * np.pi)]
    [4.2942, 29.4139]
    """
    theta0 = in_range("theta0", theta0, 0.0, np.pi / 2)
    if theta0 in (0.0, np.pi / 2):
        raise ValueError(f"theta0 must lie strictly between 0 and pi/2, got {theta0!r}")
    omega3 = finite("omega3", omega3)
    a, b, c = top.I1 * np.cos(theta0), -top.I3 * omega3, top.mgl
    disc = b * b - 4 * a * c
    if disc < 0:
        least = 2 * np.sqrt(top.I1 * top.mgl * np.cos(theta0)) / top.I3
        raise ValueError(f"omega3 = {omega3:.6g} rad/s is too slow for steady precession at theta0 = "
                         f"{theta0:.6g} rad: |omega3| must be at least {least:.6g} rad/s")
    root = np.sqrt(disc)
    q = -0.5 * (b + np.copysign(root, b))        # the stable form of the quadratic formula
    r1, r2 = q / a, c / q
    slow, fast = sorted((r1, r2), key=abs)
    return float(slow), float(fast)


@lru_cache(maxsize=None)
def reduced_top_lagrangian() -> LagrangianSystem:
    """Routh's reduction of the heavy symmetric top: ``L = I1 theta'^2/2 - V_eff(theta)``.

    ``V_eff = (p_phi - p_psi cos(theta))^2 / (2 I1 sin^2(theta)) + M g l cos(theta)``, with the
    conserved momenta ``p_phi``, ``p_psi`` as parameters. Its equilibria are the tilts of steady
    precession; its normal mode about one is the nutation (:func:`nutation_frequency`). The
    constant ``p_psi^2/(2 I3)`` is left out.

    Returns
    -------
    LagrangianSystem
        One coordinate ``theta(t)`` (from the upward vertical), state ``y = (theta, theta')``;
        parameters the sympy symbols ``I_1`` (kg m^2), ``M`` (kg), ``g`` (m/s^2), ``l`` (m)
        (positive) and ``p_phi``, ``p_psi`` (J s, real). The same (cached) object on every call.

    Examples
    --------
    >>> from mechanics.tops import reduced_top_lagrangian
    >>> sorted(map(str, reduced_top_lagrangian().parameters))
    ['I_1', 'M', 'g', 'l', 'p_phi', 'p_psi']
    """
    t = sp.Symbol("t")
    I1, M, g, l = sp.symbols("I_1 M g l", positive=True)
    p_phi, p_psi = sp.symbols("p_phi p_psi", real=True)
    theta = sp.Function("theta")(t)
    V_eff = (p_phi - p_psi * sp.cos(theta)) ** 2 / (2 * I1 * sp.sin(theta) ** 2) + M * g * l * sp.cos(theta)
    return LagrangianSystem(I1 * theta.diff(t) ** 2 / 2 - V_eff, [theta], t)


def nutation_frequency(top, theta0: float, phi_dot: float, omega3: float) -> float:
    """Angular frequency (rad/s) of small nutations about steady precession at ``(theta0, phi_dot)``.

    ``omega_n^2 = [(I3 omega3 - 2 I1 phi' cos(theta0))^2 + I1^2 phi'^2 sin^2(theta0)] / I1^2``, the
    curvature of ``V_eff`` at its minimum divided by ``I1`` (for a fast top and slow precession it
    tends to ``I3 omega3 / I1``).

    Parameters
    ----------
    top : HeavySymmetricTop
        Supplies ``I1`` and ``I3`` (kg m^2), both ``> 0``.
    theta0 : float
        Tilt of steady precession from the upward vertical (rad).
    phi_dot : float
        A rate of steady precession at ``theta0`` (rad/s), from :func:`steady_precession_rates`;
        this is not checked.
    omega3 : float
        Spin about the figure axis (rad/s).

    Returns
    -------
    float
        The nutation frequency (rad/s).

    Raises
    ------
    ValueError
        If an angle or rate is not finite, or ``I1`` or ``I3`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.tops import HeavySymmetricTop, nutation_frequency, steady_precession_rates
    >>> top = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)
    >>> slow, fast = steady_precession_rates(top, np.pi / 3, 100 * np.pi)
    >>> round(nutation_frequency(top, np.pi / 3, slow, 100 * np.pi), 4)
    13.0988
    """
    theta0, phi_dot, omega3 = finite("theta0", theta0), finite("phi_dot", phi_dot), finite("omega3", omega3)
    I1, I3 = positive("I1", top.I1), positive("I3", top.I3)
    w2 = ((I3 * omega3 - 2 * I1 * phi_dot * np.cos(theta0)) ** 2
          + (I1 * phi_dot * np.sin(theta0)) ** 2) / I1 ** 2
    return float(np.sqrt(w2))


__all__ += ["steady_precession_rates", "reduced_top_lagrangian", "nutation_frequency"]
