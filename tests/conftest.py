"""Test configuration shared by the unit tests."""

import os

import matplotlib

matplotlib.use("Agg")

# The unit tests compare the compiled path with the reference path from the first call on: compile
# on first use rather than in the background (tests/test_lagrangian.py tests the background build).
os.environ.setdefault("MECHANICS_BACKGROUND_COMPILE", "0")

try:
    from hypothesis import settings

    # Deterministic property tests with no wall-clock deadline (the machines are noisy).
    settings.register_profile("default", deadline=None, derandomize=True, max_examples=60)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
except ImportError:  # pragma: no cover
    pass
