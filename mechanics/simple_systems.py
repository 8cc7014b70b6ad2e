"""Small Lagrangian systems of the chapters on Lagrange's equations and Noether's theorem.

* A particle in the attractive central potential ``V = -k / r`` written in Cartesian
  ``(x, y)`` and in polar ``(r, phi)`` coordinates: one system, two sets of
  generalised coordinates, the same motion (report section 2.1.4).
* The spherical pendulum whose string length is driven, ``l(t) = l0 (1 + a sin(omega t))``:
  ``L`` depends explicitly on ``t`` (no conserved energy) while ``phi`` stays cyclic
  (``p_phi`` conserved), the counterexample of report section 2.1.5.

The generic numeric helpers ``energy_function`` and ``generalised_momentum`` that used to live
here are in :mod:`mechanics.noether` (and :mod:`mechanics`); the old import path still works,
with a ``DeprecationWarning``.

State vectors are ``y = (q_1..q_n, q'_1..q'_n)``: ``(x, y, x', y')``, ``(r, phi, r', phi')``,
``(theta, phi, theta', phi')``. SI units.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from ._common import _moved
from ._validation import finite_array, positive
from .lagrangian import LagrangianSystem

__all__ = ["central_force_lagrangian", "polar_to_cartesian", "CoordinateComparison",
           "central_force_in_two_coordinates", "driven_spherical_pendulum_lagrangian"]


@lru_cache(maxsize=None)
def central_force_lagrangian(coordinates: str = "polar") -> LagrangianSystem:
    """``L = m |v|^2 / 2 + k / r`` in ``"polar"`` ``(r, phi)`` or ``"cartesian"`` ``(x, y)`` coordinates.

    Parameters ``m`` (kg) and ``k`` (J m, ``V = -k/r``), sympy symbols of those names. For another
    central potential ``V = -k/r + dV(r)``, subtract ``dV`` from its ``L`` and build a new
    :class:`~mechanics.LagrangianSystem` on its ``coordinates`` and ``t`` (second example).

    Parameters
    ----------
    coordinates : {'polar', 'cartesian'}
        ``(r(t), phi(t))`` or ``(x(t), y(t))``.

    Returns
    -------
    LagrangianSystem
        The system (cached: the same object for the same ``coordinates``).

    Raises
    ------
    ValueError
        If ``coordinates`` is neither ``'polar'`` nor ``'cartesian'``.

    Examples
    --------
    >>> from mechanics import central_force_lagrangian
    >>> polar = central_force_lagrangian('polar')
    >>> polar.coordinates, polar.cyclic_coordinates
    ([r(t), phi(t)], [phi(t)])
    >>> sorted(map(str, polar.parameters))
    ['k', 'm']

    The same in Cartesian coordinates with an extra attraction ``-c/r^3`` (``V = -k/r - c/r^3``,
    the equatorial form of a planet's oblateness), ready for ``to_numeric({"m": ..., "k": ...,
    "c": ...})``:

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem
    >>> cart = central_force_lagrangian('cartesian')
    >>> x, y = cart.coordinates
    >>> c = sp.Symbol("c", positive=True)
    >>> oblate = LagrangianSystem(cart.L + c / (x**2 + y**2)**sp.Rational(3, 2), [x, y], cart.t)
    >>> sorted(map(str, oblate.parameters))
    ['c', 'k', 'm']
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
    """Convert polar states ``(r, phi, r', phi')`` (shape ``(4,)`` or ``(4, N)``) to ``(x, y, x', y')``.

    Parameters
    ----------
    y : array_like, shape (4,) or (4, N)
        Polar states ``(r, phi, r', phi')`` in m, rad, m/s, rad/s.

    Returns
    -------
    ndarray, shape (4,) or (4, N)
        ``(x, y, x', y')`` in m and m/s.

    Raises
    ------
    ValueError
        If ``y`` does not have 4 rows.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import polar_to_cartesian
    >>> np.round(polar_to_cartesian([2.0, np.pi / 2, 0.0, 1.0]), 12) + 0.0  # at (0, 2) m moving in -x
    array([ 0.,  2., -2.,  0.])
    """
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

    Examples
    --------
    >>> from mechanics import central_force_in_two_coordinates
    >>> cmp = central_force_in_two_coordinates([1.0, 0.0, 0.0, 0.8], t_max=5.0, n=101)
    >>> type(cmp).__name__, cmp.from_polar.shape, bool(cmp.max_difference < 1e-6)
    ('CoordinateComparison', (4, 101), True)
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

    Returns
    -------
    CoordinateComparison
        The two runs in Cartesian components and their largest position difference.

    Raises
    ------
    ValueError
        If ``r0 <= 0``, ``t_max``, ``m`` or ``k`` is not positive, or ``n < 2``.

    Examples
    --------
    >>> from mechanics import central_force_in_two_coordinates
    >>> cmp = central_force_in_two_coordinates([1.0, 0.0, 0.0, 0.8], t_max=20.0, rtol=1e-10, atol=1e-12)
    >>> bool(cmp.max_difference < 1e-6)  # the same orbit in both coordinate systems
    True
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

    Returns
    -------
    LagrangianSystem
        The system (cached), coordinates ``(theta, phi)``.

    Examples
    --------
    >>> from mechanics import driven_spherical_pendulum_lagrangian
    >>> system = driven_spherical_pendulum_lagrangian()
    >>> system.coordinates, system.cyclic_coordinates
    ([theta(t), phi(t)], [phi(t)])
    >>> sorted(map(str, system.parameters))
    ['a', 'g', 'l0', 'm', 'omega']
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


_MOVES = {
    "energy_function": "mechanics.noether",
    "generalised_momentum": "mechanics.noether",
    "_lambdify_state": "mechanics._common",
}

__getattr__ = _moved(__name__, _MOVES)
