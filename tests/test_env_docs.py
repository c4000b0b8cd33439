"""The env's tables in docs/env.md and in the RotorFLTEnv docstring checked against the code
(``observation_labels``, ``state_scale`` and the constants of ``envs.params``), and the
constructor signatures against each other, so that the documentation cannot drift."""

from __future__ import annotations

import ast
import inspect
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs
import rotor_gym  # noqa: F401  (registers RotorFLT-v0)
from envs import params as P
from envs.trim_task import ERROR_SCALES, TRIM_TARGETS

from .env_cases import LIGHT

DOCS = (Path(__file__).resolve().parents[1] / "docs" / "env.md").read_text()
DOCSTRING = envs.RotorFLTEnv.__doc__
SOURCES = {"docs/env.md": DOCS, "RotorFLTEnv docstring": DOCSTRING}


def _table(text: str, heading: str) -> list[list[str]]:
    """Body rows (cells stripped) of the first table after the line starting with
    ``heading``."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith(heading))
    rows: list[list[str]] = []
    for line in lines[start + 1:]:
        s = line.strip()
        if not s.startswith("|"):
            if rows:
                break
            continue
        cells = [c.strip() for c in s.strip("|").split("|")]
        if not set(cells[0]) <= set("-: "):
            rows.append(cells)
    return rows[1:]                                   # without the header row


@pytest.fixture(scope="module")
def default_params() -> P.RotorFLTParams:
    return gym.make("RotorFLT-v0").unwrapped.params


@pytest.mark.parametrize("source", SOURCES)
def test_observation_table_matches_labels_and_scales(source, default_params):
    p = default_params
    labels, scale = p.observation_labels, p.state_scale
    rows = _table(SOURCES[source], "## Observation")
    covered: list[int] = []
    optional: list[tuple[str, str, str]] = []
    for index, what, sc in (r[:3] for r in rows):
        m = re.fullmatch(r"(\d+)(?: - (\d+))?", index)
        if m is None:
            optional.append((index, what, sc))
            continue
        a, b = int(m[1]), int(m[2] or m[1])
        covered += range(a, b + 1)
        labs = labels[a:b + 1]
        blade = re.match(r"blade (\d+)", what)
        if blade:
            assert all(lab.startswith(f"state.b{blade[1]}.") for lab in labs), (source, index)
        if "displacement" in what:
            assert not any(lab.endswith("_dot") for lab in labs), (source, index)
            assert sc == f"{P.DISPLACEMENT_SCALE:g}"
        if "velocit" in what:
            assert all(lab.endswith("_dot") for lab in labs), (source, index)
            assert sc == f"{P.VELOCITY_SCALE:g}"
        if what.startswith("wake"):
            kind = re.search(r"(alpha|beta)_", what)[1]
            assert all(lab.startswith(f"state.wake.{kind}_") for lab in labs), (source, index)
            assert all(lab.endswith("^0") == ("^0" in what) for lab in labs), (source, index)
            assert sc == f"{P.WAKE_SCALE:g}"
        ref = re.fullmatch(r"as (\d+) - (\d+)", sc)
        if ref:
            block = scale[int(ref[1]):int(ref[2]) + 1]
            np.testing.assert_array_equal(scale[a:b + 1], np.resize(block, b + 1 - a))
        else:
            assert np.all(scale[a:b + 1] == float(sc)), (source, index)
    assert covered == list(range(p.system.n_states)), source
    # the optional entries, in the order of the labels of an env that has them all
    opt = gym.make("RotorFLT-v0", config=LIGHT, steps_per_revolution=2, observe_loads=True,
                   observe_controls=True, observe_flight=True).unwrapped.params
    n_c = len(opt.controls)
    groups = {"sin psi": ("sin_azimuth", "2", "1"),
              "C_T, C_H": ("load.", str(len(rotor_gym.model.system.LOAD_NAMES)),
                      f"{P.LOAD_SCALE:g} sigma"),
              "control": ("control.", "n_c", "1"),
              "mu": ("flight.", "2", f"{P.ADVANCE_RATIO_SCALE:g}, {P.THRUST_LEVEL_SCALE:g}")}
    order = []
    for index, what, sc in optional:
        key = next(k for k in groups if k in what)
        prefix, count, want = groups[key]
        assert index == f"+{count}" and sc == want, (source, what)
        order.append(prefix)
    extra = opt.observation_labels[opt.system.n_states:]
    firsts = [next(i for i, lab in enumerate(extra) if lab.startswith(prefix))
              for prefix in order]
    assert firsts == sorted(firsts) and len(extra) == 2 + 6 + n_c + 2, source


@pytest.mark.parametrize("source", SOURCES)
def test_action_table_matches_control_ranges(source):
    rows = _table(SOURCES[source], "## Action")
    seen = []
    for name, rng, inc in (r[:3] for r in rows):
        control = next(c for c in P.CONTROL_NAMES if name.startswith(c.split("_")[0]))
        lo, hi = (float(v) for v in re.search(r"(-?[\d.]+) \.\. (-?[\d.]+)", rng).groups())
        assert (lo, hi) == P.CONTROL_RANGES_DEG[control], (source, name)
        assert float(re.search(r"([\d.]+) deg", inc)[1]) == P.MAX_INCREMENT_DEG, (source, name)
        seen.append(control)
    assert seen == list(P.CONTROL_NAMES), source


def test_error_scales_in_the_docs():
    text = ", ".join(f"{ERROR_SCALES[t]:g}" for t in TRIM_TARGETS)
    for source, body in SOURCES.items():
        assert text in " ".join(body.split()), source


def test_keyword_table_and_signatures_agree():
    single = inspect.signature(envs.RotorFLTEnv.__init__).parameters
    names = [n for n in single if n != "self"]
    rows = _table(DOCS, "## Constructor keywords")
    documented = [r[0].strip("`") for r in rows]
    assert documented == names + ["max_episode_steps"]
    for row in rows:
        name, default = row[0].strip("`"), row[1].strip("`")
        try:
            value = ast.literal_eval(default)
        except (ValueError, SyntaxError):
            continue                              # described, not a literal
        want = gym.spec("RotorFLT-v0").max_episode_steps if name == "max_episode_steps" \
            else single[name].default
        assert value == want, name
    # the docstring's Arguments call names every keyword in the same order
    call = re.search(r'gym\.make\("RotorFLT-v0", (.*?)\)``', " ".join(DOCSTRING.split()))[1]
    assert re.findall(r"(\w+)=", call) == names
    # the vector env and make_params take the same keywords with the same defaults
    vector = inspect.signature(envs.RotorFLTVectorEnv.__init__).parameters
    make = inspect.signature(P.make_params).parameters
    for name in names:
        assert vector[name].default == single[name].default, name
        if name != "render_mode":
            assert make[name].default == single[name].default, name
