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

from functools import lru_cache

import numpy as np
import sympy as sp

from ._validation import finite_array, positive
from .integrate import Trajectory, simulate as _simulate
from ._compiled import CompiledRHS, compile_rhs, function_source
from .lagrangian import LagrangianSystem

__all__ = [
    "SphericalPendulum",
    "DoublePendulum",
    "spherical_pendulum_lagrangian",
    "double_pendulum_lagrangian",
    "double_pendulum_accelerations",
]

# ---------------------------------------------------------------------------------------------
# Symbolic systems (built once per process)
# ---------------------------------------------------------------------------------------------


@lru_cache(maxsize=None)
def spherical_pendulum_lagrangian() -> LagrangianSystem:
    """The spherical pendulum as a :class:`LagrangianSystem`.

    ``L = m l^2 (theta'^2 + phi'^2 sin^2 theta) / 2 + m g l cos theta`` (report section 3.1.1), with
    coordinates ``theta(t), phi(t)`` and parameters ``m, l, g`` (sympy symbols of those names).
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
    return system.to_numeric(dict(zip(names, values)))


def _states(y, n_state: int, name: str = "y") -> np.ndarray:
    """``y`` as a float array with first axis ``n_state`` (one state or many)."""
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 0 or arr.shape[0] != n_state:
        raise ValueError(f"{name} must have shape ({n_state},) or ({n_state}, ...), got {arr.shape}")
    return arr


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
    pivot height: ``E = T - (m1 + m2) g l1 cos theta1 - m2 g l2 cos theta2``.

    The equations come from :func:`double_pendulum_lagrangian`; ``rhs``, ``energy`` and
    ``simulate`` delegate to its :class:`~mechanics.NumericLagrangianSystem` (attribute ``numeric``).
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

    def accelerations(self, y):
        """``(theta1'', theta2'')`` for one state or an array of states ``(4, ...)`` (vectorised closed form)."""
        y = _states(y, 4)
        return double_pendulum_accelerations(y[0], y[1], y[2], y[3], **self.parameters)

    def energy(self, y):
        """Total energy in J for one state (4,) or many (4, ...); zero at the pivot height."""
        y = _states(y, 4)
        if y.ndim <= 2:
            return self.numeric.energy(y)
        return self.numeric.energy(y.reshape(4, -1)).reshape(y.shape[1:])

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
    (:meth:`cartesian_rhs`, state ``s = (x, y, z, vx, vy, vz)``) and converts the result back.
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

    def energy(self, y):
        """Energy in J for one state (4,) or many (4, ...); zero at the pivot height."""
        y = _states(y, 4)
        if y.ndim <= 2:
            return self.numeric.energy(y)
        return self.numeric.energy(y.reshape(4, -1)).reshape(y.shape[1:])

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
        rhs = CompiledRHS(reference, _cartesian_kernel, params=[self.g, self.l, alpha])
        traj = _simulate(rhs, s0, t_span, t_eval=t_eval, **options)
        y = self.from_cartesian(traj.y, phi_start=y0[1])
        info = dict(traj.info)
        info["cartesian"] = traj.y
        return Trajectory(t=traj.t, y=y, nfev=traj.nfev, method=traj.method, info=info)

    def simulate_chart(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate the ``(theta, phi)`` equations directly (singular at the poles; for comparison)."""
        y0 = finite_array("y0", y0, shape=(4,))
        return self.numeric.simulate(y0, t_span, t_eval=t_eval, **options)

    def __repr__(self) -> str:
        return f"SphericalPendulum(l={self.l:g}, g={self.g:g}, m={self.m:g})"
