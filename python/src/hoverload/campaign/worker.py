"""What runs on a Dask worker: the FMUs it was shipped, its reused rig, and one batch of runs.

The FMUs travel as bytes with their SHA-256 (:class:`FMUPayload`) inside a worker plugin
(:class:`ShipFMUs`): every worker, also one that joins or is restarted later, writes them once into
its own local directory after checking the digest, so nothing assumes a shared filesystem.
:func:`fly_batch` flies a :class:`Batch` on the worker's :class:`~hoverload.master.Rig`, made once per
worker process and reused across runs through ``fmi2Reset``; after a run that failed or diverged the
rig is rebuilt, so that no instance in an error state flies the next run.  It returns the rows and a
little about the worker (its RSS, the runs it has flown), which the client logs apart from the rows.

The same code runs in the client's own process for the plain loop of the benchmark.
"""

from __future__ import annotations

import hashlib
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa

from ..engines import open_rig
from .design import Campaign, RunSpec
from .mission import fly_run
from .verdicts import rows_table

__all__ = ["FMUPayload", "ShipFMUs", "Batch", "BatchResult", "fly_batch", "fly_local", "PLUGIN_NAME"]

PLUGIN_NAME = "hoverload-fmus"

_FMUS: dict[str, Path] = {}
"""SHA-256 -> the FMU's file on this worker."""
_RIGS: dict[tuple[str, str, str], Any] = {}
"""(controller SHA-256, plant SHA-256, engine) -> this process's rig (:mod:`hoverload.engines`)."""
_STATS = {"runs": 0, "rebuilds": 0}


@dataclass(frozen=True)
class FMUPayload:
    """An FMU archive as bytes and its SHA-256."""

    name: str
    data: bytes
    sha256: str

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> FMUPayload:
        data = Path(path).read_bytes()
        return cls(Path(path).name, data, hashlib.sha256(data).hexdigest())

    def install(self, directory: Path) -> Path:
        """Write the archive into ``directory`` once (checked against its digest); return its path."""
        if self.sha256 in _FMUS and _FMUS[self.sha256].is_file():
            return _FMUS[self.sha256]
        if hashlib.sha256(self.data).hexdigest() != self.sha256:
            raise RuntimeError(f"{self.name}: the bytes received do not match their SHA-256 {self.sha256}")
        folder = directory / self.sha256[:16]
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / self.name
        tmp = folder / f".{self.name}.{os.getpid()}.tmp"
        tmp.write_bytes(self.data)
        os.replace(tmp, path)
        _FMUS[self.sha256] = path
        return path


try:
    from distributed.diagnostics.plugin import WorkerPlugin
except ImportError:  # pragma: no cover - distributed is pinned
    WorkerPlugin = object  # type: ignore[misc,assignment]


class ShipFMUs(WorkerPlugin):  # type: ignore[misc,valid-type]
    """Worker plugin carrying the FMUs; ``setup`` installs them on each worker."""

    name = PLUGIN_NAME

    def __init__(self, payloads: tuple[FMUPayload, ...]) -> None:
        self.payloads = payloads

    def setup(self, worker: Any) -> None:
        directory = Path(worker.local_directory) / "hoverload-fmus"
        for payload in self.payloads:
            payload.install(directory)


@dataclass(frozen=True)
class Batch:
    """Runs to fly together on one worker."""

    campaign: Campaign
    specs: tuple[RunSpec, ...]
    controller_sha256: str
    plant_sha256: str
    engine: str = "fmpy"
    """The co-simulation engine that flies it (:mod:`hoverload.engines`)."""

    @property
    def first(self) -> int:
        return self.specs[0].index

    @property
    def last(self) -> int:
        return self.specs[-1].index


@dataclass
class BatchResult:
    table: pa.Table
    worker: dict[str, Any]
    """pid, host, rss (bytes), runs flown by this process so far, rig rebuilds, wall and CPU seconds of the batch."""


def _rig(batch: Batch) -> Any:
    key = (batch.controller_sha256, batch.plant_sha256, batch.engine)
    rig = _RIGS.get(key)
    if rig is None:
        missing = [s for s in key[:2] if s not in _FMUS]
        if missing:
            raise RuntimeError(f"FMU(s) {', '.join(m[:12] for m in missing)} were not shipped to this worker "
                               f"(the {PLUGIN_NAME} plugin did not run here)")
        rig = _RIGS[key] = open_rig(batch.engine, "fmu", _FMUS[key[0]], _FMUS[key[1]])
    return rig


def _drop_rig(batch: Batch) -> None:
    rig = _RIGS.pop((batch.controller_sha256, batch.plant_sha256, batch.engine), None)
    if rig is not None:
        rig.close()
        _STATS["rebuilds"] += 1


def fly_batch(batch: Batch) -> BatchResult:
    """Fly every run of the batch; see the module docstring."""
    t0, c0 = time.perf_counter(), time.process_time()
    rows = []
    for spec in batch.specs:
        row = fly_run(spec, batch.campaign, _rig(batch))
        rows.append(row)
        _STATS["runs"] += 1
        if row["status"] != "ok":
            _drop_rig(batch)
    return BatchResult(rows_table(rows), {
        "pid": os.getpid(), "host": os.uname().nodename, "rss": _rss(), "runs": _STATS["runs"],
        "rebuilds": _STATS["rebuilds"], "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
        "batch_runs": len(rows),
    })


def fly_local(campaign: Campaign, specs: list[RunSpec] | tuple[RunSpec, ...], controller_fmu: Path,
              plant_fmu: Path, engine: str = "fmpy") -> pa.Table:
    """The plain loop: fly ``specs`` in this process on one reused rig of ``engine`` (rebuilt after a
    failed run, as :func:`fly_batch` does), no Dask; the rows as a table."""
    rows = []
    rig = open_rig(engine, "fmu", controller_fmu, plant_fmu)
    try:
        for spec in specs:
            rows.append(fly_run(spec, campaign, rig))
            if rows[-1]["status"] != "ok":
                rig.close()
                rig = open_rig(engine, "fmu", controller_fmu, plant_fmu)
    finally:
        rig.close()
    return rows_table(rows)


def _rss() -> int:
    try:
        import psutil

        return int(psutil.Process().memory_info().rss)
    except Exception:  # noqa: BLE001 - an estimate only
        return 0
