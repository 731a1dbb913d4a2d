"""Model files: ``aeroservo model write uav FILE`` and :func:`read_model_file` round trip
(identical structure, frequencies, aerodynamic geometry and GAFs), the file drives the
model, and malformed files give errors naming the key and its line."""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from aeroservo.cli import main
from aeroservo.errors import ModelError
from aeroservo.models import build_uav
from aeroservo.io.model_file import dumps_model, read_model_file

UAV_FIELDS = ("actuator", "sensor_node", "wing_hinge_node", "aileron_hinge_node",
              "stabilizer_root_node", "wing_nodes", "aileron_nodes", "stabilizer_nodes",
              "fuselage_nodes", "fin_nodes")


@pytest.fixture(scope="module")
def uav():
    return build_uav()


@pytest.fixture(scope="module")
def model_path(tmp_path_factory, uav):
    path = tmp_path_factory.mktemp("model") / "uav.toml"
    assert main(["model", "write", "uav", str(path)]) == 0
    return path


def test_written_file_is_documented_toml(model_path, uav):
    text = model_path.read_text()
    data = tomllib.loads(text)
    assert data["format"] == "aeroservo-model" and data["version"] == 1
    assert len(data["node"]) == len(uav.definition.nodes)
    assert len(data["beam"]) == len(uav.definition.beams)
    assert {s["name"] for s in data["section"]} == {"fuselage", "wing", "aileron", "fin",
                                                     "stabilizer"}
    assert data["actuator"] == {"spring": "aileron_actuator", "k_nominal": 30.0,
                                "k_soft": 0.001, "fictitious_inertia": 100.0}
    assert [c["name"] for c in data["control"]] == ["aileron", "stabilizer"]
    assert text.count("#") > 30  # commented


def test_round_trip_identical_model(model_path, uav):
    v = read_model_file(model_path)
    assert v.definition == uav.definition
    assert v.aero == uav.aero and v.splines == uav.splines
    for f in UAV_FIELDS:
        assert getattr(v, f) == getattr(uav, f), f
    p, q = v.params, uav.params
    assert (p.k_nominal, p.k_soft, p.fictitious_inertia) == (q.k_nominal, q.k_soft,
                                                             q.fictitious_inertia)
    # writing the read model gives the same text
    assert dumps_model(v) == model_path.read_text()


@pytest.mark.parametrize("symmetry", ["symmetric", "antisymmetric"])
def test_round_trip_frequencies(model_path, uav, symmetry):
    v = read_model_file(model_path)
    a = uav.fm_basis(symmetry).modal_model().frequencies
    b = v.fm_basis(symmetry).modal_model().frequencies
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))
    for stiffness in ("soft", "nominal"):
        fa = uav.direct_modes(symmetry, stiffness).frequencies
        fb = v.direct_modes(symmetry, stiffness).frequencies
        assert np.max(np.abs(fa - fb)) <= 1e-12 * np.max(np.abs(fa))


def test_round_trip_gaf_inputs(model_path, uav):
    """The GAF inputs (panels, boxes, splines onto the FM basis) are identical: so are the
    GAFs, checked here at two reduced frequencies of the antisymmetric half."""
    from aeroservo.aero.spline import spline_matrices
    from aeroservo.models.uav_aero import uav_gafs

    v = read_model_file(model_path)
    ma = uav.half("antisymmetric", "soft")
    mb = v.half("antisymmetric", "soft")
    sa = spline_matrices(uav.aero, uav.splines, ma)
    sb = spline_matrices(v.aero, v.splines, mb)
    for f in dataclasses.fields(sa):
        x, y = getattr(sa, f.name), getattr(sb, f.name)
        x = x.toarray() if hasattr(x, "toarray") else np.asarray(x)
        y = y.toarray() if hasattr(y, "toarray") else np.asarray(y)
        assert np.array_equal(x, y), f.name
    k = (0.0, 0.5)
    qa = uav_gafs(uav, k=k, symmetries=("antisymmetric",))["antisymmetric"]
    qb = uav_gafs(v, k=k, symmetries=("antisymmetric",))["antisymmetric"]
    assert np.array_equal(qa.Q, qb.Q) and qa.rows == qb.rows and qa.cols == qb.cols


def test_edited_model_file_changes_the_model(model_path, tmp_path, uav):
    text = model_path.read_text()
    old = 'name = "wing"\nEA = 10000000.0\nEI1 = 60000.0\nEI2 = 8800.0'
    assert old in text
    edited = tmp_path / "stiff.toml"
    edited.write_text(text.replace(old, old.replace("EI2 = 8800.0", "EI2 = 17600.0"))
                      .replace("k_nominal = 30.0", "k_nominal = 60.0"))
    v = read_model_file(edited)
    assert v.params.k_nominal == 60.0
    f0 = uav.direct_modes("symmetric", "nominal").frequencies
    f1 = v.direct_modes("symmetric", "nominal").frequencies
    # first wing bending (3.76 Hz) stiffer by about sqrt(2)
    i = int(np.argmin(np.abs(f0 - 3.76)))
    assert 1.25 < f1[i] / f0[i] < 1.45


