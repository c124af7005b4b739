"""Standard compliance of the controller FMU: fmpy's validation, fmutool -check, simulate_fmu.

Each checker is also run on deliberately broken copies of the FMU, to show that it can fail.
"""

from __future__ import annotations

import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

REQUIRED = {
    "input": ["z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta"],
    "output": ["thrust", "m_hat", "d_hat", "s", "e", "saturated"],
    "parameter": [
        "law", "a0", "b", "beta", "p", "q", "delta", "k1", "k2", "gamma1", "gamma2", "g",
        "m_hat_start", "d_hat_start", "m_hat_min", "m_hat_max", "derivative_form", "adaptation",
        "singularity_floor", "beta_st", "k3", "k4", "m_nominal", "thrust_min", "thrust_max",
        "cos_tilt_min",
    ],
}


def rewrite_model_description(fmu: Path, out: Path, edit) -> Path:  # type: ignore[no-untyped-def]
    """Copy ``fmu`` to ``out`` with ``edit(root)`` applied to its modelDescription.xml."""
    with zipfile.ZipFile(fmu) as src:
        root = ET.fromstring(src.read("modelDescription.xml"))
        edit(root)
        xml = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
            for item in src.infolist():
                data = xml if item.filename == "modelDescription.xml" else src.read(item.filename)
                dst.writestr(item, data)
    return out


def variable(root: ET.Element, name: str) -> ET.Element:
    for sv in root.iter("ScalarVariable"):
        if sv.get("name") == name:
            return sv
    raise AssertionError(f"no variable {name}")


def break_schema(root: ET.Element) -> None:
    """An attribute value the FMI 2.0 schema forbids."""
    variable(root, "z").set("causality", "nonsense")


def break_semantics(root: ET.Element) -> None:
    """Schema-valid, but the output 'thrust' is no longer listed in <ModelStructure><Outputs>."""
    names = [sv.get("name") for sv in root.iter("ScalarVariable")]
    index = str(names.index("thrust") + 1)
    outputs = root.find("ModelStructure/Outputs")
    assert outputs is not None
    for unknown in list(outputs):
        if unknown.get("index") == index:
            outputs.remove(unknown)


# ---------------------------------------------------------------- the interface of SPEC section 3
def test_interface_matches_spec(controller_fmu: Path) -> None:
    md = read_model_description(str(controller_fmu))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == "AltitudeController"
    by_name = {v.name: v for v in md.modelVariables}
    for causality, names in REQUIRED.items():
        for name in names:
            assert name in by_name, f"missing variable {name}"
            v = by_name[name]
            assert v.causality == causality, f"{name}: causality {v.causality}, expected {causality}"
            assert v.description, f"{name} has no description"
    assert by_name["saturated"].type == "Boolean"
    for name in ("law", "derivative_form", "adaptation"):
        assert by_name[name].type == "Enumeration", f"{name} should be an enumeration"
    items = {name: {i.name: int(i.value) for i in by_name[name].declaredType.items}
             for name in ("law", "derivative_form", "adaptation")}
    assert items["law"] == {"lrsmc": 1, "stsmc": 2}
    assert items["derivative_form"] == {"exact": 1, "printed": 2}
    assert items["adaptation"] == {"boundary_layer": 1, "always": 2, "off": 3}
    for name in REQUIRED["input"]:
        assert by_name[name].type == "Real" and float(by_name[name].start) == 0.0, name
    for name in [*REQUIRED["input"], *REQUIRED["output"][:-1]]:
        unit = by_name[name].unit or (by_name[name].declaredType.unit if by_name[name].declaredType else None)
        assert unit, f"{name} has no unit"


