"""The UAV's maneuver scenarios in the frequency domain (studies.harmonic): the loop seen by
the free-play elements against the state-space loop and its time simulation, and the
harmonic balance of the scenarios' LCOs against the time simulation (the acceptance).

Compared amplitude (decided before comparing): the *first-harmonic* amplitude of the
simulated spring deformation delta_s (Fourier integral over the whole cycles that the LCO
analysis finds), which is what a first-harmonic balance predicts; the LCO analysis's half
peak-to-peak is reported beside it. Frequency: the LCO analysis's.

The tests with time simulations (two 60 s runs) are marked slow.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from aeroservo.analysis.harmonic import harmonic_balance
from aeroservo.analysis.harmonic.multi import multi_harmonic_balance
from aeroservo.ase.frequency import state_space_response
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.nonlinear import simulate
from aeroservo.nonlinear.lco.harmonics import first_harmonic
from aeroservo.studies.harmonic import (
    RationalAero,
    TabulatedAero,
    connected,
    scenario_harmonic_plant,
    spring_gains,
)
from aeroservo.studies.scenarios import run_scenario, scenario_setup

SCENARIOS = ("open-loop-step", "roll-step-freeplay")
AEROS = {"rational": RationalAero(), "tabulated": TabulatedAero()}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def study():
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav
    from aeroservo.studies.scenarios import maneuver_study

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return maneuver_study(aircraft_plants(build_uav(), rfa="minimum_state"))


@pytest.fixture(scope="module")
def harmonic(study):
    """The harmonic plants: (scenario, aero) -> LoopHarmonicPlant."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return {(sc, a): scenario_harmonic_plant(sc, study, aero=aero, outputs=["roll_rate"])
                for sc in SCENARIOS for a, aero in AEROS.items()}


def _connected_loop(study, scenario):
    setup = scenario_setup(scenario, study)
    gains = spring_gains([(connected(e)[0], e) for e in setup.elements])
    return setup, setup.system.feedback(gains)


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_rational_option_is_the_state_space_loop(study, harmonic, scenario):
    """With the rational approximation the loop assembled around the plant's frequency
    response is C (i w I - A)^-1 B + D of the simulated linear loop (springs connected),
    derivative included; without the connection (open loop) that of the loop as simulated.
    The derivatives differ by rounding: 1.2e-7 relative at 0.5 rad/s on the built-in
    36 / 21 / 24 mesh's Minimum-State plant (below 1e-8 on the former mesh), hence 1e-6."""
    setup, loop = _connected_loop(study, scenario)
    hp = harmonic[(scenario, "rational")]
    ins = [e.input for e in setup.elements]
    outs = [e.output for e in setup.elements]
    ss = state_space_response(loop).select(inputs=ins, outputs=[*outs, "roll_rate"])
    for w in (0.5, 2 * math.pi * 4.6, 60.0):
        g = ss.response(w)
        assert _rel(hp.harmonic(w), g[:2]) < 1e-9
        assert _rel(hp.output_harmonic(w), g[2:]) < 1e-9
        assert _rel(hp.harmonic_derivative(w), ss.derivative(w)[:2]) < 1e-6
    if scenario == "open-loop-step":
        raw = scenario_harmonic_plant(scenario, study, aero=RationalAero(), connect=False)
        ref = state_space_response(setup.system).select(inputs=ins, outputs=outs)
        assert _rel(raw.harmonic(29.0), ref.response(29.0)) < 1e-9
        assert raw.elements == tuple(setup.elements)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_mean_is_the_simulated_steady_state(study, harmonic, scenario):
    """H0 and s_bar against a 300 s simulation of the linear loop (springs connected) under
    the scenario's constant command, alone and with a constant hinge moment added on the
    right: the rigid-body rates settle, so do the spring deformations."""
    setup, loop = _connected_loop(study, scenario)
    hp = harmonic[(scenario, "rational")]
    h0, s_bar = hp.mean()
    g0, y_bar = hp.output_mean()
    outs = [e.output for e in setup.elements]
    t = np.linspace(0.0, 300.0, 3001)
    r = simulate(loop, t, None, inputs=setup.inputs, outputs=[*outs, "roll_rate"])
    # 0.14 % apart on the built-in mesh (slow roots that the steady state holds fixed)
    assert np.allclose([r[o][-1] for o in outs], s_bar, rtol=3e-3, atol=1e-4 * abs(s_bar).max())
    assert r["roll_rate"][-1] == pytest.approx(y_bar[0], rel=1e-3)
    du = 0.05  # N m
    r2 = simulate(loop, t, None, inputs={**setup.inputs, setup.elements[0].input: du},
                  outputs=[*outs, "roll_rate"])
    col = (np.array([r2[o][-1] for o in outs]) - np.array([r[o][-1] for o in outs])) / du
    assert np.allclose(col, h0[:, 0], rtol=2e-3, atol=2e-3 * abs(h0).max())
    assert (r2["roll_rate"][-1] - r["roll_rate"][-1]) / du == pytest.approx(
        g0[0, 0], rel=2e-3, abs=1e-6)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_tabulated_option_limit_and_rfa_consistency(harmonic, scenario):
    """The tabulated-GAF loop tends to its steady gain as omega -> 0 (the quasi-steady mean is
    the k -> 0 limit) and differs from the rational-approximation loop near the LCO frequency
    by the fit's error only (a few per cent of the largest term)."""
    hg, hr = harmonic[(scenario, "tabulated")], harmonic[(scenario, "rational")]
    h0, _ = hg.mean()
    assert _rel(hg.harmonic(2e-3).real, h0) < 3e-3
    for f in (4.0, 5.0):
        w = 2 * math.pi * f
        assert _rel(hg.harmonic(w), hr.harmonic(w)) < 0.05


