"""Writing an :class:`~aeroservo.ase.aircraft.Aircraft` as a model file (format version 2;
the schema and the reader: :mod:`aeroservo.io.model_file`)."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from aeroservo.aero.geometry import AeroModel
from aeroservo.aero.spline import BeamSpline
from aeroservo.ase.aircraft import (
    Aircraft,
)
from aeroservo.errors import ModelError
from aeroservo.io.atomic import write_text_atomic
from aeroservo.io.toml import (
    toml_float,
    toml_string,
)
from aeroservo.structure.model import (
    Beam,
    BeamSection,
    Dof,
    StructuralModel,
)

__all__ = ["FORMAT", "VERSION", "dumps_model", "write_model_file"]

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
    if d.axis is not None:
        return f"[{d.node}, {d.component}, {_v3(d.axis)}]"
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
    if ac.load_stations:
        add("")
        add("# load stations: cuts just outboard of node on the side of toward (shear, bending,")
        add("# torsion outputs <name>_<quantity>_<md|sf>_<right|left>)")
    for st in ac.load_stations or ():
        add("[[load_station]]")
        add(f"name = {_s(st.name)}")
        add(f"node = {st.node}")
        add(f"toward = {st.toward}")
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
