"""Constrained systems: the Cartesian pendulum's rod tension from its multiplier
(mechanics.pendulums), the bead on a spinning hoop on both sides of its bifurcation (mechanics.hoop).
The old module mechanics.constrained is a shim (tests/test_layout.py)."""

import numpy as np
import pytest
import sympy as sp

from mechanics.hoop import bead_on_hoop, hoop_effective_potential, hoop_equilibria
from mechanics.measure import oscillation_frequency
from mechanics.pendulums import cartesian_pendulum, pendulum_tension


def test_cartesian_pendulum_tension_from_the_multiplier():
    system = cartesian_pendulum()
    assert len(system.multipliers) == 1
    num = system.to_numeric({"m": 2.0, "g": 9.81, "l": 1.5})
    th0 = 1.2
    y0 = [1.5 * np.sin(th0), -1.5 * np.cos(th0), 0.0, 0.0]
    tr = num.simulate(y0, (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 201))
    x, y, xd, yd = tr.y
    theta = np.arctan2(x, -y)
    theta_dot = (x * yd - y * xd) / 1.5 ** 2
    T = pendulum_tension(theta, theta_dot, m=2.0, g=9.81, l=1.5)
    lam = num.multiplier_values(tr)[0]
    assert np.allclose(-lam * 1.5, T, rtol=1e-9, atol=1e-9)
    Q = num.constraint_forces(tr)
    assert np.allclose(Q, lam * np.vstack([x, y]), atol=1e-12)
    # at the turning points (theta' = 0) the tension is m g cos(theta0)
    assert T[0] == pytest.approx(2.0 * 9.81 * np.cos(th0), rel=1e-12)
    g, gd = num.constraint_residual(tr)
    assert np.abs(g).max() < 1e-12 and np.abs(gd).max() < 1e-10


def test_cartesian_pendulum_equations_have_the_multiplier():
    system = cartesian_pendulum()
    t = system.t
    x, y = system.coordinates
    lam = system.multipliers[0]
    m, g = sp.symbols("m g", positive=True)
    assert sp.simplify(system.equations[0].lhs - (m * x.diff(t, 2) - lam * x)) == 0
    assert sp.simplify(system.equations[1].lhs - (m * y.diff(t, 2) + m * g - lam * y)) == 0


def test_pendulum_tension_rejects_a_bad_length():
    with pytest.raises(ValueError, match="l"):
        pendulum_tension(0.1, 0.0, l=0.0)


@pytest.mark.parametrize("omega", [0.0, 2.0, 3.0])
def test_hoop_below_the_bifurcation_has_a_stable_bottom(omega):
    eqs = hoop_equilibria(omega)
    assert [e.theta for e in eqs] == [0.0, np.pi]
    assert eqs[0].stable and not eqs[1].stable
    modes = bead_on_hoop().normal_modes([0.0], {"m": 1.0, "g": 9.81, "R": 1.0, "omega": omega})
    assert modes.omega_squared[0] == pytest.approx(9.81 - omega ** 2, rel=1e-12)


def test_hoop_above_the_bifurcation():
    omega, R = 5.0, 0.8
    eqs = hoop_equilibria(omega, R=R)
    assert len(eqs) == 4 and not eqs[0].stable and eqs[1].stable and eqs[2].stable
    th = eqs[2].theta
    assert np.cos(th) == pytest.approx(9.81 / (R * omega ** 2), rel=1e-14) and eqs[1].theta == -th
    values = {"m": 0.3, "g": 9.81, "R": R, "omega": omega}
    for e in eqs:
        modes = bead_on_hoop().normal_modes([e.theta], values)
        assert modes.omega_squared[0] == pytest.approx(e.omega_squared, rel=1e-10)
    assert eqs[2].omega_squared == pytest.approx(omega ** 2 - (9.81 / (R * omega)) ** 2, rel=1e-12)
    # the potential has its minimum there and the derivative vanishes
    h = 1e-5
    dU = (hoop_effective_potential(th + h, omega, R=R) - hoop_effective_potential(th - h, omega, R=R)) / (2 * h)
    assert abs(dU) < 1e-8
    # a small oscillation about it has the predicted frequency
    num = bead_on_hoop().to_numeric(values)
    tr = num.simulate([th + 1e-3, 0.0], (0.0, 20.0), t_eval=np.linspace(0.0, 20.0, 4001))
    assert oscillation_frequency(tr.t, tr.y[0]) == pytest.approx(np.sqrt(eqs[2].omega_squared), rel=1e-4)


def test_hoop_rejects_bad_parameters():
    with pytest.raises(ValueError, match="R"):
        hoop_equilibria(3.0, R=0.0)
    with pytest.raises(ValueError, match="omega"):
        hoop_effective_potential(0.1, np.nan)


def test_the_old_module_gives_the_same_objects_with_a_warning():
    """Re-exported for old code; oscillation_frequency's own tests are in test_oscillations.py."""
    import mechanics.constrained as old
    for name, new in [("oscillation_frequency", oscillation_frequency), ("bead_on_hoop", bead_on_hoop),
                      ("pendulum_tension", pendulum_tension), ("cartesian_pendulum", cartesian_pendulum)]:
        with pytest.warns(DeprecationWarning, match=name):
            assert getattr(old, name) is new
