"""Shared helpers for the rotor_gym test-suite."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotor_gym import load_config


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def case(**overrides):
    """Baseline configuration with ``section__key=value`` overrides, on uniform inflow unless
    ``wake__model`` says otherwise (the fast setting; the package default is the study's
    Peters-He wake, which tests that need it name, or reach through ``load_config()``)."""
    over = {"wake.model": "uniform"}
    over.update({k.replace("__", "."): v for k, v in overrides.items()})
    return load_config(overrides=over)


ROOT = Path(__file__).resolve().parents[1]


def last_word_printed(code: str, **env: str) -> str:
    """Run ``code`` in a fresh interpreter (the repository on sys.path, ``env`` added to the
    environment) and return the last word it printed; it must exit 0 (its stderr in the
    failure)."""
    code = f"import sys\nsys.path.insert(0, {str(ROOT)!r})\n" + code
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, **env), timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    return res.stdout.split()[-1]
