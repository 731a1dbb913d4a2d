"""The time-simulation engine of the LCO maps: each case is an exact event-driven simulation
(:func:`aeroservo.nonlinear.simulate`) followed by the LCO analysis of every recorded signal
over the analysis window (:func:`aeroservo.nonlinear.lco.lco_analysis`).

An engine is a small frozen strategy object with two methods, :meth:`quantities` (the fixed
set of named scalars it records for given signals) and :meth:`run` (one case, a pure function
of the target and the point). The map machinery (:mod:`~aeroservo.studies.lco_map.run`)
knows nothing else about it, so another engine (harmonic balance) plugs in beside this one.
A target (:mod:`~aeroservo.studies.lco_map.conner_target`,
:mod:`~aeroservo.studies.lco_map.aircraft_target`) builds the simulation of one point
(:class:`SimulationSetup`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.studies.lco_map.quantities import (
    LCO_STATUSES,
    SIMULATION_STATUSES,
    Quantity,
    status_code,
)

__all__ = ["SimulationEngine", "SimulationSetup"]

#: per signal: suffix, unit (None: the signal's), dtype, description
_PER_SIGNAL = (
    ("status", "", "int8", "LCO status over the analysis window"),
    ("amplitude", None, "float64", "amplitude (half peak-to-peak) over the whole cycles of "
     "the analysis window"),
    ("rms", None, "float64", "RMS about the mean over the whole cycles of the window"),
    ("mean", None, "float64", "mean over the whole cycles of the window"),
    ("frequency", "Hz", "float64", "fundamental frequency (NaN: no whole cycle)"),
    ("cycles", "1", "int32", "whole fundamental cycles in the window"),
)
#: simulation statistics: name, unit, dtype, description
_STATS = (
    ("simulation_status", "", "int8", "how the simulation ended"),
    ("simulation_end", "s", "float64", "last output time reached"),
    ("simulation_steps", "1", "int32", "propagation steps"),
    ("simulation_events", "1", "int32", "free-play switches"),
    ("simulation_eigendecompositions", "1", "int32", "region matrices diagonalized"),
    ("simulation_dense_regions", "1", "int32", "regions propagated with the dense "
     "exponential"),
    ("simulation_evaluations", "1", "int32", "point evaluations in switch refinement"),
)


@dataclass(frozen=True, eq=False)
class SimulationSetup:
    """The simulation of one case: the closed-loop pieces of
    :func:`aeroservo.nonlinear.simulate` and its output times.

    Attributes
    ----------
    system : the linear plant (StateSpaceModel).
    t : output times, s.
    x0 : initial state (None: zero).
    elements : the piecewise-linear elements.
    inputs : external inputs by name (``simulate``'s ``inputs``), or None.
    """

    system: Any
    t: np.ndarray
    x0: np.ndarray | None
    elements: Sequence[Any]
    inputs: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class SimulationEngine:
    """Time simulation and LCO analysis of each case.

    Attributes
    ----------
    duration : simulated time, s (None: the target's default, e.g. the case file's).
    time_step : output step, s (None: the target's default).
    window : analysis window (t_start, t_end), s (None: the second half of the record).
    rtol : relative tolerance of the LCO classifier (:func:`~aeroservo.nonlinear.lco.
        analyze_lco`).
    lco_signal : the signal whose status ``"lco"`` marks a case as a limit cycle (the map's
        boundary); None: the first recorded signal.
    """

    duration: float | None = None
    time_step: float | None = None
    window: tuple[float, float] | None = None
    rtol: float = 1e-3
    lco_signal: str | None = None

    #: the name of the engine in a case file's ``[map] engine``
    name: ClassVar[str] = "time-simulation"

    def __post_init__(self) -> None:
        for f in ("duration", "time_step"):
            v = getattr(self, f)
            if v is not None and not (math.isfinite(v) and v > 0.0):
                raise ModelError(f"SimulationEngine: {f} must be a positive number of "
                                 f"seconds, got {v!r}")
        if self.window is not None:
            a, b = self.window
            if not (math.isfinite(a) and math.isfinite(b) and 0.0 <= a < b):
                raise ModelError(f"SimulationEngine: window must be 0 <= t_start < t_end "
                                 f"(s), got {self.window!r}")
            if self.duration is not None and b > self.duration * (1.0 + 1e-12):
                raise ModelError(f"SimulationEngine: window end {b:g} s is beyond the "
                                 f"duration {self.duration:g} s")
        if not 0.0 < self.rtol < 1.0:
            raise ModelError(f"SimulationEngine: rtol must be in (0, 1), got {self.rtol!r}")

    def quantities(self, signals: Sequence[str], units: Mapping[str, str]
                   ) -> tuple[Quantity, ...]:
        """The scalars recorded per case: for each signal ``s`` its LCO status,
        ``s_amplitude``, ``s_rms``, ``s_mean`` (the signal's unit), ``s_frequency`` (Hz) and
        ``s_cycles``; ``lco`` (1 where the :attr:`lco_signal`'s status is ``"lco"``, else
        0); and the simulation's status and statistics."""
        out = []
        for s in signals:
            for suffix, unit, dtype, text in _PER_SIGNAL:
                out.append(Quantity(f"{s}_{suffix}", units.get(s, "rad") if unit is None
                                    else unit, dtype, f"{s}: {text}",
                                    LCO_STATUSES if suffix == "status" else ()))
        lead = self.lco_signal or signals[0]
        out.append(Quantity("lco", "1", "int8", f"1: a settled limit cycle of {lead}, "
                            "0: none"))
        for name, unit, dtype, text in _STATS:
            out.append(Quantity(name, unit, dtype, text,
                                SIMULATION_STATUSES if name == "simulation_status" else ()))
        return tuple(out)

    def run(self, target: Any, point: Mapping[str, float], signals: Sequence[str]
            ) -> dict[str, float | int]:
        """One case: the simulation of ``target`` at ``point`` (axis name -> value) and the
        LCO analysis of ``signals``; the values of :meth:`quantities` by name."""
        from aeroservo.nonlinear import simulate
        from aeroservo.nonlinear.lco import lco_analysis

        setup = target.simulation(point, duration=self.duration, time_step=self.time_step)
        res = simulate(setup.system, setup.t, setup.x0, elements=setup.elements,
                       inputs=setup.inputs, outputs=list(signals))
        end = float(setup.t[-1])
        window = self.window or (0.5 * end, end)
        if window[1] > end * (1.0 + 1e-12):
            raise ModelError(f"window: its end {window[1]:g} s is beyond the simulated "
                             f"{end:g} s")
        lcos = lco_analysis(res, list(signals), window=window, rtol=self.rtol)
        out: dict[str, float | int] = {}
        for s in signals:
            a = lcos[s]
            out[f"{s}_status"] = status_code(a.status, LCO_STATUSES)
            out[f"{s}_amplitude"] = float(a.amplitude)
            out[f"{s}_rms"] = float(a.rms)
            out[f"{s}_mean"] = float(a.mean)
            out[f"{s}_frequency"] = (float("nan") if a.frequency_hz is None
                                     else float(a.frequency_hz))
            out[f"{s}_cycles"] = int(a.cycles)
        out["lco"] = int(lcos[self.lco_signal or signals[0]].status == "lco")
        st = res.stats
        out.update({"simulation_status": status_code(res.status, SIMULATION_STATUSES),
                    "simulation_end": float(res.t[-1]), "simulation_steps": int(st.steps),
                    "simulation_events": int(st.events),
                    "simulation_eigendecompositions": int(st.eigendecompositions),
                    "simulation_dense_regions": int(st.dense_regions),
                    "simulation_evaluations": int(st.evaluations)})
        return out
