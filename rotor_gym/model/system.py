"""The rotor system: Q elastic blades plus inflow states, and its one state derivative.

``rhs(psi, x, u, system)`` is the whole physics: a pure function over arrays with a leading
batch axis. Trim, Floquet analysis, simulation and the Gymnasium environments all call it.

State layout (``RotorSystem.state_labels`` names every entry): for blade k = 1..Q, at azimuth
psi_k = psi + 2 pi (k - 1) / Q, its modal displacements q (flap modes, lag modes, torsion
modes) then its modal velocities dq/dpsi; after all blades, the inflow (wake) states.
Controls ``u`` = (theta_0, theta_1c, theta_1s, alpha_s) in rad: pitch
theta = theta_0 + theta_1c cos psi_k + theta_1s sin psi_k + theta_tw x + phi, and shaft tilt
alpha_s positive forward (free-stream inflow lambda_f = mu tan alpha_s).

Equations (docs/physics.md derives them): Hodges-Dowell moderate-deflection equations for a
uniform blade with coincident elastic, mass and aerodynamic axes (Hodges & Dowell, NASA TN
D-7818; Hodges & Ormiston, NASA TN D-8192), second-order ordering, written as the virtual work
of the absolute acceleration of the elastic axis in the rotating, preconed frame (Coriolis and
centrifugal terms, foreshortening u = -1/2 int (v'^2 + w'^2)), bending energy with principal
axes turned by the section pitch R theta_control + theta_tw x + phi, torsional inertia with the
propeller moment, and quasi-steady strip aerodynamics on the deformed blade.

Units: loads per unit span by m Omega^2 R (m the blade mass per length); the Lock number
gamma = 3 rho a c R / m turns the aerodynamic force into (gamma / 6a) U^2 C. Time is psi.
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import typeof
from scipy.linalg import expm
from scipy.optimize import brentq

from rotor_gym.config import Config
from rotor_gym.model import compile_ahead, equations
from rotor_gym.model.airfoil import SectionTable, section_table
from rotor_gym.model.blade import BladeStructure, build_blade
from rotor_gym.model.quadrature import running_integral_matrix
from rotor_gym.model.wake.inflow import make_inflow
from rotor_gym.parallel import blas_single_thread, run_split, single_threaded_blas

__all__ = ["RotorSystem", "IntegratingFactor", "build_rotor", "assemble_rotor", "rhs",
           "evaluate", "hub_loads", "HubLoads", "momentum_inflow", "wake_step_floor",
           "structural_step_floor", "STRUCTURAL_STEP_LIMIT",
           "wake_forcing", "CONTROL_NAMES", "LOAD_NAMES"]

CONTROL_NAMES = ("collective", "lateral_cyclic", "longitudinal_cyclic", "shaft_tilt")
LOAD_NAMES = ("CT", "CH", "CY", "CQ", "CMx", "CMy")


def momentum_inflow(ct: float, mu: float, alpha_s: float) -> float:
    """Induced inflow lambda_i of uniform momentum theory.

    Solves lambda = mu tan(alpha_s) + C_T / (2 sqrt(mu^2 + lambda^2)) for lambda and returns
    lambda_i = lambda - mu tan(alpha_s) (positive down, by Omega R). C_T = 0 gives 0.
    """
    lam_f = mu * np.tan(alpha_s)
    if ct == 0.0:
        return 0.0
    f = lambda lam: lam - lam_f - ct / (2.0 * np.sqrt(mu * mu + lam * lam))  # noqa: E731
    lo, hi = lam_f + 1e-12 * np.sign(ct), lam_f + np.sign(ct) * (abs(ct) ** 0.5 + 1.0)
    if np.sign(f(lo)) == np.sign(f(hi)):
        # a root within 1e-12 of lam_f (|C_T| below about 1e-24 in hover): bracket it from
        # lam_f itself (the usual bracket stays, so that every other case keeps its bits)
        lo = lam_f + 1e-150 * np.sign(ct)
    lam = brentq(f, min(lo, hi), max(lo, hi), xtol=1e-15, rtol=1e-14, maxiter=200)
    return float(lam - lam_f)


@dataclass(frozen=True)
class IntegratingFactor:
    """Linear operator A = blockdiag(A0 per blade, A_wake) split off by the integrator, and
    E = exp(A h / 2). A0: one blade's structure (aerodynamics off, zero pitch, zero state);
    A_wake: the wake's own decay operator at the reference flow (shape (n_w, n_w), or
    (B, n_w, n_w) for a batch of advance ratios)."""

    a_blade: np.ndarray
    e_blade: np.ndarray
    a_wake: np.ndarray
    e_wake: np.ndarray
    step: float


@dataclass(frozen=True)
class RotorSystem:
    """Precomputed, immutable description of the rotor; the ``parameters`` of ``rhs``.

    Flight quantities that may differ across a batch (``advance_ratio`` mu and the held uniform
    induced inflow ``uniform_inflow``) are floats or arrays of shape (B,); change them with
    :meth:`with_flight`.
    """

    config: Config
    blade: BladeStructure
    wake: Any
    n_blades: int
    n_modes: int
    n_blade_states: int
    n_states: int
    blade_psi: np.ndarray
    state_labels: tuple[str, ...]
    advance_ratio: Any
    uniform_inflow: Any
    # precomputed matrices: fields and linear forces from one blade's state in one product,
    # (2n,) @ state_matrix = [fields at the points (field_matrix) | linear modal forces (n)]
    field_matrix: np.ndarray       # (2n, n_fields): blade state -> fields at the points
    state_matrix: np.ndarray       # (2n, n_fields + n): [field_matrix | linear modal forces]
    field_projection: np.ndarray   # (n_nonlinear_fields, n): nonlinear fields -> modal forces
    force0: np.ndarray             # (n,) static precone force
    c_theta: np.ndarray            # (n,) pitch-inertia forcing k_m^2 int Theta
    running_integral: np.ndarray   # (Ns, Ns) int_0^x at the structural points, transposed
    structural_weights: np.ndarray  # (Ns,) quadrature weights of the structural points
    field_columns: dict            # field group name -> column slice of field_matrix
    damping: np.ndarray            # (n,) structural damping 2 zeta omega m
    minv: np.ndarray               # (n,) inverse modal masses
    k_aero: float
    load_to_wake: float
    load_coef: float
    shared_points: bool
    shared_angles: bool
    model: Any = None             # the compiled functions' view (rotor_gym.model.equations.Model)
    # section aerodynamics (docs/physics.md, "Pitch-rate aerodynamics"): the moment field
    # (C_m0 and/or pitch damping) is present; pitch-rate terms on; their coefficients
    moment_field: bool = False
    pitch_rate: bool = False
    k_moment: float = 0.0          # (gamma / 6a) cbar C_m0
    half_chord: float = 0.0        # cbar / 2: U_P at the three-quarter chord
    # the section's table (rotor_gym.model.airfoil; None: the closed-form linear section)
    section: SectionTable | None = None
    k_lift_nc: float = 0.0         # (gamma / 6a) (pi / 2) cbar: noncirculatory lift
    k_pitch_damping: float = 0.0   # (gamma / 6a) (pi / 4) cbar^2: pitch-damping moment
    ifactor: IntegratingFactor | None = None
    min_steps_per_rev: int = 0     # resolution floor of the wake-load coupling (wake_step_floor)
    # a table blade: the largest relative difference between the zero-pitch frequencies of
    # the Gauss rule alone and the exact ones the model uses (how well the points that carry
    # the nonlinear, pitch and aerodynamic terms resolve the table; 0 for the built-in blades)
    quadrature_error: float = 0.0

    @property
    def steps_per_rev(self) -> int:
        """Integrator steps per revolution: ``numerics.steps_per_rev`` rounded up to a multiple
        of Q, so that one blade passage (the period of trim and Floquet analysis, 2 pi / Q) is
        a whole number of steps and the Floquet frequencies are known modulo Q/rev; then, if
        that is below ``min_steps_per_rev`` (see :func:`wake_step_floor`; only large
        wake.harmonics reach it), multiplied by the smallest integer that reaches it, so that
        every divisor of the configured count still divides it."""
        spr, q = self.config.numerics.steps_per_rev, self.n_blades
        base = -(-spr // q) * q
        return base * max(1, -(-self.min_steps_per_rev // base))

    @property
    def lawson_step(self) -> float:
        """Integrator step h = 2 pi / steps_per_rev (rad of azimuth)."""
        return 2.0 * np.pi / self.steps_per_rev

    def with_flight(self, advance_ratio: Any = None, uniform_inflow: Any = None,
                    integrating_factor: bool = True) -> RotorSystem:
        """A copy with another advance ratio and/or held uniform inflow (floats or (B,)).

        A new advance ratio rebuilds the integrator's wake factor (one matrix exponential per
        distinct value, cached); pass ``integrating_factor=False`` for a system that is only
        evaluated (loads, rhs), never integrated.
        """
        out = dataclasses.replace(
            self,
            advance_ratio=self.advance_ratio if advance_ratio is None else advance_ratio,
            uniform_inflow=self.uniform_inflow if uniform_inflow is None else uniform_inflow)
        if advance_ratio is not None and self.wake.n_states:
            out = dataclasses.replace(
                out, ifactor=_integrating_factor(out) if integrating_factor else None)
        return out

    @property
    def controls(self) -> np.ndarray:
        """The configured (prescribed) controls, shape (4,)."""
        return np.array(self.config.flight.controls, dtype=float)

    def zero_state(self, batch: int = 1) -> np.ndarray:
        """Undeflected blades, wake states at zero."""
        return np.zeros((batch, self.n_states))


def _block(n_modes: int, offset: int, shapes: np.ndarray) -> np.ndarray:
    out = np.zeros((n_modes, shapes.shape[1]))
    out[offset:offset + shapes.shape[0]] = shapes
    return out


def _assemble(groups: list[tuple[str, np.ndarray]]) -> tuple[np.ndarray, dict]:
    """Stack column groups into one matrix; return it and the name -> slice map."""
    cols, slices, start = [], {}, 0
    for name, mat in groups:
        slices[name] = slice(start, start + mat.shape[1])
        start += mat.shape[1]
        cols.append(mat)
    return np.concatenate(cols, axis=1), slices


@blas_single_thread
def build_rotor(cfg: Config) -> RotorSystem:
    """Build the rotor system (blade shapes, stiffnesses, wake model, matrices) of a case."""
    return assemble_rotor(cfg, build_blade(cfg))


@blas_single_thread
def assemble_rotor(cfg: Config, b: BladeStructure) -> RotorSystem:
    """The rotor system of a case around a given blade structure (``build_blade(cfg)``, or
    one changed from it, e.g. with its stiffnesses scaled for a fan plot)."""
    rc, nf = cfg.rotor, b.n_flap
    n = b.n_modes
    of, ol, ot = 0, nf, nf + b.n_lag
    def F(s):
        return _block(n, of, s)

    def L(s):
        return _block(n, ol, s)

    def T(s):
        return _block(n, ot, s)

    Z = lambda s: np.zeros((n, s.shape[1]))  # noqa: E731
    rigid = b.model == "rigid"
    shared = (not rigid) and b.quad_a.a == b.quad_s.a and np.array_equal(b.quad_a.x,
                                                                            b.quad_s.x)
    # one set of section angles serves inertia, bending and aerodynamics when the points are
    # shared and the bending axes turn with the whole pitch
    shared_angles = shared and np.array_equal(b.control_b, b.control_s) and \
        np.array_equal(b.twist_b, b.twist_s)
    # Fields from one blade's state (q, dq/dpsi), one matmul: (B, Q, 2n) @ S.
    qgroups = [("w_s", F(b.W_s)), ("wp_s", F(b.Wp_s)), ("v_s", L(b.V_s)), ("vp_s", L(b.Vp_s)),
               ("phi_s", T(b.T_s)), ("kw", F(b.W_curv)), ("kv", L(b.V_curv)),
               ("phi_b", T(b.T_b)), ("phip", T(b.T_stiff))]
    dgroups = [("wd_s", F(b.W_s)), ("vd_s", L(b.V_s)), ("wpd_s", F(b.Wp_s)),
               ("vpd_s", L(b.Vp_s)), ("phid_s", T(b.T_s))]
    if not shared:
        qgroups += [("w_a", F(b.W_a)), ("wp_a", F(b.Wp_a)), ("v_a", L(b.V_a)),
                    ("vp_a", L(b.Vp_a)), ("phi_a", T(b.T_a))]
        dgroups += [("wd_a", F(b.W_a)), ("vd_a", L(b.V_a)), ("phid_a", T(b.T_a))]
    groups = [(k, np.vstack([m, Z(m)])) for k, m in qgroups] + \
             [(k, np.vstack([Z(m), m])) for k, m in dgroups]
    S, sl = _assemble(groups)
    if shared:
        for a, s_ in (("w_a", "w_s"), ("wp_a", "wp_s"), ("v_a", "v_s"), ("vp_a", "vp_s"),
                      ("phi_a", "phi_s"), ("wd_a", "wd_s"), ("vd_a", "vd_s"),
                      ("phid_a", "phid_s")):
            sl[a] = sl[s_]
    ws, wa = b.quad_s.w, b.quad_a.w
    mws = b.mass_s * ws                       # mass-weighted structural weights (m / m0)
    cb, sb = np.cos(rc.precone), np.sin(rc.precone)
    # bending stiffness at the stations: mean and half difference (EI_flap, EI_lag)
    e_mean, e_diff = (b.ei_flap + b.ei_lag) / 2.0, (b.ei_lag - b.ei_flap) / 2.0
    # Generalized-force projections (modal force = field @ P). The fields computed at run time
    # are the nonlinear or time-varying ones; their constant factors are folded in here:
    # Every inertial term carries the mass per length m (the table blade's m / m0; 1 for the
    # uniform blade), every bending and torsion term the local EI or GJ:
    #   f_v  <- u_dot            (-2 m cos(beta_p) u_dot: Coriolis from foreshortening)
    #   f_phi <- sin 2 theta     (-m k_m^2 cos^2(beta_p) sin(theta) cos(theta): propeller
    #   moment)
    #   a_w, a_v <- tail * w', v'  (-2 cos(beta_p) int_x^1 m v_dot: Coriolis in the tension;
    #   the compiled code weights the tail integral by m)
    #   m_w <- p = k_w cos 2th - k_v sin 2th, m_v <- r = k_v cos 2th + k_w sin 2th,
    #   m_phi <- k_v p + k_w r   (pitch-dependent part of the bending energy, dE = (EI_lag -
    #   EI_flap) / 2; the mean part (EI_flap + EI_lag) / 2 is linear and sits in S_lin)
    #   F3, F2, Ma <- section aerodynamic loads.
    pitch_rate = rc.pitch_rate_aerodynamics
    section = section_table(rc, cfg.flight.advance_ratio)     # refused here, before any work
    moment = rc.moment_coefficient != 0.0 or ((pitch_rate or section is not None)
                                              and b.n_torsion > 0)
    P, sl_f = _assemble(
        [("f_v", L(-2.0 * cb * b.V_s * mws)),
         ("f_phi", T(-0.5 * b.inertia_s * cb * cb * b.T_s * ws)),
         ("a_w", F(-2.0 * cb * b.Wp_s * ws)), ("a_v", L(-2.0 * cb * b.Vp_s * ws)),
         ("m_w", F(e_diff * b.W_curv * b.b_w)), ("m_v", L(-e_diff * b.V_curv * b.b_w)),
         ("m_phi", T(-e_diff * b.T_b * b.b_w)),
         ("F3", F(b.W_a * wa)), ("F2", L(b.V_a * wa))]
        + [("Ma", T(b.T_a * wa))] * moment)
    # Linear modal forces (per unit state): in-plane centrifugal softening +m v, centrifugal
    # stiffening -T w', -T v' (T = cos^2 bp int_x^1 m s ds), mean bending -E_mean (w'', v''),
    # torsion -GJ phi', precone terms m (sin^2(beta_p) w - 2 sin(beta_p) v_dot) (flap) and
    # 2 m sin(beta_p) w_dot (lag).
    def lin(col: str, coef, rows: np.ndarray) -> np.ndarray:
        return S[:, sl[col]] @ (np.asarray(coef) * rows.T).T

    v_rows, w_rows = L(b.V_s * mws).T, F(b.W_s * mws).T
    k_lin = (lin("v_s", 1.0, v_rows) + lin("wp_s", -b.tension, F(b.Wp_s * ws).T)
             + lin("vp_s", -b.tension, L(b.Vp_s * ws).T)
             + lin("kw", -e_mean, F(b.W_curv * b.b_w).T)
             + lin("kv", -e_mean, L(b.V_curv * b.b_w).T)
             + lin("phip", -b.gj, T(b.T_stiff * b.t_w).T)
             + lin("w_s", sb * sb, w_rows) + lin("vd_s", -2.0 * sb, w_rows)
             + lin("wd_s", 2.0 * sb, v_rows))
    force0 = -(cb * sb) * (b.quad_s.x @ w_rows)          # precone: -m x sin cos (static)
    # pitch inertia int m k_m^2 Theta_i, where the section turns with the control pitch
    c_theta = T(b.T_s * (b.inertia_s * b.control_s) * ws).sum(axis=1)
    sl["f"] = sl_f
    x_a = b.quad_a.x
    wake = make_inflow(cfg.wake.model, cfg.wake.harmonics, cfg.wake.shape_functions, x_a)
    Q = rc.blades
    nbs = 2 * n * Q
    labels = []
    for k in range(Q):
        labels += [f"b{k + 1}.{m}" for m in b.labels] + [f"b{k + 1}.{m}_dot" for m in b.labels]
    labels += [f"wake.{s}" for s in wake.labels]
    chord = rc.chord
    lam_i = momentum_inflow(rc.solidity * cfg.flight.thrust_level, cfg.flight.advance_ratio,
                            cfg.flight.shaft_tilt)
    sysm = RotorSystem(
        config=cfg, blade=b, wake=wake, n_blades=Q, n_modes=n, n_blade_states=nbs,
        n_states=nbs + wake.n_states, blade_psi=2.0 * np.pi * np.arange(Q) / Q,
        state_labels=tuple(labels), advance_ratio=cfg.flight.advance_ratio,
        uniform_inflow=lam_i, field_matrix=S,
        state_matrix=np.concatenate([S, k_lin], axis=1),
        field_projection=np.ascontiguousarray(P.T), force0=force0, c_theta=c_theta,
        running_integral=np.ascontiguousarray(running_integral_matrix(b.quad_s, b.quad_s.x).T),
        structural_weights=ws, field_columns=sl, damping=np.zeros(n), minv=1.0 / b.mass,
        k_aero=rc.lock_number / (6.0 * rc.lift_slope),
        load_to_wake=3.0 * rc.lift_slope * chord / rc.lock_number,
        load_coef=3.0 * rc.lift_slope * chord / (np.pi * rc.lock_number),
        shared_points=shared, shared_angles=shared_angles, moment_field=moment,
        pitch_rate=pitch_rate, k_moment=rc.lock_number / (6.0 * rc.lift_slope) * chord
        * rc.moment_coefficient, half_chord=0.5 * chord,
        k_lift_nc=rc.lock_number / (6.0 * rc.lift_slope) * 0.5 * np.pi * chord,
        k_pitch_damping=rc.lock_number / (6.0 * rc.lift_slope) * 0.25 * np.pi * chord**2,
        section=section)
    # the numba types of the compiled driver are known from here on (the values below are
    # not): a helper process may compile another dtype's driver while this one compiles the
    # float64 one in the step floors below (rotor_gym.model.compile_ahead)
    compile_ahead.rotor_built(lambda dtype, s=sysm: run_batch_signature(s, dtype))
    if b.exact_elastic is not None and b.exact_centrifugal is not None:
        # a table blade: the linear stiffness at zero pitch (untwisted) is its finite elements'
        # exact one, in place of the quadrature's; the Gauss points keep the pitch-dependent,
        # twist, nonlinear and aerodynamic terms (docs/blades.md, "How the modes are computed")
        flat = dataclasses.replace(b, twist_s=0.0 * b.twist_s, twist_b=0.0 * b.twist_b,
                                   twist_a=0.0 * b.twist_a)
        k_quadrature = structural_stiffness(dataclasses.replace(sysm, blade=flat))
        k_exact = b.exact_elastic + b.exact_centrifugal
        quad_error = _frequency_mismatch(k_quadrature, k_exact, b.mass)
        k_lin = k_lin.copy()
        k_lin[:n] -= (k_exact - k_quadrature).T          # force = -K q: rows are the states
        sysm = dataclasses.replace(sysm, state_matrix=np.concatenate([S, k_lin], axis=1),
                                   quadrature_error=quad_error)
    # structural damping: 2 zeta omega_i m_i on each mode, omega_i from the diagonal stiffness
    kdiag = np.diag(structural_stiffness(sysm))
    damping = 2.0 * cfg.blade.structural_damping * np.sqrt(np.maximum(kdiag, 0.0) * b.mass)
    k_lin = k_lin.copy()
    k_lin[n:] -= np.diag(damping)                         # -C dq/dpsi
    sysm = dataclasses.replace(sysm, damping=damping,
                               state_matrix=np.concatenate([S, k_lin], axis=1))
    sysm = dataclasses.replace(sysm, ifactor=_integrating_factor(sysm))
    floor = max(wake_step_floor(sysm), structural_step_floor(sysm))
    if floor > sysm.steps_per_rev:
        sysm = dataclasses.replace(sysm, min_steps_per_rev=floor, ifactor=None)
        sysm = dataclasses.replace(sysm, ifactor=_integrating_factor(sysm))
    return dataclasses.replace(sysm, model=_model(sysm))


def _frequency_mismatch(k_a: np.ndarray, k_b: np.ndarray, mass: np.ndarray) -> float:
    """max |omega_a / omega_b - 1| over the modes of two stiffness matrices (same masses)."""
    mi = 1.0 / np.sqrt(mass)
    ea = np.linalg.eigvalsh(0.5 * (k_a + k_a.T) * mi[:, None] * mi[None, :])
    eb = np.linalg.eigvalsh(0.5 * (k_b + k_b.T) * mi[:, None] * mi[None, :])
    return float(np.max(np.abs(np.sqrt(np.maximum(ea, 0.0) / eb) - 1.0)))


_WAKE_STEP_LIMIT = 2.0     # |lambda| h kept at or below this (RK4: stable to 2.785 on -R)
#: omega h of the stiffest kept structural mode at or below this: Lawson-RK4's steady forced
#: deflection of a mode of frequency omega is off by about (omega h)^4 / 2880, 0.1 % at 1.3
STRUCTURAL_STEP_LIMIT = 1.3


def structural_step_floor(sysm: RotorSystem) -> int:
    """Fewest steps per revolution that resolve the forced response of the stiffest kept
    blade mode.

    Lawson-RK4 takes the structure's free oscillation exactly (integrating factor), but not
    its response to a slowly varying force: for q'' + omega^2 q = F its fixed point is the
    exact one times r(omega h) = -z (e^z + 4 e^(z/2) + 1) / (6 (1 - e^z)), z = i omega h,
    r = 1 + (omega h)^4 / 2880 + ...: 1.001 at omega h = 1.3, 1.008 at 2.1, 13 at 13.6. A
    stiff mode (a table blade's second flap mode behind a soft flexure, a third torsion
    mode) then carries a steady deflection, and the hub loads summed from the inertial
    section loads are wrong, silently. Returns ceil(2 pi omega_max / 1.3), omega_max the
    largest structural frequency (per rev, |eigenvalue| of the blade operator A0); 0 without
    integrating factor. The baseline's torsion2 (14.7 per rev) stays within 72 steps."""
    f = sysm.ifactor
    if f is None or f.a_blade.size == 0:
        return 0
    rho = float(np.abs(np.linalg.eigvals(f.a_blade)).max())
    return int(np.ceil(2.0 * np.pi * rho / STRUCTURAL_STEP_LIMIT))


