//! The plant's equations as plain functions: state derivative (eq. 1 and eq. 2 of the paper with
//! the drag of Table 1), the ground contact, one classical RK4 sub-step, the splitting of a
//! communication step at payload events and into equal sub-steps, and the outputs.
//!
//! The motor lag T' = (c - T)/motor_tau is linear with the command c held over the step, so it
//! is not integrated by RK4 (which is unstable on it for motor_tau below about dt/2.8) but solved
//! exactly: T(t + s) = c + (T(t) - c)*exp(-s/motor_tau). The other states see it through the
//! thrust of the RK4 stages, chosen so that RK4 integrates the thrust's transient into velocity and
//! position exactly (see [`Lag`]); every motor_tau >= 0 is stable.
//!
//! `python/src/hoverload/plant.py` is a transcription of this file: same equations, same
//! operation order, same splitting, so the two agree to the last bits (the elementary functions
//! here are [`math`]'s, Python's the C library's, at most 1 ulp apart; `test_plant_fmu.py`
//! derives its tolerance from that). Change both together.
#![forbid(unsafe_code)]

use crate::models::math;

/// Number of states: position, velocity, Euler angles, Euler angle rates, actual thrust.
pub const N: usize = 13;
/// The state vector, indexed by the constants below.
pub type State = [f64; N];

pub const X: usize = 0;
pub const Y: usize = 1;
pub const Z: usize = 2;
pub const VX: usize = 3;
pub const VY: usize = 4;
pub const VZ: usize = 5;
pub const PHI: usize = 6;
pub const THETA: usize = 7;
pub const PSI: usize = 8;
/// omega_x = phi', omega_y = theta', omega_z = psi' (Euler angle rates of eq. 2).
pub const WX: usize = 9;
pub const WY: usize = 10;
pub const WZ: usize = 11;
/// The thrust the rotors actually produce (a state only with `motor_tau > 0`).
pub const THRUST: usize = 12;

/// Names of the states in messages (the FMI output names where there is one).
pub const STATE_NAMES: [&str; N] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "phi",
    "theta",
    "psi",
    "omega_x",
    "omega_y",
    "omega_z",
    "actual thrust (motor lag state)",
];

/// Number of payload events.
pub const EVENTS: usize = 4;

/// Two instants closer than `TIME_TOL * max(1, |t|)` are the same instant: a payload event at
/// 20.0 and a communication point computed as 20000*0.001 coincide.
pub const TIME_TOL: f64 = 1e-9;

/// The model's parameters (SPEC section 3, names as the FMI variables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Mass at the start, before any payload event [kg].
    pub m_start: f64,
    /// Arm length [m]: documentation and torque mixing only; the inputs are torques.
    pub l: f64,
    /// Moments of inertia [kg.m2].
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    /// Translational drag [N.s/m].
    pub kd_x: f64,
    pub kd_y: f64,
    pub kd_z: f64,
    /// Rotational drag [N.m.s] on the Euler angle rates.
    pub kd_phi: f64,
    pub kd_theta: f64,
    pub kd_psi: f64,
    /// Gravitational acceleration [m/s2].
    pub g: f64,
    /// Payload events: times [s] and mass changes [kg] (delta 0: no event).
    pub load_time: [f64; EVENTS],
    pub load_delta: [f64; EVENTS],
    /// d(t) = d_bias + d_amplitude*sin(d_omega*t + d_phase) (+ the input d_ext).
    pub d_bias: f64,
    pub d_amplitude: f64,
    pub d_omega: f64,
    pub d_phase: f64,
    /// Upper thrust limit [N] (the lower limit is 0).
    pub thrust_max: f64,
    /// Time constant of the first-order motor lag [s]; 0: no lag.
    pub motor_tau: f64,
    /// The vehicle rests on z = 0 and never falls through.
    pub ground: bool,
    /// Longest RK4 sub-step [s].
    pub internal_step: f64,
}

