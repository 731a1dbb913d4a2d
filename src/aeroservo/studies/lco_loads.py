"""Loads, hinge moments and accelerations during a limit cycle (the reference paper's
conclusion: "structural and control design parameters during the LCO, which can be used to
assess the LCO effects on ride comfort and structural integrity").

For a simulation of a maneuver study (:mod:`aeroservo.studies.scenarios`) or a case run
(:mod:`aeroservo.studies.cases`), every load output of the plant (the load stations'
``<station>_<shear|bending|torsion>_<md|sf>_<right|left>``, :mod:`aeroservo.ase.loads`), every
acceleration output at the sensor nodes (``acc_<component>_<sensor>[_left]``,
:func:`~aeroservo.ase.aircraft.sensor_accelerations`) and every free-play hinge moment (the
element force :math:`u = f(s)` feeding ``M_<actuator>_<side>``, from the simulation result)
and aerodynamic hinge moment (``HM_<surface>_<side>``) is
measured over the LCO analysis window (the second half of the record by default, as the
scenarios' LCO summary) by :func:`~aeroservo.nonlinear.lco.analyze_lco`:

* ``amplitude``: half the peak-to-peak value over the whole cycles of the window;
* ``rms``: root mean square about the window's mean (the oscillatory part);
* ``mean``: the window's mean (a deviation from the trimmed 1-g state, Eq. 11);
* ``peak``: the largest magnitude over the whole record;
* ``status`` and ``frequency_hz`` of the signal's own oscillation, ``t_start`` and ``t_end``
  of the whole cycles analysed (s).

Units: N (shear), N m (bending, torsion, hinge moments), m/s^2 (translational accelerations),
rad/s^2 (rotational ones).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from aeroservo.ase.loads import QUANTITIES

__all__ = ["hinge_moment_signals", "lco_load_summary", "load_signals", "load_unit"]

_UNITS = dict(QUANTITIES)


def load_unit(name: str) -> str:
    """The unit of a load, acceleration or hinge-moment signal (see the module notes)."""
    if name.startswith("acc_"):
        return "rad/s^2" if name[4:6] in ("rx", "ry", "rz") else "m/s^2"
    if name.startswith(("M_", "HM_")):
        return "N m"
    for q, unit in _UNITS.items():
        if f"_{q}_" in name:
            return unit
    return ""


def load_signals(plants, system) -> tuple[str, ...]:
    """The load, aerodynamic hinge-moment (``HM_<surface>[_<side>]``) and sensor-node
    acceleration outputs of ``system`` (a loop built on a plant of ``plants``,
    :class:`~aeroservo.ase.plants.AircraftPlants`)."""
    names = list(getattr(plants, "load_outputs", ()))
    names += [n for n in system.outputs if n.startswith("HM_")]
    accel = [no.label for no in (*getattr(plants, "node_outputs", ()),
                                 *getattr(plants, "accelerations", ()))
             if no.kind == "acceleration"]
    names += [n for a in accel for n in (a, f"{a}_left")]
    return tuple(n for n in names if n in system.outputs)


def hinge_moment_signals(result) -> tuple[str, ...]:
    """The element-force signals of a simulation result (the free-play hinge moments)."""
    return tuple(result.force_names)


def lco_load_summary(result, names: Sequence[str], *, settle_fraction: float = 0.5) -> dict:
    """Amplitude, RMS, mean, peak, status and frequency of each signal ``names`` (outputs or
    element forces of ``result``) over the LCO window (the last ``1 - settle_fraction`` of
    the record), with its unit; an empty dict for a result that did not run to its end."""
    from aeroservo.nonlinear.lco import analyze_lco

    if result.status != "ok" or result.t.size < 3:
        return {}
    out = {}
    for n in names:
        y = np.asarray(result[n], dtype=float)
        a = analyze_lco(result.t, y, output=n, settle_fraction=settle_fraction)
        out[n] = {"amplitude": float(a.amplitude), "rms": float(a.rms), "mean": float(a.mean),
                  "peak": float(np.max(np.abs(y))), "status": a.status,
                  "frequency_hz": a.frequency_hz, "t_start": float(a.t_start),
                  "t_end": float(a.t_end), "unit": load_unit(n)}
        for k in ("amplitude", "rms", "mean", "peak"):
            if not math.isfinite(out[n][k]):  # pragma: no cover - analyze_lco refuses these
                out[n][k] = None
    return out
