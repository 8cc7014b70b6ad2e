"""Tests of mechanics.poinsot: the invariable plane, the rolling contact, the herpolhode, the cones."""

import numpy as np
import pytest

from mechanics.poinsot import (contact_point, herpolhode, invariable_plane_distance, invariable_plane_normal,
                               symmetric_top_cone_angles)
from mechanics.rigid_body import FreeRigidBody

BODY = FreeRigidBody(1.0, 2.0, 3.0)
W0 = np.array([0.55, 0.45, 0.75])


@pytest.fixture(scope="module")
def run():
    t = np.linspace(0.0, 60.0, 3001)
    return BODY.simulate(W0, (0.0, 60.0), t_eval=t)


def test_invariable_plane_distance_is_constant(run):
    d = invariable_plane_distance(BODY, run)
    T = 0.5 * np.sum(np.array([1.0, 2.0, 3.0]) * W0 ** 2)
    L = np.linalg.norm(np.array([1.0, 2.0, 3.0]) * W0)
    assert d[0] == pytest.approx(2 * T / L, rel=1e-14)
    assert np.ptp(d) / d[0] < 1e-10        # rtol = atol = 1e-12 over 60 s


def test_contact_point_on_ellipsoid_and_plane(run):
    n = invariable_plane_normal(BODY, run)
    w_space = contact_point(BODY, run)
    d = invariable_plane_distance(BODY, run)
    np.testing.assert_allclose(n @ w_space, d, rtol=1e-10)         # on the invariable plane
    w_body = run.y[:3]
    T0 = BODY.energy(run.y[:, 0])
    np.testing.assert_allclose(np.sum(BODY.moments[:, None] * w_body ** 2, axis=0), 2 * T0, rtol=1e-10)
    # the ellipsoid's normal at omega (I omega = L) is the plane's normal, in space components
    L_space = BODY.angular_momentum_space(run)
    np.testing.assert_allclose(L_space / np.linalg.norm(L_space, axis=0), np.repeat(n[:, None], run.t.size, 1),
                               atol=1e-10)
    # the contact point is the body point on the instantaneous axis: its position is along omega,
    # so its velocity omega x r vanishes (rolling without slipping)
    assert np.max(np.linalg.norm(np.cross(w_space.T, BODY.angular_velocity_space(run).T), axis=1)) < 1e-14


def test_herpolhode_lies_between_two_circles_and_is_not_closed(run):
    uv = herpolhode(BODY, run)
    rho = np.hypot(*uv)
    w = np.linalg.norm(run.y[:3], axis=0)
    d = invariable_plane_distance(BODY, run)
    np.testing.assert_allclose(rho, np.sqrt(w ** 2 - d ** 2), rtol=1e-8, atol=1e-12)
    # after one period of omega(t) in the body the contact point is back at the same radius but turned
    P = BODY.period(W0)
    one = BODY.simulate(W0, (0.0, P), t_eval=[0.0, P])
    uv1 = herpolhode(BODY, one)
    assert np.hypot(*uv1[:, 1]) == pytest.approx(np.hypot(*uv1[:, 0]), rel=1e-8)
    turn = np.arctan2(uv1[1, 1], uv1[0, 1])
    assert abs(turn) > 1e-3               # not closed after one period (a generic, irrational angle)


def test_symmetric_top_cones():
    # prolate (I3 < I1): L between omega and the axis; oblate: omega between L and the axis
    a, th, s = symmetric_top_cone_angles(2.0, 1.0, 0.3, 1.0)
    assert th > a and s == pytest.approx(th - a)
    a, th, s = symmetric_top_cone_angles(1.0, 2.0, 0.3, 1.0)
    assert th < a and s == pytest.approx(a - th)
    # against a simulation of the symmetric top: both angles constant
    top = FreeRigidBody(2.0, 2.0, 1.0)
    tr = top.simulate([0.3, 0.0, 1.0], (0.0, 20.0), t_eval=np.linspace(0, 20, 201))
    R = top.rotation_matrices(tr)
    axis = R[:, 2, :].T                      # body axis 3 in space components
    w = top.angular_velocity_space(tr)
    L = top.angular_momentum_space(tr)
    ang = lambda u, v: np.arccos(np.sum(u * v, axis=0) / np.linalg.norm(u, axis=0) / np.linalg.norm(v, axis=0))
    a, th, s = symmetric_top_cone_angles(2.0, 1.0, 0.3, 1.0)
    np.testing.assert_allclose(ang(w, axis), a, atol=1e-9)
    np.testing.assert_allclose(ang(L, axis), th, atol=1e-9)
    np.testing.assert_allclose(ang(w, L), s, atol=1e-9)
    with pytest.raises(ValueError, match="omega3"):
        symmetric_top_cone_angles(1.0, 2.0, 0.3, 0.0)


def test_bad_input():
    with pytest.raises(ValueError, match="FreeRigidBody"):
        invariable_plane_distance("top", None)
    with pytest.raises(ValueError, match="Trajectory"):
        contact_point(BODY, np.zeros(7))
