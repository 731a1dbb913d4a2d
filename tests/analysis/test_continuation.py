"""Pseudo-arclength continuation of the Conner section's LCO branch: the fold, stability by
the describing-function criterion confirmed by time simulations started on the cycles, the
gap scaling against a direct recomputation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aeroservo.analysis.harmonic import (
    continue_branch,
    harmonic_balance,
    scale_branch,
    scale_element,
    solve_at_amplitude,
)
from aeroservo.errors import ModelError
from aeroservo.models.conner import build_conner
from aeroservo.nonlinear.elements import FreePlay, PiecewiseLinear
from aeroservo.nonlinear.lco import analyze_lco

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


@pytest.fixture(scope="module")
def branch(section):
    d = section.params.delta
    return continue_branch(lambda v: section.harmonic_plant(v), 0.3 * U_F, frequency_hz=4.8,
                           amplitudes=[1.22 * d], bounds=(0.1 * U_F, 0.6 * U_F),
                           direction=-1.0, step=0.05, max_step=0.2, case="test")


def test_branch_folds_once_and_stability_changes_there(branch, section):
    assert len(branch.folds) == 1
    fold = branch.folds[0]
    assert 0.14 < fold.parameter / U_F < 0.20
    k = fold.after
    # every point solves the balance; stable above the fold, unstable after it
    assert all(s.residual <= 1e-10 for s in branch.solutions)
    assert all(branch.stable[: k + 1]) and not any(branch.stable[k + 1:])
    assert abs(fold.solution.growth_rate) < 1e-6
    # the fold is the minimum speed of the branch
    assert fold.parameter <= min(branch.values) + 1e-9
    # and the minimum over N of the equivalent linear flutter speed (an independent method:
    # the bounded minimisation of V(N) with the amplitude fixed, lco_fold)
    from aeroservo.validation.conner_case import lco_fold
    v_fold, n_fold, f_fold = lco_fold(section)
    assert fold.parameter == pytest.approx(v_fold, rel=1e-7)
    assert fold.solution.frequency_hz == pytest.approx(f_fold, rel=1e-5)
    assert -fold.solution.gains[0] / section.params.K_beta == pytest.approx(n_fold, rel=1e-3)
    # the unstable part ends at the disconnected (K_beta = 0) flutter point, amplitude = gap
    d = section.params.delta
    v0, _f0 = section.equivalent_flutter(0.0)
    assert branch.solutions[-1].amplitudes[0] == pytest.approx(d, rel=2e-3)
    assert "no longer reach a breakpoint" in branch.stop
    assert branch.values[-1] == pytest.approx(v0, rel=2e-3)


def _fate(section, v, sol, factor):
    """Run 30 s from the harmonic cycle scaled by ``factor``: the settled status and
    amplitude of beta."""
    res = section.simulate(v, duration=30.0, state=factor * section.cycle_state(sol, v))
    lco = analyze_lco(res.t, res["beta"], output="beta")
    return lco.status, lco.amplitude


@pytest.mark.parametrize("u", [0.23, 0.30])
def test_stable_points_attract_both_perturbations(section, u):
    d = section.params.delta
    v = u * U_F
    sol = harmonic_balance(section.harmonic_plant(v), frequency_hz=4.7, amplitudes=[1.2 * d])
    assert sol.stable
    below, above = _fate(section, v, sol, 0.9), _fate(section, v, sol, 1.1)
    assert below[0] == above[0] == "lco"
    assert below[1] == pytest.approx(above[1], rel=1e-3)


@pytest.mark.parametrize("u", [0.20, 0.27])
def test_unstable_points_separate_decay_from_the_stable_cycle(section, u):
    d = section.params.delta
    v = u * U_F
    sol = harmonic_balance(section.harmonic_plant(v), frequency_hz=4.3, amplitudes=[1.03 * d])
    assert not sol.stable and sol.amplitudes[0] < 1.1 * d
    below, above = _fate(section, v, sol, 0.9), _fate(section, v, sol, 1.1)
    assert below[0] in ("decaying", "steady") and above[0] == "lco"


def test_gap_scaling_equals_a_direct_recomputation(branch, section):
    d = section.params.delta
    half = scale_branch(branch, 0.5)
    assert half.elements[0] == section.freeplay(0.5 * d)
    # (the branch's end at amplitude = gap is singular: left out)
    pts = [(v, s) for v, s in zip(half.values, half.solutions, strict=True)
           if s.amplitudes[0] > 1.02 * 0.5 * d]
    for v, s in pts[::3]:
        direct = harmonic_balance(section.harmonic_plant(v, gap=0.5 * d),
                                  frequency_hz=s.frequency_hz, amplitudes=[1.01 * s.amplitudes[0]])
        assert direct.frequency_hz == pytest.approx(s.frequency_hz, rel=1e-9)
        assert direct.amplitudes[0] == pytest.approx(s.amplitudes[0], rel=1e-9)
        assert direct.output("h")[0] == pytest.approx(s.output("h")[0], rel=1e-8)
        assert direct.growth_rate == pytest.approx(s.growth_rate, rel=1e-6)
        # the Jacobian with its mean rows in the same scale
        jd, js = direct.jacobian.copy(), s.jacobian.copy()
        jd[2:] *= direct.mean_scale
        js[2:] *= s.mean_scale
        np.testing.assert_allclose(jd, js, rtol=1e-6, atol=1e-8 * np.max(np.abs(js)))
    assert half.folds[0].parameter == branch.folds[0].parameter
    assert half.folds[0].solution.amplitudes[0] == 0.5 * branch.folds[0].solution.amplitudes[0]


def test_scaling_refuses_a_mean_input(branch):
    with pytest.raises(ModelError, match="mean input"):
        scale_branch(dataclasses.replace(branch, homogeneous=False), 2.0)
    with pytest.raises(ModelError, match="factor"):
        scale_branch(branch, -1.0)


def test_scale_element_is_the_scaled_law():
    pwl = PiecewiseLinear.from_points("y", "u", [-1.0, 0.5], [2.0, -1.0], -3.0, -1.0)
    fp = FreePlay("y", "u", 2.0, 0.1, offset=0.05, preload=0.3)
    for e in (pwl, fp):
        g = 2.5
        se = scale_element(e, g)
        s = np.linspace(-4.0, 4.0, 41)
        np.testing.assert_allclose(se.force(g * s), g * e.force(s), rtol=1e-13, atol=1e-13)


def test_solve_at_amplitude_is_a_point_of_the_branch(branch, section):
    s = branch.solutions[3]
    v, sol = solve_at_amplitude(lambda u: section.harmonic_plant(u), s.amplitudes[0],
                                parameter=branch.values[3] * 1.05,
                                frequency_hz=s.frequency_hz)
    assert v == pytest.approx(branch.values[3], rel=1e-9)
    assert sol.frequency_hz == pytest.approx(s.frequency_hz, rel=1e-9)


def test_bad_bounds(section):
    with pytest.raises(ModelError, match="bounds"):
        continue_branch(lambda v: section.harmonic_plant(v), 7.0, frequency_hz=4.8,
                        amplitudes=[0.04], bounds=(8.0, 10.0))


@pytest.mark.parametrize("u", [0.55, 0.60])
def test_high_branch_stable_points_hold(section, u):
    d = section.params.delta
    v = u * U_F
    sol = harmonic_balance(section.harmonic_plant(v), frequency_hz=10.9, amplitudes=[1.6 * d])
    assert sol.stable and sol.frequency_hz > 10.0
    below, above = _fate(section, v, sol, 0.9), _fate(section, v, sol, 1.1)
    assert below[0] == above[0] == "lco"
    assert below[1] == pytest.approx(above[1], rel=1e-3)
    assert below[1] == pytest.approx(sol.amplitudes[0], rel=0.05)


def test_high_branch_unstable_point_is_left(section):
    d = section.params.delta
    v = 0.56 * U_F
    sol = harmonic_balance(section.harmonic_plant(v), frequency_hz=9.0, amplitudes=[1.06 * d])
    assert not sol.stable and sol.frequency_hz < 9.5
    for factor in (0.9, 1.1):
        status, amp = _fate(section, v, sol, factor)
        # both leave the cycle for the stable high-frequency one (about 1.6 delta, 10.8 Hz)
        assert status == "lco" and amp > 1.4 * sol.amplitudes[0]
