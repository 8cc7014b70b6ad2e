"""The appendix "The mechanics library" (book/api/) documents every public name the book uses.

The names that need an entry: everything in ``mechanics.__all__``, the ``__all__`` of every
submodule a chapter imports (``from mechanics.X import ...``, ``import mechanics.X``,
``from mechanics import X`` for a module X), and every name a chapter imports from a submodule.
An entry is an autodoc directive (``.. autofunction:: mechanics.simulate``) on one of the pages of
book/api/. A name is covered when an entry documents the *same object* under any spelling (so
``mechanics.rigid_body.hat`` is covered by the entry ``mechanics.rotations.hat``). A new public
name without an entry, an entry naming nothing, or an entry left out of its page's summary table fails.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import io
import pathlib
import re
import sys

import nbformat
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
API = ROOT / "book" / "api"
sys.path.insert(0, str(ROOT / "_ext"))
from api_reference import lookup  # noqa: E402  (the resolver the book build uses)

ENTRY = re.compile(r"^\.\. (auto(?:function|class|exception|data|method|attribute|property))::\s*(\S+)\s*$", re.M)
AUTOSUMMARY = re.compile(r"^\.\. autosummary::\s*\n((?:[ \t]*:[^\n]*\n)*)\s*\n((?:[ \t]+\S[^\n]*\n)+)", re.M)
SCALARS = (int, float, complex, str, bytes, bool, tuple, type(None))


def api_pages() -> dict[str, str]:
    return {p.stem: p.read_text() for p in sorted(API.glob("*.md"))}


def entries() -> dict[str, tuple[str, str]]:
    """Documented target -> (page, directive), from every page of the appendix."""
    found = {}
    for page, text in api_pages().items():
        for directive, target in ENTRY.findall(text):
            assert target not in found, f"{target} is documented twice ({found[target][0]} and {page})"
            found[target] = (page, directive)
    return found


def _chapter_code() -> list[str]:
    sources = []
    for path in sorted((ROOT / "book").rglob("*.ipynb")):
        if ".ipynb_checkpoints" in path.parts:
            continue
        nb = nbformat.read(path, as_version=4)
        sources += [c.source for c in nb.cells if c.cell_type == "code"]
    return sources


def _imported_names(clause: str) -> list[str]:
    clause = clause.strip().strip("()")
    return [part.split(" as ")[0].strip() for part in clause.replace("\n", " ").split(",") if part.strip()]


def required_names() -> dict[tuple[str, str], object]:
    """(module, name) -> object, for every public name that must have an entry."""
    import mechanics

    required = {("mechanics", n): getattr(mechanics, n) for n in mechanics.__all__}
    modules, explicit = set(), set()
    for src in _chapter_code():
        for mod, clause in re.findall(r"^[ \t]*from[ \t]+mechanics\.([\w.]+)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)",
                                      src, re.M):
            modules.add(mod)
            explicit |= {(mod, n) for n in _imported_names(clause)}
        modules |= set(re.findall(r"^[ \t]*import[ \t]+mechanics\.([\w.]+)", src, re.M))
        for clause in re.findall(r"^[ \t]*from[ \t]+mechanics[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", src, re.M):
            modules |= {n for n in _imported_names(clause) if inspect.ismodule(getattr(mechanics, n, None))}
    for mod in sorted(modules):
        module = importlib.import_module(f"mechanics.{mod}")
        assert hasattr(module, "__all__"), f"mechanics.{mod} is imported by a chapter but has no __all__"
        required |= {(f"mechanics.{mod}", n): getattr(module, n) for n in module.__all__}
    for mod, name in sorted(explicit):
        module = importlib.import_module(f"mechanics.{mod}")
        required[(f"mechanics.{mod}", name)] = getattr(module, name)
    return required


def _documented_objects():
    by_id, by_name = {}, {}
    for target in entries():
        chain = lookup(target)
        if chain is None or len(chain) < 2:
            continue
        (owner, _), (obj, attr) = chain[-2], chain[-1]
        by_name.setdefault(attr, []).append(obj)
        if not isinstance(obj, SCALARS):
            by_id[id(obj)] = target
    return by_id, by_name


def test_every_entry_names_an_object():
    bad = [t for t in entries() if lookup(t) is None]
    assert entries(), "no autodoc entries found in book/api/*.md"
    assert not bad, f"entries in book/api/ that name no object of the package: {bad}"


def test_every_public_name_has_an_entry():
    by_id, by_name = _documented_objects()
    missing = []
    for (module, name), obj in sorted(required_names().items()):
        if isinstance(obj, SCALARS):
            covered = any(o is obj for o in by_name.get(name, []))
        else:
            covered = id(obj) in by_id
        if not covered:
            missing.append(f"{module}.{name}")
    assert not missing, ("public names without an entry in the appendix (add an autodoc directive to the "
                         f"right group page of book/api/): {missing}")


def test_the_required_set_is_what_the_chapters_use():
    """The computation above sees the chapters' imports (guards the regular expressions)."""
    names = {f"{m}.{n}" for m, n in required_names()}
    for expected in ("mechanics.simulate", "mechanics.widgets.explore_double_pendulum",
                     "mechanics.plotting.use_book_style", "mechanics.diagrams.spring_mass",
                     "mechanics.integrate.stacked_rhs", "mechanics.pendulums.TAYLOR_BETA"):
        assert expected in names, expected


