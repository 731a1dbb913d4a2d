"""Running a case file (:mod:`aeroservo.studies.case_file` reads and validates it; its
docstring gives the schema): every flight condition, then ``summary.json`` and the time
histories, each written atomically once every run has succeeded."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aeroservo._json import json_safe
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.io.atomic import atomic_directory, write_text_atomic
from aeroservo.studies.case_file import (
    CaseSpec,
    available_signals,
    read_case,
    signal_table,
    signal_unit,
)

__all__ = ["CaseSpec", "available_signals", "case_plants", "read_case", "run_case",
           "signal_table", "signal_unit"]

# ---------------------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------------------

#: plants (Minimum-State RFA) by model key: one build per process and model
_PLANTS: dict[str, Any] = {}


def _model_key(spec: CaseSpec) -> str:
    if spec.model_file is None:
        return f"builtin:{spec.model_name}"
    text = spec.model_file.read_bytes()
    from aeroservo.io.nastran import default_side_file, is_deck

    side = default_side_file(spec.model_file)
    if is_deck(spec.model_file) and side.is_file():  # a deck's side file is part of it
        text += b"\0" + side.read_bytes()
    return "file:" + hashlib.sha256(text).hexdigest()


def case_plants(spec: CaseSpec):
    """The Minimum-State plants of the case's model (built once per process and model)."""
    key = _model_key(spec)
    if key not in _PLANTS:
        from aeroservo.ase.plants import aircraft_plants

        if spec.model_file is None:
            from aeroservo.models.registry import resolve_model

            aircraft = resolve_model(spec.model_name)
        else:
            from aeroservo.models.registry import resolve_model

            aircraft = resolve_model(spec.model_file)  # a model file or a deck
        _PLANTS[key] = aircraft_plants(aircraft, rfa="minimum_state")
    return _PLANTS[key]


@dataclass(frozen=True)
class _FixedGains:
    """Fixed PI gains with their margins (the fields the scenario engine reads)."""

    kp: float
    ki: float
    margins: Any


def _study(spec: CaseSpec, plants, speed: float):
    """Plant, trim and controller at one speed (the scenario engine's ManeuverStudy)."""
    from aeroservo.control.blocks import pi_controller
    from aeroservo.control.design import design_pi
    from aeroservo.control.loop import loop_transfer
    from aeroservo.control.margins import loop_margins
    from aeroservo.studies.scenarios import ManeuverStudy, _preload_argument
    from aeroservo.studies.trim import trim_aircraft

    plants = dataclasses.replace(plants, density=spec.density)
    ac = plants.aircraft
    act = ac.actuator(spec.actuator)
    config = f"{act.name} disconnected" if len(ac.actuators) > 1 else "disconnected"
    plant = plants.asymmetric(speed, config)
    basis = plants.bases["antisymmetric"]
    k_theta = act.k_nominal - basis.spring(act.spring).stiffness
    loads = (spec.preload_right_Nm, spec.preload_left_Nm)
    equal = spec.gap_right_deg == spec.gap_left_deg and loads[0] == loads[1]
    gr, gl = math.radians(spec.gap_right_deg), math.radians(spec.gap_left_deg)
    trim = trim_aircraft(plants, speed, spec.density,
                         commands={act.name: math.radians(spec.aileron_command_deg)},
                         free_play={act.name: gr if spec.gap_right_deg == spec.gap_left_deg
                                    else (gr, gl)},
                         route="symmetric" if equal else "asymmetric", roll_actuator=act.name,
                         pitch_actuator=spec.pitch_actuator,
                         **_preload_argument(act.name, loads))
    design: Any = None
    if spec.closed_loop:
        if spec.design == "auto":
            design = design_pi(plant, k_theta=k_theta, gain_margin_db=spec.gain_margin_db,
                               phase_margin_deg=spec.phase_margin_deg, roll_rate=spec.sensor,
                               surface=act.name)
        else:
            g = loop_transfer(plant, k_theta=k_theta, roll_rate=spec.sensor, surface=act.name)
            design = _FixedGains(spec.kp, spec.ki, loop_margins(g, pi_controller(spec.kp,
                                                                                 spec.ki)))
    ev = np.linalg.eigvals(plant.A)
    unstable = ev[(ev.real > 0) & (ev.imag > 0)]
    f_dis = float(abs(unstable[np.argmax(unstable.real)].imag) / (2 * np.pi)) \
        if unstable.size else float("nan")
    return ManeuverStudy(plants=plants, speed=speed, gap=gr, gap_left=gl,
                         aileron_command=math.radians(spec.aileron_command_deg),
                         k_theta=k_theta, plant=plant, trim=trim, design=design,
                         disconnected_root_hz=f_dis, disconnected_flutter=None,
                         actuator=act.name, roll_rate=spec.sensor, preload=loads)


