"""The campaign's report: ``DIR/report.md`` and a self-contained ``DIR/report.html``.

From the stored rows only (so it can be rewritten at any time, also of a partial campaign):

- hold rates per law and observer setting with 95 % Wilson intervals for each verdict (altitude,
  mass, thrust smooth, all), over the Sobol sample (the slices are grids, not a sample of the
  envelope, and are shown as maps), and v3 (``observer=kalman``) beside v2 (``off``) for each verdict;
- what failed: the runs per status, with an example message;
- each slice as maps of each verdict, every law and observer setting side by side on one colour
  scale: the colour is the verdict's *score*, the worst of its measured figures divided by its limit
  (<= 1 holds, so the colour scale's middle is the verdict's boundary); a run that failed or diverged
  is a black cross;
- hold rate against each factor (Sobol sample, binned), one figure per verdict, a line per law and
  observer setting, with 95 % intervals;
- the worst runs per law with the command that re-flies each (``python -m hoverload replay DIR RUN``);
- the engine's sessions (workers, runs/s, worker memory).
"""

from __future__ import annotations

import json
import math
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..report.plotting import fixed_margins, pyplot
from .design import FACTOR_NAMES, FACTOR_UNITS, OBSERVER_NAMES
from .store import Store
from .verdicts import BACK_MAX, CHATTER_MAX, MASS_ERROR_MAX, PEAK_PICKUP_MAX, PEAK_RELEASE_MAX

__all__ = ["write_report", "hold_rates", "v3_beside_v2", "paired_losses", "wilson", "scores", "Columns"]

Columns = dict[str, np.ndarray]
VERDICTS = ("altitude", "mass", "smooth", "holds")
VERDICT_LABELS = {"altitude": "altitude holds", "mass": "mass holds", "smooth": "thrust smooth", "holds": "all hold"}
OBSERVER_LABELS = {"kalman": "kalman (v3)", "off": "off (v2)"}
SCORE_MAX = 2.0
"""Scores are shown up to this (twice the limit); beyond it, the colour saturates."""
WORST = 5
"""Worst runs listed per law."""


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The 95 % Wilson score interval of a proportion k/n (NaN, NaN for n = 0)."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def _columns(store: Store) -> Columns:
    table = store.read()
    return {name: np.asarray(table.column(name).to_numpy(zero_copy_only=False)) for name in table.column_names}


def _observers(c: Columns, mask: np.ndarray | None = None) -> list[str]:
    """The observer settings in these rows, in :data:`OBSERVER_NAMES` order."""
    present = set(c["observer"] if mask is None else c["observer"][mask])
    return [o for o in OBSERVER_NAMES if o in present] + sorted(present - set(OBSERVER_NAMES))


def _cases(c: Columns, mask: np.ndarray) -> list[tuple[str, str]]:
    """(law, observer) pairs present in these rows: lrsmc first, kalman before off."""
    laws = [law for law in ("lrsmc", "stsmc") if (mask & (c["law"] == law)).any()]
    return [(law, o) for law in laws for o in _observers(c, mask) if (mask & (c["law"] == law) & (c["observer"] == o)).any()]


def scores(c: Columns) -> dict[str, np.ndarray]:
    """Per run and verdict: the worst figure over its limit (<= 1: holds; inf: failed or diverged; NaN: n/a)."""
    ok = c["status"] == "ok"
    altitude = np.maximum.reduce([c["peak_e_pickup"] / PEAK_PICKUP_MAX, c["peak_e_release"] / PEAK_RELEASE_MAX,
                                  c["back_pickup"] / BACK_MAX, c["back_release"] / BACK_MAX])
    altitude = np.where(ok, altitude, np.inf)
    lr = c["law"] == "lrsmc"
    mass = np.where(lr, np.where(ok, c["mass_error"] / MASS_ERROR_MAX, np.inf), np.nan)
    chatter = np.maximum.reduce([c[f"chatter_{j}"] for j in (1, 2, 3)]) / CHATTER_MAX
    smooth = np.where(ok, np.where(np.isnan(chatter), np.inf, chatter), np.inf)
    both = np.fmax(np.where(lr, np.fmax(altitude, mass), altitude), smooth)
    return {"altitude": altitude, "mass": mass, "smooth": smooth, "holds": both}


