"""Reading the aerodynamic and aircraft tables of a model file (panels, control surfaces,
splines, actuators, sensors, trim controls, GAF and RFA settings): part of
:func:`aeroservo.io.model_file.read_model_file`, whose docstring gives the schema."""

from __future__ import annotations

import re
from typing import Any

from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline
from aeroservo.ase.aircraft import (
    Actuator,
    GafSettings,
    RfaSettings,
    Sensor,
    TrimControl,
)
from aeroservo.ase.loads import LoadStation
from aeroservo.errors import ModelError
from aeroservo.io.toml import KeyPath, Reader, TomlSource, construct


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


def _read_load_stations(r: Reader, top: dict, ids: set[int]
                        ) -> tuple[LoadStation, ...] | None:
    """The declared load stations, or None (the default rule) when there is none; each is
    checked as a cut of the structure when the aircraft is built (errors name the station)."""
    if "load_station" not in top:
        return None
    out = []
    names: set[str] = set()
    for i, t in enumerate(r.tables(("load_station",), top["load_station"])):
        base: KeyPath = ("load_station", i)
        r.keys(base, t, ("name", "node", "toward"), required=("name", "node", "toward"))
        kw: dict[str, Any] = {"name": r.string((*base, "name"), t["name"])}
        for k in ("node", "toward"):
            kw[k] = r.integer((*base, k), t[k])
            if kw[k] not in ids:
                raise r.src.error((*base, k), f"node {kw[k]} is not a [[node]] of the model")
        if kw["name"] in names:
            raise r.src.error((*base, "name"), f"duplicate load station name {kw['name']!r}")
        names.add(kw["name"])
        out.append(construct(r.src, base, LoadStation, **kw))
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
