"""SPEC 7's mission M for one run: its scenario and parameters, and flying it into a row.

M: rest on the ground at z = 0, z_ref = 5 m from t = 0; ``payload`` kg picked up at 15 s and
released at 30 s; the run ends at 45 s.  The vehicle has mass ``m0``; the controller is told
``m0*(1 + belief_error)`` (``m_hat_start``, and ``m_nominal`` for the super-twisting law); the thrust
limit in plant and controller is ``margin*(m0 + payload)*g``; ``motor_tau``; a sinusoidal disturbance
``d_amplitude*sin(d_omega*t)``; RTK noise of E1 scaled by ``noise``; communication step ``step``;
the controller's ``observer`` (SPEC 2.i) as the run's setting, its filter parameters at their defaults
(tuned for noise = 1) whatever the run's noise (SPEC 7).

:func:`fly_run` flies one :class:`~hoverload.campaign.design.RunSpec` on a :class:`~hoverload.master.Rig`
and returns its row (:mod:`hoverload.campaign.verdicts`): a run whose FMU call fails or that diverges
(|z| > 100 m or a non-finite output; the run is stopped there) is a row with its status, message and
time, never an exception.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..fmi import FMIError, ParamValue, SimulationError, status_name
from ..master import RECORD_FIELDS, Rig, Run, RunStopped, WatchBounds, fly, fly_columns
from ..scenarios import OBSERVERS, Scenario, SensorNoise
from .design import Campaign, RunSpec
from .verdicts import RECORD_COLUMNS, failed_row, run_row

__all__ = ["G", "DURATION", "PICKUP", "RELEASE", "Z_REF", "DIVERGED_Z", "mission_parameters", "mission_scenario",
           "fly_run", "fly_run_record", "fly_mission", "diverged", "divergence_time"]

G = 9.8
"""Gravitational acceleration of the plant and the controller (their default) [m/s2]."""
DURATION, PICKUP, RELEASE, Z_REF = 45.0, 15.0, 30.0, 5.0
"""The mission's end, pick-up and release times [s] and its altitude reference [m]."""
SIGMA_Z, SIGMA_VZ = 0.01, 0.02
"""E1's RTK noise, scaled by the factor ``noise`` [m], [m/s]."""
DIVERGED_Z = 100.0
"""A run whose |z| exceeds this [m] has diverged (SPEC 7)."""

_Z, _VZ = (i for i, (n, _) in enumerate(RECORD_FIELDS) if n in ("z", "vz"))
_WATCHED = [i for i, (n, _) in enumerate(RECORD_FIELDS) if n not in ("time", "step", "saturated")]


def mission_parameters(values: Mapping[str, float]) -> tuple[dict[str, ParamValue], dict[str, ParamValue]]:
    """Controller and plant parameters (FMI names) of the mission at these factor values."""
    m0 = values["m0"]
    payload = values["payload_ratio"] * m0
    belief = m0 * (1.0 + values["belief_error"])
    limit = values["margin"] * (m0 + payload) * G
    controller: dict[str, ParamValue] = {"m_hat_start": belief, "m_nominal": belief, "thrust_max": limit}
    plant: dict[str, ParamValue] = {
        "m_start": m0, "z_start": 0.0, "vz_start": 0.0, "ground": True,
        "load_time_1": PICKUP, "load_delta_1": payload, "load_time_2": RELEASE, "load_delta_2": -payload,
        "thrust_max": limit, "motor_tau": values["motor_tau"],
        "d_amplitude": values["d_amplitude_ratio"] * m0 * G, "d_omega": values["d_omega"],
    }
    return controller, plant


MISSION_CONTROLLER_NAMES = frozenset(mission_parameters(dict.fromkeys(("m0", "payload_ratio", "belief_error", "margin",
                                                                        "motor_tau", "d_amplitude_ratio", "d_omega"), 1.0))[0])
MISSION_PLANT_NAMES = frozenset(mission_parameters(dict.fromkeys(("m0", "payload_ratio", "belief_error", "margin",
                                                                   "motor_tau", "d_amplitude_ratio", "d_omega"), 1.0))[1])


def mission_scenario(spec: RunSpec, campaign: Campaign) -> Scenario:
    """The run as a :class:`~hoverload.scenarios.Scenario` (the law is flown separately)."""
    controller, plant = mission_parameters(spec.values)
    controller.update(campaign.controller)
    controller["observer"] = OBSERVERS[spec.observer]
    plant.update(campaign.plant)
    noise = spec.values["noise"]
    return Scenario(
        id=f"{campaign.name}#{spec.index}",
        description=f"SPEC 7 mission M, run {spec.index} of campaign {campaign.name} ({spec.group}, point {spec.point})",
        duration=DURATION,
        z_ref_steps=((0.0, Z_REF),),
        plant=plant,
        controller=controller,
        noise=SensorNoise(SIGMA_Z * noise, SIGMA_VZ * noise, spec.seed) if noise > 0.0 else None,
        steps=(spec.values["step"],),
    )