def _verdict(c: Columns, v: str) -> np.ndarray:
    """The verdict column as float: 1 holds, 0 not, NaN not applicable."""
    col = {"altitude": "altitude_holds", "mass": "mass_holds", "smooth": "thrust_smooth", "holds": "holds"}[v]
    raw = c[col]
    out = np.full(raw.shape, np.nan)
    for i, x in enumerate(raw):
        if x is not None and not (isinstance(x, float) and math.isnan(x)):
            out[i] = 1.0 if bool(x) else 0.0
    return out


def hold_rates(c: Columns, mask: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Per law, observer setting and verdict: n, holds, rate and 95 % interval (rows of ``mask``, default all)."""
    mask = np.ones(len(c["index"]), bool) if mask is None else mask
    out = []
    for law, observer in _cases(c, mask):
        m = mask & (c["law"] == law) & (c["observer"] == observer)
        for v in VERDICTS:
            x = _verdict(c, v)[m]
            x = x[~np.isnan(x)]
            n, k = int(x.size), int(x.sum())
            if n:
                lo, hi = wilson(k, n)
                out.append({"law": law, "observer": observer, "verdict": v, "n": n, "holds": k, "rate": k / n,
                            "lo": lo, "hi": hi})
    return out


# ------------------------------------------------------------------------------ figures
def _fixed_layout(fig: Any, *, left: float, right: float, bottom: float, top: float, wgap: float, hgap: float) -> None:
    """Place the figure's grid of axes with these margins and gaps [inches] (a fixed layout: matplotlib's
    constrained layout measures every text twice and took half the report's time)."""
    width, height = fig.get_size_inches()
    rows, cols = fig.axes[0].get_subplotspec().get_gridspec().get_geometry()
    w = (width - left - right - (cols - 1) * wgap) / cols
    h = (height - bottom - top - (rows - 1) * hgap) / rows
    fixed_margins(fig, left=left, right=right, bottom=bottom, top=top, wspace=wgap / w, hspace=hgap / h)


def _slice_figure(c: Columns, sc: dict[str, np.ndarray], name: str, x: str, y: str, path: Path) -> None:
    plt = pyplot()
    from matplotlib.colors import TwoSlopeNorm

    m = c["group"] == name
    xs, ys = np.unique(c[x][m]), np.unique(c[y][m])
    cases = _cases(c, m)
    width, height = 4.2 * len(cases) + 1.6, 3.1 * len(VERDICTS)
    fig, axes = plt.subplots(len(VERDICTS), len(cases), figsize=(width, height), squeeze=False)
    _fixed_layout(fig, left=0.75, right=1.45, bottom=0.5, top=0.55, wgap=0.8, hgap=0.95)
    norm = TwoSlopeNorm(vmin=0.0, vcenter=1.0, vmax=SCORE_MAX)
    image = None
    for i, v in enumerate(VERDICTS):
        for j, (law, observer) in enumerate(cases):
            ax = axes[i][j]
            grid = np.full((ys.size, xs.size), np.nan)
            failed = np.zeros(grid.shape, bool)
            for k in np.flatnonzero(m & (c["law"] == law) & (c["observer"] == observer)):
                r, q = int(np.searchsorted(ys, c[y][k])), int(np.searchsorted(xs, c[x][k]))
                grid[r, q] = sc[v][k]
                failed[r, q] = c["status"][k] != "ok"
            ax.set_title(f"{law}, observer {OBSERVER_LABELS.get(observer, observer)}: {VERDICT_LABELS[v]}", fontsize=9)
            if np.isnan(grid).all():
                ax.text(0.5, 0.5, "not applicable\n(no estimator)", ha="center", va="center", transform=ax.transAxes)
                ax.set_xticks([])
                ax.set_yticks([])
                continue
            image = ax.imshow(np.clip(grid, 0.0, SCORE_MAX), origin="lower", aspect="auto", cmap="RdYlGn_r", norm=norm)
            finite = np.where(np.isfinite(grid), grid, SCORE_MAX)
            if min(grid.shape) >= 2 and (finite <= 1.0).any() and (finite > 1.0).any():
                ax.contour(finite, levels=[1.0], colors="k", linewidths=1.2)
            fy, fx = np.nonzero(failed)
            ax.plot(fx, fy, "kx", markersize=8, mew=2)
            _ticks(ax, xs, ys)
            ax.set_xlabel(f"{x} [{FACTOR_UNITS[x]}]", fontsize=8)
            ax.set_ylabel(f"{y} [{FACTOR_UNITS[y]}]", fontsize=8)
    if image is not None:
        bar = fig.colorbar(image, cax=fig.add_axes((1 - 1.1 / width, 0.2, 0.22 / width, 0.6)))
        bar.set_label("score: worst figure / its limit (<= 1 holds, black line: 1; x: run failed or diverged)")
    fig.suptitle(f"slice {name}: {x} x {y}, the other factors at the base point", y=1 - 0.12 / height)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _ticks(ax: Any, xs: np.ndarray, ys: np.ndarray) -> None:
    for setter, values in ((ax.set_xticks, xs), (ax.set_yticks, ys)):
        every = max(1, int(math.ceil(values.size / 8)))
        idx = list(range(0, values.size, every))
        setter(idx, [f"{values[i]:.3g}" for i in idx], fontsize=7)


FACTOR_LINES = {("lrsmc", "kalman"): ("C0", "-", 1.8), ("lrsmc", "off"): ("C0", "--", 1.2),
                ("stsmc", "kalman"): ("C3", "-", 1.8), ("stsmc", "off"): ("C3", "--", 1.2)}
"""Colour, style and width of each (law, observer) line of the hold-rate-against-factor figures."""


def _factor_figure(c: Columns, verdict: str, path: Path, bins: int = 8) -> bool:
    """Hold rate of one verdict against each factor, a line per law and observer; False if not applicable."""
    m = c["group"] == "sobol"
    held_all = _verdict(c, verdict)
    cases = [(law, o) for law, o in _cases(c, m) if (~np.isnan(held_all[m & (c["law"] == law) & (c["observer"] == o)])).any()]
    if not cases:
        return False
    plt = pyplot()
    fig, axes = plt.subplots(3, 3, figsize=(13, 10))
    _fixed_layout(fig, left=0.65, right=0.15, bottom=0.55, top=0.5, wgap=0.7, hgap=0.75)
    for ax, f in zip(axes.flat, FACTOR_NAMES):
        values = c[f][m]
        uniq = np.unique(values)
        if uniq.size <= 6:
            centers = uniq
            which = np.searchsorted(uniq, values)
        else:
            edges = np.linspace(values.min(), values.max(), bins + 1)
            centers = 0.5 * (edges[:-1] + edges[1:])
            which = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
        held = held_all[m]
        for law, observer in cases:
            colour, style, width = FACTOR_LINES.get((law, observer), ("C7", ":", 1.0))
            lm = (c["law"][m] == law) & (c["observer"][m] == observer)
            rate, lo, hi = [], [], []
            for b in range(centers.size):
                x = held[lm & (which == b)]
                x = x[~np.isnan(x)]
                k, n = int(x.sum()), int(x.size)
                a, z = wilson(k, n)
                rate.append(k / n if n else np.nan)
                lo.append(a)
                hi.append(z)
            ax.plot(centers, rate, style, color=colour, lw=width, marker="o", ms=3,
                    label=f"{law}, observer {OBSERVER_LABELS.get(observer, observer)}")
            ax.fill_between(centers, lo, hi, color=colour, alpha=0.08 if observer == "off" else 0.14)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(f"{f} [{FACTOR_UNITS[f]}]", fontsize=9)
        ax.set_ylabel("hold rate", fontsize=9)
        ax.grid(alpha=0.3)
        if f == "step":
            ax.set_xscale("log")
    axes.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"{VERDICT_LABELS[verdict]}: hold rate against each factor (Sobol sample; bands: 95 % Wilson "
                 "intervals)", y=0.99)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return True


