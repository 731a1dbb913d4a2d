"""Internal loads at structural cuts (load stations) as plant outputs: the mode-displacement
and the summation-of-forces methods.

A :class:`LoadStation` is a cut of the structure just outboard of a node (``node``), on the
side of a neighbouring node (``toward``): the *outboard* part is every node connected to
``toward`` without passing through ``node`` (beams, springs, scalar masses and rigid links
connect). The station's loads are the resultant of everything acting on the outboard part,
i.e. the force and moment the outboard part transmits through the cut to the rest of the
structure, about the station node's position :math:`x_s`, in body axes (x aft, y right, z up):

* ``shear`` :math:`F_z` (N), positive up (lift on the outboard wing is positive shear);
* ``bending`` :math:`M_x` (N m) about the x axis through :math:`x_s`, positive tip up on the
  right wing (:math:`M_x = \\sum (y_j - y_s) F_{z,j} - (z_j - z_s) F_{y,j} + M_{x,j}`);
* ``torsion`` :math:`M_y` (N m) about the y axis through :math:`x_s`, positive nose up
  (:math:`M_y = \\sum (z_j - z_s) F_{x,j} - (x_j - x_s) F_{z,j} + M_{y,j}`).

Each is the row :math:`P` (over the g-set DOFs) of this resultant applied to nodal forces.

**Mode-displacement method** (MD). The outboard part is in equilibrium under its external,
inertial and elastic forces; the element forces inside it cancel in the resultant (beams and
springs are self-equilibrated, rigid links too), so the resultant of the elastic nodal forces
:math:`K_{gg} u` over the outboard nodes is the load carried by the elements crossing the cut:

.. math::

    L_{MD} = P K_{gg} \\Phi_{gh}\\, \\xi \\; (+\\, P c_a M_a),

the sum over modes of :math:`\\xi_i` times the load of mode i, plus the hinge moment
:math:`M_a` of an actuator whose spring crosses the cut (its DOF combination :math:`c_a`; an
actuator inside the outboard part contributes nothing).

**Summation-of-forces method** (SF). The resultant of the applied and inertial forces on the
outboard part, from the same equations of motion :math:`M\\ddot u + K u = f`:

.. math::

    L_{SF} = P\\,(f_{aero} + c_a M_a - M_{gg} \\Phi_{gh} \\ddot\\xi),

with the aerodynamic nodal forces from the doublet-lattice box forces transferred through the
spline's transpose (:func:`~aeroservo.aero.gaf.generalized_aero_forces` ``load_rows``: the
rows :math:`P H_l^T \\mathrm{diag}(w_j A_j) Q_{jj} (\\ldots)` per unit dynamic pressure),
approximated in the time domain with the plant's own rational approximation. The rows are split
as :math:`P f = a^T \\Phi^T f + r^T f` with :math:`a^T = P M\\Phi M_{hh}^{-1}` (an identity for
the tabulated data): the modal part is the plant's own fitted generalized forces (so the
aerodynamic and inertial forces of the rigid-body and elastic motion balance in the loads as
in the plant's equations, not as the difference of two separate fits: measured on the UAV
with 17 modes at 25 m/s, the root bending due to a hinge moment at 0.5 Hz is 19 % from the
mode-displacement one with the load rows fitted whole, 1.8 % with the split), and only the
residual :math:`r^T f` (the forces the modes do not represent) is fitted on the plant's lag
states
(:func:`~aeroservo.rfa.rows.fit_output_rows`: same E and R, i.e. the Minimum-State plant's
shared lag states or Roger's per-column lags; the plant's relative weights; steady data
matched exactly). A load output is then
:math:`q[A_{0,L}\\xi + A_{1,L}(L/V)\\dot\\xi + A_{2,L}(L/V)^2\\ddot\\xi + D_L x_a]` plus the
control columns, as the plant's hinge-moment rows, minus :math:`P M_{gg}\\Phi\\ddot\\xi` with
the plant's own (state and input) acceleration. The rows' relative error against the
tabulated load rows is kept (:attr:`HalfModelLoads.fit_error`; the UAV's Minimum-State
plants: 3.5 % symmetric, 2.6 % antisymmetric).

The two agree when the modes span the load (converged with modes); with truncated modes the
MD method misses the static part of the higher modes' response, which is large under
concentrated forces near the cut, while the SF method carries the applied forces directly
(tests/ase/test_loads.py measures both). Modal structural damping (``B_hh``) has no physical
counterpart here: with damping the SF loads include the damping forces, the MD loads do not.

On the asymmetric aircraft (:func:`~aeroservo.ase.asymmetric.asymmetric_plant`) a station of
the right half gives ``<station>_<quantity>_<method>_right`` = symmetric + antisymmetric part
and its mirror image ``..._left`` = symmetric - antisymmetric part: the left loads are given in
the mirrored axes (shear up, bending positive tip up on the left wing, torsion nose up), so a
symmetric motion gives equal right and left loads and an antisymmetric one opposite loads.
Methods are the suffixes ``md`` and ``sf``; quantities :data:`QUANTITIES`. Loads are
deviations from the trimmed state, like every plant output (Eq. 11).
"""

