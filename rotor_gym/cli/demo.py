"""The demo that ``make demo`` runs on the built-in baseline."""

from __future__ import annotations

from typing import Any

import numpy as np

from rotor_gym.config import Config

__all__ = ["run_demo"]


def run_demo(cfg: Config, quiet: bool = False) -> dict[str, Any]:
    """1. the baseline rotor: state layout and rotating natural frequencies; 2. five
    revolutions in hover and at mu = 0.3 with closed-form controls, hub loads; 3. propulsive
    trim at mu = 0.4, C_T/sigma = 0.1 with the Peters-He wake, the table of all multiblade
    modes and the moving-block cross-check of the lag regressive mode; 4. a short RotorFLT-v0
    episode under the PI trim controller with the Floquet check at its end (needs gymnasium)."""
    from rotor_gym.analysis.excitation import excite
    from rotor_gym.analysis.frequencies import natural_frequencies
    from rotor_gym.analysis.shooting import system_to_trim, trim
    from rotor_gym.analysis.stability import floquet
    from rotor_gym.cli.report import print_modes, print_trim
    from rotor_gym.numerics.integrators import simulate

    say = (lambda *a: None) if quiet else print
    out: dict[str, Any] = {}
    # built as a trim's: the trim's complex-step driver compiles meanwhile in a helper
    # process, where it is not compiled yet (rotor_gym.model.compile_ahead)
    sysm = system_to_trim(cfg)
    say(f"== rotor_gym demo: Q = {sysm.n_blades}, {cfg.blade.model} "
        f"{cfg.blade.flap_modes}-{cfg.blade.lag_modes}-{cfg.blade.torsion_modes} blade "
        f"(flap-lag-torsion modes), wake {cfg.wake.model}, {sysm.n_states} states")
    say("   blade 1 states: " + ", ".join(sysm.state_labels[:2 * sysm.n_modes]))
    nf = natural_frequencies(sysm)
    say("   rotating natural frequencies (per rev): "
        + ", ".join(f"{k} {v:.3f}" for k, v in nf.as_dict().items()))
    out["natural_frequencies"] = nf.as_dict()
    sig, a = cfg.rotor.solidity, cfg.rotor.lift_slope
    ct = sig * cfg.flight.thrust_level
    theta0 = 3 * (2 * ct / (sig * a) + np.sqrt(ct / 2) / 2)   # hover blade-element momentum
    say(f"== 5 revolutions with theta_0 = {np.degrees(theta0):.2f} deg held")
    for mu in (0.0, 0.3):
        hist = simulate(cfg.replace({"flight.advance_ratio": mu}),
                        controls=[theta0, 0.0, 0.0, 0.0], revolutions=5)
        loads = {k: float(v[0]) for k, v in hist.mean_loads().items()}
        say(f"   mu = {mu}: last-revolution hub loads "
            + ", ".join(f"{k} {v:+.3e}" for k, v in loads.items()))
        out[f"loads_mu_{mu}"] = loads
    case = cfg.replace({"flight.advance_ratio": 0.4, "wake.model": "peters-he"})
    say(f"== propulsive trim, mu = 0.4, C_T/sigma = {cfg.flight.thrust_level}, Peters-He "
        f"M = {case.wake.harmonics}, S = {case.wake.shape_functions}")
    tr = trim(case)
    fl = floquet(tr)
    if not quiet:
        print_trim(tr)
        print_modes(fl)
    out["trim"] = tr.summary()
    out["modes"] = fl.table()
    ex = excite(tr, "lag1-regressive", floquet_result=fl)
    s = ex.summary()
    say(f"== moving block, lag1-regressive: Floquet decay rate {s['decay_rate_floquet']:.6f}"
        f" /rev, moving block {s['decay_rate_moving_block']:.6f} /rev, difference "
        f"{100 * s['relative_difference']:.3f} %")
    out["moving_block"] = s
    structural = [m for m in fl.modes if m.kind != "wake"]
    worst = max(structural, key=lambda m: m.real_part)
    verdict = [
        f"trimmed: propulsive trim at mu = 0.4, C_T/sigma = {cfg.flight.thrust_level} "
        f"converged in {tr.iterations} Newton iterations (|R| = {tr.residual_norm:.1e})",
        f"stable at mu = 0.4 (the trim's mode table above): "
        f"{all(m.real_part < 0 for m in fl.modes)} (all {len(fl.modes)} Floquet modes of "
        f"the {tr.system.n_states} states, a conjugate pair counted once; {len(structural)} "
        f"structural); least damped structural mode {worst.name}, real part "
        f"{worst.real_part:+.4f} /rev, damping ratio {worst.damping_ratio:.4f}",
        f"moving block agrees with Floquet on lag1-regressive to "
        f"{100 * s['relative_difference']:.2f} %"]
    try:
        import gymnasium  # noqa: F401

        from envs import run_demo_episode
    except ImportError:
        say("(gymnasium or envs not available: environment demo skipped)")
    else:
        out["env"] = env = run_demo_episode(quiet=quiet)
        chk = env["floquet_check"]
        least = next(m for m in chk["modes"] if m["mode"] == chk["least_damped"])
        verdict.append(
            f"environment (the Floquet check just above): the PI controller flew "
            f"{len(env['steps'])} revolutions at mu = {chk['advance_ratio']}; its controls "
            f"are trimmed: {chk['trimmed']} (residual {chk['trim_residual']:.3f} <= 0.1), the "
            f"state is at equilibrium: {chk['at_equilibrium']} (within "
            f"{chk['state_distance']:.3f} <= 0.05 of the periodic orbit), stable: "
            f"{chk['stable']} (least damped {least['mode']}, real part "
            f"{least['real_part']:+.4f} /rev)")
    say("== verdict")
    for line in verdict:
        say("   " + line)
    out["verdict"] = verdict
    return out
