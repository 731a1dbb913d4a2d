"""Maneuver studies (reference paper Secs. IV-VI, Figs. 4, 6-8), generic over an aircraft.

A :class:`ManeuverStudy` holds what the scenarios at one flight condition share: the
asymmetric plant with the *roll actuator* (a mirrored actuator, ``aileron`` on the UAV) free
and every other actuator connected, the 1-g trim with that actuator's free play, and the PI
roll-rate design from a named roll-rate sensor. Scenarios are objects (:class:`Scenario`);
the paper's four are instances in :data:`SCENARIOS`.

Every scenario starts from the trimmed 1-g level flight (:func:`aeroservo.studies.trim.
trim_aircraft`, free play included, commanded symmetric aileron -0.5 deg) and is simulated
relative to it (Eq. 11): zero initial states and inputs, the free play of each aileron
shifted by its trimmed spring deformation (:meth:`aeroservo.nonlinear.FreePlay.trimmed`).
The two actuators may have different half-gaps (``gap_deg=(right, left)``): the trim is then
the asymmetric one, with the differential aileron command that balances the rolling moment
(the trim's ``differential``, part of the trimmed state, so the deviation inputs still start
at zero), and each aileron's free play has its own gap about its own trimmed deformation (a
zero gap: the connected spring on that side). A preload of each side (``preload_Nm``, a
constant hinge moment on the surface, N m, the sign of the ``M_<a>_<side>`` inputs) is part
of the trimmed equilibrium (:func:`~aeroservo.studies.trim.trim_aircraft`): it moves the
trimmed deformation, and each side's deviation law is its total law (spring, gap, preload)
about it.
The linear part is the asymmetric plant (Eq. 9, Minimum-State aerodynamics, actuators
disconnected) joined with the third-order actuators, and for the closed-loop cases the
reference model and the PI roll-rate controller (:mod:`aeroservo.control`); the free play
closes the loop through the hinge-moment inputs ``M_<a>_right``/``M_<a>_left`` on the spring
deformations ``delta_s_<a>_right``/``_left`` = delta_a - delta_c (Eq. 8), ``<a>`` the roll
actuator. The whole system
is then integrated by the exact event-driven :func:`aeroservo.nonlinear.simulate`.

Scenarios:

* ``open-loop-step`` (Fig. 4): an antisymmetric step actuator command, sized from the linear
  static response so that the right aileron's spring ends unloaded (the middle of its
  free-play zone); expected an asymmetric LCO, right aileron slightly beyond the zone, left
  much smaller.
* ``roll-step-linear`` (Fig. 6): closed loop, no free play, roll-rate step 1 rad/s.
* ``roll-step-freeplay`` (Fig. 7): the same with free play.
* ``roll-maneuver`` (Fig. 8): a 100 s pilot command in which each aileron passes the
  centre of its free-play zone slowly (a 30 s ramp) and quickly (a 2 s ramp).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from aeroservo._checks import positive_number, real_number
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.nonlinear import FreePlay, simulate
from aeroservo.nonlinear.lco import analyze_lco, oscillation_episodes

__all__ = ["SCENARIOS", "ManeuverStudy", "OpenLoopStep", "RollManeuver", "RollStep", "Scenario",
           "ScenarioResult", "ScenarioSetup", "lco_speed_sweep", "maneuver_study",
           "run_scenario", "scenario_setup", "zone_commands"]

SIDES = ("right", "left")
DEFAULT_SPEED = 25.0
DEFAULT_GAP_DEG = 0.5
DEFAULT_AILERON_DEG = -0.5
SAMPLE_RATE = 500.0  # output samples per second (100 per LCO cycle at 5 Hz)


@dataclass(frozen=True, eq=False)
class ManeuverStudy:
    """What every scenario at one flight condition shares: plant, trim, controller design."""

    plants: object
    speed: float
    gap: float  #: free-play half-gap of the right actuator (rad; both when gap_left is None)
    aileron_command: float
    k_theta: float  #: stiffness added to the free-play basis (N m/rad)
    plant: object  #: asymmetric plant, the roll actuator disconnected, the others connected
    trim: object  #: TrimResult with free play
    design: object  #: PIDesign
    disconnected_root_hz: float  #: frequency of the disconnected plant's unstable root
    disconnected_flutter: tuple[float, float] | None  #: (m/s, Hz) symmetric, actuator free
    gap_left: float | None = None  #: half-gap of the left actuator (rad); None: ``gap``
    actuator: str = "aileron"  #: the roll actuator (mirrored)
    roll_rate: str = "roll_rate"  #: the roll-rate sensor
    #: (right, left) preloads of the roll actuator's surfaces (N m, the sign of the plant's
    #: hinge-moment inputs), part of the trim
    preload: tuple[float, float] = (0.0, 0.0)

    def key(self, side: str) -> str:
        """Signal key of the roll actuator's ``side``: ``<actuator>_<side>``."""
        if side not in SIDES:
            raise ModelError(f"side {side!r}: expected 'right' or 'left'")
        return f"{self.actuator}_{side}"

    def gap_of(self, side: str) -> float:
        """Free-play half-gap (rad) of the ``side`` ("right" or "left") actuator."""
        if side == "right":
            return self.gap
        if side == "left":
            return self.gap if self.gap_left is None else self.gap_left
        raise ModelError(f"side {side!r}: expected 'right' or 'left'")

    def preload_of(self, side: str) -> float:
        """Preload (N m) of the ``side`` ("right" or "left") surface."""
        if side not in SIDES:
            raise ModelError(f"side {side!r}: expected 'right' or 'left'")
        return float(self.preload[SIDES.index(side)])

    @property
    def gaps(self) -> tuple[float, float]:
        """(right, left) half-gaps (rad)."""
        return self.gap_of("right"), self.gap_of("left")

    @property
    def zone_side(self) -> str:
        """The side whose free-play zone the step and maneuver commands are sized for:
        the right one, or the left one where the right has no free play."""
        return "right" if self.gap > 0.0 or self.gap_of("left") == 0.0 else "left"

    @property
    def load_outputs(self) -> tuple[str, ...]:
        """The load-station and sensor-node acceleration outputs of the plant
        (:mod:`aeroservo.studies.lco_loads`)."""
        from aeroservo.studies.lco_loads import load_signals

        return load_signals(self.plants, self.plant)

    @property
    def outputs(self) -> tuple[str, ...]:
        """The outputs recorded in every scenario."""
        a = self.plants.aircraft.actuator(self.actuator)
        keys = [self.key(s) for s in SIDES]
        return ("p_ref", self.roll_rate, "delta_cmd", *[f"delta_c_{k}" for k in keys],
                *[f"delta_s_{k}" for k in keys], *[f"delta_a_{k}" for k in keys],
                *[f"HM_{a.hinge_moment}_{s}" for s in SIDES], *self.load_outputs)


