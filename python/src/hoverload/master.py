"""Gauss-Seidel co-simulation master: the ``AltitudeController`` FMU against the Python plant.

Each communication step ``[tc, tc + h]``:

1. the controller inputs are set from the plant state at ``tc`` (``z``, ``vz``), the reference
   profile (``z_ref``; ``vz_ref = az_ref = 0``) and a level attitude (``phi = theta = 0``);
2. ``fmi2DoStep(tc, h)`` is called; the outputs it leaves (``thrust``, ``m_hat``, ``d_hat``, ``s``,
   ``e``, ``saturated``) are the controller's sample at ``tc`` (SPEC section 1);
3. the plant is advanced over ``[tc, tc + h]`` with that thrust held.

Row ``k`` of the record therefore holds the plant state at ``tc = k*h`` and the controller sample
computed from it.  The FMU is driven through ``fmpy.fmi2.FMU2Slave``; it is instantiated once, its
value references are looked up by name in ``modelDescription.xml`` and the ctypes arrays of the
per-step calls are allocated once.  The life cycle is the FMI 2.0 one: instantiate,
setupExperiment, enterInitializationMode, parameters and initial inputs, exitInitializationMode,
doStep..., terminate, freeInstance.
"""

from __future__ import annotations

import ctypes
import math
import shutil
from os import PathLike
from pathlib import Path
from types import TracebackType
from typing import Any, Mapping, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .plant import PlantParameters, QuadrotorPlant
from .scenarios import Scenario, law_value

__all__ = [
    "CONTROLLER_INPUTS",
    "CONTROLLER_REAL_OUTPUTS",
    "CONTROLLER_BOOLEAN_OUTPUTS",
    "RECORD_DTYPE",
    "ControllerFMU",
    "FMUInterfaceError",
    "run_closed_loop",
    "run_scenario",
    "write_csv",
]

CONTROLLER_INPUTS: tuple[str, ...] = ("z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta")
"""Real inputs of the controller FMU, in the order :meth:`ControllerFMU.set_inputs` takes them."""
CONTROLLER_REAL_OUTPUTS: tuple[str, ...] = ("thrust", "m_hat", "d_hat", "s", "e")
"""Real outputs of the controller FMU, in the order :meth:`ControllerFMU.outputs` returns them."""
CONTROLLER_BOOLEAN_OUTPUTS: tuple[str, ...] = ("saturated",)
"""Boolean outputs of the controller FMU."""

RECORD_DTYPE = np.dtype(
    [
        ("time", np.float64),
        ("z", np.float64),
        ("vz", np.float64),
        ("z_ref", np.float64),
        ("vz_ref", np.float64),
        ("thrust", np.float64),
        ("m_hat", np.float64),
        ("d_hat", np.float64),
        ("s", np.float64),
        ("e", np.float64),
        ("saturated", np.bool_),
        ("mass", np.float64),
    ]
)
"""One row per communication point ``tc``: plant state, reference, controller sample, true mass."""

ParamValue = float | int | bool | str


class FMUInterfaceError(RuntimeError):
    """The FMU does not offer the variables or the kind SPEC section 3 requires."""


