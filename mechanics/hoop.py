"""The bead on a spinning hoop: a system of the chapters on constraints and small oscillations.

A bead of mass ``m`` slides without friction on a circular hoop of radius ``R`` that is spun at
the constant rate ``omega`` about its vertical diameter. One generalised coordinate, ``theta``,
the bead's angle from the bottom of the hoop (the downward vertical); state ``y = (theta, theta')``
(rad, rad/s). SI units.

* :func:`bead_on_hoop`: the Lagrangian system (built with :class:`mechanics.LagrangianSystem`).
* :func:`hoop_effective_potential`: gravity plus the centrifugal term, ``U = -L(theta' = 0)``.
* :func:`hoop_equilibria` (:class:`HoopEquilibrium`): the equilibria relative to the hoop and
  their stability, with the pitchfork bifurcation at ``omega^2 = g/R``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from ._validation import finite, nonnegative, positive
from .lagrangian import LagrangianSystem

__all__ = ["bead_on_hoop", "hoop_effective_potential", "HoopEquilibrium", "hoop_equilibria"]


@lru_cache(maxsize=None)
def bead_on_hoop() -> LagrangianSystem:
    """A bead of mass ``m`` on a hoop of radius ``R`` spun at ``omega`` about its vertical diameter.

    ``L = m R^2 (theta'^2 + omega^2 sin^2(theta))/2 + m g R cos(theta)``, ``theta`` from the
    bottom of the hoop (the downward vertical). The term ``m R^2 omega^2 sin^2/2`` is the
    kinetic energy of the hoop's rotation; at rest relative to the hoop it acts as the
    centrifugal part of the potential ``U = -L(theta' = 0)`` (:func:`hoop_effective_potential`).

    Returns
    -------
    LagrangianSystem
        One coordinate ``theta(t)``, state ``y = (theta, theta')`` (rad, rad/s); parameters the
        sympy symbols ``m`` (kg), ``g`` (m/s^2), ``R`` (m) and ``omega`` (rad/s), all positive.
        The same (cached) object on every call.

    Examples
    --------
    >>> from mechanics.hoop import bead_on_hoop
    >>> hoop = bead_on_hoop()
    >>> hoop.equations[0].lhs
    -R**2*m*omega**2*sin(theta(t))*cos(theta(t)) + R**2*m*Derivative(theta(t), (t, 2)) + R*g*m*sin(theta(t))
    >>> modes = hoop.normal_modes([0.0], {"m": 1.0, "g": 9.81, "R": 1.0, "omega": 2.0})
    >>> round(float(modes.omega_squared[0]), 6)     # g/R - omega^2
    5.81
    """
    t = sp.Symbol("t")
    m, g, R, omega = sp.symbols("m g R omega", positive=True)
    theta = sp.Function("theta")(t)
    L = m * R ** 2 * (theta.diff(t) ** 2 + omega ** 2 * sp.sin(theta) ** 2) / 2 + m * g * R * sp.cos(theta)
    return LagrangianSystem(L, [theta], t)


def hoop_effective_potential(theta, omega: float, *, g: float = 9.81, R: float = 1.0, m: float = 1.0):
    """Effective potential of the bead relative to the spinning hoop (gravity + centrifugal), in J.

    ``U(theta) = -m g R cos(theta) - m R^2 omega^2 sin^2(theta)/2``.

    Parameters
    ----------
    theta : float or array_like
        Angle from the bottom of the hoop (rad).
    omega : float
        Spin rate of the hoop about its vertical diameter (rad/s), finite.
    g : float, default 9.81
        Gravitational acceleration (m/s^2), ``>= 0``.
    R : float, default 1
        Radius of the hoop (m), ``> 0``.
    m : float, default 1
        Mass of the bead (kg), ``> 0``.

    Returns
    -------
    float or ndarray
        ``U`` at each ``theta`` (J), shaped like ``theta``.

    Raises
    ------
    ValueError
        If ``R`` or ``m`` is not positive, ``g`` is negative or ``omega`` is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.hoop import hoop_effective_potential
    >>> float(hoop_effective_potential(0.0, 4.0))             # the bottom: -m g R
    -9.81
    >>> float(hoop_effective_potential(np.pi / 2, 4.0))       # level with the centre: -m R^2 omega^2 / 2
    -8.0
    """
    R, m = positive("R", R), positive("m", m)
    g, omega = nonnegative("g", g), finite("omega", omega)
    th = np.asarray(theta, dtype=float)
    return -m * g * R * np.cos(th) - 0.5 * m * R ** 2 * omega ** 2 * np.sin(th) ** 2


@dataclass(frozen=True)
class HoopEquilibrium:
    """An equilibrium of the bead relative to the spinning hoop.

    Attributes
    ----------
    theta : float
        Angle from the bottom of the hoop (rad), in ``[-pi, pi]``.
    omega_squared : float
        ``U''(theta) / (m R^2)`` in (rad/s)^2: the squared frequency of small oscillations
        about it (negative: unstable, the rate of the exponential growth is ``sqrt(-omega^2)``).

    Examples
    --------
    >>> from mechanics.hoop import HoopEquilibrium
    >>> HoopEquilibrium(0.0, 5.81).stable
    True
    """

    theta: float
    omega_squared: float

    @property
    def stable(self) -> bool:
        """True if ``omega_squared > 0`` (a minimum of the effective potential)."""
        return self.omega_squared > 0


def hoop_equilibria(omega: float, *, g: float = 9.81, R: float = 1.0) -> list:
    """The equilibria of the bead on the hoop spun at ``omega`` (rad/s), with their stability.

    ``U'(theta) = m R sin(theta) (g - R omega^2 cos(theta)) = 0``: the bottom ``theta = 0`` and the
    top ``theta = pi`` always, and for ``omega^2 > g/R`` also the pair ``cos(theta) = g/(R omega^2)``
    off the axis. The squared frequencies are ``g/R - omega^2`` (bottom), ``-(g/R + omega^2)``
    (top) and ``omega^2 sin^2(theta)`` (off the axis). The bead's mass drops out.

    Parameters
    ----------
    omega : float
        Spin rate of the hoop (rad/s), finite.
    g : float, default 9.81
        Gravitational acceleration (m/s^2), ``> 0``.
    R : float, default 1
        Radius of the hoop (m), ``> 0``.

    Returns
    -------
    list of HoopEquilibrium
        Ordered bottom, (the off-axis pair, ``-theta*`` then ``+theta*``, when they exist), top.

    Raises
    ------
    ValueError
        If ``omega`` is not finite or ``g`` or ``R`` is not positive.

    Examples
    --------
    >>> from mechanics.hoop import hoop_equilibria
    >>> [(round(e.theta, 4), e.stable) for e in hoop_equilibria(2.0)]      # below sqrt(g/R) = 3.13 rad/s
    [(0.0, True), (3.1416, False)]
    >>> [(round(e.theta, 4), e.stable) for e in hoop_equilibria(5.0)]      # above: the bottom is unstable
    [(0.0, False), (-1.1676, True), (1.1676, True), (3.1416, False)]
    """
    omega = finite("omega", omega)
    g, R = positive("g", g), positive("R", R)
    w2 = omega ** 2
    out = [HoopEquilibrium(0.0, g / R - w2)]
    if w2 > g / R:
        th = float(np.arccos(g / (R * w2)))
        w2_off = float(w2 * np.sin(th) ** 2)
        out += [HoopEquilibrium(-th, w2_off), HoopEquilibrium(th, w2_off)]
    out.append(HoopEquilibrium(float(np.pi), -(g / R + w2)))
    return out
