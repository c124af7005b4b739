"""The two co-simulation engines behind one interface: ``fmpy`` (the reference) and ``native``.

Both fly :func:`hoverload.master.fly`'s plan (grid, parameters, reference, the noise numpy drew)
with the same Gauss-Seidel steps, so their records are the same bit for bit (tests/python/
test_native_engine.py).  A rig is what ``fly`` drives::

    rig = open_rig(engine, plant, controller_fmu, plant_fmu)
    rig.start(rows, plan)                               # both FMUs initialised, controller first
    rig.loop(rows, plan, progress, every, watch)        # every step, chunk by chunk
    rig.controller.log_lines(1), rig.plant.describe(), rig.controller.guid
    rig.close()

- ``fmpy``: :class:`hoverload.master.Rig`, the master's loop in Python over the FMUs' C functions
  loaded by fmpy (or the pure-Python plant, ``plant="python"``); the default of scripted use;
- ``native``: :class:`hoverload.engines.native.NativeRig`, the loop in Rust (``engine/``, the
  extension module ``hoverload_engine`` that ``cargo fmu build`` installs into ``.venv``), the FMUs
  loaded through their C ABI by ``libloading``; plant FMU only; the default of ``report`` and
  ``campaign``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any

__all__ = ["ENGINES", "DEFAULT_ENGINE", "open_rig", "check_engine"]

ENGINES = ("native", "fmpy")
"""The engines, the default of the report and the campaign first."""
DEFAULT_ENGINE = "native"
"""The engine of ``report``, ``demo`` and ``campaign`` unless ``--engine`` says otherwise."""


def check_engine(engine: str, plant: str = "fmu") -> None:
    """Refuse an unknown engine, and the native engine with the pure-Python plant."""
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; expected one of {', '.join(ENGINES)}")
    if engine == "native" and plant != "fmu":
        raise ValueError("the native engine flies the plant FMU only; the pure-Python plant (--plant python) "
                         "is flown by the fmpy engine: use --engine fmpy")


def open_rig(engine: str, plant: str, controller_fmu: str | PathLike[str] | None = None,
             plant_fmu: str | PathLike[str] | None = None, plant_interface: str = "cs") -> Any:
    """A rig of ``engine`` (see the module docstring); ``plant_interface="me"`` (the plant FMU's
    Model Exchange interface under fmpy's CVode, :mod:`hoverload.plant_me`) is the fmpy engine's."""
    check_engine(engine, plant)
    if engine == "native":
        if plant_interface != "cs":
            raise ValueError("the native engine flies the plant FMU's Co-Simulation interface only; "
                             "the Model Exchange plant is flown by the fmpy engine: use --engine fmpy")
        from .native import NativeRig

        return NativeRig(plant, controller_fmu, plant_fmu)
    from ..master import DEFAULT_CONTROLLER_FMU, Rig

    return Rig(plant, DEFAULT_CONTROLLER_FMU if controller_fmu is None else controller_fmu, plant_fmu,
               plant_interface)
