//! The QuadrotorPlant model (SPEC section 3): the rigid-body quadrotor of eq. 1-2 of the paper
//! with the drag of Table 1, payload events, a vertical disturbance d(t), an optional motor lag
//! and a ground, integrated with classical RK4 at a fixed internal step (see [`dynamics`]).
//!
//! `fmi2DoStep(t, h)` integrates from t to t + h with the inputs held; the outputs read after it
//! are the state at t + h (and `mass`, `d`, `az` at t + h).
#![forbid(unsafe_code)]

pub mod dynamics;
mod variables;

use crate::core::model::{DefaultExperiment, ModelInfo, StepContext, StepOutcome};
use crate::core::snapshot::{StateReader, StateWriter};
use crate::core::{EventUpdate, MeDescription, Model, ModelExchange, Variable};
use dynamics::{Inputs, Params, State};

/// The outputs: the state at the model's time, with `az`, `mass` and `d` at that time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outputs {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub vx: f64,
    pub vy: f64,
    pub vz: f64,
    /// Vertical acceleration with the held inputs (0 while resting on the ground) [m/s2].
    pub az: f64,
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    pub omega_x: f64,
    pub omega_y: f64,
    pub omega_z: f64,
    /// m(t) [kg].
    pub mass: f64,
    /// d(t) [N], `d_ext` included.
    pub d: f64,
    /// The state derivatives (`der(x)`, ...; z' = vz' = 0 while resting) at the model's time.
    pub der: dynamics::State,
    /// The event indicators `ground_gap` [m] and `lift_margin` [m/s2] (see
    /// [`dynamics::event_indicators`]).
    pub indicators: [f64; 2],
}

/// Start values of the states (fixed parameters); x, y, the rates start at 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Starts {
    pub z: f64,
    pub vz: f64,
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
}

/// The plant as an FMI model: table variables plus the hidden state vector.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QuadrotorPlant {
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub params: Params,
    pub starts: Starts,
    /// Hidden: the state at the model's time (see [`dynamics`] for the layout).
    pub state: State,
    /// Hidden, Model Exchange only: the discrete states.
    pub me: Discrete,
    /// Co-Simulation's cache of values recomputed from the same inputs step after step (see
    /// [`dynamics::Memo`]): not a state, never serialized, equal in any two plants.
    pub memo: dynamics::Memo,
}

/// The discrete states of Model Exchange (Co-Simulation resolves both inside its step).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Discrete {
    /// m(t) [kg]: changed only at the payload (time) events.
    pub mass: f64,
    /// Resting on the ground (z = vz = 0 held): entered at a touch-down that the thrust cannot
    /// lift, left when the lift margin turns positive (state events).
    pub on_ground: bool,
}

impl QuadrotorPlant {
    /// The state at the start: the start parameters, x = y = 0, rates 0, the actual thrust at
    /// the clamped command of the current input.
    pub fn start_state(&self) -> State {
        let mut y = [0.0; dynamics::N];
        y[dynamics::Z] = self.starts.z;
        y[dynamics::VZ] = self.starts.vz;
        y[dynamics::PHI] = self.starts.phi;
        y[dynamics::THETA] = self.starts.theta;
        y[dynamics::PSI] = self.starts.psi;
        y[dynamics::THRUST] = dynamics::clamp_thrust(self.inputs.thrust, self.params.thrust_max);
        y
    }

    /// Set the outputs from the state at time `t` and the held inputs.
    fn set_outputs(&mut self, t: f64) {
        self.set_outputs_with(t, &mut dynamics::Memo::default());
    }

    /// [`QuadrotorPlant::set_outputs`] reusing the rotation matrix of the step just taken: the
    /// mass m(t) and the ground mode as the Co-Simulation step resolves them.
    fn set_outputs_with(&mut self, t: f64, rot: &mut dynamics::Memo) {
        let m = dynamics::mass(t, &self.params);
        let rest = dynamics::resting(t, &self.state, m, &self.inputs, &self.params);
        self.fill_outputs(t, m, rest, rot);
    }

