"""The QuadrotorPlant FMU: standard compliance, and agreement with the pure-Python plant.

The FMU is the one ``cargo fmu build`` writes to ``target/fmu/QuadrotorPlant.fmu`` (the environment
variable ``HOVERLOAD_PLANT_FMU`` may point elsewhere).  When it is missing every test here fails (it
is never skipped): build it first.

The agreement tests drive the FMU (through ``fmpy.fmi2.FMU2Slave``) and :mod:`hoverload.plant` with
the same parameters and the same input sequences, step by step, and compare every output after
every step.  The two are independent implementations of the same equations (Rust and Python, plain
floating-point arithmetic) written with the same floating-point operations in the same order.  Until
issue 17 both called the same libm (glibc) and agreed bit for bit; now the FMU's sin, cos, exp and
expm1 come from the pure-Rust ``libm`` crate compiled into it (the same bits on every platform), and
Python's from glibc.  Each of those results is within 1 ulp of the other (both are faithfully rounded;
``law/src/math.rs`` tests it), so the two plants part in the last bits, and the tolerance is the
first-order growth of such differences, not a figure read off a run:

* a result 1 ulp apart perturbs the term it enters by at most 2^-52 relative; every later operation
  on the perturbed values may round to a neighbouring double, so each RK4 sub-step can add at most a
  few ulp to each state's difference: the stage derivatives (thrust axis from three sin/cos products,
  the disturbance, the lag's stage thrusts from exp/expm1), their weighted sum, and the update.
  ``ULP_PER_SUBSTEP`` = 16 ulp of max(1, |value|) covers those roundings with the terms of the
  update up to twice the value they sum to;
* the differences do not grow faster than by adding up: the attitude equations hold no
  transcendental function (the angles stay bit-identical), the translational ones are linear in the
  velocity with damping, and the sequences span seconds (exp(L*t) - 1 stays far below 1).

So after n sub-steps the outputs agree to ``ULP_PER_SUBSTEP * n * 2^-52`` relative to max(1, |value|)
(about 4e-12 after 1,000 sub-steps); an error in the model (a wrong coefficient, a sub-step too
many) shows at 1e-6 or more.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.validation import validate_fmu

from hoverload.plant import OUTPUT_NAMES, PlantParameters, PlantStepError, QuadrotorPlant, substeps

REPO_ROOT = Path(__file__).resolve().parents[2]
INPUT_NAMES = ("thrust", "tau_x", "tau_y", "tau_z", "d_ext")
# Ulp of max(1, |value|) each RK4 sub-step may add to the difference (module docstring).
ULP_PER_SUBSTEP = 16

Inputs = tuple[float, float, float, float, float]


def plant_fmu_path() -> Path:
    override = os.environ.get("HOVERLOAD_PLANT_FMU")
    return Path(override) if override else REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu"


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of the QuadrotorPlant FMU; the test fails (not skips) when it has not been built."""
    path = plant_fmu_path()
    if not path.is_file():
        pytest.fail(
            f"plant FMU not found at {path}: run `cargo fmu build` first "
            "(it writes target/fmu/QuadrotorPlant.fmu)",
            pytrace=False,
        )
    return path


# The FMU's log messages, (instance, status, category, message), for the tests that read them.
LOG: list[tuple[str, int, str, str]] = []


def _log(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
    LOG.append((instance.decode(), int(status), category.decode(), message.decode()))


# Our own callbacks, alive for the whole session and without fmpy's logger proxy: the proxy keeps
# one process-wide logger that the last registered callbacks struct replaces, so sharing it with
# other tests' instances would route messages to whichever logger registered last. Without the
# proxy the printf-style message arrives as its format string, which this FMU makes verbatim text
# (every % doubled, no conversion).
_LOGGER = fmi2CallbackLoggerTYPE(_log)
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = _LOGGER
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)


