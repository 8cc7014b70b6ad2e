"""The symbolic Euler-Lagrange engine.

A Lagrangian is a sympy expression in generalised coordinates ``q_i(t)`` (sympy
functions of the time symbol ``t``), their first derivatives and parameters.
:class:`LagrangianSystem` derives the equations of motion in mass-matrix form

.. math:: M(q, t)\\, \\ddot q = F(q, \\dot q, t) + G(q, t)^T \\lambda,

with :math:`M_{ij} = \\partial^2 L / \\partial \\dot q_i \\partial \\dot q_j` and
:math:`F_i = \\partial L/\\partial q_i - \\sum_j (\\partial^2 L/\\partial \\dot q_i \\partial q_j)\\,\\dot q_j
- \\partial^2 L/\\partial \\dot q_i \\partial t - \\partial R/\\partial \\dot q_i + Q_i`
(``R`` a Rayleigh dissipation function, ``Q_i`` given generalised forces), and for
holonomic constraints :math:`g_k(q, t) = 0` the Jacobian :math:`G_{ki} = \\partial g_k/\\partial q_i`
and the Lagrange multipliers :math:`\\lambda_k(t)` (the generalised constraint force is
:math:`G^T \\lambda`). It finds the cyclic coordinates and their conserved momenta
(Noether), the energy function and its rate of change, the Hamiltonian
(:meth:`LagrangianSystem.hamiltonian`), the normal modes about an equilibrium
(:meth:`LagrangianSystem.normal_modes`), and compiles all of it to numeric code
(common-subexpression elimination, a numeric linear solve of ``M qddot = F``; no
symbolic inverse, no ``simplify``).

State convention of the numeric system: ``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)``.
"""

from __future__ import annotations

from functools import cached_property
from typing import Mapping, Sequence

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

from ._compiled import CompiledRHS
from ._validation import finite
from .integrate import Trajectory, simulate as _simulate

__all__ = ["euler_lagrange", "LagrangianSystem", "NumericLagrangianSystem"]

#: Default Baumgarte rate (1/s) of the constraint stabilisation, see :meth:`LagrangianSystem.to_numeric`.
DEFAULT_BAUMGARTE = 10.0


def _check_coordinates(coordinates, t) -> list:
    if not isinstance(t, sp.Symbol):
        raise ValueError(f"t must be a sympy Symbol, got {t!r}")
    if isinstance(coordinates, sp.Basic):
        coordinates = [coordinates]
    coords = list(coordinates)
    if not coords:
        raise ValueError("coordinates must name at least one generalised coordinate")
    for q in coords:
        if not (isinstance(q, AppliedUndef) and q.args == (t,)):
            raise ValueError(
                f"coordinate {q!r} is not a function of t alone; use sympy.Function('q')({t}) "
                "or sympy.physics.mechanics.dynamicsymbols")
    if len(set(coords)) != len(coords):
        raise ValueError("coordinates must be distinct")
    return coords


def _check_lagrangian(L, coords, t, *, strict: bool, name: str = "L"):
    """Sympify ``L`` and reject what the Euler-Lagrange machinery cannot treat.

    Always: second or higher time derivatives of anything (the equations would need
    Ostrogradsky's form). With ``strict`` (numeric code needs it): undefined functions
    of ``t`` that are not among the coordinates (a prescribed motion must be written as
    an explicit expression in ``t``). ``name`` names the expression in the messages.
    """
    what = "a Lagrangian" if name == "L" else f"{name}"
    try:
        L = sp.sympify(L)
    except (sp.SympifyError, TypeError) as exc:
        raise ValueError(f"{name} must be a sympy expression, got {L!r}") from exc
    if not isinstance(L, sp.Expr):
        raise ValueError(f"{name} must be a sympy expression, got {L!r}")
    for d in L.atoms(sp.Derivative):
        if d.derivative_count > 1 or (isinstance(d.expr, AppliedUndef) and d.expr not in coords
                                       and strict):
            raise ValueError(
                f"{name} depends on {d}; {what} may depend on the coordinates, their first "
                "derivatives and t only (write prescribed motions as explicit expressions in t)")
    if strict:
        extra = sorted((f for f in L.atoms(AppliedUndef) if f not in coords), key=str)
        if extra:
            raise ValueError(
                f"{name} depends on {', '.join(map(str, extra))}, which are not among the coordinates "
                f"{[str(q) for q in coords]}; add them to the coordinates or replace them by "
                "explicit expressions in t")
    return L


def euler_lagrange(L, coordinates, t) -> list:
    """Euler-Lagrange equations ``d/dt(dL/dq') - dL/dq = 0``, one per coordinate.

    Parameters
    ----------
    L : sympy expression
        The Lagrangian, in the coordinates, their time derivatives, ``t`` and parameters.
    coordinates : sequence of sympy functions of ``t``
        The generalised coordinates ``q_i(t)``.
    t : sympy.Symbol
        The time symbol.

    Returns
    -------
    list of sympy.Eq
        ``Eq(d/dt(dL/dq_i') - dL/dq_i, 0)`` in the order of ``coordinates``.
    """
    coords = _check_coordinates(coordinates, t)
    L = _check_lagrangian(L, coords, t, strict=False)
    return [sp.Eq(sp.diff(sp.diff(L, q.diff(t)), t) - sp.diff(L, q), 0) for q in coords]


def _sample_points(rng, n_points, n_q, n_params):
    """Random states and parameter values for checks at sample points (seeded, reproducible)."""
    q = rng.uniform(-2.0, 2.0, size=(n_points, n_q))
    u = rng.uniform(-2.0, 2.0, size=(n_points, n_q))
    t = rng.uniform(0.0, 2.0, size=n_points)
    k = rng.uniform(0.3, 1.7, size=(n_points, n_params))
    return q, u, t, k


