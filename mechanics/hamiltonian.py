"""Hamiltonian mechanics: the Legendre transform, Hamilton's equations, Poisson brackets.

:meth:`LagrangianSystem.hamiltonian <mechanics.LagrangianSystem.hamiltonian>` turns a
Lagrangian into a :class:`HamiltonianSystem` by the Legendre transform

.. math:: p_i = \\partial L/\\partial \\dot q_i, \\qquad H(q, p, t) = \\sum_i p_i \\dot q_i - L,

with the velocities solved for from the momenta. For the Lagrangians of mechanics,
``L = q'^T M q' / 2 + b . q' + L_0`` (quadratic in the velocities), this is
``q' = M^{-1} (p - b)`` and ``H = (p - b)^T M^{-1} (p - b) / 2 - L_0`` (a numeric-free LU solve,
no symbolic inverse). Hamilton's equations are

.. math:: \\dot q_i = \\partial H/\\partial p_i, \\qquad \\dot p_i = -\\partial H/\\partial q_i .

State convention of the numeric system: ``y = (q_1, ..., q_n, p_1, ..., p_n)`` (momenta, not
velocities). In these variables the Gauss-Legendre method of :func:`mechanics.simulate`
(``method="gauss-legendre"``) is symplectic: it preserves phase-space area (Liouville) and
keeps the energy error bounded over very long runs.
"""

from __future__ import annotations

import weakref
from functools import cached_property
from typing import Mapping, Sequence

import numpy as np
import sympy as sp

from ._compiled import CompiledRHS
from .integrate import Trajectory, simulate as _simulate

__all__ = ["HamiltonianSystem", "NumericHamiltonianSystem", "legendre_transform", "pendulum_period", "poisson_bracket",
           "polygon_area"]


def _symbol_list(name: str, values) -> list:
    if isinstance(values, sp.Basic):
        values = [values]
    out = list(values)
    if not out:
        raise ValueError(f"{name} must name at least one symbol")
    for s in out:
        if not isinstance(s, sp.Symbol):
            raise ValueError(f"{name} must be sympy Symbols (plain symbols, not functions of t), got {s!r}")
    if len(set(out)) != len(out):
        raise ValueError(f"{name} must be distinct")
    return out


def poisson_bracket(f, g, coordinates, momenta):
    """The Poisson bracket ``{f, g} = sum_i (df/dq_i dg/dp_i - df/dp_i dg/dq_i)``.

    Parameters
    ----------
    f, g : sympy expressions
        Functions on phase space (of the ``coordinates``, ``momenta`` and anything else).
    coordinates, momenta : sequences of sympy Symbols
        Canonical pairs ``(q_i, p_i)``, in the same order.

    Returns
    -------
    sympy expression
        ``{f, g}`` (expanded, not simplified). ``{q_i, p_j} = delta_ij``; ``df/dt = {f, H}`` for a
        function ``f`` without explicit time dependence; ``f`` is conserved iff ``{f, H} = 0``.

    Raises
    ------
    ValueError
        If the coordinates or momenta are empty, not plain sympy Symbols or not distinct, if
        there are not as many momenta as coordinates, or if a symbol is in both.

    Examples
    --------
    The canonical bracket, and the angular momentum ``L_z = x p_y - y p_x`` of the isotropic
    oscillator, which is conserved because its bracket with ``H`` vanishes:

    >>> import sympy as sp
    >>> from mechanics import poisson_bracket
    >>> q, p = sp.symbols("q p")
    >>> poisson_bracket(q, p, [q], [p])
    1
    >>> x, y, px, py = sp.symbols("x y p_x p_y")
    >>> Lz = x * py - y * px
    >>> poisson_bracket(Lz, (px**2 + py**2) / 2 + (x**2 + y**2) / 2, [x, y], [px, py])
    0
    >>> poisson_bracket(x, Lz, [x, y], [px, py])        # L_z generates rotations: {x, L_z} = -y
    -y
    """
    qs = _symbol_list("coordinates", coordinates)
    ps = _symbol_list("momenta", momenta)
    if len(qs) != len(ps):
        raise ValueError(f"coordinates and momenta must pair up, got {len(qs)} coordinates and {len(ps)} momenta")
    if set(qs) & set(ps):
        raise ValueError("a symbol cannot be both a coordinate and a momentum")
    f, g = sp.sympify(f), sp.sympify(g)
    return sp.expand(sum(sp.diff(f, q) * sp.diff(g, p) - sp.diff(f, p) * sp.diff(g, q) for q, p in zip(qs, ps)))


