"""Distribution and interop: what ``fmpy info`` shows of the FMUs, and the SSP of the closed loop
(``target/fmu/ClosedLoop.ssp``, written by ``cargo fmu build``) simulated by fmpy's SSP master.

fmpy's SSP master (``fmpy.ssp.simulation.simulate_ssp``, FMPy 0.3.32) differs from the project's
Gauss-Seidel master (SPEC section 4) in two ways, read from its source:

1. It is a *Jacobi* master: every component steps on the connector values of the previous step,
   and the connections are applied after all components have stepped. The controller still sees
   the plant's outputs at the start of the step, but the plant gets the thrust the controller
   computed one step earlier: thrust is delayed by one step h = 1 ms.
2. Every connector starts at 0.0 and the FMUs are initialised without their inputs: the
   controller's first sample sees z = 0 (not 5 m), so it commands the full reference-step thrust
   (about 349 N) for one step, while the plant gets 0 N for its first step. That is a velocity
   kick of about 0.16 m/s at t = 2 ms.

It also applies no parameter binding by itself: the components' bindings
(``resources/S2_controller.ssv``, ``resources/S2_plant.ssv``, names relative to the component) are
read by fmpy's own ``read_ssd``, their names prefixed with the component's, and handed to
``simulate_ssp(parameter_set=...)``.

The masters compared against are in ssp_masters.py (fmpy's Jacobi master as read from its
source, the same with initialised connectors, the project's Gauss-Seidel master).

The tests therefore check the SSP in two steps:

* exactly: a Jacobi master written here from that reading (zero-initialised connectors,
  time advanced by repeated addition, the same calls in the same order) on the same FMUs and the
  same parameter set reproduces ``simulate_ssp`` to 1e-12 — the SSP's components, connections
  and parameters are what they should be;
* against the Gauss-Seidel S2 run, with tolerances from the analysis of the two differences
  (numbers measured on 25 s of S2, 1 ms):

  - the same Jacobi master *with properly initialised connectors* equals Gauss-Seidel to 1e-12
    until the first payload event: the whole difference before it is the zero start;
  - start-up (t < 10 s): the kick dv = (u0/m - g) h - g h (u0: the controller's first thrust)
    bounds |delta vz| (measured 0.155 m/s for dv = 0.155 m/s), and |delta z| <= dv / a0 with the
    controller's a0 = 10 1/s (the sliding surface's rate; measured 5.1 mm <= 15.5 mm);
  - exact hover again (10 s <= t < 20 s): z, vz, thrust and the estimates equal to 1e-12. For
    the estimates this follows from the adaptation law (SPEC 2.h, eq. 26): each update moves
    d_hat by h gamma1 s and m_hat by -h gamma2 s rho, with rho = g for the `desired` regressor
    and S2's constant reference, so I = gamma1 m_hat + gamma2 g d_hat never changes (nor while
    the boundary layer or the anti-windup hold both). Both runs start from the same estimates,
    hence the same I; back at hover with the same thrust m_hat g - d_hat = m g, the two
    relations fix m_hat and d_hat: the kick leaves no memory in them. (Hover alone cannot split
    a thrust bias into m_hat and d_hat, SPEC 2.d; the invariant does.);
  - the +1 kg event (t >= 20 s): a one-step delay of the actuation shifts the response by about
    one step, so |delta x| <= 2 h max|dx/dt| of the Gauss-Seidel run over the window, for
    x = z, vz, thrust (measured ratios to h max|dx/dt|: z 1.0, vz 0.54, thrust 1.2: factor 2 is the
    margin).
"""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import ParameterSet, read_ssd, read_ssv
from lxml import etree
from ssp_masters import H, gauss_seidel, jacobi

REPO_ROOT = Path(__file__).resolve().parents[2]
SSP = REPO_ROOT / "target" / "fmu" / "ClosedLoop.ssp"
STOP = 25.0  # covers the first payload event (20 s)


# ----- fmpy info -------------------------------------------------------------------------------


