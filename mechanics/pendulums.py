"""The spherical pendulum and the double pendulum (report section 3.1).

Both classes build their equations of motion with :class:`mechanics.LagrangianSystem`
from the Lagrangians of report section 3.1 and delegate the numerics (``rhs``,
``energy``) to the :class:`mechanics.NumericLagrangianSystem` returned by
``to_numeric``. Their ``simulate`` methods end in :func:`mechanics.integrate.simulate`.

State vectors (angles in rad, rates in rad/s, measured from the downward vertical):

* :class:`SphericalPendulum`: ``y = (theta, phi, theta_dot, phi_dot)``, ``theta`` the polar angle
  from the downward vertical, ``phi`` the azimuth about the upward ``z`` axis.
* :class:`DoublePendulum`: ``y = (theta1, theta2, omega1, omega2)``.

The spherical pendulum's ``(theta, phi)`` equations are singular at the poles
``sin(theta) = 0`` (``phi_ddot`` contains ``1/tan(theta)``, and ``phi_dot = L_z / (m l^2 sin^2 theta)``
is unbounded there). :meth:`SphericalPendulum.simulate` therefore integrates the motion in
Cartesian coordinates on the sphere (no singularity) and converts back to ``(theta, phi)``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import sympy as sp

from ._validation import finite_array, positive
from ._common import _states_of
from .integrate import Trajectory, simulate as _simulate
from ._codegen import compile_rhs, function_source
from ._compiled import CompiledRHS
from .lagrangian import LagrangianSystem

__all__ = [
    "SphericalPendulum",
    "DoublePendulum",
    "spherical_pendulum_lagrangian",
    "double_pendulum_lagrangian",
    "double_pendulum_accelerations",
    "DrivenDampedPendulum",
    "driven_damped_pendulum_lagrangian",
    "bifurcation_diagram",
    "stroboscopic_period",
    "FoucaultPendulum",
    "wrap_angle",
]

# ---------------------------------------------------------------------------------------------
# Symbolic systems (built once per process)
# ---------------------------------------------------------------------------------------------


@lru_cache(maxsize=None)
def spherical_pendulum_lagrangian() -> LagrangianSystem:
    """The spherical pendulum as a :class:`LagrangianSystem`.

    ``L = m l^2 (theta'^2 + phi'^2 sin^2 theta) / 2 + m g l cos theta`` (report section 3.1.1), with
    coordinates ``theta(t), phi(t)`` and parameters ``m, l, g`` (sympy symbols of those names).

    Returns
    -------
    LagrangianSystem
        Coordinates ``theta(t)`` (polar angle from the downward vertical, rad) and ``phi(t)``
        (azimuth about the upward ``z`` axis, rad), state ``y = (theta, phi, theta', phi')``;
        parameters the positive symbols ``m`` (kg), ``l`` (m), ``g`` (m/s^2). The kinetic energy
        is derived from the Cartesian position, not typed in. The same (cached) object on every
        call.

    Examples
    --------
    The azimuth is cyclic, so its momentum, the vertical angular momentum, is conserved:

    >>> from mechanics import spherical_pendulum_lagrangian
    >>> sph = spherical_pendulum_lagrangian()
    >>> sph.coordinates
    [theta(t), phi(t)]
    >>> sph.conserved_momenta
    {phi(t): l**2*m*sin(theta(t))**2*Derivative(phi(t), t)}
    """
    t = sp.Symbol("t", real=True)
    m, l, g = sp.symbols("m l g", positive=True)
    th, ph = sp.Function("theta")(t), sp.Function("phi")(t)
    # Kinetic energy from the Cartesian position (not typed in from the report).
    r = sp.Matrix([l * sp.sin(th) * sp.cos(ph), l * sp.sin(th) * sp.sin(ph), -l * sp.cos(th)])
    v = r.diff(t)
    T = sp.trigsimp(sp.expand(m * v.dot(v) / 2))
    V = m * g * r[2]
    return LagrangianSystem(T - V, [th, ph], t)


@lru_cache(maxsize=None)
def double_pendulum_lagrangian() -> LagrangianSystem:
    """The planar double pendulum as a :class:`LagrangianSystem`.

    Coordinates ``theta1(t), theta2(t)`` (from the downward vertical), parameters
    ``m1, m2, l1, l2, g``; positions ``r1 = l1 (sin theta1, -cos theta1)``,
    ``r2 = r1 + l2 (sin theta2, -cos theta2)`` (report section 3.1.2).

    Returns
    -------
    LagrangianSystem
        Coordinates ``theta1(t), theta2(t)`` (rad, counter-clockwise from the downward
        vertical), state ``y = (theta1, theta2, theta1', theta2')``; parameters the positive
        symbols ``m1, m2`` (kg), ``l1, l2`` (m) and ``g`` (m/s^2). The same (cached) object on
        every call.

    Examples
    --------
    The mass matrix couples the arms through ``cos(theta1 - theta2)``:

    >>> from mechanics import double_pendulum_lagrangian
    >>> double_pendulum_lagrangian().mass_matrix
    Matrix([
    [                l1**2*m1 + l1**2*m2, l1*l2*m2*cos(theta1(t) - theta2(t))],
    [l1*l2*m2*cos(theta1(t) - theta2(t)),                            l2**2*m2]])
    """
    t = sp.Symbol("t", real=True)
    m1, m2, l1, l2, g = sp.symbols("m1 m2 l1 l2 g", positive=True)
    th1, th2 = sp.Function("theta1")(t), sp.Function("theta2")(t)
    r1 = sp.Matrix([l1 * sp.sin(th1), -l1 * sp.cos(th1)])
    r2 = r1 + sp.Matrix([l2 * sp.sin(th2), -l2 * sp.cos(th2)])
    # Velocities are sums of arm terms l_k theta_k' e(theta_k), e(a) = (cos a, sin a), and
    # e(a) . e(b) = cos(a - b): T = sum_i m_i/2 sum_{j,k <= i} l_j l_k theta_j' theta_k' cos(theta_j - theta_k).
    # (Equal to m1 |r1'|^2/2 + m2 |r2'|^2/2, checked in the tests; this form avoids a trigsimp.)
    arms = [(l1, th1), (l2, th2)]

    def vv(n):  # |r_n'|^2
        return sum(lj * lk * qj.diff(t) * qk.diff(t) * sp.cos(qj - qk)
                   for lj, qj in arms[:n] for lk, qk in arms[:n])

    T = sp.expand(m1 * vv(1) / 2 + m2 * vv(2) / 2)
    V = m1 * g * r1[1] + m2 * g * r2[1]
    return LagrangianSystem(sp.expand(T - V), [th1, th2], t)


@lru_cache(maxsize=64)
def _numeric(kind: str, values: tuple):
    """Compiled numeric system, cached per parameter set (compiling costs ~0.1 s)."""
    if kind == "spherical":
        system = spherical_pendulum_lagrangian()
        names = ("m", "l", "g")
    else:
        system = double_pendulum_lagrangian()
        names = ("m1", "m2", "l1", "l2", "g")
    return system.to_numeric(dict(zip(names, values)), _reference="numpy")


def _states(y, n_state: int, name: str = "y") -> np.ndarray:
    """``y`` as a float array with first axis ``n_state`` (one state or many)."""
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 0 or arr.shape[0] != n_state:
        raise ValueError(f"{name} must have shape ({n_state},) or ({n_state}, ...), got {arr.shape}")
    return arr


def _numeric_accelerations(numeric, t, y, n_state: int) -> np.ndarray:
    """``q''`` of a :class:`NumericLagrangianSystem` for one state ``(n_state,)`` or many ``(n_state, N)``
    at times ``t`` (broadcast): shape ``(n,)`` or ``(n, N)``."""
    y = _states(y, n_state)
    if y.ndim == 1:
        return numeric.accelerations(float(t), y)
    flat = y.reshape(n_state, -1)
    tt = np.broadcast_to(np.asarray(t, dtype=float), flat.shape[1:])
    out = np.column_stack([numeric.accelerations(float(tt[k]), flat[:, k]) for k in range(flat.shape[1])])
    return out.reshape((n_state // 2,) + y.shape[1:])


def _named_energy(numeric, y, n_state):
    """``numeric.energy`` of one state, many ``(n_state, ...)`` or a Trajectory (checked)."""
    if isinstance(y, Trajectory):
        return numeric.energy(y)
    y = _states(y, n_state)
    if y.ndim <= 2:
        return numeric.energy(y)
    return numeric.energy(y.reshape(n_state, -1)).reshape(y.shape[1:])


# ---------------------------------------------------------------------------------------------
# Double pendulum
# ---------------------------------------------------------------------------------------------


def double_pendulum_accelerations(theta1, theta2, omega1, omega2, *, m1=1.0, m2=1.0, l1=1.0, l2=1.0,
                                  g=9.81):
    """Angular accelerations of the double pendulum, vectorised over arrays of states.

    Closed form of the Euler-Lagrange equations (report (3.4)-(3.5)) solved for
    ``(theta1'', theta2'')`` by Cramer's rule (the determinant
    ``l1 l2 (m1 + m2 sin^2(theta1 - theta2))`` never vanishes). The test suite checks it
    against the equations derived by :class:`mechanics.LagrangianSystem`.

    Parameters
    ----------
    theta1, theta2, omega1, omega2 : array_like
        Angles (rad, from the downward vertical) and rates (rad/s); broadcast together.
    m1, m2, l1, l2, g : float
        Masses (kg), lengths (m), gravity (m/s^2). Not validated here (this is the inner
        kernel of ensemble integrations); the classes validate.

    Returns
    -------
    (alpha1, alpha2) : tuple of ndarray
        ``theta1''`` and ``theta2''`` in rad/s^2.

    Examples
    --------
    Released with both arms horizontal, the inner arm starts to fall at ``g / l1`` while the
    outer one stays horizontal (both bobs fall together); for many states at once the closed
    form agrees with the equations derived by the engine:

    >>> import numpy as np
    >>> from mechanics import DoublePendulum, double_pendulum_accelerations
    >>> [round(float(a), 6) for a in double_pendulum_accelerations(np.pi / 2, np.pi / 2, 0.0, 0.0)]
    [-9.81, 0.0]
    >>> y = np.array([[0.1, 1.0, 2.0], [-0.3, 0.5, 3.0], [0.0, 1.0, -2.0], [0.4, 0.0, 1.0]])
    >>> closed = np.stack(double_pendulum_accelerations(*y))
    >>> engine = np.column_stack([DoublePendulum().numeric.accelerations(0.0, s) for s in y.T])
    >>> bool(np.allclose(closed, engine, rtol=1e-12))
    True
    """
    d = theta1 - theta2
    s, c = np.sin(d), np.cos(d)
    den = m1 + m2 * s * s
    w1s, w2s = omega1 * omega1, omega2 * omega2
    alpha1 = (-m2 * c * (l1 * w1s * s - g * np.sin(theta2)) - m2 * l2 * w2s * s
              - (m1 + m2) * g * np.sin(theta1)) / (l1 * den)
    alpha2 = ((m1 + m2) * (l1 * w1s * s + g * c * np.sin(theta1) - g * np.sin(theta2))
              + m2 * l2 * w2s * s * c) / (l2 * den)
    return alpha1, alpha2


class DoublePendulum:
    """Planar double pendulum: two point masses on massless rigid rods.

    Parameters
    ----------
    m1, m2 : float, default 1.0
        Masses of the inner and outer bob, kg (> 0).
    l1, l2 : float, default 1.0
        Lengths of the inner and outer rod, m (> 0).
    g : float, default 9.81
        Gravitational acceleration, m/s^2 (finite, may be 0 or negative).

    Notes
    -----
    State ``y = (theta1, theta2, omega1, omega2)``: angles from the downward vertical (rad,
    counter-clockwise positive, not wrapped), ``omega_i = theta_i'`` (rad/s). Energy zero at the
    pivot height: ``E = T - (m1 + m2) g l1 cos theta1 - m2 g l2 cos theta2``. The rows of a
    :meth:`simulate` trajectory are named ``theta1, theta2, theta1_dot, theta2_dot``
    (``tr["theta2"]``, ``tr.q``, ``tr.qdot``).

    The equations come from :func:`double_pendulum_lagrangian`; ``rhs``, ``energy`` and
    ``simulate`` delegate to its :class:`~mechanics.NumericLagrangianSystem` (attribute ``numeric``).

    Attributes
    ----------
    m1, m2, l1, l2, g : float
        The validated parameters (kg, m, m/s^2).
    numeric : NumericLagrangianSystem
        The numeric system shared by all pendulums with these parameters.

    Raises
    ------
    ValueError
        If a mass or length is not positive or ``g`` is not finite.

    Examples
    --------
    In the slow normal mode (``theta2 = sqrt(2) theta1`` for equal masses and lengths) a small
    swing comes back after one period ``2 pi / sqrt((2 - sqrt(2)) g / l)``; a wild one keeps its
    energy:

    >>> import numpy as np
    >>> from mechanics import DoublePendulum
    >>> dp = DoublePendulum()
    >>> T = 2 * np.pi / np.sqrt((2 - np.sqrt(2)) * 9.81)
    >>> tr = dp.simulate([0.01, 0.01 * np.sqrt(2), 0.0, 0.0], (0.0, T))
    >>> bool(np.allclose(tr.y[:, -1], [0.01, 0.01 * np.sqrt(2), 0.0, 0.0], atol=1e-5))
    True
    >>> tr = dp.simulate([2.0, 2.5, 0.0, 0.0], (0.0, 5.0))
    >>> bool(np.allclose(dp.energy(tr), dp.energy(tr)[0], rtol=1e-8))
    True
    """

    n_state = 4

    def __init__(self, m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81):
        self.m1 = positive("m1", m1)
        self.m2 = positive("m2", m2)
        self.l1 = positive("l1", l1)
        self.l2 = positive("l2", l2)
        from ._validation import finite
        self.g = finite("g", g)
        self.numeric = _numeric("double", (self.m1, self.m2, self.l1, self.l2, self.g))

    @property
    def system(self) -> LagrangianSystem:
        """The symbolic :class:`LagrangianSystem` (parameters as symbols)."""
        return double_pendulum_lagrangian()

    @property
    def parameters(self) -> dict:
        """Parameter values ``{"m1": ..., "m2": ..., "l1": ..., "l2": ..., "g": ...}``."""
        return {"m1": self.m1, "m2": self.m2, "l1": self.l1, "l2": self.l2, "g": self.g}

    @property
    def rhs(self):
        """``rhs(t, y) -> dy/dt = (omega1, omega2, theta1'', theta2'')`` for one state ``y`` of shape (4,).

        The engine's right-hand side itself (it carries compiled code), so that
        :func:`mechanics.simulate` and the chaos tools take the fast path.
        """
        return self.numeric.rhs

    def accelerations(self, t, y) -> np.ndarray:
        """``(theta1'', theta2'')`` in rad/s^2 at time ``t`` (the equations do not depend on it).

        Parameters
        ----------
        t : float or array_like
            Time(s) in s (unused: the double pendulum is autonomous; kept for the common protocol).
        y : array_like, shape (4,) or (4, ...)
            One state or an array of states (vectorised closed form,
            :func:`double_pendulum_accelerations`).

        Returns
        -------
        ndarray, shape (2,) or (2, ...)

        Examples
        --------
        >>> DoublePendulum().accelerations(0.0, [np.pi / 2, np.pi / 2, 0.0, 0.0])   # both arms horizontal
        array([-9.81,  0.  ])
        """
        y = _states(y, 4)
        return np.stack(double_pendulum_accelerations(y[0], y[1], y[2], y[3], **self.parameters))

    def energy(self, y):
        """Total energy in J for one state (4,), many (4, ...) or a Trajectory; zero at the pivot height.

        Examples
        --------
        >>> DoublePendulum().energy([0.0, 0.0, 0.0, 0.0])     # both bobs hanging: -(m1 + m2) g l1 - m2 g l2
        -29.43
        """
        return _named_energy(self.numeric, y, 4)

    def potential_energy(self, theta1, theta2):
        """``V = -(m1 + m2) g l1 cos theta1 - m2 g l2 cos theta2`` in J (vectorised)."""
        return (-(self.m1 + self.m2) * self.g * self.l1 * np.cos(theta1)
                - self.m2 * self.g * self.l2 * np.cos(theta2))

    def flip_energy_threshold(self) -> float:
        """Lowest energy at which some arm can reach the upright position ``|theta_i| = pi``, in J.

        An arm can flip over only if the energy reaches the potential energy of some
        configuration with that arm upright. With ``A = (m1 + m2) l1`` and ``B = m2 l2``:
        ``min over theta2 of V(pi, theta2) = A g - B |g|`` (arm 1) and
        ``min over theta1 of V(theta1, pi) = B g - A |g|`` (arm 2); the threshold is the smaller,
        ``-|A - B| g`` for ``g > 0`` (``-g`` for unit masses and lengths, i.e. released from rest
        no arm can flip where ``2 cos theta1 + cos theta2 > 1``).
        """
        A = (self.m1 + self.m2) * self.l1
        B = self.m2 * self.l2
        g = self.g
        return min(A * g - B * abs(g), B * g - A * abs(g))

    def section_state(self, theta2, omega2, energy):
        """States on the Poincare section ``theta1 = 0``, ``omega1 > 0`` with the given energy.

        Solves ``E(0, theta2, omega1, omega2) = energy`` (quadratic in ``omega1``) for the larger root.

        Parameters
        ----------
        theta2, omega2 : array_like
            Outer angle (rad) and rate (rad/s), broadcast together.
        energy : float
            Energy in J.

        Returns
        -------
        ndarray, shape (4, ...)
            ``(0, theta2, omega1, omega2)``; NaN in ``omega1`` where no such state exists (the energy is
            too low for that ``(theta2, omega2)``) or where the root is not positive.
        """
        theta2, omega2 = np.broadcast_arrays(np.asarray(theta2, dtype=float), np.asarray(omega2, dtype=float))
        a = (self.m1 + self.m2) * self.l1 ** 2 / 2
        b = self.m2 * self.l1 * self.l2 * omega2 * np.cos(theta2)
        c = self.m2 * self.l2 ** 2 * omega2 ** 2 / 2 + self.potential_energy(0.0, theta2) - energy
        disc = b * b - 4 * a * c
        with np.errstate(invalid="ignore"):
            omega1 = (-b + np.sqrt(np.where(disc >= 0, disc, np.nan))) / (2 * a)
        omega1 = np.where(omega1 > 0, omega1, np.nan)
        return np.stack([np.zeros_like(theta2), theta2, omega1, omega2])

    def positions(self, y):
        """Cartesian positions ``(r1, r2)`` of the bobs, each of shape ``(2, ...)`` (x, y up), in m."""
        y = _states(y, 4)
        th1, th2 = y[0], y[1]
        r1 = np.stack([self.l1 * np.sin(th1), -self.l1 * np.cos(th1)])
        r2 = r1 + np.stack([self.l2 * np.sin(th2), -self.l2 * np.cos(th2)])
        return r1, r2

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (theta1, theta2, omega1, omega2)``; options go to :func:`mechanics.simulate`."""
        y0 = finite_array("y0", y0, shape=(4,))
        return self.numeric.simulate(y0, t_span, t_eval=t_eval, **options)

    def __repr__(self) -> str:
        return (f"DoublePendulum(m1={self.m1:g}, m2={self.m2:g}, l1={self.l1:g}, l2={self.l2:g}, "
                f"g={self.g:g})")


