"""Validation case ``conner1997``: the typical section with flap free play of Conner, Tang,
Dowell & Virgin (1997) (:mod:`aeroservo.models.conner`), with the aircraft's plant (Eq. 6),
free-play element (Eq. 10) and integrator.

Quantities
----------
``linear_flutter_speed``, ``linear_flutter_frequency``
    Flap connected (K_beta everywhere): root locus of the state-space plant (Minimum-State
    RFA), against the published theory, 23.9 m/s (2 %) and 6.1 Hz (3 %);
    ``..._pk``: the same by the p-k method on the exact Theodorsen matrix (cross-check).
``lco_onset_ratio``
    Lowest speed of a sustained oscillation, as a fraction of U_F = 23.9 m/s (the reference
    value, also the normalization of the experimental data), released from a small pitch
    disturbance (:data:`~aeroservo.models.conner.DISTURBANCE` times the half-gap): the speed
    is bisected between the highest experimental speed whose response decays and the lowest
    one whose response does not (status ``decaying`` versus ``growing``, ``lco`` or
    ``irregular``: an oscillation that grows inside the gap is bounded by the flap spring and
    ends on a limit cycle). Reference range 0.20-0.30 (``lco_onset_ratio_range``). This is
    the onset from a *small* disturbance, the K_beta = 0 flutter speed. The model is bistable
    below it: by the describing function (:func:`lco_fold`) stable cycles exist down to the
    fold of the branch (about 0.16 U_F), reached from a large enough disturbance (a release
    from alpha(0) = 3 delta settles on them at 0.18-0.27 U_F); the note gives the fold.
``lco_frequency_onset``
    Frequency of the settled LCO (status ``lco``) at the lowest speed where one was found in
    the onset search, against ``lco_frequency_at_onset_hz`` = 4.2 Hz (10 %). That reference
    is not a measured LCO frequency: ``parameters.toml`` marks it *derived*, as the frequency
    at which the K_beta = 0 linear system becomes unstable (about 6.5-6.7 m/s), i.e. the
    quantity of ``disconnected_flutter_frequency``. A settled cycle engages the flap spring
    during part of each period, so its frequency is above that one: the describing function
    on the exact Theodorsen matrix (:meth:`~aeroservo.models.conner.ConnerSection.
    harmonic_balance`, no RFA, no time integration), given in the note, puts the stable cycle
    at the onset speed at A = 1.22 delta, N = 0.088 K_beta, 4.78 Hz, which the simulation
    reproduces (4.75 Hz).
``disconnected_flutter_frequency``
    Flutter frequency of the disconnected plant (K_beta = 0, root locus), the frequency at
    which the oscillation starts to grow inside the gap, against the same 4.2 Hz (the
    quantity the reference was derived as).
series
    RMS of beta and alpha (divided by the total gap 2 delta = 4.24 deg) and of h (cm) of the
    settled response (second half of a 100 s record, whole cycles) at the speeds of the
    experimental data (``rms_*.csv``; the three files' speeds, merged where they differ by
    less than :data:`MERGE_TOLERANCE`), with the experiment and the relative differences;
    attached to the ``lco_onset_ratio`` result (:attr:`ValidationResult.series`), printed by
    ``aeroservo validate --json`` and drawn by ``--plot`` (:func:`aeroservo.plots.plot_lco_rms`).
    A response that decays has no LCO: its RMS is reported as 0. The speed at which our
    plunge RMS drops (change of LCO branch; experiment between 0.556 and 0.579 U_F) is
    bisected and given in the note.

Data: ``conner1997/`` (``parameters.toml``, ``rms_beta.csv``, ``rms_alpha.csv``, ``rms_h.csv``)
of the validation data packaged with aeroservo (:mod:`aeroservo.validation.data`).
"""

from __future__ import annotations

import csv
import itertools
import logging
import math
import time
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.models.conner import DISTURBANCE, ConnerSection, build_conner
from aeroservo.nonlinear.lco import LCO, lco_analysis
from aeroservo.validation.core import ValidationResult, register
from aeroservo.validation.data import directory as data_directory

