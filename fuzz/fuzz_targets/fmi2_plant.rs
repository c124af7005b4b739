//! Fuzz the FMI 2.0 C API of the QuadrotorPlant (see src/lib.rs for the input format).
#![no_main]

use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::{QuadrotorPlant, dynamics};
use hoverload_fuzz::{Profile, run, strict_finite};
use libfuzzer_sys::fuzz_target;

struct Plant;
impl Profile for Plant {
    type M = QuadrotorPlant;
    type F = AltitudeController;
    /// The plant's work per step is h / internal_step RK4 sub-steps (internal_step in
    /// [1e-6, 1]), up to dynamics::MAX_SUBSTEPS (about a second, far too slow for fuzzing):
    /// h up to 0.05 (at most 5e4 sub-steps) is passed, and h from 2 * MAX_SUBSTEPS s on (which
    /// the plant refuses before integrating, whatever internal_step is); in between, 0.05.
    const MAX_H: f64 = 0.05;
    const REFUSED_H: f64 = 2.0 * dynamics::MAX_SUBSTEPS as f64;
    const SIM_BUDGET: f64 = 2.0;
    const STEP_BUDGET: usize = 20_000;
    /// The plant makes no finiteness promise for its outputs with extreme parameters
    /// (HOVERLOAD_FUZZ_FINITE=1 checks it anyway, for exploration).
    fn finite_outputs() -> bool {
        strict_finite()
    }
}

fuzz_target!(|data: &[u8]| run::<Plant>(data));
