"""The Python side of the live book's lean explorer runner (``_ext/static/book_live_runner.py``),
run here under CPython: the explorer's controls as the page draws them, a control change that
re-renders the figure, errors as one-line messages, no IPython and, for a numeric explorer, no
sympy; and ``lean-runner.json`` (``_ext/book_live.py``), what the runner loads at its start.
"""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
STATIC = ROOT / "_ext" / "static"
sys.path.insert(0, str(STATIC))
sys.path.insert(0, str(ROOT / "_ext"))
ORIGINAL_ENV = dict(__import__("os").environ)     # before the runner is imported

import book_live  # noqa: E402
import book_live_runner as runner  # noqa: E402

#: Run in a fresh interpreter: IPython cannot be imported (as in the lean runner), the runner starts
#: a numeric explorer, moves a slider, and reports which heavy modules were imported.
NO_IPYTHON = r"""
import importlib.abc, json, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name.split('.')[0] in ('IPython', 'ipykernel', 'sympy'):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Block())
sys.path.insert(0, sys.argv[1])
import book_live_runner as r
out = r.start('e', sys.argv[2])
first = out.get('png')
c = out['controls'][0] if out['ok'] else None
moved = r.set_value('e', c['name'], c['value'] + c['step']) if c else None
print(json.dumps({'ok': out['ok'], 'error': out.get('error'), 'stub': type(sys.modules.get('IPython')).__name__,
                  'ipython_stub': getattr(sys.modules.get('IPython'), '__doc__', '') or '',
                  'sympy': 'sympy' in sys.modules, 'moved': bool(moved and moved['png'] and moved['png'] != first)}))
"""