__all__ = [
    "MERGE_TOLERANCE",
    "OUTPUTS",
    "LCOPoint",
    "conner_case",
    "data_dir",
    "experiment",
    "experiment_speeds",
    "lco_fold",
    "lco_onset",
    "lco_point",
    "lco_series",
    "normalized_rms",
    "plunge_drop",
]

log = logging.getLogger(__name__)

CASE = "conner1997"
#: outputs of the LCO series, in the order of the plots
OUTPUTS = ("beta", "alpha", "h")
#: speeds (U/U_F) of the three experimental files closer than this are one test point
MERGE_TOLERANCE = 0.015
#: the onset speed is bisected to this width (U/U_F)
ONSET_TOLERANCE = 0.0025
#: the plunge drop is bisected to this width (U/U_F)
DROP_TOLERANCE = 0.005
#: a drop: the plunge RMS falls below this fraction of its value at the previous speed
DROP_FACTOR = 1.0 / 3.0
#: statuses that count as a sustained oscillation (not dying out)
SUSTAINED = ("lco", "growing", "irregular")
TOL_FLUTTER_SPEED = 0.02
TOL_FLUTTER_FREQUENCY = 0.03
TOL_ONSET_FREQUENCY = 0.10
#: root-locus speeds, m/s
SPEEDS = np.linspace(3.0, 30.0, 136)


def data_dir() -> Path:
    """The packaged ``conner1997`` folder (:func:`aeroservo.validation.data.directory`)."""
    return data_directory(CASE)


def _reference(path: Path) -> dict:
    try:
        with path.open("rb") as fh:
            ref = tomllib.load(fh)["reference"]
    except (OSError, tomllib.TOMLDecodeError, KeyError) as exc:
        raise ModelError(f"{CASE}: cannot read the [reference] table of {path}: {exc}"
                         ) from exc
    need = ("linear_flutter_speed", "linear_flutter_frequency_hz", "lco_onset_ratio_range",
            "lco_frequency_at_onset_hz")
    missing = [k for k in need if k not in ref]
    if missing:
        raise ModelError(f"{CASE}: {path} [reference] lacks {missing}")
    return ref


