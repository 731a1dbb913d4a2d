"""Symmetric + antisymmetric assembly of one asymmetric aircraft plant (Eq. 9).

The two half-model plants of Eq. (6) appear block-diagonally (no coupling terms in A); they
couple only through the actuators. With right and left hinge rotations

.. math::

    \\begin{Bmatrix}\\delta_{a_r}\\\\ \\delta_{a_l}\\end{Bmatrix} =
    \\begin{bmatrix}\\phi_{sh_s} & \\phi_{sh_a}\\\\ \\phi_{sh_s} & -\\phi_{sh_a}\\end{bmatrix}
    \\begin{Bmatrix}\\xi_s\\\\ \\xi_a\\end{Bmatrix}

(Eq. 9 without the actuator outputs, which the nonlinear elements subtract), the virtual work
of the physical right and left hinge moments gives the full-aircraft generalized forces
:math:`\\phi_{sh_s}^T (M_r + M_l)` and :math:`\\phi_{sh_a}^T (M_r - M_l)`; the half-model
generalized matrices are half the full aircraft's, hence the factor 1/2 on the inputs (the
factor 1/2 of Eq. 10 of the paper, whose input moments are half the physical ones).

Any number of actuators: a mirrored pair ``<name>`` (a spring of the right half and its image)
gives inputs ``M_<name>_right``, ``M_<name>_left`` and outputs ``delta_a_<name>_right``,
``delta_a_<name>_left``; a single surface in the plane (e.g. a rudder) moves in one half model
only and gives ``M_<name>``, ``delta_a_<name>``, its input with the same factor 1/2 (the
half model carries half its spring, mass and generalized forces). Its aerodynamic hinge moment
``HM_<surface>`` is twice the half model's (plane boxes carry half weight in a half model).

Structural outputs: a node of the right half gives ``<output>`` = symmetric + antisymmetric
part, its mirror image ``<output>_left`` = parity x (symmetric - antisymmetric part), with the
parity of the component under reflection in y = 0 (+1 for tx, tz, ry; -1 for ty, rx, rz). Nodes
in the plane give the sum (one of the two parts is zero by the boundary conditions), e.g. the
roll rate ``rx_dot`` of a centre-line sensor comes from the antisymmetric modes alone.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo.ase.frequency import FrequencyModel, combined
from aeroservo.ase.plant import NodeOutput
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.structure.symmetry import PARITY

__all__ = ["ActuatorPort", "Assembly", "assembly", "asymmetric_plant", "asymmetric_response"]


@dataclass(frozen=True)
class ActuatorPort:
    """How an actuator appears in the half-model plants: its signal ``name`` (half-plant
    input ``M_<name>``, output ``delta_a_<name>``), its hinge-moment output ``hinge_moment``
    (``HM_<hinge_moment>``, or None), and ``mirrored`` (a right/left pair in both halves) or
    the one half it moves in (``half``: ``"symmetric"`` or ``"antisymmetric"``)."""

    name: str
    mirrored: bool = True
    half: str | None = None
    hinge_moment: str | None = None

    def __post_init__(self) -> None:
        if not self.mirrored and self.half not in ("symmetric", "antisymmetric"):
            raise ModelError(f"actuator {self.name!r}: a surface in the plane needs half = "
                             f"'symmetric' or 'antisymmetric', got {self.half!r}")


def asymmetric_plant(
    symmetric: StateSpaceModel,
    antisymmetric: StateSpaceModel,
    *,
    actuators: Sequence[ActuatorPort],
    plane_nodes: Sequence[int] = (),
    node_outputs: Sequence[NodeOutput] = (),
    load_outputs: Sequence[str] = (),
    name: str = "asymmetric plant",
) -> StateSpaceModel:
    """The asymmetric aircraft plant from its symmetric and antisymmetric half-model plants.

    With the half plants' inputs mapped by weights :math:`W_s, W_a` and the asymmetric
    outputs combined from theirs by :math:`K_s, K_a`,

    .. math::

        A = \\mathrm{diag}(A_s, A_a),\\quad B = \\begin{bmatrix} B_s W_s \\\\ B_a W_a
        \\end{bmatrix},\\quad C = [K_s C_s \\; K_a C_a],\\quad
        D = K_s D_s W_s + K_a D_a W_a .

    Parameters
    ----------
    symmetric, antisymmetric : half-model plants of Eq. (6) (:func:`aeroelastic_plant` with
        ``actuator_labels``), actuators disconnected.
    actuators : the actuators (:class:`ActuatorPort`).
    plane_nodes : structural nodes in the plane y = 0 (no left image).
    node_outputs : structural outputs of the half plants to combine (right-half or plane
        nodes); a right-half node also gives ``<label>_left``.
    load_outputs : load outputs of the half plants at right-half stations
        (:mod:`aeroservo.ase.loads`): ``<name>_right`` = symmetric + antisymmetric part,
        ``<name>_left`` = symmetric - antisymmetric part (the left loads in mirrored axes:
        a symmetric motion gives equal right and left loads).

    Inputs: the actuators' hinge moments (physical, N m), then the half plants' other inputs
    (control modes of either half). Outputs: the actuators' hinge rotations, the node
    outputs, the hinge moments ``HM_<surface>[_right|_left]``, and the modal coordinates
    ``s_xi_<i>``, ``a_xi_<i>``.
    """
    ps, pa = symmetric, antisymmetric
    if ps.n_states == 0 or pa.n_states == 0:
        raise ModelError(f"{name}: empty half-model plant")
    halves = {"symmetric": ps, "antisymmetric": pa}
    states = {h: [st for st in p.states if st.startswith("xi_") and not st.startswith("xi_dot")]
              for h, p in halves.items()}
    asm = assembly(halves, actuators=actuators, plane_nodes=plane_nodes,
                   node_outputs=node_outputs, load_outputs=load_outputs, modal=states)
    w, kk = asm.weights, asm.combination
    ns, na = ps.n_states, pa.n_states
    a = np.zeros((ns + na, ns + na))
    a[:ns, :ns] = ps.A
    a[ns:, ns:] = pa.A
    b = np.vstack([ps.B @ w["symmetric"], pa.B @ w["antisymmetric"]])
    c = np.hstack([kk["symmetric"] @ ps.C, kk["antisymmetric"] @ pa.C])
    d = kk["symmetric"] @ ps.D @ w["symmetric"] + kk["antisymmetric"] @ pa.D @ w["antisymmetric"]
    states = [f"s_{x}" for x in ps.states] + [f"a_{x}" for x in pa.states]
    info = {"velocity": ps.info.get("velocity"), "density": ps.info.get("density"),
            "q": ps.info.get("q"), "n_states_symmetric": ns, "n_states_antisymmetric": na,
            "actuators": tuple(port.name for port in actuators)}
    return StateSpaceModel(a, b, c, d, states, asm.inputs, asm.outputs, name=name, info=info)


@dataclass(frozen=True, eq=False)
class Assembly:
    """The linear maps of Eq. (9) between the half-model plants' signals and the asymmetric
    aircraft's: half input vector :math:`u_h = W_h u` (``weights[h]``, shape
    ``(n_inputs_h, n_inputs)``) and asymmetric outputs :math:`y = \\sum_h K_h y_h`
    (``combination[h]``, ``(n_outputs, n_outputs_h)``), with the asymmetric signal names."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    weights: dict
    combination: dict