impl Default for Params {
    /// The SPEC section 3 defaults (Table 1 of the paper).
    fn default() -> Self {
        Params {
            m_start: 2.0,
            l: 0.2,
            ixx: 1.25,
            iyy: 1.25,
            izz: 2.5,
            kd_x: 0.010,
            kd_y: 0.010,
            kd_z: 0.010,
            kd_phi: 0.012,
            kd_theta: 0.012,
            kd_psi: 0.012,
            g: 9.8,
            load_time: [0.0; EVENTS],
            load_delta: [0.0; EVENTS],
            d_bias: 0.0,
            d_amplitude: 0.0,
            d_omega: 0.0,
            d_phase: 0.0,
            thrust_max: 1e6,
            motor_tau: 0.0,
            ground: true,
            internal_step: 1e-3,
        }
    }
}

/// The inputs, held constant over a communication step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// Commanded total thrust [N] (clamped to [0, thrust_max]).
    pub thrust: f64,
    /// Body torques [N.m].
    pub tau_x: f64,
    pub tau_y: f64,
    pub tau_z: f64,
    /// Extra vertical force [N] added to d(t).
    pub d_ext: f64,
}

fn tol(t: f64) -> f64 {
    TIME_TOL * t.abs().max(1.0)
}

/// The commanded thrust limited to [0, thrust_max].
pub fn clamp_thrust(thrust: f64, thrust_max: f64) -> f64 {
    thrust.max(0.0).min(thrust_max)
}

/// Mass at time `t` [kg]: m_start plus every non-zero delta whose time is <= t.
pub fn mass(t: f64, p: &Params) -> f64 {
    let limit = t + tol(t);
    let mut m = p.m_start;
    for i in 0..EVENTS {
        if p.load_delta[i] != 0.0 && p.load_time[i] <= limit {
            m += p.load_delta[i];
        }
    }
    m
}

