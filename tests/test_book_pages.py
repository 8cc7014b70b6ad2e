"""The page a reader sees: checks and plotting code folded, the same chapter anatomy everywhere.

Folding (cell tags ``hide-input`` / ``remove-input``) changes what the HTML page shows, never what
runs: nbval still executes every cell and compares the checked outputs. These tests keep the
visible part of each chapter to the cells that teach.
"""

import pathlib
import re

import nbformat
import pytest

from test_book_structure import toc_notebooks

ROOT = pathlib.Path(__file__).resolve().parents[1]
FOLDED = {"hide-input", "remove-input", "remove-cell", "hide-cell"}
# Visible code lines of the 15 chapters before the pages were reworked (the textbook issue asks
# for at most 40% of that across the book).
VISIBLE_LINES_BEFORE = 2753
CHECK_OR_PLOT = re.compile(r"^\s*assert\b|\bplt\.|\bax\w*\.(plot|set|scatter|fill|imshow|text|legend)\b"
                           r"|\bfig\w*\.(add_|savefig|suptitle|colorbar|subplots)|FuncAnimation", re.M)

CHAPTERS = sorted(toc_notebooks())
# the chapters with exercises (all but the introduction)
TAUGHT = [c for c in CHAPTERS if not c.endswith("01_introduction")]


def visible_code_cells(name):
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    return [c for c in nb.cells if c.cell_type == "code" and not FOLDED & set(c.metadata.get("tags", []))]


def markdown(name):
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    return "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")


# A cell that defines an explorer with the public Explorer class teaches how to build one (the how-to chapter
# shows it on purpose): its figure code may be visible, its checks may not.
TEACHES_AN_EXPLORER = re.compile(r"^def explore_\w+\(.*\bExplorer\(", re.M | re.S)


@pytest.mark.parametrize("name", CHAPTERS)
def test_no_visible_check_or_plotting_code(name):
    shown = [c.source for c in visible_code_cells(name)
             if (re.search(r"^\s*assert\b", c.source, re.M) if TEACHES_AN_EXPLORER.search(c.source)
                 else CHECK_OR_PLOT.search(c.source))]
    assert not shown, f"{name}: visible cell with an assert or plotting code (tag it hide-input):\n{shown[0][:300]}"


def test_visible_code_is_at_most_40_percent_of_before():
    lines = sum(len([ln for ln in c.source.splitlines() if ln.strip()])
                for name in CHAPTERS for c in visible_code_cells(name))
    assert lines <= 0.4 * VISIBLE_LINES_BEFORE, f"{lines} visible code lines, budget {0.4 * VISIBLE_LINES_BEFORE:.0f}"


@pytest.mark.parametrize("name", CHAPTERS)
def test_learning_objectives_box(name):
    md = markdown(name)
    assert re.search(r"\{admonition\} Learning objectives\s*\n:class: tip", md), \
        f"{name}: no 'Learning objectives' admonition with :class: tip"


@pytest.mark.parametrize("name", TAUGHT)
def test_graded_exercises_with_solutions(name):
    md = markdown(name)
    titles = re.findall(r"`{3,4}\{exercise\}([^\n]*)", md)
    labels = re.findall(r"`{3,4}\{exercise\}[^\n]*\n:label: (\S+)", md)
    solved = set(re.findall(r"`{3,4}\{solution\} (\S+)", md))
    assert len(titles) >= 4, f"{name}: {len(titles)} exercises, at least 4 wanted"
    ungraded = [t for t in titles if "★" not in t]
    assert not ungraded, f"{name}: exercises without a star grade: {ungraded}"
    assert set(labels) <= solved, f"{name}: exercises without a solution: {sorted(set(labels) - solved)}"


@pytest.mark.parametrize("name", CHAPTERS)
def test_no_printed_booleans_in_checked_outputs(name):
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    for cell in nb.cells:
        if cell.cell_type != "code" or "# NBVAL_CHECK_OUTPUT" not in cell.source:
            continue
        text = "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")
        assert not re.search(r":\s*(True|False)\s*$", text, re.M), f"{name}: a checked output prints a boolean:\n{text}"


def test_no_words_for_buttons_that_are_not_built():
    """No Binder or Colab wording: the book's live mode is the in-browser one."""
    for name in CHAPTERS:
        md = markdown(name)
        assert not re.search(r"\bBinder\b|\bColab\b", md), f"{name} mentions Binder/Colab"
