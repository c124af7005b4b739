//! Closed loop L14 of issue 17 around any controller: the same loop, noise and hash as
//! `tests/c/l14_driver.c` (which flies it through the controller FMU's C ABI), so the hashes of
//! the two can be compared.
//!
//! h = 1 ms, 20,000 samples; a 2.8 kg point mass at z = 5 m, v = 0. Per sample k two draws of
//! x <- x*6364136223846793005 + 1442695040888963407 (mod 2^64, x starts at 20261223), each
//! r = (x >> 11)*2^-53; z + 0.01*(2 r1 - 1) and v + 0.02*(2 r2 - 1) are the controller's `z` and
//! `vz`; then v += h*(thrust/2.8 - 9.8), z += h*v. The hash is FNV-1a 64 (offset
//! 14695981039346656037, prime 1099511628211) over the little-endian bytes of (thrust, m_hat,
//! d_hat) of every sample. Only + - * / on f64 here (Rust never contracts them into fused
//! multiply-adds), each correctly rounded: the loop's own arithmetic is the C driver's.

/// Sample period h, s.
pub const H: f64 = 1e-3;
/// Number of samples.
pub const SAMPLES: u32 = 20_000;
/// The point mass, kg.
const MASS: f64 = 2.8;
/// Gravity of L14's point mass, m/s².
const G: f64 = 9.8;
/// The altitude the loop starts at and holds (`z_ref`), m.
pub const Z_REF: f64 = 5.0;

/// What one L14 flight ends with.
pub struct Flight {
    /// FNV-1a 64 of every sample's (thrust, m_hat, d_hat).
    pub hash: u64,
    /// Altitude after the last sample, m.
    pub z: f64,
    /// Vertical velocity after the last sample, m/s.
    pub v: f64,
}

/// The generator of L14's measurement noise.
struct Lcg(u64);

impl Lcg {
    /// One draw: r in [0, 1).
    fn draw(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0) // 2^-53
    }
}

/// FNV-1a 64 of `hash` continued over the little-endian bytes of `x`.
fn fnv1a(mut hash: u64, x: f64) -> u64 {
    for byte in x.to_le_bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(1_099_511_628_211);
    }
    hash
}

/// Fly L14: `sample(k, z, vz)` is the controller's sample k at t = k*h on the measured altitude
/// z (m) and vertical velocity vz (m/s); it returns (thrust N, m_hat kg, d_hat m/s²).
pub fn fly(mut sample: impl FnMut(u32, f64, f64) -> [f64; 3]) -> Flight {
    let mut noise = Lcg(20_261_223);
    let (mut z, mut v) = (Z_REF, 0.0);
    let mut hash: u64 = 14_695_981_039_346_656_037;
    for k in 0..SAMPLES {
        let (r1, r2) = (noise.draw(), noise.draw());
        let z_measured = z + 0.01 * (2.0 * r1 - 1.0);
        let v_measured = v + 0.02 * (2.0 * r2 - 1.0);
        let out = sample(k, z_measured, v_measured);
        for y in out {
            hash = fnv1a(hash, y);
        }
        v += H * (out[0] / MASS - G);
        z += H * v;
    }
    Flight { hash, z, v }
}
