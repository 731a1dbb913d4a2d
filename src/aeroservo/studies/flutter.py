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

import dataclasses
import logging
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.aero.cache import AICCache, content_hash, resolve_cache, source_fingerprint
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

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FlutterCase:
    """Flutter and divergence points of one configuration."""

    symmetry: str
    actuator: str
    points: tuple[FlutterPoint, ...]
    extrapolated: tuple[FlutterPoint, ...]  #: crossings at k beyond the fitted range
    k_max: float
    locus: RootLocus | None = field(default=None, compare=False, repr=False)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The case as flat arrays (points, extrapolated points, the root locus without its
        eigen-solver), lossless; read back by :meth:`from_arrays`."""
        return _case_arrays(self)

    @classmethod
    def from_arrays(cls, data: dict[str, np.ndarray]) -> FlutterCase:
        """The case stored by :meth:`to_arrays`, bit for bit (the locus without solver)."""
        return _case_from_arrays(data)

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
        return plants.half_state_matrix(symmetry, v, actuator)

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
        ev = np.linalg.eigvals(plants.asymmetric_state_matrix(v, actuator))
        union = np.concatenate([np.linalg.eigvals(plants.half_state_matrix(s, v, actuator))
                                for s in SYMMETRIES])
        scale = np.abs(union).max()
        gap = max(float(np.min(np.abs(ev - lam))) for lam in union)
        if gap > 1e-8 * scale:
            raise SolverError(f"asymmetric plant at {v} m/s: roots differ from the union of "
                              f"the half models' by {gap:.3g} (relative {gap / scale:.3g})")
    pts = sorted((p for h in halves for p in h.points), key=lambda p: p.speed)
    ext = sorted((p for h in halves for p in h.extrapolated), key=lambda p: p.speed)
    return FlutterCase("asymmetric", actuator, tuple(pts), tuple(ext), plants.k_max)


# -- the on-disk cache of flutter cases --------------------------------------------------------
# A case is stored as flat arrays: ``<group>.<i>.<field>`` for the points, ``locus.<field>``
# for the root locus (without its eigen-solver, a function of the plants that a cached case
# does not need), ``none`` listing the fields that are None.

def _put(out: dict, none: list, name: str, value) -> None:
    if value is None:
        none.append(name)
    elif isinstance(value, np.ndarray):
        out[name] = value
    elif isinstance(value, bool | int | float | complex | str | np.generic):
        out[name] = np.array(value)
    else:
        raise TypeError(f"flutter case field {name}: cannot store a {type(value).__name__}")


def _get(data: dict, none: set, name: str):
    if name in none:
        return None
    a = data[name]
    return a.item() if a.ndim == 0 else a


def _case_arrays(case: FlutterCase) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    none: list[str] = []
    for name in ("symmetry", "actuator", "k_max"):
        _put(out, none, name, getattr(case, name))
    for group in ("points", "extrapolated"):
        pts = getattr(case, group)
        out[f"{group}.n"] = np.array(len(pts))
        for i, p in enumerate(pts):
            for f in dataclasses.fields(FlutterPoint):
                _put(out, none, f"{group}.{i}.{f.name}", getattr(p, f.name))
    if case.locus is not None:
        for f in dataclasses.fields(RootLocus):
            if f.name != "solver":
                _put(out, none, f"locus.{f.name}", getattr(case.locus, f.name))
    out["none"] = np.array(none, dtype=str)
    return out


def _case_from_arrays(data: dict[str, np.ndarray]) -> FlutterCase:
    none = set(data["none"].tolist())
    groups = {}
    for group in ("points", "extrapolated"):
        groups[group] = tuple(
            FlutterPoint(**{f.name: _get(data, none, f"{group}.{i}.{f.name}")
                            for f in dataclasses.fields(FlutterPoint)})
            for i in range(int(data[f"{group}.n"])))
    locus = None
    if "locus.speeds" in data:
        locus = RootLocus(**{f.name: _get(data, none, f"locus.{f.name}")
                             for f in dataclasses.fields(RootLocus) if f.name != "solver"})
    return FlutterCase(str(data["symmetry"]), str(data["actuator"]), groups["points"],
                       groups["extrapolated"], float(data["k_max"]), locus=locus)


def _plants_key(plants: AircraftPlants) -> str | None:
    """The content hash of everything a case of these plants depends on (None: the plants
    hold something without a content hash, and their cases are not cached)."""
    try:
        return content_hash("flutter-plants", source_fingerprint(), plants)
    except TypeError as exc:
        log.debug("flutter cases not cached: %s", exc)
        return None


def _cached(store: AICCache | None, key: str | None,
            compute: Callable[[], FlutterCase]) -> FlutterCase:
    """``compute()``, through the on-disk cache (sub-directory ``flutter``) when ``store``
    and ``key`` are given. A cached case is the computed one bit for bit, without the
    locus's eigen-solver."""
    if store is None or key is None:
        return compute()
    store = store.sub("flutter")
    hit = store.load(key, fields=("none", "symmetry", "actuator", "k_max"))
    if hit is not None:
        try:
            return FlutterCase.from_arrays(hit)
        except (KeyError, TypeError, ValueError, ModelError) as exc:
            log.warning("aeroservo: unusable cache entry %s (%s): recomputing it",
                        store.path(key), exc)
    case = compute()
    try:
        arrays = case.to_arrays()
    except TypeError as exc:  # a field of a kind the codec does not know: not cached
        log.debug("flutter case not cached: %s", exc)
        return case
    store.save(key, **arrays)
    return case


