"""Every speed claim in the docs is an A/B ratio from benchmarks/ab.py with its revisions named,
quoted from a stored result (benchmarks/results/ab*.json); the flop counts and fractions of
peak come from benchmarks/results/rhs.json. Pendulum-v1 is context only, never a ratio."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
NUMERICS = (ROOT / "docs" / "numerics.md").read_text()


def _load(name: str):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location(f"_bench_{name}",
                                                      ROOT / "benchmarks" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[f"_bench_{name}"] = mod
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


@pytest.mark.parametrize("stored", ["ab.json", "ab_first_run.json", "ab_first_run_helper.json",
                                    "ab_landing.json", "ab_landing_helper.json",
                                    "ab_blas_limiter.json", "ab_fixed_costs.json"])
def test_docs_quote_the_stored_ab_tables(stored):
    result = json.loads((RESULTS / stored).read_text())
    table = _load("ab").markdown(result)
    assert table in NUMERICS, f"docs/numerics.md does not quote {stored} as ab.py prints it"
    for rev in result["meta"]["revisions"]:
        assert rev["label"] in NUMERICS          # revisions named


def test_docs_quote_the_stored_flop_counts():
    result = json.loads((RESULTS / "rhs.json").read_text())
    assert _load("rhs").markdown(result) in NUMERICS


def test_pendulum_is_never_a_yardstick():
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text()
        for bad in ("/ Pendulum-v1", "over Pendulum-v1", "Pendulum-v1 ratio",
                    "ratio to Pendulum-v1"):
            assert bad not in text, f"{path.name}: {bad!r}"


def test_the_c_kernel_revision_was_measured_with_its_kernel():
    """The A/B against a84df03 is against its C kernel, not its numpy fallback."""
    result = json.loads((RESULTS / "ab.json").read_text())
    revs = {r["label"]: r for r in result["meta"]["revisions"]}
    assert revs["a84df03"]["c_kernel_loaded"] is True


def test_the_vector_env_target_is_quoted_from_the_stored_run():
    """docs/numerics.md: 256 light rotors in the vector env (this work) against the light
    single env of 6c1e0a3, random actions in both, medians of the same run."""
    import re

    result = json.loads((RESULTS / "ab.json").read_text())
    rows = {(r["measure"], r["revision"]): r for r in result["rows"]}
    last = result["meta"]["revisions"][-1]["label"]
    vec = rows["vector light 256", last]["median"]
    single = rows["single light random", "6c1e0a3"]["median"]
    m = re.search(r"give\s+(\d+) steps/s against (\d+) for the light single env of 6c1e0a3"
                  r".*?run,\s+([\d.]+)x", NUMERICS, re.S)
    assert m, "the vector env sentence is missing"
    assert int(m[1]) == round(vec) and int(m[2]) == round(single)
    assert float(m[3]) == round(vec / single, 1)


def test_the_landing_sentence_is_the_stored_run():
    """docs/numerics.md, This landing against the previous one: the ranges of the env's, the
    study point's and trim + Floquet's speed-ups are ab_landing.json's, and every measure was
    faster in every round."""
    result = json.loads((RESULTS / "ab_landing.json").read_text())
    last = result["meta"]["revisions"][-1]["label"]
    rows = {r["measure"]: r for r in result["rows"] if r["revision"] == last}
    env = [r["ratio"] for m, r in rows.items() if not m.startswith("trim")]
    trim = [r["ratio"] for m, r in rows.items() if m.startswith("trim")]
    text = " ".join(NUMERICS.split())
    assert f"are {min(env):.2f}-{max(env):.2f}x faster in the medians" in text
    assert f"trim + Floquet {min(trim):.2f}-{max(trim):.2f}x" in text
    worst = min(rows.values(), key=lambda r: r["ratio_min"])
    assert (f"the slowest single round, {worst['ratio_min']:.2f}x, is one of "
            f"{worst['measure']}") in text


def test_the_helpers_landing_sentence_is_the_stored_run():
    """docs/numerics.md, The helper's landing: every median of ab_landing_helper.json within
    the quoted percentage of 1, and inside its rounds' spread (no change measurable)."""
    rows = list(_last_rows("ab_landing_helper.json").values())
    ratios = [r["ratio"] for r in rows]
    worst = max(abs(v - 1.0) for v in ratios)
    text = " ".join(NUMERICS.split())
    assert (f"Every median is within {100 * worst:.0f} % of 1 ({min(ratios):.2f}-"
            f"{max(ratios):.2f}x)") in text
    assert worst < 0.10
    assert all(r["ratio_min"] <= 1.0 <= r["ratio_max"] for r in rows)


