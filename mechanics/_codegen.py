"""Generated code, shared by the symbolic engines (:mod:`mechanics.lagrangian`, :mod:`mechanics.hamiltonian`).

The engines turn sympy expressions into the Python source of one function
``f(t, y, out, p) -> None`` (``out`` receives ``dy/dt``; ``p`` is the vector of parameter
values, so the source, and the machine code compiled from it, depend only on the
*structure* of the equations, never on the parameter values). This module owns everything
that happens to such a source afterwards, once for both engines:

* :func:`generated_code` -- the one :class:`GeneratedCode` per source in the process (keyed by
  the hash of the source), so every ``to_numeric(values)`` of a system, and every system built
  from the same expressions, shares one compiled function;
* :meth:`GeneratedCode.plain` -- the source run as plain Python (lists of floats), the path of
  the first calls and of Pyodide;
* :meth:`GeneratedCode.compile_now` -- compiled with numba in this process (``cache=True``,
  from a file named by the hash, so the next process loads the machine code from disk);
* :meth:`GeneratedCode.start_build` / :meth:`GeneratedCode.ready_function` -- the background
  build: a separate *process* (``python -m mechanics._build_worker``) compiles the source and
  the DOP853 kernel into the shared on-disk cache and marks it complete; this process then loads
  the machine code in a daemon thread that yields the GIL while a simulation runs (see
  :func:`mechanics._compiled.run_yielding`). A call never waits: it runs compiled only if the
  compiled code is loaded, else on the plain path.

Why a process and not a thread: a numba compile holds the GIL most of the time. Measured on the
3-link pendulum (2 cores), a compile in a background thread made the main thread's plain-path
call 3x slower; loading finished machine code from the cache is 100 times shorter.

Fallbacks: no numba (``MECHANICS_DISABLE_NUMBA=1``, Pyodide): only the plain path, no thread, no
process. No writable cache directory: the source is compiled in memory by a yielding thread.
``MECHANICS_BACKGROUND_COMPILE=0``: no background build; the first call compiles.

Also here: the source-writing helpers :func:`cse_lines`, :func:`function_source`,
:func:`solve_lines` and :func:`plain_function`.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import subprocess
import sys
import threading
import time
from typing import Callable, Sequence

import numpy as np

from . import _compiled

__all__ = ["GeneratedCode", "generated_code", "compile_rhs", "cse_lines", "function_source", "solve_lines",
           "plain_function", "generated_dir"]

#: Bump when the generated code or its compile options change (old cache files are then unused).
_CODEGEN_VERSION = "4"
_HEADER = "import math\nimport numpy as np\nfrom mechanics._compiled import _solve_small\n\n\n"


# ============================================================================ writing source ==
def cse_lines(exprs_by_target: dict, prefix: str = "_x") -> list:
    """Source lines ``target = expr`` for sympy expressions, after common-subexpression elimination.

    Printed with sympy's ``PythonCodePrinter`` (``math.sin`` ...), so the lines run in plain
    Python and compile with numba. ``prefix`` names the subexpressions (keep it unique per block).

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> cse_lines({"out[0]": sp.sin(x) ** 2 + sp.sin(x)})
    ['_x0 = math.sin(x)', 'out[0] = _x0**2 + _x0']
    """
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter

    printer = PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"})
    targets = list(exprs_by_target)
    exprs = [sp.sympify(exprs_by_target[k]) for k in targets]
    subexprs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), optimizations=None)
    lines = [f"{sym} = {printer.doprint(e)}" for sym, e in subexprs]
    for tgt, e in zip(targets, reduced):
        lines.append(f"{tgt} = {printer.doprint(sp.Float(e) if e.is_Number else e)}")
    return lines


def function_source(name: str, args_code: str, body: Sequence[str]) -> str:
    """``def name(args_code):`` followed by the indented ``body`` lines and ``return None``.

    Examples
    --------
    >>> print(function_source("f", "t, y, out, p", ["out[0] = y[1]"]), end="")
    def f(t, y, out, p):
        out[0] = y[1]
        return None
    """
    return "\n".join([f"def {name}({args_code}):"] + ["    " + s for s in body] + ["    return None"]) + "\n"


def solve_lines(n: int, mat: str = "M", vec: str = "F", sol: str = "a") -> list:
    """Source lines solving ``mat @ sol = vec`` for plain names ``M_i_j``, ``F_i`` -> ``a_i``.

    n = 1, 2: explicit formulas (Cramer); n >= 3: Gaussian elimination with partial pivoting
    on small arrays. A singular matrix gives non-finite values (the integrators then stop).

    Examples
    --------
    >>> solve_lines(1)
    ['a_0 = F_0 / M_0_0']
    """
    if n == 1:
        return [f"{sol}_0 = {vec}_0 / {mat}_0_0"]
    if n == 2:
        return [f"_det = {mat}_0_0 * {mat}_1_1 - {mat}_0_1 * {mat}_1_0",
                f"{sol}_0 = ({vec}_0 * {mat}_1_1 - {mat}_0_1 * {vec}_1) / _det",
                f"{sol}_1 = ({mat}_0_0 * {vec}_1 - {vec}_0 * {mat}_1_0) / _det"]
    lines = [f"_A = np.empty(({n}, {n}))", f"_b = np.empty({n})"]
    for i in range(n):
        lines.append(f"_b[{i}] = {vec}_{i}")
        for j in range(n):
            lines.append(f"_A[{i}, {j}] = {mat}_{i}_{j}")
    lines.append("_solve_small(_A, _b)")
    for i in range(n):
        lines.append(f"{sol}_{i} = _b[{i}]")
    return lines


def _solve_small_checked(A, b):
    """Plain-Python :func:`mechanics._compiled._solve_small` that raises ``ZeroDivisionError`` at a zero pivot.

    Used by generated code on the plain path (Python floats raise where numpy scalars would
    give ``inf``), so that a singular mass matrix is reported instead of integrated.
    """
    n = len(b)
    for k in range(n):
        p = k
        big = abs(A[k][k])
        for i in range(k + 1, n):
            if abs(A[i][k]) > big:
                big = abs(A[i][k])
                p = i
        if big == 0.0:
            raise ZeroDivisionError("singular matrix")
        if p != k:
            A[k], A[p] = A[p], A[k]
            b[k], b[p] = b[p], b[k]
        piv = A[k][k]
        for i in range(k + 1, n):
            m = A[i][k] / piv
            for j in range(k, n):
                A[i][j] -= m * A[k][j]
            b[i] -= m * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= A[k][j] * b[j]
        b[k] = s / A[k][k]


def plain_function(name: str, source: str):
    """Execute generated ``source`` as plain Python and return the function ``name``.

    For the plain path (the first calls of a new system, or no numba): the arrays of the
    source are replaced by lists of Python floats, which are faster than numpy scalars in
    scalar code, and a singular linear solve raises ``ZeroDivisionError``.

    Examples
    --------
    >>> f = plain_function("f", function_source("f", "t, y, out, p", ["out[0] = p[0] * y[0]"]))
    >>> out = [0.0]
    >>> f(0.0, [2.0], out, [3.0])
    >>> out
    [6.0]
    """
    source = source.replace("np.empty((", "_empty2((").replace("np.empty(", "_empty1(")
    source = re.sub(r"_A\[(\d+), (\d+)\]", r"_A[\1][\2]", source)
    namespace = {"math": math, "np": np, "_solve_small": _solve_small_checked,
                 "_empty1": lambda n: [0.0] * n,
                 "_empty2": lambda shape: [[0.0] * shape[1] for _ in range(shape[0])]}
    exec(compile(source, f"<mechanics generated {name} (plain)>", "exec"), namespace)
    return namespace[name]


# ================================================================================ the cache ==
def generated_dir():
    """Directory for generated source files (so numba can cache their machine code), or ``None``.

    ``$MECHANICS_CACHE_DIR``, else ``$NUMBA_CACHE_DIR/mechanics_generated``, else
    ``~/.cache/mechanics/generated``; ``None`` if it cannot be created or written.

    Examples
    --------
    >>> d = generated_dir()
    >>> d is None or os.path.isdir(d)
    True
    """
    base = os.environ.get("MECHANICS_CACHE_DIR")
    if not base:
        numba_dir = os.environ.get("NUMBA_CACHE_DIR")
        base = (os.path.join(numba_dir, "mechanics_generated") if numba_dir
                else os.path.join(os.path.expanduser("~"), ".cache", "mechanics", "generated"))
    try:
        os.makedirs(base, exist_ok=True)
    except OSError:
        return None
    return base if os.access(base, os.W_OK) else None


_STAMP = None


def _stamp() -> str:
    """What the machine code depends on besides the source: Python, numba and the kernels' file."""
    global _STAMP
    if _STAMP is None:
        try:
            from importlib.metadata import version
            nb_version = version("numba")
        except Exception:  # pragma: no cover - numba missing: only the plain path runs
            nb_version = "none"
        try:
            st = os.stat(_compiled.__file__)
            kernels = f"{st.st_size}:{int(st.st_mtime)}"
        except OSError:  # pragma: no cover
            kernels = "?"
        _STAMP = f"{_CODEGEN_VERSION}|{sys.version}|{nb_version}|{kernels}"
    return _STAMP


