"""Trim by periodic shooting with a damped Newton method.

Unknowns z = (x(0), controls, [lambda_i]): the periodic initial state at psi = 0, the trim
controls (propulsive mode: theta_0, theta_1c, theta_1s, alpha_s; wind-tunnel mode: none) and,
for the uniform (momentum) inflow model, the induced inflow lambda_i. Residual R(z):

* periodicity over one blade passage: P x(2 pi / Q) - x(0) = 0, P the cyclic blade
  permutation (blade k at 2 pi / Q takes the place of blade k + 1 at 0; wake states unchanged).
  With Q identical blades this is equivalent to x(2 pi) = x(0) and Q times cheaper. The
  integrator's step count is a multiple of Q (RotorSystem.steps_per_rev rounds
  numerics.steps_per_rev up), so the blade passage is always whole steps.
* propulsive trim targets, with the hub loads averaged over the period (shaft axes, see
  rotor.HubLoads), each divided by sigma:
  C_T / sigma - thrust_level = 0;
  (C_T sin alpha_s - C_H cos alpha_s - mu^2 (f / pi R^2) / 2) / sigma = 0  (propulsive force
  along the flight path balances the parasite drag; flight path = -x rotated by alpha_s);
  C_Mx / sigma = 0; C_My / sigma = 0  (zero hub roll and pitch moments).
  In hover (mu = 0) the shaft tilt has no aerodynamic effect (lambda_f = mu tan alpha_s = 0)
  and the force balance holds by symmetry: alpha_s is held at its given value and that
  equation is dropped (otherwise the Jacobian is singular at zero thrust).
* uniform inflow, momentum theory in the form that stays smooth at lambda = 0:
  (2 lambda_i sqrt(mu^2 + lambda^2) - C_T) / (2 V_ref) = 0, V_ref = sqrt(mu^2 + lambda_ref^2)
  a fixed scale (lambda_ref the momentum inflow of the target thrust, at least 0.01), so
  that near the solution it reads lambda_i - C_T / (2 sqrt(mu^2 + lambda^2)). The textbook
  form divides by |lambda|, which jumps at zero thrust in hover and stalls Newton there.

Newton on R(z) = 0, J the exact Jacobian of R by complex-step differentiation through the
integrator (all columns in one batch; the cost of a trim is mostly these), chord steps with
the last J in between. trim.method:

* "line-search" (default): the full Newton step, shortened by backtracking until |R|_2 falls
  (Armijo); a trial point whose residual is not finite is rejected like one that does not
  reduce |R|. J is re-evaluated when a step cuts |R| by less than the factor 0.65, or when
  the reused one gives no acceptable step, and corrected by Broyden's rank-one update in
  between. If even the exact J gives no descent, or |R| falls by less than 1 % in 5
  iterations, |R| has a local minimum that is not a trim: TrimError says so (at the corners of
  the envelope where that happens there is no trim; benchmarks/trim_limits.py).
* "fixed": the study's z <- z - d J^-1 R with the fixed factor d = trim.newton_damping (0.7),
  J re-evaluated only when the residual stops falling at the damped-Newton rate 1 - d/2.

The cold start (trim.initial_guess, see initial_guess) is "zero-flapping" by default, the
cyclic that cancels the first-harmonic flapping; "zero-cyclic" is the start before it, and
with "fixed" reproduces that iteration exactly. Converged when |R|_2 < trim.tolerance;
otherwise TrimError, which says why (no convergence, a singular Jacobian, a non-finite
residual, or no descent, with the iteration) and carries the history.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rotor_gym.config import Config
from rotor_gym.model import compile_ahead
from rotor_gym.model.system import HubLoads, RotorSystem, momentum_inflow
from rotor_gym.numerics.derivatives import jacobian
from rotor_gym.numerics.integrators import (
    TimeHistory,
    as_system,
    mean_hub_loads,
    propagate,
    propagate_with_loads,
    simulate,
)
from rotor_gym.parallel import blas_single_thread

__all__ = ["TrimError", "TrimResult", "trim", "system_to_trim", "shooting_steps",
           "blade_permutation", "initial_guess", "propulsive_guess", "shooting_problem",
           "mean_hub_loads", "trim_errors", "TRIM_ERRORS"]


class TrimError(RuntimeError):
    """Trim did not converge. ``residual_history`` holds |R| per iteration, ``last`` the
    last iterate (state, controls)."""

    def __init__(self, message: str, residual_history: list[float], last: dict):
        h = list(residual_history)
        shown = h if len(h) <= 8 else h[:4] + [None] + h[-3:]
        text = ", ".join("..." if r is None else f"{r:.3e}" for r in shown)
        super().__init__(f"{message}; |R| over {len(h)} evaluations: {text}")
        self.residual_history = h
        self.last = last


@dataclass(frozen=True)
class TrimResult:
    """A trimmed (periodic) rotor.

    controls (theta_0, theta_1c, theta_1s, alpha_s) in rad and ``controls_deg``; ``state`` the
    periodic state at psi = 0; ``uniform_inflow`` the held lambda_i (uniform model);
    ``loads`` the hub loads averaged over a revolution (:class:`HubLoads` of floats);
    ``history`` one revolution of the periodic response; ``residual_norm``, ``iterations``,
    ``residual_history``, ``jacobian_condition`` (2-norm condition number of the last Newton
    Jacobian) and ``jacobian_evaluations`` (exact complex-step Jacobians computed).
    """

    mode: str
    controls: np.ndarray
    state: np.ndarray
    uniform_inflow: float
    loads: HubLoads
    history: TimeHistory
    residual_norm: float
    iterations: int
    residual_history: tuple
    jacobian_condition: float
    system: RotorSystem
    jacobian_evaluations: int = 0

    @property
    def controls_deg(self) -> np.ndarray:
        return np.degrees(self.controls)

    @property
    def config(self) -> Config:
        return self.system.config

    def summary(self) -> dict:
        names = ("collective", "lateral_cyclic", "longitudinal_cyclic", "shaft_tilt")
        return {"mode": self.mode,
                "controls_deg": dict(zip(names, self.controls_deg.tolist())),
                "controls_rad": dict(zip(names, self.controls.tolist())),
                "loads": dict(self.loads), "residual_norm": self.residual_norm,
                "iterations": self.iterations, "residual_history": list(self.residual_history),
                "jacobian_condition": self.jacobian_condition,
                "jacobian_evaluations": self.jacobian_evaluations,
                "uniform_inflow": self.uniform_inflow}


def shooting_steps(sysm: RotorSystem) -> tuple[int, bool]:
    """(integrator steps of the shooting period, whether the blade permutation applies)."""
    spr, q = sysm.steps_per_rev, sysm.n_blades
    return (spr // q, True) if spr % q == 0 else (spr, False)


def blade_permutation(x: np.ndarray, sysm: RotorSystem, shift: int = 1) -> np.ndarray:
    """Relabel blades: blade k's state becomes blade k + shift's (wake states unchanged)."""
    nb = sysm.n_blade_states
    blades = x[..., :nb].reshape(x.shape[:-1] + (sysm.n_blades, -1))
    rolled = np.roll(blades, shift, axis=-2).reshape(x.shape[:-1] + (nb,))
    return np.concatenate([rolled, x[..., nb:]], axis=-1)


def initial_guess(sysm: RotorSystem, mode: str, cyclic: bool = False) -> tuple[np.ndarray, float]:
    """Controls and lambda_i from uniform-inflow closed forms (rigid blade, linear aero):
    :func:`propulsive_guess` of the system's configuration in propulsive mode; the configured
    controls and the system's held inflow in wind-tunnel mode."""
    if mode == "propulsive":
        return propulsive_guess(sysm.config, cyclic)
    return np.array(sysm.config.flight.controls, dtype=float), float(sysm.uniform_inflow)


