"""BLAS thread control for loops over many small dense problems.

Multithreaded OpenBLAS spends more time synchronizing than computing on matrices of a few
hundred rows: measured here, one eigenvalue solution of a 142-state plant took 280 ms with the
default threads on a loaded 2-core machine and 3.5 ms with one thread. Loops over such
problems (root loci, p-k sweeps, rational-approximation iterations, simulations) run inside
:func:`single_thread_blas`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["single_thread_blas"]


_CONTROLLER: list = []  # threadpoolctl's controller, made once (finding the libraries takes ~1 ms)


@contextlib.contextmanager
def single_thread_blas() -> Iterator[None]:
    """Limit BLAS/LAPACK to one thread inside the block (no-op without threadpoolctl)."""
    if not _CONTROLLER:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # pragma: no cover - threadpoolctl is a dependency
            yield
            return
        import numpy  # noqa: F401  (load both BLAS libraries before they are looked up)
        import scipy.linalg  # noqa: F401

        _CONTROLLER.append(ThreadpoolController())
    with _CONTROLLER[0].limit(limits=1, user_api="blas"):
        yield
