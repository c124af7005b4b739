"""The one stepping interface of the master: the controller FMU, the plant FMU, the Python plant.

A :class:`Component` reads its per-step inputs from, and writes its outputs into, arrays the
master hands it once (:meth:`Component.connect`: views into the master's row buffer), so the
master's loop only sets what no component computes (the noisy measurements, the reference) and
calls each component's step::

    comp.connect(inputs, outputs)           # ctypes double arrays (views into one row)
    comp.start(parameters, 0.0, t_end)      # (re)initialise; outputs hold the initial values
    step = comp.stepper()                   # step(tc, h, t_next), raises StepFailure
    ...
    comp.close()

:class:`FMUComponent` is any Co-Simulation FMU with real inputs, real and Boolean outputs; it
gets its instance from :func:`hoverload.fmi.open_instance`, which chooses the class of the FMU's
FMI version, and uses only that instance's bound fast calls, so nothing here depends on the FMI
version.  A started FMU component is reused by the next :meth:`~Component.start` through
``fmi2Reset`` (a campaign keeps its instances across runs).  :class:`ControllerFMU` and
:class:`PlantFMU` fix the names of SPEC section 3; :class:`PythonPlant` is the pure-Python plant of
:mod:`hoverload.plant` behind the same interface.
"""

from __future__ import annotations

import ctypes
from os import PathLike
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Mapping, Protocol, Sequence

from .fmi import FMIError, FMUInstance, FMUInterfaceError, ParamValue, SimulationError, open_instance
from .plant import PlantParameters, PlantStepError, QuadrotorPlant

__all__ = [
    "CONTROLLER_INPUTS",
    "CONTROLLER_REAL_OUTPUTS",
    "CONTROLLER_BOOLEAN_OUTPUTS",
    "PLANT_INPUTS",
    "PLANT_STEP_INPUTS",
    "PLANT_OUTPUTS",
    "Component",
    "StepFailure",
    "StepFunction",
    "FMUComponent",
    "ControllerFMU",
    "PlantFMU",
    "PythonPlant",
]

CONTROLLER_INPUTS: tuple[str, ...] = ("z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta")
"""Real inputs of the controller FMU, in the order :meth:`ControllerFMU.set_inputs` takes them."""
CONTROLLER_REAL_OUTPUTS: tuple[str, ...] = ("thrust", "m_hat", "d_hat", "s", "e")
"""Real outputs of the controller FMU, in the order :meth:`ControllerFMU.outputs` returns them."""
CONTROLLER_BOOLEAN_OUTPUTS: tuple[str, ...] = ("saturated",)
"""Boolean outputs of the controller FMU."""
PLANT_INPUTS: tuple[str, ...] = ("thrust", "tau_x", "tau_y", "tau_z", "d_ext")
"""Real inputs of the plant (SPEC section 3)."""
PLANT_STEP_INPUTS: tuple[str, ...] = ("thrust",)
"""Plant inputs the altitude master sets every step; the others stay 0 (no torque, no d_ext)."""
PLANT_OUTPUTS: tuple[str, ...] = ("z", "vz", "az", "mass", "d", "phi", "theta")
"""Plant outputs the master reads each step (SPEC section 3 names)."""

StepFunction = Callable[[float, float, float], None]
"""``step(tc, h, t_next)``: one communication step ``[tc, tc + h]`` (``t_next``: the grid's next
point, which is ``tc + h`` up to rounding; a plant that keeps its own clock lands on it exactly)."""

Array = Any  # a ctypes array of c_double (or a view into one)


class StepFailure(Exception):
    """A step failed; :meth:`Component.error` turns it into an error that names the step."""

    def __init__(self, component: Component, call: str, status: int | None, detail: str = "") -> None:
        super().__init__(call)
        self.component = component
        self.call = call
        self.status = status
        self.detail = detail


class Component(Protocol):
    """What the master drives (see the module docstring)."""

    def connect(self, inputs: Array, outputs: Array) -> None: ...

    def start(self, parameters: Mapping[str, ParamValue], start_time: float, stop_time: float | None) -> None: ...

    def stepper(self) -> StepFunction: ...

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> SimulationError: ...

    def describe(self) -> str: ...

    def log_lines(self, min_status: int = 0) -> list[str]: ...

    def close(self) -> None: ...


def _view(array: Array, start: int, n: int) -> Array:
    """``n`` doubles of ``array`` from item ``start``, sharing its memory."""
    return (ctypes.c_double * n).from_buffer(array, start * ctypes.sizeof(ctypes.c_double))


