"""The CSV writer writes the bytes the old one (``np.savetxt``, ``%.17g``, ``%d`` for booleans) wrote,
on records with awkward values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from hoverload.master import RECORD_DTYPE
from hoverload.engines.native import extension
from hoverload.record_csv import _native_writer, write_csv


def savetxt_csv(path: Path, record: np.ndarray) -> None:
    """The writer as it was: np.savetxt over the columns (booleans as int64, the rest as float64)."""
    names = record.dtype.names or ()
    columns = [record[n].astype(np.int64) if record[n].dtype == np.bool_ else record[n].astype(np.float64) for n in names]
    fmts = ["%d" if record[n].dtype == np.bool_ else "%.17g" for n in names]
    np.savetxt(path, np.column_stack(columns), fmt=fmts, delimiter=",", header=",".join(f'"{n}"' for n in names),
               comments="")


AWKWARD = [0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 2.2250738585072014e-308, np.nan, -np.nan, np.inf, -np.inf,
           1 / 3, np.pi, -np.e, 0.1, 0.001, 1e-5, 1e-4, 9.999999999999999e-5, 1e16, 1e17, 9.999999999999998e16,
           123456789.12345679, 2.0 ** 53 + 2, 1.7976931348623157e308, 0.30000000000000004, 100.0, 5.0, -2.5]


def _record(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rec = np.zeros(n, dtype=RECORD_DTYPE)
    rec["time"] = np.arange(n) * 1e-3
    rec["step"] = 1e-3
    wide = rng.normal(size=n) * 10.0 ** rng.integers(-320, 300, n)  # every exponent (overflow -> inf is fine)
    with np.errstate(over="ignore"):
        rec["z"] = np.resize(np.array(AWKWARD), n)
        rec["vz"] = wide
    rec["az"] = rng.normal(size=n)
    bits = rng.integers(-2 ** 63, 2 ** 63, n, dtype=np.int64).view(np.float64)  # any bit pattern: NaN payloads, subnormals
    rec["mass"] = bits
    rec["d"] = np.where(rng.random(n) < 0.5, 0.0, -0.0)  # few distinct values, negative zero among them
    rec["z_ref"] = rng.choice([np.nan, -np.nan, np.inf, 5.0, 1e-300], n)
    rec["m_hat"] = rng.choice(np.array(AWKWARD), n)
    rec["saturated"] = rng.random(n) < 0.3
    return rec


@pytest.mark.parametrize("native", [False, True], ids=["python", "rust"])
def test_the_bytes_are_those_of_savetxt(tmp_path: Path, native: bool) -> None:
    """Both writers: the Python one and the native engine's Rust one (``engine/src/csv.rs``)."""
    if native:
        extension()  # the Rust writer must be there to be tested (cargo fmu build installs it)
        assert _native_writer() is not None
    for n, seed in ((1, 1), (2, 2), (len(AWKWARD), 3), (45_000, 4), (200_000, 5)):  # more than one block
        rec = _record(n, seed)
        new, old = tmp_path / f"new{n}.csv", tmp_path / f"old{n}.csv"
        write_csv(new, rec, native=native)
        savetxt_csv(old, rec)
        assert new.read_bytes() == old.read_bytes(), n


@pytest.mark.parametrize("native", [False, True], ids=["python", "rust"])
def test_negative_zero_and_nan_keep_their_text(tmp_path: Path, native: bool) -> None:
    rec = np.zeros(4, dtype=RECORD_DTYPE)
    rec["z"] = [0.0, -0.0, 0.0, -0.0]
    rec["vz"] = [np.nan, 1e-300, np.inf, -np.inf]
    write_csv(tmp_path / "r.csv", rec, native=native)
    rows = (tmp_path / "r.csv").read_text().splitlines()[1:]
    assert [r.split(",")[2] for r in rows] == ["0", "-0", "0", "-0"]
    assert [r.split(",")[3] for r in rows] == ["nan", "1e-300", "inf", "-inf"]
    back = read_csv(tmp_path / "r.csv")
    assert np.array_equal(np.signbit(back["z"]), [False, True, False, True])
