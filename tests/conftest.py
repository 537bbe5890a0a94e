"""Shared fixtures: Warp initialised once, quietly; scene runs shared between tests."""

import warnings

import pytest
import warp as wp

wp.config.log_level = wp.LOG_WARNING
warnings.filterwarnings("ignore", message=".*CUDA.*")
wp.init()


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    """A factory of fresh output directories."""
    counter = iter(range(10**6))
    return lambda name: tmp_path_factory.mktemp(f"{name}-{next(counter)}")
