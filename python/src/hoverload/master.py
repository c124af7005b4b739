"""Gauss-Seidel co-simulation master: the ``AltitudeController`` FMU against a plant.

The plant is either the ``QuadrotorPlant`` FMU (``plant="fmu"``) or the pure-Python plant of
:mod:`hoverload.plant` (``plant="python"``); the FMU through its Co-Simulation interface
(``plant_interface="cs"``) or its Model Exchange interface integrated by CVode between the
communication points (``plant_interface="me"``, :mod:`hoverload.plant_me`).  Controller and plant are :class:`~hoverload.components.Component`
objects with one stepping interface (:mod:`hoverload.components`); a :class:`Rig` holds the pair and can
be kept open across runs (its FMU instances are then reused through ``fmi2Reset``).

Each communication step ``[tc, tc + h]`` (SPEC section 1, controller first):

1. the controller inputs are set from the plant outputs at ``tc``: ``z`` and ``vz`` plus the
   scenario's measurement noise (if any), ``phi`` and ``theta`` (tilt compensation), the reference
   ``z_ref`` (``vz_ref = az_ref = 0``);
2. ``fmi2DoStep(tc, h)`` on the controller; its outputs (``thrust``, ``m_hat``, ``d_hat``, ``s``,
   ``e``, ``saturated``) are its sample at ``tc``;
3. the plant's ``thrust`` input is set to that thrust (``tau_x = tau_y = tau_z = d_ext = 0``, set
   once) and the plant is stepped over ``[tc, tc + h]``; its outputs are then those at ``tc + h``.

Row ``k`` of the record holds the plant outputs at ``tc = t_k`` and the controller's inputs and
sample at ``t_k`` (:data:`RECORD_FIELDS`).  The communication grid is fixed (``step``) or any
increasing sequence of points (``grid``; see :func:`refined_grid`).

Initialisation, controller first as well: the controller is initialised with inputs from the
plant's initial state (its ``z_start``, ``vz_start``, ``phi_start``, ``theta_start`` plus the first
noise sample); its initial output thrust is then the plant's ``thrust`` input during the plant's
initialisation, so both FMUs leave initialisation with consistent connected values.

Both components read and write one row buffer laid out as the record: the plant writes its outputs
straight into the row, the controller reads ``phi``/``theta`` from the same memory (its input array
overlaps the plant's output array there) and writes its outputs into the row, the plant reads its
thrust from there, and the row is copied into the record once per step.  Per step the master
makes four calls on the controller and three on the plant FMU.  Any status above fmi2Warning ends
the run with an :class:`FMIError` that names the step, the call and quotes the FMU's log; the error
carries the rows flown before it (``error.record``) and the time of the failed step
(``error.time``).  ``watch`` (optional) looks at each chunk of rows and may end the run early
(:class:`RunStopped`, e.g. a diverged flight).
"""

from __future__ import annotations

import ctypes
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from os import PathLike
from pathlib import Path
from time import perf_counter
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from .components import (
    CONTROLLER_BOOLEAN_OUTPUTS,
    CONTROLLER_INPUTS,
    CONTROLLER_REAL_OUTPUTS,
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    Component,
    ControllerFMU,
    PlantFMU,
    PythonPlant,
    StepFailure,
)
from .fmi import FMIError, FMUInterfaceError, ParamValue, SimulationError
from .record_csv import write_csv
from .scenarios import Scenario, law_name, law_value

