"""The closed loop with the plant FMU's Model Exchange interface (``--plant-interface me``,
:mod:`hoverload.plant_me`): the controller Co-Simulation at the communication step, the plant
integrated by CVode between communication points, time and state events handled.

Against the same loop with the plant's Co-Simulation interface (the same model code: the CS
interface integrates what ME exposes, with classical RK4 at its internal step, whose own error is
far below CVode's here, tests/python/test_plant_fmu.py):

* the tolerance is CVode's: each accepted internal step keeps the local error e of every state
  within sqrt(nx) (rtol |x| + atol) (its weighted RMS error test ||e||_WRMS <= 1, atol = rtol x
  nominal), so over the n internal steps of the run, with no credit for the loop's contraction,
  |delta z| <= n sqrt(nx) (rtol max|z| + atol_z);
* and the difference is the integration's: it falls as CVode's tolerance tightens (100x tighter:
  more than 5x smaller);
* the payload event is a time event at exactly ``load_time_1``: the mass steps at the same
  communication point in both;
* a state event: with too little thrust the vehicle falls from 1 m, lands (the ground's event
  indicator) and stays at z = 0, as under the CS interface;
* FMI 2.0 and 3.0 give the same record bit for bit (the same model code and the same calls).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from hoverload.master import Rig, fly
from hoverload.plant_me import RELATIVE_TOLERANCE, PlantME
from hoverload.scenarios import SCENARIOS

REPO_ROOT = Path(__file__).resolve().parents[2]
FMI3 = REPO_ROOT / "target" / "fmu" / "fmi3"
S2 = SCENARIOS["S2"]
STOP = 21.5  # the first payload event (20 s) and its response


def _fly(plant_fmu: Path, controller_fmu: Path, interface: str, duration: float = STOP,
         rtol: float = RELATIVE_TOLERANCE, scenario=S2, plant_parameters=None):
    rig = Rig("fmu", controller_fmu, plant_fmu, interface)
    try:
        if interface == "me" and rtol != RELATIVE_TOLERANCE:
            rig.plant.close()
            rig.plant = PlantME(plant_fmu, relative_tolerance=rtol)
        run = fly(scenario, "lrsmc", rig=rig, duration=duration, plant_parameters=plant_parameters)
        stats = {**rig.plant.stats, "internal_steps": rig.plant.internal_steps} if interface == "me" else {}
        return run, stats
    finally:
        rig.close()


@pytest.fixture(scope="module")
def s2_runs(controller_fmu: Path, plant_fmu: Path):
    if read_model_description(str(plant_fmu)).modelExchange is None:
        pytest.fail(f"{plant_fmu} has no Model Exchange interface: rebuild it (`cargo fmu build`)",
                    pytrace=False)
    return {
        "cs": _fly(plant_fmu, controller_fmu, "cs")[0],
        "me": _fly(plant_fmu, controller_fmu, "me"),
        "me_tight": _fly(plant_fmu, controller_fmu, "me", rtol=RELATIVE_TOLERANCE / 100)[0],
    }


def _nominal(fmu: Path, name: str) -> float:
    md = read_model_description(str(fmu))
    var = next(v for v in md.modelVariables if v.name == name)
    return float(var.nominal) if var.nominal is not None else 1.0


def test_me_plant_flies_s2_as_the_cs_plant(s2_runs, plant_fmu: Path) -> None:
    cs = s2_runs["cs"].record
    me_run, stats = s2_runs["me"]
    me = me_run.record
    assert me_run.plant_interface == "me" and me_run.name.endswith("_me")
    assert len(me) == len(cs)
    # Hover before the event: both at the equilibrium, to the last bits of CVode's tolerance.
    before = cs["time"] < 20.0 - 1e-9
    assert np.max(np.abs(me["z"][before] - 5.0)) <= 1e-9
    # The bound from CVode's error test (module docstring), over every internal step of the run.
    md = read_model_description(str(plant_fmu))
    nx = md.numberOfContinuousStates
    n = stats["internal_steps"]
    assert n >= len(me)  # at least one per communication step
    rtol = RELATIVE_TOLERANCE
    bound = n * np.sqrt(nx) * (rtol * np.max(np.abs(cs["z"])) + rtol * _nominal(plant_fmu, "z"))
    dz = np.max(np.abs(me["z"] - cs["z"]))
    print(f"max |z_ME - z_CS| = {dz:.2e} m <= {bound:.2e} m; CVode calls and events: {stats}")
    assert 0.0 < dz <= bound
    # The payload event: a time event handled once, exactly at load_time_1 = 20 s.
    assert stats["time_events"] == 1
    k_me = int(np.argmax(me["mass"] > me["mass"][0]))
    k_cs = int(np.argmax(cs["mass"] > cs["mass"][0]))
    assert k_me == k_cs and me["time"][k_me] == pytest.approx(20.0, abs=1e-9)


def test_me_difference_is_the_integrators(s2_runs) -> None:
    """CVode's tolerance 100x tighter: a several times smaller difference to the CS plant."""
    cs = s2_runs["cs"].record
    default = np.max(np.abs(s2_runs["me"][0].record["z"] - cs["z"]))
    tight = np.max(np.abs(s2_runs["me_tight"].record["z"] - cs["z"]))
    print(f"max |z_ME - z_CS|: rtol {RELATIVE_TOLERANCE:g}: {default:.2e} m, / 100: {tight:.2e} m")
    assert tight < default / 5.0


