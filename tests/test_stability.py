"""Trim, Floquet and moving-block validation (issue 4)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotor_gym import build_rotor, excite, floquet, rhs_jacobian, trim
from rotor_gym.analysis.multiblade import mbc_kinds, mbc_matrix
from rotor_gym.analysis.shooting import TrimError
from rotor_gym.model.system import structural_stiffness
from rotor_gym.numerics.integrators import propagate

from .conftest import case


def hover_constant_matrix(sysm, x0, u, blade_frame: str):
    """Hover: the constant-coefficient matrix T^-1 (A T - dT/dpsi) at psi = 0.

    x = T(psi) y with, for the blades, either the multiblade (Fourier) expansion applied to every
    blade state component ("mbc") or none ("rotating"), and for the Peters-He wake the rotation
    of each harmonic r >= 1 pair by r psi: alpha = a cos r psi - b sin r psi,
    beta = a sin r psi + b cos r psi (the discrete-blade wake harmonics r >= Q/2 make the
    multiblade system with a fixed-frame wake periodic at Q/rev, so only this rotated wake is
    time-invariant in hover)."""
    q, nb = sysm.n_blades, sysm.n_blade_states
    m2 = 2 * sysm.n_modes
    a, _ = rhs_jacobian(sysm, 0.0, x0, u)
    t = np.eye(sysm.n_states)
    td = np.zeros_like(t)
    if blade_frame == "mbc":
        basis = np.linalg.inv(mbc_matrix(q, 0.0))           # blade k <- MBC coordinate
        dbasis = np.zeros_like(basis)
        psik = 2 * np.pi * np.arange(q) / q
        for col, (kind, n) in enumerate(mbc_kinds(q)):
            if kind == "cos":
                dbasis[:, col] = -n * np.sin(n * psik)
            elif kind == "sin":
                dbasis[:, col] = n * np.cos(n * psik)
        t[:nb, :nb] = np.kron(basis, np.eye(m2))
        td[:nb, :nb] = np.kron(dbasis, np.eye(m2))
    wake = sysm.wake
    if wake.n_states and wake.name == "peters-he":
        r, sine = wake.r_idx, wake.is_sine
        # pair the k-th sine state of harmonic r with the k-th cosine state of harmonic r
        for ri in range(1, wake.harmonics + 1):
            cs = [i for i in range(wake.n_states) if not sine[i] and r[i] == ri]
            ss = [i for i in range(wake.n_states) if sine[i] and r[i] == ri]
            for ic, is_ in zip(cs, ss):
                td[nb + ic, nb + is_] = -ri
                td[nb + is_, nb + ic] = ri
    return np.linalg.solve(t, a @ t - td)


@pytest.mark.parametrize("wake", ["uniform", "peters-he"])
def test_hover_floquet_equals_constant_coefficient_system(wake):
    cfg = case(wake__model=wake, wake__harmonics=4, wake__shape_functions=2,
               numerics__steps_per_rev=288)
    fl = floquet(cfg)
    tr = fl.trim
    q = tr.system.n_blades
    if wake == "uniform":
        # multiblade coordinates: exponents modulo Q/rev and resolved frequencies
        lam = np.linalg.eigvals(hover_constant_matrix(tr.system, tr.state, tr.controls, "mbc"))
        period = q
        for m in fl.modes:
            err = np.abs(lam.real - m.real_part) + np.abs(np.abs(lam.imag) - m.frequency)
            assert err.min() < 1e-6, m.name
    else:
        # rotating blades and rotating wake harmonics: exponents modulo 1/rev
        lam = np.linalg.eigvals(
            hover_constant_matrix(tr.system, tr.state, tr.controls, "rotating"))
        period = 1
    for ev in lam:
        d_im = (fl.exponents.imag - ev.imag + period / 2) % period - period / 2
        assert np.min(np.abs(fl.exponents.real - ev.real) + np.abs(d_im)) < 1e-6
    assert lam.size == fl.exponents.size


def classical_flap_exponents(gamma: float, mu: float, k_pitch: float = 0.0) -> np.ndarray:
    """beta'' + (g/8)(1 + 4/3 mu sin psi) beta' + [1 + (g/8)(4/3 mu cos psi
    + mu^2 sin 2 psi) - K (1 + 3/2 mu sin psi)] beta = 0 over one revolution, exponents
    ln(z) / 2 pi. K = 0 is the classical equation; with pitch-rate aerodynamics the flap slope
    beta is a kinematic pitch rate whose three-quarter-chord and noncirculatory lift,
    (gamma cbar / 12)(1 + pi / a) x U_T beta integrated with the moment arm x, give
    K = (gamma cbar / 12)(1 + pi / a)."""
    def f(psi, y):
        b, bd = y[:2], y[2:]
        c = gamma / 8 * (1 + 4 / 3 * mu * np.sin(psi))
        k = 1 + gamma / 8 * (4 / 3 * mu * np.cos(psi) + mu**2 * np.sin(2 * psi)) \
            - k_pitch * (1 + 1.5 * mu * np.sin(psi))
        return np.concatenate([bd, -c * bd - k * b])

    sol = solve_ivp(f, (0, 2 * np.pi), np.array([1.0, 0.0, 0.0, 1.0]), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    phi = sol.y[:, -1].reshape(2, 2).T
    return np.log(np.linalg.eigvals(phi).astype(complex)) / (2 * np.pi)


def rigid_flap_case(gamma, mu, reverse_flow, pitch_rate=False):
    return case(rotor__blades=1, rotor__pitch_rate_aerodynamics=pitch_rate,
                blade__model="rigid", blade__flap_modes=1, blade__lag_modes=0,
                blade__torsion_modes=0, blade__flap_frequency=1.0,
                rotor__lock_number=gamma, rotor__drag_coefficient=0.0,
                rotor__reverse_flow=reverse_flow, flight__advance_ratio=mu,
                flight__thrust_level=0.0, trim__mode="wind-tunnel",
                numerics__steps_per_rev=144)


def _match(eta, ref):
    """max over ref of the distance to the nearest exponent (Im modulo 1)."""
    out = 0.0
    for r in ref:
        d_im = (eta.imag - r.imag + 0.5) % 1.0 - 0.5
        out = max(out, np.min(np.abs(eta.real - r.real) + np.abs(d_im)))
    return out


@pytest.mark.parametrize("pitch_rate", [False, True])
@pytest.mark.parametrize("gamma", [8.0, 12.0])
@pytest.mark.parametrize("mu", [0.3, 0.8])
def test_rigid_flap_matches_classical_periodic_equation(gamma, mu, pitch_rate):
    cfg = rigid_flap_case(gamma, mu, reverse_flow=False, pitch_rate=pitch_rate)
    k = gamma * cfg.rotor.chord / 12 * (1 + np.pi / 6.28) if pitch_rate else 0.0
    fl = floquet(cfg)
    assert np.max(np.abs(fl.trim.state)) < 1e-12          # the periodic solution is zero
    assert _match(fl.exponents, classical_flap_exponents(gamma, mu, k)) < 2e-5   # 4.3e-6


def test_rigid_flap_reverse_flow_changes_decay_little_at_mu_03():
    for gamma in (8.0, 12.0):
        ref = classical_flap_exponents(gamma, 0.3)
        eta = floquet(rigid_flap_case(gamma, 0.3, reverse_flow=True)).exponents
        assert np.max(np.abs(np.sort(eta.real) / np.sort(ref.real) - 1)) < 0.01


def test_liouville_determinant():
    """Structural and Pitt-Peters states, mu = 0.3: |det G / exp(int tr A) - 1| is 5.7e-4 at
    the default 72 steps/rev and 7e-7 at 288 (docs/stability.md)."""
    cfg = case(flight__advance_ratio=0.3, wake__model="pitt-peters")
    assert cfg.numerics.steps_per_rev == 72
    assert floquet(cfg).liouville_error < 2e-3
    fl = floquet(cfg.replace({"numerics.steps_per_rev": 288}))
    assert fl.liouville_error < 1e-6


def test_trim_converges_and_is_periodic():
    cfg = case(flight__advance_ratio=0.3, wake__model="pitt-peters")
    tr = trim(cfg)
    assert tr.residual_norm < cfg.trim.tolerance
    # one residual per evaluation, from the start guess (|R| = 0.09) down 7 orders
    assert len(tr.residual_history) == tr.iterations + 1
    assert tr.residual_history[0] > 1e6 * tr.residual_norm
    sysm = tr.system
    x1 = propagate(sysm, tr.state[None], tr.controls[None], 0.0, cfg.numerics.steps_per_rev)
    assert np.max(np.abs(x1[0] - tr.state)) < 2e-8                        # observed 2.4e-9
    # the load residuals are divided by sigma and each below |R| < tolerance (1e-8)
    sig, tol = cfg.rotor.solidity, cfg.trim.tolerance
    assert abs(tr.loads["CT"] / sig - cfg.flight.thrust_level) < tol      # observed 3.5e-10
    assert abs(tr.loads["CMx"]) < sig * tol and abs(tr.loads["CMy"]) < sig * tol   # 7e-12
    a_s = tr.controls[3]
    prop = tr.loads["CT"] * np.sin(a_s) - tr.loads["CH"] * np.cos(a_s)
    assert abs(prop - 0.5 * 0.09 * cfg.flight.flat_plate_area) < sig * tol   # 1.7e-10


def test_hover_propulsive_trim_has_no_cyclic_and_bemt_collective():
    """Against classical blade-element momentum theory, i.e. without pitch-rate terms."""
    cfg = case(blade__torsion_modes=0, rotor__pitch_rate_aerodynamics=False)
    tr = trim(cfg)
    assert np.max(np.abs(tr.controls[1:])) < 1e-6
    sig, a, ct_s = 0.05, 6.28, 0.1
    lam = np.sqrt(sig * ct_s / 2)
    theta0 = 3 * (2 * ct_s / a + lam / 2)                  # blade-element momentum, hover
    assert abs(tr.controls[0] / theta0 - 1) < 0.01         # observed 0.4 %
    assert abs(tr.uniform_inflow - lam) < 1e-9             # momentum theory held (5e-12)


def test_trim_failure_raises_with_history():
    cfg = case(flight__advance_ratio=0.3, trim__max_iterations=2)
    with pytest.raises(TrimError) as info:
        trim(cfg)
    assert len(info.value.residual_history) == 3
    assert "did not converge in 2 iterations" in str(info.value)
    assert "|R| over 3 evaluations" in str(info.value)


@pytest.mark.parametrize("pitch_rate", [False, True])
@pytest.mark.parametrize("mu", [1.0, 1.3, 1.6, 2.0])
def test_rigid_flap_at_high_advance_ratio_matches_periodic_equation(mu, pitch_rate):
    """Slowed-rotor range: the centrally hinged rigid blade at zero pitch against the periodic
    flapping equation integrated above (scipy), through the point where it turns unstable
    (between mu = 1.3 and 1.6 at gamma = 8)."""
    gamma = 8.0
    cfg = rigid_flap_case(gamma, mu, reverse_flow=False, pitch_rate=pitch_rate)
    k = gamma * cfg.rotor.chord / 12 * (1 + np.pi / 6.28) if pitch_rate else 0.0
    ref = classical_flap_exponents(gamma, mu, k)
    fl = floquet(cfg)
    assert _match(fl.exponents, ref) < 2e-5                                      # 4.3e-6
    assert (fl.exponents.real.max() > 0) == (ref.real.max() > 0)
    if mu >= 1.6:
        assert fl.exponents.real.max() > 0.05          # unstable, as the equation says
    if mu <= 1.3:
        assert fl.exponents.real.max() < -0.05


def test_zero_pitch_hover_decay_rates_through_the_cli(capsys):
    """Zero thrust in hover with uniform inflow (the momentum residual is singular there in its
    textbook form): rigid, centrally hinged flap and lag blade at zero pitch and inflow. The
    flap decays at (gamma/16)(1 + Cd0/a) (lift slope plus drag on U_P), the lag at
    gamma Cd0 / (8 a) (profile drag on U_T), both closed forms of the linearized section."""
    import json

    from rotor_gym.cli import main as cli_main

    args = ["floquet", "--json", "--set", "wake.model=uniform", "--set",
            "trim.mode=wind-tunnel", "--set", "flight.collective=0", "--set",
            "flight.advance_ratio=0", "--set", "blade.model=rigid", "--set",
            "blade.flap_modes=1", "--set", "blade.lag_modes=1", "--set",
            "blade.torsion_modes=0", "--set", "blade.flap_frequency=1.0"]
    assert cli_main(args) in (0, None)
    out = json.loads(capsys.readouterr().out)
    gamma, cd, a = 5.0, 0.01, 6.28
    for m in out["modes"]:
        expected = -gamma / 16 * (1 + cd / a) if m["dof"] == "flap1" else -gamma * cd / (8 * a)
        assert abs(m["real_part"] / expected - 1) < 1e-5, m["mode"]
    assert {m["dof"] for m in out["modes"]} == {"flap1", "lag1"}


def test_zero_thrust_propulsive_trim_in_hover():
    """Propulsive trim at C_T = 0 in hover: the shaft tilt is inert there (held), so Newton
    stays regular and the answer is zero pitch (no thrust, no hub moments)."""
    tr = trim(case(flight__thrust_level=0.0))
    assert np.max(np.abs(tr.controls)) < 1e-7
    assert abs(tr.loads["CT"]) < 1e-10


def test_advance_ratio_range_per_inflow_model():
    from rotor_gym import ConfigError

    assert case(flight__advance_ratio=2.0).flight.advance_ratio == 2.0
    pp = case(wake__model="pitt-peters", flight__advance_ratio=2.0)
    assert (pp.wake.model, pp.flight.advance_ratio) == ("pitt-peters", 2.0)
    with pytest.raises(ConfigError, match=r"flight.advance_ratio = 1.2 .*peters-he.*\[0, 1.0\]"):
        case(wake__model="peters-he", flight__advance_ratio=1.2)
    with pytest.raises(ConfigError, match="flight.advance_ratio"):
        case(flight__advance_ratio=2.5)


@pytest.mark.parametrize("mu", [0.0, 0.4])
@pytest.mark.parametrize("wake", ["uniform", "peters-he"])
def test_moving_block_cross_validates_floquet(mu, wake):
    cfg = case(flight__advance_ratio=mu, wake__model=wake, wake__harmonics=2,
               wake__shape_functions=2)
    ex = excite(cfg, mode="lag1-regressive")
    assert ex.moving_block.good
    assert ex.relative_difference < 5e-4             # observed 3.5e-5 to 1.8e-4


def test_mode_labels_distinct_and_stable():
    fl = floquet(case())
    names = [m.name for m in fl.modes]
    assert len(fl.modes) == 18 and len(set(names)) == 18
    dofs = ("flap1", "flap2", "lag1", "lag2", "torsion1", "torsion2")
    assert {(m.dof, m.kind) for m in fl.modes} == {
        (d, k) for d in dofs for k in ("collective", "regressive", "progressive")}
    a, b = floquet(case(flight__advance_ratio=0.30)), floquet(case(flight__advance_ratio=0.32))
    for m in a.modes:
        other = b.mode(m.name)
        assert abs(other.frequency - m.frequency) < 0.02, m.name
        assert abs(other.real_part - m.real_part) < 0.01, m.name


@pytest.mark.parametrize("blades, kinds", [
    (4, {"collective", "regressive", "progressive", "differential"}),
    (5, {"collective", "regressive", "progressive", "regressive2", "progressive2"}),
    (6, {"collective", "regressive", "progressive", "regressive2", "progressive2",
         "differential"}),
])
def test_mode_labels_other_blade_counts(blades, kinds):
    fl = floquet(case(rotor__blades=blades, blade__flap_modes=1, blade__lag_modes=1,
                      blade__torsion_modes=1, numerics__steps_per_rev=12 * blades))
    labels = {(m.dof, m.kind) for m in fl.modes}
    assert labels == {(d, k) for d in ("flap1", "lag1", "torsion1") for k in kinds}
    lag_reg = fl.mode("lag1-regressive")
    assert abs(lag_reg.frequency - abs(1 - 0.7)) < 0.05     # w_lag - 1 in the fixed frame


def test_rotating_frequencies_in_hover_labels():
    """Hover, uniform inflow (no interblade coupling): collective modes sit at the rotating
    frequency, cyclic ones at w -+ 1, all with the same decay rate."""
    fl = floquet(case(blade__torsion_modes=0))
    coll = fl.mode("lag1-collective")
    assert abs(fl.mode("lag1-regressive").frequency - abs(coll.frequency - 1)) < 1e-12
    assert abs(fl.mode("lag1-progressive").frequency - (coll.frequency + 1)) < 1e-12
    assert abs(fl.mode("lag1-regressive").real_part - coll.real_part) < 1e-12


def test_floquet_of_wake_states_present():
    fl = floquet(case(wake__model="peters-he", wake__harmonics=2, wake__shape_functions=2,
                      flight__advance_ratio=0.2))
    n_wake = build_rotor(fl.system.config).wake.n_states
    wake_modes = [m for m in fl.modes if m.dof == "wake"]
    assert len(wake_modes) >= 1 and fl.transition.shape[0] == 36 + n_wake
    assert all(m.real_part < 0 for m in wake_modes)


def test_wind_tunnel_trim_with_held_uniform_inflow():
    cfg = case(trim__mode="wind-tunnel", flight__collective=0.15, flight__advance_ratio=0.2)
    tr = trim(cfg, uniform_inflow=0.03)
    assert tr.uniform_inflow == 0.03 and tr.system.uniform_inflow == 0.03
    x1 = propagate(tr.system, tr.state[None], tr.controls[None], 0.0,
                   cfg.numerics.steps_per_rev)
    assert np.max(np.abs(x1[0] - tr.state)) < 1e-7
    with pytest.raises(ValueError, match="uniform_inflow"):
        trim(case(wake__model="pitt-peters"), uniform_inflow=0.03)


def test_cli_analysis_commands_json(capsys):
    import json

    from rotor_gym.cli import main as cli_main

    assert cli_main(["floquet", "--json", "--set", "wake.model=pitt-peters",
                     "--set", "blade.torsion_modes=0", "--set", "rotor.speed_rpm=400"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"dof", "kind", "real_part", "frequency", "damping_ratio", "sigma_per_s",
            "frequency_hz"} <= set(out["modes"][0])
    assert out["trim"]["residual_norm"] < 1e-8 and "liouville_error" in out
    assert cli_main(["wake-matrices", "--harmonics", "2", "--shape-functions", "2",
                     "--skew-deg", "30", "--json"]) == 0
    wm = json.loads(capsys.readouterr().out)
    assert len(wm["state_labels"]) == 10 and np.array(wm["Lc"]).shape == (6, 6)
    assert cli_main(["wake-matrices", "--shape-functions", "0"]) == 2
    assert "wake.shape_functions" in capsys.readouterr().err


def _label_harmonic(kind: str, q: int) -> int:
    if kind == "collective":
        return 0
    if kind == "differential":
        return q // 2
    digits = kind.replace("regressive", "").replace("progressive", "")
    return int(digits) if digits else 1


@pytest.mark.parametrize("q", [1, 2, 3, 4, 5, 6, 7])
def test_mode_labels_any_blade_count_at_default_steps(q):
    """Hover, uniform inflow, the default 72 steps per revolution (rounded up to a multiple of
    Q for Q = 5 and 7). In hover the multiblade system has constant coefficients and its
    harmonics n (collective 0, cyclic n, differential Q/2) decouple; each labelled Floquet mode
    (dof, kind -> n) must match an eigenvalue of the block of harmonic n whose eigenvector's
    largest content (energy norm) is in that dof; labels are distinct; regressive and
    progressive frequencies sit at |w_R - n| and w_R + n about the collective's w_R."""
    fl = floquet(case(rotor__blades=q))
    tr = fl.trim
    sysm = tr.system
    assert sysm.steps_per_rev % q == 0 and sysm.steps_per_rev >= 72
    a = hover_constant_matrix(sysm, tr.state, tr.controls, "mbc")
    n_modes, m2 = sysm.n_modes, 2 * sysm.n_modes
    harm = np.repeat([n for _, n in mbc_kinds(q)], m2)      # harmonic of each MBC state
    blocks = {}
    for n in set(harm.tolist()):
        idx = np.flatnonzero(harm == n)
        out = np.flatnonzero(harm != n)
        assert np.abs(a[np.ix_(idx, out)]).max(initial=0.0) < 1e-9   # harmonics decouple
        blocks[n] = (idx, *np.linalg.eig(a[np.ix_(idx, idx)]))
    weight = np.sqrt(np.abs(np.diag(structural_stiffness(sysm))))   # energy norm |q| sqrt(K)
    names = [m.name for m in fl.modes]
    assert len(set(names)) == len(names) == q * n_modes      # one per conjugate pair
    for m in fl.modes:
        n = _label_harmonic(m.kind, q)
        idx, lam, vec = blocks[n]
        err = np.abs(lam.real - m.real_part) + np.abs(np.abs(lam.imag) - m.frequency)
        tol = 1e-3 * max(1.0, abs(m.exponent))
        hits = np.flatnonzero(err < tol)
        assert hits.size, m.name
        dofs = set()
        for j in hits:
            disp = np.abs(vec[:, j]).reshape(-1, m2)[:, :n_modes].sum(axis=0) * weight
            dofs.add(sysm.blade.labels[int(np.argmax(disp))])
        assert m.dof in dofs, m.name
        w_r = fl.mode(f"{m.dof}-collective").frequency
        if m.kind.startswith("progressive"):
            assert abs(m.frequency - (w_r + n)) < tol, m.name
        elif m.kind.startswith("regressive"):
            assert abs(m.frequency - abs(w_r - n)) < tol, m.name
        else:
            assert abs(m.frequency - w_r) < tol, m.name