__all__ = [
    "CONTROLLER_INPUTS",
    "CONTROLLER_REAL_OUTPUTS",
    "CONTROLLER_BOOLEAN_OUTPUTS",
    "PLANT_INPUTS",
    "PLANT_OUTPUTS",
    "RECORD_FIELDS",
    "RECORD_DTYPE",
    "DEFAULT_CONTROLLER_FMU",
    "DEFAULT_PLANT_FMU",
    "PLANT_KINDS",
    "PLANT_INTERFACES",
    "ControllerFMU",
    "PlantFMU",
    "PythonPlant",
    "FMIError",
    "FMUInterfaceError",
    "SimulationError",
    "RunStopped",
    "WatchBounds",
    "Rig",
    "Run",
    "fixed_grid",
    "refined_grid",
    "fly",
    "fly_columns",
    "run_closed_loop",
    "write_csv",
    "write_run",
]

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_CONTROLLER_FMU = REPO_ROOT / "target" / "fmu" / "AltitudeController.fmu"
"""Where ``cargo fmu build`` writes the controller FMU."""
DEFAULT_PLANT_FMU = REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu"
"""Where ``cargo fmu build`` writes the plant FMU."""
PLANT_KINDS = ("fmu", "python")
"""The plants the master can fly: the QuadrotorPlant FMU or the pure-Python plant."""
PLANT_INTERFACES = ("cs", "me")
"""The plant FMU's interfaces the master can fly: Co-Simulation, or Model Exchange under CVode."""

RECORD_FIELDS: tuple[tuple[str, str], ...] = (
    ("time", "communication point tc [s]"),
    ("step", "communication step h starting at tc [s]"),
    ("z", "plant: altitude [m]"),
    ("vz", "plant: vertical velocity [m/s]"),
    ("az", "plant: vertical acceleration [m/s2]"),
    ("mass", "plant: true mass [kg]"),
    ("d", "plant: vertical disturbance force acting [N]"),
    ("phi", "plant: roll angle [rad] (also the controller's phi input)"),
    ("theta", "plant: pitch angle [rad] (also the controller's theta input)"),
    ("z_meas", "controller input z: plant z plus measurement noise [m]"),
    ("vz_meas", "controller input vz: plant vz plus measurement noise [m/s]"),
    ("z_ref", "controller input: reference altitude [m]"),
    ("vz_ref", "controller input: reference velocity [m/s]"),
    ("az_ref", "controller input: reference acceleration [m/s2]"),
    ("thrust", "controller output: thrust held over [tc, tc+h] [N]"),
    ("m_hat", "controller output: mass estimate [kg]"),
    ("d_hat", "controller output: disturbance estimate [N]"),
    ("s", "controller output: sliding variable [m/s]"),
    ("e", "controller output: altitude error it saw, z_meas - z_ref [m]"),
    ("saturated", "controller output: thrust command at a limit"),
)
"""Fields of the record, in order, with their meaning."""

RECORD_DTYPE = np.dtype([(n, np.bool_ if n == "saturated" else np.float64) for n, _ in RECORD_FIELDS])
"""One row per communication point ``tc``: plant outputs, controller inputs and sample."""

_COL = {name: i for i, (name, _) in enumerate(RECORD_FIELDS)}
_PLANT_OUT_AT = _COL["z"]  # plant outputs occupy row[2:9] in PLANT_OUTPUTS order
_CTRL_IN_AT = _COL["phi"]  # controller inputs occupy row[7:14]: phi, theta, z, vz, z_ref, vz_ref, az_ref
_CTRL_OUT_AT = _COL["thrust"]  # controller outputs occupy row[14:20] (saturated last)
_CTRL_IN_ORDER = ("phi", "theta", "z", "vz", "z_ref", "vz_ref", "az_ref")
assert tuple(n for n, _ in RECORD_FIELDS[_PLANT_OUT_AT : _PLANT_OUT_AT + 7]) == PLANT_OUTPUTS
assert _CTRL_IN_AT == _PLANT_OUT_AT + PLANT_OUTPUTS.index("phi")
assert tuple(n for n, _ in RECORD_FIELDS[_CTRL_OUT_AT : _CTRL_OUT_AT + 6]) == (*CONTROLLER_REAL_OUTPUTS, "saturated")

_TIME_TOL = 1e-9
_ROW_DTYPE = np.dtype([(n, np.float64) for n, _ in RECORD_FIELDS])
"""One row of the master's buffer as a structured type (every column a double)."""


class RunStopped(SimulationError):
    """``watch`` ended a run early (e.g. it diverged); ``record`` holds the rows flown."""


# ---------------------------------------------------------------------------------- grids
def fixed_grid(duration: float, step: float) -> list[float]:
    """Communication points ``k*step`` for ``k = 0..n``; ``duration`` must be ``n`` whole steps."""
    return _fixed_grid_array(duration, step).tolist()


