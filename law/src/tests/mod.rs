//! The law's unit tests (they need `std`: the hand computations use the host's `f64` methods as
//! independent references, and proptest).
mod controller_tests;
mod estimator_tests;
mod law_tests;
mod math_tests;
mod observer_tests;
mod params_tests;

/// Inputs from (z, vz, z_ref, vz_ref, az_ref, phi, theta), the order of SPEC section 3 (the
/// tests' tuples and proptest strategies).
fn inputs(
    (z, vz, z_ref, vz_ref, az_ref, phi, theta): (f64, f64, f64, f64, f64, f64, f64),
) -> crate::law::Inputs {
    crate::law::Inputs {
        z,
        vz,
        z_ref,
        vz_ref,
        az_ref,
        phi,
        theta,
    }
}
