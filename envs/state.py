"""The state of N RotorFLT-v0 rotors as one immutable value, :class:`RotorFLTState`.

The functions of :mod:`envs.functional` take a state and return a new one; nothing changes
an array of a state in place (``replace`` and ``put`` copy what they change), so a state can
be kept, compared, pickled or stepped twice.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rotor_gym.model.system import RotorSystem

__all__ = ["RotorFLTState"]


@dataclasses.dataclass(frozen=True, eq=False)
class RotorFLTState:
    """N rotors of RotorFLT-v0 between two steps.

    Attributes
    ----------
    x : (N, n_states) the ``rotor_gym`` states (modal displacements by R or rad, velocities
        d/dpsi, wake states by Omega R), unscaled.
    u : (N, 4) controls theta_0, theta_1c, theta_1s, alpha_s in rad.
    phase : (N,) int, step index within the revolution (azimuth = 2 pi phase / k).
    ring : (N, k, 6) the step-mean hub loads of the last k steps (k steps per revolution),
        slot ``phase`` written by the step that starts there.
    ring_count : (N,) int, how many slots of ``ring`` hold a step (at most k).
    loads : (N, 6) revolution-mean hub loads CT, CH, CY, CQ, CMx, CMy (the mean of the ring;
        instantaneous at reset).
    steps : (N,) int, steps since reset.
    advance_ratio, thrust_level, uniform_inflow : (N,) each rotor's flight condition mu, its
        C_T/sigma target and held uniform induced inflow (by Omega R), drawn at reset.
    system : the rotor system at those flight conditions (advance ratio and held inflow
        arrays (N,), with the integrator's wake factors), built by :meth:`with_flight`.
    """

    x: np.ndarray
    u: np.ndarray
    phase: np.ndarray
    ring: np.ndarray
    ring_count: np.ndarray
    loads: np.ndarray
    steps: np.ndarray
    advance_ratio: np.ndarray
    thrust_level: np.ndarray
    uniform_inflow: np.ndarray
    system: RotorSystem

    @property
    def n_envs(self) -> int:
        return int(self.x.shape[0])

    def replace(self, **changes: np.ndarray) -> RotorFLTState:
        """A copy with the given fields replaced."""
        return dataclasses.replace(self, **changes)

    def take(self, idx: np.ndarray, base: RotorSystem) -> RotorFLTState:
        """The rotors ``idx`` (an index array, repeats allowed) as a state of their own, its
        system built from ``base`` (the configured rotor system)."""
        idx = np.asarray(idx, dtype=np.int64)
        rows = {f: getattr(self, f)[idx] for f in _ROW_FIELDS}
        return self.replace(**rows).with_flight(base)

    def put(self, idx: np.ndarray, sub: RotorFLTState, base: RotorSystem) -> RotorFLTState:
        """A copy with the rotors ``idx`` replaced by those of ``sub`` (len(idx) rotors); the
        system is rebuilt from ``base`` when a flight condition changed."""
        idx = np.asarray(idx, dtype=np.int64)
        rows = {}
        for f in _ROW_FIELDS:
            arr = getattr(self, f).copy()
            arr[idx] = getattr(sub, f)
            rows[f] = arr
        out = self.replace(**rows)
        same = all(np.array_equal(getattr(self, f), rows[f])
                   for f in ("advance_ratio", "uniform_inflow"))
        return out if same else out.with_flight(base)

    def with_flight(self, base: RotorSystem) -> RotorFLTState:
        """A copy whose ``system`` is ``base`` at this state's advance ratios and held inflows
        (``RotorSystem.with_flight``: one wake factor per distinct advance ratio, cached)."""
        return self.replace(system=base.with_flight(advance_ratio=self.advance_ratio,
                                                    uniform_inflow=self.uniform_inflow))


_ROW_FIELDS = ("x", "u", "phase", "ring", "ring_count", "loads", "steps", "advance_ratio",
               "thrust_level", "uniform_inflow")
