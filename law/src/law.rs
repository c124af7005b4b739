//! The control laws of SPEC section 1 as plain functions: the learning-rate sliding-mode law
//! (LR-SMC, eqs. 4-10, 19, 21, 28), its estimator (eq. 26 with the gating and projection of
//! SPEC 2.e, the regressor of SPEC 2.h and the anti-windup of SPEC 2.g) and the super-twisting
//! baseline (eq. 29, its integral held by the same anti-windup rule), and what the observer of
//! SPEC 2.i ([`super::observer`]) predicts with: the acceleration of the command just given.
//! No FMI here.
#![forbid(unsafe_code)]

use crate::math;
use crate::observer::{Observer, Tuning};
use core::cell::Cell;

/// Which law computes the thrust (`law` enumeration).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    LrSmc = 1,
    StSmc = 2,
}

/// Form of the derivative of the power term (`derivative_form`, SPEC 2.b).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeForm {
    /// beta*r*|e|^(r-1)*e', the true time derivative of beta*P(e).
    Exact = 1,
    /// beta*r*P(e)*e', as eqs. 15/21 print it.
    Printed = 2,
}

/// When eq. 26 integrates (`adaptation`, SPEC 2.e).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Adaptation {
    /// Only while |s| <= delta.
    BoundaryLayer = 1,
    /// Always (the paper as printed).
    Always = 2,
    /// Never: the estimates stay at their start values.
    Off = 3,
}

/// What a thrust limit does to the estimators (`anti_windup`, SPEC 2.g).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AntiWindup {
    /// Hold the estimates (LR-SMC: m_hat, d_hat; ST-SMC: I) over a step where the unclamped
    /// command is beyond a limit and their update would push it further beyond (v2 default).
    Freeze = 1,
    /// Integrate whatever the limit (v1).
    Off = 2,
}

/// The regressor rho of the mass law m_hat' = -gamma2*s*rho (`regressor`, SPEC 2.h).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regressor {
    /// rho = g + az_ref, the regressor on the reference trajectory (v2 default; noise-free).
    Desired = 1,
    /// rho = u_hat_1z, eq. 26 as printed (v1; biased upward by sensor noise).
    Command = 2,
}

/// Each switch's items as the FMU's enumeration types declare them: its name, its description,
/// and per variant the item name, its code (the `= n` of the variant) and a description.
macro_rules! items {
    ($($t:ident $name:literal $description:literal { $($v:ident $item:literal $what:literal,)+ })+) => {$(
        impl $t {
            /// The enumeration type's name.
            pub const TYPE_NAME: &'static str = $name;
            /// What the switch selects.
            pub const DESCRIPTION: &'static str = $description;
            /// (item name, code, description) of every variant.
            pub const ITEMS: &'static [(&'static str, i32, &'static str)] =
                &[$(($item, $t::$v as i32, $what)),+];

            /// The variant of code `code` (`None`: no item).
            pub const fn from_code(code: i32) -> Option<$t> {
                $(if code == $t::$v as i32 {
                    return Some($t::$v);
                })+
                None
            }

            /// Its code.
            pub const fn code(self) -> i32 {
                self as i32
            }
        }
    )+};
}

items! {
    Law "Law" "Control law computing the thrust" {
        LrSmc "lrsmc" "Learning-rate sliding-mode control with mass and disturbance estimation (the paper's controller)",
        StSmc "stsmc" "Super-twisting sliding-mode baseline with fixed nominal mass (eq. 29)",
    }
    DerivativeForm "DerivativeForm" "Form of the time derivative of the power term beta*P(e)" {
        Exact "exact" "beta*r*|e|^(r-1)*e', the true derivative (default)",
        Printed "printed" "beta*r*e^r*e' as eqs. 15/21 print it (diverges on reference steps)",
    }
    Adaptation "Adaptation" "When the estimator of eq. 26 integrates" {
        BoundaryLayer "boundary_layer" "Only while |s| <= delta (default)",
        Always "always" "Always, the paper as printed (diverges on reference steps)",
        Off "off" "Never: m_hat and d_hat stay at their start values",
    }
    AntiWindup "AntiWindup" "What a thrust limit does to the estimators (m_hat, d_hat; the super-twisting integral)" {
        Freeze "freeze" "Hold them over a step where the unlimited command is beyond a limit and their update would push it further (default)",
        Off "off" "Integrate whatever the limit (v1; winds up at a limit)",
    }
    Regressor "Regressor" "Regressor rho of the mass law m_hat' = -gamma2*s*rho" {
        Desired "desired" "rho = g + az_ref, on the reference trajectory: unbiased by sensor noise (default)",
        Command "command" "rho = u_hat_1z, eq. 26 as printed (v1; sensor noise makes m_hat drift up)",
    }
    Observer "Observer" "State observer in front of the law: what z and vz the law runs on" {
        Kalman "kalman" "Three-state Kalman filter (altitude, vertical velocity, acceleration bias) predicted with the law's own command (default)",
        Off "off" "The law on the measured z and vz (v2; for a master that already feeds filtered estimates)",
    }
}