    /// The outputs and the calculated locals from the state at `t` with mass `m` and the
    /// ground mode `on_ground` (`az` is the derivative of vz: 0 while resting).
    fn fill_outputs(&mut self, t: f64, m: f64, on_ground: bool, rot: &mut dynamics::Memo) {
        let (y, p, inp) = (&self.state, &self.params, &self.inputs);
        let der = dynamics::derivative_in_mode(rot, t, y, m, on_ground, inp, p);
        self.outputs = Outputs {
            x: y[dynamics::X],
            y: y[dynamics::Y],
            z: y[dynamics::Z],
            vx: y[dynamics::VX],
            vy: y[dynamics::VY],
            vz: y[dynamics::VZ],
            az: der[dynamics::VZ],
            phi: y[dynamics::PHI],
            theta: y[dynamics::THETA],
            psi: y[dynamics::PSI],
            omega_x: y[dynamics::WX],
            omega_y: y[dynamics::WY],
            omega_z: y[dynamics::WZ],
            mass: m,
            d: dynamics::disturbance_with(rot, t, p, inp.d_ext),
            der,
            indicators: dynamics::event_indicators(t, y, m, on_ground, inp, p),
        };
    }
}

impl Model for QuadrotorPlant {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "QuadrotorPlant",
        model_name: "QuadrotorPlant",
        guid: "{f1322227-5520-4388-95b7-09a54a359beb}",
        description: "Rigid-body quadrotor with variable payload (eq. 1-2 of the LR-SMC paper, Table 1 drag), vertical disturbance, optional motor lag and ground contact; Co-Simulation: classical RK4 at a fixed internal step, split exactly at payload events; Model Exchange: the same equations for the importer's integrator, payload events as time events, the ground as state events",
        author: "Hoverload",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            step_size: 0.001,
        },
    };

    fn variables() -> &'static [Variable<Self>] {
        variables::TABLE
    }

    fn validate(&self, initialized: bool) -> Result<(), String> {
        let p = &self.params;
        let mut problems = Vec::new();
        // m(t) is m_start (range-checked) or one of these: every value it can take is checked.
        let (profile, n) = dynamics::mass_profile(p);
        for &(te, m) in &profile[..n] {
            if m <= 0.0 {
                problems.push(format!(
                    "the mass after the payload events at t = {te} s would be {m} kg (must stay > 0)"
                ));
            }
        }
        if !initialized && p.ground && self.starts.z < 0.0 {
            problems.push(format!(
                "z_start = {} m is below the ground (ground = true: start at z >= 0 or set ground = false)",
                self.starts.z
            ));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }

    fn initialize(&mut self, time: f64, _ctx: &mut StepContext<'_>) {
        self.state = self.start_state();
        let (inp, p) = (&self.inputs, &self.params);
        let mass = dynamics::mass(time, p);
        self.me = Discrete {
            mass,
            on_ground: dynamics::resting(time, &self.state, mass, inp, p),
        };
        self.set_outputs(time);
    }

    fn do_step(&mut self, time: f64, h: f64, ctx: &mut StepContext<'_>) -> StepOutcome {
        let t1 = time + h;
        let mut rot = std::mem::take(&mut self.memo);
        let (y, _) = match dynamics::advance_with(
            &mut rot,
            time,
            t1,
            &self.state,
            &self.inputs,
            &self.params,
        ) {
            Ok(done) => done,
            Err(why) => {
                // Too long a step changed nothing: the master may restore an FMU state and retry
                // with shorter steps. A bad mass or a non-finite state ends the simulation.
                let terminate = !matches!(why, dynamics::StepError::TooLong { .. });
                return StepOutcome::Discard {
                    message: why.to_string(),
                    terminate,
                };
            }
        };
        let (m0, m1) = (
            dynamics::mass(time, &self.params),
            dynamics::mass(t1, &self.params),
        );
        if m0 != m1 {
            let (ev, n) = dynamics::events(&self.params);
            let (lo, hi) = (
                time + dynamics::TIME_TOL * time.abs().max(1.0),
                t1 + dynamics::TIME_TOL * t1.abs().max(1.0),
            );
            for &(te, dm) in ev[..n].iter().filter(|(te, _)| lo < *te && *te <= hi) {
                ctx.event(format_args!(
                    "payload event at t = {te} s: mass {dm:+} kg, now {} kg",
                    dynamics::mass(te, &self.params)
                ));
            }
        }
        self.state = y;
        self.set_outputs_with(t1, &mut rot);
        self.memo = rot;
        StepOutcome::Completed
    }

    fn write_hidden(&self, w: &mut StateWriter) {
        for v in self.state {
            w.f64(v);
        }
        w.f64(self.me.mass);
        w.bool(self.me.on_ground);
    }

    fn read_hidden(&mut self, r: &mut StateReader<'_>) -> Result<(), String> {
        let mut y = [0.0; dynamics::N];
        for (i, v) in y.iter_mut().enumerate() {
            *v = r.f64()?;
            if !v.is_finite() {
                return Err(format!(
                    "hidden state {} is {v} (not finite)",
                    dynamics::STATE_NAMES[i]
                ));
            }
        }
        let mass = r.f64()?;
        if !mass.is_finite() {
            return Err(format!("hidden mass {mass} is not finite"));
        }
        let on_ground = r.u8()? != 0;
        self.state = y;
        self.me = Discrete { mass, on_ground };
        Ok(())
    }
}

