"""An aircraft case file (:mod:`aeroservo.studies.case_file`) as the target of an LCO map: its
axes are keys of the case (airspeed, density, the free play and the preload of each side,
the trim command, fixed controller gains) and each point is the case with those keys
replaced, run as ``aeroservo run`` runs it (plants, 1-g trim, controller, scenario or command:
:mod:`aeroservo.studies.cases`); for the harmonic-balance engine the same loop in the frequency
domain (:func:`~aeroservo.studies.harmonic.scenario_harmonic_plant`, on the tabulated GAFs or
on the rational approximation the simulation integrates)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import PurePath

import numpy as np

from aeroservo._checks import MAX_ANGLE_DEG, MAX_DENSITY, MAX_SPEED
from aeroservo.errors import ModelError
from aeroservo.studies.case_file import (
    MAX_GAIN,
    CaseSpec,
    available_signals,
    check_speed,
)
from aeroservo.studies.lco_map.axes import AxisRule
from aeroservo.studies.lco_map.simulation_engine import SimulationSetup

__all__ = ["AIRCRAFT_AERODYNAMICS", "AIRCRAFT_AXES", "AircraftTarget"]

#: the aerodynamics of an aircraft's harmonic balance: the tabulated GAFs interpolated in k
#: (default) or the rational approximation of the time simulation
AIRCRAFT_AERODYNAMICS = ("tabulated", "rfa")

#: the axes of an aircraft map: a case key (table.key, the case file's unit) -> the
#: CaseSpec field it replaces
AIRCRAFT_AXES: dict[str, AxisRule] = {r.name: r for r in (
    AxisRule("flight.speed", "m/s", maximum=MAX_SPEED, positive=True, description="airspeed"),
    AxisRule("flight.density", "kg/m^3", maximum=MAX_DENSITY, positive=True,
             description="air density"),
    AxisRule("freeplay.right_deg", "deg", minimum=0.0, maximum=MAX_ANGLE_DEG,
             description="free-play half-gap of the right actuator"),
    AxisRule("freeplay.left_deg", "deg", minimum=0.0, maximum=MAX_ANGLE_DEG,
             description="free-play half-gap of the left actuator"),
    AxisRule("freeplay.preload_right_Nm", "N m", description="preload (constant hinge "
             "moment, the sign of the plant's M_<a>_right) on the right surface"),
    AxisRule("freeplay.preload_left_Nm", "N m", description="preload (constant hinge "
             "moment, the sign of the plant's M_<a>_left) on the left surface"),
    AxisRule("trim.aileron_command_deg", "deg", minimum=-MAX_ANGLE_DEG,
             maximum=MAX_ANGLE_DEG, description="symmetric command of the free-play "
             "actuator in the 1-g trim"),
    AxisRule("controller.kp", "rad per rad/s", maximum=MAX_GAIN, positive=True,
             description="proportional gain of the PI roll-rate controller"),
    AxisRule("controller.ki", "rad per rad", minimum=0.0, maximum=MAX_GAIN,
             description="integral gain of the PI roll-rate controller"),
)}
_FIELDS = {"flight.speed": "speeds", "flight.density": "density",
           "freeplay.right_deg": "gap_right_deg", "freeplay.left_deg": "gap_left_deg",
           "freeplay.preload_right_Nm": "preload_right_Nm",
           "freeplay.preload_left_Nm": "preload_left_Nm",
           "trim.aileron_command_deg": "aileron_command_deg", "controller.kp": "kp",
           "controller.ki": "ki"}


@dataclass(frozen=True)
class AircraftTarget:
    """A validated case file (one flight condition) whose keys a map replaces.

    Attributes
    ----------
    case : the case, its ``speeds`` a single speed (the value of a map that does not sweep
        ``flight.speed``).
    model_key : what identifies the model's content (a built-in name, or the hash of the
        model file and its side file).
    """

    case: CaseSpec
    model_key: str

    def __post_init__(self) -> None:
        if len(self.case.speeds) != 1:
            raise ModelError(f"{self.case.path}: [flight] give one speed for a map (sweep "
                             "speeds with the axis flight.speed), got "
                             f"{list(self.case.speeds)}")

    @property
    def model(self) -> str:
        return self.case.model_name or str(self.case.model_file)

    @property
    def axis_rules(self) -> Mapping[str, AxisRule]:
        return AIRCRAFT_AXES

    @property
    def signal_units(self) -> Mapping[str, str]:
        return dict(self.case.units)

    @property
    def default_signals(self) -> tuple[str, ...]:
        return tuple(self.case.signals)

    def available_signals(self) -> tuple[str, ...]:
        from aeroservo.models.registry import resolve_model

        aircraft = resolve_model(self.case.model_name or self.case.model_file)
        return available_signals(aircraft, self.case.actuator, self.case.closed_loop)

    def content(self) -> object:
        """What determines a case besides the point: the model's content and the case's
        fields (not the file's path)."""
        return (self.model_key, dataclasses.replace(self.case, path=PurePath("case.toml"),
                                                     model_file=None))

    def check_axes(self, names: tuple[str, ...]) -> None:
        """ModelError for axes the case cannot vary: controller gains without fixed gains
        in a closed-loop case; speeds outside the model's aerodynamics are checked per
        value (:meth:`check_value`)."""
        gains = [n for n in names if n.startswith("controller.")]
        if gains and (not self.case.closed_loop or self.case.design is not None):
            raise ModelError(f"axis {gains[0]!r}: the case has no fixed PI gains (give "
                             "[controller] kp and ki in a closed-loop case)")

    def check_value(self, name: str, value: float) -> None:
        """ModelError for a value the model cannot run (a speed below its aerodynamics)."""
        if name == "flight.speed":
            from aeroservo.models.registry import resolve_model

            aircraft = resolve_model(self.case.model_name or self.case.model_file)
            check_speed(aircraft, value, f"axis {name!r}")

    def case_at(self, point: Mapping[str, float]) -> CaseSpec:
        """The case with the point's keys replaced."""
        changes: dict = {}
        for name, value in point.items():
            field = _FIELDS[name]
            changes[field] = (float(value),) if field == "speeds" else float(value)
        return dataclasses.replace(self.case, **changes)

    def simulation(self, point: Mapping[str, float], *, duration: float | None,
                   time_step: float | None) -> SimulationSetup:
        """The run of the case at ``point`` (:func:`aeroservo.studies.cases.run_case`'s
        set-up: plants, trim, controller, scenario or command), ``duration`` (default the
        case's) in steps of ``time_step`` (default 1 / the case's output rate)."""
        from aeroservo.studies.cases import _setup, _study, case_plants

        spec = self.case_at(point)
        if duration is not None:
            spec = dataclasses.replace(spec, duration=duration)
        plants = case_plants(spec)
        study = _study(spec, plants, spec.speeds[0])
        system, elements, inputs, dur, _ = _setup(spec, study)
        step = 1.0 / spec.output_rate if time_step is None else time_step
        n = max(round(dur / step), 1)
        t = np.linspace(0.0, dur, n + 1)
        return SimulationSetup(system=system, t=t, x0=None, elements=elements, inputs=inputs)


    def freeplay_signals(self) -> tuple[str, ...]:
        """The signals read by the free-play elements of :meth:`simulation`: the spring
        deformations of the free-play actuator's right and left sides (Eq. 8)."""
        from aeroservo.studies.scenarios import SIDES

        return tuple(f"delta_s_{self.case.actuator}_{side}" for side in SIDES)

    def harmonic(self, point: Mapping[str, float], *, aerodynamics: str,
                 signals: Sequence[str]):
        """The harmonic-balance problem at ``point``
        (:class:`~aeroservo.studies.lco_map.harmonic_engine.HarmonicSetup`): the case's
        scenario at the point (plants, trim, controller as :meth:`simulation` builds them)
        seen by its free-play elements
        (:func:`~aeroservo.studies.harmonic.scenario_harmonic_plant`) on the tabulated GAFs
        (``aerodynamics = "tabulated"``) or the rational approximation (``"rfa"``),
        recovering ``signals``; ModelError for a case without a periodic scenario (a command
        history)."""
        from aeroservo.studies.cases import _setup, _study, case_plants
        from aeroservo.studies.harmonic import (
            RationalAero,
            TabulatedAero,
            scenario_harmonic_plant,
        )
        from aeroservo.studies.lco_map.harmonic_engine import HarmonicSetup
        from aeroservo.studies.lco_prediction import PERIODIC_SCENARIOS

        if aerodynamics not in AIRCRAFT_AERODYNAMICS:
            raise ModelError(f"aerodynamics: an aircraft offers {list(AIRCRAFT_AERODYNAMICS)}, "
                             f"got {aerodynamics!r}")
        spec = self.case_at(point)
        if spec.scenario not in PERIODIC_SCENARIOS:
            has = "a command history" if spec.scenario is None else repr(spec.scenario)
            raise ModelError(f"harmonic balance needs a periodic steady state: [simulation] "
                             f"scenario {' or '.join(map(repr, PERIODIC_SCENARIOS))}, the case "
                             f"has {has}")
        study = _study(spec, case_plants(spec), spec.speeds[0])
        system, elements, _, _, _ = _setup(spec, study)
        aero = TabulatedAero() if aerodynamics == "tabulated" else RationalAero()
        plant = scenario_harmonic_plant(spec.scenario, study, aero=aero,
                                        outputs=tuple(signals))
        mine = [(e.output, e.input) for e in plant.elements]
        if mine != [(e.output, e.input) for e in elements]:
            raise ModelError(f"harmonic plant of {spec.scenario!r}: its elements {mine} are not "
                             f"the simulation's")
        return HarmonicSetup(plant=plant, system=system, elements=tuple(elements))