class ControllerFMU:
    """One instance of the ``AltitudeController`` FMU, driven by name.

    Use as a context manager, or call :meth:`close`::

        with ControllerFMU(path) as ctrl:
            ctrl.initialize({"law": 1}, inputs=(0, 0, 5, 0, 0, 0, 0))
            ctrl.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
            ctrl.do_step(tc, h)
            thrust, m_hat, d_hat, s, e, saturated = ctrl.outputs()
    """

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str = "controller") -> None:
        path = Path(fmu_path)
        if not path.is_file():
            raise FileNotFoundError(f"controller FMU not found: {path}")
        self.path = path
        self.model_description = read_model_description(str(path))
        md = self.model_description
        if md.coSimulation is None:
            raise FMUInterfaceError(f"{path} is not a Co-Simulation FMU")
        self.variables = {v.name: v for v in md.modelVariables}
        missing = [
            n
            for n in (*CONTROLLER_INPUTS, *CONTROLLER_REAL_OUTPUTS, *CONTROLLER_BOOLEAN_OUTPUTS)
            if n not in self.variables
        ]
        if missing:
            raise FMUInterfaceError(f"{path} lacks the variable(s) {', '.join(missing)}")
        self._unzip_dir: str | None = str(extract(str(path)))
        self._fmu: FMU2Slave | None = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self._unzip_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self._instantiated = False
        self._initialized = False
        n_in = len(CONTROLLER_INPUTS)
        n_out = len(CONTROLLER_REAL_OUTPUTS)
        n_bool = len(CONTROLLER_BOOLEAN_OUTPUTS)
        self._in_vr = (ctypes.c_uint * n_in)(*(self.variables[n].valueReference for n in CONTROLLER_INPUTS))
        self._in_val = (ctypes.c_double * n_in)()
        self._out_vr = (ctypes.c_uint * n_out)(
            *(self.variables[n].valueReference for n in CONTROLLER_REAL_OUTPUTS)
        )
        self._out_val = (ctypes.c_double * n_out)()
        self._bool_vr = (ctypes.c_uint * n_bool)(
            *(self.variables[n].valueReference for n in CONTROLLER_BOOLEAN_OUTPUTS)
        )
        self._bool_val = (ctypes.c_int * n_bool)()
        self._n_in = n_in
        self._n_out = n_out
        self._n_bool = n_bool

    # ------------------------------------------------------------------ life cycle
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
        fmu = self._require()
        if self._instantiated:
            raise RuntimeError("the FMU instance is already initialized")
        fmu.instantiate()
        self._instantiated = True
        fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        fmu.enterInitializationMode()
        for name, value in (parameters or {}).items():
            self.set_parameter(name, value)
        if inputs is not None:
            self.set_inputs(*inputs)
        fmu.exitInitializationMode()
        self._initialized = True

    def set_parameter(self, name: str, value: ParamValue) -> None:
        """Set one parameter by its FMI name, with the FMI type of its declaration."""
        fmu = self._require()
        var = self.variables.get(name)
        if var is None:
            raise FMUInterfaceError(f"{self.path.name} has no variable {name!r}")
        if var.causality != "parameter":
            raise FMUInterfaceError(f"{name!r} is not a parameter (causality {var.causality})")
        vr = [var.valueReference]
        if var.type == "Real":
            fmu.setReal(vr, [float(value)])
        elif var.type in ("Integer", "Enumeration"):
            fmu.setInteger(vr, [self._enum_value(var, value)])
        elif var.type == "Boolean":
            fmu.setBoolean(vr, [bool(value)])
        elif var.type == "String":
            fmu.setString(vr, [str(value)])
        else:  # pragma: no cover - FMI 2.0 has no other types
            raise FMUInterfaceError(f"{name!r} has unsupported type {var.type}")

    @staticmethod
    def _enum_value(var: Any, value: ParamValue) -> int:
        if isinstance(value, str):
            declared = getattr(var, "declaredType", None)
            items = getattr(declared, "items", None) or []
            for item in items:
                if item.name == value:
                    return int(item.value)
            raise ValueError(f"{value!r} is not an item of the enumeration of {var.name!r}")
        if isinstance(value, float) and not value.is_integer():
            raise ValueError(f"{var.name!r} takes an integer, not {value!r}")
        return int(value)

    def set_inputs(
        self, z: float, vz: float, z_ref: float, vz_ref: float, az_ref: float, phi: float, theta: float
    ) -> None:
        """Set the seven real inputs (one ``fmi2SetReal`` call on preallocated arrays)."""
        fmu = self._fmu
        assert fmu is not None
        val = self._in_val
        val[0] = z
        val[1] = vz
        val[2] = z_ref
        val[3] = vz_ref
        val[4] = az_ref
        val[5] = phi
        val[6] = theta
        fmu.fmi2SetReal(fmu.component, self._in_vr, self._n_in, val)

    def do_step(self, tc: float, h: float) -> None:
        """``fmi2DoStep(tc, h)``: sample at ``tc``, then advance the estimators to ``tc + h``."""
        fmu = self._fmu
        assert fmu is not None
        fmu.fmi2DoStep(fmu.component, tc, h, 1)

    def outputs(self) -> tuple[float, float, float, float, float, bool]:
        """``(thrust, m_hat, d_hat, s, e, saturated)`` as the FMU holds them now."""
        fmu = self._fmu
        assert fmu is not None
        fmu.fmi2GetReal(fmu.component, self._out_vr, self._n_out, self._out_val)
        fmu.fmi2GetBoolean(fmu.component, self._bool_vr, self._n_bool, self._bool_val)
        o = self._out_val
        return o[0], o[1], o[2], o[3], o[4], bool(self._bool_val[0])

    def get(self, name: str) -> float | int | bool | str:
        """Read any variable by name (slow path, for parameters and checks)."""
        fmu = self._require()
        var = self.variables[name]
        vr = [var.valueReference]
        if var.type == "Real":
            return float(fmu.getReal(vr)[0])
        if var.type in ("Integer", "Enumeration"):
            return int(fmu.getInteger(vr)[0])
        if var.type == "Boolean":
            return bool(fmu.getBoolean(vr)[0])
        return str(fmu.getString(vr)[0].decode())

    def close(self) -> None:
        """Terminate (if initialized), free the instance and remove the extracted files."""
        fmu = self._fmu
        self._fmu = None
        try:
            if fmu is not None and self._instantiated:
                try:
                    if self._initialized:
                        fmu.terminate()
                finally:
                    fmu.freeInstance()
            elif fmu is not None:
                fmu.freeLibrary()
        finally:
            self._instantiated = False
            self._initialized = False
            if self._unzip_dir is not None:
                shutil.rmtree(self._unzip_dir, ignore_errors=True)
                self._unzip_dir = None

    def _require(self) -> FMU2Slave:
        if self._fmu is None:
            raise RuntimeError("the FMU instance is closed")
        return self._fmu

    def __enter__(self) -> ControllerFMU:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def run_closed_loop(
    fmu_path: str | PathLike[str],
    scenario: Scenario,
    law: str | int,
    step: float = 1e-3,
    duration: float | None = None,
    controller_parameters: Mapping[str, ParamValue] | None = None,
    plant_parameters: Mapping[str, Any] | None = None,
) -> np.ndarray:
    """Fly ``scenario`` with one law; return the record (:data:`RECORD_DTYPE`), one row per step.

    ``duration`` (default the scenario's) must be a whole number of steps ``step``.
    ``controller_parameters`` and ``plant_parameters`` override the scenario's.
    """
    if not step > 0.0:
        raise ValueError("step must be > 0")
    total = scenario.duration if duration is None else float(duration)
    n = int(round(total / step))
    if n < 1 or abs(n * step - total) > 1e-9 * max(1.0, total):
        raise ValueError(f"duration {total} is not a whole number of steps of {step}")

    cparams: dict[str, ParamValue] = dict(scenario.controller_parameters(law))
    cparams.update(controller_parameters or {})
    law_param = cparams["law"]
    cparams["law"] = law_value(law_param if isinstance(law_param, str) else int(law_param))
    pvalues: dict[str, Any] = dict(scenario.plant)
    pvalues.update(plant_parameters or {})
    plant = QuadrotorPlant(PlantParameters.from_mapping(pvalues))

    buf = np.empty((n, len(RECORD_DTYPE.names or ())), dtype=np.float64)
    steps = scenario.z_ref_steps
    next_change = [t for t, _ in steps[1:]] + [math.inf]
    ref_index = 0
    z_ref = steps[0][1]

    with ControllerFMU(fmu_path) as ctrl:
        ctrl.initialize(
            cparams,
            inputs=(plant.z, plant.vz, z_ref, 0.0, 0.0, 0.0, 0.0),
            start_time=0.0,
            stop_time=n * step,
        )
        set_inputs = ctrl.set_inputs
        do_step = ctrl.do_step
        outputs = ctrl.outputs
        mass = plant.mass
        advance = plant.advance
        for k in range(n):
            tc = k * step
            while tc >= next_change[ref_index] - 1e-9 * max(1.0, tc):
                ref_index += 1
                z_ref = steps[ref_index][1]
            z = plant.z
            vz = plant.vz
            set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
            do_step(tc, step)
            thrust, m_hat, d_hat, s, e, sat = outputs()
            buf[k] = (tc, z, vz, z_ref, 0.0, thrust, m_hat, d_hat, s, e, sat, mass(tc))
            advance(tc, (k + 1) * step, thrust)

    record = np.empty(n, dtype=RECORD_DTYPE)
    for j, name in enumerate(RECORD_DTYPE.names or ()):
        record[name] = buf[:, j]
    return record


def run_scenario(
    fmu_path: str | PathLike[str], scenario: Scenario, law: str | int, step: float = 1e-3
) -> np.ndarray:
    """Shorthand for :func:`run_closed_loop` with the scenario as specified."""
    return run_closed_loop(fmu_path, scenario, law, step=step)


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
