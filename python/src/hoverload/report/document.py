"""The report: fly every scenario with both laws, compute SPEC 5 metrics, judge SPEC 6 claims.

:func:`make_report` flies each scenario of SPEC section 4 with both laws at each of its
communication steps (``Scenario.steps``: 1 ms, and 10 ms where the sampling matters; see
:mod:`hoverload.scenarios`) plus its companion runs, and writes into the output folder:

- ``<scenario>_<law>[_<companion>]_<step>.csv`` and ``.json``: the record and the run's metadata
  (parameters, plant, FMU GUID, noise seed, wall time, FMU warnings);
- ``<scenario>_<step>.png``: altitude and reference, error, thrust, m_hat against the true mass,
  d_hat and velocity error, both laws overlaid (companions dashed, in their law's colour);
- ``E2_drift_<step>.png``: E2's m_hat, d_hat and rms e against time for both regressors and the
  super-twisting run (:mod:`hoverload.report.estimator`, which also writes the "v1 beside v2" and
  "estimator drift" sections);
- ``<scenario>_me_10ms.png``: S2 and E1 at 10 ms with the plant FMU's Model Exchange interface beside the
  Co-Simulation runs (:mod:`hoverload.report.me`, which also writes that section);
- ``report.md`` (figures linked) and ``report.html`` (self-contained, figures as data URIs), with
  the claims table, a metrics table per scenario and the run table with the step rates.

The claim verdicts are computed by :mod:`hoverload.report.claims`; nothing here types one in.
"""

from __future__ import annotations

import base64
import html
import math
import re
import time as _time
from dataclasses import dataclass
from datetime import datetime, timezone
from os import PathLike
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import claims as C
from . import estimator as ER
from . import metrics as M
from . import me as RM
from . import observer as OB
from ..master import Run
from .pool import TaskError
from .tasks import ReportOptions, RunSpec, execute, figure_plan, plan
from ..scenarios import Scenario

__all__ = ["ReportOptions", "RunSpec", "Report", "TaskError", "plan", "make_report", "claims_text",
           "readme_claims_table", "update_readme"]

Block = tuple[Any, ...]


@dataclass
class Report:
    options: ReportOptions
    runs: list[Run]
    metrics: dict[int, M.RunMetrics]
    claims: list[C.ClaimResult]
    figures: list[Path]
    markdown_path: Path
    html_path: Path
    wall_time: float
    plant_description: str = ""

    @property
    def total_steps(self) -> int:
        return sum(r.record.size for r in self.runs)

    @property
    def loop_time(self) -> float:
        return sum(r.wall_time for r in self.runs)


# ------------------------------------------------------------------------------ text
def _f(value: float | None, unit: str = "", digits: int = 3) -> str:
    if value is None:
        return "not reached"
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a" if math.isnan(value) else "inf"
    return f"{value:.{digits}g}{(' ' + unit) if unit else ''}"


