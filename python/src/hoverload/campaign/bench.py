"""``python -m hoverload bench campaign``: what Dask costs and gives, in one process.

The same batch (the first ``runs`` runs of a campaign, default 40 of ``quick``) is flown three
times in this process: in one plain loop (one reused rig, :func:`~hoverload.campaign.mission.fly_run`
per run, no Dask), then through Dask with a LocalCluster of 1 and of 2 single-threaded worker
processes, exactly as ``python -m hoverload campaign`` flies it (batches, the FMU plugin, priorities;
the Parquet writes left out).  Each time is the wall clock from the first submitted batch to the
last result; the clusters are started, and the FMUs shipped, before it (start-up is a fixed cost
per campaign, given apart).  The rows of the three are checked identical.

With the native engine installed (:mod:`hoverload.engines`), the three phases are flown by each
engine, fmpy first, the same runs, and every phase's rows are checked against the fmpy plain loop's.

Printed: the times, runs/s, **overhead at 1 worker** (Dask 1 / plain - 1; target <= 10 %) and
**speed-up at 2 workers** (plain / Dask 2; target >= 1.8x) of the fmpy engine, the **native engine's
runs/s over the fmpy engine's** on 2 workers (target >= 5x) and per CPU second (the ratio of what a
run costs, the least sensitive to neighbours), and how much CPU each phase got: the
CPU seconds its flying processes used over (wall x processes).  Below 1, other processes took
the cores: on a shared machine the ratios then say as much about the neighbours as about Dask.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa

from .design import Campaign
from .engine import dask_client, execute, make_batches, ship, worker_count
from .store import differences
from .worker import BatchResult, FMUPayload, fly_local

__all__ = ["Phase", "BenchResult", "run_bench", "format_bench", "OVERHEAD_MAX", "SPEEDUP_MIN"]

OVERHEAD_MAX = 0.10
"""Largest overhead of Dask with 1 worker over the plain loop (issue 10)."""
SPEEDUP_MIN = 1.8
"""Smallest speed-up of Dask with 2 workers over the plain loop on 2 cores (issue 10)."""
NATIVE_MIN = 5.0
"""Smallest runs/s of the native engine over the fmpy engine's on 2 workers (issue 19)."""


@dataclass
class Phase:
    name: str
    processes: int
    seconds: float
    cpu_seconds: float
    startup: float = 0.0
    load: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def cpu_share(self) -> float:
        return self.cpu_seconds / (self.seconds * self.processes) if self.seconds > 0 else 0.0


@dataclass
class BenchResult:
    runs: int
    steps: int
    phases: list[Phase] = field(default_factory=list)
    identical: bool = True

    def phase(self, name: str) -> Phase:
        return next(p for p in self.phases if p.name == name)

    @property
    def overhead_1(self) -> float:
        return self.phase("fmpy dask-1").seconds / self.phase("fmpy plain").seconds - 1.0

    @property
    def speedup_2(self) -> float:
        return self.phase("fmpy plain").seconds / self.phase("fmpy dask-2").seconds

    @property
    def native(self) -> bool:
        return any(p.name.startswith("native") for p in self.phases)

    @property
    def native_speedup_2(self) -> float:
        """Runs/s of the native engine on 2 workers over the fmpy engine's."""
        return self.phase("fmpy dask-2").seconds / self.phase("native dask-2").seconds

    def native_cpu_ratio(self, kind: str) -> float:
        """CPU seconds per run, fmpy over native, of phase ``kind`` (plain, dask-1, dask-2)."""
        return self.phase(f"fmpy {kind}").cpu_seconds / self.phase(f"native {kind}").cpu_seconds


def _plain(campaign: Campaign, specs: list[Any], ctrl: Path, plant: Path, engine: str) -> tuple[Phase, pa.Table]:
    load = os.getloadavg()
    t0, c0 = time.perf_counter(), time.process_time()
    table = fly_local(campaign, specs, ctrl, plant, engine=engine)
    return Phase(f"{engine} plain", 1, time.perf_counter() - t0, time.process_time() - c0, load=load), table


