r"""Harmonic-balance prediction of an aircraft's free-play limit cycles for a maneuver scenario:
at given speeds and as a branch in speed (``aeroservo lco predict MODEL|CASE``).

The linear part at one speed is :func:`~aeroservo.studies.harmonic.scenario_harmonic_plant`
(the tabulated GAFs, or the rational approximation the time simulation integrates); the
solver and the continuation are :func:`~aeroservo.analysis.harmonic.harmonic_balance` and
:func:`~aeroservo.analysis.harmonic.continue_branch`. The family in speed,
:math:`V \mapsto` HarmonicPlant (:func:`scenario_family`), builds the scenario at each speed
as a time simulation of it would: the 1-g trim with free play at V (Eq. 11), the scenario's
command sized at V (e.g. the step into the middle of the free-play zone), and the controller
of the first speed held fixed along the branch (a fixed-gain PI; an automatic design would
make the family jump where the design changes).

Initial guess (:func:`initial_guess`), without a time simulation: the frequency of the
disconnected plant's unstable root (the actuator-free flutter the free play lets grow); an
element whose steady signal with the connected springs (:math:`\bar s`) lies inside its
free-play zone starts at the zone's centre with 1.5 times the zone's half-width, any other at
:math:`\bar s` with 0.2 times it (1.5 times when no element's is inside).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroservo.analysis.harmonic import (
    HarmonicSolution,
    LCOBranch,
    continue_branch,
    harmonic_balance,
    join_branches,
)
from aeroservo.analysis.harmonic.multi import MultiHarmonicSolution, multi_harmonic_balance
from aeroservo.errors import ModelError
from aeroservo.studies.harmonic import (
    LoopHarmonicPlant,
    RationalAero,
    TabulatedAero,
    scenario_harmonic_plant,
)

__all__ = ["AircraftLCOPrediction", "case_study_factory", "initial_guess",
           "model_study_factory", "predict_aircraft_lco", "predict_lco", "scenario_family"]

#: scenarios with free play and constant commands (a periodic steady state exists)
PERIODIC_SCENARIOS = ("open-loop-step", "roll-step-freeplay")


def initial_guess(plant: LoopHarmonicPlant, frequency_hz: float) -> dict:
    """Keyword arguments of :func:`~aeroservo.analysis.harmonic.harmonic_balance` starting
    the cycle of ``plant`` at ``frequency_hz`` (module notes)."""
    _, s_bar = plant.mean()
    zones = []
    for e in plant.elements:
        bp = e.breakpoints
        if len(bp) < 2:
            raise ModelError(f"initial guess: element {e.label} has no zone (breakpoints "
                             f"{bp}); give the guess explicitly")
        zones.append((bp[0], bp[-1]))
    inside = [lo < sb < hi for (lo, hi), sb in zip(zones, s_bar, strict=True)]
    amps, offs = [], []
    for (lo, hi), sb, ins in zip(zones, s_bar, inside, strict=True):
        amps.append((1.5 if ins or not any(inside) else 0.2) * 0.5 * (hi - lo))
        offs.append(0.5 * (lo + hi) if ins else float(sb))
    return {"frequency_hz": float(frequency_hz), "amplitudes": amps,
            "phases": [0.0] * len(amps), "offsets": offs}


def model_study_factory(plants, *, gap_deg: float | tuple[float, float] = 0.5,
                        aileron_command_deg: float = -0.5, actuator: str | None = None,
                        roll_rate: str = "roll_rate", pitch_actuator: str | None = None,
                        design_speed: float = 25.0) -> Callable[[float], object]:
    """``speed -> ManeuverStudy`` of a model (:func:`~aeroservo.studies.scenarios.
    maneuver_study` with these settings), the PI controller designed once at
    ``design_speed`` (m/s) and held fixed."""
    from aeroservo.studies.scenarios import maneuver_study

    kw = dict(gap_deg=gap_deg, aileron_command_deg=aileron_command_deg, actuator=actuator,
              roll_rate=roll_rate, pitch_actuator=pitch_actuator)
    base = maneuver_study(plants, speed=design_speed, **kw)

    def study_at(speed: float):
        if speed == base.speed:
            return base
        return maneuver_study(plants, speed=speed, design=base.design, **kw)

    return study_at


def case_study_factory(spec, plants, design_speed: float | None = None
                       ) -> Callable[[float], object]:
    """``speed -> ManeuverStudy`` of a case file (:class:`~aeroservo.studies.cases.CaseSpec`,
    as ``aeroservo run`` builds it), its controller (designed or fixed) taken at
    ``design_speed`` (default the case's first speed) and held fixed."""
    import dataclasses

    from aeroservo.studies.cases import _study

    if spec.scenario not in PERIODIC_SCENARIOS:
        what = f"scenario {spec.scenario!r}" if spec.scenario else "a command history"
        raise ModelError(f"{spec.path}: [simulation] has {what}; harmonic balance needs a "
                         f"periodic steady state: scenario {' or '.join(PERIODIC_SCENARIOS)}")
    v0 = spec.speeds[0] if design_speed is None else float(design_speed)
    base = _study(spec, plants, v0)
    fixed = spec
    if spec.closed_loop:
        fixed = dataclasses.replace(spec, design=None, kp=base.design.kp, ki=base.design.ki)

    def study_at(speed: float):
        if speed == v0:
            return base
        return _study(fixed, plants, speed)

    return study_at


def scenario_family(scenario: str, study_at: Callable[[float], object], *,
                    aero: TabulatedAero | RationalAero | None = None,
                    outputs: Sequence[str] = ()) -> Callable[[float], LoopHarmonicPlant]:
    """``speed -> HarmonicPlant`` of ``scenario`` (module notes), one plant per speed
    (cached)."""
    if scenario not in PERIODIC_SCENARIOS:
        raise ModelError(f"scenario {scenario!r}: harmonic balance needs free play and a "
                         f"constant command, i.e. one of {list(PERIODIC_SCENARIOS)}")

    @functools.lru_cache(maxsize=64)
    def family(speed: float) -> LoopHarmonicPlant:
        return scenario_harmonic_plant(scenario, study_at(float(speed)), aero=aero,
                                       outputs=outputs)

    return family


def _solve(plant: LoopHarmonicPlant, study, speed: float, done: list, speeds: list,
           case: str) -> HarmonicSolution:
    """The cycle at ``speed``: from the cycle of the nearest speed solved before, else from
    :func:`initial_guess` at the disconnected root's frequency (then 1.25 and 1.5 times it,
    the cycle lying between the disconnected and the connected frequencies)."""
    guesses = []
    if done:
        near = min(range(len(done)), key=lambda i: abs(speeds[i] - speed))
        s = done[near]
        guesses.append({"frequency_hz": s.frequency_hz, "amplitudes": s.amplitudes,
                        "phases": s.phases, "offsets": s.offsets})
    f0 = study.disconnected_root_hz
    if math.isfinite(f0):
        guesses += [initial_guess(plant, f0 * r) for r in (1.0, 1.25, 1.5)]
    if not guesses:
        raise ModelError(f"{case} at {speed:g} m/s: the disconnected plant has no unstable "
                         "oscillatory root (no free-play flutter to limit): no LCO guess")
    last: Exception | None = None
    for g in guesses:
        try:
            return harmonic_balance(plant, **g, case=f"{case} at {speed:g} m/s")
        except ModelError as exc:
            last = exc
    raise ModelError(f"{case} at {speed:g} m/s: no limit cycle found from {len(guesses)} "
                     f"guesses ({last})")


def _solution_dict(s: HarmonicSolution, elements: Sequence, speed: float) -> dict:
    return {"speed": speed, "frequency_hz": s.frequency_hz, "stable": s.stable,
            "growth_rate": s.growth_rate, "converged": s.converged, "residual": s.residual,
            "elements": {e.output: {"amplitude_deg": math.degrees(a), "phase_deg":
                                    math.degrees(p), "offset_deg": math.degrees(b)}
                         for e, a, p, b in zip(elements, s.amplitudes, s.phases, s.offsets,
                                               strict=True)},
            "outputs": {n: {"amplitude": a, "phase_deg": math.degrees(p), "mean": m}
                        for n, a, p, m in zip(s.outputs, s.output_amplitudes,
                                              s.output_phases, s.output_means, strict=True)}}


def _multi_dict(m: MultiHarmonicSolution, elements: Sequence, speed: float) -> dict:
    theta = np.linspace(0.0, 2.0 * np.pi, 4 * 256 * m.harmonics, endpoint=False)
    els = {}
    for j, e in enumerate(elements):
        w = m.waveform(j, theta)
        els[e.output] = {"first_harmonic_amplitude_deg": math.degrees(m.amplitudes[j]),
                         "half_peak_to_peak_deg": math.degrees(0.5 * (w.max() - w.min())),
                         "phase_deg": math.degrees(m.phases[j]),
                         "offset_deg": math.degrees(m.offsets[j])}
    return {"speed": speed, "harmonics": m.harmonics, "frequency_hz": m.frequency_hz,
            "stable": m.stable, "growth_rate": m.growth_rate, "converged": m.converged,
            "elements": els}


@dataclass(frozen=True, eq=False)
class AircraftLCOPrediction:
    """Harmonic-balance limit cycles of a scenario: one cycle per requested speed and,
    optionally, the branch in speed.

    Attributes
    ----------
    model, scenario, aero : what was predicted, on which aerodynamics.
    speeds, points : the requested speeds (m/s) and their cycles.
    elements : the free-play elements (signal names).
    branch : the continued branch (:class:`~aeroservo.analysis.harmonic.LCOBranch`) or None.
    multi : with ``harmonics`` > 1, the cycles at ``speeds`` with harmonics 1..K
        (:class:`~aeroservo.analysis.harmonic.multi.MultiHarmonicSolution`), else ().
    branch_multi : with ``branch_harmonics`` > 1, the same at every branch point (or the
        message of its failure), else ().
    branch_checks : with ``confirm``, every branch point's stability simulated from its
        cycle (:class:`~aeroservo.studies.lco_confirm.CycleCheck`), else ().
    """

    model: str
    scenario: str
    aero: str
    speeds: tuple[float, ...]
    points: tuple[HarmonicSolution, ...]
    elements: tuple
    branch: LCOBranch | None = None
    multi: tuple[MultiHarmonicSolution, ...] = ()
    branch_multi: tuple = ()  #: per branch point: MultiHarmonicSolution or the error (str)
    branch_checks: tuple = ()  #: per branch point: CycleCheck (``confirm``)

    def as_dict(self) -> dict:
        """JSON-ready: angles in degrees, frequencies in Hz, speeds in m/s."""
        out = {"model": self.model, "scenario": self.scenario, "aerodynamics": self.aero,
               "points": [_solution_dict(s, self.elements, v)
                          for v, s in zip(self.speeds, self.points, strict=True)],
               "branch": None,
               "multi_harmonic": [_multi_dict(m, self.elements, v)
                                  for v, m in zip(self.speeds, self.multi, strict=False)]}
        b = self.branch
        if b is not None:
            out["branch"] = {
                "parameter": b.parameter, "unit": b.unit, "stop": b.stop,
                "points": [_solution_dict(s, self.elements, v)
                           for v, s in zip(b.values, b.solutions, strict=True)],
                "folds": [{"speed": f.parameter, "frequency_hz": f.solution.frequency_hz,
                           "amplitudes_deg": [math.degrees(a) for a in f.solution.amplitudes]}
                          for f in b.folds]}
        return out


def predict_aircraft_lco(scenario: str, study_at: Callable[[float], object], *,
                         speeds: Sequence[float], aero: TabulatedAero | RationalAero | None
                         = None, branch: tuple[float, float] | None = None,
                         outputs: Sequence[str] = ("roll_rate",), max_points: int = 60,
                         step: float = 0.05, max_step: float = 0.2,
                         harmonics: int = 1, branch_harmonics: int = 1, model: str = "",
                         confirm: bool = False,
                         progress: Callable[[str], None] | None = None
                         ) -> AircraftLCOPrediction:
    """The scenario's limit cycle at each of ``speeds`` (m/s; each solved from
    :func:`initial_guess`) and, with ``branch = (low, high)``, the branch continued from the
    first speed (brought into the range) over that speed range in both directions
    (pseudo-arclength, folds located, stability of every point). ``harmonics`` K > 1 adds
    the cycles at ``speeds`` with harmonics 1..K
    (:func:`~aeroservo.analysis.harmonic.multi.multi_harmonic_balance`, from the
    one-harmonic ones): the free play's waveform is far from a sine when the surface leaves
    its zone briefly, and the one-harmonic frequency is then several per cent high (the UAV:
    9 %; with K = 5 within 0.1 % of the time simulation, tests/studies/test_harmonic_uav.py).
    ``branch_harmonics`` K > 1 does the same at every point of the branch. ``confirm``
    simulates every branch point from its cycle
    (:func:`~aeroservo.studies.lco_confirm.confirm_aircraft_cycle`; a study and a 30-period
    simulation per point).
    ``step``, ``max_step``: the continuation's initial and largest arclength steps (scaled
    variables, :func:`~aeroservo.analysis.harmonic.continue_branch`); each step builds the
    scenario at up to three speeds (about a second each on the UAV).

    Raises
    ------
    ModelError
        A speed without a converged cycle (the message names it), bad speeds or scenario.
    """
    say = progress or (lambda _m: None)
    vs = [float(v) for v in speeds]
    if not vs or not all(math.isfinite(v) and v > 0 for v in vs):
        raise ModelError(f"speeds: expected one or more finite speeds > 0 (m/s), got {vs}")
    aero = TabulatedAero() if aero is None else aero
    fam = scenario_family(scenario, study_at, aero=aero, outputs=outputs)
    points: list[HarmonicSolution] = []
    for v in vs:
        say(f"harmonic balance at {v:g} m/s")
        points.append(_solve(fam(v), study_at(v), v, points, vs, f"{model} {scenario}"))
    br = None
    if branch is not None:
        lo, hi = (float(x) for x in branch)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
            raise ModelError(f"branch speed range {lo:g}-{hi:g} m/s: expected 0 < low < high")
        start = min(max(vs[0], lo), hi)
        first = points[0] if start == vs[0] else _solve(fam(start), study_at(start), start,
                                                        points, vs, f"{model} {scenario}")
        parts = {}
        for direction in (-1.0, 1.0):
            if (direction < 0 and start <= lo) or (direction > 0 and start >= hi):
                continue
            say(f"continuation from {start:g} m/s {'down' if direction < 0 else 'up'}")
            parts[direction] = continue_branch(
                fam, start, frequency_hz=first.frequency_hz, amplitudes=first.amplitudes,
                phases=first.phases, offsets=first.offsets, bounds=(lo, hi),
                direction=direction, max_points=max_points, step=step, max_step=max_step,
                case=f"{model} {scenario}")
        br = (join_branches(parts[-1.0], parts[1.0]) if len(parts) == 2
              else next(iter(parts.values())))
    multi = []
    if int(harmonics) > 1:
        for v, p in zip(vs, points, strict=True):
            say(f"harmonic balance with harmonics 1..{int(harmonics)} at {v:g} m/s")
            multi.append(multi_harmonic_balance(fam(v), p, harmonics=int(harmonics),
                                                case=f"{model} {scenario} at {v:g} m/s"))
    branch_multi: list = []
    if br is not None and int(branch_harmonics) > 1:
        for v, p in zip(br.values, br.solutions, strict=True):
            try:
                branch_multi.append(multi_harmonic_balance(
                    fam(v), p, harmonics=int(branch_harmonics),
                    case=f"{model} {scenario} at {v:.4g} m/s"))
            except ModelError as exc:
                branch_multi.append(str(exc))
    checks: list = []
    if br is not None and confirm:
        from aeroservo.studies.lco_confirm import confirm_aircraft_cycle

        for v, p in zip(br.values, br.solutions, strict=True):
            say(f"simulation from the cycle at {v:.4g} m/s")
            checks.append(confirm_aircraft_cycle(scenario, study_at(v), p))
    elements = fam(vs[0]).elements
    return AircraftLCOPrediction(model=model, scenario=scenario, aero=aero.name,
                                 speeds=tuple(vs), points=tuple(points),
                                 elements=tuple(elements), branch=br, multi=tuple(multi),
                                 branch_multi=tuple(branch_multi),
                                 branch_checks=tuple(checks))


def _is_case_file(target: str | Path) -> bool:
    p = Path(target)
    if p.suffix.lower() != ".toml" or not p.is_file():
        return False
    import tomllib

    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False  # the model reader reports it with its line
    return "simulation" in data or "flight" in data


def predict_lco(target: str | Path, *, scenario: str | None = None,
                speeds: Sequence[float] | None = None,
                branch: tuple[float, float] | None = None,
                aero: TabulatedAero | RationalAero | None = None,
                gap_deg: float | tuple[float, float] | None = None,
                aileron_command_deg: float = -0.5, actuator: str | None = None,
                max_points: int = 60, harmonics: int = 1, branch_harmonics: int = 1,
                confirm: bool = False,
                progress: Callable[[str], None] | None = None) -> AircraftLCOPrediction:
    """``aeroservo lco predict MODEL|CASE`` for an aircraft: the harmonic-balance LCOs of a
    scenario at ``speeds`` and, with ``branch = (low, high)`` (m/s), the branch in speed
    (:func:`predict_aircraft_lco`).

    ``target`` is a case file (a TOML file with ``[flight]`` / ``[simulation]``: model,
    speeds, free play, trim command, controller and scenario are the file's; ``speeds`` and
    ``scenario`` override its) or a model (a built-in aircraft name, a model file or a
    Nastran deck; then ``scenario`` (default ``open-loop-step``), ``speeds`` (default 25 m/s),
    ``gap_deg``, ``aileron_command_deg`` and ``actuator`` describe the run as for
    :func:`~aeroservo.studies.scenarios.maneuver_study`; for a case file ``gap_deg``, when
    given, replaces both sides' half-gaps). Plants: the Minimum-State ones of
    the time simulation (their GAFs are the tabulated ones of :class:`TabulatedAero`).
    """
    import dataclasses

    if _is_case_file(target):
        from aeroservo.studies.cases import case_plants, read_case

        spec = read_case(target)
        if scenario is not None:
            spec = dataclasses.replace(spec, scenario=scenario, command_signal=None)
        if speeds is not None:
            spec = dataclasses.replace(spec, speeds=tuple(float(v) for v in speeds))
        if gap_deg is not None:
            gr, gl = gap_deg if isinstance(gap_deg, tuple) else (gap_deg, gap_deg)
            spec = dataclasses.replace(spec, gap_right_deg=float(gr), gap_left_deg=float(gl))
        plants = dataclasses.replace(case_plants(spec), density=spec.density)
        study_at = case_study_factory(spec, plants)
        name = spec.model_name or str(spec.model_file)
        sc = spec.scenario
        vs = list(spec.speeds)
    else:
        from aeroservo.ase.plants import aircraft_plants
        from aeroservo.models.registry import resolve_model

        ac = resolve_model(target, command="lco predict")
        vs = [25.0] if speeds is None else [float(v) for v in speeds]
        if not vs or not all(math.isfinite(v) and v > 0 for v in vs):
            raise ModelError(f"speeds: expected one or more finite speeds > 0 (m/s), got {vs}")
        sc = scenario or "open-loop-step"
        if sc not in PERIODIC_SCENARIOS:
            raise ModelError(f"scenario {sc!r}: harmonic balance needs free play and a "
                             f"constant command, i.e. one of {list(PERIODIC_SCENARIOS)}")
        plants = aircraft_plants(ac, rfa="minimum_state")
        study_at = model_study_factory(plants, gap_deg=0.5 if gap_deg is None else gap_deg,
                                       aileron_command_deg=aileron_command_deg,
                                       actuator=actuator, design_speed=vs[0])
        name = ac.name
    return predict_aircraft_lco(sc, study_at, speeds=vs, aero=aero, branch=branch,
                                max_points=max_points, harmonics=harmonics,
                                branch_harmonics=branch_harmonics, model=name,
                                confirm=confirm, progress=progress)