def assembly(halves: Mapping[str, object], *, actuators: Sequence[ActuatorPort],
             plane_nodes: Sequence[int] = (), node_outputs: Sequence[NodeOutput] = (),
             load_outputs: Sequence[str] = (),
             modal: Mapping[str, Sequence[str]] | None = None) -> Assembly:
    """The input weights and output combinations of Eq. (9) (see :func:`asymmetric_plant`).

    Parameters
    ----------
    halves : ``{"symmetric": ..., "antisymmetric": ...}``, objects with named ``inputs`` and
        ``outputs`` and ``input_index`` / ``output_index`` (state-space or frequency-domain
        half-model plants).
    actuators, plane_nodes, node_outputs, load_outputs : as :func:`asymmetric_plant`.
    modal : per half, the half outputs that are modal coordinates (``xi_<i>``), output as
        ``s_xi_<i>`` / ``a_xi_<i>``.
    """
    in_cols: list[tuple[str, dict[str, dict[str, float]]]] = []  # name -> {half: {inp: w}}
    out_rows: list[tuple[str, dict[str, dict[str, float]]]] = []
    act_inputs: set[str] = set()
    for port in actuators:
        m_in, d_out = f"M_{port.name}", f"delta_a_{port.name}"
        hm = None if port.hinge_moment is None else f"HM_{port.hinge_moment}"
        if port.mirrored:
            for h in halves.values():
                h.input_index(m_in)
                h.output_index(d_out)
            in_cols.append((f"{m_in}_right", {"symmetric": {m_in: 0.5},
                                              "antisymmetric": {m_in: 0.5}}))
            in_cols.append((f"{m_in}_left", {"symmetric": {m_in: 0.5},
                                             "antisymmetric": {m_in: -0.5}}))
            for label, sign in (("right", 1.0), ("left", -1.0)):
                out_rows.append((f"{d_out}_{label}", {"symmetric": {d_out: 1.0},
                                                      "antisymmetric": {d_out: sign}}))
            if hm is not None:
                for label, sign in (("right", 1.0), ("left", -1.0)):
                    out_rows.append((f"{hm}_{label}", {"symmetric": {hm: 1.0},
                                                       "antisymmetric": {hm: sign}}))
        else:
            h = halves[port.half]
            h.input_index(m_in)
            h.output_index(d_out)
            in_cols.append((m_in, {port.half: {m_in: 0.5}}))
            out_rows.append((d_out, {port.half: {d_out: 1.0}}))
            if hm is not None:
                out_rows.append((hm, {port.half: {hm: 2.0}}))
        act_inputs.add(m_in)
    for half, p in halves.items():
        for u in p.inputs:
            if u not in act_inputs:
                in_cols.append((u, {half: {u: 1.0}}))
    plane = {int(n) for n in plane_nodes}
    for no in node_outputs:
        out_rows.append((no.label, {"symmetric": {no.label: 1.0},
                                    "antisymmetric": {no.label: 1.0}}))
        if no.node not in plane:
            par = PARITY[no.component]
            out_rows.append((f"{no.label}_left", {"symmetric": {no.label: par},
                                                  "antisymmetric": {no.label: -par}}))
    for ld in load_outputs:
        for label, sign in (("right", 1.0), ("left", -1.0)):
            out_rows.append((f"{ld}_{label}", {"symmetric": {ld: 1.0},
                                               "antisymmetric": {ld: sign}}))
    for pre, half in (("s_", "symmetric"), ("a_", "antisymmetric")):
        for st in (modal or {}).get(half, ()):
            out_rows.append((pre + st, {half: {st: 1.0}}))

    m = len(in_cols)
    w = {h: np.zeros((len(p.inputs), m)) for h, p in halves.items()}
    for j, (_, parts) in enumerate(in_cols):
        for h, terms in parts.items():
            for u, v in terms.items():
                w[h][halves[h].input_index(u), j] = v
    rows = len(out_rows)
    kk = {h: np.zeros((rows, len(p.outputs))) for h, p in halves.items()}
    for i, (_, parts) in enumerate(out_rows):
        for h, terms in parts.items():
            for y, v in terms.items():
                kk[h][i, halves[h].output_index(y)] = v
    return Assembly(tuple(n for n, _ in in_cols), tuple(n for n, _ in out_rows), w, kk)


