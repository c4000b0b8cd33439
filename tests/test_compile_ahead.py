"""The complex-step driver compiled ahead in a helper process (rotor_gym.model.compile_ahead):
the types it compiles are the ones a call compiles, a cold trim with the helper loads its work
from the cache and gives bitwise the trim of a process that compiled everything itself, a
helper never outlives its parent, a failing one costs nothing but time, and numba's private
cache index that the module asks still answers."""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rotor_gym.model import compile_ahead, equations
from rotor_gym.model.system import build_rotor, rhs, run_batch_signature
from rotor_gym.numerics.integrators import propagate
from tests.conftest import case, last_word_printed
from tests.test_process_faults import _alive as _running
from tests.test_process_faults import _gone_within as _still_running_after

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def light():
    return build_rotor(case(blade__torsion_modes=0))


def _alive(pid: int) -> bool:
    """Still running (a zombie, exited and not yet reaped, counts as gone)."""
    return pid in _running({pid})


def _cold_env(tmp_path, **extra) -> dict:
    return dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), ROTOR_GYM_THREADS="2",
                **extra)


@pytest.mark.parametrize("wake", ["uniform", "pitt-peters", "peters-he"])
def test_the_signature_is_the_one_a_call_compiles(wake):
    """run_batch_signature gives, without running anything, the argument types that an
    evaluation and a Lawson integration of that dtype compile (one per dtype, every wake)."""
    s = build_rotor(case(wake__model=wake))
    x = s.zero_state(2)
    u = np.zeros((2, 4))
    rhs(0.0, x, u, s)
    propagate(s, x, u, 0.0, 2)
    rhs(0.0, x.astype(complex), u.astype(complex), s)
    sigs = equations.run_batch.signatures
    for dt in (np.float64, np.complex128):
        assert run_batch_signature(s, dt) in sigs
    assert run_batch_signature(s, np.float64) != run_batch_signature(s, np.complex128)
    for dt in (np.float64, np.complex128):        # the state argument the module reads
        assert str(run_batch_signature(s, dt)[compile_ahead._STATE_ARG].dtype) == np.dtype(dt).name


def test_a_table_airfoil_has_its_own_signature_and_it_is_found():
    s = build_rotor(case(rotor__airfoil="linear-stall"))
    x = s.zero_state(1).astype(complex)
    rhs(0.0, x, np.zeros((1, 4), complex), s)
    sig = run_batch_signature(s, np.complex128)
    assert sig in equations.run_batch.signatures
    assert sig != run_batch_signature(build_rotor(case()), np.complex128)


def test_the_cache_index_still_answers(light):
    """numba's private cache index (the module docstring): a signature this suite compiled
    and cached is found on disk, one no call ever compiles is not. If numba's internals
    change, cached_on_disk answers None here and this test fails."""
    rhs(0.0, light.zero_state(1).astype(complex), np.zeros((1, 4), complex), light)
    sig = run_batch_signature(light, np.complex128)
    assert compile_ahead.cached_on_disk(sig) is True
    from numba import types

    assert compile_ahead.cached_on_disk((types.int64,)) is False


def test_no_helper_where_it_cannot_help(light, monkeypatch):
    sig = run_batch_signature(light, np.float64)
    rhs(0.0, light.zero_state(1), np.zeros((1, 4)), light)
    monkeypatch.setenv("ROTOR_GYM_THREADS", "2")
    assert compile_ahead.why_no_helper(sig) == "already compiled in this process"
    from numba import types

    fresh = (types.int64,)                     # in no cache, compiled nowhere
    assert compile_ahead.why_no_helper(fresh) is None
    monkeypatch.setenv("ROTOR_GYM_COMPILE_AHEAD", "0")
    assert compile_ahead.why_no_helper(fresh) == "ROTOR_GYM_COMPILE_AHEAD=0"
    monkeypatch.delenv("ROTOR_GYM_COMPILE_AHEAD")
    monkeypatch.setenv("ROTOR_GYM_THREADS", "1")
    assert compile_ahead.why_no_helper(fresh) == "this process may use one thread"
    monkeypatch.setenv("ROTOR_GYM_THREADS", "2")
    from rotor_gym import numba_setup

    monkeypatch.setattr(numba_setup, "cache_location",
                        lambda: numba_setup.CacheLocation(None, "off"))
    assert compile_ahead.why_no_helper(fresh) == "numba's cache is off"


