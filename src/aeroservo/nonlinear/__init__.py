"""Nonlinear elements around the linear plant (free play, Eqs. 8-11), the exact event-driven
piecewise-linear integrator and the limit-cycle analysis of its time histories.

- :class:`FreePlay`, :class:`PiecewiseLinear` (:class:`Region`, :data:`Element`) -- the
  elements (:mod:`aeroservo.nonlinear.elements`);
- :func:`simulate` -> :class:`SimulationResult` (:class:`Event`, :class:`SimulationStats`) --
  the exact event-driven simulation (:mod:`aeroservo.nonlinear.simulate`);
- :func:`analyze_lco`, :func:`lco_analysis` -> :class:`LCO`; :func:`oscillation_episodes` ->
  :class:`Episode` (:mod:`aeroservo.nonlinear.lco`).
"""

from aeroservo.nonlinear.elements import Element, FreePlay, PiecewiseLinear, Region
from aeroservo.nonlinear.lco import LCO, Episode, analyze_lco, lco_analysis, oscillation_episodes
from aeroservo.nonlinear.simulate import Event, SimulationResult, SimulationStats, simulate

__all__ = [
    "LCO",
    "Element",
    "Episode",
    "Event",
    "FreePlay",
    "PiecewiseLinear",
    "Region",
    "SimulationResult",
    "SimulationStats",
    "analyze_lco",
    "lco_analysis",
    "oscillation_episodes",
    "simulate",
]