/// The payload events `(time, delta)` with a non-zero delta, sorted by time (stable).
pub fn events(p: &Params) -> ([(f64, f64); EVENTS], usize) {
    let mut ev = [(0.0, 0.0); EVENTS];
    let mut n = 0;
    for i in 0..EVENTS {
        if p.load_delta[i] != 0.0 {
            ev[n] = (p.load_time[i], p.load_delta[i]);
            n += 1;
        }
    }
    ev[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    (ev, n)
}

/// Every value m(t) takes after the start: `(time, mass)` after all events at exactly that
/// time, in time order. As t grows, [`mass`] includes the events in this order (its tolerance
/// can include an event slightly early, never out of order), so these are all its values
/// besides m_start.
pub fn mass_profile(p: &Params) -> ([(f64, f64); EVENTS], usize) {
    let (ev, n) = events(p);
    let mut out = [(0.0, 0.0); EVENTS];
    let mut k = 0;
    let mut m = p.m_start;
    for i in 0..n {
        m += ev[i].1;
        if i + 1 == n || ev[i + 1].0 != ev[i].0 {
            out[k] = (ev[i].0, m);
            k += 1;
        }
    }
    (out, k)
}

/// The vertical disturbance force d(t) [N], `d_ext` included.
pub fn disturbance(t: f64, p: &Params, d_ext: f64) -> f64 {
    disturbance_with(&mut Memo::default(), t, p, d_ext)
}

/// [`disturbance`] with the sine taken from (and kept in) `memo`.
#[inline]
pub fn disturbance_with(memo: &mut Memo, t: f64, p: &Params, d_ext: f64) -> f64 {
    p.d_bias + p.d_amplitude * memo.sin(p.d_omega * t + p.d_phase) + d_ext
}

/// The rotation matrix R of eq. 1 (body to earth, Z-Y-X Euler angles `phi`, `theta`, `psi`
/// [rad]), as rows: R = Rz(psi) Ry(theta) Rx(phi).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = (math::sin(phi), math::cos(phi));
    let (sp, cp) = (math::sin(theta), math::cos(theta));
    let (sy, cy) = (math::sin(psi), math::cos(psi));
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The body z axis in earth axes, R*[0, 0, 1] (the third column of [`rotation`], same
/// operations): the direction of the thrust.
pub fn thrust_axis(phi: f64, theta: f64, psi: f64) -> [f64; 3] {
    let (sr, cr) = (math::sin(phi), math::cos(phi));
    let sp = math::sin(theta);
    let cp = math::cos(theta);
    let (sy, cy) = (math::sin(psi), math::cos(psi));
    [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr]
}

/// The thrust acting now: the lag state, or the clamped command without lag.
fn acting_thrust(y: &State, inp: &Inputs, p: &Params) -> f64 {
    if p.motor_tau > 0.0 {
        y[THRUST]
    } else {
        clamp_thrust(inp.thrust, p.thrust_max)
    }
}

/// The exact motor lag over one RK4 sub-step of length dt (motor_tau > 0, x = dt/motor_tau):
/// with A = T(t) - c the transient at the sub-step's start, the lag state ends at
/// c + A*`decay` (decay = exp(-x), exact), and the four RK4 stages take the thrust
/// c + A*(1, `mid`, `mid`, `end`).
///
/// RK4 adds dt*(k1 + 2 k2 + 2 k3 + k4)/6 to the velocity and dt*v + dt^2*(k1 + k2 + k3)/6 to the
/// position, so the stage values integrate the transient A*exp(-s/motor_tau) exactly into both when
/// (1 + 4 mid + end)/6 = p1 = (1 - exp(-x))/x (its mean over the sub-step) and
/// (1 + 2 mid)/6 = p2 = (x - 1 + exp(-x))/x^2 (its first moment): mid = 3 p2 - 1/2,
/// end = 6 p1 - 1 - 4 mid. For dt << motor_tau these are exp(-x/2) and exp(-x) up to O(x^3), so
/// RK4 keeps its fourth order; for dt >> motor_tau (mid -> -1/2, end -> 1) the transient's
/// impulse A*motor_tau still reaches the velocity exactly, instead of Simpson's A*dt/6. Only
/// the drag and attitude couplings of the transient are left to RK4's approximation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lag {
    pub decay: f64,
    pub mid: f64,
    pub end: f64,
}

impl Lag {
    /// The lag over a sub-step of length `dt` [s] with time constant `motor_tau` > 0 [s].
    pub fn over(dt: f64, motor_tau: f64) -> Lag {
        let x = dt / motor_tau;
        let decay = math::exp(-x);
        let (p1, p2) = if x < 1.0 {
            // p2 = sum_k (-x)^k/(k+2)! = (1 - x/3*(1 - x/4*(1 - ...)))/2, to rounding for x < 1
            // (the closed form loses digits there); the same operations as plant.py.
            let mut s = 1.0;
            let mut j = 20.0;
            while j >= 3.0 {
                s = 1.0 - x / j * s;
                j -= 1.0;
            }
            (-math::exp_m1(-x) / x, 0.5 * s)
        } else {
            let p1 = -math::exp_m1(-x) / x;
            (p1, (1.0 - p1) / x)
        };
        let mid = 3.0 * p2 - 0.5;
        Lag {
            decay,
            mid,
            end: 6.0 * p1 - 1.0 - 4.0 * mid,
        }
    }
}

/// The state derivative at time `t` with mass `m` and the held inputs.
///
/// ```text
/// [x, y, z]'' = (R*[0, 0, T] + [0, 0, d(t)] - [kd_x vx, kd_y vy, kd_z vz]) / m - [0, 0, g]
/// phi''   = theta' psi' (Iyy - Izz)/Ixx + (tau_x - kd_phi phi')/Ixx
/// theta'' = phi' psi' (Izz - Ixx)/Iyy + (tau_y - kd_theta theta')/Iyy
/// psi''   = phi' theta' (Ixx - Iyy)/Izz + (tau_z - kd_psi psi')/Izz
/// T'      = (clamp(thrust) - T)/motor_tau     (T = clamp(thrust) when motor_tau = 0)
/// ```
///
/// (The stepping does not integrate T' but solves the lag exactly, see [`Lag`].)
pub fn derivative(t: f64, y: &State, m: f64, inp: &Inputs, p: &Params) -> State {
    derivative_with(&mut Memo::default(), t, y, m, inp, p)
}

/// Values the plant computes again and again from the same inputs, kept by the bits of those
/// inputs, so that a hit returns exactly what the computation would:
///
/// - the thrust axis of the last angles: the stages of an RK4 sub-step (and the sub-steps of a
///   step) often share the attitude (always while hovering without torques), and the axis costs
///   three sin_cos;
/// - the disturbance's sine at its last two arguments: the two middle stages of a sub-step share
///   their time, and the outputs at the end of a step take the time of its last stage;
/// - the motor lag of the last sub-step length: an exp, an expm1 and a series of 18 divisions,
///   the same every step on a fixed grid.
///
/// A cache, not a state: two plants with different memos are equal (`PartialEq`), and the FMU
/// state does not hold it.
#[derive(Debug, Clone, Default)]
pub struct Memo {
    axis: Option<([u64; 3], [f64; 3])>,
    sines: [Option<(u64, f64)>; 2],
    next_sine: usize,
    lag: Option<([u64; 2], Lag)>,
}

impl PartialEq for Memo {
    fn eq(&self, _: &Memo) -> bool {
        true // a cache never tells two plants apart
    }
}

impl Memo {
    /// R(phi, theta, psi)*[0, 0, 1], computed only when the angles differ from the last call's.
    #[inline]
    pub fn axis(&mut self, phi: f64, theta: f64, psi: f64) -> &[f64; 3] {
        let key = [phi.to_bits(), theta.to_bits(), psi.to_bits()];
        if self.axis.as_ref().is_some_and(|(k, _)| *k != key) {
            self.axis = None;
        }
        &self
            .axis
            .get_or_insert_with(|| (key, thrust_axis(phi, theta, psi)))
            .1
    }

    /// sin(x), computed only when x differs from both of the last two arguments.
    #[inline]
    pub fn sin(&mut self, x: f64) -> f64 {
        let key = x.to_bits();
        if let Some((_, v)) = self.sines.iter().flatten().find(|(k, _)| *k == key) {
            return *v;
        }
        let v = math::sin(x);
        self.sines[self.next_sine] = Some((key, v));
        self.next_sine ^= 1;
        v
    }

    /// [`Lag::over`]`(dt, motor_tau)`, computed only when either differs from the last call's.
    #[inline]
    pub fn lag(&mut self, dt: f64, motor_tau: f64) -> Lag {
        let key = [dt.to_bits(), motor_tau.to_bits()];
        match self.lag {
            Some((k, lag)) if k == key => lag,
            _ => {
                let lag = Lag::over(dt, motor_tau);
                self.lag = Some((key, lag));
                lag
            }
        }
    }
}

/// [`derivative`] with the rotation matrix taken from (and kept in) `rot`.
#[inline]
pub fn derivative_with(
    rot: &mut Memo,
    t: f64,
    y: &State,
    m: f64,
    inp: &Inputs,
    p: &Params,
) -> State {
    let thrust = acting_thrust(y, inp, p);
    let axis = *rot.axis(y[PHI], y[THETA], y[PSI]);
    let f = [axis[0] * thrust, axis[1] * thrust, axis[2] * thrust];
    let d = disturbance_with(rot, t, p, inp.d_ext);
    let (wx, wy, wz) = (y[WX], y[WY], y[WZ]);
    let mut dy = [0.0; N];
    dy[X] = y[VX];
    dy[Y] = y[VY];
    dy[Z] = y[VZ];
    dy[VX] = (f[0] - p.kd_x * y[VX]) / m;
    dy[VY] = (f[1] - p.kd_y * y[VY]) / m;
    dy[VZ] = (f[2] + d - p.kd_z * y[VZ]) / m - p.g;
    dy[PHI] = wx;
    dy[THETA] = wy;
    dy[PSI] = wz;
    dy[WX] = wy * wz * (p.iyy - p.izz) / p.ixx + (inp.tau_x - p.kd_phi * wx) / p.ixx;
    dy[WY] = wx * wz * (p.izz - p.ixx) / p.iyy + (inp.tau_y - p.kd_theta * wy) / p.iyy;
    dy[WZ] = wx * wy * (p.ixx - p.iyy) / p.izz + (inp.tau_z - p.kd_psi * wz) / p.izz;
    dy[THRUST] = if p.motor_tau > 0.0 {
        (clamp_thrust(inp.thrust, p.thrust_max) - y[THRUST]) / p.motor_tau
    } else {
        0.0
    };
    dy
}

/// Vertical acceleration the vehicle would have at rest (vz = 0) at time `t` [m/s2]: the
/// thrust lifts it off the ground where this is > 0.
pub fn vertical_acceleration_at_rest(t: f64, y: &State, m: f64, inp: &Inputs, p: &Params) -> f64 {
    let mut rest = *y;
    rest[VZ] = 0.0;
    derivative(t, &rest, m, inp, p)[VZ]
}

/// On the ground and unable to lift: `ground` on, z <= 0, vz <= 0 and the net vertical
/// acceleration at rest <= 0. Such a state is held at z = 0, vz = 0.
pub fn resting(t: f64, y: &State, m: f64, inp: &Inputs, p: &Params) -> bool {
    p.ground && y[Z] <= 0.0 && y[VZ] <= 0.0 && vertical_acceleration_at_rest(t, y, m, inp, p) <= 0.0
}

/// One classical RK4 sub-step from `t` of length `dt`, with the ground contact: a resting
/// vehicle (decided at the start of the sub-step) is held at z = 0, vz = 0, and a vehicle that
/// would end the sub-step below the ground stops on it (inelastic touch-down). The ground acts
/// on the vertical channel only; x, y and the attitude are integrated as in free flight.
///
/// With motor lag the actual thrust is not an RK4 state: the stages take the thrust of
/// [`Lag::over`]`(dt, motor_tau)` and the sub-step ends on the exact lag response.
pub fn rk4_substep(t: f64, dt: f64, y: &State, m: f64, inp: &Inputs, p: &Params) -> State {
    let lag = (p.motor_tau > 0.0).then(|| Lag::over(dt, p.motor_tau));
    rk4_substep_with(&mut Memo::default(), t, dt, y, m, inp, p, lag.as_ref())
}

/// [`rk4_substep`] with the rotation matrices shared through `rot` (same result) and the lag
/// of the sub-step computed by the caller (`Some` exactly when motor_tau > 0).
#[allow(clippy::too_many_arguments)]
pub fn rk4_substep_with(
    rot: &mut Memo,
    t: f64,
    dt: f64,
    y: &State,
    m: f64,
    inp: &Inputs,
    p: &Params,
    lag: Option<&Lag>,
) -> State {
    let rest = resting(t, y, m, inp, p);
    let half = 0.5 * dt;
    let th = t + half;
    let t1 = t + dt;
    // The lag's transient at the start and the stage thrusts (unused without lag).
    let command = clamp_thrust(inp.thrust, p.thrust_max);
    let transient = y[THRUST] - command;
    let k1 = derivative_with(rot, t, y, m, inp, p);
    let mut y2 = [0.0; N];
    for i in 0..N {
        y2[i] = y[i] + half * k1[i];
    }
    if let Some(lag) = lag {
        y2[THRUST] = command + transient * lag.mid;
    }
    let k2 = derivative_with(rot, th, &y2, m, inp, p);
    let mut y3 = [0.0; N];
    for i in 0..N {
        y3[i] = y[i] + half * k2[i];
    }
    if let Some(lag) = lag {
        y3[THRUST] = command + transient * lag.mid;
    }
    let k3 = derivative_with(rot, th, &y3, m, inp, p);
    let mut y4 = [0.0; N];
    for i in 0..N {
        y4[i] = y[i] + dt * k3[i];
    }
    if let Some(lag) = lag {
        y4[THRUST] = command + transient * lag.end;
    }
    let k4 = derivative_with(rot, t1, &y4, m, inp, p);
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    if let Some(lag) = lag {
        out[THRUST] = command + transient * lag.decay;
    }
    if p.ground && (rest || out[Z] < 0.0) {
        out[Z] = 0.0;
        out[VZ] = 0.0;
    }
    out
}

/// The number of equal sub-steps of a segment of length `span`: the smallest n with
/// span/n <= internal_step (up to a relative 1e-9, so 7 ms at 1 ms is 7 sub-steps), at least 1.
pub fn substeps(span: f64, internal_step: f64) -> u64 {
    let n = (span / internal_step - 1e-9).ceil();
    if n >= 1.0 { n as u64 } else { 1 }
}

/// The points that split `[t0, t1]`: t0, every payload event strictly inside (farther than
/// the time tolerance from both ends), t1, in increasing order. Returns the points and their
/// count. Coincident events give zero-length segments, which [`advance`] skips.
pub fn cuts(t0: f64, t1: f64, p: &Params) -> ([f64; EVENTS + 2], usize) {
    let (ev, n_ev) = events(p);
    let mut pts = [0.0; EVENTS + 2];
    pts[0] = t0;
    let mut n = 1;
    let (lo, hi) = (t0 + tol(t0), t1 - tol(t1));
    for &(te, _) in &ev[..n_ev] {
        if lo < te && te < hi {
            pts[n] = te;
            n += 1;
        }
    }
    pts[n] = t1;
    (pts, n + 1)
}

/// Most RK4 sub-steps one communication step may take (about 3 s of computing; 2.8 h of
/// simulated time at the default internal step). A longer step is refused before anything is
/// integrated, so that `fmi2DoStep` always returns in bounded time.
pub const MAX_SUBSTEPS: u64 = 10_000_000;

/// Why a step could not be completed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step would need more than [`MAX_SUBSTEPS`] sub-steps (`n` saturates).
    TooLong { substeps: u64 },
    /// The mass on a segment starting at `time` is not positive.
    Mass { time: f64, mass: f64 },
    /// A state is not finite at the end of the step.
    NonFinite { state: &'static str, value: f64 },
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::TooLong { substeps } => write!(
                f,
                "the step needs {substeps} RK4 sub-steps of at most internal_step, more than the {MAX_SUBSTEPS} allowed in one step; nothing was integrated: take shorter communication steps"
            ),
            StepError::Mass { time, mass } => write!(
                f,
                "the mass is {mass} kg (not positive) from t = {time} s on, after the payload events; the plant cannot continue"
            ),
            StepError::NonFinite { state, value } => write!(
                f,
                "the state {state} became {value} (not finite); the inputs or parameters drive the plant out of range"
            ),
        }
    }
}

