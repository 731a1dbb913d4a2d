"""The command-line interface, run as a user runs it (a subprocess of the console script's
module) and in-process for speed."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest
from cli_models import model_files

from aeroservo.cli import main


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroservo.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_modes_json_layout_and_values():
    proc = _run("modes", "uav", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["model"] == "uav"
    for sym in ("symmetric", "antisymmetric"):
        d = data[sym]
        assert set(d) >= {"fm", "soft", "nominal"}
        assert set(d["soft"]) >= {"cleaned", "direct"}
        assert set(d["nominal"]) >= {"cleaned", "direct", "without_fm"}
        for series in (d["fm"], d["soft"]["cleaned"], d["nominal"]["direct"],
                       d["nominal"]["without_fm"]):
            assert len(series) == 17
            assert series == sorted(series)
        assert d["summary"]["max_error_below_40hz"] < 0.002
    mp = data["mass_properties"]
    assert 40 <= mp["mass"] <= 80 and len(mp["cg"]) == 3 and len(mp["inertia"]) == 3


def test_modes_table_output():
    proc = _run("modes", "uav")
    assert proc.returncode == 0, proc.stderr
    assert "symmetric half model" in proc.stdout
    assert "antisymmetric half model" in proc.stdout
    assert "full aircraft: mass" in proc.stdout
    assert "aileron mode (soft)" in proc.stdout


def test_modes_of_a_model_file_match_the_builtin(tmp_path_factory, capsys):
    """The UAV written to a model file and read back has bit-identical modes."""
    files = model_files(tmp_path_factory)
    assert main(["modes", "uav", "--json"]) == 0
    builtin = json.loads(capsys.readouterr().out)
    assert main(["modes", str(files["uav"]), "--json"]) == 0
    from_file = json.loads(capsys.readouterr().out)
    assert from_file.pop("model") == str(files["uav"])
    builtin.pop("model")
    assert from_file == builtin
    assert "actuators" not in from_file  # one actuator: the UAV's layout


def test_modes_per_actuator(tmp_path_factory, capsys):
    """Two actuators (aileron, rudder in the plane): one comparison per actuator and half
    model it moves in (its nominal stiffness, the other free), and one with all nominal."""
    files = model_files(tmp_path_factory)
    path = str(files["rudder"])
    assert main(["modes", path, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    acts = {a["name"]: a for a in doc["actuators"]}
    assert list(acts) == ["aileron", "rudder"]
    assert {"symmetric", "antisymmetric"} <= set(acts["aileron"])
    assert "antisymmetric" in acts["rudder"] and "symmetric" not in acts["rudder"]
    assert acts["rudder"]["mirrored"] is False and acts["rudder"]["k_nominal"] == 30.0
    anti = [doc["antisymmetric"], acts["aileron"]["antisymmetric"],
            acts["rudder"]["antisymmetric"]]
    for cmp in anti:
        assert len(cmp["fm"]) == 17
        assert cmp["summary"]["max_error_below_40hz"] < 0.005
        # the same soft structure (both actuators free) in every comparison
        assert cmp["soft"]["direct"] == anti[0]["soft"]["direct"]
    nominal = [tuple(c["nominal"]["direct"]) for c in anti]
    assert len(set(nominal)) == 3  # all nominal, aileron nominal, rudder nominal differ
    # the symmetric half has the aileron only: all nominal is the aileron's comparison
    sym = doc["symmetric"]["nominal"]["direct"]
    assert sym == pytest.approx(acts["aileron"]["symmetric"]["nominal"]["direct"], rel=1e-12)
    assert main(["modes", path]) == 0
    text = capsys.readouterr().out
    assert "antisymmetric half model, actuator rudder nominal (others free)" in text
    assert "antisymmetric half model, all actuators nominal" in text
    assert not re.search(r"(?<!anti)symmetric half model, actuator rudder", text)


def test_models_listing(capsys):
    assert main(["models"]) == 0
    text = capsys.readouterr().out
    for name in ("uav", "goland", "conner1997", "typical_section"):
        assert name in text
    assert main(["model", "list", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["models"]}
    assert {"uav", "goland", "conner1997", "typical_section"} <= set(rows)
    assert rows["uav"]["kind"] == "aircraft" and all(r["description"] for r in rows.values())


@pytest.mark.parametrize(("args", "model"), [
    (["modes", "conner1997"], "conner1997"),
    (["gaf", "typical_section"], "typical_section"),
    (["rfa", "goland"], "goland"),
    (["flutter", "conner1997"], "conner1997"),
    (["trim", "typical_section"], "typical_section"),
    (["simulate", "goland", "--speed", "10"], "goland"),
    (["simulate", "typical_section", "--speed", "10", "--scenario", "roll-maneuver"],
     "typical_section"),
    (["model", "write", "conner1997", "x.toml"], "conner1997"),
])
def test_non_aircraft_model_one_line_exit_2(args, model, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: model {model!r} is a ") and err.count("\n") == 1
    assert "needs" in err and "aircraft" in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # nothing written


def test_demo_of_a_non_aircraft_writes_nothing(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--model", "conner1997", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "model 'conner1997' is a typical section" in err and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.parametrize(
    "args,message",
    [
        (["modes", "nosuchmodel"], "unknown model 'nosuchmodel'"),
        (["modes", "no/such/file.toml"], "not found"),
        (["modes", "uav", "--n-modes", "0"], "number of modes must be a positive integer"),
        (["modes", "uav", "--n-modes", "100000"], "100000 modes requested but the model has"),
    ],
)
def test_bad_input_gives_one_line_error_without_traceback(args, message, capsys):
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert "Traceback" not in err


def test_usage_error_exit_code(capsys):
    assert main(["nosuchcommand"]) == 2
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("modes", "gaf", "rfa", "flutter", "trim", "simulate", "run", "demo",
                    "validate", "models", "model"):
        assert f" {command} " in out, command


def test_ctrl_c_inside_a_callback_is_passed_on_not_printed(monkeypatch):
    """A KeyboardInterrupt raised where Python cannot propagate it (a weakref callback) is
    delivered to the main thread again instead of printing a traceback; other unraisable
    exceptions still reach the previous hook."""
    import _thread
    import types

    from aeroservo.cli import _interrupt_hook

    calls = []
    monkeypatch.setattr(_thread, "interrupt_main", lambda *a: calls.append("interrupt"))
    hook = _interrupt_hook(lambda args: calls.append(type(args.exc_value).__name__))
    hook(types.SimpleNamespace(exc_value=KeyboardInterrupt()))
    hook(types.SimpleNamespace(exc_value=ValueError("x")))
    assert calls == ["interrupt", "ValueError"]
