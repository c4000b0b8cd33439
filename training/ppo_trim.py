"""A small PPO trim-controller experiment on RotorFLT-v0, compared with the PI baseline.

Trains stable-baselines3 PPO on the batched env (``envs.as_sb3_vec_env``: one batched
right-hand side for all environments) with increment actions, observed hub loads, controls
and flight condition, flight conditions sampled per episode; then flies the same evaluation
episodes with the deterministic policy and with :class:`envs.PITrimController`, and writes the
trim residuals to JSON.

    python training/ppo_trim.py                        # light rotor, 20k steps (~12 s)
    python training/ppo_trim.py --rotor baseline --timesteps 200000 --num-envs 64

``--rotor light`` is the 2-2-0 elastic blade with Pitt-Peters inflow and 24 integrator steps
per revolution; ``baseline`` the env default (2-2-2, Peters-He M = 9, S = 3).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

ROTORS: dict[str, dict[str, Any] | None] = {
    "light": {"wake.model": "pitt-peters", "blade.torsion_modes": 0,
              "numerics.steps_per_rev": 24, "numerics.gauss_points": 8},
    "baseline": None,
}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rotor", choices=sorted(ROTORS), default="light")
    p.add_argument("--timesteps", type=int, default=20_000)
    p.add_argument("--num-envs", type=int, default=16)
    p.add_argument("--episode-steps", type=int, default=40, help="time limit (revolutions)")
    p.add_argument("--advance-ratio", type=float, nargs=2, default=(0.1, 0.3),
                   metavar=("LOW", "HIGH"))
    p.add_argument("--thrust-level", type=float, nargs=2, default=(0.08, 0.12),
                   metavar=("LOW", "HIGH"))
    p.add_argument("--eval-episodes", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=ROOT / "training" / "results",
                   help="folder for ppo_trim.json and the saved model")
    p.add_argument("--no-save", action="store_true", help="do not save the model")
    return p.parse_args(argv)


def env_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    return {"config": ROTORS[args.rotor], "action_mode": "increment", "observe_loads": True,
            "observe_controls": True, "observe_flight": True,
            "advance_ratio": tuple(args.advance_ratio), "thrust_level": tuple(args.thrust_level)}


def evaluate(policy, args: argparse.Namespace) -> list[dict[str, Any]]:
    """Fly ``eval_episodes`` episodes (seeds seed + 1000 + k) with ``policy(obs, env, info)``;
    the trim residual at the end and its mean over the last quarter of each episode."""
    import gymnasium as gym

    out = []
    for k in range(args.eval_episodes):
        env = gym.make("RotorFLT-v0", max_episode_steps=args.episode_steps, **env_kwargs(args))
        obs, info = env.reset(seed=args.seed + 1000 + k)
        state = policy.start(env, info) if hasattr(policy, "start") else None
        residuals = []
        done = False
        while not done:
            action = policy(obs, info, state)
            obs, _, terminated, truncated, info = env.step(action)
            residuals.append(info["trim_residual"])
            done = terminated or truncated
        tail = residuals[-max(1, len(residuals) // 4):]
        out.append({"seed": args.seed + 1000 + k, "advance_ratio": info["advance_ratio"],
                    "thrust_level": info["thrust_level"], "final_residual": residuals[-1],
                    "tail_mean_residual": float(np.mean(tail)), "steps": len(residuals),
                    "terminated": bool(terminated)})
    return out


class _PIPolicy:
    def start(self, env, info):
        from envs import PITrimController

        ctrl = PITrimController()
        ctrl.reset(env, info)
        return ctrl

    def __call__(self, obs, info, ctrl):
        return ctrl(info)


class _PPOPolicy:
    def __init__(self, model) -> None:
        self.model = model

    def __call__(self, obs, info, state):
        action, _ = self.model.predict(obs, deterministic=True)
        return action


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    import rotor_gym  # noqa: F401  (registers RotorFLT-v0)
    from envs import as_sb3_vec_env

    venv = as_sb3_vec_env(args.num_envs, max_episode_steps=args.episode_steps,
                          **env_kwargs(args))
    venv.seed(args.seed)
    venv = VecNormalize(VecMonitor(venv), norm_obs=False, norm_reward=True)
    n_steps = max(8, min(1024, args.timesteps) // args.num_envs)
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=min(256, n_steps * args.num_envs),
                n_epochs=5, gamma=0.95, learning_rate=3e-4, seed=args.seed, device="cpu",
                verbose=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    train_s = time.perf_counter() - t0
    print(f"PPO: {model.num_timesteps} steps in {train_s:.1f} s "
          f"({model.num_timesteps / train_s:.0f} env steps/s including updates)")
    ppo = evaluate(_PPOPolicy(model), args)
    pi = evaluate(_PIPolicy(), args)
    summary = {
        "rotor": args.rotor, "timesteps": int(model.num_timesteps), "num_envs": args.num_envs,
        "train_seconds": train_s, "episode_steps": args.episode_steps,
        "advance_ratio": list(args.advance_ratio), "thrust_level": list(args.thrust_level),
        "ppo": ppo, "pi": pi,
        "ppo_mean_tail_residual": float(np.mean([e["tail_mean_residual"] for e in ppo])),
        "pi_mean_tail_residual": float(np.mean([e["tail_mean_residual"] for e in pi]))}
    print(f"mean trim residual over the last quarter of {args.eval_episodes} evaluation "
          f"episodes: PPO {summary['ppo_mean_tail_residual']:.3f}, "
          f"PI baseline {summary['pi_mean_tail_residual']:.3f} (1 = one scale unit)")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "ppo_trim.json").write_text(json.dumps(summary, indent=1))
    if not args.no_save:
        model.save(args.out / "ppo_trim_model")
    print(f"wrote {args.out / 'ppo_trim.json'}")
    return summary


if __name__ == "__main__":
    main()
