"""Chapters run live: "run all" in the in-browser JupyterLab (JupyterLite, Pyodide), with no cell
error, no script or ``console.error`` message (of the page or of its kernel's worker), no response with status 404, no request off 127.0.0.1, and the chapter's first
labelled equation (and a reference to it) carrying the book's number, (9.1), as in the HTML book.

The chapters run in ``GROUPS`` pages at once (one per core of ``.ci/run``; each group is its own unit
for pytest-xdist, see the root ``conftest.py``), every second chapter in the same page. In a page
the first chapter opens as its "Run this chapter live" link opens it (a fresh browser profile, a new
kernel); each next one opens in the same JupyterLab and is handed the same kernel, its namespace
emptied first (IPython's ``%reset -f``; only the modules already imported stay), so that a kernel
start (about 15 s: JupyterLab's page, Pyodide unpacking its packages) and the imports are paid once
per page, not once per chapter (``benchmarks/live_chapters.py``, ``measure_in_one_page``). A
reader's chapter starts its own kernel: ``benchmarks/live_chapters.py`` times that, one fresh
profile per chapter, and ``tests/test_browser_live.py`` runs one chapter that way (opened from its
page's link) in every run.

Which chapters (``BOOK_LIVE_CHAPTERS``):

* unset or ``browser``: the chapters whose cells call ``mechanics.in_browser()`` for lighter
  settings there (their live-book branch runs nowhere else; six chapters): what ``.ci/run`` runs;
* ``all``: every chapter, 26 (about 8.5 minutes on both cores of this machine, ``pytest -n 2
  --dist loadfile``; in ``.ci/run`` that made the whole run 22 minutes, beyond its 20: run it by
  hand, ``BOOK_LIVE_CHAPTERS=all pytest -n 2 --dist loadfile tests/test_browser_live_chapters.py``);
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

import nbformat
import pytest

from browser_helpers import ROOT, serve, unavailable
from test_browser_live import book_equation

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
    if value.lower() in ("", "browser"):
        return [c for c in chapters if browser_only(c)]
    if value.lower() == "all":
        return chapters
    if value.lower() == "none":
        return []
    return pick(chapters, [s.strip() for s in value.split(",") if s.strip()])


def groups(chapters: list[str], n: int = GROUPS) -> list[list[str]]:
    """Every ``n``-th chapter in one group, in the book's order (the heavy chapters spread over the groups)."""
    return [chapters[i::n] for i in range(n)]


def test_the_default_is_the_chapters_with_browser_only_code_and_all_runs_each_chapter_once():
    assert selected("all") == _all_chapters() and len(_all_chapters()) >= 26
    chosen = selected("")
    assert chosen == selected("browser") and chosen and set(chosen) < set(_all_chapters())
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
                                        "failure", "cell_errors", "console_errors", "not_found", "equation")}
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
