"""The report's section on the plant FMU's Model Exchange interface: S2 and E1 flown with the ME
plant (:mod:`hoverload.plant_me`: CVode between the communication points) beside the same runs
with the Co-Simulation plant, one figure per scenario (z of both, and the differences of z and of
the thrust) and a table of the SPEC 5 metrics of both and their difference.

:data:`ME_SCENARIOS` and :data:`ME_LAW` say which runs (data, not code); the report adds them when
it flies the plant FMU (``ReportOptions.plant == "fmu"``) and the FMU has a Model Exchange
interface. The CS runs compared are the report's own (the same scenario, law and step).
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..master import Run
from ..plant_me import RELATIVE_TOLERANCE
from . import metrics as M
from .plotting import fixed_margins, pyplot

__all__ = ["ME_SCENARIOS", "ME_LAW", "ME_STEP", "me_wanted", "plot_me", "me_blocks"]

ME_SCENARIOS = ("S2", "E1")
"""Flown with the ME plant too: S2's payload events are time events, E1 takes off from the
ground (its contact a state event) with a motor lag (one more continuous state) and noise."""
ME_LAW = "lrsmc"
ME_STEP = 1e-2
"""The communication step of the ME runs and of the CS runs they are set beside: 10 ms, the
report's second step. CVode restarts at every communication point (the thrust is held over each),
so an ME run costs per communication step: at 1 ms E1 took 24.3 s of CPU and S2 7.8 s, at 10 ms
8.0 s and 3.0 s (quiet machine), which keeps `cargo fmu demo` within its 3 minutes;
`python -m hoverload run E1 --plant fmu --plant-interface me` flies the 1 ms one."""
ME_COST = 100.0
"""How many CS steps one ME step counts as when the report orders its runs (longest first): E1's
4,500 ME steps at 10 ms took 8 s of CPU, the CS plant's far less under the native engine, so the
ME runs go first."""

Block = tuple[Any, ...]


def me_wanted(options: Any) -> bool:
    """Whether the report flies the ME runs: the plant FMU, with a Model Exchange interface."""
    if options.plant != "fmu":
        return False
    from fmpy import read_model_description

    from ..master import DEFAULT_PLANT_FMU

    path = options.plant_fmu or DEFAULT_PLANT_FMU
    try:
        return read_model_description(str(path)).modelExchange is not None
    except Exception:  # noqa: BLE001 - a missing or unreadable FMU: the CS runs report it
        return False


def plot_me(cs: Run, me: Run, path: str | Path) -> None:
    """z of both runs, z_ME - z_CS and thrust_ME - thrust_CS against time."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True, dpi=100)
    t = cs.record["time"]
    ax_z, ax_dz, ax_du = axes
    ax_z.plot(t, cs.record["z_ref"], color="0.6", lw=0.8, ls="--", label="z_ref")
    ax_z.plot(t, cs.record["z"], color="C0", lw=1.2, label="plant CS (RK4 inside the FMU)")
    ax_z.plot(t, me.record["z"], color="C3", lw=0.8, ls=":", label="plant ME (CVode)")
    ax_z.set_ylabel("z [m]")
    ax_z.legend(loc="best", fontsize=8)
    ax_dz.plot(t, (me.record["z"] - cs.record["z"]) * 1e3, color="C3", lw=0.8)
    ax_dz.set_ylabel("z_ME - z_CS [mm]")
    ax_du.plot(t, me.record["thrust"] - cs.record["thrust"], color="C3", lw=0.8)
    ax_du.set_ylabel("thrust_ME - thrust_CS [N]")
    ax_du.set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        ax.yaxis.set_label_coords(-0.085, 0.5)
    title = textwrap.fill(f"{cs.scenario.id}: {cs.scenario.description}", 110)
    fig.suptitle(f"{title}\n{cs.law}, {cs.step_label}: the plant FMU's Model Exchange interface beside its "
                 f"Co-Simulation interface", fontsize=10)
    lines = title.count("\n") + 2
    fixed_margins(fig, left=1.0, right=0.3, bottom=0.6, top=0.25 + 12.0 / 72 * lines, hspace=0.12)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _v(x: float | None, unit: str) -> str:
    return "not reached" if x is None else f"{x:.6g} {unit}"


def _d(a: float | None, b: float | None, unit: str) -> str:
    return "-" if a is None or b is None else f"{b - a:+.3g} {unit}"


