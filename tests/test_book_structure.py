"""The book's table of contents and the notebook regression cover the same notebooks."""

import os
import pathlib
import subprocess
import sys

import nbformat
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]


def toc_files() -> list[str]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]

    def walk(entries):
        for e in entries or []:
            if "file" in e:
                files.append(e["file"])
            walk(e.get("sections"))

    for part in toc.get("parts", []):
        walk(part.get("chapters"))
    walk(toc.get("chapters"))
    return files


def toc_notebooks() -> set[str]:
    return {f for f in toc_files() if (ROOT / f"{f}.ipynb").exists()}


def book_notebooks() -> set[str]:
    return {p.relative_to(ROOT).with_suffix("").as_posix()
            for p in (ROOT / "book").rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts}


def test_every_toc_entry_exists():
    missing = [f for f in toc_files()
               if not any((ROOT / f"{f}{ext}").exists() for ext in (".ipynb", ".md"))]
    assert not missing, f"_toc.yml lists files that do not exist: {missing}"


def test_every_notebook_is_in_the_toc():
    stray = book_notebooks() - toc_notebooks()
    assert not stray, f"notebooks in book/ missing from _toc.yml: {sorted(stray)}"


def test_nbval_collects_every_toc_notebook():
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_ADDOPTS"}   # CI's "-n 2" needs xdist
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:xdist", "book"],
        cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    collected = {line.split("::")[0] for line in out.stdout.splitlines() if "::" in line}
    collected = {pathlib.PurePosixPath(c).with_suffix("").as_posix() for c in collected}
    escaped = toc_notebooks() - collected
    assert toc_notebooks(), "no notebooks found in _toc.yml"
    assert not escaped, f"notebooks in _toc.yml not collected by nbval: {sorted(escaped)}\n{out.stdout[-2000:]}"


@pytest.mark.parametrize("name", sorted(book_notebooks()))
def test_notebook_is_committed_lean(name):
    """Committed notebooks hold only the text outputs nbval compares."""
    path = ROOT / f"{name}.ipynb"
    assert path.stat().st_size < 300_000, f"{name}.ipynb is {path.stat().st_size} bytes"
    nb = nbformat.read(path, as_version=4)
    assert "widgets" not in nb.metadata, f"{name}: saved widget state in metadata"
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            assert out.output_type != "error", f"{name} cell {i}: stored error output"
            assert "image/png" not in out.get("data", {}), f"{name} cell {i}: committed image output"


@pytest.mark.parametrize("name", sorted(book_notebooks()))
def test_notebook_key_numbers_are_compared(name):
    """Each chapter stores the outputs nbval compares: at least one checked cell, each with its output."""
    nb = nbformat.read(ROOT / f"{name}.ipynb", as_version=4)
    checked = [c for c in nb.cells if c.cell_type == "code" and "# NBVAL_CHECK_OUTPUT" in c.source]
    assert checked, f"{name}: no cell marked # NBVAL_CHECK_OUTPUT, so nbval compares none of its numbers"
    for cell in checked:
        assert cell.outputs, f"{name}: checked cell has no stored output (refresh the notebook):\n{cell.source[:200]}"
        assert cell.execution_count is not None, f"{name}: checked cell stored without an execution count"


def test_ci_runs_the_readmes_test_command():
    """.ci/run calls the README's test command verbatim, and that command makes its own venv (PEP 668)."""
    readme = (ROOT / "README.md").read_text()
    commands = [line.strip() for line in readme.splitlines() if line.strip().endswith("&& pytest")]
    assert commands, "README has no test command ending in '&& pytest'"
    assert "venv" in commands[0], "the README's test command must create a virtual environment"
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[0] in ci.splitlines(), f"{commands[0]!r} is not a line of .ci/run"


# -- corrections to the report and the errata appendix -------------------------------------------------
import re  # noqa: E402

_CORR_NAME = re.compile(r"^:name:\s*(corr-[A-Za-z0-9_-]+)\s*$", re.M)
_CORR_REF = re.compile(r"\{ref\}`(?:[^`<]*<)?(corr-[A-Za-z0-9_-]+)>?`")
_FENCE = re.compile(r"^(`{3,}|:{3,})\{admonition\}\s*(.*)$")


def _book_texts() -> dict[str, str]:
    """Markdown of every page of the book: the markdown cells of each notebook, each .md file in full."""
    texts = {}
    for f in toc_files():
        nb, md = ROOT / f"{f}.ipynb", ROOT / f"{f}.md"
        if nb.exists():
            cells = nbformat.read(nb, as_version=4).cells
            texts[f] = "\n\n".join(c.source for c in cells if c.cell_type == "markdown")
        elif md.exists():
            texts[f] = md.read_text()
    return texts


def _errata_files() -> list[pathlib.Path]:
    return sorted((ROOT / "book" / "errata").glob("*.md"))


def _correction_boxes() -> dict[str, str]:
    """Label -> page of every ``:name: corr-...`` in the book's pages (the errata files only link to them)."""
    boxes = {}
    for page, text in _book_texts().items():
        for label in _CORR_NAME.findall(text):
            assert label not in boxes, f"{label} is defined on {boxes[label]} and on {page}"
            boxes[label] = page
    return boxes


