"""The one simulation entry point of the package.

Every system in :mod:`mechanics` exposes ``rhs(t, y)`` and a ``simulate`` method
that ends here, in :func:`simulate`, which returns a :class:`Trajectory`.

State convention
----------------
``y = (q_1, ..., q_n, qdot_1, ..., qdot_n)`` for Lagrangian systems; systems that
integrate something else (a rigid body's angular velocity and orientation) say so
in their docstring. ``Trajectory.y`` has shape ``(n_state, N)`` like
:func:`scipy.integrate.solve_ivp`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace as _replace
from typing import Callable

import numpy as np

from ._compiled import dop853 as _dop853, dop853_floats as _dop853_floats, gauss_legendre as _gauss_legendre
from ._compiled import map_states as _map_states
from ._compiled import numba_enabled as _numba_enabled, python_rhs as _python_rhs
from ._compiled import simulation_running as _simulation_running
from ._compiled import gauss_legendre_tableau
from . import _compiled
from ._validation import finite, finite_array, positive, time_span as _check_span

_EPS = np.finfo(float).eps
_GAUSS_LEGENDRE_NAMES = ("gauss-legendre", "gauss-legendre-6", "gl6")

__all__ = ["Trajectory", "UnknownStateError", "IntegrationError", "simulate", "gauss_legendre_tableau",
           "stacked_rhs"]


class IntegrationError(RuntimeError):
    """Raised when the ODE solver fails; the message carries the solver's reason.

    :func:`simulate` raises it when the solver gives up (for example at a finite-time blow-up,
    where the step size shrinks to round-off) or the solution stops being finite. It is a
    ``RuntimeError``: the input was valid, the integration was not possible.

    Examples
    --------
    ``y' = y^2`` from ``y(0) = 1`` has the solution ``1 / (1 - t)``, which blows up at ``t = 1``:

    >>> from mechanics import IntegrationError, simulate
    >>> try:
    ...     simulate(lambda t, y: y**2, [1.0], (0.0, 2.0))
    ... except IntegrationError as err:
    ...     print(err)
    integration failed at t = 1: ...
    """


class UnknownStateError(KeyError, ValueError):
    """A key that names no row of a :class:`Trajectory` (both a ``KeyError`` and a ``ValueError``).

    The message lists the names the trajectory knows.

    Examples
    --------
    >>> tr = Trajectory(t=[0.0], y=[[1.0], [0.0]], coordinates=("x",))
    >>> try:
    ...     tr["v"]
    ... except ValueError as err:
    ...     print(err)
    'v' is not a state of this trajectory; known names: x, x_dot
    """

    def __str__(self) -> str:  # KeyError would print the message quoted
        return str(self.args[0]) if self.args else ""


def _state_tuple(name, values, n_state):
    """``values`` as a tuple of length ``n_state`` (ValueError naming ``name`` otherwise)."""
    if isinstance(values, str):
        raise ValueError(f"{name} must be a sequence of names, not the string {values!r}")
    try:
        out = tuple(values)
    except TypeError:
        raise ValueError(f"{name} must be a sequence, got {values!r}") from None
    if len(out) != n_state:
        raise ValueError(f"{name} must have one entry per state row ({n_state}), got {len(out)}")
    return out


@dataclass(frozen=True)
class Trajectory:
    """A sampled solution of an ODE, optionally with named state rows.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times in seconds, increasing.
    y : ndarray, shape (n_state, N)
        State at each sample time (column ``k`` is the state at ``t[k]``).
    nfev : int
        Number of right-hand-side evaluations the solver used.
    method : str
        Name of the integrator.
    info : dict
        What the integrator reports (``info["compiled"]``: whether the compiled path ran;
        event times; what a system adds).
    names : tuple of str or None
        One name per state row, e.g. ``("theta1", "theta2", "theta1_dot", "theta2_dot")``; filled
        by the ``simulate`` of every system of the package (each system's docstring lists them),
        ``None`` for a trajectory of a bare right-hand side.
    coordinates : tuple of str or None
        For Lagrangian-type states ``y = (q_1..q_n, q'_1..q'_n)``: the names of the
        generalised coordinates ``q_i``. Then :attr:`q` and :attr:`qdot` are the two halves of
        ``y`` and ``names`` defaults to the coordinates followed by ``<name>_dot``. ``None`` for
        other states (a Hamiltonian system's ``(q, p)``, a rigid body's angular velocity and
        quaternion).
    symbols : tuple or None
        One sympy object per row, when known: ``q_i(t)`` and ``q_i(t).diff(t)`` for a
        :class:`~mechanics.NumericLagrangianSystem`, the canonical symbols for a
        :class:`~mechanics.NumericHamiltonianSystem`. ``tr[key]`` accepts them, and
        :meth:`NumericLagrangianSystem.evaluate <mechanics.NumericLagrangianSystem.evaluate>`
        uses them to refuse a trajectory of another system.

    Notes
    -----
    ``tr[key]`` returns the ``(N,)`` samples of one row, with ``key`` a name (``tr["theta"]``,
    ``tr["theta_dot"]``) or a symbol (``tr[theta]`` for the sympy function ``theta(t)``,
    ``tr[theta.diff(t)]`` for its velocity); a key that names no row raises
    :class:`UnknownStateError` (a ``KeyError`` and a ``ValueError``) listing the known names.
    The trajectory is immutable (a frozen dataclass); :meth:`named` returns a copy with names.
    ``numpy.asarray(tr)`` is ``tr.y``.

    Examples
    --------
    >>> import numpy as np
    >>> tr = Trajectory(t=[0.0, 1.0], y=[[0.1, 0.2], [3.0, 4.0]], coordinates=("x",))
    >>> tr.names
    ('x', 'x_dot')
    >>> tr["x_dot"], tr.q.shape
    (array([3., 4.]), (1, 2))
    >>> Trajectory(t=[0.0], y=[[1.0]]).names is None
    True
    """

    t: np.ndarray
    y: np.ndarray
    nfev: int = 0
    method: str = ""
    info: dict = field(default_factory=dict, repr=False, compare=False)
    names: tuple | None = field(default=None, repr=False, compare=False)
    coordinates: tuple | None = field(default=None, repr=False, compare=False)
    symbols: tuple | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        y = np.asarray(self.y, dtype=float)
        if y.ndim != 2 or y.shape[1] != t.shape[0]:
            raise ValueError(f"y must have shape (n_state, {t.shape[0]}), got {y.shape}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "y", y)
        n_state = y.shape[0]
        coords, names, symbols = self.coordinates, self.names, self.symbols
        if coords is not None:
            if isinstance(coords, str):
                coords = (coords,)
            coords = tuple(coords)
            if not all(isinstance(c, str) and c for c in coords):
                raise ValueError(f"coordinates must be non-empty names (str), got {coords!r}")
            if 2 * len(coords) != n_state:
                raise ValueError(f"coordinates name {len(coords)} coordinates, but a state (q, q') of "
                                 f"{n_state} rows has {n_state / 2:g}")
            if names is None:
                names = coords + tuple(f"{c}_dot" for c in coords)
        if names is not None:
            names = _state_tuple("names", names, n_state)
            if not all(isinstance(s, str) and s for s in names):
                raise ValueError(f"names must be non-empty strings, got {names!r}")
            if len(set(names)) != len(names):
                raise ValueError(f"names must be distinct, got {names!r}")
            if coords is not None and names[:len(coords)] != coords:
                raise ValueError(f"names {names!r} must begin with the coordinates {coords!r}")
        keys = {}
        if symbols is not None:
            symbols = _state_tuple("symbols", symbols, n_state)
            for i, s in enumerate(symbols):
                if s is not None:
                    keys.setdefault(s, i)
        if names is not None:
            keys.update({name: i for i, name in enumerate(names)})
        object.__setattr__(self, "coordinates", coords)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "symbols", symbols)
        object.__setattr__(self, "_keys", keys)

    @property
    def n_state(self) -> int:
        """Length of the state vector."""
        return self.y.shape[0]

    def __len__(self) -> int:
        return self.t.shape[0]

    def __repr__(self) -> str:
        return (f"Trajectory(n_state={self.n_state}, samples={len(self)}, "
                f"t=[{self.t[0]:.6g}, {self.t[-1]:.6g}], method={self.method!r})")

    def _known(self) -> str:
        if self.names is None:
            return ("this Trajectory has no state names (it comes from a bare right-hand side); "
                    "index tr.y by row, or give names (Trajectory.named)")
        return "known names: " + ", ".join(self.names)

    def row(self, key) -> int:
        """The row of ``y`` that ``key`` (a name or a symbol, as for ``tr[key]``) names.

        Raises
        ------
        UnknownStateError
            If ``key`` names no row (the message lists the known names).

        Examples
        --------
        >>> Trajectory(t=[0.0], y=[[1.0], [0.0]], coordinates=("x",)).row("x_dot")
        1
        """
        try:
            i = self._keys.get(key)
        except TypeError:  # unhashable key
            i = None
        if i is None and not isinstance(key, str) and self.symbols is not None:
            # the same function of a time symbol with other assumptions: match the printed form
            printed = str(key)
            i = next((k for k, s in enumerate(self.symbols) if s is not None and str(s) == printed), None)
        if i is None:
            raise UnknownStateError(f"{key!r} is not a state of this trajectory; {self._known()}")
        return i

    def __getitem__(self, key) -> np.ndarray:
        """The ``(N,)`` samples of the row named ``key`` (a name or a sympy coordinate/velocity)."""
        return self.y[self.row(key)]

    def __contains__(self, key) -> bool:
        try:
            self.row(key)
        except UnknownStateError:
            return False
        return True

    def __iter__(self):
        raise TypeError("a Trajectory is not iterable: use tr.t, tr.y, or tr[name] for one state row")

    def __array__(self, dtype=None, copy=None):
        """``numpy.asarray(tr)`` is the states ``tr.y`` (so functions of states accept a trajectory)."""
        y = self.y if dtype is None else self.y.astype(dtype, copy=False)
        return y.copy() if copy else y

    def _lagrangian(self, what):
        if self.coordinates is None:
            state = f"its state is ({', '.join(self.names)})" if self.names is not None else "its state is unnamed"
            raise ValueError(f"Trajectory.{what} applies to Lagrangian-type states y = (q, q'); this "
                             f"trajectory records no coordinates ({state})")
        return len(self.coordinates)

    @property
    def q(self) -> np.ndarray:
        """The coordinates ``q_1..q_n`` at every sample, shape ``(n, N)`` (Lagrangian-type states only).

        Raises
        ------
        ValueError
            If the trajectory records no :attr:`coordinates` (its state is not ``(q, q')``).
        """
        return self.y[:self._lagrangian("q")]

    @property
    def qdot(self) -> np.ndarray:
        """The velocities ``q'_1..q'_n`` at every sample, shape ``(n, N)`` (Lagrangian-type states only).

        Raises
        ------
        ValueError
            If the trajectory records no :attr:`coordinates` (its state is not ``(q, q')``).
        """
        n = self._lagrangian("qdot")
        return self.y[n:2 * n]

    def named(self, names=None, coordinates=None, symbols=None) -> "Trajectory":
        """A copy with these state names (see the attributes; they replace any the trajectory had,
        ``named()`` removes them); the samples are shared, not copied.

        Examples
        --------
        >>> tr = Trajectory(t=[0.0, 1.0], y=[[1.0, 0.5], [0.0, -1.0]]).named(coordinates=["x"])
        >>> tr.names, float(tr["x"][1])
        (('x', 'x_dot'), 0.5)
        """
        return _replace(self, names=names, coordinates=coordinates, symbols=symbols)


def _named(rhs, traj: Trajectory) -> Trajectory:
    """``traj`` with the state names ``rhs.state_names`` (a dict of :meth:`Trajectory.named`'s
    arguments) that a system's right-hand side may carry, when they fit its state."""
    layout = getattr(rhs, "state_names", None)
    if not layout or traj.names is not None:
        return traj
    names = layout.get("names") or ()
    coords = layout.get("coordinates") or ()
    if len(names) != traj.n_state and 2 * len(coords) != traj.n_state:
        return traj
    return traj.named(**layout)




def simulate(
    rhs: Callable[[float, np.ndarray], np.ndarray],
    y0,
    t_span,
    *,
    t_eval=None,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = np.inf,
    events=None,
    step: float | None = None,
) -> Trajectory:
    """Integrate ``dy/dt = rhs(t, y)`` from ``y0`` over ``t_span``.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y) -> dy/dt`` with ``y`` of shape ``(n_state,)``.
    y0 : array_like, shape (n_state,)
        Initial state.
    t_span : (float, float)
        Start and end time in seconds.
    t_eval : array_like, optional
        Times at which to store the solution (within ``t_span``). By default the
        solver's own steps are returned.
    method : str, default ``"DOP853"``
        Any :func:`scipy.integrate.solve_ivp` method name, or ``"gauss-legendre"``: the
        3-stage Gauss-Legendre collocation method (order 6, implicit, symmetric), with the
        fixed step ``step``; for systems from :meth:`LagrangianSystem.to_numeric
        <mechanics.LagrangianSystem.to_numeric>` it integrates the canonical equations in
        ``(q, p)``, where it is symplectic: the energy error stays bounded (no secular drift)
        over very long runs. ``rtol``/``atol`` do not apply to it (its stages are solved to
        round-off); ``t_eval`` samples are cubic Hermite interpolants between steps.
    rtol, atol : float
        Relative and absolute tolerances.
    max_step : float
        Largest step the solver may take.
    events : callable or list of callables, optional
        Passed to :func:`scipy.integrate.solve_ivp`; the event times are returned in
        ``Trajectory.info["t_events"]``.
    step : float, optional
        Step of the fixed-step method ``"gauss-legendre"`` in s (rounded down so that a
        whole number of steps spans ``t_span``); default ``min(max_step, |t1 - t0| / 1000)``.

    Notes
    -----
    Fast path: when ``rhs`` carries compiled code (``rhs.compiled(t, y, out, p)`` with
    ``p = rhs.params``, as the ``rhs`` of every :class:`~mechanics.NumericLagrangianSystem`
    does) and numba is available, the default ``"DOP853"`` runs in a compiled kernel that
    reproduces scipy's DOP853 (same coefficients, error norm, step-size control, initial
    step and dense output), so the answer agrees with :func:`scipy.integrate.solve_ivp` to
    round-off. ``events`` are then handled as :func:`scipy.integrate.solve_ivp` does (the
    event functions, plain Python, are evaluated at every step, and their roots found by
    scipy's ``brentq`` on the step's dense output). Other methods use
    :func:`scipy.integrate.solve_ivp`. Set ``MECHANICS_DISABLE_NUMBA=1`` to force the
    reference path; ``Trajectory.info["compiled"]`` says which path ran.

    No call waits for a compiler: a system from :meth:`LagrangianSystem.to_numeric
    <mechanics.LagrangianSystem.to_numeric>` runs compiled as soon as its generated code is
    compiled (shared by all parameter values and all systems with the same equations, and
    kept in an on-disk cache); until then each call runs on the plain path while a separate
    process compiles it (``MECHANICS_BACKGROUND_COMPILE=0`` compiles on the first call
    instead). So the path a call takes can depend on timing, the answer only to round-off.

    Returns
    -------
    Trajectory
        ``t`` of shape ``(N,)``, ``y`` of shape ``(n_state, N)``.

    Raises
    ------
    ValueError
        For non-finite initial states, a bad time span or bad tolerances.
    IntegrationError
        If the solver fails (the message is the solver's reason), or the solution
        becomes non-finite.

    Examples
    --------
    The oscillator ``x'' = -omega^2 x`` with ``omega = 2`` rad/s, state ``y = (x, x')``, from
    ``x = 1`` at rest: ``x = cos(2 t)``, so a quarter period later ``x = 0``, ``x' = -2``:

    >>> import numpy as np
    >>> from mechanics import simulate
    >>> def rhs(t, y):
    ...     return np.array([y[1], -4.0 * y[0]])
    >>> tr = simulate(rhs, [1.0, 0.0], (0.0, np.pi), t_eval=[0.0, np.pi / 4, np.pi / 2])
    >>> np.allclose(tr.y, [[1.0, 0.0, -1.0], [0.0, -2.0, 0.0]], atol=1e-8)
    True

    The symplectic ``"gauss-legendre"`` method (fixed step 0.05 s) keeps the energy
    ``x'^2/2 + 2 x^2 = 2`` over 5 periods to round-off:

    >>> tr = simulate(rhs, [1.0, 0.0], (0.0, 5 * np.pi), method="gauss-legendre", step=0.05)
    >>> bool(np.allclose(tr.y[1]**2 / 2 + 2 * tr.y[0]**2, 2.0, rtol=1e-12))
    True
    """
    y0 = finite_array("y0", y0, ndim=1)
    t_span, t_eval = _check_span(t_span, t_eval)
    rtol = positive("rtol", rtol)
    atol = positive("atol", atol)
    if not max_step > 0:
        raise ValueError(f"max_step must be positive, got {max_step!r}")
    _check_initial_rate(rhs, t_span[0], y0)
    if isinstance(method, str) and method.lower().replace("_", "-") in _GAUSS_LEGENDRE_NAMES:
        if events is not None:
            raise ValueError("events are not supported by method='gauss-legendre'")
        with _simulation_running():
            return _named(rhs, _simulate_gauss_legendre(rhs, y0, t_span, t_eval, step, max_step))
    if step is not None:
        raise ValueError("step applies only to the fixed-step method 'gauss-legendre'")
    fast = _compiled_rhs(rhs, for_simulate=True) if method == "DOP853" else None
    try:
        with _simulation_running():   # background builds yield the interpreter meanwhile
            return _named(rhs, _simulate_dop853_or_scipy(rhs, y0, t_span, t_eval, method, rtol, atol,
                                                         max_step, events, fast))
    finally:
        start = getattr(rhs, "start_background_build", None)
        if fast is None and start is not None and method == "DOP853":
            start()  # after the first result: compile for the next calls


def _simulate_dop853_or_scipy(rhs, y0, t_span, t_eval, method, rtol, atol, max_step, events, fast):
    if fast is not None:
        if rtol < 100 * _EPS:  # as scipy's validate_tol (which warns)
            rtol = 100 * _EPS
        if events is None:
            t_out, y_out, nfev, status = _dop853(fast, t_span[0], t_span[1], y0, t_eval, rtol=rtol, atol=atol,
                                                 max_step=max_step, p=_params(rhs))
            if status == 0 and np.all(np.isfinite(y_out)):
                return Trajectory(t=t_out, y=y_out, nfev=nfev, method=method, info={"compiled": True})
        else:
            traj = _dop853_with_events(fast, _params(rhs), y0, t_span, t_eval, rtol, atol, max_step, events)
            if traj is not None:
                return traj
        # failure: rerun the reference path, which raises the reference error
    elif events is None and method == "DOP853":
        plain = _plain_float_rhs(rhs, y0)
        if plain is not None:    # no numba (Pyodide): the kernel's algorithm on Python floats
            f, p = plain
            if rtol < 100 * _EPS:
                rtol = 100 * _EPS
            try:
                t_out, y_out, nfev, status = _dop853_floats(f, t_span[0], t_span[1], y0, t_eval, rtol=rtol,
                                                            atol=atol, max_step=max_step, p=p)
            except (ArithmeticError, ValueError, TypeError, IndexError):   # e.g. a singular mass matrix
                status = -1
            if status == 0 and np.all(np.isfinite(y_out)):
                return Trajectory(t=t_out, y=y_out, nfev=nfev, method=method, info={"compiled": False})
            # failure: the reference path below raises the reference error
    from scipy.integrate import solve_ivp

    sol = solve_ivp(rhs, t_span, y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    max_step=max_step, events=events)
    if not sol.success:
        raise IntegrationError(f"integration failed at t = {sol.t[-1] if sol.t.size else t_span[0]:.6g}: "
                               f"{sol.message}")
    if not np.all(np.isfinite(sol.y)):
        raise IntegrationError("integration produced non-finite values (NaN or inf); "
                               "the motion may have reached a singularity of the equations")
    info = {"compiled": False}
    if events is not None:
        info["t_events"] = sol.t_events
        info["y_events"] = sol.y_events
    return Trajectory(t=sol.t, y=sol.y, nfev=int(sol.nfev), method=method, info=info)


def _check_initial_rate(rhs, t0, y0):
    """One call ``rhs(t0, y0)``: it must return a finite array shaped like ``y0``.

    A non-finite initial rate would make the solver's initial step NaN, and
    :func:`scipy.integrate.solve_ivp` then never terminates; fail clearly instead.
    """
    dy = np.asarray(rhs(t0, y0), dtype=float)
    if dy.shape != y0.shape:
        raise ValueError(f"rhs(t0, y0) must return an array of shape {y0.shape}, got {dy.shape}")
    if not np.all(np.isfinite(dy)):
        raise ValueError(f"rhs(t0, y0) is not finite (NaN or inf) at t0 = {t0:g}: y0 = {y0} is a "
                         "singular point of the equations")


def _plain_float_rhs(rhs, y0):
    """``(f, p)`` for :func:`mechanics._compiled.dop853_floats`, or ``None`` (then scipy integrates).

    Only where the generated code runs as plain Python instead of numba (Pyodide; see
    :data:`mechanics._compiled.PLAIN_PYTHON_RHS`), for a right-hand side that carries it
    (:meth:`mechanics._compiled.CompiledRHS.plain_kernel`).
    """
    get = getattr(rhs, "plain_kernel", None)    # (None itself where numba runs or PLAIN_PYTHON_RHS is off)
    try:
        return get(y0) if get is not None else None
    except Exception:  # a broken helper must not break the reference path
        return None


def _params(rhs):
    """The parameter vector ``p`` that ``rhs.compiled(t, y, out, p)`` takes (empty if none)."""
    p = getattr(rhs, "params", None)
    return np.empty(0) if p is None else np.ascontiguousarray(p, dtype=float)


def _compiled_rhs(rhs, for_simulate=False):
    """The compiled ``f(t, y, out)`` carried by ``rhs`` (``rhs.compiled``), or ``None``.

    With ``for_simulate``, a right-hand side that builds its code in the background
    (:class:`mechanics._compiled.CompiledRHS` with ``background=True``) gives its compiled
    function only if it is ready (``None`` here otherwise: the call runs on the reference path).
    """
    if not _numba_enabled():
        return None
    try:
        if for_simulate and hasattr(rhs, "for_simulate"):
            return rhs.for_simulate()
        return getattr(rhs, "compiled", None)
    except Exception:  # a broken property must not break the reference path
        return None


def _hermite(t, y, dy, t_eval):
    """Cubic Hermite interpolation of samples ``y`` (n, N) with derivatives ``dy`` at ``t_eval``."""
    idx = np.clip(np.searchsorted(t, t_eval, side="right") - 1, 0, t.size - 2) if t[-1] > t[0] else \
        np.clip(t.size - 1 - np.searchsorted(t[::-1], t_eval, side="left"), 0, t.size - 2)
    h = t[idx + 1] - t[idx]
    s = (t_eval - t[idx]) / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    return (h00 * y[:, idx] + h10 * h * dy[:, idx] + h01 * y[:, idx + 1] + h11 * h * dy[:, idx + 1])


def _simulate_gauss_legendre(rhs, y0, t_span, t_eval, step, max_step) -> Trajectory:
    """Fixed-step Gauss-Legendre (order 6); canonical ``(q, p)`` form where ``rhs`` provides one."""
    t0, t1 = t_span
    length = abs(t1 - t0)
    h_max = min(max_step, length / 1000) if step is None else positive("step", step)
    n_steps = max(1, int(np.ceil(length / h_max * (1 - 1e-12))))
    h = (t1 - t0) / n_steps
    compiled = _compiled_rhs(rhs)
    canonical = getattr(rhs, "canonical", None) if hasattr(rhs, "canonical") else None
    use_numba = _numba_enabled()
    try:
        ts, ys, nfev, status = _gauss_legendre_run(rhs, y0, t0, h, n_steps, compiled, canonical, use_numba)
    except ZeroDivisionError:  # plain-Python generated code at a singular mass matrix
        status = 2
    if status != 0 or not np.all(np.isfinite(ys)):
        raise IntegrationError("integration produced non-finite values (NaN or inf); "
                               "the motion may have reached a singularity of the equations")
    info = {"compiled": use_numba and (canonical is not None or compiled is not None),
            "step": h, "canonical": canonical is not None}
    if t_eval is not None:
        if compiled is not None:
            dys = _map_states(compiled, ts, ys, ys.shape[0], p=_params(rhs))
        else:
            dys = np.column_stack([np.asarray(rhs(tk, ys[:, k]), dtype=float) for k, tk in enumerate(ts)])
        ys = _hermite(ts, ys, dys, t_eval)
        ts = t_eval
    return Trajectory(t=ts, y=ys, nfev=nfev, method="gauss-legendre", info=info)


def _gauss_legendre_run(rhs, y0, t0, h, n_steps, compiled, canonical, use_numba):
    ys = None
    if canonical is not None:
        to_canonical, g, n = canonical
        z0 = to_canonical(t0, y0)
        ts, zs, nfev, status = _gauss_legendre(g, t0, h, n_steps, z0, compiled=use_numba, p=_params(rhs))
        if status == 0:
            rates = _map_states(g, ts, zs, 2 * n, compiled=use_numba, p=_params(rhs))
            ys = np.vstack([zs[:n], rates[:n]])
    else:
        f = compiled if compiled is not None else _python_rhs(rhs)
        ts, ys, nfev, status = _gauss_legendre(f, t0, h, n_steps, y0, compiled=compiled is not None,
                                               p=_params(rhs))
    return ts, ys, nfev, status


def _dense_step(fun, t_old, y_old, t_new, y_new):
    """scipy's DOP853 dense output on the step ``[t_old, t_new]`` (stages recomputed in numpy)."""
    from . import _dop853_tables as dc
    from ._events import Dop853DenseOutput, rk_step

    n_st = dc.N_STAGES
    h = t_new - t_old
    K = np.empty((dc.N_STAGES_EXTENDED, y_old.size))
    rk_step(fun, t_old, y_old, fun(t_old, y_old), h, dc.A[:n_st, :n_st], dc.B, dc.C[:n_st], K[:n_st + 1])
    for s, (a, c) in enumerate(zip(dc.A[n_st + 1:], dc.C[n_st + 1:]), start=n_st + 1):
        K[s] = fun(t_old + c * h, y_old + np.dot(K[:s].T, a[:s]) * h)
    F = np.empty((dc.INTERPOLATOR_POWER, y_old.size))
    dy = y_new - y_old
    F[0] = dy
    F[1] = h * K[0] - dy
    F[2] = 2 * dy - h * (K[n_st] + K[0])
    F[3:] = h * np.dot(dc.D, K)
    return Dop853DenseOutput(t_old, t_new, y_old, F)


def _event_values(event, ts, ys):
    """``event(t_k, y_k)`` for every sample (one vectorised call if the event allows it)."""
    try:
        with np.errstate(all="ignore"):
            g = np.asarray(event(ts, ys), dtype=float)
        if g.shape == ts.shape:
            for k in (0, ts.size - 1):  # the vectorised call must agree with the scalar one
                if not np.isclose(g[k], float(event(ts[k], ys[:, k].copy())), rtol=1e-12, atol=1e-300):
                    raise ValueError
            return g
    except Exception:  # noqa: BLE001 - any failure: fall back to one call per sample
        pass
    return np.array([float(event(ts[k], ys[:, k].copy())) for k in range(ts.size)])


def _dop853_with_events(f, p, y0, t_span, t_eval, rtol, atol, max_step, events):
    """Compiled DOP853 with :func:`scipy.integrate.solve_ivp`'s event handling.

    The steps are taken by the compiled kernel; the event functions are evaluated at every
    step (one vectorised call when possible), and in each step where one changes sign its root
    is found with scipy's own routine (``brentq`` on the DOP853 dense output of that step), with
    the same ``direction``/``terminal`` rules. Returns ``None`` if the kernel failed.
    """
    from ._events import find_active_events, handle_events, prepare_events

    t0, t1 = t_span
    ts, ys, nfev, status = _dop853(f, t0, t1, y0, None, rtol=rtol, atol=atol, max_step=max_step, p=p)
    if status != 0 or not np.all(np.isfinite(ys)):
        return None
    events, max_events, event_dir = prepare_events(events)
    G = np.vstack([_event_values(ev, ts, ys) for ev in events])
    event_count = np.zeros(len(events))
    t_events = [[] for _ in events]
    y_events = [[] for _ in events]
    n = y0.size

    def fun(t, y):
        out = np.empty(n)
        f(t, np.ascontiguousarray(y, dtype=float), out, p)
        return out

    # candidate steps: some event changes sign in the step (the exact test is scipy's, below)
    g_old, g_new = G[:, :-1], G[:, 1:]
    cand = np.flatnonzero(np.any(((g_old <= 0) & (g_new >= 0)) | ((g_old >= 0) & (g_new <= 0)), axis=0)) + 1
    end = ts.size - 1
    t_end, y_end = None, None
    for k in cand:
        active = find_active_events(G[:, k - 1], G[:, k], event_dir)
        if active.size == 0:
            continue
        sol = _dense_step(fun, ts[k - 1], ys[:, k - 1], ts[k], ys[:, k])
        nfev += 16
        event_count[active] += 1
        root_indices, roots, terminate = handle_events(sol, events, active, event_count, max_events,
                                                       ts[k - 1], ts[k])
        for e, te in zip(root_indices, roots):
            t_events[e].append(te)
            y_events[e].append(sol(te))
        if terminate:
            end = k
            t_end = float(roots[-1])
            y_end = sol(t_end)
            break
    info = {"compiled": True,
            "t_events": [np.asarray(te) for te in t_events],
            "y_events": [np.asarray(ye) for ye in y_events]}
    if t_eval is None:
        t_out, y_out = ts[:end + 1].copy(), ys[:, :end + 1].copy()
        if t_end is not None:
            t_out[-1], y_out[:, -1] = t_end, y_end
    else:
        if t_end is not None:
            direction = 1.0 if t1 >= t0 else -1.0
            t_eval = t_eval[direction * (t_eval - t_end) <= 0]
        if t_eval.size:
            t_out, y_out, nfev2, status = _dop853(f, t0, t1, y0, t_eval, rtol=rtol, atol=atol,
                                                  max_step=max_step, p=p)
            nfev += nfev2
            if status != 0 or not np.all(np.isfinite(y_out)):
                return None
        else:
            t_out, y_out = np.empty(0), np.empty((n, 0))
    return Trajectory(t=t_out, y=y_out, nfev=nfev, method="DOP853", info=info)


def stacked_rhs(rhs: Callable, copies: int, n: int) -> "_compiled.CompiledRHS":
    """Right-hand side of ``copies`` independent copies of a system stacked in one state vector.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y) -> dy/dt`` of one copy, ``y`` of length ``n`` (for instance the ``rhs`` of a
        :class:`~mechanics.NumericLagrangianSystem`, state ``(q, q')``, or of a
        :class:`~mechanics.NumericHamiltonianSystem`, state ``(q, p)``).
    copies : int
        Number of copies, at least 1.
    n : int
        Length of one copy's state, at least 1.

    Returns
    -------
    callable
        ``rhs(t, Y)`` for ``Y = (y_1, ..., y_copies)`` (length ``copies * n``), each ``y_c``
        evolving on its own (e.g. a reference orbit and a nearby one, for Lyapunov exponents
        and separations, or a cloud of initial conditions). If ``rhs`` carries compiled code
        (``rhs.compiled``) the stacked one does too, so :func:`mechanics.simulate` runs it in
        the compiled integrator; otherwise it is integrated on the reference path.

    Raises
    ------
    ValueError
        If ``copies`` or ``n`` is not a positive integer.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.integrate import simulate, stacked_rhs
    >>> pair = stacked_rhs(lambda t, y: np.array([y[1], -y[0]]), 2, 2)   # two harmonic oscillators
    >>> traj = simulate(pair, [1.0, 0.0, 0.0, 1.0], (0.0, np.pi / 2), t_eval=[np.pi / 2])
    >>> np.round(traj.y[:, -1], 8).tolist()
    [0.0, -1.0, 1.0, 0.0]
    """
    for name, value in (("copies", copies), ("n", n)):
        try:
            ok = not isinstance(value, bool) and float(value).is_integer() and int(value) >= 1
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    copies, n = int(copies), int(n)

    def reference(t, Y):
        Y = np.asarray(Y, dtype=float)
        return np.concatenate([np.asarray(rhs(t, Y[c * n:(c + 1) * n]), dtype=float) for c in range(copies)])

    def build():
        base = getattr(rhs, "compiled", None)
        if base is None:
            raise RuntimeError("no compiled base right-hand side")
        py = getattr(base, "py_func", None)
        module = getattr(py, "__module__", "") or ""
        if module.startswith("mechanics_generated_"):
            body = [f"for _c in range({copies}):",
                    f"    _base(t, y[_c * {n}:(_c + 1) * {n}], out[_c * {n}:(_c + 1) * {n}], p)"]
            from ._codegen import compile_rhs, function_source
            return compile_rhs("_stacked_rhs", f"{module}.{py.__name__} x {copies} (n = {n})",
                               lambda: f"from {module} import {py.__name__} as _base\n\n\n"
                               + function_source("_stacked_rhs", "t, y, out, p", body))

        def stacked(t, y, out, p):  # not a generated module: compile in memory
            for c in range(copies):
                base(t, y[c * n:(c + 1) * n], out[c * n:(c + 1) * n], p)
        return _compiled._numba().njit(_compiled.rhs_signature(), error_model="numpy")(stacked)

    def plain_lists():   # without numba: the copies of a base that runs on lists (plain_kernel)
        get = getattr(rhs, "list_function", None)
        base = get() if get is not None else None
        if base is None:
            return None

        def stacked_lists(t, y, out, p):
            for c in range(copies):
                part = [0.0] * n
                base(t, y[c * n:(c + 1) * n], part, p)
                out[c * n:(c + 1) * n] = part
        return stacked_lists

    return _compiled.CompiledRHS(reference, build, params=getattr(rhs, "params", None), plain_lists=plain_lists)
