"""One-sided constraints that let go: the switching logic of :meth:`NumericLagrangianSystem.simulate`.

A one-sided constraint ``g_k(q, t) >= 0`` (:attr:`LagrangianSystem.unilateral`) acts like an
equation ``g_k = 0`` while its multiplier ``lambda_k`` is positive (``dg_k/dq`` points into the
allowed region, so ``lambda_k dg_k/dq`` pushes). The motion is integrated with every active
constraint as an equation and a terminal event on each active one-sided ``lambda_k`` (the exact
multiplier, without the Baumgarte terms) crossing zero downwards; at that instant the constraint
is released: the motion goes on as that of the same Lagrangian without it (its own
:class:`LagrangianSystem` and numeric code, built once and cached per set of active
constraints). A released constraint never re-engages: if the free motion reaches ``g_k = 0``
again (the particle falls back onto the sphere, the slack string tightens) an impact would
follow, which is not modelled, so the trajectory stops there and the instant is recorded.

Private module (no public names); :mod:`mechanics.lagrangian` calls :func:`simulate_unilateral`
and :func:`multipliers_with_releases`.
"""

from __future__ import annotations

import weakref

import numpy as np
import sympy as sp

from ._validation import time_span as _check_span
from .integrate import Trajectory

#: Depth (relative to ``1 + |q|``) by which the free motion must enter the forbidden region of
#: a released constraint before the contact counts; the contact time is then refined to
#: ``g = 0``. It keeps round-off at the release point (where ``g = g' = g'' = 0``) from counting
#: as a contact.
CONTACT_DEPTH = 1e-8

#: Largest step of the free motion, as a fraction of the time span (unless ``max_step`` is given),
#: so that a brief excursion into the forbidden region is not stepped over.
FREE_MAX_STEP = 0.02

_REDUCED = weakref.WeakKeyDictionary()  # LagrangianSystem -> {kept indices: LagrangianSystem}
_REDUCED_NUMERIC = weakref.WeakKeyDictionary()  # NumericLagrangianSystem -> {kept: numeric system}


def reduced_system(system, kept: tuple):
    """``system`` with only the constraints ``kept`` (indices into ``system.multipliers``: the
    holonomic constraints ``system.constraints`` first, then the velocity constraints).

    The same Lagrangian, dissipation and forces; the kept one-sided constraints stay one-sided.
    Built once per set and cached while ``system`` lives.
    """
    if kept == tuple(range(len(system.multipliers))):
        return system
    cache = _REDUCED.setdefault(system, {})
    if kept not in cache:
        mh = len(system.constraints)
        constraints = [sp.Ge(system.constraints[j], 0, evaluate=False) if j in system.unilateral
                       else system.constraints[j] for j in kept if j < mh]
        velocity = [system.velocity_constraints[j - mh] for j in kept if j >= mh]
        cache[kept] = type(system)(system.L, system.coordinates, system.t, constraints=constraints,
                                   velocity_constraints=velocity,
                                   dissipation=system.dissipation, forces=system.forces or None)
    return cache[kept]


def reduced_numeric(numeric, kept: tuple):
    """The numeric system of :func:`reduced_system` with ``numeric``'s parameter values (cached)."""
    if kept == tuple(range(numeric.m)):
        return numeric
    cache = _REDUCED_NUMERIC.setdefault(numeric, {})
    if kept not in cache:
        sub = reduced_system(numeric.system, kept)
        names = {str(p) for p in sub.parameters}
        values = {k: v for k, v in numeric.parameter_values.items() if k in names}
        cache[kept] = type(numeric)(sub, values, baumgarte=numeric.baumgarte,
                                    _reference="numpy" if numeric._numpy_reference else "plain")
    return cache[kept]


def _release_event(sub, j):
    """Terminal event: the exact multiplier ``lambda_j`` of ``sub`` crossing zero downwards."""
    n = sub.n

    def event(t, y):
        if np.ndim(y) == 2:
            return sub.multiplier_values(np.asarray(t, dtype=float), y)[j]
        return sub._solve(t, np.asarray(y, dtype=float), exact=True)[n + j]

    event.terminal = True
    event.direction = -1
    return event