# ---------------------------------------------------------------------------------------------
# Spherical pendulum
# ---------------------------------------------------------------------------------------------


_CARTESIAN_BODY = [
    "g = p[0]", "l = p[1]", "a = p[2]",
    "x = y[0]", "yy = y[1]", "z = y[2]", "vx = y[3]", "vy = y[4]", "vz = y[5]",
    "r2 = x * x + yy * yy + z * z",
    "rv = x * vx + yy * vy + z * vz",
    "lam = (g * z - (vx * vx + vy * vy + vz * vz) - 2 * a * rv - 0.5 * a * a * (r2 - l * l)) / r2",
    "out[0] = vx", "out[1] = vy", "out[2] = vz",
    "out[3] = lam * x", "out[4] = lam * yy", "out[5] = lam * z - g",
]


def _cartesian_kernel():
    """``f(t, y, out, p)`` of :meth:`SphericalPendulum.cartesian_rhs` with ``p = (g, l, alpha)``, compiled
    once for all parameter values (and cached on disk)."""
    source = function_source("_spherical_cartesian_rhs", "t, y, out, p", _CARTESIAN_BODY)
    return compile_rhs("_spherical_cartesian_rhs", source, lambda: source)


class SphericalPendulum:
    """A point mass on a massless rod of length ``l`` free to swing in 3D.

    Parameters
    ----------
    l : float, default 1.0
        Rod length, m (> 0).
    g : float, default 9.81
        Gravitational acceleration, m/s^2 (finite; ``g = 0`` is the free particle on a sphere).
    m : float, default 1.0
        Mass, kg (> 0).

    Notes
    -----
    State ``y = (theta, phi, theta_dot, phi_dot)``: ``theta`` is the polar angle from the downward
    vertical, ``phi`` the azimuth about the upward ``z`` axis (rad, rad/s). Cartesian position
    ``r = l (sin theta cos phi, sin theta sin phi, -cos theta)``, pivot at the origin, z up.
    Energy ``E = m l^2 (theta'^2 + sin^2(theta) phi'^2)/2 - m g l cos theta`` and
    ``L_z = m l^2 sin^2(theta) phi'`` are conserved.

    ``rhs`` is the ``(theta, phi)`` right-hand side from :func:`spherical_pendulum_lagrangian`; it is
    singular at ``sin theta = 0``. :meth:`simulate` instead integrates the regular Cartesian form
    (:meth:`cartesian_rhs`, state ``s = (x, y, z, vx, vy, vz)``) and converts the result back; its
    trajectory's rows are named ``theta, phi, theta_dot, phi_dot``.

    Attributes
    ----------
    l, g, m : float
        The validated parameters (m, m/s^2, kg).
    numeric : NumericLagrangianSystem
        The ``(theta, phi)`` equations of :func:`spherical_pendulum_lagrangian` with these values.

    Raises
    ------
    ValueError
        If ``l`` or ``m`` is not positive or ``g`` is not finite.

    Examples
    --------
    The conical pendulum: at ``theta = 60`` degrees with ``phi' = sqrt(g / (l cos theta))`` the bob
    circles at constant height, with ``L_z`` and the energy conserved:

    >>> import numpy as np
    >>> from mechanics import SphericalPendulum
    >>> sph = SphericalPendulum(l=1.0)
    >>> tr = sph.simulate([np.pi / 3, 0.0, 0.0, np.sqrt(9.81 / np.cos(np.pi / 3))], (0.0, 5.0))
    >>> bool(np.allclose(tr["theta"], np.pi / 3, atol=1e-9))
    True
    >>> Lz = sph.angular_momentum_z(tr.y)
    >>> bool(np.allclose(Lz, Lz[0], rtol=1e-9)), bool(np.allclose(sph.energy(tr), sph.energy(tr)[0], rtol=1e-9))
    (True, True)
    """

    n_state = 4

    def __init__(self, l=1.0, g=9.81, m=1.0):
        from ._validation import finite
        self.l = positive("l", l)
        self.g = finite("g", g)
        self.m = positive("m", m)
        self.numeric = _numeric("spherical", (self.m, self.l, self.g))

    @property
    def system(self) -> LagrangianSystem:
        """The symbolic :class:`LagrangianSystem` (parameters as symbols)."""
        return spherical_pendulum_lagrangian()

    @property
    def parameters(self) -> dict:
        """Parameter values ``{"l": ..., "g": ..., "m": ...}``."""
        return {"l": self.l, "g": self.g, "m": self.m}

    # -- (theta, phi) chart ---------------------------------------------------------------------
    @property
    def rhs(self):
        """``rhs(t, y)``: the ``(theta, phi)`` right-hand side from the Lagrangian (singular where
        ``sin theta = 0``); the engine's own callable, carrying compiled code."""
        return self.numeric.rhs

    def accelerations(self, t, y) -> np.ndarray:
        """``(theta'', phi'')`` in rad/s^2 from the ``(theta, phi)`` equations (singular at ``sin theta = 0``).

        ``y`` one state ``(4,)`` (result ``(2,)``) or many ``(4, N)`` (result ``(2, N)``); ``t`` in s.

        Examples
        --------
        >>> SphericalPendulum(l=1.0, g=9.81).accelerations(0.0, [np.pi / 2, 0.0, 0.0, 0.0])
        array([-9.81,  0.  ])
        """
        return _numeric_accelerations(self.numeric, t, y, 4)

    def energy(self, y):
        """Energy in J for one state (4,), many (4, ...) or a Trajectory; zero at the pivot height.

        Examples
        --------
        >>> SphericalPendulum(l=2.0, g=10.0, m=0.5).energy([0.0, 0.0, 0.0, 0.0])   # -m g l
        -10.0
        """
        return _named_energy(self.numeric, y, 4)

    def angular_momentum_z(self, y):
        """Vertical angular momentum ``L_z = m l^2 sin^2(theta) phi_dot`` in kg m^2/s (vectorised)."""
        y = _states(y, 4)
        return self.m * self.l ** 2 * np.sin(y[0]) ** 2 * y[3]

    def positions(self, y):
        """Cartesian position of the bob, shape ``(3, ...)``, z up, pivot at the origin, in m."""
        y = _states(y, 4)
        th, ph = y[0], y[1]
        return self.l * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), -np.cos(th)])

    # -- Cartesian form (regular everywhere) ------------------------------------------------------
    def to_cartesian(self, y) -> np.ndarray:
        """Cartesian state ``s = (x, y, z, vx, vy, vz)`` (shape ``(6, ...)``) of states ``y``."""
        y = _states(y, 4)
        th, ph, thd, phd = y
        st, ct, sp_, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
        l = self.l
        r = l * np.stack([st * cp, st * sp_, -ct])
        v = l * np.stack([thd * ct * cp - phd * st * sp_, thd * ct * sp_ + phd * st * cp, thd * st])
        return np.concatenate([r, v])

    def from_cartesian(self, s, phi_start=0.0) -> np.ndarray:
        """States ``(theta, phi, theta_dot, phi_dot)`` of Cartesian states ``s`` of shape (6,) or (6, N).

        The position is projected onto the sphere and the velocity onto its tangent plane
        first. For a time series (6, N) ``phi`` is unwrapped along time. Where the bob is
        exactly at a pole (``x = y = 0``) the azimuth is undefined: there ``phi`` keeps its previous
        value (``phi_start`` for the first sample), ``phi_dot`` is reported as 0 and ``theta_dot``
        is the velocity component along ``e_theta(phi)``. A motion through the pole itself shows a
        jump of ``phi`` by ``pi`` (``theta`` stays in ``[0, pi]``).
        """
        s = np.asarray(s, dtype=float)
        single = s.ndim == 1
        s = s.reshape(6, -1)
        r, v = s[:3], s[3:]
        rn = np.linalg.norm(r, axis=0)
        u = r / rn
        v = v - np.sum(v * u, axis=0) * u
        x, y_, z = u
        rho = np.hypot(x, y_)
        theta = np.arctan2(rho, -z)
        at_pole = rho == 0.0
        phi = np.arctan2(y_, x)
        if np.any(at_pole):
            phi = phi.copy()
            prev = float(phi_start)
            for k in np.flatnonzero(at_pole):  # carry the last defined azimuth
                phi[k] = phi[k - 1] if k > 0 else prev
        if phi.size > 1:
            phi = np.unwrap(phi)
        if not at_pole[0]:
            phi = phi + 2 * np.pi * np.round((phi_start - phi[0]) / (2 * np.pi))
        ct, st = np.cos(theta), np.sin(theta)
        e_theta = np.stack([ct * np.cos(phi), ct * np.sin(phi), st])
        theta_dot = np.sum(v * e_theta, axis=0) / self.l
        with np.errstate(invalid="ignore", divide="ignore"):
            phi_dot = np.where(at_pole, 0.0, (x * v[1] - y_ * v[0]) / np.where(at_pole, 1.0, rho) ** 2
                               / self.l)
        out = np.stack([theta, phi, theta_dot, phi_dot])
        return out[:, 0] if single else out

    def cartesian_rhs(self, t, s, alpha=None) -> np.ndarray:
        """Right-hand side in Cartesian coordinates, regular everywhere on the sphere.

        ``r'' = (0, 0, -g) + lambda r`` with the rod tension per unit mass and length
        ``lambda = (g z - |v|^2 - 2 alpha (r . v) - alpha^2 (|r|^2 - l^2) / 2) / |r|^2``.
        With ``alpha = 0`` this is the exact constrained motion: ``r . v`` and ``|r|`` are invariants,
        and the energy ``|v|^2/2 + g z`` and ``L_z = x vy - y vx`` (per unit mass) are conserved. The
        ``alpha`` terms (Baumgarte stabilisation, rate ``alpha`` in 1/s) vanish on the sphere and make
        the constraint ``c = (|r|^2 - l^2)/2`` obey ``c'' + 2 alpha c' + alpha^2 c = 0``, so that the
        integrator's drift off the sphere decays instead of accumulating (it otherwise dominates the
        energy error on long runs). Default ``alpha``: :attr:`stabilization_rate`.
        """
        a = self.stabilization_rate if alpha is None else alpha
        x, y, z, vx, vy, vz = s
        r2 = x * x + y * y + z * z
        rv = x * vx + y * vy + z * vz
        lam = (self.g * z - (vx * vx + vy * vy + vz * vz) - 2 * a * rv - 0.5 * a * a * (r2 - self.l ** 2)) / r2
        return np.array([vx, vy, vz, lam * x, lam * y, lam * z - self.g])

    @property
    def stabilization_rate(self) -> float:
        """Default Baumgarte rate of :meth:`cartesian_rhs`, ``0.3 sqrt(|g|/l)`` in 1/s.

        :meth:`simulate` uses ``0.3 (sqrt(|g|/l) + |v0|/l)`` instead, adapted to the initial speed
        (well below the motion's own rates, so the equations do not become stiff).
        """
        return 0.3 * np.sqrt(abs(self.g) / self.l)

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (theta, phi, theta_dot, phi_dot)`` through the regular Cartesian form.

        Correct for motions through or arbitrarily near the poles, including starting at
        ``theta = 0`` (then ``phi`` sets the direction of the initial velocity ``theta_dot e_theta``
        and ``phi_dot`` has no effect). Options go to :func:`mechanics.simulate`. The returned
        :class:`Trajectory` holds ``(theta, phi, theta_dot, phi_dot)`` (``phi`` unwrapped; see
        :meth:`from_cartesian` for the convention at the poles) and the Cartesian states in
        ``info["cartesian"]``. The Cartesian equations are constraint-stabilised (see
        :meth:`cartesian_rhs`); energy and ``L_z`` stay conserved to ~1e-9 relative over 100 s at the
        default tolerances.
        """
        y0 = finite_array("y0", y0, shape=(4,))
        s0 = self.to_cartesian(y0)
        alpha = 0.3 * (np.sqrt(abs(self.g) / self.l) + np.linalg.norm(s0[3:]) / self.l)

        def reference(t, s):
            return self.cartesian_rhs(t, s, alpha)

        # the same equations compiled once (parameters as arguments), for the compiled integrator
        rhs = CompiledRHS(reference, _cartesian_kernel, params=[self.g, self.l, alpha], plain_lists=_cartesian_kernel)
        traj = _simulate(rhs, s0, t_span, t_eval=t_eval, **options)
        y = self.from_cartesian(traj.y, phi_start=y0[1])
        info = dict(traj.info)
        info["cartesian"] = traj.y
        return Trajectory(t=traj.t, y=y, nfev=traj.nfev, method=traj.method, info=info,
                          **self.numeric._state_names)

    def simulate_chart(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate the ``(theta, phi)`` equations directly (singular at the poles; for comparison)."""
        y0 = finite_array("y0", y0, shape=(4,))
        return self.numeric.simulate(y0, t_span, t_eval=t_eval, **options)

    def __repr__(self) -> str:
        return f"SphericalPendulum(l={self.l:g}, g={self.g:g}, m={self.m:g})"