def test_trim_error_says_why_and_keeps_the_history_short():
    hist = [1.0 / (k + 1) for k in range(61)]
    err = TrimError("trim did not converge in 60 iterations (stalled at |R| = 1.6e-02)",
                    hist, {})
    text = str(err)
    assert text.startswith("trim did not converge in 60 iterations (stalled")
    shown = text.split("evaluations: ")[1].split(", ")
    assert len(shown) == 8 and shown[4] == "..." and "|R| over 61 evaluations" in text
    assert err.residual_history == hist


def test_a_heavily_damped_wake_root_is_not_taken_for_a_structural_mode():
    """Peters-He M = 14 at mu = 0.4, C_T/sigma = 0.1, trimmed from the controls of the M = 13
    point (the study's fig6 chain). The structural/wake split once compared a
    stiffness-weighted multiblade blade part with the unweighted wake part, and a -20.4/rev
    wake root (7 % blade content, frequency 1.5/rev) took the flap1-collective label from the
    physical mode (-0.242/rev, 1.095/rev, 90 % blade content). Regression guard of that case,
    and the property behind it: every structural mode has the larger blade part."""
    from rotor_gym import load_config

    s = build_rotor(load_config(overrides={"flight.thrust_level": 0.1,
                                           "flight.advance_ratio": 0.4,
                                           "wake.harmonics": 14}))
    tr = trim(s, controls=np.array([0.27913413562474987, 0.05201645031874817,
                                    -0.20376991947423287, 0.12624136123978322]))
    fl = floquet(tr)
    m = fl.mode("flap1-collective")
    assert m.real_part == pytest.approx(-0.242, abs=0.005)
    assert m.frequency == pytest.approx(1.095, abs=0.005)
    nb = s.n_blade_states
    for mode in fl.modes:
        v = fl.eigenvectors[:, mode.index]
        if mode.dof != "wake":
            assert np.linalg.norm(v[:nb]) > np.linalg.norm(v[nb:]), mode.name
    assert all(mm.real_part > -1.0 for mm in fl.modes if mm.dof != "wake")