def wake_step_floor(sysm: RotorSystem) -> int:
    """Fewest steps per revolution that resolve the wake's load feedback.

    The integrating factor takes the wake's own decay -[K]^-1 [V] [L]^-1 exactly, but the
    feedback inflow -> blade lift -> wake forcing (d tau / d alpha, through dLbar/dlambda at
    the aerodynamic points) is left to RK4. Its frozen eigenvalues are real, negative and grow
    like M^1.5 (K_n^m ~ 1/sqrt(m), phi_j^r large at the tip points): |lambda| = 9 at M = 9,
    34 at M = 22, 100 at M = 40 (default rotor, 16 points). Past |lambda| h = 2.785 RK4 is
    unstable and the trim converges to a spurious periodic solution (hover C_Q < 0 at M = 28
    with 72 steps); below 2 the loads agree to 0.05 %. Returns ceil(2 pi rho / 2), rho the
    largest |eigenvalue| of d(rhs_wake)/dz - A_wake at undeflected blades, the reference
    inflow and the configured controls, over 4 azimuths of a blade passage (0 without wake
    states or integrating factor).
    """
    nw = sysm.wake.n_states
    f = sysm.ifactor
    if nw == 0 or f is None or f.a_wake.ndim != 2:
        return 0
    nb = sysm.n_blade_states
    x0 = sysm.zero_state(1)[0]
    x0[nb:] = sysm.wake.guess(float(np.ravel(sysm.uniform_inflow)[0]))
    us = np.tile(sysm.controls, (4 * nw, 1))
    rho = 0.0
    for psi in 2.0 * np.pi / sysm.n_blades * np.arange(4) / 4.0:
        # d(rhs_wake)/dz in real arithmetic, steps small against the wake states (~1e-3):
        # the loads can be far from linear in the inflow (tip loss, stall)
        jw = _difference_jacobian(lambda x, p=psi: rhs(p, x, us, sysm)[:, nb:], x0,
                                  nb + np.arange(nw), _WAKE_JACOBIAN_STEP)
        rho = max(rho, float(np.abs(np.linalg.eigvals(jw - f.a_wake)).max()))
    return int(np.ceil(2.0 * np.pi * rho / _WAKE_STEP_LIMIT))