/// The controller's measured and commanded signals at one sample (SI units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// Measured altitude z [m] (up positive).
    pub z: f64,
    /// Measured vertical velocity vz [m/s].
    pub vz: f64,
    /// Reference altitude z_ref [m].
    pub z_ref: f64,
    /// Reference vertical velocity vz_ref [m/s].
    pub vz_ref: f64,
    /// Reference vertical acceleration az_ref [m/s2] (feed-forward, the paper's z_d'').
    pub az_ref: f64,
    /// Roll angle phi [rad].
    pub phi: f64,
    /// Pitch angle theta [rad].
    pub theta: f64,
}

/// Parameters of both laws (Table 2 of the paper and SPEC section 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub law: Law,
    /// a0 [1/s]: constant part of the learning-rate coefficient a (eq. 5).
    pub a0: f64,
    /// b [-]: base of the learning rate alpha = b^|e'| - 1 (eq. 5).
    pub b: f64,
    /// beta [1/s]: gain of the power term of the surface (eq. 4).
    pub beta: f64,
    /// p, q [-]: exponent r = q/p of the power term (SPEC 2.a).
    pub p: f64,
    pub q: f64,
    /// delta [m/s]: boundary-layer thickness of sat(s) (eq. 10).
    pub delta: f64,
    /// k1 [m^0.5/s^1.5], k2 [m/s2]: reaching-law gains (eq. 9).
    pub k1: f64,
    pub k2: f64,
    /// gamma1 [N.s/m], gamma2 [kg.s/m2]: adaptation gains of d_hat and m_hat (eq. 26).
    pub gamma1: f64,
    pub gamma2: f64,
    /// g [m/s2]: gravitational acceleration.
    pub g: f64,
    /// m_hat_start [kg], d_hat_start [N]: the estimates at initialization.
    pub m_hat_start: f64,
    pub d_hat_start: f64,
    /// m_hat_min, m_hat_max [kg]: projection bounds of m_hat.
    pub m_hat_min: f64,
    pub m_hat_max: f64,
    pub derivative_form: DerivativeForm,
    pub adaptation: Adaptation,
    pub anti_windup: AntiWindup,
    pub regressor: Regressor,
    /// singularity_floor [m]: floor of |e| in |e|^(r-1) when r < 1.
    pub singularity_floor: f64,
    /// beta_st [1/s], k3 [m^0.5/s^1.5], k4 [m/s2 per s]: super-twisting gains (eq. 29).
    pub beta_st: f64,
    pub k3: f64,
    pub k4: f64,
    /// m_nominal [kg]: the mass the super-twisting baseline assumes.
    pub m_nominal: f64,
    /// thrust_min, thrust_max [N]: limits of the commanded thrust.
    pub thrust_min: f64,
    pub thrust_max: f64,
    /// cos_tilt_min [-]: floor of cos(phi)cos(theta) in the tilt compensation.
    pub cos_tilt_min: f64,
    /// The front end that feeds z, vz to the law (SPEC 2.i).
    pub observer: Observer,
    /// sigma_z, sigma_vz, q_accel, q_bias of the observer (SPEC 2.i).
    pub tuning: Tuning,
}