def _fixed_grid_array(duration: float, step: float) -> np.ndarray:
    """:func:`fixed_grid` as a float64 array (what the plan keeps; lists only when the fmpy loop asks)."""
    if not step > 0.0 or not math.isfinite(step):
        raise ValueError("the communication step must be > 0")
    n = int(round(duration / step))
    if n < 1 or abs(n * step - duration) > _TIME_TOL * max(1.0, duration):
        raise ValueError(f"duration {duration} is not a whole number of steps of {step}")
    return np.arange(n + 1, dtype=np.float64) * step  # k*step, one multiplication each


def refined_grid(duration: float, step: float, fine_step: float, at: Iterable[float], span: float) -> list[float]:
    """A variable grid: ``fine_step`` on ``[t, t + span]`` after every ``t`` in ``at``, ``step`` elsewhere.

    The coarse points are ``k*step``, the fine ones ``t + i*fine_step`` (each computed by one
    multiplication, so no rounding accumulates); coarse points inside a fine interval are dropped
    and points closer than 1e-9 s merged.  Every ``t`` in ``at`` inside ``(0, duration)`` is a
    communication point.
    """
    if not (step > 0.0 and fine_step > 0.0 and duration > 0.0 and span >= 0.0):
        raise ValueError("steps and duration must be > 0")
    marks = sorted(float(t) for t in at if 0.0 < float(t) < duration)
    n_coarse = int(math.floor(duration / step + 1e-9))
    points = [k * step for k in range(n_coarse + 1)]
    for m in marks:
        lo, hi = m + _TIME_TOL, min(m + span, duration) - _TIME_TOL
        points = [p for p in points if not lo < p < hi]
        n_fine = int(math.floor(min(span, duration - m) / fine_step + 1e-9))
        points += [m + i * fine_step for i in range(n_fine + 1)]
    points.append(duration)
    points.sort()
    grid = [points[0]]
    for p in points[1:]:
        if p - grid[-1] > _TIME_TOL * max(1.0, abs(p)):
            grid.append(p)
        elif p == duration:
            grid[-1] = duration
    return grid


# ---------------------------------------------------------------------------------- runs
@dataclass
class Run:
    """One flight: a scenario with one law on one grid and plant."""

    scenario: Scenario
    law: str
    step: float | None
    """The fixed communication step [s]; None for a variable grid."""
    plant: str
    """``"fmu"`` or ``"python"``."""
    record: np.ndarray
    """The record (:data:`RECORD_DTYPE`), one row per communication point."""
    wall_time: float
    """Seconds spent in the stepping loop."""
    plant_interface: str = "cs"
    """The plant FMU's interface flown: ``"cs"`` or ``"me"`` (see :data:`PLANT_INTERFACES`)."""
    plant_description: str = ""
    controller_fmu: str = ""
    controller_guid: str = ""
    noise_seed: int | None = None
    companion: str | None = None
    controller_parameters: dict[str, ParamValue] = field(default_factory=dict)
    plant_parameters: dict[str, ParamValue] = field(default_factory=dict)
    fmu_log: list[str] = field(default_factory=list)
    """Log lines of status fmi2Warning or worse the FMUs sent during the run."""
    csv_path: Path | None = None
    engine: str = "fmpy"
    """The co-simulation engine that flew it (:mod:`hoverload.engines`)."""

    @property
    def duration(self) -> float:
        """Simulated time flown [s]."""
        rec = self.record
        return float(rec["time"][-1] + rec["step"][-1]) if rec.size else 0.0

    @property
    def shortened(self) -> bool:
        """Whether the run stopped before the end of its scenario."""
        return self.duration < self.scenario.duration - 1e-9 * max(1.0, self.scenario.duration)

    @property
    def steps_per_second(self) -> float:
        return self.record.size / self.wall_time if self.wall_time > 0 else float("inf")

    @property
    def step_label(self) -> str:
        return "variable" if self.step is None else f"{self.step * 1e3:g} ms"

    @property
    def name(self) -> str:
        """File-name stem: ``<scenario>_<law>[_<companion>]_<step>[_me]``."""
        step = "var" if self.step is None else f"{self.step * 1e3:g}ms"
        parts = [self.scenario.id, self.law] + ([self.companion] if self.companion else []) + [step]
        parts += ["me"] if self.plant_interface == "me" else []
        return "_".join(parts)

    def metadata(self) -> dict[str, Any]:
        """What the CSV does not hold, as JSON-ready data."""
        sc = self.scenario
        return {
            "scenario": sc.id,
            "description": sc.description,
            "law": self.law,
            "companion": self.companion,
            "step": self.step,
            "steps": int(self.record.size),
            "duration": self.duration,
            "shortened": self.shortened,
            "plant": self.plant,
            "plant_interface": self.plant_interface,
            "plant_description": self.plant_description,
            "controller_fmu": self.controller_fmu,
            "controller_guid": self.controller_guid,
            "controller_parameters": self.controller_parameters,
            "plant_parameters": self.plant_parameters,
            "noise": None
            if sc.noise is None
            else {"sigma_z": sc.noise.sigma_z, "sigma_vz": sc.noise.sigma_vz, "seed": self.noise_seed,
                  "generator": "numpy.random.default_rng(seed): n samples of z noise, then n of vz noise"},
            "engine": self.engine,
            "wall_time_s": self.wall_time,
            "steps_per_second": self.steps_per_second,
            "fmu_log": self.fmu_log,
            "fields": {n: meaning for n, meaning in RECORD_FIELDS},
        }


