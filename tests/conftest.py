"""Session set-up and fixtures shared by the test modules."""

import os

import numba
import pytest


@pytest.fixture(autouse=True, scope="session")
def _private_calibration_cache(tmp_path_factory):
    """SPH cost calibrations (campaign.runner.cost) go to a temporary folder, not the user's cache;
    subprocesses (campaign run, Snakemake) inherit it."""
    previous = os.environ.get("CAMPAIGN_CACHE_DIR")
    os.environ["CAMPAIGN_CACHE_DIR"] = str(tmp_path_factory.mktemp("campaign-cache"))
    yield
    if previous is None:
        os.environ.pop("CAMPAIGN_CACHE_DIR", None)
    else:
        os.environ["CAMPAIGN_CACHE_DIR"] = previous


@pytest.fixture
def one_numba_thread():
    """One numba thread for the test (small SPH runs waste time in parallel barriers on a shared
    2-core machine); the caller's thread count is restored afterwards. Modules opt in with
    ``pytestmark = pytest.mark.usefixtures("one_numba_thread")``."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)
