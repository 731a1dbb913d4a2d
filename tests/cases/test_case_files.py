"""``aeroservo run CASE.toml``: every example runs; malformed cases give one line naming the
key and its line, exit 2, and write nothing; the TOML key-line scanner."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from aeroservo.cli import main
from aeroservo.errors import ModelError
from aeroservo.io.model_file import TomlSource, key_lines
from aeroservo.studies.cases import read_case

ROOT = Path(__file__).resolve().parents[2]
#: the UAV's free-play (roll) actuator: signal keys aileron_right, aileron_left
ACT = "aileron"


def _is_case(path: Path) -> bool:
    """Case files among the examples (model files carry format = "aeroservo-model")."""
    import tomllib

    doc = tomllib.loads(path.read_text())
    # model files, and map files (a [map] table: aeroservo lco map, tests/studies/test_lco_map)
    return doc.get("format") != "aeroservo-model" and "map" not in doc


EXAMPLES = sorted(p for p in (ROOT / "examples").glob("*.toml") if _is_case(p))
CUSTOM = ROOT / "examples" / "uav_custom_command.toml"


def test_examples_exist():
    names = {p.name for p in EXAMPLES}
    assert {"uav_roll_maneuver.toml", "uav_open_loop_step.toml",
            "uav_custom_command.toml"} <= names


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(example, tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["run", str(example), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    spec = read_case(example)
    assert json.loads((out / "summary.json").read_text())["runs"] == doc["runs"]
    assert len(doc["runs"]) == len(spec.speeds)
    for run, speed in zip(doc["runs"], spec.speeds, strict=True):
        assert run["speed"] == speed and run["status"] == "ok"
        with (out / run["csv"]).open() as fh:
            rows = list(csv.reader(fh))
        cols = [h.rsplit("_", 1)[0] for h in rows[0][1:]]
        assert rows[0][0] == "t_s" and cols == list(spec.signals)
        n = round((spec.duration or 0) * spec.output_rate) + 1
        assert len(rows) - 1 == n
        assert float(rows[-1][0]) == pytest.approx(spec.duration)
        if spec.model_name == "uav":
            assert spec.actuator == ACT and spec.sensor == "roll_rate"
        for side in ("right", "left"):
            lco = run["lco"][f"delta_s_{spec.actuator}_{side}"]
            assert lco["status"] and math.isfinite(lco["amplitude_deg"])
        if spec.closed_loop:
            c = run["controller"]
            assert c["kp"] > 0 and c["margins"] is not None
        else:
            assert run["controller"] is None
    # nothing but the results in the directory (no temporary files left)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["summary.json"] + [r["csv"] for r in doc["runs"]])


def test_fixed_gains_and_command_reach_the_simulation(tmp_path, capsys):
    """The custom command: p_ref follows the command table through the reference model and
    the fixed gains are reported."""
    assert main(["run", str(CUSTOM), "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    run = doc["runs"][0]
    assert run["controller"]["kp"] == 0.2 and run["controller"]["ki"] == 0.5
    assert run["controller"]["design"] == "fixed"
    p = run["peaks"]["p_ref"]
    # step to 0.1, then to -0.05 rad/s through the reference model (zeta 0.7: 4.6 % overshoot)
    assert 0.1 < p["max"] < 0.1 * 1.05 and p["min"] < 0.0
    assert run["command"]["times_s"] == [0.0, 0.5, 0.5, 1.5, 2.0]


def _write_variant(tmp_path: Path, old: str, new: str, base: Path = CUSTOM) -> Path:
    text = base.read_text()
    assert old in text, old
    p = tmp_path / "case.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def _line_of(path: Path, fragment: str) -> int:
    for i, line in enumerate(path.read_text().splitlines(), start=1):
        if fragment in line:
            return i
    raise AssertionError(fragment)


MALFORMED = [
    # (old, new, key named in the message, fragment of the offending line)
    ("density = 1.225", "densty = 1.225", "[flight] densty", "densty"),
    ("right_deg = 0.25", 'right_deg = "0.25"', "[freeplay] right_deg", "right_deg"),
    ("left_deg = 0.25", "left_deg = -0.25", "[freeplay] left_deg", "left_deg"),
    ('name = "uav"', 'name = "cessna"', "[model] name", 'name = "cessna"'),
    ("times = [0.0, 0.5, 0.5, 1.5, 2.0]", "times = [0.0, 0.5, 0.4, 1.5, 2.0]",
     "[simulation.command] times", "times ="),
    ('signal = "p_cmd"', 'signal = "p_cmd"\nrate = 3', "[simulation.command] rate", "rate = 3"),
    ("[outputs]", "[output]", "[output]", "[output]"),
    ("kp = 0.2", "kp = true", "[controller] kp", "kp ="),
    ("speeds = [22.0, 25.0]", "speeds = [22.0, -25.0]", "[flight] speeds", "speeds ="),
    ('signal = "p_cmd"', 'signal = "p_command"', "[simulation.command] signal", "signal ="),
    ("values = [0.0, 0.0, 0.1, 0.1, -0.05]", "values = [0.0, 0.1]",
     "[simulation.command] values", "values ="),
    ('"HM_aileron_left"]', '"HM_aileron_lft"]', "[outputs] signals", "signals ="),
    ('"delta_s_aileron_left",', '"delta_s_left",', "[outputs] signals", "signals ="),
    ('actuator = "aileron"', 'actuator = "elevator"', "[freeplay] actuator", "actuator ="),
    ('actuator = "aileron"', "actuator = 3", "[freeplay] actuator", "actuator ="),
    ('sensor = "roll_rate"', 'sensor = "pitch_rate"', "[controller] sensor", "sensor ="),
    ("ki = 0.5", 'ki = 0.5\ndesign = "auto"', "[controller] design", "design ="),
    ("duration = 3.0", "duration = 0", "[simulation] duration", "duration ="),
]


@pytest.mark.parametrize(("old", "new", "key", "fragment"), MALFORMED,
                         ids=[m[2] + ":" + m[1][:14] for m in MALFORMED])
def test_malformed_case_exit_2_one_line_key_and_line_nothing_written(
        tmp_path, capsys, old, new, key, fragment):
    case = _write_variant(tmp_path, old, new)
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 2
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert "\n" not in err and cap.out == ""
    assert err.startswith("error: ")
    assert key in err, err
    assert f"line {_line_of(case, fragment)}:" in err, err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_invalid_toml_names_line(tmp_path, capsys):
    case = _write_variant(tmp_path, "density = 1.225", "density = = 1.225")
    assert main(["run", str(case), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "invalid TOML" in err and f"line {_line_of(case, 'density')}" in err
    assert not (tmp_path / "out").exists()


def test_missing_and_exclusive_tables(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\n')
    with pytest.raises(ModelError, match=r"missing required key 'simulation'"):
        read_case(case)
    case.write_text('[model]\nname = "uav"\nfile = "x.toml"\n[flight]\nspeed = 25.0\n'
                    '[simulation]\nscenario = "roll-maneuver"\n')
    with pytest.raises(ModelError, match=r"line 1: \[model\]: give exactly one"):
        read_case(case)
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\nspeeds = [1.0]\n'
                    '[simulation]\nscenario = "roll-maneuver"\n')
    with pytest.raises(ModelError, match=r"line 3: \[flight\]: give exactly one"):
        read_case(case)
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\n'
                    '[simulation]\nscenario = "open-loop-step"\n[outputs]\n'
                    'signals = ["p_ref"]\n')
    with pytest.raises(ModelError, match=r"line 8: \[outputs\] signals: unknown signal "
                       r"'p_ref' \(closed-loop runs only\)"):
        read_case(case)


def test_defaults(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25\n'
                    '[simulation]\nscenario = "roll-step-freeplay"\n')
    s = read_case(case)
    assert s.speeds == (25.0,) and s.density == 1.225
    assert s.actuator == ACT and s.sensor == "roll_rate"  # the first mirrored actuator
    assert s.gap_right_deg == s.gap_left_deg == 0.5 and s.aileron_command_deg == -0.5
    assert s.design == "auto" and s.gain_margin_db == 6.0 and s.phase_margin_deg == 45.0
    assert s.duration is None and s.output_rate == 500.0 and s.closed_loop and s.free_play


# --------------------------------------------------------------------- the line scanner
def test_key_lines_nested_tables_arrays_and_strings():
    text = "\n".join([
        "# comment = not a key",          # 1
        'title = "a = b # c"',            # 2
        "[flight]",                        # 3
        "speeds = [",                      # 4
        "  20.0, # x = 1",                 # 5
        "  25.0]",                         # 6
        "density = 1.2",                   # 7
        "[simulation.command]",            # 8
        'signal = "p_cmd"',                # 9
        "[[node]]",                        # 10
        "id = 1",                          # 11
        "[[node]]",                        # 12
        "id = 2",                          # 13
        "xyz = [0.0, 0.0, 0.0]",           # 14
        "[a]",                             # 15
        "b.c = 1",                         # 16
        '"quoted key" = 2',                # 17
        "t = {x = 1, y = {z = 2}}",        # 18
        "arr = [{u = 1}, {v = 2}]",        # 19
        'ml = """',                        # 20
        "z = 3",                           # 21
        '"""',                             # 22
        "after = 4",                       # 23
    ])
    lines = key_lines(text)
    assert lines[("title",)] == 2
    assert lines[("flight",)] == 3 and lines[("flight", "speeds")] == 4
    assert lines[("flight", "density")] == 7
    assert lines[("simulation", "command")] == 8
    assert lines[("simulation", "command", "signal")] == 9
    assert lines[("node", 0, "id")] == 11 and lines[("node", 1, "id")] == 13
    assert lines[("node", 1, "xyz")] == 14
    assert lines[("a", "b", "c")] == 16 and lines[("a", "quoted key")] == 17
    assert lines[("a", "t")] == 18 and lines[("a", "t", "x")] == 18
    assert lines[("a", "t", "y")] == 18 and lines[("a", "arr")] == 19
    assert ("a", "z") not in lines and lines[("a", "after")] == 23
    assert ("comment",) not in lines and ("x",) not in lines
    src = TomlSource.parse(text, "t.toml", "test")
    assert src.line(("node", 1, "unknown")) == 12  # falls back to the element's header
    assert src.name(("node", 1, "xyz")) == "[[node]] #2 xyz"
    assert src.name(("simulation", "command", "signal")) == "[simulation.command] signal"
    assert src.name(("a", "b", "c")) == "[a.b] c"  # a dotted key is a table


