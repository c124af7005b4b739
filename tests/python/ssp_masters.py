"""The masters of the SSP importers, written here from their sources, on the FMUs of
``target/fmu/ClosedLoop.ssp`` and its parameter sets: what test_distribution.py (fmpy) and
test_ssp_libcosim.py (OSP libcosim) compare the importers' runs against.

* :func:`jacobi` with ``start="zero"`` and ``clock="added"`` is fmpy's ``simulate_ssp`` (FMPy
  0.3.32, ``fmpy/ssp/simulation.py``): every component steps on the connector values of the
  previous communication point and the connections are applied after all have stepped; every
  connector starts at 0.0; the time is advanced by repeated addition of h.
* ``start="initialised"`` starts from the FMUs' initial outputs instead (the controller
  initialised with the plant's initial outputs, its first thrust handed to the plant).
* ``clock="nanoseconds"`` is libcosim's clock (``cosim/time.hpp``): time points are integer
  nanoseconds, t_k = k h exactly, and each step is passed as the difference of the two doubles,
  h_k = double(t_{k+1}) - double(t_k) (``to_double_duration``), which differs from h by up to an
  ulp of t. With ``start="initialised"`` it is libcosim's ``fixed_step_algorithm`` (a Jacobi
  master that propagates initial values through N = 2 iterations in Initialization Mode before
  leaving it).
* :func:`gauss_seidel` is the project's master (SPEC section 4).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd

REPO_ROOT = Path(__file__).resolve().parents[2]
H = 1e-3  # the communication step of the SSP [s]
SENSED = ("z", "vz", "phi", "theta")
CTRL_OUT = ("thrust", "m_hat", "d_hat", "s", "e")
PLANT_OUT = ("z", "vz", "az", "phi", "theta", "mass", "d")


class Fmu:
    """One FMU instance through fmpy's FMU2Slave, variables by name."""

    def __init__(self, fmu: Path, name: str) -> None:
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(fmu)),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate()

    def set(self, names, values) -> None:
        self.slave.setReal([self.vr[n] for n in names], [float(x) for x in values])

    def get(self, names) -> list[float]:
        return self.slave.getReal([self.vr[n] for n in names])

    def free(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


def parameters(ssp: Path) -> dict[str, dict[str, float]]:
    """The parameter set bound on each component of the SSP, {component: {variable: value}}."""
    ssd = read_ssd(str(ssp))
    return {
        c.name: {
            p.name: float(p.value)
            for b in c.parameterBindings
            for pset in b.parameterValues
            for p in pset.parameters
        }
        for c in ssd.system.elements
    }


def fmus() -> tuple[Path, Path]:
    return (
        REPO_ROOT / "target" / "fmu" / "AltitudeController.fmu",
        REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu",
    )


def _nanosecond_clock(k: int) -> float:
    """libcosim's time point k h as a double: integer nanoseconds over 1e9."""
    return (k * round(H * 1e9)) / 1e9


def clock_of(clock: str) -> tuple[Callable[[int, float], float], Callable[[int], float]]:
    """(next time point from (k, t_k), step size passed at step k) of a master's clock."""
    if clock == "added":
        return (lambda k, t: t + H), (lambda k: H)
    if clock == "nanoseconds":
        return (
            lambda k, t: _nanosecond_clock(k + 1),
            lambda k: _nanosecond_clock(k + 1) - _nanosecond_clock(k),
        )
    raise ValueError(clock)


def jacobi(
    ssp: Path, stop: float, start: str, clock: str, integers: dict | None = None
) -> dict[str, np.ndarray]:
    """A Jacobi master over [0, stop) (see the module docstring for ``start`` and ``clock``);
    ``integers`` ({component: {variable: value}}) are set besides the bound (Real) values."""
    params = parameters(ssp)
    advance, step = clock_of(clock)
    cpath, ppath = fmus()
    ctrl, plant = Fmu(cpath, "controller"), Fmu(ppath, "plant")
    for f, name in ((ctrl, "controller"), (plant, "plant")):
        f.slave.setupExperiment(startTime=0.0)
        f.set(params[name].keys(), params[name].values())
        for var, value in (integers or {}).get(name, {}).items():
            f.slave.setInteger([f.vr[var]], [value])
    plant.slave.enterInitializationMode()
    plant.slave.exitInitializationMode()
    ctrl.slave.enterInitializationMode()
    if start == "initialised":
        ctrl.set(SENSED, plant.get(SENSED))
    ctrl.slave.exitInitializationMode()
    if start == "zero":
        sensed, thrust = [0.0] * 4, 0.0
    else:
        sensed, thrust = plant.get(SENSED), ctrl.get(["thrust"])[0]
    rows = []
    time, k = 0.0, 0
    n = round(stop / H)
    while k < n:
        h = step(k)
        ctrl.set(SENSED, sensed)
        ctrl.slave.doStep(currentCommunicationPoint=time, communicationStepSize=h)
        u = ctrl.get(CTRL_OUT)
        plant.set(["thrust"], [thrust])
        plant.slave.doStep(currentCommunicationPoint=time, communicationStepSize=h)
        y = plant.get(PLANT_OUT)
        thrust, sensed = u[0], [y[0], y[1], y[3], y[4]]  # connections after all steps
        rows.append([time, *u, *y])
        time = advance(k, time)
        k += 1
    ctrl.free()
    plant.free()
    return columns(rows)


def gauss_seidel(ssp: Path, stop: float) -> dict[str, np.ndarray]:
    """S2 with the project's master (SPEC section 4): controller first, its thrust applied to
    the plant over the same step."""
    params = parameters(ssp)
    cpath, ppath = fmus()
    ctrl, plant = Fmu(cpath, "controller"), Fmu(ppath, "plant")
    plant.slave.setupExperiment(startTime=0.0)
    plant.slave.enterInitializationMode()
    plant.set(params["plant"].keys(), params["plant"].values())
    plant.slave.exitInitializationMode()
    ctrl.slave.setupExperiment(startTime=0.0)
    ctrl.slave.enterInitializationMode()
    ctrl.set(params["controller"].keys(), params["controller"].values())
    ctrl.set(SENSED, plant.get(SENSED))
    ctrl.slave.exitInitializationMode()
    rows = []
    for k in range(round(stop / H)):
        tc = k * H
        ctrl.set(SENSED, plant.get(SENSED))
        ctrl.slave.doStep(currentCommunicationPoint=tc, communicationStepSize=H)
        u = ctrl.get(CTRL_OUT)
        plant.set(["thrust"], u[:1])
        plant.slave.doStep(currentCommunicationPoint=tc, communicationStepSize=H)
        rows.append([tc, *u, *plant.get(PLANT_OUT)])
    ctrl.free()
    plant.free()
    return columns(rows)


def columns(rows) -> dict[str, np.ndarray]:
    """Rows of (time, controller outputs, plant outputs) as named columns; each row holds the
    outputs at the end of the step that starts at its time."""
    a = np.array(rows)
    names = ["time", *(f"controller.{n}" for n in CTRL_OUT), *(f"plant.{n}" for n in PLANT_OUT)]
    return {n: a[:, i] for i, n in enumerate(names)}
