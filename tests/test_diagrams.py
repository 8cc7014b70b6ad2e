"""The labelled schematics of mechanics.diagrams: labels, drawn geometry, bad input."""

import matplotlib
import matplotlib.pyplot as plt
import matplotlib.text
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

from mechanics import DoublePendulum, SphericalPendulum, diagrams
from mechanics.rotations import euler_matrix


def labels(fig):
    return {t.get_text() for t in fig.findobj(matplotlib.text.Text) if t.get_text()}


def by_gid(fig, gid):
    found = [a for a in fig.findobj() if a.get_gid() == gid]
    assert found, f"no artist with gid {gid!r}"
    return found[0]


def centre(fig, gid):
    circle = by_gid(fig, gid)
    assert isinstance(circle, Circle)
    return np.array(circle.center)


def arrow_end(fig, gid):
    arrow = by_gid(fig, gid)
    assert isinstance(arrow, FancyArrowPatch)
    return np.array(arrow._posA_posB[1])


EXPECTED = {
    "spring_mass": {"$k$", "$m$", "$x$", "$x = 0$", "$-kx$"},
    "simple_pendulum": {r"$\theta$", "$l$", "$m$", r"$m\mathbf{g}$", "$T$"},
    "inverted_pendulum": {r"$\theta$", "$l$", "$m$", r"$m\mathbf{g}$"},
    "double_pendulum": {r"$\theta_1$", r"$\theta_2$", "$l_1$", "$l_2$", "$m_1$", "$m_2$"},
    "cartesian_pendulum_diagram": {"$x$", "$y$", r"$\mathbf{T}$", r"$m\mathbf{g}$", "$x^2 + y^2 = l^2$", "$m$"},
    "driven_damped_pendulum": {r"$\varphi$", "$l$", "$m$", r"$m\mathbf{g}$", r"drive $\gamma\,mgl\cos\omega t$",
                               r"damping $-2\beta\,ml^2\dot\varphi$"},
    "bead_on_hoop_diagram": {"$R$", r"$\theta$", r"$\omega$", "$m$", r"$\mathbf{g}$"},
    "spherical_pendulum": {"$x$", "$y$", "$z$", r"$\theta$", r"$\varphi$", "$l$", "$m$"},
    "rigid_body_frames": {"$x$", "$y$", "$z$", r"$\mathbf{e}_1$", r"$\mathbf{e}_2$", r"$\mathbf{e}_3$", "$O$"},
    "euler_angles_diagram": {"$x$", "$y$", "$z$", r"$\mathbf{e}_1$", r"$\mathbf{e}_2$", r"$\mathbf{e}_3$", "$N$",
                             r"$\phi$", r"$\theta$", r"$\psi$"},
    "heavy_top": {"$x$", "$z$", r"$\mathbf{e}_3$", r"$\theta$", r"$\phi$", r"$\psi$", "$l$", r"$M\mathbf{g}$", "$O$",
                  "$N$", r"$\dot\phi$", r"$\dot\psi$"},
    "feynman_plate": {r"$\mathbf{L}$", r"$\mathbf{e}_3$", r"$\boldsymbol{\omega}$", r"$\theta$", r"wobble $\dot\phi$",
                      r"spin $\dot\psi$"},
    "hula_hoop": {"$x_0$", "$r$", r"$\mathbf{e}_3$", "$O$"},
    "inertia_box": {"$a$", "$b$", "$c$", r"$\mathbf{e}_1$", r"$\mathbf{e}_2$", r"$\mathbf{e}_3$", "CM"},
    "foucault_pendulum": {r"$\boldsymbol{\Omega}$", r"$\lambda$", "$x$ (east)", "$y$ (north)", "$z$",
                          r"$\Omega\sin\lambda$", "equator"},
    "poinsot_construction": {r"$\mathbf{L}$", r"$\boldsymbol{\omega}$", "$O$", r"$2T/|\mathbf{L}|$", "invariable plane",
                             "energy ellipsoid", "polhode"},
    "bowl_particle": {"$z$", "$r$", r"$\varphi$", "$m$", r"$m\mathbf{g}$", r"$\mathbf{N}$", "$z = r^2/2a$"},
    "projectile_diagram": {"$x$", "$y$", "$m$", r"$m\mathbf{g}$", "$t = 0$", "$t = T$", "$d$", "$q^*$",
                           r"$q^* + \varepsilon\eta$"},
    "restricted_three_body_diagram": {"$x$", "$y$", r"$\Omega$", r"$1 - \mu$", r"$\mu$", "$L_1$", "$L_2$", "$L_3$",
                                      "$L_4$", "$L_5$", "$1$"},
    "virtual_displacement_diagram": {"$m$", r"$\delta\mathbf{r}$", r"$\mathbf{C}$", r"$g(\mathbf{r}) = 0$",
                                     "tangent line", r"$\mathbf{C}\cdot\delta\mathbf{r} = 0$"},
    "knife_edge_diagram": {"$x$", "$y$", r"$\varphi$", r"$\alpha$", r"$m\mathbf{g}$", r"$\mathbf{v}$",
                           "no sideways slip"},
    "rolling_coin_diagram": {"$x$", "$y$", "$z$", "$R$", r"$\varphi$", r"$\psi$", r"$\mathbf{v}$",
                             r"$\mathbf{e}_3$", "$(x, y)$"},
    "rolling_disc_diagram": {"$x$", "$y$", "$z$", r"$\theta$", r"$\varphi$", r"$\psi$", r"$\mathbf{e}_3$", "$N$",
                             "$G$", "$P$", "$R$", r"$m\mathbf{g}$", r"$\mathbf{F}$"},
    "ball_on_turntable_diagram": {"$x$", "$y$", "$z$", r"$\Omega$", "$a$", r"$\boldsymbol{\omega}$", r"$2\Omega/7$"},
    "variable_length_pendulum_diagram": {r"$\theta$", "$l(t)$", "$m$", r"$m\mathbf{g}$", "pulled up slowly"},
    "kepler_orbit_diagram": {"$m_1$", "$m_2$", "CM", r"$\mathbf{r}$", "$F$", r"$\varphi$", r"$\mu$", r"$\mathbf{v}$",
                             r"$\mathbf{A}$", "$a$", "periapsis", "apoapsis"},
}


