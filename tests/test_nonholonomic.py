"""Non-holonomic (velocity) constraints: LagrangianSystem(..., velocity_constraints=[...]).

The equations are d/dt(dL/dq') - dL/dq = sum_k lambda_k dg_k/dq + sum_j mu_j a_j(q, t) with the
constraints a_j . q' + b_j = 0. Closed forms:

* the knife edge (skate) on a plane inclined at alpha, x down the slope, y across it, heading phi:
  phi = w t, the speed along the blade v = v0 + (g sin(alpha)/w) sin(w t), hence
  x = v0 sin(w t)/w + g sin(alpha) sin^2(w t)/(2 w^2),
  y = v0 (1 - cos(w t))/w + g sin(alpha) (t/2 - sin(2 w t)/(4 w))/w: it drifts across the slope at
  the mean rate g sin(alpha)/(2 w) and never slides down it; the sideways force of the blade is
  mu = m v w + m g sin(alpha) sin(w t);
* the vertical rolling coin (x', y') = r theta' (cos(phi), sin(phi)): theta', phi' constant, a circle
  of radius r theta'/phi' run at the speed r theta', pushed towards its centre with m (r theta')^2 / R;
* the rolling disc (yaw psi, lean theta, spin phi, contact point x, y) against
  sympy.physics.mechanics: LagrangesMethod with nonhol_coneqs (accelerations and multipliers) and
  KanesMethod (the accelerations of the independent speeds), at random states.
"""

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

from mechanics import LagrangianSystem, simulate

G = 9.81
t = sp.Symbol("t")
m, g, I, alpha, r = sp.symbols("m g I alpha r", positive=True)
x, y, z, phi, theta = (sp.Function(s)(t) for s in ("x", "y", "z", "phi", "theta"))
xd, yd, zd, phid, thetad = (q.diff(t) for q in (x, y, z, phi, theta))
BLADE = -sp.sin(phi) * xd + sp.cos(phi) * yd  # no velocity across the blade


def skate(**kw):
    L = m * (xd ** 2 + yd ** 2) / 2 + I * phid ** 2 / 2 + m * g * sp.sin(alpha) * x
    return LagrangianSystem(L, [x, y, phi], t, velocity_constraints=[BLADE], **kw)


SKATE = {"m": 0.7, "I": 0.05, "g": G, "alpha": 0.3}


@pytest.fixture(scope="module")
def skate_numeric():
    return skate().to_numeric(SKATE)


def skate_closed_form(tt, v0, w, a=0.3, mass=0.7):
    gs = G * np.sin(a)
    s, c = np.sin(w * tt), np.cos(w * tt)
    v = v0 + gs / w * s
    X = v0 * s / w + gs * s ** 2 / (2 * w ** 2)
    Y = v0 * (1 - c) / w + gs / w * (tt / 2 - np.sin(2 * w * tt) / (4 * w))
    mu = mass * v * w + mass * gs * s
    return X, Y, v * c, v * s, mu


# -- the symbolic side -------------------------------------------------------------------------
def test_skate_equations_carry_the_new_multiplier():
    S = skate()
    assert S.velocity_constraints == [BLADE] and S.constraints == []
    mu = sp.Function("mu_1")(t)
    assert S.multipliers == [mu]
    eqs = [e.lhs for e in S.equations]
    assert len(eqs) == 4
    assert sp.expand(eqs[0] - (m * x.diff(t, 2) - m * g * sp.sin(alpha) + mu * sp.sin(phi))) == 0
    assert sp.expand(eqs[1] - (m * y.diff(t, 2) - mu * sp.cos(phi))) == 0
    assert sp.expand(eqs[2] - I * phi.diff(t, 2)) == 0
    assert sp.expand(eqs[3] - BLADE) == 0
    # phi'' = 0 and the multiplier is the blade's sideways push m v phi' + m g sin(alpha) sin(phi)
    acc = S.accelerations
    assert sp.simplify(acc[phi]) == 0
    v = sp.cos(phi) * xd + sp.sin(phi) * yd
    lam = S.multiplier_expressions[mu]
    on = {yd: sp.tan(phi) * xd}  # on the constraint
    assert sp.simplify((lam - m * v * phid - m * g * sp.sin(alpha) * sp.sin(phi)).subs(on)) == 0
    assert repr(S) == "LagrangianSystem(coordinates=[x, y, phi], velocity_constraints=1)"
    # no moving constraint, no explicit time: dh/dt = 0 and h = T - m g sin(alpha) x is conserved
    assert S.energy_rate == 0


