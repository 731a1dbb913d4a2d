"""The stability of a harmonic-balance limit cycle confirmed by a time simulation started on
that cycle (issue #15, item 3): the describing-function criterion (Loeb's, the sign of the
growth rate :math:`d\\sigma/d\\ln a`, :mod:`aeroservo.analysis.harmonic.solve`) is a
first-harmonic estimate; the exact event-driven simulation (:func:`aeroservo.nonlinear.
simulate`) of the plant on its rational aerodynamics is the final word.

**The run.** The simulation starts on the cycle (the plant's periodic state under the
elements' describing-function forces, :meth:`~aeroservo.models.conner.ConnerSection.
cycle_state` for the Conner section, :func:`aeroservo.studies.harmonic.cycle_state` for an
aircraft scenario) and lasts :data:`PERIODS` periods of the predicted cycle, or longer where
the predicted growth rate :math:`\\sigma'` is small: at least :data:`E_FOLDS`
/ :math:`|\\sigma'|` seconds, so that an unstable cycle whose amplitude grows or decays like
:math:`e^{\\sigma' t}` has left by a factor :math:`e^{E_FOLDS}`; at most :data:`MAX_DURATION`
seconds. Output every 1/:data:`SAMPLES_PER_PERIOD` of a period.

**The verdict** (:func:`judge`) compares the first element's input, half peak-to-peak over
the first :data:`START_PERIODS` periods (:math:`a_0`) and over the last :data:`END_PERIODS`
(:math:`a_1`):

* ``"off-cycle"`` when :math:`a_0` differs from the predicted amplitude by more than
  :data:`AMPLITUDE_TOLERANCE`: the run did not start on the cycle, which happens where the
  cycle's amplitude reaches the edge of the free-play zone (the describing-function forces
  vanish there, and with them the forced state the start is computed from); nothing is
  confirmed;
* ``"decays"`` when :math:`a_1 < (1 - \\text{AMPLITUDE\\_TOLERANCE})\\,a_0`;
* ``"grows"`` when :math:`a_1 > (1 + \\text{AMPLITUDE\\_TOLERANCE})\\,a_0`;
* ``"moves"`` when the amplitude stays but the frequency of the last periods (their mean
  upward crossings) differs from the prediction by more than :data:`FREQUENCY_TOLERANCE`:
  the motion went to another cycle;
* ``"stays"`` otherwise: the simulation confirms a stable cycle.

The tolerances, 25 %, are wider than the one-harmonic balance's own errors on a
non-sinusoidal cycle (Conner's flap amplitude: 12-14 %, ``aeroservo validate conner1997``;
the UAV's frequency: 9 % high, tests/studies/test_harmonic_uav.py), so that a stable
cycle's simulation, which settles on the exact cycle near the predicted one, stays; an
unstable cycle leaves it by far more (to rest, or to another cycle: Conner's low branch
jumps to the high one at twice its frequency). Near a fold the
two cycles meet and the growth rate vanishes: there a confirmation can disagree with the
criterion, and :attr:`CycleCheck.agrees` says so rather than hiding it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aeroservo.errors import ModelError

__all__ = ["AMPLITUDE_TOLERANCE", "CycleCheck", "confirm_aircraft_cycle",
           "confirm_conner_cycle", "judge", "run_times"]

#: periods of the predicted cycle simulated (at least)
PERIODS = 30
#: e-folds of the predicted growth rate simulated (at least)
E_FOLDS = 3.0
#: longest confirmation run, s
MAX_DURATION = 60.0
#: output samples per period of the predicted cycle
SAMPLES_PER_PERIOD = 200
#: periods at the start and at the end whose amplitudes are compared
START_PERIODS = 2
END_PERIODS = 3
#: relative change of the amplitude beyond which the motion left the cycle
AMPLITUDE_TOLERANCE = 0.25
#: relative change of the frequency beyond which the motion went to another cycle
FREQUENCY_TOLERANCE = 0.25


@dataclass(frozen=True)
class CycleCheck:
    """A cycle's stability: predicted, and simulated from the cycle.

    Attributes
    ----------
    speed : airspeed, m/s.
    predicted_stable : the harmonic balance's verdict (growth rate < 0).
    growth_rate : the balance's :math:`d\\sigma/d\\ln a`, 1/s.
    simulated : ``"stays"``, ``"decays"``, ``"grows"``, ``"moves"`` or ``"off-cycle"``
        (module notes).
    signal : the element input judged (e.g. ``"delta_flap"``).
    start_amplitude, end_amplitude : its half peak-to-peak over the first and the last
        periods (signal units).
    end_frequency_hz : frequency of the last periods (NaN: fewer than two upward
        crossings).
    duration : simulated time, s.
    lco : the LCO analysis of the signal over the run's second half
        (:func:`~aeroservo.nonlinear.lco.analyze_lco`), for plots of the simulated cycles
        beside the branches.
    """

    speed: float
    predicted_stable: bool
    growth_rate: float
    simulated: str
    signal: str
    start_amplitude: float
    end_amplitude: float
    end_frequency_hz: float
    duration: float
    lco: Any = field(default=None, compare=False, repr=False)

    @property
    def confirmed_stable(self) -> bool:
        return self.simulated == "stays"

    @property
    def agrees(self) -> bool | None:
        """The simulation gives the balance's verdict (stable: stays; unstable: leaves);
        None for a run that did not start on the cycle."""
        if self.simulated == "off-cycle":
            return None
        return self.confirmed_stable == self.predicted_stable

    def as_dict(self) -> dict:
        return {"speed": self.speed, "predicted_stable": self.predicted_stable,
                "growth_rate": self.growth_rate, "simulated": self.simulated,
                "agrees": self.agrees, "signal": self.signal,
                "start_amplitude": self.start_amplitude, "end_amplitude": self.end_amplitude,
                "end_frequency_hz": self.end_frequency_hz, "duration": self.duration,
                "simulated_lco": None if self.lco is None else {
                    "status": self.lco.status, "amplitude": self.lco.amplitude,
                    "frequency_hz": self.lco.frequency_hz}}


def run_times(frequency_hz: float, growth_rate: float) -> np.ndarray:
    """The output times of a confirmation run (module notes)."""
    if not (math.isfinite(frequency_hz) and frequency_hz > 0.0):
        raise ModelError(f"confirmation: the cycle's frequency must be a positive number of "
                         f"Hz, got {frequency_hz!r}")
    period = 1.0 / frequency_hz
    duration = PERIODS * period
    if math.isfinite(growth_rate) and growth_rate != 0.0:
        duration = max(duration, E_FOLDS / abs(growth_rate))
    duration = min(duration, max(MAX_DURATION, PERIODS * period))
    n = max(round(duration / period * SAMPLES_PER_PERIOD), 10)
    return np.linspace(0.0, duration, n + 1)


def _half_range(y: np.ndarray) -> float:
    return 0.5 * float(np.max(y) - np.min(y)) if y.size else math.nan


def _frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Mean upward crossings of the mid level (linear interpolation) per second."""
    if y.size < 3:
        return math.nan
    level = 0.5 * (float(np.max(y)) + float(np.min(y)))
    d = y - level
    i = np.flatnonzero((d[:-1] < 0.0) & (d[1:] >= 0.0))
    if i.size < 2:
        return math.nan
    tc = t[i] - d[i] * (t[i + 1] - t[i]) / (d[i + 1] - d[i])
    return float((i.size - 1) / (tc[-1] - tc[0]))


