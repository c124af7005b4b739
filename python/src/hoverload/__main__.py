"""Command line: ``python -m hoverload demo --fmu target/fmu/AltitudeController.fmu --out out/``.

``demo`` flies S1a and S2 (SPEC section 4) with both laws against the Python plant and writes the
CSVs, one PNG per scenario and ``report.md`` into the output folder.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path
from typing import Sequence

DEFAULT_FMU = Path("target/fmu/AltitudeController.fmu")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m hoverload", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="fly S1a and S2 with both laws; write CSVs, plots and report.md")
    demo.add_argument("--fmu", type=Path, default=DEFAULT_FMU, help=f"controller FMU (default {DEFAULT_FMU})")
    demo.add_argument("--out", type=Path, default=Path("out"), help="output folder (default out/)")
    demo.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 0.001)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    if args.command == "demo":
        fmu: Path = args.fmu
        if not fmu.is_file():
            print(
                f"error: controller FMU not found at {fmu}\n"
                "       build it first with `cargo fmu build` (it is written to target/fmu/), "
                "or pass --fmu PATH",
                file=sys.stderr,
            )
            return 2
        if not args.step > 0:
            print("error: --step must be > 0", file=sys.stderr)
            return 2
        from .demo import run_demo  # imported late: a missing FMU is reported without loading numpy/fmpy

        try:
            run_demo(fmu, args.out, step=args.step, progress=print)
        except (OSError, ValueError, RuntimeError, zipfile.BadZipFile) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        return 0
    return 2  # pragma: no cover - argparse rejects other commands


if __name__ == "__main__":
    sys.exit(main())
