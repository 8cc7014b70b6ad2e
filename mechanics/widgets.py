"""Interactive explorers: a thin ipywidgets layer over the pure ``simulate`` and plot code.

Every explorer follows one pattern, implemented once in :class:`Explorer`:

* the matplotlib figure is created once; a slider move calls the explorer's
  ``update(**values)``, which recomputes with the package's pure functions and
  changes the artists' data in place, then the figure is re-rendered into an
  :class:`ipywidgets.Image`;
* invalid combinations (``ValueError`` from the package) show a short message in
  the explorer instead of a traceback, and the figure keeps its last valid state;
* in a live kernel the explorer displays as widgets; in the static book (no
  kernel) its display falls back to a PNG of the default figure (at twice the
  pixel density of its displayed size), so every explorer cell leaves a figure on
  the page;
* every explorer blits (``Explorer(blit=True)``): the artists a slider changes are
  marked animated and redrawn over a cached background, and the axes limits change
  only when the data leave them or fill too little of them (:func:`fit_limits`), so
  most moves redraw only the curves, and a new scale of a 2-D axes redraws only that
  axes. ``benchmarks/run.py`` measures every explorer.
"""

from __future__ import annotations

import base64
import html
import io
from typing import Callable, Mapping

import ipywidgets as widgets

from .plotting import wrapped_curve

__all__ = ["Explorer", "render_png", "explore_free_rigid_body", "explore_action", "explore_heavy_top",
           "explore_spherical_pendulum", "explore_double_pendulum", "explore_coordinates", "explore_noether"]


def render_png(fig, dpi: float = 80, *, compress_level: int = 6) -> bytes:
    """PNG bytes of a matplotlib figure (Agg renderer).

    ``compress_level`` (0-9) trades PNG size for encoding time; the live explorers use 1.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : float
        Resolution in dots per inch.
    compress_level : int
        zlib compression level 0-9 of the PNG.

    Returns
    -------
    bytes
        The PNG file.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from mechanics.widgets import render_png
    >>> png = render_png(Figure(figsize=(2, 1)), dpi=50)
    >>> png[:8], len(png) > 100
    (b'\\x89PNG\\r\\n\\x1a\\n', True)
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, pil_kwargs={"compress_level": int(compress_level)})
    return buf.getvalue()


def _nice_step(x: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= ``x`` (> 0)."""
    import math

    e = math.floor(math.log10(x))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * 10.0**e >= x * (1 - 1e-12):
            return m * 10.0**e
    return 10.0 ** (e + 1)  # pragma: no cover


def fit_limits(ax, lo, hi, *, axis: str = "y", log: bool = False, symmetric: bool = False, pad: float = 0.08,
               min_fill: float = 0.35, decade: bool = False) -> bool:
    """Make the ``axis`` limits of ``ax`` contain ``[lo, hi]``, changing them only when needed.

    The limits are kept while the data lie inside them and span at least ``min_fill`` of them;
    otherwise they are set to the data padded by ``pad`` and rounded outwards to a round step
    (whole decades on a log axis; symmetric about 0 with ``symmetric=True``; ``decade=True`` with
    ``symmetric``: limits ``+-10^k``, kept while the data fill a tenth of them, for quantities such
    as round-off drifts that change by orders of magnitude from move to move). Fewer limit
    changes mean fewer full redraws of a blitted explorer, and a calmer picture for the reader.
    Returns whether the limits changed.
    """
    import math

    get = ax.get_ylim if axis == "y" else ax.get_xlim
    set_ = ax.set_ylim if axis == "y" else ax.set_xlim
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return False
    if log:
        lo, hi = math.log10(max(lo, 1e-300)), math.log10(max(hi, 1e-300))
        a, b = (math.log10(max(v, 1e-300)) for v in get())
    else:
        a, b = get()
    if symmetric:
        m = max(abs(lo), abs(hi))
        lo, hi = -m, m
        if decade and not log:
            if m <= 0:
                return False
            if b > 0 and a == -b and 0.1 * b <= m <= b:
                return False
            top = 10.0 ** math.ceil(math.log10(m * (1 + pad)))
            set_(-top, top)
            return True
    span = hi - lo
    if a <= lo and hi <= b and span >= min_fill * (b - a) and b > a:
        return False
    span = max(span, 1e-9 * max(abs(lo), abs(hi)), 1e-300) if not log else max(span, 1.0)
    new_lo, new_hi = lo - pad * span, hi + pad * span
    if log:
        new_lo, new_hi = math.floor(new_lo), math.ceil(new_hi)
        set_(10.0**new_lo, 10.0**new_hi)
        return True
    step = _nice_step((new_hi - new_lo) / 5)
    new_lo, new_hi = math.floor(new_lo / step) * step, math.ceil(new_hi / step) * step
    if symmetric:
        m = max(-new_lo, new_hi)
        new_lo, new_hi = -m, m
    set_(new_lo, new_hi)
    return True


def fit_scale(current: float, r: float, *, min_fill: float = 0.6) -> float:
    """A round half-width for a symmetric 3-D box holding radius ``r``, kept at ``current`` if it fits."""
    import math

    if current and min_fill * current <= r <= current:
        return current
    if not (r > 0 and math.isfinite(r)):
        return current or 1.0
    target = 1.05 * r
    e = math.floor(math.log10(target))
    for m in (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        if m * 10.0**e >= target:
            return m * 10.0**e
    return 10.0 ** (e + 1)  # pragma: no cover


#: Legends of the explorers: opaque and at a fixed place, so that a blitted move can paste the
#: legend back from the cached background instead of redrawing it.
_LEGEND = dict(fontsize=8, frameon=True, framealpha=1.0, edgecolor="0.8")


def _no_offset_text(ax):
    """Tick labels like ``2e-10`` instead of an offset text (``1e-10`` above the axis), which would
    move an animated title at every redraw."""
    from matplotlib.ticker import FuncFormatter

    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: "0" if v == 0 else f"{v:.2g}"))


def _persistent_agg_canvas(fig):
    """Give a bare ``Figure`` its own Agg canvas, so every render reuses one renderer.

    ``savefig`` on a canvas-less figure makes a new Agg canvas and renderer each time, which
    throws away matplotlib's per-renderer caches (mathtext parses, text metrics): about a third
    of the time of a slider move.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    if type(fig.canvas) is FigureCanvasBase:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(fig)


def _pixels(canvas):
    """The Agg canvas's RGBA buffer as a writable (height, width, 4) array (no copy)."""
    import numpy as np

    return np.asarray(canvas.get_renderer().buffer_rgba())


def _slices(box, shape):
    """Row and column slices of an RGBA buffer of ``shape`` covering the display box ``box``
    (pixels, origin at the lower left; rounded outwards, clipped to the buffer)."""
    import math

    height, width = shape[:2]
    rows = slice(max(0, height - math.ceil(box.y1)), min(height, height - math.floor(box.y0)))
    cols = slice(max(0, math.floor(box.x0)), min(width, math.ceil(box.x1)))
    return rows, cols


