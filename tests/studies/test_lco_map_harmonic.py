"""The harmonic-balance engine of the LCO maps (studies.lco_map.harmonic_engine): the Conner
section's cases against the harmonic balance of ``aeroservo validate conner1997`` and of
``aeroservo lco predict`` (same solver, same cycle: tight tolerances), against the
time-simulation engine on the low branch through ``run_map`` with both engines (the issue's
acceptance band: 2 % frequency, the five-harmonic amplitude within 5 %), no cycle well below
the fold, bit-identical maps on one and two pool workers, the aircraft case on the coarse UAV
mesh against its time simulation, and the bad inputs.

Compared amplitudes (chosen before comparing): against the solver, the flap's first
harmonic (what both compute); against the time simulation, the half peak-to-peak of the
five-harmonic cycle's reconstructed flap rotation against the simulation's half
peak-to-peak over its analysis window (the quantity both engines record as the amplitude).
"""

from __future__ import annotations

import json
import math
import textwrap
import warnings

import numpy as np
import pytest

from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.studies.lco_map import (
    HARMONIC_STATUSES,
    HarmonicBalanceEngine,
    ProcessPool,
    read_map,
    run_map,
)
from aeroservo.studies.lco_map.harmonic_engine import mode_frequencies, starting_guesses

#: U_F of the section (the published linear flutter speed, as lco predict's --ratio)
U_F = 23.9

CONNER = """
[model]
name = "conner1997"

[map]
engine = {engine}
reference_speed_mps = 23.9
signals = {signals}
{extra}

[map.axes]
{axes}
"""


def _spec(tmp_path, *, engine='"harmonic-balance"', extra="",
          axes="speed_ratio = { values = [0.3] }", name="map.toml",
          signals='["beta", "alpha", "h"]'):
    p = tmp_path / name
    p.write_text(textwrap.dedent(CONNER.format(engine=engine, extra=extra, axes=axes,
                                               signals=signals)))
    return read_map(p)


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def section():
    from aeroservo.models.conner import build_conner

    return build_conner()


def _status(name: str) -> int:
    return HARMONIC_STATUSES.index(name)


# -- the engine against the solver of validate conner1997 / lco predict ---------------------

@pytest.mark.parametrize("u", [0.25, 0.30, 0.40])
def test_one_harmonic_case_is_the_validated_cycle(tmp_path, section, u):
    """K = 1: the case's cycle is the low-branch cycle of ``validate conner1997``
    (ConnerSection.harmonic_balance, Newton from 4.8 Hz) and of ``lco predict``'s branch
    start (4.8 Hz, 1.22 delta): same frequency, flap amplitude and (h, alpha) amplitudes, to
    the solver's tolerance; stable (the branch is stable above its fold at 0.14-0.20 U_F)."""
    from aeroservo.analysis.harmonic import harmonic_balance

    spec = _spec(tmp_path)
    (engine,) = spec.engines
    assert engine.harmonics == 1 and engine.aerodynamics == "theodorsen"
    rec = engine.run(spec.target, {"speed_ratio": u}, spec.signals)
    v = u * U_F
    d = section.params.delta
    validated = section.harmonic_balance(v)
    predicted = harmonic_balance(section.harmonic_plant(v), frequency_hz=4.8,
                                 amplitudes=[1.22 * d])
    assert rec["harmonic_status"] == _status("stable-lco") and rec["lco"] == 1
    assert rec["stable_solutions"] >= 1 and predicted.stable
    assert rec["frequency"] == pytest.approx(validated.frequency_hz, rel=1e-9)
    assert rec["frequency"] == pytest.approx(predicted.frequency_hz, rel=1e-9)
    assert rec["delta_flap_first_harmonic"] / d == pytest.approx(validated.amplitude_ratio,
                                                                  rel=1e-9)
    assert rec["delta_flap_phase"] == 0.0 and abs(rec["delta_flap_offset"]) < 1e-12 * d
    # one harmonic: the recorded amplitude of a signal is its first harmonic
    assert rec["beta_cycle_amplitude"] == pytest.approx(rec["delta_flap_first_harmonic"],
                                                        rel=1e-12)
    for s in ("h", "alpha"):
        assert rec[f"{s}_cycle_amplitude"] == pytest.approx(predicted.output(s)[0], rel=1e-8)
    assert rec["residual"] <= 1e-11 and rec["newton_iterations"] > 0


