"""Training runs of RL trim controllers: the environments they train on, their hyperparameter
files, and their run folders (write and load).

A run folder ``training/runs/<algo>-<rotor>-<seed>-<timestamp>/`` holds ``config.yml`` (the
resolved hyperparameters, environment options and command line), ``model.zip`` (the final
model), ``best_model.zip`` (EvalCallback's best), ``vecnormalize.pkl`` (observation
normalization statistics, when used), ``evaluations.npz`` (the evaluation log),
``checkpoints/`` and ``run.json`` (git revision, wall time, env steps per second).

SB3 model files and ``vecnormalize.pkl`` are pickles: loading one runs code from it. Load only
runs you trust.
"""

from __future__ import annotations

import inspect
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import yaml

__all__ = ["ALGOS", "ROTORS", "ACTION_FORMS", "ENV_KEY", "RunError", "CYCLIC_RANGE_DEG",
           "task_control_ranges", "load_hyperparams",
           "make_env", "load_run", "LoadedRun", "git_revision", "run_cli",
           "learning_schedule"]

ROOT = Path(__file__).resolve().parents[1]
ENV_KEY = "RotorFLT-v0"
#: The light rotor of the experiments (2-2-0 elastic blade, Pitt-Peters, 24 steps/rev) and the
#: env's default (2-2-2, Peters-He M = 9, S = 3).
ROTORS: dict[str, dict[str, Any] | None] = {
    "light": {"wake.model": "pitt-peters", "blade.torsion_modes": 0,
              "numerics.steps_per_rev": 24, "numerics.gauss_points": 8},
    "baseline": None,
}
#: Action forms: a correction to PI's control value (cannot leave a bias), the control value
#: itself, or an increment of it (RotorFLT-v0's own modes).
ACTION_FORMS = ("residual-pi", "absolute", "increment")
_ZOO_KEYS = {"policy", "n_timesteps", "normalize", "n_envs", "env"}
#: Cyclic range of the trim task (deg): the Newton trim of the evaluation grid needs up to
#: -12.4 deg of longitudinal cyclic (baseline, mu = 0.4, C_T/sigma = 0.14); the env's +-10 deg
#: default cannot reach it.
CYCLIC_RANGE_DEG = 15.0
_ENV_KEYS = {"action_form", "reward", "observe", "scale_deg", "episode_steps",
             "cyclic_range_deg", "correction_weight", "advance_ratio", "thrust_level",
             "perturbation"}


class RunError(ValueError):
    """A bad training input: one line naming it."""


def algos() -> dict[str, type]:
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}


ALGOS = ("ppo", "sac", "td3")


def learning_schedule(value: Any) -> Any:
    """rl-zoo's "lin_3e-4": a linear schedule from 3e-4 to 0."""
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress: progress * start
    return value


def load_hyperparams(path: Path, algo: str) -> dict[str, Any]:
    """The ``RotorFLT-v0`` entry of an rl-zoo style YAML file, checked: zoo keys (policy,
    n_timesteps, normalize, n_envs, env), the ``env`` options of this project, and the
    algorithm's own keyword arguments; anything else is refused by name."""
    try:
        raw = yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise RunError(f"config file {str(path)!r} does not exist") from None
    except yaml.YAMLError as err:
        raise RunError(f"config file {path}: malformed YAML ({str(err).splitlines()[0]})") \
            from None
    if not isinstance(raw, dict) or ENV_KEY not in raw or not isinstance(raw[ENV_KEY], dict):
        raise RunError(f"config file {path}: needs a mapping under {ENV_KEY!r}")
    hp = dict(raw[ENV_KEY])
    cls = algos()[algo]
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "policy"}
    unknown = sorted(set(hp) - accepted - _ZOO_KEYS)
    if unknown:
        raise RunError(f"config file {path}: unknown key(s) {unknown} for {algo}; accepted: "
                       f"{sorted(_ZOO_KEYS)} and {cls.__name__}'s keywords")
    env = hp.get("env", {}) or {}
    bad_env = sorted(set(env) - _ENV_KEYS)
    if bad_env:
        raise RunError(f"config file {path}: unknown env option(s) {bad_env}; accepted: "
                       f"{sorted(_ENV_KEYS)}")
    if env.get("action_form", "residual-pi") not in ACTION_FORMS:
        raise RunError(f"config file {path}: env.action_form must be one of {ACTION_FORMS}")
    return hp


