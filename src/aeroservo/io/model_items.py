"""Small readers of model-file values (node lists, DOFs, components, optional names), shared
by the structure and the aircraft tables of :mod:`aeroservo.io.model_file`."""

from __future__ import annotations

from aeroservo.io.toml import KeyPath, Reader
from aeroservo.structure.model import Dof


def _flat_ints(v: object) -> list[int]:
    if isinstance(v, bool):
        return []
    if isinstance(v, int):
        return [v]
    if isinstance(v, list):
        return [x for item in v for x in _flat_ints(item)]
    return []


def _opt_name(r: Reader, base: KeyPath, t: dict) -> str | None:
    return r.string((*base, "name"), t["name"]) if "name" in t else None


def _dof(r: Reader, path: KeyPath, v: object) -> Dof:
    node, comp = r.integers(path, v, length=2)
    if not 1 <= comp <= 6:
        raise r.src.error(path, f"component {comp} out of range (1-6 = tx ty tz rx ry rz)")
    return Dof(node, comp)


def _components(r: Reader, path: KeyPath, v: object) -> str:
    if isinstance(v, int) and not isinstance(v, bool):
        v = str(v)
    s = r.string(path, v)
    if not s.isdigit() or any(c not in "123456" for c in s) or len(set(s)) != len(s):
        raise r.src.error(path, f"components {s!r}: expected distinct digits 1-6, e.g. "
                          "'123456'")
    return s


# ------------------------------------------------------------------------ aerodynamics
