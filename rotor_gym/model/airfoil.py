"""Section aerodynamics of real airfoils: C81 tables, Viterna-Corrigan post-stall, a C1
interpolant for complex-step derivatives, compressibility and tip loss.

The section model is chosen by ``rotor.airfoil`` (rotor_gym.config):

- ``"linear"``: the study's section, C_l = a sin(alpha) cos(alpha), constant C_d0 and C_m0;
  evaluated in closed form inside ``rotor_gym.model.equations.rotor_eval`` (no table). With
  ``rotor.compressibility = "prandtl-glauert"`` its lift is divided by sqrt(1 - M^2).
- ``"linear-stall"``: the same lift up to the stall angle alpha_s (``rotor.stall_angle``),
  C_d0 below it, then Viterna and Corrigan's flat-plate post-stall model (NASA CP-2230, 1982)
  up to 90 deg, mirrored to -180..180 deg for a symmetric section (C_l odd in alpha and in
  alpha -> 180 deg - alpha, C_d even); C_m = C_m0 everywhere. Sampled into a table
  (:func:`linear_stall_table`) and evaluated by the table path below.
- a path: a C81 table (:func:`read_c81`), C_l, C_d and C_m against angle of attack over
  -180..180 deg and Mach number.

Angles of attack are in rad here (C81 files hold degrees), alpha = theta - atan2(U_P, U_T)
with the section pitch theta and the section velocities U_T, U_P by Omega R; the section Mach
number is ``rotor.tip_mach`` |U|.

The interpolant (:class:`SectionTable`, evaluated by :func:`table_coefficient`): in alpha, a
cubic Hermite with Fritsch-Carlson (PCHIP) slopes, periodic across -180 / 180 deg, so it is
C1 and does not overshoot a stall peak; in Mach, a cubic Hermite through the columns with
three-point slopes (central inside, one-sided at the first and last column), extrapolated
linearly with the end slope beyond them, so it is C1 there too. Each cell is a polynomial in
alpha and M, so the complex step of trim's Jacobian and of the Floquet matrix differentiates
it exactly (the interval is chosen from the real parts).

Tip loss (``rotor.tip_loss``): ``"b-factor"``, no lift outboard of r = B
(``rotor.tip_loss_factor``); ``"prandtl"``, lift times F = (2/pi) arccos(exp(-f)),
f = (Q/2)(1 - r) / (r |sin phi|), sin phi = U_P / |U| the local inflow angle. Drag is kept.

The compiled functions here read their arrays from the rotor's ``Model`` tuple
(``rotor_gym.model.equations.model_of`` packs :meth:`SectionTable.arrays` into it).
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, types
from numba.extending import overload

from rotor_gym.c81_format import COEFFICIENTS, AirfoilTable
from rotor_gym.config import AirfoilError, RotorConfig, c81_table, check_section_mach
from rotor_gym.numba_setup import prepare_numba

__all__ = ["AirfoilError", "SectionTable", "read_c81", "viterna_corrigan",
           "linear_stall_table", "section_table", "placeholder_arrays", "table_coefficient",
           "table_coefficients", "tip_loss_arrays", "tip_loss_factor", "prandtl_glauert_factor",
           "reverse_flow_weight", "angle_of_attack", "AIRFOIL_KINDS", "TIP_LOSS_KINDS",
           "COEFFICIENTS", "REVERSE_FLOW_BAND"]

#: The compiled section paths: the closed-form linear section, or a table.
AIRFOIL_KINDS = {"linear": 0, "table": 1}
TIP_LOSS_KINDS = {"none": 0, "b-factor": 1, "prandtl": 2}
#: Half-width in U_T (by Omega R) of the C1 step that turns the three-quarter-chord U_P shift
#: and the pitch damping off in reverse flow (``rotor.reverse_flow_pitch_rate = "vanish"``).
REVERSE_FLOW_BAND = 0.01
_PG_MACH_CAP2 = 0.95 ** 2          # the Prandtl-Glauert factor holds M at or below 0.95
_BUCKETS = 2048                    # angle buckets of the cell search
_PRANDTL_F_MAX = 50.0              # f beyond this: F = 1 to 1e-22

# the same compilation flags as rotor_gym.model.equations (fused multiply-adds only, no
# reference counting: these functions neither allocate nor keep arrays)
_FASTMATH = {"contract"}
_CACHE = prepare_numba().enabled          # the cache rotor_gym.numba_setup chose
_jit_flat = njit(cache=_CACHE, nogil=True, fastmath=_FASTMATH, _nrt=False)
_jit = njit(cache=_CACHE, nogil=True, fastmath=_FASTMATH)
# the per-point helpers are inlined into their callers (numba IR inlining): as calls they cost
# more than their arithmetic
_jit_inline = njit(cache=_CACHE, nogil=True, fastmath=_FASTMATH, _nrt=False, inline="always")
_OVERLOAD = {"cache": _CACHE, "nogil": True, "fastmath": _FASTMATH, "_nrt": False}


# --------------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------------


def _pchip_periodic(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes dy/dx of the columns of ``y`` (n, K) on the ascending grid ``x``
    (n,) spanning one period [-pi, pi] with y[0] = y[-1]: the end slopes use the neighbours
    across the period, so the interpolant is C1 through -180 / 180 deg."""
    n = x.size
    h = np.diff(x)                                       # (n - 1,)
    delta = np.diff(y, axis=0) / h[:, None]              # (n - 1, K)
    # neighbours of node k: interval k - 1 (left) and k (right); node 0 and n - 1 share the
    # last interval on the left and the first on the right
    hl = np.concatenate([h[-1:], h])                     # (n,)
    hr = np.concatenate([h, h[:1]])
    dl = np.concatenate([delta[-1:], delta], axis=0)
    dr = np.concatenate([delta, delta[:1]], axis=0)
    w1 = (2.0 * hr + hl)[:, None]
    w2 = (hr + 2.0 * hl)[:, None]
    same = dl * dr > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(same, (w1 + w2) / (w1 / dl + w2 / dr), 0.0)
    assert d.shape == (n, y.shape[1])
    return d