def task_control_ranges(cyclic_range_deg: float) -> dict[str, tuple[float, float]]:
    """The env's ``control_ranges_deg`` of the trim task: both cyclics +-``cyclic_range_deg``."""
    try:
        c = float(cyclic_range_deg)
    except (TypeError, ValueError):
        c = float("nan")
    if not 0.0 < c <= 30.0:
        raise RunError(f"env.cyclic_range_deg must be a number in (0, 30] deg, "
                       f"got {cyclic_range_deg!r}")
    return {"lateral_cyclic": (-c, c), "longitudinal_cyclic": (-c, c)}


def make_env(rotor: str | dict | None, env_opts: dict[str, Any], seed: int | None = None):
    """One training or evaluation env (a gymnasium.Env) for the options of a run."""
    import gymnasium as gym

    import rotor_gym  # noqa: F401  (registers RotorFLT-v0)
    from envs.residual_trim import PIResidualTrim

    config = ROTORS[rotor] if isinstance(rotor, str) and rotor in ROTORS else rotor
    form = env_opts.get("action_form", "residual-pi")
    kw = {"config": config, "max_episode_steps": int(env_opts.get("episode_steps", 40)),
          "advance_ratio": tuple(env_opts.get("advance_ratio", (0.0, 0.4))),
          "thrust_level": tuple(env_opts.get("thrust_level", (0.06, 0.14))),
          "perturbation": float(env_opts.get("perturbation", 0.1)),
          "control_ranges_deg": task_control_ranges(env_opts.get("cyclic_range_deg",
                                                                 CYCLIC_RANGE_DEG))}
    if form == "residual-pi":
        env = gym.make(ENV_KEY, action_mode="absolute", **kw)
        env = PIResidualTrim(env, scale_deg=float(env_opts.get("scale_deg", 0.5)),
                             observe=env_opts.get("observe", "errors"),
                             reward=env_opts.get("reward", "log"),
                             correction_weight=float(env_opts.get("correction_weight", 0.0)))
    else:
        env = gym.make(ENV_KEY, action_mode=form, observe_loads=True, observe_flight=True, **kw)
    if seed is not None:
        env.reset(seed=seed)
    return env


def git_revision() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return out.stdout.strip() + ("+uncommitted" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class LoadedRun:
    """A run folder loaded for acting: ``act(obs)`` the deterministic action of the policy,
    through the stored observation normalization."""

    def __init__(self, run_dir: Path, which: str = "model") -> None:
        run_dir = Path(run_dir)
        cfg_path = run_dir / "config.yml"
        model_path = run_dir / f"{which}.zip"
        if not cfg_path.exists() or not model_path.exists():
            raise RunError(f"{run_dir} is not a run folder: it lacks "
                           f"{'config.yml' if not cfg_path.exists() else model_path.name}")
        self.dir = run_dir
        self.config = yaml.safe_load(cfg_path.read_text())
        self.algo = self.config["algo"]
        self.model = algos()[self.algo].load(model_path, device="cpu")
        self.obs_rms = None
        norm = run_dir / "vecnormalize.pkl"
        if norm.exists():
            import pickle

            with open(norm, "rb") as fh:
                vn = pickle.load(fh)
            self.obs_rms, self.clip_obs, self.epsilon = vn.obs_rms, vn.clip_obs, vn.epsilon

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        return np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
                       -self.clip_obs, self.clip_obs).astype(np.float32)

    def act(self, obs: np.ndarray) -> np.ndarray:
        action, _ = self.model.predict(self.normalize(np.asarray(obs)), deterministic=True)
        return action

    def make_env(self, seed: int | None = None):
        return make_env(self.config["rotor"], self.config["env"], seed)


def run_cli(main, prog: str) -> None:
    """``main(sys.argv[1:])`` with a bad input as one line on stderr and exit code 2."""
    import sys

    try:
        main(sys.argv[1:])
    except RunError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        sys.exit(2)


def load_run(run_dir: Path, which: str = "model") -> LoadedRun:
    """Load a run folder (see :class:`LoadedRun`; the files are pickles: trusted runs only)."""
    return LoadedRun(run_dir, which)
