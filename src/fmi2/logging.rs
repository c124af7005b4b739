//! Log categories and the sink a message goes to. The C logger callback is one implementation
//! of [`LogSink`] (in `abi`); tests use plain Rust closures.
#![forbid(unsafe_code)]

use crate::fmi2::Status;

/// The log categories every model offers (`<LogCategories>` in the model description).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
}

impl Category {
    /// Every category, in the order of `<LogCategories>`.
    pub const ALL: [Category; 6] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::All,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::All => "logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "Life-cycle and step events (instantiation, mode changes, resets, state restores)"
            }
            Category::StatusWarning => "Messages of calls that returned fmi2Warning",
            Category::StatusDiscard => {
                "Messages of calls that returned fmi2Discard (refused values, failed steps)"
            }
            Category::StatusError => "Messages of calls that returned fmi2Error",
            Category::StatusFatal => "Messages of calls that returned fmi2Fatal",
            Category::All => "All of the categories above",
        }
    }

    pub fn from_name(name: &[u8]) -> Option<Category> {
        Category::ALL
            .into_iter()
            .find(|c| c.name().as_bytes() == name)
    }
}

/// Which categories are switched on. `logStatusError` and `logStatusFatal` messages are always
/// delivered, so that an importer learns why a call failed even with debug logging off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogFilter {
    enabled: [bool; 6],
}

impl LogFilter {
    pub fn new(logging_on: bool) -> Self {
        LogFilter {
            enabled: [logging_on; 6],
        }
    }

    pub fn set(&mut self, category: Category, on: bool) {
        self.enabled[category as usize] = on;
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = [on; 6];
    }

    /// Whether a message of `status` in `category` passes.
    pub fn passes(&self, status: Status, category: Category) -> bool {
        matches!(status, Status::Error | Status::Fatal)
            || self.enabled[Category::All as usize]
            || self.enabled[category as usize]
    }
}

/// Where log messages go. `message` is plain text; the sink is responsible for making it safe
/// for a printf-style logger.
pub trait LogSink: Send {
    fn log(&self, status: Status, category: Category, message: &str);
}

/// Turns a message into text a printf-style logger prints verbatim: every `%` doubled.
pub fn escape_percent(message: &str, out: &mut Vec<u8>) {
    out.clear();
    for &b in message.as_bytes() {
        if b == b'%' {
            out.push(b'%');
        }
        if b != 0 {
            out.push(b);
        }
    }
    out.push(0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_is_doubled_and_nul_terminated() {
        let mut out = Vec::new();
        escape_percent("50% of %s", &mut out);
        assert_eq!(out, b"50%% of %%s\0");
    }

    #[test]
    fn errors_pass_even_when_logging_is_off() {
        let f = LogFilter::new(false);
        assert!(f.passes(Status::Error, Category::StatusError));
        assert!(f.passes(Status::Fatal, Category::StatusFatal));
        assert!(!f.passes(Status::Warning, Category::StatusWarning));
        assert!(!f.passes(Status::Ok, Category::Events));
    }

    #[test]
    fn log_all_opens_every_category() {
        let mut f = LogFilter::new(false);
        f.set(Category::All, true);
        assert!(f.passes(Status::Ok, Category::Events));
        assert!(f.passes(Status::Discard, Category::StatusDiscard));
    }

    #[test]
    fn category_names_round_trip() {
        for c in Category::ALL {
            assert_eq!(Category::from_name(c.name().as_bytes()), Some(c));
        }
        assert_eq!(Category::from_name(b"logNothing"), None);
    }
}