def _last_rows(stored: str) -> dict[str, dict]:
    """The rows of a stored ab.py result for its last revision, by measure."""
    result = json.loads((RESULTS / stored).read_text())
    last = result["meta"]["revisions"][-1]["label"]
    return {r["measure"]: r for r in result["rows"] if r["revision"] == last}


def test_the_limiter_sentence_is_the_stored_run():
    """docs/numerics.md, Threads: the study point's and trim + Floquet M = 0's speed-ups with
    the kept threadpoolctl controller are ab_blas_limiter.json's, the study point faster in
    every round."""
    rows = _last_rows("ab_blas_limiter.json")
    sp, m0 = rows["study point fig10"], rows["trim+floquet M=0"]
    text = " ".join(NUMERICS.split())
    assert (f"is {sp['ratio']:.2f}x faster in the median and at least {sp['ratio_min']:.2f}x "
            f"in every round, and trim + Floquet at M = 0 {m0['ratio']:.2f}x") in text
    assert sp["ratio_min"] > 1.0 and m0["ratio"] > 1.0


def test_the_limiter_run_says_what_m9_and_m15_did():
    """docs/numerics.md, Threads: in ab_blas_limiter.json M = 9 gained in every round (by the
    quoted percentage in the slowest) and M = 15 has 1 inside its per-round range."""
    rows = _last_rows("ab_blas_limiter.json")
    m9, m15 = rows["trim+floquet M=9"], rows["trim+floquet M=15"]
    text = " ".join(NUMERICS.split())
    assert (f"M = 9 gained in every round, by as little as "
            f"{100 * (m9['ratio_min'] - 1):.1f} % in the slowest, and M = 15 is within its "
            "spread") in text
    assert m9["ratio_min"] > 1.0
    assert m15["ratio_min"] <= 1.0 <= m15["ratio_max"]


def test_the_fixed_costs_sentence_is_the_stored_run():
    """docs/numerics.md, Threads: the kept controller's study-point speed-up in the second run
    is ab_fixed_costs.json's; the Model built once gains little there (the median of the
    per-round speed-ups against the revision before it within 5 % of 1, every measure)."""
    result = json.loads((RESULTS / "ab_fixed_costs.json").read_text())
    first, mid, last = (r["label"] for r in result["meta"]["revisions"])
    rows = {(r["measure"], r["revision"]): r for r in result["rows"]}
    text = " ".join(NUMERICS.split())
    sp = rows["study point fig10", mid]
    assert f"the kept controller alone gave the study point {sp['ratio']:.2f}x here" in text
    assert sp["ratio_min"] > 1.0
    import statistics

    for measure, per in result["rounds"].items():       # seconds: a speed-up is old / new
        step = statistics.median(a / b for a, b in zip(per[mid], per[last]))
        assert abs(step - 1.0) < 0.05, measure


def test_the_targets_paragraph_is_the_stored_run():
    """docs/numerics.md, Against issue 23's targets: each range is of the stored run's
    speed-ups as the table gives them (median of the per-round ratios)."""
    ab = _load("ab")
    result = json.loads((RESULTS / "ab.json").read_text())
    labels = [r["label"] for r in result["meta"]["revisions"]]
    c_kernel, found, last = labels[0], labels[1], labels[-1]
    assert c_kernel == "a84df03" and found == "6c1e0a3"
    units = {r["measure"]: r["unit"] for r in result["rows"]}

    def ratio(measure, base):
        va, vb = result["rounds"][measure][base], result["rounds"][measure][last]
        return ab.summarize([ab.speedup(units[measure], x, y) for x, y in zip(vb, va)])["median"]

    def rng(measures, base):
        vals = [ratio(m, base) for m in measures]
        lo, hi = f"{min(vals):.2f}", f"{max(vals):.2f}"
        return f"{lo}x" if lo == hi else f"{lo}-{hi}x"

    text = " ".join(NUMERICS.split())
    light = ("single light zero", "single light random")
    base = ("single baseline zero", "single baseline random")
    env = light + base + tuple(f"vector {r} {n}" for r in ("light", "baseline")
                               for n in (64, 256))
    assert f"the light single env is at {rng(light, c_kernel)} the C kernel" in text
    assert f"the baseline at {rng(base, c_kernel)} (target 2x)" in text
    assert f"env {rng(env, found)} faster than 6c1e0a3 in the medians" in text
    trim = [ratio(f"trim+floquet M={m}", found) for m in (9, 15)]
    assert f"({trim[0]:.2f}x and {trim[1]:.2f}x; target: half its time)" in text


