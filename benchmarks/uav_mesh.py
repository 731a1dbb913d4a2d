"""Benchmark: doublet-lattice mesh convergence of the example UAV's slow antisymmetric
free-aileron root (actuator disconnected) and of its GAFs.

Five meshes, 2/3 to 2 times the box counts of the base mesh in each direction
(:func:`aeroservo.studies.mesh.refined_aero`; the base is the 12 / 7 / 8-box mesh the study
started from, :data:`BASE_CHORD_BOXES`, with the built-in spanwise strips; the built-in mesh
chosen from the study is its chordwise factor 3, 36 / 21 / 24), each with its GAFs, the flutter
study's rational approximation and the root followed over 5-40 m/s on the state-space plant and
by p-k on the tabulated GAFs (:func:`aeroservo.studies.mesh.mesh_study`). Printed per mesh: the
wing's chordwise box size h, the growth rate at 8 and 25 m/s, the speed above which the root is
stable (crossing), the GAFs' difference from the finest mesh; then the values extrapolated to h
= 0 (:func:`aeroservo.studies.mesh.extrapolate`, order fitted, the finest three and four
meshes) and the effect of the fit's low-k weighting (weight floor of
:func:`aeroservo.ase.plants.rfa_weights`, 0 = unit weights) on the state-space root. The
baseline timed in the same run is the p-k tracking of the same root on the tabulated GAFs,
against the state-space tracking.

    python benchmarks/uav_mesh.py [--json] [--scales 0.6667 1 1.3333 1.6667 2]

The first run computes the AICs of the finer meshes (several minutes on two cores); they are
cached (~/.cache/aeroservo) for the next runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from fractions import Fraction

import numpy as np

from aeroservo.ase.plants import fit_rfa, rfa_methods
from aeroservo.models import build_uav
from aeroservo.models.uav import UAVParameters
from aeroservo.models.uav_aero import uav_aero_model
from aeroservo.studies.mesh import (
    extrapolate,
    gaf_difference,
    mesh_study,
    track_pk_root,
    track_state_space_root,
)

#: chordwise boxes (wing, horizontal tail, fin) of the mesh the factors refine
BASE_CHORD_BOXES = {"wing": 12, "horizontal tail": 7, "vertical tail": 8}
SCALES = (Fraction(2, 3), Fraction(1), Fraction(4, 3), Fraction(5, 3), Fraction(2))
#: mesh families: (chordwise factors, spanwise factors)
FAMILIES = {
    "both": (SCALES, SCALES),
    "chordwise": ((Fraction(2, 3), Fraction(1), Fraction(4, 3), Fraction(2), Fraction(3),
                   Fraction(4)), (Fraction(1),) * 6),
    "spanwise": ((Fraction(1),) * 4, (Fraction(2, 3), Fraction(1), Fraction(4, 3),
                                      Fraction(2))),
}
SPEEDS = np.arange(5.0, 40.0 + 1e-9, 1.0)
SEED_K = 0.22  # the root's reduced frequency at 5 m/s (k = omega b / V, b = 0.3 m)
SYMMETRY, ACTUATOR = "antisymmetric", "disconnected"
REFERENCE_SPEEDS = (8.0, 25.0)
FLOORS = (0.0, 0.05, 0.2, 0.5)


def _root_row(r) -> dict:
    return {"growth_8": r.growth_at(8.0), "growth_25": r.growth_at(25.0),
            "frequency_hz_8": float(np.interp(8.0, r.speeds, r.frequency_hz)),
            "frequency_hz_25": float(np.interp(25.0, r.speeds, r.frequency_hz)),
            "reduced_frequency_8": float(np.interp(8.0, r.speeds, r.reduced_frequency)),
            "max_growth": float(r.growth_rate.max()),
            "unstable_from_first_speed": r.unstable_at_first_speed,
            "crossing": r.stabilizes_at,
            "crossings": [list(c) for c in r.crossings]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--family", choices=sorted(FAMILIES), default="both",
                    help="refine both directions (default: 2/3 to 2 x), the chordwise box "
                         "counts only (2/3 to 4 x) or the spanwise ones only (2/3 to 2 x)")
    ap.add_argument("--scales", type=float, nargs="+", default=None,
                    help="refinement factors of both directions (overrides --family)")
    args = ap.parse_args()
    if args.scales is not None:
        if any(not s > 0 for s in args.scales):
            ap.error("--scales: expected positive factors")
        chord = span = tuple(args.scales)
    else:
        chord, span = FAMILIES[args.family]
    ac = dataclasses.replace(build_uav(), aero=uav_aero_model(UAVParameters(), BASE_CHORD_BOXES))
    t0 = time.perf_counter()
    meshes = mesh_study(ac, [float(s) for s in chord], symmetry=SYMMETRY, actuator=ACTUATOR,
                        speeds=SPEEDS, seed_reduced_frequency=SEED_K,
                        span_scales=[float(s) for s in span], reference_panel="wing inboard",
                        progress=lambda m: print(m, file=sys.stderr, flush=True))
    t_study = time.perf_counter() - t0
    finest = max(meshes, key=lambda m: m.boxes)
    rows = []
    for m in meshes:
        t1 = time.perf_counter()
        track_state_space_root(m.plants, SYMMETRY, ACTUATOR, SPEEDS, SEED_K)
        t_ss = time.perf_counter() - t1
        t1 = time.perf_counter()
        track_pk_root(m.plants, SYMMETRY, ACTUATOR, m.state_space)
        t_pk = time.perf_counter() - t1
        gaf = {s: gaf_difference(m.plants.gafs[s].Q, finest.plants.gafs[s].Q)
               for s in ("symmetric", "antisymmetric")}
        k = m.plants.gafs["antisymmetric"].k
        rows.append({
            "scale": m.scale, "span_scale": m.span_scale, "box_size": m.box_size,
            "boxes": m.boxes,
            "divisions": [list(d) for d in m.divisions],
            "state_space": _root_row(m.state_space), "pk": _root_row(m.pk),
            "gaf_difference_from_finest": {
                s: {"max": float(d.max()), "k0": float(d[0]),
                    "k0p2": float(d[int(np.argmin(np.abs(k - 0.2)))])}
                for s, d in gaf.items()},
            "state_space_tracking_s": t_ss, "baseline_pk_tracking_s": t_pk,
            "ratio": t_ss / t_pk if t_pk > 0 else None,
        })
    # the box size of the extrapolation: the refined direction's (chordwise unless only the
    # spanwise counts change)
    spanwise_only = len({r["scale"] for r in rows}) == 1
    extrap = {}
    for label in ("state_space", "pk"):
        for q in ("growth_8", "growth_25", "crossing"):
            have = [(r["box_size"] / (r["span_scale"] if spanwise_only else 1.0), r[label][q])
                    for r in rows if r[label][q] is not None]
            if len(have) < 3:
                extrap[f"{label}_{q}"] = None
                continue
            h, vals = zip(*have, strict=True)
            e = {}
            for n in (3, 4):
                if n <= len(vals):
                    x = extrapolate(h, vals, n_finest=n)
                    e[f"finest_{n}"] = {"value": x.value, "order": x.order,
                                        "order_at_bound": x.order <= 0.25 + 1e-6
                                        or x.order >= 4.0 - 1e-6,
                                        "residual": x.residual}
            extrap[f"{label}_{q}"] = e
    weighting = []
    method = rfa_methods(ac)["flutter"]
    for m in meshes:
        if m is not finest and not (m.scale == 1.0 and m.span_scale == 1.0):
            continue
        for floor in FLOORS:
            rfas = {s: fit_rfa(g, method, floor=floor) for s, g in m.plants.gafs.items()}
            p = dataclasses.replace(m.plants, rfas=rfas)
            r = track_state_space_root(p, SYMMETRY, ACTUATOR, SPEEDS, SEED_K)
            err = rfas[SYMMETRY].error_report(m.plants.gafs[SYMMETRY].Q,
                                              m.plants.gafs[SYMMETRY].k).relative_error
            weighting.append({"scale": m.scale, "span_scale": m.span_scale,
                              "weight_floor": floor, "fit_error": err,
                              **_root_row(r)})
    doc = {"cases": [{"name": f"uav_mesh_slow_antisymmetric_root_{args.family}",
                      "family": "scales" if args.scales is not None else args.family,
                      "symmetry": SYMMETRY,
                      "actuator": ACTUATOR, "seed_reduced_frequency": SEED_K,
                      "speeds": [float(SPEEDS[0]), float(SPEEDS[-1])],
                      "meshes": rows, "extrapolated": extrap, "rfa_weighting": weighting,
                      "study_s": t_study}]}
    if args.json:
        print(json.dumps(doc, indent=1))
        return
    print("chord span  h (m)   boxes | state space: g(8)  g(25) 1/s, stable above m/s | "
          "p-k: g(8)  g(25), stable above | GAF diff. to finest (antisym. max)")
    for r in rows:
        ss, pk = r["state_space"], r["pk"]
        nan = float("nan")
        print(f"{r['scale']:5.3f} {r['span_scale']:5.3f} {r['box_size']:.4f} {r['boxes']:6d} | "
              f"{ss['growth_8']:+.4f} {ss['growth_25']:+.4f} {ss['crossing'] or nan:6.2f} | "
              f"{pk['growth_8']:+.4f} {pk['growth_25']:+.4f} {pk['crossing'] or nan:6.2f} | "
              f"{100 * r['gaf_difference_from_finest']['antisymmetric']['max']:.2f} %")
    for key, e in extrap.items():
        if e:
            print(f"extrapolated {key}: " + ", ".join(
                f"{n}: {v['value']:.4g} (order {v['order']:.2f})" for n, v in e.items()))
    for w in weighting:
        print(f"mesh x{w['scale']:.3f} / x{w['span_scale']:.3f}, weight floor "
              f"{w['weight_floor']}: fit error {100 * w['fit_error']:.2f} %, g(8) "
              f"{w['growth_8']:+.4f}, g(25) {w['growth_25']:+.4f}, stable above "
              f"{w['crossing']}")


if __name__ == "__main__":
    main()
