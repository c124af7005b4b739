//! A Gauss-Seidel co-simulation master over the C ABI (SPEC section 4): per communication step
//! the controller samples the plant's outputs (plus optional seeded sensor noise), steps, and its
//! thrust is applied to the plant over the same step. Value references are those of the
//! generated model descriptions; `hardening_fmu_state.rs` checks them against the variable
//! tables by name.
//!
//! The master keeps no state of its own besides the step index: everything a step needs is read
//! back from the two FMUs, so a run can be continued from restored FMU states at any step.

use super::{Fnv, Instance, OK, SplitMix64};

/// AltitudeController value references (SPEC section 3 names).
pub mod cvr {
    pub const Z: u32 = 0;
    pub const VZ: u32 = 1;
    pub const Z_REF: u32 = 2;
    pub const VZ_REF: u32 = 3;
    pub const AZ_REF: u32 = 4;
    pub const PHI: u32 = 5;
    pub const THETA: u32 = 6;
    pub const THRUST: u32 = 7;
    pub const M_HAT: u32 = 8;
    pub const D_HAT: u32 = 9;
    pub const S: u32 = 10;
    pub const E: u32 = 11;
    pub const SATURATED: u32 = 12;
    pub const LAW: u32 = 13;
    pub const A0: u32 = 14;
    pub const B: u32 = 15;
    pub const BETA: u32 = 16;
    pub const P: u32 = 17;
    pub const Q: u32 = 18;
    pub const DELTA: u32 = 19;
    pub const K1: u32 = 20;
    pub const K2: u32 = 21;
    pub const GAMMA1: u32 = 22;
    pub const GAMMA2: u32 = 23;
    pub const G: u32 = 24;
    pub const M_HAT_START: u32 = 25;
    pub const D_HAT_START: u32 = 26;
    pub const M_HAT_MIN: u32 = 27;
    pub const M_HAT_MAX: u32 = 28;
    pub const DERIVATIVE_FORM: u32 = 29;
    pub const ADAPTATION: u32 = 30;
    pub const SINGULARITY_FLOOR: u32 = 31;
    pub const BETA_ST: u32 = 32;
    pub const K3: u32 = 33;
    pub const K4: u32 = 34;
    pub const M_NOMINAL: u32 = 35;
    pub const THRUST_MIN: u32 = 36;
    pub const THRUST_MAX: u32 = 37;
    pub const COS_TILT_MIN: u32 = 38;
    pub const ANTI_WINDUP: u32 = 39;
    pub const REGRESSOR: u32 = 40;
    pub const OBSERVER: u32 = 41;
    pub const SIGMA_Z: u32 = 42;
    pub const SIGMA_VZ: u32 = 43;
    pub const Q_ACCEL: u32 = 44;
    pub const Q_BIAS: u32 = 45;
    pub const Z_HAT: u32 = 46;
    pub const VZ_HAT: u32 = 47;
    /// Every constant above with its FMI name (for the drift check).
    pub const NAMES: &[(&str, u32)] = &[
        ("z", Z),
        ("vz", VZ),
        ("z_ref", Z_REF),
        ("vz_ref", VZ_REF),
        ("az_ref", AZ_REF),
        ("phi", PHI),
        ("theta", THETA),
        ("thrust", THRUST),
        ("m_hat", M_HAT),
        ("d_hat", D_HAT),
        ("s", S),
        ("e", E),
        ("saturated", SATURATED),
        ("law", LAW),
        ("a0", A0),
        ("b", B),
        ("beta", BETA),
        ("p", P),
        ("q", Q),
        ("delta", DELTA),
        ("k1", K1),
        ("k2", K2),
        ("gamma1", GAMMA1),
        ("gamma2", GAMMA2),
        ("g", G),
        ("m_hat_start", M_HAT_START),
        ("d_hat_start", D_HAT_START),
        ("m_hat_min", M_HAT_MIN),
        ("m_hat_max", M_HAT_MAX),
        ("derivative_form", DERIVATIVE_FORM),
        ("adaptation", ADAPTATION),
        ("singularity_floor", SINGULARITY_FLOOR),
        ("beta_st", BETA_ST),
        ("k3", K3),
        ("k4", K4),
        ("m_nominal", M_NOMINAL),
        ("thrust_min", THRUST_MIN),
        ("thrust_max", THRUST_MAX),
        ("cos_tilt_min", COS_TILT_MIN),
        ("anti_windup", ANTI_WINDUP),
        ("regressor", REGRESSOR),
        ("observer", OBSERVER),
        ("sigma_z", SIGMA_Z),
        ("sigma_vz", SIGMA_VZ),
        ("q_accel", Q_ACCEL),
        ("q_bias", Q_BIAS),
        ("z_hat", Z_HAT),
        ("vz_hat", VZ_HAT),
    ];
}

