"""Scale-free numeric tests of symbolic expressions (private helpers of the derive modules).

A test "is this zero?" on a floating-point number needs a scale to compare with, and an
absolute threshold (``|x| < 1e-9``) makes the answer depend on the units: a Lagrangian in
electron units or multiplied by ``1e-12`` must give the same answers as in SI. The helpers here
take the scale from the expression itself:

* :func:`value_and_magnitude` evaluates an expression at a point together with its
  *magnitude*, a first-order bound of the rounding error in units of the machine epsilon
  (running error analysis): for a sum the sum of the magnitudes of its terms, for a product
  the sum of each factor's magnitude times the other factors, for ``f(a)`` the value plus
  ``|f'(a)|`` times the magnitude of ``a``. A value is zero "up to round-off" when it is a
  tiny fraction of its magnitude, i.e. when it arises from the cancellation of terms much
  larger than itself. The magnitude is homogeneous: multiplying the expression by a constant
  multiplies it by the same constant, so the ratio is unit-free.
* :func:`vanishes_identically` decides whether an expression is identically zero: symbolically
  when that is cheap (``== 0``, ``expand``), otherwise by that cancellation test at seeded random
  points (no ``sympy.simplify``: it is slow, unbounded and cannot prove a nonzero result).
"""

from __future__ import annotations

import cmath
import math
from typing import Mapping

import numpy as np
import sympy as sp

#: A value counts as zero when it is at most this fraction of its rounding magnitude.
ROUNDOFF = 1e-10


class _Undefined(Exception):
    """The expression cannot be evaluated at the point (a pole, a branch point, ...)."""


def _to_sympy(z: complex):
    return sp.Float(z.real) if z.imag == 0 else sp.Float(z.real) + sp.I * sp.Float(z.imag)


_DERIVATIVES: dict = {}

#: Fast paths: ``sympy function -> (value, derivative)`` in complex arithmetic.
_ELEMENTARY = {
    sp.sin: (cmath.sin, cmath.cos),
    sp.cos: (cmath.cos, lambda z: -cmath.sin(z)),
    sp.tan: (cmath.tan, lambda z: 1 / cmath.cos(z) ** 2),
    sp.exp: (cmath.exp, cmath.exp),
    sp.log: (cmath.log, lambda z: 1 / z),
    sp.sinh: (cmath.sinh, cmath.cosh),
    sp.cosh: (cmath.cosh, cmath.sinh),
    sp.tanh: (cmath.tanh, lambda z: 1 / cmath.cosh(z) ** 2),
}


def _derivative(func, nargs: int, i: int):
    """``(dummies, df/da_i)`` of a sympy function class (cached)."""
    key = (func, nargs, i)
    if key not in _DERIVATIVES:
        ds = sp.symbols(f"_a0:{nargs}", cls=sp.Dummy)
        try:
            _DERIVATIVES[key] = (ds, sp.diff(func(*ds), ds[i]))
        except Exception:  # noqa: BLE001 - a function without a derivative: no propagated term
            _DERIVATIVES[key] = None
    return _DERIVATIVES[key]


