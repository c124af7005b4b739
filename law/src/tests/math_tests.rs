//! The law's math helpers of issue 12 against the std formulas they replace, and the whole LR-SMC
//! sample against a transcription of the law as it was written before them (`powf` for every
//! power, `f64::asinh`, `cos(phi)*cos(theta)` and a division by it), over many seeded random
//! inputs. Where a result changes, it changes in its last bits only, for these reasons:
//!
//! * `pow_nonneg` (|e|^r and |e|^(r-1)): an integer exponent n <= 64 is computed by binary
//!   exponentiation, rounding after every multiplication (relative error below (n-1)*2^-53; for the
//!   default r = 3: x*(x*x), two roundings), where glibc's `pow` rounds once (below 0.52 ulp).
//!   x^2 = x*x is the correctly rounded square; x^0 = 1 and x^1 = x are exact as before. Any other
//!   exponent goes to `math::powf`: bit-identical to it. (The transcription below calls the
//!   host's `f64::powf`, `f64::asinh`, `f64::cos`: since issue 17 the law's come from the `libm`
//!   crate (`hoverload_law::math`), at most 1 ulp from glibc's each, which the bounds below absorb.)
//! * `asinh` (the -k2*asinh(s) term): up to |x| = 2^-5 its Taylor series to x^9 (truncation
//!   below 2^-55, within 1 ulp of asinh); then ln_1p(|x| + x^2/(1 + sqrt(1 + x^2))), the same
//!   formula as `f64::asinh` (which writes the fraction as |x|/(hypot(1, 1/|x|) + 1/|x|)) with a
//!   different rounding of the fraction: both are within about 2 ulp of asinh, so within 4 ulp of
//!   each other; above 2^28, ln|x| + ln 2.
//! * `tilt_factor` and the division by a tilt of exactly 1: bit-identical (cos(+-0) = 1 exactly,
//!   x/1 = x).
//! * `lrsmc` evaluating the law unheld while every intermediate is within BIG, and held
//!   otherwise: bit-identical to the held evaluation `lrsmc_held` (tested below, huge inputs
//!   included).
//!
//! The law propagates these: s = e' + a*e + beta*P(e) changes by at most a few ulp of its largest
//! term (not of s itself, which may cancel to near zero), u_hat_1z by that times the slope of the
//! reaching law plus a few ulp of its own terms, the thrust by m_hat times that over the tilt.
//! The comparison below uses exactly these first-order bounds, with the 1e-12 relative.

use crate::law::{
    self, BIG, DerivativeForm, Inputs, MAX_MULTIPLIED_EXPONENT, Params, Regressor, States, asinh,
    held, pow_nonneg, powi, sat, tilt_factor,
};
use crate::math;
#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::{eprintln, format, println, vec};

/// The bound: results within 1e-12 relative of today's.
const REL: f64 = 1e-12;
/// Unit roundoff 2^-53.
const U: f64 = f64::EPSILON / 2.0;
/// Spacing of the subnormal numbers.
const SUBNORMAL_STEP: f64 = f64::from_bits(1);

/// splitmix64: a small seeded generator, so that every run checks the same inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// 10^u with u uniform in [lo, hi]: magnitudes spread over many decades.
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.uniform(lo, hi))
    }
    /// A random sign.
    fn signed(&mut self, x: f64) -> f64 {
        if self.next() & 1 == 0 { x } else { -x }
    }
    /// A signal value: mostly physical magnitudes, sometimes exactly zero, sometimes huge (the
    /// regime where the law holds its intermediates at BIG).
    fn signal(&mut self, typical: f64) -> f64 {
        match self.next() % 10 {
            0 => 0.0,
            1 => {
                let x = self.log_uniform(-300.0, 300.0);
                self.signed(x)
            }
            2 => {
                let x = self.log_uniform(-12.0, 3.0);
                self.signed(x)
            }
            _ => self.uniform(-typical, typical),
        }
    }
}