class HamiltonianSystem:
    """Hamilton's equations of a Hamiltonian ``H(q, p, t)``, and their numeric form.

    Parameters
    ----------
    H : sympy expression
        The Hamiltonian, in the ``coordinates``, ``momenta``, optionally ``t``, and parameters.
    coordinates, momenta : sequences of sympy Symbols
        Canonical pairs ``(q_i, p_i)`` in the same order.
    t : sympy.Symbol, optional
        The time symbol (needed only if ``H`` depends on time; ``Symbol('t')`` otherwise).

    Attributes
    ----------
    H : sympy expression
        The Hamiltonian (J when its symbols carry SI values).
    coordinates, momenta : list of sympy.Symbol
        The canonical pairs ``(q_i, p_i)``; the numeric state is ``y = (q_1..q_n, p_1..p_n)``.
    t : sympy.Symbol
        The time symbol.

    Raises
    ------
    ValueError
        If the coordinates or momenta are not distinct plain symbols, or do not pair up, if ``t``
        is not a Symbol, or if ``H`` is not an expression in plain symbols.

    Examples
    --------
    The harmonic oscillator ``H = p^2/2 + k q^2/2`` (unit mass): Hamilton's equations, and a
    symplectic run over one period ``2 pi / sqrt(k) = pi`` s that comes back to its start with
    the energy kept:

    >>> import numpy as np
    >>> import sympy as sp
    >>> from mechanics import HamiltonianSystem
    >>> q, p, k = sp.symbols("q p k")
    >>> osc = HamiltonianSystem(p**2 / 2 + k * q**2 / 2, [q], [p])
    >>> osc.equations
    [Eq(Derivative(q(t), t), p(t)), Eq(Derivative(p(t), t), -k*q(t))]
    >>> num = osc.to_numeric({k: 4.0})
    >>> tr = num.simulate([1.0, 0.0], (0.0, np.pi), method="gauss-legendre")
    >>> np.allclose(tr.y[:, -1], [1.0, 0.0], atol=1e-6), np.allclose(num.energy(tr), 2.0, rtol=1e-8)
    (True, True)
    """

    def __init__(self, H, coordinates, momenta, t=None):
        self.coordinates = _symbol_list("coordinates", coordinates)
        self.momenta = _symbol_list("momenta", momenta)
        if len(self.coordinates) != len(self.momenta):
            raise ValueError(f"coordinates and momenta must pair up, got {len(self.coordinates)} coordinates "
                             f"and {len(self.momenta)} momenta")
        if set(self.coordinates) & set(self.momenta):
            raise ValueError("a symbol cannot be both a coordinate and a momentum")
        if t is not None and not isinstance(t, sp.Symbol):
            raise ValueError(f"t must be a sympy Symbol or None, got {t!r}")
        self.t = t if t is not None else sp.Symbol("t")
        try:
            H = sp.sympify(H)
        except (sp.SympifyError, TypeError) as exc:
            raise ValueError(f"H must be a sympy expression, got {H!r}") from exc
        if not isinstance(H, sp.Expr) or H.atoms(sp.Derivative) or H.atoms(sp.core.function.AppliedUndef):
            raise ValueError(f"H must be a sympy expression in plain symbols (no functions of t), got {H!r}")
        self.H = H

    @property
    def n(self) -> int:
        """Number of degrees of freedom (the state has ``2 n`` entries)."""
        return len(self.coordinates)

    @cached_property
    def rates(self) -> tuple:
        """``(dH/dp_1, ..., dH/dp_n, -dH/dq_1, ..., -dH/dq_n)``: the right-hand sides of Hamilton's equations."""
        return tuple([sp.diff(self.H, p) for p in self.momenta] + [-sp.diff(self.H, q) for q in self.coordinates])

    @cached_property
    def equations(self) -> list:
        """Hamilton's equations ``Eq(q_i', dH/dp_i)``, then ``Eq(p_i', -dH/dq_i)``, with ``q_i(t), p_i(t)``."""
        funcs = {s: sp.Function(s.name)(self.t) for s in self.coordinates + self.momenta}
        lhs = [funcs[s].diff(self.t) for s in self.coordinates + self.momenta]
        return [sp.Eq(a, r.xreplace(funcs)) for a, r in zip(lhs, self.rates)]

    @cached_property
    def cyclic_coordinates(self) -> list:
        """Coordinates absent from ``H`` (``dH/dq = 0``); their momenta are conserved."""
        return [q for q in self.coordinates if sp.expand(sp.diff(self.H, q)) == 0]

    @property
    def conserved_momenta(self) -> list:
        """The momenta of the :attr:`cyclic_coordinates`."""
        return [p for q, p in zip(self.coordinates, self.momenta) if q in self.cyclic_coordinates]

    @property
    def parameters(self) -> set:
        """Free symbols of ``H`` other than the canonical variables and ``t``."""
        return self.H.free_symbols - set(self.coordinates) - set(self.momenta) - {self.t}

    def bracket(self, f, g=None):
        """``{f, g}`` in this system's canonical variables; ``{f, H}`` (the rate of ``f``) if ``g`` is omitted."""
        return poisson_bracket(f, self.H if g is None else g, self.coordinates, self.momenta)

    def to_numeric(self, parameter_values: Mapping | None = None) -> "NumericHamiltonianSystem":
        """Compile Hamilton's equations to numeric ``rhs``, ``energy`` and ``simulate``.

        The generated code takes the parameter values as arguments and is shared by every
        parameter set and every system with the same ``H``: a new ``to_numeric(values)`` of a
        Hamiltonian whose code is compiled runs compiled at its first call; one met for the
        first time runs on the plain path while its code is compiled in the background.

        Parameters
        ----------
        parameter_values : dict, optional
            Value of every parameter of ``H``, keyed by sympy symbol or by its name.

        Returns
        -------
        NumericHamiltonianSystem
            State ``y = (q_1..q_n, p_1..p_n)``.

        Raises
        ------
        ValueError
            If a parameter has no value, a value is not finite, or a key is unknown.

        Examples
        --------
        >>> import sympy as sp
        >>> q, p, k = sp.symbols("q p k")
        >>> osc = HamiltonianSystem(p ** 2 / 2 + k * q ** 2 / 2, [q], [p]).to_numeric({k: 1.0})
        >>> osc.rhs(0.0, [1.0, 0.0]).tolist()
        [0.0, -1.0]
        """
        return NumericHamiltonianSystem(self, parameter_values or {})

    def __repr__(self) -> str:
        return f"HamiltonianSystem(coordinates={self.coordinates}, momenta={self.momenta})"


