"""Figure and animation helpers shared by the chapters.

Figures are made with :class:`matplotlib.figure.Figure` through pyplot in the
notebooks, in one book style (:func:`use_book_style`, called once at the top of every
chapter); animations are rendered to self-contained HTML (``to_jshtml``) with
downsampled frames so that the pages of the static book stay light and play
without a kernel.
"""

from __future__ import annotations

import re
from typing import Callable, Sequence

import numpy as np

__all__ = ["BOOK_COLORS", "book_rc", "box_faces", "frame_indices", "jshtml_animation", "offline_player",
           "orthographic_view", "player_icon", "use_book_style", "wrapped_curve"]

#: The book's colour cycle: the Okabe-Ito palette (distinguishable with the common colour-vision
#: deficiencies and in greyscale print), without its yellow, which is too faint on white.
BOOK_COLORS = ("#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000")


def book_rc() -> dict:
    """The matplotlib settings of the book style (see :func:`use_book_style`).

    Returns
    -------
    dict
        ``matplotlib.rcParams`` keys and values (font sizes, line widths, the colour cycle
        :data:`BOOK_COLORS`, grid, spines, constrained layout).

    Examples
    --------
    >>> from mechanics.plotting import BOOK_COLORS, book_rc
    >>> rc = book_rc()
    >>> rc['axes.spines.top'], rc['axes.spines.right']
    (False, False)
    >>> rc['axes.prop_cycle'].by_key()['color'] == list(BOOK_COLORS)
    True
    """
    from cycler import cycler

    return {
        "figure.figsize": (6.4, 4.0),
        "figure.dpi": 100,
        "figure.constrained_layout.use": True,
        "font.size": 10.0,
        "axes.titlesize": 11.0,
        "axes.labelsize": 10.0,
        "xtick.labelsize": 9.0,
        "ytick.labelsize": 9.0,
        "legend.fontsize": 9.0,
        "figure.titlesize": 12.0,
        "mathtext.fontset": "dejavusans",
        "lines.linewidth": 1.6,
        "lines.markersize": 5.0,
        "axes.linewidth": 0.8,
        "axes.prop_cycle": cycler(color=list(BOOK_COLORS)),
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.grid": True,
        "grid.color": "#b0b0b0",
        "grid.linewidth": 0.5,
        "grid.alpha": 0.5,
        "axes.axisbelow": True,
        "legend.frameon": False,
        "image.cmap": "viridis",
        "xtick.direction": "out",
        "ytick.direction": "out",
    }


def use_book_style(*, density: int = 2) -> None:
    """Set the one figure style of the book and sharp (high-density) inline figures.

    Call it once, in the first (hidden) import cell of a chapter. It updates
    ``matplotlib.rcParams`` with :func:`book_rc` (font sizes, line widths, the colour cycle
    :data:`BOOK_COLORS`, light grid, no top/right spines, constrained layout) and, inside an
    IPython kernel with the inline backend, makes every figure a PNG with ``density`` times the
    pixels of its displayed size: with ``density=2`` the kernel emits IPython's "retina" PNG
    (twice the pixels in each direction, and ``width``/``height`` output metadata of half that),
    which MyST-NB turns into ``<img width=... height=...>`` so that the page shows it at its
    nominal size and a high-DPI screen uses every pixel.

    ``fig.tight_layout()`` still works on a figure that asks for it (it replaces the
    constrained layout of that figure; matplotlib's warning about the change is silenced).

    Parameters
    ----------
    density : int, 1 or 2
        Pixels per displayed pixel of the inline PNGs (2 by default; 1 gives plain PNGs).

    Raises
    ------
    ValueError
        If ``density`` is not 1 or 2.

    Examples
    --------
    >>> import matplotlib
    >>> from mechanics.plotting import book_rc, use_book_style
    >>> use_book_style()  # outside a notebook: only the rcParams
    >>> matplotlib.rcParams['axes.spines.top'] == book_rc()['axes.spines.top']
    True
    >>> use_book_style(density=3)
    Traceback (most recent call last):
        ...
    ValueError: density must be 1 or 2, got 3
    """
    import warnings

    import matplotlib

    if density not in (1, 2):
        raise ValueError(f"density must be 1 or 2, got {density!r}")
    matplotlib.rcParams.update(book_rc())
    warnings.filterwarnings("ignore", message="The figure layout has changed to tight")
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython is a dependency of the book
        return
    shell = get_ipython()
    if shell is None or "inline" not in matplotlib.get_backend().lower():
        return
    from matplotlib_inline.backend_inline import set_matplotlib_formats
    from matplotlib_inline.config import InlineBackend

    fmt = "retina" if density == 2 else "png"
    InlineBackend.instance().figure_formats = {fmt}
    set_matplotlib_formats(fmt)


