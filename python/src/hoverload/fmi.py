"""One FMI 2.0 Co-Simulation instance under ``fmpy.fmi2.FMU2Slave``, with its log captured.

:class:`FMUInstance` is the common part of the controller and the plant FMU of the master:

- the FMU is read and extracted once, the instance is created with fmpy's ``FMU2Slave`` and our
  own ``fmi2CallbackFunctions``: the FMU's log messages (formatted by fmpy's logger proxy) are kept
  in memory, so that a failure can be reported with the FMU's own words;
- logging is switched on for the non-OK status categories only (``logStatus*`` when the FMU
  declares them), so a healthy run logs nothing per step;
- variables are addressed by their FMI names and set with the type of their declaration;
- the per-step calls use the ctypes functions fmpy loaded (``raw``): they return the status instead
  of raising, which saves a Python wrapper per call; the master checks the status itself.
  :meth:`FMUInstance.real_setter`, :meth:`~FMUInstance.real_getter`, :meth:`~FMUInstance.bool_getter`
  and :meth:`~FMUInstance.step_call` bind them to fixed arrays (``functools.partial``, no Python
  frame per call): that, with :data:`FMUInstance.CALLS` naming the functions, is all the
  version-neutral components of :mod:`hoverload.components` know of the FMI version;
- :func:`open_instance` is the factory: it reads the model description and picks the class of the
  FMU's FMI version (FMI 2.0: :class:`FMUInstance`);
- :meth:`FMUInstance.reset` (``fmi2Reset``) returns a used instance to initialization mode, so a
  campaign reuses one instance per worker across runs.

Every failure is an :class:`FMIError` that names the instance, the FMI function, the status, where
in the run it happened and the FMU's last log lines.
"""

from __future__ import annotations

import ctypes
import shutil
from collections import deque
from functools import partial
from os import PathLike
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Iterable, Mapping

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

__all__ = [
    "SimulationError",
    "FMIError",
    "FMUInterfaceError",
    "FMUInstance",
    "STATUS_NAMES",
    "ParamValue",
    "open_instance",
    "format_log",
]

STATUS_NAMES = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")
"""fmi2Status values by index."""

ParamValue = float | int | bool | str

LOG_LINES_KEPT = 200
"""Log messages kept per instance (the oldest are dropped)."""


def status_name(status: int | None, prefix: str = "fmi2") -> str:
    """``fmi2Discard (2)``; ``prefix="fmi3"`` for an FMI 3.0 call (which has no Pending)."""
    if status is None:
        return "no status"
    if 0 <= status < len(STATUS_NAMES) - (prefix == "fmi3"):
        return f"{STATUS_NAMES[status].replace('fmi2', prefix)} ({status})"
    return f"illegal status {status}"


def format_log(log: Iterable[tuple[int, str, str]], min_status: int = 0) -> list[str]:
    """Log messages ``(status, category, message)`` as text, ``[STATUS] category: message``, those of
    ``min_status`` or worse (both engines' logs)."""
    labels = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
    return [f"[{labels[s] if 0 <= s < 6 else s}] {c}: {m}" for s, c, m in log if s >= min_status]


class FMUInterfaceError(RuntimeError):
    """The FMU does not offer the variables or the kind SPEC section 3 requires."""


class SimulationError(RuntimeError):
    """A run could not be completed (an FMU or the Python plant refused a step)."""


class FMIError(SimulationError):
    """An FMI call returned fmi2Discard, fmi2Error or fmi2Fatal (or an instance could not be made)."""

    def __init__(
        self,
        instance: str,
        fmu: str,
        call: str,
        status: int | None,
        where: str,
        log: list[str],
        detail: str = "",
    ) -> None:
        self.instance = instance
        self.fmu = fmu
        self.call = call
        self.status = status
        self.where = where
        self.log = list(log)
        self.detail = detail
        lines = [
            f"FMI call failed: {call} -> {status_name(status, 'fmi3' if call.startswith('fmi3') else 'fmi2')}",
            f"  instance: {instance} ({fmu})",
            f"  where:    {where}",
        ]
        if detail:
            lines.append(f"  detail:   {detail}")
        if self.log:
            lines.append("  FMU log (last lines):")
            lines += [f"    {line}" for line in self.log[-10:]]
        else:
            lines.append("  FMU log:  (the FMU logged nothing)")
        super().__init__("\n".join(lines))


# fmpy's logger proxy (which formats the FMU's printf-style message) keeps ONE logger for the whole
# process: registering a second callbacks struct redirects the first instance's messages too.  So
# every instance shares one callbacks struct whose logger dispatches by instanceName.
_SINKS: dict[str, Callable[[int, str, str], None]] = {}
_SHARED: list[Any] = []  # [fmi2CallbackFunctions, the Python logger] once made