class NumericHamiltonianSystem:
    """Numeric form of a :class:`HamiltonianSystem`; state ``y = (q_1..q_n, p_1..p_n)``.

    ``rhs`` carries compiled code (numba; as for Lagrangian systems, a call never waits for it:
    until it is built in the background, calls run on the plain path);
    ``simulate(..., method="gauss-legendre")`` is symplectic.

    Usually made by :meth:`HamiltonianSystem.to_numeric`.

    Parameters
    ----------
    system : HamiltonianSystem
        The symbolic system.
    parameter_values : mapping
        Value of every parameter of ``H`` (SI units), keyed by symbol or name.
    _background : bool, default True
        Private: build the compiled code in the background (``False``: on the first call).

    Attributes
    ----------
    system : HamiltonianSystem
        The symbolic system.
    n : int
        Number of degrees of freedom; states have ``2 n`` entries ``(q_1..q_n, p_1..p_n)``.
    parameter_values : dict
        The parameter values, keyed by name.

    Raises
    ------
    ValueError
        If a parameter has no value, a value is not finite, or a key is unknown.

    Examples
    --------
    The plane pendulum ``H = p^2/(2 m l^2) - m g l cos(theta)``: Hamilton's equations at
    ``theta = pi/2``, at rest, give ``p' = -m g l``:

    >>> import numpy as np
    >>> import sympy as sp
    >>> from mechanics import HamiltonianSystem, NumericHamiltonianSystem
    >>> th, p, m, g, l = sp.symbols("theta p_theta m g l")
    >>> H = p**2 / (2 * m * l**2) - m * g * l * sp.cos(th)
    >>> pend = NumericHamiltonianSystem(HamiltonianSystem(H, [th], [p]), {"m": 2.0, "g": 9.81, "l": 0.5})
    >>> pend.rhs(0.0, [np.pi / 2, 0.0]).round(6).tolist()
    [0.0, -9.81]
    >>> pend.energy([0.0, 1.0])                     # 1/(2 m l^2) - m g l
    -8.81
    """

    def __init__(self, system: HamiltonianSystem, parameter_values: Mapping, *, _background: bool = True):
        from ._common import _match_parameters
        self.system = system
        self.n = n = system.n
        subs = _match_parameters(system.parameters, parameter_values)
        self.parameter_values = {str(k): v for k, v in subs.items()}
        code = _hamiltonian_code(system)
        self._code = code
        self._params = np.array([subs[s] for s in code.params], dtype=float)
        self._plist = list(map(float, self._params))
        self._rhs = CompiledRHS(self._rhs_reference, None, params=self._params, background=bool(_background),
                                code=code.generated_rhs)

    def _rhs_reference(self, t, y):
        y = np.asarray(y, dtype=float)
        if y.shape != (2 * self.n,):
            raise ValueError(f"y must have shape ({2 * self.n},) = (q_1..q_n, p_1..p_n), got {y.shape}")
        out = [0.0] * (2 * self.n)
        try:
            self._code.plain()(float(t), y.tolist(), out, self._plist)
        except (ZeroDivisionError, OverflowError, ValueError):
            out = [np.nan] * (2 * self.n)
        return np.array(out)

    @property
    def rhs(self) -> CompiledRHS:
        """``rhs(t, y) -> (dH/dp, -dH/dq)`` for ``y = (q, p)`` (carries compiled code; a
        :func:`mechanics.simulate` of it names the trajectory's rows after ``q`` and ``p``)."""
        rhs = self._rhs
        if getattr(rhs, "state_names", None) is None:
            rhs.state_names = self._state_names
        return rhs

    @cached_property
    def _state_names(self) -> dict:
        system = self.system
        symbols = tuple(system.coordinates) + tuple(system.momenta)
        return {"names": tuple(str(s) for s in symbols), "symbols": symbols}

    def _columns(self, trajectory_or_t, y, name="trajectory"):
        """``(t, Y, single)``: times ``(N,)`` and states ``(2n, N)`` from a Trajectory or ``(t, y)``."""
        n = self.n
        if y is None:
            traj = trajectory_or_t
            if not isinstance(traj, Trajectory):
                raise ValueError(f"pass a Trajectory, or times t and states y of shape ({2 * n}, N)")
            mine = self._state_names
            same = traj.n_state == 2 * n and (
                tuple(traj.symbols) == mine["symbols"] if traj.symbols is not None
                else traj.names is None or tuple(traj.names) == mine["names"])
            if not same:
                theirs = ", ".join(traj.names) if traj.names is not None else f"{traj.n_state} unnamed rows"
                raise ValueError(f"{name} is a trajectory of another system: its state is ({theirs}), this "
                                 f"system's is ({', '.join(mine['names'])})")
            return traj.t, traj.y, False
        Y = np.asarray(y, dtype=float)
        if Y.ndim == 0 or Y.ndim > 2 or Y.shape[0] != 2 * n:
            raise ValueError(f"y must have shape ({2 * n},) or ({2 * n}, N) = (q_1..q_n, p_1..p_n), got {Y.shape}")
        single = Y.ndim == 1
        Y = Y[:, None] if single else Y
        t = np.broadcast_to(np.asarray(trajectory_or_t, dtype=float), Y.shape[1:])
        return t, Y, single

    def energy(self, y, t: float = 0.0):
        """``H`` at one state ``(2n,)``, many ``(2n, N)`` (at time ``t``), or along a Trajectory.

        Parameters
        ----------
        y : array_like or Trajectory
            States ``(q_1..q_n, p_1..p_n)``, or a :class:`~mechanics.Trajectory` of this system
            (then its own times are used and ``t`` is ignored).
        t : float or array_like, default 0
            Time(s) in s, for a Hamiltonian that depends on time.

        Returns
        -------
        float or ndarray
            ``H`` in J (a float for one state, shape ``(N,)`` otherwise).

        Raises
        ------
        ValueError
            If ``y`` has the wrong shape or the Trajectory belongs to another system.

        Examples
        --------
        >>> import sympy as sp
        >>> q, p, k = sp.symbols("q p k")
        >>> osc = HamiltonianSystem(p**2 / 2 + k * q**2 / 2, [q], [p]).to_numeric({k: 4.0})
        >>> osc.energy([1.0, 0.0])
        2.0
        >>> tr = osc.simulate([1.0, 0.0], (0.0, 1.0), t_eval=[0.0, 1.0])
        >>> [round(float(e), 6) for e in osc.energy(tr)]
        [2.0, 2.0]
        """
        if isinstance(y, Trajectory):
            tt, Y, _ = self._columns(y, None, "y")
            val = self._code.h(tt, Y[:self.n], Y[self.n:], tuple(self._params))
            return np.broadcast_to(np.asarray(val, dtype=float), tt.shape).copy()
        y = np.asarray(y, dtype=float)
        n = self.n
        if y.ndim == 0 or y.ndim > 2 or y.shape[0] != 2 * n:
            raise ValueError(f"y must have shape ({2 * n},) or ({2 * n}, N) = (q_1..q_n, p_1..p_n), got {y.shape}")
        val = self._code.h(t, y[:n], y[n:], tuple(self._params))
        return np.broadcast_to(np.asarray(val, dtype=float), y.shape[1:]).copy() if y.ndim > 1 else float(val)

    def evaluate(self, expr, trajectory_or_t, y=None):
        """The samples of a sympy expression in ``t``, the canonical variables and the parameters.

        Parameters
        ----------
        expr : sympy expression, or a Matrix, list, tuple or dict of them
            In ``t``, the coordinates and momenta (the plain symbols of the
            :class:`HamiltonianSystem`) and its parameters (which take this system's values).
            A symbol that matches a parameter or ``t`` by name is taken as it.
        trajectory_or_t : Trajectory or array_like
            A :class:`~mechanics.Trajectory` of this system, or times ``t`` (s) with ``y``.
        y : array_like, optional
            States ``(q, p)`` of shape ``(2n,)`` or ``(2n, N)``.

        Returns
        -------
        float or ndarray
            Shape ``(N,)`` (constants broadcast; a float for one state); a Matrix gives
            ``(r, c, N)``, a list ``(k, N)``, a dict a dict.

        Raises
        ------
        ValueError
            For a Trajectory of another system, states of the wrong shape, or symbols in ``expr``
            that are not ``t``, canonical variables or parameters (they are named).

        Examples
        --------
        >>> import sympy as sp
        >>> q, p, k = sp.symbols("q p k")
        >>> osc = HamiltonianSystem(p**2 / 2 + k * q**2 / 2, [q], [p]).to_numeric({k: 4.0})
        >>> float(osc.evaluate(k * q, 0.0, [0.5, 0.0]))      # the spring force's size
        2.0
        """
        from ._common import _expression_structure
        t, Y, single = self._columns(trajectory_or_t, y)
        flat, rebuild = _expression_structure(expr)
        f = _hamiltonian_evaluator(self.system, self._code, flat)
        n = self.n
        with np.errstate(all="ignore"):
            vals = f(t, list(Y[:n]), list(Y[n:]), list(map(float, self._params)))
        out = [np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in vals]
        return rebuild([float(v[0]) if single else v.copy() for v in out], single)

    def simulate(self, y0, t_span, t_eval=None, **options) -> Trajectory:
        """Integrate Hamilton's equations from ``y0 = (q, p)`` with :func:`mechanics.simulate`.

        Returns
        -------
        Trajectory
            ``y`` of shape ``(2n, N)``, its rows named after the coordinates and momenta
            (``tr["theta"]``, ``tr["p_theta"]``).

        Raises
        ------
        ValueError
            If ``y0`` does not have shape ``(2n,)`` (and as :func:`mechanics.simulate`).
        """
        y0 = np.asarray(y0, dtype=float)
        if y0.shape != (2 * self.n,):
            raise ValueError(f"y0 must have shape ({2 * self.n},) = (q_1..q_n, p_1..p_n), got {y0.shape}")
        return _simulate(self.rhs, y0, t_span, t_eval=t_eval, **options).named(**self._state_names)

    def __repr__(self) -> str:
        return f"NumericHamiltonianSystem(n={self.n}, parameters={self.parameter_values})"


