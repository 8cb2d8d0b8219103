"""Session set-up shared by every test module."""

import os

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
