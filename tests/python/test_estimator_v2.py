"""The v2 estimator (SPEC 2.g anti-windup, 2.h regressor) through fmpy, step by step against the
independent transcription reference_controller.py, to 1e-9 relative to max(1, |value|).

- a saturating case: E1's vehicle (1.8 kg) hovering at 5 m under its 28.8 N limit picks up 1 kg,
  which drives the command into the limit while the estimators are inside the boundary layer
  (the freeze rule must hold them there: the reference counts the held steps);
- S1b (8 m -> 5 m -> 8 m from rest): descending drives the command to the lower limit 0 N;
- v1 (``anti_windup=off``, ``regressor=command``) on S2, S1p and E1, and the defaults (SPEC v3:
  the observer on, on both sides) on E1.

The plant is test_closed_loop.TinyPlant (E1: with its motor lag, limit and seeded RTK noise added
to the controller's inputs); the FMU and the reference receive identical inputs at every step.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from reference_controller import V1, ReferenceController
from test_closed_loop import LRSMC, S2, STSMC, Case, assert_agree, fly

TIGHT = 1e-9
LAWS = [pytest.param(LRSMC, id="lrsmc"), pytest.param(STSMC, id="stsmc")]

E1_CTRL = {"m_hat_start": 1.3, "m_nominal": 1.3, "thrust_max": 28.8}
E1 = Case("E1", 45.0, 0.0, 5.0, ((10.0, 1.0), (30.0, -1.5)), E1_CTRL, mass=1.8, thrust_max=28.8,
          motor_tau=0.02, noise=(20_200_817, 0.01, 0.02))
SAT_HOVER = Case("hover+1kg@28.8N", 6.0, 5.0, 5.0, ((1.0, 1.0),),
                 {"m_hat_start": 1.8, "m_nominal": 1.8, "thrust_max": 28.8}, mass=1.8, thrust_max=28.8)
S1B = Case("S1b", 70.0, 0.0, 8.0, z_ref_steps=((25.0, 5.0), (50.0, 8.0)))
S1P = Case("S1p", 20.0, 0.0, 0.5, params={"adaptation": 2})


def at_limit(flight: Any, upper: bool) -> int:
    p = ReferenceController(dict(flight.params)).p
    return int(np.sum(flight.raw > p["thrust_max"])) if upper else int(np.sum(flight.raw < p["thrust_min"]))


@pytest.mark.parametrize("law", LAWS)
def test_saturating_hover_freeze_agrees_and_holds(controller_fmu: Path, law: int) -> None:
    flight = fly(controller_fmu, SAT_HOVER, law, 1e-3)
    assert_agree(flight, 1e-3, TIGHT)
    assert at_limit(flight, upper=True) > 20, "the payload step must drive the command into 28.8 N"
    assert flight.held_steps > 0, "the freeze rule must hold the estimates on some of those steps"
    # v1 on the same flight integrates through the limit: the FMU with freeze differs from it.
    v1 = fly(controller_fmu, SAT_HOVER, law, 1e-3, V1)
    assert_agree(v1, 1e-3, TIGHT)
    assert v1.held_steps == 0
    assert np.max(np.abs(v1.fmu[:, 0] - flight.fmu[:, 0])) > 1e-3


@pytest.mark.parametrize("law", LAWS)
def test_s1b_lower_limit_agrees(controller_fmu: Path, law: int) -> None:
    flight = fly(controller_fmu, S1B, law, 1e-3)
    assert_agree(flight, 1e-3, TIGHT)
    assert abs(flight.inputs[-1, 0] - 8.0) < 0.05
    if law == LRSMC:  # (the super-twisting law's gentler descent stays above 0 N)
        assert at_limit(flight, upper=False) > 50, "the descents must drive the command below 0 N"


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("case", [S2, E1], ids=lambda c: c.name)
def test_v1_setting_agrees(controller_fmu: Path, case: Case, law: int) -> None:
    flight = fly(controller_fmu, case, law, 1e-3, V1)
    assert_agree(flight, 1e-3, TIGHT)
    assert flight.held_steps == 0


def test_v1_setting_agrees_on_s1p(controller_fmu: Path) -> None:
    flight = fly(controller_fmu, S1P, LRSMC, 1e-3, V1)
    assert_agree(flight, 1e-3, TIGHT)


@pytest.mark.parametrize("law", LAWS)
def test_e1_defaults_agree(controller_fmu: Path, law: int) -> None:
    flight = fly(controller_fmu, E1, law, 1e-3)
    assert_agree(flight, 1e-3, TIGHT)
    assert at_limit(flight, upper=True) > 0 and flight.held_steps > 0
