"""RotorFLT-v0: the blade-wake ODE of ``rotor_gym`` as a Gymnasium environment.

The environment holds no physics: every state derivative is ``rotor_gym.model.system.rhs`` (through
``rotor_gym.numerics.integrators.propagate``), every hub load ``rotor_gym.hub_loads``. This module
has two classes:

* :class:`RotorFLTCore`, the batched step logic (action mapping, integration, loads, reward,
  termination, observation) for ``N`` rotors that may each have their own flight condition and
  azimuth; it is shared by the single environment (``N = 1``) and by
  :class:`envs.vector.RotorFLTVectorEnv`;
* :class:`RotorFLTEnv`, the ``gymnasium.Env`` (its docstring is the user documentation).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rotor_gym import Config, build_rotor, load_config
from rotor_gym.analysis.shooting import initial_guess
from rotor_gym.model.system import (
    CONTROL_NAMES,
    LOAD_NAMES,
    RotorSystem,
    hub_loads,
    momentum_inflow,
)
from rotor_gym.numerics.integrators import propagate, propagate_with_loads

from .trim_task import ERROR_CLIP, ERROR_SCALES, TRIM_TARGETS, trim_errors

__all__ = [
    "RotorFLTEnv",
    "RotorFLTCore",
    "CONTROL_NAMES",
    "DEFAULT_CONTROLS",
    "CONTROL_RANGES_DEG",
    "MAX_INCREMENT_DEG",
    "CONTROL_RANGE_LIMIT_DEG",
    "DISPLACEMENT_SCALE",
    "VELOCITY_SCALE",
    "WAKE_SCALE",
    "LOAD_SCALE",
    "OBS_CLIP",
    "TRIM_TARGETS",
    "ERROR_SCALES",
    "ERROR_CLIP",
    "DEFAULT_REWARD_WEIGHTS",
    "ADVANCE_RATIO_LIMITS",
    "THRUST_LEVEL_LIMITS",
    "PERTURBATION_LIMITS",
    "RESET_OPTIONS",
    "make_config",
    "trim_errors",
]

DEFAULT_CONTROLS = ("collective", "lateral_cyclic", "longitudinal_cyclic")
#: Ranges of the controls in degrees: absolute actions map [-1, 1] onto them linearly, and
#: increment actions are clipped to them.
CONTROL_RANGES_DEG: dict[str, tuple[float, float]] = {
    "collective": (0.0, 20.0), "lateral_cyclic": (-10.0, 10.0),
    "longitudinal_cyclic": (-10.0, 10.0), "shaft_tilt": (-5.0, 15.0)}
#: Bound on any ``control_ranges_deg`` entry (deg): beyond it the small-angle blade pitch of
#: the strip aerodynamics stops being a fair model.
CONTROL_RANGE_LIMIT_DEG = 30.0
#: Largest control change per step of ``action_mode="increment"`` (action +-1), degrees.
MAX_INCREMENT_DEG = 0.5
#: Observation scales: observation = state / scale, clipped to +-OBS_CLIP.
DISPLACEMENT_SCALE = 0.05     # modal displacements (by R; torsion in rad)
VELOCITY_SCALE = 0.05         # modal velocities d/dpsi
WAKE_SCALE = 0.05             # wake (inflow) states, by Omega R
LOAD_SCALE = 0.1              # hub loads: observation = C / (LOAD_SCALE * sigma)
OBS_CLIP = 10.0
DEFAULT_REWARD_WEIGHTS: dict[str, float] = {"thrust": 1.0, "roll_moment": 1.0,
                                            "pitch_moment": 1.0, "force_balance": 1.0,
                                            "action_change": 0.01}
ADVANCE_RATIO_LIMITS = (0.0, 0.5)
THRUST_LEVEL_LIMITS = (0.02, 0.25)
PERTURBATION_LIMITS = (0.0, 5.0)
RESET_OPTIONS = ("advance_ratio", "thrust_level", "perturbation")
ACTION_MODES = ("absolute", "increment")
RENDER_MODES = ("rgb_array",)


def make_config(config: Config | str | Path | Mapping[str, Any] | None) -> Config:
    """The env's configuration: a :class:`rotor_gym.Config` as given; a TOML path loaded by
    :func:`rotor_gym.load_config`; a mapping of ``"section.key"`` overrides applied on top of
    the study baseline (``load_config()``'s default, the Peters-He wake with M = 9, S = 3);
    None: the study baseline."""
    if config is None:
        return load_config()
    if isinstance(config, Config):
        return config
    if isinstance(config, (str, Path)):
        return load_config(config)
    if isinstance(config, Mapping):
        return load_config(overrides=dict(config))
    raise TypeError(f"config must be a rotor_gym Config, a TOML path or a dict of "
                    f"'section.key' overrides, got {type(config).__name__}")


def _flight_value(name: str, value: Any, limits: tuple[float, float], where: str
                  ) -> float | tuple[float, float]:
    """A flight-condition value: a float, or a (lo, hi) range to sample it from uniformly."""
    lo, hi = limits

    def number(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"{where} {name!r} must be a number or a (low, high) pair, "
                             f"got {value!r}")
        v = float(v)
        if not math.isfinite(v) or not lo <= v <= hi:
            raise ValueError(f"{where} {name!r} = {value!r} is outside the accepted range "
                             f"[{lo}, {hi}]")
        return v

    if isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, str):
        if len(value) != 2:
            raise ValueError(f"{where} {name!r} must be a number or a (low, high) pair, "
                             f"got {value!r}")
        a, b = number(value[0]), number(value[1])
        if a > b:
            raise ValueError(f"{where} {name!r} = {value!r}: low must not exceed high")
        return (a, b)
    return number(value)


def _sample(rng: np.random.Generator, spec: float | tuple[float, float]) -> float:
    return float(rng.uniform(spec[0], spec[1])) if isinstance(spec, tuple) else float(spec)


def check_render_mode(render_mode: str | None) -> str | None:
    """``render_mode`` of the single and vector env: None or one of RENDER_MODES."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be None or one of {RENDER_MODES}, "
                         f"got {render_mode!r}")
    return render_mode


