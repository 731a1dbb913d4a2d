"""Linear flutter from a family of linear systems over airspeed: root loci and crossings.

A family is given either as a state matrix :math:`A(V)` (e.g. the plant of Eq. 6 of the
reference paper, :math:`\\dot x = A(V)\\,x`) or as an *eigen-solver* ``eig_at(V) -> (roots,
vectors)`` (e.g. the p-k method, :mod:`aeroservo.analysis.pk`). Its roots :math:`\\lambda(V)`
(1/s) are

* tracked continuously through the speed sweep (:func:`root_locus`, :func:`track_roots`):
  consecutive speeds are matched by a minimum-total-distance assignment (Hungarian algorithm,
  ``scipy.optimize.linear_sum_assignment``) between the roots at :math:`V_{n+1}` and the
  linear extrapolation of each branch from :math:`V_{n-1}, V_n`, optionally penalizing
  dissimilar eigenvectors; where a match is ambiguous the speed step is halved (intermediate
  speeds are inserted) until it is not;
* searched for crossings of the imaginary axis (:func:`flutter_points`): a branch whose real
  part goes from :math:`\\le 0` to :math:`> 0` becomes unstable (onset), one going back
  restabilizes (end of a *hump*). A crossing with :math:`\\mathrm{Im}\\,\\lambda = 0` (a real
  root through zero) is a static *divergence*, any other one *flutter*.

Damping conventions (used throughout): the real part :math:`\\mathrm{Re}\\,\\lambda` in 1/s
(positive = unstable), the damping ratio :math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|`
(positive = stable) and :math:`g = 2\\zeta` (positive = stable; note that the "structural
damping required" g of V-g plots and Nastran's :math:`g = 2\\,\\mathrm{Re}\\,p/\\mathrm{Im}\\,p`
have the opposite sign). Frequencies are :math:`|\\mathrm{Im}\\,\\lambda|` in rad/s and
:math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` in Hz.

References
----------
.. [1] D. H. Hodges and G. A. Pierce, *Introduction to Structural Dynamics and
   Aeroelasticity*, 2nd ed., Cambridge University Press, 2011, chapter 5.
.. [2] H. W. Kuhn, "The Hungarian method for the assignment problem", Naval Research
   Logistics Quarterly 2, 1955, pp. 83-97.
"""

# A package of one concept per module: locus (RootLocus, VGData, check_speeds), tracking
# (eigen_solver, track_roots, root_locus), points (FlutterPoint, flutter_points).
# (the array aliases FloatArray, ComplexArray, BoolArray stay importable from here)
from aeroservo.analysis.flutter.locus import (  # noqa: F401
    BoolArray,
    ComplexArray,
    EigenSolver,
    FloatArray,
    RootLocus,
    VGData,
    check_speeds,
    vg_data,
)
from aeroservo.analysis.flutter.points import FlutterPoint, flutter_points
from aeroservo.analysis.flutter.tracking import eigen_solver, root_locus, track_roots

__all__ = [
    "EigenSolver",
    "FlutterPoint",
    "RootLocus",
    "VGData",
    "check_speeds",
    "eigen_solver",
    "flutter_points",
    "root_locus",
    "track_roots",
    "vg_data",
]
