"""Doublet-lattice mesh convergence of an aircraft's GAFs and of one of its aeroelastic roots.

A mesh family is made by scaling every macro-panel's chordwise and spanwise box counts by a
factor (:func:`refined_aero`; a control surface's hinge line and span edges stay on box edges).
For each mesh the study (:func:`mesh_study`) computes the GAFs of both half models (the
structure, hence the modal basis, is the same for every mesh, so the matrices compare term by
term), fits the rational approximation the flutter study uses, and follows one root of one
configuration through the speeds twice:

* on the state-space plant (Eq. 6 with the RFA of Eq. 7; :func:`track_state_space_root`),
  seeded by its reduced frequency at the first speed;
* by a p-k iteration on the tabulated GAFs (:func:`track_pk_root`, no rational
  approximation), started at every speed from the state-space root: the eigenvalue ``p`` of
  :math:`[p^2 M_{hh} + p B_{hh} + K_{hh} - q\\,Q_{hh}(ik)]` nearest to it, with
  :math:`k = \\mathrm{Im}(p) L / V` iterated to a fixed point (Hassig's p-k method; Q
  interpolated in k by a cubic spline per term).

Each gives the growth rate (Re p, 1/s) at a reference speed and the crossing speed (the
highest speed at which the growth rate falls through 0, bisected). Over the mesh family these
are extrapolated to zero box size by a fit of :math:`f(h) = f_0 + C h^p` (Richardson
extrapolation with the order ``p`` fitted rather than assumed: the hinge-line pressure
singularity of a control surface makes hinge moments converge slower than the first order of
the lattice's lift; :func:`extrapolate`).

Reference: the doublet-lattice convergence rule dx <= 0.08 V / f (MSC Nastran Aeroelastic
Analysis User's Guide); L. F. Richardson, "The deferred approach to the limit", Phil. Trans.
R. Soc. A 226 (1927) 299-349; H. J. Hassig, "An approximate true damping solution of the
flutter equation by determinant iteration", J. Aircraft 8(11) 1971.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.interpolate
import scipy.optimize

from aeroservo._blas import single_thread_blas
from aeroservo.aero.geometry import AeroModel, MacroPanel
from aeroservo.ase.aircraft import Aircraft
from aeroservo.ase.plants import AircraftPlants, Configuration, disconnected_set
from aeroservo.errors import ExtrapolationWarning, ModelError, SolverError

__all__ = [
    "Extrapolation",
    "MeshResult",
    "TrackedRoot",
    "extrapolate",
    "gaf_difference",
    "mesh_study",
    "refined_aero",
    "track_pk_root",
    "track_state_space_root",
]

#: p-k fixed point: stop when k changes by less than this (absolute)
PK_K_TOL = 1e-10
PK_MAX_ITER = 100


def _divisions(n0: int, scale: float, edges: Sequence[float], where: str) -> int:
    """The count nearest ``scale * n0`` (at least 1) that puts every fraction of ``edges`` on
    a division edge (ties to the larger count)."""
    target = scale * n0
    best = None
    for n in range(1, 4 * max(1, math.ceil(target)) + 8):
        if all(abs(e * n - round(e * n)) <= 1e-9 for e in edges):
            key = (abs(n - target), -n)
            if best is None or key < best[0]:
                best = (key, n)
    if best is None:
        raise ModelError(f"{where}: no division count puts the edges {list(edges)} on box "
                         "edges")
    return best[1]


def _uniform(fractions: Sequence[float], where: str) -> int:
    f = np.asarray(fractions, dtype=float)
    n = f.size - 1
    if np.abs(f - np.linspace(0.0, 1.0, n + 1)).max() > 1e-9:
        raise ModelError(f"{where}: mesh refinement needs equal divisions, got {tuple(f)}")
    return n


def refined_aero(aero: AeroModel, scale: float, span_scale: float | None = None) -> AeroModel:
    """``aero`` with every macro-panel's chordwise box count multiplied by ``scale`` (> 0) and
    its spanwise count by ``span_scale`` (default ``scale``), each rounded to the nearest
    count that keeps the hinge line (``chord_start`` of a hinged control surface) and the span
    edges of every control surface on box edges. The panels must have equal divisions."""
    s = float(scale)
    if not (math.isfinite(s) and s > 0.0):
        raise ModelError(f"scale: expected a positive number, got {scale!r}")
    t = s if span_scale is None else float(span_scale)
    if not (math.isfinite(t) and t > 0.0):
        raise ModelError(f"span_scale: expected a positive number, got {span_scale!r}")
    panels: list[MacroPanel] = []
    for p in aero.panels:
        where = f"panel {p.name!r}"
        ctrl = [c for c in aero.controls if c.panel == p.name]
        chord_edges = [c.chord_start for c in ctrl if c.chord_start > 0.0]
        span_edges = [e for c in ctrl for e in c.span_range]
        nc = _divisions(_uniform(p.chord_divisions, f"{where} chord_divisions"), s,
                        chord_edges, f"{where} chord_divisions")
        ns = _divisions(_uniform(p.span_divisions, f"{where} span_divisions"), t, span_edges,
                        f"{where} span_divisions")
        panels.append(dataclasses.replace(p, chord_divisions=nc, span_divisions=ns))
    return dataclasses.replace(aero, panels=tuple(panels))


# ---------------------------------------------------------------------------------------------
# one root through the speeds
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrackedRoot:
    """One root followed through the speeds.

    Attributes
    ----------
    speeds : m/s.
    roots : the root at each speed (1/s; Im > 0).
    reference_length : L of the reduced frequency (m).
    crossings : speeds (m/s) at which the growth rate changes sign, bisected, with the
        direction (+1: becomes unstable with rising speed, -1: becomes stable).
    """

    speeds: np.ndarray
    roots: np.ndarray
    reference_length: float
    crossings: tuple[tuple[float, int], ...] = ()

    @property
    def growth_rate(self) -> np.ndarray:
        """Re of the root, 1/s."""
        return self.roots.real

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.roots.imag / (2.0 * math.pi)

    @property
    def reduced_frequency(self) -> np.ndarray:
        return self.roots.imag * self.reference_length / self.speeds

    def growth_at(self, speed: float) -> float:
        """Growth rate at ``speed`` (m/s), linear between the tracked speeds."""
        v = float(speed)
        if not self.speeds[0] <= v <= self.speeds[-1]:
            raise ModelError(f"speed {v} m/s: outside the tracked range "
                             f"{self.speeds[0]}-{self.speeds[-1]} m/s")
        return float(np.interp(v, self.speeds, self.growth_rate))

    @property
    def stabilizes_at(self) -> float | None:
        """The highest speed at which the root becomes stable with rising speed (the upper
        end of its unstable range), None if it never does."""
        down = [v for v, d in self.crossings if d < 0]
        return max(down) if down else None

    @property
    def unstable_at_first_speed(self) -> bool:
        return bool(self.growth_rate[0] > 0.0)


def _nearest(values: np.ndarray, target: complex) -> complex:
    up = values[values.imag > 0.0]
    if up.size == 0:
        raise SolverError("root tracking: no oscillatory root left")
    return complex(up[np.argmin(np.abs(up - target))])


def _crossings(speeds: np.ndarray, roots: np.ndarray,
               root_at: Callable[[float, complex], complex]) -> tuple[tuple[float, int], ...]:
    out = []
    g = roots.real
    for i in range(len(speeds) - 1):
        if g[i] == 0.0 or g[i] * g[i + 1] < 0.0:
            a, b = float(speeds[i]), float(speeds[i + 1])
            ra = complex(roots[i])

            def f(v: float, a: float = a, ra: complex = ra) -> float:
                return root_at(v, ra).real if v != a else ra.real

            try:
                v = scipy.optimize.brentq(f, a, b, xtol=1e-6)
            except ValueError:
                v = a - g[i] * (b - a) / (g[i + 1] - g[i])
            out.append((float(v), 1 if g[i + 1] > g[i] else -1))
    return tuple(out)


def track_state_space_root(plants: AircraftPlants, symmetry: str, actuator: Configuration,
                           speeds: Sequence[float], seed_reduced_frequency: float
                           ) -> TrackedRoot:
    """Follow one root of the half-model plant ``plants.half(symmetry, V, actuator)`` through
    ``speeds`` (m/s, increasing): at the first speed the root whose reduced eigenvalue
    :math:`\\lambda L / V` is nearest to :math:`i\\,k_0` (``seed_reduced_frequency``), then at
    each speed the root nearest to the linear extrapolation of the previous two."""
    v = np.asarray(speeds, dtype=float)
    if v.ndim != 1 or v.size < 2 or np.any(np.diff(v) <= 0) or v[0] <= 0:
        raise ModelError("speeds: expected at least 2 positive, increasing speeds (m/s)")
    k0 = float(seed_reduced_frequency)
    if not (math.isfinite(k0) and k0 > 0):
        raise ModelError(f"seed_reduced_frequency: expected a positive number, got {k0!r}")
    disconnected_set(plants.aircraft, actuator)
    L = plants.aircraft.reference_length

    def eig(speed: float) -> np.ndarray:
        return np.linalg.eigvals(plants.half_state_matrix(symmetry, speed, actuator))

    def root_at(speed: float, guess: complex) -> complex:
        return _nearest(eig(speed), guess)

    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        ev = eig(float(v[0]))
        scaled = ev * L / v[0]
        up = ev.imag > 0
        first = complex(ev[up][np.argmin(np.abs(scaled[up] - 1j * k0))])
        roots = [first]
        for i in range(1, v.size):
            guess = roots[-1] if i < 2 else roots[-1] + (roots[-1] - roots[-2]) * (
                (v[i] - v[i - 1]) / (v[i - 1] - v[i - 2]))
            roots.append(root_at(float(v[i]), guess))
        r = np.array(roots)
        cross = _crossings(v, r, root_at)
    return TrackedRoot(v, r, L, cross)


def track_pk_root(plants: AircraftPlants, symmetry: str, actuator: Configuration,
                  start: TrackedRoot) -> TrackedRoot:
    """The p-k counterpart of a tracked state-space root (module notes): at each speed of
    ``start`` the p-k iteration on the tabulated GAFs of ``plants`` (no rational
    approximation) from that speed's state-space root. Structural matrices as
    :func:`~aeroservo.studies.flutter.pk_case` builds them (the connected actuators'
    stiffness added, modal damping ``plants.damping``)."""
    ac = plants.aircraft
    basis, gaf = plants.bases[symmetry], plants.gafs[symmetry]
    n = basis.n_modes
    m = np.array(basis.Mhh, dtype=float)
    k = np.array(basis.Khh, dtype=float)
    free = disconnected_set(ac, actuator)
    for a in ac.actuators_in(symmetry):
        if a.name not in free:
            s = basis.spring(a.spring)
            k = k + (ac.half_factor(a) * a.k_nominal - s.stiffness) * np.outer(s.row, s.row)
    omega = np.sqrt(np.clip(np.diag(k) / np.diag(m), 0.0, None))
    b = np.diag(2.0 * plants.damping * omega * np.diag(m))
    spline = scipy.interpolate.CubicSpline(gaf.k, gaf.Q[:, :n, :n], axis=0)
    L = gaf.reference_length
    k_max = float(gaf.k[-1])
    minv = np.linalg.inv(m)

    def root_at(speed: float, guess: complex) -> complex:
        q = 0.5 * plants.density * speed * speed
        p = guess
        kk = abs(p.imag) * L / speed
        for _ in range(PK_MAX_ITER):
            qk = spline(min(kk, k_max))
            a = np.block([[np.zeros((n, n)), np.eye(n)],
                          [-minv @ (k - q * qk), -minv @ b]])
            p = _nearest(np.linalg.eigvals(a), p)
            k_new = abs(p.imag) * L / speed
            if abs(k_new - kk) < PK_K_TOL:
                return p
            kk = k_new
        raise SolverError(f"p-k at {speed} m/s: no convergence from {guess:.6g} 1/s")

    with single_thread_blas():
        r = np.array([root_at(float(v), complex(g)) for v, g in zip(start.speeds, start.roots,
                                                                     strict=True)])
        guesses = dict(zip(start.speeds.tolist(), start.roots.tolist(), strict=True))

        def root_near(speed: float, guess: complex) -> complex:
            near = min(guesses, key=lambda s: abs(s - speed))
            return root_at(speed, complex(guesses[near]))

        cross = _crossings(start.speeds, r, root_near)
    return TrackedRoot(start.speeds, r, L, cross)


# ---------------------------------------------------------------------------------------------
# extrapolation to zero box size
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Extrapolation:
    """:math:`f(h) = f_0 + C h^p` fitted to values on a mesh family (:func:`extrapolate`).

    Attributes
    ----------
    value : f_0, the extrapolated (converged) value.
    order : p.
    coefficient : C.
    residual : RMS of the fit's residuals over the meshes used.
    n_meshes : meshes used (the finest ones).
    """

    value: float
    order: float
    coefficient: float
    residual: float
    n_meshes: int

    def at(self, h: float) -> float:
        return self.value + self.coefficient * h ** self.order


def extrapolate(h: Sequence[float], values: Sequence[float], *, n_finest: int | None = None,
                order_bounds: tuple[float, float] = (0.25, 4.0)) -> Extrapolation:
    """Richardson extrapolation of ``values`` on box sizes ``h`` to h = 0 with a fitted order:
    least squares of :math:`f_0 + C h^p` over the ``n_finest`` finest meshes (default all, at
    least 3), p within ``order_bounds``. With three meshes this is the classical
    three-grid Richardson estimate (exact through the points when p is within bounds)."""
    hh = np.asarray(h, dtype=float)
    ff = np.asarray(values, dtype=float)
    if hh.shape != ff.shape or hh.ndim != 1 or not (np.all(np.isfinite(hh))
                                                    and np.all(np.isfinite(ff))):
        raise ModelError("extrapolate: expected finite box sizes and values of equal length")
    if np.any(hh <= 0) or np.unique(hh).size != hh.size:
        raise ModelError("extrapolate: box sizes must be positive and distinct")
    order = np.argsort(hh)
    n = hh.size if n_finest is None else int(n_finest)
    if n < 3 or n > hh.size:
        raise ModelError(f"extrapolate: need 3 to {hh.size} meshes, got n_finest = {n}")
    hh, ff = hh[order][:n], ff[order][:n]
    lo, hi = (float(x) for x in order_bounds)

    def linear(p: float) -> tuple[np.ndarray, float]:
        a = np.column_stack([np.ones_like(hh), hh ** p])
        coef, *_ = np.linalg.lstsq(a, ff, rcond=None)
        res = ff - a @ coef
        return coef, float(res @ res)

    ps = np.linspace(lo, hi, 376)
    costs = [linear(p)[1] for p in ps]
    i = int(np.argmin(costs))
    a_, b_ = ps[max(i - 1, 0)], ps[min(i + 1, ps.size - 1)]
    if b_ > a_:
        p = float(scipy.optimize.minimize_scalar(lambda p: linear(p)[1], bounds=(a_, b_),
                                                 method="bounded",
                                                 options={"xatol": 1e-10}).x)
    else:
        p = float(ps[i])
    coef, cost = linear(p)
    return Extrapolation(float(coef[0]), p, float(coef[1]), math.sqrt(cost / n), n)


def gaf_difference(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Relative difference per reduced frequency, :math:`\\|Q - Q_{ref}\\|_F /
    \\|Q_{ref}\\|_F` (Frobenius over rows and columns; arrays ``n_k x rows x cols``)."""
    q, q_ref = np.asarray(q), np.asarray(q_ref)
    if q.shape != q_ref.shape:
        raise ModelError(f"gaf_difference: shapes {q.shape} and {q_ref.shape} differ")
    num = np.linalg.norm((q - q_ref).reshape(q.shape[0], -1), axis=1)
    den = np.linalg.norm(q_ref.reshape(q.shape[0], -1), axis=1)
    return num / np.where(den > 0, den, 1.0)