ProgressCallback = Callable[[int, int], None]
Watch = Callable[[np.ndarray], "str | None"]
"""``watch(rows)``: rows of the chunk just flown (columns as :data:`RECORD_FIELDS`); a message ends the run.
A watch may say what it can end a run for in a ``bounds`` attribute (:class:`WatchBounds`): an engine
may then skip calling it for a chunk with no such row (the native engine flags those rows in Rust)."""


@dataclass(frozen=True)
class WatchBounds:
    """A watch returns a message only for a chunk with a row that has a non-finite value in one of
    ``columns`` or |row[z]| > ``z_max`` (or a NaN there): the chunks an engine must show it."""

    columns: tuple[int, ...]
    """Record columns (:data:`RECORD_FIELDS` order) that must stay finite."""
    z: int
    """The record column whose magnitude is bounded."""
    z_max: float

    def native(self) -> tuple[list[int], int, float]:
        """As ``hoverload_engine.Flight.fly_watched`` takes them."""
        return list(self.columns), self.z, self.z_max


class Rig:
    """The controller and the plant of a flight: two :class:`~hoverload.components.Component` s.

    ``fly(..., rig=rig)`` reuses them (FMU instances through ``fmi2Reset``); without a rig, ``fly``
    opens one for the run and closes it after.  This is the ``fmpy`` engine's rig; the native one,
    :class:`hoverload.engines.native.NativeRig`, has the same interface (:mod:`hoverload.engines`).
    """

    engine = "fmpy"

    def __init__(
        self,
        plant: str = "python",
        controller_fmu: str | PathLike[str] = DEFAULT_CONTROLLER_FMU,
        plant_fmu: str | PathLike[str] | None = None,
        plant_interface: str = "cs",
    ) -> None:
        if plant not in PLANT_KINDS:
            raise ValueError(f"unknown plant {plant!r}; expected one of {', '.join(PLANT_KINDS)}")
        if plant_interface not in PLANT_INTERFACES:
            raise ValueError(f"unknown plant interface {plant_interface!r}; expected one of {', '.join(PLANT_INTERFACES)}")
        if plant_interface == "me" and plant != "fmu":
            raise ValueError("the Model Exchange interface is the plant FMU's: plant_interface='me' needs plant='fmu'")
        self.kind = plant
        self.plant_interface = plant_interface
        self.controller_fmu = str(controller_fmu)
        self.controller = ControllerFMU(controller_fmu, input_order=_CTRL_IN_ORDER)
        path = DEFAULT_PLANT_FMU if plant_fmu is None else plant_fmu
        try:
            if plant == "python":
                self.plant: Component = PythonPlant()
            elif plant_interface == "me":
                from .plant_me import PlantME

                self.plant = PlantME(path)
            else:
                self.plant = PlantFMU(path)
        except BaseException:
            self.controller.close()
            raise

    def start(self, rows: _Rows, plan: _Plan) -> None:
        """Initialise both components on the row (:func:`_start`)."""
        _start(self, rows, plan)

    def loop(self, rows: _Rows, plan: _Plan, progress: ProgressCallback | None, every: int, watch: Watch | None) -> int:
        """Fly every step (:func:`_loop`)."""
        return _loop(self, rows, plan, progress, every, watch)

    def close(self) -> None:
        try:
            self.controller.close()
        finally:
            self.plant.close()

    def __enter__(self) -> Rig:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class _Plan:
    """What one flight needs before the loop: grid, parameters, reference and noise per step.

    ``arrays`` holds ``ts``, ``hs``, ``z_ref``, ``nz``, ``nv`` as float64 arrays (what the native engine
    takes); the attributes of the same names are those values as Python lists (fast to index in the
    fmpy engine's loop), made on first use only: a campaign on the native engine never pays for them."""

    fixed_step: float | None
    cparams: dict[str, ParamValue]
    pparams: dict[str, ParamValue]
    label: str
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.arrays["hs"])

    @cached_property
    def ts(self) -> list[float]:
        return self.arrays["ts"].tolist()  # type: ignore[no-any-return]

    @cached_property
    def hs(self) -> list[float]:
        return self.arrays["hs"].tolist()  # type: ignore[no-any-return]

    @cached_property
    def z_ref(self) -> list[float]:
        return self.arrays["z_ref"].tolist()  # type: ignore[no-any-return]

    @cached_property
    def nz(self) -> list[float]:
        return self.arrays["nz"].tolist()  # type: ignore[no-any-return]

    @cached_property
    def nv(self) -> list[float]:
        return self.arrays["nv"].tolist()  # type: ignore[no-any-return]