def wrapped_curve(angle) -> np.ndarray:
    """An angle (rad) wrapped to ``[-pi, pi)`` for plotting, ``NaN`` where it jumps by a turn.

    A line plot of the result has no vertical stroke across the plot where the angle passes
    ``+-pi``. The input is not changed.

    Parameters
    ----------
    angle : array_like
        Angles in rad (e.g. an unwrapped ``theta(t)`` along a trajectory).

    Returns
    -------
    ndarray
        The angles wrapped to ``[-pi, pi)``, with ``NaN`` at each sample that follows a jump of
        more than ``pi``.

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.plotting import wrapped_curve
    >>> np.round(wrapped_curve([3.0, 3.1, 3.2, 3.3]), 4)  # through +pi: NaN where the curve jumps
    array([ 3.    ,  3.1   ,     nan, -2.9832])
    """
    w = np.mod(np.asarray(angle, dtype=float) + np.pi, 2 * np.pi) - np.pi
    if w.ndim and w.size > 1:
        w[1:][np.abs(np.diff(w)) > np.pi] = np.nan
    return w


def frame_indices(n_samples: int, n_frames: int) -> np.ndarray:
    """Indices of ``n_frames`` samples spread evenly over ``n_samples`` (first and last included).

    Parameters
    ----------
    n_samples : int
        Number of samples, >= 1.
    n_frames : int
        Number of frames wanted, >= 1 (at most ``n_samples`` are returned).

    Returns
    -------
    ndarray of int
        Increasing sample indices, from 0 to ``n_samples - 1``.

    Raises
    ------
    ValueError
        If ``n_samples`` or ``n_frames`` is less than 1.

    Examples
    --------
    >>> from mechanics.plotting import frame_indices
    >>> frame_indices(101, 5)
    array([  0,  25,  50,  75, 100])
    >>> frame_indices(3, 10)
    array([0, 1, 2])
    """
    if n_samples < 1:
        raise ValueError(f"n_samples must be >= 1, got {n_samples}")
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    return np.unique(np.linspace(0, n_samples - 1, min(n_frames, n_samples)).round().astype(int))


def box_faces(half_widths) -> tuple[np.ndarray, np.ndarray]:
    """The six faces of a box centred at the origin, in body coordinates.

    Parameters
    ----------
    half_widths : array_like, shape (3,)
        Half the side lengths along the body axes ``e1, e2, e3`` (m).

    Returns
    -------
    faces : ndarray, shape (6, 4, 3)
        Corners of each face, in order around the face; faces normal to ``+e1, -e1, +e2, -e2,
        +e3, -e3``.
    normals : ndarray, shape (6, 3)
        The outward unit normal of each face.

    Raises
    ------
    ValueError
        If ``half_widths`` is not three positive finite numbers.

    Examples
    --------
    >>> from mechanics.plotting import box_faces
    >>> faces, normals = box_faces([1.0, 0.5, 0.25])
    >>> faces.shape, normals[0].tolist(), faces[0][:, 0].tolist()  # the +e1 face lies at x = 1
    ((6, 4, 3), [1.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0])
    """
    hw = np.asarray(half_widths, dtype=float)
    if hw.shape != (3,) or np.any(~np.isfinite(hw)) or np.any(hw <= 0):
        raise ValueError(f"half_widths must be three positive numbers, got {half_widths!r}")
    faces, normals = [], []
    for axis in range(3):
        o1, o2 = [k for k in range(3) if k != axis]
        for sign in (1, -1):
            quad = np.zeros((4, 3))
            for c, (s1, s2) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1))):
                quad[c, axis], quad[c, o1], quad[c, o2] = sign * hw[axis], s1 * hw[o1], s2 * hw[o2]
            faces.append(quad)
            normals.append(sign * np.eye(3)[axis])
    return np.array(faces), np.array(normals)


def orthographic_view(elev: float, azim: float) -> tuple[np.ndarray, np.ndarray]:
    """A fixed camera for flat (2-D) drawings of 3-D bodies.

    Parameters
    ----------
    elev, azim : float
        Elevation above the ``x-y`` plane and azimuth from the ``x`` axis of the viewing
        direction, in radians (the camera looks along ``-view``).

    Returns
    -------
    view : ndarray, shape (3,)
        Unit vector from the scene towards the camera: a face is visible when its outward
        normal ``n`` has ``n @ view > 0`` (back-face culling; a convex body needs no depth sort).
    screen : ndarray, shape (3, 2)
        Space vector ``v`` -> screen coordinates ``v @ screen`` (right, up).

    Raises
    ------
    ValueError
        If ``elev = +-pi/2`` (looking straight down the z axis leaves no "up" on the screen).

    Examples
    --------
    >>> import numpy as np
    >>> from mechanics.plotting import orthographic_view
    >>> view, screen = orthographic_view(0.0, 0.0)  # looking along -x
    >>> view.tolist(), np.round(screen, 12).tolist()  # screen right = y, up = z
    ([1.0, 0.0, 0.0], [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    """
    view = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    right = np.cross([0.0, 0.0, 1.0], view)
    norm = np.linalg.norm(right)
    if norm < 1e-12:
        raise ValueError("elev = +/- pi/2 looks straight down the z axis: choose another elevation")
    right /= norm
    up = np.cross(view, right)
    return view, np.stack([right, up], axis=1)


