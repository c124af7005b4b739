//! Every elementary function the models evaluate, from one implementation compiled into the
//! binary: the `libm` crate (pinned in Cargo.toml), a pure-Rust port of musl's / FreeBSD's
//! libm, never the platform's C math library (glibc on linux64, msvcrt / MinGW-w64 on win64,
//! whatever a flight computer links). So the law and the plant give the same bits on every
//! platform the FMUs are built for (issue 17): `f64::sin` and the like are calls into the host's
//! libm, whose last bits differ between platforms (glibc's and MinGW-w64's sin, exp, pow, log1p
//! are different algorithms; each is within about 1 ulp of the exact value, not the same ulp).
//!
//! `sqrt` is here too although the host's is as good: IEEE 754 requires it correctly rounded, so
//! every conforming implementation (the SSE2/NEON instruction, the `libm` crate's software
//! square root on a soft-float Cortex-M) gives the same bits; it comes from here so that the
//! law needs nothing of `std` (`f64::sqrt` is not in `core`). Basic operations (+ - * /),
//! comparisons, `abs`, `copysign`, `clamp`, `ceil` are exact or correctly rounded by IEEE 754
//! and compiled inline (Rust never contracts a*b + c into a fused multiply-add), so they stay.
//!
//! Why the last bits move against the glibc results the FMUs gave before (glibc 2.36):
//! * `sin`, `cos`: glibc's IBM Accurate Mathematical Library (dbl-64 s_sin.c, < 1 ulp since its
//!   slow correctly-rounding paths were removed) vs FreeBSD's k_sin/k_cos after __rem_pio2
//!   (< 1 ulp): both faithfully rounded, so at most 1 ulp apart.
//! * `exp`: glibc's table-driven exp (Szabolcs Nagy's, <= 0.51 ulp) vs FreeBSD e_exp.c (< 1 ulp).
//! * `ln`: glibc's table-driven log (<= 0.52 ulp) vs FreeBSD e_log.c (< 1 ulp).
//! * `powf`: glibc's table-driven pow (<= 0.52 ulp) vs FreeBSD e_pow.c (< 1 ulp, exact for
//!   representable integer powers of integers).
//! * `exp_m1`, `ln_1p`: glibc's s_expm1.c / s_log1p.c and the crate's are the same fdlibm
//!   algorithm; they may still differ where glibc's compiled code rounds an intermediate
//!   differently (both < 1 ulp).
//!
//! Each is tested against the host's (the tests below): within 1 ulp (2 for `powf`), and `sqrt`
//! bit for bit.
#![forbid(unsafe_code)]

/// sin(x), x in radians.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x), x in radians.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// e^x.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// e^x - 1, accurate near 0.
#[inline]
pub fn exp_m1(x: f64) -> f64 {
    libm::expm1(x)
}

/// Natural logarithm ln(x).
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// ln(1 + x), accurate near 0.
#[inline]
pub fn ln_1p(x: f64) -> f64 {
    libm::log1p(x)
}

/// x^y.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// The correctly rounded square root (IEEE 754): the same bits as `f64::sqrt` everywhere.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

#[cfg(test)]
mod tests {
    //! Each function against the host's `f64` method (glibc on the test machine), an independent
    //! implementation: both are within 1 ulp of the exact value (faithfully rounded), so they
    //! can differ by at most 1 ulp; `sqrt` is correctly rounded in both, so bit for bit.
    use super::*;
    use std::eprintln;