@dataclass(frozen=True, eq=False)
class SectionTable(AirfoilTable):
    """An airfoil section as tables of C_l, C_d and C_m (the fields of
    :class:`rotor_gym.c81_format.AirfoilTable`) with its C1 interpolant."""

    @functools.cached_property
    def _packed(self) -> dict[str, np.ndarray]:
        na = max(a.size for a in self.alpha)
        nm = max(m.size for m in self.mach)
        alpha = np.full((3, na), np.inf)
        mach = np.full((3, nm), np.inf)
        val = np.zeros((3, na, nm))
        slope = np.zeros((3, na, nm))
        for k in range(3):
            a, m, v = self.alpha[k], self.mach[k], self.values[k]
            alpha[k, :a.size], mach[k, :m.size] = a, m
            val[k, :a.size, :m.size] = v
            slope[k, :a.size, :m.size] = _pchip_periodic(a, v)
        # bucket b of width 2 pi / NB starts at or after node af_bucket[k, b]: the cell of an
        # angle is found by a short walk instead of a bisection
        nb = _BUCKETS
        bucket = np.zeros((3, nb), np.int64)
        starts = -np.pi + 2.0 * np.pi * np.arange(nb) / nb
        for k in range(3):
            a = self.alpha[k]
            bucket[k] = np.clip(np.searchsorted(a, starts, side="right") - 1, 0, a.size - 2)
        return {"af_alpha": alpha, "af_na": np.array([a.size for a in self.alpha], np.int64),
                "af_mach": mach, "af_nm": np.array([m.size for m in self.mach], np.int64),
                "af_val": val, "af_da": slope, "af_bucket": bucket}

    @property
    def shared_alpha(self) -> bool:
        """True when C_l, C_d and C_m share one angle-of-attack grid (one cell search)."""
        return all(a.size == self.alpha[0].size and np.array_equal(a, self.alpha[0])
                   for a in self.alpha)

    def arrays(self) -> dict[str, np.ndarray]:
        """The interpolant's precomputed arrays, as the Model tuple holds them: ``af_alpha``
        (3, NA) grids padded with inf, ``af_na`` (3,) their lengths, ``af_mach`` (3, NM),
        ``af_nm`` (3,), ``af_val`` (3, NA, NM) the values and ``af_da`` (3, NA, NM) their
        alpha slopes (per rad)."""
        return self._packed

    def evaluate(self, alpha: Any, mach: Any = 0.0) -> np.ndarray:
        """C_l, C_d, C_m at angles of attack ``alpha`` (rad, any real value: taken modulo
        2 pi) and Mach numbers ``mach``, broadcast together; real or complex (complex step).
        Returns an array of shape (3,) + the broadcast shape, by the compiled interpolant."""
        a, m = np.broadcast_arrays(np.asarray(alpha), np.asarray(mach))
        dt = np.complex128 if np.iscomplexobj(a) or np.iscomplexobj(m) else np.float64
        a = np.ascontiguousarray(a, dtype=dt).reshape(-1)
        m = np.ascontiguousarray(m, dtype=dt).reshape(-1)
        out = np.zeros((3, a.size), dtype=dt)
        p = self.arrays()
        _evaluate_many(p["af_alpha"], p["af_na"], p["af_mach"], p["af_nm"], p["af_val"],
                       p["af_da"], p["af_bucket"], a, m, out)
        return out.reshape((3,) + np.broadcast(np.asarray(alpha), np.asarray(mach)).shape)


