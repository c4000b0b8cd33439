"""Time integration over azimuth: one registry of methods (:data:`METHODS`) with one contract.

The default ``lawson-rk4`` is the classical RK4 applied in the frame of the exact propagator
exp(A psi) of a linear operator A = blockdiag(A0 per blade, A_wake): A0 the linear structure
(aerodynamics off, zero pitch), A_wake the wake's own decay operator at the reference flow (the
integrating-factor method of Lawson, SIAM J. Numer. Anal. 4, 1967). Bending and torsion
frequencies up to ~15/rev and the fast wake states then carry no numerical damping or
stability limit of their own; the error is that of RK4 on the remaining (aerodynamic, coupling,
nonlinear) dynamics. It runs compiled (rotor_gym.model.equations). ``rk4`` is the plain method
and ``adaptive`` scipy's DOP853, both over the compiled right-hand side. All work on real and
complex states (complex-step derivatives) and on any batch; one step is
2 pi / RotorSystem.steps_per_rev of azimuth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from rotor_gym.config import Config
from rotor_gym.model import compile_ahead, equations
from rotor_gym.model.system import (
    HubLoads,
    RotorSystem,
    _batch_inputs,
    _evaluate,
    _model,
    build_rotor,
    hub_loads,
)
from rotor_gym.parallel import run_split

__all__ = ["METHODS", "Method", "step", "propagate", "propagate_with_loads", "mean_hub_loads",
           "simulate",
           "TimeHistory", "as_system", "DivergenceError"]


class DivergenceError(RuntimeError):
    """A simulation produced a non-finite state. ``psi`` is the first azimuth (rad) with a
    non-finite state; ``history`` holds the finite part of the time history."""

    def __init__(self, message: str, psi: float, history: TimeHistory):
        super().__init__(message)
        self.psi = psi
        self.history = history


def as_system(case: Config | RotorSystem) -> RotorSystem:
    """Accept a configuration or an already built rotor system."""
    return case if isinstance(case, RotorSystem) else build_rotor(case)


def _apply(mat_blade: np.ndarray, mat_wake: np.ndarray, x: np.ndarray,
           sysm: RotorSystem) -> np.ndarray:
    """Apply blockdiag(mat_blade per blade, mat_wake) to states x (B, n)."""
    bsz, nb = x.shape[0], sysm.n_blade_states
    out = np.empty(x.shape, dtype=np.result_type(x, mat_blade))
    out[:, :nb].reshape(bsz, sysm.n_blades, -1)[...] = \
        x[:, :nb].reshape(bsz, sysm.n_blades, -1) @ mat_blade.T
    if nb < x.shape[1]:
        if mat_wake.ndim == 2:
            out[:, nb:] = x[:, nb:] @ mat_wake.T
        else:
            out[:, nb:] = (mat_wake @ x[:, nb:, None])[..., 0]
    return out


def _lawson(sysm: RotorSystem, x0, u, psi0, n_steps: int, record: bool, want_loads: bool):
    """Lawson-RK4 in the compiled core: the trajectory (or final state) and, with
    ``want_loads``, the hub loads averaged over the samples 0..n_steps-1."""
    f = sysm.ifactor
    if f is None:
        raise ValueError("this RotorSystem was made with with_flight(..., "
                         "integrating_factor=False) and cannot be integrated")
    psi, x, u, mu, held = _batch_inputs(sysm, psi0, x0, u)
    bsz, n = x.shape
    if sysm.wake.n_states == 0:
        aw = ew = np.zeros((1, 1, 1))
        per_member = False
    else:
        per_member = f.a_wake.ndim == 3
        # transposed: the core applies them column by column (equations._apply_block)
        aw = np.ascontiguousarray(np.swapaxes(f.a_wake if per_member else f.a_wake[None], 1, 2))
        ew = np.ascontiguousarray(np.swapaxes(f.e_wake if per_member else f.e_wake[None], 1, 2))
    out = np.empty((n_steps + 1 if record else 1, bsz, n), x.dtype)
    loads = np.empty((bsz, 6), x.dtype)
    m = _model(sysm)
    compile_ahead.wait(x.dtype)
    run_split(equations.run_batch, bsz, bsz * max(1, n_steps) * 4, (m, m.section),
              (int(n_steps), float(f.step), psi, x, u, mu, held, aw, ew, per_member, out,
               bool(record), loads, equations.EVAL_HUB if want_loads else 0,
               _NO_SECTIONS[x.dtype.kind]))
    traj = out if record else out[0]
    return (traj, loads) if want_loads else traj


_NO_SECTIONS = {"f": np.zeros((1, 1, 12, 1)), "c": np.zeros((1, 1, 12, 1), complex)}


def _check_steps(n_steps: int, low: int) -> None:
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < low:
        raise ValueError(f"n_steps must be an integer >= {low}, got {n_steps!r}")


def _derivative(psi, x, u, sysm: RotorSystem) -> np.ndarray:
    """The compiled right-hand side as the integrators take it: a non-finite derivative
    makes the rotor non-finite (it dies) instead of refusing the point as :func:`rhs`
    does."""
    return _evaluate(sysm, psi, x, u, want_dx=True)[0]


def _rk4(sysm: RotorSystem, x, u, psi0, n_steps: int, record: bool):
    """Classical RK4 from Python over the compiled right-hand side."""
    h = sysm.lawson_step
    psi = np.asarray(psi0, dtype=float)
    out = [x] if record else None
    for i in range(n_steps):
        p = psi + i * h
        k1 = _derivative(p, x, u, sysm)
        k2 = _derivative(p + h / 2, x + h / 2 * k1, u, sysm)
        k3 = _derivative(p + h / 2, x + h / 2 * k2, u, sysm)
        k4 = _derivative(p + h, x + h * k3, u, sysm)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if record:
            out.append(x)
    return np.stack(out) if record else x


def _adaptive(sysm: RotorSystem, x, u, psi0, n_steps: int, record: bool):
    """scipy's DOP853 at ``numerics.rtol``, sampled on the fixed-step grid."""
    psi0 = float(np.ravel(psi0)[0]) if np.ndim(psi0) else float(psi0)
    if np.ndim(psi0) == 0 and n_steps == 0:
        return x[None] if record else x
    bsz, ns = x.shape
    grid = psi0 + sysm.lawson_step * np.arange(n_steps + 1)

    def fun(t, y):
        return _derivative(t, y.reshape(bsz, ns), u, sysm).ravel()

    rtol = sysm.config.numerics.rtol
    sol = solve_ivp(fun, (grid[0], grid[-1]), x.ravel(), method="DOP853", t_eval=grid,
                    rtol=rtol, atol=rtol * 1e-3)
    if not sol.success:
        traj = np.full((n_steps + 1, bsz, ns), np.nan, dtype=x.dtype)
        traj[:sol.y.shape[1]] = sol.y.T.reshape(-1, bsz, ns)
    else:
        traj = sol.y.T.reshape(n_steps + 1, bsz, ns)
    return traj if record else traj[-1]


