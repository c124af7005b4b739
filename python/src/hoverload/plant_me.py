"""The plant as a Model Exchange FMU behind the stepping interface of :mod:`hoverload.components`:
``QuadrotorPlant``'s ``ModelExchange`` interface (FMI 2.0 or 3.0), integrated by CVode (fmpy's
SUNDIALS 7: BDF, dense Newton) between the communication points of the master.

What one communication step ``[tc, t_next]`` does (the FMI 2.0.5 and 3.0.2 ME chapters):

1. the thrust the controller holds over the step is set (a continuous input may be set in
   Continuous-Time Mode); it jumps at ``tc``, so CVode is re-initialised there from the current
   states (``CVodeReInit``: no history across the discontinuity of the right-hand side);
2. CVode integrates to the earliest of ``t_next`` and the FMU's next time event (the payload
   events at ``load_time_i``, announced by ``nextEventTime``), with that point as its stop time
   (``CVodeSetStopTime``: it never evaluates the model past a time event or past the point where
   the input changes), and with the FMU's event indicators as root functions (the ground:
   landing, and lift-off when the thrust can lift the vehicle);
3. at a time event, a state event (a root) or a step event (``completedIntegratorStep``) it
   enters Event Mode, iterates ``fmi2NewDiscreteStates`` / ``fmi3UpdateDiscreteStates`` until no
   new discrete states are needed, returns to Continuous-Time Mode and re-initialises CVode (the
   states or their nominals may have changed), then goes on to ``t_next``;
4. the outputs at ``t_next`` are read into the master's row.

Initialisation mirrors the Co-Simulation plant: parameters and inputs in Initialization Mode, then
the event iteration of the initial event, Continuous-Time Mode, CVode set up at the start time with
absolute tolerances ``RELATIVE_TOLERANCE`` x the states' nominals. A refused call is a
:class:`~hoverload.components.StepFailure` (the master's error names the step and quotes the log).
"""

from __future__ import annotations

import ctypes
from ctypes import byref
from os import PathLike
from pathlib import Path
from typing import Any, Mapping

from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model

from .components import PLANT_INPUTS, PLANT_OUTPUTS, PLANT_STEP_INPUTS, StepFailure, StepFunction, start_instance
from .fmi import FMIError, FMUInstance, FMUInterfaceError, ParamValue
from .fmi3 import FMU3Instance

__all__ = ["RELATIVE_TOLERANCE", "PlantME", "open_model_exchange"]

RELATIVE_TOLERANCE = 1e-8
"""CVode's relative tolerance (absolute: this times each state's nominal)."""

_EPS = 1e-12  # relative time resolution [-] below which two points are the same


class _ME2(FMUInstance):
    """An FMI 2.0 Model Exchange instance (fmpy's FMU2Model) with the harness's log capture."""

    INSTANTIATE = "fmi2Instantiate"

    def _load(self, md: Any, unzip_dir: str) -> Any:
        if md.modelExchange is None:
            raise FMUInterfaceError(f"{self.path} has no Model Exchange interface")
        return FMU2Model(guid=md.guid, unzipDirectory=unzip_dir,
                         modelIdentifier=md.modelExchange.modelIdentifier, instanceName=self.instance_name)

    def update_discrete_states(self) -> tuple[bool, bool, bool, bool, bool, float]:
        return self.fmu.newDiscreteStates()  # type: ignore[no-any-return]

    def derivatives(self) -> Any:
        return self.fmu.getDerivatives

    def completed_step(self) -> tuple[bool, bool]:
        return self.fmu.completedIntegratorStep()  # type: ignore[no-any-return]

    RAW = {"time": "fmi2SetTime", "set_x": "fmi2SetContinuousStates", "get_x": "fmi2GetContinuousStates",
           "dx": "fmi2GetDerivatives", "z": "fmi2GetEventIndicators"}

    CALL_NAMES = {"update": "fmi2NewDiscreteStates", "event": "fmi2EnterEventMode",
                  "continuous": "fmi2EnterContinuousTimeMode", "set_real": "fmi2SetReal",
                  "get_real": "fmi2GetReal", "integrate": "CVode (fmi2SetTime, fmi2SetContinuousStates, "
                  "fmi2GetDerivatives, fmi2GetEventIndicators)", "completed": "fmi2CompletedIntegratorStep"}