def placeholder_arrays() -> dict[str, np.ndarray]:
    """The Model's table arrays of a rotor without a table (the linear section): one cell,
    never read."""
    return {"af_alpha": np.array([[-np.pi, np.pi]] * 3), "af_na": np.full(3, 2, np.int64),
            "af_mach": np.zeros((3, 1)), "af_nm": np.ones(3, np.int64),
            "af_val": np.zeros((3, 2, 1)), "af_da": np.zeros((3, 2, 1)),
            "af_bucket": np.zeros((3, _BUCKETS), np.int64)}


def read_c81(path: str | os.PathLike) -> SectionTable:
    """Read a C81 airfoil table (:func:`rotor_gym.c81_format.read_c81_table`: the format,
    its checks and the errors naming the file, line and column) as a :class:`SectionTable`.

    Raises
    ------
    AirfoilError
        A missing, unreadable or malformed file (one line naming file, line and column).
    """
    return _section_of(c81_table(path))


@functools.lru_cache(maxsize=32)
def _section_of(table: AirfoilTable) -> SectionTable:
    """The interpolant of a (cached) file's table: one per table, its arrays packed once."""
    return SectionTable(name=table.name, source=table.source, alpha=table.alpha,
                        mach=table.mach, values=table.values)


# --------------------------------------------------------------------------------------------
# Viterna-Corrigan
# --------------------------------------------------------------------------------------------


