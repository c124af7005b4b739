"""The Dask engine: a cluster (local or external), the FMUs shipped to it, batches as tasks.

By default a ``distributed.LocalCluster`` with one single-threaded worker process per core
(``--workers N`` to choose); with ``--scheduler ADDRESS`` the client joins an existing cluster
(``dask scheduler`` and ``dask worker ADDRESS`` started anywhere the ``hoverload`` package is
installed).  The FMUs go to every worker, also to workers that join or are restarted later, in the
:class:`~hoverload.campaign.worker.ShipFMUs` plugin.  The runs are cut into batches by their cost,
the costliest first and the last ones short (:func:`make_batches`); each batch is one task
(:func:`~hoverload.campaign.worker.fly_batch`); a task whose worker dies is run again elsewhere by the
scheduler (its rows do not depend on where it runs, nor on which runs share its batch).  Results are handed to ``on_result`` as they
complete, in completion order.
"""

from __future__ import annotations

import logging
import os
import uuid
from contextlib import ExitStack, contextmanager
from typing import TYPE_CHECKING, Callable, Iterator, Sequence

from .design import Campaign, RunSpec
from .mission import DURATION
from .worker import PLUGIN_NAME, Batch, BatchResult, FMUPayload, ShipFMUs, fly_batch

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["make_batches", "run_cost", "dask_client", "started_early", "ship", "cost", "execute", "worker_count"]


LOCAL_CONFIG = {
    "distributed.worker.profile.enabled": False,  # a stack sampler every 10 ms: CPU and growing memory
    "distributed.admin.log-length": 1000,
    "distributed.admin.low-level-log-length": 100,
    "distributed.admin.system-monitor.interval": "5s",  # samples for a dashboard we do not run (default 0.5 s)
    "distributed.admin.system-monitor.log-length": 120,  # ten minutes of them (default: an hour)
    "distributed.admin.tick.interval": "1s",  # the event loop's blocked-loop probe (default 20 ms)
    "distributed.worker.memory.monitor-interval": "1s",  # RSS against the memory limit (default 0.1 s)
    # Dask's environment of a new worker process without its MALLOC_TRIM_THRESHOLD_=65536: setting that
    # turns off glibc's adaptive mmap threshold, so each array of 128 KB or more (a run's noise, columns,
    # schedule: about 7 MB at 1 ms) is a fresh mmap, faulted in page by page; 300 envelope runs took
    # 265,674 minor page faults with it and 33,620 without. The threads stay at one per worker.
    "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1},
}
"""Dask settings of the LocalCluster: its workers' environment without a malloc trim threshold; no statistical profiler (it samples every 10 ms and keeps an hour of
profiles), short logs and monitor history, so the workers' memory stays flat over a long campaign; and
fewer wake-ups of each process's event loop, whose thread takes the GIL from the flight at every one:
with Dask's defaults a worker's other threads used 3-4 % of its CPU beside the flight, with these 0.5 %
(and the client's scheduler and nannies, 3 % of a core, 0.5 %)."""


RUN_OVERHEAD_STEPS = 2000.0
"""What a run costs beside its steps (plan, parameters, reset, record, metrics: about 13 ms of a worker on
this machine), counted in steps (one closed-loop step is about 6.5 us here)."""
TASKS_PER_WORKER = 4
"""Guided batches: each takes about 1/(TASKS_PER_WORKER x workers) of the work still to hand out."""
MIN_BATCH_STEPS = 50_000.0
"""The smallest batch worth a task (about 0.3 s of flying): the last batches are this small, so that no
worker waits long for another at the end."""
MAX_BATCH_RUNS = 16
"""The most runs in a task (a killed client loses at most its batches in flight)."""


def run_cost(spec: RunSpec) -> float:
    """Estimated work of a run in communication steps (a diverged run stops early; unknown beforehand)."""
    return DURATION / spec.values["step"] + RUN_OVERHEAD_STEPS


def cost(batch: Batch) -> float:
    """Estimated work of a batch: the sum of :func:`run_cost` over its runs."""
    return sum(run_cost(s) for s in batch.specs)


