"""Command line of the Hoverload harness.

    python -m hoverload run S2 --law lrsmc --step 0.001 --plant fmu|python [--fmi 2|3] [--engine fmpy|native] [--plant-interface cs|me] --out DIR
    python -m hoverload report [--plant fmu|python] [--fmi 2|3] [--engine native|fmpy] [--out out]
    python -m hoverload demo ...            (alias of report, what `cargo fmu demo` runs)
    python -m hoverload bench [--rounds N] [--duration S]   (harness cost vs fmpy's call floor)
    python -m hoverload bench report [--rounds N] [--duration S] [--jobs N]   (the report: serial vs the pool)
    python -m hoverload campaign NAME|FILE --out DIR [--workers N] [--scheduler ADDRESS] [--runs N] [--resume]
    python -m hoverload replay DIR RUN      (re-fly one campaign run, bit for bit)
    python -m hoverload bench campaign      (plain loop vs Dask with 1 and 2 workers)

``run`` flies one scenario with one law and writes its CSV and JSON; ``report`` flies every
scenario of SPEC section 4 with both laws (1 ms, and 10 ms where the sampling matters), writes the
CSVs, figures, ``report.md`` and a self-contained ``report.html``, and prints the claims table;
``demo`` does the same and flies, beside the report (in a child process), the ``quick`` campaign into
``OUT/campaign`` and links its report from ``OUT/report.md``.  ``campaign``, ``replay`` and ``bench campaign``: :mod:`hoverload.campaign`.
The plant is the ``QuadrotorPlant`` FMU (``--plant fmu``) or the pure-Python plant
(``--plant python``); by default the FMU when it has been built, else the Python plant.
``--engine``: the co-simulation engine (:mod:`hoverload.engines`): ``native`` (the loop in Rust; the
default of ``report``, ``demo`` and ``campaign``) or ``fmpy`` (the reference; the default of ``run``).
``--fmi 3`` flies the FMI 3.0 FMUs (``target/fmu/fmi3/``) instead of the FMI 2.0 ones
(``target/fmu/``, the default ``--fmi 2``); the records are the same bit for bit.
``run --plant-interface me`` flies the plant FMU's Model Exchange interface, integrated by CVode
between the communication points (:mod:`hoverload.plant_me`; the default ``cs`` is its
Co-Simulation interface).
Errors (unknown scenario, missing FMU, FMI failure) are reported without a traceback.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path
from typing import Any, Sequence

REPO_ROOT = Path(__file__).resolve().parents[3]
FMU_DIRS = {2: REPO_ROOT / "target" / "fmu", 3: REPO_ROOT / "target" / "fmu" / "fmi3"}
"""Where `cargo fmu build` writes the FMUs of each FMI version."""
DEFAULT_FMU = FMU_DIRS[2] / "AltitudeController.fmu"
DEFAULT_PLANT_FMU = FMU_DIRS[2] / "QuadrotorPlant.fmu"
SCENARIO_IDS = ("S1a", "S1b", "S2", "S3", "S1p", "E1", "E2")  # kept in step with hoverload.scenarios (tested)


class UsageError(Exception):
    """A problem with the command line or the files it names: exit code 2, no traceback."""


def _fmu_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                   help="FMI version of the FMUs: 2 (target/fmu/, default) or 3 (target/fmu/fmi3/)")
    p.add_argument("--fmu", type=Path, default=None,
                   help=f"controller FMU (default {DEFAULT_FMU.relative_to(REPO_ROOT)}, with --fmi 3 in fmi3/)")
    p.add_argument("--plant-fmu", type=Path, default=None,
                   help=f"plant FMU (default {DEFAULT_PLANT_FMU.relative_to(REPO_ROOT)}, with --fmi 3 in fmi3/)")


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--plant", choices=("auto", "fmu", "python"), default="auto",
                   help="plant: the QuadrotorPlant FMU or the pure-Python plant (default auto: the FMU if built)")
    _fmu_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress output on stderr")


def engine_option(p: argparse.ArgumentParser, default: str) -> None:
    """``--engine native|fmpy`` (:mod:`hoverload.engines`)."""
    p.add_argument("--engine", choices=("native", "fmpy"), default=default,
                   help=f"co-simulation engine: native (the loop in Rust, built by `cargo fmu build`) or fmpy "
                        f"(the reference, in Python); the same records bit for bit (default {default})")


def fmi_version_of(path: Path) -> int | None:
    """The major FMI version an FMU's modelDescription.xml declares (None: not readable)."""
    import re

    try:
        with zipfile.ZipFile(path) as z:
            head = z.read("modelDescription.xml")[:2000].decode("utf-8", "replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    m = re.search(r'fmiVersion="(\d+)\.', head)
    return int(m.group(1)) if m else None


def _resolve_fmus(args: argparse.Namespace) -> None:
    """Fill in the FMU paths of ``--fmi`` and check that an FMU given by path is of that version."""
    for attr, name in (("fmu", "AltitudeController"), ("plant_fmu", "QuadrotorPlant")):
        path = getattr(args, attr)
        if path is None:
            setattr(args, attr, FMU_DIRS[args.fmi] / f"{name}.fmu")
        elif path.is_file() and (found := fmi_version_of(path)) not in (None, args.fmi):
            raise UsageError(f"{path} is an FMI {found}.0 FMU, but --fmi {args.fmi} was given")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m hoverload", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="fly one scenario with one law; write its CSV and JSON")
    run.add_argument("scenario", help=f"scenario id ({', '.join(SCENARIO_IDS)})")
    run.add_argument("--law", choices=("lrsmc", "stsmc"), default="lrsmc", help="control law (default lrsmc)")
    run.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 0.001)")
    run.add_argument("--duration", type=float, default=None, help="fly only this long [s] (default: the scenario's)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="WHO.NAME=VALUE",
                     help="override a parameter: controller.NAME=VALUE or plant.NAME=VALUE (repeatable)")
    run.add_argument("--out", type=Path, default=Path("out"), help="output folder (default out/)")
    run.add_argument("--plant-interface", choices=("cs", "me"), default="cs",
                     help="the plant FMU's interface: cs (Co-Simulation, default) or me (Model Exchange "
                          "integrated by CVode between the communication points; needs the plant FMU)")
    _common(run)
    engine_option(run, "fmpy")
    for name, helptext in (("report", "fly every scenario with both laws; write CSVs, figures, report.md/.html"),
                           ("demo", "alias of report (what `cargo fmu demo` runs)")):
        rep = sub.add_parser(name, help=helptext)
        rep.add_argument("--out", type=Path, default=Path("out"), help="output folder (default out/)")
        rep.add_argument("--scenarios", default=None, help=f"comma-separated subset (default all: {','.join(SCENARIO_IDS)})")
        rep.add_argument("--max-duration", type=float, default=None,
                         help="cut every scenario to at most this long [s] (quick look; claims not evaluated)")
        rep.add_argument("--only-1ms", action="store_true", help="skip the 10 ms runs")
        rep.add_argument("--no-csv", action="store_true", help="do not write the per-run CSV/JSON files")
        rep.add_argument("--jobs", type=int, default=None, metavar="N",
                         help="worker processes flying the runs and drawing the figures (default: one per core; "
                              "1: all in this process)")
        rep.add_argument("--engine", choices=("native", "fmpy"), default=None,
                         help="co-simulation engine: native (the loop in Rust, built by `cargo fmu build`) or fmpy "
                              "(the reference, in Python); the same records bit for bit (default native, fmpy with "
                              "the Python plant)")
        if name == "demo":
            rep.add_argument("--no-campaign", action="store_true", help="do not fly the quick campaign (flown beside the report)")
        rep.add_argument("--readme", type=Path, default=None, metavar="README.md",
                         help="also rewrite the claims table of this README (its <!-- claims:begin/end --> block) "
                              "from the run (whole runs only)")
        _common(rep)
    bench = sub.add_parser("bench", help="time S2 through the harness against fmpy's call floor, or the campaign engine (BENCHMARKS.md)")
    bench.add_argument("what", nargs="?", choices=("harness", "campaign", "report"), default="harness",
                       help="harness (default): S2 against fmpy's call floor; campaign: plain loop vs Dask 1 and 2 workers")
    bench.add_argument("--runs", type=int, default=None, help="bench campaign: runs in the batch (default 40)")
    bench.add_argument("--jobs", type=int, default=None,
                       help="bench report: processes of the pool against the serial report (default one per core)")
    bench.add_argument("--campaign", default="quick", help="bench campaign: the campaign whose first runs are flown (default quick)")
    bench.add_argument("--rounds", type=int, default=None,
                       help="harness: interleaved rounds of closed loop and floor (default 11); report: rounds (default 1)")
    bench.add_argument("--duration", type=float, default=None,
                       help="harness: seconds of S2 flown per round, at 1 ms (default: all of it, 60 s); "
                            "report: --max-duration of the report (default: the whole report)")
    bench.add_argument("--probe-fmu", type=Path, default=None,
                       help="the trivial FMU of the floor (default: `cargo fmu probe-fmu` builds target/fmu/test/Probe.fmu)")
    _fmu_options(bench)
    from .campaign.cli import add_parsers

    add_parsers(sub, DEFAULT_FMU, DEFAULT_PLANT_FMU)
    return parser