def test_no_helper_outside_alongside_and_for_a_cached_driver(light, monkeypatch):
    """A rotor built outside alongside() starts nothing; inside it, a driver already in the
    cache starts nothing either (this suite's cache holds the complex driver)."""
    monkeypatch.setenv("ROTOR_GYM_THREADS", "2")
    rhs(0.0, light.zero_state(1).astype(complex), np.zeros((1, 4), complex), light)
    before = len(compile_ahead.outcomes())
    build_rotor(case(blade__torsion_modes=0))
    with compile_ahead.alongside(np.complex128):
        build_rotor(case(blade__torsion_modes=0, **{"flight.advance_ratio": 0.2}))
    assert not compile_ahead._HELPERS
    compile_ahead.wait(np.complex128)          # nothing to wait for: returns at once
    assert len(compile_ahead.outcomes()) == before


_COLD_TRIM = """
import json, sys, numpy as np
sys.path.insert(0, {root!r})
from tests.conftest import case
from rotor_gym import trim
from rotor_gym.model import compile_ahead, equations
from rotor_gym.model.system import run_batch_signature
tr = trim(case(blade__torsion_modes=0, **{{"flight.advance_ratio": 0.2}}))
sig = run_batch_signature(tr.system, np.complex128)
st = equations.run_batch.stats
print(json.dumps({{"outcomes": [o.returncode for o in compile_ahead.outcomes()],
                  "hits": st.cache_hits[sig], "misses": st.cache_misses[sig],
                  "controls": tr.controls.tolist(), "state": tr.state.tolist(),
                  "iterations": tr.iterations}}))
"""


def test_a_cold_trim_loads_the_helpers_driver_and_gives_the_same_trim(tmp_path):
    """An empty numba cache, two threads: the trim starts a helper, which compiles the complex
    driver; the trim process then loads it from the cache (a hit, no compile of its own) and
    its trim is bitwise the one of this process, which compiled (or loaded) it itself."""
    from rotor_gym import trim

    code = _COLD_TRIM.format(root=ROOT)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_cold_env(tmp_path), timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert got["outcomes"] == [0]                  # one helper, compiled and saved
    assert got["hits"] == 1 and got["misses"] == 0
    here = trim(case(blade__torsion_modes=0, **{"flight.advance_ratio": 0.2}))
    assert got["iterations"] == here.iterations
    assert got["controls"] == here.controls.tolist()
    assert got["state"] == here.state.tolist()


_PARENT = """
import os, pickle, sys, time
from rotor_gym.model import compile_ahead
sig = pickle.loads(bytes.fromhex(sys.argv[1]))
compile_ahead._start(sig, "complex128")
print(compile_ahead._HELPERS["complex128"].proc.pid, flush=True)
if sys.argv[2] == "sleep":
    time.sleep(600)
"""


def _parent(tmp_path, light, how: str) -> tuple[subprocess.Popen, int]:
    sig = pickle.dumps(run_batch_signature(light, np.complex128)).hex()
    proc = subprocess.Popen([sys.executable, "-c", _PARENT, sig, how], stdout=subprocess.PIPE,
                            text=True, env=_cold_env(tmp_path))
    assert proc.stdout is not None
    helper = int(proc.stdout.readline())
    return proc, helper


def _gone_within(pid: int, seconds: float) -> bool:
    return not _still_running_after({pid}, seconds)


