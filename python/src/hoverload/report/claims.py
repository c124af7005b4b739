"""The paper's claims (SPEC section 6) against the measured figures, with a verdict decided here.

Nothing in this module types a verdict in: each claim names the runs it needs, the figures it
measures from their SPEC section 5 metrics, the paper's figure for each, and the qualitative
statement ("direction") the paper makes; :func:`verdict` turns these into one of :data:`VERDICTS`
by the criteria below.

Criteria (:data:`FACTOR` = 2):

- every figure is lower-is-better (times, errors, ripple, ratios).  A figure is either about the
  proposed controller or a ratio in its favour (*subject*), or about the ST-SMC baseline
  (*baseline*, which the paper claims to be worse).  Its *favour* ``q`` is, for a subject figure,
  ``paper / measured`` (q > 1: better than the paper says), for a baseline figure
  ``measured / paper`` (q > 1: the baseline is even worse than the paper says, the comparison is
  even more in the proposed controller's favour).  A figure is *within* if ``1/FACTOR <= q <=
  FACTOR``, *favourable* if ``q > FACTOR``, *unfavourable* if ``q < 1/FACTOR``.  A metric that was
  never reached (never settled, never converged) counts as infinitely long.
- a *bound* figure (claim 7, where the paper says "much less" without a number) is *within* when
  it satisfies the bound (``q = bound/measured >= 1``), *favourable* when ``q > FACTOR``,
  *unfavourable* otherwise; "much less" is read as "by at least :data:`FACTOR`".
- verdict: **not evaluated** if a run the claim needs was not flown; **not reproduced** if the
  direction fails; otherwise **direction only** if any figure is unfavourable; otherwise
  **better** if any subject figure is favourable; otherwise **reproduced**.

Why 2: the paper's figures are read off its plots and rounded ("about 3 s"), and it never defines
its measures (which band is "converged", whether "amplitude" is peak or peak-to-peak); the band
choice or a peak/peak-to-peak reading alone changes a figure by a factor up to 2.

Claim 4 is judged twice (SPEC 6, v3): **4** on S2's noise-free thrust ripple (SPEC 5's p-p over the
last 10 s of each post-event window), and **4n** on E2's thrust under RTK noise by SPEC 5's chatter
(the rms about the centred 0.1 s moving mean over the last 5 s of the segment, divided by its mean
thrust): the same paper figures (0.5 % proposed, 4 % ST-SMC), subject and baseline, the same factor,
the direction "LR-SMC's chatter below ST-SMC's", both with SPEC v3's defaults (observer on).

The verdicts use the 1 ms runs (SPEC section 4: 1 ms unless stated); the same figures from the
10 ms runs are shown beside them for information.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

from . import metrics as M
from ..scenarios import E1, E2, S1A, S2, S3

if TYPE_CHECKING:
    from ..master import Run

__all__ = [
    "FACTOR",
    "VERDICTS",
    "CLAIM8_BAND_FRACTION",
    "DIRECTION_SETTLE_FRACTION",
    "Figure",
    "ClaimResult",
    "classify",
    "verdict",
    "evaluate_claims",
]

FACTOR = 2.0
"""A measured figure reproduces the paper's if it is within this factor of it (see the module)."""
VERDICTS = ("reproduced", "better", "direction only", "not reproduced", "not evaluated")
"""The possible verdicts."""
CLAIM8_BAND_FRACTION = M.SETTLING_STEP_FRACTION
"""Claim 8, "back at the setpoint": |e| within this fraction of E1's 5 m climb (0.1 m), the band
SPEC section 5 uses for "settled" after a step; under 1 cm RTK noise the 1 mm band is not a fair
reading of a flight log."""
DIRECTION_SETTLE_FRACTION = 0.1
"""Claim 6, "maintains stable for the rest time": max |e'| over the last 10 s of each post-event
segment at most this fraction of the peak |e'| after that event."""

RunKey = tuple[str, str, float]  # (scenario id, law, step)


@dataclass(frozen=True)
class Figure:
    """One measured figure of a claim beside the paper's."""

    label: str
    measured: float | None
    """None: never reached (counted as infinite)."""
    paper: float
    unit: str = ""
    role: str = "subject"
    """``"subject"`` (the proposed controller, or a ratio in its favour) or ``"baseline"``."""
    kind: str = "figure"
    """``"figure"`` (the paper gives a value) or ``"bound"`` (the paper gives a qualitative bound)."""

    def favour(self) -> float:
        """q of the module docstring."""
        measured = math.inf if self.measured is None else float(self.measured)
        if self.role == "baseline":
            return measured / self.paper
        if measured == 0.0:
            return math.inf
        return self.paper / measured


