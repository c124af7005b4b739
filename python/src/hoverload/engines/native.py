"""The native engine: the master's loop in Rust (``engine/``), the FMUs called through their C ABI.

The extension module ``hoverload_engine`` (``engine/python``, built into ``.venv`` by ``cargo fmu
build``) loads each FMU's binary with ``libloading`` and makes every FMI call.  This module is its
Python side, and does what the fmpy engine's Python does, the same way:

- it reads the model description (fmpy's reader) and extracts the FMU, so the value references,
  types and log categories are those the fmpy engine uses (:class:`NativeFMU`);
- it initialises each FMU call by call in the order of
  :meth:`hoverload.components.FMUComponent.start` (instantiate or reset, parameters by name and
  declared type, inputs from the row, exit initialisation, outputs into the row), turning every
  status above Warning into the same :class:`~hoverload.fmi.FMIError`;
- it hands the plan of :func:`hoverload.master.fly` (grid, steps, reference, the noise numpy drew)
  to a native ``Flight`` with the row columns of each connection (from the record's column list
  and the components' variable names, so an FMU with more outputs is flown alike), then flies it
  chunk by chunk between the divergence watch and the progress callback, as
  :func:`hoverload.master._loop` does; a failed step becomes the fmpy engine's error, naming the
  step, the call and quoting the FMU's log (the native logger's lines).

:class:`NativeRig` is the native counterpart of :class:`hoverload.master.Rig` (one interface,
:mod:`hoverload.engines`).  Only the plant FMU: the pure-Python plant is flown by the fmpy engine.
"""

from __future__ import annotations

import shutil
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from ..components import (
    CONTROLLER_BOOLEAN_OUTPUTS,
    CONTROLLER_REAL_OUTPUTS,
    PLANT_INPUTS,
    PLANT_OUTPUTS,
    PLANT_STEP_INPUTS,
)
from ..fmi import FMIError, FMUInstance, FMUInterfaceError, ParamValue, format_log
from ..fmi3 import FMU3Instance

if TYPE_CHECKING:
    from ..master import ProgressCallback, Watch, _Plan, _Rows

__all__ = ["NativeEngineMissing", "NativeFMU", "NativeRig", "extension"]

ABI_VERSION = 1
"""The ``hoverload_engine.ABI_VERSION`` this module speaks (a stale build says another)."""


class NativeEngineMissing(RuntimeError):
    """The extension module is not installed (or is of another build): run ``cargo fmu build``."""


def extension() -> Any:
    """The ``hoverload_engine`` module; :class:`NativeEngineMissing` says how to build it."""
    try:
        import hoverload_engine
    except ImportError as exc:
        raise NativeEngineMissing(
            f"the native engine (Python module hoverload_engine) is not installed in this environment ({exc}); "
            "run `cargo fmu build`, which builds it into .venv, or choose --engine fmpy") from None
    found = getattr(hoverload_engine, "ABI_VERSION", None)
    if found != ABI_VERSION:
        raise NativeEngineMissing(f"the installed native engine speaks ABI {found}, this harness {ABI_VERSION}: "
                                  "run `cargo fmu build` to rebuild it")
    return hoverload_engine


def _binary(md: Any, unzip_dir: str, version: int) -> Path:
    import fmpy

    folder = fmpy.platform if version == 2 else fmpy.platform_tuple
    return Path(unzip_dir, "binaries", folder, md.coSimulation.modelIdentifier + fmpy.sharedLibraryExtension)