impl Params {
    /// The paper's Table 2 and SPEC defaults (the FMU's start values).
    pub const DEFAULT: Params = Params {
        law: Law::LrSmc,
        a0: 10.0,
        b: 3.0,
        beta: 1.5,
        p: 1.0,
        q: 3.0,
        delta: 1.0,
        k1: 7.5,
        k2: 8.0,
        gamma1: 1.5,
        gamma2: 2.0,
        g: 9.8,
        m_hat_start: 2.0,
        d_hat_start: 0.0,
        m_hat_min: 0.05,
        m_hat_max: 1000.0,
        derivative_form: DerivativeForm::Exact,
        adaptation: Adaptation::BoundaryLayer,
        anti_windup: AntiWindup::Freeze,
        regressor: Regressor::Desired,
        singularity_floor: 1e-3,
        beta_st: 1.25,
        k3: 3.5,
        k4: 6.0,
        m_nominal: 2.0,
        thrust_min: 0.0,
        thrust_max: 1e6,
        cos_tilt_min: 0.5,
        observer: Observer::Kalman,
        tuning: Tuning::DEFAULT,
    };
}

impl Default for Params {
    /// [`Params::DEFAULT`].
    fn default() -> Self {
        Params::DEFAULT
    }
}

/// The estimator and integrator states advanced between samples.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct States {
    /// m_hat [kg]: estimated mass (in truth the total thrust bias, SPEC 2.d).
    pub m_hat: f64,
    /// d_hat [N]: estimated vertical disturbance force.
    pub d_hat: f64,
    /// I [s]: integral of sign(s) of the super-twisting law.
    pub st_integral: f64,
}

/// What one sample computes (the held outputs and what the state update needs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    /// thrust [N] after tilt compensation and limits.
    pub thrust: f64,
    /// s [m/s]: the sliding variable of the selected law.
    pub s: f64,
    /// e [m]: altitude error z - z_ref.
    pub e: f64,
    /// u_hat_1z [m/s2]: the specific-force command of eq. 19 (LR-SMC only; 0 for ST-SMC).
    pub u1z: f64,
    /// rho [m/s2]: the regressor of the mass law (SPEC 2.h; LR-SMC only; 0 for ST-SMC).
    pub rho: f64,
    /// T [N]: the command after tilt compensation, before the limits (SPEC 2.g).
    pub raw: f64,
    /// The tilt factor the command was divided by: cos(phi)cos(theta), floored at cos_tilt_min.
    pub tilt: f64,
    /// The unclamped command was outside [thrust_min, thrust_max].
    pub saturated: bool,
    /// cos(phi)cos(theta) was below cos_tilt_min and the floor was used.
    pub tilt_floored: bool,
}

/// Magnitude beyond which intermediate quantities are held (f64 overflows near 1.8e308). Any two
/// held quantities multiply to a finite number, so no `inf - inf` or `inf * 0` can arise and every
/// output stays finite for any finite input. Far above anything physical: where no quantity
/// exceeds it, the laws are evaluated exactly as written.
pub const BIG: f64 = 1e150;

/// `x` held to [-BIG, BIG] (NaN cannot reach here: every operand is finite and held).
pub fn held(x: f64) -> f64 {
    x.clamp(-BIG, BIG)
}

/// Largest exponent [`pow_nonneg`] computes by repeated multiplication. x^n by binary
/// exponentiation carries a relative rounding error below (n - 1) * 2^-53 (each squaring doubles
/// the error of its operand and adds one rounding): below 7e-15 for n <= 64, and 2 roundings for
/// the default r = 3, against a faithfully rounded `pow` ([`math::powf`]: below 1 ulp).
pub const MAX_MULTIPLIED_EXPONENT: u32 = 64;

/// x^r for x >= 0 (|e|^r and |e|^(r-1) of the law). An integer exponent 0..=64 (r = q/p = 3 and
/// r - 1 = 2 by default) is computed by binary exponentiation ([`powi`], what `f64::powi` does,
/// inlined): two multiplications instead of a `pow` call. Any other exponent goes to
/// [`math::powf`]. Where the result is a normal number it agrees with `pow` within the bound of
/// [`MAX_MULTIPLIED_EXPONENT`]; where it underflows into the subnormal range the two differ by at
/// most a few subnormal steps (about 5e-324 each).
#[inline]
pub fn pow_nonneg(x: f64, r: f64) -> f64 {
    // `as u32` saturates (NaN -> 0); the round trip is exact only for an integer in range.
    let n = r as u32;
    if n as f64 == r && n <= MAX_MULTIPLIED_EXPONENT {
        powi(x, n)
    } else {
        math::powf(x, r)
    }
}

