"""The source study's statements, checked in trend (physics reference, section 1): lag damping
of the three multiblade lag modes against the number of wake harmonics M (S = 3), against the
blade model (2-2-2, 3-3-3, 4-4-4), Peters-He (1, 1) against Pitt-Peters, and the effect of the
wake on each mode, at mu = 0.4 (and 0) with C_T/sigma = 0.1 and 0.2."""

from __future__ import annotations

from _common import report

from rotor_gym import floquet, load_config

LAG = ("lag1-regressive", "lag1-collective", "lag1-progressive")


def lag_damping(**ov) -> dict:
    fl = floquet(load_config(overrides={k.replace("__", "."): v for k, v in ov.items()}))
    return {m: fl.mode(m).real_part for m in LAG} | {
        "torsion2-collective": fl.mode("torsion2-collective").real_part,
        "flap1-regressive": fl.mode("flap1-regressive").real_part}


def main() -> None:
    rows = []
    for mu in (0.0, 0.4):
        for ct in (0.1, 0.2):
            base = {"flight__advance_ratio": mu, "flight__thrust_level": ct}
            cases = [("uniform", {"wake__model": "uniform"}),
                     ("pitt-peters", {"wake__model": "pitt-peters"}),
                     ("peters-he M=1 S=1", {"wake__model": "peters-he", "wake__harmonics": 1,
                                            "wake__shape_functions": 1})]
            cases += [(f"peters-he M={m} S=3", {"wake__model": "peters-he", "wake__harmonics": m,
                                                "wake__shape_functions": 3})
                      for m in (2, 4, 6, 9, 12)]
            for name, ov in cases:
                rows.append({"mu": mu, "CT/sigma": ct, "wake": name,
                             **lag_damping(**base, **ov)})
    for modes in (2, 3, 4):
        rows.append({"mu": 0.4, "CT/sigma": 0.1, "wake": f"peters-he M=9 S=3, {modes}-{modes}-"
                     f"{modes} blade", **lag_damping(
                         flight__advance_ratio=0.4, wake__model="peters-he",
                         blade__flap_modes=modes, blade__lag_modes=modes,
                         blade__torsion_modes=modes, numerics__gauss_points=20)})
    report("study_trends", rows, note="real parts per rev (negative: damped)")


if __name__ == "__main__":
    main()