def propulsive_guess(cfg: Config, cyclic: bool = False) -> tuple[np.ndarray, float]:
    """Controls (4,) in rad and lambda_i of the propulsive trim from uniform-inflow closed forms
    (rigid blade, linear aero), at the configuration's flight condition.

    alpha_s from the force balance with C_H / sigma ~ mu Cd0 / 4. cyclic=False (the study's
    start, and the environments'): zero cyclic and the collective of
    C_T/sigma = (a/2)[theta_0 (1/3 + mu^2/2) + theta_tw (1 + mu^2)/4 - lambda/2].
    cyclic=True: the cyclic that makes the first-harmonic flapping vanish (zero hub moment),
    theta_1s = -mu (8/3 theta_0 + 2 theta_tw - 2 lambda) / (1 + 3/2 mu^2) and
    theta_1c = (4/3) mu beta_0 / (1 + mu^2/4), beta_0 the coning of a blade of flap frequency
    nu, solved with the collective of the thrust expression with its mu theta_1s / 2 term."""
    fl, rc = cfg.flight, cfg.rotor
    mu, ct = fl.advance_ratio, rc.solidity * fl.thrust_level
    u = np.array(fl.controls, dtype=float)
    ch = rc.solidity * mu * rc.drag_coefficient / 4
    u[3] = np.arctan((0.5 * mu * mu * fl.flat_plate_area + ch) / max(ct, 1e-6)) \
        if mu > 0 else 0.0
    lam_i = momentum_inflow(ct, mu, u[3])
    lam = mu * np.tan(u[3]) + lam_i
    tw, mu2 = rc.twist, mu * mu
    rhs0 = 2 * fl.thrust_level / rc.lift_slope + lam / 2 - tw * (1 + mu2) / 4
    if not cyclic:
        u[0] = rhs0 / (1 / 3 + mu2 / 2)
        u[1] = u[2] = 0.0
    else:
        # theta_1s = a0 + a1 theta_0 (zero 1s flapping) in the thrust expression
        d = 1 + 1.5 * mu2
        a0, a1 = -mu * (2 * tw - 2 * lam) / d, -mu * (8 / 3) / d
        u[0] = (rhs0 - mu * a0 / 2) / (1 / 3 + mu2 / 2 + mu * a1 / 2)
        u[2] = a0 + a1 * u[0]
        nu2 = cfg.blade.flap_frequency ** 2
        beta0 = rc.lock_number / nu2 * (u[0] * (1 + mu2) / 8 + tw * (1 / 10 + mu2 / 12)
                                        + mu * u[2] / 6 - lam / 6)
        u[1] = (4 / 3) * mu * beta0 / (1 + mu2 / 4)
    return u, lam_i


