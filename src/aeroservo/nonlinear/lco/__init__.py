"""Limit-cycle oscillation (LCO) analysis of time histories.

Free-play systems settle on limit cycles that are periodic but rarely sinusoidal (flat or
clipped parts, a mean offset, period doubling), or they decay, grow, or wander
(quasi-periodic / chaotic motion). :func:`analyze_lco` classifies one output signal over an
analysis window and measures its cycle; :func:`lco_analysis` does it for the outputs of a
:class:`~aeroservo.nonlinear.SimulationResult`; :func:`oscillation_episodes` finds the bursts
of oscillation of a signal whose centre moves (a slow manoeuvre through a free-play zone).

**Cycles.** A cycle runs from one upward crossing of the centre level to the next. The
crossings are found with hysteresis (a Schmitt trigger): a crossing counts only after the
signal went below ``level - h`` and then reached ``level + h``; its time is the last upward
crossing of ``level`` before ``level + h`` was reached, interpolated linearly between the
samples. Ripples smaller than ``h`` around the level therefore make no extra cycles. The
extremes of a cycle are the sample extremes refined by the vertex of the parabola through the
extreme sample and its neighbours (so a coarse sampling does not bias the amplitude by the
sampling phase).
"""

# A package of one concept per module: results (LCO, Episode), cycles (criteria and cycle
# measurements), analysis (analyze_lco, lco_analysis), episodes (oscillation_episodes),
# harmonics (first_harmonic).
# (the classification constants stay importable from here)
from aeroservo.nonlinear.lco.analysis import analyze_lco, lco_analysis
from aeroservo.nonlinear.lco.cycles import (  # noqa: F401
    FLOOR_REL,
    GAP_RATIO,
    HYSTERESIS,
    MAX_SUBHARMONIC,
    MIN_CYCLES,
    SUBHARMONIC_SEPARATION,
)
from aeroservo.nonlinear.lco.episodes import oscillation_episodes
from aeroservo.nonlinear.lco.harmonics import first_harmonic
from aeroservo.nonlinear.lco.results import LCO, Episode

__all__ = ["LCO", "Episode", "analyze_lco", "first_harmonic", "lco_analysis",
           "oscillation_episodes"]