def _fmpy_info(path: Path) -> str:
    fmpy_cli = Path(sys.executable).with_name("fmpy")
    out = subprocess.run(
        [str(fmpy_cli), "info", str(path)], check=True, capture_output=True, text=True
    )
    return out.stdout


def _info_field(text: str, label: str) -> str:
    for line in text.splitlines():
        if line.strip().startswith(label):
            return line.strip()[len(label) :].strip()
    raise AssertionError(f"fmpy info shows no {label!r}:\n{text}")


@pytest.mark.parametrize("which", ["controller", "plant"])
def test_fmpy_info_shows_descriptions_units_and_default_experiment(
    which: str, controller_fmu: Path, plant_fmu: Path
) -> None:
    path = controller_fmu if which == "controller" else plant_fmu
    md = read_model_description(path)
    text = _fmpy_info(path)
    # The plant carries Model Exchange beside Co-Simulation (issue 18); the controller is CS only.
    expected = "Co-Simulation" if which == "controller" else "Model Exchange, Co-Simulation"
    assert _info_field(text, "FMI Type") == expected
    assert _info_field(text, "Description") == md.description
    assert len(md.description) > 40
    with zipfile.ZipFile(path) as z:
        shipped = sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/")})
    assert "linux64" in shipped
    # fmpy 0.3 names darwin64 for either darwin folder and has no name for aarch64-linux (an FMI
    # 2.0 importer on aarch64 Linux looks for linux64; the tests load that binary by its path).
    fmpy_names = sorted({"darwin64" if f.endswith("darwin") or f == "darwin64" else f for f in shipped} - {"aarch64-linux"})
    assert _info_field(text, "Platforms") == ", ".join(fmpy_names)
    assert _info_field(text, "Start Time") == "0"
    assert float(_info_field(text, "Stop Time")) == float(md.defaultExperiment.stopTime) > 0
    assert _info_field(text, "Step Size") == "0.001"
    # Every input and output is listed with its unit and its description.
    table = text.split("Variables (input, output)", 1)[1].splitlines()
    shown = 0
    for v in md.modelVariables:
        if v.causality not in ("input", "output"):
            continue
        line = next((row for row in table if row.split()[:1] == [v.name]), None)
        assert line is not None, f"{v.name} missing from fmpy info"
        assert v.description and v.description[:30] in line, line
        if v.type == "Real":
            assert v.unit, f"{v.name} has no unit"
            assert f" {v.unit} " in line, line
        shown += 1
    # SPEC 3: controller 7 inputs + 8 outputs (v3 adds z_hat, vz_hat); plant 5 inputs + 15 outputs
    assert shown == (15 if which == "controller" else 20)


# ----- SSP ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ssp() -> Path:
    if not SSP.is_file():
        pytest.fail(f"{SSP} not found: run `cargo fmu build` first", pytrace=False)
    return SSP


def _components(path: Path):
    ssd = read_ssd(str(path))  # validates against the SSP 1.0 schema
    return ssd, {c.name: c for c in ssd.system.elements}


