"""The local process pool of the LCO maps (the default executor): ``workers`` processes
(spawned, one BLAS thread each) running the chunks of a map.

The standard :class:`concurrent.futures.ProcessPoolExecutor` is broken for good when one of
its workers dies (killed by a signal, out of memory): every pending future fails with
``BrokenProcessPool``. :class:`ProcessPool` then keeps the results that had arrived, starts a
new pool and resubmits the unfinished chunks, so a killed worker costs only its chunk. A chunk
that kills its worker every time (a crash in the case itself) stops the map after
:attr:`ProcessPool.max_restarts` restarts without progress. Workers ignore SIGINT: Ctrl-C
reaches the caller, which stops the pool and its processes.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from aeroservo.errors import ModelError, SolverError

__all__ = ["ProcessPool"]

log = logging.getLogger(__name__)


def _init_worker() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's to handle


@dataclass(frozen=True)
class ProcessPool:
    """A local process pool.

    Attributes
    ----------
    workers : number of worker processes (>= 1).
    max_restarts : restarts of the pool in a row without a finished chunk before the map
        stops with an error.
    """

    workers: int = 1
    max_restarts: int = 3

    name = "pool"

    def __post_init__(self) -> None:
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) \
                or not 1 <= self.workers <= 1024:
            raise ModelError(f"--workers: expected an integer from 1 to 1024, got "
                             f"{self.workers!r}")

    @contextlib.contextmanager
    def session(self) -> Iterator[_PoolSession]:
        """The pool, started lazily by the first :meth:`_PoolSession.run`."""
        s = _PoolSession(self)
        try:
            yield s
        finally:
            s.close()

    def describe(self) -> dict:
        return {"engine": "pool", "workers": self.workers}


class _PoolSession:
    def __init__(self, pool: ProcessPool) -> None:
        self.pool = pool
        self.workers = pool.workers
        #: the workers see this process's files (they store their records themselves)
        self.shared_filesystem = True
        self._ex: ProcessPoolExecutor | None = None

    def _executor(self) -> ProcessPoolExecutor:
        if self._ex is None:
            self._ex = ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("spawn"),
                initializer=_init_worker)
        return self._ex

    def close(self, *, kill: bool = False) -> None:
        ex, self._ex = self._ex, None
        if ex is None:
            return
        procs = list((getattr(ex, "_processes", None) or {}).values())
        if kill:  # an interrupt: stop the workers now rather than after their chunk
            for p in procs:
                with contextlib.suppress(Exception):
                    p.terminate()
        ex.shutdown(wait=True, cancel_futures=True)

    def run(self, fn: Callable[[Any], Any], tasks: Sequence[Any],
            on_result: Callable[[int, Any], None]) -> None:
        """``fn(*task)`` for every task on the pool; ``on_result(i, result)`` in the caller's
        process as each finishes (in completion order). A dead worker's chunks are rerun on
        a new pool (module notes)."""
        pending = set(range(len(tasks)))
        stalls = 0
        try:
            while pending:
                ex = self._executor()
                futures = {ex.submit(fn, *tasks[i]): i for i in sorted(pending)}
                progressed = False
                try:
                    remaining = set(futures)
                    while remaining:
                        done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
                        for f in sorted(done, key=lambda f: futures[f]):
                            result = f.result()  # BrokenProcessPool: a worker died
                            i = futures[f]
                            pending.discard(i)
                            progressed = True
                            on_result(i, result)
                except BrokenProcessPool:
                    # keep what had finished, then a new pool for the rest
                    for f, i in sorted(futures.items(), key=lambda fi: fi[1]):
                        if i in pending and f.done() and not f.cancelled() \
                                and f.exception() is None:
                            pending.discard(i)
                            progressed = True
                            on_result(i, f.result())
                    stalls = 0 if progressed else stalls + 1
                    log.warning("aeroservo: a worker of the process pool died; restarting "
                                "the pool for the %d unfinished chunks", len(pending))
                    self.close()
                    if stalls > self.pool.max_restarts:
                        raise SolverError(
                            f"the process pool broke {stalls} times in a row without "
                            f"finishing a chunk ({len(pending)} chunks left): a case crashes "
                            "its worker") from None
        except BaseException:
            self.close(kill=True)
            raise