def viterna_corrigan(alpha: Any, lift_slope: float, stall_angle: float, cd0: float,
                     cd_max: float) -> tuple[np.ndarray, np.ndarray]:
    """C_l and C_d of the linear section with Viterna-Corrigan post-stall, at ``alpha`` (rad).

    Below the stall angle alpha_s: C_l = (a/2) sin 2 alpha, C_d = C_d0. From alpha_s to 90 deg
    (Viterna and Corrigan, NASA CP-2230, 1982): C_l = A1 sin 2 alpha + A2 cos^2 alpha /
    sin alpha, C_d = B1 sin^2 alpha + B2 cos alpha, B1 = C_d,max, A1 = B1 / 2,
    A2 = (C_l,s - C_d,max sin alpha_s cos alpha_s) sin alpha_s / cos^2 alpha_s,
    B2 = (C_d,s - C_d,max sin^2 alpha_s) / cos alpha_s, with C_l,s and C_d,s the section's
    values at alpha_s (so both are continuous there). Beyond 90 deg and for negative angles by
    the symmetries of a symmetric section in reverse flow: C_l(pi - alpha) = -C_l(alpha),
    C_l(-alpha) = -C_l(alpha), C_d even in both. Any real alpha (taken modulo 2 pi); floats
    for a scalar alpha, arrays of its shape otherwise.
    """
    a = np.asarray(alpha, dtype=float)
    x = np.abs(np.mod(a + np.pi, 2.0 * np.pi) - np.pi)          # |alpha| in [0, pi]
    sign = np.sign(np.mod(a + np.pi, 2.0 * np.pi) - np.pi)
    fold = x > 0.5 * np.pi
    y = np.where(fold, np.pi - x, x)                             # in [0, pi/2]
    s_s, c_s = math.sin(stall_angle), math.cos(stall_angle)
    cl_s = 0.5 * lift_slope * math.sin(2.0 * stall_angle)
    a1, b1 = 0.5 * cd_max, cd_max
    a2 = (cl_s - cd_max * s_s * c_s) * s_s / c_s ** 2
    b2 = (cd0 - cd_max * s_s ** 2) / c_s
    post = y > stall_angle
    with np.errstate(divide="ignore", invalid="ignore"):
        cl_post = a1 * np.sin(2.0 * y) + a2 * np.cos(y) ** 2 / np.sin(y)
    cl = np.where(post, cl_post, 0.5 * lift_slope * np.sin(2.0 * y))
    cd = np.where(post, b1 * np.sin(y) ** 2 + b2 * np.cos(y), cd0)
    cl = np.where(fold, -cl, cl) * np.where(sign == 0.0, 1.0, sign)
    if a.ndim == 0:
        return float(cl), float(cd)
    return cl, np.asarray(cd, dtype=float)


def _alpha_grid(stall_angle: float, step_deg: float = 0.5) -> np.ndarray:
    """-180..180 deg every ``step_deg``, with the kinks (+-alpha_s, +-(180 deg - alpha_s),
    +-90 deg) as nodes and nodes 0.05 and 0.25 deg either side of them (the C1 interpolant
    rounds a kink within the cells beside it)."""
    base = np.radians(np.arange(-180.0, 180.0 + 1e-9, step_deg))
    kinks = np.array([stall_angle, np.pi - stall_angle, 0.5 * np.pi])
    near = (kinks[:, None] + np.radians([-0.25, -0.05, 0.0, 0.05, 0.25])).ravel()
    grid = np.unique(np.concatenate([base, near, -near]))
    keep = np.concatenate([[True], np.diff(grid) > 1e-6])      # no near-duplicate nodes
    return grid[keep]


def linear_stall_table(rc: RotorConfig) -> SectionTable:
    """The ``"linear-stall"`` section of a rotor as a table: :func:`viterna_corrigan` with the
    rotor's lift slope, C_d0, ``stall_angle`` and ``post_stall_drag`` sampled every 0.5 deg
    (and at and beside the kinks, :func:`_alpha_grid`), one Mach column (no
    compressibility), C_m = C_m0."""
    alpha = _alpha_grid(rc.effective_stall_angle)
    cl, cd = viterna_corrigan(alpha, rc.lift_slope, rc.effective_stall_angle,
                              rc.drag_coefficient, rc.effective_post_stall_drag)
    cl[0] = cl[-1] = 0.0                  # sin(2 pi) rounding: exactly periodic
    cm = np.full_like(alpha, rc.moment_coefficient)
    mach = np.zeros(1)
    src = (f"linear-stall: a = {rc.lift_slope:g}/rad, alpha_s = "
           f"{math.degrees(rc.effective_stall_angle):g} deg, C_d0 = {rc.drag_coefficient:g}, "
           f"C_d,max = {rc.effective_post_stall_drag:g}, C_m0 = {rc.moment_coefficient:g}")
    return SectionTable(name="linear-stall", source=src, alpha=(alpha, alpha, alpha),
                        mach=(mach, mach, mach),
                        values=(cl[:, None], cd[:, None], cm[:, None]))


