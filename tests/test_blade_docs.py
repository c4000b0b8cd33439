"""docs/blades.md quotes stored results: its tables are the ones this module formats from
benchmarks/results/table_blade.json (checks of the committed result, not validations), and
the stored worked example is what the code computes today (a regression guard on the case
file). ``python -m tests.test_blade_docs`` prints the tables for the docs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULT = ROOT / "benchmarks" / "results" / "table_blade.json"
DOC = ROOT / "docs" / "blades.md"
#: the thrust the study quotes for its figures (C_T / sigma), by figure: (mu, text)
QUOTED = {"fig14a": "about 0 in hover, about 0.02 at mu = 0.3, 0.02-0.06 over 0.3-0.55",
          "fig14b": "not quoted", "fig15a": "0.03 in hover, near zero at mu = 0.4",
          "fig15b": "not quoted"}


def _load() -> dict:
    return json.loads(RESULT.read_text())


def worked_example_table(res: dict) -> list[str]:
    w = res["worked_example"]
    f = w["natural_frequencies_per_rev"]
    return ["| quantity | value |", "|---|---|",
            f"| Lock number, 3 rho a c0 R / m0 (computed from the SI table) | "
            f"{w['lock_number']:.3f} |",
            f"| solidity, Q c0 / (pi R) | {w['solidity']:.4f} |",
            f"| flap1, flap2 (per rev, rotating, zero pitch) | {f['flap1']:.3f}, "
            f"{f['flap2']:.3f} |",
            f"| lag1, lag2 | {f['lag1']:.3f}, {f['lag2']:.3f} |",
            f"| torsion1 | {f['torsion1']:.3f} |"]


def thrust_table(res: dict) -> list[str]:
    w = res["worked_example"]
    mus = list(next(iter(next(iter(w["thrust_level_uniform_inflow"].values())).values())))
    head = ("| figure | collective, shaft | study's C_T/sigma | tilt | "
            + " | ".join(f"mu = {m}" for m in mus) + " |")
    rows = [head, "|" + "---|" * (4 + len(mus))]
    for fig, cond in w["conditions_deg"].items():
        for tilt, vals in w["thrust_level_uniform_inflow"][fig].items():
            used = " (spec)" if tilt == cond["spec_tilt"] else ""
            rows.append(f"| {fig} | {cond['collective']:g} deg, {cond['shaft']:g} deg | "
                        f"{QUOTED[fig]} | {tilt}{used} | "
                        + " | ".join(f"{vals[m]:.3f}" for m in mus) + " |")
    return rows


def cost_table(res: dict) -> list[str]:
    rows = ["| setting | blade | batch | ms per revolution (median) | ratio to built-in, "
            "median (min-max) over rounds |", "|---|---|---|---|---|"]
    for setting, blades in res["same_tree"].items():
        for name, per in blades.items():
            if name == "built-in":
                continue
            for batch, v in per.items():
                q = v["ratio_to_built_in"]
                rows.append(f"| {setting} | {name} | {batch.split()[1]} | "
                            f"{v['s_per_rev']['median'] * 1e3:.2f} | {q['median']:.2f} "
                            f"({q['min']:.2f}-{q['max']:.2f}) |")
    ab = res.get("against_revision")
    if ab:
        rows += ["", f"The built-in blade, this tree ({ab['this_tree']}) against "
                 f"{ab['baseline']} (the landing before table blades), {ab['rounds']} "
                 "interleaved rounds in fresh processes:", "",
                 "| setting | batch | ratio (min-max) |", "|---|---|---|"]
        for setting, per in ab["settings"].items():
            for batch, v in per.items():
                q = v["ratio_this_tree_to_baseline"]
                rows.append(f"| {setting} | {batch.split()[1]} | {q['median']:.2f} "
                            f"({q['min']:.2f}-{q['max']:.2f}) |")
    return rows


@pytest.mark.parametrize("table", [worked_example_table, thrust_table, cost_table])
def test_docs_quote_the_stored_results(table):
    doc = DOC.read_text()
    for line in table(_load()):
        assert line in doc, f"docs/blades.md lacks (or has another value in): {line}"


def test_stored_worked_example_is_what_the_code_computes():
    """Regression guard: the stored frequencies and Lock number are today's.

    The frequencies to 1e-7: values stored from a venv with other numpy / scipy builds
    differed from the pinned environment's by up to 1.4e-8 (lag1; the table blade's
    finite-element eigenproblem goes through LAPACK), while a change of the model moves them by
    far more."""
    from rotor_gym import load_config, natural_frequencies

    cfg = load_config(ROOT / "rotor_gym" / "cases" / "soft_inplane_model_rotor.toml")
    w = _load()["worked_example"]
    assert cfg.rotor.lock_number == pytest.approx(w["lock_number"], rel=1e-12)
    nf = natural_frequencies(cfg).as_dict()
    for key, val in w["natural_frequencies_per_rev"].items():
        assert nf[key] == pytest.approx(val, rel=1e-7), key


def test_the_docs_claims_about_the_thrust_hold():
    """docs/blades.md: the quoted thrust of Figs 14 is reached with the shaft tilted aft and
    that of Figs 15 (falling to zero as mu grows) only with it tilted forward."""
    t = _load()["worked_example"]["thrust_level_uniform_inflow"]
    for fig in ("fig14a", "fig14b"):
        aft = [t[fig]["aft"][m] for m in ("0", "0.1", "0.2", "0.3", "0.4", "0.55")]
        assert abs(aft[0]) < 1e-6 and all(b > a for a, b in zip(aft, aft[1:]))
        assert all(v < 0 for v in list(t[fig]["forward"].values())[1:])
    a = t["fig14a"]["aft"]
    assert 1.5 < a["0.3"] / 0.02 < 2.5 and a["0.55"] < 0.06 * 1.5       # 1.9x and 1.3x
    for fig in ("fig15a", "fig15b"):
        fwd = t[fig]["forward"]
        assert fwd["0"] > 0.0 and fwd["0.4"] < 0.0 < fwd["0.2"]         # falls through zero
        assert t[fig]["aft"]["0.4"] > 3 * t[fig]["aft"]["0"]            # aft: it rises


def test_the_docs_cost_sentences_are_the_stored_run():
    """docs/blades.md, Cost: the ranges quoted are the stored medians', and the model rotor's
    revolution costs twice because it takes twice the steps (the structural step floor)."""
    import sys

    res = _load()
    doc = " ".join(DOC.read_text().split())

    def rng(blade):
        med = [v["ratio_to_built_in"]["median"] for per in res["same_tree"].values()
               for v in per[blade].values()]
        return f"{min(med):.2f}-{max(med):.2f}"

    assert f"the uniform table runs at {rng('uniform table')} of" in doc
    assert f"costs about twice per revolution ({rng('model-rotor table')})" in doc
    ab = [v["ratio_this_tree_to_baseline"]["median"]
          for per in res["against_revision"]["settings"].values() for v in per.values()]
    assert f"takes {min(ab):.2f}-{max(ab):.2f} of its time at 6c1e0a3" in doc
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from table_blade import model_rotor_table
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    from rotor_gym import build_rotor, load_config

    base = load_config(overrides={"flight.advance_ratio": 0.3, "wake.model": "pitt-peters"})
    table = base.replace(model_rotor_table())
    built_in, stepped = build_rotor(base).steps_per_rev, build_rotor(table).steps_per_rev
    assert (built_in, stepped) == (72, 144)
    assert f"{stepped} steps per revolution instead of {built_in}" in doc


if __name__ == "__main__":
    for table in (worked_example_table, thrust_table, cost_table):
        print("\n".join(table(_load())), end="\n\n")
