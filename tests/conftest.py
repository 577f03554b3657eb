"""Shared fixtures: random generators with fixed seeds."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    """A generator with a fixed seed, so every run sees the same draws."""
    return np.random.default_rng(20240601)