# ------------------------------------------------------------------------------ document
def _pct(x: float) -> str:
    return "-" if x != x else f"{100 * x:.1f} %"


def _f(x: float, digits: int = 3) -> str:
    if x != x:
        return "-"
    if x == math.inf:
        return "not back"
    return f"{x:.{digits}g}"


def _rates_table(rates: Sequence[dict[str, Any]]) -> tuple[str, list[str], list[list[str]]]:
    rows = [[r["law"], OBSERVER_LABELS.get(r["observer"], r["observer"]), VERDICT_LABELS[r["verdict"]],
             f"{r['holds']}/{r['n']}", _pct(r["rate"]), f"{_pct(r['lo'])} - {_pct(r['hi'])}"] for r in rates]
    return ("table", ["law", "observer", "verdict", "held", "hold rate", "95 % interval (Wilson)"], rows)


def _rate_cell(r: dict[str, Any] | None) -> str:
    return "-" if r is None else f"{_pct(r['rate'])} ({_pct(r['lo'])} - {_pct(r['hi'])}; {r['holds']}/{r['n']})"


def v3_beside_v2(rates: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per law and verdict: the kalman (v3) and off (v2) rates and their difference (None where one is missing)."""
    by = {(r["law"], r["observer"], r["verdict"]): r for r in rates}
    out = []
    for law in dict.fromkeys(r["law"] for r in rates):
        for v in VERDICTS:
            on, off = by.get((law, "kalman", v)), by.get((law, "off", v))
            if on is None and off is None:
                continue
            diff = on["rate"] - off["rate"] if on is not None and off is not None else None
            out.append({"law": law, "verdict": v, "kalman": on, "off": off, "difference": diff})
    return out


def _bins(values: np.ndarray, bins: int = 8) -> tuple[np.ndarray, list[str]]:
    """Each value's bin (the factor figure's bins: every value of a discrete factor, else ``bins`` equal
    intervals) and the bins' labels."""
    uniq = np.unique(values)
    if uniq.size <= 6:
        return np.searchsorted(uniq, values), [f"{u:.3g}" for u in uniq]
    edges = np.linspace(values.min(), values.max(), bins + 1)
    which = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
    return which, [f"{edges[b]:.3g}-{edges[b + 1]:.3g}" for b in range(bins)]


