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

:func:`compare_control_mode_direct_force` builds both plants for a half model of the example
UAV and compares the frequency responses from :math:`\\delta_c` to a wing-tip displacement
and to the hinge rotation :math:`\\delta_a`. They converge as :math:`k_\\theta` grows; at the
nominal 30 N m/rad they differ markedly near the aileron mode, which is why the paper uses
direct forces for a soft (or disconnected, free-play) actuator.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from aeroservo.aero.cache import AICCache
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.structure.assembly import assemble
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

__all__ = [
    "ControlModeComparison",
    "compare_control_mode_direct_force",
    "control_mode_shape",
    "frequency_response",
    "modal_inertia_coupling",
]

#: hinge stiffness (N m/rad) that stands for a clamped actuator in the control-mode basis
CLAMPED_STIFFNESS = 1.0e9
#: default reduced frequencies of the comparison's GAFs (k = omega b / V, b = 0.3 m)
COMPARISON_K = (0.0, 0.1, 0.3, 0.6, 1.0, 2.0)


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


@dataclass(frozen=True, eq=False)
class ControlModeComparison:
    """Frequency responses from the commanded rotation :math:`\\delta_c` (rad).

    Attributes
    ----------
    frequencies_hz : (n_f,) frequencies.
    stiffness : (n_k,) actuator stiffnesses (N m/rad) of the direct-force plants.
    outputs : names of the outputs: the wing-tip vertical displacement (m/rad) and the
        hinge rotation :math:`\\delta_a` (rad/rad).
    direct_force : (n_k, n_out, n_f) complex responses of the direct-force plants.
    control_mode : (n_k, n_out, n_f) complex responses of the control-mode plant (the same
        for every k: the control-mode approach assumes an infinitely stiff actuator).
    relative_difference : (n_k,) the largest over outputs of
        :math:`\\|H_{df} - H_{cm}\\|_2 / \\|H_{cm}\\|_2` over the frequency grid.
    relative_difference_by_output : (n_k, n_out) the same per output.
    velocity, symmetry : the flight speed (m/s) and half model.
    """

    frequencies_hz: np.ndarray
    stiffness: np.ndarray
    outputs: tuple[str, ...]
    direct_force: np.ndarray
    control_mode: np.ndarray
    relative_difference: np.ndarray
    relative_difference_by_output: np.ndarray
    velocity: float
    symmetry: str


def _hinge_relative_rotation(model: StructuralModel, spring_name: str,
                             phi_c: np.ndarray) -> float:
    """The spring's (relative) DOF motion in the control mode."""
    s = model.spring(spring_name)
    v = phi_c[model.dof_index(s.dof1)]
    if s.dof2 is not None:
        v -= phi_c[model.dof_index(s.dof2)]
    return float(v)


