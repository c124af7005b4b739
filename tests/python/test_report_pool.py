"""The report with worker processes is the serial report bit for bit; failures name the run and never
hang; Ctrl-C leaves no process behind; the progress line counts runs across workers."""

from __future__ import annotations

import io
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from harness_flights import controller_fmu_path, plant_fmu_path
from hoverload.report import tasks as report_tasks
from hoverload.progress import Progress
from hoverload.report.document import Report, ReportOptions, make_report, plan
from hoverload.report.pool import TaskError, TaskPool

VOLATILE_JSON = ("wall_time_s", "steps_per_second")
"""The only fields of a run's JSON that may differ between two flights of it (wall-clock figures)."""


def _report(plant: str, jobs: int, out: Path, max_duration: float) -> Report:
    return make_report(ReportOptions(plant=plant, controller_fmu=controller_fmu_path(), plant_fmu=plant_fmu_path(),
                                     out=out, max_duration=max_duration, progress=False, jobs=jobs))


def _without_clock(text: str) -> str:
    """report.md / report.html without the wall-clock figures: date, loop times, rates, the whole report's time."""
    text = re.sub(r"Generated \d{4}-\d\d-\d\d \d\d:\d\d UTC", "Generated DATE", text)
    text = re.sub(r"\d+\.\d\d s</td><td>\d+\.\dk", "TIME", text)  # html run table
    text = re.sub(r"\d+\.\d\d s \| \d+\.\dk", "TIME", text)  # markdown run table
    text = re.sub(r"stepping loop \d+\.\d\d s \(CS\) and \d+\.\d\d s \(ME\)", "stepping loops TIME", text)  # ME section
    return re.sub(r"steps in \d+\.\d s of stepping loops \(\d+\.\dk steps/s on average; the whole report took "
                  r"\d+\.\d s", "steps in TIME", text)


@pytest.mark.parametrize("plant, max_duration", [("fmu", 6.0), ("python", 1.0)])
def test_two_workers_give_the_serial_report_bit_for_bit(plant: str, max_duration: float, tmp_path: Path) -> None:
    serial = _report(plant, 1, tmp_path / "serial", max_duration)
    pooled = _report(plant, 2, tmp_path / "pooled", max_duration)
    assert [r.name for r in serial.runs] == [r.name for r in pooled.runs]
    for a, b in zip(serial.runs, pooled.runs):
        assert a.record.dtype == b.record.dtype and a.record.tobytes() == b.record.tobytes(), a.name
        assert repr(serial.metrics[id(a)]) == repr(pooled.metrics[id(b)]), a.name
        assert (a.fmu_log, a.controller_guid, a.plant_description) == (b.fmu_log, b.controller_guid, b.plant_description)
    assert repr(serial.claims) == repr(pooled.claims)
    names = sorted(p.name for p in serial.options.out.iterdir())
    assert names == sorted(p.name for p in pooled.options.out.iterdir())
    # a CSV per planned run (the ME plant's runs too); 14 scenario and drift figures, the thrust figures
    # of E1 and E2 at 1 and 10 ms (observer on and off) and, with the plant FMU, the two Model Exchange
    # comparison figures (S2 and E1 at 10 ms, issue 18.3)
    me = 2 if plant == "fmu" else 0
    assert sum(n.endswith(".csv") for n in names) == len(plan(serial.options))
    assert sum(n.endswith(".png") for n in names) == len(serial.figures) == 18 + me
    for name in names:
        x, y = (serial.options.out / name).read_bytes(), (pooled.options.out / name).read_bytes()
        if name.endswith(".json"):
            jx, jy = json.loads(x), json.loads(y)
            assert all(jx.pop(k) > 0 and jy.pop(k) > 0 for k in VOLATILE_JSON)
            assert jx == jy, name
        elif name.startswith("report."):
            assert _without_clock(x.decode()) == _without_clock(y.decode()), name
            assert _without_clock(x.decode()) != x.decode(), "the clock figures were not found"
        else:
            assert x == y, name


# ------------------------------------------------------------------------------ failures
def _fly_failing(real, bad: str, how: str):  # type: ignore[no-untyped-def]
    def fly(scenario, law, **kw):  # type: ignore[no-untyped-def]
        if f"{scenario.id} {law}" == bad and kw.get("step") == 1e-3 and kw.get("companion") is None:
            if how == "die":
                os._exit(7)
            raise ValueError("controller parameter k_s is out of range (test)")
        return real(scenario, law, **kw)
    return fly


