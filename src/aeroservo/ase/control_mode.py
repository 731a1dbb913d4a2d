"""Control-mode inputs (rigid surface rotations) and their comparison with direct forces.

Section III of the reference paper (Eqs. 6-9) contrasts two ways of exciting an aeroelastic
model by a control-surface actuator:

* the **control-mode approach** (its Refs. 1-2): the actuator output :math:`\\delta_c` is a
  kinematic input. The structure moves as :math:`u_g = \\Phi_{gh}\\xi + \\phi_{gc}\\delta_c`,
  with the *control mode* :math:`\\phi_{gc}` the static displacement of the unloaded structure
  due to a unit actuator output (a rigid rotation of the surface about its hinge line) and
  :math:`\\Phi_{gh}` the normal modes with the actuator *clamped*. Projecting the equations of
  motion on :math:`\\Phi_{gh}`,

  .. math::

      M_{hh}\\ddot\\xi + B_{hh}\\dot\\xi + K_{hh}\\xi
          = q\\,Q_{hh}(ik)\\,\\xi + q\\,Q_{hc}(ik)\\,\\delta_c - M_{hc}\\,\\ddot\\delta_c,
      \\qquad M_{hc} = \\Phi_{gh}^T M_{gg}\\,\\phi_{gc},

  where :math:`Q_{hc}` is the GAF column of the control mode
  (:func:`~aeroservo.aero.gaf.generalized_aero_forces` with ``control_columns``) and there is
  no stiffness coupling (a control mode strains nothing relative to the actuator output). The
  actuator is implicitly infinitely stiff: the surface follows :math:`\\delta_c` exactly
  up to the clamped modes' own hinge rotation;
* the **direct-force approach** (its Ref. 11, Eq. 6): the actuator is a spring of stiffness
  :math:`k_\\theta` between the actuator output and the surface, and its moment
  :math:`M = -k_\\theta(\\delta_a - \\delta_c)` is applied to a structure whose modes (here a
  fictitious-mass basis cleaned for a soft actuator) contain the surface rotation
  :math:`\\delta_a`; aerodynamic and inertial surface effects are then part of the structural
  response.

:func:`aeroservo.studies.control_mode.compare_control_mode_direct_force` builds both plants
for a half model of an aircraft and compares the frequency responses from :math:`\\delta_c`
to a wing-tip displacement and to the hinge rotation :math:`\\delta_a`. They converge as
:math:`k_\\theta` grows; at the nominal 30 N m/rad they differ markedly near the aileron
mode, which is why the paper uses direct forces for a soft (or disconnected, free-play)
actuator.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.structure.assembly import assemble
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

__all__ = [
    "control_mode_shape",
    "frequency_response",
    "modal_inertia_coupling",
]



def control_mode_shape(
    model: StructuralModel,
    surface_nodes: Sequence[int],
    hinge_point: Sequence[float],
    hinge_axis: Sequence[float],
) -> np.ndarray:
    """g-set vector of a unit rigid rotation (1 rad) of a control surface about its hinge.

    .. math::

        u_i = a \\times (x_i - h_0), \\quad \\theta_i = a \\qquad (i \\in \\text{surface}),

    and zero at every other node, with :math:`a` the unit hinge axis and :math:`h_0` a point
    of the hinge line. A positive rotation is right-handed about :math:`a` (for the UAV's
    right aileron, :math:`a = +y`: trailing edge down, as the GAF's control columns).

    Parameters
    ----------
    model : the structural model (its node order defines the g-set).
    surface_nodes : ids of the nodes that move with the surface.
    hinge_point : a point :math:`h_0` on the hinge line (m).
    hinge_axis : direction of the hinge line (normalized here).

    Returns
    -------
    numpy.ndarray
        ``(6 n_nodes,)`` vector ``phi_gc`` (m/rad for translations, rad/rad for rotations).
    """
    axis = np.asarray(hinge_axis, dtype=float)
    h0 = np.asarray(hinge_point, dtype=float)
    norm = float(np.linalg.norm(axis))
    if axis.shape != (3,) or h0.shape != (3,) or not np.isfinite(norm) or norm == 0.0:
        raise ModelError("control mode: hinge point and axis must be finite 3-vectors, the "
                         "axis non-zero")
    axis = axis / norm
    if len(set(int(n) for n in surface_nodes)) != len(surface_nodes) or not surface_nodes:
        raise ModelError("control mode: surface nodes must be a non-empty set of node ids")
    phi = np.zeros(model.n_dof)
    xyz = model.coordinates
    for nid in surface_nodes:
        i = model.node_index(int(nid))
        phi[6 * i : 6 * i + 3] = np.cross(axis, xyz[i] - h0)
        phi[6 * i + 3 : 6 * i + 6] = axis
    return phi


def modal_inertia_coupling(model: StructuralModel, basis: ModalBasis,
                           phi_c: np.ndarray) -> np.ndarray:
    """Modal inertial coupling of a control mode, :math:`M_{hc} = \\Phi_{gh}^T M_{gg}\\phi_{gc}`.

    Parameters
    ----------
    model : the structural model of ``basis`` (``Mgg`` from
        :func:`~aeroservo.structure.assembly.assemble`).
    basis : modal basis (g-set shapes :math:`\\Phi_{gh}`).
    phi_c : g-set control mode (:func:`control_mode_shape`).

    Returns
    -------
    numpy.ndarray
        ``(n_modes,)``; enters the equations as :math:`-M_{hc}\\ddot\\delta_c`
        (``control_inertia`` of :func:`~aeroservo.ase.plant.aeroelastic_plant`).
    """
    phi_c = np.asarray(phi_c, dtype=float)
    if phi_c.shape != (model.n_dof,):
        raise ModelError(f"control mode: expected {model.n_dof} g-set values, got "
                         f"shape {phi_c.shape}")
    if basis.node_ids != tuple(n.id for n in model.nodes):
        raise ModelError(f"modal basis {basis.name!r} does not belong to model {model.name!r}")
    _, mgg = assemble(model)
    return np.asarray(basis.shapes.T @ (mgg @ phi_c), dtype=float)


def frequency_response(system: StateSpaceModel, frequencies_hz: Sequence[float]
                       ) -> np.ndarray:
    """:math:`H(i\\omega) = C (i\\omega I - A)^{-1} B + D`, complex ``(n_f, p, m)``."""
    f = np.asarray(frequencies_hz, dtype=float)
    n = system.n_states
    out = np.empty((f.size, len(system.outputs), len(system.inputs)), dtype=complex)
    for i, fi in enumerate(f):
        s = 2j * np.pi * fi
        out[i] = system.C @ np.linalg.solve(s * np.eye(n) - system.A, system.B) + system.D
    return out
