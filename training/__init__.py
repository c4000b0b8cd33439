"""Reinforcement-learning trim controllers on RotorFLT-v0 (stable-baselines3 and torch, the
``training`` extra; docs/training.md).

* ``training.train`` (``python -m training.train``): train ppo, sac or td3 into a run folder;
* ``training.evaluate`` (``python -m training.evaluate RUN_DIR``): a fixed grid of flight
  conditions against the PI controller and the Newton trim;
* ``training.runs``: the training envs, hyperparameter files and run folders;
* ``training/ppo_trim.py``: the earlier single-script PPO experiment on the batched env.

The physics (``rotor_gym``) and the environment (``envs``) do not depend on this package.
"""
