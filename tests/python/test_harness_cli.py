"""The command line: `run`, `report`/`demo`, and clear errors without a traceback."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from harness_flights import controller_fmu_path, plant_fmu_path
from hoverload.__main__ import SCENARIO_IDS
from hoverload.master import RECORD_DTYPE
from hoverload.scenarios import E1, SCENARIOS

PLANTS = pytest.mark.parametrize("plant", ["python", "fmu"])


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "hoverload", *args], capture_output=True, text=True, timeout=timeout, check=False
    )


def fmus() -> list[str]:
    return ["--fmu", str(controller_fmu_path()), "--plant-fmu", str(plant_fmu_path())]


def no_traceback(proc: subprocess.CompletedProcess[str]) -> None:
    assert "Traceback" not in proc.stdout + proc.stderr, proc.stderr


def test_scenario_ids_of_the_cli_are_those_of_the_package() -> None:
    assert SCENARIO_IDS == tuple(SCENARIOS)


@PLANTS
def test_run_writes_a_csv_fmpy_reads_back_and_its_metadata(plant: str, tmp_path: Path) -> None:
    proc = cli("run", "S2", "--law", "stsmc", "--step", "0.001", "--plant", plant, "--duration", "2",
               "--out", str(tmp_path), "--quiet", *fmus())
    assert proc.returncode == 0, proc.stderr
    data = read_csv(tmp_path / "S2_stsmc_1ms.csv")
    assert data.dtype.names == RECORD_DTYPE.names and data.size == 2000
    assert np.all(data["z_ref"] == 5.0) and data["time"][-1] == pytest.approx(1.999)
    meta = json.loads((tmp_path / "S2_stsmc_1ms.json").read_text())
    assert meta["plant"] == plant and meta["law"] == "stsmc" and meta["steps"] == 2000
    assert meta["noise"] is None and meta["controller_parameters"]["law"] == 2
    assert "steps/s" in proc.stdout


def test_e1_noise_is_the_seeded_generator_added_to_the_controller_inputs(tmp_path: Path) -> None:
    proc = cli("run", "E1", "--law", "lrsmc", "--plant", "python", "--duration", "3", "--out", str(tmp_path),
               "--quiet", *fmus())
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((tmp_path / "E1_lrsmc_1ms.json").read_text())
    assert meta["noise"]["seed"] == E1.noise.seed  # type: ignore[union-attr]
    data = read_csv(tmp_path / "E1_lrsmc_1ms.csv")
    n = data.size
    rng = np.random.default_rng(E1.noise.seed)  # type: ignore[union-attr]
    nz = rng.normal(0.0, 0.01, n)
    nv = rng.normal(0.0, 0.02, n)
    assert np.allclose(data["z_meas"] - data["z"], nz, rtol=0, atol=1e-12)
    assert np.allclose(data["vz_meas"] - data["vz"], nv, rtol=0, atol=1e-12)
    # the controller saw the noisy altitude. Its e is z_hat - z_ref (SPEC 2.i, the observer on by
    # default): at the first sample the filter starts at the measurement, e = z_meas - z_ref; later
    # z_hat - z is the filter's response to the past noise, roughly its running mean over 1/K_z
    # (about 470 samples at the default tuning), and much smaller than the noise.
    assert data["e"][0] == pytest.approx(data["z_meas"][0] - data["z_ref"][0], rel=0, abs=1e-12)
    seen = data["e"] - (data["z"] - data["z_ref"])  # z_hat - z
    running = np.convolve(nz, np.ones(470) / 470)[:n]
    assert np.corrcoef(seen[500:], running[500:])[0, 1] > 0.3
    assert np.sqrt(np.mean(seen[100:] ** 2)) < 0.25 * 0.01


def test_unknown_scenario_is_a_clear_error(tmp_path: Path) -> None:
    proc = cli("run", "S9", "--out", str(tmp_path / "o"), *fmus())
    assert proc.returncode == 2
    assert "unknown scenario 'S9'" in proc.stderr and "S1a" in proc.stderr and "E1" in proc.stderr
    no_traceback(proc)
    assert not (tmp_path / "o").exists()


def test_missing_controller_fmu_is_a_clear_error(tmp_path: Path) -> None:
    missing = tmp_path / "nope" / "AltitudeController.fmu"
    for args in (["run", "S2"], ["report"]):
        proc = cli(*args, "--fmu", str(missing), "--plant", "python", "--out", str(tmp_path / "o"))
        assert proc.returncode == 2
        assert "cargo fmu build" in proc.stderr and str(missing) in proc.stderr
        no_traceback(proc)
    assert not (tmp_path / "o").exists()


def test_missing_plant_fmu_is_a_clear_error(tmp_path: Path) -> None:
    missing = tmp_path / "nope" / "QuadrotorPlant.fmu"
    proc = cli("run", "S2", "--plant", "fmu", "--fmu", str(controller_fmu_path()), "--plant-fmu", str(missing),
               "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    assert "cargo fmu build" in proc.stderr and str(missing) in proc.stderr and "--plant python" in proc.stderr
    no_traceback(proc)


@PLANTS
def test_controller_refusal_names_the_call_and_quotes_the_fmu_log(plant: str, tmp_path: Path) -> None:
    proc = cli("run", "S2", "--plant", plant, "--set", "controller.delta=-1", "--out", str(tmp_path), *fmus())
    assert proc.returncode == 1
    assert "fmi2SetReal -> fmi2Discard" in proc.stderr and "instance: controller" in proc.stderr
    assert "setting delta = -1" in proc.stderr
    assert re.search(r"\[DISCARD\] logStatusDiscard: .*delta", proc.stderr), proc.stderr  # the FMU's own words
    no_traceback(proc)


def test_plant_fmu_failure_mid_run_names_the_step_the_call_and_the_log(tmp_path: Path, plant_fmu: Path) -> None:
    # The plant FMU refuses d_amplitude = 1e308 since its disturbance parameters got ranges, so a
    # legal but stiff drag makes the failure: kd_z/m = 5e5 1/s is far beyond what RK4 at the 1 ms
    # internal step can integrate (about 2.8/h); the vehicle hovers exactly (vz = 0) until the
    # +1 kg event at 20 s sets it moving, and a few steps later the state is no longer finite.
    proc = cli("run", "S2", "--plant", "fmu", "--set", "plant.kd_z=1e6", "--out", str(tmp_path), *fmus())
    assert proc.returncode == 1
    assert "fmi2DoStep -> fmi2Discard" in proc.stderr and "instance: plant" in proc.stderr
    m = re.search(r"step (\d+) of 60000 \(tc = ([0-9.e+-]+) s", proc.stderr)
    assert m and int(m.group(1)) > 0, proc.stderr
    assert "[DISCARD]" in proc.stderr and "not finite" in proc.stderr
    no_traceback(proc)


def test_python_plant_failure_mid_run_is_reported_the_same_way(tmp_path: Path) -> None:
    proc = cli("run", "S2", "--plant", "python", "--set", "plant.d_amplitude=1e308", "--set", "plant.d_omega=1",
               "--out", str(tmp_path), *fmus())
    assert proc.returncode == 1
    assert re.search(r"refused step \d+ of 60000", proc.stderr) and "not finite" in proc.stderr
    no_traceback(proc)


def test_bad_override_and_unknown_parameter_are_clear_errors(tmp_path: Path) -> None:
    proc = cli("run", "S2", "--plant", "python", "--set", "delta=1", "--out", str(tmp_path), *fmus())
    assert proc.returncode == 2 and "controller.NAME=VALUE" in proc.stderr
    no_traceback(proc)
    proc = cli("run", "S2", "--plant", "python", "--set", "plant.wingspan=1", "--out", str(tmp_path), *fmus())
    assert proc.returncode == 1 and "wingspan" in proc.stderr
    no_traceback(proc)


def test_report_prints_the_claims_table_and_demo_is_its_alias(tmp_path: Path) -> None:
    for command in ("report", "demo"):
        out = tmp_path / command
        proc = cli(command, "--plant", "python", "--scenarios", "S1a", "--max-duration", "20", "--only-1ms",
                   "--no-csv", "--out", str(out), *fmus())
        assert proc.returncode == 0, proc.stderr
        assert "Paper claims (SPEC section 6)" in proc.stdout
        assert len(re.findall(r"^  \d\. \[", proc.stdout, flags=re.M)) == 8
        assert (out / "report.md").is_file() and (out / "report.html").is_file() and (out / "S1a_1ms.png").is_file()
        no_traceback(proc)