def test_holonomic_and_velocity_multipliers_are_listed_in_that_order():
    L = m * (xd ** 2 + yd ** 2 + zd ** 2) / 2 + I * phid ** 2 / 2 - m * g * z
    S = LagrangianSystem(L, [x, y, z, phi], t, constraints=[z], velocity_constraints=[BLADE])
    assert [str(f.func) for f in S.multipliers] == ["lambda_1", "mu_1"]
    assert len(S.equations) == 6 and S.equations[4].lhs == z and S.equations[5].lhs == BLADE
    num = S.to_numeric({"m": 2.0, "g": G, "I": 0.1})
    assert num.m == 2 and repr(num).startswith("NumericLagrangianSystem(n=4, constraints=1, velocity_constraints=1,")
    y0 = [0.0, 0.0, 0.0, 0.2, np.cos(0.2), np.sin(0.2), 0.0, 1.5]
    tr = num.simulate(y0, (0.0, 3.0), t_eval=np.linspace(0.0, 3.0, 61))
    Q = num.constraint_forces(tr)
    lam = num.multiplier_values(tr)
    # the plane carries the weight; the blade pushes sideways with m v phi' (no slope here)
    assert np.allclose(lam[0], 2.0 * G, rtol=1e-9)
    assert np.allclose(lam[1], 2.0 * 1.0 * 1.5, rtol=1e-8)
    ph = tr["phi"]
    assert np.allclose(Q, [-lam[1] * np.sin(ph), lam[1] * np.cos(ph), lam[0], 0 * ph], atol=1e-9)
    g_res, w_res = num.constraint_residual(tr)
    assert g_res.shape == (1, 61) and w_res.shape == (2, 61)
    assert np.abs(g_res).max() < 1e-14 and np.abs(w_res).max() < 1e-13
    # the multipliers can be evaluated by name, like the holonomic ones
    assert np.allclose(num.evaluate(S.multipliers[1], tr), lam[1], rtol=1e-12)


# -- the knife edge on an inclined plane -------------------------------------------------------
def test_knife_edge_drifts_across_the_slope_on_its_closed_form_path(skate_numeric):
    num = skate_numeric
    v0, w = 0.5, 2.0
    tt = np.linspace(0.0, 20.0, 801)
    tr = num.simulate([0.0, 0.0, 0.0, v0, 0.0, w], (0.0, 20.0), t_eval=tt)
    X, Y, XD, YD, MU = skate_closed_form(tt, v0, w)
    assert np.abs(tr["x"] - X).max() < 1e-8
    assert np.abs(tr["y"] - Y).max() < 1e-8
    assert np.abs(tr["x_dot"] - XD).max() < 1e-9 and np.abs(tr["y_dot"] - YD).max() < 1e-9
    assert np.allclose(tr["phi"], w * tt, rtol=0, atol=1e-9)
    # the blade's sideways push, and the force vector mu (-sin phi, cos phi, 0)
    assert np.allclose(num.multiplier_values(tr)[0], MU, rtol=0, atol=1e-8)
    Q = num.constraint_forces(tr)
    assert np.allclose(Q, [-MU * np.sin(w * tt), MU * np.cos(w * tt), 0 * tt], atol=1e-8)
    # it never gets further down the slope than v0/w + g sin(alpha)/(2 w^2) ...
    gs = G * np.sin(0.3)
    assert tr["x"].max() <= v0 / w + gs / (2 * w ** 2) + 1e-9
    # ... but drifts across it at the mean rate g sin(alpha)/(2 w)
    assert tr["y"][-1] / 20.0 == pytest.approx(gs / (2 * w), rel=0.05)
    # h = T - m g sin(alpha) x is conserved (the blade does no work)
    h = num.energy(tr)
    assert np.ptp(h) < 5e-9 * abs(h).max()
    assert np.abs(num.energy_rate(tr)).max() == 0.0


