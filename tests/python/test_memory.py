"""Memory behaviour of the FMU binaries (issue 4, item 5).

(a) The whole life cycle of each FMU, driven by a plain C importer (``tests/c/fmi_lifecycle.c``,
    built here with gcc) under valgrind memcheck: instantiate (and its error paths), set up,
    initialize, parameters, 1000 steps, get/set/serialize/deserialize FMU states (and a corrupted
    state), an unknown value reference, reset, rerun, terminate, free, dlclose; for the Probe FMU
    also its panic path (a panic in fmi2DoStep becomes fmi2Fatal). Memcheck must report 0 errors
    and 0 bytes definitely lost.

(b) 10,000 load/instantiate/step/free/unload cycles through fmpy per FMU. fmpy's ``FMU2Slave``
    dlopens the library in its constructor and ``freeInstance`` calls fmi2FreeInstance and then
    dlclose, so each cycle really loads and unloads the binary (checked: it is no longer mapped
    after the cycle). The resident set size (/proc/self/statm) at cycle 10,000 must be within 5 %
    of the one at cycle 1,000. The cycles run in a fresh interpreter (this file, run as a
    script) with a controlled environment, so pytest's own memory does not blur the figure.

(c) The same for the FMI 3.0 FMUs (``target/fmu/fmi3/``): the life cycle of each under valgrind by the
    FMI 3.0 driver ``tests/c/fmi3_lifecycle.c`` (also the independent variable ``time``, the output
    arguments of ``fmi3DoStep``, and the refusals of Model Exchange, Scheduled Execution, Event Mode
    and Configuration Mode), the FMI 3.0 Probe's panic path, and 10,000 load/instantiate/step/free/
    unload cycles through fmpy's ``FMU3Slave``.

Nothing here is skipped: a missing FMU, gcc or valgrind fails the test with what to install.
"""

from __future__ import annotations

import gc
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = REPO_ROOT / "target" / "fmu"
PROBE_LIB = REPO_ROOT / "target" / "release" / "libProbe.so"
DRIVER_SRC = REPO_ROOT / "tests" / "c" / "fmi_lifecycle.c"
FMI3_FMU_DIR = FMU_DIR / "fmi3"
FMI3_PROBE_LIB = REPO_ROOT / "target" / "release" / "libProbe_fmi3.so"
FMI3_DRIVER_SRC = REPO_ROOT / "tests" / "c" / "fmi3_lifecycle.c"

CYCLES = 10_000
RSS_TOLERANCE = 0.05

# The Probe's table (src/models/probe.rs; the Probe ships no modelDescription.xml).
PROBE_VR = {"u": 0, "y": 1, "n": 2, "steps": 3, "flag": 4, "label": 5, "panic_at_step": 6}


def probe_guid() -> str:
    text = (REPO_ROOT / "src" / "models" / "probe.rs").read_text()
    m = re.search(r'guid: "(\{[0-9a-f-]+\})"', text)
    assert m, "no GUID in src/models/probe.rs"
    return m.group(1)


