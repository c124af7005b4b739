"""The QuadrotorPlant as Model Exchange (FMI 2.0 and 3.0) under fmpy's CVode, against its own
Co-Simulation interface.

The FMU carries ``<ModelExchange>`` beside ``<CoSimulation>``: the importer integrates the same
equations the CS step integrates with RK4.  The scenarios are flown both ways with constant
inputs (start values), and compared at the output points:

* the tolerance comes from the integrators: CVode is run at ``RTOL`` with absolute tolerances
  ``RTOL * nominal`` (fmpy's choice), and its error on a run is estimated independently by
  flying the same run again at ``RTOL / 100`` (the difference is the looser run's error to within
  1 %); the CS plant's RK4 at 1 ms has an error of order dt^4 (1e-12 relative), estimated the
  same way by halving ``internal_step``.  ME and CS must agree within twice the sum of the two
  estimates plus the local tolerance ``RTOL * max(1, |x|)`` itself (the floor where both estimates
  happen to be tiny);
* near a touch-down the CS plant stops on the ground at the end of the 1 ms sub-step that
  crosses it, the ME plant at the located root: points within ``2 * internal_step`` of the
  touch-down are compared only after both rest (z = vz = 0);
* the payload event is a time event: fmpy records the state just before and just after the
  event at exactly ``load_time`` (``record_events``), the mass jumps there and nothing else does;
* dropped from 1 m with no thrust, the vehicle lands at the time of free fall with drag and
  stays at z = 0 exactly (a resting state has z' = vz' = 0, so no integrator moves it).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

REPO_ROOT = Path(__file__).resolve().parents[2]
FMUS = {
    "fmi2": REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu",
    "fmi3": REPO_ROOT / "target" / "fmu" / "fmi3" / "QuadrotorPlant.fmu",
}
RTOL = 1e-8
OUTPUTS = ["z", "vz", "y", "phi", "mass", "thrust_actual"]
G = 9.8


@pytest.fixture(params=sorted(FMUS))
def fmu(request: pytest.FixtureRequest) -> Path:
    path = FMUS[request.param]
    assert path.exists(), f"{path} missing: run `cargo fmu build` first"
    return path


def fly(fmu: Path, interface: str, stop: float, start: dict, **kw):  # type: ignore[no-untyped-def]
    args = dict(
        start_time=0.0,
        stop_time=stop,
        start_values=start,
        output=OUTPUTS,
        output_interval=0.01,
        validate=True,
    )
    if interface == "ModelExchange":
        args.update(fmi_type="ModelExchange", solver="CVode", relative_tolerance=kw.pop("rtol", RTOL))
    else:
        args.update(fmi_type="CoSimulation", step_size=0.001)
    args.update(kw)
    return simulate_fmu(str(fmu), **args)


# S2-like with both ground events: hover at 5 m (thrust = m g), +1 kg at 20 s makes it fall and
# land (about 1.75 s later), -1.5 kg at 30 s lets the thrust lift it off again; a roll angle
# and a roll torque so that y and phi move too.
HOVER = {
    "z_start": 5.0,
    "m_start": 2.0,
    "thrust": 2.0 * G,
    "load_time_1": 20.0,
    "load_delta_1": 1.0,
    "load_time_2": 30.0,
    "load_delta_2": -1.5,
    "phi_start": 0.01,
    "tau_x": 1e-4,
}


def error_estimate(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b)


def test_me_agrees_with_cs_within_the_integrators_tolerances(fmu: Path) -> None:
    stop = 35.0
    me = fly(fmu, "ModelExchange", stop, HOVER)
    me_fine = fly(fmu, "ModelExchange", stop, HOVER, rtol=RTOL / 100)
    cs = fly(fmu, "CoSimulation", stop, HOVER)
    cs_fine = fly(fmu, "CoSimulation", stop, {**HOVER, "internal_step": 5e-4})
    t = np.round(np.arange(0.0, stop + 1e-9, 0.01), 10)

    def at(res, name):  # type: ignore[no-untyped-def]
        # The last sample at each output time (after an event at that instant).
        times = res["time"]
        idx = np.searchsorted(times, t + 1e-7, side="right") - 1
        assert np.allclose(times[idx], t, atol=1e-7, rtol=0)
        return res[name][idx]

    z_me = at(me, "z")
    # The touch-down of the CS run (first rest after 20 s) and the points near it.
    z_cs = at(cs, "z")
    landed = np.flatnonzero((t > 20.0) & (z_cs == 0.0))
    assert landed.size, "the vehicle never landed in the CS run"
    t_land = t[landed[0]]
    near = np.abs(t - t_land) <= 0.02 + 2 * 1e-3
    for name in OUTPUTS:
        a, b = at(me, name), at(cs, name)
        e_me = error_estimate(a, at(me_fine, name))
        e_cs = error_estimate(b, at(cs_fine, name))
        bound = 2 * (e_me + e_cs) + RTOL * np.maximum(1.0, np.abs(b))
        bad = (np.abs(a - b) > bound) & ~near
        assert not bad.any(), (
            f"{name}: ME and CS differ beyond the integrators' tolerance at t = {t[bad][:5]}: "
            f"ME {a[bad][:5]}, CS {b[bad][:5]}, bound {bound[bad][:5]}"
        )
    # Both rest on the ground from shortly after the touch-down until the lift-off at 30 s.
    resting = (t > t_land + 0.05) & (t < 30.0)
    assert np.all(z_me[resting] == 0.0) and np.all(at(me, "vz")[resting] == 0.0)
    assert z_me[-1] > 0.5, "the lighter vehicle did not lift off at 30 s"


def test_payload_event_is_exact(fmu: Path) -> None:
    res = fly(fmu, "ModelExchange", 20.5, HOVER, record_events=True)
    at_event = res[res["time"] == 20.0]
    assert len(at_event) >= 2, "no samples exactly at the payload event"
    before, after = at_event[0], at_event[-1]
    assert before["mass"] == 2.0 and after["mass"] == 3.0
    # Only the mass jumps: the state is the same just before and just after.
    for name in ["z", "vz", "y", "phi", "thrust_actual"]:
        assert before[name] == after[name], name
    # Hovering until then: z stays at 5 m to within the integrator's tolerance (thrust = m g
    # exactly, the tilt's loss of lift cos(phi) ~ 1 - 5e-5 over 20 s gives a few cm at most).
    assert abs(before["z"] - 5.0) < 0.2


def test_dropped_from_one_metre_lands_and_stays(fmu: Path) -> None:
    start = {"z_start": 1.0, "thrust": 0.0}
    res = fly(fmu, "ModelExchange", 3.0, start, record_events=True)
    z, t = res["z"], res["time"]
    landed = np.flatnonzero(z == 0.0)
    assert landed.size, "never reached z = 0"
    t_land = t[landed[0]]
    # Free fall with linear drag kd_z = 0.01 N.s/m on 2 kg: z(t) = 1 - g/k (t - (1 - e^-kt)/k),
    # k = kd_z/m; its root is within 1e-6 s of sqrt(2/g) corrected by the drag to first order.
    k = 0.01 / 2.0
    t_free = math.sqrt(2.0 / G) * (1.0 + k * math.sqrt(2.0 / G) / 6.0)
    assert abs(t_land - t_free) < 1e-4, (t_land, t_free)
    # From the sample after the touch-down (fmpy records the state just before it too, at the
    # located root: z within rounding of 0, vz about -sqrt(2 g)).
    after = np.arange(len(t)) >= landed[0]
    assert np.all(z[after] == 0.0) and np.all(res["vz"][after] == 0.0)
    # (the touch-down is located where z + 1 nm crosses 0: event indicator ground_gap)
    assert np.all(z[~after] > -1e-6)


def test_model_description_declares_model_exchange(fmu: Path) -> None:
    md = read_model_description(str(fmu))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.numberOfContinuousStates == 13
    assert md.numberOfEventIndicators == 2
    assert validate_fmu(str(fmu)) == []


def test_fmutool_finds_the_fmi2_plant_compliant(venv_bin: Path) -> None:
    # (The FMI 3.0 plant is checked with the controller in test_fmu_compliance_fmi3.py.)
    from test_fmu_compliance import check_report, fmutool_check

    compliant, text = check_report(fmutool_check(venv_bin, FMUS["fmi2"]))
    assert compliant, f"fmutool -check did not report compliance:\n{text}"
