"""Small oscillations measured and predicted: helpers of the chapter on normal modes.

* :func:`oscillation_frequency`: the angular frequency of a nearly periodic time series, from
  its upward crossings of its mean (to compare a simulation with a linear prediction).
* :func:`bob_energies`: the energy ``m v^2/2 + m g y`` of each bob of a
  :class:`~mechanics.DoublePendulum`, to follow the energy exchange between the arms.
* The heavy symmetric top near steady precession: :func:`steady_precession_rates` (the slow and
  the fast precession rate at a given tilt and spin), :func:`reduced_top_lagrangian` (Routh's
  reduction: the cyclic ``phi`` and ``psi`` eliminated at fixed momenta, leaving
  ``L = I1 theta'^2/2 - V_eff(theta)``, whose normal mode about the tilt of steady precession is
  the nutation) and :func:`nutation_frequency` (the closed form of that mode).

SI units, angles in radians; the top's angles are the book's ZXZ Euler angles with ``theta``
measured from the upward vertical.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from ._validation import finite, finite_array, in_range, positive
from .lagrangian import LagrangianSystem

__all__ = ["oscillation_frequency", "bob_energies", "steady_precession_rates", "reduced_top_lagrangian",
           "nutation_frequency"]


def oscillation_frequency(t, x) -> float:
    """Angular frequency (rad/s) of a nearly periodic signal ``x(t)``.

    The signal minus its mean is crossed upwards at times found by linear interpolation between
    samples; the frequency is ``2 pi (k - 1) / (t_k - t_1)`` over the ``k`` crossings. Sample
    densely (tens of samples per period) and over several periods.

    Raises
    ------
    ValueError
        If ``t`` and ``x`` differ in shape, or ``x`` crosses its mean upwards fewer than twice.
    """
    t = finite_array("t", t, ndim=1)
    x = finite_array("x", x, ndim=1)
    if t.shape != x.shape:
        raise ValueError(f"t and x must have the same shape, got {t.shape} and {x.shape}")
    s = x - x.mean()
    i = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    if i.size < 2:
        raise ValueError(f"x must cross its mean upwards at least twice to define a period, got {i.size}")
    tc = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
    return float(2 * np.pi * (tc.size - 1) / (tc[-1] - tc[0]))


def bob_energies(pendulum, y) -> np.ndarray:
    """Energies ``m_a |v_a|^2/2 + m_a g (y_a + l_1 + ...)`` of the two bobs of a double pendulum, in J.

    ``pendulum`` is a :class:`~mechanics.DoublePendulum`, ``y = (theta1, theta2, omega1, omega2)``
    of shape ``(4,)`` or ``(4, N)``. Heights are counted from each bob's rest position, so both
    energies are zero at rest; their sum is the pendulum's energy relative to rest (the rods'
    forces move energy between the bobs).

    Returns
    -------
    ndarray, shape (2,) or (2, N)
    """
    y = np.asarray(y, dtype=float)
    if y.shape[0] != 4:
        raise ValueError(f"y must have shape (4,) or (4, N) = (theta1, theta2, omega1, omega2), got {y.shape}")
    th1, th2, w1, w2 = y
    l1, l2, m1, m2, g = pendulum.l1, pendulum.l2, pendulum.m1, pendulum.m2, pendulum.g
    v1 = (l1 * w1) ** 2
    v2 = v1 + (l2 * w2) ** 2 + 2 * l1 * l2 * w1 * w2 * np.cos(th1 - th2)
    h1 = l1 * (1 - np.cos(th1))
    h2 = h1 + l2 * (1 - np.cos(th2))
    return np.array([0.5 * m1 * v1 + m1 * g * h1, 0.5 * m2 * v2 + m2 * g * h2])


def steady_precession_rates(top, theta0: float, omega3: float) -> tuple:
    """The slow and the fast rate ``phi'`` (rad/s) of steady precession of a heavy top.

    Roots of ``I1 cos(theta0) phi'^2 - I3 omega3 phi' + M g l = 0`` (the ``theta`` equation with
    ``theta'' = theta' = 0``), for a :class:`~mechanics.HeavySymmetricTop` tilted by ``theta0``
    from the upward vertical (``0 < theta0 < pi/2``) and spinning with ``omega3`` (rad/s) about
    its figure axis. Returns ``(slow, fast)``.

    Raises
    ------
    ValueError
        If ``theta0`` is outside ``(0, pi/2)`` or the spin is too slow for steady precession
        (``I3^2 omega3^2 < 4 I1 M g l cos(theta0)``; the message gives the least spin).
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
    conserved momenta ``p_phi``, ``p_psi`` as parameters (symbols ``I_1, M, g, l, p_phi, p_psi``).
    Its equilibria are the tilts of steady precession; its normal mode about one is the
    nutation. (The constant ``p_psi^2/(2 I3)`` is left out.)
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
    tends to ``I3 omega3 / I1``). ``phi_dot`` must be a rate of steady precession
    (:func:`steady_precession_rates`); this is not checked.
    """
    theta0, phi_dot, omega3 = finite("theta0", theta0), finite("phi_dot", phi_dot), finite("omega3", omega3)
    I1, I3 = positive("I1", top.I1), positive("I3", top.I3)
    w2 = ((I3 * omega3 - 2 * I1 * phi_dot * np.cos(theta0)) ** 2
          + (I1 * phi_dot * np.sin(theta0)) ** 2) / I1 ** 2
    return float(np.sqrt(w2))
