"""The trim task of RotorFLT-v0: its targets, their normalization and the trim errors of a
set of hub loads (shared by the env, its rendering and its Floquet check).

The errors are :func:`rotor_gym.analysis.shooting.trim_errors`, the one function the
propulsive trim drives to zero, so the env and ``rotor_gym.trim`` cannot disagree on them."""

from __future__ import annotations

from rotor_gym.analysis.shooting import TRIM_ERRORS, trim_errors

__all__ = ["TRIM_TARGETS", "ERROR_SCALES", "ERROR_CLIP", "trim_errors"]

#: Trim targets (errors in coefficient / sigma units) and their normalization scales: an error
#: of one scale is roughly the effect of 1 deg of control on the baseline rotor.
TRIM_TARGETS = TRIM_ERRORS
ERROR_SCALES: dict[str, float] = {"thrust": 0.01, "roll_moment": 0.002, "pitch_moment": 0.002,
                                  "force_balance": 0.002}
#: Normalized errors are clipped to +-ERROR_CLIP before squaring (bounded reward).
ERROR_CLIP = 10.0
