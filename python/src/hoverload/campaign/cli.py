"""Command line of the campaign: ``campaign``, ``replay`` and ``bench campaign`` (wired in ``__main__``).

    python -m hoverload campaign NAME|FILE --out DIR [--workers N] [--scheduler ADDRESS] [--runs N]
                                 [--resume | --overwrite] [--engine native|fmpy] [--quiet]
    python -m hoverload replay DIR RUN [--engine native|fmpy]
    python -m hoverload bench campaign [--runs N] [--campaign NAME|FILE]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_parsers", "cmd_campaign", "cmd_replay", "cmd_bench_campaign"]


def add_parsers(sub: argparse._SubParsersAction, default_fmu: Path, default_plant_fmu: Path) -> None:  # type: ignore[type-arg]
    """Add ``campaign`` and ``replay`` to the subcommands."""
    from .schema import builtin_names

    c = sub.add_parser("campaign", help="fly a robustness campaign (SPEC 7) on Dask; write its dataset and report")
    c.add_argument("campaign", help=f"a built-in campaign ({', '.join(builtin_names())}) or a campaign TOML file")
    c.add_argument("--out", type=Path, required=True, help="the campaign's folder (dataset, report)")
    c.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: one per core)")
    c.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster (e.g. tcp://host:8786) instead of a LocalCluster")
    c.add_argument("--runs", type=int, default=None, help="fly only the first N runs (a prefix of the campaign)")
    mode = c.add_mutually_exclusive_group()
    mode.add_argument("--resume", action="store_true", help="continue the campaign stored in --out (skip its runs)")
    mode.add_argument("--overwrite", action="store_true", help="discard what --out holds and start again")
    c.add_argument("--batch", type=int, default=None, help="runs per Dask task (default: guided, long batches first and short ones last, at most 16 runs)")
    c.add_argument("--no-report", action="store_true", help="do not write report.md / report.html")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    _engine(c)
    _fmus(c, default_fmu, default_plant_fmu)
    r = sub.add_parser("replay", help="re-fly one run of a campaign alone; check its row bit for bit; write its figure")
    r.add_argument("dir", type=Path, help="the campaign's folder")
    r.add_argument("run", type=int, help="the run's index (the report's 'run' column)")
    _engine(r)
    _fmus(r, default_fmu, default_plant_fmu)


def _engine(p: argparse.ArgumentParser) -> None:
    p.add_argument("--engine", choices=("native", "fmpy"), default="native",
                   help="co-simulation engine: native (the loop in Rust, built by `cargo fmu build`, default) or "
                        "fmpy (the reference, in Python); the same rows bit for bit")


def _fmus(p: argparse.ArgumentParser, default_fmu: Path, default_plant_fmu: Path) -> None:
    p.add_argument("--fmu", type=Path, default=default_fmu, help=f"controller FMU (default {default_fmu})")
    p.add_argument("--plant-fmu", type=Path, default=default_plant_fmu, help=f"plant FMU (default {default_plant_fmu})")


def cmd_campaign(args: argparse.Namespace) -> int:
    from .runner import run_campaign
    from .schema import load

    if args.workers is not None and args.workers < 1:
        raise ValueError("--workers must be >= 1")
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("--workers and --scheduler exclude each other (the external cluster has its own workers)")
    campaign = load(args.campaign)
    result = run_campaign(campaign, args.out, controller_fmu=args.fmu, plant_fmu=args.plant_fmu, workers=args.workers,
                          scheduler=args.scheduler, runs=args.runs, resume=args.resume, overwrite=args.overwrite,
                          progress=not args.quiet, report=not args.no_report, batch=args.batch, engine=args.engine)
    if result.report is not None:
        print(f"report: {result.report} and {result.report.with_suffix('.html')}")
    for error in result.errors:
        print(f"error: batch lost (run the same command with --resume to fly it): {error}", file=sys.stderr)
    return 1 if result.errors else 0


def cmd_replay(args: argparse.Namespace) -> int:
    from .replay import replay

    result = replay(args.dir, args.run, args.fmu, args.plant_fmu, engine=args.engine)
    row = result.row
    print(f"run {result.index} ({row['law']}, {row['group']}): status {row['status']}"
          + (f" ({row['message']})" if row["message"] else "")
          + f"; altitude holds {row['altitude_holds']}, mass holds {row['mass_holds']}, holds {row['holds']}")
    for path in result.files:
        print(f"  wrote {path}")
    if result.identical:
        print("  the re-flown row is bit-identical to the stored one")
        return 0
    print("  the re-flown row DIFFERS from the stored one:", file=sys.stderr)
    for d in result.differences:
        print(f"    {d}", file=sys.stderr)
    return 1


def cmd_bench_campaign(args: argparse.Namespace) -> int:
    from .bench import format_bench, run_bench
    from .schema import load

    if args.runs is not None and args.runs < 2:
        raise ValueError("--runs must be >= 2")
    result = run_bench(load(args.campaign), args.fmu, args.plant_fmu, runs=args.runs)
    print(format_bench(result))
    return 0
