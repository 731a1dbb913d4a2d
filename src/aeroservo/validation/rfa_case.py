"""Validation case ``rfa``: Theodorsen's function against R. T. Jones' approximation, and the
fit quality on the example UAV.

UAV acceptance, per half model (symmetric: modes and the stabilizer column;
antisymmetric: modes; both with the aileron hinge-moment row; k = 0 to 3, which covers 60 Hz
at 40 m/s), for the fits that minimize the reported error (unit weights, k = 0 matched
exactly): the relative error (Frobenius norm over all terms and k, divided by the data's) of
Minimum-State with at most ``UAV_MS_MAX_STATES`` lag states and of Roger with
``UAV_ROGER_LAGS`` lags, each <= ``UAV_ERROR_BOUND``. The error against the number of lag
states of both methods (:func:`uav_error_sweep`) is attached to the Minimum-State error result
as its ``series`` (``aeroservo validate rfa --json``), and the smallest number of
Minimum-State states that reaches the bound is a quantity of its own.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from aeroservo.aero.theodorsen import theodorsen_function
from aeroservo.rfa import Constraints, MinimumState, Roger
from aeroservo.validation.core import ValidationResult, register, upper_bound
from aeroservo.validation.data import load as load_data

_JONES_DATA = load_data("jones_theodorsen")
#: R. T. Jones (NACA Report 681, 1940): C(k) ~= 1 - A1 ik/(ik + b1) - A2 ik/(ik + b2); the
#: coefficients and his approximation's max |error| on 0 < k <= 1, from the packaged
#: ``jones_theodorsen/reference.toml`` (:mod:`aeroservo.validation.data`)
JONES = {n: float(_JONES_DATA["jones"][n]) for n in ("A1", "b1", "A2", "b2")}
JONES_MAX_ERROR = float(_JONES_DATA["reference"]["jones_max_abs_error"])
#: Jones' form: steady value exact, no A1 or A2 terms
JONES_FORM = Constraints(steady=True, zero_A1=True, zero_A2=True)
#: fitted k: 0 and a logarithmic grid on (0, 1], dense where C(k) changes fastest
K_FIT = np.concatenate([[0.0], np.geomspace(0.005, 1.0, 40)])
K_CHECK = np.unique(np.concatenate([np.geomspace(1e-4, 1.0, 2000), np.linspace(1e-3, 1.0, 2000)]))


#: UAV acceptance: largest relative error, most Minimum-State lag states, Roger's lags
UAV_ERROR_BOUND = 0.02
UAV_MS_MAX_STATES = 8
UAV_ROGER_LAGS = 4
#: numbers of lags of the error-vs-states series (Minimum-State: lag states; Roger: lags,
#: i.e. lags x columns states)
MS_SWEEP = tuple(range(1, 11))
ROGER_SWEEP = tuple(range(1, 7))


def theodorsen_two_lag_error() -> float:
    """Max |error| on 0 < k <= 1 of a two-lag Minimum-State fit of C(k) in Jones' form."""
    q = theodorsen_function(K_FIT)[:, None, None]
    rfa = MinimumState(n_lags=2).fit(K_FIT, q, 1.0, constraints=JONES_FORM)
    return float(np.abs(rfa.evaluate(K_CHECK)[:, 0, 0] - theodorsen_function(K_CHECK)).max())


def jones_coefficients() -> tuple[float, float]:
    """Least-squares A1, A2 of C(k) with the roots fixed at Jones' b1, b2."""
    q = theodorsen_function(K_FIT)[:, None, None]
    rfa = Roger(lags=(JONES["b1"], JONES["b2"])).fit(K_FIT, q, 1.0, constraints=JONES_FORM)
    a1, a2 = -rfa.D[0]
    return float(a1), float(a2)