    /// Distance in units in the last place between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a:e} vs {b:e}");
        (a.abs().to_bits() as i64 - b.abs().to_bits() as i64).unsigned_abs()
    }

    /// Seeded uniform samples in [lo, hi) (the L14 generator of issue 17).
    fn samples(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        let mut x: u64 = 20261223;
        (0..n).map(move |_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((x >> 11) as f64 * (-53f64).exp2())
        })
    }

    /// Checks `ours` against `host` over `xs`: at most `max_ulp` apart; returns how many differ.
    fn within(
        name: &str,
        xs: impl Iterator<Item = f64>,
        ours: fn(f64) -> f64,
        host: fn(f64) -> f64,
        max_ulp: u64,
    ) -> usize {
        let mut differ = 0;
        let mut n = 0;
        for x in xs {
            n += 1;
            let (a, b) = (ours(x), host(x));
            let d = ulps(a, b);
            assert!(d <= max_ulp, "{name}({x:e}) = {a:e}, host {b:e}: {d} ulp");
            differ += usize::from(d != 0);
        }
        eprintln!("{name}: {differ} of {n} differ from the host's by 1 ulp");
        differ
    }

    const N: usize = 200_000;

    #[test]
    fn sin_cos_within_1_ulp_of_the_host() {
        // Angles of a flying quadrotor and the disturbance phase d_omega*t + d_phase (up to
        // 1e6 rad/s * 100 s: argument reduction included).
        for (lo, hi) in [(-4.0, 4.0), (-1e3, 1e3), (-1e8, 1e8)] {
            within("sin", samples(lo, hi, N), sin, f64::sin, 1);
            within("cos", samples(lo, hi, N), cos, f64::cos, 1);
        }
        assert_eq!(sin(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(cos(0.0), 1.0);
        assert!(sin(f64::INFINITY).is_nan() && cos(f64::NAN).is_nan());
    }

    #[test]
    fn exp_and_exp_m1_within_1_ulp_of_the_host() {
        // -x = -dt/motor_tau of the motor lag: any x >= 0, down to the underflow.
        within("exp", samples(-745.0, 0.0, N), exp, f64::exp, 1);
        within("exp", samples(-1.0, 1.0, N), exp, f64::exp, 1);
        within("exp_m1", samples(-50.0, 0.0, N), exp_m1, f64::exp_m1, 1);
        within("exp_m1", samples(-1e-3, 1e-3, N), exp_m1, f64::exp_m1, 1);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp_m1(0.0), 0.0);
    }

    #[test]
    fn logarithms_within_1_ulp_of_the_host() {
        // ln_1p(|s| + ...) of asinh for 2^-5 < |s| < 2^28, ln|s| beyond.
        within("ln_1p", samples(0.03, 1.0, N), ln_1p, f64::ln_1p, 1);
        within("ln_1p", samples(1.0, 3e8, N), ln_1p, f64::ln_1p, 1);
        within("ln", samples(2.6e8, 1e150, N), ln, f64::ln, 1);
        within("ln", samples(0.5, 2.0, N), ln, f64::ln, 1);
    }

    #[test]
    fn powf_within_1_ulp_of_the_host() {
        // b^|e'| of the learning rate (b in its range (1, 10], |e'| up to hundreds of m/s) and
        // |e|^r for non-integer r.
        let mut differ = 0;
        for (b, y) in samples(1.0, 10.0, N).zip(samples(0.0, 300.0, N)) {
            let (a, h) = (powf(b, y), b.powf(y));
            assert!(ulps(a, h) <= 1, "pow({b:e}, {y:e}) = {a:e}, host {h:e}");
            differ += usize::from(a != h);
        }
        for (x, r) in samples(0.0, 100.0, N).zip(samples(0.1, 5.0, N)) {
            let (a, h) = (powf(x, r), x.powf(r));
            assert!(ulps(a, h) <= 1, "pow({x:e}, {r:e}) = {a:e}, host {h:e}");
            differ += usize::from(a != h);
        }
        eprintln!(
            "powf: {differ} of {} differ from the host's by 1 ulp",
            2 * N
        );
        assert_eq!(powf(2.0, 10.0), 1024.0);
        assert_eq!(powf(3.0, 0.0), 1.0);
    }

    #[test]
    fn sqrt_is_the_hosts_bit_for_bit() {
        for (lo, hi) in [(0.0, 1e-300), (0.0, 1.0), (1.0, 1e300)] {
            for x in samples(lo, hi, N) {
                assert_eq!(sqrt(x).to_bits(), x.sqrt().to_bits(), "sqrt({x:e})");
            }
        }
        assert_eq!(sqrt(-0.0).to_bits(), (-0.0f64).to_bits());
        assert!(sqrt(-1.0).is_nan());
    }
}