/// Integrate from `t0` to `t1` with the inputs held: split at the payload events inside the
/// step, each segment into equal RK4 sub-steps no longer than `internal_step`, the mass
/// constant on a segment (the value at its start). Returns the state at `t1` and the number of
/// sub-steps taken, or why the step fails (`y0` is left as it was).
pub fn advance(
    t0: f64,
    t1: f64,
    y0: &State,
    inp: &Inputs,
    p: &Params,
) -> Result<(State, u64), StepError> {
    advance_with(&mut Memo::default(), t0, t1, y0, inp, p)
}

/// [`advance`] with the rotation matrices shared through `rot` (same result); `rot` then holds
/// the matrix of the last attitude, which the outputs at `t1` can reuse.
pub fn advance_with(
    rot: &mut Memo,
    t0: f64,
    t1: f64,
    y0: &State,
    inp: &Inputs,
    p: &Params,
) -> Result<(State, u64), StepError> {
    let mut y = *y0;
    if p.motor_tau <= 0.0 {
        // No lag: the acting thrust is the clamped command (kept in the state for a reader).
        y[THRUST] = clamp_thrust(inp.thrust, p.thrust_max);
    }
    let (pts, n_pts) = cuts(t0, t1, p);
    let planned = pts[..n_pts]
        .windows(2)
        .filter(|w| w[1] - w[0] > 0.0)
        .fold(0u64, |n, w| {
            n.saturating_add(substeps(w[1] - w[0], p.internal_step))
        });
    if planned > MAX_SUBSTEPS || !(t1 - t0).is_finite() {
        return Err(StepError::TooLong { substeps: planned });
    }
    let mut total = 0;
    for w in pts[..n_pts].windows(2) {
        let (a, b) = (w[0], w[1]);
        let span = b - a;
        if span <= 0.0 {
            continue;
        }
        let m = mass(a, p);
        if m <= 0.0 || m.is_nan() {
            return Err(StepError::Mass { time: a, mass: m });
        }
        let n = substeps(span, p.internal_step);
        let dt = span / n as f64;
        let lag = (p.motor_tau > 0.0).then(|| rot.lag(dt, p.motor_tau));
        for i in 0..n {
            let t = a + i as f64 * dt;
            y = rk4_substep_with(rot, t, dt, &y, m, inp, p, lag.as_ref());
        }
        total += n;
    }
    let m1 = mass(t1, p);
    if m1 <= 0.0 || m1.is_nan() {
        return Err(StepError::Mass { time: t1, mass: m1 });
    }
    if let Some(i) = (0..N).find(|&i| !y[i].is_finite()) {
        return Err(StepError::NonFinite {
            state: STATE_NAMES[i],
            value: y[i],
        });
    }
    Ok((y, total))
}

