"""SPEC 5's chatter (v3) against independent computations: an analytic sinusoid and a brute force.

The analytic case: thrust = T0 + c*(t - t_mid) + A*sin(2*pi*f*t) sampled every h, with f chosen so
that the +-0.05 s window (2m+1 samples) spans a whole number of periods plus one sample.  The centred
mean of the sinusoid over 2m+1 samples is D*A*sin(2*pi*f*t) with the Dirichlet kernel
D = sin((2m+1)*w*h/2) / ((2m+1)*sin(w*h/2)); the ramp's centred mean is the ramp itself; the
residual's rms over whole periods is (1 - D)*A/sqrt(2); the segment's mean is T0 (ramp centred,
whole periods).  The brute force is the SPEC text read sample by sample, O(n*w), with its own
window test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hoverload.report.metrics import chatter, worst_chatter, WindowChatter

HALF = 0.05


def _grid(h: float, t0: float, t1: float) -> np.ndarray:
    """Sample times k*h on [t0, t1), as a master computes them (integer multiples of the step)."""
    k0, k1 = round(t0 / h), round(t1 / h)
    return np.arange(k0, k1) * h


def _brute(t: np.ndarray, u: np.ndarray, start: float, end: float, last: float = 5.0) -> float:
    """The SPEC 5 text, one sample at a time."""
    eps = 1e-9
    seg = [i for i in range(t.size) if start - eps <= t[i] < end - eps]
    total = sum(u[i] for i in seg) / len(seg)
    residuals = []
    for k, i in enumerate(seg):
        if t[i] < end - last - eps:
            continue
        if t[i] - HALF < start - eps or t[i] + HALF >= end - eps:
            continue  # the window must lie inside the segment
        near = seg[max(0, k - 200):k + 201]  # steps here are >= 0.5 ms: +-0.05 s is within 100 samples
        window = [j for j in near if abs(t[j] - t[i]) <= HALF + eps]
        if not any(t[j] < t[i] for j in window) or not any(t[j] > t[i] for j in window):
            continue
        mean = sum(u[j] for j in window) / len(window)
        residuals.append(u[i] - mean)
    return math.sqrt(sum(r * r for r in residuals) / len(residuals)) / total


@pytest.mark.parametrize("h, f", [(1e-3, 100.0), (1e-2, 20.0), (2e-3, 50.0), (5e-3, 40.0)])
def test_sinusoid_on_a_ramp_matches_the_dirichlet_kernel(h: float, f: float) -> None:
    t0_, t1_, T0, A, c = 0.0, 20.0, 27.4, 0.8, 0.05
    t = _grid(h, t0_, t1_)
    w = 2 * math.pi * f
    u = T0 + c * (t - (t1_ - h) / 2) + A * np.sin(w * t)
    m = round(HALF / h)
    n = 2 * m + 1
    D = math.sin(n * w * h / 2) / (n * math.sin(w * h / 2))
    expected = (1 - D) * A / math.sqrt(2) / T0
    got = chatter(t, u, t0_, t1_)
    # the residual's samples cover whole periods; the rest is floating-point rounding
    assert got.relative == pytest.approx(expected, rel=1e-9)
    assert got.mean == pytest.approx(T0, rel=1e-12)
    assert got.samples == round(5.0 / h) - m  # the last m samples' windows reach past the end


def test_a_slow_sinusoid_is_not_chatter() -> None:
    """A 0.3 Hz swing of 5 N (a disturbance the law rejects on purpose) is almost all in the moving mean."""
    h, f = 1e-3, 1 / 3.3
    t = _grid(h, 0.0, 33.0)  # 10 periods: the segment's mean is 27.4 N
    u = 27.4 + 5.0 * np.sin(2 * math.pi * f * t)
    got = chatter(t, u, 0.0, 33.0)
    # the residual is (1 - D) of the swing, D the Dirichlet kernel over 101 samples (1 - D ~ (w*0.05)^2/6
    # = 1.5e-3); the samples that count, 28-32.95 s, are 3 periods of the sine's square: rms (1 - D)*5/sqrt(2)
    w, n = 2 * math.pi * f, 101
    D = math.sin(n * w * h / 2) / (n * math.sin(w * h / 2))
    assert got.relative == pytest.approx((1 - D) * 5.0 / math.sqrt(2) / 27.4, rel=1e-6)
    assert got.relative < 2e-4
    assert np.std(u[t >= 28.0]) / 27.4 > 0.1  # while its std is 13 % of the mean


@pytest.mark.parametrize("h", [1e-3, 2e-3, 5e-3, 1e-2, 2e-2])
def test_fast_matches_brute_force_on_noise(h: float) -> None:
    rng = np.random.default_rng(7)
    segments = ((0.0, 10.0), (10.0, 30.0), (30.0, 45.0))
    t = _grid(h, 0.0, 45.0)
    u = 20.0 + 3.0 * (t >= 10.0) - 8.0 * (t >= 30.0) + rng.normal(0.0, 0.7, t.size) + 2.0 * np.sin(1.3 * t)
    for a, b in segments:
        got = chatter(t, u, a, b).relative
        assert got == pytest.approx(_brute(t, u, a, b), rel=1e-10, abs=0.0)


def test_non_uniform_times_and_a_short_segment() -> None:
    """Variable steps, and a segment shorter than 5 s (every sample whose window fits counts)."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5e-3, 3e-3, 4000))
    u = 10.0 + rng.normal(0.0, 0.2, t.size)
    a, b = float(t[100]), float(t[100]) + 3.0
    assert chatter(t, u, a, b).relative == pytest.approx(_brute(t, u, a, b), rel=1e-10)


def test_no_window_fits_is_nan_and_worst_takes_nan_as_worst() -> None:
    h = 0.06  # no neighbour within 0.05 s
    t = _grid(h, 0.0, 6.0)
    got = chatter(t, np.full(t.size, 5.0), 0.0, 6.0)
    assert math.isnan(got.relative) and got.samples == 0
    ok = WindowChatter(0.0, 1.0, chatter(_grid(1e-3, 0, 6), np.full(6000, 5.0), 0.0, 6.0))
    assert ok.chatter.relative == 0.0
    bad = WindowChatter(1.0, 2.0, got)
    assert worst_chatter([ok, bad]) is bad
    assert worst_chatter([]) is None


def test_worst_segment_is_the_largest() -> None:
    h = 1e-3
    t = _grid(h, 0.0, 30.0)
    amp = np.where(t < 15.0, 0.1, 0.4)
    u = 25.0 + amp * np.sin(2 * math.pi * 100.0 * t)
    ws = [WindowChatter(a, b, chatter(t, u, a, b)) for a, b in ((0.0, 15.0), (15.0, 30.0))]
    assert worst_chatter(ws) is ws[1]
    assert ws[1].chatter.relative == pytest.approx(4 * ws[0].chatter.relative, rel=1e-6)
