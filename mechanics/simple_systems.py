"""Small Lagrangian systems of the chapters on Lagrange's equations and Noether's theorem.

* A particle in the attractive central potential ``V = -k / r`` written in Cartesian
  ``(x, y)`` and in polar ``(r, phi)`` coordinates: one system, two sets of
  generalised coordinates, the same motion (report section 2.1.4).
* The spherical pendulum whose string length is driven, ``l(t) = l0 (1 + a sin(omega t))``:
  ``L`` depends explicitly on ``t`` (no conserved energy) while ``phi`` stays cyclic
  (``p_phi`` conserved), the counterexample of report section 2.1.5.
* :func:`energy_function`: the numeric energy function ``h = sum q' dL/dq' - L`` of any
  :class:`~mechanics.LagrangianSystem`, also when ``L`` depends on ``t`` (where it is not
  conserved and :attr:`LagrangianSystem.energy` is ``None``).

State vectors are ``y = (q_1..q_n, q'_1..q'_n)``: ``(x, y, x', y')``, ``(r, phi, r', phi')``,
``(theta, phi, theta', phi')``. SI units.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping

import numpy as np
import sympy as sp

from ._validation import finite_array, positive
from .lagrangian import LagrangianSystem

__all__ = ["central_force_lagrangian", "polar_to_cartesian", "CoordinateComparison",
           "central_force_in_two_coordinates", "driven_spherical_pendulum_lagrangian",
           "energy_function", "generalised_momentum"]


@lru_cache(maxsize=None)
def central_force_lagrangian(coordinates: str = "polar") -> LagrangianSystem:
    """``L = m |v|^2 / 2 + k / r`` in ``"polar"`` ``(r, phi)`` or ``"cartesian"`` ``(x, y)`` coordinates.

    Parameters ``m`` (kg) and ``k`` (J m, ``V = -k/r``), sympy symbols of those names.
    """
    t = sp.Symbol("t")
    m, k = sp.symbols("m k", positive=True)
    if coordinates == "polar":
        r, phi = sp.Function("r")(t), sp.Function("phi")(t)
        L = m * (r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2) / 2 + k / r
        return LagrangianSystem(L, [r, phi], t)
    if coordinates == "cartesian":
        x, y = sp.Function("x")(t), sp.Function("y")(t)
        L = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + k / sp.sqrt(x ** 2 + y ** 2)
        return LagrangianSystem(L, [x, y], t)
    raise ValueError(f"coordinates must be 'polar' or 'cartesian', got {coordinates!r}")


def polar_to_cartesian(y) -> np.ndarray:
    """Convert polar states ``(r, phi, r', phi')`` (shape ``(4,)`` or ``(4, N)``) to ``(x, y, x', y')``."""
    s = np.asarray(y, dtype=float)
    if s.ndim == 0 or s.shape[0] != 4:
        raise ValueError(f"y must have shape (4,) or (4, N) = (r, phi, r', phi'), got {s.shape}")
    r, phi, rd, phid = s
    c, sn = np.cos(phi), np.sin(phi)
    return np.array([r * c, r * sn, rd * c - r * phid * sn, rd * sn + r * phid * c])


@lru_cache(maxsize=16)
def _central_numeric(coordinates: str, m: float, k: float):
    return central_force_lagrangian(coordinates).to_numeric({"m": m, "k": k}, _reference="numpy")


@dataclass(frozen=True)
class CoordinateComparison:
    """The same motion integrated in two coordinate systems.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times (s).
    from_polar, cartesian : ndarray, shape (4, N)
        ``(x, y, x', y')`` from the polar integration (converted) and from the Cartesian one.
    max_difference : float
        ``max |from_polar - cartesian|`` over positions (m).
    """

    t: np.ndarray
    from_polar: np.ndarray
    cartesian: np.ndarray
    max_difference: float


def central_force_in_two_coordinates(y0_polar, t_max: float = 20.0, *, n: int = 801, m: float = 1.0,
                                     k: float = 1.0, **options) -> CoordinateComparison:
    """Integrate ``V = -k/r`` from one initial state in polar and in Cartesian coordinates.

    Parameters
    ----------
    y0_polar : array_like, shape (4,)
        Initial state ``(r, phi, r', phi')`` (m, rad, m/s, rad/s); ``r > 0``. The Cartesian
        run starts from :func:`polar_to_cartesian` of it.
    t_max : float
        Duration (s).
    n : int
        Number of samples.
    m, k : float
        Mass (kg) and strength of the potential (J m).
    **options
        Passed to :func:`mechanics.integrate.simulate` (both runs).
    """
    y0 = finite_array("y0_polar", y0_polar, shape=(4,))
    positive("r0 = y0_polar[0]", y0[0])
    t_max = positive("t_max", t_max)
    m, k = positive("m", m), positive("k", k)
    if int(n) < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    t_eval = np.linspace(0.0, t_max, int(n))
    polar = _central_numeric("polar", m, k).simulate(y0, (0.0, t_max), t_eval=t_eval, **options)
    cart = _central_numeric("cartesian", m, k).simulate(polar_to_cartesian(y0), (0.0, t_max), t_eval=t_eval,
                                                        **options)
    from_polar = polar_to_cartesian(polar.y)
    diff = float(np.max(np.abs(from_polar[:2] - cart.y[:2])))
    return CoordinateComparison(t=t_eval, from_polar=from_polar, cartesian=cart.y, max_difference=diff)


@lru_cache(maxsize=None)
def driven_spherical_pendulum_lagrangian() -> LagrangianSystem:
    """Spherical pendulum with a driven string length ``l(t) = l0 (1 + a sin(omega t))``.

    ``L = m (l'^2 + l^2 (theta'^2 + sin^2 theta phi'^2)) / 2 + m g l cos theta``, coordinates
    ``theta(t), phi(t)`` (theta from the downward vertical), parameters ``m, l0, a, omega, g``.
    With ``a = 0`` it is the spherical pendulum of report section 3.1.1.
    """
    t = sp.Symbol("t")
    m, l0, g = sp.symbols("m l0 g", positive=True)
    a, omega = sp.symbols("a omega", real=True)
    th, ph = sp.Function("theta")(t), sp.Function("phi")(t)
    length = l0 * (1 + a * sp.sin(omega * t))
    r = length * sp.Matrix([sp.sin(th) * sp.cos(ph), sp.sin(th) * sp.sin(ph), -sp.cos(th)])
    v = r.diff(t)
    T = m * v.dot(v) / 2
    return LagrangianSystem(T - m * g * r[2], [th, ph], t)


def _lambdify_state(system: LagrangianSystem, expr, parameter_values: Mapping):
    """Numeric ``f(t, y)`` (``y`` of shape ``(2n,)`` or ``(2n, N)``) of a symbolic state function."""
    numeric = system.to_numeric(parameter_values, _reference="numpy")  # validates the parameter values
    subs = {p: numeric.parameter_values[str(p)] for p in system.parameters}
    n = len(system.coordinates)
    q, u = sp.symbols(f"q0:{n}"), sp.symbols(f"u0:{n}")
    plain = sp.sympify(expr).subs(dict(zip(system.velocities, u))).subs(dict(zip(system.coordinates, q)))
    f = sp.lambdify((system.t, q, u), plain.subs(subs), modules="numpy", cse=True)

    def evaluate(t, y):
        s = np.asarray(y, dtype=float)
        if s.ndim == 0 or s.shape[0] != 2 * n:
            raise ValueError(f"y must have shape ({2 * n},) or ({2 * n}, N), got {s.shape}")
        out = np.asarray(f(np.asarray(t, dtype=float), s[:n], s[n:]), dtype=float)
        return np.broadcast_to(out, np.broadcast_shapes(np.shape(t), s.shape[1:])).copy()

    return evaluate


def energy_function(system: LagrangianSystem, parameter_values: Mapping | None = None):
    """Numeric energy function ``h(t, y) = sum q' dL/dq' - L``, also for time-dependent ``L``.

    Returns a callable ``h(t, y)``; ``y`` has shape ``(2n,)`` or ``(2n, N)`` and ``t`` is a
    scalar or has shape ``(N,)``. Where ``L`` depends explicitly on ``t`` this ``h`` is
    defined but not conserved: ``dh/dt = -dL/dt`` (partial derivative) along the motion.
    """
    return _lambdify_state(system, system.energy_function, parameter_values or {})


def generalised_momentum(system: LagrangianSystem, coordinate, parameter_values: Mapping | None = None):
    """Numeric ``p(t, y) = dL/dq'`` of one coordinate (a callable like :func:`energy_function`)."""
    if coordinate not in system.coordinates:
        raise ValueError(f"coordinate {coordinate} is not one of {system.coordinates}")
    return _lambdify_state(system, system.momenta[coordinate], parameter_values or {})

