"""Shared helpers for the rotor_gym test-suite."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_gym import load_config


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def case(**overrides):
    """Baseline configuration with ``section__key=value`` overrides."""
    return load_config(overrides={k.replace("__", "."): v for k, v in overrides.items()})