@dataclass(frozen=True, eq=False)
class ScenarioSetup:
    """What a scenario simulates: the linear system, free-play elements, input signals,
    duration (s) and a description of the command."""

    system: object
    elements: list
    inputs: dict
    duration: float
    command: dict


@dataclass(frozen=True, eq=False)
class ScenarioResult:
    """One scenario: the time history and its LCO and tracking summary."""

    scenario: str
    study: ManeuverStudy
    result: object  #: SimulationResult
    command: dict  #: description of the command (amplitude, times)
    lco: list = field(default_factory=list)
    passes: list = field(default_factory=list)
    roll_rate_tracking_rms: float | None = None
    step_response: dict | None = None  #: roll-rate steps: final value and 5 % settling time
    #: loads, sensor-node accelerations and free-play hinge moments over the LCO window
    #: (:func:`aeroservo.studies.lco_loads.lco_load_summary`), by signal name
    loads: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        s = self.study
        m = s.design.margins.as_dict() if s.design is not None else None
        return {
            "scenario": self.scenario, "speed": s.speed, "actuator": s.actuator,
            "gap_deg": math.degrees(s.gap) if s.gaps[0] == s.gaps[1]
            else [math.degrees(g) for g in s.gaps],
            "differential_command_deg": None if s.trim.differential is None
            else math.degrees(s.trim.differential),
            "aileron_command_deg": math.degrees(s.aileron_command),
            # (right, left) preloads, N m, only when there are any (the layout is pinned)
            **({"preload_Nm": list(s.preload)} if any(s.preload) else {}),
            "trim": {a.name: {"region": a.region, "delta_s_deg": math.degrees(a.delta_s),
                              "delta_t_deg": math.degrees(a.delta_t),
                              "command_deg": math.degrees(a.command),
                              "gap_deg": None if a.gap is None else math.degrees(a.gap),
                              "hinge_moment": a.moment}
                     for a in s.trim.actuators},
            "alpha_deg": s.trim.alpha_deg,
            "command": self.command, "lco": self.lco, "passes": self.passes,
            "loads": self.loads,
            "roll_rate_tracking_rms": self.roll_rate_tracking_rms,
            "step_response": self.step_response,
            "margins": m, "controller": None if s.design is None else {
                "kp": s.design.kp, "ki": s.design.ki},
            "disconnected_root_hz": s.disconnected_root_hz,
            "disconnected_flutter": None if s.disconnected_flutter is None else {
                "speed": s.disconnected_flutter[0],
                "frequency_hz": s.disconnected_flutter[1]},
            "status": self.result.status, "events": len(self.result.events),
        }


