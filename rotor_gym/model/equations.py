"""The physics, written once: numba-compiled state derivative, hub loads and Lawson-RK4 step.

Every function here is a plain loop over one rotor's arrays, compiled by numba (``njit``,
``cache=True``, ``nogil=True``) once per argument type: float64 for real states (the env,
``simulate``, the integration inside trim) and complex128 for complex-step derivatives (trim's
Newton Jacobian, the Floquet transition matrix). The same source serves both; nothing else
implements the physics. ``NUMBA_DISABLE_JIT=1`` runs it as plain Python, for debugging.

The equations and their symbols are derived in docs/physics.md; the arrays they use (mode
shapes at the quadrature points, projections, wake matrices) are assembled once per rotor by
``rotor_gym.model.system.build_rotor`` and packed into a :class:`Model` by ``model_of``.

Units: azimuth psi = Omega t (rad), states in the layout of ``RotorSystem.state_labels``,
controls (theta_0, theta_1c, theta_1s, alpha_s) in rad, section loads per span by m Omega^2 R,
hub loads as coefficients on rho (Omega R)^2 pi R^2 (R).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from rotor_gym.model import airfoil  # calls prepare_numba before it compiles too
from rotor_gym.numba_setup import prepare_numba

__all__ = ["Model", "rotor_eval", "run_batch", "model_of", "WAKE_KINDS", "EVAL_DX", "EVAL_HUB",
           "EVAL_AERO", "EVAL_SECTIONS"]

VT_EPS2 = 1e-12                              # V_T = sqrt(mu^2 + lambda^2 + eps): finite at rest
PP_K_COUPLING = 15.0 * math.pi / 64.0        # Pitt-Peters skew coupling (15 pi / 64) X
WAKE_KINDS = {"uniform": 0, "pitt-peters": 1, "peters-he": 2}

# fused multiply-adds (contraction) only: 40-50 % faster, and every rotor's arithmetic stays a
# function of its own inputs. Reassociation ("reassoc") was faster still but made vectorized
# reductions depend on the alignment of the data, which broke the bitwise identity of results
# across thread splits; NaN and infinity keep their IEEE meaning (dead rotors, finite checks).
_FASTMATH = {"contract"}
# where the machine code is cached (off where nothing can be written), and the check that this
# numba honours _nrt=False below: rotor_gym.numba_setup, docs/numerics.md
_CACHE = prepare_numba().enabled
_jit = njit(cache=_CACHE, nogil=True, fastmath=_FASTMATH)
# The functions of one evaluation neither allocate nor keep arrays, so they are compiled without
# numba's reference counting: with it, every call that passes the Model and Work tuples
# (about 70 arrays) counted each array up and down with atomic instructions, about a third of
# the run time of a small rotor. Only the drivers (propagate_batch, evaluate_batch, make_work)
# allocate, and they keep every array alive while the evaluations run. A division by zero
# gives IEEE inf or NaN (error_model "numpy": no test and exception per division, which kept
# the point loops from vectorizing); such a rotor is non-finite and dies, as any other.
_jit_flat = njit(cache=_CACHE, nogil=True, fastmath=_FASTMATH, _nrt=False, error_model="numpy")
# What rotor_eval computes: a bit mask, always a runtime value (a literal True or False
# argument would make numba compile one more specialization of rotor_eval for it).
EVAL_DX, EVAL_HUB, EVAL_AERO, EVAL_SECTIONS = 1, 2, 4, 8


class InverseTables(NamedTuple):
    """The inflow's L(X)^-1 as the compiled functions read it (a tuple of its own, so that
    the functions that need only it do not take the whole Model: every array argument is
    7-9 parameters of the compiled function, and compile time grows with them).

    wake_kind as in WAKE_KINDS; nw wake states, n_cos of them cosine states; Peters-He:
    kc / ks Chebyshev terms and rank_c / rank_s factorized-series terms of the cosine and
    sine blocks, the bases B_j transposed ``cheb_c`` (rank_c, n_cos, n_cos), ``cheb_s`` and
    the maps ``map_c`` (kc, rank_c), ``map_s`` (C_k = sum_j map[k, j] B_j), on [0, x_max].
    """

    wake_kind: int
    nw: int
    n_cos: int
    kc: int
    ks: int
    rank_c: int
    rank_s: int
    x_max: float
    cheb_c: np.ndarray      # (rank_c, n_cos, n_cos) basis B_j, transposed: [j, c, i] = B_j[i, c]
    cheb_s: np.ndarray
    map_c: np.ndarray       # (kc, rank_c)
    map_s: np.ndarray


# Rows of the Model's per-point tables (arrays of one point set are stacked: every array
# argument of a compiled function is 7-9 parameters of it, and compile time grows with them).
# pts_s, at the structural points: quadrature weight, x, built-in twist theta_pre (rad:
# theta_tw x, plus a table's twist), fraction of the control pitch the section turns with,
# mass per length m / m0, m times the weight, sin and cos of theta_pre
S_W, S_X, S_PRE, S_CTL, S_MASS, S_WM, S_TW = 0, 1, 2, 3, 4, 5, 6
S_ROWS = 8
# pts_b, at the bending stations: x, theta_pre, the control fraction of the bending axes
# (blade.coupling, or the pitch bearing's mask), sin and cos of theta_pre
B_X, B_PRE, B_CTL, B_TW = 0, 1, 2, 3
B_ROWS = 5
# pts_a, at the aerodynamic points: weight, x, theta_pre, control fraction, (gamma / 6a) c / c0
# (lift and drag), (gamma / 6a) cbar C_m0 (c / c0)^2 (pitching moment), cbar / 2 (c / c0)
# (U_P at the three-quarter chord), (gamma / 6a)(pi / 2) cbar (c / c0)^2 (noncirculatory
# lift), (gamma / 6a)(pi / 4) cbar^2 (c / c0)^3 (pitch damping), sin and cos of theta_pre;
A_W, A_X, A_PRE, A_CTL, A_KA, A_KM, A_HC, A_KNC, A_KPD, A_TW = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
# then the section model's (rotor_gym.model.airfoil): the tip-loss row (B-factor mask, or
# Prandtl's (Q/2)(1 - r)/r) and (gamma / 6a) cbar (c / c0)^2 (a table's pitching moment)
A_TL, A_KCM = 11, 12
A_ROWS = 13
MODAL_CTHETA, MODAL_FORCE0, MODAL_MINV = 0, 1, 2
W_R, W_SINE, W_KINV = 0, 1, 2


class Model(NamedTuple):
    """One rotor's precomputed description, as the compiled functions read it.

    Sizes: Q blades, n modes per blade, nbs blade states, nstate states, ncols columns of the
    field matrix, nS of them fields (the rest linear forces), Ns / Nb / Na structural,
    bending and aerodynamic points, nfields nonlinear fields, nw wake states (n_cos of them
    cosine states), kc / ks Chebyshev terms, rank_c / rank_s factorized-series terms.
    Offsets ``o_*``: column of each field group in f = x_blade @ S_lin. Arrays as in
    ``RotorSystem`` (docs/numerics.md lists them).
    """

    Q: int
    n: int
    nbs: int
    nstate: int
    ncols: int
    nS: int
    Ns: int
    Nb: int
    Na: int
    nfields: int
    nw: int
    wake_kind: int
    n_cos: int
    kc: int
    ks: int
    rank_c: int
    rank_s: int
    max_r: int
    shared_angles: bool
    reverse_flow: bool
    has_moment: bool
    has_torsion: bool
    pitch_rate: bool
    frozen_mass_flow: bool  # wake.perturbation_mass_flow = "frozen"
    o_w_s: int
    o_wp_s: int
    o_v_s: int
    o_vp_s: int
    o_phi_s: int
    o_kw: int
    o_kv: int
    o_phi_b: int
    o_wd_s: int
    o_vd_s: int
    o_wpd_s: int
    o_vpd_s: int
    o_w_a: int
    o_wp_a: int
    o_v_a: int
    o_vp_a: int
    o_phi_a: int
    o_wd_a: int
    o_vd_a: int
    o_phid_a: int
    cb: float
    sb: float
    half_a: float
    cd: float
    load_to_wake: float
    load_coef: float
    x_max: float
    cm: float
    S_lin: np.ndarray       # (2n, ncols)
    PT: np.ndarray          # (n, nfields) projection of the nonlinear fields, a row per mode
    run_s: np.ndarray       # (Ns, Ns) running integral, transposed
    pts_s: np.ndarray       # (S_ROWS, Ns) per-point tables of the structural points (S_*)
    pts_b: np.ndarray       # (B_ROWS, Nb) of the bending stations (B_*)
    pts_a: np.ndarray       # (A_ROWS, Na) of the aerodynamic points (A_*)
    modal: np.ndarray       # (3, n) per mode: c_theta, force0, minv (MODAL_*)
    blade_psi: np.ndarray   # (Q) azimuth offset of each blade
    wake_v: np.ndarray      # (3, max(nw, 1)) per wake state: harmonic r, 1 for sine states,
    #                         [K]^-1 (W_R, W_SINE, W_KINV)
    w_phi: np.ndarray       # (nw, Na) radial inflow shapes
    w_G: np.ndarray         # (Na, nw) load -> state forcing, factors folded in
    inv: InverseTables      # L(X)^-1 of the inflow (Peters-He series, Pitt-Peters closed form)
    A0T: np.ndarray         # (2n, 2n) one blade's structural operator A0, transposed
    E0T: np.ndarray         # exp(A0 h / 2), transposed
    spans: np.ndarray       # (2n, K, 2) uint64: nonzero column ranges [lo, hi) of each S_lin row
    pt_spans: np.ndarray    # (n, K, 2) int: nonzero column ranges [lo, hi) of each PT row
    pt_pair: np.ndarray     # (n,) bool: PT row i + 1 has row i's ranges (two modes of a kind)
    # section model (rotor_gym.model.airfoil): 0 the closed-form linear section, 1 a table
    airfoil_kind: int
    plain_section: bool     # the linear section without compressibility or tip loss
    tip_loss_kind: int      # 0 none, 1 B factor, 2 Prandtl
    prandtl_glauert: bool   # the linear section's lift over sqrt(1 - M^2)
    rf_vanish: bool         # U_P shift and pitch damping off where U_T < 0 (C1 step)
    tip_mach: float
    # None for the plain section; else the table's interpolant (SectionTable.arrays, or
    # placeholders for a linear section with compressibility or tip loss): the tuple (af_alpha,
    # af_na, af_mach, af_nm, af_val, af_da, af_bucket, af_shared: C_l, C_d, C_m on one angle
    # grid). The drivers take it as an argument of its own as well: with None, numba drops the
    # branch of the other sections at compile time, and the plain section's first run does
    # not compile them (rotor_gym.model.airfoil).
    section: Any


def _mac(acc, r, x):
    """acc + r x for a real r (compiled: for a complex x its real and imaginary parts apart, as
    a complex product would also multiply by r's zero imaginary part: half the work)."""
    return acc + r * x


@overload(_mac, jit_options={"cache": _CACHE, "nogil": True, "fastmath": _FASTMATH,
                             "_nrt": False}, inline="always")
def _mac_dispatch(acc, r, x):
    if isinstance(x, types.Complex):
        def impl(acc, r, x):
            return complex(acc.real + r * x.real, acc.imag + r * x.imag)
        return impl

    def impl(acc, r, x):
        return acc + r * x
    return impl


def _sqrt(x):
    """The square root (compiled: math.sqrt for a real x, an instruction the point loops
    vectorize; np.sqrt for a complex one)."""
    return np.sqrt(x)


@overload(_sqrt, jit_options={"cache": _CACHE, "nogil": True, "fastmath": _FASTMATH,
                              "_nrt": False}, inline="always")
def _sqrt_dispatch(x):
    if isinstance(x, types.Complex):
        def impl(x):
            return np.sqrt(x)
        return impl

    def impl(x):
        return math.sqrt(x)
    return impl


@_jit_flat
def _add_rows(y, rows, coef, nj):
    """y[i] += sum_j coef[j] rows[j, i] over j = 0..nj-1 (y (ni,), rows (>= nj, >= ni) with
    unit stride along i, coef (>= nj,); ``rows`` real, y and coef of one dtype): every y_i
    gains its terms one multiply-add each in the order of j, as the plain loop over j would
    add them, but four rows per pass over y: a pass is a short loop whose set-up (alias checks,
    remainder) cost as much as its work, and y is loaded and stored once per four terms."""
    ni = y.shape[0]
    j = 0
    while j + 4 <= nj:
        a0, a1, a2, a3 = coef[j], coef[j + 1], coef[j + 2], coef[j + 3]
        r0, r1, r2, r3 = rows[j], rows[j + 1], rows[j + 2], rows[j + 3]
        for i in range(ni):
            y[i] = _mac(_mac(_mac(_mac(y[i], r0[i], a0), r1[i], a1), r2[i], a2), r3[i], a3)
        j += 4
    while j < nj:
        a, r = coef[j], rows[j]
        for i in range(ni):
            y[i] = _mac(y[i], r[i], a)
        j += 1


@_jit_flat
def _harmonics_row(w_r, w_sine, nw, psi, cpsi, spsi, row):
    """cos(r psi) for cosine wake states, sin(r psi) for sine states (exact angles): r =
    ``w_r`` the harmonic of each of the nw states, ``w_sine`` 1 for sine states; ``cpsi``,
    ``spsi`` = cos psi, sin psi (r = 1: the caller has them; r = 0: 1 and 0)."""
    r_last, s_last, val = -1.0, -1.0, 0.0
    for j in range(nw):
        # the S states of a harmonic are adjacent: one library call per harmonic and kind
        if w_r[j] != r_last or w_sine[j] != s_last:
            r_last, s_last = w_r[j], w_sine[j]
            if r_last == 0.0:
                val = 0.0 if s_last != 0.0 else 1.0
            elif r_last == 1.0:
                val = spsi if s_last != 0.0 else cpsi
            else:
                a = r_last * psi
                val = math.sin(a) if s_last != 0.0 else math.cos(a)
        row[j] = val


def _inverse_influence(m, X, z, out, w):
    """out = L(X)^-1 z, ``m`` the InverseTables, ``w`` the InverseWork (compiled: dispatched on
    the state's dtype to the generic or the shared complex implementation; as plain Python,
    the generic one)."""
    _inverse_influence_generic(m, X, z, out, w.coef, w.lmat)


@overload(_inverse_influence, jit_options={"cache": _CACHE, "nogil": True, "fastmath": _FASTMATH,
                                            "_nrt": False})
def _inverse_influence_dispatch(m, X, z, out, w):
    if isinstance(z.dtype, types.Complex):
        def impl(m, X, z, out, w):
            if m.wake_kind == 1:
                _inverse_influence_generic(m, X, z, out, w.coef, w.lmat)
            else:
                _inverse_influence_shared(m, X, z, out, w)
        return impl

    def impl(m, X, z, out, w):
        _inverse_influence_generic(m, X, z, out, w.coef, w.lmat)
    return impl


@_jit_flat
def _wake_block(m, blk):
    """The cosine (blk 0) or sine (blk 1) block of the Peters-He states (``m`` the
    InverseTables): its size, first state, Chebyshev terms, factorized rank, basis B_j and map
    (C_k = sum_j map[k, j] B_j)."""
    if blk:
        return m.nw - m.n_cos, m.n_cos, m.ks, m.rank_s, m.cheb_s, m.map_s
    return m.n_cos, 0, m.kc, m.rank_c, m.cheb_c, m.map_c


@_jit_flat
def _cheb_coefficients(m, blk, xr, a, ap):
    """a_j(X) and a_j'(X) = d a_j / dX, into ``a``, ``ap``, at a real X (clamped to x_max:
    derivative 0), for the cosine (blk 0) or sine (blk 1) block: T_k(t) = cos(k theta),
    T_k'(t) = k sin(k theta) / sin(theta), t = cos(theta) = 2 X / x_max - 1 (limits
    k^2 (+-1)^(k+1) at t = +-1)."""
    _, _, kk, rank, _, umap = _wake_block(m, blk)
    clamped = xr > m.x_max
    t = (2.0 / m.x_max) * (m.x_max if clamped else xr) - 1.0
    t = min(1.0, max(-1.0, t))
    th = math.acos(t)
    st = math.sin(th)
    for j in range(rank):
        a[j] = 0.0
        ap[j] = 0.0
    for k in range(kk):
        tk = math.cos(k * th)
        if st > 1e-8:
            dk = k * math.sin(k * th) / st
        else:
            dk = k * k * (1.0 if t > 0 else (-1.0) ** (k + 1))
        if clamped:
            dk = 0.0
        for j in range(rank):
            a[j] += tk * umap[k, j]
            ap[j] += dk * (2.0 / m.x_max) * umap[k, j]


@_jit_flat
def _inverse_influence_shared(m, X, z, out, w):
    """L(X)^-1 z for a complex state, to first order in the imaginary parts (exact for complex
    step, whose imaginary parts are ~1e-30): with X = X_r + i X_i, z = z_r + i z_i,
    L^-1(X) z = A z_r + i (A z_i + X_i A' z_r), A = L^-1(X_r), A' = dL^-1/dX (X_r). A, A z_r
    and A' z_r depend on the real parts only, which every direction of a complex-step batch
    shares: they are kept in ``w`` (the InverseWork) and reused while X_r and z_r stay the
    same, so each further direction costs one real matrix-vector product instead of the whole
    series."""
    xr, xi = X.real, X.imag
    cache_ar, rows = w.cache_ar, w.cache
    cache_x, cache_zr, cache_arz, cache_apz, bz = rows[0], rows[1], rows[2], rows[3], rows[4]
    nw = m.nw
    hit = xr == cache_x[0]
    if hit:
        scale = 0.0
        diff = 0.0
        for j in range(nw):
            scale = max(scale, abs(cache_zr[j]))
            diff = max(diff, abs(z[j].real - cache_zr[j]))
        hit = diff <= 1e-14 * scale
    zp = rows[7]                # the block's real or imaginary parts of z
    if not hit:
        for blk in range(2):
            nb, off, _, rank, basis, _ = _wake_block(m, blk)
            if nb == 0:
                continue
            a, ap = rows[5], rows[6]
            _cheb_coefficients(m, blk, xr, a, ap)
            # ar = A^T = sum_j a_j B_j^T (basis stored transposed), each term over its nb^2
            # entries in one loop (as _inverse_influence_generic), row c at c nb; the sums of
            # each entry, of B_j z_r and of A z_r in the order of j and c
            nn = nb * nb
            arf = cache_ar[blk].reshape(cache_ar.shape[1] * cache_ar.shape[2])[:nn]
            for k in range(nn):
                arf[k] = 0.0
            for c in range(nb):
                zp[c] = z[off + c].real
            for i in range(nb):
                cache_arz[off + i] = 0.0
                cache_apz[off + i] = 0.0
            for j in range(rank):
                aj, apj = a[j], ap[j]
                bflat = basis[j].reshape(nn)
                for k in range(nn):
                    arf[k] += aj * bflat[k]
                for i in range(nb):
                    bz[i] = 0.0
                _add_rows(bz[:nb], basis[j], zp, nb)
                for i in range(nb):
                    cache_apz[off + i] += apj * bz[i]
            _add_rows(cache_arz[off:off + nb], arf.reshape((nb, nb)), zp, nb)
        for j in range(nw):
            cache_zr[j] = z[j].real
        cache_x[0] = xr
    for blk in range(2):
        nb, off = _wake_block(m, blk)[:2]
        arf = cache_ar[blk].reshape(cache_ar.shape[1] * cache_ar.shape[2])[:nb * nb]
        for c in range(nb):
            zp[c] = z[off + c].imag
        for i in range(nb):
            bz[i] = 0.0
        _add_rows(bz[:nb], arf.reshape((nb, nb)), zp, nb)
        for i in range(nb):
            out[off + i] = complex(cache_arz[off + i], bz[i] + xi * cache_apz[off + i])


@_jit_flat
def _inverse_influence_generic(m, X, z, out, coef, lmat):
    """out = L(X)^-1 z: Pitt-Peters in closed form, Peters-He by its factorized Chebyshev
    series L^-1 = sum_j a_j(X) B_j, a_j = sum_k T_k(t) map[k, j], t = 2 X / x_max - 1."""
    if m.wake_kind == 1:
        k = PP_K_COUPLING * X
        xx = X * X
        e = 2.0 * (1.0 - xx)
        det = 0.5 * e + k * k
        out[0] = (e * z[0] + k * z[2]) / det
        out[1] = z[1] / (2.0 * (1.0 + xx))
        out[2] = (0.5 * z[2] - k * z[0]) / det
        return
    xc = m.x_max if X.real > m.x_max else X
    t = (2.0 / m.x_max) * xc - 1.0
    for blk in range(2):
        nb, off, kk, rank, basis, umap = _wake_block(m, blk)
        if nb == 0:
            continue
        for j in range(rank):
            coef[j] = 0.0 * t
        # T_0 = 1, T_1 = t, T_k+1 = 2 t T_k - T_k-1 (stable on [-1, 1]; no library calls)
        t_prev, tk = 1.0 + 0.0 * t, 1.0 + 0.0 * t
        for k in range(kk):
            if k == 1:
                tk = t
            elif k > 1:
                t_prev, tk = tk, 2.0 * t * tk - t_prev
            for j in range(rank):
                coef[j] += tk * umap[k, j]
        # lmat = (L^-1)^T = sum_j a_j B_j^T (basis stored transposed), all nb^2 entries of
        # a term in one contiguous loop (B_j is contiguous): nb short loops of nb per term
        # spent more on each loop's set-up than on its nb multiply-adds. Each entry sums the
        # terms in the order of j, as before. Then L^-1 z column by column (each row's sum in
        # the order of c).
        nn = nb * nb
        lflat = lmat.reshape(lmat.size)[:nn]           # the first nb^2 entries, row c at c nb
        for k in range(nn):
            lflat[k] = 0.0 * t
        for j in range(rank):
            aj = coef[j]
            bflat = basis[j].reshape(nn)
            for k in range(nn):
                lflat[k] = _mac(lflat[k], bflat[k], aj)
        ob, zb = out[off:off + nb], z[off:off + nb]      # 1-D views: no wraparound tests
        for i in range(nb):
            ob[i] = 0.0 * lflat[0]
        # four columns per pass (as _add_rows; with plain products, as lmat has the state's
        # dtype: a complex one here is the Pitt-Peters state's, which returned above)
        c = 0
        while c + 4 <= nb:
            z0, z1, z2, z3 = zb[c], zb[c + 1], zb[c + 2], zb[c + 3]
            l0, l1 = lflat[c * nb:(c + 1) * nb], lflat[(c + 1) * nb:(c + 2) * nb]
            l2, l3 = lflat[(c + 2) * nb:(c + 3) * nb], lflat[(c + 3) * nb:(c + 4) * nb]
            for i in range(nb):
                ob[i] = (((ob[i] + l0[i] * z0) + l1[i] * z1) + l2[i] * z2) + l3[i] * z3
            c += 4
        while c < nb:
            zc = zb[c]
            lrow = lflat[c * nb:(c + 1) * nb]
            for i in range(nb):
                ob[i] += lrow[i] * zc
            c += 1


@_jit_flat
def _pitch_angles(theta, pre, ctl, phi, tw, has_torsion, s1, c1, s2, c2, G):
    """sin, cos of theta_s = c theta + theta_pre + phi and of 2 theta_s at G points (theta the
    control pitch, c = ``ctl`` the fraction of it the section turns with, theta_pre = ``pre``
    the built-in twist, phi the elastic torsion): two library calls per point with torsion,
    and without it (phi = 0) two per run of points with one ``ctl``, by angle addition from
    ``tw`` (2, G) = sin, cos of theta_pre. The double angle from the single one (2 s c,
    c^2 - s^2): the aerodynamic points need both, the structure the double one."""
    if has_torsion:
        for g in range(G):
            th = ctl[g] * theta + pre[g] + phi[g]
            s1[g] = np.sin(th)
            c1[g] = np.cos(th)
    else:
        last, s0, c0 = -1.0, 0.0 * theta, 1.0 + 0.0 * theta
        for g in range(G):
            if ctl[g] != last:
                last = ctl[g]
                a = last * theta
                s0, c0 = np.sin(a), np.cos(a)
            s1[g] = s0 * tw[1, g] + c0 * tw[0, g]
            c1[g] = c0 * tw[1, g] - s0 * tw[0, g]
    for g in range(G):
        sg, cg = s1[g], c1[g]
        s2[g] = 2.0 * (sg * cg)
        c2[g] = (cg - sg) * (cg + sg)


@_jit_flat
def _add_section_load(t, g1, g2, g3, r1, r2, r3, wt):
    """t += w (g, r x g): a section force (blade frame) at position r and its moment."""
    t[0] += g1 * wt
    t[1] += g2 * wt
    t[2] += g3 * wt
    t[3] += (r2 * g3 - r3 * g2) * wt
    t[4] += (r3 * g1 - r1 * g3) * wt
    t[5] += (r1 * g2 - r2 * g1) * wt


class InverseWork(NamedTuple):
    """Scratch of L(X)^-1 z (dtype of the state where it holds states)."""

    coef: np.ndarray        # (rank,) a_j(X) of the generic series
    lmat: np.ndarray        # (nl, nl) L^-1 of one block, transposed
    # complex states: the real-part work of L(X)^-1 z, shared by the next evaluations with the
    # same real X and z (a complex-step batch: all its directions have the same real part)
    cache_ar: np.ndarray    # (2, nl, nl) L^-1 at the real X, transposed: cosine, sine blocks
    cache: np.ndarray       # (8, max(nw, nl, rank)) real rows: [0, 0] the real X of the
    #                         cached entry (NaN: none), the real z of it (nw), L^-1 z_r (nw),
    #                         d(L^-1)/dX z_r (nw), scratch of these products (nl), a_j(X_r)
    #                         and a_j'(X_r) (rank: the Chebyshev coefficients), the real or
    #                         imaginary parts of one block of z (nl)


class Work(NamedTuple):
    """Scratch arrays of one rotor evaluation (dtype of the state)."""

    f: np.ndarray           # (ncols,) f = x_blade @ S_lin
    pts: np.ndarray         # (22, max(Ns, Nb, Na)) per-point scratch, rows: the integrand of
    #                         u_dot, u_dot, the Coriolis tail, sin and cos of the double
    #                         pitch angles at the structural points, the bending stations and
    #                         the aerodynamic points, the inflow, the load on the wake, then
    #                         sin and cos of the pitch angle at the structural, aerodynamic
    #                         points and bending stations, U_T, U_P, the pitching moment, the
    #                         pitch rate and the reverse-flow weight at the aerodynamic points
    fields: np.ndarray
    tab: np.ndarray
    tau: np.ndarray
    lz: np.ndarray
    qdd: np.ndarray
    hub: np.ndarray
    tb: np.ndarray
    t1: np.ndarray          # (nstate,) A y in the Lawson stage
    zero: np.ndarray        # (1,) a zero of the state's dtype, never written
    no_sections: np.ndarray  # (1, 12, 1) placeholder when no section output is wanted
    inv: InverseWork        # scratch of L(X)^-1 z


@_jit
def make_work(m, like):
    """Scratch for :func:`rotor_eval` and :func:`propagate_batch`, of the dtype of the
    array ``like``."""
    dt = like.dtype
    g = max(m.Ns, m.Na, m.Nb, 1)
    nw = max(m.nw, 1)
    nl = max(m.n_cos, m.nw - m.n_cos, 1)
    rank = max(m.rank_c, m.rank_s, 1)
    cache = np.zeros((8, max(nw, nl, rank)))
    cache[0, 0] = np.nan
    inv = InverseWork(np.zeros(rank, dt), np.zeros((nl, nl), dt), np.zeros((2, nl, nl)), cache)
    return Work(np.zeros(m.ncols, dt), np.zeros((22, g), dt), np.zeros(max(m.nfields, 1), dt),
                np.zeros((m.Q, nw)), np.zeros(nw, dt), np.zeros(nw, dt), np.zeros(m.n, dt),
                np.zeros(6, dt), np.zeros(6, dt),
                np.zeros(m.nstate, dt), np.zeros(1, dt), np.zeros((1, 12, 1), dt), inv)


@_jit_flat
def _section_loads(sk, tl_a, kcm_a, af, g, th_a, s2, c2, ut, up, u2, speed, ka, km):
    """Section loads (f2, f3, circulatory moment) of every section but the plain linear one
    (rotor_gym.model.airfoil): the linear section with the Prandtl-Glauert factor, or a
    table's C_l, C_d, C_m at alpha and Mach = tip_mach |U|; then the tip loss on the lift.
    ``sk`` the section's scalars (kind, half_a, cd, prandtl_glauert, tip_mach, tip_loss_kind),
    ``af`` the table's arrays (``_section_tables``): the Model tuple itself is not passed per
    point (it would be copied at every call)."""
    kind, half_a, cd0, pg, tip_mach, tl_kind = sk
    if kind == 0:
        cl = half_a * (s2 * (ut * ut - up * up) - 2.0 * c2 * ut * up) / u2
        if pg:
            cl = cl * airfoil.prandtl_glauert_factor(tip_mach, u2)
        cd = cd0 + 0.0 * up
        moment = km * u2
    else:
        cl, cd, cmt = airfoil.table_coefficients(
            af, airfoil.angle_of_attack(th_a, up, ut), tip_mach * speed)
        moment = kcm_a[g] * cmt * u2
    if tl_kind != 0:
        cl = cl * airfoil.tip_loss_factor(tl_kind, tl_a, g, up, u2)
    ks = ka * speed
    return -ks * (cl * up + cd * ut), ks * (cl * ut - cd * up), moment


@_jit_flat
def rotor_eval(m, section, psi, x, u, mu, held, dx, what, sections, w):
    """One rotor at azimuth psi: the state derivative into ``dx`` (if ``what`` has
    EVAL_DX) and the instantaneous hub loads (CT, CH, CY, CQ, CMx, CMy) into ``w.hub`` (if
    EVAL_HUB).

    x (nstate,), u (4,) and held (the uniform model's lambda_i) are of one dtype (float64 or
    complex128); psi and mu are real. Without EVAL_AERO, the structure alone (zero wake
    forcing). With EVAL_SECTIONS, ``sections`` (Q, 12, max(Na, n)) receives per blade the
    section quantities at the aerodynamic points (rows f2, f3, vp_a, wp_a, v_a, w_a, lam, ut,
    up, th_a, phi_a) and the modal accelerations (row 11).
    """
    want_dx, want_hub = (what & EVAL_DX) != 0, (what & EVAL_HUB) != 0
    aero, want_sections = (what & EVAL_AERO) != 0, (what & EVAL_SECTIONS) != 0
    n, n2 = m.n, 2 * m.n
    Ns, Nb, Na, nw = m.Ns, m.Nb, m.Na, m.nw
    zero = w.zero[0]
    cb, sb = m.cb, m.sb
    lam_f = mu * np.tan(u[3])
    hub = w.hub
    tot = w.tb
    for i in range(6):
        tot[i] = zero
    if want_dx:
        for j in range(nw):
            dx[m.nbs + j] = zero
    # arrays bound to locals once: an attribute of the Model / Work tuples read inside a loop
    # costs an atomic reference-count increment and decrement per iteration
    blade_psi, spans, S_lin, run_s, PT, pt_spans, w_phi, w_G = (
        m.blade_psi, m.spans, m.S_lin, m.run_s, m.PT, m.pt_spans, m.w_phi, m.w_G)
    pt_pair = m.pt_pair
    ps, pb, pa, modal, wv = m.pts_s, m.pts_b, m.pts_a, m.modal, m.wake_v
    xs, wm_s, mass_s, pre_s, ctl_s, tw_s = (ps[S_X], ps[S_WM], ps[S_MASS], ps[S_PRE],
                                            ps[S_CTL], ps[S_TW:S_TW + 2])
    pre_b, ctl_b, tw_b = pb[B_PRE], pb[B_CTL], pb[B_TW:B_TW + 2]
    xa, wa, pre_a, ctl_a, tw_a = pa[A_X], pa[A_W], pa[A_PRE], pa[A_CTL], pa[A_TW:A_TW + 2]
    ka_a, km_a, hc_a, knc_a, kpd_a = pa[A_KA], pa[A_KM], pa[A_HC], pa[A_KNC], pa[A_KPD]
    c_theta, force0, minv = modal[MODAL_CTHETA], modal[MODAL_FORCE0], modal[MODAL_MINV]
    w_r, w_sine, w_kinv = wv[W_R], wv[W_SINE], wv[W_KINV]
    wp = w.pts
    integ, udot, tail, s2, c2 = wp[0], wp[1], wp[2], wp[3], wp[4]
    s2b_buf, c2b_buf, s2a_buf, c2a_buf, lam, lw = wp[5], wp[6], wp[7], wp[8], wp[9], wp[10]
    # sin, cos of the section pitch itself: at the structural points (the aerodynamic points'
    # with shared_angles), at the aerodynamic points, and scratch for the bending stations'
    s1, c1, s1a_buf, c1a_buf, s1b_buf, c1b_buf = wp[11], wp[12], wp[13], wp[14], wp[15], wp[16]
    ut_buf, up_buf, mom_buf, thd_buf, rfw_buf = wp[17], wp[18], wp[19], wp[20], wp[21]
    qdd = w.qdd
    # the section model's scalars and tables, for the sections other than the plain linear one
    sk = (m.airfoil_kind, m.half_a, m.cd, m.prandtl_glauert, m.tip_mach, m.tip_loss_kind)
    tl_a, kcm_a = pa[A_TL], pa[A_KCM]
    f = w.f
    for q in range(m.Q):
        xo = q * n2
        psi_q = psi + blade_psi[q]
        cpsi, spsi = math.cos(psi_q), math.sin(psi_q)
        cyc = u[1] * cpsi + u[2] * spsi
        th_ctrl = u[0] + cyc
        # f = x_blade @ S_lin: fields at the points and the linear modal forces
        for j in range(m.ncols):
            f[j] = zero
        for i in range(n2):
            xi = x[xo + i]
            if xi == 0.0:
                continue
            srow = S_lin[i]                           # a 1-D view: the loop vectorizes
            for k in range(spans.shape[1]):          # a flap state has no lag fields, ...
                for j in range(spans[i, k, 0], spans[i, k, 1]):
                    f[j] = _mac(f[j], srow[j], xi)
        # foreshortening rate u_dot = -int_0^x (v' v_dot' + w' w_dot') and the Coriolis tension
        # int_x^1 m v_dot = int_0^1 m v_dot - int_0^x m v_dot
        # (the fields at the points as 1-D views, as at the aerodynamic points below)
        vp_s, vpd_s = f[m.o_vp_s:m.o_vp_s + Ns], f[m.o_vpd_s:m.o_vpd_s + Ns]
        wp_s, wpd_s = f[m.o_wp_s:m.o_wp_s + Ns], f[m.o_wpd_s:m.o_wpd_s + Ns]
        vd_s = f[m.o_vd_s:m.o_vd_s + Ns]
        vd_int = zero
        for g in range(Ns):
            integ[g] = vp_s[g] * vpd_s[g] + wp_s[g] * wpd_s[g]
            udot[g] = zero
            tail[g] = zero
            vd_int += vd_s[g] * wm_s[g]
        _add_rows(udot, run_s, integ, Ns)
        for h in range(Ns):
            integ[h] = vd_s[h] * mass_s[h]            # now the Coriolis tail's integrand
        _add_rows(tail, run_s, integ, Ns)
        fl = w.fields
        o_s2, o_aw, o_av = Ns, 2 * Ns, 3 * Ns
        o_p = 4 * Ns
        o_r, o_m = o_p + Nb, o_p + 2 * Nb
        o_f3 = o_p + 3 * Nb
        o_f2, o_fm = o_f3 + Na, o_f3 + 2 * Na
        _pitch_angles(th_ctrl, pre_s, ctl_s, f[m.o_phi_s:m.o_phi_s + Ns], tw_s,
                      m.has_torsion, s1, c1, s2, c2, Ns)
        fl_u, fl_s2 = fl[:Ns], fl[o_s2:o_s2 + Ns]
        fl_aw, fl_av = fl[o_aw:o_aw + Ns], fl[o_av:o_av + Ns]
        for g in range(Ns):
            tl = vd_int - tail[g]
            fl_u[g] = -udot[g]
            fl_s2[g] = s2[g]
            fl_aw[g] = tl * wp_s[g]
            fl_av[g] = tl * vp_s[g]
        s2b, c2b = s2, c2
        if not m.shared_angles:
            _pitch_angles(th_ctrl, pre_b, ctl_b, f[m.o_phi_b:m.o_phi_b + Nb],
                          tw_b, m.has_torsion, s1b_buf, c1b_buf, s2b_buf, c2b_buf, Nb)
            s2b, c2b = s2b_buf, c2b_buf
        kw_b, kv_b = f[m.o_kw:m.o_kw + Nb], f[m.o_kv:m.o_kv + Nb]
        fl_p, fl_r, fl_m = fl[o_p:o_p + Nb], fl[o_r:o_r + Nb], fl[o_m:o_m + Nb]
        for g in range(Nb):
            kw, kv = kw_b[g], kv_b[g]
            p = kw * c2b[g] - kv * s2b[g]
            r = kv * c2b[g] + kw * s2b[g]
            fl_p[g] = p
            fl_r[g] = r
            fl_m[g] = kv * p + kw * r
        # --- aerodynamics (docs/physics.md): section velocities, lift, drag, moment
        tab = w.tab[q]
        if nw > 0:
            _harmonics_row(w_r, w_sine, nw, psi_q, cpsi, spsi, tab)
            for g in range(Na):
                lam[g] = lam_f
            lcoef = w.tau                              # scratch until add_wake_forcing
            for j in range(nw):
                lcoef[j] = x[m.nbs + j] * tab[j]
            _add_rows(lam[:Na], w_phi, lcoef, nw)
        else:
            for g in range(Na):
                lam[g] = lam_f + held
        s1a, c1a, s2a, c2a = s1, c1, s2, c2
        if not m.shared_angles:
            _pitch_angles(th_ctrl, pre_a, ctl_a, f[m.o_phi_a:m.o_phi_a + Na], tw_a,
                          m.has_torsion, s1a_buf, c1a_buf, s2a_buf, c2a_buf, Na)
            s1a, c1a, s2a, c2a = s1a_buf, c1a_buf, s2a_buf, c2a_buf
        thd_ctrl = u[2] * cpsi - u[1] * spsi          # control pitch rate
        mu_c = mu * cpsi
        if not aero:
            for g in range(Na):
                fl[o_f3 + g] = zero
                fl[o_f2 + g] = zero
                if m.has_moment:
                    fl[o_fm + g] = zero
                lw[g] = zero
        # the point loop without branches on the rotor's options (a factor or a select
        # instead: each would be a test per point): sb = 0 adds exact zeros, pitch-rate
        # aerodynamics off multiplies the pitch rate by 0, rfw = 1 where the U_P shift and the
        # pitch damping do not vanish in reverse flow
        pr = 1.0 if m.pitch_rate else 0.0
        vanish, rf, ltw = m.pitch_rate and m.rf_vanish, m.reverse_flow, m.load_to_wake * cb
        # the fields at the aerodynamic points as 1-D views: an index g of range(Na) is never
        # negative, so the loop has no wraparound test per access
        v_pts, w_pts = f[m.o_v_a:m.o_v_a + Na], f[m.o_w_a:m.o_w_a + Na]
        vp_pts, wp_pts = f[m.o_vp_a:m.o_vp_a + Na], f[m.o_wp_a:m.o_wp_a + Na]
        vd_pts, wd_pts = f[m.o_vd_a:m.o_vd_a + Na], f[m.o_wd_a:m.o_wd_a + Na]
        phi_pts, phid_pts = f[m.o_phi_a:m.o_phi_a + Na], f[m.o_phid_a:m.o_phid_a + Na]
        f2_pts, f3_pts = fl[o_f2:o_f2 + Na], fl[o_f3:o_f3 + Na]
        # two loops over the points, the section velocities and then the loads: one loop
        # reading and writing all 20-odd arrays needs more runtime alias checks than LLVM
        # vectorizes with (-vectorize-memory-check-threshold, 128), each half fewer; the
        # arithmetic of each point is the same (U_T, U_P, the pitch rate and the reverse-flow
        # weight pass through the scratch rows exactly)
        for g in range(Na if aero else 0):
            v_a, w_a = v_pts[g], w_pts[g]
            vp_a, wp_a = vp_pts[g], wp_pts[g]
            lam_g = lam[g]
            u_r = cb * (mu_c + v_a) - sb * lam_g      # radial flow on the blade
            ut = (cb * xa[g] + mu * spsi) + vd_pts[g] + vp_a * u_r - sb * w_a
            up = wd_pts[g] + cb * lam_g + wp_a * u_r + sb * (v_a + mu_c)
            # section pitch rate: control, elastic torsion, kinematic sin bp + cos bp w'
            thd = pr * (ctl_a[g] * thd_ctrl + phid_pts[g] + cb * wp_a + sb)
            # reversed, the 3/4 chord is the elastic axis: no U_P shift there and no pitch
            # damping (rf_vanish); the noncirculatory lift stays
            rfw_ut = airfoil.reverse_flow_weight(ut)   # computed always: a select, not a branch
            rfw = rfw_ut if vanish else 1.0 + 0.0 * ut
            ut_buf[g] = ut
            up_buf[g] = up - hc_a[g] * (thd * rfw)    # three-quarter-chord normal velocity
            thd_buf[g] = thd
            rfw_buf[g] = rfw
        for g in range(Na if aero else 0):
            ut, up, thd, rfw = ut_buf[g], up_buf[g], thd_buf[g], rfw_buf[g]
            ut2, up2 = ut * ut, up * up
            u2 = ut2 + up2
            speed = _sqrt(u2) if rf else ut
            if section is None:
                # the plain section (Model.plain_section), the study's:
                # C_l U^2 = (a/2) sin(2 alpha) U^2, alpha = theta - atan2(U_P, U_T)
                cl = m.half_a * (s2a[g] * (ut2 - up2) - 2.0 * c2a[g] * ut * up) / u2
                ks = ka_a[g] * speed
                f2 = -ks * (cl * up + m.cd * ut)           # in plane, toward the leading edge
                f3 = ks * (cl * ut - m.cd * up)            # normal to the blade, up
                moment = km_a[g] * u2
            else:
                th_a = ctl_a[g] * th_ctrl + pre_a[g] + phi_pts[g]
                f2, f3, moment = _section_loads(sk, tl_a, kcm_a, section, g, th_a, s2a[g],
                                                c2a[g], ut, up, u2, speed, ka_a[g], km_a[g])
            # noncirculatory lift normal to the chord, pitch damping about the 1/4 chord
            nc = ut * thd
            lift_nc = knc_a[g] * nc
            f2 = f2 - lift_nc * s1a[g]
            f3 = f3 + lift_nc * c1a[g]
            moment = moment - kpd_a[g] * (nc * rfw)
            f3_pts[g] = f3
            f2_pts[g] = f2
            mom_buf[g] = moment
            lw[g] = ltw * f3 * wa[g]
        if m.has_moment and aero:
            for g in range(Na):
                fl[o_fm + g] = mom_buf[g]
        if want_sections and aero:
            sec = sections[q]
            for g in range(Na):
                sec[0, g], sec[1, g] = f2_pts[g], f3_pts[g]
                sec[2, g], sec[3, g] = vp_pts[g], wp_pts[g]
                sec[4, g], sec[5, g], sec[6, g] = v_pts[g], w_pts[g], lam[g]
                sec[7, g], sec[8, g] = ut_buf[g], up_buf[g]
                sec[9, g] = ctl_a[g] * th_ctrl + pre_a[g] + phi_pts[g]
                sec[10, g] = phi_pts[g]
        # modal forces: linear part + nonlinear fields projected + pitch inertia + precone
        # over the nonzero column ranges of each mode's row only (a flap mode sees no lag
        # fields, ...), in four partial sums (k = lo, lo + 1, lo + 2, lo + 3 mod 4 in each
        # range) in registers: one chain of dependent multiply-adds would wait on each
        # addition in turn. Two modes of one kind have the same ranges (pt_pair): their rows
        # go through together, eight chains sharing the loads of the fields, each mode's sums
        # in the same order as alone.
        i = 0
        while i < n:
            pair = i + 1 < n and pt_pair[i]
            a0, a1, a2, a3 = zero, zero, zero, zero
            b0, b1, b2, b3 = zero, zero, zero, zero
            for r in range(pt_spans.shape[1]):
                lo, hi = pt_spans[i, r, 0], pt_spans[i, r, 1]
                prow, frow = PT[i, lo:hi], fl[lo:hi]      # 1-D views indexed from 0
                k, kn = 0, hi - lo
                if pair:
                    qrow = PT[i + 1, lo:hi]
                    while k + 4 <= kn:
                        f0, f1, f2, f3 = frow[k], frow[k + 1], frow[k + 2], frow[k + 3]
                        a0 = _mac(a0, prow[k], f0)
                        a1 = _mac(a1, prow[k + 1], f1)
                        a2 = _mac(a2, prow[k + 2], f2)
                        a3 = _mac(a3, prow[k + 3], f3)
                        b0 = _mac(b0, qrow[k], f0)
                        b1 = _mac(b1, qrow[k + 1], f1)
                        b2 = _mac(b2, qrow[k + 2], f2)
                        b3 = _mac(b3, qrow[k + 3], f3)
                        k += 4
                    while k < kn:
                        a0 = _mac(a0, prow[k], frow[k])
                        b0 = _mac(b0, qrow[k], frow[k])
                        k += 1
                else:
                    while k + 4 <= kn:
                        a0 = _mac(a0, prow[k], frow[k])
                        a1 = _mac(a1, prow[k + 1], frow[k + 1])
                        a2 = _mac(a2, prow[k + 2], frow[k + 2])
                        a3 = _mac(a3, prow[k + 3], frow[k + 3])
                        k += 4
                    while k < kn:
                        a0 = _mac(a0, prow[k], frow[k])
                        k += 1
            force = f[m.nS + i] + ((a0 + a1) + (a2 + a3)) + cyc * c_theta[i] + force0[i]
            qdd[i] = force * minv[i]
            if pair:
                force = (f[m.nS + i + 1] + ((b0 + b1) + (b2 + b3)) + cyc * c_theta[i + 1]
                         + force0[i + 1])
                qdd[i + 1] = force * minv[i + 1]
            i += 2 if pair else 1
        if want_sections:
            sec = sections[q]
            for i in range(n):
                sec[11, i] = qdd[i]
        if want_dx:
            for i in range(n):
                dx[xo + i] = x[xo + n + i]
                dx[xo + n + i] = qdd[i]
            if nw > 0:
                add_wake_forcing(w_G, nw, tab, lw[:Na], w.tau, dx[m.nbs:])
        if want_hub:
            # force summation: aerodynamic then inertial section loads (blade frame)
            t = w.hub
            for i in range(6):
                t[i] = zero
            for g in range(Na):
                g2, g3 = f2_pts[g], f3_pts[g]
                g1 = -(vp_pts[g] * g2 + wp_pts[g] * g3)
                _add_section_load(t, g1, g2, g3, xa[g], v_pts[g], w_pts[g], wa[g])
            for g in range(Ns):
                acc_w = zero
                acc_v = zero
                for i in range(n):
                    acc_w += qdd[i] * S_lin[i, m.o_w_s + g]
                    acc_v += qdd[i] * S_lin[i, m.o_v_s + g]
                xg = xs[g]
                v_g, w_g = f[m.o_v_s + g], f[m.o_w_s + g]
                vd_g, wd_g = vd_s[g], f[m.o_wd_s + g]
                a1 = -2.0 * vd_g * cb - xg * cb * cb + w_g * sb * cb
                a2 = acc_v + 2.0 * (-udot[g]) * cb - 2.0 * wd_g * sb - v_g
                a3 = acc_w + 2.0 * vd_g * sb - w_g * sb * sb + xg * sb * cb
                _add_section_load(t, -a1, -a2, -a3, xg, v_g, w_g, wm_s[g])
            # blade frame -> shaft axes
            for s in range(2):
                v1, v2, v3 = t[3 * s], t[3 * s + 1], t[3 * s + 2]
                rad = v1 * cb - v3 * sb
                tot[3 * s] += rad * cpsi - v2 * spsi
                tot[3 * s + 1] += rad * spsi + v2 * cpsi
                tot[3 * s + 2] += v1 * sb + v3 * cb
    if want_dx and nw > 0:
        # wake: d z / d psi = tau - kinv V L^-1 z, V_T on the first state
        z = x[m.nbs:]
        lam_m = m.cm * z[0]
        if m.frozen_mass_flow:
            # perturbations hold V, V_T and X at the orbit's (the real part's) values
            lam_m = m.cm * z[0].real + 0.0 * z[0]
        lam = lam_f + lam_m
        vt = np.sqrt(mu * mu + lam * lam + VT_EPS2)
        v = (mu * mu + lam * (lam + lam_m)) / vt
        X = mu / (vt + lam + 1e-12)
        lz = w.lz
        _inverse_influence(m.inv, X, z, lz, w.inv)
        for j in range(nw):
            dx[m.nbs + j] = dx[m.nbs + j] - v * w_kinv[j] * lz[j]
        if m.frozen_mass_flow:
            dx[m.nbs] -= w_kinv[0] * (vt - v) * lz[0].real    # perturbations: V, not V_T
        else:
            dx[m.nbs] -= w_kinv[0] * (vt - v) * lz[0]
    if want_hub:
        c = m.load_coef
        hub[0] = c * tot[2]       # CT = fz
        hub[1] = c * tot[0]       # CH = fx
        hub[2] = c * tot[1]       # CY = fy
        hub[3] = -c * tot[5]      # CQ = -mz
        hub[4] = c * tot[3]       # CMx
        hub[5] = c * tot[4]       # CMy


@_jit_flat
def add_wake_forcing(w_G, nw, tab, lw, tau, out):
    """out += [K]^-1 tau / 2 of one blade: tau_j = table_j sum_g lw_g G[g, j], lw the normal
    load Lbar times the quadrature weight at the aerodynamic points, ``tab`` the blade's
    harmonics row (factors 1/(2 pi), 1/pi and [K]^-1 / 2 are folded into ``w_G`` (Na, nw);
    nw the wake states)."""
    for j in range(nw):
        tau[j] = 0.0 * tau[j]
    _add_rows(tau[:nw], w_G, lw, lw.shape[0])
    for j in range(nw):
        out[j] += tab[j] * tau[j]


@_jit_flat
def _apply_block(Q, nbs, nw, n_cos, mbt, mwt, x, y, zero):
    """y = blockdiag(mb per blade, mw) x, given the transposes ``mbt`` (2n, 2n), ``mwt``:
    column by column (each y_i summed in the order of j, as a dot product would, but the sums
    of all i advance together instead of one long dependent chain per row). Q blades of nbs /
    Q states each, nw wake states (n_cos cosine states, then sine states)."""
    n2 = mbt.shape[0]
    # through 1-D views indexed from 0 (an index of a range from 0 is never negative: no
    # wraparound test per access, and the loops vectorize)
    for q in range(Q):
        xq, yq = x[q * n2:(q + 1) * n2], y[q * n2:(q + 1) * n2]
        for i in range(n2):
            yq[i] = zero
        _add_rows(yq, mbt, xq, n2)
    # the wake's operator is block diagonal, cosine states then sine states (Lc, Ls): the
    # zero blocks are skipped (Pitt-Peters, n_cos = 0: one block)
    xw, yw = x[nbs:nbs + nw], y[nbs:nbs + nw]
    for i in range(nw):
        yw[i] = zero
    for blk in range(2):
        lo, hi = (n_cos, nw) if blk else (0, n_cos)
        xb, yb = xw[lo:hi], yw[lo:hi]
        _add_rows(yb, mwt[lo:hi, lo:hi], xb, hi - lo)


@_jit_flat
def _all_finite(x):
    for i in range(x.shape[0]):
        if not (np.isfinite(x[i].real) and np.isfinite(x[i].imag)):
            return False
    return True


@_jit
def run_batch(m, section, b0, b1, n_steps, h, psi0, x0, u, mu, held, aw, ew, wake_per_member, out,
              record, loads, what, sections):
    """Members b0..b1-1 of a batch: evaluated at one azimuth each (``n_steps`` < 0), or
    integrated by Lawson-RK4 over ``n_steps`` steps of h with the controls held. One driver
    for both, so that a dtype compiles one driver and one ``rotor_eval``.

    Evaluation: ``what`` as for :func:`rotor_eval`; state derivatives into ``out[0]`` (B,
    nstate) (with EVAL_DX), hub loads into ``loads`` (B, 6) (with EVAL_HUB), section
    quantities into ``sections`` (B, Q, 12, max(Na, n)) (with EVAL_SECTIONS; else any
    (1, 1, 12, 1) array). h, aw, ew, wake_per_member and record are not used.

    Integration (``what`` EVAL_HUB or 0: with EVAL_HUB the mean hub loads):

    With E = exp(A h / 2), N(psi, y) = rhs(psi, y) - A y: k1 = N(psi, y),
    k2 = N(psi + h/2, E y + h/2 E k1), k3 = N(psi + h/2, E y + h/2 k2),
    k4 = N(psi + h, E^2 y + h E k3), y+ = E^2 y + h/6 (E (E k1 + 2 (k2 + k3)) + k4): five
    products with E a step (E y, E k1, E^2 y, E k3, E (...)).
    The members advance in lockstep, stage by stage (each from its own inputs only, so a
    member's result does not depend on the others; complex-step directions then meet the
    shared real-part work of the wake in turn). ``out`` (n_steps + 1, B, nstate) if
    ``record`` else (1, B, nstate); ``loads`` (B, 6): with ``want_loads`` the hub loads
    averaged over the samples 0..n_steps-1 (each step's first stage). aw, ew: the wake's A
    and E transposed, (1, nw, nw) shared or (B, nw, nw) with ``wake_per_member``. A member
    whose state turns non-finite is NaN from there on.
    """
    w = make_work(m, x0)
    if n_steps < 0:
        want_sections = (what & EVAL_SECTIONS) != 0
        for b in range(b0, b1):
            sec = sections[b] if want_sections else w.no_sections
            rotor_eval(m, section, psi0[b], x0[b], u[b], mu[b], held[b], out[0, b], what, sec,
                       w)
            if (what & EVAL_HUB) != 0:
                for i in range(6):
                    loads[b, i] = w.hub[i]
        return
    want_loads = (what & EVAL_HUB) != 0
    nb, N = b1 - b0, m.nstate
    dt = x0.dtype
    cur = np.empty((nb, N), dt)
    ks = np.empty((4, nb, N), dt)                 # k1 (held as E k1), k2, k3, k4
    y, ex, e2x, t1 = (np.empty((nb, N), dt), np.empty((nb, N), dt), np.empty((nb, N), dt),
                      np.empty((nb, N), dt))
    lsum = np.zeros((nb, 6), dt)
    dead = np.zeros(nb, np.bool_)
    zero = w.zero[0]
    Q, nbs, nw, n_cos = m.Q, m.nbs, m.nw, m.n_cos
    at = w.t1
    for j in range(nb):
        b = b0 + j
        for i in range(N):
            cur[j, i] = x0[b, i]
            out[0, b, i] = x0[b, i]
        dead[j] = not _all_finite(cur[j])
    for s in range(n_steps):
        slot = s + 1 if record else 0
        for st in range(4):
            # the stages' azimuths psi, psi + h/2, psi + h/2, psi + h
            dpsi = 0.0 if st == 0 else (h if st == 3 else 0.5 * h)
            hub_here = want_loads and st == 0
            what = EVAL_DX | EVAL_AERO | (EVAL_HUB if hub_here else 0)
            for j in range(nb):
                b = b0 + j
                if dead[j]:
                    if st == 3:
                        for i in range(N):
                            out[slot, b, i] = np.nan
                        for i in range(6):
                            lsum[j, i] = np.nan
                    continue
                awb, ewb = (aw[b], ew[b]) if wake_per_member else (aw[0], ew[0])
                # the member's rows as 1-D views (indexed from 0: the loops vectorize)
                cj, yj, exj, e2j, t1j = cur[j], y[j], ex[j], e2x[j], t1[j]
                ys = cj if st == 0 else yj
                k = ks[st, j]
                # k = N(psi, ys) = rhs(psi, ys) - A ys: the part integrated explicitly (one
                # call site of rotor_eval, so that it is compiled once per dtype)
                rotor_eval(m, section, psi0[b] + s * h + dpsi, ys, u[b], mu[b], held[b], k,
                           what, w.no_sections, w)
                _apply_block(Q, nbs, nw, n_cos, m.A0T, awb, ys, at, zero)
                for i in range(N):
                    k[i] -= at[i]
                if st == 0:
                    if want_loads:
                        for i in range(6):
                            lsum[j, i] += w.hub[i]
                    # E (y + h/2 k1) = E y + h/2 E k1; k1 is needed from here on only as E k1
                    _apply_block(Q, nbs, nw, n_cos, m.E0T, ewb, cj, exj, zero)
                    _apply_block(Q, nbs, nw, n_cos, m.E0T, ewb, k, t1j, zero)
                    for i in range(N):
                        k[i] = t1j[i]
                        yj[i] = exj[i] + 0.5 * h * t1j[i]
                elif st == 1:
                    for i in range(N):
                        yj[i] = exj[i] + 0.5 * h * k[i]
                elif st == 2:
                    _apply_block(Q, nbs, nw, n_cos, m.E0T, ewb, exj, e2j, zero)
                    _apply_block(Q, nbs, nw, n_cos, m.E0T, ewb, k, t1j, zero)
                    for i in range(N):
                        yj[i] = e2j[i] + h * t1j[i]
                else:
                    k1, k2, k3 = ks[0, j], ks[1, j], ks[2, j]
                    for i in range(N):
                        t1j[i] = k1[i] + 2.0 * (k2[i] + k3[i])          # k1 holds E k1
                    _apply_block(Q, nbs, nw, n_cos, m.E0T, ewb, t1j, yj, zero)
                    oj = out[slot, b]
                    for i in range(N):
                        cj[i] = e2j[i] + (h / 6.0) * (yj[i] + k[i])
                        oj[i] = cj[i]
                    dead[j] = not _all_finite(cj)
    if want_loads:
        for j in range(nb):
            for i in range(6):
                loads[b0 + j, i] = lsum[j, i] / n_steps


def model_of(sysm: Any) -> Model:
    """The :class:`Model` of a rotor system (arrays shared, not copied)."""
    from rotor_gym.model.wake.inflow import PetersHeInflow, PittPetersInflow

    b, sl, wake, rc = sysm.blade, sysm.field_columns, sysm.wake, sysm.config.rotor
    c = b.chord_a                                   # c / c0 at the aerodynamic points
    def f64(a, dtype=float):
        # writable C-ordered copies, so that every rotor has the same numba types (a
        # read-only array would compile a second specialization)
        return np.array(a, dtype=dtype, order="C")

    nw = wake.n_states
    z2, z3 = np.zeros((1, 1)), np.zeros((1, 1, 1))
    arr = dict(w_phi=z2, w_G=z2)
    wake_v = np.zeros((3, 1))
    tabs = dict(cheb_c=z3, cheb_s=z3, map_c=z2, map_s=z2)
    ints = dict(n_cos=0, kc=0, ks=0, rank_c=0, rank_s=0, max_r=0)
    x_max, cm = 1.0, 0.0
    if isinstance(wake, PittPetersInflow):
        arr.update(w_phi=f64(wake._radial), w_G=f64(wake._radial_t * (wake.minv / np.pi)))
        wake_v = np.stack([[0.0, 1.0, 1.0], [0.0, 1.0, 0.0], wake.minv])
        ints["max_r"], cm = 1, 1.0
    elif isinstance(wake, PetersHeInflow):
        inv = wake.inverse
        arr.update(w_phi=f64(wake.phi_a), w_G=f64(wake.phi_t))
        wake_v = np.stack([wake.r_idx, wake.is_sine, wake.kinv]).astype(float)
        tabs.update(cheb_c=f64(inv.basis_c.transpose(0, 2, 1)),
                   cheb_s=f64(inv.basis_s.transpose(0, 2, 1)) if inv.rank_s else z3,
                   map_c=f64(inv.map_c), map_s=f64(inv.map_s) if inv.rank_s else z2)
        ints.update(n_cos=inv.n_cos, kc=inv.degree_c + 1, ks=inv.degree_s + 1,
                    rank_c=inv.rank_c, rank_s=inv.rank_s, max_r=int(wake.r_idx.max()))
        x_max, cm = inv.x_max, np.sqrt(3.0)
    offsets = {f"o_{k}": sl[k].start for k in (
        "w_s", "wp_s", "v_s", "vp_s", "phi_s", "kw", "kv", "phi_b", "wd_s", "vd_s", "wpd_s",
        "vpd_s", "w_a", "wp_a", "v_a", "vp_a", "phi_a", "wd_a", "vd_a", "phid_a")}
    f = sysm.ifactor
    a0 = f64(f.a_blade.T) if f is not None else np.zeros((2 * sysm.n_modes,) * 2)
    e0 = f64(f.e_blade.T) if f is not None else a0
    kind = WAKE_KINDS[wake.name]
    plain = sysm.section is None and rc.tip_loss == "none" and rc.compressibility == "none"
    tables = InverseTables(wake_kind=kind, nw=nw, n_cos=ints["n_cos"], kc=ints["kc"],
                           ks=ints["ks"], rank_c=ints["rank_c"], rank_s=ints["rank_s"],
                           x_max=float(x_max), **tabs)
    pt_spans = _row_spans(sysm.field_projection.T)
    return Model(
        Q=sysm.n_blades, n=sysm.n_modes, nbs=sysm.n_blade_states, nstate=sysm.n_states,
        ncols=sysm.state_matrix.shape[1], nS=sysm.field_matrix.shape[1], Ns=b.quad_s.x.size,
        Nb=b.b_x.size, Na=b.quad_a.x.size, nfields=sysm.field_projection.shape[0], nw=nw,
        wake_kind=kind, **ints, shared_angles=bool(sysm.shared_angles),
        reverse_flow=bool(rc.reverse_flow), has_moment=bool(sysm.moment_field),
        has_torsion=b.n_torsion > 0, pitch_rate=bool(sysm.pitch_rate),
        frozen_mass_flow=sysm.config.wake.perturbation_mass_flow == "frozen", **offsets,
        cb=float(np.cos(rc.precone)), sb=float(np.sin(rc.precone)),
        half_a=0.5 * rc.lift_slope, cd=float(rc.drag_coefficient),
        load_to_wake=float(sysm.load_to_wake),
        load_coef=float(sysm.load_coef), x_max=float(x_max), cm=float(cm),
        S_lin=f64(sysm.state_matrix), PT=f64(sysm.field_projection.T),
        run_s=f64(sysm.running_integral),
        pts_s=_rows(S_ROWS, {S_W: b.quad_s.w, S_X: b.quad_s.x, S_PRE: b.twist_s,
                             S_CTL: b.control_s, S_MASS: b.mass_s,
                             S_WM: b.mass_s * b.quad_s.w, S_TW: np.sin(b.twist_s),
                             S_TW + 1: np.cos(b.twist_s)}),
        pts_b=_rows(B_ROWS, {B_X: b.b_x, B_PRE: b.twist_b, B_CTL: b.control_b,
                             B_TW: np.sin(b.twist_b), B_TW + 1: np.cos(b.twist_b)}),
        pts_a=_rows(A_ROWS, {A_W: b.quad_a.w, A_X: b.quad_a.x, A_PRE: b.twist_a,
                             A_CTL: b.control_a, A_KA: sysm.k_aero * c,
                             A_KM: sysm.k_moment * c * c, A_HC: sysm.half_chord * c,
                             A_KNC: sysm.k_lift_nc * c * c,
                             A_KPD: sysm.k_pitch_damping * c * c * c,
                             A_TW: np.sin(b.twist_a), A_TW + 1: np.cos(b.twist_a),
                             A_TL: airfoil.tip_loss_arrays(rc, b.quad_a.x),
                             A_KCM: sysm.k_aero * rc.chord * c * c}),
        modal=_rows(3, {MODAL_CTHETA: sysm.c_theta, MODAL_MINV: sysm.minv,
                        MODAL_FORCE0: np.broadcast_to(sysm.force0, (sysm.n_modes,))}),
        blade_psi=f64(sysm.blade_psi), wake_v=f64(wake_v), **arr, inv=tables, A0T=a0, E0T=e0,
        spans=_row_spans(sysm.state_matrix, np.uint64),
        pt_spans=pt_spans, pt_pair=_equal_to_next(pt_spans),
        airfoil_kind=airfoil.AIRFOIL_KINDS["linear" if sysm.section is None else "table"],
        plain_section=plain,
        tip_loss_kind=airfoil.TIP_LOSS_KINDS[rc.tip_loss],
        prandtl_glauert=rc.compressibility == "prandtl-glauert",
        rf_vanish=rc.reverse_flow_pitch_rate == "vanish", tip_mach=float(rc.tip_mach),
        section=None if plain else (
            *(f64(v, v.dtype) for v in (airfoil.placeholder_arrays() if sysm.section is None
                                        else sysm.section.arrays()).values()),
            sysm.section is None or sysm.section.shared_alpha))


def _rows(k: int, rows: dict) -> np.ndarray:
    """A (k, G) table from its rows by index (every row of one length G)."""
    vals = [np.asarray(v, dtype=float) for v in rows.values()]
    out = np.zeros((k, vals[0].size))
    for i, v in zip(rows, vals):
        out[i] = v
    return out


def _row_spans(mat: np.ndarray, dtype: type = np.int64) -> np.ndarray:
    """Column ranges [lo, hi) holding the nonzeros of each row, (rows, K, 2) padded with empty
    ranges: the sparsity of the state matrix (an identity, not an approximation). With
    ``dtype`` np.uint64 an index in such a range cannot be negative, so the compiled loop over
    it has no wraparound test per element, and vectorizes."""
    mat = np.asarray(mat)
    rows, cols = mat.shape
    # +1 where a run of nonzeros starts, -1 one past where it ends (row-major, so each row's
    # starts and ends come in column order and pair up)
    edge = np.diff(np.pad((mat != 0.0).astype(np.int8), ((0, 0), (1, 1))), axis=1)
    r_lo, c_lo = np.nonzero(edge == 1)
    c_hi = np.nonzero(edge == -1)[1]
    count = np.bincount(r_lo, minlength=rows)
    out = np.zeros((rows, max(1, int(count.max(initial=0))), 2), dtype=dtype)
    slot = np.arange(r_lo.size) - np.repeat(np.cumsum(count) - count, count)
    out[r_lo, slot, 0] = c_lo
    out[r_lo, slot, 1] = c_hi
    return out


def _equal_to_next(spans: np.ndarray) -> np.ndarray:
    """(rows,) bool: row i + 1 of ``spans`` (rows, K, 2) equals row i (the last row: False)."""
    out = np.zeros(spans.shape[0], np.bool_)
    out[:-1] = np.all(spans[1:] == spans[:-1], axis=(1, 2))
    return out
