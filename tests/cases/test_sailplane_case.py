"""The example sailplane's case file (free play on the outboard ailerons only, a roll-rate
loop) runs, and case files naming unknown actuators, sensors or signals stop with the key
and its line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from aeroservo.errors import ModelError
from aeroservo.studies.cases import read_case, run_case

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CASE = EXAMPLES / "sailplane_roll_freeplay.toml"


def test_sailplane_case_reads_with_actuator_and_sensor_names():
    spec = read_case(CASE)
    assert spec.actuator == "aileron_outboard"
    assert spec.sensor == "roll_rate" and spec.pitch_actuator == "elevator"
    assert "delta_s_aileron_outboard_left" in spec.signals
    assert spec.units["wing_tip_acceleration"] == "m/s^2"
    assert spec.units["HM_aileron_outboard_right"] == "N m"


@pytest.mark.slow
def test_sailplane_case_runs(tmp_path):
    spec = read_case(CASE)
    doc = run_case(spec, tmp_path)
    run = doc["runs"][0]
    assert run["status"] == "ok"
    assert set(run["lco"]) == {"delta_s_aileron_outboard_right",
                               "delta_s_aileron_outboard_left"}
    acts = run["trim"]["actuators"]
    # the elevator trims the pitching moment; the outboard ailerons are loaded by the trim
    assert acts["elevator"]["command_deg"] != 0.0
    assert acts["aileron_outboard"]["region"] in ("above", "below")
    assert run["controller"]["margins"]["gain_margin_db"] >= 6.0
    assert run["controller"]["margins"]["phase_margin_deg"] >= 45.0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runs"][0]["speed"] == 30.0
    header = (tmp_path / "time_history_30mps.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t_s", "p_ref_degpers", "roll_rate_degpers"]
    assert "wing_tip_acceleration_mpers2" in header


def _case(tmp_path, text: str) -> Path:
    (tmp_path / "sailplane.toml").write_text((EXAMPLES / "sailplane.toml").read_text())
    p = tmp_path / "case.toml"
    p.write_text(text)
    return p


BASE = """[model]
file = "sailplane.toml"
[flight]
speed = 30.0
[freeplay]
actuator = "{actuator}"
[controller]
sensor = "{sensor}"
[simulation]
scenario = "roll-step-freeplay"
[outputs]
signals = [{signals}]
"""


@pytest.mark.parametrize(("fields", "line", "word"), [
    ({"actuator": "flap"}, 6, "unknown actuator 'flap'"),
    ({"actuator": "rudder"}, 6, "unknown actuator 'rudder'"),  # not a mirrored pair
    ({"sensor": "yaw_rate"}, 8, "unknown sensor 'yaw_rate'"),
    ({"signals": '"delta_s_right"'}, 12, "unknown signal 'delta_s_right'"),
])
def test_case_file_names_the_bad_key_and_line(tmp_path, fields, line, word):
    values = {"actuator": "aileron_outboard", "sensor": "roll_rate",
              "signals": '"roll_rate"', **fields}
    p = _case(tmp_path, BASE.format(**values))
    with pytest.raises(ModelError) as err:
        read_case(p)
    msg = str(err.value)
    assert f"line {line}" in msg and word in msg
    assert list(tmp_path.iterdir()) == [tmp_path / "sailplane.toml", p] or \
        sorted(tmp_path.iterdir()) == sorted([tmp_path / "sailplane.toml", p])
