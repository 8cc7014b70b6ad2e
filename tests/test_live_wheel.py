"""The ``mechanics`` wheel of the live book, installed on its own and run as in Pyodide.

The live book ships a wheel of ``mechanics`` built from the repository (``_ext/book_live.py``).
Pyodide has no numba, cannot start threads or subprocesses and has no compiler. Here the wheel
is built, installed into a temporary folder (nothing else of the repository on the path), and a
fresh interpreter imports it with a ``sitecustomize`` that makes ``import numba`` fail and makes
starting a thread or a subprocess an error. The explorers' lighter browser defaults and the
plain-Python right-hand sides (what ``sys.platform == "emscripten"`` switches on) are used; an
explorer is built and its slider callback runs; the plain-Python right-hand side agrees with the
numpy reference.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import textwrap
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))

import book_live  # noqa: E402

SITECUSTOMIZE = '''
import importlib.abc, subprocess, sys, threading

class _NoNumba(importlib.abc.MetaPathFinder):
    """As in Pyodide: numba (and llvmlite) cannot be imported."""
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("numba", "llvmlite"):
            raise ImportError(f"No module named {name!r} (simulated Pyodide)")
        return None

sys.meta_path.insert(0, _NoNumba())

def _no_thread(self, *a, **k):
    raise RuntimeError("threads cannot be started (simulated Pyodide)")

def _no_subprocess(self, *a, **k):
    raise RuntimeError("subprocesses cannot be started (simulated Pyodide)")

def simulate_pyodide():
    """From now on starting a thread or a subprocess fails (called after the third-party imports:
    on this machine matplotlib may ask fontconfig, Pyodide's matplotlib does not)."""
    threading.Thread.start = _no_thread
    subprocess.Popen.__init__ = _no_subprocess
'''

CHECK = '''
import inspect, json, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.figure, scipy.integrate, sympy, ipywidgets, PIL.Image   # third-party, as Pyodide ships them
import sitecustomize
sitecustomize.simulate_pyodide()
try:
    import numba  # noqa: F401
    raise SystemExit("numba imported")
except ImportError:
    pass
import mechanics
from mechanics import _compiled, widgets
from mechanics import DoublePendulum
assert not _compiled.NUMBA_AVAILABLE and not _compiled.numba_enabled()
assert _compiled.PLAIN_PYTHON_RHS
widgets._IN_BROWSER = True        # what sys.platform == "emscripten" sets at import in Pyodide
signature_default = inspect.signature(widgets.explore_double_pendulum).parameters["t_max"].default
explorer = widgets.explore_double_pendulum()
t_max = float(explorer.figure.axes[1].lines[0].get_xdata()[-1])   # the span the explorer simulated
first = explorer.image.value
explorer.controls["theta1"].value = 1.0                           # the slider callback
rhs = DoublePendulum().rhs
y = np.array([2.3, 1.5, 0.1, -0.2])
plain, reference = rhs(0.0, y), rhs.reference(0.0, y)
top = widgets.explore_heavy_top()
top.controls["theta0"].value = 0.9
body = widgets.explore_free_rigid_body()
body.controls["omega2"].value = 1.5
print(json.dumps({"file": mechanics.__file__, "t_max": t_max, "signature_default": signature_default, "n_updates": explorer.n_updates,
                  "message": explorer.message.value, "changed": explorer.image.value != first,
                  "png": explorer.image.value[:8].hex(), "rhs_diff": float(np.max(np.abs(plain - reference))),
                  "top": [top.n_updates, top.message.value], "body": [body.n_updates, body.message.value],
                  "numba_loaded": "numba" in sys.modules}))
'''


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> pathlib.Path:
    tmp = tmp_path_factory.mktemp("live-wheel")
    wheel = book_live.build_mechanics_wheel(tmp / "dist")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
    assert "mechanics/__init__.py" in names and "mechanics/widgets.py" in names, names[:20]
    site = tmp / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "--target", str(site),
                    "--disable-pip-version-check", "-q", str(wheel)], check=True, timeout=300)
    shim = tmp / "shim"
    shim.mkdir()
    (shim / "sitecustomize.py").write_text(textwrap.dedent(SITECUSTOMIZE))
    return tmp


def test_wheel_runs_without_numba_threads_or_subprocesses(installed):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MECHANICS_DISABLE_NUMBA")}
    env.update(PYTHONPATH=os.pathsep.join([str(installed / "shim"), str(installed / "site")]),
               MECHANICS_PLAIN_RHS="1", MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", CHECK], cwd=installed, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert pathlib.Path(result["file"]).is_relative_to(installed / "site"), result["file"]  # the wheel, not the repo
    assert not result["numba_loaded"]
    assert result["t_max"] == 4.0                      # the lighter browser default, used by the explorer
    assert result["signature_default"] is None         # the signature says "the platform's default"
    assert result["n_updates"] == 2 and result["message"] == "" and result["changed"]
    assert result["png"] == "89504e470d0a1a0a"         # a PNG
    assert result["rhs_diff"] < 1e-12, result["rhs_diff"]
    assert result["top"] == [2, ""] and result["body"] == [2, ""], (result["top"], result["body"])


def test_site_lockfile_lists_the_wheel_with_its_dependencies(tmp_path):
    """The Pyodide lockfile entry that makes ``import mechanics`` load numpy, scipy, sympy, ... ."""
    wheel = book_live.build_mechanics_wheel(tmp_path)
    entry = book_live._extra_entry("mechanics", wheel, ["mechanics"], ["numpy", "scipy"])
    assert entry["sha256"] == book_live.sha256_file(wheel) and entry["file_name"] == wheel.name
    assert json.loads(json.dumps(entry))["imports"] == ["mechanics"]


def test_hash_mismatch_is_refused(tmp_path):
    bad = tmp_path / "numpy-2.0.2-cp312-cp312-pyodide_2024_0_wasm32.whl"
    bad.write_bytes(b"not the numpy wheel")
    with pytest.raises(book_live.LiveBuildError, match="refusing"):
        book_live.check_sha256(bad, "0" * 64, "Pyodide 0.27.7 numpy (official pyodide-lock.json)")


def test_explorer_cells_are_found_by_their_call():
    assert book_live.explorer_code("explore_double_pendulum()") == \
        "from mechanics.widgets import explore_double_pendulum\nexplore_double_pendulum()"
    code = book_live.explorer_code("e = explore_action(q_a=1.0)\nassert e.n_updates == 1\ne")
    assert code.startswith("from mechanics.widgets import explore_action\n")
    assert book_live.explorer_code("def explore_x(a):\n    return a") is None
    own = "from mechanics.widgets import explore_heavy_top\n\nexplore_heavy_top()"
    assert book_live.explorer_code(own) == own          # the cell's own import is enough
    other = "from mechanics import simulate\nexplore_noether()"
    assert book_live.explorer_code(other).startswith("from mechanics.widgets import explore_noether\n")
    assert book_live.explorer_code("print('explore')") is None


REFS = book_live.BookRefs(
    figures={"fig-box": "Fig. 8.2", "fig-map": "Fig. 1.1"},
    equations={"eq-here": ("book/02_5_inertia_tensor", "(8.1)"), "eq-gc-steps": ("book/02_2_lagrange_equations", "(2.2)")},
    labels={"ex-dbl-modes": ("book/03_2_double_pendulum", "Exercise 14.1"),
            "thm-triangle": ("book/02_5_inertia_tensor", "Theorem 8.1"),
            "corr-here": ("book/02_5_inertia_tensor", "Correction to the report")},
    titles={"book/02_2_lagrange_equations": "Lagrange's equations", "book/02_5_inertia_tensor": "The inertia tensor",
            "book/notation": "Notation and conventions"},
    notebooks=frozenset({"book/02_2_lagrange_equations", "book/02_5_inertia_tensor", "book/03_2_double_pendulum"}))


def test_figure_references_get_the_book_numbers_in_the_live_copies():
    text = ("the box ({numref}`fig-Box`), {numref}`Figure {number} <fig-map>`, "
            "{numref}`fig-unknown` stays")
    assert book_live.resolve_refs(text, REFS, "book/02_5_inertia_tensor") == (
        "the box (Fig. 8.2), Figure 1.1, {numref}`fig-unknown` stays")
    nb = {"cells": [{"cell_type": "markdown", "source": ["see {numref}`fig-box`\n", "here"]},
                    {"cell_type": "code", "source": "x = '{numref}`fig-box`'"}], "metadata": {}}
    out = book_live.live_notebook(nb, REFS, "book/02_5_inertia_tensor")
    assert out["cells"][0]["source"] == "see Fig. 8.2\nhere"
    assert out["cells"][1]["source"] == "x = '{numref}`fig-box`'"        # code is not touched
    assert out["metadata"]["kernelspec"]["name"] == "python"              # the Pyodide kernel


def test_equations_of_other_chapters_and_doc_links_are_written_out():
    here = "book/02_5_inertia_tensor"
    # another chapter's equation gets the book's number; this chapter's is left to jupyterlab-myst
    assert book_live.resolve_refs("eq. {eq}`eq-gc-steps` and {eq}`eq-here`", REFS, here) == \
        "eq. (2.2) and {eq}`eq-here`"
    # a chapter opens in the live JupyterLab; another page of the book is named by its title
    assert book_live.resolve_refs("{doc}`02_2_lagrange_equations`", REFS, here) == \
        "[Lagrange's equations](02_2_lagrange_equations.ipynb)"
    assert book_live.resolve_refs("{doc}`the derivation <02_2_lagrange_equations>`", REFS, here) == \
        "[the derivation](02_2_lagrange_equations.ipynb)"
    assert book_live.resolve_refs("{doc}`/book/notation`", REFS, here) == "Notation and conventions"
    assert book_live.resolve_refs("{doc}`nowhere`", REFS, here) == "{doc}`nowhere`"
    # an exercise or a box of another chapter: its number or the given text, linked to that chapter
    assert book_live.resolve_refs("{ref}`ex-dbl-modes`", REFS, here) == "[Exercise 14.1](03_2_double_pendulum.ipynb)"
    assert book_live.resolve_refs("{ref}`the hand calculation <ex-dbl-modes>`", REFS, here) == \
        "[the hand calculation](03_2_double_pendulum.ipynb)"
    assert book_live.resolve_refs("{ref}`corr-here`", REFS, here) == "{ref}`corr-here`"   # same chapter: myst
    assert book_live.resolve_refs("({prf:ref}`thm-triangle`)", REFS, "book/03_2_double_pendulum") == \
        "([Theorem 8.1](02_5_inertia_tensor.ipynb))"



def test_an_explorer_defined_in_its_cell_is_not_imported():
    own = "import numpy as np\n\ndef explore_bowl(a=0.2):\n    return a\n\n\nexplorer = explore_bowl()\nexplorer"
    assert book_live.explorer_code(own) == own.strip()      # runs as it is: the definition is in the cell
    both = "def explore_bowl():\n    return 1\n\nexplore_bowl()\nexplore_noether()"
    assert book_live.explorer_code(both).startswith("from mechanics.widgets import explore_noether\n")


def test_forward_references_inside_a_chapter_are_written_out():
    """jupyterlab-myst renders cells in order and misses a target defined further down: a reference to a
    box of the closing section "The report revisited" is written out; one to a box above stays a link."""
    here = "book/02_5_inertia_tensor"
    box = "```{admonition} Correction to the report\n:class: warning\n:name: corr-here\nThe fix.\n```"
    nb = {"cells": [{"cell_type": "markdown", "source": "the tensor (see {ref}`corr-here`)"},
                    {"cell_type": "markdown", "source": box},
                    {"cell_type": "markdown", "source": "as {ref}`the box <corr-here>` says"}], "metadata": {}}
    out = book_live.live_notebook(nb, REFS, here)
    assert out["cells"][0]["source"] == "the tensor (see Correction to the report)"
    assert out["cells"][1]["source"] == box
    assert out["cells"][2]["source"] == "as {ref}`the box <corr-here>` says"    # defined above: myst resolves it
    assert book_live.resolve_refs("{ref}`the box <corr-here>`", REFS, here, frozenset({"corr-here"})) == "the box"


def test_the_wheels_are_shared_out_among_the_repack_processes_by_size():
    sizes = {"a": 50, "b": 40, "c": 30, "d": 20, "e": 10, "matplotlib": 5}
    jobs = [{"src": name, **({"extra": {"f": "x"}} if name == "matplotlib" else {})} for name in sizes]
    groups = book_live.share_out(jobs, 2, size=lambda job: sizes[job["src"]])
    assert sorted(j["src"] for g in groups for j in g) == sorted(sizes)      # each wheel once
    assert groups[0][0]["src"] == "matplotlib"          # the font list's job opens a group
    loads = sorted(sum(sizes[j["src"]] for j in g) for g in groups)
    assert loads == [75, 80]                            # 5+40+30 and 50+20+10, largest first
    assert book_live.share_out(jobs[:1], 4, size=lambda job: 1) == [jobs[:1]]   # no empty groups
    assert book_live.repack_processes(39, {"BOOK_BUILD_JOBS": "2"}) == 2
    assert book_live.repack_processes(1, {"BOOK_BUILD_JOBS": "2"}) == 1
    assert book_live.repack_processes(39, {"BOOK_BUILD_JOBS": "1"}) == 1


def test_a_failed_pyodide_assembly_is_a_clear_build_error(tmp_path):
    blocker = tmp_path / "cache"
    blocker.write_text("a file where the cache folder should be")
    assembly = book_live.PyodideAssembly(blocker)
    with pytest.raises(book_live.LiveBuildError, match="assembling Pyodide failed: .*Error"):
        assembly.result(tmp_path / "site" / "pyodide")
    assert not (tmp_path / "site" / "pyodide").exists() and not assembly.tmp.exists()
    stopped = book_live.PyodideAssembly(blocker)
    stopped.cancel()                                     # a failed build stops it and leaves nothing
    assert stopped.proc.returncode is not None and not stopped.tmp.exists()
