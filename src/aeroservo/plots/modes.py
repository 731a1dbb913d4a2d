"""Structural figures: mode shapes on the stick model."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.plots._figures import PathLike, _figure, _finish
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_mode_shape"]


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
