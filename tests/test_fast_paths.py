"""The compiled fast paths agree with the reference paths (never timings: see benchmarks/)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from mechanics import LagrangianSystem, simulate
from mechanics import _compiled
from mechanics.integrate import IntegrationError

needs_numba = pytest.mark.skipif(not _compiled.numba_enabled(), reason="numba not available")


def _double_pendulum(m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81):
    t = sp.Symbol("t")
    a, b = sp.Function("a")(t), sp.Function("b")(t)
    x1, y1 = l1 * sp.sin(a), -l1 * sp.cos(a)
    x2, y2 = x1 + l2 * sp.sin(b), y1 - l2 * sp.cos(b)
    T = (m1 * (x1.diff(t) ** 2 + y1.diff(t) ** 2) + m2 * (x2.diff(t) ** 2 + y2.diff(t) ** 2)) / 2
    V = m1 * g * y1 + m2 * g * y2
    return LagrangianSystem(T - V, [a, b], t).to_numeric()


def _chain3():
    """Three masses on springs (n = 3 uses the Gaussian-elimination solve), with a nonlinear spring."""
    t = sp.Symbol("t")
    x = [sp.Function(f"x{i}")(t) for i in range(3)]
    m = (1.0, 2.0, 0.5)
    T = sum(mi * xi.diff(t) ** 2 for mi, xi in zip(m, x)) / 2 + x[0].diff(t) * x[1].diff(t) / 4
    V = (x[0] ** 2 + (x[1] - x[0]) ** 2 + 2 * (x[2] - x[1]) ** 2) / 2 + x[0] ** 4 / 4
    return LagrangianSystem(T - V, x, t).to_numeric()


DP = _double_pendulum()
REGULAR = np.array([0.3, -0.2, 0.1, 0.0])
CHAOTIC = np.array([3 * np.pi / 4, np.pi / 2, 4.4, 0.0])


def test_rhs_is_callable_and_equal_to_reference():
    y = np.array([0.4, -1.1, 0.7, 2.0])
    out = np.empty(4)
    f = DP.rhs.compiled if _compiled.numba_enabled() else _compiled.python_rhs(DP.rhs)
    f(0.0, y, out, DP.rhs.params)
    np.testing.assert_allclose(out, DP.rhs(0.0, y), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(DP.rhs(0.0, y)[2:], DP.accelerations(0.0, y), rtol=0, atol=0)


@needs_numba
@pytest.mark.parametrize("t_span", [(0.0, 10.0), (5.0, -3.0)])
def test_fast_dop853_reproduces_solve_ivp(t_span):
    fast = DP.simulate(REGULAR, t_span, rtol=1e-9, atol=1e-9)
    ref = solve_ivp(DP.rhs.reference, t_span, REGULAR, method="DOP853", rtol=1e-9, atol=1e-9)
    assert fast.info["compiled"]
    # the same steps (up to round-off in the error estimate, a small difference of large
    # numbers, which moves the step sizes by ~1e-8 relative) and the same final state
    assert fast.t.shape == ref.t.shape and fast.nfev == ref.nfev
    np.testing.assert_allclose(fast.t, ref.t, rtol=0, atol=1e-6)
    assert fast.t[-1] == ref.t[-1] == t_span[1]
    np.testing.assert_allclose(fast.y[:, -1], ref.y[:, -1], rtol=0, atol=1e-11)


@needs_numba
def test_fast_dense_output_matches_t_eval():
    te = np.linspace(0.0, 20.0, 401)
    fast = DP.simulate(REGULAR, (0.0, 20.0), t_eval=te, rtol=1e-9, atol=1e-9)
    ref = solve_ivp(DP.rhs.reference, (0.0, 20.0), REGULAR, method="DOP853", t_eval=te, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(fast.t, te)
    np.testing.assert_allclose(fast.y, ref.y, rtol=0, atol=1e-11)
    # and the same answer as a tight reference on this regular orbit
    tight = solve_ivp(DP.rhs.reference, (0.0, 20.0), REGULAR, method="DOP853", t_eval=te, rtol=1e-13,
                      atol=1e-13)
    np.testing.assert_allclose(fast.y, tight.y, rtol=0, atol=1e-6)


def test_energy_drift_chaotic_orbit():
    traj = DP.simulate(CHAOTIC, (0.0, 20.0), rtol=1e-9, atol=1e-9)
    E = DP.energy(traj.y)
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-7


def test_disable_numba_gives_reference_path(monkeypatch):
    te = np.linspace(0.0, 5.0, 51)
    fast = DP.simulate(REGULAR, (0.0, 5.0), t_eval=te)
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    assert not _compiled.numba_enabled()
    ref = DP.simulate(REGULAR, (0.0, 5.0), t_eval=te)
    assert ref.info["compiled"] is False
    np.testing.assert_allclose(fast.y, ref.y, rtol=0, atol=1e-12)


def test_three_coordinates_and_one_coordinate():
    chain = _chain3()
    y0 = np.array([0.5, -0.2, 0.1, 0.0, 0.3, -0.1])
    te = np.linspace(0, 10, 21)
    fast = chain.simulate(y0, (0.0, 10.0), t_eval=te)
    ref = solve_ivp(chain.rhs.reference, (0, 10), y0, method="DOP853", t_eval=te, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(fast.y, ref.y, rtol=0, atol=1e-10)
    t = sp.Symbol("t")
    x = sp.Function("x")(t)
    spring = LagrangianSystem(x.diff(t) ** 2 / 2 - 4 * x ** 2 / 2, [x], t).to_numeric()
    traj = spring.simulate([1.0, 0.0], (0.0, 3.0), t_eval=[3.0])
    assert abs(traj.y[0, -1] - np.cos(6.0)) < 1e-9


def test_plain_rhs_uses_solve_ivp_and_terminal_event():
    traj = simulate(lambda t, y: np.array([y[1], -y[0]]), [1.0, 0.0], (0.0, 1.0))
    assert traj.info["compiled"] is False

    def hit(t, y):
        return y[0]
    hit.terminal = True
    traj = DP.simulate(np.array([0.5, 0.0, 0.0, 0.0]), (0.0, 5.0), events=hit)
    assert traj.info["compiled"] is _compiled.numba_enabled() and traj.info["t_events"][0].size == 1
    assert traj.t[-1] == pytest.approx(traj.info["t_events"][0][0])  # stopped at the event


def test_singularity_raises_like_reference():
    t = sp.Symbol("t")
    th, ph = sp.Function("theta")(t), sp.Function("phi")(t)
    L = (th.diff(t) ** 2 + sp.sin(th) ** 2 * ph.diff(t) ** 2) / 2 + sp.cos(th)
    chart = LagrangianSystem(L, [th, ph], t).to_numeric()
    with pytest.raises((ValueError, IntegrationError)):
        chart.simulate([0.0, 0.0, 1.0, 0.0], (0.0, 1.0))


def test_max_step_and_bad_options():
    traj = DP.simulate(REGULAR, (0.0, 2.0), max_step=0.05)
    assert np.max(np.diff(traj.t)) <= 0.05 + 1e-15
    with pytest.raises(ValueError, match="max_step"):
        DP.simulate(REGULAR, (0.0, 2.0), max_step=0.0)
    with pytest.raises(ValueError, match="step"):
        DP.simulate(REGULAR, (0.0, 2.0), step=0.1)
    with pytest.raises(ValueError, match="step"):
        DP.simulate(REGULAR, (0.0, 2.0), method="gauss-legendre", step=-1.0)


# ------------------------------------------------------------------ Gauss-Legendre (symplectic)
@needs_numba
def test_gauss_legendre_bounded_energy_error_1e5_steps():
    for y0, bound in ((REGULAR, 1e-10), (CHAOTIC, 5e-5)):
        traj = DP.simulate(y0, (0.0, 1000.0), method="gauss-legendre", step=0.01)
        assert traj.info["canonical"] and len(traj) == 100_001
        err = np.abs(DP.energy(traj.y) - DP.energy(y0))
        quarters = err.reshape(-1)[1:].reshape(4, -1).max(axis=1)
        assert quarters.max() < bound
        # no secular drift: the last quarter is no worse than the first (up to fluctuations)
        assert quarters[-1] < 1.5 * quarters[0]


def test_gauss_legendre_order_six():
    te = np.linspace(0.0, 2.0, 11)
    ref = solve_ivp(DP.rhs.reference, (0, 2), REGULAR, method="DOP853", t_eval=te, rtol=1e-13, atol=1e-14).y
    errs = []
    for h in (0.05, 0.025):
        traj = DP.simulate(REGULAR, (0.0, 2.0), method="gauss-legendre", step=h)
        errs.append(np.abs(traj.y[:, np.searchsorted(traj.t, te - 1e-12)] - ref).max())
    assert 45 < errs[0] / errs[1] < 90  # 2^6 = 64


def test_gauss_legendre_python_fallback_same_answer(monkeypatch):
    a = DP.simulate(CHAOTIC, (0.0, 2.0), method="gauss-legendre", step=0.01, t_eval=[0.5, 1.0, 2.0])
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    rhs = _double_pendulum().rhs  # fresh system: its canonical form is built in plain Python
    b = simulate(rhs, CHAOTIC, (0.0, 2.0), method="gauss-legendre", step=0.01, t_eval=[0.5, 1.0, 2.0])
    assert b.info["compiled"] is False and b.info["canonical"]
    np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-11)
    # a plain callable (no canonical form) is integrated in (q, q') by the same kernel
    c = simulate(lambda t, y: np.array([y[1], -np.sin(y[0])]), [1.0, 0.0], (0.0, 10.0),
                 method="gauss-legendre", step=0.05)
    E = c.y[1] ** 2 / 2 - np.cos(c.y[0])
    assert np.abs(E - E[0]).max() < 1e-8


# ------------------------------------------------------------------------------ flip-time map
def test_flip_time_map_compiled_matches_numpy_reference(monkeypatch):
    from mechanics.chaos import flip_time_map

    th = np.linspace(-np.pi, np.pi, 41)
    T1, T2 = np.meshgrid(th, th)
    fast = flip_time_map(T1, T2, 5.0)
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    ref = flip_time_map(T1, T2, 5.0)
    assert fast.shape == ref.shape == T1.shape
    assert np.mean(np.isfinite(fast) == np.isfinite(ref)) >= 0.995
    both = np.isfinite(fast) & np.isfinite(ref)
    assert both.sum() > 100
    assert np.median(np.abs(fast[both] - ref[both])) < 1e-9
    assert np.all(fast[np.abs(T1) + np.abs(T2) < 1.0] == np.inf)


# ----------------------------------------------------------------------- events, stacked pairs
@needs_numba
@pytest.mark.parametrize("terminal", [False, True, 3])
@pytest.mark.parametrize("with_t_eval", [False, True])
def test_compiled_events_match_solve_ivp(terminal, with_t_eval):
    def crossing(t, y):
        return np.sin(y[0])
    crossing.direction = 1

    def level(t, y):
        return y[1] - 0.2
    level.terminal = terminal
    y0 = np.array([1.0, 0.5, 0.0, 0.0])
    te = np.linspace(0.0, 30.0, 61) if with_t_eval else None
    fast = simulate(DP.rhs, y0, (0.0, 30.0), events=[crossing, level], t_eval=te)
    ref = solve_ivp(DP.rhs.reference, (0.0, 30.0), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    events=[crossing, level], t_eval=te)
    assert fast.info["compiled"]
    for a, b in zip(fast.info["t_events"], ref.t_events):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    for a, b in zip(fast.info["y_events"], ref.y_events):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    assert fast.t.shape == ref.t.shape
    assert abs(fast.t[-1] - ref.t[-1]) < 1e-9
    np.testing.assert_allclose(fast.y[:, -1], ref.y[:, -1], rtol=0, atol=1e-9)


def test_stacked_rhs_compiled_and_reference_agree():
    from mechanics.integrate import stacked_rhs

    pair = stacked_rhs(DP.rhs, 2, 4)
    Y = np.concatenate([CHAOTIC, CHAOTIC + 1e-8])
    np.testing.assert_allclose(pair(0.0, Y), np.concatenate([DP.rhs(0.0, CHAOTIC), DP.rhs(0.0, CHAOTIC + 1e-8)]),
                               rtol=0, atol=0)
    fast = simulate(pair, Y, (0.0, 5.0), t_eval=[5.0])
    ref = simulate(pair.reference, Y, (0.0, 5.0), t_eval=[5.0])
    assert fast.info["compiled"] is _compiled.numba_enabled() and ref.info["compiled"] is False
    np.testing.assert_allclose(fast.y, ref.y, rtol=0, atol=1e-9)
    plain = stacked_rhs(lambda t, y: -y, 3, 1)  # no compiled base: reference only
    assert plain.compiled is None and np.allclose(plain(0.0, [1.0, 2.0, 3.0]), [-1.0, -2.0, -3.0])
    for bad in (0, -1, 1.5, "two"):
        with pytest.raises(ValueError, match="copies"):
            stacked_rhs(DP.rhs, bad, 4)
    with pytest.raises(ValueError, match="n must"):
        stacked_rhs(DP.rhs, 2, 0)


# ======================================================= speed without surprises (issue 17) ==
import os
import subprocess
import sys
import threading
from pathlib import Path

from mechanics import _codegen

ROOT = Path(__file__).resolve().parents[1]


def _anharmonic(c, name="x"):
    """A one-coordinate Lagrangian whose structure is new to the process (``c`` picks it)."""
    t = sp.Symbol("t")
    k = sp.Symbol("k", positive=True)
    x = sp.Function(name)(t)
    return LagrangianSystem(x.diff(t) ** 2 / 2 - k * x ** 2 / 2 - sp.Rational(1, c) * x ** 4, [x], t), k


@pytest.fixture
def background(monkeypatch, tmp_path):
    """Background builds on, with an empty cache of generated code."""
    monkeypatch.setenv("MECHANICS_BACKGROUND_COMPILE", "1")
    monkeypatch.setenv("MECHANICS_CACHE_DIR", str(tmp_path))
    return tmp_path


@needs_numba
def test_new_to_numeric_of_a_compiled_system_runs_compiled_at_its_first_call(background):
    S, k = _anharmonic(101)
    first = S.to_numeric({k: 1.0})
    assert first.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is False   # nothing compiled yet
    assert first.rhs.wait(600)
    for value in (0.5, 2.0, 3.0):   # a parameter sweep: every new parameter set runs compiled at once
        N = S.to_numeric({k: value})
        traj = N.simulate([1.0, 0.0], (0.0, 2.0), t_eval=[2.0])
        assert traj.info["compiled"] is True
        ref = simulate(N.rhs.reference, [1.0, 0.0], (0.0, 2.0), t_eval=[2.0])
        np.testing.assert_allclose(traj.y, ref.y, rtol=0, atol=1e-10)
    # a second LagrangianSystem built from the same expression shares the compiled code
    S2, k2 = _anharmonic(101)
    assert S2 is not S
    N2 = S2.to_numeric({k2: 1.5})
    assert N2.rhs.code is first.rhs.code and N2._code is first._code
    assert N2.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is True


@needs_numba
def test_a_call_while_the_build_runs_takes_the_plain_path(background, monkeypatch):
    release = threading.Event()
    started = threading.Event()
    original = _codegen.GeneratedCode._build_in_thread

    def slow_build(self):  # a build that cannot finish before the test says so
        started.set()
        release.wait(600)
        original(self)

    monkeypatch.setattr(_codegen, "_processes_allowed", lambda: False)   # build in a thread
    monkeypatch.setattr(_codegen.GeneratedCode, "_build_in_thread", slow_build)
    S, k = _anharmonic(103)
    N = S.to_numeric({k: 1.0})
    first = N.simulate([1.0, 0.0], (0.0, 2.0))
    assert started.wait(60) and N.rhs.building
    for _ in range(3):   # the build is still running: these calls do not wait for it
        again = N.simulate([1.0, 0.0], (0.0, 2.0))
        assert again.info["compiled"] is False
        np.testing.assert_array_equal(again.y, first.y)
    assert N.rhs.building
    release.set()
    assert N.rhs.wait(600)
    assert N.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is True


@needs_numba
def test_background_build_in_a_separate_process(background):
    S, k = _anharmonic(107)
    N = S.to_numeric({k: 1.0})
    assert N.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is False
    code = N.rhs.code
    proc = code._proc
    assert proc is not None and proc.args[1:3] == ["-m", "mechanics._build_worker"]
    assert N.rhs.wait(600) and proc.returncode == 0
    assert code.cached_complete()
    assert N.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is True


@needs_numba
def test_unwritable_cache_falls_back_to_an_in_memory_build(background, monkeypatch, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("MECHANICS_CACHE_DIR", str(blocker / "cache"))
    assert _codegen.generated_dir() is None
    S, k = _anharmonic(109)
    N = S.to_numeric({k: 1.0})
    assert N.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is False
    assert N.rhs.code._proc is None
    assert N.rhs.wait(600)
    assert N.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is True


@needs_numba
def test_fresh_process_finds_the_disk_cache_and_runs_compiled_at_the_first_call(tmp_path):
    script = (
        "import sys, json, sympy as sp\n"
        "from mechanics import LagrangianSystem\n"
        "t = sp.Symbol('t'); k = sp.Symbol('k', positive=True); x = sp.Function('x')(t)\n"
        "S = LagrangianSystem(x.diff(t)**2/2 - k*x**2/2 - x**4/113, [x], t)\n"
        "N = S.to_numeric({k: float(sys.argv[1])})\n"
        "tr = N.simulate([1.0, 0.0], (0.0, 2.0))\n"
        "N.rhs.wait(600)\n"
        "print(json.dumps(tr.info['compiled']))\n")
    env = {**os.environ, "MECHANICS_CACHE_DIR": str(tmp_path), "MECHANICS_BACKGROUND_COMPILE": "1",
           "PYTHONPATH": str(ROOT)}
    runs = [subprocess.run([sys.executable, "-c", script, value], env=env, capture_output=True, text=True,
                           timeout=900) for value in ("1.0", "2.0")]
    for r in runs:
        assert r.returncode == 0, r.stderr[-2000:]
    assert [r.stdout.strip().splitlines()[-1] for r in runs] == ["false", "true"]


def test_no_build_without_numba_or_with_background_compile_off(monkeypatch, background):
    S, k = _anharmonic(127)
    monkeypatch.setenv("MECHANICS_BACKGROUND_COMPILE", "0")
    N = S.to_numeric({k: 1.0})
    traj = N.simulate([1.0, 0.0], (0.0, 2.0))
    assert traj.info["compiled"] is _compiled.numba_enabled()   # compiled on the first call
    assert N.rhs.code._proc is None and N.rhs.code._thread is None
    S2, k2 = _anharmonic(131)
    monkeypatch.setenv("MECHANICS_BACKGROUND_COMPILE", "1")
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    N2 = S2.to_numeric({k2: 1.0})
    for _ in range(2):
        assert N2.simulate([1.0, 0.0], (0.0, 2.0)).info["compiled"] is False
    assert N2.rhs.code.state == "new" and not N2.rhs.building


# ------------------------------------------------------------------ explicit reference path
def test_reference_path_is_an_explicit_argument_not_the_caller():
    S, k = _anharmonic(137)
    plain = S.to_numeric({k: 2.0})
    numpy_path = S.to_numeric({k: 2.0}, _reference="numpy")
    assert plain._numpy_reference is False and plain.rhs.background is True
    assert numpy_path._numpy_reference is True and numpy_path.rhs.background is False
    y = np.array([0.7, -0.3])
    np.testing.assert_allclose(plain.rhs.reference(0.0, y), numpy_path.rhs.reference(0.0, y), rtol=1e-14, atol=0)
    # hand-derived: x'' = -k x - 4 x^3 / 137
    assert plain.accelerations(0.0, y)[0] == pytest.approx(-2.0 * 0.7 - 4 * 0.7 ** 3 / 137, rel=1e-14)
    # the same call made from a module that claims to be part of the package: the same path
    namespace = {"__name__": "mechanics.pretend", "S": S, "k": k}
    exec("N = S.to_numeric({k: 2.0})", namespace)
    assert namespace["N"]._numpy_reference is False and namespace["N"].rhs.background is True
    with pytest.raises(ValueError, match="_reference"):
        S.to_numeric({k: 2.0}, _reference="fast")
    import mechanics.lagrangian as lagrangian
    assert not hasattr(lagrangian, "_called_from_package")


def test_package_systems_keep_the_numpy_reference():
    from mechanics.pendulums import DoublePendulum
    assert DoublePendulum().numeric._numpy_reference is True


def test_without_numba_package_systems_run_their_generated_code_as_plain_python(monkeypatch):
    """The browser's path (no numba, nothing compiled to stand beside): the package's systems run
    the generated code in plain Python, not numpy; the accelerations are the hand-derived ones."""
    from mechanics.pendulums import double_pendulum_lagrangian

    system = double_pendulum_lagrangian()
    values = {"m1": 1.3, "m2": 0.7, "l1": 1.1, "l2": 0.9, "g": 9.8}
    desktop = system.to_numeric(values, _reference="numpy")
    assert desktop._numpy_reference is _compiled.numba_enabled()
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    browser = system.to_numeric(values, _reference="numpy")
    assert browser._numpy_reference is False
    m1, m2, l1, l2, g = values.values()
    rng = np.random.default_rng(7)
    for y in rng.uniform(-3, 3, size=(20, 4)):
        th1, th2, w1, w2 = y
        d = th1 - th2
        den = 2 * m1 + m2 - m2 * np.cos(2 * d)
        a1 = (-g * (2 * m1 + m2) * np.sin(th1) - m2 * g * np.sin(th1 - 2 * th2)
              - 2 * np.sin(d) * m2 * (w2**2 * l2 + w1**2 * l1 * np.cos(d))) / (l1 * den)
        a2 = (2 * np.sin(d) * (w1**2 * l1 * (m1 + m2) + g * (m1 + m2) * np.cos(th1)
                               + w2**2 * l2 * m2 * np.cos(d))) / (l2 * den)
        np.testing.assert_allclose(browser.accelerations(0.0, y), [a1, a2], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(browser.accelerations(0.0, y), desktop.accelerations(0.0, y), rtol=1e-13, atol=1e-13)
    # the same (regular) motion on both paths, to the integrator's tolerance
    y0 = [0.3, -0.2, 0.0, 0.1]
    a, b = (n.simulate(y0, (0.0, 5.0)) for n in (desktop, browser))
    assert b.info["compiled"] is False
    np.testing.assert_allclose(b.y[:, -1], a.y[:, -1], rtol=0, atol=1e-8)


def test_dop853_on_floats_is_the_kernels_algorithm_bit_for_bit():
    """dop853_floats (the integrator without numba) makes the compiled kernel's operations in the
    same order: its results equal the kernel's plain Python function's bit for bit, with and
    without t_eval, forwards and backwards, on a chaotic double-pendulum orbit."""
    from mechanics.pendulums import double_pendulum_lagrangian

    N = double_pendulum_lagrangian().to_numeric({"m1": 1.0, "m2": 1.3, "l1": 1.0, "l2": 0.8, "g": 9.8})
    f, p = N.rhs.code.plain(), np.asarray(N.rhs.params, dtype=float)
    y0 = np.array([3 * np.pi / 4, np.pi / 2, 4.4, 4.4])
    for t0, t1, t_eval in ((0.0, 8.0, np.linspace(0.0, 8.0, 801)), (0.0, 3.0, None),
                           (3.0, 0.0, np.array([2.5, 1.0, 0.0])), (0.0, 2.0, np.array([2.0]))):
        te = np.empty(0) if t_eval is None else t_eval
        ts_k, ys_k, nfev_k, status_k = _compiled._dop853_py(f, t0, t1, y0.copy(), te, 1e-10, 1e-12, np.inf,
                                                            10_000_000, p)
        ts, ys, nfev, status = _compiled.dop853_floats(f, t0, t1, y0, t_eval, rtol=1e-10, atol=1e-12, p=p)
        assert status == status_k == 0 and nfev == nfev_k
        np.testing.assert_array_equal(ts, ts_k)
        np.testing.assert_array_equal(ys, ys_k.T)
    # max_steps and a right-hand side that turns non-finite end as the kernel's do
    assert _compiled.dop853_floats(f, 0.0, 8.0, y0, max_steps=3, p=p)[3] == _compiled.STATUS_MAX_STEPS

    def blows_up(t, y, out, p):
        out[0] = 1.0 / (1.0 - t) if t < 1.0 else float("inf")

    assert _compiled.dop853_floats(blows_up, 0.0, 2.0, [0.0])[3] != _compiled.STATUS_OK


def test_without_numba_simulate_integrates_generated_code_on_floats(monkeypatch):
    """The browser's path (monkeypatched here): simulate runs dop853_floats on the generated code,
    with the result of calling it directly, within the tolerance of solve_ivp's DOP853; a chart
    singularity still raises the reference path's error."""
    from mechanics import DoublePendulum

    monkeypatch.setattr(_compiled, "PLAIN_PYTHON_RHS", True)
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    pend = DoublePendulum(g=9.8)
    y0, t_eval = np.array([0.3, -0.2, 0.0, 0.1]), np.linspace(0.0, 5.0, 51)
    traj = pend.simulate(y0, (0.0, 5.0), t_eval=t_eval)
    assert traj.info["compiled"] is False
    f, p = pend.rhs.plain_kernel(y0)
    ts, ys, nfev, status = _compiled.dop853_floats(f, 0.0, 5.0, y0, t_eval, rtol=1e-10, atol=1e-12, p=p)
    np.testing.assert_array_equal(traj.y, ys)
    assert traj.nfev == nfev
    ref = solve_ivp(pend.rhs.reference, (0.0, 5.0), y0, method="DOP853", t_eval=t_eval, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(traj.y, ref.y, rtol=0, atol=1e-8)
    t = sp.Symbol("t")
    th, ph = sp.Function("theta")(t), sp.Function("phi")(t)
    chart = LagrangianSystem((th.diff(t) ** 2 + sp.sin(th) ** 2 * ph.diff(t) ** 2) / 2 + sp.cos(th), [th, ph],
                             t).to_numeric()
    with pytest.raises((ValueError, IntegrationError)):
        chart.simulate([0.0, 0.0, 1.0, 0.0], (0.0, 1.0))


def test_without_numba_hand_written_kernels_and_stacked_copies_also_run_on_floats(monkeypatch):
    """The driven pendulum's hand-written kernel and stacked copies (Lyapunov pairs, the monodromy's
    2n + 1 copies) run in dop853_floats on the browser's path: the same numbers as calling it
    directly, within solve_ivp's tolerance, and Floquet multipliers as with numba."""
    from mechanics import DrivenDampedPendulum, floquet_multipliers, periodic_orbit
    from mechanics.integrate import stacked_rhs

    with_numba = None
    if _compiled.numba_enabled():
        q = DrivenDampedPendulum(gamma=1.06)
        y_q = periodic_orbit(q, q.stroboscopic((-np.pi / 2, 0.0), 60, 1)[:, 0], q.period)
        with_numba = floquet_multipliers(q, y_q, q.period)
    monkeypatch.setattr(_compiled, "PLAIN_PYTHON_RHS", True)
    monkeypatch.setenv("MECHANICS_DISABLE_NUMBA", "1")
    p = DrivenDampedPendulum(gamma=1.06)
    y0, t_eval = np.array([-np.pi / 2, 0.0]), np.linspace(0.0, 3.0, 31)
    traj = p.simulate(y0, (0.0, 3.0), t_eval=t_eval)
    f, params = p.rhs.plain_kernel(y0)
    ys = _compiled.dop853_floats(f, 0.0, 3.0, y0, t_eval, rtol=1e-10, atol=1e-12, p=params)[1]
    np.testing.assert_array_equal(traj.y, ys)
    ref = solve_ivp(p.rhs.reference, (0.0, 3.0), y0, method="DOP853", t_eval=t_eval, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(traj.y, ref.y, rtol=0, atol=1e-8)
    pair = stacked_rhs(p.rhs, 2, 2)
    Y0 = np.array([-np.pi / 2, 0.0, -np.pi / 2 + 1e-3, 0.0])
    assert pair.plain_kernel(Y0) is not None
    both = simulate(pair, Y0, (0.0, 3.0), t_eval=t_eval)
    f2, p2 = pair.plain_kernel(Y0)
    np.testing.assert_array_equal(both.y, _compiled.dop853_floats(f2, 0.0, 3.0, Y0, t_eval, rtol=1e-10, atol=1e-12,
                                                                  p=p2)[1])
    np.testing.assert_allclose(both.y[:2], ys, rtol=0, atol=1e-8)   # (steps chosen for both copies together)
    np.testing.assert_allclose(both.y[2:], simulate(p.rhs.reference, Y0[2:], (0.0, 3.0), t_eval=t_eval).y,
                               rtol=0, atol=1e-8)
    if with_numba is not None:
        y_p = periodic_orbit(p, p.stroboscopic((-np.pi / 2, 0.0), 60, 1)[:, 0], p.period)
        np.testing.assert_allclose(np.sort_complex(floquet_multipliers(p, y_p, p.period)),
                                   np.sort_complex(with_numba), rtol=0, atol=1e-7)


# --------------------------------------------------------------------------- public/private
def test_no_module_imports_a_private_scipy_module():
    import re
    pattern = re.compile(r"^\s*(from|import)\s+scipy(\.\w+)*\._\w*|scipy(\.\w+)*\._\w+\s+import", re.M)
    offenders = []
    for path in (ROOT / "mechanics").glob("*.py"):
        text = path.read_text()
        offenders += [f"{path.name}: {m.group(0).strip()}" for m in pattern.finditer(text)]
        offenders += [f"{path.name}: {line.strip()}" for line in text.splitlines()
                      if re.search(r"scipy(\.\w+)*\._", line) and re.search(r"\b(import|from)\b", line)
                      and not line.lstrip().startswith("#")]
    assert offenders == []
    book = (ROOT / "book" / "02_3b_hamiltonian.ipynb").read_text()
    assert "mechanics._compiled" not in book


def test_vendored_dop853_tables_match_scipy():
    from mechanics import _dop853_tables as ours
    theirs = pytest.importorskip("scipy.integrate._ivp.dop853_coefficients")
    for name in ("A", "B", "C", "E3", "E5", "D"):
        np.testing.assert_array_equal(getattr(ours, name), getattr(theirs, name))
    assert (ours.N_STAGES, ours.N_STAGES_EXTENDED, ours.INTERPOLATOR_POWER) == (12, 16, 7)
    assert "BSD" in (ROOT / "mechanics" / "_events.py").read_text()[:2000]
    assert "BSD" in (ROOT / "mechanics" / "_dop853_tables.py").read_text()[:2000]


def test_vendored_event_helpers_follow_solve_ivp_rules():
    from mechanics._events import find_active_events, prepare_events

    def ev(t, y):
        return y[0]
    ev.terminal, ev.direction = 2, -1
    events, max_events, direction = prepare_events(ev)
    assert max_events.tolist() == [2.0] and direction.tolist() == [-1.0]
    assert find_active_events([1.0], [-1.0], direction).tolist() == [0]
    assert find_active_events([-1.0], [1.0], direction).tolist() == []
    ev.terminal = -1
    with pytest.raises(ValueError, match="terminal"):
        prepare_events(ev)


def test_import_mechanics_is_lazy_and_exposes_all_names():
    code = ("import sys, mechanics\n"
            "heavy = [m for m in ('sympy', 'numba', 'scipy', 'matplotlib') if m in sys.modules]\n"
            "missing = [n for n in mechanics.__all__ if n not in dir(mechanics)]\n"
            "values = [getattr(mechanics, n) for n in mechanics.__all__]\n"
            "from mechanics import LagrangianSystem, simulate, DoublePendulum\n"
            "print(heavy, missing, len(values) == len(mechanics.__all__))\n")
    r = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip() == "[] [] True"
    import mechanics
    with pytest.raises(AttributeError, match="no_such_name"):
        mechanics.no_such_name


def test_simulation_running_and_yielding_thread():
    assert not _compiled.simulation_running.active()
    order = []
    with _compiled.simulation_running():
        assert _compiled.simulation_running.active()
        th = _compiled.run_yielding(lambda: order.append(sum(range(10_000))))
        th.join(60)
    assert order == [sum(range(10_000))] and not _compiled.simulation_running.active()
