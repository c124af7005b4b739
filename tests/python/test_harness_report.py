"""The report, generated from a shortened run of every scenario: every figure and table is there,
the HTML is self-contained, the claims carry computed verdicts, and the verdict rule is the
documented one."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from harness_flights import controller_fmu_path, plant_fmu_path
from hoverload.report import claims as C
from hoverload.master import write_run
from hoverload.report.document import Report, ReportOptions, make_report
from hoverload.scenarios import SCENARIOS

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SHORT = 22.0  # s: S1a and S1p whole (20 s), the first load event of S2 (20 s) and E1 (10 s) inside


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Report:
    out = tmp_path_factory.mktemp("report")
    # CSVs off: the record round trip is checked on one run below (and by test_harness_cli.py)
    return make_report(ReportOptions(plant="python", controller_fmu=controller_fmu_path(), plant_fmu=plant_fmu_path(),
                                     out=out, max_duration=SHORT, write_csv=False, progress=False))


def md_tables(text: str) -> list[list[list[str]]]:
    """Markdown tables as lists of rows of cells (header first, separator dropped)."""
    tables, current = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if not all(set(c) <= {"-"} for c in cells):
                current.append(cells)
        elif current:
            tables.append(current)
            current = []
    if current:
        tables.append(current)
    return tables


def test_every_figure_is_written_linked_and_embedded(report: Report) -> None:
    md = report.markdown_path.read_text()
    html = report.html_path.read_text()
    expected = [f"{sc.id}_{h * 1e3:g}ms.png" for sc in SCENARIOS.values() for h in sc.steps]
    expected += [f"{sc.id}_drift_{h * 1e3:g}ms.png" for sc in SCENARIOS.values() if sc.drift_times for h in sc.steps]
    expected += [f"{sc.id}_thrust_{h * 1e3:g}ms.png" for sc in SCENARIOS.values() if sc.thrust_zoom for h in sc.steps]
    assert {"E1_thrust_1ms.png", "E2_thrust_10ms.png"} <= set(expected)
    assert sorted(p.name for p in report.figures) == sorted(expected)
    for name in expected:
        data = (report.markdown_path.parent / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 20_000, name
        assert f"]({name})" in md, name
    uris = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert len(uris) == len(expected)
    assert all(base64.b64decode(u).startswith(PNG_MAGIC) for u in uris)
    # self-contained: no other src or linked resource
    assert len(re.findall(r'src="', html)) == len(expected) and "<link" not in html and "<script" not in html


def test_every_scenario_has_its_metrics_tables(report: Report) -> None:
    md = report.markdown_path.read_text()
    sections = re.split(r"^### ", md, flags=re.M)[1:]
    by_id = {s.split(":", 1)[0]: s for s in sections if s.split(":", 1)[0] in SCENARIOS}
    assert set(by_id) == set(SCENARIOS)
    for sid, sc in SCENARIOS.items():
        text = by_id[sid]
        tables = md_tables(text)
        headers = [t[0] for t in tables]
        assert ["law", "step", "window", "mean thrust", "p-p / mean", "std / mean", "chatter"] in headers, sid
        if sc.reference_steps():
            assert any(h[:3] == ["law", "step", "reference change"] for h in headers), sid
        if sc.load_events():
            assert any(h[:3] == ["law", "step", "event"] for h in headers), sid
        if sc.error_window and sc.error_window[0] < SHORT:  # (E2's 60-600 s is not flown here)
            assert ["law", "step", "window", "rms e", "max |e|"] in [[c.replace("\\|", "|") for c in h] for h in headers]
        for table in tables:  # well-formed and one row per run (and per segment/event/window)
            assert all(len(row) == len(table[0]) for row in table), (sid, table[0])
            assert len(table) > 1
        flown = {(r.law, r.companion, r.step) for r in report.runs if r.scenario.id == sid}
        assert len(flown) == len(sc.steps) * (2 + sum(len(c.laws) for c in sc.companions))


def test_v1_beside_v2_tables_for_s2_and_e1(report: Report) -> None:
    md = report.markdown_path.read_text()
    part = md.split("## The v1 estimator beside v2's defaults", 1)[1].split("\n## ", 1)[0]
    for sid in ("S2", "E1"):
        for h in SCENARIOS[sid].steps:
            head = f"### {sid} at {h * 1e3:g} ms:"
            assert head in part, head
            section = part.split(head, 1)[1].split("\n### ", 1)[0]
            assert f"Overlaid figure: `{sid}_{h * 1e3:g}ms.png`" in section
            (table,) = md_tables(section)
            assert table[0] == ["metric (SPEC 5)", "LR-SMC v2", "LR-SMC v1", "ST-SMC v2", "ST-SMC v1"]
            labels = [row[0] for row in table[1:]]
            assert any("recovery to 1 mm" in x for x in labels) and any("peak \\|e\\|" in x for x in labels)
            assert "steps at a thrust limit" in labels
    # E1 is flown into its 28.8 N limit: v1 winds m_hat up (SPEC 2.g), v2 does not (10 s of E1 flown).
    def run(law: str, comp: str | None):  # type: ignore[no-untyped-def]
        return next(r for r in report.runs if r.scenario.id == "E1" and r.law == law and r.companion == comp
                    and r.step == 1e-3)
    assert float(np.max(run("lrsmc", "v1").record["m_hat"])) > float(np.max(run("lrsmc", None).record["m_hat"]))


def test_observer_section_sets_v3_beside_v2_for_e1_and_e2(report: Report) -> None:
    md = report.markdown_path.read_text()
    part = md.split("## The observer (v3) beside the raw measurements (v2)", 1)[1].split("\n## ", 1)[0]
    summary = next(t for t in md_tables(part) if t[0][:2] == ["scenario", "step"])
    assert [row[:2] for row in summary[1:]] == [["E1", "1 ms"], ["E1", "10 ms"], ["E2", "1 ms"], ["E2", "10 ms"]]
    for sid in ("E1", "E2"):
        for h in SCENARIOS[sid].steps:
            head = f"### {sid} at {h * 1e3:g} ms, observer kalman and off:"
            section = part.split(head, 1)[1].split("\n### ", 1)[0]
            assert f"]({sid}_thrust_{h * 1e3:g}ms.png)" in section
            (table,) = md_tables(section)
            assert table[0] == ["metric (SPEC 5)", "LR-SMC v3 (kalman)", "LR-SMC v2 (off)", "ST-SMC v3 (kalman)",
                                "ST-SMC v2 (off)"]
            labels = [row[0] for row in table[1:]]
            assert "chatter, worst segment" in labels and any(x.startswith("ripple p-p / mean") for x in labels)
    # the observer=off companions fly the same noise as the default runs, on the raw measurements: E1's first
    # 10 s (climb and hover) give a different thrust, and the chatter table is computed, not copied
    def run(law: str, comp: str | None):  # type: ignore[no-untyped-def]
        return next(r for r in report.runs if r.scenario.id == "E1" and r.law == law and r.companion == comp
                    and r.step == 1e-3)
    on, off = run("lrsmc", None), run("lrsmc", "observer_off")
    assert on.noise_seed == off.noise_seed and off.controller_parameters["observer"] == 2
    assert not np.array_equal(on.record["thrust"], off.record["thrust"])
    # the default runs' figures do not carry the observer=off companions (they have their own)
    assert all(r.companion != "observer_off" for r in report.runs if r.scenario.id == "S2")


def test_estimator_drift_section_is_there(report: Report) -> None:
    md = report.markdown_path.read_text()
    assert "## Estimator drift (E2, SPEC 4)" in md
    assert "This report flies E2 at 1 ms and 10 ms" in md
    assert "](E2_drift_1ms.png)" in md and "](E2_drift_10ms.png)" in md


def test_claims_table_has_a_computed_verdict_per_claim(report: Report) -> None:
    md = report.markdown_path.read_text()
    claims_table = next(t for t in md_tables(md) if t[0][:2] == ["#", "claim"])
    assert [row[0] for row in claims_table[1:]] == ["1", "2", "3", "4", "4n", "5", "6", "7", "8"]
    verdicts = [row[-1].strip("*") for row in claims_table[1:]]
    assert all(v in C.VERDICTS for v in verdicts)
    assert verdicts == [c.verdict for c in report.claims]
    # Shortened: only claim 1 (S1a, 20 s, flown whole) can be judged; the others need whole runs.
    assert verdicts[0] != "not evaluated" and set(verdicts[1:]) == {"not evaluated"}
    assert "Shortened report" in md


def test_csv_of_a_report_run_reads_back(report: Report, tmp_path: Path) -> None:
    run = next(r for r in report.runs if r.scenario.id == "S2" and r.law == "lrsmc" and r.step == 1e-3)
    csv = write_run(run, tmp_path)
    back = read_csv(csv)
    assert back.size == run.record.size == int(round(SHORT / 1e-3))
    for name in run.record.dtype.names or ():
        assert np.array_equal(back[name], run.record[name].astype(np.float64)), name
    assert json.loads(csv.with_suffix(".json").read_text())["shortened"] is True


# ------------------------------------------------------------------------------ the verdict rule
def fig(measured: float | None, paper: float, role: str = "subject", kind: str = "figure") -> C.Figure:
    return C.Figure("x", measured, paper, "", role, kind)


def test_verdict_rule_is_the_documented_one() -> None:
    f = C.FACTOR
    assert C.verdict([fig(3.0, 3.0), fig(12.0, 12.0, "baseline")], True) == "reproduced"
    assert C.verdict([fig(3.0 * f * 0.99, 3.0)], True) == "reproduced"  # just within the factor
    assert C.verdict([fig(3.0 / f / 1.01, 3.0)], True) == "better"  # better by more than the factor
    assert C.verdict([fig(3.0 * f * 1.01, 3.0)], True) == "direction only"  # worse by more
    assert C.verdict([fig(3.0, 3.0), fig(12.0 / f / 1.01, 12.0, "baseline")], True) == "direction only"
    assert C.verdict([fig(1.0, 3.0), fig(12.0 * f * 2, 12.0, "baseline")], True) == "better"
    assert C.verdict([fig(3.0, 3.0)], False) == "not reproduced"
    assert C.verdict([], None) == "not evaluated"
    assert C.verdict([fig(None, 2.0)], True) == "direction only"  # never reached = infinitely slow
    assert C.verdict([fig(0.0, 2.0)], True) == "better"
    bound = 1.0 / f
    assert C.verdict([fig(bound * 0.9, bound, kind="bound")], True) == "reproduced"
    assert C.verdict([fig(bound / f / 1.01, bound, kind="bound")], True) == "better"
    assert C.verdict([fig(0.9, bound, kind="bound")], True) == "direction only"
    assert fig(None, 1.0).favour() == 0.0  # a subject figure never reached counts as infinitely bad
    assert fig(None, 1.0, "baseline").favour() == float("inf")


def test_readme_claims_block_is_regenerated_from_the_claims(report: Report, tmp_path: Path) -> None:
    from hoverload.report.document import README_BEGIN, README_END, update_readme

    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nbefore\n\n{README_BEGIN}\nold table\n{README_END}\n\nafter\n", encoding="utf-8")
    update_readme(readme, report.claims, "stamp line")
    text = readme.read_text(encoding="utf-8")
    assert text.startswith("# title\n\nbefore\n\n") and text.endswith(f"{README_END}\n\nafter\n")
    assert "old table" not in text and "stamp line" in text
    (table,) = md_tables(text)
    assert table[0] == ["#", "claim (paper)", "run", "measured (1 ms; paper in brackets)", "verdict"]
    assert [row[-1].strip("*") for row in table[1:]] == [c.verdict for c in report.claims]
    bare = tmp_path / "bare.md"
    bare.write_text("no block\n", encoding="utf-8")
    with pytest.raises(ValueError, match="claims:begin"):
        update_readme(bare, report.claims, "x")


def test_the_repository_readme_has_the_claims_block() -> None:
    from hoverload.report.document import README_BEGIN, README_END

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    block = text.split(README_BEGIN, 1)[1].split(README_END, 1)[0]
    (table,) = md_tables(block)
    assert [row[0] for row in table[1:]] == ["1", "2", "3", "4", "4n", "5", "6", "7", "8"]
    assert all(row[-1].strip("*") in C.VERDICTS for row in table[1:])
