"""``python -m hoverload bench report``: the scenario report serial (``jobs=1``) against the pool, in one process.

Both reports are written into temporary folders, one after the other (serial first, then the pool,
then serial and pool again for ``--rounds 2``...); the bench prints each one's wall time, the load
average before it and the ratio of the best times, the CPU seconds of the client and its workers, and checks that both wrote the same CSV and PNG
bytes.  The machine is shared: the load average says how much of it the report had.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from .document import ReportOptions, make_report
from .pool import default_jobs

__all__ = ["bench_report"]


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (the workers, once joined)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _same_files(a: Path, b: Path) -> bool:
    names = sorted(p.name for p in a.iterdir() if p.suffix in (".csv", ".png"))
    return names == sorted(p.name for p in b.iterdir() if p.suffix in (".csv", ".png")) and all(
        (a / n).read_bytes() == (b / n).read_bytes() for n in names)


def bench_report(options: ReportOptions, rounds: int = 1) -> str:
    """Fly ``options``' report serial and with ``options.jobs`` workers, ``rounds`` times each; the table."""
    jobs = options.jobs or default_jobs()
    lines = [f"hoverload bench report: the scenario report with 1 and {jobs} processes, {rounds} round(s); "
             f"{os.cpu_count()} CPUs", "  round  processes   wall [s]   CPU [s]   steps    load average before"]
    best = {1: float("inf"), jobs: float("inf")}
    same = True
    with tempfile.TemporaryDirectory(prefix="hoverload-bench-report-") as tmp:
        for k in range(rounds):
            outs = {}
            for n in (1, jobs):
                outs[n] = Path(tmp) / f"r{k}-j{n}"
                load = _load()
                t0, c0 = time.perf_counter(), _cpu()
                report = make_report(replace(options, out=outs[n], jobs=n, progress=False))
                wall, cpu = time.perf_counter() - t0, _cpu() - c0
                best[n] = min(best[n], wall)
                lines.append(f"  {k + 1:5d}  {n:9d}  {wall:9.2f}  {cpu:8.2f}  {report.total_steps:7d}    {load}")
            same = same and _same_files(outs[1], outs[jobs])
    lines.append(f"  speed-up (best serial / best with {jobs}): {best[1] / best[jobs]:.2f}x")
    lines.append(f"  CSV and PNG files of both identical: {'yes' if same else 'NO'}")
    return "\n".join(lines)
