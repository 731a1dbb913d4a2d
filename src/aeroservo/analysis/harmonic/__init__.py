"""Harmonic balance of linear plants closed by piecewise-linear elements.

- :class:`HarmonicPlant` -- the linear part in the frequency domain, seen by the elements
  (:mod:`aeroservo.analysis.harmonic.plant`); :class:`StateSpaceHarmonicPlant` -- one from a
  state-space plant (:mod:`aeroservo.analysis.harmonic.statespace`);
- :func:`harmonic_balance` -- the limit cycle by Newton's method, :class:`HarmonicSolution`
  (:mod:`aeroservo.analysis.harmonic.solve`); :func:`multi_harmonic_balance` -- the same
  with harmonics 1..K (:mod:`aeroservo.analysis.harmonic.multi`); :func:`cycle_monodromy`,
  :func:`hill_exponents` -- its Floquet stability (:mod:`aeroservo.analysis.harmonic.floquet`);
  :func:`continue_multi_branch` -- its pseudo-arclength continuation with the multipliers
  and folds (:mod:`aeroservo.analysis.harmonic.multi_continuation`);
- :func:`continue_branch` -- pseudo-arclength continuation in a parameter with folds
  (:class:`LCOBranch`, :class:`Fold`), :func:`solve_at_amplitude`, :func:`scale_branch`
  (:mod:`aeroservo.analysis.harmonic.continuation`).
"""

from aeroservo.analysis.harmonic.continuation import (
    Fold,
    LCOBranch,
    continue_branch,
    join_branches,
    scale_branch,
    scale_element,
    solve_at_amplitude,
)
from aeroservo.analysis.harmonic.floquet import (
    FloquetStability,
    cycle_monodromy,
    cycle_state,
    hill_exponents,
    switching_phases,
)
from aeroservo.analysis.harmonic.multi import MultiHarmonicSolution, multi_harmonic_balance
from aeroservo.analysis.harmonic.multi_continuation import MultiBranch, continue_multi_branch
from aeroservo.analysis.harmonic.plant import HarmonicPlant
from aeroservo.analysis.harmonic.solve import (
    HarmonicSolution,
    harmonic_balance,
    harmonic_derivative,
)
from aeroservo.analysis.harmonic.statespace import StateSpaceHarmonicPlant

__all__ = [
    "FloquetStability",
    "Fold",
    "HarmonicPlant",
    "HarmonicSolution",
    "LCOBranch",
    "MultiBranch",
    "MultiHarmonicSolution",
    "StateSpaceHarmonicPlant",
    "continue_branch",
    "continue_multi_branch",
    "cycle_monodromy",
    "cycle_state",
    "harmonic_balance",
    "harmonic_derivative",
    "hill_exponents",
    "join_branches",
    "multi_harmonic_balance",
    "scale_branch",
    "scale_element",
    "solve_at_amplitude",
    "switching_phases",
]