def _study_gaps(gap_deg) -> tuple[float, float]:
    """(right, left) half-gaps (rad) from one value (> 0) or a (right, left) pair (each
    >= 0, not both zero)."""
    if isinstance(gap_deg, tuple | list):
        if len(gap_deg) != 2:
            raise ModelError(f"gap_deg {gap_deg!r}: expected one half-gap or a (right, left) "
                             "pair (deg)")
        out = []
        for side, g in zip(SIDES, gap_deg, strict=True):
            v = real_number(f"gap_deg ({side} free-play half-gap, deg)", g)
            if v < 0.0:
                raise ModelError(f"gap_deg ({side} free-play half-gap, deg): expected a "
                                 f"finite value >= 0, got {v}")
            out.append(math.radians(v))
        if out[0] == out[1] == 0.0:
            raise ModelError("gap_deg: both half-gaps zero (no free play: use "
                             "roll-step-linear or a linear simulation)")
        return out[0], out[1]
    g = math.radians(positive_number("gap_deg (free-play half-gap, deg)", gap_deg))
    return g, g


def _study_preloads(preload_nm) -> tuple[float, float]:
    """(right, left) preloads (N m) from one value (both sides) or a (right, left) pair."""
    if isinstance(preload_nm, tuple | list):
        if len(preload_nm) != 2:
            raise ModelError(f"preload_Nm {preload_nm!r}: expected one preload or a (right, "
                             "left) pair (N m)")
        return (real_number("preload_Nm (right preload, N m)", preload_nm[0]),
                real_number("preload_Nm (left preload, N m)", preload_nm[1]))
    p = real_number("preload_Nm (preload, N m)", preload_nm)
    return p, p


def _roll_actuator(aircraft, name: str | None):
    if name is None:
        mirrored = [a for a in aircraft.actuators if a.mirrored]
        if not mirrored:
            raise ModelError(f"aircraft {aircraft.name!r}: the maneuver scenarios need a "
                             "mirrored (right/left) roll actuator; it has none")
        return mirrored[0]
    a = aircraft.actuator(name)
    if not a.mirrored:
        raise ModelError(f"roll actuator {name!r}: must be a mirrored (right/left) actuator")
    return a


