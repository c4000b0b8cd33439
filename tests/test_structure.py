"""Validation of the blade structure against independent computations (issue 2, tests 1-3)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import legendre as npleg
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from rotor_gym import build_rotor, natural_frequencies, rhs_jacobian, simulate
from rotor_gym.model.system import structural_operator

from .conftest import case


def rotating_beam_ritz(ei: float, lag: bool, n_basis: int = 14) -> np.ndarray:
    """Independent rotating uniform cantilever: polynomial Ritz basis x^2 P_k(2x - 1).

    K = EI int phi'' phi'' + int T phi' phi' (- int phi phi for lag), T = (1 - x^2) / 2,
    M = int phi phi; returns the natural frequencies (per rev), ascending.
    """
    t, w = npleg.leggauss(60)
    x, w = (t + 1) / 2, w / 2
    vals, d1, d2 = [], [], []
    for k in range(n_basis):
        c = np.zeros(k + 1)
        c[k] = 1.0
        p = npleg.Legendre(c, domain=[0, 1]).convert(kind=np.polynomial.Polynomial)
        poly = p * np.polynomial.Polynomial([0, 0, 1])
        vals.append(poly(x))
        d1.append(poly.deriv(1)(x))
        d2.append(poly.deriv(2)(x))
    f, f1, f2 = map(np.array, (vals, d1, d2))
    tension = (1 - x**2) / 2
    k = ei * (f2 * w) @ f2.T + (f1 * w * tension) @ f1.T
    m = (f * w) @ f.T
    if lag:
        k = k - m
    return np.sqrt(eigh(k, m, eigvals_only=True))


def test_first_rotating_frequencies_equal_configured():
    for overrides in ({}, {"blade__flap_modes": 4, "blade__lag_modes": 3,
                           "blade__torsion_modes": 3, "blade__flap_frequency": 1.07,
                           "blade__lag_frequency": 1.4, "blade__torsion_frequency": 3.0}):
        cfg = case(**overrides)
        nf = natural_frequencies(cfg).as_dict()
        assert abs(nf["flap1"] - cfg.blade.flap_frequency) < 1e-8
        assert abs(nf["lag1"] - cfg.blade.lag_frequency) < 1e-8
        assert abs(nf["torsion1"] - cfg.blade.torsion_frequency) < 1e-8


@pytest.mark.parametrize("flap_f, lag_f", [(1.15, 0.7), (1.4, 1.5)])
def test_higher_frequencies_match_independent_rotating_beam(flap_f, lag_f):
    cfg = case(blade__flap_modes=5, blade__lag_modes=5, blade__torsion_modes=0,
               blade__flap_frequency=flap_f, blade__lag_frequency=lag_f,
               numerics__gauss_points=32)
    sysm = build_rotor(cfg)
    nf = natural_frequencies(sysm).as_dict()
    ref_f = rotating_beam_ritz(sysm.blade.k_flap, lag=False)
    ref_l = rotating_beam_ritz(sysm.blade.k_lag, lag=True)
    # observed at most 1.9e-4 (flap2 at flap 1.15 / lag 0.7)
    assert abs(nf["flap2"] / ref_f[1] - 1) < 1e-3
    assert abs(nf["flap3"] / ref_f[2] - 1) < 1e-3
    assert abs(nf["lag2"] / ref_l[1] - 1) < 1e-3
    assert abs(nf["lag3"] / ref_l[2] - 1) < 1e-3
    # and the first frequency of the exact beam is close to the calibrated one (Ritz bound)
    assert ref_f[0] <= flap_f + 1e-9 and abs(ref_f[0] / flap_f - 1) < 1e-3


def test_free_vibration_spectrum_matches_natural_frequencies():
    cfg = case(rotor__lock_number=1e-9, flight__thrust_level=0.0,
               numerics__steps_per_rev=96)
    sysm = build_rotor(cfg)
    nf = natural_frequencies(sysm)
    x0 = sysm.zero_state(1)
    # small initial displacement of every modal coordinate of blade 1
    x0[0, :sysm.n_modes] = 1e-4 * np.arange(1, sysm.n_modes + 1)
    revs = 80
    hist = simulate(sysm, controls=[0, 0, 0, 0], x0=x0, revolutions=revs)
    n = hist.psi.size - 1
    window = np.hanning(n)
    for j, label in enumerate(sysm.blade.labels):
        spec = np.abs(np.fft.rfft(hist.x[:-1, 0, j] * window, 16 * n))
        f16 = np.fft.rfftfreq(16 * n, d=hist.psi[1] - hist.psi[0]) * 2 * np.pi
        peak = f16[np.argmax(spec)]
        expected = nf.frequency[nf.labels.index(label)]
        # peak on the 16x zero-padded grid (bins 5e-5 to 1.1e-3 relative): observed 4.3e-5
        assert abs(peak / expected - 1) < 3e-4, (label, peak, expected)


def test_linearized_structure_conserves_energy():
    """Jacobi integral of the linearized rotating blade (aero off) over 20 revolutions."""
    cfg = case(rotor__lock_number=1e-9, flight__thrust_level=0.0, rotor__precone=0.03)
    assert_linear_energy_conserved(build_rotor(cfg))


def assert_linear_energy_conserved(sysm) -> None:
    """The linearized blade (aerodynamics off) is conservative: symmetric stiffness, skew
    gyroscopic matrix, and the energy 1/2 qd M qd + 1/2 q K q constant over 20 rev (DOP853,
    1e-8)."""
    a0 = structural_operator(sysm)
    n = sysm.n_modes
    m = np.diag(sysm.blade.mass)
    k = -m @ a0[n:, :n]
    g = -m @ a0[n:, n:]
    assert np.abs(k - k.T).max() < 1e-10 * np.abs(k).max()      # conservative stiffness
    assert np.abs(g + g.T).max() < 1e-10 * max(np.abs(g).max(), 1.0)   # gyroscopic only

    def energy(y):
        q, qd = y[:n], y[n:]
        return 0.5 * qd @ m @ qd + 0.5 * q @ k @ q

    y0 = np.concatenate([1e-2 * np.ones(n), 1e-2 * np.linspace(-1, 1, n)])
    sol = solve_ivp(lambda t, y: a0 @ y, (0, 40 * np.pi), y0, method="DOP853", rtol=1e-13,
                    atol=1e-16, dense_output=False, t_eval=np.linspace(0, 40 * np.pi, 400))
    e = np.array([energy(y) for y in sol.y.T])
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


@pytest.mark.parametrize("pitch_rate", [False, True])
def test_rigid_flap_hover_eigenvalues(pitch_rate):
    """beta'' + (gamma/8) beta' + (1 - K) beta = 0: K = 0 classically; with the pitch-rate
    terms the flap slope beta is a kinematic pitch rate, whose three-quarter-chord and
    noncirculatory lift give K = (gamma cbar / 12)(1 + pi / a) (tests/test_pitch_rate.py)."""
    gamma = 8.0
    cfg = case(blade__model="rigid", blade__flap_modes=1, blade__lag_modes=0,
               blade__torsion_modes=0, blade__flap_frequency=1.0, rotor__lock_number=gamma,
               rotor__drag_coefficient=0.0, flight__thrust_level=0.0,
               rotor__pitch_rate_aerodynamics=pitch_rate)
    sysm = build_rotor(cfg)
    a, _ = rhs_jacobian(sysm, 0.0, sysm.zero_state(1)[0], np.zeros(4))
    ev = np.linalg.eigvals(a[:2, :2])
    k = gamma * cfg.rotor.chord / 12 * (1 + np.pi / 6.28) if pitch_rate else 0.0
    expected = -gamma / 16 + 1j * np.sqrt(1 - k - (gamma / 16) ** 2)
    ev = ev[np.argmax(ev.imag)]
    assert abs(ev - expected) < 1e-14                 # observed 3e-16


@pytest.mark.parametrize("overrides", [
    {"wake.model": "pitt-peters", "blade.torsion_modes": 0},
    {},
    {"blade.torsion_modes": 2, "rotor.precone": 0.05, "rotor.twist": -0.15},
])
def test_structural_operator_by_differences_equals_the_complex_step(overrides):
    """Two methods that must agree: the structural operator A0 the integrating factor uses,
    Richardson-extrapolated central differences in real arithmetic, against the complex-step
    derivative through the same compiled code (exact to round-off)."""
    from rotor_gym import load_config
    from rotor_gym.model.system import _structural_jacobian

    sysm = build_rotor(load_config(overrides=overrides))
    exact = _structural_jacobian(sysm, complex_step=True)
    np.testing.assert_allclose(structural_operator(sysm), exact, rtol=0,
                               atol=1e-13 * np.abs(exact).max())


@pytest.mark.parametrize("overrides", [
    {"wake.harmonics": 9},
    # loads far from linear in the inflow: Prandtl tip loss on a twisted blade, high mu
    {"wake.harmonics": 12, "flight.advance_ratio": 0.4, "rotor.twist": -0.5,
     "rotor.tip_loss": "prandtl"},
    {"wake.harmonics": 4, "rotor.twist": -0.5, "rotor.tip_loss": "prandtl",
     "rotor.root_cutout": 0.2},
])
def test_wake_step_floor_by_differences_equals_the_complex_step(overrides):
    """The wake's step floor (largest |eigenvalue| of its frozen feedback) from the real
    differenced Jacobian equals that of the complex-step one, computed here."""
    from rotor_gym import load_config
    from rotor_gym.model.system import rhs, wake_step_floor

    sysm = build_rotor(load_config(overrides={"wake.model": "peters-he", **overrides}))
    nb, nw, h = sysm.n_blade_states, sysm.wake.n_states, 1e-30
    x0 = sysm.zero_state(1)[0]
    x0[nb:] = sysm.wake.guess(float(np.ravel(sysm.uniform_inflow)[0]))
    xs = np.tile(x0.astype(complex), (nw, 1))
    xs[np.arange(nw), nb + np.arange(nw)] += 1j * h
    us = np.tile(sysm.controls, (nw, 1))
    rho = 0.0
    for psi in 2.0 * np.pi / sysm.n_blades * np.arange(4) / 4.0:
        jw = (rhs(psi, xs, us, sysm)[:, nb:].imag / h).T
        rho = max(rho, float(np.abs(np.linalg.eigvals(jw - sysm.ifactor.a_wake)).max()))
    assert wake_step_floor(sysm) == int(np.ceil(2.0 * np.pi * rho / 2.0))
    assert wake_step_floor(sysm) * 2.0 >= 2.0 * np.pi * rho     # |lambda| h <= 2 kept
