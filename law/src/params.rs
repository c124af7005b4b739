//! What parameters the law accepts: each real parameter's range (SPEC section 3; the FMU's
//! variable table and model description take theirs from here), the consistency rules between
//! parameters, and the refusal messages, word for word those the FMU logs (`a0 = -1 refused:
//! outside [0, inf]`, `inconsistent parameters: thrust_min = 5 > thrust_max = 1`). No allocation:
//! a refusal is a value whose `Display` writes the message.
#![forbid(unsafe_code)]

use crate::law::{Adaptation, AntiWindup, DerivativeForm, Inputs, Law, Params, Regressor};
use crate::observer::Observer;
use core::fmt;

/// A closed interval [min, max] of allowed values (infinite ends: unbounded; values must be
/// finite in any case).
pub type Range = (f64, f64);

const INF: f64 = f64::INFINITY;

/// The ranges of SPEC section 3, by parameter.
pub mod range {
    use super::{INF, Range};
    /// Non-negative gains.
    pub const NON_NEGATIVE: Range = (0.0, INF);
    /// Any finite value.
    pub const ANY: Range = (-INF, INF);
    /// p, q of r = q/p.
    pub const EXPONENT: Range = (1e-6, INF);
    /// delta [m/s].
    pub const DELTA: Range = (1e-9, INF);
    /// g [m/s2].
    pub const G: Range = (0.0, 100.0);
    /// Masses [kg]: m_hat_start, m_hat_min, m_hat_max, m_nominal.
    pub const MASS: Range = (1e-6, INF);
    /// singularity_floor [m].
    pub const SINGULARITY_FLOOR: Range = (1e-12, INF);
    /// cos_tilt_min [-].
    pub const COS_TILT_MIN: Range = (1e-3, 1.0);
    /// The observer's noise standard deviations: > 0 (1 nm is below any sensor's noise; beyond
    /// 1e9 the filter's squares lose all meaning).
    pub const SIGMA: Range = (1e-9, 1e9);
    /// The observer's process-noise intensities: >= 0.
    pub const INTENSITY: Range = (0.0, 1e9);
}

/// One real parameter: its name (SPEC section 3), its range and its field in [`Params`].
#[derive(Clone, Copy)]
pub struct Real {
    pub name: &'static str,
    pub range: Range,
    pub get: fn(&Params) -> f64,
    pub set: fn(&mut Params, f64),
}

macro_rules! reals {
    ($($name:ident $($field:ident).+ => $range:expr,)+) => {
        /// Every real parameter, in the order of the FMU's variable table.
        pub static REALS: &[Real] = &[$(Real {
            name: stringify!($name),
            range: $range,
            get: |p| p.$($field).+,
            set: |p, x| p.$($field).+ = x,
        }),+];
    };
}

reals! {
    a0 a0 => range::NON_NEGATIVE,
    b b => range::NON_NEGATIVE,
    beta beta => range::NON_NEGATIVE,
    p p => range::EXPONENT,
    q q => range::EXPONENT,
    delta delta => range::DELTA,
    k1 k1 => range::NON_NEGATIVE,
    k2 k2 => range::NON_NEGATIVE,
    gamma1 gamma1 => range::NON_NEGATIVE,
    gamma2 gamma2 => range::NON_NEGATIVE,
    g g => range::G,
    m_hat_start m_hat_start => range::MASS,
    d_hat_start d_hat_start => range::ANY,
    m_hat_min m_hat_min => range::MASS,
    m_hat_max m_hat_max => range::MASS,
    singularity_floor singularity_floor => range::SINGULARITY_FLOOR,
    beta_st beta_st => range::NON_NEGATIVE,
    k3 k3 => range::NON_NEGATIVE,
    k4 k4 => range::NON_NEGATIVE,
    m_nominal m_nominal => range::MASS,
    thrust_min thrust_min => range::ANY,
    thrust_max thrust_max => range::ANY,
    cos_tilt_min cos_tilt_min => range::COS_TILT_MIN,
    sigma_z tuning.sigma_z => range::SIGMA,
    sigma_vz tuning.sigma_vz => range::SIGMA,
    q_accel tuning.q_accel => range::INTENSITY,
    q_bias tuning.q_bias => range::INTENSITY,
}

