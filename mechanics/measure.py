"""Measurements on sampled motions: numbers read off a trajectory to compare with a prediction.

* :func:`oscillation_frequency`: the angular frequency of a nearly periodic time series, from its
  upward crossings of its mean (to compare a simulation with the frequency of a linear theory,
  :func:`mechanics.normal_modes`).
* :func:`turning_points`: the times and values of the maxima and minima of a sampled coordinate whose
  velocity is sampled too (the apsides of an orbit, the turning points of a libration), located
  between samples on the cubic Hermite interpolant.

Inputs are plain arrays (for example ``trajectory.t`` and one row of ``trajectory.y``); SI units,
angles in radians, frequencies in rad/s.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite_array

__all__ = ["oscillation_frequency", "turning_points"]


def oscillation_frequency(t, x) -> float:
    """Angular frequency (rad/s) of a nearly periodic signal ``x(t)``.

    The signal minus its mean is crossed upwards at times found by linear interpolation between
    samples; the frequency is ``2 pi (k - 1) / (t_k - t_1)`` over the ``k`` crossings. Sample
    densely (tens of samples per period) and over several periods.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), increasing.
    x : array_like, shape (N,)
        The signal at those times (any unit), finite.

    Returns
    -------
    float
        The angular frequency ``2 pi / period`` (rad/s).

    Raises
    ------
    ValueError
        If ``t`` or ``x`` is not a finite 1-d array, they differ in shape, or ``x`` crosses its
        mean upwards fewer than twice.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.measure import oscillation_frequency
    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> round(oscillation_frequency(t, 0.2 + np.cos(3.0 * t)), 5)
    3.0
    """
    t = finite_array("t", t, ndim=1)
    x = finite_array("x", x, ndim=1)
    if t.shape != x.shape:
        raise ValueError(f"t and x must have the same shape, got {t.shape} and {x.shape}")
    s = x - x.mean()
    i = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    if i.size < 2:
        raise ValueError(f"x must cross its mean upwards at least twice to define a period, got {i.size}")
    tc = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
    return float(2 * np.pi * (tc.size - 1) / (tc[-1] - tc[0]))


def turning_points(t, x, v):
    """Times, values and kinds of the turning points (zeros of the velocity) of a sampled motion ``x(t)``.

    Between two samples where the velocity ``v = x'`` changes sign, ``x`` is interpolated by the cubic
    Hermite polynomial through ``(x, v)`` at both samples (the interpolant of a dense ODE output) and
    the turning point is the zero of its derivative in the interval, a root of a quadratic; the error
    of its time is of third order in the sample spacing (the value's, of fourth). A first sample with
    ``v = 0`` exactly (a motion started at rest in ``x``, an orbit started at an apsis) counts as a
    turning point.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), increasing.
    x : array_like, shape (N,)
        The coordinate at those times (any unit).
    v : array_like, shape (N,)
        Its time derivative at those times (unit of ``x`` per s).

    Returns
    -------
    times : ndarray, shape (K,)
        The times of the turning points (s), increasing.
    values : ndarray, shape (K,)
        ``x`` there (the interpolant's value).
    kinds : ndarray of int, shape (K,)
        ``+1`` for a maximum (``v`` goes from positive to negative), ``-1`` for a minimum.

    Raises
    ------
    ValueError
        If the arrays are not finite, 1-d, of the same length (at least 2), or ``t`` does not increase.

    Examples
    --------
    ``x = cos(t)`` sampled every 0.1 s: maxima at multiples of ``2 pi``, minima at odd multiples of ``pi``.

    >>> import numpy as np
    >>> from mechanics.measure import turning_points
    >>> t = np.arange(0.0, 7.0, 0.1)
    >>> times, values, kinds = turning_points(t, np.cos(t), -np.sin(t))
    >>> np.round(times / np.pi, 5).tolist(), np.round(values, 5).tolist(), kinds.tolist()
    ([0.0, 1.0, 2.0], [1.0, -1.0, 1.0], [1, -1, 1])
    """
    t = finite_array("t", t, ndim=1)
    x = finite_array("x", x, ndim=1)
    v = finite_array("v", v, ndim=1)
    if not (t.shape == x.shape == v.shape):
        raise ValueError(f"t, x and v must have the same shape, got {t.shape}, {x.shape} and {v.shape}")
    if t.size < 2:
        raise ValueError(f"t must hold at least 2 samples, got {t.size}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must increase strictly")
    i = np.flatnonzero(((v[:-1] > 0) & (v[1:] <= 0)) | ((v[:-1] < 0) & (v[1:] >= 0)))
    h = t[i + 1] - t[i]
    x0, x1, d0, d1 = x[i], x[i + 1], h * v[i], h * v[i + 1]
    # d/ds of the Hermite cubic on s in [0, 1]: a s^2 + b s + c
    a = 6 * x0 + 3 * d0 - 6 * x1 + 3 * d1
    b = -6 * x0 - 4 * d0 + 6 * x1 - 2 * d1
    c = d0
    s = np.empty_like(a)
    lin = np.abs(a) <= 1e-14 * (np.abs(b) + np.abs(c))
    s[lin] = -c[lin] / b[lin]
    q_ = ~lin
    disc = np.sqrt(np.maximum(b[q_] ** 2 - 4 * a[q_] * c[q_], 0.0))
    q = -(b[q_] + np.where(b[q_] >= 0, disc, -disc)) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = np.stack([q / a[q_], np.where(q != 0, c[q_] / q, np.nan)])
    inside = (roots >= -1e-12) & (roots <= 1 + 1e-12)
    pick = np.where(inside[0], roots[0], roots[1])
    pick = np.where(inside[0] & inside[1], np.where(np.abs(roots[0] - 0.5) < np.abs(roots[1] - 0.5), roots[0],
                                                    roots[1]), pick)
    s[q_] = pick
    s = np.clip(s, 0.0, 1.0)
    times = t[i] + s * h
    values = ((2 * s**3 - 3 * s**2 + 1) * x0 + (s**3 - 2 * s**2 + s) * d0 + (-2 * s**3 + 3 * s**2) * x1
              + (s**3 - s**2) * d1)
    kinds = np.where(v[i] > 0, 1, -1)
    if v[0] == 0 and v[1] != 0:
        times = np.concatenate([[t[0]], times])
        values = np.concatenate([[x[0]], values])
        kinds = np.concatenate([[1 if v[1] < 0 else -1], kinds])
    return times, values, kinds.astype(int)