_WAKE_IF_CACHE: dict = {}


def _wake_factor(sysm: RotorSystem, mu: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_wake, exp(A_wake h / 2)) at advance ratio mu, reference inflow from momentum theory
    at the configured thrust and shaft tilt (cached)."""
    cfg = sysm.config
    key = (id(sysm.wake), float(mu), h, cfg.flight.thrust_level, cfg.flight.shaft_tilt,
           cfg.rotor.solidity)
    hit = _WAKE_IF_CACHE.get(key)
    if hit is not None and hit[0] is sysm.wake:
        return hit[1], hit[2]
    lam_f = mu * np.tan(cfg.flight.shaft_tilt)
    lam_m = momentum_inflow(cfg.rotor.solidity * cfg.flight.thrust_level, mu,
                            cfg.flight.shaft_tilt)
    with single_threaded_blas():      # cached: its last bits must not depend on BLAS threads
        a = sysm.wake.decay_operator(mu, lam_f, lam_m)
        e = expm(a * h / 2.0)
    # cosine and sine states do not couple in [V][L]^-1: the compiled integrator applies the
    # two diagonal blocks only (equations._apply_block), so hold it to that
    nc = getattr(getattr(sysm.wake, "inverse", None), "n_cos", 0)
    if nc and any(np.any(b[:nc, nc:]) or np.any(b[nc:, :nc]) for b in (a, e)):
        raise RuntimeError("the wake's decay operator couples cosine and sine states; "
                           "equations._apply_block assumes it does not")
    if len(_WAKE_IF_CACHE) > 4096:
        _WAKE_IF_CACHE.clear()
    _WAKE_IF_CACHE[key] = (sysm.wake, a, e)
    return a, e


def _integrating_factor(sysm: RotorSystem) -> IntegratingFactor:
    h = sysm.lawson_step
    old = sysm.ifactor
    if old is not None and old.step == h:               # the blade part does not depend on
        a0, e0 = old.a_blade, old.e_blade               # the flight condition
    else:
        with single_threaded_blas():
            a0 = structural_operator(sysm)
            e0 = expm(a0 * h / 2.0)
    mu = np.asarray(sysm.advance_ratio, dtype=float)
    if sysm.wake.n_states == 0:
        aw = ew = np.zeros((0, 0))
    elif mu.ndim == 0 or np.all(mu == mu.flat[0]):     # one flight condition for the batch
        aw, ew = _wake_factor(sysm, float(mu.flat[0]), h)
    else:
        pairs = [_wake_factor(sysm, float(m), h) for m in mu]
        aw, ew = np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])
    return IntegratingFactor(a_blade=a0, e_blade=e0, a_wake=aw, e_wake=ew, step=h)


def structural_stiffness(sysm: RotorSystem) -> np.ndarray:
    """Linear modal stiffness K0 of one blade at zero pitch, aerodynamics off (n x n)."""
    n = sysm.n_modes
    jac = _structural_jacobian(sysm)
    return -jac[n:, :n] * sysm.blade.mass[:, None]


def structural_operator(sysm: RotorSystem) -> np.ndarray:
    """First-order operator A0 (2n x 2n) of one blade: aero off, zero state, zero pitch."""
    return _structural_jacobian(sysm)


# central differences of the structural Jacobian: steps h and h/2 of each state, Richardson's
# extrapolation of the two (error O(h^4) from the pitch angle's sine and cosine, the only
# terms beyond linear along one state; rounding about 1e-16 |f(0)| / h)
_JACOBIAN_STEP = 1e-3
# the wake rows' (wake_step_floor): their states are about 1e-3, and the loads can be strongly
# nonlinear in the inflow; 1e-6 agrees with the complex step to about 1e-11 (tested)
_WAKE_JACOBIAN_STEP = 1e-6


def _structural_jacobian(sysm: RotorSystem, complex_step: bool = False) -> np.ndarray:
    """Jacobian (2n x 2n) of one blade's structural dynamics about the zero state
    (aerodynamics off, zero pitch), through the same compiled right-hand side.

    In real arithmetic by default: Richardson-extrapolated central differences, steps
    h = ``_JACOBIAN_STEP`` and h/2 per state, one batch of 8n evaluations (within 1e-13 of
    the largest entry of the complex-step one, tested; a rotor's first build then compiles
    the float64 path only, not the complex one). With ``complex_step`` the complex-step
    derivative (exact to round-off)."""
    n2 = 2 * sysm.n_modes
    sysm = dataclasses.replace(sysm, advance_ratio=0.0, uniform_inflow=0.0)
    if complex_step:
        h = 1e-30
        x = np.zeros((n2, sysm.n_states), dtype=complex)
        x[np.arange(n2), np.arange(n2)] = 1j * h
        dx = _evaluate(sysm, 0.0, x, np.zeros((n2, 4), complex), want_dx=True, aero=False)[0]
        return (dx[:, :n2].imag / h).T
    zeros = np.zeros((4 * n2, 4))
    return _difference_jacobian(
        lambda x: _evaluate(sysm, 0.0, x, zeros, want_dx=True, aero=False)[0][:, :n2],
        np.zeros(sysm.n_states), np.arange(n2), _JACOBIAN_STEP)


def _difference_jacobian(fun, x0: np.ndarray, idx: np.ndarray, h: float) -> np.ndarray:
    """d fun / d x[idx] at x0 (n_out, len(idx)) by Richardson-extrapolated central differences
    (steps h and h/2; error O(h^4)): ``fun`` maps states (4 len(idx), n) to (4 len(idx),
    n_out), one batch of real evaluations."""
    k = len(idx)
    steps = np.array([h, -h, 0.5 * h, -0.5 * h])
    x = np.tile(np.asarray(x0, dtype=float), (4 * k, 1))
    x[np.arange(4 * k), np.repeat(idx, 4)] += np.tile(steps, k)
    d = np.asarray(fun(x)).reshape(k, 4, -1)
    wide = (d[:, 0] - d[:, 1]) / (2.0 * h)                  # O(h^2)
    narrow = (d[:, 2] - d[:, 3]) / h
    return ((4.0 * narrow - wide) / 3.0).T


# the Model of a system that has none on it yet (a rotor being assembled, whose step floors
# and structural operator evaluate it several times): built once per object, dropped with it
_MODELS: dict[int, tuple[weakref.ref, Any]] = {}


def _model(sysm: RotorSystem):
    """The compiled functions' view of the rotor (built once per rotor, kept on it; for a
    system without one, built once per object: a frozen system's Model never changes)."""
    m = sysm.model
    if m is not None:
        return m
    key = id(sysm)
    hit = _MODELS.get(key)
    if hit is not None and hit[0]() is sysm:
        return hit[1]
    m = equations.model_of(sysm)
    _MODELS[key] = (weakref.ref(sysm, lambda _, k=key: _MODELS.pop(k, None)), m)
    return m


