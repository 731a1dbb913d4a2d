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
``[[spring]]``         ``eid``, ``dof1 = [node, component]``, ``stiffness`` (N/m or N m/rad),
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

import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline
from aeroservo.ase.aircraft import (
    Actuator,
    Aircraft,
    GafSettings,
    RfaSettings,
    Sensor,
    TrimControl,
)
from aeroservo.errors import AeroservoError, ModelError
from aeroservo.io.atomic import write_text_atomic
from aeroservo.io.toml import (
    KeyPath,
    Reader,
    TomlSource,
    construct,
    key_lines,
    toml_float,
    toml_string,
)
from aeroservo.structure.model import (
    Beam,
    BeamSection,
    ConcentratedMass,
    Constraint,
    Dof,
    Node,
    RigidLink,
    ScalarMass,
    ScalarSpring,
    StructuralModel,
)

# Reader, TomlSource and key_lines live in aeroservo.io.toml; re-exported for old imports
__all__ = ["FORMAT", "VERSION", "Reader", "TomlSource", "dumps_model", "key_lines",
           "read_model_file", "write_model_file"]

FORMAT = "aeroservo-model"
VERSION = 2

_f = toml_float
_s = toml_string


# ---------------------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------------------

def _v3(v: Sequence[float]) -> str:
    return "[" + ", ".join(_f(x) for x in v) + "]"


def _ints(v: Iterable[int]) -> str:
    return "[" + ", ".join(str(int(x)) for x in v) + "]"


def _strs(v: Iterable[str]) -> str:
    return "[" + ", ".join(_s(x) for x in v) + "]"


def _divisions(v: tuple[float, ...]) -> str:
    n = len(v) - 1
    if np.array_equal(np.array(v), np.linspace(0.0, 1.0, n + 1)):
        return str(n)
    return "[" + ", ".join(_f(x) for x in v) + "]"


def _inline(pairs: Sequence[tuple[str, str]]) -> str:
    return "{" + ", ".join(f"{k} = {v}" for k, v in pairs) + "}"


def _named(pairs: list[tuple[str, str]], name: str | None) -> list[tuple[str, str]]:
    return pairs + ([("name", _s(name))] if name is not None else [])


def _section_names(beams: Sequence[Beam]) -> dict[int, str]:
    """A name per distinct section (by equality of properties), from the beams' names."""
    names: dict[BeamSection, str] = {}
    out: dict[int, str] = {}
    used: set[str] = set()
    for b in beams:
        if b.section not in names:
            base = re.sub(r"\s*\d+$", "", b.name or "") or f"section {len(names) + 1}"
            name, i = base, 2
            while name in used:
                name, i = f"{base} {i}", i + 1
            used.add(name)
            names[b.section] = name
        out[b.eid] = names[b.section]
    return out


def _dof_text(d: Dof) -> str:
    return f"[{d.node}, {d.component}]"


def _scalar_pairs(el, key: str, value: float) -> list[tuple[str, str]]:
    """Keys of one [[spring]] or [[scalar_mass]] (the same layout, the value's key differs)."""
    pairs = [("eid", str(el.eid)), ("dof1", _dof_text(el.dof1))]
    if el.dof2 is not None:
        pairs.append(("dof2", _dof_text(el.dof2)))
    pairs.append((key, _f(value)))
    return _named(pairs, el.name)


def _inertia_text(tensor: Sequence[Sequence[float]]) -> str:
    t = np.array(tensor, dtype=float)
    if not np.any(t - np.diag(np.diag(t))):
        return _v3(np.diag(t))
    return "[" + ", ".join(_v3(r) for r in tensor) + "]"