class Method(NamedTuple):
    """One integrator of :data:`METHODS`.

    Contract of ``propagate(sysm, x0, u, psi0, n_steps, record)``: states x0 (B, n_states),
    real or complex; controls u (B, 4) held; azimuth psi0 (rad) scalar or (B,); n_steps >= 0
    steps of h = 2 pi / ``sysm.steps_per_rev``. Returns the states after them (B, n_states),
    or with ``record`` the trajectory (n_steps + 1, B, n_states) including x0, on the
    fixed-step grid. A rotor whose state turns non-finite is non-finite from there on; each
    rotor of a batch depends on its own inputs only; nothing is kept between calls.
    """

    name: str
    propagate: Callable[..., np.ndarray]
    description: str


#: The integrators, by the name ``numerics.integrator`` takes.
METHODS: dict[str, Method] = {
    "lawson-rk4": Method("lawson-rk4", lambda s, x, u, p, n, r: _lawson(s, x, u, p, n, r, False),
                         "RK4 in the frame of exp(A psi), A = linear structure + wake decay "
                         "(Lawson 1967), compiled; the default"),
    "rk4": Method("rk4", _rk4, "classical RK4 over the compiled right-hand side"),
    "adaptive": Method("adaptive", _adaptive, "scipy DOP853 at numerics.rtol, sampled on the "
                       "fixed-step grid (reference solutions)"),
}


def propagate(sysm: RotorSystem, x0: np.ndarray, u: np.ndarray, psi0=0.0, n_steps: int = 1,
              record: bool = False, method: str | None = None):
    """Integrate ``n_steps`` fixed steps from (psi0, x0) with controls held at ``u``, with
    ``method`` (default ``numerics.integrator``) of :data:`METHODS` (its contract applies).

    Lawson-RK4 runs in the compiled :func:`rotor_gym.model.equations.run_batch`, the
    rotors of a batch split over threads.
    """
    x = np.asarray(x0)
    if x.ndim != 2 or x.shape[1] != sysm.n_states:
        raise ValueError(f"x0 must have shape (B, {sysm.n_states}), got {x.shape}")
    _check_steps(n_steps, 0)
    method = method or sysm.config.numerics.integrator
    if method not in METHODS:
        raise ValueError(f"method {method!r} is not one of {', '.join(METHODS)}")
    u = np.broadcast_to(np.asarray(u), (x.shape[0], 4))
    return METHODS[method].propagate(sysm, x, u, psi0, n_steps, record)