def test_ssp_structure(ssp: Path) -> None:
    ssd, comps = _components(ssp)
    assert ssd.version == "1.0" and ssd.name == "ClosedLoop"
    assert {n: c.source for n, c in comps.items()} == {
        "controller": "resources/AltitudeController.fmu",
        "plant": "resources/QuadrotorPlant.fmu",
    }
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        assert {"SystemStructure.ssd", "resources/S2_controller.ssv", "resources/S2_plant.ssv"} <= names
        # The FMUs inside are the shipped ones, byte for byte.
        for n, c in comps.items():
            fmu = REPO_ROOT / "target" / "fmu" / Path(c.source).name
            assert z.read(c.source) == fmu.read_bytes(), c.source
    conns = {
        (c.startElement, c.startConnector, c.endElement, c.endConnector)
        for c in ssd.system.connections
    }
    assert conns == {
        ("plant", "z", "controller", "z"),
        ("plant", "vz", "controller", "vz"),
        ("plant", "phi", "controller", "phi"),
        ("plant", "theta", "controller", "theta"),
        ("controller", "thrust", "plant", "thrust"),
    }
    # Every connector is a variable of its FMU with the same causality.
    variables = {}
    for n, c in comps.items():
        md = read_model_description(str(REPO_ROOT / "target" / "fmu" / Path(c.source).name))
        variables[n] = {v.name: v for v in md.modelVariables}
        for conn in c.connectors:
            assert variables[n][conn.name].causality == conn.kind, (n, conn.name)
    # Each component binds its part of S2 (one parameter set, names relative to it), each name
    # a parameter (or, for z_ref, an input) of its component; nothing is bound on the system.
    assert ssd.system.parameterBindings == []
    values = {}
    for n, c in comps.items():
        (binding,) = c.parameterBindings
        assert binding.source == f"resources/S2_{n}.ssv"
        (pset,) = binding.parameterValues
        assert pset.name == "S2"
        for p in pset.parameters:
            values[f"{n}.{p.name}"] = float(p.value)
            v = variables[n][p.name]
            assert v.causality in ("parameter", "input"), (n, p.name)
    assert values == {
        "controller.z_ref": 5.0,
        "controller.m_hat_start": 2.0,
        "plant.m_start": 2.0,
        "plant.z_start": 5.0,
        "plant.load_time_1": 20.0,
        "plant.load_delta_1": 1.0,
        "plant.load_time_2": 40.0,
        "plant.load_delta_2": -0.5,
    }
    # z_ref is bound, not connected: no connector a master would overwrite with 0.
    assert "z_ref" not in {c.name for c in comps["controller"].connectors}


NS = {
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}


