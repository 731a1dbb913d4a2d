"""Case files, read and validated: a user's study of an aircraft from a TOML file
(``aeroservo run CASE.toml``; :mod:`aeroservo.studies.cases` runs it).

A case file says which model, at which flight conditions, with which free play, trim,
controller and command, for how long, and which signals to write. Every key is checked
before anything runs: unknown keys, wrong types and bad values are errors whose message names
the key and its line. Results are written only once every flight condition has run, each
file atomically (temporary file, then rename): ``summary.json`` (inputs, trim, controller,
margins, LCO analysis of each aileron's spring deformation, peaks, and ``loads``: amplitude,
RMS, mean, peak and frequency of every load-station load by both methods, sensor-node
acceleration and free-play hinge moment over the second half of the run,
:mod:`aeroservo.studies.lco_loads`) and one CSV of the time histories per speed (load and
acceleration signals, e.g. ``root_bending_sf_right``, ``acc_tz_roll_rate``, only when listed
in ``[outputs] signals``).

Schema (see ``examples/uav_roll_maneuver.toml`` for a complete commented file)::

    [model]                     # exactly one of:
    name = "uav"                #   a built-in model (aeroservo.models.registry)
    file = "my_uav.toml"        #   a model file (aeroservo model write uav ...) or a
                                #   Nastran deck (.bdf, with its side file), relative
                                #   paths from the case file's directory

    [flight]                    # exactly one of speed / speeds
    speed = 25.0                # m/s
    speeds = [20.0, 25.0]       # m/s, one run per speed
    density = 1.225             # kg/m^3 (default sea level)

    [freeplay]                  # free play of one mirrored actuator, deg (>= 0; 0 = none)
    actuator = "aileron"        # its name (default: the model's first mirrored actuator);
                                # every other actuator is connected (nominal stiffness)
    right_deg = 0.5             # default 0.5 (the paper's)
    left_deg = 0.5              # default 0.5; may differ from right_deg (see below)
    preload_right_Nm = 0.0      # constant hinge moment on the right surface, N m (default
    preload_left_Nm = 0.0       #   0; finite; may differ), the sign of the plant's inputs
                                #   M_<a>_right / M_<a>_left (see below)

    [trim]
    aileron_command_deg = -0.5  # commanded symmetric deflection of the free-play actuator
                                # in the 1-g trim, deg
    pitch_actuator = "elevator" # an actuator whose command trims the pitching moment, for a
                                # model without a kinematic trim control (default none)

    [controller]                # PI roll-rate controller (closed-loop runs only) commanding
                                # the free-play actuator antisymmetrically (right +, left -)
    sensor = "roll_rate"        # the model's roll-rate sensor (default "roll_rate")
    design = "auto"             # automatic design (aeroservo.control.design_pi) ...
    gain_margin_db = 6.0        #   its requirements (defaults 6 dB, 45 deg)
    phase_margin_deg = 45.0
    kp = 0.3                    # ... or fixed gains: rad per rad/s
    ki = 1.0                    #   rad per rad (of roll-angle error)

    [simulation]                # exactly one of scenario / [simulation.command]
    scenario = "roll-maneuver"  # open-loop-step, roll-step-linear, roll-step-freeplay,
                                # roll-maneuver (aeroservo.studies.scenarios)
    duration = 20.0             # s (default: the scenario's, or the last command time)
    output_rate = 200.0         # output samples per second, Hz (default 500)

    [simulation.command]        # a command history, linear between the points, held after
    signal = "p_cmd"            # "p_cmd" (roll rate, rad/s: closed loop) or
                                # "delta_cmd_anti" (antisymmetric actuator command, deg:
                                # open loop)
    times = [0.0, 1.0, 1.0, 5.0]   # s, from 0, non-decreasing (a repeated time is a step)
    values = [0.0, 0.0, 0.2, 0.2]

    [outputs]                   # signal names use the actuator's name <a> and side:
    signals = ["roll_rate", "delta_s_aileron_right"]   # default: every standard signal
                                # p_ref, p_ref_rate, p_error (closed loop), delta_cmd,
                                # delta_c_<a>_<side>, delta_c_rate_<a>_<side>,
                                # delta_s_<a>_<side>, delta_a_<a>_<side>, HM_<surface>_<side>
                                # and every sensor of the model (<sensor>_left: its image)
    angles = "deg"              # "deg" or "rad" (default) for the angle columns of the CSV
    csv = true                  # write the time histories (default true)

**Right and left free play.** Each actuator has its own half-gap. With different gaps the 1-g
trim (:func:`~aeroservo.studies.trim.trim_aircraft`, asymmetric route) also solves for the
differential aileron command (right delta_cmd + delta_diff, left delta_cmd - delta_diff,
what a roll-rate controller's integrator holds at zero roll rate) that balances the rolling
moment; each aileron's free play is then shifted by its own trimmed deformation (Eq. 11). A
zero gap is the connected spring on that side; free play is simulated when either gap is
> 0.

**Preload.** ``preload_right_Nm`` / ``preload_left_Nm`` are constant physical hinge moments
(N m) acting on the free-play actuator's right and left surfaces in every region of the
law (Eq. 10 with preload P, :class:`~aeroservo.nonlinear.FreePlay`): a preload spring or a
bias moment that holds a surface against one side of its gap. Their sign is that of the
plant's hinge-moment inputs ``M_<a>_right`` / ``M_<a>_left`` (the actuator's own moment is
:math:`-k_\\theta\\,\\delta_s`: a positive preload pushes the surface towards positive
:math:`\\delta_s`, i.e. it loads the actuator as a negative spring deformation would). The
1-g trim includes them (a preload moves the trimmed spring deformation; unequal sides take
the asymmetric route with its differential command), and each side's free play of the
simulation is its total law about that trimmed state (Eq. 11). A preload may also float a
surface inside its gap (the preload and the steady hinge moment balance there); the
scenarios that size their commands from the loaded actuator then refuse the case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from aeroservo._checks import (
    MAX_ANGLE_DEG,
    MAX_DENSITY,
    MAX_DURATION,
    MAX_SAMPLES,
    MAX_SPEED,
    MIN_SAMPLES,
)
from aeroservo.errors import ModelError
from aeroservo.io.toml import Reader, TomlSource

__all__ = ["CaseSpec", "available_signals", "case_from_source", "check_speed", "lowest_speed",
           "read_case", "signal_table", "signal_unit"]

SCENARIOS = ("open-loop-step", "roll-step-linear", "roll-step-freeplay", "roll-maneuver")
COMMAND_SIGNALS = ("p_cmd", "delta_cmd_anti")
#: signals of every run (open loop: without the reference-model and controller ones)
CLOSED_LOOP_ONLY = ("p_ref", "p_ref_rate", "p_error")
_SENSOR_UNITS = {("displacement", True): "m", ("displacement", False): "rad",
                 ("velocity", True): "m/s", ("velocity", False): "rad/s",
                 ("acceleration", True): "m/s^2", ("acceleration", False): "rad/s^2"}
DEFAULT_RATE = 500.0
#: fewest output intervals of a run: the LCO analysis of the second half needs 3 samples
MIN_INTERVALS = 2 * (MIN_SAMPLES - 1)
#: most speeds (runs) of one case file
MAX_RUNS = 100
#: most points of a command history
MAX_COMMAND_POINTS = 100_000
#: largest roll-rate command, rad/s (a full turn per second)
MAX_ROLL_RATE = 2.0 * math.pi
#: largest fixed controller gain (rad per rad/s or rad per rad)
MAX_GAIN = 1.0e6
#: largest required gain margin of an automatic design, dB
MAX_GAIN_MARGIN_DB = 60.0



def lowest_speed(aircraft) -> float:
    """The lowest airspeed (m/s) at which the aircraft's plants can be built: below it even
    the lowest elastic mode of a half model has a reduced frequency k = omega L / V beyond
    the tabulated (and fitted) range of its GAFs (see
    :func:`~aeroservo.ase.plant.aeroelastic_plant`). Computed from the structural modes
    alone, before any aerodynamics."""
    import numpy as np

    from aeroservo.ase.aircraft import SYMMETRIES

    length = aircraft.gaf.reference_length or aircraft.aero.reference_length
    speed = 0.0
    for sym in SYMMETRIES:
        omega = np.sort(2.0 * np.pi * np.abs(aircraft.plant_basis(sym).frequencies))
        elastic = omega[omega > 2.0 * np.pi * 1e-3]
        if elastic.size:
            speed = max(speed, float(elastic[0]) * length / aircraft.gaf.k_max)
    return speed


def check_speed(aircraft, speed: float, name: str) -> None:
    """A :class:`ModelError` naming ``name`` (an option or a key) when ``speed`` (m/s) is
    below :func:`lowest_speed` or above :data:`~aeroservo._checks.MAX_SPEED`."""
    from aeroservo._checks import MAX_SPEED

    if speed > MAX_SPEED:
        raise ModelError(f"{name}: expected a speed <= {MAX_SPEED:g} m/s, got {speed:g}")
    v0 = lowest_speed(aircraft)
    if speed * (1.0 + 1e-9) < v0:
        raise ModelError(f"{name}: {speed:g} m/s is below {v0:.4g} m/s, the lowest speed "
                         f"of the aerodynamics of model {aircraft.name!r} (below it even the "
                         "lowest elastic mode's reduced frequency is beyond the GAFs' "
                         f"k <= {aircraft.gaf.k_max:g})")


def signal_table(aircraft, actuator: str) -> tuple[dict[str, str], tuple[str, ...]]:
    """Every standard signal of a run on ``aircraft`` with free play on ``actuator``, with its
    unit, and the default selection."""
    a = aircraft.actuator(actuator)
    keys = [f"{a.name}_{s}" for s in ("right", "left")]
    units = {"p_ref": "rad/s", "p_ref_rate": "rad/s^2", "p_error": "rad/s", "delta_cmd": "rad"}
    for k in keys:
        units.update({f"delta_c_{k}": "rad", f"delta_c_rate_{k}": "rad/s",
                      f"delta_s_{k}": "rad", f"delta_a_{k}": "rad"})
    for s in ("right", "left"):
        units[f"HM_{a.hinge_moment}_{s}"] = "N m"
    plane = set(aircraft.plane_nodes)
    for x in aircraft.sensors:
        u = _SENSOR_UNITS[(x.kind, x.component <= 3)]
        units[x.name] = u
        if x.node not in plane:
            units[f"{x.name}_left"] = u
    # loads of the load stations (both methods, both sides) and sensor-node accelerations
    from aeroservo.ase.aircraft import sensor_accelerations
    from aeroservo.ase.loads import QUANTITIES

    for st in aircraft.stations():
        for name in st.output_names():
            q = name[len(st.name) + 1:].split("_")[0]
            for s in ("right", "left"):
                units[f"{name}_{s}"] = dict(QUANTITIES)[q]
    for no in sensor_accelerations(aircraft):
        u = "m/s^2" if no.component <= 3 else "rad/s^2"
        units[no.label] = u
        if no.node not in plane:
            units[f"{no.label}_left"] = u
    default = ("p_ref", *[x.name for x in aircraft.sensors], "delta_cmd",
               *[f"delta_c_{k}" for k in keys], *[f"delta_s_{k}" for k in keys],
               *[f"delta_a_{k}" for k in keys],
               *[f"HM_{a.hinge_moment}_{s}" for s in ("right", "left")])
    return units, default


def available_signals(aircraft, actuator: str, closed_loop: bool = True) -> tuple[str, ...]:
    """The signals a run can write (open loop: without the reference-model ones)."""
    units, _ = signal_table(aircraft, actuator)
    return tuple(s for s in units if closed_loop or s not in CLOSED_LOOP_ONLY)


def signal_unit(name: str, units: dict[str, str]) -> str:
    """The SI unit of a signal (rad for anything not listed: rotations)."""
    return units.get(name, "rad")


@dataclass(frozen=True)
class CaseSpec:
    """A validated case file."""

    path: Path
    model_name: str | None  #: built-in model
    model_file: Path | None  #: or a model file
    speeds: tuple[float, ...]  #: m/s
    density: float  #: kg/m^3
    gap_right_deg: float
    gap_left_deg: float
    aileron_command_deg: float
    actuator: str  #: the free-play (roll) actuator
    sensor: str  #: the roll-rate sensor
    pitch_actuator: str | None  #: the actuator trimming the pitching moment, if any
    design: str | None  #: "auto", or None for fixed gains
    kp: float | None
    ki: float | None
    gain_margin_db: float
    phase_margin_deg: float
    scenario: str | None
    command_signal: str | None
    command_times: tuple[float, ...] = ()
    command_values: tuple[float, ...] = ()
    duration: float | None = None
    output_rate: float = DEFAULT_RATE
    signals: tuple[str, ...] = ()
    units: dict = field(default_factory=dict, compare=False)  #: signal -> SI unit
    angles: str = "rad"
    csv: bool = True
    inputs: dict = field(default_factory=dict, compare=False)  #: the file's tables, as read
    preload_right_Nm: float = 0.0  #: constant hinge moment on the right surface, N m
    preload_left_Nm: float = 0.0  #: on the left surface, N m (the sign of M_<a>_<side>)

    @property
    def closed_loop(self) -> bool:
        if self.scenario is not None:
            return self.scenario != "open-loop-step"
        return self.command_signal == "p_cmd"

    @property
    def free_play(self) -> bool:
        """Free-play elements in the simulation."""
        if self.scenario == "roll-step-linear":
            return False
        return self.gap_right_deg > 0.0 or self.gap_left_deg > 0.0


# ---------------------------------------------------------------------------------------
# reading and validation
# ---------------------------------------------------------------------------------------

def read_case(path: str | Path) -> CaseSpec:
    """Read and validate a case file (module notes); errors name the key and line."""
    return case_from_source(TomlSource.read(path, "case file"))


def case_from_source(src: TomlSource, *, extra_tables: tuple[str, ...] = ()) -> CaseSpec:
    """Validate a parsed case file (:func:`read_case`). ``extra_tables`` are further
    top-level tables that a study reads itself (e.g. ``map``, :mod:`aeroservo.studies.lco_map`)
    and this function leaves alone."""
    r = Reader(src)
    top = r.table((), None)
    r.keys((), top, ("model", "flight", "freeplay", "trim", "controller", "simulation",
                     "outputs", *extra_tables), required=("model", "flight", "simulation"))

    def tab(name: str) -> dict:
        return r.table((name,), top.get(name, {})) if name in top else {}

    # [model]
    m = r.table(("model",), top["model"])
    r.keys(("model",), m, ("name", "file"))
    if ("name" in m) == ("file" in m):
        raise src.error(("model",), "give exactly one of 'name' (a built-in model) or "
                        "'file' (a model file)")
    model_name = model_file = None
    if "name" in m:
        from aeroservo.models.registry import MODELS, resolve_model

        model_name = r.string(("model", "name"), m["name"])
        if model_name not in MODELS:
            raise src.error(("model", "name"), f"unknown model {model_name!r} (built-in "
                            f"models: {sorted(MODELS)}; or give file = a model file)")
        try:
            aircraft = resolve_model(model_name)
        except ModelError as exc:
            raise src.error(("model", "name"), str(exc)) from None
    else:
        f = r.string(("model", "file"), m["file"])
        model_file = Path(f) if Path(f).is_absolute() else src.path.parent / f
        if not model_file.is_file():
            raise src.error(("model", "file"), f"model file {str(model_file)!r} not found")
        from aeroservo.models.registry import resolve_model

        # a model file or a Nastran deck, validated now (errors: its lines)
        aircraft = resolve_model(model_file)

    # [flight]
    fl = r.table(("flight",), top["flight"])
    r.keys(("flight",), fl, ("speed", "speeds", "density"))
    if ("speed" in fl) == ("speeds" in fl):
        raise src.error(("flight",), "give exactly one of 'speed' (m/s) or 'speeds' "
                        "(an array, m/s)")
    speed_key = ("flight", "speed" if "speed" in fl else "speeds")
    if "speed" in fl:
        speeds = (r.number(speed_key, fl["speed"], positive=True, maximum=MAX_SPEED,
                           unit="m/s"),)
    else:
        vals = r.array(speed_key, fl["speeds"], min_length=1)
        if len(vals) > MAX_RUNS:
            raise src.error(speed_key, f"{len(vals)} speeds; the limit is {MAX_RUNS} runs "
                            "per case file")
        speeds = tuple(r.number(speed_key, v, positive=True, maximum=MAX_SPEED, unit="m/s")
                       for v in vals)
        if len(set(speeds)) != len(speeds):
            raise src.error(speed_key, f"repeated speed in {list(speeds)}")
    for v in speeds:  # the plants exist only where the GAFs' k range covers the modes
        try:
            check_speed(aircraft, v, "speed")
        except ModelError as exc:
            raise src.error(speed_key, str(exc).removeprefix("speed: ")) from None
    density = r.number(("flight", "density"), fl.get("density", 1.225), positive=True,
                       maximum=MAX_DENSITY, unit="kg/m^3")

    # [freeplay]
    fp = tab("freeplay")
    r.keys(("freeplay",), fp, ("actuator", "right_deg", "left_deg", "preload_right_Nm",
                               "preload_left_Nm"))
    mirrored = [a.name for a in aircraft.actuators if a.mirrored]
    if "actuator" in fp:
        actuator = r.string(("freeplay", "actuator"), fp["actuator"])
        if actuator not in mirrored:
            raise src.error(("freeplay", "actuator"), f"unknown actuator {actuator!r}: the "
                            f"model's mirrored (right/left) actuators are {mirrored}")
    elif mirrored:
        actuator = mirrored[0]
    else:
        raise src.error(("model",), f"model {aircraft.name!r} has no mirrored (right/left) "
                        "actuator for the free-play and roll scenarios")
    gaps = {}
    for side in ("right", "left"):
        key = f"{side}_deg"
        gaps[side] = r.number(("freeplay", key), fp.get(key, 0.5), maximum=MAX_ANGLE_DEG,
                              unit="deg")
        if gaps[side] < 0.0:
            raise src.error(("freeplay", key), f"free-play half-gap must be >= 0 deg, got "
                            f"{gaps[side]:g}")
    loads = {side: r.number(("freeplay", f"preload_{side}_Nm"),
                            fp.get(f"preload_{side}_Nm", 0.0), unit="N m")
             for side in ("right", "left")}

    # [trim]
    tr = tab("trim")
    r.keys(("trim",), tr, ("aileron_command_deg", "pitch_actuator"))
    pitch_actuator = None
    if "pitch_actuator" in tr:
        pitch_actuator = r.string(("trim", "pitch_actuator"), tr["pitch_actuator"])
        names = [a.name for a in aircraft.actuators if a.name != actuator]
        if pitch_actuator not in names:
            raise src.error(("trim", "pitch_actuator"), f"unknown actuator "
                            f"{pitch_actuator!r}: expected one of {names} (not the free-play "
                            "actuator)")
    cmd = r.number(("trim", "aileron_command_deg"), tr.get("aileron_command_deg", -0.5),
                   minimum=-MAX_ANGLE_DEG, maximum=MAX_ANGLE_DEG, unit="deg")

    # [simulation]
    sim = r.table(("simulation",), top["simulation"])
    r.keys(("simulation",), sim, ("scenario", "command", "duration", "output_rate"))
    if ("scenario" in sim) == ("command" in sim):
        raise src.error(("simulation",), "give exactly one of 'scenario' or a "
                        "[simulation.command] table")
    scenario = signal = None
    times: tuple[float, ...] = ()
    values: tuple[float, ...] = ()
    if "scenario" in sim:
        scenario = r.string(("simulation", "scenario"), sim["scenario"], SCENARIOS)
    else:
        c = r.table(("simulation", "command"), sim["command"])
        base = ("simulation", "command")
        r.keys(base, c, ("signal", "times", "values"), required=("signal", "times", "values"))
        signal = r.string((*base, "signal"), c["signal"], COMMAND_SIGNALS)
        if isinstance(c["times"], list) and len(c["times"]) > MAX_COMMAND_POINTS:
            raise src.error((*base, "times"), f"{len(c['times'])} points; the limit is "
                            f"{MAX_COMMAND_POINTS}")
        times = tuple(r.number((*base, "times"), v, maximum=MAX_DURATION, unit="s")
                      for v in r.array((*base, "times"), c["times"], min_length=1))
        # the command's range: angles (deg) small, roll rates (rad/s) below MAX_ROLL_RATE
        bound, unit = ((MAX_ANGLE_DEG, "deg") if signal == "delta_cmd_anti"
                       else (MAX_ROLL_RATE, "rad/s"))
        values = tuple(r.number((*base, "values"), v, minimum=-bound, maximum=bound,
                                unit=unit)
                       for v in r.array((*base, "values"), c["values"], length=len(times)))
        if times[0] != 0.0:
            raise src.error((*base, "times"), f"must start at 0 s, got {times[0]:g}")
        for i in range(1, len(times)):
            if times[i] < times[i - 1]:
                raise src.error((*base, "times"), f"must be non-decreasing: times[{i}] = "
                                f"{times[i]:g} s after {times[i - 1]:g} s")
            if i >= 2 and times[i] == times[i - 1] == times[i - 2]:
                raise src.error((*base, "times"), f"time {times[i]:g} s appears more than "
                                "twice (a repeated time is one step)")
    duration = None
    if "duration" in sim:
        duration = r.number(("simulation", "duration"), sim["duration"], positive=True,
                            maximum=MAX_DURATION, unit="s")
    elif signal is not None:
        if times[-1] <= 0.0:
            raise src.error(("simulation", "command", "times"), "give 'duration' (s): the "
                            "command ends at 0 s")
        duration = times[-1]
    rate = r.number(("simulation", "output_rate"), sim.get("output_rate", DEFAULT_RATE),
                    positive=True, unit="Hz")
    run_time = duration
    if run_time is None and scenario is not None:
        from aeroservo.studies.scenarios import SCENARIOS as SCENARIO_CLASSES

        run_time = SCENARIO_CLASSES[scenario].default_duration
    if run_time is not None:
        rate_key = ("simulation", "output_rate" if "output_rate" in sim else "duration"
                    if "duration" in sim else "output_rate")
        intervals = run_time * rate
        if intervals > MAX_SAMPLES:
            raise src.error(rate_key, f"{run_time:g} s at {rate:g} Hz is more than "
                            f"{MAX_SAMPLES} samples")
        if round(intervals) < MIN_INTERVALS:
            raise src.error(rate_key, f"{run_time:g} s at {rate:g} Hz gives "
                            f"{max(round(intervals), 1) + 1} output samples; need at least "
                            f"{MIN_INTERVALS + 1} (the LCO analysis takes the second half)")

    closed = (scenario != "open-loop-step") if scenario is not None else signal == "p_cmd"
    # [controller]
    ct = tab("controller")
    r.keys(("controller",), ct, ("sensor", "design", "kp", "ki", "gain_margin_db",
                                 "phase_margin_deg"))
    sensors = [x.name for x in aircraft.sensors]
    sensor = r.string(("controller", "sensor"), ct.get("sensor", "roll_rate"))
    if sensor not in sensors:
        raise src.error(("controller", "sensor") if "sensor" in ct else ("model",),
                        f"unknown sensor {sensor!r}: the model's sensors are {sensors}")
    design: str | None = "auto"
    kp = ki = None
    if "kp" in ct or "ki" in ct:
        if "design" in ct:
            raise src.error(("controller", "design"), "give either design = \"auto\" or "
                            "fixed gains kp, ki, not both")
        for k in ("gain_margin_db", "phase_margin_deg"):
            if k in ct:
                raise src.error(("controller", k), "applies to design = \"auto\" only")
        for k in ("kp", "ki"):
            if k not in ct:
                raise src.error(("controller",), f"fixed gains need both kp and ki "
                                f"(missing {k!r})")
        kp = r.number(("controller", "kp"), ct["kp"], positive=True, maximum=MAX_GAIN,
                      unit="rad per rad/s")
        ki = r.number(("controller", "ki"), ct["ki"], minimum=0.0, maximum=MAX_GAIN,
                      unit="rad per rad")
        design = None
    elif "design" in ct:
        r.string(("controller", "design"), ct["design"], ("auto",))
    gm = r.number(("controller", "gain_margin_db"), ct.get("gain_margin_db", 6.0),
                  positive=True, maximum=MAX_GAIN_MARGIN_DB, unit="dB")
    pm = r.number(("controller", "phase_margin_deg"), ct.get("phase_margin_deg", 45.0),
                  positive=True, unit="deg")
    if pm >= 180.0:
        raise src.error(("controller", "phase_margin_deg"), f"must be < 180 deg, got {pm:g}")

    # [outputs]
    out = tab("outputs")
    r.keys(("outputs",), out, ("signals", "angles", "csv"))
    units, default = signal_table(aircraft, actuator)
    available = available_signals(aircraft, actuator, closed)
    if "signals" in out:
        sigs = r.strings(("outputs", "signals"), out["signals"], min_length=1)
        for s in sigs:
            if s not in available:
                extra = " (closed-loop runs only)" if s in CLOSED_LOOP_ONLY else ""
                raise src.error(("outputs", "signals"), f"unknown signal {s!r}{extra}; "
                                f"available: {list(available)}")
        if len(set(sigs)) != len(sigs):
            raise src.error(("outputs", "signals"), "repeated signal")
        signals = tuple(sigs)
    else:
        signals = tuple(s for s in default if s in available)
    angles = r.string(("outputs", "angles"), out.get("angles", "rad"), ("rad", "deg"))
    csv = r.boolean(("outputs", "csv"), out.get("csv", True))

    return CaseSpec(path=src.path, model_name=model_name, model_file=model_file,
                    speeds=speeds, density=density, gap_right_deg=gaps["right"],
                    gap_left_deg=gaps["left"], aileron_command_deg=cmd, actuator=actuator,
                    sensor=sensor, pitch_actuator=pitch_actuator, units=units, design=design,
                    kp=kp, ki=ki, gain_margin_db=gm, phase_margin_deg=pm, scenario=scenario,
                    command_signal=signal, command_times=times, command_values=values,
                    duration=duration, output_rate=rate, signals=signals, angles=angles,
                    csv=csv, inputs=src.data, preload_right_Nm=loads["right"],
                    preload_left_Nm=loads["left"])