class Explorer:
    """Sliders + a figure made once + a message area.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure whose artists ``update`` changes. Create it with
        ``matplotlib.figure.Figure`` (or close it from pyplot) so it is not shown twice.
    controls : dict of str -> ipywidgets.ValueWidget
        The controls; their ``value`` is passed to ``update`` by keyword.
    update : callable
        ``update(**values)``; raises ``ValueError`` for invalid combinations.
    dpi : float
        Resolution of the rendered figure.
    blit : bool
        Speed of a slider move. With ``blit=True`` the explorer promises that every artist
        ``update`` changes is marked ``set_animated(True)`` (lines, markers, changing titles), and
        that everything else changes only through the axes limits: the static part (axes, ticks,
        labels, legends) is then drawn once and reused until a limit changes, and a move redraws
        only the animated artists. A limit change of 2-D axes redraws only those axes when their
        region touches no other axes (see ``_redraw_axes``), else the whole static part. The static PNG of the book is always a full ``savefig``.

    Attributes
    ----------
    message : ipywidgets.HTML
        Empty when the last update succeeded, otherwise the reason it did not.
    image : ipywidgets.Image
        The rendered figure.
    n_updates : int
        Number of successful updates (useful in tests).

    Examples
    --------
    >>> import ipywidgets as widgets
    >>> from matplotlib.figure import Figure
    >>> from mechanics.widgets import Explorer
    >>> fig = Figure(figsize=(3, 2)); ax = fig.subplots(); line, = ax.plot([0, 1], [0, 0])
    >>> def update(slope):
    ...     if slope > 2:
    ...         raise ValueError('slope must be at most 2')
    ...     line.set_ydata([0, slope])
    >>> explorer = Explorer(fig, {'slope': widgets.FloatSlider(value=1.0, min=0.0, max=3.0)}, update)
    >>> explorer.n_updates, explorer.message.value
    (1, '')
    >>> explorer.controls['slope'].value = 2.5
    >>> explorer.n_updates, explorer.message.value
    (1, '<span style="color:#b00020"><b>Not possible:</b> slope must be at most 2</span>')
    """

    #: Nominal resolution of the static PNG in the book (rendered at twice this: 2x density).
    STATIC_DPI = 100
    #: Backgrounds kept for layouts seen before (about 1 MB each at the default size).
    MAX_BACKGROUNDS = 8

    def __init__(self, figure, controls: Mapping[str, widgets.ValueWidget], update: Callable, *, dpi: float = 80,
                 blit: bool = False):
        self.figure = figure
        _persistent_agg_canvas(figure)
        self.blit = bool(blit)
        self._state = None                      # background, legends, tight boxes of the current layout
        self._blank = None                      # the bare figure patch
        self._background_key = None
        self._backgrounds = {}                  # layout key -> state, most recent last
        self.controls = dict(controls)
        self._update = update
        self.dpi = dpi
        self.message = widgets.HTML(value="")
        self.image = widgets.Image(format="png")
        self.n_updates = 0
        for w in self.controls.values():
            w.observe(self._on_change, names="value")
        self.refresh()

    @property
    def values(self) -> dict:
        """Current value of every control."""
        return {k: w.value for k, w in self.controls.items()}

    def _on_change(self, change):
        self.refresh()

    def refresh(self) -> bool:
        """Recompute and redraw with the current control values; return whether it succeeded."""
        try:
            self._update(**self.values)
        except ValueError as exc:
            self.message.value = ('<span style="color:#b00020"><b>Not possible:</b> '
                                  f"{html.escape(str(exc))}</span>")
            return False
        self.message.value = ""
        self.image.value = self._render_blit() if self.blit else render_png(self.figure, self.dpi, compress_level=1)
        if self.n_updates == 0 and self.figure.get_layout_engine() is not None:
            # Speed of a slider move: the layout (e.g. "constrained") has been computed by the
            # first render; keep those axes positions instead of recomputing them (and drawing
            # twice) on every move.
            self.figure.set_layout_engine(None)
        self.n_updates += 1
        return True

    def _layout_key(self):
        """What the static background depends on: figure size, axes limits and 3-D views."""
        fig = self.figure
        key = [tuple(fig.get_size_inches())]
        for ax in fig.axes:
            key.append(tuple(ax.get_xlim()) + tuple(ax.get_ylim()))
            if hasattr(ax, "get_zlim"):
                key.append(tuple(ax.get_zlim()) + (ax.elev, ax.azim))
        return tuple(key)

    @staticmethod
    def _axes_key(ax):
        key = tuple(ax.get_xlim()) + tuple(ax.get_ylim())
        if hasattr(ax, "get_zlim"):
            key += tuple(ax.get_zlim()) + (ax.elev, ax.azim)
        return key

    def _static_legends(self, renderer, axes):
        """(ax, legend, opaque, box) of the visible legends of ``axes``: opaque ones are pasted back
        from the background after the curves, the others redrawn."""
        out = []
        for ax in axes:
            legend = ax.get_legend()
            if legend is not None and legend.get_visible():
                frame = legend.get_frame()
                opaque = legend.get_frame_on() and frame.get_alpha() in (None, 1.0) \
                    and frame.get_facecolor()[3] == 1.0
                box = legend.get_window_extent(renderer).expanded(1.0, 1.0).padded(1.5)
                out.append((ax, legend, opaque, box))
        return out

    def _draw_background(self, renderer):
        """Full draw of the static part; returns the state kept for the layout."""
        fig, canvas = self.figure, self.figure.canvas
        canvas.draw()                       # everything except the animated artists
        renderer = canvas.get_renderer()
        background = _pixels(canvas).copy()
        boxes = {ax: ax.get_tightbbox(renderer) for ax in fig.axes}
        if self._blank is None or self._blank.shape != background.shape:   # the bare figure patch
            renderer.clear()
            fig.patch.draw(renderer)
            self._blank = _pixels(canvas).copy()
            _pixels(canvas)[...] = background
        return dict(background=background, legends=self._static_legends(renderer, fig.axes), boxes=boxes,
                    axes={ax: self._axes_key(ax) for ax in fig.axes}, size=tuple(fig.get_size_inches()))

    def _redraw_axes(self, renderer, state):
        """The static part after a limit change of some 2-D axes, redrawing only those axes.

        The region of a changed axes (its tight box before and after, ticks and labels included) is
        cleared to the bare figure and the axes drawn again, without its animated artists. Returns
        the new state, or None when that is not the same as a full draw: the figure size or a 3-D
        axes changed, the figure has artists of its own, or the region touches another axes.
        """
        from matplotlib.transforms import Bbox

        fig, canvas = self.figure, self.figure.canvas
        if state is None or tuple(fig.get_size_inches()) != state["size"] or set(fig.axes) != set(state["axes"]):
            return None
        changed = [ax for ax in fig.axes if self._axes_key(ax) != state["axes"][ax]]
        if not changed or any(hasattr(ax, "get_zlim") for ax in changed):
            return None
        if any(a.get_visible() for a in fig.get_children() if a is not fig.patch and a not in fig.axes):
            return None
        boxes = dict(state["boxes"])
        regions = []
        for ax in changed:
            boxes[ax] = ax.get_tightbbox(renderer)
            regions.append(Bbox.union([state["boxes"][ax], boxes[ax]]).padded(1.5))   # + antialiasing
        for region in regions:
            for other in fig.axes:
                if other not in changed and region.overlaps(boxes[other]):
                    return None
        buffer = _pixels(canvas)
        if buffer.shape != state["background"].shape:
            return None
        buffer[...] = state["background"]
        for region in regions:
            rows, cols = _slices(region, buffer.shape)
            buffer[rows, cols] = self._blank[rows, cols]
        for ax in sorted(changed, key=lambda a: a.get_zorder()):
            ax.draw(renderer)               # a canvas that is not saving skips animated artists
        legends = [entry for entry in state["legends"] if entry[0] not in changed]
        legends += self._static_legends(renderer, changed)
        return dict(background=_pixels(canvas).copy(), legends=legends, boxes=boxes,
                    axes={ax: self._axes_key(ax) for ax in fig.axes}, size=state["size"])

    def _render_blit(self) -> bytes:
        """PNG of the figure, redrawing only the animated artists when the layout is unchanged.

        A new layout (axes limits) reuses a background kept for it, else redraws only the 2-D axes
        whose limits changed (:meth:`_redraw_axes`), else draws the whole static part again.
        """
        import numpy as np
        from PIL import Image

        fig = self.figure
        canvas = fig.canvas
        if fig.dpi != self.dpi:
            fig.set_dpi(self.dpi)
        key = self._layout_key()
        renderer = canvas.get_renderer()
        if key != self._background_key and key in self._backgrounds:
            # a layout seen before (a slider moved back): its background is reused
            self._state = self._backgrounds.pop(key)
        elif self._state is None or key != self._background_key:
            state = self._redraw_axes(renderer, self._state)
            self._state = state if state is not None else self._draw_background(renderer)
        buffer = _pixels(canvas)
        if buffer.shape != self._state["background"].shape:      # e.g. a new figure size
            self._state = self._draw_background(renderer)
            buffer = _pixels(canvas)
        buffer[...] = self._state["background"]
        self._background_key = key
        self._backgrounds.pop(key, None)
        self._backgrounds[key] = self._state            # most recent last
        while len(self._backgrounds) > self.MAX_BACKGROUNDS:
            self._backgrounds.pop(next(iter(self._backgrounds)))
        background = self._state["background"]
        for ax in fig.axes:
            if (ax.title.get_animated() and hasattr(ax, "_update_title_position")
                    and ax.yaxis.offsetText.get_visible() and ax.yaxis.offsetText.get_text()):
                # set_title puts the title back at y = 1; a full draw lifts it above an offset text
                ax._update_title_position(renderer)
        for ax in fig.axes:
            for artist in ax.get_children():
                if artist.get_animated() and artist.get_visible():
                    ax.draw_artist(artist)
        for ax, legend, opaque, box in self._state["legends"]:   # keep the legends above the redrawn curves
            if opaque:
                rows, cols = _slices(box, buffer.shape)
                buffer[rows, cols] = background[rows, cols]
            else:
                ax.draw_artist(legend)
        buf = io.BytesIO()
        pixels = buffer if not np.all(buffer[..., 3] == 255) else np.ascontiguousarray(buffer[..., :3])
        Image.fromarray(pixels).save(buf, format="png", compress_level=1)     # opaque: RGB, a quarter less
        return buf.getvalue()

    @property
    def widget(self) -> widgets.Widget:
        """The assembled widget (controls, message, figure)."""
        controls = widgets.GridBox(list(self.controls.values()),
                                   layout=widgets.Layout(grid_template_columns="repeat(2, 1fr)"))
        return widgets.VBox([controls, self.message, self.image])

    def _repr_mimebundle_(self, **kwargs):
        box = self.widget
        bundle = box._repr_mimebundle_(**kwargs) or {}
        if isinstance(bundle, tuple):
            bundle = bundle[0]
        bundle = dict(bundle)
        png = render_png(self.figure, 2 * self.STATIC_DPI)
        bundle["image/png"] = base64.b64encode(png).decode("ascii")
        bundle["text/plain"] = f"<{type(self).__name__}: run the notebook live to use the sliders>"
        width, height = (int(round(v * self.STATIC_DPI)) for v in self.figure.get_size_inches())
        return bundle, {"image/png": {"width": width, "height": height}}

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: run the notebook live to use the sliders>"