class _ME3(FMU3Instance):
    """An FMI 3.0 Model Exchange instance (fmpy's FMU3Model)."""

    INSTANTIATE = "fmi3InstantiateModelExchange"

    def _load(self, md: Any, unzip_dir: str) -> Any:
        if md.modelExchange is None:
            raise FMUInterfaceError(f"{self.path} has no Model Exchange interface")
        return FMU3Model(guid=md.guid, unzipDirectory=unzip_dir,
                         modelIdentifier=md.modelExchange.modelIdentifier, instanceName=self.instance_name)

    def update_discrete_states(self) -> tuple[bool, bool, bool, bool, bool, float]:
        return self.fmu.updateDiscreteStates()  # type: ignore[no-any-return]

    def derivatives(self) -> Any:
        return self.fmu.getContinuousStateDerivatives

    def completed_step(self) -> tuple[bool, bool]:
        return self.fmu.completedIntegratorStep()  # type: ignore[no-any-return]

    RAW = {"time": "fmi3SetTime", "set_x": "fmi3SetContinuousStates", "get_x": "fmi3GetContinuousStates",
           "dx": "fmi3GetContinuousStateDerivatives", "z": "fmi3GetEventIndicators"}

    CALL_NAMES = {"update": "fmi3UpdateDiscreteStates", "event": "fmi3EnterEventMode",
                  "continuous": "fmi3EnterContinuousTimeMode", "set_real": "fmi3SetFloat64",
                  "get_real": "fmi3GetFloat64", "integrate": "CVode (fmi3SetTime, fmi3SetContinuousStates, "
                  "fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators)",
                  "completed": "fmi3CompletedIntegratorStep"}


def open_model_exchange(fmu_path: str | PathLike[str], instance_name: str) -> _ME2 | _ME3:
    """A Model Exchange instance of the FMU at ``fmu_path``, of its FMI version."""
    path = Path(fmu_path)
    if not path.is_file():
        raise FileNotFoundError(f"plant FMU not found: {path}")
    md = read_model_description(str(path))
    version = str(getattr(md, "fmiVersion", "") or "")
    if version.startswith("2."):
        return _ME2(path, instance_name, md, "QuadrotorPlant")
    if version.startswith("3."):
        return _ME3(path, instance_name, md, "QuadrotorPlant")
    raise FMUInterfaceError(f"{path} is an FMI {version or '(unknown version)'} FMU")


class _NoInput:
    """fmpy's solver applies input signals in its root function; the master sets ours."""

    def apply(self, *args: Any, **kwargs: Any) -> None:
        pass


def _cvode_function(name: str, argtypes: list[Any], restype: Any = ctypes.c_int) -> Any:
    from fmpy.sundials.libraries import sundials_cvode

    f = getattr(sundials_cvode, name)
    f.argtypes = argtypes
    f.restype = restype
    return f


