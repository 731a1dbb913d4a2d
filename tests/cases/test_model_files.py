"""Model files (format version 2): :func:`dumps_model` / :func:`read_model_file` round trip
an :class:`Aircraft` exactly (structure, bit-identical frequencies, aerodynamic geometry and
GAF inputs, actuators, sensors, settings); malformed files and old (version-1) files give
one-line errors naming the key and its line; the model registry resolves built-in names and
model-file paths."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from aeroservo.ase.aircraft import SYMMETRIES, Aircraft
from aeroservo.errors import ModelError
from aeroservo.io.model_file import dumps_model, read_model_file, write_model_file
from aeroservo.io.toml import TomlSource, key_lines
from aeroservo.models import build_uav
from aeroservo.models.registry import MODELS, get_model, resolve_model

FIELDS = ("structure", "aero", "splines", "actuators", "sensors", "trim_controls", "gaf",
          "rfa", "description", "name")


@pytest.fixture(scope="module")
def uav() -> Aircraft:
    return build_uav()


@pytest.fixture(scope="module")
def model_path(tmp_path_factory, uav) -> Path:
    path = tmp_path_factory.mktemp("model") / "uav.toml"
    assert write_model_file(uav, path) == path
    return path


def test_written_file_is_documented_toml(model_path, uav):
    text = model_path.read_text()
    data = tomllib.loads(text)
    assert data["format"] == "aeroservo-model" and data["version"] == 2
    assert data["name"] == "uav"
    assert len(data["node"]) == len(uav.structure.nodes)
    assert len(data["beam"]) == len(uav.structure.beams)
    assert {s["name"] for s in data["section"]} == {"fuselage", "wing", "aileron", "fin",
                                                     "stabilizer"}
    assert data["actuator"] == [{"name": "aileron", "spring": "aileron_actuator",
                                 "surface": "aileron", "k_nominal": 30.0,
                                 "k_free_play": 0.001, "fictitious_inertia": 100.0,
                                 "mirrored": True}]
    assert data["sensor"] == [{"name": "roll_rate", "node": 104, "component": 4,
                               "kind": "velocity"}]
    assert data["trim_control"] == [{"surface": "stabilizer", "symmetry": "symmetric"}]
    assert data["gaf"]["n_modes"] == 17 and data["gaf"]["reduced_frequencies"][-1] == 3.0
    assert [c["name"] for c in data["control"]] == ["aileron", "stabilizer"]
    assert text.count("#") > 30  # commented
    assert "nodes_of" not in data


def test_round_trip_identical_aircraft(model_path, uav):
    v = read_model_file(model_path)
    assert isinstance(v, Aircraft)
    for f in FIELDS:
        assert getattr(v, f) == getattr(uav, f), f
    assert v.actuators[0].k_free_play == 0.001 and v.sensors[0].node == 104
    # writing the read aircraft gives the same text
    assert dumps_model(v) == model_path.read_text()


@pytest.mark.parametrize("symmetry", SYMMETRIES)
def test_round_trip_frequencies_bit_identical(model_path, uav, symmetry):
    v = read_model_file(model_path)
    assert np.array_equal(v.plant_basis(symmetry).frequencies,
                          uav.plant_basis(symmetry).frequencies)
    for stiffness in ("free_play", "nominal"):
        assert np.array_equal(v.direct_modes(symmetry, stiffness).frequencies,
                              uav.direct_modes(symmetry, stiffness).frequencies)


def test_round_trip_gaf_inputs(model_path, uav):
    """The GAF inputs (panels, boxes, splines onto the plant basis) are identical: so are the
    GAFs, checked at two reduced frequencies of the antisymmetric half."""
    from aeroservo.aero.spline import spline_matrices
    from aeroservo.ase.plants import aircraft_gafs

    v = read_model_file(model_path)
    ma = uav.half("antisymmetric", "free_play")
    mb = v.half("antisymmetric", "free_play")
    sa = spline_matrices(uav.aero, uav.splines, ma)
    sb = spline_matrices(v.aero, v.splines, mb)
    for f in dataclasses.fields(sa):
        x, y = getattr(sa, f.name), getattr(sb, f.name)
        x = x.toarray() if hasattr(x, "toarray") else np.asarray(x)
        y = y.toarray() if hasattr(y, "toarray") else np.asarray(y)
        assert np.array_equal(x, y), f.name
    k = (0.0, 0.5)
    qa = aircraft_gafs(uav, k=k, symmetries=("antisymmetric",))["antisymmetric"]
    qb = aircraft_gafs(v, k=k, symmetries=("antisymmetric",))["antisymmetric"]
    assert np.array_equal(qa.Q, qb.Q) and qa.rows == qb.rows and qa.cols == qb.cols


def test_edited_model_file_changes_the_model(model_path, tmp_path, uav):
    text = model_path.read_text()
    old = 'name = "wing"\nEA = 10000000.0\nEI1 = 60000.0\nEI2 = 8800.0'
    assert old in text
    edited = tmp_path / "stiff.toml"
    edited.write_text(text.replace(old, old.replace("EI2 = 8800.0", "EI2 = 17600.0"))
                      .replace("k_nominal = 30.0", "k_nominal = 60.0"))
    v = read_model_file(edited)
    assert v.actuator("aileron").k_nominal == 60.0
    f0 = uav.direct_modes("symmetric", "nominal").frequencies
    f1 = v.direct_modes("symmetric", "nominal").frequencies
    # first wing bending (3.76 Hz) stiffer by about sqrt(2)
    i = int(np.argmin(np.abs(f0 - 3.76)))
    assert 1.25 < f1[i] / f0[i] < 1.45


def test_tables_as_arrays_of_tables_or_inline_and_sensors_table(model_path, tmp_path, uav):
    """The same aircraft from ``[[node]]`` tables instead of the inline array, and from a
    ``[sensors]`` table instead of ``[[sensor]]``; optional keys take their defaults."""
    text = model_path.read_text()
    data = tomllib.loads(text)
    head, rest = text.split("node = [\n", 1)
    _, rest = rest.split("\n]\n", 1)
    nodes = "".join(f"[[node]]\nid = {n['id']}\nxyz = {n['xyz']!r}\n" for n in data["node"])
    sensor = ('[[sensor]]\nname = "roll_rate"\nnode = 104\ncomponent = 4\n'
              'kind = "velocity"\n')
    assert sensor in rest
    rest = rest.replace(sensor, "").replace("mirrored = true\n", "")
    rest = rest.replace("[rfa]\nflutter_lags = 6\nroger_lags = 4\nminimum_state_lags = 8\n"
                        "weight_floor = 0.2\n", "")
    path = tmp_path / "tables.toml"
    path.write_text(head + rest + nodes
                    + '[sensors]\nroll_rate = {node = 104, component = 4, kind = "velocity"}\n')
    v = read_model_file(path)
    for f in FIELDS:
        assert getattr(v, f) == getattr(uav, f), f


def test_sailplane_example_round_trip(tmp_path):
    """The example aircraft written only as a model file reads, writes and reads back to the
    same aircraft (the written file loses the comments, nothing else)."""
    example = Path(__file__).resolve().parents[2] / "examples" / "sailplane.toml"
    a = read_model_file(example)
    path = write_model_file(a, tmp_path / "sailplane.toml")
    b = read_model_file(path)
    for f in FIELDS:
        assert getattr(b, f) == getattr(a, f), f
    assert dumps_model(b) == path.read_text()


def test_write_is_atomic_and_replaces(tmp_path, uav):
    path = tmp_path / "sub" / "m.toml"
    write_model_file(uav, path)
    first = path.read_text()
    write_model_file(uav.replace(description="changed"), path)
    assert path.read_text() != first and 'description = "changed"' in path.read_text()
    assert sorted(p.name for p in path.parent.iterdir()) == ["m.toml"]  # no temporary left
    with pytest.raises(ModelError, match="expected an Aircraft"):
        dumps_model(object())


# ------------------------------------------------------------------------- old format
V1 = """format = "aeroservo-model"
version = 1
name = "uav"

