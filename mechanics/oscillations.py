"""Deprecated: the helpers of this module moved to the modules they belong to.

Small oscillations themselves (linearisation, normal modes) are :mod:`mechanics.small_oscillations`.

* :func:`~mechanics.measure.oscillation_frequency` (a measurement on a trajectory) is in
  :mod:`mechanics.measure`;
* :func:`~mechanics.pendulums.bob_energies` is in :mod:`mechanics.pendulums`;
* :func:`~mechanics.tops.steady_precession_rates`, :func:`~mechanics.tops.reduced_top_lagrangian`
  and :func:`~mechanics.tops.nutation_frequency` are in :mod:`mechanics.tops`.

The old names still work: looking one up here gives the same object with a ``DeprecationWarning``.
"""

from ._common import _moved

_MOVES = {
    "oscillation_frequency": "mechanics.measure",
    "bob_energies": "mechanics.pendulums",
    "steady_precession_rates": "mechanics.tops",
    "reduced_top_lagrangian": "mechanics.tops",
    "nutation_frequency": "mechanics.tops",
}

__all__ = list(_MOVES)

__getattr__ = _moved(__name__, _MOVES)


def __dir__():
    return sorted(set(globals()) | set(_MOVES))