def _contact_event(numeric, k, depth):
    """Terminal event: ``g_k + depth`` crossing zero downwards (the free motion entering ``g_k < 0``)."""

    def event(t, y):
        g = numeric.constraint_residual(np.asarray(t, dtype=float), y)[0]
        return g[k] + depth

    event.terminal = True
    event.direction = -1
    return event


def _approach_event(numeric, k):
    """Non-terminal event: ``g_k'`` crossing zero upwards, a minimum of ``g_k`` along the free motion."""

    def event(t, y):
        gd = numeric.constraint_residual(np.asarray(t, dtype=float), y)[1]
        return gd[k]

    event.terminal = False
    event.direction = 1
    return event


def _tolerances(numeric, y):
    n = numeric.n
    return 1e-10 * (1.0 + np.abs(y[:n]).max()), 1e-10 * (1.0 + np.abs(y[n:]).max())


def _initial_active(numeric, t0, y0) -> list:
    """Indices of the constraints active at the start (ValueError for a state that is not allowed)."""
    system = numeric.system
    g, gd = numeric.constraint_residual(np.array(t0), y0)
    tol_g, tol_gd = _tolerances(numeric, y0)
    active = []
    mh = len(system.constraints)
    for k in range(mh, numeric.m):  # velocity constraints: always equations
        if abs(gd[k]) > tol_gd:
            raise ValueError(
                f"y0 violates the constraints: velocity constraint {k - mh + 1}, "
                f"{system.velocity_constraints[k - mh]} = 0, has the residual a.q' + b = {gd[k]:.3g} "
                f"(allowed {tol_gd:.1e}); start on the constraint surface "
                "(NumericLagrangianSystem.consistent_state projects a state)")
    for k in range(numeric.m):
        if k >= mh:
            active.append(k)
            continue
        expr = system.constraints[k]
        if k not in system.unilateral:
            if abs(g[k]) > tol_g or abs(gd[k]) > tol_gd:
                raise ValueError(
                    f"y0 violates the constraints: constraint {k + 1}, {expr} = 0, has the residual "
                    f"g = {g[k]:.3g}, dg/dt = {gd[k]:.3g} (allowed {tol_g:.1e}, {tol_gd:.1e}); start on "
                    "the constraint surface (NumericLagrangianSystem.consistent_state projects a state)")
            active.append(k)
        elif g[k] < -tol_g:
            raise ValueError(
                f"y0 lies in the forbidden region of the one-sided constraint {k + 1}, {expr} >= 0: "
                f"g = {g[k]:.4g} < 0 at t0 = {t0:g}")
        elif g[k] <= tol_g:
            if gd[k] < -tol_gd:
                raise ValueError(
                    f"y0 is on the surface of the one-sided constraint {k + 1}, {expr} >= 0, moving into "
                    f"its forbidden region (dg/dt = {gd[k]:.4g} < 0): that is an impact, which is not "
                    "modelled; start with dg/dt >= 0")
            if gd[k] <= tol_gd:
                active.append(k)
    return active


def _release_pulling(numeric, active, t, y, released):
    """Drop, one at a time, the active one-sided constraints whose multiplier is negative at ``(t, y)``."""
    uni = set(numeric.system.unilateral)
    while True:
        sub = reduced_numeric(numeric, tuple(active))
        if not sub.m:
            return active
        lam = sub.multiplier_values(np.array(t), y)
        pulling = [(lam[j], k) for j, k in enumerate(active) if k in uni and lam[j] < 0]
        if not pulling:
            return active
        k = min(pulling)[1]
        active = [j for j in active if j != k]
        released.append((float(t), k))


