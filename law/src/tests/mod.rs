//! The law's unit tests (they need `std`: the hand computations use the host's `f64` methods as
//! independent references, and proptest).
mod estimator_tests;
mod law_tests;
mod math_tests;
mod observer_tests;
mod params_tests;