_EVALUATORS = weakref.WeakKeyDictionary()


def _hamiltonian_evaluator(system: HamiltonianSystem, code, flat: list):
    """``f(t, q, p, k)`` (numpy) of the expressions ``flat``, cached per system and expressions."""
    cache = _EVALUATORS.setdefault(system, {})
    key = tuple(flat)
    f = cache.get(key)
    if f is not None:
        return f
    t, params = system.t, list(code.params)
    canonical = set(system.coordinates) | set(system.momenta)
    by_name = {}
    for s in params + [t] + list(canonical):
        by_name.setdefault(s.name, []).append(s)
    out = []
    for e in flat:
        rename = {s: by_name[s.name][0] for s in e.free_symbols
                  if s not in canonical and s not in params and s != t and isinstance(s, sp.Symbol)
                  and len(by_name.get(s.name, [])) == 1}
        e = e.xreplace(rename) if rename else e
        if e.atoms(sp.core.function.AppliedUndef) or e.atoms(sp.Derivative):
            bad = sorted(map(str, e.atoms(sp.core.function.AppliedUndef) | e.atoms(sp.Derivative)))
            raise ValueError(f"expr contains {', '.join(bad)}: a Hamiltonian system's expressions are in the "
                             f"plain symbols {sorted(map(str, canonical))} (no functions of t)")
        extra = e.free_symbols - canonical - set(params) - {t}
        if extra:
            raise ValueError(f"expr contains the symbols {sorted(map(str, extra))}, which are neither t, the "
                             f"canonical variables {sorted(map(str, canonical))} nor parameters "
                             f"{sorted(map(str, params))}")
        out.append(e.xreplace(dict(zip(params, code._k))))
    f = sp.lambdify((t, system.coordinates, system.momenta, code._k), out, modules="numpy", cse=True)
    cache[key] = f
    return f


