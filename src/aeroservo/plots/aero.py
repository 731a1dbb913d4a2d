"""Aerodynamic figures: tabulated GAFs against their rational function approximation."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish
from aeroservo.rfa.core import RFA

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from aeroservo.aero.gaf import GAF

__all__ = ["plot_gaf_fit", "plot_rfa_fit"]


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
