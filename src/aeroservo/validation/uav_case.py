"""Validation case ``uav``: the example UAV's linear flutter results (Section III of the
paper), state space (RFA) against p-k, and the symmetric + antisymmetric assembly."""

from __future__ import annotations

import numpy as np

from aeroservo.validation.core import ValidationResult, register, upper_bound

#: the paper's symmetric aileron flutter with the actuator disconnected (a different vehicle
#: of the same kind: compared loosely)
PAPER_FLUTTER = {"speed": 10.7, "frequency": 3.16}
ENVELOPE = (10.0, 40.0)


def match_errors(ss_points, pk_points) -> tuple[float, float]:
    """Largest relative speed and frequency differences between each state-space flutter
    point and the p-k point nearest to it in (speed, frequency)."""
    es, ef = 0.0, 0.0
    for p in ss_points:
        if not pk_points:
            return np.inf, np.inf
        q = min(pk_points, key=lambda q: abs(q.speed - p.speed) / q.speed
                + abs(q.frequency_hz - p.frequency_hz) / max(q.frequency_hz, 1e-9))
        es = max(es, abs(p.speed - q.speed) / q.speed)
        ef = max(ef, abs(p.frequency_hz - q.frequency_hz) / max(q.frequency_hz, 1e-9))
    return es, ef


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


@register("uav", "UAV flutter: connected stable in 10-40 m/s, disconnected symmetric aileron "
                 "flutter, RFA vs p-k, asymmetric assembly")
def uav_case() -> list[ValidationResult]:
    from aeroservo._blas import single_thread_blas
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav
    from aeroservo.studies.flutter import flutter_study, pk_case

    uav = build_uav()
    plants = aircraft_plants(uav)
    with single_thread_blas():
        cases = flutter_study(plants, symmetries=("symmetric", "antisymmetric"))
        pk = {(c.symmetry, c.actuator.split()[0]): c
              for c in (pk_case(plants, s, a) for s in ("symmetric", "antisymmetric")
                        for a in ("connected", "disconnected"))}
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
    out.append(ValidationResult(
        "uav", "disconnected_symmetric_flutter_speed",
        float(first.speed) if first else float("nan"), PAPER_FLUTTER["speed"], 0.25, "m/s",
        note="the paper's vehicle: 10.7 m/s (different structure; loose tolerance)"))
    bending = plants.bases["symmetric"].frequencies[4]
    out.append(ValidationResult(
        "uav", "disconnected_symmetric_flutter_frequency",
        float(first.frequency_hz) if first else float("nan"), float(bending), 0.25, "Hz",
        note=f"reference: the first wing-bending frequency {bending:.3f} Hz (paper: 3.16 Hz "
             "near its 3.82 Hz bending)"))
    es, ef = 0.0, 0.0
    for c in cases:
        s, f = match_errors([p for p in c.points if p.kind == "flutter"],
                            [p for p in pk[(c.symmetry, c.actuator)].points
                             if p.kind == "flutter"])
        es, ef = max(es, s), max(ef, f)
    out.append(upper_bound("uav", "uav_rfa_vs_pk_speed_error", es, 0.01, "relative"))
    out.append(upper_bound("uav", "uav_rfa_vs_pk_frequency_error", ef, 0.02, "relative"))
    out.append(upper_bound("uav", "asymmetric_union_error", union, 1e-9, "relative"))
    return out