def _grid(scenario: Scenario, step: float, grid: Sequence[float] | None, duration: float | None) -> tuple[np.ndarray, np.ndarray, float | None]:
    """The communication points and steps as float64 arrays, and the fixed step (None for ``grid``)."""
    if grid is None:
        ts = _fixed_grid_array(scenario.duration if duration is None else float(duration), step)
        return ts, np.full(len(ts) - 1, step), step
    tl = [float(t) for t in grid]
    if len(tl) < 2 or tl[0] != 0.0 or any(b <= a for a, b in zip(tl[:-1], tl[1:])):
        raise ValueError("grid must start at 0 and increase strictly")
    return np.asarray(tl, dtype=np.float64), np.asarray([b - a for a, b in zip(tl[:-1], tl[1:])], dtype=np.float64), None


def _plan(scenario: Scenario, lname: str, step: float, grid: Sequence[float] | None, duration: float | None,
          controller_parameters: Mapping[str, ParamValue] | None, plant_parameters: Mapping[str, ParamValue] | None,
          companion: str | None) -> _Plan:
    ts_a, hs_a, fixed_step = _grid(scenario, step, grid, duration)
    n = len(hs_a)
    cparams: dict[str, ParamValue] = dict(scenario.controller_parameters(lname))
    cparams.update(controller_parameters or {})
    law_param = cparams["law"]
    cparams["law"] = law_value(law_param if isinstance(law_param, str) else int(law_param))
    pparams: dict[str, ParamValue] = dict(scenario.plant)
    pparams.update(plant_parameters or {})
    # Reference and measurement noise, per step.
    changes = np.asarray([float(t) for t, _ in scenario.z_ref_steps])
    values = np.asarray([float(z) for _, z in scenario.z_ref_steps])
    idx = np.searchsorted(changes - _TIME_TOL * np.maximum(1.0, np.abs(changes)), ts_a[:-1], side="right") - 1
    z_ref_a = values[np.clip(idx, 0, len(values) - 1)]
    noise = scenario.noise
    if noise is not None:
        rng = np.random.default_rng(noise.seed)
        nz_a = rng.normal(0.0, noise.sigma_z, n)
        nv_a = rng.normal(0.0, noise.sigma_vz, n)
    else:
        nz_a = nv_a = np.zeros(n)
    label = f"{scenario.id}/{lname}{'/' + companion if companion else ''}/" + (
        "variable step" if fixed_step is None else f"{fixed_step * 1e3:g} ms")
    arrays = {"ts": ts_a, "hs": hs_a, "z_ref": z_ref_a, "nz": nz_a, "nv": nv_a}
    return _Plan(fixed_step, cparams, pparams, label, arrays)