/// QuadrotorPlant value references (SPEC section 3 names).
pub mod pvr {
    pub const THRUST: u32 = 0;
    pub const TAU_X: u32 = 1;
    pub const TAU_Y: u32 = 2;
    pub const TAU_Z: u32 = 3;
    pub const D_EXT: u32 = 4;
    pub const X: u32 = 5;
    pub const Y: u32 = 6;
    pub const Z: u32 = 7;
    pub const VX: u32 = 8;
    pub const VY: u32 = 9;
    pub const VZ: u32 = 10;
    pub const AZ: u32 = 11;
    pub const PHI: u32 = 12;
    pub const THETA: u32 = 13;
    pub const PSI: u32 = 14;
    pub const OMEGA_X: u32 = 15;
    pub const OMEGA_Y: u32 = 16;
    pub const OMEGA_Z: u32 = 17;
    pub const MASS: u32 = 18;
    pub const D: u32 = 19;
    pub const M_START: u32 = 20;
    pub const IXX: u32 = 22;
    pub const IYY: u32 = 23;
    pub const IZZ: u32 = 24;
    pub const KD_Z: u32 = 27;
    pub const KD_PHI: u32 = 28;
    pub const KD_THETA: u32 = 29;
    pub const KD_PSI: u32 = 30;
    pub const G: u32 = 31;
    pub const Z_START: u32 = 32;
    pub const VZ_START: u32 = 33;
    pub const PHI_START: u32 = 34;
    pub const THETA_START: u32 = 35;
    pub const LOAD_TIME_1: u32 = 37;
    pub const LOAD_DELTA_1: u32 = 38;
    pub const LOAD_TIME_2: u32 = 39;
    pub const LOAD_DELTA_2: u32 = 40;
    pub const LOAD_TIME_3: u32 = 41;
    pub const LOAD_DELTA_3: u32 = 42;
    pub const D_BIAS: u32 = 45;
    pub const D_AMPLITUDE: u32 = 46;
    pub const D_OMEGA: u32 = 47;
    pub const THRUST_MAX: u32 = 49;
    pub const MOTOR_TAU: u32 = 50;
    pub const GROUND: u32 = 51;
    pub const INTERNAL_STEP: u32 = 52;
    /// Outputs, in table order.
    pub const OUTPUTS: [u32; 15] = [
        X, Y, Z, VX, VY, VZ, AZ, PHI, THETA, PSI, OMEGA_X, OMEGA_Y, OMEGA_Z, MASS, D,
    ];
    /// Every constant above with its FMI name (for the drift check).
    pub const NAMES: &[(&str, u32)] = &[
        ("thrust", THRUST),
        ("tau_x", TAU_X),
        ("tau_y", TAU_Y),
        ("tau_z", TAU_Z),
        ("d_ext", D_EXT),
        ("x", X),
        ("y", Y),
        ("z", Z),
        ("vx", VX),
        ("vy", VY),
        ("vz", VZ),
        ("az", AZ),
        ("phi", PHI),
        ("theta", THETA),
        ("psi", PSI),
        ("omega_x", OMEGA_X),
        ("omega_y", OMEGA_Y),
        ("omega_z", OMEGA_Z),
        ("mass", MASS),
        ("d", D),
        ("m_start", M_START),
        ("Ixx", IXX),
        ("Iyy", IYY),
        ("Izz", IZZ),
        ("kd_z", KD_Z),
        ("kd_phi", KD_PHI),
        ("kd_theta", KD_THETA),
        ("kd_psi", KD_PSI),
        ("g", G),
        ("z_start", Z_START),
        ("vz_start", VZ_START),
        ("phi_start", PHI_START),
        ("theta_start", THETA_START),
        ("load_time_1", LOAD_TIME_1),
        ("load_delta_1", LOAD_DELTA_1),
        ("load_time_2", LOAD_TIME_2),
        ("load_delta_2", LOAD_DELTA_2),
        ("load_time_3", LOAD_TIME_3),
        ("load_delta_3", LOAD_DELTA_3),
        ("d_bias", D_BIAS),
        ("d_amplitude", D_AMPLITUDE),
        ("d_omega", D_OMEGA),
        ("thrust_max", THRUST_MAX),
        ("motor_tau", MOTOR_TAU),
        ("ground", GROUND),
        ("internal_step", INTERNAL_STEP),
    ];
}