_BY_STRUCTURE = None   # mechanics._codegen.StructureCache, made on first use


def _hamiltonian_code(system: HamiltonianSystem) -> "_HamiltonianCode":
    """The :class:`_HamiltonianCode` of ``system``: cached on the system and per structure."""
    global _BY_STRUCTURE
    code = system.__dict__.get("_hamiltonian_code_cache")
    if code is None:
        if _BY_STRUCTURE is None:
            from ._codegen import StructureCache
            _BY_STRUCTURE = StructureCache(64)
        key = repr((sp.srepr(system.H), [sp.srepr(q) for q in system.coordinates],
                    [sp.srepr(p) for p in system.momenta], sp.srepr(system.t)))
        code = _BY_STRUCTURE.get(key, lambda: _HamiltonianCode(system))
        system.__dict__["_hamiltonian_code_cache"] = code
    return code


class _HamiltonianCode:
    """Generated source of Hamilton's equations (one :class:`~mechanics._codegen.GeneratedCode`), and ``H`` (numpy)."""

    def __init__(self, system: HamiltonianSystem):
        n = system.n
        self.n = n
        self.params = sorted(system.parameters, key=lambda s: (str(s), sp.srepr(s)))
        self._k = [sp.Symbol(f"_k{i}") for i in range(len(self.params))]
        self._zq = [sp.Symbol(f"_z{i}") for i in range(n)]
        self._zp = [sp.Symbol(f"_z{n + i}") for i in range(n)]
        ts = sp.Symbol("_t")
        self._subs = {**dict(zip(self.params, self._k)), **dict(zip(system.coordinates, self._zq)),
                      **dict(zip(system.momenta, self._zp)), system.t: ts}
        from ._codegen import cse_lines, function_source, generated_code
        targets = {f"out[{i}]": r.xreplace(self._subs) for i, r in enumerate(system.rates)}
        body = ["_t = t"] + [f"{k} = p[{i}]" for i, k in enumerate(self._k)]
        body += [f"_z{i} = y[{i}]" for i in range(2 * n)]
        self.source = function_source("_hamiltonian_rhs", "t, y, out, p", body + cse_lines(targets))
        self._generated = generated_code("_hamiltonian_rhs", self.source, lambda: self.source)
        self.h = sp.lambdify((system.t, system.coordinates, system.momenta, self.params), system.H,
                             modules="numpy", cse=True)

    def generated_rhs(self):
        """The shared :class:`~mechanics._codegen.GeneratedCode` of the right-hand side."""
        return self._generated

    def plain(self):
        """The right-hand side as plain Python (lists of floats)."""
        return self._generated.plain()

    def compiled_rhs(self):
        """The right-hand side compiled now (numba; from the disk cache if it is there)."""
        f = self._generated.compile_now()
        if f is None:
            raise RuntimeError(f"the generated Hamiltonian right-hand side does not compile: {self._generated.error}")
        return f