def _eval(e, env: Mapping, mags: Mapping, memo: dict):
    if e in memo:
        return memo[e]
    if e.is_Symbol:
        if e not in env:
            raise _Undefined(f"no value for {e}")
        v = complex(env[e])
        m = float(mags.get(e, abs(v)))
    elif e.is_number and not e.free_symbols and (e.is_Number or e.is_NumberSymbol or e is sp.I):
        v = complex(e)
        m = abs(v)
    elif e.is_Add:
        parts = [_eval(a, env, mags, memo) for a in e.args]
        v = sum(p[0] for p in parts)
        m = sum(p[1] for p in parts) + abs(v)
    elif e.is_Mul:
        parts = [_eval(a, env, mags, memo) for a in e.args]
        v = complex(1.0)
        for p in parts:
            v *= p[0]
        m = abs(v)
        for i, (_, mi) in enumerate(parts):
            rest = 1.0
            for j, (vj, _) in enumerate(parts):
                if j != i:
                    rest *= abs(vj)
            m += mi * rest
    elif e.is_Pow:
        (vb, mb), (vx, mx) = _eval(e.base, env, mags, memo), _eval(e.exp, env, mags, memo)
        try:
            v = vb ** vx
            m = abs(v) + abs(vx * vb ** (vx - 1)) * mb
            if not e.exp.is_Number and mx:
                m += abs(v * cmath.log(vb)) * mx
        except (ZeroDivisionError, OverflowError, ValueError) as exc:
            raise _Undefined(str(exc)) from None
    elif e.func in _ELEMENTARY and len(e.args) == 1:
        va, ma = _eval(e.args[0], env, mags, memo)
        f, df = _ELEMENTARY[e.func]
        try:
            v = f(va)
            m = abs(v) + (abs(df(va)) * ma if ma else 0.0)
        except (ZeroDivisionError, OverflowError, ValueError) as exc:
            raise _Undefined(str(exc)) from None
    elif isinstance(e, sp.Function) and e.args:
        parts = [_eval(a, env, mags, memo) for a in e.args]
        try:
            v = complex(e.func(*[_to_sympy(p[0]) for p in parts]).evalf())
        except (TypeError, ValueError, ZeroDivisionError) as exc:
            raise _Undefined(str(exc)) from None
        m = abs(v)
        for i, (vi, mi) in enumerate(parts):
            if not mi:
                continue
            d = _derivative(e.func, len(parts), i)
            if d is None:
                continue
            ds, expr = d
            try:
                dv = complex(expr.xreplace({s: _to_sympy(p[0]) for s, p in zip(ds, parts)}).evalf())
            except (TypeError, ValueError, ZeroDivisionError):
                continue
            if np.isfinite(dv):
                m += abs(dv) * mi
    else:
        sub = {s: _to_sympy(complex(env[s])) for s in e.free_symbols if s in env}
        try:
            v = complex(e.xreplace(sub).evalf())
        except (TypeError, ValueError, ZeroDivisionError) as exc:
            raise _Undefined(str(exc)) from None
        m = abs(v)
    if not (np.isfinite(v) and math.isfinite(m)):
        raise _Undefined(f"{e} is not finite at the point")
    memo[e] = (v, m)
    return v, m


def value_and_magnitude(expr, values: Mapping, magnitudes: Mapping | None = None) -> tuple:
    """``(value, magnitude)`` of ``expr`` at ``values`` (``{symbol: number}``).

    ``magnitudes`` gives the magnitude of a symbol's value where it is not ``|value|`` (for an
    angle at 0, say, the natural scale of the angle). Returns ``(nan, nan)`` where the
    expression is undefined (a pole, a missing value).
    """
    try:
        return _eval(sp.sympify(expr), values, magnitudes or {}, {})
    except _Undefined:
        return complex(np.nan), float("nan")


def is_roundoff(value: complex, magnitude: float, factor: float = ROUNDOFF) -> bool:
    """True if ``value`` is zero up to round-off relative to ``magnitude`` (exact zero included)."""
    return value == 0 or abs(value) <= factor * magnitude


def sample_values(symbols, signed=(), seed: int = 20240610, n_points: int = 3) -> list:
    """``n_points`` seeded random points ``{symbol: value}``: the ``signed`` symbols (coordinates,
    velocities, time) in ``[-2, 2]``, the others (parameters) in ``[0.3, 1.7]`` (negated for a
    symbol declared negative)."""
    rng = np.random.default_rng(seed)
    syms = sorted(symbols, key=lambda s: (str(s), sp.srepr(s)))
    signed = set(signed)
    points = []
    for _ in range(n_points):
        point = {}
        for s in syms:
            if s in signed:
                point[s] = rng.uniform(-2.0, 2.0)
            else:
                x = rng.uniform(0.3, 1.7)
                point[s] = -x if s.is_negative or s.is_nonpositive else x
        points.append(point)
    return points


def vanishes_identically(expr, signed=()) -> bool:
    """True if ``expr`` is identically zero (in every symbol it contains).

    Cheap symbolic tests first (``expr == 0``, ``expand(expr) == 0``); then the value at three
    seeded random points compared with its rounding magnitude (:func:`value_and_magnitude`): a
    value that is not a round-off residue at some point proves ``expr != 0``. If every point gives
    a round-off residue, the expression is zero up to round-off at random points, which is taken
    as identically zero (the chance that a nonzero analytic expression is that small at three
    random points is nil). This decides what ``sympy.simplify(expr) == 0`` would, in bounded
    time, and also where ``simplify`` finds no form. ``signed`` are the symbols sampled in
    ``[-2, 2]`` (the others are taken positive).
    """
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    if not expr.free_symbols:
        v, m = value_and_magnitude(expr, {})
        return bool(np.isfinite(v) and is_roundoff(v, m))
    if sp.expand(expr) == 0:
        return True
    finite = 0
    for point in sample_values(expr.free_symbols, signed):
        v, m = value_and_magnitude(expr, point)
        if not np.isfinite(v):
            continue
        finite += 1
        if not is_roundoff(v, m):
            return False
    return finite > 0