from __future__ import annotations

import dataclasses
import re
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo._plane import plane_tolerance
from aeroservo.errors import ModelError
from aeroservo.structure.assembly import assemble
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

__all__ = ["METHODS", "QUANTITIES", "HalfModelLoads", "LoadStation", "acceleration_rows",
           "closed_loop_rows", "default_load_stations", "half_model_loads",
           "load_output_names", "load_output_rows", "mode_displacement_loads",
           "outboard_nodes", "resultant_rows", "station_gaf_rows", "with_load_outputs",
           "with_rows"]

#: the three loads of a station: (name, unit)
QUANTITIES: tuple[tuple[str, str], ...] = (("shear", "N"), ("bending", "N m"),
                                           ("torsion", "N m"))
#: the two methods, as output-name suffixes: mode displacement, summation of forces
METHODS: tuple[str, ...] = ("md", "sf")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


@dataclass(frozen=True)
class LoadStation:
    """A structural cut just outboard of ``node`` on the side of its neighbour ``toward``
    (see the module notes); ``name`` starts the signal names (``<name>_shear_md`` ...)."""

    name: str
    node: int
    toward: int

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise ModelError(f"load station: name {self.name!r} must start with a letter and "
                             "contain only letters, digits and '_' (it becomes part of signal "
                             "names)")
        for f in ("node", "toward"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int | np.integer):
                raise ModelError(f"load station {self.name!r}: {f} must be a node id "
                                 f"(integer), got {v!r}")
            object.__setattr__(self, f, int(v))
        if self.node == self.toward:
            raise ModelError(f"load station {self.name!r}: node and toward are the same node "
                             f"{self.node}")

    def output_names(self) -> tuple[str, ...]:
        """The half-model output names: ``<name>_<quantity>_<method>``."""
        return tuple(f"{self.name}_{q}_{m}" for m in METHODS for q, _ in QUANTITIES)


def _links(model: StructuralModel) -> dict[int, set[int]]:
    adj: dict[int, set[int]] = {n.id: set() for n in model.nodes}

    def join(a: int, b: int) -> None:
        if a != b:
            adj[a].add(b)
            adj[b].add(a)

    for b in model.beams:
        join(*b.nodes)
    for s in (*model.springs, *model.scalar_masses):
        if s.dof2 is not None:
            join(s.dof1.node, s.dof2.node)
    for r in model.rigid_links:
        for d in r.dependent:
            join(r.independent, d)
    return adj


def outboard_nodes(model: StructuralModel, station: LoadStation) -> tuple[int, ...]:
    """The nodes outboard of the cut (sorted ids), checked: the cut must separate a part of
    the right half (no node in the plane of symmetry beyond it), joined to the station node by
    elements (no rigid link across the cut, no constraint or spring to ground beyond it,
    whose reactions would not be element forces)."""
    where = f"load station {station.name!r}"
    ids = {n.id for n in model.nodes}
    for f in ("node", "toward"):
        if getattr(station, f) not in ids:
            raise ModelError(f"{where}: {f} {getattr(station, f)} is not a node of the "
                             f"structure {model.name!r}")
    adj = _links(model)
    if station.toward not in adj[station.node]:
        raise ModelError(f"{where}: nodes {station.node} and {station.toward} are not joined "
                         "by an element (toward must be a neighbour of node)")
    seen = {station.toward}
    todo = deque([station.toward])
    while todo:
        n = todo.popleft()
        for m in adj[n]:
            if m != station.node and m not in seen:
                seen.add(m)
                todo.append(m)
    tol = plane_tolerance(model.coordinates)
    bad = sorted(n for n in seen if model.node(n).xyz[1] <= tol)
    if bad:
        raise ModelError(f"{where}: the part beyond the cut at node {station.node} towards "
                         f"{station.toward} reaches node {bad[0]} at y <= 0: a station must "
                         "cut off a part of the right half (y > 0), e.g. a wing at its root")
    for r in model.rigid_links:
        ends = {r.independent, *r.dependent}
        if ends & seen and not ends <= seen:
            raise ModelError(f"{where}: rigid link {r.eid} crosses the cut (its constraint "
                             "forces are not element forces); cut at an element")
    for c in model.constraints:
        hit = sorted(set(c.nodes) & seen)
        if hit:
            raise ModelError(f"{where}: node {hit[0]} beyond the cut is constrained (its "
                             "reaction is not an element force)")
    for s in model.springs:
        if s.dof2 is None and s.dof1.node in seen:
            raise ModelError(f"{where}: spring {s.name or s.eid} beyond the cut is grounded "
                             "(its reaction is not an element force)")
    return tuple(sorted(seen))


