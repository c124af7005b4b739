"""The report's section "The observer beside the raw measurements" (SPEC 2.i, v3).

E1 and E2, the scenarios with sensor noise, are flown with SPEC v3's default ``observer=kalman`` and
with the companion ``observer=off`` (v2: the law on the raw noisy z and vz), both laws.  Per scenario
and step this section shows the thrust figure (:func:`hoverload.report.figures.plot_thrust`: the
whole flight and a window of a few tenths of a second, sample by sample) and a table, v3 beside v2 for
each law, of SPEC 5's ripple and chatter under noise and what the observer costs or gives in
altitude: the chatter of every segment and the worst, the ripple (p-p and std over the last 10 s of
each window), peak |e| after each load event, rms e over the scenario's error window.

A summary table first: the worst-segment chatter of every run, the figure SPEC 7's **thrust smooth**
judges (<= 5 %).  SPEC 2.i's own table (an independent 1-D simulation) is quoted beside it.
Nothing is typed in: every number comes from the runs' metrics (:mod:`hoverload.report.metrics`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from . import metrics as M
from .estimator import pick_run
from ..master import Run
from ..scenarios import OBSERVER_OFF_COMPANION

__all__ = ["OFF_NAME", "SPEC_2I", "observer_blocks"]

Block = tuple[Any, ...]

OFF_NAME = OBSERVER_OFF_COMPANION.name
"""Name of the companion run with ``observer=off``."""

SPEC_2I = ("E2's first 60 s, seed 1, thrust std / hover: LR-SMC off 12.0 %, kalman 2.4 %; ST-SMC off 3.7 %, "
           "kalman 2.7 %; rms e 0.72 -> 0.52 mm (LR-SMC), 0.61 -> 0.59 mm (ST-SMC); E1 peak |e| after +1 kg / "
           "-1.5 kg: LR-SMC 53 / 23 mm off, 50 / 25 mm kalman")
"""SPEC 2.i's measured table (an independent one-dimensional simulation), quoted beside ours."""

COLUMNS = (("lrsmc", None), ("lrsmc", OFF_NAME), ("stsmc", None), ("stsmc", OFF_NAME))
HEADERS = ["metric (SPEC 5)", "LR-SMC v3 (kalman)", "LR-SMC v2 (off)", "ST-SMC v3 (kalman)", "ST-SMC v2 (off)"]


def _pct(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x * 100:.3g} %"


def _mm(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x * 1e3:.3g} mm"


def _pick(runs: Sequence[Run], sid: str, law: str, companion: str | None, step: float) -> Run | None:
    return pick_run([r for r in runs if r.scenario.id == sid], law, companion, step)


def worst_chatter_text(m: M.RunMetrics) -> str:
    w = M.worst_chatter(m.chatter)
    if w is None:
        return "n/a"
    return f"{_pct(w.chatter.relative)} ({w.start:g}-{w.end:g} s)"


def _table(picked: Sequence[Run], ms: Mapping[int, M.RunMetrics]) -> Block:
    mets = [ms[id(r)] for r in picked]
    rows: list[list[str]] = []
    for k, w in enumerate(mets[0].chatter):
        rows.append([f"chatter, last 5 s of {w.start:g}-{w.end:g} s"] + [_pct(m.chatter[k].chatter.relative) for m in mets])
    rows.append(["chatter, worst segment"] + [worst_chatter_text(m) for m in mets])
    for k, w in enumerate(mets[0].ripple):
        rows.append([f"ripple p-p / mean, last 10 s of {w.start:g}-{w.end:g} s"]
                    + [_pct(m.ripple[k].ripple.peak_to_peak) for m in mets])
        rows.append([f"thrust std / mean, last 10 s of {w.start:g}-{w.end:g} s"]
                    + [_pct(m.ripple[k].ripple.std) for m in mets])
        rows.append([f"mean thrust, last 10 s of {w.start:g}-{w.end:g} s"] + [f"{m.ripple[k].ripple.mean:.4g} N" for m in mets])
    for k, ev in enumerate(mets[0].events):
        rows.append([f"peak |e| after {ev.delta_m:+g} kg at {ev.time:g} s"] + [_mm(m.events[k].peak_e) for m in mets])
    if all(m.error_stats is not None for m in mets):
        es = mets[0].error_stats
        assert es is not None
        rows.append([f"rms e, {es.start:g}-{es.end:g} s"] + [_mm(m.error_stats.rms) for m in mets if m.error_stats])
    rows.append(["steps at a thrust limit"] + [_pct(m.saturated_fraction) for m in mets])
    return ("table", HEADERS, rows)


def observer_blocks(runs: Sequence[Run], ms: Mapping[int, M.RunMetrics],
                    figures: Mapping[tuple[str, float], Path]) -> list[Block]:
    """The section (empty if no scenario was flown with the ``observer=off`` companion)."""
    pairs = sorted({(r.scenario.id, r.step) for r in runs if r.companion == OFF_NAME and r.step},
                   key=lambda p: ([r.scenario.id for r in runs].index(p[0]), p[1]))
    if not pairs:
        return []
    blocks: list[Block] = [
        ("h", 2, "The observer (v3) beside the raw measurements (v2)"),
        ("p", "SPEC v3 runs both laws on a three-state Kalman filter's estimates z_hat, vz_hat of the noisy "
              "measurements (`observer=kalman`, the default, SPEC 2.i); `observer=off` is v2's law on the raw "
              "samples. E1 and E2 are flown both ways with the same noise. **chatter** (SPEC 5, v3) is the rms of "
              "the thrust about its centred 0.1 s moving mean over the last 5 s of each segment (windows inside "
              "the segment), divided by the segment's mean thrust: the ripple under noise, blind to the slow "
              "moves of a law rejecting a disturbance; SPEC 7's **thrust smooth** asks for <= 5 % in every "
              "segment. The ripple is SPEC 5's p-p (and std) over the last 10 s of each window, divided by its mean."),
    ]
    rows = []
    for sid, h in pairs:
        picked = [_pick(runs, sid, law, comp, h) for law, comp in COLUMNS]
        rows.append([sid, f"{h * 1e3:g} ms"] + [worst_chatter_text(ms[id(r)]) if r is not None else "-" for r in picked])
    blocks.append(("p", "Chatter, worst segment (SPEC 5), every run with sensor noise:"))
    blocks.append(("table", ["scenario", "step"] + HEADERS[1:], rows))
    blocks.append(("p", f"SPEC 2.i's table, for comparison (not the same measure: {SPEC_2I})."))
    for sid, h in pairs:
        picked = [_pick(runs, sid, law, comp, h) for law, comp in COLUMNS]
        if any(r is None for r in picked):
            continue
        sc = next(r.scenario for r in runs if r.scenario.id == sid)
        blocks.append(("h", 3, f"{sid} at {h * 1e3:g} ms, observer kalman and off: {sc.description}"))
        path = figures.get((sid, h))
        if path is not None:
            blocks.append(("img", path.name, f"{sid} at {h * 1e3:g} ms: thrust, observer kalman (v3) and off (v2)"))
        blocks.append(_table([r for r in picked if r is not None], ms))
    return blocks