class _Rows:
    """The row buffer both components are connected to, and the record's rows (one copy per step).

    :meth:`of` keeps one per rig and hands it to the rig's next flight (``buf`` its first ``n`` rows):
    a campaign worker then writes its runs into the same memory instead of mapping and faulting in a
    new record buffer (8 MB at 1 ms) for each run.  A record or a column taken out of it is a copy."""

    def __init__(self, n: int) -> None:
        width = len(RECORD_FIELDS)
        self.row = row = (ctypes.c_double * width)()
        self.plant_out = (ctypes.c_double * len(PLANT_OUTPUTS)).from_buffer(row, 8 * _PLANT_OUT_AT)
        self.ctrl_in = (ctypes.c_double * len(_CTRL_IN_ORDER)).from_buffer(row, 8 * _CTRL_IN_AT)
        self.ctrl_out = (ctypes.c_double * 6).from_buffer(row, 8 * _CTRL_OUT_AT)
        self.thrust = (ctypes.c_double * 1).from_buffer(row, 8 * _COL["thrust"])
        self._all = np.empty((n, width), dtype=np.float64)
        self.buf = self._all
        self.stride = 8 * width

    @classmethod
    def of(cls, rig: Any, n: int) -> _Rows:
        """The rows of ``rig``'s next flight of ``n`` steps (its kept buffer when large enough)."""
        rows: _Rows | None = getattr(rig, "_rows", None)
        if rows is None or rows._all.shape[0] < n:
            rows = cls(n)
            rig._rows = rows
        rows.buf = rows._all[:n]
        return rows

    def record(self, ts: Sequence[float] | np.ndarray, hs: Sequence[float] | np.ndarray, k: int) -> np.ndarray:
        """The first ``k`` rows as a :data:`RECORD_DTYPE` record (time and step columns filled here;
        ``saturated`` is ``value != 0.0``, numpy's cast of a float to bool)."""
        buf = self.buf[:k]
        buf[:, _COL["time"]] = ts[:k]
        buf[:, _COL["step"]] = hs[:k]
        return buf.view(_ROW_DTYPE).reshape(k).astype(RECORD_DTYPE)  # one pass over the rows


def _start(rig: Rig, rows: _Rows, plan: _Plan) -> None:
    """Connect both components to the row and initialise them, controller first."""
    row, pp = rows.row, plan.pparams
    row[_COL["phi"]] = float(pp.get("phi_start", 0.0))
    row[_COL["theta"]] = float(pp.get("theta_start", 0.0))
    row[_COL["z_meas"]] = float(pp.get("z_start", 0.0)) + plan.nz[0]
    row[_COL["vz_meas"]] = float(pp.get("vz_start", 0.0)) + plan.nv[0]
    row[_COL["z_ref"]] = plan.z_ref[0]
    rig.controller.connect(rows.ctrl_in, rows.ctrl_out)
    rig.plant.connect(rows.thrust, rows.plant_out)
    t_end = plan.ts[-1]
    rig.controller.start(plan.cparams, 0.0, t_end)
    rig.plant.start(pp, 0.0, t_end)


