"""Gauss-Seidel co-simulation master: the ``AltitudeController`` FMU against a plant.

The plant is either the ``QuadrotorPlant`` FMU (``plant="fmu"``, driven through
``fmpy.fmi2.FMU2Slave`` like the controller) or the pure-Python plant of :mod:`hoverload.plant`
(``plant="python"``, behind :class:`PythonPlant`, which offers the FMU's inputs and outputs).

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

Both FMUs are instantiated once per run.  Per step the master makes four calls on the controller
and three on the plant FMU, through the ctypes functions fmpy loaded (status checked here, no
Python wrapper), on value-reference and value arrays allocated once.  The value arrays are views
into one row buffer laid out as the record: the plant writes its outputs straight into the row, the
controller reads ``phi``/``theta`` from the same memory (its input array overlaps the plant's output
array there) and writes its outputs into the row, and the row is copied into the record once per
step.  Any status above fmi2Warning ends the run with an :class:`FMIError` that names the step, the
call and quotes the FMU's log (captured through fmpy's logger callback).
"""

from __future__ import annotations

import ctypes
import json
import math
import time as _time
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from .fmi import FMIError, FMUInstance, FMUInterfaceError, ParamValue, SimulationError
from .plant import PlantParameters, PlantStepError, QuadrotorPlant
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
    "ControllerFMU",
    "PlantFMU",
    "PythonPlant",
    "FMIError",
    "FMUInterfaceError",
    "SimulationError",
    "Run",
    "fixed_grid",
    "refined_grid",
    "fly",
    "run_closed_loop",
    "run_scenario",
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

CONTROLLER_INPUTS: tuple[str, ...] = ("z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta")
"""Real inputs of the controller FMU, in the order :meth:`ControllerFMU.set_inputs` takes them."""
CONTROLLER_REAL_OUTPUTS: tuple[str, ...] = ("thrust", "m_hat", "d_hat", "s", "e")
"""Real outputs of the controller FMU, in the order :meth:`ControllerFMU.outputs` returns them."""
CONTROLLER_BOOLEAN_OUTPUTS: tuple[str, ...] = ("saturated",)
"""Boolean outputs of the controller FMU."""
PLANT_INPUTS: tuple[str, ...] = ("thrust", "tau_x", "tau_y", "tau_z", "d_ext")
"""Real inputs of the plant (SPEC section 3)."""
PLANT_OUTPUTS: tuple[str, ...] = ("z", "vz", "az", "mass", "d", "phi", "theta")
"""Plant outputs the master reads each step, in row order (SPEC section 3 names)."""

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
_CTRL_OUT_AT = _COL["thrust"]  # controller real outputs occupy row[14:19]
_CTRL_IN_ORDER = ("phi", "theta", "z", "vz", "z_ref", "vz_ref", "az_ref")
assert tuple(n for n, _ in RECORD_FIELDS[_PLANT_OUT_AT : _PLANT_OUT_AT + 7]) == PLANT_OUTPUTS
assert _CTRL_IN_AT == _PLANT_OUT_AT + PLANT_OUTPUTS.index("phi")
assert tuple(n for n, _ in RECORD_FIELDS[_CTRL_OUT_AT : _CTRL_OUT_AT + 5]) == CONTROLLER_REAL_OUTPUTS

_TIME_TOL = 1e-9


class _StepFailure(Exception):
    """A per-step FMI call failed; the loop turns it into an :class:`FMIError` with the step."""

    def __init__(self, instance: Any, call: str, status: int, detail: str = "") -> None:
        super().__init__(call)
        self.instance = instance
        self.call = call
        self.status = status
        self.detail = detail


