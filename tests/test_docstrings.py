"""Every name documented in the API reference appendix has a complete numpydoc docstring whose
Examples run.

Complete means: a ``Parameters`` section when the object takes parameters (a class: its
constructor's, or ``Attributes`` for its fields), a ``Returns`` section for a function that returns a value, a ``Raises`` section
when its own body raises, and an ``Examples`` section with at least one doctest. The examples
are run here with :mod:`doctest` (matplotlib on the Agg backend, so no figure is shown), so the
reference page never shows an example that no longer works.
"""

from __future__ import annotations

import ast
import doctest
import inspect
import re
import textwrap

import matplotlib
import pytest

from test_api_reference import entries, lookup

matplotlib.use("Agg")

# Names whose docstrings are still incomplete (missing sections). The final docstring pass of
# issue 17 completed them all; the test below asserts that these are exactly the names still
# incomplete, so the set can only shrink and never goes stale, and a new incomplete name fails.
PENDING: set[str] = set()

SECTION = re.compile(r"^(Parameters|Returns|Yields|Raises|Examples|Attributes)\n-{3,}\s*$", re.M)


def sections(doc: str) -> set[str]:
    return set(SECTION.findall(inspect.cleandoc(doc or "")))


def documented():
    """(target, object) of every entry except module constants (documented by a ``#:`` comment)."""
    out = []
    for target, (_, directive) in entries().items():
        if directive == "autodata":
            continue
        out.append((target, lookup(target)[-1][0]))
    return out


def _function_node(obj):
    try:
        source = textwrap.dedent(inspect.getsource(obj))
    except (OSError, TypeError):
        return None
    tree = ast.parse(source)
    return tree.body[0] if tree.body else None


def _own_nodes(fn):
    """The nodes of ``fn``'s body, not of the functions and classes nested in it."""
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        yield node
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            stack.extend(ast.iter_child_nodes(node))


def _takes_parameters(obj) -> bool:
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return False
    return any(p.name not in ("self", "cls") for p in sig.parameters.values())


def _returns_value(fn_node) -> bool:
    return any(isinstance(n, ast.Return) and n.value is not None and not
               (isinstance(n.value, ast.Constant) and n.value.value is None) for n in _own_nodes(fn_node))


def _raises(fn_node) -> bool:
    return any(isinstance(n, ast.Raise) and n.exc is not None for n in _own_nodes(fn_node))


def problems(obj) -> list[str]:
    doc = inspect.getdoc(obj) or ""
    if not doc.strip():
        return ["no docstring"]
    have = sections(doc)
    missing = []
    # a class may document its constructor's arguments as Attributes (a dataclass's fields);
    # an exception takes its message only
    exception = inspect.isclass(obj) and issubclass(obj, BaseException)
    wanted = {"Parameters", "Attributes"} if inspect.isclass(obj) else {"Parameters"}
    if _takes_parameters(obj) and not exception and not have & wanted:
        missing.append("Parameters")
    if inspect.isclass(obj):
        node = _function_node(obj.__init__) if "__init__" in vars(obj) else None
        if node is not None and _raises(node) and "Raises" not in have:
            missing.append("Raises")
    else:
        fn = getattr(obj, "__wrapped__", obj)
        node = _function_node(fn)
        if node is not None and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if _returns_value(node) and not have & {"Returns", "Yields"}:
                missing.append("Returns")
            if _raises(node) and "Raises" not in have:
                missing.append("Raises")
    if "Examples" not in have or ">>> " not in doc.split("Examples\n", 1)[-1]:
        missing.append("Examples")
    return missing


def test_pending_names_are_exactly_the_incomplete_ones():
    incomplete = {target: p for target, obj in documented() if (p := problems(obj))}
    done = sorted(PENDING - set(incomplete))
    new = {t: p for t, p in incomplete.items() if t not in PENDING}
    assert not new, f"documented names with incomplete docstrings (missing sections): {new}"
    assert not done, f"complete now, remove from PENDING in tests/test_docstrings.py: {done}"


def _examples(target, obj):
    module = inspect.getmodule(getattr(obj, "__wrapped__", obj))
    finder = doctest.DocTestFinder(recurse=False, exclude_empty=True)
    return finder.find(obj, target, module=module, globs=dict(vars(module)))


@pytest.mark.parametrize("target, obj", documented(), ids=[t for t, _ in documented()])
def test_examples_run(target, obj):
    tests = [t for t in _examples(target, obj) if t.examples]
    if not tests:
        assert target in PENDING, f"{target}: no Examples to run"
        pytest.skip("pending: no examples yet")
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    import matplotlib.pyplot as plt

    with matplotlib.rc_context():          # an example that sets the book style leaves no trace in other tests
        for test in tests:
            runner.run(test)
    plt.close("all")
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{target}: {result.failed} of {result.attempted} doctest examples failed"


def test_problems_are_found():
    def bare(x):
        return x

    def full(x):
        """One line.

        Parameters
        ----------
        x : float
            A number.

        Returns
        -------
        float
            ``x``.

        Raises
        ------
        ValueError
            If ``x`` is negative.

        Examples
        --------
        >>> full(2.0)
        2.0
        """
        if x < 0:
            raise ValueError("x must be >= 0")
        return x

    assert problems(bare) == ["no docstring"]
    assert problems(full) == []
    full.__doc__ = full.__doc__.replace("Raises\n        ------", "Notes\n        -----")
    assert problems(full) == ["Raises"]


def _classes():
    return [(t, o) for t, o in documented() if inspect.isclass(o)]


@pytest.mark.parametrize("target, cls", _classes(), ids=[t for t, _ in _classes()])
def test_member_examples_run(target, cls):
    """The examples in the docstrings of a documented class's own methods and properties run too (the
    reference pages show them under the class)."""
    module = inspect.getmodule(cls)
    finder = doctest.DocTestFinder(recurse=False, exclude_empty=True)
    tests = []
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        obj = member.fget if isinstance(member, property) else getattr(member, "__func__", member)
        if not (inspect.isfunction(obj) and obj.__doc__):
            continue
        tests += [t for t in finder.find(obj, f"{target}.{name}", module=module, globs=dict(vars(module)))
                  if t.examples]
    if not tests:
        pytest.skip("no member examples")
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    import matplotlib.pyplot as plt

    with matplotlib.rc_context():
        for test in tests:
            runner.run(test)
    plt.close("all")
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{target}: {result.failed} of {result.attempted} member examples failed"