def section_table(rc: RotorConfig, mu: float = 0.0) -> SectionTable | None:
    """The table of a rotor's section (None for the closed-form linear section), checked
    against the Mach range the rotor needs: tip_mach (1 + mu) must not pass the table's
    highest Mach column where it has more than one (refused naming the keys and the file)."""
    if rc.airfoil == "linear":
        return None
    if rc.airfoil == "linear-stall":
        return linear_stall_table(rc)
    check_section_mach(rc, mu)
    return read_c81(rc.airfoil)


# --------------------------------------------------------------------------------------------
# compiled evaluation (real and complex from the same source)
# --------------------------------------------------------------------------------------------


def _atan2(y, x):
    """atan2(y, x) (compiled: for complex arguments, to first order in the imaginary parts,
    exact for a complex step)."""
    return math.atan2(y, x)


@overload(_atan2, jit_options=_OVERLOAD, inline="always")
def _atan2_dispatch(y, x):
    if isinstance(y, types.Complex) or isinstance(x, types.Complex):
        def impl(y, x):
            yr, xr = y.real, x.real
            yi, xi = (y + 0j).imag, (x + 0j).imag
            r2 = xr * xr + yr * yr
            d = (xr * yi - yr * xi) / r2 if r2 > 0.0 else 0.0
            return complex(math.atan2(yr, xr), d)
        return impl

    def impl(y, x):
        return math.atan2(y, x)
    return impl


def _acos(x):
    """arccos(x) (compiled: complex arguments to first order in the imaginary part)."""
    return math.acos(x)


@overload(_acos, jit_options=_OVERLOAD, inline="always")
def _acos_dispatch(x):
    if isinstance(x, types.Complex):
        def impl(x):
            xr = x.real
            return complex(math.acos(xr), -x.imag / math.sqrt(1.0 - xr * xr))
        return impl

    def impl(x):
        return math.acos(x)
    return impl


@_jit_inline
def angle_of_attack(theta, up, ut):
    """alpha = theta - atan2(U_P, U_T), wrapped into [-pi, pi) by the real part."""
    a = theta - _atan2(up, ut)
    return a - (2.0 * math.pi) * math.floor((a.real + math.pi) / (2.0 * math.pi))


@_jit_inline
def _interval(grid, n, x):
    """i with grid[i] <= x < grid[i + 1], clamped to [0, n - 2] (bisection)."""
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@_jit_inline
def _alpha_cell(k, alpha, af_alpha, af_na, af_bucket):
    """The cell i of coefficient k's angle grid holding alpha (in [-pi, pi]; from its bucket,
    then a short walk) and the cubic Hermite basis there: (i, h, h00, h10, h01, h11)."""
    na = af_na[k]
    nb = af_bucket.shape[1]
    ar = alpha.real
    b = int((ar + math.pi) * (nb / (2.0 * math.pi)))
    b = min(max(b, 0), nb - 1)
    i = af_bucket[k, b]
    grid = af_alpha[k]
    while i < na - 2 and grid[i + 1] <= ar:
        i += 1
    while i > 0 and grid[i] > ar:
        i -= 1
    a0 = grid[i]
    h = grid[i + 1] - a0
    t = (alpha - a0) / h
    t2 = t * t
    t3 = t2 * t
    return i, h, 2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, 3.0 * t2 - 2.0 * t3, t3 - t2


@_jit_inline
def _column(val, da, k, i, c, h, h00, h10, h01, h11):
    """The alpha Hermite of column c of coefficient k in cell i."""
    return (h00 * val[k, i, c] + h10 * (h * da[k, i, c])
            + h01 * val[k, i + 1, c] + h11 * (h * da[k, i + 1, c]))


