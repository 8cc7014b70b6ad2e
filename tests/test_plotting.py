"""Shared figure helpers: frame selection and the offline animation player."""

import re

import matplotlib.pyplot as plt
import numpy as np
import pytest

from mechanics.plotting import frame_indices, jshtml_animation


def test_frame_indices_spread_and_include_ends():
    idx = frame_indices(1001, 100)
    assert idx[0] == 0 and idx[-1] == 1000
    assert len(idx) == 100 and np.all(np.diff(idx) > 0)
    assert list(frame_indices(5, 50)) == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("bad", [(0, 10), (10, 0)])
def test_frame_indices_rejects_empty(bad):
    with pytest.raises(ValueError):
        frame_indices(*bad)


def test_animation_player_needs_no_network():
    fig, ax = plt.subplots(figsize=(2, 2), dpi=40)
    (line,) = ax.plot([0, 1], [0, 0])
    html = jshtml_animation(fig, lambda i: (line.set_ydata([0, i]),), 4).data
    assert not re.search(r"(src|href)=[\"']https?://", html), "the player must not load anything from the web"
    assert 'class="fa' not in html
    titles = re.findall(r'<button title="([^"]+)"', html)
    assert len(titles) == 9 and {"Play", "Pause", "Play backwards"} <= set(titles)
    assert html.count("data:image/png;base64") == 4  # one embedded frame per step


def test_box_faces_are_outward_and_cover_the_box():
    from mechanics.plotting import box_faces

    hw = np.array([0.12, 0.085, 0.015])
    faces, normals = box_faces(hw)
    assert faces.shape == (6, 4, 3) and normals.shape == (6, 3)
    for face, n in zip(faces, normals):
        assert np.allclose(face @ n, hw @ np.abs(n))            # the face lies on its plane
        centre = face.mean(axis=0)
        assert centre @ n > 0                                    # the normal points outwards
    corners = np.unique(faces.reshape(-1, 3).round(12), axis=0)
    assert len(corners) == 8 and np.allclose(np.abs(corners), hw)
    with pytest.raises(ValueError, match="half_widths"):
        box_faces([0.1, -0.1, 0.1])


def test_orthographic_view_is_an_orthonormal_camera():
    from mechanics.plotting import orthographic_view

    view, screen = orthographic_view(np.radians(20), np.radians(35))
    basis = np.column_stack([screen, view])
    assert np.allclose(basis.T @ basis, np.eye(3))
    assert np.isclose(np.linalg.det(basis), 1.0)                 # right, up, towards the viewer
    assert np.isclose(screen[2, 0], 0.0) and screen[2, 1] > 0     # screen x is horizontal, y up
    with pytest.raises(ValueError, match="elev"):
        orthographic_view(np.pi / 2, 0.0)


def test_book_style_sets_one_style_and_rejects_bad_density():
    import matplotlib

    from mechanics.plotting import BOOK_COLORS, book_rc, use_book_style

    with matplotlib.rc_context():
        use_book_style()
        assert matplotlib.rcParams["axes.prop_cycle"].by_key()["color"] == list(BOOK_COLORS)
        assert matplotlib.rcParams["figure.constrained_layout.use"]
        assert not matplotlib.rcParams["axes.spines.top"] and matplotlib.rcParams["axes.grid"]
        assert matplotlib.rcParams["font.size"] == book_rc()["font.size"]
        fig, ax = plt.subplots()
        fig.tight_layout()           # a chapter's explicit tight_layout still works, without a warning
        plt.close(fig)
    with pytest.raises(ValueError, match="density"):
        use_book_style(density=3)


def test_book_style_gives_2x_png_with_display_size_in_a_kernel():
    """In a real kernel, the figure PNG has twice the pixels of the size it asks to be shown at."""
    import base64
    import io
    import nbformat
    from nbclient import NotebookClient
    from PIL import Image

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(
        "from mechanics.plotting import use_book_style\nuse_book_style()\n"
        "import matplotlib.pyplot as plt\nfig, ax = plt.subplots(figsize=(3, 2))\nax.plot([0, 1], [0, 1]);")]
    NotebookClient(nb, timeout=60, kernel_name="python3").execute()
    outputs = [o for o in nb.cells[0].outputs if "image/png" in o.get("data", {})]
    assert len(outputs) == 1
    png = Image.open(io.BytesIO(base64.b64decode(outputs[0]["data"]["image/png"])))
    meta = outputs[0]["metadata"]["image/png"]
    assert png.size[0] == pytest.approx(2 * meta["width"], abs=1)
    assert png.size[1] == pytest.approx(2 * meta["height"], abs=1)
    assert 250 <= meta["width"] <= 320      # 3 in at 100 dpi, trimmed to the drawn area


