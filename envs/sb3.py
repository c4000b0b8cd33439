"""Stable-Baselines3 adapter: RotorFLTVectorEnv as an SB3 ``VecEnv`` (one batched rhs call
per step for all environments, instead of SB3's DummyVecEnv loop over single envs).

SB3 conventions: ``reset()`` returns only the observations; ``step_wait()`` returns
observations, rewards (float32), dones and a list of info dicts; a finished episode is reset
at once, its last observation in ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"]`` True when the time limit (not a termination) ended it. Seeds
(``seed(s)``: sub-env i gets s + i) and options (``set_options``) apply to the next reset.
Episode statistics for SB3's logger: wrap in ``stable_baselines3.common.vec_env.VecMonitor``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .vector import RotorFLTVectorEnv

__all__ = ["SB3VecEnvAdapter", "as_sb3_vec_env"]


class SB3VecEnvAdapter(VecEnv):
    """An SB3 ``VecEnv`` over a :class:`RotorFLTVectorEnv` (which it creates with
    ``autoreset_mode=SAME_STEP`` from the keywords, or takes as ``venv``)."""

    def __init__(self, venv: RotorFLTVectorEnv | None = None, num_envs: int = 1,
                 **kwargs: Any) -> None:
        if venv is None:
            venv = RotorFLTVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        elif kwargs:
            raise ValueError(f"pass either venv or keywords for a new one, not both "
                             f"({sorted(kwargs)})")
        if not isinstance(venv, RotorFLTVectorEnv):
            raise TypeError(f"venv must be a RotorFLTVectorEnv, got {type(venv).__name__}")
        if venv.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError("the SB3 adapter needs autoreset_mode=SAME_STEP "
                             f"(got {venv.autoreset_mode})")
        self.venv = venv
        self.render_mode = venv.render_mode
        super().__init__(venv.num_envs, venv.single_observation_space,
                         venv.single_action_space)
        self._actions: np.ndarray | None = None

    # -------------------------------------------------------------- VecEnv API
    def reset(self) -> np.ndarray:
        n = self.num_envs
        opts = [dict(o) for o in self._options]
        if all(o == opts[0] for o in opts):
            obs, info = self.venv.reset(seed=list(self._seeds), options=opts[0] or None)
            self.reset_infos = self._split(info)
        else:           # differing options: one masked reset per sub-env
            for i in range(n):
                mask = np.zeros(n, dtype=bool)
                mask[i] = True
                obs, info = self.venv.reset(seed=list(self._seeds),
                                            options={**opts[i], "reset_mask": mask})
                self.reset_infos[i] = self._split(info)[i]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_async must be called before step_wait")
        obs, rew, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos = self._split(info)
        if dones.any():
            final = self._split(info["final_info"])
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = infos[i]
                infos[i] = final[i]
                infos[i]["terminal_observation"] = info["final_obs"][i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        for i in np.flatnonzero(~dones):
            infos[i]["TimeLimit.truncated"] = False
        return obs, rew.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        fun = getattr(self.venv, method_name)
        return [fun(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper],
                       indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    # -------------------------------------------------------------- helpers
    def _split(self, info: dict[str, Any]) -> list[dict[str, Any]]:
        """Gymnasium vector info (arrays + masks) -> one plain dict per sub-env."""
        out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for key, val in info.items():
            if key.startswith("_") or key in ("final_obs", "final_info"):
                continue
            mask = info.get(f"_{key}", np.ones(self.num_envs, dtype=bool))
            for i in np.flatnonzero(mask):
                v = val[i]
                out[i][key] = v.item() if isinstance(v, np.generic) else v
        return out

    def _get_indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices


def as_sb3_vec_env(num_envs: int = 1, **kwargs: Any) -> SB3VecEnvAdapter:
    """A new batched RotorFLT-v0 (keywords of :class:`RotorFLTVectorEnv`) as an SB3 VecEnv."""
    return SB3VecEnvAdapter(num_envs=num_envs, **kwargs)