/// The output `az` at time `t`: the vertical acceleration of state `y` with the held inputs,
/// 0 while the vehicle rests on the ground.
pub fn vertical_acceleration(t: f64, y: &State, inp: &Inputs, p: &Params) -> f64 {
    vertical_acceleration_with(&mut Memo::default(), t, y, inp, p)
}

/// [`vertical_acceleration`] with the rotation matrix taken from (and kept in) `rot`.
pub fn vertical_acceleration_with(
    rot: &mut Memo,
    t: f64,
    y: &State,
    inp: &Inputs,
    p: &Params,
) -> f64 {
    let m = mass(t, p);
    if resting(t, y, m, inp, p) {
        0.0
    } else {
        derivative_with(rot, t, y, m, inp, p)[VZ]
    }
}

// ----- Model Exchange ------------------------------------------------------------------------
//
// The importer integrates [`derivative`] itself; the ground is a mode (resting or not) switched
// at state events and the payload events are time events, so the mass is a discrete state that
// changes only in Event Mode. The Co-Simulation step above integrates the same [`derivative`]
// with RK4 and resolves the same events inside the step (payload events by splitting exactly,
// the ground by stopping on it at the end of the sub-step that crosses it).

/// The state derivative in the ground mode `on_ground`: resting, the vertical channel is held
/// (z' = vz' = 0); x, y and the attitude move as in free flight, as in [`rk4_substep`].
pub fn derivative_in_mode(
    rot: &mut Memo,
    t: f64,
    y: &State,
    m: f64,
    on_ground: bool,
    inp: &Inputs,
    p: &Params,
) -> State {
    let mut dy = derivative_with(rot, t, y, m, inp, p);
    if on_ground {
        dy[Z] = 0.0;
        dy[VZ] = 0.0;
    }
    dy
}