def test_closed_loop_needs_the_connected_springs(study):
    """A PI loop acting through a free actuator only has no mean (its integrator winds up at
    zero element force): without connect the mean is refused, naming the growing signal."""
    with pytest.raises(ModelError, match="grows steadily"):
        scenario_harmonic_plant("roll-step-freeplay", study, aero=RationalAero(),
                                connect=False)


def test_scenarios_without_a_periodic_steady_state_are_refused(study):
    with pytest.raises(ModelError, match="no free play"):
        scenario_harmonic_plant("roll-step-linear", study)
    with pytest.raises(ModelError, match="constant"):
        scenario_harmonic_plant("roll-maneuver", study)
    hp = scenario_harmonic_plant("open-loop-step", study, aero=RationalAero())
    with pytest.raises(ModelError, match="omega"):
        hp.harmonic(0.0)


# ---------------------------------------------------------------------------------------
# against the time simulation (slow)


@pytest.fixture(scope="module")
def simulated(study):
    """Per scenario: the LCO analysis, the first harmonics (at the simulated frequency, over
    the analysed whole cycles) and means of s and u = f(s) of each free play."""
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        for sc in SCENARIOS:
            run = run_scenario(sc, study)
            els = scenario_setup(sc, study).elements
            res = run.result
            f = run.lco[0]["frequency_hz"]
            ta = max(x["t_start"] for x in run.lco)
            tb = ta + math.floor((min(x["t_end"] for x in run.lco) - ta) * f) / f
            s1, s0, u1, u0 = [], [], [], []
            for e in els:
                s = np.asarray(res[e.output])
                u = e.force(s)
                m, a, p = first_harmonic(res.t, s, f, ta, tb)
                s0.append(m)
                s1.append(a * np.exp(1j * p))
                m, a, p = first_harmonic(res.t, u, f, ta, tb)
                u0.append(m)
                u1.append(a * np.exp(1j * p))
            out[sc] = {"lco": run.lco, "f": f, "S1": np.array(s1), "S0": np.array(s0),
                       "U1": np.array(u1), "U0": np.array(u0), "elements": els}
    return out


@pytest.fixture(scope="module")
def balanced(study, harmonic):
    """Harmonic balance of each scenario and aerodynamics, from the guess without a
    simulation (studies.lco_prediction.initial_guess at the disconnected plant's unstable
    root)."""
    from aeroservo.studies.lco_prediction import initial_guess

    f0 = study.disconnected_root_hz

    def solve(hp, case):
        # the guesses of studies.lco_prediction: the disconnected root's frequency, then 1.25
        # and 1.5 times it (on the built-in mesh that root is the slow free-aileron mode's,
        # 2.9 Hz at 25 m/s, below the 4.6 Hz cycle)
        for r in (1.0, 1.25, 1.5):
            try:
                return harmonic_balance(hp, **initial_guess(hp, f0 * r), case=case)
            except ModelError:
                continue
        raise ModelError(f"{case}: no cycle from the three guesses")

    return {(sc, a): solve(hp, f"{sc} {a}") for (sc, a), hp in harmonic.items()}


