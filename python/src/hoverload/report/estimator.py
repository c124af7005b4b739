"""The report's estimator sections (SPEC v2): v1 beside v2 on S2 and E1, and E2's estimator drift.

- :func:`v1_blocks`: for each scenario flown with the ``v1`` companion (the v1 estimator,
  :data:`hoverload.scenarios.V1_ESTIMATOR`) and each step, the SPEC 5 metrics of both laws with
  v2's defaults and with v1, side by side (the overlaid figure is the scenario's own);
- :func:`drift_blocks`: E2's figures of SPEC 4 (m_hat and d_hat at 60, 300, 600 s, max |m_hat - m|
  and max |d_hat| over 60-600 s, rms e) for both regressors and the super-twisting run, beside
  SPEC 2.h's figures from an independent simulation, beside the figure of m_hat and d_hat against
  time for both regressors (:func:`hoverload.report.figures.plot_drift` draws it; :func:`drift_pairs`
  picks its runs).

Nothing is typed in: every number comes from the runs' metrics (:mod:`hoverload.report.metrics`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, TypeVar

import numpy as np

from . import metrics as M
from ..master import Run

__all__ = ["V1_NAME", "SPEC_E2", "DRIFT_LINES", "pick_run", "v1_blocks", "drift_pairs", "drift_blocks"]

Block = tuple[Any, ...]

V1_NAME = "v1"
"""Name of the companion run with the v1 estimator."""

SPEC_E2 = {
    "desired": "m_hat within 0.07 kg of 2.8 kg from 60 s to 600 s, d_hat within 0.1 N, rms e 0.76 mm",
    "command": "m_hat 2.95 / 3.42 / 3.98 kg at 60 / 300 / 600 s, d_hat 11 N, rms e 1.42 mm",
    "stsmc": "rms e 0.62 mm",
}
"""SPEC 2.h's E2 figures (an independent one-dimensional simulation), quoted beside ours."""


def _f(x: float | None, unit: str = "", digits: int = 3) -> str:
    if x is None:
        return "not reached"
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g}" + (f" {unit}" if unit else "")


def _ms(x: float | None) -> str:
    if x is None:
        return "not reached"
    return "n/a" if not math.isfinite(x) else f"{x * 1e3:.3g} mm"


def pick_run(runs: Sequence[Run], law: str, companion: str | None, step: float) -> Run | None:
    """The run of this law, companion (None: the default run) and step, if flown."""
    for r in runs:
        if r.law == law and r.companion == companion and r.step is not None and abs(r.step - step) < 1e-12:
            return r
    return None


# ------------------------------------------------------------------------------ v1 beside v2
_EVENT_ROWS: list[tuple[str, Callable[[M.EventMetrics], str], bool]] = [
    ("recovery to 1 mm", lambda ev: _f(ev.recovery_1mm, "s"), False),
    ("recovery to 0.1 mm", lambda ev: _f(ev.recovery_01mm, "s"), False),
    ("peak |e| (20 s)", lambda ev: _f(ev.peak_e, "m"), False),
    ("peak |e'| (20 s)", lambda ev: _f(ev.peak_ed, "m/s"), False),
    ("m_hat within 5 % of |dm|", lambda ev: _f(ev.m_hat_conv, "s"), True),
]