def _loop(rig: Rig, rows: _Rows, plan: _Plan, progress: ProgressCallback | None, every: int, watch: Watch | None) -> int:
    """Fly every step; return the number of rows recorded (fewer when ``watch`` stopped the run)."""
    ctrl_step, plant_step = rig.controller.stepper(), rig.plant.stepper()
    row, ts, hs, z_ref, nz, nv, n = rows.row, plan.ts, plan.hs, plan.z_ref, plan.nz, plan.nv, plan.n
    buf_bytes, row_bytes, stride = memoryview(rows.buf).cast("B"), memoryview(row).cast("B"), rows.stride
    i_z, i_vz, i_zm, i_vzm, i_zref = _COL["z"], _COL["vz"], _COL["z_meas"], _COL["vz_meas"], _COL["z_ref"]
    k = 0
    try:
        for k0 in range(0, n, every):
            for k in range(k0, min(n, k0 + every)):
                row[i_zm] = row[i_z] + nz[k]
                row[i_vzm] = row[i_vz] + nv[k]
                row[i_zref] = z_ref[k]
                ctrl_step(ts[k], hs[k], ts[k + 1])
                buf_bytes[k * stride : (k + 1) * stride] = row_bytes
                plant_step(ts[k], hs[k], ts[k + 1])
            if watch is not None:
                chunk = rows.buf[k0 : k + 1]
                chunk[:, _COL["time"]] = ts[k0 : k + 1]
                chunk[:, _COL["step"]] = hs[k0 : k + 1]
                if (reason := watch(chunk)) is not None:
                    raise RunStopped(f"{plan.label} stopped at tc = {ts[k]:.9g} s: {reason}")
            if progress is not None:
                progress(min(n, k0 + every), n)
    except StepFailure as failure:
        where = f"step {k} of {n} (tc = {ts[k]:.9g} s, h = {hs[k]:.9g} s) of {plan.label}"
        error = failure.component.error(failure.call, failure.status, where, failure.detail)
        error.steps_flown = k  # type: ignore[attr-defined]
        raise error from None
    except RunStopped as stopped:
        stopped.steps_flown = k + 1  # type: ignore[attr-defined]
        raise
    finally:
        buf_bytes.release()
        row_bytes.release()
    return n


def fly(
    scenario: Scenario,
    law: str | int,
    *,
    step: float = 1e-3,
    grid: Sequence[float] | None = None,
    duration: float | None = None,
    plant: str = "python",
    controller_fmu: str | PathLike[str] = DEFAULT_CONTROLLER_FMU,
    plant_fmu: str | PathLike[str] | None = None,
    controller_parameters: Mapping[str, ParamValue] | None = None,
    plant_parameters: Mapping[str, ParamValue] | None = None,
    companion: str | None = None,
    progress: ProgressCallback | None = None,
    progress_every: int = 2000,
    rig: Any = None,
    watch: Watch | None = None,
    engine: str = "fmpy",
    plant_interface: str = "cs",
) -> Run:
    """Fly ``scenario`` with one law; see the module docstring.

    ``grid`` (increasing communication points from 0) replaces ``step``; ``duration`` (default the
    scenario's) must then be its last point, or be a whole number of ``step``.  The overrides
    replace the scenario's parameters.  ``progress(done, total)`` and ``watch(rows)`` are called
    every ``progress_every`` steps.  ``rig``: reuse these components (``plant``, ``controller_fmu``,
    ``plant_fmu`` and ``plant_interface`` are then the rig's, and so is the engine).  ``engine``:
    ``"fmpy"`` (the reference, default) or ``"native"`` (:mod:`hoverload.engines`; the same record
    bit for bit).  ``plant_interface``: ``"cs"`` or ``"me"`` (fmpy engine only).
    A failed or stopped run raises a
    :class:`SimulationError` whose ``record`` holds the rows flown and ``time`` the failing step.
    """
    lname = law_name(law)
    plan = _plan(scenario, lname, step, grid, duration, controller_parameters, plant_parameters, companion)
    own = rig is None
    if rig is None:
        from .engines import open_rig

        rig = open_rig(engine, plant, controller_fmu, plant_fmu, plant_interface)
    rows = _Rows(plan.n) if own else _Rows.of(rig, plan.n)
    try:
        rig.start(rows, plan)
        t0 = perf_counter()
        rig.loop(rows, plan, progress, progress_every, watch)
        wall = perf_counter() - t0
        fmu_log = [f"controller: {line}" for line in rig.controller.log_lines(min_status=1)]
        fmu_log += [f"plant: {line}" for line in rig.plant.log_lines(min_status=1)]
    except SimulationError as error:
        _flown_before(error, rows, plan)
        raise
    finally:
        if own:
            rig.close()
    return Run(
        scenario=scenario, law=lname, step=plan.fixed_step, plant=rig.kind, plant_interface=getattr(rig, "plant_interface", "cs"),
        record=rows.record(plan.arrays["ts"], plan.arrays["hs"], plan.n),
        wall_time=wall, plant_description=rig.plant.describe(), controller_fmu=rig.controller_fmu,
        controller_guid=rig.controller.guid, noise_seed=None if scenario.noise is None else scenario.noise.seed,
        companion=companion, controller_parameters=plan.cparams, plant_parameters=plan.pparams, fmu_log=fmu_log,
        engine=rig.engine,
    )


