//! Unit tests of the observer of SPEC 2.i: the filter against an independent computation
//! (general matrix products, a Gauss-Jordan inverse and the Joseph form, written here), its
//! steady state against the discrete Riccati equation iterated here, noise-free tracking of a
//! commanded and of a biased acceleration (physics, no tolerance but rounding), the first-sample
//! rule, what the model predicts with (a_prev, h_prev), switching the observer off and on, and
//! a property test that `observer = off` is the v2 model bit for bit.
#![allow(clippy::needless_range_loop)]

#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::{eprintln, format, println, vec};

use crate::observer::{Filter, Tuning};

type Mat = Vec<Vec<f64>>;

fn zeros(r: usize, c: usize) -> Mat {
    vec![vec![0.0; c]; r]
}

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = zeros(a.len(), b[0].len());
    for i in 0..a.len() {
        for j in 0..b[0].len() {
            c[i][j] = (0..b.len()).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn tr(a: &Mat) -> Mat {
    let mut t = zeros(a[0].len(), a.len());
    for i in 0..a.len() {
        for j in 0..a[0].len() {
            t[j][i] = a[i][j];
        }
    }
    t
}

fn add(a: &Mat, b: &Mat, sign: f64) -> Mat {
    a.iter()
        .zip(b)
        .map(|(r, s)| r.iter().zip(s).map(|(x, y)| x + sign * y).collect())
        .collect()
}

/// Inverse by Gauss-Jordan elimination with partial pivoting.
fn inv(a: &Mat) -> Mat {
    let n = a.len();
    let mut m: Mat = a
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut row = r.clone();
            row.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    for c in 0..n {
        let piv = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        m.swap(c, piv);
        let d = m[c][c];
        for x in m[c].iter_mut() {
            *x /= d;
        }
        for r in 0..n {
            if r != c {
                let f = m[r][c];
                let pivot_row = m[c].clone();
                for (x, y) in m[r].iter_mut().zip(&pivot_row) {
                    *x -= f * y;
                }
            }
        }
    }
    m.into_iter().map(|r| r[n..].to_vec()).collect()
}

fn eye(n: usize) -> Mat {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

fn f_of(h: f64) -> Mat {
    vec![
        vec![1.0, h, h * h / 2.0],
        vec![0.0, 1.0, h],
        vec![0.0, 0.0, 1.0],
    ]
}

fn q_of(h: f64, t: &Tuning) -> Mat {
    let mut q = zeros(3, 3);
    q[1][1] = t.q_accel.powi(2) * h;
    q[2][2] = t.q_bias.powi(2) * h;
    q
}

fn h_mat() -> Mat {
    vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]]
}

fn r_of(t: &Tuning) -> Mat {
    vec![vec![t.sigma_z.powi(2), 0.0], vec![0.0, t.sigma_vz.powi(2)]]
}

/// The predicted covariance P- = F P F' + Q of SPEC 2.i, with general matrices.
fn predict(p: &Mat, h: f64, t: &Tuning) -> Mat {
    let f = f_of(h);
    add(&mul(&mul(&f, p), &tr(&f)), &q_of(h, t), 1.0)
}

/// The gain K = P- H' (H P- H' + Rm)^-1 of SPEC 2.i.
fn gain(pm: &Mat, t: &Tuning) -> Mat {
    let hh = h_mat();
    let s = add(&mul(&mul(&hh, pm), &tr(&hh)), &r_of(t), 1.0);
    mul(&mul(pm, &tr(&hh)), &inv(&s))
}

/// One predict + update of SPEC 2.i, independently: x, P after the sample at y.
fn reference_step(
    x: &[f64],
    p: &Mat,
    a: f64,
    h: f64,
    y: (f64, f64),
    t: &Tuning,
) -> (Vec<f64>, Mat) {
    let f = f_of(h);
    let xm: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|k| f[i][k] * x[k]).sum::<f64>() + [h * h / 2.0, h, 0.0][i] * a)
        .collect();
    let pm = predict(p, h, t);
    let k = gain(&pm, t);
    let innov = [y.0 - xm[0], y.1 - xm[1]];
    let xn: Vec<f64> = (0..3)
        .map(|i| xm[i] + k[i][0] * innov[0] + k[i][1] * innov[1])
        .collect();
    // Joseph form (I - KH) P- (I - KH)' + K Rm K': the same P in exact arithmetic for this K.
    let ikh = add(&eye(3), &mul(&k, &h_mat()), -1.0);
    let pn = add(
        &mul(&mul(&ikh, &pm), &tr(&ikh)),
        &mul(&mul(&k, &r_of(t)), &tr(&k)),
        1.0,
    );
    (xn, pn)
}

fn as_mat(p: &[[f64; 3]; 3]) -> Mat {
    p.iter().map(|r| r.to_vec()).collect()
}