def paired_losses(c: Columns, mask: np.ndarray, most: int = 3) -> list[dict[str, Any]]:
    """Per law and verdict, over the points of ``mask`` flown with both observer settings: how many v3
    (``kalman``) fails where v2 (``off``) holds (``lost``) and the reverse (``gained``), and the factor bins
    where v3 loses most on balance (``where``: up to ``most`` of ``(factor, bin, lost - gained, points)``)."""
    out = []
    for law in [law for law in ("lrsmc", "stsmc") if (mask & (c["law"] == law)).any()]:
        on_rows = np.flatnonzero(mask & (c["law"] == law) & (c["observer"] == "kalman"))
        off_rows = np.flatnonzero(mask & (c["law"] == law) & (c["observer"] == "off"))
        off_by_point = {int(c["point"][k]): k for k in off_rows}
        pairs = [(k, off_by_point[int(c["point"][k])]) for k in on_rows if int(c["point"][k]) in off_by_point]
        if not pairs:
            continue
        on_k, off_k = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
        for v in VERDICTS:
            held = _verdict(c, v)
            a, b = held[on_k], held[off_k]
            ok = ~np.isnan(a) & ~np.isnan(b)
            if not ok.any():
                continue
            lost, gained = ok & (a == 0) & (b == 1), ok & (a == 1) & (b == 0)
            where = []
            for f in FACTOR_NAMES:
                which, labels = _bins(c[f][on_k])
                for j, label in enumerate(labels):
                    inb = ok & (which == j)
                    net = int(lost[inb].sum()) - int(gained[inb].sum())
                    if net > 0:
                        where.append((f, label, net, int(inb.sum())))
            where.sort(key=lambda w: (-w[2] / max(w[3], 1), -w[2]))
            out.append({"law": law, "verdict": v, "points": int(ok.sum()), "lost": int(lost.sum()),
                        "gained": int(gained.sum()), "where": where[:most]})
    return out


def _losses_table(losses: Sequence[dict[str, Any]]) -> tuple[str, list[str], list[list[str]]]:
    rows = []
    for d in losses:
        where = "; ".join(f"{f} {label}: -{net} of {n}" for f, label, net, n in d["where"]) or "nowhere"
        rows.append([d["law"], VERDICT_LABELS[d["verdict"]], str(d["points"]), str(d["lost"]), str(d["gained"]),
                     f"{d['gained'] - d['lost']:+d}", where])
    return ("table", ["law", "verdict", "points", "v3 fails, v2 holds", "v3 holds, v2 fails", "v3 - v2 (runs)",
                      "where v3 loses most on balance (factor bin: net runs lost of the points in it)"], rows)


def _v3_v2_table(rates: Sequence[dict[str, Any]]) -> tuple[str, list[str], list[list[str]]]:
    rows = [[d["law"], VERDICT_LABELS[d["verdict"]], _rate_cell(d["kalman"]), _rate_cell(d["off"]),
             "-" if d["difference"] is None else f"{100 * d['difference']:+.1f} points"] for d in v3_beside_v2(rates)]
    return ("table", ["law", "verdict", "v3: observer kalman (95 % interval; held/n)", "v2: observer off",
                      "v3 - v2"], rows)


