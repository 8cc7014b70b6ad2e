"""Small oscillations about an equilibrium: linearisation and normal modes.

About a point ``q0`` at rest, with ``U(q) = -L(q, q' = 0)`` (the potential energy, including
a centrifugal term ``-T_0`` when the Lagrangian has one, as for a bead on a spinning hoop),
the linearised equations of motion of ``x = q - q0`` are

.. math:: M\\, \\ddot x + K x = 0, \\qquad M = \\partial^2 L/\\partial \\dot q^2 |_{q_0}, \\quad
          K = \\partial^2 U/\\partial q^2 |_{q_0},

and the normal modes solve the generalised eigenproblem :math:`K s = \\omega^2 M s`. A
positive :math:`\\omega^2` is an oscillation, a negative one an exponentially growing mode
(rate :math:`\\sqrt{-\\omega^2}`), and :math:`\\omega^2 = 0` (up to round-off) a zero mode: a
neutral direction (a free translation or rotation, a point of bifurcation), along which the
linearised motion drifts at constant velocity.

Every test is relative to the system's own scales, never absolute: whether a point is an
equilibrium (the generalised force compared with the terms it is made of), whether an
``omega^2`` is zero (compared with the scale of ``M^{-1} K``), whether there are gyroscopic
terms. Multiplying the Lagrangian by ``1e-12``, or writing it in electron units, changes no answer.

Terms of ``L`` linear in the velocities, ``b(q) . q'``, add a gyroscopic (Coriolis or magnetic)
force: the linearised equations become

.. math:: M\\, \\ddot x + G\\, \\dot x + K x = 0, \\qquad
          G_{ij} = \\partial b_i/\\partial q_j - \\partial b_j/\\partial q_i \\;(G^T = -G),

and the modes ``x = Re(s e^{lambda t})`` solve the quadratic eigenproblem
``(lambda^2 M + lambda G + K) s = 0``, here through its ``2n`` first-order (companion) form. With
``lambda = i omega`` the matrix ``K - omega^2 M + i omega G`` is Hermitian and its determinant a
real polynomial of degree ``n`` in ``omega^2``: its ``n`` roots are the ``omega_squared`` of the
modes, real and positive when the equilibrium is stable, which a maximum of ``U`` can then be
(the sleeping top). Only the symmetric part of ``b``'s derivative, a total time derivative, drops out.

:func:`normal_modes` with numbers returns a :class:`NormalModes`; with parameters left as
symbols (``parameter_values=None``) or a symbolic equilibrium, the closed form, a
:class:`SymbolicNormalModes`. To linearise about a steady motion (a circular orbit, a steady
precession), first eliminate the cyclic coordinates with
:meth:`~mechanics.LagrangianSystem.reduce` (Routh's reduction): the steady motion is then an
equilibrium of the reduced system.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import scipy.linalg
import sympy as sp
from sympy.core.function import AppliedUndef

from ._scales import ROUNDOFF, is_roundoff, sample_values, value_and_magnitude, vanishes_identically

__all__ = ["NormalModes", "SymbolicNormalModes", "normal_modes"]

#: A point is an equilibrium when ``|dU/dq_i|`` is at most this fraction of the size of its terms.
EQUILIBRIUM_RTOL = 1e-9
#: ``omega^2`` is a zero mode when ``|omega^2|`` is at most this fraction of the scale of ``M^{-1} K``.
ZERO_MODE_RTOL = 1e-10
#: With gyroscopic terms, an eigenvalue ``lambda`` is on the imaginary axis (a stable mode) when
#: ``|Re lambda|`` is at most this fraction of the system's frequency scale ``omega_s`` (the largest
#: of ``sqrt`` of the scale of ``M^{-1} K``, the scale of ``M^{-1} G`` and ``max |lambda|``).
STABILITY_RTOL = 1e-8
#: With gyroscopic terms, a mode is a zero mode when ``|omega^2|`` is at most ``ZERO_MODE_RTOL`` of the
#: scale of ``M^{-1} K``, or ``|lambda|`` at most this fraction of ``omega_s`` (the round-off of a
#: double eigenvalue 0 of a coordinate that nothing couples, ``sqrt(eps)``, stays below it).
ZERO_LAMBDA_RTOL = 1e-7


@dataclass(frozen=True)
class NormalModes:
    """Normal modes of a Lagrangian system about an equilibrium at rest.

    The linearised equations are ``M x'' + G x' + K x = 0`` for ``x = q - q0``, with ``G``
    antisymmetric (gyroscopic terms, 0 when ``L`` has no velocity-linear terms that act as
    forces). Without gyroscopic terms the modes solve ``K s = omega^2 M s`` (real shapes); with
    them, ``(lambda^2 M + lambda G + K) s = 0`` with ``omega^2 = -lambda^2`` (complex shapes in
    general: a circular or elliptic motion, ``x = Re(s e^{i omega t})``).

    Attributes
    ----------
    omega_squared : ndarray, shape (n,)
        ``omega^2`` of each mode (``lambda = i omega`` its eigenvalue), in (rad/s)^2 (for time in s),
        ascending (by real part, then imaginary part). An ``omega^2`` within round-off of 0
        (relative to the scale of ``M^{-1} K``, and of ``(M^{-1} G)^2`` with gyroscopic terms) is a
        zero mode and is set to exactly 0. Without gyroscopic terms these are the eigenvalues of
        ``M^{-1} K``, real; with them, the ``n`` roots of the real polynomial
        ``det(K - omega^2 M + i omega G)`` in ``omega^2``: real and ``>= 0`` for stable modes, real
        and negative for a mode that grows without oscillating, and a complex-conjugate pair for a
        growing oscillation (then the array is complex).
    shapes : ndarray, shape (n, n)
        Mode shapes as columns, in the order of ``omega_squared``. Without gyroscopic terms real,
        normalised so that ``S^T M S = 1`` (then ``S^T K S = diag(omega^2)``), the sign of each
        column chosen so that its largest entry is positive. With gyroscopic terms the
        eigenvector ``s`` of the mode's ``lambda`` (``Im lambda >= 0``), normalised so that
        ``s^H M s = 1`` with the phase that makes its largest entry real and positive; the array is
        complex if some mode's shape is (a column that is real up to round-off is made exactly
        real), real otherwise.
    mass_matrix, stiffness_matrix : ndarray, shape (n, n)
        ``M`` and ``K`` at the equilibrium.
    equilibrium : ndarray, shape (n,)
        The equilibrium ``q0`` in coordinate order.
    coordinates : list
        The coordinates ``q_i(t)``.
    zero_modes : tuple of int
        Indices (into ``omega_squared``) of the zero modes: ``omega^2 = 0``, frequency 0,
        neutral (they do not make the equilibrium unstable in the linear sense).
    gyroscopic_matrix : ndarray, shape (n, n)
        ``G`` (antisymmetric) at the equilibrium, in the units of ``M`` per second; all zeros for
        a system without gyroscopic terms.
    eigenvalues : ndarray, shape (n,), complex
        The eigenvalue ``lambda`` of each mode, in 1/s, in the order of ``omega_squared``: the
        root of ``lambda^2 = -omega^2`` with ``Im lambda > 0``, or ``Re lambda >= 0`` when it is
        real (a growing mode). The other ``n`` eigenvalues of the companion form are ``-lambda``;
        with gyroscopic terms also ``conj(lambda)`` for a growing oscillation.

    Notes
    -----
    ``stable`` is linear (spectral) stability: every eigenvalue on the imaginary axis. A zero
    mode decides nothing about the nonlinear motion (higher-order terms of ``U`` do: at the
    bifurcation of a bead on a spinning hoop, where ``omega^2 = g/R``, the bottom is stable
    through its quartic term). The criterion "stable when ``U`` has a minimum" holds for
    Lagrangians without gyroscopic (velocity-linear) forces only: a gyroscopic force can
    stabilise a maximum of ``U`` with an even number of unstable directions (the sleeping top,
    the Lagrange points L4 and L5), and an odd number it cannot (``det K < 0``). A gyroscopically
    stabilised maximum is not stable against dissipation, which these modes leave out.

    Examples
    --------
    Two equal pendulums (length 1 m) coupled by a spring: the in-phase mode at
    ``omega^2 = g/l``, the antiphase one at ``g/l + 2 k/m``:

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem
    >>> t = sp.Symbol("t")
    >>> a, b = sp.Function("a")(t), sp.Function("b")(t)
    >>> L = (a.diff(t)**2 + b.diff(t)**2) / 2 + 9.81 * (sp.cos(a) + sp.cos(b)) - 2.0 * (a - b)**2 / 2
    >>> modes = LagrangianSystem(L, [a, b], t).normal_modes([0.0, 0.0], {})
    >>> modes.omega_squared.round(6)
    array([ 9.81, 13.81])
    >>> modes.frequencies.round(4), modes.stable, modes.zero_modes
    (array([3.1321, 3.7162]), True, ())

    A charge (mass 1, charge 1) in a magnetic field ``B = 3`` along z and a harmonic trap
    ``k = 4`` in the plane: the gyroscopic term splits the trap frequency 2 into
    ``sqrt(k + B^2/4) -+ B/2 = 1, 4``, two circular modes of opposite senses:

    >>> x, y = sp.Function("x")(t), sp.Function("y")(t)
    >>> L = (x.diff(t)**2 + y.diff(t)**2) / 2 + 3.0 / 2 * (x * y.diff(t) - y * x.diff(t)) - 4.0 * (x**2 + y**2) / 2
    >>> modes = LagrangianSystem(L, [x, y], t).normal_modes([0.0, 0.0], {})
    >>> modes.frequencies.round(12), modes.stable
    (array([1., 4.]), True)
    >>> (modes.shapes * 2**0.5).round(12)
    array([[1.+0.j, 1.+0.j],
           [0.-1.j, 0.+1.j]])
    """

    omega_squared: np.ndarray
    shapes: np.ndarray
    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    equilibrium: np.ndarray
    coordinates: list = field(default_factory=list)
    zero_modes: tuple = ()
    gyroscopic_matrix: np.ndarray | None = None
    eigenvalues: np.ndarray | None = None

    def __post_init__(self):
        n = np.asarray(self.equilibrium).size
        if self.gyroscopic_matrix is None:
            object.__setattr__(self, "gyroscopic_matrix", np.zeros((n, n)))
        if self.eigenvalues is None:
            w2 = np.asarray(self.omega_squared, dtype=float)
            root = np.sqrt(np.abs(w2))  # i omega for omega^2 > 0, the growth rate for omega^2 < 0
            object.__setattr__(self, "eigenvalues", np.where(w2 >= 0, 1j * root, root + 0j))

    @property
    def gyroscopic(self) -> bool:
        """True if the linearised equations have a gyroscopic term (``G != 0``)."""
        return bool(np.any(self.gyroscopic_matrix))

    def _frequency_scale(self) -> float:
        d = np.sqrt(np.abs(np.diag(self.mass_matrix)))
        dd = np.outer(d, d)
        return max(float(np.sqrt(np.abs(self.stiffness_matrix / dd).max())),
                   float(np.abs(self.gyroscopic_matrix / dd).max()),
                   float(np.abs(self.eigenvalues).max(initial=0.0)))

    @property
    def growth_rates(self) -> np.ndarray:
        """``Re lambda`` of each mode in 1/s (``>= 0``; 0 for a stable or zero mode), in the order of
        ``omega_squared``: small displacements along an unstable mode grow like ``exp(rate t)``."""
        if not self.gyroscopic:
            w2 = np.asarray(self.omega_squared, dtype=float)
            return np.sqrt(np.where(w2 < 0, -w2, 0.0))
        return np.abs(self.eigenvalues.real)

    @property
    def stable(self) -> bool:
        """True if no mode grows: every ``omega^2 >= 0`` (zero modes are neutral), i.e. every eigenvalue
        ``lambda`` on the imaginary axis (with gyroscopic terms: ``|Re lambda|`` at most
        ``STABILITY_RTOL = 1e-8`` of the system's frequency scale)."""
        if not self.gyroscopic:
            return bool(np.all(self.omega_squared >= 0))
        return not bool(np.any(self.growth_rates > 0))

    @property
    def frequencies(self) -> np.ndarray:
        """Angular frequencies ``omega = sqrt(omega^2)`` in rad/s, ascending (exactly 0 for a zero mode).

        With gyroscopic terms, the ``n`` positive frequencies ``Im lambda`` of the modes (the other
        ``n`` eigenvalues are ``-i omega``).

        Raises
        ------
        ValueError
            If some mode grows (an unstable equilibrium: ``omega^2 < 0``, or complex with
            gyroscopic terms); the message names the mode and its growth rate ``Re lambda``.
        """
        rates = self.growth_rates
        bad = np.flatnonzero(rates > 0)
        if bad.size:
            i = int(bad[np.argmax(rates[bad])]) if self.gyroscopic else int(bad[0])
            rate = rates[i]
            if self.gyroscopic:
                lam = self.eigenvalues[i]
                what = (f"mode {i + 1} has eigenvalue lambda = {lam.real:.6g}{lam.imag:+.6g}i off the imaginary "
                        f"axis (omega^2 = {complex(self.omega_squared[i]):.6g})")
            else:
                what = f"mode {i + 1} has omega^2 = {self.omega_squared[i]:.6g} < 0"
            raise ValueError(
                f"{what} (shape {np.array2string(self.shapes[:, i], precision=4)}): the equilibrium is unstable "
                f"along it, small displacements grow like exp({rate:.6g} t) (growth rate {rate:.6g} 1/s); "
                "it has no frequency")
        if self.gyroscopic:
            return np.abs(self.eigenvalues.imag)
        return np.sqrt(self.omega_squared)

    @property
    def periods(self) -> np.ndarray:
        """Periods ``2 pi / omega`` in s (``inf`` for a zero mode)."""
        w = self.frequencies
        with np.errstate(divide="ignore"):
            return np.where(w > 0, 2 * np.pi / np.where(w > 0, w, 1.0), np.inf)

    def modal_coordinates(self, y) -> tuple:
        """Modal amplitudes ``(a, a')`` of states ``y = (q, q')`` (``(2n,)`` or ``(2n, N)``):
        ``a = S^T M (q - q0)``, ``a' = S^T M q'``.

        Raises ``ValueError`` with gyroscopic terms: there the modes are not decoupled by real
        coordinates ``a = S^T M x`` (the velocity couples them); :meth:`linear_solution` gives the motion.
        """
        if self.gyroscopic:
            raise ValueError("modal_coordinates: with gyroscopic terms the modes are not decoupled by the real "
                             "coordinates S^T M x (G couples them through the velocities); use linear_solution, "
                             "or the eigenvalues and complex shapes")
        y = np.asarray(y, dtype=float)
        n = self.equilibrium.size
        if y.shape[0] != 2 * n:
            raise ValueError(f"y must have shape ({2 * n},) or ({2 * n}, N), got {y.shape}")
        q0 = self.equilibrium if y.ndim == 1 else self.equilibrium[:, None]
        P = self.shapes.T @ self.mass_matrix
        return P @ (y[:n] - q0), P @ y[n:]

    def linear_solution(self, t, y0) -> np.ndarray:
        """The solution of the linearised equations from ``y0 = (q, q')`` at ``t = 0``.

        Each mode oscillates independently: ``a_k(t) = a_k cos(w_k t) + a_k'/w_k sin(w_k t)``
        (``cosh``/``sinh`` for an unstable mode, ``a_k + a_k' t`` for a zero mode), and
        ``q = q0 + S a``. With gyroscopic terms, ``exp(A t)`` of the first-order form
        ``A = [[0, 1], [-M^{-1} K, -M^{-1} G]]`` applied to ``y0 - (q0, 0)``. Returns states of shape
        ``(2n, N)`` for the times ``t``.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n = self.equilibrium.size
        if self.gyroscopic:
            y0 = np.asarray(y0, dtype=float)
            if y0.shape != (2 * n,):
                raise ValueError(f"y0 must have shape ({2 * n},), got {y0.shape}")
            Minv = np.linalg.inv(self.mass_matrix)
            A = np.block([[np.zeros((n, n)), np.eye(n)],
                          [-Minv @ self.stiffness_matrix, -Minv @ self.gyroscopic_matrix]])
            x0 = y0 - np.concatenate([self.equilibrium, np.zeros(n)])
            out = np.column_stack([scipy.linalg.expm(A * ti) @ x0 for ti in t])
            out[:n] += self.equilibrium[:, None]
            return out
        a0, v0 = self.modal_coordinates(np.asarray(y0, dtype=float))
        a = np.empty((a0.size, t.size))
        v = np.empty_like(a)
        for k, w2 in enumerate(self.omega_squared):
            if k in self.zero_modes or w2 == 0:
                a[k], v[k] = a0[k] + v0[k] * t, v0[k] + 0 * t
            elif w2 > 0:
                w = np.sqrt(w2)
                c, s = np.cos(w * t), np.sin(w * t)
                a[k], v[k] = a0[k] * c + v0[k] / w * s, -a0[k] * w * s + v0[k] * c
            else:
                r = np.sqrt(-w2)
                c, s = np.cosh(r * t), np.sinh(r * t)
                a[k], v[k] = a0[k] * c + v0[k] / r * s, a0[k] * r * s + v0[k] * c
        return np.vstack([self.equilibrium[:, None] + self.shapes @ a, self.shapes @ v])

    def __repr__(self) -> str:
        extra = ", gyroscopic" if self.gyroscopic else ""
        return (f"NormalModes(omega_squared={np.array2string(self.omega_squared, precision=6)}, "
                f"equilibrium={np.array2string(self.equilibrium, precision=6)}{extra})")


class SymbolicNormalModes:
    """Normal modes in closed form, with parameters (and possibly the equilibrium) as symbols.

    Returned by :func:`normal_modes` when parameters are left without values. It has the
    attribute names of :class:`NormalModes`; the numeric-only ones (``frequencies``,
    ``periods``, ``shapes``, ``stable``, ``modal_coordinates``, ``linear_solution``) raise a
    ``ValueError`` that points to :meth:`subs`, which gives the numeric :class:`NormalModes`
    for values of the parameters.

    Attributes
    ----------
    mass_matrix, stiffness_matrix : sympy.Matrix, shape (n, n)
        ``M`` and ``K`` at the equilibrium.
    omega_squared : list of sympy expressions
        The roots of ``det(K - omega^2 M) = 0`` (eigenvalues of ``M^{-1} K``), with multiplicity,
        in ascending order of their values at a sample point of the parameters (the order can
        change with the parameters). Found by factoring the characteristic polynomial; roots of
        factors of degree 1 and 2 are given in closed form. ``ValueError`` (saying why) for more
        than 3 coordinates or an irreducible factor of degree 3 or more (no readable closed form):
        use :meth:`subs`.
    zero_modes : tuple of int
        Indices of the roots that are identically 0 (neutral modes).
    equilibrium : list of sympy expressions
        The equilibrium ``q0`` in coordinate order.
    coordinates : list
        The coordinates ``q_i(t)``.
    parameters : set of sympy.Symbol
        The free symbols :meth:`subs` needs values for.
    characteristic_polynomial : sympy expression
        ``det(K - omega2 M)`` in the symbol :attr:`omega2` (named ``omega_sq``, so a power prints as ``omega_sq**2``);
        with gyroscopic terms ``det(K - omega^2 M + i omega G)``, a real polynomial in ``omega^2``,
        written in :attr:`omega2`.
    gyroscopic_matrix : sympy.Matrix, shape (n, n)
        The antisymmetric ``G`` of ``M x'' + G x' + K x = 0`` at the equilibrium (zeros without
        gyroscopic terms). Gyroscopic systems are supported: their ``omega_squared`` are the roots
        of the polynomial above (the sleeping top's ``omega^2`` in closed form, say), and
        :meth:`subs` gives the numeric modes, complex shapes and stability included.

    Examples
    --------
    A cart of mass ``M`` on a line carrying a pendulum (mass ``m``, length ``l``): a zero mode
    (the free translation) and ``omega^2 = g (M + m)/(M l)``:

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem
    >>> t, M, m, l, g = sp.symbols("t M m l g", positive=True)
    >>> x, th = sp.Function("x")(t), sp.Function("theta")(t)
    >>> L = ((M + m) * x.diff(t)**2 / 2 + m * l * x.diff(t) * th.diff(t) * sp.cos(th)
    ...      + m * l**2 * th.diff(t)**2 / 2 + m * g * l * sp.cos(th))
    >>> modes = LagrangianSystem(L, [x, th], t).normal_modes([0, 0])
    >>> modes.omega_squared, modes.zero_modes
    ([0, g*(M + m)/(M*l)], (0,))
    >>> modes.subs({"M": 2.0, "m": 1.0, "l": 0.5, "g": 9.81}).omega_squared.round(4)
    array([ 0.  , 29.43])

    An isotropic oscillator (``omega0^2 = k/m``) seen from a frame turning at ``Omega``: the
    Coriolis term splits its frequency into ``omega0 -+ Omega``:

    >>> W, w0 = sp.symbols("Omega omega0", positive=True)
    >>> x, y = sp.Function("x")(t), sp.Function("y")(t)
    >>> L = ((x.diff(t) - W * y)**2 + (y.diff(t) + W * x)**2) / 2 - w0**2 * (x**2 + y**2) / 2
    >>> modes = LagrangianSystem(L, [x, y], t).normal_modes([0, 0])
    >>> modes.gyroscopic_matrix
    Matrix([
    [      0, -2*Omega],
    [2*Omega,        0]])
    >>> modes.omega_squared
    [(Omega - omega0)**2, (Omega + omega0)**2]
    """

    def __init__(self, *, system, mass_matrix, stiffness_matrix, equilibrium, parameter_exprs, omega2,
                 characteristic_polynomial, roots, reason, gyroscopic_matrix=None):
        self._system = system
        n = len(system.coordinates)
        self.gyroscopic_matrix = gyroscopic_matrix if gyroscopic_matrix is not None else sp.zeros(n, n)
        self.mass_matrix = mass_matrix
        self.stiffness_matrix = stiffness_matrix
        self.equilibrium = list(equilibrium)
        self.coordinates = list(system.coordinates)
        self._parameter_exprs = dict(parameter_exprs)
        self.omega2 = omega2
        self.characteristic_polynomial = characteristic_polynomial
        self._roots = roots
        self._reason = reason
        syms = set()
        for e in self.equilibrium:
            syms |= e.free_symbols
        for p in system.parameters:
            syms |= sp.sympify(self._parameter_exprs.get(p, p)).free_symbols
        self.parameters = syms

    @property
    def omega_squared(self) -> list:
        """The roots ``omega^2`` in closed form (see the class docstring); ``ValueError`` if none."""
        if self._roots is None:
            raise ValueError(f"no closed form for omega^2: {self._reason}; the mass and stiffness matrices "
                             "are available, and .subs(values) gives the numeric modes")
        return list(self._roots)

    @property
    def zero_modes(self) -> tuple:
        """Indices of the roots ``omega^2`` that are identically 0."""
        return tuple(i for i, r in enumerate(self.omega_squared) if r == 0)

    def _numeric_only(self, name):
        raise ValueError(f"{name} needs numbers: these normal modes are symbolic in "
                         f"{sorted(map(str, self.parameters))}; call .subs(values) for the numeric NormalModes")

    @property
    def frequencies(self):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("frequencies")

    @property
    def periods(self):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("periods")

    @property
    def shapes(self):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("shapes")

    @property
    def stable(self):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("stable")

    def modal_coordinates(self, y):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("modal_coordinates")

    def linear_solution(self, t, y0):
        """Numeric only: raises ``ValueError`` (use :meth:`subs`)."""
        self._numeric_only("linear_solution")

    def subs(self, values: Mapping) -> NormalModes:
        """The numeric :class:`NormalModes` for values of :attr:`parameters` (keyed by symbol or name).

        Raises
        ------
        ValueError
            If a parameter has no value or an unknown one is given, or the values make the
            equilibrium or a parameter not a finite real number.
        """
        from ._common import _match_parameters
        if not isinstance(values, Mapping):
            raise ValueError(f"values must be a mapping parameter -> number, got {values!r}")
        vals = {k: sp.Float(v) for k, v in _match_parameters(self.parameters, values).items()}

        def number(expr, what):
            z = complex(sp.sympify(expr).xreplace(vals).evalf())
            if abs(z.imag) > 1e-12 * max(1.0, abs(z.real)) or not np.isfinite(z.real):
                raise ValueError(f"{what} = {expr} is not a finite real number for these values ({z})")
            return z.real

        q0 = [number(e, f"equilibrium of {q}") for e, q in zip(self.equilibrium, self.coordinates)]
        params = {p: number(self._parameter_exprs.get(p, p), f"parameter {p}") for p in self._system.parameters}
        return normal_modes(self._system, q0, params)

    def __repr__(self) -> str:
        w2 = self._roots if self._roots is not None else f"<no closed form: {self._reason}>"
        return f"SymbolicNormalModes(omega_squared={w2}, equilibrium={self.equilibrium})"


# -- input --------------------------------------------------------------------------------------
def _equilibrium_exprs(system, equilibrium) -> list:
    """The equilibrium as a list of sympy numbers or expressions, in coordinate order."""
    coords = system.coordinates
    n = len(coords)
    if isinstance(equilibrium, Mapping):
        by_name = {str(q.func): q for q in coords}
        vals = {}
        for key, v in equilibrium.items():
            q = key if key in coords else by_name.get(str(key))
            if q is None:
                raise ValueError(f"equilibrium: {key!r} is not one of the coordinates {[str(c) for c in coords]}")
            vals[q] = v
        missing = [str(q) for q in coords if q not in vals]
        if missing:
            raise ValueError(f"equilibrium: no value for the coordinates {missing}")
        values = [vals[q] for q in coords]
    else:
        if isinstance(equilibrium, (str, bytes)):
            raise ValueError(f"equilibrium must be a mapping coordinate -> value or a sequence of "
                             f"{n} numbers, got {equilibrium!r}")
        if isinstance(equilibrium, (sp.Basic, int, float, np.number)) and not isinstance(equilibrium, sp.MatrixBase):
            values = [equilibrium]
        else:
            try:
                values = list(np.asarray(equilibrium, dtype=object).ravel()) \
                    if not isinstance(equilibrium, sp.MatrixBase) else list(equilibrium)
            except (TypeError, ValueError):
                raise ValueError(f"equilibrium must be a mapping coordinate -> value or a sequence of "
                                 f"{n} numbers, got {equilibrium!r}") from None
        if len(values) != n:
            raise ValueError(f"equilibrium must give {n} values (one per coordinate), got {len(values)}")
    out = []
    for q, v in zip(coords, values):
        if isinstance(v, (str, bytes)):
            raise ValueError(f"equilibrium values must be real numbers or sympy expressions, got {v!r} for {q}")
        try:
            e = sp.sympify(v)
        except (sp.SympifyError, TypeError):
            raise ValueError(f"equilibrium values must be real numbers or sympy expressions, got {v!r} for {q}") \
                from None
        if not isinstance(e, sp.Expr) or e.atoms(AppliedUndef) or e.atoms(sp.Derivative) \
                or system.t in e.free_symbols:
            raise ValueError(f"equilibrium value for {q} must be a number or an expression in parameters, got {v!r}")
        if e.is_number:
            z = complex(e)
            if z.imag != 0 or not np.isfinite(z.real):
                raise ValueError(f"equilibrium values must be finite real numbers, got {v!r} for {q}")
        out.append(e)
    return out


def _symbolic_parameters(system, parameter_values) -> dict:
    """``{parameter symbol: sympy value}`` for the given values (keyed by symbol or name); the
    others are left out (they stay symbols)."""
    from ._common import _parameter_keys

    out = {}
    for sym, key, value in _parameter_keys(system.parameters, parameter_values or {}):
        if isinstance(value, (str, bytes)):
            raise ValueError(f"parameter {key} must be a real number or a sympy expression, got {value!r}")
        try:
            e = sp.sympify(value)
        except (sp.SympifyError, TypeError):
            raise ValueError(f"parameter {key} must be a real number or a sympy expression, got {value!r}") from None
        if not isinstance(e, sp.Expr) or e.atoms(AppliedUndef) or e.atoms(sp.Derivative) \
                or system.t in e.free_symbols:
            raise ValueError(f"parameter {key} must be a number or an expression in parameters, got {value!r}")
        if e.is_number:
            z = complex(e)
            if z.imag != 0 or not np.isfinite(z.real):
                raise ValueError(f"parameter {key} must be a finite real number, got {value!r}")
        out[sym] = e
    return out


def _angle_like(U, q) -> bool:
    """True if ``q`` enters ``U`` only through trigonometric functions (an angle: scale 1 rad)."""
    from sympy.functions.elementary.trigonometric import TrigonometricFunction
    rest = U.replace(lambda a: isinstance(a, TrigonometricFunction) and a.has(q), lambda a: sp.Symbol("_trig"))
    return q not in rest.free_symbols


_LINEARISATIONS = weakref.WeakKeyDictionary()


def _linearisation(system):
    """``(U, grad U, K(q) = Hessian of U, M(q), gyroscopic G(q), angle-like flags)`` in the plain
    symbols (derived once per system, then cached)."""
    out = _LINEARISATIONS.get(system)
    if out is None:
        out = _LINEARISATIONS[system] = _derive_linearisation(system)
    return out


def _derive_linearisation(system):
    L = system._autonomous_L_sym
    if L is None:
        raise ValueError("L depends explicitly on t: there is no equilibrium at rest to linearise about "
                         "(go to a frame in which L is time independent)")
    q, u = system._q, system._u
    n = len(q)
    zero_u = {ui: 0 for ui in u}
    U = -L.xreplace(zero_u)
    grad = [sp.diff(U, qi) for qi in q]
    K = sp.Matrix(n, n, lambda i, j: sp.diff(grad[i], q[j]))
    if L is system._L_sym:
        M, dLdu = system._mass_sym.xreplace(zero_u), system._dLdu
    else:
        dLdu = [sp.diff(L, ui) for ui in u]
        M = sp.Matrix(n, n, lambda i, j: sp.diff(dLdu[i], u[j])).xreplace(zero_u)
    # gyroscopic terms: L1 = b(q) . q' gives G_ij = db_i/dq_j - db_j/dq_i in M x'' + G x' + K x = 0
    b = [d.xreplace(zero_u) for d in dLdu]
    G = [[(sp.diff(b[i], q[j]), sp.diff(b[j], q[i])) for j in range(n)] for i in range(n)]
    angles = [_angle_like(U, qi) for qi in q]
    return U, grad, K, M, G, angles


def _check_system(system):
    if system.constraints:
        raise ValueError("normal_modes needs independent coordinates: eliminate the constraints first")
    if getattr(system, "velocity_constraints", None):
        raise ValueError("normal_modes treats holonomic systems only: a system with velocity_constraints "
                         "(non-holonomic) has no Lagrangian in independent coordinates; linearise its "
                         "equations of motion instead")
    if system.dissipation != 0 or system.forces:
        raise ValueError("normal_modes treats the conservative Lagrangian only: leave out dissipation and forces")


def normal_modes(system, equilibrium, parameter_values: Mapping | None = None):
    """Normal modes of a :class:`~mechanics.LagrangianSystem` about an equilibrium at rest.

    Parameters
    ----------
    system : LagrangianSystem
        Without constraints, dissipation or forces, and with ``L`` not depending explicitly on
        ``t`` (decided after simplification, :attr:`~mechanics.LagrangianSystem.explicit_time_dependence`).
    equilibrium : mapping or sequence
        ``{coordinate: value}`` (keys the coordinates or their names) or the values in
        coordinate order (rad for angles). Values may be sympy expressions in parameters
        (``theta0``, ``ell**2/(m k)``): the result is then symbolic.
    parameter_values : mapping or None
        Value of every parameter of ``L``, keyed by symbol or name: numbers give the numeric
        :class:`NormalModes`. ``None`` (or sympy expressions among the values, such as
        ``{omega: sp.sqrt(g/(R*sp.cos(theta0)))}``) gives the closed form,
        :class:`SymbolicNormalModes`, with the parameters not given left as symbols. A system
        without parameters and a numeric equilibrium gives numeric modes either way.

    Returns
    -------
    NormalModes or SymbolicNormalModes

    Raises
    ------
    ValueError
        If the point is not an equilibrium (the message gives the generalised force
        ``-dU/dq`` there: a residual that is not a round-off residue of the terms it is made
        of; symbolically, one that does not vanish for all parameter values), a parameter has
        no value (numeric case), the mass matrix is not positive definite there, or the system
        has constraints, dissipation, forces or an explicit time dependence.

    Notes
    -----
    The tests are scale-free. The equilibrium test compares ``dU/dq_i`` at the point with its
    rounding magnitude (:mod:`mechanics._scales`: the sizes of the terms it is a sum of, and
    the change a displacement of each coordinate by its own scale, 1 rad for an angle, would
    make); it refuses a residual larger than ``1e-9`` of that. An ``omega^2`` within ``1e-10`` of
    the scale of ``M^{-1} K`` (built from the magnitudes of the entries of ``K``) is a zero mode,
    set to exactly 0 and listed in ``zero_modes``; only a clearly negative ``omega^2`` is an
    instability. Zero modes are neutral in the linear approximation and decide nothing about
    nonlinear stability.

    Terms of ``L`` linear in the velocities, ``b(q) . q'``, give the gyroscopic matrix
    ``G_ij = db_i/dq_j - db_j/dq_i`` at the equilibrium (a velocity-linear term that is a total
    time derivative has none, and changes nothing). When ``G != 0`` (each entry compared with the
    rounding magnitude of its two terms), the modes solve ``(lambda^2 M + lambda G + K) s = 0``
    through the ``2n`` first-order companion form of the problem in the coordinates
    ``z = C^T x`` (``M = C C^T``) and the time scaled by the system's frequency scale ``omega_s``
    (the largest of the square root of the scale of ``M^{-1} K``, of the scale of ``M^{-1} G``, and
    of the largest ``|lambda|``). The ``2n`` eigenvalues come in pairs ``+-lambda``; each mode
    keeps the one with ``Im lambda > 0`` and has ``omega^2 = -lambda^2``. A mode is stable when
    ``|Re lambda| <= 1e-8 omega_s`` (then ``lambda`` is set to ``i |Im lambda|``), a zero mode when
    ``|omega^2| <= 1e-10`` of the scale of ``M^{-1} K`` or ``|lambda| <= 1e-7 omega_s`` (so a mode slower
    than ``1e-7`` of the fastest scale of the system counts as neutral; an electron's magnetron
    mode in a Penning trap, ``~2e-6`` of its cyclotron frequency, is resolved). The minimum criterion (stable where ``U`` is minimal) holds
    without gyroscopic terms only: with them a maximum of ``U`` can be stable (the sleeping top),
    and it is not stable against dissipation.

    Linear stability at a gyroscopic equilibrium is spectral: at a collision of two modes (the
    sleeping top at its critical spin) the eigenvalues are double and the linear motion grows
    like ``t``; there the test ``|Re lambda| <= 1e-8 omega_s`` decides on round-off, so a
    threshold is located by bisection from either side (the error in ``Re lambda`` near it is
    of order ``sqrt(1e-16)`` of ``omega_s``).

    Examples
    --------
    A pendulum (``theta`` from the downward vertical), numerically and in closed form:

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, normal_modes
    >>> t, m, g, l = sp.symbols("t m g l", positive=True)
    >>> th = sp.Function("theta")(t)
    >>> S = LagrangianSystem(m * l**2 * th.diff(t)**2 / 2 + m * g * l * sp.cos(th), [th], t)
    >>> normal_modes(S, [0.0], {"m": 1e-9, "g": 9.81, "l": 0.01}).frequencies.round(4)
    array([31.3209])
    >>> normal_modes(S, [sp.pi]).omega_squared
    [-g/l]

    A Foucault pendulum (length ``l``, small ``x``, ``y``) under a vertical component ``Omega_z``
    of the Earth's rotation: two circular modes at ``sqrt(g/l + Omega_z^2) -+ Omega_z``:

    >>> x, y = sp.Function("x")(t), sp.Function("y")(t)
    >>> Wz = sp.Symbol("Omega_z", positive=True)
    >>> L = (x.diff(t)**2 + y.diff(t)**2) / 2 + Wz * (x * y.diff(t) - y * x.diff(t)) - g / l * (x**2 + y**2) / 2
    >>> fm = normal_modes(LagrangianSystem(L, [x, y], t), [0.0, 0.0], {"g": 9.81, "l": 67.0, "Omega_z": 5.7e-5})
    >>> (fm.frequencies - (9.81 / 67.0 + 5.7e-5**2)**0.5).round(9), fm.stable
    (array([-5.7e-05,  5.7e-05]), True)
    >>> normal_modes(S, [1.0], {"m": 1e-9, "g": 9.81, "l": 0.01})
    Traceback (most recent call last):
    ...
    ValueError: the point {'theta(t)': 1.0} is not an equilibrium: the generalised force -dU/dq there is (theta(t): -8.25483e-11), not 0 (the residual is 0.18 of the size of the terms it is made of)
    """
    _check_system(system)
    q0 = _equilibrium_exprs(system, equilibrium)
    symbolic = any(not e.is_number for e in q0)
    if parameter_values is None:
        symbolic = symbolic or bool(system.parameters)
    elif not isinstance(parameter_values, Mapping):
        raise ValueError(f"parameter_values must be a mapping parameter -> value, got {parameter_values!r}")
    else:
        symbolic = symbolic or any(not sp.sympify(v).is_number for v in parameter_values.values()
                                   if isinstance(v, sp.Basic))
    if symbolic:
        return _symbolic_modes(system, q0, _symbolic_parameters(system, parameter_values))
    return _numeric_modes(system, np.array([float(e) for e in q0]), parameter_values or {})


def _numeric_modes(system, q0, parameter_values) -> NormalModes:
    from ._common import _match_parameters

    subs = _match_parameters(system.parameters, parameter_values)
    U, grad, K_sym, M_sym, G_sym, angles = _linearisation(system)
    q = system._q
    n = len(q)
    at = {**dict(zip(q, map(float, q0))), **{k: float(v) for k, v in subs.items()}}
    # the natural scale of each coordinate: 1 rad for an angle, else its own size
    mags = {qi: (max(abs(v), 1.0) if angle else abs(v)) for qi, v, angle in zip(q, q0, angles)}

    def vm(expr):
        return value_and_magnitude(expr, at, mags)

    F = [vm(gi) for gi in grad]
    force = -np.array([f[0].real for f in F])
    if not all(np.isfinite(f[0]) for f in F):
        raise ValueError(f"the generalised force is not finite at {q0}: a coordinate singularity")
    bad = [i for i, (v, m) in enumerate(F) if not is_roundoff(v, m, EQUILIBRIUM_RTOL)]
    if bad:
        names = ", ".join(f"{c}: {f:.6g}" for c, f in zip(system.coordinates, force))
        ratio = max(abs(F[i][0]) / F[i][1] for i in bad)
        raise ValueError(f"the point {dict(zip(map(str, system.coordinates), q0.tolist()))} is not an equilibrium: "
                         f"the generalised force -dU/dq there is ({names}), not 0 (the residual is {ratio:.2g} "
                         "of the size of the terms it is made of)")
    KV = [[vm(K_sym[i, j]) for j in range(n)] for i in range(n)]
    K = np.array([[KV[i][j][0].real for j in range(n)] for i in range(n)])
    Kmag = np.array([[KV[i][j][1] for j in range(n)] for i in range(n)])
    M = np.array([[vm(M_sym[i, j])[0].real for j in range(n)] for i in range(n)])
    if not np.all(np.isfinite(M)) or not np.all(np.isfinite(K)):
        raise ValueError(f"M or K is not finite at {q0}: a coordinate singularity")
    gyro = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            (v1, m1), (v2, m2) = vm(G_sym[i][j][0]), vm(G_sym[i][j][1])
            if not is_roundoff(v1 - v2, m1 + m2, ROUNDOFF):
                gyro[i, j], gyro[j, i] = (v1 - v2).real, (v2 - v1).real
    K = (K + K.T) / 2
    if np.any(gyro):
        return _gyroscopic_modes(system, q0, M, K, Kmag, gyro)
    try:
        w2, S = scipy.linalg.eigh(K, M)
    except np.linalg.LinAlgError:
        raise ValueError(f"the mass matrix at the equilibrium is not positive definite: M = {M}") from None
    d = np.sqrt(np.abs(np.diag(M)))
    scale = max(float(np.abs(w2).max()), float((np.maximum(Kmag, Kmag.T) / np.outer(d, d)).max()))
    zero = tuple(int(k) for k in np.flatnonzero(np.abs(w2) <= ZERO_MODE_RTOL * scale))
    w2 = w2.copy()
    w2[list(zero)] = 0.0
    for k in range(n):  # a deterministic sign: the largest entry of each shape positive
        j = np.argmax(np.abs(S[:, k]))
        if S[j, k] < 0:
            S[:, k] = -S[:, k]
    return NormalModes(omega_squared=w2, shapes=S, mass_matrix=M, stiffness_matrix=K, equilibrium=q0,
                       coordinates=list(system.coordinates), zero_modes=zero)


def _gyroscopic_modes(system, q0, M, K, Kmag, G) -> NormalModes:
    """Modes of ``M x'' + G x' + K x = 0`` from the companion form of the whitened, scaled problem."""
    n = len(q0)
    try:
        C = np.linalg.cholesky((M + M.T) / 2)
    except np.linalg.LinAlgError:
        raise ValueError(f"the mass matrix at the equilibrium is not positive definite: M = {M}") from None
    Ci = scipy.linalg.solve_triangular(C, np.eye(n), lower=True)
    Kt, Gt = Ci @ K @ Ci.T, Ci @ G @ Ci.T  # z = C^T x: z'' + Gt z' + Kt z = 0, Gt antisymmetric
    Gt = (Gt - Gt.T) / 2
    d = np.sqrt(np.abs(np.diag(M)))
    dd = np.outer(d, d)
    kscale = max(float((np.maximum(Kmag, Kmag.T) / dd).max()), float(np.abs(np.linalg.eigvalsh((Kt + Kt.T) / 2)).max()))
    ws = max(float(np.sqrt(kscale)), float(np.abs(G / dd).max()))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Kt / ws ** 2, -Gt / ws]])
    mu, V = scipy.linalg.eig(A)
    lam_all = mu * ws
    ws = max(ws, float(np.abs(lam_all).max()))
    w2_all = -lam_all ** 2
    # each omega^2 comes twice (lambda and -lambda): pair the nearest, keep the lambda with Im > 0
    left, pairs = list(range(2 * n)), []
    while left:
        i = left.pop(0)
        j = min(left, key=lambda k: abs(w2_all[k] - w2_all[i]))
        left.remove(j)
        pairs.append(max((i, j), key=lambda k: (round(lam_all[k].imag / ws, 12), lam_all[k].real)))
    lam = lam_all[pairs]
    Z = V[:n, pairs]
    tol = STABILITY_RTOL * ws
    w2 = np.empty(n, dtype=complex)
    for k, lk in enumerate(lam):
        if abs(lk) ** 2 <= ZERO_MODE_RTOL * kscale or abs(lk) <= ZERO_LAMBDA_RTOL * ws:
            lam[k], w2[k] = 0j, 0j
        elif abs(lk.real) <= tol:
            lam[k] = 1j * abs(lk.imag)
            w2[k] = lk.imag ** 2
        elif abs(lk.imag) <= tol:
            lam[k] = abs(lk.real) + 0j
            w2[k] = -lk.real ** 2
        else:
            w2[k] = -lk ** 2
    order = sorted(range(n), key=lambda k: (w2[k].real, w2[k].imag))
    lam, w2, Z = lam[order], w2[order], Z[:, order]
    S = scipy.linalg.solve_triangular(C.T, Z, lower=False)  # x = C^{-T} z
    complex_shapes = False
    for k in range(n):
        s = S[:, k]
        s = s / np.sqrt(np.real(np.conj(s) @ M @ s))
        a = np.abs(s)
        j = int(np.flatnonzero(a >= (1 - 1e-9) * a.max())[0])  # the first of the largest entries
        s = s * (a[j] / s[j])
        re, im = s.real.copy(), s.imag.copy()
        re[np.abs(re) <= 1e-12 * a.max()] = 0.0
        im[np.abs(im) <= 1e-12 * a.max()] = 0.0
        s = re + 1j * im
        if np.abs(s.imag).max() <= 1e-12 * a.max():
            s = s.real + 0j
        else:
            complex_shapes = True
        S[:, k] = s
    zero = tuple(k for k in range(n) if w2[k] == 0)
    omega_squared = w2.real.copy() if not np.any(w2.imag) else w2
    return NormalModes(omega_squared=omega_squared, shapes=S if complex_shapes else S.real.copy(),
                       mass_matrix=M, stiffness_matrix=K, equilibrium=q0,
                       coordinates=list(system.coordinates), zero_modes=zero, gyroscopic_matrix=G,
                       eigenvalues=lam)


