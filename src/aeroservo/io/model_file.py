"""Model files: the example UAV (or a user's variant of it) as a human-readable TOML file.

``aeroservo model write uav FILE.toml`` writes the built-in UAV; :func:`read_model_file` reads
such a file back into a :class:`~aeroservo.models.uav.UAV` usable by
:func:`~aeroservo.studies.flutter.uav_plants`, :func:`~aeroservo.studies.trim.uav_trim` and
the scenario engine. Every number of the analyses comes from the file: writing and reading
back gives the identical structural model (hence identical natural frequencies) and identical
aerodynamic panels, control surfaces and splines (hence identical GAF inputs).

Schema (SI units; the right half of a symmetric aircraft; items in the symmetry plane y = 0
carry full-aircraft properties and are halved by the half models)::

    format = "aeroservo-model"      # required marker
    version = 1
    name = "uav"

    [actuator]                      # the control-surface actuator (a scalar spring below)
    spring = "aileron_actuator"     # name of the [[spring]] that is the actuator
    k_nominal = 30.0                # N m/rad, connected actuator
    k_soft = 0.001                  # N m/rad, in its free-play zone (plant bases)
    fictitious_inertia = 100.0      # kg m^2, fictitious mass on its relative rotation

    [nodes_of]                      # named node lists the analyses refer to
    sensor = 106                    # roll-rate sensor (centre line, near the CG)
    wing_hinge = 209                # wing node of the actuator
    aileron_hinge = 303             # aileron node of the actuator
    stabilizer_root = 503
    wing = [104, 201, ...]          # wing elastic axis, root to tip
    aileron = [301, ...]            # aileron hinge line
    stabilizer = [...]
    fuselage = [...]                # nodes in the symmetry plane: fuselage ...
    fin = [...]                     # ... and vertical tail

    [[node]]      id = 101, xyz = [x, y, z]                     (m)
    [[section]]   name, EA (N), EI1, EI2 (N m^2, planes 1 and 2), GJ (N m^2),
                  mass_per_length (kg/m), torsional_inertia (kg m^2/m about the elastic
                  axis), mass_offset = [dx, dy, dz] (m, elastic axis to mass axis)
    [[beam]]      eid, nodes = [a, b], section (a [[section]] name), orientation = [x, y, z]
                  (plane-1 vector), name (optional)
    [[mass]]      eid, node, mass (kg), offset = [x, y, z] (m), inertia = 3x3 (kg m^2, about
                  its own CG, global axes), name (optional)
    [[spring]]    eid, dof1 = [node, component], stiffness, dof2 = [node, component]
                  (optional), name (optional)          components 1-6 = tx ty tz rx ry rz
    [[scalar_mass]]  eid, dof1, mass, dof2 (optional), name (optional)
    [[rigid_link]]   eid, independent, dependent = [nodes], components = "12346", name
    [[constraint]]   nodes = [...], components = "123456", name (optional)

    [aero]        reference_chord, reference_area, reference_span (m, m^2, m: full
                  aircraft), reference_length (m, the L of k = omega L / V)
    [[panel]]     name, root_le = [x, y, z], root_chord, tip_le, tip_chord (m),
                  span_divisions, chord_divisions (a count or the fractions 0 ... 1)
    [[control]]   name, panel, chord_start, span_range = [s0, s1], hinge (chord fractions)
    [[spline]]    name, kind = "beam" | "surface", panels = [...], nodes = [...],
                  control (optional), exclude_controls = [...], extrapolation (m),
                  max_distance (m, beam splines; omit for no limit)

The plants of the UAV family need control surfaces named ``aileron`` (with a hinge-moment
output, driven by the actuator) and ``stabilizer`` (the symmetric kinematic control).

Errors name the key and its line in the file (:class:`TomlSource`).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline
from aeroservo.errors import AeroservoError, ModelError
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

__all__ = ["FORMAT", "TomlSource", "dumps_model", "read_model_file", "write_model_file"]

FORMAT = "aeroservo-model"
VERSION = 1

Path_ = tuple[str | int, ...]

# ---------------------------------------------------------------------------------------
# TOML with line numbers
# ---------------------------------------------------------------------------------------

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _parse_key(text: str, pos: int) -> tuple[list[str], int] | None:
    """Parse a (dotted, possibly quoted) key at ``text[pos:]``; returns (parts, end)."""
    parts: list[str] = []
    n = len(text)
    while True:
        while pos < n and text[pos] in " \t":
            pos += 1
        if pos >= n:
            return None
        c = text[pos]
        if c in "\"'":
            end = text.find(c, pos + 1)
            while c == '"' and end > 0 and text[end - 1] == "\\":
                end = text.find(c, end + 1)
            if end < 0:
                return None
            raw = text[pos + 1:end]
            parts.append(raw if c == "'" else raw.encode().decode("unicode_escape"))
            pos = end + 1
        else:
            m = _BARE.match(text, pos)
            if not m:
                return None
            parts.append(m.group(0))
            pos = m.end()
        while pos < n and text[pos] in " \t":
            pos += 1
        if pos < n and text[pos] == ".":
            pos += 1
            continue
        return parts, pos


def _scan_value(text: str, pos: int, depth: int, in_str: str | None
                ) -> tuple[int, str | None, list[tuple[int, list[str]]]]:
    """Scan one line's value part from ``pos``: bracket depth and an open multi-line string
    at the end of the line, and the keys of inline tables met (position, parts)."""
    n = len(text)
    keys: list[tuple[int, list[str]]] = []
    expect_key = False
    while pos < n:
        if in_str is not None:
            end = text.find(in_str, pos)
            if in_str == '"""':
                while end > 0 and text[end - 1] == "\\":
                    end = text.find(in_str, end + 1)
            if end < 0:
                return depth, in_str, keys
            pos = end + len(in_str)
            in_str = None
            continue
        c = text[pos]
        if c == "#":
            break
        if text.startswith('"""', pos) or text.startswith("'''", pos):
            in_str = text[pos:pos + 3]
            pos += 3
            continue
        if c in "\"'":
            if expect_key:
                k = _parse_key(text, pos)
                if k is not None and k[1] < n and text[k[1]] == "=":
                    keys.append((pos, k[0]))
                    pos = k[1] + 1
                    expect_key = False
                    continue
            end = pos + 1
            while end < n and text[end] != c:
                end += 2 if (c == '"' and text[end] == "\\") else 1
            pos = end + 1
            continue
        if c in "[{":
            depth += 1
            expect_key = c == "{"
        elif c in "]}":
            depth -= 1
        elif c == ",":
            expect_key = _in_inline_table(text, pos)
        elif expect_key and c not in " \t":
            k = _parse_key(text, pos)
            if k is not None and k[1] < n and text[k[1]] == "=":
                keys.append((pos, k[0]))
                pos = k[1] + 1
                expect_key = False
                continue
            expect_key = False
        pos += 1
    return depth, in_str, keys