# ---------------------------------------------------------------------------------- controller
class ControllerFMU(FMUInstance):
    """One instance of the ``AltitudeController`` FMU, driven by name.

    Use as a context manager, or call :meth:`close`::

        with ControllerFMU(path) as ctrl:
            ctrl.initialize({"law": 1}, inputs=(0, 0, 5, 0, 0, 0, 0))
            ctrl.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
            ctrl.do_step(tc, h)
            thrust, m_hat, d_hat, s, e, saturated = ctrl.outputs()
    """

    model_identifier = "AltitudeController"

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str = "controller") -> None:
        if not Path(fmu_path).is_file():
            raise FileNotFoundError(f"controller FMU not found: {fmu_path}")
        super().__init__(fmu_path, instance_name)
        try:
            self._in_vr = self.value_references(CONTROLLER_INPUTS)
            self._out_vr = self.value_references(CONTROLLER_REAL_OUTPUTS)
            self._bool_vr = self.value_references(CONTROLLER_BOOLEAN_OUTPUTS)
        except FMUInterfaceError:
            self.close()
            raise
        self._in_val = (ctypes.c_double * len(CONTROLLER_INPUTS))()
        self._out_val = (ctypes.c_double * len(CONTROLLER_REAL_OUTPUTS))()
        self._bool_val = (ctypes.c_int * len(CONTROLLER_BOOLEAN_OUTPUTS))()

    def initialize(
        self,
        parameters: Mapping[str, ParamValue] | None = None,
        inputs: Sequence[float] | None = None,
        start_time: float = 0.0,
        stop_time: float | None = None,
    ) -> None:
        """Instantiate, set up, and initialize with ``parameters`` and initial ``inputs``.

        ``inputs`` are the seven :data:`CONTROLLER_INPUTS` in order (default all 0).  Parameters
        are set by name while in initialization mode (fixed and tunable ones alike); enumeration
        parameters accept their item name (``"stsmc"``) or value (``2``).
        """
        self.instantiate(start_time, stop_time)
        self.set_parameters(parameters or {})
        if inputs is not None:
            self.set_inputs(*inputs)
        self.exit_initialization()

    def set_parameter(self, name: str, value: ParamValue) -> None:
        """Set one parameter by its FMI name, with the FMI type of its declaration."""
        self.set_variable(name, value, ("parameter",))

    def set_inputs(
        self, z: float, vz: float, z_ref: float, vz_ref: float, az_ref: float, phi: float, theta: float
    ) -> None:
        """Set the seven real inputs (one ``fmi2SetReal`` call on preallocated arrays)."""
        val = self._in_val
        val[0], val[1], val[2], val[3], val[4], val[5], val[6] = z, vz, z_ref, vz_ref, az_ref, phi, theta
        status = self.raw("fmi2SetReal")(self.fmu.component, self._in_vr, len(val), val)
        if status > 1:
            raise self.error("fmi2SetReal", status, "setting the inputs")

    def do_step(self, tc: float, h: float) -> None:
        """``fmi2DoStep(tc, h)``: sample at ``tc``, then advance the estimators to ``tc + h``."""
        status = self.raw("fmi2DoStep")(self.fmu.component, tc, h, 1)
        if status > 1:
            raise self.error("fmi2DoStep", status, f"doStep(tc={tc!r}, h={h!r})")

    def outputs(self) -> tuple[float, float, float, float, float, bool]:
        """``(thrust, m_hat, d_hat, s, e, saturated)`` as the FMU holds them now."""
        c = self.fmu.component
        status = self.raw("fmi2GetReal")(c, self._out_vr, len(self._out_val), self._out_val)
        if status > 1:
            raise self.error("fmi2GetReal", status, "reading the outputs")
        status = self.raw("fmi2GetBoolean")(c, self._bool_vr, len(self._bool_val), self._bool_val)
        if status > 1:
            raise self.error("fmi2GetBoolean", status, "reading the outputs")
        o = self._out_val
        return o[0], o[1], o[2], o[3], o[4], bool(self._bool_val[0])

    def __enter__(self) -> ControllerFMU:
        return self