def explore_free_rigid_body(I1: float = 1.0, I2: float = 2.0, I3: float = 3.0, omega1: float = 0.05,
                            omega2: float = 2.0, omega3: float = 0.05, t_max: float | None = None) -> Explorer:
    """Explorer of the torque-free rigid body (Euler's equations, the tennis-racket flip).

    Sliders: the principal moments ``I1, I2, I3`` (kg m^2) and the initial body angular velocity
    ``omega1, omega2, omega3`` (rad/s). Left: ``omega_a(t)`` over ``[0, t_max]`` with the exact
    period (Landau & Lifshitz) in the title; right: the polhode on the energy ellipsoid.
    Moments violating the triangle inequality show a message instead of a figure.

    Parameters
    ----------
    I1 : float
        Principal moment ``I1``, kg m^2; the initial value of its slider.
    I2 : float
        Principal moment ``I2``, kg m^2; the initial value of its slider.
    I3 : float
        Principal moment ``I3``, kg m^2; the initial value of its slider.
    omega1 : float
        Initial rate, rad/s; the initial value of its slider.
    omega2 : float
        Initial rate, rad/s; the initial value of its slider.
    omega3 : float
        Initial body angular velocity component, rad/s; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 30 s
        in a desktop kernel, 15 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_free_rigid_body
    >>> explorer = explore_free_rigid_body()
    >>> sorted(explorer.controls)  # the sliders
    ['I1', 'I2', 'I3', 'omega1', 'omega2', 'omega3']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_free_rigid_body", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .integrate import simulate
    from .rigid_body import FreeRigidBody, energy_ellipsoid, intermediate_axis_flip_period

    fig = Figure(figsize=(9.5, 4.0), layout="constrained")
    ax = fig.add_subplot(1, 2, 1)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.computed_zorder = False      # drawing order = creation order, as in a blitted move
    t = np.linspace(0.0, t_max, 1200)
    lines = [ax.plot(t, 0 * t, color=c, label=rf"$\omega_{k}$", animated=True)[0]
             for k, c in zip((1, 2, 3), ("C0", "C1", "C2"))]
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"body angular velocity $\omega_a$ (rad/s)")
    ax.legend(loc="upper right", **_LEGEND)
    n = 12
    mesh = ax3.plot([], [], [], color="0.75", lw=0.5, animated=True)[0]     # all mesh lines, NaN-separated
    path = ax3.plot([], [], [], color="C3", lw=1.5, label="polhode", animated=True)[0]
    start = ax3.plot([], [], [], "ko", ms=4, animated=True)[0]
    ax.title.set_animated(True)
    box = {"r": 0.0}
    ax3.set_xlabel(r"$\omega_1$")
    ax3.set_ylabel(r"$\omega_2$")
    ax3.set_zlabel(r"$\omega_3$")
    ax3.set_title("polhode on the energy ellipsoid", fontsize=10)

    def update(I1, I2, I3, omega1, omega2, omega3):
        body = FreeRigidBody(I1, I2, I3)
        w0 = np.array([omega1, omega2, omega3])
        if not np.any(w0):
            raise ValueError("the angular velocity must not be zero")
        w = simulate(body.rhs, w0, (0.0, t_max), t_eval=t, rtol=1e-8, atol=1e-10).y
        for line, wk in zip(lines, w):
            line.set_ydata(wk)
        fit_limits(ax, -np.max(np.abs(w)), np.max(np.abs(w)), symmetric=True)
        T = intermediate_axis_flip_period(I1, I2, I3, w0)
        ax.set_title(f"exact period T = {T:.3f} s" if np.isfinite(T) else "separatrix: T infinite", fontsize=10)
        X, Y, Z = energy_ellipsoid(I1, I2, I3, body.energy(w0), n=n)
        pieces = [np.hstack([np.vstack([A[k] for A in (X, Y, Z)]), np.full((3, 1), np.nan)]) for k in range(n)]
        pieces += [np.hstack([np.vstack([A[:, k] for A in (X, Y, Z)]), np.full((3, 1), np.nan)])
                   for k in range(X.shape[1])]
        xyz = np.hstack(pieces)
        mesh.set_data_3d(xyz[0], xyz[1], xyz[2])
        path.set_data_3d(w[0], w[1], w[2])
        start.set_data_3d([w0[0]], [w0[1]], [w0[2]])
        r = fit_scale(box["r"], max(np.max(np.abs(X)), np.max(np.abs(Y)), np.max(np.abs(Z))))
        if r != box["r"]:
            box["r"] = r
            for setter in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
                setter(-r, r)
            ax3.set_box_aspect((1, 1, 1))

    slider = _float_slider
    controls = {
        "I1": slider(I1, 0.2, 5.0, 0.05, "I1 (kg m²)"),
        "I2": slider(I2, 0.2, 5.0, 0.05, "I2 (kg m²)"),
        "I3": slider(I3, 0.2, 5.0, 0.05, "I3 (kg m²)"),
        "omega1": slider(omega1, -3.0, 3.0, 0.01, "ω1 (rad/s)"),
        "omega2": slider(omega2, -3.0, 3.0, 0.01, "ω2 (rad/s)"),
        "omega3": slider(omega3, -3.0, 3.0, 0.01, "ω3 (rad/s)"),
    }
    return Explorer(fig, controls, update, blit=True)


def explore_action(lagrangian: Callable | None = None, q_a: float = 1.0, q_b: float = 0.5,
                   duration: float = 4.0, amplitude: float = 0.2, mode: int = 1, n: int = 100) -> Explorer:
    """Explorer of the action of perturbed paths ``q*(t) + amplitude * sin(mode pi t / duration)``.

    ``q*`` is the stationary path of ``lagrangian`` (one coordinate) from ``q(0) = q_a`` to
    ``q(duration) = q_b``, found by :func:`mechanics.action.stationary_path` with ``n`` steps.
    Sliders: the perturbation ``amplitude`` (units of ``q``), its ``mode`` number (half-waves on the
    interval, so the end points stay fixed) and the ``duration`` (s). Left: the true and the perturbed
    path against ``t / T`` (a fixed axis for every duration ``T``); right: ``S(eps) - S(0)`` of the chosen mode for eps in [-0.5, 0.5] with the current
    amplitude marked. The title gives the lowest eigenvalue of the second variation
    (:func:`mechanics.action.second_variation_eigenvalues`): positive -- the true path is a minimum
    of the action; negative -- a saddle, and some perturbations *lower* the action.

    The default Lagrangian is the harmonic oscillator ``L = qdot^2/2 - q^2/2`` (m = 1 kg,
    omega = 1 rad/s), whose true path stops being a minimum when ``duration > pi``.

    Parameters
    ----------
    lagrangian : callable, optional
        ``lagrangian(t, q, qdot)``, vectorised as in :func:`mechanics.action`; by default the harmonic oscillator ``qdot^2/2 - q^2/2``.
    q_a : float
        Start value ``q(0)``.
    q_b : float
        End value ``q(duration)``.
    duration : float
        Initial duration ``T`` of the path, s; the initial value of its slider.
    amplitude : float
        Initial perturbation amplitude (units of ``q``; for the modes and Foucault explorers: rad, m); the initial value of its slider.
    mode : int
        Initial mode number; the initial value of its slider.
    n : int
        Number of time steps of the stationary path.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_action
    >>> explorer = explore_action()
    >>> sorted(explorer.controls)  # the sliders
    ['amplitude', 'duration', 'mode']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    import numpy as np
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    from .action import StationaryPathError, action, second_variation_eigenvalues, stationary_path

    if lagrangian is None:
        def lagrangian(t, q, v):
            return 0.5 * v**2 - 0.5 * q**2
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    ax_path, ax_S = fig.subplots(1, 2)
    true_line = ax_path.plot([], [], "k-", lw=2, label=r"stationary path $q^*(t)$", animated=True)[0]
    pert_line = ax_path.plot([], [], "C1--", lw=1.5, label=r"$q^* + \varepsilon\,\eta$", animated=True)[0]
    ax_path.set_xlabel("t / T")
    ax_path.set_xlim(0.0, 1.0)
    ax_path.set_ylabel("q")
    ax_path.legend(loc="upper left", **_LEGEND)
    eps = np.linspace(-0.5, 0.5, 21)          # S(eps) is smooth; the marker is computed exactly
    S_line = ax_S.plot(eps, 0 * eps, "C0-", animated=True)[0]
    S_mark = ax_S.plot([], [], "C1o", ms=7, animated=True)[0]
    ax_S.set_xlim(eps[0] - 0.03, eps[-1] + 0.03)
    ax_path.title.set_animated(True)
    ax_S.title.set_animated(True)
    ax_S.axhline(0.0, color="0.6", lw=0.8)
    ax_S.axvline(0.0, color="0.6", lw=0.8)
    ax_S.set_xlabel(r"perturbation amplitude $\varepsilon$")
    ax_S.set_ylabel(r"$S[q^* + \varepsilon\eta] - S[q^*]$ (J s)")
    ax_S.yaxis.set_major_locator(MaxNLocator(5))    # fewer tick labels to lay out when S changes scale
    cache = {}                                      # duration -> stationary path, lowest eigenvalue

    def solve(duration):
        if duration not in cache:
            try:
                t, q = stationary_path(lagrangian, q_a, q_b, 0.0, duration, n=n)
            except StationaryPathError as exc:
                raise ValueError(f"no stationary path for this duration ({exc})") from None
            if len(cache) >= 256:                   # the slider has 96 positions
                cache.pop(next(iter(cache)))
            cache[duration] = (t, q, second_variation_eigenvalues(lagrangian, t, q)[0])
        return cache[duration]

    def update(amplitude, mode, duration):
        t, q, lam = solve(duration)
        eta = np.sin(mode * np.pi * t / duration)
        S0 = action(lagrangian, t, q)
        dS = np.array([action(lagrangian, t, q + e * eta) for e in eps]) - S0
        true_line.set_data(t / duration, q)
        pert_line.set_data(t / duration, q + amplitude * eta)
        qs = np.concatenate([q, q + amplitude * eta])
        fit_limits(ax_path, qs.min(), qs.max())
        S_line.set_ydata(dS)
        S_amp = action(lagrangian, t, q + amplitude * eta) - S0
        S_mark.set_data([amplitude], [S_amp])
        fit_limits(ax_S, min(dS.min(), S_amp, 0.0), max(dS.max(), S_amp, 0.0))
        kind = "minimum" if lam > 0 else "saddle"
        ax_path.set_title(f"duration T = {duration:.2f} s", fontsize=10)
        # plain text, no mathtext: a title with a new number is laid out again on every move
        ax_S.set_title(f"mode {mode}; lowest eigenvalue of δ²S: {lam:.3f} ({kind})", fontsize=10)

    controls = {
        "amplitude": widgets.FloatSlider(value=amplitude, min=-0.5, max=0.5, step=0.01,
                                         description="ε", continuous_update=False),
        "mode": widgets.IntSlider(value=mode, min=1, max=6, description="mode",
                                  continuous_update=False),
        "duration": widgets.FloatSlider(value=duration, min=0.5, max=10.0, step=0.1,
                                        description="T (s)", continuous_update=False),
    }
    return Explorer(fig, controls, update, blit=True)


