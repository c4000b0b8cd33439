"""The compiled physics (rotor_gym.model.equations, numba) as the code calls it: threads, non-finite
members, complex states, argument checks, fork safety. Its values are checked by the physics
tests (closed forms, independent computations) and pinned by tests/test_regression_guards.py
(the values of the numpy reference and the C kernel it replaced)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rotor_gym import ConfigError, parallel
from rotor_gym.model.system import build_rotor, hub_loads, rhs
from rotor_gym.numerics.derivatives import jacobian
from rotor_gym.numerics.integrators import propagate, propagate_with_loads

from . import physics_reference as ref


def _system(name: str = "pitt-peters", mu: float = 0.35):
    return build_rotor(ref.config(name, mu))


def test_thread_split_does_not_change_results(monkeypatch):
    sysm = _system("peters-he")
    x, u, psi0 = ref.inputs(sysm, 3, bsz=6)
    x *= 0.1
    monkeypatch.setenv("ROTOR_GYM_THREADS", "1")
    one = propagate_with_loads(sysm, x, u, psi0, 48)
    monkeypatch.setenv("ROTOR_GYM_THREADS", "3")
    three = propagate_with_loads(sysm, x, u, psi0, 48)
    for a, b in zip(one, three):
        np.testing.assert_array_equal(a, b)


def test_batch_member_equals_the_rotor_alone():
    """Each rotor of a batch is computed from its own inputs only."""
    sysm = _system("options")
    x, u, psi0 = ref.inputs(sysm, 5, bsz=3)
    x *= 0.1
    batch = propagate(sysm, x, u, psi0, 24)
    for i in range(3):
        alone = propagate(sysm, x[i:i + 1], u[i:i + 1], psi0[i], 24)
        np.testing.assert_array_equal(batch[i], alone[0])


def test_non_finite_member_is_nan_and_others_unaffected():
    sysm = _system()
    x, u, psi0 = ref.inputs(sysm, 4, bsz=3)
    x *= 0.1
    x[1, 0] = np.nan
    traj, loads = propagate_with_loads(sysm, x, u, psi0, 12)
    assert np.isnan(traj[1:, 1]).all() and np.isnan(loads[1]).all()
    keep = [0, 2]
    alone = propagate(sysm, x[keep], u[keep], psi0[keep], 12, record=True)
    np.testing.assert_array_equal(traj[:, keep], alone)


def test_complex_step_through_the_compiled_code_equals_central_differences():
    """Complex states take the same compiled functions: the complex-step Jacobian of one
    revolution equals central differences of the real integration."""
    sysm = _system("peters-he")
    x, u, psi0 = ref.inputs(sysm, 6, bsz=1)
    x0 = 0.1 * x[0]

    def one_rev(xs):
        return propagate(sysm, xs, np.broadcast_to(u, (xs.shape[0], 4)).astype(xs.dtype),
                         float(psi0[0]), 24)

    cs = jacobian(one_rev, x0)
    cd = jacobian(one_rev, x0, method="central", step=1e-6)
    assert np.abs(cs - cd).max() < 1e-6 * np.abs(cs).max()
    assert np.iscomplexobj(rhs(0.3, x + 0j, u, sysm))
    np.testing.assert_allclose(rhs(0.3, x + 0j, u, sysm).real, rhs(0.3, x, u, sysm),
                               rtol=0, atol=1e-15 * np.abs(rhs(0.3, x, u, sysm)).max())


def test_thread_count_is_validated(monkeypatch):
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv("ROTOR_GYM_THREADS", bad)
        with pytest.raises(ConfigError, match="ROTOR_GYM_THREADS"):
            parallel.threads()


def _fork_child(queue) -> None:
    sysm = _system()
    x = np.zeros((4, sysm.n_states))
    u = np.tile([0.15, 0.0, 0.0, 0.0], (4, 1))
    queue.put(float(propagate(sysm, x, u, 0.0, 72)[0, 0]))


def test_threads_work_in_a_forked_child(monkeypatch):
    """gymnasium's AsyncVectorEnv forks: the child must not wait on the parent's threads."""
    import multiprocessing as mp

    monkeypatch.setenv("ROTOR_GYM_THREADS", "2")
    sysm = _system()
    x = np.zeros((4, sysm.n_states))
    u = np.tile([0.15, 0.0, 0.0, 0.0], (4, 1))
    parent = float(propagate(sysm, x, u, 0.0, 72)[0, 0])     # the pool now exists
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_fork_child, args=(queue,))
    child.start()
    child.join(120)
    alive = child.is_alive()
    if alive:
        child.kill()
    assert not alive, "the forked child hung in the thread pool"
    assert queue.get(timeout=5) == parent


@pytest.mark.parametrize("n_steps", [-1, 1.5, True])
def test_step_counts_are_validated(n_steps):
    sysm = _system("uniform")
    x = sysm.zero_state(1)
    u = np.zeros((1, 4))
    with pytest.raises(ValueError, match="n_steps"):
        propagate(sysm, x, u, 0.0, n_steps)
    with pytest.raises(ValueError, match="n_steps"):
        propagate_with_loads(sysm, x, u, 0.0, 0 if n_steps is True else n_steps)


def test_states_of_the_wrong_shape_are_refused_by_name():
    sysm = _system()
    bad = np.zeros((2, sysm.n_states - 1))
    u = np.zeros((2, 4))
    for call in (lambda: rhs(0.0, bad, u, sysm), lambda: hub_loads(0.0, bad, u, sysm),
                 lambda: propagate(sysm, bad, u, 0.0, 2),
                 lambda: propagate_with_loads(sysm, bad, u, 0.0, 2)):
        with pytest.raises(ValueError, match="must have shape"):
            call()


def test_the_same_source_runs_as_python_without_the_jit():
    """NUMBA_DISABLE_JIT=1 runs the very functions of rotor_gym.model.equations as plain
    Python (for debugging): a small rotor gives the compiled results to round-off, real and
    complex."""
    import json
    import os
    import subprocess
    import sys

    code = """
