"""Time histories: stacked panels of signals, and the maneuver figures of the reference
paper (Figs. 4, 6-8) from a simulation result."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_maneuver", "plot_time_histories"]


def _signal_lines(
    name: str, value: ArrayLike | Mapping[str, ArrayLike], n_t: int
) -> list[tuple[str | None, NDArray[np.float64]]]:
    items = value.items() if isinstance(value, Mapping) else [(None, value)]
    out: list[tuple[str | None, NDArray[np.float64]]] = []
    for label, arr in items:
        where = f"signals[{name!r}]" + ("" if label is None else f"[{label!r}]")
        if np.iscomplexobj(arr):
            raise ModelError(f"{where}: expected real values, got complex")
        try:
            a = np.asarray(arr, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ModelError(f"{where}: expected an array of numbers") from exc
        if a.ndim == 0 or a.ndim > 2 or a.shape[0] != n_t:
            raise ModelError(f"{where}: expected shape ({n_t},) or ({n_t}, m) to match t, "
                             f"got {a.shape}")
        if a.ndim == 1:
            out.append((None if label is None else str(label), a))
        else:
            prefix = name if label is None else str(label)
            out.extend((f"{prefix}[{c}]", a[:, c]) for c in range(a.shape[1]))
    if not out:
        raise ModelError(f"signals[{name!r}]: no lines to plot")
    return out


def plot_time_histories(
    t: ArrayLike,
    signals: Mapping[str, ArrayLike | Mapping[str, ArrayLike]],
    *,
    units: Mapping[str, str] | None = None,
    title: str | None = None,
    path: PathLike | None = None,
) -> Figure:
    """Time histories in stacked panels sharing the time axis (s).

    One panel per entry of ``signals``, in order; an entry is one array, a 2-D array
    (n_t, m) of m lines, or a mapping of line labels to arrays, e.g.
    ``{"aileron deflection": {"right": d_r, "left": d_l}, "roll rate": {"response": p,
    "command": p_c}}`` as in the reference paper's figures. Values are drawn as given:
    convert to display units first (angles in degrees) and say so in ``units``.

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Time, s.
    signals : mapping of str to array_like or to mapping of str to array_like
        Panels and their lines, each with n_t samples (NaN leaves a gap).
    units : mapping of str to str or None
        Unit of each panel, by panel name (e.g. ``{"aileron deflection": "deg"}``), shown in
        its axis label; panels not listed get the label "-" (dimensionless).
    title : str or None
        Figure title.
    path : str, path-like or None
        Save the figure there (:func:`save_figure`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    t_arr = np.asarray(t, dtype=np.float64)
    if t_arr.ndim != 1 or t_arr.size == 0 or not np.all(np.isfinite(t_arr)):
        raise ModelError(f"t: expected a non-empty finite 1-D array, got shape {t_arr.shape}")
    if not isinstance(signals, Mapping) or not signals:
        raise ModelError("signals: expected a non-empty mapping of panel names to arrays")
    units = {} if units is None else dict(units)
    unknown = sorted(set(units) - set(signals))
    if unknown:
        raise ModelError(f"units: no signal named {unknown} (signals: {list(signals)})")
    panels = [(str(name), _signal_lines(str(name), value, t_arr.size))
              for name, value in signals.items()]
    fig = _figure((8.0, 1.9 * len(panels) + 0.9))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, lines) in zip(axes, panels, strict=True):
        for label, values in lines:
            ax.plot(t_arr, values, lw=1.2, label=label)
        ax.set_ylabel(f"{name}, {units.get(name, '-')}")
        ax.grid(True, lw=0.3)
        if any(label is not None for label, _ in lines):
            ax.legend(fontsize="small", loc="best")
    axes[-1].set_xlabel("Time t, s")
    if title is not None:
        fig.suptitle(title)
    return _finish(fig, path)


#: actuator panels of :func:`plot_maneuver`: output-name prefix, panel, unit, scale to it
_ACTUATOR_PANELS = {
    "delta_s": ("delta_s_", "deg", 180.0 / np.pi),
    "delta_c": ("delta_c_", "deg", 180.0 / np.pi),
    "aero hinge moment": ("HM_", "N m", 1.0),
}
#: panel order of :func:`plot_maneuver` (the paper's)
_MANEUVER_ORDER = ("delta_s", "delta_c", "roll rate", "aero hinge moment")


def plot_maneuver(result, *, roll_rate: str = "roll_rate", title: str | None = None,
                  path: PathLike | None = None) -> Figure:
    """Time histories of a maneuver in the style of the reference paper's Figs. 4, 6-8, from a
    :class:`~aeroservo.nonlinear.SimulationResult`: the actuator spring deformations
    ``delta_s_*`` (deg, e.g. right and left aileron), the actuator outputs ``delta_c_*``
    (deg; not the rates ``delta_c_rate_*``), the roll rate ``roll_rate`` (the sensor's name)
    with its reference ``p_ref`` (rad/s) and the aerodynamic hinge moments ``HM_*`` (N m).
    Each line is labelled by the rest of its output name (``delta_s_aileron_right``:
    "aileron right"); outputs the result does not have are left out."""
    names = list(result.output_names)
    panels: dict = {}
    units: dict = {}
    for panel, (prefix, unit, scale) in _ACTUATOR_PANELS.items():
        lines = {n[len(prefix):].replace("_", " "): np.asarray(result[n]) * scale
                 for n in names if n.startswith(prefix) and not n.startswith("delta_c_rate_")}
        if lines:
            panels[panel], units[panel] = lines, unit
    rr = {label: np.asarray(result[n]) for label, n in (("roll rate", roll_rate),
                                                         ("reference", "p_ref")) if n in names}
    if rr:
        panels["roll rate"], units["roll rate"] = rr, "rad/s"
    if not panels:
        raise ModelError("plot_maneuver: the result has none of the maneuver outputs "
                         f"(delta_s_*, delta_c_*, {roll_rate}, p_ref, HM_*)")
    panels = {k: panels[k] for k in _MANEUVER_ORDER if k in panels}
    return plot_time_histories(result.t, panels, units=units, title=title, path=path)