#: The trim errors of :func:`trim_errors`, in the order of its columns.
TRIM_ERRORS = ("thrust", "roll_moment", "pitch_moment", "force_balance")


def trim_errors(loads: np.ndarray, thrust_level: Any, advance_ratio: Any, shaft_tilt: Any,
                solidity: float, flat_plate_area: float) -> np.ndarray:
    """The propulsive-trim errors of revolution-mean hub loads, each divided by sigma.

    Parameters
    ----------
    loads : (B, 6) hub load coefficients in the order CT, CH, CY, CQ, CMx, CMy (real or
        complex: the trim's complex-step Jacobian goes through here).
    thrust_level : C_T/sigma target, a number or (B,).
    advance_ratio : mu, a number or (B,).
    shaft_tilt : alpha_s in rad (positive forward), a number or (B,).
    solidity, flat_plate_area : sigma and f / (pi R^2).

    Returns
    -------
    (B, 4) in the order of :data:`TRIM_ERRORS`: C_T/sigma - target, C_Mx/sigma, C_My/sigma
    and the force balance (C_T sin alpha_s - C_H cos alpha_s - mu^2 f / 2) / sigma (the
    propulsive force along the flight path against the parasite drag). :func:`trim` drives
    them (the force balance only when alpha_s is an unknown) to zero; RotorFLT-v0 rewards them.
    """
    ct, ch, cmx, cmy = loads[:, 0], loads[:, 1], loads[:, 4], loads[:, 5]
    prop = (ct * np.sin(shaft_tilt) - ch * np.cos(shaft_tilt)
            - 0.5 * advance_ratio * advance_ratio * flat_plate_area)
    return np.stack([ct / solidity - thrust_level, cmx / solidity, cmy / solidity,
                     prop / solidity], axis=1)


