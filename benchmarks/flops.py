"""Floating-point operations of the compiled physics, counted from the loops of
rotor_gym/model/equations.py (a multiply-add is 2 flops; a library call such as sin, cos,
sqrt, tan or a division is counted as 1 flop, though it costs 10-40 cycles), and the peak they
are measured against.

Counts per right-hand side of one rotor (one member of a batch), by part, for a real state
(float64) and for a complex-step direction (complex128): a real table times a complex state is
2 real multiply-adds (equations._mac), a product of two complex numbers 6 flops. The complex
L(X)^-1 z of Peters-He shares its real-part work across the directions of a batch
(equations._inverse_influence_shared): per direction one real matrix-vector product per block,
the series itself once per stage for the whole batch (not counted per direction).

One revolution is 4 x steps_per_rev right-hand sides plus the Lawson-RK4 products with the
integrating factor E = exp(A h / 2): per step 4 products with A (one per stage) and 5 with E,
each blockdiag(one blade's 2n x 2n per blade, the wake's cosine and sine blocks).

Peak: this machine's cores (2.6 GHz) run the 256-bit code numba's LLVM emits for them (two
FMA ports x 4 doubles x 2 flops = 16 flops a cycle): 41.6 GFLOP/s per core.
"""

from __future__ import annotations

from typing import Any

CLOCK_GHZ = 2.6
FLOPS_PER_CYCLE = 16          # 2 FMA units x 4 float64 lanes (AVX2 width) x 2
PEAK_GFLOPS_PER_CORE = CLOCK_GHZ * FLOPS_PER_CYCLE

# flops of one aerodynamic point of the section block (equations.rotor_eval): velocities
# (u_r, U_T, U_P: 14), lift, drag and moment (C_l U^2: 8 and a division, the loads: 10),
# the load on the wake (3), the pitch-rate terms (10: their sine and cosine of the pitch are
# the pitch angles' below); sqrt of U^2
AERO_POINT = 35
AERO_POINT_PITCH_RATE = 10
# the pitch angles at a structural point (equations._pitch_angles): without torsion sin and
# cos of the pitch by angle addition (6), with torsion the pitch (3) and a sine and a cosine
# (2 library calls); then the double angle (4)
ANGLES_POINT = 10
ANGLES_POINT_TORSION = 9
AERO_POINT_REVERSE_FLOW = 1


def _spans_nnz(sp: Any) -> int:
    """Multiply-adds over stored nonzero column ranges (rows, K, 2) (Model.spans of S_lin,
    Model.pt_spans of the projection)."""
    return int((sp[..., 1].astype(int) - sp[..., 0].astype(int)).sum())


def per_rhs(sysm: Any, complex_step: bool = False, batch: int = 1) -> dict[str, float]:
    """Flops of one right-hand side of one rotor (one direction of a complex-step batch of
    ``batch`` directions, which share the real part of the L(X)^-1 series), by part: blade
    (fields, running integrals, projections), aero (the section block), wake (inflow at the
    points, forcing, L(X)^-1 z)."""
    m = sysm.model
    c = 2.0 if complex_step else 1.0        # real table x complex state: 2 real multiply-adds
    cc = 3.0 if complex_step else 1.0       # complex x complex product: 6 flops for 2
    blade = (2 * _spans_nnz(m.spans) * c              # f = x @ S_lin (nonzero ranges)
             + 2 * 2 * m.Ns * m.Ns * c                # udot and the Coriolis tail integrals
             + 5 * m.Ns * cc                          # integrand, vd_int
             + 2 * _spans_nnz(m.pt_spans) * c         # projection (nonzero ranges)
             + (6 * m.Ns + 8 * m.Nb) * cc             # fields (tension, bending products)
             + (ANGLES_POINT_TORSION if m.has_torsion else ANGLES_POINT) * m.Ns * cc)
    aero = m.Na * (AERO_POINT + AERO_POINT_PITCH_RATE * m.pitch_rate
                   + AERO_POINT_REVERSE_FLOW * m.reverse_flow) * cc
    wake = 0.0
    if m.nw:
        wake = 2 * 2 * m.Na * m.nw * c                # inflow at the points and the forcing
        nc, ns = m.n_cos, m.nw - m.n_cos
        if m.wake_kind == 2:
            series = (2 * (m.kc * m.rank_c + m.ks * m.rank_s)           # a_j(X)
                      + 2 * (m.rank_c * nc * nc + m.rank_s * ns * ns)   # sum_j a_j B_j
                      + 2 * (nc * nc + ns * ns))                        # L^-1 z
            if complex_step:
                # A z_imag per direction; the series (and its X-derivative) of the shared real
                # part once for the batch
                wake_l = 2 * (nc * nc + ns * ns) + (2 * series) / batch
            else:
                wake_l = series
        else:
            wake_l = 20 * cc                          # Pitt-Peters closed form
        wake = m.Q * wake + wake_l + 4 * m.nw * cc
    return {"blade": m.Q * blade, "aero": m.Q * aero, "wake": wake}


def lawson_per_step(sysm: Any, complex_step: bool = False) -> float:
    """Flops of the products with A and E of one Lawson-RK4 step (4 with A, 5 with E)."""
    m = sysm.model
    c = 2.0 if complex_step else 1.0
    nc, ns = m.n_cos, m.nw - m.n_cos
    one = 2 * (m.Q * (2 * m.n) ** 2 + nc * nc + ns * ns) * c
    return 9 * one + 6 * m.nstate * c                  # + the stage combinations


def per_revolution(sysm: Any, complex_step: bool = False, batch: int = 1) -> float:
    """Flops of one revolution of one rotor (one direction of a complex-step batch)."""
    spr = sysm.steps_per_rev
    return spr * (4 * sum(per_rhs(sysm, complex_step, batch).values())
                  + lawson_per_step(sysm, complex_step))