# ---------------------------------------------------------------------------------- plants
class PlantFMU(FMUInstance):
    """One instance of the ``QuadrotorPlant`` FMU (SPEC section 3) as the master's plant."""

    model_identifier = "QuadrotorPlant"
    kind = "fmu"

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str = "plant") -> None:
        if not Path(fmu_path).is_file():
            raise FileNotFoundError(f"plant FMU not found: {fmu_path}")
        super().__init__(fmu_path, instance_name)
        try:
            self._in_vr = self.value_references(PLANT_INPUTS)
            self._out_vr = self.value_references(PLANT_OUTPUTS)
        except FMUInterfaceError:
            self.close()
            raise
        self._thrust_vr = (ctypes.c_uint * 1)(self._in_vr[0])
        self._thrust = (ctypes.c_double * 1)()
        self._out: ctypes.Array[ctypes.c_double] = (ctypes.c_double * len(PLANT_OUTPUTS))()

    def initialize(
        self,
        parameters: Mapping[str, ParamValue],
        thrust: float,
        out: ctypes.Array[ctypes.c_double],
        start_time: float = 0.0,
        stop_time: float | None = None,
    ) -> None:
        """Instantiate and initialise; ``out`` receives the :data:`PLANT_OUTPUTS` from now on."""
        self._out = out
        self.instantiate(start_time, stop_time)
        unknown = [n for n in parameters if n not in self.variables]
        if unknown:
            raise FMUInterfaceError(f"{self.path.name} has no parameter(s) {', '.join(unknown)} (SPEC section 3)")
        self.set_parameters(parameters)
        inputs = (ctypes.c_double * len(PLANT_INPUTS))(float(thrust), 0.0, 0.0, 0.0, 0.0)
        c = self.fmu.component
        status = self.raw("fmi2SetReal")(c, self._in_vr, len(inputs), inputs)
        if status > 1:
            raise self.error("fmi2SetReal", status, "initialization, setting the inputs")
        self.exit_initialization()
        status = self.raw("fmi2GetReal")(c, self._out_vr, len(out), out)
        if status > 1:
            raise self.error("fmi2GetReal", status, "after initialization, reading the outputs")
        self._set = self.raw("fmi2SetReal")
        self._step = self.raw("fmi2DoStep")
        self._get = self.raw("fmi2GetReal")
        self._c = c

    def advance(self, tc: float, h: float, t_next: float, thrust: float) -> None:
        """Hold ``thrust`` over ``[tc, tc + h]``; the outputs at ``tc + h`` land in ``out``."""
        self._thrust[0] = thrust
        status = self._set(self._c, self._thrust_vr, 1, self._thrust)
        if status > 1:
            raise _StepFailure(self, "fmi2SetReal", status)
        status = self._step(self._c, tc, h, 1)
        if status > 1:
            raise _StepFailure(self, "fmi2DoStep", status)
        status = self._get(self._c, self._out_vr, 7, self._out)
        if status > 1:
            raise _StepFailure(self, "fmi2GetReal", status)

    def stepper(self) -> Callable[[float, float, float, float], None]:
        """:meth:`advance` as a closure over the ctypes functions and arrays (the same three calls
        on the same arrays), which the master calls once per step: no attribute look-ups."""
        c, set_, step_, get_ = self._c, self._set, self._step, self._get
        thrust_vr, thrust_in, out_vr, out = self._thrust_vr, self._thrust, self._out_vr, self._out

        def advance(tc: float, h: float, t_next: float, thrust: float) -> None:
            thrust_in[0] = thrust
            if (status := set_(c, thrust_vr, 1, thrust_in)) > 1:
                raise _StepFailure(self, "fmi2SetReal", status)
            if (status := step_(c, tc, h, 1)) > 1:
                raise _StepFailure(self, "fmi2DoStep", status)
            if (status := get_(c, out_vr, 7, out)) > 1:
                raise _StepFailure(self, "fmi2GetReal", status)

        return advance

    def describe(self) -> str:
        return f"QuadrotorPlant FMU {self.path} (GUID {self.model_description.guid})"

    def __enter__(self) -> PlantFMU:
        return self