def experiment(directory: str | Path | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The digitized experimental RMS, ``{"beta": (u_over_uf, rms), "alpha": ..., "h": ...}``
    from ``rms_<output>.csv`` (beta, alpha: RMS / 4.24 deg; h: RMS in cm)."""
    d = Path(directory) if directory is not None else data_dir()
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name in OUTPUTS:
        p = d / f"rms_{name}.csv"
        try:
            with p.open(newline="") as fh:
                rows = list(csv.DictReader(fh))
            u = np.array([float(r["u_over_uf"]) for r in rows])
            v = np.array([float(r["rms"]) for r in rows])
        except (OSError, KeyError, ValueError, TypeError) as exc:
            raise ModelError(f"{CASE}: cannot read {p} (columns u_over_uf, rms): {exc}"
                             ) from exc
        if u.size == 0 or not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            raise ModelError(f"{CASE}: {p} holds no finite data")
        out[name] = (u, v)
    return out


def experiment_speeds(exp: Mapping[str, tuple[np.ndarray, np.ndarray]],
                      tolerance: float = MERGE_TOLERANCE) -> list[dict]:
    """The experimental test points: the speeds of all files, sorted, merged into one point
    where consecutive ones differ by less than ``tolerance`` (the same run digitized in
    three figures); each point is ``{"u_over_uf": mean, "<output>": rms or None}``."""
    pts = sorted((float(u), name, float(v)) for name, (us, vs) in exp.items()
                 for u, v in zip(us, vs, strict=True))
    groups: list[list[tuple[float, str, float]]] = []
    for p in pts:
        if groups and p[0] - groups[-1][-1][0] < tolerance:
            groups[-1].append(p)
        else:
            groups.append([p])
    out = []
    for g in groups:
        row: dict = {"u_over_uf": float(np.mean([p[0] for p in g]))}
        for name in exp:
            vals = [p[2] for p in g if p[1] == name]
            row[name] = float(np.mean(vals)) if vals else None
        out.append(row)
    return out


# ---------------------------------------------------------------------------------------------
# LCO runs
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LCOPoint:
    """One free-play simulation: speed, the LCO analysis per output and the time taken."""

    u_over_uf: float
    speed: float
    lco: dict[str, LCO]
    events: int
    seconds: float

    @property
    def status(self) -> str:
        """The flap's status (the element's controlling signal)."""
        return self.lco["beta"].status

    @property
    def sustained(self) -> bool:
        """True unless the response dies out (see :data:`SUSTAINED`)."""
        return self.status in SUSTAINED


def lco_point(section: ConnerSection, u_over_uf: float, u_f: float, **kw: float) -> LCOPoint:
    """Simulate at ``u_over_uf * u_f`` (:meth:`ConnerSection.simulate`, options ``kw``) and
    analyse h, alpha, beta (:func:`~aeroservo.nonlinear.lco.lco_analysis`)."""
    t0 = time.perf_counter()
    res = section.simulate(u_over_uf * u_f, **kw)
    lco = lco_analysis(res, list(OUTPUTS))
    return LCOPoint(float(u_over_uf), float(u_over_uf * u_f), lco, res.stats.events,
                    time.perf_counter() - t0)


def normalized_rms(point: LCOPoint, name: str, gap: float) -> float:
    """RMS of output ``name`` in the data's normalization: beta and alpha divided by the total
    gap ``2 gap`` (rad), h in cm; 0 when the response dies out (no LCO)."""
    if not point.sustained:
        return 0.0
    r = point.lco[name].rms
    return 100.0 * r if name == "h" else r / (2.0 * gap)


def lco_series(section: ConnerSection, points: Sequence[Mapping], u_f: float
               ) -> tuple[list[dict], list[LCOPoint]]:
    """Our RMS at the experimental test points (:func:`experiment_speeds`), with the
    experiment and the relative differences (None where a value is missing or the
    experiment's is 0)."""
    gap = section.params.delta
    rows, runs = [], []
    for p in points:
        run = lco_point(section, p["u_over_uf"], u_f)
        runs.append(run)
        row: dict = {"u_over_uf": run.u_over_uf, "speed": run.speed, "status": run.status,
                     "frequency_hz": run.lco["beta"].frequency_hz}
        for name in OUTPUTS:
            ours = normalized_rms(run, name, gap)
            exp = p.get(name)
            row[f"rms_{name}"] = ours
            row[f"exp_rms_{name}"] = exp
            row[f"rel_{name}"] = (None if exp is None or exp == 0.0
                                  else (ours - exp) / exp)
        rows.append(row)
    return rows, runs


def lco_onset(section: ConnerSection, below: LCOPoint, above: LCOPoint, u_f: float,
              tolerance: float = ONSET_TOLERANCE) -> tuple[float, LCOPoint | None, list]:
    """Bisect the speed between a run that dies out (``below``) and a sustained one
    (``above``) to ``tolerance`` (U/U_F). Returns the onset ratio (the bracket's midpoint),
    the lowest-speed run whose status is ``lco`` (for the onset frequency; None if none) and
    all runs."""
    if below.sustained or not above.sustained or below.u_over_uf >= above.u_over_uf:
        raise ModelError(f"{CASE}: the onset bracket [{below.u_over_uf}, {above.u_over_uf}] "
                         f"must go from a decaying ({below.status}) to a sustained "
                         f"({above.status}) response")
    lo, hi = below, above
    runs = [lo, hi]
    while hi.u_over_uf - lo.u_over_uf > tolerance:
        mid = lco_point(section, 0.5 * (lo.u_over_uf + hi.u_over_uf), u_f)
        runs.append(mid)
        if mid.sustained:
            hi = mid
        else:
            lo = mid
    settled = sorted((r for r in runs if r.status == "lco"), key=lambda r: r.u_over_uf)
    return 0.5 * (lo.u_over_uf + hi.u_over_uf), (settled[0] if settled else None), runs


def lco_fold(section: ConnerSection, step: float = 0.0025, upto: float = 0.25
             ) -> tuple[float, float, float]:
    """Lowest speed of the describing-function branch of limit cycles (its fold): the minimum
    over N of the flutter speed of the section with flap stiffness N
    (:meth:`~aeroservo.models.conner.ConnerSection.equivalent_flutter`, exact Theodorsen),
    followed by continuation from N = 0 (the disconnected flutter point) in steps of ``step``
    K_beta up to ``upto`` K_beta and refined by a bounded scalar minimization. Returns
    (speed m/s, N/K_beta, frequency Hz). Cycles on the branch below the fold's N are unstable,
    above it stable."""
    from scipy.optimize import minimize_scalar

    v, f = section.equivalent_flutter(0.0, speed=6.7, frequency_hz=4.2)
    grid = [(0.0, v, f)]
    for kr in np.arange(step, upto + 0.5 * step, step):
        v, f = section.equivalent_flutter(float(kr), speed=v, frequency_hz=f)
        grid.append((float(kr), v, f))
    i = min(range(len(grid)), key=lambda j: grid[j][1])
    if i == 0 or i == len(grid) - 1:
        return grid[i][1], grid[i][0], grid[i][2]
    _, v0, f0 = grid[i]
    res = minimize_scalar(lambda kr: section.equivalent_flutter(kr, speed=v0,
                                                                frequency_hz=f0)[0],
                          bounds=(grid[i - 1][0], grid[i + 1][0]), method="bounded",
                          options={"xatol": 1e-7})
    v, f = section.equivalent_flutter(float(res.x), speed=v0, frequency_hz=f0)
    return v, float(res.x), f


def plunge_drop(section: ConnerSection, rows: Sequence[Mapping], u_f: float,
                tolerance: float = DROP_TOLERANCE) -> tuple[float | None, tuple[float, float]]:
    """Where our plunge RMS drops: the first pair of consecutive series points with
    ``rms_h`` falling below :data:`DROP_FACTOR` of the previous one, bisected (high/low by
    the geometric mean of the pair's values) to ``tolerance``. Returns the midpoint of the
    final bracket (None if no drop) and the bracket."""
    for a, b in itertools.pairwise(rows):
        ha, hb = a["rms_h"], b["rms_h"]
        if ha > 0.0 and hb < DROP_FACTOR * ha:
            break
    else:
        return None, (math.nan, math.nan)
    level = math.sqrt(ha * max(hb, 1e-300))
    lo, hi = a["u_over_uf"], b["u_over_uf"]
    gap = section.params.delta
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if normalized_rms(lco_point(section, mid, u_f), "h", gap) > level:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), (lo, hi)


