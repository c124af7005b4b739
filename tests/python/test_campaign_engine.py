"""The campaign on Dask (issue 10, point 7): nothing lost, reproducible, replayable.

Every dataset is compared with the rows of the same campaign flown in this process in a plain loop
(no Dask), bit for bit (:func:`hoverload.campaign.store.differences`): after 1 and 2 workers, a
resume, a client killed with SIGKILL and resumed, a worker killed mid-run, an external scheduler with
two ``dask worker`` subprocesses in their own working directories; and ``replay`` re-flies stored rows
bit for bit.  The campaigns are small (2-5 ms steps, 24 runs) to keep CI time modest.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import pyarrow.parquet as pq
import pytest

from hoverload.__main__ import main
from hoverload.campaign.design import Campaign
from hoverload.campaign.runner import run_campaign
from hoverload.campaign.schema import BUILTIN_DIR, parse
from hoverload.campaign.store import Store, differences
from hoverload.campaign.worker import fly_local

SMALL = (BUILTIN_DIR / "envelope.toml").read_text().replace('name = "envelope"', 'name = "small"').replace(
    "points = 2048", "points = 4").replace("[0.001, 0.002, 0.005, 0.01, 0.02]", "[0.002, 0.005]").replace(
    "step = 0.001", "step = 0.005").replace("n = 15", "n = 2")
"""4 Sobol points and two 2-point slices (payload x margin 2 x 2, noise x step 2 x 2), each flown by both laws
and both observer settings (SPEC v3's factor: every row test below covers it)."""


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Campaign]:
    path = tmp_path_factory.mktemp("campaign") / "small.toml"
    path.write_text(SMALL)
    campaign = parse(SMALL, str(path), source=str(path))
    assert len(campaign) == 2 * 2 * (4 + 4 + 4) == 48
    assert {(r.law, r.observer) for r in campaign.runs()} == {(law, o) for law in ("lrsmc", "stsmc") for o in ("kalman", "off")}
    return path, campaign


@pytest.fixture(scope="module")
def reference(small: tuple[Path, Campaign], controller_fmu: Path, plant_fmu: Path):  # type: ignore[no-untyped-def]
    """The rows of an uninterrupted campaign without Dask."""
    return fly_local(small[1], small[1].runs(), controller_fmu, plant_fmu)


@pytest.fixture(scope="module")
def one_worker(small: tuple[Path, Campaign], controller_fmu: Path, plant_fmu: Path,
               tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("one") / "small"
    result = run_campaign(small[1], out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=1, progress=False)
    assert result.errors == [] and result.stored == len(small[1]) and result.report is not None
    return out


def _cli(*args: str, cwd: Path | None = None) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "hoverload", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)


def _wait_parts(out: Path, n: int, proc: subprocess.Popen[bytes], timeout: float = 120.0) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        parts = len(list((out / "runs").glob("part-*.parquet"))) if (out / "runs").is_dir() else 0
        if parts >= n:
            return parts
        if proc.poll() is not None:
            raise AssertionError(f"the campaign ended before {n} batches were stored: {proc.stdout.read().decode()[-2000:]}")  # type: ignore[union-attr]
        time.sleep(0.02)
    raise AssertionError("timeout waiting for batches")


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


# ---------------------------------------------------------------- reproducible
def test_one_worker_equals_the_plain_loop_bit_for_bit(one_worker: Path, reference) -> None:  # type: ignore[no-untyped-def]
    stored = Store(one_worker).read()
    assert differences(stored, reference) == []
    assert stored.num_rows == 48 and stored.column("index").to_pylist() == list(range(48))
    assert stored.column("observer").to_pylist()[:4] == ["kalman", "off", "kalman", "off"]
    assert set(stored.column("status").to_pylist()) <= {"ok", "fmi2Discard"}  # fmi2Discard: motor_tau ~ 0 (plant)
    assert not list((one_worker / "runs").glob(".*tmp"))
    assert (one_worker / "report.md").is_file() and (one_worker / "report.html").stat().st_size > 50_000


def test_two_workers_a_prefix_and_a_resume_give_the_same_rows(small: tuple[Path, Campaign], reference, controller_fmu: Path,  # type: ignore[no-untyped-def]
                                                            plant_fmu: Path, tmp_path: Path) -> None:
    out = tmp_path / "two"
    first = run_campaign(small[1], out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=2, runs=11,
                         progress=False, report=False)
    assert first.stored == 11 and Store(out).stored() == set(range(11))
    with pytest.raises(ValueError, match="already holds campaign 'small' \\(11 runs stored\\): pass --resume"):
        run_campaign(small[1], out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=2, progress=False)
    second = run_campaign(small[1], out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=2, resume=True,
                          progress=False, report=False)
    assert second.flown == 37 and second.errors == []
    assert differences(Store(out).read(), reference) == []
    other = parse(SMALL.replace("seed = 20261215", "seed = 3"), "other.toml")
    with pytest.raises(ValueError, match="another definition"):
        run_campaign(other, out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, resume=True, progress=False)


