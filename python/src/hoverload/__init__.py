"""Hoverload, Python side: plant, co-simulation master, scenarios and metrics.

The controller itself is the ``AltitudeController`` FMU built from the Rust sources
(``cargo fmu build`` writes ``target/fmu/AltitudeController.fmu``); see SPEC.md for the contract.

- :mod:`hoverload.plant`: vertical quadrotor plant in pure Python (RK4, payload events, ground);
- :mod:`hoverload.master`: Gauss-Seidel master driving the controller FMU through fmpy;
- :mod:`hoverload.scenarios`: SPEC section 4 scenarios as data;
- :mod:`hoverload.metrics`: SPEC section 5 metrics;
- :mod:`hoverload.demo`: the ``python -m hoverload demo`` command.
"""

__version__ = "0.1.0"