def compare_control_mode_direct_force(
    uav: Any,
    symmetry: str = "antisymmetric",
    velocity: float = 25.0,
    stiffness: Sequence[float] = (30.0, 3.0e3, 3.0e5),
    frequencies_hz: Sequence[float] | None = None,
    *,
    k: Sequence[float] = COMPARISON_K,
    rfa_method: Any = None,
    cache: AICCache | str | None = "default",
    density: float | None = None,
    n_modes: int = 17,
    clamped_stiffness: float = CLAMPED_STIFFNESS,
) -> ControlModeComparison:
    """Compare the control-mode and direct-force aileron inputs of a UAV half model.

    Direct force (Eq. 6): the FM basis cleaned for the soft actuator :math:`k_{soft}`, the
    plant with the hinge-moment input :math:`M`, closed by
    :math:`M = -(k - k_{soft})(\\delta_a - \\delta_c)`, i.e. output feedback
    :math:`-(k - k_{soft})\\,\\delta_a` and the input :math:`(k - k_{soft})\\,\\delta_c`.

    Control mode: the FM basis cleaned with the actuator clamped (``clamped_stiffness``), the
    aileron's rigid rotation :math:`\\phi_{gc}` as a GAF column and its inertia
    :math:`M_{hc}`; outputs :math:`y = C x + c\\,\\phi_{gc}\\,\\delta_c` (the control mode's own
    share of the physical displacement :math:`\\Phi\\xi + \\phi_{gc}\\delta_c`).

    Parameters
    ----------
    uav : the example UAV (:func:`~aeroservo.models.uav.build_uav`).
    symmetry : half model, ``"symmetric"`` or ``"antisymmetric"``.
    velocity : air speed (m/s).
    stiffness : actuator stiffnesses of the direct-force plants (N m/rad).
    frequencies_hz : response frequencies (default 0.5-20 Hz by 0.1 Hz).
    k : reduced frequencies of the GAFs (both bases, the same AICs).
    rfa_method : the RFA method (default ``rfa_methods()["roger"]``: 4 optimized lags),
        fitted with :func:`~aeroservo.models.uav_aero.fit_rfa` for both bases.
    cache : AIC cache (see :func:`~aeroservo.aero.gaf.generalized_aero_forces`).
    density : air density (default the UAV's sea-level value).
    n_modes : FM modes of the half model.
    clamped_stiffness : hinge stiffness standing for the clamped actuator (N m/rad).

    Returns
    -------
    ControlModeComparison

    Notes
    -----
    Measured (antisymmetric, 25 m/s, GAFs at k = 0, 0.1, 0.3, 0.6, 1, 2, Roger with 4 fixed
    lags): relative differences 2.09, 1.16e-2 and 2.6e-4 at 30, 3e3 and 3e5 N m/rad. In the
    symmetric half model the hinge rotation converges alike (1.3e-4 at 3e5) but the tip
    displacement keeps a 28 % difference, all of it below 2 Hz (rigid heave/pitch, where the
    two separately fitted RFAs differ at k < 0.1 with so few k values); above 2 Hz the
    symmetric responses agree to about 1e-3.
    """
    from aeroservo.aero.gaf import generalized_aero_forces
    from aeroservo.models.uav_aero import AILERON, DENSITY, MACH, fit_rfa, rfa_methods

    if symmetry not in ("symmetric", "antisymmetric"):
        raise ModelError(f"symmetry {symmetry!r}: expected 'symmetric' or 'antisymmetric'")
    rho = DENSITY if density is None else float(density)
    method = rfa_methods()["roger"] if rfa_method is None else rfa_method
    f = (np.arange(0.5, 20.0 + 1e-9, 0.1) if frequencies_hz is None
         else np.asarray(frequencies_hz, dtype=float))
    ks = np.asarray(stiffness, dtype=float)
    act = uav.actuator
    tip = uav.wing_nodes[-1]
    tip_out = NodeOutput(tip, 3, name="tip_tz")
    outputs = ("tip_tz", "delta_a")
    model = uav.half(symmetry, "soft")
    fm = uav.fm_basis(symmetry, n_modes)
    k_soft = fm.fm_modes.spring(act).stiffness

    def gaf_rfa(basis: ModalBasis, columns: tuple[str, ...]):
        g = generalized_aero_forces(uav.aero, uav.splines, model, basis, symmetry, mach=MACH,
                                    k=k, control_columns=columns, cache=cache)
        return fit_rfa(g, method)

    with warnings.catch_warnings():
        # the high FM modes (and the clamped basis' synthetic hinge mode) lie beyond the
        # fitted k; they are quasi-static in 0.5-20 Hz
        warnings.simplefilter("ignore", ExtrapolationWarning)

        # (a) direct force: one soft basis and plant, closed for each stiffness
        soft = fm.modal_model(name=f"uav {symmetry} FM cleaned")
        p_df = aeroelastic_plant(soft, gaf_rfa(soft, ()), velocity=velocity, density=rho,
                                 actuators=[act], node_outputs=[tip_out], name="direct force")
        y_df = [p_df.output_index("tip_tz"), p_df.output_index(f"delta_{act}")]
        h_df = np.empty((ks.size, len(outputs), f.size), dtype=complex)
        for i, kk in enumerate(ks):
            dk = kk - k_soft
            closed = p_df.feedback({(f"M_{act}", f"delta_{act}"): -dk})
            h = frequency_response(closed.select(inputs=[f"M_{act}"]), f)[:, :, 0]
            h_df[i] = dk * h[:, y_df].T

        # (b) control mode: clamped basis, control column, inertia, control-mode feedthrough
        clamped = fm.modal_model({act: clamped_stiffness}, name=f"uav {symmetry} clamped")
        grid = uav.aero.grid()
        h0, axis = grid.hinges[AILERON]
        phi_c = control_mode_shape(model, uav.aileron_nodes, h0, axis)
        m_hc = modal_inertia_coupling(model, clamped, phi_c)
        p_cm = aeroelastic_plant(clamped, gaf_rfa(clamped, (AILERON,)), velocity=velocity,
                                 density=rho, actuators=[act], control_inputs=(AILERON,),
                                 node_outputs=[tip_out], control_inertia={AILERON: m_hc},
                                 name="control mode")
    y_cm = [p_cm.output_index("tip_tz"), p_cm.output_index(f"delta_{act}")]
    feed = np.array([phi_c[model.dof_index((tip, 3))],
                     _hinge_relative_rotation(model, act, phi_c)])
    sub = p_cm.select(inputs=[AILERON, f"{AILERON}_rate", f"{AILERON}_acc"],
                      outputs=[p_cm.outputs[j] for j in y_cm])
    d = np.array(sub.D)
    d[:, 0] += feed
    sub = StateSpaceModel(sub.A, sub.B, sub.C, d, sub.states, sub.inputs, sub.outputs,
                          name="control mode, physical outputs", info=dict(sub.info))
    h = frequency_response(sub, f)
    s = 2j * np.pi * f
    h_cm = (h[:, :, 0] + s[:, None] * h[:, :, 1] + (s**2)[:, None] * h[:, :, 2]).T
    by_out = (np.linalg.norm(h_df - h_cm[None], axis=2)
              / np.linalg.norm(h_cm, axis=1)[None])
    return ControlModeComparison(
        frequencies_hz=f, stiffness=ks, outputs=outputs, direct_force=h_df,
        control_mode=np.broadcast_to(h_cm, h_df.shape).copy(),
        relative_difference=by_out.max(axis=1), relative_difference_by_output=by_out,
        velocity=float(velocity), symmetry=symmetry,
    )