def shooting_problem(case: Config | RotorSystem, mode: str, x0=None, controls=None,
                     uniform_inflow: float | None = None, cyclic_guess: bool = True,
                     hold_shaft_tilt: bool = False) -> dict:
    """The trim equations R(z) = 0 that :func:`trim` solves, for continuation studies.

    Returns a dict: ``residual`` (batched, (k, n_z) -> (k, n_z), real or complex), ``z0``
    (the start: ``x0``/``controls`` or the closed-form guess, see :func:`initial_guess`),
    ``split`` (z batch -> states, controls (k, 4), system), ``system``, ``n_states``,
    ``n_controls`` (unknown controls: 4 propulsive, 3 in hover, 0 wind-tunnel), ``uniform``
    (lambda_i is the last unknown). Rows: n_states periodicity rows, then (propulsive)
    C_T/sigma - thrust_level, [propulsive force / sigma (mu > 0)], C_Mx/sigma, C_My/sigma,
    then (uniform) the momentum row."""
    sysm = as_system(case)
    cfg = sysm.config
    if mode not in ("propulsive", "wind-tunnel"):
        raise ValueError(f"trim mode {mode!r} is not one of 'propulsive', 'wind-tunnel'")
    u0, lam0 = initial_guess(sysm, mode, cyclic=cyclic_guess)
    if hold_shaft_tilt:
        u0[3] = cfg.flight.shaft_tilt
    if controls is not None:
        u0 = np.asarray(controls, dtype=float).copy()
    uniform = cfg.wake.model == "uniform" and uniform_inflow is None
    if uniform_inflow is not None:
        if cfg.wake.model != "uniform":
            raise ValueError("uniform_inflow applies to wake.model = 'uniform' only")
        if not np.isfinite(uniform_inflow):
            raise ValueError(f"uniform_inflow must be finite, got {uniform_inflow}")
        sysm = sysm.with_flight(uniform_inflow=float(uniform_inflow))
        lam0 = float(uniform_inflow)
    n = sysm.n_states
    if x0 is None:
        x0 = sysm.zero_state(1)[0]
        x0[sysm.n_blade_states:] = sysm.wake.guess(lam0)
    x0 = np.asarray(x0, dtype=float).ravel()
    fl, sig = cfg.flight, cfg.rotor.solidity
    mu = fl.advance_ratio
    # propulsive: (theta_0, theta_1c, theta_1s, alpha_s); in hover alpha_s is inert (held),
    # and with hold_shaft_tilt it is held with the force balance dropped (the env's trim task)
    n_ctrl = (4 if mu > 0.0 and not hold_shaft_tilt else 3) if mode == "propulsive" else 0
    z = np.concatenate([x0, u0[:n_ctrl], [lam0] if uniform else []])
    steps, permute = shooting_steps(sysm)
    lam_ref = momentum_inflow(sig * max(fl.thrust_level, 0.0), mu, float(u0[3]))
    v_ref = float(np.hypot(mu, max(lam_ref, 0.01)))

    def split(zz):
        bsz = zz.shape[0]
        xs = zz[:, :n]
        u = np.broadcast_to(u0, (bsz, 4)).astype(zz.dtype)
        if n_ctrl:
            u = np.concatenate([zz[:, n:n + n_ctrl], u[:, n_ctrl:]], axis=1)
        s = sysm.with_flight(uniform_inflow=zz[:, -1]) if uniform else sysm
        return xs, u, s

    def residual(zz):
        xs, u, s = split(zz)
        if n_ctrl or uniform:
            traj, loads = propagate_with_loads(s, xs, u, 0.0, steps)
        else:
            traj = propagate(s, xs, u, 0.0, steps, record=True)
        end = blade_permutation(traj[-1], s) if permute else traj[-1]
        parts = [end - xs]
        if n_ctrl or uniform:
            ct = loads[:, 0]
            if n_ctrl:
                err = trim_errors(loads, fl.thrust_level, mu, u[:, 3], sig,
                                  fl.flat_plate_area)
                parts.append(err[:, [0, 3, 1, 2]] if n_ctrl == 4 else err[:, :3])
            if uniform:
                lam_i = zz[:, -1]                        # momentum theory, lambda_i unknown
                lam = mu * np.tan(u[:, 3]) + lam_i
                v = np.sqrt(mu * mu + lam * lam + 1e-12)
                parts.append(((2.0 * lam_i * v - ct) / (2.0 * v_ref))[:, None])
        return np.concatenate(parts, axis=1)

    return {"residual": residual, "z0": z, "split": split, "system": sysm, "n_states": n,
            "n_controls": n_ctrl, "uniform": uniform}


def system_to_trim(case: Config | RotorSystem) -> RotorSystem:
    """The rotor system of a case about to be trimmed (``as_system``). Where the build compiles
    afresh, the Newton Jacobian's complex-step driver compiles meanwhile in a helper process
    (:mod:`rotor_gym.model.compile_ahead`); a built system is returned as it is."""
    with compile_ahead.alongside(np.complex128):
        return as_system(case)


