"""The nbval replay (tests/nbval_replay.py): a tiny notebook, a jupyter-cache written in the test.

Each case runs pytest on a temporary project (pytester) with nbval (``--nbval-lax``) and the replay
plugin.  Where a case must show that *no* kernel starts, nbval is told to use a kernel that does not
exist (``--nbval-kernel-name``): a replayed notebook passes all the same, an executed one errors at
kernel start.  One case executes the notebook for real (``NBVAL_REPLAY=0``).
"""

from __future__ import annotations

import copy
import os
import pathlib
import sys
import time

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

pytest.importorskip("nbval")
jupyter_cache = pytest.importorskip("jupyter_cache")
from jupyter_cache.base import CacheBundleIn  # noqa: E402

pytest_plugins = ["pytester"]

TESTS = pathlib.Path(__file__).resolve().parent
NO_KERNEL = ("--nbval-kernel-name", "no-such-kernel-nbval-replay")
SANITIZE = "[addresses]\nregex: 0x[0-9a-fA-F]{6,}\nreplace: 0xADDRESS\n"
N_CELLS = 6          # code cells of the notebook below
PAST = time.time() - 120


def stdout(text):
    return new_output("stream", name="stdout", text=text)


def reference_notebook():
    """The notebook as committed: stored outputs only in the checked cells."""
    cells = [
        new_markdown_cell("# A tiny chapter"),
        new_code_cell("x = 6 * 7"),                                                    # Cell 0
        new_code_cell("# NBVAL_CHECK_OUTPUT\nprint(x)", execution_count=1,             # Cell 1
                      outputs=[stdout("42\n")]),
        new_code_cell("y = x + 1\nprint('unchecked', y)"),                              # Cell 2
        new_code_cell("# NBVAL_CHECK_OUTPUT\nprint(object())", execution_count=2,      # Cell 3
                      outputs=[stdout("<object object at 0xADDRESS>\n")]),
        new_code_cell("# NBVAL_SKIP\n1 / 0"),                                          # Cell 4
        new_code_cell("raise ValueError('planned')",                                   # Cell 5
                      metadata={"tags": ["raises-exception"]}),
    ]
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


def error(ename, evalue):
    return new_output("error", ename=ename, evalue=evalue,
                      traceback=[f"Traceback (most recent call last)", f"{ename}: {evalue}"])


def executed_notebook(nb):
    """What the book build caches: every code cell executed, with all its outputs."""
    run = copy.deepcopy(nb)
    outputs = [
        [],
        [stdout("4"), stdout("2\n")],                    # split stream chunks: coalesced
        [stdout("unchecked 43\n")],
        [stdout("<object object at 0x7f3a1c2b9e40>\n")],  # sanitized to 0xADDRESS
        [error("ZeroDivisionError", "division by zero")],  # skipped cell
        [error("ValueError", "planned")],                # raises-exception cell
    ]
    for n, (cell, outs) in enumerate(zip([c for c in run.cells if c.cell_type == "code"], outputs)):
        cell.execution_count = n + 1
        cell.outputs = outs
    return run


class Project:
    """A temporary book project: book/tiny.ipynb, mechanics/, and the build's cache."""

    def __init__(self, pytester, monkeypatch):
        self.pytester = pytester
        self.root = pytester.path
        for var in ("PYTEST_ADDOPTS", "NBVAL_REPLAY", "NBVAL_REPLAY_CACHE"):
            monkeypatch.delenv(var, raising=False)
        pytester.makeini("[pytest]\naddopts = --nbval-lax --nbval-sanitize-with sanitize.cfg"
                         " -p no:cacheprovider\n")
        (self.root / "sanitize.cfg").write_text(SANITIZE)
        (self.root / "mechanics" / "sub").mkdir(parents=True)
        self.library = [self.root / "mechanics" / "__init__.py",
                        self.root / "mechanics" / "sub" / "deep.py"]
        for f in self.library:
            f.write_text("VALUE = 1\n")
        (self.root / "book").mkdir()
        self.nb_path = self.root / "book" / "tiny.ipynb"
        self.nb = reference_notebook()
        self.write_notebook(self.nb)
        self.age(*self.library, self.nb_path)

    @staticmethod
    def age(*paths, when=PAST):
        for p in paths:
            os.utime(p, (when, when))

    def write_notebook(self, nb, path=None):
        nbformat.write(nb, str(path or self.nb_path))

    def cache(self, executed=None, folder=None, uri=None):
        """Write the build's record of the notebook, as myst-nb does after executing it."""
        folder = folder or self.root / "_build" / ".jupyter_cache"
        cache = jupyter_cache.get_cache(str(folder))
        record = cache.cache_notebook_bundle(
            CacheBundleIn(executed or executed_notebook(self.nb), str(uri or self.nb_path)),
            check_validity=False, overwrite=True)
        return record

    def run(self, *args):
        return self.pytester.runpytest("-p", "nbval_replay", "-p", "no:xdist", *args, "book")