def _control_ranges(ranges: Mapping[str, tuple[float, float]] | None
                    ) -> dict[str, tuple[float, float]]:
    """CONTROL_RANGES_DEG with the given entries replaced (deg), validated."""
    out = dict(CONTROL_RANGES_DEG)
    if ranges is None:
        return out
    if not isinstance(ranges, Mapping):
        raise ValueError(f"control_ranges_deg must be a dict {{control: (low, high)}} in deg "
                         f"with controls from {CONTROL_NAMES}, got {ranges!r}")
    for name, pair in ranges.items():
        if name not in CONTROL_NAMES:
            raise ValueError(f"control_ranges_deg has unknown control {name!r}; accepted are "
                             f"{CONTROL_NAMES}")
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"control_ranges_deg[{name!r}] must be a pair (low, high) in "
                             f"deg, got {pair!r}") from None
        if not (-CONTROL_RANGE_LIMIT_DEG <= lo < hi <= CONTROL_RANGE_LIMIT_DEG):
            raise ValueError(f"control_ranges_deg[{name!r}] = {pair!r} must have -"
                             f"{CONTROL_RANGE_LIMIT_DEG:g} <= low < high <= "
                             f"{CONTROL_RANGE_LIMIT_DEG:g} deg")
        out[name] = (lo, hi)
    return out


