//! The hand-written C baseline of the controller tick (`benches/c/bare_controller.c`, issue 12):
//! compiled here, by the benchmark itself, with the system C compiler (`$CC`, else `cc`) at
//! `-O2` into `target/bench-fixtures/libBareController.so` (rebuilt when the source is newer), then
//! loaded with dlopen like the FMU, so that both call the same libm. Nothing of this runs in
//! `cargo test` or `cargo fmu test`: benchmarks are built and run by `cargo bench` only.

use super::abi_support::{
    ComponentFn, DoStepFn, FreeInstanceFn, GetRealFn, InstantiateFn, SetRealFn,
};
use super::{AltitudeController, ControllerTicks, vr};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const SOURCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/c/bare_controller.c");
const OUT_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/target/bench-fixtures");

/// The flags a plain C FMU would be built with: optimised, position-independent, the default
/// target (no `-march`, like the Rust build), libm linked dynamically.
/// The C file's value references are the FMU's (checked by [`check_value_references`]).
const Z: u32 = 0;
const VZ: u32 = 1;
const Z_REF: u32 = 2;
const THRUST: u32 = 7;
const M_HAT: u32 = 8;
const D_HAT: u32 = 9;
const S: u32 = 10;
const M_HAT_START: u32 = 25;

/// The value references above (written in the C file's enum too) are the AltitudeController's.
fn check_value_references() {
    type C = AltitudeController;
    for (name, vr_c) in [
        ("z", Z),
        ("vz", VZ),
        ("z_ref", Z_REF),
        ("thrust", THRUST),
        ("m_hat", M_HAT),
        ("d_hat", D_HAT),
        ("s", S),
        ("m_hat_start", M_HAT_START),
        // the observer's, written only in the C file's enum (SPEC 2.i)
        ("sigma_z", 42),
        ("sigma_vz", 43),
        ("q_accel", 44),
        ("q_bias", 45),
        ("z_hat", 46),
        ("vz_hat", 47),
    ] {
        assert_eq!(
            vr::<C>(name),
            vr_c,
            "value reference of {name} moved: update bare_controller.c"
        );
    }
}

const CFLAGS: &[&str] = &["-O2", "-fPIC", "-shared", "-std=c99", "-Wall", "-Werror"];

fn newer(a: &Path, b: &Path) -> bool {
    let m = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (m(a), m(b)) {
        (Some(a), Some(b)) => a > b,
        _ => true,
    }
}

/// Compile the C baseline if needed; panics with the compiler's output if it fails.
pub fn build() -> PathBuf {
    let lib = Path::new(OUT_DIR).join("libBareController.so");
    if lib.exists() && !newer(Path::new(SOURCE), &lib) {
        return lib;
    }
    std::fs::create_dir_all(OUT_DIR).expect("create target/bench-fixtures");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let out = Command::new(&cc)
        .args(CFLAGS)
        .arg("-o")
        .arg(&lib)
        .arg(SOURCE)
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}` (set CC): {e}"));
    assert!(
        out.status.success(),
        "`{cc}` failed on {SOURCE}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    lib
}

/// The loaded C library: the six functions it has, with the FMI 2.0 signatures.
pub struct BareLib {
    _lib: libloading::Library,
    pub instantiate: InstantiateFn,
    pub free_instance: FreeInstanceFn,
    pub exit_init: ComponentFn,
    pub set_real: SetRealFn,
    pub get_real: GetRealFn,
    pub do_step: DoStepFn,
}

/// The C baseline, compiled and loaded once per process.
pub fn lib() -> &'static BareLib {
    static LIB: OnceLock<BareLib> = OnceLock::new();
    LIB.get_or_init(|| {
        check_value_references();
        let path = build();
        // SAFETY: our own fixture; its initialisers are the C runtime's.
        let lib = unsafe { libloading::Library::new(&path) }
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: declared in bare_controller.c with the FMI 2.0 signature.
                *unsafe { lib.get(concat!($name, "\0").as_bytes()) }
                    .unwrap_or_else(|e| panic!("{} lacks {}: {e}", path.display(), $name))
            };
        }
        BareLib {
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            exit_init: sym!("fmi2ExitInitializationMode"),
            set_real: sym!("fmi2SetReal"),
            get_real: sym!("fmi2GetReal"),
            do_step: sym!("fmi2DoStep"),
            _lib: lib,
        }
    })
}

/// One instance of the C baseline, driven by the same [`ControllerTicks`] as the FMU: the same
/// value references (the C file uses the FMU's), the same replayed inputs, the same three calls.
pub struct BareController {
    pub lib: &'static BareLib,
    pub ticks: ControllerTicks,
}

impl BareController {
    /// An instance at the start values with m_hat_start = 2 and the inputs of S2's hover.
    pub fn new(inputs: Vec<(f64, f64)>) -> Self {
        let lib = lib();
        let null = std::ptr::null();
        let mut ticks = ControllerTicks {
            set_real: lib.set_real,
            do_step: lib.do_step,
            get_real: lib.get_real,
            c: std::ptr::null_mut(),
            inputs,
            k: 0,
            t: 0.0,
            in_vr: [Z, VZ, Z_REF],
            out_vr: [THRUST, M_HAT, D_HAT, S],
            in_val: [0.0, 0.0, 5.0],
            out_val: [0.0; 4],
        };
        // SAFETY: the C instantiate ignores its arguments; the calls below pass arrays of the
        // lengths given and the instance it returned.
        ticks.c = unsafe {
            let c = (lib.instantiate)(null, 1, null, null, std::ptr::null(), 0, 0);
            assert!(!c.is_null(), "calloc failed in the C baseline");
            (lib.set_real)(c, [M_HAT_START].as_ptr(), 1, [2.0].as_ptr());
            (lib.set_real)(c, ticks.in_vr.as_ptr(), 3, [5.0, 0.0, 5.0].as_ptr());
            (lib.exit_init)(c);
            c
        };
        BareController { lib, ticks }
    }
}

impl Drop for BareController {
    fn drop(&mut self) {
        // SAFETY: the instance this library returned, freed once.
        unsafe { (self.lib.free_instance)(self.ticks.c) }
    }
}
