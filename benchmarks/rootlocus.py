"""Benchmark: a 200-speed root locus of the example UAV's asymmetric plant (actuators
connected, Minimum-State aerodynamics, 8 lag states per half model), tracked continuously,
against a plain loop of ``numpy.linalg.eigvals`` over the same 200 state matrices as
baseline. Target of the flutter issue: < 1 s.

    python benchmarks/rootlocus.py [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.analysis.flutter import track_roots
from aeroservo.ase.plants import aircraft_plants
from aeroservo.models import build_uav


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import warnings

    from aeroservo.errors import ExtrapolationWarning

    warnings.simplefilter("ignore", ExtrapolationWarning)  # low speeds extrapolate high modes
    plants = aircraft_plants(build_uav(), rfa="minimum_state")
    speeds = np.linspace(5.0, 60.0, 200)
    mats = {float(v): plants.asymmetric(float(v), "connected").A for v in speeds}
    with single_thread_blas():
        t0 = time.perf_counter()
        for v in speeds:
            np.linalg.eigvals(mats[float(v)])
        t_base = time.perf_counter() - t0

        def eig_at(v):
            a = mats.get(float(v))
            if a is None:  # an intermediate speed inserted by the tracker
                a = plants.asymmetric(float(v), "connected").A
            return np.linalg.eigvals(a), None

        t0 = time.perf_counter()
        locus = track_roots(eig_at, speeds)
        t_ours = time.perf_counter() - t0
    res = {"cases": [{
        "name": "uav_asymmetric_root_locus_200",
        "states": int(next(iter(mats.values())).shape[0]),
        "speeds": int(speeds.size),
        "inserted_speeds": int(np.sum(locus.inserted)) if locus.inserted is not None else 0,
        "baseline": "numpy.linalg.eigvals loop over the same matrices",
        "baseline_s": t_base, "aeroservo_s": t_ours, "ratio": t_ours / t_base,
        "target_s": 1.0,
    }]}
    if args.json:
        print(json.dumps(res, indent=1))
        return
    c = res["cases"][0]
    print(f"{c['speeds']}-speed root locus, {c['states']} states: tracked {c['aeroservo_s']:.3f}"
          f" s (target < 1 s), eigvals loop {c['baseline_s']:.3f} s, ratio {c['ratio']:.1f}")


if __name__ == "__main__":
    main()
