//! Fuzz the FMI 2.0 C API of the AltitudeController (see src/lib.rs for the input format).
#![no_main]

use hoverload::models::controller::AltitudeController;
use hoverload::models::probe::Probe;
use hoverload_fuzz::{Profile, run};
use libfuzzer_sys::fuzz_target;

struct Controller;
impl Profile for Controller {
    type M = AltitudeController;
    type F = Probe;
    const MAX_H: f64 = f64::INFINITY;
    const REFUSED_H: f64 = f64::INFINITY;
    const SIM_BUDGET: f64 = f64::INFINITY;
    const STEP_BUDGET: usize = 20_000;
    /// The controller promises finite outputs for any finite inputs (law.rs holds intermediate
    /// quantities at 1e150).
    fn finite_outputs() -> bool {
        true
    }
}

fuzz_target!(|data: &[u8]| run::<Controller>(data));
