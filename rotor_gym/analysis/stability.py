"""Floquet stability of the trimmed rotor: every structural and wake state perturbed.

The transition matrix is computed about the periodic response with the controls held fixed,
at the converged trim (never an intermediate Newton Jacobian), by complex-step
differentiation of the integrator over one blade passage T/Q: G = P Phi(2 pi / Q), P the blade
permutation, so that Phi(2 pi) = P^-Q G^Q and the exponents eta = Q ln(z) / (2 pi) of the
multipliers z = eig(G) are per rad of azimuth (per rev, by Omega) with Im(eta) known modulo
Q/rev, i.e. fixed-frame frequencies (Peters & Hohenemser 1971; Peters 1994). The 1/rev
(here Q/rev) ambiguity is resolved from the harmonic content of the eigen-solution's multiblade
coordinates over the period; modes are labelled by degree of freedom and multiblade kind from
their multiblade content (a one-to-one assignment, scipy's linear_sum_assignment).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from rotor_gym.analysis.multiblade import mbc_kinds, mbc_matrix
from rotor_gym.analysis.shooting import TrimResult, blade_permutation, shooting_steps, trim
from rotor_gym.config import Config
from rotor_gym.model.system import RotorSystem, rhs, structural_stiffness
from rotor_gym.numerics.derivatives import _CS_STEP
from rotor_gym.numerics.integrators import propagate
from rotor_gym.parallel import blas_single_thread

__all__ = ["FloquetResult", "Mode", "floquet", "transition_matrix", "kind_names",
           "mode_names"]


@dataclass(frozen=True)
class Mode:
    """One Floquet mode: ``dof`` (flap1, lag1, torsion1, ..., or wake), multiblade ``kind``
    (collective, regressive, progressive, differential, regressive2, progressive2, ... or
    wake), ``real_part`` (per rev: decay rate with sign, negative is stable), fixed-frame
    ``frequency`` (per rev, >= 0), ``damping_ratio`` = -real_part / |eta|, the exponent
    ``exponent`` (complex, per rev), the index of its multiplier, and ``whirl``: +1 if the
    cyclic whirl coordinate q_c + i q_s of the mode turns with the rotor, -1 against it, 0 for
    collective, differential and wake modes. ``content``: the share of each blade degree of
    freedom (in the order of ``RotorSystem.blade.labels``) in the mode's multiblade content
    at its dominant harmonic, weighted by the square root of the modal stiffness: the measure
    the labeller assigns names by (sums to 1; empty for a mode without blade part)."""

    dof: str
    kind: str
    real_part: float
    frequency: float
    damping_ratio: float
    exponent: complex
    index: int
    whirl: int = 0
    content: tuple[float, ...] = ()

    @property
    def name(self) -> str:
        return self.dof if self.kind == "wake" else f"{self.dof}-{self.kind}"


@dataclass(frozen=True)
class FloquetResult:
    """Floquet analysis of a trimmed rotor.

    ``transition`` G over one blade passage (or Phi(2 pi) if steps_per_rev is not a multiple
    of Q; ``period`` says which), ``multipliers`` eig(G), raw ``exponents`` ln(z)/period
    (per rev), ``eigenvectors`` (columns), ``modes`` one per oscillatory pair or real root
    (positive-frequency member), ``liouville_error`` = |det G / exp(int tr A) - 1|.
    """

    transition: np.ndarray
    period: float
    permuted: bool
    multipliers: np.ndarray
    exponents: np.ndarray
    eigenvectors: np.ndarray
    modes: tuple[Mode, ...]
    liouville_error: float
    trim: TrimResult | None
    system: RotorSystem

    def monodromy(self) -> np.ndarray:
        """Phi(2 pi), the transition matrix over one revolution: G^Q when the blade
        permutation was used (Phi(2 pi) = (P Phi(2 pi / Q))^Q for identical blades)."""
        if not self.permuted:
            return self.transition
        return np.linalg.matrix_power(self.transition, self.system.n_blades)

    def mode(self, name: str) -> Mode:
        """The mode called e.g. ``"lag1-regressive"``."""
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"no mode {name!r}; modes are {', '.join(m.name for m in self.modes)}")

    def table(self) -> list[dict]:
        rpm = self.system.config.rotor.speed_rpm
        rows = []
        for m in self.modes:
            row = {"mode": m.name, "dof": m.dof, "kind": m.kind, "real_part": m.real_part,
                   "frequency": m.frequency, "damping_ratio": m.damping_ratio}
            if rpm:
                om = 2 * np.pi * rpm / 60
                row["sigma_per_s"] = m.real_part * om
                row["frequency_hz"] = m.frequency * rpm / 60
            rows.append(row)
        return rows


def kind_names(blades: int) -> list[tuple[str, int, int]]:
    """Labels of multiblade kinds: (name, harmonic n, whirl sign (+1 progressive, -1
    regressive, 0 collective/differential))."""
    out = [("collective", 0, 0)]
    for kind, n in mbc_kinds(blades):
        if kind == "cos":
            suffix = "" if n == 1 else str(n)
            out += [(f"regressive{suffix}", n, -1), (f"progressive{suffix}", n, +1)]
        elif kind == "differential":
            out.append(("differential", n, 0))
    return out


def mode_names(sysm: RotorSystem) -> list[str]:
    """Names of the structural multiblade modes of a rotor ("flap1-regressive", ...), in the
    order degree of freedom, then multiblade kind."""
    return [f"{dof}-{kind}" for dof in sysm.blade.labels
            for kind, _, _ in kind_names(sysm.n_blades)]


def transition_matrix(sysm: RotorSystem, x0: np.ndarray, u: np.ndarray,
                      record: bool = False):
    """G = d(P x(T_p)) / d x(0) at (x0, u) by complex step (exact to round-off), and the
    recorded complex trajectories (steps + 1, n, n) if ``record``."""
    n = sysm.n_states
    steps, permute = shooting_steps(sysm)
    xs = np.tile(np.asarray(x0, dtype=complex), (n, 1))
    xs[np.arange(n), np.arange(n)] += 1j * _CS_STEP
    uu = np.tile(np.asarray(u, dtype=float), (n, 1))
    traj = propagate(sysm, xs, uu, 0.0, steps, record=True)
    end = blade_permutation(traj[-1], sysm) if permute else traj[-1]
    g = (end.imag / _CS_STEP).T
    if record:
        return g, traj.imag / _CS_STEP, permute
    return g


def _trace_integral(sysm: RotorSystem, traj_real: np.ndarray, u: np.ndarray) -> float:
    """int tr(A) dpsi over the period along the periodic orbit (composite Simpson/trapezoid
    on the integrator grid), tr A by complex step, the directions batched. A blade
    displacement's own derivative is its velocity, so its diagonal entry is exactly zero:
    only the velocity and wake directions are evaluated."""
    n, nm = sysm.n_states, sysm.n_modes
    h = sysm.lawson_step
    npts = traj_real.shape[0]
    dirs = np.array([i for i in range(n)
                     if i >= sysm.n_blade_states or (i % (2 * nm)) >= nm])
    k = dirs.size
    x = np.repeat(traj_real.astype(complex), k, axis=0)
    idx = np.tile(dirs, npts)
    x[np.arange(x.shape[0]), idx] += 1j * _CS_STEP
    psi = np.repeat(h * np.arange(npts), k)
    f = rhs(psi, x, np.tile(u, (x.shape[0], 1)), sysm)
    tr = (f[np.arange(x.shape[0]), idx].imag / _CS_STEP).reshape(npts, k).sum(axis=1)
    w = np.full(npts, h)
    if (npts - 1) % 2 == 0:
        w = h / 3 * np.where(np.arange(npts) % 2 == 1, 4.0, 2.0)
        w[0] = w[-1] = h / 3
    else:
        w[0] = w[-1] = h / 2
    return float(w @ tr)


@blas_single_thread
def floquet(case: Config | RotorSystem | TrimResult) -> FloquetResult:
    """Floquet analysis of all structural and wake states about the trimmed periodic
    response (a configuration is trimmed first with its ``trim.mode``)."""
    tr = case if isinstance(case, TrimResult) else trim(case)
    sysm = tr.system
    x0, u = tr.state, tr.controls
    g, traj_d, permute = transition_matrix(sysm, x0, u, record=True)
    steps, _ = shooting_steps(sysm)
    period = steps * sysm.lawson_step
    z, vec = np.linalg.eig(g)
    eta = np.log(z.astype(complex)) / period
    # Liouville: det(G) = det(P) exp(int tr A); det(P) = 1 (even-sized cyclic block shift)
    orbit = tr.history.x[:steps + 1, 0, :]           # the periodic response, same grid
    log_det_expected = _trace_integral(sysm, orbit, u)
    sign, logdet = np.linalg.slogdet(g)
    liouville = float(abs(sign * np.exp(logdet - log_det_expected) - 1.0))
    modes = _identify(sysm, eta, vec, traj_d, period, permute)
    return FloquetResult(transition=g, period=period, permuted=permute, multipliers=z,
                         exponents=eta, eigenvectors=vec, modes=modes,
                         liouville_error=liouville, trim=tr, system=sysm)


def _identify(sysm, eta, vec, traj_d, period, permute) -> tuple[Mode, ...]:
    """Label modes by degree of freedom and multiblade kind; resolve fixed-frame frequency."""
    n, nb, q, nm = sysm.n_states, sysm.n_blade_states, sysm.n_blades, sysm.n_modes
    steps = traj_d.shape[0] - 1
    psi = sysm.lawson_step * np.arange(steps + 1)
    # eigen-solutions along the period, blade displacements only: x_v(psi) = Phi(psi) v,
    # traj_d[t, j] the response to e_j (a matrix product: einsum's loop took 20 % of floquet)
    disp = np.arange(nb).reshape(q, 2, nm)[:, 0, :].ravel()      # blade displacement states
    blades = (np.swapaxes(traj_d[:, :, disp], 1, 2) @ vec)        # (t, Q nm, mode)
    blades = np.swapaxes(blades, 1, 2).reshape(steps + 1, n, q, nm)
    weight = np.sqrt(np.maximum(np.diag(structural_stiffness(sysm)), 1e-12))
    tmat = mbc_matrix(q, psi)                            # (t, Q, Q)
    mb = (tmat[:, None] @ blades) * weight               # (t, mode, Q, nm)
    # ambiguity of Im(eta): modulo 2 pi / period; dominant harmonic of the periodic part
    omega_p = 2 * np.pi / period
    decay = np.exp(-np.outer(psi, eta))                  # (t, mode)
    periodic = mb * decay[:, :, None, None]
    spec = np.fft.fft(periodic[:-1], axis=0)             # harmonics k omega_p
    kh = np.fft.fftfreq(steps, d=1.0 / steps)
    cols = np.arange(n)
    diff_row = [i for i, (k, _) in enumerate(mbc_kinds(q)) if k == "differential"]
    if permute and diff_row:
        # The differential collective (even Q) changes sign under the blade permutation, so
        # its multiplier over a passage is -exp(lambda 2 pi / Q): Im(eta) = w + Q/2 (mod Q).
        # Its periodic part sits at half harmonics; modulated by exp(i Q psi / 2) it sits on
        # whole ones again, and w = Im(eta) - Q/2 + k omega_p.
        r = diff_row[0]
        others = [i for i in range(q) if i != r]
        spec_d = np.fft.fft((periodic[:, :, r, :]
                             * np.exp(0.5j * q * psi)[:, None, None])[:-1], axis=0)
        p_oth = (np.abs(spec[:, :, others, :]) ** 2).sum(axis=(2, 3))
        p_dif = (np.abs(spec_d) ** 2).sum(axis=2)
        k_oth, k_dif = np.argmax(p_oth, axis=0), np.argmax(p_dif, axis=0)
        is_diff = p_dif[k_dif, cols] > p_oth[k_oth, cols]
        kbest = np.where(is_diff, k_dif, k_oth)
        freq_full = eta.imag + kh[kbest] * omega_p - np.where(is_diff, 0.5 * q, 0.0)
        # multiblade content at the dominant harmonic (the fixed-frame mode shape)
        mb0 = spec[kbest, cols] / steps                  # (mode, Q, nm)
        mb0[is_diff] = 0.0
        mb0[is_diff, r] = spec_d[kbest[is_diff], cols[is_diff]] / steps
    else:
        power = (np.abs(spec) ** 2).sum(axis=(2, 3))     # (k, mode)
        kbest = np.argmax(power, axis=0)
        freq_full = eta.imag + kh[kbest] * omega_p
        # multiblade content of each mode: its dominant harmonic (the fixed-frame mode shape)
        mb0 = spec[kbest, cols] / steps                  # (mode, Q, nm)
    # structural or wake: the eigenvector's own blade and wake parts at psi = 0, in the same
    # (state) units. (A stiffness-weighted multiblade blade part against the unweighted wake
    # part let a -20/rev wake root with 7 % blade content outrank the physical
    # flap1-collective mode at M = 14, mu = 0.4: docs/study.md.)
    wake_part = np.linalg.norm(vec[nb:], axis=0)
    blade_part = np.linalg.norm(vec[:nb], axis=0)
    n_struct = 2 * q * nm
    frac = blade_part / (blade_part + wake_part + 1e-300)
    order = np.argsort(-frac)
    struct = np.zeros(n, dtype=bool)
    struct[order[:n_struct]] = True
    kinds = kind_names(q)
    mk = mbc_kinds(q)
    row_of = {(k, h): i for i, (k, h) in enumerate(mk)}
    # Slots (dof, kind). A complex member whose cyclic content is in q_c - i q_s has the
    # rotating-frame frequency w_R = w + n (regressive: fixed-frame w_R - n), one in
    # q_c + i q_s has w_R = w - n (progressive: w_R + n); only the member with w_R >= 0 of a
    # conjugate pair can fill a slot, so each pair is reported once, under its usual name
    # (the regressive lag mode of a soft in-plane rotor is regressive at 1 - w_lag).
    slots = [(dof, kn) for dof in sysm.blade.labels for kn in kinds]

    def slot_scores(idx: list[int]) -> np.ndarray:
        out = np.zeros((len(idx), len(slots)))
        for a, i in enumerate(idx):
            m = mb0[i]                                   # (Q, nm)
            w = freq_full[i]
            for b_, (dof, (kname, harm, whirl)) in enumerate(slots):
                j = sysm.blade.labels.index(dof)
                if whirl == 0:
                    key = ("collective", 0) if kname == "collective" else ("differential", harm)
                    val = 2.0 * abs(m[row_of[key], j]) ** 2
                    ok = w >= -1e-9
                else:
                    qc, qs = m[row_of[("cos", harm)], j], m[row_of[("sin", harm)], j]
                    val = abs(qc + whirl * 1j * qs) ** 2 / 2.0
                    ok = (w - whirl * harm) >= -1e-9
                out[a, b_] = val if ok else 0.0
            out[a] /= np.abs(mb0[i]).__pow__(2).sum() + 1e-300
        return out

    cand = [i for i in range(n) if struct[i]]
    score = slot_scores(cand)
    rows, cols = linear_sum_assignment(-score)
    # A slot that only a candidate unable to fill it could take (score 0: e.g. the conjugate
    # member of a mode already named, whose frequency cannot be that slot's) stays open, and
    # the open slots are offered to the remaining modes, weighted by their blade share, one
    # member per conjugate pair: a structural mode ranked below a wake mode by blade share
    # is found there (fig5, torsion 2.5/rev: the conjugate of torsion2-progressive once took
    # the torsion1-progressive slot; docs/study.md).
    taken = {cand[a]: b_ for a, b_ in zip(rows, cols) if score[a, b_] > 1e-9}
    open_slots = [b_ for b_ in range(len(slots)) if b_ not in taken.values()]
    if open_slots:
        def partner(i: int) -> int | None:
            if abs(eta[i].imag) < 1e-12:
                return None
            d = np.abs(eta - np.conj(eta[i]))
            d[i] = np.inf
            return int(np.argmin(d))
        blocked = set(taken) | {partner(i) for i in taken} | set(cand)
        pool = [i for i in range(n) if i not in blocked]
        if pool:
            sc = slot_scores(pool)[:, open_slots] * frac[pool][:, None]
            r2, c2 = linear_sum_assignment(-sc)
            used: set[int] = set()
            for a, b_ in sorted(zip(r2, c2), key=lambda t: -sc[t[0], t[1]]):
                i = pool[a]
                if sc[a, b_] >= 0.1 and i not in used and partner(i) not in used:
                    taken[i] = open_slots[b_]
                    used |= {i, partner(i)}
            struct[list(used - {None})] = True
    dof_power = (np.abs(mb0) ** 2).sum(axis=1)                      # (mode, nm)
    dof_share = dof_power / np.maximum(dof_power.sum(axis=1, keepdims=True), 1e-300)
    modes = []
    for i, b_ in taken.items():
        dof, (kname, _, sign) = slots[b_]
        # whirl sense of the real motion: the q_c + i q_s part turns as e^{+i w psi} for a
        # progressive member, e^{-i w psi} for a regressive one (w the signed frequency)
        whirl = int(np.sign(freq_full[i]) * sign) if sign else 0
        modes.append(_mode(dof, kname, eta[i], abs(freq_full[i]), i, whirl, dof_share[i]))
    # wake modes: one member of each conjugate pair (non-negative resolved frequency)
    for i in sorted(i for i in range(n) if not struct[i] and freq_full[i] >= -1e-9):
        modes.append(_mode("wake", "wake", eta[i], freq_full[i], i, 0, dof_share[i]))
    modes.sort(key=lambda m: (m.dof == "wake", m.dof, m.frequency))
    return tuple(modes)


def _mode(dof, kind, eta, freq, index, whirl, content=()) -> Mode:
    f = max(float(freq), 0.0)
    mag = np.hypot(eta.real, f)
    return Mode(dof=dof, kind=kind, real_part=float(eta.real), frequency=f,
                damping_ratio=float(-eta.real / mag) if mag > 0 else 0.0,
                exponent=complex(eta.real, f), index=int(index), whirl=whirl,
                content=tuple(float(c) for c in content))
