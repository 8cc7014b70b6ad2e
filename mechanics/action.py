"""The discretised action of a sampled path, and paths that make it stationary.

Following Sussman & Wisdom's *Structure and Interpretation of Classical
Mechanics*, a Lagrangian is a numeric function of the local state
``(t, q, qdot)``; the action of a path is computed numerically, and the true
path is *found* by making the action stationary.

Discretisation
--------------
A path is sampled at times ``t_0 < t_1 < ... < t_{N-1}``. On each interval
``[t_k, t_{k+1}]`` of length ``h_k`` the Lagrangian is evaluated once, at the
midpoint (second-order midpoint rule, velocities from finite differences):

.. math::

    S[q] \\approx \\sum_{k=0}^{N-2} h_k\\, L\\Big(\\tfrac{t_k + t_{k+1}}{2},\\,
    \\tfrac{q_k + q_{k+1}}{2},\\, \\tfrac{q_{k+1} - q_k}{h_k}\\Big).

For a smooth path the error is ``O(h^2)``. Making this *discrete* action
stationary with respect to the interior samples (``dS/dq_k = 0``,
``k = 1..N-2``) gives the discrete Euler-Lagrange equations, a second-order
accurate (variational) discretisation of Lagrange's equations.

Shapes
------
One coordinate: a path is an array of shape ``(N,)``. ``n`` coordinates: shape
``(n, N)`` -- one row per coordinate, one column per sample time, like
``Trajectory.y``. The Lagrangian is called with ``t`` of shape ``(M,)`` and ``q``,
``qdot`` of shape ``(M,)`` (one coordinate) or ``(n, M)`` (``n`` coordinates) and
must return shape ``(M,)`` (a scalar is broadcast).

Derivatives of ``L`` are taken by central finite differences (the Lagrangian is
a black box), so the gradient of the discrete action is accurate to about
``1e-10`` relative and its Hessian to about ``1e-7`` relative.
"""

from __future__ import annotations

import numbers
from typing import Callable

import numpy as np
from scipy.linalg import eigvals_banded, eigvalsh_tridiagonal
from scipy.optimize import root

from ._validation import finite, finite_array

__all__ = ["StationaryPathError", "action", "action_hessian", "second_variation_eigenvalues",
           "stationary_path"]

#: relative steps of the central differences (about eps**(1/3) and eps**(1/4))
_STEP1 = 6e-6
_STEP2 = 1.2e-4


class StationaryPathError(RuntimeError):
    """Raised when the root finder does not find a stationary path; the message says why.

    Examples
    --------
    >>> from mechanics import StationaryPathError
    >>> issubclass(StationaryPathError, RuntimeError)
    True
    >>> try:
    ...     raise StationaryPathError("the root finder did not converge")
    ... except RuntimeError as exc:
    ...     print(type(exc).__name__, exc)
    StationaryPathError the root finder did not converge
    """


# -- shapes and validation -------------------------------------------------------------------

