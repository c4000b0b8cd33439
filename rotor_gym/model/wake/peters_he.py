"""Peters-He finite-state wake: shape functions, apparent mass and influence matrices.

The Peters-He model (D. A. Peters and C. J. He, "Finite state induced flow models, Part II:
three-dimensional rotor disk", J. Aircraft 32(2), 1995; D. A. Peters, D. D. Boyd and C. J. He,
"Finite-state induced-flow model for rotors in hover and forward flight", J. American Helicopter
Society 34(4), 1989) expands the induced inflow over the rotor disk as

    lambda(rbar, psi) = sum_{r=0..M} sum_j phi_j^r(rbar) [alpha_j^r cos(r psi)
                                                           + beta_j^r sin(r psi)]

with j = r+1, r+3, ..., r+2S-1 (S radial shape functions per harmonic r, no beta for r = 0) and
evolves the states by

    [K] {alpha}' + [V] [Lc(X)]^-1 {alpha} = 1/2 {tau^c},
    [K] {beta}'  + [V] [Ls(X)]^-1 {beta}  = 1/2 {tau^s}.

Everything is nondimensional: rbar = r / R in [0, 1], time psi = Omega t, inflow by Omega R,
blade loads Lbar = L / (rho Omega^2 R^3) per unit span. X = tan(chi / 2) with chi the wake skew
angle (0 in axial flow, pi/2 edgewise).

State ordering (public interface, shared by every function here):

- cosine block first: harmonic r = 0..M ascending, within it j = r+1, r+3, ..., r+2S-1
  ascending, (M+1) S states alpha_j^r;
- then the sine block: r = 1..M in the same order, M S states beta_j^r.

Total (2M+1) S states. The rows of ``Lc`` / ``Ls`` are the inflow states (r, j) of a block, the
columns the pressure (load) modes (m, n) of the same block, in the same order.

The shape functions are the closed polynomial form (equal to Pbar_j^r(nu) / nu,
nu = sqrt(1 - rbar^2), Pbar the normalized associated Legendre function), orthonormal with
weight nu rbar on [0, 1]. For j above about 20 the monomial (closed-form) coefficients are large
and alternate in sign (max |c_q| ~ 1e5 at j = 15, 2e10 at j = 29, 6e14 at j = 41), so their
floating-point evaluation loses digits (relative errors about 2e-13, 2e-8 and 1e-3 there); the
default evaluation therefore uses the (mathematically identical) three-term Legendre recurrence,
which is stable; ``method="polynomial"`` evaluates the closed form literally.

``InverseInfluence`` represents X -> Lc(X)^-1, Ls(X)^-1 on [0, x_max] as Chebyshev series in X
whose matrix coefficients are fitted once, so applying the inverse costs dense products only and
is complex-step safe.
"""

from __future__ import annotations

import functools
import math
import numbers
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from rotor_gym.parallel import blas_single_thread

__all__ = [
    "validate_wake_size",
    "state_count",
    "block_sizes",
    "state_labels",
    "state_indices",
    "WakeStateIndices",
    "double_factorial",
    "H",
    "shape_function_coefficients",
    "shape_function",
    "shape_function_matrix",
    "apparent_mass",
    "gamma_coefficient",
    "skew_parameter",
    "influence_polynomial",
    "influence_matrices",
    "influence_matrices_at",
    "InverseInfluence",
]


# --------------------------------------------------------------------------------------------
# sizes, ordering, labels
# --------------------------------------------------------------------------------------------


def _is_integer(value: object) -> bool:
    """True for Python / numpy integers, False for bool and everything else."""
    if isinstance(value, (bool, np.bool_)):
        return False
    return isinstance(value, numbers.Integral)


def validate_wake_size(harmonics: object, shape_functions: object) -> tuple[int, int]:
    """Check the wake size and return it as plain ints.

    Parameters
    ----------
    harmonics : int
        Highest azimuthal harmonic M (``wake.harmonics``), an integer >= 0.
    shape_functions : int
        Radial shape functions per harmonic S (``wake.shape_functions``), an integer >= 1.

    Returns
    -------
    (int, int)
        ``(M, S)``.

    Raises
    ------
    ValueError
        If either value is not an integer (bool is refused) or is out of range.
    """
    if not _is_integer(harmonics) or int(harmonics) < 0:
        raise ValueError(
            f"wake.harmonics = {harmonics!r} is not accepted: it must be an integer >= 0"
        )
    if not _is_integer(shape_functions) or int(shape_functions) < 1:
        raise ValueError(
            f"wake.shape_functions = {shape_functions!r} is not accepted: it must be an "
            "integer >= 1"
        )
    return int(harmonics), int(shape_functions)