def _first_bad(rows: np.ndarray) -> int | None:
    """Index of the first row (columns as RECORD_FIELDS) with a non-finite output or |z| > DIVERGED_Z."""
    bad = ~np.isfinite(rows[:, _WATCHED]).all(axis=1) | ~(np.abs(rows[:, _Z]) <= DIVERGED_Z)
    return int(np.argmax(bad)) if bad.any() else None


class _Divergence:
    """The ``watch`` of a campaign run: a message if the chunk of rows diverged (:func:`diverged`)."""

    bounds = WatchBounds(tuple(_WATCHED), _Z, DIVERGED_Z)
    """What it stops a run for (the native engine calls it only for a chunk with such a row)."""

    def __call__(self, rows: np.ndarray) -> str | None:
        with np.errstate(over="ignore", invalid="ignore"):
            calm = np.isfinite(rows.sum()) and np.abs(rows[:, _Z]).max(initial=0.0) <= DIVERGED_Z
        if calm:  # the usual chunk, at a third of the cost: a finite sum has no non-finite term
            return None
        k = _first_bad(rows)
        if k is None:
            return None
        z = rows[k, _Z]
        what = f"|z| = {abs(z):.4g} m > {DIVERGED_Z:g} m" if np.isfinite(z) and abs(z) > DIVERGED_Z else "a non-finite output"
        return f"diverged: {what} at t = {rows[k, 0]:.9g} s"


diverged = _Divergence()
"""The ``watch`` of a campaign run: a message if the chunk of rows diverged: a non-finite output or
|z| > :data:`DIVERGED_Z` (``bounds``)."""


def divergence_time(record: np.ndarray) -> float:
    """The time of the first diverged row of a record (NaN if none)."""
    rows = np.column_stack([record[n].astype(np.float64) for n, _ in RECORD_FIELDS]) if record.size else np.empty((0, len(RECORD_FIELDS)))
    k = _first_bad(rows)
    return float(record["time"][k]) if k is not None else float("nan")


def fly_mission(spec: RunSpec, campaign: Campaign, rig: Rig) -> Run:
    """Fly the run (raises on failure; :func:`fly_run` turns that into a row)."""
    return fly(mission_scenario(spec, campaign), spec.law, step=spec.values["step"], rig=rig,
               progress_every=500, watch=diverged)


def fly_run(spec: RunSpec, campaign: Campaign, rig: Rig) -> dict[str, Any]:
    """Fly one run and return its row; see the module docstring.  Only the columns of the metrics are
    taken out of the flight (:func:`~hoverload.master.fly_columns`): the row is that of
    :func:`fly_run_record`, bit for bit, without the cost of a record."""
    try:
        columns, steps = fly_columns(mission_scenario(spec, campaign), spec.law, RECORD_COLUMNS, rig=rig,
                                     step=spec.values["step"], progress_every=500, watch=diverged)
    except Exception as err:  # noqa: BLE001 - a run never stops the campaign; the row says what happened
        return _failed(spec, err)[0]
    return run_row(spec, columns, steps)


def fly_run_record(spec: RunSpec, campaign: Campaign, rig: Rig) -> tuple[dict[str, Any], np.ndarray | None]:
    """Fly one run: its row and its record (the rows flown, for a failed run; None if unknown)."""
    try:
        run = fly_mission(spec, campaign, rig)
    except Exception as err:  # noqa: BLE001 - a run never stops the campaign; the row says what happened
        return _failed(spec, err)
    return run_row(spec, run.record), run.record


def _failed(spec: RunSpec, err: Exception) -> tuple[dict[str, Any], np.ndarray | None]:
    """The row of a run that raised ``err``, and the rows it flew (None if unknown)."""
    record = getattr(err, "record", None)
    if isinstance(err, RunStopped):
        when = divergence_time(record) if record is not None else float("nan")
        return failed_row(spec, "diverged", _first_line(str(err)).split(": ", 1)[-1], when, record), record
    if isinstance(err, FMIError):
        detail = err.log[-1] if err.log else err.detail
        message = f"{err.call} -> {status_name(err.status)} at {err.where}" + (f": {detail}" if detail else "")
        return failed_row(spec, _status(err.status), message, getattr(err, "time", float("nan")), record), record
    if isinstance(err, SimulationError):
        return failed_row(spec, "failed", _first_line(str(err)), getattr(err, "time", float("nan")), record), record
    return failed_row(spec, "error", f"{type(err).__name__}: {_first_line(str(err))}", float("nan"), None), None


def _status(status: int | None) -> str:
    names = ("ok", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")
    return names[status] if status is not None and 0 <= status < len(names) else "failed"


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0] if text.strip() else text
