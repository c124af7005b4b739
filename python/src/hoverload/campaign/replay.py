"""``python -m hoverload replay DIR RUN``: re-fly one stored run alone and check its row bit for bit.

The campaign is rebuilt from the dataset's manifest (so the file it came from may have changed
since), the FMUs must be the ones the campaign flew (SHA-256 checked), and the run is flown on fresh
instances with its own seed.  Written to ``DIR/replay/``: ``run-<RUN>.csv`` (the record, read back by
``fmpy.util.read_csv``), ``run-<RUN>.json`` (the run's factors, FMU parameters, new and stored row,
the comparison) and ``run-<RUN>.png`` (altitude, error, thrust against its limit, m_hat against the
true mass).  The comparison is exact: every column equal, floats by their bits (NaN equal to NaN).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..engines import open_rig
from ..master import write_csv
from ..report.plotting import pyplot
from .design import Campaign
from .mission import PICKUP, RELEASE, Z_REF, fly_run_record, mission_scenario
from .schema import CampaignError
from .store import Store
from .verdicts import PEAK_PICKUP_MAX, PEAK_RELEASE_MAX
from .worker import FMUPayload

__all__ = ["ReplayResult", "replay", "compare_rows"]


@dataclass
class ReplayResult:
    index: int
    row: dict[str, Any]
    stored: dict[str, Any]
    differences: list[str]
    files: list[Path]

    @property
    def identical(self) -> bool:
        return not self.differences


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b) or (math.isnan(a) and math.isnan(b))
    return bool(a == b) and type(a) is type(b)


def compare_rows(new: dict[str, Any], stored: dict[str, Any]) -> list[str]:
    """Every column that differs, as ``name: new != stored``."""
    return [f"{k}: {new.get(k)!r} != {stored[k]!r}" for k in stored if not _same(new.get(k), stored[k])]


def replay(out: str | Path, index: int, controller_fmu: Path, plant_fmu: Path, figure: bool = True,
           engine: str = "native") -> ReplayResult:
    """Re-fly run ``index`` of the campaign in ``out``; see the module docstring."""
    out = Path(out)
    store = Store(out)
    manifest = store.manifest()
    if manifest is None:
        raise CampaignError(f"{out}: no campaign dataset here (no campaign.json)")
    campaign = Campaign.from_definition(manifest["definition"], manifest.get("source", ""))
    for role, path in (("controller", controller_fmu), ("plant", plant_fmu)):
        if not Path(path).is_file():
            raise CampaignError(f"{role} FMU not found at {path}")
        sha = FMUPayload.from_file(path).sha256
        if sha != manifest["fmus"][role]:
            raise CampaignError(f"{path} (SHA-256 {sha[:12]}) is not the {role} FMU campaign {campaign.name} flew "
                                f"({manifest['fmus'][role][:12]}): a replay would not be the same run")
    table = store.read()
    hits = [r for r in table.to_pylist() if r["index"] == index]
    if not hits:
        raise CampaignError(f"{out}: run {index} is not stored (runs 0-{len(campaign) - 1}; {table.num_rows} stored)")
    spec = campaign.runs()[index]
    with open_rig(engine, "fmu", controller_fmu, plant_fmu) as rig:
        row, record = fly_run_record(spec, campaign, rig)
    differences = compare_rows(row, hits[0])
    folder = out / "replay"
    folder.mkdir(exist_ok=True)
    stem = folder / f"run-{index}"
    files = []
    if record is not None and record.size:
        write_csv(stem.with_suffix(".csv"), record)
        files.append(stem.with_suffix(".csv"))
        if figure:
            _figure(record, row, stem.with_suffix(".png"))
            files.append(stem.with_suffix(".png"))
    sc = mission_scenario(spec, campaign)
    meta = {"campaign": campaign.name, "run": index, "law": spec.law, "observer": spec.observer, "group": spec.group,
            "point": spec.point,
            "factors": dict(spec.values), "noise_seed": spec.seed, "controller_parameters": dict(sc.controller),
            "plant_parameters": dict(sc.plant), "row": row, "stored_row": hits[0], "identical": not differences,
            "differences": differences}
    stem.with_suffix(".json").write_text(json.dumps(meta, indent=2, default=str) + "\n", encoding="utf-8")
    files.append(stem.with_suffix(".json"))
    return ReplayResult(index, row, hits[0], differences, files)


def _figure(record: np.ndarray, row: dict[str, Any], path: Path) -> None:
    plt = pyplot()
    t = record["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True, layout="constrained")
    axes[0].plot(t, record["z"], label="z")
    axes[0].plot(t, record["z_ref"], "k--", lw=0.8, label="z_ref")
    axes[0].set_ylabel("altitude [m]")
    e = record["z"] - record["z_ref"]
    axes[1].plot(t, e, lw=0.8, label="e (true altitude)")
    for lim in (PEAK_PICKUP_MAX, PEAK_RELEASE_MAX):
        axes[1].axhline(lim, color="r", lw=0.6, ls=":")
        axes[1].axhline(-lim, color="r", lw=0.6, ls=":")
    axes[1].set_ylabel("e = z - z_ref [m]")
    axes[2].plot(t, record["thrust"], lw=0.8, label="thrust command")
    axes[2].axhline(row["thrust_limit"], color="r", lw=0.8, ls="--", label="limit")
    axes[2].set_ylabel("thrust [N]")
    axes[3].plot(t, record["mass"], "k", lw=1.0, label="true mass")
    if row["law"] == "lrsmc":
        axes[3].plot(t, record["m_hat"], lw=0.8, label="m_hat")
    axes[3].set_ylabel("mass [kg]")
    axes[3].set_xlabel("t [s]")
    for ax in axes:
        for te in (PICKUP, RELEASE):
            ax.axvline(te, color="0.6", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    if e.size and float(np.nanmax(np.abs(e))) > 1.0:  # the climb's 5 m error would hide the events
        axes[1].set_ylim(-1.0, 1.0)
    verdict = ", ".join(f"{k} {'yes' if row[k] else 'no' if row[k] is not None else 'n/a'}"
                        for k in ("altitude_holds", "mass_holds", "thrust_smooth", "holds"))
    fig.suptitle(f"run {row['index']} ({row['law']}, observer {row['observer']}, {row['group']}): status {row['status']}; {verdict}; z_ref {Z_REF:g} m")
    fig.savefig(path, dpi=80)
    plt.close(fig)
