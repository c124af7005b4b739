//! `fmi2Status` as a Rust enum (values as in `fmi2FunctionTypes.h`).
#![forbid(unsafe_code)]

/// The status every FMI function returns. Ordered by severity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    /// The name used in log messages and documentation (`fmi2OK`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// The log category a message of this status belongs to.
    pub fn category(self) -> crate::fmi2::Category {
        use crate::fmi2::Category;
        match self {
            Status::Ok | Status::Pending => Category::Events,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        }
    }
}
