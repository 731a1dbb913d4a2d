"""Validation case ``conner1997``: the typical section with flap free play of Conner, Tang,
Dowell & Virgin (1997) (:mod:`aeroservo.models.conner`), with the aircraft's plant (Eq. 6),
free-play element (Eq. 10) and exact event-driven integrator (:mod:`aeroservo.nonlinear`).

The references are those of ``parameters.toml`` (its comments give their origin): the
published linear flutter point, quantities derived independently from the published model
(K_beta = 0 flutter frequency, settled LCO frequency by first-harmonic balance and
event-located integration, the bistable band), and the digitized experimental RMS, which the
3-DOF model is known to exceed in plunge (about 1.5-2 x; three independent implementations
agree), so plunge is compared for shape only.

Runs
----
Every LCO comes from a free-play simulation (:meth:`ConnerSection.simulate`, 100 s, the
second half analysed, :func:`~aeroservo.nonlinear.lco.lco_analysis`). The RMS series is
computed as a wind tunnel runs (:func:`wind_tunnel_sweep`): the speeds of the experiment
(``rms_*.csv``; the three files' speeds merged where they differ by less than
:data:`MERGE_TOLERANCE`) are stepped through upwards and then downwards, each speed
starting from the last state of the previous one; a speed whose response dies out leaves
the section at rest, and the next one starts again from the small disturbance (a release
from pitch alpha(0) = :data:`~aeroservo.models.conner.DISTURBANCE` times the half-gap, the
tunnel's ambient disturbance). The upward sweep also runs at U/U_F = 0.30 (the frequency
reference); the downward one continues below the lowest experimental speed in steps of
:data:`FOLD_STEP` until the cycle dies, which brackets the fold of the branch.

Quantities
----------
``linear_flutter_speed``, ``linear_flutter_frequency``
    Flap connected (K_beta everywhere): root locus of the state-space plant (Minimum-State
    RFA), against the published theory, 23.9 m/s (2 %) and 6.1 Hz (3 %);
    ``..._pk``: the same by the p-k method on the exact Theodorsen matrix (cross-check).
``disconnected_flutter_frequency``
    Flutter frequency of the disconnected plant (K_beta = 0, root locus), the frequency at
    which a small oscillation starts to grow inside the gap, against 4.21 Hz (3 %, derived).
``lco_frequency_at_0p30``
    Frequency of the settled LCO of the upward sweep at U/U_F = 0.30, against 4.77 Hz (3 %,
    derived by harmonic balance and event-located integration); the note adds the
    describing function on the exact Theodorsen matrix at that speed
    (:meth:`~aeroservo.models.conner.ConnerSection.harmonic_balance`).
``lco_onset_ratio``
    Lowest speed (U/U_F, U_F = 23.9 m/s, the reference that also normalizes the data) at
    which a release from the small disturbance does not die out: bisected to
    :data:`ONSET_TOLERANCE` between the upward sweep's last decaying and first sustained
    releases (status ``decaying``/``steady`` versus ``lco``, ``growing`` or ``irregular``),
    against 0.20-0.30 (``lco_onset_ratio_range``). This is the K_beta = 0 flutter speed.
``lco_fold_ratio``
    Lowest speed of a sustained LCO reached by stepping the speed down from an existing one
    (the downward sweep continued, then bisected to :data:`ONSET_TOLERANCE`, each run
    starting from the last sustained cycle), against 0.14-0.20 (``lco_fold_ratio_range``);
    the note gives the describing function's fold (:func:`lco_fold`).
``branch_switch_ratio``, ``branch_switch_ratio_down``
    Where the plunge RMS drops (the change from the low-frequency to the high-frequency LCO
    branch) sweeping up, and where it rises again sweeping down: bisected to
    :data:`DROP_TOLERANCE` between the consecutive sweep points across which the plunge RMS
    changes by more than 1 / :data:`DROP_FACTOR` (each run starting from the cycle before
    the switch); against the experiment's switch, between 0.556 and 0.579 U_F, within
    0.05 U_F (i.e. 0.506-0.629).
``plunge_rms_after_over_before_switch``
    Plunge RMS of the upward sweep's first run on the high-frequency branch over that of its
    last run on the low-frequency branch (the bisection's final bracket): at most 0.2 (a
    drop of at least 5 x; the experiment: 7.7 x).
``plunge_rms_ratio_min``, ``plunge_rms_ratio_max``
    Our plunge RMS over the experiment's at the experimental speeds in 0.30-0.80 U_F where
    both are on the same branch (see *compared points*): both within 0.4-2.5.
``rms_beta_max_error``, ``rms_alpha_max_error``
    Largest relative difference of the flap and pitch RMS from the experiment at the
    compared points at or above 0.30 U_F: at most 20 % and 30 %. Below 0.30 U_F (the
    K_beta = 0 flutter speed, ~0.28 U_F) the response depends on the disturbance (the
    bistable band) and the experiment's lowest point, 0.23 U_F, has a flap RMS of 0.27 x
    the gap, a cycle that hardly reaches the stops, which this model's stable cycles
    (reaching about 1.2 delta) cannot be; those points are listed in the note.

Compared points. At each experimental speed the LCO compared is the upward sweep's, or the
downward sweep's where the upward run dies out (the bistable band, where the experiment
shows an LCO and only the continued branch has one). A point is left out of the RMS
tolerances where the two sweeps hold different sustained cycles (hysteresis) or where our
branch differs from the experiment's, i.e. between our upward switch and the experiment's
(the experiment's branch is taken from its own plunge drop by the same
:data:`DROP_FACTOR`): the position of the switch is a quantity of its own.

series
    One row per experimental speed: ``rms_<output>`` (the compared LCO; beta and alpha
    divided by the total gap 2 delta = 4.24 deg, h in cm; 0 where no LCO), ``status``,
    ``frequency_hz`` and ``sweep`` of the compared run, ``rms_<output>_up`` /
    ``rms_<output>_down`` with ``status_up`` / ``status_down`` and ``frequency_hz_up`` /
    ``frequency_hz_down``, ``hysteresis`` (the sweeps differ), ``compared`` (the point
    counts in the RMS tolerances), ``exp_rms_<output>`` and ``rel_<output>`` (relative
    difference of the compared value; None where the experiment has no value); attached to
    the ``rms_beta_max_error`` result (:attr:`ValidationResult.series`), printed by
    ``aeroservo validate --json`` and drawn by ``--plot``
    (:func:`aeroservo.plots.plot_lco_rms`).

Data: ``conner1997/`` (``parameters.toml``, ``rms_beta.csv``, ``rms_alpha.csv``, ``rms_h.csv``)
of the validation data packaged with aeroservo (:mod:`aeroservo.validation.data`).
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import logging
import math
import time
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.models.conner import DISTURBANCE, ConnerSection, build_conner
from aeroservo.nonlinear.lco import LCO, lco_analysis
from aeroservo.validation.conner_harmonic import harmonic_rows
from aeroservo.validation.core import ValidationResult, register, upper_bound
from aeroservo.validation.data import directory as data_directory

__all__ = [
    "MERGE_TOLERANCE",
    "OUTPUTS",
    "BranchSwitch",
    "LCOPoint",
    "branch_switch",
    "compare_series",
    "conner_case",
    "data_dir",
    "experiment",
    "experiment_speeds",
    "experiment_switch",
    "lco_fold",
    "lco_onset",
    "lco_point",
    "normalized_rms",
    "sustained_fold",
    "wind_tunnel_sweep",
]

log = logging.getLogger(__name__)

CASE = "conner1997"
#: outputs of the LCO series, in the order of the plots
OUTPUTS = ("beta", "alpha", "h")
#: speeds (U/U_F) of the three experimental files closer than this are one test point
MERGE_TOLERANCE = 0.015
#: the onset and the fold are bisected to this width (U/U_F)
ONSET_TOLERANCE = 0.0025
#: the branch switch is bisected to this width (U/U_F)
DROP_TOLERANCE = 0.005
#: a branch switch: the plunge RMS changes by more than 1 / DROP_FACTOR between two speeds
DROP_FACTOR = 1.0 / 3.0
#: the downward sweep continues below the lowest experimental speed in these steps (U/U_F)
FOLD_STEP = 0.01
#: ... down to this speed at most (U/U_F)
FOLD_FLOOR = 0.05
#: the sweeps differ at a speed where an RMS differs by more than this (relative)
HYSTERESIS_TOLERANCE = 0.05
#: speed of the frequency reference (U/U_F)
FREQUENCY_SPEED = 0.30
#: plunge compared for shape over this range (U/U_F)
PLUNGE_RANGE = (0.30, 0.80)
#: plunge ratio (ours / experiment) accepted over PLUNGE_RANGE
PLUNGE_RATIO = (0.4, 2.5)
#: flap and pitch RMS compared at and above this speed (U/U_F), see the module notes
RMS_FROM = 0.30
#: tolerances of the relative RMS differences of flap and pitch
TOL_RMS = {"beta": 0.20, "alpha": 0.30}
#: the plunge must fall by at least this factor across the switch
MIN_DROP = 5.0
#: the switch within this distance (U/U_F) of the experiment's bracket
TOL_SWITCH = 0.05
#: statuses that count as a sustained oscillation (not dying out)
SUSTAINED = ("lco", "growing", "irregular")
TOL_FLUTTER_SPEED = 0.02
TOL_FLUTTER_FREQUENCY = 0.03
#: root-locus speeds, m/s
SPEEDS = np.linspace(3.0, 30.0, 136)
#: reference keys the case needs in parameters.toml [reference]
REFERENCE_KEYS = ("linear_flutter_speed", "linear_flutter_frequency_hz",
                  "disconnected_flutter_frequency_hz", "lco_frequency_at_0p30_hz",
                  "lco_onset_ratio_range", "lco_fold_ratio_range",
                  "harmonic_branch_jump_ratio_range")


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
    missing = [k for k in REFERENCE_KEYS if k not in ref]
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




def experiment_switch(exp: Mapping[str, tuple[np.ndarray, np.ndarray]]
                      ) -> tuple[float, float] | None:
    """The experiment's branch switch: the first pair of consecutive plunge points whose RMS
    falls below :data:`DROP_FACTOR` of the previous one, as (last speed before, first speed
    after) in U/U_F (None if the plunge never drops)."""
    u, h = exp["h"]
    order = np.argsort(u)
    u, h = u[order], h[order]
    for i in range(len(u) - 1):
        if h[i] > 0.0 and h[i + 1] < DROP_FACTOR * h[i]:
            return float(u[i]), float(u[i + 1])
    return None


# ---------------------------------------------------------------------------------------------
# LCO runs
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LCOPoint:
    """One free-play simulation: speed, the LCO analysis per output, the number of switching
    events, the time taken, how it started (``"release"`` from the small disturbance or
    ``"continued"`` from a previous cycle) and its last state (the start of the next speed
    of a sweep)."""

    u_over_uf: float
    speed: float
    lco: dict[str, LCO]
    events: int
    seconds: float
    start: str = "release"
    state: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def status(self) -> str:
        """The flap's status (the element's controlling signal)."""
        return self.lco["beta"].status

    @property
    def sustained(self) -> bool:
        """True unless the response dies out (see :data:`SUSTAINED`)."""
        return self.status in SUSTAINED

    @property
    def frequency_hz(self) -> float | None:
        """The flap's fundamental frequency (None without a whole cycle)."""
        f = self.lco["beta"].frequency_hz
        return None if f is None else float(f)


