"""RotorFLT-v0 as pure functions over batched states (Gymnasium ``FuncEnv`` / gymnax style).

Every function takes the frozen :class:`~envs.params.RotorFLTParams` and a
:class:`~envs.state.RotorFLTState` of N rotors and returns values or a new state; none
changes its arguments. The single env (N = 1) and the vector env are shells over them
(:mod:`envs.rotor_flt`, :mod:`envs.vector`):

* :func:`initial`: N new rotors from N generators;
* :func:`transition`: one step of every rotor with its action (the one call of the compiled
  integrator ``rotor_gym.numerics.integrators.propagate_with_loads`` for the whole batch);
* :func:`observation`, :func:`reward`, :func:`terminal`, :func:`info`: what the env returns;
* :func:`step`, :func:`reset_where`: the compositions the shells call; :func:`reset_where` is
  the masked reset of both shells' ``reset`` and of the vector env's autoreset;
* :func:`step_map` (transition of copies of one rotor with other states), :func:`set_state`.

Shapes: N rotors, n_states states, n_c actuated controls; controls in rad, loads as
coefficients (shaft axes), errors in coefficient / sigma.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rotor_gym.analysis.shooting import propulsive_guess
from rotor_gym.model.system import CONTROL_NAMES, LOAD_NAMES, hub_loads, momentum_inflow
from rotor_gym.numerics.integrators import propagate_with_loads

from .params import (
    ADVANCE_RATIO_SCALE,
    OBS_CLIP,
    THRUST_LEVEL_SCALE,
    RotorFLTParams,
    parse_reset_options,
)
from .state import RotorFLTState
from .trim_task import ERROR_CLIP, ERROR_SCALES, TRIM_TARGETS, trim_errors

__all__ = ["initial", "transition", "advance", "observation", "reward", "terminal", "info",
           "step", "reset_where", "step_map", "set_state", "azimuth", "trim_errors_of",
           "normalized_errors", "controls_for_action", "action_for_controls",
           "truncated", "Step"]

#: What :func:`step` returns: next state, observations (N, obs_dim) float32, rewards (N,),
#: terminated (N,) bool, info arrays, trajectory (substeps + 1, N, n_states).
Step = tuple[RotorFLTState, np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray],
             np.ndarray]


def _sample(rng: np.random.Generator, spec: float | tuple[float, float]) -> float:
    return float(rng.uniform(spec[0], spec[1])) if isinstance(spec, tuple) else float(spec)


def azimuth(params: RotorFLTParams, state: RotorFLTState) -> np.ndarray:
    """Azimuth of blade 1 (N,), rad in [0, 2 pi)."""
    return state.phase * (2.0 * np.pi / params.steps_per_revolution)


def _instantaneous_loads(params: RotorFLTParams, state: RotorFLTState) -> np.ndarray:
    with np.errstate(all="ignore"):
        return hub_loads(azimuth(params, state), state.x, state.u, state.system).as_array()


# ---------------------------------------------------------------------- initial state
def initial(params: RotorFLTParams, rngs: Sequence[np.random.Generator],
            options: Mapping[str, Any] | None = None) -> RotorFLTState:
    """``len(rngs)`` rotors at reset, drawing from one generator each, in order: advance
    ratio if a range, thrust level if a range, then the state perturbation (n_states,).

    Undeflected blades, the wake states of the momentum inflow of the target thrust, plus
    perturbation x ``state_scale`` x U(-1, 1); the closed-form collective of
    :func:`rotor_gym.analysis.shooting.propulsive_guess`, zero cyclic; the load average
    restarts from the instantaneous loads. ``options``: see
    :func:`envs.params.parse_reset_options`.
    """
    spec = parse_reset_options(params, options)
    cfg, sysm = params.config, params.system
    n, ns = len(rngs), sysm.n_states
    x, u = np.zeros((n, ns)), np.zeros((n, 4))
    mu, target, lam = np.zeros(n), np.zeros(n), np.zeros(n)
    for j, rng in enumerate(rngs):
        mu[j] = m = _sample(rng, spec["advance_ratio"])
        target[j] = t = _sample(rng, spec["thrust_level"])
        noise = rng.uniform(-1.0, 1.0, ns)
        u0, _ = propulsive_guess(cfg.replace({"flight.advance_ratio": m,
                                              "flight.thrust_level": t}))
        if "shaft_tilt" not in params.controls:
            u0[3] = cfg.flight.shaft_tilt
        u[j] = np.clip(u0, params.control_low, params.control_high)
        lam[j] = momentum_inflow(cfg.rotor.solidity * t, m, float(u[j, 3]))
        x[j, sysm.n_blade_states:] = sysm.wake.guess(lam[j])
        x[j] += spec["perturbation"] * params.state_scale * noise
    k = params.steps_per_revolution
    state = RotorFLTState(
        x=x, u=u, phase=np.zeros(n, dtype=np.int64), ring=np.zeros((n, k, 6)),
        ring_count=np.zeros(n, dtype=np.int64), loads=np.zeros((n, 6)),
        steps=np.zeros(n, dtype=np.int64), advance_ratio=mu, thrust_level=target,
        uniform_inflow=lam, system=sysm).with_flight(sysm)
    return state.replace(loads=_instantaneous_loads(params, state))


def set_state(params: RotorFLTParams, state: RotorFLTState, i: int, x: np.ndarray,
              controls: np.ndarray | None = None) -> RotorFLTState:
    """Rotor ``i`` put in ``x`` (n_states,) (and ``controls`` (4,) rad) at its azimuth; its
    load average restarts from the instantaneous loads there."""
    x = np.asarray(x, dtype=float)
    if x.shape != (params.system.n_states,):
        raise ValueError(f"state must have shape ({params.system.n_states},), got {x.shape}")
    one = state.take([i], params.system).replace(x=x[None, :], ring=np.zeros_like(
        state.ring[:1]), ring_count=np.zeros(1, dtype=np.int64))
    if controls is not None:
        controls = np.asarray(controls, dtype=float)
        if controls.shape != (4,) or not np.all(np.isfinite(controls)):
            raise ValueError(f"controls must be 4 finite angles in rad, got {controls!r}")
        one = one.replace(u=controls[None, :])
    one = one.replace(loads=_instantaneous_loads(params, one))
    return state.put([i], one, params.system)


# ---------------------------------------------------------------------- actions
def controls_for_action(params: RotorFLTParams, state: RotorFLTState, actions: np.ndarray
                        ) -> np.ndarray:
    """Controls (N, 4) in rad after the actions (N, n_c) (clipped to [-1, 1])."""
    a = np.clip(np.asarray(actions, dtype=float), -1.0, 1.0)
    u = state.u.copy()
    ci = params.control_index
    if params.action_mode == "absolute":
        u[:, ci] = params.control_center[ci] + params.control_half[ci] * a
    else:
        u[:, ci] = np.clip(u[:, ci] + params.max_increment * a, params.control_low[ci],
                           params.control_high[ci])
    return u


def action_for_controls(params: RotorFLTParams, state: RotorFLTState, controls: np.ndarray
                        ) -> np.ndarray:
    """The actions (N, n_c) that bring the controls closest to ``controls`` ((N, 4) or (4,),
    rad) in one step."""
    ci = params.control_index
    want = np.broadcast_to(np.asarray(controls, dtype=float), (state.n_envs, 4))[:, ci]
    if params.action_mode == "absolute":
        a = (want - params.control_center[ci]) / params.control_half[ci]
    else:
        a = (want - state.u[:, ci]) / params.max_increment
    return np.clip(a, -1.0, 1.0)


# ---------------------------------------------------------------------- transition
def advance(params: RotorFLTParams, state: RotorFLTState, controls: np.ndarray
            ) -> tuple[RotorFLTState, np.ndarray]:
    """One step of every rotor with ``controls`` (N, 4) rad held: the next state and the
    trajectory (substeps + 1, N, n_states) of the integrator's samples."""
    with np.errstate(all="ignore"):
        traj, step_loads = propagate_with_loads(state.system, state.x, controls,
                                                azimuth(params, state), params.substeps)
    k, slot = params.steps_per_revolution, state.phase
    ring = state.ring.copy()
    ring[np.arange(state.n_envs), slot] = step_loads
    count = np.minimum(state.ring_count + 1, k)
    return state.replace(x=traj[-1], u=controls, phase=(slot + 1) % k, ring=ring,
                         ring_count=count, loads=ring.sum(axis=1) / count[:, None],
                         steps=state.steps + 1), traj


