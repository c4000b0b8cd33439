"""Reinforcement-learning experiments on RotorFLT-v0 (stable-baselines3 and torch, the
``training`` extra).

* ``training/ppo_trim.py``: a small PPO trim-controller experiment on the batched env
  (``envs.as_sb3_vec_env``), evaluated against the classical PI trim baseline
  (``envs.PITrimController``); writes ``training/results/ppo_trim.json``. Run
  ``python training/ppo_trim.py --help``.

The physics (``rotor_gym``) and the environment (``envs``) do not depend on this package.
"""