import json, numpy as np
from rotor_gym import load_config, build_rotor, rhs
from rotor_gym.numerics.integrators import propagate
s = build_rotor(load_config(overrides={'wake.harmonics': 2, 'wake.shape_functions': 2,
    'blade.flap_modes': 1, 'blade.lag_modes': 1, 'blade.torsion_modes': 1,
    'numerics.gauss_points': 6, 'flight.advance_ratio': 0.3}))
x = s.zero_state(2); x[:, s.n_blade_states] = 0.02; x[1, 0] = 0.01
u = np.tile([0.15, 0.02, -0.03, 0.05], (2, 1))
d = rhs(0.1, x + 1e-30j * np.eye(2, s.n_states), u, s)
print(json.dumps([rhs(0.1, x, u, s).tolist(), (d.imag / 1e-30).tolist(),
                  propagate(s, x, u, 0.0, 3).tolist()]))
"""
    outs = []
    for jit_off in ("1", "0"):
        env = {**os.environ, "NUMBA_DISABLE_JIT": jit_off}
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, timeout=300)
        assert res.returncode == 0, res.stderr[-2000:]
        outs.append([np.array(a) for a in json.loads(res.stdout.strip().splitlines()[-1])])
    for a, b in zip(*outs):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14 * np.abs(b).max())


def test_rotor_tables_do_not_depend_on_blas_threads():
    """The Peters-He fit of L(X)^-1 and the wake's integrating factor are cached for the
    process; computed once with a multithreaded BLAS their last bits differed, and every later
    result for that M moved with them (a sweep's labels at M = 14 came out differently after
    other tests had built the M = 9 rotor). They are computed with BLAS held to one thread."""
    from threadpoolctl import threadpool_limits

    from rotor_gym import build_rotor, load_config
    from rotor_gym.model.system import _WAKE_IF_CACHE
    from rotor_gym.model.wake import peters_he

    cfg = load_config(overrides={"flight.advance_ratio": 0.4})     # M = 9: differed by 1e-4
    got = []
    for n in (2, 1):
        peters_he._fit_cached.cache_clear()
        _WAKE_IF_CACHE.clear()
        with threadpool_limits(limits=n):
            s = build_rotor(cfg)
        m = s.model
        got.append((m.inv.cheb_c, m.inv.cheb_s, m.inv.map_c, m.inv.map_s, s.ifactor.a_wake,
                    s.ifactor.e_wake, s.ifactor.e_blade))
    for a, b in zip(*got):
        assert np.array_equal(a, b)


@pytest.mark.slow
def test_a_first_run_compiles_only_what_it_needs(tmp_path):
    """A fresh process with an empty numba cache that builds the default rotor and steps it:
    one driver and one rotor_eval, for float64 only (the structural operator and the wake's
    step floor are differenced in real arithmetic at build: the complex path compiles at the
    first trim or Floquet analysis), no literal specializations of the flags, and nothing of
    the section tables that the plain linear section does not use (issue 23)."""
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from rotor_gym import build_rotor, load_config\n"
        "from rotor_gym.model import equations as E\n"
        "from rotor_gym.numerics.integrators import propagate\n"
        "s = build_rotor(load_config())\n"
        "propagate(s, s.zero_state(1), np.zeros((1, 4)), 0.0, 2)\n"
        "print(len(E.run_batch.signatures), len(E.rotor_eval.signatures),\n"
        "      len(E._section_loads.signatures))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.split() == ["1", "1", "0"]


def test_evaluation_divides_without_a_zero_test():
    """Configuration guard (docs/numerics.md, Speed): the evaluation functions are compiled
    with numba's error_model "numpy", so a division by zero gives IEEE inf or NaN (the
    non-finite rotor then dies: test_non_finite_member_is_nan_and_others_unaffected) instead
    of a test and an exception per division, which kept the point loops scalar."""
    from rotor_gym.model import equations

    for fn in (equations.rotor_eval, equations._harmonics_row, equations._apply_block,
               equations._pitch_angles, equations._inverse_influence_generic):
        assert fn.targetoptions.get("error_model") == "numpy", fn.__name__


def test_a_section_at_rest_is_refused_by_rhs_and_hub_loads():
    """A finite state where a section has zero relative velocity (U_T = U_P = 0: blade 1 at
    psi = 3 pi / 2 with mu equal to an aerodynamic point's radius, no inflow, no deflection)
    gives 0/0 in the compiled section loads: rhs and hub_loads refuse it in one line naming
    the member, instead of returning NaN; the other members of the batch do not matter."""
    from rotor_gym import load_config
    from rotor_gym.model.system import build_rotor as build

    sysm = build(load_config(overrides={"wake.model": "uniform"}))
    mu = float(sysm.blade.quad_a.x[3])
    sysm = sysm.with_flight(advance_ratio=mu, uniform_inflow=0.0)
    x = sysm.zero_state(2)
    psi = np.array([0.0, 1.5 * np.pi])
    for fn in (rhs, hub_loads):
        with pytest.raises(ValueError, match=r"member 1\): a section with zero relative "
                                             r"velocity") as err:
            fn(psi, x, np.zeros(4), sysm)
        assert "\n" not in str(err.value)
    assert np.all(np.isfinite(rhs(0.0, x, np.zeros(4), sysm)))
    # the integrators do not refuse: the rotor at the point dies, the other one does not
    y = propagate(sysm, x, np.zeros(4), psi, 1, method="rk4")
    assert np.all(np.isfinite(y[0])) and not np.all(np.isfinite(y[1]))


def test_four_rows_per_pass_sum_as_the_plain_loop_does():
    """equations._add_rows (docs/numerics.md, short loops): y_i gains its terms one
    multiply-add each in the order of j, so its result is bitwise that of the plain loop over
    j compiled the same way (real and complex y, every remainder of nj mod 4, sizes 1-33), and
    within round-off of numpy's y + coef @ rows."""
    from numba import njit

    from rotor_gym.model import equations

    @njit(fastmath=equations._FASTMATH, error_model="numpy")
    def plain(y, rows, coef, nj):
        for j in range(nj):
            a, r = coef[j], rows[j]
            for i in range(y.shape[0]):
                y[i] = equations._mac(y[i], r[i], a)

    rng = np.random.default_rng(7)
    for dt in (np.float64, np.complex128):
        for nj in range(10):
            for ni in (1, 3, 8, 16, 33):
                rows = rng.standard_normal((nj + 2, ni + 1))[:, :ni]     # unit stride along i
                coef = rng.standard_normal(nj + 1).astype(dt)
                y0 = rng.standard_normal(ni).astype(dt)
                if dt is np.complex128:
                    coef += 1j * rng.standard_normal(nj + 1)
                    y0 += 1j * rng.standard_normal(ni)
                got, want = y0.copy(), y0.copy()
                equations._add_rows(got, rows, coef, nj)
                plain(want, rows, coef, nj)
                assert np.array_equal(got, want), (dt, nj, ni)
                ref = y0 + coef[:nj] @ rows[:nj]
                assert np.allclose(got, ref, rtol=1e-13, atol=1e-13), (dt, nj, ni)


def test_modes_projected_in_pairs_sum_as_each_mode_alone():
    """Model.pt_pair (docs/numerics.md, short loops): two modes of one kind whose rows of PT
    have the same nonzero ranges are projected together, each with its own four partial sums
    in the order it has alone. The flags are those of the ranges (computed here from PT
    itself), and a rotor with every flag off (each mode alone) has bitwise the same state
    derivative and hub loads, real and complex."""
    import dataclasses

    s = build_rotor(ref.config("peters-he", 0.35))          # 2-2-2: pairs of every kind
    m = s.model
    nz = [tuple(np.flatnonzero(row)) for row in m.PT]
    want = [i + 1 < len(nz) and nz[i] == nz[i + 1] for i in range(len(nz))]
    assert m.pt_pair.tolist() == want and any(want)
    alone = dataclasses.replace(s, model=m._replace(pt_pair=np.zeros_like(m.pt_pair)))
    rng = np.random.default_rng(3)
    x = 0.02 * rng.standard_normal((3, s.n_states))
    u = np.tile([0.15, 0.01, -0.02, -0.05], (3, 1))
    for dt in (np.float64, np.complex128):
        xd = x.astype(dt) + (1e-3j * rng.standard_normal(x.shape) if dt is np.complex128 else 0)
        psi = np.array([0.1, 1.3, 4.0])
        assert np.array_equal(rhs(psi, xd, u.astype(dt), s), rhs(psi, xd, u.astype(dt), alone))
        a, b = hub_loads(psi, xd, u.astype(dt), s), hub_loads(psi, xd, u.astype(dt), alone)
        assert np.array_equal(a.as_array(), b.as_array())


def test_blas_is_held_to_one_thread_inside_the_block_and_restored_after():
    """parallel.single_threaded_blas (the hot paths run inside it): every BLAS and OpenMP
    library threadpoolctl finds (a fresh scan, not the block's kept one) runs one thread
    inside, nested blocks included, and has its threads back after."""
    from threadpoolctl import ThreadpoolController

    def counts():
        return [lib["num_threads"] for lib in ThreadpoolController().info()]

    before = counts()
    assert before, "threadpoolctl finds no BLAS library"
    with parallel.single_threaded_blas():
        assert set(counts()) == {1}
        with parallel.single_threaded_blas():
            assert set(counts()) == {1}
        assert set(counts()) == {1}
    assert counts() == before


def test_row_spans_are_the_runs_of_nonzeros_of_each_row():
    """equations._row_spans against a plain scan of each row (random sparse rows with runs
    of every length, empty rows, rows full and a zero matrix), and the rotor's own tables:
    every nonzero inside a range, every range entry nonzero, ranges in column order."""
    from rotor_gym.model import equations

    def scan(mat):
        out = []
        for row in mat:
            runs, j = [], 0
            while j < row.size:
                if row[j] != 0.0:
                    k = j
                    while k < row.size and row[k] != 0.0:
                        k += 1
                    runs.append((j, k))
                    j = k
                else:
                    j += 1
            out.append(runs)
        return out

    rng = np.random.default_rng(11)
    mats = [np.zeros((3, 5)), np.ones((2, 4)), np.eye(6)]
    for _ in range(20):
        m = rng.standard_normal((rng.integers(1, 9), rng.integers(1, 40)))
        m[rng.random(m.shape) < rng.random()] = 0.0
        mats.append(m)
    s = _system()
    mats += [s.model.S_lin, s.model.PT]
    for m in mats:
        got = equations._row_spans(m)
        want = scan(m)
        assert got.shape[1] == max(1, max(len(r) for r in want))
        for i, runs in enumerate(want):
            k = len(runs)
            assert got[i, :k].tolist() == [list(r) for r in runs]
            assert not got[i, k:].any()                    # padded with empty ranges
    assert equations._row_spans(s.model.S_lin, np.uint64).dtype == np.uint64


def test_a_trim_and_floquet_of_a_configuration_build_the_model_three_times(monkeypatch):
    """docs/numerics.md, Threads: a system without its Model builds it once per object
    (system._model), three times in all for a trim + Floquet of a configuration in a warm
    process (two intermediate systems of the structural operator, and the one the step
    floors evaluate, whose Model the result keeps)."""
    from rotor_gym import floquet
    from rotor_gym.model import equations

    cfg = ref.config("peters-he", 0.35)
    floquet(cfg)                 # warm: the drivers compiled (no signature for compile_ahead)
    calls = []
    real = equations.model_of
    monkeypatch.setattr(equations, "model_of", lambda s: calls.append(1) or real(s))
    floquet(cfg)
    assert len(calls) == 3
    text = " ".join((Path(__file__).resolve().parents[1] / "docs" / "numerics.md")
                    .read_text().split())
    assert "seven times per trim + Floquet of a configuration" in text
    assert "three times in all in a warm process" in text
    assert "four on a process's first trim" in text
    # a process's first trim: its build also hands compile_ahead the driver's types
    from .conftest import last_word_printed

    code = ("from rotor_gym import floquet\nfrom rotor_gym.model import equations\n"
            "from tests import physics_reference as ref\n"
            "n = []\nreal = equations.model_of\n"
            "equations.model_of = lambda s: n.append(1) or real(s)\n"
            "floquet(ref.config('peters-he', 0.35))\nprint(len(n))\n")
    assert last_word_printed(code, ROTOR_GYM_THREADS="2") == "4"
