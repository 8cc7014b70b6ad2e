"""Small oscillations about an equilibrium: linearisation and normal modes.

About a point ``q0`` at rest, with ``U(q) = -L(q, q' = 0)`` (the potential energy, including
a centrifugal term ``-T_0`` when the Lagrangian has one, as for a bead on a spinning hoop),
the linearised equations of motion of ``x = q - q0`` are

.. math:: M\\, \\ddot x + K x = 0, \\qquad M = \\partial^2 L/\\partial \\dot q^2 |_{q_0}, \\quad
          K = \\partial^2 U/\\partial q^2 |_{q_0},

and the normal modes solve the generalised eigenproblem :math:`K s = \\omega^2 M s`. The
equilibrium is stable when every :math:`\\omega^2 > 0`; a negative :math:`\\omega^2` is an
exponentially growing mode (rate :math:`\\sqrt{-\\omega^2}`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import scipy.linalg
import sympy as sp

__all__ = ["NormalModes", "normal_modes"]


@dataclass(frozen=True)
class NormalModes:
    """Normal modes of a Lagrangian system about an equilibrium at rest.

    Attributes
    ----------
    omega_squared : ndarray, shape (n,)
        Eigenvalues ``omega^2`` of ``K s = omega^2 M s`` in ascending order, in (rad/s)^2.
    shapes : ndarray, shape (n, n)
        Mode shapes as columns, in the order of ``omega_squared``, normalised so that
        ``S^T M S = 1`` (then ``S^T K S = diag(omega^2)``); the sign of each column is chosen
        so that its largest entry is positive.
    mass_matrix, stiffness_matrix : ndarray, shape (n, n)
        ``M`` and ``K`` at the equilibrium.
    equilibrium : ndarray, shape (n,)
        The equilibrium ``q0`` in coordinate order.
    coordinates : list
        The coordinates ``q_i(t)``.
    """

    omega_squared: np.ndarray
    shapes: np.ndarray
    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    equilibrium: np.ndarray
    coordinates: list = field(default_factory=list)

    @property
    def stable(self) -> bool:
        """True if every ``omega^2 >= 0`` (no exponentially growing mode)."""
        return bool(np.all(self.omega_squared >= 0))

    @property
    def frequencies(self) -> np.ndarray:
        """Angular frequencies ``omega = sqrt(omega^2)`` in rad/s, ascending.

        Raises
        ------
        ValueError
            If some ``omega^2 < 0`` (an unstable equilibrium); the message names the mode.
        """
        bad = np.flatnonzero(self.omega_squared < 0)
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"mode {i + 1} has omega^2 = {self.omega_squared[i]:.6g} < 0 (shape "
                f"{np.array2string(self.shapes[:, i], precision=4)}): the equilibrium is unstable along it, "
                f"small displacements grow like exp({np.sqrt(-self.omega_squared[i]):.6g} t); it has no frequency")
        return np.sqrt(self.omega_squared)

    @property
    def periods(self) -> np.ndarray:
        """Periods ``2 pi / omega`` in s (``inf`` for a zero frequency)."""
        w = self.frequencies
        with np.errstate(divide="ignore"):
            return np.where(w > 0, 2 * np.pi / np.where(w > 0, w, 1.0), np.inf)

    def modal_coordinates(self, y) -> tuple:
        """Modal amplitudes ``(a, a')`` of states ``y = (q, q')`` (``(2n,)`` or ``(2n, N)``):
        ``a = S^T M (q - q0)``, ``a' = S^T M q'``."""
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
        ``q = q0 + S a``. Returns states of shape ``(2n, N)`` for the times ``t``.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        a0, v0 = self.modal_coordinates(np.asarray(y0, dtype=float))
        a = np.empty((a0.size, t.size))
        v = np.empty_like(a)
        for k, w2 in enumerate(self.omega_squared):
            if abs(w2) < 1e-14 * max(1.0, np.abs(self.omega_squared).max()):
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
        return (f"NormalModes(omega_squared={np.array2string(self.omega_squared, precision=6)}, "
                f"equilibrium={np.array2string(self.equilibrium, precision=6)})")


def _equilibrium_values(system, equilibrium) -> np.ndarray:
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
        try:
            values = list(np.atleast_1d(np.asarray(equilibrium, dtype=float)))
        except (TypeError, ValueError):
            raise ValueError(f"equilibrium must be a mapping coordinate -> value or a sequence of "
                             f"{n} numbers, got {equilibrium!r}") from None
        if len(values) != n:
            raise ValueError(f"equilibrium must give {n} values (one per coordinate), got {len(values)}")
    try:
        q0 = np.array([float(v) for v in values])
    except (TypeError, ValueError):
        raise ValueError(f"equilibrium values must be real numbers, got {values!r}") from None
    if not np.all(np.isfinite(q0)):
        raise ValueError(f"equilibrium values must be finite, got {q0}")
    return q0


def normal_modes(system, equilibrium, parameter_values: Mapping | None = None) -> NormalModes:
    """Normal modes of a :class:`~mechanics.LagrangianSystem` about an equilibrium at rest.

    Parameters
    ----------
    system : LagrangianSystem
        Without constraints, dissipation or forces, and with ``L`` not depending on ``t``.
    equilibrium : mapping or sequence
        ``{coordinate: value}`` (keys the coordinates or their names) or the values in
        coordinate order (rad for angles).
    parameter_values : dict
        Value of every parameter of ``L``, keyed by symbol or name.

    Returns
    -------
    NormalModes

    Raises
    ------
    ValueError
        If the point is not an equilibrium (the message gives the generalised force
        ``-dU/dq`` there), a parameter has no value, ``L`` has terms linear in the velocities
        that act as gyroscopic (or magnetic) forces at the equilibrium, or the system has
        constraints, dissipation, forces or an explicit time dependence.
    """
    from ._common import _match_parameters

    if system.constraints:
        raise ValueError("normal_modes needs independent coordinates: eliminate the constraints first")
    if system.dissipation != 0 or system.forces:
        raise ValueError("normal_modes treats the conservative Lagrangian only: leave out dissipation and forces")
    if system.t in system._L_sym.free_symbols:
        raise ValueError("L depends explicitly on t: there is no equilibrium at rest to linearise about "
                         "(go to a frame in which L is time independent)")
    q0 = _equilibrium_values(system, equilibrium)
    subs = _match_parameters(system.parameters, parameter_values or {})
    q, u = system._q, system._u
    n = len(q)
    zero_u = {ui: 0 for ui in u}
    at = {s_: sp.Float(float(v), 17) for s_, v in {**dict(zip(q, q0)), **subs}.items()}
    U = -system._L_sym.xreplace(zero_u)
    grad = [sp.diff(U, qi) for qi in q]
    K_sym = sp.Matrix(n, n, lambda i, j: sp.diff(grad[i], q[j]))
    M_sym = system._mass_sym.xreplace(zero_u)

    def num(expr):
        v = complex(sp.sympify(sp.sympify(expr).xreplace(at)).evalf())
        return v.real

    force = -np.array([num(gi) for gi in grad])
    K = np.array([[num(K_sym[i, j]) for j in range(n)] for i in range(n)])
    M = np.array([[num(M_sym[i, j]) for j in range(n)] for i in range(n)])
    scale = max(1.0, np.abs(K).max() * max(1.0, np.abs(q0).max()))
    if np.abs(force).max() > 1e-9 * scale:
        names = ", ".join(f"{c}: {f:.6g}" for c, f in zip(system.coordinates, force))
        raise ValueError(f"the point {dict(zip(map(str, system.coordinates), q0))} is not an equilibrium: "
                         f"the generalised force -dU/dq there is ({names}), not 0")
    # gyroscopic terms: L1 = b(q) . q' gives G_ij = db_i/dq_j - db_j/dq_i in M x'' + G x' + K x = 0
    b = [d.xreplace(zero_u) for d in system._dLdu]
    Gyr = np.array([[num(sp.diff(b[i], q[j]) - sp.diff(b[j], q[i])) for j in range(n)] for i in range(n)])
    if np.abs(Gyr).max() > 1e-12 * max(1.0, np.abs(M).max(), np.abs(K).max()):
        raise ValueError(
            "L has terms linear in the velocities that act as gyroscopic (or magnetic) forces at this point "
            f"(antisymmetric matrix G = {np.array2string(Gyr, precision=4)} in M x'' + G x' + K x = 0): "
            "the modes then solve a quadratic eigenproblem, which normal_modes does not treat; "
            "eliminate the cyclic coordinates first (Routh's procedure: the effective potential)")
    if not np.all(np.isfinite(M)) or not np.all(np.isfinite(K)):
        raise ValueError(f"M or K is not finite at {q0}: a coordinate singularity")
    try:
        w2, S = scipy.linalg.eigh(K, M)
    except np.linalg.LinAlgError:
        raise ValueError(f"the mass matrix at the equilibrium is not positive definite: M = {M}") from None
    for k in range(n):  # a deterministic sign: the largest entry of each shape positive
        j = np.argmax(np.abs(S[:, k]))
        if S[j, k] < 0:
            S[:, k] = -S[:, k]
    return NormalModes(omega_squared=w2, shapes=S, mass_matrix=M, stiffness_matrix=K, equilibrium=q0,
                       coordinates=list(system.coordinates))
