"""Input checks of the Theodorsen aerodynamics: hinge positions, semi-chords and reduced
frequencies."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo._checks import real_number as _real_float
from aeroservo.errors import ModelError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def _hinge(name: str, value: object) -> float:
    c = _real_float(name, value)
    if not -1.0 < c < 1.0:
        raise ModelError(f"{name}: flap hinge position must satisfy -1 < c < 1, got {c}")
    return c


def _semi_chord(name: str, value: object) -> float:
    b = _real_float(name, value)
    if b <= 0.0:
        raise ModelError(f"{name}: semi-chord must be > 0, got {b}")
    return b


def _reduced_frequencies(k: ArrayLike) -> FloatArray:
    """Return ``k`` as a float array; raise ModelError unless every entry is finite and >= 0."""
    if np.iscomplexobj(k):
        raise ModelError("k: reduced frequency must be real, got a complex value")
    try:
        arr = np.asarray(k, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"k: expected real reduced frequencies, got {k!r}") from exc
    bad = ~(np.isfinite(arr) & (arr >= 0.0))
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = f"k[{', '.join(map(str, idx))}]" if arr.ndim else "k"
        raise ModelError(
            f"{where}: reduced frequency must be finite and >= 0, got {arr[idx] if idx else arr}"
        )
    return arr
