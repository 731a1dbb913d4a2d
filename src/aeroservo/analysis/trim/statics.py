"""The modal statics of a trim (T1): rigid-body directions, modal gravity, the actuators with
their free-play law (Eq. 10) and the static model; :mod:`aeroservo.analysis.trim` (its
docstring) gives the method."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo._checks import real_number
from aeroservo.errors import ModelError
from aeroservo.structure.assembly import assemble, rigid_body_vectors
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis

__all__ = ["RIGID_COMPONENTS", "STANDARD_GRAVITY", "StaticModel", "TrimActuator",
           "modal_gravity", "rigid_body_directions"]

#: m/s^2
STANDARD_GRAVITY = 9.80665
#: names of the six rigid motions (columns of :func:`rigid_body_vectors`)
RIGID_COMPONENTS = ("tx", "ty", "tz", "rx", "ry", "rz")
#: a basis contains a rigid motion when its mass-weighted projection misses it by less
RIGID_TOL = 1e-8
#: relative residual of an accepted solution of the linear trim equations
RESIDUAL_TOL = 1e-9
#: relative rank threshold of the (row-normalized) trim matrix
RANK_TOL = 1e-12
#: tolerance of the region test on s (rad), relative to max(gap, |s|, 1e-3 rad)
REGION_TOL = 1e-9


def _array(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.shape != shape:
        raise ModelError(f"{name}: expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{name}: non-finite values")
    a.setflags(write=False)
    return a


def rigid_body_directions(basis: ModalBasis, model: StructuralModel,
                          components: Sequence[str], reference: Sequence[float]
                          ) -> dict[str, np.ndarray]:
    r"""Modal vectors :math:`T_j` of rigid motions: :math:`\Phi_{gh} T_j = R_j`.

    :math:`R_j` are the g-set rigid motions of :func:`rigid_body_vectors` (unit translations,
    m, and unit rotations, rad, about axes through ``reference``); :math:`T_j` is their
    mass-weighted projection :math:`M_{hh}^{-1}\Phi_{gh}^T M_{gg} R_j`, which is exact when the
    basis contains the motion. No mode order or mode shape is assumed: the rigid-body modes of
    a free-free solution are any combination of the rigid motions.

    Raises
    ------
    ModelError
        an unknown component, or the basis does not contain the motion (relative miss, in the
        mass norm, above ``RIGID_TOL``; e.g. a symmetric half model has no roll).
    """
    if basis.node_ids != tuple(n.id for n in model.nodes):
        raise ModelError(f"modal basis {basis.name!r} does not belong to model {model.name!r}")
    ref = _array("reference point", reference, (3,))
    _, mgg = assemble(model)
    r = rigid_body_vectors(model, ref)
    out: dict[str, np.ndarray] = {}
    for c in components:
        if c not in RIGID_COMPONENTS:
            raise ModelError(f"rigid motion {c!r}: expected one of {RIGID_COMPONENTS}")
        rj = r[:, RIGID_COMPONENTS.index(c)]
        t = np.linalg.solve(basis.Mhh, basis.shapes.T @ (mgg @ rj))
        miss = basis.shapes @ t - rj
        norm = float(rj @ (mgg @ rj))
        rel = math.sqrt(max(float(miss @ (mgg @ miss)), 0.0) / norm) if norm > 0 else math.inf
        if not rel < RIGID_TOL:
            raise ModelError(f"modal basis {basis.name!r}: does not contain the rigid motion "
                             f"{c!r} (relative miss {rel:.3g}; boundary conditions of the half "
                             "model, or rigid-body modes missing from the basis?)")
        t.setflags(write=False)
        out[c] = t
    return out


def modal_gravity(basis: ModalBasis, model: StructuralModel, *,
                  g: float = STANDARD_GRAVITY,
                  direction: Sequence[float] = (0.0, 0.0, -1.0)) -> np.ndarray:
    r"""Modal gravity load :math:`F_g = \Phi_{gh}^T M_{gg}\,(g\,\hat e)` (N), with
    :math:`M_{gg}` the *physical* mass of ``model`` (fictitious masses are not part of the
    model: they only shape an FM basis) and :math:`\hat e` the direction of gravity
    (default -z: body axes z up, level flight)."""
    g = real_number("gravity g", g)
    if g < 0.0:
        raise ModelError(f"gravity g: must be >= 0 m/s^2, got {g}")
    e = _array("gravity direction", direction, (3,))
    n_e = float(np.linalg.norm(e))
    if n_e == 0.0:
        raise ModelError("gravity direction: must be a non-zero vector")
    if basis.node_ids != tuple(n.id for n in model.nodes):
        raise ModelError(f"modal basis {basis.name!r} does not belong to model {model.name!r}")
    _, mgg = assemble(model)
    field_g = np.zeros(model.n_dof)
    for i in range(3):
        field_g[i::6] = g * e[i] / n_e  # uniform translational acceleration field
    return basis.shapes.T @ (mgg @ field_g)


@dataclass(frozen=True, eq=False)
class TrimActuator:
    r"""One actuator of the trim: the spring between a control surface and its support.

    Attributes
    ----------
    name : label (e.g. ``"aileron_actuator"``, ``"right"``).
    row : modal row :math:`\phi_{sh}` of the hinge rotation, :math:`\delta_a = \phi_{sh}\xi`
        (rad).
    stiffness : :math:`k_\theta` (N m/rad), > 0.
    command : commanded actuator output :math:`\delta_{cmd}` (rad, Eq. 8).
    gap : free-play half-gap :math:`\delta_f` >= 0 (rad), or None (linear spring).
    input_factor : generalized force per unit physical hinge moment, along ``row``
        (1 for a half model, 1/2 for the asymmetric assembly of Eq. 9).
    hinge_row : steady aerodynamic hinge moment of the surface per unit dynamic pressure,
        a row over the unknowns :math:`(\xi, \delta_c)` (m^3), optional.
    preload : constant physical hinge moment :math:`P` on the surface (N m, the sign of
        :attr:`row`'s rotation), in every region of the law (Eq. 10 with preload): a preload
        spring or bias moment that holds the surface against one side of its gap.
    """

    name: str
    row: np.ndarray
    stiffness: float
    command: float = 0.0
    gap: float | None = None
    input_factor: float = 1.0
    hinge_row: np.ndarray | None = None
    preload: float = 0.0

    def __post_init__(self) -> None:
        owner = f"actuator {self.name!r}"
        row = np.array(self.row, dtype=float)
        if row.ndim != 1 or not np.all(np.isfinite(row)):
            raise ModelError(f"{owner}: row must be a finite 1-D array")
        row.setflags(write=False)
        object.__setattr__(self, "row", row)
        k = real_number(f"{owner}: stiffness", self.stiffness)
        if k <= 0.0:
            raise ModelError(f"{owner}: stiffness must be > 0 N m/rad, got {k}")
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "command", real_number(f"{owner}: command", self.command))
        if self.gap is not None:
            gap = real_number(f"{owner}: gap", self.gap)
            if gap < 0.0:
                raise ModelError(f"{owner}: gap (free-play half-gap) must be >= 0 rad, got "
                                 f"{gap}")
            object.__setattr__(self, "gap", gap)
        f = real_number(f"{owner}: input_factor", self.input_factor)
        if f <= 0.0:
            raise ModelError(f"{owner}: input_factor must be > 0, got {f}")
        object.__setattr__(self, "input_factor", f)
        if self.hinge_row is not None:
            h = np.array(self.hinge_row, dtype=float)
            if h.ndim != 1 or not np.all(np.isfinite(h)):
                raise ModelError(f"{owner}: hinge_row must be a finite 1-D array")
            h.setflags(write=False)
            object.__setattr__(self, "hinge_row", h)
        object.__setattr__(self, "preload", real_number(f"{owner}: preload", self.preload))

    def regions(self) -> tuple[tuple[str, float, float, float, float], ...]:
        """(name, lower, upper, slope k_r, centre c_r) of each region of the law
        :math:`M = -k_r (s - c_r) + P` for ``lower <= s <= upper`` (:attr:`preload` P)."""
        k = self.stiffness
        if self.gap is None:
            return (("linear", -math.inf, math.inf, k, 0.0),)
        d = self.gap
        return (("below", -math.inf, -d, k, -d), ("inside", -d, d, 0.0, 0.0),
                ("above", d, math.inf, k, d))

    def moment(self, s: float) -> float:
        """Physical hinge moment on the surface (N m) at elastic rotation ``s`` (rad),
        the preload included."""
        if self.gap is None:
            m = -self.stiffness * s
        else:
            d = self.gap
            if s > d:
                m = -self.stiffness * (s - d)
            elif s < -d:
                m = -self.stiffness * (s + d)
            else:
                m = 0.0
        return m + self.preload if self.preload else m


@dataclass(frozen=True, eq=False)
class StaticModel:
    r"""The data of the modal statics (T1).

    Attributes
    ----------
    Mhh : generalized mass (kg), for the rigid amplitudes (mean axes).
    Khh : generalized stiffness (N/m) without the actuator springs.
    Q0 : steady GAFs per unit dynamic pressure, the modal rows over (modes, controls).
    controls : names of the control columns of ``Q0`` (trim unknowns, e.g. the stabilizer).
    gravity : modal gravity load :math:`F_g` (N), see :func:`modal_gravity`.
    rigid : modal vectors :math:`T_j` of the rigid motions the basis holds, by name
        (:func:`rigid_body_directions`; rotations about the reference point, e.g. the CG).
    actuators : the actuators.
    reference_length : L (m), scale of the pitching-moment residual (moment / (W L)).
    name : label.
    differential : signs :math:`\sigma_a` by actuator name of an antisymmetric command
        unknown :math:`\delta_{diff}` (module notes), or None (no such unknown).
    """

    Mhh: np.ndarray
    Khh: np.ndarray
    Q0: np.ndarray
    controls: tuple[str, ...]
    gravity: np.ndarray
    rigid: Mapping[str, np.ndarray]
    actuators: tuple[TrimActuator, ...] = ()
    reference_length: float = 1.0
    name: str = "statics"
    differential: Mapping[str, float] | None = None
    _amplitude_rows: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        khh = np.asarray(self.Khh)
        if khh.ndim != 2 or khh.shape[0] != khh.shape[1]:
            raise ModelError(f"{self.name}: Khh must be square, got shape {khh.shape}")
        n = khh.shape[0]
        nc = len(self.controls)
        object.__setattr__(self, "Mhh", _array(f"{self.name}: Mhh", self.Mhh, (n, n)))
        object.__setattr__(self, "Khh", _array(f"{self.name}: Khh", self.Khh, (n, n)))
        object.__setattr__(self, "Q0", _array(f"{self.name}: Q0", np.real_if_close(self.Q0),
                                              (n, n + nc)))
        object.__setattr__(self, "gravity", _array(f"{self.name}: gravity", self.gravity,
                                                   (n,)))
        object.__setattr__(self, "controls", tuple(str(c) for c in self.controls))
        rigid = {str(k): _array(f"{self.name}: rigid motion {k!r}", v, (n,))
                 for k, v in dict(self.rigid).items()}
        if not rigid:
            raise ModelError(f"{self.name}: no rigid motions given (a free aircraft has some)")
        object.__setattr__(self, "rigid", rigid)
        acts = tuple(self.actuators)
        names = [a.name for a in acts]
        if len(set(names)) != len(names):
            raise ModelError(f"{self.name}: duplicate actuator names {names}")
        for a in acts:
            if a.row.shape != (n,):
                raise ModelError(f"{self.name}: actuator {a.name!r} row has {a.row.size} "
                                 f"entries, expected {n} (one per mode)")
            if a.hinge_row is not None and a.hinge_row.shape != (n + nc,):
                raise ModelError(f"{self.name}: actuator {a.name!r} hinge_row has "
                                 f"{a.hinge_row.size} entries, expected {n + nc}")
        object.__setattr__(self, "actuators", acts)
        if self.differential is not None:
            diff = {str(k): real_number(f"{self.name}: differential sign of {k!r}", v)
                    for k, v in dict(self.differential).items()}
            unknown = sorted(set(diff) - set(names))
            if unknown:
                raise ModelError(f"{self.name}: differential command of unknown actuators "
                                 f"{unknown} (known: {names})")
            if not any(v != 0.0 for v in diff.values()):
                raise ModelError(f"{self.name}: differential command with all signs zero")
            object.__setattr__(self, "differential", diff)
        ref = real_number(f"{self.name}: reference_length", self.reference_length)
        if ref <= 0.0:
            raise ModelError(f"{self.name}: reference_length must be > 0, got {ref}")
        object.__setattr__(self, "reference_length", ref)
        t = np.column_stack(list(rigid.values()))
        mrr = t.T @ self.Mhh @ t
        try:
            rows = np.linalg.solve(mrr, t.T @ self.Mhh)
        except np.linalg.LinAlgError:
            raise ModelError(f"{self.name}: the rigid motions {list(rigid)} are linearly "
                             "dependent") from None
        rows.setflags(write=False)
        object.__setattr__(self, "_amplitude_rows", rows)

    @property
    def n_modes(self) -> int:
        return int(self.Khh.shape[0])

    def rigid_amplitudes(self, xi: np.ndarray) -> dict[str, float]:
        """Rigid amplitudes :math:`a = (T^T M T)^{-1} T^T M \\xi` (m or rad) by name."""
        a = self._amplitude_rows @ np.asarray(xi, dtype=float)
        return {k: float(v) for k, v in zip(self.rigid, a, strict=True)}

    def amplitude_row(self, name: str) -> np.ndarray:
        """Row giving one rigid amplitude from the modal displacements."""
        try:
            return self._amplitude_rows[list(self.rigid).index(name)]
        except ValueError:
            raise ModelError(f"{self.name}: no rigid motion {name!r} (known: "
                             f"{list(self.rigid)})") from None
