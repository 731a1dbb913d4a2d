"""Command-line interface: ``aeroservo COMMAND ...``.

Only this module prints. Errors derived from :class:`AeroservoError` are reported as one line
on standard error, without a traceback, with exit code 2.
"""

from __future__ import annotations

import json
import sys
import time
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from aeroservo.errors import AeroservoError

app = typer.Typer(
    name="aeroservo",
    help="Aeroservoelastic models, flutter and free-play LCO simulation. SI units; "
    "frequencies in Hz unless stated.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_INPUT_ERROR = 2


@app.callback()
def _root() -> None:
    """Aeroservoelastic models, flutter and free-play LCO simulation (SI units)."""


def _console() -> Console:
    # wide tables when the output is not a terminal (files, pipes)
    return Console(highlight=False, width=None if sys.stdout.isatty() else 140)


@app.command()
def modes(
    model: Annotated[str, typer.Argument(help="built-in model name, e.g. 'uav'")] = "uav",
    n_modes: Annotated[
        int, typer.Option("--n-modes", "-n", help="modes per half model, rigid-body modes "
                          "included (default 17, as in the paper's Table 1)")
    ] = 17,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON instead of tables")] = False,
) -> None:
    """Natural frequencies (Hz) of the symmetric and antisymmetric half models: the Table-1
    comparison of the fictitious-mass (FM) method.

    Columns: FM modes (fictitious inertia on the actuator's relative rotation, soft actuator);
    FM-cleaned and direct solutions with the soft actuator (free play) and with the nominal
    one; and the same stiffness changes applied to plain bases computed without the
    fictitious mass.
    """
    from aeroservo.models.registry import get_model
    from aeroservo.structure.comparison import fm_comparison
    from aeroservo.structure.mass_properties import mass_properties

    uav = get_model(model)
    results = {}
    for sym in ("symmetric", "antisymmetric"):
        results[sym] = fm_comparison(
            uav.half(sym, "soft"), uav.actuator, [uav.fictitious_mass()],
            uav.params.k_nominal, n_modes,
        )
    mp = mass_properties(uav.full())
    if as_json:
        out = {"model": model}
        for sym, cmp in results.items():
            out[sym] = cmp.as_dict()
            out[sym]["summary"] = _summary(cmp)
        out["mass_properties"] = mp.as_dict()
        typer.echo(json.dumps(out, indent=1))
        return
    con = _console()
    p = uav.params
    con.print(f"[bold]{model}[/]: {n_modes} modes per half model; actuator soft "
              f"{p.k_soft:g} N m/rad, nominal {p.k_nominal:g} N m/rad; fictitious inertia "
              f"{p.fictitious_inertia:g} kg m^2")
    for sym, cmp in results.items():
        table = Table(title=f"{sym} half model, natural frequencies (Hz)")
        cols = ["mode", "FM", "soft cleaned", "soft direct", "nominal cleaned",
                "nominal direct", "nominal w/o FM", "soft w/o FM"]
        for c in cols:
            table.add_column(c, justify="right")
        data = [cmp.fm.fm_modes, cmp.soft.cleaned, cmp.soft.direct, cmp.nominal.cleaned,
                cmp.nominal.direct, cmp.nominal.without_fm, cmp.soft.without_fm]
        for i in range(n_modes):
            table.add_row(str(i + 1), *(f"{abs(b.frequencies[i]):.3f}"
                                        if abs(b.frequencies[i]) < 5e-4 else
                                        f"{b.frequencies[i]:.3f}" for b in data))
        con.print(table)
        s = _summary(cmp)
        con.print(
            f"  FM cleaned vs direct, elastic modes below 40 Hz: max error "
            f"{100 * s['max_error_below_40hz']:.3f} % (soft and nominal); all but the highest: "
            f"{100 * s['max_error_all_but_highest']:.3f} %; min MAC {s['min_mac']:.4f}\n"
            f"  aileron mode (soft): cleaned {s['aileron_soft_cleaned_hz']:.4f} Hz, direct "
            f"{s['aileron_soft_direct_hz']:.4f} Hz\n"
            f"  without FM: nominal from the soft basis max error "
            f"{100 * s['without_fm_nominal_max_error']:.3f} %; soft from the nominal basis "
            f"max error {100 * s['without_fm_soft_max_error']:.1f} % (aileron mode "
            f"{s['without_fm_soft_aileron_hz']:.4f} Hz)"
        )
    cg = ", ".join(f"{v:.4f}" for v in mp.cg)
    con.print(f"full aircraft: mass {mp.mass:.3f} kg, CG ({cg}) m, inertia about CG "
              f"diag ({', '.join(f'{mp.inertia[i][i]:.3f}' for i in range(3))}) kg m^2")


@app.command()
def gaf(
    model: Annotated[str, typer.Argument(help="built-in model name, e.g. 'uav'")] = "uav",
    n_modes: Annotated[int, typer.Option("--n-modes", "-n", help="modes per half model")] = 17,
    no_cache: Annotated[bool, typer.Option("--no-cache", help="recompute the AICs")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Generalized aerodynamic forces Q(ik) of both half models (doublet lattice, PanelAero).

    Prints boxes, modes, control columns and hinge-moment rows, the reduced frequencies
    k = omega b / V (b: reference semi-chord), the Mach number, the time taken and whether the
    AICs came from the on-disk cache ($AEROSERVO_CACHE_DIR or ~/.cache/aeroservo).
    """
    from aeroservo.models.registry import get_model
    from aeroservo.models.uav_aero import uav_gafs

    uav = get_model(model)
    gafs = uav_gafs(uav, n_modes=n_modes, cache=None if no_cache else "default")
    rows = []
    for sym, g in gafs.items():
        rows.append({
            "symmetry": sym, "boxes": g.info["n_boxes"], "modes": g.n_modes,
            "inputs": list(g.cols[g.n_modes:]), "outputs": list(g.rows[g.n_modes:]),
            "k": [float(v) for v in g.k], "mach": g.mach,
            "reference_length_m": g.reference_length, "seconds": g.info["seconds"],
            "cache_hit": g.info["cache_hit"],
        })
    if as_json:
        typer.echo(json.dumps({"model": model, "half_models": rows}, indent=1))
        return
    con = _console()
    for r in rows:
        extra = ", ".join(r["inputs"] + r["outputs"]) or "none"
        con.print(f"[bold]{r['symmetry']}[/]: {r['boxes']} boxes (half model), {r['modes']} "
                  f"modes, extra terms: {extra}; Mach {r['mach']:g}; "
                  f"{len(r['k'])} reduced frequencies k = omega L/V (L = "
                  f"{r['reference_length_m']:g} m) from {r['k'][0]:g} to {r['k'][-1]:g}; "
                  f"{r['seconds']:.2f} s, cache {'hit' if r['cache_hit'] else 'miss'}")


@app.command()
def rfa(
    model: Annotated[str, typer.Argument(help="built-in model name, e.g. 'uav'")] = "uav",
    sweep: Annotated[bool, typer.Option(help="also report the error against the number of "
                                              "lag states")] = True,
    plot: Annotated[str | None, typer.Option(help="write data-vs-fit PNGs (real and imaginary "
                                                  "parts against k) into this directory")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Rational function approximation (Eq. 7) of both half models' GAFs by Roger's method
    (4 optimized lags) and the Minimum-State method (8 lag states): the relative error
    (Frobenius norm over all terms and k, divided by the data's, for the fit that minimizes
    it: unit weights) and the number of aerodynamic states; "plant fit error" is the same
    error of the relatively weighted fit the plants use (right low-k dynamics); with
    --sweep, the error for other numbers of lags."""
    from aeroservo.models.registry import get_model
    from aeroservo.models.uav_aero import fit_rfa, rfa_methods, uav_gafs
    from aeroservo.rfa import MinimumState, Roger

    uav = get_model(model)
    out: dict = {"model": model, "fits": [], "sweep": []}
    for sym, g in uav_gafs(uav).items():
        for name, method in rfa_methods().items():
            if name == "flutter":
                continue
            r_rel = fit_rfa(g, method)  # the plants' fit (relative weights)
            t0 = time.perf_counter()
            r = fit_rfa(g, method, weights="unit")
            rep = r.error_report(g.Q, g.k)
            if plot:
                from pathlib import Path

                from aeroservo.plots import plot_gaf_fit

                # a wing-bending and an aileron term, and the aileron hinge moment
                n = g.n_modes
                terms = [(4, 4), (4, 3), (n, 3)]
                plot_gaf_fit(g, r, terms, title=f"{model} {sym}, {name}",
                             path=Path(plot) / f"{model}_{sym}_{name}_rfa.png")
            out["fits"].append({"symmetry": sym, "method": name, "states": r.n_states,
                                "lag_roots": sorted({float(v) for v in r.lag_roots}),
                                "relative_error": rep.relative_error,
                                "relative_error_plant_fit":
                                    r_rel.error_report(g.Q, g.k).relative_error,
                                "seconds": time.perf_counter() - t0})
        if sweep:
            for n in (2, 4, 6, 8, 10):
                r = fit_rfa(g, MinimumState(n_lags=n), weights="unit")
                out["sweep"].append({"symmetry": sym, "method": "minimum_state",
                                     "lags": n, "states": r.n_states,
                                     "relative_error": r.error_report(g.Q, g.k).relative_error})
            for n in (1, 2, 3, 4, 5):
                r = fit_rfa(g, Roger(n_lags=n, optimize_roots=True), weights="unit")
                out["sweep"].append({"symmetry": sym, "method": "roger", "lags": n,
                                     "states": r.n_states,
                                     "relative_error": r.error_report(g.Q, g.k).relative_error})
    if as_json:
        typer.echo(json.dumps(out, indent=1))
        return
    con = _console()
    table = Table(title=f"{model}: rational function approximation (k = 0 matched exactly)")
    for c in ("half model", "method", "lag states", "relative error", "time",
              "plant fit error"):
        table.add_column(c, justify="right")
    for f in out["fits"]:
        table.add_row(f["symmetry"], f["method"], str(f["states"]),
                      f"{100 * f['relative_error']:.2f} %", f"{f['seconds']:.2f} s",
                      f"{100 * f['relative_error_plant_fit']:.2f} %")
    con.print(table)
    if sweep:
        table = Table(title="error against the number of lag states")
        for c in ("half model", "method", "lags", "states", "relative error"):
            table.add_column(c, justify="right")
        for f in out["sweep"]:
            table.add_row(f["symmetry"], f["method"], str(f["lags"]), str(f["states"]),
                          f"{100 * f['relative_error']:.2f} %")
        con.print(table)


@app.command()
def validate(
    cases: Annotated[list[str] | None, typer.Argument(help="cases to run (default: all)")] = None,
    plot: Annotated[str | None, typer.Option(help="write the cases' figures (conner1997: LCO "
                                                  "RMS against U/U_F) into this directory")
                    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Run validation cases and print each quantity beside its reference and tolerance
    (relative unless the unit says otherwise). Exit status 1 if any quantity fails. With
    --json, the data series behind some quantities (conner1997: LCO RMS at the experimental
    speeds) are listed under "series", by case."""
    from aeroservo.validation import run_cases

    results = list(run_cases(cases))
    series: dict[str, list] = {}
    for r in results:
        if r.series:
            series.setdefault(r.case, []).extend(dict(row) for row in r.series)
    if plot:
        from pathlib import Path

        from aeroservo.plots import plot_lco_rms

        for case, rows in series.items():
            if case == "conner1997":
                from aeroservo.validation.conner_case import experiment

                plot_lco_rms(rows, experiment(), Path(plot) / "conner1997_lco_rms.png",
                             title="Conner et al. (1997): LCO RMS, simulation and experiment")
    if as_json:
        doc: dict = {"results": [r.as_dict() for r in results]}
        if series:
            doc["series"] = series
        typer.echo(json.dumps(doc, indent=1))
    else:
        table = Table(title="validation")
        for c in ("case", "quantity", "value", "reference", "tolerance", "unit", "passed"):
            table.add_column(c, justify="right")
        for r in results:
            table.add_row(r.case, r.quantity, f"{r.value:.6g}", f"{r.reference:.6g}",
                          f"{r.tolerance:.3g}", r.unit, "yes" if r.passed else "[red]NO[/]")
        _console().print(table)
    if not all(r.passed for r in results):
        raise typer.Exit(1)


@app.command()
def flutter(
    model: Annotated[str, typer.Argument(help="built-in model name, e.g. 'uav'")] = "uav",
    v_min: Annotated[float, typer.Option(help="lowest speed, m/s")] = 5.0,
    v_max: Annotated[float, typer.Option(help="highest speed, m/s")] = 60.0,
    dv: Annotated[float, typer.Option(help="speed step of the root locus, m/s")] = 1.0,
    pk: Annotated[bool, typer.Option(help="also run the p-k method on the tabulated GAFs "
                                          "(half models)")] = True,
    plot: Annotated[str | None, typer.Option(help="write V-g/V-f and root-locus PNGs into "
                                                  "this directory")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Linear flutter analysis at sea level (rho = 1.225 kg/m^3, incompressible): root loci
    of the symmetric, antisymmetric and asymmetric plants (Eq. 6 with a 6-lag Roger
    approximation), actuator connected (30 N m/rad) and disconnected, with every flutter and
    divergence point in the speed range (speeds in m/s, frequencies in Hz). Crossings whose
    reduced frequency lies beyond the fitted range (k > 3) are listed apart as extrapolated.
    """
    import numpy as np

    from aeroservo.errors import ModelError
    from aeroservo.models.registry import get_model
    from aeroservo.studies.flutter import flutter_study, pk_case, uav_plants

    if not (0.0 < v_min < v_max) or dv <= 0.0:
        raise ModelError(f"speed range {v_min}..{v_max} step {dv} m/s: need 0 < v_min < v_max "
                         "and dv > 0")
    speeds = np.arange(v_min, v_max + 1e-9, dv)
    plants = uav_plants(get_model(model))
    cases = flutter_study(plants, speeds)
    pk_cases = ([pk_case(plants, s, a, speeds) for s in ("symmetric", "antisymmetric")
                 for a in ("connected", "disconnected")] if pk else [])
    if plot:
        from pathlib import Path

        from aeroservo.plots import plot_root_locus, plot_vg_vf

        out_dir = Path(plot)
        for c in cases:
            if c.locus is None:
                continue
            branches = _structural_branches(c.locus, plants.bases[c.symmetry].frequencies)
            stem = f"{model}_{c.symmetry}_{c.actuator}"
            plot_vg_vf(c.locus, c.points, title=f"{model} {c.symmetry}, actuator {c.actuator}",
                       path=out_dir / f"{stem}_vg.png", max_frequency_hz=30.0,
                       branches=branches)
            plot_root_locus(c.locus, c.points, title=f"{model} {c.symmetry}, actuator "
                            f"{c.actuator}", path=out_dir / f"{stem}_root_locus.png",
                            max_frequency_hz=30.0, branches=branches)
    if as_json:
        doc = {"model": model, "speeds": [float(speeds[0]), float(speeds[-1]), float(dv)],
               "cases": [c.as_dict() for c in cases],
               "pk_cases": [c.as_dict() for c in pk_cases]}
        typer.echo(json.dumps(doc, indent=1))
        return
    con = _console()
    table = Table(title=f"{model}: flutter and divergence, {speeds[0]:g}-{speeds[-1]:g} m/s, "
                        "sea level")
    for col in ("plant", "actuator", "kind", "speed m/s", "frequency Hz", "k", "ends m/s"):
        table.add_column(col, justify="right")
    for c in list(cases) + pk_cases:
        if not c.points:
            table.add_row(c.symmetry, c.actuator, "none", "", "", "", "")
        for p in c.points:
            table.add_row(c.symmetry, c.actuator, p.kind, f"{p.speed:.2f}",
                          f"{p.frequency_hz:.3f}",
                          "" if p.reduced_frequency is None else f"{p.reduced_frequency:.3f}",
                          "" if p.speed_end is None else f"{p.speed_end:.2f}")
    con.print(table)
    n_ext = sum(len(c.extrapolated) for c in cases)
    if n_ext:
        con.print(f"({n_ext} further crossings at k > {plants.k_max:g}, beyond the fitted "
                  "aerodynamics, are not listed: --json gives them as extrapolated_points)")


#: models of the simulate command
SIMULATE_MODELS = ("conner1997", "uav")


def _write_text_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (:func:`aeroservo.io.atomic.write_text_atomic`)."""
    from aeroservo.io.atomic import write_text_atomic

    write_text_atomic(path, text)


@app.command()
def simulate(
    model: Annotated[str, typer.Argument(help="built-in model: 'conner1997' or 'uav'")],
    speed: Annotated[float | None, typer.Option(
        help="airspeed, m/s (required for conner1997; uav default 25)")] = None,
    scenario: Annotated[str | None, typer.Option(
        help="uav: open-loop-step, roll-step-linear, roll-step-freeplay or roll-maneuver")
    ] = None,
    duration: Annotated[float | None, typer.Option(
        help="simulated time, s (default: conner1997 100; uav 60, 20 for roll-step-linear, "
             "100 for roll-maneuver)")] = None,
    dt: Annotated[float, typer.Option(help="output time step, s (conner1997)")] = 0.0025,
    gap_deg: Annotated[float | None, typer.Option(
        "--gap-deg", help="free-play half-gap, deg (default: conner1997 2.12; uav 0.5)")
    ] = None,
    aileron_deg: Annotated[float, typer.Option(
        "--aileron-deg", help="uav: commanded symmetric aileron of the trim, deg")] = -0.5,
    out: Annotated[str | None, typer.Option(help="write the time history to this CSV "
                                                 "file")] = None,
    plot: Annotated[str | None, typer.Option(help="write a time-history figure (PNG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """One free-play time history (exact event-driven integration of the linear plant of
    Eq. 6 closed by the free-play elements, Eqs. 10-11) and its limit-cycle analysis.
    conner1997: the flap free play of Conner et al. (1997), released at rest from alpha(0) =
    0.1 x half-gap; LCO analysis per output over the second half: status (lco, decaying,
    growing, steady, irregular, diverged), amplitude, RMS about the mean, mean and frequency;
    outputs h (m, positive down), alpha and beta (deg at the interface, rad in the CSV).
    uav: the maneuver studies of the reference paper (Secs. V-VI, Figs. 4, 6-8) relative to
    the trimmed 1-g level flight with aileron free play: the LCO of each aileron's spring
    deformation delta_s (deg), the roll-rate tracking, the controller's margins.
    """
    import math

    from aeroservo.errors import ModelError

    if model not in SIMULATE_MODELS:
        raise ModelError(f"simulate: unknown model {model!r} (available: "
                         f"{list(SIMULATE_MODELS)})")
    if model == "uav":
        _simulate_uav(scenario, 25.0 if speed is None else speed, duration,
                      0.5 if gap_deg is None else gap_deg, aileron_deg, out, plot, as_json)
        return
    if scenario is not None:
        raise ModelError("simulate: --scenario applies to the uav model only")
    if speed is None:
        raise ModelError("simulate: --speed (m/s) is required for conner1997")
    duration = 100.0 if duration is None else duration
    from aeroservo.models.conner import DOFS, build_conner
    from aeroservo.nonlinear.lco import lco_analysis

    section = build_conner()
    gap = None if gap_deg is None else math.radians(gap_deg)
    t0 = time.perf_counter()
    res = section.simulate(speed, duration=duration, dt=dt, gap=gap)
    seconds = time.perf_counter() - t0
    lco = lco_analysis(res, list(DOFS))
    units = {"h": "m", "alpha": "deg", "beta": "deg"}
    scale = {"h": 1.0, "alpha": 180.0 / math.pi, "beta": 180.0 / math.pi}

    def summary(name: str) -> dict:
        a = lco[name]
        return {"status": a.status, "amplitude": a.amplitude * scale[name],
                "rms": a.rms * scale[name], "mean": a.mean * scale[name],
                "frequency_hz": a.frequency_hz, "growth_rate": a.growth_rate,
                "cycles": a.cycles, "unit": units[name], "reason": a.reason}

    if out:
        cols = [res.t] + [res[n] for n in DOFS]
        lines = ["t_s,h_m,alpha_rad,beta_rad"]
        lines += [",".join(repr(float(c[i])) for c in cols) for i in range(res.t.size)]
        _write_text_atomic(out, "\n".join(lines) + "\n")
    if plot:
        from aeroservo.plots import plot_time_histories

        plot_time_histories(res.t, {"h": res["h"] * 100.0,
                                    "alpha": np.degrees(res["alpha"]),
                                    "beta": np.degrees(res["beta"])},
                            units={"h": "cm", "alpha": "deg", "beta": "deg"},
                            title=f"{model}, {speed:g} m/s", path=plot)
    doc = {"model": model, "speed": float(speed), "duration": float(res.t[-1]),
           "dt": float(dt), "gap_deg": math.degrees(section.params.delta if gap is None
                                                    else gap),
           "simulation_status": res.status, "events": res.stats.events, "seconds": seconds,
           "outputs": {n: summary(n) for n in DOFS}}
    if as_json:
        typer.echo(json.dumps(doc, indent=1))
        return
    con = _console()
    con.print(f"[bold]{model}[/] at {speed:g} m/s: {doc['duration']:g} s simulated "
              f"({res.status}, {res.stats.events} free-play switches, {seconds:.2f} s); "
              f"half-gap {doc['gap_deg']:.4g} deg; LCO analysis of the second half")
    table = Table()
    for c in ("output", "status", "amplitude", "RMS", "mean", "frequency Hz", "unit"):
        table.add_column(c, justify="right")
    for n, s in doc["outputs"].items():
        table.add_row(n, s["status"], f"{s['amplitude']:.5g}", f"{s['rms']:.5g}",
                      f"{s['mean']:.3g}",
                      "" if s["frequency_hz"] is None else f"{s['frequency_hz']:.4f}", s["unit"])
    con.print(table)


def _simulate_uav(scenario: str | None, speed: float, duration: float | None, gap_deg: float,
                  aileron_deg: float, out: str | None, plot: str | None, as_json: bool) -> None:
    """``aeroservo simulate uav --scenario NAME``: one maneuver study of the paper."""
    import math

    from aeroservo.errors import ModelError
    from aeroservo.studies.scenarios import SCENARIOS, run_scenario, uav_study

    if scenario is None:
        raise ModelError(f"simulate uav: --scenario is required (one of {list(SCENARIOS)})")
    if scenario not in SCENARIOS:
        raise ModelError(f"simulate uav: unknown scenario {scenario!r} (expected one of "
                         f"{list(SCENARIOS)})")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise ModelError(f"simulate uav: --duration must be a positive number of seconds, "
                         f"got {duration}")
    import warnings

    from aeroservo.errors import ExtrapolationWarning

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        # the low-speed high modes' aerodynamics are extrapolated by design (flutter issue)
        warnings.simplefilter("ignore", ExtrapolationWarning)
        study = uav_study(speed=speed, gap_deg=gap_deg, aileron_command_deg=aileron_deg)
    t_setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    sr = run_scenario(scenario, study, duration=duration)
    seconds = time.perf_counter() - t0
    res = sr.result
    doc = sr.as_dict()
    doc["simulation_s"] = seconds
    doc["setup_s"] = t_setup
    if out:
        names = list(res.output_names)
        unit = {n: ("rad" if n.startswith("delta") else "rad/s" if n in ("p_ref", "roll_rate")
                    else "N m" if n.startswith("HM") else "-") for n in names}
        header = ",".join(["t_s"] + [f"{n}_{unit[n].replace(' ', '').replace('/', 'per')}"
                                     for n in names])
        cols = [res.t] + [res[n] for n in names]
        lines = [header] + [",".join(repr(float(c[i])) for c in cols)
                            for i in range(res.t.size)]
        _write_text_atomic(out, "\n".join(lines) + "\n")
    if plot:
        from aeroservo.plots import plot_maneuver

        plot_maneuver(res, title=f"UAV {scenario}, {speed:g} m/s, free play +-{gap_deg:g} deg",
                      path=plot)
    if as_json:
        typer.echo(json.dumps(doc, indent=1, default=float))
        return
    con = _console()
    con.print(f"[bold]uav {scenario}[/] at {speed:g} m/s: {res.t[-1]:g} s simulated "
              f"({res.status}, {len(res.events)} free-play switches, {seconds:.2f} s; setup "
              f"{t_setup:.1f} s); trim alpha {doc['alpha_deg']:.3f} deg")
    if doc["controller"] is not None and scenario != "open-loop-step":
        m = doc["margins"] or {}

        def num(key: str, fmt: str) -> str:
            v = m.get(key)
            return "n/a" if v is None else format(float(v), fmt)

        con.print(f"PI kp = {float(doc['controller']['kp']):.4g} rad/(rad/s), ki = "
                  f"{float(doc['controller']['ki']):.4g} rad/rad; at the actuator input: gain "
                  f"margin {num('gain_margin_db', '.2f')} dB, phase margin "
                  f"{num('phase_margin_deg', '.1f')} deg (--json for all)")
    if doc["step_response"] is not None:
        sp = doc["step_response"]
        ts = sp["settling_time_5pct"]
        con.print(f"roll-rate step {sp['p_cmd']:.4g} rad/s: final {sp['final']:.4g} rad/s "
                  f"(error {100 * sp['final_error']:.2f} %), 5 % settling time "
                  + ("not reached" if ts is None else f"{ts:.2f} s"))
    con.print(f"command: {json.dumps(doc['command'], default=float)}")
    if doc["lco"]:
        table = Table(title="oscillations of the spring deformations delta_s")
        for c in ("output", "amplitude deg", "frequency Hz", "t_start s", "t_end s"):
            table.add_column(c, justify="right")
        for e in doc["lco"]:
            f = e["frequency_hz"]
            table.add_row(e["output"], f"{e['amplitude_deg']:.4f}",
                          "" if f is None else f"{f:.3f}", f"{e['t_start']:.2f}",
                          f"{e['t_end']:.2f}")
        con.print(table)
    for p in doc["passes"]:
        con.print(f"{p['output']} {p['pass']} pass {p['t_start']:g}-{p['t_end']:g} s: LCO "
                  f"amplitude {p['amplitude_deg']:.4f} deg")
    if doc["roll_rate_tracking_rms"] is not None:
        con.print(f"roll-rate tracking RMS / command: {doc['roll_rate_tracking_rms']:.4f}")
    fl = doc["disconnected_flutter"]
    con.print(f"disconnected actuator: unstable root at {speed:g} m/s "
              f"{doc['disconnected_root_hz']:.3f} Hz; symmetric flutter "
              + ("none" if fl is None else f"{fl['speed']:.2f} m/s, {fl['frequency_hz']:.3f} Hz"))


@app.command("run")
def run_case_command(
    case: Annotated[str, typer.Argument(help="case file (TOML), e.g. "
                                        "examples/uav_roll_maneuver.toml")],
    out: Annotated[str | None, typer.Option(
        help="results directory (default: <case name>-results in the current directory)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON")] = False,
) -> None:
    """Run a user's study from a case file: model (built-in or model file), flight
    condition(s) (m/s, kg/m^3), free-play half-gaps (deg), trim aileron command (deg),
    PI controller (fixed gains or automatic design with margins in dB and deg), a scenario or
    a command history (s, rad/s or deg), duration (s) and output rate (Hz), signals to write.
    The whole file is checked first (unknown keys and bad values: one message naming the key
    and its line, exit 2, nothing written). Writes into --out, atomically and only when every
    run succeeded: summary.json (trim, controller and margins, LCO of each aileron's spring
    deformation, peaks) and time_history_<speed>mps.csv per speed. Schema: the module
    aeroservo.studies.cases and examples/uav_roll_maneuver.toml."""
    from pathlib import Path

    from aeroservo.studies.cases import read_case, run_case

    spec = read_case(case)
    out_dir = Path(out) if out else Path(f"{Path(case).stem}-results")
    con = _console()
    progress = None if as_json else (lambda msg: con.print(msg))
    doc = run_case(spec, out_dir, progress=progress)
    if as_json:
        typer.echo(json.dumps(doc, indent=1))
        return
    for r in doc["runs"]:
        c = r["controller"]
        ctl = "" if c is None else f"; PI kp {c['kp']:.4g}, ki {c['ki']:.4g}"
        con.print(f"[bold]{r['speed']:g} m/s[/]: trim alpha {r['trim']['alpha_deg']:.3f} deg, "
                  f"aileron {r['trim']['region']} the gap{ctl}")
        for name, a in r["lco"].items():
            f = a["frequency_hz"]
            con.print(f"  {name}: {a['status']}, amplitude {a['amplitude_deg']:.4f} deg"
                      + ("" if f is None else f", {f:.3f} Hz")
                      + f" (second half, {a['t_start']:g}-{a['t_end']:g} s)")
    con.print(f"results in {out_dir} ({', '.join(Path(f).name for f in doc['files'])}); "
              f"{doc['seconds']:.1f} s")


model_app = typer.Typer(help="Model files: write a built-in model to an editable TOML file, "
                        "check one.", no_args_is_help=True)
app.add_typer(model_app, name="model")


@model_app.command("write")
def model_write(
    model: Annotated[str, typer.Argument(help="built-in model name, e.g. 'uav'")],
    path: Annotated[str, typer.Argument(help="model file to write (TOML)")],
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing file")] = False,
) -> None:
    """Write a built-in model as a documented, human-readable TOML model file (SI units:
    nodes, beam sections and beams, masses, springs incl. the actuator and its nominal/soft
    stiffness in N m/rad, rigid links, constraints, aerodynamic panels, control surfaces,
    splines, sensor and hinge nodes). Edit it and name it in a case file (key 'file' of the
    case's model table); 'aeroservo model check FILE' validates it."""
    from pathlib import Path

    from aeroservo.errors import ModelError
    from aeroservo.io.model_file import write_model_file
    from aeroservo.models.registry import get_model

    uav = get_model(model)
    if Path(path).exists() and not force:
        raise ModelError(f"model write: {path} exists (use --force to overwrite)")
    write_model_file(uav, path)
    typer.echo(f"wrote {path}: {len(uav.definition.nodes)} nodes, "
               f"{len(uav.definition.beams)} beams, {len(uav.aero.panels)} panels")


@model_app.command("check")
def model_check(
    path: Annotated[str, typer.Argument(help="model file (TOML)")],
) -> None:
    """Read and validate a model file; print its size and natural frequencies (Hz) of the
    symmetric and antisymmetric half models (fictitious-mass basis, soft actuator)."""
    from aeroservo.io.model_file import read_model_file

    uav = read_model_file(path)
    d = uav.definition
    typer.echo(f"{path}: model {d.name!r}: {len(d.nodes)} nodes, {len(d.beams)} beams, "
               f"{len(d.masses)} masses, {len(d.springs)} springs, {len(d.rigid_links)} "
               f"rigid links, {len(uav.aero.panels)} panels, {len(uav.splines)} splines")
    for sym in ("symmetric", "antisymmetric"):
        f = uav.fm_basis(sym).modal_model().frequencies
        typer.echo(f"  {sym} (Hz): " + " ".join(f"{abs(x):.3f}" for x in f))


@app.command()
def demo(
    out: Annotated[str, typer.Option(help="output directory: report.html, results.nc, "
                                          "figures/*.png")] = "aeroservo-demo",
) -> None:
    """The whole study of the reference paper on the built-in UAV, in one command: modes and
    the Table-1 comparison, GAFs (cached), rational approximation quality, flutter of every
    configuration (5-60 m/s, sea level) with root loci and the p-k check, 1-g trim at 25 m/s
    with +-0.5 deg aileron free play and -0.5 deg command, and the four maneuver scenarios.
    Writes a self-contained report (OUT/report.html, figures embedded), the figures (PNG)
    and the results file (OUT/results.nc, netCDF: xarray.open_dataset), then prints a
    five-line summary (flutter speeds m/s, LCO amplitudes deg and frequencies Hz)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

    from aeroservo.report.demo import STAGES, run_demo, summary_lines

    con = _console()
    t_start = time.perf_counter()
    with Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), console=con,
                  transient=True) as progress:
        task = progress.add_task("demo", total=len(STAGES))

        def start(key: str, label: str) -> None:
            progress.update(task, description=label)

        def end(key: str, label: str, seconds: float) -> None:
            progress.advance(task)
            progress.console.print(f"  {label}: {seconds:.1f} s")

        res = run_demo(out, on_start=start, on_end=end)
    con.print(f"total {time.perf_counter() - t_start:.1f} s; report: {res.report_path}; "
              f"results: {res.results_path}")
    for line in summary_lines(res):
        con.print(line, soft_wrap=True)


@app.command()
def trim(
    model: Annotated[str, typer.Argument(help="built-in model: 'uav'")] = "uav",
    speed: Annotated[float, typer.Option(help="airspeed, m/s")] = 25.0,
    density: Annotated[float, typer.Option(help="air density, kg/m^3")] = 1.225,
    aileron_deg: Annotated[float, typer.Option(
        "--aileron-deg", help="commanded symmetric aileron deflection, deg (trailing edge "
        "down positive)")] = -0.5,
    gap_deg: Annotated[float, typer.Option(
        "--gap-deg", help="actuator free-play half-gap, deg")] = 0.5,
    no_free_play: Annotated[bool, typer.Option(
        "--no-free-play", help="connected linear actuator (ignores --gap-deg)")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Steady 1-g level-flight modal trim with the actuator free play (Sec. IV of the
    reference paper): angle of attack, stabilizer, elastic (delta_s) and total (delta_t)
    aileron rotation, actuator and aerodynamic hinge moments (per aileron, N m), the
    free-play region, and the load-factor and pitching-moment checks (lift and weight of
    the half aircraft, N); solved from the
    symmetric half model and, as a check, from the asymmetric (Eq. 9) assembly."""
    import math

    from aeroservo.models.registry import get_model
    from aeroservo.studies.trim import uav_trim

    uav = get_model(model)
    gap = None if no_free_play else gap_deg
    t0 = time.perf_counter()
    res = uav_trim(uav, speed, density, aileron_command_deg=aileron_deg, gap_deg=gap)
    seconds = time.perf_counter() - t0
    asym = uav_trim(uav, speed, density, aileron_command_deg=aileron_deg, gap_deg=gap,
                    route="asymmetric")
    n_s = res.xi.size
    scale = float(np.abs(res.xi).max())
    diff = {"xi_symmetric": float(np.abs(asym.xi[:n_s] - res.xi).max()) / scale,
            "xi_antisymmetric": float(np.abs(asym.xi[n_s:]).max()) / scale,
            "alpha": abs(asym.alpha - res.alpha) / abs(res.alpha)}
    doc = {"model": model, "seconds": seconds, **res.as_dict(),
           "asymmetric_route_difference": diff}
    if as_json:
        typer.echo(json.dumps(doc, indent=1))
        return
    act = res.actuators[0]
    deg = math.degrees
    rows = [
        ("speed", f"{res.velocity:g}", "m/s"), ("density", f"{res.density:g}", "kg/m^3"),
        ("dynamic pressure", f"{res.q:.6g}", "Pa"),
        ("angle of attack alpha", f"{res.alpha_deg:.6f}", "deg"),
        ("stabilizer", f"{deg(res.controls['stabilizer']):.6f}", "deg"),
        ("aileron command delta_cmd", f"{deg(act.command):.6f}", "deg"),
        ("free-play half-gap delta_f", "none" if act.gap is None else f"{deg(act.gap):.6f}",
         "deg"),
        ("free-play region", act.region, ""),
        ("elastic aileron rotation delta_s", f"{deg(act.delta_s):.6f}", "deg"),
        ("total aileron position delta_t", f"{deg(act.delta_t):.6f}", "deg"),
        ("actuator hinge moment", f"{act.moment:.6g}", "N m"),
        ("aerodynamic hinge moment", f"{act.aero_hinge_moment:.6g}", "N m"),
        ("lift (half aircraft)", f"{res.lift:.6f}", "N"),
        ("weight (half aircraft)", f"{res.weight:.6f}", "N"),
        ("load factor lift/weight", f"{res.load_factor:.12f}", ""),
        ("pitching moment / (W c)", f"{res.pitching_moment_residual:.3g}", ""),
        ("asymmetric route, max rel. difference",
         f"{max(diff['xi_symmetric'], diff['xi_antisymmetric']):.3g}", ""),
    ]
    table = Table(title=f"{model}: 1-g level-flight trim, {res.velocity:g} m/s ({seconds:.2f} s)")
    for c, j in (("quantity", "left"), ("value", "right"), ("unit", "left")):
        table.add_column(c, justify=j)
    for r in rows:
        table.add_row(*r)
    _console().print(table)


def _structural_branches(locus, mode_hz, tol: float = 0.25) -> list[int]:
    """Branches of a root locus that start (at the lowest speed) near an elastic mode's
    frequency (0.3-30 Hz), i.e. the structural roots, without the aerodynamic lag roots."""
    import numpy as np

    f0 = locus.roots[0].imag / (2 * np.pi)
    modes = np.asarray([f for f in mode_hz if 0.3 <= f <= 30.0])
    keep = []
    for j in locus.upper_branches():
        if f0[j] > 0.0 and modes.size and np.min(np.abs(modes - f0[j]) / modes) < tol:
            keep.append(j)
    return keep


def _summary(cmp) -> dict:
    """Error figures of one Table-1 comparison (relative errors, Hz)."""
    r = cmp.n_rigid
    out: dict = {"n_rigid": r}
    below, allbut, macs = [], [], []
    for case in (cmp.soft, cmp.nominal):
        f = case.direct.frequencies[r:]
        e = case.frequency_errors(r)
        below.append(float(e[f < 40.0].max(initial=0.0)))
        allbut.append(float(e[:-1].max(initial=0.0)))
        macs.append(float(case.mac_diagonal(r)[:-1].min(initial=1.0)))
    out["max_error_below_40hz"] = max(below)
    out["max_error_all_but_highest"] = max(allbut)
    out["min_mac"] = min(macs)
    out["aileron_soft_cleaned_hz"] = float(cmp.soft.cleaned.frequencies[r])
    out["aileron_soft_direct_hz"] = float(cmp.soft.direct.frequencies[r])
    out["without_fm_nominal_max_error"] = float(np.max(cmp.nominal.without_fm_errors(r)[:-1]))
    out["without_fm_soft_max_error"] = float(np.max(cmp.soft.without_fm_errors(r)[:-1]))
    out["without_fm_soft_aileron_hz"] = float(cmp.soft.without_fm.frequencies[r])
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the CLI and return its exit status (usage errors: 2, aeroservo input errors: 2,
    interrupted: 130). BLAS runs single-threaded: aeroservo's dense problems are small (see
    :mod:`aeroservo._blas`)."""
    import warnings

    from aeroservo._blas import single_thread_blas
    from aeroservo.errors import ExtrapolationWarning

    previous_hook = sys.unraisablehook
    sys.unraisablehook = _interrupt_hook(previous_hook)
    try:
        with single_thread_blas(), warnings.catch_warnings():
            # the commands report extrapolated results themselves (e.g. flutter crossings
            # beyond the fitted k), once, instead of a warning per plant built
            warnings.simplefilter("ignore", ExtrapolationWarning)
            app(args=argv, prog_name="aeroservo", standalone_mode=True)
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    except AeroservoError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except OSError as exc:  # an output path that cannot be written, an unreadable input
        where = f" {exc.filename}" if exc.filename else ""
        print(f"error: cannot access{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        sys.unraisablehook = previous_hook
    return 0


def _interrupt_hook(previous):
    """An unraisable-exception hook that passes a Ctrl-C on: when SIGINT arrives while Python
    runs a callback that cannot raise (a weakref finalizer, ``__del__``), the interpreter
    would print "Exception ignored ... Traceback ... KeyboardInterrupt" and go on; instead the
    interrupt is delivered to the main thread again, so the command stops with status 130 and
    one line. Other unraisable exceptions go to ``previous``."""
    import _thread

    def hook(args) -> None:
        if isinstance(args.exc_value, KeyboardInterrupt):
            _thread.interrupt_main()
            return
        previous(args)

    return hook


def run() -> None:
    """Console-script wrapper: exit with :func:`main`'s status."""
    sys.exit(main())


if __name__ == "__main__":
    run()