def simulate_unilateral(numeric, y0, t_span, t_eval, options) -> Trajectory:
    """:meth:`NumericLagrangianSystem.simulate` for a system with one-sided constraints.

    Returns one :class:`Trajectory` stitched from the segments between the switches, with
    ``info["released"]`` (list of ``(t, k)``), ``info["contact"]`` (``[]`` or ``[(t, k)]``),
    ``info["active"]`` (bool array ``(m, N)``: which constraints hold at each sample) and
    ``info["projected"] = True``.
    """
    if options.get("events") is not None:
        raise ValueError("events cannot be combined with one-sided constraints (simulate uses events "
                         "to find the releases); integrate numeric.rhs with mechanics.simulate instead")
    method = options.get("method", "DOP853")
    if isinstance(method, str) and method.lower().replace("_", "-") in ("gauss-legendre", "gauss-legendre-6",
                                                                        "gl6"):
        raise ValueError("method='gauss-legendre' cannot locate the release of a one-sided constraint "
                         "(it has no event location); use the default 'DOP853' or another solve_ivp method")
    (t0, t1), t_eval = _check_span(t_span, t_eval)
    if t1 < t0:
        raise ValueError(f"t_span = ({t0:g}, {t1:g}) runs backwards; a system with one-sided constraints "
                         "is integrated forwards in time only (t1 > t0)")
    y0 = np.asarray(y0, dtype=float)
    if not np.all(np.isfinite(y0)):
        raise ValueError("y0 must contain only finite numbers (no NaN or inf)")
    system = numeric.system
    uni = set(system.unilateral)
    released, contact = [], []
    ts, ys, masks = [], [], []
    nfev, compiled, method_name = 0, True, ""
    active = _release_pulling(numeric, _initial_active(numeric, t0, y0), t0, y0, released)
    t_start, y_start = t0, y0
    remaining = t_eval
    first = True
    while True:
        sub = reduced_numeric(numeric, tuple(active))
        if not first and sub.m:
            y_start = sub.consistent_state(y_start, t_start)
        events, labels = [], []
        for j, k in enumerate(active):
            if k in uni:
                events.append(_release_event(sub, j))
                labels.append(("released", k))
        depths = {}
        for k in sorted(uni - set(active)):
            n = numeric.n
            J = np.asarray(numeric._code.G(t_start, y_start[:n], numeric._params), dtype=float).reshape(numeric.m, n)
            depths[k] = CONTACT_DEPTH * (1.0 + np.abs(y_start[:n]).max()) * max(np.linalg.norm(J[k]), 1e-300)
            events.append(_contact_event(numeric, k, depths[k]))
            labels.append(("contact", k))
            events.append(_approach_event(numeric, k))
            labels.append(("approach", k))
        seg_eval = None
        if remaining is not None:
            seg_eval = remaining[remaining >= t_start] if first else remaining[remaining > t_start]
            keep_samples = seg_eval.size > 0
            if not keep_samples:
                seg_eval = None
        else:
            keep_samples = True
        opts = {key: v for key, v in options.items() if key != "events"}
        if depths and "max_step" not in options:
            opts["max_step"] = FREE_MAX_STEP * (t1 - t0)
        t_end = t1
        for _ in range(8):
            window = None if seg_eval is None else seg_eval[seg_eval <= t_end]
            traj = sub._simulate_active(y_start, (t_start, t_end), t_eval=window if window is None or window.size
                                        else None, events=events or None, **opts)
            if window is not None and not window.size:
                traj = Trajectory(t=np.empty(0), y=np.empty((2 * numeric.n, 0)), nfev=traj.nfev,
                                  method=traj.method, info=traj.info)
            nfev += traj.nfev
            compiled = compiled and bool(traj.info.get("compiled", False))
            method_name = method_name or traj.method
            t_events = traj.info.get("t_events", [])
            hits = [(float(te[0]), e) for e, te in enumerate(t_events) if len(te) and labels[e][0] != "approach"]
            # a dip into the forbidden region inside one step has a minimum of g_k there (g_k' = 0
            # upwards): if g_k < 0 at one, integrate again up to it, where the crossing is found
            missed = [float(te) for e, tes in enumerate(t_events) if labels[e][0] == "approach"
                      for te, ye in zip(tes, traj.info["y_events"][e])
                      if numeric.constraint_residual(np.array(te), np.asarray(ye))[0][labels[e][1]]
                      < -depths[labels[e][1]]]
            if missed and (not hits or min(missed) < min(hits)[0]):
                t_end = min(missed)
                continue
            break
        t_seg, y_seg = traj.t, traj.y
        if not first and t_eval is None and t_seg.size and t_seg[0] <= t_start:
            t_seg, y_seg = t_seg[1:], y_seg[:, 1:]  # the switch instant is the previous segment's last sample
        event = min(hits) if hits else None
        if event is not None and labels[event[1]][0] == "contact":
            k = labels[event[1]][1]
            y_hit = np.asarray(traj.info["y_events"][event[1]][0], dtype=float)
            t_c, y_c = _refine_contact(numeric, sub, k, event[0], y_hit)
            keep = t_seg <= t_c
            t_seg, y_seg = t_seg[keep], y_seg[:, keep]
            if t_eval is None:
                t_seg, y_seg = np.append(t_seg, t_c), np.column_stack([y_seg, y_c])
            contact.append((float(t_c), k))
        if keep_samples and t_seg.size:
            ts.append(t_seg)
            ys.append(y_seg)
            mask = np.zeros((numeric.m, t_seg.size), dtype=bool)
            mask[list(active)] = True
            masks.append(mask)
        if event is None or contact:
            break
        t_start = event[0]
        y_start = np.asarray(traj.info["y_events"][event[1]][0], dtype=float)
        if not t_start < t1:
            break
        k = labels[event[1]][1]
        active = [j for j in active if j != k]
        released.append((float(t_start), k))
        active = _release_pulling(numeric, active, t_start, y_start, released)
        first = False
    n_state = 2 * numeric.n
    t_out = np.concatenate(ts) if ts else np.empty(0)
    y_out = np.hstack(ys) if ys else np.empty((n_state, 0))
    active_out = np.hstack(masks) if masks else np.empty((numeric.m, 0), dtype=bool)
    info = {"compiled": compiled, "projected": True, "released": released, "contact": contact,
            "active": active_out}
    return Trajectory(t=t_out, y=y_out, nfev=nfev, method=method_name, info=info).named(**numeric._state_names)