class LagrangianSystem:
    """Equations of motion, symmetries and numeric code of a Lagrangian.

    Parameters
    ----------
    L : sympy expression
        The Lagrangian ``L(q, q', t)``.
    coordinates : sequence of sympy functions of ``t``
        The generalised coordinates ``q_1(t), ..., q_n(t)``.
    t : sympy.Symbol
        The time symbol.
    constraints : sympy expression or sequence of them, optional
        Holonomic constraints ``g_k(q, t) = 0`` (an expression ``g_k``, or ``Eq(lhs, rhs)``
        meaning ``lhs - rhs = 0``). Each must involve the coordinates and none may involve
        the velocities. They are enforced by Lagrange multipliers ``lambda_k(t)``
        (:attr:`multipliers`); the generalised constraint force on ``q_i`` is
        ``sum_k lambda_k dg_k/dq_i``.
    dissipation : sympy expression, default 0
        A Rayleigh dissipation function ``R(q, q', t) >= 0``; each equation gains
        ``+ dR/dq'_i`` (for ``R = b q'^2 / 2`` the friction force ``-b q'``). A function that
        is negative somewhere is rejected (checked at sample points).
    forces : mapping, optional
        ``{coordinate: Q}``: generalised forces ``Q(t, q, q')`` not derived from ``L`` (a drive,
        a friction law that is not Rayleigh); the equation of that coordinate gains ``- Q``.

    Raises
    ------
    ValueError
        If a coordinate is not a function of ``t`` alone, the mass matrix
        ``d^2 L / dq'_i dq'_j`` is singular (the Lagrangian is not regular, so the
        accelerations are not determined by the equations), a constraint does not
        involve the coordinates, involves the velocities or depends on the others, or the
        dissipation function is negative.

    Notes
    -----
    Derived quantities are computed lazily and cached. The equations are

    ``d/dt(dL/dq'_i) - dL/dq_i + dR/dq'_i - Q_i - sum_k lambda_k dg_k/dq_i = 0``, ``g_k = 0``.

    The energy function is ``h = sum_i q_i' dL/dq_i' - L`` (:attr:`energy_function`); its rate
    of change along a motion is :attr:`energy_rate`,
    ``dh/dt = sum_i q'_i (Q_i - dR/dq'_i) - dL/dt|_explicit - sum_k lambda_k dg_k/dt|_explicit``;
    for ``R`` homogeneous of degree 2 in the velocities ``sum q' dR/dq' = 2 R``, so the
    dissipated power is ``2 R``. ``h`` is conserved when ``L`` and the constraints do not
    depend explicitly on ``t`` and there is no dissipation and no force (Noether's theorem for
    time translations).
    """

    def __init__(self, L, coordinates, t, *, constraints=(), dissipation=0, forces=None):
        self.t = t
        self.coordinates = _check_coordinates(coordinates, t)
        self.L = _check_lagrangian(L, self.coordinates, t, strict=True)
        self.velocities = [q.diff(t) for q in self.coordinates]
        n = len(self.coordinates)
        self._q = sp.symbols(f"_q0:{n}", real=True)
        self._u = sp.symbols(f"_u0:{n}", real=True)
        self._sym = {**dict(zip(self.velocities, self._u)), **dict(zip(self.coordinates, self._q))}
        self._unsym = {**dict(zip(self._q, self.coordinates)), **dict(zip(self._u, self.velocities))}
        self.constraints = self._check_constraints(constraints)
        self.dissipation = self._check_dissipation(dissipation)
        self.forces = self._check_forces(forces)
        self.multipliers = [sp.Function(f"lambda_{k + 1}")(t) for k in range(len(self.constraints))]
        self._check_regular()
        if self.constraints:
            self._check_constraint_rank()
        if self.dissipation != 0:
            self._check_dissipation_sign()

    # -- input checks ------------------------------------------------------------------------
    def _check_constraints(self, constraints) -> list:
        if constraints is None:
            return []
        if isinstance(constraints, (sp.Basic, int, float)):
            constraints = [constraints]
        out = []
        for k, g in enumerate(constraints):
            if isinstance(g, sp.Equality):
                g = g.lhs - g.rhs
            g = _check_lagrangian(g, self.coordinates, self.t, strict=True, name=f"constraint {k + 1}")
            gs = self._to_symbols(g)
            if gs.free_symbols & set(self._u):
                raise ValueError(
                    f"constraint {k + 1}, {g} = 0, depends on the velocities; only holonomic "
                    "constraints g(q, t) = 0 are supported")
            if not gs.free_symbols & set(self._q):
                raise ValueError(
                    f"constraint {k + 1}, {g} = 0, does not involve the coordinates "
                    f"{[str(q) for q in self.coordinates]}; a constraint must restrict the motion")
            out.append(g)
        if len(out) >= len(self.coordinates):
            raise ValueError(f"{len(out)} constraints on {len(self.coordinates)} coordinates leave no "
                             "freedom of motion; there must be fewer constraints than coordinates")
        return out

    def _check_dissipation(self, R):
        R = _check_lagrangian(R, self.coordinates, self.t, strict=True, name="dissipation")
        return R

    def _check_forces(self, forces) -> dict:
        if forces is None:
            return {}
        if not isinstance(forces, Mapping):
            raise ValueError(f"forces must be a mapping coordinate -> generalised force, got {forces!r}")
        by_name = {str(q.func): q for q in self.coordinates}
        out = {}
        for key, Q in forces.items():
            q = key if key in self.coordinates else by_name.get(str(key))
            if q is None:
                raise ValueError(f"forces: {key!r} is not one of the coordinates "
                                 f"{[str(c) for c in self.coordinates]}")
            if q in out:
                raise ValueError(f"forces: coordinate {q} is given twice")
            Q = _check_lagrangian(Q, self.coordinates, self.t, strict=True, name=f"force on {q}")
            if Q != 0:
                out[q] = Q
        return out

    def _check_constraint_rank(self):
        """Raise ValueError if the constraint Jacobian is rank deficient at generic points."""
        G = self._G_sym
        free = sorted(G.free_symbols, key=str)
        f = sp.lambdify(free, G, modules="numpy")
        rng = np.random.default_rng(20240608)
        m = G.shape[0]
        ranks = []
        for _ in range(3):
            with np.errstate(all="ignore"):
                Gn = np.asarray(f(*rng.uniform(0.3, 1.7, size=len(free))), dtype=float)
            if np.all(np.isfinite(Gn)):
                ranks.append(np.linalg.matrix_rank(Gn, tol=1e-10 * max(1.0, np.abs(Gn).max())))
        if ranks and max(ranks) < m:
            raise ValueError(
                f"the {m} constraints are not independent: their Jacobian dg_k/dq_i has rank "
                f"{max(ranks)} < {m} (remove the redundant ones)")

    def _check_dissipation_sign(self, values: dict | None = None):
        """Raise ValueError if ``R < 0`` at one of 200 sample states.

        Without ``values`` (at construction) the parameters are sampled in ``[0.3, 1.7]``, and
        the check is made only if every parameter of ``R`` is declared positive or nonnegative;
        :meth:`to_numeric` repeats it with the actual values.
        """
        R = self._R_sym
        params = sorted(R.free_symbols - set(self._q) - set(self._u) - {self.t}, key=str)
        if values is None and not all(p.is_nonnegative for p in params):
            return
        f = sp.lambdify((self._q, self._u, self.t, params), R, modules="numpy")
        rng = np.random.default_rng(20240609)
        qs, us, ts, ks = _sample_points(rng, 200, len(self._q), len(params))
        for i in range(len(ts)):
            k = ks[i] if values is None else [values[p] for p in params]
            with np.errstate(all="ignore"):
                r = complex(f(qs[i], us[i], ts[i], k))
            if np.isfinite(r) and (r.real < -1e-12 * (1.0 + abs(r)) or abs(r.imag) > 1e-12 * (1 + abs(r))):
                where = ", ".join(f"{q} = {v:.3g}" for q, v in zip(self.coordinates, qs[i]))
                where += ", " + ", ".join(f"{v} = {x:.3g}" for v, x in zip(self.velocities, us[i]))
                raise ValueError(
                    f"dissipation function R = {self.dissipation} is negative (R = {r.real:.4g} at {where}"
                    + (f", parameters {dict(zip(map(str, params), np.round(k, 3)))}" if params else "")
                    + "); a Rayleigh function must satisfy R >= 0 (friction removes energy)")

    # -- plain-symbol form -------------------------------------------------------------------
    def _to_symbols(self, expr):
        """Replace q_i'(t) and q_i(t) by plain symbols (derivatives as whole nodes first)."""
        return sp.sympify(expr).xreplace(self._sym)

    def _from_symbols(self, expr):
        return sp.sympify(expr).xreplace(self._unsym)

    @cached_property
    def _L_sym(self):
        return self._to_symbols(self.L)

    @cached_property
    def _R_sym(self):
        return self._to_symbols(self.dissipation)

    @cached_property
    def _dLdu(self) -> list:
        return [sp.diff(self._L_sym, u) for u in self._u]

    @cached_property
    def _mass_sym(self) -> sp.Matrix:
        dLdu, u, n = self._dLdu, self._u, len(self._u)
        return sp.Matrix(n, n, lambda i, j: sp.diff(dLdu[i], u[j]))

    @cached_property
    def _conservative_force_sym(self) -> sp.Matrix:
        L, q, u, t = self._L_sym, self._q, self._u, self.t
        rows = []
        for i in range(len(q)):
            dLdu = self._dLdu[i]
            rows.append(sp.diff(L, q[i]) - sum(sp.diff(dLdu, q[j]) * u[j] for j in range(len(q)))
                        - sp.diff(dLdu, t))
        return sp.Matrix(rows)

    @cached_property
    def _Q_sym(self) -> sp.Matrix:
        """Generalised non-conservative forces ``Q_i - dR/dq'_i`` (symbols)."""
        R = self._R_sym
        return sp.Matrix([self._to_symbols(self.forces.get(q, 0)) - sp.diff(R, u)
                          for q, u in zip(self.coordinates, self._u)])

    @cached_property
    def _force_sym(self) -> sp.Matrix:
        F = self._conservative_force_sym
        if self.dissipation == 0 and not self.forces:
            return F
        return F + self._Q_sym

    @cached_property
    def _g_sym(self) -> sp.Matrix:
        return sp.Matrix([self._to_symbols(g) for g in self.constraints])

    @cached_property
    def _G_sym(self) -> sp.Matrix:
        return self._g_sym.jacobian(sp.Matrix(self._q))

    @cached_property
    def _gdot_sym(self) -> sp.Matrix:
        return self._G_sym * sp.Matrix(self._u) + sp.diff(self._g_sym, self.t)

    @cached_property
    def _gamma_sym(self) -> sp.Matrix:
        """``gamma`` with ``G q'' = gamma`` (the constraints differentiated twice in time)."""
        gd = self._gdot_sym
        return -(gd.jacobian(sp.Matrix(self._q)) * sp.Matrix(self._u) + sp.diff(gd, self.t))

    def _augmented_sym(self, alpha=0):
        """``(A, b)`` with ``A (q'', lambda) = b``: ``[[M, -G^T], [G, 0]]`` and
        ``(F, gamma - 2 alpha g' - alpha^2 g)`` (Baumgarte stabilisation with rate ``alpha``)."""
        M, F = self._mass_sym, self._force_sym
        if not self.constraints:
            return M, F
        G, m, n = self._G_sym, len(self.constraints), len(self._q)
        A = sp.zeros(n + m, n + m)
        A[:n, :n] = M
        A[:n, n:] = -G.T
        A[n:, :n] = G
        b = sp.Matrix.vstack(F, self._gamma_sym - 2 * alpha * self._gdot_sym - alpha ** 2 * self._g_sym)
        return A, b

    def _check_regular(self):
        """Raise ValueError if the mass matrix is singular at generic points."""
        M = self._mass_sym
        free = sorted(M.free_symbols, key=str)
        rng = np.random.default_rng(20240607)
        n = M.shape[0]
        f = sp.lambdify(free, M, modules="numpy") if free else None
        ranks = []
        for _ in range(3):
            vals = rng.uniform(0.3, 1.7, size=len(free))
            with np.errstate(all="ignore"):
                Mn = np.asarray(f(*vals) if f else M, dtype=complex)
            if not np.all(np.isfinite(Mn)):
                continue
            ranks.append(np.linalg.matrix_rank(Mn, tol=1e-10 * max(1.0, np.abs(Mn).max())))
        if ranks and max(ranks) < n:
            raise ValueError(
                "singular Lagrangian: the mass matrix d^2L/dq'_i dq'_j has rank "
                f"{max(ranks)} < {n}, so the Euler-Lagrange equations do not determine all "
                "accelerations (is a velocity missing from the kinetic energy?)")

    # -- public symbolic results -------------------------------------------------------------
    @cached_property
    def equations(self) -> list:
        """Equations of motion, one ``sympy.Eq(..., 0)`` per coordinate, then one per constraint.

        ``d/dt(dL/dq'_i) - dL/dq_i + dR/dq'_i - Q_i - sum_k lambda_k dg_k/dq_i = 0`` for each
        coordinate (just :func:`euler_lagrange` without constraints, dissipation and forces),
        followed by ``g_k = 0``.
        """
        base = euler_lagrange(self.L, self.coordinates, self.t)
        if not self.constraints and self.dissipation == 0 and not self.forces:
            return base
        out = []
        for i, (eq, q, v) in enumerate(zip(base, self.coordinates, self.velocities)):
            extra = sp.diff(self.dissipation, v) - self.forces.get(q, 0)
            extra -= sum(lam * sp.diff(g, q) for lam, g in zip(self.multipliers, self.constraints))
            out.append(sp.Eq(eq.lhs + extra, 0) if extra != 0 else eq)
        return out + [sp.Eq(g, 0) for g in self.constraints]

    @cached_property
    def mass_matrix(self) -> sp.Matrix:
        """``M(q, t)`` with ``M_ij = d^2 L / dq'_i dq'_j`` (the equations are ``M q'' = F + G^T lambda``)."""
        return self._from_symbols(self._mass_sym)

    @cached_property
    def forcing(self) -> sp.Matrix:
        """``F(q, q', t)``, the right-hand side of ``M q'' = F`` (``+ G^T lambda`` with constraints),
        including ``- dR/dq'`` and the given forces."""
        return self._from_symbols(self._force_sym)

    @cached_property
    def constraint_jacobian(self) -> sp.Matrix:
        """``G`` with ``G_ki = dg_k/dq_i`` (one row per constraint; empty without constraints)."""
        return self._from_symbols(self._G_sym) if self.constraints else sp.zeros(0, len(self.coordinates))

    @cached_property
    def _solution_sym(self):
        A, b = self._augmented_sym(0)
        return A.LUsolve(b)

    @cached_property
    def accelerations(self) -> dict:
        """Dict ``q -> q''`` expression, from an LU solve of ``M q'' = F`` (with constraints, of the
        system augmented by ``G q'' = gamma``, the constraints differentiated twice; not simplified)."""
        sol = self._solution_sym
        return {q: self._from_symbols(sol[i]) for i, q in enumerate(self.coordinates)}

    @cached_property
    def multiplier_expressions(self) -> dict:
        """Dict ``lambda_k(t) -> expression in q, q', t`` (from the same LU solve as :attr:`accelerations`).

        The generalised constraint force is ``Q_i = sum_k lambda_k dg_k/dq_i``. Not simplified:
        ``sympy.simplify`` it, or substitute a parametrisation of the constraint surface.
        """
        n, sol = len(self.coordinates), self._solution_sym
        return {lam: self._from_symbols(sol[n + k]) for k, lam in enumerate(self.multipliers)}

    @cached_property
    def cyclic_coordinates(self) -> list:
        """Coordinates that do not appear in ``L`` (``dL/dq == 0``).

        Constraints, dissipation and forces are not looked at: a coordinate cyclic in ``L``
        has a conserved momentum only if they do not involve it either.
        """
        out = []
        for q, qs in zip(self.coordinates, self._q):
            d = sp.diff(self._L_sym, qs)
            if d == 0 or sp.expand(d) == 0:
                out.append(q)
        return out

    @cached_property
    def conserved_momenta(self) -> dict:
        """Dict cyclic coordinate ``q -> p_q = dL/dq'`` (conserved by Noether's theorem)."""
        return {q: sp.diff(self.L, q.diff(self.t)) for q in self.cyclic_coordinates}

    @cached_property
    def momenta(self) -> dict:
        """Dict ``q -> dL/dq'`` for every coordinate (the generalised momenta)."""
        return {q: sp.diff(self.L, q.diff(self.t)) for q in self.coordinates}

    @cached_property
    def energy_function(self):
        """``h = sum q' dL/dq' - L`` whether or not it is conserved (``dh/dt = -dL/dt`` partial)."""
        return sum(v * sp.diff(self.L, v) for v in self.velocities) - self.L

    @property
    def energy(self):
        """Energy function ``h = sum q' dL/dq' - L``, or ``None`` if ``L`` depends explicitly on ``t``.

        Dissipation, forces and constraints do not change it (they change its rate, see
        :attr:`energy_rate`).
        """
        if self.t in self._L_sym.free_symbols:
            return None
        return self.energy_function

    @cached_property
    def energy_rate(self):
        """``dh/dt`` along a motion, in ``q, q', t`` and the :attr:`multipliers`.

        ``sum_i q'_i (Q_i - dR/dq'_i) - dL/dt|_explicit - sum_k lambda_k dg_k/dt|_explicit``: the
        power of the given forces, minus the dissipated power (``2 R`` for ``R`` quadratic in the
        velocities), minus the explicit time dependence of ``L``, plus the power of moving
        constraints. Zero for a closed conservative system.
        """
        rate = sum(v * self._from_symbols(Qi) for v, Qi in zip(self.velocities, self._Q_sym))
        rate -= self._from_symbols(sp.diff(self._L_sym, self.t))
        for lam, g in zip(self.multipliers, self._g_sym):
            rate -= lam * self._from_symbols(sp.diff(g, self.t))
        return rate

    @property
    def parameters(self) -> set:
        """Free symbols of ``L``, the constraints, ``R`` and the forces other than ``t``
        (the values ``to_numeric`` needs)."""
        syms = set(self._L_sym.free_symbols) | self._R_sym.free_symbols
        for g in self._g_sym:
            syms |= g.free_symbols
        for Q in self._Q_sym:
            syms |= Q.free_symbols
        return syms - set(self._q) - set(self._u) - {self.t}

    # -- Hamiltonian and small oscillations ------------------------------------------------------
    def hamiltonian(self, momenta=None, *, simplify: bool = False):
        """The :class:`mechanics.hamiltonian.HamiltonianSystem` of ``L`` (Legendre transform).

        ``p_i = dL/dq'_i``, ``H = sum p_i q'_i - L`` in the coordinates and momenta (plain
        symbols named ``theta`` and ``p_theta`` after the coordinate ``theta(t)``). See
        :func:`mechanics.hamiltonian.legendre_transform`; ``ValueError`` for a singular mass
        matrix, or a system with constraints, dissipation or forces.
        """
        from .hamiltonian import legendre_transform
        return legendre_transform(self, momenta=momenta, simplify=simplify)

    def normal_modes(self, equilibrium, parameter_values=None):
        """Normal modes of small oscillations about an equilibrium at rest.

        See :func:`mechanics.small_oscillations.normal_modes`.
        """
        from .small_oscillations import normal_modes
        return normal_modes(self, equilibrium, parameter_values)

    # -- numeric -----------------------------------------------------------------------------
    def to_numeric(self, parameter_values: Mapping | None = None, *,
                   baumgarte: float = DEFAULT_BAUMGARTE, _reference: str = "plain") -> "NumericLagrangianSystem":
        """Compile to numeric ``rhs``, ``energy`` and ``simulate``.

        Parameters
        ----------
        parameter_values : dict
            Value of every parameter, keyed by sympy symbol or by its name.
        baumgarte : float, default 10
            Rate ``alpha`` (1/s) of the Baumgarte stabilisation of the constraints (unused
            without constraints): the constraints are enforced as
            ``g'' + 2 alpha g' + alpha^2 g = 0``, so round-off and truncation errors that move
            the state off the constraint surface decay like ``exp(-alpha t)`` instead of
            growing. ``0`` switches it off.
        _reference : {"plain", "numpy"}, default "plain"
            Private (the package's own systems pass ``"numpy"``): the path used while nothing
            is compiled. ``"plain"``: the generated source as plain Python, compiled in the
            background, never waited for. ``"numpy"``: ``numpy.linalg.solve`` of the lambdified
            mass matrix and forcing (the arithmetic of the book's stored numbers), compiled on
            the first call. The choice is this argument alone, never who calls.

        Returns
        -------
        NumericLagrangianSystem
            State ``y = (q_1..q_n, q'_1..q'_n)``.

        Raises
        ------
        ValueError
            If a parameter has no value, a value is not finite, a key is unknown, the
            dissipation function is negative for these values, ``baumgarte < 0``, or
            ``_reference`` is neither ``"plain"`` nor ``"numpy"``.

        Notes
        -----
        The numeric code is generated once per structure (the equations with the parameters
        as arguments), not per parameter set: a new ``to_numeric(other_values)`` of a system
        whose code is compiled, in this process or in the on-disk cache, runs compiled at its
        first call. A system met for the first time runs on the plain path while a separate
        process compiles its code (see :func:`mechanics.simulate`): no call waits for numba.

        Examples
        --------
        >>> import sympy as sp
        >>> t, k = sp.symbols("t k", positive=True)
        >>> x = sp.Function("x")(t)
        >>> spring = LagrangianSystem(x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t)
        >>> traj = spring.to_numeric({k: 4.0}).simulate([1.0, 0.0], (0.0, 1.0), t_eval=[1.0])
        >>> round(float(traj.y[0, -1]), 8) == round(float(np.cos(2.0)), 8)
        True
        """
        return NumericLagrangianSystem(self, parameter_values or {}, baumgarte=baumgarte, _reference=_reference)

    def __repr__(self) -> str:
        names = ", ".join(str(q.func) for q in self.coordinates)
        extra = f", constraints={len(self.constraints)}" if self.constraints else ""
        return f"LagrangianSystem(coordinates=[{names}]{extra})"