def _fmu_missing(kind: str, path: Path, extra: str = "") -> UsageError:
    return UsageError(
        f"{kind} FMU not found at {path}\n"
        f"       build it first with `cargo fmu build` (it is written to target/fmu/, FMI 3.0 to target/fmu/fmi3/){extra}"
    )


def _choose_plant(args: argparse.Namespace) -> str:
    if not args.fmu.is_file():
        raise _fmu_missing("controller", args.fmu, ", or pass --fmu PATH")
    if args.plant == "fmu" and not args.plant_fmu.is_file():
        raise _fmu_missing("plant", args.plant_fmu, ", pass --plant-fmu PATH, or fly the Python plant with --plant python")
    if args.plant == "auto":
        if args.plant_fmu.is_file():
            return "fmu"
        if not args.quiet:
            print(f"note: plant FMU not found at {args.plant_fmu}; flying the pure-Python plant "
                  "(`cargo fmu build` builds the FMU; --plant fmu requires it)", file=sys.stderr)
        return "python"
    return str(args.plant)


def _check_engine(engine: str, plant: str) -> None:
    from .engines import check_engine
    from .engines.native import extension

    try:
        check_engine(engine, plant)
        if engine == "native":
            extension()
    except (ValueError, RuntimeError) as exc:
        raise UsageError(str(exc)) from None


