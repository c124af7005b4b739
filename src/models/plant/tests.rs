//! Unit tests of the QuadrotorPlant: the dynamics against closed-form solutions worked out by
//! hand (every expectation is a formula evaluated here, never a value printed by the code under
//! test), and the model through the `Model` trait.

use super::dynamics::{self, Inputs, Params, State};
use super::variables::TABLE;
use super::{Outputs, QuadrotorPlant};
use crate::core::model::{StepContext, StepOutcome};
use crate::core::variables::check_table;
use crate::core::{Category, Causality, Kind, Model, Status, Variability};
use std::fmt;

type Log = Vec<(Status, Category, String)>;

fn with_ctx<R>(log: &mut Log, f: impl FnOnce(&mut StepContext<'_>) -> R) -> R {
    let mut emit = |s: Status, c: Category, a: fmt::Arguments<'_>| log.push((s, c, a.to_string()));
    let mut ctx = StepContext::new(&mut emit);
    f(&mut ctx)
}

#[track_caller]
fn near(actual: f64, expected: f64, tol: f64) {
    let err = (actual - expected).abs();
    assert!(
        err <= tol,
        "actual {actual:e}, expected {expected:e} (error {err:e} > {tol:e})"
    );
}

/// A plant at its start values with `edit` applied, initialized at t = 0.
struct Sim {
    m: QuadrotorPlant,
    t: f64,
    k: u64,
    h: f64,
    log: Log,
}

impl Sim {
    fn new(edit: impl FnOnce(&mut QuadrotorPlant)) -> Sim {
        let mut m = QuadrotorPlant::with_start_values();
        edit(&mut m);
        assert_eq!(m.validate(false), Ok(()));
        let mut log = Log::new();
        with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
        Sim {
            m,
            t: 0.0,
            k: 0,
            h: 0.0,
            log,
        }
    }

    /// One communication step of length h from the current time.
    fn step(&mut self, h: f64) {
        let outcome = with_ctx(&mut self.log, |ctx| self.m.do_step(self.t, h, ctx));
        assert_eq!(outcome, StepOutcome::Completed, "step at t = {}", self.t);
        self.t += h;
    }

    /// Steps of length h until `until` (a whole number of steps), times computed as k*h the
    /// way masters do; `each` sees the model after every step.
    fn fly(&mut self, h: f64, until: f64, mut each: impl FnMut(&QuadrotorPlant, f64)) {
        if self.h != h {
            self.k = (self.t / h).round() as u64;
            self.h = h;
        }
        while (self.k as f64) * h < until - 1e-12 {
            let tc = self.k as f64 * h;
            let outcome = with_ctx(&mut self.log, |ctx| self.m.do_step(tc, h, ctx));
            assert_eq!(outcome, StepOutcome::Completed, "step at t = {tc}");
            self.k += 1;
            self.t = self.k as f64 * h;
            each(&self.m, self.t);
        }
    }

    fn out(&self) -> Outputs {
        self.m.outputs
    }
}

fn no_drag(p: &mut Params) {
    p.kd_x = 0.0;
    p.kd_y = 0.0;
    p.kd_z = 0.0;
    p.kd_phi = 0.0;
    p.kd_theta = 0.0;
    p.kd_psi = 0.0;
}

// ----- kinematics -------------------------------------------------------------------------

#[test]
fn rotation_is_eq1_element_by_element() {
    for &(phi, theta, psi) in &[
        (0.0, 0.0, 0.0),
        (0.3, -0.2, 0.5),
        (-1.1, 0.7, 2.9),
        (2.0, 1.4, -0.6),
        (0.01, -1.5, -3.0),
    ] {
        let (sf, cf) = (f64::sin(phi), f64::cos(phi));
        let (st, ct) = (f64::sin(theta), f64::cos(theta));
        let (ss, cs) = (f64::sin(psi), f64::cos(psi));
        // Eq. 1 of the paper, typed in from the text.
        let eq1 = [
            [ct * cs, sf * st * cs - cf * ss, cf * st * cs + sf * ss],
            [ct * ss, sf * st * ss + cf * cs, cf * st * ss - sf * cs],
            [-st, sf * ct, cf * ct],
        ];
        let r = dynamics::rotation(phi, theta, psi);
        for (i, row) in eq1.iter().enumerate() {
            for (j, &expected) in row.iter().enumerate() {
                near(r[i][j], expected, 1e-15);
            }
        }
    }
}

#[test]
fn thrust_axis_is_the_third_column_of_r_bit_for_bit() {
    for &(phi, theta, psi) in &[(0.0, 0.0, 0.0), (0.4, -0.3, 1.2), (-2.9, 1.5, -0.01)] {
        let r = dynamics::rotation(phi, theta, psi);
        let axis = dynamics::thrust_axis(phi, theta, psi);
        for i in 0..3 {
            assert_eq!(axis[i].to_bits(), r[i][2].to_bits(), "row {i}");
        }
    }
}

#[test]
fn thrust_along_the_body_z_axis_is_the_third_column() {
    // R*[0, 0, T] is T times the third column of eq. 1; the derivative uses it for the forces.
    let p = Params {
        g: 0.0,
        ..Params::default()
    };
    let (phi, theta, psi) = (0.4, -0.3, 1.2);
    let mut y: State = [0.0; dynamics::N];
    y[dynamics::PHI] = phi;
    y[dynamics::THETA] = theta;
    y[dynamics::PSI] = psi;
    let inp = Inputs {
        thrust: 8.0,
        ..Inputs::default()
    };
    let dy = dynamics::derivative(0.0, &y, 2.0, &inp, &p);
    let (sf, cf, st, ct, ss, cs) = (
        phi.sin(),
        phi.cos(),
        theta.sin(),
        theta.cos(),
        psi.sin(),
        psi.cos(),
    );
    near(
        dy[dynamics::VX],
        8.0 * (cf * st * cs + sf * ss) / 2.0,
        1e-15,
    );
    near(
        dy[dynamics::VY],
        8.0 * (cf * st * ss - sf * cs) / 2.0,
        1e-15,
    );
    near(dy[dynamics::VZ], 8.0 * (cf * ct) / 2.0, 1e-15);
}

// ----- translation -------------------------------------------------------------------------

#[test]
fn free_fall_from_rest_is_exact() {
    // z = z0 - g t^2/2, vz = -g t: RK4 integrates a constant acceleration exactly.
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.params.ground = false;
        m.starts.z = 100.0;
    });
    s.fly(0.01, 3.0, |_, _| {});
    let o = s.out();
    near(o.z, 100.0 - 9.8 * 9.0 / 2.0, 1e-9);
    near(o.vz, -9.8 * 3.0, 1e-9);
    near(o.az, -9.8, 1e-12);
    assert_eq!((o.x, o.y, o.vx, o.vy), (0.0, 0.0, 0.0, 0.0));
    assert_eq!((o.phi, o.theta, o.psi), (0.0, 0.0, 0.0));
    // 300 steps of 10 ms at internal_step 1 ms.
    let (_, n) = dynamics::advance(0.0, 0.01, &s.m.state, &s.m.inputs, &s.m.params).unwrap();
    assert_eq!(n, 10);
}

#[test]
fn hover_at_weight_stays_put() {
    let mut s = Sim::new(|m| {
        m.starts.z = 5.0;
        m.inputs.thrust = 2.0 * 9.8;
    });
    s.fly(1e-3, 10.0, |m, t| {
        let o = m.outputs;
        assert!((o.z - 5.0).abs() <= 1e-12, "t = {t}: z = {}", o.z);
        assert!(o.vz.abs() <= 1e-12 && o.az.abs() <= 1e-12, "t = {t}");
    });
    assert_eq!(s.out().mass, 2.0);
}

