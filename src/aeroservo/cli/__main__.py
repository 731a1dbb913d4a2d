"""``python -m aeroservo.cli``: the ``aeroservo`` command."""

from aeroservo.cli import run

run()
