"""The controller FMU in closed loop, step by step against reference_controller.py.

A tiny RK4 altitude plant written here (independent of hoverload.plant) closes the loop with the
FMU's thrust; a Gauss-Seidel master written here (independent of hoverload.master) drives the FMU
through fmpy.  At every step the reference transcription of SPEC section 1 receives exactly the
inputs the FMU received, and thrust, m_hat, d_hat, s, e, z_hat and vz_hat must agree to 1e-6
relative to max(1, |value|) (saturated must agree wherever the command is not at a limit to that
tolerance). The outputs after exitInitializationMode are compared too. Both sides run SPEC v3's
defaults (the observer of SPEC 2.i on); the v2 law on the raw inputs is ``observer=off``.
"""

from __future__ import annotations

import ctypes
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from reference_controller import ReferenceController

TOL = 1e-6
INPUTS = ("z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta")
OUTPUTS = ("thrust", "m_hat", "d_hat", "s", "e", "z_hat", "vz_hat")
NOUT = len(OUTPUTS)
LRSMC, STSMC = 1, 2


class TinyPlant:
    """z'' = F/m(t) - g - kd*vz/m(t); RK4 at <= 1 ms; resting on the ground if it cannot lift.

    F is the commanded thrust limited to [0, thrust_max], or, with ``motor_tau`` > 0, the state of
    the first-order lag F' = (command - F)/motor_tau (integrated exactly over each sub-step, F
    starting at the first command), a crude stand-in for a motor: the tests below only need the
    loop to fly like E1, since the controller is compared with the reference on its own inputs.
    """

    def __init__(self, z: float, mass: float, events: tuple[tuple[float, float], ...] = (),
                 thrust_max: float = math.inf, motor_tau: float = 0.0) -> None:
        self.z, self.vz, self.m0, self.events = z, 0.0, mass, events
        self.g, self.kd = 9.8, 0.010
        self.thrust_max, self.motor_tau = thrust_max, motor_tau
        self.force: float | None = None

    def mass(self, t: float) -> float:
        return self.m0 + sum(dm for te, dm in self.events if te <= t + 1e-9)

    def advance(self, t: float, h: float, thrust: float) -> None:
        m = self.mass(t)  # events fall on communication points in these tests
        command = min(max(thrust, 0.0), self.thrust_max)
        n = max(1, math.ceil(h / 1e-3 - 1e-9))
        dt = h / n
        z, v = self.z, self.vz
        if self.force is None or self.motor_tau <= 0.0:
            self.force = command
        for _ in range(n):
            u = self.force
            if self.motor_tau > 0.0:  # mean force of the exact lag solution over the sub-step
                decay = math.exp(-dt / self.motor_tau)
                u = command + (self.force - command) * self.motor_tau / dt * (1.0 - decay)
                self.force = command + (self.force - command) * decay
            f = lambda v_: u / m - self.g - self.kd * v_ / m  # noqa: E731
            if z <= 0.0 and v <= 0.0 and u / m - self.g <= 0.0:
                z, v = 0.0, 0.0
                continue
            k1 = f(v)
            k2 = f(v + dt / 2 * k1)
            k3 = f(v + dt / 2 * k2)
            k4 = f(v + dt * k3)
            z += dt / 6 * (v + 2 * (v + dt / 2 * k1) + 2 * (v + dt / 2 * k2) + (v + dt * k3))
            v += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if z < 0.0:
                z, v = 0.0, 0.0
        self.z, self.vz = z, v


@dataclass
class Case:
    name: str
    duration: float
    z_start: float
    z_ref: float
    events: tuple[tuple[float, float], ...] = ()
    params: dict[str, Any] = field(default_factory=dict)
    mass: float = 2.0
    z_ref_steps: tuple[tuple[float, float], ...] = ()
    """Later reference changes ``(t_from, z_ref)``; before the first, ``z_ref``."""
    thrust_max: float = math.inf
    """The plant's lift limit [N]."""
    motor_tau: float = 0.0
    noise: tuple[int, float, float] | None = None
    """(seed, sigma_z, sigma_vz): Gaussian noise added to the controller's z and vz each step."""

    def reference(self, t: float) -> float:
        z_ref = self.z_ref
        for t_from, value in self.z_ref_steps:
            if t >= t_from - 1e-9:
                z_ref = value
        return z_ref


