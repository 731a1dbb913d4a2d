"""Issue 15's acceptance on the Conner section: harmonic balance against the time simulation
on the low branch (0.20-0.50 U_F), the fold, the jump to the high branch."""

from __future__ import annotations

import pytest

from aeroservo.models.conner import build_conner
from aeroservo.validation.conner_harmonic import (
    COMPARE_SPEEDS,
    compare_with_simulation,
    high_branch,
    low_branch,
    secondary_crossing,
)

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


@pytest.fixture(scope="module")
def rows(section):
    return compare_with_simulation(section, U_F)


def test_frequency_within_2_percent_of_the_simulation(rows):
    assert [r.u_over_uf for r in rows] == list(COMPARE_SPEEDS)
    assert all(r.status == "lco" for r in rows)
    for r in rows:
        assert abs(r.frequency_error) <= 0.02, r        # harmonics 1-5
        assert abs(r.frequency_error_one) <= 0.02, r    # one harmonic
        assert r.harmonic.stable and r.multi.stable


def test_beta_amplitude_within_5_percent_of_the_simulated_first_harmonic(rows):
    # the first harmonic of the balance with harmonics 1-5 against the simulated one
    for r in rows:
        assert abs(r.amplitude_error) <= 0.05, r


@pytest.mark.xfail(strict=True, reason="one harmonic: the flap's nearly triangular motion "
                   "makes the HB amplitude 12-14 % above the simulated first harmonic")
def test_one_harmonic_beta_amplitude_within_5_percent(rows):
    for r in rows:
        assert abs(r.amplitude_error_one) <= 0.05, r


def test_beta_amplitude_lies_between_first_harmonic_and_half_peak_to_peak(rows):
    # the one-harmonic amplitude: between the two measures of the simulated waveform
    for r in rows:
        assert r.beta_first_harmonic < r.harmonic.amplitudes[0] < r.beta_half_peak_to_peak


def test_fold_of_the_low_branch(section):
    br = low_branch(section, U_F, direction=-1.0)
    assert len(br.folds) == 1 and 0.14 < br.folds[0].parameter / U_F < 0.20


def test_where_the_first_harmonic_model_jumps(section):
    up = low_branch(section, U_F, direction=1.0)
    assert not up.folds and all(up.stable)          # the low branch never ends nor turns
    high = high_branch(section, U_F)
    (fold,) = high.folds
    u_c, f_c = secondary_crossing(section, U_F)
    # the high branch appears before the low branch loses stability to the ~10 Hz mode
    assert 0.40 < fold.parameter / U_F < u_c < 0.50
    assert 9.0 < f_c < 10.5


@pytest.mark.xfail(strict=True, reason="the first-harmonic jump is at 0.468 U_F, below the "
                   "0.50-0.58 U_F (simulation: 0.53)")
def test_one_harmonic_jump_between_0p50_and_0p58(section):
    u_c, _ = secondary_crossing(section, U_F)
    assert 0.50 <= u_c <= 0.58


def test_jump_between_0p50_and_0p58(section):
    """Issue 15: the multi-harmonic model's jump (the asymmetric low-branch cycle's fold,
    harmonics 1-9, Floquet-stable up to it) between 0.50 and 0.58 U_F; the symmetric cycle
    breaks its symmetry where the simulated cycles do (symmetric at 0.35, asymmetric at
    0.40 U_F: tests/analysis/test_harmonic_multi.py and the validation case)."""
    from aeroservo.validation.conner_harmonic import asymmetric_branch, symmetry_breaking

    br = asymmetric_branch(section, U_F)
    assert len(br.folds) == 1
    assert 0.50 <= br.folds[0] / U_F <= 0.58
    assert all(f.stable for f in br.stability[:br.fold_points[0]])
    u_s, below, above = symmetry_breaking(section, U_F)
    assert 0.35 < u_s < 0.40
    assert abs(below) < 1.0 < abs(above) and abs(above.imag) < 1e-9   # real, through +1