def explore_heavy_top(theta0: float = 1.0471975511965976, phi_dot0: float = 0.0, psi_dot0: float = 314.159,
                      I1: float = 2.33e-3, I3: float = 1.25e-4, M: float = 0.1, l: float = 0.15,
                      t_max: float | None = None) -> Explorer:
    """Explorer of the heavy symmetric top (report section 3.3, listing A.3 defaults).

    Sliders: the initial nutation angle ``theta0`` (rad), precession and spin rates ``phi_dot0``,
    ``psi_dot0`` (rad/s, with ``theta_dot0 = 0``) and the body parameters ``I1`` (about the pivot),
    ``I3`` (kg m^2), ``M`` (kg), ``l`` (m). Left: the locus of the figure axis on the unit sphere;
    middle: the cubic ``f(u)`` of eq. (3.33) with its roots; right: ``theta(t)`` with the turning
    points from the cubic. All numbers come from :class:`mechanics.tops.HeavySymmetricTop`.

    Parameters
    ----------
    theta0 : float
        Initial angle ``theta``, rad; the initial value of its slider.
    phi_dot0 : float
        Initial rate ``phi'``, rad/s; the initial value of its slider.
    psi_dot0 : float
        Initial spin rate ``psi'``, rad/s; the initial value of its slider.
    I1 : float
        Principal moment ``I1``, kg m^2; the initial value of its slider.
    I3 : float
        Principal moment ``I3``, kg m^2; the initial value of its slider.
    M : float
        Mass, kg; the initial value of its slider.
    l : float
        Length (pivot to centre of mass, or the string), m; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 3 s
        in a desktop kernel, 1 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_heavy_top
    >>> explorer = explore_heavy_top()
    >>> sorted(explorer.controls)  # the sliders
    ['I1', 'I3', 'M', 'l', 'phi_dot0', 'psi_dot0', 'theta0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_heavy_top", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .tops import HeavySymmetricTop

    fig = Figure(figsize=(11.0, 3.8), layout="constrained")
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    ax3.computed_zorder = False      # drawing order = creation order, as in a blitted move
    axf = fig.add_subplot(1, 3, 2)
    axt = fig.add_subplot(1, 3, 3)
    t = np.linspace(0.0, t_max, 1501)
    s = np.linspace(0, 2 * np.pi, 40)
    for lat in np.linspace(-0.75, 0.75, 5) * np.pi / 2:  # light sphere wireframe, drawn once
        ax3.plot(np.cos(lat) * np.cos(s), np.cos(lat) * np.sin(s), np.sin(lat) + 0 * s, color="0.85", lw=0.5)
    for lon in np.linspace(0, np.pi, 6, endpoint=False):
        ax3.plot(np.cos(s) * np.cos(lon), np.cos(s) * np.sin(lon), np.sin(s), color="0.85", lw=0.5)
    locus = ax3.plot([], [], [], color="C3", lw=1.0, animated=True)[0]
    start = ax3.plot([], [], [], "ko", ms=3, animated=True)[0]
    for setter in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        setter(-1, 1)
    ax3.set_box_aspect((1, 1, 1))
    ax3.set_title("locus of the figure axis", fontsize=10)
    u = np.linspace(-1.0, 1.0, 400)
    fline = axf.plot(u, 0 * u, color="C0", animated=True)[0]
    axf.axhline(0.0, color="k", lw=0.6)
    roots = axf.plot([], [], "o", color="C3", ms=5, label="turning points", animated=True)[0]
    axf.set_xlabel(r"$u = \cos\theta$")
    axf.set_ylabel(r"$f(u) = \dot u^2$ (1/s$^2$)")
    axf.legend(loc="lower left", **_LEGEND)
    theta_line = axt.plot(t, 0 * t, color="C0", label=r"simulated $\theta(t)$", animated=True)[0]
    lo_line = axt.axhline(0.0, color="C3", ls="--", lw=0.8, label="roots of f(u)", animated=True)
    hi_line = axt.axhline(0.0, color="C3", ls="--", lw=0.8, animated=True)
    axf.title.set_animated(True)
    axt.title.set_animated(True)
    axt.set_xlabel("t (s)")
    axt.set_ylabel(r"$\theta$ (rad)")
    axt.legend(loc="upper right", **_LEGEND)

    def update(theta0, phi_dot0, psi_dot0, I1, I3, M, l):
        top = HeavySymmetricTop(I1, I3, M, l)
        lo, hi = top.turning_points(theta0, phi_dot0, psi_dot0)
        tr = top.simulate([theta0, 0.0, 0.0, 0.0, phi_dot0, psi_dot0], (0.0, t_max), t_eval=t,
                          rtol=1e-9, atol=1e-11)
        n = top.locus(tr)
        locus.set_data_3d(n[0], n[1], n[2])
        start.set_data_3d([n[0, 0]], [n[1, 0]], [n[2, 0]])
        f = top.cubic(theta0, phi_dot0, psi_dot0)(u)
        fline.set_ydata(f)
        roots.set_data([np.cos(lo), np.cos(hi)], [0.0, 0.0])
        fit_limits(axf, min(np.min(f), 0.0), max(np.max(f), 0.0), pad=0.05)
        axf.set_title(f"roots u = {np.cos(hi):.4f}, {np.cos(lo):.4f}", fontsize=10)
        theta_line.set_ydata(tr.y[0])
        lo_line.set_ydata([lo, lo])
        hi_line.set_ydata([hi, hi])
        fit_limits(axt, min(lo, tr.y[0].min()), max(hi, tr.y[0].max()), pad=0.1)
        axt.set_title(rf"$\theta$ in [{lo:.4f}, {hi:.4f}] rad", fontsize=10)

    slider = _float_slider
    controls = {
        "theta0": slider(theta0, 0.0, 3.1, 0.01, "θ0 (rad)", ".3f"),
        "phi_dot0": slider(phi_dot0, -10.0, 10.0, 0.1, "φ̇0 (rad/s)", ".1f"),
        "psi_dot0": slider(psi_dot0, 0.0, 1000.0, 1.0, "ψ̇0 (rad/s)", ".0f"),
        "I1": slider(I1, 5e-4, 1e-2, 1e-5, "I1 (kg m²)", ".2e"),
        "I3": slider(I3, 1e-5, 1e-3, 1e-6, "I3 (kg m²)", ".2e"),
        "M": slider(M, 0.01, 1.0, 0.01, "M (kg)", ".2f"),
        "l": slider(l, 0.01, 0.5, 0.005, "l (m)", ".3f"),
    }
    return Explorer(fig, controls, update, blit=True)


def _state_functions(system, expressions):
    """Numeric ``f(t, y, parameter_values)`` of symbolic state functions, compiled once.

    Like :func:`mechanics.noether.energy_function` and ``generalised_momentum`` (which
    substitute the parameter values and compile again for every parameter set), but with the
    parameters as arguments, so that a slider move of a parameter compiles nothing.
    """
    import numpy as np
    import sympy as sp

    n = len(system.coordinates)
    q, u = sp.symbols(f"q0:{n}"), sp.symbols(f"u0:{n}")
    params = list(system.parameters)
    out = []
    for expr in expressions:
        plain = sp.sympify(expr).subs(dict(zip(system.velocities, u))).subs(dict(zip(system.coordinates, q)))
        f = sp.lambdify((system.t, q, u, params), plain, modules="numpy", cse=True)

        def evaluate(t, y, values, f=f):
            y = np.asarray(y, dtype=float)
            res = f(np.asarray(t, dtype=float), y[:n], y[n:], [float(values[str(p)]) for p in params])
            return np.broadcast_to(np.asarray(res, dtype=float), np.shape(t)).copy()

        out.append(evaluate)
    return out


def _float_slider(value, lo, hi, step, desc, fmt=".2f"):
    """A FloatSlider that updates on release (one recomputation per move)."""
    return widgets.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc,
                               continuous_update=False, readout_format=fmt)


def explore_spherical_pendulum(theta0: float = 0.8, phi0: float = 0.0, theta_dot0: float = 0.0,
                               phi_dot0: float = 2.0, l: float = 1.0, g: float = 9.81, m: float = 1.0,
                               t_max: float | None = None) -> Explorer:
    """Explorer of the spherical pendulum (:class:`mechanics.SphericalPendulum`).

    Sliders: the initial state ``(theta0, phi0, theta_dot0, phi_dot0)`` (rad, rad/s), the length
    ``l`` (m), gravity ``g`` (m/s^2) and the mass ``m`` (kg; it scales E and L_z, not the path). Panels:
    the 3D path of the bob on its sphere in units of ``l`` (so the box stays fixed when ``l`` changes;
    the shape of the path depends on ``l`` only through ``g / l``), ``theta(t)`` and ``phi(t)``, and the
    relative drift of the energy and of ``L_z`` (the accuracy check). ``l = 0`` or ``m = 0`` shows a message instead of a figure.

    Parameters
    ----------
    theta0 : float
        Initial angle ``theta``, rad; the initial value of its slider.
    phi0 : float
        Initial angle ``phi``, rad; the initial value of its slider.
    theta_dot0 : float
        Initial rate ``theta'``, rad/s; the initial value of its slider.
    phi_dot0 : float
        Initial rate ``phi'``, rad/s; the initial value of its slider.
    l : float
        Length (pivot to centre of mass, or the string), m; the initial value of its slider.
    g : float
        Gravitational acceleration, m/s^2; the initial value of its slider.
    m : float
        Mass, kg; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 10 s
        in a desktop kernel, 5 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_spherical_pendulum
    >>> explorer = explore_spherical_pendulum()
    >>> sorted(explorer.controls)  # the sliders
    ['g', 'l', 'm', 'phi0', 'phi_dot0', 'theta0', 'theta_dot0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_spherical_pendulum", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .pendulums import SphericalPendulum

    fig = Figure(figsize=(11.0, 3.7), layout="none")   # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.14, top=0.9, wspace=0.32)
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    ax3.computed_zorder = False      # drawing order = creation order, as in a blitted move
    axa = fig.add_subplot(1, 3, 2)
    axe = fig.add_subplot(1, 3, 3)
    t = np.linspace(0.0, t_max, 1500)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    X, Y, Z = np.sin(v) * np.cos(u), np.sin(v) * np.sin(u), -np.cos(v)     # the unit sphere, drawn once
    gaps = np.full((u.shape[0], 1), np.nan)
    ax3.plot(*(np.hstack([A, gaps]).ravel() for A in (X, Y, Z)), color="0.85", lw=0.5)  # NaN-separated circles
    path = ax3.plot([], [], [], color="C0", lw=1.0, animated=True)[0]
    start = ax3.plot([], [], [], "ko", ms=4, animated=True)[0]
    pivot = ax3.plot([0], [0], [0], "k+", ms=6)[0]
    for setter in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        setter(-1.0, 1.0)
    ax3.set_box_aspect((1, 1, 1))
    ax3.set_xlabel("x / l")
    ax3.set_ylabel("y / l")
    ax3.set_zlabel("z / l")
    ax3.set_title("path of the bob (in units of l)", fontsize=10)
    th_line = axa.plot(t, 0 * t, color="C0", label=r"$\theta$", animated=True)[0]
    ph_line = axa.plot(t, 0 * t, color="C3", label=r"$\varphi$", animated=True)[0]
    axa.set_xlabel("t (s)")
    axa.set_ylabel("angle (rad)")
    axa.legend(loc="upper left", **_LEGEND)
    axa.set_title(r"$\theta(t)$ and $\varphi(t)$ ($\varphi$ unwrapped)", fontsize=10)
    e_line = axe.plot(t, 0 * t, color="C2", label="energy", animated=True)[0]
    lz_line = axe.plot(t, 0 * t, color="C4", label=r"$L_z$", animated=True)[0]
    axe.title.set_animated(True)
    _no_offset_text(axe)
    axe.set_xlabel("t (s)")
    axe.set_ylabel("relative drift")
    axe.legend(loc="upper left", **_LEGEND)
    axe.set_title("conservation check", fontsize=10)
    del pivot

    def update(theta0, phi0, theta_dot0, phi_dot0, l, g, m):
        pend = SphericalPendulum(l=l, g=g, m=m)
        y0 = np.array([theta0, phi0, theta_dot0, phi_dot0])
        tr = pend.simulate(y0, (0.0, t_max), t_eval=t, rtol=1e-9, atol=1e-11)
        r = pend.positions(tr.y) / l
        path.set_data_3d(r[0], r[1], r[2])
        start.set_data_3d([r[0, 0]], [r[1, 0]], [r[2, 0]])
        th_line.set_ydata(tr.y[0])
        ph_line.set_ydata(tr.y[1])
        fit_limits(axa, min(tr.y[0].min(), tr.y[1].min()), max(tr.y[0].max(), tr.y[1].max()), pad=0.05)
        E, Lz = pend.energy(tr.y), pend.angular_momentum_z(tr.y)
        E_scale = max(np.max(np.abs(E)), 1e-300)
        L_scale = max(pend.m * l * np.linalg.norm(pend.to_cartesian(y0)[3:]), 1e-300)
        dE, dL = (E - E[0]) / E_scale, (Lz - Lz[0]) / L_scale
        e_line.set_ydata(dE)
        lz_line.set_ydata(dL)
        fit_limits(axe, 0.0, max(np.max(np.abs(dE)), np.max(np.abs(dL)), 1e-16), symmetric=True, decade=True)
        axe.set_title(f"conservation check: E = {E[0]:.3f} J, L_z = {Lz[0]:.3f} kg m²/s", fontsize=9)

    controls = {
        "theta0": _float_slider(theta0, 0.0, 3.14, 0.01, "θ0 (rad)"),
        "phi0": _float_slider(phi0, -3.14, 3.14, 0.01, "φ0 (rad)"),
        "theta_dot0": _float_slider(theta_dot0, -10.0, 10.0, 0.1, "θ̇0 (rad/s)"),
        "phi_dot0": _float_slider(phi_dot0, -10.0, 10.0, 0.1, "φ̇0 (rad/s)"),
        "l": _float_slider(l, 0.0, 3.0, 0.05, "l (m)"),
        "g": _float_slider(g, 0.0, 20.0, 0.01, "g (m/s²)"),
        "m": _float_slider(m, 0.0, 5.0, 0.05, "m (kg)"),
    }
    return Explorer(fig, controls, update, blit=True)


def explore_double_pendulum(theta1: float = 2.356194490192345, theta2: float = 1.5707963267948966,
                            omega1: float = 0.0, omega2: float = 0.0, m1: float = 1.0, m2: float = 1.0,
                            l1: float = 1.0, l2: float = 1.0, g: float = 9.81,
                            t_max: float | None = None) -> Explorer:
    """Explorer of the double pendulum (:class:`mechanics.DoublePendulum`).

    Sliders: the initial angles and rates ``(theta1, theta2, omega1, omega2)`` (rad, rad/s), the
    masses ``m1, m2`` (kg), lengths ``l1, l2`` (m) and gravity ``g`` (m/s^2). Panels: the paths of
    the two bobs, ``theta1(t)`` and ``theta2(t)`` wrapped to ``(-pi, pi]``, and the relative energy
    error ``|E - E0| / |E|max`` on a fixed logarithmic scale. A zero mass or length shows a message
    instead of a figure. The axes limits change only with the lengths, so a slider move redraws
    only the curves (``Explorer(blit=True)``).

    Parameters
    ----------
    theta1 : float
        Initial angle of the upper arm from the downward vertical, rad; the initial value of its slider.
    theta2 : float
        Initial angle of the lower arm, rad; the initial value of its slider.
    omega1 : float
        Initial rate, rad/s; the initial value of its slider.
    omega2 : float
        Initial rate, rad/s; the initial value of its slider.
    m1 : float
        Upper mass, kg; the initial value of its slider.
    m2 : float
        Lower mass, kg; the initial value of its slider.
    l1 : float
        Upper length, m; the initial value of its slider.
    l2 : float
        Lower length, m; the initial value of its slider.
    g : float
        Gravitational acceleration, m/s^2; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 20 s
        in a desktop kernel, 4 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_double_pendulum
    >>> explorer = explore_double_pendulum()
    >>> sorted(explorer.controls)  # the sliders
    ['g', 'l1', 'l2', 'm1', 'm2', 'omega1', 'omega2', 'theta1', 'theta2']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    >>> explorer.controls['theta1'].value = 1.0  # moving a slider simulates again and redraws
    >>> explorer.n_updates, explorer.message.value
    (2, '')
    >>> explorer.controls['m1'].value = 0.0  # an invalid combination: a message, not an error
    >>> explorer.n_updates, bool(explorer.message.value)
    (2, True)
    """
    t_max = _platform_default("explore_double_pendulum", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .pendulums import DoublePendulum

    fig = Figure(figsize=(11.0, 3.7), layout="none")   # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.14, top=0.9, wspace=0.3)
    axp = fig.add_subplot(1, 3, 1)
    axa = fig.add_subplot(1, 3, 2)
    axe = fig.add_subplot(1, 3, 3)
    t = np.linspace(0.0, t_max, 2000)
    p1 = axp.plot([], [], color="C0", lw=0.6, label="$m_1$", animated=True)[0]
    p2 = axp.plot([], [], color="C3", lw=0.6, label="$m_2$", animated=True)[0]
    arms = axp.plot([], [], "k-o", lw=2, ms=5, animated=True)[0]
    axp.set_aspect("equal")
    axp.set_xlabel("x (m)")
    axp.set_ylabel("y (m)")
    axp.legend(loc="upper right", **_LEGEND)
    axp.set_title("paths (arms at t = 0)", fontsize=10)
    a1 = axa.plot(t, 0 * t, color="C0", label=r"$\theta_1$", animated=True)[0]
    a2 = axa.plot(t, 0 * t, color="C3", label=r"$\theta_2$", animated=True)[0]
    axa.set_xlabel("t (s)")
    axa.set_ylabel("angle (rad)")
    axa.set_ylim(-1.08 * np.pi, 1.08 * np.pi)
    axa.set_yticks([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], ["−π", "−π/2", "0", "π/2", "π"])
    axa.legend(loc="upper left", **_LEGEND)
    axa.set_title("angles, wrapped to (−π, π]", fontsize=10)
    e_line = axe.semilogy(t, 1e-16 + 0 * t, color="C2", animated=True)[0]
    axe.set_ylim(1e-15, 1e-3)
    axe.set_xlabel("t (s)")
    axe.set_ylabel(r"$|E - E_0|/|E|_{max}$")
    axe.title.set_animated(True)
    axe.set_title(" ", fontsize=10)

    box = {"set": False}

    def update(theta1, theta2, omega1, omega2, m1, m2, l1, l2, g):
        pend = DoublePendulum(m1=m1, m2=m2, l1=l1, l2=l2, g=g)
        y0 = np.array([theta1, theta2, omega1, omega2])
        tr = pend.simulate(y0, (0.0, t_max), t_eval=t, rtol=1e-9, atol=1e-9)
        r1, r2 = pend.positions(tr.y)
        p1.set_data(r1[0], r1[1])
        p2.set_data(r2[0], r2[1])
        arms.set_data([0.0, r1[0, 0], r2[0, 0]], [0.0, r1[1, 0], r2[1, 0]])
        R = fit_scale(axp.get_xlim()[1] if box["set"] else 0.0, l1 + l2)
        if (-R, R) != axp.get_xlim():
            axp.set_xlim(-R, R)
            axp.set_ylim(-R, R)
        box["set"] = True
        a1.set_ydata(wrapped_curve(tr.y[0]))
        a2.set_ydata(wrapped_curve(tr.y[1]))
        E = pend.energy(tr.y)
        dE = np.abs(E - E[0]) / max(np.max(np.abs(E)), 1e-300)
        e_line.set_ydata(np.maximum(dE, 1e-16))
        axe.set_title(f"energy error (E = {E[0]:.3f} J, max {dE.max():.1e})", fontsize=10)

    controls = {
        "theta1": _float_slider(theta1, -3.14, 3.14, 0.01, "θ1 (rad)"),
        "theta2": _float_slider(theta2, -3.14, 3.14, 0.01, "θ2 (rad)"),
        "omega1": _float_slider(omega1, -8.0, 8.0, 0.05, "ω1 (rad/s)"),
        "omega2": _float_slider(omega2, -8.0, 8.0, 0.05, "ω2 (rad/s)"),
        "m1": _float_slider(m1, 0.0, 5.0, 0.05, "m1 (kg)"),
        "m2": _float_slider(m2, 0.0, 5.0, 0.05, "m2 (kg)"),
        "l1": _float_slider(l1, 0.0, 3.0, 0.05, "l1 (m)"),
        "l2": _float_slider(l2, 0.0, 3.0, 0.05, "l2 (m)"),
        "g": _float_slider(g, 0.0, 20.0, 0.01, "g (m/s²)"),
    }
    return Explorer(fig, controls, update, blit=True)


def explore_coordinates(r0: float = 1.0, r_dot0: float = 0.0, phi_dot0: float = 0.8, k: float = 1.0,
                        t_max: float | None = None) -> Explorer:
    """One motion in two coordinate systems: ``V = -k/r`` integrated in polar and in Cartesian coordinates.

    Sliders: the initial polar state ``r0`` (m), ``r_dot0`` (m/s), ``phi_dot0`` (rad/s) (``phi0 = 0``),
    the strength ``k`` (J m, mass 1 kg) and the duration ``t_max`` (s). Panels: the two orbits
    overlaid (the polar solution converted to ``(x, y)``) and their distance against time.
    Computation: :func:`mechanics.simple_systems.central_force_in_two_coordinates`.

    Parameters
    ----------
    r0 : float
        Initial radius, m; the initial value of its slider.
    r_dot0 : float
        Initial radial velocity, m/s; the initial value of its slider.
    phi_dot0 : float
        Initial rate ``phi'``, rad/s; the initial value of its slider.
    k : float
        Strength of ``V = -k/r``, J m; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 20 s
        in a desktop kernel, 10 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_coordinates
    >>> explorer = explore_coordinates()
    >>> sorted(explorer.controls)  # the sliders
    ['k', 'phi_dot0', 'r0', 'r_dot0', 't_max']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_coordinates", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .simple_systems import central_force_in_two_coordinates

    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    axo, axd = fig.subplots(1, 2)
    cart_line = axo.plot([], [], color="C0", lw=2.5, alpha=0.5, label="Cartesian (x, y)", animated=True)[0]
    polar_line = axo.plot([], [], color="C3", lw=1.0, ls="--", label=r"polar (r, $\varphi$), converted",
                          animated=True)[0]
    axo.plot([0], [0], "k*", ms=8)
    start = axo.plot([], [], "ko", ms=4, animated=True)[0]
    axo.set_aspect("equal")
    axo.set_xlabel("x (m)")
    axo.set_ylabel("y (m)")
    axo.legend(loc="upper right", **_LEGEND)
    diff_line = axd.semilogy([1e-3], [1e-16], color="C2", animated=True)[0]
    axo.title.set_animated(True)
    axd.title.set_animated(True)
    axd.set_xlabel("t (s)")
    axd.set_ylabel("distance between the two solutions (m)")

    def update(r0, r_dot0, phi_dot0, k, t_max):
        comp = central_force_in_two_coordinates([r0, 0.0, r_dot0, phi_dot0], t_max, k=k, n=600)
        cart_line.set_data(comp.cartesian[0], comp.cartesian[1])
        polar_line.set_data(comp.from_polar[0], comp.from_polar[1])
        start.set_data([comp.cartesian[0, 0]], [comp.cartesian[1, 0]])
        R = max(np.max(np.abs(comp.cartesian[:2])), 1e-3)
        fit_limits(axo, -R, R, symmetric=True, pad=0.05, min_fill=0.5)
        axo.set_xlim(*axo.get_ylim())
        energy = (r_dot0 ** 2 + (r0 * phi_dot0) ** 2) / 2 - k / r0
        axo.set_title(f"orbit, energy {energy:.3f} J" + (" (unbound)" if energy >= 0 else ""), fontsize=10)
        d = np.hypot(*(comp.from_polar[:2] - comp.cartesian[:2]))
        diff_line.set_data(comp.t, np.maximum(d, 1e-17))
        fit_limits(axd, 0.0, t_max, axis="x", pad=0.0, min_fill=0.6)
        axd.set_xlim(0.0, axd.get_xlim()[1])
        fit_limits(axd, 1e-17, max(10 * d.max(), 1e-12), log=True, pad=0.0, min_fill=0.7)
        axd.set_title(f"max distance {comp.max_difference:.1e} m", fontsize=10)

    controls = {
        "r0": _float_slider(r0, 0.3, 2.0, 0.01, "r0 (m)"),
        "r_dot0": _float_slider(r_dot0, -1.0, 1.0, 0.01, "ṙ0 (m/s)"),
        "phi_dot0": _float_slider(phi_dot0, 0.1, 2.0, 0.01, "φ̇0 (rad/s)"),
        "k": _float_slider(k, 0.2, 3.0, 0.05, "k (J m)"),
        "t_max": _float_slider(t_max, 2.0, 40.0, 1.0, "t_max (s)", fmt=".0f"),
    }
    return Explorer(fig, controls, update, blit=True)


def explore_noether(theta0: float = 0.8, theta_dot0: float = 0.0, phi_dot0: float = 2.0, a: float = 0.0,
                    omega: float = 3.0, t_max: float | None = None) -> Explorer:
    """Noether's theorem along the motion of a spherical pendulum whose length may be driven.

    ``l(t) = (1 m) (1 + a sin(omega t))`` (:func:`mechanics.simple_systems.driven_spherical_pendulum_lagrangian`,
    m = 1 kg, g = 9.81 m/s^2). Sliders: ``theta0`` (rad), ``theta_dot0``, ``phi_dot0`` (rad/s), the drive
    amplitude ``a`` and frequency ``omega`` (rad/s). Panels: the path seen from above, and the
    relative change of ``p_phi`` and of the energy function ``h`` along the motion: with ``a = 0``
    both are conserved; with ``a != 0`` (``L`` depends on ``t``) ``h`` changes while ``p_phi`` (phi
    still cyclic) stays conserved.

    Parameters
    ----------
    theta0 : float
        Initial angle ``theta``, rad; the initial value of its slider.
    theta_dot0 : float
        Initial rate ``theta'``, rad/s; the initial value of its slider.
    phi_dot0 : float
        Initial rate ``phi'``, rad/s; the initial value of its slider.
    a : float
        Relative drive amplitude of the length, ``|a| < 1``; the initial value of its slider.
    omega : float
        Drive (or spin) frequency, rad/s; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 20 s
        in a desktop kernel, 10 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_noether
    >>> explorer = explore_noether()
    >>> sorted(explorer.controls)  # the sliders
    ['a', 'omega', 'phi_dot0', 'theta0', 'theta_dot0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_noether", "t_max", t_max)
    import numpy as np
    from matplotlib.figure import Figure

    from .simple_systems import driven_spherical_pendulum_lagrangian

    system = driven_spherical_pendulum_lagrangian()
    phi = system.coordinates[1]
    h_of, p_of = _state_functions(system, (system.energy_function, system.momenta[phi]))
    fig = Figure(figsize=(10.0, 3.8), layout="constrained")
    axp, axc = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.6]})
    t = np.linspace(0.0, t_max, 1200)
    path = axp.plot([], [], color="C0", lw=0.8, animated=True)[0]
    axp.set_aspect("equal")
    axp.set_xlabel("x (m)")
    axp.set_ylabel("y (m)")
    axp.set_title("path seen from above", fontsize=10)
    p_line = axc.plot(t, 0 * t, color="C4", label=r"$p_\varphi$ (cyclic $\varphi$)", animated=True)[0]
    h_line = axc.plot(t, 0 * t, color="C2", label="energy function h", animated=True)[0]
    axc.title.set_animated(True)
    _no_offset_text(axc)
    axc.set_xlabel("t (s)")
    axc.set_ylabel("relative change from t = 0")
    axc.legend(loc="upper left", **_LEGEND)

    n_done = {"n": 0}

    def update(theta0, theta_dot0, phi_dot0, a, omega):
        if abs(a) >= 1:
            raise ValueError("the drive amplitude a must satisfy |a| < 1 (the length must stay positive)")
        values = {"m": 1.0, "l0": 1.0, "a": a, "omega": omega, "g": 9.81}
        numeric = system.to_numeric(values, _reference="numpy")
        tr = numeric.simulate([theta0, 0.0, theta_dot0, phi_dot0], (0.0, t_max), t_eval=t)
        h, p = h_of(tr.t, tr.y, values), p_of(tr.t, tr.y, values)
        length = 1.0 + a * np.sin(omega * tr.t)
        x, y = length * np.sin(tr.y[0]) * np.cos(tr.y[1]), length * np.sin(tr.y[0]) * np.sin(tr.y[1])
        path.set_data(x, y)
        R = fit_scale(axp.get_xlim()[1] if n_done["n"] else 0.0, 1 + abs(a))
        n_done["n"] += 1
        axp.set_xlim(-R, R)
        axp.set_ylim(-R, R)
        dp = (p - p[0]) / max(abs(p[0]), 1e-12)
        dh = (h - h[0]) / max(abs(h[0]), 1e-12)
        p_line.set_ydata(dp)
        h_line.set_ydata(dh)
        fit_limits(axc, 0.0, max(np.max(np.abs(dp)), np.max(np.abs(dh)), 1e-12), symmetric=True, decade=True)
        axc.set_title(f"max relative change: p_phi {np.max(np.abs(dp)):.1e}, h {np.max(np.abs(dh)):.1e}",
                      fontsize=10)

    controls = {
        "theta0": _float_slider(theta0, 0.1, 3.0, 0.01, "θ0 (rad)"),
        "theta_dot0": _float_slider(theta_dot0, -5.0, 5.0, 0.1, "θ̇0 (rad/s)"),
        "phi_dot0": _float_slider(phi_dot0, -5.0, 5.0, 0.1, "φ̇0 (rad/s)"),
        "a": _float_slider(a, 0.0, 0.5, 0.01, "drive a"),
        "omega": _float_slider(omega, 0.5, 10.0, 0.1, "drive ω (rad/s)"),
    }
    return Explorer(fig, controls, update, blit=True)