# -- closed form ----------------------------------------------------------------------------------
def _tidy(e, max_ops: int = 300):
    """Bounded tidy-up of a matrix entry or root (``cancel`` and ``factor``; no ``simplify``)."""
    e = sp.sympify(e)
    if e.is_number or sp.count_ops(e) > max_ops:
        return e
    return sp.factor(sp.cancel(e))


def _symbolic_modes(system, q0, pexprs) -> SymbolicNormalModes:
    U, grad, K_sym, M_sym, G_sym, _ = _linearisation(system)
    q = system._q
    n = len(q)
    at = {**dict(zip(q, q0)), **pexprs}

    def ev(expr):
        return sp.sympify(expr).xreplace(at)

    for i, gi in enumerate(grad):
        r = ev(gi)
        if not vanishes_identically(r):
            raise ValueError(
                f"the point {dict(zip(map(str, system.coordinates), q0))} is not an equilibrium for all values "
                f"of the parameters: the generalised force -dU/d{system.coordinates[i]} there is {-_tidy(r)}, not 0 "
                "(give the equilibrium as a solution of dU/dq = 0, or express a parameter through it in "
                "parameter_values)")
    G = sp.zeros(n, n)
    for i in range(n):
        for j in range(i + 1, n):
            gij = ev(G_sym[i][j][0] - G_sym[i][j][1])
            if not vanishes_identically(gij):
                G[i, j] = _tidy(gij)
                G[j, i] = -G[i, j]
    M = sp.Matrix(n, n, lambda i, j: _tidy(ev(M_sym[i, j])))
    K = sp.Matrix(n, n, lambda i, j: _tidy(ev(K_sym[i, j])))
    if any(e.has(sp.nan, sp.zoo, sp.oo, -sp.oo) for e in list(M) + list(K)):
        raise ValueError(f"M or K is not finite at {q0}: a coordinate singularity")
    if vanishes_identically(M.det()):
        raise ValueError(f"the mass matrix at the equilibrium is singular: M = {M}")
    w2 = sp.Symbol("omega_sq")
    roots, reason = None, None
    if n > 3:
        poly = None
        reason = f"{n} coordinates (closed forms are attempted for at most 3)"
    elif G == sp.zeros(n, n):
        poly = sp.factor((K - w2 * M).det(method="berkowitz"))
        roots, reason = _roots(poly, w2, n)
    else:
        poly = _gyroscopic_polynomial(M, G, K, w2)
        roots, reason = _roots(poly, w2, n)
    if roots is not None:
        roots = _sorted_roots(roots)
    return SymbolicNormalModes(system=system, mass_matrix=M, stiffness_matrix=K, equilibrium=q0,
                               parameter_exprs=pexprs, omega2=w2, characteristic_polynomial=poly,
                               roots=roots, reason=reason, gyroscopic_matrix=G)