/// x^n by binary exponentiation: the squarings x, x^2, x^4, ... multiplied into the product
/// where n has a 1 bit, in the order of compiler-rt's `__powidf2` (so x^2 is `x*x`, x^3 is
/// `x*(x*x)`, and x^0 = 1 for every x, like `powf`).
#[inline]
pub fn powi(mut x: f64, mut n: u32) -> f64 {
    let mut acc = 1.0;
    loop {
        if n & 1 == 1 {
            acc *= x;
        }
        n >>= 1;
        if n == 0 {
            return acc;
        }
        x *= x;
    }
}

/// Sign-preserving real power sign(x)*|x|^r.
#[inline]
pub fn signed_pow(x: f64, r: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum() * pow_nonneg(x.abs(), r)
    }
}

/// Below 2^28, asinh(x) = ln_1p(|x| + x^2/(1 + sqrt(1 + x^2))) needs no care; above it
/// sqrt(1 + x^2) = |x| to double precision and x^2 would overflow from 1.3e154.
const ASINH_LARGE: f64 = (1u64 << 28) as f64;

/// Up to 2^-5, [`asinh_near_zero`]'s series is exact to double precision.
const ASINH_SERIES: f64 = 0.03125;

/// asinh(x) for |x| <= 2^-5 by its Taylor series x - x^3/6 + 3x^5/40 - 15x^7/336 + 105x^9/3456,
/// Horner in x^2 (no `ln_1p` call: the boundary layer of the sliding variable, where s lives in
/// hover, gets the thrust a few nanoseconds earlier). The first omitted term, 945x^11/42240,
/// is below 2^-55 of the result; the correction after x is below 2^-12 of it, so its rounding
/// does not show: the result is within 1 ulp of asinh(x).
#[inline]
fn asinh_near_zero(ax: f64) -> f64 {
    let x2 = ax * ax;
    let p = (((105.0 / 3456.0) * x2 - 15.0 / 336.0) * x2 + 3.0 / 40.0) * x2 - 1.0 / 6.0;
    ax + ax * (x2 * p)
}

/// asinh(x) with at most one logarithm ([`math`]), where `f64::asinh` calls `hypot` and `ln_1p`:
/// the series of [`asinh_near_zero`] up to 2^-5, then sign(x)*ln_1p(|x| + x^2/(1 + sqrt(1 + x^2))),
/// the form C libraries use near zero (no cancellation: x^2/(1 + sqrt(1 + x^2)) is
/// sqrt(1 + x^2) - 1 computed without subtracting), and ln|x| + ln 2 for |x| >= 2^28, where the
/// neglected term is below 2^-58 of the result. Within a few ulp of `f64::asinh` (which
/// evaluates the same ln_1p form through `hypot`); odd, asinh(+-0) = +-0, NaN for NaN, +-inf
/// for +-inf.
#[inline]
pub fn asinh(x: f64) -> f64 {
    let ax = x.abs();
    let y = if ax <= ASINH_SERIES {
        asinh_near_zero(ax)
    } else if ax < ASINH_LARGE {
        let x2 = ax * ax;
        math::ln_1p(ax + x2 / (1.0 + math::sqrt(1.0 + x2)))
    } else {
        math::ln(ax) + core::f64::consts::LN_2
    };
    y.copysign(x)
}

/// sat(s) of eq. 10: s/delta clamped to [-1, 1].
pub fn sat(s: f64, delta: f64) -> f64 {
    (s / delta).clamp(-1.0, 1.0)
}

/// sign with sign(0) = 0.
pub fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// cos(phi)*cos(theta). Level flight (both angles exactly zero, the common case of an
/// altitude-only loop) gives exactly 1 without calling `cos` twice: cos(+-0) = 1 exactly.
#[inline]
pub fn tilt_factor(phi: f64, theta: f64) -> f64 {
    if phi == 0.0 && theta == 0.0 {
        1.0
    } else {
        math::cos(phi) * math::cos(theta)
    }
}

/// force / tilt, skipping the division by a tilt of exactly 1 (x / 1 = x exactly).
#[inline]
fn per_tilt(force: f64, tilt: f64) -> f64 {
    if tilt == 1.0 { force } else { force / tilt }
}

