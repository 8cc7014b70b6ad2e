"""Poinsot's construction of free rigid-body motion.

For a torque-free rigid body the angular momentum ``L`` is fixed in space and the kinetic
energy ``T = omega . L / 2`` is constant. The *energy ellipsoid* ``omega . I omega = 2 T`` (fixed in
the body, in angular-velocity space, centred on the fixed point) always touches the plane

    omega_space . n = 2 T / |L|,     n = L / |L|,

the *invariable plane*, fixed in space, at the point ``omega``: the ellipsoid's normal there is
``grad(omega . I omega) / 2 = I omega = L``, along ``n``, and the point ``omega`` of the body is
momentarily at rest (its velocity is ``omega x omega = 0``), so the ellipsoid rolls on the plane
without slipping. The contact point traces the *polhode* on the ellipsoid (body frame) and the
*herpolhode* on the plane (space frame).

The functions take a :class:`~mechanics.rigid_body.FreeRigidBody` and a trajectory of it
(``Trajectory`` from :meth:`FreeRigidBody.simulate`, state ``y = (omega1, omega2, omega3, q0, q1, q2, q3)``,
body components of omega in rad/s and the orientation quaternion).
"""

from __future__ import annotations

import numpy as np

from ._validation import finite_array, positive
from .integrate import Trajectory
from .rigid_body import FreeRigidBody

__all__ = ["invariable_plane_normal", "invariable_plane_distance", "contact_point", "herpolhode",
           "symmetric_top_cone_angles"]


def _body(body):
    if not isinstance(body, FreeRigidBody):
        raise ValueError(f"body must be a FreeRigidBody, got {body!r}")
    return body


def _traj(traj):
    if not isinstance(traj, Trajectory) or traj.y.shape[0] != 7:
        raise ValueError("traj must be a Trajectory of FreeRigidBody.simulate (7 state rows: omega and quaternion)")
    return traj


def invariable_plane_normal(body, traj) -> np.ndarray:
    """Unit normal ``n = L / |L|`` of the invariable plane (space components), from the first sample.

    Parameters
    ----------
    body : FreeRigidBody
        The body.
    traj : Trajectory
        A trajectory of ``body.simulate`` (7 state rows: body angular velocity, quaternion).

    Returns
    -------
    ndarray, shape (3,)
        The unit vector ``L / |L|`` in space components (from the first sample; ``L`` is conserved).

    Raises
    ------
    ValueError
        If ``body`` is not a :class:`~mechanics.FreeRigidBody` or ``traj`` not one of its trajectories, or the body does not rotate (``L = 0``).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import FreeRigidBody, invariable_plane_normal
    >>> body = FreeRigidBody(1.0, 2.0, 3.0)
    >>> traj = body.simulate([0.1, 2.0, 0.1], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 51))
    >>> n = invariable_plane_normal(body, traj)
    >>> round(float(np.linalg.norm(n)), 12)
    1.0
    >>> L_end = body.angular_momentum_space(traj.y[:, -1])
    >>> bool(np.allclose(L_end / np.linalg.norm(L_end), n, atol=1e-8))  # L is fixed in space
    True
    """
    body, traj = _body(body), _traj(traj)
    L = body.angular_momentum_space(traj.y[:, 0])
    norm = np.linalg.norm(L)
    if norm == 0:
        raise ValueError("the body does not rotate (L = 0): no invariable plane")
    return L / norm


def invariable_plane_distance(body, traj) -> np.ndarray:
    """Distance ``2 T / |L|`` of the invariable plane from the fixed point at every sample, in rad/s.

    Constant along an exact motion (both ``T`` and ``|L|`` are conserved); its spread along a
    simulated one measures the integration error.

    Parameters
    ----------
    body : FreeRigidBody
        The body.
    traj : Trajectory
        A trajectory of ``body.simulate`` (7 state rows: body angular velocity, quaternion).

    Returns
    -------
    ndarray, shape (N,)
        ``2 T / |L|`` at each sample, rad/s.

    Raises
    ------
    ValueError
        If ``body`` is not a :class:`~mechanics.FreeRigidBody` or ``traj`` not one of its trajectories.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import FreeRigidBody, invariable_plane_distance
    >>> body = FreeRigidBody(1.0, 2.0, 3.0)
    >>> traj = body.simulate([0.1, 2.0, 0.1], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 51))
    >>> d = invariable_plane_distance(body, traj)
    >>> w = np.array([0.1, 2.0, 0.1]); I = np.array([1.0, 2.0, 3.0])
    >>> round(float(d[0]), 6), round(float(np.sum(I * w**2) / np.linalg.norm(I * w)), 6)
    (2.003748, 2.003748)
    >>> bool(np.ptp(d) < 1e-8 * d[0])  # constant along the motion
    True
    """
    body, traj = _body(body), _traj(traj)
    T = body.energy(traj)
    L = np.linalg.norm(body.angular_momentum_body(traj), axis=0)
    return 2 * T / L