#[test]
fn tilted_thrust_accelerates_along_the_body_axis() {
    // Constant attitude (no torque, no rate): constant acceleration T/m * R[:,2] - g e_z.
    let (phi, theta, psi) = (0.3, 0.2, 0.5);
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.params.ground = false;
        m.starts.z = 10.0;
        m.starts.phi = phi;
        m.starts.theta = theta;
        m.starts.psi = psi;
        m.inputs.thrust = 40.0;
    });
    s.fly(2.5e-3, 0.5, |_, _| {});
    let a = 40.0 / 2.0;
    let ax = a * (phi.cos() * theta.sin() * psi.cos() + phi.sin() * psi.sin());
    let ay = a * (phi.cos() * theta.sin() * psi.sin() - phi.sin() * psi.cos());
    let az = a * phi.cos() * theta.cos() - 9.8;
    let o = s.out();
    near(o.x, ax * 0.25 / 2.0, 1e-9);
    near(o.y, ay * 0.25 / 2.0, 1e-9);
    near(o.z, 10.0 + az * 0.25 / 2.0, 1e-9);
    near(o.vx, ax * 0.5, 1e-9);
    near(o.vy, ay * 0.5, 1e-9);
    near(o.vz, az * 0.5, 1e-9);
    near(o.az, az, 1e-12);
    assert_eq!((o.phi, o.theta, o.psi), (phi, theta, psi));
}

#[test]
fn translational_drag_decays_velocity_exponentially() {
    // At hover thrust with vz0 and kd: vz = vz0 exp(-kd t/m); x likewise with kd_x.
    let (kd, m0, v0) = (4.0, 2.0, 3.0);
    let mut s = Sim::new(|m| {
        m.params.kd_z = kd;
        m.params.ground = false;
        m.starts.z = 10.0;
        m.starts.vz = v0;
        m.inputs.thrust = m0 * 9.8;
    });
    s.fly(2.5e-3, 0.5, |_, _| {});
    let decay = f64::exp(-kd * 0.5 / m0);
    near(s.out().vz, v0 * decay, 1e-11);
    near(s.out().z, 10.0 + v0 * m0 / kd * (1.0 - decay), 1e-11);
}

#[test]
fn thrust_is_limited_to_zero_and_thrust_max() {
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.params.ground = false;
        m.params.thrust_max = 25.0;
        m.starts.z = 5.0;
        m.inputs.thrust = 100.0;
    });
    s.fly(1e-3, 0.1, |_, _| {});
    near(s.out().vz, (25.0 / 2.0 - 9.8) * 0.1, 1e-12);
    near(s.out().az, 25.0 / 2.0 - 9.8, 1e-12);
    // A negative command is no thrust: free fall from here.
    let vz0 = s.out().vz;
    s.m.inputs.thrust = -50.0;
    s.fly(1e-3, 0.2, |_, _| {});
    near(s.out().vz, vz0 - 9.8 * 0.1, 1e-12);
    near(s.out().az, -9.8, 1e-12);
    assert_eq!(dynamics::clamp_thrust(-1.0, 25.0), 0.0);
    assert_eq!(dynamics::clamp_thrust(30.0, 25.0), 25.0);
    assert_eq!(dynamics::clamp_thrust(12.5, 25.0), 12.5);
}

// ----- payload events and step splitting ----------------------------------------------------

/// A run with two payload events off every communication grid; returns (t, z, vz, mass, az)
/// every 35 ms up to 0.35 s.
fn payload_run(h: f64, drag: bool) -> Vec<[f64; 5]> {
    let mut s = Sim::new(|m| {
        if !drag {
            no_drag(&mut m.params);
        }
        m.params.ground = false;
        m.params.load_time_at(0, 0.1234, 1.0);
        m.params.load_time_at(1, 0.2718, -0.5);
        if drag {
            m.params.d_amplitude = 1.0;
            m.params.d_omega = 2.0;
        }
        m.starts.z = 1.0;
        m.inputs.thrust = 30.0;
    });
    let mut rows = Vec::new();
    for j in 1..=10 {
        let until = j as f64 * 0.035;
        s.fly(h, until, |_, _| {});
        let o = s.out();
        rows.push([s.t, o.z, o.vz, o.mass, o.az]);
    }
    rows
}

impl Params {
    fn load_time_at(&mut self, i: usize, t: f64, delta: f64) {
        self.load_time[i] = t;
        self.load_delta[i] = delta;
    }
}

#[test]
fn payload_events_give_the_same_trajectory_at_any_communication_step() {
    for drag in [false, true] {
        let reference = payload_run(1e-3, drag);
        for h in [2.5e-3, 7e-3] {
            let other = payload_run(h, drag);
            for (a, b) in reference.iter().zip(&other) {
                near(b[0], a[0], 1e-12);
                for q in 1..5 {
                    near(b[q], a[q], 1e-9);
                }
            }
        }
    }
}

#[test]
fn payload_events_match_the_piecewise_closed_form() {
    // No drag, thrust 30 N: a1 = 30/2 - g until 0.1234, a2 = 30/3 - g until 0.2718, then
    // a3 = 30/2.5 - g. RK4 is exact on each piece only if the step is split at the events.
    let rows = payload_run(7e-3, false);
    let (t1, t2): (f64, f64) = (0.1234, 0.2718);
    let (a1, a2, a3) = (30.0 / 2.0 - 9.8, 30.0 / 3.0 - 9.8, 30.0 / 2.5 - 9.8);
    let (z1, v1) = (1.0 + a1 * t1 * t1 / 2.0, a1 * t1);
    let (z2, v2) = (
        z1 + v1 * (t2 - t1) + a2 * (t2 - t1).powi(2) / 2.0,
        v1 + a2 * (t2 - t1),
    );
    for r in &rows {
        let t = r[0];
        let (z, v, m, a) = if t < t1 {
            (1.0 + a1 * t * t / 2.0, a1 * t, 2.0, a1)
        } else if t < t2 {
            let s = t - t1;
            (z1 + v1 * s + a2 * s * s / 2.0, v1 + a2 * s, 3.0, a2)
        } else {
            let s = t - t2;
            (z2 + v2 * s + a3 * s * s / 2.0, v2 + a3 * s, 2.5, a3)
        };
        near(r[1], z, 1e-9);
        near(r[2], v, 1e-9);
        assert_eq!(r[3], m, "t = {t}");
        near(r[4], a, 1e-12);
    }
}

#[test]
fn a_step_is_split_at_events_strictly_inside_it() {
    let mut p = Params::default();
    p.load_time_at(0, 0.0105, 1.0);
    p.load_time_at(1, 0.02, -0.5); // at the end of the step: not a cut
    p.load_time_at(2, 0.0105, 0.25); // coincident with event 0
    p.load_time_at(3, 0.015, 0.0); // delta 0: no event
    let (pts, n) = dynamics::cuts(0.01, 0.02, &p);
    assert_eq!(&pts[..n], &[0.01, 0.0105, 0.0105, 0.02]);
    // An event at the start of the step is no cut either.
    let (pts, n) = dynamics::cuts(0.0105, 0.02, &p);
    assert_eq!(&pts[..n], &[0.0105, 0.02]);
    // Within the tolerance of an end: no cut.
    let (pts, n) = dynamics::cuts(0.01, 0.0105 + 1e-12, &p);
    assert_eq!(&pts[..n], &[0.01, 0.0105 + 1e-12]);
    // Equal sub-steps no longer than internal_step.
    assert_eq!(dynamics::substeps(7e-3, 1e-3), 7);
    assert_eq!(dynamics::substeps(2.5e-3, 1e-3), 3);
    assert_eq!(dynamics::substeps(1e-3, 1e-3), 1);
    assert_eq!(dynamics::substeps(1e-3 * (1.0 + 1e-12), 1e-3), 1);
    assert_eq!(dynamics::substeps(1.001e-3, 1e-3), 2);
    assert_eq!(dynamics::substeps(1e-9, 1e-3), 1);
    assert_eq!(dynamics::substeps(0.035, 1e-3), 35);
    // The sub-steps of a split step: 0.5 ms (1) + 9.5 ms (10) + 0 + nothing.
    let y: State = [0.0; dynamics::N];
    let (_, n) = dynamics::advance(0.01, 0.02, &y, &Inputs::default(), &p).unwrap();
    assert_eq!(n, 11);
}