def test_five_harmonic_case_is_the_validated_multi_harmonic_cycle(tmp_path, section):
    """K = 5: frequency and flap first harmonic of the balance with harmonics 1-5 that
    ``validate conner1997`` compares with the simulation (multi_harmonic_balance from the
    one-harmonic cycle), and the amplitude is the reconstructed half peak-to-peak, above
    the first harmonic (the flap's nearly triangular motion)."""
    from aeroservo.analysis.harmonic import harmonic_balance, multi_harmonic_balance

    spec = _spec(tmp_path, extra="harmonics = 5")
    rec = spec.engines[0].run(spec.target, {"speed_ratio": 0.3}, spec.signals)
    plant = section.harmonic_plant(0.3 * U_F)
    one = harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.22 * section.params.delta])
    ref = multi_harmonic_balance(plant, one, harmonics=5)
    assert rec["harmonic_status"] == _status("stable-lco") and ref.stable
    assert rec["frequency"] == pytest.approx(ref.frequency_hz, rel=1e-8)
    assert rec["delta_flap_first_harmonic"] == pytest.approx(ref.amplitudes[0], rel=1e-8)
    theta = np.linspace(0.0, 2.0 * np.pi, 4096, endpoint=False)
    w = ref.waveform(0, theta)
    assert rec["beta_cycle_amplitude"] == pytest.approx(0.5 * (w.max() - w.min()), rel=1e-6)
    assert rec["beta_cycle_amplitude"] > 1.1 * rec["delta_flap_first_harmonic"]


def test_rfa_aerodynamics_is_the_simulated_plant(tmp_path, section):
    """``aerodynamics = "rfa"``: the balance of the RFA plant the simulation integrates
    (ConnerSection.harmonic_plant(rfa=True)), within 1 % of the exact Theodorsen cycle."""
    from aeroservo.analysis.harmonic import harmonic_balance

    spec = _spec(tmp_path, extra='aerodynamics = "rfa"')
    assert spec.engines[0].aerodynamics == "rfa"
    rec = spec.engines[0].run(spec.target, {"speed_ratio": 0.3}, spec.signals)
    ref = harmonic_balance(section.harmonic_plant(0.3 * U_F, rfa=True), frequency_hz=4.8,
                           amplitudes=[1.22 * section.params.delta])
    assert rec["frequency"] == pytest.approx(ref.frequency_hz, rel=1e-9)
    assert rec["delta_flap_first_harmonic"] == pytest.approx(ref.amplitudes[0], rel=1e-9)
    exact = section.harmonic_balance(0.3 * U_F)
    assert rec["frequency"] == pytest.approx(exact.frequency_hz, rel=0.01)


@pytest.mark.parametrize("aero", ["theodorsen", "rfa"])
def test_rates_and_the_flap_signal(tmp_path, aero):
    """The section's other signals on the cycle: ``delta_flap`` is the flap rotation, a rate
    omega times its displacement's amplitude with mean 0 (on the RFA plant its own output,
    the same identity)."""
    spec = _spec(tmp_path, extra=f'aerodynamics = "{aero}"',
                 signals='["beta", "beta_dot", "alpha_dot", "alpha", "delta_flap"]')
    rec = spec.engines[0].run(spec.target, {"speed_ratio": 0.3}, spec.signals)
    w = 2.0 * math.pi * rec["frequency"]
    assert rec["delta_flap_cycle_amplitude"] == pytest.approx(rec["beta_cycle_amplitude"],
                                                              rel=1e-9)
    for s in ("beta", "alpha"):
        assert rec[f"{s}_dot_cycle_amplitude"] == pytest.approx(
            w * rec[f"{s}_cycle_amplitude"], rel=1e-9)
        assert abs(rec[f"{s}_dot_cycle_mean"]) < 1e-12