def _momentum_symbols(system, names=None) -> list:
    taken = {str(s) for s in system.parameters} | {str(system.t)}
    out = []
    for i, q in enumerate(system.coordinates):
        name = names[i] if names is not None else f"p_{q.func.__name__}"
        while name in taken:
            name += "_"
        taken.add(name)
        out.append(sp.Symbol(name, real=True))
    return out


def legendre_transform(system, momenta=None, *, simplify: bool = False) -> HamiltonianSystem:
    """The :class:`HamiltonianSystem` of a :class:`~mechanics.LagrangianSystem`.

    Parameters
    ----------
    system : LagrangianSystem
        Without constraints, dissipation or forces (their Hamiltonian would not describe them).
    momenta : sequence of str, optional
        Names of the momenta; default ``p_<coordinate name>`` (``p_theta``).
    simplify : bool, default False
        Apply ``sympy.simplify`` to ``H`` (slow for big systems; useful for display).

    Returns
    -------
    HamiltonianSystem
        With ``coordinates`` the plain symbols named after the coordinates (``theta`` for
        ``theta(t)``) and ``momenta`` ``p_i = dL/dq'_i``.

    Raises
    ------
    ValueError
        If the mass matrix ``d^2L/dq'dq'`` is singular (the momenta do not determine the
        velocities), the velocities cannot be solved for, the system has constraints,
        dissipation or forces, or ``momenta`` does not name one momentum per coordinate.

    Examples
    --------
    The plane pendulum ``L = m l^2 theta'^2/2 + m g l cos(theta)``: ``p_theta = m l^2 theta'``
    and ``H = T + U``:

    >>> import sympy as sp
    >>> from mechanics import LagrangianSystem, legendre_transform
    >>> t, m, g, l = sp.symbols("t m g l", positive=True)
    >>> theta = sp.Function("theta")(t)
    >>> pend = LagrangianSystem(m * l**2 * theta.diff(t)**2 / 2 + m * g * l * sp.cos(theta), [theta], t)
    >>> H = legendre_transform(pend)
    >>> H.H
    -g*l*m*cos(theta) + p_theta**2/(2*l**2*m)
    >>> H.coordinates, H.momenta
    ([theta], [p_theta])
    """
    if system.constraints or getattr(system, "velocity_constraints", None) or system.dissipation != 0 \
            or system.forces:
        raise ValueError("the Legendre transform applies to a Lagrangian alone: eliminate the constraints "
                         "(choose coordinates that satisfy them) and leave out dissipation and forces")
    n = len(system.coordinates)
    if momenta is not None:
        momenta = [str(p) for p in momenta]
        if len(momenta) != n:
            raise ValueError(f"momenta must name {n} momenta, got {len(momenta)}")
    P = _momentum_symbols(system, momenta)
    taken = {str(s) for s in system.parameters} | {str(p) for p in P}
    Qs = []
    for q in system.coordinates:
        name = q.func.__name__
        while name in taken:
            name += "_"
        taken.add(name)
        Qs.append(sp.Symbol(name, real=True))
    q_sym, u_sym = system._q, system._u
    L = system._L_sym
    M = system._mass_sym
    zero_u = {u: 0 for u in u_sym}
    if not (M.free_symbols & set(u_sym)):
        if sp.expand(M.det(method="berkowitz")) == 0:
            raise ValueError("singular mass matrix d^2L/dq'_i dq'_j: the momenta do not determine the "
                             "velocities, so there is no Legendre transform")
        b = sp.Matrix([d.xreplace(zero_u) for d in system._dLdu])
        L0 = L.xreplace(zero_u)
        pb = sp.Matrix(P) - b
        if n <= 3:  # one fraction over the expanded determinant (cancels for the systems of mechanics)
            det = sp.expand(M.det(method="berkowitz"))
            H = sp.expand((pb.T * M.adjugate() * pb)[0, 0]) / (2 * det) - L0
        else:
            H = (pb.T * M.LUsolve(pb))[0, 0] / 2 - L0
    else:
        eqs = [sp.Eq(p, d) for p, d in zip(P, system._dLdu)]
        sols = sp.solve(eqs, list(u_sym), dict=True)
        if len(sols) != 1:
            raise ValueError("cannot solve p = dL/dq' for the velocities uniquely "
                             f"({len(sols)} solutions); the Legendre transform is not defined")
        u = sp.Matrix([sols[0][v] for v in u_sym])
        H = sum(p * v for p, v in zip(P, u)) - L.xreplace(dict(zip(u_sym, u)))
    H = H.xreplace(dict(zip(q_sym, Qs)))
    H = sp.simplify(H) if simplify else sp.expand(H)
    return HamiltonianSystem(H, Qs, P, t=system.t)


