"""Flights shared by the test_harness_* modules: each (plant, scenario, law, step, companion) is
flown once per test session through :func:`hoverload.master.fly` and kept.

Also the small independent computations the tests compare against (written here from SPEC section
5 and the scenario data, not taken from :mod:`hoverload.report.metrics`).
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

import numpy as np

from hoverload.master import Run, fly
from hoverload.scenarios import SCENARIOS

REPO_ROOT = Path(__file__).resolve().parents[2]


def controller_fmu_path() -> Path:
    override = os.environ.get("HOVERLOAD_CONTROLLER_FMU")
    return Path(override) if override else REPO_ROOT / "target" / "fmu" / "AltitudeController.fmu"


def plant_fmu_path() -> Path:
    override = os.environ.get("HOVERLOAD_PLANT_FMU")
    return Path(override) if override else REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu"


@lru_cache(maxsize=None)
def flight(plant: str, scenario: str, law: str, step: float = 1e-3, companion: str | None = None,
           extra: tuple[tuple[str, float], ...] = ()) -> Run:
    """The run, flown once per session; ``extra`` adds controller parameters (name, value) to the
    companion's (e.g. ``(("observer", 2),)``: SPEC v2's raw inputs)."""
    sc = SCENARIOS[scenario]
    overrides = None
    if companion is not None:
        overrides = dict(next(c.controller for c in sc.companions if c.name == companion))
    if extra:
        overrides = {**(overrides or {}), **dict(extra)}
    return fly(
        sc,
        law,
        step=step,
        plant=plant,
        controller_fmu=controller_fmu_path(),
        plant_fmu=plant_fmu_path(),
        controller_parameters=overrides,
        companion=companion,
    )


def true_mass(scenario: str, t: np.ndarray) -> np.ndarray:
    """m(t) from the scenario's plant parameters: m_start plus every event with load_time <= t."""
    p = SCENARIOS[scenario].plant
    m = np.full_like(t, float(p.get("m_start", 2.0)))
    for i in range(1, 5):
        dm = float(p.get(f"load_delta_{i}", 0.0))
        if dm:
            m += np.where(t >= float(p[f"load_time_{i}"]) - 1e-9, dm, 0.0)
    return m


def settle(t: np.ndarray, x: np.ndarray, band: float, t0: float, t1: float) -> float:
    """Time from t0 until |x| <= band on every sample of [t0, t1); inf if the last sample is out."""
    sel = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
    ts, xs = t[sel], np.abs(x[sel])
    out = np.flatnonzero(~(xs <= band))
    if out.size == 0:
        return 0.0
    if out[-1] == xs.size - 1:
        return float("inf")
    return float(ts[out[-1] + 1] - t0)


def segment_ends(scenario: str) -> dict[float, float]:
    """Each load event time -> the end of its segment (next event or end of the scenario)."""
    sc = SCENARIOS[scenario]
    times = [te for te, _ in sc.load_events()] + [sc.duration]
    return {a: b for a, b in zip(times[:-1], times[1:])}