def classify(fig: Figure, factor: float = FACTOR) -> str:
    """``"within"``, ``"favourable"`` or ``"unfavourable"`` (see the module docstring)."""
    q = fig.favour()
    if fig.kind == "bound":
        if q > factor:
            return "favourable"
        return "within" if q >= 1.0 else "unfavourable"
    if q > factor:
        return "favourable"
    if q < 1.0 / factor:
        return "unfavourable"
    return "within"


def verdict(figures: Sequence[Figure], direction: bool | None, factor: float = FACTOR) -> str:
    """The verdict from the figures and the direction (None: not evaluated)."""
    if direction is None:
        return "not evaluated"
    if not direction:
        return "not reproduced"
    classes = [classify(f, factor) for f in figures]
    if "unfavourable" in classes:
        return "direction only"
    if any(c == "favourable" and f.role == "subject" for c, f in zip(classes, figures)):
        return "better"
    return "reproduced"


@dataclass
class ClaimResult:
    number: int | str
    """SPEC 6's number (``"4n"``: claim 4 under noise)."""
    claim: str
    """The claim as SPEC section 6 states it."""
    source: str
    """Runs the figures come from."""
    direction_text: str
    figures: list[Figure] = field(default_factory=list)
    direction: bool | None = None
    figures_10ms: list[Figure] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        return verdict(self.figures, self.direction)

    def basis(self) -> str:
        """Per-figure classification and the direction, as text."""
        if self.direction is None:
            return "runs missing"
        parts = [f"{f.label}: {classify(f)}" for f in self.figures]
        parts.append(f"direction {'holds' if self.direction else 'fails'}")
        return "; ".join(parts)


def _inf(x: float | None) -> float:
    return math.inf if x is None else float(x)


def _fmt(x: float | None, unit: str) -> str:
    if x is None:
        return "never"
    if math.isinf(x):
        return "inf"
    if unit == "%":
        return f"{x * 100:.3g} %"
    return f"{x:.3g}{(' ' + unit) if unit else ''}"


def figures_text(figs: Sequence[Figure]) -> str:
    """``label: measured (paper p)`` for each figure."""
    return "; ".join(f"{f.label}: {_fmt(f.measured, f.unit)} (paper {_fmt(f.paper, f.unit)})" for f in figs)


# ------------------------------------------------------------------------------ the claims
@dataclass
class Evidence:
    """What the claims are measured from: SPEC 5 metrics per run, and claim 8's recoveries."""

    metrics: dict[RunKey, M.RunMetrics] = field(default_factory=dict)
    claim8_recovery: dict[RunKey, list[float | None]] = field(default_factory=dict)

    def get(self, key: RunKey) -> M.RunMetrics | None:
        return self.metrics.get(key)


Measure = Callable[[Evidence, float], tuple[list[Figure], bool, list[str]] | None]


def _need(ms: Evidence, step: float, *keys: tuple[str, str]) -> list[M.RunMetrics] | None:
    out = []
    for sid, law in keys:
        m = ms.get((sid, law, step))
        if m is None:
            return None
        out.append(m)
    return out