def _in_inline_table(text: str, pos: int) -> bool:
    """Whether the innermost open bracket before ``pos`` on this line is a ``{``."""
    level = 0
    for c in reversed(text[:pos]):
        if c in "]}":
            level += 1
        elif c in "[{":
            if level == 0:
                return c == "{"
            level -= 1
    return False


def key_lines(text: str) -> dict[Path_, int]:
    """Line (1-based) of every table header and key of a TOML document, by key path.

    Paths are tuples of keys; elements of arrays of tables (``[[name]]``) are numbered from
    0, e.g. ``("node", 3, "xyz")``. Keys of inline tables get the line where they appear
    (``{a = 1,\\n b = 2}`` across lines too). Multi-line arrays and strings are skipped."""
    out: dict[Path_, int] = {}
    counters: dict[Path_, int] = {}
    table: Path_ = ()
    depth = 0
    in_str: str | None = None
    inline_stack: list[Path_] = []  # paths of the open inline tables / arrays, by depth
    for lineno, line in enumerate(text.splitlines(), start=1):
        pos = 0
        if depth == 0 and in_str is None:
            stripped = line.strip()
            if not stripped or stripped.startswith("#"):
                continue
            if stripped.startswith("[["):
                k = _parse_key(stripped, 2)
                if k is not None:
                    base = tuple(_resolve(k[0], counters, table_header=True))
                    i = counters.get(base, -1) + 1
                    counters[base] = i
                    table = (*base, i)
                    out.setdefault(base, lineno)
                    out[table] = lineno
                continue
            if stripped.startswith("["):
                k = _parse_key(stripped, 1)
                if k is not None:
                    table = tuple(_resolve(k[0], counters, table_header=True))
                    out[table] = lineno
                continue
            k = _parse_key(line, 0)
            if k is None or k[1] >= len(line) or line[k[1]] != "=":
                continue
            path = (*table, *k[0])
            out.setdefault(path, lineno)
            inline_stack = [path]
            pos = k[1] + 1
        depth, in_str, keys = _scan_value(line, pos, depth, in_str)
        for _, parts in keys:
            base = inline_stack[-1] if inline_stack else table
            out.setdefault((*base, *parts), lineno)
        if depth == 0 and in_str is None:
            inline_stack = []
    return out


