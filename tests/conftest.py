"""Shared fixtures. Tests that need the real photos take ``shared_data`` and skip without it."""

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("SKYLINE_SHARED_DATA", REPO.parent / "shared" / "data"))

# Keep torch and BLAS to one thread in tests: the machine has two cores and the suite
# must stay fast and deterministic.
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def shared_data():
    """Path to ``../shared/data`` (real photos and DEM tiles); skips when it is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real data folder {SHARED_DATA} is absent (tests on real photos skipped)")
    return SHARED_DATA


@pytest.fixture(scope="session")
def repo_root():
    return REPO


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
