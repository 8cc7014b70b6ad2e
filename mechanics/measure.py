"""Measurements on sampled motions: numbers read off a trajectory to compare with a prediction.

* :func:`oscillation_frequency`: the angular frequency of a nearly periodic time series, from its
  upward crossings of its mean (to compare a simulation with the frequency of a linear theory,
  :func:`mechanics.normal_modes`).

Inputs are plain arrays (for example ``trajectory.t`` and one row of ``trajectory.y``); SI units,
angles in radians, frequencies in rad/s.
"""

from __future__ import annotations

import numpy as np

from ._validation import finite_array

__all__ = ["oscillation_frequency"]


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