def test_open_loop_command_history_in_degrees(tmp_path, capsys):
    """delta_cmd_anti is given in deg and reaches the actuators in rad; open loop: no
    controller, no reference-model signals."""
    case = tmp_path / "c.toml"
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\n[freeplay]\n'
                    'right_deg = 0.0\nleft_deg = 0.0\n[simulation]\noutput_rate = 100.0\n'
                    '[simulation.command]\nsignal = "delta_cmd_anti"\n'
                    'times = [0.0, 0.2, 1.0]\nvalues = [0.0, 0.5, 0.5]\n'
                    '[outputs]\nsignals = ["delta_cmd", "delta_s_aileron_right"]\n'
                    'angles = "deg"\n')
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--json"]) == 0
    run = json.loads(capsys.readouterr().out)["runs"][0]
    assert run["controller"] is None and run["duration"] == 1.0
    assert run["peaks"]["delta_cmd"]["max"] == pytest.approx(math.radians(0.5), rel=1e-12)
    assert run["events"] == 0  # no free play
    with (tmp_path / "out" / run["csv"]).open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t_s", "delta_cmd_deg", "delta_s_aileron_right_deg"]
    assert float(rows[-1][1]) == pytest.approx(0.5, rel=1e-12)


@pytest.mark.parametrize("scenario", ["open-loop-step", "roll-step-freeplay"])
def test_unequal_right_and_left_gaps_run(tmp_path, capsys, scenario):
    """Different half-gaps per actuator: the asymmetric trim with its differential command,
    each aileron's free play about its own trimmed deformation, the run starts at rest."""
    case = tmp_path / "c.toml"
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\n[freeplay]\n'
                    'right_deg = 0.5\nleft_deg = 0.3\n[simulation]\n'
                    f'scenario = "{scenario}"\nduration = 0.5\noutput_rate = 100.0\n'
                    '[outputs]\nsignals = ["delta_s_aileron_right", "delta_s_aileron_left", '
                    '"roll_rate"]\n')
    spec = read_case(case)
    assert (spec.gap_right_deg, spec.gap_left_deg) == (0.5, 0.3) and spec.free_play
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--json"]) == 0
    run = json.loads(capsys.readouterr().out)["runs"][0]
    assert run["status"] == "ok"
    trim = run["trim"]
    acts = trim["actuators"]
    assert list(acts) == [f"{ACT}_right", f"{ACT}_left"]  # the asymmetric trim's sides
    right, left = acts[f"{ACT}_right"], acts[f"{ACT}_left"]
    assert right["gap_deg"] == pytest.approx(0.5)
    assert left["gap_deg"] == pytest.approx(0.3)
    assert trim["differential_command_deg"] == pytest.approx(-0.1, rel=1e-6)
    assert right["command_deg"] - left["command_deg"] == pytest.approx(-0.2)
    assert right["delta_t_deg"] == pytest.approx(left["delta_t_deg"])
    with (tmp_path / "out" / run["csv"]).open() as fh:
        rows = list(csv.reader(fh))
    assert [float(v) for v in rows[1][1:]] == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


def test_zero_gap_on_one_side_is_valid(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text('[model]\nname = "uav"\n[flight]\nspeed = 25.0\n[freeplay]\n'
                    'right_deg = 0.0\nleft_deg = 0.4\n[simulation]\n'
                    'scenario = "open-loop-step"\n')
    s = read_case(case)
    assert (s.gap_right_deg, s.gap_left_deg) == (0.0, 0.4) and s.free_play


def test_case_naming_a_malformed_model_file(tmp_path, capsys):
    model = tmp_path / "m.toml"
    assert main(["model", "write", "uav", str(model)]) == 0
    capsys.readouterr()
    model.write_text(model.read_text().replace("k_nominal = 30.0", "k_nominal = -30.0"))
    case = tmp_path / "c.toml"
    case.write_text('[model]\nfile = "m.toml"\n[flight]\nspeed = 25.0\n'
                    '[simulation]\nscenario = "roll-step-linear"\n')
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    line = next(i for i, s in enumerate(model.read_text().splitlines(), 1)
                if s.startswith("k_nominal"))
    # the model file's actuators are an array of tables: the first is [[actuator]] #1
    assert "m.toml" in err and f"line {line}: [[actuator]] #1 k_nominal" in err
    assert "\n" not in err and not out.exists()