#[test]
fn mass_changes_exactly_at_the_event_time() {
    let mut p = Params::default();
    p.load_time_at(0, 20.0, 1.0);
    p.load_time_at(1, 40.0, -0.5);
    p.load_time_at(2, 30.0, 0.0);
    assert_eq!(dynamics::mass(19.999, &p), 2.0);
    assert_eq!(dynamics::mass(20.0, &p), 3.0);
    // A communication point computed as 20000*0.001 is the event time.
    assert_eq!(dynamics::mass(20000.0 * 0.001, &p), 3.0);
    assert_eq!(dynamics::mass(19999.0 * 0.001, &p), 2.0);
    assert_eq!(dynamics::mass(39.0, &p), 3.0);
    assert_eq!(dynamics::mass(40.0, &p), 2.5);
    assert_eq!(dynamics::mass(1e9, &p), 2.5);
    // Default parameters: no event, whatever the time.
    let d = Params::default();
    assert_eq!(dynamics::mass(-5.0, &d), 2.0);
    assert_eq!(dynamics::mass(1e6, &d), 2.0);
    // An event at or before the start acts from the start.
    let mut s = Sim::new(|m| m.params.load_time_at(0, 0.0, 0.5));
    assert_eq!(s.out().mass, 2.5);
    s.step(1e-3);
    assert_eq!(s.out().mass, 2.5);
}

#[test]
fn an_event_on_a_communication_point_applies_from_that_point() {
    // Hover thrust of 2 kg; +1 kg at 20 ms, stepped at 1 ms from 0.
    let mut s = Sim::new(|m| {
        m.starts.z = 5.0;
        m.inputs.thrust = 2.0 * 9.8;
        m.params.load_time_at(0, 0.02, 1.0);
    });
    s.fly(1e-3, 0.02, |_, _| {});
    assert_eq!(s.out().mass, 3.0);
    assert!((s.out().z - 5.0).abs() <= 1e-12 && s.out().vz.abs() <= 1e-12);
    near(s.out().az, 19.6 / 3.0 - 9.8, 1e-12);
    s.fly(1e-3, 0.021, |_, _| {});
    near(s.out().vz, (19.6 / 3.0 - 9.8) * 1e-3, 1e-8); // drag: ~5e-9
    assert!(s.out().vz < 0.0);
}

#[test]
fn payload_events_are_logged_once_in_their_step() {
    let mut s = Sim::new(|m| {
        m.starts.z = 5.0;
        m.params.load_time_at(0, 0.0105, 1.0);
        m.params.load_time_at(1, 0.03, -0.5);
    });
    s.log.clear();
    s.fly(1e-2, 0.04, |_, _| {});
    let events: Vec<&String> = s
        .log
        .iter()
        .filter(|(st, c, _)| *st == Status::Ok && *c == Category::Events)
        .map(|(_, _, m)| m)
        .collect();
    assert_eq!(events.len(), 2, "{:?}", s.log);
    assert!(events[0].contains("0.0105") && events[0].contains("3 kg"));
    assert!(events[1].contains("0.03") && events[1].contains("2.5 kg"));
    assert!(s.log.iter().all(|(st, _, _)| *st == Status::Ok));
}

// ----- ground ------------------------------------------------------------------------------

#[test]
fn ground_holds_a_vehicle_that_cannot_lift() {
    let mut s = Sim::new(|m| m.inputs.thrust = 19.0);
    assert_eq!(s.out().az, 0.0);
    s.fly(1e-3, 1.0, |m, t| {
        let o = m.outputs;
        assert_eq!((o.z, o.vz, o.az), (0.0, 0.0, 0.0), "t = {t}");
    });
    // Exactly the weight does not lift either.
    s.m.inputs.thrust = 2.0 * 9.8;
    s.fly(1e-3, 1.5, |m, t| {
        assert_eq!(
            (m.outputs.z, m.outputs.vz, m.outputs.az),
            (0.0, 0.0, 0.0),
            "t = {t}"
        );
    });
}

#[test]
fn ground_lets_a_vehicle_lift_off_when_thrust_exceeds_weight() {
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.inputs.thrust = 10.0;
    });
    s.fly(1e-3, 0.2, |_, _| {});
    assert_eq!((s.out().z, s.out().vz), (0.0, 0.0));
    s.m.inputs.thrust = 30.0;
    let a = 30.0 / 2.0 - 9.8;
    s.fly(1e-3, 0.7, |m, t| {
        let tau = t - 0.2;
        near(m.outputs.z, a * tau * tau / 2.0, 1e-9);
        near(m.outputs.vz, a * tau, 1e-9);
        near(m.outputs.az, a, 1e-12);
    });
    // A disturbance can lift it too: 19 N + 1 N > 19.6 N.
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.inputs.thrust = 19.0;
        m.params.d_bias = 1.0;
    });
    s.fly(1e-3, 0.1, |_, _| {});
    near(s.out().z, (20.0 / 2.0 - 9.8) * 0.01 / 2.0, 1e-12);
}

#[test]
fn ground_is_never_crossed_on_landing() {
    let mut s = Sim::new(|m| m.starts.z = 1.0);
    let mut lowest = f64::INFINITY;
    let mut landed_at = None;
    s.fly(1e-3, 2.0, |m, t| {
        lowest = lowest.min(m.outputs.z);
        if m.outputs.z == 0.0 && landed_at.is_none() {
            landed_at = Some(t);
        }
    });
    assert_eq!(lowest, 0.0);
    let o = s.out();
    assert_eq!((o.z, o.vz, o.az), (0.0, 0.0, 0.0));
    // Touch-down in the step containing sqrt(2 z0/g) (drag 0.01 N.s/m changes it by ~1e-4 s).
    let t_fall = f64::sqrt(2.0 / 9.8);
    let t = landed_at.unwrap();
    assert!(t >= t_fall - 1e-3 && t <= t_fall + 2e-3, "landed at {t}");
}

#[test]
fn without_ground_the_vehicle_falls_through() {
    let mut s = Sim::new(|m| m.params.ground = false);
    s.fly(1e-3, 0.1, |_, _| {});
    assert!(s.out().z < 0.0);
    // With the default drag: vz = -(g m/kd)(1 - exp(-kd t/m)).
    near(
        s.out().vz,
        -(9.8 * 2.0 / 0.01) * (1.0 - f64::exp(-0.01 * 0.1 / 2.0)),
        1e-11,
    );
}

// ----- attitude ----------------------------------------------------------------------------

#[test]
fn constant_torque_without_drag_is_a_parabola() {
    // angle = tau/(2 I) t^2, rate = tau/I t; RK4 is exact on polynomials of degree <= 4.
    for axis in 0..3 {
        let mut s = Sim::new(|m| {
            no_drag(&mut m.params);
            m.params.ground = false;
            match axis {
                0 => m.inputs.tau_x = 0.5,
                1 => m.inputs.tau_y = -0.3,
                _ => m.inputs.tau_z = 0.8,
            }
        });
        s.fly(1e-3, 2.0, |_, _| {});
        let o = s.out();
        let (tau, inertia) = [(0.5, 1.25), (-0.3, 1.25), (0.8, 2.5)][axis];
        let angle = [o.phi, o.theta, o.psi];
        let rate = [o.omega_x, o.omega_y, o.omega_z];
        for j in 0..3 {
            if j == axis {
                near(angle[j], tau / (2.0 * inertia) * 4.0, 1e-9);
                near(rate[j], tau / inertia * 2.0, 1e-9);
            } else {
                assert_eq!((angle[j], rate[j]), (0.0, 0.0), "axis {axis}, other {j}");
            }
        }
    }
}

