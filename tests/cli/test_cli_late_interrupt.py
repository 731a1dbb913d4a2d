"""A Ctrl-C that arrives after a command has finished, while the interpreter shuts down, is
ignored: the exit status stays the command's and nothing is printed (before, it was a
'KeyboardInterrupt' in the exit handlers, or a death by SIGINT, status -2, once the
interpreter had restored the default handler)."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def test_sigint_during_shutdown_keeps_the_status():
    code = textwrap.dedent("""
        import atexit, os, signal, sys, time

        def late():  # runs during the interpreter's shutdown, after the command returned
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)

        atexit.register(late)
        sys.argv = ["aeroservo", "models"]
        from aeroservo.cli import run
        run()
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0
    assert p.stderr == ""
    assert p.stdout.strip()  # the command's own output
