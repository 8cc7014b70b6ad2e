"""Side-by-side speed benchmarks of the package's fast paths (not part of pytest).

Run from the repository root::

    python benchmarks/run.py            # everything (~3 minutes on 2 cores)
    python benchmarks/run.py --quick    # smaller flip-time grid, fewer repeats

Every figure is measured in the same run as its baseline, so the ratio does not depend
on how busy the machine is at the moment (it is shared). A table is printed and the
figures are written to ``benchmarks/results/benchmarks.json`` (git-ignored).

Figures (issue 6):

1. one double-pendulum trajectory, 20 s at rtol = atol = 1e-9: ``DoublePendulum().simulate``
   versus ``scipy.integrate.solve_ivp(method="DOP853")`` with a plain-Python right-hand side
   (the report's MATLAB ``ode45`` approach), with the accuracy of both;
2. a 200 x 200 flip-time map over 10 s: ``flip_time_map`` versus a straightforward
   numpy-vectorised RK4 over the whole grid at step 0.01, and the flip/no-flip agreement of
   the fast map with a run at a quarter of the step;
3. one slider move in the double-pendulum explorer (recompute + PNG render), median; and
   every explorer of ``mechanics.widgets``: the median and the slowest of moves of every slider
   (blitted, as the book runs them), side by side with the same moves redrawn in full;
4. the structure-preserving integrator: 10^5 Gauss-Legendre steps, energy error;
5. cold start: a fresh interpreter importing the package and running figure 1 once, with
   the compiled code cached on disk and with an empty cache (everything compiled);
6. without numba (the live book's path, in a subprocess with ``MECHANICS_DISABLE_NUMBA=1`` and
   ``MECHANICS_PLAIN_RHS=1``): one double-pendulum trajectory, 50 s with 5001 samples, as
   ``simulate`` integrates it there (``dop853_floats``: the compiled kernel's DOP853 on Python
   floats) versus ``solve_ivp(method="DOP853")`` on the same right-hand side (the path before).

Notebook execution times are measured separately: ``python benchmarks/notebook_times.py``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mechanics  # noqa: E402
from mechanics import _compiled  # noqa: E402
from mechanics.chaos import flip_time_map  # noqa: E402
from mechanics.pendulums import DoublePendulum, double_pendulum_accelerations  # noqa: E402

Y0_CHAOTIC = np.array([3 * np.pi / 4, np.pi / 2, 4.4, 0.0])  # the report's case (section 3.1.2)
Y0_REGULAR = np.array([0.3, -0.2, 0.1, 0.0])


def timeit(fn, repeat=7, number=1):
    """Median wall time of ``fn()`` in seconds (after one warm-up call)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def plain_python_rhs(m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81):
    """The usual approach: the double pendulum's equations typed as a plain Python function."""
    sin, cos = math.sin, math.cos

    def rhs(t, y):
        th1, th2, w1, w2 = y
        d = th1 - th2
        s, c = sin(d), cos(d)
        den = m1 + m2 * s * s
        a1 = (-m2 * c * (l1 * w1 * w1 * s - g * sin(th2)) - m2 * l2 * w2 * w2 * s
              - (m1 + m2) * g * sin(th1)) / (l1 * den)
        a2 = ((m1 + m2) * (l1 * w1 * w1 * s + g * c * sin(th1) - g * sin(th2))
              + m2 * l2 * w2 * w2 * s * c) / (l2 * den)
        return [w1, w2, a1, a2]

    return rhs


