"""Cross-references to the API reference appendix (book/api/) by object, not by spelling.

The appendix documents each object once, under the name the package exports it by
(``mechanics.simulate``, ``mechanics.rotations.hat``). Docstrings and chapters refer to the same
objects by other names: the module that defines them (``mechanics.integrate.simulate``), the
re-exporting module (``mechanics.rigid_body.hat``) or a short name inside their own module
(``:func:`euler_matrix```). Sphinx's Python domain knows only the documented spelling, so each of
these would be a broken reference under ``-n``. This extension resolves such a reference by
importing the object it names and linking to the entry that documents the *same object*; a
method or attribute without an entry of its own links to its class's entry. References it cannot
resolve stay broken (and fail the strict build), so a wrong name is still caught.

It also links the chapters to the reference: inline code in a chapter's prose that names a
documented object (```mechanics.noether.relative_drift```, ```simulate()```, ```LagrangianSystem```)
becomes a link to that object's entry (:func:`link_chapter_names`), so the chapters need no
markup of their own for it.
"""

from __future__ import annotations

import importlib
import inspect
import sys

import re

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util.nodes import make_refnode

_MISSING = object()


def _attr(owner, name):
    """``owner.name`` without triggering descriptors (a property object, not its value)."""
    if inspect.isclass(owner):
        for klass in owner.__mro__:
            if name in vars(klass):
                return vars(klass)[name]
        return _MISSING
    value = getattr(owner, name, _MISSING)
    if value is _MISSING and inspect.ismodule(owner):
        try:
            value = importlib.import_module(f"{owner.__name__}.{name}")
        except ImportError:
            value = _MISSING
    return value


def _walk(obj, first: str, names) -> list | None:
    chain = [(obj, first)]
    for name in names:
        obj = _attr(obj, name)
        if obj is _MISSING:
            return None
        chain.append((obj, name))
    return chain


def lookup(dotted: str):
    """``[(object, name), ...]`` along ``dotted``, or None if it names nothing.

    Read as Python's attribute access reads it first (an attribute of a package wins over its
    submodule of the same name: ``mechanics.action`` is the function), then with the longest
    importable module prefix (``mechanics.action.stationary_path`` is in the module).
    """
    parts = dotted.split(".")
    try:
        chain = _walk(importlib.import_module(parts[0]), parts[0], parts[1:])
    except ImportError:
        return None
    if chain is not None:
        return chain
    for split in range(len(parts), 1, -1):
        try:
            module = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        return _walk(module, ".".join(parts[:split]), parts[split:])
    return None


def _key(obj):
    return id(getattr(obj, "__func__", obj))


def _entries(env) -> dict:
    """id(object) -> documented full name, for every object the Python domain documents."""
    cache = getattr(env, "_api_reference_entries", None)
    objects = env.domains["py"].objects
    if cache is None or cache[0] != len(objects):
        found = {}
        for name, entry in objects.items():
            if entry.objtype == "module" or getattr(entry, "aliased", False):
                continue
            chain = lookup(name)
            if chain and len(chain) > 1:
                (owner, _), (obj, attr) = chain[-2], chain[-1]
                # constants are keyed by owner and name too: equal numbers need not be one object
                found.setdefault((_key(owner), attr), name)
                if not isinstance(obj, _SCALARS):
                    found.setdefault(_key(obj), name)
        cache = (len(objects), found)
        env._api_reference_entries = cache
    return cache[1]


_SCALARS = (int, float, complex, str, bytes, bool, tuple, type(None))


def documented_name(chain, entries) -> str | None:
    """The entry of the object at the end of ``chain``, else of its nearest documented owner."""
    for depth in range(len(chain) - 1, 0, -1):
        (owner, _), (obj, attr) = chain[depth - 1], chain[depth]
        name = entries.get((_key(owner), attr))
        if name is None and not isinstance(obj, _SCALARS):
            name = entries.get(_key(obj))
        if name:
            return name
    return None


