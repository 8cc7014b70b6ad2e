"""The package's layout shows its architecture (the API reference's groups, GUIDE section 1).

Every module of ``mechanics`` is parsed with :mod:`ast` (nothing is imported for the graph) and
its imports of other modules of the package, at module level and inside functions, are checked:

* no import cycle, however indirect (a lazy import inside a function counts too);
* arrows point down the groups present -> analyse -> systems -> derive -> simulate -> base: the
  deriving engine knows no particular system, nothing below the figures imports them;
* a private name ``_x`` is imported only from a private module (``_common``, ``_compiled``, ...);
* no module rewrites a function's ``__defaults__`` (the signature a reader sees is the one that runs);
* the old import paths (``mechanics.constrained``, ``mechanics.oscillations``, the generic helpers
  of ``mechanics.simple_systems``, the old diagram names) still give the same objects, with a
  ``DeprecationWarning`` that points at the caller's line.
"""

from __future__ import annotations

import ast
import importlib
import pathlib
import warnings

import pytest

import mechanics

PACKAGE = pathlib.Path(mechanics.__file__).parent

#: The groups of the API reference, from the bottom up. A module may import modules of its own
#: group or of a group below it, never above.
GROUPS = {
    "base": {"_validation", "_common"},                      # argument checks, shared private helpers
    "simulate": {"_compiled", "integrate"},                  # the one simulate(), Trajectory, kernels
    "derive": {"lagrangian", "hamiltonian", "small_oscillations", "noether", "coordinates", "action"},
    "systems": {"pendulums", "rigid_body", "tops", "inertia", "rotations", "poinsot", "simple_systems",
                "listings", "hoop"},
    "analyse": {"chaos", "measure", "orbits", "floquet"},
    "present": {"plotting", "diagrams", "widgets"},
    "shims": {"constrained", "oscillations"},                # old import paths, nothing imports them
    "package": {"__init__"},
}
RANK = {module: rank for rank, group in enumerate(GROUPS.values()) for module in group}

#: Old names that moved: shim module -> {old name: (module it is in now, its name there)}.
MOVED = {
    "constrained": {
        "cartesian_pendulum": ("pendulums", "cartesian_pendulum"),
        "pendulum_tension": ("pendulums", "pendulum_tension"),
        "bead_on_hoop": ("hoop", "bead_on_hoop"),
        "hoop_effective_potential": ("hoop", "hoop_effective_potential"),
        "HoopEquilibrium": ("hoop", "HoopEquilibrium"),
        "hoop_equilibria": ("hoop", "hoop_equilibria"),
        "oscillation_frequency": ("measure", "oscillation_frequency"),
    },
    "oscillations": {
        "oscillation_frequency": ("measure", "oscillation_frequency"),
        "bob_energies": ("pendulums", "bob_energies"),
        "steady_precession_rates": ("tops", "steady_precession_rates"),
        "reduced_top_lagrangian": ("tops", "reduced_top_lagrangian"),
        "nutation_frequency": ("tops", "nutation_frequency"),
    },
    "simple_systems": {
        "energy_function": ("noether", "energy_function"),
        "generalised_momentum": ("noether", "generalised_momentum"),
    },
    "diagrams": {
        "euler_angles": ("diagrams", "euler_angles_diagram"),
        "cartesian_pendulum": ("diagrams", "cartesian_pendulum_diagram"),
        "bead_on_hoop": ("diagrams", "bead_on_hoop_diagram"),
    },
}


def _modules() -> dict:
    return {p.stem: ast.parse(p.read_text(), filename=str(p)) for p in sorted(PACKAGE.glob("*.py"))}


MODULES = _modules()


def _imports(tree: ast.Module):
    """``(module, names, lineno)`` for every import of a package module anywhere in ``tree``.

    ``module`` is the imported module's stem (``"__init__"`` for the package itself); ``names``
    the names taken from it by ``from ... import`` (empty for ``import``).
    """
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level > 1:                                      # pragma: no cover - flat package
                raise AssertionError(f"line {node.lineno}: imports from above the package")
            if node.level == 1:
                parts = node.module.split(".") if node.module else []
            elif node.module and (node.module == "mechanics" or node.module.startswith("mechanics.")):
                parts = node.module.split(".")[1:]
            else:
                continue
            if parts:
                yield parts[0], [a.name for a in node.names], node.lineno
            else:                                                   # from . import x / from mechanics import x
                for alias in node.names:
                    if alias.name in MODULES:
                        yield alias.name, [], node.lineno
                    else:
                        yield "__init__", [alias.name], node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "mechanics":
                    yield (parts[1] if len(parts) > 1 else "__init__"), [], node.lineno


GRAPH = {name: {m for m, _, _ in _imports(tree)} - {name} for name, tree in MODULES.items()}


def test_every_public_module_has_a_group():
    """A new module must say where it belongs (private helper modules may stay unlisted)."""
    unlisted = {m for m in MODULES if m not in RANK and not m.startswith("_")}
    assert not unlisted, f"put these modules in a group of tests/test_layout.py: {sorted(unlisted)}"
    assert set(RANK) - set(MODULES) == set(), "GROUPS names modules that do not exist"