# ---------------------------------------------------------------------------------- FMUs
def start_instance(inst, parameters: Mapping[str, ParamValue], start_time: float, stop_time: float | None) -> None:  # type: ignore[no-untyped-def]
    """Instantiate ``inst`` (or reset a used one) and set ``parameters``, refusing unknown names:
    the start both FMU components (CS here, the ME plant in plant_me.py) share."""
    if inst.instantiated:
        inst.reset(start_time, stop_time)
    else:
        inst.instantiate(start_time, stop_time)
    unknown = [n for n in parameters if n not in inst.variables]
    if unknown:
        raise FMUInterfaceError(f"{inst.path.name} has no parameter(s) {', '.join(unknown)} (SPEC section 3)")
    inst.set_parameters(parameters)


class FMUComponent:
    """A Co-Simulation FMU as a :class:`Component`.

    ``inputs`` are set from the connected input array before every step; ``fixed_inputs`` are set
    once, to 0, at initialisation.  The connected output array takes the real outputs, then the
    Boolean ones (as 0.0 / 1.0).
    """

    model_identifier: str | None = None
    role = "FMU"

    def __init__(
        self,
        fmu_path: str | PathLike[str],
        instance_name: str,
        inputs: tuple[str, ...],
        real_outputs: tuple[str, ...],
        bool_outputs: tuple[str, ...] = (),
        fixed_inputs: tuple[str, ...] = (),
    ) -> None:
        if not Path(fmu_path).is_file():
            raise FileNotFoundError(f"{self.role} FMU not found: {fmu_path}")
        self.instance: FMUInstance = open_instance(fmu_path, instance_name, self.model_identifier)
        self.inputs, self.real_outputs, self.bool_outputs = inputs, real_outputs, bool_outputs
        self.fixed_inputs = fixed_inputs
        try:
            self.instance.value_references(inputs + real_outputs + bool_outputs + fixed_inputs)
        except FMUInterfaceError:
            self.close()
            raise
        self.connect((ctypes.c_double * len(inputs))(), (ctypes.c_double * (len(real_outputs) + len(bool_outputs)))())

    # ---- the Component interface
    def connect(self, inputs: Array, outputs: Array) -> None:
        """Read the inputs from ``inputs``, write the outputs (reals, then Booleans) into ``outputs``."""
        self._in = inputs
        self._out = outputs
        self._real_out = _view(outputs, 0, len(self.real_outputs))
        self._bound = False

    def start(self, parameters: Mapping[str, ParamValue], start_time: float = 0.0, stop_time: float | None = None) -> None:
        """Instantiate (or ``fmi2Reset`` a used instance), set ``parameters`` and the inputs, leave
        initialization mode and read the initial outputs."""
        inst = self.instance
        start_instance(inst, parameters, start_time, stop_time)
        self._bind()
        if self.fixed_inputs:
            zeros = (ctypes.c_double * len(self.fixed_inputs))()
            if (status := inst.real_setter(self.fixed_inputs, zeros)()) > 1:
                raise inst.error(inst.CALLS["set_real"], status, "initialization, setting the inputs")
        if (status := self._set()) > 1:
            raise inst.error(inst.CALLS["set_real"], status, "initialization, setting the inputs")
        inst.exit_initialization()
        self._read("after initialization, reading the outputs")

    def stepper(self) -> StepFunction:
        """The step as a closure over the bound calls and arrays (no attribute look-ups per step)."""
        self._bind()
        set_, do_step, tail, get_, getb = self._set, self._do_step, self._step_tail, self._get, self._getb
        bools, out, nr, nb = self._bools, self._out, len(self.real_outputs), len(self.bool_outputs)
        calls = self.instance.CALLS
        c_set, c_step, c_get, c_getb = calls["set_real"], calls["do_step"], calls["get_real"], calls["get_boolean"]

        def step(tc: float, h: float, t_next: float) -> None:
            if (status := set_()) > 1:
                raise StepFailure(self, c_set, status)
            if (status := do_step(tc, h, *tail)) > 1:
                raise StepFailure(self, c_step, status)
            if (status := get_()) > 1:
                raise StepFailure(self, c_get, status)

        def step_with_flag(tc: float, h: float, t_next: float) -> None:
            if (status := set_()) > 1:
                raise StepFailure(self, c_set, status)
            if (status := do_step(tc, h, *tail)) > 1:
                raise StepFailure(self, c_step, status)
            if (status := get_()) > 1:
                raise StepFailure(self, c_get, status)
            if (status := getb()) > 1:
                raise StepFailure(self, c_getb, status)
            out[nr] = bools[0]

        def step_with_flags(tc: float, h: float, t_next: float) -> None:
            step_with_flag(tc, h, t_next)
            for j in range(1, nb):
                out[nr + j] = bools[j]

        return step if nb == 0 else step_with_flag if nb == 1 else step_with_flags

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> FMIError:
        return self.instance.error(call, status, where, detail)

    def describe(self) -> str:
        return f"{self.instance.model_description.coSimulation.modelIdentifier} FMU {self.instance.path} (GUID {self.guid})"

    def log_lines(self, min_status: int = 0) -> list[str]:
        return self.instance.log_lines(min_status)

    def close(self) -> None:
        self.instance.close()

    # ---- helpers
    @property
    def guid(self) -> str:
        return str(self.instance.model_description.guid)

    @property
    def path(self) -> Path:
        return self.instance.path

    def _bind(self) -> None:
        """Bind the fast calls to the connected arrays (once per connect and instance)."""
        if self._bound:
            return
        inst = self.instance
        self._set = inst.real_setter(self.inputs, self._in)
        self._get = inst.real_getter(self.real_outputs, self._real_out)
        self._getb, self._bools = inst.bool_getter(self.bool_outputs) if self.bool_outputs else (None, ())
        self._do_step, self._step_tail = inst.step_call()
        self._bound = True

    def _read(self, where: str) -> None:
        inst = self.instance
        if (status := self._get()) > 1:
            raise inst.error(inst.CALLS["get_real"], status, where)
        if self.bool_outputs:
            if (status := self._getb()) > 1:
                raise inst.error(inst.CALLS["get_boolean"], status, where)
            for j, b in enumerate(self._bools):
                self._out[len(self.real_outputs) + j] = b

    def get(self, name: str) -> float | int | bool | str:
        """Any variable by name (slow path, for parameters and checks)."""
        return self.instance.get(name)

    def set_parameter(self, name: str, value: ParamValue) -> None:
        """Set one parameter by its FMI name, with the FMI type of its declaration."""
        self.instance.set_variable(name, value, ("parameter",))

    def __enter__(self) -> FMUComponent:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