def _batch_inputs(sysm: RotorSystem, psi, x, u):
    """Arrays of one dtype for the compiled functions: psi, mu (B,) real; x (B, n), u (B, 4),
    held (B,) float64, or complex128 if any input is complex (complex-step derivatives)."""
    x = np.asarray(x)
    if x.ndim != 2 or x.shape[1] != sysm.n_states:
        raise ValueError(f"x must have shape (B, {sysm.n_states}), got {x.shape}")
    bsz = x.shape[0]
    held = np.asarray(sysm.uniform_inflow)
    dt = np.result_type(x, np.asarray(u), held, np.float64)
    dt = np.complex128 if np.issubdtype(dt, np.complexfloating) else np.float64
    # writable C-ordered arrays (numba compiles one version per array type: a read-only
    # broadcast view would be a second one)
    x = np.require(x, dtype=dt, requirements="CW")
    return (_filled((bsz,), float, np.asarray(psi, dtype=float)), x, _filled((bsz, 4), dt, u),
            _filled((bsz,), float, np.asarray(sysm.advance_ratio, float)),
            _filled((bsz,), dt, held))


def _filled(shape: tuple, dtype, value) -> np.ndarray:
    """A new C-ordered array of ``shape`` holding ``value`` broadcast to it (a shape that does
    not broadcast is numpy's ValueError)."""
    out = np.empty(shape, dtype)
    out[...] = value
    return out


