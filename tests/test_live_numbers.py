"""The book's numbers in the live copies of the chapters (``_ext/book_live.py``).

The in-browser JupyterLab renders the chapters with jupyterlab-myst, which numbers a chapter's
equations and exercises 1, 2, ...; the live copies carry the book's numbers (9.1) instead: a MyST
``numbering`` frontmatter for the labelled display equations (unlabelled ones marked unnumbered, as
the book leaves them), an ``:enumerator:`` for exercises and theorems. These are pure functions of
the notebook's markdown and the numbers of the Sphinx environment; the browser test
(``tests/test_browser_live.py``) checks what jupyterlab-myst prints.
"""

from __future__ import annotations

import pathlib
import sys
import types

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))

import book_live  # noqa: E402

HERE = "book/02_5_inertia_tensor"
REFS = book_live.BookRefs(
    equations={"eq-a": (HERE, "(9.1)"), "eq-b": (HERE, "(9.2)"), "eq-Upper": (HERE, "(9.3)"),
               "eq-other": ("book/02_2_lagrange_equations", "(2.2)"),
               "eq-app": ("book/A2_long_time_integration", "(1)")},
    labels={"ex-one": (HERE, "Exercise 9.1"), "thm-one": (HERE, "Theorem 9.1")},
    numbers={"ex-one": "9.1", "ex-two": "9.2", "thm-one": "9.1", "ex-app": "5"})


def test_unlabelled_display_math_is_marked_unnumbered_and_labelled_math_is_kept():
    text = "so\n\n$$\nT = x\n$$\n\nand\n\n$$\nV = y\n$$ (eq-a)\n\ninline $$z$$ too."
    assert book_live.unnumbered_math(text) == (
        "so\n\n$$\\begin{equation*}\nT = x\n\\end{equation*}$$\n\nand\n\n$$\nV = y\n$$ (eq-a)\n\n"
        "inline $$\\begin{equation*}z\\end{equation*}$$ too.")
    # math that numbers or tags itself is left alone
    for own in ("$$\\begin{equation}x\\end{equation}$$", "$$ x \\tag{1} $$", "$$ x \\nonumber $$"):
        assert book_live.unnumbered_math(own) == own


def test_code_is_not_changed():
    code = "```python\nprint('$$x$$')\n```\n"
    inline = "the cell prints `'$$x$$'` and\n"
    listing = "````{code-block} latex\n$$ a $$\n````\n"
    assert book_live.unnumbered_math(code + inline + listing + "$$y$$") == \
        code + inline + listing + "$$\\begin{equation*}y\\end{equation*}$$"


def test_directive_bodies_are_changed_and_their_closing_fence_is_no_code_block():
    """A bare closing fence ends the directive; it must not open a code block that would hide the
    math after it."""
    text = "```{exercise} Predict\n:label: ex-one\nShow that\n$$ a $$\n```\n\nthen\n\n$$ b $$\n"
    out = book_live.unnumbered_math(text)
    assert out.count("\\begin{equation*}") == 2, out
    nested = "````{solution} ex-one\n```python\nx = '$$'\n```\n$$ c $$\n````\n$$ d $$"
    out = book_live.unnumbered_math(nested)
    assert "x = '$$'" in out and out.count("\\begin{equation*}") == 2, out


def test_equation_labels_in_order_and_not_in_code():
    text = "$$ a $$ (eq-a)\n```text\n$$ q $$ (eq-code)\n```\n$$ b $$ (eq-b)\n$$ c $$"
    assert book_live.equation_labels(text) == ["eq-a", "eq-b"]


def test_exercises_and_theorems_get_the_book_numbers_proofs_none():
    text = ("```{exercise} Predict first (★)\n:label: ex-one\nA hoop.\n```\n\n"
            "````{exercise} Second\n:label: ex-two\n:class: x\nB.\n````\n\n"
            ":::{prf:theorem} Triangle\n:label: thm-one\nI1 + I2 >= I3.\n:::\n\n"
            "```{prf:proof}\nBy permutation.\n```\n")
    assert book_live.numbered_directives(text, REFS.numbers) == (
        "```{exercise} Predict first (★)\n:label: ex-one\n:enumerator: 9.1\nA hoop.\n```\n\n"
        "````{exercise} Second\n:label: ex-two\n:class: x\n:enumerator: 9.2\nB.\n````\n\n"
        ":::{prf:theorem} Triangle\n:label: thm-one\n:enumerator: 9.1\nI1 + I2 >= I3.\n:::\n\n"
        "```{prf:proof}\n:nonumber:\nBy permutation.\n```\n")


def test_directives_with_their_own_numbering_unknown_labels_and_code_are_kept():
    kept = ["```{exercise} Own\n:label: ex-one\n:nonumber:\nA.\n```\n",
            "```{exercise} Unknown\n:label: ex-nowhere\nA.\n```\n",
            "```{exercise} No label\nA.\n```\n",
            "```markdown\n```{exercise} Shown as code\n:label: ex-one\n```\n"]
    for text in kept:
        assert book_live.numbered_directives(text, REFS.numbers) == text


def test_equation_numbering_from_the_book():
    assert book_live.equation_numbering(["eq-a", "eq-b", "eq-Upper"], REFS, HERE) == ("9.%s", 1)
    assert book_live.equation_numbering(["eq-b", "eq-Upper"], REFS, HERE) == ("9.%s", 2)
    # an appendix (an unnumbered part of the book): the book writes (1)
    assert book_live.equation_numbering(["eq-app"], REFS, "book/A2_long_time_integration") == ("%s", 1)
    assert book_live.equation_numbering([], REFS, HERE) is None


