"""Mode tracking along a sweep: modes keep their identity from point to point.

Floquet labels a mode at each point on its own, from its dominant multiblade content
(:mod:`rotor_gym.analysis.stability`). Where two modes' frequencies cross, or their content
mixes, the label of a curve can jump from one physical mode to another. Along an axis the
structural modes of neighbouring points are matched one to one instead (scipy's
linear_sum_assignment) by the modal assurance criterion of their multiblade content at
psi = 0, MAC(a, b) = |a^H b|^2 / (|a|^2 |b|^2), which does not care about the eigenvector's
complex scale; the exponents break near-ties (cost 1 - MAC + 0.05 |eta_a - eta_b| / (1 + |eta_a|)).
A mode's ``track`` is the label its curve had at the first point of the axis; ``track_agrees``
says whether it equals the point's own label. The candidates at a point are all its modes
with a blade part, wake-labelled ones included, so a structural mode that the labeller took for
wake is found again; a mode that continues no structural curve has the track "wake".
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
    """For each current mode, the index of the previous mode it continues (one to one; -1
    for current modes left over when there are more of them)."""
    mac = mac_matrix(prev_sig, cur_sig)
    dist = np.abs(prev_eta[:, None] - cur_eta[None, :]) / (1.0 + np.abs(prev_eta[:, None]))
    rows, cols = linear_sum_assignment(1.0 - mac + _EXPONENT_WEIGHT * dist)
    out = np.full(len(cur_sig), -1, dtype=int)
    out[cols] = rows
    return out


def _eta(modes: list[dict]) -> np.ndarray:
    return np.array([m["real_part"] + 1j * m["frequency"] for m in modes])


def assign_tracks(prev: dict | None, cur: dict) -> None:
    """Set ``track`` and ``track_agrees`` on every mode of ``cur`` (an ok record), following
    ``prev`` (the last ok record along the axis, already tracked) or, without one, its own
    labels. The tracked structural modes of ``prev`` are matched one to one among all modes
    of ``cur`` that have a signature, wake-labelled ones included: a structural mode that the
    labeller took for wake is found again (``track_agrees`` False on it, and on the mode that
    took its label)."""
    modes = cur["modes"]
    for m in modes:
        m["track"], m["track_agrees"] = m["name"], True
    if prev is None:
        return
    prev_idx = [i for i, m in enumerate(prev["modes"])
                if m["track"] != "wake" and str(i) in prev["signatures"]]
    cur_idx = [i for i in range(len(modes)) if str(i) in cur["signatures"]]
    if not prev_idx or len(cur_idx) < len(prev_idx):
        return
    sig_p = [prev["signatures"][str(i)] for i in prev_idx]
    sig_c = [cur["signatures"][str(i)] for i in cur_idx]
    if {len(s) for s in sig_p} != {len(s) for s in sig_c}:
        return                               # another blade layout: labels only
    match = match_modes(sig_p, _eta([prev["modes"][i] for i in prev_idx]), sig_c,
                        _eta([modes[i] for i in cur_idx]))
    for m in modes:
        if m["dof"] != "wake":
            m["track"] = None                # taken below, or lost to another mode
    for j, i in enumerate(cur_idx):
        if match[j] >= 0:
            modes[i]["track"] = prev["modes"][prev_idx[match[j]]]["track"]
    for m in modes:
        if m["track"] is None:
            m["track"] = "wake"
        m["track_agrees"] = m["track"] == m["name"]