def transition(params: RotorFLTParams, state: RotorFLTState, actions: np.ndarray
               ) -> tuple[RotorFLTState, np.ndarray]:
    """One env step of every rotor: actions (N, n_c), finite, mapped onto the controls, then
    :func:`advance`. Returns the next state and the trajectory."""
    return advance(params, state, controls_for_action(params, state, actions))


def step_map(params: RotorFLTParams, state: RotorFLTState, i: int, x: np.ndarray,
             controls: np.ndarray | None = None) -> np.ndarray:
    """The states (B, n_states) after one env step of rotor ``i`` (its flight condition,
    azimuth and controls, or ``controls`` (4,) rad) from the states ``x`` (B, n_states):
    :func:`advance` of B copies of the rotor with ``x`` in place of its state. With one step
    per revolution its Jacobian at the periodic state is the Floquet transition matrix."""
    x = np.atleast_2d(np.asarray(x))
    copies = state.take(np.full(x.shape[0], i), params.system).replace(x=x)
    u = copies.u if controls is None else np.tile(np.asarray(controls, float), (x.shape[0], 1))
    return advance(params, copies, u)[0].x


# ---------------------------------------------------------------------- outputs
def trim_errors_of(params: RotorFLTParams, state: RotorFLTState) -> np.ndarray:
    """Trim errors (N, 4) of the revolution-mean loads, order TRIM_TARGETS
    (:func:`rotor_gym.analysis.shooting.trim_errors`)."""
    cfg = params.config
    with np.errstate(all="ignore"):
        return trim_errors(state.loads, state.thrust_level, state.advance_ratio, state.u[:, 3],
                           cfg.rotor.solidity, cfg.flight.flat_plate_area)


