"""The engine where a student feels it: a new Lagrangian, its first result, and later calls.

Run from the repository root (not part of pytest)::

    python benchmarks/engine.py              # n-link pendulums, n = 2..8 (~5-10 minutes on 2 cores)
    python benchmarks/engine.py --n 2 5 8    # a subset

For each n a planar n-link pendulum (unit masses and lengths, g = 9.81, released at rest with
every angle 0.5 rad, 10 s at rtol = 1e-10, atol = 1e-12) is set up and integrated in three ways,
each in a fresh interpreter (so that no sympy or numba cache of one route helps another):

* **engine**: ``LagrangianSystem(L, q, t).to_numeric(values).simulate(y0, (0, 10))``, the default:
  calls run on the plain path while nothing is compiled, numba compiles in a separate process
  meanwhile, and calls run compiled once it is done (``rhs.wait()`` below waits for that, so that
  "later call" measures the compiled path; ``benchmarks/first_calls.py`` times every call instead);
* **engine, compile first** (the behaviour before): ``MECHANICS_BACKGROUND_COMPILE=0`` and an
  empty cache for generated code, so the first call waits for numba;
* **usual route**: ``sympy.physics.mechanics.LagrangesMethod`` + ``lambdify(cse=True)`` of the
  full mass matrix and forcing + ``scipy.integrate.solve_ivp(method="DOP853")`` with
  ``numpy.linalg.solve`` in the right-hand side.

"first result" is the wall time from the sympy Lagrangian to the first trajectory (imports
excluded); "later call" the time of one more ``simulate`` / ``solve_ivp`` call, best of ``--repeat``
calls (15 for the engine, 3 for the slow usual route; the median is stored too: on a machine shared by
many processes the median of a millisecond call measures the scheduler more than the code). All routes
are measured in the same run, one after the other, so the ratios hold on a busy machine.
Results go to ``benchmarks/results/engine.json`` (git-ignored) and a markdown table is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

COMMON = r'''
import json, statistics, sys, time
import numpy as np, sympy as sp
n = int(sys.argv[1])
REPEAT = int(sys.argv[2])

def chain(t, q):
    m = sp.symbols(f"m0:{n}", positive=True)
    l = sp.symbols(f"l0:{n}", positive=True)
    g = sp.Symbol("g", positive=True)
    x = y = T = V = 0
    for i in range(n):
        x, y = x + l[i] * sp.sin(q[i]), y - l[i] * sp.cos(q[i])
        T += m[i] * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
        V += m[i] * g * y
    values = {**{s: 1.0 for s in m}, **{s: 1.0 for s in l}, g: 9.81}
    return T - V, values

y0 = np.concatenate([np.full(n, 0.5), np.zeros(n)])
'''

ENGINE = COMMON + r'''
sys.path.insert(0, sys.argv[3])
from mechanics import LagrangianSystem
t = sp.Symbol("t")
q = [sp.Function(f"theta{i}")(t) for i in range(n)]
L, values = chain(t, q)
t0 = time.perf_counter()
N = LagrangianSystem(L, q, t).to_numeric(values)
first = N.simulate(y0, (0.0, 10.0))
t_first = time.perf_counter() - t0
t1 = time.perf_counter()
N.rhs.wait()
t_wait = time.perf_counter() - t1
later = []
for _ in range(REPEAT):
    t1 = time.perf_counter()
    tr = N.simulate(y0, (0.0, 10.0))
    later.append(time.perf_counter() - t1)
print(json.dumps({"first": t_first, "first_compiled": first.info["compiled"], "later": min(later),
                  "later_median": statistics.median(later),
                  "later_compiled": tr.info["compiled"], "background_wait": t_wait, "y_end": tr.y[:, -1].tolist(),
                  "nfev": tr.nfev}))
'''

USUAL = COMMON + r'''
from scipy.integrate import solve_ivp
from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols
t = dynamicsymbols._t
q = dynamicsymbols(f"theta0:{n}")
L, values = chain(t, q)
t0 = time.perf_counter()
lm = LagrangesMethod(L, q)
lm.form_lagranges_equations()
states = list(q) + [qi.diff(t) for qi in q]
params = list(values)
M = sp.lambdify(states + params, lm.mass_matrix_full, cse=True)
F = sp.lambdify(states + params, lm.forcing_full, cse=True)
p = [values[s] for s in params]

def rhs(_t, y):
    return np.linalg.solve(M(*y, *p), F(*y, *p)).ravel()

first = solve_ivp(rhs, (0.0, 10.0), y0, method="DOP853", rtol=1e-10, atol=1e-12)
t_first = time.perf_counter() - t0
later = []
for _ in range(REPEAT):
    t1 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, 10.0), y0, method="DOP853", rtol=1e-10, atol=1e-12)
    later.append(time.perf_counter() - t1)
print(json.dumps({"first": t_first, "later": min(later), "later_median": statistics.median(later),
                  "y_end": sol.y[:, -1].tolist(),
                  "nfev": int(sol.nfev)}))
'''


def run(code: str, n: int, repeat: int, env_extra: dict | None = None) -> dict:
    env = {**os.environ, **(env_extra or {})}
    env.pop("PYTHONPATH", None)
    out = subprocess.run([sys.executable, "-c", code, str(n), str(repeat), str(ROOT)], env=env,
                         capture_output=True, text=True, timeout=1800)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=list(range(2, 9)))
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    rows = []
    for n in args.n:
        with tempfile.TemporaryDirectory() as cache:
            engine = run(ENGINE, n, args.repeat, {"MECHANICS_CACHE_DIR": cache})
        with tempfile.TemporaryDirectory() as cache:
            eager = run(ENGINE, n, 1, {"MECHANICS_CACHE_DIR": cache, "MECHANICS_BACKGROUND_COMPILE": "0"})
        usual = run(USUAL, n, max(1, args.repeat // 5))
        diff = max(abs(a - b) for a, b in zip(engine["y_end"], usual["y_end"]))
        row = {"n": n, "engine": engine, "compile_first": eager, "usual": usual, "max_state_difference": diff}
        rows.append(row)
        print(f"n = {n}: first result {engine['first']:.2f} s (compile first {eager['first']:.2f} s, usual "
              f"{usual['first']:.2f} s); later call {engine['later'] * 1e3:.2f} ms vs {usual['later'] * 1e3:.0f} ms "
              f"({usual['later'] / engine['later']:.0f}x); states agree to {diff:.1e}", flush=True)
    results = ROOT / "benchmarks" / "results"
    results.mkdir(parents=True, exist_ok=True)
    (results / "engine.json").write_text(json.dumps(rows, indent=2))
    print()
    print("| n | first result: engine | engine, compile first | usual route | usual / engine "
          "| later call: engine | usual route | usual / engine |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        e, c, u = r["engine"], r["compile_first"], r["usual"]
        print(f"| {r['n']} | {e['first']:.2f} s | {c['first']:.2f} s | {u['first']:.2f} s | "
              f"{u['first'] / e['first']:.1f}x | {e['later'] * 1e3:.2f} ms | {u['later'] * 1e3:.0f} ms | "
              f"{u['later'] / e['later']:.0f}x |")


if __name__ == "__main__":
    main()
