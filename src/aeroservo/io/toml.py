"""Reading model parameters from the ``[parameters]`` table of a validation TOML file."""

from __future__ import annotations

import tomllib
from collections.abc import Iterable
from pathlib import Path

from aeroservo.errors import ModelError

__all__ = ["read_parameters"]


def read_parameters(path: str | Path, names: Iterable[str], what: str) -> dict:
    """The values of ``names`` from the ``[parameters]`` table of ``path``; errors name
    ``what``, the file and the missing keys."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ModelError(f"{what}: cannot read {p}: {exc}") from exc
    table = data.get("parameters")
    if not isinstance(table, dict):
        raise ModelError(f"{what}: {p} has no [parameters] table")
    names = list(names)
    missing = [n for n in names if n not in table]
    if missing:
        raise ModelError(f"{what}: {p} [parameters] lacks {missing}")
    return {n: table[n] for n in names}