def _gyroscopic_polynomial(M, G, K, w2):
    """``det(K - omega^2 M + i omega G)`` written in ``omega^2`` (it is even in ``omega``: the matrix is
    Hermitian for real ``omega`` and its transpose is the matrix at ``-omega``)."""
    om = sp.Dummy("omega")
    det = sp.expand((K - om ** 2 * M + sp.I * om * G).det(method="berkowitz"))
    P = sp.Poly(det, om)
    out = sp.Integer(0)
    for (k,), c in P.terms():
        if k % 2:
            if not vanishes_identically(c):
                raise ValueError(f"internal: det(K - omega^2 M + i omega G) has an odd term {c} omega^{k}")
            continue
        c = sp.expand(c)
        imag = c.coeff(sp.I)
        if not vanishes_identically(imag):
            raise ValueError(f"internal: det(K - omega^2 M + i omega G) has a complex coefficient {c}")
        out += sp.expand(c - sp.I * imag) * w2 ** (k // 2)
    return sp.factor(out)


def _roots(poly, w2, n):
    """Roots of the characteristic polynomial in ``w2`` from its factors of degree <= 2."""
    num = sp.together(poly).as_numer_denom()[0]
    _, factors = sp.factor_list(num)
    roots = []
    for f, mult in factors:
        if not f.has(w2):
            continue
        try:
            P = sp.Poly(f, w2)
        except sp.PolynomialError:
            return None, f"the characteristic polynomial is not polynomial in omega^2 ({f})"
        deg = P.degree()
        c = P.all_coeffs()
        if deg == 1:
            rs = [-c[1] / c[0]]
        elif deg == 2:
            a, b, cc = c
            disc = _tidy(b ** 2 - 4 * a * cc)
            rs = [(-b - sp.sqrt(disc)) / (2 * a), (-b + sp.sqrt(disc)) / (2 * a)]
        else:
            return None, (f"the characteristic polynomial det(K - omega^2 M) has an irreducible factor of degree "
                          f"{deg} in omega^2, whose roots have no readable closed form")
        roots += [_tidy(r) for r in rs] * mult
    if len(roots) != n:
        return None, f"found {len(roots)} roots of the characteristic polynomial for {n} coordinates"
    out = []
    for r in roots:
        out.append(sp.Integer(0) if vanishes_identically(r) else r)
    return out, None


def _sorted_roots(roots):
    syms = set()
    for r in roots:
        syms |= r.free_symbols
    point = sample_values(syms, n_points=1)[0]
    keys = []
    for r in roots:
        v, _ = value_and_magnitude(r, point)
        keys.append(v.real if np.isfinite(v) else np.inf)
    order = sorted(range(len(roots)), key=lambda i: (keys[i], str(roots[i])))
    return [roots[i] for i in order]
