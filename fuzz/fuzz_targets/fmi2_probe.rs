//! Fuzz the FMI 2.0 C API with the Probe test model: String variables and the forced panic
//! inside fmi2DoStep (panic_at_step), which must become fmi2Fatal, never an unwind into C.
#![no_main]

use hoverload::models::controller::AltitudeController;
use hoverload::models::probe::Probe;
use hoverload_fuzz::{Profile, run};
use libfuzzer_sys::fuzz_target;
use std::sync::Once;

struct ProbeProfile;
impl Profile for ProbeProfile {
    type M = Probe;
    type F = AltitudeController;
    const MAX_H: f64 = f64::INFINITY;
    const REFUSED_H: f64 = f64::INFINITY;
    const SIM_BUDGET: f64 = f64::INFINITY;
    const STEP_BUDGET: usize = 20_000;
    fn finite_outputs() -> bool {
        false
    }
}

/// libfuzzer-sys aborts on every panic, even a caught one. Here the probe's own forced panic
/// is expected (the FMI layer must catch it); any other panic still aborts.
fn allow_forced_panic() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let strict = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let forced = info
                .payload()
                .downcast_ref::<String>()
                .is_some_and(|s| s.starts_with("forced panic at step"));
            if !forced {
                strict(info);
            }
        }));
    });
}

fuzz_target!(|data: &[u8]| {
    allow_forced_panic();
    run::<ProbeProfile>(data)
});