def _flown_before(error: SimulationError, rows: _Rows, plan: _Plan) -> None:
    """Attach to a failed or stopped run's error the rows flown (``record``) and its step's time (``time``)."""
    k = getattr(error, "steps_flown", 0)
    error.record = rows.record(plan.arrays["ts"], plan.arrays["hs"], k)  # type: ignore[attr-defined]
    error.time = float(plan.arrays["ts"][min(k, plan.n - 1)])  # type: ignore[attr-defined]


def fly_columns(scenario: Scenario, law: str | int, names: Sequence[str], *, rig: Any, step: float = 1e-3,
                progress_every: int = 2000, watch: Watch | None = None) -> tuple[dict[str, np.ndarray], int]:
    """:func:`fly` on a reused ``rig`` that returns only the record columns ``names`` (contiguous copies,
    float64; ``time`` from the grid) and the number of steps, and makes no record: what a campaign run
    needs for its metrics.  The values are the record's; a failed or stopped run raises as :func:`fly`
    does, its ``record`` attached."""
    unknown = [n for n in names if n not in _COL]
    if unknown:
        raise ValueError(f"fly_columns: no record column {', '.join(map(repr, unknown))}")
    plan = _plan(scenario, law_name(law), step, None, None, None, None, None)
    rows = _Rows.of(rig, plan.n)
    try:
        rig.start(rows, plan)
        rig.loop(rows, plan, None, progress_every, watch)
    except SimulationError as error:
        _flown_before(error, rows, plan)
        raise
    n = plan.n
    columns = {name: plan.arrays["ts"][:n].copy() if name == "time" else rows.buf[:, _COL[name]].copy()
               for name in names}
    return columns, n


def run_closed_loop(
    fmu_path: str | PathLike[str],
    scenario: Scenario,
    law: str | int,
    step: float = 1e-3,
    duration: float | None = None,
    controller_parameters: Mapping[str, ParamValue] | None = None,
    plant_parameters: Mapping[str, Any] | None = None,
    plant: str = "python",
    plant_fmu: str | PathLike[str] | None = None,
) -> np.ndarray:
    """Fly ``scenario`` with one law; return the record (:data:`RECORD_DTYPE`), one row per step.

    ``duration`` (default the scenario's) must be a whole number of steps ``step``.
    ``controller_parameters`` and ``plant_parameters`` override the scenario's.
    """
    return fly(
        scenario,
        law,
        step=step,
        duration=duration,
        plant=plant,
        controller_fmu=fmu_path,
        plant_fmu=plant_fmu,
        controller_parameters=controller_parameters,
        plant_parameters=plant_parameters,
    ).record


def write_run(run: Run, out_dir: str | PathLike[str]) -> Path:
    """Write ``<name>.csv`` (the record, every ``scenario.csv_stride``-th row) and ``<name>.json``
    (:meth:`Run.metadata`); return the CSV."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / f"{run.name}.csv"
    stride = max(1, run.scenario.csv_stride)
    write_csv(csv, run.record[::stride])
    meta = run.metadata()
    meta["csv"] = csv.name
    meta["csv_stride"] = stride
    (out / f"{run.name}.json").write_text(json.dumps(meta, indent=2, default=str) + "\n", encoding="utf-8")
    run.csv_path = csv
    return csv