# ------------------------------------------------------------------------------------------ 1
def bench_single(results, repeat):
    dp = DoublePendulum()
    rhs = plain_python_rhs()
    opts = dict(rtol=1e-9, atol=1e-9)
    fast = timeit(lambda: dp.simulate(Y0_CHAOTIC, (0.0, 20.0), **opts), repeat=repeat, number=5)
    base = timeit(lambda: solve_ivp(rhs, (0.0, 20.0), Y0_CHAOTIC, method="DOP853", **opts), repeat=repeat)
    traj = dp.simulate(Y0_CHAOTIC, (0.0, 20.0), **opts)
    E = dp.energy(traj.y)
    drift = float(np.max(np.abs(E - E[0])) / abs(E[0]))
    # same answer as a tight reference on a regular orbit
    te = np.linspace(0.0, 20.0, 201)
    a = dp.simulate(Y0_REGULAR, (0.0, 20.0), t_eval=te, **opts).y
    tight = solve_ivp(rhs, (0.0, 20.0), Y0_REGULAR, method="DOP853", t_eval=te, rtol=1e-13, atol=1e-13).y
    b = solve_ivp(rhs, (0.0, 20.0), Y0_REGULAR, method="DOP853", t_eval=te, **opts).y
    results.append(dict(
        name="one double-pendulum trajectory, 20 s, rtol=atol=1e-9",
        figure=fast, baseline=base, unit="s", ratio=base / fast, target=">= 30x",
        baseline_name="solve_ivp(DOP853) + plain-Python rhs",
        notes=(f"compiled path used: {traj.info.get('compiled')}; relative energy drift {drift:.1e} "
               f"(chaotic orbit); regular orbit: max |fast - tight reference| = {np.abs(a - tight).max():.1e}, "
               f"max |baseline - tight reference| = {np.abs(b - tight).max():.1e}")))


# ------------------------------------------------------------------------------------------ 2
def numpy_rk4_flip_map(theta1, theta2, t_max, dt=0.01, m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81):
    """Baseline: straightforward numpy-vectorised RK4 over the whole grid, with the flip check."""
    q1, q2 = theta1.astype(float).copy(), theta2.astype(float).copy()
    w1, w2 = np.zeros_like(q1), np.zeros_like(q2)
    flip = np.full(q1.shape, np.inf)

    def acc(a, b, u, v):  # the package's vectorised closed form (tested against the engine)
        return double_pendulum_accelerations(a, b, u, v, m1=m1, m2=m2, l1=l1, l2=l2, g=g)

    n = int(round(t_max / dt))
    for k in range(n):
        k1a, k1b = acc(q1, q2, w1, w2)
        k2a, k2b = acc(q1 + dt / 2 * w1, q2 + dt / 2 * w2, w1 + dt / 2 * k1a, w2 + dt / 2 * k1b)
        k3a, k3b = acc(q1 + dt / 2 * (w1 + dt / 2 * k1a), q2 + dt / 2 * (w2 + dt / 2 * k1b),
                       w1 + dt / 2 * k2a, w2 + dt / 2 * k2b)
        k4a, k4b = acc(q1 + dt * (w1 + dt / 2 * k2a), q2 + dt * (w2 + dt / 2 * k2b),
                       w1 + dt * k3a, w2 + dt * k3b)
        q1 = q1 + dt / 6 * (w1 + 2 * (w1 + dt / 2 * k1a) + 2 * (w1 + dt / 2 * k2a) + (w1 + dt * k3a))
        q2 = q2 + dt / 6 * (w2 + 2 * (w2 + dt / 2 * k1b) + 2 * (w2 + dt / 2 * k2b) + (w2 + dt * k3b))
        w1 = w1 + dt / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
        w2 = w2 + dt / 6 * (k1b + 2 * k2b + 2 * k3b + k4b)
        new = ((np.abs(q1) > np.pi) | (np.abs(q2) > np.pi)) & np.isinf(flip)
        flip[new] = (k + 1) * dt
    return flip


