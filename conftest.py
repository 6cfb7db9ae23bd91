"""Shared test configuration: hypothesis profiles and strict floating-point errors.

Profiles (select with ``--hypothesis-profile=NAME`` or ``HYPOTHESIS_PROFILE=NAME``):

* ``default``: quick, for the edit-test loop (30 examples a test).
* ``ci``: what CI runs (150 examples a test, no deadline), within the suite's time budget.
* ``thorough``: for a long local soak (2,000 examples a test).
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci",
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
    print_blob=True,
)
settings.register_profile(
    "thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture(autouse=True)
def _numpy_errors_raise() -> Iterator[None]:
    """Numpy floating-point errors (overflow, invalid, divide by zero) raise in tests.

    Underflow to zero or a subnormal is not an error in any computation here (log-sum-exp
    relies on it, and numpy's own ``assert_allclose`` multiplies tolerances by tiny values), so
    it is left quiet.
    """
    with np.errstate(all="raise", under="ignore"):
        yield