def test_a_helper_dies_with_its_killed_parent(tmp_path, light):
    """SIGKILL on the parent mid-compile: the helper sees it re-parented and exits within a
    second or so (it polls every 0.5 s); the cache it leaves is readable."""
    proc, helper = _parent(tmp_path, light, "sleep")
    time.sleep(3.0)                                # the helper is compiling by now
    assert _alive(helper)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert _gone_within(helper, 10.0)
    sig = run_batch_signature(light, np.complex128)
    check = ("import pickle, sys\nfrom rotor_gym.model import compile_ahead\n"
             "print(compile_ahead.cached_on_disk(pickle.loads(bytes.fromhex(sys.argv[1]))))")
    res = subprocess.run([sys.executable, "-c", check, pickle.dumps(sig).hex()],
                         capture_output=True, text=True, env=_cold_env(tmp_path), timeout=120)
    assert res.stdout.strip() == "False", res.stderr[-2000:]


def test_a_helper_ends_with_its_parents_exit(tmp_path, light):
    """A parent that exits without waiting (it never needed the complex driver) terminates its
    helper on the way out."""
    proc, helper = _parent(tmp_path, light, "exit")
    assert proc.wait(timeout=60) == 0
    assert _gone_within(helper, 2.0)


def test_a_failing_helper_costs_only_time():
    """A helper whose compile fails (here: a signature the driver does not take) ends with its
    exit status and last line recorded; wait() returns, and nothing else changes."""
    from numba import types

    before = len(compile_ahead.outcomes())
    compile_ahead._start((types.int64,), "complex64")
    compile_ahead.wait(np.complex64)
    out = compile_ahead.outcomes()[before:]
    assert len(out) == 1 and out[0].returncode not in (0, None)
    assert out[0].message                          # numba's one-line reason
    assert not compile_ahead._HELPERS


def test_info_says_whether_a_helper_may_start(monkeypatch):
    """`rotor-gym info` (its "kernel" line) names the setting: a helper on a first trim, or
    the reason why none starts in this process."""
    from rotor_gym.cli.commands import _kernel_summary

    monkeypatch.setenv("ROTOR_GYM_THREADS", "2")
    assert "compiles its complex-step driver in a helper process" in _kernel_summary(case())
    monkeypatch.setenv("ROTOR_GYM_COMPILE_AHEAD", "0")
    assert "no compile-ahead helper (ROTOR_GYM_COMPILE_AHEAD=0)" in _kernel_summary(case())
    monkeypatch.delenv("ROTOR_GYM_COMPILE_AHEAD")
    monkeypatch.setenv("ROTOR_GYM_THREADS", "1")
    assert ("no compile-ahead helper (this process may use one thread)"
            in _kernel_summary(case()))


def test_a_forked_child_leaves_its_parents_helper_alone(tmp_path, light):
    """A child forked while a helper runs (AsyncVectorEnv, a process pool) does not own it:
    it has no helper to wait for, and its exit leaves the parent's helper running."""
    sig = run_batch_signature(light, np.complex128)
    code = (
        "import os, pickle, sys, time\n"
        "from rotor_gym.model import compile_ahead\n"
        "compile_ahead._start(pickle.loads(bytes.fromhex(sys.argv[1])), 'complex128')\n"
        "h = compile_ahead._HELPERS['complex128'].proc\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    sys.exit(3 if compile_ahead._HELPERS else 0)\n"
        "_, status = os.waitpid(pid, 0)\n"
        "time.sleep(0.5)\n"
        "print(os.waitstatus_to_exitcode(status), h.poll() is None, flush=True)\n"
        "h.kill()\n")
    res = subprocess.run([sys.executable, "-c", code, pickle.dumps(sig).hex()],
                         capture_output=True, text=True, env=_cold_env(tmp_path), timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.split() == ["0", "True"]     # the child saw no helper; it still runs


def test_a_fresh_process_with_a_warm_cache_starts_no_helper(light):
    """A new process whose numba cache holds the complex driver (this suite's, after a
    complex evaluation here) loads it itself: its trim starts no helper."""
    rhs(0.0, light.zero_state(1).astype(complex), np.zeros((1, 4), complex), light)
    code = ("from tests.conftest import case\n"
            "from rotor_gym import trim\nfrom rotor_gym.model import compile_ahead\n"
            "trim(case(blade__torsion_modes=0))\nprint(len(compile_ahead.outcomes()))\n")
    assert last_word_printed(code, ROTOR_GYM_THREADS="2") == "0"