@blas_single_thread
def trim(case: Config | RotorSystem, mode: str | None = None, x0=None, controls=None,
         uniform_inflow: float | None = None, hold_shaft_tilt: bool = False) -> TrimResult:
    """Trim the rotor: periodic response and (propulsive mode) the trim controls.

    Parameters
    ----------
    case : configuration or rotor system; ``trim.*`` and ``flight.*`` set the problem.
    mode : "propulsive" or "wind-tunnel" (default ``trim.mode``).
    x0, controls : optional starting state (n_states,) and controls (4,) in rad.
    uniform_inflow : uniform model only: hold the induced inflow lambda_i at this value
        instead of solving it with momentum theory (e.g. the value an environment holds).
    hold_shaft_tilt : propulsive mode: hold alpha_s (at ``controls`` or flight.shaft_tilt)
        and solve theta_0, theta_1c, theta_1s for thrust and zero hub moments only (the
        force balance dropped): the trim task of RotorFLT-v0.

    Raises
    ------
    TrimError
        No convergence within ``trim.max_iterations`` or a non-finite residual; carries the
        residual history.
    """
    sysm = system_to_trim(case)
    tc = sysm.config.trim
    mode = mode or tc.mode
    prob = shooting_problem(sysm, mode, x0, controls, uniform_inflow,
                            cyclic_guess=tc.initial_guess == "zero-flapping",
                            hold_shaft_tilt=hold_shaft_tilt)
    sysm, split, residual, z, uniform = (prob["system"], prob["split"], prob["residual"],
                                         prob["z0"], prob["uniform"])
    solve = _newton_fixed if tc.method == "fixed" else _newton_line_search
    z, history, cond, n_jac = solve(residual, z, tc)
    xs, u, _ = split(z[None, :])
    lam_i = float(z[-1]) if uniform else float(sysm.uniform_inflow)
    s = sysm.with_flight(uniform_inflow=lam_i)
    hist = simulate(s, controls=u[0], x0=xs[0], revolutions=1.0)
    loads = HubLoads.from_array(hist.mean_loads(1.0).as_array()[0])
    return TrimResult(mode=mode, controls=u[0].copy(), state=xs[0].copy(), uniform_inflow=lam_i,
                      loads=loads, history=hist, residual_norm=history[-1],
                      iterations=len(history) - 1, residual_history=tuple(history),
                      jacobian_condition=cond, system=s, jacobian_evaluations=n_jac)


def _diverged(it: int, history: list[float], z: np.ndarray,
              hint: str = "try a smaller trim.newton_damping, trim.method = 'line-search' "
                          "or a start nearer trim") -> TrimError:
    return TrimError(f"trim diverged: the residual is not finite at iteration {it} "
                     f"(the response blew up; {hint})", history, {"z": z})


def _no_convergence(tc, history: list[float], z: np.ndarray) -> TrimError:
    norm = history[-1]
    trend = "stalled" if history[-1] > 0.5 * min(history) else "still falling"
    return TrimError(f"trim did not converge in {tc.max_iterations} iterations "
                     f"({trend} at |R| = {norm:.3e}, tolerance {tc.tolerance:.1e})",
                     history, {"z": z})


def _newton_step(jac: np.ndarray, r: np.ndarray, it: int, history, z) -> np.ndarray:
    try:
        return np.linalg.solve(jac, r)
    except np.linalg.LinAlgError:
        raise TrimError(f"trim stopped: the Newton Jacobian is singular at iteration {it} "
                        "(an unknown has no effect on the residual at this point)",
                        history, {"z": z}) from None


def _newton_fixed(residual, z, tc):
    """The study's iteration: z <- z - d J^-1 R, d = trim.newton_damping fixed; J exact,
    re-evaluated only when |R| falls by less than the factor 1 - d/2 in an iteration."""
    history: list[float] = []
    jac = None
    cond = np.nan
    n_jac = 0
    damping = tc.newton_damping
    r = residual(z[None, :])[0]
    for it in range(tc.max_iterations + 1):
        norm = float(np.linalg.norm(r))
        history.append(norm)
        if not np.isfinite(norm):
            raise _diverged(it, history, z)
        if norm < tc.tolerance:
            break
        if it == tc.max_iterations:
            raise _no_convergence(tc, history, z)
        slow = len(history) > 1 and history[-1] > (1.0 - 0.5 * damping) * history[-2]
        if jac is None or slow:
            jac = jacobian(residual, z)
            n_jac += 1
            cond = float(np.linalg.cond(jac))
        dz = _newton_step(jac, r, it, history, z)
        z = z - damping * dz
        r = residual(z[None, :])[0]
    return z, history, cond, n_jac