class PlantFMU:
    """One instance of the plant FMU, driven by name."""

    def __init__(self, path: Path) -> None:
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.unzip = extract(str(path))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="plant",
        )
        self.in_vr = [self.vars[n].valueReference for n in INPUT_NAMES]
        self.out_vr = [self.vars[n].valueReference for n in OUTPUT_NAMES]
        self.initialized = False

    def start(self, parameters: Mapping[str, Any], inputs: Inputs, start_time: float = 0.0) -> None:
        f = self.fmu
        f.instantiate(callbacks=CALLBACKS, loggingOn=True)
        f.setupExperiment(startTime=start_time)
        f.enterInitializationMode()
        for name, value in parameters.items():
            v = self.vars[name]
            if v.type == "Boolean":
                f.setBoolean([v.valueReference], [bool(value)])
            else:
                f.setReal([v.valueReference], [float(value)])
        f.setReal(self.in_vr, list(inputs))
        f.exitInitializationMode()
        self.initialized = True

    def step(self, t: float, h: float, inputs: Inputs) -> None:
        """Set the inputs and step (fmpy raises FMICallException on a status above fmi2Warning)."""
        self.fmu.setReal(self.in_vr, list(inputs))
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def outputs(self) -> dict[str, float]:
        return dict(zip(OUTPUT_NAMES, self.fmu.getReal(self.out_vr)))

    def close(self) -> None:
        try:
            if self.initialized:
                self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.unzip, ignore_errors=True)


def python_plant(parameters: Mapping[str, Any], inputs: Inputs, start_time: float = 0.0) -> QuadrotorPlant:
    plant = QuadrotorPlant(PlantParameters.from_mapping(parameters), thrust=inputs[0], start_time=start_time)
    plant.tau_x, plant.tau_y, plant.tau_z, plant.d_ext = inputs[1], inputs[2], inputs[3], inputs[4]
    return plant


def assert_agree(fmu: dict[str, float], py: dict[str, float], where: str, substeps_so_far: int) -> None:
    tol = ULP_PER_SUBSTEP * max(1, substeps_so_far) * 2.0**-52
    for name in OUTPUT_NAMES:
        a, b = fmu[name], py[name]
        assert abs(a - b) <= tol * max(1.0, abs(b)), f"{where}: {name} FMU {a!r} vs Python {b!r} ({a - b:.3e})"


def fly_both(
    plant_fmu: Path,
    parameters: Mapping[str, Any],
    sequence: Iterator[tuple[float, Inputs]],
    initial: Inputs = (0.0, 0.0, 0.0, 0.0, 0.0),
    start_time: float = 0.0,
) -> list[dict[str, float]]:
    """Drive both plants with ``(h, inputs)`` pairs; check every step; return the FMU outputs."""
    fmu = PlantFMU(plant_fmu)
    try:
        fmu.start(parameters, initial, start_time)
        py = python_plant(parameters, initial, start_time)
        assert_agree(fmu.outputs(), py.outputs(), "after initialization", 0)
        record = [fmu.outputs()]
        t = start_time
        n = 0  # sub-steps so far (a payload event inside a step splits it: one more)
        internal_step = PlantParameters.from_mapping(parameters).internal_step
        for k, (h, u) in enumerate(sequence):
            fmu.step(t, h, u)
            t_next = t + h
            py.advance(t, t_next, *u)
            n += substeps(h, internal_step) + 1
            out = fmu.outputs()
            assert_agree(out, py.outputs(), f"step {k} to t = {t_next}", n)
            record.append(out)
            t = t_next
        return record
    finally:
        fmu.close()


def fixed(h: float, n: int, inputs: Callable[[int], Inputs]) -> Iterator[tuple[float, Inputs]]:
    for k in range(n):
        yield h, inputs(k)


# ---------------------------------------------------------------- standard compliance
def test_fmpy_validation_finds_no_problem(plant_fmu: Path) -> None:
    assert validate_fmu(str(plant_fmu)) == []


def test_fmutool_reports_compliance(plant_fmu: Path) -> None:
    exe = REPO_ROOT / ".venv" / "bin" / "fmutool"
    assert exe.is_file(), f"{exe} not found: install python/requirements.txt into .venv"
    proc = subprocess.run(
        [str(exe), "-input", str(plant_fmu), "-check"], capture_output=True, text=True, timeout=120, check=False
    )
    text = proc.stdout + proc.stderr
    errors = [line for line in text.splitlines() if line.strip().startswith(("ERROR", "CRITICAL", "FATAL"))]
    assert proc.returncode == 0 and not errors, text
    assert "This FMU seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error against the FMI-2 standard" in text, text