def resultant_rows(model: StructuralModel, nodes: Sequence[int], point: Sequence[float]
                   ) -> np.ndarray:
    """(3, n_g) rows of the resultant (F_z, M_x, M_y) about ``point`` of nodal forces and
    moments on ``nodes`` (body axes; see the module notes)."""
    p = np.asarray(point, dtype=float)
    out = np.zeros((3, model.n_dof))
    for n in nodes:
        i = 6 * model.node_index(n)
        r = np.asarray(model.node(n).xyz) - p
        out[0, i + 2] = 1.0
        out[1, i + 2], out[1, i + 1], out[1, i + 3] = r[1], -r[2], 1.0
        out[2, i + 0], out[2, i + 2], out[2, i + 4] = r[2], -r[0], 1.0
    return out


def default_load_stations(model: StructuralModel, splines: Sequence = ()
                          ) -> tuple[LoadStation, ...]:
    """The default stations of an aircraft that declares none: one at the root of every
    component attached to the plane of symmetry, i.e. at each beam from a node in the plane
    to a node of the right half whose outboard part is a valid cut (:func:`outboard_nodes`).
    Each is named after the first spline (in order) that lists the outboard node, plus
    ``_root`` (e.g. ``wing_root``), else ``root_<node>``."""
    tol = plane_tolerance(model.coordinates)
    out: list[LoadStation] = []
    names: set[str] = set()
    for b in model.beams:
        a, c = b.nodes
        ya, yc = model.node(a).xyz[1], model.node(c).xyz[1]
        if abs(ya) <= tol and yc > tol:
            inner, outer = a, c
        elif abs(yc) <= tol and ya > tol:
            inner, outer = c, a
        else:
            continue
        label = next((f"{s.name}_root" for s in splines if outer in s.nodes
                      and _NAME.fullmatch(f"{s.name}_root")), f"root_{outer}")
        if label in names:
            label = f"{label}_{outer}"
        st = LoadStation(label, inner, outer)
        try:
            outboard_nodes(model, st)
        except ModelError:
            continue
        names.add(label)
        out.append(st)
    return tuple(out)


def mode_displacement_loads(model: StructuralModel, basis: ModalBasis, station: LoadStation,
                            stiffness: np.ndarray | None = None) -> np.ndarray:
    """(3, n_modes) loads of each mode at the station by the mode-displacement method,
    :math:`P K_{gg} \\phi_i` (N and N m per unit modal coordinate); ``stiffness``: the
    model's assembled Kgg (assembled when None)."""
    k = assemble(model)[0] if stiffness is None else stiffness
    p = resultant_rows(model, outboard_nodes(model, station), model.node(station.node).xyz)
    return np.asarray((k @ p.T).T @ basis.shapes)


@dataclass(frozen=True, eq=False)
class HalfModelLoads:
    """The load rows of the stations of one half model (3 per station, in
    :data:`QUANTITIES` order).

    Attributes
    ----------
    stations : the stations.
    md : (3 n_st, n_modes) mode-displacement loads per unit modal coordinate.
    inertia : (3 n_st, n_modes) :math:`P M_{gg} \\Phi_{gh}`: inertial load per unit modal
        acceleration (enters the SF loads with a minus sign).
    actuators : actuator label -> (3 n_st,) load per unit hinge moment :math:`P c_a`.
    aero : the rational approximation of the aerodynamic load rows on the plant RFA's lag
        states (:func:`~aeroservo.rfa.rows.fit_output_rows`), or None (no SF loads).
    fit_error : relative (Frobenius) error of those rows against the tabulated load rows
        (None without them).
    """

    stations: tuple[LoadStation, ...]
    md: np.ndarray
    inertia: np.ndarray
    actuators: dict
    aero: object | None = None
    fit_error: float | None = None

    @property
    def output_names(self) -> tuple[str, ...]:
        """``<station>_<quantity>_<method>`` of every station, MD then SF rows per station
        (MD only without aerodynamic rows)."""
        names = tuple(n for s in self.stations for n in s.output_names())
        return names if self.aero is not None else tuple(n for n in names
                                                         if n.endswith("_md"))