def _as_path(t, q):
    """Validate ``t`` (N,) and ``q`` (N,) or (n, N); return t, q as (n, N) and a flag 'scalar'."""
    t = finite_array("t", t, ndim=1)
    if t.size < 2:
        raise ValueError(f"t must hold at least 2 sample times, got {t.size}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    q = finite_array("q", q)
    if q.ndim == 1:
        scalar = True
        q2 = q[np.newaxis, :]
    elif q.ndim == 2:
        scalar = False
        q2 = q
    else:
        raise ValueError(f"q must have shape (N,) or (n, N), got {q.shape}")
    if q2.shape[1] != t.size:
        raise ValueError(f"q must have shape (N,) or (n, N) with N = len(t) = {t.size} samples "
                         f"along its last axis, got {q.shape}")
    return t, q2, scalar


def _wrap(lagrangian: Callable, scalar: bool, n: int):
    """Return L2(t, Q, V) taking (M,), (n, M), (n, M) and returning a finite (M,) array."""
    if not callable(lagrangian):
        raise ValueError(f"lagrangian must be a callable lagrangian(t, q, qdot), got {lagrangian!r}")

    def L2(t, Q, V):
        out = lagrangian(t, Q[0], V[0]) if scalar else lagrangian(t, Q, V)
        out = np.asarray(out, dtype=float)
        try:
            out = np.broadcast_to(out, t.shape)
        except ValueError:
            raise ValueError(f"lagrangian(t, q, qdot) must return shape {t.shape} (one value per "
                             f"sample time), got {out.shape}") from None
        return out

    return L2


def _intervals(t, Q):
    """Midpoint times, midpoint positions (n, N-1), velocities (n, N-1), lengths (N-1,)."""
    h = np.diff(t)
    return 0.5 * (t[1:] + t[:-1]), 0.5 * (Q[:, 1:] + Q[:, :-1]), np.diff(Q, axis=1) / h, h


def _check_finite(values, what):
    if not np.all(np.isfinite(values)):
        raise ValueError(f"the lagrangian returned non-finite values (NaN or inf) {what}")


# -- the action and its derivatives ---------------------------------------------------------

def action(lagrangian: Callable, t, q) -> float:
    """Discretised action ``S = int L(t, q, qdot) dt`` of a sampled path.

    Parameters
    ----------
    lagrangian : callable
        ``lagrangian(t, q, qdot)``, vectorised: ``t`` of shape ``(M,)``, ``q`` and
        ``qdot`` of shape ``(M,)`` for one coordinate or ``(n, M)`` for ``n``
        coordinates; returns shape ``(M,)``. SI units (J for ``L``).
    t : array_like, shape (N,)
        Strictly increasing sample times (s), ``N >= 2``; need not be uniform.
    q : array_like, shape (N,) or (n, N)
        The path: ``q[k]`` (one coordinate) or ``q[:, k]`` (``n`` coordinates) is
        the configuration at ``t[k]``. The shape ``(N, n)`` is *not* accepted
        (transpose it), so that ``q`` looks like ``Trajectory.y[:n]``.

    Returns
    -------
    float
        The action in J s, from the midpoint rule: on each interval ``L`` is
        evaluated at the midpoint time, the midpoint ``(q_k + q_{k+1})/2`` and the
        finite-difference velocity ``(q_{k+1} - q_k)/h_k``. The error is
        ``O(h^2)`` for a smooth path.

    Raises
    ------
    ValueError
        If ``t`` is not strictly increasing, shapes disagree, an input holds NaN or
        inf, or the Lagrangian returns a wrong shape or non-finite values.

    Examples
    --------
    Free particle of mass 2 kg moving 3 m in 1 s: ``S = m d^2 / (2 T) = 9 J s``.

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> round(action(lambda t, q, v: 0.5 * 2.0 * v**2, t, 3.0 * t), 12)
    9.0
    """
    t, Q, scalar = _as_path(t, q)
    L2 = _wrap(lagrangian, scalar, Q.shape[0])
    tm, qm, v, h = _intervals(t, Q)
    values = L2(tm, qm, v)
    _check_finite(values, "along the path")
    return float(np.sum(h * values))


def _batched(L2, tm, points):
    """Evaluate L2 at a list of (Q, V) pairs (each (n, M)) in one vectorised call -> (P, M)."""
    M = tm.size
    Qs = np.concatenate([p[0] for p in points], axis=1)
    Vs = np.concatenate([p[1] for p in points], axis=1)
    out = L2(np.tile(tm, len(points)), Qs, Vs)
    return out.reshape(len(points), M)


def _first_derivatives(L2, tm, qm, v):
    """Central differences: dL/dq and dL/dqdot on every interval, each (n, M)."""
    n = qm.shape[0]
    x = np.concatenate([qm, v])                       # (2n, M): the local variables
    step = _STEP1 * np.maximum(1.0, np.abs(x))
    points = []
    for j in range(2 * n):
        for sign in (1.0, -1.0):
            xp = x.copy()
            xp[j] += sign * step[j]
            points.append((xp[:n], xp[n:]))
    vals = _batched(L2, tm, points).reshape(2 * n, 2, -1)
    _check_finite(vals, "near the path")
    d = (vals[:, 0] - vals[:, 1]) / (2.0 * step)
    return d[:n], d[n:]


def _second_derivatives(L2, tm, qm, v):
    """Central differences: the (2n, 2n, M) Hessian of L in the local variables (q, qdot)."""
    n = qm.shape[0]
    m = 2 * n
    x = np.concatenate([qm, v])
    step = _STEP2 * np.maximum(1.0, np.abs(x))
    points = [(qm, v)]
    index = {}

    def add(shift):
        key = tuple(sorted(shift.items()))
        if key not in index:
            xp = x.copy()
            for j, s in shift.items():
                xp[j] += s * step[j]
            index[key] = len(points)
            points.append((xp[:n], xp[n:]))
        return index[key]

    plan = []
    for i in range(m):
        plan.append((i, i, add({i: 1.0}), add({i: -1.0})))
        for j in range(i + 1, m):
            plan.append((i, j, add({i: 1.0, j: 1.0}), add({i: 1.0, j: -1.0}),
                         add({i: -1.0, j: 1.0}), add({i: -1.0, j: -1.0})))
    vals = _batched(L2, tm, points)
    _check_finite(vals, "near the path")
    D = np.empty((m, m, tm.size))
    for entry in plan:
        i, j = entry[:2]
        if i == j:
            D[i, i] = (vals[entry[2]] - 2.0 * vals[0] + vals[entry[3]]) / step[i] ** 2
        else:
            D[i, j] = D[j, i] = ((vals[entry[2]] - vals[entry[3]] - vals[entry[4]] + vals[entry[5]])
                                 / (4.0 * step[i] * step[j]))
    return D


def _gradient(L2, t, Q):
    """dS/dq at every sample (n, N) (end-point entries included)."""
    tm, qm, v, h = _intervals(t, Q)
    Lq, Lv = _first_derivatives(L2, tm, qm, v)
    g = np.zeros_like(Q)
    g[:, :-1] += 0.5 * h * Lq - Lv        # interval k acting on its left sample q_k
    g[:, 1:] += 0.5 * h * Lq + Lv         # ... and on its right sample q_{k+1}
    return g


def _hessian_full(L2, t, Q):
    """d^2 S / dq dq over all samples, point-major ordering, shape (N n, N n).

    Interval ``k`` contributes ``h_k J_k^T D_k J_k`` to the block of its two samples ``(q_k, q_{k+1})``,
    with ``J_k = d(qm, v)/d(q_k, q_{k+1}) = [[I/2, I/2], [-I/h_k, I/h_k]]``; all intervals at once.
    """
    n, N = Q.shape
    tm, qm, v, h = _intervals(t, Q)
    D = _second_derivatives(L2, tm, qm, v)             # (2n, 2n, N-1)
    Dqq, Dqv, Dvq, Dvv = D[:n, :n], D[:n, n:], D[n:, :n], D[n:, n:]
    cq = (0.5, 0.5)                                    # d qm / d(q_k, q_{k+1})
    cv = (-1.0 / h, 1.0 / h)                           # d v / d(q_k, q_{k+1})
    H = np.zeros((N, n, N, n))
    k = np.arange(N - 1)
    for r in (0, 1):
        for c in (0, 1):
            block = h * (cq[r] * cq[c] * Dqq + cq[r] * cv[c] * Dqv + cv[r] * cq[c] * Dvq + cv[r] * cv[c] * Dvv)
            H[k + r, :, k + c, :] += np.moveaxis(block, -1, 0)
    return H.reshape(N * n, N * n)


def action_hessian(lagrangian: Callable, t, q) -> np.ndarray:
    """Hessian of the discretised action with respect to the interior samples of a path.

    The end points ``q[..., 0]`` and ``q[..., -1]`` are held fixed, as in the
    principle of stationary action, so this is the matrix of the second
    variation ``delta^2 S`` restricted to admissible perturbations.

    Parameters
    ----------
    lagrangian, t, q
        As in :func:`action` (``q`` of shape ``(N,)`` or ``(n, N)``, ``N >= 3``).

    Returns
    -------
    ndarray, shape (n (N-2), n (N-2))
        Symmetric matrix ``d^2 S / dq_a dq_b`` (J s per unit of ``q`` squared).
        Rows and columns are ordered point-major: ``q_1(t_1), ..., q_n(t_1),
        q_1(t_2), ...`` (for one coordinate simply ``t_1, ..., t_{N-2}``). It is
        block tridiagonal. The second derivatives of ``L`` are central finite
        differences (relative accuracy about ``1e-7``).

    Raises
    ------
    ValueError
        As :func:`action`, and if ``t`` has fewer than 3 samples.

    See Also
    --------
    second_variation_eigenvalues : its eigenvalues, normalised to the time grid.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import action_hessian
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> H = action_hessian(lambda t, q, qd: qd**2 / 2, t, np.zeros(5))  # free particle, m = 1 kg
    >>> np.round(H, 6)  # 1/h times the second difference
    array([[ 8., -4.,  0.],
           [-4.,  8., -4.],
           [ 0., -4.,  8.]])
    """
    t, Q, scalar = _as_path(t, q)
    if t.size < 3:
        raise ValueError(f"t must hold at least 3 sample times (one interior point), got {t.size}")
    n = Q.shape[0]
    L2 = _wrap(lagrangian, scalar, n)
    H = _hessian_full(L2, t, Q)
    inner = slice(n, (t.size - 1) * n)
    H = H[inner, inner]
    return 0.5 * (H + H.T)


def second_variation_eigenvalues(lagrangian: Callable, t, q) -> np.ndarray:
    """Eigenvalues of the second variation of the action at a path, smallest first.

    Solves the generalised eigenproblem ``H u = lambda W u`` where ``H`` is
    :func:`action_hessian` and ``W`` is the diagonal "mass" of the time grid
    (``W_kk = (h_{k-1} + h_k)/2``, the trapezoidal weight of sample ``k``), so that
    ``u^T W u`` approximates ``int |eta(t)|^2 dt``. The eigenvalues therefore
    approximate those of the continuous Jacobi operator of ``delta^2 S`` with
    fixed end points and do not depend on the grid size. For a particle of mass
    ``m`` in a harmonic potential (``L = m qdot^2/2 - m omega^2 q^2/2``) on
    ``[0, T]`` they tend to ``m ((j pi / T)^2 - omega^2)``, ``j = 1, 2, ...``.

    Interpretation: all eigenvalues positive -- the path is a local *minimum* of
    the action; a negative eigenvalue -- a *saddle*: perturbing the path along
    that eigenvector lowers the action. For the oscillator the first eigenvalue
    changes sign at ``T = pi / omega`` (the first conjugate point of Jacobi).

    Parameters
    ----------
    lagrangian, t, q
        As in :func:`action_hessian`.

    Returns
    -------
    ndarray, shape (n (N-2),)
        Eigenvalues in ascending order, in units of ``L`` per unit of ``q``
        squared (N/m for ``L`` in J and ``q`` in m).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics import second_variation_eigenvalues, stationary_path
    >>> L = lambda t, q, qd: qd**2 / 2 - q**2 / 2  # oscillator, m = 1 kg, omega = 1 rad/s
    >>> for T in (2.0, 4.0):  # a minimum below T = pi, a saddle above
    ...     t, q = stationary_path(L, 1.0, 0.5, 0.0, T, n=200)
    ...     print(T, round(float(second_variation_eigenvalues(L, t, q)[0]), 3), round((np.pi / T)**2 - 1, 3))
    2.0 1.467 1.467
    4.0 -0.383 -0.383
    """
    t_arr = finite_array("t", t, ndim=1)
    H = action_hessian(lagrangian, t, q)
    n = H.shape[0] // (t_arr.size - 2)
    h = np.diff(t_arr)
    w = np.repeat(0.5 * (h[:-1] + h[1:]), n)
    # W is diagonal and positive: the same eigenvalues as the symmetric W^-1/2 H W^-1/2, which is
    # tridiagonal for one coordinate (block tridiagonal otherwise) -- far cheaper than the
    # generalised dense problem
    s = 1.0 / np.sqrt(w)
    C = s[:, None] * H * s[None, :]
    if n == 1:
        return eigvalsh_tridiagonal(np.diag(C).copy(), np.diag(C, 1).copy())
    C = 0.5 * (C + C.T)
    band = 2 * n - 1                        # block tridiagonal, point-major: |i - j| < 2 n
    lower = np.zeros((band + 1, C.shape[0]))
    for d in range(band + 1):
        lower[d, :C.shape[0] - d] = np.diag(C, -d)
    return eigvals_banded(lower, lower=True)


# -- stationary paths -----------------------------------------------------------------------

def stationary_path(lagrangian: Callable, q_a, q_b, t_a, t_b, n: int = 100, *, guess=None,
                    tol: float = 1e-8):
    """The path with fixed end points that makes the discretised action stationary.

    Solves ``dS/dq_k = 0`` for the interior samples ``q_1, ..., q_{n-1}`` of a
    uniform grid of ``n`` intervals (the discrete Euler-Lagrange equations) with a
    root finder (MINPACK's hybrid Powell method with the analytic-structure,
    finite-difference Hessian as Jacobian). Nothing is minimised, so the result
    is the true path also where it is a *saddle* of the action (e.g. a harmonic
    oscillator over more than half a period); use
    :func:`second_variation_eigenvalues` to tell minimum from saddle. The
    discrete path converges to the solution of Lagrange's equations as
    ``O(h^2)``, ``h = (t_b - t_a)/n``.

    Parameters
    ----------
    lagrangian : callable
        ``lagrangian(t, q, qdot)``, vectorised as in :func:`action`.
    q_a, q_b : float or array_like, shape (n_coords,)
        Configuration at the start and at the end (same shape).
    t_a, t_b : float
        Start and end time (s), ``t_b > t_a``.
    n : int, default 100
        Number of time steps (intervals); the path has ``n + 1`` samples. ``n >= 2``.
    guess : array_like, optional
        Initial path, shape like the result; its end points are replaced by
        ``q_a``, ``q_b``. Default: the straight line from ``q_a`` to ``q_b``. For a
        nonlinear Lagrangian several stationary paths may join the same end
        points; the root finder returns the one it reaches from ``guess``.
    tol : float, default 1e-8
        Convergence tolerance: the largest ``|dS/dq_k|`` must fall below ``tol``
        times the scale of the terms that cancel in it (the largest ``|dL/dqdot|``
        and ``h |dL/dq|`` on the initial path, or 1).

    Returns
    -------
    t : ndarray, shape (n + 1,)
        Uniform sample times from ``t_a`` to ``t_b``.
    q : ndarray, shape (n + 1,) or (n_coords, n + 1)
        The stationary path (shape ``(n + 1,)`` if ``q_a`` is a scalar).

    Raises
    ------
    ValueError
        If ``n < 2`` or is not an integer, ``t_b <= t_a``, an input is not finite,
        ``q_a`` and ``q_b`` differ in shape, or the Lagrangian misbehaves.
    StationaryPathError
        If the root finder does not converge (the message gives its reason and the
        remaining gradient), e.g. at a conjugate point where no stationary path
        joins the end points.

    Examples
    --------
    Harmonic oscillator (``omega = 1``) from ``q = 1`` to ``q = 0`` in ``T = 4 > pi``:

    >>> import numpy as np
    >>> L = lambda t, q, v: 0.5 * v**2 - 0.5 * q**2
    >>> t, q = stationary_path(L, 1.0, 0.0, 0.0, 4.0, n=400)
    >>> exact = np.sin(4.0 - t) / np.sin(4.0)
    >>> bool(np.max(np.abs(q - exact)) < 1e-4)
    True
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise ValueError(f"n must be an integer number of time steps, got {n!r}")
    n = int(n)
    if n < 2:
        raise ValueError(f"n must be >= 2 (at least one interior sample), got {n}")
    t_a = finite("t_a", t_a)
    t_b = finite("t_b", t_b)
    if not t_b > t_a:
        raise ValueError(f"t_b must be later than t_a, got t_a = {t_a!r}, t_b = {t_b!r}")
    qa = finite_array("q_a", q_a)
    qb = finite_array("q_b", q_b)
    if qa.ndim > 1:
        raise ValueError(f"q_a must be a number or a 1-d array of coordinates, got shape {qa.shape}")
    if qb.shape != qa.shape:
        raise ValueError(f"q_b must have the same shape as q_a {qa.shape}, got {qb.shape}")
    tol = finite("tol", tol)
    if tol <= 0:
        raise ValueError(f"tol must be positive, got {tol!r}")
    scalar = qa.ndim == 0
    qa, qb = np.atleast_1d(qa), np.atleast_1d(qb)
    m = qa.size
    t = np.linspace(t_a, t_b, n + 1)
    s = (t - t_a) / (t_b - t_a)
    line = qa[:, None] + (qb - qa)[:, None] * s
    if guess is None:
        Q0 = line
    else:
        want = (n + 1,) if scalar else (m, n + 1)
        Q0 = finite_array("guess", guess, shape=want).reshape(m, n + 1).copy()
        Q0[:, 0], Q0[:, -1] = qa, qb
    L2 = _wrap(lagrangian, False, m) if not scalar else _wrap(lagrangian, True, 1)

    def pack(x):
        Q = Q0.copy()
        Q[:, 1:-1] = x.reshape(n - 1, m).T            # point-major unknowns
        return Q

    def fun(x):
        return _gradient(L2, t, pack(x))[:, 1:-1].T.ravel()

    def jac(x):
        H = _hessian_full(L2, t, pack(x))
        return H[m:n * m, m:n * m]

    x0 = Q0[:, 1:-1].T.ravel()
    tm, qm, v, h = _intervals(t, Q0)
    Lq, Lv = _first_derivatives(L2, tm, qm, v)
    # the gradient is a sum of terms h L_q / 2 and +-L_qdot that cancel at the root: measure it
    # against their size (finite differences leave a noise floor of about 1e-10 of it)
    scale = max(1.0, float(np.max(np.abs(Lv))), float(np.max(np.abs(h * Lq))))
    try:
        sol = root(fun, x0, jac=jac, method="hybr", options={"xtol": 1e-13})
    except ValueError as exc:  # the Lagrangian became non-finite during the iteration
        raise StationaryPathError(f"the root finder left the Lagrangian's domain: {exc}") from None
    residual = float(np.max(np.abs(fun(sol.x)))) if np.all(np.isfinite(sol.x)) else np.inf
    if not residual <= tol * scale:
        raise StationaryPathError(
            "no stationary path found: the root finder stopped with max |dS/dq| = "
            f"{residual:.3g} (> tol * scale = {tol * scale:.3g}); its reason: {' '.join(sol.message.split())} "
            "Try another guess or a different n; at a conjugate point no stationary path may exist.")
    Q = pack(sol.x)
    return t, (Q[0] if scalar else Q)
