"""Mode tracking along a sweep: modes keep their identity from point to point.

Floquet labels a mode at each point on its own, from its dominant multiblade content
(:mod:`rotor_gym.analysis.stability`). Where two modes' frequencies cross, or their content
mixes, the label of a curve can jump from one physical mode to another. Along an axis the
structural modes of neighbouring points are matched one to one instead (scipy's
linear_sum_assignment) by the modal assurance criterion of their multiblade content at
psi = 0, MAC(a, b) = |a^H b|^2 / (|a|^2 |b|^2), which does not care about the eigenvector's
complex scale; the exponents break near-ties (cost 1 - MAC + 0.05 |eta_a - eta_b| / (1 + |eta_a|)).
A mode's ``track`` is the label its curve had at the first point of the axis; ``track_agrees``
says whether it equals the point's own label. Wake modes are not tracked (their track is their
label).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["mac_matrix", "match_modes", "assign_tracks"]

_EXPONENT_WEIGHT = 0.05


def _complex(sig) -> np.ndarray:
    s = np.asarray(sig, dtype=float)
    half = s.size // 2
    return s[:half] + 1j * s[half:]


def mac_matrix(a: list, b: list) -> np.ndarray:
    """MAC between the signatures ``a`` (n_a vectors) and ``b`` (n_b vectors): (n_a, n_b) in
    [0, 1]."""
    A = np.array([_complex(s) for s in a])
    B = np.array([_complex(s) for s in b])
    num = np.abs(A.conj() @ B.T) ** 2
    den = np.outer((np.abs(A) ** 2).sum(1), (np.abs(B) ** 2).sum(1))
    return num / np.maximum(den, 1e-300)


def match_modes(prev_sig: list, prev_eta: np.ndarray, cur_sig: list,
                cur_eta: np.ndarray) -> np.ndarray:
    """For each current mode, the index of the previous mode it continues (one to one)."""
    mac = mac_matrix(prev_sig, cur_sig)
    dist = np.abs(prev_eta[:, None] - cur_eta[None, :]) / (1.0 + np.abs(prev_eta[:, None]))
    rows, cols = linear_sum_assignment(1.0 - mac + _EXPONENT_WEIGHT * dist)
    out = np.empty(len(cur_sig), dtype=int)
    out[cols] = rows
    return out


def _structural(rec: dict) -> list[dict]:
    return [m for m in rec["modes"] if m["dof"] != "wake"]


def _eta(modes: list[dict]) -> np.ndarray:
    return np.array([m["real_part"] + 1j * m["frequency"] for m in modes])


def assign_tracks(prev: dict | None, cur: dict) -> None:
    """Set ``track`` and ``track_agrees`` on every mode of ``cur`` (an ok record), following
    ``prev`` (the last ok record along the axis, already tracked) or, without one, its own
    labels. Modes are matched only if both points have the same structural modes."""
    cur_s = _structural(cur)
    for m in cur["modes"]:
        m["track"], m["track_agrees"] = m["name"], True
    if prev is None:
        return
    prev_s = _structural(prev)
    if len(prev_s) != len(cur_s) or not cur_s:
        return
    sig_p = [prev["signatures"][m["name"]] for m in prev_s]
    sig_c = [cur["signatures"][m["name"]] for m in cur_s]
    if {len(s) for s in sig_p} != {len(s) for s in sig_c}:
        return
    match = match_modes(sig_p, _eta(prev_s), sig_c, _eta(cur_s))
    for m, j in zip(cur_s, match):
        m["track"] = prev_s[j]["track"]
        m["track_agrees"] = m["track"] == m["name"]
