"""Changes of generalised coordinates ``x^A = x^A(q, t)`` and the covariance of Lagrange's equations.

Report section 2.1.4 proves that Lagrange's equations keep their form in any generalised
coordinates. The proof rests on three chain-rule facts about ``x^A(q, t)``,

* ``x'^A = (dx^A/dq_b) q'_b + dx^A/dt``,
* ``d x'^A / d q'_a = d x^A / d q_a`` ("cancellation of the dots"),
* ``d x'^A / d q_a = d/dt (d x^A / d q_a)`` (partial and total derivatives commute),

and ends with the transformation law ``E_q = J^T E_x`` of the Euler-Lagrange expressions
``E = d/dt dL/dq' - dL/dq``, with the Jacobian ``J[A, a] = dx^A/dq_a``. The functions here build
those objects for any sympy change of coordinates, so that a chapter can check each step:

* :func:`as_plain_symbols` replaces ``q_a(t)``, ``q_a'(t)`` by plain symbols (for partial derivatives
  in which ``q`` and ``q'`` are independent variables);
* :func:`substitute_coordinates` writes an expression in the old coordinates in the new ones;
* :func:`chain_rule_residuals` returns the three facts above as residual matrices (all zero);
* :func:`covariance_residual` returns ``E_q - J^T E_x`` (zero for every Lagrangian, also for
  ``n < 3N`` coordinates of a constrained system).

Coordinates are sympy functions of the time symbol ``t``, as in :class:`mechanics.LagrangianSystem`.
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from .lagrangian import euler_lagrange

__all__ = ["as_plain_symbols", "substitute_coordinates", "transformation_jacobian",
           "chain_rule_residuals", "covariance_residual"]


def _functions(coordinates, t, name="coordinates") -> list:
    coords = list(coordinates)
    if not coords:
        raise ValueError(f"{name} must be a non-empty sequence of functions of t")
    for q in coords:
        if not (isinstance(q, sp.Expr) and getattr(q, "args", None) == (t,) and isinstance(q, sp.core.function.AppliedUndef)):
            raise ValueError(f"{name} must be undefined functions of t such as sp.Function('q')(t), got {q!r}")
    return coords


def as_plain_symbols(expr, coordinates: Sequence, t, q_symbols: Sequence, u_symbols: Sequence):
    """Replace ``q_a(t)`` by ``q_symbols[a]`` and ``q_a'(t)`` by ``u_symbols[a]`` (derivatives first).

    Parameters
    ----------
    expr : sympy expression or Matrix
        A function of the coordinates, their first derivatives and ``t``.
    coordinates : sequence of sympy functions of ``t``
    t : sympy Symbol
    q_symbols, u_symbols : sequences of sympy Symbols
        Plain symbols standing for the coordinates and the velocities.

    Returns
    -------
    sympy expression or Matrix
        ``expr`` with ``q`` and ``q'`` as independent plain symbols; ``t`` stays.

    Raises
    ------
    ValueError
        If ``coordinates`` are not functions of ``t``, or the symbol lists have the wrong length.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.coordinates import as_plain_symbols
    >>> t, q, u = sp.symbols('t q u'); x = sp.Function('x')(t)
    >>> as_plain_symbols(x.diff(t)**2 / 2 - x**2 / 2, [x], t, [q], [u])
    -q**2/2 + u**2/2
    """
    coords = _functions(coordinates, t)
    if len(q_symbols) != len(coords) or len(u_symbols) != len(coords):
        raise ValueError(f"q_symbols and u_symbols must have {len(coords)} entries each")
    out = sp.sympify(expr).subs(dict(zip([q.diff(t) for q in coords], u_symbols)))
    return out.subs(dict(zip(coords, q_symbols)))


def substitute_coordinates(expr, old_coordinates: Sequence, new_expressions: Sequence, t, max_order: int = 2):
    """Write an expression in the old coordinates ``x^A(t)`` in terms of the new ones.

    Parameters
    ----------
    expr : sympy expression or Matrix
        A function of ``x^A(t)`` and their time derivatives up to ``max_order``.
    old_coordinates : sequence of sympy functions of ``t``
        ``x^A(t)``.
    new_expressions : sequence of sympy expressions
        ``x^A(q(t), t)``, the old coordinates as functions of the new coordinates and time.
    t : sympy Symbol
    max_order : int, default 2
        Highest time derivative of ``x^A`` replaced (1 for a Lagrangian, 2 for the equations).

    Returns
    -------
    sympy expression or Matrix
        ``expr`` with every ``d^k x^A/dt^k`` replaced by the total derivative of ``x^A(q(t), t)``.

    Raises
    ------
    ValueError
        If the number of ``new_expressions`` differs from the number of old coordinates, the
        coordinates are not functions of ``t``, or ``max_order`` is negative.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.coordinates import substitute_coordinates
    >>> t = sp.Symbol('t'); r, phi = sp.Function('r')(t), sp.Function('phi')(t)
    >>> x, y = sp.Function('x')(t), sp.Function('y')(t)
    >>> T = (x.diff(t)**2 + y.diff(t)**2) / 2
    >>> sp.simplify(substitute_coordinates(T, [x, y], [r * sp.cos(phi), r * sp.sin(phi)], t))
    r(t)**2*Derivative(phi(t), t)**2/2 + Derivative(r(t), t)**2/2
    """
    old = _functions(old_coordinates, t, "old_coordinates")
    new = [sp.sympify(e) for e in new_expressions]
    if len(new) != len(old):
        raise ValueError(f"new_expressions must have {len(old)} entries (one per old coordinate), got {len(new)}")
    if int(max_order) != max_order or max_order < 0:
        raise ValueError(f"max_order must be a non-negative integer, got {max_order!r}")
    out = sp.sympify(expr)
    for order in range(int(max_order), 0, -1):  # highest derivatives first
        out = out.subs({x.diff(t, order): X.diff(t, order) for x, X in zip(old, new)})
    return out.subs(dict(zip(old, new)))


def transformation_jacobian(new_expressions: Sequence, coordinates: Sequence, t) -> sp.Matrix:
    """Jacobian ``J[A, a] = dx^A/dq_a`` of ``x^A(q(t), t)``, shape ``(len(x), len(q))``.

    Parameters
    ----------
    new_expressions : sequence of sympy expressions
        ``x^A(q(t), t)``, the old coordinates in terms of the new ones.
    coordinates : sequence of sympy functions of ``t``
        The new coordinates ``q_a(t)``.
    t : sympy Symbol
        The time.

    Returns
    -------
    sympy.Matrix, shape (len(new_expressions), len(coordinates))
        ``J[A, a] = dx^A/dq_a``.

    Raises
    ------
    ValueError
        If ``coordinates`` are not functions of ``t``.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.coordinates import transformation_jacobian
    >>> t = sp.Symbol('t'); r, phi = sp.Function('r')(t), sp.Function('phi')(t)
    >>> x, y = sp.Function('x')(t), sp.Function('y')(t)
    >>> transformation_jacobian([r * sp.cos(phi), r * sp.sin(phi)], [r, phi], t)
    Matrix([
    [cos(phi(t)), -r(t)*sin(phi(t))],
    [sin(phi(t)),  r(t)*cos(phi(t))]])
    """
    coords = _functions(coordinates, t)
    return sp.Matrix(list(new_expressions)).jacobian(coords)


def chain_rule_residuals(new_expressions: Sequence, coordinates: Sequence, t) -> dict:
    """The three chain-rule facts of the coordinate change ``x^A(q, t)`` as residual matrices.

    Parameters
    ----------
    new_expressions : sequence of sympy expressions
        ``x^A(q(t), t)``.
    coordinates : sequence of sympy functions of ``t``
        The new coordinates ``q_a(t)``.
    t : sympy Symbol

    Returns
    -------
    dict of sympy Matrix
        ``"velocity"``: ``x'^A - (dx^A/dq_b q'_b + dx^A/dt)``, shape ``(N, 1)``;
        ``"dots_cancel"``: ``d x'^A/d q'_a - d x^A/d q_a``, shape ``(N, n)``;
        ``"commute"``: ``d x'^A/d q_a - d/dt (d x^A/d q_a)``, shape ``(N, n)``.
        Each is simplified and is the zero matrix for every smooth change of coordinates.

    Raises
    ------
    ValueError
        If ``coordinates`` are not functions of ``t``.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.coordinates import chain_rule_residuals
    >>> t = sp.Symbol('t'); r, phi = sp.Function('r')(t), sp.Function('phi')(t)
    >>> x, y = sp.Function('x')(t), sp.Function('y')(t)
    >>> res = chain_rule_residuals([r * sp.cos(phi), r * sp.sin(phi)], [r, phi], t)
    >>> sorted(res), all(m.is_zero_matrix for m in res.values())
    (['commute', 'dots_cancel', 'velocity'], True)
    """
    coords = _functions(coordinates, t)
    n = len(coords)
    qs, us = sp.symbols(f"_cq0:{n}"), sp.symbols(f"_cu0:{n}")
    X = sp.Matrix(list(new_expressions))

    def plain(e):
        return as_plain_symbols(e, coords, t, qs, us)

    Xs, Xdot = plain(X), plain(X.diff(t))
    J = Xs.jacobian(qs)
    velocity = Xdot - (J * sp.Matrix(us) + Xs.diff(t))
    dots_cancel = Xdot.jacobian(us) - J
    commute = Xdot.jacobian(qs) - plain(X.jacobian(coords).diff(t))
    return {key: sp.simplify(m) for key, m in
            (("velocity", velocity), ("dots_cancel", dots_cancel), ("commute", commute))}


def covariance_residual(L_old, old_coordinates: Sequence, new_expressions: Sequence,
                        coordinates: Sequence, t) -> sp.Matrix:
    """``E_q - J^T E_x``: the transformation law of the Euler-Lagrange expressions (should be 0).

    Parameters
    ----------
    L_old : sympy expression
        The Lagrangian in the old coordinates ``x^A(t)``.
    old_coordinates : sequence of sympy functions of ``t``
        ``x^A(t)``.
    new_expressions : sequence of sympy expressions
        ``x^A(q(t), t)``.
    coordinates : sequence of sympy functions of ``t``
        The new coordinates ``q_a(t)``; there may be fewer of them than ``x^A`` (a constrained
        system), the law holds all the same.
    t : sympy Symbol

    Returns
    -------
    sympy Matrix, shape ``(n, 1)``
        ``E_q - J^T E_x(q)``, simplified, with ``E = d/dt dL/dq' - dL/dq`` computed by
        :func:`mechanics.euler_lagrange` in each set of coordinates and ``L_q = L_x(x(q, t))``.

    Raises
    ------
    ValueError
        If the coordinates are not functions of ``t`` or the numbers of expressions and old
        coordinates differ.

    Examples
    --------
    >>> import sympy as sp
    >>> from mechanics.coordinates import covariance_residual
    >>> t = sp.Symbol('t'); r, phi = sp.Function('r')(t), sp.Function('phi')(t)
    >>> x, y = sp.Function('x')(t), sp.Function('y')(t)
    >>> m, k = sp.symbols('m k', positive=True)
    >>> L = m * (x.diff(t)**2 + y.diff(t)**2) / 2 + k / sp.sqrt(x**2 + y**2)
    >>> covariance_residual(L, [x, y], [r * sp.cos(phi), r * sp.sin(phi)], [r, phi], t)
    Matrix([
    [0],
    [0]])
    """
    old = _functions(old_coordinates, t, "old_coordinates")
    coords = _functions(coordinates, t)
    L_new = substitute_coordinates(L_old, old, new_expressions, t, max_order=1)
    E_x = sp.Matrix([e.lhs for e in euler_lagrange(L_old, old, t)])
    E_q = sp.Matrix([e.lhs for e in euler_lagrange(L_new, coords, t)])
    J = transformation_jacobian(new_expressions, coords, t)
    return sp.simplify(E_q - J.T * substitute_coordinates(E_x, old, new_expressions, t))