def jshtml_animation(fig, update: Callable[[int], Sequence], frames, *, fps: float = 20.0,
                     embed_limit_mb: float = 8.0, density: float | None = None, budget_mb: float = 4.0):
    """Render an animation of ``fig`` to an :class:`IPython.display.HTML` object.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, with its artists already created; it is shown at its size in pixels
        (``figsize * fig.dpi``). Its layout is computed once, for the first frame, and then
        kept (a layout engine re-run on every frame would cost time and make the plot jump).
    update : callable
        ``update(frame) -> iterable of artists``; changes the artists' data in place.
    frames : int or sequence
        Frames passed to ``update``.
    fps : float
        Frames per second of the player.
    embed_limit_mb : float
        Upper limit of the embedded animation size, in MB.
    density : float in [1, 4], optional
        Pixels per displayed pixel of the frames: the frames are rendered at ``density * fig.dpi``
        and the player shows them at the figure's size, so ``density=2`` is sharp on
        high-density screens. By default the largest of 2, 1.5 and 1 whose estimated size
        (from the first frame) stays within ``budget_mb``.
    budget_mb : float
        Size the automatic ``density`` aims to stay below, in MB.

    Returns
    -------
    IPython.display.HTML
        A self-contained JavaScript player that works in the static book and offline in
        JupyterLab: matplotlib's player links its button icons (Font Awesome) from a CDN, so
        the link is dropped and the icons are drawn as inline SVG (:func:`offline_player`).

    Raises
    ------
    ValueError
        If ``frames`` is empty or ``density`` is outside ``[1, 4]``.

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> from mechanics.plotting import jshtml_animation
    >>> fig = Figure(figsize=(2, 2), dpi=50); ax = fig.subplots()
    >>> line, = ax.plot([], []); _ = ax.set(xlim=(0, 2 * np.pi), ylim=(-1, 1))
    >>> x = np.linspace(0, 2 * np.pi, 50)
    >>> html = jshtml_animation(fig, lambda k: [line.set_data(x, np.sin(x - k / 2))], 4)
    >>> '<script' in html.data, 'font-awesome' in html.data  # a player, with no CDN link
    (True, False)
    """
    import io
    import tempfile
    from pathlib import Path

    import matplotlib
    import matplotlib.pyplot as plt
    from matplotlib.animation import HTMLWriter
    from IPython.display import HTML

    frame_list = list(range(frames)) if isinstance(frames, (int, np.integer)) else list(frames)
    if not frame_list:
        raise ValueError("frames must not be empty")
    if density is not None and not (1.0 <= float(density) <= 4.0):
        raise ValueError(f"density must lie in [1, 4], got {density!r}")
    update(frame_list[0])
    fig.canvas.draw()                                   # the layout of the first frame ...
    if fig.get_layout_engine() is not None:
        fig.set_layout_engine("none")                   # ... is kept for all frames
    if density is None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=2 * fig.dpi)
        per_frame_2x = len(buf.getvalue()) * 4 / 3      # base64
        density = 1.0
        for d, factor in ((2.0, 1.0), (1.5, 0.6)):      # PNG bytes grow about like the pixel count
            if per_frame_2x * factor * len(frame_list) <= budget_mb * 1e6:
                density = d
                break
    matplotlib.rcParams["animation.embed_limit"] = embed_limit_mb
    # The frames go to matplotlib's HTML writer one by one: each is drawn once, as the writer saves
    # it (FuncAnimation.save draws every frame a second time, for a screen this figure does not have).
    with tempfile.TemporaryDirectory() as tmp, matplotlib.rc_context({"savefig.bbox": None}):
        path = Path(tmp, "animation.html")
        writer = HTMLWriter(fps=fps, embed_frames=True, default_mode="loop")
        with writer.saving(fig, str(path), fig.dpi * float(density)):
            for frame in frame_list:
                update(frame)
                writer.grab_frame()
        html = path.read_text(encoding="utf-8")
    width = int(round(fig.get_size_inches()[0] * fig.dpi))
    html = re.sub(r'<img id="(_anim_img\w+)"', rf'<img id="\1" style="width: {width}px; max-width: 100%; height: auto"',
                  html, count=1)
    html = re.sub(r"(input\[type=range\]\.anim-slider \{\s*width: )\d+px", rf"\g<1>{max(width, 200)}px", html, count=1)
    html = offline_player(html)
    plt.close(fig)
    return HTML(html)


