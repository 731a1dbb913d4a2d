"""``aeroservo simulate``: one free-play time history and its LCO summary."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from cli_models import model_files

from aeroservo.cli import main


def test_simulate_table_csv_and_plot(tmp_path, capsys):
    out = tmp_path / "sub" / "th.csv"
    png = tmp_path / "th.png"
    code = main(["simulate", "conner1997", "--speed", "15", "--duration", "20",
                 "--out", str(out), "--plot", str(png)])
    text = capsys.readouterr().out
    assert code == 0
    assert "conner1997 at 15 m/s" in text
    for name in ("h", "alpha", "beta"):
        assert name in text
    assert "frequency Hz" in text
    assert png.stat().st_size > 0
    with out.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t_s", "h_m", "alpha_rad", "beta_rad"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (8001, 4)
    np.testing.assert_allclose(data[:, 0], np.linspace(0.0, 20.0, 8001), rtol=0, atol=1e-12)
    assert data[0, 2] == pytest.approx(0.1 * np.radians(2.12), rel=1e-12)  # alpha(0)
    # the flap goes beyond the gap: the free play is active
    assert np.abs(data[:, 3]).max() > np.radians(2.12)
    assert not list(tmp_path.glob("sub/.*.tmp"))  # atomic write leaves no temporary file


def test_simulate_json_summary(capsys):
    code = main(["simulate", "conner1997", "--speed", "15", "--duration", "60", "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == "conner1997" and doc["speed"] == 15.0
    assert doc["simulation_status"] == "ok" and doc["events"] > 0
    assert set(doc["outputs"]) == {"h", "alpha", "beta"}
    beta = doc["outputs"]["beta"]
    assert beta["unit"] == "deg"
    # above the change of branch (0.53 U_F = 12.7 m/s): a settled, nearly sinusoidal LCO of
    # the flap beyond the 2.12 deg half-gap at 11.04 Hz (measured), all outputs in phase lock
    for name, s in doc["outputs"].items():
        assert s["status"] == "lco", (name, s["reason"])
        assert s["frequency_hz"] == pytest.approx(11.04, rel=0.01)
    assert 2.12 < beta["amplitude"] < 3 * 2.12
    assert beta["rms"] == pytest.approx(beta["amplitude"] / 2**0.5, rel=0.05)


def test_simulate_gap_scales_the_response(capsys):
    docs = []
    for gap in ("2.12", "1.06"):
        assert main(["simulate", "conner1997", "--speed", "12", "--duration", "10",
                     "--gap-deg", gap, "--json"]) == 0
        docs.append(json.loads(capsys.readouterr().out))
    a, b = (d["outputs"]["beta"]["rms"] for d in docs)
    assert b == pytest.approx(a / 2, rel=1e-12)


@pytest.mark.parametrize(
    "args,message",
    [
        (["simulate", "uav", "--speed", "20"], "--scenario is required"),
        (["simulate", "uav", "--scenario", "loop"], "unknown scenario 'loop'"),
        (["simulate", "uav", "--scenario", "roll-maneuver", "--duration", "-1"], "duration"),
        (["simulate", "conner1997"], "--speed (m/s) is required"),
        (["simulate", "conner1997", "--speed", "10", "--scenario", "roll-maneuver"],
         "aircraft models only"),
        (["simulate", "nosuch", "--speed", "20"], "unknown model 'nosuch'"),
        (["simulate", "goland", "--speed", "20"], "needs conner1997 or an aircraft"),
        (["simulate", "no/such.toml", "--scenario", "roll-maneuver"], "not found"),
        (["simulate", "uav", "--scenario", "roll-maneuver", "--actuator", "rudder"],
         "no actuator 'rudder'"),
        (["simulate", "uav", "--scenario", "roll-maneuver", "--roll-rate", "p"],
         "no sensor 'p'"),
        (["simulate", "conner1997", "--speed", "-3"], "speed"),
        (["simulate", "conner1997", "--speed", "10", "--duration", "0"], "duration"),
        (["simulate", "conner1997", "--speed", "10", "--dt", "5", "--duration", "10"], "dt"),
        (["simulate", "conner1997", "--speed", "10", "--gap-deg", "0"], "gap"),
    ],
)
def test_simulate_bad_input_one_line_exit_2(args, message, capsys):
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_simulate_as_a_user_runs_it(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "aeroservo.cli", "simulate", "uav", "--speed",
                           "20"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: simulate uav: --scenario is required")
    assert "Traceback" not in proc.stderr


def test_simulate_unwritable_output_is_one_line_exit_2(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    code = main(["simulate", "conner1997", "--speed", "10", "--duration", "2",
                 "--out", str(blocker / "out.csv")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("error: cannot access") and err.count("\n") == 1
    assert not (blocker.parent / "out.csv").exists()


def test_simulate_a_model_file_scenario(tmp_path_factory, tmp_path, capsys):
    """A maneuver scenario on an aircraft given as a model file (the UAV's): JSON, CSV with
    units from the signal names, and the maneuver figure."""
    files = model_files(tmp_path_factory)
    out, png = tmp_path / "th.csv", tmp_path / "th.png"
    code = main(["simulate", str(files["uav"]), "--scenario", "roll-step-linear",
                 "--duration", "1", "--json", "--out", str(out), "--plot", str(png)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["scenario"] == "roll-step-linear" and doc["actuator"] == "aileron"
    assert doc["speed"] == 25.0 and doc["controller"]["kp"] > 0
    assert set(doc["trim"]) == {"aileron"}
    with out.open() as fh:
        header = next(csv.reader(fh))
    assert header[:3] == ["t_s", "p_ref_radpers", "roll_rate_radpers"]
    assert "delta_s_aileron_right_rad" in header and "HM_aileron_left_Nm" in header
    assert png.stat().st_size > 0
