"""Command-line interface: ``aeroservo COMMAND ...``.

Only this package prints. Errors derived from :class:`~aeroservo.errors.AeroservoError` are
reported as one line on standard error, without a traceback, with exit code 2.

Modules: :mod:`~aeroservo.cli.app` (the typer app, :func:`main`, :func:`run`, error and
interrupt handling) and one per command group, each registering its commands on the app:
:mod:`~aeroservo.cli.structure` (``modes``), :mod:`~aeroservo.cli.aero` (``gaf``, ``rfa``),
:mod:`~aeroservo.cli.flutter`, :mod:`~aeroservo.cli.simulate`, :mod:`~aeroservo.cli.trim`,
:mod:`~aeroservo.cli.cases` (``run``), :mod:`~aeroservo.cli.model` (``models``, ``model
write|check|list``), :mod:`~aeroservo.cli.demo`, :mod:`~aeroservo.cli.validate` and
:mod:`~aeroservo.cli.export` (a plant to MATLAB), :mod:`~aeroservo.cli.lco` (the ``lco``
group) with :mod:`~aeroservo.cli.lco_predict` (``lco predict``) and
:mod:`~aeroservo.cli.lco_map` (``lco map``). Every
command that works on an aircraft takes MODEL as a built-in name or a model-file path.
"""

try:
    # isort: off
    # each module registers its commands on the app, in the order of ``aeroservo --help``
    from aeroservo.cli import structure  # noqa: F401
    from aeroservo.cli import aero  # noqa: F401
    from aeroservo.cli import flutter  # noqa: F401
    from aeroservo.cli import trim  # noqa: F401
    from aeroservo.cli import simulate  # noqa: F401
    from aeroservo.cli import cases  # noqa: F401
    from aeroservo.cli import demo  # noqa: F401
    from aeroservo.cli import validate  # noqa: F401
    from aeroservo.cli import model  # noqa: F401
    from aeroservo.cli import export  # noqa: F401
    from aeroservo.cli import lco  # noqa: F401
    from aeroservo.cli import lco_predict  # noqa: F401
    from aeroservo.cli import lco_map  # noqa: F401
    # isort: on
    from aeroservo.cli.app import EXIT_INPUT_ERROR, app, main, run
    from aeroservo.cli.app import _interrupt_hook as _interrupt_hook
except KeyboardInterrupt:  # Ctrl-C while the commands load (numpy, scipy): one line, 130
    import os
    import sys

    # only when this import is the command starting (the console script, python -m
    # aeroservo.cli); an importing program gets its KeyboardInterrupt
    if sys.argv[:1] != ["-m"] and os.path.basename(sys.argv[0] if sys.argv else "") \
            != "aeroservo":
        raise
    print("interrupted", file=sys.stderr, flush=True)
    os._exit(130)  # see aeroservo.cli.app.exit_interrupted

__all__ = ["EXIT_INPUT_ERROR", "app", "main", "run"]