def test_no_cycle_well_below_the_fold(tmp_path):
    """U/U_F = 0.1, well below the low branch's fold (0.14-0.20 U_F): no start converges;
    status "no-lco", lco 0, no solution, NaN values (not an error)."""
    spec = _spec(tmp_path, axes="speed_ratio = { values = [0.1] }")
    rec = spec.engines[0].run(spec.target, {"speed_ratio": 0.1}, spec.signals)
    assert rec["harmonic_status"] == _status("no-lco") and rec["lco"] == 0
    assert rec["solutions"] == rec["stable_solutions"] == rec["newton_iterations"] == 0
    for k in ("frequency", "delta_flap_first_harmonic", "beta_cycle_amplitude", "residual"):
        assert math.isnan(rec[k]), k


def _assert_failed(rec):
    assert rec["harmonic_status"] == _status("failed") and rec["lco"] == 0
    assert rec["solutions"] == rec["stable_solutions"] == rec["newton_iterations"] == 0
    for k in ("frequency", "delta_flap_first_harmonic", "beta_cycle_amplitude", "residual"):
        assert math.isnan(rec[k]), k


def test_no_equilibrium_is_the_status_failed(tmp_path, monkeypatch):
    """A point whose plant has no static equilibrium or no modes to start from (the
    ModelError of the guesses, e.g. divergence) is the status "failed", NaN values, not an
    error of the case."""
    from aeroservo.studies.lco_map import harmonic_engine

    def no_guesses(*_a, **_k):
        raise ModelError("no static equilibrium (divergence)")

    monkeypatch.setattr(harmonic_engine, "starting_guesses", no_guesses)
    spec = _spec(tmp_path)
    _assert_failed(spec.engines[0].run(spec.target, {"speed_ratio": 0.3}, spec.signals))


def test_one_harmonic_cycles_without_a_multi_harmonic_one_are_failed(tmp_path, monkeypatch):
    """K > 1: one-harmonic cycles found (0.3 U_F has the stable low branch) but none of them
    continued to harmonics 1..K: "failed", not "no-lco" (cycles were there) and not the
    one-harmonic cycle reported as if it were the K-harmonic one."""
    import aeroservo.analysis.harmonic as harmonic

    calls = []

    def diverges(*_a, **_k):
        calls.append(1)
        raise ModelError("multi-harmonic Newton did not converge")

    monkeypatch.setattr(harmonic, "multi_harmonic_balance", diverges)
    spec = _spec(tmp_path, extra="harmonics = 5")
    assert spec.engines[0].harmonics == 5
    _assert_failed(spec.engines[0].run(spec.target, {"speed_ratio": 0.3}, spec.signals))
    assert calls  # the one-harmonic stage found cycles to continue


def test_guesses_are_the_modes_and_the_gap(tmp_path, section):
    """The starting guesses: the disconnected and the connected section's least damped
    modes, disconnected first, each with 1.2 and 2 half-gaps about the zone's centre."""
    spec = _spec(tmp_path)
    setup = spec.target.harmonic({"speed_ratio": 0.3}, aerodynamics="theodorsen",
                                 signals=spec.signals)
    freqs = mode_frequencies(setup.system, setup.elements)
    guesses = starting_guesses(setup.plant, freqs)
    d = section.params.delta
    assert len(guesses) == 2 * len(freqs) and 4 <= len(freqs) <= 6
    assert [g["amplitudes"][0] / d for g in guesses[:2]] == pytest.approx([1.2, 2.0])
    assert all(g["offsets"] == [0.0] for g in guesses)
    assert [g["frequency_hz"] for g in guesses] == [f for f in freqs for _ in range(2)]

    def least_damped(actuator: str) -> float:
        ev = np.linalg.eigvals(section.plant(0.3 * U_F, actuator).A)
        ev = ev[ev.imag > 0]
        return float(ev[np.argmax(ev.real)].imag / (2 * np.pi))

    assert freqs[0] == pytest.approx(least_damped("disconnected"), rel=1e-12)
    assert min(abs(f / least_damped("connected") - 1) for f in freqs[1:]) < 1e-12