def test_failed_and_diverged_runs_are_rows(controller_fmu: Path, plant_fmu: Path, tmp_path: Path) -> None:
    # d_bias = 200 N lifts any of these vehicles past 100 m within 2 s; thrust_min above the limit is refused
    # by the controller at fmi2ExitInitializationMode. Neither stops the campaign.
    text = SMALL.replace("points = 4", "points = 2")
    diverging = parse(text.replace("[base]", "[plant]\nd_bias = 200.0\n\n[base]"), "diverging.toml")
    refused = parse(text.replace("[base]", "[controller]\nthrust_min = 1000.0\n\n[base]"), "refused.toml")
    for campaign, status in ((diverging, "diverged"), (refused, "fmi2Error")):
        specs = campaign.runs()[:4]
        out = tmp_path / campaign.name / status
        result = run_campaign(campaign, out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=1, runs=4,
                              progress=False, report=False)
        rows = Store(out).read()
        assert result.errors == [] and rows.num_rows == 4
        assert differences(rows, fly_local(campaign, specs, controller_fmu, plant_fmu)) == []
        for row in rows.to_pylist():
            assert row["status"] == status and not row["holds"] and not row["altitude_holds"]
            if status == "diverged":
                assert "|z| = " in row["message"] and 0.5 < row["fail_time"] < 3.0 and row["steps"] > 0
            else:
                assert "thrust_min = 1000 > thrust_max" in row["message"] and row["fail_time"] == 0.0


@pytest.mark.parametrize("engine", ["fmpy", "native"])
def test_a_run_flown_for_its_columns_has_the_row_of_its_record(engine: str, controller_fmu: Path,
                                                               plant_fmu: Path) -> None:
    """fly_run takes only the metrics' columns out of the flight (no record); its rows equal those computed
    from the whole record (fly_run_record), field for field, for completed, diverged and refused runs."""
    import math

    from hoverload.campaign.mission import fly_run, fly_run_record
    from hoverload.engines import open_rig

    text = SMALL.replace("points = 4", "points = 2")
    campaigns = (parse(text, "plain.toml"),
                 parse(text.replace("[base]", "[plant]\nd_bias = 200.0\n\n[base]"), "diverging.toml"),
                 parse(text.replace("[base]", "[controller]\nthrust_min = 1000.0\n\n[base]"), "refused.toml"))
    statuses = set()
    with open_rig(engine, "fmu", controller_fmu, plant_fmu) as rig:
        for campaign in campaigns:
            for spec in campaign.runs()[:3]:
                lean = fly_run(spec, campaign, rig)
                full, _ = fly_run_record(spec, campaign, rig)
                statuses.add(lean["status"])
                assert lean.keys() == full.keys()
                for key, value in lean.items():
                    other = full[key]
                    same = value == other or (isinstance(value, float) and math.isnan(value) and math.isnan(other))
                    assert same, (campaign.name, spec.index, key, value, other)
    assert statuses == {"ok", "diverged", "fmi2Error"}


