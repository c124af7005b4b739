"""The report's figures: what a run contributes to them (:class:`RunCurves`) and how they are drawn.

:func:`run_curves` reduces a run's record to what its figures draw: every curve as its min/max
envelope over :data:`PLOT_BUCKETS` time buckets, the extremes the axes limits need and E2's rms of e
over 10 s blocks.  It runs where the run was flown (a report worker), so only these few hundred
kilobytes travel to whichever process draws the figure, never the record.

:func:`plot_scenario` draws one scenario at one step (altitude, error, thrust, mass, d_hat,
velocity error; runs overlaid), :func:`plot_drift` E2's m_hat, d_hat and rms e against time,
:func:`plot_thrust` the thrust of each law with and without the observer (SPEC 2.i): the whole flight
beside a window of a few tenths of a second drawn sample by sample, where the chatter is visible.  Both
use a fixed layout (:func:`_fixed_layout`: margins in inches, the y labels in one column) instead
of ``tight_layout``, which measured every text of the figure before the real draw measured them
again: one draw per figure, at the dpi of the PNG.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from os import PathLike
from typing import Any, Sequence

import numpy as np

from . import metrics as M
from ..master import Run
from .plotting import fixed_margins, pyplot
from ..scenarios import LAW_LABELS, Scenario, observer_name

__all__ = ["PLOT_BUCKETS", "RunCurves", "run_curves", "plot_scenario", "plot_drift", "plot_thrust"]

PLOT_BUCKETS = 2500
"""Curves longer than twice this are drawn as their min/max envelope over this many time buckets
(each bucket contributes its minimum and its maximum, in time order): the picture keeps every
extreme, ripple band and spike, at a fraction of the drawing time."""

DPI = 90
"""Resolution of the PNGs (the figure is laid out and drawn at it)."""

COLORS = {"lrsmc": "tab:blue", "stsmc": "tab:orange"}
COMPANION_COLOR = "tab:green"
DRIFT_COLORS = ("tab:blue", "tab:red", "tab:orange")

Curve = tuple[np.ndarray, np.ndarray]


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = PLOT_BUCKETS) -> Curve:
    """``(t, y)`` as its min/max envelope (see :data:`PLOT_BUCKETS`); short curves unchanged."""
    n = y.size
    if n <= 2 * buckets:
        return t, y
    size = n // buckets
    m = size * buckets
    yb = y[:m].reshape(buckets, size)
    tb = t[:m].reshape(buckets, size)
    i_min = np.argmin(yb, axis=1)
    i_max = np.argmax(yb, axis=1)
    rows = np.arange(buckets)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    tt = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    yy = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    if m < n:
        tt = np.concatenate([tt, t[m:]])
        yy = np.concatenate([yy, y[m:]])
    return tt, yy


@dataclass
class RunCurves:
    """What one run contributes to the figures (see the module docstring)."""

    law: str
    companion: str | None
    label: str
    """The legend's name of the run: the law, and the companion if any."""
    step_label: str
    curves: dict[str, Curve]
    """Envelopes of z_ref, mass, z, e, thrust, m_hat, d_hat, e' (``ve``) and d against time."""
    m_range: tuple[float, float, float, float]
    """min and max of the true mass, min and max of m_hat [kg]."""
    thrust_peak: float
    """max thrust [N]."""
    thrust_late: tuple[float, float] | None
    """min and max thrust from 1 s (or half the run) on [N]; None: no such rows."""
    ends: tuple[float, float, float, float]
    """first and last time [s], first and last true mass [kg]."""
    rms_e: Curve
    """rms of e over 10 s blocks [m] at each block's middle [s] (E2's drift figure)."""
    thrust_zoom: Curve | None = None
    """Every thrust sample of the scenario's ``thrust_zoom`` window (the last as long a window flown, for
    a shortened run) [s], [N]; None: the scenario has no thrust figure."""
    observer: str = "kalman"
    """The run's ``observer`` setting (its companion's, else SPEC v3's default)."""
    zoom_window: tuple[float, float] | None = None
    """The ``[start, end)`` of :attr:`thrust_zoom` [s]."""


