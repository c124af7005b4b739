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


# ------------------------------------------------------------------------------ pytest-xdist
# `cargo fmu test` runs this suite on every core: `-n logical --dist loadgroup` (fmu-build/src/commands.rs),
# with the units of work defined here (xdist's own loadgroup does not group under pytest 9, whose node ids
# it can no longer rewrite). A module is one unit, run on one worker in its own order, so a module-scoped
# fixture (a report, a campaign, an SSP run) is made once and module state (test_plant_fmu's log) is as in
# a serial run. The modules of SHARED are one unit together: they share harness_flights.flight's cache
# (a flight flown once per process). The modules in SPREAD hold independent tests (no module fixture but
# test_memory's C drivers, ~1 s of gcc) and are handed out test by test. Units start in the order of
# HEAVY, then in collection order: the longest first, so that no long one starts last while the other
# core idles. HEAVY only orders the work: a stale entry costs time, never a result. A serial run (no -n)
# keeps pytest's order.
SPREAD = frozenset({"test_native_engine.py", "test_report_pool.py", "test_memory.py", "test_observer.py"})
SHARED = {name: "harness_flights" for name in ("test_e2_drift.py", "test_fmi3_equivalence.py",
                                                "test_harness_closed_loop.py")}
HEAVY = (  # seconds of the serial run of 2026-12-24 (2 cores, load 3-8; 2635 s in all)
    "test_native_engine.py::test_the_whole_quick_campaign",  # 524: 456 runs on each engine
    "test_memory.py::test_fmpy_fmi3_load_unload_cycles_rss_flat",  # 301
    "harness_flights",  # 260
    "test_report_pool.py::test_two_workers_give_the_serial_report_bit_for_bit[fmu",  # 151
    "test_observer.py::test_e2_observer_off_agrees_and_kalman_smooths_the_thrust[stsmc]",  # 131
    "test_campaign_engine.py",  # 124
    "test_estimator_v2.py",  # 122
    "test_windows_rows.py",  # skipped here (no win64 build); 35-64 s where it runs, more in CI's fresh clone
    "test_memory.py::test_fmpy_load_unload_cycles_rss_flat",  # 2 x 87
    "test_harness_report.py",  # 75
    "test_observer.py::test_e2_observer_off_agrees_and_kalman_smooths_the_thrust",  # 58
    "test_report_pool.py::test_two_workers_give_the_serial_report_bit_for_bit",  # 56
    "test_observer.py::test_kalman_agrees_on_noisy_closed_loops[E2",  # 52 + 34
    "test_closed_loop.py",  # 51
    "test_master.py",  # 46
    "test_plant_me_loop.py",  # 44
)


def unit_of(nodeid: str) -> str:
    """The unit of work of a test: its module's file name, its SHARED group, or ``file::test`` in SPREAD."""
    path, _, test = nodeid.partition("::")
    name = path.rsplit("/", 1)[-1]
    if name in SHARED:
        return SHARED[name]
    return f"{name}::{test}" if name in SPREAD else name


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """On an xdist worker only: HEAVY's units first (every worker sorts alike; a unit stays contiguous)."""
    if not hasattr(config, "workerinput"):
        return
    first: dict[str, int] = {}
    for i, item in enumerate(items):
        first.setdefault(unit_of(item.nodeid), i)

    def rank(item: pytest.Item) -> tuple[int, int]:
        unit = unit_of(item.nodeid)
        return next((k for k, u in enumerate(HEAVY) if unit.startswith(u)), len(HEAVY)), first[unit]

    items.sort(key=rank)


@pytest.hookimpl(optionalhook=True)  # a hook of pytest-xdist: a run without it (-p no:xdist) ignores it
def pytest_xdist_make_scheduler(config: pytest.Config, log):  # type: ignore[no-untyped-def]
    """``--dist loadgroup``: xdist's scope scheduler over :func:`unit_of`'s units, in the workers' order."""
    if config.getvalue("dist") != "loadgroup":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class UnitScheduling(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            return unit_of(nodeid)

    config.option.loadscopereorder = False  # the order is HEAVY's, not by number of tests
    return UnitScheduling(config, log)
