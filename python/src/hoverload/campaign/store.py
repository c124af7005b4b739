"""The campaign's dataset on disk: a manifest and Parquet files, each written atomically.

``DIR/campaign.json`` holds the campaign's definition and digest, the SHA-256 of both FMUs and the
row schema; ``DIR/runs/part-<first>-<last>.parquet`` hold the rows, one file per finished batch (its
lowest and highest run index; a batch's runs need not be consecutive),
written to a temporary name, flushed to disk and renamed (``os.replace``), so a file is either
whole or absent, whenever the client is killed.  :meth:`Store.open` refuses to mix campaigns: a
directory holding another campaign, or rows flown with other FMUs, is not resumed.
:meth:`Store.stored` is the set of run indices already on disk, which ``--resume`` skips.
"""

from __future__ import annotations

import json
import os
import shutil
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from .design import Campaign
from .schema import CampaignError
from .verdicts import SCHEMA

__all__ = ["Store", "FORMAT", "differences"]

FORMAT = 2
"""Version of the layout and row schema (2: SPEC v3, the observer column, chatter_1..3 and thrust_smooth)."""


class Store:
    """``DIR`` as a campaign dataset; see the module docstring."""

    def __init__(self, out: str | os.PathLike[str]) -> None:
        self.out = Path(out)
        self.manifest_path = self.out / "campaign.json"
        self.runs_dir = self.out / "runs"

    # ------------------------------------------------------------------ manifest
    def manifest(self) -> dict[str, Any] | None:
        if not self.manifest_path.is_file():
            return None
        return json.loads(self.manifest_path.read_text(encoding="utf-8"))  # type: ignore[no-any-return]

    def open(self, campaign: Campaign, fmus: dict[str, str], resume: bool, overwrite: bool = False) -> set[int]:
        """Prepare ``DIR`` for ``campaign`` flown with ``fmus`` (role -> SHA-256); return the stored indices."""
        old = self.manifest()
        if old is not None and overwrite:
            self.discard()
            old = None
        if old is not None:
            n = len(self.stored())
            if not resume:
                raise CampaignError(f"{self.out} already holds campaign {old['name']!r} ({n} runs stored): pass --resume "
                                    "to continue it, --overwrite to start again, or choose another --out")
            if old.get("digest") != campaign.digest() or old.get("format") != FORMAT:
                raise CampaignError(f"{self.out} holds campaign {old['name']!r} with another definition (digest "
                                    f"{str(old.get('digest'))[:12]}, this one {campaign.digest()[:12]}): not resumed")
            if old.get("fmus") != fmus:
                raise CampaignError(f"{self.out}: its {n} runs were flown with other FMUs ({old.get('fmus')}), these are "
                                    f"{fmus}: not resumed (--overwrite starts again)")
            self._remove_temporaries()
            return self.stored()
        self.out.mkdir(parents=True, exist_ok=True)
        self.runs_dir.mkdir(exist_ok=True)
        manifest = {
            "format": FORMAT, "name": campaign.name, "digest": campaign.digest(), "source": campaign.source,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"), "fmus": fmus,
            "runs": len(campaign), "definition": campaign.definition(),
            "columns": [f.name for f in SCHEMA],
        }
        _atomic_write(self.manifest_path, (json.dumps(manifest, indent=2) + "\n").encode())
        return set()

    def discard(self) -> None:
        """Remove the dataset (manifest, rows) and what was derived from it."""
        shutil.rmtree(self.runs_dir, ignore_errors=True)
        for name in ("campaign.json", "engine.json", "report.md", "report.html"):
            (self.out / name).unlink(missing_ok=True)
        shutil.rmtree(self.out / "figures", ignore_errors=True)

    # ------------------------------------------------------------------ rows
    def parts(self) -> list[Path]:
        return sorted(self.runs_dir.glob("part-*.parquet")) if self.runs_dir.is_dir() else []

    def stored(self) -> set[int]:
        """Run indices on disk."""
        out: set[int] = set()
        for part in self.parts():
            out.update(pq.read_table(part, columns=["index"]).column("index").to_pylist())
        return out

    def write(self, table: pa.Table) -> Path:
        """Write one batch's rows atomically; return the file."""
        if table.num_rows == 0:
            raise ValueError("an empty batch")
        if not table.schema.equals(SCHEMA):
            raise ValueError("rows of another schema")
        idx = table.column("index").to_pylist()
        path = self.runs_dir / f"part-{min(idx):06d}-{max(idx):06d}.parquet"
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        pq.write_table(table, tmp)
        _fsync(tmp)
        os.replace(tmp, path)
        _fsync(self.runs_dir)
        return path

    def read(self) -> pa.Table:
        """Every stored row, sorted by index."""
        parts = self.parts()
        if not parts:
            return SCHEMA.empty_table()
        table = pa.concat_tables([pq.read_table(p, schema=SCHEMA) for p in parts])
        return table.sort_by("index")

    def _remove_temporaries(self) -> None:
        for tmp in self.runs_dir.glob(".part-*.tmp"):
            tmp.unlink(missing_ok=True)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    _fsync(tmp)
    os.replace(tmp, path)


def differences(a: pa.Table, b: pa.Table) -> list[str]:
    """Where two row tables differ: schema, row count, or each column that is not the same bit for bit
    (floats compared by their bits, so NaN equals NaN; nulls by position)."""
    if not a.schema.equals(b.schema):
        return ["schema"]
    if a.num_rows != b.num_rows:
        return [f"{a.num_rows} rows != {b.num_rows} rows"]
    out = []
    for name in a.column_names:
        x, y = a.column(name).combine_chunks(), b.column(name).combine_chunks()
        if pa.types.is_floating(x.type):
            same = x.null_count == y.null_count and x.to_numpy(zero_copy_only=False).tobytes() == y.to_numpy(zero_copy_only=False).tobytes()
        else:
            same = x.to_pylist() == y.to_pylist()
        if not same:
            out.append(name)
    return out