class NativeFMU:
    """One FMU instance driven by the native engine; the life cycle of
    :class:`hoverload.fmi.FMUInstance` (same calls, same order, same errors)."""

    role = "FMU"

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str, model_identifier: str) -> None:
        from fmpy import extract, read_model_description

        path = Path(fmu_path)
        if not path.is_file():
            raise FileNotFoundError(f"{self.role} FMU not found: {path}")
        self.path = path
        self.instance_name = instance_name
        md = self.model_description = read_model_description(str(path))
        text = str(getattr(md, "fmiVersion", "") or "")
        if not text.startswith(("2.", "3.")):
            raise FMUInterfaceError(f"{path} is an FMI {text or '(unknown version)'} FMU; this harness drives FMI 2.0 and 3.0")
        self.version = 2 if text.startswith("2.") else 3
        self.CALLS = FMUInstance.CALLS if self.version == 2 else FMU3Instance.CALLS
        self.INSTANTIATE = FMUInstance.INSTANTIATE if self.version == 2 else FMU3Instance.INSTANTIATE
        if md.coSimulation is None:
            raise FMUInterfaceError(f"{path} is not a Co-Simulation FMU")
        if md.coSimulation.modelIdentifier != model_identifier:
            raise FMUInterfaceError(f"{path} has modelIdentifier {md.coSimulation.modelIdentifier!r}, "
                                    f"expected {model_identifier!r}")
        self.variables = {v.name: v for v in md.modelVariables}
        native = extension()
        self._unzip_dir: str | None = str(extract(str(path)))
        binary = _binary(md, self._unzip_dir, self.version)
        resources = Path(self._unzip_dir, "resources")
        self._resources = resources.as_uri() if self.version == 2 else str(resources) + "/"
        try:
            self.fmu = native.Fmu(str(binary), self.version)
        except Exception as exc:
            self._remove_unzipped()
            raise FMIError(instance_name, path.name, "load shared library", None, "loading the FMU", [], str(exc)) from exc
        self._initialized = False

    # ------------------------------------------------------------------ log and errors
    def log_lines(self, min_status: int = 0) -> list[str]:
        return format_log(self.fmu.log(), min_status)

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> FMIError:
        return FMIError(self.instance_name, self.path.name, call, status, where, self.log_lines(), detail)

    @property
    def guid(self) -> str:
        return str(self.model_description.guid)

    def value_references(self, names: tuple[str, ...]) -> list[int]:
        missing = [n for n in names if n not in self.variables]
        if missing:
            raise FMUInterfaceError(f"{self.path.name} lacks the variable(s) {', '.join(missing)} (SPEC section 3)")
        return [int(self.variables[n].valueReference) for n in names]

    # ------------------------------------------------------------------ life cycle
    def _enter(self, start_time: float, stop_time: float | None, where: str) -> None:
        failed = self.fmu.enter_initialization(start_time, stop_time)
        if failed is not None:
            raise self.error(failed[0], failed[1], where)

    def begin(self, start_time: float, stop_time: float | None) -> None:
        """Instantiate, or reset a used instance, and enter initialization mode
        (:meth:`FMUInstance.instantiate` / :meth:`FMUInstance.reset`)."""
        fmu = self.fmu
        if fmu.instantiated:
            fmu.clear_log()
            where = "reset for the next run"
            if (status := fmu.reset()) > 1:
                raise self.error(f"fmi{self.version}Reset", status, where)
            self._initialized = False
            self._enter(start_time, stop_time, where)
            return
        where = "instantiation"
        categories = [c.name for c in getattr(self.model_description, "logCategories", []) or []]
        wanted = [c for c in categories if c.startswith("logStatus")]
        why = fmu.instantiate(self.instance_name, str(self.model_description.guid), self._resources, False, not wanted)
        if why is not None:
            detail = "Failed to instantiate model" if self.version == 2 else "Failed to instantiate FMU"
            raise self.error(self.INSTANTIATE, None, where, detail)
        if wanted and (status := fmu.set_debug_logging(True, wanted)) > 1:
            raise self.error(f"fmi{self.version}SetDebugLogging", status, where)
        self._enter(start_time, stop_time, where)

    def set_variable(self, name: str, value: ParamValue, allowed: tuple[str, ...] = ("parameter",)) -> None:
        """Set one variable by name with the type of its declaration (as the fmpy engine does)."""
        var = self.variables.get(name)
        if var is None:
            raise FMUInterfaceError(f"{self.path.name} has no variable {name!r}")
        if var.causality not in allowed:
            raise FMUInterfaceError(f"{name!r} of {self.path.name} is not a {' or '.join(allowed)} (causality {var.causality})")
        vr, fmu, v2 = int(var.valueReference), self.fmu, self.version == 2
        kind = var.type
        if kind in ("Real", "Float64"):
            call, status = self.CALLS["set_real"], fmu.set_real([vr], [float(value)])
        elif v2 and kind in ("Integer", "Enumeration"):
            call, status = "fmi2SetInteger", fmu.set_integer(vr, FMUInstance._enum_value(var, value))
        elif kind == "Int32":
            call, status = "fmi3SetInt32", fmu.set_integer(vr, int(value))
        elif kind == "Enumeration":
            call, status = "fmi3SetInt64", fmu.set_int64(vr, FMUInstance._enum_value(var, value))
        elif kind == "Boolean":
            call, status = f"fmi{self.version}SetBoolean", fmu.set_boolean(vr, bool(value))
        elif kind == "String":
            call, status = f"fmi{self.version}SetString", fmu.set_string(vr, str(value))
        else:
            raise FMUInterfaceError(f"{name!r} has the type {kind}, which this harness does not set")
        if status > 1:
            raise self.error(call, status, f"initialization, setting {name} = {value!r}")

    def set_reals(self, vrs: list[int], values: list[float], where: str) -> None:
        if (status := self.fmu.set_real(vrs, values)) > 1:
            raise self.error(self.CALLS["set_real"], status, where)

    def finish_initialization(self) -> None:
        if (status := self.fmu.exit_initialization()) > 1:
            call = f"fmi{self.version}ExitInitializationMode"
            raise self.error(call, status, f"initialization ({call})")
        self._initialized = True

    def read(self, reals: list[int], bools: list[int], where: str) -> list[float]:
        """The real outputs then the Boolean ones (as 0.0 / 1.0)."""
        status, values = self.fmu.get_real(reals)
        if status > 1:
            raise self.error(self.CALLS["get_real"], status, where)
        if bools:
            status, flags = self.fmu.get_boolean(bools)
            if status > 1:
                raise self.error(self.CALLS["get_boolean"], status, where)
            values += flags
        return list(values)

    def close(self) -> None:
        """Terminate (if initialized) and free the instance, unload the binary, remove the files."""
        fmu = getattr(self, "fmu", None)
        self.fmu = None  # type: ignore[assignment]
        try:
            if fmu is not None and fmu.instantiated:
                if self._initialized:
                    fmu.terminate()
                fmu.free_instance()
        finally:
            self._initialized = False
            self._remove_unzipped()

    def _remove_unzipped(self) -> None:
        if self._unzip_dir is not None:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._unzip_dir = None


