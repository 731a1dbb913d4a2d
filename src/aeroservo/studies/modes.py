"""The Table-1 study of an aircraft (reference paper, Table 1): how well one fictitious-mass
basis, with every actuator's fictitious mass (Eq. 1), reproduces the natural frequencies for
each actuator's nominal stiffness and for all of them together (Eqs. 2-5)."""

from __future__ import annotations

from aeroservo.ase.aircraft import SYMMETRIES, Aircraft

__all__ = ["aircraft_comparisons"]


def aircraft_comparisons(aircraft: Aircraft, n_modes: int | None = None) -> tuple[dict, dict]:
    """The Table-1 comparisons of an aircraft: ``(per_actuator, combined)``.

    ``per_actuator[name][symmetry]``: that actuator at its nominal stiffness, the others free
    (at their free-play stiffness), in each half model it moves in; ``combined[symmetry]``:
    every actuator of the half at its nominal stiffness (the one actuator's comparison when
    there is only one; absent for a half model no actuator moves in). The half models carry
    every actuator's fictitious mass (Eq. 1)."""
    from aeroservo.structure.comparison import fm_comparison, fm_comparison_all

    n_modes = aircraft.gaf.n_modes if n_modes is None else n_modes
    per: dict = {}
    for a in aircraft.actuators:
        per[a.name] = {
            sym: fm_comparison(aircraft.half(sym, "free_play"), a.spring,
                               aircraft.fictitious_masses(sym),
                               aircraft.half_factor(a) * a.k_nominal, n_modes)
            for sym in SYMMETRIES if sym in aircraft.actuator_symmetries(a)}
    combined: dict = {}
    for sym in SYMMETRIES:
        acts = aircraft.actuators_in(sym)
        if len(aircraft.actuators) == 1 and acts:
            combined[sym] = per[acts[0].name][sym]
        elif acts:
            combined[sym] = fm_comparison_all(
                aircraft.half(sym, "free_play"),
                {a.spring: aircraft.half_factor(a) * a.k_nominal for a in acts},
                aircraft.fictitious_masses(sym), n_modes)
    return per, combined