def state_count(harmonics: int, shape_functions: int) -> int:
    """Number of wake states, (2M + 1) S."""
    m, s = validate_wake_size(harmonics, shape_functions)
    return (2 * m + 1) * s


def block_sizes(harmonics: int, shape_functions: int) -> tuple[int, int]:
    """Sizes of the cosine block, (M + 1) S, and of the sine block, M S."""
    m, s = validate_wake_size(harmonics, shape_functions)
    return (m + 1) * s, m * s


def _block_pairs(m: int, s: int, sine: bool) -> list[tuple[int, int]]:
    """(r, j) of one block in state order."""
    return [(r, r + 1 + 2 * k) for r in range(1 if sine else 0, m + 1) for k in range(s)]


class WakeStateIndices(NamedTuple):
    """Per-state indices, in state order: harmonic r, radial index j, sine-block flag."""

    harmonic: np.ndarray
    index: np.ndarray
    is_sine: np.ndarray


def state_indices(harmonics: int, shape_functions: int) -> WakeStateIndices:
    """Harmonic r, radial index j and the sine flag of every state.

    Returns
    -------
    WakeStateIndices
        ``(harmonic, index, is_sine)``: two int arrays and a bool array, each of length
        (2M + 1) S. The inflow contribution of state k is
        ``phi_{index[k]}^{harmonic[k]}(rbar) * (sin if is_sine[k] else cos)(harmonic[k] psi)``.
    """
    m, s = validate_wake_size(harmonics, shape_functions)
    pairs = _block_pairs(m, s, False) + _block_pairs(m, s, True)
    r = np.array([p[0] for p in pairs], dtype=int)
    j = np.array([p[1] for p in pairs], dtype=int)
    is_sine = np.zeros(len(pairs), dtype=bool)
    is_sine[(m + 1) * s:] = True
    return WakeStateIndices(r, j, is_sine)


def state_labels(harmonics: int, shape_functions: int) -> list[str]:
    """Labels ``"alpha_j^r"`` (cosine block) and ``"beta_j^r"`` (sine block) in state order."""
    idx = state_indices(harmonics, shape_functions)
    return [
        f"{'beta' if sn else 'alpha'}_{j}^{r}"
        for r, j, sn in zip(idx.harmonic, idx.index, idx.is_sine, strict=True)
    ]


# --------------------------------------------------------------------------------------------
# double factorials, H, shape functions
# --------------------------------------------------------------------------------------------


def double_factorial(n: int) -> int:
    """n!! as an exact Python int, with 0!! = (-1)!! = 1.

    Raises
    ------
    ValueError
        For non-integers and n < -1.
    """
    if not _is_integer(n) or int(n) < -1:
        raise ValueError(f"double_factorial needs an integer n >= -1, got {n!r}")
    return math.prod(range(int(n), 0, -2))


@functools.cache
def _h_exact(n: int, m: int) -> Fraction:
    # H_n^m = (n+m-1)!! (n-m-1)!! / [(n+m)!! (n-m)!!]
    return Fraction(
        double_factorial(n + m - 1) * double_factorial(n - m - 1),
        double_factorial(n + m) * double_factorial(n - m),
    )


def H(n: int, m: int) -> float:
    """H_n^m = (n+m-1)!! (n-m-1)!! / [(n+m)!! (n-m)!!] (exact ratio, rounded once).

    Parameters
    ----------
    n, m : int
        0 <= m <= n.
    """
    if not (_is_integer(n) and _is_integer(m)) or not 0 <= int(m) <= int(n):
        raise ValueError(f"H(n, m) needs integers 0 <= m <= n, got n={n!r}, m={m!r}")
    return float(_h_exact(int(n), int(m)))


def _check_rj(r: object, j: object) -> tuple[int, int]:
    if not (_is_integer(r) and _is_integer(j)):
        raise ValueError(f"shape function indices must be integers, got r={r!r}, j={j!r}")
    r, j = int(r), int(j)
    if r < 0 or j <= r or (j - r) % 2 == 0:
        raise ValueError(
            f"shape function phi_j^r needs r >= 0, j > r and j - r odd, got r={r}, j={j}"
        )
    return r, j