def _parse_value(text: str) -> float | int | bool | str:
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text  # an enumeration item name (e.g. controller.adaptation=always)


def _overrides(items: Sequence[str]) -> tuple[dict[str, object], dict[str, object]]:
    ctrl: dict[str, object] = {}
    plant: dict[str, object] = {}
    for item in items:
        who, sep, rest = item.partition(".")
        name, eq, value = rest.partition("=")
        if not sep or not eq or who not in ("controller", "plant") or not name:
            raise UsageError(f"--set {item!r}: expected controller.NAME=VALUE or plant.NAME=VALUE")
        (ctrl if who == "controller" else plant)[name] = _parse_value(value)
    return ctrl, plant


def _scenario(name: str):  # type: ignore[no-untyped-def]
    from .scenarios import get_scenario

    try:
        return get_scenario(name)
    except KeyError as exc:
        raise UsageError(str(exc.args[0])) from None


def _cmd_run(args: argparse.Namespace) -> int:
    sc = _scenario(args.scenario)
    if not args.step > 0:
        raise UsageError("--step must be > 0")
    ctrl_over, plant_over = _overrides(args.overrides)
    plant = _choose_plant(args)
    _check_engine(args.engine, plant)
    if args.plant_interface == "me" and plant != "fmu":
        raise UsageError("--plant-interface me flies the plant FMU's Model Exchange interface: "
                         "it needs the plant FMU (--plant fmu, `cargo fmu build`)")
    if args.plant_interface == "me" and args.engine != "fmpy":
        raise UsageError("--plant-interface me is flown by the fmpy engine (the plant under fmpy's CVode): "
                         "use --engine fmpy")
    from .master import fly, write_run
    from .report.metrics import compute_metrics
    from .progress import Progress

    duration = sc.duration if args.duration is None else args.duration
    progress = Progress(int(round(duration / args.step)), enabled=not args.quiet)
    progress.start_run(f"{sc.id} {args.law} {args.step * 1e3:g} ms" + (" (ME plant)" if args.plant_interface == "me" else ""))
    try:
        run = fly(sc, args.law, step=args.step, duration=args.duration, plant=plant, controller_fmu=args.fmu,
                  plant_fmu=args.plant_fmu, controller_parameters=ctrl_over,  # type: ignore[arg-type]
                  plant_parameters=plant_over, progress=progress.update, engine=args.engine,  # type: ignore[arg-type]
                  plant_interface=args.plant_interface)
    finally:
        progress.close()
    csv = write_run(run, args.out)
    m = compute_metrics(run.record, sc, run.duration)
    print(f"{sc.id} {run.law} {run.step_label}, plant {run.plant_description}, engine {run.engine}")
    print(f"  {run.record.size} steps in {run.wall_time:.2f} s ({run.steps_per_second / 1e3:.1f}k steps/s) -> {csv}")
    for s in m.steps:
        print(f"  reference {s.z_from:g} -> {s.z_to:g} m at {s.time:g} s: ts(2 %) = {_t(s.ts_band)}, ts(1 mm) = {_t(s.ts_1mm)}")
    for ev in m.events:
        print(f"  {ev.delta_m:+g} kg at {ev.time:g} s: recovery 1 mm {_t(ev.recovery_1mm)}, 0.1 mm {_t(ev.recovery_01mm)}, "
              f"peak |e| {ev.peak_e:.3g} m, peak |e'| {ev.peak_ed:.3g} m/s, m_hat within 5 % {_t(ev.m_hat_conv)}")
    if m.error_stats is not None:
        print(f"  e over {m.error_stats.start:g}-{m.error_stats.end:g} s: rms {m.error_stats.rms:.3g} m, max {m.error_stats.max:.3g} m")
    if run.noise_seed is not None:
        print(f"  measurement noise seed {run.noise_seed}")
    for line in run.fmu_log:
        print(f"  FMU: {line}")
    return 0


