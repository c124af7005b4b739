//! The three-state Kalman observer of SPEC 2.i, in front of both laws: it estimates altitude,
//! vertical velocity and an acceleration bias, x = (z_hat, vz_hat, b_hat) [m, m/s, m/s2], from
//! the measured z, vz, predicted with the law's own model of the command it gave at the previous
//! sample. Plain arithmetic on `f64` only (no `std`, no allocation, no FFI): the file moves as it
//! is into a `#![no_std]` crate. No FMI here.
#![forbid(unsafe_code)]

use crate::law::BIG;

/// Which front end feeds the law (`observer` enumeration, SPEC 2.i).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observer {
    /// The Kalman filter of this file (v3 default).
    Kalman = 1,
    /// The law on the raw inputs (v2, bit for bit).
    Off = 2,
}

/// What the filter assumes of the sensors and of the vehicle (SPEC 2.i parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// sigma_z [m]: standard deviation of the altitude measurement noise (> 0).
    pub sigma_z: f64,
    /// sigma_vz [m/s]: standard deviation of the velocity measurement noise (> 0).
    pub sigma_vz: f64,
    /// q_accel [m/s^1.5]: intensity of the white acceleration the command model misses (>= 0).
    pub q_accel: f64,
    /// q_bias [m/s^2.5]: intensity of the random walk of the acceleration bias (>= 0).
    pub q_bias: f64,
}

impl Tuning {
    /// SPEC 2.i defaults (E1/E2's RTK noise 0.01 m / 0.02 m/s).
    pub const DEFAULT: Tuning = Tuning {
        sigma_z: 0.01,
        sigma_vz: 0.02,
        q_accel: 0.5,
        q_bias: 2.0,
    };
}

impl Default for Tuning {
    /// [`Tuning::DEFAULT`].
    fn default() -> Self {
        Tuning::DEFAULT
    }
}

/// The filter's state between samples (all of it goes into the FMU state).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Filter {
    /// x = (z_hat [m], vz_hat [m/s], b_hat [m/s2]).
    pub x: [f64; 3],
    /// P: covariance of x (symmetric).
    pub p: [[f64; 3]; 3],
    /// a_prev [m/s2]: the acceleration the law's model expects from the previous sample's command.
    pub a_prev: f64,
    /// h_prev [s]: the length of the previous step.
    pub h_prev: f64,
    /// A sample has been taken since initialization (or since the observer was switched on).
    pub sampled: bool,
}

/// Is `v` a number within [-BIG, BIG] (NaN is not)?
#[inline(always)]
fn within(v: f64) -> bool {
    (-BIG..=BIG).contains(&v)
}

impl Filter {
    /// The state after `fmi2ExitInitializationMode` (and while the observer is off): x = (z, vz, 0),
    /// no sample taken, so the next sample starts the filter.
    pub fn unsampled(z: f64, vz: f64) -> Filter {
        Filter {
            x: [z, vz, 0.0],
            ..Filter::default()
        }
    }

    /// The first-sample rule: x = (z, vz, 0), P = diag(sigma_z^2, sigma_vz^2, 1).
    pub fn start(&mut self, z: f64, vz: f64, t: &Tuning) {
        self.x = [z, vz, 0.0];
        self.p = [
            [t.sigma_z * t.sigma_z, 0.0, 0.0],
            [0.0, t.sigma_vz * t.sigma_vz, 0.0],
            [0.0, 0.0, 1.0],
        ];
        self.sampled = true;
    }

    /// The filter at a sample with the measurements y = (z, vz): started on the first sample,
    /// otherwise predicted over h_prev with a_prev and updated with y. Returns (z_hat, vz_hat),
    /// what the law runs on.
    ///
    /// Where the predicted covariance is not positive definite or any result is beyond
    /// [-BIG, BIG] or not a number (a step of 1e100 s, a command of 1e300 N: nothing physical),
    /// the filter restarts from the measurement by the first-sample rule, so that every output
    /// stays finite for any finite input.
    pub fn sample(&mut self, z: f64, vz: f64, t: &Tuning) -> (f64, f64) {
        if !self.sampled || !self.predict_update(z, vz, t) {
            self.start(z, vz, t);
        }
        (self.x[0], self.x[1])
    }

