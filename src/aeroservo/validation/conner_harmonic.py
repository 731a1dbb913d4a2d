"""The harmonic-balance rows of the ``conner1997`` validation case: the
first-harmonic limit cycles of the section on the exact Theodorsen matrix
(:mod:`aeroservo.analysis.harmonic`) against the time simulation and the published
behaviour.

Quantities
----------
``harmonic_frequency_error_max``
    Largest relative difference of the harmonic-balance frequency (harmonics
    1-:data:`HARMONICS`) from the simulated one on
    the low branch at :data:`COMPARE_SPEEDS` (0.20-0.50 U_F), at most 2 %. Each
    simulation (:meth:`~aeroservo.models.conner.ConnerSection.simulate`, RFA plant, exact
    event-driven) starts on the harmonic cycle (:meth:`ConnerSection.cycle_state`, the lag
    states included), runs :data:`DURATION` s and is analysed over its second half
    (:func:`~aeroservo.nonlinear.lco.analyze_lco`); a run that does not settle on an LCO
    counts as a failure (NaN).
``harmonic_beta_amplitude_error_max``
    Largest relative difference of the harmonic-balance flap amplitude (the first harmonic
    of the balance with harmonics 1-:data:`HARMONICS`,
    :func:`~aeroservo.analysis.harmonic.multi_harmonic_balance`) from the *first
    harmonic* of the simulated flap rotation over the analysed whole cycles
    (:func:`~aeroservo.nonlinear.lco.first_harmonic`), at most 5 %. The choice of
    the simulated quantity was made before comparing: the first harmonic is what a harmonic
    balance represents. ``harmonic_frequency_error_max`` is that balance's frequency too.
``harmonic1_beta_amplitude_error_max``
    The same for the one-harmonic balance (the describing function of the branches and the
    continuation), at most 5 %; the note gives its errors over the half peak-to-peak.
``harmonic_lco_fold_ratio``
    The fold of the low branch (U/U_F) by pseudo-arclength continuation downwards from
    0.30 U_F (:func:`~aeroservo.analysis.harmonic.continue_branch`), against 0.14-0.20
    (``lco_fold_ratio_range``).
``harmonic_symmetry_breaking_ratio``
    Where the symmetric low-branch cycle (harmonics 1-:data:`FLOQUET_HARMONICS`, RFA plant)
    loses its Floquet stability (monodromy matrix,
    :func:`~aeroservo.analysis.harmonic.cycle_monodromy`; a real multiplier through +1, a
    pitchfork) (:func:`symmetry_breaking`), against the simulated cycles of
    ``harmonic_frequency_error_max``: the middle of the last symmetric and the first
    asymmetric comparison speed (flap mean beyond :data:`ASYMMETRY` delta), within half
    their distance.
``harmonic_branch_jump_ratio``
    Where the multi-harmonic model predicts the jump from the low to the high-frequency
    branch: the fold of the asymmetric low-branch cycle (harmonics
    1-:data:`FLOQUET_HARMONICS`, RFA plant, seeded at :data:`ASYMMETRIC_START` U/U_F and
    continued upwards by pseudo-arclength, :func:`asymmetric_branch`), past which no stable
    low-frequency cycle is left; against 0.50-0.58 U_F (``harmonic_branch_jump_ratio_range``,
    the simulation's plunge drop is at about 0.53 U_F). The note gives the Floquet
    multipliers on either side of the fold.
``harmonic1_branch_jump_ratio``
    The first-harmonic model's jump: the speed at which the symmetric one-harmonic cycle
    loses stability to the flap-dominated mode near 10 Hz, i.e. the equivalent linear system
    with the flap spring frozen at the cycle's describing-function gain N(V) gets a second
    neutral root (:func:`secondary_crossing`), against the same range. The note gives the
    other first-harmonic landmarks: the low branch neither ends nor folds nor loses its own
    (Loeb) stability up to 0.65 U_F, and the high-frequency branch appears at its fold.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from aeroservo.analysis.harmonic import (
    FloquetStability,
    HarmonicSolution,
    LCOBranch,
    MultiHarmonicSolution,
    continue_branch,
    harmonic_balance,
    multi_harmonic_balance,
)
from aeroservo.analysis.harmonic.floquet import cycle_monodromy
from aeroservo.analysis.harmonic.multi_continuation import MultiBranch, continue_multi_branch
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.models.conner import FLAP, ConnerSection
from aeroservo.nonlinear.lco import analyze_lco, first_harmonic
from aeroservo.validation.core import ValidationResult, upper_bound

__all__ = ["COMPARE_SPEEDS", "HarmonicComparison", "asymmetric_branch",
           "compare_with_simulation", "harmonic_rows", "high_branch", "low_branch",
           "secondary_crossing", "symmetry_breaking"]

#: speeds (U/U_F) of the comparison with the time simulation (0.20-0.50 U_F)
COMPARE_SPEEDS = (0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50)
#: simulated time from the harmonic cycle (s); the second half is analysed
DURATION = 40.0
#: harmonics (orders 1..HARMONICS) of the balance compared with the simulation: the first
#: harmonic of the flap changes by 0.3 % from 5 to 9 (it is 12-14 % off with one)
HARMONICS = 5
#: the acceptance tolerances
TOL_FREQUENCY = 0.02
TOL_AMPLITUDE = 0.05
#: the low branch: its cycle at 0.30 U_F (guess: 4.8 Hz, 1.22 delta) continued within
#: these speeds (U/U_F)
BRANCH_BOUNDS = (0.10, 0.65)
#: the high-frequency branch is sought at this speed (U/U_F) from 11 Hz, 1.65 delta
HIGH_START = 0.60
#: the secondary crossing is sought in this speed range (U/U_F)
CROSSING_RANGE = (0.30, 0.65)
#: harmonics of the Floquet landmarks (symmetry breaking, end of the asymmetric branch), on
#: the RFA plant (the monodromy matrix needs the states)
FLOQUET_HARMONICS = 9
#: the symmetric cycle's stability is bracketed on these speeds (U/U_F), then bisected to
#: SYMMETRY_TOLERANCE
SYMMETRY_SPEEDS = (0.36, 0.40, 0.44)
SYMMETRY_TOLERANCE = 0.0025
#: the asymmetric cycle is seeded at this speed (U/U_F) with a mean 0.3 delta and a second
#: harmonic 0.3 delta (the simulated cycle's, 0.32 and 0.52 delta) and continued upwards
ASYMMETRIC_START = 0.50
#: a simulated cycle is asymmetric if its flap mean exceeds this fraction of delta
ASYMMETRY = 0.05


@dataclass(frozen=True)
class HarmonicComparison:
    """Harmonic balance and time simulation at one speed of the low branch."""

    u_over_uf: float
    harmonic: HarmonicSolution
    multi: MultiHarmonicSolution
    status: str
    frequency_hz: float
    beta_first_harmonic: float
    beta_half_peak_to_peak: float
    beta_mean: float = math.nan
    beta_second_harmonic: float = math.nan

    @property
    def frequency_error(self) -> float:
        """Of the balance with :data:`HARMONICS` harmonics."""
        return self.multi.frequency_hz / self.frequency_hz - 1.0

    @property
    def amplitude_error(self) -> float:
        """First harmonic of the balance with :data:`HARMONICS` harmonics."""
        return self.multi.amplitudes[0] / self.beta_first_harmonic - 1.0

    @property
    def frequency_error_one(self) -> float:
        """Of the one-harmonic balance (describing function)."""
        return self.harmonic.frequency_hz / self.frequency_hz - 1.0

    @property
    def amplitude_error_one(self) -> float:
        """Of the one-harmonic balance (describing function)."""
        return self.harmonic.amplitudes[0] / self.beta_first_harmonic - 1.0


def low_branch(section: ConnerSection, u_f: float, *, start: float = 0.30,
               direction: float = -1.0) -> LCOBranch:
    """The low-frequency branch from its cycle at ``start`` U/U_F, continued in speed
    downwards (``direction`` -1) or upwards within :data:`BRANCH_BOUNDS`."""
    d = section.params.delta
    return continue_branch(lambda v: section.harmonic_plant(v), start * u_f, frequency_hz=4.8,
                           amplitudes=[1.22 * d], bounds=(BRANCH_BOUNDS[0] * u_f,
                                                          BRANCH_BOUNDS[1] * u_f),
                           direction=direction, step=0.05, max_step=0.2,
                           case=f"conner1997 low branch from {start} U_F")


def high_branch(section: ConnerSection, u_f: float) -> LCOBranch:
    """The high-frequency branch from its cycle at :data:`HIGH_START` U/U_F, continued
    downwards through its fold."""
    d = section.params.delta
    return continue_branch(lambda v: section.harmonic_plant(v), HIGH_START * u_f,
                           frequency_hz=11.0, amplitudes=[1.65 * d],
                           bounds=(BRANCH_BOUNDS[0] * u_f, BRANCH_BOUNDS[1] * u_f),
                           direction=-1.0, step=0.05, max_step=0.2,
                           case=f"conner1997 high branch from {HIGH_START} U_F")


def compare_with_simulation(section: ConnerSection, u_f: float,
                            speeds: Sequence[float] = COMPARE_SPEEDS,
                            duration: float = DURATION) -> list[HarmonicComparison]:
    """Harmonic balance at each speed (U/U_F, warm-started from the previous one) and the
    time simulation started on its cycle (module notes)."""
    d = section.params.delta
    out = []
    guess = (4.8, 1.22 * d)
    for u in speeds:
        v = float(u) * u_f
        plant = section.harmonic_plant(v)
        hb = harmonic_balance(plant, frequency_hz=guess[0], amplitudes=[guess[1]],
                              case=f"conner1997 at {u} U_F")
        multi = multi_harmonic_balance(plant, hb, harmonics=HARMONICS,
                                       case=f"conner1997 at {u} U_F")
        guess = (hb.frequency_hz, hb.amplitudes[0])
        res = section.simulate(v, duration=duration, state=section.cycle_state(hb, v))
        lco = analyze_lco(res.t, res["beta"], output="beta")
        if lco.status != "lco" or lco.frequency_hz is None:
            out.append(HarmonicComparison(float(u), hb, multi, lco.status, math.nan, math.nan,
                                          lco.amplitude))
            continue
        mean, a1, _ = first_harmonic(res.t, res["beta"], lco.frequency_hz, lco.t_start,
                                     lco.t_end)
        _, a2, _ = first_harmonic(res.t, res["beta"], 2.0 * lco.frequency_hz, lco.t_start,
                                  lco.t_end)
        out.append(HarmonicComparison(float(u), hb, multi, lco.status,
                                      float(lco.frequency_hz), a1, lco.amplitude, mean, a2))
    return out


def secondary_crossing(section: ConnerSection, u_f: float,
                       speed_range: tuple[float, float] = CROSSING_RANGE, step: float = 0.05
                       ) -> tuple[float, float] | None:
    """Speed (U/U_F) and frequency (Hz) at which the equivalent linear system of the
    low-branch cycle gets a second neutral root: :math:`1 = H(\\omega_2) N(V)` with
    :math:`N(V)` the flap gain of the low-branch cycle at V (exact Theodorsen) and
    :math:`\\omega_2` away from the cycle's frequency. Bracketed on speeds ``step`` apart by
    the eigenvalues of the RFA plant closed by the frozen gain (an eigenvalue with positive
    real part other than the cycle's own, more than 20 % from its frequency), then solved
    on the exact matrix by Newton (``scipy.optimize.fsolve``) from the bracket's middle.
    None if no crossing is found in ``speed_range``."""
    d = section.params.delta
    guess = [4.8, 1.22 * d]

    def cycle(v: float) -> HarmonicSolution:
        sol = harmonic_balance(section.harmonic_plant(v), frequency_hz=guess[0],
                               amplitudes=[guess[1]], case=f"conner1997 at {v:.4g} m/s")
        guess[:] = [sol.frequency_hz, sol.amplitudes[0]]
        return sol

    def unstable(u: float) -> list[complex]:
        v = u * u_f
        sol = cycle(v)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            a = section.plant(v, "disconnected").feedback(
                {(f"M_{FLAP}", f"delta_{FLAP}"): sol.gains[0]}).A
        ev = np.linalg.eigvals(a)
        return [complex(e) for e in ev if e.real > 0.0 and e.imag > 0.0
                and abs(e.imag - sol.omega) > 0.2 * sol.omega]

    us = np.arange(speed_range[0], speed_range[1] + 0.5 * step, step)
    prev = None
    for u in us:
        found = unstable(float(u))
        if found and prev is not None:
            w2 = min(e.imag for e in found)
            mid = 0.5 * (prev + float(u))

            def residual(x: np.ndarray) -> list[float]:
                v = float(x[0]) * u_f
                r = 1.0 - complex(section.harmonic_plant(v).harmonic(float(x[1]))[0, 0]) \
                    * cycle(v).gains[0]
                return [r.real, r.imag]

            sol, _, ier, _ = scipy.optimize.fsolve(residual, [mid, w2], full_output=True,
                                                   xtol=1e-12)
            if ier != 1 or not prev <= sol[0] <= float(u):
                return None
            return float(sol[0]), float(sol[1]) / (2.0 * math.pi)
        prev = None if found else float(u)
    return None


def _symmetric_cycle(section: ConnerSection, u: float, u_f: float
                     ) -> tuple[MultiHarmonicSolution, FloquetStability]:
    d = section.params.delta
    plant = section.harmonic_plant(u * u_f, rfa=True)
    one = harmonic_balance(plant, frequency_hz=4.9, amplitudes=[1.1 * d],
                           case=f"conner1997 at {u:.4g} U_F")
    m = multi_harmonic_balance(plant, one, harmonics=FLOQUET_HARMONICS,
                               case=f"conner1997 at {u:.4g} U_F")
    return m, cycle_monodromy(m, plant)


def symmetry_breaking(section: ConnerSection, u_f: float
                      ) -> tuple[float, complex, complex] | None:
    """Speed (U/U_F) at which the symmetric low-branch cycle (harmonics
    1-:data:`FLOQUET_HARMONICS`, RFA plant) loses its Floquet stability (monodromy matrix,
    :func:`~aeroservo.analysis.harmonic.cycle_monodromy`): bracketed on
    :data:`SYMMETRY_SPEEDS`, bisected to :data:`SYMMETRY_TOLERANCE`; with the critical
    multipliers at the final bracket's ends (a real multiplier through +1: a pitchfork,
    the asymmetric cycles branch off). None if no change of stability is bracketed."""
    prev = None
    for u in SYMMETRY_SPEEDS:
        _, f = _symmetric_cycle(section, u, u_f)
        if prev is not None and prev[1].stable and not f.stable:
            lo, hi, flo, fhi = prev[0], u, prev[1], f
            while hi - lo > SYMMETRY_TOLERANCE:
                mid = 0.5 * (lo + hi)
                _, fm = _symmetric_cycle(section, mid, u_f)
                if fm.stable:
                    lo, flo = mid, fm
                else:
                    hi, fhi = mid, fm
            return 0.5 * (lo + hi), flo.critical, fhi.critical
        prev = (u, f)
    return None


def asymmetric_branch(section: ConnerSection, u_f: float, *, max_points: int = 12,
                      max_folds: int | None = 1) -> MultiBranch:
    """The asymmetric low-branch cycle (harmonics 1-:data:`FLOQUET_HARMONICS`, RFA plant),
    seeded at :data:`ASYMMETRIC_START` U/U_F with a mean and a second harmonic and continued
    upwards in speed by pseudo-arclength
    (:func:`~aeroservo.analysis.harmonic.multi_continuation.continue_multi_branch`) through
    its first fold (``max_folds``), with the Floquet multipliers of every point."""
    d = section.params.delta
    u0 = ASYMMETRIC_START
    plant = section.harmonic_plant(u0 * u_f, rfa=True)
    one = harmonic_balance(plant, frequency_hz=5.0, amplitudes=[1.25 * d],
                           case=f"conner1997 at {u0} U_F")
    seed = np.zeros((1, FLOQUET_HARMONICS), dtype=complex)
    seed[0, :2] = (1.1 * d, 0.3 * d)
    start = multi_harmonic_balance(plant, one, harmonics=FLOQUET_HARMONICS,
                                   coefficients=seed, offsets=np.array([0.3 * d]),
                                   case=f"conner1997 asymmetric cycle at {u0} U_F")
    return continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), start,
                                 u0 * u_f, bounds=(0.3 * u_f, BRANCH_BOUNDS[1] * u_f),
                                 direction=1.0, step=0.002, max_step=0.01,
                                 max_points=max_points, max_folds=max_folds,
                                 case="conner1997 asymmetric low branch")


def harmonic_rows(case: str, section: ConnerSection, u_f: float,
                  fold_range: tuple[float, float], jump_range: tuple[float, float]
                  ) -> list[ValidationResult]:
    """The five harmonic-balance rows of the case (module notes)."""
    d = section.params.delta
    rows = compare_with_simulation(section, u_f)

    def worst(errors: list[float]) -> float:
        return max(abs(e) for e in errors) if all(math.isfinite(e) for e in errors) \
            else math.nan

    p_err = [r.harmonic.amplitudes[0] / r.beta_half_peak_to_peak - 1.0 for r in rows]
    detail = "; ".join(
        f"{r.u_over_uf:.2f}: sim {r.frequency_hz:.4f} Hz ({r.status}), first harmonic "
        f"{r.beta_first_harmonic / d:.4f} delta, half peak-to-peak "
        f"{r.beta_half_peak_to_peak / d:.4f} delta; {HARMONICS} harmonics "
        f"{r.multi.frequency_hz:.4f} Hz, {r.multi.amplitudes[0] / d:.4f} delta; one harmonic "
        f"{r.harmonic.frequency_hz:.4f} Hz, {r.harmonic.amplitudes[0] / d:.4f} delta"
        for r in rows)
    sim_note = (f"harmonic balance (exact Theodorsen; harmonics 1-{HARMONICS}, alternating "
                f"frequency-time) against the simulation started on the one-harmonic cycle "
                f"({DURATION:.0f} s, second half analysed) at U/U_F = "
                f"{', '.join(f'{u:.2f}' for u in COMPARE_SPEEDS)}")
    out = [
        upper_bound(case, "harmonic_frequency_error_max",
                    worst([r.frequency_error for r in rows]), TOL_FREQUENCY, "-",
                    note=(f"{sim_note}; one harmonic: "
                          f"{worst([r.frequency_error_one for r in rows]):.4f}; {detail}")),
        upper_bound(case, "harmonic_beta_amplitude_error_max",
                    worst([r.amplitude_error for r in rows]), TOL_AMPLITUDE, "-",
                    note=(f"first harmonic of the flap rotation, the balance's (harmonics "
                          f"1-{HARMONICS}) over the simulation's (chosen before comparing: "
                          "the quantity both represent); the simulated flap's mean and "
                          "second harmonic over delta: "
                          + ", ".join(f"{r.u_over_uf:.2f}: {r.beta_mean / d:+.3f}, "
                                      f"{r.beta_second_harmonic / d:.3f}" for r in rows)
                          + " (where they are not 0 the simulated cycle is asymmetric, past "
                          "a symmetry-breaking bifurcation of the symmetric cycle, and the "
                          "balance, started symmetric, is the symmetric cycle)")),
        upper_bound(case, "harmonic1_beta_amplitude_error_max",
                    worst([r.amplitude_error_one for r in rows]), TOL_AMPLITUDE, "-",
                    note=(f"the one-harmonic balance (describing function) over the simulated "
                          f"first harmonic; over the half peak-to-peak the errors are "
                          f"{', '.join(f'{e:+.3f}' for e in p_err)}; the flap motion is "
                          "nearly triangular (free flight across the gap between short "
                          "contacts with the spring), which one harmonic cannot represent")),
    ]
    # the fold of the low branch
    down = low_branch(section, u_f, direction=-1.0)
    mid, half = 0.5 * (fold_range[0] + fold_range[1]), 0.5 * (fold_range[1] - fold_range[0])
    if down.folds:
        f0 = down.folds[0]
        fold = f0.parameter / u_f
        fold_note = (f"pseudo-arclength continuation of the low branch from 0.30 U_F down: "
                     f"fold at {f0.parameter:.4f} m/s, {f0.solution.frequency_hz:.3f} Hz, "
                     f"beta {f0.solution.amplitudes[0] / d:.4f} delta, N = "
                     f"{-f0.solution.gains[0] / section.params.K_beta:.4f} K_beta; stable "
                     f"above it, unstable below (the unstable part ends at the K_beta = 0 "
                     f"flutter point, {down.values[-1] / u_f:.4f} U_F)")
    else:
        fold, fold_note = math.nan, f"no fold found on the low branch ({down.stop})"
    out.append(ValidationResult(case, "harmonic_lco_fold_ratio", fold, round(mid, 12),
                                round(half, 12), "U/U_F", absolute=True, note=fold_note))
    # the jump
    up = low_branch(section, u_f, direction=1.0)
    loeb = all(s.stable for s in up.solutions)
    try:
        high = high_branch(section, u_f)
        hf = high.folds[0] if high.folds else None
    except ModelError:
        hf = None
    crossing = secondary_crossing(section, u_f)
    mid, half = 0.5 * (jump_range[0] + jump_range[1]), 0.5 * (jump_range[1] - jump_range[0])
    jump1 = math.nan if crossing is None else crossing[0]
    note = ("one harmonic (describing function): the low branch continued up to "
            f"{up.values[-1] / u_f:.3f} U_F has no fold and is "
            f"{'stable (Loeb) all along' if loeb else 'not stable all along'}; ")
    note += ("the high-frequency branch appears at its fold at "
             f"{hf.parameter / u_f:.4f} U_F ({hf.solution.frequency_hz:.3f} Hz, beta "
             f"{hf.solution.amplitudes[0] / d:.3f} delta); " if hf is not None else
             "the high-frequency branch's fold was not found; ")
    note += ("the low-branch cycle loses stability to the flap mode at "
             f"{crossing[1]:.3f} Hz at {crossing[0]:.4f} U_F (equivalent linear system with "
             "the flap gain frozen at N(V)): the one-harmonic jump"
             if crossing is not None else "no secondary crossing found")
    note += ("; a symmetric one-harmonic cycle misses the symmetry breaking of the low "
             "branch (harmonic_symmetry_breaking_ratio) and the asymmetric branch's fold "
             "(harmonic_branch_jump_ratio)")
    # the multi-harmonic landmarks (Floquet stability by the monodromy matrix, RFA plant)
    kk = FLOQUET_HARMONICS
    sym = symmetry_breaking(section, u_f)
    sims = [r for r in rows if r.status == "lco"]
    asym = [r for r in sims if abs(r.beta_mean) > ASYMMETRY * d]
    first = min((r.u_over_uf for r in asym), default=math.nan)
    last = max((r.u_over_uf for r in sims if r.u_over_uf < first and
                abs(r.beta_mean) <= ASYMMETRY * d), default=math.nan)
    if sym is not None and math.isfinite(first + last):
        sym_note = (f"harmonics 1-{kk} on the RFA plant, the symmetric low-branch cycle's "
                    f"Floquet multipliers (monodromy matrix of the piecewise-linear flow): "
                    f"stable below {sym[0]:.4f} U_F (critical multiplier {sym[1]:.4f}), "
                    f"unstable above (critical multiplier {sym[2]:.4f}: a real multiplier "
                    "through +1, a pitchfork: the asymmetric cycles branch off); against the "
                    f"simulated cycles above (flap mean over delta beyond {ASYMMETRY}): "
                    f"symmetric at {last:.2f}, asymmetric at {first:.2f} U_F")
        out.append(ValidationResult(case, "harmonic_symmetry_breaking_ratio", sym[0],
                                    round(0.5 * (first + last), 12),
                                    round(0.5 * (first - last), 12), "U/U_F",
                                    absolute=True, note=sym_note))
    else:
        out.append(ValidationResult(case, "harmonic_symmetry_breaking_ratio", math.nan,
                                    None, None, "U/U_F",
                                    note="no symmetry breaking found (harmonic balance or "
                                         "simulation)"))
    try:
        branch = asymmetric_branch(section, u_f)
    except ModelError as err:
        branch, why = None, str(err)
    if branch is not None and branch.folds:
        jump = branch.folds[0]
        i = branch.fold_points[0]
        before, after = branch.stability[:i], branch.stability[i:]
        jump_note = (f"harmonics 1-{kk} on the RFA plant: the asymmetric low-branch cycle "
                     f"(seeded at {ASYMMETRIC_START} U_F, pseudo-arclength in speed) ends at "
                     f"a fold at {jump / u_f:.4f} U_F "
                     f"({branch.fold_solutions[0].frequency_hz:.4f} Hz, flap first harmonic "
                     f"{branch.fold_solutions[0].amplitudes[0] / d:.3f} delta, mean "
                     f"{abs(branch.fold_solutions[0].offsets[0]) / d:.3f} delta); Floquet "
                     f"stable before it ({'all' if all(f.stable for f in before) else 'not all'}"
                     f" of {len(before)} points, critical multiplier "
                     f"{abs(before[0].critical):.3f} to {abs(before[-1].critical):.3f})")
        jump_note += (f", the returning part unstable (critical multiplier "
                      f"{abs(after[-1].critical):.3f})" if after else "")
        jump_note += ("; past it no stable low-frequency cycle is left (the time simulation "
                      "reaches the high branch by the plunge RMS drop, branch_switch_ratio, "
                      "at about 0.53 U_F); " + note)
    else:
        jump = math.nan
        jump_note = ("no fold of the asymmetric branch found"
                     + (f" ({why})" if branch is None else f" ({branch.stop})") + "; " + note)
    out.append(ValidationResult(case, "harmonic_branch_jump_ratio", jump / u_f,
                                round(mid, 12), round(half, 12), "U/U_F", absolute=True,
                                note=jump_note))
    out.append(ValidationResult(case, "harmonic1_branch_jump_ratio", jump1, round(mid, 12),
                                round(half, 12), "U/U_F", absolute=True,
                                note="the one-harmonic model's jump; " + note))
    return out