def _v1_table(sc_id: str, step: float, runs: Sequence[Run], ms: dict[int, M.RunMetrics]) -> Block | None:
    cols = [(law, comp) for law in ("lrsmc", "stsmc") for comp in (None, V1_NAME)]
    picked = [pick_run([r for r in runs if r.scenario.id == sc_id], law, comp, step) for law, comp in cols]
    if any(r is None for r in picked):
        return None
    mets = [ms[id(r)] for r in picked if r is not None]
    rows: list[list[str]] = []
    for k, ev in enumerate(mets[0].events):
        for label, cell, lrsmc_only in _EVENT_ROWS:
            row = [f"{ev.delta_m:+g} kg at {ev.time:g} s: {label}"]
            for (law, _), m in zip(cols, mets):
                row.append("no estimator" if lrsmc_only and law == "stsmc" else cell(m.events[k]))
            rows.append(row)
    for k, w in enumerate(mets[0].ripple):
        rows.append([f"thrust p-p / mean, last 10 s of {w.start:g}-{w.end:g} s"]
                    + [f"{m.ripple[k].ripple.peak_to_peak * 100:.3g} %" for m in mets])
        rows.append([f"mean e, last 10 s of {w.start:g}-{w.end:g} s"]
                    + [_ms(_mean_e(r, max(w.start, w.end - M.RIPPLE_WINDOW), w.end)) for r in picked if r is not None])
    rows.append(["max |m_hat - m| (whole run)"] + [
        "m_nominal" if law == "stsmc" else _f(m.estimator.max_abs_error if m.estimator else None, "kg")
        for (law, _), m in zip(cols, mets)])
    rows.append(["m_hat range"] + [
        "m_nominal" if law == "stsmc" else f"{m.estimator.m_hat_min:.3g}-{m.estimator.m_hat_max:.3g} kg"
        for (law, _), m in zip(cols, mets) if m.estimator])
    rows.append(["steps at a thrust limit"] + [f"{m.saturated_fraction * 100:.3g} %" for m in mets])
    headers = ["metric (SPEC 5)", "LR-SMC v2", "LR-SMC v1", "ST-SMC v2", "ST-SMC v1"]
    return ("table", headers, rows)


def _mean_e(run: Run, start: float, end: float) -> float:
    mask = M.window_mask(run.record["time"], start, end)
    return float(np.mean(M.altitude_error(run.record)[mask])) if mask.any() else float("nan")


def v1_blocks(runs: Sequence[Run], ms: dict[int, M.RunMetrics], figures: dict[tuple[str, str], Path]) -> list[Block]:
    """The "v1 beside v2" section (empty if no scenario was flown with the v1 companion)."""
    ids = [sid for sid in dict.fromkeys(r.scenario.id for r in runs if r.companion == V1_NAME)]
    if not ids:
        return []
    blocks: list[Block] = [
        ("h", 2, "The v1 estimator beside v2's defaults"),
        ("p", "v2's defaults (`anti_windup=freeze`, `regressor=desired`, SPEC 2.g and 2.h) against the v1 "
              "estimator (`anti_windup=off`, `regressor=command`): the same flights, the same noise. The "
              "super-twisting law has no regressor; for it only the anti-windup of its integral changes. The "
              "figures of each scenario above overlay both (v1 dashed)."),
    ]
    for sid in ids:
        steps = sorted({r.step for r in runs if r.scenario.id == sid and r.companion == V1_NAME and r.step})
        for h in steps:
            table = _v1_table(sid, h, runs, ms)
            if table is None:
                continue
            sc = next(r.scenario for r in runs if r.scenario.id == sid)
            blocks.append(("h", 3, f"{sid} at {h * 1e3:g} ms: {sc.description}"))
            for (fid, label), path in figures.items():
                if fid == sid and label == _step_label(h):
                    blocks.append(("p", f"Overlaid figure: `{path.name}` in the {sid} section above (v2 solid, "
                                        "v1 dashed, in each law's colour)."))
            blocks.append(table)
    return blocks


def _step_label(h: float) -> str:
    return f"{h * 1e3:g} ms"


# ------------------------------------------------------------------------------ E2: drift
DRIFT_LINES = (("LR-SMC, regressor desired (v2)", "lrsmc", None),
               ("LR-SMC, regressor command (v1, eq. 26)", "lrsmc", "command"),
               ("ST-SMC", "stsmc", None))
"""The drift figure's and table's runs: label, law, companion."""

T = TypeVar("T")


def drift_pairs(items: Sequence[T], step: float, companion: Callable[[Any], str | None] = lambda r: r.companion
                ) -> list[tuple[str, T]]:
    """The runs (or the report's run specs) of :data:`DRIFT_LINES` at ``step`` that are there, labelled."""
    out = []
    for label, law, comp in DRIFT_LINES:
        for r in items:
            x: Any = r
            if (x.scenario.drift_times and x.law == law and companion(x) == comp and x.step is not None
                    and abs(x.step - step) < 1e-12):
                out.append((label, r))
                break
    return out