def _t(x: float | None) -> str:
    return "not reached" if x is None else f"{x:.3g} s"


def _cmd_report(args: argparse.Namespace) -> int:
    scenarios = None
    if args.scenarios:
        scenarios = [_scenario(s.strip()) for s in args.scenarios.split(",") if s.strip()]
    if args.max_duration is not None and not args.max_duration > 0:
        raise UsageError("--max-duration must be > 0")
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"--jobs must be >= 1, got {args.jobs}")
    plant = _choose_plant(args)
    engine = args.engine or ("native" if plant == "fmu" else "fmpy")
    _check_engine(engine, plant)
    from .report.document import ReportOptions
    from .scenarios import SCENARIOS

    options = ReportOptions(
        plant=plant,
        controller_fmu=args.fmu,
        plant_fmu=args.plant_fmu,
        out=args.out,
        scenarios=tuple(scenarios) if scenarios else tuple(SCENARIOS.values()),
        max_duration=args.max_duration,
        steps=(1e-3,) if args.only_1ms else None,
        write_csv=not args.no_csv,
        progress=not args.quiet,
        jobs=args.jobs,
        engine=engine,
    )
    quick = None
    if args.command == "demo" and not args.no_campaign and plant == "fmu":
        from .campaign.demo import start_quick

        # flown beside the report (campaign/demo.py); its output is printed after the report's
        quick = start_quick(args.out, args.fmu, args.plant_fmu, progress=not args.quiet, engine=engine)
    try:
        return _report(args, options, quick)
    except BaseException:
        if quick is not None:
            quick.kill()
        raise


