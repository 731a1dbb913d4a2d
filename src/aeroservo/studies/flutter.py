"""Linear flutter study of an aircraft: root loci of every actuator configuration.

Configurations (:func:`~aeroservo.ase.plants.configurations`): every actuator
connected, every one disconnected, and each disconnected alone (when there are several); for
each, the symmetric and antisymmetric half models and the asymmetric aircraft (Eq. 9), whose
roots are the union of the halves' (checked). The plants are those of
:class:`~aeroservo.ase.plants.AircraftPlants`, fitted by Roger's method with
optimized lags for flutter; :func:`pk_case` runs the same configuration by the p-k method on
the tabulated GAFs as an independent check.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.analysis.flutter import FlutterPoint, RootLocus, flutter_points, track_roots
from aeroservo.ase.plants import (
    AircraftPlants,
    Configuration,
    configurations,
    disconnected_set,
)
from aeroservo.errors import ExtrapolationWarning, ModelError, SolverError

__all__ = ["FlutterCase", "asymmetric_case", "flutter_study", "pk_case"]

SYMMETRIES = ("symmetric", "antisymmetric")
#: roots with Re below this fraction of the largest root modulus at a speed count as neutral:
#: the free aircraft's zero roots (altitude, heading, ...) hover at round-off around 0
GROWTH_TOL = 1e-6
#: the same for the p-k roots (relative to the largest structural root, ~500 1/s here)
PK_GROWTH_TOL = 2e-5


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


def _classify(plants: AircraftPlants, pts) -> tuple[list, list]:
    inside, outside = [], []
    for p in pts:
        k = p.reduced_frequency
        (outside if (k is not None and k > plants.k_max) else inside).append(p)
    return inside, outside


def _case(plants: AircraftPlants, symmetry: str, actuator: Configuration, speeds) -> FlutterCase:
    def system_at(v):
        return plants.half(symmetry, v, actuator).A

    locus = track_roots(_eigenvalues_only(system_at), speeds,
                        reference_length=plants.aircraft.reference_length)
    pts = flutter_points(locus, growth_tol=GROWTH_TOL, refine_max_k=plants.k_max)
    inside, outside = _classify(plants, pts)
    return FlutterCase(symmetry, actuator, tuple(inside), tuple(outside), plants.k_max,
                       locus=locus)


def asymmetric_case(plants: AircraftPlants, actuator: Configuration, halves: Sequence[FlutterCase],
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


def flutter_study(plants: AircraftPlants, speeds: Sequence[float] | None = None,
                  symmetries: Sequence[str] = ("symmetric", "antisymmetric", "asymmetric"),
                  actuators: Sequence[Configuration] | None = None) -> list[FlutterCase]:
    """Root loci and flutter/divergence points of every configuration over ``speeds``
    (default 5-60 m/s, 1 m/s). ``actuators``: the configurations (default
    :func:`~aeroservo.ase.plants.configurations`: all connected, all disconnected,
    each alone disconnected). Crossings whose reduced frequency exceeds the fitted range are
    reported apart: there the rational approximation extrapolates."""
    if actuators is None:
        actuators = configurations(plants.aircraft)
    for a in actuators:
        disconnected_set(plants.aircraft, a)  # checks the names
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


def pk_case(plants: AircraftPlants, symmetry: str, actuator: Configuration,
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
    ac = plants.aircraft
    free = disconnected_set(ac, actuator)
    for a in ac.actuators_in(symmetry):
        if a.name not in free:
            s = basis.spring(a.spring)
            khh = khh + (ac.half_factor(a) * a.k_nominal - s.stiffness) * np.outer(s.row,
                                                                                 s.row)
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