def _import_file(path: str, modname: str):
    """Import the generated module at ``path`` under ``modname`` (numba's cache re-imports it by name)."""
    import importlib.util

    module = sys.modules.get(modname)
    if module is None:
        spec = importlib.util.spec_from_file_location(modname, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[modname] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            sys.modules.pop(modname, None)
            raise
    return module


def _njit_cached(func):
    """``func`` compiled with the right-hand-side signature, ``cache=True`` (or loaded from the cache)."""
    nb = _compiled._numba()
    if isinstance(func, nb.core.registry.CPUDispatcher):
        return func
    return nb.njit(_compiled.rhs_signature(), cache=True, error_model="numpy")(func)


#: Kernels a background build compiles with a right-hand side (and the main process then loads).
_BUILD_KERNELS = ("dop853",)


def _kernels_ready() -> bool:
    return all(_compiled.kernel(k).ready() for k in _BUILD_KERNELS)


def _load_kernels():
    for k in _BUILD_KERNELS:
        _compiled.kernel(k)()


def _processes_allowed() -> bool:
    return sys.platform != "emscripten" and os.environ.get("MECHANICS_BUILD_PROCESS", "1").strip().lower() \
        not in ("0", "false", "no")


# ===================================================================== one generated function ==
class GeneratedCode:
    """One generated function ``f(t, y, out, p)``: its source, plain-Python form and compiled form.

    Get instances from :func:`generated_code` (one per source in the process, shared by every
    system and parameter set that generates it). The states are ``"new"`` (nothing compiled),
    ``"building"`` (a background build runs), ``"ready"`` (compiled code loaded) and ``"failed"``
    (the source does not compile: only the plain path runs).

    Parameters
    ----------
    name : str
        Name of the function in ``source``.
    key : str
        Deterministic description of the source (usually the source itself); its hash names
        the cache file.
    make_source : callable
        ``make_source() -> str``, the source of the function (called at most once).

    Examples
    --------
    >>> code = generated_code("_f", "doubling", lambda: function_source("_f", "t, y, out, p",
    ...                                                                  ["out[0] = 2.0 * y[0]"]))
    >>> out = [0.0]
    >>> code.plain()(0.0, [1.5], out, [])
    >>> out
    [3.0]
    >>> code is generated_code("_f", "doubling", lambda: "")
    True
    """

    def __init__(self, name: str, key: str, make_source: Callable[[], str]):
        self.name = name
        self.key = key
        self.digest = hashlib.sha1(f"{_stamp()}\n{name}\n{key}".encode()).hexdigest()[:20]
        self._make_source = make_source
        self._source = None
        self._plain = None
        self._compiled = None
        self.state = "new"
        self.build_time = None
        self.error = None
        self._lock = threading.RLock()
        self._proc = None
        self._thread = None
        self._done = threading.Event()

    # -- source --------------------------------------------------------------------------------
    @property
    def source(self) -> str:
        """The generated source (without the module header)."""
        if self._source is None:
            self._source = self._make_source()
        return self._source

    @property
    def modname(self) -> str:
        return f"mechanics_generated_{self.digest}"

    def _path(self, folder=None):
        folder = folder or generated_dir()
        return None if folder is None else os.path.join(folder, f"gen_{self.digest}.py")

    def _write(self):
        """Write the module file (atomically) and return its path, or ``None`` (no writable cache)."""
        path = self._path()
        if path is None:
            return None
        try:
            if not os.path.exists(path):
                tmp = f"{path}.{os.getpid()}.{threading.get_ident()}.tmp"
                with open(tmp, "w") as fh:
                    fh.write(_HEADER + self.source)
                os.replace(tmp, path)
            return path
        except OSError:
            return None

    def _marker(self):
        path = self._path()
        return None if path is None else path[:-3] + ".complete"

    def cached_complete(self) -> bool:
        """True if the on-disk cache holds this function's machine code and the kernels' (a finished build)."""
        marker = self._marker()
        return marker is not None and os.path.exists(marker)

    def _mark_complete(self):
        marker = self._marker()
        if marker is not None and _kernels_ready():
            try:
                with open(marker, "w") as fh:
                    fh.write(_stamp() + "\n")
            except OSError:  # pragma: no cover
                pass

    # -- plain path ------------------------------------------------------------------------------
    def plain(self):
        """The function as plain Python (lists of floats; see :func:`plain_function`)."""
        if self._plain is None:
            self._plain = plain_function(self.name, self.source)
        return self._plain

    # -- compiled path ---------------------------------------------------------------------------
    def _compile_in_process(self):
        """Compile (or load from the disk cache) in this thread; sets ``state``. Returns the function or None."""
        t0 = time.perf_counter()
        try:
            path = self._write()
            if path is not None:
                try:
                    module = _import_file(path, self.modname)
                    obj = _njit_cached(getattr(module, self.name))
                    setattr(module, self.name, obj)  # generated code that imports it gets the compiled one
                except Exception:  # broken cache file: compile in memory
                    obj = None
            else:
                obj = None
            if obj is None:
                namespace = {"math": math, "np": np, "_solve_small": _compiled._numba_helpers()["_solve_small"]}
                exec(compile(self.source, f"<mechanics generated {self.name}>", "exec"), namespace)
                obj = _compiled._numba().njit(_compiled.rhs_signature(), error_model="numpy")(namespace[self.name])
        except Exception as exc:  # unsupported expression: only the plain path
            self.error = exc
            self.state = "failed"
            self._done.set()
            return None
        self._compiled = obj
        self.build_time = time.perf_counter() - t0
        self.state = "ready"
        self._done.set()
        return obj

    def compile_now(self):
        """The compiled function, compiling it (or loading it from the disk cache) now if needed.

        Waits for a background build that is running. Returns ``None`` if numba is off or the
        source does not compile.
        """
        if not _compiled.numba_enabled():
            return None
        if self.state == "building":
            self.wait()
        with self._lock:
            if self.state in ("new", "building"):
                if self._compile_in_process() is not None:
                    self._mark_complete()
            return self._compiled

    def ready_function(self, load_cached: bool = True):
        """The compiled function if it can run now, else ``None``; never compiles.

        "Can run now": loaded in this process, with the DOP853 kernel. With ``load_cached``, a
        function whose build finished earlier (in another process, found complete in the disk
        cache) is loaded here, now: a few milliseconds, plus importing numba once per process.
        """
        if not _compiled.numba_enabled() or self.state == "failed":
            return None
        if self.state == "ready":
            return self._compiled if _kernels_ready() else None
        if self.state == "new" and load_cached and self.cached_complete():
            with self._lock:
                if self.state == "new":
                    self._compile_in_process()
                    if self.state == "ready":
                        _load_kernels()
            return self._compiled if self.state == "ready" and _kernels_ready() else None
        return None

    def start_build(self) -> bool:
        """Build in the background (no-op unless ``state`` is ``"new"``); True if a build started.

        A separate process compiles the function and the DOP853 kernel into the disk cache (see
        :mod:`mechanics._build_worker`); a daemon thread of this process waits for it and
        then loads the machine code, yielding the GIL while a simulation runs. Without a writable
        cache directory (or with ``MECHANICS_BUILD_PROCESS=0``) that thread compiles in memory.
        Never started without numba, under Pyodide, or with ``MECHANICS_BACKGROUND_COMPILE=0``.
        """
        if self.state != "new" or not _compiled.background_compile_enabled():
            return False   # (checked without the lock: a build that is loading holds it)
        with self._lock:
            if self.state != "new":
                return False
            self.state = "building"
            path = self._write() if _processes_allowed() else None
            if path is not None:
                try:
                    self._proc = _spawn_worker(path, self.modname, self.name)
                except OSError:  # no processes on this platform
                    self._proc = None
            target = self._await_worker if self._proc is not None else self._build_in_thread
            try:
                self._thread = _compiled.run_yielding(target, name=f"mechanics-build-{self.digest[:8]}")
            except RuntimeError:  # pragma: no cover - no threads
                self.state = "new"
                return False
            return True

    def _await_worker(self):
        _compiled._numba()                      # import numba meanwhile (yielding the GIL)
        _compiled._numba_helpers()
        rc = self._proc.wait()
        # no lock held from here on: a call that starts meanwhile must not wait for the loading
        if rc == 0:
            _load_kernels()                     # the kernel first: "ready" means it can run
            self._compile_in_process()          # loads the machine code the worker cached
            if self.state == "ready":
                self._mark_complete()
        else:
            self.error = RuntimeError(f"background build exited with status {rc}")
            self._compile_fallback_or_fail()

    def _compile_fallback_or_fail(self):
        """The worker failed (e.g. no usable interpreter): compile here, yielding the GIL."""
        self._build_in_thread()

    def _build_in_thread(self):
        try:
            _load_kernels()
        except Exception:  # pragma: no cover - the kernel does not build: the plain path stays
            pass
        self._compile_in_process()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a background build (if any); return True if the compiled code is ready."""
        th = self._thread
        if th is not None:
            th.join(timeout)
        return self.state == "ready"

    def __repr__(self) -> str:
        return f"GeneratedCode({self.name!r}, digest={self.digest!r}, state={self.state!r})"


def _spawn_worker(path: str, modname: str, name: str):
    """Start ``python -m mechanics._build_worker`` compiling ``name`` of the file ``path`` into the cache."""
    pkg_parent = os.path.dirname(os.path.dirname(os.path.abspath(_compiled.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = pkg_parent + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["MECHANICS_BACKGROUND_COMPILE"] = "0"
    marker = path[:-3] + ".complete"
    cmd = [sys.executable, "-m", "mechanics._build_worker", path, modname, name, ",".join(_BUILD_KERNELS),
           marker, _stamp()]
    proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, close_fds=True)
    _WORKERS.append(proc)
    return proc


_WORKERS: list = []  # build processes started by this process (they finish on their own)
_CODES: dict = {}
_CODES_LOCK = threading.Lock()


def generated_code(name: str, key: str, make_source: Callable[[], str]) -> GeneratedCode:
    """The process's one :class:`GeneratedCode` for the function ``name`` described by ``key``.

    Every caller that generates the same source (``key``) gets the same object, so compiled
    code is shared by all parameter sets and all systems with the same equations.

    Examples
    --------
    >>> a = generated_code("_g", "same key", lambda: function_source("_g", "t, y, out, p", ["out[0] = 1.0"]))
    >>> a is generated_code("_g", "same key", lambda: "")
    True
    """
    digest_key = (name, key)
    with _CODES_LOCK:
        code = _CODES.get(digest_key)
        if code is None:
            code = _CODES[digest_key] = GeneratedCode(name, key, make_source)
    return code


def compile_rhs(name: str, key: str, make_source: Callable[[], str]):
    """Compile generated source of a function ``name(t, y, out, p)`` now (numba), or run it as Python.

    With numba on, the source is written to a file named by the hash of ``key`` (in
    :func:`generated_dir`) and compiled with ``cache=True``, so a system met before (same
    equations) loads its machine code from disk. Without numba the same source runs as Python
    (numpy arrays). The compiled function is shared by every caller with the same ``key``.

    Examples
    --------
    >>> f = compile_rhs("_h", "negate", lambda: function_source("_h", "t, y, out, p", ["out[0] = -y[0]"]))
    >>> out = np.zeros(1)
    >>> f(0.0, np.array([2.0]), out, np.zeros(0))
    >>> float(out[0])
    -2.0
    """
    code = generated_code(name, key, make_source)
    if _compiled.numba_enabled():
        f = code.compile_now()
        if f is not None:
            return f
        raise RuntimeError(f"generated function {name} does not compile: {code.error}")
    namespace = {"math": math, "np": np, "_solve_small": _compiled._solve_small}
    exec(compile(code.source, f"<mechanics generated {name}>", "exec"), namespace)
    return namespace[name]


class StructureCache:
    """Bounded cache ``structural key -> numeric code`` shared by the engines (most recent kept).

    ``lagrangian`` and ``hamiltonian`` key their per-system code objects by the ``srepr`` of
    the expressions they are built from, so two systems built from the same expressions share
    one code object (no second derivation or common-subexpression elimination) and, through
    :func:`generated_code`, one compiled function.

    Parameters
    ----------
    maxsize : int
        Number of structures kept (the oldest is dropped first).

    Examples
    --------
    >>> cache = StructureCache(2)
    >>> cache.get("a", lambda: [1]) is cache.get("a", lambda: [2])
    True
    >>> len(cache)
    1
    """

    def __init__(self, maxsize: int = 64):
        self.maxsize = int(maxsize)
        self._items: dict = {}
        self._lock = threading.Lock()

    def get(self, key, factory: Callable):
        """The object stored under ``key``, made by ``factory()`` the first time."""
        with self._lock:
            obj = self._items.pop(key, None)
        if obj is None:
            obj = factory()
        with self._lock:
            self._items[key] = obj
            while len(self._items) > self.maxsize:
                self._items.pop(next(iter(self._items)))
        return obj

    def __len__(self) -> int:
        return len(self._items)

    def clear(self):
        """Forget every structure (tests)."""
        with self._lock:
            self._items.clear()
