"""Rigid bodies: inertia tensors, Euler angles, angular velocity and the free rigid body.

This module is the public face of the rigid-body part of the package. The inertia
catalogue lives in :mod:`mechanics.inertia` and the rotation conventions in
:mod:`mechanics.rotations`; both are re-exported here, so ``mechanics.rigid_body.X``
works for every name. This file holds the dynamics: Euler's equations of the
torque-free body (:class:`FreeRigidBody`) and the exact period of the free
asymmetric top (:func:`free_top_period`, Landau & Lifshitz, *Mechanics*, section 37).

Conventions: ``R = R3(psi) R1(theta) R3(phi)``, rows of ``R`` are the body axes in
space components; quaternions scalar first, ``R = quaternion_to_matrix(q)``.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipkm1

from ._validation import finite_array, positive
from .inertia import (check_principal_moments, cuboid_inertia, disc_inertia, inertia_tensor,
                      principal_axes, solid_torus_inertia, thin_hoop_inertia)
from .integrate import Trajectory, simulate
from .rotations import (angular_velocity_from_matrix, body_angular_velocity, check_rotation_matrix,
                        euler_angles, euler_matrix, hat, matrix_to_quaternion, quaternion_to_matrix,
                        space_angular_velocity, symbolic_euler_matrix, symbolic_rotation)

__all__ = [
    "inertia_tensor", "principal_axes", "check_principal_moments",
    "disc_inertia", "thin_hoop_inertia", "solid_torus_inertia", "cuboid_inertia",
    "euler_matrix", "euler_angles", "body_angular_velocity", "space_angular_velocity",
    "angular_velocity_from_matrix", "hat", "quaternion_to_matrix", "matrix_to_quaternion",
    "check_rotation_matrix", "symbolic_rotation", "symbolic_euler_matrix",
    "FreeRigidBody", "free_top_period", "intermediate_axis_flip_period", "polhode", "energy_ellipsoid",
]


def free_top_period(I1, I2, I3, energy, L) -> float:
    """Exact period of the body-frame angular velocity of a torque-free asymmetric top.

    Landau & Lifshitz, *Mechanics*, section 37. With the moments sorted
    ``Ia < Ib < Ic`` and ``M = |L|``, ``E`` the kinetic energy:

    * ``M^2 > 2 E Ib`` (the polhode circles the ``c`` axis)::

          T = 4 K(k) sqrt(Ia Ib Ic / ((Ic - Ib)(M^2 - 2 E Ia))),
          k^2 = (Ib - Ia)(2 E Ic - M^2) / ((Ic - Ib)(M^2 - 2 E Ia));

    * ``M^2 < 2 E Ib`` (it circles the ``a`` axis): the same with ``a`` and ``c`` exchanged,
      ``T = 4 K(k) sqrt(Ia Ib Ic / ((Ib - Ia)(2 E Ic - M^2)))``,
      ``k^2 = (Ic - Ib)(M^2 - 2 E Ia) / ((Ib - Ia)(2 E Ic - M^2))``;

    * ``M^2 = 2 E Ib`` (the separatrix through the intermediate axis, to rounding): ``inf``; also
      for a spherical top (all moments equal), whose angular velocity is constant.

    ``K`` is the complete elliptic integral of the first kind, ``K(k) = scipy.special.ellipk(k**2)``
    (evaluated as ``ellipkm1(1 - k**2)`` with ``1 - k^2`` formed without cancellation).
    After ``T`` the vector ``omega`` (body components) returns to its initial value; a body
    spinning near its intermediate axis flips over twice per period (``omega_b`` changes sign
    at intervals ``T/2``). For a symmetric top (two equal moments) ``T`` is the period of the
    body-frame precession of ``omega`` about the symmetry axis.

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments in kg m^2 (any order; they are sorted).
    energy : float
        Kinetic energy ``E > 0`` in J.
    L : float
        Magnitude of the angular momentum in kg m^2/s, with ``2 E Imin <= L^2 <= 2 E Imax``.

    Returns
    -------
    float
        The period in s (``inf`` on the separatrix).

    Raises
    ------
    ValueError
        For unphysical moments, or ``L^2`` outside ``[2 E Imin, 2 E Imax]``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import free_top_period
    >>> # a symmetric top (I1 = I2 = 1, I3 = 2) precesses in the body at Omega = (I3 - I1) omega3 / I1
    >>> w = np.array([0.5, 0.0, 1.0]); I = np.array([1.0, 1.0, 2.0])
    >>> T = free_top_period(*I, 0.5 * np.sum(I * w**2), np.linalg.norm(I * w))
    >>> round(T, 10), round(2 * np.pi / 1.0, 10)
    (6.2831853072, 6.2831853072)
    """
    Ia, Ib, Ic = sorted(check_principal_moments(I1, I2, I3))
    E = positive("energy", energy)
    M2 = positive("L", L) ** 2
    tol = 1e-12 * M2
    if M2 < 2 * E * Ia - tol or M2 > 2 * E * Ic + tol:
        raise ValueError(f"L^2 = {M2:g} must lie in [2 E Imin, 2 E Imax] = [{2 * E * Ia:g}, {2 * E * Ic:g}]")
    mid = M2 - 2 * E * Ib
    if abs(mid) <= 4 * np.finfo(float).eps * M2:      # on the separatrix to rounding
        mid = 0.0
    return _ll_period(Ia, Ib, Ic, max(M2 - 2 * E * Ia, 0.0), mid, max(2 * E * Ic - M2, 0.0))


def _ll_period(Ia, Ib, Ic, low, mid, high) -> float:
    """Landau-Lifshitz period from sorted moments and ``low = M^2 - 2E Ia``, ``mid = M^2 - 2E Ib``,
    ``high = 2E Ic - M^2`` (passed separately so that callers can compute them without cancellation)."""
    if mid == 0.0:
        return float("inf")
    # the complementary parameter 1 - k^2 = (Ic - Ia)|mid| / d is formed directly, so that K stays
    # accurate next to the separatrix, where k^2 -> 1 and K diverges logarithmically
    d = (Ic - Ib) * low if mid > 0 else (Ib - Ia) * high
    p = min((Ic - Ia) * abs(mid) / d, 1.0)
    return float(4 * ellipkm1(p) * np.sqrt(Ia * Ib * Ic / d))


def intermediate_axis_flip_period(I1, I2, I3, omega0) -> float:
    """Period of the tennis-racket (Dzhanibekov) flip for the initial body angular velocity ``omega0``.

    The body-frame angular velocity is periodic with the period :func:`free_top_period` of
    ``E = sum(I_a omega_a^2)/2`` and ``|L| = |I omega|``; during one period a body spun close
    to its intermediate axis turns over twice (the time between successive flips is half of it).
    The differences ``M^2 - 2 E I_k`` are computed directly from ``omega0``, so tosses very close
    to the separatrix (``omega0`` within 1e-8 of the intermediate axis) keep full accuracy; only an
    exactly separatrix ``omega0`` gives ``inf``.

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments (kg m^2), in the order of the components of ``omega0``.
    omega0 : array_like, shape (3,)
        Initial body angular velocity in rad/s.

    Returns
    -------
    float
        The period of ``omega`` (body components) in s; ``inf`` exactly on the separatrix.

    Raises
    ------
    ValueError
        For unphysical moments or a non-finite ``omega0`` of the wrong shape.

    Examples
    --------
    >>> from mechanics import FreeRigidBody, intermediate_axis_flip_period
    >>> T = intermediate_axis_flip_period(1.0, 2.0, 3.0, [0.01, 2.0, 0.01])
    >>> round(T, 4)
    21.9551
    >>> traj = FreeRigidBody(1.0, 2.0, 3.0).simulate([0.01, 2.0, 0.01], (0.0, T), rtol=1e-10, atol=1e-12)
    >>> [round(float(x), 4) for x in traj.y[:3, -1]]  # omega is back where it started
    [0.01, 2.0, 0.01]
    """
    I = np.array(check_principal_moments(I1, I2, I3))
    w = finite_array("omega0", omega0, shape=(3,))
    if not np.any(w):
        raise ValueError("omega0 must not be zero")
    order = np.argsort(I, kind="stable")
    (Ia, Ib, Ic), (wa, wb, wc) = I[order], w[order]
    # M^2 - 2 E I_k = sum_j I_j (I_j - I_k) w_j^2, evaluated without the cancellation of M^2 - 2 E I_k
    low = Ib * (Ib - Ia) * wb**2 + Ic * (Ic - Ia) * wc**2
    mid = Ia * (Ia - Ib) * wa**2 + Ic * (Ic - Ib) * wc**2
    high = Ia * (Ic - Ia) * wa**2 + Ib * (Ic - Ib) * wb**2
    return _ll_period(Ia, Ib, Ic, low, mid, high)


class FreeRigidBody:
    """A torque-free rigid body in its principal-axis body frame (report section 2.2.4).

    Euler's equations (torque free)::

        I1 omega1' = (I2 - I3) omega2 omega3
        I2 omega2' = (I3 - I1) omega3 omega1
        I3 omega3' = (I1 - I2) omega1 omega2

    State layout
    ------------
    ``y = (omega1, omega2, omega3, q0, q1, q2, q3)``: body components of the angular
    velocity (rad/s) and a unit quaternion (scalar first) of the orientation, with
    ``R = quaternion_to_matrix(q)`` (rows = body axes in space components). The
    orientation obeys ``q' = q * (0, omega) / 2 + k (1 - |q|^2) q`` with ``k = |omega|``;
    the second term vanishes on ``|q| = 1`` and pulls the numerical solution back to it,
    and :meth:`simulate` also renormalises ``q`` at the output times. Quaternions have no
    Euler-angle singularity (no gimbal lock). The rows of a :meth:`simulate` trajectory are
    named ``omega1, omega2, omega3, q0, q1, q2, q3`` (:attr:`STATE_NAMES`; ``tr["omega3"]``).
    :attr:`rhs` also accepts the angular velocity alone (length 3), for Euler's equations
    without the orientation.

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments of inertia in kg m^2 (positive, obeying the triangle inequalities).

    Attributes
    ----------
    I1, I2, I3 : float
        The validated principal moments (kg m^2).
    moments : ndarray, shape (3,)
        ``(I1, I2, I3)``.

    Raises
    ------
    ValueError
        If a moment is not positive and finite or the moments violate a triangle inequality
        (``I1 + I2 >= I3`` and its permutations).

    Examples
    --------
    The tennis-racket flip: spun about the intermediate axis with a small wobble, the body turns
    over in half the period of :meth:`period` (``omega2`` changes sign), while the energy and the
    angular momentum in space stay constant:

    >>> import numpy as np
    >>> from mechanics import FreeRigidBody
    >>> body = FreeRigidBody(1.0, 2.0, 3.0)
    >>> half = body.period([0.01, 1.0, 0.0]) / 2
    >>> tr = body.simulate([0.01, 1.0, 0.0], (0.0, half), t_eval=np.linspace(0.0, half, 101))
    >>> [round(float(w), 6) for w in tr["omega2"][[0, -1]]]
    [1.0, -1.0]
    >>> L = body.angular_momentum_space(tr)
    >>> bool(np.allclose(L, L[:, :1], atol=1e-9)), bool(np.allclose(body.energy(tr), 1.00005, rtol=1e-9))
    (True, True)
    """

    #: Names of the rows of the state ``y = (omega, quaternion)``.
    STATE_NAMES = ("omega1", "omega2", "omega3", "q0", "q1", "q2", "q3")

    def __init__(self, I1, I2, I3):
        self.I1, self.I2, self.I3 = check_principal_moments(I1, I2, I3)
        self.moments = np.array([self.I1, self.I2, self.I3])
        self._rhs = _free_body_rhs(self.I1, self.I2, self.I3)

    def __repr__(self) -> str:
        return f"FreeRigidBody(I1={self.I1:g}, I2={self.I2:g}, I3={self.I3:g})"

    def euler_rhs(self, omega) -> np.ndarray:
        """``d omega/dt`` from Euler's equations; ``omega`` of shape (3,) or (3, N)."""
        w1, w2, w3 = np.asarray(omega, dtype=float)[:3]
        I1, I2, I3 = self.I1, self.I2, self.I3
        return np.array([(I2 - I3) / I1 * w2 * w3, (I3 - I1) / I2 * w3 * w1, (I1 - I2) / I3 * w1 * w2])

    @property
    def rhs(self):
        """``rhs(t, y) -> dy/dt`` for the state ``y`` of length 3 (omega only) or 7 (omega and quaternion).

        A callable (numpy; this body has no compiled code), the same object on every access, so
        ``mechanics.simulate(body.rhs, y0, ...)`` integrates Euler's equations (with the
        orientation when ``y0`` has length 7, its rows then named :attr:`STATE_NAMES`).

        Examples
        --------
        >>> body = FreeRigidBody(1.0, 2.0, 3.0)
        >>> body.rhs(0.0, [1.0, 1.0, 1.0])       # ((I2 - I3)/I1 w2 w3, (I3 - I1)/I2 w3 w1, (I1 - I2)/I3 w1 w2)
        array([-1.        ,  1.        , -0.33333333])
        """
        return self._rhs

    def simulate(self, omega0, t_span, t_eval=None, orientation0=None, **options) -> Trajectory:
        """Integrate Euler's equations together with the orientation.

        Parameters
        ----------
        omega0 : array_like, shape (3,)
            Initial body angular velocity in rad/s.
        t_span : (float, float)
            Time interval in s.
        t_eval : array_like, optional
            Output times.
        orientation0 : array_like, optional
            Initial orientation: a rotation matrix of shape (3, 3) (rows = body axes in space
            components) or a quaternion of shape (4,). Default: the identity (body axes = space axes).
        **options
            Passed to :func:`mechanics.integrate.simulate`; defaults here are
            ``rtol=1e-12, atol=1e-12``.

        Returns
        -------
        Trajectory
            ``y`` of shape (7, N): rows 0-2 the body angular velocity, rows 3-6 the unit quaternion
            (renormalised at every output time).
        """
        w0 = finite_array("omega0", omega0, shape=(3,))
        if orientation0 is None:
            q0 = np.array([1.0, 0.0, 0.0, 0.0])
        else:
            o = finite_array("orientation0", orientation0)
            if o.shape == (3, 3):
                q0 = matrix_to_quaternion(check_rotation_matrix(o, name="orientation0"))
            elif o.shape == (4,):
                norm = np.linalg.norm(o)
                if norm == 0:
                    raise ValueError("orientation0 quaternion must not be zero")
                q0 = o / norm
            else:
                raise ValueError(f"orientation0 must have shape (3, 3) or (4,), got {o.shape}")
        options.setdefault("rtol", 1e-12)
        options.setdefault("atol", 1e-12)
        traj = simulate(self.rhs, np.concatenate([w0, q0]), t_span, t_eval=t_eval, **options)
        y = traj.y.copy()
        y[3:7] /= np.linalg.norm(y[3:7], axis=0)
        return Trajectory(t=traj.t, y=y, nfev=traj.nfev, method=traj.method, info=traj.info,
                          names=self.STATE_NAMES)

    @classmethod
    def _states(cls, y):
        if isinstance(y, Trajectory):
            if y.n_state not in (3, 7) or (y.names is not None and tuple(y.names) != cls.STATE_NAMES[:y.n_state]):
                theirs = ", ".join(y.names) if y.names is not None else f"{y.n_state} unnamed rows"
                raise ValueError(f"y is a trajectory of another system: its state is ({theirs}), a free rigid "
                                 f"body's is ({', '.join(cls.STATE_NAMES)}) or the angular velocity alone")
            return y.y
        return np.asarray(y, dtype=float)

    def energy(self, y):
        """Kinetic energy ``sum(I_a omega_a^2)/2`` in J; ``y`` a state (3,) or (7,), states (n, N) or a Trajectory.

        Raises
        ------
        ValueError
            For a Trajectory of another system.

        Examples
        --------
        >>> FreeRigidBody(1.0, 2.0, 3.0).energy([1.0, 1.0, 1.0])
        3.0
        """
        w = self._states(y)[:3]
        e = 0.5 * np.tensordot(self.moments, w**2, axes=1)
        return float(e) if np.ndim(e) == 0 else e

    def angular_momentum_body(self, y) -> np.ndarray:
        """Body components ``L_a = I_a omega_a`` (kg m^2/s); shape (3,) or (3, N)."""
        w = self._states(y)[:3]
        return self.moments.reshape((3,) + (1,) * (w.ndim - 1)) * w

    def rotation_matrices(self, y) -> np.ndarray:
        """Rotation matrices ``R`` (rows = body axes in space components): (3, 3) or (N, 3, 3)."""
        q = self._states(y)[3:7]
        if q.shape[0] != 4:
            raise ValueError("the state must hold the orientation (length 7)")
        return quaternion_to_matrix(np.moveaxis(q, 0, -1))

    def angular_momentum_space(self, y) -> np.ndarray:
        """Space components ``R^T L_body`` (kg m^2/s); constant for a free body. Shape (3,) or (3, N)."""
        L = self.angular_momentum_body(y)
        R = self.rotation_matrices(y)
        if L.ndim == 1:
            return R.T @ L
        return np.einsum("nba,bn->an", R, L)

    def angular_velocity_space(self, y) -> np.ndarray:
        """Space components ``R^T omega`` (rad/s); shape (3,) or (3, N)."""
        w = self._states(y)[:3]
        R = self.rotation_matrices(y)
        if w.ndim == 1:
            return R.T @ w
        return np.einsum("nba,bn->an", R, w)

    def period(self, omega0) -> float:
        """Exact period of ``omega(t)`` for the initial body angular velocity ``omega0`` (s)."""
        return intermediate_axis_flip_period(self.I1, self.I2, self.I3, omega0)