class PythonPlant:
    """The pure-Python plant of :mod:`hoverload.plant` behind the plant FMU's interface.

    Parameters are those of SPEC section 3 (:class:`~hoverload.plant.PlantParameters`; unknown
    names are refused).  The plant is created at initialisation with the initial thrust input, as
    the FMU takes it when it leaves initialization mode.  Outputs as the FMU's
    (:data:`PLANT_OUTPUTS`): ``az`` is z'' at the communication point with the thrust acting there
    and the held inputs, 0 while resting on the ground (decided at vz = 0, as the plant does).
    ``tau_x = tau_y = tau_z = d_ext = 0``: the altitude master applies no torque.
    """

    kind = "python"

    def __init__(self, parameters: Mapping[str, ParamValue] | None = None) -> None:
        self.parameters = PlantParameters.from_mapping(dict(parameters or {}))
        self.plant: QuadrotorPlant | None = None
        self._ground = bool(self.parameters.ground)
        self._out: Any = [0.0] * len(PLANT_OUTPUTS)

    def initialize(
        self,
        parameters: Mapping[str, ParamValue] | None,
        thrust: float,
        out: Any,
        start_time: float = 0.0,
        stop_time: float | None = None,
    ) -> None:
        """Create the plant with the initial thrust; ``out`` receives the outputs from now on."""
        if parameters is not None:
            self.parameters = PlantParameters.from_mapping(dict(parameters))
        self._out = out
        self.plant = QuadrotorPlant(self.parameters, thrust=float(thrust), start_time=start_time)
        self._write_outputs()

    def advance(self, tc: float, h: float, t_next: float, thrust: float) -> None:
        """Hold ``thrust`` over ``[tc, t_next]``; the outputs at ``t_next`` land in ``out``."""
        self.plant.advance(tc, t_next, thrust)  # type: ignore[union-attr]
        self._write_outputs()

    def _write_outputs(self) -> None:
        plant = self.plant
        assert plant is not None
        t = plant.t
        out = self._out
        z, vz = plant.z, plant.vz
        mass = plant.mass(t)
        acting = plant.thrust_actual
        if self._ground and z <= 0.0 and vz <= 0.0 and plant.acceleration(t, 0.0, acting, mass) <= 0.0:
            az = 0.0
        else:
            az = plant.acceleration(t, vz, acting, mass)
        out[0] = z
        out[1] = vz
        out[2] = az
        out[3] = mass
        out[4] = plant.disturbance(t)
        out[5] = plant.phi
        out[6] = plant.theta

    def stepper(self) -> Callable[[float, float, float, float], None]:
        """What the master calls per step: :meth:`advance`."""
        return self.advance

    def describe(self) -> str:
        return "pure-Python plant (hoverload.plant, RK4)"

    def log_lines(self, min_status: int = 0) -> list[str]:
        return []

    def close(self) -> None:
        pass

    def __enter__(self) -> PythonPlant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ---------------------------------------------------------------------------------- grids