def test_knife_edge_residual_stays_at_round_off(skate_numeric):
    """The returned samples: at round-off; the integrator's own steps: at the tolerance, not growing."""
    num = skate_numeric
    y0 = [0.0, 0.0, 0.4, 0.8 * np.cos(0.4), 0.8 * np.sin(0.4), 1.3]
    tr = num.simulate(y0, (0.0, 200.0), t_eval=np.linspace(0.0, 200.0, 2001))
    res = num.constraint_residual(tr)[1][0]
    assert np.abs(res).max() < 1e-14 * 10
    raw = simulate(num.rhs, y0, (0.0, 200.0), rtol=1e-10, atol=1e-12)  # no projection: the steps themselves
    res_raw = np.abs(num.constraint_residual(raw)[1][0])
    assert res_raw.max() < 1e-9
    late = res_raw[raw.t > 100.0].max()
    early = res_raw[raw.t <= 100.0].max()
    assert late < 10 * early + 1e-12  # the Baumgarte term c' + alpha c = 0 keeps it from drifting


def test_inconsistent_initial_state_is_refused_with_its_residual(skate_numeric):
    num = skate_numeric
    with pytest.raises(ValueError, match=r"velocity-constraint residual a.q' \+ b = \[0\.3\]"):
        num.simulate([0.0, 0.0, 0.0, 1.0, 0.3, 0.0], (0.0, 1.0))
    fixed = num.consistent_state([0.0, 0.0, 0.0, 1.0, 0.3, 0.0])
    assert np.allclose(fixed, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0])  # the least-norm correction drops v_y
    num.simulate(fixed, (0.0, 0.1))


# -- the vertical rolling coin -----------------------------------------------------------------
def test_vertical_rolling_coin_runs_on_a_circle():
    Ih, Is = sp.symbols("I_h I_s", positive=True)
    L = m * (xd ** 2 + yd ** 2) / 2 + Ih * phid ** 2 / 2 + Is * thetad ** 2 / 2
    coin = LagrangianSystem(L, [x, y, phi, theta], t,
                            velocity_constraints=[xd - r * thetad * sp.cos(phi), yd - r * thetad * sp.sin(phi)])
    acc = coin.accelerations
    assert sp.simplify(acc[phi]) == 0 and sp.simplify(acc[theta]) == 0
    mass, rad, w_spin, w_turn = 0.2, 0.05, 30.0, 1.5
    num = coin.to_numeric({"m": mass, "r": rad, "I_h": mass * rad ** 2 / 4, "I_s": mass * rad ** 2 / 2})
    v = rad * w_spin
    y0 = [0.0, 0.0, 0.0, 0.0, v, 0.0, w_turn, w_spin]
    tt = np.linspace(0.0, 10.0, 401)
    tr = num.simulate(y0, (0.0, 10.0), t_eval=tt)
    Rc = v / w_turn
    assert np.abs(tr["x"] - Rc * np.sin(w_turn * tt)).max() < 1e-9
    assert np.abs(tr["y"] - Rc * (1 - np.cos(w_turn * tt))).max() < 1e-9
    assert np.allclose(tr["theta"], w_spin * tt, atol=1e-9) and np.allclose(tr["phi_dot"], w_turn, atol=1e-10)
    # the ground pushes it towards the centre (0, Rc) with m v^2 / Rc
    Q = num.constraint_forces(tr)
    to_centre = np.array([0.0 - tr["x"], Rc - tr["y"]]) / Rc
    assert np.allclose(Q[:2], mass * v ** 2 / Rc * to_centre, atol=1e-9)
    assert np.allclose(Q[2:], 0.0, atol=1e-12)
    h = num.energy(tr)
    assert np.ptp(h) < 1e-9 * h.max()


