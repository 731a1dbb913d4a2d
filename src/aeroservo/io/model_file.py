"""Model files: an :class:`~aeroservo.ase.aircraft.Aircraft` as a human-readable TOML file.

:func:`read_model_file` reads a file into an :class:`~aeroservo.ase.aircraft.Aircraft` (the
object every study works on), :func:`dumps_model` / :func:`write_model_file` write one
(``aeroservo model write uav FILE.toml`` writes the built-in UAV). Every number comes from
the file: writing an aircraft and reading it back gives the identical structure (hence
bit-identical natural frequencies), aerodynamic panels, control surfaces and splines (hence
identical GAF inputs), actuators, sensors, trim controls and GAF / RFA settings.

Format version 2 (any aircraft; ``examples/sailplane.toml`` is a commented example)
-----------------------------------------------------------------------------------
SI units (m, kg, s, N, rad); body axes x aft, y right, z up; DOF components 1-6 = tx ty tz
rx ry rz. The structure and the panels describe the *right half* of a symmetric aircraft
(y >= 0); items in the plane of symmetry y = 0 (fuselage, fin, rudder, their masses and
springs) carry full-aircraft properties and the half models halve them. Every ``[[table]]``
below may also be written as an array of inline tables, ``node = [{id = 1, xyz = [...]},
...]``, placed before the first ``[table]`` header (TOML puts a key written after a header
into that table; the writer puts the structure's arrays first). Unknown keys are errors.
Keys marked * are optional.

=====================  ==========================================================================
table                  keys
=====================  ==========================================================================
(top level)            ``format = "aeroservo-model"``, ``version = 2``, ``name``,
                       ``description`` *
``[[actuator]]``       ``name`` (letters, digits, ``_``: signals ``M_<name>``,
                       ``delta_a_<name>``), ``spring`` (a ``[[spring]]`` name: its relative
                       rotation is the actuator's), ``surface`` (a ``[[control]]`` name),
                       ``k_nominal``, ``k_free_play`` (N m/rad, full-aircraft values for a
                       spring in the plane), ``fictitious_inertia`` (kg m^2),
                       ``mirrored`` * (default true: a right/left pair; false: one surface
                       in the plane, e.g. a rudder), ``hinge_moment`` * (output name,
                       default the surface's)
``[[sensor]]``         ``name``, ``node``, ``component`` (1-6), ``kind`` * (``"displacement"``
                       (default), ``"velocity"``, ``"acceleration"``); or a table
                       ``[sensors]`` of ``name = {node, component, kind}``
``[[trim_control]]``   ``surface`` (a ``[[control]]`` driven kinematically, e.g. an
                       all-moving stabilizer), ``symmetry`` * (``"symmetric"`` (default) or
                       ``"antisymmetric"``)
``[[load_station]]`` * ``name`` (letters, digits, ``_``: outputs ``<name>_shear_md_right``
                       ...), ``node`` (the cut is just outboard of it), ``toward`` (its
                       neighbour on the cut-off side; the part beyond must lie at y > 0);
                       without any: one station at the root of every component attached to
                       the plane of symmetry (``aeroservo.ase.loads.default_load_stations``)
``[gaf]``              ``reduced_frequencies`` (k = omega L / V, >= 3, increasing, from 0),
                       ``mach`` * (0), ``reference_length`` * (m, default
                       ``[aero] reference_length``), ``density`` * (kg/m^3, 1.225),
                       ``n_modes`` * (per half model, rigid-body modes included, 17),
                       ``damping`` * (modal damping ratio, 0)
``[rfa]`` *            ``flutter_lags`` (6), ``roger_lags`` (4), ``minimum_state_lags`` (8),
                       ``weight_floor`` (0.2)
``[[node]]``           ``id`` (> 0), ``xyz`` (m)
``[[section]]``        ``name``, ``EA`` (N), ``EI1``, ``EI2`` (N m^2, bending in the beam's
                       planes 1 and 2), ``GJ`` (N m^2), ``mass_per_length`` * (kg/m),
                       ``torsional_inertia`` * (kg m^2/m about the beam axis),
                       ``mass_offset`` * (m, beam axis to mass axis, perpendicular to the beam)
``[[beam]]``           ``eid``, ``nodes = [a, b]``, ``section``, ``orientation`` (a vector in
                       plane 1), ``name`` *
``[[mass]]``           ``eid``, ``node``, ``mass`` (kg), ``offset`` * (m, node to CG),
                       ``inertia`` * (kg m^2 about its CG, global axes: 3 principal values
                       or 3x3), ``name`` *
``[[spring]]``         ``eid``, ``dof1 = [node, component]`` (or ``[node, component, [ax, ay,
                       az]]``: along / about that axis), ``stiffness`` (N/m or N m/rad),
                       ``dof2`` * (then on the relative motion dof1 - dof2), ``name`` *
``[[scalar_mass]]``    ``eid``, ``dof1``, ``mass`` (kg or kg m^2), ``dof2`` *, ``name`` *
``[[rigid_link]]``     ``eid``, ``independent``, ``dependent = [...]``, ``components`` *
                       (``"123456"``; leave out a rotation for a hinge: ``"12346"`` about y,
                       ``"12345"`` about z), ``name`` *
``[[constraint]]``     ``nodes``, ``components``, ``name`` *
``[aero]``             ``reference_chord``, ``reference_area``, ``reference_span`` (m, m^2, m;
                       full aircraft), ``reference_length`` * (m, default half the chord),
                       ``half`` * (true), ``name`` *
``[[panel]]``          ``name``, ``root_le``, ``tip_le`` (m, leading-edge points, inboard and
                       outboard), ``root_chord``, ``tip_chord`` (m), ``span_divisions``,
                       ``chord_divisions`` (a count of equal boxes or fractions 0 ... 1)
``[[control]]``        ``name``, ``panel``, ``chord_start`` (chord fraction), ``span_range`` *
                       ([0, 1]), ``hinge`` * (chord fraction, default ``chord_start``)
``[[spline]]``         ``name``, ``kind`` (``"beam"`` or ``"surface"``), ``panels``,
                       ``nodes``, ``control`` * (only its boxes), ``exclude_controls`` *,
                       ``extrapolation`` *, ``max_distance`` * (m, beam splines)
=====================  ==========================================================================

Required: ``format``, ``version``, ``name``, ``[[node]]``, ``[aero]``, ``[[panel]]``,
``[[spline]]`` and ``[gaf]`` (an aircraft may have no actuator, sensor or trim control). An
actuator's spring joins the surface's hinge rotation to its support's (a mirrored one has
its nodes at y > 0; a surface in the plane its nodes in the plane, on one component, and
moves in the half model that leaves that component free: rz, a rudder, antisymmetric). The
fictitious masses of the fictitious-mass method take the element ids following
max(5000, the largest ``[[scalar_mass]]`` id) and the names ``<actuator>_fictitious_inertia``,
which the file must not use.

Errors name the key and its line (``model.toml: line 12: [[actuator]] #2 spring: ...``).

Version 1 (the former UAV-only format with ``[nodes_of]`` and one ``[actuator]``) is not
read: such a file gets a one-line error saying how to convert it (not converted
automatically: version 1 had no GAF settings, sensors or actuator names to convert from,
and guessing them would hide what the analyses use). For the built-in UAV, write a new file
with ``aeroservo model write uav FILE``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aeroservo.ase.aircraft import (
    Actuator,
    Aircraft,
)
from aeroservo.errors import AeroservoError, ModelError
from aeroservo.io.model_items import _components, _dof, _flat_ints, _opt_name
from aeroservo.io.model_tables import (
    _read_actuators,
    _read_aero,
    _read_gaf,
    _read_load_stations,
    _read_rfa,
    _read_sensors,
    _read_splines,
    _read_trim_controls,
)
from aeroservo.io.model_writer import FORMAT, VERSION, dumps_model, write_model_file
from aeroservo.io.toml import (
    KeyPath,
    Reader,
    TomlSource,
    construct,
    key_lines,
)
from aeroservo.structure.model import (
    Beam,
    BeamSection,
    ConcentratedMass,
    Constraint,
    Node,
    RigidLink,
    ScalarMass,
    ScalarSpring,
    StructuralModel,
)

# Reader, TomlSource and key_lines live in aeroservo.io.toml; re-exported for old imports
__all__ = ["FORMAT", "VERSION", "Reader", "TomlSource", "dumps_model", "key_lines",
           "read_model_file", "write_model_file"]

_TOP = ("format", "version", "name", "description", "actuator", "sensor", "sensors",
        "trim_control", "load_station", "gaf", "rfa", "node", "section", "beam", "mass", "spring",
        "scalar_mass", "rigid_link", "constraint", "aero", "panel", "control", "spline")
_REQUIRED = ("format", "version", "name", "node", "aero", "panel", "spline", "gaf")

_V1_HELP = ("this is a version-1 model file (the former UAV-only format with [nodes_of] and "
            f"one [actuator]); this aeroservo reads version {VERSION}: for the built-in UAV "
            "write a new file with `aeroservo model write uav FILE`; otherwise set version = "
            f"{VERSION}, delete [nodes_of], replace [actuator] by [[actuator]] tables (name, "
            "spring, surface, k_nominal, k_free_play, fictitious_inertia) and add [[sensor]] "
            "(name, node, component, kind), [[trim_control]] (surface, symmetry) and [gaf] "
            "(reduced_frequencies, mach, density, n_modes) tables (schema: python -m pydoc "
            "aeroservo.io.model_file)")


def read_model_file(path: str | Path) -> Aircraft:
    """Read a model file (format version 2, see the module notes) into an
    :class:`~aeroservo.ase.aircraft.Aircraft`.

    Raises
    ------
    ModelError
        One line naming the file, the line and the key of the first problem.
    """
    src = TomlSource.read(path, "model file")
    try:
        return _read(Reader(src))
    except ModelError:
        raise
    except AeroservoError as exc:  # pragma: no cover - all errors are ModelError today
        raise ModelError(f"{src.path}: {exc}") from exc


def _read(r: Reader) -> Aircraft:
    src = r.src
    top = r.table((), None)
    if "format" not in top:
        raise ModelError(f"{src.path}: top level: missing required key 'format' (expected "
                         f"format = {FORMAT!r} first in a model file)")
    fmt = r.string(("format",), top["format"])
    if fmt != FORMAT:
        raise src.error(("format",), f"expected {FORMAT!r}, got {fmt!r}")
    version = top.get("version")
    if version == 1 or "nodes_of" in top or isinstance(top.get("actuator"), dict):
        where = ("version",) if version == 1 else ("nodes_of",) if "nodes_of" in top \
            else ("actuator",)
        raise src.error(where, _V1_HELP)
    _check_misplaced(src, top)
    r.keys((), top, _TOP, required=_REQUIRED)
    version = r.integer(("version",), top["version"])
    if version != VERSION:
        raise src.error(("version",), f"unsupported version {version} (this aeroservo reads "
                        f"version {VERSION})")
    name = r.string(("name",), top["name"])
    description = r.string(("description",), top["description"]) if "description" in top \
        else ""

    structure = _read_structure(r, top, name)
    ids = {n.id for n in structure.nodes}
    aero = _read_aero(r, top)
    splines = _read_splines(r, top, aero, ids)
    actuators = _read_actuators(r, top)
    sensors, sensor_paths = _read_sensors(r, top)
    trims = _read_trim_controls(r, top)
    stations = _read_load_stations(r, top, ids)
    gaf = _read_gaf(r, top)
    rfa = _read_rfa(r, top)
    _check_reserved(src, top, structure, actuators)
    try:
        return Aircraft(name=name, structure=structure, aero=aero, splines=splines,
                        actuators=actuators, sensors=sensors, trim_controls=trims, gaf=gaf,
                        rfa=rfa, description=description, load_stations=stations)
    except ModelError as exc:
        raise _locate_aircraft(src, top, sensor_paths, str(exc)) from None


def _check_misplaced(src: TomlSource, top: dict) -> None:
    """An array of inline tables written after a [table] header lands in that table: say so."""
    for k, v in top.items():
        elements = [((k,), v)] if isinstance(v, dict) else \
            [((k, i), t) for i, t in enumerate(v) if isinstance(t, dict)] \
            if isinstance(v, list) else []
        for path, t in elements:
            for key, value in t.items():
                if key in _TOP and isinstance(value, list) and value and \
                        all(isinstance(x, dict) for x in value):
                    raise src.error((*path, key), f"`{key} = [...]` belongs to the table "
                                    "above it here (TOML puts every key after a [table] "
                                    "header into that table): move it above the first "
                                    f"[table] header, or write [[{key}]] tables")


# ------------------------------------------------------------------------- structure
def _read_structure(r: Reader, top: dict, name: str) -> StructuralModel:
    src = r.src
    nodes = []
    for i, t in enumerate(r.tables(("node",), top["node"])):
        base: KeyPath = ("node", i)
        r.keys(base, t, ("id", "xyz"), required=("id", "xyz"))
        nodes.append(construct(src, base, Node, r.integer((*base, "id"), t["id"], minimum=1),
                               tuple(r.numbers((*base, "xyz"), t["xyz"], length=3))))
    sections: dict[str, BeamSection] = {}
    sec_keys = ("EA", "EI1", "EI2", "GJ", "mass_per_length", "torsional_inertia")
    for i, t in enumerate(r.tables(("section",), top.get("section", []))):
        base = ("section", i)
        r.keys(base, t, ("name", *sec_keys, "mass_offset"), required=("name", *sec_keys[:4]))
        nm = r.string((*base, "name"), t["name"])
        if nm in sections:
            raise src.error((*base, "name"), f"duplicate section name {nm!r}")
        vals = {k: r.number((*base, k), t[k]) for k in sec_keys if k in t}
        off = r.numbers((*base, "mass_offset"), t.get("mass_offset", [0.0, 0.0, 0.0]), length=3)
        sections[nm] = construct(src, base, BeamSection, mass_offset=tuple(off), **vals)
    beams = []
    for i, t in enumerate(r.tables(("beam",), top.get("beam", []))):
        base = ("beam", i)
        r.keys(base, t, ("eid", "nodes", "section", "orientation", "name"),
               required=("eid", "nodes", "section", "orientation"))
        sec = r.string((*base, "section"), t["section"])
        if sec not in sections:
            raise src.error((*base, "section"), f"unknown section {sec!r} (defined: "
                            f"{sorted(sections)})")
        beams.append(construct(src, base, Beam, r.integer((*base, "eid"), t["eid"]),
                               tuple(r.integers((*base, "nodes"), t["nodes"], length=2)),
                               sections[sec],
                               tuple(r.numbers((*base, "orientation"), t["orientation"],
                                               length=3)),
                               _opt_name(r, base, t)))
    masses = []
    for i, t in enumerate(r.tables(("mass",), top.get("mass", []))):
        base = ("mass", i)
        r.keys(base, t, ("eid", "node", "mass", "offset", "inertia", "name"),
               required=("eid", "node", "mass"))
        rows = r.array((*base, "inertia"), t.get("inertia", [0.0, 0.0, 0.0]))
        if rows and all(isinstance(x, list) for x in rows):
            tensor: Any = [r.numbers((*base, "inertia"), x, length=3) for x in rows]
        else:
            tensor = r.numbers((*base, "inertia"), rows, length=3)
        masses.append(construct(src, base, ConcentratedMass,
                                r.integer((*base, "eid"), t["eid"]),
                                r.integer((*base, "node"), t["node"]),
                                r.number((*base, "mass"), t["mass"]),
                                tuple(r.numbers((*base, "offset"), t.get("offset", [0.0] * 3),
                                                length=3)),
                                tensor, _opt_name(r, base, t)))

    def scalar_elements(table: str, cls, value: str) -> list:
        """[[spring]] / [[scalar_mass]]: eid, dof1, optional dof2, the value, name."""
        out = []
        for i, t in enumerate(r.tables((table,), top.get(table, []))):
            base = (table, i)
            r.keys(base, t, ("eid", "dof1", "dof2", value, "name"),
                   required=("eid", "dof1", value))
            out.append(construct(src, base, cls, r.integer((*base, "eid"), t["eid"]),
                                 _dof(r, (*base, "dof1"), t["dof1"]),
                                 r.number((*base, value), t[value]),
                                 _dof(r, (*base, "dof2"), t["dof2"]) if "dof2" in t else None,
                                 _opt_name(r, base, t)))
        return out

    springs = scalar_elements("spring", ScalarSpring, "stiffness")
    smasses = scalar_elements("scalar_mass", ScalarMass, "mass")
    links = []
    for i, t in enumerate(r.tables(("rigid_link",), top.get("rigid_link", []))):
        base = ("rigid_link", i)
        r.keys(base, t, ("eid", "independent", "dependent", "components", "name"),
               required=("eid", "independent", "dependent"))
        links.append(construct(src, base, RigidLink, r.integer((*base, "eid"), t["eid"]),
                               r.integer((*base, "independent"), t["independent"]),
                               tuple(r.integers((*base, "dependent"), t["dependent"],
                                                min_length=1)),
                               _components(r, (*base, "components"),
                                           t.get("components", "123456")),
                               _opt_name(r, base, t)))
    cons = []
    for i, t in enumerate(r.tables(("constraint",), top.get("constraint", []))):
        base = ("constraint", i)
        r.keys(base, t, ("nodes", "components", "name"), required=("nodes", "components"))
        cons.append(construct(src, base, Constraint,
                              tuple(r.integers((*base, "nodes"), t["nodes"], min_length=1)),
                              _components(r, (*base, "components"), t["components"]),
                              _opt_name(r, base, t)))
    try:
        return StructuralModel(nodes=tuple(nodes), beams=tuple(beams), masses=tuple(masses),
                               springs=tuple(springs), scalar_masses=tuple(smasses),
                               rigid_links=tuple(links), constraints=tuple(cons), name=name)
    except ModelError as exc:
        raise _locate_item(src, top, str(exc)) from None


_ITEM = r"(beam|concentrated mass|scalar spring|scalar mass|rigid link) (\d+)"
_KIND_TABLE = {"beam": "beam", "concentrated mass": "mass", "scalar spring": "spring",
               "scalar mass": "scalar_mass", "rigid link": "rigid_link"}


def _locate_item(src: TomlSource, top: dict, message: str) -> ModelError:
    """A whole-structure error (unknown node, duplicate id or name) located at the item it
    names: the second of a duplicate pair, the key holding an unknown node."""
    dup = re.search(rf"duplicate element (id|name) .*\({_ITEM} and {_ITEM}\)", message)
    if dup:
        key = "eid" if dup.group(1) == "id" else "name"
        first = (_KIND_TABLE[dup.group(2)], int(dup.group(3)))
        second = (_KIND_TABLE[dup.group(4)], int(dup.group(5)))
        hits = [i for i, t in enumerate(top.get(second[0], [])) if t.get("eid") == second[1]]
        if hits:
            i = hits[1] if first == second and len(hits) > 1 else hits[-1]
            return src.error((second[0], i, key), message)
    m = re.search(_ITEM, message)
    if m:
        table = _KIND_TABLE[m.group(1)]
        eid = int(m.group(2))
        n = re.search(r"unknown node (\d+)", message)
        for i, t in enumerate(top.get(table, [])):
            if t.get("eid") == eid:
                if n:
                    for key, value in t.items():
                        if int(n.group(1)) in _flat_ints(value):
                            return src.error((table, i, key), message)
                return src.error((table, i, "eid"), message)
    m = re.search(r"node id (\d+)", message)
    if m:
        nid = int(m.group(1))
        hits = [i for i, t in enumerate(top.get("node", [])) if t.get("id") == nid]
        if hits:
            return src.error(("node", hits[-1], "id"), message)
    if "constraint" in message and top.get("constraint"):
        n = re.search(r"unknown node (\d+)", message)
        for i, t in enumerate(top["constraint"]):
            if n is None or int(n.group(1)) in _flat_ints(t.get("nodes")):
                return src.error(("constraint", i, "nodes"), message)
    return ModelError(f"{src.path}: {message}")


def _check_reserved(src: TomlSource, top: dict, structure: StructuralModel,
                    actuators: Sequence[Actuator]) -> None:
    """The ids and names :meth:`Aircraft.fictitious_masses` gives the fictitious masses must
    be free."""
    if not actuators:
        return
    base = max([5000, *(m.eid for m in structure.scalar_masses)]) + 1
    reserved = {base + i: a.name for i, a in enumerate(actuators)}
    names = {f"{a.name}_fictitious_inertia" for a in actuators}
    for table in ("beam", "mass", "spring", "scalar_mass", "rigid_link"):
        for i, t in enumerate(top.get(table, [])):
            if t.get("eid") in reserved:
                raise src.error((table, i, "eid"), f"element id {t['eid']} is reserved for "
                                f"the fictitious mass of actuator {reserved[t['eid']]!r} "
                                f"(ids {min(reserved)}-{max(reserved)}: use other ids)")
            if t.get("name") in names:
                raise src.error((table, i, "name"), f"name {t['name']!r} is reserved for an "
                                "actuator's fictitious mass")


# rules locating the Aircraft constructor's messages: (pattern, table, field identifying the
# item, key, which occurrence: 0 first, -1 last)
_AIRCRAFT_RULES = (
    (r"duplicate actuator name '([^']*)'", "actuator", "name", "name", -1),
    (r"actuator '([^']*)' names spring", "actuator", "name", "spring", 0),
    (r"actuator '([^']*)': spring '[^']*' is already", "actuator", "name", "spring", 0),
    (r"actuator '([^']*)' names control surface", "actuator", "name", "surface", 0),
    (r"actuator '([^']*)' is (?:mirrored|a single surface)", "actuator", "name", "mirrored",
     0),
    (r"actuator '([^']*)': spring '[^']*' joins", "actuator", "name", "spring", 0),
    (r"sensor '([^']*)' is on node", "sensor", "name", "node", 0),
    (r"duplicate sensor name '([^']*)'", "sensor", "name", "name", -1),
    (r"trim control '([^']*)' is not", "trim_control", "surface", "surface", 0),
    (r"surface '([^']*)' is both", "trim_control", "surface", "surface", 0),
)


def _locate_aircraft(src: TomlSource, top: dict, sensor_paths: Sequence[KeyPath],
                     message: str) -> ModelError:
    """An :class:`Aircraft` error (unknown spring, surface or node, a duplicate name, ...)
    located at the key of the actuator, sensor or trim control it names."""
    msg = re.sub(r"^aircraft '[^']*': ", "", message)
    for pattern, table, ident, key, which in _AIRCRAFT_RULES:
        m = re.search(pattern, message)
        if not m:
            continue
        if table == "sensor":
            paths = [p for p in sensor_paths if (src.value(p) or {}).get("name", p[-1])
                     == m.group(1)]
        else:
            paths = [(table, i) for i, t in enumerate(top.get(table, []))
                     if isinstance(t, dict) and t.get(ident) == m.group(1)]
        if paths:
            path = paths[which]
            item = src.value(path)
            if isinstance(item, dict) and key not in item:
                key = "spring" if table == "actuator" else key
            if table == "sensor" and key == "name" and path[0] == "sensors":
                return src.error(path, msg)
            return src.error((*path, key), msg)
    if "duplicate trim control" in message:
        seen: set = set()
        for i, t in enumerate(top.get("trim_control", [])):
            if t.get("surface") in seen:
                return src.error(("trim_control", i, "surface"), msg)
            seen.add(t.get("surface"))
    return ModelError(f"{src.path}: {message}")