def bench_flip(results, n_grid, t_max):
    th = np.linspace(-np.pi, np.pi, n_grid)
    T1, T2 = np.meshgrid(th, th)
    flip_time_map(T1[:2, :2], T2[:2, :2], 0.1)  # compile / load the kernel outside the timing
    t0 = time.perf_counter()
    fast = flip_time_map(T1, T2, t_max, dt=0.01)
    t_fast = time.perf_counter() - t0
    t0 = time.perf_counter()
    base = numpy_rk4_flip_map(T1, T2, t_max, dt=0.01)
    t_base = time.perf_counter() - t0
    quarter = flip_time_map(T1, T2, t_max, dt=0.0025)
    agree_quarter = float(np.mean(np.isfinite(fast) == np.isfinite(quarter)))
    agree_base = float(np.mean(np.isfinite(fast) == np.isfinite(base)))
    results.append(dict(
        name=f"flip-time map {n_grid} x {n_grid}, {t_max:g} s, RK4 step 0.01",
        figure=t_fast, baseline=t_base, unit="s", ratio=t_base / t_fast, target=">= 4x",
        baseline_name="numpy-vectorised RK4 over the whole grid, step 0.01",
        notes=(f"flip/no-flip agreement with a run at step 0.0025: {100 * agree_quarter:.2f}% "
               f"(target >= 99.5%); with the baseline: {100 * agree_base:.2f}%; "
               f"{100 * np.mean(np.isfinite(fast)):.1f}% of the grid flips; "
               f"numba threads: {_numba_threads()}")))
    return agree_quarter


def _numba_threads():
    try:
        import numba
        return numba.get_num_threads()
    except Exception:  # pragma: no cover
        return 0


# ------------------------------------------------------------------------------------------ 3
def bench_widget(results, repeat):
    from mechanics.widgets import explore_double_pendulum, render_png

    ex = explore_double_pendulum()
    w = ex.controls["theta1"]
    values = list(np.linspace(1.5, 2.5, repeat + 1))

    def move():
        w.value = float(values.pop()) if values else float(w.value) + 0.01

    times, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        move()  # observe -> Explorer.refresh: simulate + update artists + PNG render
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    t_render = timeit(lambda: render_png(ex.figure, ex.dpi), repeat=5)   # a full redraw, for comparison
    t_blit = timeit(ex._render_blit, repeat=5) if ex.blit else float("nan")
    vals = ex.values
    vals.pop("theta1")
    t_compute = timeit(lambda: ex._update(theta1=2.0, **vals), repeat=5)
    # the same update with the reference (solve_ivp) path
    os.environ["MECHANICS_DISABLE_NUMBA"] = "1"
    try:
        t_compute_ref = timeit(lambda: ex._update(theta1=2.0, **vals), repeat=3)
    finally:
        del os.environ["MECHANICS_DISABLE_NUMBA"]
    med = statistics.median(times)
    results.append(dict(
        name="double-pendulum explorer: one slider move (theta1), median",
        figure=med, baseline=t_compute_ref + t_render, unit="s", ratio=(t_compute_ref + t_render) / med,
        target="<= 50 ms", baseline_name="same move with the solve_ivp reference path",
        notes=(f"CPU time of the move {1e3 * statistics.median(cpu):.1f} ms (wall time counts the other "
               f"processes sharing the cores); "
               f"of which compute (simulate + artists) {1e3 * t_compute:.1f} ms, blitted PNG render "
               f"{1e3 * t_blit:.1f} ms (a full redraw at dpi {ex.dpi:g}: {1e3 * t_render:.1f} ms); reference compute {1e3 * t_compute_ref:.1f} ms; "
               f"{ex.n_updates} updates ok")))
    # a parameter slider (a new parameter set: new numeric system)
    wm = ex.controls["m2"]
    tm = []
    for v in (1.1, 1.2, 1.3):
        t0 = time.perf_counter()
        wm.value = v
        tm.append(time.perf_counter() - t0)
    results.append(dict(
        name="double-pendulum explorer: one slider move (m2, new parameter set), median",
        figure=statistics.median(tm), baseline=None, unit="s", ratio=None, target="(info)",
        baseline_name="", notes="includes building the numeric system for the new parameters"))


# every explorer: name -> (factory, keyword arguments of the benchmark)
EXPLORERS = {
    "free rigid body": ("explore_free_rigid_body", {}),
    "action": ("explore_action", {}),
    "heavy top": ("explore_heavy_top", {}),
    "spherical pendulum": ("explore_spherical_pendulum", {}),
    "double pendulum": ("explore_double_pendulum", {}),
    "coordinates": ("explore_coordinates", {}),
    "noether": ("explore_noether", {}),
    "bead on a spinning hoop": ("explore_bead_on_hoop", {}),
    "double-pendulum modes": ("explore_double_pendulum_modes", {}),
    "phase portrait": ("explore_phase_portrait", {}),
    "foucault pendulum": ("explore_foucault", {}),
}


