"""Modal bases, GAFs, rational approximations and state-space plants of an :class:`Aircraft`.

The plant bases are the fictitious-mass bases cleaned for every actuator's free-play
stiffness (:meth:`Aircraft.plant_basis`), so that one basis and one rational approximation
serve every actuator stiffness: an actuator is *disconnected* as it stands and *connected* by
the feedback :math:`M = -(k_{nominal} - k_{free\\,play})\\,\\delta_a` (Eq. 10 with zero free
play).

Actuator configurations are named by strings: ``"connected"`` (every actuator at its nominal
stiffness), ``"disconnected"`` (every actuator free) and ``"<name> disconnected"`` (that one
free, the others connected); or given as the collection of the disconnected actuators' names.

Rational approximations (:func:`fit_rfa`) match the steady data exactly (k = 0 constraint) and
weight each data point relative to its magnitude (:func:`rfa_weights`): Roger's method with
optimized lags for flutter (``"flutter"``) and as a plain plant (``"roger"``), the
Minimum-State method for compact simulation plants (``"minimum_state"``).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.aero.cache import AICCache, hash_arrays, resolve_cache, source_fingerprint
from aeroservo.aero.dlm_half import HalfModelAIC
from aeroservo.aero.gaf import (
    DEFAULT_METHOD,
    GAF,
    cached_half_model_aic,
    generalized_aero_forces,
)
from aeroservo.ase.aircraft import SYMMETRIES, Actuator, Aircraft, sensor_accelerations
from aeroservo.ase.aircraft import node_outputs as sensor_outputs
from aeroservo.ase.asymmetric import ActuatorPort, asymmetric_plant, asymmetric_response
from aeroservo.ase.frequency import FrequencyModel
from aeroservo.ase.gaf_plant import GafInterpolation, gaf_plant, quasi_steady_rfa
from aeroservo.ase.loads import (
    HalfModelLoads,
    acceleration_rows,
    closed_loop_rows,
    half_model_loads,
    load_output_rows,
    station_gaf_rows,
    with_rows,
)
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.rfa import RFA, Constraints, MinimumState, Roger
from aeroservo.structure.modes import ModalBasis
from aeroservo.structure.symmetry import Symmetry

__all__ = ["RFA_KINDS", "AircraftPlants", "aircraft_gafs", "aircraft_loads", "aircraft_plants",
           "configurations",
           "disconnected_set", "fit_rfa", "half_model_aic", "rfa_methods", "rfa_weights",
           "station_load_gafs"]

RfaKind = Literal["flutter", "roger", "minimum_state"]
RFA_KINDS: tuple[str, ...] = ("flutter", "roger", "minimum_state")
Configuration = str | Collection[str]

log = logging.getLogger(__name__)


def rfa_methods(aircraft: Aircraft) -> dict:
    """The aircraft's rational approximations by kind (its :class:`RfaSettings`)."""
    s = aircraft.rfa
    return {"roger": Roger(n_lags=s.roger_lags, optimize_roots=True),
            "minimum_state": MinimumState(n_lags=s.minimum_state_lags),
            "flutter": Roger(n_lags=s.flutter_lags, optimize_roots=True)}


def rfa_weights(q: np.ndarray, floor: float = 0.2) -> np.ndarray:
    r"""Weights of a fit: each data point relative to its own magnitude, with a floor of
    ``floor`` times the term's largest magnitude,
    :math:`w_{ij}(k) = 1 / (|Q_{ij}(k)| + f \max_k |Q_{ij}|)`. Unit weights fit the large
    high-k terms best but leave the small low-k forces of the rigid-body and free-surface
    modes poorly fitted, which shows as spurious real roots (rigid heave-pitch) and slow
    oscillatory instabilities that the p-k method on the tabulated data does not have."""
    mag = np.abs(q).max(axis=0)
    return 1.0 / (np.abs(q) + floor * mag[None] + 1e-300)