@_jit_inline
def _in_cell(k, i, h, h00, h10, h01, h11, mach, af_mach, af_nm, af_val, af_da):
    """Coefficient k in alpha cell i (basis given), interpolated in Mach: a cubic Hermite
    through the columns with three-point slopes (central inside, one-sided at the first and
    last column; the secant with two columns), extrapolated linearly with the end slope
    beyond the columns (C1 there)."""
    nm = af_nm[k]
    if nm == 1:
        return _column(af_val, af_da, k, i, 0, h, h00, h10, h01, h11)
    mg = af_mach[k]
    mr = mach.real
    j = _interval(mg, nm, mr)             # clamped to [0, nm - 2] beyond the columns
    v0 = _column(af_val, af_da, k, i, j, h, h00, h10, h01, h11)
    v1 = _column(af_val, af_da, k, i, j + 1, h, h00, h10, h01, h11)
    hm = mg[j + 1] - mg[j]
    if nm == 2:
        s0 = (v1 - v0) / hm
        s1 = s0
    else:
        vm, hl = v0, hm                   # column j - 1 (where j > 0) and its spacing
        vp, hr = v1, hm                   # column j + 2 (where j + 2 < nm)
        if j > 0:
            vm = _column(af_val, af_da, k, i, j - 1, h, h00, h10, h01, h11)
            hl = mg[j] - mg[j - 1]
        if j + 2 < nm:
            vp = _column(af_val, af_da, k, i, j + 2, h, h00, h10, h01, h11)
            hr = mg[j + 2] - mg[j + 1]
        if j > 0:                         # central three-point slope at node j
            s0 = (hl * hl * (v1 - v0) + hm * hm * (v0 - vm)) / (hl * hm * (hl + hm))
        else:                             # one-sided at the first column (nodes 0, 1, 2)
            s0 = (-(2.0 * hm + hr) / (hm * (hm + hr)) * v0 + (hm + hr) / (hm * hr) * v1
                  - hm / (hr * (hm + hr)) * vp)
        if j + 2 < nm:                    # central at node j + 1
            s1 = (hm * hm * (vp - v1) + hr * hr * (v1 - v0)) / (hm * hr * (hm + hr))
        else:                             # one-sided at the last column (nm - 3 .. nm - 1)
            s1 = ((2.0 * hm + hl) / (hm * (hm + hl)) * v1 - (hm + hl) / (hm * hl) * v0
                  + hm / (hl * (hm + hl)) * vm)
    if mr < mg[0]:                        # linear beyond the first column, its slope
        return v0 + s0 * (mach - mg[0])
    if mr > mg[nm - 1]:                   # and beyond the last
        return v1 + s1 * (mach - mg[nm - 1])
    u = (mach - mg[j]) / hm
    u2 = u * u
    u3 = u2 * u
    return ((2.0 * u3 - 3.0 * u2 + 1.0) * v0 + (u3 - 2.0 * u2 + u) * (hm * s0)
            + (3.0 * u2 - 2.0 * u3) * v1 + (u3 - u2) * (hm * s1))


@_jit_inline
def table_coefficient(k, alpha, mach, af_alpha, af_na, af_mach, af_nm, af_val, af_da,
                      af_bucket):
    """Coefficient k (0 C_l, 1 C_d, 2 C_m) at alpha (rad, in [-pi, pi]) and Mach number
    ``mach``: the C1 interpolant of the module docstring (real or complex arguments)."""
    i, h, h00, h10, h01, h11 = _alpha_cell(k, alpha, af_alpha, af_na, af_bucket)
    return _in_cell(k, i, h, h00, h10, h01, h11, mach, af_mach, af_nm, af_val, af_da)


@_jit_inline
def table_coefficients(af, alpha, mach):
    """(C_l, C_d, C_m) of a table at alpha (rad, in [-pi, pi]) and Mach; ``af`` = (af_alpha,
    af_na, af_mach, af_nm, af_val, af_da, af_bucket, af_shared) as the Model holds them (one
    cell search when the three coefficients share their angle grid, af_shared)."""
    a, na, mg, nm, val, da, bk, shared = af
    i, h, h00, h10, h01, h11 = _alpha_cell(0, alpha, a, na, bk)
    cl = _in_cell(0, i, h, h00, h10, h01, h11, mach, mg, nm, val, da)
    if not shared:
        i, h, h00, h10, h01, h11 = _alpha_cell(1, alpha, a, na, bk)
    cd = _in_cell(1, i, h, h00, h10, h01, h11, mach, mg, nm, val, da)
    if not shared:
        i, h, h00, h10, h01, h11 = _alpha_cell(2, alpha, a, na, bk)
    cm = _in_cell(2, i, h, h00, h10, h01, h11, mach, mg, nm, val, da)
    return cl, cd, cm


