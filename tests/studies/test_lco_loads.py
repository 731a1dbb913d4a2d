"""Loads, accelerations and hinge moments during the UAV's open-loop asymmetric LCO (the
step scenario of Fig. 4), in the scenario summary and in the summary.json of a case run."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from aeroservo.studies.scenarios import maneuver_study, run_scenario

SIDES = ("right", "left")
QUANTITIES = ("shear", "bending", "torsion")
#: stated tolerances of the two methods' LCO amplitudes (relative to the SF one), measured
#: 3.7 % / 2.1 % (shear right / left), 0.5 % / 0.2 % (bending), 0.4 % / 0.6 % (torsion)
TOLERANCE = {"shear": 0.06, "bending": 0.02, "torsion": 0.02}


@pytest.fixture(scope="module")
def study(uav):
    from aeroservo.ase.plants import aircraft_plants

    return maneuver_study(aircraft_plants(uav, rfa="minimum_state"))


@pytest.fixture(scope="module")
def run(study):
    return run_scenario("open-loop-step", study, duration=30.0)


def test_every_load_acceleration_and_hinge_moment_is_summarized(run):
    names = [f"root_{q}_{m}_{s}" for q in QUANTITIES for m in ("md", "sf") for s in SIDES]
    expected = {*names, "acc_tz_roll_rate", "M_aileron_right", "M_aileron_left"}
    assert expected <= set(run.loads)
    assert set(run.as_dict()["loads"]) == set(run.loads)
    lco = {e["output"]: e for e in run.lco}
    f_lco = lco["delta_s_aileron_right"]["frequency_hz"]
    for n in expected:
        e = run.loads[n]
        assert math.isfinite(e["amplitude"]) and e["amplitude"] > 0, n
        assert math.isfinite(e["rms"]) and 0 < e["rms"] <= 2 * e["amplitude"], n
        assert e["peak"] >= e["amplitude"]
    for n in ("root_bending_sf_right", "root_shear_md_right", "acc_tz_roll_rate",
              "M_aileron_right"):
        # the loads oscillate with the limit cycle
        assert run.loads[n]["frequency_hz"] == pytest.approx(f_lco, rel=0.01), n
    assert run.loads["root_bending_sf_right"]["unit"] == "N m"
    assert run.loads["root_shear_sf_left"]["unit"] == "N"
    assert run.loads["acc_tz_roll_rate"]["unit"] == "m/s^2"


@pytest.mark.parametrize("side", SIDES)
@pytest.mark.parametrize("quantity", QUANTITIES)
def test_the_two_methods_agree_on_the_lco_amplitudes(run, quantity, side):
    md = run.loads[f"root_{quantity}_md_{side}"]["amplitude"]
    sf = run.loads[f"root_{quantity}_sf_{side}"]["amplitude"]
    assert abs(md - sf) / sf < TOLERANCE[quantity]


def test_asymmetric_lco_loads_larger_on_the_right(run):
    """The right aileron oscillates beyond its zone, the left one much less (Fig. 4): the
    right hinge moment's amplitude is the larger one."""
    assert run.loads["M_aileron_right"]["amplitude"] > 1.5 * run.loads["M_aileron_left"][
        "amplitude"]


@pytest.mark.parametrize("side", SIDES)
def test_hinge_moment_amplitude_is_k_times_the_excursion_beyond_the_gap(run, study, side):
    """Independent check of the recorded free-play force: over the LCO window its amplitude
    (half peak-to-peak) is k_theta/2 times how far s goes beyond each end of the free-play
    zone, from the spring deformation s and the element's breakpoints alone (the right
    aileron crosses its zone, the left one stays in contact on one side)."""
    res = run.result
    el = next(e for e in res.elements if e.input == f"M_aileron_{side}")
    lo, hi = el.breakpoints
    e = run.loads[f"M_aileron_{side}"]
    s = res[f"delta_s_aileron_{side}"]
    m = res[f"M_aileron_{side}"]
    np.testing.assert_array_equal(m, res.forces[:, list(res.elements).index(el)])
    np.testing.assert_allclose(m, el.force(s), rtol=0, atol=1e-12)
    window = (res.t >= e["t_start"]) & (res.t <= e["t_end"])  # the summary's whole cycles
    # the excursion beyond the zone, g(s) = s - clip(s, lo, hi) (monotone): between its
    # values at the extremes of s (both ends beyond the zone, or one side in contact)
    g = lambda v: v - min(max(v, lo), hi)  # noqa: E731
    excess = g(s[window].max()) - g(s[window].min())
    assert excess > 0
    crosses = s[window].min() < lo and s[window].max() > hi
    assert crosses == (side == "right")
    amp = 0.5 * (m[window].max() - m[window].min())  # sampled, as s
    assert amp == pytest.approx(0.5 * study.k_theta * excess, rel=1e-9)
    # the summary refines the extremes between samples (parabolic vertex): within the
    # sampling resolution, (2 pi f dt)^2 / 8 of the signal's amplitude
    assert e["amplitude"] == pytest.approx(amp, rel=2e-3)


def test_case_run_summary_records_the_loads(tmp_path, uav):
    from aeroservo.studies.cases import read_case, run_case
    from conftest import ROOT

    case = tmp_path / "step.toml"
    shutil.copy(ROOT / "examples" / "uav_open_loop_step.toml", case)
    text = case.read_text()
    assert 'signals = ["delta_cmd",' in text
    case.write_text(text.replace('signals = ["delta_cmd",',
                                 'signals = ["root_bending_sf_right", "delta_cmd",'))
    out = run_case(read_case(case), tmp_path / "out")
    loads = out["runs"][0]["loads"]
    for n in ("root_bending_md_right", "root_bending_sf_left", "acc_tz_roll_rate",
              "M_aileron_right"):
        assert loads[n]["amplitude"] > 0 and loads[n]["unit"], n
    doc = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert doc["runs"][0]["loads"]["root_shear_sf_right"]["unit"] == "N"
    # the loads are analysed, and written to the time history only when asked for
    assert "root_bending_md_right" not in doc["runs"][0]["peaks"]
    assert doc["runs"][0]["peaks"]["root_bending_sf_right"]["unit"] == "N m"
    header = (tmp_path / "out" / doc["runs"][0]["csv"]).read_text().splitlines()[:3]
    assert any("root_bending_sf_right" in h for h in header)
    assert not any("root_bending_md_right" in h for h in header)


def test_report_scenario_section_has_the_loads_table(tmp_path, run):
    from aeroservo.report.html import render_report
    from aeroservo.report.result import DemoResult

    res = DemoResult(out_dir=tmp_path, inputs={
        "model": "uav", "speed": 25.0, "gap_deg": 0.5, "aileron_command_deg": -0.5,
        "density": 1.225, "n_modes": 17, "cache": "default", "aeroservo_version": "0.1.0",
        "date": "2026-01-01T00:00:00Z"})
    res.scenarios["open-loop-step"] = run
    text = render_report(res)
    section = text[text.index('<section id="scenarios">'):]
    section = section[:section.index("</section>")]
    assert "summation of forces" in section
    for n in ("root_bending_md_right", "root_bending_sf_left", "acc_tz_roll_rate",
              "M_aileron_right"):
        assert f">{n}<" in section
    amp = run.loads["root_bending_sf_right"]["amplitude"]
    assert f">{amp:.4g}<" in section