def lco_point(section: ConnerSection, u_over_uf: float, u_f: float,
              start: LCOPoint | None = None, **kw: float) -> LCOPoint:
    """Simulate at ``u_over_uf * u_f`` (:meth:`ConnerSection.simulate`, options ``kw``),
    from the last state of ``start`` (a run at another speed) or, if None, released from the
    small disturbance, and analyse h, alpha, beta
    (:func:`~aeroservo.nonlinear.lco.lco_analysis`)."""
    t0 = time.perf_counter()
    state = None if start is None else start.state
    if start is not None and state is None:
        raise ModelError(f"{CASE}: the run at U/U_F = {start.u_over_uf} kept no state to "
                         "start from")
    res = section.simulate(u_over_uf * u_f, state=state, return_states=True, **kw)
    lco = lco_analysis(res, list(OUTPUTS))
    last = None if res.x is None or res.status != "ok" else np.array(res.x[-1])
    return LCOPoint(float(u_over_uf), float(u_over_uf * u_f), lco, res.stats.events,
                    time.perf_counter() - t0, "release" if start is None else "continued",
                    last)


def normalized_rms(point: LCOPoint | None, name: str, gap: float) -> float:
    """RMS of output ``name`` in the data's normalization: beta and alpha divided by the total
    gap ``2 gap`` (rad), h in cm; 0 when the response dies out (no LCO) or there is no run."""
    if point is None or not point.sustained:
        return 0.0
    r = point.lco[name].rms
    return 100.0 * r if name == "h" else r / (2.0 * gap)