def asymmetric_response(
    symmetric: FrequencyModel,
    antisymmetric: FrequencyModel,
    *,
    actuators: Sequence[ActuatorPort],
    plane_nodes: Sequence[int] = (),
    node_outputs: Sequence[NodeOutput] = (),
    name: str = "asymmetric plant",
) -> FrequencyModel:
    """The asymmetric aircraft's frequency response from its half models' (Eq. 9), the
    frequency-domain counterpart of :func:`asymmetric_plant` (same maps and signal names):
    :math:`G = K_s G_s W_s + K_a G_a W_a`.

    ``symmetric``, ``antisymmetric``: half-model responses (e.g.
    :func:`~aeroservo.ase.gaf_plant.gaf_plant` with ``actuator_labels``), actuators
    disconnected, with the modal-coordinate outputs ``xi_<i>``.
    """
    halves = {"symmetric": symmetric, "antisymmetric": antisymmetric}
    modal = {h: [o for o in p.outputs if o.startswith("xi_") and not o.startswith("xi_dot")]
             for h, p in halves.items()}
    asm = assembly(halves, actuators=actuators, plane_nodes=plane_nodes,
                   node_outputs=node_outputs, modal=modal)
    info = {"velocity": symmetric.info.get("velocity"),
            "density": symmetric.info.get("density"), "q": symmetric.info.get("q"),
            "k_max": symmetric.info.get("k_max"),
            "actuators": tuple(port.name for port in actuators)}
    return combined([(p, asm.weights[h], asm.combination[h]) for h, p in halves.items()],
                    asm.inputs, asm.outputs, name=name, info=info)
