"""Rotations: the report's ZXZ Euler angles, quaternions and angular velocity.

Convention (the one used in the whole package)
----------------------------------------------
``R = R3(psi) @ R1(theta) @ R3(phi)`` with the matrices of report eq. (2.6)::

    R3(a) = [[ cos a, sin a, 0],      R1(a) = [[1,      0,     0],
             [-sin a, cos a, 0],               [0,  cos a, sin a],
             [     0,     0, 1]]               [0, -sin a, cos a]]

The *rows* of ``R`` are the body axes ``e_a`` written in space components,
``e_a = R_ab e~_b``. Hence a vector with body components ``v`` has space
components ``R.T @ v``.

Angular velocity from R(t): differentiating ``e_a = R_ab e~_b`` and using
``de_a/dt = omega x e_a`` gives

* ``R_dot @ R.T = -hat(omega_body)`` (body components), and
* ``R.T @ R_dot = -hat(omega_space)`` (space components),

where ``hat(w) @ v = w x v``. Both are derived with sympy in the kinematics chapter.

Quaternions are scalar-first, ``q = (q0, q1, q2, q3)``, unit norm; ``q`` is the active
rotation taking body components to space components, so ``R = A(q).T`` with ``A(q)`` the
usual rotation matrix of ``q``; the kinematics is ``q_dot = q * (0, omega_body) / 2``.
All functions are re-exported by :mod:`mechanics.rigid_body`.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite_array

__all__ = [
    "euler_matrix",
    "euler_angles",
    "body_angular_velocity",
    "space_angular_velocity",
    "angular_velocity_from_matrix",
    "hat",
    "quaternion_to_matrix",
    "matrix_to_quaternion",
    "check_rotation_matrix",
    "symbolic_rotation",
    "symbolic_euler_matrix",
]


def _r3(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.stack([np.stack([c, s, z], -1), np.stack([-s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _r1(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, s], -1), np.stack([z, -s, c], -1)], -2)


def euler_matrix(phi, theta, psi) -> np.ndarray:
    """The report's ZXZ rotation ``R = R3(psi) R1(theta) R3(phi)`` (eqs. 2.6-2.7, corrected).

    Parameters
    ----------
    phi, theta, psi : float or array_like
        Euler angles in radians (precession, nutation, spin); arrays broadcast.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Rows are the body axes in space components.

    Raises
    ------
    ValueError
        If an angle is not finite (NaN or inf).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import euler_matrix
    >>> R = euler_matrix(0.3, 0.4, 0.5)
    >>> np.allclose(R @ R.T, np.eye(3)), round(float(np.linalg.det(R)), 12)
    (True, 1.0)
    >>> np.round(euler_matrix(np.pi / 2, 0.0, 0.0), 12)  # a quarter turn about z: e1 = (0, 1, 0)
    array([[ 0.,  1.,  0.],
           [-1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    phi, theta, psi = np.broadcast_arrays(*(np.asarray(finite_array(n, v), dtype=float)
                                            for n, v in (("phi", phi), ("theta", theta), ("psi", psi))))
    return _r3(psi) @ _r1(theta) @ _r3(phi)


def check_rotation_matrix(R, *, atol: float = 1e-8, name: str = "R") -> np.ndarray:
    """Return ``R`` as an array of shape (..., 3, 3) or raise ValueError unless it is a proper rotation.

    Checks ``|R R^T - 1| <= atol`` entrywise and ``det R > 0`` (so ``det R = 1`` to the same accuracy).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        The matrix (or stack of matrices) to check.
    atol : float
        Allowed entrywise deviation of ``R R^T`` from the identity.
    name : str
        The argument's name in the error message.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``R`` as a float array.

    Raises
    ------
    ValueError
        If ``R`` has the wrong shape, is not orthogonal, or has ``det R < 0`` (a reflection).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rotations import check_rotation_matrix
    >>> check_rotation_matrix(np.eye(3)).shape
    (3, 3)
    >>> check_rotation_matrix(np.diag([1.0, 1.0, -1.0]))
    Traceback (most recent call last):
        ...
    ValueError: R must have det = +1 (a proper rotation, not a reflection)
    """
    R = finite_array(name, R)
    if R.ndim < 2 or R.shape[-2:] != (3, 3):
        raise ValueError(f"{name} must have shape (..., 3, 3), got {R.shape}")
    err = np.max(np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)))
    if err > atol:
        raise ValueError(f"{name} must be orthogonal (R R^T = 1); max deviation {err:.3g} > atol = {atol:g}")
    if np.any(np.linalg.det(R) <= 0):
        raise ValueError(f"{name} must have det = +1 (a proper rotation, not a reflection)")
    return R


def euler_angles(R, *, atol: float = 1e-8, gimbal_tol: float = 1e-12):
    """Invert :func:`euler_matrix`: the ZXZ Euler angles of a rotation matrix.

    Branch chosen: ``theta`` in ``[0, pi]``, ``phi`` and ``psi`` in ``(-pi, pi]``, from
    ``cos(theta) = R33``, ``(R31, R32) = sin(theta) (sin phi, -cos phi)``,
    ``(R13, R23) = sin(theta) (sin psi, cos psi)``.

    Gimbal lock: when ``sin(theta) <= gimbal_tol`` (``theta`` = 0 or pi) only ``phi + psi``
    (at theta = 0) or ``phi - psi`` (at theta = pi) is defined. Then ``psi = 0`` is returned and
    ``phi = atan2(R12, R11)`` carries the whole angle; ``euler_matrix`` of the result still
    reproduces ``R``.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Proper rotation matrix (rows = body axes in space components).
    atol : float
        Orthogonality tolerance, see :func:`check_rotation_matrix`.
    gimbal_tol : float
        Threshold on ``sin(theta)`` below which the gimbal-lock branch is used.

    Returns
    -------
    phi, theta, psi : float or ndarray
        Angles in radians (arrays of shape ``R.shape[:-2]`` for stacked input).

    Raises
    ------
    ValueError
        If ``R`` is not orthogonal with det = +1.

    Examples
    --------
    >>> from mechanics import euler_angles, euler_matrix
    >>> [round(a, 12) for a in euler_angles(euler_matrix(0.3, 0.4, 0.5))]
    [0.3, 0.4, 0.5]
    >>> [round(a, 12) for a in euler_angles(euler_matrix(0.3, 0.0, 0.5))]  # gimbal lock: phi + psi only
    [0.8, 0.0, 0.0]
    """
    R = check_rotation_matrix(R, atol=atol)
    s = np.hypot(R[..., 2, 0], R[..., 2, 1])
    theta = np.arctan2(s, R[..., 2, 2])
    lock = s <= gimbal_tol
    phi = np.where(lock, np.arctan2(R[..., 0, 1], R[..., 0, 0]), np.arctan2(R[..., 2, 0], -R[..., 2, 1]))
    psi = np.where(lock, 0.0, np.arctan2(R[..., 0, 2], R[..., 1, 2]))
    # atan2 returns [-pi, pi]; map -pi to pi so the range is (-pi, pi]
    phi = np.where(phi <= -np.pi, np.pi, phi)
    psi = np.where(psi <= -np.pi, np.pi, psi)
    if R.ndim == 2:
        return float(phi), float(theta), float(psi)
    return phi, theta, psi


def body_angular_velocity(phi, theta, psi, phi_dot, theta_dot, psi_dot):
    """Body components of the angular velocity from Euler angles and rates (report eq. 2.11).

    ``omega = phi_dot e~3 + theta_dot e1' + psi_dot e3`` gives::

        omega1 = phi_dot sin(theta) sin(psi) + theta_dot cos(psi)
        omega2 = phi_dot sin(theta) cos(psi) - theta_dot sin(psi)
        omega3 = psi_dot + phi_dot cos(theta)

    Angles in rad, rates in rad/s; arrays broadcast. Returns ``(omega1, omega2, omega3)`` in rad/s.

    Parameters
    ----------
    phi, theta, psi : float or array_like
        ZXZ Euler angles in rad (precession, nutation, spin); arrays broadcast.
    phi_dot, theta_dot, psi_dot : float or array_like
        Their rates in rad/s.

    Returns
    -------
    omega1, omega2, omega3 : float or ndarray
        Body components of the angular velocity, rad/s.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import body_angular_velocity
    >>> # spin about the body axis e3 only: omega = (0, 0, psi_dot)
    >>> tuple(round(float(w), 12) for w in body_angular_velocity(0.2, 0.7, 0.1, 0.0, 0.0, 3.0))
    (0.0, 0.0, 3.0)
    >>> # precession at theta = pi/2, psi = 0: the space z axis is the body axis e2
    >>> tuple(round(float(w), 12) for w in body_angular_velocity(0.0, np.pi / 2, 0.0, 2.0, 0.0, 0.0))
    (0.0, 2.0, 0.0)
    """
    st = np.sin(theta)
    w1 = phi_dot * st * np.sin(psi) + theta_dot * np.cos(psi)
    w2 = phi_dot * st * np.cos(psi) - theta_dot * np.sin(psi)
    w3 = psi_dot + phi_dot * np.cos(theta)
    return w1, w2, w3


def space_angular_velocity(phi, theta, psi, phi_dot, theta_dot, psi_dot):
    """Space components of the angular velocity from Euler angles and rates.

    With ``e1' = (cos phi, sin phi, 0)`` and ``e3 = (sin theta sin phi, -sin theta cos phi, cos theta)``
    in space components::

        omega~1 = theta_dot cos(phi) + psi_dot sin(theta) sin(phi)
        omega~2 = theta_dot sin(phi) - psi_dot sin(theta) cos(phi)
        omega~3 = phi_dot + psi_dot cos(theta)

    ``psi`` does not enter (kept in the signature for symmetry with :func:`body_angular_velocity`).
    Returns ``(omega~1, omega~2, omega~3)`` in rad/s.

    Parameters
    ----------
    phi, theta, psi : float or array_like
        ZXZ Euler angles in rad (precession, nutation, spin); arrays broadcast.
    phi_dot, theta_dot, psi_dot : float or array_like
        Their rates in rad/s.

    Returns
    -------
    omega1, omega2, omega3 : float or ndarray
        Space components of the angular velocity, rad/s.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import body_angular_velocity, euler_matrix, space_angular_velocity
    >>> angles, rates = (0.3, 0.4, 0.5), (1.0, -2.0, 0.5)
    >>> w_space = np.array(space_angular_velocity(*angles, *rates))
    >>> w_body = np.array(body_angular_velocity(*angles, *rates))
    >>> np.allclose(euler_matrix(*angles).T @ w_body, w_space)  # body -> space components with R^T
    True
    """
    st = np.sin(theta)
    w1 = theta_dot * np.cos(phi) + psi_dot * st * np.sin(phi)
    w2 = theta_dot * np.sin(phi) - psi_dot * st * np.cos(phi)
    w3 = phi_dot + psi_dot * np.cos(theta)
    return w1, w2, w3


def hat(w) -> np.ndarray:
    """The antisymmetric matrix of ``w``: ``hat(w) @ v == cross(w, v)``; shape (..., 3) -> (..., 3, 3).

    Parameters
    ----------
    w : array_like, shape (..., 3)
        A vector (or a stack of them).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The antisymmetric matrix with ``hat(w) @ v == cross(w, v)``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rotations import hat
    >>> hat([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    >>> np.allclose(hat([1.0, 2.0, 3.0]) @ [4.0, 5.0, 6.0], np.cross([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]))
    True
    """
    w = np.asarray(w, dtype=float)
    z = np.zeros_like(w[..., 0])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def angular_velocity_from_matrix(R, R_dot, *, frame: str = "body") -> np.ndarray:
    """Angular velocity from a rotation matrix and its time derivative.

    ``frame="body"``: body components from ``hat(omega) = -R_dot R^T``;
    ``frame="space"``: space components from ``hat(omega) = -R^T R_dot``.
    Shapes (..., 3, 3) -> (..., 3).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (rows = body axes in space components).
    R_dot : array_like, shape (..., 3, 3)
        Their time derivatives, 1/s.
    frame : {'body', 'space'}
        The components wanted.

    Returns
    -------
    ndarray, shape (..., 3)
        The angular velocity in rad/s.

    Raises
    ------
    ValueError
        If ``frame`` is neither ``'body'`` nor ``'space'``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rotations import angular_velocity_from_matrix, euler_matrix
    >>> # R(t) = euler_matrix(phi(t), 0.4, 0.5) with phi_dot = 2 rad/s: precession about space z
    >>> h = 1e-6
    >>> R_dot = (euler_matrix(0.3 + 2 * h, 0.4, 0.5) - euler_matrix(0.3 - 2 * h, 0.4, 0.5)) / (2 * h)
    >>> np.round(angular_velocity_from_matrix(euler_matrix(0.3, 0.4, 0.5), R_dot, frame='space'), 6) + 0.0
    array([0., 0., 2.])
    """
    R = np.asarray(R, dtype=float)
    R_dot = np.asarray(R_dot, dtype=float)
    if frame == "body":
        W = -R_dot @ np.swapaxes(R, -1, -2)
    elif frame == "space":
        W = -np.swapaxes(R, -1, -2) @ R_dot
    else:
        raise ValueError(f"frame must be 'body' or 'space', got {frame!r}")
    return 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0],
                           W[..., 1, 0] - W[..., 0, 1]], -1)