def maneuver_study(plants=None, *, speed: float = DEFAULT_SPEED,
                   gap_deg: float | tuple[float, float] = DEFAULT_GAP_DEG,
                   aileron_command_deg: float = DEFAULT_AILERON_DEG,
                   actuator: str | None = None, roll_rate: str = "roll_rate",
                   design=None, pitch_actuator: str | None = None,
                   preload_Nm: float | tuple[float, float] = 0.0) -> ManeuverStudy:
    """Plant, trim with free play and PI design at one speed (m/s).

    Parameters
    ----------
    plants : :class:`~aeroservo.ase.plants.AircraftPlants` with
        ``rfa="minimum_state"`` (the UAV's, built when None).
    gap_deg : the roll actuator's free-play half-gap, one for both sides or (right, left);
        unequal ones are trimmed on the asymmetric route (differential command balancing the
        rolling moment).
    aileron_command_deg : the roll actuator's symmetric trim command (deg).
    actuator : the roll actuator (default: the aircraft's first mirrored actuator); every
        other actuator is connected at its nominal stiffness.
    roll_rate : the roll-rate sensor.
    design : a PIDesign to use instead of designing one (:func:`design_pi`).
    pitch_actuator : an actuator (e.g. an elevator) whose symmetric command trims the
        aircraft in pitch, for an aircraft without a kinematic trim control
        (:func:`~aeroservo.studies.trim.trim_aircraft`).
    preload_Nm : constant hinge moment on the roll actuator's surfaces (N m, in the sign of
        the plant's ``M_<a>_right`` / ``M_<a>_left`` inputs), one for both sides or (right,
        left); part of the 1-g trim (unequal ones: the asymmetric route).
    """
    from aeroservo.control.design import design_pi
    from aeroservo.studies.flutter import flutter_study
    from aeroservo.studies.trim import trim_aircraft

    speed = positive_number("speed (m/s)", speed)
    gap, gap_left = _study_gaps(gap_deg)
    loads = _study_preloads(preload_Nm)
    cmd = math.radians(real_number("aileron_command_deg", aileron_command_deg))
    if plants is None:
        from aeroservo.ase.plants import aircraft_plants
        from aeroservo.models import build_uav

        plants = aircraft_plants(build_uav(), rfa="minimum_state")
    ac = plants.aircraft
    act = _roll_actuator(ac, actuator)
    ac.sensor(roll_rate)
    config = f"{act.name} disconnected" if len(ac.actuators) > 1 else "disconnected"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        plant = plants.asymmetric(speed, config)
    basis = plants.bases["antisymmetric"]
    k_theta = act.k_nominal - basis.spring(act.spring).stiffness
    gaps = {act.name: gap if gap == gap_left else (gap, gap_left)}
    equal = gap == gap_left and loads[0] == loads[1]
    trim = trim_aircraft(plants, speed, commands={act.name: cmd}, free_play=gaps,
                         route="symmetric" if equal else "asymmetric",
                         roll_actuator=act.name, pitch_actuator=pitch_actuator,
                         **_preload_argument(act.name, loads))
    if design is None:
        design = design_pi(plant, k_theta=k_theta, roll_rate=roll_rate, surface=act.name)
    ev = np.linalg.eigvals(plant.A)
    unstable = ev[(ev.real > 0) & (ev.imag > 0)]
    f_dis = float(abs(unstable[np.argmax(unstable.real)].imag) / (2 * np.pi)) if unstable.size \
        else float("nan")
    pts = [p for c in flutter_study(plants, symmetries=("symmetric",), actuators=(config,))
           for p in c.points if p.kind == "flutter"]
    flut = (float(pts[0].speed), float(pts[0].frequency_hz)) if pts else None
    return ManeuverStudy(plants=plants, speed=speed, gap=gap, aileron_command=cmd,
                         k_theta=k_theta, plant=plant, trim=trim, design=design,
                         disconnected_root_hz=f_dis, disconnected_flutter=flut,
                         gap_left=gap_left, actuator=act.name, roll_rate=roll_rate,
                         preload=loads)


def _preload_argument(actuator: str, loads: tuple[float, float]) -> dict:
    """``preload=`` of :func:`~aeroservo.studies.trim.trim_aircraft` for (right, left)
    preloads of ``actuator``: none at all when both are zero (the trim built exactly as
    without preload)."""
    if loads[0] == 0.0 and loads[1] == 0.0:
        return {}
    return {"preload": {actuator: loads[0] if loads[0] == loads[1] else tuple(loads)}}


def freeplays(study: ManeuverStudy) -> list[FreePlay]:
    """Eq. (11): each side's free play (its own half-gap) about its trimmed spring
    deformation (the trim with the side's preload), the total law (spring, gap, preload)
    about the trimmed state; a zero gap is the connected spring (one linear region)."""
    out = []
    for side in SIDES:
        a = _trim_actuator(study, side)
        k = study.key(side)
        out.append(FreePlay.trimmed(f"delta_s_{k}", f"M_{k}", study.k_theta,
                                    study.gap_of(side), a.delta_s,
                                    preload=study.preload_of(side)))
    return out


