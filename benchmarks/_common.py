"""Shared helpers of the benchmark scripts: one core, a printed table, a JSON file."""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")      # one core, as the targets state
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

RESULTS = Path(__file__).resolve().parent / "results"


def best_of(fun, repeat: int = 3) -> float:
    """Best wall time of ``repeat`` calls (s)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        out.append(time.perf_counter() - t0)
    return min(out)


def pendulum_rate(seconds: float = 2.0) -> float:
    """Gymnasium's Pendulum-v1 steps per second in this run: the yardstick that makes figures
    of runs on a shared, noisy machine comparable (report each figure beside it)."""
    import gymnasium as gym
    import numpy as np

    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    a = np.zeros(1, np.float32)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
        n += 1
    return n / (time.perf_counter() - t0)


def report(name: str, rows: list[dict], note: str = "", extra: dict | None = None) -> None:
    """Print rows as a table and write them to results/<name>.json (``extra``: more top-level
    entries of that JSON)."""
    keys = list(rows[0])
    width = {k: max(len(k), *(len(_fmt(r[k])) for r in rows)) for k in keys}
    print("  ".join(k.ljust(width[k]) for k in keys))
    for r in rows:
        print("  ".join(_fmt(r[k]).ljust(width[k]) for k in keys))
    if note:
        print(note)
    RESULTS.mkdir(exist_ok=True)
    meta = {"python": platform.python_version(), "machine": platform.machine(),
            "processor": platform.processor(), "cores_used": 1, "note": note}
    (RESULTS / f"{name}.json").write_text(json.dumps({"meta": meta, "rows": rows, **(extra or {})},
                                                      indent=1))
    print(f"wrote {RESULTS / (name + '.json')}")


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