def judge(t: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray,
          frequency_hz: float, amplitude: float) -> tuple[str, float, float, float]:
    """The verdict on a run started on a cycle of ``frequency_hz`` and amplitude
    ``amplitude`` (of the signal ``y``) (module notes): (verdict, start amplitude, end
    amplitude, end frequency in Hz)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1:
        raise ModelError(f"confirmation: times and samples differ in shape ({t.shape} and "
                         f"{y.shape})")
    if not np.all(np.isfinite(y)):
        return "grows", _half_range(y[np.isfinite(y)]), math.inf, math.nan
    period = 1.0 / frequency_hz
    a0 = _half_range(y[t <= t[0] + START_PERIODS * period])
    last = t >= t[-1] - END_PERIODS * period
    a1 = _half_range(y[last])
    f1 = _frequency(t[last], y[last])
    if not abs(a0 - amplitude) <= AMPLITUDE_TOLERANCE * amplitude:
        return "off-cycle", a0, a1, f1
    if a1 < (1.0 - AMPLITUDE_TOLERANCE) * a0:
        return "decays", a0, a1, f1
    if a1 > (1.0 + AMPLITUDE_TOLERANCE) * a0:
        return "grows", a0, a1, f1
    if math.isfinite(f1) and abs(f1 - frequency_hz) > FREQUENCY_TOLERANCE * frequency_hz:
        return "moves", a0, a1, f1
    return "stays", a0, a1, f1


def _check(speed: float, solution, signal: str, t: np.ndarray, y: np.ndarray) -> CycleCheck:
    from aeroservo.nonlinear.lco import analyze_lco

    verdict, a0, a1, f1 = judge(t, y, solution.frequency_hz, float(solution.amplitudes[0]))
    lco = analyze_lco(t, y, output=signal) if np.all(np.isfinite(y)) else None
    return CycleCheck(speed=float(speed), predicted_stable=bool(solution.stable),
                      growth_rate=float(solution.growth_rate), simulated=verdict,
                      signal=signal, start_amplitude=a0, end_amplitude=a1,
                      end_frequency_hz=f1, duration=float(t[-1]), lco=lco)


def confirm_conner_cycle(section, solution, speed: float, *, gap: float | None = None,
                         preload: float = 0.0) -> CycleCheck:
    """The Conner section's cycle ``solution`` (a one-harmonic
    :class:`~aeroservo.analysis.harmonic.HarmonicSolution` of its flap free play, half-gap
    ``gap`` rad, default the model's, flap preload ``preload`` N m/m) at ``speed`` (m/s),
    simulated from the cycle on the section's RFA plant (module notes)."""
    t = run_times(solution.frequency_hz, solution.growth_rate)
    signal = section.freeplay(gap, preload).output
    res = section.simulate(speed, duration=float(t[-1]), dt=float(t[1] - t[0]), gap=gap,
                           preload=preload, state=section.cycle_state(solution, speed),
                           outputs=(signal,))
    return _check(speed, solution, signal, np.asarray(res.t), np.asarray(res[signal]))