_SCALES = np.array([ERROR_SCALES[t] for t in TRIM_TARGETS])


def normalized_errors(errors: np.ndarray) -> np.ndarray:
    """Trim errors (N, 4) divided by :data:`ERROR_SCALES`, clipped to +-ERROR_CLIP (non-finite
    errors count as the clip value)."""
    with np.errstate(all="ignore"):
        norm = errors / _SCALES
    norm = np.where(np.isfinite(norm), norm, ERROR_CLIP)
    return np.clip(norm, -ERROR_CLIP, ERROR_CLIP)


def reward(params: RotorFLTParams, state: RotorFLTState, next_state: RotorFLTState,
           errors: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Rewards (N,) of the step from ``state`` to ``next_state`` and their terms by name:
    -w_t (e_t / s_t)^2 per trim target, -w_action sum (du / d)^2 for the control change.
    ``errors``: :func:`trim_errors_of` ``next_state`` when the caller has them already."""
    ci = params.control_index
    du = (next_state.u[:, ci] - state.u[:, ci]) / params.action_scale
    if errors is None:
        errors = trim_errors_of(params, next_state)
    norm = normalized_errors(errors)
    w = params.reward_weights
    terms = {t: -w[t] * norm[:, j] ** 2 for j, t in enumerate(TRIM_TARGETS)}
    terms["action_change"] = -w["action_change"] * np.sum(du ** 2, axis=1)
    return sum(terms.values()), terms


def terminal(params: RotorFLTParams, state: RotorFLTState) -> tuple[np.ndarray, np.ndarray]:
    """Terminated flags (N,) and reasons (N,) object: ``"non-finite state"`` (a state or a
    load not finite), ``"divergence"`` (a state beyond ``state_limit``), else ``""``."""
    finite = np.all(np.isfinite(state.x), axis=1) & np.all(np.isfinite(state.loads), axis=1)
    with np.errstate(invalid="ignore"):
        diverged = np.any(np.abs(state.x) > params.state_limit, axis=1) & finite
    reason = np.full(state.n_envs, "", dtype=object)
    reason[diverged] = "divergence"
    reason[~finite] = "non-finite state"
    return ~finite | diverged, reason


def truncated(state: RotorFLTState, max_episode_steps: int | None) -> np.ndarray:
    """The time limit: (N,) True where ``max_episode_steps`` steps have passed since reset."""
    if max_episode_steps is None:
        return np.zeros(state.n_envs, dtype=bool)
    return state.steps >= max_episode_steps


def observation(params: RotorFLTParams, state: RotorFLTState) -> np.ndarray:
    """Observations (N, obs_dim), float32, finite and inside the bounds (layout:
    ``params.observation_labels``)."""
    with np.errstate(all="ignore"):
        parts = [np.nan_to_num(state.x / params.state_scale, nan=0.0, posinf=OBS_CLIP,
                               neginf=-OBS_CLIP)]
        if params.steps_per_revolution > 1:
            az = azimuth(params, state)
            parts.append(np.stack([np.sin(az), np.cos(az)], axis=1))
        if params.observe_loads:
            parts.append(np.nan_to_num(state.loads / params.load_scale, nan=0.0,
                                       posinf=OBS_CLIP, neginf=-OBS_CLIP))
        if params.observe_controls:
            ci = params.control_index
            parts.append((state.u[:, ci] - params.control_center[ci]) / params.control_half[ci])
        if params.observe_flight:
            parts.append(np.stack([state.advance_ratio / ADVANCE_RATIO_SCALE,
                                   state.thrust_level / THRUST_LEVEL_SCALE], axis=1))
    obs = np.concatenate(parts, axis=1).astype(np.float32)
    return np.clip(obs, params.obs_low, params.obs_high)


def info(params: RotorFLTParams, state: RotorFLTState, terms: Mapping[str, np.ndarray],
         terminated: np.ndarray, reason: np.ndarray, errors: np.ndarray | None = None
         ) -> dict[str, np.ndarray]:
    """The info arrays (N,) of the rotors in ``state`` (keys: docs/env.md, Task and reward;
    ``_terminated`` and ``termination_reason`` for the shells). ``errors``: as in
    :func:`reward`."""
    if errors is None:
        errors = trim_errors_of(params, state)
    out: dict[str, np.ndarray] = {}
    for j, t in enumerate(TRIM_TARGETS):
        out[f"error_{t}"] = errors[:, j].copy()
    for t, v in terms.items():
        out[f"reward_{t}"] = np.asarray(v, dtype=float).copy()
    norm = normalized_errors(errors)[:, :len(params.trim_targets)]
    out["trim_residual"] = np.sqrt(np.sum(norm ** 2, axis=1))
    for j, name in enumerate(LOAD_NAMES):
        out[name] = state.loads[:, j].copy()
    for j, name in enumerate(CONTROL_NAMES):
        out[f"{name}_deg"] = np.degrees(state.u[:, j])
    out["advance_ratio"] = state.advance_ratio.copy()
    out["thrust_level"] = state.thrust_level.copy()
    out["azimuth"] = azimuth(params, state)
    out["revolutions"] = state.steps / params.steps_per_revolution
    out["_terminated"] = terminated.copy()
    out["termination_reason"] = reason
    return out


# ---------------------------------------------------------------------- compositions
def step(params: RotorFLTParams, state: RotorFLTState, actions: np.ndarray) -> Step:
    """:func:`transition` and everything the env returns of it (see :data:`Step`)."""
    nxt, traj = transition(params, state, actions)
    errors = trim_errors_of(params, nxt)            # once, for the reward and the info
    rew, terms = reward(params, state, nxt, errors)
    term, reason = terminal(params, nxt)
    return (nxt, observation(params, nxt), rew, term,
            info(params, nxt, terms, term, reason, errors), traj)


def reset_where(params: RotorFLTParams, state: RotorFLTState | None, mask: np.ndarray,
                rngs: Sequence[np.random.Generator], options: Mapping[str, Any] | None = None
                ) -> tuple[RotorFLTState, np.ndarray, dict[str, np.ndarray]]:
    """``state`` with the rotors of ``mask`` (N,) bool reset by :func:`initial` (one generator
    per True entry, in order; ``state`` None: all N = len(mask) rotors are new). Returns the
    new state and the observations (n_reset, obs_dim) and info arrays (n_reset,) of the reset
    rotors (reward terms 0 for the action change, not terminated)."""
    fresh = initial(params, rngs, options)
    _, terms = reward(params, fresh, fresh)
    n = fresh.n_envs
    out = info(params, fresh, terms, np.zeros(n, dtype=bool), np.full(n, "", dtype=object))
    whole = state is None or bool(np.all(mask))
    new = fresh if whole else state.put(np.flatnonzero(mask), fresh, params.system)
    return new, observation(params, fresh), out