def _setup(spec: CaseSpec, study) -> tuple[Any, list, dict, float, dict]:
    """System, free-play elements, inputs, duration and command description of a run."""
    from aeroservo.control.loop import actuated_plant, roll_rate_loop
    from aeroservo.studies.scenarios import freeplays, scenario_setup

    if spec.scenario is not None:
        s = scenario_setup(spec.scenario, study, spec.duration)
        return s.system, s.elements, s.inputs, s.duration, s.command
    free = spec.free_play
    if spec.command_signal == "p_cmd":
        d = study.design
        system = roll_rate_loop(study.plant, k_theta=study.k_theta, kp=d.kp, ki=d.ki,
                                free_play=free, roll_rate=study.roll_rate,
                                surface=study.actuator)
        values = list(spec.command_values)
        unit = "rad/s"
    else:
        system = actuated_plant(study.plant, k_theta=study.k_theta, free_play=free,
                                roll_rate=study.roll_rate, surface=study.actuator)
        values = [math.radians(v) for v in spec.command_values]
        unit = "rad (given in deg)"
    elements = freeplays(study) if free else []
    times = list(spec.command_times)
    inputs = {spec.command_signal: (times, values) if len(times) > 1 else values[0]}
    command = {"signal": spec.command_signal, "times_s": times,
               "values": list(spec.command_values), "unit": unit}
    assert spec.duration is not None
    return system, elements, inputs, spec.duration, command


def _analysis(spec: CaseSpec, res, study) -> dict:
    from aeroservo.nonlinear.lco import analyze_lco

    out: dict[str, Any] = {"lco": {}, "peaks": {}}
    for side in ("right", "left"):
        name = f"delta_s_{study.key(side)}"
        a = analyze_lco(res.t, res[name], output=name, settle_fraction=0.5)
        out["lco"][name] = {"status": a.status, "amplitude_deg": math.degrees(a.amplitude),
                            "frequency_hz": a.frequency_hz, "mean_deg": math.degrees(a.mean),
                            "t_start": a.t_start, "t_end": a.t_end}
    for n in res.output_names:
        y = res[n]
        out["peaks"][n] = {"min": float(np.min(y)), "max": float(np.max(y)),
                           "final": float(y[-1]), "unit": signal_unit(n, spec.units)}
    from aeroservo.studies.lco_loads import lco_load_summary

    out["loads"] = lco_load_summary(res, [n for n in (*study.load_outputs, *res.force_names)
                                          if n in res.output_names or n in res.force_names])
    if "p_ref" in res.output_names:
        err = res[study.roll_rate] - res["p_ref"]
        amp = float(np.max(np.abs(res["p_ref"])))
        out["roll_rate_tracking_rms"] = float(np.sqrt(np.mean(err ** 2)))
        out["roll_rate_tracking_rms_relative"] = (out["roll_rate_tracking_rms"] / amp
                                                  if amp > 0 else None)
    return out


def _csv(spec: CaseSpec, res) -> str:
    from aeroservo.io.timeseries import time_series_csv

    names = list(res.output_names)
    return time_series_csv(res.t, {n: res[n] for n in names},
                           {n: signal_unit(n, spec.units) for n in names}, angles=spec.angles)


def _speed_tag(v: float) -> str:
    return f"{v:g}".replace(".", "p")


