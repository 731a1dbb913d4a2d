"""Conner et al. (1997) typical section with flap free play (aeroservo.models.conner).

References: validation/conner1997/parameters.toml (linear flutter 23.9 m/s, 6.1 Hz; with the
flap disconnected the section flutters at about 6.5-6.7 m/s, 4.21 Hz, the LCO onset from a small
disturbance; settled LCO 4.77 Hz at 0.30 U_F; fold of the LCO branch 0.14-0.20 U_F).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest

from aeroservo.aero.theodorsen import flap_coefficients, theodorsen_function
from aeroservo.errors import ModelError
from aeroservo.models.conner import (
    ConnerParameters,
    build_conner,
    freeplay_amplitude_ratio,
    freeplay_describing_function,
)
from aeroservo.nonlinear.lco import lco_analysis
from conftest import VALIDATION

PARAMS = VALIDATION / "conner1997" / "parameters.toml"
U_F = 23.9
SPEEDS = np.linspace(3.0, 30.0, 136)


@functools.cache
def _section():
    return build_conner(PARAMS)


def test_parameters_from_toml():
    p = ConnerParameters.from_toml(PARAMS)
    assert (p.b, p.a, p.c) == (0.127, -0.5, 0.5)
    assert p.m_t == 3.39298 and p.K_beta == 3.9
    assert p.delta == pytest.approx(2.12 * math.pi / 180.0, rel=1e-15)


def test_matrices_by_hand():
    s = _section()
    b, a, c = 0.127, -0.5, 0.5
    m_ab = 0.0003264 + b * (c - a) * 0.00395  # I_beta + b (c - a) S_beta = 8.2805e-4
    expected_m = np.array([[3.39298, 0.08587, 0.00395],
                           [0.08587, 0.01347, m_ab],
                           [0.00395, m_ab, 0.0003264]])
    np.testing.assert_allclose(s.params.mass_matrix(), expected_m, rtol=1e-15)
    assert m_ab == pytest.approx(8.2805e-4, rel=1e-12)
    np.testing.assert_array_equal(s.params.stiffness_matrix(), np.diag([2818.8, 37.34, 3.9]))
    # B = diag(2 zeta sqrt(K M)), connected uncoupled frequencies
    bh = 2 * 0.0113 * math.sqrt(2818.8 * 3.39298)
    ba = 2 * 0.01626 * math.sqrt(37.34 * 0.01347)
    bb = 2 * 0.0115 * math.sqrt(3.9 * 0.0003264)
    np.testing.assert_allclose(np.diag(s.params.damping_matrix()), [bh, ba, bb], rtol=1e-14)
    # the basis: physical coordinates, flap spring removed, spring row = beta
    np.testing.assert_array_equal(s.basis.Khh, np.diag([2818.8, 37.34, 0.0]))
    np.testing.assert_array_equal(s.basis.Mhh, expected_m)
    np.testing.assert_array_equal(s.basis.spring("flap").row, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(s.basis.dof_row(1, 3), [-1.0, 0.0, 0.0])  # tz = -h
    np.testing.assert_array_equal(s.basis.dof_row(2, 5), [0.0, 1.0, 1.0])  # ry = alpha + beta


def test_plants_are_eq6_with_and_without_the_flap_spring():
    s = _section()
    v = 12.0
    q = 0.5 * 1.225 * v * v
    r = s.rfa
    m = s.params.mass_matrix()
    mbar = m - q * (s.params.b / v) ** 2 * r.A2
    for act, kb in (("connected", 3.9), ("disconnected", 0.0)):
        p = s.plant(v, act)
        assert p.inputs == ("M_flap",)
        assert p.outputs[:3] == ("h", "alpha", "beta") and "delta_flap" in p.outputs
        k = np.diag([2818.8, 37.34, kb])
        np.testing.assert_allclose(p.A[3:6, 0:3], -np.linalg.solve(mbar, k - q * r.A0),
                                   rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(p.B[3:6, 0], np.linalg.solve(mbar, [0.0, 0.0, 1.0]),
                                   rtol=1e-12)


def test_rfa_fit_quality():
    s = _section()
    # k range: 1.5 x the connected flap frequency (19.4 Hz) at 3 m/s
    assert s.k_max == pytest.approx(2 * math.pi * 1.5 * 19.442 * 0.127 / 3.0, rel=1e-3)
    assert s.rfa.n_states == 4
    np.testing.assert_allclose(s.rfa.evaluate(0.0)[0], s.gaf(0.0), rtol=0, atol=1e-12)
    dense = np.linspace(0.0, s.k_max, 997)
    rep = s.fit_error(dense)
    assert rep.relative_error < 5e-4  # measured 2.1e-4
    low = np.geomspace(1e-3, 1.0, 200)  # the flutter and LCO range (k ~ 0.2-0.5)
    err = np.abs(s.rfa.evaluate(low) - s.gaf(low)).max() / np.abs(s.gaf(low)).max()
    assert err < 5e-3


def test_linear_flutter_connected():
    s = _section()
    pts = [p for p in s.flutter(SPEEDS, "connected") if p.kind == "flutter"]
    assert len(pts) == 1
    f = pts[0]
    # measured: 24.21 m/s, 6.080 Hz (reference 23.9 m/s, 6.1 Hz)
    assert f.speed == pytest.approx(U_F, rel=0.02)
    assert f.frequency_hz == pytest.approx(6.1, rel=0.03)
    pk = next(p for p in s.pk(SPEEDS, "connected") if p.kind == "flutter")
    assert abs(f.speed - pk.speed) / pk.speed < 2e-3
    assert abs(f.frequency_hz - pk.frequency_hz) / pk.frequency_hz < 3e-3


def test_disconnected_flutter_is_the_expected_lco_onset():
    s = _section()
    pts = [p for p in s.flutter(SPEEDS, "disconnected") if p.kind == "flutter"]
    f = pts[0]
    # measured: 6.73 m/s (0.282 U_F), 4.209 Hz; reference (derived): about 6.5-6.7 m/s,
    # 4.21 Hz (3 %)
    assert 0.26 < f.speed / U_F < 0.29
    assert f.frequency_hz == pytest.approx(4.21, rel=0.005)
    pk = next(p for p in s.pk(SPEEDS, "disconnected") if p.kind == "flutter")
    assert abs(f.speed - pk.speed) / pk.speed < 2e-3


def _conner_form(k, a, c):
    """Theodorsen's loads in the nondimensional form of Conner et al. (1997) (their Eq. 2,
    written out independently of aero/theodorsen.py): coordinates (h/b, alpha, beta), forces
    (P/b, M_alpha/b^2, M_beta/b^2) / (pi rho b^2 omega_ref^2) and time omega_ref t, divided by
    V^2 = (U/(b omega_ref))^2: the quasi-steady terms with C = 1 plus the circulatory deficit
    2 (1 - C) r (Q_v + ik Q_a)^T."""
    t = flap_coefficients(c, a=a)
    pi = math.pi
    ma = np.array([[-1.0, a, t.T1 / pi],
                   [a, -(1.0 / 8.0 + a * a), -2.0 * t.T13 / pi],
                   [t.T1 / pi, -2.0 * t.T13 / pi, t.T3 / pi**2]])
    da = np.array([[-2.0, -2.0 * (1.0 - a), (t.T4 - t.T11) / pi],
                   [1.0 + 2.0 * a, a * (1.0 - 2.0 * a),
                    (t.T8 - t.T1 + (c - a) * t.T4 + a * t.T11) / pi],
                   [-t.T12 / pi, (2.0 * t.T9 + t.T1 + (t.T12 - t.T4) * (a - 0.5)) / pi,
                    t.T11 * (t.T4 - t.T12) / (2.0 * pi**2)]])
    ka = np.array([[0.0, -2.0, -2.0 * t.T10 / pi],
                   [0.0, 1.0 + 2.0 * a, (2.0 * a * t.T10 - t.T4) / pi],
                   [0.0, -t.T12 / pi, -(t.T5 - t.T10 * (t.T4 - t.T12)) / pi**2]])
    r = np.array([1.0, -(0.5 + a), t.T12 / (2.0 * pi)])
    qv = np.array([0.0, 1.0, t.T10 / pi])
    qa = np.array([1.0, 0.5 - a, t.T11 / (2.0 * pi)])
    p = 1j * k
    return (ma * p * p + da * p + ka
            + 2.0 * (1.0 - theodorsen_function(k)) * np.outer(r, qv + p * qa))


def test_theodorsen_flap_terms_match_conner_form():
    # all nine entries (flap T-functions and signs) against Conner's nondimensional form
    s = _section()
    b, a, c = s.params.b, s.params.a, s.params.c
    col = np.array([b, 1.0, 1.0])
    row = np.array([b, b * b, b * b])
    for k in (0.0, 0.05, 0.2, 0.5, 1.0, 3.0):
        ours = s.gaf(k) * col[None, :] / row[:, None] / (2.0 * math.pi)
        ref = _conner_form(k, a, c)
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-13 * np.abs(ref).max())


def _det_flutter(p, damping, v0, f0, actuator="connected"):
    """Flutter point by det[-w^2 M + i w B + K - q Q(i w b/V)] = 0 for (V, w), exact C(k)."""
    from scipy.optimize import fsolve

    from aeroservo.aero.theodorsen import TheodorsenSection

    sec = TheodorsenSection(b=p.b, a=p.a, c=p.c)
    m, k = p.mass_matrix(), p.stiffness_matrix(actuator)
    scale = np.linalg.det(p.stiffness_matrix())

    def f(x):
        v, w = x
        d = np.linalg.det(-w * w * m + 1j * w * damping + k
                          - 0.5 * p.rho * v * v * sec.matrix(w * p.b / v)) / scale
        return [d.real, d.imag]

    (v, w), _, ier, _ = fsolve(f, [v0, 2 * math.pi * f0], full_output=True, xtol=1e-13)
    assert ier == 1
    return v, w / (2 * math.pi)


def test_exact_flutter_determinant():
    # independent of the RFA and of the p-k splines: the determinant with exact C(k)
    s = _section()
    p = s.params
    v, f = _det_flutter(p, p.damping_matrix(), 24.0, 6.1)
    pk = next(q for q in s.pk(SPEEDS, "connected") if q.kind == "flutter")
    assert pk.speed == pytest.approx(v, rel=2e-4) and pk.frequency_hz == pytest.approx(f, rel=1e-3)
    # undamped: 23.95 m/s, 6.086 Hz; parameters.toml derives 23.97 m/s, 6.09 Hz. The damped
    # 24.21 m/s (toml: 24.13) depends on the damping model, B = diag(2 zeta_i sqrt(K_i M_ii))
    v0, f0 = _det_flutter(p, np.zeros((3, 3)), 24.0, 6.1)
    assert v0 == pytest.approx(23.97, rel=2e-3) and f0 == pytest.approx(6.09, rel=2e-3)
    # disconnected (K_beta = 0): 6.731 m/s, 4.209 Hz, the root locus value
    vd, fd = _det_flutter(p, p.damping_matrix(), 6.7, 4.2, "disconnected")
    dis = next(q for q in s.flutter(SPEEDS, "disconnected") if q.kind == "flutter")
    assert dis.speed == pytest.approx(vd, rel=2e-3) and dis.frequency_hz == pytest.approx(fd,
                                                                                         rel=2e-3)


def test_freeplay_describing_function():
    n = freeplay_describing_function([0.0, 0.5, 1.0, 2.0, 1e12])
    # A = 2 delta: 1 - (2/pi)(pi/6 + sqrt(3)/4)
    np.testing.assert_allclose(n, [0.0, 0.0, 0.0, 1 - (2 / math.pi) * (math.pi / 6
                                                                       + math.sqrt(3) / 4), 1.0],
                               atol=1e-12)
    for r in (1.01, 1.3, 2.0, 10.0):
        assert freeplay_amplitude_ratio(float(freeplay_describing_function(r))) == \
            pytest.approx(r, rel=1e-9)
    with pytest.raises(ModelError, match="stiffness_ratio"):
        freeplay_amplitude_ratio(1.0)


@pytest.mark.parametrize("u_over_uf,guess,f_sim", [(0.2874, (0.09, 4.8), 4.752),
                                                   (0.5795, (0.3, 11.0), 10.895)])
def test_simulated_lco_is_the_harmonic_balance_cycle(u_over_uf, guess, f_sim):
    # the settled LCO of the time simulation (RFA, event-driven integration) against the
    # describing function on the exact Theodorsen matrix: same frequency to < 1 %, plunge and
    # pitch RMS to < 10 % (first harmonic only). At the onset (0.2874 U_F) the cycle has
    # N/K_beta = 0.088 and 4.78 Hz: the LCO frequency at the onset is not the 4.21 Hz of the
    # K_beta = 0 system, whose flutter only starts the growth inside the gap.
    s = _section()
    v = u_over_uf * U_F
    hb = s.harmonic_balance(v, stiffness_ratio=guess[0], frequency_hz=guess[1])
    an = lco_analysis(s.simulate(v))
    assert an["beta"].status == "lco"
    assert an["beta"].frequency_hz == pytest.approx(f_sim, rel=2e-3)
    assert hb.frequency_hz == pytest.approx(an["beta"].frequency_hz, rel=0.01)
    amp = hb.amplitude_ratio * s.params.delta
    for i, name in ((0, "h"), (1, "alpha")):
        assert abs(hb.shape[i]) * amp / math.sqrt(2) == pytest.approx(an[name].rms, rel=0.1)
    if u_over_uf < 0.3:
        assert 0.08 < hb.stiffness_ratio < 0.1 and hb.frequency_hz > 1.1 * 4.21


def test_onset_cycle_at_the_disconnected_flutter_speed():
    # describing function: at the K_beta = 0 flutter speed the stable cycle already has
    # A = 1.22 delta and 4.77 Hz (the flutter speed of the equivalent linear system first
    # falls with N, to 3.8 m/s at N = 0.05 K_beta, then rises through 6.73 m/s again)
    s = _section()
    dis = next(q for q in s.flutter(SPEEDS, "disconnected") if q.kind == "flutter")
    hb = s.harmonic_balance(dis.speed)
    assert hb.amplitude_ratio == pytest.approx(1.215, abs=0.01)
    assert hb.frequency_hz == pytest.approx(4.77, abs=0.02)


def test_lco_branch_fold_and_bistability():
    # the describing-function branch folds at 3.82 m/s (0.160 U_F), N = 0.050 K_beta,
    # 4.50 Hz: below the small-disturbance onset (0.28 U_F) a large disturbance reaches a
    # stable cycle, a small one decays (the experiment shows LCO from about 0.23 U_F)
    from aeroservo.validation.conner_case import lco_fold

    s = _section()
    v, n, f = lco_fold(s)
    assert v / U_F == pytest.approx(0.160, abs=0.002)
    assert n == pytest.approx(0.0505, abs=0.001) and f == pytest.approx(4.50, abs=0.01)
    u = 0.2674 * U_F
    small = lco_analysis(s.simulate(u), ["beta"])["beta"]
    large = lco_analysis(s.simulate(u, disturbance=3.0), ["beta"])["beta"]
    assert small.status == "decaying"
    assert large.status == "lco"
    hb = s.harmonic_balance(u)
    assert large.frequency_hz == pytest.approx(hb.frequency_hz, rel=0.01)


def test_settled_lco_scales_with_the_gap():
    # a periodic LCO on the high-plunge branch (0.45 U_F); at 0.49-0.53 U_F our response is
    # irregular (the branch change), see the validation case
    s = _section()
    v = 0.45 * U_F
    gap = s.params.delta
    factor = 1.7
    r1 = s.simulate(v)
    r2 = s.simulate(v, gap=factor * gap)
    a1 = lco_analysis(r1)
    a2 = lco_analysis(r2)
    for name in ("h", "alpha", "beta"):
        assert a1[name].status == "lco", a1[name].reason
        assert a1[name].frequency_hz == pytest.approx(4.98, rel=0.02)
        y1, y2 = r1[name], r2[name] / factor
        assert np.abs(y1 - y2).max() <= 1e-9 * np.abs(y1).max()
        assert a2[name].amplitude / factor == pytest.approx(a1[name].amplitude, rel=1e-9)
    # outside the gap: the flap oscillates beyond +-delta
    assert a1["beta"].amplitude > gap


def test_below_the_onset_a_small_disturbance_decays():
    s = _section()
    r = s.simulate(0.25 * U_F, duration=40.0)
    assert lco_analysis(r, ["beta"])["beta"].status in ("decaying", "steady")


def test_experiment_speeds_merge_the_three_files():
    from aeroservo.validation.conner_case import experiment, experiment_speeds

    exp = experiment(VALIDATION / "conner1997")
    pts = experiment_speeds(exp)
    assert len(pts) == 14
    assert [p["alpha"] is None for p in pts].count(True) == 1  # no pitch point near 0.625
    assert pts[0]["u_over_uf"] == pytest.approx((0.2294 + 0.2341 + 0.2325) / 3)
    assert (pts[0]["alpha"], pts[0]["beta"], pts[0]["h"]) == (0.0320, 0.2720, 0.0377)


@pytest.mark.parametrize(
    "change,message",
    [
        ({"K_beta": -1.0}, "ConnerParameters.K_beta"),
        ({"zeta_h": -0.1}, "ConnerParameters.zeta_h"),
        ({"c": 1.0}, "ConnerParameters.c"),
        ({"I_beta": float("nan")}, "ConnerParameters.I_beta"),
        ({"S_alpha": 1.0}, "not positive definite"),
    ],
)
def test_bad_parameters(change, message):
    p = ConnerParameters.from_toml(PARAMS)
    with pytest.raises(ModelError, match=message):
        dataclasses.replace(p, **change)


def test_bad_input(tmp_path):
    s = _section()
    with pytest.raises(ModelError, match="actuator 'free'"):
        s.plant(10.0, "free")
    with pytest.raises(ModelError, match="speed"):
        s.plant(-1.0)
    with pytest.raises(ModelError, match="dt"):
        s.simulate(10.0, duration=1.0, dt=0.5)
    with pytest.raises(ModelError, match="gap"):
        s.simulate(10.0, gap=0.0)
    with pytest.raises(ModelError, match="cannot read"):
        ConnerParameters.from_toml(tmp_path / "missing.toml")
    with pytest.raises(ModelError, match="parameters: expected ConnerParameters"):
        build_conner(3.9)
    bad = tmp_path / "p.toml"
    bad.write_text(PARAMS.read_text().replace("K_beta = 3.9", "K_b = 3.9"))
    with pytest.raises(ModelError, match=r"\[stiffness\] lacks \['K_beta'\]"):
        ConnerParameters.from_toml(bad)


def test_a_run_continued_from_its_last_state_is_the_longer_run():
    # the wind-tunnel sweeps start each speed from the previous run's last state: at one
    # speed, 4 s then 4 s more from the last state are the 8 s run (exact integration)
    s = _section()
    v = 0.45 * U_F
    whole = s.simulate(v, duration=8.0, return_states=True)
    first = s.simulate(v, duration=4.0, return_states=True)
    second = s.simulate(v, duration=4.0, state=first.x[-1], return_states=True)
    n = first.t.size
    joined = np.concatenate([first.y, second.y[1:]])
    assert joined.shape == whole.y.shape
    scale = np.abs(whole.y).max(axis=0)
    assert (np.abs(joined - whole.y).max(axis=0) <= 1e-8 * scale).all()
    np.testing.assert_allclose(second.x[0], whole.x[n - 1], rtol=0, atol=1e-12)
    # and a state from another speed is accepted (same plant layout at every speed)
    other = s.simulate(0.6 * U_F, duration=2.0, state=first.x[-1])
    assert other.status == "ok"


def test_bad_state():
    s = _section()
    with pytest.raises(ModelError, match=r"state: expected \d+ finite values"):
        s.simulate(10.0, duration=1.0, state=[0.0, 1.0])
    x = np.zeros(s.plant(10.0).n_states)
    x[0] = np.nan
    with pytest.raises(ModelError, match="state: expected"):
        s.simulate(10.0, duration=1.0, state=x)


def test_experiment_switch():
    from aeroservo.validation.conner_case import experiment, experiment_switch

    exp = experiment(VALIDATION / "conner1997")
    assert experiment_switch(exp) == (0.5561, 0.5789)
    flat = {**exp, "h": (np.array([0.3, 0.5]), np.array([0.1, 0.09]))}
    assert experiment_switch(flat) is None


def _point(u, status, rms, start="release"):
    from aeroservo.nonlinear.lco import LCO
    from aeroservo.validation.conner_case import LCOPoint

    gap = _section().params.delta
    scale = {"beta": 2 * gap, "alpha": 2 * gap, "h": 0.01}
    lco = {n: LCO(n, status, 1.0, rms[n] * scale[n], 0.0, 5.0, 0.0, 10, 50.0, 100.0)
           for n in ("beta", "alpha", "h")}
    return LCOPoint(u, u * U_F, lco, 0, 0.0, start, np.zeros(3))


def test_compare_series_rules():
    # which cycle is compared, and which points are left out of the RMS tolerances
    from aeroservo.validation.conner_case import compare_series

    gap = _section().params.delta
    pts = [{"u_over_uf": u, "beta": 0.4, "alpha": 0.05, "h": h}
           for u, h in ((0.25, 0.04), (0.40, 0.12), (0.54, 0.12), (0.60, 0.016))]
    lo = {"beta": 0.40, "alpha": 0.05, "h": 0.2}
    hi = {"beta": 0.55, "alpha": 0.06, "h": 0.02}
    up = [_point(0.25, "decaying", lo), _point(0.40, "lco", lo), _point(0.54, "lco", hi),
          _point(0.60, "lco", hi)]
    down = [_point(0.25, "lco", lo, "continued"), _point(0.40, "lco", lo, "continued"),
            _point(0.54, "lco", hi, "continued"), _point(0.60, "lco", hi, "continued")]
    rows = compare_series(pts, up, down, gap, switch=0.52, exp_switch=(0.5561, 0.5789))
    r25, r40, r54, r60 = rows
    # below the small-disturbance onset: the continued (downward) cycle, a hysteresis point
    assert r25["sweep"] == "down" and r25["hysteresis"] and not r25["compared"]
    assert r25["rms_beta"] == pytest.approx(0.40) and r25["rms_beta_up"] == 0.0
    assert r40["sweep"] == "up" and r40["compared"] and not r40["hysteresis"]
    assert r40["rel_h"] == pytest.approx(0.2 / 0.12 - 1.0)
    # between our switch (0.52) and the experiment's (0.556-0.579): other branch, left out
    assert not r54["compared"] and not r54["hysteresis"]
    assert r60["compared"] and r60["rel_beta"] == pytest.approx(0.55 / 0.4 - 1.0)


def test_fold_of_the_branch_continued_downward():
    # from the cycle at 0.232 U_F (reached from an existing LCO) the speed is stepped down
    # until the cycle dies: the fold, bisected; the describing function's fold (first
    # harmonic, exact Theodorsen) is at 0.160 U_F, the reference range 0.14-0.20
    from aeroservo.validation.conner_case import (
        lco_point,
        sustained_fold,
        wind_tunnel_sweep,
    )

    s = _section()
    start = lco_point(s, 0.2674, U_F, disturbance=3.0)
    assert start.status == "lco"
    (at_232,) = wind_tunnel_sweep(s, [0.2320], U_F, start=start)
    assert at_232.status == "lco" and at_232.start == "continued"
    fold, runs = sustained_fold(s, at_232, U_F)
    assert all(r.start == "continued" for r in runs)
    assert not runs[-1].sustained or any(not r.sustained for r in runs)
    # measured: 0.1726 U_F
    assert 0.165 < fold < 0.18
    lowest = min(r.u_over_uf for r in runs if r.sustained)
    assert abs(lowest - fold) <= 0.0025
    assert lowest > 0.160  # above the describing function's fold


def test_onset_from_a_small_disturbance_is_the_disconnected_flutter_speed():
    from aeroservo.validation.conner_case import lco_onset, lco_point

    s = _section()
    below, above = lco_point(s, 0.27, U_F), lco_point(s, 0.29, U_F)
    assert not below.sustained and above.sustained
    onset, runs = lco_onset(s, below, above, U_F)
    assert all(r.start == "release" for r in runs)
    dis = next(q for q in s.flutter(SPEEDS, "disconnected") if q.kind == "flutter")
    # measured 0.2827 against the K_beta = 0 flutter speed 0.2818 U_F
    assert abs(onset - dis.speed / U_F) < 0.0025
    with pytest.raises(ModelError, match="onset bracket"):
        lco_onset(s, above, below, U_F)


@pytest.mark.slow
def test_validation_case():
    from aeroservo.validation.conner_case import conner_case

    res = {r.quantity: r for r in conner_case()}
    assert set(res) == {
        "linear_flutter_speed", "linear_flutter_frequency", "linear_flutter_speed_pk",
        "linear_flutter_frequency_pk", "disconnected_flutter_frequency",
        "lco_frequency_at_0p30", "lco_onset_ratio", "lco_fold_ratio", "branch_switch_ratio",
        "branch_switch_ratio_down", "plunge_rms_after_over_before_switch",
        "plunge_rms_ratio_min", "plunge_rms_ratio_max", "rms_beta_max_error",
        "rms_alpha_max_error", "harmonic_frequency_error_max",
        "harmonic_beta_amplitude_error_max", "harmonic1_beta_amplitude_error_max",
        "harmonic_lco_fold_ratio", "harmonic_branch_jump_ratio",
        "harmonic1_branch_jump_ratio", "harmonic_symmetry_breaking_ratio"}
    failed = [(q, r.value) for q, r in res.items() if not r.passed]
    # the two known failures of the first-harmonic model (tests/validation/test_status.py)
    assert sorted(q for q, _ in failed) == ["harmonic1_beta_amplitude_error_max",
                                            "harmonic1_branch_jump_ratio"]
    # measured 4.769 Hz, 0.2827, 0.1726, 0.5304 / 0.5265 U_F, drop 7.1 x, plunge 1.19-1.97 x,
    # flap 13 %, pitch 29.8 %
    assert res["lco_frequency_at_0p30"].value == pytest.approx(4.77, rel=0.005)
    assert res["branch_switch_ratio"].value > res["branch_switch_ratio_down"].value - 0.01
    rows = res["rms_beta_max_error"].series
    assert len(rows) == 14
    for r in rows:
        for name in ("beta", "alpha", "h"):
            assert r[f"rms_{name}"] == r[f"rms_{name}_{r['sweep']}"]
    # the bistable band: below the small-disturbance onset only the downward sweep holds a
    # cycle, the two sweeps differ there and the rows say so
    low = [r for r in rows if r["u_over_uf"] < 0.28]
    assert low and all(r["hysteresis"] and r["sweep"] == "down" and r["status_up"] in
                       ("decaying", "steady") for r in low)
    # above 0.30 U_F both sweeps agree away from the switch
    assert all(not r["hysteresis"] for r in rows if r["u_over_uf"] > 0.3)
    # the plunge collapses on the high-frequency branch
    assert all(r["frequency_hz"] > 10.0 for r in rows if r["u_over_uf"] > 0.55)


def test_plot_lco_rms(tmp_path):
    from aeroservo.plots import plot_lco_rms
    from aeroservo.validation.conner_case import experiment

    exp = experiment(VALIDATION / "conner1997")
    rows = [{"u_over_uf": u, "rms_beta": 0.4, "rms_alpha": 0.05, "rms_h": None}
            for u in (0.3, 0.5, 0.9)]
    path = tmp_path / "figs" / "lco.png"
    fig = plot_lco_rms(rows, exp, path)
    assert path.stat().st_size > 0 and len(fig.axes) == 3
    assert not list(path.parent.glob(".*.tmp"))
    with pytest.raises(ModelError, match=r"series\[0\]: expected a mapping with key 'rms_h'"):
        plot_lco_rms([{"u_over_uf": 0.3, "rms_beta": 0.4, "rms_alpha": 0.05}], exp)
    with pytest.raises(ModelError, match="experiment: unknown outputs"):
        plot_lco_rms(rows, {"theta": ([0.3], [0.1])})
