"""Literal Python transcriptions of the report's MATLAB listings (appendix A), bugs included.

These functions exist so that the book can show what the report's code *does*, next to what the
equations say: each returns the right-hand side ``f(t, u)`` of the listing's ODE system, in the
listing's own state order (not the library's ``y = (q..., qdot...)``), with the listing's constants
as defaults. Integrate them with :func:`mechanics.simulate`; ``MATLAB_ODE45_DEFAULTS`` holds the
options that emulate MATLAB's ``ode45`` at its default tolerances (scipy's ``RK45`` is the same
Dormand-Prince 5(4) pair; the step-size control differs in detail, so such runs agree with MATLAB
only qualitatively).

* :func:`listing_a1_rhs`, listing A.1 (spherical pendulum), state ``u = (theta, theta', phi, phi')``;
  it integrates ``phi'' = C / sin^2 theta`` (the equations say ``phi' = C / sin^2 theta``) with a
  fixed ``C``.
* :func:`listing_a2_rhs`, listing A.2 (double pendulum), state ``y = (theta1, theta1', theta2, theta2')``;
  the equations are right, the default ``l2 = 2`` is the listing's.
* :func:`listing_a3_rhs`, listing A.3 (heavy symmetric top), state ``x = (-I1 theta', theta, phi)``;
  the reduced equations with the conserved momenta ``p_phi``, ``p_psi``.

Angles in rad, rates in rad/s, lengths in m, masses in kg, ``g`` in m/s^2.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite, nonnegative, positive

__all__ = ["MATLAB_ODE45_DEFAULTS", "listing_a1_rhs", "listing_a2_rhs", "listing_a3_rhs"]

#: ``simulate`` options emulating MATLAB's ``ode45`` defaults (``RelTol = 1e-3``, ``AbsTol = 1e-6``).
MATLAB_ODE45_DEFAULTS = {"method": "RK45", "rtol": 1e-3, "atol": 1e-6}


def listing_a1_rhs(C=1.0, g=9.8, l=1.0):
    """Right-hand side of listing A.1's ``S_pend``, transcribed literally.

    Parameters
    ----------
    C : float, default 1.0
        The listing's constant ``C`` (1/s), hard-coded to 1; ``K = C**2``. The equations need
        ``C = phi_dot0 * sin(theta0)**2``.
    g : float, default 9.8
        Gravitational acceleration (m/s^2), ``g >= 0``.
    l : float, default 1.0
        Rod length (m), ``l > 0``.

    Returns
    -------
    callable
        ``S_pend(t, u) -> du/dt`` with ``u = (theta, theta', phi, phi')``:
        ``(theta', K cos(theta)/sin(theta)**3 - g sin(theta)/l, phi', C/sin(theta)**2)``. The last
        component is the listing's bug: it makes ``C / sin^2 theta`` the *acceleration* of ``phi``.

    Raises
    ------
    ValueError
        If ``g`` is negative or ``l`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.listings import listing_a1_rhs
    >>> S_pend = listing_a1_rhs()
    >>> np.round(S_pend(0.0, [np.pi / 2, 0.0, 0.0, 0.0]), 6)  # at theta = pi/2: theta'' = -g/l, phi'' = C
    array([ 0. , -9.8,  0. ,  1. ])
    """
    g = nonnegative("g", g)
    l = positive("l", l)
    C = finite("C", C)
    K = C**2

    def S_pend(t, u):
        a = K * np.cos(u[0]) / np.sin(u[0]) ** 3
        b = -g * np.sin(u[0]) / l
        d = C / np.sin(u[0]) ** 2
        return np.array([u[1], a + b, u[3], d])          # uprime(4) = d

    return S_pend


def listing_a2_rhs(l1=1.0, l2=2.0, m1=1.0, m2=1.0, g=9.8):
    """Right-hand side of listing A.2's ``pend``, transcribed literally.

    Parameters
    ----------
    l1, l2 : float
        Rod lengths (m), positive; the listing sets ``l1 = 1``, ``l2 = 2`` (the text says 1).
    m1, m2 : float
        Masses (kg), positive.
    g : float, default 9.8
        Gravitational acceleration (m/s^2), ``g >= 0``.

    Returns
    -------
    callable
        ``pend(t, y) -> dy/dt`` with ``y = (theta1, theta1', theta2, theta2')`` (the listing's order),
        the equations (3.4)-(3.5) written as ``P a1 + Q a2 = R``, ``T a1 + S a2 = U`` and solved by
        Cramer's rule.

    Raises
    ------
    ValueError
        If a length or mass is not positive or ``g`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import DoublePendulum
    >>> from mechanics.listings import listing_a2_rhs
    >>> pend = listing_a2_rhs(l1=1.0, l2=1.0, g=9.81)
    >>> state = [0.3, 0.1, -0.2, 0.4]  # the listing's order (theta1, theta1', theta2, theta2')
    >>> ours = DoublePendulum().rhs(0.0, np.array([0.3, -0.2, 0.1, 0.4]))  # the book's (theta1, theta2, omega1, omega2)
    >>> bool(np.allclose(pend(0.0, state)[[1, 3]], ours[2:]))  # the same accelerations
    True
    """
    l1, l2, m1, m2 = (positive(n, v) for n, v in (("l1", l1), ("l2", l2), ("m1", m1), ("m2", m2)))
    g = nonnegative("g", g)

    def pend(t, y):
        P = (m1 + m2) * l1
        Q = m2 * l2 * np.cos(y[0] - y[2])
        T = m2 * l1 * np.cos(y[0] - y[2])
        S = m2 * l2
        R = -m2 * l2 * y[3] * y[3] * np.sin(y[0] - y[2]) - g * (m1 + m2) * np.sin(y[0])
        U = m2 * l1 * y[1] * y[1] * np.sin(y[0] - y[2]) - m2 * g * np.sin(y[2])
        return np.array([y[1], (R * S - Q * U) / (P * S - Q * T), y[3], (P * U - R * T) / (P * S - Q * T)])

    return pend


def listing_a3_rhs(p_phi, p_psi, I1, mgl):
    """Right-hand side of listing A.3's ``xdot``, transcribed literally.

    Parameters
    ----------
    p_phi, p_psi : float
        The conserved momenta conjugate to ``phi`` and ``psi`` (kg m^2/s), eqs. (3.25)-(3.26).
    I1 : float
        Moment of inertia about a transverse axis through the pivot (kg m^2), ``I1 > 0``
        (the listing's ``IO``).
    mgl : float
        ``M g l`` (J), ``>= 0``.

    Returns
    -------
    callable
        ``xdot(t, x) -> dx/dt`` with ``x = (x1, theta, phi)``, ``x1 = -I1 theta' = -p_theta``:
        ``dx1/dt = dV_eff/dtheta``, ``dtheta/dt = -x1/I1``,
        ``dphi/dt = (p_phi - p_psi cos theta)/(I1 sin^2 theta)``.

    Raises
    ------
    ValueError
        If ``I1`` is not positive or ``mgl`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.listings import listing_a3_rhs
    >>> xdot = listing_a3_rhs(p_phi=0.02, p_psi=0.04, I1=0.01, mgl=0.1)
    >>> # theta' = 0 and, at cos(theta) = p_phi / p_psi, dphi/dt = (p_phi - p_psi cos theta) / (I1 sin^2 theta) = 0
    >>> np.round(xdot(0.0, [0.0, np.pi / 3, 0.0]), 6) + 0.0
    array([-0.086603,  0.      ,  0.      ])
    """
    I1 = positive("I1", I1)
    mgl = nonnegative("mgl", mgl)
    p_phi, p_psi = finite("p_phi", p_phi), finite("p_psi", p_psi)

    def xdot(t, x):
        c, s = np.cos(x[1]), np.sin(x[1])
        return np.array([(p_phi * c - p_psi) * (p_psi * c - p_phi) / (I1 * s**3) - mgl * s,
                         -x[0] / I1,
                         (p_phi - p_psi * c) / (I1 * s**2)])

    return xdot