# -- driven damped pendulum -----------------------------------------------------------------------
def explore_driven_pendulum(gamma: float = 1.06, beta: float = 2.356194490192345,
                            omega0: float = 9.42477796076938, omega: float = 6.283185307179586,
                            phi0: float = -1.5707963267948966, phi_dot0: float = 0.0,
                            n_transient: int = 60, n_shown: int = 8, n_section: int = 120) -> Explorer:
    """Explorer of the driven damped pendulum (:class:`mechanics.DrivenDampedPendulum`).

    Sliders: the drive strength ``gamma`` (relative to gravity), the damping ``beta`` (1/s), the
    natural and drive frequencies ``omega0``, ``omega`` (rad/s) and the initial state
    ``(phi0, phi_dot0)`` (rad, rad/s; ``phi`` from the downward vertical). Panels: ``phi(t)`` over the
    last ``n_shown`` drive periods after ``n_transient`` periods of transient, the same stretch as a
    phase portrait (``phi`` wrapped to ``[-pi, pi)``), and the stroboscopic section: the state once
    per drive period for ``n_section`` periods after the transient (one point for period 1, two for
    period 2, a scattered set for chaos); the measured period is in the title. One integration per
    move (adaptive DOP853 at ``rtol = 1e-8``, compiled when numba is available), light enough for the
    browser. Non-positive frequencies or a negative damping show a message. Fixed axes limits, so a
    move redraws only the curves (``Explorer(blit=True)``).

    Parameters
    ----------
    gamma : float
        Drive strength relative to gravity; the initial value of its slider.
    beta : float
        Damping, 1/s; the initial value of its slider.
    omega0 : float
        Natural frequency, rad/s; the initial value of its slider.
    omega : float
        Drive (or spin) frequency, rad/s; the initial value of its slider.
    phi0 : float
        Initial angle ``phi``, rad; the initial value of its slider.
    phi_dot0 : float
        Initial rate ``phi'``, rad/s; the initial value of its slider.
    n_transient : int
        Drive periods of transient left out.
    n_shown : int
        Drive periods shown.
    n_section : int
        Drive periods of the stroboscopic section.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_driven_pendulum
    >>> explorer = explore_driven_pendulum()
    >>> sorted(explorer.controls)  # the sliders
    ['beta', 'gamma', 'omega', 'omega0', 'phi0', 'phi_dot0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    import numpy as np
    from matplotlib.figure import Figure

    from .pendulums import DrivenDampedPendulum, stroboscopic_period, wrap_angle

    n_transient, n_shown, n_section = int(n_transient), int(n_shown), int(n_section)
    fig = Figure(figsize=(11.0, 3.6), layout="none")   # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.15, top=0.88, wspace=0.32)
    axt = fig.add_subplot(1, 3, 1)
    axp = fig.add_subplot(1, 3, 2)
    axs = fig.add_subplot(1, 3, 3)
    line_t = axt.plot([], [], color="C0", lw=1.0, animated=True)[0]
    axt.set_xlabel("t / T (drive periods)")
    axt.set_ylabel(r"$\varphi$ (rad)")
    axt.set_xlim(n_transient, n_transient + n_shown)
    axt.set_ylim(-2 * np.pi, 2 * np.pi)
    axt.title.set_animated(True)
    axt.set_title(" ", fontsize=10)
    line_p = axp.plot([], [], color="C0", lw=0.8, animated=True)[0]
    axp.set_xlabel(r"$\varphi$ wrapped (rad)")
    axp.set_ylabel(r"$\dot\varphi$ (rad/s)")
    axp.set_xlim(-np.pi, np.pi)
    axp.set_ylim(-40, 40)
    axp.set_title("phase portrait", fontsize=10)
    pts = axs.plot([], [], "o", color="C3", ms=2.5, animated=True)[0]
    axs.set_xlabel(r"$\varphi$ wrapped (rad)")
    axs.set_ylabel(r"$\dot\varphi$ (rad/s)")
    axs.set_xlim(-np.pi, np.pi)
    axs.set_ylim(-40, 40)
    axs.title.set_animated(True)
    axs.set_title(" ", fontsize=10)

    def update(gamma, beta, omega0, omega, phi0, phi_dot0):
        pend = DrivenDampedPendulum(omega0=omega0, beta=beta, gamma=gamma, omega=omega)
        T = pend.period
        t_show = T * np.linspace(n_transient, n_transient + n_shown, 60 * n_shown + 1)
        t_strobe = pend.stroboscopic_times(n_transient, n_section)
        t_all = np.union1d(t_show, t_strobe)
        tr = pend.simulate([phi0, phi_dot0], (0.0, t_all[-1]), t_eval=t_all, rtol=1e-8, atol=1e-8)
        show = np.isin(t_all, t_show)
        strobe = tr.y[:, np.isin(t_all, t_strobe)]
        phi = tr.y[0, show]
        line_t.set_data(t_all[show] / T, phi - 2 * np.pi * np.round(np.mean(phi) / (2 * np.pi)))
        line_p.set_data(wrapped_curve(phi), tr.y[1, show])
        pts.set_data(wrap_angle(strobe[0]), strobe[1])
        p = stroboscopic_period(strobe[:, n_section // 2:], tol=1e-4)
        axs.set_title(f"stroboscopic section: {'period ' + str(p) if p else 'no period up to ' + str(n_section // 4)}",
                      fontsize=10)
        axt.set_title(f"angle after the transient (γ = {gamma:.4f})", fontsize=10)

    controls = {
        "gamma": _float_slider(gamma, 0.0, 1.6, 0.0005, "γ", fmt=".4f"),
        "beta": _float_slider(beta, 0.0, 6.0, 0.01, "β (1/s)"),
        "omega0": _float_slider(omega0, 0.0, 20.0, 0.01, "ω0 (rad/s)"),
        "omega": _float_slider(omega, 0.0, 20.0, 0.01, "ω (rad/s)"),
        "phi0": _float_slider(phi0, -3.14, 3.14, 0.01, "φ0 (rad)"),
        "phi_dot0": _float_slider(phi_dot0, -20.0, 20.0, 0.1, "φ'0 (rad/s)"),
    }
    return Explorer(fig, controls, update, blit=True)


__all__.append("explore_driven_pendulum")


# -- constraints: the bead on a spinning hoop --------------------------------------------------------
def explore_bead_on_hoop(omega: float = 4.0, theta0: float = 0.5, theta_dot0: float = 0.0, R: float = 1.0,
                         g: float = 9.81, t_max: float = 10.0) -> Explorer:
    """Explorer of the bead on a hoop spun about its vertical diameter (:func:`mechanics.hoop.bead_on_hoop`).

    Sliders: the spin rate ``omega`` (rad/s), the initial angle ``theta0`` from the bottom of the
    hoop (rad) and rate ``theta_dot0`` (rad/s), and the radius ``R`` (m); mass 1 kg. Panels: the
    effective potential ``U(theta) = -m g R cos(theta) - m R^2 omega^2 sin^2(theta)/2`` in units of
    ``m g R``, with its equilibria (filled: stable, open: unstable), the level of the motion's
    conserved energy function ``h`` and the start of the bead; and ``theta(t)`` wrapped to
    ``(-pi, pi]``, with the stable equilibria dotted. Above ``omega^2 = g/R`` the bottom turns
    unstable and two off-axis equilibria ``cos(theta) = g/(R omega^2)`` appear. ``R = 0`` shows a
    message instead of a figure.

    Parameters
    ----------
    omega : float
        Drive (or spin) frequency, rad/s; the initial value of its slider.
    theta0 : float
        Initial angle ``theta``, rad; the initial value of its slider.
    theta_dot0 : float
        Initial rate ``theta'``, rad/s; the initial value of its slider.
    R : float
        Hoop radius, m; the initial value of its slider.
    g : float
        Gravitational acceleration, m/s^2.
    t_max : float
        Simulated time, s.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_bead_on_hoop
    >>> explorer = explore_bead_on_hoop()
    >>> sorted(explorer.controls)  # the sliders
    ['R', 'omega', 'theta0', 'theta_dot0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    import numpy as np
    from matplotlib.figure import Figure

    from .hoop import bead_on_hoop, hoop_effective_potential, hoop_equilibria

    system = bead_on_hoop()
    fig = Figure(figsize=(10.0, 3.8), layout="none")   # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.88, wspace=0.25)
    axu = fig.add_subplot(1, 2, 1)
    axt = fig.add_subplot(1, 2, 2)
    th = np.linspace(-np.pi, np.pi, 361)
    t = np.linspace(0.0, t_max, 800)
    ticks = ([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], ["−π", "−π/2", "0", "π/2", "π"])
    u_line = axu.plot(th, 0 * th, color="C0", lw=1.5, animated=True)[0]
    h_line = axu.plot([], [], color="C3", lw=1.0, ls="--", label="level h of the motion", animated=True)[0]
    stable = axu.plot([], [], "o", color="k", ms=6, label="stable", animated=True)[0]
    unstable = axu.plot([], [], "o", mfc="white", mec="k", ms=6, label="unstable", animated=True)[0]
    start = axu.plot([], [], "o", color="C3", ms=5, animated=True)[0]
    axu.set_xlim(-np.pi, np.pi)
    axu.set_xticks(*ticks)
    axu.set_ylim(-1.2, 1.2)
    axu.set_xlabel(r"$\theta$ (rad, from the bottom)")
    axu.set_ylabel(r"$U / (m g R)$")
    axu.legend(loc="lower left", **_LEGEND)
    axu.title.set_animated(True)
    axu.set_title(" ", fontsize=10)
    th_line = axt.plot(t, 0 * t, color="C0", animated=True)[0]
    eq_lines = axt.plot(t[[0, -1, -1, 0]], [np.nan] * 4, color="0.4", lw=0.8, ls=":", animated=True)[0]
    axt.set_xlim(0.0, t_max)
    axt.set_ylim(-1.08 * np.pi, 1.08 * np.pi)
    axt.set_yticks(*ticks)
    axt.set_xlabel("t (s)")
    axt.set_ylabel(r"$\theta$ (rad)")
    axt.title.set_animated(True)
    axt.set_title(" ", fontsize=10)

    def update(omega, theta0, theta_dot0, R):
        eqs = hoop_equilibria(omega, g=g, R=R)          # ValueError for R <= 0
        scale = g * R                                   # m g R with m = 1 kg

        def U(x):
            return hoop_effective_potential(x, omega, g=g, R=R) / scale

        Uth = U(th)
        u_line.set_ydata(Uth)
        st = [e.theta for e in eqs if e.stable]
        un = [e.theta for e in eqs if not e.stable] + [-np.pi]     # the top at both ends of the axis
        stable.set_data(st, U(np.array(st)))
        unstable.set_data(un, U(np.array(un)))
        numeric = system.to_numeric({"m": 1.0, "g": g, "R": R, "omega": omega}, _reference="numpy")
        tr = numeric.simulate([theta0, theta_dot0], (0.0, t_max), t_eval=t, rtol=1e-8, atol=1e-10)
        h = float(numeric.energy(tr.y[:, 0])) / scale
        h_line.set_data([-np.pi, np.pi], [h, h])
        start.set_data([np.angle(np.exp(1j * theta0))], [U(theta0)])
        fit_limits(axu, Uth.min(), max(Uth.max(), h), pad=0.06, min_fill=0.3)
        th_line.set_ydata(wrapped_curve(tr.y[0]))
        eq_lines.set_ydata([st[0], st[0], st[-1], st[-1]])
        axu.set_title(f"ω = {omega:.2f} rad/s, critical √(g/R) = {np.sqrt(g / R):.2f} rad/s", fontsize=10)
        if np.abs(tr.y[0]).max() > np.pi:
            axt.set_title("the bead goes round the hoop", fontsize=10)
        else:
            axt.set_title(f"θ between {tr.y[0].min():.2f} and {tr.y[0].max():.2f} rad", fontsize=10)

    controls = {
        "omega": _float_slider(omega, 0.0, 8.0, 0.05, "ω (rad/s)"),
        "theta0": _float_slider(theta0, -3.1, 3.1, 0.01, "θ0 (rad)"),
        "theta_dot0": _float_slider(theta_dot0, -8.0, 8.0, 0.1, "θ̇0 (rad/s)"),
        "R": _float_slider(R, 0.0, 2.0, 0.05, "R (m)"),
    }
    return Explorer(fig, controls, update, blit=True)


__all__ += ["explore_bead_on_hoop"]


# -- small oscillations: the double pendulum's normal modes ------------------------------------------
def explore_double_pendulum_modes(mass_ratio: float = 1.0, amplitude: float = 0.2, mode: int = 1,
                                  t_max: float = 15.0) -> Explorer:
    """The double pendulum started on a normal mode: the linear prediction against the full motion.

    Unit lengths, ``m1 = 1`` kg, ``g = 9.81`` m/s^2. Sliders: the mass ratio ``m2/m1``, the
    amplitude (rad: the largest of the two starting angles) and ``mode``: 1 the slow mode, 2 the
    fast mode, 3 an equal mixture of both (beats). The pendulum starts at rest on that shape.
    Panels: ``theta1(t)`` and ``theta2(t)`` divided by the amplitude, of the full nonlinear motion
    (solid) and of the linearised equations (dashed, :meth:`mechanics.NormalModes.linear_solution`;
    divided by the amplitude it does not depend on it). For small amplitudes the curves coincide;
    for large ones the full motion is slower and leaves the mode.
    A zero mass ratio shows a message instead of a figure.

    Parameters
    ----------
    mass_ratio : float
        ``m2 / m1``; the initial value of its slider.
    amplitude : float
        Initial perturbation amplitude (units of ``q``; for the modes and Foucault explorers: rad, m); the initial value of its slider.
    mode : int
        Initial mode number; the initial value of its slider.
    t_max : float
        Simulated time, s.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_double_pendulum_modes
    >>> explorer = explore_double_pendulum_modes()
    >>> sorted(explorer.controls)  # the sliders
    ['amplitude', 'mass_ratio', 'mode']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    import numpy as np
    from matplotlib.figure import Figure

    from ._validation import positive
    from .pendulums import DoublePendulum

    fig = Figure(figsize=(10.0, 3.8), layout="none")   # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.14, top=0.84, wspace=0.22)
    # the key as static text above the panels (a legend inside the axes would sit under the curves)
    fig.text(0.5, 0.965, "solid: full equations      dashed: linearised equations (normal modes)",
             ha="center", va="top", fontsize=9)
    ax1 = fig.add_subplot(1, 2, 1)
    ax2 = fig.add_subplot(1, 2, 2)
    t = np.linspace(0.0, t_max, 1200)
    lines = []
    for ax, k, name in ((ax1, 0, r"$\theta_1$"), (ax2, 1, r"$\theta_2$")):
        full = ax.plot(t, 0 * t, color="C0", lw=1.4, label="full equations", animated=True)[0]
        lin = ax.plot(t, 0 * t, color="C1", lw=1.2, ls="--", label="linearised (normal modes)", animated=True)[0]
        lines.append((full, lin))
        ax.set_xlim(0.0, t_max)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(name + " / amplitude")
        ax.title.set_animated(True)
        ax.set_title(" ", fontsize=10)
    ax1.set_ylim(-1.2, 1.2)
    ax2.set_ylim(-1.2, 1.2)
    names = {1: "slow mode", 2: "fast mode", 3: "both modes (beats)"}

    def update(mass_ratio, amplitude, mode):
        positive("mass ratio m2/m1", mass_ratio)
        positive("amplitude", amplitude)
        pend = DoublePendulum(m1=1.0, m2=mass_ratio, l1=1.0, l2=1.0, g=9.81)
        modes = pend.system.normal_modes([0.0, 0.0], pend.parameters)
        S = modes.shapes
        shape = S[:, 0] if mode == 1 else (S[:, 1] if mode == 2 else S[:, 0] + S[:, 1])
        q0 = amplitude * shape / np.abs(shape).max()
        y0 = np.array([q0[0], q0[1], 0.0, 0.0])
        tr = pend.simulate(y0, (0.0, t_max), t_eval=t, rtol=1e-9, atol=1e-11)
        linear = modes.linear_solution(t, y0)
        top = 0.0
        for k, (full, lin) in enumerate(lines):
            full.set_ydata(tr.y[k] / amplitude)
            lin.set_ydata(linear[k] / amplitude)
            top = max(top, np.abs(tr.y[k]).max() / amplitude, np.abs(linear[k]).max() / amplitude)
        for ax in (ax1, ax2):
            fit_limits(ax, -top, top, symmetric=True, pad=0.05, min_fill=0.5)
        w = modes.frequencies
        ax1.set_title(f"{names[mode]}, m2/m1 = {mass_ratio:.2f}: ω = {w[0]:.3f}, {w[1]:.3f} rad/s", fontsize=10)
        gap = np.abs(tr.y[:2] - linear[:2]).max()
        ax2.set_title(f"largest gap between full and linear: {gap:.2g} rad", fontsize=10)

    controls = {
        "mass_ratio": _float_slider(mass_ratio, 0.0, 3.0, 0.05, "m2/m1"),
        "amplitude": _float_slider(amplitude, 0.01, 1.5, 0.01, "amplitude (rad)"),
        "mode": widgets.IntSlider(value=mode, min=1, max=3, step=1, description="mode",
                                  continuous_update=False),
    }
    return Explorer(fig, controls, update, blit=True)


__all__ += ["explore_double_pendulum_modes"]


# -- Hamiltonian mechanics: the pendulum's phase portrait --------------------------------------------
def explore_phase_portrait(theta0: float = 1.0, p0: float = 0.0, b: float = 0.0, t_max: float | None = None,
                           g: float = 9.81) -> Explorer:
    """A motion of the plane pendulum in its phase plane ``(theta, p_theta)``, with friction if wanted.

    Unit mass and length (so ``p_theta = m l^2 theta' = theta'`` in kg m^2/s), ``g`` in m/s^2.
    Sliders: the initial angle ``theta0`` from the downward vertical (rad), the initial momentum
    ``p0`` and the damping ``b >= 0`` of the Rayleigh function ``R = b theta'^2 / 2`` (kg m^2/s).
    The background, drawn once, is the level curves of ``H = p^2/(2 m l^2) - m g l cos(theta)``
    with the separatrix ``H = m g l`` (orange); the motion over ``t_max`` s (simulated with
    :class:`mechanics.LagrangianSystem`, ``theta`` wrapped to ``[-pi, pi)``) runs along a level
    curve without friction and spirals in towards the bottom with it. The title gives the
    starting energy and the period of that orbit (:func:`mechanics.hamiltonian.pendulum_period`
    for a libration). Fixed axes limits, so a move redraws only the orbit (``Explorer(blit=True)``).

    Parameters
    ----------
    theta0 : float
        Initial angle ``theta``, rad; the initial value of its slider.
    p0 : float
        Initial momentum ``p_theta``, kg m^2/s; the initial value of its slider.
    b : float
        Damping of the Rayleigh function, kg m^2/s, >= 0; the initial value of its slider.
    t_max : float or None
        Simulated time, s. ``t_max=None`` (the default) is the platform's default of the simulated time span: 12 s
        in a desktop kernel, 8 s in the reader's browser (the live book,
        ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.
    g : float
        Gravitational acceleration, m/s^2.

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_phase_portrait
    >>> explorer = explore_phase_portrait()
    >>> sorted(explorer.controls)  # the sliders
    ['b', 'p0', 'theta0']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    t_max = _platform_default("explore_phase_portrait", "t_max", t_max)
    import numpy as np
    import sympy as sp
    from matplotlib.figure import Figure

    from ._validation import nonnegative
    from .hamiltonian import pendulum_period
    from .lagrangian import LagrangianSystem
    from .pendulums import wrap_angle

    t_sym = sp.Symbol("t")
    theta = sp.Function("theta")(t_sym)
    b_sym = sp.Symbol("b", nonnegative=True)
    system = LagrangianSystem(theta.diff(t_sym) ** 2 / 2 + g * sp.cos(theta), [theta], t_sym,
                              dissipation=b_sym * theta.diff(t_sym) ** 2 / 2)
    p_max = 11.0
    fig = Figure(figsize=(7.5, 4.2), layout="none")    # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.13, top=0.9)
    ax = fig.add_subplot()
    th = np.linspace(-np.pi, np.pi, 241)
    pp = np.linspace(-p_max, p_max, 221)
    TH, PP = np.meshgrid(th, pp)
    H = PP ** 2 / 2 - g * np.cos(TH)
    ax.contour(TH, PP, H, levels=np.linspace(-0.9 * g, 5 * g, 14), colors="0.75", linewidths=0.7)
    ax.contour(TH, PP, H, levels=[g], colors="C1", linewidths=1.5)
    orbit = ax.plot([], [], color="C0", lw=1.4, animated=True)[0]
    start = ax.plot([], [], "o", color="C3", ms=6, animated=True)[0]
    ax.set_xlim(-np.pi, np.pi)
    ax.set_ylim(-p_max, p_max)
    ax.set_xticks([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], ["−π", "−π/2", "0", "π/2", "π"])
    ax.set_xlabel(r"$\theta$ (rad, from the bottom)")
    ax.set_ylabel(r"$p_\theta$ (kg m²/s)")
    ax.title.set_animated(True)
    ax.set_title(" ", fontsize=10)
    t = np.linspace(0.0, t_max, 1200)

    def update(theta0, p0, b):
        nonnegative("b", b)
        numeric = system.to_numeric({b_sym: b}, _reference="numpy")
        tr = numeric.simulate([theta0, p0], (0.0, t_max), t_eval=t, rtol=1e-8, atol=1e-10)
        orbit.set_data(wrapped_curve(tr.y[0]), tr.y[1])
        start.set_data([wrap_angle(theta0)], [p0])
        E = float(numeric.energy(tr.y[:, 0]))
        if E < g:
            amplitude = float(np.arccos(-E / g))
            kind = f"libration, period {pendulum_period(amplitude, g=g):.3f} s (amplitude {amplitude:.2f} rad)"
        elif E > g:
            kind = "rotation over the top"
        else:
            kind = "on the separatrix: infinite period"
        end = f", after {t_max:g} s: {float(numeric.energy(tr.y[:, -1])):.2f} J" if b > 0 else ""
        ax.set_title(f"E = {E:.2f} J (separatrix {g:.2f} J): {kind}{end}", fontsize=9)

    controls = {
        "theta0": _float_slider(theta0, -3.1, 3.1, 0.01, "θ0 (rad)"),
        "p0": _float_slider(p0, -8.0, 8.0, 0.05, "p0 (kg m²/s)"),
        "b": _float_slider(b, 0.0, 1.0, 0.01, "b (kg m²/s)"),
    }
    return Explorer(fig, controls, update, blit=True)


__all__ += ["explore_phase_portrait"]


# -- rotating frames: the Foucault pendulum ------------------------------------------------------------
#: Largest release amplitude over length (about 6 degrees) for which the Foucault explorer draws:
#: the pendulum's equations are first order in the amplitude.
MAX_SWING = 0.1


def explore_foucault(latitude: float = 48.8462, l: float = 67.0, speedup: float = 200.0,
                     n_swings: int | None = None, amplitude: float = 1.0) -> Explorer:
    """The Foucault pendulum's track seen from above, on an Earth turning ``speedup`` times faster.

    Sliders: the latitude (degrees, -90 to 90, positive north), the length ``l`` (m) and the
    factor ``speedup`` by which the Earth's rotation rate is multiplied (``Omega = speedup *
    7.2921159e-5`` rad/s; 0 is a non-rotating Earth). The bob (:class:`mechanics.FoucaultPendulum`)
    is released at rest ``amplitude`` m north of its rest position and followed for ``n_swings``
    oscillation periods ``2 pi sqrt(l/g)``; the panel shows its track (``x`` east, ``y`` north) and
    the swing plane's direction at the start and at the end. The title compares the measured
    precession rate (:meth:`~mechanics.FoucaultPendulum.measured_precession_rate`) with
    ``Omega sin(latitude)`` (:attr:`~mechanics.FoucaultPendulum.precession_rate`), positive
    clockwise seen from above. A zero length shows a message, and so does a length for which the
    release is not a small swing (``amplitude > 0.1 l``: the equations are those of small swings,
    :class:`mechanics.FoucaultPendulum`). Fixed axes limits, so a move redraws
    only the track (``Explorer(blit=True)``).

    Parameters
    ----------
    latitude : float
        Latitude, degrees (positive north); the initial value of its slider.
    l : float
        Length (pivot to centre of mass, or the string), m; the initial value of its slider.
    speedup : float
        Factor multiplying the Earth's rotation rate; the initial value of its slider.
    n_swings : int or None
        Number of oscillation periods followed. ``n_swings=None`` (the default) is the platform's default of the
        number of swings followed: 12 swings in a desktop kernel, 8 swings in the reader's browser (the live
        book, ``mechanics.widgets.BROWSER_DEFAULTS``); a value given is used as is.
    amplitude : float
        Initial perturbation amplitude (units of ``q``; for the modes and Foucault explorers: rad, m).

    Returns
    -------
    Explorer
        The sliders, the figure and the message area; ``explorer.widget`` is what a notebook shows.

    Examples
    --------
    >>> from mechanics.widgets import explore_foucault
    >>> explorer = explore_foucault()
    >>> sorted(explorer.controls)  # the sliders
    ['l', 'latitude', 'speedup']
    >>> explorer.n_updates, explorer.message.value  # drawn once, no error
    (1, '')
    """
    n_swings = _platform_default("explore_foucault", "n_swings", n_swings)
    import numpy as np
    from matplotlib.figure import Figure

    from .pendulums import EARTH_OMEGA, FoucaultPendulum

    n_swings = int(n_swings)
    a = float(amplitude)
    fig = Figure(figsize=(6.0, 5.4), layout="none")    # fixed margins: a layout engine would cost most of each redraw
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.1, top=0.88)
    ax = fig.add_subplot()
    track = ax.plot([], [], color="C0", lw=0.8, animated=True)[0]
    plane0 = ax.plot([], [], color="0.4", lw=1.2, ls="--", label="swing plane at the start", animated=True)[0]
    plane1 = ax.plot([], [], color="C3", lw=1.5, label="swing plane at the end", animated=True)[0]
    ax.set_xlim(-1.15 * a, 1.15 * a)
    ax.set_ylim(-1.15 * a, 1.15 * a)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.legend(handles=[plane0, plane1], loc="lower left", **_LEGEND)
    ax.title.set_animated(True)
    ax.set_title(" ", fontsize=9)

    def update(latitude, l, speedup):
        pend = FoucaultPendulum(l=l, latitude=np.radians(latitude), Omega=speedup * EARTH_OMEGA)
        if a > MAX_SWING * l:
            raise ValueError(f"the model is that of small swings (amplitude/l at most {MAX_SWING:g}): a "
                             f"release {a:g} m out needs l of at least {a / MAX_SWING:g} m (here l = {l:g} m)")
        T = 2 * np.pi / pend.omega0
        t = np.linspace(0.0, n_swings * T, 80 * n_swings + 1)
        tr = pend.simulate([0.0, a, 0.0, 0.0], (0.0, t[-1]), t_eval=t, rtol=1e-9, atol=1e-12 * a)
        track.set_data(tr.y[0], tr.y[1])
        t_mid, az = pend.swing_azimuth(tr)
        for line, angle in ((plane0, az[0]), (plane1, az[-1])):
            c, s = a * np.cos(angle), a * np.sin(angle)
            line.set_data([-c, c], [-s, s])
        measured = pend.measured_precession_rate(tr)
        predicted = pend.precession_rate
        ax.set_title(f"{n_swings} swings in {t[-1]:.0f} s, Ω = {speedup:g} × Earth's\n"
                     f"precession measured {measured:+.5f} rad/s, Ω sin(latitude) = {predicted:+.5f} rad/s",
                     fontsize=9)

    controls = {
        "latitude": _float_slider(latitude, -90.0, 90.0, 0.5, "latitude (°)", fmt=".1f"),
        "l": _float_slider(l, 0.0, 100.0, 1.0, "l (m)", fmt=".0f"),
        "speedup": _float_slider(speedup, 0.0, 1000.0, 10.0, "Ω speed-up", fmt=".0f"),
    }
    return Explorer(fig, controls, update, blit=True)


