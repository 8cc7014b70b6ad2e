"""Tests of the small systems of the chapters on Lagrange's equations and Noether's theorem."""

import numpy as np
import pytest
import sympy as sp

from mechanics.noether import energy_function, generalised_momentum
from mechanics.simple_systems import (central_force_in_two_coordinates, central_force_lagrangian,
                                      driven_spherical_pendulum_lagrangian, polar_to_cartesian)


def test_polar_to_cartesian():
    s = polar_to_cartesian([2.0, np.pi / 2, 0.5, 1.0])
    np.testing.assert_allclose(s, [0.0, 2.0, -2.0, 0.5], atol=1e-15)
    assert polar_to_cartesian(np.ones((4, 3))).shape == (4, 3)
    with pytest.raises(ValueError, match="shape"):
        polar_to_cartesian([1.0, 2.0])


def test_central_force_same_motion_in_two_coordinates():
    comp = central_force_in_two_coordinates([1.0, 0.3, 0.1, 0.8], 15.0, n=301)
    assert comp.t.shape == (301,) and comp.cartesian.shape == (4, 301)
    assert comp.max_difference < 1e-6
    np.testing.assert_allclose(comp.from_polar[2:], comp.cartesian[2:], atol=1e-6)


def test_central_force_systems():
    polar, cart = central_force_lagrangian("polar"), central_force_lagrangian("cartesian")
    assert [str(q.func) for q in polar.cyclic_coordinates] == ["phi"]
    assert cart.cyclic_coordinates == []
    with pytest.raises(ValueError, match="coordinates"):
        central_force_lagrangian("spherical")


@pytest.mark.parametrize("kwargs, name", [({"y0_polar": [0.0, 0, 0, 1]}, "r0"), ({"t_max": -1.0}, "t_max"),
                                          ({"k": 0.0}, "k"), ({"y0_polar": [1, 0, np.nan, 1]}, "y0_polar")])
def test_central_force_validation(kwargs, name):
    args = {"y0_polar": [1.0, 0.0, 0.0, 0.8], "t_max": 1.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        central_force_in_two_coordinates(args.pop("y0_polar"), args.pop("t_max"), **args)


def test_driven_pendulum_breaks_energy_but_keeps_p_phi():
    S = driven_spherical_pendulum_lagrangian()
    theta, phi = S.coordinates
    assert S.energy is None and S.cyclic_coordinates == [phi]
    values = {"m": 1.0, "l0": 1.0, "a": 0.1, "omega": 3.0, "g": 9.81}
    tr = S.to_numeric(values).simulate([0.8, 0.0, 0.0, 2.0], (0.0, 10.0), t_eval=np.linspace(0, 10, 300))
    h = energy_function(S, values)(tr.t, tr.y)
    p = generalised_momentum(S, phi, values)(tr.t, tr.y)
    assert np.max(np.abs(p / p[0] - 1)) < 1e-8
    assert np.ptp(h) / abs(h[0]) > 0.1  # the energy function is not conserved


def test_energy_function_matches_system_energy_when_autonomous():
    S = driven_spherical_pendulum_lagrangian()
    values = {"m": 2.0, "l0": 0.7, "a": 0.0, "omega": 3.0, "g": 9.81}
    h = energy_function(S, values)
    y = np.random.default_rng(0).uniform(-1, 1, size=(4, 5))
    th, ph, thd, phd = y
    expected = 2.0 * 0.49 * (thd ** 2 + np.sin(th) ** 2 * phd ** 2) / 2 - 2.0 * 9.81 * 0.7 * np.cos(th)
    np.testing.assert_allclose(h(0.3, y), expected, rtol=1e-12)
    np.testing.assert_allclose(h(0.0, y[:, 0]), expected[0], rtol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        h(0.0, np.zeros(3))
    with pytest.raises(ValueError, match="coordinate"):
        generalised_momentum(S, sp.Function("z")(S.t), values)
    with pytest.raises(ValueError, match="without values"):
        energy_function(S, {"m": 1.0})


def test_explorers_update():
    from mechanics.widgets import explore_coordinates, explore_noether

    e = explore_coordinates(t_max=5.0)
    assert e.n_updates == 1 and e.message.value == ""
    e.controls["r_dot0"].value = 0.3
    assert e.n_updates == 2
    n = explore_noether(t_max=5.0)
    assert n.n_updates == 1
    n.controls["a"].value = 0.2
    assert n.n_updates == 2 and n.message.value == ""
