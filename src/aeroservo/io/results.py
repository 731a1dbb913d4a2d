"""The results file of a study: an :class:`xarray.Dataset` written as netCDF (``results.nc``).

The file is netCDF3 (classic format, xarray's built-in scipy engine), so that
``xarray.open_dataset("results.nc")`` reopens it on any machine with xarray and scipy, without
aeroservo. Layout (every variable has a ``units`` attribute, SI units, angles in rad unless
the name says ``_deg``):

* time histories, one group of variables per scenario ``S`` (``-`` in names becomes ``_``):
  coordinate ``time_S`` (s) and variables ``S__OUTPUT`` on it (e.g.
  ``roll_maneuver__delta_s_right``), with attributes ``scenario``, ``output``, ``units``;
* root loci: coordinate ``speed`` (m/s, the requested speeds of the sweep; speeds inserted by
  the adaptive tracking are left out) and, per configuration ``C`` (e.g.
  ``antisymmetric_connected``), ``locus_C_real`` and ``locus_C_imag`` (1/s) on
  ``(speed, branch_C)`` and ``locus_C_structural`` (1 for branches that start at an elastic
  mode, 0 for aerodynamic lag roots);
* flutter and divergence points on dimension ``flutter_point``;
* modal frequencies of the Table-1 comparison: ``modal_frequency`` (Hz) on
  ``(symmetry, basis, mode)``;
* trim: scalars ``trim_*`` and per-actuator ``trim_*`` on dimension ``actuator``;
* LCO summary on dimension ``lco`` (amplitude in deg, frequency in Hz).

Global attributes record the inputs (speed, gap, aileron command, density, model, RFA methods)
and the aeroservo version and date; the data variables hold no timestamps, so two runs with the
same inputs give the same data.

Writing is atomic (:func:`write_dataset`): a temporary file in the target's directory, flushed
and fsynced, then :func:`os.replace`; an interrupted or failed write leaves the previous file
(or none) and no temporary file.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aeroservo.ase.loads import QUANTITIES
from aeroservo.errors import ModelError

__all__ = ["build_dataset", "output_units", "scenario_key", "write_dataset"]

#: columns of the Table-1 comparison: (label in the file, attribute path on FMComparison)
TABLE1_BASES = (
    ("FM", ("fm", "fm_modes")),
    ("soft cleaned", ("soft", "cleaned")),
    ("soft direct", ("soft", "direct")),
    ("nominal cleaned", ("nominal", "cleaned")),
    ("nominal direct", ("nominal", "direct")),
    ("nominal without FM", ("nominal", "without_fm")),
    ("soft without FM", ("soft", "without_fm")),
)


def output_units(name: str, units: Mapping[str, str] | None = None) -> str:
    """Units of a maneuver output: ``units[name]`` when given (the model's sensors), else by
    name: actuator rates ``delta_*_rate_*`` rad/s, angles ``delta_*`` rad, roll rates
    (``roll_rate``, ``p_ref``, ``p_cmd``) rad/s, ``p_ref_rate`` rad/s^2, hinge moments
    ``HM_*`` and ``M_*`` N m, loads ``<station>_<shear|bending|torsion>_<md|sf>[_side]`` N or
    N m, accelerations ``acc_t*`` m/s^2 and ``acc_r*`` rad/s^2."""
    if units is not None and name in units:
        return units[name]
    if name.startswith("delta") and "_rate" in name:
        return "rad/s"
    if name.startswith("delta"):
        return "rad"
    if name == "p_ref_rate":
        return "rad/s^2"
    if name in ("roll_rate", "p_ref", "p_cmd"):
        return "rad/s"
    if name.startswith(("HM_", "M_")):
        return "N m"
    if name.startswith("acc_") and name[4:6] in ("tx", "ty", "tz", "rx", "ry", "rz"):
        return "m/s^2" if name[4] == "t" else "rad/s^2"
    for quantity, unit in QUANTITIES:  # load stations: <station>_<quantity>_<md|sf>[_side]
        if re.search(rf"_{quantity}_(md|sf)(_right|_left)?$", name):
            return unit
    raise ModelError(f"results: no units known for output {name!r}")


def scenario_key(name: str) -> str:
    """The scenario's name as used in variable and dimension names (``-`` -> ``_``)."""
    key = name.replace("-", "_").replace(" ", "_")
    if not key or not all(c.isalnum() or c == "_" for c in key):
        raise ModelError(f"results: scenario name {name!r} is not usable as a netCDF name")
    return key


def _time_histories(scenarios: Mapping[str, Any],
                    units: Mapping[str, str] | None = None) -> tuple[dict, dict]:
    coords: dict = {}
    data: dict = {}
    for name, res in scenarios.items():
        key = scenario_key(name)
        t = np.asarray(getattr(res, "t", None), dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ModelError(f"results: scenario {name!r}: time must be a 1-D increasing "
                             "array of at least two finite values")
        dim = f"time_{key}"
        coords[dim] = (dim, t, {"units": "s", "long_name": f"time, scenario {name}"})
        for out in res.output_names:
            y = np.asarray(res[out], dtype=float)
            if y.shape != t.shape:
                raise ModelError(f"results: scenario {name!r} output {out!r}: {y.shape[0]} "
                                 f"samples for {t.size} times")
            data[f"{key}__{out}"] = (dim, y, {"units": output_units(out, units),
                                             "scenario": name,
                                             "output": out,
                                             "long_name": f"{out}, scenario {name}"})
    return coords, data


def _config_key(case) -> str:
    key = f"{case.symmetry}_{case.actuator}".replace(" (p-k)", "_pk")
    return scenario_key(key)


def _loci(cases: Sequence[Any], structural: Mapping[str, Sequence[int]]
          ) -> tuple[dict, dict]:
    coords: dict = {}
    data: dict = {}
    speeds = None
    for c in cases:
        loc = c.locus
        if loc is None:
            continue
        key = _config_key(c)
        keep = ~np.asarray(loc.inserted, dtype=bool)
        v = np.asarray(loc.speeds, dtype=float)[keep]
        if speeds is None:
            speeds = v
            coords["speed"] = ("speed", v, {"units": "m/s", "long_name": "airspeed"})
        elif v.shape != speeds.shape or not np.allclose(v, speeds, rtol=0, atol=1e-9):
            raise ModelError(f"results: root locus {key!r} was computed at other speeds than "
                             "the first configuration's")
        roots = np.asarray(loc.roots)[keep]
        bdim = f"branch_{key}"
        coords[bdim] = (bdim, np.arange(roots.shape[1]), {"units": "1"})
        label = f"{c.symmetry}, actuator {c.actuator}"
        data[f"locus_{key}_real"] = (("speed", bdim), roots.real, {
            "units": "1/s", "long_name": f"real part of the roots (growth rate), {label}"})
        data[f"locus_{key}_imag"] = (("speed", bdim), roots.imag, {
            "units": "1/s", "long_name": f"imaginary part of the roots (rad/s), {label}"})
        flag = np.zeros(roots.shape[1], dtype=np.int8)
        flag[list(structural.get(key, ()))] = 1
        data[f"locus_{key}_structural"] = (bdim, flag, {
            "units": "1", "long_name": f"1: branch starts at an elastic mode, {label}"})
    return coords, data


def _flutter_points(cases: Sequence[Any]) -> dict:
    rows = []
    for c in cases:
        for extrapolated, pts in ((0, c.points), (1, c.extrapolated)):
            for p in pts:
                rows.append((f"{c.symmetry} {c.actuator}", p.kind, float(p.speed),
                             float(p.frequency_hz),
                             math.nan if p.reduced_frequency is None else
                             float(p.reduced_frequency),
                             math.nan if p.speed_end is None else float(p.speed_end),
                             extrapolated))
    dim = "flutter_point"
    cols = list(zip(*rows, strict=True)) if rows else [[] for _ in range(7)]
    return {
        "flutter_configuration": (dim, np.array(cols[0], dtype=str), {
            "units": "1", "long_name": "plant and actuator state"}),
        "flutter_kind": (dim, np.array(cols[1], dtype=str), {
            "units": "1", "long_name": "flutter or divergence"}),
        "flutter_speed": (dim, np.array(cols[2], dtype=float), {
            "units": "m/s", "long_name": "onset airspeed"}),
        "flutter_frequency": (dim, np.array(cols[3], dtype=float), {
            "units": "Hz", "long_name": "frequency at onset"}),
        "flutter_reduced_frequency": (dim, np.array(cols[4], dtype=float), {
            "units": "1", "long_name": "reduced frequency k = omega L / V at onset"}),
        "flutter_speed_end": (dim, np.array(cols[5], dtype=float), {
            "units": "m/s", "long_name": "airspeed of restabilization (NaN: none in range)"}),
        "flutter_extrapolated": (dim, np.array(cols[6], dtype=np.int8), {
            "units": "1", "long_name": "1: reduced frequency beyond the fitted range"}),
    }


def _modal(table1: Mapping[str, Any]) -> tuple[dict, dict]:
    syms = list(table1)
    freqs = []
    n = None
    for sym in syms:
        cmp = table1[sym]
        rows = []
        for label, (a, b) in TABLE1_BASES:
            f = np.asarray(getattr(getattr(cmp, a), b).frequencies, dtype=float)
            if n is None:
                n = f.size
            if f.size != n:
                raise ModelError(f"results: Table 1 {sym} {label}: {f.size} modes, "
                                 f"expected {n}")
            rows.append(f)
        freqs.append(rows)
    coords = {"symmetry": ("symmetry", np.array(syms, dtype=str), {"units": "1"}),
              "basis": ("basis", np.array([b for b, _ in TABLE1_BASES], dtype=str),
                        {"units": "1"}),
              "mode": ("mode", np.arange(1, (n or 0) + 1), {
                  "units": "1", "long_name": "mode number, rigid-body modes included"})}
    data = {"modal_frequency": (("symmetry", "basis", "mode"), np.array(freqs, dtype=float), {
        "units": "Hz", "long_name": "natural frequency (Table-1 comparison of the "
                                    "fictitious-mass method)"})}
    return coords, data


def _trim(trim) -> tuple[dict, dict]:
    acts = list(trim.actuators)
    coords = {"actuator": ("actuator", np.array([a.name for a in acts], dtype=str),
                           {"units": "1"})}

    def per(attr: str) -> np.ndarray:
        return np.array([math.nan if getattr(a, attr) is None else float(getattr(a, attr))
                         for a in acts], dtype=float)

    data = {
        "trim_velocity": ((), float(trim.velocity), {"units": "m/s"}),
        "trim_density": ((), float(trim.density), {"units": "kg/m^3"}),
        "trim_dynamic_pressure": ((), float(trim.q), {"units": "Pa"}),
        "trim_alpha": ((), float(trim.alpha), {"units": "rad", "long_name": "angle of attack"}),
        "trim_lift": ((), float(trim.lift), {"units": "N", "long_name": "lift, half aircraft"}),
        "trim_weight": ((), float(trim.weight), {"units": "N",
                                                 "long_name": "weight, half aircraft"}),
        "trim_load_factor": ((), float(trim.load_factor), {"units": "1"}),
        "trim_pitching_moment_residual": ((), float(trim.pitching_moment_residual),
                                          {"units": "1", "long_name": "pitching moment / (W c)"}),
        "trim_command": ("actuator", per("command"), {"units": "rad"}),
        "trim_gap": ("actuator", per("gap"), {"units": "rad",
                                              "long_name": "free-play half-gap (NaN: none)"}),
        "trim_delta_s": ("actuator", per("delta_s"), {
            "units": "rad", "long_name": "elastic aileron rotation relative to the command"}),
        "trim_delta_t": ("actuator", per("delta_t"), {
            "units": "rad", "long_name": "total aileron position"}),
        "trim_actuator_hinge_moment": ("actuator", per("moment"), {"units": "N m"}),
        "trim_aero_hinge_moment": ("actuator", per("aero_hinge_moment"), {"units": "N m"}),
        "trim_region": ("actuator", np.array([a.region for a in acts], dtype=str),
                        {"units": "1", "long_name": "free-play region"}),
    }
    for name, value in trim.controls.items():
        data[f"trim_control_{scenario_key(name)}"] = ((), float(value), {"units": "rad"})
    return coords, data


def _lco(lco: Sequence[Mapping[str, Any]]) -> dict:
    dim = "lco"

    def col(key: str, dtype=float) -> np.ndarray:
        vals = [row.get(key) for row in lco]
        if dtype is str:
            return np.array([str(v) for v in vals], dtype=str)
        return np.array([math.nan if v is None else v for v in vals], dtype=dtype)

    return {
        "lco_scenario": (dim, col("scenario", str), {"units": "1"}),
        "lco_output": (dim, col("output", str), {"units": "1"}),
        "lco_amplitude": (dim, col("amplitude_deg"), {
            "units": "deg", "long_name": "oscillation amplitude of the spring deformation"}),
        "lco_frequency": (dim, col("frequency_hz"), {"units": "Hz"}),
        "lco_t_start": (dim, col("t_start"), {"units": "s"}),
        "lco_t_end": (dim, col("t_end"), {"units": "s"}),
    }


def build_dataset(*, scenarios: Mapping[str, Any] | None = None,
                  flutter_cases: Sequence[Any] = (),
                  structural_branches: Mapping[str, Sequence[int]] | None = None,
                  table1: Mapping[str, Any] | None = None, trim=None,
                  lco: Sequence[Mapping[str, Any]] = (),
                  lco_sweep: Sequence[Mapping[str, Any]] = (),
                  attrs: Mapping[str, Any] | None = None,
                  units: Mapping[str, str] | None = None):
    """The results :class:`xarray.Dataset` (layout in the module docstring).

    Parameters
    ----------
    scenarios : name -> SimulationResult (``t``, ``output_names``, ``result[name]``).
    units : output name -> SI unit (e.g. the model's sensors); other outputs by
        :func:`output_units`'s name rules.
    flutter_cases : FlutterCase objects; those with a root locus add locus variables, every
        one its flutter and divergence points.
    structural_branches : configuration key (``symmetry_actuator``) -> indices of the
        structural branches of its locus.
    table1 : symmetry -> FMComparison.
    trim : TrimResult.
    lco : rows with ``scenario``, ``output``, ``amplitude_deg``, ``frequency_hz``,
        ``t_start``, ``t_end``.
    lco_sweep : rows of :func:`aeroservo.studies.scenarios.lco_speed_sweep` (speed,
        status, amplitudes in deg, frequency in Hz) on the coordinate ``lco_sweep_speed``.
    attrs : global attributes (numbers or strings; None values are left out).
    """
    import xarray as xr

    coords: dict = {}
    data: dict = {}
    if scenarios:
        c, d = _time_histories(scenarios, units)
        coords.update(c)
        data.update(d)
    if flutter_cases:
        c, d = _loci(flutter_cases, structural_branches or {})
        coords.update(c)
        data.update(d)
        data.update(_flutter_points(flutter_cases))
    if table1:
        c, d = _modal(table1)
        coords.update(c)
        data.update(d)
    if trim is not None:
        c, d = _trim(trim)
        coords.update(c)
        data.update(d)
    if lco:
        data.update(_lco(lco))
    if lco_sweep:
        def col(key: str) -> np.ndarray:
            return np.array([np.nan if r.get(key) is None else float(r[key])
                             for r in lco_sweep])

        coords["lco_sweep_speed"] = ("lco_sweep_speed", col("speed"), {"units": "m/s"})
        data["lco_sweep_status"] = ("lco_sweep_speed", np.array(
            [str(r["status"]) for r in lco_sweep]), {"units": "1"})
        data["lco_sweep_amplitude_right"] = ("lco_sweep_speed", col("amplitude_right_deg"),
                                             {"units": "deg"})
        data["lco_sweep_amplitude_left"] = ("lco_sweep_speed", col("amplitude_left_deg"),
                                            {"units": "deg"})
        data["lco_sweep_frequency"] = ("lco_sweep_speed", col("frequency_hz"),
                                       {"units": "Hz"})
    clean: dict = {}
    for k, v in (attrs or {}).items():
        if v is None:
            continue
        if isinstance(v, bool):
            v = int(v)
        if not isinstance(v, str | int | float | np.integer | np.floating):
            raise ModelError(f"results: attribute {k!r} must be a number or a string, got "
                             f"{type(v).__name__}")
        clean[k] = v
    return xr.Dataset(data_vars=data, coords=coords, attrs=clean)


def write_dataset(ds, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``path`` as netCDF3 (scipy engine) atomically: a temporary file in the
    same directory, fsync, :func:`os.replace`. On any error or interruption the temporary file
    is removed and ``path`` is left as it was (absent or the previous complete file)."""
    target = Path(os.fspath(path))
    parent = target.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelError(f"results file {str(target)!r}: cannot create its directory "
                         f"({exc.strerror or exc})") from exc
    if target.is_dir():
        raise ModelError(f"results file {str(target)!r} is a directory")
    from aeroservo.io.atomic import atomic_path

    try:
        with atomic_path(target) as tmp:
            ds.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")
    except OSError as exc:
        raise ModelError(f"results file {str(target)!r}: cannot write into "
                         f"{str(parent)!r} ({exc.strerror or exc})") from exc
    return target
