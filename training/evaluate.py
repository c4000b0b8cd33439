"""Evaluate trim controllers on a fixed grid of flight conditions: learned runs, the PI
controller and the Newton trim (the reference answer).

    python -m training.evaluate RUN_DIR [RUN_DIR ...] [--controllers pi,newton]
        [--rotor light] [--out DIR] [--json] [--grid small]

Grid: mu in (0, 0.1, 0.2, 0.3, 0.4) x C_T/sigma in (0.06, 0.10, 0.14) (``--grid small``: two
points, for tests), one fixed seed and initial perturbation per point, the same for every
controller; episodes of 40 revolutions. Per controller and point: ``final_residual`` (mean trim
residual over the last 10 revolutions), ``time_to_trim`` (the first revolution after which the
residual stays below 0.1; null if it never does), ``control_error_deg`` (largest difference of
the final controls from the Newton trim's), ``control_effort_deg`` (sum of |control change|),
``diverged``. Newton: ``rotor_gym.trim`` with the env's targets (thrust, roll and pitch moment)
and its held shaft tilt (``hold_shaft_tilt``). Writes DIR/evaluation.json, DIR/evaluation.md
and DIR/evaluation.png; ``--json`` prints the JSON, ``{rotor: {controller: {...}}}``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from training.runs import (
    CYCLIC_RANGE_DEG,
    ROTORS,
    load_run,
    make_env,
    run_cli,
    task_control_ranges,
)

__all__ = ["main", "GRID", "evaluate_controller"]

GRID = [(mu, ct) for mu in (0.0, 0.1, 0.2, 0.3, 0.4) for ct in (0.06, 0.10, 0.14)]
SMALL_GRID = [(0.1, 0.10), (0.3, 0.12)]
REVOLUTIONS, TAIL, BAND = 40, 10, 0.1
_BASE_SEED = 5000


def _newton(rotor, mu: float, ct: float, shaft_tilt: float) -> np.ndarray:
    from rotor_gym import load_config, trim

    config = ROTORS[rotor] if rotor in ROTORS else rotor
    cfg = load_config(config if isinstance(config, (str, Path)) else None,
                      overrides={**(config if isinstance(config, dict) else {}),
                                 "flight.advance_ratio": mu, "flight.thrust_level": ct,
                                 "flight.shaft_tilt": shaft_tilt})
    return trim(cfg, hold_shaft_tilt=True).controls


def _episode(env, act, k: int, mu: float, ct: float) -> dict[str, Any]:
    from envs.controllers import _unwrapped

    obs, info = env.reset(seed=_BASE_SEED + k, options={"advance_ratio": mu,
                                                        "thrust_level": ct})
    base = _unwrapped(env)
    start = base.controls
    residuals, controls, diverged = [], [start], False
    for _ in range(REVOLUTIONS):
        obs, _, terminated, truncated, info = env.step(act(obs, info))
        residuals.append(float(info["trim_residual"]))
        controls.append(base.controls)
        if terminated:
            diverged = True
            break
    u = np.array(controls)
    res = np.array(residuals)
    below = res < BAND
    ttt = None
    if not diverged and below[-1]:
        last_above = np.flatnonzero(~below)
        ttt = int(last_above[-1] + 2) if last_above.size else 1
    return {"residuals": res.tolist(), "final_residual": float(res[-TAIL:].mean()),
            "time_to_trim": ttt, "final_controls": u[-1].tolist(),
            "control_effort_deg": float(np.degrees(np.abs(np.diff(u, axis=0)).sum())),
            "diverged": diverged, "shaft_tilt": float(start[3])}


def evaluate_controller(name: str, rotor, grid, run=None) -> list[dict[str, Any]]:
    """One controller over the grid: ``run`` a loaded run, or ``name`` "pi"."""
    import gymnasium as gym

    import rotor_gym  # noqa: F401
    from envs import PITrimController

    rows = []
    for k, (mu, ct) in enumerate(grid):
        if run is not None:
            env = run.make_env()

            def act(obs, info, run=run):
                return run.act(obs)
        else:
            config = ROTORS[rotor] if rotor in ROTORS else rotor
            env = gym.make("RotorFLT-v0", config=config, action_mode="absolute",
                           max_episode_steps=REVOLUTIONS,
                           control_ranges_deg=task_control_ranges(CYCLIC_RANGE_DEG))
            pi = PITrimController()

            class _Act:
                started = False

                def __call__(self, obs, info, env=env, pi=pi):
                    if not self.started:
                        pi.reset(env, info)
                        self.started = True
                    return pi(info)
            act = _Act()
        row = _episode(env, act, k, mu, ct)
        rows.append({"advance_ratio": mu, "thrust_level": ct, **row})
    return rows


def _summary(rows: list[dict], newton: list[np.ndarray] | None) -> dict[str, Any]:
    ttt = [r["time_to_trim"] if r["time_to_trim"] is not None else REVOLUTIONS + 1
           for r in rows]
    out = {"median_final_residual": float(np.median([r["final_residual"] for r in rows])),
           "median_time_to_trim": float(np.median(ttt)),
           "divergences": int(sum(r["diverged"] for r in rows)), "points": rows}
    if newton is not None:
        errs = []
        for r, u in zip(rows, newton):
            e = np.degrees(np.abs(np.array(r["final_controls"][:3]) - u[:3])).max()
            r["control_error_deg"] = float(e)
            errs.append(e)
        out["max_control_error_deg"] = float(np.max(errs))
    return out


def _markdown(rotor: str, results: dict[str, dict]) -> str:
    lines = [f"| controller ({rotor}) | median final residual | median time to trim (rev) | "
             "max control error vs Newton (deg) | divergences |", "|---|---|---|---|---|"]
    for name, s in results.items():
        if name == "newton":
            continue
        lines.append(f"| {name} | {s['median_final_residual']:.4f} | "
                     f"{s['median_time_to_trim']:.0f} | "
                     f"{s.get('max_control_error_deg', float('nan')):.3f} | "
                     f"{s['divergences']} |")
    return "\n".join(lines) + "\n"


def _plot(path: Path, results: dict[str, dict], grid) -> None:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for name, s in results.items():
        if name == "newton":
            continue
        res = np.array([r["residuals"] + [np.nan] * (REVOLUTIONS - len(r["residuals"]))
                        for r in s["points"]])
        axes[0].semilogy(np.arange(1, REVOLUTIONS + 1), np.nanmedian(res, axis=0), label=name)
        mus = [r["advance_ratio"] for r in s["points"]]
        axes[1].plot(mus, [np.degrees(r["final_controls"][0]) for r in s["points"]], "o",
                     label=f"{name} theta_0")
    if "newton" in results:
        pts = results["newton"]["points"]
        axes[1].plot([p["advance_ratio"] for p in pts], [p["controls_deg"][0] for p in pts],
                     "k+", markersize=10, label="Newton theta_0")
    axes[0].axhline(BAND, color="0.6", linewidth=0.8)
    axes[0].set(xlabel="revolution", ylabel="trim residual (median over the grid)")
    axes[1].set(xlabel="advance ratio mu", ylabel="final collective (deg)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    p = argparse.ArgumentParser(prog="python -m training.evaluate",
                                description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="*", type=Path, help="run folders (training/runs/...)")
    p.add_argument("--controllers", default="pi,newton",
                   help="classical controllers to include: pi, newton (comma-separated)")
    p.add_argument("--rotor", default=None, help="rotor when no run is given (default light)")
    p.add_argument("--grid", choices=("full", "small"), default="full")
    p.add_argument("--out", type=Path, default=None, help="folder (default: the first run's)")
    p.add_argument("--json", action="store_true", help="print the JSON on stdout")
    args = p.parse_args(argv)
    classical = [c for c in args.controllers.split(",") if c]
    bad = [c for c in classical if c not in ("pi", "newton")]
    if bad:
        p.error(f"--controllers: unknown {bad}; accepted: pi, newton")
    runs = [load_run(r) for r in args.runs]
    rotors = {r.config["rotor"] for r in runs} | ({args.rotor} if args.rotor else set())
    if len(rotors) > 1:
        p.error(f"the runs are of different rotors {sorted(rotors)}: evaluate them apart")
    rotor = rotors.pop() if rotors else "light"
    grid = GRID if args.grid == "full" else SMALL_GRID
    results: dict[str, dict] = {}
    newton = None
    if "newton" in classical or runs or "pi" in classical:
        # the held shaft tilt of each point: the env's at reset (same seed and options)
        env = make_env(rotor, {"action_form": "absolute", "episode_steps": REVOLUTIONS})
        tilts = []
        for k, (mu, ct) in enumerate(grid):
            env.reset(seed=_BASE_SEED + k, options={"advance_ratio": mu, "thrust_level": ct})
            tilts.append(float(env.unwrapped.controls[3]))
        newton = [_newton(rotor, mu, ct, a) for (mu, ct), a in zip(grid, tilts)]
        if "newton" in classical:
            results["newton"] = {"points": [
                {"advance_ratio": mu, "thrust_level": ct, "controls_deg":
                 np.degrees(u).tolist()} for (mu, ct), u in zip(grid, newton)],
                "median_final_residual": 0.0, "median_time_to_trim": 0.0,
                "max_control_error_deg": 0.0}
    if "pi" in classical:
        results["pi"] = _summary(evaluate_controller("pi", rotor, grid), newton)
    for r in runs:
        name = r.algo if r.algo not in results else f"{r.algo}:{r.dir.name}"
        results[name] = _summary(evaluate_controller(name, rotor, grid, run=r), newton)
        results[name]["run"] = str(r.dir)
    out = {rotor: results}
    folder = args.out or (runs[0].dir if runs else Path("."))
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "evaluation.json").write_text(json.dumps(out, indent=1))
    (folder / "evaluation.md").write_text(_markdown(rotor, results))
    _plot(folder / "evaluation.png", results, grid)
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(_markdown(rotor, results))
    return out


if __name__ == "__main__":
    run_cli(main, "training.evaluate")