def flutter_study(plants: AircraftPlants, speeds: Sequence[float] | None = None,
                  symmetries: Sequence[str] = ("symmetric", "antisymmetric", "asymmetric"),
                  actuators: Sequence[Configuration] | None = None, *,
                  cache: AICCache | str | None = "default") -> list[FlutterCase]:
    """Root loci and flutter/divergence points of every configuration over ``speeds``
    (default 5-60 m/s, 1 m/s). ``actuators``: the configurations (default
    :func:`~aeroservo.ase.plants.configurations`: all connected, all disconnected,
    each alone disconnected). Crossings whose reduced frequency exceeds the fitted range are
    reported apart: there the rational approximation extrapolates.

    The half models' cases are kept in the on-disk cache (``cache``: ``"default"``, an
    :class:`~aeroservo.aero.cache.AICCache` or None), keyed by the content of the plants
    (bases, GAFs, approximations, aircraft), the configuration, the speeds and the source
    code: an unchanged model reuses them bit for bit. A cached case's locus has no
    eigen-solver (``locus.solver`` None): pass ``cache=None`` where it is needed."""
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
        return _study(plants, speeds, symmetries, actuators, resolve_cache(cache))


def _study(plants, speeds, symmetries, actuators, store) -> list[FlutterCase]:
    out = []
    pkey = None if store is None else _plants_key(plants)
    for act in actuators:
        halves = {s: _cached(store, None if pkey is None else content_hash(
                                 "flutter-case", pkey, s, _label_key(act), speeds, GROWTH_TOL),
                             lambda s=s, act=act: _case(plants, s, act, speeds))
                  for s in SYMMETRIES if s in symmetries or "asymmetric" in symmetries}
        for s in symmetries:
            if s == "asymmetric":
                out.append(asymmetric_case(plants, act, list(halves.values()), speeds[::10]))
            else:
                out.append(halves[s])
    return out


def _label_key(config: Configuration) -> object:
    return config if isinstance(config, str) else tuple(sorted(config))


def pk_case(plants: AircraftPlants, symmetry: str, actuator: Configuration,
            speeds: Sequence[float] | None = None, *,
            cache: AICCache | str | None = "default") -> FlutterCase:
    """The same configuration by the p-k method on the tabulated GAFs (no rational
    approximation), as an independent check of the state-space results. Cached as
    :func:`flutter_study`'s cases (the key: bases, GAFs, aircraft, configuration, speeds,
    source code; a cached locus has no solver: ``cache=None`` where it is needed)."""
    if symmetry not in SYMMETRIES:
        raise ModelError(f"p-k check: symmetry {symmetry!r} must be a half model")
    if speeds is None:
        speeds = np.arange(5.0, 60.0 + 1e-9, 1.0)
    speeds = np.asarray(speeds, dtype=float)
    store = resolve_cache(cache)
    key = None
    if store is not None:
        try:
            key = content_hash("pk-case", source_fingerprint(), plants.aircraft,
                               plants.bases[symmetry], plants.gafs[symmetry], plants.density,
                               plants.damping, plants.k_max, symmetry, _label_key(actuator),
                               speeds, PK_GROWTH_TOL)
        except TypeError as exc:
            log.debug("p-k case not cached: %s", exc)
            key = None
    return _cached(store, key, lambda: _pk_case(plants, symmetry, actuator, speeds))


def _pk_case(plants: AircraftPlants, symmetry: str, actuator: Configuration,
             speeds: np.ndarray) -> FlutterCase:
    from aeroservo.analysis.pk import pk_analysis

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