def make_batches(campaign: Campaign, specs: Sequence[RunSpec], controller_sha256: str, plant_sha256: str,
                 workers: int, size: int | None = None, engine: str = "fmpy") -> list[Batch]:
    """The runs in batches, costliest runs first (ties in index order), in the order to fly them.

    ``size`` fixes the runs per batch; by default the batches are guided: each holds about
    1/(:data:`TASKS_PER_WORKER` x ``workers``) of the work left, at least :data:`MIN_BATCH_STEPS` and
    at most :data:`MAX_BATCH_RUNS` runs, so the first are long and the last short (a batch's rows do not
    depend on which runs share it, or on their order).
    """
    order = sorted(specs, key=lambda s: (-run_cost(s), s.index))
    if size is not None:
        groups = [order[i : i + size] for i in range(0, len(order), size)]
    else:
        groups, left, i = [], sum(run_cost(s) for s in order), 0
        while i < len(order):
            target, group, work = max(MIN_BATCH_STEPS, left / (TASKS_PER_WORKER * max(1, workers))), [], 0.0
            while i < len(order) and work < target and len(group) < MAX_BATCH_RUNS:
                group.append(order[i])
                work += run_cost(order[i])
                i += 1
            groups.append(group)
            left -= work
    return [Batch(campaign, tuple(sorted(g, key=lambda s: s.index)), controller_sha256, plant_sha256, engine)
            for g in groups]


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None) -> Iterator[Client]:
    """A client of an external scheduler, or of a LocalCluster of ``workers`` single-threaded processes."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        client = Client(scheduler, timeout="20s")
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    n = workers or os.cpu_count() or 1
    with dask.config.set(LOCAL_CONFIG):  # the worker processes get the config from their nanny
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


@contextmanager
def started_early(workers: int | None, scheduler: str | None, payloads: tuple[FMUPayload, ...]) -> Iterator[Callable[[], Client]]:
    """Start the cluster (or join ``scheduler``) and ship the FMUs in a thread, while the caller prepares
    its runs (the design's Sobol points and scipy's import take about as long as the cluster's start-up);
    yields a function that waits for the client.  The cluster is closed on leaving, whatever happened."""
    from concurrent.futures import ThreadPoolExecutor

    stack = ExitStack()

    def start() -> Client:
        client = stack.enter_context(dask_client(workers, scheduler))
        ship(client, payloads)
        return client

    with ThreadPoolExecutor(1, thread_name_prefix="hoverload-cluster") as pool, stack:
        future = pool.submit(start)
        try:
            yield future.result
        finally:
            future.exception()  # wait for the start-up to end (or fail) before closing what it opened


def worker_count(client: Client) -> int:
    """Threads of the cluster (waits up to 20 s for a first worker)."""
    client.wait_for_workers(1, timeout=20)
    return max(1, sum(client.nthreads().values()))


def ship(client: Client, payloads: tuple[FMUPayload, ...]) -> None:
    """Register the FMU plugin: every worker, present or future, installs the FMUs once."""
    client.register_plugin(ShipFMUs(payloads), name=PLUGIN_NAME)


def execute(client: Client, batches: Sequence[Batch],
            on_result: Callable[[BatchResult], None]) -> list[str]:
    """Run every batch on the cluster, in the order given (:func:`make_batches`: the costliest first, so
    that the last tasks are short and no worker waits long for another at the end); return the errors of
    batches that could not be flown."""
    from distributed import as_completed

    session = uuid.uuid4().hex[:8]
    futures = {client.submit(fly_batch, b, key=f"hoverload-batch-{b.first}-{b.last}-{session}", pure=False,
                             priority=len(batches) - k): b for k, b in enumerate(batches)}
    errors = []
    for future in as_completed(futures):
        batch = futures[future]
        if future.status == "error":
            errors.append(f"runs {batch.first}-{batch.last}: {future.exception()!r}")
        else:
            on_result(future.result())
        future.release()
    return errors
