"""Headless matplotlib rendering of RotorFLT-v0 (``render_mode="rgb_array"``).

Left: the rotor disk seen from above (flight direction up, psi = 0 aft, rotation
counter-clockwise, advancing side on the right), coloured by the induced inflow lambda_i of the
wake states (plus the free-stream part mu tan alpha_s), with the blades drawn along their
deflected elastic line: lag deflection v exaggerated in the plane; at each tip the blade's
number, its tip flap w / R and its elastic tip twist phi (deg, nose up; torsion is what
diverges first under violent actions). The arrow is the flight direction: the free stream
comes from the top at mu. Right: spanwise flap w(x), lag v(x) and elastic twist phi(x) of every
blade, and the current trim errors.
All geometry comes from ``rotor_gym.model.system.evaluate`` and the wake model's ``induced``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from rotor_gym.model.system import evaluate

if TYPE_CHECKING:
    from .params import RotorFLTParams
    from .state import RotorFLTState

__all__ = ["render_rotor", "LAG_EXAGGERATION", "FRAME_SIZE"]

#: In-plane (lag) deflections are drawn this many times larger than they are.
LAG_EXAGGERATION = 5.0
#: Width, height of the frame in pixels.
FRAME_SIZE = (800, 400)


def render_rotor(params: RotorFLTParams, state: RotorFLTState, i: int) -> np.ndarray:
    """RGB frame (H, W, 3) uint8 of rotor ``i`` of a RotorFLT-v0 state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .functional import azimuth, trim_errors_of
    from .trim_task import ERROR_SCALES, TRIM_TARGETS

    one = state.take([i], params.system)
    sysm = one.system
    x, u = one.x, one.u
    psi = azimuth(params, one)
    finite = bool(np.all(np.isfinite(x)))
    xs = np.where(np.isfinite(x), x, 0.0)
    with np.errstate(all="ignore"):
        ev = evaluate(psi, xs, u, sysm)
    r_a = sysm.blade.quad_a.x
    # inflow map over the disk from the wake states
    n_az, n_r = 73, 24
    az = np.linspace(0.0, 2.0 * np.pi, n_az)
    rr = np.linspace(0.02, 1.0, n_r)
    z = xs[:, sysm.n_blade_states:]
    lam_i = np.broadcast_to(sysm.wake.induced(z, az[None, :], rr, sysm.uniform_inflow),
                            (1, n_az, n_r))[0]
    lam = lam_i + state.advance_ratio[i] * np.tan(u[0, 3])
    w, v, psi_b = ev["w_a"][0], ev["v_a"][0], ev["psi_b"][0]                   # (Q, G), (Q,)
    phi = np.degrees(ev["phi_a"][0])                                          # (Q, G) deg

    width, height = FRAME_SIZE
    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.08, 0.42, 0.82))
    aa, rg = np.meshgrid(az, rr, indexing="ij")
    mesh = ax.pcolormesh(rg * np.sin(aa), -rg * np.cos(aa), lam, shading="gouraud",
                         cmap="coolwarm")
    cax = fig.add_axes((0.42, 0.16, 0.012, 0.66))
    cbar = fig.colorbar(mesh, cax=cax)
    cbar.set_label("inflow lambda (+ down)", fontsize=8)
    cbar.ax.tick_params(labelsize=7)
    ax.add_patch(_circle())
    for k in range(sysm.n_blades):
        ang = psi_b[k] + LAG_EXAGGERATION * np.r_[0.0, v[k]] / np.maximum(np.r_[1.0, r_a], 1e-3)
        rad = np.r_[0.0, r_a]
        ax.plot(rad * np.sin(ang), -rad * np.cos(ang), "k-", lw=2.5)
        ax.text(1.2 * np.sin(ang[-1]), -1.2 * np.cos(ang[-1]),
                f"{k + 1}: w {w[k, -1]:+.3f}\nphi {phi[k, -1]:+.2f} deg",
                ha="center", va="center", fontsize=7)
    ax.annotate("", xy=(0, 1.28), xytext=(0, 1.0), arrowprops={"arrowstyle": "->"})
    ax.text(0.06, 1.17, f"flight, mu = {state.advance_ratio[i]:.2f}", fontsize=7)
    ax.set_xlim(-1.45, 1.45)
    ax.set_ylim(-1.45, 1.45)
    ax.set_aspect("equal")
    ax.axis("off")
    revs = state.steps[i] / params.steps_per_revolution
    ax.set_title(f"psi = {np.degrees(psi[0]):.0f} deg, revolution {revs:.2f}"
                 + ("" if finite else " (NON-FINITE STATE)"), fontsize=9)
    # spanwise deflections
    ax2 = fig.add_axes((0.6, 0.66, 0.38, 0.24))
    ax3 = fig.add_axes((0.6, 0.40, 0.38, 0.24), sharex=ax2)
    ax4 = fig.add_axes((0.6, 0.14, 0.38, 0.24), sharex=ax2)
    for k in range(sysm.n_blades):
        ax2.plot(r_a, w[k], label=f"blade {k + 1}")
        ax3.plot(r_a, v[k])
        ax4.plot(r_a, phi[k])
    ax2.set_ylabel("flap w / R", fontsize=8)
    ax3.set_ylabel("lag v / R", fontsize=8)
    ax4.set_ylabel("twist phi (deg)", fontsize=8)
    ax4.set_xlabel("x / R", fontsize=8)
    ax2.legend(fontsize=7, loc="upper left")
    for a in (ax2, ax3, ax4):
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
    errors = trim_errors_of(params, one)[0]
    text = "trim errors (C/sigma, normalized):  " + "   ".join(
        f"{t} {errors[j]:+.4f} ({errors[j] / ERROR_SCALES[t]:+.2f})"
        for j, t in enumerate(TRIM_TARGETS[:len(params.trim_targets)]))
    fig.text(0.02, 0.015, text, fontsize=7)
    ctrl = "controls (deg): " + ", ".join(
        f"{c} {np.degrees(u[0, j]):.2f}" for j, c in enumerate(
            ("theta0", "theta1c", "theta1s", "alpha_s")))
    fig.text(0.56, 0.95, ctrl, fontsize=7)
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    return np.ascontiguousarray(rgba[..., :3])


def _circle():
    from matplotlib.patches import Circle

    return Circle((0.0, 0.0), 1.0, fill=False, lw=1.0, color="0.3")