def _candidates(target: str, module: str | None, klass: str | None):
    target = target.lstrip(".~")
    if module and klass:
        yield f"{module}.{klass}.{target}"
    if module:
        yield f"{module}.{target}"
    yield target
    if not target.startswith("mechanics"):
        yield f"mechanics.{target}"
    if "." not in target:
        # a short name in a docstring documented under a re-export (``euler_matrix`` in the
        # docstring of ``mechanics.euler_angles``): the one object of that name in the package
        found = {}
        for name, mod in list(sys.modules.items()):
            if (name == "mechanics" or name.startswith("mechanics.")) and hasattr(mod, target):
                found.setdefault(_key(getattr(mod, target)), f"{name}.{target}")
        if len(found) == 1:
            yield next(iter(found.values()))
    if module and klass:
        # an instance attribute (set in __init__, so not in the class): the class's entry
        yield f"{module}.{klass}"


def resolve(app: Sphinx, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    if not target or target.rpartition(".")[2].startswith("_"):
        return None
    entries = _entries(env)
    for dotted in _candidates(target, node.get("py:module"), node.get("py:class")):
        chain = lookup(dotted)
        if not chain or chain[0][1].split(".")[0] != "mechanics":
            continue
        name = documented_name(chain, entries)  # the object, else its owner (a method -> its class)
        if name:
            entry = env.domains["py"].objects[name]
            return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, name)
        return None
    return None


# --------------------------------------------------------------------------- chapters link names
_NAME = re.compile(r"(?:mechanics\.)?[A-Za-z_][\w.]*")
_NO_LINK_INSIDE = (nodes.reference, nodes.title, nodes.literal_block, nodes.caption, nodes.term)


def link_target(text: str, env) -> str | None:
    """The documented full name an inline-code ``text`` of a chapter stands for, or None.

    ``mechanics.noether.relative_drift``, ``mechanics.simulate()`` and a bare public name such as
    ``LagrangianSystem`` or ``simulate()`` (when exactly one documented object has that name) link;
    anything else (``y``, ``rhs(t, y)``, ``t_max=10``, ambiguous names) stays plain code.
    """
    name = text.strip()
    name = name[:-2] if name.endswith("()") else name
    if not _NAME.fullmatch(name) or name.rpartition(".")[2].startswith("_"):
        return None
    entries = _entries(env)
    if name.startswith("mechanics."):
        chain = lookup(name)
        return documented_name(chain, entries) if chain and len(chain) > 1 else None
    if "." in name:
        return None
    by_short = getattr(env, "_api_reference_short", None)
    if by_short is None or by_short[0] != len(entries):
        short = {}
        for full in set(entries.values()):
            short.setdefault(full.rpartition(".")[2], set()).add(full)
        by_short = (len(entries), short)
        env._api_reference_short = by_short
    candidates = by_short[1].get(name, set())
    return next(iter(candidates)) if len(candidates) == 1 else None


def link_chapter_names(app: Sphinx, doctree, docname: str) -> None:
    """Inline code in a chapter that names a documented object becomes a link to its entry."""
    if docname.startswith("book/api/") or not app.builder.format == "html":
        return
    env = app.env
    objects = env.domains["py"].objects
    for literal in list(doctree.findall(nodes.literal)):
        parent, inside = literal.parent, False
        while parent is not None:
            if isinstance(parent, _NO_LINK_INSIDE):
                inside = True
                break
            parent = parent.parent
        if inside:
            continue
        full = link_target(literal.astext(), env)
        if full is None:
            continue
        entry = objects[full]
        literal["classes"] = list(literal.get("classes", [])) + ["xref", "py", "api-link"]
        ref = nodes.reference("", "", internal=True, reftitle=full,
                              refuri=app.builder.get_relative_uri(docname, entry.docname) + "#" + entry.node_id)
        literal.replace_self(ref)
        ref += literal


def setup(app: Sphinx):
    app.connect("missing-reference", resolve)
    app.connect("doctree-resolved", link_chapter_names)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
