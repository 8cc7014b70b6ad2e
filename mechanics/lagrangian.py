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
:math:`G^T \\lambda`); non-holonomic constraints linear in the velocities,
:math:`a_j(q, t) \\cdot \\dot q + b_j(q, t) = 0` (rolling without slipping, a knife edge), add
:math:`\\sum_j \\mu_j a_j` with multipliers :math:`\\mu_j(t)` of their own. It finds the cyclic coordinates and their conserved momenta
(Noether), the energy function and its rate of change (whether ``L`` depends explicitly on
``t`` is decided after simplification), the Hamiltonian (:meth:`LagrangianSystem.hamiltonian`),
Routh's reduction over cyclic coordinates (:meth:`LagrangianSystem.reduce`, for linearising
about steady motions), the normal modes about an equilibrium
(:meth:`LagrangianSystem.normal_modes`, numeric or in closed form), and compiles all of it to numeric code
(common-subexpression elimination, a numeric linear solve of ``M qddot = F``; no
symbolic inverse, no ``simplify``). Numeric tests on symbolic results (is the mass matrix
singular, is ``dL/dt`` zero) are relative to the expressions' own scales
(:mod:`mechanics._scales`), so that no answer depends on the units.

State convention of the numeric system: ``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)``.
"""

from __future__ import annotations

import weakref
from functools import cached_property
from typing import Mapping, Sequence

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

from ._common import _expression_structure, _match_parameters
from ._compiled import CompiledRHS, numba_enabled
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
        ``Eq(d/dt(dL/dq_i') - dL/dq_i, 0)`` in the order of ``coordinates``, unsimplified.

    Raises
    ------
    ValueError
        If ``t`` is not a Symbol, a coordinate is not a function of ``t`` alone or appears twice,
        or ``L`` is not a sympy expression or contains second time derivatives.

    Notes
    -----
    This is the bare equation, for any ``L``; :class:`LagrangianSystem` also checks that the
    Lagrangian is regular, solves for the accelerations and handles constraints and forces.

    Examples
    --------
    The plane pendulum (mass ``m``, length ``l``, angle ``theta`` from the downward vertical):
    ``L = m l^2 theta'^2/2 + m g l cos(theta)`` gives ``m l^2 theta'' + m g l sin(theta) = 0``.

    >>> import sympy as sp
    >>> from mechanics import euler_lagrange
    >>> t, m, g, l = sp.symbols("t m g l", positive=True)
    >>> theta = sp.Function("theta")(t)
    >>> euler_lagrange(m * l**2 * theta.diff(t)**2 / 2 + m * g * l * sp.cos(theta), [theta], t)
    [Eq(g*l*m*sin(theta(t)) + l**2*m*Derivative(theta(t), (t, 2)), 0)]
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


def _tidy(expr, max_ops: int = 400):
    """A bounded tidy-up of a derived expression (no ``simplify``): ``cancel``, ``expand``, each
    term factored; ``expr`` unchanged if it has more than ``max_ops`` operations."""
    if sp.count_ops(expr) > max_ops:
        return expr
    out = sp.expand(sp.cancel(expr))
    if out.is_Add:
        out = sp.Add(*[sp.factor(term) for term in out.args])
    return out


def _scaled_rank(M, rtol: float = 1e-10) -> int:
    """Numerical rank of a square matrix, independent of its scale and of the units of the coordinates.

    The matrix is first equilibrated by a symmetric diagonal scaling ``D M D`` (Ruiz's
    iteration, ``D_ii = 1/sqrt(max_j |M_ij|)``, so that every row has largest entry about 1: a
    change of the units of ``q_i`` multiplies row and column ``i`` by a constant, which the
    scaling undoes), and its rank then counted with singular values above ``rtol`` times the
    largest one. A zero row gives rank deficiency whatever the scale.
    """
    A = np.array(M, dtype=complex)
    for _ in range(8):
        r = np.abs(A).max(axis=1)
        if np.any(r == 0):
            break
        d = 1.0 / np.sqrt(r)
        A = d[:, None] * A * d[None, :]
    s = np.linalg.svd(A, compute_uv=False)
    if s.size == 0 or s[0] == 0:
        return 0
    return int(np.sum(s > rtol * s[0]))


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
    constraints : sympy expression, relational, or sequence of them, optional
        Holonomic constraints ``g_k(q, t) = 0`` (an expression ``g_k``, or ``Eq(lhs, rhs)``
        meaning ``lhs - rhs = 0``), and one-sided ones: ``Ge(a, b)`` (or ``Gt``) keeps
        ``g_k = a - b >= 0``, ``Le(a, b)`` (or ``Lt``) keeps ``g_k = b - a >= 0``; for example
        ``Ge(x**2 + y**2, R**2)``, a particle outside a sphere, or ``Le(x**2 + y**2, l**2)``, a
        bob on a string. Each must involve the coordinates and none may involve the
        velocities. They are enforced by Lagrange multipliers ``lambda_k(t)``
        (:attr:`multipliers`); the generalised constraint force on ``q_i`` is
        ``sum_k lambda_k dg_k/dq_i``. A one-sided constraint is stored as its ``g_k`` (the
        equations treat it as ``g_k = 0``, the form it has while it holds); since ``dg_k/dq``
        points into the allowed region, ``lambda_k >= 0`` means that it pushes, and
        :meth:`NumericLagrangianSystem.simulate` lets it go where ``lambda_k`` would turn
        negative.
    velocity_constraints : sympy expression, Eq, or sequence of them, optional
        Non-holonomic constraints linear in the velocities, ``c_j = a_j(q, t) . q' + b_j(q, t) = 0``
        (an expression ``c_j`` or ``Eq(lhs, rhs)`` meaning ``lhs - rhs = 0``), written with the
        velocities ``q_i(t).diff(t)``: a knife edge ``-sin(phi) x' + cos(phi) y' = 0``, a coin
        rolling without slipping ``x' - r theta' cos(phi) = 0``. Each is enforced by a multiplier
        ``mu_j(t)``, listed in :attr:`multipliers` after the ``lambda_k`` of ``constraints``; the
        generalised force it exerts on ``q_i`` is ``mu_j a_ji`` (``a_ji = dc_j/dq'_i``, in
        :meth:`NumericLagrangianSystem.constraint_forces` with the holonomic ones). A constraint
        that happens to be integrable (``x' - y' = 0``, the time derivative of ``x - y = 0``) is
        accepted and gives the holonomic motion; given together with its integral it is redundant
        and refused.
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
        involve the coordinates, involves the velocities or depends on the others, is a
        relational that is not an equation or inequality (``Ne``) or a truth value, a velocity
        constraint does not involve the velocities, is not linear in them (``x'^2 + y'^2 - 1``),
        is an inequality or a truth value, there are as many constraints of both kinds as
        coordinates or more, their rows ``dg_k/dq`` and ``a_j`` are linearly dependent, or the
        dissipation function is negative.

    Attributes
    ----------
    L : sympy expression
        The Lagrangian as given (in the coordinates ``q_i(t)`` and their derivatives).
    coordinates : list of sympy functions of ``t``
        ``q_1(t), ..., q_n(t)``, in the order of the state ``y = (q, q')``.
    t : sympy.Symbol
        The time symbol.
    constraints : list of sympy expressions
        The constraint functions ``g_k`` (``g_k = 0``; ``g_k >= 0`` for the one-sided ones).
    unilateral : list of int
        Indices (into :attr:`constraints`, from 0) of the one-sided constraints ``g_k >= 0``;
        empty if all are equations.
    velocity_constraints : list of sympy expressions
        The velocity constraints ``c_j = a_j . q' + b_j`` (``c_j = 0``), in the velocities
        ``q_i(t).diff(t)``; empty without them.
    multipliers : list of sympy functions of ``t``
        ``lambda_1(t), ..., lambda_mh(t)`` for :attr:`constraints`, then ``mu_1(t), ...`` for
        :attr:`velocity_constraints`; the numeric multipliers
        (:meth:`NumericLagrangianSystem.multiplier_values`) come in the same order.

    Notes
    -----
    Derived quantities are computed lazily and cached. The equations are

    ``d/dt(dL/dq'_i) - dL/dq_i + dR/dq'_i - Q_i - sum_k lambda_k dg_k/dq_i - sum_j mu_j a_ji = 0``,
    ``g_k = 0``, ``c_j = a_j . q' + b_j = 0``.

    For the accelerations the holonomic constraints are differentiated twice in time,
    ``G q'' = -(d(G q')/dq) q' - ...``, and the velocity constraints once,
    ``a q'' = -(dc/dq) q' - dc/dt``: with ``M q'' - G^T lambda - a^T mu = F`` that is one
    linear system for ``(q'', lambda, mu)`` (:attr:`accelerations`,
    :attr:`multiplier_expressions`). The numeric code adds Baumgarte terms to both
    (:meth:`to_numeric`).

    The energy function is ``h = sum_i q_i' dL/dq_i' - L`` (:attr:`energy_function`); its rate
    of change along a motion is :attr:`energy_rate`,
    ``dh/dt = sum_i q'_i (Q_i - dR/dq'_i) - dL/dt|_explicit - sum_k lambda_k dg_k/dt|_explicit
    - sum_j mu_j b_j`` (a velocity constraint's force does the work ``mu_j a_j . q' = -mu_j b_j``,
    none if ``b_j = 0``);
    for ``R`` homogeneous of degree 2 in the velocities ``sum q' dR/dq' = 2 R``, so the
    dissipated power is ``2 R``. ``h`` is conserved when ``L`` and the constraints do not
    depend explicitly on ``t``, every velocity constraint has ``b_j = 0``, and there is no
    dissipation and no force (Noether's theorem for time translations).

    Examples
    --------
    The plane pendulum, ``theta`` from the downward vertical: its acceleration, its energy
    function ``h = T + U`` and, numerically, the small-oscillation period ``2 pi sqrt(l/g)``
    (after one period a 0.01 rad swing is back where it started) with the energy conserved:

    >>> import numpy as np
    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem
    >>> t, m, g, l = sp.symbols("t m g l", positive=True)
    >>> theta = sp.Function("theta")(t)
    >>> pend = LagrangianSystem(m * l**2 * theta.diff(t)**2 / 2 + m * g * l * sp.cos(theta), [theta], t)
    >>> pend.accelerations
    {theta(t): -g*sin(theta(t))/l}
    >>> pend.energy_function
    -g*l*m*cos(theta(t)) + l**2*m*Derivative(theta(t), t)**2/2
    >>> num = pend.to_numeric({"m": 1.0, "g": 9.81, "l": 1.0})
    >>> tr = num.simulate([0.01, 0.0], (0.0, 2 * np.pi * np.sqrt(1.0 / 9.81)))
    >>> bool(np.allclose(tr.y[:, -1], [0.01, 0.0], atol=1e-5))
    True
    >>> bool(np.allclose(num.energy(tr), num.energy(tr)[0], rtol=1e-8))
    True

    A knife edge (skate) of mass ``m`` on a plane inclined at ``alpha``, ``x`` down the slope, ``y``
    across it, heading ``phi``: it can move only along its blade. Turning at the constant rate
    ``w``, it does not slide down the slope but drifts across it, at the mean rate
    ``g sin(alpha)/(2 w)``, on the path ``x = v0 sin(w t)/w + g sin(alpha) sin^2(w t)/(2 w^2)``;
    the blade pushes sideways with ``mu = m v w + m g sin(alpha) sin(phi)``, ``v`` its speed:

    >>> I, al = sp.symbols("I alpha", positive=True)
    >>> x, y, phi = (sp.Function(s)(t) for s in ("x", "y", "phi"))
    >>> L = m * (x.diff(t)**2 + y.diff(t)**2) / 2 + I * phi.diff(t)**2 / 2 + m * g * sp.sin(al) * x
    >>> skate = LagrangianSystem(L, [x, y, phi], t,
    ...                          velocity_constraints=[-sp.sin(phi) * x.diff(t) + sp.cos(phi) * y.diff(t)])
    >>> skate.multipliers
    [mu_1(t)]
    >>> skate.equations[1]
    Eq(m*Derivative(y(t), (t, 2)) - mu_1(t)*cos(phi(t)), 0)
    >>> num = skate.to_numeric({"m": 1.0, "I": 0.1, "g": 9.81, "alpha": 0.3})
    >>> v0, w, T = 0.5, 2.0, 3.0
    >>> tr = num.simulate([0, 0, 0, v0, 0, w], (0.0, T), t_eval=[T])
    >>> gs = 9.81 * np.sin(0.3)
    >>> x_T = v0 * np.sin(w * T) / w + gs * np.sin(w * T)**2 / (2 * w**2)
    >>> bool(abs(tr["x"][-1] - x_T) < 1e-9)
    True
    >>> mu = num.multiplier_values(tr)[0, -1]
    >>> v = v0 + gs / w * np.sin(w * T)
    >>> bool(abs(mu - (v * w + gs * np.sin(w * T))) < 1e-8)
    True
    """

    def __init__(self, L, coordinates, t, *, constraints=(), velocity_constraints=(), dissipation=0,
                 forces=None):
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
        self.velocity_constraints = self._check_velocity_constraints(velocity_constraints)
        self.dissipation = self._check_dissipation(dissipation)
        self.forces = self._check_forces(forces)
        self.multipliers = ([sp.Function(f"lambda_{k + 1}")(t) for k in range(len(self.constraints))]
                            + [sp.Function(f"mu_{j + 1}")(t) for j in range(len(self.velocity_constraints))])
        self._check_regular()
        if self.constraints or self.velocity_constraints:
            self._check_constraint_rank()
        if self.dissipation != 0:
            self._check_dissipation_sign()

    # -- input checks ------------------------------------------------------------------------
    def _check_constraints(self, constraints) -> list:
        """The constraint functions ``g_k`` (``g_k = 0``, or ``g_k >= 0`` for a one-sided one).

        Also sets :attr:`unilateral`, the indices of the one-sided constraints: ``Ge(a, b)`` and
        ``Gt(a, b)`` become ``g = a - b >= 0``, ``Le(a, b)`` and ``Lt(a, b)`` become ``g = b - a >= 0``.
        """
        self.unilateral = []
        if constraints is None:
            return []
        if isinstance(constraints, (sp.Basic, int, float)):
            constraints = [constraints]
        out = []
        for k, g in enumerate(constraints):
            relation = "= 0"
            if isinstance(g, (bool, sp.logic.boolalg.BooleanAtom)):
                raise ValueError(
                    f"constraint {k + 1} is {g!r}, a truth value (an inequality sympy could decide "
                    "by itself?); give g(q, t) = 0 as an expression or Eq, or a one-sided g(q, t) >= 0 "
                    "as Ge/Le of the coordinates")
            if isinstance(g, sp.Equality):
                g = g.lhs - g.rhs
            elif isinstance(g, (sp.GreaterThan, sp.StrictGreaterThan)):
                g, relation = g.lhs - g.rhs, ">= 0"
            elif isinstance(g, (sp.LessThan, sp.StrictLessThan)):
                g, relation = g.rhs - g.lhs, ">= 0"
            elif isinstance(g, sp.core.relational.Relational):
                raise ValueError(
                    f"constraint {k + 1}, {g}, is neither an equation nor an inequality; a constraint "
                    "is g(q, t) = 0 (an expression or Eq) or one-sided, Ge/Gt (a >= b) or Le/Lt (a <= b)")
            g = _check_lagrangian(g, self.coordinates, self.t, strict=True, name=f"constraint {k + 1}")
            gs = self._to_symbols(g)
            if gs.free_symbols & set(self._u):
                raise ValueError(
                    f"constraint {k + 1}, {g} {relation}, depends on the velocities; only holonomic "
                    "constraints g(q, t) = 0 and one-sided g(q, t) >= 0 are supported")
            if not gs.free_symbols & set(self._q):
                raise ValueError(
                    f"constraint {k + 1}, {g} {relation}, does not involve the coordinates "
                    f"{[str(q) for q in self.coordinates]}; a constraint must restrict the motion")
            if relation != "= 0":
                self.unilateral.append(k)
            out.append(g)
        if len(out) >= len(self.coordinates):
            raise ValueError(f"{len(out)} constraints on {len(self.coordinates)} coordinates leave no "
                             "freedom of motion; there must be fewer constraints than coordinates")
        return out

    def _check_velocity_constraints(self, constraints) -> list:
        """The velocity constraints ``c_j = a_j(q, t) . q' + b_j(q, t)`` (``c_j = 0``), checked.

        Each must be a sympy expression (or ``Eq(lhs, rhs)``, meaning ``lhs - rhs = 0``) in the
        coordinates, their velocities, ``t`` and parameters, involve the velocities and be
        linear in them (``d^2 c_j / dq'_i dq'_k = 0``). One that happens to be integrable (the
        time derivative of a holonomic constraint) is accepted and treated the same way.
        """
        if constraints is None:
            return []
        if isinstance(constraints, (sp.Basic, int, float)):
            constraints = [constraints]
        out = []
        u = set(self._u)
        for j, c in enumerate(constraints):
            name = f"velocity constraint {j + 1}"
            if isinstance(c, (bool, sp.logic.boolalg.BooleanAtom)):
                raise ValueError(f"{name} is {c!r}, a truth value; give a(q, t) . q' + b(q, t) = 0 as an "
                                 "expression or Eq in the velocities")
            if isinstance(c, sp.Equality):
                c = c.lhs - c.rhs
            elif isinstance(c, sp.core.relational.Relational):
                raise ValueError(f"{name}, {c}, is not an equation; a velocity constraint is "
                                 "a(q, t) . q' + b(q, t) = 0 (an expression or Eq); inequalities on the "
                                 "velocities are not supported")
            c = _check_lagrangian(c, self.coordinates, self.t, strict=True, name=name)
            cs = self._to_symbols(c)
            if not cs.free_symbols & u:
                raise ValueError(
                    f"{name}, {c} = 0, does not involve the velocities "
                    f"{[str(v) for v in self.velocities]}: a condition on the coordinates alone is "
                    "holonomic; give it in constraints=")
            for ui in self._u:
                ai = sp.diff(cs, ui)
                if not ai.free_symbols & u:
                    continue
                for uk in self._u:
                    d2 = sp.diff(ai, uk)
                    if d2 != 0 and sp.expand(d2) != 0 and not self._identically_zero(d2):
                        raise ValueError(
                            f"{name}, {c} = 0, is not linear in the velocities (its second derivative "
                            f"with respect to {self._from_symbols(ui)} and {self._from_symbols(uk)} is "
                            f"{self._from_symbols(d2)}); only constraints a(q, t) . q' + b(q, t) = 0 "
                            "are supported")
            out.append(c)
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
        """Raise ValueError if the constraints are too many or their matrix is rank deficient at
        generic points (the rows ``dg_k/dq`` of the holonomic ones and ``a_j`` of the velocity ones)."""
        m = len(self.multipliers)
        if m >= len(self.coordinates):
            raise ValueError(
                f"{len(self.constraints)} constraints and {len(self.velocity_constraints)} velocity "
                f"constraints on {len(self.coordinates)} coordinates leave no freedom of motion; there must "
                "be fewer constraints than coordinates")
        G = self._W_sym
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
                f"the {m} constraints are not independent: their matrix (rows dg_k/dq_i, then the "
                f"velocity coefficients a_j) has rank {max(ranks)} < {m} (remove the redundant ones; "
                "a velocity constraint that is the time derivative of a holonomic one is redundant)")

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
    def _c_sym(self) -> sp.Matrix:
        """The velocity constraints ``c_j = a_j . u + b_j`` (plain symbols), a column."""
        return sp.Matrix([self._to_symbols(c) for c in self.velocity_constraints])

    @cached_property
    def _a_sym(self) -> sp.Matrix:
        """``a`` with ``a_ji = dc_j/dq'_i`` (depends on ``q`` and ``t`` only)."""
        return self._c_sym.jacobian(sp.Matrix(self._u))

    @cached_property
    def _b_sym(self) -> sp.Matrix:
        """``b_j = c_j`` at zero velocities."""
        return self._c_sym.xreplace({u: 0 for u in self._u})

    @cached_property
    def _W_sym(self) -> sp.Matrix:
        """All constraint rows: ``dg_k/dq`` of the holonomic constraints, then ``a_j`` (``(m, n)``).

        The generalised constraint force is ``W^T (lambda, mu)``, and every constraint holds at
        the velocity level as ``W q' + w = 0`` (:attr:`_vres_sym`)."""
        n = len(self._q)
        rows = [self._G_sym] if self.constraints else []
        if self.velocity_constraints:
            rows.append(self._a_sym)
        return sp.Matrix.vstack(*rows) if rows else sp.zeros(0, n)

    @cached_property
    def _vres_sym(self) -> sp.Matrix:
        """Velocity-level residuals ``(g', c)`` of every constraint (holonomic first), a column."""
        rows = [self._gdot_sym] if self.constraints else []
        if self.velocity_constraints:
            rows.append(self._c_sym)
        return sp.Matrix.vstack(*rows) if rows else sp.zeros(0, 1)

    @cached_property
    def _cgamma_sym(self) -> sp.Matrix:
        """``gamma_c`` with ``a q'' = gamma_c`` (the velocity constraints differentiated once in time)."""
        c = self._c_sym
        return -(c.jacobian(sp.Matrix(self._q)) * sp.Matrix(self._u) + sp.diff(c, self.t))

    @cached_property
    def _gamma_sym(self) -> sp.Matrix:
        """``gamma`` with ``G q'' = gamma`` (the constraints differentiated twice in time)."""
        gd = self._gdot_sym
        return -(gd.jacobian(sp.Matrix(self._q)) * sp.Matrix(self._u) + sp.diff(gd, self.t))

    def _augmented_sym(self, alpha=0):
        """``(A, b)`` with ``A (q'', lambda, mu) = b``: ``[[M, -W^T], [W, 0]]`` and
        ``(F, gamma - 2 alpha g' - alpha^2 g, gamma_c - alpha c)`` (Baumgarte stabilisation with
        rate ``alpha``: ``g'' + 2 alpha g' + alpha^2 g = 0`` for a holonomic constraint,
        ``c' + alpha c = 0`` for a velocity constraint ``c = a . q' + b``)."""
        M, F = self._mass_sym, self._force_sym
        if not self.multipliers:
            return M, F
        W, m, n = self._W_sym, len(self.multipliers), len(self._q)
        A = sp.zeros(n + m, n + m)
        A[:n, :n] = M
        A[:n, n:] = -W.T
        A[n:, :n] = W
        rows = [F]
        if self.constraints:
            rows.append(self._gamma_sym - 2 * alpha * self._gdot_sym - alpha ** 2 * self._g_sym)
        if self.velocity_constraints:
            rows.append(self._cgamma_sym - alpha * self._c_sym)
        return A, sp.Matrix.vstack(*rows)

    def _check_regular(self):
        """Raise ValueError if the mass matrix is singular at generic points.

        The rank is scale-free (:func:`_scaled_rank`): multiplying ``L`` by any constant, or
        measuring a coordinate in other units, changes no answer; an all-zero mass matrix is
        singular whatever the scale.
        """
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
            ranks.append(_scaled_rank(Mn))
        if ranks and max(ranks) < n:
            raise ValueError(
                "singular Lagrangian: the mass matrix d^2L/dq'_i dq'_j has rank "
                f"{max(ranks)} < {n}, so the Euler-Lagrange equations do not determine all "
                "accelerations (is a velocity missing from the kinetic energy?)")

    # -- public symbolic results -------------------------------------------------------------
    @cached_property
    def equations(self) -> list:
        """Equations of motion, one ``sympy.Eq(..., 0)`` per coordinate, then one per constraint.

        ``d/dt(dL/dq'_i) - dL/dq_i + dR/dq'_i - Q_i - sum_k lambda_k dg_k/dq_i - sum_j mu_j a_ji = 0``
        for each coordinate (just :func:`euler_lagrange` without constraints, dissipation and
        forces), followed by ``g_k = 0`` for the :attr:`constraints`, then ``c_j = 0`` for the
        :attr:`velocity_constraints`. Not simplified (``sympy.simplify`` an equation to read it,
        or read :attr:`accelerations`).
        """
        base = euler_lagrange(self.L, self.coordinates, self.t)
        if not self.multipliers and self.dissipation == 0 and not self.forces:
            return base
        out = []
        mh = len(self.constraints)
        for i, (eq, q, v) in enumerate(zip(base, self.coordinates, self.velocities)):
            extra = sp.diff(self.dissipation, v) - self.forces.get(q, 0)
            extra -= sum(lam * sp.diff(g, q) for lam, g in zip(self.multipliers, self.constraints))
            extra -= sum(mu * sp.diff(c, v) for mu, c in zip(self.multipliers[mh:], self.velocity_constraints))
            out.append(sp.Eq(eq.lhs + extra, 0) if extra != 0 else eq)
        return out + [sp.Eq(g, 0) for g in self.constraints] + [sp.Eq(c, 0) for c in self.velocity_constraints]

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
        system augmented by ``G q'' = gamma``, the holonomic constraints differentiated twice and the
        velocity constraints once; not simplified)."""
        sol = self._solution_sym
        return {q: self._from_symbols(sol[i]) for i, q in enumerate(self.coordinates)}

    @cached_property
    def multiplier_expressions(self) -> dict:
        """Dict ``lambda_k(t) -> expression in q, q', t`` (from the same LU solve as :attr:`accelerations`).

        Keyed by every one of the :attr:`multipliers`: the ``lambda_k`` of the holonomic
        constraints, then the ``mu_j`` of the velocity constraints. The generalised constraint
        force is ``Q_i = sum_k lambda_k dg_k/dq_i + sum_j mu_j a_ji``. Not simplified:
        ``sympy.simplify`` it, or substitute a parametrisation of the constraint surface.
        """
        n, sol = len(self.coordinates), self._solution_sym
        return {lam: self._from_symbols(sol[n + k]) for k, lam in enumerate(self.multipliers)}

    def _identically_zero(self, expr) -> bool:
        """``expr`` (in the plain symbols) vanishes identically (:func:`mechanics._scales.vanishes_identically`)."""
        from ._scales import vanishes_identically
        return vanishes_identically(expr, signed=(*self._q, *self._u, self.t))

    @cached_property
    def cyclic_coordinates(self) -> list:
        """Coordinates on which ``L`` does not depend (``dL/dq`` identically 0).

        Decided on ``dL/dq`` itself: 0 as it stands or once expanded, or, when sympy leaves a
        form such as ``sin(q)^2 + cos(q)^2`` in ``L``, zero up to round-off at random points
        (a scale-free test, see :mod:`mechanics._scales`). Constraints, dissipation and forces
        are not looked at: a coordinate cyclic in ``L`` has a conserved momentum only if they do
        not act on it either (:attr:`conserved_momenta` lists only those).
        """
        out = []
        for q, qs in zip(self.coordinates, self._q):
            d = sp.diff(self._L_sym, qs)
            if d == 0 or sp.expand(d) == 0 or self._identically_zero(d):
                out.append(q)
        return out

    @cached_property
    def conserved_momenta(self) -> dict:
        """Dict cyclic coordinate ``q -> p_q = dL/dq'`` for the momenta that are conserved (Noether).

        The equation of a cyclic coordinate ``q_i`` is ``dp_i/dt = Q_i - dR/dq'_i + sum_k lambda_k
        dg_k/dq_i + sum_j mu_j a_ji``, so its momentum is conserved only if no given force, no
        dissipation and no constraint acts on it: a cyclic coordinate that a constraint, the
        dissipation function or :attr:`forces` involves in this way is left out (it stays in
        :attr:`cyclic_coordinates`). The skate and the Chaplygin sleigh are cyclic in ``x`` and
        ``y``, but the blade pushes sideways, so neither ``p_x`` nor ``p_y`` is conserved.

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m = sp.symbols("t m", positive=True)
        >>> x, y, phi = (sp.Function(s)(t) for s in ("x", "y", "phi"))
        >>> L = m * (x.diff(t)**2 + y.diff(t)**2) / 2 + phi.diff(t)**2 / 2
        >>> LagrangianSystem(L, [x, y, phi], t).conserved_momenta
        {x(t): m*Derivative(x(t), t), y(t): m*Derivative(y(t), t), phi(t): Derivative(phi(t), t)}
        >>> skate = LagrangianSystem(L, [x, y, phi], t,
        ...                          velocity_constraints=[-sp.sin(phi) * x.diff(t) + sp.cos(phi) * y.diff(t)])
        >>> skate.cyclic_coordinates, skate.conserved_momenta
        ([x(t), y(t), phi(t)], {phi(t): Derivative(phi(t), t)})
        """
        def acted_on(i):
            terms = [self._G_sym[k, i] for k in range(len(self.constraints))]
            terms += [self._a_sym[j, i] for j in range(len(self.velocity_constraints))]
            terms += [self._Q_sym[i]]
            return any(not (d == 0 or sp.expand(d) == 0 or self._identically_zero(d)) for d in terms)

        index = {q: i for i, q in enumerate(self.coordinates)}
        return {q: sp.diff(self.L, q.diff(self.t)) for q in self.cyclic_coordinates if not acted_on(index[q])}

    @cached_property
    def momenta(self) -> dict:
        """Dict ``q -> dL/dq'`` for every coordinate (the generalised momenta).

        Their numeric values along a run: ``num.evaluate(system.momenta[phi], trajectory)`` with
        ``num = system.to_numeric(values)`` (:meth:`NumericLagrangianSystem.evaluate`), or all of
        them at once, shape ``(n, N)``, with :meth:`NumericLagrangianSystem.momenta`.

        Examples
        --------
        >>> import sympy as sp
        >>> t, m = sp.symbols("t m", positive=True); x = sp.Function("x")(t)
        >>> system = LagrangianSystem(m * x.diff(t)**2 / 2, [x], t)
        >>> system.momenta
        {x(t): m*Derivative(x(t), t)}
        >>> float(system.to_numeric({m: 2.0}).evaluate(system.momenta[x], 0.0, [0.0, 1.5]))
        3.0
        """
        return {q: sp.diff(self.L, q.diff(self.t)) for q in self.coordinates}

    @cached_property
    def energy_function(self):
        """``h = sum q' dL/dq' - L`` whether or not it is conserved (``dh/dt = -dL/dt`` partial)."""
        return sum(v * sp.diff(self.L, v) for v in self.velocities) - self.L

    @cached_property
    def explicit_time_dependence(self) -> bool:
        """True if ``L`` depends explicitly on ``t``: ``dL/dt`` at fixed ``q, q'`` is not identically 0.

        Decided after simplification, not on the form of ``L``: a bead on a uniformly rotating
        rod written in Cartesian form, ``x = r cos(w t)``, ``y = r sin(w t)``, has ``t`` in its
        Lagrangian but ``dL/dt = 0`` (``L = m (r'^2 + w^2 r^2)/2``). The test is that of
        :attr:`cyclic_coordinates` (exact zero, ``expand``, then the scale-free round-off test at
        random points, bounded in time).

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, w = sp.symbols("t m w", positive=True)
        >>> r = sp.Function("r")(t)
        >>> x, y = r * sp.cos(w * t), r * sp.sin(w * t)
        >>> S = LagrangianSystem(m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2, [r], t)
        >>> S.explicit_time_dependence
        False
        >>> S.energy
        -m*w**2*r(t)**2/2 + m*Derivative(r(t), t)**2/2
        """
        if self.t not in self._L_sym.free_symbols:
            return False
        return not self._identically_zero(sp.diff(self._L_sym, self.t))

    @cached_property
    def _autonomous_L_sym(self):
        """``L`` (plain symbols) without ``t`` when it does not depend on it explicitly.

        Where ``t`` appears only in a form that cancels (:attr:`explicit_time_dependence` is
        False), ``L(q, q', t) = L(q, q', t0)`` for every ``t0``: ``t`` is set to 0 (or to 1 if the
        form is undefined at 0). ``None`` if ``L`` depends explicitly on ``t``.
        """
        L = self._L_sym
        if self.t not in L.free_symbols:
            return L
        if self.explicit_time_dependence:
            return None
        for t0 in (0, 1):
            Lt = L.xreplace({self.t: t0})
            if not Lt.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
                return Lt
        return L  # pragma: no cover - a form undefined at t = 0 and t = 1

    @cached_property
    def energy(self):
        """Energy function ``h = sum q' dL/dq' - L``, or ``None`` if ``L`` depends explicitly on ``t``.

        Whether it does is decided after simplification (:attr:`explicit_time_dependence`); if
        ``t`` appears in ``L`` only in a form that cancels, ``h`` is given without ``t`` (with
        ``t = 0`` in that form, which changes nothing), so that it can be evaluated on states.
        Dissipation, forces and constraints do not change it (they change its rate, see
        :attr:`energy_rate`).

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, k = sp.symbols("t m k", positive=True)
        >>> x = sp.Function("x")(t)
        >>> LagrangianSystem(m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2, [x], t).energy
        k*x(t)**2/2 + m*Derivative(x(t), t)**2/2
        >>> LagrangianSystem(m * x.diff(t) ** 2 / 2 + x * sp.cos(t), [x], t).energy is None
        True
        """
        if self.t not in self._L_sym.free_symbols:
            return self.energy_function
        L = self._autonomous_L_sym
        if L is None:
            return None
        h = sum(u * sp.diff(L, u) for u in self._u) - L
        if sp.count_ops(h) <= 200:
            h = sp.expand(h)
        return self._from_symbols(h)

    @cached_property
    def energy_rate(self):
        """``dh/dt`` along a motion, in ``q, q', t`` and the :attr:`multipliers`.

        ``sum_i q'_i (Q_i - dR/dq'_i) - dL/dt|_explicit - sum_k lambda_k dg_k/dt|_explicit``: the
        power of the given forces, minus the dissipated power (``2 R`` for ``R`` quadratic in the
        velocities), minus the explicit time dependence of ``L``, plus the power of moving
        constraints. Zero for a closed conservative system. The term ``dL/dt`` is left out when
        it vanishes identically (:attr:`explicit_time_dependence` is False).
        """
        rate = sum(v * self._from_symbols(Qi) for v, Qi in zip(self.velocities, self._Q_sym))
        if self.explicit_time_dependence:
            rate -= self._from_symbols(sp.diff(self._L_sym, self.t))
        for lam, g in zip(self.multipliers, self._g_sym):
            rate -= lam * self._from_symbols(sp.diff(g, self.t))
        mh = len(self.constraints)
        for mu, b in zip(self.multipliers[mh:], self._b_sym if self.velocity_constraints else []):
            rate -= mu * self._from_symbols(b)
        return rate

    @property
    def parameters(self) -> set:
        """Free symbols of ``L``, the constraints, ``R`` and the forces other than ``t``
        (the values ``to_numeric`` needs)."""
        syms = set(self._L_sym.free_symbols) | self._R_sym.free_symbols
        for g in self._g_sym:
            syms |= g.free_symbols
        for c in (self._c_sym if self.velocity_constraints else []):
            syms |= c.free_symbols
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

        With numbers for the equilibrium and every parameter, a numeric
        :class:`~mechanics.NormalModes`; with ``parameter_values=None`` (or symbols in the
        equilibrium or the values), the closed form, a
        :class:`~mechanics.small_oscillations.SymbolicNormalModes`. Terms of ``L`` linear in the
        velocities that act as gyroscopic (Coriolis, magnetic) forces are included: the modes then
        solve ``(lambda^2 M + lambda G + K) s = 0``. See
        :func:`mechanics.small_oscillations.normal_modes`, which this calls.

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, g, l = sp.symbols("t m g l", positive=True)
        >>> th = sp.Function("theta")(t)
        >>> S = LagrangianSystem(m * l**2 * th.diff(t)**2 / 2 + m * g * l * sp.cos(th), [th], t)
        >>> S.normal_modes([0.0]).omega_squared
        [g/l]
        >>> S.normal_modes([0.0], {"m": 1.0, "g": 9.81, "l": 2.0}).frequencies.round(6)
        array([2.214723])
        """
        from .small_oscillations import normal_modes
        return normal_modes(self, equilibrium, parameter_values)

    def reduce(self, momenta) -> "LagrangianSystem":
        """Routh's reduction: eliminate cyclic coordinates at fixed values of their momenta.

        For cyclic coordinates ``q_c`` (:attr:`cyclic_coordinates`) the momenta
        ``p_c = dL/dq_c'`` are conserved. Given their values, the equations ``p_c = dL/dq_c'``
        are solved for the cyclic velocities ``q_c'`` (a linear solve: ``L`` is quadratic in the
        velocities), and the Routhian ``R = sum_c p_c q_c' - L`` is written in the remaining
        coordinates and velocities alone. Its negative ``-R`` is a Lagrangian for them: their
        motions at these momenta are the motions of the full system (Routh, 1877). Its
        velocity-free part is minus the effective potential (for a central force
        ``-l^2/(2 m r^2) - U(r)``, the centrifugal term included), so its equilibria are the
        steady motions of the full system (a circular orbit, a steady precession), and
        :meth:`normal_modes` of the reduced system gives the small oscillations about them. The
        cyclic velocities follow from ``q_c' = q_c'(q, q', p_c)``.

        Parameters
        ----------
        momenta : mapping
            ``{cyclic coordinate: value of its momentum}``, keyed by the coordinate or its name;
            a value is a number or a sympy expression in parameters (symbols that are new
            become parameters of the reduced system).

        Returns
        -------
        LagrangianSystem
            ``L = -R`` in the remaining coordinates (same time symbol, same other parameters),
            with the constraints, dissipation and forces of the system, which must not involve
            the eliminated coordinates. The constant terms of ``-R`` (``-p^2/(2 I)`` for a
            cyclic coordinate that is coupled to none) are kept: the energy function of the
            reduced system is the energy of the full one at these momenta.

        Raises
        ------
        ValueError
            If ``momenta`` is not a mapping, names a coordinate that is unknown or not cyclic, a
            value that is not a real number or expression (or depends on the coordinates), asks
            to eliminate every coordinate, if a constraint, the dissipation or a force involves
            an eliminated coordinate (its momentum is then not conserved), or if ``dL/dq_c' = p_c``
            cannot be solved uniquely for the cyclic velocities.

        Notes
        -----
        When a cyclic velocity is coupled to the others in the kinetic energy (a mass matrix
        entry ``M_cr != 0``), ``-R`` has terms linear in the remaining velocities,
        ``p_c (M_cc^{-1} M_cr q_r')``. With one remaining coordinate they are a total time
        derivative and do not matter; with several they can act as gyroscopic (Coriolis-like)
        forces, and :meth:`normal_modes` then solves the quadratic eigenproblem
        ``(lambda^2 M + lambda G + K) s = 0`` (the sleeping top after eliminating its spin angle).

        Examples
        --------
        A particle in the attractive ``-k/r`` potential, at angular momentum ``ell``: the radial
        motion has the effective potential ``ell^2/(2 m r^2) - k/r``, minimal on the circular
        orbit ``r0 = ell^2/(m k)``, about which it oscillates at the orbital rate
        (``omega_r^2 = k/(m r0^3)``, so the orbits close):

        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, k, ell = sp.symbols("t m k ell", positive=True)
        >>> r, phi = sp.Function("r")(t), sp.Function("phi")(t)
        >>> kepler = LagrangianSystem(m * (r.diff(t)**2 + r**2 * phi.diff(t)**2) / 2 + k / r, [r, phi], t)
        >>> radial = kepler.reduce({phi: ell})
        >>> radial.coordinates
        [r(t)]
        >>> radial.L
        -ell**2/(2*m*r(t)**2) + k/r(t) + m*Derivative(r(t), t)**2/2
        >>> radial.normal_modes({r: ell**2 / (m * k)}).omega_squared
        [k**4*m**2/ell**6]
        """
        if not isinstance(momenta, Mapping):
            raise ValueError(f"momenta must be a mapping cyclic coordinate -> value of its momentum, got {momenta!r}")
        by_name = {str(q.func): q for q in self.coordinates}
        values = {}
        for key, value in momenta.items():
            q = key if key in self.coordinates else by_name.get(str(key))
            if q is None:
                raise ValueError(f"momenta: {key!r} is not one of the coordinates {[str(c) for c in self.coordinates]}")
            if q in values:
                raise ValueError(f"momenta: coordinate {q} is given twice")
            if q not in self.cyclic_coordinates:
                raise ValueError(
                    f"momenta: {q} is not cyclic (L depends on it: dL/d{q.func} = "
                    f"{self._from_symbols(sp.diff(self._L_sym, self._sym[q]))}), so its momentum is not "
                    f"conserved and cannot be fixed; the cyclic coordinates are {[str(c) for c in self.cyclic_coordinates]}")
            if isinstance(value, str) or not isinstance(value, (sp.Expr, int, float, np.integer, np.floating)):
                raise ValueError(f"momenta: the value for {q} must be a real number or a sympy expression, got {value!r}")
            v = sp.sympify(value)
            if v.atoms(AppliedUndef) or v.atoms(sp.Derivative) or self.t in v.free_symbols:
                raise ValueError(f"momenta: the value for {q} must be a constant (a number or parameters), got {v}")
            if v.is_number and (not v.is_finite or v.is_real is False):
                raise ValueError(f"momenta: the value for {q} must be a finite real number, got {v}")
            values[q] = v
        if not values:
            raise ValueError("momenta must name at least one cyclic coordinate")
        if len(values) == len(self.coordinates):
            raise ValueError("momenta name every coordinate: at least one coordinate must remain")
        cyc = [q for q in self.coordinates if q in values]
        qc = [self._sym[q] for q in cyc]
        uc = [self._sym[q.diff(self.t)] for q in cyc]
        elim = set(qc) | set(uc)
        for k, g in enumerate(self._g_sym):
            if g.free_symbols & elim:
                raise ValueError(f"constraint {k + 1}, {self.constraints[k]} = 0, involves an eliminated "
                                 "coordinate: its momentum is not conserved")
        for j, c in enumerate(self.velocity_constraints):
            if self._to_symbols(c).free_symbols & elim:
                raise ValueError(f"velocity constraint {j + 1}, {c} = 0, involves an eliminated coordinate "
                                 "or its velocity: its momentum is not conserved")
        if self._R_sym.free_symbols & elim:
            raise ValueError(f"the dissipation function {self.dissipation} involves an eliminated coordinate "
                             "or its velocity: its momentum is not conserved")
        for q, Q in self.forces.items():
            if q in values or self._to_symbols(Q).free_symbols & elim:
                raise ValueError(f"the force on {q}, {Q}, involves an eliminated coordinate: its momentum "
                                 "is not conserved")
        L = self._L_sym
        # L does not depend on q_c; if q_c still appears in a form that cancels, any value will do
        if L.free_symbols & set(qc):
            L = L.xreplace({s_: 0 for s_ in qc})
        p_syms = [sp.Dummy(f"p_{q.func}") for q in cyc]
        eqs = [sp.diff(L, u) - p for u, p in zip(uc, p_syms)]
        if any(sp.diff(e, u2, 2) != 0 for e in eqs for u2 in uc):
            raise ValueError("dL/dq_c' is not linear in the cyclic velocities (L is not quadratic in them): "
                             "Routh's reduction needs a unique solution for them")
        A, b = sp.linear_eq_to_matrix(eqs, uc)
        if self._identically_zero(A.det()):
            raise ValueError("the cyclic velocities are not determined by their momenta (the block of the "
                             "mass matrix of the eliminated coordinates is singular)")
        sol = A.LUsolve(b)
        sub = dict(zip(uc, sol))
        routhian = sum(p * u for p, u in zip(p_syms, uc)) - L
        reduced = (-routhian).xreplace(sub)
        # tidy with the momenta as symbols (numbers, floats above all, stop sympy's cancellations)
        reduced = _tidy(sp.together(reduced)).xreplace(dict(zip(p_syms, [values[q] for q in cyc])))
        keep = [q for q in self.coordinates if q not in values]
        return LagrangianSystem(self._from_symbols(reduced), keep, self.t, constraints=self.constraints,
                                velocity_constraints=self.velocity_constraints,
                                dissipation=self.dissipation, forces=self.forces or None)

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
            without constraints): the holonomic constraints are enforced as
            ``g'' + 2 alpha g' + alpha^2 g = 0`` and the velocity constraints as
            ``c' + alpha c = 0``, so round-off and truncation errors that move the state off the
            constraint surface decay like ``exp(-alpha t)`` instead of accumulating. ``0``
            switches it off.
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
        >>> import numpy as np
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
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
        if self.velocity_constraints:
            extra += f", velocity_constraints={len(self.velocity_constraints)}"
        return f"LagrangianSystem(coordinates=[{names}]{extra})"