def uav_error_sweep(gaf, methods: Mapping[str, object]) -> list[dict]:
    """Relative error (unit-weight fits, k = 0 exact) against the number of lags: the
    ``"minimum_state"`` and ``"roger"`` entries of ``methods`` (e.g.
    :func:`~aeroservo.ase.plants.rfa_methods`) with ``n_lags`` from ``MS_SWEEP``
    and ``ROGER_SWEEP``, all other options as in the entries. One row per fit: method, lags,
    states, relative_error."""
    from aeroservo.ase.plants import fit_rfa

    rows = []
    for name, lags in (("minimum_state", MS_SWEEP), ("roger", ROGER_SWEEP)):
        for n in lags:
            rfa = fit_rfa(gaf, dataclasses.replace(methods[name], n_lags=n), weights="unit")
            rows.append({"method": name, "lags": n, "states": rfa.n_states,
                         "relative_error": rfa.error_report(gaf.Q, gaf.k).relative_error})
    return rows


def states_needed(rows: list[dict], method: str, bound: float) -> tuple[float, str]:
    """Smallest number of lag states of ``method`` in the sweep ``rows`` whose error is at most
    ``bound``, and a note; one more than the largest swept if none reaches it."""
    mine = sorted((r for r in rows if r["method"] == method), key=lambda r: r["states"])
    for r in mine:
        if r["relative_error"] <= bound:
            return float(r["states"]), f"error {100 * r['relative_error']:.2f} %"
    largest = mine[-1]["states"] if mine else 0
    return float(largest + 1), f"not reached with up to {largest} states"


@register("rfa", "Theodorsen two-lag fit vs Jones; UAV Roger and Minimum-State fit errors")
def rfa_case() -> list[ValidationResult]:
    from aeroservo.ase.plants import aircraft_gafs, fit_rfa, rfa_methods
    from aeroservo.models import build_uav

    a1, a2 = jones_coefficients()
    out = [
        upper_bound("rfa", "theodorsen_two_lag_max_error", theodorsen_two_lag_error(),
                    JONES_MAX_ERROR, "absolute",
                    note=f"Jones' own approximation: {JONES_MAX_ERROR}"),
        ValidationResult("rfa", "jones_A1", a1, JONES["A1"], 0.10, "-"),
        ValidationResult("rfa", "jones_A2", a2, JONES["A2"], 0.10, "-"),
    ]
    uav = build_uav()
    methods = rfa_methods(uav)
    for sym, gaf in aircraft_gafs(uav).items():
        sweep = uav_error_sweep(gaf, methods)
        for name in ("roger", "minimum_state"):
            rfa = fit_rfa(gaf, methods[name], weights="unit")
            err = rfa.error_report(gaf.Q, gaf.k).relative_error
            lags = rfa.n_states // gaf.Q.shape[2] if name == "roger" else rfa.n_states
            result = upper_bound("rfa", f"uav_{name}_error_{sym}", err, UAV_ERROR_BOUND,
                                 "relative", note=f"{lags} lags, {rfa.n_states} lag states")
            if name == "minimum_state":
                result = dataclasses.replace(
                    result, series=tuple({"symmetry": sym, **row} for row in sweep))
            out.append(result)
            if name == "roger":
                out.append(upper_bound("rfa", f"uav_roger_lags_{sym}", lags, UAV_ROGER_LAGS,
                                       "lags", note=f"{rfa.n_states} lag states"))
            else:
                out.append(upper_bound("rfa", f"uav_minimum_state_states_{sym}", rfa.n_states,
                                       UAV_MS_MAX_STATES, "states"))
            steady = float(np.abs(rfa.evaluate(0.0)[0] - gaf.Q[0]).max()
                           / np.abs(gaf.Q[0]).max())
            out.append(upper_bound("rfa", f"uav_{name}_steady_error_{sym}", steady, 1e-10,
                                   "relative"))
        needed, note = states_needed(sweep, "minimum_state", UAV_ERROR_BOUND)
        out.append(upper_bound("rfa", f"uav_minimum_state_states_for_2pct_{sym}", needed,
                               UAV_MS_MAX_STATES, "states", note=note))
    return out