/// Tilt compensation and limits: returns (thrust, unclamped command T, saturated, tilt_floored,
/// the tilt used).
fn to_thrust(force: f64, inp: &Inputs, p: &Params) -> (f64, f64, bool, bool, f64) {
    let tilt_raw = tilt_factor(inp.phi, inp.theta);
    // NaN tilt (non-finite angles cannot get in, but be total) also takes the floor.
    let floored = tilt_raw.is_nan() || tilt_raw < p.cos_tilt_min;
    let tilt = if floored { p.cos_tilt_min } else { tilt_raw };
    let raw = per_tilt(force, tilt);
    // max/min rather than clamp: never panics, and a NaN command becomes thrust_min.
    let thrust = raw.max(p.thrust_min).min(p.thrust_max);
    (
        thrust,
        raw,
        raw < p.thrust_min || raw > p.thrust_max,
        floored,
        tilt,
    )
}

/// How [`lrsmc_with`] treats each intermediate quantity.
trait Hold {
    fn hold(&self, x: f64) -> f64;
}

/// Every intermediate held to [-BIG, BIG] ([`held`]).
struct Clamp;

impl Hold for Clamp {
    #[inline(always)]
    fn hold(&self, x: f64) -> f64 {
        held(x)
    }
}

/// Every intermediate left as it is, and whether all of them were within [-BIG, BIG] recorded
/// (NaN is not): then [`held`] would have changed none of them.
struct Watch {
    within: Cell<bool>,
}

impl Hold for Watch {
    #[inline(always)]
    fn hold(&self, x: f64) -> f64 {
        self.within.set(self.within.get() & (x.abs() <= BIG));
        x
    }
}

/// ln b, what the learning rate alpha = b^|e'| - 1 = exp(|e'|*ln b) - 1 ([`learning_rate`])
/// needs of b, kept between samples and recomputed only when b changes (a tuned parameter):
/// the logarithm then costs nothing per sample. A cache, not a state: it is not part of the
/// FMU state, and any two compare equal.
#[derive(Debug, Clone, Copy)]
pub struct LnB {
    /// The b whose logarithm `ln_b` is (NaN: none yet).
    b: f64,
    ln_b: f64,
}

impl Default for LnB {
    fn default() -> Self {
        LnB {
            b: f64::NAN,
            ln_b: f64::NAN,
        }
    }
}

impl PartialEq for LnB {
    fn eq(&self, _: &LnB) -> bool {
        true
    }
}

impl LnB {
    /// ln b for this `b`: the kept value when b is the same number as last time (bit for bit),
    /// else [`math::ln`] of it, kept.
    #[inline]
    pub fn of(&mut self, b: f64) -> f64 {
        if self.b.to_bits() != b.to_bits() {
            *self = LnB {
                b,
                ln_b: math::ln(b),
            };
        }
        self.ln_b
    }
}

/// The learning rate alpha = b^|e'| - 1 of eq. 5, as exp(|e'|*ln b) - 1 with `ln_b` = ln b
/// (issue 17: a `pow` per sample was the most expensive call of the tick; `exp` is about a
/// third of it and ln b is kept by [`LnB`]). alpha(0) = 0 exactly, for any b (b^0 = 1; with
/// b = 0, 0*ln 0 would be NaN); b = 0 gives -1 for |e'| > 0 as 0^|e'| does.
///
/// Against `pow(b, |e'|) - 1` the last bits move: ln b is within 1 ulp (2^-52 relative) and its
/// product with |e'| is rounded (2^-53), so the exponent x = |e'|*ln b carries an absolute error
/// up to 3*|x|*2^-53, which exp turns into a relative error of b^|e'| of that size, plus exp's
/// own (below 1 ulp), where pow is within 1 ulp of b^|e'|. Up to where b^|e'| passes [`BIG`]
/// and is held either way (|x| < 345.4) that is below 1.2e-13 relative, below issue 17's 1e-12;
/// the -1 that follows is exact where b^|e'| is in [0.5, 2] (Sterbenz) and rounds once beyond,
/// as before. Tested against the host's pow (`learning_rate_is_b_to_the_speed_within_its_bound`).
#[inline]
pub fn learning_rate(abs_ed: f64, ln_b: f64) -> f64 {
    if abs_ed == 0.0 {
        0.0
    } else {
        math::exp(abs_ed * ln_b) - 1.0
    }
}

