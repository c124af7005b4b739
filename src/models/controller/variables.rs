//! The AltitudeController's variable table (SPEC section 3): names, value references, units,
//! start values, ranges and descriptions. The model description and the get/set dispatch are
//! both generated from this one table.
#![forbid(unsafe_code)]

use super::{ADAPTATION, AltitudeController as C, DERIVATIVE_FORM, LAW};
use crate::fmi2::Variable as V;
use crate::fmi2::Variability::{Discrete, Fixed, Tunable};

const INF: f64 = f64::INFINITY;
const POS: (f64, f64) = (0.0, INF);
const ANY: (f64, f64) = (-INF, INF);
const ALL_INPUTS: &[&str] = &["z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta"];

pub static TABLE: &[V<C>] = &[
    // inputs
    V::real_input(0, "z", "m", "Measured altitude (up positive)", |m| &mut m.inputs.z),
    V::real_input(1, "vz", "m/s", "Measured vertical velocity", |m| &mut m.inputs.vz),
    V::real_input(2, "z_ref", "m", "Reference altitude", |m| &mut m.inputs.z_ref),
    V::real_input(3, "vz_ref", "m/s", "Reference vertical velocity", |m| &mut m.inputs.vz_ref),
    V::real_input(4, "az_ref", "m/s2", "Reference vertical acceleration (feed-forward)", |m| &mut m.inputs.az_ref),
    V::real_input(5, "phi", "rad", "Roll angle, for tilt compensation", |m| &mut m.inputs.phi),
    V::real_input(6, "theta", "rad", "Pitch angle, for tilt compensation", |m| &mut m.inputs.theta),
    // outputs: the sample at the start of the last step, held over it
    V::real_output(7, "thrust", Discrete, "N", "Commanded total thrust, tilt-compensated and limited (held over the step)", ALL_INPUTS, |m| &mut m.outputs.thrust),
    V::real_output(8, "m_hat", Discrete, "kg", "Mass estimate used for the held thrust (a total thrust-bias estimate, see documentation; m_nominal under stsmc)", &[], |m| &mut m.outputs.m_hat),
    V::real_output(9, "d_hat", Discrete, "N", "Vertical disturbance estimate used for the held thrust (0 under stsmc)", &[], |m| &mut m.outputs.d_hat),
    V::real_output(10, "s", Discrete, "m/s", "Sliding variable of the selected law at the sample", &["z", "vz", "z_ref", "vz_ref"], |m| &mut m.outputs.s),
    V::real_output(11, "e", Discrete, "m", "Altitude error z - z_ref at the sample", &["z", "z_ref"], |m| &mut m.outputs.e),
    V::bool_output(12, "saturated", "The unlimited thrust command was outside [thrust_min, thrust_max]", ALL_INPUTS, |m| &mut m.outputs.saturated),
    // parameters
    V::enum_parameter(13, "law", Fixed, &LAW, 1, "Control law: lrsmc (1) or stsmc (2)", |m| &mut m.codes.law),
    V::real_parameter(14, "a0", Tunable, "1/s", 10.0, POS, "Constant part of the learning-rate coefficient a = a0 + alpha*|e'| (eq. 5)", |m| &mut m.params.a0),
    V::real_parameter(15, "b", Tunable, "1", 3.0, POS, "Base of the learning rate alpha = b^|e'| - 1 (eq. 5)", |m| &mut m.params.b),
    V::real_parameter(16, "beta", Tunable, "1/s", 1.5, POS, "Gain of the power term beta*sign(e)|e|^r of the surface (eq. 4)", |m| &mut m.params.beta),
    V::real_parameter(17, "p", Tunable, "1", 1.0, (1e-6, INF), "Denominator of the exponent r = q/p", |m| &mut m.params.p),
    V::real_parameter(18, "q", Tunable, "1", 3.0, (1e-6, INF), "Numerator of the exponent r = q/p (Table 2: r = 3)", |m| &mut m.params.q),
    V::real_parameter(19, "delta", Tunable, "m/s", 1.0, (1e-9, INF), "Boundary-layer thickness of sat(s) (eq. 10); also gates the estimator", |m| &mut m.params.delta),
    V::real_parameter(20, "k1", Tunable, "m0.5/s1.5", 7.5, POS, "Gain of the -k1*|s|^(1/2)*sat(s) reaching term (eq. 9)", |m| &mut m.params.k1),
    V::real_parameter(21, "k2", Tunable, "m/s2", 8.0, POS, "Gain of the -k2*asinh(s) reaching term (eq. 9)", |m| &mut m.params.k2),
    V::real_parameter(22, "gamma1", Tunable, "N.s/m", 1.5, POS, "Adaptation gain of d_hat: d_hat' = gamma1*s (eq. 26)", |m| &mut m.params.gamma1),
    V::real_parameter(23, "gamma2", Tunable, "kg.s/m2", 2.0, POS, "Adaptation gain of m_hat: m_hat' = -gamma2*s*u_hat_1z (eq. 26)", |m| &mut m.params.gamma2),
    V::real_parameter(24, "g", Tunable, "m/s2", 9.8, (0.0, 100.0), "Gravitational acceleration", |m| &mut m.params.g),
    V::real_parameter(25, "m_hat_start", Fixed, "kg", 2.0, (1e-6, INF), "Initial mass estimate", |m| &mut m.m_hat_start),
    V::real_parameter(26, "d_hat_start", Fixed, "N", 0.0, ANY, "Initial disturbance estimate", |m| &mut m.d_hat_start),
    V::real_parameter(27, "m_hat_min", Tunable, "kg", 0.05, (1e-6, INF), "Lower projection bound of m_hat", |m| &mut m.params.m_hat_min),
    V::real_parameter(28, "m_hat_max", Tunable, "kg", 1000.0, (1e-6, INF), "Upper projection bound of m_hat", |m| &mut m.params.m_hat_max),
    V::enum_parameter(29, "derivative_form", Tunable, &DERIVATIVE_FORM, 1, "Derivative of the power term: exact (1) or printed (2)", |m| &mut m.codes.derivative_form),
    V::enum_parameter(30, "adaptation", Tunable, &ADAPTATION, 1, "Estimator gating: boundary_layer (1), always (2) or off (3)", |m| &mut m.codes.adaptation),
    V::real_parameter(31, "singularity_floor", Tunable, "m", 1e-3, (1e-12, INF), "Floor of |e| in |e|^(r-1) when r < 1", |m| &mut m.params.singularity_floor),
    V::real_parameter(32, "beta_st", Tunable, "1/s", 1.25, POS, "Surface gain of the super-twisting baseline: s = e' + beta_st*e (eq. 29)", |m| &mut m.params.beta_st),
    V::real_parameter(33, "k3", Tunable, "m0.5/s1.5", 3.5, POS, "Gain of the -k3*|s|^(1/2)*sign(s) term of the baseline (eq. 29)", |m| &mut m.params.k3),
    V::real_parameter(34, "k4", Tunable, "m/s3", 6.0, POS, "Gain of the -k4*integral(sign(s)) term of the baseline (eq. 29)", |m| &mut m.params.k4),
    V::real_parameter(35, "m_nominal", Tunable, "kg", 2.0, (1e-6, INF), "Fixed mass assumed by the baseline (it is told nothing about the load)", |m| &mut m.params.m_nominal),
    V::real_parameter(36, "thrust_min", Tunable, "N", 0.0, ANY, "Lower thrust limit", |m| &mut m.params.thrust_min),
    V::real_parameter(37, "thrust_max", Tunable, "N", 1e6, ANY, "Upper thrust limit (default: effectively none)", |m| &mut m.params.thrust_max),
    V::real_parameter(38, "cos_tilt_min", Tunable, "1", 0.5, (1e-3, 1.0), "Floor of cos(phi)*cos(theta) in the tilt compensation", |m| &mut m.params.cos_tilt_min),
];