def test_every_system_of_the_book_has_a_diagram():
    assert set(EXPECTED) | {"chapter_map"} == set(diagrams.__all__)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_diagram_is_a_figure_with_its_labels(name):
    before = plt.get_fignums()
    fig = getattr(diagrams, name)()
    assert isinstance(fig, Figure)
    assert plt.get_fignums() == before            # not registered with pyplot: shown once in a notebook
    assert EXPECTED[name] <= labels(fig), EXPECTED[name] - labels(fig)
    fig.canvas.draw()                             # renders (mathtext parses)
    # every label lies inside the figure
    renderer = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    for t in fig.findobj(matplotlib.text.Text):
        if t.get_text():
            bb = t.get_window_extent(renderer)
            assert bb.x0 >= -1 and bb.y0 >= -1 and bb.x1 <= W + 1 and bb.y1 <= H + 1, t.get_text()


@pytest.mark.parametrize("angles", [(0.6, 1.1), (-0.4, 2.5), (2.0, -1.0)])
def test_double_pendulum_bobs_are_at_the_physics_positions(angles):
    th1, th2 = angles
    fig = diagrams.double_pendulum(theta1=th1, theta2=th2, l1=1.0, l2=1.6, m1=2.0, m2=1.0)
    r1, r2 = DoublePendulum(m1=2.0, m2=1.0, l1=1.0, l2=1.6).positions(np.array([th1, th2, 0.0, 0.0]))
    assert np.allclose(centre(fig, "bob1"), r1)
    assert np.allclose(centre(fig, "bob2"), r2)
    assert by_gid(fig, "bob1").radius > by_gid(fig, "bob2").radius      # m1 > m2 drawn larger


def test_pendulum_angles_from_the_downward_vertical():
    fig = diagrams.simple_pendulum(theta=0.0, l=1.3)
    assert np.allclose(centre(fig, "bob"), (0.0, -1.3))                  # hangs below the pivot
    fig = diagrams.simple_pendulum(theta=0.5, l=1.0)
    assert np.allclose(centre(fig, "bob"), (np.sin(0.5), -np.cos(0.5)))
    fig = diagrams.inverted_pendulum(theta=0.0)
    assert np.allclose(centre(fig, "bob"), (0.0, 1.0))                   # above the pivot
    fig = diagrams.cartesian_pendulum_diagram(theta=0.6, l=2.0)
    bob = centre(fig, "bob")
    assert np.allclose(bob, 2.0 * np.array([np.sin(0.6), -np.cos(0.6)]))
    tension = arrow_end(fig, "tension") - bob
    assert np.isclose(tension[0] * bob[1] - tension[1] * bob[0], 0.0) and tension @ bob < 0  # along the rod, towards the pivot
    fig = diagrams.bead_on_hoop_diagram(theta=0.0)
    assert np.allclose(centre(fig, "bead"), (0.0, -1.0))                 # theta from the bottom
    fig = diagrams.driven_damped_pendulum(phi=0.7)
    assert np.allclose(centre(fig, "bob"), (np.sin(0.7), -np.cos(0.7)))