def _slider_moves(explorer, per_slider):
    """``per_slider`` new values for every control, a few steps apart and inside its range."""
    moves = []
    for key, w in explorer.controls.items():
        integer = isinstance(w.value, int)
        step = 1.0 if integer else float(w.step or 0.01)
        v, lo, hi = float(w.value), float(w.min), float(w.max)
        d = min(3 * step, max(hi - v, v - lo) / per_slider)
        if integer:
            d = max(1.0, float(int(d)))
        sign = 1.0 if v + per_slider * d <= hi else -1.0
        for k in range(1, per_slider + 1):
            moves.append((key, v + sign * k * d))
    return moves


def _time_moves(explorer, moves):
    wall, cpu, failed = [], [], 0
    for key, value in moves:
        w = explorer.controls[key]
        value = type(w.value)(value) if isinstance(w.value, int) else value
        n = explorer.n_updates
        t0, c0 = time.perf_counter(), time.process_time()
        w.value = value                      # observe -> Explorer.refresh: recompute, artists, PNG
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        failed += explorer.n_updates == n
    return wall, cpu, failed


def bench_explorers(results, per_slider):
    """Every explorer, every slider: blitted moves against the same moves with a full redraw."""
    from mechanics import widgets

    for label, (factory, kwargs) in EXPLORERS.items():
        make = getattr(widgets, factory)
        fast, slow = make(**kwargs), make(**kwargs)
        slow.blit = False                    # the baseline: a full savefig on every move
        for ex in (fast, slow):              # warm up: one move of every slider
            _time_moves(ex, _slider_moves(ex, 1))
        moves = _slider_moves(fast, per_slider)
        wall, cpu, failed = _time_moves(fast, moves)
        wall_ref, cpu_ref, _ = _time_moves(slow, moves)
        med, med_ref = statistics.median(wall), statistics.median(wall_ref)
        worst = max(zip(wall, moves))
        results.append(dict(
            name=f"explorer '{label}' ({factory}): one slider move, median over all sliders",
            figure=med, baseline=med_ref, unit="s", ratio=med_ref / med, target="<= 50 ms, none > 100 ms",
            baseline_name="the same moves, each a full redraw (savefig) instead of a blitted one",
            notes=(f"{len(moves)} moves of {len(fast.controls)} sliders; slowest {1e3 * worst[0]:.1f} ms "
                   f"({worst[1][0]}); CPU time median {1e3 * statistics.median(cpu):.1f} ms, slowest "
                   f"{1e3 * max(cpu):.1f} ms (full redraw: {1e3 * statistics.median(cpu_ref):.1f} ms, "
                   f"{1e3 * max(cpu_ref):.1f} ms); {failed} moves refused with a message"),
            median_ms=1e3 * med, max_ms=1e3 * worst[0], cpu_median_ms=1e3 * statistics.median(cpu),
            cpu_max_ms=1e3 * max(cpu), full_median_ms=1e3 * med_ref, full_cpu_median_ms=1e3 * statistics.median(cpu_ref)))


# ------------------------------------------------------------------------------------------ 4
def bench_long_run(results):
    dp = DoublePendulum()
    dp.simulate(Y0_CHAOTIC, (0.0, 1.0), method="gauss-legendre", step=0.01)
    t0 = time.perf_counter()
    gl = dp.simulate(Y0_CHAOTIC, (0.0, 1000.0), method="gauss-legendre", step=0.01)
    t_gl = time.perf_counter() - t0
    E = dp.energy(gl.y)
    err = np.abs(E - E[0]) / abs(E[0])
    q = err[1:].reshape(4, -1).max(axis=1)
    rhs = plain_python_rhs()
    t0 = time.perf_counter()
    ref = solve_ivp(rhs, (0.0, 1000.0), Y0_CHAOTIC, method="DOP853", rtol=1e-12, atol=1e-12)
    t_ref = time.perf_counter() - t0
    Er = dp.energy(ref.y)
    results.append(dict(
        name="Gauss-Legendre (order 6, symplectic), 10^5 steps of 0.01 s",
        figure=t_gl, baseline=t_ref, unit="s", ratio=t_ref / t_gl, target="bounded energy error",
        baseline_name="solve_ivp(DOP853, rtol=atol=1e-12) + plain-Python rhs, same 1000 s",
        notes=(f"relative energy error, max per quarter of the run: {', '.join(f'{x:.1e}' for x in q)} "
               f"(no growth); tight DOP853: max {np.max(np.abs(Er - Er[0])) / abs(Er[0]):.1e} at the end "
               f"of a drift")))


