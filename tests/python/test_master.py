"""The package's master, scenarios, metrics, CSV writer and demo command."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from hoverload.report import metrics
from hoverload.__main__ import main
from hoverload.master import RECORD_DTYPE, ControllerFMU, run_closed_loop, write_csv
from hoverload.plant import QuadrotorPlant
from hoverload.scenarios import LAWS, S1A, S2, SCENARIOS, Scenario, law_value
from reference_controller import ReferenceController

TOL = 1e-6


# ---------------------------------------------------------------- without the FMU
def test_scenarios_are_as_specified() -> None:
    assert (S1A.duration, S1A.z_ref(0.0), S1A.plant["z_start"]) == (20.0, 5.0, 0.0)
    assert (S2.duration, S2.plant["z_start"], S2.controller["m_hat_start"]) == (60.0, 5.0, 2.0)
    assert S2.load_events() == [(20.0, 1.0), (40.0, -0.5)]
    assert S2.windows() == [(0.0, 20.0), (20.0, 40.0), (40.0, 60.0)]
    assert LAWS == {"lrsmc": 1, "stsmc": 2}
    assert S1A.controller_parameters("stsmc") == {"law": 2}
    s1b = SCENARIOS["S1b"]
    assert [s1b.z_ref(t) for t in (0.0, 24.999, 25.0, 49.0, 50.0, 69.0)] == [8, 8, 5, 5, 8, 8]
    for sc in SCENARIOS.values():  # every scenario's plant parameters are real plant parameters
        QuadrotorPlant(dict(sc.plant))
    with pytest.raises(ValueError):
        law_value("pid")


def test_settling_time_definition() -> None:
    t = np.arange(0.0, 10.0, 0.5)
    e = np.zeros_like(t)
    e[:7] = 1.0  # outside the band until t = 3.0 inclusive
    assert metrics.settling_time(t, e, 0.1, 0.0, 10.0) == 3.5
    assert metrics.settling_time(t, e, 2.0, 0.0, 10.0) == 0.0
    e[-1] = 1.0
    assert metrics.settling_time(t, e, 0.1, 0.0, 10.0) is None  # still outside at the end
    assert metrics.settling_time(t, e, 0.1, 0.0, 9.5) == 3.5  # window [0, 9.5) excludes t = 9.5


def test_ripple_definition() -> None:
    t = np.arange(0.0, 20.0, 0.001)
    u = 20.0 + 0.1 * np.sin(2 * np.pi * t)
    u[t < 10.0] = 100.0  # outside the last 10 s: ignored
    r = metrics.ripple(t, u, 0.0, 20.0)
    assert r.mean == pytest.approx(20.0, rel=1e-6)
    assert r.peak_to_peak == pytest.approx(0.2 / 20.0, rel=1e-4)
    assert r.std == pytest.approx(0.1 / np.sqrt(2) / 20.0, rel=1e-3)


def test_csv_round_trips_through_fmpy(tmp_path: Path) -> None:
    rec = np.zeros(4, dtype=RECORD_DTYPE)
    rec["time"] = [0.0, 0.001, 0.002, 0.003]
    rec["z"] = [0.1, 1 / 3, np.pi, -2e-300]
    rec["saturated"] = [True, False, True, False]
    rec["mass"] = 2.0
    path = tmp_path / "run.csv"
    write_csv(path, rec)
    back = read_csv(path)
    assert back.dtype.names == RECORD_DTYPE.names
    for name in RECORD_DTYPE.names or ():
        assert np.array_equal(back[name], rec[name].astype(np.float64)), name
    assert read_csv(path, variable_names=["z"])["z"][2] == np.pi


def test_demo_reports_a_missing_fmu_without_traceback(tmp_path: Path) -> None:
    missing = tmp_path / "nope" / "AltitudeController.fmu"
    proc = subprocess.run(
        [sys.executable, "-m", "hoverload", "demo", "--fmu", str(missing), "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=60, check=False,
    )
    assert proc.returncode == 2
    assert "cargo fmu build" in proc.stderr and str(missing) in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------- with the FMU
def replay(record: np.ndarray, params: dict[str, float | int], h: float) -> np.ndarray:
    """The reference controller fed the inputs the master recorded: (n, 5) outputs."""
    ref = ReferenceController(dict(params))
    out = np.empty((record.size, 5))
    for k in range(record.size):
        ref.set_inputs(float(record["z"][k]), float(record["vz"][k]), float(record["z_ref"][k]), 0.0, 0.0, 0.0, 0.0)
        out[k] = ref.step(k * h, h)[:5]
    return out


@pytest.mark.parametrize("law", ["lrsmc", "stsmc"])
def test_master_record_matches_reference(controller_fmu: Path, law: str) -> None:
    # S2 cut to 25 s: hover, then the +1 kg event at 20 s.
    h = 1e-3
    rec = run_closed_loop(controller_fmu, S2, law, step=h, duration=25.0)
    assert rec.size == 25000 and rec["time"][-1] == pytest.approx(25.0 - h)
    assert np.all(rec["mass"][rec["time"] < 20.0 - 1e-9] == 2.0) and np.all(rec["mass"][rec["time"] >= 20.0] == 3.0)
    want = replay(rec, S2.controller_parameters(law), h)
    got = np.column_stack([rec[n] for n in ("thrust", "m_hat", "d_hat", "s", "e")])
    bad = np.abs(got - want) > TOL * np.maximum(1.0, np.abs(want))
    assert not bad.any(), f"first disagreement at step {int(np.argwhere(bad)[0][0])}"
    # the plant really got the thrust: re-fly the recorded thrust through a fresh plant
    plant = QuadrotorPlant(dict(S2.plant))
    for k in range(rec.size - 1):
        assert plant.z == rec["z"][k] and plant.vz == rec["vz"][k]
        plant.advance(k * h, (k + 1) * h, float(rec["thrust"][k]))


def test_master_piecewise_reference_and_overrides(controller_fmu: Path) -> None:
    sc = Scenario("steps", "0.5 m then 1 m", 2.0, ((0.0, 0.5), (1.0, 1.0)), plant={"z_start": 0.0})
    rec = run_closed_loop(controller_fmu, sc, "lrsmc", step=1e-3, controller_parameters={"thrust_max": 30.0})
    assert np.all(rec["z_ref"][rec["time"] < 1.0 - 1e-9] == 0.5) and np.all(rec["z_ref"][rec["time"] >= 1.0] == 1.0)
    assert rec["thrust"].max() == 30.0 and rec["saturated"].any()
    want = replay(rec, {"law": 1, "thrust_max": 30.0}, 1e-3)
    assert np.allclose(rec["thrust"], want[:, 0], rtol=TOL, atol=TOL)


def test_controller_fmu_parameters_by_name_and_enumeration_items(controller_fmu: Path) -> None:
    with ControllerFMU(controller_fmu) as ctrl:
        ctrl.initialize({"law": "stsmc", "adaptation": "off", "m_nominal": 2.5}, inputs=(5, 0, 5, 0, 0, 0, 0))
        assert ctrl.get("law") == 2 and ctrl.get("adaptation") == 3 and ctrl.get("m_nominal") == 2.5
        thrust, m_hat, d_hat, s, e, sat = ctrl.outputs()  # sample after exitInitializationMode
        assert thrust == pytest.approx(2.5 * 9.8, rel=1e-12) and m_hat == 2.5 and d_hat == 0.0
        with pytest.raises(ValueError):
            ctrl.set_parameter("law", "pid")


def test_demo_writes_csvs_plots_and_report(controller_fmu: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # demo is the alias of report that `cargo fmu demo` runs; here cut short (S1a whole, S2 to 25 s).
    out = tmp_path / "out"
    args = ["demo", "--fmu", str(controller_fmu), "--out", str(out), "--plant", "python",
            "--scenarios", "S1a,S2", "--max-duration", "25", "--only-1ms", "--quiet"]
    assert main(args) == 0
    for sc in ("S1a", "S2"):
        assert (out / f"{sc}_1ms.png").stat().st_size > 10_000
        for law in ("lrsmc", "stsmc"):
            data = read_csv(out / f"{sc}_{law}_1ms.csv")
            assert data.size == {"S1a": 20000, "S2": 25000}[sc]
            assert data["time"][-1] == pytest.approx({"S1a": 20.0, "S2": 25.0}[sc] - 1e-3)
    report = (out / "report.md").read_text()
    assert "### S1a: rest at z=0" in report and "### S2: exact hover" in report
    assert "| lrsmc | 1 ms | +1 kg at 20 s |" in report and "| stsmc | 1 ms | 0 s: 0 -> 5 m |" in report
    assert "Paper claims" in capsys.readouterr().out


# ---------------------------------------------------------------- the stepping interface (issue 10, point 8)
def test_a_reused_rig_flies_bit_identical_to_fresh_instances(controller_fmu: Path, plant_fmu: Path) -> None:
    """fmi2Reset between runs leaves nothing behind: the same record as fresh instances, also after a
    different run and after a failed one, with the FMU plant and the Python plant."""
    from hoverload.master import FMIError, Rig, fly

    e1 = SCENARIOS["E1"]
    for kind in ("fmu", "python"):
        fresh = fly(e1, "lrsmc", step=1e-2, plant=kind, controller_fmu=controller_fmu, plant_fmu=plant_fmu).record
        with Rig(kind, controller_fmu, plant_fmu) as rig:
            other = fly(S2, "stsmc", step=1e-2, duration=30.0, rig=rig).record
            assert other.size == 3000 and rig.kind == kind
            with pytest.raises(FMIError if kind == "fmu" else Exception) as failed:
                fly(S1A, "lrsmc", step=2e-2, duration=1.0, rig=rig, plant_parameters={"internal_step": 1e-9})
            assert failed.value.record.size == 0 and failed.value.time == 0.0  # type: ignore[attr-defined]
            again = fly(e1, "lrsmc", step=1e-2, rig=rig).record
        assert again.tobytes() == fresh.tobytes()


def test_a_failed_step_carries_the_rows_flown_and_its_time(controller_fmu: Path) -> None:
    from hoverload.master import SimulationError, fly

    # the Python plant refuses a step of more than MAX_SUBSTEPS RK4 sub-steps: the 3rd step here
    grid = [0.0, 0.01, 0.02, 0.02 + 1e7 * 1e-3 + 1.0]
    with pytest.raises(SimulationError) as failed:
        fly(S2, "lrsmc", grid=grid, plant="python", controller_fmu=controller_fmu)
    err = failed.value
    assert "refused step 2 of 3" in str(err) and err.time == 0.02  # type: ignore[attr-defined]
    assert err.record.size == 2 and list(err.record["time"]) == [0.0, 0.01]  # type: ignore[attr-defined]
    assert np.all(err.record["z"] == 5.0) or np.all(np.abs(err.record["z"] - 5.0) < 1e-6)  # type: ignore[attr-defined]


def test_watch_stops_a_run_and_keeps_its_rows(controller_fmu: Path) -> None:
    from hoverload.master import RunStopped, fly

    def watch(rows: np.ndarray) -> str | None:
        return "seen 1 s" if rows[-1, 0] >= 1.0 - 1e-9 else None

    with pytest.raises(RunStopped) as stopped:
        fly(S2, "lrsmc", step=1e-3, duration=5.0, controller_fmu=controller_fmu, progress_every=500, watch=watch)
    rec = stopped.value.record  # type: ignore[attr-defined]
    assert "seen 1 s" in str(stopped.value) and rec.size == 1500 and rec["time"][-1] == pytest.approx(1.499)