def test_quantities_fixed_and_apart_from_the_simulation(tmp_path):
    """The engine's quantities depend on the spec only; besides ``lco`` none shares a name
    with the time simulation's, and with both engines the prefixed names are unique."""
    spec = _spec(tmp_path, engine='["time-simulation", "harmonic-balance"]')
    sim, hb = spec.engines
    units = spec.target.signal_units
    names_hb = {q.name for q in hb.quantities(spec.signals, units)}
    names_sim = {q.name for q in sim.quantities(spec.signals, units)}
    assert names_hb & names_sim == {"lco"}
    assert {"harmonic_status", "frequency", "delta_flap_first_harmonic", "delta_flap_phase",
            "delta_flap_offset", "beta_cycle_amplitude", "h_cycle_mean", "solutions",
            "stable_solutions", "residual", "newton_iterations"} <= names_hb
    all_names = [q.name for q in spec.quantities()]
    assert len(set(all_names)) == len(all_names)
    assert "harmonic_balance_lco" in all_names and "time_simulation_lco" in all_names
    status = next(q for q in hb.quantities(spec.signals, units)
                  if q.name == "harmonic_status")
    assert status.statuses == HARMONIC_STATUSES


# -- run_map with both engines -------------------------------------------------------------

#: the low branch by both engines: 20 s simulations analysed over their second half, the
#: balance with five harmonics
BOTH = dict(engine='["time-simulation", "harmonic-balance"]',
            extra=("duration_s = 20.0\ntime_step_s = 0.0025\nwindow_s = [10.0, 20.0]\n"
                   "harmonics = 5\n\n[map.fixed]\ndisturbance = 0.1"),
            axes="speed_ratio = { values = [0.3, 0.35] }\ngap_deg = { values = [1.0, 2.12] }")


@pytest.fixture(scope="module")
def both_map(tmp_path_factory):
    d = tmp_path_factory.mktemp("both")
    spec = _spec(d, **BOTH)
    return spec, run_map(spec, d / "out", executor=ProcessPool(1))


def test_both_engines_agree_on_the_low_branch(both_map):
    """Both engines on the low branch (0.30, 0.35 U_F, two gaps): both find a limit cycle;
    the five-harmonic frequency within 2 % and amplitude (half peak-to-peak of the flap)
    within 5 % of the simulated ones (measured: 0.03 % and 1.3 %)."""
    _, m = both_map
    ds = m.dataset
    sim_f = ds["time_simulation_beta_frequency"].values
    hb_f = ds["harmonic_balance_frequency"].values
    sim_a = ds["time_simulation_beta_amplitude"].values
    hb_a = ds["harmonic_balance_beta_cycle_amplitude"].values
    assert np.all(ds["time_simulation_lco"].values == 1)
    assert np.all(ds["harmonic_balance_lco"].values == 1)
    assert np.all(ds["harmonic_balance_harmonic_status"].values == _status("stable-lco"))
    assert np.max(np.abs(hb_f / sim_f - 1.0)) < 0.02
    assert np.max(np.abs(hb_a / sim_a - 1.0)) < 0.05
    # gap scaling (no preload): the amplitude is proportional to the gap, the frequency not
    ratio = hb_a[:, 1] / hb_a[:, 0]
    assert ratio == pytest.approx(np.full(2, 2.12), rel=1e-6)
    assert hb_f[:, 1] == pytest.approx(hb_f[:, 0], rel=1e-8)


def test_two_engine_summary_counts_per_engine(both_map):
    """A map of both engines: ``summary()`` has no single ``lco_cases`` (which engine's?)
    but the counts of each engine, from its own quantities."""
    spec, m = both_map
    doc = m.summary()
    assert doc["lco_cases"] is None
    ds = m.dataset
    assert set(doc["engines"]) == {e.name for e in spec.engines}
    for e in spec.engines:
        p = spec.prefix(e)
        assert doc["engines"][e.name]["lco_cases"] == int((ds[f"{p}lco"].values == 1).sum())
    statuses = doc["engines"]["harmonic-balance"]["statuses"]
    assert statuses["stable-lco"] == ds["harmonic_balance_lco"].size
    assert "statuses" not in doc["engines"]["time-simulation"]