/// The real parameter called `name`.
pub fn real(name: &str) -> Option<&'static Real> {
    REALS.iter().find(|r| r.name == name)
}

/// Why a value is not in its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RangeError {
    /// NaN or infinite.
    NotFinite(Range),
    /// Finite, outside [min, max].
    Outside(Range),
}

impl fmt::Display for RangeError {
    /// The FMU's words (`core::instance::check_real`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RangeError::NotFinite((min, max)) if min.is_finite() || max.is_finite() => {
                write!(f, "not a finite number (allowed: [{min}, {max}])")
            }
            RangeError::NotFinite(_) => f.write_str("not a finite number"),
            RangeError::Outside((min, max)) => write!(f, "outside [{min}, {max}]"),
        }
    }
}

/// Is `x` a finite number within `range`?
pub fn check_range(x: f64, range: Range) -> Result<(), RangeError> {
    if !x.is_finite() {
        Err(RangeError::NotFinite(range))
    } else if x < range.0 || x > range.1 {
        Err(RangeError::Outside(range))
    } else {
        Ok(())
    }
}

/// One broken consistency rule between parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inconsistency {
    /// thrust_min > thrust_max.
    ThrustLimits { min: f64, max: f64 },
    /// m_hat_min > m_hat_max.
    MassBounds { min: f64, max: f64 },
    /// m_hat_start outside [m_hat_min, m_hat_max] (LR-SMC, before initialization).
    MassStart { start: f64, min: f64, max: f64 },
}

impl fmt::Display for Inconsistency {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Inconsistency::ThrustLimits { min, max } => {
                write!(f, "thrust_min = {min} > thrust_max = {max}")
            }
            Inconsistency::MassBounds { min, max } => {
                write!(f, "m_hat_min = {min} > m_hat_max = {max}")
            }
            Inconsistency::MassStart { start, min, max } => write!(
                f,
                "m_hat_start = {start} outside [m_hat_min, m_hat_max] = [{min}, {max}]"
            ),
        }
    }
}

/// Every broken rule of [`consistency`] (at most the three there are), shown joined by "; ".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inconsistencies {
    found: [Option<Inconsistency>; 3],
}

impl Inconsistencies {
    /// The broken rules, in the order they are checked.
    pub fn iter(&self) -> impl Iterator<Item = &Inconsistency> {
        self.found.iter().flatten()
    }
}

impl fmt::Display for Inconsistencies {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, x) in self.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{x}")?;
        }
        Ok(())
    }
}

/// The consistency rules between parameters: thrust_min <= thrust_max, m_hat_min <= m_hat_max
/// and, before initialization (`initialized` false) under LR-SMC, m_hat_start within them (after
/// it m_hat_start no longer matters: it is a fixed parameter).
pub fn consistency(p: &Params, initialized: bool) -> Result<(), Inconsistencies> {
    let mut found = [None; 3];
    if p.thrust_min > p.thrust_max {
        found[0] = Some(Inconsistency::ThrustLimits {
            min: p.thrust_min,
            max: p.thrust_max,
        });
    }
    if p.m_hat_min > p.m_hat_max {
        found[1] = Some(Inconsistency::MassBounds {
            min: p.m_hat_min,
            max: p.m_hat_max,
        });
    }
    if !initialized
        && p.law == Law::LrSmc
        && !(p.m_hat_min <= p.m_hat_start && p.m_hat_start <= p.m_hat_max)
    {
        found[2] = Some(Inconsistency::MassStart {
            start: p.m_hat_start,
            min: p.m_hat_min,
            max: p.m_hat_max,
        });
    }
    if found.iter().all(Option::is_none) {
        Ok(())
    } else {
        Err(Inconsistencies { found })
    }
}

