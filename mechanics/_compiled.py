"""Compiled fast paths (numba), with the same algorithms in plain Python as the fallback.

Why numba
---------
The systems of the book are generated symbolically (sympy), so their right-hand
sides are only known at run time. numba compiles such generated Python source in
a fraction of a second (and caches it on disk), and a *first-class function*
argument (``numba.types.FunctionType``) lets the integrator kernels below be
compiled **once** and cached (``cache=True``), whatever the system: only the small
right-hand side is compiled per system, once, whatever its parameter values. CyRK,
the other candidate, calls a Python right-hand side through Python at every
evaluation (``pysolve_ivp``), needs it written in Cython (``cysolve_ivp``: a C++
compiler run per system) or, in its numba flavour, recompiles its solver for every
new right-hand side; numba is already a
dependency of the package, and it keeps one code base for the compiled and the
pure-Python paths: every kernel here is a plain Python function that numba
compiles, and that runs as it is (slowly, with identical arithmetic) when numba
is missing or disabled with the environment variable ``MECHANICS_DISABLE_NUMBA=1``.

numba itself is imported only when compiled code is first needed (:func:`_numba`), not by
``import mechanics`` (it costs about 0.4 s to import and 0.5 s more to set up its compiler).

Right-hand sides used by the kernels have the signature ``f(t, y, out, p) -> None``
(``out`` receives ``dy/dt``; ``p`` is the vector of parameter values, so one compiled
function serves every parameter set of a system), see :func:`rhs_signature`.

Contents
--------
* :func:`dop853` -- scipy's DOP853 (same coefficients, error norm, step-size control,
  initial step and dense output as :func:`scipy.integrate.solve_ivp`), compiled.
* :func:`gauss_legendre` -- the 3-stage Gauss-Legendre collocation method (order 6,
  symmetric and symplectic), fixed step, stages solved by fixed-point iteration.
* :class:`CompiledRHS` -- a right-hand side that is an ordinary ``rhs(t, y)`` callable
  and also carries its compiled form (``.compiled``), and optionally the canonical
  (Hamiltonian) vector field used by the symplectic integrator.
* :func:`run_yielding` -- a daemon thread that gives the GIL back while a simulation runs.
* The generated-code machinery (source writing, the shared cache, background builds) is in
  :mod:`mechanics._codegen`; its helpers are re-exported here under their old names.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import threading
import time
from typing import Callable

import numpy as np

from . import _dop853_tables as _dc

__all__ = [
    "NUMBA_AVAILABLE",
    "CompiledRHS",
    "background_compile_enabled",
    "plain_function",
    "RHS_SIGNATURE",
    "rhs_signature",
    "compile_rhs",
    "dop853",
    "dop853_floats",
    "gauss_legendre",
    "gauss_legendre_tableau",
    "cse_lines",
    "function_source",
    "numba_enabled",
    "python_rhs",
    "run_yielding",
    "simulation_running",
    "stacked_rhs",
]

def _numba_installed() -> bool:
    try:
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):  # a finder that refuses it (as in Pyodide), or a broken entry
        return False


#: True if numba can be imported (looked up without importing it; False once an import failed).
NUMBA_AVAILABLE = _numba_installed()
_nb = None     # the numba module, once :func:`_numba` has imported it
_nbt = None    # numba.types
_RHS_TYPE = None
_NUMBA_LOCK = threading.RLock()

#: Without numba, call the generated right-hand sides as plain Python instead of the numpy
#: reference (several times faster per call). On in Pyodide (the live book); elsewhere only with
#: ``MECHANICS_PLAIN_RHS=1`` (tests of that path on a desktop without numba).
PLAIN_PYTHON_RHS = sys.platform == "emscripten" or os.environ.get("MECHANICS_PLAIN_RHS", "0").strip() in ("1", "true", "yes")


def numba_enabled() -> bool:
    """True if numba is importable and not disabled by ``MECHANICS_DISABLE_NUMBA=1``.

    Examples
    --------
    >>> isinstance(numba_enabled(), bool)
    True
    """
    return NUMBA_AVAILABLE and os.environ.get("MECHANICS_DISABLE_NUMBA", "0").strip() not in ("1", "true", "yes")


def background_compile_enabled() -> bool:
    """True if new generated code may be built in the background (a build process and a thread).

    Needs numba (so never under Pyodide or with ``MECHANICS_DISABLE_NUMBA=1``, where everything
    runs on the plain path and no thread or process is started), a platform with threads, and
    ``MECHANICS_BACKGROUND_COMPILE`` not set to ``0``. Nothing is started at import: the first
    background build starts after the first result of a new system has been returned.

    Examples
    --------
    >>> background_compile_enabled() in (True, False)
    True
    """
    return (numba_enabled() and sys.platform != "emscripten"
            and os.environ.get("MECHANICS_BACKGROUND_COMPILE", "1").strip().lower() not in ("0", "false", "no"))


def _numba():
    """Import numba (once) and set up what the kernels need: types, signatures, compiled helpers."""
    global _nb, _nbt, _RHS_TYPE, RHS_SIGNATURE, _prange, NUMBA_AVAILABLE
    if _nb is None:
        with _NUMBA_LOCK:
            if _nb is None:
                try:
                    import numba
                    from numba import types
                except ImportError:   # found but not importable: the plain paths from now on
                    NUMBA_AVAILABLE = False
                    raise

                _nbt = types
                RHS_SIGNATURE = types.void(types.float64, types.float64[::1], types.float64[::1],
                                           types.float64[::1])
                _RHS_TYPE = types.FunctionType(RHS_SIGNATURE)
                _prange = numba.prange
                _nb = numba
    return _nb


_HELPERS: dict = {}        # name -> plain function, compiled (inlined into the kernels) by _numba_helpers
_HELPERS_DONE = False


def _numba_helpers() -> dict:
    """Replace the small helpers (``_rms``, ``_solve_small``) by their numba versions; return them."""
    global _HELPERS_DONE
    if not _HELPERS_DONE:
        nb = _numba()
        with _NUMBA_LOCK:
            if not _HELPERS_DONE:
                g = globals()
                for name, func in _HELPERS.items():
                    g[name] = nb.njit(cache=True, inline="always")(func)
                _HELPERS_DONE = True
    return {name: globals()[name] for name in _HELPERS}


def rhs_signature():
    """The numba signature ``void(float64, float64[::1], float64[::1], float64[::1])`` of ``f(t, y, out, p)``.

    Imports numba (only call it when numba is available).
    """
    _numba()
    return RHS_SIGNATURE


def __getattr__(name):  # PEP 562: RHS_SIGNATURE on demand
    if name == "RHS_SIGNATURE":
        return rhs_signature() if NUMBA_AVAILABLE else None
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _p(p):
    """Parameter vector for the kernels (empty if ``None``)."""
    return np.empty(0) if p is None else np.ascontiguousarray(p, dtype=float)


#: Seconds spent compiling (or loading from the cache) each kernel, by name.
COMPILE_TIMES: dict = {}
_KERNELS: dict = {}


def _lazy_kernel(py_func, signature_factory, **options):
    """Compile ``py_func`` on first use (numba, cached on disk) or return it as is."""
    state = {}
    lock = threading.Lock()  # a background build and the main thread must not compile it twice

    def get():
        if not numba_enabled():
            return py_func
        if "k" not in state:
            with lock:
                if "k" not in state:
                    nb = _numba()
                    _numba_helpers()
                    t0 = time.perf_counter()
                    state["k"] = nb.njit(signature_factory(), cache=True, error_model="numpy",
                                         **options)(py_func)
                    COMPILE_TIMES[py_func.__name__] = time.perf_counter() - t0
        return state["k"]

    get.ready = lambda: "k" in state or not numba_enabled()
    _KERNELS[py_func.__name__.removeprefix("_").removesuffix("_py")] = get
    return get


def kernel(name: str):
    """The lazy getter of the compiled kernel ``name`` (``"dop853"``, ``"gauss_legendre"``, ...)."""
    return _KERNELS[name]


def _maybe_njit(func):
    """Mark a small helper: compiled (inlined into callers) once numba is set up, else plain."""
    _HELPERS[func.__name__] = func
    return func


# ============================================================= simulations and yielding threads ==
_RUNNING = [0]
_RUNNING_LOCK = threading.Lock()


class simulation_running:
    """Context manager around one simulation: background threads yield the GIL meanwhile.

    :func:`mechanics.simulate` enters it; :func:`run_yielding` threads then run at most
    ``_YIELD_RUN`` seconds at a time and sleep ``_YIELD_PAUSE`` seconds between (a tenth of
    the time), so their Python work makes a simulation at most about 1.1x slower.

    Examples
    --------
    >>> with simulation_running():
    ...     simulation_running.active()
    True
    >>> simulation_running.active()
    False
    """

    def __enter__(self):
        with _RUNNING_LOCK:
            _RUNNING[0] += 1
        return self

    def __exit__(self, *exc):
        with _RUNNING_LOCK:
            _RUNNING[0] -= 1
        return False

    @staticmethod
    def active() -> bool:
        """True while a simulation runs (in any thread)."""
        return _RUNNING[0] > 0


_YIELD_RUN = 0.001
_YIELD_PAUSE = 0.009


def run_yielding(target: Callable[[], None], name: str = "mechanics-background") -> threading.Thread:
    """Run ``target()`` in a daemon thread that gives the GIL back while a simulation runs.

    The thread traces its own Python calls (``sys.settrace``, this thread only): while
    :class:`simulation_running` is active it runs for at most 1 ms, then sleeps 9 ms, so the
    simulating thread keeps about nine tenths of the interpreter. When no simulation
    runs, it runs at full speed. Exceptions of ``target`` are swallowed (a failed background
    job leaves the plain path). Returns the started thread.

    Examples
    --------
    >>> done = []
    >>> run_yielding(lambda: done.append(1)).join()
    >>> done
    [1]
    """
    slot = [time.perf_counter()]

    def tracer(frame, event, arg):
        if _RUNNING[0] > 0:
            now = time.perf_counter()
            if now - slot[0] > _YIELD_RUN:
                time.sleep(_YIELD_PAUSE)
                slot[0] = time.perf_counter()
        return None

    def main():
        sys.settrace(tracer)
        try:
            target()
        except Exception:  # pragma: no cover - a failed background job leaves the plain path
            pass
        finally:
            sys.settrace(None)

    th = threading.Thread(target=main, name=name, daemon=True)
    th.start()
    return th

# ================================================================================== DOP853 ==
_N_STAGES = _dc.N_STAGES  # 12
_A = np.ascontiguousarray(_dc.A[:_N_STAGES, :_N_STAGES])
_B = np.ascontiguousarray(_dc.B)
_C = np.ascontiguousarray(_dc.C[:_N_STAGES])
_E3 = np.ascontiguousarray(_dc.E3)
_E5 = np.ascontiguousarray(_dc.E5)
_D = np.ascontiguousarray(_dc.D)
_A_EXTRA = np.ascontiguousarray(_dc.A[_N_STAGES + 1:])
_C_EXTRA = np.ascontiguousarray(_dc.C[_N_STAGES + 1:])
_N_EXT = _dc.N_STAGES_EXTENDED  # 16
_N_POW = _dc.INTERPOLATOR_POWER  # 7
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0

#: Status codes of the kernels.
STATUS_OK, STATUS_STEP_TOO_SMALL, STATUS_NONFINITE, STATUS_MAX_STEPS = 0, 1, 2, 3


@_maybe_njit
def _rms(x):
    s = 0.0
    for i in range(x.size):
        s += x[i] * x[i]
    return math.sqrt(s / x.size)


def _dop853_py(f, t0, t_bound, y0, t_eval, rtol, atol, max_step, max_steps, p):
    """DOP853 as in :func:`scipy.integrate.solve_ivp` (see module docstring).

    ``t_eval`` empty means "return every step". Returns ``(ts, ys, nfev, status)``
    with ``ys`` of shape ``(N, n)``.
    """
    n = y0.size
    direction = 1.0 if t_bound >= t0 else -1.0
    error_exponent = -1.0 / 8.0  # error estimator order 7
    K = np.empty((_N_EXT, n))
    y = y0.copy()
    y_new = np.empty(n)
    f0 = np.empty(n)
    tmp = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    F = np.empty((_N_POW, n))
    nfev = 0
    dense = t_eval.size > 0
    # output buffers
    cap = t_eval.size if dense else 256
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    n_out = 0
    if not dense:
        ts[0] = t0
        ys[0, :] = y0
        n_out = 1
    i_eval = 0

    t = t0
    f(t, y, f0, p)
    nfev += 1
    for i in range(n):
        if not math.isfinite(f0[i]):
            return ts[:n_out], ys[:n_out], nfev, STATUS_NONFINITE

    # ---- initial step (scipy.integrate._ivp.common.select_initial_step) ----
    interval_length = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol + abs(y[i]) * rtol
    for i in range(n):
        tmp[i] = y[i] / scale[i]
    d0 = _rms(tmp)
    for i in range(n):
        tmp[i] = f0[i] / scale[i]
    d1 = _rms(tmp)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval_length)
    for i in range(n):
        y_new[i] = y[i] + h0 * direction * f0[i]
    f(t0 + h0 * direction, y_new, K[1], p)
    nfev += 1
    for i in range(n):
        tmp[i] = (K[1, i] - f0[i]) / scale[i]
    d2 = _rms(tmp) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100 * h0, h1, interval_length, max_step)

    n_steps = 0
    while direction * (t - t_bound) < 0:
        if n_steps >= max_steps:
            return ts[:n_out], ys[:n_out], nfev, STATUS_MAX_STEPS
        min_step = 10 * abs(np.nextafter(t, direction * np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        step_accepted = False
        step_rejected = False
        h = 0.0
        t_new = t
        while not step_accepted:
            if h_abs < min_step:
                return ts[:n_out], ys[:n_out], nfev, STATUS_STEP_TOO_SMALL
            h = h_abs * direction
            t_new = t + h
            if direction * (t_new - t_bound) > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            # ---- rk_step ----
            for i in range(n):
                K[0, i] = f0[i]
            for s in range(1, _N_STAGES):
                for i in range(n):
                    acc = 0.0
                    for j in range(s):
                        acc += K[j, i] * _A[s, j]
                    tmp[i] = y[i] + acc * h
                f(t + _C[s] * h, tmp, K[s], p)
            for i in range(n):
                acc = 0.0
                for j in range(_N_STAGES):
                    acc += K[j, i] * _B[j]
                y_new[i] = y[i] + h * acc
            f(t + h, y_new, K[_N_STAGES], p)
            nfev += _N_STAGES
            # ---- error norm (DOP853._estimate_error_norm) ----
            e5 = 0.0
            e3 = 0.0
            finite = True
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                a5 = 0.0
                a3 = 0.0
                for j in range(_N_STAGES + 1):
                    a5 += K[j, i] * _E5[j]
                    a3 += K[j, i] * _E3[j]
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
                if not (math.isfinite(y_new[i]) and math.isfinite(K[_N_STAGES, i])):
                    finite = False
            if e5 == 0.0 and e3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not finite or not math.isfinite(error_norm):
                error_norm = np.inf
            if error_norm < 1:
                if error_norm == 0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm ** error_exponent)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                step_accepted = True
            else:
                if not math.isfinite(error_norm):
                    h_abs *= _MIN_FACTOR
                else:
                    h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** error_exponent)
                step_rejected = True
        n_steps += 1
        t_old = t
        # ---- output ----
        if not dense:
            if n_out == ts.size:
                ts2 = np.empty(2 * ts.size)
                ys2 = np.empty((2 * ts.size, n))
                ts2[:n_out] = ts[:n_out]
                ys2[:n_out, :] = ys[:n_out, :]
                ts = ts2
                ys = ys2
            ts[n_out] = t_new
            ys[n_out, :] = y_new
            n_out += 1
        else:
            j_end = i_eval
            while j_end < t_eval.size and direction * (t_eval[j_end] - t_new) <= 0:
                j_end += 1
            if j_end > i_eval:
                # extra stages for the dense output (DOP853._dense_output_impl)
                for s in range(_N_STAGES + 1, _N_EXT):
                    a_row = _A_EXTRA[s - _N_STAGES - 1]
                    for i in range(n):
                        acc = 0.0
                        for j in range(s):
                            acc += K[j, i] * a_row[j]
                        tmp[i] = y[i] + acc * h
                    f(t_old + _C_EXTRA[s - _N_STAGES - 1] * h, tmp, K[s], p)
                nfev += _N_EXT - _N_STAGES - 1
                for i in range(n):
                    dy = y_new[i] - y[i]
                    F[0, i] = dy
                    F[1, i] = h * K[0, i] - dy
                    F[2, i] = 2 * dy - h * (K[_N_STAGES, i] + K[0, i])
                    for r in range(_N_POW - 3):
                        acc = 0.0
                        for j in range(_N_EXT):
                            acc += _D[r, j] * K[j, i]
                        F[3 + r, i] = h * acc
                for k in range(i_eval, j_end):
                    x = (t_eval[k] - t_old) / h
                    for i in range(n):
                        v = 0.0
                        for r in range(_N_POW):
                            v += F[_N_POW - 1 - r, i]
                            if r % 2 == 0:
                                v *= x
                            else:
                                v *= 1 - x
                        ys[k, i] = v + y[i]
                    ts[k] = t_eval[k]
                i_eval = j_end
                n_out = j_end
        # ---- advance ----
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f0[i] = K[_N_STAGES, i]
    return ts[:n_out], ys[:n_out], nfev, STATUS_OK


def _dop853_signature():
    f8, i8 = _nbt.float64, _nbt.int64
    return _nbt.Tuple((f8[::1], f8[:, ::1], i8, i8))(
        _RHS_TYPE, f8, f8, f8[::1], f8[::1], f8, f8, f8, i8, f8[::1])


_dop853_kernel = _lazy_kernel(_dop853_py, _dop853_signature)


def dop853(f, t0, t_bound, y0, t_eval=None, *, rtol=1e-10, atol=1e-12, max_step=np.inf,
           max_steps=10_000_000, p=None):
    """Compiled DOP853 (scipy's algorithm) for a right-hand side ``f(t, y, out, p)``.

    Returns ``(t, y, nfev, status)`` with ``y`` of shape ``(n, N)``; ``status`` is 0 on
    success, 1 if the step became too small, 2 for non-finite values, 3 if
    ``max_steps`` steps did not reach ``t_bound``.
    """
    kernel = _dop853_kernel()
    te = np.empty(0) if t_eval is None else np.ascontiguousarray(t_eval, dtype=float)
    ts, ys, nfev, status = kernel(f, float(t0), float(t_bound), np.ascontiguousarray(y0, dtype=float),
                                  te, float(rtol), float(atol), float(max_step), int(max_steps), _p(p))
    return ts.copy(), np.ascontiguousarray(ys.T), int(nfev), int(status)


# ------------------------------------------------------------- DOP853 on Python floats ------
# The tables as Python floats, each row without its zeros (adding 0.0 * K changes no finite sum).
_A_ROWS = [[(j, float(_A[s, j])) for j in range(s) if _A[s, j] != 0.0] for s in range(_N_STAGES)]
_B_ROW = [(j, float(_B[j])) for j in range(_N_STAGES) if _B[j] != 0.0]
_C_LIST = [float(c) for c in _C]
_E5_ROW = [(j, float(_E5[j])) for j in range(_N_STAGES + 1) if _E5[j] != 0.0]
_E3_ROW = [(j, float(_E3[j])) for j in range(_N_STAGES + 1) if _E3[j] != 0.0]
_A_EXTRA_ROWS = [[(j, float(_A_EXTRA[r, j])) for j in range(_N_STAGES + 1 + r) if _A_EXTRA[r, j] != 0.0]
                 for r in range(_N_EXT - _N_STAGES - 1)]
_C_EXTRA_LIST = [float(c) for c in _C_EXTRA]
_D_ROWS = [[(j, float(_D[r, j])) for j in range(_N_EXT) if _D[r, j] != 0.0] for r in range(_N_POW - 3)]


def _combine(K, row, n):
    """``sum_j K[j] * a_j`` over ``row = [(j, a_j), ...]`` componentwise, j ascending (lists of floats)."""
    acc = [0.0] * n
    for j, a in row:
        acc = [x + k * a for x, k in zip(acc, K[j])]
    return acc


def _rms_list(x):
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s / len(x))


def _dop853_floats(f, t0, t_bound, y0, t_eval, rtol, atol, max_step, max_steps, p):
    """:func:`_dop853_py` on Python floats and lists: the same operations in the same order.

    For CPython without numba (Pyodide), where :func:`_dop853_py` indexes numpy arrays element by
    element (slow) and :func:`scipy.integrate.solve_ivp` pays numpy's call overhead on every one of
    the ~16 right-hand-side calls of a step. ``f(t, y, out, p)`` takes lists (the generated code's
    plain form, :meth:`mechanics._codegen.GeneratedCode.plain`); ``y0``, ``t_eval`` (empty: every
    step) and ``p`` are lists of floats. Returns ``(ts, ys, nfev, status)``, lists (``ys`` one
    state per time). An exception of ``f`` propagates.
    """
    n = len(y0)
    direction = 1.0 if t_bound >= t0 else -1.0
    error_exponent = -1.0 / 8.0  # error estimator order 7
    K = [[0.0] * n for _ in range(_N_EXT)]
    y = list(y0)
    nfev = 0
    dense = len(t_eval) > 0
    ts, ys = [], []
    if not dense:
        ts.append(t0)
        ys.append(list(y))
    i_eval = 0
    n_eval = len(t_eval)
    isfinite = math.isfinite

    t = t0
    f0 = [0.0] * n
    f(t, y, f0, p)
    nfev += 1
    if not all(isfinite(v) for v in f0):
        return ts, ys, nfev, STATUS_NONFINITE

    # ---- initial step (scipy.integrate._ivp.common.select_initial_step) ----
    interval_length = abs(t_bound - t0)
    scale = [atol + abs(v) * rtol for v in y]
    d0 = _rms_list([v / sc for v, sc in zip(y, scale)])
    d1 = _rms_list([v / sc for v, sc in zip(f0, scale)])
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval_length)
    y_new = [v + h0 * direction * fv for v, fv in zip(y, f0)]
    f(t0 + h0 * direction, y_new, K[1], p)
    nfev += 1
    d2 = _rms_list([(k1 - fv) / sc for k1, fv, sc in zip(K[1], f0, scale)]) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100 * h0, h1, interval_length, max_step)

    n_steps = 0
    while direction * (t - t_bound) < 0:
        if n_steps >= max_steps:
            return ts, ys, nfev, STATUS_MAX_STEPS
        min_step = 10 * abs(math.nextafter(t, direction * math.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        step_accepted = False
        step_rejected = False
        h = 0.0
        t_new = t
        K[0] = f0
        while not step_accepted:
            if h_abs < min_step:
                return ts, ys, nfev, STATUS_STEP_TOO_SMALL
            h = h_abs * direction
            t_new = t + h
            if direction * (t_new - t_bound) > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            # ---- rk_step ----
            for s in range(1, _N_STAGES):
                acc = _combine(K, _A_ROWS[s], n)
                f(t + _C_LIST[s] * h, [v + a * h for v, a in zip(y, acc)], K[s], p)
            acc = _combine(K, _B_ROW, n)
            y_new = [v + h * a for v, a in zip(y, acc)]
            f(t + h, y_new, K[_N_STAGES], p)
            nfev += _N_STAGES
            # ---- error norm (DOP853._estimate_error_norm) ----
            a5s = _combine(K, _E5_ROW, n)
            a3s = _combine(K, _E3_ROW, n)
            e5 = 0.0
            e3 = 0.0
            finite = True
            k_last = K[_N_STAGES]
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                a5 = a5s[i] / sc
                a3 = a3s[i] / sc
                e5 += a5 * a5
                e3 += a3 * a3
                if not (isfinite(y_new[i]) and isfinite(k_last[i])):
                    finite = False
            if e5 == 0.0 and e3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not finite or not isfinite(error_norm):
                error_norm = math.inf
            if error_norm < 1:
                if error_norm == 0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm ** error_exponent)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                step_accepted = True
            else:
                if not isfinite(error_norm):
                    h_abs *= _MIN_FACTOR
                else:
                    h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** error_exponent)
                step_rejected = True
        n_steps += 1
        t_old = t
        # ---- output ----
        if not dense:
            ts.append(t_new)
            ys.append(y_new)
        else:
            j_end = i_eval
            while j_end < n_eval and direction * (t_eval[j_end] - t_new) <= 0:
                j_end += 1
            if j_end > i_eval:
                # extra stages for the dense output (DOP853._dense_output_impl)
                for r, row in enumerate(_A_EXTRA_ROWS):
                    acc = _combine(K, row, n)
                    f(t_old + _C_EXTRA_LIST[r] * h, [v + a * h for v, a in zip(y, acc)], K[_N_STAGES + 1 + r], p)
                nfev += _N_EXT - _N_STAGES - 1
                dy = [b - a for a, b in zip(y, y_new)]
                F = [dy, [h * k0 - d for k0, d in zip(K[0], dy)],
                     [2 * d - h * (k12 + k0) for d, k12, k0 in zip(dy, K[_N_STAGES], K[0])]]
                F += [[h * a for a in _combine(K, row, n)] for row in _D_ROWS]
                F_rev = F[::-1]
                for k in range(i_eval, j_end):
                    x = (t_eval[k] - t_old) / h
                    one_x = 1 - x
                    state = []
                    for i in range(n):
                        v = 0.0
                        for r in range(_N_POW):
                            v += F_rev[r][i]
                            if r % 2 == 0:
                                v *= x
                            else:
                                v *= one_x
                        state.append(v + y[i])
                    ts.append(t_eval[k])
                    ys.append(state)
                i_eval = j_end
        # ---- advance ----
        t = t_new
        y = y_new
        f0 = list(K[_N_STAGES])
    return ts, ys, nfev, STATUS_OK


def dop853_floats(f, t0, t_bound, y0, t_eval=None, *, rtol=1e-10, atol=1e-12, max_step=np.inf,
                  max_steps=10_000_000, p=None):
    """DOP853 (scipy's algorithm, the compiled kernel's operations) in plain Python, on floats.

    The integrator of :func:`~mechanics.simulate` without numba (Pyodide) for a right-hand side
    whose generated code runs as plain Python: ``f(t, y, out, p)`` on lists of floats. The same
    contract as :func:`dop853`: returns ``(t, y, nfev, status)`` with ``y`` of shape ``(n, N)``
    (numpy arrays) and ``status`` 0 on success, 1 if the step became too small, 2 for non-finite
    values, 3 if ``max_steps`` steps did not reach ``t_bound``. An exception of ``f`` propagates.

    Examples
    --------
    ``x'' = -x`` from ``(1, 0)`` for one period:

    >>> import math
    >>> def f(t, y, out, p):
    ...     out[0] = y[1]
    ...     out[1] = -y[0]
    >>> t, y, nfev, status = dop853_floats(f, 0.0, 2 * math.pi, [1.0, 0.0], [math.pi, 2 * math.pi])
    >>> status, [round(float(v), 9) for v in y[0]]
    (0, [-1.0, 1.0])
    """
    te = [] if t_eval is None else [float(v) for v in np.asarray(t_eval, dtype=float).ravel()]
    y0 = [float(v) for v in np.asarray(y0, dtype=float).ravel()]
    ts, ys, nfev, status = _dop853_floats(f, float(t0), float(t_bound), y0, te, float(rtol), float(atol),
                                          float(max_step), int(max_steps), [float(v) for v in _p(p)])
    y_out = np.array(ys, dtype=float).reshape(len(ys), len(y0)).T.copy()
    return np.array(ts, dtype=float), y_out, int(nfev), int(status)


# ========================================================================= Gauss-Legendre ==
_SQ15 = math.sqrt(15.0)
_GL_C = np.array([0.5 - _SQ15 / 10, 0.5, 0.5 + _SQ15 / 10])
_GL_B = np.array([5 / 18, 4 / 9, 5 / 18])
_GL_A = np.array([[5 / 36, 2 / 9 - _SQ15 / 15, 5 / 36 - _SQ15 / 30],
                  [5 / 36 + _SQ15 / 24, 2 / 9, 5 / 36 - _SQ15 / 24],
                  [5 / 36 + _SQ15 / 30, 2 / 9 + _SQ15 / 15, 5 / 36]])


def gauss_legendre_tableau():
    """Butcher tableau ``(A, b, c)`` of the 3-stage Gauss-Legendre method (order 6), as floats.

    The method of ``simulate(..., method="gauss-legendre")``: stages
    ``K_i = f(t + c_i h, y + h sum_j A_ij K_j)``, update ``y + h sum_i b_i K_i``. The nodes
    ``c = 1/2 -+ sqrt(15)/10, 1/2`` are the roots of the shifted Legendre polynomial of degree 3.

    Returns
    -------
    A : ndarray, shape (3, 3)
        The stage coefficients (a full matrix: the method is implicit).
    b : ndarray, shape (3,)
        The weights ``5/18, 4/9, 5/18``.
    c : ndarray, shape (3,)
        The nodes (fractions of a step). Fresh copies: changing them changes no integration.

    Examples
    --------
    The row sums of ``A`` are the nodes, and the quadrature ``b`` is exact for ``c^k`` up to
    ``k = 5`` (order 6):

    >>> import numpy as np
    >>> from mechanics.integrate import gauss_legendre_tableau
    >>> A, b, c = gauss_legendre_tableau()
    >>> c.round(4)
    array([0.1127, 0.5   , 0.8873])
    >>> bool(np.allclose(A.sum(axis=1), c)), [round(float(b @ c**k), 12) for k in (0, 1, 5)]
    (True, [1.0, 0.5, 0.166666666667])
    """
    return _GL_A.copy(), _GL_B.copy(), _GL_C.copy()


def _gauss_legendre_py(f, t0, h, n_steps, z0, stride, max_iter, p):
    """Fixed-step 3-stage Gauss-Legendre; returns ``(ts, zs, nfev, status)``, every ``stride``-th step.

    The stage equations ``K_i = f(t + c_i h, z + h sum_j a_ij K_j)`` are solved by
    fixed-point iteration from the previous step's stages, to round-off (until the
    correction stops decreasing); the update uses compensated (Kahan) summation so
    that round-off does not accumulate over long runs.
    """
    n = z0.size
    z = z0.copy()
    comp = np.zeros(n)
    K = np.empty((3, n))
    Kn = np.empty((3, n))
    tmp = np.empty(n)
    n_out = n_steps // stride + 1
    if n_steps % stride != 0:
        n_out += 1
    ts = np.empty(n_out)
    zs = np.empty((n_out, n))
    ts[0] = t0
    zs[0, :] = z0
    k_out = 1
    nfev = 0
    f(t0, z, tmp, p)
    nfev += 1
    for s in range(3):
        for i in range(n):
            K[s, i] = tmp[i]
    for step in range(n_steps):
        t = t0 + step * h
        d_prev = np.inf
        for it in range(max_iter):
            for s in range(3):
                for i in range(n):
                    acc = 0.0
                    for j in range(3):
                        acc += _GL_A[s, j] * K[j, i]
                    tmp[i] = z[i] + h * acc
                f(t + _GL_C[s] * h, tmp, Kn[s], p)
            nfev += 3
            d = 0.0
            for s in range(3):
                for i in range(n):
                    dd = abs(Kn[s, i] - K[s, i]) / (1.0 + abs(K[s, i]))
                    if dd > d:
                        d = dd
                    K[s, i] = Kn[s, i]
            if not math.isfinite(d):
                return ts[:k_out], zs[:k_out], nfev, STATUS_NONFINITE
            if d == 0.0 or (d >= d_prev and d < 1e-12):
                break
            d_prev = d
        for i in range(n):
            inc = h * (_GL_B[0] * K[0, i] + _GL_B[1] * K[1, i] + _GL_B[2] * K[2, i]) - comp[i]
            znew = z[i] + inc
            comp[i] = (znew - z[i]) - inc
            z[i] = znew
        if (step + 1) % stride == 0 or step + 1 == n_steps:
            ts[k_out] = t0 + (step + 1) * h
            zs[k_out, :] = z
            k_out += 1
        # predictor for the next step: the stages of this one (good for small h)
    return ts[:k_out], zs[:k_out], nfev, STATUS_OK


def _gauss_legendre_signature():
    f8, i8 = _nbt.float64, _nbt.int64
    return _nbt.Tuple((f8[::1], f8[:, ::1], i8, i8))(_RHS_TYPE, f8, f8, i8, f8[::1], i8, i8, f8[::1])


_gauss_legendre_kernel = _lazy_kernel(_gauss_legendre_py, _gauss_legendre_signature)


def gauss_legendre(f, t0, h, n_steps, z0, *, stride=1, max_iter=100, compiled=True, p=None):
    """Run :func:`_gauss_legendre_py` (compiled if ``compiled`` and numba is on).

    Returns ``(t, z, nfev, status)`` with ``z`` of shape ``(n, N)``.
    """
    kernel = _gauss_legendre_kernel() if compiled else _gauss_legendre_py
    ts, zs, nfev, status = kernel(f, float(t0), float(h), int(n_steps),
                                  np.ascontiguousarray(z0, dtype=float), int(stride), int(max_iter), _p(p))
    return np.array(ts), np.ascontiguousarray(np.asarray(zs).T), int(nfev), int(status)


def _map_states_py(f, t, Z, n_out, p):
    """``out[:, k] = f(t[k], Z[:, k])[:n_out]`` for every column (used to convert trajectories)."""
    n, N = Z.shape
    out = np.empty((n_out, N))
    z = np.empty(n)
    r = np.empty(n)
    for k in range(N):
        for i in range(n):
            z[i] = Z[i, k]
        f(t[k], z, r, p)
        for i in range(n_out):
            out[i, k] = r[i]
    return out


def _map_states_signature():
    f8, i8 = _nbt.float64, _nbt.int64
    return f8[:, ::1](_RHS_TYPE, f8[::1], f8[:, ::1], i8, f8[::1])


_map_states_kernel = _lazy_kernel(_map_states_py, _map_states_signature)


def map_states(f, t, Z, n_out, *, compiled=True, p=None):
    """Apply ``f(t, z, out, p)`` to every column of ``Z``; return the first ``n_out`` rows of the results."""
    kernel = _map_states_kernel() if compiled else _map_states_py
    return kernel(f, np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(Z, dtype=float), int(n_out),
                  _p(p))


# ======================================================================= generated-code helper ==
@_maybe_njit
def _solve_small(A, b):
    """Solve ``A x = b`` in place (``b`` becomes ``x``) by Gaussian elimination, partial pivoting."""
    n = b.size
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            b[k], b[p] = b[p], b[k]
        piv = A[k, k]
        for i in range(k + 1, n):
            m = A[i, k] / piv
            for j in range(k, n):
                A[i, j] -= m * A[k, j]
            b[i] -= m * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= A[k, j] * b[j]
        b[k] = s / A[k, k]


def python_rhs(rhs: Callable) -> Callable:
    """Wrap ``rhs(t, y) -> dy/dt`` as ``f(t, y, out, p)`` (for the Python kernels; ``p`` unused).

    Examples
    --------
    >>> f = python_rhs(lambda t, y: -y)
    >>> out = np.zeros(2)
    >>> f(0.0, np.array([1.0, 2.0]), out)
    >>> out.tolist()
    [-1.0, -2.0]
    """
    def f(t, y, out, p=None):
        out[:] = rhs(t, y)
    return f


class CompiledRHS:
    """A right-hand side ``rhs(t, y) -> dy/dt`` that also carries compiled code.

    Calling it runs the reference (plain) implementation; :func:`mechanics.integrate.simulate`
    asks :meth:`for_simulate` for the compiled function and runs the compiled kernels when it
    gets one.

    Parameters
    ----------
    reference : callable
        ``reference(t, y) -> dy/dt`` (numpy), the reference implementation.
    build : callable, optional
        ``build() -> f(t, y, out, p)`` for hand-written kernels of the package (compiled on
        first use, cached on disk); may raise (then the reference path is used).
    canonical : callable, optional
        ``canonical() -> (to_canonical, g, n)`` for the symplectic integrator:
        ``to_canonical(t, y) -> z = (q, p)`` (numpy), ``g(t, z, out)`` writing
        ``(qdot, pdot)`` (compiled), ``n`` the number of coordinates; since
        ``g`` returns ``qdot`` first, the state ``(q, qdot)`` is recovered from ``z``.
    params : array_like, optional
        The parameter vector ``p`` passed to the compiled function.
    background : bool, default False
        With ``code``: never wait for numba. A call runs compiled only if the compiled code is
        ready (built in this process, or found complete in the disk cache); otherwise it runs on
        the reference path, and after it a background build starts (see
        :meth:`mechanics._codegen.GeneratedCode.start_build`). Without it (or when
        :func:`background_compile_enabled` is false) the first call compiles.
    code : callable, optional
        ``code() -> GeneratedCode``: the system's generated code (shared by every parameter set
        and every system with the same equations). Used instead of ``build``.
    plain_lists : callable, optional
        ``plain_lists() -> f(t, y, out, p)`` (or ``None``): the hand-written kernel as plain Python
        that also runs on lists of floats (indexing and ``math`` only), for :meth:`plain_kernel`
        (generated code has that form already).
    """

    def __init__(self, reference: Callable, build: Callable | None = None, canonical: Callable | None = None,
                 params=None, background: bool = False, code: Callable | None = None,
                 plain_lists: Callable | None = None):
        if build is None and code is None:
            raise ValueError("CompiledRHS needs build or code")
        self.reference = reference
        self.params = _p(params)
        self._build = build
        self._code_factory = code
        self._code = None
        self._canonical = canonical
        self._compiled = None
        self._canon = None
        self._canon_mode = None
        self._failed = False
        self._lock = threading.Lock()
        self.background = bool(background)
        self.simulate_calls = 0
        self.compiled_calls = 0
        self._build_time = None
        self._plain = None        # the generated code as plain Python (PLAIN_PYTHON_RHS)
        self._plain_lists = plain_lists
        self._lists_fn = None     # f(t, y, out, p) on lists (plain_kernel), False if there is none
        self._shape = None        # state shape the reference accepted

    # -- the shared generated code -------------------------------------------------------------
    @property
    def code(self):
        """The :class:`mechanics._codegen.GeneratedCode` behind this right-hand side, or ``None``."""
        if self._code is None and self._code_factory is not None:
            self._code = self._code_factory()
        return self._code

    def __call__(self, t, y):
        if PLAIN_PYTHON_RHS and not numba_enabled():
            dy = self._plain_call(t, y)
            if dy is not None:
                return dy
        return self.reference(t, y)

    def _plain_function(self):
        if self._code_factory is not None:
            return self.code.plain()
        return self._build()   # numba off: the kernel's plain Python function

    def _plain_call(self, t, y):
        """``dy/dt`` from the generated code run as plain Python, or ``None`` (then the reference is used).

        Without numba (Pyodide) the generated source, plain scalar arithmetic, is several times
        faster than the numpy reference. A failure (an unsupported expression, a singular mass
        matrix: ``ZeroDivisionError``, a non-finite result) falls back to the reference, which
        raises its own clear error.
        """
        if self._plain is None:
            try:
                self._plain = self._plain_function()
            except Exception:
                self._plain = False
        if not self._plain:
            return None
        y = np.asarray(y, dtype=float)
        if y.ndim != 1:
            return None
        if self._shape != y.shape:         # the reference checks the shape (and raises) first
            dy = self.reference(t, y)
            self._shape = y.shape
            return dy
        out = np.empty(y.shape[0]) if self._code_factory is None else [0.0] * y.shape[0]
        try:
            self._plain(t, y if self._code_factory is None else y.tolist(), out,
                        self.params if self._code_factory is None else self.params.tolist())
        except (ZeroDivisionError, IndexError, ValueError, TypeError, OverflowError):
            return None
        out = np.asarray(out, dtype=float)
        return out if np.all(np.isfinite(out)) else None

    def plain_kernel(self, y0):
        """``(f, p)``: the right-hand side as plain Python on lists of floats, and its parameters as a list.

        What :func:`~mechanics.simulate` integrates with :func:`dop853_floats` where nothing is
        compiled (:data:`PLAIN_PYTHON_RHS` and numba off): the generated code, or the hand-written
        kernel given as ``plain_lists``. ``None`` otherwise, or (generated code) before a call has
        checked the state shape of ``y0`` (the first call of a shape goes to the reference, which
        raises its own errors).
        """
        if not PLAIN_PYTHON_RHS or numba_enabled():
            return None
        if self._code_factory is not None and self._shape != np.shape(y0):
            return None
        f = self.list_function()
        return None if f is None else (f, self.params.tolist())

    def list_function(self):
        """``f(t, y, out, p)`` as plain Python on lists of floats (see :meth:`plain_kernel`), or ``None``."""
        if self._lists_fn is None:
            try:
                if self._code_factory is not None:
                    f = self._plain_function()          # the generated code's plain form
                else:
                    f = self._plain_lists() if self._plain_lists is not None else None
            except Exception:
                f = None
            self._lists_fn = f if f is not None else False
        return self._lists_fn or None

    def _build_now(self):
        with self._lock:
            if self._compiled is None and not self._failed:
                t0 = time.perf_counter()
                try:
                    self._compiled = self._build()
                except Exception:  # unsupported expression: use the reference path
                    self._failed = True
                    return
                self._build_time = time.perf_counter() - t0

    @property
    def build_time(self):
        """Seconds the compiled code took to build or load (``None`` until it is ready)."""
        return self.code.build_time if self._code_factory is not None else self._build_time

    @property
    def compiled(self):
        """The function ``f(t, y, out, p)`` (call it with ``p = self.params``), compiled with numba;
        ``None`` if numba is off or compiling failed. Built on first access (this compiles now, or
        waits for a background build that is running)."""
        if not numba_enabled() or self._failed:
            return None
        if self._code_factory is not None:
            try:
                return self.code.compile_now()
            except Exception:  # the source could not even be generated
                self._failed = True
                return None
        if self._compiled is None:
            self._build_now()
        return self._compiled

    @property
    def ready(self) -> bool:
        """True if the compiled code is ready to run (or never will be: numba off, or the build failed)."""
        if not numba_enabled() or self._failed:
            return True
        if self._code_factory is not None:
            return self.code.state in ("ready", "failed")
        return self._compiled is not None

    def for_simulate(self):
        """The compiled function for one :func:`~mechanics.simulate` call, or ``None`` (reference path).

        With ``background`` (and :func:`background_compile_enabled`) this never waits: it returns
        the compiled function only if it is ready now (built in this process, or complete in the
        disk cache, which is then loaded), else ``None``; :meth:`start_background_build` starts a
        build after that call's result is computed. Otherwise the first call compiles.
        """
        self.simulate_calls += 1
        if not numba_enabled() or self._failed:
            return None
        if self._code_factory is None or not (self.background and background_compile_enabled()):
            f = self.compiled
            if f is not None and self._code_factory is not None:
                kernel("dop853")()
        else:
            try:
                f = self.code.ready_function()
            except Exception:
                self._failed = True
                return None
        if f is not None:
            self.compiled_calls += 1
        return f

    def start_background_build(self):
        """Start building in the background (no-op if ready, running, or not enabled)."""
        if not (self.background and self._code_factory is not None and background_compile_enabled()) \
                or self._failed:
            return
        code = self.code
        if code.state == "building":
            return
        if code.state == "ready" and not kernel("dop853").ready():
            run_yielding(kernel("dop853"), name="mechanics-kernel")   # rare: rhs compiled on request only
            return
        code.start_build()

    @property
    def building(self) -> bool:
        """True while a background build of the compiled code runs."""
        return self._code_factory is not None and self._code is not None and self._code.state == "building"

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a background build; return :attr:`ready`."""
        if self._code_factory is not None and self._code is not None:
            self._code.wait(timeout)
        return self.ready

    @property
    def canonical(self):
        """``(to_canonical, g, n)`` for the symplectic integrator, or ``None``."""
        if self._canonical is None:
            return None
        mode = numba_enabled()
        if self._canon is None or self._canon_mode != mode:  # rebuilt if numba is switched on/off
            self._canon_mode = mode
            try:
                self._canon = self._canonical() or False
            except Exception:  # unsupported expression: no canonical form
                self._canon = False
        return self._canon or None