# -- the rolling disc against sympy.physics.mechanics ------------------------------------------
def rolling_disc():
    """Contact point (x, y), yaw psi about the vertical, lean theta about the yawed x axis, spin phi."""
    q = me.dynamicsymbols("x y psi theta phi")
    X, Y, psi, th, ph = q
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [psi, N.z])
    B = A.orientnew("B", "Axis", [th, A.x])
    D = B.orientnew("D", "Axis", [ph, B.y])
    O = me.Point("O")
    O.set_vel(N, 0)
    C = O.locatenew("C", X * N.x + Y * N.y)
    centre = C.locatenew("G", r * B.z)
    centre.set_vel(N, centre.pos_from(O).dt(N))
    inertia = me.inertia(B, m * r ** 2 / 4, m * r ** 2 / 2, m * r ** 2 / 4)
    w = D.ang_vel_in(N)
    v = centre.vel(N)
    L = (m * v.dot(v) + w.dot(inertia.dot(w))) / 2 - m * g * r * sp.cos(th)
    v_contact = v + w.cross(C.pos_from(centre))
    cons = [v_contact.dot(N.x), v_contact.dot(N.y)]
    return dict(q=q, N=N, D=D, B=B, centre=centre, inertia=inertia, L=L, cons=cons, v_contact=v_contact)


DISC = {m: 1.3, r: 0.4, g: G}


@pytest.fixture(scope="module")
def disc():
    d = rolling_disc()
    assert sp.simplify(d["v_contact"].dot(d["N"].z)) == 0  # the third component holds by itself
    S = LagrangianSystem(d["L"], d["q"], me.dynamicsymbols._t, velocity_constraints=d["cons"])
    d["system"] = S
    d["num"] = S.to_numeric({str(k): v for k, v in DISC.items()})
    rng = np.random.default_rng(19)
    states = []
    for _ in range(6):
        y0 = np.concatenate([rng.uniform(-1.0, 1.0, 5), [0.0, 0.0], rng.uniform(-3.0, 3.0, 3)])
        y0[3] = rng.uniform(-1.2, 1.2)  # the lean, away from lying flat
        states.append(d["num"].consistent_state(y0))
    d["states"] = states
    return d


def test_rolling_disc_matches_lagranges_method(disc):
    q = disc["q"]
    qd = [qi.diff(me.dynamicsymbols._t) for qi in q]
    LM = me.LagrangesMethod(disc["L"], q, nonhol_coneqs=disc["cons"], frame=disc["N"])
    LM.form_lagranges_equations()
    args = [q, qd, list(DISC)]
    MM = sp.lambdify(args, LM.mass_matrix_full, cse=True)
    FF = sp.lambdify(args, LM.forcing_full, cse=True)
    num, vals = disc["num"], list(DISC.values())
    for y0 in disc["states"]:
        assert np.abs(num.constraint_residual(0.0, y0)[1]).max() < 1e-14
        sol = np.linalg.solve(np.array(MM(y0[:5], y0[5:], vals), float), np.array(FF(y0[:5], y0[5:], vals),
                                                                                   float).ravel())
        # (q', q'', multipliers): LagrangesMethod's multipliers have our sign convention
        assert np.allclose(sol[:5], y0[5:], rtol=0, atol=1e-12)
        assert np.allclose(num.accelerations(0.0, y0), sol[5:10], rtol=1e-11, atol=1e-11)
        assert np.allclose(num.multiplier_values(0.0, y0), sol[10:], rtol=1e-11, atol=1e-11)


def test_rolling_disc_matches_kanes_method(disc):
    tt = me.dynamicsymbols._t
    q = disc["q"]
    u = me.dynamicsymbols("u1:6")
    to_u = dict(zip([qi.diff(tt) for qi in q], u))
    body = me.RigidBody("disc", disc["centre"], disc["D"], m, (disc["inertia"], disc["centre"]))
    cons = [c.subs(to_u) for c in disc["cons"]]
    # independent speeds: yaw, lean and spin rates; the contact point's velocity is dependent
    kane = me.KanesMethod(disc["N"], q_ind=q, u_ind=u[2:], u_dependent=u[:2],
                          kd_eqs=[qi.diff(tt) - ui for qi, ui in zip(q, u)], velocity_constraints=cons)
    kane.kanes_equations([body], [(disc["centre"], -m * g * disc["N"].z)])
    assert list(kane.u) == [*u[2:], *u[:2]]
    args = [q, u, list(DISC)]
    MM = sp.lambdify(args, kane.mass_matrix_full, cse=True)
    FF = sp.lambdify(args, kane.forcing_full, cse=True)
    num, vals = disc["num"], list(DISC.values())
    for y0 in disc["states"]:
        sol = np.linalg.solve(np.array(MM(y0[:5], y0[5:], vals), float),
                              np.array(FF(y0[:5], y0[5:], vals), float).ravel())
        # (q', u'): the kinematic equations, then the accelerations in Kane's order (psi'', theta'',
        # phi'', then the dependent x'', y'' from the differentiated constraints)
        assert np.allclose(sol[:5], y0[5:], rtol=0, atol=1e-12)
        assert np.allclose(num.accelerations(0.0, y0)[[2, 3, 4, 0, 1]], sol[5:], rtol=1e-10, atol=1e-10)