def _refine_contact(numeric, sub, k, t, y):
    """Contact detected at ``(t, y)``, a little past ``g_k = 0``: the instant and state at ``g_k = 0``.

    One Newton step in time on ``g_k`` (its error is of the order of the square of the tiny
    detection depth) and a second-order Taylor step of the free motion of ``sub`` back to it.
    """
    n = numeric.n
    g, gd = numeric.constraint_residual(np.array(t), y)
    if not gd[k] < 0:
        return float(t), y
    dt = -g[k] / gd[k]
    a = np.asarray(sub._rhs_reference(t, y), dtype=float)[n:]
    yc = y.copy()
    yc[:n] = y[:n] + dt * y[n:] + 0.5 * dt * dt * a
    yc[n:] = y[n:] + dt * a
    return float(t + dt), yc


def multipliers_with_releases(numeric, trajectory) -> np.ndarray:
    """``lambda`` of ``numeric`` at the samples of a stitched trajectory, shape ``(m, N)``.

    Each sample is evaluated with the constraints that were active there
    (``trajectory.info["active"]``); a released constraint's multiplier is 0.
    """
    active = np.asarray(trajectory.info["active"], dtype=bool)
    N = trajectory.t.shape[0]
    if active.shape != (numeric.m, N):
        raise ValueError(f"trajectory.info['active'] has shape {active.shape}, expected ({numeric.m}, {N}): "
                         "the trajectory does not come from this system's simulate")
    out = np.zeros((numeric.m, N))
    patterns, inverse = np.unique(active.T, axis=0, return_inverse=True)
    inverse = np.asarray(inverse).reshape(-1)
    for p, pattern in enumerate(patterns):
        kept = tuple(int(k) for k in np.flatnonzero(pattern))
        if not kept:
            continue
        idx = np.flatnonzero(inverse == p)
        sub = reduced_numeric(numeric, kept)
        out[np.array(kept)[:, None], idx[None, :]] = sub.multiplier_values(trajectory.t[idx], trajectory.y[:, idx])
    return out
