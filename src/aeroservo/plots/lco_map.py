"""Heat maps of a two-axis LCO map (:func:`plot_lco_map`): the amplitude and the frequency of
the map's LCO signal over the two axes, with the LCO boundary (the contour between the cases
with a settled limit cycle and those without) drawn on both."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_lco_map"]


def _dataset(result: Any):
    ds = getattr(result, "dataset", result)
    if not hasattr(ds, "data_vars") or "lco" not in ds:
        raise ModelError("plot_lco_map: expected an LCO map (LCOMap or its xarray Dataset, "
                         "with the variable 'lco')")
    return ds


def plot_lco_map(result: Any, path: PathLike | None = None, *, signal: str | None = None,
                 figsize: tuple[float, float] = (11.0, 4.2)) -> Figure:
    """Amplitude and frequency heat maps of a two-axis LCO map, with the LCO boundary.

    Parameters
    ----------
    result : an :class:`~aeroservo.studies.lco_map.LCOMap` or its dataset (as read back
        from the map's netCDF or zarr file).
    path : save the figure there (atomically) when given.
    signal : the signal shown (default: the map's first recorded signal, whose status marks
        the ``lco`` variable unless the map chose another). Angles (rad) are shown in deg.
    figsize : figure size, inches.

    Returns
    -------
    matplotlib.figure.Figure
        Left: amplitude (half peak-to-peak over the analysis window); right: frequency (Hz)
        where the signal oscillates; the black line on both is the 0.5 contour of ``lco``
        (1 where the case settled on a limit cycle), i.e. the LCO boundary.
    """
    ds = _dataset(result)
    dims = list(ds["lco"].dims)
    if len(dims) != 2:
        raise ModelError(f"plot_lco_map: heat maps need a map of 2 axes, got {len(dims)} "
                         f"({', '.join(dims)})")
    signals = str(ds.attrs.get("signals", "")).split()
    name = signal or (signals[0] if signals else None)
    if name is None or f"{name}_amplitude" not in ds:
        raise ModelError(f"plot_lco_map: no signal {name!r} in the map (recorded: {signals})")
    units = json.loads(ds.attrs.get("signal_units", "{}"))
    unit = units.get(name, ds[f"{name}_amplitude"].attrs.get("units", ""))
    amp = np.asarray(ds[f"{name}_amplitude"].values, dtype=float)
    if unit == "rad":
        amp, unit = np.degrees(amp), "deg"
    freq = np.asarray(ds[f"{name}_frequency"].values, dtype=float)
    lco = np.asarray(ds["lco"].values, dtype=float)
    lco[lco < 0] = np.nan  # pending cases
    x = np.asarray(ds[dims[0]].values, dtype=float)
    y = np.asarray(ds[dims[1]].values, dtype=float)

    def label(d: str) -> str:
        a = ds[d].attrs
        u = a.get("units", "")
        return f"{a.get('axis_name', d)}" + (f", {u}" if u and u != "-" else "")

    fig = _figure(figsize)
    axes = fig.subplots(1, 2)
    panels = ((amp, f"{name} amplitude, {unit}", "viridis"),
              (freq, f"{name} frequency, Hz", "plasma"))
    for ax, (data, title, cmap) in zip(axes, panels, strict=True):
        shown = np.ma.masked_invalid(data.T)
        mesh = ax.pcolormesh(x, y, shown, shading="nearest", cmap=cmap)
        fig.colorbar(mesh, ax=ax, label=title)
        finite = lco[np.isfinite(lco)]
        if finite.size and finite.min() < 0.5 < finite.max() and min(x.size, y.size) >= 2:
            ax.contour(x, y, lco.T, levels=[0.5], colors="k", linewidths=1.5)
        ax.set_xlabel(label(dims[0]))
        ax.set_ylabel(label(dims[1]))
        ax.set_title(title.split(",")[0] + " (black: LCO boundary)")
    model = ds.attrs.get("model", "")
    n = int(np.nansum(lco == 1))
    fig.suptitle(f"LCO map of {model}: {n} of {int(np.isfinite(lco).sum())} cases with a "
                 "settled limit cycle")
    return _finish(fig, path)
