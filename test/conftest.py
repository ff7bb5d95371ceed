"""Shared pytest fixtures."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig


@pytest.fixture(scope="session")
def filt():
    """A default filter (its numba kernels compile once per session)."""
    return BackupFilter(FilterConfig())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