def quaternion_to_matrix(q) -> np.ndarray:
    """Rotation matrix ``R`` (rows = body axes in space components) of unit quaternions.

    ``q`` has shape (..., 4), scalar first; it is normalised first. Returns shape (..., 3, 3).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions, scalar first; normalised before use.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Rotation matrices, rows = body axes in space components.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rotations import euler_matrix, quaternion_to_matrix
    >>> q = [np.cos(0.25), 0.0, 0.0, np.sin(0.25)]  # a turn of 0.5 rad about z
    >>> np.allclose(quaternion_to_matrix(q), euler_matrix(0.5, 0.0, 0.0))
    True
    """
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    A = np.stack([
        np.stack([1 - 2 * (q2**2 + q3**2), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)], -1),
        np.stack([2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1**2 + q3**2), 2 * (q2 * q3 - q0 * q1)], -1),
        np.stack([2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1**2 + q2**2)], -1),
    ], -2)
    return np.swapaxes(A, -1, -2)


def matrix_to_quaternion(R, *, atol: float = 1e-8) -> np.ndarray:
    """Unit quaternion (scalar first, ``q0 >= 0``) of a rotation matrix ``R`` (rows = body axes).

    Inverse of :func:`quaternion_to_matrix` (``q`` and ``-q`` give the same ``R``).
    Raises ValueError if ``R`` is not a proper rotation.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Proper rotation matrices (rows = body axes in space components).
    atol : float
        Orthogonality tolerance, see :func:`check_rotation_matrix`.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions, scalar first, with ``q0 >= 0``.

    Raises
    ------
    ValueError
        If ``R`` is not a proper rotation.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rotations import euler_matrix, matrix_to_quaternion
    >>> np.round(matrix_to_quaternion(euler_matrix(0.5, 0.0, 0.0)), 6)
    array([0.968912, 0.      , 0.      , 0.247404])
    >>> round(float(np.cos(0.25)), 6), round(float(np.sin(0.25)), 6)
    (0.968912, 0.247404)
    """
    from scipy.spatial.transform import Rotation

    R = check_rotation_matrix(R, atol=atol)
    A = np.swapaxes(R, -1, -2)
    xyzw = Rotation.from_matrix(A.reshape(-1, 3, 3)).as_quat()
    q = np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1)
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    return q.reshape(R.shape[:-2] + (4,))