def dumps_model(aircraft: Aircraft) -> str:
    """The model-file text (format version 2, see the module notes) of ``aircraft``.

    The structure takes the aircraft's name when read back (one ``name`` in the file)."""
    if not isinstance(aircraft, Aircraft):
        raise ModelError(f"dumps_model: expected an Aircraft, got {type(aircraft).__name__}")
    ac = aircraft
    d: StructuralModel = ac.structure
    L: list[str] = []
    add = L.append

    def array(key: str, rows: Sequence[Sequence[tuple[str, str]]]) -> None:
        if not rows:
            return
        add(f"{key} = [")
        for pairs in rows:
            add(f"  {_inline(pairs)},")
        add("]")

    add("# aeroservo model file (TOML), format version 2. SI units: m, kg, s, N, rad; body")
    add("# axes x aft, y right, z up; DOF components 1-6 = tx ty tz rx ry rz. The right half of")
    add("# a symmetric aircraft: items in the plane y = 0 carry full-aircraft properties (the")
    add("# half models halve them). Schema: python -m pydoc aeroservo.io.model_file")
    add(f"format = {_s(FORMAT)}")
    add(f"version = {VERSION}")
    add(f"name = {_s(ac.name)}")
    if ac.description:
        add(f"description = {_s(ac.description)}")
    add("")
    add("# ---- structure ---------------------------------------------------------------------")
    add("# (the arrays of inline tables come before the first [table] header: TOML puts every")
    add("# key after a header into that table)")
    add("# nodes: id, xyz (m)")
    array("node", [[("id", str(n.id)), ("xyz", _v3(n.xyz))] for n in d.nodes])
    sec_names = _section_names(d.beams)
    add("")
    add("# beams: eid, nodes (A, B), section name ([[section]] below), orientation (plane-1")
    add("# vector, global)")
    array("beam", [_named([("eid", str(b.eid)), ("nodes", _ints(b.nodes)),
                           ("section", _s(sec_names[b.eid])),
                           ("orientation", _v3(b.orientation))], b.name) for b in d.beams])
    add("")
    add("# scalar springs: dof = [node, component], stiffness (N/m or N m/rad); with dof2 the")
    add("# spring acts on the relative motion dof1 - dof2 (the actuators' springs)")
    array("spring", [_scalar_pairs(s, "stiffness", s.stiffness) for s in d.springs])
    array("scalar_mass", [_scalar_pairs(s, "mass", s.mass) for s in d.scalar_masses])
    add("")
    add("# rigid links (RBE2): the components of the dependent nodes follow the independent")
    add("# node; leaving out a rotation makes a hinge ('12346': free rotation about y)")
    array("rigid_link", [_named([("eid", str(r.eid)), ("independent", str(r.independent)),
                                 ("dependent", _ints(r.dependent)),
                                 ("components", _s("".join(str(c) for c in r.components)))],
                                r.name) for r in d.rigid_links])
    array("constraint", [_named([("nodes", _ints(c.nodes)),
                                 ("components", _s("".join(str(x) for x in c.components)))],
                                c.name) for c in d.constraints])
    add("")
    add("# beam sections: EA (N), EI1 (plane 1, N m^2), EI2 (plane 2), GJ (N m^2),")
    add("# mass_per_length (kg/m), torsional_inertia (kg m^2/m about the beam axis),")
    add("# mass_offset (m, from the beam axis to the mass axis)")
    done: set[str] = set()
    for b in d.beams:
        nm = sec_names[b.eid]
        if nm in done:
            continue
        done.add(nm)
        s = b.section
        add("[[section]]")
        add(f"name = {_s(nm)}")
        for attr in ("EA", "EI1", "EI2", "GJ", "mass_per_length", "torsional_inertia"):
            add(f"{attr} = {_f(getattr(s, attr))}")
        add(f"mass_offset = {_v3(s.mass_offset)}")
    if d.masses:
        add("")
        add("# concentrated masses: mass (kg), offset (m) of its CG from the node, inertia")
        add("# (kg m^2, about its own CG, global axes: principal values or 3x3)")
    for m in d.masses:
        add("[[mass]]")
        add(f"eid = {m.eid}")
        add(f"node = {m.node}")
        add(f"mass = {_f(m.mass)}")
        add(f"offset = {_v3(m.offset)}")
        add(f"inertia = {_inertia_text(m.inertia)}")
        if m.name is not None:
            add(f"name = {_s(m.name)}")
    add("")
    add("# ---- actuators, sensors, trim controls --------------------------------------------")
    add("# an actuator is a [[spring]] between a control surface and its support: stiffness in")
    add("# normal operation (k_nominal) and in its free-play zone (k_free_play, the plant")
    add("# bases), N m/rad; the fictitious inertia (kg m^2) on its relative rotation makes one")
    add("# modal basis serve both; mirrored = a right/left pair (false: one surface in the plane)")
    for a in ac.actuators:
        add("[[actuator]]")
        add(f"name = {_s(a.name)}")
        add(f"spring = {_s(a.spring)}")
        add(f"surface = {_s(a.surface)}")
        add(f"k_nominal = {_f(a.k_nominal)}  # N m/rad")
        add(f"k_free_play = {_f(a.k_free_play)}  # N m/rad")
        add(f"fictitious_inertia = {_f(a.fictitious_inertia)}  # kg m^2")
        add(f"mirrored = {'true' if a.mirrored else 'false'}")
        if a.hinge_moment != a.surface:
            add(f"hinge_moment = {_s(a.hinge_moment)}")
    if ac.sensors:
        add("")
        add("# sensors: kind (displacement, velocity, acceleration) of a node's component")
    for x in ac.sensors:
        add("[[sensor]]")
        add(f"name = {_s(x.name)}")
        add(f"node = {x.node}")
        add(f"component = {x.component}")
        add(f"kind = {_s(x.kind)}")
    if ac.trim_controls:
        add("")
        add("# control surfaces driven kinematically (control columns of the GAFs)")
    for t in ac.trim_controls:
        add("[[trim_control]]")
        add(f"surface = {_s(t.surface)}")
        add(f"symmetry = {_s(t.symmetry)}")
    g = ac.gaf
    add("")
    add("# generalized aerodynamic forces and flight-condition defaults")
    add("[gaf]")
    add("reduced_frequencies = [" + ", ".join(_f(k) for k in g.reduced_frequencies) + "]"
        "  # k = omega L / V")
    add(f"mach = {_f(g.mach)}")
    if g.reference_length is not None:
        add(f"reference_length = {_f(g.reference_length)}  # m, L of k")
    add(f"density = {_f(g.density)}  # kg/m^3")
    add(f"n_modes = {g.n_modes}  # per half model, rigid-body modes included")
    add(f"damping = {_f(g.damping)}  # modal damping ratio")
    rf = ac.rfa
    add("")
    add("# rational function approximations: lags of each method, relative-weight floor")
    add("[rfa]")
    add(f"flutter_lags = {rf.flutter_lags}")
    add(f"roger_lags = {rf.roger_lags}")
    add(f"minimum_state_lags = {rf.minimum_state_lags}")
    add(f"weight_floor = {_f(rf.weight_floor)}")
    a: AeroModel = ac.aero
    add("")
    add("# ---- aerodynamics (right half and the plane y = 0) ---------------------------------")
    add("[aero]")
    add(f"name = {_s(a.name)}")
    add(f"reference_chord = {_f(a.reference_chord)}  # m")
    add(f"reference_area = {_f(a.reference_area)}  # m^2, full aircraft")
    add(f"reference_span = {_f(a.reference_span)}  # m, full aircraft")
    add(f"reference_length = {_f(a.reference_length)}  # m, L of k = omega L / V")
    add(f"half = {'true' if a.half else 'false'}  # panels of the right half (mirrored)")
    add("")
    add("# panels (CAERO1-like): leading-edge points (m) and chords of the inboard and")
    add("# outboard edges, divisions: a count of equal boxes or the fractions 0 ... 1")
    for pn in a.panels:
        add("[[panel]]")
        add(f"name = {_s(pn.name)}")
        add(f"root_le = {_v3(pn.root_le)}")
        add(f"root_chord = {_f(pn.root_chord)}")
        add(f"tip_le = {_v3(pn.tip_le)}")
        add(f"tip_chord = {_f(pn.tip_chord)}")
        add(f"span_divisions = {_divisions(pn.span_divisions)}")
        add(f"chord_divisions = {_divisions(pn.chord_divisions)}")
    add("")
    add("# control surfaces: boxes of 'panel' aft of chord_start within span_range, rotating")
    add("# about the hinge line at chord fraction 'hinge'")
    for c in a.controls:
        add("[[control]]")
        add(f"name = {_s(c.name)}")
        add(f"panel = {_s(c.panel)}")
        add(f"chord_start = {_f(c.chord_start)}")
        add(f"span_range = [{_f(c.span_range[0])}, {_f(c.span_range[1])}]")
        add(f"hinge = {_f(c.hinge)}")
    add("")
    add("# splines: the boxes of 'panels' (only those of 'control', or without those of")
    add("# 'exclude_controls') follow the structural 'nodes' (beam: an axis through them)")
    for s in ac.splines:
        add("[[spline]]")
        add(f"name = {_s(s.name)}")
        add(f"kind = {_s('beam' if isinstance(s, BeamSpline) else 'surface')}")
        add(f"panels = {_strs(s.panels)}")
        add(f"nodes = {_ints(s.nodes)}")
        if s.control is not None:
            add(f"control = {_s(s.control)}")
        if s.exclude_controls:
            add(f"exclude_controls = {_strs(s.exclude_controls)}")
        if isinstance(s, BeamSpline):
            add(f"extrapolation = {_f(s.extrapolation)}")
            if math.isfinite(s.max_distance):
                add(f"max_distance = {_f(s.max_distance)}")
    return "\n".join(L) + "\n"


