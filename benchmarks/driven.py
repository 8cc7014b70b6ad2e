"""Speed of the driven damped pendulum's bifurcation diagram (not part of pytest).

Run from the repository root::

    python benchmarks/driven.py            # 1,000 drive strengths, baseline loop timed on 20 of them
    python benchmarks/driven.py --subset 50

Figure: the stroboscopic bifurcation diagram of Taylor's driven pendulum (omega = 2 pi,
omega0 = 1.5 omega, beta = omega0 / 4) over 1,000 drive strengths gamma in [1.03, 1.10], each orbit
integrated for 300 transient and 100 sampled drive periods (400 s of motion per gamma),

* fast path: :func:`mechanics.bifurcation_diagram` (all orbits in one compiled RK4 kernel, 300 steps
  per period, parallel over the orbits), timed on the full 1,000 values;
* baseline: a loop of :func:`scipy.integrate.solve_ivp` (DOP853, ``rtol = atol = 1e-9``, a
  plain-Python right-hand side, ``t_eval`` at the stroboscopic times), one call per gamma. A full loop
  would take minutes on the shared machine, so it is timed on an evenly spaced subset of the gammas
  and scaled to 1,000 (stated in the output);
* the same ensemble on its numpy path (``compiled=False``: what runs without numba, e.g. in the
  browser), on all 1,000 values;
* also the package's adaptive path (:meth:`DrivenDampedPendulum.stroboscopic`, compiled DOP853 at
  ``rtol = 1e-10``), on the same subset, scaled.

Accuracy: on the periodic orbits of gamma = 1.06 (period 1) and 1.078 (period 2) the fast samples,
the baseline's and the adaptive path's are compared with a tight reference (``solve_ivp`` DOP853 at
``rtol = atol = 1e-12``). Results go to ``benchmarks/results/driven.json`` (git-ignored).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mechanics import _compiled  # noqa: E402
from mechanics.pendulums import DrivenDampedPendulum, bifurcation_diagram  # noqa: E402

Y0 = np.array([-np.pi / 2, 0.0])
N_TRANSIENT, N_SAMPLES = 300, 100


def plain_rhs(gamma, omega0=3 * math.pi, beta=0.75 * math.pi, omega=2 * math.pi):
    """The usual approach: the equation of motion typed as a plain Python function."""
    w2 = omega0 * omega0
    sin, cos = math.sin, math.cos

    def rhs(t, y):
        return [y[1], -2 * beta * y[1] - w2 * sin(y[0]) + gamma * w2 * cos(omega * t)]

    return rhs


def baseline(gamma, t_eval, rtol=1e-9, atol=1e-9):
    sol = solve_ivp(plain_rhs(gamma), (0.0, t_eval[-1]), Y0, method="DOP853", t_eval=t_eval, rtol=rtol,
                    atol=atol)
    return sol.y


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="number of drive strengths (default 1000)")
    ap.add_argument("--subset", type=int, default=20, help="gammas on which the loops are timed (default 20)")
    args = ap.parse_args(argv)

    gammas = np.linspace(1.03, 1.10, args.n)
    t_eval = DrivenDampedPendulum().stroboscopic_times(N_TRANSIENT, N_SAMPLES)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"numba enabled: {_compiled.numba_enabled()}; {os.cpu_count()} cores; load average {load:.1f}; "
          f"Python {platform.python_version()}")

    bifurcation_diagram(gammas[:2], Y0, 2, 2)  # compile (or load from the cache) outside the timing
    t0 = time.perf_counter()
    fast = bifurcation_diagram(gammas, Y0, N_TRANSIENT, N_SAMPLES)
    t_fast = time.perf_counter() - t0

    t0 = time.perf_counter()
    numpy_path = bifurcation_diagram(gammas, Y0, N_TRANSIENT, N_SAMPLES, compiled=False)
    t_numpy = time.perf_counter() - t0
    # on the period-1 orbits below the first doubling (gamma < 1.066); on chaotic orbits the two
    # paths' different round-off (sums in another order) grows exponentially, as it must
    regular = gammas < 1.066
    numpy_diff = float(np.abs(numpy_path[regular] - fast[regular]).max())

    idx = np.unique(np.linspace(0, args.n - 1, args.subset).round().astype(int))
    t0 = time.perf_counter()
    base = [baseline(gammas[i], t_eval) for i in idx]
    t_base_sub = time.perf_counter() - t0
    t_base = t_base_sub * args.n / idx.size

    pend = DrivenDampedPendulum()
    pend.with_gamma(gammas[0]).stroboscopic(Y0, 1, 1)
    t0 = time.perf_counter()
    adaptive = [pend.with_gamma(gammas[i]).stroboscopic(Y0, N_TRANSIENT, N_SAMPLES) for i in idx]
    t_adapt = (time.perf_counter() - t0) * args.n / idx.size

    # same values as the baseline on the subset (periodic and chaotic orbits alike)
    periodic_check = {}
    for g in (1.06, 1.078):
        tight = baseline(g, t_eval, rtol=1e-12, atol=1e-12)
        f = bifurcation_diagram([g], Y0, N_TRANSIENT, N_SAMPLES)[0]
        b = baseline(g, t_eval)
        a = pend.with_gamma(g).stroboscopic(Y0, N_TRANSIENT, N_SAMPLES)
        periodic_check[str(g)] = dict(fast=float(np.abs(f - tight).max()), baseline=float(np.abs(b - tight).max()),
                                      adaptive=float(np.abs(a - tight).max()))

    rows = [
        ("bifurcation diagram, compiled ensemble (measured on all gammas)", t_fast),
        ("the same ensemble on the numpy path (no numba, as in the browser), all gammas", t_numpy),
        (f"solve_ivp loop, plain-Python rhs (timed on {idx.size} gammas, scaled)", t_base),
        (f"package adaptive path, one stroboscopic() per gamma (timed on {idx.size}, scaled)", t_adapt),
    ]
    print(f"\n{args.n} drive strengths x ({N_TRANSIENT} transient + {N_SAMPLES} sampled) drive periods")
    for name, t in rows:
        print(f"  {name:<82s} {t:9.2f} s")
    print(f"  ratio solve_ivp loop / compiled ensemble: {t_base / t_fast:.0f}x (goal >= 50x)")
    print(f"  ratio adaptive path / compiled ensemble:  {t_adapt / t_fast:.1f}x")
    print(f"  numpy path vs compiled path on the period-1 orbits (gamma < 1.066): max difference {numpy_diff:.1e}")
    for g, d in periodic_check.items():
        print(f"  gamma = {g}: max |samples - tight reference|: ensemble {d['fast']:.1e}, "
              f"solve_ivp loop {d['baseline']:.1e}, adaptive {d['adaptive']:.1e} (goal <= 1e-6)")
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "driven.json").write_text(json.dumps(dict(
        n_gammas=args.n, n_transient=N_TRANSIENT, n_samples=N_SAMPLES, subset=int(idx.size), fast_s=t_fast,
        solve_ivp_loop_s_scaled=t_base, numpy_s=t_numpy, numpy_vs_compiled=numpy_diff, adaptive_s_scaled=t_adapt, ratio=t_base / t_fast,
        accuracy=periodic_check, numba=_compiled.numba_enabled(), cpu_count=os.cpu_count(), load_average=load), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