class NativeComponent:
    """A :class:`NativeFMU` with its connections: inputs set every step, fixed inputs set to 0 once,
    real then Boolean outputs (the names of :class:`hoverload.components.FMUComponent`)."""

    def __init__(self, fmu: NativeFMU, inputs: tuple[str, ...], real_outputs: tuple[str, ...],
                 bool_outputs: tuple[str, ...] = (), fixed_inputs: tuple[str, ...] = ()) -> None:
        self.fmu = fmu
        self.inputs, self.real_outputs, self.bool_outputs, self.fixed_inputs = inputs, real_outputs, bool_outputs, fixed_inputs
        self.vr_in = fmu.value_references(inputs)
        self.vr_real = fmu.value_references(real_outputs)
        self.vr_bool = fmu.value_references(bool_outputs)
        self.vr_fixed = fmu.value_references(fixed_inputs)

    def start(self, parameters: Mapping[str, ParamValue], start_time: float, stop_time: float | None,
              row: np.ndarray, in_cols: list[int], out_cols: list[int]) -> None:
        """:meth:`hoverload.components.FMUComponent.start` on the row: inputs from ``row[in_cols]``,
        outputs (reals, then Booleans) into ``row[out_cols]``."""
        fmu = self.fmu
        fmu.begin(start_time, stop_time)
        unknown = [n for n in parameters if n not in fmu.variables]
        if unknown:
            raise FMUInterfaceError(f"{fmu.path.name} has no parameter(s) {', '.join(unknown)} (SPEC section 3)")
        for name, value in parameters.items():
            fmu.set_variable(name, value)
        where = "initialization, setting the inputs"
        if self.fixed_inputs:
            fmu.set_reals(self.vr_fixed, [0.0] * len(self.vr_fixed), where)
        fmu.set_reals(self.vr_in, [float(row[c]) for c in in_cols], where)
        fmu.finish_initialization()
        for c, v in zip(out_cols, fmu.read(self.vr_real, self.vr_bool, "after initialization, reading the outputs")):
            row[c] = v

    # the parts of the Component interface the master's fly() uses
    @property
    def guid(self) -> str:
        return self.fmu.guid

    @property
    def CALLS(self) -> dict[str, str]:  # noqa: N802 - as FMUInstance.CALLS
        return self.fmu.CALLS

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> FMIError:
        return self.fmu.error(call, status, where, detail)

    def log_lines(self, min_status: int = 0) -> list[str]:
        return self.fmu.log_lines(min_status)

    def describe(self) -> str:
        md = self.fmu.model_description
        return f"{md.coSimulation.modelIdentifier} FMU {self.fmu.path} (GUID {self.guid})"

    def close(self) -> None:
        self.fmu.close()