def _trim_actuator(study: ManeuverStudy, side: str):
    acts = [a for a in study.trim.actuators if a.name.startswith(study.actuator)]
    for a in acts:
        if a.name.endswith(side):
            return a
    if len(acts) == 1:  # symmetric trim: both sides alike
        return acts[0]
    raise ModelError(f"trim: no actuator for the {side} side of {study.actuator!r} (have "
                     f"{[a.name for a in study.trim.actuators]})")


def _times(duration: float) -> np.ndarray:
    return np.linspace(0.0, duration, round(duration * SAMPLE_RATE) + 1)


def _static_gain(system, input_name: str, output: str, t_settle: float = 10.0) -> float:
    """Quasi-static ``output`` per unit of ``input_name``: the step response at t_settle of
    the linear system with connected actuators (the free aircraft has no true DC gain: its
    rigid-body states integrate, its spiral-like root diverges slowly)."""
    t = np.linspace(0.0, t_settle, 2001)
    r = simulate(system, t, None, inputs={input_name: 1.0}, outputs=[output])
    return float(r[output][-1])


def zone_commands(study: ManeuverStudy, linear, input_name: str, side: str = "right"
                  ) -> tuple[float, float]:
    """The range of ``input_name`` for which ``side``'s surface rests in its free-play zone.

    ``linear`` is the system with the actuators connected (``free_play=False``), whose
    hinge-moment inputs add to the spring's. With g the static gain from the input to the
    spring deformation s (deviation from trim) and h the one from an external hinge moment,
    the connected branch the surface is trimmed on (deviation law -k s) unloads at
    s = -(delta_t - sign(delta_t) delta_f), i.e. at c1 = that / g; the branch on the other
    side of the gap (deviation law -k (s -/+ 2 delta_f), Eq. 11) unloads at
    s = -(delta_t + sign(delta_t) delta_f), which with its constant moment -/+ 2 k delta_f
    gives c2 = (s + h (+/-) 2 k delta_f) / g. Between c1 and c2 neither connected branch has
    a static equilibrium: the surface's static hinge moment is inside the zone.
    """
    a = _trim_actuator(study, side)
    df = study.gap_of(side)
    if df == 0.0:
        raise ModelError(f"trim: the {side} actuator has no free play (zero half-gap); the "
                         "zone commands are defined for a surface with a free-play zone")
    if abs(a.delta_s) <= df:
        p = study.preload_of(side)
        why = (f" (its preload {p:g} N m and the steady hinge moment balance there: the "
               "actuator carries no load)" if p != 0.0 else "")
        raise ModelError(f"trim: the {side} surface is trimmed inside its free-play zone"
                         f"{why}; the zone commands are defined for a loaded actuator")
    sg = math.copysign(1.0, a.delta_s)
    k_ = study.key(side)
    g = _static_gain(linear, input_name, f"delta_s_{k_}")
    h = _static_gain(linear, f"M_{k_}", f"delta_s_{k_}")
    if g == 0.0:
        raise ModelError(f"{input_name}: no static effect on the {side} surface")
    k = study.k_theta
    c1 = -(a.delta_s - sg * df) / g
    c2 = (-(a.delta_s + sg * df) + h * sg * 2.0 * k * df) / g
    return c1, c2


def _loop(study: ManeuverStudy, *, free_play: bool, closed: bool):
    from aeroservo.control.loop import actuated_plant, roll_rate_loop

    if closed:
        d = study.design
        return roll_rate_loop(study.plant, k_theta=study.k_theta, kp=d.kp, ki=d.ki,
                              free_play=free_play, roll_rate=study.roll_rate,
                              surface=study.actuator)
    return actuated_plant(study.plant, k_theta=study.k_theta, free_play=free_play,
                          roll_rate=study.roll_rate, surface=study.actuator)


