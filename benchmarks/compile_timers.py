"""Where the first run's compile goes: numba's own timers of the compiled physics after
``gym.make("RotorFLT-v0")``, a reset and one step (the float64 path), then a trim of the
default rotor (the complex128 path of its complex-step Jacobian), in a fresh interpreter with
an empty numba cache (issue 23, the first run; docs/numerics.md quotes the result). Also the
CPU seconds and the number of ``run_batch`` signatures after the env's step alone.

For each function of ``rotor_gym.model.equations`` compiled by that call and each signature
(float64 / complex128): ``compiler_lock`` (seconds holding numba's compiler lock, the callees
compiled meanwhile included) and ``llvm_lock`` (seconds in LLVM, likewise). The own time of a
caller is its figure minus its callees'. Seconds of the wall clock: run it on a quiet machine.

    python benchmarks/compile_timers.py          # writes benchmarks/results/compile_timers.json
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "compile_timers.json"
FUNCTIONS = ("rotor_eval", "run_batch", "make_work")

_CHILD = """
import json, os, time
import gymnasium as gym, numpy as np
t0 = time.process_time()
import rotor_gym
from rotor_gym.model import equations as eq
env = gym.make("RotorFLT-v0"); env.reset(seed=0)
env.step(np.zeros(env.action_space.shape, np.float32))
env_cpu = time.process_time() - t0
env_sigs = len(eq.run_batch.signatures)
rotor_gym.trim(rotor_gym.load_config())          # the complex path: the Newton Jacobian
out = {"cpu_s": time.process_time() - t0, "env_cpu_s": env_cpu,
       "env_run_batch_signatures": env_sigs, "functions": {}}
for name in %r:
    f = getattr(eq, name)
    for sig in f.signatures:
        dtype = "complex128" if "complex128" in str(sig) else "float64"
        t = f.get_metadata(sig).get("timers", {})
        out["functions"].setdefault(name, {})[dtype] = {k: float(v) for k, v in t.items()}
print(json.dumps(out))
"""


def measure() -> dict:
    with tempfile.TemporaryDirectory(prefix="compile-timers-") as cache:
        # one thread: a compile started from a worker thread of the batch split is not in
        # numba's timers of the signature
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, ROTOR_GYM_THREADS="1")
        proc = subprocess.run([sys.executable, "-c", _CHILD % (FUNCTIONS,)], env=env,
                              cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        sys.exit(f"compile_timers: the child failed: {tail}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    res = measure()
    res["command"] = "python benchmarks/compile_timers.py"
    res["load_average"] = os.getloadavg()[0]
    OUT.write_text(json.dumps(res, indent=1))
    for name, per in res["functions"].items():
        for dtype, t in per.items():
            print(f"{name:11s} {dtype:10s} compiler {t.get('compiler_lock', 0):6.2f} s, "
                  f"llvm {t.get('llvm_lock', 0):6.2f} s")
    print(f"process CPU {res['cpu_s']:.1f} s; wrote {OUT}")


if __name__ == "__main__":
    main()
