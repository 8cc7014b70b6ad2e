"""Floquet theory: the stability of periodic orbits of driven (time-periodic) systems.

A state ``y0`` on a periodic orbit of period ``T`` of ``y' = f(t, y)`` returns to itself after one
period, ``F(y0) = y0``, where ``F`` is the flow map (the stroboscopic map) from ``t0`` to ``t0 + T``.
Its Jacobian, the *monodromy matrix* ``Phi = dF/dy0``, maps a small deviation at ``t0`` to the
deviation one period later; its eigenvalues ``rho``, the *Floquet multipliers*, decide the orbit's
linear stability: stable when every ``|rho| < 1``, unstable when one ``|rho| > 1``. For a system whose
flow preserves phase-space volume (no damping: Hamiltonian, Hill's and Mathieu's equation)
``det Phi = 1``; with linear damping ``2 beta`` in every coordinate ``det Phi = exp(-2 beta T n)``
(Liouville's formula, ``det Phi = exp(int tr(df/dy) dt)``). An equilibrium of a driven system is a
periodic orbit of every period of the drive. (The symbols are the book's: the chapter "Stability of motion"
writes the monodromy matrix ``Phi`` and the multipliers ``rho``.)

A multiplier leaving the unit circle through ``-1`` is a *period doubling*: the orbit loses its
stability to an orbit of twice the period. :func:`doubling_threshold` locates that crossing by
bisection on a drive strength, following the orbit with :func:`periodic_orbit` (Newton's method
on the stroboscopic map).

How the monodromy matrix is computed: by central finite differences of the flow map, not by the
variational equations. The ``2 n`` perturbed copies of the state (and the unperturbed one) are
integrated together, as one stacked system in one call of :func:`mechanics.simulate`, so all
copies share the same adaptive steps: the differences are then those of one smooth numerical map
(no step-size noise), and for a linear system they are exact up to the integration error. A
system of the package whose ``rhs`` carries compiled code runs in the compiled integrator.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from ._validation import finite, finite_array, positive
from .integrate import simulate as _simulate
from .integrate import stacked_rhs

__all__ = ["monodromy", "floquet_multipliers", "periodic_orbit", "doubling_threshold"]

#: Compiled stacked kernels, one per compiled base function (see :func:`_stacked_rhs`).
_STACKED_KERNELS: dict = {}


def _rhs_of(system_or_rhs, name="rhs"):
    """A system with ``.rhs`` or a plain callable ``rhs(t, y)`` -> the callable."""
    rhs = getattr(system_or_rhs, "rhs", system_or_rhs)
    if not callable(rhs):
        raise ValueError(f"{name} must be a callable rhs(t, y) or a system with .rhs, got {system_or_rhs!r}")
    return rhs


def _count(name, value, minimum):
    try:
        ok = not isinstance(value, bool) and int(value) == value
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _stacked_rhs(rhs, copies: int, n: int):
    """``copies`` stacked copies of ``rhs`` (compiled when ``rhs`` carries a hand-written kernel).

    :func:`mechanics.integrate.stacked_rhs` compiles a new kernel for every right-hand side whose
    code is not generated; the bisection of :func:`doubling_threshold` makes a new system per drive
    strength, so here one kernel per base function is compiled and kept, with the copy count passed
    in the parameter vector (``p = (params..., n)``).
    """
    from . import _compiled
    if getattr(rhs, "_code_factory", None) is not None or not isinstance(rhs, _compiled.CompiledRHS):
        return stacked_rhs(rhs, copies, n)     # generated code (disk-cached stack) or plain Python
    try:
        base = rhs.compiled if _compiled.numba_enabled() else None
    except Exception:                          # a broken build: the reference path
        base = None
    if base is None:                           # numba off: the reference path
        return stacked_rhs(rhs, copies, n)
    kern = _STACKED_KERNELS.get(base)
    if kern is None:
        def stacked(t, y, out, p):
            m = int(p[p.shape[0] - 1])
            q = p[:p.shape[0] - 1]
            for c in range(y.shape[0] // m):
                base(t, y[c * m:(c + 1) * m], out[c * m:(c + 1) * m], q)
        kern = _compiled._numba().njit(_compiled.rhs_signature(), error_model="numpy")(stacked)
        _STACKED_KERNELS[base] = kern

    def reference(t, Y):
        Y = np.asarray(Y, dtype=float)
        return np.concatenate([np.asarray(rhs(t, Y[c * n:(c + 1) * n]), dtype=float) for c in range(copies)])

    params = np.append(np.asarray(getattr(rhs, "params", np.empty(0)), dtype=float), float(n))
    return _compiled.CompiledRHS(reference, lambda: kern, params=params)


def _flow_and_monodromy(rhs, y0, t0, period, eps, rtol, atol):
    """``(F(y0), Phi)``: the state one period later and the monodromy matrix (central differences)."""
    n = y0.size
    h = eps * np.maximum(1.0, np.abs(y0))
    Y = np.tile(y0, 2 * n + 1)
    for j in range(n):
        Y[(1 + j) * n + j] += h[j]
        Y[(1 + n + j) * n + j] -= h[j]
    stacked = _stacked_rhs(rhs, 2 * n + 1, n)
    atol = min(atol, rtol * float(h.min()))   # resolve the perturbations, not only the states
    tr = _simulate(stacked, Y, (t0, t0 + period), t_eval=[t0 + period], rtol=rtol, atol=atol)
    end = tr.y[:, -1].reshape(2 * n + 1, n)
    M = ((end[1:n + 1] - end[n + 1:]) / (2 * h[:, None])).T
    return end[0], M


def _check(rhs, y0, period, t0, eps, rtol, atol):
    rhs = _rhs_of(rhs)
    y0 = finite_array("y0", y0, ndim=1)
    if y0.size == 0:
        raise ValueError("y0 must hold at least one component")
    period = positive("period", period)
    t0 = finite("t0", t0)
    f0 = np.asarray(rhs(t0, y0), dtype=float)      # one evaluation: a clear error for a wrong-sized rhs
    if f0.shape != y0.shape:
        raise ValueError(f"rhs(t0, y0) must return dy/dt of the shape of y0, {y0.shape}, got shape {f0.shape}")
    eps = positive("eps", eps)
    if eps >= 0.1:
        raise ValueError(f"eps must be a small relative step (< 0.1), got {eps!r}")
    return rhs, y0, period, t0, eps, positive("rtol", rtol), positive("atol", atol)


def monodromy(rhs, y0, period, *, t0=0.0, eps=1e-6, rtol=1e-11, atol=1e-12) -> np.ndarray:
    """The monodromy matrix (state-transition matrix over one period) of the orbit through ``y0``.

    ``Phi[i, j] = d y_i(t0 + period) / d y_j(t0)``, computed by central finite differences of the flow
    map (not from the variational equations): the ``2 n`` states ``y0 +- h_j e_j``, with
    ``h_j = eps max(1, |y0_j|)``, are integrated together with ``y0`` as one stacked system by
    :func:`mechanics.simulate` (DOP853, the same adaptive steps for every copy, absolute tolerance
    ``min(atol, rtol min_j h_j)`` so that the perturbations are resolved; compiled when ``rhs``
    carries compiled code). For a linear system the differences are exact up to the
    integration error; otherwise their error is of order ``eps^2``.

    Parameters
    ----------
    rhs : callable or system
        ``rhs(t, y) -> dy/dt`` (time in s), or any system of the package with an ``.rhs`` (its state
        order, e.g. ``(q, q')``).
    y0 : array_like, shape (n,)
        The state at ``t0``. For the matrix to be the monodromy of a periodic orbit (and its
        eigenvalues the Floquet multipliers), ``y0`` lies on an orbit of period ``period`` (see
        :func:`periodic_orbit`); an equilibrium of a system driven with period ``period`` counts.
    period : float
        The orbit's period in s (> 0): for a driven system a whole number of drive periods.
    t0 : float, default 0
        The time ``y0`` belongs to, s (the drive's phase matters).
    eps : float, default 1e-6
        Relative finite-difference step (0 < eps < 0.1).
    rtol, atol : float, default 1e-11, 1e-12
        Tolerances of the integration.

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    ValueError
        If ``rhs`` is not callable or ``rhs(t0, y0)`` does not have the shape of ``y0``, ``y0`` is not a finite vector, ``period``, ``eps``, ``rtol`` or
        ``atol`` is not positive (or ``eps >= 0.1``), or ``t0`` is not finite.

    Examples
    --------
    The harmonic oscillator ``x'' = -x`` over a quarter period rotates the phase plane by
    ``-pi/2``; over a full period ``Phi`` is the identity:

    >>> import numpy as np
    >>> from mechanics.floquet import monodromy
    >>> osc = lambda t, y: np.array([y[1], -y[0]])
    >>> np.round(monodromy(osc, [0.0, 0.0], np.pi / 2), 8) + 0.0
    array([[ 0.,  1.],
           [-1.,  0.]])
    >>> bool(np.allclose(monodromy(osc, [0.3, 0.0], 2 * np.pi), np.eye(2), atol=1e-8))
    True
    """
    rhs, y0, period, t0, eps, rtol, atol = _check(rhs, y0, period, t0, eps, rtol, atol)
    return _flow_and_monodromy(rhs, y0, t0, period, eps, rtol, atol)[1]


def floquet_multipliers(rhs, y0, period, *, t0=0.0, eps=1e-6, rtol=1e-11, atol=1e-12) -> np.ndarray:
    """The Floquet multipliers of the periodic orbit through ``y0``: the eigenvalues of :func:`monodromy`.

    The orbit is linearly stable when every multiplier has modulus < 1 (with damping) and unstable
    when one has modulus > 1; without damping (a volume-preserving flow, ``det Phi = 1``) a stable
    orbit has its multipliers on the unit circle. The Floquet exponents are ``log(rho) / period``.
    The monodromy comes from central finite differences of the flow (see :func:`monodromy`).

    Parameters
    ----------
    rhs, y0, period, t0, eps, rtol, atol
        As in :func:`monodromy`.

    Returns
    -------
    ndarray, shape (n,), complex
        The multipliers, by decreasing modulus (a real multiplier has a zero imaginary part).

    Raises
    ------
    ValueError
        As :func:`monodromy`.

    Examples
    --------
    The damped oscillator ``x'' + 2 beta x' + omega0^2 x = 0`` (``beta = 0.1``, ``omega0 = 1``): over any
    time ``T`` both multipliers have modulus ``exp(-beta T)``:

    >>> import numpy as np
    >>> from mechanics.floquet import floquet_multipliers
    >>> mu = floquet_multipliers(lambda t, y: np.array([y[1], -0.2 * y[1] - y[0]]), [0.0, 0.0], 2.0)
    >>> np.round(np.abs(mu), 8).tolist(), round(float(np.exp(-0.1 * 2.0)), 8)
    ([0.81873075, 0.81873075], 0.81873075)
    """
    mu = np.linalg.eigvals(monodromy(rhs, y0, period, t0=t0, eps=eps, rtol=rtol, atol=atol)).astype(complex)
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def _newton(rhs, y, t0, period, shift, tol, max_iter, eps, rtol, atol):
    """Newton on ``F(y) - y - shift = 0``; returns ``(y, Phi, residual)`` or raises ValueError."""
    n = y.size
    res = np.inf
    for _ in range(max_iter):
        end, M = _flow_and_monodromy(rhs, y, t0, period, eps, rtol, atol)
        F = end - y - shift
        res = float(np.max(np.abs(F)))
        if res <= tol * (1.0 + float(np.max(np.abs(y)))):
            return y, M, res
        try:
            if np.linalg.svd(M - np.eye(n), compute_uv=False).min() < 1e-10 * max(1.0, np.linalg.norm(M)):
                raise np.linalg.LinAlgError
            dy = np.linalg.solve(M - np.eye(n), -F)
        except np.linalg.LinAlgError:
            raise ValueError("the stroboscopic map's Jacobian Phi - 1 is singular at y0 (a Floquet multiplier "
                             "equals 1): Newton's method cannot continue") from None
        step = float(np.max(np.abs(dy)))
        if step > 1.0:                 # keep far-off steps bounded (a damped Newton step)
            dy *= 1.0 / step
        y = y + dy
        if not np.all(np.isfinite(y)):
            break
    raise ValueError(f"Newton's method did not converge to a periodic orbit from y0 in {max_iter} iterations "
                     f"(last residual {res:.3g}); start closer to the orbit, e.g. after a transient")


def periodic_orbit(rhs, y0, period, *, t0=0.0, shift=None, tol=1e-10, max_iter=30, eps=1e-6, rtol=1e-11,
                   atol=1e-12) -> np.ndarray:
    """A state on the periodic orbit of period ``period`` near ``y0``, by Newton's method on the stroboscopic map.

    Solves ``F(y) = y + shift``, where ``F`` maps the state at ``t0`` to the state at
    ``t0 + period`` (the stroboscopic map when ``period`` is a whole number of drive periods), with
    the Jacobian ``Phi - 1`` (``Phi`` the monodromy matrix) from :func:`monodromy` (central finite differences). Newton's method
    does not care whether the orbit is stable: it also finds an orbit that has lost its stability
    (used by :func:`doubling_threshold`), but not one with a multiplier equal to 1.

    Parameters
    ----------
    rhs : callable or system
        ``rhs(t, y)`` or a system of the package with an ``.rhs``.
    y0 : array_like, shape (n,)
        The initial guess at ``t0`` (a state after a transient is a good one).
    period : float
        The period in s (> 0).
    t0 : float, default 0
        Time of the stroboscopic section, s.
    shift : array_like, shape (n,), optional
        For orbits periodic up to a shift of angle coordinates (a pendulum rolling over by whole
        turns): ``Phi(y) = y + shift``, e.g. ``(2 pi, 0)``. Default zero.
    tol : float, default 1e-10
        Convergence: ``max |Phi(y) - y - shift| <= tol (1 + max |y|)``.
    max_iter : int, default 30
        Newton iterations (>= 1); steps longer than 1 (max-norm) are shortened to 1.
    eps, rtol, atol
        As in :func:`monodromy`.

    Returns
    -------
    ndarray, shape (n,)
        The state on the orbit at ``t0``.

    Raises
    ------
    ValueError
        For bad arguments (as :func:`monodromy`; ``shift`` of the wrong shape, ``tol`` not positive,
        ``max_iter`` not an integer >= 1), or if Newton's method does not converge from ``y0`` (the
        message says so) or meets a multiplier 1.

    Examples
    --------
    The steady state of the driven oscillator ``x'' + 2 beta x' + omega0^2 x = cos(t)`` (``beta = 0.1``,
    ``omega0 = 2``) is ``A cos(t - delta)``, ``A = 1 / sqrt((omega0^2 - 1)^2 + 4 beta^2)``; at
    ``t = 0`` it is at ``(A cos(delta), A sin(delta))``:

    >>> import numpy as np
    >>> from mechanics.floquet import periodic_orbit
    >>> rhs = lambda t, y: np.array([y[1], -0.2 * y[1] - 4.0 * y[0] + np.cos(t)])
    >>> y = periodic_orbit(rhs, [0.0, 0.0], 2 * np.pi)
    >>> A, delta = 1 / np.hypot(3.0, 0.2), np.arctan2(0.2, 3.0)
    >>> bool(np.allclose(y, [A * np.cos(delta), A * np.sin(delta)], atol=1e-9))
    True
    """
    rhs, y0, period, t0, eps, rtol, atol = _check(rhs, y0, period, t0, eps, rtol, atol)
    shift = np.zeros_like(y0) if shift is None else finite_array("shift", shift, shape=y0.shape)
    tol = positive("tol", tol)
    max_iter = _count("max_iter", max_iter, 1)
    return _newton(rhs, y0, t0, period, shift, tol, max_iter, eps, rtol, atol)[0]


def _multiplier_list(mu) -> str:
    """The multipliers for an error message: by decreasing modulus, 6 significant digits (so tiny ones stay visible)."""
    mu = np.asarray(mu)[np.argsort(-np.abs(mu), kind="stable")]
    return "[" + ", ".join(f"{z.real:.6g}" if z.imag == 0 else f"{z.real:.6g}{z.imag:+.6g}j" for z in mu) + "]"


def _critical(M):
    """The smallest real multiplier of ``M`` (``+inf`` if none is real) and all multipliers."""
    mu = np.linalg.eigvals(M)
    real = mu.real[np.abs(mu.imag) <= 1e-9 * np.maximum(1.0, np.abs(mu))]
    return (float(real.min()) if real.size else np.inf), mu


def doubling_threshold(system, period, gamma_bracket, y0=None, *, drive_period=None, angles=None,
                       n_transient=400, tol=1e-8, eps=1e-6, rtol=1e-11, atol=1e-12) -> float:
    """The drive strength at which a periodic orbit doubles its period: a Floquet multiplier crosses -1.

    The orbit of ``period`` drive periods is found at ``gamma_bracket[0]`` (after ``n_transient``
    drive periods from ``y0`` at ``t = 0``, then :func:`periodic_orbit`), followed to
    ``gamma_bracket[1]`` by continuation, and the crossing is then found by Brent's method
    (:func:`scipy.optimize.brentq`) on ``mu(gamma) + 1``, ``mu`` the smallest real multiplier of the
    orbit's monodromy (central finite differences, see :func:`monodromy`), in the last continuation
    step: at each new ``gamma`` Newton's method finds the orbit, starting from the orbits found
    nearest on either side, interpolated, so it also follows the orbit after it has lost its
    stability. Brent's method keeps a bracket, as bisection does, and needs a handful of orbits
    where bisection needs about twenty.

    Parameters
    ----------
    system : DrivenDampedPendulum or callable
        The family of driven systems. A :class:`~mechanics.DrivenDampedPendulum` stands for the
        pendulums that differ from it only in ``gamma`` (its :meth:`~mechanics.DrivenDampedPendulum.with_gamma`;
        so ``DrivenDampedPendulum()`` is Taylor's pendulum), with drive period
        :attr:`~mechanics.DrivenDampedPendulum.period`, ``y0`` default ``(-pi/2, 0)`` and the angle
        ``phi`` compared modulo ``2 pi``. Otherwise a callable ``gamma -> system`` (with ``.rhs``) or
        ``gamma -> rhs(t, y)``; then ``drive_period`` and ``y0`` are required.
    period : int
        The orbit's period in drive periods below the threshold (>= 1): 1 for the first doubling
        ``1 -> 2``, 2 for ``2 -> 4``, and so on.
    gamma_bracket : (float, float)
        ``(gamma_lo, gamma_hi)``, ``gamma_lo < gamma_hi``: at ``gamma_lo`` the transient from ``y0``
        settles on a stable orbit of exactly ``period`` drive periods, and at ``gamma_hi`` that
        orbit, continued, has a multiplier below -1 (both checked). Narrow brackets make the
        continuation safe: Taylor's cascade lies in ``1.06 < gamma < 1.083``.
    y0 : array_like, optional
        Start of the transient at ``t = 0``.
    drive_period : float, optional
        The drive period in s (default: ``system.period`` of the system at ``gamma_lo``).
    angles : sequence of int, optional
        Indices of state components that are angles, compared modulo ``2 pi`` when the orbit is
        closed (default ``(0,)`` for the pendulum, none otherwise).
    n_transient : int, default 400
        Drive periods integrated before the first Newton step (>= 0).
    tol : float, default 1e-8
        Accuracy (> 0): the result lies within ``tol / 2`` of the crossing (``brentq``'s ``xtol``).
    eps, rtol, atol
        As in :func:`monodromy`; the default tolerances resolve Taylor's thresholds to better than 1e-7.

    Returns
    -------
    float
        The threshold ``gamma_c`` (dimensionless, as ``gamma``), within ``tol / 2`` of the crossing
        of the computed multiplier.

    Raises
    ------
    ValueError
        If the bracket is not increasing or not finite, the orbit at ``gamma_lo`` is not a stable
        orbit of exactly ``period`` drive periods, the continued orbit has no multiplier below -1 at
        ``gamma_hi`` (the message gives the multipliers), Newton's method loses the orbit, or an
        argument is out of range (named).

    Examples
    --------
    Taylor's first period doubling (``omega = 2 pi``, ``omega0 = 1.5 omega``, ``beta = omega0 / 4``):

    >>> from mechanics import DrivenDampedPendulum, doubling_threshold
    >>> round(doubling_threshold(DrivenDampedPendulum(), 1, (1.06, 1.07), tol=1e-6), 5)
    1.06637
    """
    from .pendulums import DrivenDampedPendulum

    period = _count("period", period, 1)
    try:
        lo, hi = (float(g) for g in gamma_bracket)
    except (TypeError, ValueError):
        raise ValueError(f"gamma_bracket must be a pair (gamma_lo, gamma_hi), got {gamma_bracket!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"gamma_bracket must be finite with gamma_lo < gamma_hi, got {gamma_bracket!r}")
    tol = positive("tol", tol)
    n_transient = _count("n_transient", n_transient, 0)
    pendulum = isinstance(system, DrivenDampedPendulum)
    if pendulum:
        make = system.with_gamma
        y0 = (-np.pi / 2, 0.0) if y0 is None else y0
        angles = (0,) if angles is None else angles
    elif callable(system):
        make = system
        if y0 is None:
            raise ValueError("y0 is required when system is a callable gamma -> system")
    else:
        raise ValueError(f"system must be a DrivenDampedPendulum or a callable gamma -> system, got {system!r}")
    rhs_at = lambda g: _rhs_of(make(g), "system(gamma)")  # noqa: E731
    first = make(lo)
    if drive_period is None:
        drive_period = getattr(first, "period", None)
        if drive_period is None:
            raise ValueError("drive_period is required: the system has no .period")
    T = positive("drive_period", drive_period)
    y0 = finite_array("y0", y0, ndim=1)
    angles = tuple(_count("angles", a, 0) for a in (angles or ()))
    if any(a >= y0.size for a in angles):
        raise ValueError(f"angles must index the state (size {y0.size}), got {angles!r}")
    eps, rtol, atol = positive("eps", eps), positive("rtol", rtol), positive("atol", atol)
    P = period * T

    def shift_of(y_start, y_end):
        s = np.zeros_like(y_start)
        for a in angles:
            s[a] = 2 * np.pi * np.round((y_end[a] - y_start[a]) / (2 * np.pi))
        return s

    # the orbit at gamma_lo: a transient, then Newton
    rhs = _rhs_of(first, "system(gamma)")
    y = y0
    if n_transient:
        y = _simulate(rhs, y0, (0.0, n_transient * T), t_eval=[n_transient * T], rtol=1e-9, atol=1e-10).y[:, -1]
        y = np.array(y)
        for a in angles:                 # the drive does not care about whole turns
            y[a] = (y[a] + np.pi) % (2 * np.pi) - np.pi
    end = _simulate(rhs, y, (0.0, P), t_eval=[P], rtol=rtol, atol=atol).y[:, -1]
    shift = shift_of(y, end)
    y_lo, M, _ = _newton(rhs, y, 0.0, P, shift, 1e-11, 30, eps, rtol, atol)
    c_lo, mu_lo = _critical(M)
    if np.max(np.abs(mu_lo)) >= 1.0 or not c_lo > -1.0:
        raise ValueError(f"at gamma_lo = {lo:g} the orbit of period {period} reached from y0 is not stable "
                         f"(multipliers {_multiplier_list(mu_lo)}): choose gamma_lo below the threshold")
    for d in range(1, period):           # exactly `period` drive periods, not a divisor
        if period % d == 0:
            yd = _simulate(rhs, y_lo, (0.0, d * T), t_eval=[d * T], rtol=rtol, atol=atol).y[:, -1]
            dd = yd - y_lo - shift_of(y_lo, yd)
            if np.max(np.abs(dd)) < 1e-6 * (1 + np.max(np.abs(y_lo))):
                raise ValueError(f"at gamma_lo = {lo:g} the orbit reached from y0 has period {d}, not {period}: "
                                 f"choose gamma_lo above the doubling that creates the period-{period} orbit")

    # continuation to gamma_hi (halving the step when Newton loses the orbit)
    g, y_g, step = lo, y_lo, (hi - lo) / 4
    orbits = [(lo, y_lo)]
    while g < hi:
        g_next = min(hi, g + step)
        try:
            y_next, M, _ = _newton(rhs_at(g_next), y_g, 0.0, P, shift, 1e-11, 12, eps, rtol, atol)
        except ValueError:
            step /= 4
            if step < 1e-6 * (hi - lo):
                raise ValueError(f"Newton's method lost the period-{period} orbit near gamma = {g:.8g}; "
                                 "narrow gamma_bracket") from None
            continue
        g, y_g = g_next, y_next
        orbits.append((g, y_g))
    c_hi, mu_hi = _critical(M)
    if not c_hi < -1.0:
        raise ValueError(f"at gamma_hi = {hi:g} the continued orbit of period {period} has no multiplier below -1 "
                         f"(multipliers {_multiplier_list(mu_hi)}): gamma_bracket does not contain its period doubling")
    # the last continuation step brackets the crossing (the critical multiplier is monotonic there) unless
    # an earlier one already went below -1: start from the last two continuation points
    (g_a, y_a), (g_b, y_b) = orbits[-2], orbits[-1]
    c_a, _ = _critical(_newton(rhs_at(g_a), y_a, 0.0, P, shift, 1e-11, 12, eps, rtol, atol)[1])
    known = {g_a: (y_a, c_a), g_b: (y_b, c_hi)}          # orbits found so far: gamma -> (orbit, critical)
    lo_, hi_ = g_a, g_b
    if not c_a > -1.0:                    # rare: the crossing is earlier; search the whole bracket
        lo_, hi_ = lo, hi
        known.update({lo: (y_lo, c_lo), hi: (y_g, c_hi)})

    def excess(g):
        """The critical multiplier + 1 of the orbit at ``g``: > 0 below the threshold, < 0 above it."""
        if g not in known:
            # Newton from the orbit interpolated between the nearest orbits found on either side
            below = max(k for k in known if k < g)
            above = min(k for k in known if k > g)
            guess = known[below][0] + (known[above][0] - known[below][0]) * (g - below) / (above - below)
            y_g_, M_, _ = _newton(rhs_at(g), guess, 0.0, P, shift, 1e-11, 12, eps, rtol, atol)
            known[g] = (y_g_, _critical(M_)[0])
        c = known[g][1]
        return c + 1.0 if np.isfinite(c) else 1.0        # no real multiplier: a complex pair, above -1

    # Brent's method (bracketing, so as safe as bisection; a few steps where bisection takes ~20)
    return float(brentq(excess, lo_, hi_, xtol=tol / 2))
