"""RotorFLTVectorEnv: N rotors of RotorFLT-v0 stepped through ONE batched right-hand side.

``gym.make_vec("RotorFLT-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)``
creates it (the registration's ``vector_entry_point``); every keyword of
:class:`envs.rotor_flt.RotorFLTEnv` is accepted, plus ``max_episode_steps`` (the time limit,
from the registration: 200) and ``autoreset_mode``.

Sub-environment i behaves exactly like a single ``gym.make("RotorFLT-v0")`` env reset with
seed ``seed + i`` (same generator draws, same physics calls on a batch), so N single envs and
the vector env give the same observations to round-off.

Autoreset (Gymnasium 1.x, declared in ``metadata["autoreset_mode"]``):

* ``NEXT_STEP`` (default): a sub-env that terminated or truncated is reset by the NEXT
  ``step`` call, whose action for it is ignored; that step returns its reset observation with
  reward 0 and both flags False.
* ``SAME_STEP``: it is reset in the same ``step``; the returned observation is the reset one
  and ``info["final_obs"]`` / ``info["final_info"]`` hold the last ones (masks
  ``info["_final_obs"]``).
* ``DISABLED``: no autoreset; reset with ``options={"reset_mask": mask}``.

Autoresets use the constructor's flight-condition keywords (``advance_ratio``,
``thrust_level``, ``perturbation``: numbers or ranges) and each sub-env's own generator.
Infos are dicts of arrays with boolean ``_key`` masks (Gymnasium's vector convention);
``termination_reason`` is set where ``_termination_reason`` is True.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from rotor_gym import Config

from .rotor_flt import RENDER_MODES, RotorFLTCore, check_render_mode

__all__ = ["RotorFLTVectorEnv"]


def _autoreset_mode(value: Any) -> AutoresetMode:
    """An AutoresetMode, its value ("NextStep") or its name in any case ("next_step")."""
    if isinstance(value, AutoresetMode):
        return value
    for mode in AutoresetMode:
        if isinstance(value, str) and value.replace("_", "").lower() in (
                mode.value.lower(), mode.name.replace("_", "").lower()):
            return mode
    raise ValueError(f"autoreset_mode must be an AutoresetMode or one of "
                     f"{[m.value for m in AutoresetMode]}, got {value!r}")


class RotorFLTVectorEnv(VectorEnv):
    """Batched RotorFLT-v0 (see the module docstring and :class:`envs.rotor_flt.RotorFLTEnv`)."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int | None = 200,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 config: Config | str | Path | Mapping | None = None,
                 render_mode: str | None = None, **options: Any) -> None:
        """``num_envs``, the time limit ``max_episode_steps`` and ``autoreset_mode``, then the
        keywords of :class:`~envs.rotor_flt.RotorFLTEnv` (passed to the shared core)."""
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) \
                or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if max_episode_steps is not None and (
                isinstance(max_episode_steps, bool)
                or not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps must be None or an integer >= 1, "
                             f"got {max_episode_steps!r}")
        check_render_mode(render_mode)
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.num_envs = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = render_mode
        self.core = RotorFLTCore(self.num_envs, config=config, **options)
        self.single_action_space = spaces.Box(-1.0, 1.0, (len(self.core.controls),),
                                              np.float32)
        self.single_observation_space = spaces.Box(self.core.obs_low, self.core.obs_high,
                                                   dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._obs = np.zeros(self.observation_space.shape, dtype=np.float32)

    @property
    def observation_labels(self) -> tuple[str, ...]:
        return self.core.observation_labels

    # ------------------------------------------------------------------ reset
    def _rng(self, i: int, seed: int | None) -> np.random.Generator:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        return self._rngs[i]

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-envs, or those of ``options["reset_mask"]``. ``seed``: None, an int
        (sub-env i gets seed + i) or one seed per sub-env. Other options as the single env."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed must be None, an int or {n} seeds, got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            idx = np.arange(n)
        else:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a boolean array of shape "
                                 f"({n},) with at least one True, got {mask!r}")
            idx = np.flatnonzero(mask)
        rngs = [self._rng(int(i), seeds[i]) for i in idx]
        obs, info = self.core.reset(idx, rngs, options)
        self._elapsed[idx] = 0
        self._done[idx] = False
        self._obs[idx] = obs
        return self._obs.copy(), self._vector_info(idx, info)

    # ------------------------------------------------------------------ step
    def step(self, actions: Any
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        n = self.num_envs
        a = np.asarray(actions, dtype=float)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            reset_idx = np.flatnonzero(self._done)
            step_idx = np.flatnonzero(~self._done)
        else:
            reset_idx = np.zeros(0, dtype=np.int64)
            step_idx = np.arange(n)
        if not np.all(np.isfinite(a[step_idx])):
            raise ValueError(f"action must be finite, got {a!r}")
        infos: dict[str, Any] = {}
        if step_idx.size:
            obs, rew, term, info = self.core.step(step_idx, a[step_idx])
            self._elapsed[step_idx] += 1
            self._obs[step_idx] = obs
            rewards[step_idx] = rew
            terminated[step_idx] = term
            if self.max_episode_steps is not None:
                truncated[step_idx] = self._elapsed[step_idx] >= self.max_episode_steps
            infos = self._vector_info(step_idx, info)
        if reset_idx.size:
            obs, info = self.core.reset(reset_idx, [self._rng(int(i), None) for i in reset_idx])
            self._elapsed[reset_idx] = 0
            self._obs[reset_idx] = obs
            infos = self._merge(infos, self._vector_info(reset_idx, info))
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            same = np.flatnonzero(done)
            final_obs = np.full(n, None, dtype=object)
            for i in same:
                final_obs[i] = self._obs[i].copy()
            final_info: dict[str, Any] = {}
            for key, val in infos.items():
                if not key.startswith("_"):
                    final_info[key] = val.copy()
                    final_info[f"_{key}"] = infos[f"_{key}"] & done
            obs, info = self.core.reset(same, [self._rng(int(i), None) for i in same])
            self._elapsed[same] = 0
            self._obs[same] = obs
            if "_termination_reason" in infos:
                infos["_termination_reason"] = infos["_termination_reason"] & ~done
            infos = self._merge(infos, self._vector_info(same, info))
            infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
            infos["final_info"], infos["_final_info"] = final_info, done.copy()
            done = np.zeros(n, dtype=bool)
        self._done = done if self.autoreset_mode == AutoresetMode.NEXT_STEP else \
            np.zeros(n, dtype=bool)
        return self._obs.copy(), rewards, terminated, truncated, infos

    # ------------------------------------------------------------------ infos
    def _vector_info(self, idx: np.ndarray, info: Mapping[str, np.ndarray]) -> dict[str, Any]:
        n = self.num_envs
        out: dict[str, Any] = {}
        present = np.zeros(n, dtype=bool)
        present[idx] = True
        for key, val in info.items():
            if key.startswith("_"):
                continue
            if key == "termination_reason":
                arr = np.full(n, "", dtype=object)
                arr[idx] = val
                mask = np.zeros(n, dtype=bool)
                mask[idx] = info["_terminated"]
            else:
                arr = np.zeros(n)
                arr[idx] = val
                mask = present.copy()
            out[key], out[f"_{key}"] = arr, mask
        return out

    def _merge(self, a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
        """Combine two vector infos of disjoint sub-env sets (b's entries where b's mask)."""
        out = dict(a)
        for key, val in b.items():
            if key.startswith("_"):
                continue
            mask = b[f"_{key}"]
            if key in out:
                arr = out[key].copy()
                arr[mask] = val[mask]
                out[key], out[f"_{key}"] = arr, out[f"_{key}"] | mask
            else:
                out[key], out[f"_{key}"] = val, mask.copy()
        return out

    # ------------------------------------------------------------------ misc
    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            return None
        return tuple(self.core.render(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        pass
