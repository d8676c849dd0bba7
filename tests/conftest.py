"""Shared fixtures."""

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def paper():
    """The paper-default parameter set (docs/model.md section 8)."""
    from airsusp.params import load_preset

    return load_preset("paper-default")

# numba compiles a kernel on its first call: no per-example deadline.
from hypothesis import settings  # noqa: E402

settings.register_profile("airsusp", deadline=None)
settings.load_profile("airsusp")