[actuator]
spring = "aileron_actuator"
k_nominal = 30.0
k_soft = 0.001
fictitious_inertia = 100.0

[nodes_of]
sensor = 104
"""


@pytest.mark.parametrize(("text", "line"), [
    (V1, 2),                                                          # version = 1
    (V1.replace("version = 1\n", "").split("[nodes_of]")[0], 4),      # a single [actuator]
    (V1.replace("version = 1\n", "").replace("[actuator]", "[x]"), 10),  # [nodes_of]
], ids=["version", "actuator", "nodes_of"])
def test_old_format_one_line_with_conversion(tmp_path, text, line):
    path = tmp_path / "old.toml"
    path.write_text(text)
    with pytest.raises(ModelError) as exc:
        read_model_file(path)
    msg = str(exc.value)
    assert "\n" not in msg and f"line {line}:" in msg, msg
    assert "version-1 model file" in msg and "aeroservo model write uav FILE" in msg
    for table in ("[[actuator]]", "[[sensor]]", "[gaf]"):
        assert table in msg


# ----------------------------------------------------------------- malformed files
def _line_of(text: str, fragment: str, occurrence: int = 1) -> int:
    seen = 0
    for i, line in enumerate(text.splitlines(), start=1):
        if fragment in line:
            seen += 1
            if seen == occurrence:
                return i
    raise AssertionError(fragment)


SECOND_ACTUATOR = ('\n[[actuator]]\nname = "aileron"\nspring = "aileron_actuator"\n'
                   'surface = "aileron"\nk_nominal = 1.0\nk_free_play = 0.1\n'
                   'fictitious_inertia = 1.0\n')

MALFORMED = [
    # old, new, key named, fragment of the offending line in the edited file (occurrence)
    ('section = "wing", orientation', 'sektion = "wing", orientation', "[[beam]] #9 sektion",
     "sektion", 1),
    ("xyz = [0.21, 0.0, 0.0]", 'xyz = [0.21, "a", 0.0]', "[[node]] #4 xyz", '"a"', 1),
    ('section = "wing", orientation', 'section = "wong", orientation',
     "[[beam]] #9 section", '"wong"', 1),
    ("nodes = [201, 202]", "nodes = [201, 9999]", "[[beam]] #10 nodes", "[201, 9999]", 1),
    ("EA = 10000000.0", "EA = -1.0", "[[section]] #2 EA", "EA = -1.0", 1),
    ('format = "aeroservo-model"', 'format = "x"', "format", 'format = "x"', 1),
    ("{id = 202,", "{id = 201,", "[[node]] #11 id", "id = 201", 2),  # a duplicate id
    ("eid = 1102,", "eid = 1101,", "[[beam]] #10 eid", "eid = 1101", 2),  # duplicate eid
    ("k_free_play = 0.001", "k_free_play = 0", "[[actuator]] #1 k_free_play",
     "k_free_play = 0", 1),
    ("chord_start = 0.75", "chord_start = 1.5", "[[control]] #1 chord_start",
     "chord_start = 1.5", 1),
    ('spring = "aileron_actuator"', 'spring = "aileron"', "[[actuator]] #1 spring",
     'spring = "aileron"', 1),
    ('surface = "aileron"', 'surface = "flap"', "[[actuator]] #1 surface",
     'surface = "flap"', 1),
    ("mirrored = true", "mirrored = false", "[[actuator]] #1 mirrored", "mirrored = false",
     1),
    ("k_free_play = 0.001", "k_soft = 0.001", "[[actuator]] #1 k_soft", "k_soft", 1),
    ("dof1 = [303, 5]", "dof1 = [9999, 5]", "[[spring]] #1 dof1", "[9999, 5]", 1),
    ("node = 104\n", "node = 9999\n", "[[sensor]] #1 node", "node = 9999", 1),
    ("component = 4", "component = 7", "[[sensor]] #1 component", "component = 7", 1),
    ('kind = "velocity"', 'kind = "speed"', "[[sensor]] #1 kind", '"speed"', 1),
    ('surface = "stabilizer"', 'surface = "stab"', "[[trim_control]] #1 surface",
     '"stab"', 1),
    ('symmetry = "symmetric"', 'symmetry = "both"', "[[trim_control]] #1 symmetry",
     '"both"', 1),
    ("reduced_frequencies = [0.0, 0.02,", "reduced_frequencies = [0.5, 0.02,",
     "[gaf] reduced_frequencies", "[0.5, 0.02,", 1),
    ("mach = 0.0", "mach = 1.2", "[gaf] mach", "mach = 1.2", 1),
    ("n_modes = 17", "n_modes = 0", "[gaf] n_modes", "n_modes = 0", 1),
    ("minimum_state_lags = 8", "minimum_state_lags = 99", "[rfa] minimum_state_lags",
     "= 99", 1),
    ('components = "12346"', 'components = "12347"', "[[rigid_link]] #1 components",
     "12347", 1),
    ("root_chord = 0.6", "root_chord = -0.6", "[[panel]] #1 root_chord", "-0.6", 1),
    ('kind = "beam"', 'kind = "plate"', "[[spline]] #1 kind", '"plate"', 1),
    ("mass = 9.0", "mass = true", "[[mass]] #1 mass", "mass = true", 1),
    ("eid = 2001", "eid = 5001", "[[mass]] #1 eid", "eid = 5001", 1),  # the FM's id
    ("half = true", "half = 1", "[aero] half", "half = 1", 1),
    ('name = "uav"\n', 'name = "uav"\nnodes_off = 1\n', "nodes_off", "nodes_off", 1),
    ("weight_floor = 0.2\n", "weight_floor = 0.2\n" + SECOND_ACTUATOR,
     "[[actuator]] #2 name", 'name = "aileron"', 3),  # duplicate actuator name
]


@pytest.mark.parametrize(("old", "new", "key", "fragment", "occurrence"), MALFORMED,
                         ids=[f"{i}-{m[2]}" for i, m in enumerate(MALFORMED)])
def test_malformed_model_file(model_path, tmp_path, old, new, key, fragment, occurrence):
    text = model_path.read_text()
    assert old in text, old
    bad_text = text.replace(old, new, 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(bad_text)
    line = _line_of(bad_text, fragment, occurrence)
    with pytest.raises(ModelError) as exc:
        read_model_file(bad)
    msg = str(exc.value)
    assert "\n" not in msg and str(bad) in msg
    assert f": {key}:" in msg and f"line {line}:" in msg, msg


def test_array_after_a_table_header_is_explained(model_path, tmp_path):
    """``node = [...]`` written after a [table] header lands in that table (TOML): say so."""
    text = model_path.read_text() + '\nnode = [{id = 999, xyz = [0.0, 0.0, 0.0]}]\n'
    bad = tmp_path / "late.toml"
    bad.write_text(text)
    with pytest.raises(ModelError) as exc:
        read_model_file(bad)
    msg = str(exc.value)
    line = len(text.splitlines())
    assert f"line {line}: [[spline]] #4 node:" in msg and "above the first [table]" in msg


def test_missing_file_and_invalid_toml(tmp_path):
    with pytest.raises(ModelError, match="cannot read"):
        read_model_file(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "aeroservo-model"\nversion = \n')
    with pytest.raises(ModelError, match="invalid TOML"):
        read_model_file(bad)


def test_key_lines_of_arrays_of_inline_tables():
    text = "\n".join([
        "node = [",                                            # 1
        "  {id = 1, xyz = [0.0, 0.0, 0.0]},  # c = {x}",       # 2
        "  # {id = 9}",                                        # 3
        '  {id = 2, name = "a, {b}", xyz = [1.0, 0.0, 0.0]},',  # 4
        "]",                                                   # 5
        "[sensors]",                                           # 6
        'p = {node = 1, component = 4, kind = "velocity"}',    # 7
        "[[spline]]",                                          # 8
        "nodes = [1,",                                         # 9
        "  2]",                                                # 10
        "t = {a = {b = [{c = 1}]}}",                           # 11
    ])
    lines = key_lines(text)
    assert lines[("node",)] == 1 and lines[("node", 0)] == 2 and lines[("node", 0, "xyz")] == 2
    assert lines[("node", 1)] == 4 and lines[("node", 1, "name")] == 4
    assert lines[("node", 1, "xyz")] == 4 and ("node", 2) not in lines
    assert lines[("sensors", "p", "kind")] == 7
    assert lines[("spline", 0, "nodes")] == 9
    assert lines[("spline", 0, "t", "a", "b", 0, "c")] == 11
    src = TomlSource.parse(text, "m.toml", "model file")
    assert src.name(("node", 1, "xyz")) == "[[node]] #2 xyz"
    assert src.error(("node", 1, "id"), "bad").args[0] == "m.toml: line 4: [[node]] #2 id: bad"


# ----------------------------------------------------------------------- the registry
def test_registry_lists_every_built_in_model():
    assert set(MODELS) == {"uav", "goland", "conner1997", "typical_section"}
    kinds = {n: e.kind for n, e in MODELS.items()}
    assert kinds == {"uav": "aircraft", "goland": "clamped wing",
                     "conner1997": "typical section", "typical_section": "typical section"}
    for e in MODELS.values():
        assert e.description and "\n" not in e.description and callable(e.builder)
    assert type(get_model("goland")).__name__ == MODELS["goland"].type_name
    assert type(get_model("typical_section")).__name__ == MODELS["typical_section"].type_name


def test_resolve_model(model_path, tmp_path):
    assert isinstance(resolve_model("uav"), Aircraft)
    v = resolve_model(str(model_path))
    assert isinstance(v, Aircraft) and v.name == "uav"
    assert isinstance(resolve_model(model_path), Aircraft)
    with pytest.raises(ModelError) as exc:
        resolve_model("cessna")
    assert str(exc.value) == ("unknown model 'cessna' (built-in: conner1997, goland, "
                              "typical_section, uav; or a model-file path)")
    with pytest.raises(ModelError) as exc:
        get_model("cessna")
    assert "unknown model 'cessna'" in str(exc.value)
    with pytest.raises(ModelError) as exc:
        resolve_model("conner1997", "gaf")
    assert str(exc.value) == ("model 'conner1997' is a typical section; `aeroservo gaf` needs "
                              "an aircraft (uav or a model file)")
    with pytest.raises(ModelError, match="'goland' is a clamped wing; this command needs"):
        resolve_model("goland")
    with pytest.raises(ModelError, match="not found"):
        resolve_model(str(tmp_path / "missing.toml"))
