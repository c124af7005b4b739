"""Metrics of SPEC section 5, computed on a master record (see :data:`hoverload.master.RECORD_DTYPE`).

All windows are half-open, ``[start, end)``, on the sample times of the record.  A metric that is
not reached inside its window (never settled, never converged) is ``None``.

- settling ``ts(band)``: smallest T with ``|e| <= band`` for all t in ``[t0 + T, end)``; bands 2 % of
  the step and 1 mm.  Recovery after a load event: the same from the event, 1 mm and 0.1 mm.
- peak ``|e|`` and peak ``|e'|`` after each load event (within 20 s).
- m_hat convergence: time after an event until ``|m_hat - m| <= 5 % of |delta m|`` for the rest of
  the window.
- ripple: peak-to-peak (and std) of the thrust over the last 10 s of a window, divided by its mean.
- S3: rms and max of e over 10-60 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Ripple",
    "window_mask",
    "settling_time",
    "peak_abs",
    "m_hat_convergence_time",
    "ripple",
    "rms_and_max",
]


def window_mask(time: np.ndarray, start: float, end: float) -> np.ndarray:
    """Boolean mask of the samples with ``start <= t < end`` (to within 1e-9 s)."""
    tol = 1e-9 * max(1.0, abs(end))
    return (time >= start - tol) & (time < end - tol)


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
    outside = np.nonzero(err > band)[0]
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
    fraction: float = 0.05,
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


def ripple(time: np.ndarray, thrust: np.ndarray, start: float, end: float, last: float = 10.0) -> Ripple:
    """Ripple of the thrust over the last ``last`` seconds of ``[start, end)``."""
    mask = window_mask(time, max(start, end - last), end)
    u = thrust[mask]
    if u.size == 0:
        return Ripple(float("nan"), float("nan"), float("nan"))
    mean = float(np.mean(u))
    return Ripple(float(np.ptp(u)) / mean, float(np.std(u)) / mean, mean)


def rms_and_max(time: np.ndarray, e: np.ndarray, start: float, end: float) -> tuple[float, float]:
    """rms and max of ``|e|`` over ``[start, end)``."""
    mask = window_mask(time, start, end)
    x = e[mask]
    return float(np.sqrt(np.mean(x * x))), float(np.max(np.abs(x)))
