"""The demo that ``make demo`` runs on the built-in baseline."""

from __future__ import annotations

from typing import Any

import numpy as np

from .config import Config

__all__ = ["run_demo"]


def run_demo(cfg: Config, quiet: bool = False) -> dict[str, Any]:
    """Baseline rotor: layout and natural frequencies, then 5 revolutions in hover and in
    forward flight (mu = 0.3) with momentum-theory controls, printing hub loads."""
    from .frequencies import natural_frequencies
    from .integrate import simulate
    from .rotor import build_rotor

    say = (lambda *a: None) if quiet else print
    out: dict[str, Any] = {}
    sysm = build_rotor(cfg)
    say(f"rotor_gym demo: Q = {sysm.n_blades}, {cfg.blade.model} "
        f"{cfg.blade.flap_modes}-{cfg.blade.lag_modes}-{cfg.blade.torsion_modes} blade, "
        f"wake {cfg.wake.model}, {sysm.n_states} states")
    nf = natural_frequencies(sysm)
    say("rotating natural frequencies (per rev): "
        + ", ".join(f"{k} {v:.3f}" for k, v in nf.as_dict().items()))
    out["natural_frequencies"] = nf.as_dict()
    sig, a = cfg.rotor.solidity, cfg.rotor.lift_slope
    ct = sig * cfg.flight.thrust_level
    lam = np.sqrt(ct / 2)
    theta0 = 3 * (2 * ct / (sig * a) + lam / 2)      # hover blade-element momentum
    for mu in (0.0, 0.3):
        case = cfg.replace({"flight.advance_ratio": mu})
        hist = simulate(case, controls=[theta0, 0.0, 0.0, 0.0], revolutions=5)
        loads = {k: float(v[0]) for k, v in hist.mean_loads().items()}
        say(f"mu = {mu}: theta0 = {np.degrees(theta0):.2f} deg, 5 rev, last-rev hub loads: "
            + ", ".join(f"{k} {v:+.3e}" for k, v in loads.items()))
        out[f"loads_mu_{mu}"] = loads
    return out