def _integrator(instance: _ME2 | _ME3, nx: int, nz: int, t0: float, rtol: float, h0: float) -> Any:
    """fmpy's CVode set-up (BDF, tolerances from the nominals, root functions) with right-hand
    side and root functions that call the FMU's C functions directly, CVode's diagonal Jacobian
    (the plant is not stiff at the step of the master: one extra evaluation instead of nx), a
    first step of ``h0`` after each re-initialisation, and a stop time before each advance."""
    from fmpy.sundials import CVodeSolver
    from fmpy.sundials.cvode import CV_NORMAL, CV_ROOT_RETURN, CVode, CVodeGetRootInfo, CVodeReInit
    from fmpy.sundials.libraries import sundials_nvecserial
    from fmpy.sundials.sundials_types import sunrealtype

    comp = instance.fmu.component
    raw = {k: instance.raw(v) for k, v in instance.RAW.items()}
    set_time, set_x, get_dx, get_z, get_x = raw["time"], raw["set_x"], raw["dx"], raw["z"], raw["get_x"]
    data = sundials_nvecserial.N_VGetArrayPointer_Serial
    data.argtypes = [ctypes.c_void_p]
    data.restype = ctypes.POINTER(ctypes.c_double)
    set_stop = _cvode_function("CVodeSetStopTime", [ctypes.c_void_p, sunrealtype])
    set_init_step = _cvode_function("CVodeSetInitStep", [ctypes.c_void_p, sunrealtype])
    diagonal = _cvode_function("CVDiag", [ctypes.c_void_p])
    num_steps = _cvode_function("CVodeGetNumSteps", [ctypes.c_void_p, ctypes.POINTER(ctypes.c_long)])
    failed: list[str] = []
    nst = ctypes.c_long(0)

    class Integrator(CVodeSolver):  # type: ignore[misc]
        def f(self, t: float, y: Any, ydot: Any, user_data: Any) -> int:
            if set_time(comp, t) > 1 or set_x(comp, data(y), nx) > 1 or get_dx(comp, data(ydot), nx) > 1:
                failed.append(f"{instance.RAW['dx']} at t = {t!r}")
                return -1
            return 0

        def g(self, t: float, y: Any, gout: Any, user_data: Any) -> int:
            if set_time(comp, t) > 1 or set_x(comp, data(y), nx) > 1 or get_z(comp, gout, nz) > 1:
                failed.append(f"{instance.RAW['z']} at t = {t!r}")
                return -1
            return 0

        internal_steps = 0
        """CVode's internal steps so far (its own counter restarts with every re-initialisation)."""

        def current(self) -> int:
            """CVode's steps since the last (re-)initialisation."""
            num_steps(self.cvode_mem, ctypes.byref(nst))
            return int(nst.value)

        def count(self) -> None:
            self.internal_steps += self.current()

        def reinit(self, t: float, h: float) -> None:
            """Restart at ``t`` from the FMU's states (nominals unchanged), first step ``h``."""
            self.count()
            get_x(comp, self.px, nx)
            CVodeReInit(self.cvode_mem, t, self.x)
            set_init_step(self.cvode_mem, h)

        def reset(self, time: float) -> None:  # after an event: states and nominals anew
            self.count()
            super().reset(time)

        def advance(self, t: float, target: float) -> tuple[float, bool]:
            """Integrate from ``t`` towards ``target`` (its stop time); (time reached, root found)."""
            get_x(comp, self.px, nx)
            set_stop(self.cvode_mem, target)
            tret = sunrealtype(0.0)
            flag = CVode(self.cvode_mem, target, self.x, ctypes.byref(tret), CV_NORMAL)
            if flag < 0:
                info = self.error_info or ("?", "?", "?", "?")
                raise _CVodeFailure(f"CVode flag {flag} at t = {tret.value!r}: {info[3]} ({info[1]})"
                                    + (f"; the FMU refused {failed[-1]}" if failed else ""))
            set_time(comp, tret.value)
            set_x(comp, self.px, nx)
            if flag == CV_ROOT_RETURN:
                CVodeGetRootInfo(self.cvode_mem, roots)
            return tret.value, flag == CV_ROOT_RETURN

    roots = (ctypes.c_int * max(1, nz))()
    fmu = instance.fmu
    solver = Integrator(
        nx=nx, nz=nz, get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
        get_dx=instance.derivatives(), get_z=fmu.getEventIndicators,
        get_nominals=fmu.getNominalsOfContinuousStates, set_time=fmu.setTime, input=_NoInput(),
        startTime=t0, maxStep=float("inf"), relativeTolerance=rtol, maxNumSteps=100_000)
    if diagonal(solver.cvode_mem) != 0:
        raise _CVodeFailure("CVDiag failed")
    set_init_step(solver.cvode_mem, h0)
    return solver