def test_the_import_graph_has_no_cycle():
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(GRAPH.get(m, ())):
            if n not in MODULES:
                continue
            if state.get(n) == "open":
                cycle = stack[stack.index(n):] + [n]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(MODULES):
        if m not in state:
            visit(m)


def test_the_graph_sees_lazy_imports():
    """The graph includes imports inside functions (where a circle hides most easily)."""
    assert "lagrangian" in GRAPH["coordinates"]
    assert {"hamiltonian", "small_oscillations"} <= GRAPH["lagrangian"]          # lazy, in methods
    assert "pendulums" in GRAPH["chaos"] and "hoop" in GRAPH["widgets"]


@pytest.mark.parametrize("name", sorted(m for m in MODULES if m in RANK))
def test_imports_point_down_the_groups(name):
    upward = sorted((m, line) for m, _, line in _imports(MODULES[name]) if m in RANK and RANK[m] > RANK[name])
    assert not upward, f"mechanics.{name} imports modules of a higher group: {upward}"


DERIVING = GROUPS["base"] | GROUPS["simulate"] | GROUPS["derive"]


@pytest.mark.parametrize("name", sorted(DERIVING))
def test_the_engine_imports_no_system_analysis_or_figure(name):
    above = set().union(*(GROUPS[g] for g in ("systems", "analyse", "present", "shims", "package")))
    assert not GRAPH[name] & above, f"mechanics.{name} imports {sorted(GRAPH[name] & above)}"


def test_private_names_come_only_from_private_modules():
    bad = []
    for name, tree in MODULES.items():
        for module, names, line in _imports(tree):
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private and not module.startswith("_"):
                bad.append(f"mechanics/{name}.py:{line} imports {private} from mechanics.{module}")
    assert not bad, "\n".join(bad)


def test_no_module_rewrites_default_arguments():
    bad = []
    for name, tree in MODULES.items():
        for node in ast.walk(tree):
            targets = node.targets if isinstance(node, ast.Assign) else (
                [node.target] if isinstance(node, (ast.AugAssign, ast.AnnAssign)) else [])
            for t in targets:
                if isinstance(t, ast.Attribute) and t.attr in ("__defaults__", "__kwdefaults__"):
                    bad.append(f"mechanics/{name}.py:{node.lineno}")
    assert not bad, bad


def test_shims_hold_no_code_of_their_own():
    """The old modules only point to the new places: no function or class is defined there."""
    for name in GROUPS["shims"]:
        defs = [n.name for n in MODULES[name].body if isinstance(n, (ast.FunctionDef, ast.ClassDef))]
        assert set(defs) <= {"__dir__"}, (name, defs)


@pytest.mark.parametrize("shim, old, where, new",
                         [(s, o, w, n) for s, names in MOVED.items() for o, (w, n) in names.items()])
def test_old_names_warn_and_give_the_same_object(shim, old, where, new):
    module = importlib.import_module(f"mechanics.{shim}")
    target = getattr(importlib.import_module(f"mechanics.{where}"), new)
    with pytest.warns(DeprecationWarning, match=rf"mechanics\.{shim}\.{old} is now mechanics\.{where}\.{new}") as rec:
        obj = getattr(module, old)
    assert obj is target
    assert rec[0].filename == __file__                       # the warning points at the caller's line
    assert new in importlib.import_module(f"mechanics.{where}").__all__
    assert old not in vars(module)                           # looked up through the shim only


def test_from_import_of_an_old_name_works_with_a_warning():
    with pytest.warns(DeprecationWarning, match="mechanics.noether.energy_function"):
        from mechanics.simple_systems import energy_function
    assert energy_function is mechanics.energy_function is mechanics.noether.energy_function
    with pytest.warns(DeprecationWarning, match="mechanics.hoop.bead_on_hoop"):
        from mechanics.constrained import bead_on_hoop
    from mechanics.hoop import bead_on_hoop as new
    assert bead_on_hoop is new
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        namespace = {}
        exec("from mechanics.oscillations import *", namespace)
    assert {"oscillation_frequency", "nutation_frequency", "bob_energies"} <= set(namespace)


def test_new_names_import_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from mechanics import energy_function, generalised_momentum  # noqa: F401
        from mechanics.diagrams import bead_on_hoop_diagram, euler_angles_diagram  # noqa: F401
        from mechanics.hoop import bead_on_hoop, hoop_equilibria  # noqa: F401
        from mechanics.measure import oscillation_frequency  # noqa: F401
        from mechanics.pendulums import bob_energies, cartesian_pendulum, pendulum_tension  # noqa: F401
        from mechanics.tops import nutation_frequency, reduced_top_lagrangian, steady_precession_rates  # noqa: F401


@pytest.mark.parametrize("shim", sorted(MOVED))
def test_unknown_names_are_attribute_errors(shim):
    module = importlib.import_module(f"mechanics.{shim}")
    with pytest.raises(AttributeError, match="no_such_name"):
        module.no_such_name
    assert not hasattr(module, "no_such_name")


def test_simple_systems_keeps_only_systems():
    from mechanics import simple_systems

    assert not {"energy_function", "generalised_momentum"} & set(simple_systems.__all__)
    defined = {n.name for n in MODULES["simple_systems"].body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert not defined & {"energy_function", "generalised_momentum", "_lambdify_state"}