def _metric_rows(cs: M.RunMetrics, me: M.RunMetrics) -> list[list[str]]:
    rows = []
    for a, b in zip(cs.steps, me.steps):
        name = f"{a.time:g} s: {a.z_from:g} -> {a.z_to:g} m"
        for label, x, y in (("ts(2 %)", a.ts_band, b.ts_band), ("ts(1 mm)", a.ts_1mm, b.ts_1mm)):
            rows.append([f"{name}, {label}", _v(x, "s"), _v(y, "s"), _d(x, y, "s")])
    for a, b in zip(cs.events, me.events):
        name = f"{a.delta_m:+g} kg at {a.time:g} s"
        for label, x, y, unit in (("recovery (1 mm)", a.recovery_1mm, b.recovery_1mm, "s"),
                                  ("recovery (0.1 mm)", a.recovery_01mm, b.recovery_01mm, "s"),
                                  ("peak |e|", a.peak_e, b.peak_e, "m"),
                                  ("peak |e'|", a.peak_ed, b.peak_ed, "m/s"),
                                  ("m_hat within 5 %", a.m_hat_conv, b.m_hat_conv, "s")):
            rows.append([f"{name}, {label}", _v(x, unit), _v(y, unit), _d(x, y, unit)])
    if cs.error_stats is not None and me.error_stats is not None:
        for label, x, y in (("rms e", cs.error_stats.rms, me.error_stats.rms),
                            ("max |e|", cs.error_stats.max, me.error_stats.max)):
            rows.append([f"{cs.error_stats.start:g}-{cs.error_stats.end:g} s, {label}", _v(x, "m"), _v(y, "m"),
                         _d(x, y, "m")])
    for a, b in zip(cs.ripple, me.ripple):
        rows.append([f"{a.start:g}-{a.end:g} s, thrust p-p / mean", f"{a.ripple.peak_to_peak:.4g}",
                     f"{b.ripple.peak_to_peak:.4g}", f"{b.ripple.peak_to_peak - a.ripple.peak_to_peak:+.3g}"])
    return rows


def me_blocks(pairs: Sequence[tuple[Run, Run]], ms: dict[int, M.RunMetrics], out: Path) -> list[Block]:
    """The section: per (CS run, ME run) pair its figure (drawn here) and the metrics' table."""
    if not pairs:
        return []
    blocks: list[Block] = [
        ("h", 2, "The plant as Model Exchange"),
        ("p", f"{' and '.join(ME_SCENARIOS)} flown ({ME_LAW}, {ME_STEP * 1e3:g} ms) with the plant FMU's Model "
              "Exchange interface (`python -m hoverload run ... --plant-interface me`): the controller FMU steps "
              "at the communication step as everywhere in this report, the plant's continuous states are "
              f"integrated by CVode (BDF, relative tolerance {RELATIVE_TOLERANCE:g}, absolute tolerances from the "
              "states' nominals) between communication points, re-initialised where the held thrust changes, "
              "the payload events handled as time events at their exact times and the ground as a state event. "
              "Beside them the same runs with the Co-Simulation plant (the same model code, classical RK4 inside "
              "the FMU). The differences are the two integrators'; tests/python/test_plant_me_loop.py bounds "
              "them by CVode's error test."),
    ]
    for cs, me in pairs:
        path = out / f"{cs.scenario.id}_me_{cs.step * 1e3:g}ms.png"
        plot_me(cs, me, path)
        dz = float(np.max(np.abs(me.record["z"] - cs.record["z"])))
        du = float(np.max(np.abs(me.record["thrust"] - cs.record["thrust"])))
        blocks.append(("h", 3, f"{cs.scenario.id}: Model Exchange beside Co-Simulation"))
        blocks.append(("img", path.name, f"{cs.scenario.id}, ME beside CS"))
        blocks.append(("p", f"max |z_ME - z_CS| = {dz * 1e3:.3g} mm, max |thrust_ME - thrust_CS| = {du:.3g} N; "
                            f"stepping loop {cs.wall_time:.2f} s (CS) and {me.wall_time:.2f} s (ME)."))
        blocks.append(("table", ["metric (SPEC 5)", "plant CS", "plant ME", "ME - CS"],
                       _metric_rows(ms[id(cs)], ms[id(me)])))
    return blocks