# ---------------------------------------------------------------------------------------------
# Driven damped pendulum
# ---------------------------------------------------------------------------------------------

#: Drive frequency, natural frequency and damping of Taylor's *Classical Mechanics*, chapter 12
#: (``omega = 2 pi``, ``omega0 = 1.5 omega``, ``beta = omega0 / 4``), in rad/s and 1/s.
TAYLOR_OMEGA = 2 * np.pi
TAYLOR_OMEGA0 = 1.5 * TAYLOR_OMEGA
TAYLOR_BETA = TAYLOR_OMEGA0 / 4


def wrap_angle(phi):
    """Angles reduced to ``[-pi, pi)`` (vectorised).

    Parameters
    ----------
    phi : float or array_like
        Angles in rad.

    Returns
    -------
    ndarray
        ``phi`` shifted by whole turns into ``[-pi, pi)``, of the shape of ``phi`` (a 0-d array for
        a scalar); ``pi`` itself becomes ``-pi``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.pendulums import wrap_angle
    >>> wrap_angle([np.pi, 3 * np.pi / 2, 7.0]).round(6)
    array([-3.141593, -1.570796,  0.716815])
    """
    return np.mod(np.asarray(phi, dtype=float) + np.pi, 2 * np.pi) - np.pi


def _driven_validate(omega0, beta, gamma, omega):
    return (positive("omega0", omega0), _nonneg("beta", beta), _finite("gamma", gamma),
            positive("omega", omega))