class PlantME:
    """The ``QuadrotorPlant`` FMU's Model Exchange interface as a plant component (see the module
    docstring): input ``thrust``, outputs :data:`~hoverload.components.PLANT_OUTPUTS`."""

    role = "plant"
    kind = "fmu"

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str = "plant",
                 relative_tolerance: float = RELATIVE_TOLERANCE) -> None:
        self.instance = open_model_exchange(fmu_path, instance_name)
        self.relative_tolerance = relative_tolerance
        self.fixed_inputs = tuple(n for n in PLANT_INPUTS if n not in PLANT_STEP_INPUTS)
        try:
            self.instance.value_references(PLANT_INPUTS + PLANT_OUTPUTS)
        except FMUInterfaceError:
            self.close()
            raise
        md = self.instance.model_description
        self.nx = int(md.numberOfContinuousStates)
        self.nz = int(md.numberOfEventIndicators or 0)
        # fmpy reads FMI 2.0's completedIntegratorStepNotNeeded into this flag as well
        self.needs_completed_step = bool(md.modelExchange.needsCompletedIntegratorStep)
        self.solver: Any = None
        self.stats = {"advances": 0, "time_events": 0, "state_events": 0}
        """Calls of CVode, and events handled, since the instance was made (CVode's internal steps
        of the current run: :attr:`internal_steps`)."""
        self.connect((ctypes.c_double * 1)(), (ctypes.c_double * len(PLANT_OUTPUTS))())

    # ---- the Component interface
    def connect(self, inputs: Any, outputs: Any) -> None:
        self._in = inputs
        self._out = outputs

    def _bind(self) -> None:
        """The fast calls on the connected arrays (after instantiation: they hold the instance)."""
        inst = self.instance
        self._set = inst.real_setter(PLANT_STEP_INPUTS, self._in)
        self._get = inst.real_getter(PLANT_OUTPUTS, self._out)

    def start(self, parameters: Mapping[str, ParamValue], start_time: float = 0.0, stop_time: float | None = None) -> None:
        inst = self.instance
        names = inst.CALL_NAMES
        start_instance(inst, parameters, start_time, stop_time)
        self._bind()
        zeros = (ctypes.c_double * len(self.fixed_inputs))()
        for setter in (inst.real_setter(self.fixed_inputs, zeros), self._set):
            if (status := setter()) > 1:
                raise inst.error(names["set_real"], status, "initialization, setting the inputs")
        inst.exit_initialization()
        self.time = start_time
        try:
            self._event_iteration()
            inst.fmu.enterContinuousTimeMode()
        except FMICallException as exc:
            raise inst.error(exc.function, exc.status, "initial event iteration") from exc
        self._make_solver(start_time, (stop_time - start_time) * 1e-3 if stop_time else 1e-3)
        if (status := self._get()) > 1:
            raise inst.error(names["get_real"], status, "after initialization, reading the outputs")

    def stepper(self) -> StepFunction:
        self._bind()
        set_, get_, names, reinit = self._set, self._get, self.instance.CALL_NAMES, self.solver.reinit

        def step(tc: float, h: float, t_next: float) -> None:
            if (status := set_()) > 1:
                raise StepFailure(self, names["set_real"], status)
            reinit(tc, h)  # the thrust jumped at tc: a first step of h (one step when it suffices)
            try:
                self._integrate(t_next)
            except FMICallException as exc:
                raise StepFailure(self, exc.function, exc.status) from None
            except _CVodeFailure as exc:
                raise StepFailure(self, names["integrate"], None, str(exc)) from None
            if (status := get_()) > 1:
                raise StepFailure(self, names["get_real"], status)

        return step

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> FMIError:
        return self.instance.error(call, status, where, detail)

    @property
    def internal_steps(self) -> int:
        """CVode's internal steps since the run's start."""
        if self.solver is None:
            return 0
        return int(self.solver.internal_steps + self.solver.current())

    def describe(self) -> str:
        md = self.instance.model_description
        return (f"QuadrotorPlant FMU {self.instance.path} (GUID {md.guid}), Model Exchange, "
                f"CVode BDF rtol {self.relative_tolerance:g}")

    def log_lines(self, min_status: int = 0) -> list[str]:
        return self.instance.log_lines(min_status)

    def close(self) -> None:
        self.solver = None
        self.instance.close()

    def __enter__(self) -> PlantME:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- events and integration
    def _event_iteration(self) -> None:
        """Event Mode's fixed-point iteration; keeps the next time event."""
        update = self.instance.update_discrete_states
        needed, terminate = True, False
        while needed and not terminate:
            needed, terminate, _, _, defined, t_event = update()
        if terminate:
            raise _CVodeFailure("the FMU asked to terminate the simulation")
        self.next_event = t_event if defined else None

    def _make_solver(self, t0: float, h0: float) -> None:
        self.solver = _integrator(self.instance, self.nx, self.nz, t0, self.relative_tolerance, h0)

    def _integrate(self, t_next: float) -> None:
        """From the current time to ``t_next``, handling every event on the way."""
        fmu, solver = self.instance.fmu, self.solver
        t = self.time
        tol = _EPS * max(1.0, abs(t_next))
        while t < t_next - tol:
            target, time_event = t_next, False
            if self.next_event is not None and self.next_event <= t_next + tol:
                target, time_event = max(self.next_event, t), True
            state_event = False
            if target > t + tol:
                t, state_event = solver.advance(t, target)
                self.stats["advances"] += 1
            else:
                t = target
                fmu.setTime(t)
            time_event = time_event and not state_event and t >= target - tol
            step_event = False
            if self.needs_completed_step:
                step_event, terminate = self.instance.completed_step()
                if terminate:
                    raise _CVodeFailure("the FMU asked to terminate the simulation")
            if time_event or state_event or step_event:
                self.stats["time_events" if time_event else "state_events"] += 1
                fmu.enterEventMode()
                self._event_iteration()
                fmu.enterContinuousTimeMode()
                solver.reset(t)  # states and nominals may have changed
        self.time = t_next if abs(t - t_next) <= tol else t


class _CVodeFailure(RuntimeError):
    """CVode gave up, or the FMU asked to terminate."""
