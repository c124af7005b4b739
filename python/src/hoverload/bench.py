"""How much the harness costs per step beyond fmpy's own calls (``python -m hoverload bench``).

Measured in one process, interleaved round after round so that load from other processes hits
both alike:

- **fmpy's call floor**: per communication step, exactly the FMI calls :func:`hoverload.master.fly`
  makes per step, through the same ctypes functions fmpy loaded, with the same array sizes and the
  same status checks, on two instances of a *trivial* FMU (the Probe of this project's FMI layer,
  which only copies its input): controller ``fmi2SetReal`` (7 values), ``fmi2DoStep``,
  ``fmi2GetReal`` (5), ``fmi2GetBoolean`` (1); plant ``fmi2SetReal`` (1), ``fmi2DoStep``,
  ``fmi2GetReal`` (7). Nothing else: no record, no models worth the name.
- **the closed loop**: scenario S2 at 1 ms through :func:`~hoverload.master.fly` with both real
  FMUs (``AltitudeController`` against ``QuadrotorPlant``), timed as :attr:`Run.wall_time` (the
  stepping loop only, as the master reports it).

The ratio closed loop / floor is what the harness and the two models add to the unavoidable cost
of calling an FMU from Python seven times a step.

The native engine (:mod:`hoverload.engines.native`) is measured in the same rounds, when its
extension is installed:

- **the native floor**: the two real FMUs' own tick costs: a tight Rust loop
  (``hoverload_engine.Flight.floor``) making the same seven C calls per step through the same function
  pointers on the same instances, the controller's z and vz fed from the plant and the plant's thrust
  from the controller, nothing else (no row, record, noise, chunks, Python);
- **the native closed loop**: S2 at 1 ms through :func:`~hoverload.master.fly` with
  ``engine="native"``, timed as the fmpy closed loop.

Native closed loop / native floor is what the native master adds to the FMUs' own work (target
<= 1.5x); fmpy closed loop / native closed loop is the speed-up of the engine. The Probe FMU is packaged by
``cargo fmu probe-fmu`` (``target/fmu/test/Probe.fmu``, not shipped); the benchmark runs that
command unless ``--probe-fmu`` names an archive. See BENCHMARKS.md.
"""

from __future__ import annotations

import ctypes
import os
import platform
import statistics
import subprocess
import time
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Sequence

from .fmi import FMUInstance
from .master import CONTROLLER_INPUTS, CONTROLLER_REAL_OUTPUTS, PLANT_OUTPUTS, fixed_grid, fly
from .scenarios import S2

__all__ = ["PROBE_FMU", "BenchResult", "build_probe_fmu", "call_floor", "closed_loop", "native_floor", "run_bench",
           "format_result", "PEERS"]

PEERS = (("OSP libcosim", "18-25 us"), ("OMSimulator 3.0 (with its result file)", "~37 us"))
"""Per-step wall time of the same S2 closed loop at 1 ms in the engines a user would pick instead,
measured on this machine (issue 19); not re-measured by this bench."""
NATIVE_OVER_FLOOR_MAX = 1.5
"""Largest native closed loop / native floor (issue 19)."""

REPO_ROOT = Path(__file__).resolve().parents[3]
PROBE_FMU = REPO_ROOT / "target" / "fmu" / "test" / "Probe.fmu"
"""Where ``cargo fmu probe-fmu`` writes the trivial FMU."""

CALLS_PER_STEP = 7
"""FMI calls the master makes per step (4 on the controller, 3 on the plant)."""


@dataclass(frozen=True)
class Timing:
    """Seconds per step: CPU time of the measuring thread, and wall-clock time."""

    cpu: float
    wall: float