def load_output_names(stations: Sequence[LoadStation]) -> tuple[str, ...]:
    """Half-model load output names of ``stations``."""
    return tuple(n for s in stations for n in s.output_names())


def _residual_rows(p: np.ndarray, mgg, basis: ModalBasis) -> tuple[np.ndarray, np.ndarray]:
    """Split the load rows ``p`` (over the g-set) into their modal part and the residual:
    :math:`p^T f = a^T \\Phi^T f + r^T f` with :math:`a^T = p^T M \\Phi M_{hh}^{-1}` and
    :math:`r^T = p^T - a^T \\Phi^T` (the load of the part of f outside the modes' span,
    :math:`(I - M\\Phi M_{hh}^{-1}\\Phi^T) f`). Returns (a^T, r^T)."""
    inertia = (mgg @ p.T).T @ basis.shapes
    a = np.linalg.solve(basis.Mhh.T, inertia.T).T
    return a, p - a @ basis.shapes.T


def station_gaf_rows(stations: Sequence[LoadStation], model: StructuralModel,
                     basis: ModalBasis | None = None) -> list[tuple[str, np.ndarray]]:
    """``(name, p)`` g-set rows of the stations' resultants (``<station>_<quantity>``) for
    :func:`~aeroservo.aero.gaf.generalized_aero_forces` ``load_rows``; with ``basis``, also
    their residuals outside the modes' span (``<station>_<quantity>_residual``, see
    :func:`half_model_loads`)."""
    rows, res = [], []
    mgg = assemble(model)[1] if basis is not None else None
    for s in stations:
        p = resultant_rows(model, outboard_nodes(model, s), model.node(s.node).xyz)
        rows += [(f"{s.name}_{q}", p[i]) for i, (q, _) in enumerate(QUANTITIES)]
        if basis is not None:
            r = _residual_rows(p, mgg, basis)[1]
            res += [(f"{s.name}_{q}_residual", r[i]) for i, (q, _) in enumerate(QUANTITIES)]
    return rows + res


