"""The explorer machinery: a blitted slider move shows the same picture as a full redraw."""

import io

import numpy as np
from PIL import Image

from mechanics.widgets import explore_double_pendulum, render_png


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def test_blitted_move_equals_full_redraw():
    explorer = explore_double_pendulum(t_max=5.0)
    assert explorer.blit
    for value in (2.0, 2.5, 1.2):                     # moves that keep the axes limits: blitted
        explorer.controls["theta1"].value = value
    assert explorer.message.value == ""
    live = _pixels(explorer.image.value)
    full = _pixels(render_png(explorer.figure, explorer.dpi))
    assert live.shape == full.shape
    assert np.mean(np.abs(live - full)) < 0.5          # mean difference below half a grey level
    assert np.mean(np.any(np.abs(live - full) > 40, axis=-1)) < 0.002   # hardly any differing pixels


def test_blitted_move_changes_the_picture_and_limits_trigger_a_redraw():
    explorer = explore_double_pendulum(t_max=5.0)
    before = explorer.image.value
    explorer.controls["omega1"].value = 1.0
    assert explorer.image.value != before
    key = explorer._background_key
    explorer.controls["l2"].value = 2.0                # new limits: the background is redrawn
    assert explorer._background_key != key
    live = _pixels(explorer.image.value)
    full = _pixels(render_png(explorer.figure, explorer.dpi))
    assert np.mean(np.abs(live - full)) < 0.5


def test_invalid_move_keeps_the_last_picture():
    explorer = explore_double_pendulum(t_max=5.0)
    before, n = explorer.image.value, explorer.n_updates
    explorer.controls["m1"].value = 0.0
    assert "m1" in explorer.message.value
    assert explorer.image.value == before and explorer.n_updates == n


# -- every explorer ------------------------------------------------------------------------------
import pytest  # noqa: E402

from mechanics import widgets  # noqa: E402

ALL_EXPLORERS = {
    "explore_free_rigid_body": dict(t_max=10.0),
    "explore_action": {},
    "explore_heavy_top": dict(t_max=1.0),
    "explore_spherical_pendulum": dict(t_max=4.0),
    "explore_double_pendulum": dict(t_max=5.0),
    "explore_coordinates": dict(t_max=10.0),
    "explore_noether": dict(t_max=5.0),
    "explore_driven_pendulum": dict(n_transient=20, n_section=40),
    "explore_phase_portrait": dict(t_max=5.0),
    "explore_foucault": dict(n_swings=4),
}

#: a slider position that the physics rejects, the word the message must contain
INVALID = {
    "explore_free_rigid_body": ("I3", 4.0, "triangle"),
    "explore_spherical_pendulum": ("l", 0.0, "l"),
    "explore_double_pendulum": ("m1", 0.0, "m1"),
    "explore_driven_pendulum": ("omega", 0.0, "omega"),
    "explore_foucault": ("l", 0.0, "l"),
}


