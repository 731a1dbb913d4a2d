"""LCO analysis of time histories (aeroservo.nonlinear.lco)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from aeroservo.ase import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.nonlinear import (
    LCO,
    Episode,
    FreePlay,
    analyze_lco,
    lco_analysis,
    oscillation_episodes,
    simulate,
)

TWO_PI = 2.0 * math.pi


def fine_t(t_end: float = 40.0, n: int = 80001) -> np.ndarray:
    return np.linspace(0.0, t_end, n)


# --------------------------------------------------------------------------------------------
# periodic waveforms


def test_sine_amplitude_rms_mean_frequency():
    t = fine_t()
    f, amp, mean = 1.3, 2.5, -0.7
    r = analyze_lco(t, mean + amp * np.sin(TWO_PI * f * t + 0.4), output="theta")
    assert isinstance(r, LCO) and r.output == "theta"
    assert r.status == "lco" and r.settled
    assert r.amplitude == pytest.approx(amp, rel=1e-9)
    assert r.rms == pytest.approx(amp / math.sqrt(2.0), rel=1e-9)
    assert r.mean == pytest.approx(mean, abs=1e-9 * amp)
    assert r.frequency_hz == pytest.approx(f, rel=1e-6)
    assert abs(r.growth_rate) < 1e-9
    # the default window is the last half: whole cycles inside [20, 40]
    assert 20.0 <= r.t_start < 20.0 + 1 / f and 40.0 - 1 / f < r.t_end <= 40.0
    assert r.cycles == round((r.t_end - r.t_start) * f) == 25


def test_coarse_sampling_still_settled():
    # 15 samples per cycle: the refined extremes keep the cycle amplitudes within rtol
    t = np.linspace(0.0, 60.0, 1201)
    r = analyze_lco(t, np.sin(TWO_PI * 1.3 * t))
    assert r.status == "lco"
    assert r.amplitude == pytest.approx(1.0, rel=1e-3)
    assert r.frequency_hz == pytest.approx(1.3, rel=1e-4)


def test_clipped_wave():
    t = fine_t()
    f, clip = 0.9, 0.6
    y = np.clip(np.sin(TWO_PI * f * t), -clip, clip)
    r = analyze_lco(t, y)
    assert r.status == "lco"
    assert r.amplitude == pytest.approx(clip, rel=1e-12)  # flat tops: no parabolic overshoot
    assert r.frequency_hz == pytest.approx(f, rel=1e-6)
    assert abs(r.mean) < 1e-6
    ms, _ = quad(lambda s: min(abs(math.sin(s)), clip) ** 2, 0.0, math.pi, points=[
        math.asin(clip), math.pi - math.asin(clip)])
    assert r.rms == pytest.approx(math.sqrt(ms / math.pi), rel=1e-5)


def test_small_ripple_at_the_crossings_makes_no_extra_cycles():
    # a ripple of 6 % at 40 f, steeper than the wave at its crossings (2.4 w > 2 w) and against
    # it at the upward ones: the signal crosses its mean upward more than once per period, the
    # hysteresis keeps one cycle
    t = fine_t(30.0, 120001)
    f = 0.5
    wave = lambda s: np.tanh(2.0 * np.sin(s)) - 0.06 * np.sin(40 * s)  # noqa: E731
    r = analyze_lco(t, wave(TWO_PI * f * t))
    assert r.status == "lco"
    assert r.frequency_hz == pytest.approx(f, rel=1e-6)
    assert r.cycles >= 6 and r.cycles == round((r.t_end - r.t_start) * f)  # 7.5 periods
    assert "crossings of the mean" not in r.reason  # one crossing per period, no regrouping
    assert r.amplitude == pytest.approx(0.5 * np.ptp(wave(np.linspace(0, TWO_PI, 400001))),
                                        rel=1e-6)


def test_harmonics_and_mean():
    t = fine_t()
    f, c0 = 1.1, 3.0
    wave = lambda s: (c0 + np.sin(s) + 0.4 * np.sin(2 * s + 1.0)  # noqa: E731
                      + 0.2 * np.cos(3 * s))
    r = analyze_lco(t, wave(TWO_PI * f * t))
    dense = wave(np.linspace(0.0, TWO_PI, 400001))
    assert r.status == "lco"
    assert r.frequency_hz == pytest.approx(f, rel=1e-6)
    assert r.mean == pytest.approx(c0, rel=1e-9)
    assert r.rms == pytest.approx(math.sqrt((1 + 0.4**2 + 0.2**2) / 2), rel=1e-7)
    assert r.amplitude == pytest.approx(0.5 * np.ptp(dense), rel=1e-8)


def test_period_doubled_signal_reports_the_true_fundamental():
    # sin(wt) + 0.3 sin(wt/2) crosses its mean upward every 2 pi/w with cycles of equal
    # peak-to-peak and period (point-symmetric pairs): only their shape reveals period 2
    t = fine_t(60.0, 120001)
    w = TWO_PI * 1.0
    y = np.sin(w * t) + 0.3 * np.sin(0.5 * w * t)
    r = analyze_lco(t, y)
    assert r.status == "lco"
    assert r.frequency_hz == pytest.approx(0.5, rel=1e-6)
    # 15 periods in [30, 60]; the last crossing, at the end of the record, is not confirmed
    assert r.cycles == 14 == round((r.t_end - r.t_start) * 0.5)
    dense = np.linspace(0.0, 4 * math.pi, 400001)
    assert r.amplitude == pytest.approx(
        0.5 * np.ptp(np.sin(dense) + 0.3 * np.sin(0.5 * dense)), rel=1e-8)


def test_period_doubling_needs_enough_cycles():
    # 5 crossing cycles in the window: period 2 is recognised, but 2 whole cycles are too few
    t = np.linspace(0.0, 12.0, 24001)
    y = np.sin(TWO_PI * t) + 0.3 * np.sin(math.pi * t)
    r = analyze_lco(t, y)
    assert r.status == "irregular" and r.cycles == 2
    assert r.frequency_hz == pytest.approx(0.5, rel=1e-6)
    assert "need 3" in r.reason


@pytest.mark.parametrize("sigma", [-0.08, -0.02, 0.02, 0.06])
def test_decaying_and_growing_sines(sigma):
    t = fine_t(60.0, 120001)
    f = 0.8
    y = 0.4 + np.exp(sigma * t) * np.sin(TWO_PI * f * t + 0.3)
    r = analyze_lco(t, y)
    assert r.status == ("growing" if sigma > 0 else "decaying")
    assert not r.settled
    assert r.growth_rate == pytest.approx(sigma, rel=1e-2)
    assert r.frequency_hz == pytest.approx(f, rel=1e-3)


def test_slow_decay_within_rtol_is_settled_and_beyond_is_decaying():
    t = fine_t(200.0, 200001)
    for sigma, status in ((-1e-6, "lco"), (-1e-4, "decaying")):
        r = analyze_lco(t, np.exp(sigma * t) * np.sin(TWO_PI * t))
        # |g| L = 1e-4 and 1e-2 against rtol 1e-3
        assert r.status == status, r.reason


def test_drifting_centre_is_not_settled():
    # constant amplitude and period, but the centre moves by 1 % of the amplitude per cycle
    t = fine_t()
    r = analyze_lco(t, np.sin(TWO_PI * t) + 0.01 * t)
    assert r.status == "irregular", r.reason
    # the crossings of a fixed level advance by about 0.01 / w per cycle
    assert r.frequency_hz == pytest.approx(1.0 + 0.01 / TWO_PI, rel=2e-4)
    assert r.mean == pytest.approx(0.01 * 0.5 * (r.t_start + r.t_end), rel=1e-3)


def test_constant_and_zero_are_steady():
    t = fine_t(10.0, 1001)
    for value in (0.0, 2.5):
        r = analyze_lco(t, np.full_like(t, value))
        assert r.status == "steady" and not r.settled
        assert r.amplitude == 0.0 and r.rms == 0.0 and r.mean == value
        assert r.frequency_hz is None and r.growth_rate is None and r.cycles == 0


def test_floor():
    t = fine_t(20.0, 20001)
    y = 1.0 + 1e-4 * np.sin(TWO_PI * t)
    assert analyze_lco(t, y, floor=2e-4).status == "steady"
    r = analyze_lco(t, y, floor=1e-5)
    assert r.status == "lco" and r.amplitude == pytest.approx(1e-4, rel=1e-6)
    # the default floor is relative to max|y|: 1e-12 on a signal of 1 is round-off level
    assert analyze_lco(t, 1.0 + 1e-12 * np.sin(TWO_PI * t)).status == "steady"
    assert analyze_lco(t, 1e-12 * np.sin(TWO_PI * t)).status == "lco"


def test_quasi_periodic_is_irregular():
    t = fine_t(100.0, 100001)
    y = np.sin(TWO_PI * t) + 0.3 * np.sin(TWO_PI * math.sqrt(2.0) * t)
    r = analyze_lco(t, y)
    assert r.status == "irregular" and r.cycles >= 3
    assert "no monotone trend" in r.reason


def test_drift_without_oscillation_is_irregular_with_no_cycles():
    t = fine_t(10.0, 1001)
    r = analyze_lco(t, 1.0 - np.exp(-t))
    assert r.status == "irregular" and r.cycles == 0
    assert r.frequency_hz is None and r.growth_rate is None
    assert r.amplitude == pytest.approx(0.5 * (np.exp(-5.0) - np.exp(-10.0)), rel=1e-12)


def test_window_selects_the_part_analysed():
    t = fine_t(40.0, 40001)
    y = np.where(t < 20.0, np.sin(TWO_PI * t), 2.0 * np.sin(TWO_PI * 2.0 * t))
    early = analyze_lco(t, y, window=(0.0, 19.0))
    assert early.amplitude == pytest.approx(1.0, rel=1e-6)
    assert early.frequency_hz == pytest.approx(1.0, rel=1e-6) and early.t_end <= 19.0
    late = analyze_lco(t, y, settle_fraction=0.6)
    assert late.amplitude == pytest.approx(2.0, rel=1e-6)
    assert late.frequency_hz == pytest.approx(2.0, rel=1e-6) and late.t_start >= 24.0


def test_nonuniform_sampling():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 30.0, 60000))
    r = analyze_lco(t, 0.2 + np.sin(TWO_PI * 0.7 * t))
    assert r.status == "lco"
    assert r.frequency_hz == pytest.approx(0.7, rel=1e-6)
    assert r.amplitude == pytest.approx(1.0, rel=1e-6)
    assert r.mean == pytest.approx(0.2, abs=1e-6)


# --------------------------------------------------------------------------------------------
# properties


T_PROP = np.linspace(0.0, 30.0, 30001)


def harmonic_wave(t, f, c):
    s = TWO_PI * f * t
    return c[0] + np.sin(s) + c[1] * np.sin(2 * s + c[2]) + c[3] * np.cos(3 * s)


coeffs = st.tuples(st.floats(-2.0, 2.0), st.floats(0.0, 0.3), st.floats(0.0, 6.0),
                   st.floats(0.0, 0.2))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(gain=st.floats(1e-3, 1e3).flatmap(lambda g: st.sampled_from([g, -g])), c=coeffs)
@example(gain=-1.0, c=(0.0, 0.2890625, 0.75, 0.1875))
def test_amplitude_scales_linearly_with_a_gain(gain, c):
    y = harmonic_wave(T_PROP, 1.0, c)
    ref = analyze_lco(T_PROP, y)
    r = analyze_lco(T_PROP, gain * y)
    assert r.status == ref.status == "lco"
    assert r.amplitude == pytest.approx(abs(gain) * ref.amplitude, rel=1e-9)
    # a negative gain turns the cycles (upward crossings) by half a period: the RMS is then
    # taken over another window of whole cycles, equal only to the sampling error (~1e-9)
    assert r.rms == pytest.approx(abs(gain) * ref.rms, rel=1e-9 if gain > 0 else 1e-7)
    assert r.mean == pytest.approx(gain * ref.mean, rel=1e-6, abs=1e-9 * abs(gain))
    assert r.frequency_hz == pytest.approx(ref.frequency_hz, rel=1e-9)


@settings(max_examples=25, deadline=None)
@given(shift=st.floats(-1e3, 1e3), c=coeffs)
def test_invariant_to_a_time_shift(shift, c):
    y = harmonic_wave(T_PROP, 1.0, c)
    ref = analyze_lco(T_PROP, y)
    r = analyze_lco(T_PROP + shift, y)
    assert r.status == ref.status == "lco"
    assert r.amplitude == pytest.approx(ref.amplitude, rel=1e-9)
    assert r.mean == pytest.approx(ref.mean, rel=1e-9, abs=1e-9)
    assert r.frequency_hz == pytest.approx(ref.frequency_hz, rel=1e-8)
    assert r.t_start == pytest.approx(ref.t_start + shift, abs=1e-9 * (1 + abs(shift)))
    assert r.cycles == ref.cycles


@settings(max_examples=30, deadline=None)
@given(f=st.floats(0.3, 5.0), phase=st.floats(0.0, 6.3), c=coeffs)
def test_frequency_and_moments_of_random_periodic_waves(f, phase, c):
    y = harmonic_wave(T_PROP + phase / (TWO_PI * f), f, c)
    r = analyze_lco(T_PROP, y)
    assert r.status == "lco"
    assert r.frequency_hz == pytest.approx(f, rel=1e-6)
    assert r.mean == pytest.approx(c[0], abs=1e-6)
    assert r.rms == pytest.approx(math.sqrt((1 + c[1] ** 2 + c[3] ** 2) / 2), rel=1e-6)
    # whole cycles of the last 15 s; a crossing exactly at the window's start or end is not
    # confirmed by the hysteresis
    assert math.floor(15.0 * f) - 2 <= r.cycles == round((r.t_end - r.t_start) * f)


# --------------------------------------------------------------------------------------------
# episodes


def two_bursts():
    t = np.linspace(0.0, 100.0, 50001)
    centre = 0.02 * t - 0.5  # slow command ramp
    envelope = 0.3 * ((t > 20) & (t < 35)) + 0.15 * ((t > 60) & (t < 70))
    return t, centre + envelope * np.sin(TWO_PI * 2.0 * t)


def test_oscillation_episodes_on_a_ramped_centre():
    t, y = two_bursts()
    eps = oscillation_episodes(t, y, output="p", min_amplitude=0.05)
    assert len(eps) == 2 and all(isinstance(e, Episode) for e in eps)
    first, second = eps
    assert first.output == "p"
    assert 20.0 <= first.t_start < 20.6 and 34.4 < first.t_end <= 35.0
    assert 60.0 <= second.t_start < 60.6 and 69.4 < second.t_end <= 70.0
    assert first.amplitude == pytest.approx(0.3, rel=1e-3)
    assert second.amplitude == pytest.approx(0.15, rel=1e-3)
    for e in eps:
        assert e.frequency_hz == pytest.approx(2.0, rel=1e-3)
        assert e.center == pytest.approx(0.02 * 0.5 * (e.t_start + e.t_end) - 0.5, abs=1e-3)
        assert e.cycles == round((e.t_end - e.t_start) * 2.0)
    # thresholds: only the larger burst, none, and too few cycles
    assert [e.t_start for e in oscillation_episodes(t, y, min_amplitude=0.2)] == [
        first.t_start]
    assert oscillation_episodes(t, y, min_amplitude=0.4) == []
    assert len(oscillation_episodes(t, y, min_amplitude=0.05, min_cycles=25)) == 1


def test_no_episode_on_a_pure_ramp():
    t = np.linspace(0.0, 10.0, 1001)
    assert oscillation_episodes(t, 3.0 * t, min_amplitude=1e-6) == []


# --------------------------------------------------------------------------------------------
# bad input


def test_bad_input_raises_model_error_naming_the_item():
    t = np.linspace(0.0, 10.0, 101)
    y = np.sin(t)
    bad = y.copy()
    bad[50] = np.nan
    with pytest.raises(ModelError, match=r"'alpha'.*non-finite value nan at t = 5\.0"):
        analyze_lco(t, bad, output="alpha")
    with pytest.raises(ModelError, match=r"'alpha'.*strictly increasing"):
        analyze_lco(t[::-1], y, output="alpha")
    with pytest.raises(ModelError, match=r"t\[3\] = inf is not finite"):
        analyze_lco(np.where(np.arange(101) == 3, np.inf, t), y)
    with pytest.raises(ModelError, match="y has 100 samples, t has 101"):
        analyze_lco(t, y[:-1])
    with pytest.raises(ModelError, match=r"window \[20\.0, 30\.0\] holds 0 samples"):
        analyze_lco(t, y, window=(20.0, 30.0))
    with pytest.raises(ModelError, match="t_end > t_start"):
        analyze_lco(t, y, window=(5.0, 5.0))
    with pytest.raises(ModelError, match="rtol must be in"):
        analyze_lco(t, y, rtol=0.0)
    with pytest.raises(ModelError, match="settle_fraction"):
        analyze_lco(t, y, settle_fraction=1.0)
    with pytest.raises(ModelError, match="floor must be >= 0"):
        analyze_lco(t, y, floor=-1.0)
    with pytest.raises(ModelError, match="min_amplitude must be > 0"):
        oscillation_episodes(t, y, min_amplitude=0.0)
    with pytest.raises(ModelError, match="min_cycles"):
        oscillation_episodes(t, y, min_amplitude=0.1, min_cycles=0)
    with pytest.raises(ModelError, match=r"non-finite value nan at t = 5\.0"):
        oscillation_episodes(t, bad, min_amplitude=0.1)


# --------------------------------------------------------------------------------------------
# on simulations with free play


def two_dof(kc: float = 1.0, kc2: float = -3.0, damping: float = 0.05) -> StateSpaceModel:
    """Plunge q1 and rotation q2 = theta, actuator moment M on q2: with kc * kc2 < 0 it
    flutters with the actuator disconnected (in the gap) and is stable connected."""
    k = np.array([[4.0, kc], [kc2, 1.0]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-k, -damping * np.eye(2)]])
    b = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    c = np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    return StateSpaceModel(a, b, c, np.zeros((3, 2)), ["q1", "q2", "v1", "v2"], ["F", "M"],
                           ["theta", "h", "theta_dot"], name="two-dof")


def describing_function_lco(stiffness: float, gap: float) -> tuple[float, float]:
    """Harmonic-balance estimate (amplitude, frequency Hz) of the free-play LCO of two_dof:
    the equivalent stiffness k_eq making the linear system neutrally stable, and the
    amplitude A with N(A) = k_eq for the free-play describing function."""
    def growth(keq):
        k = np.array([[4.0, 1.0], [-3.0, 1.0 + keq]])
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-k, -0.05 * np.eye(2)]])
        lam = np.linalg.eigvals(a)
        return lam[np.argmax(lam.real)]

    keq = brentq(lambda kk: growth(kk).real, 0.0, stiffness)

    def n_of(amp):
        r = gap / amp
        return stiffness * (1 - (2 / math.pi) * (math.asin(r) + r * math.sqrt(1 - r * r)))

    amp = brentq(lambda aa: n_of(aa) - keq, gap * (1 + 1e-9), 1e3 * gap)
    return amp, abs(growth(keq).imag) / TWO_PI


def test_free_play_lco_of_a_simulation():
    gap, stiffness = 0.01, 20.0
    t = np.linspace(0.0, 600.0, 30001)  # 130 samples per cycle: theta_dot is sampling-limited
    r = simulate(two_dof(), t, [0.0, 0.05, 0.0, 0.0],
                 elements=[FreePlay("theta", "M", stiffness, gap)])
    assert r.ok
    res = lco_analysis(r, window=(400.0, 600.0))
    assert list(res) == ["theta", "h", "theta_dot"]
    assert all(v.status == "lco" for v in res.values()), {k: v.reason for k, v in res.items()}
    theta = res["theta"]
    freqs = {v.frequency_hz for v in res.values()}
    assert max(freqs) - min(freqs) < 1e-6 * theta.frequency_hz  # one cycle for every output
    amp_df, f_df = describing_function_lco(stiffness, gap)
    assert theta.amplitude > gap
    assert theta.amplitude == pytest.approx(amp_df, rel=0.1)
    assert theta.frequency_hz == pytest.approx(f_df, rel=0.02)
    # the same on a fifth of the samples
    half = analyze_lco(r.t[::5], r["theta"][::5], window=(400.0, 600.0))
    assert half.status == "lco"
    assert half.amplitude == pytest.approx(theta.amplitude, rel=1e-4)
    assert half.frequency_hz == pytest.approx(theta.frequency_hz, rel=1e-6)
    only = lco_analysis(r, ["h"], settle_fraction=2 / 3)
    assert list(only) == ["h"] and only["h"].amplitude == pytest.approx(res["h"].amplitude,
                                                                         rel=1e-3)


def test_free_play_oscillation_decays_inside_the_gap():
    # uncoupled and stable: once inside the gap the rotation is a free damped oscillator,
    # theta'' + 0.05 theta' + theta = 0, decaying as exp(-0.025 t)
    sysm = two_dof(kc=0.0, kc2=0.0)
    t = np.linspace(0.0, 400.0, 16001)
    r = simulate(sysm, t, [0.0, 0.05, 0.0, 0.0], elements=[FreePlay("theta", "M", 20.0, 0.01)])
    res = lco_analysis(r, ["theta"])["theta"]
    assert res.status == "decaying"
    assert res.growth_rate == pytest.approx(-0.025, rel=1e-3)
    assert res.frequency_hz == pytest.approx(math.sqrt(1 - 0.025**2) / TWO_PI, rel=1e-4)
    assert lco_analysis(r, ["h"])["h"].status == "steady"  # the plunge is never excited


def test_diverged_simulation_reports_diverged_for_every_output():
    r = simulate(two_dof(), np.linspace(0.0, 200.0, 2001), [0.0, 0.01, 0.0, 0.0],
                 max_state=1e3)  # no free play: the disconnected system flutters
    assert r.status == "diverged"
    res = lco_analysis(r)
    assert set(res) == set(r.output_names)
    for name, v in res.items():
        assert v.status == "diverged" and not v.settled
        assert v.frequency_hz is None and v.growth_rate is None and v.cycles == 0
        assert v.amplitude == pytest.approx(0.5 * np.ptp(r[name]))
        assert math.isfinite(v.rms) and math.isfinite(v.mean)
        assert str(r.status_time)[:6] in v.reason


def test_simulation_stopped_by_max_events_is_analysed_with_a_note():
    r = simulate(two_dof(), np.linspace(0.0, 200.0, 4001), [0.0, 0.05, 0.0, 0.0],
                 elements=[FreePlay("theta", "M", 20.0, 0.01)], max_events=200)
    assert r.status == "max_events" and r.t[-1] < 200.0
    res = lco_analysis(r, ["theta"])["theta"]
    ref = analyze_lco(r.t, r["theta"])
    assert res.status == ref.status and res.amplitude == ref.amplitude
    assert res.t_end <= r.t[-1] and "stopped (max_events)" in res.reason


def test_lco_analysis_bad_arguments():
    r = simulate(two_dof(), np.linspace(0.0, 10.0, 101), [0.0, 0.01, 0.0, 0.0])
    with pytest.raises(ModelError, match="no output named 'alpha'"):
        lco_analysis(r, ["alpha"])
    with pytest.raises(ModelError, match=r"unknown keyword arguments \['rtl'\]"):
        lco_analysis(r, rtl=1e-3)
    with pytest.raises(ModelError, match="expected a SimulationResult"):
        lco_analysis(np.zeros(3))
