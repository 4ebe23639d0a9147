//! The three answers a behavior can give to a tick.

use std::fmt;

/// What a node reports after one tick (one SID cycle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// Done, and it worked.
    Success,
    /// Done, and it did not work.
    Failure,
    /// Not done yet: tick again next cycle.
    Running,
}

impl Status {
    /// The lower-case word used in YAML and JSON (`success`, `failure`, `running`).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Running => "running",
        }
    }

    /// Parse the lower-case word; `None` for anything else.
    pub fn parse(word: &str) -> Option<Status> {
        match word {
            "success" => Some(Status::Success),
            "failure" => Some(Status::Failure),
            "running" => Some(Status::Running),
            _ => None,
        }
    }

    /// `true` for success and failure.
    pub fn is_done(self) -> bool {
        self != Status::Running
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_words_round_trip() {
        for s in [Status::Success, Status::Failure, Status::Running] {
            assert_eq!(Status::parse(s.as_str()), Some(s));
        }
        assert_eq!(Status::parse("Success"), None);
    }
}