def fit_rfa(gaf: GAF, method, weights: str = "relative", *, floor: float = 0.2,
            cache: AICCache | str | None = "default") -> RFA:
    """Fit a GAF with the steady data matched exactly (k = 0 constraint).

    ``weights="relative"`` (the plants' choice, :func:`rfa_weights`) keeps the rigid-body and
    free-surface dynamics right; ``"unit"`` minimizes exactly the reported error (Frobenius
    over all terms and k).

    Fits are kept in the on-disk cache (``cache``: ``"default"``, an
    :class:`~aeroservo.aero.cache.AICCache` or None for none), sub-directory ``rfa``, under
    the hash of the GAF data (k, Q, reference length), the method and its settings, the
    weights and the package's source code: an unchanged model reuses its fits bit for bit."""
    if weights == "relative":
        w = rfa_weights(gaf.Q, floor) if floor > 0 else np.ones(gaf.Q.shape)
    elif weights == "unit":
        w = np.ones(gaf.Q.shape)
    else:
        raise ModelError(f"weights {weights!r}: expected 'relative' or 'unit'")
    constraints = Constraints(steady=True)
    store = resolve_cache(cache)
    key = None
    if store is not None:
        store = store.sub("rfa")
        key = hash_arrays("rfa", source_fingerprint(), np.asarray(gaf.k, float),
                          np.asarray(gaf.Q), float(gaf.reference_length), method,
                          constraints, w)
        hit = store.load(key, fields=RFA._ARRAYS)
        if hit is not None:
            try:
                return RFA.from_arrays(hit)
            except (ModelError, KeyError, TypeError, ValueError) as exc:
                log.warning("aeroservo: unusable cache entry %s (%s): recomputing it",
                            store.path(key), exc)
    with single_thread_blas():
        fit = method.fit(gaf.k, gaf.Q, gaf.reference_length, constraints=constraints,
                         weights=w)
    if store is not None:
        store.save(key, **fit.to_arrays())
    return fit


def half_model_aic(aircraft: Aircraft, k: Sequence[float] | None = None, cache="default",
                   progress: Callable[[int, int], None] | None = None
                   ) -> tuple[HalfModelAIC, bool, float]:
    """The half-model AICs behind every GAF of ``aircraft`` at the reduced frequencies ``k``
    (default the aircraft's), through the AIC cache: ``(aic, cache_hit, seconds)``. Fetched
    once and passed to the GAFs of both half models (``aic=`` of
    :func:`~aeroservo.aero.gaf.generalized_aero_forces`), they are not read from the cache
    (about 1 GB for the built-in UAV) once per GAF."""
    kk = aircraft.gaf.reduced_frequencies if k is None else k
    t0 = time.perf_counter()
    with single_thread_blas():
        aic, hit = cached_half_model_aic(aircraft.aero.grid(), aircraft.gaf.mach,
                                         np.asarray(kk, dtype=float),
                                         aircraft.aero.reference_length, DEFAULT_METHOD,
                                         resolve_cache(cache), progress=progress)
    return aic, hit, time.perf_counter() - t0


def aircraft_gafs(aircraft: Aircraft, *, bases: Mapping[str, ModalBasis] | None = None,
                  k: Sequence[float] | None = None, cache="default",
                  symmetries: Sequence[str] = SYMMETRIES,
                  progress: Callable[[str, int, int], None] | None = None,
                  aic: tuple[HalfModelAIC, bool, float] | None = None,
                  ) -> dict[str, GAF]:
    """GAFs of the plant bases, per half model: columns the modes and the half's kinematic
    trim controls, rows the modes and the hinge moments of the actuators moving in it.
    ``progress(symmetry, done, total)`` follows the reduced frequencies of AICs being
    computed (not called for cached ones). The AICs are fetched once for all the half models
    (:func:`half_model_aic`; ``aic``: its result, already fetched); the first GAF's
    ``info`` carries their seconds and cache hit, the others count as hits."""
    out: dict[str, GAF] = {}
    for i, sym in enumerate(symmetries):
        model = aircraft.half(sym, "free_play")
        basis = bases[sym] if bases is not None else aircraft.plant_basis(sym)
        if aic is None and aircraft.aero.half:  # not a half model: the GAF reports it
            aic = half_model_aic(aircraft, k, cache,
                                 None if progress is None else functools.partial(progress, sym))
        g = generalized_aero_forces(
            aircraft.aero, aircraft.splines, model, basis, sym, mach=aircraft.gaf.mach,
            k=aircraft.gaf.reduced_frequencies if k is None else k,
            control_columns=aircraft.trim_columns(sym),
            hinge_moment_rows=aircraft.hinge_moment_rows(sym), cache=cache,
            aic=None if aic is None else aic[0])
        if aic is not None:
            g.info["cache_hit"] = bool(aic[1]) or i > 0
            if i == 0:
                g.info["seconds"] += aic[2]
        out[sym] = g
    return out