# ============================================================================ flip-time maps ==
def _flip_times_py(f, q1, q2, t_max, dt, out, p):
    """First time ``|q1|`` or ``|q2|`` exceeds pi for 2-coordinate systems released from rest.

    One classical RK4 integration with step ``dt`` per point (in parallel over points
    with numba), stopped at the first flip; the flip time is located inside the step by
    linear interpolation of ``|q_i| - pi``; ``inf`` where no arm flips before ``t_max``.
    ``f(t, y, out, p)`` is the right-hand side of ``y = (q1, q2, q1', q2')``.
    """
    n_points = q1.size
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    for k in _prange(n_points):
        y = np.empty(4)
        ys = np.empty(4)
        k1 = np.empty(4)
        k2 = np.empty(4)
        k3 = np.empty(4)
        k4 = np.empty(4)
        y[0] = q1[k]
        y[1] = q2[k]
        y[2] = 0.0
        y[3] = 0.0
        t = 0.0
        result = np.inf
        for _ in range(n_steps):
            h = min(dt, t_max - t)
            f(t, y, k1, p)
            for i in range(4):
                ys[i] = y[i] + 0.5 * h * k1[i]
            f(t + 0.5 * h, ys, k2, p)
            for i in range(4):
                ys[i] = y[i] + 0.5 * h * k2[i]
            f(t + 0.5 * h, ys, k3, p)
            for i in range(4):
                ys[i] = y[i] + h * k3[i]
            f(t + h, ys, k4, p)
            f1_old = abs(y[0]) - math.pi
            f2_old = abs(y[1]) - math.pi
            for i in range(4):
                y[i] = y[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
            f1 = abs(y[0]) - math.pi
            f2 = abs(y[1]) - math.pi
            if f1 > 0 or f2 > 0:
                s1 = -f1_old / (f1 - f1_old) if f1 > 0 else np.inf
                s2 = -f2_old / (f2 - f2_old) if f2 > 0 else np.inf
                frac = min(max(min(s1, s2), 0.0), 1.0)
                result = t + h * frac
                break
            if not (math.isfinite(y[2]) and math.isfinite(y[3])):
                result = np.nan
                break
            t += h
        out[k] = result


def _flip_times_signature():
    f8 = _nbt.float64
    return _nbt.void(_RHS_TYPE, f8[::1], f8[::1], f8, f8, f8[::1], f8[::1])


_prange = range  # numba.prange once :func:`_numba` has run (before any kernel is compiled)

_flip_times_kernel = _lazy_kernel(_flip_times_py, _flip_times_signature, parallel=True)


def flip_times(f, q1, q2, t_max, dt, p=None):
    """Compiled :func:`_flip_times_py` (numba, parallel over points); ``f`` a compiled rhs."""
    q1 = np.ascontiguousarray(q1, dtype=float)
    q2 = np.ascontiguousarray(q2, dtype=float)
    out = np.empty(q1.size)
    if q1.size:
        _flip_times_kernel()(f, q1, q2, float(t_max), float(dt), out, _p(p))
    return out


# =========================================================================== stacked copies ==


# ======================================================================= driven pendulum ==
def _driven_pendulum_rhs_py(t, y, out, p):
    """``phi'' = -2 beta phi' - omega0^2 sin(phi) + gamma omega0^2 cos(omega t)``; ``p = (omega0, beta, gamma, omega)``."""
    w2 = p[0] * p[0]
    out[0] = y[1]
    out[1] = -2.0 * p[1] * y[1] - w2 * math.sin(y[0]) + p[2] * w2 * math.cos(p[3] * t)


_driven_pendulum_rhs_kernel = _lazy_kernel(_driven_pendulum_rhs_py, lambda: RHS_SIGNATURE)


def driven_pendulum_rhs():
    """The driven damped pendulum's ``f(t, y, out, p)``, compiled (numba) or plain Python."""
    return _driven_pendulum_rhs_kernel()


#: The 12-stage explicit Runge-Kutta method of order 8 inside scipy's DOP853 (Dormand-Prince), used
#: with a fixed step by the driven-pendulum ensemble.
_RK8_A = np.ascontiguousarray(_dc.A[:_dc.N_STAGES, :_dc.N_STAGES])
_RK8_B = np.ascontiguousarray(_dc.B)
_RK8_C = np.ascontiguousarray(_dc.C[:_dc.N_STAGES])


def _drive_table(omega, steps):
    """``cos(omega (s h + c_i h))`` for every step ``s`` of one period and stage ``i``: shape (steps, 12)."""
    h = 2.0 * math.pi / omega / steps
    return np.ascontiguousarray(np.cos(omega * h * (np.arange(steps)[:, None] + _RK8_C[None, :])))


def _driven_ensemble_py(phi0, v0, gammas, omega0, beta, omega, n_transient, n_samples, steps, lyapunov,
                        table, A, B, samples, lyap):
    """Stroboscopic samples (and largest Lyapunov exponents) of many driven damped pendulums.

    Orbit ``k`` has drive strength ``gammas[k]`` and starts at ``(phi0[k], v0[k])`` at ``t = 0``. The
    integrator is the explicit Runge-Kutta method of order 8 of DOP853 (tableau ``A, B``, 12 stages)
    with ``steps`` equal steps per drive period ``T = 2 pi / omega``; ``table[s, i]`` is the drive's
    cosine at stage ``i`` of step ``s`` (the same in every period). ``samples[k, :, j]`` receives
    ``(phi, phi')`` at ``t_j = (n_transient + j) T``. With ``lyapunov`` a tangent vector is advanced by
    the same Runge-Kutta method applied to the variational equations (the exact linearisation of the
    numerical map) and renormalised every period; ``lyap[k]`` is ``sum log(growth) / (n_samples T)``
    over the sampled periods, in 1/s. Parallel over orbits with numba.
    """
    n = gammas.size
    ns = B.size
    w2 = omega0 * omega0
    period = 2.0 * math.pi / omega
    h = period / steps
    n_periods = n_transient + n_samples
    for k in _prange(n):
        g = gammas[k] * w2
        kx = np.empty(ns)
        kv = np.empty(ns)
        lx = np.empty(ns)
        lv = np.empty(ns)
        x = phi0[k]
        v = v0[k]
        dx = 0.7071067811865476
        dv = 0.7071067811865476
        total = 0.0
        for m in range(n_periods):
            if m >= n_transient:
                samples[k, 0, m - n_transient] = x
                samples[k, 1, m - n_transient] = v
            if not lyapunov and m == n_periods - 1:
                break
            for s in range(steps):
                for i in range(ns):
                    xi = x
                    vi = v
                    ex = dx
                    ev = dv
                    for j in range(i):
                        a = h * A[i, j]
                        xi += a * kx[j]
                        vi += a * kv[j]
                        if lyapunov:
                            ex += a * lx[j]
                            ev += a * lv[j]
                    kx[i] = vi
                    kv[i] = -2.0 * beta * vi - w2 * math.sin(xi) + g * table[s, i]
                    if lyapunov:
                        lx[i] = ev
                        lv[i] = -2.0 * beta * ev - w2 * math.cos(xi) * ex
                sx = 0.0
                sv = 0.0
                tx = 0.0
                tv = 0.0
                for i in range(ns):
                    sx += B[i] * kx[i]
                    sv += B[i] * kv[i]
                    if lyapunov:
                        tx += B[i] * lx[i]
                        tv += B[i] * lv[i]
                x += h * sx
                v += h * sv
                if lyapunov:
                    dx += h * tx
                    dv += h * tv
            if lyapunov:
                d = math.sqrt(dx * dx + dv * dv)
                if m >= n_transient:
                    total += math.log(d)
                dx /= d
                dv /= d
        lyap[k] = total / (n_samples * period) if lyapunov else np.nan


def _driven_ensemble_signature():
    f8, i8, b1 = _nbt.float64, _nbt.int64, _nbt.boolean
    return _nbt.void(f8[::1], f8[::1], f8[::1], f8, f8, f8, i8, i8, i8, b1, f8[:, ::1], f8[:, ::1], f8[::1],
                     f8[:, :, ::1], f8[::1])


_driven_ensemble_kernel = _lazy_kernel(_driven_ensemble_py, _driven_ensemble_signature, parallel=True)


def _driven_ensemble_numpy(phi0, v0, gammas, omega0, beta, omega, n_transient, n_samples, steps, lyapunov,
                           table, A, B, samples, lyap):
    """The same algorithm as :func:`_driven_ensemble_py`, vectorised over the orbits with numpy.

    The path without numba (e.g. in the browser): the same method and step, the stages of all
    orbits held in arrays of shape ``(12, n)`` (a stage's increments are one matrix product).
    """
    ns, n = B.size, gammas.size
    w2 = omega0 * omega0
    period = 2.0 * math.pi / omega
    h = period / steps
    hA, hB = h * A, h * B
    g = gammas * w2
    x = phi0.copy()
    v = v0.copy()
    dx = np.full(n, 0.7071067811865476)
    dv = dx.copy()
    total = np.zeros(n)
    n_periods = n_transient + n_samples
    kx, kv = np.empty((ns, n)), np.empty((ns, n))
    lx, lv = np.empty((ns, n)), np.empty((ns, n))
    for m in range(n_periods):
        if m >= n_transient:
            samples[:, 0, m - n_transient] = x
            samples[:, 1, m - n_transient] = v
        if not lyapunov and m == n_periods - 1:
            break
        for s in range(steps):
            for i in range(ns):
                a = hA[i, :i]
                xi = x + a @ kx[:i] if i else x
                vi = v + a @ kv[:i] if i else v
                kx[i] = vi
                kv[i] = -2.0 * beta * vi - w2 * np.sin(xi) + g * table[s, i]
                if lyapunov:
                    ex = dx + a @ lx[:i] if i else dx
                    ev = dv + a @ lv[:i] if i else dv
                    lx[i] = ev
                    lv[i] = -2.0 * beta * ev - w2 * np.cos(xi) * ex
            x = x + hB @ kx
            v = v + hB @ kv
            if lyapunov:
                dx = dx + hB @ lx
                dv = dv + hB @ lv
        if lyapunov:
            d = np.sqrt(dx * dx + dv * dv)
            if m >= n_transient:
                total += np.log(d)
            dx = dx / d
            dv = dv / d
    lyap[:] = total / (n_samples * period) if lyapunov else np.nan


def _driven_ensemble_scalar(phi0, v0, gammas, omega0, beta, omega, n_transient, n_samples, steps, lyapunov,
                           table, A, B, samples, lyap):
    """The loops of :func:`_driven_ensemble_py` in plain Python on floats, one orbit after another.

    The path without numba for a few orbits (a single attractor, the explorer): there numpy's
    per-call cost on arrays of one or two elements is most of the time, and these loops on Python
    floats are several times faster. The operations are those of the compiled kernel, in its order.
    """
    ns = B.size
    w2 = omega0 * omega0
    period = 2.0 * math.pi / omega
    h = period / steps
    n_periods = n_transient + n_samples
    rows = [[h * A[i, j] for j in range(i)] for i in range(ns)]
    b = [float(B[i]) for i in range(ns)]
    drive = table.tolist()
    two_beta = 2.0 * beta
    sin, cos = math.sin, math.cos
    for k in range(gammas.size):
        g = float(gammas[k]) * w2
        kx = [0.0] * ns
        kv = [0.0] * ns
        lx = [0.0] * ns
        lv = [0.0] * ns
        x = float(phi0[k])
        v = float(v0[k])
        dx = 0.7071067811865476
        dv = 0.7071067811865476
        total = 0.0
        xs = [0.0] * n_samples
        vs = [0.0] * n_samples
        for m in range(n_periods):
            if m >= n_transient:
                xs[m - n_transient] = x
                vs[m - n_transient] = v
            if not lyapunov and m == n_periods - 1:
                break
            for s in range(steps):
                cosines = drive[s]
                for i in range(ns):
                    xi = x
                    vi = v
                    ex = dx
                    ev = dv
                    row = rows[i]
                    if lyapunov:
                        for j in range(i):
                            a = row[j]
                            xi += a * kx[j]
                            vi += a * kv[j]
                            ex += a * lx[j]
                            ev += a * lv[j]
                    else:
                        for j in range(i):
                            a = row[j]
                            xi += a * kx[j]
                            vi += a * kv[j]
                    kx[i] = vi
                    kv[i] = -two_beta * vi - w2 * sin(xi) + g * cosines[i]
                    if lyapunov:
                        lx[i] = ev
                        lv[i] = -two_beta * ev - w2 * cos(xi) * ex
                sx = 0.0
                sv = 0.0
                tx = 0.0
                tv = 0.0
                for i in range(ns):
                    sx += b[i] * kx[i]
                    sv += b[i] * kv[i]
                    if lyapunov:
                        tx += b[i] * lx[i]
                        tv += b[i] * lv[i]
                x += h * sx
                v += h * sv
                if lyapunov:
                    dx += h * tx
                    dv += h * tv
            if lyapunov:
                d = math.sqrt(dx * dx + dv * dv)
                if m >= n_transient:
                    total += math.log(d)
                dx /= d
                dv /= d
        samples[k, 0, :] = xs
        samples[k, 1, :] = vs
        lyap[k] = total / (n_samples * period) if lyapunov else np.nan


#: Without numba, ensembles of at most this many orbits run in :func:`_driven_ensemble_scalar`
#: (measured natively: one orbit 4 to 8 times faster than on the numpy path, whose cost hardly
#: depends on the number of orbits; four about 1.1 to 1.4 times; six slower).
SCALAR_ENSEMBLE_MAX = 4


def driven_pendulum_ensemble(phi0, v0, gammas, omega0, beta, omega, n_transient, n_samples, steps,
                             lyapunov=False, compiled=True):
    """Run the driven-pendulum ensemble (compiled kernel if ``compiled`` and numba is on, else numpy).

    Returns ``(samples, lyap)``: ``samples`` of shape ``(n, 2, n_samples)``, ``lyap`` of shape ``(n,)``
    (NaN unless ``lyapunov``). Arguments as in :func:`_driven_ensemble_py`; no validation here.
    """
    gammas = np.ascontiguousarray(gammas, dtype=float)
    phi0 = np.ascontiguousarray(phi0, dtype=float)
    v0 = np.ascontiguousarray(v0, dtype=float)
    samples = np.empty((gammas.size, 2, int(n_samples)))
    lyap = np.empty(gammas.size)
    if compiled and numba_enabled():
        run = _driven_ensemble_kernel()
    else:
        run = _driven_ensemble_scalar if gammas.size <= SCALAR_ENSEMBLE_MAX else _driven_ensemble_numpy
    if gammas.size:
        run(phi0, v0, gammas, float(omega0), float(beta), float(omega), int(n_transient), int(n_samples),
            int(steps), bool(lyapunov), _drive_table(float(omega), int(steps)), _RK8_A, _RK8_B, samples, lyap)
    return samples, lyap


# ===================================================================== Foucault pendulum ==
def _foucault_rhs_py(t, y, out, p):
    """``x'' = -w0^2 x + 2 Omega_z y'``, ``y'' = -w0^2 y - 2 Omega_z x'``; ``p = (w0^2, Omega_z)``."""
    out[0] = y[2]
    out[1] = y[3]
    out[2] = -p[0] * y[0] + 2.0 * p[1] * y[3]
    out[3] = -p[0] * y[1] - 2.0 * p[1] * y[2]


_foucault_rhs_kernel = _lazy_kernel(_foucault_rhs_py, lambda: RHS_SIGNATURE)


def foucault_rhs():
    """The Foucault pendulum's ``f(t, y, out, p)``, compiled (numba) or plain Python."""
    return _foucault_rhs_kernel()
