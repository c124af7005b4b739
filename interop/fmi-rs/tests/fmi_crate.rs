//! Scenario S2 co-simulated through an importer not written here: the `fmi` crate loads
//! `target/fmu/AltitudeController.fmu` and `target/fmu/QuadrotorPlant.fmu` (unzip, its own
//! modelDescription parser, its own bindings, its own callbacks), the test runs the Gauss-Seidel
//! master of SPEC section 4 for 25 s through it, and compares every output of every step with
//! our own C master (`tests/c/cosim_driver.c` through dlopen) on the same shipped binaries:
//! equal to 1e-12 relative to max(1, |value|) (in practice bit for bit: same binary, same calls).

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::schema::Fmi2ModelDescription;
use fmi::traits::FmiImport;
use std::path::{Path, PathBuf};
use std::process::Command;

type Row = [f64; 12];
const SECONDS: f64 = 25.0;
const H: f64 = 1e-3;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn fmu(id: &str) -> PathBuf {
    let p = root().join(format!("target/fmu/{id}.fmu"));
    assert!(p.exists(), "{}: run `cargo fmu build` first", p.display());
    p
}

/// How many `<ScalarVariable` elements `modelDescription/<id>.xml` (generated, committed) holds.
fn scalar_variables(id: &str) -> usize {
    let path = root().join(format!("modelDescription/{id}.xml"));
    let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    xml.matches("<ScalarVariable").count()
}

fn vr(md: &Fmi2ModelDescription, name: &str) -> u32 {
    md.model_variable_by_name(name)
        .unwrap_or_else(|e| panic!("{}: no variable {name}: {e:?}", md.model_name))
        .value_reference
}

fn through_fmi_crate() -> Vec<Row> {
    let ctrl_import: Fmi2Import = fmi::import::from_path(fmu("AltitudeController")).unwrap();
    let plant_import: Fmi2Import = fmi::import::from_path(fmu("QuadrotorPlant")).unwrap();
    let cmd = ctrl_import.model_description();
    let pmd = plant_import.model_description();
    // What fmi-schema read from our model descriptions.
    assert_eq!(cmd.fmi_version, "2.0");
    assert_eq!(
        cmd.co_simulation.as_ref().unwrap().model_identifier,
        "AltitudeController"
    );
    // Every <ScalarVariable> of the committed descriptions (counted here as text, not parsed
    // by the crate under test): the crate read all of them.
    assert_eq!(cmd.num_variables(), scalar_variables("AltitudeController"));
    assert_eq!(pmd.num_variables(), scalar_variables("QuadrotorPlant"));
    let c = |n: &str| vr(cmd, n);
    let p = |n: &str| vr(pmd, n);

    let mut plant = plant_import.instantiate_cs("plant", false, false).unwrap();
    let mut ctrl = ctrl_import.instantiate_cs("ctrl", false, false).unwrap();
    assert_eq!(Common::get_version(&ctrl), "2.0");
    assert_eq!(ctrl.get_types_platform(), "default");

    plant.setup_experiment(None, 0.0, None).unwrap();
    plant.enter_initialization_mode().unwrap();
    let params = [
        ("m_start", 2.0),
        ("z_start", 5.0),
        ("load_time_1", 20.0),
        ("load_delta_1", 1.0),
        ("load_time_2", 40.0),
        ("load_delta_2", -0.5),
    ];
    for (name, value) in params {
        plant.set_real(&[p(name)], &[value]).unwrap();
    }
    plant.exit_initialization_mode().unwrap();
    let sense_p = [p("z"), p("vz"), p("phi"), p("theta")];
    let sense_c = [c("z"), c("vz"), c("phi"), c("theta")];
    let mut y = [0.0; 4];
    plant.get_real(&sense_p, &mut y).unwrap();

    ctrl.setup_experiment(None, 0.0, None).unwrap();
    ctrl.enter_initialization_mode().unwrap();
    ctrl.set_integer(&[c("law")], &[1]).unwrap();
    ctrl.set_real(&[c("m_hat_start"), c("z_ref")], &[2.0, 5.0])
        .unwrap();
    ctrl.set_real(&sense_c, &y).unwrap();
    ctrl.exit_initialization_mode().unwrap();

    let ctrl_out = [c("thrust"), c("m_hat"), c("d_hat"), c("s"), c("e")];
    let plant_out = [
        p("z"),
        p("vz"),
        p("az"),
        p("mass"),
        p("d"),
        p("phi"),
        p("theta"),
    ];
    let steps = (SECONDS / H).round() as usize;
    let mut rows = Vec::with_capacity(steps);
    for k in 0..steps {
        let tc = k as f64 * H;
        plant.get_real(&sense_p, &mut y).unwrap();
        ctrl.set_real(&sense_c, &y).unwrap();
        ctrl.do_step(tc, H, true).unwrap();
        let mut row = [0.0; 12];
        ctrl.get_real(&ctrl_out, &mut row[..5]).unwrap();
        plant.set_real(&[p("thrust")], &row[..1]).unwrap();
        plant.do_step(tc, H, true).unwrap();
        plant.get_real(&plant_out, &mut row[5..]).unwrap();
        rows.push(row);
    }
    ctrl.terminate().unwrap();
    plant.terminate().unwrap();
    rows
}

/// Our own C master on the binaries shipped in the same FMUs (the unpacked copy in
/// target/fmu/stage, byte for byte what the archives hold).
fn through_our_c_master() -> Vec<Row> {
    let root = root();
    let dir = root.join(format!("target/interop-fmi-rs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("cosim_driver");
    let status = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(&exe)
        .arg(root.join("tests/c/cosim_driver.c"))
        .arg("-ldl")
        .status()
        .expect("cc");
    assert!(status.success());
    let lib = |id: &str| root.join(format!("target/fmu/stage/{id}/binaries/linux64/{id}.so"));
    let guid = |path: &Path| {
        let import: Fmi2Import = fmi::import::from_path(path).unwrap();
        import.model_description().guid.clone()
    };
    let out = Command::new(&exe)
        .arg("s2")
        .arg(lib("AltitudeController"))
        .arg(guid(&fmu("AltitudeController")))
        .arg(lib("QuadrotorPlant"))
        .arg(guid(&fmu("QuadrotorPlant")))
        .arg(SECONDS.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let mut row = [0.0; 12];
            for (x, w) in row.iter_mut().zip(l.split_whitespace().skip(1)) {
                *x = w.parse().unwrap();
            }
            row
        })
        .collect()
}

#[test]
fn s2_through_the_fmi_crate_matches_our_c_master() {
    let theirs = through_fmi_crate();
    let ours = through_our_c_master();
    assert_eq!(theirs.len(), ours.len());
    let mut worst = (0.0f64, 0usize, 0usize);
    for (k, (a, b)) in theirs.iter().zip(&ours).enumerate() {
        for c in 0..12 {
            let d = (a[c] - b[c]).abs() / b[c].abs().max(1.0);
            if d > worst.0 || d.is_nan() {
                worst = (d, k, c);
            }
        }
    }
    eprintln!(
        "fmi crate vs our C master, 25 s of S2: largest relative difference {:.2e} (step {}, column {})",
        worst.0, worst.1, worst.2
    );
    assert!(worst.0 <= 1e-12, "differ by {:e}", worst.0);
    // The run covers the first payload event: the mass went from 2 to 3 kg.
    assert_eq!(theirs[0][8], 2.0);
    assert_eq!(theirs.last().unwrap()[8], 3.0);
}
