"""Inertia tensors: point clouds, principal axes and a catalogue of uniform bodies.

The inertia tensor of point masses ``m_i`` at positions ``r_i`` about the
coordinate origin is (report eq. 2.2, with the integral replaced by a sum)

.. math:: I = \\sum_i m_i \\left(|r_i|^2 \\mathbb{1} - r_i r_i^T\\right).

The catalogue functions return the principal moments ``(I1, I2, I3)`` in kg m^2
about the centre of mass, with ``e3`` the symmetry axis of the body. All of them
are re-exported by :mod:`mechanics.rigid_body`.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite_array, nonnegative, positive

__all__ = [
    "inertia_tensor",
    "principal_axes",
    "check_principal_moments",
    "disc_inertia",
    "thin_hoop_inertia",
    "solid_torus_inertia",
    "cuboid_inertia",
]


def check_principal_moments(I1, I2, I3, *, rtol: float = 1e-12) -> tuple[float, float, float]:
    """Validate three principal moments of inertia and return them as floats.

    Physical principal moments are positive and obey the triangle inequalities
    ``I1 + I2 >= I3`` (and permutations), because e.g.
    ``I1 + I2 - I3 = 2 * sum(m z^2) >= 0``; equality holds for a planar body.

    Parameters
    ----------
    I1, I2, I3 : float
        Principal moments in kg m^2 (any order).
    rtol : float
        Relative slack allowed in the triangle inequalities (rounding).

    Returns
    -------
    (I1, I2, I3) : tuple of float
        The moments as floats, in the order given.

    Raises
    ------
    ValueError
        If a moment is not positive, or a triangle inequality is violated.

    Examples
    --------
    >>> from mechanics.rigid_body import check_principal_moments
    >>> check_principal_moments(1, 2, 3)
    (1.0, 2.0, 3.0)
    >>> check_principal_moments(1.0, 1.0, 3.0)
    Traceback (most recent call last):
        ...
    ValueError: moments violate the triangle inequality I1 + I2 >= I3: 1 + 1 < 3 (no rigid body has such moments)
    """
    I1 = positive("I1", I1)
    I2 = positive("I2", I2)
    I3 = positive("I3", I3)
    slack = rtol * (I1 + I2 + I3)
    for (a, b, c), (na, nb, nc) in zip(((I1, I2, I3), (I2, I3, I1), (I3, I1, I2)),
                                        (("I1", "I2", "I3"), ("I2", "I3", "I1"), ("I3", "I1", "I2"))):
        if a + b < c - slack:
            raise ValueError(f"moments violate the triangle inequality {na} + {nb} >= {nc}: "
                             f"{a:g} + {b:g} < {c:g} (no rigid body has such moments)")
    return I1, I2, I3


def inertia_tensor(points, masses) -> np.ndarray:
    """Inertia tensor of point masses about the coordinate origin (report eq. 2.2).

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Positions in metres (components in the frame in which the tensor is wanted).
    masses : array_like, shape (N,) or scalar
        Masses in kg (non-negative); a scalar gives every point that mass.

    Returns
    -------
    ndarray, shape (3, 3)
        ``I_ab = sum_i m_i (|r_i|^2 delta_ab - r_ia r_ib)`` in kg m^2.

    Raises
    ------
    ValueError
        For a wrong shape, non-finite entries or a negative mass.

    Examples
    --------
    >>> from mechanics.rigid_body import inertia_tensor
    >>> # two 1 kg masses at x = +-1 m: no moment about the x axis, 2 kg m^2 about y and z
    >>> inertia_tensor([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], 1.0)
    array([[0., 0., 0.],
           [0., 2., 0.],
           [0., 0., 2.]])
    """
    r = finite_array("points", points, shape=(None, 3))
    m = finite_array("masses", masses)
    if m.ndim == 0:
        m = np.full(r.shape[0], float(m))
    if m.shape != (r.shape[0],):
        raise ValueError(f"masses must have shape ({r.shape[0]},) to match points, got {m.shape}")
    if np.any(m < 0):
        raise ValueError("masses must be non-negative (>= 0)")
    r2 = np.einsum("i,ij,ij->", m, r, r)
    return r2 * np.eye(3) - np.einsum("i,ij,ik->jk", m, r, r)


def principal_axes(I, *, atol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Principal moments and principal axes of a symmetric inertia tensor.

    Parameters
    ----------
    I : array_like, shape (3, 3)
        Symmetric tensor (kg m^2).
    atol : float
        Allowed asymmetry ``max|I - I^T|`` relative to ``max|I|``.

    Returns
    -------
    moments : ndarray, shape (3,)
        Eigenvalues in ascending order.
    axes : ndarray, shape (3, 3)
        Orthonormal eigenvectors as *columns* (``I @ axes[:, k] = moments[k] * axes[:, k]``),
        oriented so that ``det(axes) = +1`` (a right-handed frame).

    Raises
    ------
    ValueError
        If ``I`` is not a finite symmetric 3 x 3 matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.rigid_body import principal_axes
    >>> moments, axes = principal_axes(np.diag([3.0, 1.0, 2.0]))
    >>> moments
    array([1., 2., 3.])
    >>> np.round(np.abs(axes), 12)
    array([[0., 0., 1.],
           [1., 0., 0.],
           [0., 1., 0.]])
    """
    I = finite_array("I", I, shape=(3, 3))
    scale = max(np.max(np.abs(I)), np.finfo(float).tiny)
    if np.max(np.abs(I - I.T)) > atol * scale:
        raise ValueError("I must be symmetric")
    moments, axes = np.linalg.eigh(0.5 * (I + I.T))
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def disc_inertia(m, r) -> tuple[float, float, float]:
    """Uniform thin disc of mass ``m`` (kg) and radius ``r`` (m); e3 is the disc's axis.

    Returns ``(m r^2/4, m r^2/4, m r^2/2)`` in kg m^2.

    Parameters
    ----------
    m : float
        Mass in kg, > 0.
    r : float
        Radius in m, > 0.

    Returns
    -------
    (I1, I2, I3) : tuple of float
        ``(m r^2/4, m r^2/4, m r^2/2)`` in kg m^2 about the centre.

    Raises
    ------
    ValueError
        If ``m`` or ``r`` is not a positive finite number.

    Examples
    --------
    >>> from mechanics.rigid_body import disc_inertia
    >>> disc_inertia(2.0, 0.5)
    (0.125, 0.125, 0.25)
    """
    m = positive("m", m)
    r = positive("r", r)
    return m * r**2 / 4, m * r**2 / 4, m * r**2 / 2