@pytest.mark.parametrize("page", sorted(set(api_pages()) - {"index"}))
def test_summary_table_lists_the_page_entries(page):
    text = api_pages()[page]
    tables = AUTOSUMMARY.findall(text)
    assert len(tables) == 1, f"{page}: one autosummary table at the top of the page, found {len(tables)}"
    listed = [line.strip() for line in tables[0][1].splitlines() if line.strip()]
    documented = [t for t, (p, d) in entries().items() if p == page and d != "autodata"]
    assert listed == documented, f"{page}: the summary table and the entries differ (same names, same order)"


def test_pages_are_in_the_toc_and_the_reference_is_built_without_stubs():
    toc = (ROOT / "_toc.yml").read_text()
    for page in api_pages():
        assert f"file: book/api/{page}\n" in toc, f"book/api/{page}.md is not in _toc.yml"
    config = yaml.safe_load((ROOT / "_config.yml").read_text())["sphinx"]
    for ext in ("sphinx.ext.autodoc", "sphinx.ext.autosummary", "sphinx.ext.napoleon"):
        assert ext in config["extra_extensions"]
    assert config["local_extensions"].get("api_reference") == "_ext"
    assert config["config"]["autosummary_generate"] is False
    skip = set(config["config"]["book_index_skip"])
    assert {f"book/api/{p}" for p in api_pages()} <= skip, "the reference pages add no key-term index entries"


def test_the_introduction_example_prints_what_it_says():
    text = api_pages()["index"]
    code = re.findall(r"```python\n(.*?)```", text, re.S)
    shown = re.findall(r"```text\n(.*?)```", text, re.S)
    assert len(code) == 2 and len(shown) == 1
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code[0] + code[1], "book/api/index.md", "exec"), {})
    assert out.getvalue() == shown[0]


def test_each_group_page_is_linked_from_the_introduction():
    text = api_pages()["index"]
    linked = set(re.findall(r"\{doc\}`(\w+)`", text))
    assert linked == set(api_pages()) - {"index"}


def _fake_env():
    import types

    objects = {name: types.SimpleNamespace(objtype="function", aliased=False, docname=f"book/api/{page}",
                                           node_id=name) for name, (page, _) in entries().items()}
    return types.SimpleNamespace(domains={"py": types.SimpleNamespace(objects=objects)})


@pytest.mark.parametrize("text, target", [
    ("mechanics.noether.relative_drift", "mechanics.relative_drift"),   # defining module -> exported name
    ("mechanics.rigid_body.hat", "mechanics.rotations.hat"),            # a re-export
    ("mechanics.simulate()", "mechanics.simulate"),
    ("simulate()", "mechanics.simulate"),
    ("LagrangianSystem", "mechanics.LagrangianSystem"),
    ("mechanics.pendulums.TAYLOR_BETA", "mechanics.pendulums.TAYLOR_BETA"),
    ("mechanics.DoublePendulum.simulate", "mechanics.DoublePendulum"),  # a method: its class's entry
    ("euler_angles", "mechanics.euler_angles"),     # one object of that name (the diagram is euler_angles_diagram)
    ("y", None), ("rhs(t, y)", None), ("t_max=10", None), ("mechanics._compiled._kernel", None),
])
def test_chapter_code_names_link_to_their_entries(text, target):
    """The build links inline code of the chapters that names a documented object (_ext/api_reference.py)."""
    from api_reference import link_target

    assert link_target(text, _fake_env()) == target


def test_lookup_reads_names_as_python_does():
    import mechanics
    import mechanics.rotations

    assert lookup("mechanics.action")[-1][0] is mechanics.action          # the function, not the module
    assert lookup("mechanics.action.stationary_path")[-1][0] is mechanics.stationary_path
    assert lookup("mechanics.rigid_body.hat")[-1][0] is mechanics.rotations.hat
    assert lookup("mechanics.no_such_name") is None