/// The LR-SMC sample at the current inputs and estimates.
///
/// Every intermediate quantity is [`held`] (same operations in the same order, so the result is
/// bit-identical wherever no quantity exceeds [`BIG`]): b^|e'| overflows already at
/// |e'| > 646 m/s with b = 3, and a = inf times e = 0 made s and u_hat_1z NaN.
///
/// The law is first evaluated with holds that only watch ([`Watch`]): when every intermediate
/// is within BIG (anything physical), that result is the held one bit for bit, obtained without
/// a clamp on the chain of dependent operations from the inputs to the thrust (the clamps were
/// a third of its latency); otherwise the law is evaluated again, held ([`Clamp`]).
///
/// ln b is computed here; [`lrsmc_at`] takes it kept ([`LnB`]), with the same result.
pub fn lrsmc(inp: &Inputs, p: &Params, st: &States) -> Sample {
    lrsmc_at(inp, p, st, math::ln(p.b))
}

/// [`lrsmc`] with `ln_b` = ln(p.b) given (kept by the caller in an [`LnB`]).
#[inline]
pub fn lrsmc_at(inp: &Inputs, p: &Params, st: &States, ln_b: f64) -> Sample {
    let watch = Watch {
        within: Cell::new(true),
    };
    let smp = lrsmc_with(inp, p, st, ln_b, &watch);
    if watch.within.get() {
        smp
    } else {
        lrsmc_with(inp, p, st, ln_b, &Clamp)
    }
}

/// [`lrsmc`] with every intermediate held (its slow path, and the reference of its tests).
pub fn lrsmc_held(inp: &Inputs, p: &Params, st: &States) -> Sample {
    lrsmc_with(inp, p, st, math::ln(p.b), &Clamp)
}

/// The law of [`lrsmc`], written once, with the holds of `h`.
#[inline(always)]
fn lrsmc_with(inp: &Inputs, p: &Params, st: &States, ln_b: f64, h: &impl Hold) -> Sample {
    let held = |x| h.hold(x);
    let e = held(inp.z - inp.z_ref);
    let ed = held(inp.vz - inp.vz_ref);
    let abs_ed = ed.abs();
    let alpha = held(learning_rate(abs_ed, ln_b));
    let a = held(p.a0 + held(alpha * abs_ed));
    let r = held(p.q / p.p);
    let s = held(ed + held(a * e) + held(p.beta * held(signed_pow(e, r))));
    let d = match p.derivative_form {
        DerivativeForm::Exact => {
            let base = if r < 1.0 {
                e.abs().max(p.singularity_floor)
            } else {
                e.abs()
            };
            held(held(held(p.beta * r) * held(pow_nonneg(base, r - 1.0))) * ed)
        }
        DerivativeForm::Printed => held(held(held(p.beta * r) * held(signed_pow(e, r))) * ed),
    };
    let reach =
        held(held(held(-p.k1 * math::sqrt(s.abs())) * sat(s, p.delta)) - held(p.k2 * asinh(s)));
    let u1z = held(held(inp.az_ref) + p.g - held(a * ed) - d + reach);
    let u_put = held(held(st.m_hat * u1z) - st.d_hat);
    let (thrust, raw, saturated, tilt_floored, tilt) = to_thrust(u_put, inp, p);
    let rho = match p.regressor {
        Regressor::Desired => held(p.g + held(inp.az_ref)),
        Regressor::Command => u1z,
    };
    Sample {
        thrust,
        s,
        e,
        u1z,
        rho,
        raw,
        tilt,
        saturated,
        tilt_floored,
    }
}

/// The super-twisting baseline sample (eq. 29) with the integral state I.
/// Intermediate quantities are [`held`] as in [`lrsmc`].
pub fn stsmc(inp: &Inputs, p: &Params, st: &States) -> Sample {
    let e = held(inp.z - inp.z_ref);
    let ed = held(inp.vz - inp.vz_ref);
    let s = held(ed + held(p.beta_st * e));
    let acc = held(
        p.g + held(inp.az_ref)
            - held(p.beta_st * ed)
            - held(held(p.k3 * math::sqrt(s.abs())) * sign0(s))
            - held(p.k4 * st.st_integral),
    );
    let (thrust, raw, saturated, tilt_floored, tilt) = to_thrust(held(p.m_nominal * acc), inp, p);
    Sample {
        thrust,
        s,
        e,
        u1z: 0.0,
        rho: 0.0,
        raw,
        tilt,
        saturated,
        tilt_floored,
    }
}

