"""``python -m hoverload campaign``: validate, prepare the dataset, fly what is missing, report.

:func:`run_campaign` checks the campaign against the FMUs it will fly (before anything runs), opens
the dataset (:class:`~hoverload.campaign.store.Store`; ``resume`` skips the stored runs), flies the
missing runs on Dask (:mod:`hoverload.campaign.engine`), writes each batch as it completes, and at the
end writes the report.  ``DIR/engine.json`` records each session: workers, runs flown, time, runs/s
and each worker process's memory (RSS after its first 100 runs and at its last batch); the time and
runs/s count from the moment the cluster has a worker (start-up excluded).
"""

from __future__ import annotations

import json
import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from fmpy import read_model_description

from .design import Campaign
from .engine import execute, make_batches, run_cost, started_early, worker_count
from .progress import CampaignProgress, format_duration
from .schema import CampaignError, check_against_fmus
from .store import Store
from .worker import BatchResult, FMUPayload

__all__ = ["CampaignResult", "run_campaign", "MemoryLog"]


@dataclass
class MemoryLog:
    """Per worker process: RSS after its first 100 runs (or its first batch) and at its last batch."""

    workers: dict[str, dict[str, Any]] = field(default_factory=dict)

    def add(self, info: dict[str, Any]) -> None:
        key = f"{info['host']}:{info['pid']}"
        w = self.workers.setdefault(key, {"first_rss": info["rss"], "first_runs": info["runs"]})
        if w["first_runs"] < 100 <= info["runs"] and "rss_100" not in w:
            w["rss_100"], w["runs_100"] = info["rss"], info["runs"]
        w.update(last_rss=info["rss"], runs=info["runs"], rebuilds=info["rebuilds"])

    def summary(self) -> list[dict[str, Any]]:
        out = []
        for key, w in sorted(self.workers.items()):
            ref = w.get("rss_100")
            growth = (w["last_rss"] / ref - 1.0) if ref else None
            out.append({"worker": key, "runs": w["runs"], "rss_after_100_runs": ref, "rss_end": w["last_rss"],
                        "growth": growth, "rig_rebuilds": w.get("rebuilds", 0)})
        return out


@dataclass
class CampaignResult:
    out: Path
    total: int
    flown: int
    stored: int
    seconds: float
    errors: list[str]
    memory: list[dict[str, Any]]
    report: Path | None = None

    @property
    def runs_per_second(self) -> float:
        return self.flown / self.seconds if self.seconds > 0 else 0.0


def _fmu(path: Path, role: str) -> Path:
    if not path.is_file():
        raise CampaignError(f"{role} FMU not found at {path}: build it with `cargo fmu build`, or pass --{'fmu' if role == 'controller' else 'plant-fmu'} PATH")
    return path


def run_campaign(campaign: Campaign, out: str | PathLike[str], *, controller_fmu: Path, plant_fmu: Path,
                 workers: int | None = None, scheduler: str | None = None, runs: int | None = None,
                 resume: bool = False, overwrite: bool = False, progress: bool = True, report: bool = True,
                 batch: int | None = None, engine: str = "native") -> CampaignResult:
    """Fly ``campaign`` into ``out`` with ``engine`` (:mod:`hoverload.engines`); see the module docstring."""
    from ..engines import check_engine

    check_engine(engine)
    if engine == "native":
        from ..engines.native import extension

        extension()  # a missing extension is said here, not by every batch
    ctrl_path, plant_path = _fmu(Path(controller_fmu), "controller"), _fmu(Path(plant_fmu), "plant")
    check_against_fmus(campaign, read_model_description(str(ctrl_path)), read_model_description(str(plant_path)))
    if runs is not None and runs < 1:
        raise CampaignError("--runs must be >= 1")
    payloads = (FMUPayload.from_file(ctrl_path), FMUPayload.from_file(plant_path))
    shas = {"controller": payloads[0].sha256, "plant": payloads[1].sha256}
    store = Store(out)
    stored = store.open(campaign, shas, resume=resume, overwrite=overwrite)
    n_wanted = len(campaign) if runs is None else min(runs, len(campaign))
    missing = n_wanted - sum(1 for i in stored if i < n_wanted)
    memory = MemoryLog()
    errors: list[str] = []
    t0 = time.perf_counter()
    with started_early(workers, scheduler, payloads) if missing else nullcontext(None) as client_of:
        wanted = campaign.runs()[:n_wanted]  # while the cluster starts
        todo = [s for s in wanted if s.index not in stored]
        costs = {s.index: run_cost(s) for s in todo}
        bar = CampaignProgress(len(wanted), len(wanted) - len(todo), enabled=progress, work=sum(costs.values()))
        if client_of is not None:
            client = client_of()
            n_workers = worker_count(client)
            t0 = bar.t0 = time.perf_counter()  # flying time: the cluster's start-up is not counted
            bar.note(f"campaign {campaign.name}: {len(todo)} runs to fly ({len(wanted) - len(todo)} stored) on "
                     f"{n_workers} worker{'s' if n_workers > 1 else ''}" + (f" at {scheduler}" if scheduler else ""))
            batches = make_batches(campaign, todo, shas["controller"], shas["plant"], n_workers, batch, engine)

            def on_result(result: BatchResult) -> None:
                store.write(result.table)
                memory.add(result.worker)
                statuses = result.table.column("status").to_pylist()
                work = sum(costs[i] for i in result.table.column("index").to_pylist())
                bar.update(len(statuses), sum(s != "ok" for s in statuses), work)

            errors = execute(client, batches, on_result)
    seconds = time.perf_counter() - t0
    bar.close()
    result = CampaignResult(Path(out), len(wanted), len(todo), len(store.stored()), seconds, errors, memory.summary())
    _log_session(store, result, workers, scheduler, engine)
    if report:
        from .report import write_report

        result.report = write_report(Path(out))
    if progress:
        bar.note(f"{result.flown} runs in {format_duration(seconds)} ({result.runs_per_second:.2f} runs/s); "
                 f"{result.stored} of {len(campaign)} runs of {campaign.name} stored in {out}")
    return result


def _log_session(store: Store, result: CampaignResult, workers: int | None, scheduler: str | None,
                 engine: str) -> None:
    path = store.out / "engine.json"
    sessions = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else []
    sessions.append({
        "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "engine": engine, "scheduler": scheduler,
        "workers": workers,
        "runs_flown": result.flown, "seconds": result.seconds, "runs_per_second": result.runs_per_second,
        "errors": result.errors, "memory": result.memory,
    })
    path.write_text(json.dumps(sessions, indent=2) + "\n", encoding="utf-8")
