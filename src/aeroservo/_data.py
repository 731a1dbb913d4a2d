"""The packaged data files, for every layer: ``<package>/validation/data/<case>/<name>``.

A bottom-layer accessor (it imports nothing of aeroservo but :mod:`aeroservo.errors`), so that
the models can read their default parameters without importing :mod:`aeroservo.validation`,
which sits above them in the layers (``tests/test_layers.py``). The folder's contents and the
case names are described by :mod:`aeroservo.validation.data`.
"""

from __future__ import annotations

from pathlib import Path

from aeroservo.errors import ModelError

__all__ = ["DATA_DIR", "data_path"]

#: the packaged data folder
DATA_DIR = Path(__file__).parent / "validation" / "data"


def data_path(case: str, name: str) -> Path:
    """The packaged file ``validation/data/<case>/<name>``; ModelError if it is absent."""
    p = DATA_DIR / case / name
    if not p.is_file():
        raise ModelError(f"validation data: {p} not found")
    return p
