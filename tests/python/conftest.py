"""Shared fixtures of the Python tests.

The controller FMU is the one ``cargo fmu build`` writes to ``target/fmu/AltitudeController.fmu``
(the environment variable ``HOVERLOAD_CONTROLLER_FMU`` may point elsewhere).  When it is missing,
every test that needs it fails (it is never skipped): build it first.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_CONTROLLER_FMU = REPO_ROOT / "target" / "fmu" / "AltitudeController.fmu"


def controller_fmu_path() -> Path:
    """Where the controller FMU is expected."""
    override = os.environ.get("HOVERLOAD_CONTROLLER_FMU")
    return Path(override) if override else DEFAULT_CONTROLLER_FMU


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    """Path of the AltitudeController FMU; fails (does not skip) when it has not been built."""
    path = controller_fmu_path()
    if not path.is_file():
        pytest.fail(
            f"controller FMU not found at {path}: run `cargo fmu build` first "
            "(it writes target/fmu/AltitudeController.fmu)",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def venv_bin() -> Path:
    """The bin folder of the Python running the tests (the project's .venv)."""
    return Path(sys.executable).parent
