"""Figures of aeroservo results: root loci, V-g/V-f diagrams, RFA fits, mode shapes and time
histories.

Every function takes results objects (:class:`~aeroservo.analysis.flutter.RootLocus`,
:class:`~aeroservo.analysis.flutter.FlutterPoint`, :class:`~aeroservo.rfa.core.RFA`,
:class:`~aeroservo.structure.modes.ModalBasis`, ...), builds a
:class:`matplotlib.figure.Figure` on an Agg canvas and returns it; with ``path`` it also
saves the figure atomically (:func:`save_figure`). Nothing here touches ``matplotlib.pyplot``
or its global state, so the functions work without a display, need no backend switch and
leave the user's backend alone. matplotlib is imported lazily, on the first figure: importing
this module does not import it, and the numerical modules never import this one.

Conventions (those of :mod:`aeroservo.analysis.flutter`): the real part
:math:`\\mathrm{Re}\\,\\lambda` in 1/s (positive = unstable), the damping ratio
:math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|` and :math:`g = 2\\zeta` (positive =
stable), frequencies :math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` in Hz, airspeeds in m/s.
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.analysis.flutter import FlutterPoint, RootLocus
from aeroservo.errors import ModelError
from aeroservo.rfa.core import RFA
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from aeroservo.aero.gaf import GAF
    from aeroservo.studies.flutter import FlutterCase

__all__ = [
    "DPI",
    "plot_flutter_cases",
    "plot_gaf_fit",
    "plot_lco_rms",
    "plot_mode_shape",
    "plot_rfa_fit",
    "plot_root_locus",
    "plot_time_histories",
    "plot_vg_vf",
    "save_figure",
]

#: Resolution (dots per inch) of saved raster figures.
DPI = 120

PathLike = str | os.PathLike[str]
Damping = Literal["zeta", "g", "real"]

#: Axis label of each damping measure of :func:`plot_vg_vf`.
_DAMPING_LABELS: dict[str, str] = {
    "zeta": "Damping ratio ζ (> 0: stable), -",
    "g": "Damping g = 2ζ (> 0: stable), -",
    "real": "Real part Re λ (> 0: unstable), 1/s",
}
_ONSET_COLOR = "tab:red"
_EXTRAPOLATED_COLOR = "0.45"


# --------------------------------------------------------------------------------------------
# Figures and files
# --------------------------------------------------------------------------------------------


def _figure(figsize: tuple[float, float]) -> Figure:
    """A new figure with constrained layout on its own Agg canvas (no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _umask() -> int:
    """The process umask, read without changing it (Linux /proc); 0o022 when unknown."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return 0o022


def save_figure(fig: Figure, path: PathLike, *, dpi: float = DPI) -> Path:
    """Save a figure atomically.

    The figure is written to a temporary file in the directory of ``path``, flushed to disk
    and moved onto ``path`` with :func:`os.replace`, so that ``path`` never holds a partial
    figure and a failed save leaves no file behind (an existing file at ``path`` is kept
    unchanged). Missing parent directories are created.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or path-like
        Destination. Its suffix selects the format (any format of the figure's canvas:
        ``.png``, ``.pdf``, ``.svg``, ...); without a suffix the file is written as PNG,
        under the name given.
    dpi : float
        Resolution of raster formats, dots per inch (default :data:`DPI`).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ModelError
        Unsupported format suffix or bad ``dpi``.
    OSError
        The file or its directory cannot be written.
    """
    target = Path(os.fspath(path))
    fmt = target.suffix[1:].lower() or "png"
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise ModelError(
            f"path {str(target)!r}: unsupported figure format {fmt!r} "
            f"(expected one of {sorted(supported)})"
        )
    dpi = float(dpi)
    if not (math.isfinite(dpi) and dpi > 0.0):
        raise ModelError(f"dpi: expected a finite value > 0, got {dpi}")
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    try:
        mode = stat.S_IMODE(target.stat().st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=dpi)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return target


def _finish(fig: Figure, path: PathLike | None) -> Figure:
    if path is not None:
        save_figure(fig, path)
    return fig


def _colors(n: int) -> list[tuple[float, float, float, float]]:
    """n distinguishable colors (tab10, or tab20 for more than ten, cycled)."""
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


# --------------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------------


def _check_locus(locus: object) -> RootLocus:
    if not isinstance(locus, RootLocus):
        raise ModelError(f"locus: expected a RootLocus, got {type(locus).__name__}")
    return locus


def _check_points(points: Sequence[FlutterPoint], name: str = "points") -> list[FlutterPoint]:
    out = list(points)
    for i, p in enumerate(out):
        if not isinstance(p, FlutterPoint):
            raise ModelError(f"{name}[{i}]: expected a FlutterPoint, got {type(p).__name__}")
    return out


def _check_fmax(value: float | None) -> float | None:
    if value is None:
        return None
    out = float(value)
    if not (math.isfinite(out) and out > 0.0):
        raise ModelError(f"max_frequency_hz: expected None or a finite value > 0, got {value!r}")
    return out


def _check_damping(damping: str) -> str:
    if damping not in _DAMPING_LABELS:
        raise ModelError(f"damping: expected one of {sorted(_DAMPING_LABELS)}, got {damping!r}")
    return damping


def _select_branches(
    locus: RootLocus,
    points: Sequence[FlutterPoint],
    max_frequency_hz: float | None,
    branches: Sequence[int] | None,
) -> tuple[int, ...]:
    """Branches to draw: the given ones, or by default the upper branches of the complex
    pairs whose lowest frequency is at most ``max_frequency_hz``, plus the real branches
    that become unstable (divergence) or carry one of ``points``."""
    if branches is not None:
        sel = tuple(int(b) for b in branches)
        for b in sel:
            if not 0 <= b < locus.n_roots:
                raise ModelError(f"branches: index {b} out of range [0, {locus.n_roots})")
        return sel
    scale = float(np.abs(locus.roots).max()) if locus.roots.size else 0.0
    tol = 1e-9 * max(scale, np.finfo(float).tiny)
    wanted = {p.branch for p in points}
    freq = locus.frequency_hz
    out = []
    for j in locus.upper_branches():
        column = locus.roots[:, j]
        if np.abs(column.imag).max() > tol:
            keep = max_frequency_hz is None or float(freq[:, j].min()) <= max_frequency_hz
        else:
            keep = bool(column.real.max() > 0.0)
        if keep or j in wanted:
            out.append(j)
    return tuple(out)


def _branch_label(locus: RootLocus, j: int) -> str:
    f0 = float(locus.frequency_hz[0, j])
    if f0 == 0.0 and not np.any(locus.roots[:, j].imag):
        return f"{j}: real"
    return f"{j}: {f0:.2f} Hz"


def _point_label(p: FlutterPoint, extrapolated: bool = False, multiline: bool = False) -> str:
    """"flutter 25.0 m/s, 4.60 Hz", with the hump end and notes; on lines of their own
    (kind dropped for flutter) with ``multiline``."""
    if p.kind == "divergence":
        parts = ["divergence", f"{p.speed:.1f} m/s"]
    else:
        parts = ["flutter", f"{p.speed:.1f} m/s", f"{p.frequency_hz:.2f} Hz"]
    if p.speed_end is not None:
        parts.append(f"to {p.speed_end:.1f} m/s")
    if not p.bracketed:
        parts.append("(at first V)")
    if extrapolated:
        parts.append("(extrap.)")
    if multiline:
        return "\n".join(parts[1:] if p.kind == "flutter" else parts)
    head = " ".join(parts[:2])
    return ", ".join([head, *parts[2:]]) if p.kind == "flutter" else " ".join(parts)


# --------------------------------------------------------------------------------------------
# Root locus
# --------------------------------------------------------------------------------------------


def plot_root_locus(
    locus: RootLocus,
    points: Sequence[FlutterPoint] = (),
    *,
    title: str | None = None,
    path: PathLike | None = None,
    max_frequency_hz: float | None = None,
    branches: Sequence[int] | None = None,
) -> Figure:
    """Root locus: :math:`\\mathrm{Re}\\,\\lambda` (1/s) against
    :math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` (Hz) of the tracked branches over airspeed.

    Each branch is a line in its own color; markers at the requested (not inserted) speeds are
    colored by airspeed (color bar, m/s) and an open circle marks the first speed. Flutter
    points are stars on the imaginary axis, divergence points diamonds at the origin, each
    labelled with speed and frequency.

    Parameters
    ----------
    locus : RootLocus
        From :func:`~aeroservo.analysis.flutter.root_locus` or the p-k method.
    points : sequence of FlutterPoint
        Points to mark (e.g. :func:`~aeroservo.analysis.flutter.flutter_points`).
    title : str or None
        Axes title (default "Root locus").
    path : str, path-like or None
        Save the figure there (:func:`save_figure`; PNG unless the suffix says otherwise).
    max_frequency_hz : float or None
        Upper limit of the frequency axis, Hz; complex branches entirely above it are left
        out.
    branches : sequence of int or None
        Branch (column) indices to draw. Default: the upper branch of each complex pair (see
        :meth:`RootLocus.upper_branches`) plus real branches that become unstable or carry
        one of ``points`` (aerodynamic lag roots, real and stable, are left out).

    Returns
    -------
    matplotlib.figure.Figure
    """
    locus = _check_locus(locus)
    pts = _check_points(points)
    fmax = _check_fmax(max_frequency_hz)
    sel = _select_branches(locus, pts, fmax, branches)
    from matplotlib.colors import Normalize

    fig = _figure((7.5, 5.5))
    ax = fig.add_subplot()
    speeds = locus.speeds
    requested = ~locus.inserted
    real = locus.real_part
    freq = locus.frequency_hz
    norm = Normalize(vmin=float(speeds.min()), vmax=float(speeds.max()))
    scatter = None
    for color, j in zip(_colors(len(sel)), sel, strict=True):
        ax.plot(real[:, j], freq[:, j], color=color, lw=1.3, label=_branch_label(locus, j))
        scatter = ax.scatter(
            real[requested, j], freq[requested, j], c=speeds[requested], cmap="viridis",
            norm=norm, s=16, zorder=3, edgecolors="none",
        )
        ax.plot(real[0, j], freq[0, j], marker="o", ms=8, mfc="none", color=color, zorder=4)
    if scatter is not None:
        fig.colorbar(scatter, ax=ax, label="Airspeed V, m/s")
    ax.axvline(0.0, color="k", lw=0.8)
    for p in pts:
        f = 0.0 if p.kind == "divergence" else abs(p.root.imag) / (2.0 * math.pi)
        ax.plot(p.root.real, f, marker="D" if p.kind == "divergence" else "*", ms=13,
                color=_ONSET_COLOR, mec="k", zorder=5, ls="none")
        note = ax.annotate(_point_label(p), (p.root.real, f), xytext=(8, 6),
                           textcoords="offset points", fontsize="small", color=_ONSET_COLOR)
        note.set_in_layout(False)
    if fmax is not None:
        ax.set_ylim(-0.02 * fmax, fmax)
    ax.set_xlabel("Real part Re λ, 1/s")
    ax.set_ylabel("Imaginary part |Im λ|/2π, Hz")
    ax.set_title("Root locus" if title is None else title)
    ax.grid(True, lw=0.3)
    if sel:
        ax.legend(fontsize="small", title="branch: f at first V", title_fontsize="small")
    return _finish(fig, path)


# --------------------------------------------------------------------------------------------
# V-g / V-f
# --------------------------------------------------------------------------------------------


def _draw_vg_vf(
    ax_d: Axes,
    ax_f: Axes,
    locus: RootLocus,
    sel: Sequence[int],
    points: Sequence[FlutterPoint],
    extrapolated: Sequence[FlutterPoint],
    damping: str,
    fmax: float | None,
) -> None:
    """V-g (``ax_d``) and V-f (``ax_f``) curves of branches ``sel`` with the points marked."""
    speeds = locus.speeds
    measure = {"zeta": locus.damping_ratio, "g": locus.g, "real": locus.real_part}[damping]
    freq = locus.frequency_hz
    every = list(~locus.inserted)
    for color, j in zip(_colors(len(sel)), sel, strict=True):
        label = _branch_label(locus, j)
        ax_d.plot(speeds, measure[:, j], color=color, lw=1.3, marker=".", ms=4,
                  markevery=every, label=label)
        ax_f.plot(speeds, freq[:, j], color=color, lw=1.3, marker=".", ms=4, markevery=every)
    ax_d.axhline(0.0, color="k", lw=0.8)
    v_last = float(speeds[-1])
    marks = [(p, False) for p in points] + [(p, True) for p in extrapolated]
    for p, extra in marks:
        color = _EXTRAPOLATED_COLOR if extra else _ONSET_COLOR
        for ax in (ax_d, ax_f):
            ax.axvline(p.speed, color=color, ls="--", lw=1.0)
            if p.speed_end is not None:
                ax.axvline(p.speed_end, color=color, ls=":", lw=1.0)
        end = v_last if p.speed_end is None else p.speed_end
        ax_d.axvspan(p.speed, end, color=color, alpha=0.07, lw=0)
        marker = "D" if p.kind == "divergence" else "*"
        ax_d.plot(p.speed, 0.0, marker=marker, ms=11, color=color, mec="k", ls="none", zorder=5)
        ax_f.plot(p.speed, p.frequency_hz, marker=marker, ms=11, color=color, mec="k",
                  ls="none", zorder=5)
        ax_d.text(p.speed, 1.02, _point_label(p, extra, multiline=True),
                  transform=ax_d.get_xaxis_transform(), ha="center", va="bottom",
                  fontsize="small", color=color)
    if fmax is not None:
        ax_f.set_ylim(0.0, fmax)
    ax_d.set_ylabel(_DAMPING_LABELS[damping])
    ax_f.set_ylabel("Frequency |Im λ|/2π, Hz")
    ax_f.set_xlabel("Airspeed V, m/s")
    for ax in (ax_d, ax_f):
        ax.grid(True, lw=0.3)


def plot_vg_vf(
    locus: RootLocus,
    points: Sequence[FlutterPoint] = (),
    *,
    title: str | None = None,
    path: PathLike | None = None,
    max_frequency_hz: float | None = None,
    damping: Damping = "zeta",
    branches: Sequence[int] | None = None,
) -> Figure:
    """V-g and V-f diagrams: damping (top) and frequency (bottom, Hz) against airspeed (m/s).

    Branches keep one color in both panels (markers at the requested speeds). Each flutter
    or divergence point is a dashed vertical line with a label (speed, frequency) and a
    marker where the branch crosses zero damping; the instability interval is shaded and, for
    a hump mode, its end is a dotted line.

    Parameters
    ----------
    locus : RootLocus
        The tracked roots.
    points : sequence of FlutterPoint
        Points to mark.
    title : str or None
        Figure title (default "V-g / V-f").
    path : str, path-like or None
        Save the figure there (:func:`save_figure`).
    max_frequency_hz : float or None
        Upper limit of the frequency axis, Hz; complex branches entirely above it are left
        out.
    damping : {"zeta", "g", "real"}
        Damping measure of the top panel: the damping ratio
        :math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|`, :math:`g = 2\\zeta` (both
        positive = stable) or :math:`\\mathrm{Re}\\,\\lambda` in 1/s (positive = unstable).
    branches : sequence of int or None
        Branches to draw (default as in :func:`plot_root_locus`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    locus = _check_locus(locus)
    pts = _check_points(points)
    fmax = _check_fmax(max_frequency_hz)
    damping = _check_damping(damping)
    sel = _select_branches(locus, pts, fmax, branches)
    fig = _figure((8.5, 7.0))
    ax_d, ax_f = fig.subplots(2, 1, sharex=True)
    _draw_vg_vf(ax_d, ax_f, locus, sel, pts, (), damping, fmax)
    fig.suptitle("V-g / V-f" if title is None else title)
    if sel:
        fig.legend(*ax_d.get_legend_handles_labels(), loc="outside right upper",
                   fontsize="small", title="branch: f at first V", title_fontsize="small")
    return _finish(fig, path)


def plot_flutter_cases(
    cases: Sequence[FlutterCase],
    loci: Sequence[RootLocus],
    *,
    title: str | None = None,
    path: PathLike | None = None,
    max_frequency_hz: float | None = None,
    damping: Damping = "zeta",
    ncols: int | None = None,
) -> Figure:
    """V-g / V-f diagrams of several configurations side by side, one panel pair per case.

    Parameters
    ----------
    cases : sequence of FlutterCase
        Configurations (e.g. :func:`aeroservo.studies.flutter.flutter_study`); their
        ``points`` are marked in red, their ``extrapolated`` points (reduced frequency beyond
        the fitted range) in grey.
    loci : sequence of RootLocus
        The root locus of each case, in the same order.
    title : str or None
        Figure title.
    path : str, path-like or None
        Save the figure there (:func:`save_figure`).
    max_frequency_hz, damping
        As in :func:`plot_vg_vf`.
    ncols : int or None
        Cases per row (default up to 3).

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    For one case in full size use ``plot_vg_vf(locus, case.points + case.extrapolated)`` or
    :func:`plot_root_locus`.
    """
    cases = list(cases)
    loci = [_check_locus(lc) for lc in loci]
    if not cases:
        raise ModelError("cases: expected at least one FlutterCase, got none")
    if len(loci) != len(cases):
        raise ModelError(f"loci: expected one RootLocus per case ({len(cases)}), got {len(loci)}")
    for i, case in enumerate(cases):
        for attr in ("symmetry", "actuator", "points", "extrapolated"):
            if not hasattr(case, attr):
                raise ModelError(f"cases[{i}]: expected a FlutterCase (no attribute {attr!r})")
    fmax = _check_fmax(max_frequency_hz)
    damping = _check_damping(damping)
    n = len(cases)
    if ncols is None:
        ncols = min(n, 3)
    if isinstance(ncols, bool) or not isinstance(ncols, int | np.integer) or ncols < 1:
        raise ModelError(f"ncols: expected a positive integer, got {ncols!r}")
    ncols = int(min(ncols, n))
    nrows = math.ceil(n / ncols)
    fig = _figure((4.6 * ncols, 5.6 * nrows))
    subfigs = np.atleast_1d(fig.subfigures(nrows, ncols, squeeze=False)).reshape(-1)
    for i, (case, locus) in enumerate(zip(cases, loci, strict=True)):
        sub: SubFigure = subfigs[i]
        pts = _check_points(case.points, f"cases[{i}].points")
        extra = _check_points(case.extrapolated, f"cases[{i}].extrapolated")
        sel = _select_branches(locus, [*pts, *extra], fmax, None)
        ax_d, ax_f = sub.subplots(2, 1, sharex=True)
        _draw_vg_vf(ax_d, ax_f, locus, sel, pts, extra, damping, fmax)
        sub.suptitle(f"{case.symmetry}, actuator {case.actuator}", fontsize="medium")
    if title is not None:
        fig.suptitle(title)
    return _finish(fig, path)


# --------------------------------------------------------------------------------------------
# Rational function approximation
# --------------------------------------------------------------------------------------------


def _term_index(value: int | str, names: Sequence[str] | None, size: int, what: str) -> int:
    if isinstance(value, str):
        if names is None or value not in names:
            raise ModelError(f"terms: unknown {what} {value!r} (known: {list(names or ())})")
        return list(names).index(value)
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ModelError(f"terms: expected a {what} index or name, got {value!r}")
    if not 0 <= int(value) < size:
        raise ModelError(f"terms: {what} index {value} out of range [0, {size})")
    return int(value)


def plot_rfa_fit(
    k: ArrayLike,
    Q: ArrayLike,
    rfa: RFA,
    terms: Sequence[tuple[int | str, int | str]],
    *,
    row_names: Sequence[str] | None = None,
    col_names: Sequence[str] | None = None,
    title: str | None = None,
    path: PathLike | None = None,
    n_dense: int = 400,
) -> Figure:
    """Tabulated generalized aerodynamic forces against their rational approximation (Eq. 7).

    One row per term :math:`Q_{ij}`: real part (left) and imaginary part (right) against the
    reduced frequency :math:`k = \\omega L/V`; the data as markers, :meth:`RFA.evaluate` on a
    dense k grid as a line. Each row is titled with the term's name and its relative error
    :math:`\\|\\tilde Q_{ij} - Q_{ij}\\|_2/\\|Q_{ij}\\|_2` over the data's k
    (:meth:`RFA.error_report`), the figure with the overall one.

    Parameters
    ----------
    k : array_like, shape (n_k,)
        Reduced frequencies of the data.
    Q : array_like of complex, shape (n_k, n_rows, n_cols)
        Generalized aerodynamic forces per unit dynamic pressure.
    rfa : RFA
        The approximation.
    terms : sequence of (row, col)
        Terms to show, by index or (with ``row_names``/``col_names``) by name.
    row_names, col_names : sequence of str or None
        Names of the rows (outputs) and columns (inputs) of Q, used in titles and ``terms``.
    title : str or None
        Figure title (default: method, lag states and overall error).
    path : str, path-like or None
        Save the figure there (:func:`save_figure`).
    n_dense : int
        Number of points of the dense k grid of the fit (>= 2).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not isinstance(rfa, RFA):
        raise ModelError(f"rfa: expected an RFA, got {type(rfa).__name__}")
    k_arr = np.asarray(k, dtype=np.float64)
    if k_arr.ndim != 1 or k_arr.size == 0 or not np.all(np.isfinite(k_arr)):
        raise ModelError(f"k: expected a non-empty finite 1-D array, got shape {k_arr.shape}")
    q = np.asarray(Q, dtype=np.complex128)
    expected = (k_arr.size, rfa.n_rows, rfa.n_cols)
    if q.shape != expected:
        raise ModelError(f"Q: expected shape {expected} (n_k, rfa rows, rfa cols), got {q.shape}")
    for label, names, size in (("row_names", row_names, rfa.n_rows),
                               ("col_names", col_names, rfa.n_cols)):
        if names is not None and len(names) != size:
            raise ModelError(f"{label}: expected {size} names, got {len(names)}")
    resolved = []
    for term in terms:
        try:
            r, c = term
        except (TypeError, ValueError):
            raise ModelError(f"terms: expected (row, col) pairs, got {term!r}") from None
        resolved.append((_term_index(r, row_names, rfa.n_rows, "row"),
                         _term_index(c, col_names, rfa.n_cols, "column")))
    if not resolved:
        raise ModelError("terms: expected at least one (row, col) term, got none")
    if isinstance(n_dense, bool) or not isinstance(n_dense, int | np.integer) or n_dense < 2:
        raise ModelError(f"n_dense: expected an integer >= 2, got {n_dense!r}")
    report = rfa.error_report(q, k_arr)
    k_dense = np.linspace(float(k_arr.min()), float(k_arr.max()), int(n_dense))
    q_fit = rfa.evaluate(k_dense)

    fig = _figure((9.0, 2.7 * len(resolved) + 0.8))
    subfigs = np.atleast_1d(fig.subfigures(len(resolved), 1, squeeze=False)).reshape(-1)
    for sub, (i, j) in zip(subfigs, resolved, strict=True):
        row = row_names[i] if row_names is not None else str(i)
        col = col_names[j] if col_names is not None else str(j)
        name = f"Q[{row}, {col}]"
        axes = sub.subplots(1, 2, sharex=True)
        for ax, part, fn in zip(axes, ("Re", "Im"), (np.real, np.imag), strict=True):
            ax.plot(k_arr, fn(q[:, i, j]), "o", ms=4, color="k", label="data")
            ax.plot(k_dense, fn(q_fit[:, i, j]), "-", color="tab:blue", lw=1.3,
                    label=f"{rfa.method} fit")
            ax.set_xlabel("Reduced frequency k = ωL/V, -")
            ax.set_ylabel(f"{part} {name}, per unit q")
            ax.grid(True, lw=0.3)
        axes[0].legend(fontsize="small")
        err = float(report.term_relative_error[i, j])
        sub.suptitle(f"{name}: relative error {100.0 * err:.2f} %", fontsize="medium")
    if title is None:
        title = (f"RFA ({rfa.method}, {rfa.n_states} lag states): overall relative error "
                 f"{100.0 * report.relative_error:.2f} %")
    fig.suptitle(title)
    return _finish(fig, path)


def plot_gaf_fit(
    gaf: GAF,
    rfa: RFA,
    terms: Sequence[tuple[int | str, int | str]],
    *,
    title: str | None = None,
    path: PathLike | None = None,
) -> Figure:
    """:func:`plot_rfa_fit` of a :class:`~aeroservo.aero.gaf.GAF` table; ``terms`` may use its
    row and column names (e.g. ``("mode 1", "aileron")``)."""
    return plot_rfa_fit(gaf.k, gaf.Q, rfa, terms, row_names=gaf.rows, col_names=gaf.cols,
                        title=title, path=path)


# --------------------------------------------------------------------------------------------
# Mode shapes
# --------------------------------------------------------------------------------------------


def plot_mode_shape(
    model: StructuralModel,
    basis: ModalBasis,
    mode: int,
    *,
    scale: float | None = None,
    title: str | None = None,
    path: PathLike | None = None,
) -> Figure:
    """3-D view of a mode shape on the stick model.

    Beams are lines between their nodes and rigid links dashed lines from the independent to
    each dependent node, undeformed in grey and deformed in color; the deformed positions are
    :math:`x + s\\,\\phi_t`, with :math:`\\phi_t` the translations (tx, ty, tz) of the mode at
    the nodes (rotations are not drawn). Axes are equally scaled, in m.

    Parameters
    ----------
    model : StructuralModel
        The stick model (node coordinates, beams, rigid links).
    basis : ModalBasis
        Modes of ``model`` (g-set shapes, six rows per node); every node of the model must be
        in the basis.
    mode : int
        Mode index (0-based column of ``basis.shapes``).
    scale : float or None
        Scale factor s of the translations; default: the largest displacement is 10 % of the
        model size (the largest extent of its nodes).
    title : str or None
        Title (default: basis name, mode index, frequency in Hz and scale).
    path : str, path-like or None
        Save the figure there (:func:`save_figure`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not isinstance(model, StructuralModel):
        raise ModelError(f"model: expected a StructuralModel, got {type(model).__name__}")
    if not isinstance(basis, ModalBasis):
        raise ModelError(f"basis: expected a ModalBasis, got {type(basis).__name__}")
    if isinstance(mode, bool) or not isinstance(mode, int | np.integer):
        raise ModelError(f"mode: expected an integer index, got {mode!r}")
    if not 0 <= int(mode) < basis.n_modes:
        raise ModelError(f"mode: index {mode} out of range [0, {basis.n_modes})")
    mode = int(mode)
    index = {nid: i for i, nid in enumerate(basis.node_ids)}
    missing = [n.id for n in model.nodes if n.id not in index]
    if missing:
        raise ModelError(f"basis {basis.name!r}: no shapes for nodes {missing[:10]} of model "
                         f"{model.name!r}")
    xyz = model.coordinates
    rows = np.array([index[n.id] for n in model.nodes], dtype=int)
    disp = basis.shapes[:, mode].reshape(-1, 6)[rows, :3]
    size = float(np.ptp(xyz, axis=0).max()) if len(model.nodes) > 1 else 0.0
    if size <= 0.0:
        size = 1.0
    umax = float(np.linalg.norm(disp, axis=1).max())
    if scale is None:
        scale = 0.1 * size / umax if umax > 0.0 else 0.0
    else:
        scale = float(scale)
        if not math.isfinite(scale):
            raise ModelError(f"scale: expected a finite number, got {scale}")
    deformed = xyz + scale * disp

    beams = [(model.node_index(b.nodes[0]), model.node_index(b.nodes[1])) for b in model.beams]
    links = [(model.node_index(r.independent), model.node_index(d))
             for r in model.rigid_links for d in r.dependent]
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    fig = _figure((7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    for pos, color, label, lw in ((xyz, "0.6", "undeformed", 1.0),
                                  (deformed, "tab:blue", f"deformed (× {scale:.3g})", 1.8)):
        if beams:
            ax.add_collection3d(Line3DCollection([pos[[a, b]] for a, b in beams], colors=color,
                                                 linewidths=lw, label=label))
            label = None
        if links:
            ax.add_collection3d(Line3DCollection([pos[[a, b]] for a, b in links], colors=color,
                                                 linewidths=0.8 * lw, linestyles="dashed",
                                                 label=label))
            label = None
        ax.scatter(*pos.T, s=8, color=color, depthshade=False, label=label)
    both = np.vstack([xyz, deformed])
    center = 0.5 * (both.min(axis=0) + both.max(axis=0))
    extent = np.ptp(both, axis=0)
    extent = 1.1 * np.maximum(extent, 0.3 * max(float(extent.max()), size))
    ax.set_xlim(center[0] - extent[0] / 2, center[0] + extent[0] / 2)
    ax.set_ylim(center[1] - extent[1] / 2, center[1] + extent[1] / 2)
    ax.set_zlim(center[2] - extent[2] / 2, center[2] + extent[2] / 2)
    ax.set_box_aspect(tuple(float(e) for e in extent))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=4))
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_zlabel("z, m")
    ax.legend(fontsize="small", loc="upper left")
    if title is None:
        label = basis.name or "mode"
        title = f"{label}: mode {mode}, {float(basis.frequencies[mode]):.4g} Hz"
    ax.set_title(title)
    return _finish(fig, path)


# --------------------------------------------------------------------------------------------
# Time histories
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# LCO amplitude against speed
# --------------------------------------------------------------------------------------------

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


def plot_maneuver(result, *, title: str | None = None, path: PathLike | None = None
                  ) -> Figure:
    """Time histories of a UAV maneuver in the style of the reference paper's Figs. 4, 6-8:
    aileron spring deformations delta_s (deg, right and left), actuator outputs delta_c
    (deg), roll rate with its reference (rad/s) and hinge moments (N m), from a
    :class:`~aeroservo.nonlinear.SimulationResult` with those outputs (missing ones are
    left out)."""
    names = set(result.output_names)

    def pair(prefix: str, scale: float = 1.0) -> dict:
        return {side: np.asarray(result[f"{prefix}_{side}"]) * scale
                for side in ("right", "left") if f"{prefix}_{side}" in names}

    deg = 180.0 / np.pi
    panels: dict = {}
    units: dict = {}
    if pair("delta_s"):
        panels["delta_s"] = pair("delta_s", deg)
        units["delta_s"] = "deg"
    if pair("delta_c"):
        panels["delta_c"] = pair("delta_c", deg)
        units["delta_c"] = "deg"
    rr = {k: np.asarray(result[n]) for k, n in (("roll rate", "roll_rate"),
                                                 ("reference", "p_ref")) if n in names}
    if rr:
        panels["roll rate"] = rr
        units["roll rate"] = "rad/s"
    if pair("HM_aileron"):
        panels["aero hinge moment"] = pair("HM_aileron")
        units["aero hinge moment"] = "N m"
    if not panels:
        raise ModelError("plot_maneuver: the result has none of the maneuver outputs "
                         "(delta_s_*, delta_c_*, roll_rate, p_ref, HM_aileron_*)")
    return plot_time_histories(result.t, panels, units=units, title=title, path=path)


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
    if path is not None:
        save_figure(fig, path)
    return fig
