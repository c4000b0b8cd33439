"""RotorFLT-v0 as a residual trim task: the PI trim controller inside, the policy's action a
correction to PI's control value.

Why this form (measurements in docs/training.md): with increment actions any bias of a
policy's output becomes a steady trim error (a constant 0.1 added to PI's increment leaves a
residual of 0.107, against PI's 0.030); a correction to PI's *control value* cannot, because
PI's integrator, kept here apart from the applied controls, removes whatever steady error the
correction causes. So the policy can only speed up or smooth the transient, never leave a bias.

Per step, with e the task's trim errors (C/sigma) and G = k_i J^+ and k_p J^+ the PI gains
(:class:`envs.PITrimController`):

    u_PI <- u_PI - J^+ (k_p (e - e_prev) + k_i e)        (PI's own integrator)
    u     = clip(u_PI + scale x action)                  (applied; action in [-1, 1]^n)

Observation (``observe``): ``"errors"`` (default) the scaled trim errors e / ERROR_SCALES, their
change since the last step, u_PI - u_start of the controlled controls in deg / 5, PI's last
step in deg x 10 (the direction its sensitivity matrix gives), and the flight condition (mu,
C_T/sigma target); ``"state"`` that and the env's own observation
(modal and wake states, scaled). Reward (``reward``): ``"env"`` the env's reward, or ``"log"``
(default) -log(1 + residual / 0.01): as steep at a residual of 0.03 as at 1, so that the
precision of the holding part is worth as much as the transient (with the env's quadratic
reward the first step was worth 1000 trimmed steps).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from .controllers import PITrimController, _unwrapped
from .trim_task import ERROR_SCALES

__all__ = ["PIResidualTrim", "OBSERVATIONS", "REWARDS"]

OBSERVATIONS = ("errors", "state")
REWARDS = ("log", "env")
_LOG_SCALE = 0.01


class PIResidualTrim(gym.Wrapper):
    """The residual trim task over a RotorFLT-v0 env made with ``action_mode="absolute"``.

    Parameters
    ----------
    env : a RotorFLT-v0 environment (absolute actions).
    scale_deg : control correction of a full action (deg), default 0.5.
    observe : "errors" | "state" (see the module docstring).
    reward : "log" | "env".
    correction_weight : w >= 0, subtracts w sum(action^2) from the reward (default 0): the
        price of holding a correction, which at w > 0 favours leaving the trim to PI once the
        errors are small.
    pi : the PI controller (default ``PITrimController()``: k_p 0.1, k_i 0.4).
    """

    def __init__(self, env: gym.Env, scale_deg: float = 0.5, observe: str = "errors",
                 reward: str = "log", pi: PITrimController | None = None,
                 correction_weight: float = 0.0) -> None:
        super().__init__(env)
        base = _unwrapped(env)
        if base.core.action_mode != "absolute":
            raise ValueError("PIResidualTrim needs the env's action_mode='absolute', got "
                             f"{base.core.action_mode!r}")
        if not (np.isfinite(scale_deg) and 0 < scale_deg <= 10):
            raise ValueError(f"scale_deg must be in (0, 10] deg, got {scale_deg!r}")
        if isinstance(correction_weight, bool) or not (
                np.isfinite(correction_weight) and correction_weight >= 0):
            raise ValueError(f"correction_weight must be a finite number >= 0, "
                             f"got {correction_weight!r}")
        self.correction_weight = float(correction_weight)
        if observe not in OBSERVATIONS:
            raise ValueError(f"observe must be one of {OBSERVATIONS}, got {observe!r}")
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
        self.scale = np.radians(float(scale_deg))
        self.observe, self.reward_form = observe, reward
        self.pi = pi or PITrimController()
        core = base.core
        self._ci = core.control_index
        self._targets = tuple(core.trim_targets)
        n_obs = 2 * len(self._targets) + 2 * len(self._ci) + 2
        if observe == "state":
            n_obs += int(np.prod(env.observation_space.shape))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(self._ci),), np.float32)
        self._u_pi = np.zeros(4)
        self._u0 = np.zeros(4)
        self._e_prev = np.zeros(len(self._targets))
        self._du_pi = np.zeros(len(self._ci))   # PI's last step of the controlled controls
        self._info: dict = {}                # the latest info: PI reads the trim errors from it

    def _errors(self, info: dict) -> np.ndarray:
        return np.array([info[f"error_{t}"] / ERROR_SCALES[t] for t in self._targets])

    def _obs(self, obs: np.ndarray, info: dict) -> np.ndarray:
        e = self._errors(info)
        parts = [e, e - self._e_prev,
                 np.degrees(self._u_pi[self._ci] - self._u0[self._ci]) / 5.0,
                 np.degrees(self._du_pi) * 10.0,
                 [info["advance_ratio"], info["thrust_level"]]]
        if self.observe == "state":
            parts.append(np.asarray(obs, dtype=float))
        self._e_prev = e
        return np.concatenate(parts).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        base = _unwrapped(self.env)
        self.pi.reset(self.env, info)
        self._u_pi = base.controls
        self._u0 = self._u_pi.copy()
        self._e_prev = self._errors(info)
        self._du_pi = np.zeros(len(self._ci))
        self._info = info
        return self._obs(obs, info), info

    def pi_controls(self, info: dict) -> np.ndarray:
        """PI's next control value (rad, (4,)) from the latest info; advances its integrator."""
        e = np.array([info[f"error_{t}"] for t in self._targets])
        prev = self.pi._prev
        de = np.zeros_like(e) if prev is None else e - prev
        self.pi._prev = e
        core = _unwrapped(self.env).core
        u = self._u_pi.copy()
        u[self._ci] -= self.pi.gain @ (self.pi.kp * de + self.pi.ki * e)
        u[self._ci] = np.clip(u[self._ci], core.control_low[self._ci],
                              core.control_high[self._ci])
        self._u_pi = u
        return u

    def step(self, action: Any):
        a = np.clip(np.asarray(action, dtype=float).reshape(-1), -1.0, 1.0)
        if a.shape != (len(self._ci),) or not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite of shape ({len(self._ci)},), got {action!r}")
        base = _unwrapped(self.env)
        before = self._u_pi[self._ci].copy()
        u = self.pi_controls(self._info).copy()
        self._du_pi = u[self._ci] - before
        u[self._ci] += self.scale * a
        obs, reward, terminated, truncated, info = self.env.step(base.action_for_controls(u))
        self._info = info
        if self.reward_form == "log" and np.isfinite(info["trim_residual"]):
            reward = -float(np.log1p(info["trim_residual"] / _LOG_SCALE))
        reward -= self.correction_weight * float(a @ a)
        info = dict(info, pi_controls_deg=np.degrees(self._u_pi).tolist())
        return self._obs(obs, info), reward, terminated, truncated, info