def test_rolling_disc_rolls_straight_upright_and_keeps_its_energy(disc):
    num = disc["num"]
    # upright (theta = 0), spinning at 5 rad/s: rolls straight along the yawed x axis at r phi'
    assert np.allclose(num.accelerations(0.0, num.consistent_state([0, 0, 0, 0, 0, 0, 0, 0, 0, 5.0])), 0.0,
                       atol=1e-12)
    y0 = disc["states"][0]
    tr = num.simulate(y0, (0.0, 5.0), t_eval=np.linspace(0.0, 5.0, 101))
    h = num.energy(tr)
    assert np.ptp(h) < 1e-8 * (1 + abs(h).max())
    assert np.abs(num.constraint_residual(tr)[1]).max() < 1e-13
    # the constraint forces do no work: their power vanishes along the motion
    power = np.einsum("iN,iN->N", num.constraint_forces(tr), tr.y[5:])
    assert np.abs(power).max() < 1e-10


# -- other checks ------------------------------------------------------------------------------
def test_a_holonomic_constraint_in_disguise_gives_the_holonomic_motion():
    k = sp.Symbol("k", positive=True)
    L = m * (xd ** 2 + yd ** 2) / 2 - k * (x ** 2 + 2 * y ** 2) / 2
    disguised = LagrangianSystem(L, [x, y], t, velocity_constraints=[sp.Eq(xd, yd)])
    holonomic = LagrangianSystem(L, [x, y], t, constraints=[x - y])
    vals = {"m": 1.0, "k": 3.0}
    y0 = [0.4, 0.4, 0.1, 0.1]
    tt = np.linspace(0.0, 5.0, 51)
    a = disguised.to_numeric(vals).simulate(y0, (0.0, 5.0), t_eval=tt)
    b = holonomic.to_numeric(vals).simulate(y0, (0.0, 5.0), t_eval=tt)
    assert np.allclose(a.y, b.y, atol=1e-8)
    # x = y oscillates at sqrt(3 k / (2 m)); the force pair is the same
    assert np.allclose(a["x"], 0.4 * np.cos(np.sqrt(4.5) * tt) + 0.1 / np.sqrt(4.5) * np.sin(np.sqrt(4.5) * tt),
                       atol=1e-8)
    assert np.allclose(disguised.to_numeric(vals).constraint_forces(a),
                       holonomic.to_numeric(vals).constraint_forces(b), atol=1e-8)


def test_moving_constraint_does_work_at_the_rate_minus_mu_b():
    """A block on a conveyor, x' = V, tied to a spring: the belt supplies the power mu V = k x V."""
    k, V = sp.symbols("k V", positive=True)
    L = m * (xd ** 2 + yd ** 2) / 2 - k * (x ** 2 + y ** 2) / 2
    belt = LagrangianSystem(L, [x, y], t, velocity_constraints=[xd - V])
    mu = belt.multipliers[0]
    assert sp.expand(belt.energy_rate - mu * V) == 0
    assert sp.simplify(belt.multiplier_expressions[mu] - k * x) == 0
    num = belt.to_numeric({"m": 1.0, "k": 2.0, "V": 0.5})
    tt = np.linspace(0.0, 2.0, 201)
    tr = num.simulate([0.0, 1.0, 0.5, 0.0], (0.0, 2.0), t_eval=tt)
    assert np.allclose(tr["x"], 0.5 * tt, atol=1e-10)
    h = num.energy(tr)
    assert np.allclose(h - h[0], 2.0 * (0.5 * tt) ** 2 / 2, atol=1e-9)  # h grows by k x^2 / 2
    assert np.allclose(num.energy_rate(tr), 2.0 * 0.5 * tt * 0.5, atol=1e-9)