/// |actual - expected| within `rel` of the scale (for P: sqrt(P_ii*P_jj) of the expected).
#[track_caller]
fn near(actual: f64, expected: f64, scale: f64, rel: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= rel * scale,
        "{what}: actual {actual:e}, expected {expected:e}, scale {scale:e}"
    );
}

#[track_caller]
fn p_near(actual: &[[f64; 3]; 3], expected: &Mat, rel: f64, what: &str) {
    for i in 0..3 {
        for j in 0..3 {
            let scale = (expected[i][i] * expected[j][j]).sqrt();
            near(
                actual[i][j],
                expected[i][j],
                scale,
                rel,
                &format!("{what} P[{i}][{j}]"),
            );
            assert_eq!(actual[i][j], actual[j][i], "{what}: P symmetric");
        }
    }
}

/// A small seeded generator (the test's own sequences).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

#[test]
fn first_sample_starts_the_filter() {
    let t = Tuning::default();
    let mut f = Filter::unsampled(5.0, 0.25);
    assert!(!f.sampled);
    // The first sample takes the measurement itself: x = (z, vz, 0), P = diag(sz^2, svz^2, 1).
    let out = f.sample(4.5, -0.125, &t);
    assert_eq!(out, (4.5, -0.125));
    assert_eq!(f.x, [4.5, -0.125, 0.0]);
    assert_eq!(
        f.p,
        [
            [0.01 * 0.01, 0.0, 0.0],
            [0.0, 0.02 * 0.02, 0.0],
            [0.0, 0.0, 1.0]
        ]
    );
    assert!(f.sampled);
}

#[test]
fn second_sample_by_hand() {
    // From x = (0, 0, 0), P = diag(s^2, s^2, 1) with sigma_z = sigma_vz = 0.1, q = 0, h = 0.1,
    // a_prev = 1 and y = (0, 0): worked out with the scalars of SPEC 2.i.
    let t = Tuning {
        sigma_z: 0.1,
        sigma_vz: 0.1,
        q_accel: 0.0,
        q_bias: 0.0,
    };
    let mut f = Filter::unsampled(0.0, 0.0);
    f.sample(0.0, 0.0, &t);
    f.commanded(1.0, 0.1);
    // x- = (h^2/2, h, 0)*a = (0.005, 0.1, 0).
    // P- = F diag(0.01, 0.01, 1) F': P-00 = 0.01 + 0.01 h^2 + h^4/4 = 0.010125,
    // P-01 = 0.01 h + h^3/2 = 0.0015, P-11 = 0.01 + h^2 = 0.02, P-02 = h^2/2 = 0.005,
    // P-12 = h = 0.1, P-22 = 1.
    let pm = [
        [0.010125, 0.0015, 0.005],
        [0.0015, 0.02, 0.1],
        [0.005, 0.1, 1.0],
    ];
    // S = [[0.020125, 0.0015], [0.0015, 0.03]], det = 0.020125*0.03 - 0.0015^2 = 0.00060150.
    let det = 0.020125 * 0.03 - 0.0015 * 0.0015;
    let sinv = [[0.03 / det, -0.0015 / det], [-0.0015 / det, 0.020125 / det]];
    let k: Vec<[f64; 2]> = pm
        .iter()
        .map(|r| {
            [
                r[0] * sinv[0][0] + r[1] * sinv[1][0],
                r[0] * sinv[0][1] + r[1] * sinv[1][1],
            ]
        })
        .collect();
    let innov = [-0.005, -0.1];
    let xm = [0.005, 0.1, 0.0];
    let out = f.sample(0.0, 0.0, &t);
    for i in 0..3 {
        let want = xm[i] + k[i][0] * innov[0] + k[i][1] * innov[1];
        near(f.x[i], want, 1.0, 1e-14, &format!("x[{i}]"));
    }
    assert_eq!(out, (f.x[0], f.x[1]));
    // The bias estimate moves against the unexplained deceleration (y says the command did not act).
    assert!(f.x[2] < 0.0);
    for i in 0..3 {
        for j in 0..3 {
            let want = pm[i][j] - k[i][0] * pm[0][j] - k[i][1] * pm[1][j];
            near(f.p[i][j], want, 1.0, 1e-15, &format!("P[{i}][{j}]"));
        }
    }
}

