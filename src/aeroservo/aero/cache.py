"""On-disk cache of aerodynamic influence matrices, keyed by a hash of every input.

The doublet-lattice AICs are the expensive part of the generalized aerodynamic forces and
depend only on the box geometry, the Mach number, the reduced frequencies, the reference
length and the method, so they are cached at that level: a change of modes, splines or
control surfaces reuses them. Files are written atomically (temporary file, then rename), so
an interrupted run never leaves a half-written entry. The directory is ``$AEROSERVO_CACHE_DIR``
if set, else ``~/.cache/aeroservo``.
"""

from __future__ import annotations

import hashlib
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["AICCache", "default_cache", "hash_arrays"]

log = logging.getLogger(__name__)

#: bump when the meaning of cached data changes
CACHE_VERSION = "aic-3"  # aic-2: one BLAS thread (bit-reproducible); aic-3: the key names
# the DLM implementation and its version (aeroservo.aero.dlm_kernel.implementation_tag)


def hash_arrays(*items: object) -> str:
    """SHA-256 of arrays (dtype, shape and bytes) and of the ``repr`` of other items."""
    h = hashlib.sha256(CACHE_VERSION.encode())
    for item in items:
        if isinstance(item, np.ndarray):
            a = np.ascontiguousarray(item)
            h.update(str(a.dtype).encode())
            h.update(str(a.shape).encode())
            h.update(a.tobytes())
        else:
            h.update(repr(item).encode())
        h.update(b"|")
    return h.hexdigest()


@dataclass(frozen=True)
class AICCache:
    """A directory of ``.npz`` files, one per key."""

    directory: Path

    def path(self, key: str) -> Path:
        return Path(self.directory) / f"{key}.npz"

    def load(self, key: str) -> dict[str, np.ndarray] | None:
        p = self.path(key)
        if not p.exists():
            return None
        try:
            with np.load(p, allow_pickle=False) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError) as exc:  # a corrupt entry is recomputed, not fatal
            log.warning("ignoring unreadable cache entry %s: %s", p, exc)
            return None

    def save(self, key: str, **arrays: np.ndarray) -> None:
        # the project's one atomic-write helper (a dependency-free module that every layer
        # may use): the temporary file is removed on any error or interrupt
        from aeroservo._atomic import atomic_path

        d = Path(self.directory)
        try:
            with atomic_path(self.path(key)) as tmp, open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
        except OSError as exc:  # caching is an optimization: never fail the computation
            log.warning("could not write cache entry in %s: %s", d, exc)


def default_cache() -> AICCache:
    """The cache in ``$AEROSERVO_CACHE_DIR`` or ``~/.cache/aeroservo``."""
    env = os.environ.get("AEROSERVO_CACHE_DIR")
    return AICCache(Path(env) if env else Path.home() / ".cache" / "aeroservo")