def step(psi, x: np.ndarray, u: np.ndarray, sysm: RotorSystem, method: str | None = None
         ) -> np.ndarray:
    """One step of h = 2 pi / steps_per_rev from azimuth psi (see :func:`propagate`)."""
    return propagate(sysm, x, u, psi, 1, method=method)


_LOAD_CHUNK = 2048        # rows per hub-load evaluation in mean_hub_loads


def mean_hub_loads(traj: np.ndarray, psi: np.ndarray, u: np.ndarray,
                   sysm: RotorSystem) -> np.ndarray:
    """Hub loads averaged over a recorded period, batched.

    traj (N + 1, B, n_states) from ``propagate(..., record=True)`` over a whole period (one
    revolution, or one blade passage); psi (N + 1,) or (N + 1, B) the azimuths of the samples;
    u (B, 4). Samples 0..N-1 are averaged (rectangle rule: exact for periodic band-limited
    loads). Returns (B, 6) in the order CT, CH, CY, CQ, CMx, CMy (see rotor.HubLoads).
    """
    n, bsz, ns = traj.shape
    n -= 1
    psi = np.asarray(psi, dtype=float)
    psi = np.broadcast_to(psi[:, None] if psi.ndim == 1 else psi, (n + 1, bsz))
    mu, lam = np.asarray(sysm.advance_ratio), np.asarray(sysm.uniform_inflow)
    total = np.zeros((bsz, 6), dtype=np.result_type(traj, u))
    per = max(1, _LOAD_CHUNK // bsz)               # samples per call (bounded memory)
    for k0 in range(0, n, per):
        k1 = min(n, k0 + per)
        m = k1 - k0
        s = sysm
        if mu.ndim or lam.ndim:
            s = sysm.with_flight(
                advance_ratio=np.tile(np.broadcast_to(mu, (bsz,)), m) if mu.ndim else None,
                uniform_inflow=np.tile(np.broadcast_to(lam, (bsz,)), m) if lam.ndim else None,
                integrating_factor=False)
        hl = hub_loads(psi[k0:k1].reshape(m * bsz), traj[k0:k1].reshape(m * bsz, ns),
                       np.tile(u, (m, 1)), s).as_array()
        total = total + hl.reshape(m, bsz, 6).sum(axis=0)
    return total / n


def propagate_with_loads(sysm: RotorSystem, x0: np.ndarray, u: np.ndarray, psi0=0.0,
                         n_steps: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """``propagate(..., record=True)`` and the hub loads averaged over its samples 0..N-1.

    Returns (traj (n_steps + 1, B, n_states), loads (B, 6) in the order CT, CH, CY, CQ, CMx,
    CMy), the loads being ``mean_hub_loads(traj, psi, u, sysm)`` (rectangle rule). The
    compiled kernel evaluates them together with the integration (each sample is the point of a
    step's first stage), so they cost almost nothing extra there.
    """
    x = np.asarray(x0)
    _check_steps(n_steps, 1)
    if sysm.config.numerics.integrator == "lawson-rk4":
        if x.ndim != 2 or x.shape[1] != sysm.n_states:
            raise ValueError(f"x0 must have shape (B, {sysm.n_states}), got {x.shape}")
        return _lawson(sysm, x, u, psi0, n_steps, record=True, want_loads=True)
    traj = propagate(sysm, x, u, psi0, n_steps, record=True)
    psi = np.asarray(psi0, dtype=float)
    psi = (psi[None] if psi.ndim else psi) + sysm.lawson_step * np.arange(n_steps + 1).reshape(
        (-1,) + (1,) * psi.ndim)
    return traj, mean_hub_loads(traj, psi, u, sysm)


@dataclass(frozen=True)
class TimeHistory:
    """A simulated time history.

    psi (N,) azimuth of blade 1 in rad (time by 1/Omega); x (N, B, n_states); controls (B, 4)
    in rad; labels of the states. ``hub_loads()`` gives the instantaneous hub load
    coefficients (N, B) by force summation; ``mean_loads()`` their revolution average.
    """

    psi: np.ndarray
    x: np.ndarray
    controls: np.ndarray
    system: RotorSystem

    @property
    def labels(self) -> tuple[str, ...]:
        return self.system.state_labels

    def hub_loads(self) -> HubLoads:
        n, bsz, ns = self.x.shape
        psi = np.repeat(self.psi, bsz)
        u = np.tile(self.controls, (n, 1))
        sysm = self.system
        mu = np.asarray(sysm.advance_ratio)
        lam = np.asarray(sysm.uniform_inflow)
        if mu.ndim or lam.ndim:
            sysm = sysm.with_flight(np.tile(np.broadcast_to(mu, (bsz,)), n),
                                    np.tile(np.broadcast_to(lam, (bsz,)), n),
                                    integrating_factor=False)
        hl = hub_loads(psi, self.x.reshape(n * bsz, ns), u, sysm)
        return HubLoads(*(a.reshape(n, bsz) for a in (hl.CT, hl.CH, hl.CY, hl.CQ, hl.CMx,
                                                      hl.CMy)))

    def mean_loads(self, revolutions: float = 1.0) -> HubLoads:
        """Average of each hub load over the last ``revolutions``, arrays (B,) (uniform
        periodic samples: the rectangle rule)."""
        hl = self.hub_loads().as_array()
        span = revolutions * 2 * np.pi
        sel = self.psi >= self.psi[-1] - span - 1e-9
        return HubLoads.from_array(hl[sel][:-1].mean(axis=0))


def simulate(case: Config | RotorSystem, controls=None, x0=None, revolutions: float = 5.0,
             psi0: float = 0.0) -> TimeHistory:
    """Simulate the rotor with controls held constant.

    Parameters
    ----------
    case : configuration or rotor system.
    controls : (theta_0, theta_1c, theta_1s, alpha_s) in rad, shape (4,) or (B, 4); default
        the configured flight.* controls.
    x0 : initial state (n_states,) or (B, n_states); default undeflected, wake at rest.
    revolutions : length of the run in revolutions (rounded to whole steps).

    The integrator is ``numerics.integrator``; "adaptive" uses scipy DOP853 with
    ``numerics.rtol`` and samples the solution at the fixed-step grid.

    Raises
    ------
    DivergenceError
        If the state becomes non-finite (never a silent NaN history); it carries the finite
        part of the history and the azimuth of the first non-finite sample.
    """
    sysm = as_system(case)
    u = sysm.controls if controls is None else np.asarray(controls, dtype=float)
    u = np.atleast_2d(u)
    if u.ndim != 2 or u.shape[1] != 4 or not np.all(np.isfinite(u)):
        raise ValueError("controls must be finite (theta_0, theta_1c, theta_1s, alpha_s) in rad, "
                         f"shape (4,) or (B, 4); got shape {np.shape(controls)}")
    x = sysm.zero_state(u.shape[0]) if x0 is None else np.atleast_2d(np.asarray(x0, float))
    if x.shape[0] != u.shape[0]:
        if x.shape[0] == 1:
            x = np.repeat(x, u.shape[0], axis=0)
        elif u.shape[0] == 1:
            u = np.repeat(u, x.shape[0], axis=0)
        else:
            raise ValueError(f"x0 batch {x.shape[0]} and controls batch {u.shape[0]} differ")
    if x.shape[1] != sysm.n_states:
        raise ValueError(f"x0 has {x.shape[1]} states, the rotor has {sysm.n_states}")
    if not np.isfinite(revolutions) or revolutions <= 0:
        raise ValueError(f"revolutions must be > 0, got {revolutions}")
    n_steps = max(1, int(round(revolutions * sysm.steps_per_rev)))
    psi = psi0 + sysm.lawson_step * np.arange(n_steps + 1)
    with np.errstate(all="ignore"):
        traj = propagate(sysm, x, u, psi0, n_steps, record=True)
    finite = np.isfinite(traj).all(axis=(1, 2))
    if not finite.all():
        k = int(np.argmin(finite))
        part = TimeHistory(psi=psi[:k], x=traj[:k], controls=u, system=sysm)
        raise DivergenceError(
            f"simulation diverged: non-finite state at psi = {psi[k]:.4f} rad (revolution "
            f"{(psi[k] - psi0) / (2 * np.pi):.2f}); controls (deg) "
            f"{np.degrees(u).round(3).tolist()}", float(psi[k]), part)
    return TimeHistory(psi=psi, x=traj, controls=u, system=sysm)
