"""The chapters that follow the report speak in the book's own voice.

The physics comes first: headings name physics, not the audit of a source; each chapter collects its
corrections to the report in one closing section, "The report revisited", instead of scattering the boxes
through the text; outside that section and the correction boxes themselves the word "report" appears at
most three times in a chapter's prose.
"""

import pathlib
import re

import nbformat
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: The chapters that mirror the report's sections (the new chapters never had the audit voice).
OLDER_CHAPTERS = [
    "02_1_least_action", "02_2_lagrange_equations", "02_3_noether", "02_4_rigid_body_kinematics",
    "02_5_inertia_tensor", "02_6_euler_equations", "02_7_euler_angles", "03_1_spherical_pendulum",
    "03_2_double_pendulum", "03_3_integrable_vs_chaotic", "03_4_free_tops", "03_5_heavy_symmetric_top",
    "A1_matlab_listings", "A2_long_time_integration",
]
REVISITED = "The report revisited"
MAX_REPORT_WORDS = 3
#: Sections that may follow "The report revisited" at the end of a chapter.
CLOSING_SECTIONS = ("Explore", "Explorer", "Exercises", "Summary", "Solutions", "Further reading")
#: Words of an audit, not of physics, in a heading.
AUDIT_HEADING = re.compile(r"\breport\b|\bchecked\b|\bcomputed\b|\baudit", re.I)

_FENCE_OPEN = re.compile(r"^(`{3,}|:{3,})\{admonition\}\s*(.*)$")
_HEADING = re.compile(r"^(#{1,6})\s+(.*)$")


def _markdown_lines(name: str) -> list[str]:
    cells = nbformat.read(ROOT / "book" / f"{name}.ipynb", as_version=4).cells
    return "\n\n".join(c.source for c in cells if c.cell_type == "markdown").splitlines()


def _parse(name: str):
    """(heading level, heading text, in a correction box?, line) for every markdown line, in order.

    Headings are tracked only outside fenced blocks; a correction box is the admonition titled
    'Correction to the report' up to its closing fence (nested fences counted).
    """
    out, heading, in_box, stack = [], (0, ""), False, []
    for line in _markdown_lines(name):
        m = _FENCE_OPEN.match(line)
        if m:
            stack.append(m.group(1))
            if m.group(2).startswith("Correction to the report") and not in_box:
                in_box, box_depth = True, len(stack)
        elif stack and line.strip() == stack[-1]:
            closing_box = in_box and len(stack) == box_depth
            stack.pop()
            out.append((heading, in_box, line))
            if closing_box:
                in_box = False
            continue
        elif line.startswith("```") or line.startswith(":::"):
            # other fenced blocks (code, figures, other directives): opening or closing
            fence = re.match(r"^(`{3,}|:{3,})", line).group(1)
            if stack and line.strip() == stack[-1]:
                stack.pop()
            else:
                stack.append(fence)
        elif not stack:
            h = _HEADING.match(line)
            if h:
                heading = (len(h.group(1)), h.group(2).strip())
        out.append((heading, in_box, line))
    return out


def _sections(name: str) -> list[tuple[int, str]]:
    seen, out = set(), []
    for heading, _, _ in _parse(name):
        if heading not in seen and heading[0]:
            seen.add(heading)
            out.append(heading)
    return out


def _in_revisited(name: str):
    """For each parsed line: True when it lies in the '## The report revisited' section (and its subsections)."""
    flags, inside = [], False
    for (level, text), in_box, line in _parse(name):
        if level == 2:
            inside = text.startswith(REVISITED)
        flags.append(inside)
    return flags


@pytest.mark.parametrize("name", OLDER_CHAPTERS)
def test_report_named_at_most_three_times_outside_the_corrections(name):
    parsed, revisited = _parse(name), _in_revisited(name)
    hits = [line.strip()[:90] for ((_, _), in_box, line), rev in zip(parsed, revisited)
            if not in_box and not rev for _ in re.findall(r"\breport", line, re.I)]
    assert len(hits) <= MAX_REPORT_WORDS, (
        f"{name}: 'report' {len(hits)} times outside its correction boxes and '{REVISITED}':\n" + "\n".join(hits))


@pytest.mark.parametrize("name", OLDER_CHAPTERS)
def test_corrections_are_collected_in_one_closing_section(name):
    parsed, revisited = _parse(name), _in_revisited(name)
    boxes_outside = [line for ((_, _), in_box, line), rev in zip(parsed, revisited)
                     if _FENCE_OPEN.match(line) and "Correction to the report" in line and not rev]
    assert not boxes_outside, f"{name}: {len(boxes_outside)} correction boxes outside '## {REVISITED}'"
    h2 = [text for level, text in _sections(name) if level == 2]
    has_boxes = any("Correction to the report" in line for _, _, line in parsed)
    count = sum(t.startswith(REVISITED) for t in h2)
    if has_boxes:
        assert count == 1, f"{name}: expected one '## {REVISITED}' section, found {count}"
    else:
        assert count <= 1
    if count:
        after = h2[[t.startswith(REVISITED) for t in h2].index(True) + 1:]
        stray = [t for t in after if not t.startswith(CLOSING_SECTIONS)]
        assert not stray, f"{name}: '{REVISITED}' should close the chapter; after it come {stray}"


@pytest.mark.parametrize("name", OLDER_CHAPTERS)
def test_headings_name_physics(name):
    bad = [text for level, text in _sections(name)
           if level >= 2 and not text.startswith(REVISITED) and AUDIT_HEADING.search(text)]
    assert not bad, f"{name}: audit headings {bad}"