def test_case_file_with_a_model_file(model_path, tmp_path, capsys):
    """A case can name a model file; the written UAV gives the built-in UAV's results."""
    case = tmp_path / "case.toml"
    body = ('[flight]\nspeed = 25.0\n[controller]\nkp = 0.2\nki = 0.5\n[simulation]\n'
            'duration = 0.5\noutput_rate = 100.0\n[simulation.command]\nsignal = "p_cmd"\n'
            'times = [0.0, 0.1]\nvalues = [0.0, 0.1]\n')
    case.write_text(f'[model]\nfile = "{model_path}"\n' + body)
    assert main(["run", str(case), "--out", str(tmp_path / "a"), "--json"]) == 0
    a = json.loads(capsys.readouterr().out)["runs"][0]
    case.write_text('[model]\nname = "uav"\n' + body)
    assert main(["run", str(case), "--out", str(tmp_path / "b"), "--json"]) == 0
    b = json.loads(capsys.readouterr().out)["runs"][0]
    assert a["trim"] == b["trim"] and a["peaks"] == b["peaks"]


def test_model_write_refuses_to_overwrite(model_path, capsys):
    before = model_path.read_text()
    assert main(["model", "write", "uav", str(model_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "exists" in err and "--force" in err and "\n" not in err
    assert model_path.read_text() == before
    assert main(["model", "write", "cessna", str(model_path) + ".x"]) == 2
    assert "unknown model 'cessna'" in capsys.readouterr().err
    assert not Path(str(model_path) + ".x").exists()


def test_model_check(model_path, capsys):
    assert main(["model", "check", str(model_path)]) == 0
    out = capsys.readouterr().out
    assert "33 nodes" in out and "symmetric (Hz)" in out and "3.759" in out


def _line_of(text: str, fragment: str, occurrence: int = 1) -> int:
    seen = 0
    for i, line in enumerate(text.splitlines(), start=1):
        if fragment in line:
            seen += 1
            if seen == occurrence:
                return i
    raise AssertionError(fragment)


MALFORMED = [
    # old, new, key named, fragment of the offending line in the edited file
    ('section = "wing"', 'sektion = "wing"', "[[beam]] #9 sektion", "sektion"),
    ("xyz = [0.21, 0.0, 0.0]", 'xyz = [0.21, "a", 0.0]', "[[node]] #4 xyz", '"a"'),
    ('section = "wing"', 'section = "wong"', "[[beam]] #9 section", '"wong"'),
    ("nodes = [201, 202]", "nodes = [201, 9999]", "[[beam]] #10 nodes", "[201, 9999]"),
    ("EA = 10000000.0", "EA = -1.0", "[[section]] #2 EA", "EA = -1.0"),
    ('format = "aeroservo-model"', 'format = "x"', "format", 'format = "x"'),
    ("id = 202", "id = 201", "[[node]] #11 id", "id = 201"),  # second 201: duplicate
    ("k_soft = 0.001", "k_soft = 0", "[actuator] k_soft", "k_soft = 0"),
    ("chord_start = 0.75", "chord_start = 1.5", "[[control]] #1 chord_start",
     "chord_start = 1.5"),
    ('spring = "aileron_actuator"', 'spring = "aileron"', "[actuator] spring",
     'spring = "aileron"'),
    ('components = "12346"', 'components = "12347"', "[[rigid_link]] #1 components",
     "12347"),
    ("root_chord = 0.6", "root_chord = -0.6", "[[panel]] #1 root_chord", "-0.6"),
    ("sensor = ", "sensr = ", "[nodes_of] sensr", "sensr"),
    ('kind = "beam"', 'kind = "plate"', "[[spline]] #1 kind", '"plate"'),
    ("mass = 9.0", "mass = true", "[[mass]] #1 mass", "mass = true"),
    ("eid = 2001", "eid = 5001", "[[mass]] #1 eid", "eid = 5001"),
    ("half = true", "half = 1", "[aero] half", "half = 1"),
]


@pytest.mark.parametrize(("old", "new", "key", "fragment"), MALFORMED,
                         ids=[m[2] for m in MALFORMED])
def test_malformed_model_file(model_path, tmp_path, capsys, old, new, key, fragment):
    text = model_path.read_text()
    assert old in text, old
    bad_text = text.replace(old, new, 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(bad_text)
    occurrence = 2 if fragment == "id = 201" else 1
    line = _line_of(bad_text, fragment, occurrence)
    with pytest.raises(ModelError) as exc:
        read_model_file(bad)
    msg = str(exc.value)
    assert key in msg and f"line {line}:" in msg, msg
    assert main(["model", "check", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and key in err and f"line {line}:" in err
