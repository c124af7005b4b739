"""The scenario report of SPEC sections 4-6: fly every scenario, measure, judge the claims, write it.

Modules, one job each: :mod:`.metrics` (SPEC section 5), :mod:`.claims` (SPEC section 6 and the
verdicts' criteria), :mod:`.estimator` (the "v1 estimator beside v2" and "Estimator drift" sections),
:mod:`.tasks` (the report's runs and figures as tasks), :mod:`.pool` (the worker processes that fly
and draw them), :mod:`.figures` (one PNG per scenario and step, E2's drift), :mod:`.plotting`
(pyplot on Agg and fixed margins, shared with :mod:`hoverload.campaign`), :mod:`.document`
(``report.md``, ``report.html``, the README's claims block; :func:`.document.make_report`),
:mod:`.demo` (:func:`.demo.run_demo`, the same for scripts) and :mod:`.bench` (the serial report
against the pool, ``python -m hoverload bench report``).
"""
