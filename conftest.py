"""Root pytest configuration: applies to everything pytest collects, the notebooks in book/ included.

It loads tests/nbval_replay.py: when the book build's jupyter-cache (_build/.jupyter_cache) holds a
trustworthy executed copy of a notebook, nbval compares that copy's outputs instead of executing
the notebook a second time (NBVAL_REPLAY=0 switches this off).
"""

import pathlib
import sys

_TESTS = str(pathlib.Path(__file__).resolve().parent / "tests")
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

pytest_plugins = ["nbval_replay"]