def test_one_and_two_workers_bit_identical(both_map, tmp_path):
    spec, ref = both_map
    m = run_map(spec, tmp_path / "out", executor=ProcessPool(2), chunk=1)
    a, b = ref.dataset, m.dataset
    assert sorted(a.data_vars) == sorted(b.data_vars)
    for k in a.data_vars:
        x, y = np.asarray(a[k].values), np.asarray(b[k].values)
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), k


def test_heat_maps_of_both_engines_and_of_the_balance_alone(both_map, tmp_path):
    """The heat maps draw a row per engine (both) or one row (harmonic balance alone)."""
    from aeroservo.plots.lco_map import plot_lco_map

    _, m = both_map
    fig = plot_lco_map(m, tmp_path / "both.png")
    assert len([ax for ax in fig.axes if ax.get_label() != "<colorbar>"]) == 4
    assert (tmp_path / "both.png").stat().st_size > 5_000
    names = [k.removeprefix("harmonic_balance_") for k in m.dataset.data_vars
             if k.startswith("harmonic_balance_")]
    alone = m.dataset[[f"harmonic_balance_{k}" for k in names]].rename(
        {f"harmonic_balance_{k}": k for k in names})
    alone.attrs["engine"] = '[{"name": "harmonic-balance"}]'
    fig = plot_lco_map(alone)
    assert len([ax for ax in fig.axes if ax.get_label() != "<colorbar>"]) == 2


# -- an aircraft case -------------------------------------------------------------------------

UAV = """
[model]
name = "uav"

[flight]
speed = 25.0

[freeplay]
right_deg = 0.5
left_deg = 0.5

[simulation]
{simulation}

[outputs]
signals = ["delta_s_aileron_right", "delta_s_aileron_left", "roll_rate"]

[map]
engine = ["time-simulation", "harmonic-balance"]
{extra}

[map.axes]
flight.speed = {{ values = [25.0] }}
"""

STEP = 'scenario = "open-loop-step"\nduration = 30.0\noutput_rate = 200.0'


def _uav(tmp_path, simulation: str = STEP, extra: str = "harmonics = 5\nwindow_s = [15.0, 30.0]"):
    p = tmp_path / "uav.toml"
    p.write_text(textwrap.dedent(UAV.format(simulation=simulation, extra=extra)))
    return read_map(p)


@pytest.mark.slow  # the coarse UAV's plants (~15 s with the AICs cached) and a 30-s run
def test_aircraft_case_against_its_simulation(tmp_path, uav_coarse, aic_cache, monkeypatch):
    """The open-loop aileron step of the UAV on the coarse mesh (its plants stand in for
    the built-in model's in this process) at 25 m/s: the five-harmonic balance on the
    tabulated GAFs has one stable cycle, its frequency within 5 % of the time simulation of
    the same case (measured 0.45 %), and the right spring's offset is the simulated mean."""
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.studies import cases

    plants = aircraft_plants(uav_coarse, rfa="minimum_state", cache=aic_cache)
    monkeypatch.setitem(cases._PLANTS, "builtin:uav", plants)
    spec = _uav(tmp_path)
    sim, hb = spec.engines
    assert hb.aerodynamics == "tabulated"
    assert hb.elements == ("delta_s_aileron_right", "delta_s_aileron_left")
    point = {"flight.speed": 25.0}
    s = sim.run(spec.target, point, spec.signals)
    h = hb.run(spec.target, point, spec.signals)
    assert h["harmonic_status"] == _status("stable-lco") and h["lco"] == 1
    f_sim = s["delta_s_aileron_right_frequency"]
    assert abs(h["frequency"] / f_sim - 1.0) < 0.05
    right = "delta_s_aileron_right"
    assert h[f"{right}_offset"] == pytest.approx(s[f"{right}_mean"], abs=0.05 * abs(
        s[f"{right}_mean"]))
    assert h[f"{right}_cycle_amplitude"] == pytest.approx(s[f"{right}_amplitude"], rel=0.1)
    assert h["delta_s_aileron_left_phase"] != 0.0  # relative to the right side's


# -- bad input ------------------------------------------------------------------------------

