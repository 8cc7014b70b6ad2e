"""Measuring chaos: Lyapunov exponents, separation of nearby orbits, Poincare sections, flip-time maps.

Every single-trajectory computation here goes through :func:`mechanics.integrate.simulate`
(so it uses the package's integrator and its fast path). :func:`flip_time_map` integrates a
whole grid of double pendulums at once with a vectorised fixed-step RK4.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite, finite_array, positive
from .integrate import stacked_rhs
from .integrate import simulate as _simulate

__all__ = [
    "largest_lyapunov",
    "lyapunov_history",
    "separation",
    "poincare_section",
    "flip_time_map",
    "ensemble_trajectories",
    "ensemble_lyapunov",
    "ensemble_poincare_section",
]


def _rhs_of(system_or_rhs):
    """Accept a system with ``.rhs`` or a plain callable ``rhs(t, y)``."""
    rhs = getattr(system_or_rhs, "rhs", system_or_rhs)
    if not callable(rhs):
        raise ValueError(f"rhs must be callable rhs(t, y) or a system with .rhs, got {system_or_rhs!r}")
    return rhs


def _pair_rhs(rhs, n: int):
    """Right-hand side of two copies of the system integrated together (state ``(y, y + dy)``).

    Compiled when ``rhs`` carries compiled code, so the pair runs in the compiled integrator.
    """
    return stacked_rhs(rhs, 2, n)


def lyapunov_history(rhs, y0, t_max, *, renormalize_every=1.0, d0=1e-8, direction=None, **options):
    """Running estimate of the largest Lyapunov exponent (Benettin two-trajectory method).

    A reference orbit from ``y0`` and a companion from ``y0 + d0 * u`` (``u`` a unit vector)
    are integrated together with :func:`mechanics.simulate`. Every ``renormalize_every``
    seconds their Euclidean distance ``d_k`` in state space is measured, ``log(d_k / d0)`` is
    accumulated and the companion is pulled back to distance ``d0`` along the current
    separation. The running estimate after ``k`` intervals is
    ``lambda_k = sum_j log(d_j / d0) / (k tau)``.

    Parameters
    ----------
    rhs : callable or system
        ``rhs(t, y)`` (or an object with ``.rhs``), state of shape ``(n,)``.
    y0 : array_like, shape (n,)
        Initial state of the reference orbit.
    t_max : float
        Total time, s (> 0).
    renormalize_every : float, default 1.0
        Renormalisation interval ``tau``, s (> 0). Short enough that the separation stays in the
        linear regime (``d0 exp(lambda tau) << 1``).
    d0 : float, default 1e-8
        Initial and renormalised separation (> 0), in the units of the state.
    direction : array_like, shape (n,), optional
        Initial separation direction (normalised here); default ``(1, ..., 1) / sqrt(n)``.
    **options
        Passed to :func:`mechanics.simulate` (``rtol``, ``atol``, ``method``...).

    Returns
    -------
    t : ndarray, shape (K,)
        Times ``k tau`` (the last one may be shorter so that ``t[-1] = t_max``).
    lam : ndarray, shape (K,)
        Running estimates in 1/s. For a regular (quasi-periodic) orbit the separation grows
        linearly, so ``lam ~ log(t) / t -> 0``; for a chaotic orbit it converges to ``lambda > 0``.

    Raises
    ------
    ValueError
        If ``rhs`` is not callable (nor has ``.rhs``), ``t_max``, ``renormalize_every`` or ``d0`` is not positive, or the separation vanishes.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import lyapunov_history
    >>> rhs = lambda t, y: np.array([y[1], -y[0]])  # a harmonic oscillator: regular, exponent 0
    >>> t, lam = lyapunov_history(rhs, [1.0, 0.0], 50.0, rtol=1e-10, atol=1e-12)
    >>> len(t), float(t[-1]), bool(abs(lam[-1]) < 1e-6)
    (50, 50.0, True)
    """
    rhs = _rhs_of(rhs)
    y0 = finite_array("y0", y0, ndim=1)
    t_max = positive("t_max", t_max)
    tau = positive("renormalize_every", renormalize_every)
    d0 = positive("d0", d0)
    n = y0.size
    u = np.ones(n) if direction is None else finite_array("direction", direction, shape=(n,))
    norm = np.linalg.norm(u)
    if norm == 0:
        raise ValueError("direction must be a non-zero vector")
    u = u / norm
    pair = _pair_rhs(rhs, n)
    Y = np.concatenate([y0, y0 + d0 * u])
    t, total = 0.0, 0.0
    times, lams = [], []
    while t < t_max * (1 - 1e-12):
        t1 = min(t + tau, t_max)
        traj = _simulate(pair, Y, (t, t1), t_eval=[t1], **options)
        Y = traj.y[:, -1]
        delta = Y[n:] - Y[:n]
        d = np.linalg.norm(delta)
        if d == 0:
            raise ValueError("the two orbits coincide (d = 0): choose another direction or a larger d0")
        total += np.log(d / d0)
        Y = np.concatenate([Y[:n], Y[:n] + delta * (d0 / d)])
        t = t1
        times.append(t)
        lams.append(total / t)
    return np.array(times), np.array(lams)


def largest_lyapunov(rhs, y0, t_max, *, renormalize_every=1.0, d0=1e-8, **options) -> float:
    """Largest Lyapunov exponent in 1/s, by Benettin's two-trajectory renormalisation.

    The finite-time estimate at ``t_max`` of :func:`lyapunov_history` (see there for the
    method, parameters and the convergence: ``~ log(t)/t -> 0`` for regular motion).
    Options (``direction``, ``rtol``, ``atol``, ``method``) are passed on.

    Parameters
    ----------
    rhs : callable or system
        ``rhs(t, y)`` (or an object with ``.rhs``).
    y0 : array_like, shape (n,)
        Initial state.
    t_max : float
        Total time, s (> 0).
    renormalize_every : float, default 1.0
        Renormalisation interval, s (> 0).
    d0 : float, default 1e-8
        Initial and renormalised separation (> 0).
    **options
        ``direction`` and the options of :func:`mechanics.simulate`.

    Returns
    -------
    float
        The estimate ``sum_k log(d_k / d0) / t_max``.

    Raises
    ------
    ValueError
        If ``rhs`` is not callable (nor has ``.rhs``), ``t_max``, ``renormalize_every`` or ``d0`` is not positive, or the separation vanishes.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import largest_lyapunov
    >>> # y' = A y with eigenvalues 0.5 and -1: the largest exponent is 0.5 1/s
    >>> rhs = lambda t, y: np.array([0.5 * y[0], -y[1]])
    >>> round(largest_lyapunov(rhs, [1.0, 1.0], 20.0, direction=[1.0, 0.0], rtol=1e-10, atol=1e-12), 4)
    0.5
    """
    _, lam = lyapunov_history(rhs, y0, t_max, renormalize_every=renormalize_every, d0=d0, **options)
    return float(lam[-1])


def separation(rhs, y0, dy0, t_eval, **options) -> np.ndarray:
    """Euclidean distance in state space between the orbits of ``y0`` and ``y0 + dy0``.

    No renormalisation: the distance saturates at the size of the accessible region.

    Parameters
    ----------
    rhs : callable or system
        ``rhs(t, y)`` or an object with ``.rhs``.
    y0, dy0 : array_like, shape (n,)
        Initial state and initial offset.
    t_eval : array_like, shape (N,)
        Increasing times (s); the integration runs from ``t_eval[0]`` to ``t_eval[-1]``.
    **options
        Passed to :func:`mechanics.simulate`.

    Returns
    -------
    ndarray, shape (N,)
        ``|y(t) - y'(t)|`` at ``t_eval``.

    Raises
    ------
    ValueError
        If ``rhs`` is not callable (nor has ``.rhs``) or the states or times are not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import separation
    >>> rhs = lambda t, y: np.array([y[1], -y[0]])  # a rotation of the phase plane keeps distances
    >>> np.round(separation(rhs, [1.0, 0.0], [1e-3, 0.0], np.linspace(0.0, 10.0, 3), rtol=1e-10, atol=1e-12), 8)
    array([0.001, 0.001, 0.001])
    """
    rhs = _rhs_of(rhs)
    y0 = finite_array("y0", y0, ndim=1)
    dy0 = finite_array("dy0", dy0, shape=y0.shape)
    t_eval = finite_array("t_eval", t_eval, ndim=1)
    if t_eval.size < 2:
        raise ValueError("t_eval must hold at least two times")
    n = y0.size
    traj = _simulate(_pair_rhs(rhs, n), np.concatenate([y0, y0 + dy0]), (t_eval[0], t_eval[-1]),
                     t_eval=t_eval, **options)
    return np.linalg.norm(traj.y[n:] - traj.y[:n], axis=0)


def poincare_section(system_or_rhs, y0, t_max, *, index=0, value=0.0, direction=+1, periodic=False,
                     return_times=False, **options):
    """States where an orbit crosses the surface ``y[index] = value`` in a given direction.

    Parameters
    ----------
    system_or_rhs : callable or system
        ``rhs(t, y)`` or an object with ``.rhs``.
    y0 : array_like, shape (n,)
        Initial state.
    t_max : float
        Integration time, s (> 0).
    index : int, default 0
        Which state component defines the surface.
    value : float, default 0.0
        The surface ``y[index] = value``.
    direction : {+1, -1, 0}, default +1
        Keep crossings with ``y[index]`` increasing (+1), decreasing (-1) or both (0).
    periodic : bool, default False
        Treat ``y[index]`` as an angle: the surface is ``y[index] = value (mod 2 pi)`` (the event
        ``sin(y[index] - value) = 0``, keeping the roots with ``cos(y[index] - value) > 0``).
        Use it for unwrapped angles, e.g. the double pendulum's section ``theta1 = 0, omega1 > 0``
        is ``index=0, value=0, direction=+1, periodic=True``.
    return_times : bool, default False
        Also return the crossing times.
    **options
        Passed to :func:`mechanics.simulate` (``rtol``, ``atol``, ...).

    Returns
    -------
    states : ndarray, shape (n_crossings, n)
        The state at each crossing (located by the solver's event root finding).
    times : ndarray, shape (n_crossings,)
        Only if ``return_times``.

    Raises
    ------
    ValueError
        If ``direction`` is not +1, -1 or 0, ``index`` is not a component of the state, or ``t_max``
        is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import poincare_section
    >>> rhs = lambda t, y: np.array([y[1], -y[0]])  # x = sin(t): upward through x = 0 at t = 0, 2 pi, ...
    >>> states, times = poincare_section(rhs, [0.0, 1.0], 13.0, return_times=True, rtol=1e-10, atol=1e-12)
    >>> np.round(states, 6) + 0.0, np.round(times / (2 * np.pi), 6)
    (array([[0., 1.],
           [0., 1.],
           [0., 1.]]), array([0., 1., 2.]))
    """
    rhs = _rhs_of(system_or_rhs)
    y0 = finite_array("y0", y0, ndim=1)
    t_max = positive("t_max", t_max)
    value = finite("value", value)
    if direction not in (-1, 0, 1):
        raise ValueError(f"direction must be +1, -1 or 0, got {direction!r}")
    if not (0 <= int(index) < y0.size) or int(index) != index:
        raise ValueError(f"index must be an integer in [0, {y0.size - 1}], got {index!r}")
    index = int(index)

    if periodic:
        def event(t, y):
            return np.sin(y[index] - value)
    else:
        def event(t, y):
            return y[index] - value
    event.direction = direction
    traj = _simulate(rhs, y0, (0.0, t_max), t_eval=[t_max], events=[event], **options)
    times = np.asarray(traj.info["t_events"][0], dtype=float)
    states = np.asarray(traj.info["y_events"][0], dtype=float).reshape(-1, y0.size)
    if periodic and len(times):
        keep = np.cos(states[:, index] - value) > 0
        times, states = times[keep], states[keep]
    return (states, times) if return_times else states


def _double_pendulum(pendulum):
    """``pendulum`` itself, or ``DoublePendulum()`` for None; ValueError for anything else."""
    from .pendulums import DoublePendulum

    if pendulum is None:
        return DoublePendulum()
    if not isinstance(pendulum, DoublePendulum):
        raise ValueError(f"pendulum must be a DoublePendulum, got {pendulum!r}")
    return pendulum


def _ensemble_states(y0) -> np.ndarray:
    """Initial states of an ensemble as a float array of shape (4, ...)."""
    y0 = finite_array("y0", y0)
    if y0.ndim == 0 or y0.shape[0] != 4:
        raise ValueError(f"y0 must have shape (4, ...), got {y0.shape}")
    return y0


def _rk4_step(q1, q2, w1, w2, h, p):
    """One classical RK4 step of size ``h`` for arrays of double-pendulum states (parameters ``p``)."""
    from .pendulums import double_pendulum_accelerations as acc

    k1a, k1b = acc(q1, q2, w1, w2, **p)
    v1, v2 = w1 + 0.5 * h * k1a, w2 + 0.5 * h * k1b
    k2a, k2b = acc(q1 + 0.5 * h * w1, q2 + 0.5 * h * w2, v1, v2, **p)
    u1, u2 = w1 + 0.5 * h * k2a, w2 + 0.5 * h * k2b
    k3a, k3b = acc(q1 + 0.5 * h * v1, q2 + 0.5 * h * v2, u1, u2, **p)
    r1, r2 = w1 + h * k3a, w2 + h * k3b
    k4a, k4b = acc(q1 + h * u1, q2 + h * u2, r1, r2, **p)
    return (q1 + h / 6 * (w1 + 2 * v1 + 2 * u1 + r1),
            q2 + h / 6 * (w2 + 2 * v2 + 2 * u2 + r2),
            w1 + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a),
            w2 + h / 6 * (k1b + 2 * k2b + 2 * k3b + k4b))


def ensemble_trajectories(y0, t_eval, pendulum=None, *, dt=0.005):
    """Many double-pendulum trajectories at once (vectorised fixed-step RK4), sampled at ``t_eval``.

    For scans over initial conditions (thousands of orbits in one numpy pass); single
    trajectories should use :meth:`~mechanics.DoublePendulum.simulate` (adaptive, tighter).

    Parameters
    ----------
    y0 : array_like, shape (4, ...)
        Initial states ``(theta1, theta2, omega1, omega2)``; trailing axes index the orbits.
    t_eval : array_like, shape (N,)
        Increasing sample times, s, starting at 0 (the start time).
    pendulum : DoublePendulum, optional
        Parameters (default ``DoublePendulum()``).
    dt : float, default 0.005
        Largest RK4 step, s; each interval between samples is split into equal steps ``<= dt``.

    Returns
    -------
    ndarray, shape (4, ..., N)
        States at ``t_eval``.

    Raises
    ------
    ValueError
        If ``y0`` does not have 4 rows or ``t_eval`` is not increasing from 0.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import DoublePendulum, ensemble_trajectories
    >>> y0 = np.array([[0.1, 0.2], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])  # two orbits
    >>> Y = ensemble_trajectories(y0, np.linspace(0.0, 2.0, 5))
    >>> Y.shape
    (4, 2, 5)
    >>> one = DoublePendulum().simulate(y0[:, 1], (0.0, 2.0), t_eval=np.linspace(0.0, 2.0, 5), rtol=1e-10, atol=1e-12)
    >>> bool(np.allclose(Y[:, 1], one.y, atol=1e-6))  # the same as the adaptive integrator
    True
    """
    pendulum = _double_pendulum(pendulum)
    y0 = _ensemble_states(y0)
    t_eval = finite_array("t_eval", t_eval, ndim=1)
    if t_eval.size == 0 or t_eval[0] != 0.0 or np.any(np.diff(t_eval) <= 0):
        raise ValueError("t_eval must be strictly increasing and start at 0")
    dt = positive("dt", dt)
    p = pendulum.parameters
    q1, q2, w1, w2 = (np.array(c, dtype=float) for c in y0)
    out = np.empty(y0.shape + (t_eval.size,))
    out[..., 0] = y0
    for k in range(1, t_eval.size):
        span = t_eval[k] - t_eval[k - 1]
        m = max(1, int(np.ceil(span / dt - 1e-9)))
        h = span / m
        for _ in range(m):
            q1, q2, w1, w2 = _rk4_step(q1, q2, w1, w2, h, p)
        out[0, ..., k], out[1, ..., k], out[2, ..., k], out[3, ..., k] = q1, q2, w1, w2
    return out


def ensemble_lyapunov(y0, t_max, pendulum=None, *, renormalize_every=1.0, d0=1e-8, dt=0.01):
    """Largest Lyapunov exponents of many double-pendulum orbits at once (vectorised Benettin).

    The same two-trajectory renormalisation as :func:`lyapunov_history` (companion at distance
    ``d0`` along ``(1, 1, 1, 1)/2``, renormalised every ``renormalize_every`` s), with all reference
    and companion orbits advanced together by the fixed-step RK4 of :func:`ensemble_trajectories`.
    Meant for scans (exponent against energy or initial rate); single values should use
    :func:`largest_lyapunov`, which uses the adaptive integrator.

    Parameters
    ----------
    y0 : array_like, shape (4, ...)
        Initial states ``(theta1, theta2, omega1, omega2)``; trailing axes index the orbits.
    t_max : float
        Total time, s (> 0); rounded to a whole number of renormalisation intervals.
    pendulum : DoublePendulum, optional
        Parameters (default ``DoublePendulum()``).
    renormalize_every, d0 : float
        As in :func:`lyapunov_history`.
    dt : float, default 0.01
        Largest RK4 step, s.

    Returns
    -------
    ndarray, shape ``y0.shape[1:]``
        Finite-time estimates at ``t_max``, in 1/s.

    Raises
    ------
    ValueError
        If ``y0`` does not have 4 rows, or ``t_max``, ``renormalize_every``, ``d0`` or ``dt`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import ensemble_lyapunov
    >>> y0 = np.array([[0.05, 2.5], [0.05, 2.5], [0.0, 0.0], [0.0, 0.0]])  # small swings; high release
    >>> lam = ensemble_lyapunov(y0, 50.0)
    >>> bool(lam[0] < 0.2 < lam[1])  # regular versus chaotic
    True
    """
    pendulum = _double_pendulum(pendulum)
    y0 = _ensemble_states(y0)
    t_max = positive("t_max", t_max)
    tau = positive("renormalize_every", renormalize_every)
    d0 = positive("d0", d0)
    dt = positive("dt", dt)
    p = pendulum.parameters
    n_int = max(1, int(round(t_max / tau)))
    m = max(1, int(np.ceil(tau / dt - 1e-9)))
    h = tau / m
    shape = y0.shape[1:]
    ref = y0.reshape(4, -1)
    n = ref.shape[1]
    # reference orbits and companions side by side in one array: one RK4 call per step
    Z = [np.concatenate([ref[i], ref[i] + d0 / 2]) for i in range(4)]
    total = np.zeros(n)
    for _ in range(n_int):
        for _ in range(m):
            Z = list(_rk4_step(*Z, h, p))
        delta = [z[n:] - z[:n] for z in Z]
        d = np.sqrt(sum(x * x for x in delta))
        total += np.log(d / d0)
        Z = [np.concatenate([z[:n], z[:n] + x * (d0 / d)]) for z, x in zip(Z, delta)]
    return (total / (n_int * tau)).reshape(shape)


def _hermite_crossing(a, b, h, p):
    """States where theta1 = 0 (mod 2 pi) inside RK4 steps from states ``a`` to ``b`` (lists of 4 arrays)."""
    from .pendulums import double_pendulum_accelerations as acc

    da = [a[2], a[3], *acc(*a, **p)]
    db = [b[2], b[3], *acc(*b, **p)]

    def herm(i, f, deriv=False):
        y0, y1, m0, m1 = a[i], b[i], h * da[i], h * db[i]
        if deriv:
            return ((6 * f * f - 6 * f) * y0 + (3 * f * f - 4 * f + 1) * m0 + (-6 * f * f + 6 * f) * y1
                    + (3 * f * f - 2 * f) * m1)
        f2, f3 = f * f, f * f * f
        return ((2 * f3 - 3 * f2 + 1) * y0 + (f3 - 2 * f2 + f) * m0 + (-2 * f3 + 3 * f2) * y1 + (f3 - f2) * m1)

    target = 2 * np.pi * np.round(b[0] / (2 * np.pi))
    f = np.clip((target - a[0]) / (b[0] - a[0]), 0.0, 1.0)
    for _ in range(3):                                        # Newton on theta1(f) = target
        f = np.clip(f - (herm(0, f) - target) / herm(0, f, deriv=True), 0.0, 1.0)
    return np.array([herm(i, f) for i in range(4)])


def ensemble_poincare_section(y0, t_max, pendulum=None, *, dt=0.01):
    """Crossings of the section ``theta1 = 0 (mod 2 pi)``, ``omega1 > 0`` for many double-pendulum orbits.

    The orbits are advanced together by the fixed-step RK4 of :func:`ensemble_trajectories`; a
    crossing is detected when ``sin(theta1)`` changes sign from negative to non-negative with
    ``cos(theta1) > 0`` within a step, and the state there is located on the cubic Hermite
    interpolant of the step (positions and rates with their derivatives at both ends; the time by
    Newton's method on ``theta1``), error ~ ``dt^4``. For single orbits with event-located
    crossings use :func:`poincare_section` (``index=0, periodic=True``).

    Parameters
    ----------
    y0 : array_like, shape (4, n_orbits)
        Initial states ``(theta1, theta2, omega1, omega2)``.
    t_max : float
        Integration time, s (> 0).
    pendulum : DoublePendulum, optional
        Parameters (default ``DoublePendulum()``).
    dt : float, default 0.01
        RK4 step, s.

    Returns
    -------
    orbit : ndarray of int, shape (K,)
        Which orbit (column of ``y0``) each crossing belongs to.
    states : ndarray, shape (4, K)
        The states at the crossings, in time order within each orbit.

    Raises
    ------
    ValueError
        If ``y0`` does not have shape ``(4, n_orbits)``, or ``t_max`` or ``dt`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import ensemble_poincare_section
    >>> y0 = np.array([[0.0, 0.0], [0.1, 0.2], [0.5, 0.5], [0.0, 0.0]])
    >>> orbit, states = ensemble_poincare_section(y0, 20.0)
    >>> sorted(set(orbit.tolist())), states.shape[0]
    ([0, 1], 4)
    >>> bool(np.all(np.abs(np.sin(states[0])) < 1e-6) and np.all(states[2] > 0))  # on theta1 = 0, omega1 > 0
    True
    """
    pendulum = _double_pendulum(pendulum)
    y0 = _ensemble_states(y0)
    if y0.ndim != 2:
        raise ValueError(f"y0 must have shape (4, n_orbits), got {y0.shape}")
    t_max = positive("t_max", t_max)
    dt = positive("dt", dt)
    p = pendulum.parameters
    Z = [np.array(c, dtype=float) for c in y0]
    n_steps = max(1, int(np.ceil(t_max / dt - 1e-9)))
    h = t_max / n_steps
    orbits, found = [], []
    s_old = np.sin(Z[0])
    for _ in range(n_steps):
        new = list(_rk4_step(*Z, h, p))
        s_new = np.sin(new[0])
        hit = np.flatnonzero((s_old < 0) & (s_new >= 0) & (np.cos(new[0]) > 0))
        if hit.size:
            found.append(_hermite_crossing([z[hit] for z in Z], [z[hit] for z in new], h, p))
            orbits.append(hit)
        Z, s_old = new, s_new
    if not found:
        return np.zeros(0, dtype=int), np.zeros((4, 0))
    orbit = np.concatenate(orbits)
    states = np.concatenate(found, axis=1)
    order = np.argsort(orbit, kind="stable")
    return orbit[order], states[:, order]


def flip_time_map(theta1, theta2, t_max, pendulum=None, *, dt=0.01):
    """First time an arm of a double pendulum released from rest flips over, on a grid of angles.

    For every pair ``(theta1, theta2)`` (broadcast together) the pendulum starts at rest; the
    result is the first time at which ``|theta1|`` or ``|theta2|`` exceeds ``pi`` (an arm passes
    the upright position), ``numpy.inf`` if that does not happen before ``t_max``, and ``0.0``
    where an initial angle already has ``|theta_i| > pi``.

    Method: classical fixed-step RK4 per point, stopped at the first flip; the flip time is
    located inside the step by linear interpolation of ``|theta_i| - pi``. With numba (the
    default) each point is integrated by a compiled kernel in parallel over the grid, on the
    pendulum's compiled right-hand side (:mod:`mechanics._compiled`); without it (or with
    ``MECHANICS_DISABLE_NUMBA=1``) the same RK4 runs on the whole grid at once in numpy, with the
    vectorised accelerations :func:`mechanics.pendulums.double_pendulum_accelerations`, points
    that have flipped being dropped from the active set. Step: ``dt = 0.01 s`` is ~1/200 of the
    small-oscillation period of the unit pendulum (2.1 s) and gives local errors ~1e-9; on a
    100 x 100 grid over 10 s the flip/no-flip classification agrees with a run at ``dt/4`` at
    more than 99.5% of the points (the disagreements sit on the fractal boundary, where any
    finite precision decides), and flip times agree to ~1e-3 s elsewhere. Points whose energy is
    below :meth:`~mechanics.DoublePendulum.flip_energy_threshold` can never flip; they are set to
    ``inf`` without integration.

    Parameters
    ----------
    theta1, theta2 : array_like
        Initial angles in rad (from the downward vertical), broadcast to a common shape.
    t_max : float
        Time limit, s (> 0).
    pendulum : DoublePendulum, optional
        Parameters (default ``DoublePendulum()``: unit masses and lengths, g = 9.81).
    dt : float, default 0.01
        RK4 step, s (> 0).

    Returns
    -------
    ndarray
        Flip times in s, of the broadcast shape of ``theta1`` and ``theta2``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import flip_time_map
    >>> # from rest at small angles the arms never flip; from near the top the second flips at once
    >>> np.round(flip_time_map(np.array([0.3, 3.0]), np.array([0.3, 3.0]), 5.0), 2)
    array([ inf, 0.56])
    """
    th1 = finite_array("theta1", theta1)
    th2 = finite_array("theta2", theta2)
    t_max = positive("t_max", t_max)
    dt = positive("dt", dt)
    pendulum = _double_pendulum(pendulum)
    th1, th2 = np.broadcast_arrays(th1, th2)
    shape = th1.shape
    a = th1.ravel().astype(float)
    b = th2.ravel().astype(float)
    out = np.full(a.size, np.inf)
    out[(np.abs(a) > np.pi) | (np.abs(b) > np.pi)] = 0.0
    thr = pendulum.flip_energy_threshold()
    can_flip = pendulum.potential_energy(a, b) >= thr - 1e-12 * (1.0 + abs(thr))
    active = np.flatnonzero(np.isinf(out) & can_flip)
    # Fast path: the same RK4 and flip test per point, compiled (numba, parallel over points),
    # on the pendulum's compiled right-hand side; the numpy loop below is the reference path.
    from ._compiled import flip_times, numba_enabled
    f = pendulum.numeric.rhs.compiled if numba_enabled() else None
    if f is not None:
        out[active] = flip_times(f, a[active], b[active], t_max, dt, pendulum.numeric.rhs.params)
        return out.reshape(shape)
    p = pendulum.parameters
    q1, q2 = a[active].copy(), b[active].copy()
    w1, w2 = np.zeros_like(q1), np.zeros_like(q2)

    n_steps = int(np.ceil(t_max / dt - 1e-9))
    t = 0.0
    for _ in range(n_steps):
        if active.size == 0:
            break
        h = min(dt, t_max - t)
        n1, n2, w1, w2 = _rk4_step(q1, q2, w1, w2, h, p)
        f1_old, f2_old = np.abs(q1) - np.pi, np.abs(q2) - np.pi
        f1, f2 = np.abs(n1) - np.pi, np.abs(n2) - np.pi
        q1, q2 = n1, n2
        flipped = (f1 > 0) | (f2 > 0)
        if np.any(flipped):
            with np.errstate(divide="ignore", invalid="ignore"):
                s1 = np.where(f1 > 0, -f1_old / (f1 - f1_old), np.inf)
                s2 = np.where(f2 > 0, -f2_old / (f2 - f2_old), np.inf)
            frac = np.clip(np.minimum(s1, s2), 0.0, 1.0)
            out[active[flipped]] = t + h * frac[flipped]
            keep = ~flipped
            active = active[keep]
            q1, q2, w1, w2 = q1[keep], q2[keep], w1[keep], w2[keep]
        t += h
    return out.reshape(shape)