def _drift_row(label: str, r: Run, d: M.DriftStats) -> list[str]:
    lr = r.law == "lrsmc"
    cells = [label, r.step_label]
    for (_, t_sample, m_hat, d_hat), (m_mean, d_mean) in zip(d.at, d.mean_before):
        cells.append(f"{m_hat:.4g} kg / {d_hat:.3g} N (10 s mean {m_mean:.4g} kg / {d_mean:.3g} N)" if lr else "-")
    cells += [_f(d.max_abs_m_error, "kg") if lr else f"- (m_nominal {r.record['m_hat'][0]:g} kg)",
              _f(d.max_abs_d_hat, "N") if lr else "-", _ms(d.rms_e)]
    return cells


def drift_blocks(runs: Sequence[Run], ms: dict[int, M.RunMetrics], figures: Mapping[float, Path]) -> list[Block]:
    """The "estimator drift" section, with its figure per step (``figures``: step -> PNG, drawn
    by :func:`hoverload.report.figures.plot_drift`)."""
    steps = sorted({r.step for r in runs if r.scenario.drift_times and r.step})
    if not steps:
        return []
    sc = next(r.scenario for r in runs if r.scenario.drift_times)
    blocks: list[Block] = [
        ("h", 2, f"Estimator drift ({sc.id}, SPEC 4)"),
        ("p", f"{sc.description}. The mass law of eq. 26 multiplies s by u_hat_1z, which carries the sensor noise "
              "through its feedback terms, so under noise m_hat drifts up and d_hat follows it (SPEC 2.h); "
              "`regressor=desired` (v2's default) multiplies s by g + az_ref instead. Values \"at\" a time are "
              "the last sample at or before it (at 600 s: the last step's sample), with the mean over the 10 s before it. This report flies "
              f"{sc.id} at {' and '.join(_step_label(h) for h in steps)}; SPEC's figures are for 1 ms."),
    ]
    for h in steps:
        pairs = drift_pairs(runs, h)
        if not pairs:
            continue
        blocks.append(("img", figures[h].name, f"{sc.id} at {_step_label(h)}: m_hat, d_hat and rms e, both regressors"))
        rows = []
        times: tuple[float, ...] = ()
        for label, r in pairs:
            d = ms[id(r)].drift
            if d is None:
                continue
            times = tuple(x for x, *_ in d.at)
            rows.append(_drift_row(label, r, d))
        if rows:
            first = next(ms[id(r)].drift for _, r in pairs if ms[id(r)].drift is not None)
            assert first is not None
            w = f"{first.start:g}-{first.end:g} s"
            headers = (["run", "step"] + [f"m_hat / d_hat at {x:g} s" for x in times]
                       + [f"max |m_hat - m| {w}", f"max |d_hat| {w}", f"rms e {w}"])
            blocks.append(("table", headers, rows))
        moves = []
        for label, r in pairs:
            d = ms[id(r)].drift
            if d is not None and r.law == "lrsmc" and len(d.at) >= 2:
                (m0, d0), (m1, d1) = d.mean_before[0], d.mean_before[-1]
                band = "" if r.companion else f" (its noise band: std of m_hat {_f(d.m_hat_std, 'kg')} over {d.start:g}-{d.end:g} s)"
                moves.append(f"{label}: m_hat {m1 - m0:+.3g} kg and d_hat {d1 - d0:+.3g} N from {d.at[0][0]:g} s to "
                             f"{d.at[-1][0]:g} s{band}")
        if moves:
            blocks.append(("p", f"At {_step_label(h)}, the 10 s means moved by: " + "; ".join(moves) + "."))
    blocks.append(("p", "SPEC 2.h's figures for 1 ms (an independent one-dimensional simulation, for comparison): "
                        f"`desired`: {SPEC_E2['desired']}; `command`: {SPEC_E2['command']}; super-twisting: "
                        f"{SPEC_E2['stsmc']}."))
    return blocks
