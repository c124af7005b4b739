"""Campaign rows on a Windows worker equal a Linux one's (issue 17 point 2).

Eight runs of the built-in ``quick`` campaign (both laws, both observer settings, noise, all five
communication steps) are flown here by the campaign's own path (:func:`~hoverload.campaign.mission.fly_run_record`
on the native engine, linux64 binaries), every call of the native engine recorded
(:mod:`hoverload.engines.trace`).  ``hoverload-engine replay`` (engine/src/bin) then makes the same
calls through the same engine code twice: built for x86_64-unknown-linux-gnu on the linux64
binaries, and cross-built for x86_64-pc-windows-gnu under wine on the FMUs' win64 DLLs.  Each
replay's call results and records must equal the recorded ones byte for byte, and the row
:func:`~hoverload.campaign.verdicts.run_row` makes of each replay's record must equal the campaign's
row field by field (floats by their bits).

Skipped with a note when wine, MinGW-w64 or the Rust target is missing, unless HOVERLOAD_PLATFORMS=1
(set by .ci/run) requires them.
"""

from __future__ import annotations

import math
import os
import shutil
import struct
import subprocess
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hoverload.campaign.mission import fly_run_record
from hoverload.campaign.schema import BUILTIN_DIR, parse
from hoverload.campaign.worker import fly_local
from hoverload.engines import open_rig
from hoverload.engines.native import extension
from hoverload.engines.trace import Recorder, recording
from hoverload.master import _Rows

ROOT = Path(__file__).resolve().parents[2]
WIN = "x86_64-pc-windows-gnu"
COMBOS = (("lrsmc", "kalman"), ("lrsmc", "off"), ("stsmc", "kalman"), ("stsmc", "off"))
STEPS = (0.001, 0.002, 0.005, 0.01, 0.02)


def _skip(why: str) -> None:
    if os.environ.get("HOVERLOAD_PLATFORMS") == "1":
        pytest.fail(f"HOVERLOAD_PLATFORMS=1 but {why}")
    pytest.skip(why)


def _wine() -> str | None:
    if Path("/usr/lib/wine/wine64").is_file():
        return "/usr/lib/wine/wine64"
    return shutil.which("wine64") or shutil.which("wine")


def _build(target: str | None) -> Path:
    """``hoverload-engine`` built for ``target`` (None: the host)."""
    cmd = ["nice", "cargo", "build", "--quiet", "--release", "-p", "hoverload-engine", "--bin", "hoverload-engine"]
    if target is not None:
        cmd += ["--target", target]
    subprocess.run(cmd, cwd=ROOT, check=True)
    folder = ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / (target or "") / "release"
    return folder / ("hoverload-engine.exe" if target == WIN else "hoverload-engine")


def _runs() -> tuple[Any, list[Any]]:
    """The quick campaign and eight of its runs with noise: each law x observer twice, every step."""
    text = (BUILTIN_DIR / "quick.toml").read_text()
    campaign = parse(text, str(BUILTIN_DIR / "quick.toml"), source="quick")
    specs = [s for s in campaign.runs() if s.values["noise"] > 0.0]
    chosen = []
    for i in range(8):
        (law, observer), step = COMBOS[i % 4], STEPS[i % 5]
        chosen.append(next(s for s in specs if (s.law, s.observer) == (law, observer) and s.values["step"] == step))
    return campaign, chosen


def _replay(exe: Path, trace: Path, out: Path, wine: str | None = None,
            prefix: Path | None = None) -> tuple[str, bytes, str]:
    """Results, records and stderr (the binaries it loaded) of ``exe replay trace``."""
    out.mkdir()
    results, records = out / "results.txt", out / "records.bin"
    cmd = [str(exe), "replay", str(trace), str(results), str(records)]
    env = dict(os.environ)
    if wine is not None:
        cmd.insert(0, wine)
        env.update(WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
        env.pop("DISPLAY", None)
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"{' '.join(cmd)}: {done.returncode}\n{done.stdout}\n{done.stderr}"
    return results.read_text(), records.read_bytes(), done.stderr


def _flip_one_noise_bit(trace: Path, to: Path) -> Path:
    """The trace with bit 30 of one noise sample nz of its last flight flipped, 600 steps before the
    end (inside the last segment's thrust windows): nz moves by about 1e-7 of itself."""
    lines = trace.read_text().splitlines()
    k = max(i for i, line in enumerate(lines) if line.startswith("flight "))
    f = lines[k].split()
    i = 2  # after "flight width": 10 lists of ints (5 ports), 5 columns, then ts, hs, z_ref, nz, nv
    for _ in range(10):
        i += 1 + int(f[i])
    i += 5
    for _ in range(3):
        i += 1 + int(f[i])
    at = i + 1 + int(f[i]) - 600
    f[at] = f"{int(f[at], 16) ^ (1 << 30):016x}"
    lines[k] = " ".join(f)
    to.write_text("\n".join(lines) + "\n")
    return to


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b) or (math.isnan(a) and math.isnan(b))
    return type(a) is type(b) and a == b