@pytest.fixture
def project(pytester, monkeypatch):
    return Project(pytester, monkeypatch)


def summary(result):
    return "\n".join(line for line in result.outlines if "nbval replay" in line or
                     line.startswith(("  replayed", "  executed")))


def test_replayed_when_cached_outputs_equal_stored_and_no_kernel_starts(project):
    project.cache()
    # derived files under mechanics/ (byte code, numba's cache) do not count as a change
    pyc = project.root / "mechanics" / "__pycache__" / "deep.cpython-311.pyc"
    pyc.parent.mkdir()
    pyc.write_bytes(b"\0")
    result = project.run(*NO_KERNEL)
    # the skipped cell's cached error and the raises-exception cell's error do not fail
    result.assert_outcomes(passed=N_CELLS - 1, skipped=1)
    assert "1 notebook(s) replayed from the book build's jupyter-cache, 0 executed" in summary(result)
    assert "replayed  book/tiny.ipynb: record 1 of" in summary(result)


def test_collection_replaces_nbval_items_without_duplicating_them(project):
    project.cache()
    result = project.run("--collect-only", "-q")
    items = [line for line in result.outlines if "::" in line]
    assert items == [f"book/tiny.ipynb::Cell {n}" for n in range(N_CELLS)]


def cache_with_outputs(project, code_cell: int, outputs: list) -> None:
    """Cache an executed copy of the project's notebook whose code cell ``code_cell`` has ``outputs``."""
    run = executed_notebook(project.nb)
    [c for c in run.cells if c.cell_type == "code"][code_cell].outputs = outputs
    project.cache(run)


def test_checked_cell_whose_cached_output_differs_fails(project):
    cache_with_outputs(project, 1, [stdout("43\n")])
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(passed=N_CELLS - 2, skipped=1, failed=1)
    out = result.stdout.str()
    assert "FAILED book/tiny.ipynb::Cell 1" in out
    assert "Cell outputs differ" in out
    assert "outputs replayed from the book build's jupyter-cache, record 1" in out


def test_unchecked_output_differences_pass_in_lax_mode(project):
    cache_with_outputs(project, 2, [stdout("something else\n")])
    project.run(*NO_KERNEL).assert_outcomes(passed=N_CELLS - 1, skipped=1)


def test_cached_error_output_fails_the_cell(project):
    cache_with_outputs(project, 2, [stdout("unchecked 43\n"), error("NameError", "name 'z' is not defined")])
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(passed=N_CELLS - 2, skipped=1, failed=1)
    out = result.stdout.str()
    assert "FAILED book/tiny.ipynb::Cell 2" in out
    assert "Cell execution caused an exception" in out
    assert "NameError: name 'z' is not defined" in out


def test_raises_exception_cell_without_error_in_record_is_compared_like_nbval(project):
    # nbval does not fail a raises-exception cell that raised nothing (it only compares outputs)
    cache_with_outputs(project, 5, [])
    project.run(*NO_KERNEL).assert_outcomes(passed=N_CELLS - 1, skipped=1)


def test_unrun_reference_cell_with_outputs_fails(project):
    nb = copy.deepcopy(project.nb)
    [c for c in nb.cells if c.cell_type == "code"][2].outputs = [stdout("unchecked 43\n")]
    project.write_notebook(nb)                     # outputs but no execution count
    project.age(project.nb_path)
    project.nb = nb
    project.cache()
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(passed=N_CELLS - 2, skipped=1, failed=1)
    assert "Unrun reference cell has outputs" in result.stdout.str()


