"""Constrained systems of the chapters on constraint forces and small oscillations.

* :func:`cartesian_pendulum`: the plane pendulum in the Cartesian coordinates ``(x, y)`` of its
  bob (``y`` upwards, pivot at the origin) with the holonomic constraint
  ``g = (x^2 + y^2 - l^2)/2 = 0`` and its Lagrange multiplier; the rod tension is
  ``T = -lambda l`` (the constraint force ``lambda (x, y)`` points to the pivot when ``T > 0``).
* :func:`pendulum_tension`: the tension ``m (g cos(theta) + l theta'^2)`` of the plane pendulum.
* The bead on a hoop of radius ``R`` spun at the constant rate ``omega`` about its vertical
  diameter, ``theta`` the bead's angle from the bottom of the hoop:
  :func:`bead_on_hoop` (the Lagrangian system), :func:`hoop_effective_potential` (gravity plus
  the centrifugal term) and :func:`hoop_equilibria` (the bifurcation at ``omega^2 = g/R``).
* :func:`oscillation_frequency` (from :mod:`mechanics.oscillations`): the angular frequency of a
  nearly periodic time series.

SI units, angles in radians. State vectors ``y = (q..., q'...)``: ``(x, y, x', y')`` for the
Cartesian pendulum, ``(theta, theta')`` for the bead.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from ._validation import finite, finite_array, nonnegative, positive
from .lagrangian import LagrangianSystem
from .oscillations import oscillation_frequency

__all__ = ["cartesian_pendulum", "pendulum_tension", "bead_on_hoop", "hoop_effective_potential",
           "HoopEquilibrium", "hoop_equilibria", "oscillation_frequency"]


@lru_cache(maxsize=None)
def cartesian_pendulum() -> LagrangianSystem:
    """The plane pendulum in the bob's Cartesian coordinates, with one holonomic constraint.

    ``L = m (x'^2 + y'^2)/2 - m g y`` with ``g_1 = (x^2 + y^2 - l^2)/2 = 0`` (pivot at the origin,
    ``y`` upwards, so the bob hangs at ``(0, -l)``). Parameters ``m`` (kg), ``g`` (m/s^2) and
    ``l`` (m), sympy symbols of those names. The multiplier ``lambda_1`` gives the constraint
    force ``lambda_1 (x, y)`` on the bob; the rod tension (positive when the rod pulls) is
    ``T = -lambda_1 l``.
    """
    t = sp.Symbol("t")
    m, g, l = sp.symbols("m g l", positive=True)
    x, y = sp.Function("x")(t), sp.Function("y")(t)
    L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - m * g * y
    return LagrangianSystem(L, [x, y], t, constraints=[(x ** 2 + y ** 2 - l ** 2) / 2])


def pendulum_tension(theta, theta_dot, *, m: float = 1.0, g: float = 9.81, l: float = 1.0):
    """Rod tension of the plane pendulum, ``T = m (g cos(theta) + l theta'^2)`` in N.

    ``theta`` (rad) from the downward vertical, ``theta_dot`` (rad/s); arrays broadcast.
    """
    m, l = positive("m", m), positive("l", l)
    g = finite("g", g)
    return m * (g * np.cos(theta) + l * np.asarray(theta_dot, dtype=float) ** 2)


@lru_cache(maxsize=None)
def bead_on_hoop() -> LagrangianSystem:
    """A bead of mass ``m`` on a hoop of radius ``R`` spun at ``omega`` about its vertical diameter.

    ``L = m R^2 (theta'^2 + omega^2 sin^2(theta))/2 + m g R cos(theta)``, ``theta`` from the
    bottom of the hoop (the downward vertical). Parameters ``m`` (kg), ``g`` (m/s^2), ``R`` (m)
    and ``omega`` (rad/s), sympy symbols of those names. The term ``m R^2 omega^2 sin^2/2`` is the
    kinetic energy of the hoop's rotation; at rest relative to the hoop it acts as the
    centrifugal part of the potential ``U = -L(theta' = 0)`` (:func:`hoop_effective_potential`).
    """
    t = sp.Symbol("t")
    m, g, R, omega = sp.symbols("m g R omega", positive=True)
    theta = sp.Function("theta")(t)
    L = m * R ** 2 * (theta.diff(t) ** 2 + omega ** 2 * sp.sin(theta) ** 2) / 2 + m * g * R * sp.cos(theta)
    return LagrangianSystem(L, [theta], t)


def hoop_effective_potential(theta, omega: float, *, g: float = 9.81, R: float = 1.0, m: float = 1.0):
    """``U(theta) = -m g R cos(theta) - m R^2 omega^2 sin^2(theta)/2`` in J (gravity + centrifugal)."""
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
    """

    theta: float
    omega_squared: float

    @property
    def stable(self) -> bool:
        """True if ``omega_squared > 0``."""
        return self.omega_squared > 0


def hoop_equilibria(omega: float, *, g: float = 9.81, R: float = 1.0) -> list:
    """The equilibria of the bead on the hoop spun at ``omega`` (rad/s), with their stability.

    ``U'(theta) = m R sin(theta) (g - R omega^2 cos(theta)) = 0``: the bottom ``theta = 0`` and the
    top ``theta = pi`` always, and for ``omega^2 > g/R`` also the pair ``cos(theta) = g/(R omega^2)``
    off the axis. The squared frequencies are ``g/R - omega^2`` (bottom), ``-(g/R + omega^2)``
    (top) and ``omega^2 sin^2(theta)`` (off the axis).

    Returns
    -------
    list of HoopEquilibrium
        Ordered bottom, (the off-axis pair, ``-theta*`` then ``+theta*``, when they exist), top.
    """
    omega = finite("omega", omega)
    g, R = positive("g", g), positive("R", R)
    w2 = omega ** 2
    out = [HoopEquilibrium(0.0, g / R - w2)]
    if w2 > g / R:
        th = float(np.arccos(g / (R * w2)))
        w2_off = w2 * np.sin(th) ** 2
        out += [HoopEquilibrium(-th, w2_off), HoopEquilibrium(th, w2_off)]
    out.append(HoopEquilibrium(float(np.pi), -(g / R + w2)))
    return out