class ControllerFMU(FMUComponent):
    """One instance of the ``AltitudeController`` FMU: inputs :data:`CONTROLLER_INPUTS` (in the order
    the connected array holds them, default as listed), outputs :data:`CONTROLLER_REAL_OUTPUTS` then
    ``saturated``.  Also usable by hand::

        with ControllerFMU(path) as ctrl:
            ctrl.initialize({"law": 1}, inputs=(0, 0, 5, 0, 0, 0, 0))
            ctrl.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
            ctrl.do_step(tc, h)
            thrust, m_hat, d_hat, s, e, saturated = ctrl.outputs()
    """

    model_identifier = "AltitudeController"
    role = "controller"

    def __init__(
        self, fmu_path: str | PathLike[str], instance_name: str = "controller", input_order: tuple[str, ...] = CONTROLLER_INPUTS
    ) -> None:
        if sorted(input_order) != sorted(CONTROLLER_INPUTS):
            raise ValueError(f"input_order must order {', '.join(CONTROLLER_INPUTS)}")
        super().__init__(fmu_path, instance_name, input_order, CONTROLLER_REAL_OUTPUTS, CONTROLLER_BOOLEAN_OUTPUTS)

    def initialize(self, parameters: Mapping[str, ParamValue] | None = None, inputs: Sequence[float] | None = None,
                   start_time: float = 0.0, stop_time: float | None = None) -> None:
        """:meth:`start` with ``inputs`` (the seven :data:`CONTROLLER_INPUTS` in order, default 0);
        enumeration parameters accept their item name (``"stsmc"``) or value (``2``)."""
        self._store_inputs(inputs or (0.0,) * 7)
        self.start(parameters or {}, start_time, stop_time)

    def set_inputs(self, z: float, vz: float, z_ref: float, vz_ref: float, az_ref: float, phi: float, theta: float) -> None:
        """Set the seven real inputs (one ``fmi2SetReal``)."""
        self._store_inputs((z, vz, z_ref, vz_ref, az_ref, phi, theta))
        if (status := self._set()) > 1:
            raise self.error(self.instance.CALLS["set_real"], status, "setting the inputs")

    def do_step(self, tc: float, h: float) -> None:
        """``fmi2DoStep(tc, h)``: sample at ``tc``, then advance the estimators to ``tc + h``."""
        if (status := self._do_step(tc, h, *self._step_tail)) > 1:
            raise self.error(self.instance.CALLS["do_step"], status, f"doStep(tc={tc!r}, h={h!r})")

    def outputs(self) -> tuple[float, float, float, float, float, bool]:
        """``(thrust, m_hat, d_hat, s, e, saturated)`` as the FMU holds them now."""
        self._read("reading the outputs")
        o = self._out
        return o[0], o[1], o[2], o[3], o[4], bool(o[5])

    def _store_inputs(self, values: Sequence[float]) -> None:
        by_name = dict(zip(CONTROLLER_INPUTS, values))
        for j, name in enumerate(self.inputs):
            self._in[j] = float(by_name[name])


