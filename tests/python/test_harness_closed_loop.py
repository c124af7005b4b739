"""Closed loop under the harness: the controller FMU with the plant FMU and with the Python plant.

Every test runs once per plant: ``python`` (hoverload.plant) and ``fmu`` (QuadrotorPlant.fmu; the
``fmu`` cases fail with "run `cargo fmu build`" while it is missing, see conftest.py).  The claims
checked are those of issue 3 (SPEC sections 4-6); every threshold is physics or an independent
computation in this file or harness_flights.py, not a copied output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description

from harness_flights import controller_fmu_path, flight, plant_fmu_path, segment_ends, settle, true_mass
from hoverload.master import fly, refined_grid
from hoverload.report.document import ReportOptions, plan
from hoverload.scenarios import SCENARIOS

PLANTS = pytest.mark.parametrize("plant", ["python", "fmu"])
G = 9.8  # SPEC section 1 default g
MASS_BAND = 0.05  # SPEC 5: m_hat within 5 % of |delta m|


def _events(scenario: str) -> list[tuple[float, float, float]]:
    ends = segment_ends(scenario)
    return [(te, dm, ends[te]) for te, dm in SCENARIOS[scenario].load_events()]


# ------------------------------------------------------------------------------ S2
@PLANTS
def test_s2_lrsmc_recovers_faster_and_with_smaller_peak_than_stsmc(plant: str) -> None:
    lr, st = flight(plant, "S2", "lrsmc").record, flight(plant, "S2", "stsmc").record
    for te, dm, end in _events("S2"):
        rec_lr = settle(lr["time"], lr["z"] - lr["z_ref"], 1e-3, te, end)
        rec_st = settle(st["time"], st["z"] - st["z_ref"], 1e-3, te, end)
        sel_lr = (lr["time"] >= te) & (lr["time"] < min(te + 20.0, end))
        sel_st = (st["time"] >= te) & (st["time"] < min(te + 20.0, end))
        peak_lr = np.max(np.abs(lr["z"] - lr["z_ref"])[sel_lr])
        peak_st = np.max(np.abs(st["z"] - st["z_ref"])[sel_st])
        # The load is felt by both (the 1 mm recovery is then meaningful) ...
        assert peak_st > 1e-3 and peak_lr > 1e-4, (te, peak_lr, peak_st)
        # ... and the proposed law recovers, sooner and with a smaller excursion.
        assert math.isfinite(rec_lr), f"LR-SMC never recovered to 1 mm after {dm:+g} kg at {te} s"
        assert rec_lr < rec_st, (te, rec_lr, rec_st)
        assert peak_lr < peak_st, (te, peak_lr, peak_st)


@PLANTS
def test_s2_m_hat_reaches_the_true_mass_within_the_spec_band(plant: str) -> None:
    rec = flight(plant, "S2", "lrsmc").record
    t = rec["time"]
    m = true_mass("S2", t)
    assert np.array_equal(rec["mass"], m), "the plant's mass is not m_start plus the payload events"
    for te, dm, end in _events("S2"):
        conv = settle(t, rec["m_hat"] - m, MASS_BAND * abs(dm), te, end)
        assert math.isfinite(conv), f"m_hat did not settle within 5 % of |{dm:+g}| kg after {te} s"
        sel = (t >= te + conv - 1e-9) & (t < end - 1e-9)
        assert np.all(np.abs(rec["m_hat"][sel] - m[sel]) <= MASS_BAND * abs(dm))


@PLANTS
def test_s2_steady_thrust_ripple_of_lrsmc_is_below_stsmc(plant: str) -> None:
    ripples: dict[str, list[float]] = {}
    for law in ("lrsmc", "stsmc"):
        rec = flight(plant, "S2", law).record
        t = rec["time"]
        ripples[law] = []
        for te, _, end in _events("S2"):
            sel = (t >= end - 10.0 - 1e-9) & (t < end - 1e-9)
            u = rec["thrust"][sel]
            # physics: at steady hover the mean thrust carries the weight (no drag at rest, d = 0)
            weight = float(true_mass("S2", np.array([end - 1.0]))[0]) * G
            assert np.mean(u) == pytest.approx(weight, rel=1e-3), (law, te)
            ripples[law].append(float(np.ptp(u) / np.mean(u)))
    for a, b in zip(ripples["lrsmc"], ripples["stsmc"]):
        assert a < b, ripples


# ------------------------------------------------------------------------------ S1p
def _projection_bounds() -> tuple[float, float]:
    md = read_model_description(str(controller_fmu_path()))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    return start["m_hat_min"], start["m_hat_max"]


@PLANTS
def test_s1p_printed_estimator_leaves_the_vehicle_and_the_boundary_layer_does_not(plant: str) -> None:
    printed = flight(plant, "S1p", "lrsmc").record
    gated = flight(plant, "S1p", "lrsmc", companion="boundary_layer").record
    assert SCENARIOS["S1p"].controller["adaptation"] == 2  # the paper as printed
    lo, hi = _projection_bounds()

    def worst_ratio(rec: np.ndarray) -> float:
        return float(np.max(np.maximum(rec["m_hat"] / rec["mass"], rec["mass"] / rec["m_hat"])))

    # Factor 2 of the true mass: beyond it the feed-forward m_hat*g is off by a whole weight, the
    # estimate no longer describes the vehicle.
    assert np.all((gated["m_hat"] >= lo) & (gated["m_hat"] <= hi))
    assert worst_ratio(gated) <= 2.0
    assert worst_ratio(printed) > 2.0

    # Why (independent transcription of SPEC 1, eqs. 4, 5, 26 with v2's regressor rho = g + az_ref
    # of SPEC 2.h, at the first sample): at rest 0.5 m below the reference, s is far outside the
    # boundary layer and eq. 26 drives m_hat up at tens of kg/s; the gated run holds it. (No thrust
    # limit is reached, so the anti-windup of SPEC 2.g does nothing here.)
    a0, beta, r, delta, gamma2, m0 = 10.0, 1.5, 3.0, 1.0, 2.0, 2.0
    e = printed["z"][0] - printed["z_ref"][0]
    s = a0 * e + beta * math.copysign(abs(e) ** r, e)  # e' = 0, so a = a0 and D = 0
    rate = -gamma2 * s * G
    h = printed["step"][0]
    assert abs(s) > delta and rate > 50.0
    assert printed["m_hat"][1] == pytest.approx(m0 + h * rate, rel=1e-9)
    assert gated["m_hat"][1] == m0


# ------------------------------------------------------------------------------ every scenario
@PLANTS
def test_every_scenario_runs_without_an_fmi_error(plant: str) -> None:
    for spec in plan(ReportOptions(plant=plant)):
        if plant == "python" and spec.steps > 100_000:
            continue  # E2's 600,000-step runs: with the plant FMU only (about 17 s each with the Python plant)
        run = flight(plant, spec.scenario.id, spec.law, spec.step, spec.companion.name if spec.companion else None)
        rec = run.record
        assert rec.size == spec.steps and not run.shortened
        assert run.fmu_log == [], f"{run.name}: {run.fmu_log}"
        for name in ("z", "vz", "thrust", "m_hat", "d_hat", "mass"):
            assert np.all(np.isfinite(rec[name])), (run.name, name)
        assert rec["time"][-1] + rec["step"][-1] == pytest.approx(spec.scenario.duration)


def test_python_and_fmu_plants_fly_the_same_closed_loop() -> None:
    """The Python plant transcribes the FMU's equations (agreement to rounding, test_plant_fmu.py);
    closing the loop over them must give the same flights."""
    for sid in ("S2", "E1"):
        for law in ("lrsmc", "stsmc"):
            a, b = flight("python", sid, law).record, flight("fmu", sid, law).record
            for name in ("z", "vz", "thrust", "m_hat"):
                scale = np.maximum(1.0, np.abs(a[name]))
                assert np.max(np.abs(a[name] - b[name]) / scale) < 1e-6, (sid, law, name)


# ------------------------------------------------------------------------------ variable steps
@PLANTS
def test_variable_communication_steps(plant: str) -> None:
    sc = SCENARIOS["S2"]
    events = [te for te, _ in sc.load_events()]
    grid = refined_grid(sc.duration, 1e-2, 1e-3, events, 2.0)
    run = fly(sc, "lrsmc", grid=grid, plant=plant, controller_fmu=controller_fmu_path(),
              plant_fmu=plant_fmu_path())
    rec = run.record
    assert run.step is None and rec.size == len(grid) - 1
    assert np.array_equal(rec["time"], np.asarray(grid[:-1]))
    assert np.array_equal(rec["step"], np.diff(np.asarray(grid)))
    assert set(np.round(rec["step"], 9)) == {1e-3, 1e-2}
    assert np.array_equal(rec["mass"], true_mass("S2", rec["time"]))
    for te, dm, end in _events("S2"):
        conv = settle(rec["time"], rec["m_hat"] - rec["mass"], MASS_BAND * abs(dm), te, end)
        assert math.isfinite(conv)
