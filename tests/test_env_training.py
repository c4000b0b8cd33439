"""The PPO trim experiment script stays runnable (a few hundred steps)."""

from __future__ import annotations

import json

import pytest


def test_ppo_trim_script_runs(tmp_path):
    pytest.importorskip("stable_baselines3")
    from training import ppo_trim

    summary = ppo_trim.main(["--timesteps", "64", "--num-envs", "4", "--episode-steps", "4",
                             "--eval-episodes", "1", "--out", str(tmp_path), "--no-save"])
    assert summary["timesteps"] >= 64
    saved = json.loads((tmp_path / "ppo_trim.json").read_text())
    assert saved["ppo"][0]["steps"] == 4 and saved["pi"][0]["steps"] == 4
    assert saved["pi_mean_tail_residual"] >= 0.0