S1A = Case("S1a", 20.0, 0.0, 5.0)
S2 = Case("S2", 60.0, 5.0, 5.0, ((20.0, 1.0), (40.0, -0.5)), {"m_hat_start": 2.0})


@dataclass
class Flight:
    fmu: np.ndarray  # (n, NOUT): OUTPUTS
    ref: np.ndarray
    fmu_sat: np.ndarray
    ref_sat: np.ndarray
    raw: np.ndarray
    inputs: np.ndarray  # (n, 3): z, vz as the controller received them, z_ref
    init_fmu: tuple[float, ...]
    init_ref: tuple[float, ...]
    params: dict[str, Any]
    held_steps: int = 0
    """Steps on which the reference's anti-windup rule held its estimates (or I)."""


def set_parameter(fmu: FMU2Slave, variables: dict[str, Any], name: str, value: Any) -> None:
    var = variables[name]
    assert var.causality == "parameter", f"{name} must be a parameter"
    if var.type == "Real":
        fmu.setReal([var.valueReference], [float(value)])
    elif var.type in ("Integer", "Enumeration"):
        fmu.setInteger([var.valueReference], [int(value)])
    elif var.type == "Boolean":
        fmu.setBoolean([var.valueReference], [bool(value)])
    else:
        raise AssertionError(f"unexpected type {var.type} of {name}")


def fly(fmu_path: Path, case: Case, law: int, h: float, extra: dict[str, Any] | None = None,
        duration: float | None = None) -> Flight:
    params: dict[str, Any] = {"law": law, **case.params, **(extra or {})}
    total = case.duration if duration is None else duration
    n = int(round(total / h))
    md = read_model_description(str(fmu_path))
    variables = {v.name: v for v in md.modelVariables}
    unzip = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="closed_loop_test")
    in_vr = (ctypes.c_uint * 7)(*(variables[v].valueReference for v in INPUTS))
    in_val = (ctypes.c_double * 7)()
    out_vr = (ctypes.c_uint * NOUT)(*(variables[v].valueReference for v in OUTPUTS))
    out_val = (ctypes.c_double * NOUT)()
    sat_vr = (ctypes.c_uint * 1)(variables["saturated"].valueReference)
    sat_val = (ctypes.c_int * 1)()
    plant = TinyPlant(case.z_start, case.mass, case.events, case.thrust_max, case.motor_tau)
    if case.noise is None:
        noise = np.zeros((n + 1, 2))
    else:
        rng = np.random.default_rng(case.noise[0])
        noise = rng.standard_normal((n + 1, 2)) * np.array(case.noise[1:])
    ref = ReferenceController(dict(params))
    fmu_out = np.empty((n, NOUT))
    ref_out = np.empty((n, NOUT))
    fmu_sat = np.empty(n, dtype=bool)
    ref_sat = np.empty(n, dtype=bool)
    raw = np.empty(n)
    inputs = np.empty((n, 3))
    c = None
    try:
        fmu.instantiate()
        c = fmu.component
        fmu.setupExperiment(startTime=0.0, stopTime=n * h)
        fmu.enterInitializationMode()
        for name, value in params.items():
            set_parameter(fmu, variables, name, value)
        first = (plant.z + noise[0, 0], plant.vz + noise[0, 1], case.reference(0.0), 0.0, 0.0, 0.0, 0.0)
        in_val[:] = list(first)
        fmu.fmi2SetReal(c, in_vr, 7, in_val)
        fmu.exitInitializationMode()
        fmu.fmi2GetReal(c, out_vr, NOUT, out_val)
        fmu.fmi2GetBoolean(c, sat_vr, 1, sat_val)
        init_fmu = (*out_val, bool(sat_val[0]))
        ref.set_inputs(*first)
        r0 = ref.initialize()
        init_ref = (*(getattr(r0, name) for name in OUTPUTS), r0.saturated)
        set_real, do_step, get_real, get_bool = fmu.fmi2SetReal, fmu.fmi2DoStep, fmu.fmi2GetReal, fmu.fmi2GetBoolean
        for k in range(n):
            tc = k * h
            z_ref = case.reference(tc)
            z, vz = plant.z + noise[k + 1, 0], plant.vz + noise[k + 1, 1]
            in_val[0] = z
            in_val[1] = vz
            in_val[2] = z_ref
            set_real(c, in_vr, 7, in_val)
            do_step(c, tc, h, 1)
            get_real(c, out_vr, NOUT, out_val)
            get_bool(c, sat_vr, 1, sat_val)
            ref.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
            r = ref.step(tc, h)
            thrust = out_val[0]
            fmu_out[k] = out_val
            ref_out[k] = (r.thrust, r.m_hat, r.d_hat, r.s, r.e, r.z_hat, r.vz_hat)
            fmu_sat[k] = bool(sat_val[0])
            ref_sat[k] = r.saturated
            raw[k] = r.raw
            inputs[k] = (z, vz, z_ref)
            plant.advance(tc, h, thrust)
        fmu.terminate()
    finally:
        if c is not None:
            fmu.freeInstance()
        else:
            fmu.freeLibrary()
        shutil.rmtree(unzip, ignore_errors=True)
    return Flight(fmu_out, ref_out, fmu_sat, ref_sat, raw, inputs, init_fmu, init_ref, params, ref.held_steps)


