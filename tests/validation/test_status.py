"""The status of every validation quantity, pinned: each quantity of every case of
``aeroservo validate`` is expected to pass, to be reported without a reference (not judged),
or to fail for a known reason (strict xfail: the day it passes, the test says so).

Edit :data:`EXPECTED` when a status changes: one entry per quantity.
"""

from __future__ import annotations

import functools

import pytest

from aeroservo.validation import CASES, run_cases
from aeroservo.validation.cases import run_cases as _registers_every_case  # noqa: F401

pytestmark = pytest.mark.slow

PASS = "pass"
UNJUDGED = "no reference"

#: reasons of the known failures (the README's status paragraph repeats them)
UAV_SLOW_ROOT = (
    "the slow antisymmetric free-aileron root (0.55 Hz at 5 m/s) is unstable from the "
    "sweep's first speed, 5 m/s, to 35.3 m/s in the state space and to 35.7 m/s by p-k "
    "(damping ratios 0.0022 apart at 5 m/s, the uav_rfa_vs_pk_damping_difference row): "
    "the state space reports the instability at its first speed as an onset (not bracketed), "
    "which p-k, with the mode unstable from that speed too, has no stable-to-unstable "
    "crossing to pair with")

CONNER_HB_AMPLITUDE = (
    "the one-harmonic balance gives a flap amplitude 12-14 % above the first harmonic of the "
    "simulated flap rotation (and 5-7 % below its half peak-to-peak): the flap's motion is "
    "nearly triangular (free flight across the gap between the stops), which a single "
    "harmonic cannot represent; with harmonics 1-5 the amplitude agrees within 1 % "
    "(harmonic_beta_amplitude_error_max)")
CONNER_HB_JUMP = (
    "the first-harmonic model puts the jump to the high-frequency branch at 0.468 U_F (the "
    "low-branch cycle's frozen-gain equivalent system loses stability to the ~9.7 Hz flap "
    "mode; the high branch appears at its fold at 0.457 U_F), below the 0.50-0.58 U_F of "
    "the issue and the simulation's 0.53 U_F: the low branch itself never folds nor loses "
    "its Loeb stability; a symmetric one-harmonic cycle misses the symmetry breaking at "
    "0.392 U_F, and with harmonics 1-9 and Floquet stability the jump (the asymmetric "
    "branch's fold, harmonic_branch_jump_ratio) is at 0.5015 U_F")

