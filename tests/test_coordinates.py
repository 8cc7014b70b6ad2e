"""Tests of mechanics.coordinates: the chain-rule facts and the covariance of Lagrange's equations."""

import pytest
import sympy as sp

from mechanics.coordinates import (as_plain_symbols, chain_rule_residuals, covariance_residual,
                                   substitute_coordinates, transformation_jacobian)

t = sp.Symbol("t")
m, k, c, g, l = sp.symbols("m k c g l", positive=True)
Omega = sp.Symbol("Omega", real=True)
r, phi = sp.Function("r")(t), sp.Function("phi")(t)
x, y = sp.Function("x")(t), sp.Function("y")(t)
ROTATING_POLAR = [r * sp.cos(phi + Omega * t), r * sp.sin(phi + Omega * t)]


def test_plain_symbols_and_substitution():
    qs, us = sp.symbols("r_s phi_s"), sp.symbols("rdot_s phidot_s")
    e = as_plain_symbols(r.diff(t) ** 2 + r * phi, [r, phi], t, qs, us)
    assert e == us[0] ** 2 + qs[0] * qs[1]
    # x'^2 + y'^2 in polar coordinates (Omega = 0) is r'^2 + r^2 phi'^2
    polar = [r * sp.cos(phi), r * sp.sin(phi)]
    v2 = substitute_coordinates(x.diff(t) ** 2 + y.diff(t) ** 2, [x, y], polar, t, max_order=1)
    assert sp.simplify(v2 - (r.diff(t) ** 2 + r ** 2 * phi.diff(t) ** 2)) == 0
    assert sp.simplify(transformation_jacobian(polar, [r, phi], t).det() - r) == 0
    with pytest.raises(ValueError, match="entries"):
        as_plain_symbols(r, [r, phi], t, qs[:1], us)
    with pytest.raises(ValueError, match="coordinates"):
        as_plain_symbols(r, [sp.Symbol("r")], t, qs[:1], us[:1])
    with pytest.raises(ValueError, match="new_expressions"):
        substitute_coordinates(x, [x, y], polar[:1], t)


def test_chain_rule_facts_for_a_time_dependent_change():
    res = chain_rule_residuals(ROTATING_POLAR, [r, phi], t)
    assert set(res) == {"velocity", "dots_cancel", "commute"}
    assert res["velocity"] == sp.zeros(2, 1)
    assert res["dots_cancel"] == sp.zeros(2, 2) and res["commute"] == sp.zeros(2, 2)


def test_covariance_for_generic_potential_and_rotating_polar():
    L_x = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - (k * (x ** 2 + y ** 2) / 2 + c * x * y ** 3)
    assert covariance_residual(L_x, [x, y], ROTATING_POLAR, [r, phi], t) == sp.zeros(2, 1)


def test_covariance_with_fewer_coordinates_than_cartesian():
    # plane pendulum: one angle theta (from the downward vertical) for the two Cartesian coordinates
    th = sp.Function("theta")(t)
    L_x = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 - m * g * y
    emb = [l * sp.sin(th), -l * sp.cos(th)]
    assert covariance_residual(L_x, [x, y], emb, [th], t) == sp.zeros(1, 1)
    # the Cartesian Euler-Lagrange expressions do not vanish along the motion: they are the rod force,
    # T (-sin theta, cos theta) towards the pivot, with the tension T = m l theta'^2 + m g cos theta
    E_x = sp.Matrix([m * x.diff(t, 2), m * y.diff(t, 2) + m * g])
    E_on_motion = substitute_coordinates(E_x, [x, y], emb, t).subs(th.diff(t, 2), -g / l * sp.sin(th))
    tension = m * l * th.diff(t) ** 2 + m * g * sp.cos(th)
    assert sp.simplify(E_on_motion - tension * sp.Matrix([-sp.sin(th), sp.cos(th)])) == sp.zeros(2, 1)
    assert transformation_jacobian(emb, [th], t).shape == (2, 1)
