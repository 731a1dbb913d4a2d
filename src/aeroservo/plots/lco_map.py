"""Heat maps of a two-axis LCO map (:func:`plot_lco_map`): the amplitude and the frequency of
the map's LCO signal over the two axes, with the LCO boundary (the contour between the cases
with a limit cycle and those without) drawn on both; one row of panels per engine of the map
(:mod:`aeroservo.studies.lco_map`: the time simulation's settled cycles, the harmonic
balance's stable ones)."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_lco_map"]

#: per engine: (amplitude variable of signal s, frequency variable, what ``lco`` marks)
_ENGINE_PANELS = {
    "time-simulation": ("{s}_amplitude", "{s}_frequency", "settled limit cycle"),
    "harmonic-balance": ("{s}_cycle_amplitude", "frequency", "stable limit cycle"),
}


def _engines(ds) -> list[tuple[str, str]]:
    """(engine name, variable prefix) of each engine of the map, from its ``engine``
    attribute (a map without it: one time-simulation engine)."""
    try:
        names = [e["name"] for e in json.loads(ds.attrs.get("engine", "[]"))]
    except (ValueError, TypeError, KeyError):
        names = []
    names = [n for n in names if n in _ENGINE_PANELS] or ["time-simulation"]
    if len(names) == 1:
        return [(names[0], "")]
    return [(n, n.replace("-", "_") + "_") for n in names]


def _dataset(result: Any):
    ds = getattr(result, "dataset", result)
    if not hasattr(ds, "data_vars") or not any(f"{p}lco" in ds for _, p in _engines(ds)):
        raise ModelError("plot_lco_map: expected an LCO map (LCOMap or its xarray Dataset, "
                         "with the variable 'lco', or '<engine>_lco' per engine)")
    return ds


def plot_lco_map(result: Any, path: PathLike | None = None, *, signal: str | None = None,
                 figsize: tuple[float, float] | None = None) -> Figure:
    """Amplitude and frequency heat maps of a two-axis LCO map, with the LCO boundary, one row
    per engine.

    Parameters
    ----------
    result : an :class:`~aeroservo.studies.lco_map.LCOMap` or its dataset (as read back
        from the map's netCDF or zarr file).
    path : save the figure there (atomically) when given.
    signal : the signal shown (default: the map's first recorded signal, whose status marks
        the time simulation's ``lco`` variable unless the map chose another). Angles (rad)
        are shown in deg.
    figsize : figure size, inches (default 11 x 4.2 per engine).

    Returns
    -------
    matplotlib.figure.Figure
        Per engine (its variables prefixed by its name when the map has several) a row:
        left the amplitude (time simulation: half peak-to-peak over the analysis window;
        harmonic balance: of the reported cycle, ``<s>_cycle_amplitude``), right the
        frequency (Hz) where there is a cycle; the black line on both is the 0.5 contour of
        the engine's ``lco`` (time simulation: the case settled on a limit cycle; harmonic
        balance: a stable cycle exists), i.e. its LCO boundary.
    """
    ds = _dataset(result)
    engines = [(n, p) for n, p in _engines(ds) if f"{p}lco" in ds]
    dims = list(ds[f"{engines[0][1]}lco"].dims)
    if len(dims) != 2:
        raise ModelError(f"plot_lco_map: heat maps need a map of 2 axes, got {len(dims)} "
                         f"({', '.join(dims)})")
    signals = str(ds.attrs.get("signals", "")).split()
    name = signal or (signals[0] if signals else None)
    units = json.loads(ds.attrs.get("signal_units", "{}"))
    x = np.asarray(ds[dims[0]].values, dtype=float)
    y = np.asarray(ds[dims[1]].values, dtype=float)

    def label(d: str) -> str:
        a = ds[d].attrs
        u = a.get("units", "")
        return f"{a.get('axis_name', d)}" + (f", {u}" if u and u != "-" else "")

    fig = _figure(figsize or (11.0, 4.2 * len(engines)))
    axes = np.asarray(fig.subplots(len(engines), 2)).reshape(len(engines), 2)
    counts = []
    for row, (engine, prefix) in zip(axes, engines, strict=True):
        amp_var, freq_var, marks = _ENGINE_PANELS[engine]
        amp_name = prefix + amp_var.format(s=name)
        if name is None or amp_name not in ds:
            raise ModelError(f"plot_lco_map: no signal {name!r} in the map (recorded: "
                             f"{signals})")
        unit = units.get(name, ds[amp_name].attrs.get("units", ""))
        amp = np.asarray(ds[amp_name].values, dtype=float)
        if unit == "rad":
            amp, unit = np.degrees(amp), "deg"
        freq = np.asarray(ds[prefix + freq_var.format(s=name)].values, dtype=float)
        lco = np.asarray(ds[f"{prefix}lco"].values, dtype=float)
        lco[lco < 0] = np.nan  # pending cases
        counts.append(f"{engine} {int(np.nansum(lco == 1))}")
        tag = f" ({engine})" if len(engines) > 1 else ""
        panels = ((amp, f"{name} amplitude, {unit}", "viridis"),
                  (freq, f"{name} frequency, Hz" if freq_var.startswith("{s}")
                   else "cycle frequency, Hz", "plasma"))
        for ax, (data, title, cmap) in zip(row, panels, strict=True):
            shown = np.ma.masked_invalid(data.T)
            mesh = ax.pcolormesh(x, y, shown, shading="nearest", cmap=cmap)
            fig.colorbar(mesh, ax=ax, label=title)
            finite = lco[np.isfinite(lco)]
            if finite.size and finite.min() < 0.5 < finite.max() and min(x.size, y.size) >= 2:
                ax.contour(x, y, lco.T, levels=[0.5], colors="k", linewidths=1.5)
            ax.set_xlabel(label(dims[0]))
            ax.set_ylabel(label(dims[1]))
            ax.set_title(title.split(",")[0] + (tag or " (black: LCO boundary)"))
    model = ds.attrs.get("model", "")
    total = int((np.asarray(ds[f"{engines[0][1]}lco"].values) >= 0).sum())  # not pending
    if len(engines) == 1:
        marks = _ENGINE_PANELS[engines[0][0]][2]
        head = f"{counts[0].split()[-1]} of {total} cases with a {marks}"
    else:
        head = (f"cases with a limit cycle of {total}: " + ", ".join(counts) + "\n(black: "
                "the LCO boundary; " + "; ".join(
                    f"{n}: {_ENGINE_PANELS[n][2]}" for n, _ in engines) + ")")
    fig.suptitle(f"LCO map of {model}: {head}")
    return _finish(fig, path)
