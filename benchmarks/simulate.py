"""Benchmark: the exact event-driven free-play simulation against scipy's solve_ivp.

Three cases, 100 s each with output at 1 kHz:

* ``conner1997``: Conner's 3-DOF section with flap free play at 15 m/s (settled LCO),
  released from alpha(0) = 0.1 of the half-gap;
* ``uav_asymmetric``: the example UAV's asymmetric plant (Minimum-State aerodynamics, both
  actuators disconnected) at 25 m/s with free play +-0.5 deg on both ailerons (two elements),
  started by an impulsive hinge moment of 0.02 N m s on the right aileron;
* ``uav_roll_maneuver``: the ``roll-maneuver`` scenario of
  :mod:`aeroservo.studies.scenarios` -- the same plant with third-order actuators,
  reference model and PI roll-rate controller, both free plays shifted by the 1-g trim
  (Eq. 11), a 100 s piecewise-linear pilot roll-rate command.

Each is run by ``aeroservo.nonlinear.simulate`` (best of three, after a warm-up that loads
the compiled kernel) and by ``solve_ivp`` RK45 (rtol 1e-6, atol 1e-9) restarted at every
switch through terminal events (the baseline); errors of both are measured against solve_ivp
DOP853 (rtol 1e-11, atol 1e-14, also restarted at every switch) as the max over the outputs
of max|y - y_ref| divided by the output's amplitude (half its peak-to-peak). Targets:
speedup >= 50 with an error >= 100x smaller, and the UAV case in <= 0.1 s on one core;
the roll maneuver well under 1 s.

    python benchmarks/simulate.py [--json] [--duration S]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.errors import ExtrapolationWarning
from aeroservo.nonlinear import FreePlay, simulate
from aeroservo.nonlinear.reference import ode_solution


def _error(y: np.ndarray, ref: np.ndarray) -> float:
    amp = 0.5 * (ref.max(axis=0) - ref.min(axis=0))
    return float(np.max(np.abs(y - ref).max(axis=0) / amp))


def _case(name, plant, x0, elements, outputs, duration, rate=1000.0, inputs=None) -> dict:
    t = np.linspace(0.0, duration, round(duration * rate) + 1)
    simulate(plant, t[: min(t.size, 101)], x0, elements=elements, outputs=outputs,
             inputs=inputs)  # warm-up
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        res = simulate(plant, t, x0, elements=elements, outputs=outputs, inputs=inputs)
        best = min(best, time.perf_counter() - t0)
    base = ode_solution(plant, t, x0, elements, method="RK45", rtol=1e-6, atol=1e-9,
                        outputs=outputs, inputs=inputs)
    ref = ode_solution(plant, t, x0, elements, method="DOP853", rtol=1e-11, atol=1e-14,
                       outputs=outputs, inputs=inputs)
    err = _error(res.y, ref.y)
    err_b = _error(base.y, ref.y)
    return {
        "name": name, "states": int(plant.n_states), "simulated_s": float(duration),
        "samples": int(t.size), "elements": len(elements),
        "aeroservo_s": best, "baseline_s": base.seconds, "speedup": base.seconds / best,
        "aeroservo_error": err, "baseline_error": err_b,
        "accuracy_ratio": err_b / err if err > 0 else float("inf"),
        "events": len(res.events), "baseline_switches": base.switches,
        "reference_switches": ref.switches, "reference_s": ref.seconds,
        "status": res.status,
    }


def conner_case(duration: float) -> dict:
    from aeroservo.models.conner import build_conner

    sec = build_conner()
    plant = sec.plant(15.0, "disconnected")
    fp = sec.freeplay()
    x0 = sec.initial_state(plant, alpha=0.1 * fp.gap)
    return _case("conner1997", plant, x0, [fp], ["h", "alpha", "beta"], duration)


def uav_case(duration: float) -> dict:
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav

    uav = build_uav()
    plant = aircraft_plants(uav, rfa="minimum_state").asymmetric(25.0, "disconnected")
    k = uav.actuator("aileron").k_nominal
    gap = np.deg2rad(0.5)
    els = [FreePlay("delta_a_aileron_right", "M_aileron_right", k, gap),
           FreePlay("delta_a_aileron_left", "M_aileron_left", k, gap)]
    x0 = plant.B[:, plant.input_index("M_aileron_right")] * 0.02  # impulse 0.02 N m s
    return _case("uav_asymmetric", plant, x0, els,
                 ["delta_a_aileron_right", "delta_a_aileron_left", "roll_rate"], duration)


def roll_maneuver_case(duration: float) -> dict:
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav
    from aeroservo.studies.scenarios import maneuver_study, scenario_setup

    study = maneuver_study(aircraft_plants(build_uav(), rfa="minimum_state"))
    s = scenario_setup("roll-maneuver", study, duration)
    keys = [study.key(side) for side in ("right", "left")]
    return _case("uav_roll_maneuver", s.system, np.zeros(s.system.n_states), s.elements,
                 [*(f"delta_s_{k}" for k in keys), study.roll_rate], duration,
                 inputs=s.inputs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--duration", type=float, default=100.0, help="simulated time, s")
    args = ap.parse_args()
    warnings.simplefilter("ignore", ExtrapolationWarning)
    with single_thread_blas():
        cases = [conner_case(args.duration), uav_case(args.duration),
                 roll_maneuver_case(args.duration)]
    res = {"cases": cases, "targets": {"speedup": 50.0, "accuracy_ratio": 100.0,
                                       "uav_asymmetric_aeroservo_s": 0.1,
                                       "uav_roll_maneuver_aeroservo_s": 1.0}}
    if args.json:
        print(json.dumps(res, indent=1))
        return
    for c in cases:
        print(f"{c['name']:16s} {c['states']:4d} states {c['simulated_s']:.0f} s: aeroservo "
              f"{c['aeroservo_s']:.3f} s (error {c['aeroservo_error']:.1e}), RK45 "
              f"{c['baseline_s']:.2f} s (error {c['baseline_error']:.1e}): "
              f"{c['speedup']:.0f}x faster, {c['accuracy_ratio']:.0f}x more accurate, "
              f"{c['events']} switches")


if __name__ == "__main__":
    main()
