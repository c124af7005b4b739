"""`cargo fmu demo` flies the quick campaign in a child process beside the scenario report
(hoverload/campaign/demo.py): the child's result reaches the parent whole, and a failed child is an
error naming its log."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hoverload.campaign import demo
from hoverload.campaign.runner import CampaignResult
from hoverload.campaign.schema import CampaignError


def test_the_childs_campaign_result_reaches_the_parent_unchanged(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    flown = CampaignResult(tmp_path / "campaign", 456, 400, 456, 12.5, ["run 3: boom"],
                           [{"worker": "w1", "rss_mb": 123.5}], tmp_path / "campaign" / "report.md")
    seen = {}

    def fake_fly(out, controller, plant, progress=True, engine="native"):  # type: ignore[no-untyped-def]
        seen.update(out=out, controller=controller, plant=plant, progress=progress, engine=engine)
        return flown

    monkeypatch.setattr(demo, "fly_quick", fake_fly)
    result_file = tmp_path / "result.json"
    assert demo._child([str(tmp_path), "c.fmu", "p.fmu", "fmpy", "0", str(result_file)]) == 0
    assert seen == {"out": tmp_path, "controller": Path("c.fmu"), "plant": Path("p.fmu"), "progress": False,
                    "engine": "fmpy"}
    log = tmp_path / "demo.log"
    log.write_text("456 runs in 12s\n")
    done = subprocess.Popen([sys.executable, "-c", "pass"])
    back = demo.QuickFlight(done, log, result_file).finish()
    assert back == flown and back.runs_per_second == flown.runs_per_second
    assert "456 runs in 12s" in capsys.readouterr().out
    assert not result_file.exists()


def test_a_failed_child_is_an_error_naming_its_log(tmp_path: Path) -> None:
    log = tmp_path / "demo.log"
    log.write_text("Traceback: the plant FMU is missing\n")
    failed = subprocess.Popen([sys.executable, "-c", "raise SystemExit(3)"])
    with pytest.raises(CampaignError, match="exit code 3.*demo.log"):
        demo.QuickFlight(failed, log, tmp_path / "result.json").finish()