/// The ground gap's offset [m]: flying, the gap is z + this, so that it is never exactly 0
/// right after a lift-off (at z = 0): an importer that detects a crossing as z*z_prev < 0
/// (the FMU Compliance Checker) would otherwise miss the next touch-down. The touch-down is
/// then found 1 nm below the ground, where the event puts the vehicle back on it.
pub const GROUND_GAP_OFFSET: f64 = 1e-9;
/// The lift margin's offset [m/s2]: resting, the margin is the acceleration at rest minus
/// this, so that it is never exactly 0 while the thrust exactly balances the weight.
pub const LIFT_MARGIN_OFFSET: f64 = 1e-9;

/// The event indicators: `[ground gap, lift margin]`. Flying with the ground on, the gap is
/// z + [`GROUND_GAP_OFFSET`] (touch-down where it crosses 0); resting, the lift margin is the
/// vertical acceleration at rest minus [`LIFT_MARGIN_OFFSET`] (lift-off where it crosses 0).
/// The indicator of the other mode is a constant of the sign it has in that mode (1, -1), so it
/// never crosses.
pub fn event_indicators(
    t: f64,
    y: &State,
    m: f64,
    on_ground: bool,
    inp: &Inputs,
    p: &Params,
) -> [f64; 2] {
    if !p.ground {
        [1.0, -1.0]
    } else if on_ground {
        [
            1.0,
            vertical_acceleration_at_rest(t, y, m, inp, p) - LIFT_MARGIN_OFFSET,
        ]
    } else {
        [y[Z] + GROUND_GAP_OFFSET, -1.0]
    }
}

/// The inelastic touch-down of an event: a state at or below the ground is put on it and a
/// downward velocity stopped. Returns whether a state changed.
pub fn touch_down(y: &mut State) -> bool {
    let mut changed = false;
    if y[Z] <= 0.0 {
        if y[Z] < 0.0 {
            y[Z] = 0.0;
            changed = true;
        }
        if y[VZ] < 0.0 {
            y[VZ] = 0.0;
            changed = true;
        }
    }
    changed
}

/// The first payload event after `t` (later than the time tolerance), if any: the next time
/// event of Model Exchange.
pub fn next_event_after(t: f64, p: &Params) -> Option<f64> {
    let (ev, n) = events(p);
    ev[..n].iter().map(|e| e.0).find(|&te| te > t + tol(t))
}
