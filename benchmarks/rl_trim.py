"""RL trim controllers against PI and the Newton trim: train one run per (algorithm, budget)
and evaluate it with ``training.evaluate`` on the full grid; writes
benchmarks/results/rl_trim.json as ``{rotor: {controller: {...}}}`` with the training wall time
and env steps per second of each run, and the command that made it.

    python benchmarks/rl_trim.py --algo sac --rotor light --timesteps 60000 [--seed 0]
        [--config training/configs/FILE.yml]
    python benchmarks/rl_trim.py --evaluate training/runs/sac-light-0-...   # no training
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _common import pendulum_rate  # noqa: E402

from training import evaluate, train  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "rl_trim.json"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", default="sac")
    p.add_argument("--rotor", default="light")
    p.add_argument("--timesteps", type=int, default=60000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--config", type=Path, default=None, help="hyperparameters (YAML)")
    p.add_argument("--evaluate", type=Path, default=None, help="an existing run folder")
    args = p.parse_args()
    pend = pendulum_rate()
    run = args.evaluate or train.main(["--algo", args.algo, "--rotor", args.rotor,
                                       "--timesteps", str(args.timesteps), "--seed",
                                       str(args.seed), "--no-progress"]
                                      + (["--config", str(args.config)] if args.config else []))
    res = evaluate.main([str(run)])
    info = json.loads((run / "run.json").read_text())
    rotor = next(iter(res))
    old = json.loads(OUT.read_text()) if OUT.exists() else {}
    entry = old.get(rotor, {})
    for name, s in res[rotor].items():
        s = dict(s)
        if name not in ("pi", "newton"):
            s.update(training_wall_s=info["wall_s"], training_env_steps_per_s=info[
                "env_steps_per_s"], timesteps=info["timesteps"], run=run.name)
        entry[name] = s
    old[rotor] = entry
    old.setdefault("meta", {})[rotor] = {
        "command": " ".join(["python benchmarks/rl_trim.py"] + sys.argv[1:]),
        "pendulum_steps_per_s": pend, "git_revision": info["git_revision"]}
    OUT.write_text(json.dumps(old, indent=1))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
