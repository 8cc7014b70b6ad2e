"""Speed without surprises: every call of a new system against the plain path, a parameter sweep, the import.

Run from the repository root (not part of pytest)::

    python benchmarks/first_calls.py            # n-link pendulums n = 2..8 (~15-30 minutes on 2 cores)
    python benchmarks/first_calls.py --quick    # n = 2, 3 (a few minutes)
    python benchmarks/first_calls.py --old /tmp/old39030f4   # also time the sweep and import of that tree

Three measurements, side by side in one run, each in fresh interpreters:

1. **Calls of a new system** (planar n-link pendulum, unit masses and lengths, g = 9.81, released
   at rest with every angle 0.5 rad, 10 s at rtol = 1e-10, atol = 1e-12). In a fresh process
   with an EMPTY numba cache and an empty cache of generated code (``NUMBA_CACHE_DIR`` and
   ``MECHANICS_CACHE_DIR`` point at a new temporary directory), the Lagrangian is built and
   simulated again and again, back to back: call 1 includes ``LagrangianSystem(...).to_numeric``.
   The calls go on until three in a row ran compiled (or ``--max-calls``). The same is run
   with ``MECHANICS_DISABLE_NUMBA=1`` (the plain path, ``--plain-calls`` calls). Ratio of call 1:
   engine call 1 / plain call 1; ratio of call k >= 2: engine call k / the median of the plain
   calls 2.. (the plain calls of one system all do the same work). Goal: no ratio above 1.5.
   Wall and CPU time (of the simulating process; the build process's CPU is reported apart).
2. **Parameter sweep**: the 3-link pendulum, 50 values of g in [5, 15], ``S.to_numeric(values)
   .simulate(y0, (0, 10))`` each, in a process where that system was compiled before (one
   simulate and ``rhs.wait()`` first, with a warm disk cache). Today's code (``--old``) against
   this tree; goal >= 20x.
3. **import mechanics**: wall time of ``python -c "import mechanics"``, best of 5, for both trees
   (and of ``from mechanics import LagrangianSystem``).

Results go to ``benchmarks/results/first_calls.json`` (git-ignored) and markdown tables are printed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

COMMON = r'''
import json, sys, time
import numpy as np, sympy as sp

def chain(n, t, q):
    m = sp.symbols(f"m0:{n}", positive=True)
    l = sp.symbols(f"l0:{n}", positive=True)
    g = sp.Symbol("g", positive=True)
    x = y = T = V = 0
    for i in range(n):
        x, y = x + l[i] * sp.sin(q[i]), y - l[i] * sp.cos(q[i])
        T += m[i] * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
        V += m[i] * g * y
    values = {**{s: 1.0 for s in m}, **{s: 1.0 for s in l}, g: 9.81}
    return T - V, values, g
'''

CALLS = COMMON + r'''
n, max_calls, max_seconds = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
from mechanics import LagrangianSystem
t = sp.Symbol("t")
q = [sp.Function(f"theta{i}")(t) for i in range(n)]
L, values, g = chain(n, t, q)
y0 = np.concatenate([np.full(n, 0.5), np.zeros(n)])
calls = []
start = time.perf_counter()
N = None
in_a_row = 0
while len(calls) < max_calls:
    w0, c0 = time.perf_counter(), time.process_time()
    if N is None:
        N = LagrangianSystem(L, q, t).to_numeric(values)
    tr = N.simulate(y0, (0.0, 10.0))
    calls.append({"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0,
                  "compiled": bool(tr.info["compiled"])})
    in_a_row = in_a_row + 1 if tr.info["compiled"] else 0
    if in_a_row >= 3 or time.perf_counter() - start > max_seconds:
        break
import resource
code = getattr(N.rhs, "code", None)
print(json.dumps({"calls": calls, "y_end": tr.y[:, -1].tolist(), "state": getattr(code, "state", None),
                  "child_cpu": resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
                  + resource.getrusage(resource.RUSAGE_CHILDREN).ru_stime}))
'''

SWEEP = COMMON + r'''
n = 3
from mechanics import LagrangianSystem
t = sp.Symbol("t")
q = [sp.Function(f"theta{i}")(t) for i in range(n)]
L, values, g = chain(n, t, q)
y0 = np.concatenate([np.full(n, 0.5), np.zeros(n)])
S = LagrangianSystem(L, q, t)
N = S.to_numeric(values)
N.simulate(y0, (0.0, 10.0))
N.rhs.wait()
N.simulate(y0, (0.0, 10.0))
gs = np.linspace(5.0, 15.0, 50)
w0, c0 = time.perf_counter(), time.process_time()
compiled = 0
ends = []
for gv in gs:
    tr = S.to_numeric({**values, g: float(gv)}).simulate(y0, (0.0, 10.0))
    compiled += bool(tr.info["compiled"])
    ends.append(tr.y[0, -1])
print(json.dumps({"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0, "compiled": compiled,
                  "ends": ends}))
'''


def run(code: str, args, tree: Path, env_extra: dict | None = None, timeout=3600) -> dict:
    env = {**os.environ, **(env_extra or {})}
    env["PYTHONPATH"] = str(tree)
    out = subprocess.run([sys.executable, "-c", code, *map(str, args)], env=env, capture_output=True, text=True,
                         timeout=timeout, cwd=str(tree))
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-3000:])
    return json.loads(out.stdout.strip().splitlines()[-1])


def fresh_cache_env(cache: str) -> dict:
    return {"NUMBA_CACHE_DIR": os.path.join(cache, "numba"), "MECHANICS_CACHE_DIR": os.path.join(cache, "gen"),
            "MECHANICS_BACKGROUND_COMPILE": "1"}


def import_time(tree: Path, statement: str, repeat: int = 5) -> dict:
    walls, cpus = [], []
    code = ("import time, resource\nw = time.perf_counter(); c = time.process_time()\n" + statement
            + "\nprint(time.perf_counter() - w, time.process_time() - c)")
    for _ in range(repeat):
        env = {**os.environ, "PYTHONPATH": str(tree)}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                             cwd=str(tree), timeout=600)
        if out.returncode != 0:
            raise RuntimeError(out.stderr[-2000:])
        w, c = map(float, out.stdout.split())
        walls.append(w)
        cpus.append(c)
    return {"best_wall": min(walls), "median_wall": statistics.median(walls), "best_cpu": min(cpus)}


def load_average() -> str:
    try:
        return " ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover
        return "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=None)
    ap.add_argument("--quick", action="store_true", help="n = 2, 3 only")
    ap.add_argument("--max-calls", type=int, default=400)
    ap.add_argument("--max-seconds", type=float, default=600.0)
    ap.add_argument("--plain-calls", type=int, default=8)
    ap.add_argument("--old", type=Path, default=None, help="tree of the code to compare with (e.g. 39030f4)")
    ap.add_argument("--skip-calls", action="store_true")
    args = ap.parse_args()
    ns = args.n or ([2, 3] if args.quick else list(range(2, 9)))
    report = {"date": time.strftime("%Y-%m-%d %H:%M %Z"), "load_before": load_average(), "cpus": os.cpu_count()}
    rows = []
    if not args.skip_calls:
        for n in ns:
            with tempfile.TemporaryDirectory() as cache:
                plain = run(CALLS, [n, args.plain_calls, 1e9], ROOT,
                            {**fresh_cache_env(cache), "MECHANICS_DISABLE_NUMBA": "1"})
            with tempfile.TemporaryDirectory() as cache:
                eng = run(CALLS, [n, args.max_calls, args.max_seconds], ROOT, fresh_cache_env(cache))
            p1 = plain["calls"][0]
            p_rest = plain["calls"][1:]
            p_wall = statistics.median(c["wall"] for c in p_rest)
            p_cpu = statistics.median(c["cpu"] for c in p_rest)
            ratios = []
            for k, c in enumerate(eng["calls"]):
                base_w, base_c = (p1["wall"], p1["cpu"]) if k == 0 else (p_wall, p_cpu)
                ratios.append({"wall": c["wall"] / base_w, "cpu": c["cpu"] / base_c, "compiled": c["compiled"]})
            first_compiled = next((k + 1 for k, c in enumerate(eng["calls"]) if c["compiled"]), None)
            diff = max(abs(a - b) for a, b in zip(eng["y_end"], plain["y_end"]))
            row = {"n": n, "plain": plain, "engine": eng, "ratios": ratios, "plain_first": p1,
                   "plain_later_wall": p_wall, "plain_later_cpu": p_cpu, "first_compiled_call": first_compiled,
                   "max_ratio_wall": max(r["wall"] for r in ratios),
                   "max_ratio_cpu": max(r["cpu"] for r in ratios), "state_difference": diff}
            rows.append(row)
            worst = max(range(len(ratios)), key=lambda k: ratios[k]["wall"])
            print(f"n = {n}: plain call 1 {p1['wall']:.2f} s, later {p_wall:.3f} s; engine call 1 "
                  f"{eng['calls'][0]['wall']:.2f} s ({ratios[0]['wall']:.2f}x); first compiled call #{first_compiled} "
                  f"of {len(ratios)}; worst call #{worst + 1} {ratios[worst]['wall']:.2f}x wall "
                  f"(cpu {ratios[worst]['cpu']:.2f}x); build process CPU {eng['child_cpu']:.1f} s; "
                  f"load {load_average()}", flush=True)
    report["calls"] = rows
    trees = [("this tree", ROOT)] + ([("old", args.old)] if args.old else [])
    sweeps, imports = {}, {}
    for label, tree in trees:
        with tempfile.TemporaryDirectory() as cache:
            env = fresh_cache_env(cache)
            run(SWEEP, [], tree, env)                # fills the disk cache (compiles)
            sweeps[label] = run(SWEEP, [], tree, env)   # a new process, warm cache: the measured sweep
        imports[label] = {"import mechanics": import_time(tree, "import mechanics"),
                          "from mechanics import LagrangianSystem":
                              import_time(tree, "from mechanics import LagrangianSystem")}
        print(f"{label}: sweep of 50 values {sweeps[label]['wall']:.3f} s wall, {sweeps[label]['cpu']:.3f} s cpu, "
              f"{sweeps[label]['compiled']}/50 compiled; import mechanics "
              f"{imports[label]['import mechanics']['best_wall']:.3f} s; from mechanics import LagrangianSystem "
              f"{imports[label]['from mechanics import LagrangianSystem']['best_wall']:.3f} s", flush=True)
    report["sweep"] = sweeps
    report["import"] = imports
    report["load_after"] = load_average()
    results = ROOT / "benchmarks" / "results"
    results.mkdir(parents=True, exist_ok=True)
    (results / "first_calls.json").write_text(json.dumps(report, indent=2))

    print(f"\n{report['date']}, {report['cpus']} CPUs, load average before {report['load_before']}, "
          f"after {report['load_after']}\n")
    if rows:
        print("| n | plain: call 1 | plain: later call | engine: call 1 (ratio) | first compiled call "
              "| worst call: wall ratio (cpu ratio) | compiled call | build process CPU |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for r in rows:
            e = r["engine"]
            worst = max(range(len(r["ratios"])), key=lambda k: r["ratios"][k]["wall"])
            last = e["calls"][-1]
            print(f"| {r['n']} | {r['plain_first']['wall']:.2f} s | {r['plain_later_wall'] * 1e3:.0f} ms | "
                  f"{e['calls'][0]['wall']:.2f} s ({r['ratios'][0]['wall']:.2f}x) | "
                  f"#{r['first_compiled_call']} of {len(e['calls'])} | #{worst + 1}: {r['ratios'][worst]['wall']:.2f}x "
                  f"({r['ratios'][worst]['cpu']:.2f}x) | {last['wall'] * 1e3:.1f} ms | {e['child_cpu']:.1f} s |")
    print("\n| tree | 50-value sweep, 3-link pendulum: wall | cpu | compiled calls | import mechanics (best of 5) "
          "| from mechanics import LagrangianSystem |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, _ in trees:
        s, im = sweeps[label], imports[label]
        print(f"| {label} | {s['wall']:.3f} s | {s['cpu']:.3f} s | {s['compiled']}/50 | "
              f"{im['import mechanics']['best_wall']:.3f} s | "
              f"{im['from mechanics import LagrangianSystem']['best_wall']:.3f} s |")
    if args.old:
        print(f"\nsweep: old / this tree = {sweeps['old']['wall'] / sweeps['this tree']['wall']:.0f}x wall "
              f"({sweeps['old']['cpu'] / sweeps['this tree']['cpu']:.0f}x cpu); goal >= 20x")


if __name__ == "__main__":
    main()