def test_spherical_pendulum_bob_is_the_physics_position():
    th, ph, l = 0.6, 2.2, 1.5
    fig = diagrams.spherical_pendulum(theta=th, phi=ph, l=l)
    view, screen = fig.camera
    r = SphericalPendulum(l=l).positions(np.array([th, ph, 0.0, 0.0]))
    assert np.allclose(centre(fig, "bob"), r @ screen)
    expected = l * np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), -np.cos(th)])   # below the pivot
    assert np.allclose(centre(fig, "bob"), expected @ screen)


def test_heavy_top_axis_makes_theta_with_the_upward_vertical():
    th, ph, l = 0.5, 0.9, 1.2
    fig = diagrams.heavy_top(theta=th, phi=ph, psi=0.3, l=l)
    view, screen = fig.camera
    e3 = np.array([np.sin(th) * np.sin(ph), -np.sin(th) * np.cos(ph), np.cos(th)])
    assert np.isclose(e3 @ [0, 0, 1], np.cos(th))
    xy = np.column_stack(by_gid(fig, "figure-axis").get_data())
    assert np.allclose(xy[0], 0.0) and np.allclose(xy[-1], 1.8 * l * e3 @ screen)
    assert np.allclose(centre(fig, "cm"), l * e3 @ screen)
    # the theta arc turns the upward vertical into the figure axis
    arc = by_gid(fig, "theta-arc")._path_original.vertices
    assert np.allclose(arc[0], 0.55 * l * np.array([0, 0, 1.0]) @ screen)
    assert np.allclose(arc[-1], 0.55 * l * e3 @ screen)
    with pytest.raises(ValueError, match="theta"):
        diagrams.heavy_top(theta=2.0)


def test_euler_angle_diagram_follows_the_package_convention():
    phi, theta, psi = 0.75, 0.6, 0.55
    fig = diagrams.euler_angles_diagram(phi=phi, theta=theta, psi=psi)
    view, screen = fig.camera
    R = euler_matrix(phi, theta, psi)
    for k in range(3):
        assert np.allclose(arrow_end(fig, f"body-{k + 1}"), 1.05 * R[k] @ screen)
    nodes = np.column_stack(by_gid(fig, "nodes").get_data())
    N = np.array([np.cos(phi), np.sin(phi), 0.0])
    assert np.isclose(N @ R[2], 0.0)                             # the line of nodes is in the body's e1-e2 plane
    assert np.allclose(nodes[-1], 1.2 * N @ screen)
    # the psi arc turns N into e1 (right-handed about e3); its last point is along e1
    psi_arc = by_gid(fig, "psi-arc")._path_original.vertices
    assert np.allclose(psi_arc[-1], 0.78 * R[0] @ screen, atol=1e-9)
    theta_arc = by_gid(fig, "theta-arc")._path_original.vertices
    assert np.allclose(theta_arc[-1], 0.6 * R[2] @ screen, atol=1e-9)


def test_rigid_body_axes_are_the_rows_of_R():
    fig = diagrams.rigid_body_frames(phi=0.2, theta=1.0, psi=-0.4)
    view, screen = fig.camera
    R = euler_matrix(0.2, 1.0, -0.4)
    for k in range(3):
        assert np.allclose(arrow_end(fig, f"body-{k + 1}"), R[k] @ screen)
        assert np.allclose(arrow_end(fig, f"space-{k + 1}"), 1.25 * np.eye(3)[k] @ screen)


def test_feynman_plate_omega_lies_beyond_L():
    th = 0.35
    fig = diagrams.feynman_plate(theta=th)
    view, screen = fig.camera
    alpha = np.arctan(2 * np.tan(th))                 # angle of omega from e3 for I3 = 2 I1
    e3 = np.array([0.0, -np.sin(th), np.cos(th)])
    w = np.array([0.0, np.sin(alpha - th), np.cos(alpha - th)])
    assert np.allclose(arrow_end(fig, "e3"), 1.2 * e3 @ screen)
    assert np.allclose(arrow_end(fig, "omega"), 1.1 * w @ screen)
    assert np.allclose(arrow_end(fig, "L"), 1.5 * np.array([0, 0, 1.0]) @ screen)


def test_poinsot_plane_touches_the_energy_ellipsoid_at_omega():
    I = np.array([1.0, 2.0, 3.0])
    w = np.array([0.55, 0.45, 0.75])
    fig = diagrams.poinsot_construction(I=I, omega0=w)
    info = fig.poinsot
    T = 0.5 * w @ (I * w)
    L = np.linalg.norm(I * w)
    assert np.isclose(info["T"], T) and np.allclose(info["L"], [0, 0, L])       # L drawn vertical
    assert np.isclose(info["distance"], 2 * T / L)
    assert np.isclose(info["contact"][2], 2 * T / L)                            # omega's tip is on the plane
    assert np.isclose(np.linalg.norm(info["contact"]), np.linalg.norm(w))       # a rotation of omega
    view, screen = fig.camera
    assert np.allclose(arrow_end(fig, "omega"), info["contact"] @ screen)