#[test]
fn constant_torque_with_drag_follows_the_first_order_rate() {
    // I w' = tau - kd w: w = (tau/kd)(1 - exp(-kd t/I)),
    // angle = (tau/kd)(t - (I/kd)(1 - exp(-kd t/I))).
    for axis in 0..3 {
        let mut s = Sim::new(|m| {
            m.params.ground = false;
            match axis {
                0 => m.inputs.tau_x = 0.5,
                1 => m.inputs.tau_y = -0.3,
                _ => m.inputs.tau_z = 0.8,
            }
        });
        let t = 3.0;
        s.fly(2.5e-3, t, |_, _| {});
        let o = s.out();
        let (tau, inertia, kd) = [(0.5, 1.25, 0.012), (-0.3, 1.25, 0.012), (0.8, 2.5, 0.012)][axis];
        let e = 1.0 - f64::exp(-kd * t / inertia);
        near([o.omega_x, o.omega_y, o.omega_z][axis], tau / kd * e, 1e-11);
        near(
            [o.phi, o.theta, o.psi][axis],
            tau / kd * (t - inertia / kd * e),
            1e-10,
        );
    }
    // A stronger drag, so the test can tell: kd_phi = 2 N.m.s, I = 1.25 (time constant 0.625 s).
    let mut s = Sim::new(|m| {
        m.params.ground = false;
        m.params.kd_phi = 2.0;
        m.inputs.tau_x = 1.0;
    });
    s.fly(1e-3, 2.0, |_, _| {});
    let e = 1.0 - f64::exp(-2.0 * 2.0 / 1.25);
    near(s.out().omega_x, 0.5 * e, 1e-11);
    near(s.out().phi, 0.5 * (2.0 - 1.25 / 2.0 * e), 1e-11);
}

#[test]
fn gyroscopic_coupling_of_eq2() {
    // Ixx = Iyy = I, no drag, no torque, phi'(0) = w0, psi'(0) = r:
    // phi'' = -r theta' (Iyy - Izz = -I), theta'' = r phi', psi'' = 0, so
    // phi' = w0 cos(rt), theta' = w0 sin(rt), phi = w0 sin(rt)/r, theta = w0 (1 - cos rt)/r.
    let mut p = Params::default();
    no_drag(&mut p);
    p.ground = false;
    p.izz = 2.0 * p.ixx;
    let (w0, r) = (0.5, 2.0);
    let mut y: State = [0.0; dynamics::N];
    y[dynamics::Z] = 100.0;
    y[dynamics::WX] = w0;
    y[dynamics::WZ] = r;
    let inp = Inputs::default();
    let h = 0.01;
    for k in 0..150 {
        let t0 = k as f64 * h;
        y = dynamics::advance(t0, t0 + h, &y, &inp, &p).unwrap().0;
    }
    let t = 1.5;
    near(y[dynamics::WX], w0 * f64::cos(r * t), 1e-9);
    near(y[dynamics::WY], w0 * f64::sin(r * t), 1e-9);
    near(y[dynamics::WZ], r, 1e-15);
    near(y[dynamics::PHI], w0 * f64::sin(r * t) / r, 1e-9);
    near(y[dynamics::THETA], w0 * (1.0 - f64::cos(r * t)) / r, 1e-9);
    near(y[dynamics::PSI], r * t, 1e-12);
}

// ----- motor lag ---------------------------------------------------------------------------

/// The exact response of the vertical channel at fixed attitude (level, no torque, no ground)
/// over `s` seconds from (T, vz, z) with the command `c` held: with A = T - c, a = kd_z/m,
/// lambda = 1/tau, b = (c - m g)/m,
///   T(s)  = c + A e^(-lambda s)
///   vz(s) = vz e^(-a s) + b (1 - e^(-a s))/a + (A/m) (e^(-lambda s) - e^(-a s))/(a - lambda)
///   z(s)  = z + vz E1(a) + (b/a) (s - E1(a)) + (A/m) (E1(lambda) - E1(a))/(a - lambda),
/// E1(k) = (1 - e^(-k s))/k.
fn lag_response(state: (f64, f64, f64), c: f64, s: f64, tau: f64, p: &Params) -> (f64, f64, f64) {
    let (t0, v0, z0) = state;
    let (m, a, lambda) = (p.m_start, p.kd_z / p.m_start, 1.0 / tau);
    let (amp, b) = (t0 - c, (c - m * p.g) / m);
    let e1 = |k: f64| -(-k * s).exp_m1() / k;
    let thrust = c + amp * (-lambda * s).exp();
    let vz = v0 * (-a * s).exp()
        + b * e1(a)
        + amp / m * ((-lambda * s).exp() - (-a * s).exp()) / (a - lambda);
    let z = z0 + v0 * e1(a) + b / a * (s - e1(a)) + amp / m * (e1(lambda) - e1(a)) / (a - lambda);
    (thrust, vz, z)
}

#[test]
fn motor_lag_is_the_exact_first_order_response_for_every_tau() {
    // The command alternates between 25 N and 15 N every 50 ms from a start at 0 N, for 1 s of
    // 1 ms steps (internal_step 1 ms), for motor_tau from 1e-6 s to 1 s (x = dt/tau from 1e3 to
    // 1e-3, across RK4's stability bound x < 2.8 of the old integration).
    //
    // Tolerances, from the method (dynamics::Lag). The lag state is the exact solution, so it
    // carries only rounding: a few ulps of |A| + |c| per step, accumulated over k steps. RK4
    // integrates the transient A e^(-s/tau) into vz and z exactly; what is left is its coupling
    // through the drag (a = kd_z/m): in z, RK4's dt^2 (k1 + k2 + k3)/6 sees the drag of the
    // stage velocities, -a (dt/2) (A/m) (1 + mid), where the exact term is a third moment of the
    // transient: at most a dt^3 |A|/(8 m) per sub-step (|mid| <= 1/2); in vz the same mismatch
    // one order of a higher, a^2 dt^3 |A|/m. Rounding: 8 ulps of max(1, |z|) per step.
    const EPS: f64 = f64::EPSILON;
    let dt: f64 = 1e-3;
    // 25 N for 50 steps, 15 N for 50 steps, ...
    let commands = |k: u32| {
        if (k / 50).is_multiple_of(2) {
            25.0
        } else {
            15.0
        }
    };
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for tau in [1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 0.1, 1.0] {
        let mut s = Sim::new(|m| {
            m.params.ground = false;
            m.params.motor_tau = tau;
            m.starts.z = 5.0;
        });
        let p = s.m.params;
        let (m, a) = (p.m_start, p.kd_z / p.m_start);
        let mut exact: (f64, f64, f64) = (0.0, 0.0, 5.0);
        let (mut coupling_z, mut coupling_vz) = (0.0, 0.0);
        for k in 0..1000u32 {
            let c = commands(k);
            let amp = (exact.0 - c).abs();
            coupling_z += a * dt.powi(3) * amp / (8.0 * m);
            coupling_vz += a * a * dt.powi(3) * amp / m;
            s.m.inputs.thrust = c;
            s.step(dt);
            exact = lag_response(exact, c, dt, tau, &p);
            let n = f64::from(k + 1);
            let y = s.m.state;
            let rounding = n * 8.0 * EPS * y[dynamics::Z].abs().max(1.0);
            near(y[dynamics::THRUST], exact.0, n * 4.0 * EPS * 50.0);
            near(y[dynamics::VZ], exact.1, coupling_vz + rounding);
            near(y[dynamics::Z], exact.2, coupling_z + rounding);
            // az at the end of the step comes from the actual thrust.
            let az = (y[dynamics::THRUST] - p.kd_z * y[dynamics::VZ]) / m - p.g;
            near(s.out().az, az, 1e-13);
            worst.0 = worst.0.max((y[dynamics::THRUST] - exact.0).abs());
            worst.1 = worst.1.max((y[dynamics::VZ] - exact.1).abs());
            worst.2 = worst.2.max((y[dynamics::Z] - exact.2).abs());
        }
    }
    println!(
        "max error against the exact response over motor_tau 1e-6..1 s: thrust {:.1e} N, vz {:.1e} m/s, z {:.1e} m",
        worst.0, worst.1, worst.2
    );
}

