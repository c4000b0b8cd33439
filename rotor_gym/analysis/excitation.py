"""Mode excitation from the trimmed state and moving-block damping of the decay.

The wind-tunnel procedure (Bousman & Winkler, AIAA 81-0653): stir the cyclic pitch at the
mode's fixed-frame frequency (a rotating pitch vector theta_1c = A cos(w psi), theta_1s =
+-A sin(w psi), turning in the mode's whirl sense), cut the stirring off, and record the decay of
the mode's multiblade coordinate (the complex whirl coordinate q_1c + i q_1s of the blade
degree of freedom for cyclic modes, q_0 for collective, q_d for differential modes), measured
from the periodic trim response. Collective modes are excited with collective pitch
oscillation instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotor_gym.analysis.damping import MovingBlockResult, moving_block
from rotor_gym.analysis.multiblade import mbc_kinds, to_multiblade
from rotor_gym.analysis.shooting import TrimResult, system_to_trim, trim
from rotor_gym.analysis.stability import FloquetResult, floquet, mode_names
from rotor_gym.config import Config, ConfigError
from rotor_gym.model.system import RotorSystem
from rotor_gym.numerics.integrators import step

__all__ = ["ExcitationResult", "excite"]


@dataclass(frozen=True)
class ExcitationResult:
    """Decay record of one excited mode and its moving-block fit.

    ``psi`` (rad) and ``signal`` (complex multiblade coordinate, perturbation from the periodic
    trim response) of the free decay after cut-off; ``floquet_mode`` and ``moving_block`` the
    two estimates; ``decay_rate_floquet`` = -real part (per rev), ``decay_rate_moving_block``
    and their ``relative_difference``.
    """

    mode: str
    psi: np.ndarray
    signal: np.ndarray
    floquet_mode: object
    moving_block: MovingBlockResult
    floquet: FloquetResult

    @property
    def decay_rate_floquet(self) -> float:
        return -self.floquet_mode.real_part

    @property
    def decay_rate_moving_block(self) -> float:
        return self.moving_block.decay_rate

    @property
    def relative_difference(self) -> float:
        return abs(self.decay_rate_moving_block / self.decay_rate_floquet - 1.0)

    def summary(self) -> dict:
        fm = self.floquet_mode
        return {"mode": self.mode, "frequency_floquet": fm.frequency,
                "decay_rate_floquet": self.decay_rate_floquet,
                "decay_rate_moving_block": self.decay_rate_moving_block,
                "frequency_moving_block": abs(self.moving_block.frequency),
                "relative_difference": self.relative_difference,
                "fit_residual": self.moving_block.residual}


def _harmonic(kind: str) -> int:
    """Cyclic harmonic n of a kind name: "regressive" -> 1, "progressive2" -> 2."""
    return int(kind[-1]) if kind[-1].isdigit() else 1


def _coordinate(sysm: RotorSystem, dof: str, kind: str):
    """Function mapping states (N, n) at azimuths psi (N,) to the mode's MBC coordinate."""
    j = sysm.blade.labels.index(dof)
    kinds = mbc_kinds(sysm.n_blades)
    n, q = sysm.n_modes, sysm.n_blades
    if kind in ("collective", "differential"):
        key = ("collective", 0) if kind == "collective" else ("differential", q // 2)
        rows = (kinds.index(key),)
    else:
        harm = _harmonic(kind)
        rows = (kinds.index(("cos", harm)), kinds.index(("sin", harm)))

    def coord(x: np.ndarray, psi: np.ndarray) -> np.ndarray:
        blades = x[:, :sysm.n_blade_states].reshape(x.shape[0], q, 2, n)[:, :, 0, j]
        mb = to_multiblade(blades[..., None], psi)[..., 0]
        if len(rows) == 1:
            return mb[:, rows[0]].astype(complex)
        return mb[:, rows[0]] + 1j * mb[:, rows[1]]

    return coord


def excite(case: Config | RotorSystem | TrimResult, mode: str = "lag1-regressive",
           amplitude: float = np.radians(0.5), stir_revolutions: float = 8.0,
           decay_revolutions: float = 30.0, floquet_result: FloquetResult | None = None
           ) -> ExcitationResult:
    """Excite one mode from the trimmed state and fit its decay with the moving block.

    Parameters
    ----------
    case : configuration, rotor system or trim result (trimmed with ``trim.mode`` if needed).
    mode : Floquet mode name, e.g. "lag1-regressive", "flap1-progressive", "lag1-collective".
    amplitude : stirring pitch amplitude (rad).
    stir_revolutions, decay_revolutions : length of the stirring and of the recorded decay.
    """
    if not (np.isfinite(amplitude) and 0 < amplitude <= np.radians(10.0)):
        raise ConfigError(f"amplitude = {amplitude!r} rad is outside the accepted range "
                          "(0, 10 deg]")
    if not (np.isfinite(stir_revolutions) and 0 < stir_revolutions <= 1000):
        raise ConfigError(f"stir_revolutions = {stir_revolutions!r} is outside the accepted "
                          "range (0, 1000]")
    if not (np.isfinite(decay_revolutions) and 2 < decay_revolutions <= 10000):
        raise ConfigError(f"decay_revolutions = {decay_revolutions!r} is outside the accepted "
                          "range (2, 10000] (the moving block needs several cycles)")
    sysm0 = case.system if isinstance(case, TrimResult) else system_to_trim(case)
    names = mode_names(sysm0)
    if mode not in names:
        raise ConfigError(f"mode {mode!r} is not a mode of this rotor; modes are "
                          f"{', '.join(names)}")
    tr = case if isinstance(case, TrimResult) else trim(sysm0)
    fl = floquet_result if floquet_result is not None else floquet(tr)
    fm = fl.mode(mode)
    sysm = tr.system
    dof, kind = fm.dof, fm.kind
    coord = _coordinate(sysm, dof, kind)
    # whirl sense of the mode: +1 turns with the rotor
    per_hist = tr.history
    x_per = per_hist.x[:-1, 0, :]
    sense = fm.whirl                    # 0 for collective and differential modes
    h = sysm.lawson_step
    spr = sysm.steps_per_rev
    n_stir = int(round(stir_revolutions * spr))
    n_dec = int(round(decay_revolutions * spr))
    u0 = tr.controls.copy()
    x = tr.state[None, :].copy()
    w = fm.frequency
    psi = 0.0
    for i in range(n_stir):
        u = u0.copy()
        ramp = min(1.0, i / max(1, spr))           # one-revolution ramp-in
        if sense == 0:
            u[0] += ramp * amplitude * np.sin(w * psi)
        else:
            u[1] += ramp * amplitude * np.cos(w * psi)
            u[2] += ramp * amplitude * sense * np.sin(w * psi)
        x = step(psi, x, u[None, :], sysm)
        psi += h
    rec = np.empty((n_dec + 1, sysm.n_states))
    rec[0] = x[0]
    psis = psi + h * np.arange(n_dec + 1)
    for i in range(n_dec):
        x = step(psis[i], x, u0[None, :], sysm)
        rec[i + 1] = x[0]
    # perturbation from the periodic response (period 2 pi; the trim history has one rev)
    k = np.rint((psis % (2 * np.pi)) / h).astype(int) % spr
    delta = rec - x_per[k]
    y = coord(delta, psis)
    t = psis - psis[0]
    freq = w if sense >= 0 else -w
    if sense == 0:
        y = y.real
        freq = w if w > 1e-6 else None
    mb = moving_block(t, y, frequency=freq if freq else None)
    return ExcitationResult(mode=mode, psi=psis, signal=y, floquet_mode=fm, moving_block=mb,
                            floquet=fl)