def test_the_compile_breakdown_is_the_stored_timers():
    """docs/numerics.md, the first run: the seconds per compiled function are
    compile_timers.json's (own time of run_batch = its figure minus its callees')."""
    t = json.loads((RESULTS / "compile_timers.json").read_text())["functions"]

    def c(name, dt, key="compiler_lock"):
        return t[name][dt][key]

    own = {dt: c("run_batch", dt) - c("rotor_eval", dt) - c("make_work", dt)
           for dt in ("complex128", "float64")}
    llvm = {dt: c("run_batch", dt, "llvm_lock") - c("rotor_eval", dt, "llvm_lock")
            - c("make_work", dt, "llvm_lock") for dt in own}
    text = " ".join(NUMERICS.split())
    assert (f"`rotor_eval` with its helpers {c('rotor_eval', 'complex128'):.1f} s for "
            f"complex128 and {c('rotor_eval', 'float64'):.1f} s for float64") in text
    assert (f"`run_batch` {own['complex128']:.1f} and {own['float64']:.1f} s of its own, of "
            f"which LLVM {llvm['complex128']:.1f} and {llvm['float64']:.1f} s") in text
    assert (f"`make_work` {c('make_work', 'complex128'):.1f} and "
            f"{c('make_work', 'float64'):.1f} s") in text
    f64 = c("rotor_eval", "float64") + own["float64"] + c("make_work", "float64")
    assert f"the float64 path alone ({f64:.1f} s of the figures above)" in text


def test_the_first_run_and_peak_sentences_are_the_stored_runs():
    """docs/numerics.md: the compile fell from ... to ... (cold - warm of ab_first_run.json)
    and the batched path's fraction of peak (rhs.json, batch 64)."""
    result = json.loads((RESULTS / "ab_first_run.json").read_text())
    first, last = (r["label"] for r in result["meta"]["revisions"])
    rows = {(r["measure"], r["revision"]): r["compile"] for r in result["rows"]}
    whats = ("first run demo", "first run env", "first run trim")
    old, new = [rows[w, first] for w in whats], [rows[w, last] for w in whats]
    ratios = [a / b for a, b in zip(old, new)]
    text = " ".join(NUMERICS.split())
    def span(v):
        lo, hi = f"{min(v):.0f}", f"{max(v):.0f}"
        return lo if lo == hi else f"{lo}-{hi}"

    assert (f"fell from {span(old)} s to {span(new)} s "
            f"({min(ratios):.1f}-{max(ratios):.1f}x;") in text
    demo, env, trim = new
    assert env <= 20.0 < min(demo, trim)
    assert (f"{env:.0f} s for the env's first step, within issue 23's target of at most 20 s, "
            f"and {demo:.0f} s for `rotor-gym demo` and {trim:.0f} s for `rotor-gym trim`, "
            "beyond it") in text
    timers = json.loads((RESULTS / "compile_timers.json").read_text())
    assert timers["env_run_batch_signatures"] == 1
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert 20.0 <= demo < 60.0 and (
        "the first run compiles for well under a minute of CPU (the env's first step alone "
        f"about {env:.0f} s;") in readme
    rhs = json.loads((RESULTS / "rhs.json").read_text())["rows"]
    batch = [r["fraction of one core's peak"] for r in rhs if r["path"] == "batch 64"]
    assert (f"reaches {100 * min(batch):.0f}-{100 * max(batch):.0f} % of one core's peak "
            "(rhs.json, batch 64; target 35 %)") in text


