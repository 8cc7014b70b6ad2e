"""Root pytest configuration: applies to everything pytest collects, the notebooks in book/ included.

It loads tests/nbval_replay.py: when the book build's jupyter-cache (_build/.jupyter_cache) holds a
trustworthy executed copy of a notebook, nbval compares that copy's outputs instead of executing
the notebook a second time (NBVAL_REPLAY=0 switches this off). And it runs the files with slow
tests first, so that on two cores (.ci/run) the longest one does not run alone at the end, and lets
the chapters' live runs (one page per group of chapters) go to both workers.
"""

import pathlib
import sys

import pytest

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


#: Tests whose parameters are units of their own under ``--dist loadfile`` (each may go to another
#: worker): the groups of chapters run live, one browser page each (tests/test_browser_live_chapters.py).
#: Every other file stays whole in one worker (a notebook's cells run in order in one kernel).
OWN_UNITS = ("tests/test_browser_live_chapters.py::test_chapters_run_live[",)


@pytest.hookimpl(optionalhook=True)                   # pytest-xdist's hook: absent with -p no:xdist
def pytest_xdist_make_scheduler(config, log):
    if getattr(config.option, "dist", "no") != "loadfile":
        return None                                   # pytest-xdist's own scheduler
    from xdist.scheduler import LoadFileScheduling

    class FilesAndOwnUnits(LoadFileScheduling):
        def _split_scope(self, nodeid: str) -> str:
            return nodeid if nodeid.startswith(OWN_UNITS) else super()._split_scope(nodeid)

    return FilesAndOwnUnits(config, log)


def pytest_collection_modifyitems(session, config, items):
    """The files holding a test marked ``slow`` run first, each in its own order (a stable sort)."""
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)
