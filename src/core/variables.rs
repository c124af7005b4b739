//! The variable table: one entry per FMI variable, the single source of truth for a model's
//! interface (version-free). The core dispatches get/set through it for both FMI layers and
//! `fmu-build` writes each version's `modelDescription.xml` from it, so a name, unit, start
//! value or causality is written once. Value references are the row indices, assigned by
//! [`numbered`].
#![forbid(unsafe_code)]

/// `causality` attribute of a ScalarVariable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

/// `variability` attribute of a ScalarVariable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    pub fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// Accessor from a model to the storage of one variable.
pub type Access<M, T> = fn(&mut M) -> &mut T;

/// The type of a variable, its start value and range, and where its value lives in the model.
pub enum Kind<M> {
    /// A Real (FMI 2.0 Real, FMI 3.0 Float64). `min`/`max` are inclusive; values outside are refused.
    Real {
        unit: &'static str,
        start: f64,
        min: f64,
        max: f64,
        access: Access<M, f64>,
    },
    /// An Integer (FMI 2.0 Integer, FMI 3.0 Int32) with an inclusive range.
    Integer {
        start: i32,
        min: i32,
        max: i32,
        access: Access<M, i32>,
    },
    /// An Enumeration of the named [`EnumType`] (set and got as FMI 2.0 Integer, FMI 3.0 Int64).
    Enumeration {
        declared_type: &'static EnumType,
        start: i32,
        access: Access<M, i32>,
    },
    /// A Boolean.
    Boolean {
        start: bool,
        access: Access<M, bool>,
    },
    /// A String.
    String {
        start: &'static str,
        access: Access<M, String>,
    },
}

/// The type of a table row, without its data: what the FMI layers map to their own C types
/// (FMI 2.0: Real, Integer (also the Enumerations), Boolean, String; FMI 3.0: Float64, Int32,
/// Int64 for the Enumerations, Boolean, String).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum BaseType {
    Real = 0,
    Integer = 1,
    Enumeration = 2,
    Boolean = 3,
    String = 4,
}

impl BaseType {
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// Which table types one get/set function of a version accepts, and that function's type name
/// in the version's words (for the refusal "is of type X, not Y").
#[derive(Debug, Clone, Copy)]
pub struct TypeSel {
    /// Bits of [`BaseType::bit`].
    pub accepts: u8,
    pub name: &'static str,
    /// The version's name of each table type (for the refused variable's type).
    pub names: &'static TypeNames,
}

/// A version's name of each [`BaseType`], in [`BaseType`] order.
pub type TypeNames = [&'static str; 5];

impl<M> Kind<M> {
    pub const fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } => BaseType::Integer,
            Kind::Enumeration { .. } => BaseType::Enumeration,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
}

/// One row of a model's variable table.
pub struct Variable<M> {
    /// FMI name (a public interface: scripts drive the FMU by it).
    pub name: &'static str,
    /// Value reference: the row's index in the table, assigned by [`numbered`] (and checked by
    /// [`check_table`]), so that get/set look a variable up in O(1). Rows are written with 0.
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub description: &'static str,
    pub kind: Kind<M>,
    /// For outputs: the inputs this output is computed from in initialization mode
    /// (`dependencies` of `<InitialUnknowns>`). After initialization outputs change only in
    /// the step function, so `<Outputs>` declares no direct feedthrough. Empty: depends on no input.
    pub depends_on: &'static [&'static str],
}

/// An FMI Enumeration type (`<SimpleType>` with `<Enumeration>` items).
#[derive(Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    /// `(item name, value, description)`.
    pub items: &'static [(&'static str, i32, &'static str)],
}

impl EnumType {
    pub fn contains(&self, value: i32) -> bool {
        self.items.iter().any(|&(_, v, _)| v == value)
    }

    pub fn item_name(&self, value: i32) -> Option<&'static str> {
        self.items
            .iter()
            .find(|&&(_, v, _)| v == value)
            .map(|&(n, _, _)| n)
    }
}

impl<M> Variable<M> {
    /// May this variable be set in the given phase? `initialized` is true from the end of
    /// initialization mode on (both versions' state tables, set functions).
    pub fn settable(&self, initialized: bool) -> Result<(), &'static str> {
        match (self.causality, self.variability) {
            (_, Variability::Constant) => Err("is a constant"),
            (Causality::Output, _) | (Causality::Local, _) => Err("is not an input or a parameter"),
            (Causality::Input, _) => Ok(()),
            (Causality::Parameter, Variability::Tunable) => Ok(()),
            (Causality::Parameter, _) if !initialized => Ok(()),
            (Causality::Parameter, _) => {
                Err("is a fixed parameter and cannot be changed after initialization")
            }
        }
    }

    /// Copy this variable's start value into `model`.
    pub fn apply_start(&self, model: &mut M) {
        match &self.kind {
            Kind::Real { start, access, .. } => *access(model) = *start,
            Kind::Integer { start, access, .. } | Kind::Enumeration { start, access, .. } => {
                *access(model) = *start
            }
            Kind::Boolean { start, access } => *access(model) = *start,
            Kind::String { start, access } => {
                let s = access(model);
                s.clear();
                s.push_str(start);
            }
        }
    }
}

