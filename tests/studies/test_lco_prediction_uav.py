"""Harmonic-balance prediction of the UAV's LCOs (studies.lco_prediction): a case file and the
model give the scenario's cycle; the branch in speed by continuation passes through the cycles
solved independently at its speeds; ``aeroservo lco predict`` on a case file."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from aeroservo.analysis.harmonic import harmonic_balance
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.studies.lco_prediction import (
    initial_guess,
    model_study_factory,
    predict_aircraft_lco,
    predict_lco,
    scenario_family,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CASE = EXAMPLES / "uav_open_loop_step.toml"


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def study_at():
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return model_study_factory(aircraft_plants(build_uav(), rfa="minimum_state"))


@pytest.fixture(scope="module")
def predicted(study_at):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return predict_aircraft_lco("open-loop-step", study_at, speeds=[25.0, 24.0],
                                    branch=(24.0, 26.0), harmonics=5, model="uav")


@pytest.mark.slow
def test_branch_passes_through_the_independent_cycles(study_at, predicted):
    """The continued branch (both directions from 25 m/s) is ordered in speed, stable, without
    folds, and at a speed of the branch an independent solve from the guess without a
    simulation gives the same cycle."""
    br = predicted.branch
    v = np.array(br.values)
    assert v[0] <= 24.0 and v[-1] >= 26.0 and np.all(np.diff(v) > 0)
    assert all(br.stable) and br.folds == ()
    i = int(np.argmin(np.abs(v - 25.0)))
    assert v[i] == 25.0
    assert br.solutions[i].frequency_hz == pytest.approx(predicted.points[0].frequency_hz,
                                                         rel=1e-9)
    j = len(v) // 2 + 1
    fam = scenario_family("open-loop-step", study_at)
    p = fam(float(v[j]))
    own = harmonic_balance(p, **initial_guess(p, study_at(float(v[j])).disconnected_root_hz))
    assert own.frequency_hz == pytest.approx(br.solutions[j].frequency_hz, rel=1e-7)
    assert np.allclose(own.amplitudes, br.solutions[j].amplitudes, rtol=1e-6)
    # the amplitude and the frequency grow with speed on this branch
    assert np.all(np.diff(br.amplitudes(0)) > 0) and np.all(np.diff(br.frequencies_hz) > 0)


@pytest.mark.slow
def test_points_and_harmonics(predicted):
    """Points at the requested speeds (the second from the first's cycle) and their
    five-harmonic cycles, which lower the frequency by about 9 % (the waveform)."""
    d = predicted.as_dict()
    assert [p["speed"] for p in d["points"]] == [25.0, 24.0]
    assert [m["harmonics"] for m in d["multi_harmonic"]] == [5, 5]
    for p, m in zip(d["points"], d["multi_harmonic"], strict=True):
        assert 0.85 < m["frequency_hz"] / p["frequency_hz"] < 0.95
        r = m["elements"]["delta_s_aileron_right"]
        assert r["half_peak_to_peak_deg"] < r["first_harmonic_amplitude_deg"]
    json.dumps(d)


def test_case_file_gives_the_models_cycle(study_at):
    """The example case file (the UAV's open-loop step at 25 m/s, 0.5 deg gaps) predicts the
    cycle of the model with the same settings; a case with a time-varying command is
    refused."""
    p = predict_lco(CASE)
    assert p.model == "uav" and p.scenario == "open-loop-step" and p.speeds == (25.0,)
    plant = scenario_family("open-loop-step", study_at)(25.0)
    own = harmonic_balance(plant, **initial_guess(plant, study_at(25.0).disconnected_root_hz))
    assert p.points[0].frequency_hz == pytest.approx(own.frequency_hz, rel=1e-9)
    assert np.allclose(p.points[0].amplitudes, own.amplitudes, rtol=1e-9)
    assert p.points[0].stable
    with pytest.raises(ModelError, match="periodic steady state"):
        predict_lco(EXAMPLES / "uav_roll_maneuver.toml")
    with pytest.raises(ModelError, match="harmonic balance needs"):
        predict_lco("uav", scenario="roll-step-linear")


@pytest.mark.slow
def test_cli_lco_predict_case_file(tmp_path, capsys):
    """``aeroservo lco predict CASE --harmonics 5 --json --plot``: the scenario's branch over
    the speed range, continued from the case's speed, every point also with five
    harmonics."""
    from aeroservo.cli import main

    png = tmp_path / "uav.png"
    assert main(["lco", "predict", str(CASE), "--speed-min", "24", "--speed-max", "26",
                 "--harmonics", "5", "--json", "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    (b,) = doc["branches"]
    assert b["name"] == "open-loop-step" and doc["scenario"] == "open-loop-step"
    speeds = [p["speed"] for p in b["points"]]
    assert min(speeds) <= 24.0 and max(speeds) >= 26.0 and 25.0 in speeds
    assert all(p["stable"] for p in b["points"])
    # five harmonics: about 9 % lower in frequency (the waveform); Newton from the
    # one-harmonic cycle need not converge at every point (then the message is recorded)
    done = [p for p in b["points"] if "frequency_hz" in p["harmonics"]]
    assert any(p["speed"] == 25.0 for p in done)
    for p in done:
        assert 0.85 < p["harmonics"]["frequency_hz"] / p["frequency_hz"] < 0.95
        assert p["harmonics"]["stable"]
    for p in b["points"]:
        assert "frequency_hz" in p["harmonics"] or "no convergence" in p["harmonics"]["error"]
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured on the former 12 / 7 / 8 mesh: on the built-in "
                   "36 / 21 / 24 mesh the slow free-aileron mode is unstable from 5 m/s, so at "
                   "9 m/s the motion started on the unstable cycle does not decay (0.0129 rad "
                   "against the 10 % of 0.0040 the test expects); the test's premise, a stable "
                   "trivial state at 9 m/s, no longer holds")
def test_stability_confirmed_by_simulation_from_the_cycles(study_at):
    """At 9 m/s, between the fold of the branch (about 8.1 m/s) and the onset of the
    actuator-free flutter (about 11 m/s), the open-loop step has two cycles: a stable one
    (growth rate < 0) and an unstable one (> 0). Time simulations of the scenario's system
    (the rational aerodynamics) started on them: from the stable one the LCO persists, from
    the unstable one the motion decays (the trivial state is stable here: from rest the
    scenario decays too)."""
    import math

    from aeroservo.nonlinear import simulate
    from aeroservo.studies.harmonic import RationalAero, cycle_state, scenario_harmonic_plant
    from aeroservo.studies.scenarios import _times, scenario_setup

    st = study_at(9.0)
    hp = scenario_harmonic_plant("open-loop-step", st, aero=RationalAero())
    guess = initial_guess(hp, 3.9)
    stable = harmonic_balance(hp, **{**guess, "amplitudes": np.radians([0.66, 0.017]).tolist()})
    # the unstable cycle lies near the lower edge of the zone (guess from the branch's shape)
    unstable = harmonic_balance(hp, frequency_hz=3.9, amplitudes=np.radians([0.36, 0.0085]),
                                phases=[0.0, 2.5], offsets=np.radians([-1.235, 0.497]))
    assert stable.stable and not unstable.stable
    assert unstable.amplitudes[0] < 0.6 * stable.amplitudes[0]
    setup = scenario_setup("open-loop-step", st)
    out = setup.elements[0].output

    def final_amplitude(x0):
        r = simulate(setup.system, _times(20.0), x0, elements=setup.elements,
                     inputs=setup.inputs, outputs=[out])
        y = r[out][r.t > 15.0]
        return 0.5 * (y.max() - y.min())

    for sol in (stable, unstable):
        x0 = cycle_state(hp, sol)
        s0 = x0 @ setup.system.C[setup.system.output_index(out)]
        assert s0 == pytest.approx(sol.offsets[0] + sol.amplitudes[0] * math.cos(
            sol.phases[0]), rel=1e-6)
    a_stable = final_amplitude(cycle_state(hp, stable))
    a_unstable = final_amplitude(cycle_state(hp, unstable))
    assert 0.9 * stable.amplitudes[0] < a_stable < 1.3 * stable.amplitudes[0]
    assert a_unstable < 0.01 * unstable.amplitudes[0]
    assert final_amplitude(None) < 0.1 * unstable.amplitudes[0]  # decaying (about 6 %)
    with pytest.raises(ModelError, match="rational approximation"):
        cycle_state(scenario_harmonic_plant("open-loop-step", st), stable)