def write_model_file(aircraft: Aircraft, path: str | Path) -> Path:
    """Write ``aircraft`` to ``path`` atomically (:func:`~aeroservo.io.atomic.write_text_atomic`);
    returns the path."""
    text = dumps_model(aircraft)
    p = Path(path)
    write_text_atomic(p, text)
    return p


# ---------------------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------------------

_TOP = ("format", "version", "name", "description", "actuator", "sensor", "sensors",
        "trim_control", "gaf", "rfa", "node", "section", "beam", "mass", "spring",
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
    gaf = _read_gaf(r, top)
    rfa = _read_rfa(r, top)
    _check_reserved(src, top, structure, actuators)
    try:
        return Aircraft(name=name, structure=structure, aero=aero, splines=splines,
                        actuators=actuators, sensors=sensors, trim_controls=trims, gaf=gaf,
                        rfa=rfa, description=description)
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


def _flat_ints(v: object) -> list[int]:
    if isinstance(v, bool):
        return []
    if isinstance(v, int):
        return [v]
    if isinstance(v, list):
        return [x for item in v for x in _flat_ints(item)]
    return []


def _opt_name(r: Reader, base: KeyPath, t: dict) -> str | None:
    return r.string((*base, "name"), t["name"]) if "name" in t else None


def _dof(r: Reader, path: KeyPath, v: object) -> Dof:
    node, comp = r.integers(path, v, length=2)
    if not 1 <= comp <= 6:
        raise r.src.error(path, f"component {comp} out of range (1-6 = tx ty tz rx ry rz)")
    return Dof(node, comp)


def _components(r: Reader, path: KeyPath, v: object) -> str:
    if isinstance(v, int) and not isinstance(v, bool):
        v = str(v)
    s = r.string(path, v)
    if not s.isdigit() or any(c not in "123456" for c in s) or len(set(s)) != len(s):
        raise r.src.error(path, f"components {s!r}: expected distinct digits 1-6, e.g. "
                          "'123456'")
    return s


# ------------------------------------------------------------------------ aerodynamics
def _read_aero(r: Reader, top: dict) -> AeroModel:
    src = r.src
    at = r.table(("aero",), top["aero"])
    ref = ("reference_chord", "reference_area", "reference_span", "reference_length")
    r.keys(("aero",), at, ("name", "half", *ref), required=ref[:3])
    vals: dict[str, Any] = {k: r.number(("aero", k), at[k], positive=True)
                            for k in ref if k in at}
    if "half" in at:
        vals["half"] = r.boolean(("aero", "half"), at["half"])
    panels = []
    for i, t in enumerate(r.tables(("panel",), top["panel"])):
        base: KeyPath = ("panel", i)
        keys = ("name", "root_le", "root_chord", "tip_le", "tip_chord", "span_divisions",
                "chord_divisions")
        r.keys(base, t, keys, required=keys)

        def div(k: str, t: dict = t, base: KeyPath = base) -> int | tuple[float, ...]:
            v = t[k]
            if isinstance(v, int) and not isinstance(v, bool):
                return r.integer((*base, k), v, minimum=1)
            return tuple(r.numbers((*base, k), v, min_length=2))

        panels.append(construct(src, base, MacroPanel, r.string((*base, "name"), t["name"]),
                                tuple(r.numbers((*base, "root_le"), t["root_le"], length=3)),
                                r.number((*base, "root_chord"), t["root_chord"]),
                                tuple(r.numbers((*base, "tip_le"), t["tip_le"], length=3)),
                                r.number((*base, "tip_chord"), t["tip_chord"]),
                                div("span_divisions"), div("chord_divisions")))
    panel_names = [p.name for p in panels]
    for i, p in enumerate(panels):
        if p.name in panel_names[:i]:
            raise src.error(("panel", i, "name"), f"duplicate panel name {p.name!r}")
    controls = []
    for i, t in enumerate(r.tables(("control",), top.get("control", []))):
        base = ("control", i)
        r.keys(base, t, ("name", "panel", "chord_start", "span_range", "hinge"),
               required=("name", "panel", "chord_start"))
        nm = r.string((*base, "name"), t["name"])
        if nm in [c.name for c in controls]:
            raise src.error((*base, "name"), f"duplicate control surface name {nm!r}")
        panel = r.string((*base, "panel"), t["panel"])
        if panel not in panel_names:
            raise src.error((*base, "panel"), f"unknown panel {panel!r} (panels: "
                            f"{panel_names})")
        controls.append(construct(src, base, ControlSurface, nm, panel,
                                  r.number((*base, "chord_start"), t["chord_start"]),
                                  tuple(r.numbers((*base, "span_range"),
                                                  t.get("span_range", [0.0, 1.0]), length=2)),
                                  r.number((*base, "hinge"), t["hinge"]) if "hinge" in t
                                  else None))
    try:
        aero = AeroModel(panels=tuple(panels), controls=tuple(controls),
                         name=r.string(("aero", "name"), at.get("name", "aero")), **vals)
        aero.grid()  # boxes of every control surface, no overlaps, right half only
    except ModelError as exc:
        raise _locate_aero(src, top, str(exc)) from None
    return aero


def _locate_aero(src: TomlSource, top: dict, message: str) -> ModelError:
    """An error of the whole aero model located at the panel or control it names."""
    m = re.search(r"control surfaces? '([^']*)'(?: and '([^']*)')?", message)
    if m:
        want = m.group(2) or m.group(1)
        for i, t in enumerate(top.get("control", [])):
            if t.get("name") == want:
                return src.error(("control", i), message)
    m = re.search(r"panel '([^']*)'", message)
    if m:
        for i, t in enumerate(top.get("panel", [])):
            if t.get("name") == m.group(1):
                return src.error(("panel", i), message)
    return src.error(("aero",), message)


def _read_splines(r: Reader, top: dict, aero: AeroModel, ids: set[int]
                  ) -> tuple[BeamSpline | SurfaceSpline, ...]:
    src = r.src
    out: list[BeamSpline | SurfaceSpline] = []
    panel_names = [p.name for p in aero.panels]
    control_names = [c.name for c in aero.controls]
    for i, t in enumerate(r.tables(("spline",), top["spline"])):
        base: KeyPath = ("spline", i)
        r.keys(base, t, ("name", "kind", "panels", "nodes", "control", "exclude_controls",
                         "extrapolation", "max_distance"),
               required=("name", "kind", "panels", "nodes"))
        kind = r.string((*base, "kind"), t["kind"], ("beam", "surface"))
        panels = r.strings((*base, "panels"), t["panels"], min_length=1)
        for p in panels:
            if p not in panel_names:
                raise src.error((*base, "panels"), f"unknown panel {p!r} (panels: "
                                f"{panel_names})")
        nodes = r.integers((*base, "nodes"), t["nodes"])
        bad = [n for n in nodes if n not in ids]
        if bad:
            raise src.error((*base, "nodes"), f"unknown node(s) {bad}")
        control = r.string((*base, "control"), t["control"], control_names) \
            if "control" in t else None
        excl = tuple(r.string((*base, "exclude_controls"), x, control_names)
                     for x in r.array((*base, "exclude_controls"),
                                      t.get("exclude_controls", [])))
        kw: dict[str, Any] = {}
        if kind == "beam":
            if "extrapolation" in t:
                kw["extrapolation"] = r.number((*base, "extrapolation"), t["extrapolation"],
                                               minimum=0.0)
            if "max_distance" in t:
                kw["max_distance"] = r.number((*base, "max_distance"), t["max_distance"],
                                              positive=True)
            cls: Any = BeamSpline
        else:
            for k in ("extrapolation", "max_distance"):
                if k in t:
                    raise src.error((*base, k), "applies to beam splines only")
            cls = SurfaceSpline
        out.append(construct(src, base, cls, r.string((*base, "name"), t["name"]),
                             tuple(panels), tuple(nodes), control, excl, **kw))
    return tuple(out)


# ------------------------------------------- actuators, sensors, trim controls, settings
_ACTUATOR_KEYS = ("name", "spring", "surface", "k_nominal", "k_free_play",
                  "fictitious_inertia", "mirrored", "hinge_moment")


def _read_actuators(r: Reader, top: dict) -> tuple[Actuator, ...]:
    out = []
    units = {"k_nominal": "N m/rad", "k_free_play": "N m/rad", "fictitious_inertia": "kg m^2"}
    for i, t in enumerate(r.tables(("actuator",), top.get("actuator", []))):
        base: KeyPath = ("actuator", i)
        if "k_soft" in t and "k_free_play" not in t:
            raise r.src.error((*base, "k_soft"), "renamed k_free_play in version 2")
        r.keys(base, t, _ACTUATOR_KEYS, required=_ACTUATOR_KEYS[:6])
        kw: dict[str, Any] = {k: r.string((*base, k), t[k]) for k in ("name", "spring",
                                                                      "surface")}
        kw.update({k: r.number((*base, k), t[k], positive=True, unit=u)
                   for k, u in units.items()})
        if "mirrored" in t:
            kw["mirrored"] = r.boolean((*base, "mirrored"), t["mirrored"])
        if "hinge_moment" in t:
            kw["hinge_moment"] = r.string((*base, "hinge_moment"), t["hinge_moment"])
        out.append(construct(r.src, base, Actuator, **kw))
    return tuple(out)


_KINDS = ("displacement", "velocity", "acceleration")


def _read_sensors(r: Reader, top: dict) -> tuple[tuple[Sensor, ...], list[KeyPath]]:
    """The sensors and the key path of each (for error locations)."""
    src = r.src
    if "sensor" in top and "sensors" in top:
        raise src.error(("sensors",), "give the sensors either as [[sensor]] tables or as one "
                        "[sensors] table, not both")
    items: list[tuple[KeyPath, dict, str | None]] = []
    if "sensor" in top:
        for i, t in enumerate(r.tables(("sensor",), top["sensor"])):
            items.append((("sensor", i), t, None))
    elif "sensors" in top:
        for nm, t in r.table(("sensors",), top["sensors"]).items():
            items.append((("sensors", nm), r.table(("sensors", nm), t), nm))
    out, paths = [], []
    for base, t, nm in items:
        if nm is None:
            r.keys(base, t, ("name", "node", "component", "kind"),
                   required=("name", "node", "component"))
            nm = r.string((*base, "name"), t["name"])
        else:
            r.keys(base, t, ("node", "component", "kind"), required=("node", "component"))
        kw: dict[str, Any] = {"name": nm, "node": r.integer((*base, "node"), t["node"]),
                              "component": r.integer((*base, "component"), t["component"])}
        if "kind" in t:
            kw["kind"] = r.string((*base, "kind"), t["kind"], _KINDS)
        out.append(construct(src, base, Sensor, **kw))
        paths.append(base)
    return tuple(out), paths


def _read_trim_controls(r: Reader, top: dict) -> tuple[TrimControl, ...]:
    out = []
    for i, t in enumerate(r.tables(("trim_control",), top.get("trim_control", []))):
        base: KeyPath = ("trim_control", i)
        r.keys(base, t, ("surface", "symmetry"), required=("surface",))
        kw: dict[str, Any] = {"surface": r.string((*base, "surface"), t["surface"])}
        if "symmetry" in t:
            kw["symmetry"] = r.string((*base, "symmetry"), t["symmetry"],
                                      ("symmetric", "antisymmetric"))
        out.append(construct(r.src, base, TrimControl, **kw))
    return tuple(out)


def _read_gaf(r: Reader, top: dict) -> GafSettings:
    g = r.table(("gaf",), top["gaf"])
    r.keys(("gaf",), g, ("reduced_frequencies", "mach", "reference_length", "density",
                         "n_modes", "damping"), required=("reduced_frequencies",))
    kw: dict[str, Any] = {"reduced_frequencies": tuple(r.numbers(
        ("gaf", "reduced_frequencies"), g["reduced_frequencies"], min_length=3))}
    if "mach" in g:
        kw["mach"] = r.number(("gaf", "mach"), g["mach"], minimum=0.0)
    if "reference_length" in g:
        kw["reference_length"] = r.number(("gaf", "reference_length"), g["reference_length"],
                                          positive=True, unit="m")
    if "density" in g:
        kw["density"] = r.number(("gaf", "density"), g["density"], positive=True,
                                 unit="kg/m^3")
    if "n_modes" in g:
        kw["n_modes"] = r.integer(("gaf", "n_modes"), g["n_modes"], minimum=1)
    if "damping" in g:
        kw["damping"] = r.number(("gaf", "damping"), g["damping"], minimum=0.0)
    return construct(r.src, ("gaf",), GafSettings, **kw)


def _read_rfa(r: Reader, top: dict) -> RfaSettings:
    if "rfa" not in top:
        return RfaSettings()
    t = r.table(("rfa",), top["rfa"])
    lags = ("flutter_lags", "roger_lags", "minimum_state_lags")
    r.keys(("rfa",), t, (*lags, "weight_floor"))
    kw: dict[str, Any] = {k: r.integer(("rfa", k), t[k], minimum=1) for k in lags if k in t}
    if "weight_floor" in t:
        kw["weight_floor"] = r.number(("rfa", "weight_floor"), t["weight_floor"], minimum=0.0)
    return construct(r.src, ("rfa",), RfaSettings, **kw)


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