def contact_point(body, traj) -> np.ndarray:
    """The point where the energy ellipsoid touches the invariable plane: ``omega`` in space components.

    Shape ``(3, N)``, rad/s. It lies on the plane (``omega_space . n = 2 T / |L|``) and, in body
    components, on the energy ellipsoid ``omega . I omega = 2 T``.

    Parameters
    ----------
    body : FreeRigidBody
        The body.
    traj : Trajectory
        A trajectory of ``body.simulate`` (7 state rows: body angular velocity, quaternion).

    Returns
    -------
    ndarray, shape (3, N)
        The angular velocity in space components, rad/s, at each sample.

    Raises
    ------
    ValueError
        If ``body`` is not a :class:`~mechanics.FreeRigidBody` or ``traj`` not one of its trajectories.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import FreeRigidBody, contact_point, invariable_plane_distance, invariable_plane_normal
    >>> body = FreeRigidBody(1.0, 2.0, 3.0)
    >>> traj = body.simulate([0.1, 2.0, 0.1], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 51))
    >>> w = contact_point(body, traj)
    >>> n = invariable_plane_normal(body, traj)
    >>> bool(np.allclose(n @ w, invariable_plane_distance(body, traj), rtol=1e-8))  # on the plane
    True
    """
    body, traj = _body(body), _traj(traj)
    return body.angular_velocity_space(traj)


def herpolhode(body, traj) -> np.ndarray:
    """The herpolhode: the contact point in coordinates of the invariable plane.

    Parameters
    ----------
    body : FreeRigidBody
        The body.
    traj : Trajectory
        A trajectory of ``body.simulate`` (7 state rows: body angular velocity, quaternion).

    Returns
    -------
    ndarray, shape (2, N)
        ``(u, v)`` of the contact point in an orthonormal basis ``(e_u, e_v)`` of the plane (rad/s),
        centred on the foot of the perpendicular from the fixed point (the point ``(2 T / |L|) n``);
        ``e_u`` is the direction of the first contact point's offset from that foot (or any direction
        perpendicular to ``n`` if it has none).

    Raises
    ------
    ValueError
        If ``body`` is not a :class:`~mechanics.FreeRigidBody` or ``traj`` not one of its trajectories, or the body does not rotate.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import FreeRigidBody, herpolhode
    >>> body = FreeRigidBody(1.0, 2.0, 3.0)
    >>> traj = body.simulate([0.1, 2.0, 0.1], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 51))
    >>> uv = herpolhode(body, traj)
    >>> uv.shape
    (2, 51)
    >>> round(float(uv[1, 0]), 12)  # the first point lies on the e_u axis
    0.0
    """
    n = invariable_plane_normal(body, traj)
    w = contact_point(body, traj)
    off = w - np.outer(n, n @ w)
    first = off[:, 0]
    if np.linalg.norm(first) > 1e-14 * np.linalg.norm(w[:, 0]):
        e_u = first / np.linalg.norm(first)
    else:
        helper = np.eye(3)[np.argmin(np.abs(n))]
        e_u = np.cross(n, helper)
        e_u /= np.linalg.norm(e_u)
    e_v = np.cross(n, e_u)
    return np.vstack([e_u @ off, e_v @ off])


def symmetric_top_cone_angles(I1, I3, omega_perp, omega3):
    """Half-angles of the body and space cones of a free symmetric top (``I1 = I2``), in rad.

    The angular velocity ``omega`` keeps the angle ``alpha`` with the symmetry axis,
    ``tan(alpha) = omega_perp / omega3`` (the body cone, fixed in the body, around the axis); the
    angular momentum keeps the angle ``theta`` with the axis, ``tan(theta) = I1 omega_perp / (I3 omega3)``.
    The space cone, fixed in space around ``L``, has the half-angle ``|theta - alpha|``; the body cone
    rolls on it without slipping (outside it for a prolate top, ``I3 < I1``; around it, the space cone
    inside, for an oblate one, ``I3 > I1``).

    Parameters
    ----------
    I1, I3 : float
        Transverse and axial principal moments, kg m^2 (> 0).
    omega_perp : float
        Magnitude of the transverse part of omega, rad/s (>= 0).
    omega3 : float
        Axial component, rad/s (> 0).

    Returns
    -------
    (alpha, theta, space) : tuple of float
        Body-cone half-angle, angle between L and the axis, and space-cone half-angle.

    Raises
    ------
    ValueError
        If ``I1``, ``I3`` or ``omega3`` is not positive, or ``omega_perp`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import symmetric_top_cone_angles
    >>> # a flat disc (I3 = 2 I1): L leans half as far from the axis as omega does
    >>> alpha, theta, space = symmetric_top_cone_angles(1.0, 2.0, 1.0, 1.0)
    >>> [round(float(np.degrees(a)), 4) for a in (alpha, theta, space)]
    [45.0, 26.5651, 18.4349]
    """
    I1, I3 = positive("I1", I1), positive("I3", I3)
    w_perp = float(finite_array("omega_perp", omega_perp, shape=()))
    if w_perp < 0:
        raise ValueError(f"omega_perp must be non-negative, got {omega_perp!r}")
    w3 = positive("omega3", omega3)
    alpha = float(np.arctan2(w_perp, w3))
    theta = float(np.arctan2(I1 * w_perp, I3 * w3))
    return alpha, theta, abs(theta - alpha)
