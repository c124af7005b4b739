"""`python -m hoverload bench` works end to end (BENCHMARKS.md has the figures; no timing is
asserted here, the machine is shared)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from hoverload.bench import BenchResult, Timing, build_probe_fmu, call_floor, format_result

from conftest import REPO_ROOT


def test_probe_fmu_is_built_and_gives_a_call_floor() -> None:
    probe = build_probe_fmu(REPO_ROOT)
    assert probe == REPO_ROOT / "target" / "fmu" / "test" / "Probe.fmu"
    t = call_floor(probe, 200)
    assert 0.0 < t.cpu < 1e-3 and 0.0 < t.wall < 1e-3


def test_bench_command_prints_the_ratio(controller_fmu: Path, plant_fmu: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "hoverload", "bench", "--rounds", "2", "--duration", "0.6",
         "--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu)],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "closed loop / floor" in proc.stdout
    assert "fmpy call floor (7 calls, Probe FMU)" in proc.stdout
    assert "native closed loop / native floor" in proc.stdout  # cargo fmu build installed the native engine
    assert "OMSimulator" in proc.stdout and "libcosim" in proc.stdout


def test_format_result_reports_the_median_ratio() -> None:
    r = BenchResult(steps=100, floor=[Timing(1e-6, 1e-6), Timing(2e-6, 2e-6)], loop=[Timing(1.2e-6, 1.3e-6), Timing(2.4e-6, 2.4e-6)])
    assert [round(x, 6) for x in r.ratios] == [1.2, 1.2]
    assert "1.200x" in format_result(r) and "met" in format_result(r)
    assert "native engine: not installed" in format_result(r)
    r.native_loop, r.native_floor = [Timing(0.9e-6, 1e-6)] * 2, [Timing(0.5e-6, 0.5e-6)] * 2
    text = format_result(r)
    assert "native closed loop / native floor          1.800x" in text and "<= 1.5x (CPU time): MISSED" in text