# ---------------------------------------------------------------------------------------------
# The case
# ---------------------------------------------------------------------------------------------


def _first_flutter(points) -> tuple[float, float]:
    fl = [p for p in points if p.kind == "flutter" and p.bracketed]
    return (fl[0].speed, fl[0].frequency_hz) if fl else (math.nan, math.nan)


@register(CASE, "Conner et al. (1997) typical section with flap free play: linear flutter, "
          "LCO onset and RMS against the experiment")
def conner_case() -> list[ValidationResult]:
    """Run the ``conner1997`` case (module docstring). About 30-40 s."""
    t_start = time.perf_counter()
    d = data_dir()
    ref = _reference(d / "parameters.toml")
    section = build_conner(d / "parameters.toml")
    u_f = float(ref["linear_flutter_speed"])
    fit = section.fit_error()
    rfa_note = (f"Minimum-State RFA, {section.rfa.n_states} lag states, k <= "
                f"{section.k_max:.3g}, relative fit error {fit.relative_error:.2e}")

    # -- linear flutter
    v_ss, f_ss = _first_flutter(section.flutter(SPEEDS, "connected"))
    v_pk, f_pk = _first_flutter(section.pk(SPEEDS, "connected"))
    v_d, f_d = _first_flutter(section.flutter(SPEEDS, "disconnected"))
    out = [
        ValidationResult(CASE, "linear_flutter_speed", v_ss, u_f, TOL_FLUTTER_SPEED, "m/s",
                         note=f"flap connected, root locus of Eq. 6; {rfa_note}"),
        ValidationResult(CASE, "linear_flutter_frequency", f_ss,
                         float(ref["linear_flutter_frequency_hz"]), TOL_FLUTTER_FREQUENCY, "Hz",
                         note="flap connected, root locus of Eq. 6"),
        ValidationResult(CASE, "linear_flutter_speed_pk", v_pk, u_f, TOL_FLUTTER_SPEED, "m/s",
                         note="flap connected, p-k on the exact Theodorsen matrix"),
        ValidationResult(CASE, "linear_flutter_frequency_pk", f_pk,
                         float(ref["linear_flutter_frequency_hz"]), TOL_FLUTTER_FREQUENCY, "Hz",
                         note="flap connected, p-k on the exact Theodorsen matrix"),
    ]

    # -- LCO series at the experimental speeds
    exp = experiment(d)
    rows, runs = lco_series(section, experiment_speeds(exp), u_f)

    # -- onset: bisect between the last decaying and the first sustained experimental speed
    first = next((i for i, r in enumerate(runs) if r.sustained), None)
    lo_ref, hi_ref = (float(v) for v in ref["lco_onset_ratio_range"])
    mid_ref, half_ref = 0.5 * (lo_ref + hi_ref), 0.5 * (hi_ref - lo_ref)
    hb_note = ""
    if first is None or first == 0:
        onset, f_onset, u_settled = math.nan, math.nan, math.nan
        onset_note = ("no sustained response at any experimental speed" if first is None
                      else "sustained already at the lowest experimental speed")
    else:
        onset, settled, _ = lco_onset(section, runs[first - 1], runs[first], u_f)
        f_onset = (math.nan if settled is None or settled.lco["beta"].frequency_hz is None
                   else float(settled.lco["beta"].frequency_hz))
        u_settled = math.nan if settled is None else settled.u_over_uf
        hb_note = ""
        if settled is not None:
            try:
                hb = section.harmonic_balance(settled.speed)
                hb_note = (f"; describing function on the exact Theodorsen matrix at this "
                           f"speed: {hb.frequency_hz:.3f} Hz, A = {hb.amplitude_ratio:.3f} "
                           f"delta, N = {hb.stiffness_ratio:.3f} K_beta")
            except ModelError as exc:
                hb_note = f"; describing function: {exc}"
        onset_note = (f"bisected to {ONSET_TOLERANCE} U/U_F, release from alpha(0) = "
                      f"{DISTURBANCE} delta")
    drop, bracket = plunge_drop(section, rows, u_f)
    try:
        v_fold, n_fold, f_fold = lco_fold(section)
        fold_note = (f"describing function (exact Theodorsen): stable cycles exist from a "
                     f"large enough disturbance down to {v_fold:.3f} m/s = "
                     f"{v_fold / u_f:.4f} U_F (fold at N = {n_fold:.4f} K_beta, "
                     f"{f_fold:.3f} Hz); experiment: LCO from about 0.23 U_F")
    except ModelError as exc:
        fold_note = f"describing-function fold not found: {exc}"
    seconds = time.perf_counter() - t_start
    log.info("%s: %.1f s", CASE, seconds)
    disc = (f"disconnected (K_beta = 0) flutter {v_d:.3f} m/s = {v_d / u_f:.4f} U_F at "
            f"{f_d:.3f} Hz")
    drop_note = ("no plunge drop found" if drop is None else
                 f"plunge RMS drops at U/U_F = {drop:.4f} (between {bracket[0]:.4f} and "
                 f"{bracket[1]:.4f}; experiment between 0.5561 and 0.5789)")
    out += [
        ValidationResult(CASE, "lco_onset_ratio", onset, mid_ref, half_ref, "U/U_F",
                         absolute=True,
                         note=(f"U_F = {u_f} m/s (reference); onset {onset * u_f:.3f} m/s; "
                               f"{onset_note}; {disc}; {fold_note}; {drop_note}"),
                         series=tuple(rows)),
        ValidationResult(CASE, "lco_frequency_onset", f_onset,
                         float(ref["lco_frequency_at_onset_hz"]), TOL_ONSET_FREQUENCY, "Hz",
                         note=(f"settled LCO at U/U_F = {u_settled:.4f} (the flap spring is "
                               f"engaged during part of the cycle){hb_note}; the reference "
                               "4.2 Hz is derived from the K_beta = 0 linear system (its "
                               "flutter frequency, see disconnected_flutter_frequency), not "
                               "a measured LCO frequency")),
        ValidationResult(CASE, "disconnected_flutter_frequency", f_d,
                         float(ref["lco_frequency_at_onset_hz"]), TOL_ONSET_FREQUENCY, "Hz",
                         note=f"{disc}: the frequency at which the oscillation starts to grow "
                              "inside the gap at the onset"),
    ]
    return out