def test_interface_matches_spec(plant_fmu: Path) -> None:
    md = read_model_description(str(plant_fmu))
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == "QuadrotorPlant"
    by_name = {v.name: v for v in md.modelVariables}
    for name in INPUT_NAMES:
        assert by_name[name].causality == "input" and float(by_name[name].start) == 0.0, name
    for name in OUTPUT_NAMES:
        assert by_name[name].causality == "output", name
    defaults = PlantParameters()
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    assert {v.name for v in params} == {f for f in vars(defaults)}
    for v in params:
        expected = getattr(defaults, v.name)
        if v.type == "Boolean":
            assert (v.start in (True, "true")) == expected, v.name
        else:
            assert float(v.start) == expected, f"{v.name}: FMU start {v.start}, Python default {expected}"
    for v in md.modelVariables:
        assert v.description, f"{v.name} has no description"
        if v.type == "Real":
            assert v.unit, f"{v.name} has no unit"


# ---------------------------------------------------------------- FMU and Python plant agree
def test_constant_inputs(plant_fmu: Path) -> None:
    rec = fly_both(plant_fmu, {"z_start": 5.0}, fixed(1e-3, 1500, lambda k: (20.5, 0.0, 0.0, 0.0, 0.0)), (20.5, 0, 0, 0, 0))
    assert rec[-1]["z"] > 5.0 and rec[-1]["x"] == 0.0


def test_hover_stays_put(plant_fmu: Path) -> None:
    rec = fly_both(plant_fmu, {"z_start": 5.0}, fixed(1e-3, 1000, lambda k: (19.6, 0.0, 0.0, 0.0, 0.0)))
    assert abs(rec[-1]["z"] - 5.0) <= 1e-12 and abs(rec[-1]["vz"]) <= 1e-12


