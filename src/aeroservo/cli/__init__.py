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

import os as _os
import signal as _signal
import sys as _sys

#: this import is the command starting (the console script, python -m aeroservo.cli), not a
#: program importing the package
_COMMAND = _sys.argv[:1] == ["-m"] or _os.path.basename(_sys.argv[0] if _sys.argv else "") \
    == "aeroservo"
#: SIGINTs received while the commands load: Python drops a KeyboardInterrupt raised inside
#: some import-machinery callbacks ("Exception ignored in ... _get_module_lock"), which left
#: the command running; the flag keeps such an interrupt
_interrupts: list[int] = []


def _note_interrupt(signum, frame):
    _interrupts.append(signum)
    raise KeyboardInterrupt


_unraisable = _sys.unraisablehook


def _quiet_interrupt(unraisable) -> None:
    # the dropped interrupt: noted (above), not printed as "Exception ignored"
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        _interrupts.append(int(_signal.SIGINT))
        return
    _unraisable(unraisable)


_noting = _COMMAND and _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler
if _noting:
    _signal.signal(_signal.SIGINT, _note_interrupt)
    _sys.unraisablehook = _quiet_interrupt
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
    if _noting:
        _signal.signal(_signal.SIGINT, _signal.default_int_handler)
        _sys.unraisablehook = _unraisable
    if _interrupts:  # an interrupt that an import swallowed
        raise KeyboardInterrupt
except KeyboardInterrupt:  # Ctrl-C while the commands load (numpy, scipy): one line, 130
    import os
    import sys

    # only when this import is the command starting (the console script, python -m
    # aeroservo.cli); an importing program gets its KeyboardInterrupt
    if not _COMMAND:
        raise
    print("interrupted", file=sys.stderr, flush=True)
    os._exit(130)  # see aeroservo.cli.app.exit_interrupted

__all__ = ["EXIT_INPUT_ERROR", "app", "main", "run"]