#[test]
fn a_vanishing_lag_tends_to_no_lag() {
    // A lag of tau takes A*tau from the impulse of a command step A (once settled): the plant
    // with lag differs from the lag-free one by exactly that (to rounding), for any tau down to
    // 0+ (the smallest subnormal included), so the lag is continuous at motor_tau = 0.
    for tau in [1e-3, 1e-6, 1e-9, 1e-300, 5e-324] {
        let run = |tau: f64| {
            let mut s = Sim::new(|m| {
                no_drag(&mut m.params);
                m.params.ground = false;
                m.params.motor_tau = tau;
                m.starts.z = 5.0;
            });
            s.m.inputs.thrust = 30.0;
            s.fly(1e-3, 0.01, |_, _| {});
            s.m.state
        };
        let (lag, ideal) = (run(tau), run(0.0));
        // Without drag the lag's shortfall is (A/m) tau (1 - e^(-t/tau)) in vz and its
        // integral (A/m) tau (t - tau (1 - e^(-t/tau))) in z, at t = 10 ms.
        let settled = -(-0.01 / tau).exp_m1();
        let dv = 30.0 / 2.0 * tau * settled;
        let dz = 30.0 / 2.0 * tau * (0.01 - tau * settled);
        near(lag[dynamics::VZ], ideal[dynamics::VZ] - dv, 1e-15);
        near(lag[dynamics::Z], ideal[dynamics::Z] - dz, 1e-14);
        near(
            lag[dynamics::THRUST],
            30.0 * (1.0 - (-0.01 / tau).exp()),
            1e-13,
        );
    }
}

#[test]
fn motor_lag_follows_the_clamped_command() {
    // thrust_max 10 N, the command 30 N: the lag starts at the clamped command at
    // initialization and decays from it exactly when the command drops to 0.
    let tau = 0.02;
    let mut s = Sim::new(|m| {
        m.params.ground = false;
        m.params.motor_tau = tau;
        m.params.thrust_max = 10.0;
        m.starts.z = 50.0;
        m.inputs.thrust = 30.0;
    });
    assert_eq!(s.m.state[dynamics::THRUST], 10.0);
    s.m.inputs.thrust = 0.0;
    s.fly(1e-3, 0.1, |m, t| {
        near(m.state[dynamics::THRUST] / 10.0, f64::exp(-t / tau), 1e-13);
    });
}

#[test]
fn lag_stage_thrusts_match_the_series_and_the_closed_form() {
    // Lag::over switches from the series to the closed form at x = 1: both sides agree with
    // the defining integrals p1 = (1 - e^-x)/x, p2 = (x - 1 + e^-x)/x^2 (evaluated here in the
    // closed form where it is accurate, x >= 0.5, and as the limits for x -> 0 and x -> inf).
    for x in [0.5, 0.9, 0.999_999, 1.0, 1.1, 2.0, 10.0, 1e3, 1e20] {
        let lag = dynamics::Lag::over(x, 1.0);
        let p1 = (1.0 - (-x).exp()) / x;
        let p2 = (x - 1.0 + (-x).exp()) / (x * x);
        near((1.0 + 4.0 * lag.mid + lag.end) / 6.0, p1, 4e-16);
        near((1.0 + 2.0 * lag.mid) / 6.0, p2, 8e-16);
        assert_eq!(lag.decay, crate::models::math::exp(-x));
    }
    let small = dynamics::Lag::over(1e-3, 1.0);
    near(small.mid, (-0.5e-3f64).exp(), 1e-10);
    near(small.end, (-1e-3f64).exp(), 1e-9);
    let huge = dynamics::Lag::over(1.0, 5e-324);
    assert_eq!((huge.decay, huge.mid, huge.end), (0.0, -0.5, 1.0));
}

#[test]
fn without_lag_the_actual_thrust_is_the_clamped_command() {
    let mut s = Sim::new(|m| {
        m.starts.z = 5.0;
        m.params.thrust_max = 25.0;
        m.inputs.thrust = 40.0;
    });
    assert_eq!(s.m.state[dynamics::THRUST], 25.0);
    s.m.inputs.thrust = 12.0;
    s.step(1e-3);
    assert_eq!(s.m.state[dynamics::THRUST], 12.0);
}

// ----- disturbance -------------------------------------------------------------------------

#[test]
fn disturbance_is_evaluated_at_the_rk4_stages() {
    // Hover thrust, no drag: z'' = d(t)/m with d = c + A sin(w t + f), c = d_bias + d_ext:
    // vz = (c t + A/w (cos f - cos(w t + f)))/m,
    // z = z0 + (c t^2/2 + A/w t cos f - A/w^2 (sin(w t + f) - sin f))/m.
    let (bias, ext, amp, w, f, m0) = (0.5, 0.25, 3.0, 2.0, 0.4, 2.0);
    let mut s = Sim::new(|m| {
        no_drag(&mut m.params);
        m.params.ground = false;
        m.params.d_bias = bias;
        m.params.d_amplitude = amp;
        m.params.d_omega = w;
        m.params.d_phase = f;
        m.starts.z = 5.0;
        m.inputs.thrust = m0 * 9.8;
        m.inputs.d_ext = ext;
    });
    let c = bias + ext;
    near(s.out().d, c + amp * f64::sin(f), 1e-15);
    s.fly(0.01, 2.0, |m, t| {
        near(m.outputs.d, c + amp * f64::sin(w * t + f), 1e-12);
        near(m.outputs.az, m.outputs.d / m0, 1e-12);
    });
    let t = 2.0;
    let vz = (c * t + amp / w * (f.cos() - (w * t + f).cos())) / m0;
    let z = 5.0
        + (c * t * t / 2.0 + amp / w * t * f.cos() - amp / (w * w) * ((w * t + f).sin() - f.sin()))
            / m0;
    near(s.out().vz, vz, 1e-9);
    near(s.out().z, z, 1e-9);
    assert_eq!(
        dynamics::disturbance(0.7, &s.m.params, -1.5),
        0.5 + 3.0 * f64::sin(2.0 * 0.7 + 0.4) - 1.5
    );
}

// ----- failures ----------------------------------------------------------------------------

