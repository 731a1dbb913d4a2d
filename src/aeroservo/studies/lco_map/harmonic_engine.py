"""The harmonic-balance engine of the LCO maps: each case is the limit cycle of the target at
the point by harmonic balance (:func:`~aeroservo.analysis.harmonic.harmonic_balance`, the
describing functions of :mod:`aeroservo.nonlinear.describing`; with ``harmonics`` K > 1 then
:func:`~aeroservo.analysis.harmonic.multi_harmonic_balance`), solved from a fixed set of
starting guesses, the converged cycles deduplicated and classified stable or unstable.

A target (:mod:`~aeroservo.studies.lco_map.conner_target`,
:mod:`~aeroservo.studies.lco_map.aircraft_target`) builds the harmonic problem of one point
(:class:`HarmonicSetup`): the linear part seen by the free-play elements of its simulation
set-up (the same elements, so whatever the set-up puts in them, gap, offset, preload, flows
through) and the linear systems whose roots seed the guesses.

Starting guesses (deterministic, in this order; :func:`starting_guesses`)
--------------------------------------------------------------------------
Frequencies: the oscillatory roots (Im > 0) of the linear system of the simulation with the
element forces zero (the *disconnected* system: each free play open) and of the same system
with every element's outer slope closed as a linear spring (the *connected* one,
:func:`~aeroservo.studies.harmonic.connected`): a free-play cycle lies between a mode's
disconnected and connected frequencies. Of each system the :data:`MODES` least damped roots
(largest real part first) are taken, disconnected ones first; a frequency within
:data:`SAME_FREQUENCY` of one already taken is dropped. Amplitudes, for each frequency and
each factor c of :data:`AMPLITUDES`: an element whose steady signal with zero element force
(:math:`\\bar s` of the plant's mean) lies inside its free-play zone starts at the zone's
centre with c times the zone's half-width, any other at :math:`\\bar s` with
:data:`OUTSIDE` times it (c when no element's signal is inside; the rule of
:func:`~aeroservo.studies.lco_prediction.initial_guess`); an element without a zone (a zero
gap, one linear region) starts at :data:`OUTSIDE` times the largest half-width of the
others. Phases 0. A map without any zone has no free play: status ``"no-lco"``.

Solutions and the reported one
------------------------------
Each guess is solved by Newton (at most :data:`MAX_ITER` iterations; a start that does not
converge is skipped, not an error). Two converged cycles are the same when their frequencies
differ by less than :data:`SAME` relatively and every element's first-harmonic amplitude and
offset by less than :data:`SAME` of the largest amplitude; the first found is kept. With
K > 1 each distinct one-harmonic cycle is the start of the K-harmonic balance, whose
solutions are deduplicated again; those are the solutions counted and reported.

Stability: the describing-function criterion of the solver (Loeb's for one element, its
generalisation for several: ``growth_rate`` < 0, :mod:`aeroservo.analysis.harmonic.solve`);
with K > 1 the same criterion carried over to the K-harmonic balance
(:mod:`aeroservo.analysis.harmonic.multi`), not the Floquet multipliers (the exact Theodorsen
plant has no state space to build a monodromy matrix from). A NaN growth rate counts as
unstable. The reported cycle is the stable one of the largest amplitude (the largest
first-harmonic amplitude of any element); without a stable one the unstable one of the
largest amplitude (``lco`` = 0, status ``"unstable-only"``); without any, NaN.

Amplitudes of the recorded signals: with K = 1 the first-harmonic amplitude; with K > 1 the
half peak-to-peak of the reconstructed periodic signal (:data:`WAVEFORM_SAMPLES` K samples
per period). The mean is the cycle's mean (the zeroth harmonic).

Keys: ``[map] harmonics`` and ``aerodynamics`` are this engine's; the time-simulation keys
(``duration_s``, ``time_step_s``, ``window_s``, ``rtol``, ``lco_signal``) are the other
engine's. A key of an engine that is not selected is accepted and has no effect.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.studies.lco_map.quantities import HARMONIC_STATUSES, Quantity, status_code

__all__ = [
    "AERODYNAMICS",
    "AMPLITUDES",
    "MAX_HARMONICS",
    "HarmonicBalanceEngine",
    "HarmonicSetup",
    "mode_frequencies",
    "starting_guesses",
]

log = logging.getLogger(__name__)

#: the aerodynamics a ``[map] aerodynamics`` may name (which a target offers: its own check)
AERODYNAMICS = ("tabulated", "rfa", "theodorsen")
#: most harmonics of the balance
MAX_HARMONICS = 32
#: least damped roots taken of each linear system (disconnected, connected)
MODES = 3
#: a guess frequency within this relative distance of one already taken is dropped
SAME_FREQUENCY = 0.005
#: initial amplitudes over the half-width of the free-play zone
AMPLITUDES = (1.2, 2.0)
#: the initial amplitude factor of an element whose steady signal lies outside its zone
OUTSIDE = 0.2
#: Newton iterations per start
MAX_ITER = 25
#: relative distance under which two converged cycles are the same
SAME = 1e-6
#: samples per harmonic of the reconstructed signals (half peak-to-peak, K > 1)
WAVEFORM_SAMPLES = 1024


@dataclass(frozen=True, eq=False)
class HarmonicSetup:
    """The harmonic-balance problem of one case.

    Attributes
    ----------
    plant : the linear part seen by the elements
        (:class:`~aeroservo.analysis.harmonic.HarmonicPlant`), its ``outputs`` the recorded
        signals.
    system : the linear system of the simulation with the element forces as inputs (the
        disconnected system; its roots and the connected one's seed the frequencies).
    elements : the free-play elements of the simulation set-up, as given to the target's
        simulation (gaps, offsets, preloads).
    """

    plant: Any
    system: Any
    elements: Sequence[Any]


def mode_frequencies(system: Any, elements: Sequence[Any]) -> tuple[float, ...]:
    """The guess frequencies (Hz) of a case (module notes): the :data:`MODES` least damped
    oscillatory roots of ``system`` (element forces zero) and of ``system`` with the
    elements' outer slopes closed, in that order, without near repeats."""
    from aeroservo.studies.harmonic import connected, spring_gains

    systems = [system]
    try:
        # each element's outer slope closed as a linear spring
        systems.append(system.feedback(spring_gains([(connected(e)[0], e) for e in elements])))
    except (ModelError, ValueError, KeyError) as exc:
        log.debug("connected system unavailable (%s): disconnected roots only", exc)
    out: list[float] = []
    for s in systems:
        ev = np.linalg.eigvals(np.asarray(s.A, dtype=float))
        osc = ev[ev.imag > 1e-6]
        # least damped first; ties (none in practice) by frequency, for a fixed order
        order = sorted(range(osc.size), key=lambda i: (-osc[i].real, osc[i].imag))
        for i in order[:MODES]:
            f = float(osc[i].imag / (2.0 * math.pi))
            if all(abs(f - g) > SAME_FREQUENCY * g for g in out):
                out.append(f)
    return tuple(out)


def starting_guesses(plant: Any, frequencies: Sequence[float]) -> list[dict]:
    """Keyword arguments of :func:`~aeroservo.analysis.harmonic.harmonic_balance`, one per
    (frequency, amplitude factor) (module notes); empty when no element has a zone."""
    _, s_bar = plant.mean()
    s_bar = np.asarray(s_bar, dtype=float).reshape(-1)
    zones: list[tuple[float, float] | None] = []
    for e in plant.elements:
        bp = tuple(float(b) for b in e.breakpoints)
        zones.append((bp[0], bp[-1]) if len(bp) >= 2 and bp[-1] > bp[0] else None)
    widths = [0.5 * (z[1] - z[0]) for z in zones if z is not None]
    if not widths:
        return []
    inside = [z is not None and z[0] < sb < z[1] for z, sb in zip(zones, s_bar, strict=True)]
    out = []
    for f in frequencies:
        for c in AMPLITUDES:
            amps, offs = [], []
            for z, sb, ins in zip(zones, s_bar, inside, strict=True):
                if z is None:
                    amps.append(OUTSIDE * max(widths))
                    offs.append(float(sb))
                    continue
                amps.append((c if ins or not any(inside) else OUTSIDE) * 0.5 * (z[1] - z[0]))
                offs.append(0.5 * (z[0] + z[1]) if ins else float(sb))
            out.append({"frequency_hz": float(f), "amplitudes": amps,
                        "phases": [0.0] * len(amps), "offsets": offs})
    return out


def _same(a: Any, b: Any) -> bool:
    """The same cycle (module notes)."""
    scale = max(max(a.amplitudes), max(b.amplitudes))
    return (abs(a.frequency_hz - b.frequency_hz) <= SAME * max(a.frequency_hz, b.frequency_hz)
            and all(abs(x - y) <= SAME * scale for x, y in zip(a.amplitudes, b.amplitudes,
                                                               strict=True))
            and all(abs(x - y) <= SAME * scale for x, y in zip(a.offsets, b.offsets,
                                                               strict=True)))


def _distinct(found: list, new: Any) -> None:
    """Append ``new`` to ``found`` unless the same cycle is there."""
    if not any(_same(new, s) for s in found):
        found.append(new)


#: per element: suffix, unit (None: the element signal's, rad), dtype, description
_PER_ELEMENT = (
    ("first_harmonic", None, "first-harmonic amplitude of the free play's input over the "
     "reported cycle"),
    ("phase", "rad", "phase of that first harmonic relative to the reference element's "
     "(0 for the reference, and for a single element)"),
    ("offset", None, "mean (offset) of the free play's input over the reported cycle"),
)


@dataclass(frozen=True)
class HarmonicBalanceEngine:
    """Harmonic balance of each case (module notes).

    Attributes
    ----------
    harmonics : K >= 1, the harmonics 1..K of the balance (K > 1: the multi-harmonic balance
        started from the one-harmonic cycles).
    aerodynamics : ``"tabulated"`` (an aircraft's tabulated GAFs, its default), ``"rfa"``
        (the rational approximation the time simulation integrates) or ``"theodorsen"``
        (the Conner section's exact Theodorsen matrix, its default); the target checks
        that it offers it.
    elements : the signals read by the target's free-play elements, in their order (the
        names of the per-element quantities; from the target when the map is read).
    """

    harmonics: int = 1
    aerodynamics: str = "tabulated"
    elements: tuple[str, ...] = ()

    #: the name of the engine in a case file's ``[map] engine``
    name: ClassVar[str] = "harmonic-balance"

    def __post_init__(self) -> None:
        k = self.harmonics
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or not (
                1 <= k <= MAX_HARMONICS):
            raise ModelError(f"HarmonicBalanceEngine: harmonics must be an integer from 1 to "
                             f"{MAX_HARMONICS}, got {k!r}")
        if self.aerodynamics not in AERODYNAMICS:
            raise ModelError(f"HarmonicBalanceEngine: aerodynamics must be one of "
                             f"{list(AERODYNAMICS)}, got {self.aerodynamics!r}")
        if len(set(self.elements)) != len(self.elements):
            raise ModelError(f"HarmonicBalanceEngine: repeated element signal in "
                             f"{list(self.elements)}")

    def quantities(self, signals: Sequence[str], units: Mapping[str, str]
                   ) -> tuple[Quantity, ...]:
        """The scalars recorded per case: ``lco`` (1 where a stable cycle exists, else 0),
        ``harmonic_status``, ``frequency`` (Hz) of the reported cycle, per element ``e``
        ``e_first_harmonic``, ``e_phase``, ``e_offset``, per signal ``s``
        ``s_cycle_amplitude`` and ``s_cycle_mean``, and ``solutions``,
        ``stable_solutions``, ``residual``, ``newton_iterations``."""
        rule = ("the stable cycle of the largest first-harmonic element amplitude (without "
                "one: the unstable one of the largest)")
        amp = ("first-harmonic amplitude" if self.harmonics == 1 else
               f"half peak-to-peak of the cycle reconstructed from harmonics 0-"
               f"{self.harmonics}")
        out = [
            Quantity("lco", "1", "int8", "1: a stable limit cycle by harmonic balance "
                     "(describing-function criterion), 0: none"),
            Quantity("harmonic_status", "", "int8", "outcome of the harmonic balance",
                     HARMONIC_STATUSES),
            Quantity("frequency", "Hz", "float64", f"frequency of the reported cycle, {rule} "
                     "(NaN: none)"),
        ]
        for e in self.elements:
            for suffix, unit, text in _PER_ELEMENT:
                out.append(Quantity(f"{e}_{suffix}", units.get(e, "rad") if unit is None
                                    else unit, "float64", f"free play on {e}: {text}"))
        for s in signals:
            out.append(Quantity(f"{s}_cycle_amplitude", units.get(s, "rad"), "float64",
                                f"{s}: {amp} over the reported cycle"))
            out.append(Quantity(f"{s}_cycle_mean", units.get(s, "rad"), "float64",
                                f"{s}: mean over the reported cycle"))
        k = f"{self.harmonics}-harmonic" if self.harmonics > 1 else "one-harmonic"
        out += [
            Quantity("solutions", "1", "int32", f"distinct {k} cycles found from the starting "
                     "guesses"),
            Quantity("stable_solutions", "1", "int32", "of which stable"),
            Quantity("residual", "1", "float64", "max norm of the scaled residual of the "
                     "reported cycle (NaN: none)"),
            Quantity("newton_iterations", "1", "int32", "Newton iterations of the reported "
                     "cycle (one-harmonic plus, K > 1, multi-harmonic; 0: none)"),
        ]
        return tuple(out)

    # -- one case ----------------------------------------------------------------------------
    def run(self, target: Any, point: Mapping[str, float], signals: Sequence[str]
            ) -> dict[str, float | int]:
        """One case: the cycles of ``target`` at ``point`` (axis name -> value) and the
        values of :meth:`quantities` by name; a start that does not converge is skipped, a
        point without cycles is a status (``"no-lco"``, ``"failed"``), not an error."""
        from aeroservo.analysis.harmonic import harmonic_balance, multi_harmonic_balance

        setup = target.harmonic(point, aerodynamics=self.aerodynamics, signals=signals)
        plant = setup.plant
        names = tuple(e.output for e in setup.elements)
        if names != self.elements:
            raise ModelError(f"harmonic-balance engine: the target's free-play elements read "
                             f"{list(names)}, the map was read with {list(self.elements)}")
        where = f"{target.model} at {dict(point)}"
        try:
            plant.mean()
            guesses = starting_guesses(plant, mode_frequencies(setup.system, setup.elements))
        except ModelError as exc:  # e.g. no static equilibrium (divergence) at the point
            log.info("harmonic balance of %s failed: %s", where, exc)
            return self._record(signals, "failed", [])
        ones: list = []
        for g in guesses:
            try:
                _distinct(ones, harmonic_balance(plant, **g, max_iter=MAX_ITER, case=where))
            except ModelError:
                continue
        if self.harmonics == 1 or not ones:
            return self._record(signals, "no-lco" if not ones else "",
                                [(s, s.iterations) for s in ones])
        multis: list = []
        iterations: list[int] = []
        for s in ones:
            try:
                m = multi_harmonic_balance(plant, s, harmonics=self.harmonics, case=where)
            except ModelError:
                continue
            if not any(_same(m, t) for t in multis):
                multis.append(m)
                iterations.append(s.iterations + m.iterations)
        return self._record(signals, "failed" if not multis else "",
                            list(zip(multis, iterations, strict=True)))

    def _record(self, signals: Sequence[str], status: str, found: list[tuple[Any, int]]
                ) -> dict[str, float | int]:
        """The record of the case from the distinct cycles ``found`` (each with its Newton
        iterations); ``status`` "" to classify them."""
        stable = [f for f in found if f[0].stable]
        pool = stable or found
        pick = max(pool, key=lambda f: max(f[0].amplitudes)) if pool else None
        best = None if pick is None else pick[0]
        if not status:
            status = "stable-lco" if stable else "unstable-only"
        nan = float("nan")
        out: dict[str, float | int] = {
            "lco": int(bool(stable)),
            "harmonic_status": status_code(status, HARMONIC_STATUSES),
            "frequency": nan if best is None else float(best.frequency_hz)}
        for j, e in enumerate(self.elements):
            if best is None:
                vals = (nan, nan, nan)
            else:
                vals = (float(best.amplitudes[j]), float(best.phases[j]),
                        float(best.offsets[j]))
            for (suffix, _, _), v in zip(_PER_ELEMENT, vals, strict=True):
                out[f"{e}_{suffix}"] = v
        for s in signals:
            a, m = (nan, nan) if best is None else self._signal(best, s)
            out[f"{s}_cycle_amplitude"] = a
            out[f"{s}_cycle_mean"] = m
        its = 0 if pick is None else int(pick[1])
        out.update({"solutions": len(found), "stable_solutions": len(stable),
                    "residual": nan if best is None else float(best.residual),
                    "newton_iterations": its})
        return out

    def _signal(self, sol: Any, name: str) -> tuple[float, float]:
        """(amplitude, mean) of the recorded signal ``name`` on the cycle ``sol``."""
        if name not in sol.outputs:
            raise ModelError(f"harmonic-balance engine: the target's harmonic plant does not "
                             f"recover the signal {name!r} (it has {list(sol.outputs)})")
        i = sol.outputs.index(name)
        mean = float(sol.output_means[i])
        if self.harmonics == 1:
            return float(sol.output_amplitudes[i]), mean
        kk = sol.harmonics
        theta = 2.0 * math.pi * np.arange(WAVEFORM_SAMPLES * kk) / (WAVEFORM_SAMPLES * kk)
        e = np.exp(1j * np.outer(theta, np.arange(1, kk + 1)))
        w = np.real(e @ sol.output_coefficients[i])
        return float(0.5 * (w.max() - w.min())), mean