def test_notebook_edited_after_caching_is_executed(project):
    project.cache()
    nb = copy.deepcopy(project.nb)
    nb.cells[1].source = "x = 6 * 7  # edited"
    project.write_notebook(nb)
    project.age(project.nb_path)                   # an old mtime: only the hash can tell
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(errors=N_CELLS)  # nbval tried to start the kernel
    assert "No such kernel" in result.stdout.str()
    assert "0 notebook(s) replayed from the book build's jupyter-cache, 1 executed" in summary(result)
    assert "executed  book/tiny.ipynb: no record of this code" in summary(result)


@pytest.mark.parametrize("newer", ["mechanics/sub/deep.py", "mechanics/__init__.py",
                                   "book/tiny.ipynb"])
def test_record_older_than_the_library_or_notebook_is_executed(project, newer):
    project.cache()
    path = project.root / newer
    project.age(path, when=time.time() + 5)
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(errors=N_CELLS)
    assert "No such kernel" in result.stdout.str()
    assert f"executed  book/tiny.ipynb: record 1 (" in summary(result)
    assert f"is older than {newer} (" in summary(result)


def test_record_with_an_unexecuted_cell_is_not_replayed(project):
    run = executed_notebook(project.nb)
    cell = [c for c in run.cells if c.cell_type == "code"][2]
    cell.execution_count, cell.outputs = None, []   # e.g. skipped by the executor
    project.cache(run)
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(errors=N_CELLS)
    assert "record 1 has unexecuted cells [2]" in summary(result)


def test_no_cache_means_execution_and_no_cache_is_created(project):
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(errors=N_CELLS)
    assert "executed  book/tiny.ipynb: no jupyter-cache at" in summary(result)
    assert not (project.root / "_build").exists()


def test_cache_location_override(project, monkeypatch):
    elsewhere = project.root / "elsewhere" / "cache"
    project.cache(folder=elsewhere)
    monkeypatch.setenv("NBVAL_REPLAY_CACHE", str(elsewhere))
    result = project.run(*NO_KERNEL)
    result.assert_outcomes(passed=N_CELLS - 1, skipped=1)
    assert f"nbval replay: from {elsewhere}" in result.stdout.str()


def test_replay_switched_off_executes_for_real(project, monkeypatch):
    cache_with_outputs(project, 1, [stdout("43\n")])  # would fail
    monkeypatch.setenv("NBVAL_REPLAY", "0")
    result = project.run("--nbval-current-env")     # a real kernel runs the notebook
    result.assert_outcomes(passed=N_CELLS - 1, skipped=1)
    assert "nbval replay: off (NBVAL_REPLAY=0)" in result.stdout.str()
    assert "executed  book/tiny.ipynb: replay switched off (NBVAL_REPLAY=0)" in summary(result)


def test_xdist_workers_counts_reach_the_controller(project, monkeypatch):
    pytest.importorskip("xdist")
    project.cache()
    edited = copy.deepcopy(project.nb)
    edited.cells[1].source = "x = 42"
    project.write_notebook(edited, project.root / "book" / "edited.ipynb")
    project.age(project.root / "book" / "edited.ipynb")
    env_path = os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])
    monkeypatch.setenv("PYTHONPATH", env_path)
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")   # three interpreters: only what is needed
    result = project.pytester.runpytest_subprocess(
        "-p", "nbval.plugin", "-p", "xdist.plugin", "-p", "nbval_replay",
        "-n", "2", "--dist", "loadfile", *NO_KERNEL, "book")
    result.assert_outcomes(passed=N_CELLS - 1, skipped=1, errors=N_CELLS)
    text = summary(result)
    assert "1 notebook(s) replayed from the book build's jupyter-cache, 1 executed" in text
    assert "replayed  book/tiny.ipynb" in text and "executed  book/edited.ipynb" in text


def test_find_replay_rejects_a_stale_record_directly(project):
    import nbval_replay

    project.cache()
    nb = nbformat.read(str(project.nb_path), as_version=4)
    replay, why = nbval_replay.find_replay(nb, project.nb_path, project.root)
    assert replay is not None and len(replay.cells) == N_CELLS, why
    assert replay.cells[1].outputs[0].text == "4"
    project.age(project.library[1], when=replay.created.timestamp() + 1)
    replay, why = nbval_replay.find_replay(nb, project.nb_path, project.root)
    assert replay is None and "older than mechanics/sub/deep.py" in why