/// Why a parameter set was refused, as the FMU words it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refusal {
    /// A real parameter outside its range: `{name} = {value} refused: {why}`.
    Range {
        name: &'static str,
        value: f64,
        why: RangeError,
    },
    /// An enumeration code that is no item: `{name} = {code} refused: no item of {type}
    /// (allowed: {item}={code}, ...)`.
    Code {
        name: &'static str,
        code: i32,
        type_name: &'static str,
        items: &'static [(&'static str, i32, &'static str)],
    },
    /// Consistency rules broken: `inconsistent parameters: {rules}`.
    Inconsistent(Inconsistencies),
    /// A step length that is not a finite number > 0: `h = {h} refused: the step must be finite
    /// and > 0`.
    Step { h: f64 },
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::Range { name, value, why } => write!(f, "{name} = {value} refused: {why}"),
            Refusal::Code {
                name,
                code,
                type_name,
                items,
            } => {
                write!(
                    f,
                    "{name} = {code} refused: no item of {type_name} (allowed: "
                )?;
                for (i, (item, c, _)) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{item}={c}")?;
                }
                f.write_str(")")
            }
            Refusal::Inconsistent(why) => write!(f, "inconsistent parameters: {why}"),
            Refusal::Step { h } => write!(f, "h = {h} refused: the step must be finite and > 0"),
        }
    }
}

/// A whole parameter set before initialization: every real in its range (the first one that is
/// not is refused), then the consistency rules.
pub fn check(p: &Params) -> Result<(), Refusal> {
    for r in REALS {
        let value = (r.get)(p);
        check_range(value, r.range).map_err(|why| Refusal::Range {
            name: r.name,
            value,
            why,
        })?;
    }
    consistency(p, false).map_err(Refusal::Inconsistent)
}

/// One input: its name (SPEC section 3) and its field in [`Inputs`].
pub type Input = (&'static str, fn(&Inputs) -> f64);

/// The inputs by name: any finite number.
pub static INPUTS: &[Input] = &[
    ("z", |i| i.z),
    ("vz", |i| i.vz),
    ("z_ref", |i| i.z_ref),
    ("vz_ref", |i| i.vz_ref),
    ("az_ref", |i| i.az_ref),
    ("phi", |i| i.phi),
    ("theta", |i| i.theta),
];

/// Every input a finite number (the first that is not is refused, as the FMU refuses it:
/// `z = NaN refused: not a finite number`).
pub fn check_inputs(inputs: &Inputs) -> Result<(), Refusal> {
    for (name, get) in INPUTS {
        let value = get(inputs);
        check_range(value, range::ANY).map_err(|why| Refusal::Range { name, value, why })?;
    }
    Ok(())
}

/// A step length: finite and > 0.
pub fn check_step(h: f64) -> Result<(), Refusal> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Refusal::Step { h })
    }
}

/// The switches of a parameter set from their enumeration codes (what the FMU and the C API
/// store), each refused with the FMU's message when it is no item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Codes {
    pub law: i32,
    pub derivative_form: i32,
    pub adaptation: i32,
    pub anti_windup: i32,
    pub regressor: i32,
    pub observer: i32,
}

impl Default for Codes {
    /// [`Codes::DEFAULT`].
    fn default() -> Self {
        Codes::DEFAULT
    }
}

impl Codes {
    /// The codes of [`Params::DEFAULT`]'s switches.
    pub const DEFAULT: Codes = Codes::of(&Params::DEFAULT);

    /// The codes of `p`'s switches.
    pub const fn of(p: &Params) -> Codes {
        Codes {
            law: p.law.code(),
            derivative_form: p.derivative_form.code(),
            adaptation: p.adaptation.code(),
            anti_windup: p.anti_windup.code(),
            regressor: p.regressor.code(),
            observer: p.observer.code(),
        }
    }

    /// Writes the switches into `p`; the first code that is no item is refused (`p` then keeps
    /// the switches decoded before it).
    pub fn apply(&self, p: &mut Params) -> Result<(), Refusal> {
        macro_rules! decode {
            ($($field:ident: $t:ty),+) => {$(
                p.$field = <$t>::from_code(self.$field).ok_or(Refusal::Code {
                    name: stringify!($field),
                    code: self.$field,
                    type_name: <$t>::TYPE_NAME,
                    items: <$t>::ITEMS,
                })?;
            )+};
        }
        decode!(
            law: Law,
            derivative_form: DerivativeForm,
            adaptation: Adaptation,
            anti_windup: AntiWindup,
            regressor: Regressor,
            observer: Observer
        );
        Ok(())
    }
}