class RotorFLTCore:
    """Batched step logic of RotorFLT-v0 for ``n_envs`` rotors (see :class:`RotorFLTEnv` for
    the meaning of every keyword). Per-rotor arrays: ``x`` states (N, n_states), ``u``
    controls (N, 4) in rad, ``phase`` step index within the revolution (N,), ``mu`` advance
    ratio, ``target`` C_T/sigma target, ``lam`` held uniform inflow (N,), ``loads``
    revolution-averaged hub loads (N, 6), ``steps`` steps since reset (N,).

    Methods act on index arrays ``idx`` of the rotors concerned, so that a vector env can step
    some rotors and reset others. The physics is called once per step for the whole subset.
    """

    def __init__(self, n_envs: int = 1, *, config: Config | str | Path | Mapping | None = None,
                 steps_per_revolution: int = 1, controls: Sequence[str] = DEFAULT_CONTROLS,
                 action_mode: str = "absolute", observe_loads: bool = False,
                 observe_controls: bool | None = None, observe_flight: bool = False,
                 reward_weights: Mapping[str, float] | None = None,
                 advance_ratio: float | tuple[float, float] | None = None,
                 thrust_level: float | tuple[float, float] | None = None,
                 perturbation: float = 0.1,
                 control_ranges_deg: Mapping[str, tuple[float, float]] | None = None) -> None:
        self.config = cfg = make_config(config)
        self.system: RotorSystem = build_rotor(cfg)
        sysm = self.system
        self.n_envs = int(n_envs)
        spr = sysm.steps_per_rev
        q = sysm.n_blades
        if (isinstance(steps_per_revolution, bool)
                or not isinstance(steps_per_revolution, (int, np.integer))
                or not 1 <= steps_per_revolution <= 4 * q or spr % steps_per_revolution):
            raise ValueError(f"steps_per_revolution must be an integer in [1, {4 * q}] (4 Q) "
                             f"that divides the integrator's {spr} steps per revolution, "
                             f"got {steps_per_revolution!r}")
        self.steps_per_revolution = k = int(steps_per_revolution)
        self.substeps = spr // k
        if isinstance(controls, str) or not all(isinstance(c, str) for c in controls):
            raise ValueError(f"controls must be a sequence of names from {CONTROL_NAMES}, "
                             f"got {controls!r}")
        bad = [c for c in controls if c not in CONTROL_NAMES]
        if bad or not controls or len(set(controls)) != len(controls):
            raise ValueError(f"controls must be distinct names from {CONTROL_NAMES}, got "
                             f"{tuple(controls)!r}" + (f" (unknown: {bad})" if bad else ""))
        self.controls = tuple(controls)
        self.control_index = np.array([CONTROL_NAMES.index(c) for c in self.controls])
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}")
        self.action_mode = action_mode
        for name, flag in (("observe_loads", observe_loads), ("observe_flight", observe_flight)):
            if not isinstance(flag, (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {flag!r}")
        if observe_controls is None:
            observe_controls = action_mode == "increment"
        if not isinstance(observe_controls, (bool, np.bool_)):
            raise ValueError(f"observe_controls must be True, False or None, "
                             f"got {observe_controls!r}")
        self.observe_loads = bool(observe_loads)
        self.observe_controls = bool(observe_controls)
        self.observe_flight = bool(observe_flight)
        weights = dict(DEFAULT_REWARD_WEIGHTS)
        if "shaft_tilt" not in self.controls:
            weights["force_balance"] = 0.0
        if reward_weights is not None:
            if not isinstance(reward_weights, Mapping):
                raise ValueError(f"reward_weights must be a dict with keys from "
                                 f"{tuple(DEFAULT_REWARD_WEIGHTS)}, got {reward_weights!r}")
            unknown = [w for w in reward_weights if w not in DEFAULT_REWARD_WEIGHTS]
            if unknown:
                raise ValueError(f"reward_weights has unknown keys {unknown}; accepted keys "
                                 f"are {tuple(DEFAULT_REWARD_WEIGHTS)}")
            for key, val in reward_weights.items():
                if isinstance(val, bool) or not isinstance(val, (int, float, np.floating)) \
                        or not math.isfinite(val) or val < 0:
                    raise ValueError(f"reward_weights[{key!r}] must be a finite number >= 0, "
                                     f"got {val!r}")
                weights[key] = float(val)
        self.reward_weights = weights
        self.trim_targets = TRIM_TARGETS if "shaft_tilt" in self.controls else TRIM_TARGETS[:3]
        self.default_flight = {
            "advance_ratio": _flight_value(
                "advance_ratio", cfg.flight.advance_ratio if advance_ratio is None
                else advance_ratio, ADVANCE_RATIO_LIMITS,
                "keyword" if advance_ratio is not None else "configured (flight.*) default of"),
            "thrust_level": _flight_value(
                "thrust_level", cfg.flight.thrust_level if thrust_level is None
                else thrust_level, THRUST_LEVEL_LIMITS,
                "keyword" if thrust_level is not None else "configured (flight.*) default of"),
            "perturbation": self._perturbation(perturbation, "keyword")}
        # control mapping (rad)
        self.control_ranges_deg = _control_ranges(control_ranges_deg)
        rng_deg = np.array([self.control_ranges_deg[c] for c in CONTROL_NAMES])
        self.control_low = np.radians(rng_deg[:, 0])
        self.control_high = np.radians(rng_deg[:, 1])
        self.control_center = 0.5 * (self.control_low + self.control_high)
        self.control_half = 0.5 * (self.control_high - self.control_low)
        self.max_increment = math.radians(MAX_INCREMENT_DEG)
        # observation layout and scales
        nm = sysm.n_modes
        per_blade = np.r_[np.full(nm, DISPLACEMENT_SCALE), np.full(nm, VELOCITY_SCALE)]
        self.state_scale = np.r_[np.tile(per_blade, sysm.n_blades),
                                 np.full(sysm.wake.n_states, WAKE_SCALE)]
        self.state_limit = OBS_CLIP * self.state_scale
        self.load_scale = LOAD_SCALE * cfg.rotor.solidity
        labels = [f"state.{lab}" for lab in sysm.state_labels]
        low = [-OBS_CLIP] * len(labels)
        high = [OBS_CLIP] * len(labels)
        if k > 1:
            labels += ["sin_azimuth", "cos_azimuth"]
            low += [-1.0, -1.0]
            high += [1.0, 1.0]
        if self.observe_loads:
            labels += [f"load.{n}" for n in LOAD_NAMES]
            low += [-OBS_CLIP] * 6
            high += [OBS_CLIP] * 6
        if self.observe_controls:
            labels += [f"control.{c}" for c in self.controls]
            low += [-1.0] * len(self.controls)
            high += [1.0] * len(self.controls)
        if self.observe_flight:
            labels += ["flight.advance_ratio", "flight.thrust_level"]
            low += [ADVANCE_RATIO_LIMITS[0] / 0.5, THRUST_LEVEL_LIMITS[0] / 0.1]
            high += [ADVANCE_RATIO_LIMITS[1] / 0.5, THRUST_LEVEL_LIMITS[1] / 0.1]
        self.observation_labels = tuple(labels)
        self.obs_low = np.array(low, dtype=np.float32)
        self.obs_high = np.array(high, dtype=np.float32)
        # per-rotor arrays
        n, ns = self.n_envs, sysm.n_states
        self.x = np.zeros((n, ns))
        self.u = np.tile(np.array(cfg.flight.controls, dtype=float), (n, 1))
        self.phase = np.zeros(n, dtype=np.int64)
        self.mu = np.full(n, float(cfg.flight.advance_ratio))
        self.target = np.full(n, float(cfg.flight.thrust_level))
        self.lam = np.full(n, float(sysm.uniform_inflow))
        self.ring = np.zeros((n, k, 6))
        self.ring_count = np.zeros(n, dtype=np.int64)
        self.loads = np.zeros((n, 6))
        self.steps = np.zeros(n, dtype=np.int64)
        self._systems: dict[bytes, RotorSystem] = {}
        self.last_trajectory: np.ndarray | None = None
        self.last_azimuths: np.ndarray | None = None
        self.last_index: np.ndarray | None = None

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _perturbation(value: Any, where: str) -> float:
        lo, hi = PERTURBATION_LIMITS
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                              np.floating)):
            raise ValueError(f"{where} 'perturbation' must be a number, got {value!r}")
        if not math.isfinite(value) or not lo <= value <= hi:
            raise ValueError(f"{where} 'perturbation' = {value!r} is outside the accepted "
                             f"range [{lo}, {hi}]")
        return float(value)

    def parse_options(self, options: Mapping[str, Any] | None) -> dict[str, Any]:
        """Validated reset options merged over the defaults of the constructor."""
        spec = dict(self.default_flight)
        if options is None:
            return spec
        if not isinstance(options, Mapping):
            raise ValueError(f"reset options must be a dict, got {type(options).__name__}")
        unknown = [key for key in options if key not in RESET_OPTIONS]
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; accepted options are "
                             f"{RESET_OPTIONS}")
        if "advance_ratio" in options:
            spec["advance_ratio"] = _flight_value("advance_ratio", options["advance_ratio"],
                                                  ADVANCE_RATIO_LIMITS, "reset option")
        if "thrust_level" in options:
            spec["thrust_level"] = _flight_value("thrust_level", options["thrust_level"],
                                                 THRUST_LEVEL_LIMITS, "reset option")
        if "perturbation" in options:
            spec["perturbation"] = self._perturbation(options["perturbation"], "reset option")
        return spec

    def batch_system(self, idx: np.ndarray) -> RotorSystem:
        """The rotor system of the rotors ``idx`` (their advance ratios and held inflows),
        cached until a flight condition changes (``with_flight`` with an array of advance
        ratios builds the integrator's factors for every entry)."""
        key = np.asarray(idx, dtype=np.int64).tobytes()
        hit = self._systems.get(key)
        if hit is None:
            if len(self._systems) > 8:
                self._systems.clear()
            hit = self.system.with_flight(advance_ratio=self.mu[idx],
                                          uniform_inflow=self.lam[idx])
            self._systems[key] = hit
        return hit

    def azimuth(self, idx: np.ndarray) -> np.ndarray:
        """Azimuth of blade 1 (rad, in [0, 2 pi)) of the rotors ``idx``."""
        return self.phase[idx] * (2.0 * np.pi / self.steps_per_revolution)

    def action_to_controls(self, idx: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Controls (len(idx), 4) in rad after the actions (clipped to [-1, 1])."""
        a = np.clip(np.asarray(actions, dtype=float), -1.0, 1.0)
        u = self.u[idx].copy()
        ci = self.control_index
        if self.action_mode == "absolute":
            u[:, ci] = self.control_center[ci] + self.control_half[ci] * a
        else:
            u[:, ci] = np.clip(u[:, ci] + self.max_increment * a, self.control_low[ci],
                               self.control_high[ci])
        return u

    def controls_to_action(self, idx: np.ndarray, controls: np.ndarray) -> np.ndarray:
        """The actions (len(idx), n_controls) that bring the controls closest to ``controls``
        ((len(idx), 4) or (4,), rad) in one step."""
        ci = self.control_index
        want = np.broadcast_to(np.asarray(controls, dtype=float), (len(idx), 4))[:, ci]
        if self.action_mode == "absolute":
            a = (want - self.control_center[ci]) / self.control_half[ci]
        else:
            a = (want - self.u[idx][:, ci]) / self.max_increment
        return np.clip(a, -1.0, 1.0)

    # ------------------------------------------------------------------ reset
    def reset(self, idx: np.ndarray, rngs: Sequence[np.random.Generator],
              options: Mapping[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Reset the rotors ``idx``, drawing from ``rngs`` (one generator per rotor, in order:
        advance ratio if a range, thrust level if a range, then the state perturbation)."""
        idx = np.asarray(idx, dtype=np.int64)
        spec = self.parse_options(options)
        cfg, sysm = self.config, self.system
        sig = cfg.rotor.solidity
        shaft_controlled = "shaft_tilt" in self.controls
        for j, i in enumerate(idx):
            rng = rngs[j]
            mu = _sample(rng, spec["advance_ratio"])
            target = _sample(rng, spec["thrust_level"])
            noise = rng.uniform(-1.0, 1.0, sysm.n_states)
            case = cfg.replace({"flight.advance_ratio": mu, "flight.thrust_level": target})
            u0, _ = initial_guess(dataclasses.replace(sysm, config=case), "propulsive")
            if not shaft_controlled:
                u0[3] = cfg.flight.shaft_tilt
            u0 = np.clip(u0, self.control_low, self.control_high)
            lam = momentum_inflow(sig * target, mu, float(u0[3]))
            x0 = sysm.zero_state(1)[0]
            x0[sysm.n_blade_states:] = sysm.wake.guess(lam)
            x0 += spec["perturbation"] * self.state_scale * noise
            self.x[i], self.u[i], self.mu[i], self.target[i], self.lam[i] = x0, u0, mu, target, lam
        self._systems.clear()
        self.phase[idx] = 0
        self.steps[idx] = 0
        self.ring[idx] = 0.0
        self.ring_count[idx] = 0
        # loads at the reset state (instantaneous: no revolution has been flown yet)
        with np.errstate(all="ignore"):
            inst = hub_loads(self.azimuth(idx), self.x[idx], self.u[idx],
                             self.batch_system(idx)).as_array()
        self.loads[idx] = inst
        errors = self._errors(idx)
        terms = self._reward_terms(errors, np.zeros((len(idx), len(self.controls))))
        return self.observe(idx), self._info(idx, errors, terms, np.zeros(len(idx), dtype=bool),
                                             np.full(len(idx), "", dtype=object))

    def set_state(self, i: int, state: np.ndarray, controls: np.ndarray | None = None) -> None:
        """Put rotor ``i`` in ``state`` (n_states,) (and ``controls`` (4,) rad) at its current
        azimuth; the load average restarts from the instantaneous loads there."""
        state = np.asarray(state, dtype=float)
        if state.shape != (self.system.n_states,):
            raise ValueError(f"state must have shape ({self.system.n_states},), "
                             f"got {state.shape}")
        self.x[i] = state
        if controls is not None:
            controls = np.asarray(controls, dtype=float)
            if controls.shape != (4,) or not np.all(np.isfinite(controls)):
                raise ValueError(f"controls must be 4 finite angles in rad, got {controls!r}")
            self.u[i] = controls
        idx = np.array([i])
        self.ring[i] = 0.0
        self.ring_count[i] = 0
        with np.errstate(all="ignore"):
            self.loads[i] = hub_loads(self.azimuth(idx), self.x[idx], self.u[idx],
                                      self.batch_system(idx)).as_array()[0]

    # ------------------------------------------------------------------ step
    def step_map(self, i: int, x: np.ndarray, controls: np.ndarray | None = None) -> np.ndarray:
        """The state map of one env step of rotor ``i`` (its flight condition, azimuth and
        controls, or ``controls`` (4,) rad) applied to a batch of states x (B, n_states),
        without changing the env. With one step per revolution its Jacobian at the periodic
        state is the Floquet transition matrix."""
        x = np.atleast_2d(np.asarray(x))
        b = x.shape[0]
        u = np.tile(self.u[i] if controls is None else np.asarray(controls, float), (b, 1))
        s = self.system.with_flight(advance_ratio=float(self.mu[i]),
                                    uniform_inflow=float(self.lam[i]))
        psi0 = np.full(b, self.azimuth(np.array([i]))[0])
        return propagate(s, x, u, psi0, self.substeps)

    def step(self, idx: np.ndarray, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """One step of the rotors ``idx`` (actions (len(idx), n_controls), already validated
        finite). Returns observations, rewards, terminated flags and the info arrays."""
        idx = np.asarray(idx, dtype=np.int64)
        u_new = self.action_to_controls(idx, actions)
        ci = self.control_index
        scale = self.control_half[ci] if self.action_mode == "absolute" else self.max_increment
        du = (u_new[:, ci] - self.u[idx][:, ci]) / scale
        s = self.batch_system(idx)
        h = self.system.lawson_step
        psi0 = self.azimuth(idx)
        with np.errstate(all="ignore"):
            traj, step_loads = propagate_with_loads(s, self.x[idx], u_new, psi0, self.substeps)
            psi = psi0[None, :] + h * np.arange(self.substeps + 1)[:, None]
        self.last_trajectory, self.last_azimuths, self.last_index = traj, psi, idx
        slot = self.phase[idx]
        self.ring[idx, slot] = step_loads
        self.ring_count[idx] = np.minimum(self.ring_count[idx] + 1, self.steps_per_revolution)
        self.loads[idx] = self.ring[idx].sum(axis=1) / self.ring_count[idx][:, None]
        self.x[idx] = traj[-1]
        self.u[idx] = u_new
        self.phase[idx] = (slot + 1) % self.steps_per_revolution
        self.steps[idx] += 1
        finite = np.all(np.isfinite(self.x[idx]), axis=1) & np.all(
            np.isfinite(self.loads[idx]), axis=1)
        with np.errstate(invalid="ignore"):
            diverged = np.any(np.abs(self.x[idx]) > self.state_limit, axis=1) & finite
        terminated = ~finite | diverged
        reason = np.full(len(idx), "", dtype=object)
        reason[diverged] = "divergence"
        reason[~finite] = "non-finite state"
        errors = self._errors(idx)
        terms = self._reward_terms(errors, du)
        reward = sum(terms.values())
        return (self.observe(idx), reward, terminated,
                self._info(idx, errors, terms, terminated, reason))

    # ------------------------------------------------------------------ outputs
    def _errors(self, idx: np.ndarray) -> np.ndarray:
        cfg = self.config
        with np.errstate(all="ignore"):
            return trim_errors(self.loads[idx], self.target[idx], self.mu[idx],
                               self.u[idx, 3], cfg.rotor.solidity, cfg.flight.flat_plate_area)

    def normalized_errors(self, errors: np.ndarray) -> np.ndarray:
        """Trim errors divided by :data:`ERROR_SCALES`, clipped to +-ERROR_CLIP (non-finite
        errors count as the clip value)."""
        scales = np.array([ERROR_SCALES[t] for t in TRIM_TARGETS])
        with np.errstate(all="ignore"):
            norm = errors / scales
        norm = np.where(np.isfinite(norm), norm, ERROR_CLIP)
        return np.clip(norm, -ERROR_CLIP, ERROR_CLIP)

    def _reward_terms(self, errors: np.ndarray, du: np.ndarray) -> dict[str, np.ndarray]:
        norm = self.normalized_errors(errors)
        w = self.reward_weights
        terms = {t: -w[t] * norm[:, j] ** 2 for j, t in enumerate(TRIM_TARGETS)}
        terms["action_change"] = -w["action_change"] * np.sum(np.asarray(du) ** 2, axis=1)
        return terms

    def observe(self, idx: np.ndarray) -> np.ndarray:
        """Observations (len(idx), obs_dim), float32, finite and inside the bounds."""
        with np.errstate(all="ignore"):
            parts = [np.nan_to_num(self.x[idx] / self.state_scale, nan=0.0, posinf=OBS_CLIP,
                                   neginf=-OBS_CLIP)]
            if self.steps_per_revolution > 1:
                az = self.azimuth(idx)
                parts.append(np.stack([np.sin(az), np.cos(az)], axis=1))
            if self.observe_loads:
                parts.append(np.nan_to_num(self.loads[idx] / self.load_scale, nan=0.0,
                                           posinf=OBS_CLIP, neginf=-OBS_CLIP))
            if self.observe_controls:
                ci = self.control_index
                parts.append((self.u[idx][:, ci] - self.control_center[ci])
                             / self.control_half[ci])
            if self.observe_flight:
                parts.append(np.stack([self.mu[idx] / 0.5, self.target[idx] / 0.1], axis=1))
        obs = np.concatenate(parts, axis=1).astype(np.float32)
        return np.clip(obs, self.obs_low, self.obs_high)

    def _info(self, idx: np.ndarray, errors: np.ndarray, terms: dict[str, np.ndarray],
              terminated: np.ndarray, reason: np.ndarray) -> dict[str, np.ndarray]:
        info: dict[str, np.ndarray] = {}
        for j, t in enumerate(TRIM_TARGETS):
            info[f"error_{t}"] = errors[:, j].copy()
        for t, v in terms.items():
            info[f"reward_{t}"] = np.asarray(v, dtype=float).copy()
        norm = self.normalized_errors(errors)[:, :len(self.trim_targets)]
        info["trim_residual"] = np.sqrt(np.sum(norm ** 2, axis=1))
        for j, name in enumerate(LOAD_NAMES):
            info[name] = self.loads[idx, j].copy()
        for j, name in enumerate(CONTROL_NAMES):
            info[f"{name}_deg"] = np.degrees(self.u[idx, j])
        info["advance_ratio"] = self.mu[idx].copy()
        info["thrust_level"] = self.target[idx].copy()
        info["azimuth"] = self.azimuth(idx)
        info["revolutions"] = self.steps[idx] / self.steps_per_revolution
        info["_terminated"] = terminated.copy()
        info["termination_reason"] = reason
        return info

    def render(self, i: int) -> np.ndarray:
        """RGB image (H, W, 3) uint8 of rotor ``i`` (see :mod:`envs.render`)."""
        from .render import render_rotor

        return render_rotor(self, i)


def scalar_info(info: Mapping[str, np.ndarray], j: int) -> dict[str, Any]:
    """The info dict of one rotor (python scalars) from the core's info arrays;
    ``termination_reason`` only where it terminated."""
    out: dict[str, Any] = {}
    for key, val in info.items():
        if key.startswith("_") or key == "termination_reason":
            continue
        out[key] = float(val[j])
    if bool(info["_terminated"][j]):
        out["termination_reason"] = str(info["termination_reason"][j])
    return out


class RotorFLTEnv(gym.Env):
    r"""A hingeless helicopter rotor (Q elastic blades plus a finite-state wake) whose controls
    are the actions: reach and hold trim.

    ## Description

    The state is that of ``rotor_gym``: for each of the Q blades its modal displacements and
    modal velocities (flap, lag and torsion modes of an elastic cantilever, Hodges-Dowell
    equations), then the states of the inflow model (Peters-He finite-state wake by default).
    Time is the azimuth psi = Omega t in rad (one revolution = 2 pi). A step integrates
    ``rotor_gym.rhs`` over ``1 / steps_per_revolution`` of a revolution with the controls
    held (``numerics.steps_per_rev / steps_per_revolution`` Lawson-RK4 steps). The default
    configuration is the study baseline (Q = 3, sigma = 0.05, gamma = 5, 2-2-2 blade with first
    rotating frequencies flap 1.15, lag 0.7, torsion 5.0 per rev) with the Peters-He wake,
    M = 9 harmonics, S = 3 shape functions: 36 blade + 57 wake = 93 states.

    ## Action Space

    ``Box(-1, 1, (n_controls,), float32)``, by default the controls ``("collective",
    "lateral_cyclic", "longitudinal_cyclic")`` (``"shaft_tilt"`` may be added). Pitch
    theta = theta_0 + theta_1c cos psi + theta_1s sin psi (+ twist); shaft tilt alpha_s is
    positive forward. Actions outside [-1, 1] are clipped; non-finite ones raise ValueError.

    | Control               | absolute range (deg), action -1 .. +1 | increment: max per step |
    |-----------------------|---------------------------------------|-------------------------|
    | collective theta_0    | 0 .. 20                               | 0.5 deg                 |
    | lateral_cyclic theta_1c | -10 .. 10                           | 0.5 deg                 |
    | longitudinal_cyclic theta_1s | -10 .. 10                      | 0.5 deg                 |
    | shaft_tilt alpha_s    | -5 .. 15                              | 0.5 deg                 |

    ``action_mode="absolute"``: controls = centre + half-range x action. ``"increment"``:
    controls += 0.5 deg x action, clipped to the ranges. Controls not in the action are held:
    shaft tilt at ``flight.shaft_tilt`` of the configuration (0 by default).

    ## Observation Space

    ``Box(float32)`` with finite bounds. Every state is divided by its scale and clipped to
    +-10 (the env terminates before the clip is reached, see Episode End). For the default
    configuration (``env.observation_labels`` names every index of any configuration):

    | Index   | Observation (default configuration)                              | Scale     |
    |---------|------------------------------------------------------------------|-----------|
    | 0       | blade 1 flap1 modal displacement (by R, + up)                    | 0.05      |
    | 1       | blade 1 flap2 modal displacement (by R)                          | 0.05      |
    | 2       | blade 1 lag1 modal displacement (by R, + toward the leading edge) | 0.05     |
    | 3       | blade 1 lag2 modal displacement (by R)                           | 0.05      |
    | 4       | blade 1 torsion1 modal displacement (rad, + nose up)             | 0.05      |
    | 5       | blade 1 torsion2 modal displacement (rad)                        | 0.05      |
    | 6 - 11  | blade 1 modal velocities d/dpsi, same order as 0 - 5             | 0.05      |
    | 12 - 23 | blade 2 (azimuth psi + 2 pi / 3), same order as 0 - 11           | as 0 - 11 |
    | 24 - 35 | blade 3 (azimuth psi + 4 pi / 3), same order as 0 - 11           | as 0 - 11 |
    | 36 - 38 | wake alpha_1^0, alpha_3^0, alpha_5^0 (r = 0, by Omega R)         | 0.05      |
    | 39 - 65 | wake alpha_j^r (cosine), r = 1 .. 9, j = r + 1, r + 3, r + 5     | 0.05      |
    | 66 - 92 | wake beta_j^r (sine), r = 1 .. 9, j = r + 1, r + 3, r + 5        | 0.05      |
    | +2      | sin psi, cos psi of blade 1 (if steps_per_revolution > 1)        | 1         |
    | +6      | C_T, C_H, C_Y, C_Q, C_Mx, C_My of the last revolution (loads)    | 0.1 sigma |
    | +n_c    | controls, (control - centre) / half-range (observe_controls)     | 1         |
    | +2      | advance ratio mu, C_T/sigma target (observe_flight)              | 0.5, 0.1  |

    The optional entries follow in this order after the states. The mean induced inflow of
    the Peters-He wake is lambda_m = sqrt(3) alpha_1^0. Another blade model or wake changes
    the counts: blade k's block starts at 2 n_modes (k - 1), the wake at 2 n_modes Q.

    ``observe_controls`` defaults to True in increment mode (the controls are then part of
    the Markov state) and False in absolute mode. ``observe_flight`` (default False) is for
    training over sampled flight conditions. Hub loads are in shaft axes (x aft, y to the
    advancing side, z up), coefficients on rho (Omega R)^2 pi R^2 [R], averaged over the last
    revolution (over the steps since reset during the first one; at reset: instantaneous).

    ## Rewards

    With the trim errors e (coefficients / sigma): thrust C_T/sigma - target, roll moment
    C_Mx/sigma, pitch moment C_My/sigma, force balance
    (C_T sin alpha_s - C_H cos alpha_s - mu^2 f / 2)/sigma (all from the last-revolution loads),
    normalized by the scales 0.01, 0.002, 0.002, 0.002 and clipped to +-10:

        r = -sum_t w_t (e_t / s_t)^2 - w_action sum_i (du_i / d_i)^2,

    du the control change of the step and d_i the half-range (absolute) or the maximum
    increment (increment mode). Default weights 1 (the force balance only when shaft tilt is a
    control, else 0) and 0.01 for the action change; ``reward_weights`` overrides them by name
    (keys thrust, roll_moment, pitch_moment, force_balance, action_change). The reward lies in
    [-(sum w_t) 100 - 4 w_action n_controls, 0].

    ## Info

    ``error_<target>`` and ``reward_<term>`` for every target and term above;
    ``trim_residual`` = sqrt(sum of the squared normalized errors of the task's targets); hub
    loads ``CT, CH, CY, CQ, CMx, CMy``; ``<control>_deg`` for all four controls;
    ``advance_ratio``, ``thrust_level`` (the target); ``azimuth`` (rad); ``revolutions`` since
    reset; ``termination_reason`` when terminated.

    ## Starting State

    Undeflected blades and the wake states of the momentum inflow of the target thrust
    (``wake.guess(lambda_i)``), plus ``perturbation`` x scale x U(-1, 1) on every state (in
    observation units). Controls: the closed-form collective of
    ``rotor_gym.analysis.shooting.initial_guess`` (propulsive shaft tilt too if it is a control),
    zero cyclic. For ``wake.model = "uniform"`` the induced inflow is held at the momentum
    value of the target thrust and flight condition, set at every reset.

    ## Episode End

    Terminated when a state is not finite (``termination_reason = "non-finite state"``) or a
    state exceeds 10 scales (|modal displacement| > 0.5, |modal velocity| > 0.5, |wake state|
    > 0.5: ``"divergence"``). The observation and reward stay finite (non-finite states are
    observed as 0 or the clip value, non-finite errors count as the clip value); the loads
    and errors in ``info`` are then NaN, as the physics gave them. Truncated only by the time
    limit of the registration (``max_episode_steps = 200``; this class never truncates).

    ## Arguments

    ``gym.make("RotorFLT-v0", config=None, steps_per_revolution=1, controls=(...),
    action_mode="absolute", observe_loads=False, observe_controls=None, observe_flight=False,
    reward_weights=None, advance_ratio=None, thrust_level=None, perturbation=0.1,
    control_ranges_deg=None, render_mode=None)``

    * ``config``: a ``rotor_gym.Config``, a TOML path, or a dict of ``"section.key"``
      overrides applied on the env baseline (Peters-He M = 9, S = 3).
    * ``steps_per_revolution``: 1 (default; the step map is then the once-per-revolution
      Poincare map) to 4 Q, dividing ``numerics.steps_per_rev``.
    * ``advance_ratio``, ``thrust_level`` (C_T/sigma target): defaults of every reset, a
      number or a (low, high) range sampled with the env's generator; default: the
      configuration's ``flight.*``. Limits [0, 0.5] and [0.02, 0.25].
    * ``perturbation``: default initial perturbation, [0, 5].
    * ``control_ranges_deg``: ``{control: (low, high)}`` replacing entries of the ranges in the
      Actions table (deg, within +-30). The ranges above hold the random-action robustness
      counts of docs/env.md; the trim task of ``training`` widens the cyclic to +-15 deg, which
      the trim up to mu = 0.4 at C_T/sigma = 0.14 needs (longitudinal cyclic -10.8 deg on the
      light rotor, -12.4 deg on the baseline).

    ``reset(seed=..., options={"advance_ratio": 0.3 or (0.0, 0.4), "thrust_level": ...,
    "perturbation": 0.05})`` overrides them for that reset; other keys are refused.

    ## Rendering

    ``render_mode="rgb_array"``: the disk seen from above with the induced inflow of the wake
    states, the blades with their lag deflection (exaggerated) and tip flap, the spanwise flap
    and lag deflections, and the current trim errors (matplotlib, headless).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(self, config: Config | str | Path | Mapping | None = None,
                 render_mode: str | None = None, **options: Any) -> None:
        """Keywords as listed under Arguments; all but ``render_mode`` go to
        :class:`RotorFLTCore`, which validates them (an unknown one raises TypeError)."""
        self.render_mode = check_render_mode(render_mode)
        self.core = RotorFLTCore(1, config=config, **options)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.core.controls),), np.float32)
        self.observation_space = spaces.Box(self.core.obs_low, self.core.obs_high,
                                            dtype=np.float32)
        self._idx = np.array([0])
        self._has_reset = False

    # -- convenience views of the core
    @property
    def system(self) -> RotorSystem:
        """The ``rotor_gym`` rotor system (configured flight condition; the env's own advance
        ratio and held inflow are ``advance_ratio`` / ``uniform_inflow``)."""
        return self.core.system

    @property
    def config(self) -> Config:
        return self.core.config

    @property
    def observation_labels(self) -> tuple[str, ...]:
        """Name of every observation index."""
        return self.core.observation_labels

    @property
    def state(self) -> np.ndarray:
        """The current state (n_states,), unscaled (a copy)."""
        return self.core.x[0].copy()

    @property
    def controls(self) -> np.ndarray:
        """Current controls (theta_0, theta_1c, theta_1s, alpha_s) in rad (a copy)."""
        return self.core.u[0].copy()

    @property
    def advance_ratio(self) -> float:
        return float(self.core.mu[0])

    @property
    def thrust_level(self) -> float:
        """The C_T / sigma target of the episode."""
        return float(self.core.target[0])

    @property
    def uniform_inflow(self) -> float:
        """The held uniform induced inflow (used by ``wake.model = "uniform"``)."""
        return float(self.core.lam[0])

    @property
    def azimuth(self) -> float:
        return float(self.core.azimuth(self._idx)[0])

    def action_for_controls(self, controls: Sequence[float]) -> np.ndarray:
        """The action (float32) that sets the controls (4,) in rad, or comes closest in one
        step (increment mode, clipped ranges)."""
        return self.core.controls_to_action(self._idx, controls)[0].astype(np.float32)

    def set_state(self, state: np.ndarray, controls: Sequence[float] | None = None) -> None:
        """Put the rotor in ``state`` (and ``controls``, rad) at the current azimuth."""
        self.core.set_state(0, state, None if controls is None else np.asarray(controls))

    def step_map(self, states: np.ndarray, controls: Sequence[float] | None = None
                 ) -> np.ndarray:
        """One env step of the state with the current (or given) controls held, for a batch
        of states (B, n_states); the env is not changed."""
        return self.core.step_map(0, states, None if controls is None else np.asarray(controls))

    # -- Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        obs, info = self.core.reset(self._idx, [self.np_random], options)
        self._has_reset = True
        return obs[0], scalar_info(info, 0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._has_reset:              # as gymnasium's OrderEnforcing wrapper says it
            raise gym.error.ResetNeeded("Cannot call env.step() before calling env.reset()")
        a = np.asarray(action, dtype=float)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a!r}")
        obs, reward, terminated, info = self.core.step(self._idx, a[None, :])
        return obs[0], float(reward[0]), bool(terminated[0]), False, scalar_info(info, 0)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("RotorFLTEnv.render() called without render_mode; "
                            "use render_mode='rgb_array'")
            return None
        return self.core.render(0)

    def close(self) -> None:
        pass
