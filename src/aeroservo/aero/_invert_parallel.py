"""The half-model AIC inversions of :func:`aeroservo.aero.dlm_kernel.half_model_qjj` shared
between this process and helper processes, with the same bits as one process.

The inversions (two complex n x n matrices per reduced frequency, LAPACK getrf + getri) are
most of the cost of a fine mesh's AICs: 17.6 of the 29.7 s of the built-in UAV's 1,392 boxes
at 16 k, on one core. The BLAS stays on one thread for the same bits every time, and LAPACK
holds the GIL, so Python threads do not help; processes do. The normalwash matrices are
written by the kernel into a file in ``/dev/shm`` mapped by this process and by ``workers - 1``
helper processes (a fresh interpreter running :func:`aeroservo.aero._invert_helper.main`: no
re-import of the caller's ``__main__`` as with multiprocessing's spawn). Each process inverts
its own frequencies in place, with the same function (:func:`~aeroservo.aero.dlm_kernel
._invert_pair`) on the same single-threaded BLAS: the result is bit for bit the serial one.
Measured on the 2-core machine, quiet: four 1,392-row inversions took 3.28 s in one process,
3.30 and 3.42 s in each of two processes at once.

The helpers start before the kernel pass, so that their start (about 0.8 s) overlaps it, and
the file is unlinked as soon as they have mapped it (the memory goes when the last mapping
does). A helper that cannot start leaves its frequencies to this process (a one-line
warning); one that fails later is an error. Helpers ignore SIGINT and are killed if this
process stops early.

Where it is not used (one process, as before): :data:`ENV_VAR` = 1, a single usable CPU, fewer
than :data:`PARALLEL_MIN` boxes or two frequencies, inside a multiprocessing child (a map's
pool worker: its siblings already use the cores), or no ``/dev/shm`` with room for the
matrices (a container's default 64 MB).
"""

from __future__ import annotations

import contextlib
import json
import logging
import mmap
import os
import select
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np

from aeroservo.errors import ModelError, SolverError

__all__ = ["ENV_VAR", "PARALLEL_MIN", "SHM_DIR", "inversion_processes", "shared_pair"]

log = logging.getLogger(__name__)

#: environment variable: the number of processes inverting the AICs (1: this one only)
ENV_VAR = "AEROSERVO_AIC_WORKERS"
#: fewer boxes than this are inverted in one process (a helper's start costs about 0.8 s)
PARALLEL_MIN = 600
#: at most this many processes by default
MAX_DEFAULT = 8
#: where the shared matrices live
SHM_DIR = "/dev/shm"
#: the folder that holds the ``aeroservo`` package
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
#: room left free in :data:`SHM_DIR` beyond the matrices
_SHM_MARGIN = 256 * 1024**2


def _usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _requested(workers: int | None) -> int | None:
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
            raise ModelError(f"workers: expected a whole number >= 1, got {workers!r}")
        return int(workers)
    text = os.environ.get(ENV_VAR)
    if text is None or not text.strip():
        return None
    try:
        value = int(text.strip())
    except ValueError:
        value = 0
    if value < 1:
        raise ModelError(f"{ENV_VAR}={text!r}: expected a whole number >= 1 (1: no helper "
                         "processes)")
    return value


def _shm_room(nbytes: int) -> bool:
    try:
        st = os.statvfs(SHM_DIR)
    except OSError:
        return False
    return st.f_bavail * st.f_frsize >= nbytes + _SHM_MARGIN


def inversion_processes(n_k: int, n: int, workers: int | None = None) -> int:
    """How many processes (this one included) invert ``n_k`` pairs of n x n matrices:
    ``workers``, else :data:`ENV_VAR`, else the usable CPUs (at most :data:`MAX_DEFAULT`);
    at most ``n_k``; 1 where helpers are not used (module docstring). An explicit
    ``workers`` or :data:`ENV_VAR` skips the :data:`PARALLEL_MIN` size threshold."""
    import multiprocessing

    asked = _requested(workers)
    if asked is None:
        if n < PARALLEL_MIN:
            return 1
        asked = min(_usable_cpus(), MAX_DEFAULT)
    count = min(asked, n_k)
    if count <= 1 or multiprocessing.parent_process() is not None:
        return 1
    if not _shm_room(2 * n_k * n * n * 16):
        return 1
    return count