def test_foucault_local_frame():
    lam = np.radians(48.0)
    fig = diagrams.foucault_pendulum(latitude=lam)
    view, screen = fig.camera
    f = fig.local_frame
    E, N, U = f["east"], f["north"], f["up"]
    assert np.allclose(np.array([E, N, U]) @ np.array([E, N, U]).T, np.eye(3))   # orthonormal
    assert np.allclose(np.cross(E, N), U)                                        # x east, y north, z up
    assert np.isclose(U[2], np.sin(lam)) and np.isclose(E[2], 0.0) and N[2] > 0
    assert np.allclose(centre(fig, "site"), f["site"] @ screen)
    for gid, vec in (("east", E), ("north", N), ("up", U)):
        assert np.allclose(arrow_end(fig, gid), (f["site"] + 0.5 * vec) @ screen)
    with pytest.raises(ValueError, match="latitude"):
        diagrams.foucault_pendulum(latitude=2.0)


def test_chapter_map_layers_and_reduction():
    chapters = [("intro", "Introduction", "I"), ("la", "Least action", "I"), ("le", "Lagrange's equations", "I"),
                ("rb", "Rigid bodies", "II"), ("top", "Heavy top", "II")]
    edges = [("la", "intro"), ("le", "la"), ("le", "intro"), ("rb", "le"), ("top", "rb"), ("top", "le")]
    fig = diagrams.chapter_map(chapters, edges)
    assert fig.layers == {"intro": 0, "la": 1, "le": 2, "rb": 3, "top": 4}
    gids = {a.get_gid() for a in fig.findobj() if a.get_gid()}
    assert {"needs-la-intro", "needs-le-la", "needs-rb-le", "needs-top-rb"} <= gids
    assert "needs-le-intro" not in gids and "needs-top-le" not in gids          # implied, so not drawn
    assert {"Introduction", "Heavy top", "Lagrange's equations"} <= labels(fig)
    kept = diagrams.chapter_map(chapters, edges, reduce=False)
    assert "needs-top-le" in {a.get_gid() for a in kept.findobj() if a.get_gid()}
    with pytest.raises(ValueError, match="cycle"):
        diagrams.chapter_map(chapters, edges + [("intro", "top")])
    with pytest.raises(ValueError, match="not in chapters"):
        diagrams.chapter_map(chapters, [("la", "nowhere")])


