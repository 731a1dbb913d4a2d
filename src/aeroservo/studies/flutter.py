"""The example UAV's aeroservoelastic plants and linear flutter study (Section III of the paper).

The plant bases are the fictitious-mass bases cleaned for the soft actuator (0.001 N m/rad,
:meth:`UAV.fm_basis`), so that one basis and one rational approximation serve every actuator
stiffness: the actuator is *disconnected* as it stands and *connected* by the feedback
:math:`M = -(k_\\theta - k_{soft})\\,\\delta_a` (Eq. 10 with zero free play).

Rational approximations (:func:`~aeroservo.models.uav_aero.fit_rfa`): Roger's method with
6 optimized lags for flutter, the Minimum-State method (8 lag states) for compact simulation
plants; both match the steady data exactly and weight each data point relative to its
magnitude (see :func:`~aeroservo.models.uav_aero.rfa_weights` for why).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.analysis.flutter import FlutterPoint, RootLocus, flutter_points, track_roots
from aeroservo.ase import asymmetric_plant
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError, SolverError
from aeroservo.models.uav_aero import (
    AILERON,
    DENSITY,
    REDUCED_FREQUENCIES,
    control_columns,
    fit_rfa,
    rfa_methods,
    uav_gafs,
)

__all__ = ["FlutterCase", "UAVPlants", "flutter_study", "uav_plants"]

Actuator = Literal["connected", "disconnected"]
SYMMETRIES = ("symmetric", "antisymmetric")
#: roots with Re below this fraction of the largest root modulus at a speed count as neutral:
#: the free aircraft's zero roots (altitude, heading, ...) hover at round-off around 0
GROWTH_TOL = 1e-6
#: the same for the p-k roots (relative to the largest structural root, ~500 1/s here)
PK_GROWTH_TOL = 2e-5
@dataclass(frozen=True, eq=False)
class UAVPlants:
    """Bases, GAFs and RFAs of both half models, and builders of the plants."""

    uav: object
    bases: dict
    gafs: dict
    rfas: dict
    k_max: float
    density: float = DENSITY
    damping: float = 0.0
    node_outputs: tuple[NodeOutput, ...] = field(default=())

    @property
    def actuator(self) -> str:
        return self.uav.actuator

    def _close(self, plant: StateSpaceModel, pairs: Sequence[tuple[str, str]],
               actuator: Actuator, symmetry: str | None) -> StateSpaceModel:
        if actuator == "disconnected":
            return plant
        if actuator != "connected":
            raise ModelError(f"actuator {actuator!r}: expected 'connected' or 'disconnected'")
        basis = self.bases[symmetry or "symmetric"]
        dk = self.uav.params.k_nominal - basis.spring(self.actuator).stiffness
        return plant.feedback({pair: -dk for pair in pairs}, name=f"{plant.name} connected")

    def half(self, symmetry: str, velocity: float, actuator: Actuator = "disconnected"
             ) -> StateSpaceModel:
        """Half-model plant of Eq. (6) at ``velocity`` (m/s), actuator as given."""
        p = aeroelastic_plant(
            self.bases[symmetry], self.rfas[symmetry], velocity=velocity, density=self.density,
            actuators=[self.actuator], control_inputs=control_columns(symmetry),
            damping=self.damping, node_outputs=self.node_outputs,
            hinge_moment_names=(AILERON,), name=f"uav {symmetry}")
        a = self.actuator
        return self._close(p, [(f"M_{a}", f"delta_{a}")], actuator, symmetry)

    def asymmetric(self, velocity: float, actuator: Actuator = "disconnected"
                   ) -> StateSpaceModel:
        """The asymmetric aircraft plant (Eq. 9) with right and left actuators."""
        p = asymmetric_plant(
            (self.bases["symmetric"], self.rfas["symmetric"]),
            (self.bases["antisymmetric"], self.rfas["antisymmetric"]),
            velocity=velocity, density=self.density, actuator=self.actuator,
            plane_nodes=self.uav.fuselage_nodes + self.uav.fin_nodes,
            node_outputs=self.node_outputs, control_inputs=control_columns("symmetric"),
            damping=self.damping, hinge_moment_names=((AILERON,), (AILERON,)),
            name="uav asymmetric")
        return self._close(p, [("M_right", "delta_a_right"), ("M_left", "delta_a_left")],
                           actuator, None)


def uav_plants(uav, *, rfa: Literal["flutter", "roger", "minimum_state"] = "flutter",
               k=REDUCED_FREQUENCIES, cache="default", damping: float = 0.0,
               node_outputs: Sequence[NodeOutput] | None = None) -> UAVPlants:
    """GAFs, fits and plant builders of the UAV (both half models).

    Built with single-threaded BLAS: multithreaded reductions change the last bits of the
    modes and GAFs from run to run with the machine's load, and the Minimum-State fit (an
    ill-conditioned nonlinear least-squares problem) turns such differences into visibly
    different fits; one thread makes the plants bit-for-bit reproducible."""
    methods = rfa_methods()
    if rfa not in methods:
        raise ModelError(f"rfa {rfa!r}: expected one of {sorted(methods)}")
    with single_thread_blas():
        gafs = uav_gafs(uav, k=k, cache=cache)
        bases = {s: uav.fm_basis(s).modal_model(name=f"uav {s} FM cleaned")
                 for s in SYMMETRIES}
        if node_outputs is None:
            node_outputs = (NodeOutput(uav.sensor_node, 4, "velocity", name="roll_rate"),)
        rfas = {s: fit_rfa(g, methods[rfa]) for s, g in gafs.items()}
    return UAVPlants(uav=uav, bases=bases, gafs=gafs, rfas=rfas, k_max=float(np.max(k)),
                     damping=damping, node_outputs=tuple(node_outputs))


@dataclass(frozen=True)
class FlutterCase:
    """Flutter and divergence points of one configuration."""

    symmetry: str
    actuator: str
    points: tuple[FlutterPoint, ...]
    extrapolated: tuple[FlutterPoint, ...]  #: crossings at k beyond the fitted range
    k_max: float
    locus: RootLocus | None = field(default=None, compare=False, repr=False)

    def as_dict(self) -> dict:
        def pt(p: FlutterPoint) -> dict:
            return {"kind": p.kind, "speed": float(p.speed),
                    "frequency": float(p.frequency_hz),
                    "speed_end": None if p.speed_end is None else float(p.speed_end),
                    "reduced_frequency": None if p.reduced_frequency is None
                    else float(p.reduced_frequency)}

        return {"symmetry": self.symmetry, "actuator": self.actuator,
                "points": [pt(p) for p in self.points],
                "extrapolated_points": [pt(p) for p in self.extrapolated],
                "k_max": self.k_max}


def _eigenvalues_only(system_at):
    """Eigen-solver for the tracker: eigenvalues only (LAPACK geev without vectors), which
    the assignment-based tracking needs, at a fraction of the cost of eigenvectors."""
    def eig_at(v: float):
        return np.linalg.eigvals(system_at(v)), None
    return eig_at


def _classify(plants: UAVPlants, pts) -> tuple[list, list]:
    inside, outside = [], []
    for p in pts:
        k = p.reduced_frequency
        (outside if (k is not None and k > plants.k_max) else inside).append(p)
    return inside, outside


def _case(plants: UAVPlants, symmetry: str, actuator: Actuator, speeds) -> FlutterCase:
    def system_at(v):
        return plants.half(symmetry, v, actuator).A

    locus = track_roots(_eigenvalues_only(system_at), speeds,
                        reference_length=plants.uav.aero.reference_length)
    pts = flutter_points(locus, growth_tol=GROWTH_TOL, refine_max_k=plants.k_max)
    inside, outside = _classify(plants, pts)
    return FlutterCase(symmetry, actuator, tuple(inside), tuple(outside), plants.k_max,
                       locus=locus)


def asymmetric_case(plants: UAVPlants, actuator: Actuator, halves: Sequence[FlutterCase],
                    check_speeds: Sequence[float]) -> FlutterCase:
    """The asymmetric plant's flutter points: its A is block-diagonal in the symmetric and
    antisymmetric states (no coupling terms, Eq. 9) and, with both actuators alike, so is
    the closed loop, so its roots are the union of the halves'. This is checked at
    ``check_speeds`` (eigenvalues of the assembled plant against the union, 1e-8 relative)
    instead of tracking the twice larger system."""
    for v in check_speeds:
        ev = np.linalg.eigvals(plants.asymmetric(v, actuator).A)
        union = np.concatenate([np.linalg.eigvals(plants.half(s, v, actuator).A)
                                for s in SYMMETRIES])
        scale = np.abs(union).max()
        gap = max(float(np.min(np.abs(ev - lam))) for lam in union)
        if gap > 1e-8 * scale:
            raise SolverError(f"asymmetric plant at {v} m/s: roots differ from the union of "
                              f"the half models' by {gap:.3g} (relative {gap / scale:.3g})")
    pts = sorted((p for h in halves for p in h.points), key=lambda p: p.speed)
    ext = sorted((p for h in halves for p in h.extrapolated), key=lambda p: p.speed)
    return FlutterCase("asymmetric", actuator, tuple(pts), tuple(ext), plants.k_max)


def flutter_study(plants: UAVPlants, speeds: Sequence[float] | None = None,
                  symmetries: Sequence[str] = ("symmetric", "antisymmetric", "asymmetric"),
                  actuators: Sequence[Actuator] = ("connected", "disconnected")
                  ) -> list[FlutterCase]:
    """Root loci and flutter/divergence points of every configuration over ``speeds``
    (default 5-60 m/s, 1 m/s). Crossings whose reduced frequency exceeds the fitted range are
    reported apart: there the rational approximation extrapolates."""
    if speeds is None:
        speeds = np.arange(5.0, 60.0 + 1e-9, 1.0)
    speeds = np.asarray(speeds, dtype=float)
    with single_thread_blas(), warnings.catch_warnings():
        # low speeds put the high modes beyond the fitted k: their crossings are classified
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return _study(plants, speeds, symmetries, actuators)


def _study(plants, speeds, symmetries, actuators) -> list[FlutterCase]:
    out = []
    for act in actuators:
        halves = {s: _case(plants, s, act, speeds) for s in SYMMETRIES
                  if s in symmetries or "asymmetric" in symmetries}
        for s in symmetries:
            if s == "asymmetric":
                out.append(asymmetric_case(plants, act, list(halves.values()), speeds[::10]))
            else:
                out.append(halves[s])
    return out


def pk_case(plants: UAVPlants, symmetry: str, actuator: Actuator,
            speeds: Sequence[float] | None = None) -> FlutterCase:
    """The same configuration by the p-k method on the tabulated GAFs (no rational
    approximation), as an independent check of the state-space results."""
    from aeroservo.analysis.pk import pk_analysis

    if symmetry not in SYMMETRIES:
        raise ModelError(f"p-k check: symmetry {symmetry!r} must be a half model")
    if speeds is None:
        speeds = np.arange(5.0, 60.0 + 1e-9, 1.0)
    basis, gaf = plants.bases[symmetry], plants.gafs[symmetry]
    n = basis.n_modes
    khh = np.array(basis.Khh)
    if actuator == "connected":
        s = basis.spring(plants.actuator)
        khh = khh + (plants.uav.params.k_nominal - s.stiffness) * np.outer(s.row, s.row)
    omega = np.sqrt(np.clip(np.diag(khh) / np.diag(basis.Mhh), 0.0, None))
    bhh = np.diag(2.0 * plants.damping * omega * np.diag(basis.Mhh))
    with warnings.catch_warnings(), single_thread_blas():
        warnings.simplefilter("ignore")  # extrapolated points are classified below
        res = pk_analysis(basis.Mhh, bhh, khh, gaf.k, gaf.Q[:, :n, :n],
                          reference_length=gaf.reference_length, rho=plants.density,
                          speeds=speeds)
    # p-k damping of the near-zero (rigid-body) roots is approximate (British form): they
    # sit at +-4e-3 1/s; a looser neutral band keeps them from counting as divergence
    pts = flutter_points(res.locus, growth_tol=PK_GROWTH_TOL)
    inside, outside = _classify(plants, pts)
    return FlutterCase(symmetry, f"{actuator} (p-k)", tuple(inside), tuple(outside),
                       plants.k_max, locus=res.locus)