@contextlib.contextmanager
def shared_pair(n_k: int, n: int, processes: int, i_r: np.ndarray, i_p: np.ndarray,
                invert_pair: Callable[..., None],
                ) -> Iterator[tuple[np.ndarray, np.ndarray, Callable]]:
    """Two (n_k, n, n) complex arrays in shared memory, helpers started on them, and the
    function ``invert(progress)`` that inverts every pair in place (this process and the
    helpers, frequencies dealt round-robin: this process takes 0, p, 2p, ...).
    ``invert_pair(s[i], d[i], i_r, i_p)`` is the inversion of one pair in this process
    (:func:`aeroservo.aero.dlm_kernel._invert_pair`, which the helpers run too). The arrays
    stay valid after the block (they keep their mapping); the helpers are gone."""
    nbytes = 2 * n_k * n * n * 16
    fd, path = tempfile.mkstemp(prefix="aeroservo-aic-", dir=SHM_DIR)
    helpers: list[_Helper] = []
    try:
        try:
            os.ftruncate(fd, nbytes)
            mm = mmap.mmap(fd, nbytes)
        finally:
            os.close(fd)
        s = np.ndarray((n_k, n, n), dtype=np.complex128, buffer=mm, offset=0)
        d = np.ndarray((n_k, n, n), dtype=np.complex128, buffer=mm, offset=nbytes // 2)
        del mm  # the arrays hold the mapping
        mine = list(range(0, n_k, processes))
        for w in range(1, processes):
            helpers.append(_Helper(path, n_k, n, list(range(w, n_k, processes)), i_r, i_p))

        def invert(progress: Callable[[int, int], None] | None) -> None:
            from aeroservo._blas import single_thread_blas

            for h in list(helpers):
                try:
                    h.wait_ready()
                except SolverError as exc:  # it could not start: its pairs are done here
                    log.warning("aeroservo: %s; inverting its %d AIC pairs in this process",
                                exc, len(h.indices))
                    h.stop()
                    helpers.remove(h)
                    mine.extend(h.indices)
            with contextlib.suppress(FileNotFoundError):
                os.unlink(path)  # every process has it mapped
            for h in helpers:
                h.go()
            done = 0
            with single_thread_blas():
                for i in mine:
                    invert_pair(s[i], d[i], i_r, i_p)
                    done += 1 + sum(h.poll() for h in helpers)
                    if progress is not None:
                        progress(done, n_k)
            for h in helpers:
                while not h.finished:
                    done += h.wait_one()
                    if progress is not None:
                        progress(done, n_k)

        invert.helpers = helpers  # type: ignore[attr-defined]
        yield s, d, invert
    finally:
        for h in helpers:
            h.stop()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)


class _Helper:
    """One helper process and its line protocol (stdin: a JSON header, then ``go``; stdout:
    ``ready``, then ``done I`` per pair or ``error TYPE MESSAGE``)."""

    def __init__(self, path: str, n_k: int, n: int, indices: Sequence[int], i_r: np.ndarray,
                 i_p: np.ndarray) -> None:
        self.indices = list(indices)
        self.left = len(self.indices)
        self._err = tempfile.TemporaryFile()
        # the helper imports this very package (the same code, so the same bits), also when
        # the caller put its folder on sys.path by hand: first on the helper's path unless
        # that path has it already (an installation: site-packages)
        bootstrap = (
            f"import os, sys; r = {str(_PACKAGE_ROOT)!r}; "
            "sys.path[:0] = [] if any(os.path.realpath(p or '.') == r for p in sys.path) "
            "else [r]; from aeroservo.aero._invert_helper import main; sys.exit(main())")
        self._proc = subprocess.Popen(
            [sys.executable, "-c", bootstrap],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._err,
            env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                 "MKL_NUM_THREADS": "1"})
        self._buf = b""
        header = {"path": path, "n_k": n_k, "n": n, "indices": self.indices,
                  "i_r": [int(i) for i in i_r], "i_p": [int(i) for i in i_p]}
        self._send(json.dumps(header))

    @property
    def finished(self) -> bool:
        return self.left == 0

    def _send(self, line: str) -> None:
        try:
            assert self._proc.stdin is not None
            self._proc.stdin.write(line.encode() + b"\n")
            self._proc.stdin.flush()
        except OSError:  # it has ended: its output's end (read next) says so
            pass

    def _line(self, timeout: float | None) -> str | None:
        """The next line from the helper (None: none within ``timeout`` s)."""
        assert self._proc.stdout is not None
        fd = self._proc.stdout.fileno()
        while b"\n" not in self._buf:
            ready, _, _ = select.select([fd], [], [], timeout)
            if not ready:
                return None
            chunk = os.read(fd, 65536)
            if not chunk:
                self._died()
            self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return line.decode()

    def _handle(self, line: str) -> int:
        if line.startswith("done "):
            self.left -= 1
            return 1
        if line.startswith("error "):
            kind, _, message = line[len("error "):].partition(" ")
            if kind == "SolverError":
                raise SolverError(message)
            raise SolverError(f"AIC inversion helper: {kind}: {message}")
        raise SolverError(f"AIC inversion helper: unexpected output {line[:200]!r}")

    def wait_ready(self) -> None:
        line = self._line(None)
        if line != "ready":
            self._handle(line or "")

    def go(self) -> None:
        self._send("go")

    def poll(self) -> int:
        """Pairs the helper finished since the last call, without waiting."""
        count = 0
        while not self.finished:
            line = self._line(0.0)
            if line is None:
                break
            count += self._handle(line)
        return count

    def wait_one(self) -> int:
        return self._handle(self._line(None) or "")

    def _died(self) -> None:
        code = self._proc.wait()
        self._err.seek(0)
        tail = self._err.read()[-1500:].decode(errors="replace").strip()
        raise SolverError(f"AIC inversion helper process ended unexpectedly (exit code {code})"
                          + (f": {tail.splitlines()[-1]}" if tail else ""))

    def stop(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        for f in (self._proc.stdin, self._proc.stdout):
            if f is not None:
                with contextlib.suppress(OSError):
                    f.close()
        self._err.close()