@_jit_flat
def _evaluate_many(af_alpha, af_na, af_mach, af_nm, af_val, af_da, af_bucket, alpha, mach,
                   out):
    for p in range(alpha.shape[0]):
        a = alpha[p] - (2.0 * math.pi) * math.floor((alpha[p].real + math.pi)
                                                    / (2.0 * math.pi))
        for k in range(3):
            out[k, p] = table_coefficient(k, a, mach[p], af_alpha, af_na, af_mach, af_nm,
                                          af_val, af_da, af_bucket)


@_jit_inline
def prandtl_glauert_factor(tip_mach, u2):
    """1 / sqrt(1 - M^2), M^2 = tip_mach^2 |U|^2 held at or below 0.95^2."""
    m2 = (tip_mach * tip_mach) * u2
    if m2.real > _PG_MACH_CAP2:
        m2 = _PG_MACH_CAP2 + 0.0 * m2
    return 1.0 / np.sqrt(1.0 - m2)


@_jit_inline
def tip_loss_factor(kind, tl_a, g, up, u2):
    """The lift factor of point g: B factor (``tl_a`` holds 1 inboard of B, 0 outboard), or
    Prandtl's F = (2/pi) arccos(exp(-f)), f = tl_a[g] / |sin phi|, tl_a = (Q/2)(1 - r)/r,
    sin phi = U_P / |U| (F = 1 where f > 50)."""
    if kind == 1:
        return tl_a[g] + 0.0 * up
    s = up / np.sqrt(u2)
    if s.real < 0.0:
        s = -s
    if s.real * _PRANDTL_F_MAX <= tl_a[g]:
        return 1.0 + 0.0 * up
    e = np.exp(-tl_a[g] / s)
    return (2.0 / math.pi) * _acos(e)


def reverse_flow_weight(ut):
    """1 where U_T >= REVERSE_FLOW_BAND, 0 where U_T <= -REVERSE_FLOW_BAND, a C1 cubic step
    between: the share of the three-quarter-chord U_P shift and of the pitch damping where
    they vanish in reverse flow (the noncirculatory lift is kept whole). Real or complex U_T
    (complex: by its real part, derivative 0 outside the band). Compiled, a real U_T is
    clamped without a branch, so that the point loop of the rotor evaluation has none."""
    d = REVERSE_FLOW_BAND
    if ut.real >= d:
        return 1.0 + 0.0 * ut
    if ut.real <= -d:
        return 0.0 * ut
    s = (ut + d) / (2.0 * d)
    return s * s * (3.0 - 2.0 * s)


@overload(reverse_flow_weight, jit_options=_OVERLOAD, inline="always")
def _reverse_flow_weight_dispatch(ut):
    if isinstance(ut, types.Complex):
        def impl(ut):
            d = REVERSE_FLOW_BAND
            if ut.real >= d:
                return 1.0 + 0.0 * ut
            if ut.real <= -d:
                return 0.0 * ut
            s = (ut + d) / (2.0 * d)
            return s * s * (3.0 - 2.0 * s)
        return impl

    def impl(ut):
        d = REVERSE_FLOW_BAND
        s = min(max((ut + d) / (2.0 * d), 0.0), 1.0)
        return s * s * (3.0 - 2.0 * s)
    return impl


def tip_loss_arrays(rc: RotorConfig, x_aero: np.ndarray) -> np.ndarray:
    """Per aerodynamic point: the B-factor mask (1 inboard of B, 0 outboard) or Prandtl's
    (Q/2)(1 - r)/r; zeros without tip loss."""
    x = np.asarray(x_aero, dtype=float)
    if rc.tip_loss == "b-factor":
        return (x <= rc.tip_loss_b).astype(float)
    if rc.tip_loss == "prandtl":
        return 0.5 * rc.blades * (1.0 - x) / x
    return np.zeros_like(x)
