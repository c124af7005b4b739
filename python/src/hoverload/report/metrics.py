"""Metrics of SPEC section 5, computed on a master record (see :data:`hoverload.master.RECORD_DTYPE`).

All windows are half-open, ``[start, end)``, on the sample times of the record.  A metric that is
not reached inside its window (never settled, never converged) is ``None``.  The errors are the
true ones, ``e = z - z_ref`` and ``e' = vz - vz_ref`` from the plant's state, not the noisy values
the controller saw (the record's ``e``; identical when a scenario has no measurement noise).

- settling ``ts(band)``: smallest T with ``|e| <= band`` for all t in ``[t0 + T, end)``, ``end``
  the end of the segment (the next reference change or load event); bands 2 % of the step and
  1 mm.  Recovery after a load event: the same from the event, 1 mm and 0.1 mm.
- peak ``|e|`` and peak ``|e'|`` after each load event, within 20 s (and the segment).
- m_hat convergence: time after an event until ``|m_hat - m| <= 5 % of |delta m|`` for the rest of
  the segment.
- ripple: peak-to-peak (and std) of the thrust over the last 10 s of a window, divided by its mean.
- chatter (SPEC 5, v3), the ripple under noise: :func:`chatter`.
- S3: rms and max of e over 10-60 s (the scenario's ``error_window``).
- E2 (estimator drift, SPEC 4): m_hat and d_hat at the scenario's ``drift_times`` (the last sample
  at or before each time: the record's last row is at ``duration - step``), and max |m_hat - m|,
  max |d_hat| and rms e over its ``error_window`` (60-600 s); also the means of m_hat and d_hat
  over the 10 s before each drift time.

Sampled reading of "smallest T": T is the time from the window start to the first sample after the
last one outside the band (resolution: one communication step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..scenarios import Scenario

__all__ = [
    "SETTLING_STEP_FRACTION",
    "SETTLING_ABS_BAND",
    "RECOVERY_BANDS",
    "PEAK_WINDOW",
    "M_HAT_FRACTION",
    "RIPPLE_WINDOW",
    "Ripple",
    "StepMetrics",
    "EventMetrics",
    "WindowRipple",
    "ErrorStats",
    "EstimatorStats",
    "DriftStats",
    "RunMetrics",
    "drift_stats",
    "window_mask",
    "settling_time",
    "peak_abs",
    "m_hat_convergence_time",
    "ripple",
    "CHATTER_HALF_WIDTH",
    "CHATTER_WINDOW",
    "Chatter",
    "WindowChatter",
    "chatter",
    "worst_chatter",
    "rms_and_max",
    "altitude_error",
    "velocity_error",
    "compute_metrics",
]

SETTLING_STEP_FRACTION = 0.02
"""Settling band as a fraction of the reference step (SPEC 5: 2 %)."""
SETTLING_ABS_BAND = 1e-3
"""Absolute settling band [m] (SPEC 5: 1 mm)."""
RECOVERY_BANDS = (1e-3, 1e-4)
"""Recovery bands after a load event [m] (SPEC 5: 1 mm and 0.1 mm)."""
PEAK_WINDOW = 20.0
"""Peaks after a load event are taken within this many seconds [s] (SPEC 5)."""
M_HAT_FRACTION = 0.05
"""m_hat has converged within this fraction of |delta m| (SPEC 5: 5 %)."""
RIPPLE_WINDOW = 10.0
"""Ripple is measured over the last this-many seconds of a window [s] (SPEC 5)."""


def window_mask(time: np.ndarray, start: float, end: float) -> np.ndarray:
    """Boolean mask of the samples with ``start <= t < end`` (to within 1e-9 s)."""
    tol = 1e-9 * max(1.0, abs(end))
    return (time >= start - tol) & (time < end - tol)


def window_slice(time: np.ndarray, start: float, end: float) -> slice:
    """:func:`window_mask` of increasing times as a slice (the same samples, found by bisection)."""
    tol = 1e-9 * max(1.0, abs(end))
    lo = int(np.searchsorted(time, start - tol, side="left"))
    return slice(lo, max(lo, int(np.searchsorted(time, end - tol, side="left"))))


def settling_time(time: np.ndarray, e: np.ndarray, band: float, start: float, end: float) -> float | None:
    """Smallest T with ``|e| <= band`` on every sample of ``[start + T, end)``; ``None`` if never.

    Discrete reading: T is the time from ``start`` to the first sample after the last one outside
    the band.  A window whose last sample is still outside the band has not settled.
    """
    mask = window_mask(time, start, end)
    t = time[mask]
    err = np.abs(e[mask])
    if t.size == 0:
        return None
    outside = np.nonzero(~(err <= band))[0]  # NaN counts as outside
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == t.size - 1:
        return None
    return float(t[last + 1] - start)


def peak_abs(time: np.ndarray, x: np.ndarray, start: float, end: float) -> float:
    """max |x| over ``[start, end)``."""
    mask = window_mask(time, start, end)
    return float(np.max(np.abs(x[mask]))) if np.any(mask) else float("nan")


def m_hat_convergence_time(
    time: np.ndarray,
    m_hat: np.ndarray,
    mass: np.ndarray,
    delta_m: float,
    start: float,
    end: float,
    fraction: float = M_HAT_FRACTION,
) -> float | None:
    """Time after ``start`` until ``|m_hat - m| <= fraction*|delta_m|`` for the rest of the window."""
    return settling_time(time, m_hat - mass, fraction * abs(delta_m), start, end)


@dataclass(frozen=True)
class Ripple:
    """Thrust ripple over an interval: values relative to the mean thrust there."""

    peak_to_peak: float
    """(max - min) / mean."""
    std: float
    """std / mean."""
    mean: float
    """Mean thrust [N]."""


def ripple(time: np.ndarray, thrust: np.ndarray, start: float, end: float, last: float = RIPPLE_WINDOW) -> Ripple:
    """Ripple of the thrust over the last ``last`` seconds of ``[start, end)``."""
    mask = window_mask(time, max(start, end - last), end)
    u = thrust[mask]
    if u.size == 0:
        return Ripple(float("nan"), float("nan"), float("nan"))
    mean = float(np.mean(u))
    if mean == 0.0 or not np.isfinite(mean):
        return Ripple(float("nan"), float("nan"), mean)
    return Ripple(float(np.ptp(u)) / mean, float(np.std(u)) / mean, mean)


CHATTER_HALF_WIDTH = 0.05
"""Half-width of the centred moving mean the chatter is measured about [s] (SPEC 5: +-0.05 s, 0.1 s)."""
CHATTER_WINDOW = 5.0
"""The chatter is the rms over the last this-many seconds of a segment [s] (SPEC 5)."""


@dataclass(frozen=True)
class Chatter:
    """The chatter of the thrust over one segment (SPEC 5, v3)."""

    relative: float
    """rms / mean: the chatter (NaN when no sample qualifies or the mean is not positive-finite)."""
    rms: float
    """rms of the thrust about its centred moving mean over the qualifying samples [N]."""
    mean: float
    """Mean thrust over the whole segment [N]."""
    samples: int
    """How many samples the rms is taken over."""


def chatter(time: np.ndarray, thrust: np.ndarray, start: float, end: float, last: float = CHATTER_WINDOW,
            half_width: float = CHATTER_HALF_WIDTH) -> Chatter:
    """SPEC 5's chatter of ``thrust`` over the segment ``[start, end)`` (``time`` increasing).

    For each sample i of the segment, its centred moving mean is the mean of the segment's samples j
    with ``|t_j - t_i| <= half_width`` (i included).  The samples that count are those of the last
    ``last`` seconds (``t_i >= end - last``) whose window lies inside the segment (``t_i - half_width
    >= start`` and ``t_i + half_width < end``: the window never reaches a sample of the next segment,
    the segment being half-open) with at least one sample on each side.  The chatter is the rms of
    ``thrust_i - mean_i`` over them, divided by the mean thrust over the whole segment (SPEC 5: "the
    segment's mean thrust").  Times are compared to within 1e-9 s (relative, at least absolute), so a
    sample exactly 0.05 s away on a 1, 2, 5, 10 or 20 ms grid is in the window.

    The moving means come from a cumulative sum over the samples from ``end - last - half_width`` on
    (of the thrust less its first value there, so the sums stay small): O(n).
    """
    seg = window_slice(time, start, end)  # times increase: the window_mask samples, as views
    t_seg, u_seg = time[seg], np.ascontiguousarray(thrust[seg])
    if t_seg.size == 0:
        return Chatter(float("nan"), float("nan"), float("nan"), 0)
    mean = float(np.mean(u_seg))
    tol = 1e-9 * max(1.0, abs(end))
    k0 = int(np.searchsorted(t_seg, max(start, end - last - half_width) - tol, side="left"))
    t, u = t_seg[k0:], u_seg[k0:]
    lo = np.searchsorted(t, t - half_width - tol, side="left")
    hi = np.searchsorted(t, t + half_width + tol, side="right")
    idx = np.arange(t.size)
    ok = ((t >= end - last - tol) & (t - half_width >= start - tol) & (t + half_width < end - tol)
          & (lo < idx) & (hi > idx + 1))
    if not ok.any():
        return Chatter(float("nan"), float("nan"), mean, 0)
    v = u - u[0]
    cs = np.concatenate(([0.0], np.cumsum(v)))
    moving = (cs[hi[ok]] - cs[lo[ok]]) / (hi[ok] - lo[ok])
    r = v[ok] - moving
    rms = float(np.sqrt(np.mean(r * r)))
    relative = rms / mean if mean > 0.0 and np.isfinite(mean) else float("nan")
    return Chatter(relative, rms, mean, int(np.count_nonzero(ok)))


@dataclass(frozen=True)
class WindowChatter:
    start: float
    end: float
    chatter: Chatter


def worst_chatter(windows: list[WindowChatter]) -> WindowChatter | None:
    """The segment of the largest chatter (SPEC 5: "the worst segment"; NaN counts as the worst)."""
    if not windows:
        return None
    return max(windows, key=lambda w: math.inf if math.isnan(w.chatter.relative) else w.chatter.relative)


def rms_and_max(time: np.ndarray, e: np.ndarray, start: float, end: float) -> tuple[float, float]:
    """rms and max of ``|e|`` over ``[start, end)``."""
    mask = window_mask(time, start, end)
    x = e[mask]
    return float(np.sqrt(np.mean(x * x))), float(np.max(np.abs(x)))


def altitude_error(record: np.ndarray) -> np.ndarray:
    """True altitude error ``z - z_ref`` [m]."""
    return np.asarray(record["z"] - record["z_ref"])


def velocity_error(record: np.ndarray) -> np.ndarray:
    """True velocity error ``vz - vz_ref`` [m/s]."""
    return np.asarray(record["vz"] - record["vz_ref"])


# ------------------------------------------------------------------------------ one run
@dataclass(frozen=True)
class StepMetrics:
    """Settling after one reference change."""

    time: float
    z_from: float
    z_to: float
    end: float
    """End of the segment [s]."""
    band: float
    """2 % of the step [m]."""
    ts_band: float | None
    """ts(2 % of the step) [s]."""
    ts_1mm: float | None
    """ts(1 mm) [s]."""


@dataclass(frozen=True)
class EventMetrics:
    """Metrics after one payload event."""

    time: float
    delta_m: float
    end: float
    """End of the segment [s]."""
    recovery_1mm: float | None
    recovery_01mm: float | None
    peak_e: float
    """max |e| over [event, event + 20 s) within the segment [m]."""
    peak_ed: float
    """max |e'| over the same interval [m/s]."""
    m_hat_conv: float | None
    """Time until |m_hat - m| <= 5 % of |delta m| for the rest of the segment [s]."""
    m_hat_ptp_last: float
    """Peak-to-peak of m_hat over the last 10 s of the segment [kg] (chattering of the estimate)."""
    ed_last: float
    """max |e'| over the last 10 s of the segment [m/s]."""


@dataclass(frozen=True)
class WindowRipple:
    start: float
    end: float
    ripple: Ripple


@dataclass(frozen=True)
class ErrorStats:
    """rms and max of |e| over a window (S3)."""

    start: float
    end: float
    rms: float
    max: float


@dataclass(frozen=True)
class EstimatorStats:
    """How far the mass estimate strays from the true mass over the whole run."""

    max_abs_error: float
    """max |m_hat - m| [kg]."""
    max_ratio: float
    """max of max(m_hat/m, m/m_hat) (>= 1; inf if m_hat reached 0)."""
    m_hat_min: float
    m_hat_max: float


DRIFT_MEAN_WINDOW = 10.0
"""E2: m_hat and d_hat are also given as their means over this long before each drift time [s]."""


@dataclass
class DriftStats:
    """Estimator drift over a long flight (E2)."""

    at: list[tuple[float, float, float, float]]
    """``(asked time, sample time, m_hat, d_hat)`` for each drift time."""
    mean_before: list[tuple[float, float]]
    """``(mean m_hat, mean d_hat)`` over the :data:`DRIFT_MEAN_WINDOW` before each drift time (the
    samples carry the noise band; the means show where the estimate is)."""
    start: float
    end: float
    max_abs_m_error: float
    """max |m_hat - m| over [start, end) [kg]."""
    max_abs_d_hat: float
    """max |d_hat| over [start, end) [N]."""
    rms_e: float
    """rms of the true e over [start, end) [m]."""
    m_hat_std: float
    """standard deviation of m_hat over [start, end) [kg] (its noise band)."""


def drift_stats(record: np.ndarray, times: tuple[float, ...], start: float, end: float) -> DriftStats:
    """:class:`DriftStats` of a record (see the module docstring)."""
    t = record["time"]
    at, means = [], []
    for x in times:
        k = max(0, int(np.searchsorted(t, x + 1e-9 * max(1.0, x), side="right")) - 1)
        at.append((x, float(t[k]), float(record["m_hat"][k]), float(record["d_hat"][k])))
        before = window_mask(t, x - DRIFT_MEAN_WINDOW, x + 1e-9 * max(1.0, x))
        means.append((float(np.mean(record["m_hat"][before])), float(np.mean(record["d_hat"][before]))))
    w = window_mask(t, start, end)
    e = altitude_error(record)[w]
    return DriftStats(
        at=at,
        mean_before=means,
        start=start,
        end=end,
        max_abs_m_error=float(np.max(np.abs(record["m_hat"][w] - record["mass"][w]))),
        max_abs_d_hat=float(np.max(np.abs(record["d_hat"][w]))),
        rms_e=float(np.sqrt(np.mean(e**2))),
        m_hat_std=float(np.std(record["m_hat"][w])),
    )


@dataclass
class RunMetrics:
    """SPEC section 5 metrics of one run."""

    steps: list[StepMetrics] = field(default_factory=list)
    events: list[EventMetrics] = field(default_factory=list)
    ripple: list[WindowRipple] = field(default_factory=list)
    chatter: list[WindowChatter] = field(default_factory=list)
    """SPEC 5's chatter of each analysis window (the scenario's segments)."""
    error_stats: ErrorStats | None = None
    estimator: EstimatorStats | None = None
    saturated_fraction: float = 0.0
    drift: DriftStats | None = None


def compute_metrics(record: np.ndarray, scenario: Scenario, duration: float | None = None) -> RunMetrics:
    """The SPEC section 5 metrics of one run of ``scenario`` (``duration``: the flown one)."""
    t = record["time"]
    end_time = float(t[-1] + record["step"][-1]) if "step" in (record.dtype.names or ()) else float(t[-1])
    flown = min(scenario.duration, duration if duration is not None else end_time)
    tol = 1e-9 * max(1.0, flown)
    e = altitude_error(record)
    ed = velocity_error(record)
    out = RunMetrics()

    def segment_end(start: float) -> float:
        return min(scenario.window_end(start), flown)

    for t0, z_from, z_to in scenario.reference_steps():
        if t0 >= flown - tol:
            continue
        end = segment_end(t0)
        band = SETTLING_STEP_FRACTION * abs(z_to - z_from)
        out.steps.append(
            StepMetrics(
                time=t0,
                z_from=z_from,
                z_to=z_to,
                end=end,
                band=band,
                ts_band=settling_time(t, e, band, t0, end),
                ts_1mm=settling_time(t, e, SETTLING_ABS_BAND, t0, end),
            )
        )
    for te, dm in scenario.load_events():
        if te >= flown - tol:
            continue
        end = segment_end(te)
        peak_end = min(te + PEAK_WINDOW, end)
        last = window_mask(t, max(te, end - RIPPLE_WINDOW), end)
        out.events.append(
            EventMetrics(
                time=te,
                delta_m=dm,
                end=end,
                recovery_1mm=settling_time(t, e, RECOVERY_BANDS[0], te, end),
                recovery_01mm=settling_time(t, e, RECOVERY_BANDS[1], te, end),
                peak_e=peak_abs(t, e, te, peak_end),
                peak_ed=peak_abs(t, ed, te, peak_end),
                m_hat_conv=m_hat_convergence_time(t, record["m_hat"], record["mass"], dm, te, end),
                m_hat_ptp_last=float(np.ptp(record["m_hat"][last])) if last.any() else float("nan"),
                ed_last=float(np.max(np.abs(ed[last]))) if last.any() else float("nan"),
            )
        )
    for w0, w1 in scenario.windows():
        if w0 >= flown - tol:
            continue
        w1 = min(w1, flown)
        out.ripple.append(WindowRipple(w0, w1, ripple(t, record["thrust"], w0, w1)))
        out.chatter.append(WindowChatter(w0, w1, chatter(t, record["thrust"], w0, w1)))
    if scenario.error_window is not None:
        w0, w1 = scenario.error_window
        w1 = min(w1, flown)
        if w0 < w1 - tol:
            rms, mx = rms_and_max(t, e, w0, w1)
            out.error_stats = ErrorStats(w0, w1, rms, mx)
            if scenario.drift_times:
                out.drift = drift_stats(record, tuple(x for x in scenario.drift_times if x <= flown + tol), w0, w1)
    m_hat = record["m_hat"]
    mass = record["mass"]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.maximum(m_hat / mass, mass / m_hat)
    out.estimator = EstimatorStats(
        max_abs_error=float(np.max(np.abs(m_hat - mass))),
        max_ratio=float(np.max(np.where(np.isfinite(ratio), ratio, np.inf))),
        m_hat_min=float(np.min(m_hat)),
        m_hat_max=float(np.max(m_hat)),
    )
    out.saturated_fraction = float(np.mean(record["saturated"]))
    return out
