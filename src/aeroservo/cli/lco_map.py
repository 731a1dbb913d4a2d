"""``aeroservo lco map``: an LCO map of a case file over a grid of its inputs, on a local
process pool or a dask.distributed cluster (:mod:`aeroservo.studies.lco_map`)."""

from __future__ import annotations

from typing import Annotated

import typer

from aeroservo.cli.app import console, json_text
from aeroservo.cli.lco import lco_app


def _progress_bar():
    """A rich progress bar with the rate (cases/s) and the time left, on standard error."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class Rate(ProgressColumn):
        def render(self, task) -> Text:
            speed = task.finished_speed or task.speed
            return Text("-- cases/s" if speed is None else f"{speed:.3g} cases/s")

    return Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                    MofNCompleteColumn(), Rate(), TimeElapsedColumn(), TextColumn("left"),
                    TimeRemainingColumn(), console=Console(stderr=True), transient=False)


@lco_app.command("map")
def lco_map_command(
    case: Annotated[str, typer.Argument(help="case file (TOML) with a \\[map] table, e.g. "
                                        "examples/conner_map.toml")],
    out: Annotated[str | None, typer.Option(
        help="output directory (default: <case name>-map in the current directory)")] = None,
    workers: Annotated[int, typer.Option(help="worker processes of the local pool")] = 1,
    scheduler: Annotated[str | None, typer.Option(
        help="run on the dask.distributed scheduler at this address (tcp://host:8786)")
    ] = None,
    cluster: Annotated[str | None, typer.Option(
        help="run on a dask LocalCluster started for the map: local:N (N workers)")] = None,
    resume: Annotated[bool, typer.Option(
        "--resume", help="skip the cases already in the output's store")] = False,
    plot: Annotated[str | None, typer.Option(
        help="also save heat maps (amplitude, frequency, LCO boundary) of a 2-axis map: "
        "FILE.png")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON")] = False,
) -> None:
    """Sweep a case over the axes of its \\[map] table and map its limit cycles.

    Each case (a grid point) is run by the map's engines (\\[map] engine). time-simulation:
    an exact event-driven time simulation, recording the LCO status, frequency (Hz),
    amplitude (half peak-to-peak) and RMS of every recorded signal over the analysis window,
    with the simulation's statistics. harmonic-balance: the limit cycles by harmonic balance
    (harmonics = K) from the linear modes' frequencies, recording whether a stable one exists,
    its frequency, each free play's first harmonic, phase and offset, each signal's amplitude
    and mean, the number of cycles found and stable, and a status. With several engines each
    quantity is prefixed by its engine (time_simulation_..., harmonic_balance_...). Cases run in
    chunks on a local process pool (--workers N) or dask.distributed (--scheduler ADDRESS
    or --cluster local:N). Every finished case is stored under the hash of its inputs in
    OUT/cases, so --resume skips what is done after an interrupt or a crash; the map is
    written into OUT/map.zarr as it runs and into OUT/map.nc (netCDF3) at the end, both
    readable with plain xarray. The whole file is checked first (unknown axes, empty or
    non-finite ranges, a scheduler that does not answer: one line, exit 2, nothing
    written). Schema: the module aeroservo.studies.lco_map and examples/conner_map.toml."""
    from pathlib import Path

    from aeroservo.errors import ModelError
    from aeroservo.studies.lco_map import DaskCluster, ProcessPool, read_map, run_map

    if scheduler is not None and cluster is not None:
        raise ModelError("give at most one of --scheduler and --cluster")
    if (scheduler is not None or cluster is not None) and workers != 1:
        raise ModelError("--workers applies to the local process pool; a dask cluster has its "
                         "own (--cluster local:N)")
    if scheduler is not None:
        executor = DaskCluster(address=scheduler)
    elif cluster is not None:
        executor = DaskCluster.parse(cluster)
    else:
        executor = ProcessPool(workers=workers)
    spec = read_map(case)
    if plot is not None:
        if len(spec.axes) != 2:
            raise ModelError(f"--plot: heat maps need a map of 2 axes, this one has "
                             f"{len(spec.axes)} ({', '.join(a.name for a in spec.axes)})")
        if Path(plot).suffix.lower() not in (".png", ".pdf", ".svg"):
            raise ModelError(f"--plot {plot}: expected a .png, .pdf or .svg file")
        if Path(plot).is_dir():
            raise ModelError(f"--plot {plot}: is a directory")
    out_dir = Path(out) if out else Path(f"{Path(case).stem}-map")
    con = console()
    if as_json:
        result = run_map(spec, out_dir, executor=executor, resume=resume)
    else:
        with _progress_bar() as bar:
            task = bar.add_task("cases", total=spec.n_cases)

            def progress(p) -> None:
                bar.update(task, completed=p.done)

            result = run_map(spec, out_dir, executor=executor, resume=resume,
                             progress=progress)
    doc = result.summary()
    if plot is not None:
        from aeroservo.plots.lco_map import plot_lco_map

        plot_lco_map(result, plot)
        doc["files"]["plot"] = str(plot)
    if as_json:
        typer.echo(json_text(doc))
        return
    ex = doc["executor"]
    grid = " x ".join(f"{n} ({len(a['values'])})" for n, a in doc["axes"].items())
    found = "; ".join(_engine_line(name, e) for name, e in doc["engines"].items())
    con.print(f"[bold]{doc['cases']} cases[/] of {doc['model']} over {grid}: "
              f"{doc['computed']} computed, {doc['reused']} from the store; {found}; "
              f"{ex['engine']} of {ex['workers']} worker(s), {doc['seconds']:.1f} s")
    con.print(f"map in {doc['files']['netcdf']} (zarr: {doc['files']['zarr']}; case store: "
              f"{doc['files']['store']})" + (f"; plot {plot}" if plot else ""))
    if doc["failed"]:
        con.print(f"[yellow]{doc['failed']} case(s) failed[/] (case_status = error in the map; "
                  f"their messages in {doc['files']['errors']}; --resume tries them again)")


def _engine_line(name: str, doc: dict) -> str:
    what = "settled limit cycle" if name == "time-simulation" else "stable limit cycle"
    text = f"{name}: {doc['lco_cases']} with a {what}"
    if "statuses" in doc:
        text += " (" + ", ".join(f"{k} {v}" for k, v in doc["statuses"].items() if v) + ")"
    return text