def assert_agree(flight: Flight, h: float, tol: float = TOL) -> None:
    TOL = tol  # noqa: N806 (the module's tolerance unless a test asks for a tighter one)
    a, b = flight.fmu, flight.ref
    for j in range(NOUT):
        x, y = flight.init_fmu[j], flight.init_ref[j]
        assert abs(x - y) <= TOL * max(1.0, abs(y)), (
            f"after exitInitializationMode {OUTPUTS[j]}: FMU {x!r}, reference {y!r}"
        )
    assert flight.init_fmu[NOUT] == flight.init_ref[NOUT], "saturated after exitInitializationMode"
    bad = np.abs(a - b) > TOL * np.maximum(1.0, np.abs(b))
    if bad.any():
        k, j = map(int, np.argwhere(bad)[0])
        raise AssertionError(
            f"step {k} (tc={k * h:.6g} s), {OUTPUTS[j]}: FMU {a[k, j]!r}, reference {b[k, j]!r} "
            f"(inputs z={flight.inputs[k, 0]!r}, vz={flight.inputs[k, 1]!r}; {int(bad.any(axis=1).sum())} "
            f"steps disagree; parameters {flight.params})"
        )
    p = ReferenceController(dict(flight.params)).p
    near_limit = (np.abs(flight.raw - p["thrust_min"]) <= TOL * np.maximum(1.0, np.abs(flight.raw))) | (
        np.abs(flight.raw - p["thrust_max"]) <= TOL * np.maximum(1.0, np.abs(flight.raw))
    )
    wrong = (flight.fmu_sat != flight.ref_sat) & ~near_limit
    if wrong.any():
        k = int(np.argmax(wrong))
        raise AssertionError(
            f"step {k}: saturated FMU {flight.fmu_sat[k]}, reference {flight.ref_sat[k]} (raw {flight.raw[k]!r})"
        )


# ---------------------------------------------------------------- S1a and S2, both laws
@pytest.mark.parametrize("law", [LRSMC, STSMC], ids=["lrsmc", "stsmc"])
@pytest.mark.parametrize("case", [S1A, S2], ids=lambda c: c.name)
def test_full_scenario_1ms(controller_fmu: Path, case: Case, law: int) -> None:
    flight = fly(controller_fmu, case, law, 1e-3)
    assert_agree(flight, 1e-3)
    # the loop really flew: S1a reaches the reference, S2 sees the load events
    z = flight.inputs[:, 0]
    assert abs(z[-1] - 5.0) < 0.05
    if case is S2:
        assert np.max(np.abs(z[20000:30000] - 5.0)) > 1e-3
        if law == LRSMC:
            assert flight.fmu[-1, 1] == pytest.approx(2.5, abs=0.05)  # m_hat learnt the new mass


@pytest.mark.parametrize("law", [LRSMC, STSMC], ids=["lrsmc", "stsmc"])
@pytest.mark.parametrize("case", [S1A, S2], ids=lambda c: c.name)
def test_full_scenario_10ms(controller_fmu: Path, case: Case, law: int) -> None:
    flight = fly(controller_fmu, case, law, 1e-2)
    assert_agree(flight, 1e-2)