class Scenario:
    """A maneuver scenario: how to set it up on a :class:`ManeuverStudy` and what to extract
    from its time history. Subclasses define :meth:`setup`; the analysis defaults cover LCO
    episodes, roll-rate tracking and step metrics."""

    name: str = ""
    description: str = ""
    closed_loop: bool = True
    free_play: bool = True
    #: how its LCOs are summarized: "settled" (one LCO per side over the second half),
    #: "episodes" (oscillation episodes and slow/fast passes), or None
    lco_kind: str | None = "settled"
    step: bool = False
    #: simulated time (s) when the caller gives none
    default_duration: float = 60.0

    def setup(self, study: ManeuverStudy, duration: float | None = None) -> ScenarioSetup:
        raise NotImplementedError

    def analyze(self, study: ManeuverStudy, setup: ScenarioSetup, res) -> dict:
        """The LCO, pass, tracking and step summaries of a run."""
        lco, passes = [], []
        if self.lco_kind == "settled":
            for side in SIDES:
                out = f"delta_s_{study.key(side)}"
                a = analyze_lco(res.t, res[out], output=out, settle_fraction=0.5)
                lco.append({"output": out, "status": a.status,
                            "amplitude_deg": math.degrees(a.amplitude),
                            "frequency_hz": a.frequency_hz, "mean_deg": math.degrees(a.mean),
                            "t_start": a.t_start, "t_end": a.t_end})
        elif self.lco_kind == "episodes":
            lco, passes = self._episodes(study, res)
        track = None
        if self.closed_loop:
            amp = float(setup.command["amplitude"])
            err = res[study.roll_rate] - res["p_ref"]
            track = float(np.sqrt(np.mean(err**2)) / amp)
        step = None
        if self.step:
            p_c = float(setup.command["p_cmd"])
            p = res[study.roll_rate]
            outside = np.flatnonzero(np.abs(p - p_c) > 0.05 * abs(p_c))
            settle = float(res.t[outside[-1] + 1]) if outside.size and \
                outside[-1] + 1 < p.size else (None if outside.size else 0.0)
            step = {"p_cmd": p_c, "final": float(p[-1]),
                    "final_error": float(abs(p[-1] - p_c) / abs(p_c)),
                    "settling_time_5pct": settle}
        from aeroservo.studies.lco_loads import lco_load_summary

        names = [*study.load_outputs, *res.force_names]
        loads = lco_load_summary(res, [n for n in names if n in res.output_names
                                       or n in res.force_names])
        return {"lco": lco, "passes": passes, "roll_rate_tracking_rms": track,
                "step_response": step, "loads": loads}

    #: (label, (t_start, t_end)) windows of the slow and fast zone passes
    windows: tuple = ()

    def _episodes(self, study: ManeuverStudy, res) -> tuple[list, list]:
        lco, passes = [], []
        for side in SIDES:
            out = f"delta_s_{study.key(side)}"
            eps = oscillation_episodes(res.t, res[out], output=out,
                                       min_amplitude=0.1 * (study.gap_of(side)
                                                            or max(study.gaps)))
            for e in eps:
                lco.append({"output": e.output, "amplitude_deg": math.degrees(e.amplitude),
                            "frequency_hz": e.frequency_hz, "t_start": e.t_start,
                            "t_end": e.t_end, "centre_deg": math.degrees(e.center)})
            for label, (ta, tb) in self.windows:
                if label != "fast" and not label.startswith(side):
                    continue
                inside = [e for e in eps if e.t_end > ta and e.t_start < tb]
                passes.append({"output": out, "pass": "fast" if label == "fast"
                               else "slow", "t_start": ta, "t_end": tb,
                               "amplitude_deg": max((math.degrees(e.amplitude) for e in inside),
                                                    default=0.0)})
        return lco, passes


class OpenLoopStep(Scenario):
    """Fig. 4: an antisymmetric step actuator command, sized from the linear static response
    so that the zone side's spring ends unloaded (the middle of its free-play zone)."""

    name = "open-loop-step"
    description = "open-loop antisymmetric step command into the free-play zone (Fig. 4)"
    closed_loop = False

    def setup(self, study: ManeuverStudy, duration: float | None = None) -> ScenarioSetup:
        lin = _loop(study, free_play=False, closed=False)
        side = study.zone_side
        c1, c2 = zone_commands(study, lin, "delta_cmd_anti", side)
        step = 0.5 * (c1 + c2)
        system = _loop(study, free_play=True, closed=False)
        command = {"delta_cmd_anti_deg": math.degrees(step),
                   "zone_range_deg": [math.degrees(c1), math.degrees(c2)], "zone_side": side}
        return ScenarioSetup(system, freeplays(study), {"delta_cmd_anti": step},
                             duration or self.default_duration, command)


