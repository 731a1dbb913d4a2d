"""Figures of aeroservo results: mode shapes, GAF fits, root loci and V-g/V-f diagrams, time
histories and maneuvers, limit cycles.

Every function takes results objects (:class:`~aeroservo.analysis.flutter.RootLocus`,
:class:`~aeroservo.analysis.flutter.FlutterPoint`,
:class:`~aeroservo.studies.flutter.FlutterCase`, :class:`~aeroservo.rfa.core.RFA`,
:class:`~aeroservo.aero.gaf.GAF`, :class:`~aeroservo.structure.modes.ModalBasis`,
:class:`~aeroservo.nonlinear.SimulationResult`, ...), builds a
:class:`matplotlib.figure.Figure` on an Agg canvas and returns it; with ``path`` it also
saves the figure atomically (:func:`save_figure`). Nothing here touches ``matplotlib.pyplot``
or its global state, so the functions work without a display, need no backend switch and
leave the user's backend alone. matplotlib is imported lazily, on the first figure: importing
this package does not import it, and the numerical modules never import this one.

Modules, one per figure family: :mod:`~aeroservo.plots.modes` (mode shapes),
:mod:`~aeroservo.plots.aero` (GAF and RFA fits), :mod:`~aeroservo.plots.flutter` (root loci,
V-g/V-f, configuration grids), :mod:`~aeroservo.plots.time_histories` (time histories,
maneuvers), :mod:`~aeroservo.plots.lco` (LCO RMS and amplitude against speed),
:mod:`~aeroservo.plots.lco_branches` (harmonic-balance LCO branches); the shared
figure and file handling in :mod:`~aeroservo.plots._figures`.

Conventions (those of :mod:`aeroservo.analysis.flutter`): the real part
:math:`\\mathrm{Re}\\,\\lambda` in 1/s (positive = unstable), the damping ratio
:math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|` and :math:`g = 2\\zeta` (positive =
stable), frequencies :math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` in Hz, airspeeds in m/s.
"""

from aeroservo.plots._figures import DPI, save_figure
from aeroservo.plots.aero import plot_gaf_fit, plot_rfa_fit
from aeroservo.plots.flutter import plot_flutter_cases, plot_root_locus, plot_vg_vf
from aeroservo.plots.lco import plot_lco_amplitude, plot_lco_rms
from aeroservo.plots.lco_branches import plot_lco_branches
from aeroservo.plots.modes import plot_mode_shape
from aeroservo.plots.time_histories import plot_maneuver, plot_time_histories

__all__ = [
    "DPI",
    "plot_flutter_cases",
    "plot_gaf_fit",
    "plot_lco_amplitude",
    "plot_lco_branches",
    "plot_lco_rms",
    "plot_maneuver",
    "plot_mode_shape",
    "plot_rfa_fit",
    "plot_root_locus",
    "plot_time_histories",
    "plot_vg_vf",
    "save_figure",
]
