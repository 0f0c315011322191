"""Connecting to a Dask cluster, shared by the fuzzer and the benchmark harness.

``connect("local", jobs)`` starts a LocalCluster of ``jobs`` single-threaded
worker processes on 127.0.0.1 (no dashboard); any other address is a
running scheduler (``dask scheduler``), reached within 10 s or reported as a
:class:`~ltlreact.errors.LtlreactError` saying how to start one. Dask's own
log lines below ERROR are silenced, since the callers report progress
themselves. ``distributed`` is imported only when a cluster is asked for.

May import: :mod:`ltlreact.errors`.
"""

from __future__ import annotations

import logging
from typing import Any

from ltlreact.errors import LtlreactError

__all__ = ["connect"]

_LOGGERS = ("distributed", "distributed.nanny", "distributed.worker", "distributed.scheduler",
            "distributed.core")


def connect(address: str, jobs: int) -> tuple[Any, Any]:
    """Return ``(client, cluster)``; ``cluster`` is the LocalCluster for ``local``, else None.

    >>> connect("local", 0)
    Traceback (most recent call last):
    ...
    ltlreact.errors.LtlreactError: jobs=0 is invalid
      hint: pass the LocalCluster's worker count, an integer >= 1
    """
    if address == "local" and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise LtlreactError(f"jobs={jobs!r} is invalid",
                            hint="pass the LocalCluster's worker count, an integer >= 1")
    from distributed import Client, LocalCluster

    for name in _LOGGERS:
        logging.getLogger(name).setLevel(logging.ERROR)
    if address == "local":
        cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(address, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        raise LtlreactError(f"cannot reach the Dask scheduler at {address}: {exc}",
                            hint="start one with `dask scheduler` and workers with `dask "
                                 "worker ADDRESS` (docs/fuzzing.md, \"On a cluster\"), or "
                                 "pass --cluster local") from None
