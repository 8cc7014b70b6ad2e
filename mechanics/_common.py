"""Private helpers that several modules of the package share.

Nothing here is public API. The helpers sit in one private module so that the deriving modules
(:mod:`mechanics.lagrangian`, :mod:`mechanics.hamiltonian`, :mod:`mechanics.small_oscillations`,
:mod:`mechanics.noether`) can use them without importing each other: this module imports no
other module of the package except :mod:`mechanics._validation`, and takes systems by duck typing.

* :func:`_match_parameters`: ``{symbol: float}`` from parameter values keyed by symbol or name.
* :func:`_lambdify_state`: the numeric ``f(t, y)`` of a symbolic function of a system's state.
* :func:`_expression_structure`: the scalar expressions of an expression, Matrix, list or dict, and how to
  put their samples back in that shape (``evaluate`` of the numeric systems).
* :func:`_states_of`: the states of a trajectory checked against a system's state names.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import sympy as sp

from ._validation import finite

__all__: list = []


def _parameter_keys(params: set, parameter_values: Mapping):
    """``(symbol, key, value)`` for each item of ``parameter_values``, keyed by symbol or by name.

    A symbol whose assumptions differ from the system's (``Symbol('m')`` against
    ``Symbol('m', positive=True)``) matches by name. ValueError for an unknown, ambiguous or repeated key.
    """
    by_name = {}
    for p in params:
        by_name.setdefault(str(p), []).append(p)
    seen = set()
    for key, value in dict(parameter_values).items():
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
        if sym in seen:
            raise ValueError(f"parameter {key} is given twice")
        seen.add(sym)
        yield sym, key, value


def _match_parameters(params: set, parameter_values: Mapping) -> dict:
    """``{symbol: float}`` from values keyed by symbol or by name (ValueError naming what is wrong)."""
    subs = {}
    for sym, key, value in _parameter_keys(params, parameter_values):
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


def _lambdify_state(system, expr, parameter_values: Mapping):
    """Numeric ``f(t, y)`` (``y`` of shape ``(2n,)`` or ``(2n, N)``) of a symbolic state function.

    ``system`` is a :class:`~mechanics.LagrangianSystem` (used by duck typing: ``to_numeric``,
    ``parameters``, ``coordinates``, ``velocities``, ``t``); ``expr`` a sympy expression in its
    coordinates ``q(t)``, velocities ``q'(t)``, ``t`` and parameters. The parameter values are
    validated as by ``system.to_numeric``.
    """
    numeric = system.to_numeric(parameter_values)  # validates the parameter values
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


def _moved(module: str, moves: Mapping[str, object]):
    """Module ``__getattr__`` of a shim: names that moved or were renamed, with a DeprecationWarning.

    ``moves`` maps each old name of ``module`` (e.g. ``"mechanics.constrained"``) to the module
    it now lives in (e.g. ``"mechanics.hoop"``), or to a pair ``(module, new_name)`` when it was
    also renamed. Looking the old name up warns (pointing at the caller's line) and returns the
    object itself, so ``is`` comparisons with the new name hold.
    """
    import importlib
    import warnings

    def __getattr__(name: str):
        target = moves.get(name)
        if target is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        where, new = (target, name) if isinstance(target, str) else target
        warnings.warn(f"{module}.{name} is now {where}.{new}; use that name (the old one will be removed)",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(where), new)

    return __getattr__


def _expression_structure(expr):
    """``(flat, rebuild)``: the scalar sympy expressions of ``expr`` (an expression, Matrix, list,
    tuple or dict) and ``rebuild(values, single)`` putting their samples back in that shape."""
    if isinstance(expr, Mapping):
        keys = list(expr)
        flat, parts = [], []
        for k in keys:
            f, r = _expression_structure(expr[k])
            parts.append((len(flat), len(f), r))
            flat += f
        return flat, lambda vals, single: {k: r(vals[i:i + c], single) for k, (i, c, r) in zip(keys, parts)}
    if isinstance(expr, sp.MatrixBase):
        shape, items = expr.shape, list(expr)
    elif isinstance(expr, (list, tuple)):
        try:
            arr = np.array([e.tolist() if isinstance(e, sp.MatrixBase) else e for e in expr], dtype=object)
        except ValueError:
            raise ValueError("expr: a list of expressions must be rectangular (one shape for all "
                             "entries)") from None
        shape, items = arr.shape, list(arr.ravel())
    else:
        shape, items = (), [expr]
    flat = []
    for e in items:
        if isinstance(e, (list, tuple, sp.MatrixBase)):
            raise ValueError("expr: a nested list of expressions must be rectangular (one shape for all entries)")
        try:
            e = sp.sympify(e)
        except (sp.SympifyError, TypeError):
            raise ValueError(f"expr must be a sympy expression (or a Matrix, list or dict of them), "
                             f"got {e!r}") from None
        if not isinstance(e, sp.Expr):
            raise ValueError(f"expr must be a sympy expression (or a Matrix, list or dict of them), got {e!r}")
        flat.append(e)

    def rebuild(vals, single):
        if shape == ():
            return vals[0]
        arr = np.array(vals, dtype=float)
        return arr.reshape(shape + arr.shape[1:])

    return flat, rebuild


def _states_of(y, names, owner: str, name: str = "y"):
    """The states ``tr.y`` of a :class:`Trajectory` (checked against ``names``), or ``y`` itself.

    For the ``energy`` and friends of the system classes: a trajectory whose recorded state names
    differ from ``names`` (a trajectory of another system) or whose state has another size raises
    ``ValueError`` naming ``owner``; anything that is not a Trajectory is returned unchanged.
    """
    if not (hasattr(y, "n_state") and hasattr(y, "names") and hasattr(y, "y")):   # not a Trajectory
        return y
    names = tuple(names)
    if y.n_state != len(names) or (y.names is not None and tuple(y.names) != names):
        theirs = ", ".join(y.names) if y.names is not None else f"{y.n_state} unnamed rows"
        raise ValueError(f"{name} is a trajectory of another system: its state is ({theirs}), the state of "
                         f"{owner} is ({', '.join(names)})")
    return y.y
