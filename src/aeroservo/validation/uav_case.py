"""Validation case ``uav``: the example UAV's linear flutter results (Section III of the
paper), state space (RFA) against p-k root by root, and the symmetric + antisymmetric
assembly.

The state-space onsets are compared with the p-k onsets of the same mode
(:func:`aeroservo.analysis.comparison.compare_flutter`: roots paired by frequency and modal
vector at the state-space onset speed), not with the p-k onset nearest in speed."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from aeroservo.validation.core import ValidationResult, register, upper_bound

#: the paper's symmetric aileron flutter with the actuator disconnected (a different vehicle
#: of the same kind, Section III: 10.7 m/s at 3.16 Hz, near its 3.82 Hz wing bending)
PAPER_FLUTTER = {"speed": 10.7, "frequency": 3.16}
#: tolerance against the paper's vehicle (measured 4.6 % in speed, 5.1 % in frequency; the
#: structures differ, so agreement closer than this is not expected)
PAPER_TOLERANCE = 0.15
ENVELOPE = (10.0, 40.0)
#: bounds on the agreement of state space and p-k, root by root (measured on the built-in
#: mesh: speed 0.37 %, frequency 0.55 %, damping ratio 0.0022)
BOUND_SPEED = 0.01
BOUND_FREQUENCY = 0.02
BOUND_DAMPING = 0.005


def asymmetric_union_error(plants, speeds=(10.0, 25.0, 40.0)) -> float:
    """max over roots of the distance from each half-model root to the asymmetric plant's
    roots, relative to the largest root."""
    err = 0.0
    for v in speeds:
        for act in ("connected", "disconnected"):
            ev = np.linalg.eigvals(plants.asymmetric(v, act).A)
            union = np.concatenate([np.linalg.eigvals(plants.half(s, v, act).A)
                                    for s in ("symmetric", "antisymmetric")])
            scale = np.abs(union).max()
            err = max(err, max(float(np.min(np.abs(ev - lam))) for lam in union) / scale)
    return err


def root_by_root(plants, cases, pk_cases) -> list:
    """Each state-space flutter onset of ``cases`` beside the p-k onset of its own mode
    (:func:`~aeroservo.analysis.comparison.compare_flutter`); ``pk_cases`` by (symmetry,
    actuator)."""
    from aeroservo.analysis.comparison import compare_flutter

    out = []
    for c in cases:
        pk = pk_cases[(c.symmetry, c.actuator)]
        plant0 = plants.half(c.symmetry, 10.0, c.actuator)
        n = plants.bases[c.symmetry].n_modes
        rows = [plant0.states.index(f"xi_{i + 1}") for i in range(n)]

        def eig(v: float, c=c):
            return scipy.linalg.eig(plants.half(c.symmetry, v, c.actuator).A)

        out += [(c, x) for x in compare_flutter(c.points, eig, pk.locus, pk.points,
                                                modal_rows=rows)]
    return out


def _describe(c, x) -> str:
    p = x.state_space
    where = f"{c.symmetry} {c.actuator} {p.speed:.2f} m/s {p.frequency_hz:.3f} Hz"
    return f"{where} (p-k mode {x.mode + 1}, MAC {x.pair.mac:.3f})"


@register("uav", "UAV flutter: connected stable in 10-40 m/s, disconnected symmetric aileron "
                 "flutter, RFA vs p-k root by root, asymmetric assembly")
def uav_case() -> list[ValidationResult]:
    from aeroservo._blas import single_thread_blas
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav
    from aeroservo.studies.flutter import flutter_study, pk_case

    uav = build_uav()
    plants = aircraft_plants(uav)
    with single_thread_blas():
        cases = flutter_study(plants, symmetries=("symmetric", "antisymmetric"))
        # the root-by-root comparison re-solves the p-k problem at the paired speeds: it
        # needs each locus's solver, which a case from the on-disk cache does not keep
        pk = {(c.symmetry, c.actuator): pk_case(plants, c.symmetry, c.actuator, cache=None)
              for c in cases}
        compared = root_by_root(plants, cases, pk)
        union = asymmetric_union_error(plants)
    out: list[ValidationResult] = []
    lo, hi = ENVELOPE
    connected_in = [p for c in cases if c.actuator == "connected" for p in c.points
                    if p.kind == "flutter" and lo <= p.speed <= hi]
    out.append(upper_bound("uav", "connected_flutter_points_in_envelope", len(connected_in), 0,
                           "count", note="actuator connected: no flutter in 10-40 m/s"))
    sym_disc = next(c for c in cases if (c.symmetry, c.actuator) == ("symmetric",
                                                                    "disconnected"))
    inside = [p for p in sym_disc.points if p.kind == "flutter" and lo <= p.speed <= hi]
    first = inside[0] if inside else None
    bending = plants.bases["symmetric"].frequencies[4]
    out.append(ValidationResult(
        "uav", "disconnected_symmetric_flutter_speed",
        float(first.speed) if first else math.nan, PAPER_FLUTTER["speed"], PAPER_TOLERANCE,
        "m/s", note="the paper's vehicle, Section III: 10.7 m/s (a different structure)"))
    out.append(ValidationResult(
        "uav", "disconnected_symmetric_flutter_frequency",
        float(first.frequency_hz) if first else math.nan, PAPER_FLUTTER["frequency"],
        PAPER_TOLERANCE, "Hz",
        note=f"the paper's vehicle: 3.16 Hz near its 3.82 Hz wing bending (here "
             f"{bending:.3f} Hz)"))

    with_pk = [(c, x) for c, x in compared if x.pk is not None]
    without = [(c, x) for c, x in compared if x.pk is None]
    worst_s = max(with_pk, key=lambda cx: cx[1].speed_error, default=None)
    worst_f = max(compared, key=lambda cx: cx[1].frequency_error, default=None)
    worst_d = max(compared, key=lambda cx: abs(cx[1].pair.damping_difference), default=None)
    out.append(upper_bound(
        "uav", "uav_rfa_vs_pk_speed_error",
        worst_s[1].speed_error if worst_s else math.nan, BOUND_SPEED, "relative",
        note="|V_ss - V_pk| / V_pk of each state-space onset and the p-k onset of the same "
             "mode (paired by frequency and modal vector); largest: "
             + (_describe(*worst_s) if worst_s else "none")))
    out.append(upper_bound(
        "uav", "uav_rfa_vs_pk_frequency_error",
        worst_f[1].frequency_error if worst_f else math.nan, BOUND_FREQUENCY, "relative",
        note="frequency of each state-space onset root against the p-k root of the same "
             "mode at that speed; largest: " + (_describe(*worst_f) if worst_f else "none")))
    out.append(upper_bound(
        "uav", "uav_rfa_vs_pk_damping_difference",
        abs(worst_d[1].pair.damping_difference) if worst_d else math.nan, BOUND_DAMPING,
        "damping ratio",
        note="|zeta_ss - zeta_pk| of the paired roots at each state-space onset speed; "
             "largest: " + (_describe(*worst_d) if worst_d else "none")))
    notes = "; ".join(
        f"{_describe(c, x)}: p-k damping ratio {-x.pair.pk.real / abs(x.pair.pk):.4f} "
        f"there, the mode has no stable-to-unstable crossing in the p-k sweep"
        for c, x in without)
    out.append(upper_bound(
        "uav", "uav_rfa_vs_pk_onsets_without_pk_onset", len(without), 0, "count",
        note=notes or "every state-space onset has a p-k onset of the same mode"))
    out.append(upper_bound("uav", "asymmetric_union_error", union, 1e-9, "relative"))
    return out