# ------------------------------------------------------------------------ phase-space tools
def polygon_area(q, p) -> float:
    """Area enclosed by the closed polygon with vertices ``(q_k, p_k)`` (shoelace formula).

    Positive for counter-clockwise vertices. For the boundary of a cloud of initial conditions
    carried by a flow it measures the phase-space area of the cloud (Liouville's theorem: kept
    by every Hamiltonian flow); the boundary must be sampled finely enough to follow its
    stretching.

    Parameters
    ----------
    q, p : array_like, shape (N,)
        The vertices' coordinates and momenta, in order around the polygon (``N >= 3``; the
        polygon closes itself: do not repeat the first vertex).

    Returns
    -------
    float
        The signed area, in the units of ``q`` times those of ``p`` (J s for an angle and its
        angular momentum): positive for counter-clockwise vertices, negative for clockwise.

    Raises
    ------
    ValueError
        If ``q`` and ``p`` are not 1-D arrays of the same length with at least 3 entries, or
        a vertex is not finite.

    Examples
    --------
    The unit square, counter-clockwise and clockwise; the regular 400-gon inscribed in the unit
    circle falls short of ``pi`` by about ``2 pi^3 / (3 N^2) = 1.3e-4``:

    >>> import numpy as np
    >>> from mechanics.hamiltonian import polygon_area
    >>> polygon_area([0, 1, 1, 0], [0, 0, 1, 1]), polygon_area([0, 0, 1, 1], [0, 1, 1, 0])
    (1.0, -1.0)
    >>> phi = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> round(polygon_area(np.cos(phi), np.sin(phi)), 4)
    3.1415
    """
    q = np.asarray(q, dtype=float)
    p = np.asarray(p, dtype=float)
    if q.shape != p.shape or q.ndim != 1 or q.size < 3:
        raise ValueError(f"q and p must be 1-D arrays of the same length >= 3, got shapes {q.shape}, {p.shape}")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(p))):
        raise ValueError("q and p must be finite (a vertex is NaN or infinite)")
    return float(0.5 * (np.dot(q, np.roll(p, -1)) - np.dot(p, np.roll(q, -1))))


