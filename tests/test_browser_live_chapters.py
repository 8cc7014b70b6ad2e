"""Chapters run live: "run all" in the in-browser JupyterLab (JupyterLite, Pyodide), with no cell
error, no script or ``console.error`` message (of the page or of its kernel's worker), no response
with status 404, no request off 127.0.0.1, the chapter's first markdown cell drawn as MyST (its
objectives box, not the directive's source), and the chapter's first labelled equation (and a
reference to it) carrying the book's number, (9.1), as in the HTML book.

The chapters run in ``GROUPS`` pages at once (one per core of ``.ci/run``; each group is its own unit
for pytest-xdist, see the root ``conftest.py``), every second chapter in the same page. In a page
the first chapter opens as a reader opens it: its page of the HTML book, then the page its "Run
this chapter live" link points to (the link's ``path`` is checked; a fresh browser profile, a new
kernel). Each next one opens in the same JupyterLab and is handed the same kernel, its namespace
emptied first (IPython's ``%reset -f``; only the modules already imported stay), so that a kernel
start (about 15 s: JupyterLab's page, Pyodide unpacking its packages) and the imports are paid once
per page, not once per chapter (``benchmarks/live_chapters.py``, ``measure_in_one_page``). A
reader's chapter starts its own kernel: ``benchmarks/live_chapters.py`` times that, one fresh
profile per chapter.

Which chapters (``BOOK_LIVE_CHAPTERS``):

* unset or ``all``: every chapter, 26, what ``.ci/run`` runs (about 7.5 minutes of each of the two
  pytest workers);
* ``browser``: the chapters whose cells call ``mechanics.in_browser()`` for lighter settings there
  (six chapters), a quicker run by hand;
* a comma list, ``02_5,A2``: those chapters (by the start of their file name);
* ``none``: no chapter.

The times of each chapter (kernel ready, run all, its heaviest cells) are written to
``test-artifacts/live_chapters.json``; speed is measured there and in
``benchmarks/live_chapters.py``, never asserted.
"""

from __future__ import annotations

import json
import os
import pathlib
import sys
import urllib.parse

import nbformat
import pytest

from browser_helpers import ROOT, book_equation, myst_drawn, serve, unavailable

sys.path.insert(0, str(ROOT / "benchmarks"))
from live_chapters import chapters_of, measure_in_one_page, pick  # noqa: E402

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
SELECTED = os.environ.get("BOOK_LIVE_CHAPTERS", "").strip()
ARTIFACT = ROOT / "test-artifacts" / "live_chapters.json"


def _all_chapters() -> list[str]:
    # the book's chapters from _toc.yml (those with a notebook), whether or not the site is built
    return chapters_of(pathlib.Path("/nonexistent"))


def browser_only(chapter: str) -> bool:
    """True when a code cell of the chapter calls ``in_browser()`` (it runs differently live)."""
    nb = nbformat.read(ROOT / f"{chapter}.ipynb", as_version=4)
    return any("in_browser()" in c.source for c in nb.cells if c.cell_type == "code")


#: Pages that run chapters at the same time: one per core of .ci/run (pytest -n 2).
GROUPS = 2


def selected(value: str = SELECTED) -> list[str]:
    chapters = _all_chapters()
    if value.lower() in ("", "all"):
        return chapters
    if value.lower() == "browser":
        return [c for c in chapters if browser_only(c)]
    if value.lower() == "none":
        return []
    return pick(chapters, [s.strip() for s in value.split(",") if s.strip()])


def groups(chapters: list[str], n: int = GROUPS) -> list[list[str]]:
    """Every ``n``-th chapter in one group, in the book's order (the heavy chapters spread over the groups)."""
    return [chapters[i::n] for i in range(n)]


def test_the_default_is_every_chapter_once_and_browser_the_chapters_with_browser_only_code():
    assert selected("") == selected("all") == _all_chapters() and len(_all_chapters()) >= 26
    chosen = selected("browser")
    assert chosen and set(chosen) < set(_all_chapters())
    assert "book/A2_long_time_integration" in chosen        # its long runs are shorter in the browser
    assert "book/02_5_inertia_tensor" not in chosen
    assert selected("none") == []
    assert selected("A2,02_5") == ["book/02_5_inertia_tensor", "book/A2_long_time_integration"]
    for chapters in (selected("all"), chosen):
        parts = groups(chapters)
        assert len(parts) == GROUPS and sorted(sum(parts, [])) == sorted(chapters)
        assert max(map(len, parts)) - min(map(len, parts)) <= 1