class NativeRig:
    """The controller and the plant FMU flown by the native engine; the interface of
    :class:`hoverload.master.Rig` (``start`` / ``loop`` / ``close``, reused across runs through
    ``fmi2Reset``)."""

    engine = "native"
    plant_interface = "cs"
    """The plant FMU's interface it flies: Co-Simulation only (Model Exchange is the fmpy engine's)."""

    def __init__(self, plant: str = "fmu", controller_fmu: str | PathLike[str] | None = None,
                 plant_fmu: str | PathLike[str] | None = None) -> None:
        from ..master import _CTRL_IN_ORDER, DEFAULT_CONTROLLER_FMU, DEFAULT_PLANT_FMU

        if plant != "fmu":
            raise ValueError(f"the native engine flies the plant FMU only (--plant fmu), not the {plant!r} plant: "
                             "the pure-Python plant is flown by the fmpy engine (--engine fmpy)")
        self.kind = "fmu"
        self.controller_fmu = str(DEFAULT_CONTROLLER_FMU if controller_fmu is None else controller_fmu)
        extension()  # the clear message before anything is extracted
        fixed = tuple(n for n in PLANT_INPUTS if n not in PLANT_STEP_INPUTS)
        self.controller = NativeComponent(_open(self.controller_fmu, "controller", "AltitudeController"),
                                          _CTRL_IN_ORDER, CONTROLLER_REAL_OUTPUTS, CONTROLLER_BOOLEAN_OUTPUTS)
        try:
            self.plant = NativeComponent(_open(DEFAULT_PLANT_FMU if plant_fmu is None else plant_fmu, "plant", "QuadrotorPlant"),
                                         PLANT_STEP_INPUTS, PLANT_OUTPUTS, fixed_inputs=fixed)
        except BaseException:
            self.controller.close()
            raise
        self._flight: Any = None

    def _columns(self) -> dict[str, Any]:
        """Row columns of every connection, by the variables' names (the record's column list)."""
        from ..master import _COL

        measured = {"z": "z_meas", "vz": "vz_meas"}  # the controller reads the plant's z, vz plus noise
        c, p = self.controller, self.plant
        return {
            "ctrl_in": [_COL[measured.get(n, n)] for n in c.inputs],
            "ctrl_out": [_COL[n] for n in c.real_outputs + c.bool_outputs],
            "plant_in": [_COL[n] for n in p.inputs],
            "plant_out": [_COL[n] for n in p.real_outputs],
        }

    def start(self, rows: _Rows, plan: _Plan) -> None:
        """:func:`hoverload.master._start`: the row from the plant's initial state and the first
        noise sample, the controller initialised first, then the plant with its initial thrust."""
        from ..master import _COL, RECORD_FIELDS

        cols = self._columns()
        row = np.zeros(len(RECORD_FIELDS))
        pp = plan.pparams
        row[_COL["phi"]] = float(pp.get("phi_start", 0.0))
        row[_COL["theta"]] = float(pp.get("theta_start", 0.0))
        a = plan.arrays  # the arrays, not the plan's lists: the native engine never needs those
        row[_COL["z_meas"]] = float(pp.get("z_start", 0.0)) + float(a["nz"][0])
        row[_COL["vz_meas"]] = float(pp.get("vz_start", 0.0)) + float(a["nv"][0])
        row[_COL["z_ref"]] = float(a["z_ref"][0])
        t_end = float(a["ts"][-1])
        c, p = self.controller, self.plant
        c.start(plan.cparams, 0.0, t_end, row, cols["ctrl_in"], cols["ctrl_out"])
        p.start(pp, 0.0, t_end, row, cols["plant_in"], cols["plant_out"])
        nb = len(c.vr_bool)
        out = cols["ctrl_out"]
        ports = ((c.vr_in, cols["ctrl_in"]), (c.vr_real, out[: len(out) - nb]), (c.vr_bool, out[len(out) - nb :]),
                 (p.vr_in, cols["plant_in"]), (p.vr_real, cols["plant_out"]))
        self._flight = None  # dropped first: the new flight takes over its buffer (the extension's spare chunk)
        self._flight = extension().Flight(
            len(RECORD_FIELDS), ports, (_COL["z"], _COL["vz"], _COL["z_meas"], _COL["vz_meas"], _COL["z_ref"]),
            a["ts"], a["hs"], a["z_ref"], a["nz"], a["nv"])
        self._flight.set_row(row.tolist())

    def loop(self, rows: _Rows, plan: _Plan, progress: ProgressCallback | None, every: int, watch: Watch | None) -> int:
        """:func:`hoverload.master._loop`, each chunk of ``every`` steps flown natively.  A watch with
        ``bounds`` (:class:`hoverload.master.WatchBounds`: what it can stop a run for) is called only
        for a chunk that holds such a row, flagged in Rust; the run stops where the fmpy engine's does."""
        from ..master import _COL, RunStopped

        flight, n, buf = self._flight, plan.n, rows.buf
        ts_a, hs_a = plan.arrays["ts"], plan.arrays["hs"]
        ctrl, plant = self.controller.fmu.fmu, self.plant.fmu.fmu
        i_t, i_h = _COL["time"], _COL["step"]
        bounds = getattr(watch, "bounds", None) if watch is not None else None
        span = n if bounds is not None and progress is None else every
        k0 = 0
        while k0 < n:
            k1 = min(n, k0 + span)
            if bounds is None:
                failed, k, suspect = flight.fly(ctrl, plant, buf[k0:k1], k0, k1), k1, watch is not None
            else:
                k, suspect, failed = flight.fly_watched(ctrl, plant, buf[k0:k1], k0, k1, every, bounds.native())
            if failed is not None:
                k, who, role, status = failed
                comp = self.controller if who == "controller" else self.plant
                where = f"step {k} of {n} (tc = {float(ts_a[k]):.9g} s, h = {float(hs_a[k]):.9g} s) of {plan.label}"
                error = comp.error(comp.CALLS[role], status, where)
                error.steps_flown = k  # type: ignore[attr-defined]
                raise error
            if suspect:
                assert watch is not None
                a = (k - 1) // every * every
                chunk = buf[a:k]
                chunk[:, i_t] = ts_a[a:k]
                chunk[:, i_h] = hs_a[a:k]
                if (reason := watch(chunk)) is not None:
                    stopped = RunStopped(f"{plan.label} stopped at tc = {float(ts_a[k - 1]):.9g} s: {reason}")
                    stopped.steps_flown = k  # type: ignore[attr-defined]
                    raise stopped
            if progress is not None:
                progress(k, n)
            k0 = k
        return n

    def floor(self, t0: float, h: float, steps: int) -> None:
        """The benchmark's floor after a :meth:`start`: ``steps`` steps with the two FMUs connected
        directly in Rust (no row, record, noise or chunks)."""
        failed = self._flight.floor(self.controller.fmu.fmu, self.plant.fmu.fmu, t0, h, steps)
        if failed is not None:
            raise RuntimeError(f"the floor loop failed: {failed}")

    def close(self) -> None:
        try:
            self.controller.close()
        finally:
            self.plant.close()

    def __enter__(self) -> NativeRig:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _open(path: str | PathLike[str], name: str, model_identifier: str) -> NativeFMU:
    role = "controller" if model_identifier == "AltitudeController" else "plant"
    if not Path(path).is_file():
        raise FileNotFoundError(f"{role} FMU not found: {path}")
    return NativeFMU(path, name, model_identifier)

