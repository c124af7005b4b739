//! The shipped binaries driven through their C ABI by a plain C master, `tests/c/cosim_driver.c`:
//! compiled natively with gcc for the linux64 `.so` (dlopen) and cross-compiled with MinGW-w64
//! for the win64 `.dll` (LoadLibrary), run under wine. Both fly 25 s of scenario S2 (the first
//! payload event at 20 s included) and print every output after every step with %.17g (which
//! reads back exactly); the outputs must be the same bits (issue 17: every elementary function
//! of the models is compiled in, `law/src/math.rs`; before, msvcrt's `pow`, `cos`, ... under
//! wine moved them by up to 1.8e-15 relative against glibc's).
//!
//! Skipped with a note when gcc, MinGW-w64 or wine is missing, unless `HOVERLOAD_PLATFORMS=1`
//! (set by `.ci/run`).

use fmu_build::fmus::Fmi;
use fmu_build::platforms::{self, Linux64Builder, Platform};
use fmu_build::{assemble, commands, figures, firmware};
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use hoverload::models::probe::Probe;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const SECONDS: &str = "25";
const COLUMNS: [&str; 12] = [
    "thrust", "m_hat", "d_hat", "s", "e", "z", "vz", "az", "mass", "d", "phi", "theta",
];

type Row = [f64; 12];

fn required() -> bool {
    std::env::var("HOVERLOAD_PLATFORMS").as_deref() == Ok("1")
}

fn skip(why: &str) {
    assert!(!required(), "HOVERLOAD_PLATFORMS=1 but {why}");
    eprintln!("skipped: {why}");
}

