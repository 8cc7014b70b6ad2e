"""Every exercise solution's code runs in CI, and its numbers are compared.

The chapters end with sphinx-exercise exercises whose ``{solution}`` dropdowns may hand the reader
```` ```python ```` blocks. The same code runs, verbatim, in a code cell of the same notebook placed after
the exercises (folded with ``hide-input``), and that cell or the next one is compared by nbval
(``# NBVAL_CHECK_OUTPUT``) and asserts the numbers the solution states. So a solution whose code is
edited without its check, or a new solution without one, fails here; and a change of a library
function that moves a solution's number fails the notebook regression.

The tests also keep two conventions of the exercise lists: a solution that hands over code states its
result in words (with a number), and each chapter's list opens with a "Predict first" question.
"""

import pathlib
import re

import nbformat
import pytest

from test_book_structure import toc_notebooks

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHECK = "# NBVAL_CHECK_OUTPUT"
FOLDED = {"hide-input", "remove-input", "hide-cell", "remove-cell"}
SOLUTION = re.compile(r"^(`{3,})\{solution\}\s*(\S+)[^\n]*\n(.*?)^\1[ \t]*$", re.M | re.S)
EXERCISE = re.compile(r"^(`{3,})\{exercise\}([^\n]*)\n:label:\s*(\S+)", re.M)
PYTHON = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.M | re.S)
CHAPTERS = sorted(toc_notebooks())
# the chapters whose exercise list must open with a "Predict first" question
PREDICT_FIRST = [c for c in CHAPTERS if re.search(r"/(0[23]_\d|A2_)", c)]


def normalise(code: str) -> str:
    """Trailing whitespace of every line and blank lines at both ends do not count."""
    return "\n".join(line.rstrip() for line in code.strip("\n").splitlines()).strip("\n")


def solutions(name):
    """(cell index, label, prose without code, [python blocks]) of every solution of a notebook."""
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    found = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown":
            continue
        for m in SOLUTION.finditer(cell.source):
            body = m.group(3)
            found.append((i, m.group(2), PYTHON.sub("", body), PYTHON.findall(body)))
    return nb, found


def test_the_parser_finds_the_solutions():
    """Guard against a silently broken pattern: the book has dozens of solution code blocks."""
    blocks = sum(len(b) for name in CHAPTERS for *_, b in solutions(name)[1])
    assert blocks >= 50, f"only {blocks} solution code blocks found: is the pattern still right?"


@pytest.mark.parametrize("name", CHAPTERS)
def test_every_solution_block_runs_in_a_checked_cell(name):
    nb, found = solutions(name)
    problems = []
    for i, label, _, blocks in found:
        for block in blocks:
            code = normalise(block)
            hosts = [j for j, c in enumerate(nb.cells)
                     if j > i and c.cell_type == "code" and code in normalise(c.source)]
            if not hosts:
                problems.append(f"{label}: block not run verbatim in a later code cell:\n{code[:200]}")
                continue
            j = hosts[0]
            later = [c for c in nb.cells[j + 1:] if c.cell_type == "code"][:1]
            checked = [c for c in [nb.cells[j], *later] if CHECK in c.source]
            if not checked:
                problems.append(f"{label}: the cell running its block (cell {j}) and the next code cell "
                                f"are not marked {CHECK}")
            elif not any(re.search(r"^\s*assert\b", c.source, re.M) for c in checked):
                problems.append(f"{label}: its checked cell asserts nothing")
            if not FOLDED & set(nb.cells[j].metadata.get("tags", [])):
                problems.append(f"{label}: cell {j} shows the solution's code a second time (fold it)")
    assert not problems, f"{name}:\n" + "\n".join(problems)



# a number written in the text: a decimal, a power of ten or a count, not an index, exponent or factor of a symbol
NUMBER = re.compile(r"(?<![\w\\{^_.])(10\^\{?-?\d+|\d+(\.\d+)?(?![\w}^_]|\\(pi|sqrt|frac|sin|cos|tan|ln|Omega|omega)))")


@pytest.mark.parametrize("name", CHAPTERS)
def test_a_solution_with_code_states_its_result_in_words(name):
    _, found = solutions(name)
    silent = [label for _, label, prose, blocks in found if blocks and not NUMBER.search(prose)]
    assert not silent, f"{name}: solutions that hand over code but state no number in words: {silent}"


@pytest.mark.parametrize("name", PREDICT_FIRST)
def test_the_exercise_list_opens_with_a_prediction(name):
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    exercises = EXERCISE.findall(md)
    assert exercises, f"{name}: no exercises"
    _, title, label = exercises[0]
    assert title.strip().startswith("Predict first"), f"{name}: the first exercise is {title.strip()!r}"
    solved = {m.group(2) for m in SOLUTION.finditer(md)}
    assert label in solved, f"{name}: the prediction {label} has no solution"


def test_normalise_ignores_only_trailing_whitespace():
    assert normalise("a = 1   \n\nb = 2\n") == normalise("\na = 1\n\nb = 2")
    assert normalise("a = 1\n b = 2") != normalise("a = 1\nb = 2")
