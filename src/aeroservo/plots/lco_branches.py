"""LCO branches against a parameter (:func:`plot_lco_branches`): amplitude and frequency of
harmonic-balance branches (:class:`~aeroservo.analysis.harmonic.LCOBranch`), stable parts
solid, unstable dashed, folds marked, time-simulation points on top."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _colors, _figure, _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from aeroservo.analysis.harmonic import LCOBranch
    from aeroservo.nonlinear.lco import LCO

__all__ = ["plot_lco_branches"]


def _runs(stable: Sequence[bool]) -> list[tuple[int, int, bool]]:
    """(start, stop inclusive, stable) of the runs of equal stability (sharing end points)."""
    out = []
    i = 0
    while i < len(stable):
        j = i
        while j + 1 < len(stable) and stable[j + 1] == stable[i]:
            j += 1
        out.append((i, min(j + 1, len(stable) - 1), bool(stable[i])))
        i = j + 1
    return out


def plot_lco_branches(
    branches: Sequence[LCOBranch],
    simulations: Sequence[tuple[float, LCO]] = (),
    path: PathLike | None = None,
    *,
    element: int = 0,
    amplitude_scale: float = 1.0,
    amplitude_label: str = "amplitude",
    parameter_scale: float = 1.0,
    parameter_label: str | None = None,
    names: Sequence[str] | None = None,
    title: str | None = None,
) -> Figure:
    """Amplitude (top) and frequency (bottom) of LCO branches against their parameter.

    Parameters
    ----------
    branches : harmonic-balance branches (:func:`~aeroservo.analysis.harmonic.continue_branch`);
        stable points (describing-function criterion) solid, unstable dashed, folds as
        diamonds.
    simulations : (parameter, :class:`~aeroservo.nonlinear.lco.LCO`) of time simulations,
        drawn as markers: the half peak-to-peak amplitude and the frequency of the settled
        cycles (other statuses are left out).
    element : which element's amplitude is drawn.
    amplitude_scale, parameter_scale : factors applied to the amplitudes and the parameter
        (e.g. 1/gap and 1/U_F); labels ``amplitude_label``, ``parameter_label`` (default the
        branch's parameter and unit).
    names : legend names of the branches (default "branch 1", ...).
    path : save the figure there (:func:`~aeroservo.plots.save_figure`).
    """
    if isinstance(branches, str) or not isinstance(branches, Sequence) or not branches:
        raise ModelError("branches: expected a non-empty sequence of LCOBranch")
    if names is not None and len(names) != len(branches):
        raise ModelError(f"names: expected {len(branches)} names, got {len(names)}")
    fig = _figure((7.0, 6.5))
    ax_a, ax_f = fig.subplots(2, 1, sharex=True, squeeze=False)[:, 0]
    colors = _colors(len(branches))
    for k, br in enumerate(branches):
        if not br.solutions:
            raise ModelError(f"branches[{k}]: the branch has no points")
        if not 0 <= element < len(br.solutions[0].amplitudes):
            raise ModelError(f"element: expected 0..{len(br.solutions[0].amplitudes) - 1}, "
                             f"got {element}")
        p = np.asarray(br.values) * parameter_scale
        a = br.amplitudes(element) * amplitude_scale
        f = br.frequencies_hz
        name = names[k] if names is not None else f"branch {k + 1}"
        for i0, i1, stable in _runs(br.stable):
            sl = slice(i0, i1 + 1)
            style = "-" if stable else "--"
            lab = f"{name} ({'stable' if stable else 'unstable'})"
            ax_a.plot(p[sl], a[sl], style, color=colors[k], lw=1.6, label=lab)
            ax_f.plot(p[sl], f[sl], style, color=colors[k], lw=1.6)
        for j, fold in enumerate(br.folds):
            ax_a.plot(fold.parameter * parameter_scale,
                      fold.solution.amplitudes[element] * amplitude_scale, "D",
                      color=colors[k], ms=7, mfc="none", label="fold" if j == 0 else None)
            ax_f.plot(fold.parameter * parameter_scale, fold.solution.frequency_hz, "D",
                      color=colors[k], ms=7, mfc="none")
    pts = [(float(u), lco) for u, lco in simulations if lco.settled
           and lco.frequency_hz is not None]
    if pts:
        ax_a.plot([u * parameter_scale for u, _ in pts],
                  [lco.amplitude * amplitude_scale for _, lco in pts], "ko", ms=4,
                  label="time simulation (half peak-to-peak)")
        ax_f.plot([u * parameter_scale for u, _ in pts], [lco.frequency_hz for _, lco in pts],
                  "ko", ms=4)
    br0 = branches[0]
    ax_f.set_xlabel(parameter_label or f"{br0.parameter}, {br0.unit}")
    ax_a.set_ylabel(amplitude_label)
    ax_f.set_ylabel("frequency, Hz")
    for ax in (ax_a, ax_f):
        ax.grid(True, alpha=0.3)
    ax_a.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _finish(fig, path)