# ------------------------------------------------------------------------------------------ 5
COLD = """
import time; t0 = time.perf_counter()
import numpy as np
from mechanics.pendulums import DoublePendulum
tr = DoublePendulum().simulate(np.array([2.356194490192345, 1.5707963267948966, 4.4, 0.0]), (0, 20),
                               rtol=1e-9, atol=1e-9)
assert tr.info["compiled"]
print(time.perf_counter() - t0)
"""

COLD_REF = COLD.replace('assert tr.info["compiled"]', 'assert not tr.info["compiled"]')


def _run_cold(env_extra):
    env = dict(os.environ, **env_extra)
    out = subprocess.run([sys.executable, "-c", COLD if env_extra.get("MECHANICS_DISABLE_NUMBA") != "1"
                          else COLD_REF], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def bench_cold(results):
    warm = statistics.median(_run_cold({}) for _ in range(3))
    ref = statistics.median(_run_cold({"MECHANICS_DISABLE_NUMBA": "1"}) for _ in range(3))
    with tempfile.TemporaryDirectory() as tmp:
        empty = _run_cold({"NUMBA_CACHE_DIR": tmp, "MECHANICS_CACHE_DIR": os.path.join(tmp, "gen")})
    results.append(dict(
        name="cold start: new interpreter, import + first DoublePendulum simulate (code cached on disk)",
        figure=warm, baseline=ref, unit="s", ratio=ref / warm, target="small",
        baseline_name="same with MECHANICS_DISABLE_NUMBA=1 (no compiled code)",
        notes=f"with an empty cache (all kernels compiled, as on a fresh CI machine): {empty:.1f} s"))


PLAIN = r"""
import json, sys, time
import numpy as np
from scipy.integrate import solve_ivp
from mechanics import DoublePendulum, _compiled
assert not _compiled.numba_enabled() and _compiled.PLAIN_PYTHON_RHS
repeat = int(sys.argv[1])
pend = DoublePendulum(g=9.8)
y0, t = np.array([3 * np.pi / 4, np.pi / 2, 4.4, 4.4]), np.linspace(0.0, 50.0, 5001)
def fast():
    return pend.simulate(y0, (0.0, 50.0), t_eval=t)
def scipy_path():
    return solve_ivp(pend.rhs, (0.0, 50.0), y0, method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12)
def median(fn):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter(); fn(); times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2]
a, b = fast(), scipy_path()
short = [pend.simulate(y0, (0.0, 5.0), t_eval=t[:501]).y, solve_ivp(pend.rhs, (0.0, 5.0), y0, method="DOP853",
         t_eval=t[:501], rtol=1e-10, atol=1e-12).y]
print(json.dumps(dict(fast=median(fast), scipy=median(scipy_path), nfev=[a.nfev, int(b.nfev)],
                      diff_5s=float(np.max(np.abs(short[0] - short[1]))))))
"""


def bench_plain(results, repeat):
    env = dict(os.environ, MECHANICS_DISABLE_NUMBA="1", MECHANICS_PLAIN_RHS="1")
    out = subprocess.run([sys.executable, "-c", PLAIN, str(repeat)], cwd=ROOT, env=env, capture_output=True,
                         text=True, check=True)
    r = json.loads(out.stdout.strip().splitlines()[-1])
    results.append(dict(
        name="without numba: double-pendulum trajectory, 50 s, 5001 samples (simulate: dop853_floats)",
        figure=r["fast"], baseline=r["scipy"], unit="s", ratio=r["scipy"] / r["fast"], target=">= 1.5x",
        baseline_name="solve_ivp(method='DOP853') on the same right-hand side, rtol 1e-10, atol 1e-12",
        notes=f"right-hand-side calls {r['nfev'][0]} and {r['nfev'][1]}; largest difference over the first 5 s "
              f"(before the orbits part): {r['diff_5s']:.1e} rad"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="100 x 100 flip map and fewer repeats")
    ap.add_argument("--skip-cold", action="store_true", help="skip the cold-start subprocesses")
    ap.add_argument("--only", choices=["single", "flip", "explorer", "explorers", "long", "cold", "plain"],
                    action="append",
                    help="run only these figures (repeatable)")
    args = ap.parse_args(argv)
    if not _compiled.numba_enabled():
        print("numba is not available or disabled: the fast paths cannot be measured", file=sys.stderr)
        return 1
    repeat = 3 if args.quick else 7
    results = []
    steps = [("single trajectory", lambda: bench_single(results, repeat)),
             ("flip-time map", lambda: bench_flip(results, 100 if args.quick else 200, 10.0)),
             ("explorer", lambda: bench_widget(results, 5 if args.quick else 11)),
             ("explorers", lambda: bench_explorers(results, 2 if args.quick else 3)),
             ("long run", lambda: bench_long_run(results)),
             ("without numba", lambda: bench_plain(results, repeat))]
    if not args.skip_cold:
        steps.append(("cold start", lambda: bench_cold(results)))
    if args.only:
        keys = {"single": "single trajectory", "flip": "flip-time map", "explorer": "explorer",
                "explorers": "explorers", "long": "long run", "cold": "cold start", "plain": "without numba"}
        wanted = {keys[k] for k in args.only}
        steps = [(label, step) for label, step in steps if label in wanted]
    for label, step in steps:
        t0 = time.perf_counter()
        print(f"... {label}", file=sys.stderr, flush=True)
        step()
        print(f"    done in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)

    print()
    print(f"{'benchmark':<78} {'fast':>10} {'baseline':>10} {'ratio':>8}  target")
    for r in results:
        fig = f"{r['figure'] * 1e3:.1f} ms" if r["figure"] < 1 else f"{r['figure']:.2f} s"
        if r["baseline"] is None:
            base, ratio = "-", "-"
        else:
            base = f"{r['baseline'] * 1e3:.1f} ms" if r["baseline"] < 1 else f"{r['baseline']:.2f} s"
            ratio = f"{r['ratio']:.1f}x"
        print(f"{r['name']:<78} {fig:>10} {base:>10} {ratio:>8}  {r['target']}")
        if r["baseline_name"]:
            print(f"    baseline: {r['baseline_name']}")
        print(f"    {r['notes']}")
    out_dir = ROOT / "benchmarks" / "results"
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = dict(python=platform.python_version(), machine=platform.machine(), cpus=os.cpu_count(),
                numba_threads=_numba_threads(), time=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                load_average=os.getloadavg() if hasattr(os, "getloadavg") else None,
                mechanics=mechanics.__version__, quick=args.quick)
    explorers = [r for r in results if "median_ms" in r]
    if explorers:                              # the table of benchmarks/README.md
        print("\n| explorer | CPU median | CPU slowest | full redraw, CPU median | ratio (CPU) | median move | "
              "slowest move | full redraw, median | ratio |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        for r in explorers:
            label = r["name"].split("'")[1]
            print(f"| {label} | {r['cpu_median_ms']:.0f} ms | {r['cpu_max_ms']:.0f} ms | "
                  f"{r['full_cpu_median_ms']:.0f} ms | {r['full_cpu_median_ms'] / r['cpu_median_ms']:.1f}x | "
                  f"{r['median_ms']:.0f} ms | {r['max_ms']:.0f} ms | {r['full_median_ms']:.0f} ms | {r['ratio']:.1f}x |")
    name = "benchmarks.json" if not args.only else f"benchmarks-{'-'.join(sorted(args.only))}.json"
    (out_dir / name).write_text(json.dumps(dict(meta=meta, results=results), indent=2))
    print(f"\nwritten: {out_dir / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