def test_step_inputs_with_torques(plant_fmu: Path) -> None:
    def u(k: int) -> Inputs:
        thrust = (10.0, 30.0, 15.0, 25.0)[(k // 100) % 4]
        tau_x = (0.0, 0.02, -0.02)[(k // 70) % 3]
        tau_y = (0.01, 0.0, -0.03)[(k // 90) % 3]
        tau_z = (0.0, 0.05)[(k // 150) % 2]
        return thrust, tau_x, tau_y, tau_z, 0.0

    rec = fly_both(plant_fmu, {"z_start": 2.0, "psi_start": 0.3}, fixed(2.5e-3, 600, u))
    final = rec[-1]
    assert final["phi"] != 0.0 and final["theta"] != 0.0 and final["x"] != 0.0 and final["y"] != 0.0


def test_random_inputs_and_variable_steps(plant_fmu: Path) -> None:
    rng = np.random.default_rng(20260501)

    def sequence() -> Iterator[tuple[float, Inputs]]:
        for _ in range(500):
            h = float(rng.uniform(0.5e-3, 7e-3))
            yield h, (
                float(rng.uniform(15.0, 26.0)),
                float(rng.normal(0.0, 0.05)),
                float(rng.normal(0.0, 0.05)),
                float(rng.normal(0.0, 0.05)),
                float(rng.normal(0.0, 0.5)),
            )

    params = {"z_start": 3.0, "kd_x": 0.1, "kd_phi": 0.2, "d_amplitude": 0.7, "d_omega": 3.0}
    fly_both(plant_fmu, params, sequence(), (18.0, 0.0, 0.0, 0.0, 0.1))


def test_payload_events(plant_fmu: Path) -> None:
    params = {
        "z_start": 1.0,
        "load_time_1": 0.1234, "load_delta_1": 1.0,       # inside a 7 ms step
        "load_time_2": 0.504, "load_delta_2": -0.5,       # on a communication point (72 * 7 ms)
        "load_time_3": 0.7771, "load_delta_3": 0.3,
        "load_time_4": 2.0, "load_delta_4": 0.0,          # delta 0: no event
    }  # fmt: skip
    rec = fly_both(plant_fmu, params, fixed(7e-3, 150, lambda k: (28.0, 0.0, 0.0, 0.0, 0.0)))
    masses = sorted({round(r["mass"], 12) for r in rec})
    assert masses == [2.0, 2.5, 2.8, 3.0]


def test_disturbance_and_tilt(plant_fmu: Path) -> None:
    params = {
        "z_start": 4.0, "phi_start": 0.1, "theta_start": -0.15, "psi_start": 0.7,
        "d_bias": 0.4, "d_amplitude": 3.0, "d_omega": 1.7, "d_phase": 0.3,
    }  # fmt: skip
    rec = fly_both(
        plant_fmu, params, fixed(4e-3, 500, lambda k: (19.9, 0.0, 0.0, 0.0, 0.5 if k >= 200 else -0.25)),
        (19.9, 0.0, 0.0, 0.0, -0.25),
    )
    assert rec[-1]["d"] == pytest.approx(0.4 + 3.0 * math.sin(1.7 * 2.0 + 0.3) + 0.5, abs=1e-9)


def test_motor_lag(plant_fmu: Path) -> None:
    params = {"z_start": 0.0, "motor_tau": 0.02, "thrust_max": 28.8}
    fly_both(
        plant_fmu, params, fixed(1e-3, 800, lambda k: (40.0 if k < 300 else (18.0 if k < 550 else 22.0), 0, 0, 0, 0)),
        (5.0, 0.0, 0.0, 0.0, 0.0),
    )
    # Started at a non-zero command, with 10 ms steps (10 sub-steps each) and torques.
    fly_both(
        plant_fmu, {"z_start": 5.0, "motor_tau": 0.05},
        fixed(1e-2, 100, lambda k: (25.0 if k % 20 < 10 else 15.0, 0.01, 0.0, -0.01, 0.0)),
        (19.6, 0.0, 0.0, 0.0, 0.0),
    )


@pytest.mark.parametrize("tau", [1e-6, 1e-4, 3e-4, 1.0])
def test_motor_lag_any_tau(plant_fmu: Path, tau: float) -> None:
    # Fast motors (below RK4's old stability bound of about internal_step/2.8) and a slow one:
    # every step completes and the two plants give the same numbers, with torques (general RK4
    # path) and without (fixed-attitude path), with steps split into sub-steps.
    def u(k: int) -> Inputs:
        return (30.0 if k % 20 < 10 else 12.0, 0.0 if k < 100 else 0.01, 0.0, 0.0, 0.0)

    rec = fly_both(plant_fmu, {"z_start": 1.0, "motor_tau": tau}, fixed(2.5e-3, 200, u))
    assert len(rec) == 201 and rec[-1]["phi"] != 0.0  # the start, then 200 steps


def test_ground_contact(plant_fmu: Path) -> None:
    rng = np.random.default_rng(7)

    def u(k: int) -> Inputs:
        noise = float(rng.normal(0.0, 0.3))
        if k < 200:
            thrust = 19.0 + noise  # cannot lift 2 kg (19.6 N), except when the noise lifts it
        elif k < 500:
            thrust = 26.0 + noise  # lifts off
        elif k < 1400:
            thrust = 0.0  # falls back and lands
        else:
            thrust = 19.6  # exactly the weight: stays
        return thrust, 0.0, 0.0, 0.0, 0.0

    rec = fly_both(plant_fmu, {}, fixed(1e-3, 1600, u))
    assert min(r["z"] for r in rec) == 0.0
    assert max(r["z"] for r in rec) > 0.1
    assert rec[-1]["z"] == 0.0 and rec[-1]["vz"] == 0.0
    # Without ground the vehicle falls through, in both.
    rec = fly_both(plant_fmu, {"ground": False}, fixed(1e-3, 100, lambda k: (0.0, 0, 0, 0, 0)))
    assert rec[-1]["z"] < 0.0


def test_thrust_saturation(plant_fmu: Path) -> None:
    rec = fly_both(
        plant_fmu, {"z_start": 5.0, "thrust_max": 25.0, "kd_z": 0.0},
        fixed(1e-3, 300, lambda k: (100.0 if k < 100 else -20.0, 0, 0, 0, 0)),
    )
    assert rec[100]["az"] == pytest.approx(25.0 / 2.0 - 9.8, abs=1e-12)
    assert rec[-1]["az"] == pytest.approx(-9.8, abs=1e-12)


def test_start_time_other_than_zero(plant_fmu: Path) -> None:
    # d(t) and the events use absolute time.
    params = {"z_start": 5.0, "d_amplitude": 1.0, "d_omega": 2.0, "load_time_1": 10.05, "load_delta_1": 0.5}
    fly_both(plant_fmu, params, fixed(3e-3, 50, lambda k: (20.0, 0, 0, 0, 0)), start_time=10.0)


# ---------------------------------------------------------------- FMU-only behaviour
def test_fmu_state_rewinds_exactly(plant_fmu: Path) -> None:
    fmu = PlantFMU(plant_fmu)
    try:
        fmu.start({"z_start": 1.0, "motor_tau": 0.03}, (15.0, 0.0, 0.0, 0.0, 0.0))
        t = 0.0
        for _ in range(50):
            fmu.step(t, 2e-3, (24.0, 0.01, -0.02, 0.0, 0.1))
            t += 2e-3
        state = fmu.fmu.getFMUstate()
        serialized = fmu.fmu.serializeFMUstate(state)
        t0 = t
        first = []
        for _ in range(20):
            fmu.step(t, 2e-3, (30.0, 0.0, 0.0, 0.02, 0.0))
            t += 2e-3
            first.append(fmu.outputs())
        for restore in (state, fmu.fmu.deSerializeFMUstate(serialized)):
            fmu.fmu.setFMUstate(restore)
            t = t0
            for k in range(20):
                fmu.step(t, 2e-3, (30.0, 0.0, 0.0, 0.02, 0.0))
                t += 2e-3
                assert fmu.outputs() == first[k]
        fmu.fmu.freeFMUstate(state)
    finally:
        fmu.close()


def test_non_finite_state_discards_in_both(plant_fmu: Path) -> None:
    params = {"ground": False, "m_start": 1e-6, "thrust_max": 1e308}
    fmu = PlantFMU(plant_fmu)
    try:
        fmu.start(params, (0.0, 0.0, 0.0, 0.0, 0.0))
        with pytest.raises(FMICallException) as failed:
            fmu.step(0.0, 1e-3, (1e308, 0.0, 0.0, 0.0, 0.0))
        assert failed.value.status == 2  # fmi2Discard
        assert fmu.fmu.getBooleanStatus(3)  # fmi2Terminated: the FMU asks to be terminated
        # inf - inf in the RK4 stages: both name z as NaN (Rust prints NaN, Python nan).
        assert any(status == 2 and "state z became NaN" in m for _, status, _, m in LOG[-5:]), LOG[-5:]
        assert fmu.outputs()["z"] == 0.0  # not advanced
    finally:
        fmu.close()
    py = python_plant(params, (0.0, 0.0, 0.0, 0.0, 0.0))
    with pytest.raises(PlantStepError, match="state z became nan"):
        py.advance(0.0, 1e-3, 1e308)
    assert py.z == 0.0 and py.t == 0.0


def test_too_long_a_step_is_refused_quickly_and_can_be_retried(plant_fmu: Path) -> None:
    fmu = PlantFMU(plant_fmu)
    try:
        fmu.start({"z_start": 5.0}, (19.6, 0.0, 0.0, 0.0, 0.0))
        saved = fmu.fmu.getFMUstate()
        with pytest.raises(FMICallException) as failed:
            fmu.step(0.0, 1e300, (19.6, 0.0, 0.0, 0.0, 0.0))
        assert failed.value.status == 2  # fmi2Discard, nothing integrated
        assert not fmu.fmu.getBooleanStatus(3)  # it does not ask to be terminated
        assert fmu.outputs()["z"] == 5.0
        fmu.fmu.setFMUstate(saved)  # back to stepComplete: retry with a sensible step
        fmu.step(0.0, 1e-3, (19.6, 0.0, 0.0, 0.0, 0.0))
        assert fmu.outputs()["z"] == 5.0
        fmu.fmu.freeFMUstate(saved)
    finally:
        fmu.close()
    with pytest.raises(PlantStepError, match="shorter communication steps"):
        python_plant({"z_start": 5.0}, (19.6, 0.0, 0.0, 0.0, 0.0)).advance(0.0, 1e300, 19.6)


def test_invalid_parameters_are_refused_by_both(plant_fmu: Path) -> None:
    cases = [
        ({"load_time_1": 1.0, "load_delta_1": -2.0}, "mass"),
        ({"load_time_1": 1.0, "load_delta_1": -3.0, "load_time_2": 1.0 + 0.5e-9, "load_delta_2": 3.0}, "mass"),
        # The same closer than the time tolerance 1e-9*max(1, |t|) at t = 1000 s, listed in the
        # other order: one instant for the step splitting, but m(t) takes the events in time
        # order, so a communication point can see the -1 kg: refused before the first step.
        ({"load_time_2": 1000.0, "load_delta_2": -3.0, "load_time_1": 1000.0 + 5e-7, "load_delta_1": 3.0}, "mass"),
        ({"z_start": -0.5}, "z_start"),
    ]
    for params, why in cases:
        fmu = PlantFMU(plant_fmu)
        try:
            with pytest.raises(FMICallException) as failed:
                fmu.start(params, (0.0, 0.0, 0.0, 0.0, 0.0))
            assert failed.value.status == 3  # fmi2Error
            assert "fmi2ExitInitializationMode" in LOG[-1][3] and why in LOG[-1][3], LOG[-1]
        finally:
            fmu.initialized = False
            fmu.close()
        with pytest.raises(ValueError, match=why):
            QuadrotorPlant(params)
    # Events at exactly the same time act together: accepted by both.
    together = {"load_time_1": 1.0, "load_delta_1": -3.0, "load_time_2": 1.0, "load_delta_2": 3.0}
    fly_both(plant_fmu, together, fixed(0.25, 8, lambda k: (19.6, 0, 0, 0, 0)))


def test_disturbance_parameters_have_ranges(plant_fmu: Path) -> None:
    # 1e308 for d_bias and d_amplitude gave d = +inf with fmi2OK in initialization mode: now
    # refused with fmi2Discard (the previous value kept), and the limits give finite outputs.
    fmu = PlantFMU(plant_fmu)
    try:
        f = fmu.fmu
        f.instantiate(callbacks=CALLBACKS, loggingOn=True)
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        for name, bad in (("d_bias", 1e308), ("d_amplitude", -1e308), ("d_omega", 1e7)):
            with pytest.raises(FMICallException) as failed:
                f.setReal([fmu.vars[name].valueReference], [bad])
            assert failed.value.status == 2 and name in LOG[-1][3], LOG[-1]  # fmi2Discard
        limits = {"d_bias": 1e7, "d_amplitude": 1e7, "d_omega": 1e6, "d_phase": 1.0, "m_start": 1e-6}
        f.setReal([fmu.vars[n].valueReference for n in limits], list(limits.values()))
        out = fmu.outputs()
        assert all(math.isfinite(v) for v in out.values()), out
        assert out["d"] == pytest.approx(1e7 * (1.0 + math.sin(1.0)), rel=1e-15)
        f.exitInitializationMode()
        fmu.initialized = True
        assert all(math.isfinite(v) for v in fmu.outputs().values())
    finally:
        fmu.close()
    md = read_model_description(str(plant_fmu))
    ranges = {v.name: (float(v.min), float(v.max)) for v in md.modelVariables if v.name.startswith("d_") and v.min}
    assert ranges == {"d_bias": (-1e7, 1e7), "d_amplitude": (-1e7, 1e7), "d_omega": (-1e6, 1e6)}


def test_payload_events_are_logged(plant_fmu: Path) -> None:
    LOG.clear()
    fly_both(plant_fmu, {"z_start": 5.0, "load_time_1": 0.0105, "load_delta_1": 1.0},
             fixed(1e-2, 3, lambda k: (19.6, 0, 0, 0, 0)))  # fmt: skip
    events = [m for _, status, cat, m in LOG if cat == "logEvents" and "payload" in m]
    assert len(events) == 1 and "0.0105" in events[0] and "now 3 kg" in events[0], events