def test_errata_appendix_includes_every_errata_file():
    appendix = (ROOT / "book" / "errata.md").read_text()
    included = set(re.findall(r"^```\{include\}\s*(\S+)\s*$", appendix, re.M))
    files = {f"errata/{p.name}" for p in _errata_files()}
    assert files, "no errata files in book/errata"
    assert files <= included, f"errata files not included in book/errata.md: {sorted(files - included)}"
    assert included <= files, f"book/errata.md includes missing files: {sorted(included - files)}"


def test_every_correction_box_has_an_errata_entry_and_back():
    boxes = _correction_boxes()
    linked = {}
    for p in _errata_files():
        for label in _CORR_REF.findall(p.read_text()):
            linked.setdefault(label, p.name)
    assert len(boxes) >= 40, f"only {len(boxes)} correction boxes found: is the label pattern still right?"
    unlisted = sorted(f"{label} ({boxes[label]})" for label in set(boxes) - set(linked))
    dangling = sorted(f"{label} ({linked[label]})" for label in set(linked) - set(boxes))
    assert not unlisted, f"correction boxes without an entry in book/errata/*.md: {unlisted}"
    assert not dangling, f"errata entries linking to no correction box: {dangling}"


def test_every_correction_reference_in_the_book_resolves():
    boxes = _correction_boxes()
    bad = sorted({f"{label} on {page}" for page, text in _book_texts().items()
                  for label in _CORR_REF.findall(text) if label not in boxes})
    assert not bad, f"references to correction boxes that do not exist: {bad}"


def test_correction_boxes_are_warning_admonitions():
    """Each ``corr-`` label belongs to an admonition titled 'Correction to the report' with class warning."""
    wrong = []
    for page, text in _book_texts().items():
        lines = text.splitlines()
        for i, line in enumerate(lines):
            m = _CORR_NAME.match(line)
            if not m:
                continue
            head = next((j for j in range(i - 1, max(i - 6, -1), -1) if _FENCE.match(lines[j])), None)
            options = lines[head + 1:i + 1] if head is not None else []
            if (head is None or not _FENCE.match(lines[head]).group(2).startswith("Correction to the report")
                    or not any(re.match(r"^:class:.*\bwarning\b", o) for o in options)):
                wrong.append(f"{m.group(1)} ({page})")
    assert not wrong, f"corr- labels not on a 'Correction to the report' warning box: {wrong}"


# -- the introduction describes the book as it is ---------------------------------------------------
def _introduction():
    nb = nbformat.read(ROOT / f"{toc_files()[0]}.ipynb", as_version=4)
    text = "\n\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    covers = text.split("## What the book covers", 1)[1].split("\n## ", 1)[0]
    map_cells = [c.source for c in nb.cells if c.cell_type == "code" and "chapter_map(" in c.source]
    assert len(map_cells) == 1, "the introduction should have one cell drawing the chapter map"
    return covers, map_cells[0]


def toc_chapter_files() -> list[str]:
    """The chapters of _toc.yml, without their sections (a chapter lists its own sections)."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    return [toc["root"]] + [c["file"] for part in toc.get("parts", []) for c in part.get("chapters") or []
                            if "file" in c]


def test_introduction_lists_every_chapter():
    """Every chapter is linked from 'What the book covers'; the sections of a chapter (the group
    pages of the API reference, book/api/*) are linked from their chapter instead."""
    covers, _ = _introduction()
    listed = set(re.findall(r"\{doc\}`([^`]+)`", covers))
    pages = {pathlib.PurePosixPath(f).relative_to("book").as_posix() for f in toc_chapter_files()[1:]}
    assert pages - listed == set(), f"chapters missing from 'What the book covers': {sorted(pages - listed)}"
    assert listed - pages == set(), f"'What the book covers' links pages not in _toc.yml: {sorted(listed - pages)}"


def test_chapter_map_has_every_numbered_chapter():
    covers, cell = _introduction()
    keys = set(re.findall(r'^\s*\("(\d\d_\d[a-z]?)",', cell, re.M))
    chapters = {m.group(1) for f in toc_files()[1:]
                if (m := re.match(r"(\d\d_\d[a-z]?)_", pathlib.PurePosixPath(f).name)) and (ROOT / f"{f}.ipynb").exists()}
    assert keys == chapters, (f"chapter map and _toc.yml differ: missing {sorted(chapters - keys)}, "
                              f"extra {sorted(keys - chapters)}")
    beyond_map = set(re.findall(r'"(\d\d_\d[a-z]?)"', cell.split("beyond_the_report = [", 1)[1].split("]", 1)[0]))
    beyond_text = {m.split("_")[0] + "_" + m.split("_")[1]
                   for m in re.findall(r"\{doc\}`([^`]+)` \(\*beyond the report\*\)", covers)}
    assert beyond_map == beyond_text, f"dashed boxes {sorted(beyond_map)} vs chapters marked in the text {sorted(beyond_text)}"