def test_me_plant_lands_on_a_state_event(controller_fmu: Path, plant_fmu: Path) -> None:
    """From 1 m with at most 1 N of thrust (the vehicle weighs 19.6 N) it falls, lands and stays."""
    over = {"z_start": 1.0, "thrust_max": 1.0}
    cs, _ = _fly(plant_fmu, controller_fmu, "cs", duration=2.0, plant_parameters=over)
    me, stats = _fly(plant_fmu, controller_fmu, "me", duration=2.0, plant_parameters=over)
    assert stats["state_events"] >= 1
    z_me, z_cs = me.record["z"], cs.record["z"]
    landed_me = int(np.argmax(z_me <= 0.0))
    landed_cs = int(np.argmax(z_cs <= 0.0))
    assert 0 < landed_me and abs(landed_me - landed_cs) <= 1
    assert np.all(z_me[landed_me:] == 0.0) and np.all(me.record["vz"][landed_me:] == 0.0)
    # Free fall from 1 m under 1 N of thrust and drag: about sqrt(2 h / (g - 1 N / 2 kg)).
    t_fall = float(np.sqrt(2.0 / (9.8 - 0.5)))
    assert me.record["time"][landed_me] >= t_fall - 1e-3


def test_me_plant_fmi3_equals_fmi2(controller_fmu: Path, plant_fmu: Path) -> None:
    plant3, ctrl3 = FMI3 / "QuadrotorPlant.fmu", FMI3 / "AltitudeController.fmu"
    if not plant3.is_file():
        pytest.fail(f"{plant3} not found: run `cargo fmu build`", pytrace=False)
    r2, _ = _fly(plant_fmu, controller_fmu, "me", duration=20.2)
    r3, _ = _fly(plant3, ctrl3, "me", duration=20.2)
    for name in r2.record.dtype.names:
        assert np.array_equal(r2.record[name], r3.record[name]), name


def test_cli_flies_the_me_plant(tmp_path: Path, plant_fmu: Path, controller_fmu: Path) -> None:
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "hoverload", "run", "S2", "--duration", "0.05", "--plant", "fmu",
           "--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu), "--plant-interface", "me",
           "--out", str(out), "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "Model Exchange" in done.stdout
    meta = json.loads((out / "S2_lrsmc_1ms_me.json").read_text())
    assert meta["plant_interface"] == "me"
    refused = subprocess.run([*cmd[:8], "python", "--plant-interface", "me", "--out", str(out)],
                             capture_output=True, text=True)
    assert refused.returncode == 2 and "needs the plant FMU" in refused.stderr


def test_report_shows_the_me_plant_beside_the_cs_plant(tmp_path: Path, controller_fmu: Path,
                                                       plant_fmu: Path) -> None:
    """A shortened report of S2 with the plant FMU: its section on the ME plant has the figure
    and the metrics of both with their difference (the CS column is the report's own run)."""
    from hoverload.report.document import ReportOptions, make_report
    from hoverload.report.me import ME_STEP

    report = make_report(ReportOptions(plant="fmu", controller_fmu=controller_fmu, plant_fmu=plant_fmu,
                                       out=tmp_path, scenarios=(S2,), max_duration=STOP, steps=(ME_STEP,),
                                       write_csv=False, progress=False, jobs=1, engine="fmpy"))
    md = report.markdown_path.read_text()
    section = md.split("## The plant as Model Exchange", 1)[1].split("\n## ", 1)[0]
    png = tmp_path / f"S2_me_{ME_STEP * 1e3:g}ms.png"  # the ME runs fly at the report's 10 ms (report/me.py)
    assert png.read_bytes().startswith(b"\x89PNG") and f"]({png.name})" in section
    assert png in report.figures
    rows = [line for line in section.splitlines() if line.startswith("| +1 kg at 20 s")]
    assert any("recovery (1 mm)" in r for r in rows) and any("peak |e|" in r.replace("\\", "") for r in rows)
    cs = next(r for r in report.runs if r.scenario.id == "S2" and r.law == "lrsmc" and r.companion is None)
    peak_cs = report.metrics[id(cs)].events[0].peak_e
    assert f"{peak_cs:.6g} m" in section
    # the ME run is not among the runs the claims and scenario tables use
    assert all(r.plant_interface == "cs" for r in report.runs)
    assert "lrsmc (ME plant)" in md