# line search: sufficient decrease |R(z - t dz)| <= (1 - _ARMIJO t) |R(z)|; backtracking by a
# safeguarded quadratic fit in [_SHRINK_MIN, _SHRINK_MAX] t (a non-finite trial by
# _SHRINK_NONFINITE), down to t = _T_MIN. The exact Jacobian is re-evaluated after a step that
# cut |R| by less than the factor _REFRESH (the fixed method's 1 - 0.7/2), and whenever the
# reused one gives no acceptable step; in between it is corrected by Broyden's rank-one update.
_ARMIJO = 1e-4
_SHRINK_MIN, _SHRINK_MAX, _SHRINK_NONFINITE = 0.1, 0.5, 0.25
_T_MIN = 1e-3
_REFRESH = 0.65
# stalled: |R| fell by less than the factor _STALL_FACTOR over the last _STALL_WINDOW steps
_STALL_WINDOW, _STALL_FACTOR = 5, 0.99
_NO_TRIM_HINT = ("a local minimum of |R| that is not a trim: typically no trim exists near "
                 "this point, e.g. beyond the largest C_T/sigma or parasite drag the rotor can "
                 "trim at this advance ratio")


def _newton_line_search(residual, z, tc):
    """Newton with a backtracking line search on |R|_2: full steps where they reduce |R|
    enough, shorter ones otherwise; a trial point with a non-finite residual is rejected like
    one that does not reduce |R|. Between exact (complex-step) Jacobians, Broyden-updated
    chord steps while they cut |R| by at least the factor _REFRESH."""
    history: list[float] = []
    jac = None
    fresh = False
    cond = np.nan
    n_jac = 0
    r = residual(z[None, :])[0]
    norm = float(np.linalg.norm(r))
    history.append(norm)
    if not np.isfinite(norm):
        raise _diverged(0, history, z, "the starting point is too far out: give a start "
                        "nearer trim")
    refresh = True
    for it in range(tc.max_iterations + 1):
        if norm < tc.tolerance:
            break
        if it == tc.max_iterations:
            raise _no_convergence(tc, history, z)
        while True:
            if refresh or jac is None:
                jac = jacobian(residual, z)
                n_jac += 1
                cond = float(np.linalg.cond(jac))
                fresh, refresh = True, False
            if fresh:
                dz = _newton_step(jac, r, it, history, z)
            else:
                try:
                    dz = np.linalg.solve(jac, r)
                except np.linalg.LinAlgError:
                    refresh = True       # the updated Jacobian turned singular: re-evaluate
                    continue
            t, accepted = 1.0, None
            while t >= _T_MIN:
                r_t = residual((z - t * dz)[None, :])[0]
                n_t = float(np.linalg.norm(r_t))
                if not np.isfinite(n_t):
                    t *= _SHRINK_NONFINITE
                    continue
                if n_t <= (1.0 - _ARMIJO * t) * norm:
                    accepted = (t, r_t, n_t)
                    break
                # quadratic model of |R|^2 / 2 along the step (slope -|R|^2 for exact J)
                f0, ft = 0.5 * norm * norm, 0.5 * n_t * n_t
                den = 2.0 * (ft - f0 + 2.0 * f0 * t)
                t_q = (2.0 * f0 * t * t / den) if den > 0 else _SHRINK_MIN * t
                t = min(max(t_q, _SHRINK_MIN * t), _SHRINK_MAX * t)
            if accepted is not None:
                break
            if fresh:
                raise TrimError(f"trim stopped at iteration {it}: no step along the Newton "
                                f"direction reduces |R| = {norm:.3e} ({_NO_TRIM_HINT})",
                                history, {"z": z})
            refresh = True               # the reused Jacobian gave no descent: re-evaluate
        t, r_new, n_new = accepted
        step = -t * dz
        jac = jac + np.outer(r_new - r - jac @ step, step) / (step @ step)     # Broyden
        z, r = z + step, r_new
        refresh = n_new > _REFRESH * norm
        fresh = False
        norm = n_new
        history.append(norm)
        w = _STALL_WINDOW
        if norm >= tc.tolerance and len(history) > w and norm > _STALL_FACTOR * history[-1 - w]:
            raise TrimError(f"trim stalled at iteration {it + 1}: |R| = {norm:.3e} fell by less "
                            f"than {100 * (1 - _STALL_FACTOR):.0f} % in {w} iterations "
                            f"({_NO_TRIM_HINT})", history, {"z": z})
    return z, history, cond, n_jac