def _report(args: argparse.Namespace, options: Any, quick: Any) -> int:
    """The rest of :func:`_cmd_report`: the report, then (demo) the quick campaign linked from it."""
    from .report.document import claims_text, make_report

    report = make_report(options)
    print(claims_text(report.claims, report.plant_description))
    if args.readme is not None:
        if any(r.shortened for r in report.runs) or args.scenarios or args.only_1ms:
            raise UsageError("--readme needs the whole report (no --scenarios, --max-duration or --only-1ms)")
        from datetime import datetime, timezone

        from .report.document import update_readme

        stamp = (f"`cargo fmu demo` ({datetime.now(timezone.utc).strftime('%Y-%m-%d')}, controller FMU "
                 f"`{report.runs[0].controller_guid}` against {report.plant_description}, SPEC v3 defaults, 1 ms; "
                 "verdicts computed by `python/src/hoverload/report/claims.py`, criteria in its docstring and in "
                 "`out/report.md`, which has the 10 ms column too):")
        update_readme(args.readme, report.claims, stamp)
        print(f"rewrote the claims table of {args.readme}")
    print(f"{report.total_steps} steps in {report.loop_time:.1f} s of stepping ({report.total_steps / max(report.loop_time, 1e-9) / 1e3:.1f}k steps/s); "
          f"report in {report.wall_time:.1f} s -> {report.markdown_path}, {report.html_path}")
    if args.command == "demo" and not args.no_campaign:
        from .campaign.demo import link_from_report

        if quick is None:
            print("note: the quick campaign needs the plant FMU (`cargo fmu build`); not flown", file=sys.stderr)
            return 0
        result = quick.finish()
        link_from_report(args.out, result)
        print(f"quick campaign: {result.stored} runs -> {result.report} (linked from {report.markdown_path})")
    return 0


def _cmd_bench_report(args: argparse.Namespace) -> int:
    from .report.document import ReportOptions
    from .report.bench import bench_report

    for kind, path in (("controller", args.fmu), ("plant", args.plant_fmu)):
        if not path.is_file():
            raise _fmu_missing(kind, path)
    args.rounds = 1 if args.rounds is None else args.rounds
    if args.rounds < 1 or (args.duration is not None and not args.duration > 0) or (args.jobs or 2) < 1:
        raise UsageError("--rounds and --jobs must be >= 1 and --duration > 0")
    options = ReportOptions(plant="fmu", controller_fmu=args.fmu, plant_fmu=args.plant_fmu,
                            max_duration=args.duration, jobs=args.jobs)
    print(bench_report(options, rounds=args.rounds))
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    if args.what == "report":
        return _cmd_bench_report(args)
    if args.what == "campaign":
        from .campaign.cli import cmd_bench_campaign

        for kind, path in (("controller", args.fmu), ("plant", args.plant_fmu)):
            if not path.is_file():
                raise _fmu_missing(kind, path)
        return cmd_bench_campaign(args)
    args.rounds = 11 if args.rounds is None else args.rounds
    if args.rounds < 1 or (args.duration is not None and not args.duration > 0):
        raise UsageError("--rounds must be >= 1 and --duration > 0")
    for kind, path in (("controller", args.fmu), ("plant", args.plant_fmu)):
        if not path.is_file():
            raise _fmu_missing(kind, path)
    if args.probe_fmu is not None and not args.probe_fmu.is_file():
        raise UsageError(f"Probe FMU not found at {args.probe_fmu} (`cargo fmu probe-fmu` writes target/fmu/test/Probe.fmu)")
    from .bench import format_result, run_bench

    result = run_bench(rounds=args.rounds, duration=args.duration, probe_fmu=args.probe_fmu,
                       controller_fmu=args.fmu, plant_fmu=args.plant_fmu)
    print(format_result(result))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    try:
        if hasattr(args, "fmi"):  # run, report, demo, bench (the campaign's commands name their FMUs)
            _resolve_fmus(args)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "bench":
            return _cmd_bench(args)
        if args.command in ("campaign", "replay"):
            from .campaign import cli

            return cli.cmd_campaign(args) if args.command == "campaign" else cli.cmd_replay(args)
        return _cmd_report(args)
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - sorted below; unknown errors keep their traceback
        from .engines.native import NativeEngineMissing
        from .fmi import FMUInterfaceError, SimulationError
        from .report.pool import TaskError

        if isinstance(exc, (SimulationError, TaskError, NativeEngineMissing)):
            print(f"error: {exc}", file=sys.stderr)
            return 1
        if isinstance(exc, (FMUInterfaceError, KeyError, ValueError, OSError, zipfile.BadZipFile)):
            text = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            print(f"error: {text}", file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":
    sys.exit(main())