def _covered_elsewhere() -> set:
    """Explorers tested in the other ``tests/test_widgets_*.py`` modules (their ``EXPLORERS``)."""
    import importlib.util
    import pathlib

    names = set()
    for path in sorted(pathlib.Path(__file__).parent.glob("test_widgets_*.py")):
        spec = importlib.util.spec_from_file_location(f"_covered_{path.stem}", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        names |= set(getattr(module, "EXPLORERS", {}))
    return names


def test_every_explorer_is_covered():
    names = {n for n in widgets.__all__ if n.startswith("explore_")}
    assert names == set(ALL_EXPLORERS) | _covered_elsewhere()


def _nudge(w, k=3):
    step = 1 if isinstance(w.value, int) else (w.step or 0.01)
    up = w.value + k * step
    return up if up <= w.max else w.value - k * step


@pytest.mark.parametrize("name", sorted(ALL_EXPLORERS))
def test_every_explorer_blits_the_same_picture_as_a_full_redraw(name):
    ex = getattr(widgets, name)(**ALL_EXPLORERS[name])
    assert ex.blit, f"{name} redraws the whole figure on every move"
    fig = ex.figure
    artists = [id(a) for ax in fig.axes for a in ax.get_children()]
    for key, w in ex.controls.items():           # one move of every slider
        n = ex.n_updates
        w.value = _nudge(w)
        assert ex.message.value == "" and ex.n_updates == n + 1, (key, ex.message.value)
        live = _pixels(ex.image.value)
        full = _pixels(render_png(fig, ex.dpi))
        assert live.shape == full.shape
        assert np.mean(np.abs(live - full)) < 0.5, key
        assert np.mean(np.any(np.abs(live - full) > 40, axis=-1)) < 0.002, key
    assert ex.figure is fig and [id(a) for ax in fig.axes for a in ax.get_children()] == artists   # in place
    animated = [a for ax in fig.axes for a in ax.get_children() if a.get_animated()]
    assert animated, "nothing is redrawn on a move"


@pytest.mark.parametrize("name", sorted(ALL_EXPLORERS))
def test_no_slider_position_gives_a_traceback(name):
    ex = getattr(widgets, name)(**ALL_EXPLORERS[name])
    for key, w in ex.controls.items():
        start = w.value
        for value in (w.min, w.max):
            w.value = value                          # refresh catches ValueError; anything else fails here
        w.value = start
        assert ex.message.value == "", (key, ex.message.value)
    if name in INVALID:
        key, value, word = INVALID[name]
        before, n = ex.image.value, ex.n_updates
        ex.controls[key].value = value
        assert word in ex.message.value and "Not possible" in ex.message.value
        assert ex.image.value == before and ex.n_updates == n      # the last valid picture stays


def test_static_png_has_twice_the_pixels_of_its_displayed_size():
    ex = widgets.explore_coordinates(t_max=5.0)
    bundle, meta = ex._repr_mimebundle_()
    import base64
    png = Image.open(io.BytesIO(base64.b64decode(bundle["image/png"])))
    w_in, h_in = ex.figure.get_size_inches()
    assert meta["image/png"]["width"] == round(w_in * ex.STATIC_DPI)
    assert png.size[0] == pytest.approx(2 * meta["image/png"]["width"], abs=2)
    assert png.size[1] == pytest.approx(2 * meta["image/png"]["height"], abs=2)


def test_fit_limits_keeps_limits_until_the_data_leave_or_shrink():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert widgets.fit_limits(ax, -0.9, 1.3)
    lo, hi = ax.get_ylim()
    assert lo <= -0.9 and hi >= 1.3
    assert not widgets.fit_limits(ax, -0.8, 1.2)             # still inside and filling: unchanged
    assert ax.get_ylim() == (lo, hi)
    assert widgets.fit_limits(ax, -0.01, 0.02)               # much smaller data: refit
    assert ax.get_ylim()[1] - ax.get_ylim()[0] < 0.1
    assert widgets.fit_limits(ax, 0.0, 3e-10, symmetric=True)
    assert ax.get_ylim()[0] == -ax.get_ylim()[1]
    ax.set_yscale("log")
    widgets.fit_limits(ax, 1e-17, 3e-9, log=True, pad=0.0)
    assert ax.get_ylim() == pytest.approx((1e-17, 1e-8))
    assert widgets.fit_scale(0.0, 2.0) == 2.5 and widgets.fit_scale(2.5, 1.8) == 2.5
    ax2 = Figure().add_subplot()
    assert widgets.fit_limits(ax2, 0.0, 3e-10, symmetric=True, decade=True)
    assert ax2.get_ylim() == pytest.approx((-1e-9, 1e-9))
    assert not widgets.fit_limits(ax2, 0.0, 2e-10, symmetric=True, decade=True)     # same decade: kept
    assert widgets.fit_limits(ax2, 0.0, 5e-12, symmetric=True, decade=True)


def test_explorers_in_the_book_style_warn_about_nothing():
    import warnings

    import matplotlib

    from mechanics.plotting import book_rc

    with matplotlib.rc_context(book_rc()), warnings.catch_warnings():
        warnings.simplefilter("error")                  # e.g. subplots_adjust under a layout engine
        for name in ("explore_spherical_pendulum", "explore_double_pendulum", "explore_phase_portrait"):
            ex = getattr(widgets, name)(t_max=2.0)
            assert ex.message.value == ""
        for ex in (widgets.explore_driven_pendulum(n_transient=5, n_section=10), widgets.explore_foucault(n_swings=3)):
            assert ex.message.value == ""


def test_a_slider_moved_back_reuses_the_cached_background():
    ex = widgets.explore_action()
    mode = ex.controls["mode"]
    keys = []
    for m in (2, 3, 2, 3):                           # each mode has its own scale of S
        mode.value = m
        keys.append(ex._background_key)
        live, full = _pixels(ex.image.value), _pixels(render_png(ex.figure, ex.dpi))
        assert np.mean(np.abs(live - full)) < 0.5
    assert keys[0] == keys[2] and keys[1] == keys[3] and keys[0] != keys[1]
    assert len(ex._backgrounds) <= ex.MAX_BACKGROUNDS


#: slider moves that change the limits of one 2-D axes only (a new scale), per explorer
RESCALING_MOVES = {
    "explore_action": [("mode", 4), ("mode", 1), ("duration", 7.0)],     # the scale of S; the time axis
    "explore_double_pendulum": [("l1", 2.5), ("l2", 2.5)],               # the box of the paths
    "explore_coordinates": [("t_max", 35.0)],                            # the time axis
    "explore_heavy_top": [("M", 0.6)],                                   # the scale of f(u)
}


@pytest.mark.parametrize("name", sorted(RESCALING_MOVES))
def test_a_new_scale_of_one_axes_redraws_only_that_axes_and_the_picture_is_right(name, monkeypatch):
    ex = getattr(widgets, name)(**ALL_EXPLORERS[name])
    full_draws = []
    draw = ex._draw_background
    monkeypatch.setattr(ex, "_draw_background", lambda renderer: full_draws.append(1) or draw(renderer))
    for key, value in RESCALING_MOVES[name]:
        before = ex._background_key
        ex.controls[key].value = value
        assert ex.message.value == "", (key, ex.message.value)
        assert ex._background_key != before, f"{key} = {value} does not change a scale"
        live, full = _pixels(ex.image.value), _pixels(render_png(ex.figure, ex.dpi))
        assert np.mean(np.abs(live - full)) < 0.5, key
        assert np.mean(np.any(np.abs(live - full) > 40, axis=-1)) < 0.002, key
    assert not full_draws, "a limit change of a 2-D axes redrew the whole figure"


def test_the_legend_is_pasted_back_at_its_place_over_the_curves():
    ex = widgets.explore_double_pendulum(t_max=5.0)
    ax = ex.figure.axes[1]                           # angles: the legend sits over the curves
    legend = ax.get_legend()
    assert any(entry[1] is legend and entry[2] for entry in ex._state["legends"])
    box = legend.get_window_extent(ex.figure.canvas.get_renderer())
    live, full = _pixels(ex.image.value), _pixels(render_png(ex.figure, ex.dpi))
    h = live.shape[0]
    rows = slice(h - int(np.ceil(box.y1)), h - int(np.floor(box.y0)))
    cols = slice(int(np.floor(box.x0)), int(np.ceil(box.x1)))
    assert np.mean(np.abs(live[rows, cols] - full[rows, cols])) < 1.0


def test_foucault_explorer_refuses_a_release_that_is_not_a_small_swing():
    ex = widgets.explore_foucault(n_swings=3)          # 1 m release
    ex.controls["l"].value = 5.0                        # 1 m out on a 5 m string: 11 degrees
    assert "small swings" in ex.message.value and "at least 10 m" in ex.message.value, ex.message.value
    n = ex.n_updates
    ex.controls["l"].value = 10.0                       # 5.7 degrees: drawn
    assert ex.message.value == "" and ex.n_updates == n + 1



# -- platform defaults (desktop kernel / the reader's browser) -----------------------------------
def test_platform_dependent_defaults_are_none_in_the_signature_and_documented():
    """The signature a reader sees is the one that runs: no default is rewritten at import."""
    import inspect

    assert set(widgets.BROWSER_DEFAULTS) == set(widgets.DESKTOP_DEFAULTS)
    for name, browser in widgets.BROWSER_DEFAULTS.items():
        func = getattr(widgets, name)
        desktop = widgets.DESKTOP_DEFAULTS[name]
        assert set(browser) == set(desktop), name
        params = inspect.signature(func).parameters
        for par in browser:
            assert params[par].default is None, (name, par)
            assert browser[par] < desktop[par], (name, par)            # lighter in the browser
            doc = " ".join(func.__doc__.split())
            assert f"``{par}=None``" in doc and f"{desktop[par]:g} " in doc and f"{browser[par]:g} " in doc, name
        # every other default is an ordinary value, not None
        assert all(p.default is not None for p in params.values() if p.name not in browser
                   and p.default is not p.empty and name != "explore_action"), name


def test_platform_default_resolves_none_by_platform(monkeypatch):
    monkeypatch.setattr(widgets, "_IN_BROWSER", False)
    assert widgets._platform_default("explore_double_pendulum", "t_max", None) == 20.0
    assert widgets._platform_default("explore_foucault", "n_swings", None) == 12
    assert widgets._platform_default("explore_double_pendulum", "t_max", 3.5) == 3.5   # a given value wins
    monkeypatch.setattr(widgets, "_IN_BROWSER", True)
    assert widgets._platform_default("explore_double_pendulum", "t_max", None) == 4.0
    assert widgets._platform_default("explore_foucault", "n_swings", None) == 8
    assert widgets._platform_default("explore_double_pendulum", "t_max", 3.5) == 3.5


@pytest.mark.parametrize("browser, span", [(False, 20.0), (True, 4.0)])
def test_explorer_simulates_the_platform_span(monkeypatch, browser, span):
    monkeypatch.setattr(widgets, "_IN_BROWSER", browser)
    explorer = widgets.explore_double_pendulum()
    t = explorer.figure.axes[1].lines[0].get_xdata()
    assert t[0] == 0.0 and t[-1] == span