def symbolic_rotation(axis: int, angle):
    """The report's elementary rotation of equation (2.6) as a sympy Matrix.

    ``axis=3`` gives ``R3(angle)``, ``axis=1`` gives ``R1(angle)`` (and ``axis=2`` the analogous
    ``R2``): the rows are the rotated axes in components of the old ones.

    Parameters
    ----------
    axis : {1, 2, 3}
        The axis of the elementary rotation.
    angle : sympy expression or float
        The angle in rad.

    Returns
    -------
    sympy.Matrix, shape (3, 3)
        The elementary rotation; rows are the rotated axes in components of the old ones.

    Raises
    ------
    ValueError
        If ``axis`` is not 1, 2 or 3.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.rotations import symbolic_rotation
    >>> a = sp.Symbol('a')
    >>> symbolic_rotation(3, a)
    Matrix([
    [ cos(a), sin(a), 0],
    [-sin(a), cos(a), 0],
    [      0,      0, 1]])
    """
    import sympy as sp

    c, s = sp.cos(angle), sp.sin(angle)
    if axis == 3:
        return sp.Matrix([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    if axis == 1:
        return sp.Matrix([[1, 0, 0], [0, c, s], [0, -s, c]])
    if axis == 2:
        return sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    raise ValueError(f"axis must be 1, 2 or 3, got {axis!r}")


def symbolic_euler_matrix(phi, theta, psi):
    """``R3(psi) R1(theta) R3(phi)`` as a sympy Matrix (the symbolic twin of :func:`euler_matrix`).

    Parameters
    ----------
    phi, theta, psi : sympy expression or float
        ZXZ Euler angles in rad.

    Returns
    -------
    sympy.Matrix, shape (3, 3)
        ``R3(psi) R1(theta) R3(phi)``, rows = body axes in space components.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> from mechanics.rotations import euler_matrix, symbolic_euler_matrix
    >>> phi, theta, psi = sp.symbols('phi theta psi')
    >>> symbolic_euler_matrix(phi, theta, psi)[2, 2]
    cos(theta)
    >>> R = symbolic_euler_matrix(0.3, 0.4, 0.5)
    >>> np.allclose(np.array(R, dtype=float), euler_matrix(0.3, 0.4, 0.5))
    True
    """
    return symbolic_rotation(3, psi) * symbolic_rotation(1, theta) * symbolic_rotation(3, phi)