def build_probe_fmu(root: Path = REPO_ROOT) -> Path:
    """Run ``cargo fmu probe-fmu`` (builds ``target/release/libProbe.so`` and packages it)."""
    cargo = os.environ.get("CARGO", "cargo")
    try:
        subprocess.run([cargo, "fmu", "probe-fmu"], cwd=root, check=True, stdout=subprocess.DEVNULL)
    except (OSError, subprocess.CalledProcessError) as exc:
        raise RuntimeError(f"`cargo fmu probe-fmu` failed ({exc}); pass --probe-fmu PATH to use a built Probe.fmu") from exc
    return root / "target" / "fmu" / "test" / "Probe.fmu"


def call_floor(probe_fmu: str | PathLike[str], n: int, step: float = 1e-3) -> float:
    """Seconds per step of the master's per-step FMI calls on two Probe instances (see the module docstring)."""
    ts = fixed_grid(n * step, step)
    hs = [step] * n
    with FMUInstance(probe_fmu, "bench-controller") as ctrl, FMUInstance(probe_fmu, "bench-plant") as pl:
        for inst in (ctrl, pl):
            inst.instantiate(0.0, ts[-1])
            inst.exit_initialization()
        u, y, flag = (ctrl.variables[name].valueReference for name in ("u", "y", "flag"))
        # The master's arrays, with the same lengths: every input is the Probe's u, every output
        # alternates y and u (both Real), the Boolean is its flag.
        cvr_in = (ctypes.c_uint * len(CONTROLLER_INPUTS))(*[u] * len(CONTROLLER_INPUTS))
        ctrl_in = (ctypes.c_double * len(CONTROLLER_INPUTS))()
        cvr_out = (ctypes.c_uint * len(CONTROLLER_REAL_OUTPUTS))(*[(y, u)[i % 2] for i in range(len(CONTROLLER_REAL_OUTPUTS))])
        ctrl_out = (ctypes.c_double * len(CONTROLLER_REAL_OUTPUTS))()
        cvr_sat = (ctypes.c_uint * 1)(flag)
        sat = (ctypes.c_int * 1)()
        thrust_vr = (ctypes.c_uint * 1)(u)
        thrust = (ctypes.c_double * 1)()
        out_vr = (ctypes.c_uint * len(PLANT_OUTPUTS))(*[(y, u)[i % 2] for i in range(len(PLANT_OUTPUTS))])
        out = (ctypes.c_double * len(PLANT_OUTPUTS))()
        cc, pc = ctrl.fmu.component, pl.fmu.component
        c_set, c_step = ctrl.raw("fmi2SetReal"), ctrl.raw("fmi2DoStep")
        c_get, c_getb = ctrl.raw("fmi2GetReal"), ctrl.raw("fmi2GetBoolean")
        p_set, p_step, p_get = pl.raw("fmi2SetReal"), pl.raw("fmi2DoStep"), pl.raw("fmi2GetReal")
        c0, t0 = time.thread_time(), time.perf_counter()
        for k in range(n):
            tc = ts[k]
            h = hs[k]
            if (status := c_set(cc, cvr_in, 7, ctrl_in)) > 1:
                raise ctrl.error("fmi2SetReal", status, f"floor step {k}")
            if (status := c_step(cc, tc, h, 1)) > 1:
                raise ctrl.error("fmi2DoStep", status, f"floor step {k}")
            if (status := c_get(cc, cvr_out, 5, ctrl_out)) > 1:
                raise ctrl.error("fmi2GetReal", status, f"floor step {k}")
            if (status := c_getb(cc, cvr_sat, 1, sat)) > 1:
                raise ctrl.error("fmi2GetBoolean", status, f"floor step {k}")
            if (status := p_set(pc, thrust_vr, 1, thrust)) > 1:
                raise pl.error("fmi2SetReal", status, f"floor step {k}")
            if (status := p_step(pc, tc, h, 1)) > 1:
                raise pl.error("fmi2DoStep", status, f"floor step {k}")
            if (status := p_get(pc, out_vr, 7, out)) > 1:
                raise pl.error("fmi2GetReal", status, f"floor step {k}")
        return Timing((time.thread_time() - c0) / n, (time.perf_counter() - t0) / n)