def test_book_html_sizes_dense_figures_by_width_only():
    import sys

    from docutils import nodes

    from browser_helpers import ROOT

    sys.path.insert(0, str(ROOT / "_ext"))
    import book_html

    doc = nodes.document(None, None)
    dense = nodes.image(uri="a.png", width="411", height="311")
    scaled = nodes.image(uri="b.png", width="50", height="20", scale=50)
    doc += [dense, scaled]
    book_html.keep_aspect_ratio(None, doc, "x")
    assert dense.get("width") == "411" and "height" not in dense
    assert scaled.get("height") == "20"


def _player(n_frames=3, **kw):
    fig, ax = plt.subplots(figsize=(2, 1.5), dpi=40)
    (line,) = ax.plot([0, 1], [0, 0])
    return jshtml_animation(fig, lambda i: (line.set_ydata([0, i]),), n_frames, **kw).data


def test_every_player_button_has_an_inline_svg_icon_and_no_font_or_cdn():
    html = _player()
    buttons = re.findall(r'<button title="([^"]+)"[^>]*>(.*?)</button>', html, re.DOTALL)
    assert len(buttons) == 9
    for title, body in buttons:
        assert re.fullmatch(r'\s*<svg class="anim-icon" viewBox="0 0 16 16"[^>]*>(<(rect|polygon)[^>]*/>)+</svg>\s*',
                            body), f"{title}: {body!r}"
        assert 'fill="currentColor"' in body and 'aria-hidden="true"' in body
    icons = dict(buttons)
    assert icons["Play"] != icons["Play backwards"] and icons["First frame"] != icons["Last frame"]
    assert "font-awesome" not in html.lower() and 'class="fa' not in html
    assert not re.search(r"(src|href)=[\"'](https?:)?//", html)
    assert "\u23f8" not in html and "\u23ee" not in html          # no glyphs that need a font


def test_animation_frames_are_dense_and_shown_at_the_figure_size():
    import base64
    import io

    from PIL import Image

    html = _player(density=2)
    frames = re.findall(r'data:image/png;base64,([^"]+)"', html)
    w, h = Image.open(io.BytesIO(base64.b64decode(frames[0]))).size
    assert (w, h) == (160, 120)                                    # 2 x (2 in x 40 dpi, 1.5 in x 40 dpi)
    assert re.search(r'<img id="_anim_img\w+" style="width: 80px;', html)
    assert re.search(r"\.anim-slider \{\s*width: 200px", html)                # the slider spans the picture
    html = _player(n_frames=2)                                     # automatic: small, so 2x
    w, _ = Image.open(io.BytesIO(base64.b64decode(re.findall(r'base64,([^"]+)"', html)[0]))).size
    assert w == 160
    html = _player(n_frames=2, budget_mb=1e-4)                     # over the budget: 1x
    w, _ = Image.open(io.BytesIO(base64.b64decode(re.findall(r'base64,([^"]+)"', html)[0]))).size
    assert w == 80
    with pytest.raises(ValueError, match="density"):
        _player(density=8)


def test_wrapped_curve_breaks_the_line_where_the_angle_wraps():
    from mechanics.plotting import wrapped_curve

    angle = np.linspace(0.0, 2.9 * np.pi, 291)        # passes +pi once
    w = wrapped_curve(angle)
    finite = w[np.isfinite(w)]
    assert np.all((finite >= -np.pi) & (finite < np.pi))
    assert np.count_nonzero(np.isnan(w)) == 1           # one break, at the jump
    assert np.allclose(np.cos(finite), np.cos(angle[np.isfinite(w)]))
    assert np.all(np.abs(np.diff(finite[:100])) < 0.1)   # a smooth curve before the wrap
    assert float(wrapped_curve(np.pi)) == -np.pi and angle[-1] == 2.9 * np.pi   # scalars too; input unchanged
