//! The variable table: one entry per FMI variable, the single source of truth for a model's
//! interface. The FMI layer dispatches get/set through it and `fmu-build` writes
//! `modelDescription.xml` from it, so a name, unit, start value or causality is written once.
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
    /// `fmi2Real`. `min`/`max` are inclusive; values outside are refused.
    Real {
        unit: &'static str,
        start: f64,
        min: f64,
        max: f64,
        access: Access<M, f64>,
    },
    /// `fmi2Integer` with an inclusive range.
    Integer {
        start: i32,
        min: i32,
        max: i32,
        access: Access<M, i32>,
    },
    /// An Enumeration (set and got as `fmi2Integer`) of the named [`EnumType`].
    Enumeration {
        declared_type: &'static EnumType,
        start: i32,
        access: Access<M, i32>,
    },
    /// `fmi2Boolean`.
    Boolean {
        start: bool,
        access: Access<M, bool>,
    },
    /// `fmi2String`.
    String {
        start: &'static str,
        access: Access<M, String>,
    },
}

/// The FMI base type a value reference is got and set with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

impl<M> Kind<M> {
    pub fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
}

/// One row of a model's variable table.
pub struct Variable<M> {
    /// FMI name (a public interface: scripts drive the FMU by it).
    pub name: &'static str,
    /// Value reference. Equal to the row's index in the table (checked by [`check_table`]),
    /// so that get/set look a variable up in O(1).
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub description: &'static str,
    pub kind: Kind<M>,
    /// For outputs: the inputs this output is computed from in initialization mode
    /// (`dependencies` of `<InitialUnknowns>`). After initialization outputs change only in
    /// `fmi2DoStep`, so `<Outputs>` declares no direct feedthrough. Empty: depends on no input.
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
    /// May this variable be set in the given phase? `initialized` is true from
    /// `fmi2ExitInitializationMode` on (FMI 2.0 CS state table, set functions).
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
        vr: u32,
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr,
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
        vr: u32,
        name: &'static str,
        variability: Variability,
        unit: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
        access: Access<M, f64>,
    ) -> Self {
        Variable {
            name,
            vr,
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

    /// A Boolean output.
    pub const fn bool_output(
        vr: u32,
        name: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
        access: Access<M, bool>,
    ) -> Self {
        Variable {
            name,
            vr,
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
        vr: u32,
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
            vr,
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
        vr: u32,
        name: &'static str,
        variability: Variability,
        declared_type: &'static EnumType,
        start: i32,
        description: &'static str,
        access: Access<M, i32>,
    ) -> Self {
        Variable {
            name,
            vr,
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