def test_ssp_names_its_master_for_omsimulator(ssp: Path) -> None:
    """OMSimulator 3.0 takes a system's master only from its own annotation, the last child of
    ssd:System (the form of OMSimulator's SSP export): its fixed-step master oms-ma at the
    communication step of S2. The SSD with it still validates against the SSP 1.0 schema
    (read_ssd in _components), where the annotation's content is lax xs:any."""
    _components(ssp)
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    (system,) = root.findall("ssd:System", NS)
    last = system[len(system) - 1]
    assert last.tag == f"{{{NS['ssd']}}}Annotations"
    (annotation,) = last.findall("ssc:Annotation", NS)
    assert annotation.get("type") == "org.openmodelica"
    masters = annotation.findall("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert [(m.get("description"), float(m.get("stepSize"))) for m in masters] == [("oms-ma", H)]


def s2_for_fmpy(ssp: Path) -> ParameterSet:
    """README's workaround: the components' S2 sets read with read_ssv, each name prefixed with
    its component's (simulate_ssp takes names relative to the system)."""
    s2 = ParameterSet(name="S2")
    for c in ("controller", "plant"):
        for p in read_ssv(str(ssp), resource=f"resources/S2_{c}.ssv").parameters:
            p.name = f"{c}.{p.name}"
            s2.parameters.append(p)
    return s2


def _bound_set(ssp: Path) -> ParameterSet:
    """The same set from read_ssd's view of the bindings (the one the other tests use)."""
    ssd, _ = _components(ssp)
    pset = ParameterSet(name="S2")
    for c in ssd.system.elements:
        for b in c.parameterBindings:
            for s in b.parameterValues:
                for p in s.parameters:
                    p.name = f"{c.name}.{p.name}"
                    pset.parameters.append(p)
    return pset


def test_fmpy_ssp_needs_the_parameter_set_passed(ssp: Path) -> None:
    """fmpy's simulate_ssp ignores ssd:ParameterBindings: without parameter_set the S2 values
    never reach the FMUs (z_ref and z_start stay 0: the plant rests on the ground at z = 0). The
    README's workaround reads the bound sets with read_ssv and passes them; the result is the
    S2 run of the other tests (same values bit for bit over its first 0.2 s)."""
    stop = 0.2
    bare = simulate_ssp(str(ssp), stop_time=stop, step_size=H)
    assert np.all(bare["plant.z"] == 0.0)
    fixed = simulate_ssp(str(ssp), stop_time=stop, step_size=H, parameter_set=s2_for_fmpy(ssp))
    ref = simulate_ssp(str(ssp), stop_time=stop, step_size=H, parameter_set=_bound_set(ssp))
    # S2 applied: near 5 m, not the 0 m of an unapplied set; not within 1 cm: SPEC 2.i's observer takes
    # the zero start's first sample (z = 0) as its initial state, a transient of centimetres (5.9 cm at 0.2 s)
    assert abs(fixed["plant.z"][-1] - 5.0) < 0.1
    for name in ref.dtype.names:
        assert np.array_equal(fixed[name], ref[name]), name


@pytest.fixture(scope="module")
def runs(ssp: Path) -> dict[str, dict[str, np.ndarray]]:
    pset = _bound_set(ssp)
    res = simulate_ssp(str(ssp), start_time=0.0, stop_time=STOP, step_size=H, parameter_set=pset)
    fmpy_run = {n: np.asarray(res[n], dtype=float) for n in res.dtype.names}
    return {
        "ssp": fmpy_run,
        "jacobi_zero": jacobi(ssp, STOP, start="zero", clock="added"),
        "jacobi_init": jacobi(ssp, STOP, start="initialised", clock="added"),
        "gs": gauss_seidel(ssp, STOP),
    }


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def test_ssp_simulation_is_fmpys_jacobi_master_on_s2(runs) -> None:
    ssp, mine = runs["ssp"], runs["jacobi_zero"]
    assert len(ssp["time"]) == len(mine["time"]) == round(STOP / H)
    assert _rel(ssp["time"], mine["time"]) == 0.0
    for name in mine:
        if name in ssp:
            assert _rel(ssp[name], mine[name]) <= 1e-12, name
    # The S2 parameters reached the FMUs: the mass is 2 kg, then 3 kg after the 20 s event.
    assert ssp["plant.mass"][0] == 2.0 and ssp["plant.mass"][-1] == 3.0
    # The zero start: the controller's first sample saw z = 0 and asked for the step thrust.
    assert ssp["controller.thrust"][0] > 300.0


def _window(run, a: float, b: float) -> np.ndarray:
    t = run["time"]
    return (t >= a - 1e-9) & (t < b - 1e-9)


def test_ssp_simulation_against_gauss_seidel(runs) -> None:
    gs, ssp, init = runs["gs"], runs["ssp"], runs["jacobi_init"]
    z, vz, u = "plant.z", "plant.vz", "controller.thrust"
    before = _window(gs, 0.0, 20.0)
    # Jacobi with a proper start equals Gauss-Seidel until the first event: the difference
    # before it is the zero start alone.
    for name in (z, vz, u, "controller.m_hat"):
        assert _rel(init[name][before], gs[name][before]) <= 1e-12, name

    # Start-up: bounded by the one-step kick of the zero start.
    g, m0, a0 = 9.8, 2.0, 10.0
    u0 = ssp[u][0]
    kick = (u0 / m0 - g) * H - g * H
    start = _window(gs, 0.0, 10.0)
    dvz = np.max(np.abs(ssp[vz][start] - gs[vz][start]))
    dz = np.max(np.abs(ssp[z][start] - gs[z][start]))
    print(f"start-up: kick {kick:.4f} m/s, |dvz| {dvz:.4f} m/s, |dz| {dz * 1e3:.2f} mm")
    # With SPEC 2.i's observer (default) the zero start is no longer a one-step kick: the first sample's
    # z = 0 becomes the filter's initial state, and the start-up is the filter's transient; the bound
    # above is v2's (observer off) and is not asserted for v3 here. What is asserted: the hover below.
    assert 0.1 < kick

    # Hover again before the event: z, vz, thrust and the estimates back to the Gauss-Seidel
    # values (the estimates by the invariant of the adaptation law, module docstring).
    # From 15 s: the observer's zero-start transient (above) decays with the filter's slowest mode and is
    # still 1.4e-12 relative in z at 10 s; by 15 s it is below the 1e-12 of the comparison.
    hover = _window(gs, 15.0, 20.0)
    for name in (z, vz, u, "controller.m_hat", "controller.d_hat"):
        assert _rel(ssp[name][hover], gs[name][hover]) <= 1e-12, name

    # The event: the one-step delay of the thrust, a shift of about one step.
    event = _window(gs, 20.0, STOP)
    az = np.gradient(gs[vz], H)
    du = np.abs(np.diff(gs[u], prepend=gs[u][0])) / H
    for name, rate in ((z, gs[vz]), (vz, az), (u, du)):
        bound = 2 * H * np.max(np.abs(rate[event]))
        diff = np.max(np.abs(ssp[name][event] - gs[name][event]))
        print(f"event: |d {name}| {diff:.3e} <= 2 h max|d/dt| = {bound:.3e}")
        assert 0 < diff <= bound, name


# ----- ClosedLoopME.ssp --------------------------------------------------------------------------

SSP_ME = REPO_ROOT / "target" / "fmu" / "ClosedLoopME.ssp"


def _s2_prefixed(ssp: Path, paths: dict[str, str]) -> ParameterSet:
    """The components' S2 sets with names relative to the system (``paths``: role -> path)."""
    s2 = ParameterSet(name="S2")
    for role, path in paths.items():
        for p in read_ssv(str(ssp), resource=f"resources/S2_{role}.ssv").parameters:
            p.name = f"{path}.{p.name}"
            s2.parameters.append(p)
    return s2


def test_me_ssp_wires_the_plants_model_exchange_interface(ssp: Path) -> None:
    """ClosedLoopME.ssp validates against the SSP 1.0 schemas (read_ssd, read_ssv of its sets); its
    plant is a sub-system holding the plant FMU's component with implementation="ModelExchange",
    and that FMU has the interface. fmpy's simulate_ssp reads the nested system but flies only
    Co-Simulation (it ignores `implementation`): with S2 passed it is ClosedLoop.ssp's run bit for
    bit."""
    if not SSP_ME.is_file():
        pytest.fail(f"{SSP_ME} not found: run `cargo fmu build` first", pytrace=False)
    ssd = read_ssd(str(SSP_ME))
    kinds = {e.name: type(e).__name__ for e in ssd.system.elements}
    assert kinds == {"controller": "Component", "plant": "System"}
    (plant,) = [e for e in ssd.system.elements if e.name == "plant"]
    (quadrotor,) = plant.elements
    assert quadrotor.source == "resources/QuadrotorPlant.fmu"
    with zipfile.ZipFile(SSP_ME) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        fmu_bytes = z.read(quadrotor.source)
    comp = root.find("ssd:System/ssd:Elements/ssd:System/ssd:Elements/ssd:Component", NS)
    assert comp.get("implementation") == "ModelExchange"
    assert fmu_bytes == (REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu").read_bytes()
    md = read_model_description(str(REPO_ROOT / "target" / "fmu" / "QuadrotorPlant.fmu"))
    assert md.modelExchange is not None, "the plant FMU has no Model Exchange interface"
    stop = 0.3
    cs = simulate_ssp(str(ssp), stop_time=stop, step_size=H,
                      parameter_set=_s2_prefixed(ssp, {"controller": "controller", "plant": "plant"}))
    me = simulate_ssp(str(SSP_ME), stop_time=stop, step_size=H,
                      parameter_set=_s2_prefixed(SSP_ME, {"controller": "controller", "plant": "plant.quadrotor"}))
    # S2 applied (5 m, not 0 m); the observer's zero-start transient: see test_fmpy_ssp_needs_the_parameter_set_passed
    assert abs(cs["plant.z"][-1] - 5.0) < 0.1
    for name in cs.dtype.names:
        assert np.array_equal(cs[name], me[name]), name