@pytest.mark.parametrize("call, name", [
    (lambda: diagrams.simple_pendulum(l=-1.0), "l"),
    (lambda: diagrams.double_pendulum(l2=-0.5), "l2"),
    (lambda: diagrams.double_pendulum(m1=0.0), "m1"),
    (lambda: diagrams.spherical_pendulum(l=0.0), "l"),
    (lambda: diagrams.spherical_pendulum(theta=4.0), "theta"),
    (lambda: diagrams.heavy_top(l=-1.0), "l"),
    (lambda: diagrams.inverted_pendulum(l=-2.0), "l"),
    (lambda: diagrams.bead_on_hoop_diagram(R=-1.0), "R"),
    (lambda: diagrams.bead_on_hoop_diagram(omega=-1.0), "omega"),
    (lambda: diagrams.hula_hoop(x0=1.0, r=1.5), "r"),
    (lambda: diagrams.inertia_box(a=-1.0), "a"),
    (lambda: diagrams.spring_mass(x=0.9), "x"),
    (lambda: diagrams.cartesian_pendulum_diagram(theta=2.0), "theta"),
    (lambda: diagrams.driven_damped_pendulum(l=0.0), "l"),
    (lambda: diagrams.euler_angles_diagram(theta=0.0), "theta"),
    (lambda: diagrams.poinsot_construction(omega0=(0, 0, 0)), "omega0"),
    (lambda: diagrams.poinsot_construction(I=(1, -2, 3)), "I2"),
    (lambda: diagrams.simple_pendulum(theta=float("nan")), "theta"),
    (lambda: diagrams.variable_length_pendulum_diagram(theta=2.0), "theta"),
    (lambda: diagrams.variable_length_pendulum_diagram(l=-1.0), "l"),
    (lambda: diagrams.virtual_displacement_diagram(x=1.5), "x"),
    (lambda: diagrams.restricted_three_body_diagram(mu=0.0), "mu"),
    (lambda: diagrams.restricted_three_body_diagram(mu=0.7), "mu"),
    (lambda: diagrams.restricted_three_body_diagram(mu=float("nan")), "mu"),
    (lambda: diagrams.virtual_displacement_diagram(curvature=0.0), "curvature"),
    (lambda: diagrams.virtual_displacement_diagram(curvature=float("inf")), "curvature"),
    (lambda: diagrams.virtual_displacement_diagram(displacement=-0.1), "displacement"),
    (lambda: diagrams.virtual_displacement_diagram(displacement=2.0), "displacement"),
])
def test_bad_input_is_a_value_error_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# -- the particle in a paraboloidal bowl (chapter "Your own system, step by step") ---------------------
def test_bowl_particle_labels_and_geometry():
    before = plt.get_fignums()
    r, phi, a = 0.7, 1.1, 0.9
    fig = diagrams.bowl_particle(r=r, phi=phi, a=a)
    assert plt.get_fignums() == before
    assert {"$z$", "$r$", r"$\varphi$", "$m$", r"$m\mathbf{g}$", r"$\mathbf{N}$", "$z = r^2/2a$"} <= labels(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for t in fig.findobj(matplotlib.text.Text):
        if t.get_text():
            bb = t.get_window_extent(renderer)
            assert bb.x0 >= -1 and bb.y0 >= -1 and bb.x1 <= fig.bbox.width + 1 and bb.y1 <= fig.bbox.height + 1
    _, screen = fig.camera
    P = np.array([r * np.cos(phi), r * np.sin(phi), r**2 / (2 * a)])     # on the surface z = r^2/(2a)
    assert np.allclose(centre(fig, "particle"), P @ screen)
    # the weight points straight down, the normal force along the inward normal (-x/a, -y/a, 1)
    start = P @ screen
    down = arrow_end(fig, "weight") - start
    assert np.allclose(down / np.linalg.norm(down), np.array([0, 0, -1.0]) @ screen / np.linalg.norm(screen[2]))
    normal = np.array([-P[0] / a, -P[1] / a, 1.0])
    drawn = arrow_end(fig, "normal-force") - start
    expected = normal @ screen
    assert abs(drawn[0] * expected[1] - drawn[1] * expected[0]) < 1e-9 and drawn @ expected > 0
    # the normal is perpendicular to the surface's tangents at P (d/dr and d/dphi of the position)
    tangents = np.array([[np.cos(phi), np.sin(phi), r / a], [-np.sin(phi), np.cos(phi), 0.0]])
    assert np.allclose(tangents @ normal, 0.0)


@pytest.mark.parametrize("kwargs, name", [({"a": 0.0}, "a"), ({"r": 0.0}, "r"), ({"r": 2.0}, "r"),
                                          ({"rim": -1.0}, "rim"), ({"phi": float("inf")}, "phi")])
def test_bowl_particle_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        diagrams.bowl_particle(**kwargs)


@pytest.mark.parametrize("old, new", [("euler_angles", "euler_angles_diagram"),
                                      ("cartesian_pendulum", "cartesian_pendulum_diagram"),
                                      ("bead_on_hoop", "bead_on_hoop_diagram")])
def test_diagrams_are_named_apart_from_the_physics_and_old_names_warn(old, new):
    """A diagram's name says that it draws: no name of diagrams is a public physics name."""
    import mechanics
    from mechanics import hoop, pendulums, rotations

    physics = set(mechanics.__all__) | set(pendulums.__all__) | set(hoop.__all__) | set(rotations.__all__)
    assert not physics & set(diagrams.__all__)
    assert old not in diagrams.__all__ and old not in vars(diagrams)
    with pytest.warns(DeprecationWarning, match=f"mechanics.diagrams.{old} is now mechanics.diagrams.{new}"):
        alias = getattr(diagrams, old)
    assert alias is getattr(diagrams, new)
    with pytest.raises(AttributeError, match="no_such_diagram"):
        diagrams.no_such_diagram


# -- the projectile and a varied path (chapter "The principle of least action") -------------------------
def test_projectile_diagram_draws_the_stationary_path_and_a_varied_path_with_the_same_end_points():
    from mechanics import stationary_path

    d, T, g, eps, t = 8.0, 1.6, 9.81, 0.7, 1.1
    fig = diagrams.projectile_diagram(distance=d, flight_time=T, g=g, epsilon=eps, t=t)
    true = np.column_stack(by_gid(fig, "true-path").get_data())
    n = len(true) - 1
    tt = np.linspace(0.0, T, n + 1)
    # the hand-derived parabola x = d t/T, y = g t (T - t)/2 ...
    assert np.allclose(true, np.column_stack([d * tt / T, 0.5 * g * tt * (T - tt)]), atol=1e-9)
    # ... which is the stationary path of L = v^2/2 - g y between the fixed end points
    _, q = stationary_path(lambda _, q, v: 0.5 * (v[0]**2 + v[1]**2) - g * q[1], [0, 0], [d, 0], 0.0, T, n=n)
    assert np.allclose(true, q.T, atol=1e-9)
    assert np.isclose(true[:, 1].max(), g * T**2 / 8, rtol=1e-3)          # apex g T^2/8 (sampled)
    varied = np.column_stack(by_gid(fig, "varied-path").get_data())
    assert np.allclose(varied[[0, -1]], true[[0, -1]])                    # same end points
    assert np.allclose(varied[:, 0], true[:, 0])                          # a vertical bump eps sin(pi t/T)
    assert np.allclose(varied[:, 1] - true[:, 1], eps * np.sin(np.pi * tt / T))
    assert np.allclose(centre(fig, "start"), (0.0, 0.0)) and np.allclose(centre(fig, "end"), (d, 0.0))
    mass = centre(fig, "mass")
    assert np.allclose(mass, (d * t / T, 0.5 * g * t * (T - t)))          # on the true path at time t
    weight = arrow_end(fig, "weight") - mass
    assert np.isclose(weight[0], 0.0) and weight[1] < 0                   # straight down
    # no varied path for epsilon = 0
    fig0 = diagrams.projectile_diagram(epsilon=0.0)
    assert not [a for a in fig0.findobj() if a.get_gid() == "varied-path"]
    assert r"$q^* + \varepsilon\eta$" not in labels(fig0)


@pytest.mark.parametrize("kwargs, name", [({"distance": 0.0}, "distance"), ({"flight_time": -1.0}, "flight_time"),
                                          ({"g": 0.0}, "g"), ({"epsilon": float("nan")}, "epsilon"),
                                          ({"t": -0.1}, "t"), ({"t": 2.5}, "t")])
def test_projectile_diagram_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        diagrams.projectile_diagram(**kwargs)


# -- d'Alembert's principle (chapter "Constraints and constraint forces") -----------------------------
@pytest.mark.parametrize("x, curvature, d", [(0.55, 1.2, 0.5), (-0.8, 2.5, 0.8), (0.0, 0.3, 0.2)])
def test_virtual_displacement_is_tangent_and_the_constraint_force_normal(x, curvature, d):
    fig = diagrams.virtual_displacement_diagram(x=x, curvature=curvature, displacement=d)
    P = np.array([x, curvature * x**2 / 2])                   # on the curve y = k x^2 / 2
    assert np.allclose(centre(fig, "particle"), P)
    curve = np.column_stack(by_gid(fig, "constraint").get_data())
    assert np.allclose(curve[:, 1], curvature * curve[:, 0]**2 / 2)
    # delta r along the curve's tangent dy/dx = k x, of the drawn length
    dr = arrow_end(fig, "displacement") - P
    assert np.isclose(np.linalg.norm(dr), d)
    assert np.isclose(dr[1] / dr[0], curvature * x) and dr[0] > 0
    # the constraint force along the normal, into the allowed side above the curve
    C = arrow_end(fig, "constraint-force") - P
    assert np.isclose(C @ dr, 0.0, atol=1e-12) and C[1] > 0
    assert np.isclose(C @ np.array([1.0, curvature * x]), 0.0, atol=1e-12)
    # the dashed tangent line passes through P along delta r
    line = np.column_stack(by_gid(fig, "tangent").get_data())
    for end in line:
        w = end - P
        assert abs(w[0] * dr[1] - w[1] * dr[0]) < 1e-12
    # the nearby allowed position is on the curve, a second-order distance from the tip of delta r
    near = centre(fig, "nearby")
    assert np.isclose(near[1], curvature * near[0]**2 / 2)
    gap = np.linalg.norm(near - (P + dr))
    assert gap < curvature * d**2                              # |curve - tangent| ~ k d^2 / 2
    geo = fig.geometry
    assert np.allclose(geo["point"], P) and np.isclose(geo["tangent"] @ geo["normal"], 0.0)


@pytest.mark.parametrize("mu", [0.01215, 0.1, 0.5])
def test_lagrange_points_are_where_the_rotating_frame_force_vanishes(mu):
    fig = diagrams.restricted_three_body_diagram(mu=mu)
    p1, p2 = centre(fig, "m1"), centre(fig, "m2")
    np.testing.assert_allclose([p1, p2], [[-mu, 0.0], [1 - mu, 0.0]], atol=1e-15)

    def force(p):  # -grad of U_eff = -(x^2 + y^2)/2 - (1 - mu)/r1 - mu/r2
        d1, d2 = p - p1, p - p2
        return p - (1 - mu) * d1 / np.linalg.norm(d1) ** 3 - mu * d2 / np.linalg.norm(d2) ** 3

    for k in range(1, 6):
        np.testing.assert_allclose(force(centre(fig, f"L{k}")), 0.0, atol=1e-9)
    for k in (4, 5):  # equilateral triangles
        L = centre(fig, f"L{k}")
        np.testing.assert_allclose([np.linalg.norm(L - p1), np.linalg.norm(L - p2)], [1.0, 1.0], rtol=1e-14)
    x1, x2, x3 = (centre(fig, f"L{k}")[0] for k in (1, 2, 3))
    assert -mu < x1 < 1 - mu < x2 and x3 < -mu


# -- rolling without slipping (chapter "Rolling without slipping") -------------------------------------
def _e3(phi, theta):
    return np.array([np.sin(theta) * np.sin(phi), -np.sin(theta) * np.cos(phi), np.cos(theta)])


@pytest.mark.parametrize("phi, alpha", [(0.7, 0.35), (-1.2, 0.8), (2.5, 0.1)])
def test_knife_edge_moves_along_its_heading_on_the_inclined_plane(phi, alpha):
    fig = diagrams.knife_edge_diagram(x=0.9, y=0.5, phi=phi, alpha=alpha)
    _, screen = fig.camera
    geo = fig.geometry
    down, across, d = geo["down"], geo["across"], geo["heading"]
    assert np.allclose(down, [np.cos(alpha), 0.0, -np.sin(alpha)]) and np.allclose(across, [0, 1, 0])
    assert np.allclose(d, np.cos(phi) * down + np.sin(phi) * across)
    assert np.allclose(geo["contact"], 0.9 * down + 0.5 * across)
    assert np.allclose(centre(fig, "contact"), geo["contact"] @ screen)
    v = arrow_end(fig, "velocity") - (geo["contact"] + 0.45 * d) @ screen
    assert np.allclose(v, 0.5 * d @ screen)                   # along the blade: no sideways component
    w = arrow_end(fig, "weight") - (geo["contact"] + 0.12 * np.cross(down, across)) @ screen
    assert np.allclose(w, np.array([0, 0, -0.6]) @ screen)   # straight down


@pytest.mark.parametrize("phi, theta, psi", [(0.6, 1.15, 0.7), (-0.8, np.pi / 2, 2.0), (2.0, 2.0, -1.0)])
def test_rolling_disc_follows_the_zxz_convention(phi, theta, psi):
    R = 0.5
    fig = diagrams.rolling_disc_diagram(phi=phi, theta=theta, psi=psi, R=R)
    _, screen = fig.camera
    e3 = euler_matrix(phi, theta, psi)[2]
    assert np.allclose(e3, _e3(phi, theta))
    N = np.array([np.cos(phi), np.sin(phi), 0.0])
    G = R * np.cross(e3, N)
    assert np.isclose(G[2], R * np.sin(theta))                 # the centre is R sin(theta) above the floor
    assert np.allclose(centre(fig, "centre"), G @ screen)
    assert np.allclose(centre(fig, "contact"), np.zeros(2))
    assert np.allclose(arrow_end(fig, "axle"), (G + 0.9 * R * e3) @ screen)
    spoke = np.column_stack(by_gid(fig, "spoke").get_data())
    assert np.allclose(spoke[-1], (G + R * euler_matrix(phi, theta, psi)[0]) @ screen)   # body e1
    with pytest.raises(ValueError, match="theta"):
        diagrams.rolling_disc_diagram(theta=0.0)


def test_rolling_coin_is_upright_and_rolls_along_its_heading():
    phi, R = 0.8, 0.5
    fig = diagrams.rolling_coin_diagram(x=0.6, y=0.4, phi=phi, psi=0.9, R=R)
    _, screen = fig.camera
    assert np.allclose(centre(fig, "contact"), np.array([0.6, 0.4, 0.0]) @ screen)
    assert np.allclose(centre(fig, "centre"), np.array([0.6, 0.4, R]) @ screen)
    N = np.array([np.cos(phi), np.sin(phi), 0.0])
    assert np.allclose(arrow_end(fig, "velocity"), (np.array([0.6, 0.4, 0.0]) + 1.8 * R * N) @ screen)
    assert np.allclose(arrow_end(fig, "axle"), (np.array([0.6, 0.4, R]) + 0.9 * R * _e3(phi, np.pi / 2)) @ screen)


def test_ball_on_turntable_geometry():
    fig = diagrams.ball_on_turntable_diagram(x=0.45, y=0.25, a=0.12)
    _, screen = fig.camera
    C = np.array([0.45, 0.25, 0.12])
    assert np.allclose(centre(fig, "ball"), C @ screen)
    # omega is horizontal and makes the contact point move with the table (Omega = 1), for the ball
    # on the drawn circle about (0.27, 0.15) at the rate 2 Omega / 7: v - a omega x z = Omega z x r
    centre_path = np.array([0.27, 0.15, 0.0])
    r = np.array([0.45, 0.25, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    v = 2.0 / 7.0 * np.cross(z, r - centre_path)
    end = arrow_end(fig, "omega")
    w = (r - 2.0 / 7.0 * (r - centre_path)) / 0.12     # the arrow gives omega's direction, not its size
    assert np.allclose(v - 0.12 * np.cross(w, z), np.cross(z, r))
    assert np.allclose(end, (C + 2.2 * 0.12 * w / np.linalg.norm(w)) @ screen)
    assert w[2] == 0.0 and np.linalg.norm(centre_path) < 1.0


@pytest.mark.parametrize("call, name", [
    (lambda: diagrams.knife_edge_diagram(alpha=0.0), "alpha"),
    (lambda: diagrams.knife_edge_diagram(alpha=2.0), "alpha"),
    (lambda: diagrams.knife_edge_diagram(x=3.0), "x"),
    (lambda: diagrams.knife_edge_diagram(y=-2.0), "y"),
    (lambda: diagrams.knife_edge_diagram(phi=float("nan")), "phi"),
    (lambda: diagrams.rolling_coin_diagram(R=0.0), "R"),
    (lambda: diagrams.rolling_coin_diagram(psi=float("inf")), "psi"),
    (lambda: diagrams.rolling_disc_diagram(theta=np.pi), "theta"),
    (lambda: diagrams.rolling_disc_diagram(R=-1.0), "R"),
    (lambda: diagrams.ball_on_turntable_diagram(a=0.5), "a"),
    (lambda: diagrams.ball_on_turntable_diagram(table=-1.0), "table"),
    (lambda: diagrams.ball_on_turntable_diagram(x=2.0), "x, y"),
    (lambda: diagrams.ball_on_turntable_diagram(Omega=0.0), "Omega"),
])
def test_rolling_diagrams_bad_input(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# -- the pendulum with a slowly changing length (chapter "Canonical transformations, action-angle variables") --
def test_variable_length_pendulum_bob_and_pull():
    theta, l = 0.45, 1.3
    fig = diagrams.variable_length_pendulum_diagram(theta=theta, l=l)
    np.testing.assert_allclose(centre(fig, "bob"), [l * np.sin(theta), -l * np.cos(theta)], atol=1e-12)
    xs, ys = by_gid(fig, "string").get_data()
    np.testing.assert_allclose([xs[0], ys[0]], [0.0, 0.0], atol=1e-12)     # the string leaves the hole
    start, end = by_gid(fig, "pull")._posA_posB
    assert end[1] > start[1] > 0 and start[0] == end[0] == 0.0               # pulled straight up


# -- the Kepler problem (chapter "Central forces and the Kepler problem") ------------------------------
@pytest.mark.parametrize("e, phi", [(0.55, 2.0), (0.2, -1.0), (0.8, 3.5)])
def test_kepler_orbit_diagram_geometry(e, phi):
    fig = diagrams.kepler_orbit_diagram(e=e, phi=phi, m1=2.0, m2=1.0)
    p = 1 - e**2                                                # a = 1, focus at the origin, periapsis on +x
    r = p / (1 + e * np.cos(phi))
    body = centre(fig, "body")
    assert np.allclose(body, r * np.array([np.cos(phi), np.sin(phi)]))
    assert np.allclose(centre(fig, "focus"), 0.0)
    # the Runge-Lenz arrow points from the focus at the periapsis (+x)
    A = arrow_end(fig, "runge-lenz")
    assert A[0] > 0 and abs(A[1]) < 1e-12
    # the velocity is tangent to the ellipse, counterclockwise: along d/dphi of r(phi) (cos, sin)
    v = arrow_end(fig, "velocity") - body
    tangent = np.array([-np.sin(phi), e + np.cos(phi)])
    assert abs(v[0] * tangent[1] - v[1] * tangent[0]) < 1e-9 and v @ tangent > 0
    # m1 is drawn larger, and the centre of mass divides m2 -> m1 in the ratio m1 : m2
    assert by_gid(fig, "m1").radius > by_gid(fig, "m2").radius
    c1, c2, cm = centre(fig, "m1"), centre(fig, "m2"), centre(fig, "cm")
    assert np.allclose(2.0 * (c1 - cm) + 1.0 * (c2 - cm), 0.0)


@pytest.mark.parametrize("kwargs, name", [({"e": 0.0}, "e"), ({"e": 0.95}, "e"), ({"phi": float("nan")}, "phi"),
                                          ({"m1": 0.0}, "m1"), ({"m2": -1.0}, "m2")])
def test_kepler_orbit_diagram_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        diagrams.kepler_orbit_diagram(**kwargs)
