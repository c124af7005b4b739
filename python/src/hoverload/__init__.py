"""Hoverload, Python side: plant, co-simulation master, scenarios, metrics, claims and report.

The controller is the ``AltitudeController`` FMU and the vehicle the ``QuadrotorPlant`` FMU, both
built from the Rust sources (``cargo fmu build`` writes them to ``target/fmu/``); see SPEC.md.

- :mod:`hoverload.plant`: the quadrotor in pure Python (the plant FMU's equations);
- :mod:`hoverload.fmi`: one FMU2Slave instance, driven by name, with its log captured;
- :mod:`hoverload.master`: Gauss-Seidel master (controller FMU + plant FMU or Python plant);
- :mod:`hoverload.scenarios`: SPEC section 4 scenarios as data;
- :mod:`hoverload.report`: the scenario report, a package: SPEC section 5 metrics
  (:mod:`hoverload.report.metrics`), SPEC section 6 claims and their computed verdicts
  (:mod:`hoverload.report.claims`), figures, tables, report.md, report.html;
- :mod:`hoverload.campaign`: the robustness campaign of SPEC section 7 on Dask, a package;
- ``__main__``: the ``python -m hoverload run|report|demo|campaign|replay|bench`` command line.
"""

__version__ = "0.1.0"
