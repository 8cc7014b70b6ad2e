"""The transcriptions of the report's MATLAB listings behave as the listings do (bugs included)."""

import numpy as np
import pytest

from mechanics import DoublePendulum, HeavySymmetricTop, SphericalPendulum, simulate
from mechanics.listings import MATLAB_ODE45_DEFAULTS, listing_a1_rhs, listing_a2_rhs, listing_a3_rhs


def test_a1_integrates_phi_ddot_and_breaks_lz():
    f = listing_a1_rhs(C=2.0, g=9.8, l=1.0)
    u = np.array([0.7, 0.3, 1.0, 5.0])
    du = f(0.0, u)
    assert du[0] == 0.3 and du[2] == 5.0
    assert np.isclose(du[3], 2.0 / np.sin(0.7) ** 2)                  # phi'' = C / sin^2 theta (the bug)
    assert np.isclose(du[1], 4.0 * np.cos(0.7) / np.sin(0.7) ** 3 - 9.8 * np.sin(0.7))
    # with C consistent with the start, theta(t) agrees with the true equations, but L_z is not conserved
    th0, phd0 = 1.0, 2.0
    C = phd0 * np.sin(th0) ** 2
    t = np.linspace(0, 3, 301)
    lst = simulate(listing_a1_rhs(C=C), [th0, 0.0, 0.0, phd0], (0, 3), t_eval=t)
    ref = SphericalPendulum(l=1.0, g=9.8).simulate([th0, 0.0, 0.0, phd0], (0, 3), t_eval=t)
    assert np.max(np.abs(lst.y[0] - ref.y[0])) < 1e-6
    lz = np.sin(lst.y[0]) ** 2 * lst.y[3]
    assert lz[-1] > 1.5 * lz[0]


def test_a2_is_the_double_pendulum_with_l2_2():
    f = listing_a2_rhs()
    dp = DoublePendulum(l1=1.0, l2=2.0, m1=1.0, m2=1.0, g=9.8)
    rng = np.random.default_rng(1)
    for _ in range(20):
        th1, th2, w1, w2 = rng.uniform(-3, 3, 4)
        d = f(0.0, np.array([th1, w1, th2, w2]))
        a = np.asarray(dp.accelerations(0.0, np.array([th1, th2, w1, w2]))).ravel()
        assert np.allclose([d[1], d[3]], a, rtol=1e-12, atol=1e-12)


def test_a3_matches_the_heavy_top():
    I1, I3, M, l, g = 2.33e-3, 1.25e-4, 0.1, 0.15, 9.81
    th0, phd0, psd0 = np.pi / 3, 3.0, 100 * np.pi
    p_psi = I3 * (psd0 + phd0 * np.cos(th0))
    p_phi = p_psi * np.cos(th0) + I1 * phd0 * np.sin(th0) ** 2
    t = np.linspace(0, 1, 201)
    lit = simulate(listing_a3_rhs(p_phi, p_psi, I1, M * g * l), [0.0, th0, 0.0], (0, 1), t_eval=t)
    top = HeavySymmetricTop(I1=I1, I3=I3, M=M, l=l, g=g)
    lib = top.simulate([th0, 0.0, 0.0, 0.0, phd0, psd0], (0, 1), t_eval=t)
    assert np.max(np.abs(lit.y[1] - lib.y[0])) < 1e-6 and np.max(np.abs(lit.y[2] - lib.y[1])) < 1e-6


def test_matlab_defaults_and_bad_input():
    assert MATLAB_ODE45_DEFAULTS == {"method": "RK45", "rtol": 1e-3, "atol": 1e-6}
    with pytest.raises(ValueError, match="l"):
        listing_a1_rhs(l=0.0)
    with pytest.raises(ValueError, match="l2"):
        listing_a2_rhs(l2=-1.0)
    with pytest.raises(ValueError, match="I1"):
        listing_a3_rhs(1.0, 1.0, 0.0, 1.0)