def _resolve(parts: Sequence[str], counters: dict[Path_, int], *, table_header: bool
             ) -> list[str | int]:
    """A header's path with the current element of any array of tables it passes through
    (``[[a]]`` then ``[a.b]`` means a[-1].b)."""
    out: list[str | int] = []
    for p in parts:
        out.append(p)
        key = tuple(out)
        if key in counters and (len(out) < len(parts) or not table_header):
            out.append(counters[key])
    return out


@dataclass(frozen=True)
class TomlSource:
    """A parsed TOML file with the line of every key, for error messages that point there."""

    path: Path
    text: str
    data: dict
    lines: dict

    @classmethod
    def read(cls, path: str | Path, what: str) -> TomlSource:
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ModelError(f"{what} {p}: cannot read: {exc}") from exc
        return cls.parse(text, p, what)

    @classmethod
    def parse(cls, text: str, path: str | Path, what: str) -> TomlSource:
        p = Path(path)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ModelError(f"{what} {p}: invalid TOML: {exc}") from exc
        return cls(p, text, data, key_lines(text))

    def line(self, path: Path_) -> int | None:
        """Line of ``path`` or of its longest prefix that has one."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return None

    def _resolve_value(self, path: Path_) -> tuple[int, object]:
        """How many leading parts of ``path`` name tables (or elements of arrays of tables),
        and the value of the whole path (None when absent)."""
        cur: object = self.data
        table_end = 0
        for j, p in enumerate(path):
            try:
                cur = cur[p]  # type: ignore[index]
            except (KeyError, IndexError, TypeError):
                return table_end, None
            if isinstance(cur, dict) and j < len(path) - 1:
                table_end = j + 1
        return table_end, cur

    def name(self, path: Path_) -> str:
        """``[table] key``, ``[[panel]] #3 tip_le`` style name of a key path."""
        parts = list(path)
        if not parts:
            return "(top level)"
        end, value = self._resolve_value(path)
        if isinstance(value, dict):
            end = len(parts)
        table, rest = parts[:end], parts[end:]
        label = ""
        if not table and isinstance(value, list) and value and \
                all(isinstance(v, dict) for v in value):
            return f"[[{'.'.join(str(p) for p in parts)}]]"
        if table:
            if isinstance(table[-1], int):
                label = (f"[[{'.'.join(str(p) for p in table[:-1])}]] #{table[-1] + 1}")
            else:
                label = f"[{'.'.join(str(p) for p in table)}]"
        key = ".".join(str(p) if not isinstance(p, int) else f"#{p + 1}" for p in rest)
        return f"{label} {key}".strip()

    def error(self, path: Path_, message: str) -> ModelError:
        line = self.line(path)
        at = f"line {line}" if line is not None else "top level"
        return ModelError(f"{self.path}: {at}: {self.name(path)}: {message}")