def test_a_bad_campaign_file_is_refused_before_anything_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.replace("0.002, 0.005]", "0.002, 0.0]"))
    out = tmp_path / "out"
    assert main(["campaign", str(bad), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert f"error: {bad}: factors.step: 0.0 is out of range; allowed: step > 0 s" in err
    assert not out.exists()


# ---------------------------------------------------------------- nothing lost
def test_a_client_killed_with_sigkill_and_resumed_ends_with_the_same_rows(small: tuple[Path, Campaign], reference,  # type: ignore[no-untyped-def]
                                                                        controller_fmu: Path, plant_fmu: Path,
                                                                        tmp_path: Path) -> None:
    out = tmp_path / "killed"
    fmus = ["--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu)]
    proc = _cli("campaign", str(small[0]), "--out", str(out), "--workers", "2", "--batch", "1", "--quiet", "--no-report", *fmus)
    try:
        _wait_parts(out, 3, proc)
        os.kill(proc.pid, signal.SIGKILL)  # the client only, at once
        proc.wait(timeout=30)
    finally:
        _kill_group(proc)  # its orphaned worker processes
    stored = Store(out).stored()
    assert 3 <= len(stored) < 48, "the client was killed after the campaign ended: nothing was tested"
    resumed = _cli("campaign", str(small[0]), "--out", str(out), "--workers", "2", "--resume", "--quiet", *fmus)
    try:
        assert resumed.wait(timeout=300) == 0, resumed.stdout.read().decode()[-2000:]  # type: ignore[union-attr]
    finally:
        _kill_group(resumed)
    assert differences(Store(out).read(), reference) == []


def test_a_worker_killed_mid_run_loses_nothing(small: tuple[Path, Campaign], reference, controller_fmu: Path,  # type: ignore[no-untyped-def]
                                              plant_fmu: Path, tmp_path: Path) -> None:
    import psutil

    out = tmp_path / "worker-killed"
    proc = _cli("campaign", str(small[0]), "--out", str(out), "--workers", "2", "--batch", "1", "--quiet",
                "--no-report", "--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu))
    try:
        _wait_parts(out, 2, proc)
        workers = [p for p in psutil.Process(proc.pid).children()
                   if "spawn_main" in " ".join(p.cmdline()) and "resource_tracker" not in " ".join(p.cmdline())]
        assert len(workers) == 2, [p.cmdline() for p in workers]
        workers[0].send_signal(signal.SIGKILL)  # busy flying its batch
        at_kill = len(Store(out).stored())
        assert proc.wait(timeout=300) == 0, proc.stdout.read().decode()[-2000:]  # type: ignore[union-attr]
    finally:
        _kill_group(proc)
    assert at_kill < 48, "the worker was killed after the campaign ended: nothing was tested"
    assert differences(Store(out).read(), reference) == []


# ---------------------------------------------------------------- an external cluster
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture()
def external_cluster(tmp_path: Path) -> Iterator[tuple[str, list[Path]]]:
    dask = Path(sys.executable).parent / "dask"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    dirs = [tmp_path / "scheduler", tmp_path / "worker-1", tmp_path / "worker-2"]
    for d in dirs:
        d.mkdir()
    try:
        procs.append(subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                      cwd=dirs[0], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        for d in dirs[1:]:
            procs.append(subprocess.Popen([str(dask), "worker", address, "--nthreads", "1", "--nworkers", "1",
                                           "--no-dashboard", "--local-directory", str(d / "scratch")],
                                          cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address, dirs[1:]
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)


def test_an_external_scheduler_with_two_worker_processes(small: tuple[Path, Campaign], reference, controller_fmu: Path,  # type: ignore[no-untyped-def]
                                                        plant_fmu: Path, tmp_path: Path,
                                                        external_cluster: tuple[str, list[Path]]) -> None:
    address, worker_dirs = external_cluster
    out = tmp_path / "external"
    result = run_campaign(small[1], out, controller_fmu=controller_fmu, plant_fmu=plant_fmu, scheduler=address,
                          progress=False, report=False)
    assert result.errors == [] and len(result.memory) == 2  # both workers flew
    assert differences(Store(out).read(), reference) == []
    for d in worker_dirs:  # each worker got the FMUs as bytes into its own directory
        shipped = sorted(p.name for p in d.rglob("*.fmu"))
        assert shipped == ["AltitudeController.fmu", "QuadrotorPlant.fmu"], shipped


# ---------------------------------------------------------------- replay
def test_replay_re_flies_stored_rows_bit_for_bit(one_worker: Path, controller_fmu: Path, plant_fmu: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    fmus = ["--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu)]
    for run in (5, 30):  # a Sobol run (lrsmc, observer off) and a slice run (stsmc, kalman), on a reused rig
        assert main(["replay", str(one_worker), str(run), *fmus]) == 0
        assert "bit-identical" in capsys.readouterr().out
        for suffix in (".csv", ".json", ".png"):
            assert (one_worker / "replay" / f"run-{run}{suffix}").stat().st_size > 1000
    # a stored row changed by one ulp is caught
    part = next(p for p in Store(one_worker).parts() if 5 in pq.read_table(p).column("index").to_pylist())
    table = pq.read_table(part)
    rows = table.to_pylist()
    import math

    for r in rows:
        if r["index"] == 5:
            r["peak_e_pickup"] = math.nextafter(r["peak_e_pickup"], math.inf)
    pq.write_table(table.from_pylist(rows, schema=table.schema), part)
    assert main(["replay", str(one_worker), "5", *fmus]) == 1
    assert "peak_e_pickup" in capsys.readouterr().err


def test_the_demo_links_the_campaign_report_from_the_scenario_report(one_worker: Path, tmp_path: Path) -> None:
    from hoverload.campaign.demo import link_from_report
    from hoverload.campaign.runner import CampaignResult

    out = tmp_path
    (out / "report.md").write_text("# Hoverload report\n\nscenarios...\n")
    (out / "report.html").write_text("<html><body><h1>Hoverload report</h1></body></html>\n")
    stored = Store(one_worker).read()
    link_from_report(out, CampaignResult(one_worker, 48, 48, 48, 1.0, [], []))
    md = (out / "report.md").read_text()
    assert md.startswith("# Hoverload report") and "## Robustness campaign `quick`" in md
    assert f"[report]({one_worker}/report.md)" in md
    for observer, label in (("kalman", "kalman (v3)"), ("off", "off (v2)")):
        lr = [r for r in stored.to_pylist() if r["group"] == "sobol" and r["law"] == "lrsmc" and r["observer"] == observer]
        for verdict, column in (("altitude holds", "altitude_holds"), ("thrust smooth", "thrust_smooth")):
            held = sum(r[column] for r in lr)
            assert f"| lrsmc | {label} | {verdict} | {held}/{len(lr)} |" in md
    page = (out / "report.html").read_text()
    assert f'href="{one_worker}/report.html"' in page and page.index("Robustness campaign") < page.index("</body>")