    /// Records what the next sample predicts with: the acceleration `a` [m/s2] of this sample's
    /// command and the length `h` [s] of the step that follows it.
    pub fn commanded(&mut self, a: f64, h: f64) {
        self.a_prev = a;
        self.h_prev = h;
    }

    /// Predict over h_prev with a_prev, then update with y = (z, vz). Returns false, leaving
    /// the state as it was, if the result is not usable (see [`Filter::sample`]).
    // Indices as the equations write them (P[i][j], K[i][0]) read better than iterator chains.
    #[allow(clippy::needless_range_loop)]
    fn predict_update(&mut self, z: f64, vz: f64, t: &Tuning) -> bool {
        let h = self.h_prev;
        let h2 = h * h / 2.0;
        let [x0, x1, x2] = self.x;
        let a = self.a_prev;
        // x- = F(h)*x + Gu(h)*a_prev, F = [[1, h, h^2/2], [0, 1, h], [0, 0, 1]], Gu = (h^2/2, h, 0).
        let xp = [x0 + h * x1 + h2 * x2 + h2 * a, x1 + h * x2 + h * a, x2];
        // F*P: row i of F times P.
        let p = &self.p;
        let mut fp = [[0.0; 3]; 3];
        for j in 0..3 {
            fp[0][j] = p[0][j] + h * p[1][j] + h2 * p[2][j];
            fp[1][j] = p[1][j] + h * p[2][j];
            fp[2][j] = p[2][j];
        }
        // P- = (F*P)*F' + Q(h), Q(h) = diag(0, q_accel^2*h, q_bias^2*h).
        let mut m = [[0.0; 3]; 3];
        for (mi, fpi) in m.iter_mut().zip(&fp) {
            mi[0] = fpi[0] + h * fpi[1] + h2 * fpi[2];
            mi[1] = fpi[1] + h * fpi[2];
            mi[2] = fpi[2];
        }
        m[1][1] += t.q_accel * t.q_accel * h;
        m[2][2] += t.q_bias * t.q_bias * h;
        // S = H*P-*H' + Rm (the upper-left 2x2 of P- plus the measurement noise).
        let s00 = m[0][0] + t.sigma_z * t.sigma_z;
        let s01 = m[0][1];
        let s10 = m[1][0];
        let s11 = m[1][1] + t.sigma_vz * t.sigma_vz;
        let det = s00 * s11 - s01 * s10;
        if !(det > 0.0 && within(det)) {
            return false;
        }
        // K = P-*H'*S^-1, S^-1 = [[s11, -s01], [-s10, s00]] / det.
        let mut k = [[0.0; 2]; 3];
        for (ki, mi) in k.iter_mut().zip(&m) {
            ki[0] = (mi[0] * s11 - mi[1] * s10) / det;
            ki[1] = (mi[1] * s00 - mi[0] * s01) / det;
        }
        // x = x- + K*(y - H*x-).
        let (r0, r1) = (z - xp[0], vz - xp[1]);
        let mut x = [0.0; 3];
        for i in 0..3 {
            x[i] = xp[i] + k[i][0] * r0 + k[i][1] * r1;
        }
        // P = (I - K*H)*P-, then P = (P + P')/2.
        let mut pn = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                pn[i][j] = m[i][j] - k[i][0] * m[0][j] - k[i][1] * m[1][j];
            }
        }
        for i in 0..3 {
            for j in i + 1..3 {
                let mean = (pn[i][j] + pn[j][i]) / 2.0;
                pn[i][j] = mean;
                pn[j][i] = mean;
            }
        }
        let usable = x.iter().all(|&v| within(v)) && pn.iter().flatten().all(|&v| within(v));
        if usable {
            self.x = x;
            self.p = pn;
        }
        usable
    }
}
