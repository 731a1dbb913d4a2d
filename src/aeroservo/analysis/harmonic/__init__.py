"""Harmonic balance of linear plants closed by piecewise-linear elements (issue 15).

- :class:`HarmonicPlant` -- the linear part in the frequency domain, seen by the elements
  (:mod:`aeroservo.analysis.harmonic.plant`).
"""

from aeroservo.analysis.harmonic.plant import HarmonicPlant

__all__ = ["HarmonicPlant"]