class RollStep(Scenario):
    """Figs. 6-7: closed-loop roll-rate step, without free play (1 rad/s) or with it (into
    the middle of the free-play zone)."""

    closed_loop = True
    step = True

    def __init__(self, free_play: bool) -> None:
        self.free_play = free_play
        self.name = "roll-step-freeplay" if free_play else "roll-step-linear"
        self.lco_kind = "settled" if free_play else None
        self.default_duration = 60.0 if free_play else 20.0
        self.description = ("closed-loop roll-rate step into the free-play zone (Fig. 7)"
                            if free_play else "closed-loop roll-rate step, no free play "
                            "(Fig. 6)")

    def setup(self, study: ManeuverStudy, duration: float | None = None) -> ScenarioSetup:
        system = _loop(study, free_play=self.free_play, closed=True)
        if not self.free_play:
            return ScenarioSetup(system, [], {"p_cmd": 1.0}, duration or self.default_duration,
                                 {"p_cmd": 1.0, "amplitude": 1.0})
        lin = _loop(study, free_play=False, closed=True)
        c1, c2 = zone_commands(study, lin, "p_cmd", study.zone_side)
        p = 0.5 * (c1 + c2)
        command = {"p_cmd": p, "p_zone_right": [c1, c2], "amplitude": abs(p),
                   "zone_side": study.zone_side}
        return ScenarioSetup(system, freeplays(study), {"p_cmd": p},
                             duration or self.default_duration, command)


class RollManeuver(Scenario):
    """Fig. 8: a 100 s pilot command in which each side passes the centre of its free-play
    zone slowly (a 30 s ramp) and quickly (a 2 s ramp)."""

    name = "roll-maneuver"
    description = "100 s roll maneuver: slow and fast passes through the free-play zone (Fig. 8)"
    lco_kind = "episodes"
    default_duration = 100.0
    windows = (("right slow", (5.0, 45.0)), ("fast", (45.0, 57.0)),
               ("left slow", (57.0, 100.0)))

    def setup(self, study: ManeuverStudy, duration: float | None = None) -> ScenarioSetup:
        system = _loop(study, free_play=True, closed=True)
        lin = _loop(study, free_play=False, closed=True)
        c1, c2 = zone_commands(study, lin, "p_cmd", study.zone_side)
        a = c1 + c2  # twice the zone's middle: each ramp crosses the whole zone
        times = [0.0, 5.0, 35.0, 45.0, 47.0, 57.0, 87.0, 100.0]
        values = [0.0, 0.0, a, a, -a, -a, 0.0, 0.0]
        command = {"p_cmd_times_s": times, "p_cmd_values": values, "p_zone_right": [c1, c2],
                   "amplitude": abs(a), "zone_side": study.zone_side}
        return ScenarioSetup(system, freeplays(study), {"p_cmd": (times, values)},
                             duration or self.default_duration, command)


#: the paper's four scenarios, by name
SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    OpenLoopStep(), RollStep(free_play=False), RollStep(free_play=True), RollManeuver())}


def _scenario(name: str | Scenario) -> Scenario:
    if isinstance(name, Scenario):
        return name
    if name not in SCENARIOS:
        raise ModelError(f"scenario {name!r}: expected one of {list(SCENARIOS)}")
    return SCENARIOS[name]


def scenario_setup(name: str | Scenario, study: ManeuverStudy,
                   duration: float | None = None) -> ScenarioSetup:
    """The linear system, free-play elements, input signals, duration (s) and command
    description of scenario ``name`` (what :func:`run_scenario` simulates)."""
    return _scenario(name).setup(study, duration)