_NO_FACTOR = np.zeros((1, 1, 1))


def _evaluation_call(sysm: RotorSystem, psi, x, u, want_dx: bool, want_hub: bool, aero: bool,
                     want_sections: bool) -> tuple[int, tuple, tuple, tuple]:
    """The arguments of the compiled driver in its evaluation mode (n_steps = -1): the batch
    size, its head and tail arguments (``parallel.run_split``) and the outputs (dx (B, n),
    hub (B, 6), sections (B, Q, 12, K), each None when not wanted)."""
    psi, x, u, mu, held = _batch_inputs(sysm, psi, x, u)
    bsz = x.shape[0]
    dx = np.empty_like(x) if want_dx else np.empty((bsz, 1), x.dtype)
    hub = np.empty((bsz, 6), x.dtype)
    k = max(sysm.blade.quad_a.x.size, sysm.n_modes)
    sec = (np.zeros((bsz, sysm.n_blades, 12, k), x.dtype) if want_sections
           else np.zeros((1, 1, 12, 1), x.dtype))
    what = ((equations.EVAL_DX if want_dx else 0) | (equations.EVAL_HUB if want_hub else 0)
            | (equations.EVAL_AERO if aero else 0)
            | (equations.EVAL_SECTIONS if want_sections else 0))
    # h, the wake's integrating factor and record are not read in the evaluation mode
    m = _model(sysm)
    return bsz, (m, m.section), (-1, 0.0, psi, x, u, mu, held, _NO_FACTOR, _NO_FACTOR, False,
                                 dx[None], False, hub, what, sec), (
        dx if want_dx else None, hub if want_hub else None, sec if want_sections else None)


