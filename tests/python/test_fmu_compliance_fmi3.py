"""Standard compliance of both FMI 3.0 FMUs (``target/fmu/fmi3/``): fmpy's validation, fmutool -check
(FMU Manipulation Toolbox, which checks FMI 3.0 against its schema and FMI 3.0.2 sections 2.4.7/2.4.8),
fmpy's ``simulate_fmu`` with ``FMU3Slave``, and what ``fmpy info`` shows. Each checker is also run on
a broken copy, to show that it can fail on an FMI 3.0 description.
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from test_fmu_compliance import fmutool_check, rewrite_model_description

REPO_ROOT = Path(__file__).resolve().parents[2]
FMI3_DIR = REPO_ROOT / "target" / "fmu" / "fmi3"
MODELS = ["AltitudeController", "QuadrotorPlant"]


def fmu3(model: str) -> Path:
    path = FMI3_DIR / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo fmu build`", pytrace=False)
    return path


def check_report3(proc: subprocess.CompletedProcess[str]) -> tuple[bool, str]:
    """(compliant, transcript) from the output of fmutool -check on an FMI 3.0 FMU."""
    text = proc.stdout + proc.stderr
    lines = [line.strip() for line in text.splitlines()]
    errors = [line for line in lines if line.startswith(("ERROR", "CRITICAL", "FATAL"))]
    compliant = (
        proc.returncode == 0
        and not errors
        and "This FMU seems to be compliant with FMI-3.0" in text
        and "No semantic error against the FMI-3 standard" in text
        and "does not validate" not in text
    )
    return compliant, text


def break_causality(root: ET.Element) -> None:
    """An attribute value the FMI 3.0 schema forbids."""
    next(v for v in root.find("ModelVariables") if v.get("name") == "thrust").set("causality", "nonsense")


def drop_output(root: ET.Element) -> None:
    """Schema-valid, but an output is missing from <ModelStructure>."""
    structure = root.find("ModelStructure")
    structure.remove(structure.find("Output"))


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validation_finds_no_problem(model: str) -> None:
    md = read_model_description(str(fmu3(model)))
    assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == model
    assert validate_fmu(str(fmu3(model))) == []


@pytest.mark.parametrize("model", MODELS)
def test_fmutool_reports_fmi3_compliance(model: str, venv_bin: Path) -> None:
    compliant, text = check_report3(fmutool_check(venv_bin, fmu3(model)))
    assert compliant, f"fmutool -check did not report FMI 3.0 compliance:\n{text}"


@pytest.mark.parametrize("edit", [break_causality, drop_output], ids=["schema", "structure"])
def test_checkers_catch_a_broken_fmi3_copy(edit, venv_bin: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    broken = rewrite_model_description(fmu3("AltitudeController"), tmp_path / "broken.fmu", edit)
    assert validate_fmu(str(broken)), "fmpy accepted a broken FMI 3.0 description"
    if edit is break_causality:  # fmutool checks the schema; the structure check is fmpy's
        compliant, text = check_report3(fmutool_check(venv_bin, broken))
        assert not compliant, f"fmutool -check accepted a broken FMI 3.0 FMU:\n{text}"


def test_capability_flags_are_what_the_layer_does() -> None:
    cs = read_model_description(str(fmu3("AltitudeController"))).coSimulation  # fmpy's FMI 2.0 names
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not (cs.hasEventMode or cs.providesIntermediateUpdate or cs.mightReturnEarlyFromDoStep
                or cs.canReturnEarlyAfterIntermediateUpdate or cs.providesDirectionalDerivative
                or cs.providesAdjointDerivatives or cs.canBeInstantiatedOnlyOncePerProcess)


def test_simulate_fmu_reaches_default_stop_time() -> None:
    """fmpy's own FMI 3.0 master (FMU3Slave, its default step): hover at z = z_ref = 0 means the
    weight of m_hat_start = 2 kg, as for the FMI 2.0 FMU."""
    path = fmu3("AltitudeController")
    md = read_model_description(str(path))
    result = simulate_fmu(str(path), fmi_type="CoSimulation")
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime), rel=1e-12, abs=1e-12)
    assert result["thrust"][-1] == pytest.approx(2.0 * 9.8, rel=1e-9)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_info_shows_the_fmi3_platforms(model: str) -> None:
    """The binaries sit under FMI 3.0's platform tuples; fmpy info lists them by its own names."""
    out = subprocess.run([str(Path(sys.executable).with_name("fmpy")), "info", str(fmu3(model))],
                         check=True, capture_output=True, text=True).stdout
    assert "3.0" in out and "Co-Simulation" in out, out
    platforms = next(line for line in out.splitlines() if line.strip().startswith("Platforms"))
    with zipfile.ZipFile(fmu3(model)) as z:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
    wanted = [f"binaries/x86_64-linux/{model}.so"]
    if os.environ.get("HOVERLOAD_PLATFORMS") == "1":  # CI builds win64, aarch64-linux, the darwins as well
        wanted.append(f"binaries/x86_64-windows/{model}.dll")
        wanted.append(f"binaries/aarch64-linux/{model}.so")
        wanted += [f"binaries/{arch}-darwin/{model}.dylib" for arch in ("x86_64", "aarch64")]
    assert set(wanted) <= set(binaries) and all(b.count("/") == 2 for b in binaries), binaries
    assert "linux64" in platforms, out  # fmpy's name for x86_64-linux
    if any("x86_64-windows" in b for b in binaries):
        assert "win64" in platforms, out


def header_functions() -> list[str]:
    """The functions fmi3Functions.h declares, read from the copy of the header fmpy ships."""
    import re

    import fmpy

    header = Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h"
    names = re.findall(r"^#define (fmi3\w+)\s+fmi3FullName\(\1\)", header.read_text(), re.MULTILINE)
    assert len(names) == len(set(names)) > 70, names
    return names


@pytest.mark.parametrize("model", MODELS)
def test_binary_exports_exactly_the_header_functions(model: str, tmp_path: Path) -> None:
    """Independent of the layer's own list: `nm -D` of the shipped .so against the header."""
    with zipfile.ZipFile(fmu3(model)) as z:
        so = tmp_path / f"{model}.so"
        so.write_bytes(z.read(f"binaries/x86_64-linux/{model}.so"))
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], check=True, capture_output=True, text=True).stdout
    # every defined dynamic symbol, functions or not: nothing else may be exported
    exported = sorted({line.split()[-1].split("@")[0] for line in out.splitlines() if len(line.split()) == 3})
    assert exported == sorted(header_functions())
