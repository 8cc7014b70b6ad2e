"""Labelled schematics of the systems of the book.

Every function returns a :class:`matplotlib.figure.Figure` (not registered with pyplot, so a
notebook cell that ends with the call shows it exactly once) whose labels are text artists::

    fig = double_pendulum(theta1=0.6, theta2=1.1)
    labels = [t.get_text() for t in fig.findobj(matplotlib.text.Text)]

The drawings use the conventions of the physics code, computed by the package itself: the bobs of
:func:`double_pendulum` are :meth:`mechanics.DoublePendulum.positions`, the body axes of
:func:`rigid_body_frames`, :func:`euler_angles_diagram` and :func:`heavy_top` are the rows of
:func:`mechanics.rotations.euler_matrix`, the plate of :func:`feynman_plate` comes from
:func:`mechanics.tops.free_top_initial_state`. A sign change in the physics therefore shows in
the picture. Angles are in radians; pendulum angles are measured from the downward vertical,
the top's ``theta`` from the upward vertical.

Three-dimensional scenes are drawn flat with a fixed orthographic camera
(:func:`mechanics.plotting.orthographic_view`): no axes box, no ticks. The camera is stored on
the figure as ``fig.camera = (view, screen)`` (a space vector ``v`` is drawn at ``v @ screen``),
and key artists carry a ``gid`` (e.g. ``"bob2"``, ``"figure-axis"``) so that tests can check
the drawn geometry.
"""

from __future__ import annotations

import textwrap
from typing import Iterable, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Polygon, Rectangle
from matplotlib.path import Path

from ._common import _moved
from ._validation import finite, in_range, nonnegative, positive
from .plotting import BOOK_COLORS, box_faces, orthographic_view

__all__ = [
    "spring_mass", "simple_pendulum", "spherical_pendulum", "double_pendulum", "rigid_body_frames",
    "euler_angles_diagram", "heavy_top", "feynman_plate", "hula_hoop", "inertia_box",
    "cartesian_pendulum_diagram", "bead_on_hoop_diagram", "inverted_pendulum", "driven_damped_pendulum", "foucault_pendulum",
    "poinsot_construction", "chapter_map", "bowl_particle", "virtual_displacement_diagram",
    "knife_edge_diagram", "rolling_coin_diagram", "rolling_disc_diagram", "ball_on_turntable_diagram",
    "variable_length_pendulum_diagram", "kepler_orbit_diagram",
]

INK = "#1a1a1a"            # lines, bodies, masses
REF = "#7a7a7a"            # dashed reference lines
ANGLE = BOOK_COLORS[0]     # angle arcs and their labels
FORCE = BOOK_COLORS[1]     # forces and torques
MOTION = BOOK_COLORS[2]    # angular velocities, rotations
BODY_FILL = "#dfe7ef"      # light fill of rigid bodies
LW = 1.3
FONT = 13


# ============================================================================ drawing primitives
class _Sketch:
    """A figure with one equal-aspect, axis-free axes and the book's schematic primitives.

    With ``camera=(elev, azim)`` (radians) the ``*3`` methods take space points and draw their
    orthographic projection.
    """

    def __init__(self, size=(4.0, 4.0), camera=None):
        self.fig = Figure(figsize=size, layout="none")
        FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0, 0, 1, 1))
        self.ax.set_aspect("equal")
        self.ax.set_axis_off()
        self.points: list[np.ndarray] = []
        if camera is not None:
            self.view, self.screen = orthographic_view(*camera)
            self.fig.camera = (self.view, self.screen)

    # -- 2D ----------------------------------------------------------------------------------
    def _track(self, *pts):
        for p in pts:
            self.points.append(np.atleast_2d(np.asarray(p, dtype=float)))

    def line(self, *pts, color=INK, lw=LW, ls="-", gid=None, zorder=2, **kw):
        pts = np.asarray(pts, dtype=float)
        (ln,) = self.ax.plot(pts[:, 0], pts[:, 1], color=color, lw=lw, ls=ls, zorder=zorder,
                             solid_capstyle="round", **kw)
        if gid:
            ln.set_gid(gid)
        self._track(pts)
        return ln

    def curve(self, xy, color=INK, lw=LW, ls="-", gid=None, zorder=2, **kw):
        xy = np.asarray(xy, dtype=float)
        (ln,) = self.ax.plot(xy[:, 0], xy[:, 1], color=color, lw=lw, ls=ls, zorder=zorder, **kw)
        if gid:
            ln.set_gid(gid)
        self._track(xy)
        return ln

    def dashed(self, a, b, **kw):
        kw.setdefault("color", REF)
        kw.setdefault("lw", 0.9)
        return self.line(a, b, ls=(0, (4, 3)), **kw)

    def arrow(self, a, b, color=INK, lw=LW, gid=None, head=11, zorder=3, **kw):
        arr = FancyArrowPatch(tuple(a), tuple(b), arrowstyle="-|>", mutation_scale=head, color=color,
                              lw=lw, shrinkA=0, shrinkB=0, zorder=zorder, **kw)
        self.ax.add_patch(arr)
        if gid:
            arr.set_gid(gid)
        self._track(a, b)
        return arr

    def path_arrow(self, xy, color=MOTION, lw=LW, head=10, zorder=3, gid=None):
        """An arrow along the polyline ``xy`` (a rotation arrow), head at the end."""
        xy = np.asarray(xy, dtype=float)
        arr = FancyArrowPatch(path=Path(xy), arrowstyle="-|>", mutation_scale=head, color=color, lw=lw,
                              zorder=zorder, shrinkA=0, shrinkB=0)
        self.ax.add_patch(arr)
        if gid:
            arr.set_gid(gid)
        self._track(xy)
        return arr

    def text(self, xy, s, color=INK, size=FONT, ha="center", va="center", **kw):
        kw.setdefault("math_fontfamily", "cm")
        t = self.ax.text(xy[0], xy[1], s, color=color, fontsize=size, ha=ha, va=va, zorder=6, **kw)
        self._track(xy)
        return t

    def mass(self, xy, r=0.07, gid=None, color=INK, label=None, offset=(0.0, 0.0)):
        c = Circle(tuple(xy), r, facecolor=color, edgecolor=color, zorder=5)
        self.ax.add_patch(c)
        if gid:
            c.set_gid(gid)
        self._track(np.asarray(xy) + r, np.asarray(xy) - r)
        if label:
            self.text(np.asarray(xy) + offset, label)
        return c

    def pivot(self, xy, width=0.5, gid="pivot", angle=0.0):
        """A fixed support: a short line with hatching above it (rotated by ``angle``)."""
        x, y = xy
        c, s = np.cos(angle), np.sin(angle)
        rot = np.array([[c, -s], [s, c]])
        h = width * 0.16
        base = np.array([[-width / 2, 0], [width / 2, 0]]) @ rot.T + xy
        self.line(*base, lw=LW * 1.2, gid=gid)
        for u in np.linspace(-width / 2, width / 2 - h, 7):
            seg = np.array([[u, 0], [u + h, h]]) @ rot.T + xy
            self.line(*seg, lw=0.7)
        dot = Circle((x, y), 0.025, facecolor="white", edgecolor=INK, lw=1.0, zorder=6)
        self.ax.add_patch(dot)

    def arc(self, centre, radius, a0, a1, label=None, color=ANGLE, label_r=1.45, gid=None, arrow=False,
            size=FONT):
        """An angle arc from direction ``a0`` to ``a1`` (radians from +x, counter-clockwise)."""
        t = np.linspace(a0, a1, 60)
        xy = np.asarray(centre) + radius * np.column_stack([np.cos(t), np.sin(t)])
        if arrow and abs(a1 - a0) > 1e-6:
            self.path_arrow(xy, color=color, lw=1.0, head=8, gid=gid)
        else:
            self.curve(xy, color=color, lw=1.0, gid=gid)
        if label:
            am = 0.5 * (a0 + a1)
            self.text(np.asarray(centre) + label_r * radius * np.array([np.cos(am), np.sin(am)]), label,
                      color=color, size=size)

    def finish(self, pad=0.03):
        """Fit the limits to everything drawn (text included) and the figure to the drawing."""
        pts = np.concatenate([p.reshape(-1, 2) for p in self.points])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        margin = pad * max(hi - lo)
        lo, hi = lo - margin, hi + margin
        self._size = tuple(self.fig.get_size_inches())
        for _ in range(4):
            self._fit(lo, hi)
            renderer = self.fig.canvas.get_renderer()
            inv = self.ax.transData.inverted()
            boxes = [inv.transform(t.get_window_extent(renderer).corners()) for t in self.ax.texts
                     if t.get_text()]
            if not boxes:
                break
            corners = np.concatenate(boxes + [pts])
            new_lo = np.minimum(lo, corners.min(axis=0) - margin)
            new_hi = np.maximum(hi, corners.max(axis=0) + margin)
            if np.allclose(new_lo, lo) and np.allclose(new_hi, hi):
                break
            lo, hi = new_lo, new_hi
        self._fit(lo, hi)
        return self.fig

    def _fit(self, lo, hi):
        w, h = self._size
        ratio = (hi[1] - lo[1]) / (hi[0] - lo[0])
        if ratio > h / w:
            self.fig.set_size_inches(h / ratio, h)
        else:
            self.fig.set_size_inches(w, w * ratio)
        self.ax.set_xlim(lo[0], hi[0])
        self.ax.set_ylim(lo[1], hi[1])
        self.ax.apply_aspect()

    # -- 3D (orthographic) ----------------------------------------------------------------------
    def p(self, v):
        """Screen coordinates of space point(s) ``v`` (shape (3,) or (N, 3))."""
        return np.asarray(v, dtype=float) @ self.screen

    def line3(self, *pts, **kw):
        return self.line(*self.p(np.asarray(pts, dtype=float)), **kw)

    def curve3(self, pts, **kw):
        return self.curve(self.p(pts), **kw)

    def dashed3(self, a, b, **kw):
        return self.dashed(self.p(a), self.p(b), **kw)

    def arrow3(self, a, b, **kw):
        return self.arrow(self.p(a), self.p(b), **kw)

    def text3(self, v, s, **kw):
        return self.text(self.p(v), s, **kw)

    def axes3(self, length=1.0, labels=("$x$", "$y$", "$z$"), origin=(0, 0, 0), color=INK, lw=1.0, gid="space"):
        o = np.asarray(origin, dtype=float)
        for k, lab in enumerate(labels):
            if lab is None:
                continue
            tip = o + length * np.eye(3)[k]
            self.arrow3(o, tip, color=color, lw=lw, head=9, gid=f"{gid}-{k + 1}")
            self.text3(o + 1.13 * length * np.eye(3)[k], lab, color=color)

    def circle3(self, centre, normal, radius, n=120):
        """Points of the circle of ``radius`` about ``centre`` in the plane normal to ``normal``."""
        a, b = _plane_basis(normal)
        t = np.linspace(0, 2 * np.pi, n)
        return np.asarray(centre) + radius * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))

    def arc3(self, centre, u, v, radius, label=None, color=ANGLE, label_r=1.35, arrow=False, gid=None,
             size=FONT):
        """The arc from direction ``u`` to direction ``v`` (the short way), drawn in their plane."""
        pts, mid = _arc_points(centre, u, v, radius)
        if arrow:
            self.path_arrow(self.p(pts), color=color, lw=1.0, head=8, gid=gid)
        else:
            self.curve3(pts, color=color, lw=1.0, gid=gid)
        if label:
            self.text3(np.asarray(centre) + label_r * radius * mid, label, color=color, size=size)
        return pts

    def arc_about(self, centre, axis, start, angle, radius, label=None, color=ANGLE, label_r=1.35, arrow=True,
                  gid=None, size=FONT):
        """The arc swept by turning direction ``start`` by ``angle`` (right-handed) about ``axis``.

        This is how the angles of the package are defined (e.g. ``e3`` is ``z`` turned by ``theta``
        about the line of nodes), so the arc shows the sign of the angle as well as its size.
        """
        k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        u = np.asarray(start, dtype=float)
        u = u - (u @ k) * k
        u /= np.linalg.norm(u)
        w = np.cross(k, u)
        t = np.linspace(0.0, angle, max(8, int(60 * abs(angle) / np.pi) + 8))
        pts = np.asarray(centre) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), w))
        if arrow and abs(angle) > 1e-6:
            self.path_arrow(self.p(pts), color=color, lw=1.0, head=8, gid=gid)
        else:
            self.curve3(pts, color=color, lw=1.0, gid=gid)
        if label:
            mid = np.cos(angle / 2) * u + np.sin(angle / 2) * w
            self.text3(np.asarray(centre) + label_r * radius * mid, label, color=color, size=size)
        return pts

    def spin3(self, centre, axis, radius, label=None, color=MOTION, start=0.0, sweep=1.6 * np.pi,
              label_at=None, gid=None):
        """A rotation arrow about ``axis`` (right-handed), as a projected circular arc."""
        a, b = _plane_basis(axis)
        t = start + np.linspace(0, sweep, 80)
        pts = np.asarray(centre) + radius * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))
        self.path_arrow(self.p(pts), color=color, lw=1.1, head=9, gid=gid)
        if label:
            where = pts[0] if label_at is None else label_at
            self.text3(where, label, color=color)
        return pts

    def polygon3(self, pts, facecolor=BODY_FILL, edgecolor=INK, alpha=1.0, lw=0.8, zorder=1, gid=None):
        poly = Polygon(self.p(pts), closed=True, facecolor=facecolor, edgecolor=edgecolor, lw=lw,
                       alpha=alpha, zorder=zorder)
        self.ax.add_patch(poly)
        if gid:
            poly.set_gid(gid)
        self._track(self.p(pts))
        return poly


def _plane_basis(normal):
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    a = np.cross(n, helper)
    a /= np.linalg.norm(a)
    return a, np.cross(n, a)


def _arc_points(centre, u, v, radius, n=60):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    v = np.asarray(v, dtype=float)
    w = v - (v @ u) * u
    nw = np.linalg.norm(w)
    if nw < 1e-12:
        return np.asarray(centre) + radius * np.tile(u, (2, 1)), u
    w /= nw
    ang = np.arctan2(v @ w, v @ u)
    t = np.linspace(0, ang, n)
    pts = np.asarray(centre) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), w))
    return pts, np.cos(ang / 2) * u + np.sin(ang / 2) * w


def _screen_normal(d, toward=1):
    """Unit screen vector perpendicular to ``d``, on its right (``toward=1``) or left (-1)."""
    d = np.asarray(d, dtype=float)
    n = np.array([d[1], -d[0]])
    return toward * n / (np.linalg.norm(n) or 1.0)


def _angle(name, value):
    return finite(name, value)


