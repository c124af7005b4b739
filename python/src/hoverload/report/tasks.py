"""The report's work: its runs and figures as tasks, flown and drawn by a :class:`~hoverload.report.pool.TaskPool`.

:func:`plan` lists the runs (:class:`RunSpec`, in the report's order), :func:`figure_plan` the
figures and the runs each draws.  :func:`execute` submits every run, longest first; a run's task
(:func:`fly_spec`, in a worker) flies it, computes its SPEC 5 metrics, writes its CSV and JSON and
reduces it to its figures' curves (:func:`hoverload.report.figures.run_curves`); as soon as the last
run of a figure is back, the figure is submitted ahead of the remaining runs (:func:`draw_figure`).
The results come back in plan order, whatever the number of workers: records, metrics and files
are the same with ``jobs=1`` (everything in this process, one task after the other) and ``jobs=N``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from . import estimator as ER
from . import metrics as M
from . import me as RM
from ..master import DEFAULT_CONTROLLER_FMU, Run, fly, write_run
from ..progress import Progress
from .figures import RunCurves, plot_drift, plot_scenario, plot_thrust, run_curves
from .pool import TaskPool, default_jobs
from ..scenarios import LAWS, OBSERVERS, SCENARIOS, Companion, Scenario

__all__ = ["ReportOptions", "RunSpec", "FlownRun", "FigureSpec", "plan", "figure_plan", "fly_spec", "draw_figure",
           "execute"]


@dataclass
class ReportOptions:
    plant: str = "python"
    """``"fmu"`` or ``"python"``."""
    controller_fmu: Path = DEFAULT_CONTROLLER_FMU
    plant_fmu: Path | None = None
    out: Path = Path("out")
    scenarios: Sequence[Scenario] = tuple(SCENARIOS.values())
    max_duration: float | None = None
    """Cut every scenario to at most this long [s] (a shortened report: claims not evaluated)."""
    steps: Sequence[float] | None = None
    """Fly only these of each scenario's steps (None: all of ``Scenario.steps``)."""
    write_csv: bool = True
    progress: bool = True
    jobs: int | None = None
    """Worker processes (None: one per core; 1: everything in this process, one task after the other)."""
    engine: str = "fmpy"
    """The co-simulation engine (:mod:`hoverload.engines`; the command line's default is native)."""


@dataclass(frozen=True)
class RunSpec:
    scenario: Scenario
    law: str
    step: float
    duration: float
    companion: Companion | None = None
    plant_interface: str = "cs"
    """``"me"``: flown with the plant FMU's Model Exchange interface (:mod:`hoverload.report.me`)."""

    @property
    def steps(self) -> int:
        return int(round(self.duration / self.step))

    @property
    def cost(self) -> float:
        """What orders the runs in the pool, longest first: the steps, and the ME runs ahead of
        every CS run (a step of the plant under CVode costs more than E2's 600,000 CS steps do
        per step many times over: E1 with the ME plant is about 25 s of CPU, README)."""
        return self.steps * (RM.ME_COST if self.plant_interface == "me" else 1.0)

    @property
    def companion_name(self) -> str | None:
        return self.companion.name if self.companion else None

    @property
    def label(self) -> str:
        return (f"{self.scenario.id} {self.law}{' ' + self.companion.name if self.companion else ''} {self.step * 1e3:g} ms"
                + (" (ME plant)" if self.plant_interface == "me" else ""))


def _duration(sc: Scenario, steps: Sequence[float], max_duration: float | None) -> float:
    if max_duration is None or max_duration >= sc.duration:
        return sc.duration
    coarse = max(steps)
    n = math.floor(max_duration / coarse + 1e-9)
    if n < 1:
        raise ValueError(f"--max-duration {max_duration} is shorter than one step of {coarse} s")
    return n * coarse


def plan(options: ReportOptions) -> list[RunSpec]:
    """The runs of the report, in order."""
    specs = []
    for sc in options.scenarios:
        steps = [h for h in sc.steps if options.steps is None or any(abs(h - s) < 1e-12 for s in options.steps)]
        if not steps:
            continue
        duration = _duration(sc, steps, options.max_duration)
        for h in steps:
            for law in LAWS:
                specs.append(RunSpec(sc, law, h, duration))
            for comp in sc.companions:
                for law in comp.laws:
                    specs.append(RunSpec(sc, law, h, duration, comp))
    if RM.me_wanted(options):
        specs += [RunSpec(s.scenario, s.law, s.step, s.duration, plant_interface="me") for s in list(specs)
                  if s.scenario.id in RM.ME_SCENARIOS and s.law == RM.ME_LAW and s.companion is None
                  and abs(s.step - RM.ME_STEP) < 1e-12]
    return specs


@dataclass(frozen=True)
class FigureSpec:
    """One PNG: a scenario at one step (``kind`` ``"scenario"``), E2's drift (``"drift"``, ``labels``: one
    per member) or a scenario's thrust with and without the observer (``"thrust"``)."""

    scenario: Scenario
    step: float
    path: Path
    members: tuple[int, ...]
    """Indices into the plan of the runs it draws, in drawing order."""
    labels: tuple[str, ...] | None = None
    kind: str = "scenario"


def _observer_off(spec: RunSpec) -> bool:
    return spec.companion is not None and spec.companion.controller.get("observer") == OBSERVERS["off"]


