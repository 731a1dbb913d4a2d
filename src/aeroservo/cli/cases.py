"""``aeroservo run``: a user's study from a case file."""

from __future__ import annotations

from typing import Annotated

import typer

from aeroservo.cli.app import app, console, json_text


@app.command("run")
def run_case_command(
    case: Annotated[str, typer.Argument(help="case file (TOML), e.g. "
                                        "examples/uav_roll_maneuver.toml")],
    out: Annotated[str | None, typer.Option(
        help="results directory (default: <case name>-results in the current directory)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON")] = False,
) -> None:
    """Run a user's study from a case file.

    Model (built-in or model file), flight condition(s) (m/s, kg/m^3), free-play
    half-gaps (deg) and preloads (N m), trim aileron command (deg), PI controller (fixed
    gains or automatic design with margins in dB and deg), a scenario or a command history
    (s, rad/s or deg), duration (s) and output rate (Hz), signals to write.
    The whole file is checked first (unknown keys and bad values: one message naming the key
    and its line, exit 2, nothing written). Writes into --out, atomically and only when every
    run succeeded: summary.json (trim, controller and margins, LCO of each aileron's spring
    deformation, peaks) and time_history_<speed>mps.csv per speed. Schema: the module
    aeroservo.studies.cases and examples/uav_roll_maneuver.toml."""
    from pathlib import Path

    from aeroservo.studies.cases import read_case, run_case

    spec = read_case(case)
    out_dir = Path(out) if out else Path(f"{Path(case).stem}-results")
    con = console()
    progress = None if as_json else (lambda msg: con.print(msg))
    doc = run_case(spec, out_dir, progress=progress)
    if as_json:
        typer.echo(json_text(doc))
        return
    for r in doc["runs"]:
        c = r["controller"]
        ctl = "" if c is None else f"; PI kp {c['kp']:.4g}, ki {c['ki']:.4g}"
        pre = r["trim"]["preload_Nm"]
        loads = ("" if pre["right"] == pre["left"] == 0.0
                 else f" (preload right {pre['right']:g} N m, left {pre['left']:g} N m)")
        con.print(f"[bold]{r['speed']:g} m/s[/]: trim alpha {r['trim']['alpha_deg']:.3f} deg, "
                  f"aileron {r['trim']['region']} the gap{loads}{ctl}")
        for name, a in r["lco"].items():
            f = a["frequency_hz"]
            con.print(f"  {name}: {a['status']}, amplitude {a['amplitude_deg']:.4f} deg"
                      + ("" if f is None else f", {f:.3f} Hz")
                      + f" (second half, {a['t_start']:g}-{a['t_end']:g} s)")
    con.print(f"results in {out_dir} ({', '.join(Path(f).name for f in doc['files'])}); "
              f"{doc['seconds']:.1f} s")