@pytest.mark.slow
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_plant_satisfies_the_simulated_first_harmonics(harmonic, simulated, scenario):
    """Independent check of the linear part: the simulated LCO's first harmonics satisfy
    S1 = H(w) U1 and its means S0 = H0 U0 + s_bar (the loop is linear; higher harmonics of
    u do not enter the first harmonic of s), with u = f(s) - K s for the connected springs."""
    d = simulated[scenario]
    hp = harmonic[(scenario, "rational")]
    k = np.array([connected(e)[0] for e in d["elements"]])
    u1 = d["U1"] - k * d["S1"]
    u0 = d["U0"] - k * d["S0"]
    pred = hp.harmonic(2 * math.pi * d["f"]) @ u1
    assert np.all(np.abs(pred - d["S1"]) < 2e-3 * np.abs(d["S1"]).max())
    h0, s_bar = hp.mean()
    # the simulated mean drifts with the built-in mesh's slow roots (up to 9e-5 1/s: 0.5 %
    # over the 60-s run; the steady state holds them fixed): measured 0.14-0.5 %
    assert np.allclose(h0 @ u0 + s_bar, d["S0"], rtol=1e-2)


def _sim_amplitudes(d):
    return np.abs(d["S1"])


@pytest.mark.slow
@pytest.mark.parametrize("aero", list(AEROS))
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_harmonic_balance_right_aileron_and_means(balanced, simulated, scenario, aero):
    """The aileron in its free-play zone (right): first-harmonic amplitude within 5 % of the
    simulation's; the mean offsets of both within 2 % of the right one's amplitude."""
    s, d = balanced[(scenario, aero)], simulated[scenario]
    assert s.converged
    amp = _sim_amplitudes(d)
    assert s.amplitudes[0] == pytest.approx(amp[0], rel=0.05)
    assert np.allclose(s.offsets, d["S0"], atol=0.02 * amp[0])
    assert s.stable  # the simulated cycle is reached from a small start: stable


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="first-harmonic balance: the right free play's force "
                   "has a third harmonic of 35-45 % of its first (the aileron leaves the "
                   "zone by a third of its amplitude); the frequency comes out about 9 % high."
                   " The same plant with five harmonics matches the simulation to 0.1 % "
                   "(test_five_harmonic_balance_against_the_simulation)")
@pytest.mark.parametrize("aero", list(AEROS))
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_harmonic_balance_frequency_within_5_percent(balanced, simulated, scenario, aero):
    assert balanced[(scenario, aero)].frequency_hz == pytest.approx(simulated[scenario]["f"],
                                                                    rel=0.05)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the left aileron (linear, outside its zone) moves "
                   "about 10 % of the right one's amplitude, driven through the structure by "
                   "the right free play's force, whose describing function misses the "
                   "simulated first harmonic by 15-30 % in magnitude and phase (waveform): "
                   "20-40 % low; five harmonics on the same plant match it to 0.5 %")
@pytest.mark.parametrize("aero", list(AEROS))
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_harmonic_balance_left_aileron_within_5_percent(balanced, simulated, scenario, aero):
    amp = _sim_amplitudes(simulated[scenario])
    assert balanced[(scenario, aero)].amplitudes[1] == pytest.approx(amp[1], rel=0.05)


@pytest.fixture(scope="module")
def multi(balanced, harmonic):
    """Harmonic balance with harmonics 1..5 from the one-harmonic cycles."""
    return {key: multi_harmonic_balance(harmonic[key], sol, harmonics=5, case=str(key))
            for key, sol in balanced.items()}


@pytest.mark.slow
@pytest.mark.parametrize("aero", list(AEROS))
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_five_harmonic_balance_against_the_simulation(multi, simulated, scenario, aero):
    """The acceptance with harmonics 1..5: frequency and both first-harmonic amplitudes
    within 5 % of the time simulation on the simulated (rational) aerodynamics, in fact to
    0.1 % and 0.5 %: the one-harmonic error is the describing function's, not the plant's.
    On the tabulated GAFs the frequency and the right aileron are within 2 %; the left one
    (10 % of the right's motion) is 5-10 % low there, the difference between the exact and
    the fitted aerodynamics (the two loops' left rows differ by about 25 % at the LCO
    frequency, test_tabulated_option_limit_and_rfa_consistency)."""
    m, d = multi[(scenario, aero)], simulated[scenario]
    amp = _sim_amplitudes(d)
    assert m.converged and m.stable
    if aero == "rational":
        assert m.frequency_hz == pytest.approx(d["f"], rel=1e-3)
        assert np.allclose(m.amplitudes, amp, rtol=5e-3)
        # offsets 0.3-0.5 % apart on the built-in mesh: the simulated mean's drift with the
        # slow roots (up to 9e-5 1/s, 0.5 % over the 60-s run)
        assert np.allclose(m.offsets, d["S0"], rtol=1e-2)
    else:
        assert m.frequency_hz == pytest.approx(d["f"], rel=0.02)
        assert m.amplitudes[0] == pytest.approx(amp[0], rel=0.02)
        assert m.amplitudes[1] == pytest.approx(amp[1], rel=0.10)