#[test]
fn agrees_with_an_independent_computation_over_random_sequences() {
    let mut rng = Rng(0x0b5e_77e1);
    for case in 0..50 {
        let t = Tuning {
            sigma_z: rng.range(1e-3, 0.5),
            sigma_vz: rng.range(1e-3, 0.5),
            q_accel: rng.range(0.0, 5.0),
            q_bias: rng.range(0.0, 5.0),
        };
        let mut f = Filter::unsampled(0.0, 0.0);
        let (z0, v0) = (rng.range(-10.0, 10.0), rng.range(-2.0, 2.0));
        f.sample(z0, v0, &t);
        let mut x = vec![z0, v0, 0.0];
        let mut p = as_mat(&f.p);
        for k in 0..200 {
            let (a, h) = (rng.range(-20.0, 20.0), rng.range(1e-4, 0.05));
            let y = (rng.range(-10.0, 10.0), rng.range(-2.0, 2.0));
            f.commanded(a, h);
            let out = f.sample(y.0, y.1, &t);
            let (xr, pr) = reference_step(&x, &p, a, h, y, &t);
            let what = format!("case {case} step {k}");
            // Rounding of a few dozen operations per step, not accumulated (the filter contracts).
            for i in 0..3 {
                near(f.x[i], xr[i], xr[i].abs().max(1.0), 1e-10, &what);
            }
            p_near(&f.p, &pr, 1e-9, &what);
            assert_eq!(out, (f.x[0], f.x[1]));
            x = f.x.to_vec();
            p = as_mat(&f.p);
        }
    }
}

/// The stationary predicted covariance of the discrete Riccati equation
/// P- = F (P- - P- H' (H P- H' + R)^-1 H P-) F' + Q, iterated to its fixed point.
fn riccati_fixed_point(h: f64, t: &Tuning) -> Mat {
    let mut pm = eye(3);
    for _ in 0..200_000 {
        let k = gain(&pm, t);
        let post = add(&pm, &mul(&mul(&k, &h_mat()), &pm), -1.0);
        let next = predict(&post, h, t);
        let change = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (next[i][j] - pm[i][j]).abs() / (next[i][i] * next[j][j]).sqrt())
            .fold(0.0, f64::max);
        pm = next;
        if change < 1e-15 {
            return pm;
        }
    }
    std::panic!("the Riccati iteration did not converge");
}

#[test]
fn steady_state_is_the_riccati_solution_and_its_gain() {
    let t = Tuning::default();
    let h = 1e-3;
    // The Riccati fixed point P-, its stationary gain and posterior covariance.
    let pm_inf = riccati_fixed_point(h, &t);
    let k_inf = gain(&pm_inf, &t);
    let post_inf = add(&pm_inf, &mul(&mul(&k_inf, &h_mat()), &pm_inf), -1.0);
    // The filter run long enough at the same h converges there (P does not depend on the data).
    let mut f = Filter::unsampled(0.0, 0.0);
    let mut rng = Rng(7);
    f.sample(0.0, 0.0, &t);
    for _ in 0..60_000 {
        f.commanded(rng.range(-1.0, 1.0), h);
        f.sample(rng.range(-0.01, 0.01), rng.range(-0.02, 0.02), &t);
    }
    p_near(&f.p, &post_inf, 1e-7, "steady state");
    // The gain: one more sample with a unit innovation on z, then on vz, from a known x.
    for col in 0..2 {
        let mut g = f;
        g.x = [5.0, 0.0, 0.0];
        g.commanded(0.0, h);
        // x- = F x = (5, 0, 0); y = x- + unit innovation in component `col`.
        let y = if col == 0 { (6.0, 0.0) } else { (5.0, 1.0) };
        g.sample(y.0, y.1, &t);
        let x_minus = [5.0, 0.0, 0.0];
        for i in 0..3 {
            let gain = g.x[i] - x_minus[i];
            near(
                gain,
                k_inf[i][col],
                k_inf[i][col].abs().max(1e-3),
                1e-6,
                &format!("K[{i}][{col}]"),
            );
        }
    }
    // Sanity of the physics: the filtered altitude trusts the model more than one sample.
    assert!(k_inf[0][0] > 0.0 && k_inf[0][0] < 0.5, "{k_inf:?}");
}

#[test]
fn noise_free_commanded_acceleration_is_tracked_exactly() {
    // z(t) = z0 + v0 t + a t^2/2 with the command a known to the filter: the prediction is the
    // truth, every innovation is zero (to rounding), the bias stays 0.
    let t = Tuning::default();
    let (z0, v0, a, h) = (5.0, 0.3, -1.25, 2e-3);
    let mut f = Filter::unsampled(z0, v0);
    f.sample(z0, v0, &t);
    for k in 1..=2000 {
        f.commanded(a, h);
        let tk = k as f64 * h;
        let (z, vz) = (z0 + v0 * tk + a * tk * tk / 2.0, v0 + a * tk);
        f.sample(z, vz, &t);
        near(f.x[0], z, 1.0, 1e-10, "z_hat");
        near(f.x[1], vz, 1.0, 1e-10, "vz_hat");
        near(f.x[2], 0.0, 1.0, 1e-9, "b_hat");
    }
}