def fmu_path(model: str, fmi: int = 2) -> Path:
    override = os.environ.get(
        {"AltitudeController": "HOVERLOAD_CONTROLLER_FMU", "QuadrotorPlant": "HOVERLOAD_PLANT_FMU"}[model]
    ) if fmi == 2 else None
    path = Path(override) if override else (FMU_DIR if fmi == 2 else FMI3_FMU_DIR) / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo fmu build` first", pytrace=False)
    return path


def require_tool(name: str) -> str:
    found = shutil.which(name)
    if not found:
        pytest.fail(f"{name} not found: install it (apt-get install {name}); .ci/run does", pytrace=False)
    return found


# Meaningful settings for each model's run: parameters (initialization mode), inputs (every
# step), outputs (read after every step). By name, resolved through the model description.
RUNS = {
    "AltitudeController": {
        "params": {"a0": 10.0, "delta": 1.0, "m_hat_start": 2.0},
        "inputs": {"z": 0.2, "vz": 0.0, "z_ref": 1.0},
        "outputs": ["thrust", "m_hat", "d_hat", "s", "e"],
    },
    "QuadrotorPlant": {
        "params": {"m_start": 2.0, "kd_z": 0.01},
        "inputs": {"thrust": 19.7, "tau_x": 1e-3, "d_ext": 0.1},
        "outputs": ["z", "vz", "phi", "mass", "d"],
    },
}


def build_driver(source: Path, directory: Path) -> Path:
    gcc = require_tool("gcc")
    exe = directory / source.stem
    subprocess.run(
        [gcc, "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(source), "-ldl"],
        check=True,
    )
    return exe


@pytest.fixture(scope="module")
def lifecycle_driver(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_driver(DRIVER_SRC, tmp_path_factory.mktemp("c"))


@pytest.fixture(scope="module")
def lifecycle_driver3(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_driver(FMI3_DRIVER_SRC, tmp_path_factory.mktemp("c3"))


def valgrind(driver: Path, lib: Path, guid: str, args: list[str]) -> str:
    vg = require_tool("valgrind")
    cmd = [
        vg, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite",
        "--show-leak-kinds=definite", str(driver), str(lib), guid, *args,
    ]
    env = {k: v for k, v in os.environ.items() if k != "RUST_BACKTRACE"}
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    elapsed = time.monotonic() - t0
    log = p.stdout + p.stderr
    assert p.returncode == 0, f"valgrind/driver exit code {p.returncode}:\n{log[-6000:]}"
    errors = re.search(r"ERROR SUMMARY: (\d+) errors", log)
    assert errors and errors.group(1) == "0", log[-6000:]
    lost = re.search(r"definitely lost: ([\d,]+) bytes", log)
    assert lost is None or lost.group(1) == "0", log[-6000:]
    banner = f"{driver.name}:"
    assert banner in log and "0 failures" in log, log[-6000:]
    summary = [l for l in log.splitlines() if banner in l or "lost:" in l or "ERROR SUMMARY" in l
               or "All heap blocks" in l or "in use at exit" in l]
    print(f"valgrind {lib.name} ({elapsed:.1f} s):\n  " + "\n  ".join(summary))
    return log


@pytest.mark.parametrize("model", ["AltitudeController", "QuadrotorPlant"])
def test_valgrind_life_cycle(model: str, lifecycle_driver: Path, tmp_path: Path) -> None:
    from fmpy import extract, read_model_description

    fmu = fmu_path(model)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = Path(extract(str(fmu), unzipdir=str(tmp_path / "fmu")))
    lib = unzipped / "binaries" / "linux64" / f"{model}.so"
    run = RUNS[model]
    args: list[str] = []
    for name, x in run["params"].items():
        args += ["-p", f"{vr[name]}={x!r}"]
    for name, x in run["inputs"].items():
        args += ["-i", f"{vr[name]}={x!r}"]
    for name in run["outputs"]:
        args += ["-o", str(vr[name])]
    valgrind(lifecycle_driver, lib, md.guid, args + ["-n", "1000"])


def test_valgrind_probe_panic_and_strings(lifecycle_driver: Path) -> None:
    if not PROBE_LIB.is_file():
        pytest.fail(f"{PROBE_LIB} not found: run `cargo fmu build` first", pytrace=False)
    v = PROBE_VR
    args = ["-i", f"{v['u']}=0.5", "-o", str(v["y"]), "-s", f"{v['label']}=hello %s %n",
            "--panic", str(v["panic_at_step"]), "-n", "1000"]
    log = valgrind(lifecycle_driver, PROBE_LIB, probe_guid(), args)
    assert "forced panic" in log, "the panic path did not run"


# ----------------------------------------------------------------------- (b) fmpy load/unload cycles
def cycle_child(argv: list[str]) -> None:
    """Run in a fresh interpreter: ``test_memory.py cycles FMU|LIB N [panic]``; prints JSON."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    target, n = argv[0], int(argv[1])
    panic = "panic" in argv[2:]
    fmi3 = "fmi3" in argv[2:]
    if target.endswith(".fmu"):
        md = read_model_description(target)
        fmi3 = md.fmiVersion.startswith("3.")
        guid, ident = md.guid, md.coSimulation.modelIdentifier
        unzip, lib = extract(target), None
        vr = {v.name: v.valueReference for v in md.modelVariables}
        run = RUNS[ident]
        in_vrs, in_vals = [vr[k] for k in run["inputs"]], list(run["inputs"].values())
        out_vrs = [vr[k] for k in run["outputs"]]
    else:
        guid, ident, unzip, lib = probe_guid(), "Probe", str(Path(target).parent), target
        in_vrs, in_vals, out_vrs = [PROBE_VR["u"]], [0.5], [PROBE_VR["y"]]
        if fmi3:  # lay the library out as an unzipped FMU
            import tempfile

            unzip = tempfile.mkdtemp(prefix="probe3-")
            (Path(unzip) / "binaries" / "x86_64-linux").mkdir(parents=True)
            shutil.copy(target, Path(unzip) / "binaries" / "x86_64-linux" / "Probe.so")
            lib = None
    page = os.sysconf("SC_PAGE_SIZE")

    def rss() -> int:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * page

    def mapped() -> int:
        with open("/proc/self/maps") as f:
            return sum(f"{ident}.so" in line for line in f)

    checkpoints = {1, 2, 10, 100, 1000, 2000, 5000, n // 10, n}
    rss_at: dict[int, int] = {}
    still_mapped = 0
    t0 = time.monotonic()
    for k in range(1, n + 1):
        if fmi3:  # FMU3Slave loads binaries/x86_64-linux/<id>.so of the unzip directory
            s = FMU3Slave(guid=guid, unzipDirectory=unzip, modelIdentifier=ident,
                          instanceName=f"cycle{k}")
            s.instantiate(logMessage=lambda *a: None)
            s.enterInitializationMode(startTime=0.0)
            if panic:
                s.setInt32([PROBE_VR["panic_at_step"]], [3])
            s.setFloat64(in_vrs, in_vals)
        else:
            s = FMU2Slave(guid=guid, unzipDirectory=unzip, modelIdentifier=ident,
                          instanceName=f"cycle{k}", libraryPath=lib)  # dlopen
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            if panic:
                s.setInteger([PROBE_VR["panic_at_step"]], [3])
            s.setReal(in_vrs, in_vals)
        s.exitInitializationMode()
        try:
            for i in range(5):
                s.doStep(i * 1e-3, 1e-3)
                s.getFloat64(out_vrs) if fmi3 else s.getReal(out_vrs)
        except Exception:  # the Probe's forced panic: fmi2Fatal
            if not panic:
                raise
        else:
            s.terminate()
        s.freeInstance()  # fmi2FreeInstance, then dlclose
        if mapped():
            still_mapped += 1
        if k in checkpoints:
            gc.collect()
            rss_at[k] = rss()
    seconds = time.monotonic() - t0
    if lib is None:
        shutil.rmtree(unzip, ignore_errors=True)  # extracted FMU or the Probe's FMI 3.0 layout
    print(json.dumps({"rss": rss_at, "still_mapped": still_mapped, "seconds": seconds}))


def start_cycles(target: str, n: int, *extra: str, env_extra: dict[str, str] | None = None) -> subprocess.Popen[str]:
    """Start the cycles of ``target`` in a fresh interpreter (see :func:`cycle_child`)."""
    env = {k: v for k, v in os.environ.items() if k != "RUST_BACKTRACE"}
    env.update(env_extra or {})
    return subprocess.Popen([sys.executable, __file__, "cycles", target, str(n), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=REPO_ROOT)


def finish_cycles(p: subprocess.Popen[str]) -> dict:
    """The result of cycles started by :func:`start_cycles`."""
    stdout, stderr = p.communicate(timeout=600)
    assert p.returncode == 0, f"cycles crashed (exit {p.returncode}):\n{stdout[-3000:]}\n{stderr[-3000:]}"
    result = json.loads(stdout.strip().splitlines()[-1])
    result["rss"] = {int(k): v for k, v in result["rss"].items()}
    return result


def run_cycles(target: str, n: int, *extra: str, env_extra: dict[str, str] | None = None) -> dict:
    return finish_cycles(start_cycles(target, n, *extra, env_extra=env_extra))


def assert_flat(result: dict, early: int, late: int, what: str) -> None:
    a, b = result["rss"][early], result["rss"][late]
    growth = (b - a) / a
    print(f"{what}: RSS {a / 2**20:.2f} MiB at cycle {early}, {b / 2**20:.2f} MiB at cycle {late} "
          f"({growth:+.2%}); {result['seconds']:.1f} s; library still mapped after "
          f"{result['still_mapped']} of the cycles")
    assert growth <= RSS_TOLERANCE, f"{what}: RSS grew {growth:.1%} between cycles {early} and {late}"


@pytest.mark.parametrize("model", ["AltitudeController", "QuadrotorPlant"])
def test_fmpy_load_unload_cycles_rss_flat(model: str) -> None:
    result = run_cycles(str(fmu_path(model)), CYCLES)
    assert_flat(result, 1000, CYCLES, model)
    assert result["still_mapped"] == 0, (
        f"{model}: the library stayed mapped after dlclose in {result['still_mapped']} cycles "
        "(a thread-local destructor or a leaked reference pins it): the cycles no longer unload"
    )


def test_fmpy_load_unload_cycles_with_panic() -> None:
    """Each cycle panics inside fmi2DoStep (fmi2Fatal), then frees and unloads (RUST_BACKTRACE unset)."""
    if not PROBE_LIB.is_file():
        pytest.fail(f"{PROBE_LIB} not found: run `cargo fmu build` first", pytrace=False)
    result = run_cycles(str(PROBE_LIB), 2000, "panic")
    assert_flat(result, 200, 2000, "Probe with a panic per cycle")


def test_fmpy_panic_cycles_with_rust_backtrace() -> None:
    """RUST_BACKTRACE=1 leaks nothing: the FMU's own panic hook (src/ffi/panic_hook.rs) records the
    message and location without symbolizing a backtrace. Rust's default hook parsed the
    library's debug information into a process-global cache that dlclose never frees (about
    45 MB per load + panic + unload cycle), so this test failed before the hook."""
    if not PROBE_LIB.is_file():
        pytest.fail(f"{PROBE_LIB} not found: run `cargo fmu build` first", pytrace=False)
    result = run_cycles(str(PROBE_LIB), 12, "panic", env_extra={"RUST_BACKTRACE": "1"})
    assert_flat(result, 2, 12, "Probe panic cycles with RUST_BACKTRACE=1")


# ----------------------------------------------------------------------- (c) FMI 3.0
def fmi3_args(md, run: dict) -> list[str]:  # type: ignore[no-untyped-def]
    """The driver's options for a model's run, by name through its FMI 3.0 description."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    time = [v for v in md.modelVariables if v.causality == "independent"]
    assert [v.name for v in time] == ["time"], "the FMI 3.0 description declares `time`"
    args = ["-t", str(time[0].valueReference)]
    for name, x in run["params"].items():
        args += ["-p", f"{vr[name]}={x!r}"]
    for name, x in run["inputs"].items():
        args += ["-i", f"{vr[name]}={x!r}"]
    for name in run["outputs"]:
        args += ["-o", str(vr[name])]
    return args


@pytest.mark.parametrize("model", ["AltitudeController", "QuadrotorPlant"])
def test_valgrind_fmi3_life_cycle(model: str, lifecycle_driver3: Path, tmp_path: Path) -> None:
    from fmpy import extract, read_model_description

    fmu = fmu_path(model, fmi=3)
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0"
    unzipped = Path(extract(str(fmu), unzipdir=str(tmp_path / "fmu")))
    lib = unzipped / "binaries" / "x86_64-linux" / f"{model}.so"
    me = ["--me"] if md.modelExchange is not None else []  # the plant: ME instantiation is valid (issue 18)
    valgrind(lifecycle_driver3, lib, md.guid, fmi3_args(md, RUNS[model]) + me + ["-n", "1000"])


def test_valgrind_fmi3_probe_panic_and_strings(lifecycle_driver3: Path) -> None:
    if not FMI3_PROBE_LIB.is_file():
        pytest.fail(f"{FMI3_PROBE_LIB} not found: run `cargo fmu build` first", pytrace=False)
    v = PROBE_VR
    args = ["-t", str(len(PROBE_VR)), "-i", f"{v['u']}=0.5", "-o", str(v["y"]),
            "-s", f"{v['label']}=hello %s %n", "--panic", str(v["panic_at_step"]), "-n", "1000"]
    log = valgrind(lifecycle_driver3, FMI3_PROBE_LIB, probe_guid(), args)
    assert "forced panic" in log, "the panic path did not run"


def test_fmpy_fmi3_load_unload_cycles_rss_flat() -> None:
    """Both FMUs at once, one interpreter each (fmpy's FMU3Slave spends about 8 ms of Python per
    load, inspecting its 75 function signatures: run side by side, the two take the time of one)."""
    models = ("AltitudeController", "QuadrotorPlant")
    started = {m: start_cycles(str(fmu_path(m, fmi=3)), CYCLES) for m in models}
    for model, p in started.items():
        result = finish_cycles(p)
        assert_flat(result, 1000, CYCLES, f"{model} (FMI 3.0)")
        assert result["still_mapped"] == 0, (
            f"{model} (FMI 3.0): the library stayed mapped after unloading in {result['still_mapped']} cycles")


def test_fmpy_fmi3_load_unload_cycles_with_panic() -> None:
    if not FMI3_PROBE_LIB.is_file():
        pytest.fail(f"{FMI3_PROBE_LIB} not found: run `cargo fmu build` first", pytrace=False)
    result = run_cycles(str(FMI3_PROBE_LIB), 2000, "panic", "fmi3")
    assert_flat(result, 200, 2000, "FMI 3.0 Probe with a panic per cycle")


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "cycles":
    cycle_child(sys.argv[2:])
