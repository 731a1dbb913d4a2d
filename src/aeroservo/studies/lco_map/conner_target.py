"""The Conner section (:mod:`aeroservo.models.conner`) as the target of an LCO map: its axes
(airspeed or speed ratio U/U_F, free-play half-gap, flap preload, initial disturbance, air
density), the
free-play simulation of one point (:meth:`~aeroservo.models.conner.ConnerSection.simulate`'s
set-up: the disconnected plant closed by the flap free play, released from
alpha(0) = disturbance x gap) and its harmonic-balance problem (the same plant and free play
in the frequency domain: on the exact Theodorsen matrix, or on the rational approximation
the simulation integrates)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo._checks import MAX_ANGLE_DEG, MAX_DENSITY, MAX_SPEED
from aeroservo.errors import ModelError
from aeroservo.models.conner import DISTURBANCE, DURATION, TIME_STEP, ConnerParameters
from aeroservo.studies.lco_map.axes import AxisRule
from aeroservo.studies.lco_map.simulation_engine import SimulationSetup

__all__ = ["CONNER_AERODYNAMICS", "CONNER_AXES", "CONNER_SIGNALS", "ConnerTarget"]

#: the axes a Conner map may sweep (and the inputs ``[map.fixed]`` may set)
CONNER_AXES: dict[str, AxisRule] = {r.name: r for r in (
    AxisRule("speed_mps", "m/s", maximum=MAX_SPEED, positive=True, description="airspeed"),
    AxisRule("speed_ratio", "-", maximum=MAX_SPEED, positive=True,
             description="airspeed over the reference flutter speed U/U_F"),
    AxisRule("gap_deg", "deg", maximum=MAX_ANGLE_DEG, positive=True,
             description="free-play half-gap of the flap"),
    AxisRule("preload_Nmpm", "N m/m", description="preload of the flap: a constant hinge "
             "moment per metre of span, positive in the sense of beta"),
    AxisRule("disturbance", "-", minimum=-1e6, maximum=1e6, nonzero=True,
             description="initial pitch over the half-gap, alpha(0)/delta"),
    AxisRule("density_kgpm3", "kg/m^3", maximum=MAX_DENSITY, positive=True,
             description="air density"),
)}
#: the section's outputs and their units
CONNER_SIGNALS = {"h": "m", "alpha": "rad", "beta": "rad", "h_dot": "m/s",
                  "alpha_dot": "rad/s", "beta_dot": "rad/s", "delta_flap": "rad"}

#: the aerodynamics of the section's harmonic balance: the exact Theodorsen matrix (default)
#: or the rational approximation of the time simulation
CONNER_AERODYNAMICS = ("theodorsen", "rfa")

#: sections by parameters, one build (RFA fit) per process
_SECTIONS: dict[ConnerParameters, object] = {}


def _section(params: ConnerParameters):
    if params not in _SECTIONS:
        from aeroservo.models.conner import build_conner

        _SECTIONS[params] = build_conner(params)
    return _SECTIONS[params]


@dataclass(frozen=True)
class ConnerTarget:
    """Conner's section at the inputs of one map.

    Attributes
    ----------
    parameters : the section's physical parameters.
    reference_speed : U_F of the ``speed_ratio`` axis, m/s.
    fixed : the inputs that are not swept (names of :data:`CONNER_AXES`); the speed (either
        one) must be given here or be an axis; ``gap_deg`` defaults to the model's half-gap,
        ``preload_Nmpm`` to 0, ``disturbance`` to
        :data:`~aeroservo.models.conner.DISTURBANCE`, ``density_kgpm3`` to the model's.
    """

    parameters: ConnerParameters
    reference_speed: float
    fixed: tuple[tuple[str, float], ...] = ()

    model = "conner1997"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.reference_speed) and self.reference_speed > 0.0):
            raise ModelError(f"reference_speed: expected a positive speed (m/s), got "
                             f"{self.reference_speed!r}")
        for name, value in self.fixed:
            rule = CONNER_AXES.get(name)
            if rule is None:
                raise ModelError(f"unknown input {name!r} of model conner1997 (known: "
                                 f"{list(CONNER_AXES)})")
            why = rule.check(value)
            if why is not None:
                raise ModelError(f"{name}: {why}")

    # -- what the map machinery asks -------------------------------------------------------
    @property
    def axis_rules(self) -> Mapping[str, AxisRule]:
        return CONNER_AXES

    @property
    def signal_units(self) -> Mapping[str, str]:
        return CONNER_SIGNALS

    @property
    def default_signals(self) -> tuple[str, ...]:
        return ("beta", "alpha", "h")

    def content(self) -> object:
        """What determines a case besides the point (hashed into each case's key)."""
        return (self.model, self.parameters, self.reference_speed, self.fixed)

    def check_axes(self, names: tuple[str, ...]) -> None:
        """ModelError when the swept ``names`` and the fixed inputs do not determine every
        case (no speed) or give one input twice."""
        fixed = dict(self.fixed)
        both = sorted(set(names) & set(fixed))
        if both:
            raise ModelError(f"{both[0]!r} is both an axis and a fixed input")
        speeds = [n for n in (*names, *fixed) if n in ("speed_mps", "speed_ratio")]
        if len(speeds) != 1:
            raise ModelError("give exactly one airspeed, speed_mps or speed_ratio, as an axis "
                             f"or a fixed input (got {speeds or 'none'})")

    def inputs(self, point: Mapping[str, float]) -> dict[str, float]:
        """Every input of the case at ``point``: speed (m/s), gap (rad), preload (N m per m
        of span), disturbance, density (kg/m^3)."""
        p = {**dict(self.fixed), **point}
        speed = p["speed_mps"] if "speed_mps" in p else p["speed_ratio"] * self.reference_speed
        return {"speed": float(speed),
                "gap": math.radians(p["gap_deg"]) if "gap_deg" in p else self.parameters.delta,
                "preload": float(p.get("preload_Nmpm", 0.0)),
                "disturbance": float(p.get("disturbance", DISTURBANCE)),
                "density": float(p.get("density_kgpm3", self.parameters.rho))}

    def simulation(self, point: Mapping[str, float], *, duration: float | None,
                   time_step: float | None) -> SimulationSetup:
        """The free-play simulation at ``point``: the disconnected plant at the point's speed
        and density, the flap free play of its gap and preload, released at rest from
        alpha(0) = disturbance x gap; ``duration`` (default
        :data:`~aeroservo.models.conner.DURATION`) in steps of ``time_step`` (default
        :data:`~aeroservo.models.conner.TIME_STEP`)."""
        x = self.inputs(point)
        section = _section(self.parameters)
        if x["density"] != self.parameters.rho:
            section = dataclasses.replace(
                section, params=dataclasses.replace(self.parameters, rho=x["density"]))
        dur = DURATION if duration is None else duration
        step = TIME_STEP if time_step is None else time_step
        if step > dur / 10.0:
            raise ModelError(f"time_step_s: {step:g} s is too coarse for a duration of "
                             f"{dur:g} s (need at most duration / 10)")
        n = round(dur / step)
        t = np.linspace(0.0, n * step, n + 1)
        plant = section.plant(x["speed"], "disconnected")
        x0 = section.initial_state(plant, alpha=x["disturbance"] * x["gap"])
        return SimulationSetup(system=plant, t=t, x0=x0,
                               elements=[section.freeplay(x["gap"], x["preload"])])

    def freeplay_signals(self) -> tuple[str, ...]:
        """The signals read by the free-play elements of :meth:`simulation` (the flap's)."""
        return (_section(self.parameters).freeplay().output,)

    def harmonic(self, point: Mapping[str, float], *, aerodynamics: str,
                 signals: Sequence[str]):
        """The harmonic-balance problem at ``point``
        (:class:`~aeroservo.studies.lco_map.harmonic_engine.HarmonicSetup`): the elements and
        the disconnected plant of :meth:`simulation` (the initial disturbance plays no
        part), in the frequency domain on the exact Theodorsen matrix at the point's speed
        and density (``aerodynamics = "theodorsen"``,
        :class:`~aeroservo.models.conner.harmonic.TheodorsenHarmonicPlant`, the rates
        :math:`i k\\omega` times the displacements) or on its rational approximation
        (``"rfa"``, :class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant`), recovering
        ``signals``."""
        from aeroservo.analysis.harmonic import StateSpaceHarmonicPlant
        from aeroservo.models.conner.harmonic import TheodorsenHarmonicPlant
        from aeroservo.studies.lco_map.harmonic_engine import HarmonicSetup

        if aerodynamics not in CONNER_AERODYNAMICS:
            raise ModelError(f"aerodynamics: the Conner section offers "
                             f"{list(CONNER_AERODYNAMICS)}, got {aerodynamics!r}")
        setup = self.simulation(point, duration=None, time_step=None)
        elements = tuple(setup.elements)
        if aerodynamics == "rfa":
            plant = StateSpaceHarmonicPlant(setup.system, elements, tuple(signals))
        else:
            if len(elements) != 1:
                raise ModelError(f"conner1997: the Theodorsen harmonic plant takes the flap's "
                                 f"free play alone, the set-up has {len(elements)} elements")
            x = self.inputs(point)
            params = dataclasses.replace(self.parameters, rho=x["density"])
            plant = _SectionSignals(TheodorsenHarmonicPlant(params, x["speed"], elements[0]),
                                    tuple(signals))
        return HarmonicSetup(plant=plant, system=setup.system, elements=elements)


#: the section's signals on the Theodorsen plant: (its output (h, alpha, beta), d/dt order)
_THEODORSEN_SIGNALS = {"h": ("h", 0), "alpha": ("alpha", 0), "beta": ("beta", 0),
                       "delta_flap": ("beta", 0), "h_dot": ("h", 1),
                       "alpha_dot": ("alpha", 1), "beta_dot": ("beta", 1)}


@dataclass(frozen=True, eq=False)
class _SectionSignals:
    """:class:`~aeroservo.models.conner.harmonic.TheodorsenHarmonicPlant` recovering any of
    :data:`CONNER_SIGNALS`: ``delta_flap`` is the flap rotation ``beta`` (the free play's
    signal), a rate the displacement's response times :math:`i\\omega` (mean 0); the
    element side (``harmonic``, ``mean``) is the base plant's."""

    base: object
    outputs: tuple[str, ...]

    def __post_init__(self) -> None:
        bad = [s for s in self.outputs if s not in _THEODORSEN_SIGNALS]
        if bad:
            raise ModelError(f"conner1997 harmonic plant: unknown signal {bad[0]!r} (known: "
                             f"{list(_THEODORSEN_SIGNALS)})")

    @property
    def elements(self) -> tuple:
        return self.base.elements

    def harmonic(self, omega: float) -> np.ndarray:
        return self.base.harmonic(omega)

    def harmonic_derivative(self, omega: float) -> np.ndarray:
        return self.base.harmonic_derivative(omega)

    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        return self.base.mean()

    def _rows(self) -> list[tuple[int, int]]:
        dofs = tuple(self.base.outputs)
        return [(dofs.index(_THEODORSEN_SIGNALS[s][0]), _THEODORSEN_SIGNALS[s][1])
                for s in self.outputs]

    def output_harmonic(self, omega: float) -> np.ndarray:
        g = np.asarray(self.base.output_harmonic(omega), dtype=complex)
        rows = [g[i] * (1j * omega) ** order for i, order in self._rows()]
        return np.array(rows, dtype=complex).reshape(len(rows), g.shape[1])

    def output_mean(self) -> tuple[np.ndarray, np.ndarray]:
        g0, y0 = self.base.output_mean()
        g0, y0 = np.asarray(g0, float), np.asarray(y0, float)
        rows = self._rows()
        return (np.array([g0[i] if order == 0 else np.zeros(g0.shape[1])
                          for i, order in rows]).reshape(len(rows), g0.shape[1]),
                np.array([y0[i] if order == 0 else 0.0 for i, order in rows]))