def half_model_loads(model: StructuralModel, basis: ModalBasis,
                     stations: Sequence[LoadStation],
                     actuators: Sequence[tuple[str, str]] = (), *, aero_gaf=None, rfa=None,
                     weight_floor: float = 0.2) -> HalfModelLoads:
    """The load rows of ``stations`` for one half model.

    The aerodynamic load rows :math:`p^T f_{aero}` are split as :math:`a^T \\Phi^T f_{aero}
    + r^T f_{aero}` (:math:`a^T = p^T M\\Phi M_{hh}^{-1}`, :math:`r^T = p^T - a^T\\Phi^T`):
    the modal part is the plant's own fitted generalized forces (its RFA's modal rows, so that
    the aerodynamic and inertial forces of the rigid-body and elastic motion balance in the
    loads exactly as in the plant's equations, instead of as the difference of two separate
    fits), and only the residual rows (the forces the modes do not represent) are fitted on
    the plant's lag states (:func:`~aeroservo.rfa.rows.fit_output_rows`, relative weights
    with ``weight_floor``, steady data matched exactly). For tabulated data the split is an
    identity; :attr:`HalfModelLoads.fit_error` is the relative error of the sum against the
    tabulated load rows, :math:`\\|\\tilde Q_L - Q_L\\|_F / \\|Q_L\\|_F` over all terms and
    reduced frequencies (the measure of :meth:`~aeroservo.rfa.RFA.error_report`).

    Parameters
    ----------
    model : the half model of the plant basis (free-play actuator stiffness).
    basis : the plant's modal basis of ``model``.
    stations : the load stations (right-half cuts).
    actuators : (label, spring) of the actuators moving in this half model (their hinge
        moments are the plant's inputs ``M_<label>``).
    aero_gaf : a GAF of the basis with the rows of :func:`station_gaf_rows` (with
        ``basis``) after its modes, and the plant's columns (modes, then control columns);
        None: MD loads only.
    rfa : the plant's rational approximation, whose lag states the aero rows share.
    weight_floor : floor of the relative weights of the residual fit
        (:func:`~aeroservo.ase.plants.rfa_weights`; 0: unit weights).
    """
    from aeroservo.rfa.core import RFA, FitInfo
    from aeroservo.rfa.rows import fit_output_rows

    stations = tuple(stations)
    kgg, mgg = assemble(model)
    md, inertia, modal, act = [], [], [], {label: [] for label, _ in actuators}
    for s in stations:
        p = resultant_rows(model, outboard_nodes(model, s), model.node(s.node).xyz)
        md.append((kgg @ p.T).T @ basis.shapes)
        inertia.append((mgg @ p.T).T @ basis.shapes)
        modal.append(_residual_rows(p, mgg, basis)[0])
        for label, spring in actuators:
            sp = model.spring(spring)
            c = np.zeros(model.n_dof)
            for j, w in model.dof_terms(sp.dof1):
                c[j] += w
            if sp.dof2 is not None:
                for j, w in model.dof_terms(sp.dof2):
                    c[j] -= w
            act[label].append(p @ c)
    aero = err = None
    n = basis.n_modes
    if aero_gaf is not None:
        if rfa is None:
            raise ModelError("half_model_loads: aero_gaf needs the plant's rfa (its lag "
                             "states carry the aerodynamic loads)")
        if aero_gaf.Q.shape[2] != rfa.n_cols or rfa.n_rows < n:
            raise ModelError(f"half_model_loads: the load rows have {aero_gaf.Q.shape[2]} "
                             f"columns, the plant's RFA {rfa.n_cols}")
        names = [f"load {s.name}_{q}" for s in stations for q, _ in QUANTITIES]
        full = aero_gaf.Q[:, [aero_gaf.row(x) for x in names], :]
        resid = aero_gaf.Q[:, [aero_gaf.row(f"{x}_residual") for x in names], :]
        mag = np.abs(resid).max(axis=0)
        w = 1.0 / (np.abs(resid) + weight_floor * mag[None] + 1e-300) if weight_floor > 0 \
            else np.ones(resid.shape)
        fit = fit_output_rows(rfa, aero_gaf.k, resid, weights=w)
        a = np.vstack(modal)
        hh = slice(0, n)
        aero = RFA(A0=a @ rfa.A0[hh] + fit.A0, A1=a @ rfa.A1[hh] + fit.A1,
                   A2=a @ rfa.A2[hh] + fit.A2, D=a @ rfa.D[hh] + fit.D, E=rfa.E, R=rfa.R,
                   k=aero_gaf.k, reference_length=rfa.reference_length,
                   method=f"{rfa.method} load rows")
        approx = aero.evaluate(aero_gaf.k)
        den = float(np.sum(np.abs(full) ** 2))
        err = float(np.sqrt(np.sum(np.abs(approx - full) ** 2) / den)) if den else 0.0
        aero = dataclasses.replace(aero, info=FitInfo(
            weighted_error=err, message=f"load rows: plant modal rows + residual fit "
            f"(its weighted error {fit.info.weighted_error:.3e}); relative error "
            f"{err:.3e} against the tabulated load rows"))
    return HalfModelLoads(
        stations=stations, md=np.vstack(md) if md else np.zeros((0, n)),
        inertia=np.vstack(inertia) if inertia else np.zeros((0, n)),
        actuators={k: np.concatenate(v) for k, v in act.items()} if stations else {},
        aero=aero, fit_error=err)