def figure_plan(specs: Sequence[RunSpec], options: ReportOptions) -> list[FigureSpec]:
    """Every scenario's figure per step flown (without its ``observer=off`` companions, which have their
    own), then E2's drift figures, then the thrust figures of the scenarios with a ``thrust_zoom`` (the
    report's order)."""
    out = Path(options.out)
    figures = []
    for sc in options.scenarios:
        for h in sorted({s.step for s in specs if s.scenario.id == sc.id}):
            members = tuple(i for i, s in enumerate(specs)
                            if s.scenario.id == sc.id and s.step == h and s.plant_interface == "cs"
                            and not _observer_off(s))
            figures.append(FigureSpec(sc, h, out / f"{sc.id}_{h * 1e3:g}ms.png", members))
    for h in sorted({s.step for s in specs if s.scenario.drift_times}):
        pairs = ER.drift_pairs(specs, h, companion=lambda s: s.companion_name)
        if pairs:
            sc = pairs[0][1].scenario
            figures.append(FigureSpec(sc, h, out / f"{sc.id}_drift_{h * 1e3:g}ms.png",
                                      tuple(specs.index(s) for _, s in pairs), tuple(label for label, _ in pairs),
                                      kind="drift"))
    for sc in options.scenarios:
        if sc.thrust_zoom is None:
            continue
        for h in sorted({s.step for s in specs if s.scenario.id == sc.id and _observer_off(s)}):
            members = tuple(i for i, s in enumerate(specs) if s.scenario.id == sc.id and s.step == h
                            and s.plant_interface == "cs" and (s.companion is None or _observer_off(s)))
            figures.append(FigureSpec(sc, h, out / f"{sc.id}_thrust_{h * 1e3:g}ms.png", members, kind="thrust"))
    return figures


# ------------------------------------------------------------------------------ the tasks
@dataclass
class FlownRun:
    """What a run's task sends back: the run, its metrics and its figures' curves."""

    run: Run
    metrics: M.RunMetrics
    curves: RunCurves


def fly_spec(spec: RunSpec, options: ReportOptions, progress: Callable[[int, int], None] | None = None) -> FlownRun:
    """Fly one run of the report, measure it, write its CSV and JSON (if asked), reduce it to curves."""
    run = fly(spec.scenario, spec.law, step=spec.step, duration=spec.duration, plant=options.plant,
              controller_fmu=options.controller_fmu, plant_fmu=options.plant_fmu,
              controller_parameters=spec.companion.controller if spec.companion else None,
              companion=spec.companion_name, progress=progress,
              engine="fmpy" if spec.plant_interface == "me" else options.engine, plant_interface=spec.plant_interface)
    metrics = M.compute_metrics(run.record, spec.scenario, run.duration)
    if options.write_csv:
        write_run(run, options.out)
    return FlownRun(run, metrics, run_curves(run))


def draw_figure(figure: FigureSpec, curves: Sequence[RunCurves], progress: Any = None) -> Path:
    """Draw one figure from its runs' curves; return its path."""
    if figure.kind == "drift":
        plot_drift(figure.scenario, list(zip(figure.labels or (), curves)), figure.path)
    elif figure.kind == "thrust":
        plot_thrust(figure.scenario, curves, figure.path)
    else:
        plot_scenario(figure.scenario, curves, figure.path)
    return figure.path


# ------------------------------------------------------------------------------ running them
def execute(specs: Sequence[RunSpec], figures: Sequence[FigureSpec], options: ReportOptions) -> list[FlownRun]:
    """Fly every run and draw every figure with ``options.jobs`` workers; the runs in plan order."""
    jobs = min(options.jobs or default_jobs(), len(specs) + len(figures))
    progress = Progress(sum(s.steps for s in specs), enabled=options.progress, runs=len(specs))
    flown: dict[int, FlownRun] = {}
    waiting = list(figures)

    def on_progress(key: tuple[str, int], done: int, total: int) -> None:
        if key[0] == "run":
            progress.update(done, total, key=key, label=specs[key[1]].label)

    try:
        with TaskPool(jobs, on_progress) as pool:
            for i in sorted(range(len(specs)), key=lambda i: -specs[i].cost):
                pool.submit(("run", i), specs[i].label, fly_spec, specs[i], options, priority=-specs[i].cost)
            for key, result in pool.results():
                if key[0] == "run":
                    flown[key[1]] = result
                    _run_done(progress, key, specs[key[1]], result.run)
                    waiting = _submit_ready(pool, waiting, flown)
    finally:
        progress.close()
    return [flown[i] for i in range(len(specs))]


def _run_done(progress: Progress, key: Any, spec: RunSpec, run: Run) -> None:
    progress.end_run(f"{spec.label}: {run.record.size} steps in {run.wall_time:.2f} s "
                     f"({run.steps_per_second / 1e3:.1f}k steps/s)", steps=run.record.size, key=key)


def _submit_ready(pool: TaskPool, waiting: list[FigureSpec], flown: dict[int, FlownRun]) -> list[FigureSpec]:
    """Submit the figures whose runs are all flown, ahead of the runs; return those still waiting."""
    still = []
    for fig in waiting:
        if all(i in flown for i in fig.members):
            pool.submit(("figure", fig.path.name), f"figure {fig.path.name}", draw_figure, fig,
                        [flown[i].curves for i in fig.members], priority=-math.inf)
        else:
            still.append(fig)
    return still