/// The states in the order of [`dynamics::State`], each with its derivative variable.
const STATES: [(&str, &str); dynamics::N] = [
    ("x", "der(x)"),
    ("y", "der(y)"),
    ("z", "der(z)"),
    ("vx", "der(vx)"),
    ("vy", "der(vy)"),
    ("vz", "der(vz)"),
    ("phi", "der(phi)"),
    ("theta", "der(theta)"),
    ("psi", "der(psi)"),
    ("omega_x", "der(omega_x)"),
    ("omega_y", "der(omega_y)"),
    ("omega_z", "der(omega_z)"),
    ("thrust_actual", "der(thrust_actual)"),
];

/// Model Exchange: the importer integrates the same [`dynamics::derivative`] the
/// Co-Simulation step integrates with RK4; the payload events are time events (the mass a
/// discrete state), the ground a mode switched at state events.
impl ModelExchange for QuadrotorPlant {
    const ME: MeDescription = MeDescription {
        states: &STATES,
        event_indicators: &["ground_gap", "lift_margin"],
        reinit: &["z", "vz"],
    };

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.state);
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.state.copy_from_slice(x);
    }

    /// 1 for positions [m], velocities [m/s], angles [rad] and rates [rad/s]; the weight
    /// m_start*g [N] (at least 1) for the thrust.
    fn nominals(&self, out: &mut [f64]) {
        out.fill(1.0);
        out[dynamics::THRUST] = (self.params.m_start * self.params.g).abs().max(1.0);
    }

    fn derivatives(&self, time: f64, dx: &mut [f64]) {
        let d = dynamics::derivative_in_mode(
            &mut dynamics::Memo::default(),
            time,
            &self.state,
            self.me.mass,
            self.me.on_ground,
            &self.inputs,
            &self.params,
        );
        dx.copy_from_slice(&d);
    }

    fn event_indicators(&self, time: f64, z: &mut [f64]) {
        let (me, inp, p) = (&self.me, &self.inputs, &self.params);
        z.copy_from_slice(&dynamics::event_indicators(
            time,
            &self.state,
            me.mass,
            me.on_ground,
            inp,
            p,
        ));
    }

    fn refresh(&mut self, time: f64) {
        let Discrete { mass, on_ground } = self.me;
        self.fill_outputs(time, mass, on_ground, &mut dynamics::Memo::default());
    }

    fn update_discrete_states(&mut self, time: f64, ctx: &mut StepContext<'_>) -> EventUpdate {
        let mut update = EventUpdate::default();
        let mass = dynamics::mass(time, &self.params);
        if mass != self.me.mass {
            ctx.event(format_args!(
                "payload event at t = {time} s: mass {} kg -> {mass} kg",
                self.me.mass
            ));
            self.me.mass = mass;
        }
        if self.params.ground {
            if dynamics::touch_down(&mut self.state) {
                update.values_changed = true;
                ctx.event(format_args!("touch-down at t = {time} s"));
            }
            let rest = dynamics::resting(time, &self.state, mass, &self.inputs, &self.params);
            if rest != self.me.on_ground {
                self.me.on_ground = rest;
                if rest {
                    ctx.event(format_args!("resting on the ground from t = {time} s"));
                } else {
                    ctx.event(format_args!("lift-off at t = {time} s"));
                }
            }
        }
        update.next_event_time = dynamics::next_event_after(time, &self.params);
        self.refresh(time);
        update
    }
}

#[cfg(test)]
mod tests;
