"""The command-line interface, run as a user runs it (a subprocess of the console script's
module) and in-process for speed."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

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


@pytest.mark.parametrize(
    "args,message",
    [
        (["modes", "nosuchmodel"], "unknown model 'nosuchmodel'"),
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
    assert "modes" in out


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
