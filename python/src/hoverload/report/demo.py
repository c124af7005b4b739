"""The ``demo`` command: an alias of ``report`` (what ``cargo fmu demo`` runs).

``cargo fmu demo`` calls ``python -m hoverload demo --fmu target/fmu/AltitudeController.fmu --out
out``; that flies the whole report (:mod:`hoverload.report`) against the plant FMU when it has been
built, else against the pure-Python plant.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Sequence

from .document import Report, ReportOptions, make_report
from ..scenarios import SCENARIOS, Scenario

__all__ = ["run_demo"]


def run_demo(
    fmu_path: str | PathLike[str],
    out_dir: str | PathLike[str],
    plant: str = "python",
    plant_fmu: str | PathLike[str] | None = None,
    scenarios: Sequence[Scenario] = tuple(SCENARIOS.values()),
    max_duration: float | None = None,
    progress: bool = True,
) -> Report:
    """Fly the report's runs and write it into ``out_dir`` (see :func:`hoverload.report.document.make_report`)."""
    return make_report(
        ReportOptions(
            plant=plant,
            controller_fmu=Path(fmu_path),
            plant_fmu=None if plant_fmu is None else Path(plant_fmu),
            out=Path(out_dir),
            scenarios=tuple(scenarios),
            max_duration=max_duration,
            progress=progress,
        )
    )
