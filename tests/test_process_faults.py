"""A sweep's processes end with their parent, tested with real processes: the workers of a
process pool and of a local Dask cluster (and the resource tracker) are gone within seconds of
``kill -9`` of their parent, and SIGINT (a terminal's Ctrl-C, to the whole process group) or
SIGTERM end ``study run`` with every finished point stored, the workers stopped and exit code
128 + the signal's number."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rotor_gym.analysis.sweep.store import store_path
from tests.test_sweep import small_spec

ROOT = Path(__file__).resolve().parents[1]
CLI = "import sys; from rotor_gym.cli import main; sys.exit(main(sys.argv[1:]))"

PARENT = """
import os, sys, time
from rotor_gym.analysis.sweep.executors import open_executor

if __name__ == "__main__":
    with open_executor(2, None if sys.argv[1] == "pool" else "local") as ex:
        futures = [ex.submit(time.sleep, 300) for _ in range(2)]
        print("ready", flush=True)
        time.sleep(600)
"""


def _processes() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, state letter) of every process (/proc)."""
    out = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                stat = Path(f"/proc/{name}/stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            out[int(name)] = (int(fields[1]), fields[0])
    return out


def _descendants(pid: int) -> set[int]:
    procs, found, todo = _processes(), set(), [pid]
    while todo:
        parent = todo.pop()
        for child, (ppid, _) in procs.items():
            if ppid == parent and child not in found:
                found.add(child)
                todo.append(child)
    return found


def _alive(pids: set[int]) -> set[int]:
    """Those still running (a zombie, dead and waiting for init to reap it, is not)."""
    procs = _processes()
    return {p for p in pids if p in procs and procs[p][1] != "Z"}


def _gone_within(pids: set[int], seconds: float) -> set[int]:
    deadline = time.time() + seconds
    while _alive(pids) and time.time() < deadline:
        time.sleep(0.1)
    return _alive(pids)


pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(),
                                reason="needs /proc to find a process's children")


@pytest.mark.parametrize("kind", ["pool", "dask"])
def test_workers_exit_when_their_parent_is_killed(tmp_path, kind):
    if kind == "dask":
        pytest.importorskip("distributed")
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    parent = subprocess.Popen([sys.executable, str(script), "pool" if kind == "pool" else
                               "local"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                              text=True, cwd=ROOT)
    try:
        assert parent.stdout.readline().strip() == "ready"
        deadline = time.time() + 60
        while time.time() < deadline:          # the workers (and the resource tracker) are up
            children = _descendants(parent.pid)
            if len(children) >= 3:
                break
            time.sleep(0.1)
        assert len(children) >= 3, children
    finally:
        parent.kill()                           # kill -9: no cleanup code of the parent runs
        parent.wait()
    left = _gone_within(children, 10.0)
    assert not left, f"still running 10 s after kill -9 of their parent: {sorted(left)}"


FIVE = small_spec("signals", "VALUES")


@pytest.mark.parametrize("signum, whom", [(signal.SIGINT, "group"), (signal.SIGTERM, "parent")])
def test_signal_ends_a_sweep_with_what_is_done_stored(tmp_path, signum, whom):
    # enough points that the signal lands while the sweep runs, however fast a point is
    values = ", ".join(f"{0.001 * i:.3f}" for i in range(400))
    spec = tmp_path / "sig.toml"
    spec.write_text(FIVE.replace("VALUES", values))
    out = tmp_path / "out"
    store = store_path(out, "sig")
    # a session of its own, as a terminal's foreground job: Ctrl-C goes to the whole group
    proc = subprocess.Popen([sys.executable, "-c", CLI, "study", "run", str(spec), "--out",
                             str(out), "--workers", "2", "--no-plot", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.time() + 180
        while time.time() < deadline and proc.poll() is None:
            if store.exists() and store.read_bytes().count(b"\n") >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()[1][-800:]
        children = _descendants(proc.pid)
        assert len(children) >= 2                              # the pool's workers
        if whom == "group":
            os.killpg(proc.pid, signum)
        else:
            proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    name = signal.Signals(signum).name
    assert proc.returncode == 128 + signum, stderr[-800:]
    assert stderr.strip().splitlines()[-1] == (
        f"rotor-gym study: error: interrupted by {name}; every finished point is in the store, "
        "the same command again computes the rest")
    assert "Traceback" not in stderr, stderr[-1500:]
    assert json.loads(stdout)["error"]["kind"] == "interrupted"
    lines = store.read_bytes().split(b"\n")
    assert lines[-1] == b"" and 2 <= len(lines) - 1 < 400       # whole lines, not all points
    records = [json.loads(line) for line in lines[:-1]]
    assert len({r["key"] for r in records}) == len(records)
    with open(out / "sig.csv", newline="") as fh:              # the CSV of what is done
        assert {float(row["x"]) for row in csv.DictReader(fh)} == {r["x"] for r in records}
    left = _gone_within(children, 10.0)
    assert not left, f"workers still running after the sweep ended: {sorted(left)}"