def test_parameter_defaults_match_spec(controller_fmu: Path) -> None:
    md = read_model_description(str(controller_fmu))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    expected = {
        "law": 1, "a0": 10, "b": 3, "beta": 1.5, "p": 1, "q": 3, "delta": 1, "k1": 7.5, "k2": 8,
        "gamma1": 1.5, "gamma2": 2, "g": 9.8, "m_hat_start": 2, "d_hat_start": 0, "m_hat_min": 0.05,
        "m_hat_max": 1000, "derivative_form": 1, "adaptation": 1, "singularity_floor": 1e-3,
        "beta_st": 1.25, "k3": 3.5, "k4": 6, "m_nominal": 2, "thrust_min": 0, "thrust_max": 1e6,
        "cos_tilt_min": 0.5,
    }
    for name, value in expected.items():
        assert start[name] == pytest.approx(value, rel=1e-12), f"{name}: start {start[name]}, SPEC {value}"


# ---------------------------------------------------------------- fmpy.validation
def test_fmpy_validation_finds_no_problem(controller_fmu: Path) -> None:
    assert validate_fmu(str(controller_fmu)) == []


def test_fmpy_validation_catches_a_broken_copy(controller_fmu: Path, tmp_path: Path) -> None:
    broken = rewrite_model_description(controller_fmu, tmp_path / "broken.fmu", break_schema)
    problems = validate_fmu(str(broken))
    assert problems and any("nonsense" in p for p in problems)


# ---------------------------------------------------------------- fmutool -check
def fmutool_check(venv_bin: Path, fmu: Path) -> subprocess.CompletedProcess[str]:
    exe = venv_bin / "fmutool"
    assert exe.is_file(), f"{exe} not found: install python/requirements.txt into the venv running pytest"
    return subprocess.run(
        [str(exe), "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120, check=False
    )


def check_report(proc: subprocess.CompletedProcess[str]) -> tuple[bool, str]:
    """(compliant, transcript) from the output of fmutool -check (v2.0)."""
    text = proc.stdout + proc.stderr
    lines = [line.strip() for line in text.splitlines()]
    errors = [line for line in lines if line.startswith(("ERROR", "CRITICAL", "FATAL"))]
    compliant = (
        proc.returncode == 0
        and not errors
        and "This FMU seems to be compliant with FMI-2.0" in text
        and "No semantic error against the FMI-2 standard" in text
        and "does not validate" not in text
    )
    return compliant, text


def test_fmutool_reports_compliance(controller_fmu: Path, venv_bin: Path) -> None:
    compliant, text = check_report(fmutool_check(venv_bin, controller_fmu))
    assert compliant, f"fmutool -check did not report compliance:\n{text}"


@pytest.mark.parametrize("edit", [break_schema, break_semantics], ids=["schema", "semantics"])
def test_fmutool_catches_a_broken_copy(controller_fmu: Path, venv_bin: Path, tmp_path: Path, edit) -> None:  # type: ignore[no-untyped-def]
    broken = rewrite_model_description(controller_fmu, tmp_path / "broken.fmu", edit)
    proc = fmutool_check(venv_bin, broken)
    compliant, text = check_report(proc)
    assert not compliant, f"fmutool -check accepted a broken FMU:\n{text}"
    assert proc.returncode != 0 and "ERROR" in text


# ---------------------------------------------------------------- simulate_fmu
def test_simulate_fmu_reaches_default_stop_time(controller_fmu: Path) -> None:
    md = read_model_description(str(controller_fmu))
    assert md.defaultExperiment is not None and md.defaultExperiment.stopTime is not None, (
        "modelDescription.xml has no DefaultExperiment stopTime"
    )
    stop = float(md.defaultExperiment.stopTime)
    result = simulate_fmu(str(controller_fmu))
    assert result["time"][-1] == pytest.approx(stop, rel=1e-12, abs=1e-12)
    assert "thrust" in result.dtype.names
    # all inputs 0: hover at the setpoint, the command is the weight of m_hat_start = 2 kg
    assert result["thrust"][-1] == pytest.approx(2.0 * 9.8, rel=1e-9)