def test_equation_numbering_refuses_what_jupyterlab_myst_cannot_print():
    with pytest.raises(book_live.LiveBuildError, match="not consecutively"):
        book_live.equation_numbering(["eq-b", "eq-a"], REFS, HERE)            # (9.2) before (9.1)
    with pytest.raises(book_live.LiveBuildError, match="not consecutively"):
        book_live.equation_numbering(["eq-a", "eq-Upper"], REFS, HERE)        # (9.1), (9.3)
    with pytest.raises(book_live.LiveBuildError, match="eq-other"):
        book_live.equation_numbering(["eq-a", "eq-other"], REFS, HERE)        # another chapter's
    with pytest.raises(book_live.LiveBuildError, match="eq-missing"):
        book_live.equation_numbering(["eq-missing"], REFS, HERE)


def test_frontmatter_is_yaml_with_the_template_and_start():
    import yaml

    block = book_live.numbering_frontmatter("9.%s", 2)
    assert block.startswith("---\n") and block.endswith("---\n")
    assert yaml.safe_load(block.strip().strip("-")) == {"numbering": {"equation": {"enumerator": "9.%s", "start": 2}}}


def test_live_notebook_carries_the_book_numbers():
    nb = {"metadata": {}, "cells": [
        {"cell_type": "code", "source": "x = '$$ q $$'"},
        {"cell_type": "markdown", "source": ["# The inertia tensor\n", "\n", "$$ T $$ (eq-a)\n"]},
        {"cell_type": "markdown", "source": "by {eq}`eq-a`, $$ u $$ and\n\n$$ V $$ (eq-b)\n\n"
                                            "unlike {eq}`eq-other`"},
        {"cell_type": "markdown", "source": "```{exercise} One\n:label: ex-one\nA.\n```"}]}
    cells = book_live.live_notebook(nb, REFS, HERE)["cells"]
    assert cells[0]["source"] == "x = '$$ q $$'"                                  # code is not touched
    assert cells[1]["source"] == book_live.numbering_frontmatter("9.%s", 1) + "# The inertia tensor\n\n$$ T $$ (eq-a)\n"
    # this chapter's reference is printed (9.1) and linked by jupyterlab-myst; another chapter's written out
    assert cells[2]["source"] == ("by {eq}`eq-a`, $$\\begin{equation*} u \\end{equation*}$$ and\n\n$$ V $$ (eq-b)\n\n"
                                  "unlike (2.2)")
    assert cells[3]["source"] == "```{exercise} One\n:label: ex-one\n:enumerator: 9.1\nA.\n```"


def test_a_chapter_the_numbers_do_not_fit_keeps_jupyterlab_myst_numbering():
    nb = {"metadata": {}, "cells": [{"cell_type": "markdown", "source": "$$ b $$ (eq-b)\n\n$$ a $$ (eq-a)"}]}
    warnings = []
    original = book_live.logger.warning
    book_live.logger.warning = lambda msg, *args: warnings.append(msg % args)
    try:
        cells = book_live.live_notebook(nb, REFS, HERE)["cells"]
    finally:
        book_live.logger.warning = original
    assert not cells[0]["source"].startswith("---")
    assert len(warnings) == 1 and "not consecutively" in warnings[0]


def test_book_refs_from_a_pickled_environment():
    """``BookRefs.from_env`` reads what a finished build left (``environment.pickle``): figure,
    equation, exercise and theorem numbers; an equation label with capitals is found under the id
    docutils made of it."""
    docname = "book/02_4_rigid_body_kinematics"
    env = types.SimpleNamespace(
        config=types.SimpleNamespace(numfig_format={"figure": "Fig. %s"}),
        domaindata={"std": {"anonlabels": {"fig-r": (docname, "fig-r")},
                            "labels": {"ex-r": (docname, "ex-r", "Which axis"), "sec-r": (docname, "sec-r", "Rates")}},
                    "math": {"objects": {"eq-omega-from-R": (docname, 3)}}},
        toc_fignumbers={docname: {"figure": {"fig-r": (8, 2)}, "displaymath": {"equation-eq-omega-from-r": (8, 3)},
                                  "exercise": {"ex-r": (8, 1)}, "theorem": {"thm-r": (8, 1)}}},
        titles={docname: types.SimpleNamespace(astext=lambda: "Rigid body kinematics")},
        found_docs={docname, "book/notation"},
        doc2path=lambda d: f"/src/{d}.ipynb" if d == docname else f"/src/{d}.md")
    refs = book_live.BookRefs.from_env(env)
    assert refs.figures == {"fig-r": "Fig. 8.2"}
    assert refs.equations == {"eq-omega-from-R": (docname, "(8.3)")}
    assert refs.labels["ex-r"] == (docname, "Exercise 8.1") and refs.labels["sec-r"] == (docname, "Rates")
    assert refs.labels["thm-r"] == (docname, "Theorem 8.1")
    assert refs.numbers == {"ex-r": "8.1", "thm-r": "8.1"}
    assert refs.notebooks == frozenset({docname}) and refs.titles == {docname: "Rigid body kinematics"}


def test_a_reference_to_an_equation_further_down_is_written_out():
    """jupyterlab-myst renders the cells in order: a reference to an equation of a later cell would
    not be found (a console error, and no number); it is written out as the book prints it."""
    nb = {"metadata": {}, "cells": [
        {"cell_type": "markdown", "source": "- reduce the motion, equation {eq}`eq-b`"},
        {"cell_type": "markdown", "source": "$$ a $$ (eq-a)\n\n$$ b $$ (eq-b)\n\nby {eq}`eq-b` and {eq}`eq-a`"}]}
    cells = book_live.live_notebook(nb, REFS, HERE)["cells"]
    assert cells[0]["source"].endswith("- reduce the motion, equation (9.2)")
    assert cells[1]["source"].endswith("by {eq}`eq-b` and {eq}`eq-a`")       # defined in the cell: myst
