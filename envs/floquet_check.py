"""``floquet_check(env)``: is the equilibrium the agent has reached trimmed, and how stable is it?

For the env's current controls and flight condition it finds the periodic response with those
controls held (``rotor_gym.trim(..., mode="wind-tunnel", controls=...)``), measures how far
the env's current state is from that periodic orbit at the env's azimuth, evaluates the trim
errors of the periodic response with the env's definitions, and runs the Floquet analysis of
all blade and wake states about it (``rotor_gym.analysis.stability.floquet``).

Uniform inflow model: the periodic response is found with the induced inflow held where the
env holds it (momentum theory at the TARGET thrust), so it is the orbit the env's own dynamics
has; ``uniform_inflow`` of the result gives (env's held value, value used by the trim), which
are equal. At a trimmed state that value is also the momentum inflow of the actual thrust.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotor_gym import build_rotor
from rotor_gym.analysis.shooting import TrimError, TrimResult, trim
from rotor_gym.analysis.stability import FloquetResult, floquet
from rotor_gym.model.system import CONTROL_NAMES
from rotor_gym.numerics.integrators import propagate

from .functional import azimuth
from .rotor_flt import ERROR_SCALES, TRIM_TARGETS, RotorFLTCore, trim_errors

__all__ = ["FloquetCheckResult", "floquet_check", "core_of"]


@dataclass(frozen=True)
class FloquetCheckResult:
    """Result of :func:`floquet_check`.

    ``controls_deg`` the env's controls; ``advance_ratio``, ``thrust_level`` (target);
    ``converged`` whether the periodic response was found (``message`` otherwise);
    ``state_distance`` max |x - x_periodic| / scale over all states (observation units) and
    ``state_distance_relative`` ||x - x_periodic|| / ||x_periodic|| at the env's azimuth;
    ``trim_errors`` of the periodic response (coefficients / sigma, as the env's info) and
    ``trim_residual`` (normalized, as the env's info); ``trimmed`` = trim_residual <=
    ``tolerance``; ``at_equilibrium`` = state_distance <= ``state_tolerance``; ``stable`` all
    Floquet real parts < 0; ``least_damped`` the mode with the largest real part; ``modes`` the
    Floquet table (dicts: mode, dof, kind, real_part per rad of azimuth (per rev), frequency
    per rev in the fixed frame, damping_ratio); ``uniform_inflow`` (env's held value, trim's).
    ``trim`` and ``floquet`` are the full ``rotor_gym`` results.
    """

    controls_deg: dict[str, float]
    advance_ratio: float
    thrust_level: float
    converged: bool
    message: str
    state_distance: float
    state_distance_relative: float
    trim_errors: dict[str, float]
    trim_residual: float
    trimmed: bool
    at_equilibrium: bool
    stable: bool
    least_damped: str
    modes: tuple[dict[str, Any], ...]
    uniform_inflow: tuple[float, float]
    trim: TrimResult | None = field(default=None, repr=False, compare=False)
    floquet: FloquetResult | None = field(default=None, repr=False, compare=False)

    def table(self) -> list[dict[str, Any]]:
        """The Floquet modes table (one dict per mode)."""
        return [dict(m) for m in self.modes]

    def mode(self, name: str) -> dict[str, Any]:
        for m in self.modes:
            if m["mode"] == name:
                return dict(m)
        raise KeyError(f"no mode {name!r}; modes are {', '.join(m['mode'] for m in self.modes)}")

    def as_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready) of everything but the full results."""
        return {"controls_deg": dict(self.controls_deg), "advance_ratio": self.advance_ratio,
                "thrust_level": self.thrust_level, "converged": self.converged,
                "message": self.message, "state_distance": self.state_distance,
                "state_distance_relative": self.state_distance_relative,
                "trim_errors": dict(self.trim_errors), "trim_residual": self.trim_residual,
                "trimmed": self.trimmed, "at_equilibrium": self.at_equilibrium,
                "stable": self.stable, "least_damped": self.least_damped,
                "uniform_inflow": list(self.uniform_inflow), "modes": self.table()}

    def summary(self, max_modes: int = 8) -> str:
        """A few lines of text: the verdict, the trim errors and the least damped modes."""
        if not self.converged:
            return f"Floquet check: no periodic response found ({self.message})"
        lines = [
            f"Floquet check at mu = {self.advance_ratio:.3f}, CT/sigma target "
            f"{self.thrust_level:.3f}, controls (deg) "
            + ", ".join(f"{k} {v:.3f}" for k, v in self.controls_deg.items()),
            "  periodic response: trim errors " + ", ".join(
                f"{k} {v:+.2e}" for k, v in self.trim_errors.items())
            + f"; trimmed: {self.trimmed} (residual {self.trim_residual:.3f})",
            f"  env state vs periodic orbit: max {self.state_distance:.2e} (observation "
            f"units), relative {self.state_distance_relative:.2e}; at equilibrium: "
            f"{self.at_equilibrium}",
            f"  stable: {self.stable}; least damped: {self.least_damped}"]
        rows = sorted((m for m in self.modes if m["dof"] != "wake"),
                      key=lambda m: -m["real_part"])[:max_modes]
        lines.append("  mode                  real part/rev  frequency/rev  damping ratio")
        for m in rows:
            lines.append(f"  {m['mode']:<22s}{m['real_part']:>+13.5f}{m['frequency']:>15.4f}"
                         f"{m['damping_ratio']:>15.5f}")
        return "\n".join(lines)


def core_of(env: Any) -> tuple[RotorFLTCore, int]:
    """The :class:`RotorFLTCore` behind a (wrapped) single env, a vector env or the SB3
    adapter, and the number of rotors it has."""
    for _ in range(64):
        core = getattr(getattr(env, "unwrapped", env), "core", None)
        if isinstance(core, RotorFLTCore):
            return core, core.n_envs
        nxt = getattr(env, "venv", None) or getattr(env, "env", None)
        if nxt is None:
            break
        env = nxt
    raise TypeError(f"{env!r} is not a RotorFLT-v0 environment")


def floquet_check(env: Any, index: int = 0, tolerance: float = 0.1,
                  state_tolerance: float = 0.05) -> FloquetCheckResult:
    """Trim and Floquet check of the env's current controls, flight condition and state.

    Parameters
    ----------
    env : a RotorFLT-v0 env (wrapped or not) or a :class:`~envs.vector.RotorFLTVectorEnv`.
    index : the sub-env of a vector env.
    tolerance : ``trimmed`` when the normalized trim residual (the env's ``trim_residual``)
        of the periodic response is at most this.
    state_tolerance : ``at_equilibrium`` when every state is within this many observation
        units of the periodic orbit.
    """
    core, _ = core_of(env)
    if not 0 <= index < core.n_envs:
        raise ValueError(f"index must be in [0, {core.n_envs}), got {index}")
    if core.state is None:
        raise ValueError("floquet_check needs an env that has been reset")
    params, one = core.params, core.state.take([int(index)], core.params.system)
    u = one.u[0].copy()
    mu, target = float(one.advance_ratio[0]), float(one.thrust_level[0])
    lam_env = float(one.uniform_inflow[0])
    ctrl = dict(zip(CONTROL_NAMES, u.tolist(), strict=True))
    case = params.config.replace({"flight.advance_ratio": mu, "flight.thrust_level": target,
                                  **{f"flight.{k}": v for k, v in ctrl.items()}})
    sysm = build_rotor(case)
    controls_deg = {k: float(np.degrees(v)) for k, v in ctrl.items()}
    x = one.x[0].copy()
    # starting guess: the env's state carried to the next psi = 0 with the controls held
    k = params.steps_per_revolution
    remaining = (k - int(one.phase[0])) % k
    guess = x
    if np.all(np.isfinite(x)) and remaining:
        with np.errstate(all="ignore"):
            guess = propagate(one.system, one.x, one.u, azimuth(params, one),
                              remaining * params.substeps)[0]
    # the uniform model's induced inflow is held as the env holds it
    held = lam_env if case.wake.model == "uniform" else None
    tr = None
    message = ""
    for x0 in ((guess if np.all(np.isfinite(guess)) else None), None):
        try:
            tr = trim(sysm, mode="wind-tunnel", x0=x0, controls=u, uniform_inflow=held)
            break
        except TrimError as err:
            message = str(err)
    if tr is None:
        return FloquetCheckResult(
            controls_deg=controls_deg, advance_ratio=mu, thrust_level=target, converged=False,
            message=message, state_distance=float("inf"), state_distance_relative=float("inf"),
            trim_errors={}, trim_residual=float("inf"), trimmed=False, at_equilibrium=False,
            stable=False, least_damped="", modes=(),
            uniform_inflow=(lam_env, float("nan")))
    # distance to the periodic orbit at the env's azimuth (grid sample of the trim history)
    j = int(one.phase[0]) * params.substeps
    xp = tr.history.x[j, 0, :]
    with np.errstate(all="ignore"):
        dist = float(np.max(np.abs(x - xp) / params.state_scale))
        rel = float(np.linalg.norm(x - xp) / max(np.linalg.norm(xp), 1e-300))
    if not np.isfinite(dist):
        dist = rel = float("inf")
    loads = np.array([[tr.loads[k] for k in ("CT", "CH", "CY", "CQ", "CMx", "CMy")]])
    err = trim_errors(loads, np.array([target]), np.array([mu]), np.array([u[3]]),
                      case.rotor.solidity, case.flight.flat_plate_area)[0]
    errors = {t: float(err[k]) for k, t in enumerate(TRIM_TARGETS)}
    norm = [errors[t] / ERROR_SCALES[t] for t in params.trim_targets]
    residual = float(np.sqrt(np.sum(np.square(norm))))
    fl = floquet(tr)
    table = tuple(fl.table())
    worst = max(fl.modes, key=lambda m: m.real_part)
    return FloquetCheckResult(
        controls_deg=controls_deg, advance_ratio=mu, thrust_level=target, converged=True,
        message=f"wind-tunnel trim converged in {tr.iterations} iterations "
                f"(residual {tr.residual_norm:.1e})",
        state_distance=dist, state_distance_relative=rel, trim_errors=errors,
        trim_residual=residual, trimmed=residual <= tolerance,
        at_equilibrium=dist <= state_tolerance,
        stable=all(m.real_part < 0 for m in fl.modes), least_damped=worst.name, modes=table,
        uniform_inflow=(lam_env, float(tr.uniform_inflow)), trim=tr, floquet=fl)