def _free_body_rhs(I1, I2, I3):
    """``rhs(t, y)`` of a free body with principal moments ``I1, I2, I3``: Euler's equations for
    ``y = omega`` (length 3), with the quaternion equation for ``y = (omega, q)`` (length 7)."""
    a1, a2, a3 = (I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3

    def rhs(t, y):
        y = np.asarray(y, dtype=float)
        if y.ndim != 1 or y.shape[0] not in (3, 7):
            raise ValueError(f"y must have length 3 (omega) or 7 (omega, quaternion), got shape {y.shape}")
        w1, w2, w3 = y[0], y[1], y[2]
        dw = np.array([a1 * w2 * w3, a2 * w3 * w1, a3 * w1 * w2])
        if y.shape[0] == 3:
            return dw
        w = y[:3]
        q0, qv = y[3], y[4:7]
        n2 = q0 * q0 + qv @ qv
        k = np.sqrt(w @ w) * (1.0 - n2)
        dq0 = -0.5 * (qv @ w) + k * q0
        dqv = 0.5 * (q0 * w + np.cross(qv, w)) + k * qv
        return np.concatenate([dw, [dq0], dqv])

    rhs.state_names = {"names": FreeRigidBody.STATE_NAMES}
    return rhs


def energy_ellipsoid(I1, I2, I3, energy, *, n: int = 25):
    """Mesh of the energy ellipsoid ``I1 w1^2 + I2 w2^2 + I3 w3^2 = 2 E`` in angular-velocity space.

    Returns ``(X, Y, Z)``, arrays of shape (n, 2n) of ``omega`` components (rad/s), for
    ``plot_surface``/``plot_wireframe``; the semi-axes are ``sqrt(2 E / I_a)``.

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments in kg m^2.
    energy : float
        Kinetic energy ``E > 0`` in J.
    n : int
        Mesh resolution (``n`` latitudes, ``2 n`` longitudes).

    Returns
    -------
    X, Y, Z : ndarray, shape (n, 2n)
        The components ``omega1, omega2, omega3`` (rad/s) of points on the ellipsoid.

    Raises
    ------
    ValueError
        For non-positive moments or energy, or ``n < 2``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rigid_body import energy_ellipsoid
    >>> X, Y, Z = energy_ellipsoid(1.0, 2.0, 3.0, 1.0, n=10)
    >>> X.shape
    (10, 20)
    >>> bool(np.allclose(1.0 * X**2 + 2.0 * Y**2 + 3.0 * Z**2, 2.0))
    True
    """
    I = check_principal_moments(I1, I2, I3)
    E = positive("energy", energy)
    u = np.linspace(0, np.pi, n)[:, None]
    v = np.linspace(0, 2 * np.pi, 2 * n)[None, :]
    a, b, c = (np.sqrt(2 * E / Ia) for Ia in I)
    return a * np.sin(u) * np.cos(v), b * np.sin(u) * np.sin(v), c * np.cos(u) * np.ones_like(v)


def polhode(I1, I2, I3, omega0, *, n_points: int = 400, t_max=None, **options) -> np.ndarray:
    """The polhode: the closed curve traced by the body angular velocity ``omega(t)``.

    ``omega`` stays on the intersection of the energy ellipsoid with the ellipsoid
    ``|I omega|^2 = L^2``. Euler's equations are integrated over one exact period
    (:func:`intermediate_axis_flip_period`), or over ``t_max`` if given (needed on the separatrix).

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments in kg m^2, in the order of the components of ``omega0``.
    omega0 : array_like, shape (3,)
        Initial body angular velocity in rad/s.
    n_points : int
        Number of samples, evenly spaced in time.
    t_max : float, optional
        Time span in s; by default one period (:func:`intermediate_axis_flip_period`).
    **options
        Passed on to :func:`mechanics.simulate` (e.g. ``rtol``).

    Returns
    -------
    ndarray, shape (3, n_points)
        Body components of ``omega`` in rad/s, evenly spaced in time.

    Raises
    ------
    ValueError
        For unphysical moments, a bad ``omega0`` or ``n_points``, or an infinite period (the
        separatrix) without ``t_max``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rigid_body import polhode
    >>> w = polhode(1.0, 2.0, 3.0, [0.3, 1.0, 0.5], n_points=100)
    >>> w.shape
    (3, 100)
    >>> energy = 0.5 * np.einsum('i,in->n', [1.0, 2.0, 3.0], w**2)
    >>> bool(np.ptp(energy) < 1e-7)  # on the energy ellipsoid all the way round
    True
    """
    body = FreeRigidBody(I1, I2, I3)
    w0 = finite_array("omega0", omega0, shape=(3,))
    if t_max is None:
        t_max = intermediate_axis_flip_period(I1, I2, I3, w0)
        if not np.isfinite(t_max):
            raise ValueError("omega0 lies on the separatrix (infinite period): pass t_max")
    t_max = positive("t_max", t_max)
    options.setdefault("rtol", 1e-10)
    options.setdefault("atol", 1e-12)
    t = np.linspace(0.0, t_max, int(n_points))
    return simulate(body.rhs, w0, (0.0, t_max), t_eval=t, **options).y


def polhode_start(I1, I2, I3, energy, L) -> np.ndarray:
    """A body angular velocity on the polhode of given kinetic energy and angular momentum.

    The polhode of a torque-free body with kinetic energy ``E`` and ``|L| = L`` is the
    intersection of the energy ellipsoid ``sum I_a w_a^2 = 2 E`` with the momentum ellipsoid
    ``sum I_a^2 w_a^2 = L^2``. With the moments sorted ``Ia <= Ib <= Ic`` and ``D = L^2 / (2 E)``,
    every polhode crosses the principal plane that contains the intermediate axis ``b`` and the
    axis it circles; this function returns that crossing point:

    * ``D > Ib`` (the polhode circles the ``c`` axis): ``w_a = 0``,
      ``w_b^2 = 2 E (Ic - D) / (Ib (Ic - Ib))``, ``w_c^2 = 2 E (D - Ib) / (Ic (Ic - Ib))``;
    * ``D < Ib`` (it circles the ``a`` axis): ``w_c = 0``,
      ``w_a^2 = 2 E (Ib - D) / (Ia (Ib - Ia))``, ``w_b^2 = 2 E (D - Ia) / (Ib (Ib - Ia))``;
    * ``D = Ib`` (the separatrix, to rounding): the intermediate axis itself, ``w = (0, sqrt(2 E / Ib), 0)``,
      a steady rotation.

    These follow from subtracting ``Ib`` times the energy equation from the momentum equation.
    Both returned components are non-negative; the opposite point ``-w`` lies on the mirror
    polhode (the same ``E`` and ``L``). Integrating Euler's equations from it traces the whole
    polhode (:func:`polhode`).

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments in kg m^2 (any order, obeying the triangle inequalities); the result is
        returned in the same order.
    energy : float
        Kinetic energy ``E > 0`` in J.
    L : float
        Magnitude of the angular momentum in kg m^2/s, with ``2 E Imin <= L^2 <= 2 E Imax``.

    Returns
    -------
    ndarray, shape (3,)
        Body components ``(w1, w2, w3)`` of the angular velocity in rad/s.

    Raises
    ------
    ValueError
        For unphysical moments, ``energy <= 0``, ``L <= 0``, or ``L^2`` outside ``[2 E Imin, 2 E Imax]``.

    Examples
    --------
    >>> w = polhode_start(1.0, 2.0, 3.0, 1.0, 2.2)          # L^2/(2E) = 2.42 > I2: circles e3
    >>> bool(w[0] == 0.0), round(float(w @ np.diag([1.0, 2.0, 3.0]) @ w), 12)
    (True, 2.0)
    """
    I = np.array(check_principal_moments(I1, I2, I3))
    E = positive("energy", energy)
    D = positive("L", L) ** 2 / (2 * E)
    order = np.argsort(I, kind="stable")
    Ia, Ib, Ic = I[order]
    tol = 1e-12 * D
    if D < Ia - tol or D > Ic + tol:
        raise ValueError(f"L^2 = {2 * E * D:g} must lie in [2 E Imin, 2 E Imax] = [{2 * E * Ia:g}, {2 * E * Ic:g}]")
    D = min(max(D, Ia), Ic)
    if abs(D - Ib) <= 4 * np.finfo(float).eps * D:      # on the separatrix to rounding
        D = Ib
    w_sorted = np.zeros(3)
    if D > Ib:
        w_sorted[1] = np.sqrt(2 * E * (Ic - D) / (Ib * (Ic - Ib)))
        w_sorted[2] = np.sqrt(2 * E * (D - Ib) / (Ic * (Ic - Ib)))
    elif D < Ib:
        w_sorted[0] = np.sqrt(2 * E * (Ib - D) / (Ia * (Ib - Ia)))
        w_sorted[1] = np.sqrt(2 * E * (D - Ia) / (Ib * (Ib - Ia)))
    else:
        w_sorted[1] = np.sqrt(2 * E / Ib)
    w = np.empty(3)
    w[order] = w_sorted
    return w


__all__ += ["polhode_start"]
