"""The ``aeroservo`` application: the typer app, its entry points and error handling.

Only the CLI prints. Errors derived from :class:`~aeroservo.errors.AeroservoError` (bad input,
a model a command does not apply to, ...) and unreadable or unwritable files are reported as
one line on standard error, without a traceback, with exit status 2; usage errors exit 2 as
well, an interrupt 130. The command groups live in the sibling modules (one each) and
register themselves on :data:`app` when :mod:`aeroservo.cli` is imported.
"""

from __future__ import annotations

import re
import sys

import typer
from rich.console import Console

from aeroservo.errors import AeroservoError

__all__ = ["EXIT_INPUT_ERROR", "EXIT_INTERRUPTED", "MAX_OPTION_COUNT", "MODEL_HELP", "app",
           "console", "exit_interrupted", "file_stem", "json_text", "main", "option_number",
           "resolve_aircraft", "run", "write_text_atomic"]

app = typer.Typer(
    name="aeroservo",
    help="Aeroservoelastic models, flutter and free-play LCO simulation. SI units; "
    "frequencies in Hz unless stated.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_INPUT_ERROR = 2
#: largest count (e.g. of modes) an option takes before the model says how many it has
MAX_OPTION_COUNT = 10**6
#: help of the MODEL argument of the commands that work on an aircraft
MODEL_HELP = "built-in model name (e.g. 'uav'; 'aeroservo models' lists them) or model file"


@app.callback()
def _root() -> None:
    """Aeroservoelastic models, flutter and free-play LCO simulation (SI units)."""


def console() -> Console:
    """The output console: wide tables when the output is not a terminal (files, pipes)."""
    return Console(highlight=False, width=None if sys.stdout.isatty() else 140)


def resolve_aircraft(model: str, command: str):
    """The :class:`~aeroservo.ase.aircraft.Aircraft` named by MODEL, a built-in name or a
    model-file path (:func:`aeroservo.models.registry.resolve_model`); an unknown name, a
    built-in model that is not an aircraft (the message names ``command``) or a model file
    that cannot be read is a one-line :class:`~aeroservo.errors.ModelError`."""
    from aeroservo.io.nastran.bdf_import import is_deck
    from aeroservo.models.registry import resolve_model

    if is_deck(model):
        # a Nastran deck: what its import assumed (e.g. SI units) goes to standard error
        from aeroservo.io.nastran import read_deck

        deck = read_deck(model)
        for note in deck.notes:
            print(f"note: {model}: {note}", file=sys.stderr)
        return deck.aircraft
    return resolve_model(model, command)


def file_stem(*parts: str) -> str:
    """A file-name stem from labels (model and configuration names): runs of characters other
    than letters, digits, '.', '-' and '_' become '_'."""
    return "_".join(re.sub(r"[^A-Za-z0-9._-]+", "_", p).strip("_") for p in parts if p)


def option_number(where: str, option: str, value: float, *, minimum: float | None = None,
                  maximum: float | None = None, positive: bool = False,
                  unit: str = "") -> float:
    """A numeric command option checked where it enters: finite and within its bounds
    (:func:`aeroservo._checks.bounded_number`); the message names ``where`` (the command)
    and ``option``."""
    from aeroservo._checks import bounded_number

    return bounded_number(f"{where}: {option}", value, minimum=minimum, maximum=maximum,
                          positive=positive, unit=unit)


def json_text(doc) -> str:
    """Strict JSON text of a command's result document: non-finite numbers as ``null`` with
    the reason beside them (:func:`aeroservo._json.dumps`), never ``NaN`` or ``Infinity``."""
    from aeroservo._json import dumps

    return dumps(doc)


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (:func:`aeroservo.io.atomic.write_text_atomic`)."""
    from aeroservo.io.atomic import write_text_atomic as write

    write(path, text)


def main(argv: list[str] | None = None) -> int:
    """Run the CLI and return its exit status (usage errors: 2, aeroservo input errors: 2,
    interrupted: 130). Every error is one line on standard error (a usage error: the message
    and where to find help); an interrupt prints ``interrupted``. BLAS runs single-threaded:
    aeroservo's dense problems are small (see :mod:`aeroservo._blas`)."""
    import warnings

    from aeroservo._blas import single_thread_blas
    from aeroservo.errors import ExtrapolationWarning

    previous_hook = sys.unraisablehook
    sys.unraisablehook = _interrupt_hook(previous_hook)
    args = sys.argv[1:] if argv is None else list(argv)
    try:
        with single_thread_blas(), warnings.catch_warnings():
            # the commands report extrapolated results themselves (e.g. flutter crossings
            # beyond the fitted k), once, instead of a warning per plant built
            warnings.simplefilter("ignore", ExtrapolationWarning)
            code = _invoke(args)
    except AeroservoError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except OSError as exc:  # an output path that cannot be written, an unreadable input
        where = f" {exc.filename}" if exc.filename else ""
        print(f"error: cannot access{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    finally:
        sys.unraisablehook = previous_hook
    if code == EXIT_INTERRUPTED:
        print("interrupted", file=sys.stderr)
    return code


#: exit status of an interrupted command (128 + SIGINT)
EXIT_INTERRUPTED = 130


def _invoke(args: list[str]) -> int:
    """Run the typer app without its standalone handling: usage errors as one or two lines
    (the message, then where to find help), an interrupt as :data:`EXIT_INTERRUPTED`."""
    from typer._click import exceptions as click

    command = typer.main.get_command(app)
    try:
        rv = command.main(args=args, prog_name="aeroservo", standalone_mode=False)
    except click.NoArgsIsHelpError as exc:
        typer.echo(exc.ctx.get_help() if exc.ctx is not None else exc.format_message())
        return exc.exit_code
    except click.UsageError as exc:
        ctx = exc.ctx
        path = ctx.command_path if ctx is not None else "aeroservo"
        names = getattr(command, "commands", {})
        if path == "aeroservo" and args and args[0] in names:  # an option of a command
            path = f"aeroservo {args[0]}"
        message = " ".join(exc.format_message().split())
        print(f"error: {message}", file=sys.stderr)
        print(f"(see '{path} --help')", file=sys.stderr)
        return exc.exit_code
    except click.ClickException as exc:
        print(f"error: {' '.join(exc.format_message().split())}", file=sys.stderr)
        return exc.exit_code
    except typer.Abort:
        return EXIT_INTERRUPTED
    return rv if isinstance(rv, int) and not isinstance(rv, bool) else 0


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
    """Console-script wrapper: exit with :func:`main`'s status (:func:`exit_interrupted` after
    an interrupt)."""
    code = main()
    if code == EXIT_INTERRUPTED:
        exit_interrupted()
    # the command has finished, its files complete: a Ctrl-C from here on would land in the
    # interpreter's shutdown, whose SIGINT handler is the default again, and kill the process
    # (status -2 to the parent, no message) although nothing is left to interrupt
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


def exit_interrupted() -> None:
    """Exit with status 130 at once, the output flushed. A normal exit could end in a
    SIGINT death instead (status -2 to the parent): CPython remembers a KeyboardInterrupt
    that passed through C code calling Python (an import, for instance) even when Python
    code handled it, and re-raises SIGINT on itself at exit."""
    import os

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(EXIT_INTERRUPTED)