#[test]
fn a_non_positive_mass_discards_and_asks_to_terminate() {
    // validate() refuses this, so it is set behind its back: the step is the last line of defence.
    let mut s = Sim::new(|m| m.starts.z = 5.0);
    s.m.params.load_time_at(0, 0.0105, -2.0);
    s.fly(1e-2, 0.01, |_, _| {});
    let before = s.m.clone();
    let mut log = Log::new();
    let outcome = with_ctx(&mut log, |ctx| s.m.do_step(0.01, 0.01, ctx));
    match outcome {
        StepOutcome::Discard { message, terminate } => {
            assert!(terminate);
            assert!(
                message.contains("mass") && message.contains("0.0105"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.m, before, "a discarded step leaves the model as it was");
}

#[test]
fn a_non_finite_state_discards_naming_it() {
    let mut s = Sim::new(|m| {
        m.params.ground = false;
        m.params.thrust_max = f64::MAX;
        m.params.m_start = 1e-6;
        m.inputs.thrust = f64::MAX;
    });
    let before = s.m.clone();
    let mut log = Log::new();
    let outcome = with_ctx(&mut log, |ctx| s.m.do_step(0.0, 1e-3, ctx));
    match outcome {
        StepOutcome::Discard { message, terminate } => {
            assert!(terminate);
            assert!(
                message.contains("state z ") && message.contains("not finite"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.m, before);
}

// ----- the model through the trait -----------------------------------------------------------

#[test]
fn outputs_after_initialization_are_the_start_state() {
    let s = Sim::new(|m| {
        m.starts = super::Starts {
            z: 3.0,
            vz: -0.5,
            phi: 0.1,
            theta: -0.2,
            psi: 0.3,
        };
        m.params.d_bias = 0.5;
        m.params.load_time_at(0, 0.0, 0.5);
        m.inputs.thrust = 12.0;
        m.inputs.d_ext = 0.25;
    });
    let o = s.out();
    assert_eq!(
        (o.x, o.y, o.z, o.vx, o.vy, o.vz),
        (0.0, 0.0, 3.0, 0.0, 0.0, -0.5)
    );
    assert_eq!((o.phi, o.theta, o.psi), (0.1, -0.2, 0.3));
    assert_eq!((o.omega_x, o.omega_y, o.omega_z), (0.0, 0.0, 0.0));
    assert_eq!(o.mass, 2.5);
    assert_eq!(o.d, 0.75);
    near(
        o.az,
        (12.0 * f64::cos(0.1) * f64::cos(-0.2) + 0.75 + 0.010 * 0.5) / 2.5 - 9.8,
        1e-14,
    );
}

#[test]
fn validate_refuses_inconsistent_parameters() {
    let m = QuadrotorPlant::with_start_values();
    assert_eq!(m.validate(false), Ok(()));
    assert_eq!(m.validate(true), Ok(()));
    // The mass must stay positive after every event, in time order.
    let mut bad = m.clone();
    bad.params.load_time_at(0, 5.0, 1.0);
    bad.params.load_time_at(1, 3.0, -2.0); // 2 - 2 = 0 at t = 3 (before the +1 at t = 5)
    let why = bad.validate(false).unwrap_err();
    assert!(why.contains("t = 3") && why.contains("mass"), "{why}");
    assert!(bad.validate(true).is_err());
    let mut ok = m.clone();
    ok.params.load_time_at(0, 3.0, 1.0);
    ok.params.load_time_at(1, 5.0, -2.5);
    assert_eq!(ok.validate(true), Ok(()));
    // Events 0.5e-9 s apart are one instant for the step splitting, but a communication point
    // can fall between them (m(t) includes the events in time order): the -3 kg alone is refused.
    let mut bad = m.clone();
    bad.params.load_time_at(0, 1.0, -3.0);
    bad.params.load_time_at(1, 1.0 + 0.5e-9, 3.0);
    assert!(bad.validate(false).unwrap_err().contains("-1 kg"));
    let t = 1.0 - 0.75e-9; // a point where m(t) = 2 - 3
    assert_eq!(dynamics::mass(t, &bad.params), -1.0);
    // At exactly the same time both act together: the mass never becomes -1 kg.
    let mut ok = m.clone();
    ok.params.load_time_at(0, 1.0, -3.0);
    ok.params.load_time_at(1, 1.0, 3.0);
    assert_eq!(ok.validate(false), Ok(()));
    for t in [0.999, 1.0 - 0.75e-9, 1.0, 1.0 + 1e-12, 2.0] {
        assert!(dynamics::mass(t, &ok.params) > 0.0, "t = {t}");
    }
    assert_eq!(dynamics::mass_profile(&ok.params).1, 1);
    // z_start below a ground is refused before initialization; without ground it is fine.
    let mut bad = m.clone();
    bad.starts.z = -0.1;
    let why = bad.validate(false).unwrap_err();
    assert!(why.contains("z_start"), "{why}");
    assert_eq!(bad.validate(true), Ok(()));
    bad.params.ground = false;
    assert_eq!(bad.validate(false), Ok(()));
}

#[test]
fn disturbance_at_its_range_limits_keeps_the_outputs_finite() {
    // d_bias = d_amplitude = 1e308 gave d = +inf (and az) with fmi2OK in initialization mode;
    // at the limits of the ranges, with the lightest vehicle allowed, the outputs are finite at
    // initialization (|d| <= 2e7 N, |az| <= 2e7 N / 1e-6 kg + g) and after a step.
    for sign in [1.0, -1.0] {
        let mut s = Sim::new(|m| {
            m.params.m_start = 1e-6;
            m.params.ground = false;
            m.params.d_bias = sign * 1e7;
            m.params.d_amplitude = sign * 1e7;
            m.params.d_omega = 1e6;
            m.params.d_phase = 1.0;
        });
        let check = |o: Outputs| {
            let all = [
                o.x, o.y, o.z, o.vx, o.vy, o.vz, o.az, o.phi, o.theta, o.psi, o.mass, o.d,
            ];
            assert!(
                all.iter().all(|v| v.is_finite()) && o.d.abs() <= 2e7,
                "{o:?}"
            );
        };
        let o = s.out();
        check(o);
        near(o.d, sign * 1e7 * (1.0 + f64::sin(1.0)), 1e-8);
        assert!(o.az.abs() <= 2e7 / 1e-6 + 9.8, "{o:?}");
        s.step(1e-3);
        check(s.out());
    }
}

fn var(name: &str) -> &'static crate::core::Variable<QuadrotorPlant> {
    TABLE
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

#[test]
fn table_has_no_problems() {
    let problems = check_table(TABLE);
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn table_matches_spec_section_3() {
    let inputs = [
        ("thrust", "N"),
        ("tau_x", "N.m"),
        ("tau_y", "N.m"),
        ("tau_z", "N.m"),
        ("d_ext", "N"),
    ];
    for (name, u) in inputs {
        let v = var(name);
        assert_eq!(v.causality, Causality::Input, "{name}");
        assert_eq!(v.variability, Variability::Continuous, "{name}");
        match &v.kind {
            Kind::Real { unit, start, .. } => assert_eq!((*unit, *start), (u, 0.0), "{name}"),
            _ => panic!("{name} is not Real"),
        }
    }
    let outputs = [
        ("x", "m"),
        ("y", "m"),
        ("z", "m"),
        ("vx", "m/s"),
        ("vy", "m/s"),
        ("vz", "m/s"),
        ("az", "m/s2"),
        ("phi", "rad"),
        ("theta", "rad"),
        ("psi", "rad"),
        ("omega_x", "rad/s"),
        ("omega_y", "rad/s"),
        ("omega_z", "rad/s"),
        ("mass", "kg"),
        ("d", "N"),
    ];
    for (name, u) in outputs {
        let v = var(name);
        assert_eq!(v.causality, Causality::Output, "{name}");
        assert_eq!(v.variability, Variability::Continuous, "{name}");
        match &v.kind {
            Kind::Real { unit, .. } => assert_eq!(*unit, u, "{name}"),
            _ => panic!("{name} is not Real"),
        }
        let deps: &[&str] = match name {
            "az" => &["thrust", "d_ext"],
            "d" => &["d_ext"],
            _ => &[],
        };
        assert_eq!(v.depends_on, deps, "{name}");
    }
    let mut reals: Vec<(String, f64, &str)> = vec![
        ("m_start".into(), 2.0, "kg"),
        ("l".into(), 0.2, "m"),
        ("Ixx".into(), 1.25, "kg.m2"),
        ("Iyy".into(), 1.25, "kg.m2"),
        ("Izz".into(), 2.5, "kg.m2"),
        ("kd_x".into(), 0.010, "N.s/m"),
        ("kd_y".into(), 0.010, "N.s/m"),
        ("kd_z".into(), 0.010, "N.s/m"),
        ("kd_phi".into(), 0.012, "N.m.s"),
        ("kd_theta".into(), 0.012, "N.m.s"),
        ("kd_psi".into(), 0.012, "N.m.s"),
        ("g".into(), 9.8, "m/s2"),
        ("z_start".into(), 0.0, "m"),
        ("vz_start".into(), 0.0, "m/s"),
        ("phi_start".into(), 0.0, "rad"),
        ("theta_start".into(), 0.0, "rad"),
        ("psi_start".into(), 0.0, "rad"),
        ("d_bias".into(), 0.0, "N"),
        ("d_amplitude".into(), 0.0, "N"),
        ("d_omega".into(), 0.0, "rad/s"),
        ("d_phase".into(), 0.0, "rad"),
        ("thrust_max".into(), 1e6, "N"),
        ("motor_tau".into(), 0.0, "s"),
        ("internal_step".into(), 1e-3, "s"),
    ];
    for i in 1..=4 {
        reals.push((format!("load_time_{i}"), 0.0, "s"));
        reals.push((format!("load_delta_{i}"), 0.0, "kg"));
    }
    for (name, value, u) in &reals {
        let v = var(name);
        assert_eq!(v.causality, Causality::Parameter, "{name}");
        match &v.kind {
            Kind::Real { start, unit, .. } => assert_eq!((*start, *unit), (*value, *u), "{name}"),
            _ => panic!("{name} is not Real"),
        }
    }
    let ground = var("ground");
    assert_eq!(ground.causality, Causality::Parameter);
    assert!(matches!(ground.kind, Kind::Boolean { start: true, .. }));
    // Model Exchange: the lag state, the 13 state derivatives, the 2 event indicators.
    let locals: Vec<&str> = TABLE
        .iter()
        .filter(|v| v.causality == Causality::Local)
        .map(|v| v.name)
        .collect();
    let mut want = vec!["thrust_actual".to_owned()];
    for (x, _) in <QuadrotorPlant as crate::core::ModelExchange>::ME.states {
        want.push(format!("der({x})"));
    }
    want.extend(["ground_gap".to_owned(), "lift_margin".to_owned()]);
    assert_eq!(locals, want);
    assert_eq!(
        TABLE.len(),
        inputs.len() + outputs.len() + reals.len() + 1 + locals.len()
    );
    // Fixed: what only matters at the start or describes the vehicle; tunable: the environment.
    for name in [
        "m_start",
        "Ixx",
        "Iyy",
        "Izz",
        "z_start",
        "vz_start",
        "phi_start",
        "theta_start",
        "psi_start",
        "internal_step",
        "ground",
        "motor_tau",
    ] {
        assert_eq!(var(name).variability, Variability::Fixed, "{name}");
    }
    for name in [
        "kd_x",
        "kd_z",
        "kd_psi",
        "d_bias",
        "d_amplitude",
        "d_omega",
        "d_phase",
        "thrust_max",
        "load_time_1",
        "load_delta_4",
    ] {
        assert_eq!(var(name).variability, Variability::Tunable, "{name}");
    }
    // Ranges that keep the equations meaningful.
    let range = |name: &str| match &var(name).kind {
        Kind::Real { min, max, .. } => (*min, *max),
        _ => unreachable!(),
    };
    assert!(range("m_start").0 > 0.0 && range("Ixx").0 > 0.0 && range("Izz").0 > 0.0);
    assert_eq!(range("internal_step"), (1e-6, 1.0));
    assert_eq!(range("motor_tau").0, 0.0);
    assert_eq!(range("thrust_max").0, 0.0);
    assert_eq!(range("kd_z").0, 0.0);
    assert_eq!(range("d_bias"), (-1e7, 1e7));
    assert_eq!(range("d_amplitude"), (-1e7, 1e7));
    assert_eq!(range("d_omega"), (-1e6, 1e6));
    for v in TABLE {
        assert!(!v.description.trim().is_empty(), "{}", v.name);
    }
}

#[test]
fn start_values_are_the_spec_defaults() {
    let m = QuadrotorPlant::with_start_values();
    assert_eq!(m.params, Params::default());
    assert_eq!(m.inputs, Inputs::default());
    assert_eq!(m.starts, super::Starts::default());
    let p = &m.params;
    assert_eq!(
        [p.m_start, p.l, p.ixx, p.iyy, p.izz, p.kd_x, p.kd_y, p.kd_z],
        [2.0, 0.2, 1.25, 1.25, 2.5, 0.010, 0.010, 0.010]
    );
    assert_eq!(
        [
            p.kd_phi,
            p.kd_theta,
            p.kd_psi,
            p.g,
            p.thrust_max,
            p.motor_tau,
            p.internal_step
        ],
        [0.012, 0.012, 0.012, 9.8, 1e6, 0.0, 1e-3]
    );
    assert!(p.ground);
}

#[test]
fn every_accessor_reaches_its_own_field() {
    type Read = fn(&QuadrotorPlant) -> f64;
    let fields: Vec<(&str, Read)> = vec![
        ("thrust", |m| m.inputs.thrust),
        ("tau_x", |m| m.inputs.tau_x),
        ("tau_y", |m| m.inputs.tau_y),
        ("tau_z", |m| m.inputs.tau_z),
        ("d_ext", |m| m.inputs.d_ext),
        ("x", |m| m.outputs.x),
        ("y", |m| m.outputs.y),
        ("z", |m| m.outputs.z),
        ("vx", |m| m.outputs.vx),
        ("vy", |m| m.outputs.vy),
        ("vz", |m| m.outputs.vz),
        ("az", |m| m.outputs.az),
        ("phi", |m| m.outputs.phi),
        ("theta", |m| m.outputs.theta),
        ("psi", |m| m.outputs.psi),
        ("omega_x", |m| m.outputs.omega_x),
        ("omega_y", |m| m.outputs.omega_y),
        ("omega_z", |m| m.outputs.omega_z),
        ("mass", |m| m.outputs.mass),
        ("d", |m| m.outputs.d),
        ("m_start", |m| m.params.m_start),
        ("l", |m| m.params.l),
        ("Ixx", |m| m.params.ixx),
        ("Iyy", |m| m.params.iyy),
        ("Izz", |m| m.params.izz),
        ("kd_x", |m| m.params.kd_x),
        ("kd_y", |m| m.params.kd_y),
        ("kd_z", |m| m.params.kd_z),
        ("kd_phi", |m| m.params.kd_phi),
        ("kd_theta", |m| m.params.kd_theta),
        ("kd_psi", |m| m.params.kd_psi),
        ("g", |m| m.params.g),
        ("z_start", |m| m.starts.z),
        ("vz_start", |m| m.starts.vz),
        ("phi_start", |m| m.starts.phi),
        ("theta_start", |m| m.starts.theta),
        ("psi_start", |m| m.starts.psi),
        ("load_time_1", |m| m.params.load_time[0]),
        ("load_delta_1", |m| m.params.load_delta[0]),
        ("load_time_2", |m| m.params.load_time[1]),
        ("load_delta_2", |m| m.params.load_delta[1]),
        ("load_time_3", |m| m.params.load_time[2]),
        ("load_delta_3", |m| m.params.load_delta[2]),
        ("load_time_4", |m| m.params.load_time[3]),
        ("load_delta_4", |m| m.params.load_delta[3]),
        ("d_bias", |m| m.params.d_bias),
        ("d_amplitude", |m| m.params.d_amplitude),
        ("d_omega", |m| m.params.d_omega),
        ("d_phase", |m| m.params.d_phase),
        ("thrust_max", |m| m.params.thrust_max),
        ("motor_tau", |m| m.params.motor_tau),
        ("internal_step", |m| m.params.internal_step),
        ("thrust_actual", |m| m.state[dynamics::THRUST]),
        ("der(x)", |m| m.outputs.der[0]),
        ("der(y)", |m| m.outputs.der[1]),
        ("der(z)", |m| m.outputs.der[2]),
        ("der(vx)", |m| m.outputs.der[3]),
        ("der(vy)", |m| m.outputs.der[4]),
        ("der(vz)", |m| m.outputs.der[5]),
        ("der(phi)", |m| m.outputs.der[6]),
        ("der(theta)", |m| m.outputs.der[7]),
        ("der(psi)", |m| m.outputs.der[8]),
        ("der(omega_x)", |m| m.outputs.der[9]),
        ("der(omega_y)", |m| m.outputs.der[10]),
        ("der(omega_z)", |m| m.outputs.der[11]),
        ("der(thrust_actual)", |m| m.outputs.der[12]),
        ("ground_gap", |m| m.outputs.indicators[0]),
        ("lift_margin", |m| m.outputs.indicators[1]),
    ];
    let mut m = QuadrotorPlant::default();
    for (i, v) in TABLE.iter().enumerate() {
        if let Kind::Real { access, .. } = &v.kind {
            *access(&mut m) = 100.0 + i as f64;
        }
    }
    for (name, read) in &fields {
        let i = TABLE.iter().position(|v| v.name == *name).unwrap();
        assert_eq!(read(&m), 100.0 + i as f64, "{name}");
    }
    let n_real = TABLE
        .iter()
        .filter(|v| matches!(v.kind, Kind::Real { .. }))
        .count();
    assert_eq!(fields.len(), n_real);
    m.params.ground = true;
    if let Kind::Boolean { access, .. } = &var("ground").kind {
        *access(&mut m) = false;
    }
    assert!(!m.params.ground);
}

#[test]
fn hidden_state_round_trips() {
    use crate::core::snapshot::{StateReader, StateWriter};
    let mut s = Sim::new(|m| {
        m.params.motor_tau = 0.05;
        m.starts.z = 2.0;
        m.inputs.thrust = 25.0;
        m.inputs.tau_x = 0.1;
        m.inputs.tau_z = -0.2;
    });
    s.fly(1e-3, 0.05, |_, _| {});
    let mut w = StateWriter::new(Vec::new());
    s.m.write_hidden(&mut w);
    let bytes = w.into_inner();
    // The state vector, then Model Exchange's discrete states (mass, resting on the ground).
    assert_eq!(bytes.len(), 8 * dynamics::N + 8 + 1);
    let mut back = QuadrotorPlant::with_start_values();
    let mut r = StateReader::new(&bytes);
    back.read_hidden(&mut r).unwrap();
    assert_eq!(r.remaining(), 0);
    assert_eq!(back.state, s.m.state);
    assert_eq!(back.me, s.m.me);
    for n in 0..bytes.len() {
        let mut r = StateReader::new(&bytes[..n]);
        assert!(
            QuadrotorPlant::default().read_hidden(&mut r).is_err(),
            "length {n}"
        );
    }
    // A non-finite state is refused.
    let mut w = StateWriter::new(Vec::new());
    for i in 0..dynamics::N {
        w.f64(if i == dynamics::VZ { f64::NAN } else { 0.0 });
    }
    w.f64(2.0);
    w.bool(false);
    let bytes = w.into_inner();
    let why = QuadrotorPlant::default()
        .read_hidden(&mut StateReader::new(&bytes))
        .unwrap_err();
    assert!(why.contains("vz"), "{why}");
}

#[test]
fn the_trajectory_does_not_depend_on_how_a_span_is_stepped() {
    // Torques, tilt, lag, disturbance, drag, an event: 10 ms in one step or in 1 ms steps with
    // internal_step 1 ms gives the same sub-steps, hence the same numbers to rounding.
    let setup = |m: &mut QuadrotorPlant| {
        m.params.ground = false;
        m.params.motor_tau = 0.03;
        m.params.d_amplitude = 2.0;
        m.params.d_omega = 5.0;
        m.params.load_time_at(0, 0.035, 0.7);
        m.starts.z = 3.0;
        m.starts.phi = 0.1;
        m.inputs.thrust = 22.0;
        m.inputs.tau_x = 0.2;
        m.inputs.tau_y = -0.1;
        m.inputs.tau_z = 0.05;
    };
    let mut a = Sim::new(setup);
    let mut b = Sim::new(setup);
    a.fly(1e-2, 0.1, |_, _| {});
    b.fly(1e-3, 0.1, |_, _| {});
    for i in 0..dynamics::N {
        near(
            a.m.state[i],
            b.m.state[i],
            1e-12 * (1.0 + b.m.state[i].abs()),
        );
    }
}

#[test]
fn a_step_needing_too_many_substeps_is_refused_at_once() {
    let mut s = Sim::new(|m| m.starts.z = 5.0);
    let before = s.m.clone();
    for (h, step) in [(1e300, 1e-3), (1e4 + 1.0, 1e-3), (10.0 + 1e-3, 1e-6)] {
        s.m.params.internal_step = step;
        let started = std::time::Instant::now();
        let mut log = Log::new();
        match with_ctx(&mut log, |ctx| s.m.do_step(0.0, h, ctx)) {
            StepOutcome::Discard { message, terminate } => {
                assert!(!terminate, "nothing was integrated: the master may retry");
                assert!(message.contains("shorter communication steps"), "{message}");
            }
            other => panic!("h = {h}: {other:?}"),
        }
        assert!(started.elapsed().as_secs_f64() < 0.1);
        s.m.params.internal_step = before.params.internal_step;
        assert_eq!(s.m, before);
    }
    // Exactly the limit is allowed (checked by count only, not run here).
    assert_eq!(dynamics::substeps(1e4, 1e-3), dynamics::MAX_SUBSTEPS);
    let y: State = [0.0; dynamics::N];
    let p = Params::default();
    let err = dynamics::advance(0.0, 1e4 + 1e-3, &y, &Inputs::default(), &p).unwrap_err();
    assert_eq!(
        err,
        dynamics::StepError::TooLong {
            substeps: dynamics::MAX_SUBSTEPS + 1
        }
    );
}

/// A small deterministic generator (xorshift64*), so the memo test needs no dependency.
fn uniform(seed: &mut u64, lo: f64, hi: f64) -> f64 {
    *seed ^= *seed >> 12;
    *seed ^= *seed << 25;
    *seed ^= *seed >> 27;
    let u = (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
    lo + (hi - lo) * u
}

#[test]
fn the_memo_kept_across_steps_changes_no_bit() {
    // Random vehicles with lag, disturbance, tilt, torques and payload events, flown on random
    // grids (fixed and varying steps): the plant keeps its Memo from step to step, and each step
    // is recomputed with a fresh one (what every step did before the memo persisted). Every state
    // and output must be bit-identical, also after a get/set-state style clone mid-flight.
    let mut seed = 0x5eed_1234_abcd_0001u64;
    for case in 0..40 {
        let mut p = Params {
            m_start: uniform(&mut seed, 0.5, 4.0),
            thrust_max: uniform(&mut seed, 20.0, 80.0),
            motor_tau: if case % 3 == 0 {
                0.0
            } else {
                uniform(&mut seed, 1e-3, 0.08)
            },
            d_amplitude: if case % 4 == 1 {
                0.0
            } else {
                uniform(&mut seed, 0.0, 8.0)
            },
            d_omega: uniform(&mut seed, 0.0, 6.0),
            d_phase: uniform(&mut seed, -1.0, 1.0),
            ..Params::default()
        };
        p.load_time[0] = uniform(&mut seed, 0.5, 2.0);
        p.load_delta[0] = uniform(&mut seed, 0.0, 1.0);
        let fixed = case % 2 == 0;
        let h = [1e-3, 2e-3, 5e-3, 1e-2, 2e-2][case % 5];
        let mut kept = QuadrotorPlant {
            params: p,
            ..QuadrotorPlant::default()
        };
        kept.starts.phi = uniform(&mut seed, -0.2, 0.2);
        kept.inputs = Inputs {
            thrust: uniform(&mut seed, 0.0, 60.0),
            tau_x: if case % 5 == 2 {
                0.0
            } else {
                uniform(&mut seed, -0.01, 0.01)
            },
            tau_y: 0.0,
            tau_z: 0.0,
            d_ext: 0.0,
        };
        kept.state = kept.start_state();
        let mut t = 0.0;
        for k in 0..400 {
            let step = if fixed {
                h
            } else {
                h * uniform(&mut seed, 0.3, 1.7)
            };
            if k % 50 == 7 {
                kept.inputs.thrust = uniform(&mut seed, 0.0, 60.0);
            }
            let mut fresh = kept.clone();
            fresh.memo = dynamics::Memo::default();
            let mut log = Log::default();
            let a = with_ctx(&mut log, |ctx| kept.do_step(t, step, ctx));
            let b = with_ctx(&mut log, |ctx| fresh.do_step(t, step, ctx));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {case}, step {k}");
            let bits = |x: &QuadrotorPlant| {
                let o = &x.outputs;
                let mut v: Vec<u64> = x.state.iter().map(|s| s.to_bits()).collect();
                v.extend([o.z, o.vz, o.az, o.mass, o.d, o.phi].map(f64::to_bits));
                v.extend(o.der.iter().map(|d| d.to_bits()));
                v
            };
            assert_eq!(
                bits(&kept),
                bits(&fresh),
                "case {case}, step {k} at t = {t}"
            );
            t += step;
        }
    }
}