def _evaluate(sysm: RotorSystem, psi, x, u, want_dx: bool = False, want_hub: bool = False,
              aero: bool = True, want_sections: bool = False):
    """(dx (B, n) or None, hub (B, 6) or None, sections (B, Q, 12, K) or None)."""
    bsz, head, tail, outputs = _evaluation_call(sysm, psi, x, u, want_dx, want_hub, aero,
                                                want_sections)
    # the one compiled driver, in its evaluation mode
    compile_ahead.wait(tail[3].dtype)                     # tail[3]: the states x
    run_split(equations.run_batch, bsz, bsz, head, tail)
    return outputs


def run_batch_signature(sysm: RotorSystem, dtype: type = np.complex128) -> tuple:
    """The numba argument types of the compiled driver ``equations.run_batch`` for this
    rotor's states of ``dtype`` (float64 or complex128): the signature that a call of either
    of its modes (an evaluation, a Lawson integration) compiles, for
    :mod:`rotor_gym.model.compile_ahead`. Builds the arguments of a one-member evaluation
    without running it."""
    x = np.zeros((1, sysm.n_states), dtype)
    bsz, head, tail, _ = _evaluation_call(sysm, 0.0, x, np.zeros(4, dtype), True, False, True,
                                          False)
    return tuple(typeof(a) for a in (*head, 0, bsz, *tail))


