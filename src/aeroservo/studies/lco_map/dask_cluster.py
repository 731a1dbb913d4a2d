"""dask.distributed as the executor of the LCO maps: a running scheduler (``--scheduler
ADDRESS``) or a :class:`distributed.LocalCluster` of ``N`` single-threaded worker processes
started for the map (``--cluster local:N``).

The chunks are submitted as tasks (``pure=False``: every chunk runs, none is deduplicated)
and their results gathered as they complete. A worker that dies (killed, out of memory) has
its tasks rescheduled on the others by the scheduler, and its nanny restarts it; a task that
kills ``distributed.scheduler.allowed-failures`` workers fails the map. A scheduler that does
not answer within :attr:`DaskCluster.timeout` is a one-line :class:`ModelError`, found before
anything is written.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from aeroservo.errors import ModelError

__all__ = ["LOCAL_CLUSTER_CONFIG", "DaskCluster"]

log = logging.getLogger(__name__)

#: dask settings of the LocalCluster started for a map (the nannies pass them on to their
#: workers). The defaults suit interactive, I/O-bound work; these CPU-bound chunks run one
#: task per single-threaded worker, and every periodic callback of a worker's event loop
#: takes the GIL from the task and, on a machine with as many workers as cores, the core
#: from another worker. Measured idle on 2 cores (one worker, 10 s): the worker and the
#: scheduler's process used 0.19 + 0.34 CPU-s with the defaults, 0.03 + 0.05 with these.
#: None of them changes a result, the rescheduling of a dead worker's tasks, or the nanny's
#: restart of it.
LOCAL_CLUSTER_CONFIG: dict[str, object] = {
    # the statistical profiler samples every task's stack every 10 ms
    "distributed.worker.profile.enabled": False,
    # the event-loop-blocked check, 50 times a second by default
    "distributed.admin.tick.interval": "1s",
    # CPU, memory and GIL sampling of every server, twice a second by default
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.admin.system-monitor.gil.enabled": False,
    # the nannies' memory poll, ten times a second by default (the memory limits still act)
    "distributed.worker.memory.monitor-interval": "1s",
    # the environment of the spawned workers without dask's MALLOC_TRIM_THRESHOLD_=65536: a
    # fixed trim threshold switches off glibc's dynamic mmap threshold, so every temporary
    # array above 128 kB is mapped, faulted in page by page and unmapped again. Measured
    # (100 Conner cases, 1 worker): 9,550-11,074 minor page faults with it, 342 without
    # (the pool's worker: 155), and the task's CPU time 4-7 % above the pool's without it.
    "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1,
                                            "OPENBLAS_NUM_THREADS": 1},
}


@dataclass(frozen=True)
class DaskCluster:
    """A dask.distributed cluster.

    Attributes
    ----------
    address : a scheduler's address (``tcp://host:8786``), or None for a LocalCluster.
    local_workers : workers of the LocalCluster (``address`` None).
    timeout : seconds to wait for the scheduler to answer.
    """

    address: str | None = None
    local_workers: int | None = None
    timeout: float = 5.0

    name = "dask"

    def __post_init__(self) -> None:
        if (self.address is None) == (self.local_workers is None):
            raise ModelError("DaskCluster: give exactly one of address (a scheduler) or "
                             "local_workers (a LocalCluster)")
        if self.local_workers is not None and (
                isinstance(self.local_workers, bool) or not isinstance(self.local_workers, int)
                or not 1 <= self.local_workers <= 1024):
            raise ModelError(f"--cluster local:N: expected N from 1 to 1024, got "
                             f"{self.local_workers!r}")
        if self.address is not None and (not isinstance(self.address, str)
                                         or not self.address.strip()):
            raise ModelError(f"--scheduler: expected an address such as tcp://host:8786, got "
                             f"{self.address!r}")

    @classmethod
    def parse(cls, cluster: str) -> DaskCluster:
        """``"local:N"`` (the ``--cluster`` option) as a LocalCluster of N workers."""
        kind, _, n = cluster.partition(":")
        if kind != "local" or not n.isdigit():
            raise ModelError(f"--cluster: expected local:N (N workers), got {cluster!r}")
        return cls(local_workers=int(n))

    @contextlib.contextmanager
    def session(self) -> Iterator[_DaskSession]:
        """A connected client (and the LocalCluster it runs on), closed at the end."""
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - a core dependency
            raise ModelError(f"dask.distributed is not installed ({exc})") from None
        cluster = None
        try:
            if self.address is None:
                import dask

                with dask.config.set(LOCAL_CLUSTER_CONFIG):
                    cluster = LocalCluster(n_workers=self.local_workers,
                                           threads_per_worker=1, processes=True,
                                           dashboard_address=None,
                                           silence_logs=logging.ERROR)
                client = Client(cluster, timeout=self.timeout)
            else:
                try:
                    client = Client(self.address, timeout=self.timeout)
                except (OSError, TimeoutError, ValueError) as exc:
                    reason = " ".join(str(exc).split())[:200] or type(exc).__name__
                    raise ModelError(f"--scheduler {self.address}: no dask scheduler answered "
                                     f"within {self.timeout:g} s ({reason})") from None
            try:
                # a LocalCluster's workers share this machine's files; a remote
                # scheduler's may not: their records are then stored here
                yield _DaskSession(client, shared_filesystem=cluster is not None)
            finally:
                client.close()
        finally:
            if cluster is not None:
                cluster.close()

    def describe(self) -> dict:
        return {"engine": "dask", "address": self.address, "workers": self.local_workers}


class _DaskSession:
    def __init__(self, client, *, shared_filesystem: bool) -> None:
        self.client = client
        self.shared_filesystem = shared_filesystem

    @property
    def workers(self) -> int:
        return max(len(self.client.scheduler_info().get("workers", {})), 1)

    def run(self, fn: Callable[[Any], Any], tasks: Sequence[Any],
            on_result: Callable[[int, Any], None]) -> None:
        """``fn(*task)`` for every task on the cluster; ``on_result(i, result)`` here as each
        finishes."""
        from distributed import as_completed

        futures = {}
        for i, t in enumerate(tasks):
            futures[self.client.submit(fn, *t, pure=False)] = i
        try:
            for f in as_completed(list(futures)):
                # released once gathered: a worker that dies later does not make the
                # scheduler recompute a result already here
                on_result(futures.pop(f), f.result())
        except BaseException:
            self.client.cancel(list(futures), force=True)
            raise