def fixed_grid(duration: float, step: float) -> list[float]:
    """Communication points ``k*step`` for ``k = 0..n``; ``duration`` must be ``n`` whole steps."""
    if not step > 0.0 or not math.isfinite(step):
        raise ValueError("the communication step must be > 0")
    n = int(round(duration / step))
    if n < 1 or abs(n * step - duration) > _TIME_TOL * max(1.0, duration):
        raise ValueError(f"duration {duration} is not a whole number of steps of {step}")
    return [k * step for k in range(n + 1)]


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
        """File-name stem: ``<scenario>_<law>[_<companion>]_<step>``."""
        step = "var" if self.step is None else f"{self.step * 1e3:g}ms"
        parts = [self.scenario.id, self.law] + ([self.companion] if self.companion else []) + [step]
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
            "plant_description": self.plant_description,
            "controller_fmu": self.controller_fmu,
            "controller_guid": self.controller_guid,
            "controller_parameters": self.controller_parameters,
            "plant_parameters": self.plant_parameters,
            "noise": None
            if sc.noise is None
            else {"sigma_z": sc.noise.sigma_z, "sigma_vz": sc.noise.sigma_vz, "seed": self.noise_seed,
                  "generator": "numpy.random.default_rng(seed): n samples of z noise, then n of vz noise"},
            "wall_time_s": self.wall_time,
            "steps_per_second": self.steps_per_second,
            "fmu_log": self.fmu_log,
            "fields": {n: meaning for n, meaning in RECORD_FIELDS},
        }


ProgressCallback = Callable[[int, int], None]