def confirm_aircraft_cycle(scenario: str, study, solution) -> CycleCheck:
    """An aircraft scenario's cycle ``solution`` (one harmonic, on either aerodynamics) at the
    study's speed, simulated from the cycle: the scenario's system
    (:func:`~aeroservo.studies.scenarios.scenario_setup`, the rational aerodynamics) started
    on the cycle of the same elements on the rational plant
    (:func:`~aeroservo.studies.harmonic.cycle_state` of the ``RationalAero`` harmonic plant
    with the solution's amplitudes, phases and offsets), its constant commands on from t = 0
    (module notes)."""
    from aeroservo.nonlinear import simulate
    from aeroservo.studies.harmonic import RationalAero, cycle_state, scenario_harmonic_plant
    from aeroservo.studies.scenarios import scenario_setup

    hp = scenario_harmonic_plant(scenario, study, aero=RationalAero())
    x0 = cycle_state(hp, solution)
    setup = scenario_setup(scenario, study)
    t = run_times(solution.frequency_hz, solution.growth_rate)
    signal = setup.elements[0].output
    res = simulate(setup.system, t, x0, elements=setup.elements, inputs=setup.inputs,
                   outputs=[signal])
    return _check(study.speed, solution, signal, np.asarray(res.t), np.asarray(res[signal]))
