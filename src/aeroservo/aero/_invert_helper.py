"""The helper process of :mod:`aeroservo.aero._invert_parallel`: maps the shared file of
normalwash matrices and inverts its frequencies in place with
:func:`aeroservo.aero.dlm_kernel._invert_pair` on one BLAS thread (a separate module, so that
:mod:`~aeroservo.aero.dlm_kernel`, which starts the helpers, and the helper do not import each
other).

Line protocol: stdin a JSON header, then ``go``; stdout ``ready``, then ``done I`` per pair or
``error TYPE MESSAGE``.
"""

from __future__ import annotations

import json
import mmap
import signal
import sys

import numpy as np

__all__ = ["main"]


def main() -> int:
    """The helper: map the file, say ``ready``, wait for ``go``, invert its pairs."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    header = json.loads(sys.stdin.readline())
    n_k, n = int(header["n_k"]), int(header["n"])
    nbytes = 2 * n_k * n * n * 16
    with open(header["path"], "r+b") as fh:
        mm = mmap.mmap(fh.fileno(), nbytes)
    s = np.ndarray((n_k, n, n), dtype=np.complex128, buffer=mm, offset=0)
    d = np.ndarray((n_k, n, n), dtype=np.complex128, buffer=mm, offset=nbytes // 2)
    i_r = np.asarray(header["i_r"], dtype=np.intp)
    i_p = np.asarray(header["i_p"], dtype=np.intp)
    from aeroservo._blas import single_thread_blas
    from aeroservo.aero.dlm_kernel import _invert_pair

    out = sys.stdout
    out.write("ready\n")
    out.flush()
    if sys.stdin.readline().strip() != "go":
        return 0
    try:
        with single_thread_blas():
            for i in header["indices"]:
                _invert_pair(s[i], d[i], i_r, i_p)
                out.write(f"done {i}\n")
                out.flush()
    except Exception as exc:  # reported by the parent
        message = " ".join(str(exc).split())
        out.write(f"error {type(exc).__name__} {message}\n")
        out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
