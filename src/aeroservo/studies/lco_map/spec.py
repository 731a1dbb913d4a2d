"""The map of a case file: the ``[map]`` table read and checked (:func:`read_map`), every key
with its line, through the case files' machinery (:mod:`aeroservo.io.toml`,
:func:`aeroservo.studies.case_file.case_from_source`). The schema is in
:mod:`aeroservo.studies.lco_map`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aeroservo._checks import MAX_DURATION
from aeroservo.errors import ModelError
from aeroservo.io.toml import KeyPath, Reader, TomlSource
from aeroservo.studies.lco_map.axes import MAX_CASES, Axis, axis_values
from aeroservo.studies.lco_map.harmonic_engine import (
    AERODYNAMICS,
    MAX_HARMONICS,
    HarmonicBalanceEngine,
)
from aeroservo.studies.lco_map.quantities import CASE_STATUS, Quantity
from aeroservo.studies.lco_map.simulation_engine import SimulationEngine

__all__ = ["ENGINES", "MapSpec", "read_map"]

#: the engines a ``[map] engine`` may name (each an engine class with a ``name``)
ENGINES: dict[str, type] = {SimulationEngine.name: SimulationEngine,
                            HarmonicBalanceEngine.name: HarmonicBalanceEngine}
#: the [map] keys of each engine (a key of an engine that is not selected is accepted and
#: has no effect); the engine's constructor field each sets
_ENGINE_KEYS: dict[str, dict[str, str]] = {
    SimulationEngine.name: {"duration_s": "duration", "time_step_s": "time_step",
                            "window_s": "window", "rtol": "rtol", "lco_signal": "lco_signal"},
    HarmonicBalanceEngine.name: {"harmonics": "harmonics", "aerodynamics": "aerodynamics"},
}
#: keys of an axis table
_AXIS_KEYS = ("start", "stop", "num", "values")
#: keys of the [map] table
_MAP_KEYS = ("engine", "duration_s", "time_step_s", "window_s", "rtol", "signals",
             "lco_signal", "harmonics", "aerodynamics", "axes")
_CONNER_KEYS = (*_MAP_KEYS, "reference_speed_mps", "fixed")


@dataclass(frozen=True)
class MapSpec:
    """A validated map: the target (a model at fixed inputs), the axes, the engines and the
    recorded signals.

    Attributes
    ----------
    path : the case file.
    target : :class:`~aeroservo.studies.lco_map.conner_target.ConnerTarget` or
        :class:`~aeroservo.studies.lco_map.aircraft_target.AircraftTarget`.
    axes : the swept inputs, in the order of the dataset's dimensions (the last varies
        fastest).
    engines : the engines run on every case (their quantities are prefixed by the engine's
        name when there are several).
    signals : the recorded signals (names of the target's outputs).
    inputs : the file's tables as read (metadata, not compared).
    """

    path: Path
    target: Any
    axes: tuple[Axis, ...]
    engines: tuple[Any, ...]
    signals: tuple[str, ...]
    inputs: dict = field(default_factory=dict, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def n_cases(self) -> int:
        return math.prod(self.shape)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.dim for a in self.axes)

    def prefix(self, engine: Any) -> str:
        return "" if len(self.engines) == 1 else engine.name.replace("-", "_") + "_"

    def quantities(self) -> tuple[Quantity, ...]:
        """Every scalar recorded per case: :data:`~aeroservo.studies.lco_map.quantities.
        CASE_STATUS`, then the engines' quantities."""
        import dataclasses

        out = [CASE_STATUS]
        units = self.target.signal_units
        for e in self.engines:
            p = self.prefix(e)
            out += [dataclasses.replace(q, name=p + q.name)
                    for q in e.quantities(self.signals, units)]
        return tuple(out)


def read_map(path: str | Path) -> MapSpec:
    """Read and validate the map of a case file (schema: :mod:`aeroservo.studies.lco_map`);
    errors name the key and its line."""
    src = TomlSource.read(path, "case file")
    r = Reader(src)
    top = r.table((), None)
    if "map" not in top:
        raise src.error((), "no [map] table (the axes and the engine of the map)")
    model = top.get("model")
    if isinstance(model, dict) and model.get("name") == "conner1997":
        return _read_conner(src, r, top)
    return _read_aircraft(src, r, top)


# ---------------------------------------------------------------------------------------

def _read_conner(src: TomlSource, r: Reader, top: dict) -> MapSpec:
    from aeroservo.models.conner import ConnerParameters, build_conner, default_parameters_path
    from aeroservo.studies.lco_map.conner_target import (
        CONNER_AERODYNAMICS,
        CONNER_AXES,
        CONNER_SIGNALS,
        ConnerTarget,
    )

    r.keys((), top, ("model", "map"), required=("model", "map"))
    m = r.table(("model",), top["model"])
    r.keys(("model",), m, ("name", "parameters"))
    if "parameters" in m:
        f = Path(r.string(("model", "parameters"), m["parameters"]))
        f = f if f.is_absolute() else src.path.parent / f
        if not f.is_file():
            raise src.error(("model", "parameters"), f"parameters file {str(f)!r} not found")
    else:
        f = default_parameters_path()
    try:
        params = ConnerParameters.from_toml(f)
    except ModelError as exc:
        raise src.error(("model", "parameters"), str(exc)) from None
    mp = r.table(("map",), top["map"])
    r.keys(("map",), mp, _CONNER_KEYS, required=("axes",))
    fixed: list[tuple[str, float]] = []
    if "fixed" in mp:
        fx = r.table(("map", "fixed"), mp["fixed"])
        r.keys(("map", "fixed"), fx, tuple(CONNER_AXES))
        for k, v in fx.items():
            x = r.number(("map", "fixed", k), v, unit=CONNER_AXES[k].unit)
            why = CONNER_AXES[k].check(x)
            if why is not None:
                raise src.error(("map", "fixed", k), why)
            fixed.append((k, x))
    axes = _axes(src, r, mp, CONNER_AXES)
    if "reference_speed_mps" in mp:
        u_f = r.number(("map", "reference_speed_mps"), mp["reference_speed_mps"],
                       positive=True, unit="m/s")
    else:  # the model's own: first flutter crossing of the connected section
        import numpy as np

        pts = [p for p in build_conner(params).flutter(np.linspace(2.0, 100.0, 99))
               if p.kind == "flutter"]
        if not pts:
            raise src.error(("map",), "the section has no flutter speed below 100 m/s: give "
                            "reference_speed_mps")
        u_f = float(pts[0].speed)
    target = ConnerTarget(parameters=params, reference_speed=u_f, fixed=tuple(fixed))
    try:
        target.check_axes(tuple(a.name for a in axes))
    except ModelError as exc:
        raise src.error(("map", "axes"), str(exc)) from None
    signals = _signals(src, r, mp, tuple(CONNER_SIGNALS), target.default_signals)
    engines = _engines(src, r, mp, signals, default_duration=None, target=target,
                       aerodynamics=CONNER_AERODYNAMICS)
    return MapSpec(path=src.path, target=target, axes=axes, engines=engines, signals=signals,
                   inputs=src.data)


def _read_aircraft(src: TomlSource, r: Reader, top: dict) -> MapSpec:
    from aeroservo.studies.case_file import case_from_source
    from aeroservo.studies.cases import _model_key
    from aeroservo.studies.lco_map.aircraft_target import (
        AIRCRAFT_AERODYNAMICS,
        AIRCRAFT_AXES,
        AircraftTarget,
    )
    from aeroservo.studies.lco_prediction import PERIODIC_SCENARIOS

    case = case_from_source(src, extra_tables=("map",))
    if len(case.speeds) != 1:
        raise src.error(("flight", "speeds"), "give one speed for a map (sweep the speed with "
                        "the axis flight.speed)")
    target = AircraftTarget(case=case, model_key=_model_key(case))
    mp = r.table(("map",), top["map"])
    r.keys(("map",), mp, _MAP_KEYS, required=("axes",))
    axes = _axes(src, r, mp, AIRCRAFT_AXES)
    try:
        target.check_axes(tuple(a.name for a in axes))
    except ModelError as exc:
        raise src.error(("map", "axes"), str(exc)) from None
    for a in axes:
        for v in a.values:
            try:
                target.check_value(a.name, v)
            except ModelError as exc:
                raise src.error(_axis_path(a.name, src, mp), str(exc)) from None
    signals = _signals(src, r, mp, target.available_signals(), target.default_signals)
    engines = _engines(src, r, mp, signals, default_duration=case.duration, target=target,
                       aerodynamics=AIRCRAFT_AERODYNAMICS)
    if any(e.name == HarmonicBalanceEngine.name for e in engines) and (
            case.scenario not in PERIODIC_SCENARIOS):
        what = "a command history" if case.scenario is None else f"scenario {case.scenario!r}"
        raise src.error(("map", "engine"), f"{HarmonicBalanceEngine.name!r} needs a periodic "
                        f"steady state, [simulation] scenario "
                        f"{' or '.join(map(repr, PERIODIC_SCENARIOS))}; the case has {what}")
    return MapSpec(path=src.path, target=target, axes=axes, engines=engines, signals=signals,
                   inputs=src.data)


def _axis_path(name: str, src: TomlSource, mp: dict) -> KeyPath:
    axes = mp.get("axes", {})
    if name in axes:
        return ("map", "axes", name)
    return ("map", "axes", *name.split("."))


def _axes(src: TomlSource, r: Reader, mp: dict, rules: Mapping) -> tuple[Axis, ...]:
    base: KeyPath = ("map", "axes")
    table = r.table(base, mp["axes"])
    found: list[tuple[str, KeyPath, dict]] = []

    def walk(prefix: tuple[str, ...], t: dict) -> None:
        for k, v in t.items():
            name = ".".join((*prefix, k))
            path = (*base, *prefix, k)
            is_axis = isinstance(v, dict) and bool(v) and set(v) <= set(_AXIS_KEYS)
            if is_axis or name in rules:
                found.append((name, path, v))
            elif isinstance(v, dict) and any(n.startswith(name + ".") for n in rules):
                walk((*prefix, k), v)
            else:
                raise src.error(path, f"unknown axis {name!r} (axes of this model: "
                                f"{', '.join(rules)})")

    walk((), table)
    if not found:
        raise src.error(base, "no axis (give at least one, e.g. "
                        f"{next(iter(rules))} = {{start = ..., stop = ..., num = ...}})")
    axes = []
    for name, path, v in found:
        if name not in rules:
            raise src.error(path, f"unknown axis {name!r} (axes of this model: "
                            f"{', '.join(rules)})")
        rule = rules[name]
        t = r.table(path, v)
        r.keys(path, t, _AXIS_KEYS)
        if "values" in t:
            if set(t) != {"values"}:
                raise src.error(path, "give either values = [...] or start, stop and num, "
                                "not both")
            vals = tuple(r.number((*path, "values"), x, unit=rule.unit)
                         for x in r.array((*path, "values"), t["values"]))
            if not vals:
                raise src.error((*path, "values"), "no values (an empty axis)")
        else:
            missing = [k for k in ("start", "stop", "num") if k not in t]
            if missing:
                raise src.error(path, f"missing {missing[0]!r} (give start, stop and num, or "
                                "values = [...])")
            a = r.number((*path, "start"), t["start"], unit=rule.unit)
            b = r.number((*path, "stop"), t["stop"], unit=rule.unit)
            n = r.integer((*path, "num"), t["num"], minimum=1)
            try:
                vals = axis_values(a, b, n)
            except ModelError as exc:
                raise src.error(path, str(exc)) from None
        try:
            axes.append(Axis(rule, vals))
        except ModelError as exc:
            raise src.error(path, str(exc).removeprefix(f"axis {name!r}: ")) from None
    total = math.prod(len(a) for a in axes)
    if total > MAX_CASES:
        raise src.error(base, f"{total} cases; the limit is {MAX_CASES}")
    return tuple(axes)


def _signals(src: TomlSource, r: Reader, mp: dict, available: tuple[str, ...],
             default: tuple[str, ...]) -> tuple[str, ...]:
    if "signals" not in mp:
        return tuple(s for s in default if s in available) or available[:1]
    sigs = r.strings(("map", "signals"), mp["signals"], min_length=1)
    for s in sigs:
        if s not in available:
            raise src.error(("map", "signals"), f"unknown signal {s!r}; available: "
                            f"{list(available)}")
    if len(set(sigs)) != len(sigs):
        raise src.error(("map", "signals"), "repeated signal")
    return tuple(sigs)


def _engines(src: TomlSource, r: Reader, mp: dict, signals: tuple[str, ...], *,
             default_duration: float | None, target: Any,
             aerodynamics: tuple[str, ...]) -> tuple[Any, ...]:
    """The engines of ``[map] engine`` with their keys (:data:`_ENGINE_KEYS`); every key is
    checked whichever engines are selected. ``aerodynamics``: what the target offers for
    ``[map] aerodynamics`` (its first the default)."""
    names: list[str]
    if "engine" not in mp:
        names = [SimulationEngine.name]
    elif isinstance(mp["engine"], list):
        names = r.strings(("map", "engine"), mp["engine"], min_length=1)
        for n in names:
            if n not in ENGINES:
                raise src.error(("map", "engine"), f"{n!r} is not one of {list(ENGINES)}")
        if len(set(names)) != len(names):
            raise src.error(("map", "engine"), "repeated engine")
    else:
        names = [r.string(("map", "engine"), mp["engine"], tuple(ENGINES))]
    kw: dict[str, Any] = {}
    if "duration_s" in mp:
        kw["duration"] = r.number(("map", "duration_s"), mp["duration_s"], positive=True,
                                  maximum=MAX_DURATION, unit="s")
    if "time_step_s" in mp:
        kw["time_step"] = r.number(("map", "time_step_s"), mp["time_step_s"], positive=True,
                                   unit="s")
        dur = kw.get("duration", default_duration)
        if dur is not None and kw["time_step"] > dur / 10.0:
            raise src.error(("map", "time_step_s"), f"{kw['time_step']:g} s is too coarse for "
                            f"a duration of {dur:g} s (need at most duration / 10)")
    if "window_s" in mp:
        w = r.array(("map", "window_s"), mp["window_s"], length=2)
        a = r.number(("map", "window_s"), w[0], minimum=0.0, unit="s")
        b = r.number(("map", "window_s"), w[1], minimum=0.0, unit="s")
        if not b > a:
            raise src.error(("map", "window_s"), f"expected [t_start, t_end] with t_end > "
                            f"t_start, got [{a:g}, {b:g}]")
        dur = kw.get("duration", default_duration)
        if dur is not None and b > dur:
            raise src.error(("map", "window_s"), f"ends at {b:g} s, after the duration "
                            f"{dur:g} s")
        kw["window"] = (a, b)
    if "rtol" in mp:
        kw["rtol"] = r.number(("map", "rtol"), mp["rtol"], positive=True, maximum=0.5)
    if "lco_signal" in mp:
        s = r.string(("map", "lco_signal"), mp["lco_signal"])
        if s not in signals:
            raise src.error(("map", "lco_signal"), f"{s!r} is not a recorded signal "
                            f"({list(signals)})")
        kw["lco_signal"] = s
    if "harmonics" in mp:
        kw["harmonics"] = r.integer(("map", "harmonics"), mp["harmonics"], minimum=1,
                                    maximum=MAX_HARMONICS)
    kw["aerodynamics"] = aerodynamics[0]
    if "aerodynamics" in mp:
        a = r.string(("map", "aerodynamics"), mp["aerodynamics"], AERODYNAMICS)
        if a not in aerodynamics:
            raise src.error(("map", "aerodynamics"), f"{a!r} is not offered by model "
                            f"{target.model} (one of {list(aerodynamics)}; default "
                            f"{aerodynamics[0]!r})")
        kw["aerodynamics"] = a
    out = []
    for n in names:
        own = {f: kw[f] for f in _ENGINE_KEYS[n].values() if f in kw}
        if n == HarmonicBalanceEngine.name:
            own["elements"] = tuple(target.freeplay_signals())
        try:
            out.append(ENGINES[n](**own))
        except ModelError as exc:
            raise src.error(("map",), str(exc)) from None
    return tuple(out)