def load_output_rows(plant, loads: HalfModelLoads
                     ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """The load outputs of a half-model plant of Eq. (6)
    (:func:`~aeroservo.ase.plant.aeroelastic_plant`, before any feedback):
    ``<station>_<quantity>_md`` and, with aerodynamic rows, ``<station>_<quantity>_sf``
    (N, N m; see the module notes), as (names, C rows, D rows)."""
    info = plant.info
    n, n_lag = int(info["n_modes"]), int(info["n_lag"])
    q, v, length = float(info["q"]), float(info["velocity"]), float(info["reference_length"])
    if loads.md.shape[1] != n:
        raise ModelError(f"{plant.name}: load rows for {loads.md.shape[1]} modes, the plant "
                         f"has {n}")
    ns, m = plant.n_states, len(plant.inputs)
    acc_x, acc_u = plant.A[n:2 * n], plant.B[n:2 * n]
    controls = tuple(info.get("control_inputs", ()))
    n_st = len(loads.stations)
    c_md = np.zeros((3 * n_st, ns))
    c_md[:, :n] = loads.md
    d_md = np.zeros((3 * n_st, m))
    for label, col in loads.actuators.items():
        d_md[:, plant.input_index(f"M_{label}")] += col
    c_sf = -loads.inertia @ acc_x
    d_sf = d_md - loads.inertia @ acc_u
    a = loads.aero
    if a is not None:
        if a.D.shape[1] != n_lag or a.A0.shape[1] != n + len(controls):
            raise ModelError(f"{plant.name}: the aerodynamic load rows do not match the "
                             "plant's lag states and columns (another RFA?)")
        hh = slice(0, n)
        t = length / v
        c_sf[:, :n] += q * a.A0[:, hh]
        c_sf[:, n:2 * n] += q * t * a.A1[:, hh]
        c_sf[:, 2 * n:] += q * a.D
        c_sf += q * t ** 2 * a.A2[:, hh] @ acc_x
        d_sf += q * t ** 2 * a.A2[:, hh] @ acc_u
        for j, c in enumerate(controls):
            col = n + j
            d_sf[:, plant.input_index(c)] += q * a.A0[:, col]
            d_sf[:, plant.input_index(f"{c}_rate")] += q * t * a.A1[:, col]
            d_sf[:, plant.input_index(f"{c}_acc")] += q * t ** 2 * a.A2[:, col]
    names, c_rows, d_rows = [], [], []
    for i, s in enumerate(loads.stations):
        for method, cc, dd in (("md", c_md, d_md), ("sf", c_sf, d_sf)):
            if method == "sf" and a is None:
                continue
            for j, (qn, _) in enumerate(QUANTITIES):
                names.append(f"{s.name}_{qn}_{method}")
                c_rows.append(cc[3 * i + j])
                d_rows.append(dd[3 * i + j])
    return (tuple(names), np.array(c_rows).reshape(len(names), ns),
            np.array(d_rows).reshape(len(names), m))


def acceleration_rows(plant, basis: ModalBasis, outputs: Sequence
                      ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Acceleration outputs (:class:`~aeroservo.ase.plant.NodeOutput` of kind
    ``"acceleration"``) of a half-model plant of Eq. (6) before any feedback,
    :math:`\\ddot u = \\phi_{node} \\ddot\\xi` with the plant's own :math:`\\ddot\\xi`
    (states and inputs), as (names, C rows, D rows)."""
    n = int(plant.info["n_modes"])
    acc_x, acc_u = plant.A[n:2 * n], plant.B[n:2 * n]
    rows = [basis.dof_row(o.node, o.component) for o in outputs]
    names = tuple(o.label for o in outputs)
    if not rows:
        return names, np.zeros((0, plant.n_states)), np.zeros((0, len(plant.inputs)))
    r = np.array(rows)
    return names, r @ acc_x, r @ acc_u


def with_rows(system, names: Sequence[str], C: np.ndarray, D: np.ndarray):
    """``system`` with output rows appended (its own rows unchanged, bit for bit)."""
    from aeroservo.ase.statespace import StateSpaceModel

    if not len(names):
        return system
    return StateSpaceModel(system.A, system.B, np.vstack([system.C, C]),
                           np.vstack([system.D, D]), system.states, system.inputs,
                           (*system.outputs, *names), name=system.name, info=dict(system.info))


def closed_loop_rows(open_, closed, gains: dict, C: np.ndarray, D: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Rows (C, D) of outputs of ``open_`` (not fed back) in the closed loop ``closed`` =
    ``open_.feedback(gains)``: with the fed-back inputs :math:`u = w + K y` and the closed
    loop's :math:`y = C_{cl} x + D_{cl} w`, the rows become :math:`C + D K C_{cl}` and
    :math:`D + D K D_{cl}` (the other outputs keep the numerics of the feedback itself)."""
    k = np.zeros((len(open_.inputs), len(open_.outputs)))
    for (inp, out), g in gains.items():
        k[open_.input_index(inp), open_.output_index(out)] += float(g)
    dk = D @ k
    return C + dk @ closed.C, D + dk @ closed.D


def with_load_outputs(plant, loads: HalfModelLoads):
    """A half-model plant of Eq. (6) (before any feedback) with its load outputs appended
    (:func:`load_output_rows`)."""
    return with_rows(plant, *load_output_rows(plant, loads))