@functools.cache
def _poly_coefficients_exact(r: int, j: int) -> tuple[tuple[int, Fraction], ...]:
    # phi_j^r = sqrt((2j+1) H_j^r) sum_{q=r,r+2..j-1} rbar^q (-1)^((q-r)/2) (j+q)!!
    #           / [(q-r)!! (q+r)!! (j-q-1)!!]          (Peters & He 1995, closed form)
    return tuple(
        (
            q,
            Fraction(
                (-1) ** ((q - r) // 2) * double_factorial(j + q),
                double_factorial(q - r) * double_factorial(q + r) * double_factorial(j - q - 1),
            ),
        )
        for q in range(r, j, 2)
    )


def shape_function_coefficients(r: int, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Monomial coefficients of the closed form: phi_j^r(rbar) = sum_k c[k] rbar^q[k].

    Returns
    -------
    q : ndarray of int
        Powers r, r+2, ..., j-1.
    c : ndarray of float
        sqrt((2j+1) H_j^r) (-1)^((q-r)/2) (j+q)!! / [(q-r)!! (q+r)!! (j-q-1)!!], each exact
        ratio rounded once (no overflow for any j).
    """
    r, j = _check_rj(r, j)
    norm = math.sqrt((2 * j + 1) * _h_exact(j, r))
    terms = _poly_coefficients_exact(r, j)
    q = np.array([t[0] for t in terms], dtype=int)
    c = np.array([norm * float(t[1]) for t in terms])
    return q, c


def _shape_functions_recurrence(r: int, j_max: int, rbar: np.ndarray) -> dict[int, np.ndarray]:
    """phi_j^r(rbar) for j = r+1, r+3, ..., j_max by the normalized Legendre recurrence.

    With Pbar_k^r = sqrt((2k+1)(k-r)!/(k+r)!) (1-nu^2)^(r/2) d^r P_k/dnu^r (the normalization
    that makes phi orthonormal with weight nu rbar), Pbar_k = a_k nu Pbar_{k-1} - b_k Pbar_{k-2},
    a_k = sqrt((4k^2-1)/(k^2-r^2)), b_k = sqrt((2k+1)((k-1)^2-r^2)/((2k-3)(k^2-r^2))).
    Splitting into E_k = Pbar_k (k-r even) and O_k = Pbar_k / nu (k-r odd, = phi_k^r) gives
    O_k = a_k E_{k-1} - b_k O_{k-2} and E_k = a_k nu^2 O_{k-1} - b_k E_{k-2}: no division by nu.
    """
    nu2 = (1.0 - rbar) * (1.0 + rbar)
    # Pbar_r^r = sqrt((2r+1) (2r-1)!! / (2r)!!) rbar^r
    c0 = math.sqrt((2 * r + 1) * Fraction(double_factorial(2 * r - 1), double_factorial(2 * r)))
    e_last = c0 * rbar**r                 # latest E (E_r to start)
    o_last = np.zeros_like(nu2)           # latest O (b_{r+1} = 0, so its start value is unused)
    out: dict[int, np.ndarray] = {}
    for k in range(r + 1, j_max + 1):
        a = math.sqrt((4 * k * k - 1) / (k * k - r * r))
        b = math.sqrt((2 * k + 1) * ((k - 1) ** 2 - r * r) / ((2 * k - 3) * (k * k - r * r)))
        if (k - r) % 2 == 1:
            o_last = a * e_last - b * o_last          # O_k = a_k E_{k-1} - b_k O_{k-2}
            out[k] = o_last
        else:
            e_last = a * nu2 * o_last - b * e_last    # E_k = a_k nu^2 O_{k-1} - b_k E_{k-2}
    return out


def shape_function(r: int, j: int, rbar: np.ndarray, method: str = "recurrence") -> np.ndarray:
    """Radial shape function phi_j^r(rbar), vectorized over ``rbar``.

    Parameters
    ----------
    r, j : int
        Harmonic r >= 0 and radial index j > r with j - r odd.
    rbar : array_like
        Radial stations r / R (any shape; normally in [0, 1]).
    method : {"recurrence", "polynomial"}
        ``"polynomial"`` evaluates the closed form of Peters & He (Horner in rbar^2);
        ``"recurrence"`` (default) evaluates the same polynomial by the stable normalized
        Legendre recurrence. They agree to rounding for small j; the closed form loses about
        log10(max |c_q|) digits for large j (see the module docstring).

    Returns
    -------
    ndarray
        phi_j^r at ``rbar``, same shape.
    """
    r, j = _check_rj(r, j)
    x = np.asarray(rbar, dtype=np.result_type(rbar, float))
    if method == "polynomial":
        q, c = shape_function_coefficients(r, j)
        x2 = x * x
        acc = np.full_like(x, c[-1])
        for ck in c[-2::-1]:
            acc = acc * x2 + ck
        return acc * x**r
    if method == "recurrence":
        return _shape_functions_recurrence(r, j, x)[j]
    raise ValueError(f"method must be 'recurrence' or 'polynomial', got {method!r}")


def shape_function_matrix(
    harmonics: int, shape_functions: int, rbar: np.ndarray
) -> np.ndarray:
    """phi of every state at the stations ``rbar``.

    Returns
    -------
    ndarray, shape (n_states, len(rbar))
        Row k is phi_j^r(rbar) of state k (cosine and sine states of the same (r, j) share it).
    """
    m, s = validate_wake_size(harmonics, shape_functions)
    x = np.atleast_1d(np.asarray(rbar, dtype=np.result_type(rbar, float)))
    if x.ndim != 1:
        raise ValueError(f"rbar must be 1-D, got shape {x.shape}")
    by_r = {r: _shape_functions_recurrence(r, r + 2 * s - 1, x) for r in range(m + 1)}
    idx = state_indices(m, s)
    return np.stack([by_r[r][j] for r, j in zip(idx.harmonic, idx.index, strict=True)])


# --------------------------------------------------------------------------------------------
# apparent mass and influence coefficients
# --------------------------------------------------------------------------------------------


def apparent_mass(harmonics: int, shape_functions: int) -> np.ndarray:
    """Diagonal apparent mass K_n^m = (2 / pi) H_n^m of every state, in state order (1-D)."""
    idx = state_indices(harmonics, shape_functions)
    return np.array(
        [2.0 / math.pi * H(int(j), int(r)) for r, j in zip(idx.harmonic, idx.index, strict=True)]
    )


def gamma_coefficient(r: int, m: int, j: int, n: int) -> float:
    """Influence coefficient Gamma_{jn}^{rm}: inflow (r, j) from pressure mode (m, n).

    r + m even:
        (-1)^((n+j-2r)/2) 2 sqrt((2n+1)(2j+1)) / [sqrt(H_n^m H_j^r) (n+j)(n+j+2)((n-j)^2-1)]
    r + m odd and |j - n| = 1:
        (pi/2) sgn(r - m) / [sqrt(H_n^m H_j^r) sqrt((2n+1)(2j+1))]
    zero otherwise.
    """
    hh = math.sqrt(H(n, m) * H(j, r))
    if (r + m) % 2 == 0:
        sign = -1.0 if ((n + j - 2 * r) // 2) % 2 else 1.0
        return sign * 2.0 * math.sqrt((2 * n + 1) * (2 * j + 1)) / (
            hh * (n + j) * (n + j + 2) * ((n - j) ** 2 - 1)
        )
    if abs(j - n) == 1:
        return (math.pi / 2.0) * (1.0 if r > m else -1.0) / (
            hh * math.sqrt((2 * n + 1) * (2 * j + 1))
        )
    return 0.0


@functools.cache
def _influence_polynomial_cached(m: int, s: int) -> tuple[np.ndarray, np.ndarray]:
    out = []
    for sine in (False, True):
        pairs = _block_pairs(m, s, sine)
        size = len(pairs)
        coef = np.zeros((2 * m + 1, size, size))
        for a, (r, j) in enumerate(pairs):
            for b, (mm, n) in enumerate(pairs):
                g = gamma_coefficient(r, mm, j, n)
                if g == 0.0:
                    continue
                if r == 0:
                    # Lc[0j, mn] = X^m Gamma(0m, jn)   (1/(2 pi) normalization of tau^0)
                    coef[mm, a, b] += g
                else:
                    l = min(r, mm)
                    # Lc[rj, mn] = [X^|m-r| + (-1)^l X^(m+r)] Gamma(rm, jn)
                    # Ls[rj, mn] = [X^|m-r| - (-1)^l X^(m+r)] Gamma(rm, jn)
                    pm = (-1.0) ** l * (-1.0 if sine else 1.0)
                    coef[abs(mm - r), a, b] += g
                    coef[mm + r, a, b] += pm * g
        coef.setflags(write=False)
        out.append(coef)
    return out[0], out[1]


def influence_polynomial(harmonics: int, shape_functions: int) -> tuple[np.ndarray, np.ndarray]:
    """Coefficient stacks of the influence matrices as polynomials in X.

    Returns
    -------
    Cc : ndarray, shape (2M+1, (M+1)S, (M+1)S)
        Lc(X) = sum_p X^p Cc[p] (X^0 = 1 also at X = 0).
    Cs : ndarray, shape (2M+1, MS, MS)
        Ls(X) = sum_p X^p Cs[p] (empty blocks for M = 0).
    """
    m, s = validate_wake_size(harmonics, shape_functions)
    cc, cs = _influence_polynomial_cached(m, s)
    return cc.copy(), cs.copy()


def skew_parameter(skew_angle: complex) -> complex:
    """X = tan(chi / 2) for a skew angle chi in radians, 0 <= Re(chi) < pi / 2.

    A complex chi (complex-step differentiation) is accepted; its real part is checked.
    """
    try:
        chi = complex(skew_angle)
    except (TypeError, ValueError):
        raise ValueError(
            f"skew_angle = {skew_angle!r} is not accepted: it must be a number in radians "
            "with 0 <= skew_angle < pi/2"
        ) from None
    if not (math.isfinite(chi.real) and 0.0 <= chi.real < math.pi / 2):
        raise ValueError(
            f"skew_angle = {skew_angle!r} is not accepted: it must be in radians with "
            "0 <= skew_angle < pi/2"
        )
    x = np.tan(np.asarray(skew_angle) / 2.0)
    return x.item()


def _horner(coef: np.ndarray, x: complex) -> np.ndarray:
    acc = np.zeros(coef.shape[1:], dtype=np.result_type(coef, x))
    for c in coef[::-1]:
        acc = acc * x + c
    return acc


def influence_matrices_at(
    harmonics: int, shape_functions: int, x: complex
) -> tuple[np.ndarray, np.ndarray]:
    """(Lc(X), Ls(X)) at a given X = tan(chi/2) (no range check; real or complex X)."""
    m, s = validate_wake_size(harmonics, shape_functions)
    cc, cs = _influence_polynomial_cached(m, s)
    return _horner(cc, x), _horner(cs, x)


def influence_matrices(
    harmonics: int, shape_functions: int, skew_angle: float
) -> tuple[np.ndarray, np.ndarray]:
    """Influence matrices Lc ((M+1)S square) and Ls (MS square) at the skew angle chi.

    Parameters
    ----------
    harmonics, shape_functions : int
        M and S.
    skew_angle : float
        chi in radians, 0 <= chi < pi/2 (X = tan(chi/2) in [0, 1)).

    Returns
    -------
    (Lc, Ls) : ndarrays
        Rows inflow states (r, j), columns pressure modes (m, n), both in state order.
    """
    m, s = validate_wake_size(harmonics, shape_functions)
    x = skew_parameter(skew_angle)
    return influence_matrices_at(m, s, x)


# --------------------------------------------------------------------------------------------
# Chebyshev representation of the inverse influence matrices
# --------------------------------------------------------------------------------------------

_MAX_TERMS = 128          # hard cap on Chebyshev terms per block
_FIT_NODES = 192          # Chebyshev nodes of the first kind used for the fit
_CHECK_POINTS = 401       # uniform check grid on [0, x_max], endpoints included


def _cheb_basis(t: np.ndarray, n_terms: int) -> np.ndarray:
    """T_k(t), k < n_terms, by the recurrence; shape t.shape + (n_terms,). Complex-safe."""
    out = np.empty(t.shape + (n_terms,), dtype=np.result_type(t, float))
    out[..., 0] = 1.0
    if n_terms > 1:
        out[..., 1] = t
    for k in range(2, n_terms):
        out[..., k] = 2.0 * t * out[..., k - 1] - out[..., k - 2]
    return out


def _fit_block(
    coef: np.ndarray, x_max: float, degree: int | None, tol: float
) -> tuple[np.ndarray, float]:
    """Chebyshev coefficient matrices (n_terms, n, n) of L(X)^-1 on [0, x_max] and the error."""
    n = coef.shape[1]
    if n == 0:
        return np.zeros((1, 0, 0)), 0.0
    theta = np.pi * (np.arange(_FIT_NODES) + 0.5) / _FIT_NODES
    x_nodes = 0.5 * x_max * (np.cos(theta) + 1.0)
    powers = x_nodes[:, None] ** np.arange(coef.shape[0])          # X^0 = 1 at X = 0
    inv_nodes = np.linalg.inv(np.tensordot(powers, coef, axes=(1, 0)))
    n_fit = min(_MAX_TERMS, _FIT_NODES)
    tk = np.cos(np.outer(np.arange(n_fit), theta))                  # T_k at the nodes
    c = (2.0 / _FIT_NODES) * np.tensordot(tk, inv_nodes, axes=(1, 0))
    c[0] *= 0.5

    x_chk = np.linspace(0.0, x_max, _CHECK_POINTS)
    powers = x_chk[:, None] ** np.arange(coef.shape[0])
    inv_chk = np.linalg.inv(np.tensordot(powers, coef, axes=(1, 0)))
    scale = np.abs(inv_chk).max()
    t_chk = _cheb_basis(2.0 * x_chk / x_max - 1.0, n_fit)

    def err(n_terms: int) -> float:
        approx = np.tensordot(t_chk[:, :n_terms], c[:n_terms], axes=(1, 0))
        return float(np.abs(approx - inv_chk).max() / scale)

    if degree is not None:
        n_terms = degree + 1
        if n_terms > n_fit:
            raise ValueError(f"degree = {degree} exceeds the cap of {n_fit - 1}")
        return c[:n_terms].copy(), err(n_terms)

    # start from the (conservative) tail bound sum_{k >= d} max|c_k|, then refine on the grid
    cmax = np.abs(c).max(axis=(1, 2))
    tail = np.cumsum(cmax[::-1])[::-1]
    ok = np.nonzero(tail <= 0.5 * tol * scale)[0]
    n_terms = int(ok[0]) if ok.size else n_fit
    n_terms = max(n_terms, 1)
    e = err(n_terms)
    while e >= tol and n_terms < n_fit:
        n_terms += 1
        e = err(n_terms)
    if e >= tol:
        raise RuntimeError(
            f"InverseInfluence: the Chebyshev series of L(X)^-1 on [0, {x_max}] did not reach a "
            f"relative error {tol:g} with {n_fit} terms (reached {e:.3g})"
        )
    while n_terms > 1:
        e_lower = err(n_terms - 1)
        if e_lower >= tol:
            break
        n_terms, e = n_terms - 1, e_lower
    return c[:n_terms].copy(), e


@functools.lru_cache(maxsize=32)
@blas_single_thread       # cached for the process: its bits must not depend on BLAS threads
def _fit_cached(
    m: int, s: int, x_max: float, degree: int | None, tol: float
) -> tuple[np.ndarray, np.ndarray, float, float]:
    cc, cs = _influence_polynomial_cached(m, s)
    coef_c, err_c = _fit_block(cc, x_max, degree, tol)
    coef_s, err_s = _fit_block(cs, x_max, degree, tol)
    for a in (coef_c, coef_s):
        a.setflags(write=False)
    return coef_c, coef_s, err_c, err_s


def _stack(coef: np.ndarray) -> np.ndarray:
    """(n_terms, n, n) -> W of shape (n, n_terms*n) with (alpha @ W)[k*n + i] = (C_k alpha)_i."""
    n_terms, n, _ = coef.shape
    w = np.ascontiguousarray(coef.reshape(n_terms * n, n).T)
    w.setflags(write=False)
    return w


_RANK_TOL = 1e-15        # singular values kept in the factorized series (relative to the first)


def _factorize(coef: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rank-r form of a coefficient stack: C_k = sum_j U[k, j] B_j for all k.

    The stack as a (K, n^2) matrix has a low numerical rank (the entries of L(X)^-1 are smooth
    functions of X sharing few shapes): a truncated SVD keeping the singular values above
    1e-15 of the largest gives B (r, n, n) and U (K, r) with r < K, and the series
    sum_k T_k C_k = sum_j (T U)_j B_j costs r n^2 instead of K n^2 multiply-adds. The
    truncation error is round-off next to the 1e-11 of the fit.
    """
    k, n, _ = coef.shape
    if n == 0:
        return np.zeros((1, 0, 0)), np.zeros((k, 1))
    u, sv, vt = np.linalg.svd(coef.reshape(k, n * n), full_matrices=False)
    r = max(1, int(np.sum(sv > _RANK_TOL * sv[0])))
    basis = np.ascontiguousarray((sv[:r, None] * vt[:r]).reshape(r, n, n))
    umap = np.ascontiguousarray(u[:, :r])
    for a in (basis, umap):
        a.setflags(write=False)
    return basis, umap


class InverseInfluence:
    """X -> Lc(X)^-1, Ls(X)^-1 on [0, x_max] as precomputed Chebyshev series in X.

    L^-1 = sum_{k<K} C_k T_k(t), t = 2 X / x_max - 1, with C_k fitted at 192 Chebyshev nodes.
    With ``degree=None`` the number of terms K of each block is the smallest for which the
    maximum entrywise error over a 401-point uniform grid on [0, x_max], relative to the largest
    entry of L^-1 on that grid, is below ``tol`` (1e-11); RuntimeError if 128 terms do not reach
    it. The convergence rate is set by the complex zeros of det L(X) nearest the interval; for
    large M they lie just beyond X = 1 (e.g. X ~ 1.03 for M = 15, S = 7), hence the degrees.

    Fits are cached per (M, S, x_max, degree, tol), so building again is free. ``apply`` and
    ``apply_unchecked`` evaluate the series in factorized form (see ``_factorize``: rank
    ``rank_c`` and ``rank_s`` instead of K terms, e.g. 27 of 49 and 28 of 35 at M = 9, S = 3);
    ``matrices`` sums it term by term.

    Parameters
    ----------
    harmonics, shape_functions : int
        M and S.
    x_max : float
        Upper end of the X range, 0 < x_max <= 1.
    degree : int, optional
        Fixed highest Chebyshev index (K = degree + 1 terms) for both blocks instead of the
        automatic choice.
    tol : float
        Target relative error of the automatic choice.

    Attributes
    ----------
    degree_c, degree_s : int
        Highest Chebyshev index used for the cosine and sine blocks.
    error_c, error_s : float
        Relative error reached on the check grid.
    rank_c, rank_s : int
        Numerical rank of each coefficient stack (terms of the factorized series).
    """

    def __init__(
        self,
        harmonics: int,
        shape_functions: int,
        x_max: float = 1.0,
        degree: int | None = None,
        tol: float = 1e-11,
    ) -> None:
        m, s = validate_wake_size(harmonics, shape_functions)
        x_max = float(x_max)
        if not 0.0 < x_max <= 1.0:
            raise ValueError(f"x_max = {x_max!r} is not accepted: it must be in (0, 1]")
        if degree is not None and (not _is_integer(degree) or int(degree) < 0):
            raise ValueError(f"degree = {degree!r} is not accepted: integer >= 0 or None")
        coef_c, coef_s, err_c, err_s = _fit_cached(
            m, s, x_max, None if degree is None else int(degree), float(tol)
        )
        self.harmonics = m
        self.shape_functions = s
        self.x_max = x_max
        self.n_cos, self.n_sin = (m + 1) * s, m * s
        self.coefficients_c = coef_c          # (K_c, n_cos, n_cos)
        self.coefficients_s = coef_s          # (K_s, n_sin, n_sin)
        self.degree_c = coef_c.shape[0] - 1
        self.degree_s = coef_s.shape[0] - 1
        self.error_c = err_c
        self.error_s = err_s
        self.basis_c, self.map_c = _factorize(coef_c)     # (r, n, n), (K, r)
        self.basis_s, self.map_s = _factorize(coef_s)
        self.rank_c, self.rank_s = self.basis_c.shape[0], self.basis_s.shape[0]
        self._wc = _stack(self.basis_c)
        self._ws = _stack(self.basis_s)
        self._k = np.arange(max(self.degree_c, self.degree_s) + 1, dtype=float)

    def __repr__(self) -> str:
        return (
            f"InverseInfluence(harmonics={self.harmonics}, shape_functions="
            f"{self.shape_functions}, x_max={self.x_max}, degree_c={self.degree_c}, "
            f"degree_s={self.degree_s})"
        )

    def _t(self, x: np.ndarray) -> np.ndarray:
        # clamp on the real part only (complex-step safe; clamped points have zero derivative)
        xr = np.real(x)
        xc = np.where(xr < 0.0, 0.0, np.where(xr > self.x_max, self.x_max, x))
        return (2.0 / self.x_max) * xc - 1.0

    @staticmethod
    def _apply_block(w: np.ndarray, n_terms: int, tb: np.ndarray, a: np.ndarray) -> np.ndarray:
        b, n = a.shape
        y = (a @ w).reshape(b, n_terms, n)        # one stacked product: C_k alpha for all k
        return (tb[:, None, :n_terms] @ y)[:, 0, :]

    def apply(
        self, x: np.ndarray, alpha_c: np.ndarray, alpha_s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Lc(X)^-1 alpha_c and Ls(X)^-1 alpha_s for a batch.

        Parameters
        ----------
        x : ndarray, shape (B,)
            X = tan(chi/2) per batch member (real or complex); real parts outside [0, x_max]
            are clamped to the interval.
        alpha_c : ndarray, shape (B, (M+1)S)
        alpha_s : ndarray, shape (B, MS)

        Returns
        -------
        (ndarray (B, (M+1)S), ndarray (B, MS))
        """
        x = np.asarray(x)
        alpha_c = np.asarray(alpha_c)
        alpha_s = np.asarray(alpha_s)
        if x.ndim != 1:
            raise ValueError(f"x must have shape (B,), got {x.shape}")
        b = x.shape[0]
        if alpha_c.shape != (b, self.n_cos) or alpha_s.shape != (b, self.n_sin):
            raise ValueError(
                f"alpha_c / alpha_s must have shapes {(b, self.n_cos)} / {(b, self.n_sin)}, "
                f"got {alpha_c.shape} / {alpha_s.shape}"
            )
        kc, ks = self.degree_c + 1, self.degree_s + 1
        # T_k(t) = cos(k arccos t) on [-1, 1]: one vectorized call instead of the recurrence
        tb = np.cos(np.arccos(self._t(x))[:, None] * np.arange(max(kc, ks)))
        return (
            self._apply_block(self._wc, self.rank_c, tb[:, :kc] @ self.map_c, alpha_c),
            self._apply_block(self._ws, self.rank_s, tb[:, :ks] @ self.map_s, alpha_s),
        )

    def apply_unchecked(self, x: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """[Lc^-1 alpha_c, Ls^-1 alpha_s] for states alpha = (alpha_c, alpha_s) of shape (B, n)
        and X >= 0 of shape (B,): the hot-path form of :meth:`apply` (no argument checks;
        only the upper clamp, since X = mu / (V_T + lambda) is never negative)."""
        xc = np.where(np.real(x) > self.x_max, self.x_max, x)
        kc, ks = self.degree_c + 1, self.degree_s + 1
        tb = np.cos(np.arccos((2.0 / self.x_max) * xc - 1.0)[:, None] * self._k)
        nc = self.n_cos
        out = np.empty(alpha.shape, dtype=np.result_type(alpha, tb))
        out[:, :nc] = self._apply_block(self._wc, self.rank_c, tb[:, :kc] @ self.map_c,
                                        alpha[:, :nc])
        if self.n_sin:
            out[:, nc:] = self._apply_block(self._ws, self.rank_s, tb[:, :ks] @ self.map_s,
                                            alpha[:, nc:])
        return out

    def matrices(self, x: complex) -> tuple[np.ndarray, np.ndarray]:
        """(Lc(X)^-1, Ls(X)^-1) from the series at a scalar X (clamped like ``apply``)."""
        t = self._t(np.asarray(x))
        kc, ks = self.degree_c + 1, self.degree_s + 1
        tb = _cheb_basis(t, max(kc, ks))
        return (
            np.tensordot(tb[:kc], self.coefficients_c, axes=(0, 0)),
            np.tensordot(tb[:ks], self.coefficients_s, axes=(0, 0)),
        )
