"""Per-run metrics and the two verdicts of SPEC 7, and the row schema of the campaign dataset.

Metrics (SPEC 5 definitions, on the true altitude error e = z - z_ref of the plant):

- ``peak_e_pickup``, ``peak_e_release``: max |e| over the segment after the pick-up (15-30 s) and
  after the release (30-45 s) [m];
- ``back_pickup``, ``back_release``: time after the event from which |e| <= 0.1 m for the rest of the
  segment (0 if it never left the band, +inf if it is not back by the segment's end) [s];
- ``mass_error`` (lrsmc only, NaN for stsmc): the worst over the three segments (0-15, 15-30,
  30-45 s) of |mean(m_hat) - m| / m over the segment's last 2 s;
- ``saturated_fraction``: fraction of the samples whose thrust command was at a limit;
- ``thrust_std_1..3``: std of the thrust command over each segment's last 5 s [N];
- ``chatter_1..3`` (v3): SPEC 5's chatter of each segment (:func:`hoverload.report.metrics.chatter`:
  the rms of the thrust about its centred 0.1 s moving mean over the segment's last 5 s, windows
  inside the segment, divided by the segment's mean thrust).

Verdicts: **altitude holds** when the run completed (status ``ok``), peak |e| <= 0.3 m after the
pick-up and <= 0.5 m after the release, and it is back within 0.1 m within 5 s of each event;
**mass holds** (lrsmc only; null for stsmc) when it completed and the mass error is <= 10 %;
**thrust smooth** (v3, both laws) when it completed and the chatter is <= 5 % in every segment; a run
**holds** when all its verdicts do (stsmc: altitude and thrust smooth).  A failed or diverged run
holds nothing.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import pyarrow as pa

from ..report.metrics import chatter
from .design import FACTOR_NAMES, RunSpec

__all__ = [
    "PEAK_PICKUP_MAX", "PEAK_RELEASE_MAX", "BACK_BAND", "BACK_MAX", "MASS_ERROR_MAX", "CHATTER_MAX",
    "SEGMENTS", "SCHEMA", "metrics", "verdicts", "run_row", "failed_row", "rows_table",
]

PEAK_PICKUP_MAX = 0.3
"""Largest peak |e| after the pick-up for the altitude verdict [m] (claim 8)."""
PEAK_RELEASE_MAX = 0.5
"""Largest peak |e| after the release [m] (claim 8)."""
BACK_BAND = 0.1
"""The band the altitude must be back within [m]."""
BACK_MAX = 5.0
"""Longest time to be back within the band after each event [s] (claim 8)."""
MASS_ERROR_MAX = 0.10
"""Largest relative mass error for the mass verdict (claim 5)."""
CHATTER_MAX = 0.05
"""Largest chatter of any segment for the thrust-smooth verdict (SPEC 7, v3; claim 4 on a real vehicle)."""
SEGMENTS = ((0.0, 15.0), (15.0, 30.0), (30.0, 45.0))
"""The mission's segments [s]: climb and hover, with the payload, after its release."""
MASS_WINDOW, STD_WINDOW = 2.0, 5.0
"""Length of the windows at each segment's end of the mass error and the thrust std [s]."""

_TOL = 1e-9

SCHEMA = pa.schema([
    ("index", pa.int64()), ("point", pa.int64()), ("group", pa.string()), ("law", pa.string()),
    ("observer", pa.string()),
    *[(f, pa.float64()) for f in FACTOR_NAMES],
    ("payload", pa.float64()), ("d_amplitude", pa.float64()), ("thrust_limit", pa.float64()), ("seed", pa.int64()),
    ("status", pa.string()), ("message", pa.string()), ("fail_time", pa.float64()), ("steps", pa.int64()),
    ("peak_e_pickup", pa.float64()), ("peak_e_release", pa.float64()),
    ("back_pickup", pa.float64()), ("back_release", pa.float64()),
    ("mass_error", pa.float64()), ("saturated_fraction", pa.float64()),
    ("thrust_std_1", pa.float64()), ("thrust_std_2", pa.float64()), ("thrust_std_3", pa.float64()),
    ("chatter_1", pa.float64()), ("chatter_2", pa.float64()), ("chatter_3", pa.float64()),
    ("altitude_holds", pa.bool_()), ("mass_holds", pa.bool_()), ("thrust_smooth", pa.bool_()), ("holds", pa.bool_()),
])
"""One row per run (the Parquet dataset's schema)."""

METRIC_NAMES = ("peak_e_pickup", "peak_e_release", "back_pickup", "back_release", "mass_error", "saturated_fraction",
                "thrust_std_1", "thrust_std_2", "thrust_std_3", "chatter_1", "chatter_2", "chatter_3")


def _in(t: np.ndarray, a: float, b: float) -> slice:
    """The samples of increasing times ``t`` in ``[a, b)`` (to within a relative 1e-9) as a slice: the
    same samples as the mask ``(t >= a - tol(a)) & (t < b - tol(b))``, without a pass over ``t``."""
    lo = int(np.searchsorted(t, a - _TOL * max(1.0, abs(a)), side="left"))
    hi = int(np.searchsorted(t, b - _TOL * max(1.0, abs(b)), side="left"))
    return slice(lo, max(lo, hi))


