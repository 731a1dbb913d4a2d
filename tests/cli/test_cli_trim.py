"""``aeroservo trim uav``: the 1-g level-flight trim table and JSON."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
from cli_models import model_files

from aeroservo.cli import main


def test_trim_json_all_numbers(capsys):
    code = main(["trim", "uav", "--speed", "25", "--aileron-deg", "-0.5", "--gap-deg", "0.5",
                 "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == "uav" and doc["velocity"] == 25.0
    assert doc["q"] == pytest.approx(0.5 * 1.225 * 25.0**2)
    assert doc["alpha_deg"] == pytest.approx(math.degrees(doc["alpha_rad"]))
    (act,) = doc["actuators"]
    assert act["command_deg"] == pytest.approx(-0.5) and act["gap_deg"] == pytest.approx(0.5)
    assert act["delta_t_deg"] == pytest.approx(act["command_deg"] + act["delta_s_deg"])
    s, d, m = act["delta_s_deg"], act["gap_deg"], act["actuator_hinge_moment"]
    expected = {"above": s > d and m < 0, "below": s < -d and m > 0,
                "inside": abs(s) <= d and m == 0}
    assert expected[act["region"]]
    assert abs(doc["load_factor"] - 1.0) < 1e-8
    assert abs(doc["pitching_moment_residual"]) < 1e-8
    diff = doc["asymmetric_route_difference"]
    assert max(diff.values()) < 1e-6
    assert len(doc["xi"]) == 17 and "stabilizer" in doc["controls_deg"]


def test_trim_without_free_play_differs_and_is_linear(capsys):
    assert main(["trim", "uav", "--no-free-play", "--json"]) == 0
    lin = json.loads(capsys.readouterr().out)
    assert main(["trim", "uav", "--gap-deg", "0", "--json"]) == 0
    zero = json.loads(capsys.readouterr().out)
    assert lin["actuators"][0]["region"] == "linear" and lin["actuators"][0]["gap_deg"] is None
    assert zero["alpha_rad"] == pytest.approx(lin["alpha_rad"], rel=1e-10)
    assert zero["actuators"][0]["delta_s_rad"] == pytest.approx(
        lin["actuators"][0]["delta_s_rad"], rel=1e-10)


def test_trim_table():
    proc = subprocess.run([sys.executable, "-m", "aeroservo.cli", "trim", "uav"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    for label in ("angle of attack alpha", "stabilizer", "delta_s", "delta_t",
                  "actuator hinge moment", "aerodynamic hinge moment", "free-play region",
                  "load factor", "N m", "deg", "m/s"):
        assert label in out


@pytest.mark.parametrize("args, message", [
    (["trim", "uav", "--gap-deg", "-0.5"], "half-gap"),
    (["trim", "uav", "--speed", "nan"], "speed"),
    (["trim", "nosuch"], "unknown model"),
    (["trim", "conner1997"], "needs an aircraft"),
    (["trim", "uav", "--actuator", "rudder"], "no actuator 'rudder'"),
    (["trim", "uav", "--command-deg", "inf"], "--command-deg"),
])
def test_trim_errors_one_line_exit_2(capsys, args, message):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and err.count("\n") == 1


def test_trim_of_a_model_file_matches_the_builtin(tmp_path_factory, capsys):
    files = model_files(tmp_path_factory)
    assert main(["trim", "uav", "--json"]) == 0
    builtin = json.loads(capsys.readouterr().out)
    assert main(["trim", str(files["uav"]), "--aileron-deg", "-0.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == str(files["uav"])
    for key in ("alpha_rad", "controls_rad", "xi", "lift", "actuators"):
        assert doc[key] == builtin[key], key