/// A fresh scratch folder under target/.
fn scratch(name: &str) -> PathBuf {
    let dir = commands::root()
        .join("target/platform-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The C master of FMI version `fmi`: tests/c/cosim_driver.c (FMI 2.0) or cosim_driver3.c.
fn driver_source(fmi: Fmi) -> PathBuf {
    commands::root().join(match fmi {
        Fmi::V2 => "tests/c/cosim_driver.c",
        Fmi::V3 => "tests/c/cosim_driver3.c",
    })
}

fn compile(compiler: &str, fmi: Fmi, out: &Path, extra: &[&str]) {
    let status = Command::new(compiler)
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(out)
        .arg(driver_source(fmi))
        .args(extra)
        .status()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        status.success(),
        "{compiler} failed on {}",
        driver_source(fmi).display()
    );
}

fn native_driver(dir: &Path, fmi: Fmi) -> PathBuf {
    let exe = dir.join(match fmi {
        Fmi::V2 => "cosim_driver",
        Fmi::V3 => "cosim_driver3",
    });
    compile("cc", fmi, &exe, &["-ldl"]);
    exe
}

/// Run the driver (`cmd` has the program and any wrapper), S2 mode, and parse its rows.
fn s2_rows(mut cmd: Command, ctrl: &str, plant: &str) -> Vec<Row> {
    cmd.args([
        "s2",
        ctrl,
        AltitudeController::INFO.guid,
        plant,
        QuadrotorPlant::INFO.guid,
        SECONDS,
    ]);
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("ASCII output");
    let mut lines = text.lines();
    assert_eq!(
        lines.next().map(str::trim_end),
        Some("k thrust m_hat d_hat s e z vz az mass d phi theta")
    );
    let rows: Vec<Row> = lines
        .enumerate()
        .map(|(i, line)| {
            let mut words = line.split_whitespace();
            assert_eq!(words.next(), Some(i.to_string().as_str()), "step index");
            let mut row = [0.0; 12];
            for (x, w) in row.iter_mut().zip(words.by_ref()) {
                *x = w.parse().unwrap_or_else(|e| panic!("{w:?}: {e}"));
            }
            assert_eq!(words.next(), None);
            row
        })
        .collect();
    assert_eq!(rows.len(), 25_000, "{cmd:?}: one row per 1 ms step");
    rows
}

/// Largest |a - b| / max(1, |a|) per column, with the step where it occurs.
fn differences(a: &[Row], b: &[Row]) -> Vec<(f64, usize)> {
    assert_eq!(a.len(), b.len());
    let mut worst = vec![(0.0, 0); 12];
    for (k, (ra, rb)) in a.iter().zip(b).enumerate() {
        for c in 0..12 {
            let d = (ra[c] - rb[c]).abs() / ra[c].abs().max(1.0);
            if d > worst[c].0 || d.is_nan() {
                worst[c] = (d, k);
            }
        }
    }
    worst
}

/// Panics at the first value whose bits differ between `a` and `b` (after [`report`] said how far).
fn assert_same_bits(what: &str, a: &[Row], b: &[Row]) {
    assert_eq!(a.len(), b.len(), "{what}: row counts");
    for (k, (ra, rb)) in a.iter().zip(b).enumerate() {
        for c in 0..12 {
            assert!(
                ra[c].to_bits() == rb[c].to_bits(),
                "{what}: step {k}: {} {:e} vs {:e}",
                COLUMNS[c],
                ra[c],
                rb[c]
            );
        }
    }
}

fn report(what: &str, diffs: &[(f64, usize)]) -> f64 {
    let max = diffs.iter().map(|d| d.0).fold(0.0, f64::max);
    let cols: Vec<String> = COLUMNS
        .iter()
        .zip(diffs)
        .filter(|(_, d)| d.0 > 0.0)
        .map(|(n, d)| format!("{n} {:.1e} (step {})", d.0, d.1))
        .collect();
    eprintln!(
        "{what}: largest relative difference {max:.2e}{}",
        if cols.is_empty() {
            " (identical)".to_owned()
        } else {
            format!(": {}", cols.join(", "))
        }
    );
    max
}

fn stage_binary(id: &str, platform: Platform) -> PathBuf {
    stage_binary_of(Fmi::V2, id, platform)
}

fn stage_binary_of(fmi: Fmi, id: &str, platform: Platform) -> PathBuf {
    assemble::stage_dir(&commands::root(), fmi, id).join(platform.archive_path(fmi, id))
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

#[test]
fn c_master_on_the_shipped_linux64_binaries() {
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let dir = scratch("linux64");
    let exe = native_driver(&dir, Fmi::V2);
    let ctrl = stage_binary("AltitudeController", Platform::Linux64);
    let plant = stage_binary("QuadrotorPlant", Platform::Linux64);
    assert!(ctrl.exists(), "{}: run `cargo fmu build`", ctrl.display());
    let shipped = s2_rows(Command::new(&exe), path_str(&ctrl), path_str(&plant));

    // The plain cargo build that the other C-ABI tests load gives the same bits.
    let root = commands::root();
    let plain =
        |id| platforms::built_binary(&root, Fmi::V2, Platform::Linux64, Linux64Builder::Cargo, id);
    let (pc, pp) = (plain("AltitudeController"), plain("QuadrotorPlant"));
    assert!(
        pc.exists(),
        "{}: run `cargo fmu test` (it makes the plain cargo build)",
        pc.display()
    );
    let plain_rows = s2_rows(Command::new(&exe), path_str(&pc), path_str(&pp));
    assert_eq!(
        report(
            "shipped linux64 vs plain cargo build",
            &differences(&plain_rows, &shipped)
        ),
        0.0
    );

    // And the in-process Rust run behind the documentation's figures (same Gauss-Seidel
    // master, same model code, no C ABI) gives the same bits for what it records.
    let rust = figures::simulate_s2(25.0).unwrap();
    let cols = [
        (0usize, "thrust"),
        (1, "m_hat"),
        (4, "e"),
        (5, "z"),
        (6, "vz"),
        (8, "mass"),
    ];
    for (k, (r, c)) in rust.iter().zip(&shipped).enumerate() {
        let vals = [r.thrust, r.m_hat, r.e, r.z, r.vz, r.mass];
        for ((i, name), v) in cols.iter().zip(vals) {
            assert!(
                v.to_bits() == c[*i].to_bits(),
                "step {k}: {name} {v:e} in process, {:e} through the C ABI",
                c[*i]
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// wine64 (Debian's wine64 package), or the `wine` wrapper.
fn wine() -> Option<PathBuf> {
    let direct = PathBuf::from("/usr/lib/wine/wine64");
    if direct.is_file() {
        return Some(direct);
    }
    platforms::which("wine64").or_else(|| platforms::which("wine"))
}

struct WinePrefix {
    dir: PathBuf,
}

impl WinePrefix {
    /// A prefix of its own per test (`tag`): two wine tests may run at the same time.
    fn new(tag: &str) -> WinePrefix {
        let dir = std::env::temp_dir().join(format!("hoverload-wine-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        WinePrefix { dir }
    }
    fn command(&self, wine: &Path, exe: &Path) -> Command {
        let mut cmd = Command::new(wine);
        cmd.arg(exe)
            .env("WINEPREFIX", &self.dir)
            .env("WINEDEBUG", "-all")
            .env("WINEDLLOVERRIDES", "mscoree,mshtml=") // no Mono/Gecko installer prompts
            .env_remove("DISPLAY");
        cmd
    }
}

impl Drop for WinePrefix {
    fn drop(&mut self) {
        // Stop this prefix's wineserver before removing the prefix.
        let server = platforms::which("wineserver")
            .unwrap_or_else(|| PathBuf::from("/usr/lib/wine/wineserver64"));
        let _ = Command::new(server)
            .arg("-k")
            .env("WINEPREFIX", &self.dir)
            .status();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[test]
fn c_master_on_the_win64_dlls_under_wine_matches_linux64() {
    if let Err(why) = platforms::win64_toolchain() {
        return skip(&why);
    }
    let Some(wine) = wine() else {
        return skip("wine is not installed (Debian packages wine64 wine)");
    };
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let dir = scratch("win64");
    let exe = dir.join("cosim_driver.exe");
    // -static: the driver itself needs no MinGW runtime DLL either.
    compile(platforms::MINGW_GCC, Fmi::V2, &exe, &["-static"]);
    let imports = platforms::pe_imports(&std::fs::read(&exe).unwrap()).unwrap();
    eprintln!(
        "cosim_driver.exe imports {:?}",
        imports.iter().map(|i| &i.0).collect::<Vec<_>>()
    );
    // The DLLs beside the driver, as an importer unpacks them from the FMUs.
    for id in ["AltitudeController", "QuadrotorPlant"] {
        let dll = stage_binary(id, Platform::Win64);
        assert!(dll.exists(), "{}: run `cargo fmu build`", dll.display());
        std::fs::copy(&dll, dir.join(format!("{id}.dll"))).unwrap();
    }
    let root = commands::root();
    let probe = platforms::built_binary(
        &root,
        Fmi::V2,
        Platform::Win64,
        Linux64Builder::Cargo,
        "Probe",
    );
    std::fs::copy(&probe, dir.join("Probe.dll")).unwrap();

    let prefix = WinePrefix::new("fmi2");
    let first = Instant::now();
    let mut cmd = prefix.command(&wine, &exe);
    cmd.current_dir(&dir);
    let win = s2_rows(cmd, "AltitudeController.dll", "QuadrotorPlant.dll");
    let first = first.elapsed().as_secs_f64();
    let again = Instant::now();
    let mut cmd = prefix.command(&wine, &exe);
    cmd.current_dir(&dir);
    let win_again = s2_rows(cmd, "AltitudeController.dll", "QuadrotorPlant.dll");
    let again = again.elapsed().as_secs_f64();
    eprintln!(
        "wine: S2 25 s with a new WINEPREFIX (first start: prefix creation) {first:.1} s; again in the same prefix {again:.1} s"
    );
    assert_eq!(
        differences(&win, &win_again)
            .iter()
            .map(|d| d.0)
            .fold(0.0, f64::max),
        0.0
    );

    // A panic inside the DLL is caught at its C boundary (SEH unwinding of windows-gnu).
    let mut cmd = prefix.command(&wine, &exe);
    cmd.current_dir(&dir).args([
        "panic",
        "Probe.dll",
        Probe::INFO.guid,
        &probe_panic_vr().to_string(),
    ]);
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "panic path under wine: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );

    let native = native_driver(&dir, Fmi::V2);
    let linux = s2_rows(
        Command::new(&native),
        path_str(&stage_binary("AltitudeController", Platform::Linux64)),
        path_str(&stage_binary("QuadrotorPlant", Platform::Linux64)),
    );
    report("win64 under wine vs linux64", &differences(&linux, &win));
    assert_same_bits("win64 under wine vs linux64", &linux, &win);
    drop(prefix);
    let _ = std::fs::remove_dir_all(&dir);
}

fn probe_panic_vr() -> u32 {
    Probe::variables()
        .iter()
        .find(|v| v.name == "panic_at_step")
        .expect("Probe has panic_at_step")
        .vr
}

/// The Probe's forced panic, through the C master, in the zigbuild linux64 binary of `fmi`: zig
/// links LLVM's libunwind statically instead of libgcc_s, and the panic path must still work.
fn panics_are_caught_in_zigbuild(fmi: Fmi, scratch_name: &str) {
    let root = commands::root();
    if let Err(why) = platforms::zigbuild(&root) {
        return skip(&why);
    }
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let probe = platforms::built_binary(
        &root,
        fmi,
        Platform::Linux64,
        Linux64Builder::Zigbuild,
        "Probe",
    );
    assert!(probe.exists(), "{}: run `cargo fmu test`", probe.display());
    let dir = scratch(scratch_name);
    let exe = native_driver(&dir, fmi);
    let out = Command::new(&exe)
        .args([
            "panic",
            path_str(&probe),
            Probe::INFO.guid,
            &probe_panic_vr().to_string(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn panics_are_caught_in_the_zigbuild_binary() {
    panics_are_caught_in_zigbuild(Fmi::V2, "zig-panic");
}

// ----- FMI 3.0 ---------------------------------------------------------------------------------

#[test]
fn fmi3_c_master_on_the_shipped_linux64_binaries_matches_fmi2_bit_for_bit() {
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let dir = scratch("fmi3-linux64");
    let exe3 = native_driver(&dir, Fmi::V3);
    let exe2 = native_driver(&dir, Fmi::V2);
    let fmi3 = s2_rows(
        Command::new(&exe3),
        path_str(&stage_binary_of(
            Fmi::V3,
            "AltitudeController",
            Platform::Linux64,
        )),
        path_str(&stage_binary_of(
            Fmi::V3,
            "QuadrotorPlant",
            Platform::Linux64,
        )),
    );
    let fmi2 = s2_rows(
        Command::new(&exe2),
        path_str(&stage_binary("AltitudeController", Platform::Linux64)),
        path_str(&stage_binary("QuadrotorPlant", Platform::Linux64)),
    );
    // Same model code, same calls: the same bits (not merely close).
    for (k, (a, b)) in fmi2.iter().zip(&fmi3).enumerate() {
        for c in 0..12 {
            assert!(
                a[c].to_bits() == b[c].to_bits(),
                "step {k}: {} {:e} (FMI 2.0) vs {:e} (FMI 3.0)",
                COLUMNS[c],
                a[c],
                b[c]
            );
        }
    }
    report(
        "FMI 3.0 vs FMI 2.0 linux64, S2 25 s",
        &differences(&fmi2, &fmi3),
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fmi3_c_master_on_the_win64_dlls_under_wine_matches_linux64() {
    if let Err(why) = platforms::win64_toolchain() {
        return skip(&why);
    }
    let Some(wine) = wine() else {
        return skip("wine is not installed (Debian packages wine64 wine)");
    };
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let dir = scratch("fmi3-win64");
    let exe = dir.join("cosim_driver3.exe");
    compile(platforms::MINGW_GCC, Fmi::V3, &exe, &["-static"]);
    for id in ["AltitudeController", "QuadrotorPlant"] {
        let dll = stage_binary_of(Fmi::V3, id, Platform::Win64);
        assert!(dll.exists(), "{}: run `cargo fmu build`", dll.display());
        std::fs::copy(&dll, dir.join(format!("{id}.dll"))).unwrap();
    }
    let root = commands::root();
    let probe = platforms::built_binary(
        &root,
        Fmi::V3,
        Platform::Win64,
        Linux64Builder::Cargo,
        "Probe",
    );
    std::fs::copy(&probe, dir.join("Probe.dll")).unwrap();
    let prefix = WinePrefix::new("fmi3");
    let mut cmd = prefix.command(&wine, &exe);
    cmd.current_dir(&dir);
    let win = s2_rows(cmd, "AltitudeController.dll", "QuadrotorPlant.dll");
    let mut cmd = prefix.command(&wine, &exe);
    cmd.current_dir(&dir).args([
        "panic",
        "Probe.dll",
        Probe::INFO.guid,
        &probe_panic_vr().to_string(),
    ]);
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "FMI 3.0 panic path under wine: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let native = native_driver(&dir, Fmi::V3);
    let linux = s2_rows(
        Command::new(&native),
        path_str(&stage_binary_of(
            Fmi::V3,
            "AltitudeController",
            Platform::Linux64,
        )),
        path_str(&stage_binary_of(
            Fmi::V3,
            "QuadrotorPlant",
            Platform::Linux64,
        )),
    );
    report(
        "FMI 3.0 win64 under wine vs linux64",
        &differences(&linux, &win),
    );
    assert_same_bits("FMI 3.0 win64 under wine vs linux64", &linux, &win);
    drop(prefix);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fmi3_panics_are_caught_in_the_zigbuild_binary() {
    panics_are_caught_in_zigbuild(Fmi::V3, "fmi3-zig-panic");
}

// ----- L14 (issue 17): one hash on every platform -----------------------------------------------

/// The value references `tests/c/l14_driver.c` takes, looked up by name in the variable table.
fn l14_value_references() -> Vec<String> {
    let table = <AltitudeController as Model>::variables();
    [
        "z",
        "vz",
        "z_ref",
        "thrust",
        "m_hat",
        "d_hat",
        "m_hat_start",
        "thrust_max",
    ]
    .iter()
    .map(|name| {
        table
            .iter()
            .position(|v| v.name == *name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .to_string()
    })
    .collect()
}

/// The C flags of L14's C programs (no contraction into fused multiply-adds: the hash is of
/// IEEE 754's separately rounded operations).
const L14_CFLAGS: [&str; 6] = [
    "-std=c99",
    "-O2",
    "-ffp-contract=off",
    "-Wall",
    "-Wextra",
    "-Werror",
];

/// `compiler` on tests/c/l14_driver.c into `out`.
fn compile_l14(compiler: &str, out: &Path, extra: &[&str]) {
    let src = commands::root().join("tests/c/l14_driver.c");
    let status = Command::new(compiler)
        .args(L14_CFLAGS)
        .arg("-o")
        .arg(out)
        .arg(&src)
        .args(extra)
        .status()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(status.success(), "{compiler} failed on {}", src.display());
}

/// The README's C example (after its `<!-- c-api-example` marker, including
/// law-c/examples/l14.h): L14 through the law's C API in static storage (hoverload_law_init),
/// law-c's static library (built here: `cargo build --release -p hoverload-law-c`), compiled
/// with `cc` into `dir` and run; the hash it prints.
fn c_api_example_hash(dir: &Path) -> String {
    let root = commands::root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(&root)
        .args([
            "build",
            "--quiet",
            "--release",
            "--package",
            "hoverload-law-c",
        ])
        .status()
        .expect("cargo build -p hoverload-law-c");
    assert!(status.success(), "cargo build -p hoverload-law-c failed");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let at = readme
        .find("<!-- c-api-example")
        .expect("the README's C example marker");
    let code = &readme[at..];
    let start = code.find("```c\n").expect("its ```c block") + "```c\n".len();
    let len = code[start..].find("\n```").expect("its end") + 1;
    let src = dir.join("l14_api.c");
    std::fs::write(&src, &code[start..start + len]).unwrap();
    let exe = dir.join("l14_api");
    let status = Command::new("cc")
        .args(L14_CFLAGS)
        .arg("-I")
        .arg(root.join("law-c/include"))
        .arg("-I")
        .arg(root.join("law-c/examples"))
        .arg("-o")
        .arg(&exe)
        .arg(&src)
        .arg(root.join("target/release/libhoverload_law_c.a"))
        .args(["-lm", "-lpthread", "-ldl", "-lgcc_s"])
        .status()
        .expect("cc");
    assert!(status.success(), "cc failed on the README's C example");
    let out = Command::new(&exe).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the README's C example failed:\n{text}"
    );
    let last = text.lines().last().unwrap_or("");
    assert!(last.ends_with(" L14"), "{text}");
    last.split_whitespace().next().unwrap().to_owned()
}

/// Run the L14 driver (`cmd`: the program and any wrapper) on the controller library `lib`;
/// the hash, the first word of its last line.
fn l14_hash(mut cmd: Command, lib: &Path) -> String {
    cmd.arg(path_str(lib))
        .arg(AltitudeController::INFO.guid)
        .args(l14_value_references());
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{text}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let last = text.lines().last().unwrap_or_default();
    let hash = last
        .split_whitespace()
        .next()
        .unwrap_or_default()
        .to_owned();
    assert!(
        hash.len() == 16 && hash.bytes().all(|b| b.is_ascii_hexdigit()) && last.ends_with(" L14"),
        "{cmd:?}: last line {last:?}"
    );
    hash
}

/// qemu-aarch64 (Debian's qemu-user) and the aarch64 C library (libc6-arm64-cross) it loads the
/// driver with.
const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";

#[test]
fn l14_gives_one_hash_on_linux64_win64_aarch64_linux_and_a_cortex_m() {
    if platforms::which("cc").is_none() {
        return skip("no C compiler (cc) on PATH");
    }
    let dir = scratch("l14");
    let ctrl = |p| stage_binary("AltitudeController", p);
    assert!(ctrl(Platform::Linux64).exists(), "run `cargo fmu build`");
    let exe = dir.join("l14_driver");
    compile_l14("cc", &exe, &["-ldl"]);
    let linux = l14_hash(Command::new(&exe), &ctrl(Platform::Linux64));
    eprintln!("L14 linux64: {linux}");
    // The law through its C API (README example, law-c's static library): the same bits.
    let api = c_api_example_hash(&dir);
    eprintln!("L14 through the C API (README example): {api}");
    assert_eq!(api, linux, "the README's C API example vs the FMU");
    // The plain cargo build the other tests load: the same.
    let plain = platforms::built_binary(
        &commands::root(),
        Fmi::V2,
        Platform::Linux64,
        Linux64Builder::Cargo,
        "AltitudeController",
    );
    if plain.exists() {
        assert_eq!(
            l14_hash(Command::new(&exe), &plain),
            linux,
            "plain cargo build"
        );
    }

    // win64 under wine.
    let mingw = platforms::which(platforms::MINGW_GCC);
    match (wine(), mingw, ctrl(Platform::Win64).exists()) {
        (Some(wine), Some(_), true) => {
            let exe = dir.join("l14_driver.exe");
            compile_l14(platforms::MINGW_GCC, &exe, &["-static"]);
            // The DLL beside the driver, as an importer unpacks it from the FMU.
            std::fs::copy(ctrl(Platform::Win64), dir.join("AltitudeController.dll")).unwrap();
            let prefix = WinePrefix::new("l14");
            let mut cmd = prefix.command(&wine, &exe);
            cmd.current_dir(&dir);
            let win = l14_hash(cmd, Path::new("AltitudeController.dll"));
            eprintln!("L14 win64 under wine: {win}");
            assert_eq!(win, linux, "win64 under wine vs linux64");
        }
        _ => skip("win64: no wine, MinGW-w64 or staged win64 binary"),
    }

    // aarch64-linux under qemu-user.
    let gcc = platforms::which("aarch64-linux-gnu-gcc");
    let qemu = platforms::which("qemu-aarch64");
    let staged = ctrl(Platform::Aarch64Linux);
    match (gcc, qemu, staged.exists()) {
        (Some(_), Some(qemu), true) => {
            let exe = dir.join("l14_driver_aarch64");
            compile_l14("aarch64-linux-gnu-gcc", &exe, &["-ldl"]);
            let mut cmd = Command::new(qemu);
            cmd.args(["-L", AARCH64_SYSROOT]).arg(&exe);
            let arm = l14_hash(cmd, &staged);
            eprintln!("L14 aarch64-linux under qemu-user: {arm}");
            assert_eq!(arm, linux, "aarch64-linux under qemu vs linux64");
        }
        _ => skip(
            "aarch64-linux: no aarch64-linux-gnu-gcc (gcc-aarch64-linux-gnu), qemu-aarch64 (qemu-user) or staged aarch64-linux binary",
        ),
    }

    // Cortex-M under qemu-system-arm: no FMU, hoverload-law itself in firmware/ (the same loop
    // in Rust), what `cargo fmu firmware` runs: the M4F (f64 in soft-float) and the M7 (f64 on
    // its double-precision FPU).
    let missing = firmware::missing_tools();
    if missing.is_empty() {
        for board in firmware::Board::ALL {
            let elf = firmware::build(&commands::root(), board).unwrap_or_else(|e| panic!("{e}"));
            let run = firmware::run_qemu(&elf, board).unwrap_or_else(|e| panic!("{e}"));
            eprintln!(
                "L14 {} (qemu-system-arm -machine {}, {:.2} s): {}",
                board.name(),
                board.machine(),
                run.elapsed.as_secs_f64(),
                run.hash
            );
            assert_eq!(run.hash, linux, "{} under qemu vs linux64", board.name());
        }
    } else {
        skip(&format!("Cortex-M: no {}", missing.join(", no ")));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
