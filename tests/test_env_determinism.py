"""Determinism, pickling, and the vector env against N single envs (Gymnasium's own
SyncVectorEnv over gym.make) including autoresets."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import envs
import rotor_gym  # noqa: F401  (registers RotorFLT-v0)

from .env_cases import LIGHT, RIGID


def _rollout(env: gym.Env, actions: np.ndarray, seed: int) -> list:
    out = [env.reset(seed=seed)]
    for a in actions:
        out.append(env.step(a))
    return out


def _same(a, b) -> bool:
    """Exact equality of nested rollouts (arrays bit for bit)."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    return type(a) is type(b) and a == b


def test_same_seed_same_50_step_rollout():
    kwargs = {"config": LIGHT, "steps_per_revolution": 2, "observe_loads": True,
              "advance_ratio": (0.0, 0.4), "thrust_level": (0.05, 0.15)}
    rng = np.random.default_rng(7)
    actions = rng.uniform(-0.5, 0.5, (50, 3)).astype(np.float32)
    first = _rollout(gym.make("RotorFLT-v0", **kwargs), actions, seed=11)
    second = _rollout(gym.make("RotorFLT-v0", **kwargs), actions, seed=11)
    assert _same(first, second)
    other = _rollout(gym.make("RotorFLT-v0", **kwargs), actions[:2], seed=12)
    assert not np.array_equal(first[0][0], other[0][0])


@pytest.mark.parametrize("wrapped", [False, True])
def test_pickled_env_steps_identically(wrapped):
    env = gym.make("RotorFLT-v0", config=LIGHT, steps_per_revolution=3, advance_ratio=0.2,
                   action_mode="increment")
    env = env if wrapped else env.unwrapped
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(4):
        env.step(rng.uniform(-1, 1, 3).astype(np.float32))
    clone = pickle.loads(pickle.dumps(env))
    actions = rng.uniform(-1, 1, (10, 3)).astype(np.float32)
    for a in actions:
        assert _same(env.step(a), clone.step(a))
    assert _same(env.reset(), clone.reset())          # the generator travelled too


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_single_envs_across_autoreset(mode):
    n, limit = 4, 5
    kwargs = {"config": LIGHT, "steps_per_revolution": 3, "advance_ratio": (0.0, 0.4),
              "thrust_level": (0.05, 0.15), "observe_loads": True, "max_episode_steps": limit}
    ours = gym.make_vec("RotorFLT-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        autoreset_mode=mode, **kwargs)
    assert ours.metadata["autoreset_mode"] == mode
    assert isinstance(ours.unwrapped, envs.RotorFLTVectorEnv)
    sync = gym.make_vec("RotorFLT-v0", num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **kwargs)
    obs_a, info_a = ours.reset(seed=100)
    obs_b, info_b = sync.reset(seed=100)
    np.testing.assert_allclose(obs_a, obs_b, rtol=0, atol=1e-10)
    np.testing.assert_allclose(info_a["CT"], info_b["CT"], rtol=0, atol=1e-12)
    rng = np.random.default_rng(1)
    resets = 0
    for _ in range(2 * limit + 2):
        act = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs_a, rew_a, term_a, trunc_a, info_a = ours.step(act)
        obs_b, rew_b, term_b, trunc_b, info_b = sync.step(act)
        np.testing.assert_allclose(obs_a, obs_b, rtol=0, atol=1e-10)
        np.testing.assert_allclose(rew_a, rew_b, rtol=1e-10, atol=1e-10)
        np.testing.assert_array_equal(term_a, term_b)
        np.testing.assert_array_equal(trunc_a, trunc_b)
        for key in ("CT", "CMx", "error_thrust", "collective_deg", "advance_ratio",
                    "thrust_level", "revolutions"):
            np.testing.assert_array_equal(info_a[f"_{key}"], info_b[f"_{key}"])
            np.testing.assert_allclose(info_a[key], info_b[key], rtol=1e-9, atol=1e-12)
        if mode == AutoresetMode.SAME_STEP and trunc_a.any():
            resets += 1
            for i in np.flatnonzero(trunc_a):
                np.testing.assert_allclose(info_a["final_obs"][i], info_b["final_obs"][i],
                                           rtol=0, atol=1e-10)
                assert info_a["final_info"]["CT"][i] == pytest.approx(
                    info_b["final_info"]["CT"][i], rel=1e-9, abs=1e-12)
        if mode == AutoresetMode.NEXT_STEP and np.all(rew_a == 0.0):
            resets += 1
    assert resets == 2


def test_vector_reset_mask_and_seeds():
    venv = envs.RotorFLTVectorEnv(3, config=RIGID, advance_ratio=(0.0, 0.4))
    obs, info = venv.reset(seed=[1, 2, 3])
    single = envs.RotorFLTEnv(config=RIGID, advance_ratio=(0.0, 0.4))
    for i, s in enumerate((1, 2, 3)):
        o, inf = single.reset(seed=s)
        np.testing.assert_array_equal(obs[i], o)
        assert info["advance_ratio"][i] == inf["advance_ratio"]
    venv.step(np.zeros((3, 3), np.float32))
    mask = np.array([False, True, False])
    obs2, info2 = venv.reset(seed=[None, 2, None], options={"reset_mask": mask})
    np.testing.assert_array_equal(obs2[1], obs[1])
    assert not np.array_equal(obs2[0], obs[0])
    np.testing.assert_array_equal(info2["_CT"], mask)


def test_vector_env_disabled_autoreset_and_render():
    venv = envs.RotorFLTVectorEnv(2, config=RIGID, max_episode_steps=1,
                                  autoreset_mode="disabled", render_mode="rgb_array")
    venv.reset(seed=0)
    _, _, _, trunc, _ = venv.step(np.zeros((2, 3), np.float32))
    assert trunc.all()
    obs, info = venv.reset(options={"reset_mask": np.array([True, False])})
    assert info["_revolutions"].tolist() == [True, False]
    frames = venv.render()
    assert len(frames) == 2 and frames[0].shape == (400, 800, 3)
    venv.close()