def _dask(campaign: Campaign, specs: list[Any], payloads: tuple[FMUPayload, ...], workers: int,
          engine: str) -> tuple[Phase, pa.Table]:
    s0 = time.perf_counter()
    with dask_client(workers=workers) as client:
        n = worker_count(client)
        client.wait_for_workers(workers, timeout=60)
        ship(client, payloads)
        startup = time.perf_counter() - s0
        batches = make_batches(campaign, specs, payloads[0].sha256, payloads[1].sha256, n, engine=engine)
        results: list[BatchResult] = []
        load = os.getloadavg()
        t0 = time.perf_counter()
        errors = execute(client, batches, results.append)
        seconds = time.perf_counter() - t0
    if errors:
        raise RuntimeError(f"bench: batches lost: {errors}")
    cpu = sum(r.worker["cpu_seconds"] for r in results)
    table = pa.concat_tables([r.table for r in results]).sort_by("index")
    return Phase(f"{engine} dask-{workers}", workers, seconds, cpu, startup, load), table


def run_bench(campaign: Campaign, controller_fmu: Path, plant_fmu: Path, runs: int | None = None) -> BenchResult:
    """Fly the batch three times; see the module docstring."""
    specs = campaign.runs()[: runs or 40]
    payloads = (FMUPayload.from_file(controller_fmu), FMUPayload.from_file(plant_fmu))
    steps = int(sum(round(45.0 / s.values["step"]) for s in specs))
    result = BenchResult(len(specs), steps)
    from ..engines.native import NativeEngineMissing, extension

    engines = ["fmpy", "native"]
    try:
        extension()
    except NativeEngineMissing:
        engines.pop()
    reference = None
    for engine in engines:
        _plain(campaign, specs[:2], Path(controller_fmu), Path(plant_fmu), engine)  # warm-up: imports, first FMU load
        plain, table = _plain(campaign, specs, Path(controller_fmu), Path(plant_fmu), engine)
        reference = table if reference is None else reference
        result.identical &= not differences(table, reference)
        result.phases.append(plain)
        for workers in (1, 2):
            phase, table = _dask(campaign, specs, payloads, workers, engine)
            result.phases.append(phase)
            result.identical &= not differences(table, reference)
    return result


def format_bench(r: BenchResult) -> str:
    import platform

    model = platform.processor() or platform.machine()
    try:
        model = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                     if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    lines = [f"hoverload bench campaign: the same {r.runs} runs ({r.steps} communication steps) flown three times"
             + (" by each engine" if r.native else " (native engine not installed: fmpy only)"),
             f"  machine: {model}, {os.cpu_count()} CPUs; Python {platform.python_version()}",
             "  phase            processes   time [s]   runs/s   CPU share   start-up [s]   load average before"]
    for p in r.phases:
        lines.append(f"  {p.name:<16} {p.processes:>9}   {p.seconds:8.2f}   {r.runs / p.seconds:6.2f}   {p.cpu_share:9.2f}"
                     f"   {p.startup:12.2f}   {p.load[0]:.2f} {p.load[1]:.2f} {p.load[2]:.2f}")
    o, s = r.overhead_1, r.speedup_2
    lines += [
        f"  fmpy overhead at 1 worker  (Dask 1 / plain - 1): {100 * o:+.1f} %  (target <= {100 * OVERHEAD_MAX:.0f} %: "
        f"{'met' if o <= OVERHEAD_MAX else 'MISSED'})",
        f"  fmpy speed-up at 2 workers (plain / Dask 2):     {s:.2f}x  (target >= {SPEEDUP_MIN}x: "
        f"{'met' if s >= SPEEDUP_MIN else 'MISSED'})",
    ]
    if r.native:
        n2 = r.native_speedup_2
        lines += [
            f"  native runs/s over fmpy's on 2 workers:         {n2:.2f}x  (target >= {NATIVE_MIN:g}x: "
            f"{'met' if n2 >= NATIVE_MIN else 'MISSED'})",
            "  fmpy CPU per run over native CPU per run:       "
            + ", ".join(f"{k} {r.native_cpu_ratio(k):.2f}x" for k in ("plain", "dask-1", "dask-2")),
        ]
    lines += [
        f"  rows of every phase identical: {'yes' if r.identical else 'NO'}",
        "  CPU seconds per run (what a run costs, whatever the neighbours take): "
        + ", ".join(f"{p.name} {p.cpu_seconds / r.runs:.3f}" for p in r.phases),
    ]
    if min(p.cpu_share for p in r.phases) < 0.9:
        lines.append("  note: a phase got less than 90 % of its cores' time (other processes were running): "
                     "the ratios are not the engine's alone; measure again on quiet cores")
    return "\n".join(lines)