def _match_parameters(params: set, parameter_values: Mapping) -> dict:
    """``{symbol: float}`` from values keyed by symbol or by name (ValueError naming what is wrong)."""
    by_name = {}
    for p in params:
        by_name.setdefault(str(p), []).append(p)
    subs = {}
    for key, value in dict(parameter_values).items():
        # keyed by symbol or by name; a symbol whose assumptions differ from the
        # Lagrangian's (Symbol('m') vs Symbol('m', positive=True)) matches by name
        sym = key if isinstance(key, sp.Symbol) and key in params else None
        if sym is None:
            same = by_name.get(str(key), [])
            if len(same) > 1:
                raise ValueError(f"parameter name {str(key)!r} is ambiguous (symbols with different "
                                 "assumptions share it); key the value by the symbol itself")
            sym = same[0] if same else None
        if sym is None:
            raise ValueError(f"unknown parameter {key!r}; the Lagrangian's parameters are "
                             f"{sorted(map(str, params))}")
        if sym in subs:
            raise ValueError(f"parameter {key} is given twice")
        try:
            v = complex(value)
        except (TypeError, ValueError):
            raise ValueError(f"parameter {key} must be a real number, got {value!r}") from None
        if v.imag != 0:
            raise ValueError(f"parameter {key} must be real, got {value!r}")
        subs[sym] = finite(f"parameter {key}", v.real)
    missing = params - set(subs)
    if missing:
        raise ValueError(f"parameters left without values: {sorted(map(str, missing))}")
    return subs