def _claim1(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _need(ms, step, (S1A.id, "lrsmc"), (S1A.id, "stsmc"))
    if got is None or not got[0].steps or not got[1].steps:
        return None
    lr, st = got[0].steps[0].ts_band, got[1].steps[0].ts_band
    figs = [
        Figure("LR-SMC ts(2 %)", lr, 3.0, "s", "subject"),
        Figure("ST-SMC ts(2 %)", st, 12.0, "s", "baseline"),
    ]
    return figs, _inf(lr) < _inf(st), []


def _post_event(ms: Evidence, step: float) -> tuple[M.RunMetrics, M.RunMetrics] | None:
    got = _need(ms, step, (S2.id, "lrsmc"), (S2.id, "stsmc"))
    if got is None or len(got[0].events) != len(S2.load_events()) or len(got[1].events) != len(S2.load_events()):
        return None
    return got[0], got[1]


def _claim2(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _post_event(ms, step)
    if got is None:
        return None
    lr, st = got
    lr_rec = [ev.recovery_1mm for ev in lr.events]
    st_rec = [ev.recovery_1mm for ev in st.events]
    lr_worst = None if any(x is None for x in lr_rec) else max(lr_rec)  # type: ignore[type-var]
    st_worst = None if any(x is None for x in st_rec) else max(st_rec)  # type: ignore[type-var]
    figs = [
        Figure("LR-SMC recovery (1 mm, worst event)", lr_worst, 4.0, "s", "subject"),
        Figure("ST-SMC recovery (1 mm, worst event)", st_worst, 12.0, "s", "baseline"),
    ]
    direction = all(_inf(a) < _inf(b) for a, b in zip(lr_rec, st_rec))
    return figs, direction, []


def _claim3(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _post_event(ms, step)
    if got is None:
        return None
    lr, st = got
    per_event = [a.peak_e / b.peak_e for a, b in zip(lr.events, st.events)]
    ratio = max(a.peak_e for a in lr.events) / max(b.peak_e for b in st.events)
    figs = [Figure("peak |e| LR-SMC / ST-SMC", ratio, 0.4, "", "subject")]
    notes = ["per event: " + ", ".join(f"{ev.delta_m:+g} kg {r:.3g}" for ev, r in zip(lr.events, per_event))]
    return figs, all(r < 1.0 for r in per_event), notes


def _claim4(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _post_event(ms, step)
    if got is None:
        return None
    lr, st = got
    starts = [te for te, _ in S2.load_events()]

    def worst(m: M.RunMetrics) -> float:
        return max(w.ripple.peak_to_peak for w in m.ripple if any(abs(w.start - s) < 1e-9 for s in starts))

    a, b = worst(lr), worst(st)
    figs = [
        Figure("LR-SMC ripple p-p/mean", a, 0.005, "%", "subject"),
        Figure("ST-SMC ripple p-p/mean", b, 0.04, "%", "baseline"),
    ]
    return figs, a < b, ["last 10 s of each post-event segment of S2, the worse of the two"]


def _claim4n(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _need(ms, step, (E2.id, "lrsmc"), (E2.id, "stsmc"))
    if got is None:
        return None
    worst = [M.worst_chatter(m.chatter) for m in got]
    if any(w is None for w in worst):
        return None
    a, b = (w.chatter.relative for w in worst if w is not None)
    figs = [
        Figure("LR-SMC chatter", a, 0.005, "%", "subject"),
        Figure("ST-SMC chatter", b, 0.04, "%", "baseline"),
    ]
    segment = next(w for w in worst if w is not None)
    notes = [f"SPEC 5 chatter over the last 5 s of {segment.start:g}-{segment.end:g} s of E2, RTK noise at every sample"]
    return figs, math.isfinite(a) and math.isfinite(b) and a < b, notes


def _claim5(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _post_event(ms, step)
    if got is None:
        return None
    lr = got[0]
    conv = [ev.m_hat_conv for ev in lr.events]
    worst = None if any(c is None for c in conv) else max(conv)  # type: ignore[type-var]
    no_chatter = all(ev.m_hat_ptp_last <= M.M_HAT_FRACTION * abs(ev.delta_m) for ev in lr.events)
    figs = [Figure("LR-SMC m_hat within 5 % (worst event)", worst, 2.0, "s", "subject")]
    notes = [
        "m_hat p-p over the last 10 s: "
        + ", ".join(f"{ev.m_hat_ptp_last:.2g} kg after {ev.delta_m:+g} kg" for ev in lr.events)
    ]
    return figs, worst is not None and no_chatter, notes


def _claim6(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _post_event(ms, step)
    if got is None:
        return None
    lr = got[0]
    peak = max(ev.peak_ed for ev in lr.events)
    settled = all(ev.ed_last <= DIRECTION_SETTLE_FRACTION * ev.peak_ed for ev in lr.events)
    figs = [Figure("LR-SMC peak |e'| (worst event)", peak, 0.1, "m/s", "subject")]
    return figs, settled, []


def _claim7(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _need(ms, step, (S3.id, "lrsmc"), (S3.id, "stsmc"))
    if got is None or got[0].error_stats is None or got[1].error_stats is None:
        return None
    a, b = got[0].error_stats, got[1].error_stats
    ratio = a.rms / b.rms if b.rms > 0 else math.inf
    figs = [Figure("rms e LR-SMC / ST-SMC (10-60 s)", ratio, 1.0 / FACTOR, "", "subject", "bound")]
    notes = [f"rms e: LR-SMC {a.rms:.3g} m, ST-SMC {b.rms:.3g} m; max |e|: {a.max:.3g} m vs {b.max:.3g} m"]
    return figs, ratio < 1.0, notes


def _claim8(ms: Evidence, step: float) -> tuple[list[Figure], bool, list[str]] | None:
    got = _need(ms, step, (E1.id, "lrsmc"))
    if got is None:
        return None
    lr = got[0]
    events = E1.load_events()
    if len(lr.events) != len(events) or not lr.steps:
        return None
    band = CLAIM8_BAND_FRACTION * abs(lr.steps[0].z_to - lr.steps[0].z_from)
    loading = next(ev for ev in lr.events if ev.delta_m > 0)
    unloading = next(ev for ev in lr.events if ev.delta_m < 0)
    rec = ms.claim8_recovery.get((E1.id, "lrsmc", step), [])
    worst = None if len(rec) != len(events) or any(r is None for r in rec) else max(rec)  # type: ignore[type-var]
    figs = [
        Figure(f"peak |e| after {loading.delta_m:+g} kg", loading.peak_e, 0.3, "m", "subject"),
        Figure(f"peak |e| after {unloading.delta_m:+g} kg", unloading.peak_e, 0.5, "m", "subject"),
        Figure(f"back within {band:.2g} m (worst event)", worst, 5.0, "s", "subject"),
    ]
    return figs, worst is not None, []


CLAIMS: tuple[tuple[int | str, str, str, str, Measure], ...] = (
    (1, "tracking: proposed converges in about 3 s, ST-SMC in about 12 s", "S1a",
     "LR-SMC settles (2 % band) before ST-SMC", _claim1),
    (2, "variable load: proposed re-converges in about 4 s, ST-SMC about 12 s", "S2",
     "LR-SMC recovers (1 mm) before ST-SMC after every event", _claim2),
    (3, "proposed vibration amplitude is 40 % of ST-SMC's", "S2",
     "LR-SMC peak |e| below ST-SMC's after every event (figure: ratio of the run's peaks)", _claim3),
    (4, "control ripple about 0.5 % (proposed) vs 4 % (ST-SMC)", "S2",
     "LR-SMC ripple below ST-SMC's", _claim4),
    ("4n", "control ripple about 0.5 % (proposed) vs 4 % (ST-SMC), under E2's sensor noise", "E2",
     "LR-SMC chatter (SPEC 5) below ST-SMC's", _claim4n),
    (5, "m_hat tracks the true mass within about 2 s, without chattering", "S2",
     "m_hat converges (5 % of |dm|) after every event and its p-p over the last 10 s stays in that band",
     _claim5),
    (6, "z-velocity error about 0.1 m/s at a load change", "S2",
     "|e'| settles: max over the last 10 s of each segment <= 10 % of its peak", _claim6),
    (7, "under d = 3 sin t the ST-SMC is greatly affected and the proposed controller much less", "S3",
     "LR-SMC rms e below ST-SMC's", _claim7),
    (8, "flight test: vibration about 0.3 m on loading and 0.5 m on unloading, back at the setpoint in 5 s",
     "E1", "LR-SMC back within the band after both events", _claim8),
)  # fmt: skip


def claim8_recoveries(run: Run) -> list[float | None]:
    """Claim 8: time after each E1 event until |e| stays within CLAIM8_BAND_FRACTION of the climb."""
    steps = run.scenario.reference_steps()
    band = CLAIM8_BAND_FRACTION * abs(steps[0][2] - steps[0][1])
    rec = run.record
    e = M.altitude_error(rec)
    out = []
    for te, _ in run.scenario.load_events():
        end = run.scenario.window_end(te)
        out.append(M.settling_time(rec["time"], e, band, te, end))
    return out


def evaluate_claims(runs: Sequence[Run], metrics_by_run: Mapping[int, M.RunMetrics]) -> list[ClaimResult]:
    """Evaluate every claim on ``runs`` (companions ignored); ``metrics_by_run[id(run)]``."""
    evidence = Evidence()
    for run in runs:
        if run.companion is not None or run.step is None or run.shortened:
            continue  # claims are judged on whole scenarios at a fixed step only
        key = (run.scenario.id, run.law, round(run.step, 12))
        evidence.metrics[key] = metrics_by_run[id(run)]
        if run.scenario.id == E1.id:
            evidence.claim8_recovery[key] = claim8_recoveries(run)
    results = []
    for number, claim, source, direction_text, measure in CLAIMS:
        res = ClaimResult(number, claim, source, direction_text)
        got = measure(evidence, 1e-3)
        if got is not None:
            res.figures, res.direction, res.notes = got
        got10 = measure(evidence, 1e-2)
        if got10 is not None:
            res.figures_10ms = got10[0]
        results.append(res)
    return results