def test_skate_on_a_plane_that_lets_go():
    """One-sided and velocity constraints together: lifted by a growing force c t, the skate leaves
    the plane z >= 0 at t = m g / c, and keeps its blade condition in the air."""
    c = sp.Symbol("c", positive=True)
    L = m * (xd ** 2 + yd ** 2 + zd ** 2) / 2 + I * phid ** 2 / 2 - m * g * z
    S = LagrangianSystem(L, [x, y, z, phi], t, constraints=[sp.Ge(z, 0)], velocity_constraints=[BLADE],
                         forces={z: c * t})
    num = S.to_numeric({"m": 0.5, "g": G, "I": 0.1, "c": 2.0})
    y0 = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.8]
    tr = num.simulate(y0, (0.0, 4.0), t_eval=np.linspace(0.0, 4.0, 81))
    (t_rel, idx), = tr.info["released"]
    assert idx == 0 and t_rel == pytest.approx(0.5 * G / 2.0, rel=1e-8)
    assert tr.info["active"].shape == (2, 81) and tr.info["active"][1].all()
    assert np.abs(num.constraint_residual(tr)[1][1]).max() < 1e-13
    lam = num.multiplier_values(tr)
    assert np.all(lam[0][tr.t > t_rel] == 0.0) and np.allclose(lam[1], 0.5 * 1.0 * 0.8, rtol=1e-8)
    after = tr.t > t_rel
    dt = tr.t[after] - t_rel
    assert np.allclose(tr["z"][after], 2.0 * dt ** 3 / (6 * 0.5), atol=1e-8)  # m z'' = c (t - t_rel)


# -- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("bad, match", [
    (xd ** 2 + yd ** 2 - 1, "not linear in the velocities"),
    (xd * yd, "not linear in the velocities"),
    (sp.sin(xd), "not linear in the velocities"),
    (x - y, "does not involve the velocities"),
    (sp.Ge(xd, 0), "not an equation"),
    (sp.true, "truth value"),
    (x.diff(t, 2), "depends on"),
    (sp.Function("w")(t) * xd, "not among the coordinates"),
    ("x'", "must be a sympy expression"),
])
def test_bad_velocity_constraints_are_refused(bad, match):
    L = m * (xd ** 2 + yd ** 2 + phid ** 2) / 2
    with pytest.raises(ValueError, match=match):
        LagrangianSystem(L, [x, y, phi], t, velocity_constraints=[bad])


def test_too_many_or_dependent_constraints_are_refused():
    L = m * (xd ** 2 + yd ** 2) / 2
    with pytest.raises(ValueError, match="leave no freedom"):
        LagrangianSystem(L, [x, y], t, constraints=[x - y], velocity_constraints=[xd + yd])
    L3 = L + m * zd ** 2 / 2
    with pytest.raises(ValueError, match="not independent"):
        LagrangianSystem(L3, [x, y, z], t, constraints=[x - y], velocity_constraints=[xd - yd])
    with pytest.raises(ValueError, match="not independent"):
        LagrangianSystem(L3, [x, y, z], t, velocity_constraints=[xd - yd, 2 * xd - 2 * yd])


def test_normal_modes_and_the_legendre_transform_refuse_non_holonomic_systems():
    with pytest.raises(ValueError, match="velocity_constraints"):
        skate().normal_modes([0.0, 0.0, 0.0], SKATE)
    with pytest.raises(ValueError, match="Legendre transform"):
        skate().hamiltonian()


def test_reduce_keeps_the_velocity_constraints_and_refuses_an_eliminated_velocity():
    Ih, Is = sp.symbols("I_h I_s", positive=True)
    L = m * (xd ** 2 + yd ** 2) / 2 + Ih * phid ** 2 / 2 + Is * thetad ** 2 / 2
    coin = LagrangianSystem(L, [x, y, phi, theta], t,
                            velocity_constraints=[xd - r * thetad * sp.cos(phi), yd - r * thetad * sp.sin(phi)])
    with pytest.raises(ValueError, match="velocity constraint 1"):
        coin.reduce({theta: 1})
    free = LagrangianSystem(m * (xd ** 2 + yd ** 2 + zd ** 2) / 2 + Ih * phid ** 2 / 2, [x, y, z, phi], t,
                            velocity_constraints=[BLADE])
    reduced = free.reduce({z: 0})
    assert reduced.velocity_constraints == [BLADE]