_FA_LINK = re.compile(r"<link\b[^>]*font-awesome[^>]*>\s*", re.IGNORECASE)
_FA_ICON = re.compile(r'<i class="fa (fa-[a-z-]+)( fa-flip-horizontal)?"></i>')

#: Inline SVG bodies (viewBox 0 0 16 16, drawn in the button's text colour) of the player's icons.
_SVG_SHAPES = {
    "fa-minus": '<rect x="2" y="7" width="12" height="2"/>',
    "fa-plus": '<rect x="2" y="7" width="12" height="2"/><rect x="7" y="2" width="2" height="12"/>',
    "fa-fast-backward": '<rect x="1" y="2" width="2" height="12"/><polygon points="9,2 3,8 9,14"/>'
                        '<polygon points="15,2 9,8 15,14"/>',
    "fa-step-backward": '<rect x="3" y="2" width="2.5" height="12"/><polygon points="13,2 5.5,8 13,14"/>',
    "fa-play-reverse": '<polygon points="13,2 3,8 13,14"/>',
    "fa-pause": '<rect x="3" y="2" width="3.5" height="12"/><rect x="9.5" y="2" width="3.5" height="12"/>',
    "fa-play": '<polygon points="3,2 13,8 3,14"/>',
    "fa-step-forward": '<polygon points="3,2 10.5,8 3,14"/><rect x="10.5" y="2" width="2.5" height="12"/>',
    "fa-fast-forward": '<polygon points="1,2 7,8 1,14"/><polygon points="7,2 13,8 7,14"/>'
                       '<rect x="13" y="2" width="2" height="12"/>',
}


def player_icon(name: str) -> str:
    """The inline SVG of one player button (``name`` a Font Awesome 4 icon name, e.g. ``"fa-play"``).

    Parameters
    ----------
    name : str
        A Font Awesome 4 icon name of matplotlib's player (``"fa-play"``, ``"fa-pause"``, ...), or
        ``"fa-play-reverse"``.

    Returns
    -------
    str
        An ``<svg>`` element drawn in the button's text colour.

    Raises
    ------
    ValueError
        If ``name`` is not one of the player's icons.

    Examples
    --------
    >>> from mechanics.plotting import player_icon
    >>> player_icon('fa-play')[:30]
    '<svg class="anim-icon" viewBox'
    >>> player_icon('fa-star')
    Traceback (most recent call last):
        ...
    ValueError: name must be one of ['fa-fast-backward', 'fa-fast-forward', 'fa-minus', 'fa-pause', 'fa-play', 'fa-play-reverse', 'fa-plus', 'fa-step-backward', 'fa-step-forward'], got 'fa-star'
    """
    if name not in _SVG_SHAPES:
        raise ValueError(f"name must be one of {sorted(_SVG_SHAPES)}, got {name!r}")
    shape = _SVG_SHAPES[name]
    return ('<svg class="anim-icon" viewBox="0 0 16 16" width="14" height="14" fill="currentColor" '
            'aria-hidden="true" focusable="false" style="vertical-align: middle">' + shape + "</svg>")


def offline_player(html: str) -> str:
    """Make matplotlib's ``to_jshtml`` player independent of the network and of fonts.

    Removes the Font Awesome stylesheet link (a CDN) and replaces each ``<i class="fa ...">``
    icon by an inline SVG drawing (:func:`player_icon`), so every button shows its icon on any
    system, whatever fonts it has; the reverse-play button gets a left-pointing triangle.

    Parameters
    ----------
    html : str
        The HTML of matplotlib's JavaScript animation player (``to_jshtml`` or ``HTMLWriter``).

    Returns
    -------
    str
        The same HTML without the stylesheet link and with inline SVG icons.

    Examples
    --------
    >>> from mechanics.plotting import offline_player
    >>> page = '<link rel="stylesheet" href="https://cdn.example/font-awesome.min.css"><button><i class="fa fa-pause"></i></button>'
    >>> out = offline_player(page)
    >>> 'cdn.example' in out, out.count('<svg')
    (False, 1)
    """
    html = _FA_LINK.sub("", html)

    def icon(match):
        name = match.group(1)
        if name == "fa-play" and match.group(2):
            name = "fa-play-reverse"
        return player_icon(name) if name in _SVG_SHAPES else player_icon("fa-play")

    return _FA_ICON.sub(icon, html)
