"""Benchmark: Minimum-State fit of the example UAV's GAFs (both half models, 8 lag states),
with a plain Roger fit (4 fixed default lags, linear least squares) of the same data timed as
baseline in the same run. Target of the RFA issue: the Minimum-State fit in < 10 s.

    python benchmarks/rfa.py [--json]
"""

from __future__ import annotations

import argparse
import json
import time

from aeroservo._blas import single_thread_blas
from aeroservo.ase.plants import aircraft_gafs, fit_rfa
from aeroservo.models import build_uav
from aeroservo.rfa import MinimumState, Roger


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    gafs = aircraft_gafs(build_uav())
    cases = []
    with single_thread_blas():
        for sym, g in gafs.items():
            t0 = time.perf_counter()
            base = fit_rfa(g, Roger(n_lags=4), weights="unit")
            t_base = time.perf_counter() - t0
            t0 = time.perf_counter()
            ms = fit_rfa(g, MinimumState(n_lags=8), weights="unit")
            t_ms = time.perf_counter() - t0
            cases.append({
                "name": f"uav_{sym}_minimum_state_8",
                "terms": list(g.Q.shape[1:]), "k_values": int(g.k.size),
                "baseline": "Roger, 4 default lags (linear least squares)",
                "baseline_s": t_base, "aeroservo_s": t_ms, "target_s": 10.0,
                "states": ms.n_states, "baseline_states": base.n_states,
                "error": ms.error_report(g.Q, g.k).relative_error,
                "baseline_error": base.error_report(g.Q, g.k).relative_error,
            })
    if args.json:
        print(json.dumps({"cases": cases}, indent=1))
        return
    for c in cases:
        print(f"{c['name']}: Minimum-State {c['aeroservo_s']:.2f} s ({c['states']} states, "
              f"error {100 * c['error']:.2f} %), target < 10 s; Roger baseline "
              f"{c['baseline_s']:.3f} s ({c['baseline_states']} states, error "
              f"{100 * c['baseline_error']:.2f} %)")


if __name__ == "__main__":
    main()
