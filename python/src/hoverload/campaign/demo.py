"""What ``cargo fmu demo`` adds to the scenario report: the ``quick`` campaign, linked from it.

:func:`fly_quick` flies (or, when the same campaign with the same FMUs is already stored, resumes)
``quick`` into ``OUT/campaign``; :func:`link_from_report` appends a section with its hold rates and
links to ``OUT/report.md`` and ``OUT/report.html``.  :func:`start_quick` flies it in a child process
(``python -m hoverload.campaign.demo``) beside the scenario report, so that each fills the cores the
other leaves idle (the report's last figures and document, the campaign's cluster start and its own
report are one process each); :meth:`QuickFlight.finish` waits for it, prints its output (kept in
``OUT/campaign/demo.log`` while the report prints its progress) and returns its result.
"""

from __future__ import annotations

import dataclasses
import html
import json
import os
import subprocess
import sys
from pathlib import Path

from .report import OBSERVER_LABELS, VERDICT_LABELS, _columns, _pct, hold_rates
from .runner import CampaignResult, run_campaign
from .schema import CampaignError, load
from .store import Store

__all__ = ["fly_quick", "link_from_report", "start_quick", "QuickFlight", "DEMO_CAMPAIGN"]

DEMO_CAMPAIGN = "quick"


def fly_quick(out: Path, controller_fmu: Path, plant_fmu: Path, progress: bool = True,
              engine: str = "native") -> CampaignResult:
    folder = out / "campaign"
    campaign = load(DEMO_CAMPAIGN)
    try:
        return run_campaign(campaign, folder, controller_fmu=controller_fmu, plant_fmu=plant_fmu, resume=True,
                            progress=progress, engine=engine)
    except CampaignError:  # another campaign or other FMUs in the folder: start again
        return run_campaign(campaign, folder, controller_fmu=controller_fmu, plant_fmu=plant_fmu, overwrite=True,
                            progress=progress, engine=engine)


def link_from_report(out: Path, result: CampaignResult) -> None:
    """Append the campaign's section to ``out/report.md`` and ``out/report.html``."""
    c = _columns(Store(result.out))
    rates = hold_rates(c, c["group"] == "sobol")
    rel = result.out.relative_to(out) if result.out.is_relative_to(out) else result.out
    lines = ["", f"## Robustness campaign `{DEMO_CAMPAIGN}` (SPEC section 7)", "",
             f"{result.stored} runs of mission M over the envelope and its two slices, flown on Dask "
             f"({result.flown} in this session, {result.runs_per_second:.2f} runs/s): "
             f"[report]({rel}/report.md) ([self-contained HTML]({rel}/report.html)). Hold rates over its Sobol sample:", "",
             "| law | observer | verdict | held | hold rate | 95 % interval |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['law']} | {OBSERVER_LABELS.get(r['observer'], r['observer'])} | {VERDICT_LABELS[r['verdict']]} | "
              f"{r['holds']}/{r['n']} | {_pct(r['rate'])} | {_pct(r['lo'])} - {_pct(r['hi'])} |" for r in rates]
    md = out / "report.md"
    if md.is_file():
        md.write_text(md.read_text(encoding="utf-8").rstrip() + "\n" + "\n".join(lines) + "\n", encoding="utf-8")
    page = out / "report.html"
    if page.is_file():
        rows = "".join(f"<tr><td>{r['law']}</td><td>{OBSERVER_LABELS.get(r['observer'], r['observer'])}</td>"
                       f"<td>{VERDICT_LABELS[r['verdict']]}</td><td>{r['holds']}/{r['n']}</td>"
                       f"<td>{_pct(r['rate'])}</td><td>{_pct(r['lo'])} - {_pct(r['hi'])}</td></tr>" for r in rates)
        section = (f"<h2>Robustness campaign <code>{DEMO_CAMPAIGN}</code> (SPEC section 7)</h2><p>{result.stored} runs: "
                   f"<a href=\"{html.escape(str(rel))}/report.html\">campaign report</a>. Hold rates over its Sobol sample:</p>"
                   f"<table><thead><tr><th>law</th><th>observer</th><th>verdict</th><th>held</th><th>hold rate</th><th>95 % interval</th>"
                   f"</tr></thead><tbody>{rows}</tbody></table>")
        text = page.read_text(encoding="utf-8")
        page.write_text(text.replace("</body>", section + "</body>", 1), encoding="utf-8")


class QuickFlight:
    """``quick`` flying in a child process (:func:`start_quick`)."""

    def __init__(self, proc: subprocess.Popen[bytes], log: Path, result: Path) -> None:
        self.proc, self.log, self.result = proc, log, result

    def finish(self) -> CampaignResult:
        """Wait for the child, print its output and return its result; a failure raises
        :class:`CampaignError` with the end of its output."""
        code = self.proc.wait()
        text = self.log.read_text(encoding="utf-8", errors="replace") if self.log.is_file() else ""
        sys.stdout.write(text)
        sys.stdout.flush()
        if code != 0 or not self.result.is_file():
            raise CampaignError(f"the quick campaign failed (exit code {code}); its output is in {self.log}")
        d = json.loads(self.result.read_text(encoding="utf-8"))
        self.result.unlink()
        return CampaignResult(**{**d, "out": Path(d["out"]), "report": Path(d["report"]) if d["report"] else None})

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def start_quick(out: Path, controller_fmu: Path, plant_fmu: Path, progress: bool = True,
                engine: str = "native") -> QuickFlight:
    """Start :func:`fly_quick` in a child process; its output goes to ``OUT/campaign/demo.log``."""
    folder = out / "campaign"
    folder.mkdir(parents=True, exist_ok=True)
    log, result = folder / "demo.log", folder / ".demo-result.json"
    result.unlink(missing_ok=True)
    with open(log, "wb") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "hoverload.campaign.demo", str(out), str(controller_fmu),
                                 str(plant_fmu), engine, "1" if progress else "0", str(result)],
                                stdin=subprocess.DEVNULL, stdout=fh, stderr=subprocess.STDOUT,
                                env={**os.environ, "PYTHONUNBUFFERED": "1"})
    return QuickFlight(proc, log, result)


def _child(argv: list[str]) -> int:
    out, controller, plant, engine, progress, result = argv
    r = fly_quick(Path(out), Path(controller), Path(plant), progress=progress == "1", engine=engine)
    d = dataclasses.asdict(r)
    d["out"], d["report"] = str(r.out), str(r.report) if r.report else None
    Path(result).write_text(json.dumps(d), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
