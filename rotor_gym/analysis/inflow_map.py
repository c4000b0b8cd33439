"""The time-averaged induced inflow over the rotor disk of a trimmed rotor, and its linear
(Glauert) gradients.

Conventions: azimuth psi (rad) of a point on the disk measured from downstream (psi = 0 aft,
pi / 2 on the advancing side), r its radius as a fraction of R, induced inflow lambda_i
positive DOWN through the disk, by Omega R (rotor_gym.model.wake.inflow).

The map is evaluated in the plane of the disk. Every inflow model is linear in its states, so
the time average of the inflow at a fixed point is the inflow of the time-averaged wake
states: the blade-passage harmonics (r = Q, 2Q, ... of Peters-He with M >= Q) that turn with
the blades average out there, as a laser velocimeter's time average does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotor_gym.analysis.shooting import TrimResult

__all__ = ["mean_induced_inflow", "InflowGradients", "fit_inflow_gradients"]


def mean_induced_inflow(result: TrimResult, psi: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Time-averaged induced inflow of a trimmed rotor's periodic response at disk points.

    Parameters
    ----------
    result : a trimmed rotor (``rotor_gym.trim``); its ``history`` is one revolution.
    psi : (N,) azimuths of the points, rad, 0 downstream.
    r : (N,) radii of the points, fractions of R, in [0, 1].

    Returns
    -------
    (N,) lambda_i, positive down, by Omega R: the uniform model's held value everywhere,
    Pitt-Peters' nu_0 + nu_c r cos psi + nu_s r sin psi, Peters-He's
    sum_r sum_j phi_j^r(r) (alpha_j^r cos r psi + beta_j^r sin r psi), each with the
    states averaged over the revolution.
    """
    psi = np.asarray(psi, dtype=float).reshape(-1)
    r = np.asarray(r, dtype=float).reshape(-1)
    if psi.shape != r.shape:
        raise ValueError(f"psi and r must have the same length, got {psi.size} and {r.size}")
    if r.size and (r.min() < 0.0 or r.max() > 1.0):
        raise ValueError(f"r must lie on the disk, [0, 1], got [{r.min()}, {r.max()}]")
    sysm, hist = result.system, result.history
    # one revolution sampled uniformly with both ends: drop the repeated end point
    states = hist.x[:-1, 0, sysm.n_blade_states:]
    z = states.mean(axis=0)[None, :]                       # (1, n_wake)
    held = np.atleast_1d(float(result.uniform_inflow))
    lam = sysm.wake.induced(z, psi[None, :], r, held)      # (1, N, N) or (1, 1, 1)
    lam = np.broadcast_to(lam, (1, psi.size, r.size))
    return np.array(np.diagonal(lam[0]))


@dataclass(frozen=True)
class InflowGradients:
    """Least-squares fit lambda = lambda_0 (1 + k_x r cos psi + k_y r sin psi).

    ``lambda_0`` the plane's value at the centre (by Omega R, the sign of the data), ``kx``
    the longitudinal gradient (positive: more downwash aft), ``ky`` the lateral gradient
    (positive: more downwash on the advancing side), ``rms_fit`` the RMS of what the plane
    leaves."""

    lambda_0: float
    kx: float
    ky: float
    rms_fit: float


def fit_inflow_gradients(psi: np.ndarray, r: np.ndarray, lam: np.ndarray) -> InflowGradients:
    """Fit the linear inflow lambda_0 (1 + k_x r cos psi + k_y r sin psi) to points.

    Parameters
    ----------
    psi, r, lam : (N,) azimuth (rad, 0 downstream), radius (fraction of R) and inflow of
        each point, N >= 3 with the three columns independent.
    """
    psi, r, lam = (np.asarray(a, dtype=float).reshape(-1) for a in (psi, r, lam))
    basis = np.stack([np.ones_like(r), r * np.cos(psi), r * np.sin(psi)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, lam, rcond=None)
    if np.linalg.matrix_rank(basis) < 3:
        raise ValueError("the points do not determine a plane (need 3 independent points)")
    rms = float(np.sqrt(np.mean((basis @ coef - lam) ** 2)))
    return InflowGradients(lambda_0=float(coef[0]), kx=float(coef[1] / coef[0]),
                           ky=float(coef[2] / coef[0]), rms_fit=rms)