# ---------------------------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class MeshResult:
    """One mesh of :func:`mesh_study`.

    Attributes
    ----------
    scale, span_scale : the chordwise and spanwise refinement factors of
        :func:`refined_aero`.
    box_size : chordwise box length of the reference panel (m): the h of the extrapolation.
    boxes : total number of boxes.
    divisions : (panel name, chordwise, spanwise) box counts.
    state_space, pk : the tracked root on the state-space plant and by p-k.
    plants : the plants (bases, GAFs, RFAs) of this mesh.
    """

    scale: float
    span_scale: float
    box_size: float
    boxes: int
    divisions: tuple[tuple[str, int, int], ...]
    state_space: TrackedRoot
    pk: TrackedRoot
    plants: AircraftPlants = field(repr=False)


def mesh_study(aircraft: Aircraft, scales: Sequence[float], *, symmetry: str,
               actuator: Configuration, speeds: Sequence[float],
               seed_reduced_frequency: float, span_scales: Sequence[float] | None = None,
               reference_panel: str | None = None,
               plants_factory: Callable[[Aircraft], AircraftPlants] | None = None,
               progress: Callable[[str], None] | None = None) -> list[MeshResult]:
    """The mesh family ``scales`` of ``aircraft`` (:func:`refined_aero`; 1 is the aircraft's
    own mesh) with one root tracked on each (module notes); ``span_scales`` (default
    ``scales``) are the spanwise factors, mesh by mesh. ``reference_panel`` (default the
    first panel) gives the chordwise box size h; ``plants_factory`` builds the plants (default
    :func:`~aeroservo.ase.plants.aircraft_plants` with the flutter study's RFA)."""
    from aeroservo.ase.plants import aircraft_plants

    if len(scales) < 1:
        raise ModelError("scales: expected at least one refinement factor")
    factory = plants_factory or aircraft_plants
    names = [p.name for p in aircraft.aero.panels]
    ref = names[0] if reference_panel is None else reference_panel
    if ref not in names:
        raise ModelError(f"reference_panel {ref!r}: not a panel of the aircraft ({names})")
    spans = list(scales) if span_scales is None else list(span_scales)
    if len(spans) != len(scales):
        raise ModelError(f"span_scales: expected {len(scales)} factors (one per mesh), got "
                         f"{len(spans)}")
    out = []
    for s, t in zip(scales, spans, strict=True):
        aero = refined_aero(aircraft.aero, s, t)
        ac = dataclasses.replace(aircraft, aero=aero)
        panel = next(p for p in aero.panels if p.name == ref)
        divs = tuple((p.name, len(p.chord_divisions) - 1, len(p.span_divisions) - 1)
                     for p in aero.panels)
        boxes = sum(c * n for _, c, n in divs)
        if progress is not None:
            progress(f"mesh x{s:.4g} chordwise, x{t:.4g} spanwise ({boxes} boxes): GAFs, fits "
                     "and the root")
        plants = factory(ac)
        ss = track_state_space_root(plants, symmetry, actuator, speeds, seed_reduced_frequency)
        pk = track_pk_root(plants, symmetry, actuator, ss)
        h = 0.5 * (panel.root_chord + panel.tip_chord) / (len(panel.chord_divisions) - 1)
        out.append(MeshResult(scale=float(s), span_scale=float(t), box_size=float(h),
                              boxes=boxes, divisions=divs, state_space=ss, pk=pk,
                              plants=plants))
    return out