def disconnected_set(aircraft: Aircraft, config: Configuration) -> frozenset[str]:
    """The actuators left free by a configuration (see the module notes)."""
    names = [a.name for a in aircraft.actuators]
    if isinstance(config, str):
        if config == "connected":
            return frozenset()
        if config == "disconnected":
            return frozenset(names)
        if config.endswith(" disconnected") and config[:-13] in names:
            return frozenset({config[:-13]})
        raise ModelError(f"actuator configuration {config!r}: expected 'connected', "
                         f"'disconnected' or '<actuator> disconnected' with an actuator of "
                         f"{names}")
    chosen = frozenset(config)
    unknown = sorted(chosen - set(names))
    if unknown:
        raise ModelError(f"actuator configuration: unknown actuator(s) {unknown} (actuators: "
                         f"{names})")
    return chosen


def configurations(aircraft: Aircraft) -> tuple[str, ...]:
    """The flutter study's configurations: all connected, all disconnected, and each actuator
    disconnected alone (when there is more than one)."""
    out = ["connected", "disconnected"]
    if len(aircraft.actuators) > 1:
        out += [f"{a.name} disconnected" for a in aircraft.actuators]
    return tuple(out)


@dataclass(frozen=True, eq=False)
class AircraftPlants:
    """Bases, GAFs and RFAs of both half models of an aircraft, and builders of its plants."""

    aircraft: Aircraft
    bases: dict
    gafs: dict
    rfas: dict
    k_max: float
    rfa_kind: str = "flutter"
    density: float = 1.225
    damping: float = 0.0
    node_outputs: tuple[NodeOutput, ...] = field(default=())
    #: load rows of the aircraft's load stations per half model (:mod:`aeroservo.ase.loads`)
    loads: dict = field(default_factory=dict)
    #: acceleration outputs (e.g. at the sensor nodes), appended after the plant's outputs
    accelerations: tuple[NodeOutput, ...] = field(default=())
    #: the GAFs with the load stations' rows per half model (:func:`station_load_gafs`), for
    #: the load rows of later plants built with ``reuse=`` (empty: computed when needed)
    load_gafs: dict = field(default_factory=dict)

    @property
    def load_outputs(self) -> tuple[str, ...]:
        """Names of the asymmetric plant's load outputs
        (``<station>_<quantity>_<md|sf>_<right|left>``)."""
        names = next(iter(self.loads.values())).output_names if self.loads else ()
        return tuple(f"{n}_{side}" for n in names for side in ("right", "left"))

    def _port(self, a: Actuator) -> ActuatorPort:
        half = None if a.mirrored else self.aircraft.actuator_symmetries(a)[0]
        return ActuatorPort(a.name, mirrored=a.mirrored, half=half,
                            hinge_moment=a.hinge_moment)

    def _open_half(self, symmetry: Symmetry, velocity: float) -> StateSpaceModel:
        ac = self.aircraft
        if symmetry not in self.rfas:
            raise ModelError(f"{ac.name}: no rational approximation of the {symmetry} half "
                             f"model (plants built with rfa={self.rfa_kind!r}): no state-space "
                             "plant")
        acts = ac.actuators_in(symmetry)
        return aeroelastic_plant(
            self.bases[symmetry], self.rfas[symmetry], velocity=velocity,
            density=self.density, actuators=[a.spring for a in acts],
            actuator_labels=[a.name for a in acts], control_inputs=ac.trim_columns(symmetry),
            damping=self.damping, node_outputs=self.node_outputs,
            hinge_moment_names=[a.hinge_moment for a in acts], name=f"{ac.name} {symmetry}")

    def _extras(self, symmetry: Symmetry, p: StateSpaceModel
                ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """The loads and accelerations of an open half plant (rows appended after its own
        outputs, which keep their numerics bit for bit)."""
        names, c, d = acceleration_rows(p, self.bases[symmetry], self.accelerations)
        if symmetry in self.loads:
            ln, lc, ld = load_output_rows(p, self.loads[symmetry])
            names, c, d = (*names, *ln), np.vstack([c, lc]), np.vstack([d, ld])
        return names, c, d

    def half(self, symmetry: Symmetry, velocity: float,
             actuator: Configuration = "disconnected") -> StateSpaceModel:
        """Half-model plant of Eq. (6) at ``velocity`` (m/s): inputs ``M_<actuator>`` (N m,
        half-model moments), the half's kinematic controls; outputs ``delta_a_<actuator>``
        (rad), the sensors, ``HM_<surface>``, the modal coordinates, then the accelerations
        and the loads (:mod:`aeroservo.ase.loads`)."""
        p = self._open_half(symmetry, velocity)
        extras = self._extras(symmetry, p)
        gains = self._half_gains(symmetry, actuator)
        if not gains:
            return with_rows(p, *extras)
        closed = p.feedback(gains, name=f"{p.name} {_label(actuator)}")
        return with_rows(closed, extras[0], *closed_loop_rows(p, closed, gains, *extras[1:]))

    def half_state_matrix(self, symmetry: Symmetry, velocity: float,
                          actuator: Configuration = "disconnected") -> np.ndarray:
        """The state matrix A of :meth:`half` (bit for bit), without assembling the plant's
        load and acceleration rows, which do not enter it: what the root loci need."""
        p = self._open_half(symmetry, velocity)
        gains = self._half_gains(symmetry, actuator)
        if not gains:
            return p.A
        return p.feedback(gains, name=f"{p.name} {_label(actuator)}").A

    def _half_gains(self, symmetry: Symmetry, actuator: Configuration) -> dict:
        """Feedback gains connecting the actuators of a half model not in ``actuator``'s
        disconnected set (the stiffness added to the free-play basis)."""
        ac = self.aircraft
        basis = self.bases[symmetry]
        free = disconnected_set(ac, actuator)
        gains = {}
        for a in ac.actuators_in(symmetry):
            if a.name not in free:
                dk = ac.half_factor(a) * a.k_nominal - basis.spring(a.spring).stiffness
                gains[(f"M_{a.name}", f"delta_a_{a.name}")] = -dk
        return gains

    def _asymmetric_gains(self, actuator: Configuration) -> dict:
        """Feedback gains connecting the asymmetric aircraft's actuators not in
        ``actuator``'s disconnected set (physical moments, each side)."""
        ac = self.aircraft
        free = disconnected_set(ac, actuator)
        gains = {}
        for a in ac.actuators:
            if a.name in free:
                continue
            sym = ac.actuator_symmetries(a)[0]
            soft = self.bases[sym].spring(a.spring).stiffness / ac.half_factor(a)
            for side in a.sides():
                gains[(a.signal("M", side), a.signal("delta_a", side))] = -(a.k_nominal - soft)
        return gains

    def asymmetric(self, velocity: float, actuator: Configuration = "disconnected"
                   ) -> StateSpaceModel:
        """The asymmetric aircraft plant (Eq. 9): inputs ``M_<name>_right`` /
        ``M_<name>_left`` of mirrored actuators and ``M_<name>`` of plane ones (physical
        hinge moments, N m), then the kinematic controls; outputs ``delta_a_<name>_right`` /
        ``_left`` (rad), the sensors (and ``<sensor>_left`` off the plane), the hinge
        moments and the modal coordinates, then the accelerations and the loads (right and
        left, :mod:`aeroservo.ase.loads`)."""
        ac = self.aircraft
        ports = [self._port(a) for a in ac.actuators]
        ps = self._open_half("symmetric", velocity)
        pa = self._open_half("antisymmetric", velocity)
        p = asymmetric_plant(ps, pa, actuators=ports, plane_nodes=ac.plane_nodes,
                             node_outputs=self.node_outputs, name=f"{ac.name} asymmetric")
        es, ea = self._extras("symmetric", ps), self._extras("antisymmetric", pa)
        if es[0] or ea[0]:
            # the same assembly with the extra rows, of which only those rows are kept
            loads = tuple(self.loads["symmetric"].output_names) if self.loads else ()
            px = asymmetric_plant(with_rows(ps, *es), with_rows(pa, *ea), actuators=ports,
                                  plane_nodes=ac.plane_nodes, node_outputs=self.accelerations,
                                  load_outputs=loads, name=p.name)
            keep = [i for i, o in enumerate(px.outputs) if o not in p.outputs
                    and not o.startswith(("s_xi_", "a_xi_"))]
            extras = (tuple(px.outputs[i] for i in keep), px.C[keep], px.D[keep])
        else:
            extras = ((), np.zeros((0, p.n_states)), np.zeros((0, len(p.inputs))))
        gains = self._asymmetric_gains(actuator)
        if not gains:
            return with_rows(p, *extras)
        closed = p.feedback(gains, name=f"{p.name} {_label(actuator)}")
        return with_rows(closed, extras[0], *closed_loop_rows(p, closed, gains, *extras[1:]))

    def asymmetric_state_matrix(self, velocity: float,
                                actuator: Configuration = "disconnected") -> np.ndarray:
        """The state matrix A of :meth:`asymmetric` (bit for bit), without the second
        assembly that adds the load and acceleration rows."""
        ac = self.aircraft
        p = asymmetric_plant(self._open_half("symmetric", velocity),
                             self._open_half("antisymmetric", velocity),
                             actuators=[self._port(a) for a in ac.actuators],
                             plane_nodes=ac.plane_nodes, node_outputs=self.node_outputs,
                             name=f"{ac.name} asymmetric")
        gains = self._asymmetric_gains(actuator)
        if not gains:
            return p.A
        return p.feedback(gains, name=f"{p.name} {_label(actuator)}").A

    def half_response(self, symmetry: Symmetry, velocity: float,
                      actuator: Configuration = "disconnected", *,
                      interpolation: GafInterpolation | None = None) -> FrequencyModel:
        """The half model's frequency response on the tabulated GAFs (Eq. 6 in the frequency
        domain, :func:`~aeroservo.ase.gaf_plant.gaf_plant`): the signals of :meth:`half`
        (a control input is the rotation only)."""
        ac = self.aircraft
        acts = ac.actuators_in(symmetry)
        p = gaf_plant(
            self.bases[symmetry], self.gafs[symmetry], velocity=velocity,
            density=self.density, actuators=[a.spring for a in acts],
            actuator_labels=[a.name for a in acts], control_inputs=ac.trim_columns(symmetry),
            damping=self.damping, node_outputs=self.node_outputs,
            hinge_moment_names=[a.hinge_moment for a in acts], interpolation=interpolation,
            name=f"{ac.name} {symmetry} (tabulated GAFs)")
        gains = self._half_gains(symmetry, actuator)
        if not gains:
            return p
        return p.feedback(gains, name=f"{p.name} {_label(actuator)}")

    def asymmetric_response(self, velocity: float, actuator: Configuration = "disconnected",
                            *, interpolation: GafInterpolation | None = None
                            ) -> FrequencyModel:
        """The asymmetric aircraft's frequency response on the tabulated GAFs (Eq. 9 of the
        half models' :meth:`half_response`), with the signals of :meth:`asymmetric`."""
        ac = self.aircraft
        halves = [self.half_response(s, velocity, "disconnected", interpolation=interpolation)
                  for s in SYMMETRIES]
        p = asymmetric_response(*halves, actuators=[self._port(a) for a in ac.actuators],
                                plane_nodes=ac.plane_nodes, node_outputs=self.node_outputs,
                                name=f"{ac.name} asymmetric (tabulated GAFs)")
        gains = self._asymmetric_gains(actuator)
        if not gains:
            return p
        return p.feedback(gains, name=f"{p.name} {_label(actuator)}")

    def quasi_steady(self, interpolation: GafInterpolation | None = None) -> AircraftPlants:
        """These plants with the k -> 0 limit of the interpolated GAFs as their rational
        approximation (:func:`~aeroservo.ase.gaf_plant.quasi_steady_rfa`): state-space
        plants whose steady states (:func:`~aeroservo.ase.frequency.steady_gain`) are those
        of :meth:`asymmetric_response` / :meth:`half_response`, not models of the dynamics."""
        rfas = {s: quasi_steady_rfa(g, interpolation) for s, g in self.gafs.items()}
        # the load rows are fitted on the flutter fits' lag states: not on these
        return dataclasses.replace(self, rfas=rfas, rfa_kind="quasi-steady", loads={})


def _label(config: Configuration) -> str:
    return config if isinstance(config, str) else " ".join(sorted(config)) + " disconnected"


def aircraft_plants(aircraft: Aircraft, *, rfa: RfaKind | None = "flutter",
                    k: Sequence[float] | None = None, cache="default",
                    damping: float | None = None, density: float | None = None,
                    node_outputs: Sequence[NodeOutput] | None = None,
                    reuse: AircraftPlants | None = None, loads: bool = True,
                    acceleration_components: Sequence[int] = (3,)) -> AircraftPlants:
    """GAFs, fits and plant builders of an aircraft (both half models).

    Built with single-threaded BLAS: multithreaded reductions change the last bits of the
    modes and GAFs from run to run with the machine's load, and the Minimum-State fit (an
    ill-conditioned nonlinear least-squares problem) turns such differences into visibly
    different fits; one thread makes the plants bit-for-bit reproducible.

    ``node_outputs`` default: the aircraft's sensors. ``rfa=None`` fits no approximation:
    bases and GAFs only (the p-k method on the tabulated data needs no more); such plants
    build no state-space model. ``reuse``: plants of the same aircraft and reduced
    frequencies whose bases and GAFs are taken as they are (another kind of approximation
    of the same data, without recomputing the modes and GAFs).

    ``loads``: the plants output the loads of the aircraft's load stations
    (:meth:`Aircraft.stations`) by the mode-displacement method and, with a rational
    approximation, by the summation of forces on the same lag states
    (:mod:`aeroservo.ase.loads`); the plants also output the accelerations of
    ``acceleration_components`` at the sensors' nodes
    (:func:`~aeroservo.ase.aircraft.sensor_accelerations`). Both come after the plants' other
    outputs, which keep their numerics bit for bit (the loads and accelerations are appended
    rows, closed by the actuators' feedback separately,
    :func:`~aeroservo.ase.loads.closed_loop_rows`)."""
    methods = rfa_methods(aircraft)
    if rfa is not None and rfa not in methods:
        raise ModelError(f"rfa {rfa!r}: expected one of {sorted(methods)} or None")
    kk = aircraft.gaf.reduced_frequencies if k is None else tuple(float(v) for v in k)
    if reuse is not None and (reuse.aircraft is not aircraft
                              or not all(np.array_equal(reuse.gafs[s].k, kk)
                                         for s in SYMMETRIES)):
        raise ModelError("aircraft_plants: reuse= must be plants of the same aircraft "
                         "object and reduced frequencies")
    with single_thread_blas():
        if reuse is not None:
            bases, gafs = dict(reuse.bases), dict(reuse.gafs)
            load_gafs = dict(reuse.load_gafs)
        else:
            bases = {s: aircraft.plant_basis(s) for s in SYMMETRIES}
            # the AICs once for the plants' GAFs and the load stations' GAFs
            aic = half_model_aic(aircraft, kk, cache) if aircraft.aero.half else None
            gafs = aircraft_gafs(aircraft, bases=bases, k=kk, cache=cache, aic=aic)
            load_gafs = station_load_gafs(aircraft, bases, k=kk, cache=cache,
                                          aic=None if aic is None else aic[0]) if loads else {}
        if node_outputs is None:
            node_outputs = sensor_outputs(aircraft)
        rfas = {} if rfa is None else {
            s: fit_rfa(g, methods[rfa], floor=aircraft.rfa.weight_floor, cache=cache)
            for s, g in gafs.items()}
        load_rows = aircraft_loads(aircraft, bases, rfas, k=kk, cache=cache,
                                   gafs=load_gafs) if loads else {}
    return AircraftPlants(
        aircraft=aircraft, bases=bases, gafs=gafs, rfas=rfas, k_max=float(np.max(kk)),
        rfa_kind="none" if rfa is None else rfa,
        density=aircraft.gaf.density if density is None else float(density),
        damping=aircraft.gaf.damping if damping is None else float(damping),
        node_outputs=tuple(node_outputs), loads=load_rows,
        accelerations=sensor_accelerations(aircraft, acceleration_components),
        load_gafs=load_gafs)


def station_load_gafs(aircraft: Aircraft, bases: Mapping[str, ModalBasis], *,
                      k: Sequence[float] | None = None, cache="default",
                      aic: HalfModelAIC | None = None) -> dict[str, GAF]:
    """Per half model, the GAF of ``bases[symmetry]`` with the half's kinematic trim columns
    and, as rows, the modes and the load stations' resultants (:func:`station_gaf_rows`):
    what :func:`aircraft_loads` fits on an RFA's lag states. ``aic``: the half-model AICs
    (:func:`half_model_aic`; default: fetched here, through the cache). No stations: an empty
    dict."""
    stations = aircraft.stations()
    if not stations:
        return {}
    kk = aircraft.gaf.reduced_frequencies if k is None else k
    if aic is None and aircraft.aero.half:
        aic = half_model_aic(aircraft, kk, cache)[0]
    out = {}
    for sym in SYMMETRIES:
        model = aircraft.half(sym, "free_play")
        basis = bases[sym]
        out[sym] = generalized_aero_forces(
            aircraft.aero, aircraft.splines, model, basis, sym, mach=aircraft.gaf.mach,
            k=kk, control_columns=aircraft.trim_columns(sym), cache=cache, aic=aic,
            load_rows=station_gaf_rows(stations, model, basis))
    return out


def aircraft_loads(aircraft: Aircraft, bases: Mapping[str, ModalBasis],
                   rfas: Mapping[str, RFA], *, k: Sequence[float] | None = None,
                   cache="default", gafs: Mapping[str, GAF] | None = None
                   ) -> dict[str, HalfModelLoads]:
    """Load rows of the aircraft's load stations per half model (:mod:`aeroservo.ase.loads`):
    mode-displacement rows from the bases, and, where a half model has an RFA, the
    aerodynamic load rows (the doublet-lattice nodal forces' resultants, with the GAF's
    columns: the plant's modal rows plus the residual fitted on that RFA's lag states with
    the plants' relative weights, :func:`~aeroservo.ase.loads.half_model_loads`). ``gafs``:
    the GAFs of :func:`station_load_gafs` of these bases, where already computed (the others
    are computed here). No stations: an empty dict."""
    stations = aircraft.stations()
    if not stations:
        return {}
    gafs = dict(gafs or {})
    missing = [s for s in SYMMETRIES if s in rfas and s not in gafs]
    if missing:
        gafs.update(station_load_gafs(aircraft, bases, k=k, cache=cache))
    out = {}
    for sym in SYMMETRIES:
        model = aircraft.half(sym, "free_play")
        basis = bases[sym]
        acts = [(a.name, a.spring) for a in aircraft.actuators_in(sym)]
        gaf = gafs[sym] if sym in rfas else None
        out[sym] = half_model_loads(model, basis, stations, acts, aero_gaf=gaf,
                                    rfa=rfas.get(sym), weight_floor=aircraft.rfa.weight_floor)
        if out[sym].fit_error is not None:
            log.info("%s %s: load rows of %s on the %s lag states, relative error %.3g",
                     aircraft.name, sym, [s.name for s in stations], rfas[sym].method,
                     out[sym].fit_error)
    return out