fn rel_diff(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

// ----- the helpers ---------------------------------------------------------------------------

#[test]
fn pow_nonneg_multiplies_integer_exponents_within_their_error_bound() {
    let mut rng = Rng(1);
    let mut worst = 0.0f64;
    for n in 0..=MAX_MULTIPLIED_EXPONENT {
        let r = n as f64;
        // Bound of binary exponentiation plus glibc's 0.52 ulp (1.04 U) of powf.
        let bound = (n.saturating_sub(1) as f64 + 1.1) * U;
        for _ in 0..2_000 {
            // x with x^n a normal number (and some beyond: overflow to infinity).
            let span = if n == 0 { 300.0 } else { 307.0 / r };
            let x = rng.log_uniform(-span, span * 1.01);
            let (new, old) = (pow_nonneg(x, r), x.powf(r));
            if old.is_infinite() || new.is_infinite() {
                // Overflow: both beyond f64::MAX, or within the error bound of it.
                let finite = if old.is_finite() { old } else { new };
                assert!(
                    finite.is_infinite() || finite >= f64::MAX * (1.0 - bound),
                    "x = {x:e}, n = {n}: {new:e} vs powf {old:e}"
                );
                continue;
            }
            if old < f64::MIN_POSITIVE {
                let limit = r * U * f64::MIN_POSITIVE + 2.0 * SUBNORMAL_STEP;
                assert!(
                    (new - old).abs() <= limit,
                    "x = {x:e}, n = {n}: {new:e} vs powf {old:e}"
                );
                continue;
            }
            let d = rel_diff(new, old);
            worst = worst.max(d / bound);
            assert!(
                d <= bound,
                "x = {x:e}, n = {n}: {new:e} vs powf {old:e}, relative {d:e} > {bound:e}"
            );
        }
    }
    // Exact cases: x^0 = 1 (NaN too, like powf), x^1 = x, x^2 is the correctly rounded x*x.
    for x in [0.0, 1e-300, 0.1, 1.0, 3.7, 1e150, f64::INFINITY, f64::NAN] {
        assert_eq!(pow_nonneg(x, 0.0), 1.0);
        assert_eq!(pow_nonneg(x, 1.0).to_bits(), x.to_bits());
        assert_eq!(pow_nonneg(x, 2.0).to_bits(), (x * x).to_bits());
    }
    assert_eq!(pow_nonneg(2.0, 3.0), 8.0);
    assert_eq!(pow_nonneg(0.5, 10.0), 1.0 / 1024.0);
    eprintln!("pow_nonneg: worst relative difference {worst:.2} of its bound");
}

#[test]
fn pow_nonneg_keeps_powf_for_every_other_exponent() {
    let mut rng = Rng(2);
    let others = [
        1.0 / 3.0,
        -2.0 / 3.0,
        0.5,
        2.5,
        -1.0,
        -3.0,
        65.0,
        1e6,
        1e-300,
        f64::NAN,
        f64::INFINITY,
    ];
    for r in others {
        for _ in 0..1_000 {
            let x = rng.log_uniform(-30.0, 30.0);
            assert_eq!(
                pow_nonneg(x, r).to_bits(),
                math::powf(x, r).to_bits(),
                "x = {x:e}, r = {r}"
            );
        }
    }
}

#[test]
fn powi_is_binary_exponentiation() {
    // Independent products, in the order of the squarings.
    let x = 1.1f64;
    assert_eq!(powi(x, 3), x * (x * x));
    assert_eq!(powi(x, 5), x * ((x * x) * (x * x)));
    assert_eq!(powi(x, 6), (x * x) * ((x * x) * (x * x)));
    assert_eq!(powi(x, 0), 1.0);
    assert_eq!(powi(f64::NAN, 0), 1.0);
}

#[test]
fn asinh_agrees_with_std_within_4_ulp() {
    let mut rng = Rng(3);
    let mut worst = 0.0f64;
    for i in 0..400_000 {
        let x = match i % 4 {
            0 => rng.log_uniform(-320.0, 308.0),
            1 => rng.log_uniform(-9.0, 9.0),
            2 => rng.uniform(0.0, 4.0),
            _ => rng.log_uniform(7.0, 10.0), // around the 2^28 switch
        };
        let x = rng.signed(x);
        let (new, old) = (asinh(x), x.asinh());
        let ulp = f64::EPSILON * old.abs();
        let d = (new - old).abs();
        worst = worst.max(d / ulp.max(f64::MIN_POSITIVE));
        assert!(
            d <= 4.0 * ulp || d == 0.0,
            "asinh({x:e}) = {new:e}, std {old:e} ({} ulp)",
            d / ulp
        );
        assert_eq!(asinh(-x).to_bits(), (-new).to_bits(), "odd at {x:e}");
    }
    eprintln!("asinh: worst difference from f64::asinh {worst:.2} ulp");
}

#[test]
fn asinh_series_near_zero_is_within_2_ulp_of_std() {
    // The boundary layer |x| <= 2^-5 (and just beyond), where the Taylor series replaces ln_1p.
    let mut rng = Rng(6);
    let mut worst = 0.0f64;
    for i in 0..200_000 {
        let x = if i % 2 == 0 {
            rng.uniform(0.0, 0.04)
        } else {
            rng.log_uniform(-8.0, -1.4)
        };
        let (new, old) = (asinh(x), x.asinh());
        let ulp = f64::EPSILON * old.abs();
        worst = worst.max((new - old).abs() / ulp.max(f64::MIN_POSITIVE));
        assert!(
            (new - old).abs() <= 2.0 * ulp,
            "asinh({x:e}): {new:e} vs {old:e}"
        );
    }
    eprintln!("asinh near zero: worst difference from f64::asinh {worst:.2} ulp");
}

#[test]
fn asinh_special_values_and_known_points() {
    assert_eq!(asinh(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(asinh(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(asinh(f64::INFINITY), f64::INFINITY);
    assert_eq!(asinh(f64::NEG_INFINITY), f64::NEG_INFINITY);
    assert!(asinh(f64::NAN).is_nan());
    // Tiny arguments: asinh(x) = x to double precision (and exactly for subnormals).
    assert_eq!(asinh(1e-20), 1e-20);
    assert_eq!(asinh(-5e-320), -5e-320);
    // asinh(x) = ln(x + sqrt(x^2 + 1)) at points where it is known independently.
    let close = |a: f64, b: f64| assert!(rel_diff(a, b) <= 4.0 * f64::EPSILON, "{a} vs {b}");
    close(asinh(0.75), 2f64.ln()); // 0.75 + sqrt(0.5625 + 1) = 2
    close(asinh(4.0 / 3.0), 3f64.ln()); // 4/3 + 5/3 = 3
    close(asinh(-2.4), -5f64.ln()); // 2.4 + 2.6 = 5
    close(asinh(1e150), 150.0 * 10f64.ln() + 2f64.ln()); // the law's held extreme
    close(asinh(f64::MAX), f64::MAX.ln() + 2f64.ln());
}

/// The learning rate exp(|e'|*ln b) - 1 against pow(b, |e'|) - 1 with the host's `pow` (glibc,
/// an independent implementation): b^|e'| within (3|x| + 4)*2^-53 relative, x = |e'|*ln b (ln b
/// within 1 ulp, 2^-52 relative, and the product's rounding, 2^-53: an absolute error of x up to
/// 3|x|*2^-53, which exp turns into that relative error; plus 1 ulp each of exp and of pow),
/// which stays below 1e-12 relative up to where b^|e'| passes BIG (|x| < 345.4) and is held.
#[test]
fn learning_rate_is_b_to_the_speed_within_its_bound() {
    let mut rng = Rng(11);
    let mut worst = 0.0f64;
    let mut differ = 0usize;
    const N: usize = 300_000;
    for i in 0..N {
        let b = match i % 4 {
            0 => 3.0,
            1 => rng.uniform(1.0, 10.0),
            2 => rng.uniform(0.0, 1.0),
            _ => rng.log_uniform(-3.0, 3.0),
        };
        let ln_b = b.ln();
        let speed = if i % 3 == 0 {
            rng.log_uniform(-12.0, 1.0)
        } else {
            rng.uniform(0.0, 345.0 / ln_b.abs().max(1e-3))
        };
        let x = speed * ln_b;
        let pow = b.powf(speed);
        let ours = law::learning_rate(speed, math::ln(b)) + 1.0;
        // Where exp(x) - 1 lost its last bits in the -1 (b^|e'| > 2), compare b^|e'| itself.
        let exact_sub = (0.5..=2.0).contains(&pow);
        let got = if exact_sub {
            ours
        } else {
            math::exp(speed * math::ln(b))
        };
        let rel = (got - pow).abs() / pow;
        let bound = (3.0 * x.abs() + 4.0) * U;
        assert!(
            rel <= bound,
            "b = {b:e}, |e'| = {speed:e}: {got:e} vs pow {pow:e} ({rel:e} > {bound:e})"
        );
        assert!(rel <= REL, "b = {b:e}, |e'| = {speed:e}: {rel:e}");
        worst = worst.max(rel);
        differ += usize::from(got != pow);
    }
    eprintln!(
        "learning rate: {differ} of {N} differ from pow; worst {worst:.1e} relative of b^|e'|"
    );
    assert!(differ > 0, "the comparison is not vacuous");
    // Exact cases: alpha(0) = 0 for any b (also b = 0, where 0*ln 0 is NaN), b = 1, b = 0.
    for b in [0.0, 0.5, 1.0, 3.0, 10.0] {
        assert_eq!(law::learning_rate(0.0, math::ln(b)).to_bits(), 0);
    }
    assert_eq!(law::learning_rate(2.5, math::ln(1.0)), 0.0);
    assert_eq!(law::learning_rate(2.5, math::ln(0.0)), -1.0);
    // The kept logarithm is recomputed when b changes, and only then.
    let mut kept = law::LnB::default();
    assert_eq!(kept.of(3.0), math::ln(3.0));
    assert_eq!(kept.of(3.0), math::ln(3.0));
    assert_eq!(kept.of(2.0), math::ln(2.0));
}

#[test]
fn tilt_factor_is_cos_times_cos_bit_for_bit() {
    let mut rng = Rng(4);
    let zeros = [0.0, -0.0];
    for phi in zeros {
        for theta in zeros {
            assert_eq!(
                tilt_factor(phi, theta).to_bits(),
                (math::cos(phi) * math::cos(theta)).to_bits()
            );
        }
    }
    for i in 0..100_000 {
        let mut phi = rng.uniform(-7.0, 7.0);
        let mut theta = rng.uniform(-7.0, 7.0);
        match i % 3 {
            0 => phi = 0.0,
            1 => theta = -0.0,
            _ => {}
        }
        assert_eq!(
            tilt_factor(phi, theta).to_bits(),
            (math::cos(phi) * math::cos(theta)).to_bits(),
            "phi = {phi}, theta = {theta}"
        );
    }
}

// ----- the whole sample against the law as written before --------------------------------------

/// The LR-SMC sample as `law::lrsmc` computed it before issue 12 (same operations, same holds),
/// with the magnitude of the terms that make up s and u_hat_1z.
struct Before {
    thrust: f64,
    s: f64,
    e: f64,
    u1z: f64,
    raw: f64,
    saturated: bool,
    tilt_floored: bool,
    s_terms: f64,
    u1z_terms: f64,
    tilt: f64,
}

fn signed_pow_before(x: f64, r: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum() * x.abs().powf(r)
    }
}

/// Default derivative form (exact) as the random parameters below use.
fn lrsmc_before(inp: &Inputs, p: &Params, st: &States) -> Before {
    let e = held(inp.z - inp.z_ref);
    let ed = held(inp.vz - inp.vz_ref);
    let abs_ed = ed.abs();
    let alpha = held(p.b.powf(abs_ed) - 1.0);
    let a = held(p.a0 + held(alpha * abs_ed));
    let r = held(p.q / p.p);
    let ae = held(a * e);
    let bp = held(p.beta * held(signed_pow_before(e, r)));
    let s = held(ed + ae + bp);
    let base = if r < 1.0 {
        e.abs().max(p.singularity_floor)
    } else {
        e.abs()
    };
    let d = held(held(held(p.beta * r) * held(base.powf(r - 1.0))) * ed);
    let k1_term = held(held(-p.k1 * s.abs().sqrt()) * sat(s, p.delta));
    let k2_term = held(p.k2 * s.asinh());
    let reach = held(k1_term - k2_term);
    let aed = held(a * ed);
    let u1z = held(held(inp.az_ref) + p.g - aed - d + reach);
    let u_put = held(held(st.m_hat * u1z) - st.d_hat);
    let tilt_raw = inp.phi.cos() * inp.theta.cos();
    let floored = tilt_raw.is_nan() || tilt_raw < p.cos_tilt_min;
    let tilt = if floored { p.cos_tilt_min } else { tilt_raw };
    let raw = u_put / tilt;
    let thrust = raw.max(p.thrust_min).min(p.thrust_max);
    Before {
        thrust,
        s,
        e,
        u1z,
        raw,
        saturated: raw < p.thrust_min || raw > p.thrust_max,
        tilt_floored: floored,
        s_terms: ed.abs() + ae.abs() + bp.abs(),
        u1z_terms: inp.az_ref.abs()
            + p.g.abs()
            + aed.abs()
            + d.abs()
            + k1_term.abs()
            + k2_term.abs(),
        tilt,
    }
}

/// Largest slope of the reaching law R(s) = -k1*|s|^(1/2)*sat(s) - k2*asinh(s) near s.
fn reach_slope(s: f64, p: &Params) -> f64 {
    let a = s.abs();
    let k1_slope = if a < p.delta {
        1.5 * a.sqrt() / p.delta
    } else {
        0.5 / a.sqrt()
    };
    p.k1 * k1_slope + p.k2
}

fn random_params(rng: &mut Rng) -> Params {
    let mut p = Params::default();
    if !rng.next().is_multiple_of(4) {
        // Around Table 2, with r = q/p integer (1..5) or not.
        p.a0 = rng.uniform(0.0, 30.0);
        p.b = rng.uniform(0.0, 6.0);
        p.beta = rng.uniform(0.0, 5.0);
        p.p = [1.0, 1.0, 2.0, 3.0][(rng.next() % 4) as usize];
        p.q = [1.0, 2.0, 3.0, 5.0, 1.5][(rng.next() % 5) as usize];
        p.delta = rng.log_uniform(-1.5, 1.0);
        p.k1 = rng.uniform(0.0, 20.0);
        p.k2 = rng.uniform(0.0, 20.0);
        p.g = rng.uniform(0.0, 20.0);
        p.thrust_max = rng.log_uniform(0.0, 6.0);
        p.thrust_min = if rng.next().is_multiple_of(2) {
            0.0
        } else {
            -p.thrust_max
        };
        p.cos_tilt_min = rng.uniform(1e-3, 1.0);
    }
    p
}

fn random_inputs(rng: &mut Rng) -> Inputs {
    let angle = |rng: &mut Rng| match rng.next() % 3 {
        0 => 0.0,
        1 => rng.uniform(-0.5, 0.5),
        _ => rng.uniform(-4.0, 4.0),
    };
    Inputs {
        z: rng.signal(20.0),
        vz: rng.signal(10.0),
        z_ref: rng.signal(20.0),
        vz_ref: rng.signal(5.0),
        az_ref: rng.signal(20.0),
        phi: angle(rng),
        theta: angle(rng),
    }
}

#[test]
fn lrsmc_sample_stays_within_1e_12_of_the_law_as_written_before() {
    let mut rng = Rng(5);
    let (mut worst_s, mut worst_u, mut worst_t) = (0.0f64, 0.0f64, 0.0f64);
    let mut changed = 0usize;
    const N: usize = 300_000;
    for _ in 0..N {
        let p = random_params(&mut rng);
        let inp = random_inputs(&mut rng);
        let st = States {
            m_hat: rng.log_uniform(-1.3, 3.0),
            d_hat: rng.signal(20.0),
            st_integral: 0.0,
        };
        let old = lrsmc_before(&inp, &p, &st);
        let new = law::lrsmc(&inp, &p, &st);
        let ctx = || format!("inputs {inp:?}, params {p:?}, states {st:?}");

        assert_eq!(new.e.to_bits(), old.e.to_bits(), "e: {}", ctx());
        assert_eq!(new.tilt_floored, old.tilt_floored, "{}", ctx());
        assert!(new.thrust.is_finite() && new.s.is_finite() && new.u1z.is_finite());
        changed += (new.thrust.to_bits() != old.thrust.to_bits()) as usize;

        // s: a few ulp of its largest term (1e-12 relative of the terms' magnitude).
        let tol_s = REL * old.s_terms.min(BIG);
        assert!(
            (new.s - old.s).abs() <= tol_s,
            "s {} vs {}: {}",
            new.s,
            old.s,
            ctx()
        );
        worst_s = worst_s.max((new.s - old.s).abs() / old.s_terms.max(f64::MIN_POSITIVE));

        // u_hat_1z: its own terms, plus what the change of s does through R(s).
        let tol_u = REL * (old.u1z_terms + reach_slope(old.s, &p) * old.s_terms).min(BIG);
        assert!(
            (new.u1z - old.u1z).abs() <= tol_u,
            "u1z {} vs {}: {}",
            new.u1z,
            old.u1z,
            ctx()
        );
        if tol_u > 0.0 {
            worst_u = worst_u.max((new.u1z - old.u1z).abs() / tol_u * REL);
        }

        // thrust = clamp((m_hat*u1z - d_hat)/tilt): m_hat times the change of u1z, over the tilt.
        let tol_t = (st.m_hat * tol_u + REL * st.d_hat.abs()) / old.tilt;
        assert!(
            (new.thrust - old.thrust).abs() <= tol_t,
            "thrust {} vs {}: {}",
            new.thrust,
            old.thrust,
            ctx()
        );
        if tol_t > 0.0 {
            worst_t = worst_t.max((new.thrust - old.thrust).abs() / tol_t * REL);
        }
        // The saturation flag changes only for a command within that tolerance of a limit.
        if new.saturated != old.saturated {
            let edge = (old.raw - p.thrust_min)
                .abs()
                .min((old.raw - p.thrust_max).abs());
            assert!(
                edge <= tol_t,
                "saturated flipped away from a limit: {}",
                ctx()
            );
        }
    }
    eprintln!(
        "lrsmc vs before over {N} random samples: {changed} thrusts changed in their last bits; worst relative to the terms: s {worst_s:.1e}, u1z {worst_u:.1e}, thrust {worst_t:.1e} (bound {REL:e})"
    );
    // The comparison is not vacuous: the new helpers do change some results.
    assert!(changed > 0);
}

#[test]
fn lrsmc_unheld_fast_path_is_bit_identical_to_the_held_law() {
    let mut rng = Rng(7);
    let mut slow = 0usize;
    const N: usize = 300_000;
    for i in 0..N {
        let mut p = random_params(&mut rng);
        if i % 3 == 0 {
            p.derivative_form = DerivativeForm::Printed;
        }
        if i % 5 == 0 {
            p.regressor = Regressor::Command;
        }
        let inp = random_inputs(&mut rng);
        let st = States {
            m_hat: rng.log_uniform(-1.3, 3.0),
            d_hat: rng.signal(20.0),
            st_integral: 0.0,
        };
        let (fast, held) = (law::lrsmc(&inp, &p, &st), law::lrsmc_held(&inp, &p, &st));
        let bits = |x: &law::Sample| [x.thrust, x.s, x.e, x.u1z, x.rho, x.raw].map(f64::to_bits);
        assert_eq!(bits(&fast), bits(&held), "{inp:?} {p:?} {st:?}");
        assert_eq!(
            (fast.saturated, fast.tilt_floored),
            (held.saturated, held.tilt_floored)
        );
        // How often the held path was needed (some intermediate beyond BIG).
        let e = inp.z - inp.z_ref;
        slow += (e.abs() > 1e50 || (inp.vz - inp.vz_ref).abs() > 600.0) as usize;
    }
    // The random inputs reach the held regime often enough for this to test both paths.
    assert!(slow > N / 100, "only {slow} samples in the held regime");
}