/// Values recorded per step: thrust, m_hat, d_hat, s, e, z_hat, vz_hat of the controller, then
/// z, vz, az, mass, d, phi, theta of the plant, as bits.
pub const REC: usize = 14;
pub type Record = [u64; REC];

/// One closed-loop scenario: the parameters and initial inputs of both FMUs (set in
/// initialization mode), the communication step, the number of steps, optional sensor noise.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: &'static str,
    pub ctrl_reals: Vec<(u32, f64)>,
    pub ctrl_ints: Vec<(u32, i32)>,
    pub plant_reals: Vec<(u32, f64)>,
    pub h: f64,
    pub steps: usize,
    /// (seed, sigma of z [m], sigma of vz [m/s]) added by the master to what the controller sees.
    pub noise: Option<(u64, f64, f64)>,
}

/// The seeded noise at step `k`: a pure function of (seed, k), so that a run continued from a
/// restored state at step k sees the same noise as the uninterrupted run.
pub fn noise_at(seed: u64, k: usize) -> (f64, f64) {
    let mut r = SplitMix64(seed ^ (k as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
    (r.normal(), r.normal())
}

impl Scenario {
    /// S2: exact hover at 5 m (z_start = 5, m_hat_start = 2, m_start = 2); +1 kg at 20 s,
    /// -0.5 kg at 40 s; 1 ms steps for `seconds`.
    pub fn s2(seconds: f64) -> Scenario {
        Scenario {
            name: "S2",
            ctrl_reals: vec![(cvr::M_HAT_START, 2.0), (cvr::Z_REF, 5.0)],
            ctrl_ints: vec![(cvr::LAW, 1)],
            plant_reals: vec![
                (pvr::M_START, 2.0),
                (pvr::Z_START, 5.0),
                (pvr::LOAD_TIME_1, 20.0),
                (pvr::LOAD_DELTA_1, 1.0),
                (pvr::LOAD_TIME_2, 40.0),
                (pvr::LOAD_DELTA_2, -0.5),
            ],
            h: 1e-3,
            steps: (seconds / 1e-3).round() as usize,
            noise: None,
        }
    }

    /// E1: the flight test. 1.3 kg vehicle + 0.5 kg take-off load the controller is not told of
    /// (plant m_start = 1.8, controller m_hat_start = 1.3), climb from rest to 5 m, +1 kg at 10 s,
    /// -1.5 kg at 30 s, thrust limit 28.8 N in both, motor_tau 0.02 s, seeded RTK noise
    /// (0.01 m, 0.02 m/s) added by the master; 1 ms steps for `seconds` (SPEC: 45 s).
    pub fn e1(seconds: f64, seed: u64) -> Scenario {
        Scenario {
            name: "E1",
            ctrl_reals: vec![
                (cvr::M_HAT_START, 1.3),
                (cvr::THRUST_MAX, 28.8),
                (cvr::Z_REF, 5.0),
            ],
            ctrl_ints: vec![(cvr::LAW, 1)],
            plant_reals: vec![
                (pvr::M_START, 1.8),
                (pvr::Z_START, 0.0),
                (pvr::THRUST_MAX, 28.8),
                (pvr::MOTOR_TAU, 0.02),
                (pvr::LOAD_TIME_1, 10.0),
                (pvr::LOAD_DELTA_1, 1.0),
                (pvr::LOAD_TIME_2, 30.0),
                (pvr::LOAD_DELTA_2, -1.5),
            ],
            h: 1e-3,
            steps: (seconds / 1e-3).round() as usize,
            noise: Some((seed, 0.01, 0.02)),
        }
    }

    fn expect(&self, what: &str, inst: &Instance, st: i32) {
        assert_eq!(
            st,
            OK,
            "{}: {what} returned {st}; log of {}:\n{}",
            self.name,
            inst.fmu.name,
            inst.log_dump()
        );
    }

    /// Set up both FMUs (setupExperiment(0), initialization mode, parameters, initial inputs
    /// from the plant's initial outputs, exitInitializationMode).
    pub fn init(&self, ctrl: &Instance, plant: &Instance) {
        self.expect(
            "plant setupExperiment",
            plant,
            plant.setup_experiment(0.0, None),
        );
        self.expect("plant enterInit", plant, plant.enter_init());
        for &(vr, v) in &self.plant_reals {
            self.expect("plant setReal", plant, plant.set_real(&[vr], &[v]));
        }
        self.expect("plant exitInit", plant, plant.exit_init());
        let mut y = [0.0; 4];
        self.expect(
            "plant getReal",
            plant,
            plant.get_real_into(&[pvr::Z, pvr::VZ, pvr::PHI, pvr::THETA], &mut y),
        );
        self.expect(
            "ctrl setupExperiment",
            ctrl,
            ctrl.setup_experiment(0.0, None),
        );
        self.expect("ctrl enterInit", ctrl, ctrl.enter_init());
        for &(vr, v) in &self.ctrl_ints {
            self.expect("ctrl setInteger", ctrl, ctrl.set_integer(&[vr], &[v]));
        }
        for &(vr, v) in &self.ctrl_reals {
            self.expect("ctrl setReal", ctrl, ctrl.set_real(&[vr], &[v]));
        }
        self.expect(
            "ctrl setReal inputs",
            ctrl,
            ctrl.set_real(&[cvr::Z, cvr::VZ, cvr::PHI, cvr::THETA], &y),
        );
        self.expect("ctrl exitInit", ctrl, ctrl.exit_init());
    }

    /// Communication step `k` (from t = k*h): controller first, then the plant.
    pub fn step(&self, ctrl: &Instance, plant: &Instance, k: usize) -> Record {
        let tc = k as f64 * self.h;
        let mut y = [0.0; 4];
        let st = plant.get_real_into(&[pvr::Z, pvr::VZ, pvr::PHI, pvr::THETA], &mut y);
        self.expect("plant getReal", plant, st);
        if let Some((seed, sz, svz)) = self.noise {
            let (nz, nvz) = noise_at(seed, k);
            y[0] += sz * nz;
            y[1] += svz * nvz;
        }
        let st = ctrl.set_real(&[cvr::Z, cvr::VZ, cvr::PHI, cvr::THETA], &y);
        self.expect("ctrl setReal", ctrl, st);
        let st = ctrl.do_step(tc, self.h);
        if st != OK {
            self.expect(&format!("ctrl doStep {k} at t = {tc}"), ctrl, st);
        }
        let mut u = [0.0; 7];
        let st = ctrl.get_real_into(
            &[
                cvr::THRUST,
                cvr::M_HAT,
                cvr::D_HAT,
                cvr::S,
                cvr::E,
                cvr::Z_HAT,
                cvr::VZ_HAT,
            ],
            &mut u,
        );
        self.expect("ctrl getReal", ctrl, st);
        let st = plant.set_real(&[pvr::THRUST], &u[..1]);
        self.expect("plant setReal", plant, st);
        let st = plant.do_step(tc, self.h);
        if st != OK {
            self.expect(&format!("plant doStep {k} at t = {tc}"), plant, st);
        }
        let mut p = [0.0; 7];
        let st = plant.get_real_into(
            &[
                pvr::Z,
                pvr::VZ,
                pvr::AZ,
                pvr::MASS,
                pvr::D,
                pvr::PHI,
                pvr::THETA,
            ],
            &mut p,
        );
        self.expect("plant getReal", plant, st);
        let mut r = [0u64; REC];
        for (o, v) in r.iter_mut().zip(u.iter().chain(p.iter())) {
            *o = v.to_bits();
        }
        r
    }

    /// Steps `from..to`, handing each record to `sink`.
    pub fn run(
        &self,
        ctrl: &Instance,
        plant: &Instance,
        from: usize,
        to: usize,
        mut sink: impl FnMut(usize, &Record),
    ) {
        for k in from..to {
            let r = self.step(ctrl, plant, k);
            sink(k, &r);
        }
    }

    /// The whole run on the given (fresh or reset) instances: every record.
    pub fn trajectory(&self, ctrl: &Instance, plant: &Instance) -> Vec<Record> {
        self.init(ctrl, plant);
        let mut out = Vec::with_capacity(self.steps);
        self.run(ctrl, plant, 0, self.steps, |_, r| out.push(*r));
        out
    }

    /// The whole run, as a fingerprint of every bit of every record plus the last record.
    pub fn fingerprint(&self, ctrl: &Instance, plant: &Instance) -> (u64, Record) {
        self.init(ctrl, plant);
        let mut h = Fnv::default();
        let mut last = [0u64; REC];
        self.run(ctrl, plant, 0, self.steps, |_, r| {
            for &w in r {
                h.word(w);
            }
            last = *r;
        });
        (h.0, last)
    }
}

/// The first step at which two trajectories differ, with the two records, for messages.
pub fn first_difference(a: &[Record], b: &[Record]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("lengths differ: {} vs {}", a.len(), b.len()));
    }
    a.iter()
        .zip(b)
        .enumerate()
        .find(|(_, (x, y))| x != y)
        .map(|(k, (x, y))| {
            let f = |r: &Record| r.iter().map(|&w| f64::from_bits(w)).collect::<Vec<_>>();
            format!("first difference at step {k}:\n  {:?}\n  {:?}", f(x), f(y))
        })
}
