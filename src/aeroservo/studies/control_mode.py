"""The control-mode and direct-force inputs of an actuator compared (Section III of the
reference paper): the frequency responses from the commanded rotation to a structural output
and to the hinge rotation, for increasing actuator stiffness; see
:mod:`aeroservo.ase.control_mode` for the two formulations."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from aeroservo.aero.cache import AICCache
from aeroservo.aero.gaf import generalized_aero_forces
from aeroservo.ase.aircraft import Aircraft
from aeroservo.ase.control_mode import (
    control_mode_shape,
    frequency_response,
    modal_inertia_coupling,
)
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant
from aeroservo.ase.plants import fit_rfa, rfa_methods
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

__all__ = ["CLAMPED_STIFFNESS", "COMPARISON_K", "ControlModeComparison",
           "compare_control_mode_direct_force"]

#: hinge stiffness (N m/rad) that stands for a clamped actuator in the control-mode basis
CLAMPED_STIFFNESS = 1.0e9
#: default reduced frequencies of the comparison's GAFs (k = omega b / V, b = 0.3 m)
COMPARISON_K = (0.0, 0.1, 0.3, 0.6, 1.0, 2.0)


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
    aircraft: Aircraft,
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
    actuator: str | None = None,
    tip_node: int | None = None,
) -> ControlModeComparison:
    """Compare the control-mode and direct-force inputs of an actuator in a half model.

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
    aircraft : the aircraft (e.g. :func:`~aeroservo.models.aircraft.build_uav`).
    symmetry : half model, ``"symmetric"`` or ``"antisymmetric"``.
    velocity : air speed (m/s).
    stiffness : actuator stiffnesses of the direct-force plants (N m/rad).
    frequencies_hz : response frequencies (default 0.5-20 Hz by 0.1 Hz).
    k : reduced frequencies of the GAFs (both bases, the same AICs).
    rfa_method : the RFA method (default the aircraft's Roger fit: 4 optimized lags),
        fitted with :func:`~aeroservo.ase.plants.fit_rfa` for both bases.
    cache : AIC cache (see :func:`~aeroservo.aero.gaf.generalized_aero_forces`).
    density : air density (default the aircraft's).
    n_modes : FM modes of the half model.
    clamped_stiffness : hinge stiffness standing for the clamped actuator (N m/rad).
    actuator : the actuator (default the aircraft's first moving in ``symmetry``).
    tip_node : the node of the displacement output (default the last node of the first
        beam spline that follows no control surface: the UAV's wing tip).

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
    if symmetry not in ("symmetric", "antisymmetric"):
        raise ModelError(f"symmetry {symmetry!r}: expected 'symmetric' or 'antisymmetric'")
    a = (aircraft.actuator(actuator) if actuator is not None
         else next(iter(aircraft.actuators_in(symmetry)), None))
    if a is None or symmetry not in aircraft.actuator_symmetries(a):
        raise ModelError(f"control-mode comparison: no actuator moving in the {symmetry} half "
                         f"model (given {actuator!r})")
    surface = a.surface
    surface_nodes = next((s.nodes for s in aircraft.splines
                          if getattr(s, "control", None) == surface), None)
    if surface_nodes is None:
        raise ModelError(f"control-mode comparison: no beam spline follows control surface "
                         f"{surface!r} (its nodes give the control mode)")
    if tip_node is None:
        tip_node = next(s.nodes[-1] for s in aircraft.splines
                        if getattr(s, "control", None) is None)
    rho = aircraft.gaf.density if density is None else float(density)
    method = rfa_methods(aircraft)["roger"] if rfa_method is None else rfa_method
    f = (np.arange(0.5, 20.0 + 1e-9, 0.1) if frequencies_hz is None
         else np.asarray(frequencies_hz, dtype=float))
    ks = np.asarray(stiffness, dtype=float)
    act = a.spring
    tip = int(tip_node)
    tip_out = NodeOutput(tip, 3, name="tip_tz")
    outputs = ("tip_tz", "delta_a")
    model = aircraft.half(symmetry, "free_play")
    fm = aircraft.fm_basis(symmetry, n_modes)
    k_soft = fm.fm_modes.spring(act).stiffness

    def gaf_rfa(basis: ModalBasis, columns: tuple[str, ...]):
        g = generalized_aero_forces(aircraft.aero, aircraft.splines, model, basis, symmetry,
                                    mach=aircraft.gaf.mach, k=k, control_columns=columns,
                                    cache=cache)
        return fit_rfa(g, method, floor=aircraft.rfa.weight_floor)

    with warnings.catch_warnings():
        # the high FM modes (and the clamped basis' synthetic hinge mode) lie beyond the
        # fitted k; they are quasi-static in 0.5-20 Hz
        warnings.simplefilter("ignore", ExtrapolationWarning)

        # (a) direct force: one soft basis and plant, closed for each stiffness
        soft = fm.modal_model(name=f"{aircraft.name} {symmetry} FM cleaned")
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
        clamped = fm.modal_model({act: clamped_stiffness},
                                 name=f"{aircraft.name} {symmetry} clamped")
        grid = aircraft.aero.grid()
        h0, axis = grid.hinges[surface]
        phi_c = control_mode_shape(model, surface_nodes, h0, axis)
        m_hc = modal_inertia_coupling(model, clamped, phi_c)
        p_cm = aeroelastic_plant(clamped, gaf_rfa(clamped, (surface,)), velocity=velocity,
                                 density=rho, actuators=[act], control_inputs=(surface,),
                                 node_outputs=[tip_out], control_inertia={surface: m_hc},
                                 name="control mode")
    y_cm = [p_cm.output_index("tip_tz"), p_cm.output_index(f"delta_{act}")]
    feed = np.array([phi_c[model.dof_index((tip, 3))],
                     _hinge_relative_rotation(model, act, phi_c)])
    sub = p_cm.select(inputs=[surface, f"{surface}_rate", f"{surface}_acc"],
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