def wind_tunnel_sweep(section: ConnerSection, speeds: Sequence[float], u_f: float, *,
                      start: LCOPoint | None = None, stop_when_decayed: bool = False,
                      **kw: float) -> list[LCOPoint]:
    """Step through ``speeds`` (U/U_F, in the given order) as a wind tunnel does: each run
    starts from the last state of the previous one (the first from ``start``'s, or released
    from the small disturbance if None); after a run whose response dies out the section is
    at rest and the next run is released from the small disturbance again, unless
    ``stop_when_decayed`` (then the sweep ends with that run). ``kw``: options of
    :meth:`ConnerSection.simulate` (duration, dt, gap, disturbance)."""
    runs: list[LCOPoint] = []
    prev = start
    for u in speeds:
        run = lco_point(section, float(u), u_f, prev if prev is not None and prev.sustained
                        else None, **kw)
        runs.append(run)
        if not run.sustained and stop_when_decayed:
            break
        prev = run
    return runs


def lco_onset(section: ConnerSection, below: LCOPoint, above: LCOPoint, u_f: float,
              tolerance: float = ONSET_TOLERANCE) -> tuple[float, list[LCOPoint]]:
    """Bisect the speed between a release that dies out (``below``) and a sustained one
    (``above``) to ``tolerance`` (U/U_F), every run a release from the small disturbance.
    Returns the onset ratio (the final bracket's midpoint) and the runs."""
    if below.sustained or not above.sustained or below.u_over_uf >= above.u_over_uf:
        raise ModelError(f"{CASE}: the onset bracket [{below.u_over_uf}, {above.u_over_uf}] "
                         f"must go from a decaying ({below.status}) to a sustained "
                         f"({above.status}) response")
    lo, hi = below, above
    runs = []
    while hi.u_over_uf - lo.u_over_uf > tolerance:
        mid = lco_point(section, 0.5 * (lo.u_over_uf + hi.u_over_uf), u_f)
        runs.append(mid)
        if mid.sustained:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo.u_over_uf + hi.u_over_uf), runs