def _back(t: np.ndarray, e: np.ndarray, t0: float, t1: float) -> float:
    """Time after ``t0`` from which |e| <= BACK_BAND until ``t1`` (0: never left; inf: not back)."""
    m = _in(t, t0, t1)
    tt, out = t[m], np.abs(e[m]) > BACK_BAND
    if not out.any():
        return 0.0
    last = int(np.flatnonzero(out)[-1])
    return float(tt[last + 1] - t0) if last + 1 < tt.size else math.inf


RECORD_COLUMNS = ("time", "z", "z_ref", "saturated", "thrust", "mass", "m_hat")
"""The record columns :func:`metrics` reads."""


def metrics(record: Mapping[str, np.ndarray] | np.ndarray, law: str) -> dict[str, float]:
    """The metrics of a completed run (see the module docstring) from its record, or from a mapping of
    its :data:`RECORD_COLUMNS` (``saturated`` as bool or 0/1): the same values bit for bit, each
    reduction running over the same contiguous samples (windows are slices of increasing times)."""
    col = {n: np.ascontiguousarray(record[n]) for n in RECORD_COLUMNS}
    t, e, thrust = col["time"], col["z"] - col["z_ref"], col["thrust"]
    (_, p0), (_, r0) = SEGMENTS[0], SEGMENTS[1]
    end = SEGMENTS[2][1]
    out = {
        "peak_e_pickup": float(np.max(np.abs(e[_in(t, p0, r0)]))),
        "peak_e_release": float(np.max(np.abs(e[_in(t, r0, end)]))),
        "back_pickup": _back(t, e, p0, r0),
        "back_release": _back(t, e, r0, end),
        "saturated_fraction": float(np.mean(col["saturated"].astype(np.bool_, copy=False))),
    }
    errors = []
    for j, (a, b) in enumerate(SEGMENTS, 1):
        out[f"thrust_std_{j}"] = float(np.std(thrust[_in(t, b - STD_WINDOW, b)]))
        out[f"chatter_{j}"] = chatter(t, thrust, a, b).relative
        w = _in(t, b - MASS_WINDOW, b)
        m = col["mass"][w]
        errors.append(float(np.max(np.abs(np.mean(col["m_hat"][w]) - m) / m)))
    out["mass_error"] = max(errors) if law == "lrsmc" else math.nan
    return out


def verdicts(row: Mapping[str, Any]) -> dict[str, bool | None]:
    """``altitude_holds``, ``mass_holds`` (None for stsmc), ``thrust_smooth`` and ``holds`` of a row with
    status and metrics (a NaN chatter, no sample whose window fits, is not smooth)."""
    ok = row["status"] == "ok"
    altitude = bool(ok and row["peak_e_pickup"] <= PEAK_PICKUP_MAX and row["peak_e_release"] <= PEAK_RELEASE_MAX
                    and row["back_pickup"] <= BACK_MAX and row["back_release"] <= BACK_MAX)
    mass = None if row["law"] != "lrsmc" else bool(ok and row["mass_error"] <= MASS_ERROR_MAX)
    smooth = bool(ok and all(row[f"chatter_{j}"] <= CHATTER_MAX for j in range(1, len(SEGMENTS) + 1)))
    return {"altitude_holds": altitude, "mass_holds": mass, "thrust_smooth": smooth,
            "holds": altitude and mass is not False and smooth}


def _base(spec: RunSpec) -> dict[str, Any]:
    v = spec.values
    row: dict[str, Any] = {"index": spec.index, "point": spec.point, "group": spec.group, "law": spec.law,
                           "observer": spec.observer}
    row.update({f: float(v[f]) for f in FACTOR_NAMES})
    row["payload"] = v["payload_ratio"] * v["m0"]
    row["d_amplitude"] = v["d_amplitude_ratio"] * v["m0"] * 9.8
    row["thrust_limit"] = v["margin"] * (v["m0"] + row["payload"]) * 9.8
    row["seed"] = spec.seed
    return row


def run_row(spec: RunSpec, record: Mapping[str, np.ndarray] | np.ndarray, steps: int | None = None) -> dict[str, Any]:
    """The row of a completed run, from its record (or its :data:`RECORD_COLUMNS` and ``steps``)."""
    row = _base(spec)
    if steps is None:
        if not isinstance(record, np.ndarray):
            raise TypeError("run_row: the steps of a run given by its columns must be given")
        steps = int(record.size)
    row.update(status="ok", message="", fail_time=math.nan, steps=int(steps))
    row.update(metrics(record, spec.law))
    row.update(verdicts(row))
    return row


def failed_row(spec: RunSpec, status: str, message: str, time: float, record: np.ndarray | None) -> dict[str, Any]:
    """The row of a run that failed (an FMU call) or diverged at ``time``: no metrics, holds nothing."""
    row = _base(spec)
    row.update(status=status, message=message, fail_time=float(time), steps=0 if record is None else int(record.size))
    row.update(dict.fromkeys(METRIC_NAMES, math.nan))
    row.update(verdicts(row))
    return row


def rows_table(rows: list[dict[str, Any]]) -> pa.Table:
    """Rows as a table of :data:`SCHEMA`, sorted by index."""
    rows = sorted(rows, key=lambda r: r["index"])
    return pa.Table.from_pylist(rows, schema=SCHEMA)
