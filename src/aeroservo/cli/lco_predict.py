"""``aeroservo lco predict MODEL|CASE``: LCO branches by harmonic balance and continuation.

A model name selects a *branch builder* (:data:`BUILDERS`, :func:`register_builder`): a
function ``(request) -> list[NamedBranch]`` that computes the branches of that model over
the requested speed range. ``conner1997`` (the typical section) is built in; other models
(aircraft and case files) go to :func:`aircraft_branches` (the aircraft's harmonic-balance
plant, :mod:`aeroservo.studies.lco_prediction`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from aeroservo._atomic import atomic_files
from aeroservo.cli.app import console, json_text, option_number
from aeroservo.cli.lco import lco_app
from aeroservo.errors import ModelError

__all__ = ["BUILDERS", "NamedBranch", "PredictRequest", "aircraft_branches", "predict",
           "register_builder"]

#: the typical section's flutter speed (flap connected), the U_F of --ratio (m/s)
CONNER_U_F = 23.9


@dataclass(frozen=True)
class PredictRequest:
    """What ``lco predict`` asks a builder for: the model, the speed range (m/s), the
    free-play half-gap (rad, None: the model's), the harmonics and the free-play preload
    (a constant hinge moment in the model's unit; conner1997: N m per metre of span)."""

    model: str
    speed_min: float
    speed_max: float
    gap: float | None
    harmonics: int = 1
    preload: float = 0.0
    #: confirm every branch point's stability by a time simulation from its cycle
    confirm: bool = False


@dataclass(frozen=True)
class NamedBranch:
    """A computed branch (:class:`~aeroservo.analysis.harmonic.LCOBranch`) with a name, a
    note (how it was made) and, with K > 1 harmonics, the balance with harmonics 1..K at
    each point (:class:`~aeroservo.analysis.harmonic.MultiHarmonicSolution`, or the reason
    it failed, a string)."""

    name: str
    branch: object
    note: str = ""
    multi: tuple = ()
    #: with ``confirm``: per point, the :class:`~aeroservo.studies.lco_confirm.CycleCheck`
    checks: tuple = ()


Builder = Callable[[PredictRequest], tuple[list[NamedBranch], dict]]

#: model name -> branch builder
BUILDERS: dict[str, Builder] = {}


def register_builder(name: str, builder: Builder) -> None:
    """Make ``aeroservo lco predict NAME`` use ``builder``."""
    BUILDERS[name] = builder


def aircraft_branches(request: PredictRequest) -> tuple[list[NamedBranch], dict]:
    """Aircraft models and case files: the scenario's LCO branch over the speed
    range by :func:`aeroservo.studies.lco_prediction.predict_lco` (a case file's model,
    free play, trim, controller and scenario; a model: the open-loop step of the paper's
    Fig. 4 with 0.5 deg half-gaps), continued from the case's first speed (a model: 25 m/s)
    brought into the range, on the tabulated GAFs; ``--harmonics K``: every point also with
    harmonics 1..K."""
    from aeroservo.studies.lco_prediction import predict_lco

    if request.preload != 0.0:
        raise ModelError("lco predict: --preload applies to conner1997; an aircraft's "
                         "preloads are case-file keys ([freeplay] preload_right_Nm, "
                         "preload_left_Nm)")
    gap_deg = None if request.gap is None else math.degrees(request.gap)
    pred = predict_lco(request.model, branch=(request.speed_min, request.speed_max),
                       gap_deg=gap_deg, branch_harmonics=request.harmonics,
                       confirm=request.confirm)
    br = pred.branch
    start = min(max(pred.speeds[0], request.speed_min), request.speed_max)
    note = f"{pred.scenario}, {pred.aero}, continued from {start:.4g} m/s ({br.stop})"
    bp = pred.elements[0].breakpoints
    return [NamedBranch(pred.scenario, br, note, pred.branch_multi, pred.branch_checks)], {
        "u_f": None, "gap_deg": math.degrees(0.5 * (bp[-1] - bp[0])),
        "element": pred.elements[0].output, "elements": [e.output for e in pred.elements],
        "outputs": list(br.solutions[0].outputs), "scenario": pred.scenario,
        "aerodynamics": pred.aero}


def _conner_branches(request: PredictRequest) -> tuple[list[NamedBranch], dict]:
    """The Conner section's low-frequency branch (from its cycle at 0.30 U_F, or the nearest
    speed of the range, continued down and up) and the high-frequency one (from 0.60 U_F,
    when in range). Without preload they are computed for the model's gap and scaled to the
    requested one (:func:`~aeroservo.analysis.harmonic.scale_branch`: amplitude proportional
    to the gap, valid only without preload); with a flap preload (N m per metre of span, a
    fixed moment that does not scale with the gap) they are computed at the requested gap
    and preload, and the branch note says so."""
    from aeroservo.analysis.harmonic import (
        continue_branch,
        harmonic_balance,
        join_branches,
        multi_harmonic_balance,
        scale_branch,
    )
    from aeroservo.models.conner import build_conner

    section = build_conner()
    d = section.params.delta
    preload = float(request.preload)
    lo, hi = request.speed_min, request.speed_max
    try:
        section.plant(hi, "disconnected")
        section.plant(lo, "disconnected")
    except ModelError as exc:
        raise ModelError(f"lco predict: speed range {lo:g}-{hi:g} m/s: {exc}") from None
    if preload == 0.0:
        fam = section.harmonic_plant
        base = d                         # computed at the model's gap, then scaled
    else:
        base = d if request.gap is None else request.gap

        def fam(v: float, gap: float | None = None):
            return section.harmonic_plant(v, gap=base if gap is None else gap,
                                          preload=preload)
    out: list[NamedBranch] = []
    for name, u0, f0, a0 in (("low-frequency", 0.30, 4.8, 1.22), ("high-frequency", 0.60,
                                                                    11.0, 1.65)):
        start = min(max(u0 * CONNER_U_F, lo), hi)
        try:
            sol = harmonic_balance(fam(start), frequency_hz=f0, amplitudes=[a0 * base])
        except ModelError:
            continue
        if abs(sol.frequency_hz - f0) > 0.3 * f0:
            continue                     # another branch's cycle
        parts = {}
        for direction in (-1.0, 1.0):
            if (direction < 0 and start <= lo) or (direction > 0 and start >= hi):
                continue
            parts[direction] = continue_branch(
                fam, start, frequency_hz=sol.frequency_hz, amplitudes=list(sol.amplitudes),
                bounds=(lo, hi), direction=direction, step=0.05, max_step=0.2,
                case=f"conner1997 {name} branch")
        br = (join_branches(parts[-1.0], parts[1.0]) if len(parts) == 2
              else next(iter(parts.values())))
        note = f"continued from {start:.4g} m/s ({br.stop})"
        if preload != 0.0:
            note += (f"; flap preload {preload:g} N m/m: computed at the gap "
                     f"{math.degrees(base):.3f} deg (no gap scaling: it holds only without "
                     "preload)")
        elif request.gap is not None and request.gap != d:
            br = scale_branch(br, request.gap / d)
            note += (f"; computed for the model's gap {math.degrees(d):.3f} deg and scaled "
                     f"to {math.degrees(request.gap):.3f} deg (gap scaling)")
        multi: tuple = ()
        if request.harmonics > 1:
            gap = d if request.gap is None else request.gap
            found = []
            for v, sol in zip(br.values, br.solutions, strict=True):
                try:
                    found.append(multi_harmonic_balance(
                        fam(v, gap=gap), sol, harmonics=request.harmonics,
                        case=f"conner1997 at {v:.4g} m/s"))
                except ModelError as exc:
                    found.append(str(exc))
            multi = tuple(found)
        checks: tuple = ()
        if request.confirm:
            from aeroservo.studies.lco_confirm import confirm_conner_cycle

            checks = tuple(confirm_conner_cycle(section, sol, v, gap=request.gap,
                                                preload=preload)
                           for v, sol in zip(br.values, br.solutions, strict=True))
        out.append(NamedBranch(name, br, note, multi, checks))
    gap = d if request.gap is None else request.gap
    return out, {"u_f": CONNER_U_F, "gap_deg": math.degrees(gap), "element": "delta_flap",
                 "outputs": ["h", "alpha", "beta"], "preload_Nm_per_m": preload}


register_builder("conner1997", _conner_branches)


def _branch_doc(nb: NamedBranch, u_f: float | None) -> dict:
    br = nb.branch
    pts = []
    for v, s in zip(br.values, br.solutions, strict=True):
        pts.append({
            "speed": v, "u_over_uf": None if u_f is None else v / u_f,
            "frequency_hz": s.frequency_hz,
            "amplitudes_deg": {e: math.degrees(a) for e, a in zip(s.elements, s.amplitudes,
                                                                   strict=True)},
            "offsets_deg": {e: math.degrees(b) for e, b in zip(s.elements, s.offsets,
                                                                strict=True)},
            "outputs": {o: {"amplitude": a, "mean": m} for o, a, m in
                        zip(s.outputs, s.output_amplitudes, s.output_means, strict=True)},
            "stable": s.stable, "growth_rate": s.growth_rate})
        if nb.multi:
            m = nb.multi[len(pts) - 1]
            pts[-1]["harmonics"] = ({"error": m} if isinstance(m, str) else {
                "harmonics": m.harmonics, "frequency_hz": m.frequency_hz,
                "amplitudes_deg": {e: math.degrees(a) for e, a in zip(m.elements,
                                                                      m.amplitudes,
                                                                      strict=True)},
                "peak_deg": {e: math.degrees(float(np.max(np.abs(
                    m.waveform(j, np.linspace(0.0, 2.0 * math.pi, 721)) - m.offsets[j]))))
                    for j, e in enumerate(m.elements)},
                "stable": m.stable})
        if nb.checks:
            pts[-1]["confirmation"] = nb.checks[len(pts) - 1].as_dict()
    folds = [{"speed": f.parameter, "u_over_uf": None if u_f is None else f.parameter / u_f,
              "frequency_hz": f.solution.frequency_hz,
              "amplitudes_deg": [math.degrees(a) for a in f.solution.amplitudes]}
             for f in br.folds]
    return {"name": nb.name, "note": nb.note, "stop": br.stop, "points": pts, "folds": folds}


@lco_app.command()
def predict(
    model: Annotated[str, typer.Argument(help="'conner1997' (typical section), an "
                                              "aircraft model or a case file")],
    speed_min: Annotated[float, typer.Option(
        "--speed-min", help="lowest airspeed, m/s (or U/U_F with --ratio)")] = 3.0,
    speed_max: Annotated[float, typer.Option(
        "--speed-max", help="highest airspeed, m/s (or U/U_F with --ratio)")] = 15.0,
    ratio: Annotated[bool, typer.Option(
        "--ratio", help="the speeds are U/U_F (conner1997: U_F = 23.9 m/s)")] = False,
    gap_deg: Annotated[float | None, typer.Option(
        "--gap-deg", help="free-play half-gap, deg (default: the model's; conner1997 2.12)")
    ] = None,
    preload: Annotated[float, typer.Option(
        "--preload", help="conner1997: constant hinge moment on the flap, N m per metre of "
                          "span (positive in the sense of beta; default 0); the branches are "
                          "then computed at the gap, not scaled from the model's")] = 0.0,
    harmonics: Annotated[int, typer.Option(
        help="also solve every branch point with harmonics 1..K (first-harmonic amplitude, "
             "peak, stability; 1: only the describing function of the branch)")] = 1,
    confirm: Annotated[bool, typer.Option(
        "--confirm", help="simulate every branch point from its cycle and say whether the "
                          "motion stays on it (the stability the balance predicts)")] = False,
    plot: Annotated[str | None, typer.Option(
        help="write the branches' figure (PNG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """LCO branches by harmonic balance: amplitude and frequency against airspeed, stable and
    unstable parts (describing-function criterion), folds.

    The first-harmonic balance of the plant closed by its free-play elements, continued in
    speed by pseudo-arclength continuation (:mod:`aeroservo.analysis.harmonic`).
    conner1997: on the exact Theodorsen matrix; the low-frequency (about 5 Hz) and
    high-frequency (about 10-11 Hz) branches. With --harmonics K every point is also solved
    with harmonics 1..K (the flap's nearly triangular motion: one harmonic overestimates its
    first harmonic by 12-14 %, five harmonics are within 1 % of the time simulation). With
    --confirm every point is simulated from its cycle (exact event-driven simulation on the
    rational aerodynamics, :mod:`aeroservo.studies.lco_confirm`): stays, decays, grows,
    moves (to another cycle) or off-cycle (a start at the edge of the zone, not judged).
    """
    lo = option_number("lco predict", "--speed-min", speed_min, positive=True)
    hi = option_number("lco predict", "--speed-max", speed_max, positive=True)
    if not hi > lo:
        raise ModelError(f"lco predict: empty speed range: --speed-min {lo:g} must be below "
                         f"--speed-max {hi:g}")
    gap = None
    if gap_deg is not None:
        gap = math.radians(option_number("lco predict", "--gap-deg", gap_deg, positive=True,
                                         maximum=45.0, unit="deg"))
    load = option_number("lco predict", "--preload", preload, unit="N m/m")
    if not 1 <= harmonics <= 32:
        raise ModelError(f"lco predict: --harmonics: expected 1 to 32, got {harmonics}")
    builder = BUILDERS.get(model, aircraft_branches)
    if ratio:
        if model != "conner1997":
            raise ModelError("lco predict: --ratio needs a model with a reference flutter "
                             "speed U_F (conner1997)")
        lo, hi = lo * CONNER_U_F, hi * CONNER_U_F
    t0 = time.perf_counter()
    branches, info = builder(PredictRequest(model, lo, hi, gap, harmonics, preload=load,
                                            confirm=confirm))
    seconds = time.perf_counter() - t0
    u_f = info.get("u_f")
    with atomic_files(plot) as (plot_tmp,):
        if plot_tmp and branches:
            from aeroservo.plots import plot_lco_branches

            scale = 1.0 if u_f is None else 1.0 / u_f
            sims = [(c.speed, c.lco) for b in branches for c in b.checks
                    if c.lco is not None]
            plot_lco_branches([b.branch for b in branches], sims, path=plot_tmp,
                              amplitude_scale=180.0 / math.pi,
                              amplitude_label=f"{info.get('element', 'element')} amplitude, deg",
                              parameter_scale=scale,
                              parameter_label="U/U_F" if u_f else None,
                              names=[b.name for b in branches],
                              title=f"{model}: LCO branches by harmonic balance")
        elif plot_tmp:
            raise ModelError(f"lco predict: no LCO branch in {lo:g}-{hi:g} m/s: nothing to "
                             "plot")
    doc = {"model": model, "speed_range": [lo, hi], "seconds": seconds, **info,
           "branches": [_branch_doc(b, u_f) for b in branches]}
    if as_json:
        typer.echo(json_text(doc))
        return
    if not branches:
        console().print(f"{model}: no LCO branch found in {lo:g}-{hi:g} m/s")
        return
    for b in doc["branches"]:
        table = Table(title=f"{model}: {b['name']} branch ({b['note']})")
        cols = ["speed, m/s", "U/U_F", "frequency, Hz", "amplitude, deg", "stable"]
        if harmonics > 1:
            cols += [f"K={harmonics}: Hz", "first harmonic, deg", "peak, deg", "stable"]
        if confirm:
            cols += ["simulated", "agrees"]
        for c in cols:
            table.add_column(c, justify="right")
        for p in b["points"]:
            row = [f"{p['speed']:.4f}",
                   "" if p["u_over_uf"] is None else f"{p['u_over_uf']:.4f}",
                   f"{p['frequency_hz']:.4f}",
                   ", ".join(f"{v:.4f}" for v in p["amplitudes_deg"].values()),
                   "yes" if p["stable"] else "no"]
            m = p.get("harmonics")
            if m is not None and "error" in m:
                row += ["failed", "", "", ""]
            elif m is not None:
                row += [f"{m['frequency_hz']:.4f}",
                        ", ".join(f"{v:.4f}" for v in m["amplitudes_deg"].values()),
                        ", ".join(f"{v:.4f}" for v in m["peak_deg"].values()),
                        "yes" if m["stable"] else "no"]
            c = p.get("confirmation")
            if c is not None:
                row += [c["simulated"], {True: "yes", False: "NO", None: "-"}[c["agrees"]]]
            table.add_row(*row)
        console().print(table)
        for f in b["folds"]:
            console().print(f"fold at {f['speed']:.4f} m/s"
                            + ("" if f["u_over_uf"] is None else f" ({f['u_over_uf']:.4f} U_F)")
                            + f", {f['frequency_hz']:.4f} Hz, amplitude "
                            + ", ".join(f"{a:.4f}" for a in f["amplitudes_deg"]) + " deg")