__all__ += ["explore_foucault"]


# --------------------------------------------------------------------------- the live book
#: The defaults of the explorers' parameters whose value depends on the platform, in a desktop
#: kernel (CPython, numba): the explorer's signature has ``None`` for them, which means "the
#: platform's default".
DESKTOP_DEFAULTS = {
    "explore_double_pendulum": {"t_max": 20.0},
    "explore_heavy_top": {"t_max": 3.0},
    "explore_free_rigid_body": {"t_max": 30.0},
    "explore_spherical_pendulum": {"t_max": 10.0},
    "explore_coordinates": {"t_max": 20.0},
    "explore_noether": {"t_max": 20.0},
    "explore_phase_portrait": {"t_max": 12.0},
    "explore_foucault": {"n_swings": 12},
}

#: Lighter defaults of the same parameters when the explorers run in the reader's browser (the live
#: book: Pyodide, ``sys.platform == "emscripten"``, no numba, a few times slower than a desktop
#: kernel): a shorter time span, so that a slider move stays interactive. Only defaults change; a
#: value the caller passes is used as given.
BROWSER_DEFAULTS = {
    "explore_double_pendulum": {"t_max": 4.0},
    "explore_heavy_top": {"t_max": 1.0},
    "explore_free_rigid_body": {"t_max": 15.0},
    "explore_spherical_pendulum": {"t_max": 5.0},
    "explore_coordinates": {"t_max": 10.0},
    "explore_noether": {"t_max": 10.0},
    "explore_phase_portrait": {"t_max": 8.0},
    "explore_foucault": {"n_swings": 8},
}

#: True in the reader's browser (Pyodide); decides which table :func:`_platform_default` reads.
_IN_BROWSER = __import__("sys").platform == "emscripten"


def _platform_default(explorer: str, name: str, value):
    """``value``, or when it is ``None`` the platform's default of parameter ``name`` of ``explorer``.

    The default comes from :data:`BROWSER_DEFAULTS` in the browser (``_IN_BROWSER``) and from
    :data:`DESKTOP_DEFAULTS` elsewhere; both tables name the same parameters.
    """
    if value is not None:
        return value
    return (BROWSER_DEFAULTS if _IN_BROWSER else DESKTOP_DEFAULTS)[explorer][name]