/// The sample of the selected law.
pub fn sample(inp: &Inputs, p: &Params, st: &States) -> Sample {
    match p.law {
        Law::LrSmc => lrsmc(inp, p, st),
        Law::StSmc => stsmc(inp, p, st),
    }
}

/// [`sample`] with ln(p.b) kept in `ln_b` (LR-SMC's learning rate), the same result.
#[inline]
pub fn sample_kept(inp: &Inputs, p: &Params, st: &States, ln_b: &mut LnB) -> Sample {
    match p.law {
        Law::LrSmc => lrsmc_at(inp, p, st, ln_b.of(p.b)),
        Law::StSmc => stsmc(inp, p, st),
    }
}

/// The anti-windup rule of SPEC 2.g: is the unclamped command `raw` beyond a limit in the
/// direction `push` (the sign of the estimator's effect on the force U) would take it further?
/// Never true under `anti_windup = off`, nor within the limits, nor for `push == 0`.
pub fn winds_up(raw: f64, push: f64, p: &Params) -> bool {
    p.anti_windup == AntiWindup::Freeze
        && ((raw > p.thrust_max && push > 0.0) || (raw < p.thrust_min && push < 0.0))
}

/// Advance the states over a sample period h by one explicit Euler step from the values of the
/// sample at its start (SPEC section 1, discrete-time semantics), unless the anti-windup rule
/// holds them (SPEC 2.g). The projection of m_hat applies on every step, held or not.
pub fn advance(st: &mut States, smp: &Sample, p: &Params, h: f64) {
    match p.law {
        Law::LrSmc => {
            let adapt = match p.adaptation {
                Adaptation::BoundaryLayer => smp.s.abs() <= p.delta,
                Adaptation::Always => true,
                Adaptation::Off => false,
            };
            // push = m_hat'*u_hat_1z - d_hat' with the rates of eq. 26 (only its sign matters;
            // h > 0 leaves it unchanged). Evaluated only when a limit is reached, so the step
            // within the limits costs one comparison and is bit-identical to `off`.
            if adapt
                && !(smp.saturated
                    && winds_up(
                        smp.raw,
                        held(held(-held(p.gamma2 * smp.s) * smp.rho) * smp.u1z)
                            - held(p.gamma1 * smp.s),
                        p,
                    ))
            {
                // (h*gamma1) and (-h*gamma2*s) are held before the next product: with a huge h
                // they overflowed and inf * 0 made the estimates NaN.
                st.d_hat = held(st.d_hat + held(held(h * p.gamma1) * smp.s));
                st.m_hat = held(st.m_hat + held(held(-h * held(p.gamma2 * smp.s)) * smp.rho));
            }
            st.m_hat = st.m_hat.max(p.m_hat_min).min(p.m_hat_max);
        }
        // I pushes U by -k4*m_nominal*sign(s): push = -sign(s).
        Law::StSmc => {
            if !(smp.saturated && winds_up(smp.raw, -sign0(smp.s), p)) {
                st.st_integral = held(st.st_integral + h * sign0(smp.s));
            }
        }
    }
}

/// a_prev of SPEC 2.i: the vertical acceleration [m/s2] the law's own model expects from the
/// command of this sample, (T*tilt + d_hat)/m_hat - g, with T the thrust after the limits, tilt
/// the floored tilt factor used for it, and the m_hat, d_hat used for it (before the estimator's
/// update; super-twisting: m_nominal and 0). [`held`]: a command of 1e308 N over a mass of 1e-6 kg
/// would overflow.
pub fn commanded_acceleration(smp: &Sample, st: &States, p: &Params) -> f64 {
    let (m, d) = match p.law {
        Law::LrSmc => (st.m_hat, st.d_hat),
        Law::StSmc => (p.m_nominal, 0.0),
    };
    held((smp.thrust * smp.tilt + d) / m - p.g)
}