def _worst(c: Columns, sc: dict[str, np.ndarray], out: Path) -> list[Any]:
    blocks: list[Any] = []
    for law in ("lrsmc", "stsmc"):
        idx = np.flatnonzero(c["law"] == law)
        if idx.size == 0:
            continue
        order = idx[np.argsort(-np.nan_to_num(sc["holds"][idx], nan=-1.0, posinf=1e300), kind="stable")][:WORST]
        rows = []
        for k in order:
            factors = ", ".join(f"{f}={c[f][k]:.3g}" for f in FACTOR_NAMES)
            chatter = max(c[f"chatter_{j}"][k] for j in (1, 2, 3))
            rows.append([str(c["index"][k]), c["group"][k], c["observer"][k], factors, c["status"][k],
                         _f(c["peak_e_pickup"][k]), _f(c["peak_e_release"][k]), _f(c["back_pickup"][k]),
                         _f(c["back_release"][k]), _pct(c["mass_error"][k]), _pct(chatter), _f(sc["holds"][k]),
                         f"`python -m hoverload replay {out} {c['index'][k]}`"])
        blocks.append(("p", f"**{law}**, by score (worst first):"))
        blocks.append(("table", ["run", "group", "observer", "factors", "status", "peak e pick-up [m]",
                                 "peak e release [m]", "back pick-up [s]", "back release [s]", "mass error",
                                 "chatter (worst segment)", "score", "re-fly"], rows))
    return blocks


def _engine_blocks(out: Path) -> list[Any]:
    path = out / "engine.json"
    if not path.is_file():
        return []
    sessions = json.loads(path.read_text(encoding="utf-8"))
    rows = []
    for s in sessions:
        mem = s.get("memory") or []
        growth = [m["growth"] for m in mem if m.get("growth") is not None]
        mem_text = (f"{len(mem)} workers; RSS end {max(m['rss_end'] for m in mem) / 2**20:.0f} MiB max; growth after "
                    f"100 runs {', '.join(f'{100 * g:+.1f} %' for g in growth)}" if growth else
                    f"{len(mem)} workers; RSS end {max((m['rss_end'] for m in mem), default=0) / 2**20:.0f} MiB max")
        rows.append([s["finished"], s.get("scheduler") or f"LocalCluster ({s.get('workers') or 'one per core'})",
                     str(s["runs_flown"]), f"{s['seconds']:.1f} s", f"{s['runs_per_second']:.2f}", mem_text,
                     str(len(s.get("errors") or []))])
    return [("h", 2, "Engine"),
            ("table", ["session finished", "cluster", "runs flown", "time", "runs/s", "worker memory", "lost batches"], rows)]


