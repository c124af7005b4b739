"""Shared fixtures of the Python tests.

The controller FMU is the one ``cargo fmu build`` writes to ``target/fmu/AltitudeController.fmu``
(the environment variable ``HOVERLOAD_CONTROLLER_FMU`` may point elsewhere).  When it is missing,
every test that needs it fails (it is never skipped): build it first.

The plant FMU is ``target/fmu/QuadrotorPlant.fmu`` (``HOVERLOAD_PLANT_FMU`` overrides).  Harness
tests parametrised over the plant (``plant`` = ``"python"`` or ``"fmu"``) fail their ``fmu`` case
with a "run cargo fmu build" message when it is missing, as does every test using ``plant_fmu``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_CONTROLLER_FMU = REPO_ROOT / "target" / "fmu" / "AltitudeController.fmu"
DEFAULT_PLANT_FMU = REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu"


def controller_fmu_path() -> Path:
    """Where the controller FMU is expected."""
    override = os.environ.get("HOVERLOAD_CONTROLLER_FMU")
    return Path(override) if override else DEFAULT_CONTROLLER_FMU


def plant_fmu_path() -> Path:
    """Where the plant FMU is expected."""
    override = os.environ.get("HOVERLOAD_PLANT_FMU")
    return Path(override) if override else DEFAULT_PLANT_FMU


def _missing_plant_message(path: Path) -> str:
    return (
        f"plant FMU not found at {path}: run `cargo fmu build` first "
        "(it writes target/fmu/QuadrotorPlant.fmu)"
    )


def _needs_plant_fmu(item: pytest.Item) -> bool:
    if "plant_fmu" in getattr(item, "fixturenames", ()):
        return True
    callspec = getattr(item, "callspec", None)
    return callspec is not None and callspec.params.get("plant") == "fmu"


def _missing_fmu_message(path: Path) -> str:
    return (
        f"controller FMU not found at {path}: run `cargo fmu build` first "
        "(it writes target/fmu/AltitudeController.fmu)"
    )


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    """Path of the AltitudeController FMU.

    A test that uses it fails (in its call phase, so it is reported as FAILED, never skipped) when
    the FMU has not been built: see :func:`pytest_runtest_call`.
    """
    return controller_fmu_path()


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_call(item: pytest.Item) -> None:
    """Fail every test that needs the controller FMU when it is missing."""
    if "controller_fmu" in getattr(item, "fixturenames", ()):
        path = controller_fmu_path()
        if not path.is_file():
            pytest.fail(_missing_fmu_message(path), pytrace=False)
    if _needs_plant_fmu(item):
        path = plant_fmu_path()
        if not path.is_file():
            pytest.fail(_missing_plant_message(path), pytrace=False)


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of the QuadrotorPlant FMU (a test using it fails when it is missing, see above)."""
    return plant_fmu_path()


def pytest_report_header(config: pytest.Config) -> list[str]:
    lines = []
    for what, path in (("controller FMU", controller_fmu_path()), ("plant FMU", plant_fmu_path())):
        lines.append(f"{what}: {path} ({'present' if path.is_file() else 'MISSING: run `cargo fmu build`'})")
    return lines


@pytest.fixture(scope="session")
def venv_bin() -> Path:
    """The bin folder of the Python running the tests (the project's .venv)."""
    return Path(sys.executable).parent