class PlantFMU(FMUComponent):
    """One instance of the ``QuadrotorPlant`` FMU: input ``thrust``, outputs :data:`PLANT_OUTPUTS`."""

    model_identifier = "QuadrotorPlant"
    role = "plant"
    kind = "fmu"

    def __init__(self, fmu_path: str | PathLike[str], instance_name: str = "plant") -> None:
        fixed = tuple(n for n in PLANT_INPUTS if n not in PLANT_STEP_INPUTS)
        super().__init__(fmu_path, instance_name, PLANT_STEP_INPUTS, PLANT_OUTPUTS, fixed_inputs=fixed)

    def describe(self) -> str:
        return f"QuadrotorPlant FMU {self.path} (GUID {self.guid})"


# ---------------------------------------------------------------------------------- Python plant
class PythonPlant:
    """The pure-Python plant of :mod:`hoverload.plant` as a :class:`Component`.

    Parameters are those of SPEC section 3 (:class:`~hoverload.plant.PlantParameters`; unknown
    names are refused).  The plant is created at :meth:`start` with the initial thrust input, as
    the FMU takes it when it leaves initialization mode.  Outputs as the FMU's
    (:data:`PLANT_OUTPUTS`): ``az`` is z'' at the communication point with the thrust acting there
    and the held inputs, 0 while resting on the ground (decided at vz = 0, as the plant does).
    ``tau_x = tau_y = tau_z = d_ext = 0``: the altitude master applies no torque.  A step the plant
    refuses (:class:`~hoverload.plant.PlantStepError`) is a :class:`StepFailure`.
    """

    kind = "python"

    def __init__(self, parameters: Mapping[str, ParamValue] | None = None) -> None:
        self.parameters = PlantParameters.from_mapping(dict(parameters or {}))
        self.plant: QuadrotorPlant | None = None
        self.connect((ctypes.c_double * 1)(), (ctypes.c_double * len(PLANT_OUTPUTS))())

    def connect(self, inputs: Array, outputs: Array) -> None:
        self._in = inputs
        self._out = outputs

    def start(self, parameters: Mapping[str, ParamValue] | None, start_time: float = 0.0, stop_time: float | None = None) -> None:
        """Create the plant with the thrust of the input array; the outputs land in the output array."""
        if parameters is not None:
            self.parameters = PlantParameters.from_mapping(dict(parameters))
        self.plant = QuadrotorPlant(self.parameters, thrust=float(self._in[0]), start_time=start_time)
        self._write_outputs()

    def stepper(self) -> StepFunction:
        plant, thrust, write = self.plant, self._in, self._write_outputs
        assert plant is not None, "start() first"

        def step(tc: float, h: float, t_next: float) -> None:
            try:
                plant.advance(tc, t_next, thrust[0])
            except PlantStepError as exc:
                raise StepFailure(self, "QuadrotorPlant.advance", None, str(exc)) from None
            write()

        return step

    def error(self, call: str, status: int | None, where: str, detail: str = "") -> SimulationError:
        return SimulationError(f"the Python plant refused {where}: {detail} (the QuadrotorPlant FMU answers fmi2Discard here)")

    def _write_outputs(self) -> None:
        plant = self.plant
        assert plant is not None
        t = plant.t
        out = self._out
        z, vz = plant.z, plant.vz
        mass = plant.mass(t)
        acting = plant.thrust_actual
        if self.parameters.ground and z <= 0.0 and vz <= 0.0 and plant.acceleration(t, 0.0, acting, mass) <= 0.0:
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
