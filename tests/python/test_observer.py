"""The observer of SPEC 2.i (v3) through fmpy, step by step against the independent transcription
reference_controller.py, to 1e-9 relative to max(1, |value|), on noisy closed loops: E1 (1 ms and
10 ms), E2's first minute (1 ms and 10 ms), and E2 with other sigma_*/q_* than the defaults, both
laws; the FMU and the reference receive identical inputs at every step (the plant is
test_closed_loop.TinyPlant, an independent 1-D simulation).

Also, from the same flights: the observer does what SPEC 2.i measured it for. Over 20-60 s of E2
the LR-SMC thrust's std is about 12 % of the hover thrust with ``observer=off`` and about 2.4 % with
the Kalman filter (SPEC 2.i's table, from another 1-D simulation with another noise stream); the
bounds below (off above 8 %, kalman below 4 %, kalman at most a third of off) leave room for the
seed and for TinyPlant's details, and are far from each other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from reference_controller import V2_FRONT, ReferenceController
from test_closed_loop import LRSMC, STSMC, Case, assert_agree, fly
from test_estimator_v2 import E1

TIGHT = 1e-9
LAWS = [pytest.param(LRSMC, id="lrsmc"), pytest.param(STSMC, id="stsmc")]

E2_MASS, E2_BELIEF, E2_LIMIT = 2.8, 2.0, 56.0
E2_60 = Case("E2-60s", 60.0, 5.0, 5.0, (), {"m_hat_start": E2_BELIEF, "m_nominal": E2_BELIEF,
             "thrust_max": E2_LIMIT}, mass=E2_MASS, thrust_max=E2_LIMIT, motor_tau=0.02,
             noise=(16_000_002, 0.01, 0.02))
TUNED = {"sigma_z": 0.03, "sigma_vz": 0.01, "q_accel": 2.0, "q_bias": 0.3}


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("h", [1e-3, 1e-2], ids=["1ms", "10ms"])
@pytest.mark.parametrize("case", [E1, E2_60], ids=lambda c: c.name)
def test_kalman_agrees_on_noisy_closed_loops(controller_fmu: Path, case: Case, h: float, law: int) -> None:
    flight = fly(controller_fmu, case, law, h)
    assert flight.params.get("observer", 1) == 1
    assert_agree(flight, h, TIGHT)
    # The filter is on: z_hat is not the noisy z it was given (nor far from it).
    z, z_hat = flight.inputs[:, 0], flight.fmu[:, 5]
    assert np.mean(np.abs(z_hat - z)) > 1e-3
    assert np.max(np.abs(z_hat - z)) < 0.1


@pytest.mark.parametrize("law", LAWS)
def test_changed_tuning_agrees_and_matters(controller_fmu: Path, law: int) -> None:
    flight = fly(controller_fmu, E2_60, law, 1e-3, TUNED, duration=20.0)
    assert_agree(flight, 1e-3, TIGHT)
    # The reference with the default tuning, fed the same inputs, disagrees with the FMU.
    default = ReferenceController({"law": law, **E2_60.params})
    dev = 0.0
    for k, (z, vz, z_ref) in enumerate(flight.inputs):
        default.set_inputs(z, vz, z_ref, 0.0, 0.0, 0.0, 0.0)
        r = default.step(k * 1e-3, 1e-3)
        dev = max(dev, abs(r.z_hat - flight.fmu[k, 5]))
    assert dev > 1e-4, "the tuning is indistinguishable from the default on this run"


def _thrust_std_over_hover(flight: Any) -> float:
    thrust = flight.fmu[20_000:60_000, 0]
    return float(np.std(thrust) / (E2_MASS * 9.8))


@pytest.mark.parametrize("law", LAWS)
def test_e2_observer_off_agrees_and_kalman_smooths_the_thrust(controller_fmu: Path, law: int) -> None:
    off = fly(controller_fmu, E2_60, law, 1e-3, V2_FRONT)
    assert_agree(off, 1e-3, TIGHT)
    assert np.array_equal(off.fmu[:, 5], off.inputs[:, 0]), "off: z_hat is the measured z"
    assert np.array_equal(off.fmu[:, 6], off.inputs[:, 1]), "off: vz_hat is the measured vz"
    kalman = fly(controller_fmu, E2_60, law, 1e-3)
    std_off, std_kalman = _thrust_std_over_hover(off), _thrust_std_over_hover(kalman)
    if law == LRSMC:  # SPEC 2.i: 12.0 % -> 2.4 %
        assert std_off > 0.08, f"off: thrust std {std_off:.3%} of hover"
        assert std_kalman < 0.04, f"kalman: thrust std {std_kalman:.3%} of hover"
        assert std_kalman < std_off / 3
    else:  # super-twisting: 3.7 % -> 2.7 %
        assert std_kalman < std_off, f"kalman {std_kalman:.3%}, off {std_off:.3%}"
    # Both hold the altitude (rms error of the true altitude within a few mm).
    for f in (off, kalman):
        e = f.inputs[20_000:, 0] - 5.0  # noisy z: its rms includes the 10 mm noise
        assert np.sqrt(np.mean(e**2)) < 0.0125