def _zigzag(a, b, n=7, width=0.09, lead=0.12):
    """Points of a spring from ``a`` to ``b`` (2D) with ``n`` coils."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    L = np.linalg.norm(d)
    t = d / L
    nrm = np.array([-t[1], t[0]])
    s = np.concatenate([[0, lead], lead + (L - 2 * lead) * (np.arange(1, 2 * n + 1) - 0.5) / (2 * n),
                        [L - lead, L]])
    off = np.concatenate([[0, 0], width * (-1) ** np.arange(2 * n), [0, 0]])
    return a + np.outer(s, t) + np.outer(off, nrm)


# ============================================================================ one-dimensional
def spring_mass(*, x=0.35, rest_length=1.0, show_force=True):
    """A block of mass ``m`` on a frictionless floor, tied to a wall by a spring of stiffness ``k``.

    Parameters
    ----------
    x : float
        Displacement of the block from the equilibrium position, in units of the rest length
        (``x > 0`` stretches the spring); ``|x| < 0.8 rest_length``.
    rest_length : float
        Natural length of the spring (drawing units), > 0.
    show_force : bool
        Draw the restoring force ``-k x``.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$k$``, ``$m$``, ``$x$``, ``$x = 0$`` (and ``$-kx$``).

    Raises
    ------
    ValueError
        If ``x`` or ``rest_length`` is not finite, ``rest_length <= 0``, or ``|x| >= 0.8 rest_length``.

    Examples
    --------
    >>> from mechanics.diagrams import spring_mass
    >>> fig = spring_mass()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $k$, $m$, $x = 0$, $x$, $-kx$
    """
    L = positive("rest_length", rest_length)
    x = finite("x", x)
    if abs(x) >= 0.8 * L:
        raise ValueError(f"x must satisfy |x| < 0.8 rest_length = {0.8 * L:g}, got {x!r}")
    s = _Sketch(size=(5.0, 2.2))
    block = 0.36 * L
    h = 0.3 * L
    # wall and floor
    s.line((0, -0.05 * L), (0, 0.65 * L), lw=LW * 1.4)
    for u in np.linspace(-0.02, 0.6, 8) * L:
        s.line((0, u), (-0.07 * L, u - 0.07 * L), lw=0.7)
    s.line((0, 0), (L + 0.8 * L + block + 0.15 * L, 0), lw=LW)
    xe = L                                   # equilibrium: left face of the block
    xb = L + x * L
    s.curve(_zigzag((0, h / 2), (xb, h / 2), width=0.06 * L), gid="spring")
    s.text(((xb) / 2, h / 2 + 0.16 * L), "$k$")
    blk = Rectangle((xb, 0), block, h, facecolor=BODY_FILL, edgecolor=INK, lw=LW, zorder=4)
    blk.set_gid("block")
    s.ax.add_patch(blk)
    s._track((xb + block, h))
    s.text((xb + block / 2, h / 2), "$m$")
    s.dashed((xe, -0.34 * L), (xe, h + 0.12 * L))
    s.text((xe, h + 0.22 * L), "$x = 0$", size=FONT - 2, color=REF)
    y_arrow = -0.2 * L
    if abs(x) > 1e-9:
        s.arrow((xe, y_arrow), (xb, y_arrow), color=ANGLE, lw=1.0, head=9, gid="displacement")
    s.text(((xe + xb) / 2, y_arrow - 0.13 * L), "$x$", color=ANGLE)
    if show_force and abs(x) > 1e-9:
        xc, yf = xb + block / 2, h + 0.12 * L
        s.arrow((xc, yf), (xc - np.sign(x) * 0.4 * L, yf), color=FORCE, gid="force")
        s.text((xc - np.sign(x) * 0.2 * L, yf + 0.12 * L), "$-kx$", color=FORCE)
    return s.finish()


# ============================================================================ plane pendulums
def _rod_angle(theta):
    """Screen direction (radians from +x) of a rod at ``theta`` from the downward vertical."""
    return theta - np.pi / 2


def simple_pendulum(*, theta=0.5, l=1.0, show_forces=True):
    """A plane pendulum: a bob of mass ``m`` on a massless rod of length ``l``.

    Parameters
    ----------
    theta : float
        Angle of the rod from the downward vertical (rad), positive anticlockwise (the bob moves
        to ``x = l sin(theta) > 0``); the bob is at ``(l sin(theta), -l cos(theta))``.
    l : float
        Length of the rod (m), > 0.
    show_forces : bool
        Draw the weight ``mg`` and the rod tension ``T``.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\theta$``, ``$l$``, ``$m$`` (and ``$m\\mathbf{g}$``, ``$T$``); the bob is the
        circle with gid ``"bob"``.

    Examples
    --------
    >>> from mechanics.diagrams import simple_pendulum
    >>> fig = simple_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $l$, $\\theta$, $m$, $m\\mathbf{g}$, $T$
    """
    from .pendulums import SphericalPendulum

    theta = _angle("theta", theta)
    l = positive("l", l)
    r3 = SphericalPendulum(l=l).positions(np.array([theta, 0.0, 0.0, 0.0]))   # phi = 0: the x-z plane
    bob = np.array([r3[0], r3[2]])
    return _plane_pendulum(bob, l, theta, upward=False, show_forces=show_forces).finish()


def _plane_pendulum(bob, l, theta, *, upward, show_forces, angle_label=r"$\theta$", sketch=None):
    s = sketch or _Sketch(size=(3.8, 4.0))
    o = np.zeros(2)
    ref = np.array([0.0, 1.0 if upward else -1.0])
    s.pivot(o, width=0.45 * l, angle=np.pi if upward else 0.0)
    s.dashed(o, o + 1.1 * l * ref)
    s.line(o, bob, gid="rod")
    d = bob / l
    n = np.array([-d[1], d[0]])
    away = d - (d @ ref) * ref                 # from the reference vertical towards the rod
    n = n * (np.sign(n @ away) or 1.0)         # n: the side of the rod away from the vertical
    s.text(0.5 * bob + 0.12 * l * n, "$l$")
    a_ref = np.arctan2(ref[1], ref[0])
    a_rod = np.arctan2(d[1], d[0])
    da = (a_rod - a_ref + np.pi) % (2 * np.pi) - np.pi
    if abs(da) > 1e-3:
        s.arc(o, 0.32 * l, a_ref, a_ref + da, label=angle_label, gid="theta-arc")
    s.mass(bob, r=0.065 * l, gid="bob")
    s.text(bob + 0.16 * l * n + 0.05 * l * d, "$m$")
    if show_forces:
        s.arrow(bob, bob + np.array([0, -0.42 * l]), color=FORCE, gid="weight")
        s.text(bob + np.array([0.16 * l, -0.38 * l]), r"$m\mathbf{g}$", color=FORCE)
        if not upward:
            s.arrow(bob, bob - 0.34 * l * d, color=FORCE, gid="tension")
            s.text(bob - 0.3 * l * d - 0.12 * l * n, "$T$", color=FORCE)
    return s


def inverted_pendulum(*, theta=0.35, l=1.0, show_forces=True):
    """A pendulum above its pivot: ``theta`` is measured from the UPWARD vertical.

    Parameters
    ----------
    theta : float
        Angle of the rod from the upward vertical (rad), positive clockwise seen by the reader, so
        the bob is at ``(l sin(theta), l cos(theta))``; ``theta = 0`` is the unstable equilibrium.
    l : float
        Length of the rod (m), > 0.
    show_forces : bool
        Draw the weight.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\theta$``, ``$l$``, ``$m$`` (and ``$m\\mathbf{g}$``).

    Examples
    --------
    >>> from mechanics.diagrams import inverted_pendulum
    >>> fig = inverted_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $l$, $\\theta$, $m$, $m\\mathbf{g}$
    """
    theta = _angle("theta", theta)
    l = positive("l", l)
    bob = l * np.array([np.sin(theta), np.cos(theta)])
    s = _plane_pendulum(bob, l, -theta, upward=True, show_forces=show_forces)
    return s.finish()


def double_pendulum(*, theta1=0.6, theta2=1.1, l1=1.0, l2=1.0, m1=1.0, m2=1.0):
    """The planar double pendulum of the book (both angles from the downward vertical).

    Parameters
    ----------
    theta1, theta2 : float
        Angles of the upper and lower rods from the downward vertical (rad); the bobs are at
        :meth:`mechanics.DoublePendulum.positions` (``x = l sin(theta)``, ``y`` up).
    l1, l2 : float
        Rod lengths (m), > 0.
    m1, m2 : float
        Bob masses (kg), > 0; the drawn bob areas are proportional to the masses.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\theta_1$``, ``$\\theta_2$``, ``$l_1$``, ``$l_2$``, ``$m_1$``, ``$m_2$``; the bobs
        are circles with gids ``"bob1"``, ``"bob2"``.

    Examples
    --------
    >>> from mechanics.diagrams import double_pendulum
    >>> fig = double_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $l_1$, $\\theta_1$, $l_2$, $\\theta_2$, $m_1$, $m_2$, $O$
    """
    from .pendulums import DoublePendulum

    theta1, theta2 = _angle("theta1", theta1), _angle("theta2", theta2)
    dp = DoublePendulum(m1=m1, m2=m2, l1=l1, l2=l2)     # validates the lengths and masses
    r1, r2 = (np.asarray(r, dtype=float) for r in dp.positions(np.array([theta1, theta2, 0.0, 0.0])))
    scale = l1 + l2
    s = _Sketch(size=(4.2, 4.6))
    o = np.zeros(2)
    s.pivot(o, width=0.3 * scale)
    base = 0.05 * scale
    rad = {1: base * np.sqrt(m1 / max(m1, m2)), 2: base * np.sqrt(m2 / max(m1, m2))}
    for k, (a, b, th, lk, lab) in enumerate(((o, r1, theta1, l1, 1), (r1, r2, theta2, l2, 2)), start=1):
        s.dashed(a, a + np.array([0, -0.75 * lk - 0.1 * scale]))
        s.line(a, b, gid=f"rod{k}")
        d = (b - a) / lk
        n = np.array([-d[1], d[0]]) * (1 if th >= 0 else -1)
        s.text((a + b) / 2 + 0.06 * scale * n, f"$l_{k}$")
        if abs(th) > 1e-3:
            s.arc(a, 0.2 * scale if k == 1 else 0.17 * scale, -np.pi / 2, -np.pi / 2 + th,
                  label=rf"$\theta_{k}$", gid=f"theta{k}-arc")
    for k, r in ((1, r1), (2, r2)):
        s.mass(r, r=rad[k], gid=f"bob{k}")
        s.text(r + np.array([rad[k] + 0.08 * scale, 0.05 * scale]), f"$m_{k}$")
    s.text((0.02 * scale, 0.09 * scale), "$O$", size=FONT - 1, ha="left")
    return s.finish()


def cartesian_pendulum_diagram(*, theta=0.6, l=1.0):
    """The pendulum in Cartesian coordinates: bob at ``(x, y)`` on the constraint circle.

    The constraint ``x^2 + y^2 = l^2`` (dashed arc) is held by the rod tension ``T`` along the rod
    (towards the pivot); gravity ``mg`` points down. The axes are ``x`` right and ``y`` up with
    the pivot at the origin, so the bob is at ``(l sin(theta), -l cos(theta))``.

    Parameters
    ----------
    theta : float
        Angle of the rod from the downward vertical (rad), in ``(-pi/2, pi/2)`` so that the bob
        hangs below the pivot.
    l : float
        Rod length (m), > 0.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$\\mathbf{T}$``, ``$m\\mathbf{g}$``, ``$x^2 + y^2 = l^2$``, ``$m$``.

    Examples
    --------
    >>> from mechanics.diagrams import cartesian_pendulum_diagram
    >>> fig = cartesian_pendulum_diagram()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $y$, $x^2 + y^2 = l^2$, $x$, $y$, $\\mathbf{T}$, $m\\mathbf{g}$, $m$
    """
    theta = in_range("theta", theta, -np.pi / 2 + 1e-6, np.pi / 2 - 1e-6)
    l = positive("l", l)
    bob = l * np.array([np.sin(theta), -np.cos(theta)])
    s = _Sketch(size=(4.2, 4.2))
    o = np.zeros(2)
    # axes through the pivot
    s.arrow((-0.55 * l, 0), (1.05 * l, 0), lw=0.9, head=9, gid="x-axis")
    s.text((1.1 * l, 0.0), "$x$", ha="left")
    s.arrow((0, -1.25 * l), (0, 0.35 * l), lw=0.9, head=9, gid="y-axis")
    s.text((0.0, 0.43 * l), "$y$")
    t = np.linspace(-np.pi / 2 - 0.75, -np.pi / 2 + 0.95, 100)
    s.curve(l * np.column_stack([np.cos(t), np.sin(t)]), color=REF, lw=0.9, ls=(0, (4, 3)), gid="constraint")
    s.text(l * np.array([np.cos(t[0]), np.sin(t[0])]) + np.array([-0.05 * l, -0.12 * l]),
           "$x^2 + y^2 = l^2$", color=REF, size=FONT - 2, ha="right")
    s.line(o, bob, gid="rod")
    s.dashed(bob, (bob[0], 0), lw=0.7)
    s.dashed(bob, (0, bob[1]), lw=0.7)
    s.text((bob[0], 0.09 * l), "$x$", color=ANGLE, size=FONT - 1)
    s.text((-0.09 * l, bob[1]), "$y$", color=ANGLE, size=FONT - 1, ha="right")
    s.mass(bob, r=0.06 * l, gid="bob")
    d = bob / l
    s.arrow(bob, bob - 0.42 * l * d, color=FORCE, gid="tension")
    n = np.array([-d[1], d[0]])
    s.text(bob - 0.36 * l * d + 0.13 * l * n, r"$\mathbf{T}$", color=FORCE)
    s.arrow(bob, bob + np.array([0, -0.45 * l]), color=FORCE, gid="weight")
    s.text(bob + np.array([0.2 * l, -0.4 * l]), r"$m\mathbf{g}$", color=FORCE)
    s.text(bob + np.array([0.14 * l, 0.04 * l]), "$m$")
    return s.finish()


def driven_damped_pendulum(*, phi=0.7, l=1.0):
    """The driven damped pendulum ``phi'' + 2 beta phi' + omega0^2 sin(phi) = gamma omega0^2 cos(omega t)``.

    Drawn as a plane pendulum with ``phi`` from the downward vertical (bob at
    ``(l sin(phi), -l cos(phi))``), the drive torque about the pivot (a curved arrow,
    ``Gamma = gamma m g l cos(omega t)``) and the damping torque ``-2 beta m l^2 phi'`` opposing the
    angular velocity: the torques of the chapter's text (divided by the moment of inertia ``m l^2``
    they are the terms of the equation above).

    Parameters
    ----------
    phi : float
        Angle from the downward vertical (rad).
    l : float
        Rod length (m), > 0.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\varphi$``, ``$l$``, ``$m$``, ``$m\\mathbf{g}$``, the drive
        ``$\\gamma\\,mgl\\cos\\omega t$`` and the damping ``$-2\\beta\\,ml^2\\dot\\varphi$``.

    Examples
    --------
    >>> from mechanics.diagrams import driven_damped_pendulum
    >>> fig = driven_damped_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $l$, $\\varphi$, $m$, $m\\mathbf{g}$, drive $\\gamma\\,mgl\\cos\\omega t$, damping $-2\\beta\\,ml^2\\dot\\varphi$, $\\dot\\varphi$
    """
    phi = _angle("phi", phi)
    l = positive("l", l)
    bob = l * np.array([np.sin(phi), -np.cos(phi)])
    s = _Sketch(size=(4.6, 4.2))
    _plane_pendulum(bob, l, phi, upward=False, show_forces=False, angle_label=r"$\varphi$", sketch=s)
    s.arrow(bob, bob + np.array([0, -0.38 * l]), color=FORCE, gid="weight")
    s.text(bob + np.array([0.17 * l, -0.36 * l]), r"$m\mathbf{g}$", color=FORCE)
    # drive torque: a curved arrow around the pivot, above it
    t = np.linspace(np.pi * 0.95, np.pi * 0.05, 60)
    s.path_arrow(0.2 * l * np.column_stack([np.cos(t), np.sin(t)]) + np.array([0, 0.1 * l]), color=FORCE,
                 gid="drive")
    s.text((0.0, 0.43 * l), r"drive $\gamma\,mgl\cos\omega t$", color=FORCE, size=FONT - 1)
    # damping: opposes the velocity of the bob (tangent, direction of increasing phi)
    tangent = np.array([np.cos(phi), np.sin(phi)])
    sgn = -1.0
    a = bob + 0.12 * l * tangent * sgn
    s.arrow(a, a + 0.3 * l * tangent * sgn, color=MOTION, gid="damping")
    s.text(a + 0.3 * l * tangent * sgn + np.array([-0.02 * l, -0.12 * l]),
           r"damping $-2\beta\,ml^2\dot\varphi$", color=MOTION, size=FONT - 1, ha="right")
    s.text(bob + 0.2 * l * tangent + np.array([0.0, 0.1 * l]), r"$\dot\varphi$", color=ANGLE, size=FONT - 1)
    s.arrow(bob + 0.1 * l * tangent, bob + 0.3 * l * tangent, color=ANGLE, lw=1.0, head=8, gid="velocity")
    return s.finish()


def bead_on_hoop_diagram(*, theta=0.8, R=1.0, omega=1.0):
    """A bead on a circular hoop of radius ``R`` spinning at ``omega`` about its vertical diameter.

    Parameters
    ----------
    theta : float
        Angle of the bead from the bottom of the hoop, measured at the hoop's centre (rad): the
        bead is at ``(R sin(theta), -R cos(theta))`` from the centre in the hoop's plane.
    R : float
        Hoop radius (m), > 0.
    omega : float
        Spin rate (rad/s), >= 0; its sign-free size only sets the label, the arrow shows the sense.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$R$``, ``$\\theta$``, ``$\\omega$``, ``$m$``, ``$\\mathbf{g}$``.

    Examples
    --------
    >>> from mechanics.diagrams import bead_on_hoop_diagram
    >>> fig = bead_on_hoop_diagram()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $\\omega$, $R$, $\\theta$, $m$, $\\mathbf{g}$
    """
    theta = _angle("theta", theta)
    R = positive("R", R)
    nonnegative("omega", omega)
    s = _Sketch(size=(3.8, 4.4))
    c = np.zeros(2)
    t = np.linspace(0, 2 * np.pi, 200)
    s.curve(R * np.column_stack([np.cos(t), np.sin(t)]), lw=LW * 1.3, gid="hoop")
    # the vertical axis with the spin arrow at the top
    s.line((0, -1.35 * R), (0, 1.45 * R), lw=0.9, color=INK, ls=(0, (6, 2, 1, 2)))
    tt = np.linspace(-0.75 * np.pi, 1.25 * np.pi * 0.8, 80)
    top = np.column_stack([0.22 * R * np.cos(tt), 1.3 * R + 0.07 * R * np.sin(tt)])
    s.path_arrow(top, color=MOTION, gid="spin")
    s.text((0.36 * R, 1.36 * R), r"$\omega$", color=MOTION, ha="left")
    bead = R * np.array([np.sin(theta), -np.cos(theta)])
    s.dashed(c, (0, -R))
    s.line(c, bead, lw=0.9, gid="radius")
    d = bead / R
    n = np.array([-d[1], d[0]])
    s.text(0.55 * bead - 0.1 * R * n * np.sign(theta or 1.0), "$R$")
    if abs(theta) > 1e-3:
        s.arc(c, 0.3 * R, -np.pi / 2, -np.pi / 2 + theta, label=r"$\theta$", gid="theta-arc")
    s.mass(bead, r=0.06 * R, gid="bead")
    s.text(bead + 0.16 * R * d, "$m$")
    s.arrow((1.2 * R, 0.9 * R), (1.2 * R, 0.45 * R), color=FORCE, gid="gravity")
    s.text((1.3 * R, 0.68 * R), r"$\mathbf{g}$", color=FORCE, ha="left")
    return s.finish()


def virtual_displacement_diagram(*, x=0.55, curvature=1.2, displacement=0.5):
    """A virtual displacement tangent to a constraint curve, and the ideal constraint force normal to it.

    The constraint is the smooth curve (or the cross-section of a surface) ``y = curvature x^2 / 2``
    at a frozen time, with the allowed side above it (the hatched side is the material of the
    surface). A particle sits on it at ``P = (x, curvature x^2 / 2)``. The drawing shows the
    tangent line at ``P`` (dashed), a virtual displacement ``delta r`` along the unit tangent
    ``(1, curvature x) / sqrt(1 + curvature^2 x^2)``, the constraint force ``C`` of a frictionless
    surface along the unit normal ``(-curvature x, 1) / sqrt(1 + curvature^2 x^2)`` (into the allowed
    side), and the right angle between them: ``C . delta r = 0``, the statement that an ideal
    constraint does no virtual work. A faint point on the curve near the tip of ``delta r`` marks a
    nearby allowed position: the curve and its tangent part only at second order in ``|delta r|``.

    Parameters
    ----------
    x : float
        Abscissa of the particle on the curve (m), in ``[-1, 1]``.
    curvature : float
        Curvature of the curve at its lowest point (1/m), > 0, at most 3.
    displacement : float
        Drawn length of the virtual displacement ``delta r`` (m), in ``(0, 0.8]``; it stands for an
        infinitesimal one.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$m$``, ``$\\delta\\mathbf{r}$``, ``$\\mathbf{C}$``, ``$g(\\mathbf{r}) = 0$``,
        ``tangent line`` and ``$\\mathbf{C}\\cdot\\delta\\mathbf{r} = 0$``. Gids: ``"constraint"``
        (the curve), ``"particle"`` (a Circle at ``P``), ``"tangent"`` (the dashed line),
        ``"displacement"`` and ``"constraint-force"`` (arrows starting at ``P``), ``"right-angle"``
        and ``"nearby"`` (the allowed position near the tip of ``delta r``). The figure also carries
        ``fig.geometry``, a dict with the drawn ``"point"``, unit ``"tangent"`` and unit ``"normal"``.

    Raises
    ------
    ValueError
        If ``x``, ``curvature`` or ``displacement`` is not finite or out of its range (the message
        names the argument).

    Examples
    --------
    >>> from mechanics.diagrams import virtual_displacement_diagram
    >>> fig = virtual_displacement_diagram()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $g(\\mathbf{r}) = 0$, tangent line, $m$, $\\delta\\mathbf{r}$, $\\mathbf{C}$, $\\mathbf{C}\\cdot\\delta\\mathbf{r} = 0$
    >>> geo = fig.geometry
    >>> float(round(abs(geo["tangent"] @ geo["normal"]), 12))   # the force does no work along delta r
    0.0
    """
    x = in_range("x", x, -1.0, 1.0)
    k = in_range("curvature", curvature, 0.0, 3.0)
    if k <= 0.0:
        raise ValueError(f"curvature must be positive (> 0), got {curvature!r}")
    d = finite("displacement", displacement)
    if not 0.0 < d <= 0.8:
        raise ValueError(f"displacement must lie in (0, 0.8], got {displacement!r}")
    s = _Sketch(size=(4.6, 3.6))
    curve_y = lambda u: 0.5 * k * u ** 2        # noqa: E731  the constraint g = y - k x^2/2 = 0
    xs = np.linspace(-1.1, 1.1, 201)
    pts = np.column_stack([xs, curve_y(xs)])
    s.curve(pts, lw=LW * 1.4, gid="constraint")
    # hatching below the curve: the side the particle may not enter
    for u in np.linspace(-1.05, 1.05, 22):
        tan_u = np.array([1.0, k * u]) / np.hypot(1.0, k * u)
        nrm_u = np.array([-tan_u[1], tan_u[0]])
        a = np.array([u, curve_y(u)])
        s.line(a, a - 0.09 * nrm_u - 0.06 * tan_u, lw=0.7, color=REF)
    start = pts[0] if x >= 0 else pts[-1]              # label the branch away from the particle
    s.text(start + np.array([0.0, 0.1]), r"$g(\mathbf{r}) = 0$", size=FONT - 1)
    P = np.array([x, curve_y(x)])
    tangent = np.array([1.0, k * x]) / np.hypot(1.0, k * x)
    normal = np.array([-tangent[1], tangent[0]])          # into the allowed side (y above the curve)
    # the tangent line at P, dashed
    reach = max(0.95, 1.35 * d)
    s.dashed(P - 0.8 * reach * tangent, P + reach * tangent, lw=0.9, gid="tangent")
    s.text(P - 0.8 * reach * tangent - 0.12 * normal, "tangent line", color=REF, size=FONT - 3)
    # a nearby allowed position: the point of the curve below the tip of delta r
    tip = P + d * tangent
    u = tip[0]
    for _ in range(20):                                  # the curve point whose normal passes through the tip
        f = (u - tip[0]) + k * u * (curve_y(u) - tip[1])
        df = 1.0 + k * (curve_y(u) - tip[1]) + (k * u) ** 2
        u -= f / df
    near = np.array([u, curve_y(u)])
    nearby = Circle(tuple(near), 0.035, facecolor="white", edgecolor=INK, lw=0.9, zorder=5)
    s.ax.add_patch(nearby)
    nearby.set_gid("nearby")
    s.line(tip, near, lw=0.7, color=REF, ls=(0, (1, 1.5)))
    s.mass(P, r=0.05, gid="particle")
    s.text(P - 0.17 * normal - 0.08 * tangent, "$m$")
    # the virtual displacement along the tangent, the constraint force along the normal
    s.arrow(P, tip, color=MOTION, lw=LW * 1.2, gid="displacement")
    s.text(P + 0.6 * d * tangent - 0.13 * normal, r"$\delta\mathbf{r}$", color=MOTION)
    force = 0.6
    s.arrow(P, P + force * normal, color=FORCE, lw=LW * 1.2, gid="constraint-force")
    s.text(P + 1.1 * force * normal + 0.02 * tangent, r"$\mathbf{C}$", color=FORCE)
    # the right angle between them
    e = 0.09
    corner = np.array([P + e * tangent, P + e * (tangent + normal), P + e * normal])
    s.curve(corner, lw=0.9, color=INK, gid="right-angle")
    s.text(P + (1.1 * force + 0.28) * normal, r"$\mathbf{C}\cdot\delta\mathbf{r} = 0$", size=FONT - 1)
    fig = s.finish()
    fig.geometry = {"point": P, "tangent": tangent, "normal": normal}
    return fig


# ============================================================================ three-dimensional
DEFAULT_CAMERA = (np.radians(18.0), np.radians(32.0))


def _floor(s, z=0.0, half=1.0, centre=(0.0, 0.0)):
    cx, cy = centre
    quad = np.array([[cx - half, cy - half, z], [cx + half, cy - half, z], [cx + half, cy + half, z],
                     [cx - half, cy + half, z]])
    return s.polygon3(quad, facecolor="#f0f0f0", edgecolor="#c8c8c8", lw=0.6, zorder=0, gid="floor")


def spherical_pendulum(*, theta=0.6, phi=0.9, l=1.0, camera=DEFAULT_CAMERA):
    """The spherical pendulum: ``theta`` from the downward vertical, ``phi`` the azimuth about ``z``.

    Parameters
    ----------
    theta : float
        Polar angle of the rod from the downward vertical ``-z`` (rad), in ``[0, pi]``.
    phi : float
        Azimuth of the bob about the upward ``z`` axis, from the ``x`` axis (rad).
    l : float
        Rod length (m), > 0.
    camera : (elev, azim)
        Viewing direction (rad), see :func:`mechanics.plotting.orthographic_view`.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\theta$``, ``$\\varphi$``, ``$l$``, ``$m$``. The bob
        (gid ``"bob"``) is drawn at :meth:`mechanics.SphericalPendulum.positions`.

    Examples
    --------
    >>> from mechanics.diagrams import spherical_pendulum
    >>> fig = spherical_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $y$, $z$, $\\varphi$, $\\theta$, $l$, $m$, $O$
    """
    from .pendulums import SphericalPendulum

    theta = in_range("theta", theta, 0.0, np.pi)
    phi = _angle("phi", phi)
    l = positive("l", l)
    bob = SphericalPendulum(l=l).positions(np.array([theta, phi, 0.0, 0.0]))
    s = _Sketch(size=(4.2, 4.6), camera=camera)
    o = np.zeros(3)
    _floor(s, 0.0, 0.35 * l)                     # the ceiling the pendulum hangs from
    s.axes3(0.55 * l)
    s.dashed3(o, (0, 0, -1.15 * l))
    c = np.array([0.0, 0.0, bob[2]])             # the centre of the bob's circle of latitude
    rho = np.hypot(bob[0], bob[1])
    if rho > 1e-6:
        s.curve3(s.circle3(c, (0, 0, 1), rho), color=REF, lw=0.7, ls=(0, (1, 2)), gid="latitude")
        s.dashed3(c, c + np.array([0.75 * l, 0, 0]), lw=0.8)
        s.dashed3(c, bob, lw=0.8)
        s.arc_about(c, (0, 0, 1), (1, 0, 0), phi, 0.3 * l, label=r"$\varphi$", gid="phi-arc")
        s.arc3(o, (0, 0, -1), bob, 0.42 * l, label=r"$\theta$", gid="theta-arc", label_r=1.3)
    s.line3(o, bob, gid="rod")
    mid = 0.5 * bob
    s.text(s.p(mid) + 0.09 * l * np.array([1.0, 0.2]), "$l$")
    s.mass(s.p(bob), r=0.055 * l, gid="bob")
    s.text(s.p(bob) + np.array([0.12 * l, -0.05 * l]), "$m$")
    s.text(s.p(o) + np.array([-0.08 * l, 0.06 * l]), "$O$", size=FONT - 1)
    return s.finish()


def _body_axes(s, R, length, labels=(r"$\mathbf{e}_1$", r"$\mathbf{e}_2$", r"$\mathbf{e}_3$"), color=ANGLE,
               origin=(0, 0, 0), gid="body"):
    o = np.asarray(origin, dtype=float)
    for k in range(3):
        tip = o + length * R[k]
        s.arrow3(o, tip, color=color, lw=1.3, head=10, gid=f"{gid}-{k + 1}", zorder=4)
        s.text3(o + 1.14 * length * R[k], labels[k], color=color)


def rigid_body_frames(*, phi=0.5, theta=0.55, psi=0.35, half_widths=(0.6, 0.38, 0.2), camera=DEFAULT_CAMERA):
    """A rigid body with the space frame ``x, y, z`` and the body frame ``e1, e2, e3``.

    The body is a box centred at the origin ``O`` (which both frames share); its axes are the
    rows of :func:`mechanics.rotations.euler_matrix` ``(phi, theta, psi)``: ``e_a = R_ab e~_b``.

    Parameters
    ----------
    phi, theta, psi : float
        ZXZ Euler angles of the body (rad).
    half_widths : (float, float, float)
        Half side lengths of the box along ``e1, e2, e3``, > 0.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\mathbf{e}_1$``, ``$\\mathbf{e}_2$``, ``$\\mathbf{e}_3$``, ``$O$``;
        body axes with gids ``"body-1"`` to ``"body-3"``.

    Examples
    --------
    >>> from mechanics.diagrams import rigid_body_frames
    >>> fig = rigid_body_frames()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $y$, $z$, $\\mathbf{e}_1$, $\\mathbf{e}_2$, $\\mathbf{e}_3$, $O$
    """
    from .rotations import euler_matrix

    R = euler_matrix(_angle("phi", phi), _angle("theta", theta), _angle("psi", psi))
    faces, normals = box_faces(half_widths)
    s = _Sketch(size=(4.4, 4.4), camera=camera)
    s.axes3(1.25, color="#555555")
    _box(s, faces, normals, R)
    _body_axes(s, R, 1.0)
    s.text(s.p(np.zeros(3)) + np.array([-0.1, -0.08]), "$O$", size=FONT - 1)
    return s.finish()


def _box(s, faces, normals, R, fill=BODY_FILL, alpha=0.75):
    """Draw the visible faces of a box (body coordinates -> space by ``R``)."""
    for face, n in zip(faces, normals):
        n_space = n @ R
        if n_space @ s.view > 1e-9:
            shade = 0.82 + 0.18 * max(0.0, n_space @ np.array([0.3, -0.2, 0.93]))
            rgb = np.clip(np.array([0.86, 0.9, 0.94]) * shade, 0, 1)
            s.polygon3(face @ R, facecolor=rgb, edgecolor=INK, lw=0.8, alpha=alpha, zorder=1)


def euler_angles_diagram(*, phi=0.75, theta=0.6, psi=0.55, camera=(np.radians(20.0), np.radians(35.0))):
    """The ZXZ Euler angles: ``phi`` about ``z``, ``theta`` about the line of nodes, ``psi`` about ``e3``.

    The body frame is ``R = R3(psi) R1(theta) R3(phi)`` (:func:`mechanics.rotations.euler_matrix`,
    rows ``e1, e2, e3``). The line of nodes ``N = (cos phi, sin phi, 0)``, where the body's
    ``e1``-``e2`` plane cuts the ``x``-``y`` plane, is the ``x`` axis after the first rotation;
    ``phi`` is the angle from ``x`` to ``N``, ``theta`` from ``z`` to ``e3`` and ``psi`` from ``N``
    to ``e1``.

    Parameters
    ----------
    phi, theta, psi : float
        Euler angles (rad); ``theta`` in ``(0, pi)`` so that the line of nodes exists.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\mathbf{e}_1$``, ``$\\mathbf{e}_2$``, ``$\\mathbf{e}_3$``,
        ``$N$``, ``$\\phi$``, ``$\\theta$``, ``$\\psi$``; the line of nodes has gid ``"nodes"``.

    Examples
    --------
    >>> from mechanics.diagrams import euler_angles_diagram
    >>> fig = euler_angles_diagram()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $y$, $z$, $N$, $\\mathbf{e}_1$, $\\mathbf{e}_2$, $\\mathbf{e}_3$, $\\phi$, $\\theta$, $\\psi$
    """
    from .rotations import euler_matrix

    phi, psi = _angle("phi", phi), _angle("psi", psi)
    theta = in_range("theta", theta, 1e-3, np.pi - 1e-3)
    R = euler_matrix(phi, theta, psi)
    N = np.array([np.cos(phi), np.sin(phi), 0.0])
    s = _Sketch(size=(4.6, 4.6), camera=camera)
    o = np.zeros(3)
    # the two planes: space x-y and body e1-e2
    s.polygon3(s.circle3(o, (0, 0, 1), 1.0), facecolor="#eeeeee", edgecolor="#aaaaaa", alpha=0.8, zorder=0)
    s.polygon3(s.circle3(o, R[2], 1.0), facecolor=ANGLE, edgecolor=ANGLE, alpha=0.08, zorder=0, lw=0.7)
    s.axes3(1.3, color="#555555")
    s.line3(-1.2 * N, 1.2 * N, color=INK, lw=1.0, ls=(0, (5, 2, 1, 2)), gid="nodes")
    s.text3(1.32 * N, "$N$")
    _body_axes(s, R, 1.05)
    s.arc_about(o, (0, 0, 1), (1, 0, 0), phi, 0.55, label=r"$\phi$", gid="phi-arc")
    s.arc_about(o, N, (0, 0, 1), theta, 0.6, label=r"$\theta$", gid="theta-arc")
    s.arc_about(o, R[2], N, psi, 0.78, label=r"$\psi$", gid="psi-arc")
    return s.finish()


def heavy_top(*, theta=0.55, phi=0.9, psi=0.7, l=1.0, camera=(np.radians(16.0), np.radians(-72.0)),
              show_rates=True):
    """The heavy symmetric top on a fixed pivot; ``theta`` is measured from the UPWARD vertical.

    The figure axis is ``e3`` = the third row of :func:`mechanics.rotations.euler_matrix`
    ``(phi, theta, psi)``, ``(sin(theta) sin(phi), -sin(theta) cos(phi), cos(theta))`` (as in
    :meth:`mechanics.HeavySymmetricTop.locus`); the centre of mass is at ``l e3``. ``phi`` is the
    angle from ``x`` to the line of nodes ``N`` (horizontal, perpendicular to ``e3``), ``psi`` the
    angle from ``N`` to the body axis ``e1`` (a mark on the top's disc).

    Parameters
    ----------
    theta : float
        Tilt of the figure axis from the upward vertical (rad), in ``[0, pi/2]``.
    phi, psi : float
        Precession and spin angles (rad).
    l : float
        Pivot-to-centre-of-mass distance (m), > 0.
    camera : (elev, azim)
        Viewing direction (rad).
    show_rates : bool
        Draw the precession ``phi_dot`` (about ``z``) and spin ``psi_dot`` (about ``e3``) arrows.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\mathbf{e}_3$``, ``$\\theta$``, ``$\\phi$``, ``$\\psi$``,
        ``$l$``, ``$M\\mathbf{g}$``, ``$O$``, ``$N$`` (and ``$\\dot\\phi$``, ``$\\dot\\psi$``); the figure
        axis has gid ``"figure-axis"`` and runs from the pivot along ``e3``.

    Examples
    --------
    >>> from mechanics.diagrams import heavy_top
    >>> fig = heavy_top()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $z$, $N$, $\\phi$, $\\mathbf{e}_3$, $\\psi$, $\\theta$, $l$, $M\\mathbf{g}$, $O$, $\\dot\\phi$, $\\dot\\psi$
    """
    from scipy.spatial import ConvexHull

    from .rotations import euler_matrix

    theta = in_range("theta", theta, 0.0, np.pi / 2)
    phi, psi = _angle("phi", phi), _angle("psi", psi)
    l = positive("l", l)
    R = euler_matrix(phi, theta, psi)
    e1, e3 = R[0], R[2]
    N = np.array([np.cos(phi), np.sin(phi), 0.0])
    s = _Sketch(size=(4.4, 4.8), camera=camera)
    o = np.zeros(3)
    _floor(s, 0.0, 0.95 * l)
    s.axes3(0.8 * l, labels=("$x$", None, None), color="#555555")
    s.dashed3(o, (0, 0, 1.75 * l), zorder=3)
    s.text3((0, 0, 1.85 * l), "$z$", color="#555555")
    s.line3(-0.0 * N, 0.9 * l * N, color=INK, lw=0.9, ls=(0, (5, 2, 1, 2)), gid="nodes")
    s.text3(1.02 * l * N, "$N$")
    s.arc_about(o, (0, 0, 1), (1, 0, 0), phi, 0.45 * l, label=r"$\phi$", gid="phi-arc")
    # the body: a cone from the pivot to a disc of radius a at the centre of mass
    cm = l * e3
    a = 0.5 * l
    rim = s.circle3(cm, e3, a, n=180)
    pts = s.p(np.vstack([o, rim]))
    hull = pts[ConvexHull(pts).vertices]
    body = Polygon(hull, closed=True, facecolor=BODY_FILL, edgecolor=INK, lw=LW, zorder=2)
    s.ax.add_patch(body)
    disc_visible = e3 @ s.view > 0
    s.polygon3(rim, facecolor="#c7d5e3" if disc_visible else BODY_FILL, edgecolor=INK, lw=LW, zorder=2,
               gid="disc")
    s.line3(o, 1.8 * l * e3, color=INK, lw=1.0, ls=(0, (6, 2, 1, 2)), gid="figure-axis", zorder=3)
    s.text3(1.9 * l * e3, r"$\mathbf{e}_3$")
    if disc_visible:
        s.line3(cm, cm + a * e1, color=INK, lw=1.0, zorder=3, gid="mark")
        s.dashed3(cm, cm + a * N, lw=0.8, zorder=3)
        s.arc_about(cm, e3, N, psi, 0.55 * a, label=r"$\psi$", gid="psi-arc", size=FONT - 1)
    s.arc_about(o, N, (0, 0, 1), theta, 0.55 * l, label=r"$\theta$", gid="theta-arc")
    s.mass(s.p(cm), r=0.03 * l, gid="cm")
    side = np.cross(e3, s.view)
    side = side / (np.linalg.norm(side) or 1.0)
    s.text(s.p(0.3 * l * e3) + 0.09 * l * _screen_normal(s.p(e3), toward=-1), "$l$")
    s.arrow3(cm, cm + np.array([0, 0, -0.55 * l]), color=FORCE, gid="weight", zorder=4)
    s.text(s.p(cm + np.array([0, 0, -0.45 * l])) + np.array([-0.17 * l, 0.0]), r"$M\mathbf{g}$", color=FORCE,
           bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.6))
    s.text(s.p(o) + np.array([-0.09 * l, -0.07 * l]), "$O$", size=FONT - 1)
    if show_rates:
        s.spin3((0, 0, 1.6 * l), (0, 0, 1), 0.15 * l, label=None, gid="precession")
        s.text(s.p((0, 0, 1.6 * l)) + np.array([-0.27 * l, 0.0]), r"$\dot\phi$", color=MOTION)
        s.spin3(1.62 * l * e3, e3, 0.12 * l, label=None, gid="spin")
        s.text(s.p(1.62 * l * e3) + 0.24 * l * _screen_normal(s.p(e3), toward=1), r"$\dot\psi$", color=MOTION)
    return s.finish()


def feynman_plate(*, theta=0.35, camera=(np.radians(12.0), np.radians(-8.0))):
    """Feynman's wobbling plate: a thin disc whose normal ``e3`` is tilted by ``theta`` from ``L``.

    The angular momentum ``L`` is vertical and fixed; the plate's normal ``e3`` circles it (the
    *wobble*, ``phi_dot``) while the plate turns about ``e3`` relative to the wobble (the *spin*,
    ``psi_dot``). The angular velocity ``omega`` is taken from
    :func:`mechanics.tops.free_top_initial_state` for a uniform disc (``I3 = 2 I1``): it lies in the
    plane of ``L`` and ``e3``, on the far side of ``L`` from ``e3`` (``tan`` of its angle to ``e3`` is
    ``(I3/I1) tan(theta)``).

    Parameters
    ----------
    theta : float
        Tilt of the plate's normal from ``L`` (rad), in ``(0, pi/2)``.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\mathbf{L}$``, ``$\\mathbf{e}_3$``, ``$\\boldsymbol{\\omega}$``, ``$\\theta$``,
        ``wobble $\\dot\\phi$``, ``spin $\\dot\\psi$``; arrows with gids ``"L"``, ``"e3"``, ``"omega"``
        (``omega`` drawn with length 1.1, ``L`` 1.5, ``e3`` 1.2).

    Examples
    --------
    >>> from mechanics.diagrams import feynman_plate
    >>> fig = feynman_plate()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $\\mathbf{L}$, $\\mathbf{e}_3$, $\\boldsymbol{\\omega}$, $\\theta$, wobble $\\dot\\phi$, spin $\\dot\\psi$
    """
    from .inertia import disc_inertia
    from .tops import free_top_initial_state

    theta = in_range("theta", theta, 1e-3, np.pi / 2 - 1e-3)
    I1, _, I3 = disc_inertia(1.0, 1.0)
    omega_body, R0 = free_top_initial_state(I1, I3, 1.0, theta)
    omega = R0.T @ omega_body                      # space components
    e3 = R0[2]
    L = R0.T @ (np.array([I1, I1, I3]) * omega_body)
    s = _Sketch(size=(4.4, 4.4), camera=camera)
    o = np.zeros(3)
    rim = s.circle3(o, e3, 1.0, n=200)
    s.polygon3(rim, facecolor="#e8eef4", edgecolor=INK, lw=LW, zorder=1, gid="plate")
    inner = s.circle3(o, e3, 0.72, n=200)
    s.curve3(inner, color="#9aa7b4", lw=0.7)
    s.mass(s.p(0.86 * R0[0]), r=0.03, color=FORCE, gid="medallion")
    s.arrow3(o, 1.5 * L / np.linalg.norm(L), color=INK, gid="L", zorder=4)
    s.text3(1.62 * L / np.linalg.norm(L), r"$\mathbf{L}$")
    s.arrow3(o, 1.2 * e3, color=ANGLE, gid="e3", zorder=4)
    s.text3(1.32 * e3, r"$\mathbf{e}_3$", color=ANGLE)
    w = omega / np.linalg.norm(omega)
    s.arrow3(o, 1.1 * w, color=MOTION, gid="omega", zorder=4)
    s.text3(1.2 * w, r"$\boldsymbol{\omega}$", color=MOTION)
    s.arc3(o, L, e3, 0.75, label=r"$\theta$", label_r=1.22, size=FONT - 1)
    zL = L / np.linalg.norm(L)
    s.spin3(1.36 * zL, zL, 0.2, start=-0.6, sweep=1.5 * np.pi, gid="wobble")
    s.text(s.p(1.36 * zL) + np.array([0.28, 0.02]), r"wobble $\dot\phi$", color=MOTION, ha="left",
           size=FONT - 1)
    s.spin3(1.02 * e3, e3, 0.16, start=2.2, sweep=-1.4 * np.pi, gid="spin")
    s.text(s.p(1.02 * e3) + np.array([-0.3, 0.0]), r"spin $\dot\psi$", color=MOTION, ha="right",
           size=FONT - 1)
    return s.finish()


def hula_hoop(*, x0=1.0, r=0.3, camera=(np.radians(24.0), np.radians(-60.0))):
    """The hula hoop: a solid torus of major radius ``x0`` and tube radius ``r``, cut open.

    The tube is the disc of radius ``r`` centred at distance ``x0`` from the symmetry axis ``e3``
    (the report's construction: a disc in the ``x``-``z`` plane at ``(x0, 0, 0)`` swept about
    ``z``). A quarter of the torus facing the reader is cut away to show two cross-sections.

    Parameters
    ----------
    x0 : float
        Major radius (m), > 0.
    r : float
        Tube radius (m), ``0 < r <= x0``.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x_0$``, ``$r$``, ``$\\mathbf{e}_3$``, ``$O$``.

    Raises
    ------
    ValueError
        If ``x0`` is not positive, ``r`` is negative, or ``r > x0``.

    Examples
    --------
    >>> from mechanics.diagrams import hula_hoop
    >>> fig = hula_hoop()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $\\mathbf{e}_3$, $x_0$, $r$, $O$
    """
    x0 = positive("x0", x0)
    r = positive("r", r)
    if r > x0:
        raise ValueError(f"r (tube radius) must not exceed x0 (major radius): r = {r:g} > x0 = {x0:g}")
    s = _Sketch(size=(4.8, 3.6), camera=camera)
    view = s.view
    az_view = np.arctan2(view[1], view[0])
    cut0, cut1 = az_view - np.pi / 4, az_view + np.pi / 4      # the removed quarter faces the camera
    nu, nv = 72, 28
    u = np.linspace(cut1, cut0 + 2 * np.pi, nu + 1)
    v = np.linspace(0, 2 * np.pi, nv + 1)
    light = np.array([-0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    quads = []
    for i in range(nu):
        for j in range(nv):
            uu = (u[i], u[i + 1], u[i + 1], u[i])
            vv = (v[j], v[j], v[j + 1], v[j + 1])
            pts = np.array([[(x0 + r * np.cos(b)) * np.cos(a), (x0 + r * np.cos(b)) * np.sin(a), r * np.sin(b)]
                            for a, b in zip(uu, vv)])
            am, bm = 0.5 * (u[i] + u[i + 1]), 0.5 * (v[j] + v[j + 1])
            n = np.array([np.cos(bm) * np.cos(am), np.cos(bm) * np.sin(am), np.sin(bm)])
            if n @ view <= 0:
                continue
            quads.append((pts.mean(axis=0) @ view, pts, 0.55 + 0.45 * max(0.0, n @ light)))
    # the two cut faces: discs in the meridian planes at cut0 and cut1
    for a, sign in ((cut0, 1.0), (cut1, -1.0)):
        radial = np.array([np.cos(a), np.sin(a), 0.0])
        normal = sign * np.array([-np.sin(a), np.cos(a), 0.0])   # outward from the remaining body
        if normal @ view > 0:
            ring = np.array([x0 * radial + r * (np.cos(b) * radial + np.sin(b) * np.array([0, 0, 1.0]))
                             for b in np.linspace(0, 2 * np.pi, 60)])
            quads.append((x0 * radial @ view, ring, -1.0))
    for _, pts, shade in sorted(quads, key=lambda q: q[0]):
        if shade < 0:
            s.polygon3(pts, facecolor="#c9a27a", edgecolor=INK, lw=0.8, zorder=2, gid="section")
        else:
            rgb = np.clip(np.array([0.80, 0.86, 0.93]) * shade + 0.1, 0, 1)
            s.polygon3(pts, facecolor=rgb, edgecolor=rgb, lw=0.3, zorder=2)
    o = np.zeros(3)
    s.line3((0, 0, -0.8 * x0), (0, 0, 1.0 * x0), color=INK, lw=1.0, ls=(0, (6, 2, 1, 2)), zorder=3)
    s.arrow3((0, 0, 1.0 * x0), (0, 0, 1.25 * x0), color=INK, head=10, zorder=3)
    s.text3((0, 0, 1.36 * x0), r"$\mathbf{e}_3$")
    # dimensions on the cut face that the camera sees
    a = cut1 if (np.array([np.sin(cut1), -np.cos(cut1), 0.0]) @ view > 0) else cut0
    radial = np.array([np.cos(a), np.sin(a), 0.0])
    c = x0 * radial
    s.line3(o, c, color=ANGLE, lw=1.1, zorder=4, gid="x0")
    s.mass(s.p(c), r=0.018 * x0, color=ANGLE)
    s.text(s.p(0.5 * c) + np.array([0.0, 0.09 * x0]), "$x_0$", color=ANGLE)
    tip = c + r * (np.cos(0.9) * radial + np.sin(0.9) * np.array([0, 0, 1.0]))
    s.line3(c, tip, color=FORCE, lw=1.1, zorder=4, gid="r")
    s.text(s.p(tip) + 0.1 * x0 * _screen_normal(s.p(tip - c), toward=-1) + np.array([0.0, 0.05 * x0]), "$r$",
           color=FORCE)
    s.text(s.p(o) + np.array([-0.08 * x0, -0.08 * x0]), "$O$", size=FONT - 1)
    return s.finish()


def inertia_box(*, a=1.2, b=0.8, c=0.45, phi=0.0, theta=0.0, psi=0.0,
                camera=(np.radians(22.0), np.radians(-58.0))):
    """A uniform box with side lengths ``a, b, c`` and its principal axes ``e1, e2, e3`` through the centre.

    Parameters
    ----------
    a, b, c : float
        Side lengths along ``e1, e2, e3`` (m), > 0 (the principal moments are
        :func:`mechanics.inertia.cuboid_inertia` ``(m, a, b, c)``).
    phi, theta, psi : float
        ZXZ Euler angles of the box in the space frame (rad); 0 puts ``e1, e2, e3`` along ``x, y, z``.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$a$``, ``$b$``, ``$c$``, ``$\\mathbf{e}_1$``, ``$\\mathbf{e}_2$``, ``$\\mathbf{e}_3$``,
        ``CM``.

    Examples
    --------
    >>> from mechanics.diagrams import inertia_box
    >>> fig = inertia_box()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $\\mathbf{e}_1$, $\\mathbf{e}_2$, $\\mathbf{e}_3$, CM, $a$, $b$, $c$
    """
    from .rotations import euler_matrix

    a, b, c = positive("a", a), positive("b", b), positive("c", c)
    R = euler_matrix(_angle("phi", phi), _angle("theta", theta), _angle("psi", psi))
    hw = np.array([a, b, c]) / 2
    faces, normals = box_faces(hw)
    s = _Sketch(size=(4.6, 3.8), camera=camera)
    # hidden parts of the axes first (dashed), then the faces, then the visible parts
    for k in range(3):
        s.line3(-hw[k] * R[k], hw[k] * R[k], color=ANGLE, lw=0.8, ls=(0, (3, 2)), zorder=0)
    _box(s, faces, normals, R, alpha=0.6)
    length = max(hw) * 0.55
    for k, lab in enumerate((r"$\mathbf{e}_1$", r"$\mathbf{e}_2$", r"$\mathbf{e}_3$")):
        s.arrow3(hw[k] * R[k], (hw[k] + length) * R[k], color=ANGLE, lw=1.3, head=10, gid=f"body-{k + 1}",
                 zorder=4)
        s.text3((hw[k] + 1.2 * length) * R[k], lab, color=ANGLE)
    s.mass(s.p(np.zeros(3)), r=0.025 * max(hw), gid="cm")
    s.text(s.p(np.zeros(3)) + np.array([0.06, -0.08]) * max(hw), "CM", size=FONT - 3)
    # dimension labels at the midpoints of three edges that meet at a visible corner
    corner = np.array([np.sign((R[k] @ s.view) or 1.0) for k in range(3)]) * hw
    centre2 = s.p(np.zeros(3))
    k_up = int(np.argmax([abs(s.p(R[k])[1]) for k in range(3)]))   # the most vertical axis on screen
    for k, lab in enumerate(("$a$", "$b$", "$c$")):
        mid = corner.copy()
        if k != k_up:            # label the bottom edges, which are on the outline
            mid[k_up] = -np.sign(s.p(R[k_up])[1]) * hw[k_up]
        mid[k] = 0.0
        mid2 = s.p(mid @ R)
        n = _screen_normal(s.p(R[k]))
        n = n * (np.sign(n @ (mid2 - centre2)) or 1.0)
        s.text(mid2 + 0.14 * max(hw) * n, lab)
    return s.finish()


def foucault_pendulum(*, latitude=np.radians(48.0), camera=(np.radians(16.0), np.radians(-60.0))):
    """The Earth turning at ``Omega`` about its axis, and the local frame of a Foucault pendulum.

    At a point of latitude ``lambda`` the local axes are ``x`` east, ``y`` north and ``z`` up (the
    axes of :class:`mechanics.pendulums.FoucaultPendulum`, ``y = (x, y, x', y')``). Only the
    vertical component ``Omega sin(lambda)`` of the Earth's rotation turns the swing plane; the curved
    arrow shows the sense of the precession, clockwise seen from above in the northern hemisphere
    and anticlockwise in the southern.

    Parameters
    ----------
    latitude : float
        Latitude ``lambda`` of the pendulum (rad), in ``[-pi/2, pi/2]``.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\boldsymbol{\\Omega}$``, ``$\\lambda$``, ``$x$ (east)``, ``$y$ (north)``, ``$z$``,
        ``$\\Omega\\sin\\lambda$``, ``equator``; the local axes have gids ``"east"``, ``"north"``, ``"up"``
        (drawn with length 0.5, the Earth's radius is 1) and ``fig.local_frame`` holds their space
        components (``z`` along the Earth's axis).

    Examples
    --------
    >>> from mechanics.diagrams import foucault_pendulum
    >>> fig = foucault_pendulum()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    equator, $\\boldsymbol{\\Omega}$, $\\lambda$, $x$ (east), $y$ (north), $z$, $\\Omega\\sin\\lambda$
    """
    lam = in_range("latitude", latitude, -np.pi / 2, np.pi / 2)
    s = _Sketch(size=(4.6, 4.6), camera=camera)
    view = s.view
    t = np.linspace(0, 2 * np.pi, 240)
    outline = np.column_stack([np.cos(t), np.sin(t)])
    disc = Polygon(outline, closed=True, facecolor="#e9f0f6", edgecolor=INK, lw=LW, zorder=1, gid="earth")
    s.ax.add_patch(disc)
    s._track(outline)
    # equator: solid in front, dotted behind
    eq = s.circle3(np.zeros(3), (0, 0, 1), 1.0, n=360)
    front = eq @ view >= 0
    for mask, ls in ((front, "-"), (~front, (0, (1, 2)))):
        pts = np.where(mask[:, None], eq, np.nan)
        s.ax.plot(*s.p(pts).T, color="#6b7b8c", lw=0.8, ls=ls, zorder=2)
    lon = np.arctan2(view[1], view[0]) + np.radians(35.0)      # a meridian turned slightly from the camera
    radial_eq = np.array([np.cos(lon), np.sin(lon), 0.0])
    P = np.cos(lam) * radial_eq + np.array([0, 0, np.sin(lam)])
    east = np.array([-np.sin(lon), np.cos(lon), 0.0])
    north = np.cross(P, east)
    mer = np.array([np.cos(b) * radial_eq + np.sin(b) * np.array([0, 0, 1.0]) for b in np.linspace(-np.pi / 2, np.pi / 2, 90)])
    s.curve3(mer, color="#6b7b8c", lw=0.8, zorder=2)
    s.text3(np.array([np.cos(lon + 0.9), np.sin(lon + 0.9), -0.1]), "equator", color="#6b7b8c", size=FONT - 3)
    # rotation axis
    s.line3((0, 0, -1.0), (0, 0, 1.0), color=INK, lw=0.9, ls=(0, (6, 2, 1, 2)), zorder=3)
    s.arrow3((0, 0, 1.0), (0, 0, 1.4), color=MOTION, lw=1.4, gid="Omega", zorder=4)
    s.spin3((0, 0, 1.2), (0, 0, 1), 0.16, gid="earth-spin")
    s.text3((0, 0, 1.52), r"$\boldsymbol{\Omega}$", color=MOTION)
    # latitude
    o = np.zeros(3)
    s.line3(o, radial_eq, color=REF, lw=0.8, ls=(0, (4, 3)), zorder=3)
    s.line3(o, P, color=INK, lw=0.9, zorder=3)
    s.arc3(o, radial_eq, P, 0.35, label=r"$\lambda$", arrow=True, gid="latitude-arc")
    # local frame at P
    L = 0.5
    for vec, lab, gid, ha in ((east, "$x$ (east)", "east", "left"), (north, "$y$ (north)", "north", "right"),
                              (P, "$z$", "up", "right")):
        s.arrow3(P, P + L * vec, color=ANGLE, lw=1.3, head=10, gid=gid, zorder=5)
        s.text(s.p(P + 1.08 * L * vec) + (0.03 if ha == "left" else -0.03, 0.0), lab, color=ANGLE, size=FONT - 1,
               ha=ha, bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.4))
    s.mass(s.p(P), r=0.022, gid="site")
    s.fig.local_frame = dict(site=P, east=east, north=north, up=P)
    sense = -np.sign(lam) if lam != 0 else 0.0
    if sense:
        s.spin3(P + 1.3 * L * P, sense * P, 0.1, gid="precession", color=FORCE, sweep=1.5 * np.pi)
        s.text(s.p(P + 1.3 * L * P) + np.array([0.15, 0.0]), r"$\Omega\sin\lambda$", color=FORCE, ha="left",
               size=FONT - 1)
    return s.finish()


def poinsot_construction(*, I=(1.0, 2.0, 3.0), omega0=(0.55, 0.45, 0.75),
                         camera=(np.radians(24.0), np.radians(-62.0))):
    """Poinsot's construction: the energy ellipsoid rolls on the invariable plane.

    The ellipsoid ``omega . I omega = 2T`` (body-fixed, centred at the fixed point ``O``) touches
    the plane perpendicular to ``L = I omega`` at the tip of ``omega``: its normal there is
    ``grad(omega . I omega)/2 = L``, and the plane's distance from ``O`` is
    ``omega . L / |L| = 2T/|L|``, constant. The polhode (:func:`mechanics.rigid_body.polhode`) is
    the curve traced on the ellipsoid. The scene is turned so that ``L`` points up.

    Parameters
    ----------
    I : (float, float, float)
        Principal moments (kg m^2), > 0.
    omega0 : (float, float, float)
        Body angular velocity at the instant drawn (rad/s), not zero.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\mathbf{L}$``, ``$\\boldsymbol{\\omega}$``, ``$O$``, ``$2T/|\\mathbf{L}|$``,
        ``invariable plane``, ``energy ellipsoid``, ``polhode``. The figure carries
        ``fig.poinsot = dict(T=..., L=..., distance=..., contact=...)`` (space components).

    Raises
    ------
    ValueError
        If the moments are not those of a rigid body, or ``omega0`` is zero or not finite.

    Examples
    --------
    >>> from mechanics.diagrams import poinsot_construction
    >>> fig = poinsot_construction()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    invariable plane, $\\boldsymbol{\\omega}$, $\\mathbf{L}$, $2T/|\\mathbf{L}|$, $O$, energy ellipsoid, polhode
    """
    from .rigid_body import polhode

    I = np.array([positive(f"I{k + 1}", v) for k, v in enumerate(I)])
    w = np.array([finite(f"omega0[{k}]", v) for k, v in enumerate(omega0)])
    if not np.any(w):
        raise ValueError("omega0 must not be zero")
    Lb = I * w
    T = 0.5 * w @ Lb
    Q = _rotation_to_z(Lb / np.linalg.norm(Lb))      # body components -> drawing frame (L up)
    contact = Q @ w
    Lhat = np.array([0.0, 0.0, 1.0])
    d = 2 * T / np.linalg.norm(Lb)
    s = _Sketch(size=(4.8, 4.4), camera=camera)
    S = s.screen
    # the ellipsoid's outline: x^T A x = 1 with A = Q diag(I / 2T) Q^T projects to s^T M^-1 s = 1
    A_inv = Q @ np.diag(2 * T / I) @ Q.T
    M = S.T @ A_inv @ S
    C = np.linalg.cholesky(M)
    t = np.linspace(0, 2 * np.pi, 240)
    outline = (C @ np.vstack([np.cos(t), np.sin(t)])).T
    s.ax.add_patch(Polygon(outline, closed=True, facecolor="#e4ecf3", edgecolor=INK, lw=LW, zorder=1,
                           gid="ellipsoid"))
    s._track(outline)
    semi = np.sqrt(2 * T / I)
    for k in range(3):                                 # the principal sections, front halves solid
        i, j = [m for m in range(3) if m != k]
        ring = np.zeros((240, 3))
        ring[:, i], ring[:, j] = semi[i] * np.cos(t), semi[j] * np.sin(t)
        ring = ring @ Q.T
        front = ring @ s.view >= 0
        s.ax.plot(*s.p(np.where(front[:, None], ring, np.nan)).T, color="#8797a8", lw=0.6, zorder=2)
    path = (Q @ polhode(*I, w, n_points=300)).T
    front = path @ s.view >= -1e-9
    s.ax.plot(*s.p(np.where(front[:, None], path, np.nan)).T, color=MOTION, lw=1.4, zorder=3, gid="polhode")
    s.ax.plot(*s.p(np.where(~front[:, None], path, np.nan)).T, color=MOTION, lw=0.9, ls=(0, (1, 2)), zorder=3)
    # the invariable plane, a square about the contact point, seen from slightly above
    half = 1.05 * semi.max()
    foot = d * Lhat
    cx, cy = contact[0], contact[1]
    plane = np.array([[cx - half, cy - half, d], [cx + half, cy - half, d], [cx + half, cy + half, d],
                      [cx - half, cy + half, d]])
    s.polygon3(plane, facecolor="#f2e3c9", edgecolor="#a08760", alpha=0.55, lw=0.8, zorder=4, gid="plane")
    corner = plane[np.argmax(s.p(plane)[:, 0])]
    s.text(s.p(corner) + np.array([0.0, 0.06]) * semi.max(), "invariable plane", color="#7a6440",
           size=FONT - 3, ha="right", va="bottom")
    o = np.zeros(3)
    s.arrow3(o, contact, color=MOTION, gid="omega", zorder=6)
    s.text(s.p(0.5 * contact) + 0.1 * semi.max() * _screen_normal(s.p(contact), toward=1),
           r"$\boldsymbol{\omega}$", color=MOTION)
    s.mass(s.p(contact), r=0.025 * semi.max(), color=MOTION, gid="contact")
    s.line3(o, foot, color=INK, lw=0.8, ls=(0, (4, 3)), zorder=5)
    s.arrow3(foot, foot + 0.55 * semi.max() * Lhat, color=INK, gid="L", zorder=6)
    s.text3(foot + 0.66 * semi.max() * Lhat, r"$\mathbf{L}$")
    # distance of the plane: a dimension arrow beside L
    side = 0.5 * semi.max() * np.cross(Lhat, s.view) / np.linalg.norm(np.cross(Lhat, s.view))
    s.arrow3(side + 0.5 * foot, side, color=FORCE, lw=0.9, head=8, zorder=6)
    s.arrow3(side + 0.5 * foot, side + foot, color=FORCE, lw=0.9, head=8, zorder=6, gid="distance")
    s.text(s.p(side + 0.5 * foot) + np.array([0.05, 0.0]) * semi.max(), r"$2T/|\mathbf{L}|$", color=FORCE,
           ha="left", bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.5))
    s.text(s.p(o) + np.array([-0.06, -0.06]) * semi.max(), "$O$", size=FONT - 1)
    s.text(outline[np.argmin(outline[:, 0] + 0.3 * outline[:, 1])] + np.array([-0.05, -0.05]) * semi.max(),
           "energy ellipsoid", size=FONT - 3, ha="right", color="#55677a")
    far_left = path[np.argmin(s.p(path)[:, 0])]
    s.text(s.p(far_left) + np.array([-0.04, 0.0]) * semi.max(), "polhode", size=FONT - 3, color=MOTION,
           ha="right")
    fig = s.finish()
    fig.poinsot = dict(T=T, L=Q @ Lb, distance=d, contact=contact)
    return fig


def _rotation_to_z(n):
    """A rotation matrix ``Q`` with ``Q @ n = (0, 0, 1)`` for a unit vector ``n`` (Rodrigues)."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(n, z)
    c = float(n @ z)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


# ============================================================================ reading order
def chapter_map(chapters, edges, *, reduce=True, width=8.0, box_width=1.9, wrap=20, colors=None):
    """A layered diagram of the reading order: each chapter below the chapters it needs.

    Parameters
    ----------
    chapters : sequence of (key, label) or (key, label, group)
        The chapters in reading order; ``label`` is the text of the box (wrapped at ``wrap``
        characters), ``group`` an optional name that selects the box colour (e.g. the part of the
        book).
    edges : iterable of (key, needed_key)
        "``key`` needs ``needed_key``": an arrow is drawn from ``needed_key`` down to ``key``.
    reduce : bool
        Drop edges implied by others (``a`` needs ``b`` and ``b`` needs ``c`` make ``a``-``c``
        redundant), so that only the direct prerequisites are drawn.
    width : float
        Figure width in inches.
    box_width : float
        Width of a box, in inches.
    wrap : int
        Characters per line of a label.
    colors : mapping group -> colour, optional
        Box colours by group; by default light tints of the book's colour cycle.

    Returns
    -------
    matplotlib.figure.Figure
        One text artist per chapter label (gid ``"chapter-<key>"``); ``fig.layers`` maps each key to its
        layer (0 for the chapters that need nothing).

    Raises
    ------
    ValueError
        For duplicate or unknown keys, a chapter that needs itself, or a cycle.

    Examples
    --------
    >>> from mechanics.diagrams import chapter_map
    >>> fig = chapter_map([('a', 'Least action'), ('b', 'Lagrange'), ('c', 'Noether')], [('b', 'a'), ('c', 'b'), ('c', 'a')])
    >>> fig.layers  # c needs b needs a; the edge c-a is implied and not drawn
    {'a': 0, 'b': 1, 'c': 2}
    >>> chapter_map([('a', 'A'), ('b', 'B')], [('a', 'b'), ('b', 'a')])
    Traceback (most recent call last):
        ...
    ValueError: the edges contain a cycle through 'a'
    """
    items = [tuple(c) for c in chapters]
    if not items:
        raise ValueError("chapters must not be empty")
    for c in items:
        if len(c) not in (2, 3):
            raise ValueError(f"each chapter must be (key, label) or (key, label, group), got {c!r}")
    keys = [c[0] for c in items]
    if len(set(keys)) != len(keys):
        raise ValueError("chapter keys must be unique")
    label = {c[0]: str(c[1]) for c in items}
    group = {c[0]: (c[2] if len(c) == 3 else None) for c in items}
    needs: dict = {k: set() for k in keys}
    for e in edges:
        a, b = e
        if a not in needs or b not in needs:
            raise ValueError(f"edge {e!r} names a chapter that is not in chapters")
        if a == b:
            raise ValueError(f"chapter {a!r} cannot need itself")
        needs[a].add(b)
    # layers: longest chain of prerequisites (raises on a cycle)
    layer: dict = {}
    visiting: set = set()

    def depth(k):
        if k in layer:
            return layer[k]
        if k in visiting:
            raise ValueError(f"the edges contain a cycle through {k!r}")
        visiting.add(k)
        layer[k] = 1 + max((depth(b) for b in needs[k]), default=-1)
        visiting.discard(k)
        return layer[k]

    for k in keys:
        depth(k)

    def ancestors(k):
        out, stack = set(), list(needs[k])
        while stack:
            b = stack.pop()
            if b not in out:
                out.add(b)
                stack.extend(needs[b])
        return out

    drawn = {k: set(needs[k]) for k in keys}
    if reduce:
        for k in keys:
            drawn[k] = {b for b in needs[k] if not any(b in ancestors(c) for c in needs[k] if c != b)}
    # long edges pass through one waypoint per layer they cross (Sugiyama's dummy nodes), so that
    # they are routed between the boxes and take part in the ordering
    n_layers = max(layer.values()) + 1
    rows = [[k for k in keys if layer[k] == i] for i in range(n_layers)]
    up: dict = {k: [] for k in keys}          # node -> nodes one layer up that it connects to
    routes = []                               # (needed, key, [waypoints...])
    for k in keys:
        for b in sorted(drawn[k], key=keys.index):
            chain = []
            prev = b
            for lay in range(layer[b] + 1, layer[k]):
                d = ("via", b, k, lay)
                rows[lay].append(d)
                up[d] = [prev]
                chain.append(d)
                prev = d
            up[k].append(prev)
            routes.append((b, k, chain))
    down: dict = {n: [] for row in rows for n in row}
    for n, ups in up.items():
        for m in ups:
            down[m].append(n)
    pos = {n: float(j) for row in rows for j, n in enumerate(row)}
    order = {k: i for i, k in enumerate(keys)}

    def tiebreak(n):
        return order[n] if n in order else order[n[2]] + 0.5

    for sweep in range(6):                    # barycentre sweeps, alternately downwards and upwards
        seq = range(1, n_layers) if sweep % 2 == 0 else range(n_layers - 2, -1, -1)
        for i in seq:
            nbrs = up if sweep % 2 == 0 else down
            rows[i].sort(key=lambda n: (np.mean([pos[m] for m in nbrs[n]]) if nbrs[n] else pos[n], tiebreak(n)))
            for j, n in enumerate(rows[i]):
                pos[n] = float(j)
    lines = {k: textwrap.fill(label[k], wrap) for k in keys}
    max_lines = max(v.count("\n") + 1 for v in lines.values())
    box_h = 0.2 + 0.19 * max_lines
    gap_y = box_h + 0.5
    slot = {True: box_width * 1.1, False: 0.3}           # width taken by a box / by a waypoint
    row_w = [sum(slot[not isinstance(n, tuple)] for n in row) for row in rows]
    fig_w = max(width, max(row_w) + 0.2)
    fig_h = n_layers * gap_y + 0.1
    fig = Figure(figsize=(fig_w, fig_h), layout="none")
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    ax.set_xlim(0, fig_w)
    ax.set_ylim(0, fig_h)
    groups = [g for g in dict.fromkeys(group[k] for k in keys)]
    palette = {g: _tint(BOOK_COLORS[i % len(BOOK_COLORS)], 0.8) for i, g in enumerate(groups)}
    if colors:
        palette.update(colors)
    centre = {}
    for i, row in enumerate(rows):
        y = fig_h - 0.05 - gap_y * (i + 0.5)
        x = (fig_w - row_w[i]) / 2
        for n in row:
            w = slot[not isinstance(n, tuple)]
            centre[n] = np.array([x + w / 2, y])
            x += w
    for k in keys:
        x, y = centre[k]
        box = FancyBboxPatch((x - box_width / 2, y - box_h / 2), box_width, box_h,
                             boxstyle="round,pad=0.02,rounding_size=0.08", facecolor=palette[group[k]],
                             edgecolor=INK, lw=0.9, zorder=2)
        ax.add_patch(box)
        t = ax.text(x, y, lines[k], ha="center", va="center", fontsize=9, zorder=3, linespacing=1.15)
        t.set_gid(f"chapter-{k}")
    # ports: the arrows leaving a box (entering a box) are spread along its lower (upper) edge
    out_ports: dict = {k: [] for k in keys}
    in_ports: dict = {k: [] for k in keys}
    for b, k, chain in routes:
        first = chain[0] if chain else k
        last = chain[-1] if chain else b
        out_ports[b].append((centre[first][0], (b, k)))
        in_ports[k].append((centre[last][0], (b, k)))

    def port(ports, edge, k, sign):
        xs = sorted(ports[k])
        j = [e for _, e in xs].index(edge)
        spread = min(0.7 * box_width, 0.25 * (len(xs) - 1))
        dx = 0.0 if len(xs) == 1 else -spread / 2 + spread * j / (len(xs) - 1)
        return centre[k] + np.array([dx, sign * (box_h / 2 + 0.03)])

    for b, k, chain in routes:
        through = [centre[d] + np.array([0.0, dy]) for d in chain for dy in (box_h / 2, -box_h / 2)]
        pts = [port(out_ports, (b, k), b, -1)] + through + [port(in_ports, (b, k), k, 1)]
        pts = np.array(pts)
        if len(pts) > 2:                      # through the waypoints, which sit in the gaps of their rows
            arr = FancyArrowPatch(path=Path(pts), arrowstyle="-|>", mutation_scale=10, color="#555555", lw=0.9,
                                  zorder=1, joinstyle="round")
        else:
            arr = FancyArrowPatch(tuple(pts[0]), tuple(pts[1]), arrowstyle="-|>", mutation_scale=10,
                                  color="#555555", lw=0.9, shrinkA=0, shrinkB=0, zorder=1)
        arr.set_gid(f"needs-{k}-{b}")
        ax.add_patch(arr)
    fig.layers = dict(layer)
    return fig


def _tint(color, amount):
    from matplotlib.colors import to_rgb

    rgb = np.array(to_rgb(color))
    return tuple(rgb + (1 - rgb) * amount)


# ============================================================================ a particle in a bowl
def bowl_particle(*, r=0.8, phi=0.9, a=1.0, rim=1.25, camera=(np.radians(28.0), np.radians(-30.0))):
    """A particle sliding inside the paraboloidal bowl ``z = r^2/(2a)``, in perspective.

    The particle is drawn at ``(r cos(phi), r sin(phi), r^2/(2a))``: ``r`` is its distance from
    the bowl's vertical axis ``z``, ``phi`` its azimuth about ``z`` measured from the ``x`` axis
    (right-handed), the same cylindrical coordinates as the chapter "Your own system, step by
    step". Its weight ``m g`` points down; the normal force ``N`` of the frictionless surface
    points along the inward normal ``(-x/a, -y/a, 1)`` (up and towards the axis).

    Parameters
    ----------
    r : float
        Distance of the particle from the axis (m), ``0 < r < rim``.
    phi : float
        Azimuth of the particle (rad), from the ``x`` axis.
    a : float
        Length of the paraboloid (m), > 0: the surface is ``z = r^2/(2a)``, its curvature at the
        bottom ``1/a``.
    rim : float
        Radius of the drawn rim of the bowl (m), > 0.
    camera : (elev, azim)
        Viewing direction (rad), see :func:`mechanics.plotting.orthographic_view`.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$z$``, ``$x$``, ``$r$``, ``$\\varphi$``, ``$m$``, ``$m\\mathbf{g}$``,
        ``$\\mathbf{N}$`` and ``$z = r^2/2a$``. Gids: ``"particle"`` (a Circle at the projected
        position), ``"weight"`` and ``"normal-force"`` (arrows starting at the particle),
        ``"rim"`` (the rim circle), ``"phi-arc"``.

    Raises
    ------
    ValueError
        If ``a`` or ``rim`` is not positive, ``r`` is not in ``(0, rim)`` or ``phi`` is not finite
        (the message names the argument).

    Examples
    --------
    >>> fig = bowl_particle(r=0.8, phi=0.9)
    >>> view, screen = fig.camera
    >>> p = np.array([0.8 * np.cos(0.9), 0.8 * np.sin(0.9), 0.8**2 / 2]) @ screen
    >>> bool(np.allclose([c.center for c in fig.findobj(Circle) if c.get_gid() == "particle"][0], p))
    True
    """
    a = positive("a", a)
    rim = positive("rim", rim)
    r = finite("r", r)
    if not 0.0 < r < rim:
        raise ValueError(f"r must lie in (0, rim) = (0, {rim:g}) (inside the drawn bowl), got {r!r}")
    phi = _angle("phi", phi)
    s = _Sketch(size=(4.4, 4.0), camera=camera)
    view = s.view
    z = lambda rho: rho ** 2 / (2 * a)          # noqa: E731  the surface
    # the bowl: its rim and the meridian on its silhouette
    s.curve3(s.circle3((0, 0, z(rim)), (0, 0, 1), rim), lw=LW, gid="rim")
    side = np.arctan2(view[1], view[0]) + np.pi / 2           # azimuth of the silhouette (normal to the view)
    rho = np.linspace(-rim, rim, 121)
    s.curve3(np.column_stack([rho * np.cos(side), rho * np.sin(side), z(rho)]), lw=LW, gid="profile")
    o = np.zeros(3)
    s.arrow3(o, (0, 0, 1.2 * z(rim) + 0.15 * rim), lw=1.0, head=9, gid="z-axis")
    s.text(s.p((0, 0, 1.2 * z(rim) + 0.15 * rim)) + np.array([0.08 * rim, 0.0]), "$z$")
    s.dashed3(o, (0.55 * rim, 0, 0), lw=0.8)
    s.text3((0.64 * rim, 0, 0), "$x$", color=REF, size=FONT - 1)
    # the particle, its circle of latitude, r and phi
    P = np.array([r * np.cos(phi), r * np.sin(phi), z(r)])
    c = np.array([0.0, 0.0, z(r)])
    s.curve3(s.circle3(c, (0, 0, 1), r), color=REF, lw=0.7, ls=(0, (1, 2)), gid="latitude")
    s.dashed3(c, c + np.array([0.5 * r, 0.0, 0.0]), lw=0.8)
    s.line3(c, P, lw=0.9, color=ANGLE, gid="radius")
    s.text(s.p(0.5 * (c + P)) + np.array([0.0, 0.07 * rim]), "$r$", color=ANGLE)
    s.arc_about(c, (0, 0, 1), (1, 0, 0), phi, 0.32 * r, label=r"$\varphi$", gid="phi-arc", label_r=1.5)
    s.mass(s.p(P), r=0.045 * rim, gid="particle")
    s.text(s.p(P) + np.array([-0.1 * rim, -0.09 * rim]), "$m$")
    # the forces on it: weight down, normal force along the inward normal of the surface
    length = 0.45 * rim
    s.arrow3(P, P + np.array([0, 0, -length]), color=FORCE, gid="weight")
    s.text3(P + np.array([0, 0, -1.15 * length]), r"$m\mathbf{g}$", color=FORCE)
    n = np.array([-P[0] / a, -P[1] / a, 1.0])
    n /= np.linalg.norm(n)
    s.arrow3(P, P + length * n, color=FORCE, gid="normal-force")
    s.text3(P + 1.2 * length * n, r"$\mathbf{N}$", color=FORCE)
    s.text(s.p(rim * np.array([np.cos(side), np.sin(side), 0]) + (0, 0, z(rim))) + np.array([-0.05 * rim, 0.0]),
           "$z = r^2/2a$", size=FONT - 1, ha="right")
    return s.finish()



# ============================================================================ old names
# The diagrams that share their names with physics functions of the package (the inverse Euler
# angles of mechanics.rotations, the systems of mechanics.pendulums and mechanics.hoop) were
# renamed after what they do: draw. The old names still work, with a DeprecationWarning.
__getattr__ = _moved(__name__, {
    "euler_angles": (__name__, "euler_angles_diagram"),
    "cartesian_pendulum": (__name__, "cartesian_pendulum_diagram"),
    "bead_on_hoop": (__name__, "bead_on_hoop_diagram"),
})


# ============================================================================ a projectile and a varied path
def projectile_diagram(*, distance=10.0, flight_time=2.0, g=9.81, epsilon=1.0, t=0.6):
    """A projectile thrown from the origin that lands ``distance`` away after ``flight_time``.

    The plane of the throw has ``x`` horizontal and the height ``y`` measured upwards. The true
    path ``q*`` (solid) is the stationary path of ``L = (xdot^2 + ydot^2)/2 - g y`` (per unit
    mass) between the fixed end points ``(0, 0)`` at ``t = 0`` and ``(distance, 0)`` at
    ``t = flight_time``, found by :func:`mechanics.action.stationary_path`: the parabola
    ``x = distance t/T``, ``y = g t (T - t)/2``, apex ``g T^2/8``. The dashed path is the varied
    path ``q* + epsilon eta`` with the vertical bump ``eta = (0, sin(pi t/T))`` of the chapter
    "The principle of least action": the same end points, a different action. The mass ``m`` is
    drawn on the true path at time ``t``, with its weight ``m g`` pointing down.

    Parameters
    ----------
    distance : float
        Range of the throw (m), > 0.
    flight_time : float
        Time of flight ``T`` (s), > 0.
    g : float
        Gravitational acceleration (m/s^2), > 0, pointing down (``-y``).
    epsilon : float
        Amplitude of the drawn varied path (m), finite; ``0`` draws the true path alone.
    t : float
        Time at which the mass is drawn on the true path (s), ``0 <= t <= flight_time``.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$m$``, ``$m\\mathbf{g}$``, ``$t = 0$``, ``$t = T$``, ``$d$``,
        ``$q^*$`` (and ``$q^* + \\varepsilon\\eta$`` when ``epsilon != 0``). Gids: ``"true-path"``
        and ``"varied-path"`` (lines through the samples, in metres), ``"mass"`` (a Circle at the
        position at time ``t``), ``"weight"`` (an arrow from the mass), ``"start"``, ``"end"``
        (the fixed end points).

    Raises
    ------
    ValueError
        If ``distance``, ``flight_time`` or ``g`` is not positive, ``epsilon`` is not finite, or
        ``t`` is not in ``[0, flight_time]`` (the message names the argument).

    Examples
    --------
    >>> from mechanics.diagrams import projectile_diagram
    >>> fig = projectile_diagram(t=0.6)
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $x$, $y$, $t = 0$, $t = T$, $d$, $q^*$, $q^* + \\varepsilon\\eta$, $m$, $m\\mathbf{g}$
    >>> mass = [c for c in fig.findobj(Circle) if c.get_gid() == "mass"][0]
    >>> x, y = mass.center                 # (d t/T, g t (T - t)/2) at t = 0.6 s
    >>> print(f"{x:.4f} m, {y:.4f} m")
    3.0000 m, 4.1202 m
    """
    from .action import stationary_path

    d = positive("distance", distance)
    T = positive("flight_time", flight_time)
    g = positive("g", g)
    epsilon = finite("epsilon", epsilon)
    t = finite("t", t)
    if not 0.0 <= t <= T:
        raise ValueError(f"t must lie in [0, flight_time] = [0, {T:g}] s (during the flight), got {t!r}")

    def lagrangian(_, q, v):                  # per unit mass: q = (x, y), v = (xdot, ydot)
        return 0.5 * (v[0] ** 2 + v[1] ** 2) - g * q[1]

    tt, q = stationary_path(lagrangian, [0.0, 0.0], [d, 0.0], 0.0, T, n=60)
    apex = g * T ** 2 / 8
    scale = max(d, apex)
    s = _Sketch(size=(5.2, 3.4))
    # axes: x along the ground, y up
    s.arrow((-0.04 * scale, 0.0), (d + 0.16 * scale, 0.0), lw=1.0, head=9, gid="x-axis")
    s.text((d + 0.2 * scale, 0.0), "$x$")
    top = apex + abs(epsilon) + 0.2 * scale
    s.arrow((0.0, -0.04 * scale), (0.0, top), lw=1.0, head=9, gid="y-axis")
    s.text((0.0, top + 0.05 * scale), "$y$")
    # the fixed end points and the range
    for gid, xy in (("start", (0.0, 0.0)), ("end", (d, 0.0))):
        dot = Circle(xy, 0.018 * scale, facecolor="white", edgecolor=INK, lw=1.1, zorder=6)
        dot.set_gid(gid)
        s.ax.add_patch(dot)
    s.text((-0.02 * scale, -0.07 * scale), "$t = 0$", size=FONT - 1, ha="right")
    s.text((d, -0.08 * scale), "$t = T$", size=FONT - 1)
    y_dim = -0.2 * scale
    span = FancyArrowPatch((0.0, y_dim), (d, y_dim), arrowstyle="<|-|>", mutation_scale=9, color=REF, lw=0.9,
                           shrinkA=0, shrinkB=0, zorder=3)
    span.set_gid("range")
    s.ax.add_patch(span)
    s._track((0.0, y_dim), (d, y_dim))
    s.text((d / 2, y_dim - 0.06 * scale), "$d$", color=REF)
    # the true path and a varied path with the same end points
    s.line(*q.T, lw=LW * 1.6, gid="true-path")
    k = int(0.8 * (len(tt) - 1))
    s.text(q[:, k] + np.array([0.07, 0.02]) * scale, "$q^*$", ha="left")
    if epsilon != 0.0:
        varied = q + epsilon * np.vstack([0.0 * tt, np.sin(np.pi * tt / T)])
        s.line(*varied.T, color=ANGLE, lw=1.1, ls=(0, (5, 3)), gid="varied-path")
        k = (len(tt) - 1) // 2                 # above (below) the varied path's apex
        s.text(varied[:, k] + np.array([0.0, 0.07 * np.sign(epsilon)]) * scale, r"$q^* + \varepsilon\eta$",
               color=ANGLE)
    # the mass at time t and its weight
    P = np.array([d * t / T, 0.5 * g * t * (T - t)])
    s.mass(P, r=0.03 * scale, gid="mass")
    s.text(P + np.array([0.07, -0.02]) * scale, "$m$")
    s.arrow(P, P + np.array([0.0, -0.2 * scale]), color=FORCE, gid="weight")
    s.text(P + np.array([0.1 * scale, -0.17 * scale]), r"$m\mathbf{g}$", color=FORCE)
    return s.finish()


__all__ += ["projectile_diagram"]


def _collinear_lagrange_points(mu):
    """``x`` of L1 (between the primaries), L2 (beyond the light one) and L3 (beyond the heavy one) in the
    rotating frame of the restricted three-body problem (separation 1, ``G (m1 + m2) = 1``)."""
    from scipy.optimize import brentq

    def force(x):  # x-component of -grad U_eff on the x-axis
        return x - (1 - mu) * (x + mu) / abs(x + mu) ** 3 - mu * (x - 1 + mu) / abs(x - 1 + mu) ** 3

    eps = 1e-9
    return (brentq(force, -mu + eps, 1 - mu - eps), brentq(force, 1 - mu + eps, 3.0),
            brentq(force, -3.0, -mu - eps))


def restricted_three_body_diagram(*, mu=0.1):
    """The restricted three-body problem in the frame turning with the two primaries: the five Lagrange points.

    Units: the primaries' separation is 1 and ``G (m1 + m2) = 1``, so the frame turns at ``Omega = 1``
    about their centre of mass, the origin. The heavy primary ``1 - mu`` sits at ``(-mu, 0)``, the
    light one ``mu`` at ``(1 - mu, 0)``; ``L4`` and ``L5`` at ``(1/2 - mu, +-sqrt(3)/2)`` form
    equilateral triangles with them; ``L1``, ``L2``, ``L3`` on the ``x`` axis are the roots of the
    axial force, computed.

    Parameters
    ----------
    mu : float
        Mass ratio ``m2 / (m1 + m2)``, in ``(0, 0.5]``.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$\\Omega$``, ``$1 - \\mu$``, ``$\\mu$``, ``$L_1$`` ... ``$L_5$``, ``$1$``; gids
        ``"m1"``, ``"m2"``, ``"L1"`` ... ``"L5"`` (circles at the drawn points).

    Raises
    ------
    ValueError
        If ``mu`` is not a finite number in ``(0, 0.5]``.

    Examples
    --------
    >>> from mechanics.diagrams import restricted_three_body_diagram
    >>> fig = restricted_three_body_diagram(mu=0.1)
    >>> sorted(t.get_text() for t in fig.axes[0].texts if t.get_text().startswith("$L"))
    ['$L_1$', '$L_2$', '$L_3$', '$L_4$', '$L_5$']
    """
    mu = finite("mu", mu)
    if not 0.0 < mu <= 0.5:
        raise ValueError(f"mu must be in (0, 0.5], got {mu}")
    s = _Sketch(size=(5.2, 4.6))
    p1, p2 = np.array([-mu, 0.0]), np.array([1 - mu, 0.0])
    l4, l5 = np.array([0.5 - mu, np.sqrt(3) / 2]), np.array([0.5 - mu, -np.sqrt(3) / 2])
    x1, x2, x3 = _collinear_lagrange_points(mu)
    # axes of the rotating frame and the orbit of the light primary
    s.arrow((-1.45, 0.0), (1.65, 0.0), color=REF, lw=0.9, head=9)
    s.text((1.72, -0.09), "$x$", color=REF)
    s.arrow((0.0, -1.12), (0.0, 1.12), color=REF, lw=0.9, head=9)
    s.text((0.09, 1.15), "$y$", color=REF, ha="left")
    circ = np.linspace(0, 2 * np.pi, 200)
    s.curve((1 - mu) * np.column_stack([np.cos(circ), np.sin(circ)]), color=REF, lw=0.7, ls=(0, (2, 3)))
    for v in (l4, l5):
        s.dashed(p1, v)
        s.dashed(p2, v)
    s.text(0.5 * (p2 + l4) + np.array([0.1, 0.04]), "$1$", size=FONT - 2)
    s.mass(p1, r=0.075, gid="m1")
    s.text(p1 + np.array([-0.02, -0.17]), r"$1 - \mu$")
    s.mass(p2, r=0.045, gid="m2")
    s.text(p2 + np.array([0.0, -0.15]), r"$\mu$")
    for name, xy, off in (("1", (x1, 0.0), (0.0, 0.13)), ("2", (x2, 0.0), (0.04, 0.13)),
                          ("3", (x3, 0.0), (0.0, 0.13)), ("4", l4, (0.0, 0.13)), ("5", l5, (0.0, -0.14))):
        c = Circle(tuple(xy), 0.032, facecolor="white", edgecolor=ANGLE, lw=1.4, zorder=6)
        c.set_gid(f"L{name}")
        s.ax.add_patch(c)
        s.text(np.asarray(xy) + np.asarray(off), f"$L_{name}$", color=ANGLE)
    # the frame turns at Omega about the origin
    tt = np.linspace(0.15 * np.pi, 0.45 * np.pi, 40)
    s.path_arrow(np.column_stack([1.3 * np.cos(tt), 1.3 * np.sin(tt)]), color=MOTION, gid="Omega")
    s.text((1.05, 1.12), r"$\Omega$", color=MOTION)
    return s.finish()


__all__ += ["restricted_three_body_diagram"]


# ============================================================================ rolling without slipping
def _heading(phi):
    return np.array([np.cos(phi), np.sin(phi), 0.0])


def knife_edge_diagram(*, x=0.9, y=0.5, phi=0.7, alpha=0.35, camera=(np.radians(24.0), np.radians(-72.0))):
    """A knife edge (skate) on a plane inclined at ``alpha``, in perspective.

    Plane coordinates: ``x`` down the line of steepest descent, ``y`` across the slope (horizontal),
    origin on the plane's upper edge; in space the plane point ``(x, y)`` is
    ``x (cos(alpha), 0, -sin(alpha)) + y (0, 1, 0)``. The blade's heading ``phi`` is measured in the
    plane from the ``x`` axis (down the slope) towards ``y``; the blade can move along its heading
    and turn, never sideways: ``x' sin(phi) - y' cos(phi) = 0``, the velocity constraint of the
    chapter "Rolling without slipping".

    Parameters
    ----------
    x, y : float
        Position of the blade's contact point on the plane (m); ``0 < x < 2``, ``-1 < y < 2``.
    phi : float
        Heading of the blade (rad), from the down-slope direction.
    alpha : float
        Inclination of the plane (rad), ``0 < alpha < pi/2``.
    camera : (elev, azim)
        Viewing direction (rad), see :func:`mechanics.plotting.orthographic_view`.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$\\varphi$``, ``$\\alpha$``, ``$m\\mathbf{g}$``,
        ``$\\mathbf{v}$`` and ``no sideways slip``. Gids: ``"contact"`` (a Circle at the
        projected contact point), ``"blade"``, ``"velocity"`` (an arrow along the heading),
        ``"weight"`` (straight down), ``"phi-arc"``. ``fig.geometry`` holds the space vectors
        ``"down"`` (the plane's ``x`` direction), ``"across"``, ``"heading"`` and ``"contact"``.

    Raises
    ------
    ValueError
        If ``alpha`` is not in ``(0, pi/2)``, ``x`` or ``y`` is outside the drawn plane, or
        ``phi`` is not finite (the message names the argument).

    Examples
    --------
    >>> fig = knife_edge_diagram(phi=0.7, alpha=0.35)
    >>> geo = fig.geometry
    >>> round(float(geo["heading"] @ geo["down"]), 6) == round(float(np.cos(0.7)), 6)
    True
    >>> round(float(geo["down"][2]), 6) == round(float(-np.sin(0.35)), 6)   # the x axis goes down
    True
    """
    alpha = finite("alpha", alpha)
    if not 0.0 < alpha < np.pi / 2:
        raise ValueError(f"alpha must lie in (0, pi/2) (an inclined plane), got {alpha!r}")
    x, y = finite("x", x), finite("y", y)
    if not 0.0 < x < 2.0:
        raise ValueError(f"x must lie in (0, 2) (on the drawn plane), got {x!r}")
    if not -1.0 < y < 2.0:
        raise ValueError(f"y must lie in (-1, 2) (on the drawn plane), got {y!r}")
    phi = _angle("phi", phi)
    s = _Sketch(size=(4.8, 3.8), camera=camera)
    down = np.array([np.cos(alpha), 0.0, -np.sin(alpha)])
    across = np.array([0.0, 1.0, 0.0])
    normal = np.cross(down, across)                      # (sin a, 0, cos a): up from the plane
    on = lambda u, v: u * down + v * across             # noqa: E731
    corners = np.array([on(0, -1.2), on(2.2, -1.2), on(2.2, 2.2), on(0, 2.2)])
    s.polygon3(corners, facecolor="#eef1f4", edgecolor=INK, lw=0.9, gid="plane")
    # the inclination: a horizontal dashed line from the foot of the upper edge, the angle alpha
    foot = on(0, -1.2)
    s.dashed3(foot, foot + 1.6 * np.array([1.0, 0.0, 0.0]), lw=0.8)
    s.arc3(foot, (1.0, 0.0, 0.0), down, 1.2, label=r"$\alpha$", label_r=1.15)
    # plane axes from the origin
    s.arrow3(on(0, 0), on(0.7, 0), lw=1.0, head=9, gid="x-axis")
    s.text3(on(0.8, 0) + 0.1 * normal, "$x$")
    s.arrow3(on(0, 0), on(0, 0.7), lw=1.0, head=9, gid="y-axis")
    s.text3(on(0, 0.82) + 0.1 * normal, "$y$")
    P = on(x, y)
    d = np.cos(phi) * down + np.sin(phi) * across
    side = np.cross(normal, d)
    # the blade: a thin plate standing on the plane along d
    h = 0.12
    blade = np.array([P - 0.45 * d, P + 0.45 * d, P + 0.4 * d + h * normal, P - 0.45 * d + h * normal])
    s.polygon3(blade, facecolor="#9fb3c8", edgecolor=INK, lw=1.0, zorder=3, gid="blade")
    s.dashed3(P, P + 0.6 * down, lw=0.8)
    s.arc_about(P, normal, down, phi, 0.38, label=r"$\varphi$", gid="phi-arc", label_r=1.35)
    s.mass(s.p(P), r=0.03, gid="contact")
    s.arrow3(P + 0.45 * d, P + 0.95 * d, color=MOTION, gid="velocity")
    s.text3(P + 1.08 * d, r"$\mathbf{v}$", color=MOTION)
    s.line3(P - 0.2 * side, P + 0.2 * side, color=FORCE, lw=0.9, ls=(0, (2, 2)))
    s.text3(P + 0.3 * side + 0.05 * d + 0.25 * normal, "no sideways slip", color=FORCE, size=FONT - 3, ha="left")
    s.arrow3(P + h * normal, P + h * normal + np.array([0, 0, -0.6]), color=FORCE, gid="weight")
    s.text3(P + h * normal + np.array([-0.05, 0, -0.72]), r"$m\mathbf{g}$", color=FORCE)
    fig = s.finish()
    fig.geometry = {"down": down, "across": across, "heading": d, "contact": P}
    return fig


def _disc_geometry(x, y, phi, theta, psi, R):
    """Contact point, centre, axle ``e3``, line of nodes ``N`` and a spoke of a disc on the floor."""
    e3 = np.array([np.sin(theta) * np.sin(phi), -np.sin(theta) * np.cos(phi), np.cos(theta)])
    N = _heading(phi)
    up = np.cross(e3, N)                                  # in the disc's plane, from contact to centre
    P = np.array([x, y, 0.0])
    G = P + R * up
    # body e1 is N turned by psi about e3 (ZXZ); the spoke is drawn along e1
    e1 = np.cos(psi) * N + np.sin(psi) * np.cross(e3, N)
    return P, G, e3, N, up, e1


def rolling_coin_diagram(*, x=0.6, y=0.4, phi=0.8, psi=0.9, R=0.5,
                         camera=(np.radians(24.0), np.radians(-58.0))):
    """A coin rolling upright on a horizontal floor, in perspective.

    The coin's plane stays vertical. Its contact point is ``(x, y, 0)``; its heading ``phi``
    (the direction of the horizontal line of nodes ``N = (cos phi, sin phi, 0)``, along which it
    rolls) is measured from the ``x`` axis; its axle is the body axis
    ``e3 = (sin phi, -cos phi, 0)`` and ``psi`` its angle of spin about ``e3``, from ``N`` to
    the marked spoke (the ZXZ Euler angles of the package with ``theta = pi/2``). Rolling
    without slipping is ``x' = -R psi' cos(phi)``, ``y' = -R psi' sin(phi)``.

    Parameters
    ----------
    x, y : float
        Contact point (m).
    phi : float
        Heading (rad), from the ``x`` axis.
    psi : float
        Spin angle (rad) of the marked spoke.
    R : float
        Radius of the coin (m), > 0.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$R$``, ``$\\varphi$``, ``$\\psi$``, ``$\\mathbf{v}$``,
        ``$\\mathbf{e}_3$`` and ``$(x, y)$``. Gids: ``"contact"`` and ``"centre"`` (Circles at
        the projected points), ``"rim"``, ``"spoke"``, ``"velocity"`` (along ``N``),
        ``"axle"`` (along ``e3``), ``"phi-arc"``, ``"psi-arc"``.

    Raises
    ------
    ValueError
        If ``R`` is not positive or an angle or coordinate is not finite.

    Examples
    --------
    >>> fig = rolling_coin_diagram(phi=0.8, R=0.5)
    >>> _, screen = fig.camera
    >>> c = [a.center for a in fig.findobj(Circle) if a.get_gid() == "centre"][0]
    >>> bool(np.allclose(c, np.array([0.6, 0.4, 0.5]) @ screen))   # the centre is R above the contact
    True
    """
    x, y = finite("x", x), finite("y", y)
    phi, psi = _angle("phi", phi), _angle("psi", psi)
    R = positive("R", R)
    s = _Sketch(size=(4.6, 3.8), camera=camera)
    P, G, e3, N, up, e1 = _disc_geometry(x, y, phi, np.pi / 2, psi, R)
    span = max(abs(x), abs(y)) + 2 * R
    o = np.zeros(3)
    s.polygon3(np.array([(-0.3 * R, -0.3 * R, 0), (span, -0.3 * R, 0), (span, span, 0), (-0.3 * R, span, 0)]),
               facecolor="#f2f2ee", edgecolor=REF, lw=0.6, zorder=0, gid="floor")
    s.axes3(length=0.55 * span, origin=o)
    s.dashed3(P, P + np.array([0.8 * R, 0, 0]), lw=0.8)
    s.arc_about(P, (0, 0, 1), (1, 0, 0), phi, 0.55 * R, label=r"$\varphi$", gid="phi-arc", label_r=1.35)
    rim = s.circle3(G, e3, R)
    s.polygon3(rim, facecolor=BODY_FILL, edgecolor=INK, lw=1.2, alpha=0.85, zorder=2, gid="rim")
    s.line3(G, G + R * e1, color=INK, lw=1.4, gid="spoke", zorder=4)
    s.dashed3(G, G + 0.8 * R * N, lw=0.8, zorder=4)
    s.arc_about(G, e3, N, psi, 0.45 * R, label=r"$\psi$", gid="psi-arc", label_r=1.45)
    s.line3(G, P, color=ANGLE, lw=0.9, zorder=4)
    s.text3(0.5 * (G + P) - 0.18 * R * N, "$R$", color=ANGLE)
    s.mass(s.p(G), r=0.03 * R, gid="centre")
    s.mass(s.p(P), r=0.05 * R, gid="contact")
    s.text3(P - 0.35 * R * N - 0.2 * R * e3, "$(x, y)$", size=FONT - 1)
    s.arrow3(G, G + 0.9 * R * e3, color=INK, lw=1.0, head=9, gid="axle", zorder=4)
    s.text3(G + 1.1 * R * e3, r"$\mathbf{e}_3$")
    s.arrow3(P + R * N, P + 1.8 * R * N, color=MOTION, gid="velocity")
    s.text3(P + 2.0 * R * N, r"$\mathbf{v}$", color=MOTION)
    return s.finish()


def rolling_disc_diagram(*, phi=0.6, theta=1.15, psi=0.7, R=0.5, camera=(np.radians(16.0), np.radians(-8.0))):
    """A disc rolling on a horizontal floor, tilted, in perspective, with its ZXZ Euler angles.

    The contact point is at the origin. The disc's axle (body axis ``e3``, normal to its plane) is
    ``e3 = (sin theta sin phi, -sin theta cos phi, cos theta)``: ``theta`` is the angle between
    the vertical ``z`` and ``e3`` (``theta = pi/2`` is upright), ``phi`` the heading of the
    horizontal line of nodes ``N = (cos phi, sin phi, 0)`` (the direction in which the disc
    rolls), measured from ``x``, and ``psi`` the spin about ``e3``, from ``N`` to the marked spoke
    (the package's ZXZ convention, rows of :func:`mechanics.rotations.euler_matrix`). The centre
    is ``G = P + R (e3 x N)``, at height ``R sin theta``.

    Parameters
    ----------
    phi : float
        Heading (rad).
    theta : float
        Angle of the axle from the vertical (rad), ``0 < theta < pi``.
    psi : float
        Spin angle (rad).
    R : float
        Radius (m), > 0.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\theta$``, ``$\\varphi$``, ``$\\psi$``,
        ``$\\mathbf{e}_3$``, ``$N$``, ``$G$``, ``$P$``, ``$R$``, ``$m\\mathbf{g}$`` and
        ``$\\mathbf{F}$``. Gids: ``"centre"`` and ``"contact"`` (Circles), ``"axle"`` (an arrow
        from ``G`` along ``e3``), ``"nodes"`` (the line of nodes), ``"rim"``, ``"spoke"``,
        ``"weight"``, ``"contact-force"``, ``"theta-arc"``.

    Raises
    ------
    ValueError
        If ``theta`` is not in ``(0, pi)``, ``R`` is not positive or an angle is not finite.

    Examples
    --------
    >>> fig = rolling_disc_diagram(theta=1.15, R=0.5)
    >>> _, screen = fig.camera
    >>> G = [a.center for a in fig.findobj(Circle) if a.get_gid() == "centre"][0]
    >>> centre = np.array([-np.sin(0.6) * np.cos(1.15), np.cos(0.6) * np.cos(1.15), np.sin(1.15)]) * 0.5
    >>> bool(np.allclose(G, centre @ screen))
    True
    """
    phi, psi = _angle("phi", phi), _angle("psi", psi)
    theta = finite("theta", theta)
    if not 0.0 < theta < np.pi:
        raise ValueError(f"theta must lie in (0, pi) (the disc above the floor), got {theta!r}")
    R = positive("R", R)
    s = _Sketch(size=(4.6, 4.2), camera=camera)
    P, G, e3, N, up, e1 = _disc_geometry(0.0, 0.0, phi, theta, psi, R)
    span = 1.5 * R
    s.polygon3(np.array([(-span, -span, 0), (span, -span, 0), (span, span, 0), (-span, span, 0)]),
               facecolor="#f2f2ee", edgecolor=REF, lw=0.6, zorder=0, gid="floor")
    s.dashed3(P, (1.1 * span, 0, 0), lw=0.8)
    s.text3((1.2 * span, 0, 0), "$x$", color=REF, size=FONT - 1)
    s.dashed3(P, (0, 1.1 * span, 0), lw=0.8)
    s.text3((0, 1.2 * span, 0), "$y$", color=REF, size=FONT - 1)
    s.line3(P - 1.2 * R * N, P + 1.3 * R * N, color=REF, lw=0.9, gid="nodes")
    s.text3(P + 1.42 * R * N, "$N$", color=REF)
    s.arc_about(P, (0, 0, 1), (1, 0, 0), phi, 0.7 * R, label=r"$\varphi$", label_r=1.3)
    rim = s.circle3(G, e3, R)
    s.polygon3(rim, facecolor=BODY_FILL, edgecolor=INK, lw=1.2, alpha=0.85, zorder=2, gid="rim")
    s.line3(G, G + R * e1, color=INK, lw=1.4, gid="spoke", zorder=4)
    s.dashed3(G, G + 0.9 * R * N, lw=0.8, zorder=4)
    s.arc_about(G, e3, N, psi, 0.4 * R, label=r"$\psi$", label_r=1.5)
    s.line3(P, G, color=ANGLE, lw=0.9, zorder=4)
    s.text3(0.5 * (P + G) + 0.15 * R * N, "$R$", color=ANGLE)
    s.dashed3(G, G + np.array([0, 0, 0.9 * R]), lw=0.8, zorder=4)
    s.text3(G + np.array([0, 0, 1.05 * R]), "$z$", color=REF, size=FONT - 1)
    s.arrow3(G, G + 0.9 * R * e3, color=INK, lw=1.1, head=9, gid="axle", zorder=5)
    s.text3(G + 1.08 * R * e3, r"$\mathbf{e}_3$")
    s.arc3(G, (0, 0, 1), e3, 0.5 * R, label=r"$\theta$", gid="theta-arc", label_r=1.35)
    s.mass(s.p(G), r=0.03 * R, gid="centre")
    s.text3(G - 0.2 * R * N - 0.1 * R * up, "$G$", size=FONT - 1)
    s.mass(s.p(P), r=0.04 * R, gid="contact")
    s.text3(P - 0.25 * R * N - 0.05 * R * up, "$P$", size=FONT - 1)
    s.arrow3(G, G + np.array([0, 0, -0.75 * R]), color=FORCE, gid="weight", zorder=5)
    s.text3(G + np.array([0, 0, -0.85 * R]) + 0.22 * R * N, r"$m\mathbf{g}$", color=FORCE)
    Fc = np.array([0, 0, 0.55 * R]) - 0.35 * R * N
    s.arrow3(P, P + Fc, color=FORCE, gid="contact-force", zorder=5)
    s.text3(P + 1.2 * Fc - 0.1 * R * N, r"$\mathbf{F}$", color=FORCE)
    return s.finish()


def ball_on_turntable_diagram(*, x=0.45, y=0.25, a=0.12, table=1.0, Omega=1.0,
                              camera=(np.radians(28.0), np.radians(-60.0))):
    """A ball rolling on a horizontal turntable that turns at the rate ``Omega`` about ``z``.

    The table is the disc ``x^2 + y^2 <= table^2`` in the plane ``z = 0``, turning
    counter-clockwise seen from above for ``Omega > 0``; the ball's centre is at ``(x, y, a)``.
    Rolling without slipping makes the ball's contact point move with the table:
    ``v - a omega x z = Omega z x (x, y, 0)``. A uniform sphere then circles at the rate
    ``2 Omega / 7`` about a fixed centre (drawn dashed, through the ball, about the point
    ``(0.6 x, 0.6 y)`` for illustration). The arrow ``omega`` is the horizontal angular velocity
    of a uniform ball on that circle, ``(Omega r - (2 Omega/7)(r - c)) / a`` with ``r = (x, y)``
    and ``c`` the circle's centre (drawn with ``omega_z = 0``): the contact point must keep up with
    the table, so ``omega`` is not perpendicular to the path as on a table at rest.

    Parameters
    ----------
    x, y : float
        Horizontal position of the ball's centre (m), inside the table.
    a : float
        Radius of the ball (m), ``0 < a < table / 3``.
    table : float
        Radius of the table (m), > 0.
    Omega : float
        Rate of the table (rad/s), non-zero; its sign sets the drawn sense of rotation.
    camera : (elev, azim)
        Viewing direction (rad).

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$x$``, ``$y$``, ``$z$``, ``$\\Omega$``, ``$a$``, ``$\\boldsymbol{\\omega}$``
        and ``$2\\Omega/7$``. Gids: ``"ball"`` (a Circle at the projected centre), ``"table"``,
        ``"table-spin"``, ``"path"``, ``"omega"``.

    Raises
    ------
    ValueError
        If ``table`` or ``a`` is not positive, ``a >= table/3``, the ball is off the table or
        ``Omega`` is zero.

    Examples
    --------
    >>> fig = ball_on_turntable_diagram(x=0.45, y=0.25, a=0.12)
    >>> _, screen = fig.camera
    >>> c = [b.center for b in fig.findobj(Circle) if b.get_gid() == "ball"][0]
    >>> bool(np.allclose(c, np.array([0.45, 0.25, 0.12]) @ screen))
    True
    """
    table = positive("table", table)
    a = positive("a", a)
    if a >= table / 3:
        raise ValueError(f"a (ball radius) must be smaller than table/3 = {table / 3:g}, got {a!r}")
    x, y = finite("x", x), finite("y", y)
    if np.hypot(x, y) > table - a:
        raise ValueError(f"x, y must lie on the table: sqrt(x^2 + y^2) <= table - a, got ({x!r}, {y!r})")
    Omega = finite("Omega", Omega)
    if Omega == 0.0:
        raise ValueError("Omega must be non-zero (the table turns)")
    s = _Sketch(size=(4.8, 3.8), camera=camera)
    o = np.zeros(3)
    rim = s.circle3(o, (0, 0, 1), table)
    s.polygon3(rim, facecolor="#eef1f4", edgecolor=INK, lw=1.0, zorder=0, gid="table")
    s.line3((0, 0, -0.35 * table), (0, 0, 0), color=INK, lw=2.0, zorder=0)
    s.arrow3(o, (0, 0, 0.75 * table), lw=1.0, head=9, gid="z-axis")
    s.text3((0, 0, 0.85 * table), "$z$")
    for k, lab in ((0, "$x$"), (1, "$y$")):
        tip = 1.15 * table * np.eye(3)[k]
        s.dashed3(o, tip, lw=0.8)
        s.text3(1.23 * table * np.eye(3)[k], lab, color=REF, size=FONT - 1)
    sweep = 1.3 * np.pi * np.sign(Omega)
    pts = s.spin3((0, 0, 0.45 * table), (0, 0, 1), 0.16 * table, start=-0.5 * np.pi, sweep=sweep, gid="table-spin")
    s.text3(pts[0] + np.array([0.0, -0.12 * table, 0.0]), r"$\Omega$", color=MOTION)
    centre = np.array([0.6 * x, 0.6 * y, a])
    rho = np.hypot(x - centre[0], y - centre[1])
    s.curve3(s.circle3(centre, (0, 0, 1), rho), color=MOTION, lw=0.9, ls=(0, (3, 2)), gid="path")
    s.text3(centre + rho * np.array([np.cos(-2.3), np.sin(-2.3), 0.0]) * 1.5, r"$2\Omega/7$", color=MOTION)
    C = np.array([x, y, a])
    ball = Circle(tuple(s.p(C)), a, facecolor="#c8d6e5", edgecolor=INK, lw=1.1, zorder=5)
    ball.set_gid("ball")
    s.ax.add_patch(ball)
    s._track(s.p(C) + a, s.p(C) - a)
    s.line3(C, C + np.array([0, 0, -a]), color=ANGLE, lw=0.9, zorder=6)
    s.text3(C + np.array([0.0, 0.0, -0.5 * a]) + 0.45 * a * np.array([np.cos(0.3), np.sin(0.3), 0]), "$a$",
            color=ANGLE)
    # on the dashed circle at the rate kappa = 2 Omega/7: v = kappa z x (r - c); rolling on the turning table,
    # v - a omega x z = Omega z x r, gives the horizontal omega = (Omega r - kappa (r - c)) / a
    r_h = np.array([x, y, 0.0])
    kappa = 2.0 * Omega / 7.0
    w_h = Omega * r_h - kappa * (r_h - np.array([centre[0], centre[1], 0.0]))
    w_dir = w_h / np.linalg.norm(w_h)
    s.arrow3(C, C + 2.2 * a * w_dir, color=MOTION, lw=1.1, head=9, gid="omega", zorder=6)
    s.text3(C + 2.6 * a * w_dir, r"$\boldsymbol{\omega}$", color=MOTION)
    return s.finish()


def variable_length_pendulum_diagram(*, theta=0.45, l=1.0):
    """A pendulum whose string is drawn up slowly through a hole in the ceiling: length ``l(t)``.

    The bob hangs at ``(l sin(theta), -l cos(theta))`` below the hole (the pivot), ``theta``
    measured from the downward vertical, positive anticlockwise, as in :func:`simple_pendulum`;
    above the ceiling the string is pulled upwards (arrow ``\\dot l < 0``), so the length of the
    swinging part changes with time while the bob swings. The chapter on canonical theory uses it
    for the adiabatic invariant, the action ``J`` (for small swings ``(E + m g l) / omega``, the
    energy of the swing measured from the bottom of the well over the frequency; not ``E / omega``
    with ``E = H``, whose zero is at the pivot's height).

    Parameters
    ----------
    theta : float
        Angle of the string from the downward vertical (rad), ``|theta| < pi/2``.
    l : float
        Length of the swinging part at the instant drawn (m), > 0.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$\\theta$``, ``$l(t)$``, ``$m$``, ``$m\\mathbf{g}$`` and ``pulled up slowly``;
        gids ``"bob"`` (a Circle at the bob), ``"string"``, ``"pull"`` (the arrow above the hole).

    Raises
    ------
    ValueError
        If ``theta`` is not finite or not in ``(-pi/2, pi/2)``, or ``l`` is not positive.

    Examples
    --------
    >>> from mechanics.diagrams import variable_length_pendulum_diagram
    >>> fig = variable_length_pendulum_diagram()
    >>> print(*(t.get_text() for t in fig.axes[0].texts), sep=', ')  # the labels
    $l(t)$, $\\theta$, $m$, $m\\mathbf{g}$, pulled up slowly
    """
    theta = in_range("theta", theta, -np.pi / 2 + 1e-9, np.pi / 2 - 1e-9)
    l = positive("l", l)
    s = _Sketch(size=(3.8, 4.4))
    o = np.zeros(2)
    bob = l * np.array([np.sin(theta), -np.cos(theta)])
    s.pivot(o, width=0.9 * l, gid="ceiling")
    s.dashed(o, o + np.array([0.0, -1.1 * l]))
    s.line(o, bob, gid="string")
    d = bob / l
    n = np.array([-d[1], d[0]])
    n = n * (np.sign(n @ np.array([1.0, 0.0])) or 1.0)
    s.text(0.5 * bob + 0.16 * l * n, "$l(t)$")
    if abs(theta) > 1e-3:
        s.arc(o, 0.32 * l, -np.pi / 2, -np.pi / 2 + theta, label=r"$\theta$", gid="theta-arc")
    s.mass(bob, r=0.065 * l, gid="bob")
    s.text(bob + 0.17 * l * n + 0.05 * l * d, "$m$")
    s.arrow(bob, bob + np.array([0, -0.42 * l]), color=FORCE, gid="weight")
    s.text(bob + np.array([0.17 * l, -0.38 * l]), r"$m\mathbf{g}$", color=FORCE)
    s.line(o, o + np.array([0.0, 0.25 * l]), gid="string-above")
    s.arrow(o + np.array([0.0, 0.25 * l]), o + np.array([0.0, 0.5 * l]), color=MOTION, gid="pull")
    s.text(o + np.array([0.5 * l, 0.42 * l]), "pulled up slowly", color=MOTION, size=FONT - 2)
    return s.finish()


# ============================================================================ the Kepler problem
def kepler_orbit_diagram(*, e=0.55, phi=2.0, m1=3.0, m2=1.0):
    """The two-body problem and its reduction: two bodies, then one body of reduced mass on a Kepler ellipse.

    Left: the bodies ``m1`` and ``m2`` with their centre of mass ``CM`` and the relative position
    ``r = r1 - r2`` (from ``m2`` to ``m1``); the bodies sit at ``m2 / (m1 + m2)`` and ``m1 / (m1 + m2)``
    of ``r`` from ``CM``. Right: the reduced problem, a body of mass ``mu_red = m1 m2 / (m1 + m2)`` at
    ``r`` from the centre of force ``F`` (a focus), on the ellipse ``r = p / (1 + e cos(phi))`` of
    semi-major axis ``a = 1`` with the periapsis on the ``x`` axis; ``phi`` is the polar angle from the
    periapsis, counterclockwise, the motion counterclockwise. The velocity ``v`` and the Runge-Lenz vector
    ``A`` (towards the periapsis) are those that :func:`mechanics.orbits.orbital_elements` gives for the
    drawn position and velocity (with ``mu = 1``).

    Parameters
    ----------
    e : float
        Eccentricity of the drawn ellipse, ``0.05 <= e <= 0.85``.
    phi : float
        Polar angle of the body from the periapsis (rad).
    m1, m2 : float
        The masses (kg), > 0; drawn with areas in proportion.

    Returns
    -------
    matplotlib.figure.Figure
        Labels ``$m_1$``, ``$m_2$``, ``CM``, ``$\\mathbf{r}$``, ``$F$``, ``$\\varphi$``, ``$\\mu$``,
        ``$\\mathbf{v}$``, ``$\\mathbf{A}$``, ``$a$``, ``periapsis``, ``apoapsis``. Gids: ``"body"`` (a
        Circle at the body's position ``r (cos phi, sin phi)``, focus at the origin), ``"focus"``,
        ``"orbit"``, ``"velocity"`` and ``"runge-lenz"`` (arrows from the body and from the focus),
        ``"m1"``, ``"m2"``, ``"cm"``.

    Raises
    ------
    ValueError
        If ``e`` is outside ``[0.05, 0.85]``, ``phi`` is not finite, or a mass is not positive.

    Examples
    --------
    >>> fig = kepler_orbit_diagram(e=0.5, phi=1.0)
    >>> body = [c.center for c in fig.findobj(Circle) if c.get_gid() == "body"][0]
    >>> r = 0.75 / (1 + 0.5 * np.cos(1.0))                          # p = a (1 - e^2) with a = 1
    >>> bool(np.allclose(body, (r * np.cos(1.0), r * np.sin(1.0))))
    True
    """
    from .orbits import orbital_elements

    e = in_range("e", e, 0.05, 0.85)
    phi = _angle("phi", phi)
    m1 = positive("m1", m1)
    m2 = positive("m2", m2)
    s = _Sketch(size=(8.0, 3.6))
    # -- the reduced problem, focus at the origin
    a, p = 1.0, 1.0 - e ** 2
    f = np.linspace(0.0, 2 * np.pi, 241)
    rf = p / (1 + e * np.cos(f))
    s.curve(np.column_stack([rf * np.cos(f), rf * np.sin(f)]), gid="orbit")
    peri, apo = np.array([a * (1 - e), 0.0]), np.array([-a * (1 + e), 0.0])
    s.dashed(apo, peri + np.array([0.25, 0.0]))
    centre = np.array([-a * e, 0.0])
    s.line(centre + np.array([0.0, -0.04]), centre + np.array([0.0, 0.04]), lw=0.9)
    s.text(0.5 * (centre + apo) + np.array([0.0, 0.1]), "$a$", size=FONT - 1)
    s.mass(peri, r=0.02, color=REF)
    s.mass(apo, r=0.02, color=REF)
    s.text(peri + np.array([0.06, -0.14]), "periapsis", size=FONT - 2, color=REF, ha="left")
    s.text(apo + np.array([-0.06, -0.14]), "apoapsis", size=FONT - 2, color=REF, ha="right")
    focus = np.zeros(2)
    s.ax.add_patch(Circle((0.0, 0.0), 0.035, facecolor="white", edgecolor=INK, lw=1.2, zorder=6, gid="focus"))
    s.text(np.array([0.02, 0.12]), "$F$")
    r = p / (1 + e * np.cos(phi))
    body = r * np.array([np.cos(phi), np.sin(phi)])
    vel = np.array([-np.sin(phi), e + np.cos(phi)]) / np.sqrt(p)     # mu = 1: |h| = sqrt(p)
    el = orbital_elements(body, vel, 1.0)
    s.line(focus, body, lw=1.0, color=ANGLE, gid="radius")
    s.text(0.5 * body + 0.1 * np.array([-np.sin(phi), np.cos(phi)]), r"$\mathbf{r}$", color=ANGLE)
    s.arc(focus, 0.22, 0.0, phi, label=r"$\varphi$", gid="phi-arc", arrow=True)
    s.mass(body, r=0.05, gid="body")
    s.text(body + 0.13 * body / r + np.array([0.06, 0.0]), r"$\mu$")
    v_dir = 0.45 * vel / np.linalg.norm(vel)
    s.arrow(body, body + v_dir, color=MOTION, gid="velocity")
    s.text(body + 1.22 * v_dir, r"$\mathbf{v}$", color=MOTION)
    A = 0.6 * el.runge_lenz / np.linalg.norm(el.runge_lenz)
    s.arrow(focus, A, color=FORCE, gid="runge-lenz")
    s.text(A + np.array([0.0, 0.11]), r"$\mathbf{A}$", color=FORCE)
    # -- the two bodies, to the left
    x0 = -a * (1 + e) - 1.9
    d = np.array([np.cos(2.4), np.sin(2.4)])                          # direction of r = r1 - r2
    L = 1.3
    cm = np.array([x0, 0.1])
    b1 = cm + m2 / (m1 + m2) * L * d
    b2 = cm - m1 / (m1 + m2) * L * d
    size = 0.06 / np.sqrt(max(m1, m2))
    s.mass(b1, r=size * np.sqrt(m1), gid="m1")
    s.mass(b2, r=size * np.sqrt(m2), gid="m2")
    s.text(b1 + np.array([0.0, 0.16]), "$m_1$")
    s.text(b2 + np.array([0.0, -0.16]), "$m_2$")
    s.arrow(b2 + 0.08 * d, b1 - 0.09 * d, color=ANGLE, lw=1.1, gid="relative")
    n = np.array([-d[1], d[0]])
    s.text(0.5 * (b1 + b2) + 0.17 * n - 0.2 * d, r"$\mathbf{r} = \mathbf{r}_1 - \mathbf{r}_2$", color=ANGLE,
           size=FONT - 1)
    s.ax.add_patch(Circle(tuple(cm), 0.04, facecolor="white", edgecolor=INK, lw=1.0, zorder=6, gid="cm"))
    s.text(cm - 0.22 * n, "CM", size=FONT - 2)
    return s.finish()