def _pct(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{value * 100:.3g} %"


def _law_cell(run: Run) -> str:
    return run.law + (f" ({run.companion})" if run.companion else "")


def _scenario_blocks(sc: Scenario, runs: Sequence[Run], ms: dict[int, M.RunMetrics], figures: dict[tuple[str, str], Path]) -> list[Block]:
    blocks: list[Block] = [("h", 3, f"{sc.id}: {sc.description}")]
    facts = [f"duration {sc.duration:g} s", f"communication steps {', '.join(f'{h * 1e3:g} ms' for h in sc.steps)}"]
    if sc.plant:
        facts.append("plant " + ", ".join(f"`{k}={v}`" for k, v in sc.plant.items()))
    if sc.controller:
        facts.append("controller " + ", ".join(f"`{k}={v}`" for k, v in sc.controller.items()))
    if sc.noise:
        facts.append(
            f"noise added to the controller's z and vz: sigma {sc.noise.sigma_z:g} m and {sc.noise.sigma_vz:g} m/s, "
            f"numpy default_rng seed {sc.noise.seed}"
        )
    for comp in sc.companions:
        facts.append(f"companion `{comp.name}` ({', '.join(comp.laws)}): {comp.description}")
    blocks.append(("p", "; ".join(facts) + "."))
    for run in runs:
        if run.shortened:
            blocks.append(("p", f"Shortened run: flown for {run.duration:g} s of {sc.duration:g} s."))
            break
    for (sid, step), path in figures.items():
        if sid == sc.id:
            blocks.append(("img", path.name, f"{sc.id}, {step}"))
    with_steps = [r for r in runs if ms[id(r)].steps]
    if with_steps:
        rows = []
        for r in with_steps:
            for s in ms[id(r)].steps:
                rows.append([_law_cell(r), r.step_label, f"{s.time:g} s: {s.z_from:g} -> {s.z_to:g} m",
                             _f(s.band, "m"), _f(s.ts_band, "s"), _f(s.ts_1mm, "s")])
        blocks.append(("p", "Settling after each reference change (to the end of its segment):"))
        blocks.append(("table", ["law", "step", "reference change", "2 % band", "ts(2 %)", "ts(1 mm)"], rows))
    with_events = [r for r in runs if ms[id(r)].events]
    if with_events:
        rows = []
        for r in with_events:
            for ev in ms[id(r)].events:
                conv = "no estimator" if r.law == "stsmc" else _f(ev.m_hat_conv, "s")
                rows.append([_law_cell(r), r.step_label, f"{ev.delta_m:+g} kg at {ev.time:g} s",
                             _f(ev.recovery_1mm, "s"), _f(ev.recovery_01mm, "s"), _f(ev.peak_e, "m"),
                             _f(ev.peak_ed, "m/s"), conv, _f(ev.m_hat_ptp_last, "kg")])
        blocks.append(("p", "After each load event (recovery: to the end of the segment; peaks within 20 s):"))
        blocks.append(("table", ["law", "step", "event", "recovery (1 mm)", "recovery (0.1 mm)", "peak |e|",
                                 "peak |e'|", "m_hat within 5 % of |dm|", "m_hat p-p, last 10 s"], rows))
    if sc.error_window is not None:
        rows = []
        for r in runs:
            es = ms[id(r)].error_stats
            if es is not None:
                rows.append([_law_cell(r), r.step_label, f"{es.start:g}-{es.end:g} s", _f(es.rms, "m"), _f(es.max, "m")])
        if rows:
            blocks.append(("table", ["law", "step", "window", "rms e", "max |e|"], rows))
    rows = []
    for r in runs:
        for w, c in zip(ms[id(r)].ripple, ms[id(r)].chatter):
            rows.append([_law_cell(r), r.step_label, f"{w.start:g}-{w.end:g} s", _f(w.ripple.mean, "N", 4),
                         _pct(w.ripple.peak_to_peak), _pct(w.ripple.std), _pct(c.chatter.relative)])
    blocks.append(("p", "Thrust ripple over the last 10 s of each window, and its chatter (SPEC 5: rms about the "
                        "centred 0.1 s moving mean over the last 5 s, divided by the window's mean thrust):"))
    blocks.append(("table", ["law", "step", "window", "mean thrust", "p-p / mean", "std / mean", "chatter"], rows))
    rows = []
    for r in runs:
        est = ms[id(r)].estimator
        assert est is not None
        rows.append([_law_cell(r), r.step_label, _f(est.max_abs_error, "kg"), _f(est.max_ratio),
                     f"{est.m_hat_min:.3g}-{est.m_hat_max:.3g} kg",
                     f"{float(np.min(r.record['mass'])):.3g}-{float(np.max(r.record['mass'])):.3g} kg",
                     _pct(ms[id(r)].saturated_fraction)])
    blocks.append(("p", "Mass estimate over the whole run (the ST-SMC's m_hat is its fixed m_nominal) and thrust limits:"))
    blocks.append(("table", ["law", "step", "max |m_hat - m|", "max m_hat/m or m/m_hat", "m_hat range",
                             "true mass range", "saturated"], rows))
    return blocks


def _claims_blocks(claims: Sequence[C.ClaimResult]) -> list[Block]:
    rows = []
    for c in claims:
        measured = C.figures_text(c.figures) if c.figures else "-"
        if c.notes:
            measured += " (" + "; ".join(c.notes) + ")"
        ten = C.figures_text(c.figures_10ms) if c.figures_10ms else "-"
        rows.append([str(c.number), c.claim, c.source, measured, ten, c.direction_text + ": " + c.basis(), f"**{c.verdict}**"])
    text = (
        f"Verdicts are computed by `hoverload.report.claims` from the 1 ms runs, never typed in. A figure is "
        f"*within* if it is within a factor {C.FACTOR:g} of the paper's, *favourable* / *unfavourable* if "
        f"better / worse than that (for an ST-SMC figure, favourable means the baseline does even worse than "
        f"the paper says). **not reproduced**: the paper's direction fails; **direction only**: it holds but "
        f"some figure is unfavourable; **better**: it holds, nothing is unfavourable and a figure of the "
        f"proposed controller is favourable; **reproduced**: everything within the factor; **not evaluated**: "
        f"the runs it needs were not flown whole. Claim 7 has no figure in the paper: \"much less\" is read as "
        f"\"by at least the factor\". Claim 8 reads \"back at the setpoint\" as |e| within "
        f"{C.CLAIM8_BAND_FRACTION * 100:g} % of the 5 m climb, as SPEC 5 does for settling. Claim 4n is claim 4 "
        f"judged on E2's thrust under RTK noise by SPEC 5's chatter (rms about the centred 0.1 s moving mean over "
        f"the last 5 s of the segment, over its mean thrust), the paper's figures and the same rule. The 10 ms "
        f"column is for information."
    )
    return [
        ("h", 2, "The paper's claims (SPEC section 6)"),
        ("p", text),
        ("table", ["#", "claim", "run", "measured (1 ms)", "measured (10 ms)", "basis", "verdict"], rows),
    ]


def claims_text(claims: Sequence[C.ClaimResult], plant: str = "") -> str:
    """The claims table for a terminal."""
    lines = [f"Paper claims (SPEC section 6){' - plant ' + plant if plant else ''}:"]
    for c in claims:
        lines.append(f"  {c.number}. [{c.verdict}] {c.claim}")
        if c.figures:
            lines.append(f"       measured (1 ms): {C.figures_text(c.figures)}")
        if c.notes:
            lines.append(f"       {'; '.join(c.notes)}")
        lines.append(f"       basis: {c.direction_text}: {c.basis()}")
    return "\n".join(lines)


README_BEGIN = "<!-- claims:begin -->"
README_END = "<!-- claims:end -->"


def readme_claims_table(claims: Sequence[C.ClaimResult]) -> str:
    """The claims table as the README carries it: number, claim, run, the 1 ms figures, verdict."""
    lines = ["| # | claim (paper) | run | measured (1 ms; paper in brackets) | verdict |", "|---|---|---|---|---|"]
    for c in claims:
        measured = C.figures_text(c.figures) if c.figures else "-"
        if c.notes:
            measured += " (" + "; ".join(c.notes) + ")"
        cells = [str(c.number), c.claim, c.source, measured, f"**{c.verdict}**"]
        lines.append("| " + " | ".join(x.replace("|", "\\|").replace("\n", " ") for x in cells) + " |")
    return "\n".join(lines) + "\n"


def update_readme(path: str | PathLike[str], claims: Sequence[C.ClaimResult], stamp: str) -> None:
    """Replace the README's block between :data:`README_BEGIN` and :data:`README_END` with
    ``stamp`` (one line saying which run) and :func:`readme_claims_table`."""
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    i, j = text.find(README_BEGIN), text.find(README_END)
    if i < 0 or j < i:
        raise ValueError(f"{p} has no {README_BEGIN} ... {README_END} block")
    block = f"{README_BEGIN}\n{stamp}\n\n{readme_claims_table(claims)}"
    p.write_text(text[:i] + block + text[j:], encoding="utf-8")


def _observations(runs: Sequence[Run], ms: dict[int, M.RunMetrics]) -> list[str]:
    """Facts worth a sentence, computed from the runs."""
    notes = []
    for r in runs:
        est = ms[id(r)].estimator
        if r.law != "lrsmc" or est is None or r.step != 1e-3:
            continue
        if est.max_ratio > 1.5:
            rec = r.record
            k = int(np.argmax(np.maximum(rec["m_hat"] / rec["mass"], rec["mass"] / rec["m_hat"])))
            notes.append(
                f"{r.scenario.id}{' (' + r.companion + ')' if r.companion else ''}, LR-SMC at 1 ms: m_hat reached "
                f"{rec['m_hat'][k]:.3g} kg at t = {rec['time'][k]:.3g} s against a true mass of {rec['mass'][k]:.3g} kg "
                f"(thrust saturated in {ms[id(r)].saturated_fraction * 100:.3g} % of the steps of the run)."
            )
    return notes


def _document(report_runs: Sequence[Run], ms: dict[int, M.RunMetrics], claims: Sequence[C.ClaimResult],
              figures: dict[tuple[str, str], Path], options: ReportOptions, plant_description: str,
              wall_time: float, estimator_blocks: Sequence[Block] = (), me_blocks: Sequence[Block] = (),
              me_runs: Sequence[Run] = ()) -> list[Block]:
    total = sum(r.record.size for r in report_runs)
    loop = sum(r.wall_time for r in report_runs)
    guid = report_runs[0].controller_guid if report_runs else ""
    shortened = any(r.shortened for r in report_runs)
    blocks: list[Block] = [
        ("h", 1, "Hoverload report"),
        ("p", f"Generated {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}. Controller: "
              f"`{options.controller_fmu}` (GUID `{guid}`). Plant: {plant_description}. Gauss-Seidel master, "
              f"controller first (SPEC section 1); metrics as SPEC section 5 defines them, on the true errors "
              f"z - z_ref and vz - vz_ref."),
    ]
    if shortened:
        blocks.append(("p", f"**Shortened report** (every scenario cut to at most {options.max_duration:g} s): "
                            "claims that need a whole scenario are not evaluated."))
    blocks += _claims_blocks(claims)
    blocks.append(("h", 2, "Scenarios (SPEC section 4)"))
    blocks.append(("p", "1 ms for every scenario; 10 ms as well where the sample rate changes what SPEC 5 measures "
                        "(S1a transient, S2 recovery and ripple, S3 disturbance rejection, E1 flight test); S1b "
                        "repeats S1a's kind of step and S1p's estimator divergence is structural, so they fly at "
                        "1 ms only."))
    for sc in options.scenarios:
        sc_runs = [r for r in report_runs if r.scenario.id == sc.id]
        if sc_runs:
            blocks += _scenario_blocks(sc, sc_runs, ms, figures)
    blocks += list(estimator_blocks)
    blocks += list(me_blocks)
    blocks.append(("h", 2, "Runs"))
    rows = [[r.scenario.id, _law_cell(r) + (" (ME plant)" if r.plant_interface == "me" else ""), r.step_label,
             f"{r.duration:g} s", str(r.record.size),
             f"{r.wall_time:.2f} s", f"{r.steps_per_second / 1e3:.1f}k", str(r.noise_seed) if r.noise_seed is not None else "-",
             str(len(r.fmu_log))] for r in [*report_runs, *me_runs]]
    blocks.append(("table", ["scenario", "law", "step", "flown", "steps", "loop time", "steps/s", "noise seed",
                             "FMU warnings"], rows))
    blocks.append(("p", f"{total} steps in {loop:.1f} s of stepping loops ({total / loop / 1e3 if loop > 0 else 0:.1f}k "
                        f"steps/s on average; the whole report took {wall_time:.1f} s with metrics, figures and CSVs)."))
    warnings = [f"{r.name}: {line}" for r in report_runs for line in r.fmu_log]
    if warnings:
        blocks.append(("p", "FMU log lines of status warning or worse:"))
        blocks.append(("pre", "\n".join(warnings[:50])))
    notes = [
        "m_hat and d_hat are not separately identifiable at hover (SPEC 2.d): the proposed law learns the total "
        "thrust bias m_hat*g - d_hat, almost all of it in m_hat.",
        "The ST-SMC has no estimator: its m_hat output is its fixed m_nominal, so its m_hat convergence is never "
        "reached by construction.",
        "The estimators are driven by s, never by the clamped thrust (SPEC 2.f). With v2's `anti_windup=freeze` "
        "(SPEC 2.g) m_hat and d_hat, and the ST-SMC's integral I, are held over a step where the unlimited "
        "command is beyond a thrust limit and their update would push it further; the v1 companion runs "
        "(`anti_windup=off`) integrate through the limit.",
        "The mass law uses v2's regressor g + az_ref (`regressor=desired`, SPEC 2.h) in every run but the "
        "companions named v1 or command, which use eq. 26's u_hat_1z.",
        "Both laws run on the Kalman filter's estimates z_hat, vz_hat (SPEC v3's `observer=kalman`, 2.i) in every "
        "run but the companions named observer_off, which feed the raw measurements to the law (v2).",
    ] + _observations(report_runs, ms)
    blocks.append(("h", 2, "Notes"))
    blocks += [("li", n) for n in notes]
    return blocks


# ------------------------------------------------------------------------------ rendering
def render_markdown(blocks: Sequence[Block]) -> str:
    out: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind == "h":
            out += ["#" * b[1] + " " + b[2], ""]
        elif kind == "p":
            out += [b[1], ""]
        elif kind == "li":
            out.append(f"- {b[1]}")
        elif kind == "img":
            out += [f"![{b[2]}]({b[1]})", ""]
        elif kind == "pre":
            out += ["```", b[1], "```", ""]
        elif kind == "table":
            headers, rows = b[1], b[2]

            def cell(x: str) -> str:
                return str(x).replace("|", "\\|").replace("\n", " ")

            out.append("| " + " | ".join(cell(h) for h in headers) + " |")
            out.append("|" + "---|" * len(headers))
            out += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
            out.append("")
    return "\n".join(out).rstrip() + "\n"


_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")
_EM = re.compile(r"\*([^*]+)\*")


def _html_inline(text: str) -> str:
    s = html.escape(str(text), quote=False)
    s = _CODE.sub(r"<code>\1</code>", s)
    s = _BOLD.sub(r"<strong>\1</strong>", s)
    return _EM.sub(r"<em>\1</em>", s)


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 3px 6px; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
img { max-width: 100%; border: 1px solid #ddd; }
code { background: #f5f5f5; padding: 0 2px; }
pre { background: #f5f5f5; padding: 0.5em; overflow-x: auto; font-size: 0.8em; }
"""


def render_html(blocks: Sequence[Block], folder: Path) -> str:
    out = ["<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Hoverload report</title>",
           f"<style>{_CSS}</style></head><body>"]
    in_list = False
    for b in blocks:
        kind = b[0]
        if kind != "li" and in_list:
            out.append("</ul>")
            in_list = False
        if kind == "h":
            out.append(f"<h{b[1]}>{_html_inline(b[2])}</h{b[1]}>")
        elif kind == "p":
            out.append(f"<p>{_html_inline(b[1])}</p>")
        elif kind == "li":
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{_html_inline(b[1])}</li>")
        elif kind == "img":
            data = base64.b64encode((folder / b[1]).read_bytes()).decode("ascii")
            out.append(f"<figure><img alt=\"{html.escape(b[2])}\" src=\"data:image/png;base64,{data}\">"
                       f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
        elif kind == "pre":
            out.append(f"<pre>{html.escape(b[1])}</pre>")
        elif kind == "table":
            headers, rows = b[1], b[2]
            out.append("<table><thead><tr>" + "".join(f"<th>{_html_inline(h)}</th>" for h in headers) + "</tr></thead><tbody>")
            out += ["<tr>" + "".join(f"<td>{_html_inline(c)}</td>" for c in row) + "</tr>" for row in rows]
            out.append("</tbody></table>")
    if in_list:
        out.append("</ul>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------ driver
def make_report(options: ReportOptions) -> Report:
    """Fly, measure, plot, judge and write; see the module docstring."""
    t_start = _time.perf_counter()
    out = Path(options.out)
    out.mkdir(parents=True, exist_ok=True)
    specs = plan(options)
    if not specs:
        raise ValueError("nothing to fly: no scenario has one of the requested steps")
    figure_specs = figure_plan(specs, options)
    flown = execute(specs, figure_specs, options)
    runs = [f.run for f in flown if f.run.plant_interface == "cs"]
    me_runs = [f.run for f in flown if f.run.plant_interface == "me"]
    ms = {id(f.run): f.metrics for f in flown}
    plant_description = next((r.plant_description for r in runs if r.plant_description), "")
    figures = {(f.scenario.id, f"{f.step * 1e3:g} ms"): f.path for f in figure_specs if f.kind == "scenario"}
    drift_figures = {f.step: f.path for f in figure_specs if f.kind == "drift"}
    thrust_figures = {(f.scenario.id, f.step): f.path for f in figure_specs if f.kind == "thrust"}
    estimator_blocks = (ER.v1_blocks(runs, ms, figures) + ER.drift_blocks(runs, ms, drift_figures)
                        + OB.observer_blocks(runs, ms, thrust_figures))
    claims = C.evaluate_claims(runs, ms)
    pairs = [(next(r for r in runs if (r.scenario.id, r.law, r.step, r.companion) == (m.scenario.id, m.law, m.step, None)), m)
             for m in me_runs]
    me_blocks = RM.me_blocks(pairs, ms, out)
    me_figures = [out / f"{cs.scenario.id}_me_{cs.step * 1e3:g}ms.png" for cs, _ in pairs]
    wall = _time.perf_counter() - t_start
    blocks = _document(runs, ms, claims, figures, options, plant_description, wall, estimator_blocks, me_blocks,
                       me_runs)
    md_path = out / "report.md"
    html_path = out / "report.html"
    md_path.write_text(render_markdown(blocks), encoding="utf-8")
    html_path.write_text(render_html(blocks, out), encoding="utf-8")
    return Report(options, runs, ms, claims,
                  list(figures.values()) + list(drift_figures.values()) + me_figures
                  + list(thrust_figures.values()), md_path,
                  html_path, _time.perf_counter() - t_start, plant_description)