def write_report(out: Path) -> Path:
    """Write ``report.md`` and ``report.html`` into the campaign folder; return the Markdown file."""
    from ..report.document import render_html, render_markdown

    store = Store(out)
    manifest = store.manifest() or {}
    c = _columns(store)
    figures = out / "figures"
    figures.mkdir(exist_ok=True)
    n = len(c.get("index", []))
    total = manifest.get("runs", n)
    blocks: list[Any] = [
        ("h", 1, f"Campaign {manifest.get('name', '?')}: where each law holds"),
        ("p", f"Generated {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')} from `{out}`: {n} of {total} runs "
              f"stored. Mission M of SPEC section 7 (rest at z = 0, z_ref = 5 m, payload picked up at 15 s and "
              f"released at 30 s, 45 s); campaign {manifest.get('source') or ''} digest `{str(manifest.get('digest'))[:12]}`, "
              f"seed {manifest.get('definition', {}).get('seed')}; controller FMU SHA-256 "
              f"`{manifest.get('fmus', {}).get('controller', '')[:12]}`, plant `{manifest.get('fmus', {}).get('plant', '')[:12]}`."),
        ("p", f"**altitude holds**: nothing failed or diverged, peak |e| <= {PEAK_PICKUP_MAX} m after the pick-up and <= "
              f"{PEAK_RELEASE_MAX} m after the release, back within 0.1 m within {BACK_MAX:g} s of each event (claim 8). "
              f"**mass holds** (lrsmc only): mass error <= {MASS_ERROR_MAX:.0%} over the last 2 s of every segment "
              "(claim 5; m_hat is a thrust-bias estimate, SPEC 2.d, so a large disturbance corrupts it while the "
              "altitude is perfect). "
              f"**thrust smooth** (v3, both laws): the chatter (SPEC 5: rms of the thrust about its centred 0.1 s "
              f"moving mean over the last 5 s of the segment, over the segment's mean thrust) <= {CHATTER_MAX:.0%} in "
              "every segment (claim 4 on a real vehicle: a command a motor and its ESC can follow). **all hold**: "
              "every verdict of the run (stsmc: altitude and thrust smooth). Every point is flown by both laws and, "
              "where the campaign has them, both observer settings (SPEC 2.i: `kalman`, v3's default, its filter "
              "tuned for noise = 1 whatever the run's noise; `off`, v2's law on the raw measurements)."),
    ]
    if n == 0:
        blocks.append(("p", "No runs stored yet."))
    else:
        sc = scores(c)
        sobol = c["group"] == "sobol"
        blocks.append(("h", 2, "Hold rates"))
        if sobol.any():
            blocks.append(("p", f"Over the Sobol sample of the envelope ({int(sobol.sum())} runs):"))
            rates = hold_rates(c, sobol)
            blocks.append(_rates_table(rates))
            if len(_observers(c, sobol)) > 1:
                blocks.append(("p", "v3 beside v2, each verdict (Sobol sample; the same points and noise):"))
                blocks.append(_v3_v2_table(rates))
                blocks.append(("p", "Point by point (each point flown by both settings with the same noise): where the "
                                    "default observer loses a verdict that `off` holds, and the reverse:"))
                blocks.append(_losses_table(paired_losses(c, sobol)))
        for name in [g for g in dict.fromkeys(c["group"]) if g != "sobol"]:
            blocks.append(("p", f"Slice {name} ({int((c['group'] == name).sum())} runs, a grid, not a sample):"))
            blocks.append(_rates_table(hold_rates(c, c["group"] == name)))
            if len(_observers(c, c["group"] == name)) > 1:
                blocks.append(_losses_table(paired_losses(c, c["group"] == name)))
        statuses = {s: int((c["status"] == s).sum()) for s in dict.fromkeys(c["status"])}
        rows = []
        for s, k in statuses.items():
            example = next((c["message"][i] for i in np.flatnonzero(c["status"] == s)), "")
            rows.append([s, str(k), ", ".join(f"{law} {int(((c['status'] == s) & (c['law'] == law)).sum())}" for law in ("lrsmc", "stsmc")),
                         ", ".join(f"{o} {int(((c['status'] == s) & (c['observer'] == o)).sum())}" for o in _observers(c)),
                         example[:300]])
        blocks += [("h", 2, "Run status"), ("table", ["status", "runs", "per law", "per observer", "example message"], rows)]
        blocks.append(("h", 2, "Slices"))
        for name in [g for g in dict.fromkeys(c["group"]) if g != "sobol"]:
            sl = next((s for s in manifest.get("definition", {}).get("slices", []) if s["name"] == name), None)
            if sl is None:
                continue
            path = figures / f"slice_{name}.png"
            _slice_figure(c, sc, name, sl["x"], sl["y"], path)
            blocks.append(("img", f"figures/{path.name}", f"slice {name}: {sl['x']} x {sl['y']}, each verdict's score, "
                                                          "every law and observer setting"))
        if sobol.any():
            blocks.append(("h", 2, "Hold rate against each factor"))
            for v in VERDICTS:
                name = f"factors_{v}.png"
                if _factor_figure(c, v, figures / name):
                    blocks.append(("img", f"figures/{name}", f"{VERDICT_LABELS[v]}: hold rate against each factor, "
                                                             "per law and observer setting"))
        blocks.append(("h", 2, "Worst runs"))
        blocks.append(("p", "`replay` re-flies a run alone (same seed, fresh FMU instances), writes its record, "
                            "metadata and figure to DIR/replay/ and checks its row against the stored one bit for bit."))
        blocks += _worst(c, sc, out)
    blocks += _engine_blocks(out)
    md = out / "report.md"
    md.write_text(render_markdown(blocks), encoding="utf-8")
    (out / "report.html").write_text(render_html(blocks, out), encoding="utf-8")
    return md
