"""Half-model GAFs against the full-span aircraft (an identity the DLM reductions must meet).

The full-span aircraft (e.g. the example UAV) is built independently of the half-model
reductions: the structure by :func:`~aeroservo.structure.mirror`, the left panels as explicit
macro-panels defined left to right, splines on the mirrored nodes, and the half-model modes
expanded to the full span with the reflection parity of each component (symmetric: left =
parity x right; antisymmetric: left = -parity x right). Its GAFs (computed as a whole, no
symmetry) must be twice those of the half model.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from aeroservo.aero.cache import AICCache
from aeroservo.aero.gaf import generalized_aero_forces
from aeroservo.aero.geometry import ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline
from aeroservo.structure import mirror
from aeroservo.structure.modes import ModalBasis
from aeroservo.structure.symmetry import PARITY, mirror_id_offset

__all__ = ["expand_to_full_span", "full_span_uav", "half_vs_full_gaf_error"]


def _left_panel(p: MacroPanel) -> MacroPanel:
    m = lambda v: (v[0], -v[1], v[2])  # noqa: E731
    span = tuple(1.0 - f for f in reversed(p.span_divisions))
    return MacroPanel(f"{p.name} left", m(p.tip_le), p.tip_chord, m(p.root_le), p.root_chord,
                      span_divisions=span, chord_divisions=p.chord_divisions)


def full_span_uav(aircraft):
    """(structure, aero model, splines, node id offset) of the full-span aircraft (an
    :class:`~aeroservo.ase.aircraft.Aircraft`, actuators at their free-play stiffness)."""
    definition = aircraft.with_stiffness("free_play")
    full = mirror(definition)
    off = mirror_id_offset(definition)
    plane = {n.id for n in definition.nodes if abs(n.xyz[1]) < 1e-12}
    in_plane = {p.name for p in aircraft.aero.panels
                if abs(p.root_le[1]) < 1e-12 and abs(p.tip_le[1]) < 1e-12}
    panels = list(aircraft.aero.panels) + [_left_panel(p) for p in aircraft.aero.panels
                                      if p.name not in in_plane]
    controls = list(aircraft.aero.controls) + [
        ControlSurface(f"{c.name} left", f"{c.panel} left", c.chord_start,
                       (1 - c.span_range[1], 1 - c.span_range[0]), c.hinge)
        for c in aircraft.aero.controls]
    aero = dataclasses.replace(aircraft.aero, panels=tuple(panels), controls=tuple(controls),
                               half=False)
    splines = list(aircraft.splines)
    for s in aircraft.splines:
        if set(s.panels) <= in_plane:
            continue
        splines.append(BeamSpline(
            f"{s.name} left", tuple(f"{p} left" for p in s.panels),
            tuple(n if n in plane else n + off for n in s.nodes),
            control=None if s.control is None else f"{s.control} left",
            exclude_controls=tuple(f"{c} left" for c in s.exclude_controls)))
    return full, aero, tuple(splines), off


def expand_to_full_span(basis: ModalBasis, full, off: int, sign: float) -> ModalBasis:
    """Full-span shapes of half-model modes (``sign`` +1 symmetric, -1 antisymmetric); the
    generalized matrices double."""
    index = {nid: i for i, nid in enumerate(basis.node_ids)}
    parity = np.array([PARITY[c] for c in range(1, 7)])[:, None]
    rows = []
    for node in full.nodes:
        if node.id in index:
            rows.append(basis.shapes[6 * index[node.id] : 6 * index[node.id] + 6])
        else:
            i = index[node.id - off]
            rows.append(sign * parity * basis.shapes[6 * i : 6 * i + 6])
    return ModalBasis(np.array(basis.eigenvalues), np.vstack(rows), 2 * np.array(basis.Mhh),
                      2 * np.array(basis.Khh), tuple(n.id for n in full.nodes))


def half_vs_full_gaf_error(aircraft, symmetry: str, *, k=(0.0, 0.4, 1.5), n_modes: int = 10,
                           cache: AICCache | None = None) -> float:
    """max |Q_half - Q_full / 2| / max |Q_full / 2| for the modes (and the half model's
    kinematic trim controls, e.g. the UAV's stabilizer in the symmetric one) of the
    aircraft's FM-cleaned basis."""
    sign = 1.0 if symmetry == "symmetric" else -1.0
    half = aircraft.half(symmetry, "free_play")
    basis = aircraft.fm_basis(symmetry, n_modes).modal_model()
    cols = aircraft.trim_columns(symmetry)
    q_half = generalized_aero_forces(aircraft.aero, aircraft.splines, half, basis, symmetry,
                                     mach=0.0, k=k, control_columns=cols, cache=cache)
    full, aero_full, splines_full, off = full_span_uav(aircraft)
    basis_full = expand_to_full_span(basis, full, off, sign)
    cols_full = (*cols, *(f"{c} left" for c in cols))
    q_full = generalized_aero_forces(aero_full, splines_full, full, basis_full, "full",
                                     mach=0.0, k=k, control_columns=cols_full, cache=None)
    qf = np.array(q_full.Q)
    n_c = len(cols)
    if n_c:  # a control of the half model moves both halves (antisymmetric: the left opposite)
        qf = np.concatenate([qf[:, :, :-2 * n_c],
                             qf[:, :, -2 * n_c:-n_c] + sign * qf[:, :, -n_c:]], axis=2)
    expected = 0.5 * qf
    return float(np.abs(q_half.Q - expected).max() / np.abs(expected).max())