def run_case(spec: CaseSpec, out_dir: str | Path, *,
             progress: Callable[[str], None] | None = None) -> dict:
    """Run every flight condition of ``spec`` and write the results into ``out_dir``
    (``summary.json`` and ``time_history_<speed>mps.csv``, each atomically, only after every
    run succeeded). Returns the summary."""
    from aeroservo.nonlinear import simulate

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ModelError(f"--out {out}: exists and is not a directory")
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        plants = case_plants(spec)
        t_plants = time.perf_counter() - t0
        say(f"plants of {spec.model_name or spec.model_file}: {t_plants:.1f} s")
        runs, files = [], {}
        for speed in spec.speeds:
            t1 = time.perf_counter()
            study = _study(spec, plants, speed)
            system, elements, inputs, duration, command = _setup(spec, study)
            n = round(duration * spec.output_rate)
            t = np.linspace(0.0, duration, max(n, 1) + 1)
            outputs = [s for s in spec.signals if s in system.outputs]
            needed = [s for s in (f"delta_s_{study.key('right')}",
                                  f"delta_s_{study.key('left')}", study.roll_rate, "p_ref",
                                  *study.load_outputs)
                      if s in system.outputs and s not in outputs]
            res = simulate(system, t, None, elements=elements, inputs=inputs,
                           outputs=outputs + needed)
            analysis = _analysis(spec, res, study)
            if needed:
                res = dataclasses.replace(
                    res, y=res.y[:, :len(outputs)], output_names=tuple(outputs))
                for k in needed:
                    analysis["peaks"].pop(k, None)
            seconds = time.perf_counter() - t1
            say(f"{speed:g} m/s: {res.t[-1]:g} s simulated ({res.status}, "
                f"{len(res.events)} free-play switches) in {seconds:.1f} s")
            d = study.design
            act = study.trim.actuators[0]
            controls = getattr(study.trim, "controls", {}) or {}
            run = {
                "speed": speed, "duration": float(res.t[-1]), "status": res.status,
                "status_message": res.message,
                "events": len(res.events), "seconds": seconds,
                "trim": {"alpha_deg": study.trim.alpha_deg,
                         **{f"{c}_deg": math.degrees(v) for c, v in controls.items()},
                         "region": act.region, "delta_s_deg": math.degrees(act.delta_s),
                         "delta_t_deg": math.degrees(act.delta_t),
                         "hinge_moment": act.moment,
                         "differential_command_deg": None if study.trim.differential is None
                         else math.degrees(study.trim.differential),
                         "preload_Nm": {"right": spec.preload_right_Nm,
                                        "left": spec.preload_left_Nm},
                         "actuators": {a.name: {
                             "region": a.region, "gap_deg": None if a.gap is None
                             else math.degrees(a.gap),
                             "command_deg": math.degrees(a.command),
                             "delta_s_deg": math.degrees(a.delta_s),
                             "delta_t_deg": math.degrees(a.delta_t),
                             "hinge_moment": a.moment} for a in study.trim.actuators}},
                "controller": None if d is None else {
                    "kp": d.kp, "ki": d.ki, "design": spec.design or "fixed",
                    "margins": d.margins.as_dict()},
                "disconnected_root_hz": study.disconnected_root_hz,
                "command": command, **analysis,
            }
            if spec.csv:
                name = f"time_history_{_speed_tag(speed)}mps.csv"
                files[name] = _csv(spec, res)
                run["csv"] = name
            runs.append(run)
    summary = {
        "case": str(spec.path), "model": spec.model_name or str(spec.model_file),
        "inputs": spec.inputs, "plants_seconds": t_plants,
        "units": {"angles": "deg in this file; CSV angle columns in " + spec.angles,
                  "speed": "m/s", "hinge_moment": "N m", "time": "s",
                  "loads": "each entry's unit: N (shear), N m (bending, torsion, hinge "
                           "moments), m/s^2 (accelerations); amplitude = half "
                           "peak-to-peak, rms about the mean, over the second half of the "
                           "run"},
        "runs": runs,
    }
    # strict JSON: a non-finite number is null with its reason beside it
    doc: dict = json_safe(summary)
    text = json.dumps(doc, indent=1, allow_nan=False)
    # the whole set at once: a run interrupted between two files leaves none of them
    with atomic_directory(out) as tmp:
        for name, csv_text in files.items():
            write_text_atomic(tmp / name, csv_text)
        write_text_atomic(tmp / "summary.json", text)
    doc["seconds"] = time.perf_counter() - t0
    doc["files"] = [str(out / n) for n in (*files, "summary.json")]
    return doc