def closed_loop(
    controller_fmu: str | PathLike[str] | None = None,
    plant_fmu: str | PathLike[str] | None = None,
    duration: float | None = None,
    step: float = 1e-3,
    chunk: int = 500,
    engine: str = "fmpy",
) -> tuple[Timing, int]:
    """Per-step time of S2 (LR-SMC) through :func:`fly` with both FMUs, and the step count.

    Timed between the first and the last progress callback of the master (called every ``chunk``
    steps from inside its loop), so that only stepping is measured, as in :attr:`Run.wall_time`.
    """
    marks: list[tuple[float, float, int]] = []

    def mark(done: int, total: int) -> None:
        marks.append((time.thread_time(), time.perf_counter(), done))

    kwargs = {} if controller_fmu is None else {"controller_fmu": controller_fmu}
    run = fly(S2, "lrsmc", step=step, duration=duration, plant="fmu", plant_fmu=plant_fmu,  # type: ignore[arg-type]
              progress=mark, progress_every=chunk, engine=engine, **kwargs)
    (c0, t0, k0), (c1, t1, k1) = marks[0], marks[-1]
    if k1 <= k0:
        raise ValueError(f"the run is too short to time: {run.record.size} steps, chunk {chunk}")
    return Timing((c1 - c0) / (k1 - k0), (t1 - t0) / (k1 - k0)), int(run.record.size)


def native_floor(controller_fmu: str | PathLike[str] | None, plant_fmu: str | PathLike[str] | None,
                 duration: float | None = None, step: float = 1e-3) -> Timing:
    """Per-step time of the native floor (see the module docstring) over S2's steps, after S2's
    initialisation of both FMUs by the native engine."""
    from .engines.native import NativeRig
    from .master import _plan, _Rows

    plan = _plan(S2, "lrsmc", step, None, duration, None, None, None)
    with NativeRig("fmu", controller_fmu, plant_fmu) as rig:
        rig.start(_Rows(plan.n), plan)
        c0, t0 = time.thread_time(), time.perf_counter()
        rig.floor(0.0, step, plan.n)
        return Timing((time.thread_time() - c0) / plan.n, (time.perf_counter() - t0) / plan.n)


def _native_available() -> bool:
    from .engines.native import NativeEngineMissing, extension

    try:
        extension()
    except NativeEngineMissing:
        return False
    return True


@dataclass
class BenchResult:
    """Per-round seconds per step of both measurements (same rounds, interleaved): CPU time of
    this thread (what the work costs; time spent preempted by other processes excluded) and
    wall-clock time."""

    steps: int
    floor: list[Timing]
    loop: list[Timing]
    native_floor: list[Timing] = field(default_factory=list)
    native_loop: list[Timing] = field(default_factory=list)
    """Empty when the native engine is not installed."""

    @property
    def ratios(self) -> list[float]:
        """Closed loop / floor per round, CPU time."""
        return [a.cpu / b.cpu for a, b in zip(self.loop, self.floor)]

    @property
    def wall_ratios(self) -> list[float]:
        return [a.wall / b.wall for a, b in zip(self.loop, self.floor)]


def run_bench(
    rounds: int = 11,
    duration: float | None = None,
    probe_fmu: str | PathLike[str] | None = None,
    controller_fmu: str | PathLike[str] | None = None,
    plant_fmu: str | PathLike[str] | None = None,
) -> BenchResult:
    """``rounds`` x (closed loop, floor; native closed loop, native floor), interleaved, after a
    warm-up of each; ``duration`` (default all of S2, 60 s) is flown per round, and the floors make
    as many steps."""
    probe = Path(probe_fmu) if probe_fmu is not None else build_probe_fmu()
    native = _native_available()
    closed_loop(controller_fmu, plant_fmu, duration=1.0)  # warm-up (imports, caches)
    call_floor(probe, 1000)
    if native:
        closed_loop(controller_fmu, plant_fmu, duration=1.0, engine="native")
        native_floor(controller_fmu, plant_fmu, duration=1.0)
    r = BenchResult(steps=0, floor=[], loop=[])
    for _ in range(rounds):
        per_step, r.steps = closed_loop(controller_fmu, plant_fmu, duration=duration)
        r.loop.append(per_step)
        r.floor.append(call_floor(probe, r.steps))
        if native:
            r.native_loop.append(closed_loop(controller_fmu, plant_fmu, duration=duration, engine="native")[0])
            r.native_floor.append(native_floor(controller_fmu, plant_fmu, duration=duration))
    return r


