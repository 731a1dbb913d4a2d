"""Limit-cycle figures: LCO RMS against U/U_F (validation against experiment) and LCO
amplitude and frequency against airspeed."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_lco_amplitude", "plot_lco_rms"]

#: panels of :func:`plot_lco_rms`: series key, experiment key, axis label
_LCO_PANELS = (
    ("rms_beta", "beta", "Flap RMS β / total gap, -"),
    ("rms_alpha", "alpha", "Pitch RMS α / total gap, -"),
    ("rms_h", "h", "Plunge RMS h, cm"),
)


def _lco_column(rows: Sequence[Mapping[str, object]], key: str) -> NDArray[np.float64]:
    out = np.empty(len(rows))
    for i, row in enumerate(rows):
        if not isinstance(row, Mapping) or key not in row:
            raise ModelError(f"series[{i}]: expected a mapping with key {key!r}")
        v = row[key]
        try:
            out[i] = np.nan if v is None else float(v)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ModelError(f"series[{i}][{key!r}]: expected a number, got {v!r}") from None
    return out


def plot_lco_rms(
    series: Sequence[Mapping[str, object]],
    experiment: Mapping[str, tuple[ArrayLike, ArrayLike]] | None = None,
    path: PathLike | None = None,
    *,
    title: str | None = None,
) -> Figure:
    """RMS of a limit-cycle response against U/U_F: flap, pitch and plunge panels.

    Parameters
    ----------
    series : rows with keys ``u_over_uf``, ``rms_beta``, ``rms_alpha``, ``rms_h`` (e.g. the
        series of the ``conner1997`` validation case: angles divided by the total free-play
        gap, plunge in cm; None for a missing value), drawn as lines with markers.
    experiment : ``{"beta": (u_over_uf, rms), "alpha": ..., "h": ...}`` in the same units,
        drawn as markers (any key may be missing); None for none.
    path : save the figure there (:func:`save_figure`).
    title : figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if isinstance(series, Mapping) or not isinstance(series, Sequence) or not series:
        raise ModelError("series: expected a non-empty sequence of rows (mappings)")
    u = _lco_column(series, "u_over_uf")
    exp = {} if experiment is None else experiment
    if not isinstance(exp, Mapping):
        raise ModelError("experiment: expected a mapping of output names to (u, rms)")
    known = {e for _, e, _ in _LCO_PANELS}
    unknown = sorted(set(exp) - known)
    if unknown:
        raise ModelError(f"experiment: unknown outputs {unknown} (expected {sorted(known)})")
    fig = _figure((7.0, 8.0))
    axes = fig.subplots(3, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (key, name, label) in zip(axes, _LCO_PANELS, strict=True):
        ax.plot(u, _lco_column(series, key), "-o", ms=4, lw=1.2, label="simulation")
        if name in exp:
            try:
                eu, ev = (np.asarray(a, dtype=np.float64) for a in exp[name])
            except (TypeError, ValueError):
                raise ModelError(f"experiment[{name!r}]: expected a pair of arrays "
                                 "(u_over_uf, rms)") from None
            if eu.shape != ev.shape or eu.ndim != 1:
                raise ModelError(f"experiment[{name!r}]: u and rms must be 1-D arrays of the "
                                 f"same length, got {eu.shape} and {ev.shape}")
            ax.plot(eu, ev, "s", ms=5, mfc="none", color="k", label="experiment")
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize="small", loc="best")
    axes[-1].set_xlabel("Airspeed U/U_F, -")
    if title is not None:
        fig.suptitle(title)
    return _finish(fig, path)


def plot_lco_amplitude(rows, *, gap_deg: float | None = None,
                       flutter_speed: float | None = None, title: str | None = None,
                       path: PathLike | None = None) -> Figure:
    """LCO amplitude (deg, right and left aileron) and frequency (Hz) against airspeed (m/s)
    from :func:`aeroservo.studies.scenarios.lco_speed_sweep` rows; the half-gap and the
    linear disconnected-actuator flutter speed are marked when given. Speeds without an
    oscillation (status other than lco/irregular/growing) are drawn at zero amplitude."""
    if not rows:
        raise ModelError("plot_lco_amplitude: no rows")
    v = np.array([r["speed"] for r in rows], dtype=float)

    def col(key: str) -> np.ndarray:
        return np.array([np.nan if r.get(key) is None else float(r[key]) for r in rows])

    fig = _figure((7.5, 6.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(v, col("amplitude_right_deg"), "o-", label="right aileron")
    ax1.plot(v, col("amplitude_left_deg"), "s--", label="left aileron")
    if gap_deg is not None:
        ax1.axhline(gap_deg, color="0.5", lw=0.8, ls=":", label="half-gap")
    ax2.plot(v, col("frequency_hz"), "o-", color="C2")
    for ax in (ax1, ax2):
        if flutter_speed is not None:
            ax.axvline(flutter_speed, color="C3", lw=0.8, ls="--")
        ax.grid(True, alpha=0.4)
    ax1.set_ylabel("LCO amplitude, deg")
    ax1.legend(loc="best", fontsize="small")
    ax2.set_ylabel("frequency, Hz")
    ax2.set_xlabel("airspeed V, m/s")
    if title:
        fig.suptitle(title)
    return _finish(fig, path)
