"""``rotor-gym`` commands about the rotor itself: info (state layout, counts, natural
frequencies, every configuration key), simulate (time history to CSV or NPZ plus a hub-load
summary) and demo."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from rotor_gym.cli.registry import bounded, command
from rotor_gym.config import Config, ConfigError

__all__: list[str] = []


# ----------------------------------------------------------------------------- info
def _kernel_summary(cfg: Config) -> str:
    """How the physics runs: numba-compiled with its thread count, or plain Python."""
    import os

    from rotor_gym.parallel import threads

    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return "plain Python (NUMBA_DISABLE_JIT is set: for debugging, very slow)"
    import numba

    from rotor_gym.model.compile_ahead import why_never
    from rotor_gym.numba_setup import cache_location

    never = why_never()
    ahead = ("a first trim compiles its complex-step driver in a helper process meanwhile"
             if never is None else f"no compile-ahead helper ({never})")
    return (f"numba {numba.__version__}, {threads()} threads for batches, "
            f"{cache_location().describe()}, {ahead}")


def _info_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--keys", action="store_true",
                   help="list every configuration key with its value in this case, accepted "
                        "range and unit, and exit")


def _print_keys(cfg: Config) -> dict:
    from rotor_gym.config import KEYS

    rows = {}
    for key, spec in KEYS.items():
        sec, name = key.split(".")
        rows[key] = {"value": getattr(getattr(cfg, sec), name), "range": spec.range_text(),
                     "unit": spec.unit, "doc": spec.doc}
    return rows


@command("info", "state layout, counts and rotating natural frequencies; --keys lists every "
         "configuration key", _info_args)
def cmd_info(args: argparse.Namespace, cfg: Config) -> dict:
    from rotor_gym.analysis.frequencies import natural_frequencies
    from rotor_gym.model.system import build_rotor

    if args.keys:
        rows = _print_keys(cfg)
        if not args.json:
            print(f"{'key':32s} {'value':>12s}  {'accepted':24s} {'unit':6s} meaning")
            for key, r in rows.items():
                val = "none" if r["value"] is None else str(r["value"]).lower() \
                    if isinstance(r["value"], bool) else str(r["value"])
                print(f"{key:32s} {val:>12s}  {r['range']:24s} {r['unit']:6s} {r['doc']}")
            print("set any of them with --set key=value or a TOML case file (--case), one "
                  "[section] table each")
        return rows

    sysm = build_rotor(cfg)
    nf = natural_frequencies(sysm)
    out = {
        "blades": sysm.n_blades,
        "modes_per_blade": sysm.n_modes,
        "blade_coordinates": list(sysm.blade.labels),
        "wake_model": cfg.wake.model,
        "wake_states": sysm.wake.n_states,
        "states": sysm.n_states,
        "state_labels": list(sysm.state_labels),
        "natural_frequencies_per_rev": nf.as_dict(),
        "blade": _blade_summary(cfg, sysm),
        "quadrature_error": sysm.quadrature_error,
        "uniform_inflow_held": float(sysm.uniform_inflow),
        "kernel": _kernel_summary(cfg),
        "steps_per_rev": sysm.steps_per_rev,
    }
    if sysm.blade.model != "table":
        out["stiffness"] = out["blade"]["stiffness"]
    if nf.frequency_hz is not None:
        out["natural_frequencies_hz"] = dict(zip(nf.labels, nf.frequency_hz.tolist()))
    if not args.json:
        print(f"rotor: Q = {sysm.n_blades} blades, {cfg.blade.model} blade "
              f"{cfg.blade.flap_modes}-{cfg.blade.lag_modes}-{cfg.blade.torsion_modes} "
              f"(flap-lag-torsion modes), wake {cfg.wake.model} ({sysm.wake.n_states} states)")
        print(f"state vector: {sysm.n_states} = {sysm.n_blades} blades x 2 x {sysm.n_modes} "
              f"+ {sysm.wake.n_states} wake")
        print("  blade 1 block:", ", ".join(sysm.state_labels[:2 * sysm.n_modes]))
        if sysm.wake.n_states:
            lab = sysm.wake.labels
            print("  wake block:", ", ".join(lab[:8]) + (" ..." if len(lab) > 8 else ""))
        spr, q = cfg.numerics.steps_per_rev, sysm.n_blades
        why = []
        if spr % q:
            why.append(f"rounded up to a multiple of Q = {q}: a blade passage is whole steps")
        if sysm.min_steps_per_rev > -(-spr // q) * q:
            from rotor_gym.model.system import (
                STRUCTURAL_STEP_LIMIT,
                structural_step_floor,
                wake_step_floor,
            )

            wake, structure = wake_step_floor(sysm), structural_step_floor(sysm)
            if wake >= structure:
                why.append(f"raised to resolve the wake's load feedback (at least {wake} "
                           f"steps at M = {cfg.wake.harmonics})")
            else:
                top = max(nf.frequency)
                why.append(f"raised to resolve the forced response of the stiffest kept mode "
                           f"({top:.1f} per rev: at least {structure} steps for omega h <= "
                           f"{STRUCTURAL_STEP_LIMIT})")
        rounded = f" (numerics.steps_per_rev = {spr} {'; '.join(why)})" if why else ""
        print(f"integration: {cfg.numerics.integrator}, {sysm.steps_per_rev} steps/rev"
              f"{rounded}, {out['kernel']}")
        _print_blade(out["blade"])
        if sysm.blade.model == "table":
            worst = sysm.quadrature_error
            print(f"  quadrature: the {cfg.numerics.gauss_points} Gauss points alone give the "
                  f"zero-pitch frequencies to {100 * worst:.2g} % (the model uses the exact "
                  "ones; the points carry the pitch-dependent, nonlinear and aerodynamic "
                  "terms)" + (": raise numerics.gauss_points" if worst > 0.01 else ""))
        print("rotating natural frequencies (per rev, aerodynamics off, zero pitch):")
        hz = out.get("natural_frequencies_hz", {})
        for k, v in nf.as_dict().items():
            print(f"  {k:10s} {v:9.4f}" + (f"   {hz[k]:9.3f} Hz" if k in hz else ""))
    return out


def _blade_summary(cfg: Config, sysm) -> dict:
    """What the blade is: the uniform and rigid blades' calibrated stiffnesses, a table
    blade's table (nondimensional, and the SI scale it came from), its mass and flap inertia
    against the reference m0 the Lock number refers to, and the pitch bearing."""
    from rotor_gym.config import si_scale

    b = sysm.blade
    out: dict[str, Any] = {"model": b.model, "pitch_bearing": cfg.blade.pitch_bearing}
    if b.model != "table":
        out["stiffness"] = {"flap": b.k_flap, "lag": b.k_lag, "torsion": b.k_torsion}
        out["coupling"] = cfg.blade.coupling
        return out
    table = b.table
    assert table is not None and cfg.blade.properties is not None
    mass = float(table.integral("mass", 0))
    inertia = float(table.integral("mass", 2))
    gamma = cfg.rotor.lock_number
    out.update({
        "source": cfg.blade.properties.source, "units": cfg.blade.units,
        "rows": table.n_rows, "steps": table.steps().tolist(),
        "mass": mass, "flap_inertia": inertia,
        "lock_number": gamma,
        # the Lock number on the blade's own flap inertia, rho a c0 R^4 / int m r^2 dr
        "lock_number_own_inertia": gamma * (1.0 / 3.0) / inertia,
        "solidity": cfg.rotor.solidity,
        # absent optional columns at their defaults: no added twist, the reference chord
        "nondimensional_table": [{"twist": 0.0, "chord": 1.0, **row} for row in table.rows()],
    })
    if cfg.blade.units == "si":
        sc = si_scale(cfg.blade, cfg.rotor, cfg.flight)
        out["si_scale"] = {"radius_m": sc.radius, "omega_rad_s": sc.omega,
                           "reference_mass_kg_m": sc.mass, "reference_chord_m": sc.chord,
                           "stiffness_unit_N_m2": sc.stiffness,
                           "air_density_kg_m3": cfg.flight.air_density}
    return out


def _print_blade(blade: dict) -> None:
    if blade["model"] != "table":
        k = blade["stiffness"]
        unit = ("spring constants, m Omega^2 R^3" if blade["model"] == "rigid"
                else "EI and GJ by m Omega^2 R^4")
        print(f"blade stiffness ({unit}): flap {k['flap']:.6g}, lag {k['lag']:.6g}, "
              f"torsion {k['torsion']:.6g}")
        return
    print(f"blade table: {blade['source']} ({blade['units']}, {blade['rows']} rows"
          + (f", steps at r = {', '.join(f'{s:g}' for s in blade['steps'])}"
             if blade["steps"] else "") + f"), pitch bearing at r = {blade['pitch_bearing']:g}")
    if "si_scale" in blade:
        sc = blade["si_scale"]
        print(f"  SI scale: R = {sc['radius_m']:g} m, Omega = {sc['omega_rad_s']:.4g} rad/s, "
              f"m0 = {sc['reference_mass_kg_m']:.4g} kg/m, c0 = {sc['reference_chord_m']:.4g} "
              f"m, rho = {sc['air_density_kg_m3']:g} kg/m^3: EI, GJ by m0 Omega^2 R^4 = "
              f"{sc['stiffness_unit_N_m2']:.4g} N m^2")
    print(f"  Lock number {blade['lock_number']:.4g} (on m0 R^3 / 3), "
          f"{blade['lock_number_own_inertia']:.4g} on the blade's own flap inertia "
          f"int m r^2 dr = {blade['flap_inertia']:.4g} m0 R^3; solidity "
          f"{blade['solidity']:.4g}; blade mass {blade['mass']:.4g} m0 R")
    print("  nondimensional table (r/R, m/m0, EI_flap, EI_lag, GJ by m0 Omega^2 R^4, k_m/R"
          ", twist deg, c/c0):")
    for row in blade["nondimensional_table"]:
        print("   " + "  ".join(f"{row[c]:10.5g}" for c in (
            "r", "mass", "flap_stiffness", "lag_stiffness", "torsion_stiffness",
            "mass_radius", "twist", "chord")))


# ----------------------------------------------------------------------------- simulate
def _simulate_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--revolutions", type=bounded(0.0, 1e5), default=5.0,
                   help="length of the run (revolutions, > 0)")
    p.add_argument("--output", type=Path, help="write the time history (.csv or .npz)")


def _summary_loads(hist) -> dict:
    return {k: float(v[0]) for k, v in hist.mean_loads(1.0).items()}


@command("simulate", "time history with the flight.* controls held", _simulate_args)
def cmd_simulate(args: argparse.Namespace, cfg: Config) -> dict:
    from rotor_gym.numerics.integrators import simulate

    hist = simulate(cfg, revolutions=args.revolutions)
    out: dict[str, Any] = {"revolutions": args.revolutions, "steps": hist.psi.size - 1,
                           "controls_rad": hist.controls[0].tolist(),
                           "mean_loads_last_rev": _summary_loads(hist)}
    if args.output is not None:
        _write_history(hist, args.output)
        out["output"] = str(args.output)
    out["inflow"] = inflow = _inflow_note(hist.system)
    if not args.json:
        print(f"simulated {args.revolutions} rev, mu = {cfg.flight.advance_ratio}, "
              f"controls (deg) = {np.degrees(hist.controls[0]).round(3).tolist()} "
              "(the flight.* controls held; `rotor-gym trim` finds the trimmed ones)")
        print(f"inflow: {inflow}")
        _print_loads(out["mean_loads_last_rev"], cfg)
        if args.output is not None:
            print(f"time history written to {args.output}")
    return out


def _inflow_note(sysm) -> str:
    """What inflow a simulation used, in a sentence."""
    cfg = sysm.config
    if cfg.wake.model == "uniform":
        return (f"uniform, lambda_i = {float(sysm.uniform_inflow):.5f} held throughout: the "
                f"momentum value of the target C_T/sigma = {cfg.flight.thrust_level} "
                "(flight.thrust_level), not of the thrust these controls give")
    return (f"{cfg.wake.model} wake, {sysm.wake.n_states} states starting at rest (zero "
            "induced inflow) and evolving with the blade loads")


def _print_loads(loads: dict, cfg: Config) -> None:
    sig = cfg.rotor.solidity
    print("hub loads averaged over the last revolution (shaft axes):")
    print(f"  CT = {loads['CT']:.6f} (CT/sigma = {loads['CT'] / sig:.5f}), "
          f"CH = {loads['CH']:.3e}, CY = {loads['CY']:.3e}")
    print(f"  CQ = {loads['CQ']:.4e}, CMx = {loads['CMx']:.3e}, CMy = {loads['CMy']:.3e}")


def _write_history(hist, path: Path) -> None:
    hl = hist.hub_loads()
    cols = {"psi": hist.psi}
    for i, lab in enumerate(hist.labels):
        cols[lab] = hist.x[:, 0, i]
    for name in ("CT", "CH", "CY", "CQ", "CMx", "CMy"):
        cols[name] = getattr(hl, name)[:, 0]
    path = Path(path)
    if path.suffix == ".npz":
        np.savez(path, **cols)
    elif path.suffix == ".csv":
        header = ",".join(cols)
        np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",", header=header,
                   comments="")
    else:
        raise ConfigError(f"--output {path}: the suffix must be .csv or .npz")


# ----------------------------------------------------------------------------- demo
@command("demo", "the main job on the built-in baseline (what `make demo` runs)")
def cmd_demo(args: argparse.Namespace, cfg: Config) -> dict:
    from rotor_gym.cli.demo import run_demo

    return run_demo(cfg, quiet=args.json)


# ----------------------------------------------------------------------------- campbell
def _campbell_args(p: argparse.ArgumentParser) -> None:
    grid = p.add_mutually_exclusive_group()
    grid.add_argument("--speed", default="0:1.2:0.05", metavar="LO:HI:STEP",
                      help="rotor speeds as ratios Omega / Omega_0 of the case's speed")
    grid.add_argument("--rpm", metavar="LO:HI:STEP",
                      help="rotor speeds in rpm (needs rotor.speed_rpm, the nominal speed)")
    p.add_argument("--output", type=Path, default=Path("campbell.png"),
                   help="the fan plot (PNG)")
    p.add_argument("--harmonics", type=int, choices=range(1, 21), default=8,
                   metavar="N", help="draw the 1P..NP lines (1 to 20)")


@command("campbell", "fan plot: rotating frequencies of every kept blade mode against rotor "
         "speed, with the 1P..nP lines (PNG and --json)", _campbell_args)
def cmd_campbell(args: argparse.Namespace, cfg: Config) -> dict:
    from rotor_gym.analysis.fan_plot import campbell, parse_speed_range, plot_campbell

    if args.rpm is not None:
        if cfg.rotor.speed_rpm is None:
            raise ConfigError("--rpm needs rotor.speed_rpm (the nominal speed the blade's "
                              "nondimensional stiffness refers to); or use --speed")
        speeds = parse_speed_range(args.rpm, "--rpm") / cfg.rotor.speed_rpm
    else:
        speeds = parse_speed_range(args.speed, "--speed")
    if args.output.suffix.lower() != ".png":
        raise ConfigError(f"--output {args.output}: the fan plot is a .png file")
    diagram = campbell(cfg, speeds)
    path = plot_campbell(diagram, args.output, harmonics=args.harmonics)
    out = diagram.as_dict()
    out["output"] = str(path)
    if not args.json:
        unit = "Hz" if diagram.nominal_rpm else "per nominal rev"
        print(f"fan plot of {len(diagram.labels)} kept modes at {speeds.size} speeds "
              f"({speeds[0]:g} to {speeds[-1]:g} x nominal), frequencies in {unit}: {path}")
        print("at the nominal speed (per rev): " + ", ".join(
            f"{k} {v:.4f}" for k, v in diagram.at_nominal().items()))
    return out
