"""Cost of the compiled physics against the number of wake states: simulated revolutions per
second at batch 1 on one thread (72 Lawson-RK4 steps = 288 right-hand sides per revolution),
for the baseline rotor with each inflow model and Peters-He M = 0..15 (S = 3); the fitted
exponent of time per revolution against the number of states; the floating-point operations a
revolution costs (counted from the loops of rotor_gym.model.equations) and the GFLOP/s
reached, against this machine's peak. Each figure is reported beside Pendulum-v1 steps/s
measured in the same run."""

from __future__ import annotations

import os

import numpy as np
from _common import best_of, pendulum_rate, report

from rotor_gym import build_rotor, load_config
from rotor_gym.numerics.integrators import propagate

CASES = [("uniform", 0), ("pitt-peters", 0)] + [("peters-he", m) for m in (0, 2, 4, 6, 9, 12, 15)]
PEAK_GFLOPS_PER_CORE = 2.5 * 16     # ~2.5 GHz x 2 FMA units x 4 doubles (AVX2), per core


def flops_per_rhs(sysm) -> float:
    """Multiply-adds (2 flops each) of one right-hand side, from the loops of the core."""
    m = sysm.model
    blade = (2 * m.n * m.ncols           # f = x @ S_lin (dense bound; zeros are skipped)
             + 2 * m.Ns * m.Ns           # running integrals
             + m.nfields * m.n           # projection of the nonlinear fields
             + m.Na * 40)                # section aerodynamics (about 40 flops a point)
    nc, ns = m.n_cos, m.nw - m.n_cos      # wake blocks: cosine, sine states
    wake = 0
    if m.nw:
        wake = (m.kc * m.rank_c + m.ks * m.rank_s                 # Chebyshev coefficients
                + m.rank_c * nc * nc + m.rank_s * ns * ns          # L^-1 assembled
                + nc * nc + ns * ns                                # L^-1 z
                + m.Q * m.Na * m.nw * 2)                           # inflow and forcing
    lawson = 4 * (2 * m.n) ** 2 * m.Q + 4 * (nc * nc + ns * ns)     # E x products per stage
    #                                                                 (the wake's by block)
    return 2.0 * (m.Q * blade + wake + lawson)


def main() -> None:
    os.environ["ROTOR_GYM_THREADS"] = "1"
    pend = pendulum_rate()
    rows = []
    for model, mh in CASES:
        over = {"wake.model": model, "wake.harmonics": mh, "flight.advance_ratio": 0.4}
        sysm = build_rotor(load_config(overrides=over))
        x = sysm.zero_state(1)
        x[:, sysm.n_blade_states:] = sysm.wake.guess(0.03)
        u = np.array([[0.25, 0.04, -0.18, 0.13]])
        spr = sysm.steps_per_rev
        propagate(sysm, x, u, 0.0, spr)                         # compile / warm up
        t = best_of(lambda x=x, u=u, s=sysm, k=spr: propagate(s, x, u, 0.0, 10 * k)) / 10
        fl = flops_per_rhs(sysm) * 4 * spr
        rows.append({"wake": model if model != "peters-he" else f"peters-he M={mh} S=3",
                     "states": sysm.n_states, "steps/rev": spr, "rev/s": 1.0 / t,
                     "rev/s / pendulum steps/s": (1.0 / t) / pend,
                     "Mflop/rev": fl / 1e6, "GFLOP/s": fl / t / 1e9,
                     "fraction of one core's peak": fl / t / 1e9 / PEAK_GFLOPS_PER_CORE})
    ph = [r for r in rows if r["wake"].startswith("peters-he")]
    n = np.log([r["states"] for r in ph])
    tt = np.log([1.0 / r["rev/s"] for r in ph])
    exponent = float(np.polyfit(n, tt, 1)[0])
    report("rhs", rows, note=f"one thread, mu = 0.4; Pendulum-v1 {pend:.0f} steps/s in this "
                             f"run; time per revolution ~ n_states^{exponent:.2f} over "
                             "Peters-He M = 0..15")


if __name__ == "__main__":
    main()