def _nonneg(name, value):
    from ._validation import nonnegative
    return nonnegative(name, value)


def _finite(name, value):
    from ._validation import finite
    return finite(name, value)


def _count(name, value, minimum):
    """``value`` as an int >= ``minimum``, else ValueError naming ``name``."""
    try:
        ok = int(value) == value
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


@lru_cache(maxsize=None)
def _driven_state_names() -> dict:
    """Row names of the driven pendulum's state, with the coordinate of its Lagrangian (same symbols)."""
    phi = sp.Function("phi")(sp.Symbol("t", real=True))
    return {"names": ("phi", "phi_dot"), "coordinates": ("phi",), "symbols": (phi, phi.diff(phi.args[0]))}


@lru_cache(maxsize=None)
def driven_damped_pendulum_lagrangian() -> LagrangianSystem:
    """The driven damped pendulum as a :class:`LagrangianSystem` with dissipation and a generalised force.

    ``L = m l^2 phi'^2 / 2 + m g l cos(phi)`` (``phi`` from the downward vertical), Rayleigh
    dissipation function ``R = beta m l^2 phi'^2`` (friction torque ``-2 beta m l^2 phi'``) and the
    drive torque ``Q_phi = gamma m g l cos(omega t)`` as a generalised force; parameters
    ``m, l, g, beta, gamma, omega`` (positive sympy symbols of those names). Divided by ``m l^2``
    its equation is the one :class:`DrivenDampedPendulum` integrates, with ``omega0^2 = g / l``
    (checked in the tests).

    Returns
    -------
    LagrangianSystem
        Coordinate ``phi(t)`` (rad), state ``y = (phi, phi')``, with ``dissipation`` and
        ``forces`` set; the same (cached) object on every call.

    Examples
    --------
    >>> from mechanics import driven_damped_pendulum_lagrangian
    >>> driven_damped_pendulum_lagrangian().equations
    [Eq(2*beta*l**2*m*Derivative(phi(t), t) - g*gamma*l*m*cos(omega*t) + g*l*m*sin(phi(t)) + l**2*m*Derivative(phi(t), (t, 2)), 0)]
    """
    t = sp.Symbol("t", real=True)
    m, l, g, beta, gamma, omega = sp.symbols("m l g beta gamma omega", positive=True)
    phi = sp.Function("phi")(t)
    L = m * l ** 2 * phi.diff(t) ** 2 / 2 + m * g * l * sp.cos(phi)
    return LagrangianSystem(L, [phi], t, dissipation=beta * m * l ** 2 * phi.diff(t) ** 2,
                            forces={phi: gamma * m * g * l * sp.cos(omega * t)})


