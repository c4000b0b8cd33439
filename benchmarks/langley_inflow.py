"""The wake against measured inflow: the NASA Langley laser-velocimeter survey (Elliott,
Althoff and Sailey, 1988) at mu = 0.15, 0.23 and 0.35, for every inflow theory.

Each condition (rotor_gym/cases/langley_mu*.toml) is trimmed to the measured thrust with zero
hub moments at the measured shaft angle (``trim(hold_shaft_tilt=True)``) with uniform
momentum inflow, Pitt-Peters and Peters-He over a range of M and S; the time-averaged induced
inflow of the periodic response, evaluated in the disk plane, is compared with the survey's
points inside the disk. Prints a table, writes benchmarks/results/langley_inflow.json
({mu: {model: {rms, mean_error, kx, ky}}, "measured": {kx, ky, ...}}) and the figures
docs/figures/langley_maps_mu*.png and langley_cuts_mu*.png. The data are read from
``$ROTOR_GYM_LANGLEY_DATA`` or ../shared/data/langley-inflow (nothing is copied).

    python benchmarks/langley_inflow.py [--quick] [--no-figures]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from _common import report

from rotor_gym import trim
from rotor_gym.analysis.inflow_survey import (
    LANGLEY_SURVEY,
    SurveyError,
    compare_inflow,
    langley_case,
    langley_data_dir,
    read_inflow_survey,
)

FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures"
HARMONICS = (1, 2, 4, 6, 9, 12)
SHAPES = (1, 2, 3, 5)
CUTS_DEG = (0, 90, 180, 270)
SHOWN_PETERS_HE = "peters-he-M9-S3"      # the study's wake size, beside the best by RMS


def models(quick: bool) -> dict[str, dict]:
    out: dict[str, dict] = {"uniform": {"wake.model": "uniform"},
                            "pitt-peters": {"wake.model": "pitt-peters"}}
    for m in ((2, 4) if quick else HARMONICS):
        for s in ((3,) if quick else SHAPES):
            out[f"peters-he-M{m}-S{s}"] = {"wake.model": "peters-he", "wake.harmonics": m,
                                           "wake.shape_functions": s}
    return out


def control_check() -> dict:
    """C_T of the measured controls flown as given (wind-tunnel trim, Pitt-Peters): the
    README's assignment with the collective read at 0.75 R (the case files) and at the root,
    and the mu = 0.15 and 0.35 sets exchanged."""
    flight = ("collective", "lateral_cyclic", "longitudinal_cyclic", "shaft_tilt")
    cases = {k: langley_case(k) for k in LANGLEY_SURVEY}
    swap = {"0.15": "0.35", "0.35": "0.15", "0.23": "0.23"}

    def thrust(key: str, controls_of: str, collective_shift_deg: float = 0.0) -> float:
        f = cases[controls_of].flight
        over = {f"flight.{n}": getattr(f, n) for n in flight}
        over["flight.collective"] += np.radians(collective_shift_deg)
        over.update({"trim.mode": "wind-tunnel", "wake.model": "pitt-peters"})
        return float(trim(langley_case(key, over)).loads["CT"])
    return {k: {"CT_as_assigned": thrust(k, k), "CT_collective_at_root": thrust(k, k, -6.0),
                "CT_sets_exchanged": thrust(k, swap[k])} for k in LANGLEY_SURVEY}


def _polar_panel(ax, psi, r, lam, levels, title):
    ax.set_theta_zero_location("S")        # psi = 0 downstream, drawn at the bottom
    ax.set_theta_direction(1)              # counter-clockwise seen from above
    ax.plot(psi, r, ".", color="k", ms=1.5)
    wrap = np.isclose(psi, 0.0)            # close the map across psi = 360 deg
    psi, r, lam = (np.concatenate([a, b]) for a, b in
                   ((psi, psi[wrap] + 2 * np.pi), (r, r[wrap]), (lam, lam[wrap])))
    c = ax.tricontourf(psi, r, lam, levels=levels, cmap="viridis", extend="both")
    ax.set_title(title, fontsize=9, pad=12)
    ax.set_yticklabels([])
    ax.set_xticks(np.radians(CUTS_DEG))
    ax.tick_params(labelsize=7)
    return c


def figures(key: str, survey, preds: dict[str, np.ndarray]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tag = key.replace(".", "")
    FIGURES.mkdir(parents=True, exist_ok=True)
    psi, r = survey.psi, survey.r
    everything = np.concatenate([survey.induced] + list(preds.values()))
    levels = np.linspace(np.percentile(everything, 1), np.percentile(everything, 99), 15)
    fig, axes = plt.subplots(1, 1 + len(preds), subplot_kw={"projection": "polar"},
                             figsize=(3.2 * (1 + len(preds)), 3.6))
    c = _polar_panel(axes[0], psi, r, survey.induced, levels, f"measured, mu = {key}")
    for ax, (name, lam) in zip(axes[1:], preds.items()):
        _polar_panel(ax, psi, r, lam, levels, name)
    fig.colorbar(c, ax=axes, shrink=0.7, label="lambda_i (down), time average")
    maps = FIGURES / f"langley_maps_mu{tag}.png"
    fig.savefig(maps, dpi=110, bbox_inches="tight")
    plt.close(fig)
    fig, axes = plt.subplots(1, len(CUTS_DEG), figsize=(3.4 * len(CUTS_DEG), 3.2),
                             sharey=True)
    measured_deg = np.unique(np.round(np.degrees(psi), 6))
    for ax, target in zip(axes, CUTS_DEG):
        # the survey's azimuth nearest the cut (mu = 0.15 has no 270 deg line: 240 deg)
        cut = float(measured_deg[np.argmin(np.abs((measured_deg - target + 180) % 360 - 180))])
        on = np.isclose(np.degrees(psi), cut)
        order = np.argsort(r[on])
        ax.errorbar(r[on][order], survey.induced[on][order], yerr=survey.std[on][order],
                    fmt="ko", ms=3, capsize=2, label="measured (+- std)")
        for name, lam in preds.items():
            ax.plot(r[on][order], lam[on][order], "-", label=name)
        ax.set_title(f"psi = {cut} deg", fontsize=9)
        ax.set_xlabel("r/R")
        ax.set_ylim(np.percentile(everything, 0.5) - 0.01, np.percentile(everything, 99.5) + 0.01)
    axes[0].set_ylabel("lambda_i (down)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Langley survey, mu = {key}: radial cuts", fontsize=10)
    cuts = FIGURES / f"langley_cuts_mu{tag}.png"
    fig.tight_layout()
    fig.savefig(cuts, dpi=110)
    plt.close(fig)
    return [str(maps), str(cuts)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="M = 2, 4 with S = 3 only")
    p.add_argument("--no-figures", action="store_true")
    args = p.parse_args()
    data = langley_data_dir()
    results: dict = {}
    rows = []
    for key, (data_file, _) in LANGLEY_SURVEY.items():
        survey = read_inflow_survey(data / data_file)
        fit = survey.gradients()
        entry: dict = {"measured": {"kx": fit.kx, "ky": fit.ky, "lambda_0": fit.lambda_0,
                                    "slope_x": fit.lambda_0 * fit.kx,
                                    "slope_y": fit.lambda_0 * fit.ky,
                                    "mean": float(survey.induced.mean()),
                                    "points": int(survey.r.size)}}
        preds = {}
        for name, over in models(args.quick).items():
            t0 = time.perf_counter()
            res = trim(langley_case(key, over), hold_shaft_tilt=True)
            cmp = compare_inflow(survey, res)
            entry[name] = dict(cmp.as_dict(), lambda_0=cmp.predicted_fit.lambda_0,
                               slope_x=cmp.predicted_fit.lambda_0 * cmp.predicted_fit.kx,
                               slope_y=cmp.predicted_fit.lambda_0 * cmp.predicted_fit.ky,
                               collective_075R_deg=float(res.controls_deg[0] - 6.0),
                               lateral_cyclic_deg=float(res.controls_deg[1]),
                               longitudinal_cyclic_deg=float(res.controls_deg[2]),
                               wall_s=time.perf_counter() - t0)
            preds[name] = cmp.predicted
            rows.append({"mu": key, "model": name, "rms": round(cmp.rms, 5),
                         "mean_error": round(cmp.mean_error, 5),
                         "kx": round(cmp.predicted_fit.kx, 3),
                         "ky": round(cmp.predicted_fit.ky, 3),
                         "measured_kx": round(fit.kx, 3), "measured_ky": round(fit.ky, 3)})
        results[key] = entry
        if not args.no_figures:
            ph = [k for k in preds if k.startswith("peters-he")]
            best = min(ph, key=lambda k: entry[k]["rms"])
            shown = {k: preds[k] for k in ("uniform", "pitt-peters", SHOWN_PETERS_HE, best)
                     if k in preds}
            entry["figures"] = figures(key, survey, shown)
    checks = control_check()
    for key, c in checks.items():
        print(f"mu = {key}: C_T of the measured controls {c['CT_as_assigned']:.5f} (collective "
              f"at the root {c['CT_collective_at_root']:.5f}, mu = 0.15 / 0.35 sets exchanged "
              f"{c['CT_sets_exchanged']:.5f}); measured C_T 0.0064")
    results["control_check"] = checks
    report("langley_inflow", rows, note="time-averaged induced inflow (down, by Omega R) in "
           "the disk plane against the survey one chord above it; thrust trim to C_T = "
           f"0.0064 with zero hub moments; data from {data}", extra=results)


if __name__ == "__main__":
    try:
        main()
    except SurveyError as err:          # a missing or malformed data file: one line
        sys.exit(f"langley_inflow: error: {err}")