def pendulum_period(amplitude, g: float = 9.81, l: float = 1.0):
    """Exact period of the plane pendulum from the energy integral, in s.

    ``T = 4 sqrt(l/g) K(k)`` with ``k = sin(theta_0/2)`` and ``K(k) = int_0^{pi/2} dphi /
    sqrt(1 - k^2 sin^2 phi)`` the complete elliptic integral of the first kind (scipy's
    ``ellipk`` takes ``m = k^2``). The period grows without bound as ``theta_0 -> pi`` (the
    separatrix).

    Parameters
    ----------
    amplitude : float or array_like
        The largest angle ``theta_0`` from the downward vertical, in rad, ``0 <= theta_0 < pi``.
    g : float, default 9.81
        Gravitational acceleration, in m/s^2 (> 0).
    l : float, default 1.0
        Length of the pendulum, in m (> 0).

    Returns
    -------
    float or ndarray
        The period in s: a float for a scalar ``amplitude``, an array of its shape otherwise.

    Raises
    ------
    ValueError
        If an amplitude is not finite or outside ``[0, pi)``, or ``g`` or ``l`` is not positive.

    Examples
    --------
    At zero amplitude the small-oscillation period ``2 pi sqrt(l/g)``; at 90 degrees 18 % longer:

    >>> import numpy as np
    >>> from mechanics.hamiltonian import pendulum_period
    >>> bool(np.isclose(pendulum_period(0.0), 2 * np.pi * np.sqrt(1.0 / 9.81)))
    True
    >>> round(pendulum_period(np.pi / 2) / pendulum_period(0.0), 4)
    1.1803
    >>> pendulum_period([0.1, 1.0, 2.0], l=0.5).round(3)
    array([1.419, 1.513, 1.885])
    """
    from scipy.special import ellipk

    from ._validation import positive
    a = np.asarray(amplitude, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0) or np.any(a >= np.pi):
        raise ValueError(f"amplitude must lie in [0, pi) rad, got {amplitude!r}")
    T = 4 * np.sqrt(positive("l", l) / positive("g", g)) * ellipk(np.sin(a / 2) ** 2)
    return float(T) if T.ndim == 0 else T