def sustained_fold(section: ConnerSection, last: LCOPoint, u_f: float, *,
                   step: float = FOLD_STEP, floor: float = FOLD_FLOOR,
                   tolerance: float = ONSET_TOLERANCE
                   ) -> tuple[float, list[LCOPoint]]:
    """The fold of the LCO branch continued downward from the sustained cycle ``last``: the
    speed is stepped down by ``step`` (U/U_F), each run starting from the previous cycle,
    until the response dies out, and the bracket is bisected to ``tolerance``, each run
    starting from the lowest sustained cycle. Returns the fold ratio (the final bracket's
    midpoint; nan if the cycle survives down to ``floor``) and the runs."""
    if not last.sustained:
        raise ModelError(f"{CASE}: the fold search must start from a sustained cycle, got "
                         f"{last.status} at U/U_F = {last.u_over_uf}")
    speeds = np.arange(last.u_over_uf - step, floor - 1e-12, -step)
    runs = wind_tunnel_sweep(section, speeds, u_f, start=last, stop_when_decayed=True)
    if not runs or runs[-1].sustained:
        return math.nan, runs
    hi = runs[-2] if len(runs) > 1 else last
    lo = runs[-1]
    while hi.u_over_uf - lo.u_over_uf > tolerance:
        mid = lco_point(section, 0.5 * (lo.u_over_uf + hi.u_over_uf), u_f, hi)
        runs.append(mid)
        if mid.sustained:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo.u_over_uf + hi.u_over_uf), runs


@dataclass(frozen=True)
class BranchSwitch:
    """A change of LCO branch in a sweep (:func:`branch_switch`).

    Attributes
    ----------
    ratio : the switch, U/U_F (midpoint of the final bracket).
    before, after : the runs of the final bracket, in sweep order.
    last_point, first_point : the sweep's runs on either side (its test points).
    runs : the bisection's runs.
    """

    ratio: float
    before: LCOPoint
    after: LCOPoint
    last_point: LCOPoint
    first_point: LCOPoint
    runs: tuple[LCOPoint, ...] = field(repr=False)