def _blade_azimuths(psi, sysm: RotorSystem) -> np.ndarray:
    psi = np.asarray(psi, dtype=float)
    return (psi[:, None] if psi.ndim else psi) + sysm.blade_psi


def rhs(psi, x: np.ndarray, u: np.ndarray, sysm: RotorSystem, aero: bool = True
        ) -> np.ndarray:
    """State derivative dx/dpsi of the rotor, batched (the compiled physics of
    :mod:`rotor_gym.model.equations`).

    Parameters
    ----------
    psi : azimuth of blade 1 (rad, = Omega t), scalar or shape (B,).
    x : states, shape (B, n_states) (layout in ``RotorSystem.state_labels``); real or complex.
    u : controls (theta_0, theta_1c, theta_1s, alpha_s) in rad, shape (B, 4) or (4,).
    sysm : the rotor system from :func:`build_rotor`.
    aero : False leaves out every aerodynamic load: the blades' structure alone, and the wake
        decaying without forcing (for checks of the structure and of the wake's own decay).

    Returns
    -------
    dx/dpsi, shape (B, n_states), float64 or complex128.

    Raises
    ------
    ValueError
        A finite state and controls gave a non-finite derivative: a section with zero
        relative velocity (U_T = U_P = 0, where the lift has no direction) or an overflow.
        (The integrators do not refuse: there a non-finite rotor dies, see
        :mod:`rotor_gym.numerics.integrators`.)
    """
    return _refuse_non_finite(_evaluate(sysm, psi, x, u, want_dx=True, aero=aero)[0], x, u,
                              "rhs: the state derivative")