@pytest.mark.parametrize("how", ["raise", "die"])
def test_a_failing_run_is_an_error_naming_it(how: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The patched fly reaches the workers only if they are forked after the patch: fork them even
    # when an earlier test (a Dask cluster) left threads in this process.
    import multiprocessing as mp

    from hoverload.report import pool as report_pool

    monkeypatch.setattr(report_pool, "_start_context", lambda: mp.get_context("fork"))
    monkeypatch.setattr(report_tasks, "fly", _fly_failing(report_tasks.fly, "S2 stsmc", how))
    before = set(_children(os.getpid()))  # e.g. a forkserver or Dask process of an earlier test
    t0 = time.monotonic()
    with pytest.raises(TaskError) as info:
        _report("fmu", 2, tmp_path, 2.0)
    message = str(info.value)
    assert message.startswith("S2 stsmc 1 ms"), message
    if how == "die":
        assert "died (exit code 7)" in message
    else:
        assert "ValueError: controller parameter k_s is out of range (test)" in message and "Traceback" in message
    assert time.monotonic() - t0 < 120
    assert set(_children(os.getpid())) - before == set(), "workers left behind"


def test_serial_failure_names_the_run_too(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(report_tasks, "fly", _fly_failing(report_tasks.fly, "S1a lrsmc", "raise"))
    with pytest.raises(TaskError, match=r"^S1a lrsmc 1 ms failed: ValueError: controller parameter"):
        _report("fmu", 1, tmp_path, 2.0)


def _children(pid: int) -> list[int]:
    """Live (non-zombie) processes whose parent is ``pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                found.append(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_leaves_no_worker_behind(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "hoverload", "report", "--plant", "fmu", "--jobs", "2", "--scenarios", "E2",
           "--fmu", str(controller_fmu_path()), "--plant-fmu", str(plant_fmu_path()), "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        workers: list[int] = []
        while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.2)
            workers = _children(proc.pid)
        assert len(workers) == 2, f"no two workers seen: {proc.poll()}"
        time.sleep(1.0)  # the workers are flying E2's ten-minute runs
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole foreground group
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130 and "interrupted" in err, err
    time.sleep(0.5)
    assert [w for w in workers if _alive(w)] == []


# ------------------------------------------------------------------------------ the pool itself
def _square(x: int, progress=None) -> int:  # type: ignore[no-untyped-def]
    progress(x, 10)
    return x * x


@pytest.mark.parametrize("jobs", [1, 2])
def test_pool_runs_by_priority_and_forwards_progress(jobs: int) -> None:
    seen: list[tuple[object, int, int]] = []
    with TaskPool(jobs, lambda key, done, total: seen.append((key, done, total))) as pool:
        for x in (3, 1, 2):
            pool.submit(x, f"square {x}", _square, x, priority=-x)
        results = dict(pool.results())
    assert results == {1: 1, 2: 4, 3: 9}
    assert sorted(seen) == sorted([(x, 0, 0) for x in (1, 2, 3)] + [(x, x, 10) for x in (1, 2, 3)])
    if jobs == 1:  # one at a time: the dispatch order is visible
        assert [k for k, d, _ in seen if d == 0] == [3, 2, 1]


def test_a_client_with_other_threads_does_not_fork_them(monkeypatch: pytest.MonkeyPatch) -> None:
    # Forking a process with other threads can copy a lock one of them holds: with a thread
    # alive the workers come from a forkserver (or are spawned), and still give the same results.
    from hoverload.report import pool as report_pool

    started: list[str] = []
    real = report_pool._start_context

    def recording():  # type: ignore[no-untyped-def]
        ctx = real()
        started.append(ctx.get_start_method())
        return ctx

    monkeypatch.setattr(report_pool, "_start_context", recording)
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    try:
        with TaskPool(2) as pool:
            for x in (1, 2, 3):
                pool.submit(x, f"square {x}", _square, x)
            results = dict(pool.results())
    finally:
        stop.set()
        other.join()
    assert results == {1: 1, 2: 4, 3: 9}
    assert started and "fork" not in started, started


def test_progress_counts_runs_across_workers() -> None:
    stream = io.StringIO()
    p = Progress(300, stream=stream, runs=3)
    p.update(0, 0, key="a", label="S2 lrsmc 1 ms")
    p.update(0, 0, key="b", label="E2 lrsmc 1 ms")
    p.update(50, 100, key="a")
    p.update(20, 100, key="b")
    assert p.done == 70
    p.end_run("S2 lrsmc 1 ms: done", steps=100, key="a")
    assert p.done == 120 and p.runs_done == 1
    assert re.search(r"S2 lrsmc 1 ms: done  \[1/3 runs, [\d.]+k steps/s, ETA (\d+s|\dm\d\ds|\?)\]", stream.getvalue())


def test_jobs_below_one_is_a_usage_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from hoverload.__main__ import main

    assert main(["report", "--jobs", "0", "--out", str(tmp_path)]) == 2
    assert "--jobs must be >= 1, got 0" in capsys.readouterr().err