/// A table with each row's value reference set to its index: the one place value references
/// are assigned (`pub static TABLE: &[Variable<M>] = &numbered([...]);`).
pub const fn numbered<M, const N: usize>(mut rows: [Variable<M>; N]) -> [Variable<M>; N] {
    let mut i = 0;
    while i < N {
        rows[i].vr = i as u32;
        i += 1;
    }
    rows
}

/// Check a table's invariants: value reference equals row index, unique names, outputs'
/// dependencies name inputs, start values inside their ranges and enumerations. Returns every
/// problem found.
pub fn check_table<M>(table: &[Variable<M>]) -> Vec<String> {
    let mut problems = Vec::new();
    for (i, v) in table.iter().enumerate() {
        if v.vr as usize != i {
            problems.push(format!(
                "{}: value reference {} is not its row {}",
                v.name, v.vr, i
            ));
        }
        if table[..i].iter().any(|w| w.name == v.name) {
            problems.push(format!("{}: duplicate name", v.name));
        }
        if v.description.trim().is_empty() {
            problems.push(format!("{}: no description", v.name));
        }
        for dep in v.depends_on {
            match table.iter().find(|w| w.name == *dep) {
                Some(w) if w.causality == Causality::Input => {}
                _ => problems.push(format!("{}: dependency {} is not an input", v.name, dep)),
            }
        }
        if !v.depends_on.is_empty() && v.causality != Causality::Output {
            problems.push(format!("{}: only outputs list dependencies", v.name));
        }
        match &v.kind {
            Kind::Real {
                start,
                min,
                max,
                unit,
                ..
            } => {
                if !(min <= start && start <= max && start.is_finite()) {
                    problems.push(format!(
                        "{}: start {} outside [{}, {}]",
                        v.name, start, min, max
                    ));
                }
                if unit.is_empty() {
                    problems.push(format!("{}: no unit", v.name));
                }
            }
            Kind::Integer {
                start, min, max, ..
            } => {
                if !(min <= start && start <= max) {
                    problems.push(format!(
                        "{}: start {} outside [{}, {}]",
                        v.name, start, min, max
                    ));
                }
            }
            Kind::Enumeration {
                declared_type,
                start,
                ..
            } => {
                if !declared_type.contains(*start) {
                    problems.push(format!(
                        "{}: start {} is no item of {}",
                        v.name, start, declared_type.name
                    ));
                }
            }
            Kind::Boolean { .. } | Kind::String { .. } => {}
        }
        if v.causality == Causality::Input && v.variability == Variability::Fixed {
            problems.push(format!("{}: an input cannot be fixed", v.name));
        }
    }
    problems
}

/// Concise constructors for table rows.
impl<M> Variable<M> {
    /// A continuous Real input with start value 0.
    pub const fn real_input(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Input,
            variability: Variability::Continuous,
            description,
            kind: Kind::Real {
                unit,
                start: 0.0,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
                access,
            },
            depends_on: &[],
        }
    }

    /// A Real output (`variability` continuous or discrete) that depends directly on `depends_on`.
    pub const fn real_output(
        name: &'static str,
        variability: Variability,
        unit: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Output,
            variability,
            description,
            kind: Kind::Real {
                unit,
                start: 0.0,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
                access,
            },
            depends_on,
        }
    }

    /// A continuous Real local: a calculated variable the importer can read but not set (the
    /// Model Exchange state derivatives, event indicators, internal states).
    pub const fn real_local(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Local,
            variability: Variability::Continuous,
            description,
            kind: Kind::Real {
                unit,
                start: 0.0,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
                access,
            },
            depends_on: &[],
        }
    }

    /// A Boolean output.
    pub const fn bool_output(
        name: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
        access: Access<M, bool>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Output,
            variability: Variability::Discrete,
            description,
            kind: Kind::Boolean {
                start: false,
                access,
            },
            depends_on,
        }
    }

    /// A Real parameter with its inclusive range.
    #[allow(clippy::too_many_arguments)]
    pub const fn real_parameter(
        name: &'static str,
        variability: Variability,
        unit: &'static str,
        start: f64,
        range: (f64, f64),
        description: &'static str,
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Parameter,
            variability,
            description,
            kind: Kind::Real {
                unit,
                start,
                min: range.0,
                max: range.1,
                access,
            },
            depends_on: &[],
        }
    }

    /// An Enumeration parameter.
    pub const fn enum_parameter(
        name: &'static str,
        variability: Variability,
        declared_type: &'static EnumType,
        start: i32,
        description: &'static str,
        access: Access<M, i32>,
    ) -> Self {
        Variable {
            name,
            vr: 0,
            causality: Causality::Parameter,
            variability,
            description,
            kind: Kind::Enumeration {
                declared_type,
                start,
                access,
            },
            depends_on: &[],
        }
    }
}