def branch_switch(section: ConnerSection, sweep: Sequence[LCOPoint], u_f: float,
                  tolerance: float = DROP_TOLERANCE) -> BranchSwitch | None:
    """Where a sweep changes LCO branch: the first pair of consecutive sustained runs whose
    plunge RMS changes by more than 1 / :data:`DROP_FACTOR`, bisected to ``tolerance``
    (U/U_F), every run starting from the last run on the branch before the switch (the side
    of a run is that of the geometric mean of the pair's plunge RMS). None if the sweep does
    not switch."""
    gap = section.params.delta
    for a, b in itertools.pairwise(sweep):
        if not (a.sustained and b.sustained):
            continue
        ha, hb = normalized_rms(a, "h", gap), normalized_rms(b, "h", gap)
        if min(ha, hb) < DROP_FACTOR * max(ha, hb):
            break
    else:
        return None
    level = math.sqrt(ha * hb)
    high_first = ha > hb
    before, after = a, b
    runs = []
    while abs(after.u_over_uf - before.u_over_uf) > tolerance:
        mid = lco_point(section, 0.5 * (before.u_over_uf + after.u_over_uf), u_f, before)
        runs.append(mid)
        on_before = mid.sustained and (normalized_rms(mid, "h", gap) > level) == high_first
        if on_before:
            before = mid
        else:
            after = mid
    return BranchSwitch(0.5 * (before.u_over_uf + after.u_over_uf), before, after, a, b,
                        tuple(runs))


def _differ(a: LCOPoint | None, b: LCOPoint | None, gap: float) -> bool:
    """True where two runs at one speed hold different responses (hysteresis)."""
    if a is None or b is None:
        return False
    if a.sustained != b.sustained:
        return True
    for name in OUTPUTS:
        ra, rb = normalized_rms(a, name, gap), normalized_rms(b, name, gap)
        if abs(ra - rb) > HYSTERESIS_TOLERANCE * max(abs(ra), abs(rb), 1e-300):
            return True
    return False


def compare_series(points: Sequence[Mapping], up: Sequence[LCOPoint],
                   down: Sequence[LCOPoint], gap: float, *, switch: float | None,
                   exp_switch: tuple[float, float] | None) -> list[dict]:
    """Rows of the RMS series (module notes, *series*) at the experimental test points
    ``points`` (:func:`experiment_speeds`) from the runs of the upward and downward sweeps
    at the same speeds; ``switch`` is our upward switch (U/U_F) and ``exp_switch`` the
    experiment's bracket (:func:`experiment_switch`)."""

    def at(runs: Sequence[LCOPoint], u: float) -> LCOPoint | None:
        return next((r for r in runs if abs(r.u_over_uf - u) < 1e-12), None)

    rows = []
    for p in points:
        u = float(p["u_over_uf"])
        ru, rd = at(up, u), at(down, u)
        hysteresis = _differ(ru, rd, gap)
        if ru is not None and ru.sustained:
            run, sweep = ru, "up"
        elif rd is not None and rd.sustained:
            run, sweep = rd, "down"
        else:
            run, sweep = ru, "up"
        ours_first = switch is None or u < switch
        exp_first = exp_switch is None or u <= exp_switch[0]
        row: dict = {"u_over_uf": u, "speed": None if run is None else run.speed,
                     "status": None if run is None else run.status,
                     "frequency_hz": None if run is None else run.frequency_hz,
                     "sweep": sweep}
        for label, r in (("up", ru), ("down", rd)):
            row[f"status_{label}"] = None if r is None else r.status
            row[f"frequency_hz_{label}"] = None if r is None else r.frequency_hz
        row["hysteresis"] = hysteresis
        row["compared"] = bool(run is not None and run.sustained and not hysteresis
                               and ours_first == exp_first)
        for name in OUTPUTS:
            ours = normalized_rms(run, name, gap)
            exp = p.get(name)
            row[f"rms_{name}"] = ours
            row[f"rms_{name}_up"] = normalized_rms(ru, name, gap)
            row[f"rms_{name}_down"] = normalized_rms(rd, name, gap)
            row[f"exp_rms_{name}"] = exp
            row[f"rel_{name}"] = (None if exp is None or exp == 0.0
                                  else (ours - exp) / exp)
        rows.append(row)
    return rows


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


# ---------------------------------------------------------------------------------------------
# The case
# ---------------------------------------------------------------------------------------------


def _first_flutter(points) -> tuple[float, float]:
    fl = [p for p in points if p.kind == "flutter" and p.bracketed]
    return (fl[0].speed, fl[0].frequency_hz) if fl else (math.nan, math.nan)


def _band(ref: Mapping, key: str) -> tuple[float, float]:
    """Midpoint and half-width of the reference range ``ref[key]`` (rounded to 1e-12, so
    that 0.20-0.30 reads 0.25 +- 0.05)."""
    lo, hi = (float(v) for v in ref[key])
    return round(0.5 * (lo + hi), 12), round(0.5 * (hi - lo), 12)