class NumericLagrangianSystem:
    """Numeric form of a :class:`LagrangianSystem` with parameters substituted.

    State vector ``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)``.

    Attributes
    ----------
    system : LagrangianSystem
    n : int
        Number of coordinates (the state has ``2 n`` entries).
    m : int
        Number of constraints.
    baumgarte : float
        Rate (1/s) of the constraint stabilisation (see :meth:`LagrangianSystem.to_numeric`).
    """

    def __init__(self, system: LagrangianSystem, parameter_values: Mapping, *,
                 baumgarte: float = DEFAULT_BAUMGARTE, _reference: str = "plain"):
        if _reference not in ("plain", "numpy"):
            raise ValueError(f"_reference must be 'plain' or 'numpy', got {_reference!r}")
        self.system = system
        self.n = n = len(system.coordinates)
        self.m = len(system.constraints)
        self.baumgarte = finite("baumgarte", baumgarte)
        if self.baumgarte < 0:
            raise ValueError(f"baumgarte must be >= 0 (a rate in 1/s), got {baumgarte!r}")
        subs = _match_parameters(system.parameters, parameter_values)
        if system.dissipation != 0:
            system._check_dissipation_sign(subs)
        self.parameter_values = {str(k): v for k, v in subs.items()}
        # The numeric code takes the parameter values as arguments: it is generated once per
        # structure and shared by all parameter sets (and all systems with the same equations),
        # so a parameter sweep or a slider over a parameter compiles nothing new.
        self._code = code = _numeric_code(system)
        values = [subs[sym] for sym in code.params]
        if self.m:
            values.append(self.baumgarte)
        self._params = np.array(values, dtype=float)
        self._params_exact = self._params.copy()
        if self.m:
            self._params_exact[-1] = 0.0  # multipliers without the stabilisation terms
        self._plist = list(map(float, self._params))
        self._numpy_reference = _reference == "numpy"
        pv = tuple(self._params)
        self._rhs = CompiledRHS(self._rhs_reference, None,
                                (lambda: code.canonical(pv)) if code.canonical_possible else None,
                                params=self._params, background=not self._numpy_reference,
                                code=code.generated_rhs)

    # -- state checks -------------------------------------------------------------------------
    def _state(self, y, name="y") -> np.ndarray:
        n = self.n
        y = np.asarray(y, dtype=float)
        if y.shape != (2 * n,):
            raise ValueError(f"{name} must have shape ({2 * n},) = (q_1..q_n, q'_1..q'_n), got {y.shape}")
        return y

    def _states(self, y, name="y"):
        y = np.asarray(y, dtype=float)
        n = self.n
        if y.ndim == 0 or y.ndim > 2 or y.shape[0] != 2 * n:
            raise ValueError(f"{name} must have shape ({2 * n},) or ({2 * n}, N) = (q_1..q_n, q'_1..q'_n), "
                             f"got {y.shape}")
        return y

    def _solve(self, t, y, exact=False) -> list:
        """``(q'', lambda)`` at one state (ValueError at a singular matrix).

        Systems of the package: numpy (``lambdify`` of ``M`` and ``F``, ``numpy.linalg.solve``),
        the arithmetic the book's stored numbers were computed with. Systems defined by the
        user: the plain-Python form of the generated source (one CSE shared with the compiled
        code, so the first result does not pay for a second one).
        """
        p = self._plist if not exact else list(map(float, self._params_exact))
        if self._numpy_reference:
            N = self.n + self.m
            A, b = self._code.MF(t, y[:self.n], y[self.n:], p)
            A = np.asarray(A, dtype=float).reshape(N, N)
            b = np.asarray(b, dtype=float).reshape(N)
            try:
                return list(np.linalg.solve(A, b))
            except np.linalg.LinAlgError:
                raise ValueError(f"coordinate singularity: the mass matrix is singular at q = {y[:self.n]}") from None
        out = [0.0] * (self.n + self.m)
        try:
            self._code.plain_aux()(float(t), y.tolist(), out, p)
        except ZeroDivisionError:
            raise ValueError(f"coordinate singularity: the mass matrix is singular at q = {y[:self.n]}") from None
        except (OverflowError, ValueError):  # overflow or a math domain error: not finite
            out = [np.nan] * (self.n + self.m)
        return out

    def accelerations(self, t: float, y) -> np.ndarray:
        """``q''`` at state ``y`` from a numeric solve of ``M q'' = F`` (augmented by the constraints).

        Raises
        ------
        ValueError
            At a coordinate singularity (the mass matrix is singular at this state).
        """
        y = self._state(y)
        return np.array(self._solve(t, y)[:self.n])

    def _rhs_reference(self, t: float, y) -> np.ndarray:
        y = self._state(y)
        a = self._solve(t, y)
        return np.concatenate([y[self.n:], a[:self.n]])

    @property
    def rhs(self) -> CompiledRHS:
        """``rhs(t, y) -> dy/dt = (q', q'')`` for the state ``y = (q, q')``.

        A callable (plain reference implementation, :meth:`accelerations`) that also
        carries compiled code (:class:`mechanics._compiled.CompiledRHS`, built on first
        use): :func:`mechanics.integrate.simulate` then runs a compiled integrator.
        """
        return self._rhs

    def energy(self, y) -> np.ndarray:
        """Energy function ``h(q, q')`` at one state ``(2n,)`` or many ``(2n, N)``.

        Raises
        ------
        ValueError
            If the Lagrangian depends explicitly on time (no conserved energy function).
        """
        h = self._code.h
        if h is None:
            raise ValueError("the Lagrangian depends explicitly on t: no energy function is conserved")
        y = self._states(y)
        n = self.n
        val = h(y[:n], y[n:], tuple(self._params))
        return np.broadcast_to(np.asarray(val, dtype=float), y.shape[1:]).copy() if y.ndim > 1 else float(val)

    def _columns(self, trajectory_or_t, y=None):
        if y is None:
            traj = trajectory_or_t
            if not isinstance(traj, Trajectory):
                raise ValueError("pass a Trajectory, or times t and states y of shape (2n, N)")
            t, y = traj.t, traj.y
        else:
            y = self._states(y)
            t = np.asarray(trajectory_or_t, dtype=float)
            if y.ndim == 1:
                return np.atleast_1d(t).astype(float), y[:, None], True
        t = np.broadcast_to(np.asarray(t, dtype=float), y.shape[1:])
        return t, y, False

    def multiplier_values(self, trajectory, y=None) -> np.ndarray:
        """The Lagrange multipliers ``lambda_k`` at every sample, shape ``(m, N)``.

        Pass a :class:`~mechanics.Trajectory`, or times ``t`` and states ``y`` (``(2n,)`` or
        ``(2n, N)``). Computed from the equations of motion without the stabilisation terms.
        """
        if not self.m:
            raise ValueError("the system has no constraints, hence no multipliers")
        t, Y, single = self._columns(trajectory, y)
        out = np.empty((self.m, Y.shape[1]))
        for k in range(Y.shape[1]):
            out[:, k] = self._solve(t[k], Y[:, k], exact=True)[self.n:]
        return out[:, 0] if single else out

    def constraint_forces(self, trajectory, y=None) -> np.ndarray:
        """Generalised constraint forces ``Q_i = sum_k lambda_k dg_k/dq_i``, shape ``(n, N)``.

        Pass a :class:`~mechanics.Trajectory` (or times and states, as in :meth:`multiplier_values`).
        For Cartesian coordinates these are the Cartesian components of the constraint force
        (for the pendulum, the rod's pull on the bob).
        """
        t, Y, single = self._columns(trajectory, y)
        lam = self.multiplier_values(t, Y)
        J = self._evaluate(self._code.G, t, Y[:self.n])  # (m, n, N)
        out = np.einsum("kiN,kN->iN", J, lam)
        return out[:, 0] if single else out

    def constraint_residual(self, trajectory, y=None) -> tuple:
        """``(g, g')`` at every sample, each of shape ``(m, N)``: how far the states are from the
        constraint surface (zero for an exact motion)."""
        if not self.m:
            raise ValueError("the system has no constraints")
        t, Y, single = self._columns(trajectory, y)
        g, gd = self._code.g_gdot
        n = self.n
        G = self._evaluate(g, t, Y[:n])[:, 0, :]
        GD = self._evaluate(gd, t, Y[:n], Y[n:])[:, 0, :]
        return (G[:, 0], GD[:, 0]) if single else (G, GD)

    def consistent_state(self, y, t: float = 0.0) -> np.ndarray:
        """The state nearest to ``y`` on the constraint surface: ``g = 0`` and ``g' = 0``.

        The coordinates are corrected by Newton steps of least norm (``dq = -G^+ g``), then the
        velocities projected onto the tangent space (least-norm correction). Use it to build an
        initial state for :meth:`simulate` from approximate values.
        """
        y = self._state(y).copy()
        if not self.m:
            return y
        n = self.n
        g, gd = self._code.g_gdot
        G = self._code.G
        for _ in range(50):
            r = np.asarray(g(t, y[:n], self._params), dtype=float).reshape(self.m)
            if np.abs(r).max() < 1e-15 * (1 + np.abs(y[:n]).max()):
                break
            J = np.asarray(G(t, y[:n], self._params), dtype=float).reshape(self.m, n)
            y[:n] -= np.linalg.lstsq(J, r, rcond=None)[0]
        J = np.asarray(G(t, y[:n], self._params), dtype=float).reshape(self.m, n)
        r = np.asarray(gd(t, y[:n], y[n:], self._params), dtype=float).reshape(self.m)
        y[n:] -= np.linalg.lstsq(J, r, rcond=None)[0]
        return y

    def energy_rate(self, trajectory, y=None) -> np.ndarray:
        """``dh/dt`` (:attr:`LagrangianSystem.energy_rate`) at every sample, in W (J/s).

        Pass a :class:`~mechanics.Trajectory` (or times and states). Compare it with the
        numerical derivative of :meth:`energy` along a trajectory.
        """
        t, Y, single = self._columns(trajectory, y)
        f = self._code.energy_rate
        lam = self.multiplier_values(t, Y) if self.m else np.zeros((0, Y.shape[1]))
        n = self.n
        out = np.array([float(f(t[k], Y[:n, k], Y[n:, k], lam[:, k], self._params)) for k in range(Y.shape[1])])
        return out[0] if single else out

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (q, q')`` with :func:`mechanics.integrate.simulate`.

        With constraints, ``y0`` must satisfy ``g = 0`` and ``g' = 0`` (see
        :meth:`consistent_state`); the motion is integrated as an ODE in all ``n`` coordinates
        with the multipliers solved for at every step (constraints differentiated twice, with
        Baumgarte stabilisation), which keeps the constraint residual at the round-off level
        over long runs.

        Raises
        ------
        ValueError
            If ``y0`` has the wrong shape, or violates a constraint (the message gives the residual).
        """
        y0 = self._state(y0, "y0")
        if self.m and np.all(np.isfinite(y0)):
            t0 = float(t_span[0]) if np.ndim(t_span) == 1 and len(t_span) == 2 else 0.0
            g, gd = self.constraint_residual(np.array(t0), y0)
            n = self.n
            tol_g = 1e-10 * (1.0 + np.abs(y0[:n]).max())
            tol_gd = 1e-10 * (1.0 + np.abs(y0[n:]).max())
            if np.abs(g).max() > tol_g or np.abs(gd).max() > tol_gd:
                raise ValueError(
                    f"y0 violates the constraints: residual g = {np.array2string(g, precision=3)}, "
                    f"dg/dt = {np.array2string(gd, precision=3)} (allowed {tol_g:.1e}, {tol_gd:.1e}); "
                    "start on the constraint surface (NumericLagrangianSystem.consistent_state projects a state)")
        traj = _simulate(self.rhs, y0, t_span, t_eval=t_eval, **options)
        if self.m:
            y = self._project(traj.t, traj.y)
            traj = Trajectory(t=traj.t, y=y, nfev=traj.nfev, method=traj.method,
                              info={**traj.info, "projected": True})
        return traj

    def _evaluate(self, f, *args) -> np.ndarray:
        """Evaluate a lambdified matrix at many samples: array of shape (rows, cols, N)."""
        N = np.shape(args[-1])[-1]
        with np.errstate(all="ignore"):
            val = f(*args, self._params)
        if isinstance(val, np.ndarray) and val.dtype != object and val.ndim == 3 and val.shape[2] == N:
            return val.astype(float)
        rows = list(val)
        return np.array([[np.broadcast_to(np.asarray(e, dtype=float), (N,)) for e in row] for row in rows])

    def _project(self, t, Y, iterations: int = 2) -> np.ndarray:
        """Project samples onto ``g = 0`` (least-norm Newton steps) and then ``g' = 0``.

        The integrator's steps stay on the constraint surface (Baumgarte stabilisation), but
        samples interpolated between steps (``t_eval``) are off it by the interpolation error;
        this correction, of that size, puts them back.
        """
        n = self.n
        Y = np.array(Y, dtype=float)
        g, gd = self._code.g_gdot
        G = self._code.G
        tt = np.broadcast_to(np.asarray(t, dtype=float), Y.shape[1:]).copy()
        for _ in range(iterations):
            J = np.moveaxis(self._evaluate(G, tt, Y[:n]), -1, 0)  # (N, m, n)
            r = self._evaluate(g, tt, Y[:n])[:, 0, :].T  # (N, m)
            Y[:n] -= np.einsum("kmi,km->ik", J, np.linalg.solve(J @ np.swapaxes(J, 1, 2), r[..., None])[..., 0])
        J = np.moveaxis(self._evaluate(G, tt, Y[:n]), -1, 0)
        r = self._evaluate(gd, tt, Y[:n], Y[n:])[:, 0, :].T
        Y[n:] -= np.einsum("kmi,km->ik", J, np.linalg.solve(J @ np.swapaxes(J, 1, 2), r[..., None])[..., 0])
        return Y

    def __repr__(self) -> str:
        extra = f", constraints={self.m}" if self.m else ""
        return f"NumericLagrangianSystem(n={self.n}{extra}, parameters={self.parameter_values})"


# -- numeric code shared by all parameter sets of a system, and by systems of the same structure ---
_MAX_STRUCTURES = 64
_BY_STRUCTURE = None   # mechanics._codegen.StructureCache, made on first use


def _structural_key(system: LagrangianSystem) -> str:
    """What the numeric code depends on: ``L``, coordinates, time, constraints, dissipation, forces.

    Two systems built from the same expressions have the same key (sympy expressions print
    deterministically with ``srepr``), so they share their generated and compiled code.
    """
    forces = sorted(((sp.srepr(q), sp.srepr(Q)) for q, Q in system.forces.items()))
    return repr((sp.srepr(system.L), [sp.srepr(q) for q in system.coordinates], sp.srepr(system.t),
                 [sp.srepr(g) for g in system.constraints], sp.srepr(system.dissipation), forces))


def _numeric_code(system: LagrangianSystem) -> "_NumericCode":
    """The :class:`_NumericCode` of ``system``: cached on the system and per structure.

    The structural cache keeps the most recent ``_MAX_STRUCTURES`` structures (their code holds
    the first system of that structure alive, for its symbolic results).
    """
    global _BY_STRUCTURE
    code = system.__dict__.get("_numeric_code_cache")
    if code is None:
        if _BY_STRUCTURE is None:
            from ._codegen import StructureCache
            _BY_STRUCTURE = StructureCache(_MAX_STRUCTURES)
        code = _BY_STRUCTURE.get(_structural_key(system), lambda: _NumericCode(system))
        system.__dict__["_numeric_code_cache"] = code  # a cycle system <-> code, collected as usual
    return code


class _NumericCode:
    """Numeric functions of a :class:`LagrangianSystem` with the parameters as arguments.

    ``params`` fixes their order; the parameter symbols are renamed ``_k0, _k1, ...`` in the
    generated code (unique names even if two symbols share a name), and a constrained system
    takes the Baumgarte rate as one more entry of the parameter vector. The right-hand side is
    generated once as Python source (one common-subexpression elimination); it runs as plain
    Python (:meth:`plain_aux`, the reference path) and the same source is compiled with numba
    (:meth:`generated_rhs`, a :class:`mechanics._codegen.GeneratedCode` shared by every system
    that generates the same source, cached on disk). ``h(q, u, p)`` and the constraint
    functions are numpy (``lambdify`` with ``cse``), built on first use.
    """

    def __init__(self, system: LagrangianSystem):
        self._system_ref = system  # the first system of this structure (its symbolic results)
        self.n = len(system.coordinates)
        self.m = len(system.constraints)
        self.params = sorted(system.parameters, key=lambda s: (str(s), sp.srepr(s)))
        self._k = [sp.Symbol(f"_k{i}") for i in range(len(self.params))]
        self._alpha = sp.Symbol(f"_k{len(self.params)}")
        self._ksubs = dict(zip(self.params, self._k))
        self.canonical_possible = not (system.constraints or system.dissipation != 0 or system.forces)
        self._rhs_code = None
        self._canonical = None
        self._plain_aux = None

    @property
    def system(self) -> LagrangianSystem:
        return self._system_ref

    def _kargs(self):
        return self._k + ([self._alpha] if self.m else [])

    @cached_property
    def MF(self):
        """``MF(t, q, u, p) -> [A, b]`` (numpy), the (augmented) linear system ``A (q'', lambda) = b``."""
        system = self.system
        A, b = system._augmented_sym(self._alpha)
        return sp.lambdify((system.t, system._q, system._u, self._kargs()),
                           [A.xreplace(self._ksubs), b.xreplace(self._ksubs)], modules="numpy", cse=True)

    @cached_property
    def h(self):
        system = self.system
        h = system.energy
        if h is None:
            return None
        q, u = system._q, system._u
        return sp.lambdify((q, u, self._kargs()), system._to_symbols(h).xreplace(self._ksubs),
                           modules="numpy", cse=True)

    @cached_property
    def G(self):
        system = self.system
        return sp.lambdify((system.t, system._q, self._kargs()), system._G_sym.xreplace(self._ksubs).tolist(),
                           modules="numpy", cse=True)

    @cached_property
    def g_gdot(self):
        system = self.system
        g = sp.lambdify((system.t, system._q, self._kargs()), system._g_sym.xreplace(self._ksubs).tolist(),
                        modules="numpy", cse=True)
        gd = sp.lambdify((system.t, system._q, system._u, self._kargs()),
                         system._gdot_sym.xreplace(self._ksubs).tolist(), modules="numpy", cse=True)
        return g, gd

    @cached_property
    def energy_rate(self):
        system = self.system
        lam = sp.symbols(f"_lam0:{self.m}") if self.m else ()
        expr = system._to_symbols(system.energy_rate).xreplace(dict(zip(system.multipliers, lam)))
        return sp.lambdify((system.t, system._q, system._u, list(lam), self._kargs()),
                           expr.xreplace(self._ksubs), modules="numpy", cse=True)

    def _plain(self, expr, t_sym):
        """Expression with parameters renamed ``_k<i>`` and time renamed ``_t`` (generated code)."""
        return sp.sympify(expr).xreplace(self._ksubs).xreplace({self.system.t: t_sym})

    def _prelude(self) -> list:
        """Generated lines binding the time and the parameters ``_k<i> = p[i]``."""
        return ["_t = t"] + [f"{k} = p[{i}]" for i, k in enumerate(self._kargs())]

    @cached_property
    def _sources(self):
        """``(key, rhs_source, aux_source)``: the right-hand side ``f(t, y, out, p)`` writing
        ``(q', q'')``, and ``aux(t, y, out, p)`` writing ``(q'', lambda)``; one CSE for both."""
        from ._codegen import cse_lines, function_source, solve_lines
        n, m, system = self.n, self.m, self.system
        ts = sp.Symbol("_t")
        A, b = system._augmented_sym(self._alpha)
        N = n + m
        targets = {f"M_{i}_{j}": self._plain(A[i, j], ts) for i in range(N) for j in range(N)}
        targets.update({f"F_{i}": self._plain(b[i], ts) for i in range(N)})
        body = self._prelude() + [f"{q} = y[{i}]" for i, q in enumerate(system._q)]
        body += [f"{u} = y[{n + i}]" for i, u in enumerate(system._u)]
        body += cse_lines(targets) + solve_lines(N)
        tail = [f"out[{i}] = {u}" for i, u in enumerate(system._u)] + [f"out[{n + i}] = a_{i}" for i in range(n)]
        rhs = function_source("_lagrangian_rhs", "t, y, out, p", body + tail)
        aux = function_source("_lagrangian_aux", "t, y, out, p", body + [f"out[{i}] = a_{i}" for i in range(N)])
        return rhs, rhs, aux

    def generated_rhs(self):
        """The :class:`~mechanics._codegen.GeneratedCode` of ``f(t, y, out, p)`` writing ``(q', q'')``."""
        if self._rhs_code is None:
            from ._codegen import generated_code
            self._rhs_code = generated_code("_lagrangian_rhs", self._sources[1], lambda: self._sources[1])
        return self._rhs_code

    def plain_aux(self):
        """Plain-Python ``aux(t, y, out, p)`` writing ``(q'', lambda)`` (lists of floats)."""
        if self._plain_aux is None:
            from ._codegen import generated_code
            self._plain_aux = generated_code("_lagrangian_aux", self._sources[2], lambda: self._sources[2]).plain()
        return self._plain_aux

    def compiled_rhs(self):
        """``f(t, y, out, p)`` compiled now (numba; loaded from the disk cache if it is there)."""
        f = self.generated_rhs().compile_now()
        if f is None:
            raise RuntimeError(f"the generated right-hand side does not compile: {self.generated_rhs().error}")
        return f

    def canonical(self, pv):
        """Canonical (Hamiltonian) form for the symplectic integrator, or ``None``.

        With ``p = dL/dq'`` and ``L`` quadratic in the velocities (``M`` independent of
        ``q'``), ``q' = M^{-1} (p - dL/dq'|_{q'=0})`` and ``p' = dL/dq`` at that ``q'``.
        Returns ``(to_canonical, g, n)``: ``to_canonical(t, y) -> (q, p)`` (for the parameter
        values ``pv``) and ``g(t, z, out, params)`` writing ``(q', p')``. Only for systems
        without constraints, dissipation and forces (for them the flow is not symplectic).
        """
        if not self.canonical_possible:
            return None
        from ._compiled import numba_enabled
        mode = numba_enabled()  # compiled and plain-Python builds are kept apart
        if self._canonical is None or self._canonical[0] != mode:
            self._canonical = (mode, self._build_canonical() or False)
        if not self._canonical[1]:
            return None
        g, momenta = self._canonical[1]
        n = self.n

        def to_canonical(t, y):
            y = np.asarray(y, dtype=float)
            return np.concatenate([y[:n], np.asarray(momenta(t, y[:n], y[n:], pv), dtype=float).reshape(n)])

        return to_canonical, g, n

    def _build_canonical(self):
        from ._codegen import compile_rhs, cse_lines, function_source, solve_lines
        n, system = self.n, self.system
        q, u = system._q, system._u
        M = system._mass_sym
        if M.free_symbols & set(u):
            return None
        ts = sp.Symbol("_t")
        L = system._L_sym
        dLdu = system._dLdu
        dLdq = [sp.diff(L, qi) for qi in q]
        zero_u = {ui: 0 for ui in u}
        block1 = {f"M_{i}_{j}": self._plain(M[i, j], ts) for i in range(n) for j in range(n)}
        block1.update({f"F_{i}": self._plain(sp.Symbol(f"_p{i}") - dLdu[i].subs(zero_u), ts)
                       for i in range(n)})
        block2 = {f"out[{n + i}]": self._plain(dLdq[i], ts) for i in range(n)}
        head = self._prelude() + [f"{qi} = z[{i}]" for i, qi in enumerate(q)]
        head += [f"_p{i} = z[{n + i}]" for i in range(n)]
        mid = solve_lines(n) + [f"{ui} = a_{i}" for i, ui in enumerate(u)]
        mid += [f"out[{i}] = a_{i}" for i in range(n)]
        key = repr((head, sorted(block1.items(), key=str), mid, sorted(block2.items(), key=str)))
        g = compile_rhs("_canonical_rhs", key, lambda: function_source(
            "_canonical_rhs", "t, z, out, p", head + cse_lines(block1, "_x") + mid + cse_lines(block2, "_w")))
        momenta = sp.lambdify((system.t, q, u, self._k), [self._plain(d, system.t) for d in dLdu],
                              modules="numpy", cse=True)
        return g, momenta