def _refuse_non_finite(out: np.ndarray, x, u, what: str) -> np.ndarray:
    """``out`` (B, k), unless a member with a finite state and finite controls has a
    non-finite entry: then one line naming the member (ValueError)."""
    bad = ~np.all(np.isfinite(out), axis=1)
    if bad.any():
        xb = np.asarray(x).reshape(out.shape[0], -1)
        ub = np.broadcast_to(np.asarray(u), (out.shape[0], 4))
        bad &= np.all(np.isfinite(xb), axis=1) & np.all(np.isfinite(ub), axis=1)
        if bad.any():
            raise ValueError(f"{what} is not finite at a finite state and controls (batch "
                             f"member {int(np.flatnonzero(bad)[0])}): a section with zero "
                             "relative velocity (U_T = U_P = 0: the lift has no direction) or an "
                             "overflow; the model cannot serve this point")
    return out


def wake_forcing(sysm: RotorSystem, psi_b: np.ndarray, load: np.ndarray) -> np.ndarray:
    """The wake states' forcing [K]^-1 tau / 2 of prescribed normal loads, through the same
    compiled code as the right-hand side: ``load`` (Q', G) = Lbar = L / (rho Omega^2 R^3)
    per span at the aerodynamic points of Q' blades at azimuths ``psi_b`` (Q',), any Q'.
    Returns (n_wake_states,)."""
    m = _model(sysm)
    load = np.asarray(load, dtype=float)
    out = np.zeros(max(sysm.wake.n_states, 1))
    tab = np.zeros(max(sysm.wake.n_states, 1))
    tau = np.zeros_like(tab)
    for q, p in enumerate(np.asarray(psi_b, dtype=float)):
        equations._harmonics_row(m.wake_v[equations.W_R], m.wake_v[equations.W_SINE], m.nw,
                                 float(p), math.cos(p), math.sin(p), tab)
        equations.add_wake_forcing(m.w_G, m.nw, tab, load[q] * sysm.blade.quad_a.w, tau, out)
    return out[:sysm.wake.n_states]


#: Rows of the section output of the compiled evaluation, by name.
_SECTION_ROWS = ("f2", "f3", "vp_a", "wp_a", "v_a", "w_a", "lam", "ut", "up", "alpha",
                 "phi_a")


def evaluate(psi, x: np.ndarray, u: np.ndarray, sysm: RotorSystem) -> dict:
    """Section quantities at the aerodynamic points of every blade, (B, Q, G) each: section
    loads f2 (in plane, toward the leading edge) and f3 (normal, up) per span by
    m Omega^2 R, deflections v_a, w_a and slopes vp_a, wp_a (by R), total inflow lam, the
    velocities ut and up (up at the three-quarter chord where the pitch-rate terms are on),
    the angle of attack alpha (rad) and the elastic twist phi_a (rad); modal accelerations
    qdd (B, Q, n) and the blade azimuths psi_b. For output and plots, not for integration."""
    _, _, sec = _evaluate(sysm, psi, x, u, want_sections=True)
    na = sysm.blade.quad_a.x.size
    out = {name: sec[:, :, k, :na].real for k, name in enumerate(_SECTION_ROWS)}
    # the row holds the section pitch; the angle of attack subtracts the inflow angle
    out["alpha"] = out["alpha"] - np.arctan2(out["up"], out["ut"])
    out["qdd"] = sec[:, :, 11, :sysm.n_modes]
    out["psi_b"] = _blade_azimuths(psi, sysm)
    return out


@dataclass(frozen=True)
class HubLoads(Mapping):
    """Hub loads in shaft axes (x aft, y to the advancing side, z up along the shaft): the one
    type for instantaneous, revolution-mean and trimmed loads.

    Coefficients on rho (Omega R)^2 pi R^2 (forces) and rho (Omega R)^2 pi R^3 (moments), by
    force summation of aerodynamic and inertial blade loads: CT thrust (+z), CH H-force (+x,
    aft), CY side force (+y), CQ torque required to turn the rotor, CMx moment about +x
    (positive lifts the advancing side), CMy moment about +y (positive nose up). Each field is
    an array of shape (B,) for a batch, or a float for one rotor (``TrimResult.loads``). It is
    also a read-only mapping ``loads["CT"]`` in the order of ``LOAD_NAMES``; ``as_array()``
    stacks the fields on a last axis of 6 (the layout the integrators return).
    """

    CT: np.ndarray
    CH: np.ndarray
    CY: np.ndarray
    CQ: np.ndarray
    CMx: np.ndarray
    CMy: np.ndarray

    def as_array(self) -> np.ndarray:
        """(..., 6) in the order CT, CH, CY, CQ, CMx, CMy."""
        return np.stack([self.CT, self.CH, self.CY, self.CQ, self.CMx, self.CMy], axis=-1)

    @classmethod
    def from_array(cls, loads: np.ndarray) -> HubLoads:
        """From (..., 6) in the order of ``LOAD_NAMES``; a (6,) array gives floats."""
        a = np.asarray(loads)
        if a.ndim == 1:
            return cls(*(float(v) for v in a))
        return cls(*np.moveaxis(a, -1, 0))

    def __getitem__(self, name: str):
        if name not in LOAD_NAMES:
            raise KeyError(f"{name!r} is not a hub load; loads are {', '.join(LOAD_NAMES)}")
        return getattr(self, name)

    def __iter__(self):
        return iter(LOAD_NAMES)

    def __len__(self) -> int:
        return len(LOAD_NAMES)


def hub_loads(psi, x: np.ndarray, u: np.ndarray, sysm: RotorSystem) -> HubLoads:
    """Instantaneous hub loads (see :class:`HubLoads`) of a batch of states (B, n_states),
    by force summation of the aerodynamic and inertial section loads. Raises ValueError as
    :func:`rhs` does where a finite state gives non-finite loads."""
    return HubLoads(*_refuse_non_finite(_evaluate(sysm, psi, x, u, want_hub=True)[1], x, u,
                                        "hub_loads: the hub loads").T)
