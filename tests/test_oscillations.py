"""Helpers of the chapter on small oscillations (mechanics.measure, mechanics.pendulums, mechanics.tops;
the old module mechanics.oscillations is a shim): measured frequencies, bob energies of the double
pendulum, and the heavy top's nutation about steady precession (linear theory against the exact
elliptic period and a simulation)."""

import numpy as np
import pytest
import sympy as sp

from mechanics import DoublePendulum, HeavySymmetricTop
from mechanics.measure import oscillation_frequency
from mechanics.pendulums import bob_energies
from mechanics.tops import nutation_frequency, reduced_top_lagrangian, steady_precession_rates

TOP = HeavySymmetricTop(I1=2.33e-3, I3=1.25e-4, M=0.1, l=0.15)


def test_oscillation_frequency_of_a_sine():
    t = np.linspace(0.0, 10.0, 5001)
    assert oscillation_frequency(t, 0.3 + np.sin(2.7 * t + 0.4)) == pytest.approx(2.7, rel=1e-6)
    with pytest.raises(ValueError, match="cross"):
        oscillation_frequency(t, t)
    with pytest.raises(ValueError, match="shape"):
        oscillation_frequency(t, t[:-1])


def test_bob_energies_add_up_to_the_energy_above_rest():
    pend = DoublePendulum(m1=1.3, m2=0.4, l1=0.8, l2=1.1)
    tr = pend.simulate([0.4, -0.3, 0.5, 1.0], (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 101))
    E = bob_energies(pend, tr.y)
    rest = pend.energy(np.zeros(4))
    assert np.allclose(E.sum(axis=0), pend.energy(tr.y) - rest, atol=1e-9)
    assert np.all(E > -1e-12) and np.ptp(E[0]) > 0.1       # the rods move energy between the bobs
    assert np.allclose(bob_energies(pend, np.zeros(4)), 0.0)
    with pytest.raises(ValueError, match="shape"):
        bob_energies(pend, np.zeros(3))


def test_steady_precession_rates_solve_the_quadratic():
    th0, w3 = np.pi / 3, 100 * np.pi
    slow, fast = steady_precession_rates(TOP, th0, w3)
    for r in (slow, fast):
        assert TOP.I1 * np.cos(th0) * r**2 - TOP.I3 * w3 * r + TOP.mgl == pytest.approx(0.0, abs=1e-12)
        lo, hi = TOP.turning_points(th0, r, w3 - r * np.cos(th0))
        assert hi - lo < 1e-6                                # no nutation: steady precession
    assert 0 < slow < fast
    with pytest.raises(ValueError, match="at least 209.4"):
        steady_precession_rates(TOP, th0, 30 * np.pi)
    with pytest.raises(ValueError, match="theta0"):
        steady_precession_rates(TOP, 0.0, w3)


@pytest.mark.parametrize("branch", [0, 1])
def test_nutation_is_the_normal_mode_of_the_reduced_top(branch):
    th0, w3 = np.pi / 3, 100 * np.pi
    rate = steady_precession_rates(TOP, th0, w3)[branch]
    p_psi = TOP.I3 * w3
    p_phi = TOP.I1 * np.sin(th0) ** 2 * rate + p_psi * np.cos(th0)
    values = {"I_1": TOP.I1, "M": TOP.M, "g": TOP.g, "l": TOP.l, "p_phi": p_phi, "p_psi": p_psi}
    w_mode = reduced_top_lagrangian().normal_modes([th0], values).frequencies[0]
    w_formula = nutation_frequency(TOP, th0, rate, w3)
    assert w_mode == pytest.approx(w_formula, rel=1e-10)
    # the exact period of small nutations (elliptic integral, m -> 0)
    assert 2 * np.pi / TOP.nutation_period(th0, rate, w3 - rate * np.cos(th0)) == pytest.approx(w_formula, rel=1e-8)
    # a slightly perturbed steady precession nutates at that frequency
    t_end = 10 * 2 * np.pi / w_formula
    tr = TOP.simulate([th0, 0.0, 0.0, 1e-3 * w_formula, rate, w3 - rate * np.cos(th0)], (0.0, t_end),
                      t_eval=np.linspace(0.0, t_end, 4001))
    assert oscillation_frequency(tr.t, tr.y[0]) == pytest.approx(w_formula, rel=1e-4)


def test_fast_top_limit():
    th0, w3 = 0.5, 2e4
    slow, _ = steady_precession_rates(TOP, th0, w3)
    assert slow == pytest.approx(TOP.mgl / (TOP.I3 * w3), rel=1e-3)
    assert nutation_frequency(TOP, th0, slow, w3) == pytest.approx(TOP.I3 * w3 / TOP.I1, rel=1e-3)
