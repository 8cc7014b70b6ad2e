"""Root pytest configuration: applies to everything pytest collects, the notebooks in book/ included.

It loads tests/nbval_replay.py: when the book build's jupyter-cache (_build/.jupyter_cache) holds a
trustworthy executed copy of a notebook, nbval compares that copy's outputs instead of executing
the notebook a second time (NBVAL_REPLAY=0 switches this off). And it runs the files with slow
tests first, so that on two cores (.ci/run) the longest one does not run alone at the end.
"""

import pathlib
import sys

_TESTS = str(pathlib.Path(__file__).resolve().parent / "tests")
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

pytest_plugins = ["nbval_replay"]


def pytest_configure(config):
    # Distributed by file (.ci/run: -n 2 --dist loadfile), pytest-xdist hands out the files with the
    # most tests first; the longest file (the chapters run live, a few long tests) would then start
    # last and run alone at the end. Keep the collection order instead, which puts it first (below).
    if getattr(config.option, "dist", "no") == "loadfile":
        config.option.loadscopereorder = False


def pytest_collection_modifyitems(session, config, items):
    """The files holding a test marked ``slow`` run first, each in its own order (a stable sort)."""
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)
