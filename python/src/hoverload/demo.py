"""The ``demo`` command: fly S1a and S2 with both laws, write CSVs, plots and ``report.md``.

Everything is written to one output folder:

- ``<scenario>_<law>.csv``: the master record (readable with ``fmpy.util.read_csv``);
- ``<scenario>.png``: altitude and reference, thrust, m_hat against the true mass, laws overlaid;
- ``report.md``: the metrics of SPEC section 5 for each run.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from . import metrics
from .master import run_closed_loop, write_csv
from .scenarios import LAWS, S1A, S2, Scenario

__all__ = ["EventMetrics", "RunMetrics", "RunResult", "compute_metrics", "DEMO_SCENARIOS", "run_demo", "plot_scenario", "render_report"]

DEMO_SCENARIOS: tuple[Scenario, ...] = (S1A, S2)
"""The scenarios the demo flies."""


@dataclass
class EventMetrics:
    """Metrics after one payload event (SPEC section 5)."""

    time: float
    delta_m: float
    recovery_1mm: float | None
    recovery_01mm: float | None
    peak_e: float
    peak_ed: float
    m_hat_conv: float | None


@dataclass
class RunMetrics:
    """SPEC section 5 metrics of one run."""

    ts_2pct: float | None = None
    ts_1mm: float | None = None
    events: list[EventMetrics] = field(default_factory=list)
    ripple: list[tuple[tuple[float, float], metrics.Ripple]] = field(default_factory=list)
    saturated_fraction: float = 0.0


@dataclass
class RunResult:
    """One flown scenario with one law."""

    scenario: Scenario
    law: str
    step: float
    record: np.ndarray
    wall_time: float
    csv_path: Path | None = None
    metrics: RunMetrics = field(default_factory=RunMetrics)


def _fmt(value: object, unit: str = "", digits: int = 3) -> str:
    if value is None:
        return "not reached"
    if isinstance(value, float):
        if not np.isfinite(value):
            return "n/a"
        return f"{value:.{digits}g}{unit}"
    return f"{value}{unit}"


def compute_metrics(run: RunResult) -> RunMetrics:
    """SPEC section 5 metrics for one run."""
    rec = run.record
    t = rec["time"]
    e = rec["e"]
    ed = rec["vz"] - rec["vz_ref"]
    sc = run.scenario
    out = RunMetrics()
    windows = sc.windows()
    if sc.load_events():
        for te, dm in sc.load_events():
            end = next((w_end for w_start, w_end in windows if abs(w_start - te) < 1e-9), sc.duration)
            peak_end = min(te + 20.0, end)
            out.events.append(
                EventMetrics(
                    time=te,
                    delta_m=dm,
                    recovery_1mm=metrics.settling_time(t, e, 1e-3, te, end),
                    recovery_01mm=metrics.settling_time(t, e, 1e-4, te, end),
                    peak_e=metrics.peak_abs(t, e, te, peak_end),
                    peak_ed=metrics.peak_abs(t, ed, te, peak_end),
                    m_hat_conv=metrics.m_hat_convergence_time(t, rec["m_hat"], rec["mass"], dm, te, end),
                )
            )
    else:
        z0 = float(sc.plant.get("z_start", 0.0))
        step_size = abs(sc.z_ref_steps[0][1] - z0)
        end = windows[0][1]
        out.ts_2pct = metrics.settling_time(t, e, 0.02 * step_size, 0.0, end)
        out.ts_1mm = metrics.settling_time(t, e, 1e-3, 0.0, end)
    out.ripple = [(w, metrics.ripple(t, rec["thrust"], w[0], w[1])) for w in windows]
    out.saturated_fraction = float(np.mean(rec["saturated"]))
    return out


def render_report(runs: Sequence[RunResult], fmu_path: str) -> str:
    """The Markdown report for the runs of the demo."""
    lines = [
        "# Hoverload demo report",
        "",
        f"Controller FMU: `{fmu_path}`; plant: `hoverload.plant` (pure Python, RK4, 1 ms internal step);",
        "Gauss-Seidel master, controller first. Metrics as SPEC section 5 defines them.",
        "",
    ]
    step_runs = [r for r in runs if not r.scenario.load_events()]
    load_runs = [r for r in runs if r.scenario.load_events()]
    if step_runs:
        lines += [
            "## Step response",
            "",
            "| scenario | law | step | ts (2 % band) | ts (1 mm) | ripple p-p / mean | ripple std / mean | wall time |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in step_runs:
            m = r.metrics
            _, rip = m.ripple[-1]
            lines.append(
                f"| {r.scenario.id} | {r.law} | {r.step * 1e3:g} ms | {_fmt(m.ts_2pct, ' s')} "
                f"| {_fmt(m.ts_1mm, ' s')} | {rip.peak_to_peak * 100:.3g} % | {rip.std * 100:.3g} % "
                f"| {r.wall_time:.1f} s |"
            )
        lines.append("")
    if load_runs:
        lines += [
            "## Load events",
            "",
            "| scenario | law | step | event | recovery (1 mm) | recovery (0.1 mm) | peak \\|e\\| | peak \\|e'\\| "
            "| m_hat within 5 % |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in load_runs:
            for ev in r.metrics.events:
                lines.append(
                    f"| {r.scenario.id} | {r.law} | {r.step * 1e3:g} ms "
                    f"| {ev.delta_m:+g} kg at {ev.time:g} s | {_fmt(ev.recovery_1mm, ' s')} "
                    f"| {_fmt(ev.recovery_01mm, ' s')} | {_fmt(ev.peak_e, ' m')} "
                    f"| {_fmt(ev.peak_ed, ' m/s')} | {_fmt(ev.m_hat_conv, ' s')} |"
                )
        lines.append("")
    lines += [
        "## Thrust ripple (last 10 s of each window)",
        "",
        "| scenario | law | window | mean thrust | p-p / mean | std / mean |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        for (w0, w1), rip in r.metrics.ripple:
            lines.append(
                f"| {r.scenario.id} | {r.law} | {w0:g}-{w1:g} s | {rip.mean:.4g} N "
                f"| {rip.peak_to_peak * 100:.3g} % | {rip.std * 100:.3g} % |"
            )
    lines += [
        "",
        "Notes:",
        "",
        "- `m_hat` of the super-twisting baseline is its fixed `m_nominal`: it estimates nothing, so",
        "  its m_hat convergence is never reached by construction.",
        "- m_hat and d_hat are not separately identifiable at hover (SPEC 2.d): the proposed law",
        "  learns m_hat*g - d_hat, almost all of it in m_hat.",
        "- A run never settled inside its window reads `not reached`.",
        "",
    ]
    return "\n".join(lines)


def plot_scenario(scenario: Scenario, runs: Sequence[RunResult], path: str | PathLike[str]) -> None:
    """One PNG: altitude and reference, thrust, m_hat against the true mass; laws overlaid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    ax_z, ax_u, ax_m = axes
    colors = {"lrsmc": "tab:blue", "stsmc": "tab:orange"}
    labels = {"lrsmc": "proposed (LR-SMC)", "stsmc": "super-twisting"}
    ref_drawn = False
    thrust_view: list[float] = []
    thrust_peak = 0.0
    for r in runs:
        rec = r.record
        t = rec["time"]
        c = colors.get(r.law)
        lab = labels.get(r.law, r.law)
        if not ref_drawn:
            ax_z.plot(t, rec["z_ref"], "k--", lw=1, label="z_ref")
            ax_m.plot(t, rec["mass"], "k--", lw=1, label="true mass")
            ref_drawn = True
        ax_z.plot(t, rec["z"], color=c, lw=1.2, label=lab)
        ax_u.plot(t, rec["thrust"], color=c, lw=0.8, label=lab)
        ax_m.plot(t, rec["m_hat"], color=c, lw=1.2, label=f"m_hat, {lab}")
        thrust_peak = max(thrust_peak, float(np.max(rec["thrust"])))
        late = rec["thrust"][t >= min(1.0, t[-1] / 2)]
        if late.size:
            thrust_view += [float(np.min(late)), float(np.max(late))]
    if thrust_view:
        lo, hi = min(thrust_view), max(thrust_view)
        pad = 0.1 * max(hi - lo, 1.0)
        ax_u.set_ylim(max(0.0, lo - pad), hi + pad)
        if thrust_peak > hi + pad:
            ax_u.text(0.01, 0.95, f"initial transient (peak {thrust_peak:.0f} N) clipped from view",
                      transform=ax_u.transAxes, va="top", fontsize=8, color="gray")
    ax_z.set_ylabel("altitude z [m]")
    ax_u.set_ylabel("thrust [N]")
    ax_m.set_ylabel("mass [kg]")
    ax_m.set_xlabel("time [s]")
    step_ms = runs[0].step * 1e3 if runs else float("nan")
    ax_z.set_title(f"{scenario.id}: {scenario.description} (step {step_ms:g} ms)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_demo(
    fmu_path: str | PathLike[str],
    out_dir: str | PathLike[str],
    step: float = 1e-3,
    scenarios: Sequence[Scenario] = DEMO_SCENARIOS,
    laws: Sequence[str] = tuple(LAWS),
    progress: Callable[[str], None] | None = None,
) -> list[RunResult]:
    """Fly every scenario with every law; write CSVs, one PNG per scenario and ``report.md``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs: list[RunResult] = []
    for sc in scenarios:
        sc_runs = []
        for law in laws:
            t0 = _time.perf_counter()
            rec = run_closed_loop(fmu_path, sc, law, step=step)
            wall = _time.perf_counter() - t0
            run = RunResult(scenario=sc, law=law, step=step, record=rec, wall_time=wall)
            run.csv_path = out / f"{sc.id}_{law}.csv"
            write_csv(run.csv_path, rec)
            run.metrics = compute_metrics(run)
            sc_runs.append(run)
            if progress is not None:
                progress(f"{sc.id} {law}: {rec.size} steps in {wall:.1f} s -> {run.csv_path}")
        png = out / f"{sc.id}.png"
        plot_scenario(sc, sc_runs, png)
        if progress is not None:
            progress(f"{sc.id}: plot -> {png}")
        runs.extend(sc_runs)
    report = out / "report.md"
    report.write_text(render_report(runs, str(fmu_path)), encoding="utf-8")
    if progress is not None:
        progress(f"report -> {report}")
    return runs