class DrivenDampedPendulum:
    """The sinusoidally driven, linearly damped pendulum.

    Equation of motion (angle ``phi`` from the downward vertical, rad; time in s)::

        phi'' + 2 beta phi' + omega0^2 sin(phi) = gamma omega0^2 cos(omega t)

    the Euler-Lagrange equation of ``L = m l^2 phi'^2 / 2 + m g l cos(phi)`` with the Rayleigh
    dissipation function ``R = beta m l^2 phi'^2`` and the generalised force (a torque)
    ``Q = gamma m g l cos(omega t)``, divided by ``m l^2`` (``omega0^2 = g / l``).

    Parameters
    ----------
    omega0 : float, default ``3 pi`` (Taylor's ``1.5 omega``)
        Natural frequency ``sqrt(g / l)`` of small free oscillations, rad/s (> 0).
    beta : float, default ``3 pi / 4`` (Taylor's ``omega0 / 4``)
        Damping constant, 1/s (>= 0); free small oscillations decay like ``exp(-beta t)``.
    gamma : float, default 1.06
        Drive strength relative to gravity (dimensionless, finite): the drive torque's amplitude
        divided by ``m g l``.
    omega : float, default ``2 pi``
        Drive frequency, rad/s (> 0); the drive period is ``T = 2 pi / omega``.

    Notes
    -----
    State ``y = (phi, phi')`` (rad, rad/s), ``phi`` not wrapped. The drive's phase is zero at
    ``t = 0``: :meth:`rhs` depends on the absolute time, so a run must start at the time its
    initial state belongs to (:meth:`stroboscopic` starts at ``t = 0``). The defaults are the
    parameters of Taylor, *Classical Mechanics*, chapter 12, where the period-doubling cascade
    lies between ``gamma = 1.06`` and ``1.083``.

    Attributes
    ----------
    omega0, beta, gamma, omega : float
        The validated parameters (rad/s, 1/s, dimensionless, rad/s).

    Raises
    ------
    ValueError
        If ``omega0`` or ``omega`` is not positive, ``beta`` is negative or a value is not finite.

    Examples
    --------
    A weak drive: after the transient the pendulum swings with the amplitude of the linear
    theory, :meth:`linear_response`:

    >>> import numpy as np
    >>> from mechanics import DrivenDampedPendulum
    >>> weak = DrivenDampedPendulum(gamma=0.01)
    >>> A, delta = weak.linear_response()
    >>> round(A, 4)
    0.0154
    >>> tr = weak.simulate([0.0, 0.0], (0.0, 20.0), t_eval=np.linspace(19.0, 20.0, 201))
    >>> bool(np.isclose(np.abs(tr["phi"]).max(), A, rtol=1e-3))
    True
    """

    n_state = 2

    def __init__(self, omega0=TAYLOR_OMEGA0, beta=TAYLOR_BETA, gamma=1.06, omega=TAYLOR_OMEGA):
        self.omega0, self.beta, self.gamma, self.omega = _driven_validate(omega0, beta, gamma, omega)
        from ._compiled import CompiledRHS, driven_pendulum_rhs
        self._rhs = CompiledRHS(self._rhs_reference, driven_pendulum_rhs, params=self.params,
                                plain_lists=driven_pendulum_rhs)
        self._rhs.state_names = _driven_state_names()

    @property
    def system(self) -> LagrangianSystem:
        """The symbolic :class:`LagrangianSystem` (:func:`driven_damped_pendulum_lagrangian`)."""
        return driven_damped_pendulum_lagrangian()

    @property
    def params(self) -> np.ndarray:
        """``(omega0, beta, gamma, omega)`` as an array (the compiled right-hand side's ``p``)."""
        return np.array([self.omega0, self.beta, self.gamma, self.omega])

    @property
    def period(self) -> float:
        """Drive period ``T = 2 pi / omega`` in s."""
        return 2 * np.pi / self.omega

    def _rhs_reference(self, t, y):
        phi, v = float(y[0]), float(y[1])     # Python floats and math: the browser's path, 2.5x faster
        w2 = self.omega0 ** 2
        return np.array([v, -2 * self.beta * v - w2 * math.sin(phi) + self.gamma * w2 * math.cos(self.omega * t)])

    @property
    def rhs(self):
        """``rhs(t, y) -> (phi', phi'')`` for one state ``y = (phi, phi')`` (numpy).

        A callable that also carries compiled code, so :func:`mechanics.simulate` and the chaos
        tools (:func:`mechanics.largest_lyapunov`, which accept time-dependent right-hand sides)
        take the compiled path when numba is available.
        """
        return self._rhs

    def accelerations(self, t, y) -> np.ndarray:
        """``(phi'',)`` in rad/s^2 for states ``y`` of shape ``(2,)`` or ``(2, ...)`` at times ``t`` (broadcast).

        Returns
        -------
        ndarray, shape (1,) or (1, ...)
            One acceleration per coordinate, as for every system of the package.

        Examples
        --------
        >>> DrivenDampedPendulum(omega0=1.0, beta=0.0, gamma=0.5, omega=1.0).accelerations(0.0, [0.0, 0.0])
        array([0.5])
        """
        y = _states(y, 2)
        w2 = self.omega0 ** 2
        a = -2 * self.beta * y[1] - w2 * np.sin(y[0]) + self.gamma * w2 * np.cos(self.omega * np.asarray(t))
        return np.asarray(a, dtype=float)[None]

    def energy(self, y):
        """Mechanical energy per ``m l^2``, ``phi'^2 / 2 - omega0^2 cos(phi)`` in 1/s^2 (not conserved).

        ``y`` one state ``(2,)``, states ``(2, ...)`` or a Trajectory of this pendulum.

        Examples
        --------
        >>> DrivenDampedPendulum(omega0=2.0).energy([0.0, 1.0])
        -3.5
        """
        y = _states(_states_of(y, _driven_state_names()["names"], "the driven damped pendulum"), 2)
        e = 0.5 * y[1] ** 2 - self.omega0 ** 2 * np.cos(y[0])
        return float(e) if np.ndim(e) == 0 else e

    def linear_response(self):
        """Amplitude and phase lag of the steady state of the linearised pendulum.

        For ``sin(phi) ~ phi`` the steady state is ``phi(t) = A cos(omega t - delta)`` with
        ``A = gamma omega0^2 / sqrt((omega0^2 - omega^2)^2 + 4 beta^2 omega^2)`` (rad) and
        ``delta = atan2(2 beta omega, omega0^2 - omega^2)`` in ``[0, pi]``.

        Returns
        -------
        (A, delta) : tuple of float
        """
        w0s, w = self.omega0 ** 2, self.omega
        A = self.gamma * w0s / np.hypot(w0s - w * w, 2 * self.beta * w)
        return float(A), float(np.arctan2(2 * self.beta * w, w0s - w * w))

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (phi, phi')`` at ``t_span[0]``; options go to :func:`mechanics.simulate`.

        The trajectory's rows are named ``phi, phi_dot`` (``tr["phi"]``, or the sympy coordinate
        of :func:`driven_damped_pendulum_lagrangian`).
        """
        y0 = finite_array("y0", y0, shape=(2,))
        return _simulate(self.rhs, y0, t_span, t_eval=t_eval, **options)

    def stroboscopic_times(self, n_transient, n_samples) -> np.ndarray:
        """``t_k = (n_transient + k) T`` for ``k = 0 .. n_samples - 1``, in s."""
        n_transient = _count("n_transient", n_transient, 0)
        n_samples = _count("n_samples", n_samples, 1)
        return (n_transient + np.arange(n_samples)) * self.period

    def stroboscopic(self, y0, n_transient, n_samples, **options) -> np.ndarray:
        """The state once per drive period, after a transient (the stroboscopic or Poincare section).

        Integrates from ``y0`` at ``t = 0`` with :meth:`simulate` (adaptive DOP853, compiled when
        numba is available; ``options`` such as ``rtol``/``atol`` are passed on).

        Parameters
        ----------
        y0 : array_like, shape (2,)
            ``(phi, phi')`` at ``t = 0``.
        n_transient : int
            Drive periods skipped (>= 0).
        n_samples : int
            Number of samples (>= 1).

        Returns
        -------
        ndarray, shape (2, n_samples)
            ``(phi, phi')`` at ``t_k = (n_transient + k) 2 pi / omega`` (``phi`` not wrapped).
        """
        t_eval = self.stroboscopic_times(n_transient, n_samples)
        y0 = finite_array("y0", y0, shape=(2,))
        t_end = t_eval[-1] if t_eval[-1] > 0 else self.period
        traj = self.simulate(y0, (0.0, t_end), t_eval=t_eval, **options)
        return traj.y

    def with_gamma(self, gamma) -> "DrivenDampedPendulum":
        """The same pendulum with drive strength ``gamma``."""
        return DrivenDampedPendulum(self.omega0, self.beta, gamma, self.omega)

    def __repr__(self) -> str:
        return (f"DrivenDampedPendulum(omega0={self.omega0:g}, beta={self.beta:g}, gamma={self.gamma:g}, "
                f"omega={self.omega:g})")


def bifurcation_diagram(gammas, y0=(0.0, 0.0), n_transient=300, n_samples=100, *, omega0=TAYLOR_OMEGA0,
                        beta=TAYLOR_BETA, omega=TAYLOR_OMEGA, steps_per_period=30, lyapunov=False,
                        compiled=True):
    """Stroboscopic samples of the driven damped pendulum for many drive strengths at once.

    For each ``gamma`` the pendulum of :class:`DrivenDampedPendulum` (``omega0``, ``beta``,
    ``omega``) starts at ``y0`` at ``t = 0``; after ``n_transient`` drive periods its state is
    recorded once per period, ``n_samples`` times, i.e. at the times of
    :meth:`DrivenDampedPendulum.stroboscopic`. All orbits are integrated together with a fixed step
    (``steps_per_period`` steps per drive period) by the explicit Runge-Kutta method of order 8 of
    DOP853 (Dormand and Prince), in a compiled kernel running in parallel over the orbits when numba
    is available, else vectorised with numpy (the same method and step). With the default 30 steps
    per period and Taylor's parameters the samples agree with a tight adaptive integration to about
    1e-8 (rad, rad/s) on the periodic orbits of the cascade (the tests check 1e-6).

    Parameters
    ----------
    gammas : array_like, shape (n,)
        Drive strengths (finite).
    y0 : array_like, shape (2,) or (2, n), default ``(0, 0)``
        Initial state(s) ``(phi, phi')`` (one for all orbits, or one per orbit).
    n_transient : int, default 300
        Drive periods skipped (>= 0).
    n_samples : int, default 100
        Samples per orbit (>= 1).
    omega0, beta, omega : float
        As in :class:`DrivenDampedPendulum` (defaults: Taylor's chapter 12).
    steps_per_period : int, default 30
        Runge-Kutta steps per drive period (>= 4).
    lyapunov : bool, default False
        Also return the largest Lyapunov exponent of each orbit (1/s): the tangent vector of the
        Runge-Kutta map is advanced with the orbit, renormalised once per period, and its log-growth averaged
        over the ``n_samples`` sampled periods (the transient aligns it with the most unstable
        direction).
    compiled : bool, default True
        Use the compiled kernel when numba is available (``False``: the numpy path).

    Returns
    -------
    samples : ndarray, shape (n, 2, n_samples)
        ``(phi, phi')`` at ``t_k = (n_transient + k) 2 pi / omega`` (``phi`` not wrapped; see
        :func:`wrap_angle`).
    exponents : ndarray, shape (n,)
        Only with ``lyapunov=True``.

    Raises
    ------
    ValueError
        If ``gammas`` or ``y0`` is not finite or has the wrong shape, ``omega0`` or ``omega`` is
        not positive, ``beta`` is negative, or a count is not an integer in its range.

    Examples
    --------
    Taylor's cascade from ``y0 = (-pi/2, 0)``: period 1, 2 and 4 at three drive strengths:

    >>> import numpy as np
    >>> from mechanics import bifurcation_diagram, stroboscopic_period
    >>> S = bifurcation_diagram([1.06, 1.078, 1.081], y0=(-np.pi / 2, 0.0), n_transient=150, n_samples=8)
    >>> S.shape
    (3, 2, 8)
    >>> [stroboscopic_period(s) for s in S]
    [1, 2, 4]
    """
    gammas = finite_array("gammas", gammas, ndim=1)
    omega0, beta, _, omega = _driven_validate(omega0, beta, 0.0, omega)
    n_transient = _count("n_transient", n_transient, 0)
    n_samples = _count("n_samples", n_samples, 1)
    steps = _count("steps_per_period", steps_per_period, 4)
    y0 = finite_array("y0", y0)
    if y0.shape == (2,):
        y0 = np.repeat(y0[:, None], gammas.size, axis=1)
    elif y0.shape != (2, gammas.size):
        raise ValueError(f"y0 must have shape (2,) or (2, {gammas.size}), got {y0.shape}")
    from ._compiled import driven_pendulum_ensemble
    samples, lyap = driven_pendulum_ensemble(y0[0], y0[1], gammas, omega0, beta, omega, n_transient,
                                             n_samples, steps, lyapunov=lyapunov, compiled=compiled)
    return (samples, lyap) if lyapunov else samples


def stroboscopic_period(samples, *, tol=1e-5, max_period=None, angle=True) -> int:
    """The period (in drive periods) of a sequence of stroboscopic samples; 0 if none is found.

    The smallest ``p`` such that every sample equals the one ``p`` periods later to within
    ``tol`` (max-norm of the state difference, the angle compared modulo ``2 pi`` if ``angle``).

    Parameters
    ----------
    samples : array_like, shape (2, N)
        ``(phi, phi')`` once per drive period (e.g. from :meth:`DrivenDampedPendulum.stroboscopic`).
    tol : float, default 1e-5
        Tolerance (rad and rad/s); the samples must be well converged onto the attractor.
    max_period : int, optional
        Largest period tried (default ``N // 2``).
    angle : bool, default True
        Compare ``phi`` modulo ``2 pi`` (a rolling orbit advancing by whole turns counts as periodic).

    Returns
    -------
    int
        The period ``p >= 1``, or 0 (no period up to ``max_period``: chaotic, quasi-periodic, or
        not yet converged).

    Raises
    ------
    ValueError
        If ``samples`` is not finite or not of shape ``(2, N)`` with ``N >= 2``, ``tol`` is not
        positive, or ``max_period`` is not an integer >= 1.

    Examples
    --------
    A period-2 orbit, and one that rolls over by a whole turn each period (periodic only modulo
    ``2 pi``):

    >>> import numpy as np
    >>> from mechanics import stroboscopic_period
    >>> stroboscopic_period([[0.1, -0.4] * 4, [17.9, 19.0] * 4])
    2
    >>> rolling = [2 * np.pi * np.arange(6), np.full(6, 6.0)]
    >>> stroboscopic_period(rolling), stroboscopic_period(rolling, angle=False)
    (1, 0)
    """
    s = finite_array("samples", samples)
    if s.ndim != 2 or s.shape[0] != 2 or s.shape[1] < 2:
        raise ValueError(f"samples must have shape (2, N) with N >= 2, got {s.shape}")
    tol = positive("tol", tol)
    n = s.shape[1]
    pmax = n // 2 if max_period is None else _count("max_period", max_period, 1)
    for p in range(1, min(pmax, n - 1) + 1):
        d_phi = s[0, p:] - s[0, :-p]
        if angle:
            d_phi = wrap_angle(d_phi)
        if np.max(np.abs(d_phi)) <= tol and np.max(np.abs(s[1, p:] - s[1, :-p])) <= tol:
            return p
    return 0


# ---------------------------------------------------------------------------------------------
# Foucault pendulum
# ---------------------------------------------------------------------------------------------

#: Sidereal rotation rate of the Earth, rad/s.
EARTH_OMEGA = 7.2921159e-5
#: Latitude of the Pantheon in Paris, where Foucault hung his 67 m pendulum in 1851, rad.
PANTHEON_LATITUDE = float(np.radians(48.8462))


class FoucaultPendulum:
    """A small-amplitude pendulum on the rotating Earth.

    Parameters
    ----------
    l : float, default 67.0
        Length, m (> 0); the default is Foucault's pendulum in the Pantheon.
    g : float, default 9.81
        Effective gravity at the site (gravitation plus the centrifugal term of the Earth's
        rotation at the pivot), m/s^2 (> 0).
    latitude : float, default the Pantheon's 48.846 degrees north (in rad)
        Geographic latitude in rad, in ``[-pi/2, pi/2]`` (positive north).
    Omega : float, default 7.2921159e-5
        The Earth's sidereal rotation rate, rad/s (finite; 0 is a non-rotating Earth).

    Notes
    -----
    State ``y = (x, y, x', y')``: the horizontal displacement of the bob from its rest position in m
    (``x`` east, ``y`` north) and its rates in m/s; local frame east-north-up, rotating with the Earth.
    In that frame the angular velocity of the Earth is ``Omega (0, cos(latitude), sin(latitude))``,
    and the equations of motion are, to first order in ``Omega`` and in the amplitude,

        x'' = -omega0^2 x + 2 Omega_z y',    y'' = -omega0^2 y - 2 Omega_z x',

    with ``omega0^2 = g / l`` and ``Omega_z = Omega sin(latitude)``: the horizontal part of the
    Coriolis acceleration ``-2 Omega x v``. (The centrifugal acceleration is part of the effective
    ``g``; its variation across the swing, of relative size ``Omega^2 / omega0^2 ~ 1e-8``, is dropped,
    as is the vertical motion of the bob, second order in the amplitude.) In a frame turning
    about the vertical at the rate ``-Omega_z`` these equations become those of an isotropic
    oscillator of frequency ``sqrt(omega0^2 + Omega_z^2)``: the swing plane turns clockwise seen from
    above at exactly ``Omega_z`` (:attr:`precession_rate`), counter-clockwise in the southern
    hemisphere.

    Attributes
    ----------
    l, g, latitude, Omega : float
        The validated parameters (m, m/s^2, rad, rad/s).

    Raises
    ------
    ValueError
        If ``l`` or ``g`` is not positive, ``latitude`` is outside ``[-pi/2, pi/2]`` or ``Omega``
        is not finite.

    Examples
    --------
    In Paris the swing plane turns once in 31.8 hours; on a planet spinning at 0.1 rad/s, at
    its north pole, the precession measured over 20 s is the predicted 0.1 rad/s:

    >>> import numpy as np
    >>> from mechanics import FoucaultPendulum
    >>> round(FoucaultPendulum().precession_period / 3600, 1)
    31.8
    >>> fast = FoucaultPendulum(l=1.0, latitude=np.pi / 2, Omega=0.1)
    >>> tr = fast.simulate([0.01, 0.0, 0.0, 0.0], (0.0, 20.0), max_step=0.05)
    >>> round(fast.measured_precession_rate(tr), 2)
    0.1
    """

    n_state = 4

    def __init__(self, l=67.0, g=9.81, latitude=PANTHEON_LATITUDE, Omega=EARTH_OMEGA):
        from ._validation import finite, in_range
        self.l = positive("l", l)
        self.g = positive("g", g)
        self.latitude = in_range("latitude", latitude, -np.pi / 2, np.pi / 2)
        self.Omega = finite("Omega", Omega)
        from ._compiled import CompiledRHS, foucault_rhs
        self._rhs = CompiledRHS(self._rhs_reference, foucault_rhs, params=self.params, plain_lists=foucault_rhs)
        self._rhs.state_names = {"coordinates": ("x", "y")}

    @property
    def omega0(self) -> float:
        """Angular frequency ``sqrt(g / l)`` of the pendulum without rotation, rad/s."""
        return float(np.sqrt(self.g / self.l))

    @property
    def Omega_z(self) -> float:
        """Vertical component of the Earth's angular velocity, ``Omega sin(latitude)``, rad/s."""
        return float(self.Omega * np.sin(self.latitude))

    @property
    def precession_rate(self) -> float:
        """Rate at which the swing plane turns, ``Omega sin(latitude)`` in rad/s, positive clockwise seen
        from above (the northern hemisphere's sense)."""
        return self.Omega_z

    @property
    def precession_period(self) -> float:
        """Time for the swing plane to turn once, ``2 pi / |Omega sin(latitude)|`` in s (inf at the equator)."""
        r = abs(self.precession_rate)
        return float(2 * np.pi / r) if r > 0 else float("inf")

    @property
    def params(self) -> np.ndarray:
        """``(omega0^2, Omega_z)``, the compiled right-hand side's ``p``."""
        return np.array([self.g / self.l, self.Omega_z])

    def _rhs_reference(self, t, y):
        x, yy, vx, vy = y
        w2, oz = self.g / self.l, self.Omega_z
        return np.array([vx, vy, -w2 * x + 2 * oz * vy, -w2 * yy - 2 * oz * vx])

    @property
    def rhs(self):
        """``rhs(t, y) -> (x', y', x'', y'')`` for ``y = (x, y, x', y')`` (numpy; carries compiled code)."""
        return self._rhs

    def accelerations(self, t, y) -> np.ndarray:
        """``(x'', y'')`` in m/s^2 for one state ``(4,)`` or many ``(4, ...)`` (``t`` in s; unused).

        Examples
        --------
        >>> FoucaultPendulum(l=9.81, g=9.81, Omega=0.0).accelerations(0.0, [0.1, 0.2, 0.0, 0.0])
        array([-0.1, -0.2])
        """
        y = _states(y, 4)
        w2, oz = self.g / self.l, self.Omega_z
        return np.stack([-w2 * y[0] + 2 * oz * y[3], -w2 * y[1] - 2 * oz * y[2]])

    def energy(self, y):
        """``(x'^2 + y'^2)/2 + omega0^2 (x^2 + y^2)/2`` per unit mass, J/kg; conserved (the Coriolis force does no work).

        ``y`` one state ``(4,)``, states ``(4, ...)`` or a Trajectory of this pendulum.

        Examples
        --------
        >>> FoucaultPendulum(l=1.0, g=4.0).energy([0.5, 0.0, 0.0, 1.0])
        1.0
        """
        y = _states(_states_of(y, ("x", "y", "x_dot", "y_dot"), "the Foucault pendulum"), 4)
        e = 0.5 * (y[2] ** 2 + y[3] ** 2) + 0.5 * self.g / self.l * (y[0] ** 2 + y[1] ** 2)
        return float(e) if np.ndim(e) == 0 else e

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (x, y, x', y')`` (m, m/s); options go to :func:`mechanics.simulate`.

        The trajectory's rows are named ``x, y, x_dot, y_dot`` (``tr["x"]``, ``tr.q``).
        """
        y0 = finite_array("y0", y0, shape=(4,))
        return _simulate(self.rhs, y0, t_span, t_eval=t_eval, **options)

    def swing_azimuth(self, traj: Trajectory, window: float | None = None):
        """Direction of the swing plane along a trajectory, one value per window.

        In each window (default: one oscillation period ``2 pi / omega0``) the direction is the major
        axis of the bob's positions (from their second moments,
        ``theta = atan2(2 <x y>, <x^2> - <y^2>) / 2``), counter-clockwise from east, unwrapped along
        time (an axis is defined modulo ``pi``).

        Returns
        -------
        t_mid : ndarray
            Window centres, s.
        azimuth : ndarray
            Swing-plane direction, rad, counter-clockwise from east.
        """
        w = 2 * np.pi / self.omega0 if window is None else positive("window", window)
        t, x, y = traj.t, traj.y[0], traj.y[1]
        edges = np.arange(t[0], t[-1] + 1e-9 * w, w)
        idx = np.searchsorted(t, edges)
        t_mid, ang = [], []
        for a, b in zip(idx[:-1], idx[1:]):
            if b - a < 8:
                continue
            xs, ys = x[a:b], y[a:b]
            ang.append(0.5 * np.arctan2(2 * np.mean(xs * ys), np.mean(xs * xs) - np.mean(ys * ys)))
            t_mid.append(0.5 * (t[a] + t[b - 1]))
        if len(ang) < 2:
            raise ValueError("the trajectory must span at least two windows with 8 samples each")
        return np.array(t_mid), 0.5 * np.unwrap(2 * np.array(ang))

    def measured_precession_rate(self, traj: Trajectory, window: float | None = None) -> float:
        """Precession rate fitted to :meth:`swing_azimuth` (least squares), rad/s, positive clockwise."""
        t_mid, az = self.swing_azimuth(traj, window)
        return float(-np.polyfit(t_mid, az, 1)[0])

    def __repr__(self) -> str:
        return (f"FoucaultPendulum(l={self.l:g}, g={self.g:g}, latitude={self.latitude:g}, "
                f"Omega={self.Omega:g})")


# ------------------------------------------------------------------------------------------------
# The plane pendulum with a constraint: Cartesian coordinates, the rod tension, the bobs' energies
# ------------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def cartesian_pendulum() -> LagrangianSystem:
    """The plane pendulum in the bob's Cartesian coordinates, with one holonomic constraint.

    ``L = m (x'^2 + y'^2)/2 - m g y`` with ``g_1 = (x^2 + y^2 - l^2)/2 = 0`` (pivot at the origin,
    ``y`` upwards, so the bob hangs at ``(0, -l)``). The multiplier ``lambda_1`` gives the
    constraint force ``lambda_1 (x, y)`` on the bob; the rod tension (positive when the rod pulls
    towards the pivot) is ``T = -lambda_1 l`` (compare :func:`pendulum_tension`).

    Returns
    -------
    LagrangianSystem
        Coordinates ``x(t), y(t)``, state ``y = (x, y, x', y')`` (m, m/s), one constraint and its
        multiplier ``lambda_1(t)``; parameters the sympy symbols ``m`` (kg), ``g`` (m/s^2) and
        ``l`` (m), all positive. The same (cached) object on every call.

    Examples
    --------
    >>> from mechanics.pendulums import cartesian_pendulum
    >>> pend = cartesian_pendulum()
    >>> pend.multipliers
    [lambda_1(t)]
    >>> [eq.lhs for eq in pend.equations[:2]]
    [m*Derivative(x(t), (t, 2)) - lambda_1(t)*x(t), g*m + m*Derivative(y(t), (t, 2)) - lambda_1(t)*y(t)]
    """
    t = sp.Symbol("t")
    m, g, l = sp.symbols("m g l", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - m * g * y
    return LagrangianSystem(L, [x, y], t, constraints=[(x ** 2 + y ** 2 - l ** 2) / 2])


def pendulum_tension(theta, theta_dot, *, m: float = 1.0, g: float = 9.81, l: float = 1.0):
    """Rod tension of the plane pendulum, ``T = m (g cos(theta) + l theta'^2)`` in N.

    The weight's component along the rod plus the centripetal force; positive when the rod pulls
    the bob towards the pivot.

    Parameters
    ----------
    theta : float or array_like
        Angle of the rod from the downward vertical (rad).
    theta_dot : float or array_like
        Its rate (rad/s); broadcast with ``theta``.
    m : float, default 1
        Mass of the bob (kg), ``> 0``.
    g : float, default 9.81
        Gravitational acceleration (m/s^2), finite.
    l : float, default 1
        Length of the rod (m), ``> 0``.

    Returns
    -------
    float or ndarray
        The tension (N), broadcast shape of ``theta`` and ``theta_dot``.

    Raises
    ------
    ValueError
        If ``m`` or ``l`` is not positive or ``g`` is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.pendulums import pendulum_tension
    >>> round(float(pendulum_tension(0.0, 2.0, m=0.5)), 6)      # m (g + l theta'^2) at the bottom
    6.905
    >>> round(float(pendulum_tension(np.pi / 3, 0.0)), 6)       # a turning point: m g cos(theta)
    4.905
    """
    from ._validation import finite

    m, l = positive("m", m), positive("l", l)
    g = finite("g", g)
    return m * (g * np.cos(theta) + l * np.asarray(theta_dot, dtype=float) ** 2)


def bob_energies(pendulum, y) -> np.ndarray:
    """Energies ``m_a |v_a|^2/2 + m_a g h_a`` of the two bobs of a double pendulum, in J.

    Heights ``h_a`` are counted from each bob's rest position, so both energies are zero at rest;
    their sum is the pendulum's energy relative to rest (the rods' forces move energy between the
    bobs, which shows the exchange between the normal modes).

    Parameters
    ----------
    pendulum : DoublePendulum
        Supplies ``m1, m2`` (kg), ``l1, l2`` (m) and ``g`` (m/s^2).
    y : array_like, shape (4,) or (4, N)
        States ``(theta1, theta2, omega1, omega2)`` (rad, rad/s).

    Returns
    -------
    ndarray, shape (2,) or (2, N)
        The energies of bob 1 and bob 2 (J).

    Raises
    ------
    ValueError
        If ``y`` does not have 4 rows.

    Examples
    --------
    >>> from mechanics.pendulums import DoublePendulum, bob_energies
    >>> [round(float(e), 6) for e in bob_energies(DoublePendulum(), [0.3, 0.0, 0.0, 0.0])]
    [0.438149, 0.438149]
    """
    y = np.asarray(y, dtype=float)
    if y.ndim == 0 or y.shape[0] != 4:
        raise ValueError(f"y must have shape (4,) or (4, N) = (theta1, theta2, omega1, omega2), got {y.shape}")
    th1, th2, w1, w2 = y
    l1, l2, m1, m2, g = pendulum.l1, pendulum.l2, pendulum.m1, pendulum.m2, pendulum.g
    v1 = (l1 * w1) ** 2
    v2 = v1 + (l2 * w2) ** 2 + 2 * l1 * l2 * w1 * w2 * np.cos(th1 - th2)
    h1 = l1 * (1 - np.cos(th1))
    h2 = h1 + l2 * (1 - np.cos(th2))
    return np.array([0.5 * m1 * v1 + m1 * g * h1, 0.5 * m2 * v2 + m2 * g * h2])


__all__ += ["cartesian_pendulum", "pendulum_tension", "bob_energies"]