def test_the_helper_sentences_are_the_stored_run():
    """docs/numerics.md: the compile the demo and the trim wait for with the helper process
    (cold - warm of ab_first_run_helper.json), the env's unchanged, and the demo's CPU."""
    result = json.loads((RESULTS / "ab_first_run_helper.json").read_text())
    before, after = (r["label"] for r in result["meta"]["revisions"])
    rows = {(r["measure"], r["revision"]): r for r in result["rows"]}

    def c(what, rev, key="compile"):
        return rows[f"first run {what}", rev][key]

    text = " ".join(NUMERICS.split())
    assert (f"`rotor-gym demo` waits for went from {c('demo', before):.0f} s to "
            f"{c('demo', after):.0f} s and `rotor-gym trim`'s from {c('trim', before):.0f} s "
            f"to {c('trim', after):.0f} s") in text
    assert c("demo", after) < c("demo", before) and c("trim", after) < c("trim", before)
    assert (f"stayed where it was ({c('env', before):.0f} and {c('env', after):.0f} s)"
            in text)
    assert abs(c("env", after) / c("env", before) - 1.0) < 0.15
    assert (f"The CPU seconds of the demo rose from {c('demo', before, 'compile_cpu'):.0f} to "
            f"{c('demo', after, 'compile_cpu'):.0f} s") in text
    assert c("demo", after, "compile_cpu") > c("demo", after)     # the helper's CPU counted
    assert min(c("demo", after), c("trim", after)) > 20.0           # "still beyond" the target
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert ("compile their complex-step part in a helper process meanwhile and wait about "
            f"{c('demo', after):.0f} s and {c('trim', after):.0f} s)") in readme


def test_the_context_figures_are_the_stored_run():
    """docs/numerics.md, Speed: the load average and the Pendulum-v1 context figures are
    ab.json's."""
    meta = json.loads((RESULTS / "ab.json").read_text())["meta"]
    pend = meta["pendulum_v1_steps_per_s"]
    text = " ".join(NUMERICS.split())
    assert f"load average {meta['load_average_at_end']:.1f} at its end" in text
    assert (f"ran at {pend['median']:.0f} steps/s, from {pend['min']:.0f} to "
            f"{pend['max']:.0f}: context only") in text


def test_the_bounds_paragraph_is_the_stored_flop_counts():
    """docs/numerics.md, What bounds each path: the fractions of peak, the wake's share of the
    flops, the flops a cycle and the growth exponent are rhs.json's."""
    import re

    result = json.loads((RESULTS / "rhs.json").read_text())
    rows = result["rows"]
    text = " ".join(NUMERICS.split())

    def pct(v):
        return f"{100 * v:.0f}"

    def span(vals):
        lo, hi = pct(min(vals)), pct(max(vals))
        return lo if lo == hi else f"{lo}-{hi}"

    small = [r["fraction of one core's peak"] for r in rows
             if r["rotor"] in ("uniform", "pitt-peters") or
             (r["rotor"].startswith("light") and r["path"] != "complex-step")]
    assert f"(uniform, Pitt-Peters, the light rotor: {span(small)} %)" in text
    cs = [r["fraction of one core's peak"] for r in rows if r["path"] == "complex-step"]
    assert f"complex-step directions ({span(cs)} %)" in text
    wake = {r["rotor"]: r["wake share"] for r in rows if r["path"] == "single"}
    assert (f"{pct(wake['peters-he M=9 S=3'])} % at M = 9, {pct(wake['peters-he M=15 S=3'])} % "
            "at M = 15") in text
    series = [r["fraction of one core's peak"] for r in rows if r["path"] != "complex-step"
              and r["rotor"] in ("peters-he M=9 S=3", "peters-he M=12 S=3", "peters-he M=15 S=3",
                                 "baseline peters-he M=9 S=3")]
    assert f"{span(series)} % of peak from M = 9 up" in text
    light = next(r for r in rows if r["rotor"].startswith("light") and r["path"] == "single")
    flops = _load("flops")
    assert f"About {light['GFLOP/s'] / flops.CLOCK_GHZ:.1f} flops a cycle" in text
    exponent = re.search(r"n_states\^([\d.]+)", result["meta"]["note"])[1]
    assert f"grows as n_states^{exponent} over Peters-He" in text


def test_complex_step_directions_beat_real_rotors_where_the_docs_say():
    """docs/numerics.md, The compiled physics: per member, the complex-step path runs more
    revolutions per second than the single real path at Peters-He M = 15, fewer at M = 9 and
    on the light rotor (rhs.json)."""
    rows = json.loads((RESULTS / "rhs.json").read_text())["rows"]
    rate = {(r["rotor"], r["path"]): r["member rev/s"] for r in rows}
    assert rate["peters-he M=15 S=3", "complex-step"] > rate["peters-he M=15 S=3", "single"]
    for rotor in ("baseline peters-he M=9 S=3", "light 2-2-0 pitt-peters"):
        assert rate[rotor, "complex-step"] < rate[rotor, "single"]
    text = " ".join(NUMERICS.split())
    assert "at M = 15 a complex-step direction runs more revolutions per second" in text
    assert "at M = 9, since the series runs as long loops (e97fa50, below), and on the light " \
        "rotor, fewer" in text
