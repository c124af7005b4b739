"""The native engine (engine/, hoverload.engines.native) against the fmpy engine: the same records,
errors, logs and campaign rows, bit for bit (issue 19, points 1 and 2).

Every comparison flies the same plan with both engines in this process; the reference is the fmpy
engine, so a native engine that adds, drops or reorders one floating-point operation (noise,
reference, a call) differs here in the last bit.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from hoverload.campaign.mission import diverged
from hoverload.engines import open_rig
from hoverload.master import FMIError, RunStopped, SimulationError, fly
from hoverload.scenarios import S1A, S2, SCENARIOS

ENGINES = ("fmpy", "native")


def _fmus(version: int, controller_fmu: Path, plant_fmu: Path) -> tuple[Path, Path]:
    if version == 2:
        return controller_fmu, plant_fmu
    folder = controller_fmu.parent / "fmi3"
    return folder / controller_fmu.name, folder / plant_fmu.name


def _both(*args, version: int = 2, controller_fmu: Path, plant_fmu: Path, **kwargs):  # type: ignore[no-untyped-def]
    """The run (or the exception) of each engine."""
    ctrl, plant = _fmus(version, controller_fmu, plant_fmu)
    out = {}
    for engine in ENGINES:
        try:
            out[engine] = fly(*args, plant="fmu", controller_fmu=ctrl, plant_fmu=plant, engine=engine, **kwargs)
        except SimulationError as exc:
            out[engine] = exc
    return out["fmpy"], out["native"]


def _same_record(a: np.ndarray, b: np.ndarray) -> None:
    assert a.dtype == b.dtype and a.size == b.size
    if a.tobytes() != b.tobytes():
        bad = [n for n in a.dtype.names or () if a[n].tobytes() != b[n].tobytes()]
        k = int(np.flatnonzero(a[bad[0]] != b[bad[0]])[0])
        pytest.fail(f"columns {bad} differ, first at row {k}: {a[bad[0]][k]!r} (fmpy) vs {b[bad[0]][k]!r} (native)")


CASES = [(sid, step, "lrsmc") for sid in SCENARIOS for step in (1e-3, 1e-2)] + [("S2", 1e-3, "stsmc"), ("E1", 1e-2, "stsmc")]


@pytest.mark.parametrize(("sid", "step", "law"), CASES, ids=[f"{s}-{h * 1e3:g}ms-{law}" for s, h, law in CASES])
def test_every_scenario_flies_the_same_record_on_both_engines(sid: str, step: float, law: str, controller_fmu: Path,
                                                              plant_fmu: Path) -> None:
    sc = SCENARIOS[sid]
    ref, native = _both(sc, law, step=step, controller_fmu=controller_fmu, plant_fmu=plant_fmu)
    assert ref.record.size == round(sc.duration / step) and native.engine == "native" and ref.engine == "fmpy"
    _same_record(ref.record, native.record)
    assert native.fmu_log == ref.fmu_log
    assert (native.controller_guid, native.plant_description) == (ref.controller_guid, ref.plant_description)


def test_companions_and_fmi3_fly_the_same_records(controller_fmu: Path, plant_fmu: Path) -> None:
    for sc in SCENARIOS.values():
        for comp in sc.companions:
            ref, native = _both(sc, comp.laws[0], step=1e-2, controller_parameters=comp.controller,
                                companion=comp.name, controller_fmu=controller_fmu, plant_fmu=plant_fmu)
            _same_record(ref.record, native.record)
    for sid in ("S2", "E1"):
        ref, native = _both(SCENARIOS[sid], "lrsmc", step=1e-3, version=3, controller_fmu=controller_fmu,
                            plant_fmu=plant_fmu)
        _same_record(ref.record, native.record)
        two, _ = _both(SCENARIOS[sid], "lrsmc", step=1e-3, controller_fmu=controller_fmu, plant_fmu=plant_fmu)
        _same_record(two.record, native.record)  # FMI 3.0 natively = FMI 2.0 through fmpy


def _same_failure(a: BaseException, b: BaseException) -> None:
    assert type(a) is type(b)
    assert str(a) == str(b)
    _same_record(a.record, b.record)  # type: ignore[attr-defined]
    assert a.time == b.time  # type: ignore[attr-defined]
    if isinstance(a, FMIError):
        assert (a.call, a.status, a.where, a.log, a.detail) == (b.call, b.status, b.where, b.log, b.detail)  # type: ignore[attr-defined]


@pytest.mark.parametrize("version", [2, 3])
def test_an_fmu_error_is_the_same_error_on_both_engines(version: int, controller_fmu: Path, plant_fmu: Path) -> None:
    # thrust_min above thrust_max: the controller answers Error at exit initialization, with a log line
    ref, native = _both(S2, "lrsmc", step=1e-2, duration=1.0, controller_parameters={"thrust_min": 1000.0, "thrust_max": 100.0},
                        version=version, controller_fmu=controller_fmu, plant_fmu=plant_fmu)
    assert isinstance(ref, FMIError) and ref.status == 3 and ref.log and "thrust_min" in str(ref)
    _same_failure(ref, native)
    # a communication step the plant cannot integrate: Discard from its DoStep at step 2, rows 0-1 kept
    grid = [0.0, 0.01, 0.02, 0.02 + 1e7 * 1e-3 + 1.0]
    ref, native = _both(S2, "lrsmc", grid=grid, version=version, controller_fmu=controller_fmu, plant_fmu=plant_fmu)
    assert isinstance(ref, FMIError) and ref.status == 2 and "step 2 of 3" in ref.where and ref.record.size == 2  # type: ignore[attr-defined]
    _same_failure(ref, native)
    # an unknown parameter is refused by name, before any step
    for engine in ENGINES:
        with pytest.raises(Exception, match="has no parameter\\(s\\) no_such"):
            fly(S2, "lrsmc", step=1e-2, duration=1.0, plant="fmu", engine=engine, controller_fmu=controller_fmu,
                plant_fmu=plant_fmu, controller_parameters={"no_such": 1.0})


def test_a_diverging_run_stops_alike_and_a_reused_rig_flies_on(controller_fmu: Path, plant_fmu: Path) -> None:
    """The campaign's divergence watch stops both at the same row; a rig reused after a failed and a stopped
    run (through fmi2Reset, as a campaign worker does) flies the same record as fresh instances."""
    kwargs = dict(step=1e-3, duration=10.0, plant_parameters={"d_bias": 200.0}, progress_every=500, watch=diverged)
    ref, native = _both(S2, "lrsmc", controller_fmu=controller_fmu, plant_fmu=plant_fmu, **kwargs)
    assert isinstance(ref, RunStopped) and "diverged: |z| = " in str(ref)
    _same_failure(ref, native)
    fresh = fly(SCENARIOS["E1"], "stsmc", step=1e-2, plant="fmu", controller_fmu=controller_fmu, plant_fmu=plant_fmu)
    with open_rig("native", "fmu", controller_fmu, plant_fmu) as rig:
        with pytest.raises(RunStopped):
            fly(S2, "lrsmc", rig=rig, **kwargs)
        with pytest.raises(FMIError):
            fly(S1A, "lrsmc", step=1e-2, duration=1.0, rig=rig, controller_parameters={"thrust_min": 1000.0, "thrust_max": 100.0})
        again = fly(SCENARIOS["E1"], "stsmc", step=1e-2, rig=rig)
    _same_record(fresh.record, again.record)


def test_a_watch_with_bounds_is_called_only_for_suspect_chunks_and_stops_where_it_would(controller_fmu: Path,
                                                                                        plant_fmu: Path) -> None:
    """The campaign's watch declares its bounds: the native engine then calls it only for a chunk with a
    row it flags in Rust, and stops at the same row, with the same message and record, as the same watch
    without bounds (called after every chunk) and as the fmpy engine (step 15 of 20 s flies into |z| > 100)."""
    calls: dict[str, int] = {"plain": 0, "bounded": 0}

    def plain(rows: np.ndarray) -> str | None:
        calls["plain"] += 1
        return diverged(rows)

    class Bounded:
        bounds = diverged.bounds

        def __call__(self, rows: np.ndarray) -> str | None:
            calls["bounded"] += 1
            return diverged(rows)

    kwargs = dict(step=1e-3, duration=20.0, plant_parameters={"d_bias": 200.0}, progress_every=500)
    stopped = {}
    for name, watch in (("plain", plain), ("bounded", Bounded())):
        with pytest.raises(RunStopped) as info:
            fly(S2, "lrsmc", plant="fmu", controller_fmu=controller_fmu, plant_fmu=plant_fmu, engine="native",
                watch=watch, **kwargs)
        stopped[name] = info.value
    _same_failure(stopped["plain"], stopped["bounded"])
    chunks = stopped["plain"].record.size // 500  # type: ignore[attr-defined]
    assert chunks > 2 and stopped["plain"].record.size % 500 == 0  # type: ignore[attr-defined]
    assert calls == {"plain": chunks, "bounded": 1}
    ref = _both(S2, "lrsmc", controller_fmu=controller_fmu, plant_fmu=plant_fmu, watch=diverged, **kwargs)[0]
    _same_failure(ref, stopped["bounded"])


def test_the_native_engine_refuses_the_python_plant_and_says_how_to_build_it(monkeypatch: pytest.MonkeyPatch,
                                                                             controller_fmu: Path) -> None:
    with pytest.raises(ValueError, match="the pure-Python plant .* is flown by the fmpy engine"):
        fly(S2, "lrsmc", step=1e-2, duration=1.0, plant="python", engine="native", controller_fmu=controller_fmu)
    with pytest.raises(ValueError, match="unknown engine 'jit'"):
        fly(S2, "lrsmc", step=1e-2, duration=1.0, plant="fmu", engine="jit", controller_fmu=controller_fmu)
    from hoverload.engines.native import NativeEngineMissing

    monkeypatch.setitem(sys.modules, "hoverload_engine", None)  # import fails as if never built
    with pytest.raises(NativeEngineMissing, match="run `cargo fmu build`"):
        fly(S2, "lrsmc", step=1e-2, duration=1.0, plant="fmu", engine="native", controller_fmu=controller_fmu)


def test_run_takes_the_engine(controller_fmu: Path, plant_fmu: Path, tmp_path: Path,
                              capsys: pytest.CaptureFixture[str]) -> None:
    from hoverload.__main__ import main

    fmus = ["--fmu", str(controller_fmu), "--plant-fmu", str(plant_fmu), "--quiet", "--out", str(tmp_path)]
    assert main(["run", "S2", "--duration", "1", "--plant", "fmu", "--engine", "native", *fmus]) == 0
    assert "engine native" in capsys.readouterr().out
    assert main(["run", "S2", "--duration", "1", "--plant", "python", "--engine", "native", *fmus]) == 2
    assert "use --engine fmpy" in capsys.readouterr().err


def test_the_whole_quick_campaign_has_the_same_rows_on_both_engines(controller_fmu: Path, plant_fmu: Path,
                                                                    tmp_path: Path) -> None:
    """Every run of `quick` (ok, failed and diverged alike): the native engine on 2 Dask workers, as
    ``campaign`` flies it by default, against the fmpy engine's plain loop in this process."""
    from hoverload.campaign.runner import run_campaign
    from hoverload.campaign.schema import load
    from hoverload.campaign.store import Store, differences
    from hoverload.campaign.worker import fly_local

    quick = load("quick")
    result = run_campaign(quick, tmp_path / "quick", controller_fmu=controller_fmu, plant_fmu=plant_fmu, workers=2,
                          progress=False, report=False)
    assert result.errors == [] and result.stored == len(quick)
    reference = fly_local(quick, quick.runs(), controller_fmu, plant_fmu, engine="fmpy")
    assert differences(Store(tmp_path / "quick").read(), reference) == []