def _range(ref: Mapping, key: str) -> tuple[float, float]:
    lo, hi = (float(v) for v in ref[key])
    return lo, hi


def _fmt(x: float | None, spec: str = ".4f") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, spec)


@register(CASE, "Conner et al. (1997) typical section with flap free play: linear flutter, "
          "LCO frequency, onset, fold and branch switch, RMS against the experiment")
def conner_case() -> list[ValidationResult]:
    """Run the ``conner1997`` case (module docstring): about 50 runs of 100 s, some 20 s of
    computing on one core."""
    t_start = time.perf_counter()
    d = data_dir()
    ref = _reference(d / "parameters.toml")
    section = build_conner(d / "parameters.toml")
    gap = section.params.delta
    u_f = float(ref["linear_flutter_speed"])
    fit = section.fit_error()
    rfa_note = (f"Minimum-State RFA, {section.rfa.n_states} lag states, k <= "
                f"{section.k_max:.3g}, relative fit error {fit.relative_error:.2e}")

    # -- linear flutter
    v_ss, f_ss = _first_flutter(section.flutter(SPEEDS, "connected"))
    v_pk, f_pk = _first_flutter(section.pk(SPEEDS, "connected"))
    v_d, f_d = _first_flutter(section.flutter(SPEEDS, "disconnected"))
    f_ref = float(ref["linear_flutter_frequency_hz"])
    disc = (f"disconnected (K_beta = 0) flutter {v_d:.3f} m/s = {v_d / u_f:.4f} U_F at "
            f"{f_d:.3f} Hz")
    out = [
        ValidationResult(CASE, "linear_flutter_speed", v_ss, u_f, TOL_FLUTTER_SPEED, "m/s",
                         note=f"flap connected, root locus of Eq. 6; {rfa_note}"),
        ValidationResult(CASE, "linear_flutter_frequency", f_ss, f_ref, TOL_FLUTTER_FREQUENCY,
                         "Hz", note="flap connected, root locus of Eq. 6"),
        ValidationResult(CASE, "linear_flutter_speed_pk", v_pk, u_f, TOL_FLUTTER_SPEED, "m/s",
                         note="flap connected, p-k on the exact Theodorsen matrix"),
        ValidationResult(CASE, "linear_flutter_frequency_pk", f_pk, f_ref,
                         TOL_FLUTTER_FREQUENCY, "Hz",
                         note="flap connected, p-k on the exact Theodorsen matrix"),
        ValidationResult(CASE, "disconnected_flutter_frequency", f_d,
                         float(ref["disconnected_flutter_frequency_hz"]),
                         TOL_FLUTTER_FREQUENCY, "Hz",
                         note=f"{disc}, root locus of Eq. 6: the frequency at which a small "
                              "oscillation starts to grow inside the gap"),
    ]

    # -- the wind-tunnel sweeps
    exp = experiment(d)
    points = experiment_speeds(exp)
    u_exp = [float(p["u_over_uf"]) for p in points]
    up_speeds = sorted({*u_exp, FREQUENCY_SPEED})
    up = wind_tunnel_sweep(section, up_speeds, u_f)
    down = wind_tunnel_sweep(section, sorted(u_exp, reverse=True), u_f, start=up[-1])

    # -- LCO frequency at 0.30 U_F (upward sweep)
    r30 = next(r for r in up if r.u_over_uf == FREQUENCY_SPEED)
    f30 = r30.frequency_hz if r30.sustained and r30.frequency_hz is not None else math.nan
    try:
        hb = section.harmonic_balance(r30.speed)
        hb_note = (f"describing function on the exact Theodorsen matrix at this speed: "
                   f"{hb.frequency_hz:.3f} Hz, A = {hb.amplitude_ratio:.3f} delta, "
                   f"N = {hb.stiffness_ratio:.3f} K_beta")
    except ModelError as exc:
        hb_note = f"describing function: {exc}"
    out.append(ValidationResult(
        CASE, "lco_frequency_at_0p30", f30, float(ref["lco_frequency_at_0p30_hz"]),
        TOL_FLUTTER_FREQUENCY, "Hz",
        note=(f"upward sweep at U/U_F = {FREQUENCY_SPEED} ({r30.speed:.3f} m/s), status "
              f"{r30.status}, started {r30.start}; {hb_note}")))

    # -- onset from the small disturbance (upward sweep's releases, bisected)
    onset_mid, onset_half = _band(ref, "lco_onset_ratio_range")
    first = next((i for i, r in enumerate(up) if r.sustained), None)
    if first is None or first == 0:
        onset = math.nan
        onset_note = ("no sustained response at any speed of the upward sweep" if first is None
                      else "sustained already at the lowest speed of the upward sweep")
    else:
        onset, _ = lco_onset(section, up[first - 1], up[first], u_f)
        onset_note = (f"onset {onset * u_f:.3f} m/s, bisected to {ONSET_TOLERANCE} U/U_F, "
                      f"releases from alpha(0) = {DISTURBANCE} delta; {disc}")
    out.append(ValidationResult(
        CASE, "lco_onset_ratio", onset, onset_mid, onset_half,
        "U/U_F", absolute=True, note=f"U_F = {u_f} m/s (reference); {onset_note}"))

    # -- the fold of the branch continued downward
    fold_mid, fold_half = _band(ref, "lco_fold_ratio_range")
    stretch = list(itertools.takewhile(lambda r: r.sustained, down))
    if stretch:
        fold, fold_runs = sustained_fold(section, stretch[-1], u_f)
        lowest = min(r.u_over_uf for r in [stretch[-1], *fold_runs] if r.sustained)
        fold_note = (f"downward sweep continued from U/U_F = {stretch[-1].u_over_uf:.4f} in "
                     f"steps of {FOLD_STEP}, bisected to {ONSET_TOLERANCE}, each run from the "
                     f"previous cycle: lowest sustained cycle at {lowest:.4f} U_F")
    else:
        fold, fold_note = math.nan, "the downward sweep holds no sustained cycle"
    try:
        v_fold, n_fold, f_fold = lco_fold(section)
        fold_note += (f"; describing function (exact Theodorsen): fold at {v_fold:.3f} m/s = "
                      f"{v_fold / u_f:.4f} U_F, N = {n_fold:.4f} K_beta, {f_fold:.3f} Hz; "
                      "experiment: LCO from about 0.23 U_F")
    except ModelError as exc:
        fold_note += f"; describing-function fold not found: {exc}"
    out.append(ValidationResult(
        CASE, "lco_fold_ratio", fold, fold_mid, fold_half,
        "U/U_F", absolute=True, note=fold_note))

    # -- the branch switch, up and down
    exp_sw = experiment_switch(exp)
    sw_up = branch_switch(section, up, u_f)
    sw_down = branch_switch(section, down, u_f)
    if exp_sw is None:
        raise ModelError(f"{CASE}: the experimental plunge RMS has no drop (rms_h.csv)")
    sw_ref = round(0.5 * (exp_sw[0] + exp_sw[1]), 12)
    sw_tol = round(TOL_SWITCH + 0.5 * (exp_sw[1] - exp_sw[0]), 12)
    exp_note = f"experiment between {exp_sw[0]:.4f} and {exp_sw[1]:.4f} U_F"
    for name, sw, way in (("branch_switch_ratio", sw_up, "sweeping up"),
                          ("branch_switch_ratio_down", sw_down, "sweeping down")):
        if sw is None:
            val, note = math.nan, f"no change of branch {way}"
        else:
            val = sw.ratio
            note = (f"plunge RMS changes branch {way} between U/U_F = "
                    f"{sw.before.u_over_uf:.4f} ({_fmt(sw.before.frequency_hz, '.3f')} Hz) and "
                    f"{sw.after.u_over_uf:.4f} ({_fmt(sw.after.frequency_hz, '.3f')} Hz); "
                    f"{exp_note}, tolerance {TOL_SWITCH} U_F beyond it")
        out.append(ValidationResult(CASE, name, val, sw_ref, sw_tol, "U/U_F", absolute=True,
                                    note=note))
    h_exp = dict(zip(*(a.tolist() for a in exp["h"]), strict=True))
    if sw_up is None:
        drop, drop_note = math.nan, "no change of branch sweeping up"
    else:
        h_last = normalized_rms(sw_up.last_point, "h", gap)
        h_first = normalized_rms(sw_up.first_point, "h", gap)
        drop = h_first / h_last if h_last > 0.0 else math.nan
        drop_note = (f"plunge RMS {h_last:.4f} cm at U/U_F = {sw_up.last_point.u_over_uf:.4f} "
                     f"({sw_up.last_point.status}), {h_first:.4f} cm at "
                     f"{sw_up.first_point.u_over_uf:.4f} (a drop of "
                     f"{_fmt(1.0 / drop if drop > 0 else math.nan, '.2f')} x); experiment "
                     f"{h_exp[exp_sw[0]]:.4f} cm at {exp_sw[0]:.4f}, {h_exp[exp_sw[1]]:.4f} cm "
                     f"at {exp_sw[1]:.4f} ({h_exp[exp_sw[0]] / h_exp[exp_sw[1]]:.2f} x); "
                     f"across the bisection's final bracket ({sw_up.before.u_over_uf:.4f}, "
                     f"{sw_up.after.u_over_uf:.4f}): "
                     f"{normalized_rms(sw_up.before, 'h', gap):.4f} to "
                     f"{normalized_rms(sw_up.after, 'h', gap):.4f} cm (the low-frequency "
                     "branch is irregular next to the switch)")
    out.append(upper_bound(CASE, "plunge_rms_after_over_before_switch", drop, 1.0 / MIN_DROP,
                           "-", note=f"upward sweep, the test points on either side of the "
                                     f"switch: {drop_note}"))

    # -- RMS against the experiment
    rows = compare_series(points, up, down, gap, switch=None if sw_up is None else sw_up.ratio,
                          exp_switch=exp_sw)
    left_out = [r for r in rows if not r["compared"]]
    lo_note = ", ".join(f"{r['u_over_uf']:.4f} ({'hysteresis' if r['hysteresis'] else 'branch'})"
                        for r in left_out if r["status"] is not None and r["rms_h"] > 0.0)
    plunge = [(r["u_over_uf"], r["rms_h"] / r["exp_rms_h"]) for r in rows
              if r["compared"] and r["exp_rms_h"] and
              PLUNGE_RANGE[0] <= r["u_over_uf"] <= PLUNGE_RANGE[1]]
    mid, half = 0.5 * (PLUNGE_RATIO[0] + PLUNGE_RATIO[1]), 0.5 * (PLUNGE_RATIO[1] - PLUNGE_RATIO[0])
    ratios = [q for _, q in plunge]
    p_note = (f"ours / experiment at {len(plunge)} points in {PLUNGE_RANGE[0]}-"
              f"{PLUNGE_RANGE[1]} U_F on the same branch: "
              + ", ".join(f"{u:.3f}: {q:.2f}" for u, q in plunge)
              + f"; accepted {PLUNGE_RATIO[0]}-{PLUNGE_RATIO[1]} (the 3-DOF model is known to "
              "give 1.3-2 x the experimental plunge)"
              + (f"; left out (other branch than the experiment's, or hysteresis): {lo_note}"
                 if lo_note else ""))
    out += [
        ValidationResult(CASE, "plunge_rms_ratio_min", min(ratios) if ratios else math.nan,
                         mid, half, "-", absolute=True, note=p_note),
        ValidationResult(CASE, "plunge_rms_ratio_max", max(ratios) if ratios else math.nan,
                         mid, half, "-", absolute=True, note=p_note),
    ]
    for name, label in (("beta", "flap"), ("alpha", "pitch")):
        cmp = [r for r in rows if r["compared"] and r[f"rel_{name}"] is not None
               and r["u_over_uf"] >= RMS_FROM]
        low = [r for r in rows if r[f"rel_{name}"] is not None and r["u_over_uf"] < RMS_FROM]
        err = max(abs(r[f"rel_{name}"]) for r in cmp) if cmp else math.nan
        worst = max(cmp, key=lambda r: abs(r[f"rel_{name}"])) if cmp else None
        note = (f"{label} RMS / 4.24 deg at {len(cmp)} points from {RMS_FROM} U_F on the "
                f"experiment's branch; largest at U/U_F = "
                f"{_fmt(None if worst is None else worst['u_over_uf'])}; below {RMS_FROM} U_F "
                "(disturbance-dependent, not compared): "
                + ", ".join(f"{r['u_over_uf']:.4f}: {r[f'rel_{name}']:+.2f} ({r['sweep']} "
                            f"sweep)" for r in low))
        res = upper_bound(CASE, f"rms_{name}_max_error", err, TOL_RMS[name], "-", note=note)
        out.append(dataclasses.replace(res, series=tuple(rows)) if name == "beta" else res)
    # -- harmonic balance: against the simulation, the fold, the jump
    out += harmonic_rows(CASE, section, u_f, _range(ref, "lco_fold_ratio_range"),
                         _range(ref, "harmonic_branch_jump_ratio_range"))
    seconds = time.perf_counter() - t_start
    log.info("%s: %.1f s, %d runs", CASE, seconds, len(up) + len(down))
    return out
