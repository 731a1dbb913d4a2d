"""``aeroservo lco ...``: limit-cycle prediction and maps (the command group; each command
lives in its own module, :mod:`~aeroservo.cli.lco_predict` and :mod:`~aeroservo.cli.lco_map`,
and registers itself on :data:`lco_app`)."""

from __future__ import annotations

import typer

from aeroservo.cli.app import app

__all__ = ["lco_app"]

lco_app = typer.Typer(help="Limit cycles: harmonic-balance prediction of LCO branches and LCO "
                      "maps over a case's parameters.", no_args_is_help=True)
app.add_typer(lco_app, name="lco")
