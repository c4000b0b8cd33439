"""Step-size convergence of the Floquet decay rates (Lawson-RK4): the baseline 2-2-2 rotor at
mu = 0.4, C_T/sigma = 0.1, Peters-He S = 3 with M = 4 and 9, at 36 .. 288 steps per
revolution. The table in docs/numerics.md comes from this script."""

from __future__ import annotations

from _common import report

from rotor_gym import floquet, load_config

MODES = ("lag1-regressive", "lag1-collective", "lag1-progressive", "flap1-regressive",
         "torsion1-collective")


def main() -> None:
    rows = []
    for m in (4, 9):
        for spr in (36, 48, 72, 144, 288):
            fl = floquet(load_config(overrides={
                "wake.model": "peters-he", "wake.harmonics": m, "wake.shape_functions": 3,
                "flight.advance_ratio": 0.4, "numerics.steps_per_rev": spr}))
            row = {"M": m, "steps/rev": spr}
            row.update({name: fl.mode(name).real_part for name in MODES})
            rows.append(row)
    report("convergence", rows, note="real parts per rev; 288 steps/rev is the reference")


if __name__ == "__main__":
    main()