#[test]
fn an_unmodelled_constant_acceleration_is_learnt_as_the_bias() {
    // The vehicle accelerates at a + b with b = 0.7 m/s2 the command model does not know (a
    // payload, a wrong m_hat): b_hat converges to b and the estimates to the truth.
    let t = Tuning::default();
    let (a, b, h) = (0.5, 0.7, 1e-3);
    let mut f = Filter::unsampled(0.0, 0.0);
    f.sample(0.0, 0.0, &t);
    for k in 1..=20_000 {
        f.commanded(a, h);
        let tk = k as f64 * h;
        f.sample((a + b) * tk * tk / 2.0, (a + b) * tk, &t);
    }
    near(f.x[2], b, 1.0, 1e-6, "b_hat");
    let tk = 20.0;
    near(f.x[1], (a + b) * tk, 1.0, 1e-6, "vz_hat");
    near(f.x[0], (a + b) * tk * tk / 2.0, 1.0, 1e-6, "z_hat");
}

#[test]
fn noise_is_attenuated_as_the_stationary_error_covariance_says() {
    // E2's RTK noise on a hover (truth z = 5, vz = 0, no acceleration): with the stationary gain
    // K, the estimation error obeys e' = (I - K H) F e + K v, so its covariance is the fixed
    // point of Sigma = A Sigma A' + K Rm K', A = (I - K H) F (computed here); the filtered
    // rms must match it within the sampling error of a correlated series, and be below the
    // measurement noise.
    let t = Tuning::default();
    let h = 1e-3;
    let k = gain(&riccati_fixed_point(h, &t), &t);
    let a = mul(&add(&eye(3), &mul(&k, &h_mat()), -1.0), &f_of(h));
    let krk = mul(&mul(&k, &r_of(&t)), &tr(&k));
    let mut sigma = zeros(3, 3);
    for _ in 0..100_000 {
        let next = add(&mul(&mul(&a, &sigma), &tr(&a)), &krk, 1.0);
        let done = (0..3).all(|i| (next[i][i] - sigma[i][i]).abs() <= 1e-14 * next[i][i]);
        sigma = next;
        if done {
            break;
        }
    }
    let (want_z, want_v) = (sigma[0][0].sqrt(), sigma[1][1].sqrt());
    assert!(want_z < 0.01 && want_v < 0.02, "{want_z} {want_v}");
    let mut f = Filter::unsampled(5.0, 0.0);
    let mut rng = Rng(0xe2);
    let gauss = |r: &mut Rng| {
        let (u1, u2) = (r.uniform().max(1e-300), r.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    f.sample(5.0, 0.0, &t);
    let (mut se_z, mut se_v, mut n) = (0.0, 0.0, 0.0);
    for step in 0..100_000 {
        f.commanded(0.0, h);
        f.sample(5.0 + 0.01 * gauss(&mut rng), 0.02 * gauss(&mut rng), &t);
        // After the transient of the start (P converged: the steady-state test above).
        if step >= 20_000 {
            se_z += (f.x[0] - 5.0).powi(2);
            se_v += f.x[1].powi(2);
            n += 1.0;
        }
    }
    let (rz, rv) = ((se_z / n).sqrt(), (se_v / n).sqrt());
    // z_hat's error is correlated over about 1/K[0][0] (some 500) samples: 80,000 samples are
    // about 160 independent ones, a relative standard error of the rms near 6 %; vz_hat's over
    // about 2 (0.3 %). The seed is fixed; 15 % is 2.5 standard errors for z_hat.
    near(rz, want_z, want_z, 0.15, "rms z_hat error");
    near(rv, want_v, want_v, 0.15, "rms vz_hat error");
}

#[test]
fn absurd_numbers_restart_the_filter_instead_of_going_non_finite() {
    let t = Tuning::default();
    let mut f = Filter::unsampled(0.0, 0.0);
    f.sample(1.0, 0.5, &t);
    // A step of 1e200 s: F*x and P- overflow; the sample restarts from the measurement.
    f.commanded(1.0, 1e200);
    assert_eq!(f.sample(2.0, -0.5, &t), (2.0, -0.5));
    assert_eq!(f.x, [2.0, -0.5, 0.0]);
    assert!(f.p.iter().flatten().all(|v| v.is_finite()));
    // A commanded acceleration of 1e150 m/s2 with an ordinary step.
    f.commanded(1e150, 1e-3);
    let (z, vz) = f.sample(3.0, 0.0, &t);
    assert!(z.is_finite() && vz.is_finite());
    // Measurements near the largest finite numbers.
    f.commanded(0.0, 1e-3);
    let (z, vz) = f.sample(f64::MAX, -f64::MAX, &t);
    assert!(z.is_finite() && vz.is_finite());
    assert!(
        f.x.iter()
            .chain(f.p.iter().flatten())
            .all(|v| v.is_finite())
    );
}