# ------------------------------------------------------------------- typed getters
def _isnum(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


class Reader:
    """Typed access to a :class:`TomlSource` with key/line errors."""

    def __init__(self, src: TomlSource) -> None:
        self.src = src

    def table(self, path: Path_, value: object = None) -> dict:
        v = self.src.data if not path else value
        if not isinstance(v, dict):
            raise self.src.error(path, f"expected a table, got {type(v).__name__}")
        return v

    def keys(self, path: Path_, table: dict, allowed: Iterable[str],
             required: Iterable[str] = ()) -> None:
        allowed = list(allowed)
        for k in table:
            if k not in allowed:
                raise self.src.error((*path, k), f"unknown key (allowed here: "
                                     f"{', '.join(allowed)})")
        for k in required:
            if k not in table:
                where = self.src.line(path)
                raise ModelError(f"{self.src.path}: "
                                 f"{'line ' + str(where) if where else 'top level'}: "
                                 f"{self.src.name(path) if path else '(top level)'}: missing "
                                 f"required key {k!r}")

    def number(self, path: Path_, v: object, *, minimum: float | None = None,
               positive: bool = False, unit: str = "") -> float:
        if not _isnum(v):
            raise self.src.error(path, f"expected a number{unit and ' (' + unit + ')'}, got "
                                 f"{_show(v)}")
        x = float(v)  # type: ignore[arg-type]
        if not math.isfinite(x):
            raise self.src.error(path, f"must be finite, got {x}")
        if positive and x <= 0.0:
            raise self.src.error(path, f"must be positive{unit and ' (' + unit + ')'}, got {x:g}")
        if minimum is not None and x < minimum:
            raise self.src.error(path, f"must be >= {minimum:g}{unit and ' ' + unit}, got {x:g}")
        return x

    def integer(self, path: Path_, v: object, *, minimum: int | None = None) -> int:
        if not isinstance(v, int) or isinstance(v, bool):
            raise self.src.error(path, f"expected an integer, got {_show(v)}")
        if minimum is not None and v < minimum:
            raise self.src.error(path, f"must be >= {minimum}, got {v}")
        return v

    def string(self, path: Path_, v: object, choices: Sequence[str] | None = None) -> str:
        if not isinstance(v, str):
            raise self.src.error(path, f"expected a string, got {_show(v)}")
        if choices is not None and v not in choices:
            raise self.src.error(path, f"{v!r} is not one of {list(choices)}")
        return v

    def boolean(self, path: Path_, v: object) -> bool:
        if not isinstance(v, bool):
            raise self.src.error(path, f"expected true or false, got {_show(v)}")
        return v

    def array(self, path: Path_, v: object, *, length: int | None = None,
              min_length: int = 0) -> list:
        if not isinstance(v, list):
            raise self.src.error(path, f"expected an array, got {_show(v)}")
        if length is not None and len(v) != length:
            raise self.src.error(path, f"expected {length} values, got {len(v)}")
        if len(v) < min_length:
            raise self.src.error(path, f"expected at least {min_length} values, got {len(v)}")
        return v

    def numbers(self, path: Path_, v: object, **kw: Any) -> list[float]:
        return [self.number(path, x) for x in self.array(path, v, **kw)]

    def integers(self, path: Path_, v: object, **kw: Any) -> list[int]:
        return [self.integer(path, x) for x in self.array(path, v, **kw)]

    def strings(self, path: Path_, v: object, **kw: Any) -> list[str]:
        return [self.string(path, x) for x in self.array(path, v, **kw)]

    def tables(self, path: Path_, v: object) -> list[dict]:
        if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
            raise self.src.error(path, f"expected an array of tables ([[{path[-1]}]]), got "
                                 f"{_show(v)}")
        return v


def _show(v: object) -> str:
    kind = {bool: "boolean", int: "integer", float: "number", str: "string", list: "array",
            dict: "table"}.get(type(v), type(v).__name__)
    text = repr(v)
    return f"{kind} {text if len(text) <= 40 else text[:37] + '...'}"


# ---------------------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------------------

def _f(x: float) -> str:
    """Exact TOML float (Python's repr round-trips)."""
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    r = repr(x)
    return r if ("." in r or "e" in r or "n" in r) else r + ".0"


def _s(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _v3(v: Sequence[float]) -> str:
    return "[" + ", ".join(_f(x) for x in v) + "]"


def _ints(v: Iterable[int]) -> str:
    return "[" + ", ".join(str(int(x)) for x in v) + "]"


def _divisions(v: tuple[float, ...]) -> str:
    n = len(v) - 1
    if np.array_equal(np.array(v), np.linspace(0.0, 1.0, n + 1)):
        return str(n)
    return "[" + ", ".join(_f(x) for x in v) + "]"


def _section_names(beams: Sequence[Beam]) -> dict[int, str]:
    """A name per distinct section (by identity of properties), from the beams' names."""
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


def dumps_model(uav) -> str:
    """The model file text of a :class:`~aeroservo.models.uav.UAV` (see the module notes)."""
    d: StructuralModel = uav.definition
    p = uav.params
    L: list[str] = []
    add = L.append
    add("# aeroservo model file (TOML). SI units: m, kg, s, N, rad; body axes x aft, y right,")
    add("# z up. The right half of a symmetric aircraft: items in the plane y = 0 carry")
    add("# full-aircraft properties (the half models halve them). Components 1-6 = tx ty tz")
    add("# rx ry rz. Schema: aeroservo.io.model_file (python -m pydoc).")
    add(f"format = {_s(FORMAT)}")
    add(f"version = {VERSION}")
    add(f"name = {_s(d.name)}")
    add("")
    add("# the control-surface actuator: a [[spring]] below, and its stiffnesses")
    add("[actuator]")
    add(f"spring = {_s(uav.actuator)}  # name of the actuator's [[spring]]")
    add(f"k_nominal = {_f(p.k_nominal)}  # N m/rad, connected actuator")
    add(f"k_soft = {_f(p.k_soft)}  # N m/rad, in its free-play zone (the plant bases)")
    add(f"fictitious_inertia = {_f(p.fictitious_inertia)}  # kg m^2, on its relative rotation")
    add("")
    add("# node lists the analyses refer to")
    add("[nodes_of]")
    add(f"sensor = {uav.sensor_node}  # roll-rate sensor")
    add(f"wing_hinge = {uav.wing_hinge_node}  # wing node of the actuator")
    add(f"aileron_hinge = {uav.aileron_hinge_node}  # aileron node of the actuator")
    add(f"stabilizer_root = {uav.stabilizer_root_node}")
    add(f"wing = {_ints(uav.wing_nodes)}")
    add(f"aileron = {_ints(uav.aileron_nodes)}")
    add(f"stabilizer = {_ints(uav.stabilizer_nodes)}")
    add(f"fuselage = {_ints(uav.fuselage_nodes)}  # symmetry-plane nodes")
    add(f"fin = {_ints(uav.fin_nodes)}  # symmetry-plane nodes")
    add("")
    add("# ---- structure ----------------------------------------------------------------")
    add("# nodes: id, xyz (m)")
    for n in d.nodes:
        add("[[node]]")
        add(f"id = {n.id}")
        add(f"xyz = {_v3(n.xyz)}")
    add("")
    add("# beam sections: EA (N), EI1 (plane 1, N m^2), EI2 (plane 2), GJ (N m^2),")
    add("# mass_per_length (kg/m), torsional_inertia (kg m^2/m about the elastic axis),")
    add("# mass_offset (m, from the elastic axis to the mass axis)")
    sec_names = _section_names(d.beams)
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
    add("")
    add("# beams: eid, nodes (A, B), section name, orientation (plane-1 vector, global)")
    for b in d.beams:
        add("[[beam]]")
        add(f"eid = {b.eid}")
        add(f"nodes = {_ints(b.nodes)}")
        add(f"section = {_s(sec_names[b.eid])}")
        add(f"orientation = {_v3(b.orientation)}")
        if b.name is not None:
            add(f"name = {_s(b.name)}")
    add("")
    add("# concentrated masses: mass (kg), offset (m) of its CG from the node, inertia")
    add("# (kg m^2, about its own CG, global axes)")
    for m in d.masses:
        add("[[mass]]")
        add(f"eid = {m.eid}")
        add(f"node = {m.node}")
        add(f"mass = {_f(m.mass)}")
        add(f"offset = {_v3(m.offset)}")
        add("inertia = [" + ", ".join(_v3(r) for r in m.inertia) + "]")
        if m.name is not None:
            add(f"name = {_s(m.name)}")
    add("")
    add("# scalar springs: dof = [node, component], stiffness (N/m or N m/rad); with dof2 the")
    add("# spring acts on the relative motion dof1 - dof2")
    for sp_ in d.springs:
        _scalar_element(add, "spring", sp_, "stiffness", sp_.stiffness)
    for sm in d.scalar_masses:
        _scalar_element(add, "scalar_mass", sm, "mass", sm.mass)
    add("")
    add("# rigid links (RBE2): the components of the dependent nodes follow the independent")
    add("# node; leaving out a rotation makes a hinge ('12346': free rotation about y)")
    for r in d.rigid_links:
        add("[[rigid_link]]")
        add(f"eid = {r.eid}")
        add(f"independent = {r.independent}")
        add(f"dependent = {_ints(r.dependent)}")
        add(f"components = {_s(''.join(str(c) for c in r.components))}")
        if r.name is not None:
            add(f"name = {_s(r.name)}")
    for c in d.constraints:
        add("[[constraint]]")
        add(f"nodes = {_ints(c.nodes)}")
        add(f"components = {_s(''.join(str(x) for x in c.components))}")
        if c.name is not None:
            add(f"name = {_s(c.name)}")
    a: AeroModel = uav.aero
    add("")
    add("# ---- aerodynamics (right half and the plane y = 0) -------------------------------")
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
    for s in uav.splines:
        add("[[spline]]")
        add(f"name = {_s(s.name)}")
        add(f"kind = {_s('beam' if isinstance(s, BeamSpline) else 'surface')}")
        add("panels = [" + ", ".join(_s(x) for x in s.panels) + "]")
        add(f"nodes = {_ints(s.nodes)}")
        if s.control is not None:
            add(f"control = {_s(s.control)}")
        if s.exclude_controls:
            add("exclude_controls = [" + ", ".join(_s(x) for x in s.exclude_controls) + "]")
        if isinstance(s, BeamSpline):
            add(f"extrapolation = {_f(s.extrapolation)}")
            if math.isfinite(s.max_distance):
                add(f"max_distance = {_f(s.max_distance)}")
    return "\n".join(L) + "\n"


def write_model_file(uav, path: str | Path) -> Path:
    """Write ``uav`` to ``path`` atomically (temporary file, then rename)."""
    from aeroservo.studies.cases import write_text_atomic

    text = dumps_model(uav)
    p = Path(path)
    write_text_atomic(p, text)
    return p


# ---------------------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------------------

_TOP = ("format", "version", "name", "actuator", "nodes_of", "node", "section", "beam", "mass",
        "spring", "scalar_mass", "rigid_link", "constraint", "aero", "panel", "control",
        "spline")
_NODES_OF = ("sensor", "wing_hinge", "aileron_hinge", "stabilizer_root", "wing", "aileron",
             "stabilizer", "fuselage", "fin")


def read_model_file(path: str | Path):
    """Read a model file into a :class:`~aeroservo.models.uav.UAV` (module notes).

    The returned object's ``params`` is a :class:`~aeroservo.models.uav.UAVParameters`
    carrying the file's actuator stiffnesses and fictitious inertia (the only parameters the
    analyses use once the model is built; its geometric fields are the defaults and describe
    nothing: the geometry is the file's)."""
    src = TomlSource.read(path, "model file")
    try:
        return _read(Reader(src))
    except ModelError:
        raise
    except AeroservoError as exc:  # pragma: no cover - all errors are ModelError today
        raise ModelError(f"{src.path}: {exc}") from exc


def _read(r: Reader):
    from aeroservo.models.uav import UAV, UAVParameters

    src = r.src
    top = r.table((), None)
    r.keys((), top, _TOP, required=("format", "actuator", "nodes_of", "node", "aero",
                                     "panel", "spline"))
    fmt = r.string(("format",), top["format"])
    if fmt != FORMAT:
        raise src.error(("format",), f"expected {FORMAT!r}, got {fmt!r}")
    version = r.integer(("version",), top.get("version", VERSION))
    if version != VERSION:
        raise src.error(("version",), f"unsupported version {version} (this aeroservo reads "
                        f"{VERSION})")
    name = r.string(("name",), top.get("name", "model"))

    # ---- structure
    nodes = []
    for i, t in enumerate(r.tables(("node",), top["node"])):
        base: Path_ = ("node", i)
        r.keys(base, t, ("id", "xyz"), required=("id", "xyz"))
        nodes.append(_make(src, base, Node, r.integer((*base, "id"), t["id"], minimum=1),
                           r.numbers((*base, "xyz"), t["xyz"], length=3)))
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
        sections[nm] = _make(src, base, BeamSection, mass_offset=tuple(off), **vals)
    beams = []
    for i, t in enumerate(r.tables(("beam",), top.get("beam", []))):
        base = ("beam", i)
        r.keys(base, t, ("eid", "nodes", "section", "orientation", "name"),
               required=("eid", "nodes", "section", "orientation"))
        sec = r.string((*base, "section"), t["section"])
        if sec not in sections:
            raise src.error((*base, "section"), f"unknown section {sec!r} (defined: "
                            f"{sorted(sections)})")
        beams.append(_make(src, base, Beam, r.integer((*base, "eid"), t["eid"]),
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
        inertia = t.get("inertia", [0.0, 0.0, 0.0])
        rows = r.array((*base, "inertia"), inertia)
        if rows and all(isinstance(x, list) for x in rows):
            tensor = [r.numbers((*base, "inertia"), x, length=3) for x in rows]
        else:
            tensor = r.numbers((*base, "inertia"), rows, length=3)
        masses.append(_make(src, base, ConcentratedMass, r.integer((*base, "eid"), t["eid"]),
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
            out.append(_make(src, base, cls, r.integer((*base, "eid"), t["eid"]),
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
        links.append(_make(src, base, RigidLink, r.integer((*base, "eid"), t["eid"]),
                           r.integer((*base, "independent"), t["independent"]),
                           tuple(r.integers((*base, "dependent"), t["dependent"],
                                            min_length=1)),
                           _components(r, (*base, "components"), t.get("components",
                                                                        "123456")),
                           _opt_name(r, base, t)))
    cons = []
    for i, t in enumerate(r.tables(("constraint",), top.get("constraint", []))):
        base = ("constraint", i)
        r.keys(base, t, ("nodes", "components", "name"), required=("nodes", "components"))
        cons.append(_make(src, base, Constraint,
                          tuple(r.integers((*base, "nodes"), t["nodes"], min_length=1)),
                          _components(r, (*base, "components"), t["components"]),
                          _opt_name(r, base, t)))
    try:
        definition = StructuralModel(nodes=tuple(nodes), beams=tuple(beams),
                                     masses=tuple(masses), springs=tuple(springs),
                                     scalar_masses=tuple(smasses), rigid_links=tuple(links),
                                     constraints=tuple(cons), name=name)
    except ModelError as exc:
        raise _locate_item(src, top, str(exc)) from None

    from aeroservo.models.uav import FICTITIOUS_MASS

    reserved = 5001  # eid of the fictitious mass that UAV.fm_basis adds
    for table in ("beam", "mass", "spring", "scalar_mass", "rigid_link"):
        for i, t in enumerate(top.get(table, [])):
            if t.get("eid") == reserved:
                raise src.error((table, i, "eid"), f"element id {reserved} is reserved for "
                                "the fictitious mass on the actuator (UAV.fm_basis)")
            if t.get("name") == FICTITIOUS_MASS:
                raise src.error((table, i, "name"), f"name {FICTITIOUS_MASS!r} is reserved "
                                "for the fictitious mass on the actuator")

    # ---- actuator and node lists
    act = r.table(("actuator",), top["actuator"])
    r.keys(("actuator",), act, ("spring", "k_nominal", "k_soft", "fictitious_inertia"),
           required=("spring", "k_nominal", "k_soft", "fictitious_inertia"))
    spring_name = r.string(("actuator", "spring"), act["spring"])
    try:
        spring = definition.spring(spring_name)
    except ModelError as exc:
        raise src.error(("actuator", "spring"), str(exc)) from None
    if spring.dof2 is None:
        raise src.error(("actuator", "spring"), f"spring {spring_name!r} must act between two "
                        "DOFs (surface and wing rotations)")
    units = {"k_nominal": "N m/rad", "k_soft": "N m/rad", "fictitious_inertia": "kg m^2"}
    k_vals = {k: r.number(("actuator", k), act[k], positive=True, unit=u)
              for k, u in units.items()}
    no = r.table(("nodes_of",), top["nodes_of"])
    r.keys(("nodes_of",), no, _NODES_OF, required=_NODES_OF)
    ids = {n.id for n in nodes}

    def node_ref(key: str) -> int:
        v = r.integer(("nodes_of", key), no[key])
        if v not in ids:
            raise src.error(("nodes_of", key), f"unknown node {v}")
        return v

    def node_list(key: str) -> tuple[int, ...]:
        vs = r.integers(("nodes_of", key), no[key])
        bad = [v for v in vs if v not in ids]
        if bad:
            raise src.error(("nodes_of", key), f"unknown node(s) {bad}")
        return tuple(vs)

    # ---- aero
    aero = _read_aero(r, top)
    splines = _read_splines(r, top, aero, ids)
    params = UAVParameters(**k_vals)
    uav = UAV(params=params, definition=definition, actuator=spring_name,
              sensor_node=node_ref("sensor"), wing_hinge_node=node_ref("wing_hinge"),
              aileron_hinge_node=node_ref("aileron_hinge"),
              stabilizer_root_node=node_ref("stabilizer_root"),
              wing_nodes=node_list("wing"), aileron_nodes=node_list("aileron"),
              stabilizer_nodes=node_list("stabilizer"), fuselage_nodes=node_list("fuselage"),
              fin_nodes=node_list("fin"), aero=aero, splines=splines)
    return uav


def _make(src: TomlSource, path: Path_, cls, *args: Any, **kw: Any):
    """``cls(*args, **kw)`` with its errors located at the key of table ``path`` that the
    message names (else at the table)."""
    try:
        return cls(*args, **kw)
    except (ModelError, TypeError, ValueError) as exc:
        msg = str(exc) if isinstance(exc, ModelError) else f"invalid {cls.__name__}: {exc}"
        _, table = src._resolve_value(path)
        if isinstance(table, dict):
            for key in sorted(table, key=len, reverse=True):
                if re.search(rf"\b{re.escape(key)}\b", msg):
                    raise src.error((*path, key), msg) from None
        raise src.error(path, msg) from None


_ITEM_RE = re.compile(r"(beam|concentrated mass|scalar spring|scalar mass|rigid link) (\d+)")
_KIND_TABLE = {"beam": "beam", "concentrated mass": "mass", "scalar spring": "spring",
               "scalar mass": "scalar_mass", "rigid link": "rigid_link"}


def _locate_item(src: TomlSource, top: dict, message: str) -> ModelError:
    """A whole-model error (unknown node, duplicate id) located at the item it names."""
    m = _ITEM_RE.search(message)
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
    m = re.search(r"constraint", message)
    if m and top.get("constraint"):
        return src.error(("constraint", 0), message)
    return ModelError(f"{src.path}: {message}")


def _flat_ints(v: object) -> list[int]:
    if isinstance(v, bool):
        return []
    if isinstance(v, int):
        return [v]
    if isinstance(v, list):
        return [x for item in v for x in _flat_ints(item)]
    return []


def _opt_name(r: Reader, base: Path_, t: dict) -> str | None:
    return r.string((*base, "name"), t["name"]) if "name" in t else None


def _dof(r: Reader, path: Path_, v: object) -> Dof:
    node, comp = r.integers(path, v, length=2)
    if not 1 <= comp <= 6:
        raise r.src.error(path, f"component {comp} out of range (1-6 = tx ty tz rx ry rz)")
    return Dof(node, comp)


def _components(r: Reader, path: Path_, v: object) -> str:
    if isinstance(v, int) and not isinstance(v, bool):
        v = str(v)
    s = r.string(path, v)
    if not s.isdigit() or any(c not in "123456" for c in s) or len(set(s)) != len(s):
        raise r.src.error(path, f"components {s!r}: expected distinct digits 1-6, e.g. "
                          "'123456'")
    return s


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
        base: Path_ = ("panel", i)
        keys = ("name", "root_le", "root_chord", "tip_le", "tip_chord", "span_divisions",
                "chord_divisions")
        r.keys(base, t, keys, required=keys)

        def div(k: str, t: dict = t, base: Path_ = base) -> int | tuple[float, ...]:
            v = t[k]
            if isinstance(v, int) and not isinstance(v, bool):
                return r.integer((*base, k), v, minimum=1)
            return tuple(r.numbers((*base, k), v, min_length=2))

        panels.append(_make(src, base, MacroPanel, r.string((*base, "name"), t["name"]),
                            tuple(r.numbers((*base, "root_le"), t["root_le"], length=3)),
                            r.number((*base, "root_chord"), t["root_chord"]),
                            tuple(r.numbers((*base, "tip_le"), t["tip_le"], length=3)),
                            r.number((*base, "tip_chord"), t["tip_chord"]),
                            div("span_divisions"), div("chord_divisions")))
    controls = []
    for i, t in enumerate(r.tables(("control",), top.get("control", []))):
        base = ("control", i)
        r.keys(base, t, ("name", "panel", "chord_start", "span_range", "hinge"),
               required=("name", "panel", "chord_start"))
        controls.append(_make(src, base, ControlSurface, r.string((*base, "name"), t["name"]),
                              r.string((*base, "panel"), t["panel"]),
                              r.number((*base, "chord_start"), t["chord_start"]),
                              tuple(r.numbers((*base, "span_range"),
                                              t.get("span_range", [0.0, 1.0]), length=2)),
                              r.number((*base, "hinge"), t["hinge"]) if "hinge" in t
                              else None))
    names = [c.name for c in controls]
    for required in ("aileron", "stabilizer"):
        if required not in names:
            raise src.error(("control",), f"the UAV-family plants need a control surface "
                            f"named {required!r} (have {names})")
    panel_names = [p.name for p in panels]
    for i, c in enumerate(controls):
        if c.panel not in panel_names:
            raise src.error(("control", i, "panel"), f"unknown panel {c.panel!r} (panels: "
                            f"{panel_names})")
    try:
        return AeroModel(panels=tuple(panels), controls=tuple(controls),
                         name=r.string(("aero", "name"), at.get("name", "aero")), **vals)
    except ModelError as exc:
        raise src.error(("aero",), str(exc)) from None


def _read_splines(r: Reader, top: dict, aero: AeroModel, ids: set[int]
                  ) -> tuple[BeamSpline | SurfaceSpline, ...]:
    src = r.src
    out: list[BeamSpline | SurfaceSpline] = []
    panel_names = [p.name for p in aero.panels]
    control_names = [c.name for c in aero.controls]
    for i, t in enumerate(r.tables(("spline",), top["spline"])):
        base: Path_ = ("spline", i)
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
        out.append(_make(src, base, cls, r.string((*base, "name"), t["name"]), tuple(panels),
                         tuple(nodes), control, excl, **kw))
    return tuple(out)


def _scalar_element(add, table: str, el, key: str, value: float) -> None:
    """Lines of one [[spring]] or [[scalar_mass]] table (the same layout, the value's key
    differs)."""
    add(f"[[{table}]]")
    add(f"eid = {el.eid}")
    add(f"dof1 = [{el.dof1.node}, {el.dof1.component}]")
    if el.dof2 is not None:
        add(f"dof2 = [{el.dof2.node}, {el.dof2.component}]")
    add(f"{key} = {_f(value)}")
    if el.name is not None:
        add(f"name = {_s(el.name)}")