def thin_hoop_inertia(m, R) -> tuple[float, float, float]:
    """Thin circular hoop (a ring of negligible cross-section), mass ``m`` (kg), radius ``R`` (m).

    e3 is the axis through the centre perpendicular to the hoop's plane.
    Returns ``(m R^2/2, m R^2/2, m R^2)`` in kg m^2.

    Parameters
    ----------
    m : float
        Mass in kg, > 0.
    R : float
        Radius in m, > 0.

    Returns
    -------
    (I1, I2, I3) : tuple of float
        ``(m R^2/2, m R^2/2, m R^2)`` in kg m^2 about the centre.

    Raises
    ------
    ValueError
        If ``m`` or ``R`` is not a positive finite number.

    Examples
    --------
    >>> from mechanics.rigid_body import thin_hoop_inertia
    >>> thin_hoop_inertia(1.0, 2.0)
    (2.0, 2.0, 4.0)
    """
    m = positive("m", m)
    R = positive("R", R)
    return m * R**2 / 2, m * R**2 / 2, m * R**2


def solid_torus_inertia(m, R, r) -> tuple[float, float, float]:
    """Uniform solid torus (the report's hula hoop), mass ``m`` (kg).

    Parameters
    ----------
    m : float
        Mass in kg.
    R : float
        Major radius (centre of the tube to the symmetry axis e3), in m.
    r : float
        Minor radius (radius of the tube), in m, ``0 <= r <= R``; ``r = 0`` is the thin hoop.

    Returns
    -------
    (I1, I2, I3) : tuple of float
        ``I1 = I2 = m (4 R^2 + 5 r^2) / 8`` and ``I3 = m (4 R^2 + 3 r^2) / 4`` in kg m^2.

    Raises
    ------
    ValueError
        If ``m`` or ``R`` is not positive, ``r`` is negative, or ``r > R``.

    Examples
    --------
    >>> from mechanics.rigid_body import solid_torus_inertia, thin_hoop_inertia
    >>> solid_torus_inertia(1.0, 1.0, 0.0) == thin_hoop_inertia(1.0, 1.0)
    True
    >>> solid_torus_inertia(1.0, 1.0, 0.1)
    (0.50625, 0.50625, 1.0075)
    """
    m = positive("m", m)
    R = positive("R", R)
    r = nonnegative("r", r)
    if r > R:
        raise ValueError(f"r (minor radius) must not exceed R (major radius): r = {r:g} > R = {R:g}")
    I1 = m * (4 * R**2 + 5 * r**2) / 8
    return I1, I1, m * (4 * R**2 + 3 * r**2) / 4


def cuboid_inertia(m, a, b, c) -> tuple[float, float, float]:
    """Uniform rectangular box of mass ``m`` (kg), sides ``a``, ``b``, ``c`` (m).

    The side ``a`` lies along e1, ``b`` along e2 and ``c`` along e3 (axes through the
    centre, parallel to the edges). One side may be zero (a flat plate).

    Parameters
    ----------
    m : float
        Mass in kg, > 0.
    a, b, c : float
        Side lengths in m along e1, e2, e3, >= 0.

    Returns
    -------
    (I1, I2, I3) : tuple of float
        ``(m (b^2 + c^2)/12, m (a^2 + c^2)/12, m (a^2 + b^2)/12)`` in kg m^2.

    Raises
    ------
    ValueError
        If ``m`` is not positive or a side is negative or not finite.

    Examples
    --------
    >>> from mechanics.rigid_body import cuboid_inertia
    >>> [round(x, 6) for x in cuboid_inertia(12.0, 1.0, 2.0, 3.0)]
    [13.0, 10.0, 5.0]
    """
    m = positive("m", m)
    a = nonnegative("a", a)
    b = nonnegative("b", b)
    c = nonnegative("c", c)
    if (a == 0) + (b == 0) + (c == 0) > 1:
        raise ValueError("at most one of the sides a, b, c may be zero")
    return m * (b**2 + c**2) / 12, m * (a**2 + c**2) / 12, m * (a**2 + b**2) / 12