def run_isolated(code: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", NO_IPYTHON, str(STATIC), code], capture_output=True, text=True,
                          cwd=ROOT, env={"PYTHONPATH": str(ROOT), "MPLBACKEND": "agg", "PATH": "/usr/bin:/bin"},
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_numeric_explorer_runs_without_ipython_and_imports_no_sympy():
    """explore_free_rigid_body (numeric: Euler's equations, no symbolic derivation) starts in the lean
    runner with IPython unavailable and sympy unimportable, and a slider move gives a new figure."""
    code = book_live.LIVE_PRELUDE + book_live.explorer_code("explore_free_rigid_body()")
    got = run_isolated(code)
    assert got["ok"], got["error"]
    assert "lean runner" in got["ipython_stub"]        # ipywidgets ran on the stand-in, not IPython
    assert got["sympy"] is False
    assert got["moved"] is True


def test_import_mechanics_widgets_imports_no_sympy():
    proc = subprocess.run([sys.executable, "-c", "import sys, mechanics.widgets; print('sympy' in sys.modules)"],
                          capture_output=True, text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "False"


# --------------------------------------------------------------------------- controls and updates
EXPLORER = """
import ipywidgets as widgets
from matplotlib.figure import Figure
from mechanics.widgets import Explorer
fig = Figure(figsize=(3, 2)); ax = fig.subplots(); line, = ax.plot([0, 1], [0, 0])
ax.set_ylim(-4, 4)
def update(slope, n, flip, kind, scale):
    if slope > 2:
        raise ValueError('slope must be at most 2')
    if kind == 'boom':
        raise RuntimeError('it broke')
    line.set_ydata([0, (-1 if flip else 1) * slope * scale])
controls = {'slope': widgets.FloatSlider(value=1.0, min=0.0, max=3.0, step=0.5, description='slope'),
            'n': widgets.IntSlider(value=3, min=1, max=9, description='n'),
            'flip': widgets.Checkbox(value=False, description='flip'),
            'kind': widgets.Dropdown(options=['line', 'boom'], value='line', description='kind'),
            'scale': widgets.FloatLogSlider(value=1.0, base=10, min=-1, max=1, step=0.5, description='scale')}
e = Explorer(fig, controls, update)
e
"""


@pytest.fixture()
def started():
    out = runner.start("t", EXPLORER)
    assert out["ok"], out.get("error")
    yield out
    runner.EXPLORERS.pop("t", None)


def test_controls_describe_every_widget(started):
    c = {x["name"]: x for x in started["controls"]}
    assert c["slope"] == {**c["slope"], "kind": "range", "min": 0.0, "max": 3.0, "step": 0.5, "value": 1.0,
                          "integer": False, "readout": "1.00", "label": "slope"}
    assert c["n"]["kind"] == "range" and c["n"]["integer"] is True and c["n"]["readout"] == "3"
    assert c["flip"]["kind"] == "checkbox" and c["flip"]["value"] is False
    assert c["kind"]["kind"] == "select" and c["kind"]["options"] == ["line", "boom"] and c["kind"]["index"] == 0
    assert c["scale"]["kind"] == "log" and c["scale"]["min"] == -1 and c["scale"]["base"] == 10
    assert started["png"][:8] == b"\x89PNG\r\n\x1a\n" and started["message"] == ""


def test_set_value_rerenders_and_reports(started):
    first = started["png"]
    moved = runner.set_value("t", "slope", 1.5)
    assert moved["ok"] and moved["png"] and moved["png"] != first
    assert {x["name"]: x["value"] for x in moved["controls"] if "value" in x}["slope"] == 1.5
    same = runner.set_value("t", "slope", 1.5)            # no change: no new figure to send
    assert same["ok"] and same["png"] is None
    flipped = runner.set_value("t", "flip", True)
    assert flipped["png"] not in (None, moved["png"])
    log = runner.set_value("t", "scale", 0.5)             # the page sends the exponent of a log slider
    assert runner.EXPLORERS["t"].controls["scale"].value == pytest.approx(10 ** 0.5)
    assert log["png"] is not None


def test_invalid_value_is_the_explorers_message(started):
    out = runner.set_value("t", "slope", 2.5)
    assert out["ok"] and out["png"] is None
    assert "Not possible" in out["message"] and "slope must be at most 2" in out["message"]
    back = runner.set_value("t", "slope", 1.0)
    assert back["message"] == "" and back["png"] is not None


def test_other_errors_are_one_line_messages(started):
    out = runner.set_value("t", "kind", 1)
    assert out["ok"] is False
    assert "The explorer stopped" in out["message"] and "RuntimeError: it broke" in out["message"]
    assert "Traceback" not in out["message"]


def test_start_failures():
    bad = runner.start("x", "1/0")
    assert bad == {"key": "x", "ok": False, "error": "ZeroDivisionError: division by zero", "missing": None}
    missing = runner.start("x", "import no_such_module_here\n")
    assert missing["ok"] is False and missing["missing"] == "no_such_module_here"
    none = runner.start("x", "a = 1\na")
    assert none["ok"] is False and none["error"] == "this cell makes no explorer"
    syntax = runner.start("x", "def (")
    assert syntax["ok"] is False and syntax["error"].startswith("SyntaxError")
    assert "x" not in runner.EXPLORERS


def test_release_forgets_a_pages_explorers_and_closes_their_figures():
    import matplotlib.pyplot as plt
    pyplot_figure = EXPLORER.replace("fig = Figure(figsize=(3, 2))",
                                     "import matplotlib.pyplot as plt; fig = plt.figure(figsize=(3, 2))")
    out = runner.start("page-a:0", pyplot_figure)
    assert out["ok"], out.get("error")
    figure = runner.EXPLORERS["page-a:0"].figure
    assert plt.fignum_exists(figure.number)
    assert runner.release(["page-a:0", "no-such-key"]) == 1
    assert "page-a:0" not in runner.EXPLORERS and not plt.fignum_exists(figure.number)
    assert runner.release(["page-a:0"]) == 0


def test_one_python_keeps_at_most_max_explorers(monkeypatch):
    """Pages that never said goodbye lose their oldest explorers first (one Python serves every page)."""
    monkeypatch.setattr(runner, "MAX_EXPLORERS", 2)
    try:
        for key in ("p:0", "p:1", "q:0"):
            assert runner.start(key, EXPLORER)["ok"]
        assert list(runner.EXPLORERS) == ["p:1", "q:0"]
        assert runner.start("p:1", EXPLORER)["ok"]          # started again: now the newest
        assert list(runner.EXPLORERS) == ["q:0", "p:1"]
    finally:
        runner.release(list(runner.EXPLORERS))


# --------------------------------------------------------------------------- lean-runner.json
def fake_site(tmp_path: pathlib.Path) -> pathlib.Path:
    names = {"numpy": [], "scipy": ["numpy", "openblas"], "openblas": [], "matplotlib": ["numpy", "pillow"],
             "pillow": [], "ipywidgets": ["comm", "ipython", "traitlets", "widgetsnbextension"], "comm": ["traitlets"],
             "traitlets": [], "ipython": ["traitlets"], "widgetsnbextension": [],
             "mechanics": ["numpy", "scipy", "sympy", "matplotlib", "ipywidgets"], "sympy": ["mpmath"], "mpmath": []}
    packages = {}
    for i, (name, depends) in enumerate(names.items()):
        (tmp_path / f"{name}.whl").write_bytes(b"x" * (1000 * (i + 1)))
        packages[name] = {"name": name, "file_name": f"{name}.whl", "depends": depends,
                          "imports": ["PIL"] if name == "pillow" else [name]}
    (tmp_path / "pyodide-lock.json").write_text(json.dumps({"info": {"version": "0.27.7"}, "packages": packages}))
    for core in ("pyodide.js", "pyodide.asm.js", "pyodide.asm.wasm", "python_stdlib.zip"):
        (tmp_path / core).write_bytes(b"y" * 10)
    return tmp_path


def test_lean_runner_config(tmp_path):
    site = fake_site(tmp_path)
    cfg = book_live.lean_runner_config(site)
    assert cfg["packages"] == sorted(["numpy", "scipy", "openblas", "matplotlib", "pillow", "ipywidgets", "comm",
                                      "traitlets", "mechanics"])
    assert "ipython" not in cfg["packages"] and "sympy" not in cfg["packages"]
    lock_bytes = (site / "pyodide-lock.json").stat().st_size
    assert cfg["download_bytes"] == 40 + lock_bytes + sum((site / f"{n}.whl").stat().st_size for n in cfg["packages"])
    assert cfg["optional_bytes"] == {"sympy": (site / "sympy.whl").stat().st_size + (site / "mpmath.whl").stat().st_size,
                                     "mpmath": (site / "mpmath.whl").stat().st_size}
    assert cfg["imports"]["PIL"] == "pillow" and cfg["imports"]["sympy"] == "sympy"
    assert cfg["depends"]["mechanics"] == ["numpy", "scipy", "matplotlib", "ipywidgets"]
    lock = json.loads((site / "pyodide-lock.json").read_text())
    assert lock["packages"]["mechanics"]["depends"][2] == "sympy"      # the site's lockfile is left as it is


def test_lean_runner_config_needs_the_packages(tmp_path):
    site = fake_site(tmp_path)
    lock = json.loads((site / "pyodide-lock.json").read_text())
    del lock["packages"]["mechanics"]
    (site / "pyodide-lock.json").write_text(json.dumps(lock))
    with pytest.raises(book_live.LiveBuildError, match="mechanics"):
        book_live.lean_runner_config(site)


def test_live_pages_link_the_books_icon(tmp_path):
    # JupyterLite's pages link no icon: the browser would ask /favicon.ico (a 404 in the console)
    page = ('<head>\n    <link rel="manifest" href="../manifest.webmanifest" />\n'
            '    <script>boot()</script>\n</head>')
    for app in ("lab", "repl"):
        (tmp_path / app).mkdir()
        (tmp_path / app / "index.html").write_text(page)
    book_live.link_icon(tmp_path)
    book_live.link_icon(tmp_path)                      # twice: still one link
    assert (tmp_path / "favicon.svg").read_bytes() == book_live.ICON.read_bytes()
    assert book_live.ICON.stat().st_size < 2000          # a small drawing, not an embedded image
    for app in ("lab", "repl"):
        html = (tmp_path / app / "index.html").read_text()
        assert html.count('rel="icon"') == 1 and 'href="../favicon.svg"' in html
        assert html.index('rel="icon"') < html.index("<script>")
    (tmp_path / "lab" / "index.html").write_text("<head></head>")
    with pytest.raises(book_live.LiveBuildError, match="manifest"):
        book_live.link_icon(tmp_path)


def test_importing_the_runner_under_cpython_leaves_the_environment_alone():
    """The runner sets matplotlib's backend only in the browser: in a CPython process (this test run) an
    MPLBACKEND it set would reach every kernel started later (nbval's, nbclient's) and hide their figures."""
    import os
    assert os.environ.get("MPLBACKEND") != "agg" or "MPLBACKEND" in ORIGINAL_ENV
