"""Explorers of the chapters on constraints and small oscillations: a blitted move shows the same
picture as a full redraw, no slider position gives a traceback, bad parameters give a message."""

import io

import numpy as np
import pytest
from PIL import Image

from mechanics import widgets
from mechanics.widgets import render_png

#: explorer -> keyword arguments of the test (short runs)
EXPLORERS = {
    "explore_bead_on_hoop": dict(t_max=5.0),
    "explore_double_pendulum_modes": dict(t_max=5.0),
}

#: a slider position that the physics rejects, the word the message must contain
INVALID = {
    "explore_bead_on_hoop": ("R", 0.0, "R"),
    "explore_double_pendulum_modes": ("mass_ratio", 0.0, "mass ratio"),
}


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _nudge(w, k=3):
    if isinstance(w.value, int):
        k, step = 1, 1
    else:
        step = w.step or 0.01
    up = w.value + k * step
    return up if up <= w.max else w.value - k * step


def test_explorers_are_exported():
    assert set(EXPLORERS) <= set(widgets.__all__)


@pytest.mark.parametrize("name", sorted(EXPLORERS))
def test_blitted_moves_equal_full_redraws(name):
    ex = getattr(widgets, name)(**EXPLORERS[name])
    assert ex.blit and ex.message.value == ""
    fig = ex.figure
    artists = [id(a) for ax in fig.axes for a in ax.get_children()]
    for key, w in ex.controls.items():
        n, before = ex.n_updates, ex.image.value
        w.value = _nudge(w)
        assert ex.message.value == "" and ex.n_updates == n + 1, (key, ex.message.value)
        assert ex.image.value != before, key
        live, full = _pixels(ex.image.value), _pixels(render_png(fig, ex.dpi))
        assert live.shape == full.shape
        assert np.mean(np.abs(live - full)) < 0.5, key
        assert np.mean(np.any(np.abs(live - full) > 40, axis=-1)) < 0.002, key
    assert [id(a) for ax in fig.axes for a in ax.get_children()] == artists     # changed in place


@pytest.mark.parametrize("name", sorted(EXPLORERS))
def test_no_slider_position_gives_a_traceback(name):
    ex = getattr(widgets, name)(**EXPLORERS[name])
    for key, w in ex.controls.items():
        start = w.value
        for value in (w.min, w.max):
            w.value = value
            if not (name in INVALID and INVALID[name][0] == key and value == INVALID[name][1]):
                assert ex.message.value == "", (key, value, ex.message.value)
        w.value = start
        assert ex.message.value == "", (key, ex.message.value)
    key, value, word = INVALID[name]
    before, n = ex.image.value, ex.n_updates
    ex.controls[key].value = value
    assert word in ex.message.value and "Not possible" in ex.message.value
    assert ex.image.value == before and ex.n_updates == n


def test_bead_on_hoop_explorer_shows_the_bifurcation():
    ex = widgets.explore_bead_on_hoop(t_max=5.0)
    axu = ex.figure.axes[0]
    stable = [ln for ln in axu.lines if ln.get_label() == "stable"][0]
    ex.controls["omega"].value = 2.0                       # below sqrt(g/R) = 3.13 rad/s: the bottom
    assert np.allclose(stable.get_xdata(), [0.0])
    ex.controls["omega"].value = 5.0                       # above: the off-axis pair
    th = np.arccos(9.81 / 25.0)
    assert np.allclose(sorted(stable.get_xdata()), [-th, th])


def test_modes_explorer_small_amplitude_is_linear_large_is_not():
    ex = widgets.explore_double_pendulum_modes(t_max=5.0)
    ex.controls["amplitude"].value = 0.01
    small = float(ex.figure.axes[1].get_title().split(":")[1].split()[0])
    ex.controls["amplitude"].value = 1.2
    large = float(ex.figure.axes[1].get_title().split(":")[1].split()[0])
    assert small < 1e-5 and large > 0.1
    full, lin = ex.figure.axes[0].lines[:2]
    assert abs(full.get_ydata()[0] - lin.get_ydata()[0]) < 1e-12      # same start
