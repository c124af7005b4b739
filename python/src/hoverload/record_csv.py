"""A record as CSV: the bytes ``np.savetxt(fmt="%.17g", "%d" for booleans)`` wrote, written faster.

With the native engine's extension installed (``cargo fmu build``), the rows are formatted in Rust
(``hoverload_engine.write_csv``, ``engine/src/csv.rs``: Python's ``%.17g`` digit for digit, about
20x faster); without it, or with ``native=False``, by the Python writer below, the reference the
tests hold the Rust one to (tests/python/test_record_csv.py).

``np.savetxt`` formats row by row through numpy scalars.  Here each column's distinct values (by
bit pattern, so ``-0.0`` stays apart from ``0.0`` and every NaN keeps its own text) are formatted
once when a column has few of them (the step, the mass, the reference, the zero inputs, the
booleans), and the rows are formatted by one ``%`` over a block of rows, with the same format
strings as before.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_csv"]

BLOCK = 20_000
"""Rows formatted by one ``%`` operation."""


def _cells(col: np.ndarray, fmt: str) -> list[object]:
    """The column as what one ``%`` conversion takes: its text (few distinct values) or its floats."""
    uniq, inverse = np.unique(col.view(np.uint64), return_inverse=True)
    if 2 * uniq.size > col.size:
        return col.tolist()
    texts = np.array([fmt % v for v in uniq.view(np.float64).tolist()], dtype=object)
    return texts[inverse.ravel()].tolist()


def _native_writer() -> Any:
    """``hoverload_engine.write_csv``, or None when the extension is not installed (or stale)."""
    try:
        from .engines.native import NativeEngineMissing, extension
    except ImportError:  # pragma: no cover - part of the package
        return None
    try:
        return getattr(extension(), "write_csv", None)
    except NativeEngineMissing:
        return None


def write_csv(path: str | PathLike[str], record: np.ndarray, native: bool = True) -> None:
    """Write a record as CSV that ``fmpy.util.read_csv`` reads back (booleans as 0/1).

    The header holds the quoted field names, the first being ``time``; floats are written with 17
    significant digits (``%.17g``), so the values round-trip exactly.  ``native``: format in Rust when
    the extension is installed (the same bytes; see the module docstring).
    """
    names = record.dtype.names
    if not names or names[0] != "time":
        raise ValueError("the record must be a structured array whose first field is 'time'")
    fmts = ["%d" if record[name].dtype == np.bool_ else "%.17g" for name in names]
    writer = _native_writer() if native else None
    if writer is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        writer(str(path), ",".join(f'"{n}"' for n in names),
               [np.ascontiguousarray(record[name], dtype=np.float64) for name in names], [f == "%d" for f in fmts])
        return
    columns = [_cells(np.ascontiguousarray(record[name], dtype=np.float64), fmt) for name, fmt in zip(names, fmts)]
    text_fmt = ",".join("%s" if isinstance(c[0] if c else 0.0, str) else f for c, f in zip(columns, fmts)) + "\n"
    rows = list(zip(*columns))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(f'"{n}"' for n in names) + "\n")
        for k in range(0, len(rows), BLOCK):
            block = rows[k : k + BLOCK]
            fh.write((text_fmt * len(block)) % tuple(v for row in block for v in row))
