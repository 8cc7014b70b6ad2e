"""Deprecated: the systems of this module moved to the modules named after their physics.

* :func:`~mechanics.pendulums.cartesian_pendulum` and :func:`~mechanics.pendulums.pendulum_tension`
  are in :mod:`mechanics.pendulums`;
* :func:`~mechanics.hoop.bead_on_hoop`, :func:`~mechanics.hoop.hoop_effective_potential`,
  :class:`~mechanics.hoop.HoopEquilibrium` and :func:`~mechanics.hoop.hoop_equilibria` are in
  :mod:`mechanics.hoop`;
* :func:`~mechanics.measure.oscillation_frequency` is in :mod:`mechanics.measure`.

The old names still work: looking one up here gives the same object with a ``DeprecationWarning``.
Constraints themselves are handled by :class:`mechanics.LagrangianSystem` (``constraints=``).
"""

from ._common import _moved

_MOVES = {
    "cartesian_pendulum": "mechanics.pendulums",
    "pendulum_tension": "mechanics.pendulums",
    "bead_on_hoop": "mechanics.hoop",
    "hoop_effective_potential": "mechanics.hoop",
    "HoopEquilibrium": "mechanics.hoop",
    "hoop_equilibria": "mechanics.hoop",
    "oscillation_frequency": "mechanics.measure",
}

__all__ = list(_MOVES)

__getattr__ = _moved(__name__, _MOVES)


def __dir__():
    return sorted(set(globals()) | set(_MOVES))