def make_plant(kind: str, parameters: Mapping[str, ParamValue], plant_fmu: str | PathLike[str] | None = None) -> PlantFMU | PythonPlant:
    """The plant of that kind (``"fmu"`` or ``"python"``)."""
    if kind == "python":
        return PythonPlant(parameters)
    if kind == "fmu":
        return PlantFMU(DEFAULT_PLANT_FMU if plant_fmu is None else plant_fmu)
    raise ValueError(f"unknown plant {kind!r}; expected one of {', '.join(PLANT_KINDS)}")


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
) -> Run:
    """Fly ``scenario`` with one law; see the module docstring.

    ``grid`` (increasing communication points from 0) replaces ``step``; ``duration`` (default the
    scenario's) must then be its last point, or be a whole number of ``step``.  The overrides
    replace the scenario's parameters.  ``progress(done, total)`` is called every
    ``progress_every`` steps.
    """
    lname = law_name(law)
    total = scenario.duration if duration is None else float(duration)
    if grid is None:
        ts = fixed_grid(total, step)
        hs = [step] * (len(ts) - 1)
        fixed_step: float | None = step
    else:
        ts = [float(t) for t in grid]
        if len(ts) < 2 or ts[0] != 0.0 or any(b <= a for a, b in zip(ts[:-1], ts[1:])):
            raise ValueError("grid must start at 0 and increase strictly")
        hs = [b - a for a, b in zip(ts[:-1], ts[1:])]
        fixed_step = None
    n = len(ts) - 1

    cparams: dict[str, ParamValue] = dict(scenario.controller_parameters(lname))
    cparams.update(controller_parameters or {})
    law_param = cparams["law"]
    cparams["law"] = law_value(law_param if isinstance(law_param, str) else int(law_param))
    pparams: dict[str, ParamValue] = dict(scenario.plant)
    pparams.update(plant_parameters or {})

    # Reference and measurement noise, per step, as Python floats (fast to index).
    changes = [float(t) for t, _ in scenario.z_ref_steps]
    values = [float(z) for _, z in scenario.z_ref_steps]
    idx = np.searchsorted(np.asarray(changes) - _TIME_TOL * np.maximum(1.0, np.abs(changes)), np.asarray(ts[:-1]), side="right") - 1
    z_ref = np.asarray(values)[np.clip(idx, 0, len(values) - 1)].tolist()
    noise = scenario.noise
    if noise is not None:
        rng = np.random.default_rng(noise.seed)
        nz = rng.normal(0.0, noise.sigma_z, n).tolist()
        nv = rng.normal(0.0, noise.sigma_vz, n).tolist()
    else:
        nz = nv = [0.0] * n

    width = len(RECORD_FIELDS)
    row = (ctypes.c_double * width)()
    plant_out = (ctypes.c_double * len(PLANT_OUTPUTS)).from_buffer(row, 8 * _PLANT_OUT_AT)
    ctrl_in = (ctypes.c_double * len(_CTRL_IN_ORDER)).from_buffer(row, 8 * _CTRL_IN_AT)
    ctrl_out = (ctypes.c_double * len(CONTROLLER_REAL_OUTPUTS)).from_buffer(row, 8 * _CTRL_OUT_AT)
    sat = (ctypes.c_int * 1)()
    buf = np.empty((n, width), dtype=np.float64)
    # Each step's row goes into the record with one byte-slice copy (cheaper per call than numpy's
    # buf[k] = row); the time and step columns, which no FMU reads, are filled after the loop.
    buf_bytes = memoryview(buf).cast("B")
    row_bytes = memoryview(row).cast("B")
    stride = 8 * width
    i_time, i_step, i_z, i_vz = _COL["time"], _COL["step"], _COL["z"], _COL["vz"]
    i_zm, i_vzm, i_zref, i_sat, i_thrust = _COL["z_meas"], _COL["vz_meas"], _COL["z_ref"], _COL["saturated"], _COL["thrust"]

    label = f"{scenario.id}/{lname}{'/' + companion if companion else ''}/" + (
        "variable step" if fixed_step is None else f"{fixed_step * 1e3:g} ms"
    )
    t_end = ts[-1]
    with ControllerFMU(controller_fmu) as ctrl, make_plant(plant, pparams, plant_fmu) as pl:
        # ---- initialisation, controller first (see the module docstring)
        row[_COL["phi"]] = float(pparams.get("phi_start", 0.0))
        row[_COL["theta"]] = float(pparams.get("theta_start", 0.0))
        row[i_zm] = float(pparams.get("z_start", 0.0)) + nz[0]
        row[i_vzm] = float(pparams.get("vz_start", 0.0)) + nv[0]
        row[i_zref] = z_ref[0]
        ctrl.instantiate(0.0, t_end)
        ctrl.set_parameters(cparams)
        cvr_in = ctrl.value_references(_CTRL_IN_ORDER)
        cvr_out = ctrl.value_references(CONTROLLER_REAL_OUTPUTS)
        cvr_sat = ctrl.value_references(CONTROLLER_BOOLEAN_OUTPUTS)
        cc = ctrl.fmu.component
        c_set, c_step = ctrl.raw("fmi2SetReal"), ctrl.raw("fmi2DoStep")
        c_get, c_getb = ctrl.raw("fmi2GetReal"), ctrl.raw("fmi2GetBoolean")
        if (status := c_set(cc, cvr_in, 7, ctrl_in)) > 1:
            raise ctrl.error("fmi2SetReal", status, f"initialization of {label}, setting the inputs")
        ctrl.exit_initialization()
        if (status := c_get(cc, cvr_out, 5, ctrl_out)) > 1:
            raise ctrl.error("fmi2GetReal", status, f"after initialization of {label}")
        if isinstance(pl, PlantFMU):
            pl.initialize(pparams, row[i_thrust], plant_out, 0.0, t_end)
        else:
            pl.initialize(None, row[i_thrust], plant_out)
        advance = pl.stepper()

        # ---- the loop
        k = 0
        t0 = _time.perf_counter()
        try:
            for k0 in range(0, n, progress_every):
                for k in range(k0, min(n, k0 + progress_every)):
                    tc = ts[k]
                    h = hs[k]
                    row[i_zm] = row[i_z] + nz[k]
                    row[i_vzm] = row[i_vz] + nv[k]
                    row[i_zref] = z_ref[k]
                    if (status := c_set(cc, cvr_in, 7, ctrl_in)) > 1:
                        raise _StepFailure(ctrl, "fmi2SetReal", status)
                    if (status := c_step(cc, tc, h, 1)) > 1:
                        raise _StepFailure(ctrl, "fmi2DoStep", status)
                    if (status := c_get(cc, cvr_out, 5, ctrl_out)) > 1:
                        raise _StepFailure(ctrl, "fmi2GetReal", status)
                    if (status := c_getb(cc, cvr_sat, 1, sat)) > 1:
                        raise _StepFailure(ctrl, "fmi2GetBoolean", status)
                    row[i_sat] = sat[0]
                    o = k * stride
                    buf_bytes[o : o + stride] = row_bytes
                    advance(tc, h, ts[k + 1], row[i_thrust])
                if progress is not None:
                    progress(min(n, k0 + progress_every), n)
        except _StepFailure as failure:
            where = f"step {k} of {n} (tc = {ts[k]:.9g} s, h = {hs[k]:.9g} s) of {label}"
            raise failure.instance.error(failure.call, failure.status, where, failure.detail) from None
        except FMIError:
            raise
        except PlantStepError as exc:  # the Python plant refused the step (the FMU discards there)
            raise SimulationError(
                f"the Python plant refused step {k} of {n} (tc = {ts[k]:.9g} s, h = {hs[k]:.9g} s) of {label}: "
                f"{exc} (the QuadrotorPlant FMU answers fmi2Discard here)"
            ) from None
        wall = _time.perf_counter() - t0
        fmu_log = [f"controller: {line}" for line in ctrl.log_lines(min_status=1)]
        fmu_log += [f"plant: {line}" for line in pl.log_lines(min_status=1)]
        plant_description = pl.describe()
        controller_guid = ctrl.model_description.guid

    buf_bytes.release()
    row_bytes.release()
    buf[:, i_time] = ts[:n]
    buf[:, i_step] = hs
    record = np.empty(n, dtype=RECORD_DTYPE)
    for j, (name, _) in enumerate(RECORD_FIELDS):
        record[name] = buf[:, j] != 0.0 if name == "saturated" else buf[:, j]
    return Run(
        scenario=scenario,
        law=lname,
        step=fixed_step,
        plant=plant,
        record=record,
        wall_time=wall,
        plant_description=plant_description,
        controller_fmu=str(controller_fmu),
        controller_guid=controller_guid,
        noise_seed=None if noise is None else noise.seed,
        companion=companion,
        controller_parameters=cparams,
        plant_parameters=pparams,
        fmu_log=fmu_log,
    )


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


