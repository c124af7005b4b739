//! Fuzz the Model Exchange functions of the QuadrotorPlant, FMI 2.0 and FMI 3.0 (see src/me.rs
//! for the input format and the oracles).
#![no_main]

use hoverload::models::plant::QuadrotorPlant;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| hoverload_fuzz::me::run::<QuadrotorPlant>(data));
