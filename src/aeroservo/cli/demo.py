"""``aeroservo demo``: the reference paper's whole study in one command."""

from __future__ import annotations

import time
from typing import Annotated

import typer

from aeroservo.cli.app import MODEL_HELP, app, console, resolve_aircraft


@app.command()
def demo(
    out: Annotated[str, typer.Option(help="output directory: report.html, results.nc, "
                                          "figures/*.png")] = "aeroservo-demo",
    model: Annotated[str, typer.Option(help=MODEL_HELP)] = "uav",
) -> None:
    """The whole study of the reference paper in one command (default: the built-in UAV).

    Modes and the Table-1 comparison, GAFs (cached), rational approximation quality, flutter
    of every actuator configuration (5-60 m/s, the model's air density) with root loci and
    the p-k check, 1-g trim at 25 m/s with +-0.5 deg free play of the roll actuator and
    -0.5 deg command, and the four maneuver scenarios. Writes a self-contained report
    (OUT/report.html, figures embedded), the figures (PNG) and the results file
    (OUT/results.nc, netCDF: xarray.open_dataset), then prints a five-line summary (flutter
    speeds m/s, LCO amplitudes deg and frequencies Hz)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

    from aeroservo.report.demo import STAGES, run_demo, summary_lines

    resolve_aircraft(model, "demo")  # a model the demo does not apply to: one line, exit 2
    con = console()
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

        res = run_demo(out, on_start=start, on_end=end, model=model)
    # one line however long the paths (rich would break it at the console's width, between or
    # inside the paths, e.g. under a deep temporary folder): the terminal wraps it for display
    con.print(f"total {time.perf_counter() - t_start:.1f} s; report: {res.report_path}; "
              f"results: {res.results_path}", soft_wrap=True)
    for line in summary_lines(res):
        con.print(line, soft_wrap=True)