def run_scenario(name: str | Scenario, study: ManeuverStudy | None = None, *,
                 duration: float | None = None) -> ScenarioResult:
    """Run one scenario (a name of :data:`SCENARIOS` or a :class:`Scenario`)."""
    sc = _scenario(name)
    if study is None:
        study = maneuver_study()
    setup = sc.setup(study, duration)
    outputs = [o for o in study.outputs if o in setup.system.outputs]
    res = simulate(setup.system, _times(setup.duration), None, elements=setup.elements,
                   inputs=setup.inputs, outputs=outputs)
    summary = sc.analyze(study, setup, res)
    return ScenarioResult(scenario=sc.name, study=study, result=res, command=setup.command,
                          **summary)


def lco_speed_sweep(plants, speeds=None, *, gap_deg: float = DEFAULT_GAP_DEG,
                    impulse: float = 0.02, duration: float = 20.0,
                    actuator: str | None = None) -> list[dict]:
    """LCO amplitude and frequency of the free aircraft against airspeed: the asymmetric
    plant (the roll actuator disconnected, the others connected) with the same free play
    +-``gap_deg`` on both sides of ``actuator`` about the neutral position (no trim, no
    control), started by an impulsive hinge moment ``impulse`` (N m s) on the right side; each
    side's rotation delta_a is analysed over the second half of ``duration`` s
    (:func:`aeroservo.nonlinear.lco.analyze_lco`).

    Returns one row per speed: ``speed`` (m/s), ``status``, ``amplitude_right_deg``,
    ``amplitude_left_deg``, ``frequency_hz`` (right side), ``events``.

    The default speeds are 20-40 m/s, although on the UAV the free-play LCO itself starts at
    the disconnected-actuator flutter speed (about 10 m/s). With the actuator disconnected the
    UAV's slow antisymmetric free-aileron / roll mode (k about 0.22; 0.55 Hz at 5 m/s, 2.9 Hz
    at 25 m/s) is unstable from 5 m/s to about 35 m/s on the built-in doublet-lattice mesh
    (growth rate +0.29 1/s at 25 m/s on the antisymmetric plant; about 39 m/s on the converged
    mesh, README): inside the free-play zone it grows until the ailerons reach the zone's
    edges, where the actuator's spring takes over; the rows are the cycles that result
    (measured on the built-in UAV, half-gap 0.5 deg: a settled LCO at every default speed but
    26 and 40 m/s, irregular there, 0.78-1.10 deg at 4.7-7.1 Hz up to 38 m/s, both sides within
    0.2 % of each other).
    """
    gap = math.radians(positive_number("gap_deg (free-play half-gap, deg)", gap_deg))
    positive_number("duration (s)", duration)
    real_number("impulse (N m s)", impulse)
    speeds = np.arange(20.0, 40.0 + 1e-9, 2.0) if speeds is None else np.asarray(speeds, float)
    ac = plants.aircraft
    act = _roll_actuator(ac, actuator)
    config = f"{act.name} disconnected" if len(ac.actuators) > 1 else "disconnected"
    basis = plants.bases["antisymmetric"]
    k = act.k_nominal - basis.spring(act.spring).stiffness
    keys = [f"{act.name}_{s}" for s in SIDES]
    outs = [f"delta_a_{x}" for x in keys]
    t = _times(duration)
    rows = []
    for v in speeds:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            plant = plants.asymmetric(float(v), config)
        els = [FreePlay(f"delta_a_{x}", f"M_{x}", k, gap) for x in keys]
        x0 = plant.B[:, plant.input_index(f"M_{keys[0]}")] * impulse
        res = simulate(plant, t, x0, elements=els, outputs=outs)
        if res.status != "ok":
            rows.append({"speed": float(v), "status": res.status, "amplitude_right_deg": None,
                         "amplitude_left_deg": None, "frequency_hz": None,
                         "events": len(res.events)})
            continue
        ar = analyze_lco(res.t, res[outs[0]], output=outs[0])
        al = analyze_lco(res.t, res[outs[1]], output=outs[1])
        rows.append({"speed": float(v), "status": ar.status,
                     "amplitude_right_deg": math.degrees(ar.amplitude),
                     "amplitude_left_deg": math.degrees(al.amplitude),
                     "frequency_hz": ar.frequency_hz, "events": len(res.events)})
    return rows