class NumericLagrangianSystem:
    """Numeric form of a :class:`LagrangianSystem` with parameters substituted.

    State vector ``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)``. Usually made by
    :meth:`LagrangianSystem.to_numeric`.

    Parameters
    ----------
    system : LagrangianSystem
        The symbolic system.
    parameter_values : mapping
        Value of every parameter of the system (SI units), keyed by symbol or by name.
    baumgarte : float, default ``DEFAULT_BAUMGARTE`` (10 1/s)
        Rate of the constraint stabilisation, >= 0 (see :meth:`LagrangianSystem.to_numeric`).
    _reference : {"plain", "numpy"}, default "plain"
        Private: the arithmetic of the uncompiled path. ``"numpy"`` (the package's own systems)
        applies only where numba runs: without it (the live book in the browser, or
        ``MECHANICS_DISABLE_NUMBA=1``) the uncompiled path is all there is, and the plain one
        runs the generated code that numba compiles on a desktop (for the double pendulum 4 µs a call
        in plain Python, against 21 µs for numpy).

    Attributes
    ----------
    system : LagrangianSystem
        The symbolic system.
    n : int
        Number of coordinates (the state has ``2 n`` entries).
    m : int
        Number of constraints, holonomic and velocity ones together (the number of
        :attr:`LagrangianSystem.multipliers`).
    baumgarte : float
        Rate (1/s) of the constraint stabilisation (see :meth:`LagrangianSystem.to_numeric`).
    parameter_values : dict
        The parameter values, keyed by name.

    Raises
    ------
    ValueError
        If ``baumgarte`` is negative or not finite, a parameter has no value, a value is not
        finite or a key is unknown, or the dissipation function is negative for these values.

    Examples
    --------
    A bead of mass 2 kg on a vertical circle of radius 1 m, in Cartesian coordinates with the
    constraint ``x^2 + y^2 - l^2 = 0``: at the bottom, moving at 3 m/s, the circle pushes up
    with ``m g + m v^2 / l = 37.62`` N.

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, NumericLagrangianSystem
    >>> t, m, g, l = sp.symbols("t m g l", positive=True)
    >>> x, y = sp.Function("x")(t), sp.Function("y")(t)
    >>> bead = LagrangianSystem(m * (x.diff(t)**2 + y.diff(t)**2) / 2 - m * g * y, [x, y], t,
    ...                         constraints=[x**2 + y**2 - l**2])
    >>> num = NumericLagrangianSystem(bead, {"m": 2.0, "g": 9.81, "l": 1.0})
    >>> num
    NumericLagrangianSystem(n=2, constraints=1, parameters={'m': 2.0, 'g': 9.81, 'l': 1.0})
    >>> num.constraint_forces(0.0, [0.0, -1.0, 3.0, 0.0]).round(6).tolist()
    [0.0, 37.62]
    """

    def __init__(self, system: LagrangianSystem, parameter_values: Mapping, *,
                 baumgarte: float = DEFAULT_BAUMGARTE, _reference: str = "plain"):
        if _reference not in ("plain", "numpy"):
            raise ValueError(f"_reference must be 'plain' or 'numpy', got {_reference!r}")
        self.system = system
        self.n = n = len(system.coordinates)
        self.m = len(system.multipliers)
        self._mh = len(system.constraints)  # the first _mh of the m constraints are holonomic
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
        # numpy (lambdify and numpy.linalg.solve): the arithmetic of the book's stored numbers, beside
        # the compiled path; without numba (the browser), the generated code as plain Python instead
        self._numpy_reference = _reference == "numpy" and numba_enabled()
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
        use): :func:`mechanics.integrate.simulate` then runs a compiled integrator, and names
        the rows of the :class:`~mechanics.Trajectory` it returns after the coordinates.
        """
        rhs = self._rhs
        if getattr(rhs, "state_names", None) is None:
            rhs.state_names = self._state_names
        return rhs

    def energy(self, y) -> np.ndarray:
        """Energy function ``h(q, q')`` at one state ``(2n,)``, many ``(2n, N)``, or a Trajectory.

        Parameters
        ----------
        y : array_like or Trajectory
            A state ``(q_1..q_n, q'_1..q'_n)`` of shape ``(2n,)``, states ``(2n, N)``, or a
            :class:`~mechanics.Trajectory` of this system.

        Returns
        -------
        float or ndarray
            ``h = sum q' dL/dq' - L`` in J (a float for one state, shape ``(N,)`` otherwise).

        Raises
        ------
        ValueError
            If the Lagrangian depends explicitly on time (no conserved energy function), ``y``
            has the wrong shape, or the Trajectory belongs to another system.

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, k = sp.symbols("t m k", positive=True); x = sp.Function("x")(t)
        >>> num = LagrangianSystem(m * x.diff(t)**2 / 2 - k * x**2 / 2, [x], t).to_numeric({m: 2.0, k: 8.0})
        >>> num.energy([1.0, 0.0])
        4.0
        >>> tr = num.simulate([1.0, 0.0], (0.0, 1.0), t_eval=[0.0, 0.5, 1.0])
        >>> [round(float(e), 6) for e in num.energy(tr)]
        [4.0, 4.0, 4.0]
        """
        h = self._code.h
        if h is None:
            raise ValueError("the Lagrangian depends explicitly on t: no energy function is conserved")
        if isinstance(y, Trajectory):
            y = self._check_trajectory(y, "y").y
        y = self._states(y)
        n = self.n
        val = h(y[:n], y[n:], tuple(self._params))
        return np.broadcast_to(np.asarray(val, dtype=float), y.shape[1:]).copy() if y.ndim > 1 else float(val)

    # -- evaluation along trajectories ----------------------------------------------------------
    @cached_property
    def _state_names(self) -> dict:
        """The names of the state rows (keyword arguments of :meth:`Trajectory.named`)."""
        system = self.system
        names = tuple(str(q.func) for q in system.coordinates)
        if len(set(names)) < len(names):  # same name, other assumptions
            names = tuple(str(q) for q in system.coordinates)
        return {"coordinates": names, "symbols": tuple(system.coordinates) + tuple(system.velocities)}

    def _check_trajectory(self, traj: Trajectory, name: str = "trajectory") -> Trajectory:
        """``traj`` if it can be a trajectory of this system, else ValueError saying why."""
        n = self.n
        mine = self._state_names
        ours = ", ".join(mine["coordinates"])
        if traj.n_state != 2 * n:
            raise ValueError(f"{name} has states of {traj.n_state} rows, but this system's state "
                             f"(q, q') with q = ({ours}) has {2 * n}: it is a trajectory of another system")
        if traj.symbols is not None:
            same = tuple(traj.symbols) == mine["symbols"]
        elif traj.coordinates is not None:
            same = tuple(traj.coordinates) == mine["coordinates"]
        else:
            same = traj.names is None or tuple(traj.names) == mine["coordinates"] + tuple(
                f"{c}_dot" for c in mine["coordinates"])
        if not same:
            theirs = ", ".join(traj.names) if traj.names is not None else "?"
            raise ValueError(f"{name} is a trajectory of another system: its state is ({theirs}), this "
                             f"system's coordinates are ({ours})")
        return traj

    def _columns(self, trajectory_or_t, y=None):
        if y is None:
            traj = trajectory_or_t
            if not isinstance(traj, Trajectory):
                raise ValueError("pass a Trajectory, or times t and states y of shape (2n, N)")
            self._check_trajectory(traj)
            t, y = traj.t, traj.y
        else:
            y = self._states(y)
            t = np.asarray(trajectory_or_t, dtype=float)
            if y.ndim == 1:
                return np.atleast_1d(t).astype(float), y[:, None], True
        t = np.broadcast_to(np.asarray(t, dtype=float), y.shape[1:])
        return t, y, False

    def evaluate(self, expr, trajectory_or_t, y=None):
        """The samples of a sympy expression along a trajectory (or at given times and states).

        Parameters
        ----------
        expr : sympy expression, or a Matrix, list, tuple or dict of them
            Any expression in ``t``, the coordinates ``q_i(t)`` (the sympy functions of the
            :class:`LagrangianSystem`), their velocities ``q_i(t).diff(t)`` and the parameters
            (which take this system's values): a momentum (``system.momenta[phi]``), a force, a
            height. Accelerations ``q_i(t).diff(t, 2)`` are allowed: they are replaced by the
            accelerations of the equations of motion at each state (a numeric solve, without the
            constraint stabilisation), as are the multipliers ``lambda_k(t)`` of a constrained
            system. A symbol or function of ``t`` that matches by name (a ``Symbol("m")`` for the
            system's ``Symbol("m", positive=True)``, another ``Symbol("t")``) is taken as it.
        trajectory_or_t : Trajectory or array_like
            A :class:`~mechanics.Trajectory` of this system, or times ``t`` (s) with ``y``.
        y : array_like, optional
            States ``(2n,)`` or ``(2n, N)`` at the times ``trajectory_or_t`` (broadcast).

        Returns
        -------
        float or ndarray
            Shape ``(N,)`` (a constant expression is broadcast), a float for one state ``(2n,)``;
            a Matrix of shape ``(r, c)`` gives ``(r, c, N)``, a list of ``k`` expressions
            ``(k, N)``, a dict a dict of the same keys.

        Raises
        ------
        ValueError
            If the Trajectory belongs to another system (other coordinates or state size), the
            states have the wrong shape, ``expr`` is not a sympy expression, or it contains symbols
            that are not parameters or functions of ``t`` that are not coordinates (they are named),
            or third or higher time derivatives of a coordinate.

        Notes
        -----
        Each distinct expression is compiled once (``lambdify`` with common subexpressions, for
        all parameter sets of the same :class:`LagrangianSystem`) and evaluated on all samples
        at once; only accelerations and multipliers need one numeric solve per sample.

        Examples
        --------
        >>> import numpy as np
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, l, g = sp.symbols("t m l g", positive=True)
        >>> theta = sp.Function("theta")(t)
        >>> L = m * l**2 * theta.diff(t)**2 / 2 + m * g * l * sp.cos(theta)
        >>> system = LagrangianSystem(L, [theta], t)
        >>> num = system.to_numeric({m: 2.0, l: 0.5, g: 9.81})
        >>> tr = num.simulate([0.0, 1.0], (0.0, 1.0), t_eval=[0.0, 1.0])
        >>> p = num.evaluate(system.momenta[theta], tr)        # m l^2 theta'
        >>> bool(np.allclose(p, 0.5 * tr["theta_dot"]))
        True
        >>> float(num.evaluate(-l * sp.cos(theta), 0.0, [0.0, 1.0]))   # height of the bob
        -0.5
        >>> num.evaluate(sp.Matrix([[m, l]]), tr).shape
        (1, 2, 2)
        """
        t, Y, single = self._columns(trajectory_or_t, y)
        flat, rebuild = _expression_structure(expr)
        f, uses_solve = _evaluator(self, flat)
        n, N = self.n, Y.shape[1]
        if uses_solve:
            sol = np.array([self._solve(t[k], Y[:, k], exact=True) for k in range(N)], dtype=float)
            sol = sol.reshape(N, n + self.m).T
            acc, lam = list(sol[:n]), list(sol[n:])
        else:
            acc, lam = [0.0] * n, [0.0] * self.m
        kvals = list(map(float, self._params[:len(self._code.params)]))
        with np.errstate(all="ignore"):
            vals = f(t, list(Y[:n]), list(Y[n:]), acc, lam, kvals)
        out = [np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in vals]
        return rebuild([float(v[0]) if single else v.copy() for v in out], single)

    def momenta(self, trajectory_or_t, y=None) -> np.ndarray:
        """The generalised momenta ``p_i = dL/dq'_i`` (:attr:`LagrangianSystem.momenta`) at every sample.

        Parameters
        ----------
        trajectory_or_t, y
            As in :meth:`evaluate`: a Trajectory of this system, or times and states.

        Returns
        -------
        ndarray
            Shape ``(n, N)`` in the order of the coordinates (``(n,)`` for one state).

        Raises
        ------
        ValueError
            As :meth:`evaluate` (a trajectory of another system, states of the wrong shape).

        Examples
        --------
        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m = sp.symbols("t m", positive=True); x = sp.Function("x")(t)
        >>> num = LagrangianSystem(m * x.diff(t)**2 / 2, [x], t).to_numeric({m: 3.0})
        >>> num.momenta(0.0, [0.0, 2.0])
        array([6.])
        """
        system = self.system
        return self.evaluate([system.momenta[q] for q in system.coordinates], trajectory_or_t, y)

    def multiplier_values(self, trajectory, y=None) -> np.ndarray:
        """The Lagrange multipliers ``lambda_k`` (then ``mu_j``) at every sample, shape ``(m, N)``.

        In the order of :attr:`LagrangianSystem.multipliers`: the holonomic constraints first,
        then the velocity constraints.

        Pass a :class:`~mechanics.Trajectory`, or times ``t`` and states ``y`` (``(2n,)`` or
        ``(2n, N)``). Computed from the equations of motion without the stabilisation terms.
        For a trajectory in which one-sided constraints were released (``info["active"]``, see
        :meth:`simulate`) each sample is computed with the constraints active there, and a
        released constraint's multiplier is 0; times and states alone are always computed with
        every constraint active.
        """
        if not self.m:
            raise ValueError("the system has no constraints, hence no multipliers")
        if y is None and isinstance(trajectory, Trajectory) and "active" in trajectory.info:
            from ._unilateral import multipliers_with_releases
            return multipliers_with_releases(self, trajectory)
        t, Y, single = self._columns(trajectory, y)
        out = np.empty((self.m, Y.shape[1]))
        for k in range(Y.shape[1]):
            out[:, k] = self._solve(t[k], Y[:, k], exact=True)[self.n:]
        return out[:, 0] if single else out

    def constraint_forces(self, trajectory, y=None) -> np.ndarray:
        """Generalised constraint forces ``Q_i = sum_k lambda_k dg_k/dq_i + sum_j mu_j a_ji``, shape ``(n, N)``.

        ``a_ji = dc_j/dq'_i`` are the coefficients of the velocity constraints
        ``c_j = a_j . q' + b_j = 0`` (:attr:`LagrangianSystem.velocity_constraints`): for a
        coin rolling on the ground, the friction force that keeps its contact point at rest.

        Pass a :class:`~mechanics.Trajectory` (or times and states, as in :meth:`multiplier_values`).
        For Cartesian coordinates these are the Cartesian components of the constraint force
        (for the pendulum, the rod's pull on the bob). After the release of a one-sided
        constraint (:meth:`simulate`) its force is 0.

        The force ``lambda_k grad g_k`` does not depend on how a constraint is written, but the
        multiplier does: writing ``g = (x^2 + y^2 - l^2)/2`` instead of ``x^2 + y^2 - l^2`` doubles
        ``lambda``, and ``l - sqrt(x^2 + y^2)`` flips its sign. Read forces from this method (or
        from ``lambda |grad g|``), not from ``lambda`` alone.
        """
        t, Y, single = self._columns(trajectory, y)
        lam = self.multiplier_values(trajectory) if y is None else self.multiplier_values(t, Y)
        J = self._evaluate(self._code.G, t, Y[:self.n])  # (m, n, N)
        out = np.einsum("kiN,kN->iN", J, lam)
        return out[:, 0] if single else out

    def constraint_residual(self, trajectory, y=None) -> tuple:
        """How far the states are from satisfying the constraints (zero for an exact motion).

        Parameters
        ----------
        trajectory : Trajectory or array_like
            A :class:`~mechanics.Trajectory` of this system, or times ``t`` (s) with ``y``.
        y : array_like, optional
            States ``(2n,)`` or ``(2n, N)``.

        Returns
        -------
        g : ndarray
            Shape ``(m_h, N)``: the holonomic constraints ``g_k`` (``m_h = len(system.constraints)``;
            no rows without holonomic constraints).
        w : ndarray
            Shape ``(m, N)``: the velocity-level residual of every constraint, ``dg_k/dt`` for
            the holonomic ones, then ``c_j = a_j . q' + b_j`` for the velocity constraints
            (:attr:`LagrangianSystem.velocity_constraints`). Without velocity constraints
            ``(g, w)`` is ``(g, g')``, each ``(m, N)``. For one state, shapes ``(m_h,)`` and ``(m,)``.

        Raises
        ------
        ValueError
            If the system has no constraints, or the states or trajectory do not fit it.

        Examples
        --------
        A skate (knife edge) at ``(x, y)`` heading ``phi`` may move only along its blade,
        ``-sin(phi) x' + cos(phi) y' = 0``; moving sideways at 1 m/s violates it by 1 m/s:

        >>> import sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t = sp.symbols("t")
        >>> x, y, phi = (sp.Function(s)(t) for s in ("x", "y", "phi"))
        >>> L = (x.diff(t)**2 + y.diff(t)**2 + phi.diff(t)**2) / 2
        >>> skate = LagrangianSystem(L, [x, y, phi], t,
        ...                          velocity_constraints=[-sp.sin(phi) * x.diff(t) + sp.cos(phi) * y.diff(t)])
        >>> g, w = skate.to_numeric().constraint_residual(0.0, [0, 0, 0, 0, 1, 0])
        >>> g.shape, w.tolist()
        ((0,), [1.0])
        """
        if not self.m:
            raise ValueError("the system has no constraints")
        t, Y, single = self._columns(trajectory, y)
        g, gd = self._code.g_gdot
        n = self.n
        G = self._evaluate(g, t, Y[:n])[:, 0, :] if self._mh else np.zeros((0, Y.shape[1]))
        GD = self._evaluate(gd, t, Y[:n], Y[n:])[:, 0, :]
        return (G[:, 0], GD[:, 0]) if single else (G, GD)

    def consistent_state(self, y, t: float = 0.0) -> np.ndarray:
        """The state nearest to ``y`` on the constraint surface: ``g = 0``, ``g' = 0`` and ``c = 0``.

        The coordinates are corrected by Newton steps of least norm (``dq = -G^+ g``, holonomic
        constraints only: velocity constraints do not restrict the coordinates), then the
        velocities projected onto the space the constraints allow (least-norm correction, for
        ``g' = 0`` and the velocity constraints ``a . q' + b = 0`` together). Use it to build an
        initial state for :meth:`simulate` from approximate values.
        """
        y = self._state(y).copy()
        if not self.m:
            return y
        n, mh = self.n, self._mh
        g, gd = self._code.g_gdot
        G = self._code.G
        for _ in range(50 if mh else 0):
            r = np.asarray(g(t, y[:n], self._params), dtype=float).reshape(mh)
            if np.abs(r).max() < 1e-15 * (1 + np.abs(y[:n]).max()):
                break
            J = np.asarray(G(t, y[:n], self._params), dtype=float).reshape(self.m, n)[:mh]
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
        lam = (self.multiplier_values(trajectory) if y is None else self.multiplier_values(t, Y)) if self.m \
            else np.zeros((0, Y.shape[1]))
        n = self.n
        out = np.array([float(f(t[k], Y[:n, k], Y[n:, k], lam[:, k], self._params)) for k in range(Y.shape[1])])
        return out[0] if single else out

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate from ``y0 = (q, q')`` with :func:`mechanics.integrate.simulate`.

        With constraints, ``y0`` must satisfy ``g = 0`` and ``g' = 0``, and every velocity
        constraint ``a_j . q' + b_j = 0`` (see :meth:`consistent_state`); the motion is
        integrated as an ODE in all ``n`` coordinates with the multipliers solved for at every
        step (holonomic constraints differentiated twice, velocity constraints once, with
        Baumgarte stabilisation), which keeps the integrator's own constraint residual at the
        level of its tolerance over long runs, without drift. The samples are then projected
        back onto ``g = 0``, ``g' = 0``, ``c = 0`` (the interpolation between the integrator's
        steps moves them off by its error; the velocity conditions are linear in ``q'``, so
        that step is exact), which puts their residual at round-off, and
        ``Trajectory.info["projected"]`` is ``True``; ``info["compiled"]`` says whether the compiled
        integrator ran. The rows of the trajectory are named after the coordinates
        (``traj["x"]``, ``traj["x_dot"]``, ``traj.q``, ``traj.qdot``).

        One-sided constraints ``g_k >= 0`` (:attr:`LagrangianSystem.unilateral`): one that ``y0``
        touches (``g_k = 0``, ``g_k' = 0``) holds as long as its multiplier pushes,
        ``lambda_k >= 0`` (the exact multiplier, without the stabilisation terms). At the
        instant ``lambda_k`` would turn negative (the constraint would have to pull) it is
        released: the motion continues as that of the same Lagrangian without it, to the end
        of ``t_span``, and the samples (``t_eval`` honoured on both sides) are stitched into
        one :class:`~mechanics.Trajectory`. One that ``y0`` does not touch (``g_k > 0``, or
        ``g_k = 0`` moving away) starts released. A start where it would already have to
        pull releases it at ``t0``. ``Trajectory.info`` then holds

        * ``"released"``: list of ``(t, k)``, the release times and constraint indices (from 0);
        * ``"contact"``: ``[]``, or ``[(t, k)]`` if the free motion reached ``g_k = 0`` again
          (the particle falls back onto the surface, the slack string tightens). That would
          be an impact, which is not modelled: **the trajectory stops at that instant** (its
          last sample, when ``t_eval`` is not given; no samples after it);
        * ``"active"``: bool array ``(m, N)``, which constraints held at each sample (a sample
          at a release instant belongs to the motion before it).

        :meth:`multiplier_values`, :meth:`constraint_forces` and :meth:`energy_rate` of such a
        trajectory use the constraints active at each sample, and give 0 for a released one;
        :meth:`constraint_residual` gives every ``g_k``, so for a released one the gap
        ``g_k > 0``. One-sided constraints need an integrator that locates events (not
        ``method="gauss-legendre"``), forward time (``t1 > t0``), and no ``events`` option.
        A penetration shallower than ``1e-8 (1 + |q|)`` in the coordinates is not counted as
        a contact.

        Raises
        ------
        ValueError
            If ``y0`` has the wrong shape, or violates a constraint (the message gives the
            residual, ``a.q' + b`` for a velocity constraint): for a one-sided constraint, if ``y0`` lies in its forbidden region
            ``g_k < 0``, or on its surface moving into it.

        Examples
        --------
        A particle sliding from rest near the top of a smooth sphere leaves it where
        ``cos(theta) = (2/3) cos(theta0)``:

        >>> import numpy as np, sympy as sp
        >>> from mechanics import LagrangianSystem
        >>> t, m, g, R = sp.symbols("t m g R", positive=True)
        >>> x, y = sp.Function("x")(t), sp.Function("y")(t)
        >>> L = m * (x.diff(t)**2 + y.diff(t)**2) / 2 - m * g * y
        >>> ball = LagrangianSystem(L, [x, y], t, constraints=[sp.Ge(x**2 + y**2, R**2)])
        >>> ball.unilateral
        [0]
        >>> num = ball.to_numeric({m: 1.0, g: 9.81, R: 1.0})
        >>> th0 = 0.1
        >>> run = num.simulate([np.sin(th0), np.cos(th0), 0.0, 0.0], (0.0, 2.0))
        >>> (t_release, k), = run.info["released"]
        >>> x_r, y_r = run.y[:2, run.t == t_release][:, 0]
        >>> print(f"{y_r:.6f} {2 / 3 * np.cos(th0):.6f} {k}")
        0.663336 0.663336 0
        """
        if self.system.unilateral:
            from ._unilateral import simulate_unilateral
            return simulate_unilateral(self, self._state(y0, "y0"), t_span, t_eval, options)
        return self._simulate_active(y0, t_span, t_eval, **options)

    def _simulate_active(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """:meth:`simulate` with every constraint held as an equation ``g_k = 0``."""
        y0 = self._state(y0, "y0")
        if self.m and np.all(np.isfinite(y0)):
            t0 = float(t_span[0]) if np.ndim(t_span) == 1 and len(t_span) == 2 else 0.0
            g, gd = self.constraint_residual(np.array(t0), y0)
            n, mh = self.n, self._mh
            tol_g = 1e-10 * (1.0 + np.abs(y0[:n]).max())
            tol_gd = 1e-10 * (1.0 + np.abs(y0[n:]).max())
            bad_g = g.size and np.abs(g).max() > tol_g
            bad_gd = mh and np.abs(gd[:mh]).max() > tol_gd
            bad_c = self.m > mh and np.abs(gd[mh:]).max() > tol_gd
            if bad_g or bad_gd or bad_c:
                parts = []
                if mh:
                    parts.append(f"residual g = {np.array2string(g, precision=3)}, "
                                 f"dg/dt = {np.array2string(gd[:mh], precision=3)}")
                if self.m > mh:
                    parts.append("velocity-constraint residual a.q' + b = "
                                 f"{np.array2string(gd[mh:], precision=3)}")
                raise ValueError(
                    f"y0 violates the constraints: {'; '.join(parts)} (allowed {tol_g:.1e} for g, "
                    f"{tol_gd:.1e} at the velocity level); start on the constraint surface "
                    "(NumericLagrangianSystem.consistent_state projects a state)")
        traj = _simulate(self.rhs, y0, t_span, t_eval=t_eval, **options)
        if self.m:
            y = self._project(traj.t, traj.y)
            traj = Trajectory(t=traj.t, y=y, nfev=traj.nfev, method=traj.method,
                              info={**traj.info, "projected": True})
        return traj.named(**self._state_names)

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
        """Project samples onto ``g = 0`` (least-norm Newton steps) and then ``g' = 0`` and ``c = 0``
        (one least-norm step: the velocity-level conditions are linear in the velocities).

        The integrator's steps stay on the constraint surface (Baumgarte stabilisation), but
        samples interpolated between steps (``t_eval``) are off it by the interpolation error;
        this correction, of that size, puts them back.
        """
        n, mh = self.n, self._mh
        Y = np.array(Y, dtype=float)
        g, gd = self._code.g_gdot
        G = self._code.G
        tt = np.broadcast_to(np.asarray(t, dtype=float), Y.shape[1:]).copy()
        for _ in range(iterations if mh else 0):
            J = np.moveaxis(self._evaluate(G, tt, Y[:n]), -1, 0)[:, :mh]  # (N, mh, n)
            r = self._evaluate(g, tt, Y[:n])[:, 0, :].T  # (N, mh)
            Y[:n] -= np.einsum("kmi,km->ik", J, np.linalg.solve(J @ np.swapaxes(J, 1, 2), r[..., None])[..., 0])
        J = np.moveaxis(self._evaluate(G, tt, Y[:n]), -1, 0)
        r = self._evaluate(gd, tt, Y[:n], Y[n:])[:, 0, :].T
        Y[n:] -= np.einsum("kmi,km->ik", J, np.linalg.solve(J @ np.swapaxes(J, 1, 2), r[..., None])[..., 0])
        return Y

    def __repr__(self) -> str:
        extra = f", constraints={self._mh}" if self._mh else ""
        if self.m > self._mh:
            extra += f", velocity_constraints={self.m - self._mh}"
        return f"NumericLagrangianSystem(n={self.n}{extra}, parameters={self.parameter_values})"


# -- evaluation of expressions along trajectories ----------------------------------------------
_EVALUATORS = weakref.WeakKeyDictionary()


def _evaluator(num: "NumericLagrangianSystem", flat: list):
    """``(f, uses_solve)`` for the expressions ``flat``: ``f(t, q, u, a, lam, k)`` (numpy, cached
    per :class:`LagrangianSystem` and expressions) and whether accelerations or multipliers occur."""
    system, code = num.system, num._code
    cache = _EVALUATORS.setdefault(system, {})
    key = tuple(flat)
    hit = cache.get(key)
    if hit is not None:
        return hit
    t, n, m = system.t, num.n, num.m
    coords = system.coordinates
    params = list(code.params)
    a_sym = list(sp.symbols(f"_a0:{n}", real=True))
    lam_sym = list(sp.symbols(f"_lam0:{m}", real=True)) if m else []
    k_sym = [sp.Symbol(f"_k{i}") for i in range(len(params))]
    by_name = {}
    for p in params:
        by_name.setdefault(p.name, []).append(p)
    out = []
    for e in flat:
        rename = {}
        for s in e.free_symbols:
            if s in params or s == t or not isinstance(s, sp.Symbol):
                continue
            if s.name == t.name:
                rename[s] = t
            elif len(by_name.get(s.name, [])) == 1:
                rename[s] = by_name[s.name][0]
        if rename:
            e = e.xreplace(rename)
        for d in e.atoms(sp.Derivative):
            if d.expr in coords and set(d.variables) == {t} and d.derivative_count > 2:
                raise ValueError(f"expr contains {d}: third and higher time derivatives of the coordinates "
                                 "are not determined by the state (q, q')")
        e = e.xreplace({q.diff(t, 2): a for q, a in zip(coords, a_sym)})
        e = system._to_symbols(e).xreplace(dict(zip(system.multipliers, lam_sym)))
        funcs = sorted((str(f) for f in e.atoms(AppliedUndef)), key=str)
        derivs = sorted((str(system._from_symbols(d)) for d in e.atoms(sp.Derivative)), key=str)
        if funcs or derivs:
            raise ValueError(f"expr contains {', '.join(derivs + funcs)}, which are not among the coordinates "
                             f"{[str(q) for q in coords]}, their velocities and accelerations"
                             + (f" or the multipliers {[str(x) for x in system.multipliers]}" if m else ""))
        extra = e.free_symbols - {t} - set(system._q) - set(system._u) - set(a_sym) - set(lam_sym) - set(params)
        if extra:
            raise ValueError(f"expr contains the symbols {sorted(map(str, extra))}, which are not parameters of "
                             f"the system (its parameters are {sorted(map(str, params))}); substitute values "
                             "for them first")
        out.append(e.xreplace(dict(zip(params, k_sym))))
    uses_solve = any(e.has(*a_sym, *lam_sym) for e in out) if (a_sym or lam_sym) else False
    f = sp.lambdify((t, list(system._q), list(system._u), a_sym, lam_sym, k_sym), out, modules="numpy", cse=True)
    cache[key] = (f, uses_solve)
    return f, uses_solve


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
                 [sp.srepr(g) for g in system.constraints], sp.srepr(system.dissipation), forces,
                 [sp.srepr(c) for c in system.velocity_constraints]))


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
        self.m = len(system.multipliers)
        self.mh = len(system.constraints)
        self.params = sorted(system.parameters, key=lambda s: (str(s), sp.srepr(s)))
        self._k = [sp.Symbol(f"_k{i}") for i in range(len(self.params))]
        self._alpha = sp.Symbol(f"_k{len(self.params)}")
        self._ksubs = dict(zip(self.params, self._k))
        self.canonical_possible = not (system.multipliers or system.dissipation != 0 or system.forces)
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
        """``W(t, q, p)``: the rows ``dg_k/dq`` of the holonomic constraints, then ``a_j`` of the
        velocity constraints (``(m, n)``); the first ``mh`` rows are the holonomic Jacobian."""
        system = self.system
        return sp.lambdify((system.t, system._q, self._kargs()), system._W_sym.xreplace(self._ksubs).tolist(),
                           modules="numpy", cse=True)

    @cached_property
    def g_gdot(self):
        """``(g(t, q, p), w(t, q, u, p))``: the ``mh`` holonomic residuals ``g_k`` and the ``m``
        velocity-level residuals, ``g_k'`` then ``c_j = a_j . q' + b_j``."""
        system = self.system
        g = sp.lambdify((system.t, system._q, self._kargs()), system._g_sym.xreplace(self._ksubs).tolist(),
                        modules="numpy", cse=True)
        gd = sp.lambdify((system.t, system._q, system._u, self._kargs()),
                         system._vres_sym.xreplace(self._ksubs).tolist(), modules="numpy", cse=True)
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