def run_scenario(
    fmu_path: str | PathLike[str], scenario: Scenario, law: str | int, step: float = 1e-3, plant: str = "python"
) -> np.ndarray:
    """Shorthand for :func:`run_closed_loop` with the scenario as specified."""
    return run_closed_loop(fmu_path, scenario, law, step=step, plant=plant)


def write_csv(path: str | PathLike[str], record: np.ndarray) -> None:
    """Write a record as CSV that ``fmpy.util.read_csv`` reads back (booleans as 0/1).

    The header holds the quoted field names, the first being ``time``; floats are written with 17
    significant digits, so the values round-trip exactly.
    """
    names = record.dtype.names
    if not names or names[0] != "time":
        raise ValueError("the record must be a structured array whose first field is 'time'")
    columns = []
    fmts = []
    for name in names:
        col = record[name]
        if col.dtype == np.bool_:
            columns.append(col.astype(np.int64))
            fmts.append("%d")
        else:
            columns.append(col.astype(np.float64))
            fmts.append("%.17g")
    data = np.column_stack(columns) if columns else np.empty((0, 0))
    header = ",".join(f'"{n}"' for n in names)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, data, fmt=fmts, delimiter=",", header=header, comments="")


def write_run(run: Run, out_dir: str | PathLike[str]) -> Path:
    """Write ``<name>.csv`` (the record) and ``<name>.json`` (:meth:`Run.metadata`); return the CSV."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / f"{run.name}.csv"
    write_csv(csv, run.record)
    meta = run.metadata()
    meta["csv"] = csv.name
    (out / f"{run.name}.json").write_text(json.dumps(meta, indent=2, default=str) + "\n", encoding="utf-8")
    run.csv_path = csv
    return csv