def _dispatch(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
    try:
        name = instance.decode("utf-8", "replace") if instance else ""
        sink = _SINKS.get(name)
        if sink is not None:
            sink(int(status), category.decode("utf-8", "replace") if category else "",
                 message.decode("utf-8", "replace") if message else "")
    except Exception:  # noqa: BLE001 - never raise into the FMU
        pass


def _shared_callbacks() -> fmi2CallbackFunctions:
    if not _SHARED:
        callbacks = fmi2CallbackFunctions()
        logger = fmi2CallbackLoggerTYPE(_dispatch)
        callbacks.logger = logger
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # fmpy's proxy formats the variadic message before calling us
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(callbacks))
        except Exception:  # noqa: BLE001 - without it the message arrives unformatted
            pass
        _SHARED[:] = [callbacks, logger]
    return _SHARED[0]  # type: ignore[no-any-return]


def _register(name: str, sink: Callable[[int, str, str], None]) -> str:
    """Register a log sink under a unique instance name (``name``, else ``name#2``...)."""
    unique = name
    k = 2
    while unique in _SINKS:
        unique = f"{name}#{k}"
        k += 1
    _SINKS[unique] = sink
    return unique


class FMUInstance:
    """One instance of a Co-Simulation FMU, driven by variable name; see the module docstring."""

    #: The FMU's ``modelIdentifier`` expected by subclasses (None: any).
    model_identifier: str | None = None

    #: The FMI functions behind the fast calls, by role (for error messages).
    CALLS = {"set_real": "fmi2SetReal", "get_real": "fmi2GetReal", "get_boolean": "fmi2GetBoolean",
             "do_step": "fmi2DoStep"}

    def __init__(
        self, fmu_path: str | PathLike[str], instance_name: str, model_description: Any | None = None,
        model_identifier: str | None = None,
    ) -> None:
        path = Path(fmu_path)
        if not path.is_file():
            raise FileNotFoundError(f"FMU not found: {path}")
        self.path = path
        self.instance_name = instance_name
        if model_identifier is not None:
            self.model_identifier = model_identifier
        self.model_description = model_description if model_description is not None else read_model_description(str(path))
        md = self.model_description
        if md.coSimulation is None:
            raise FMUInterfaceError(f"{path} is not a Co-Simulation FMU")
        if self.model_identifier is not None and md.coSimulation.modelIdentifier != self.model_identifier:
            raise FMUInterfaceError(
                f"{path} has modelIdentifier {md.coSimulation.modelIdentifier!r}, "
                f"expected {self.model_identifier!r}"
            )
        self.variables = {v.name: v for v in md.modelVariables}
        self.log: deque[tuple[int, str, str]] = deque(maxlen=LOG_LINES_KEPT)
        """The FMU's log messages ``(status, category, message)``, oldest first."""
        self.log_counts = [0] * 6
        """Number of messages logged with each status."""
        self._callbacks = self._make_callbacks()
        self._unzip_dir: str | None = str(extract(str(path)))
        self._fmu: FMU2Slave | None = None
        self._instantiated = False
        self._initialized = False
        try:
            self._fmu = self._load(md, self._unzip_dir)
        except Exception as exc:  # fmpy raises a bare Exception for a missing or unloadable binary
            self._remove_unzipped()
            _SINKS.pop(self.instance_name, None)
            raise FMIError(instance_name, path.name, "load shared library", None, "loading the FMU", [], str(exc)) from exc

    def _load(self, md: Any, unzip_dir: str) -> Any:
        """fmpy's slave of this FMI version (loads the shared library)."""
        return FMU2Slave(guid=md.guid, unzipDirectory=unzip_dir,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.instance_name)

    # ------------------------------------------------------------------ logging
    def _make_callbacks(self) -> fmi2CallbackFunctions:
        log = self.log
        counts = self.log_counts

        def sink(status: int, category: str, message: str) -> None:
            log.append((status, category, message))
            if 0 <= status < len(counts):
                counts[status] += 1

        self.instance_name = _register(self.instance_name, sink)
        self._registered = True
        return _shared_callbacks()

    def log_lines(self, min_status: int = 0) -> list[str]:
        """The captured log as text, ``[STATUS] category: message``."""
        return format_log(self.log, min_status)

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> FMIError:
        """An :class:`FMIError` for this instance with its captured log."""
        return FMIError(self.instance_name, self.path.name, call, status, where, self.log_lines(), detail)

    # ------------------------------------------------------------------ life cycle
    @property
    def fmu(self) -> FMU2Slave:
        if self._fmu is None:
            raise RuntimeError("the FMU instance is closed")
        return self._fmu

    def raw(self, name: str) -> Callable[..., int]:
        """The ctypes function ``name`` fmpy loaded (returns the fmi2Status, never raises)."""
        fmu = self.fmu
        functions = getattr(fmu, "_functions", None)
        if isinstance(functions, dict) and name in functions:
            return functions[name]  # type: ignore[no-any-return]
        wrapped = getattr(fmu, name)  # older fmpy: its wrapper raises on error; convert to a status

        def call(*args: Any) -> int:
            try:
                return int(wrapped(*args))
            except FMICallException as exc:
                return int(exc.status)

        return call

    #: The instantiation function, for error messages.
    INSTANTIATE = "fmi2Instantiate"

    def _create(self, logging_on: bool) -> None:
        """Create the instance in fmpy (fmi2Instantiate with the shared callbacks)."""
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)

    def _enter_initialization(self, start_time: float, stop_time: float | None) -> None:
        """fmi2SetupExperiment, fmi2EnterInitializationMode."""
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()

    def instantiate(self, start_time: float = 0.0, stop_time: float | None = None) -> None:
        """Instantiate (logging on for non-OK categories), set up, enter initialization mode."""
        fmu = self.fmu
        if self._instantiated:
            raise RuntimeError("the FMU instance is already instantiated")
        where = "instantiation"
        categories = [c.name for c in getattr(self.model_description, "logCategories", []) or []]
        wanted = [c for c in categories if c.startswith("logStatus")]
        try:
            # With status categories declared: logging off, then only those on (SPEC-agnostic and
            # silent when all is well); otherwise everything on.
            self._create(not wanted)
        except FMICallException as exc:
            raise self.error(exc.function, exc.status, where) from exc
        except Exception as exc:  # noqa: BLE001 - fmpy: "Failed to instantiate model"
            raise self.error(self.INSTANTIATE, None, where, str(exc)) from exc
        self._instantiated = True
        try:
            if wanted:
                fmu.setDebugLogging(True, wanted)
            self._enter_initialization(start_time, stop_time)
        except FMICallException as exc:
            raise self.error(exc.function, exc.status, where) from exc

    def reset(self, start_time: float = 0.0, stop_time: float | None = None) -> None:
        """Reset a used instance (``fmi2Reset``), then set up and enter initialization mode again.

        The captured log is cleared: what follows belongs to the next run.  Debug logging stays as
        :meth:`instantiate` set it (a reset keeps it).
        """
        fmu = self.fmu
        if not self._instantiated:
            raise RuntimeError("the FMU instance is not instantiated")
        self.log.clear()
        self.log_counts[:] = [0] * len(self.log_counts)
        where = "reset for the next run"
        try:
            fmu.reset()
            self._initialized = False
            self._enter_initialization(start_time, stop_time)
        except FMICallException as exc:
            raise self.error(exc.function, exc.status, where) from exc

    @property
    def instantiated(self) -> bool:
        """Whether fmi2Instantiate succeeded (and the instance is not freed)."""
        return self._instantiated

    # ------------------------------------------------------------------ fast calls
    def real_setter(self, names: tuple[str, ...], values: ctypes.Array[ctypes.c_double]) -> Callable[[], int]:
        """``fmi2SetReal`` of ``names`` from ``values`` as a call without arguments returning the status."""
        vr = self.value_references(names)
        return partial(self.raw("fmi2SetReal"), self.fmu.component, vr, len(names), values)

    def real_getter(self, names: tuple[str, ...], values: ctypes.Array[ctypes.c_double]) -> Callable[[], int]:
        """``fmi2GetReal`` of ``names`` into ``values``, a call without arguments returning the status."""
        vr = self.value_references(names)
        return partial(self.raw("fmi2GetReal"), self.fmu.component, vr, len(names), values)

    def bool_getter(self, names: tuple[str, ...]) -> tuple[Callable[[], int], ctypes.Array[Any]]:
        """``fmi2GetBoolean`` of ``names``: the call and the array it fills (items are 0 or 1)."""
        vr = self.value_references(names)
        values = (ctypes.c_int * len(names))()
        return partial(self.raw("fmi2GetBoolean"), self.fmu.component, vr, len(names), values), values

    def step_call(self) -> tuple[Callable[..., int], tuple[Any, ...]]:
        """``fmi2DoStep`` as ``(call, tail)``: ``call(tc, h, *tail)`` returns the status (``tail``
        holds the version's further arguments: for FMI 2.0 noSetFMUStatePriorToCurrentPoint = true)."""
        return partial(self.raw("fmi2DoStep"), self.fmu.component), (1,)

    def exit_initialization(self) -> None:
        try:
            self.fmu.exitInitializationMode()
        except FMICallException as exc:
            raise self.error(exc.function, exc.status, f"initialization ({exc.function})") from exc
        self._initialized = True

    def set_parameters(self, parameters: Mapping[str, ParamValue], allowed: tuple[str, ...] = ("parameter",)) -> None:
        """Set variables by name, each with the FMI type of its declaration."""
        for name, value in parameters.items():
            self.set_variable(name, value, allowed)

    def settable(self, name: str, allowed: tuple[str, ...]) -> Any:
        """The model variable ``name``, if its causality is one of ``allowed``."""
        var = self.variables.get(name)
        if var is None:
            raise FMUInterfaceError(f"{self.path.name} has no variable {name!r}")
        if var.causality not in allowed:
            raise FMUInterfaceError(f"{name!r} of {self.path.name} is not a {' or '.join(allowed)} (causality {var.causality})")
        return var

    def set_variable(self, name: str, value: ParamValue, allowed: tuple[str, ...] = ("parameter", "input")) -> None:
        """Set one variable by name (``allowed``: the causalities accepted)."""
        fmu = self.fmu
        var = self.settable(name, allowed)
        vr = [var.valueReference]
        call = "fmi2SetReal"
        try:
            if var.type == "Real":
                fmu.setReal(vr, [float(value)])
            elif var.type in ("Integer", "Enumeration"):
                call = "fmi2SetInteger"
                fmu.setInteger(vr, [self._enum_value(var, value)])
            elif var.type == "Boolean":
                call = "fmi2SetBoolean"
                fmu.setBoolean(vr, [bool(value)])
            elif var.type == "String":
                call = "fmi2SetString"
                fmu.setString(vr, [str(value)])
            else:  # pragma: no cover - FMI 2.0 has no other types
                raise FMUInterfaceError(f"{name!r} has unsupported type {var.type}")
        except FMICallException as exc:
            raise self.error(call, exc.status, f"initialization, setting {name} = {value!r}") from exc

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

    def get(self, name: str) -> float | int | bool | str:
        """Read any variable by name (slow path, for parameters and checks)."""
        fmu = self.fmu
        var = self.variables[name]
        vr = [var.valueReference]
        if var.type == "Real":
            return float(fmu.getReal(vr)[0])
        if var.type in ("Integer", "Enumeration"):
            return int(fmu.getInteger(vr)[0])
        if var.type == "Boolean":
            return bool(fmu.getBoolean(vr)[0])
        return str(fmu.getString(vr)[0].decode())

    def value_references(self, names: tuple[str, ...]) -> ctypes.Array[ctypes.c_uint]:
        missing = [n for n in names if n not in self.variables]
        if missing:
            raise FMUInterfaceError(f"{self.path.name} lacks the variable(s) {', '.join(missing)} (SPEC section 3)")
        return (ctypes.c_uint * len(names))(*(self.variables[n].valueReference for n in names))

    def close(self) -> None:
        """Terminate (if initialized), free the instance and remove the extracted files."""
        fmu = self._fmu
        self._fmu = None
        if getattr(self, "_registered", False):
            self._registered = False
            # after freeInstance below the FMU may still log; keep the sink until then
            unregister = self.instance_name
        else:
            unregister = None
        try:
            if fmu is not None and self._instantiated:
                try:
                    if self._initialized:
                        fmu.terminate()
                except FMICallException:
                    pass  # already failed: freeing is all that is left
                finally:
                    fmu.freeInstance()
            elif fmu is not None:
                fmu.freeLibrary()
        finally:
            self._instantiated = False
            self._initialized = False
            self._remove_unzipped()
            if unregister is not None:
                _SINKS.pop(unregister, None)

    def _remove_unzipped(self) -> None:
        if self._unzip_dir is not None:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._unzip_dir = None

    def __enter__(self) -> FMUInstance:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def open_instance(
    fmu_path: str | PathLike[str], instance_name: str, model_identifier: str | None = None
) -> FMUInstance:
    """An instance of the FMU at ``fmu_path``, of the class that speaks its FMI version.

    ``model_identifier``: the Co-Simulation model identifier the FMU must have (None: any).
    """
    path = Path(fmu_path)
    if not path.is_file():
        raise FileNotFoundError(f"FMU not found: {path}")
    md = read_model_description(str(path))
    version = str(getattr(md, "fmiVersion", "") or "")
    if version.startswith("2."):
        return FMUInstance(path, instance_name, md, model_identifier)
    if version.startswith("3."):
        from .fmi3 import FMU3Instance

        return FMU3Instance(path, instance_name, md, model_identifier)
    raise FMUInterfaceError(f"{path} is an FMI {version or '(unknown version)'} FMU; this harness drives FMI 2.0 and 3.0")