#: (case, quantity) -> PASS, UNJUDGED or the reason of a known failure
EXPECTED: dict[tuple[str, str], str] = {
    ("aero", "cla_ar2"): PASS,
    ("aero", "cla_ar4"): PASS,
    ("aero", "cla_ar6"): PASS,
    ("aero", "strip_lift_error_max"): PASS,
    ("aero", "strip_moment_error_max"): PASS,
    ("aero", "strip_lift_phase_error_max"): PASS,
    ("aero", "strip_moment_phase_error_max"): PASS,
    ("aero", "symmetry_identity_error"): PASS,
    ("conner1997", "linear_flutter_speed"): PASS,
    ("conner1997", "linear_flutter_frequency"): PASS,
    ("conner1997", "linear_flutter_speed_pk"): PASS,
    ("conner1997", "linear_flutter_frequency_pk"): PASS,
    ("conner1997", "disconnected_flutter_frequency"): PASS,
    ("conner1997", "lco_frequency_at_0p30"): PASS,
    ("conner1997", "lco_onset_ratio"): PASS,
    ("conner1997", "lco_fold_ratio"): PASS,
    ("conner1997", "branch_switch_ratio"): PASS,
    ("conner1997", "branch_switch_ratio_down"): PASS,
    ("conner1997", "plunge_rms_after_over_before_switch"): PASS,
    ("conner1997", "plunge_rms_ratio_min"): PASS,
    ("conner1997", "plunge_rms_ratio_max"): PASS,
    ("conner1997", "rms_beta_max_error"): PASS,
    ("conner1997", "rms_alpha_max_error"): PASS,
    ("conner1997", "harmonic_frequency_error_max"): PASS,
    ("conner1997", "harmonic_beta_amplitude_error_max"): PASS,
    ("conner1997", "harmonic1_beta_amplitude_error_max"): CONNER_HB_AMPLITUDE,
    ("conner1997", "harmonic_lco_fold_ratio"): PASS,
    ("conner1997", "harmonic_branch_jump_ratio"): PASS,
    ("conner1997", "harmonic1_branch_jump_ratio"): CONNER_HB_JUMP,
    ("conner1997", "harmonic_symmetry_breaking_ratio"): PASS,
    ("typical_section", "flutter_speed_nondim_ss"): PASS,
    ("typical_section", "flutter_frequency_ratio_ss"): PASS,
    ("typical_section", "divergence_speed_nondim_ss"): PASS,
    ("typical_section", "flutter_speed_nondim_pk"): PASS,
    ("typical_section", "flutter_frequency_ratio_pk"): PASS,
    ("typical_section", "divergence_speed_nondim_pk"): PASS,
    ("typical_section", "typical_section_rfa_vs_pk_speed_error"): PASS,
    ("typical_section", "typical_section_rfa_vs_pk_frequency_error"): PASS,
    ("goland", "natural_frequency_1"): PASS,
    ("goland", "natural_frequency_2"): PASS,
    ("goland", "natural_frequency_3"): PASS,
    ("goland", "flutter_speed_strip"): PASS,
    ("goland", "flutter_frequency_strip"): PASS,
    ("goland", "flutter_speed_strip_ss"): PASS,
    ("goland", "flutter_frequency_strip_ss"): PASS,
    ("goland", "goland_rfa_vs_pk_speed_error"): PASS,
    ("goland", "goland_rfa_vs_pk_frequency_error"): PASS,
    ("goland", "flutter_speed_dlm"): PASS,
    ("goland", "flutter_speed_dlm_no_image"): PASS,
    ("goland", "flutter_speed_dlm_ss"): PASS,
    ("goland", "flutter_frequency_dlm"): UNJUDGED,
    ("goland", "goland_dlm_rfa_vs_pk_speed_error"): PASS,
    ("goland", "goland_dlm_rfa_vs_pk_frequency_error"): PASS,
    ("rfa", "theodorsen_two_lag_max_error"): PASS,
    ("rfa", "jones_A1"): PASS,
    ("rfa", "jones_A2"): PASS,
    **{("rfa", f"uav_{q}_{s}"): PASS
       for s in ("symmetric", "antisymmetric")
       for q in ("roger_error", "roger_lags", "roger_steady_error", "minimum_state_error",
                 "minimum_state_states", "minimum_state_steady_error",
                 "minimum_state_states_for_2pct")},
    ("uav", "connected_flutter_points_in_envelope"): PASS,
    ("uav", "disconnected_symmetric_flutter_speed"): PASS,
    ("uav", "disconnected_symmetric_flutter_frequency"): PASS,
    ("uav", "uav_rfa_vs_pk_speed_error"): PASS,
    ("uav", "uav_rfa_vs_pk_frequency_error"): PASS,
    ("uav", "uav_rfa_vs_pk_damping_difference"): PASS,
    ("uav", "uav_rfa_vs_pk_onsets_without_pk_onset"): UAV_SLOW_ROOT,
    ("uav", "asymmetric_union_error"): PASS,
}


@functools.cache
def results(case: str) -> dict[str, object]:
    """The case's results by quantity (each case runs once per session)."""
    out = {}
    for r in run_cases([case]):
        assert r.quantity not in out, f"{case}: quantity {r.quantity} reported twice"
        out[r.quantity] = r
    return out


def _one_worker(case: str) -> pytest.MarkDecorator:
    """Under pytest-xdist every test of one case runs in one worker, so that the case, cached
    per process by :func:`results`, runs once in the session (the cases themselves spread
    over the workers)."""
    return pytest.mark.xdist_group(f"validate-{case}")


def _params():
    for (case, quantity), status in EXPECTED.items():
        marks = [_one_worker(case)]
        if status not in (PASS, UNJUDGED):
            marks.append(pytest.mark.xfail(strict=True, reason=status))
        yield pytest.param(case, quantity, status, id=f"{case}-{quantity}", marks=marks)


def test_every_case_is_pinned():
    assert {c for c, _ in EXPECTED} == set(CASES)


@pytest.mark.parametrize("case", [pytest.param(c, marks=_one_worker(c)) for c in sorted(CASES)])
def test_every_quantity_is_pinned(case):
    assert set(results(case)) == {q for c, q in EXPECTED if c == case}


@pytest.mark.parametrize(("case", "quantity", "status"), list(_params()))
def test_quantity_status(case, quantity, status):
    r = results(case)[quantity]
    if status == UNJUDGED:
        assert r.reference is None and r.tolerance is None and r.passed is None, r
        return
    assert r.reference is not None, f"{case}/{quantity} has no reference"
    assert r.passed, (f"{case}/{quantity}: {r.value!r} against {r.reference!r} "
                      f"(tolerance {r.tolerance!r} {r.unit}); {r.note}")