@pytest.fixture(scope="module")
def site():
    if not (BUILD / "live" / "lab" / "index.html").exists():
        unavailable(f"{BUILD}/live holds no live book (built with BOOK_LIVE=0, or not built)")
    with serve(BUILD) as base:
        yield base


def problems_of(result: dict, html: pathlib.Path, number: str | None) -> list[str]:
    """What went wrong for one chapter's run (:func:`live_chapters.measure_in_one_page`'s result)."""
    problems = []
    if not html.exists():
        problems.append(f"{html} was not built")
    if result.get("failure"):
        problems.append(f"did not finish: {result['failure']}")
    problems += [f"cell error: {e}" for e in result.get("cell_errors") or []]
    if result.get("pending"):
        problems.append(f"{result['pending']} cells still pending")
    problems += [f"console: {e}" for e in result.get("console_errors") or []]
    problems += [f"404: {u}" for u in result.get("not_found") or []]
    problems += [f"request off 127.0.0.1: {u}" for u in result.get("refused") or []]
    if not result.get("failure") and not myst_drawn(result.get("first_markdown")):
        problems.append("its first markdown cell is not drawn as MyST (the objectives box) but reads "
                        f"{(result.get('first_markdown') or '')[:300]!r}")
    if "link" in result:          # the first chapter of a page is opened from its page's link
        query = urllib.parse.parse_qs(urllib.parse.urlsplit(result["link"] or "").query)
        if query.get("path") != [f"{result['chapter']}.ipynb"]:
            problems.append(f"its \"Run this chapter live\" link is {result['link']!r}")
    if number and not result.get("failure"):
        equation = result.get("equation") or {}
        if equation.get("number") != number or equation.get("reference") not in (None, number):
            problems.append(f"its first labelled equation is {number} in the book but reads {equation} live")
    return problems


def _record(result: dict) -> None:
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    try:
        done = json.loads(ARTIFACT.read_text()) if ARTIFACT.exists() else {}
    except ValueError:            # the other group's page wrote it at the same moment
        done = {}
    entry = {k: result.get(k) for k in ("ready_s", "run_all_s", "handed_over", "load_before", "load_after", "cells",
                                        "failure", "cell_errors", "console_errors", "not_found", "equation", "link")}
    entry["myst_drawn"] = myst_drawn(result.get("first_markdown"))
    entry["heaviest"] = sorted((c for c in result.get("cell_times") or [] if c.get("seconds")),
                               key=lambda c: -c["seconds"])[:3]
    done[result["chapter"]] = entry
    tmp = ARTIFACT.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(done, indent=1))
    tmp.replace(ARTIFACT)


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.parametrize("group", range(GROUPS))
def test_chapters_run_live(site, group):
    chapters = groups(selected())[group]
    if not chapters:
        pytest.skip(f"no chapter in group {group} (BOOK_LIVE_CHAPTERS={SELECTED or 'all'})")
    books = {c: book_equation(BUILD / f"{c}.html") or (None, None) for c in chapters}
    results = measure_in_one_page(site, chapters, {c: label for c, (label, _) in books.items() if label},
                                  on_result=_record)
    assert [r["chapter"] for r in results] == chapters
    report = []
    for result in results:
        chapter = result["chapter"]
        problems = problems_of(result, BUILD / f"{chapter}.html", books[chapter][1])
        if problems:
            report.append(f"{chapter} live:\n  " + "\n  ".join(problems))
    assert not report, "\n".join(report)


def test_a_chapter_whose_myst_is_not_drawn_or_whose_link_is_wrong_is_a_problem(tmp_path):
    html = tmp_path / "page.html"
    html.write_text("<html></html>")
    drawn = "The inertia tensor\nLearning objectives\nAfter this chapter you can ..."
    good = {"chapter": "book/02_5_inertia_tensor", "first_markdown": drawn,
            "link": "../live/lab/index.html?path=book%2F02_5_inertia_tensor.ipynb"}
    assert problems_of(good, html, None) == []
    source = "```{admonition} Learning objectives\n:class: tip\n" + drawn   # the cell not drawn: its source shows
    assert any("not drawn as MyST" in p for p in problems_of(dict(good, first_markdown=source), html, None))
    assert any("not drawn as MyST" in p for p in problems_of(dict(good, first_markdown=None), html, None))
    wrong = dict(good, link="../live/lab/index.html?path=book%2F02_4_rigid_body_kinematics.ipynb")
    assert any("Run this chapter live" in p for p in problems_of(wrong, html, None))
    assert problems_of({k: v for k, v in good.items() if k != "link"}, html, None) == []   # a handed-over chapter