def _zoom(t: np.ndarray, thrust: np.ndarray, window: tuple[float, float] | None
          ) -> tuple[Curve | None, tuple[float, float] | None]:
    if window is None or t.size == 0:
        return None, None
    a, b = window
    if b > t[-1]:  # a shortened run: the same length at its end
        a, b = max(float(t[0]), float(t[-1]) - (b - a)), float(t[-1]) + 1e-9
    mask = M.window_mask(t, a, b)
    return (t[mask].copy(), thrust[mask].copy()), (a, b)


def _rms_blocks(t: np.ndarray, e: np.ndarray, step: float) -> Curve:
    # rms of e over 10 s blocks: the noise band itself would hide the difference
    n = max(1, int(round(10.0 / step)))
    k = (e.size // n) * n
    if not k:
        return np.empty(0), np.empty(0)
    return t[:k].reshape(-1, n)[:, 0] + 5.0, np.sqrt(np.mean(e[:k].reshape(-1, n) ** 2, axis=1))


def run_curves(run: Run) -> RunCurves:
    """The envelopes and extremes of ``run`` its figures need."""
    rec = run.record
    t = rec["time"]
    e = M.altitude_error(rec)
    series = {"z_ref": rec["z_ref"], "mass": rec["mass"], "z": rec["z"], "e": e, "thrust": rec["thrust"],
              "m_hat": rec["m_hat"], "d_hat": rec["d_hat"], "ve": M.velocity_error(rec), "d": rec["d"]}
    late = rec["thrust"][t >= min(1.0, t[-1] / 2)]
    label = LAW_LABELS.get(run.law, run.law) + (f", {run.companion}" if run.companion else "")
    zoom, zoom_window = _zoom(t, rec["thrust"], run.scenario.thrust_zoom)
    return RunCurves(
        law=run.law, companion=run.companion, label=label, step_label=run.step_label,
        curves={name: envelope(t, y) for name, y in series.items()},
        m_range=(float(np.min(rec["mass"])), float(np.max(rec["mass"])), float(np.min(rec["m_hat"])),
                 float(np.max(rec["m_hat"]))),
        thrust_peak=float(np.max(rec["thrust"])),
        thrust_late=(float(np.min(late)), float(np.max(late))) if late.size else None,
        ends=(float(t[0]), float(t[-1]), float(rec["mass"][0]), float(rec["mass"][-1])),
        rms_e=_rms_blocks(t, e, float(rec["step"][0])),
        thrust_zoom=zoom,
        observer=observer_name(run.controller_parameters),
        zoom_window=zoom_window,
    )


# ------------------------------------------------------------------------------ layout
LEFT, RIGHT, BOTTOM = 1.1, 0.15, 0.59
"""Margins [in]: left holds the widest tick labels (symlog's) and a two-line y label."""
TITLE_TOP = 0.30
"""Top margin above the title's lines [in]."""
TITLE_LINE = 12.0 / 72
"""One line of a 10 pt title [in]."""
YLABEL_X = -0.085
"""x of every y label [axes fraction]: one column of labels, wherever the tick labels end."""


def _figure(rows: int, height: float) -> tuple[Any, Any]:
    return pyplot().subplots(rows, 1, figsize=(10, height), sharex=True, dpi=DPI)


def _fixed_layout(fig: Any, axes: Sequence[Any], title_lines: int, hspace: float) -> None:
    top = TITLE_TOP + TITLE_LINE * title_lines
    fixed_margins(fig, left=LEFT, right=RIGHT, bottom=BOTTOM, top=top, hspace=hspace)
    for ax in axes:
        ax.yaxis.set_label_coords(YLABEL_X, 0.5)


def _legend(ax: Any, fontsize: float) -> None:
    """The axes' legend, where it has labelled curves (a shortened E2 has no 10 s block of rms e)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=fontsize)


def _save(fig: Any, path: str | PathLike[str]) -> None:
    fig.savefig(path, dpi=DPI)
    pyplot().close(fig)


def _title(scenario: Scenario, step_label: str) -> str:
    return f"{textwrap.fill(f'{scenario.id}: {scenario.description}', 110)}\n(communication step {step_label})"


# ------------------------------------------------------------------------------ one scenario
def plot_scenario(scenario: Scenario, runs: Sequence[RunCurves], path: str | PathLike[str]) -> None:
    """One PNG: z and z_ref, e, thrust, m_hat vs true mass, d_hat, e'; runs overlaid."""
    fig, axes = _figure(6, 15)
    ax_z, ax_e, ax_u, ax_m, ax_d, ax_v = axes
    for k, r in enumerate(runs):
        c = r.curves
        color = COLORS.get(r.law, COMPANION_COLOR)
        style = "--" if r.companion else "-"
        if k == 0:
            ax_z.plot(*c["z_ref"], "k--", lw=1, label="z_ref")
            ax_m.plot(*c["mass"], "k--", lw=1.2, label="true mass")
        ax_z.plot(*c["z"], style, color=color, lw=1.1, label=r.label)
        ax_e.plot(*c["e"], style, color=color, lw=0.9, label=r.label)
        ax_u.plot(*c["thrust"], style, color=color, lw=0.7, label=r.label)
        ax_m.plot(*c["m_hat"], style, color=color, lw=1.1, label=f"m_hat, {r.label}")
        ax_d.plot(*c["d_hat"], style, color=color, lw=1.0, label=f"d_hat, {r.label}")
        ax_v.plot(*c["ve"], style, color=color, lw=0.9, label=r.label)
    if "d_amplitude" in scenario.plant and runs:
        ax_d.plot(*runs[0].curves["d"], "k--", lw=1, label="true d(t)")
    _thrust_view(ax_u, runs)
    m_values = [v for r in runs[:1] for v in r.m_range[:2]] + [v for r in runs for v in r.m_range[2:]]
    positive = [v for v in m_values if v > 0]
    if positive and max(positive) / min(positive) > 10.0:
        ax_m.set_yscale("log")
    for ax in (ax_e, ax_v):
        ax.set_yscale("symlog", linthresh=1e-3)
    for te, dm in scenario.load_events():
        for ax in axes:
            ax.axvline(te, color="gray", lw=0.6, ls=":")
        ax_z.text(te, 1.0, f" {dm:+g} kg", transform=ax_z.get_xaxis_transform(), va="bottom", fontsize=8, color="gray")
    for ax, label in zip(axes, ("altitude z [m]", "e = z - z_ref [m]\n(symlog, linear < 1 mm)", "thrust [N]",
                                "mass [kg]", "d_hat [N]", "e' = vz - vz_ref [m/s]\n(symlog, linear < 1 mm/s)")):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        _legend(ax, 7)
    ax_v.set_xlabel("time [s]")
    title = _title(scenario, runs[0].step_label if runs else "")
    ax_z.set_title(title, fontsize=10, pad=14)
    _fixed_layout(fig, axes, title.count("\n") + 1, hspace=0.12)
    _save(fig, path)


def _thrust_view(ax_u: Any, runs: Sequence[RunCurves]) -> None:
    """Thrust limits from 1 s on (the initial transient would flatten the rest), and a note if clipped."""
    view = [v for r in runs if r.thrust_late is not None for v in r.thrust_late]
    if not view:
        return
    lo, hi = min(view), max(view)
    pad = 0.1 * max(hi - lo, 1.0)
    ax_u.set_ylim(max(0.0, lo - pad) if lo >= 0 else lo - pad, hi + pad)
    peak = max(r.thrust_peak for r in runs)
    if peak > hi + pad:
        ax_u.text(0.01, 0.95, f"initial transient (peak {peak:.0f} N) clipped from view",
                  transform=ax_u.transAxes, va="top", fontsize=8, color="gray")


# ------------------------------------------------------------------------------ E2's drift
def plot_drift(scenario: Scenario, pairs: Sequence[tuple[str, RunCurves]], path: str | PathLike[str]) -> None:
    """m_hat against the true mass, d_hat and the altitude error against time, runs overlaid."""
    fig, axes = _figure(3, 9.5)
    ax_m, ax_d, ax_e = axes
    for (label, r), color in zip(pairs, DRIFT_COLORS):
        if r.law == "lrsmc":
            ax_m.plot(*r.curves["m_hat"], color=color, lw=1.1, label=f"m_hat, {label}")
            ax_d.plot(*r.curves["d_hat"], color=color, lw=1.1, label=f"d_hat, {label}")
        tb, rms = r.rms_e
        if tb.size:
            ax_e.plot(tb, rms * 1e3, "o-", ms=2.5, color=color, lw=1.0, label=label)
    title = ""
    if pairs:
        t0, t1, m0, m1 = pairs[0][1].ends
        ax_m.plot([t0, t1], [m0, m1], "k--", lw=1.2, label="true mass")
        ax_d.axhline(0.0, color="k", ls="--", lw=1.0, label="true disturbance (none)")
        title = _title(scenario, pairs[0][1].step_label)
        ax_m.set_title(title, fontsize=10)
    for ax, label in zip(axes, ("mass [kg]", "d_hat [N]", "rms e over 10 s [mm]\n(log)")):
        ax.set_ylabel(label)
    ax_e.set_yscale("log")
    ax_e.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        _legend(ax, 8)
    _fixed_layout(fig, axes, title.count("\n") + 1 if title else 0, hspace=0.1)
    _save(fig, path)


# ------------------------------------------------------------------------------ thrust, observer on and off
OBSERVER_STYLES = {"kalman": ("-", 1.0, 1.0), "off": ("-", 0.6, 0.45)}
"""Line style, width and alpha per observer setting (v3's Kalman filter in front, v2 behind it)."""
OFF_COLORS = {"lrsmc": "tab:gray", "stsmc": "tab:brown"}


def plot_thrust(scenario: Scenario, runs: Sequence[RunCurves], path: str | PathLike[str]) -> None:
    """Per law (rows): the thrust of the whole flight (left; min/max envelope) and every sample of the
    scenario's ``thrust_zoom`` window (right), ``observer=kalman`` (v3) over ``observer=off`` (v2)."""
    laws = [law for law in ("lrsmc", "stsmc") if any(r.law == law for r in runs)]
    plt = pyplot()
    fig, axes = plt.subplots(len(laws), 2, figsize=(12, 3.6 * len(laws) + 0.9), dpi=DPI, squeeze=False,
                             gridspec_kw={"width_ratios": [2.0, 1.0]})
    for row, law in zip(axes, laws):
        ax_all, ax_zoom = row
        mine = sorted((r for r in runs if r.law == law), key=lambda r: r.observer != "off")  # off first, behind
        zoom_window = None
        for r in mine:
            style, width, alpha = OBSERVER_STYLES.get(r.observer, ("-", 1.0, 1.0))
            color = COLORS[law] if r.observer == "kalman" else OFF_COLORS[law]
            label = f"{LAW_LABELS.get(law, law)}, observer={r.observer}" + (" (v2)" if r.observer == "off" else " (v3)")
            ax_all.plot(*r.curves["thrust"], style, color=color, lw=width * 0.7, alpha=alpha, label=label)
            if r.thrust_zoom is not None and r.thrust_zoom[0].size:
                tz, uz = r.thrust_zoom
                ax_zoom.plot(tz, uz, ".-", color=color, lw=width, ms=2.5, alpha=max(alpha, 0.7), label=label)
                zoom_window = r.zoom_window
        _thrust_view(ax_all, mine)
        if zoom_window is not None:
            ax_all.axvspan(*zoom_window, color="k", alpha=0.25, lw=0)
            ax_zoom.set_title(f"{zoom_window[0]:.4g}-{zoom_window[1]:.4g} s, every sample", fontsize=9)
        ax_all.set_ylabel(f"thrust [N]\n{LAW_LABELS.get(law, law)}")
        ax_all.yaxis.set_label_coords(-0.07, 0.5)
        for ax in row:
            ax.grid(True, alpha=0.3)
        _legend(ax_all, 7)
        for te, _ in scenario.load_events():
            ax_all.axvline(te, color="gray", lw=0.6, ls=":")
    axes[-1][0].set_xlabel("time [s] (min/max envelope; shaded: the window on the right)")
    axes[-1][1].set_xlabel("time [s]")
    title = (f"{textwrap.fill(f'{scenario.id}: thrust with the observer (v3, SPEC 2.i) and without (v2)', 110)}\n"
             f"(communication step {runs[0].step_label if runs else ''})")
    fig.suptitle(title, fontsize=10, y=1 - 0.12 / fig.get_size_inches()[1])
    fixed_margins(fig, left=1.0, right=0.2, bottom=0.6, top=0.75, wspace=0.18, hspace=0.3)
    _save(fig, path)