def _machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ""
    if hasattr(os, "getloadavg"):
        load = ", load average %.2f %.2f %.2f" % os.getloadavg()
    return f"{model}, {os.cpu_count()} CPUs{load}; Python {platform.python_version()}"


def format_result(r: BenchResult) -> str:
    """The result as a small text table (medians over the rounds, min-max in brackets)."""

    def us(xs: Sequence[float]) -> str:
        return f"{statistics.median(xs) * 1e6:6.2f} us  [{min(xs) * 1e6:.2f}-{max(xs) * 1e6:.2f}]"

    def ratio(xs: Sequence[float]) -> str:
        return f"{statistics.median(xs):.3f}x  [{min(xs):.3f}-{max(xs):.3f}]"

    floor_cpu = [t.cpu for t in r.floor]
    loop_cpu = [t.cpu for t in r.loop]
    verdict = "met" if statistics.median(r.ratios) <= 1.3 else "MISSED"
    lines = [
        f"hoverload bench: {len(r.floor)} rounds, each S2 at 1 ms ({r.steps} steps) and the floor over as many steps",
        f"  machine: {_machine()}",
        "  per step (median over rounds [min-max])      CPU time                    wall clock",
        f"  fmpy call floor (7 calls, Probe FMU)       {us(floor_cpu)}   {us([t.wall for t in r.floor])}",
        f"  closed loop S2 through the harness         {us(loop_cpu)}   {us([t.wall for t in r.loop])}",
        f"  closed loop / floor (per round)            {ratio(r.ratios)}   {ratio(r.wall_ratios)}",
        f"  fastest round / fastest round              {min(loop_cpu) / min(floor_cpu):.3f}x"
        f"                     {min(t.wall for t in r.loop) / min(t.wall for t in r.floor):.3f}x",
        f"  target closed loop / floor <= 1.3x (CPU time): {verdict};"
        f" floor per FMI call {statistics.median(floor_cpu) / CALLS_PER_STEP * 1e9:.0f} ns",
    ]
    if not r.native_loop:
        lines.append("  native engine: not installed (`cargo fmu build` builds it); not measured")
        return "\n".join(lines)
    n_cpu = [t.cpu for t in r.native_loop]
    nf_cpu = [t.cpu for t in r.native_floor]
    over = [a / b for a, b in zip(n_cpu, nf_cpu)]
    speedup = [a.cpu / b.cpu for a, b in zip(r.loop, r.native_loop)]
    lines += [
        f"  native floor (the two FMUs' own calls)     {us(nf_cpu)}   {us([t.wall for t in r.native_floor])}",
        f"  closed loop S2, native engine              {us(n_cpu)}   {us([t.wall for t in r.native_loop])}",
        f"  native closed loop / native floor          {ratio(over)}   "
        f"{ratio([a.wall / b.wall for a, b in zip(r.native_loop, r.native_floor)])}",
        f"  fmpy closed loop / native closed loop      {ratio(speedup)}   "
        f"{ratio([a.wall / b.wall for a, b in zip(r.loop, r.native_loop)])}",
        f"  target native closed loop / native floor <= {NATIVE_OVER_FLOOR_MAX}x (CPU time): "
        f"{'met' if statistics.median(over) <= NATIVE_OVER_FLOOR_MAX else 'MISSED'}",
        "  peers, the same S2 loop at 1 ms (issue 19, not measured here): "
        + "; ".join(f"{name} {fig} per step" for name, fig in PEERS),
    ]
    return "\n".join(lines)