def _row_of(spec: Any, records: bytes, flight: dict[str, np.ndarray], width: int) -> dict[str, Any]:
    """The campaign row of one run's replayed rows: the master's record (time and step columns
    from the schedule, :meth:`hoverload.master._Rows.record`), then run_row."""
    from hoverload.campaign.verdicts import run_row

    buf = np.frombuffer(records, dtype="<f8").reshape(-1, width)
    rows = _Rows(buf.shape[0])
    rows.buf[:] = buf
    return run_row(spec, rows.record(flight["ts"], flight["hs"], buf.shape[0]))


def test_quick_campaign_rows_on_win64_under_wine_equal_linux64(controller_fmu: Path, plant_fmu: Path,
                                                                 tmp_path: Path) -> None:
    wine = _wine()
    if wine is None:
        _skip("wine is not installed (Debian packages wine64 wine)")
    if shutil.which("x86_64-w64-mingw32-gcc") is None:
        _skip("MinGW-w64 is not installed (Debian package gcc-mingw-w64-x86-64)")
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout.strip()
    if not (Path(sysroot) / "lib" / "rustlib" / WIN).is_dir():
        _skip(f"the Rust target {WIN} is not installed (rustup target add {WIN})")
    for fmu in (controller_fmu, plant_fmu):
        if not any(n.startswith("binaries/win64/") for n in zipfile.ZipFile(fmu).namelist()):
            _skip(f"{fmu.name} has no win64 binary: run `cargo fmu build` with MinGW-w64 installed")
    linux_exe, win_exe = _build(None), _build(WIN)

    campaign, specs = _runs()
    assert {(s.law, s.observer) for s in specs} == set(COMBOS) and {s.values["step"] for s in specs} == set(STEPS)
    recorder = Recorder(extension())
    rows, sizes = [], []
    with recording(recorder):
        rig = open_rig("native", "fmu", controller_fmu, plant_fmu)
        try:
            for spec in specs:
                before = len(recorder.records)
                row, record = fly_run_record(spec, campaign, rig)
                assert row["status"] == "ok", row
                rows.append(row)
                sizes.append(sum(len(r) for r in recorder.records[before:]))
                # the recorded rows are the record's (its time and step columns filled from the schedule)
                assert record is not None and record.size * len(record.dtype.names) * 8 == sizes[-1]
            trace = tmp_path / "trace.txt"
            recorder.write(trace)
            expected, expected_records = recorder.results_text, recorder.records_bytes
            # the extracted FMUs (linux64 and win64 binaries) stay while the rig is open
            linux = _replay(linux_exe, trace, tmp_path / "linux")
            flipped = _replay(linux_exe, _flip_one_noise_bit(trace, tmp_path / "flipped.txt"), tmp_path / "flipped")
            prefix = Path(tempfile.mkdtemp(prefix="hoverload-wine-rows-"))
            try:
                win = _replay(win_exe, trace, tmp_path / "win", wine, prefix)
            finally:
                subprocess.run([shutil.which("wineserver") or "/usr/lib/wine/wineserver64", "-k"],
                               env={**os.environ, "WINEPREFIX": str(prefix)}, check=False)
                shutil.rmtree(prefix, ignore_errors=True)
        finally:
            rig.close()
    assert len(recorder.flights) == len(specs)
    # the recorder is transparent: the campaign's rows without it (fly_local, one reused rig) are the same
    plain = {r["index"]: r for r in fly_local(campaign, specs, controller_fmu, plant_fmu, engine="native").to_pylist()}
    for row in rows:
        again = plain[row["index"]]
        assert [k for k in row if not _same(row[k], again[k])] == [], row["index"]
    width = sizes[0] // 8 // (len(recorder.flights[0]["hs"]))
    assert "binaries/linux64/AltitudeController.so" in linux[2] and "binaries/linux64/QuadrotorPlant.so" in linux[2]
    assert "binaries\\win64\\AltitudeController.dll" in win[2] and "binaries\\win64\\QuadrotorPlant.dll" in win[2], win[2]
    # the comparisons see one bit: one noise sample of the last run moved in its 23rd bit flies other rows
    assert flipped[0] == expected and flipped[1] != expected_records
    last = _row_of(specs[-1], flipped[1][len(flipped[1]) - sizes[-1]:], recorder.flights[-1], width)
    moved = [k for k in rows[-1] if not _same(rows[-1][k], last[k])]
    assert moved, "a moved noise sample moved no field of the row"
    for name, (results, records, _) in {"linux64": linux, "win64 (wine)": win}.items():
        assert results == expected, f"{name}: a call returned another result than in the campaign's run"
        assert records == expected_records, f"{name}: the records differ from the campaign's run"
        at = 0
        for spec, row, size, flight in zip(specs, rows, sizes, recorder.flights):
            replayed = _row_of(spec, records[at : at + size], flight, width)
            at += size
            assert replayed.keys() == row.keys()
            differ = [k for k in row if not _same(row[k], replayed[k])]
            assert not differ, f"{name}, run {spec.index}: {[(k, row[k], replayed[k]) for k in differ]}"