@pytest.mark.parametrize("extra, message", [
    ("harmonics = 0", "must be >= 1"),
    ("harmonics = 2.5", "expected an integer"),
    ("harmonics = 33", "must be <= 32"),
    ('aerodynamics = "vortex"', "'vortex' is not one of"),
    ('aerodynamics = "tabulated"', "not offered by model conner1997"),
])
def test_bad_keys_name_key_and_line(tmp_path, extra, message):
    with pytest.raises(ModelError, match=message) as exc:
        _spec(tmp_path, extra=extra)
    text = str(exc.value)
    assert "line " in text and extra.split(" = ")[0] in text


def test_keys_of_an_unselected_engine_are_accepted(tmp_path):
    """A key of the engine that is not selected is read, checked and has no effect."""
    spec = _spec(tmp_path, engine='"time-simulation"', extra="harmonics = 3")
    assert [e.name for e in spec.engines] == ["time-simulation"]
    spec = _spec(tmp_path, extra="duration_s = 5.0\nlco_signal = \"beta\"")
    assert spec.engines == (HarmonicBalanceEngine(1, "theodorsen", ("delta_flap",)),)
    with pytest.raises(ModelError, match="harmonics"):
        _spec(tmp_path, engine='"time-simulation"', extra="harmonics = 0")


def test_engine_checks_its_fields():
    with pytest.raises(ModelError, match="harmonics must be an integer"):
        HarmonicBalanceEngine(harmonics=0)
    with pytest.raises(ModelError, match="aerodynamics must be one of"):
        HarmonicBalanceEngine(aerodynamics="strip")


def test_aircraft_map_reads_the_balance(tmp_path):
    """An aircraft map: the free plays of both sides, the tabulated GAFs by default, "rfa"
    offered, "theodorsen" (the section's) not."""
    hb = _uav(tmp_path).engines[1]
    assert hb == HarmonicBalanceEngine(5, "tabulated", ("delta_s_aileron_right",
                                                        "delta_s_aileron_left"))
    assert _uav(tmp_path, extra='aerodynamics = "rfa"').engines[1].aerodynamics == "rfa"
    with pytest.raises(ModelError, match="not offered by model uav") as exc:
        _uav(tmp_path, extra='aerodynamics = "theodorsen"')
    assert "line " in str(exc.value)


def test_aircraft_command_history_is_rejected(tmp_path):
    """A case driven by a command history has no periodic steady state."""
    cmd = ('duration = 3.0\noutput_rate = 200.0\n\n[simulation.command]\n'
           'signal = "delta_cmd_anti"\ntimes = [0.0, 1.0]\nvalues = [0.0, 0.5]')
    with pytest.raises(ModelError, match="periodic steady state") as exc:
        _uav(tmp_path, simulation=cmd, extra="")
    assert "line " in str(exc.value)


# -- the command ------------------------------------------------------------------------------

def test_cli_prints_and_plots_a_harmonic_only_map(tmp_path, capsys):
    """``aeroservo lco map`` of a harmonic-balance map: the JSON summary counts its stable
    cases and statuses, the text line names them, ``--plot`` writes the heat maps."""
    from aeroservo.cli import main

    p = tmp_path / "hb.toml"
    p.write_text(textwrap.dedent(CONNER.format(
        engine='"harmonic-balance"', extra="", signals='["beta"]',
        axes="speed_ratio = { values = [0.1, 0.3] }\ngap_deg = { values = [1.0, 2.12] }")))
    out = tmp_path / "out"
    assert main(["lco", "map", str(p), "--out", str(out), "--json",
                 "--plot", str(tmp_path / "hb.png")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["engines"] == {"harmonic-balance": {
        "lco_cases": 2, "statuses": {"stable-lco": 2, "unstable-only": 0, "no-lco": 2,
                                     "failed": 0}}}
    assert doc["lco_cases"] == 2 and (tmp_path / "hb.png").stat().st_size > 5_000
    assert main(["lco", "map", str(p), "--out", str(out), "--resume"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "harmonic-balance: 2 with a stable limit cycle (stable-lco 2, no-lco 2)" in text