# ---------------------------------------------------------------- variants
STEP_05 = Case("S1p-like", 2.0, 0.0, 0.5)
HOVER_LOAD = Case("hover+load", 3.0, 5.0, 5.0, ((0.5, 1.0),))
# Hover released 0.2 m above the setpoint, +1 kg at 1 s: |e| is large enough for the printed and
# the exact derivative term to differ clearly (at exact hover e = 0 and both are 0).
HOVER_HIGH = Case("hover-0.2m-high+load", 3.0, 5.2, 5.0, ((1.0, 1.0),))


VARIANTS = [
    pytest.param(STEP_05, {"adaptation": 2}, {"adaptation": 1}, id="always-S1p"),
    pytest.param(HOVER_HIGH, {"derivative_form": 2}, {"derivative_form": 1}, id="printed-hover"),
    pytest.param(HOVER_LOAD, {"p": 3.0, "q": 1.0}, {"p": 1.0, "q": 3.0}, id="r1/3-hover"),
    pytest.param(STEP_05, {"p": 3.0, "q": 1.0}, {"p": 1.0, "q": 3.0}, id="r1/3-step"),
    pytest.param(HOVER_LOAD, {"adaptation": 3}, {"adaptation": 1}, id="off-hover"),
    pytest.param(STEP_05, {"thrust_max": 25.0, "m_hat_start": 2.2, "d_hat_start": 0.3},
                 {"thrust_max": 1e6}, id="limit-and-starts"),
    pytest.param(HOVER_LOAD, {"m_hat_max": 2.3, "gamma1": 3.0, "k1": 5.0}, {"m_hat_max": 1000.0}, id="clamp"),
]


@pytest.mark.parametrize("case, extra, other", VARIANTS)
def test_variant(controller_fmu: Path, case: Case, extra: dict[str, Any], other: dict[str, Any]) -> None:
    flight = fly(controller_fmu, case, LRSMC, 1e-3, extra)
    assert_agree(flight, 1e-3)
    # The comparison can tell the variant from the setting it replaces: the reference with the
    # other setting, fed the same inputs, must disagree with the FMU somewhere.
    wrong = ReferenceController({"law": LRSMC, **case.params, **extra, **other})
    dev = 0.0
    for k, (z, vz, z_ref) in enumerate(flight.inputs):
        wrong.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
        r = wrong.step(k * 1e-3, 1e-3)
        dev = max(dev, abs(r.thrust - flight.fmu[k, 0]) / max(1.0, abs(flight.fmu[k, 0])))
    assert dev > 100 * TOL, f"the variant {extra} is indistinguishable from {other} on this run"


def test_variable_communication_steps(controller_fmu: Path) -> None:
    """Any h > 0 is accepted: steps of 1, 2.5 and 10 ms in turn, against the reference."""
    md = read_model_description(str(controller_fmu))
    variables = {v.name: v for v in md.modelVariables}
    unzip = extract(str(controller_fmu))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier)
    ref = ReferenceController({})
    plant = TinyPlant(0.0, 2.0)
    vrs_in = [variables[v].valueReference for v in INPUTS]
    vrs_out = [variables[v].valueReference for v in OUTPUTS]
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal(vrs_in, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
        fmu.exitInitializationMode()
        t = 0.0
        hs = [1e-3, 2.5e-3, 1e-2] * 100
        for h in hs:
            inputs = [plant.z, plant.vz, 1.0, 0.0, 0.0, 0.0, 0.0]
            fmu.setReal(vrs_in, inputs)
            fmu.doStep(t, h)
            got = fmu.getReal(vrs_out)
            ref.set_inputs(*inputs)
            want = ref.step(t, h)
            want = (want.thrust, want.m_hat, want.d_hat, want.s, want.e, want.z_hat, want.vz_hat)
            for j in range(NOUT):
                assert abs(got[j] - want[j]) <= TOL * max(1.0, abs(want[j])), (t, h, OUTPUTS[j], got[j], want[j])
            plant.advance(t, h, got[0])
            t += h
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzip, ignore_errors=True)
    assert plant.z > 0.5
