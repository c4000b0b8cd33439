"""Not validations: the committed results of issue 24 (benchmarks/results/rl_trim.json) say
what docs/training.md says. The docs' tables are made from the JSON by
benchmarks/rl_trim_compare.py and must appear there verbatim; the claims in the text are
checked one by one against the same numbers."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest

from training.runs import ROOT

RES = json.loads((ROOT / "benchmarks" / "results" / "rl_trim.json").read_text())
DOCS = (ROOT / "docs" / "training.md").read_text()
KEYS = ("median_final_residual", "median_time_to_trim", "max_control_error_deg",
        "divergences")


def _compare():
    spec = importlib.util.spec_from_file_location(
        "rl_trim_compare", ROOT / "benchmarks" / "rl_trim_compare.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("rotor", ["light", "baseline"])
def test_lqi_entries_have_the_keys_of_pi(rotor):
    for name in ("lqi-state", "lqi-observer"):
        s = RES[rotor][name]
        assert set(KEYS) <= set(s) and len(s["points"]) == 15
        assert s["divergences"] == 0
        assert all(r < 1.0 for r in s["spectral_radius"].values())


def test_docs_tables_are_the_json():
    tables = _compare().tables(RES)
    assert set(tables) == {"light", "baseline", "held_out"}
    for name, table in tables.items():
        assert table in DOCS, f"docs/training.md lacks the {name} table of the JSON"


def test_seed_aggregates_are_their_seeds():
    seeds = RES["light"]["seeds"]
    assert {"sac-150k", "sac-50k", "sac-randomized-50k", "ppo64-50k"} <= set(seeds)
    for s in seeds.values():
        assert s["seeds"] == [0, 1, 2] and len(s["per_seed"]) == 3
        for k in KEYS:
            v = np.array([p[k] for p in s["per_seed"]])
            assert s["mean"][k] == pytest.approx(v.mean())
            assert s["std"][k] == pytest.approx(v.std())
            assert s["min"][k] == v.min() and s["max"][k] == v.max()


def test_held_out_has_every_case_and_controller():
    cases = {"lock-3.6", "lock-6.6", "lag-0.6", "lag-0.8", "noise-1%", "noise-5%", "gust"}
    assert set(RES["held_out"]) == cases
    for res in RES["held_out"].values():
        assert {"pi", "lqi-state", "lqi-observer", "sac-50k", "sac-randomized-50k"} <= set(res)
        for name, s in res.items():
            assert set(KEYS) <= set(s)
            if name.startswith(("sac", "ppo")):
                assert s["seeds"] == [0, 1, 2]
                for k in KEYS:
                    assert s[k] == pytest.approx(np.mean([p[k] for p in s["per_seed"]]))


def _points(s, key="final_residual"):
    return [p[key] if p[key] is not None else 41 for p in s["points"]]


def test_lqi_claims_of_the_docs():
    """docs/training.md, The model-based optimum: the numbers and counts of its list."""
    light, base = RES["light"], RES["baseline"]
    seeds = json.loads((ROOT / "benchmarks" / "results" / "rl_trim_seeds.json").read_text())
    sacs = [light["sac"], seeds["1"]["sac"], seeds["2"]["sac"]]
    assert round(light["lqi-state"]["median_final_residual"], 4) == 0.0169
    assert light["lqi-state"]["median_time_to_trim"] == 5
    assert round(base["lqi-state"]["median_final_residual"], 4) == 0.0130
    assert base["lqi-state"]["median_time_to_trim"] == 4
    assert round(light["lqi-observer"]["median_final_residual"], 4) == 0.0263
    assert light["lqi-observer"]["median_time_to_trim"] == 16
    mean_res = np.mean([s["median_final_residual"] for s in sacs])
    assert round(mean_res, 4) == 0.0211
    assert round(mean_res / light["lqi-state"]["median_final_residual"] - 1, 2) == 0.25
    assert round(np.mean([s["median_time_to_trim"] for s in sacs]), 1) == 12.3
    assert round(base["sac"]["median_final_residual"], 4) == 0.0266     # seed 0
    b30 = base["seeds"]["sac-30k"]
    assert round(b30["mean"]["median_final_residual"], 4) == 0.0294
    assert round(b30["mean"]["median_time_to_trim"], 1) == 13.7
    assert round(b30["mean"]["median_final_residual"]
                 / base["lqi-state"]["median_final_residual"] - 1, 2) == 1.27
    lqi_t, lqi_r = _points(light["lqi-state"], "time_to_trim"), _points(light["lqi-state"])
    obs_r = _points(light["lqi-observer"])
    lower = []
    for s in sacs:
        t, r = _points(s, "time_to_trim"), _points(s)
        assert all(a > b for a, b in zip(t, lqi_t))            # slower at every point
        lower.append([k for k in range(15) if r[k] < lqi_r[k]])
        assert sum(a < b for a, b in zip(r, obs_r)) == 8
    assert [len(x) for x in lower] == [5, 2, 4]
    grid_mu = [p["advance_ratio"] for p in light["sac"]["points"]]
    assert all(0.1 <= grid_mu[k] <= 0.3 for x in lower for k in x)
    rad = [v for r in ("light", "baseline") for v in RES[r]["lqi-state"]["spectral_radius"]
           .values()]
    assert 0.95 <= min(RES["light"]["lqi-state"]["spectral_radius"].values())
    assert 0.93 <= min(rad) and max(rad) < 0.995


def test_held_out_claims_of_the_docs():
    """docs/training.md, Rotors it never saw: the list under the table."""
    h = RES["held_out"]

    def r(case, name):
        return h[case][name]["median_final_residual"]

    def t(case, name):
        return h[case][name]["median_time_to_trim"]

    sacs = ("sac-50k", "sac-randomized-50k")
    for case, lo, hi, pi in (("noise-1%", 0.103, 0.109, 0.121),
                             ("noise-5%", 0.432, 0.438, 0.465)):
        assert [round(r(case, n), 3) for n in sacs] == [hi, lo] or \
            sorted(round(r(case, n), 3) for n in sacs) == [lo, hi]
        assert round(r(case, "pi"), 3) == pi
        assert min(h[case], key=lambda n: r(case, n)) in sacs
    assert [round(r("noise-1%", n), 3) for n in ("lqi-state", "lqi-observer")] == [0.150, 0.172]
    assert [round(r("noise-5%", n), 3) for n in ("lqi-state", "lqi-observer")] == [0.760, 0.816]
    assert all(39 <= t("noise-1%", n) <= 41 for n in h["noise-1%"])
    assert [round(r("lag-0.8", n), 3) for n in ("lqi-observer", "lqi-state")] == [0.079, 0.086]
    assert t("lag-0.8", "lqi-state") == t("lag-0.8", "lqi-observer") == 35
    assert (round(r("lag-0.8", "pi"), 3), t("lag-0.8", "pi")) == (0.045, 16)
    assert (round(r("lag-0.8", "sac-50k"), 3), round(t("lag-0.8", "sac-50k"))) == (0.044, 17)
    assert [round(r("lag-0.6", n), 3) for n in sacs] == [0.041, 0.041]
    assert min(h["lag-0.6"], key=lambda n: r("lag-0.6", n)) in sacs
    assert (round(r("lag-0.6", "lqi-state"), 3), round(r("lag-0.6", "pi"), 3)) == (0.044, 0.059)
    assert min(h["lag-0.6"], key=lambda n: t("lag-0.6", n)) == "lqi-state"
    assert t("lag-0.6", "lqi-state") == 17
    assert sorted(round(t("lag-0.6", n)) for n in sacs) == [24, 26]
    for case in ("lock-3.6", "lock-6.6", "gust"):
        assert min(h[case], key=lambda n: r(case, n)).startswith("lqi")
        assert min(h[case], key=lambda n: t(case, n)).startswith("lqi")
        assert r(case, "sac-50k") < r(case, "pi") and t(case, "sac-50k") < t(case, "pi")
    assert (round(r("lock-3.6", "lqi-state"), 3), t("lock-3.6", "lqi-state")) == (0.036, 9)
    assert (round(r("gust", "lqi-state"), 3), t("gust", "lqi-state")) == (0.023, 13)
    for case in ("lock-3.6", "lock-6.6", "lag-0.8", "gust"):
        assert r(case, "sac-randomized-50k") > r(case, "sac-50k")
    spread = max(h["lag-0.6"][n]["std"]["median_final_residual"] for n in sacs)
    assert abs(r("lag-0.6", "sac-randomized-50k") - r("lag-0.6", "sac-50k")) < spread
    gain = r("noise-1%", "sac-50k") - r("noise-1%", "sac-randomized-50k")
    assert 0 < gain < max(h["noise-1%"][n]["std"]["median_final_residual"] for n in sacs)
    seeds = RES["light"]["seeds"]
    assert round(seeds["sac-randomized-50k"]["mean"]["max_control_error_deg"], 3) == 0.150
    assert round(seeds["sac-50k"]["mean"]["max_control_error_deg"], 3) == 0.038
    for case in h:
        ratio = r(case, "ppo64-50k") / r(case, "pi")
        assert ratio < 1.1 if case != "lag-0.8" else ratio > 1.1
    assert (round(r("lag-0.8", "ppo64-50k"), 3), round(r("lag-0.8", "pi"), 3)) == (0.066, 0.045)


def test_seed_claims_of_the_docs():
    """docs/training.md, Seeds, and PPO on 64 envs."""
    light, seeds = RES["light"], RES["light"]["seeds"]
    m = seeds["sac-50k"]["mean"]
    assert round(m["median_final_residual"], 4) == 0.0387 and m["median_time_to_trim"] == 19
    assert round(seeds["sac-50k"]["std"]["median_final_residual"], 4) == 0.0031
    assert (round(light["pi"]["median_final_residual"], 4), light["pi"]["median_time_to_trim"]) \
        == (0.0558, 29)
    ppo = seeds["ppo64-50k"]
    assert round(ppo["mean"]["median_time_to_trim"], 1) == 30.3
    assert ppo["mean"]["median_final_residual"] > light["pi"]["median_final_residual"]
    assert round(ppo["mean"]["median_final_residual"], 4) == 0.0657
    assert ppo["timesteps"] == [51200] * 3 and 51200 // (64 * 40) == 20
    walls = [w for s in seeds.values() for w in s.get("training_wall_s", [])]
    assert len(walls) == 9 and 550 < min(walls) < 650 and 2800 < max(walls) < 2950


def test_baseline_seeds_are_their_seeds_and_the_docs_claims():
    """docs/training.md: the baseline rotor's SAC 30k over seeds 0, 1, 2 (seed 0 the
    committed ``baseline.sac``), against PI and the observer LQI point by point."""
    base = RES["baseline"]
    s = base["seeds"]["sac-30k"]
    assert s["seeds"] == [0, 1, 2] and len(s["per_seed"]) == len(s["per_seed_points"]) == 3
    assert s["runs"][0] == base["sac"]["run"]
    for k in KEYS:
        assert s["per_seed"][0][k] == base["sac"][k]
        vals = [p[k] for p in s["per_seed"]]
        assert s["mean"][k] == pytest.approx(np.mean(vals))
        assert s["std"][k] == pytest.approx(np.std(vals))
    pi, obs = base["pi"], base["lqi-observer"]
    assert round(obs["median_final_residual"], 4) == 0.0193
    assert obs["median_time_to_trim"] == 14
    per = s["per_seed"]
    assert [round(p["median_final_residual"], 3) for p in per[1:]] == [0.029, 0.033]
    assert [p["median_time_to_trim"] for p in per[1:]] == [13, 15]
    assert max(p["max_control_error_deg"] for p in per[1:]) < 0.033
    assert all(p["median_final_residual"] < pi["median_final_residual"]
               and p["median_time_to_trim"] < pi["median_time_to_trim"] for p in per)

    def ttt(p):
        return p["time_to_trim"] if p["time_to_trim"] is not None else 41

    lower = [sum(a["final_residual"] < b["final_residual"] for a, b in zip(pts, pi["points"]))
             for pts in s["per_seed_points"]]
    assert lower == [15, 12, 13]
    slower = [[(b["advance_ratio"], b["thrust_level"], ttt(a), ttt(b))
               for a, b in zip(pts, pi["points"]) if ttt(a) > ttt(b)]
              for pts in s["per_seed_points"]]
    assert slower[1] == [] and slower[2] == [(0.1, 0.1, 25, 20), (0.2, 0.1, 20, 17)]
    vs_obs = [sum(a["final_residual"] < b["final_residual"]
                  for a, b in zip(pts, obs["points"])) for pts in s["per_seed_points"]]
    assert vs_obs == [5, 6, 5]
    doc = " ".join(DOCS.split())
    for phrase in ("lower at only 5, 6 and 5 of the 15 points",
                   "seed 1 has the lower residual at 12 of the 15 points and seed 2 at 13",
                   "25 against 20 and 20 against 17 revolutions",
                   "(0.0294 +- 0.0026 in 13.7 +- 0.9 against 0.0371 in 17)"):
        assert phrase in doc, phrase


def test_regression_guard_baseline_pi_is_the_committed_one():
    """Regression guard (docs/training.md: PI re-evaluated gives the committed numbers to
    1e-12 relative and the same revolutions to trim, so the committed seed 0 of SAC 30k is
    compared on the same env): PI over the baseline rotor's nominal grid, evaluated now."""
    from training import evaluate as ev

    newton = ev._case_newton("baseline", None, ev.GRID)
    got = ev._summary(ev.evaluate_controller("pi", "baseline", ev.GRID), newton)
    want = RES["baseline"]["pi"]
    assert got["median_time_to_trim"] == want["median_time_to_trim"]
    for key in ("median_final_residual", "max_control_error_deg"):
        assert got[key] == pytest.approx(want[key], rel=1e-12, abs=0.0), key
    assert [p["time_to_trim"] for p in got["points"]] == [
        p["time_to_trim"] for p in want["points"]]
    assert [p["final_residual"] for p in got["points"]] == pytest.approx(
        [p["final_residual"] for p in want["points"]], rel=1e-12, abs=0.0)
    walls = RES["baseline"]["seeds"]["sac-30k"]["training_wall_s"][1:]
    assert all(abs(w - 3530) < 30 for w in walls)
    assert "about 3530 s each" in " ".join(DOCS.split())
