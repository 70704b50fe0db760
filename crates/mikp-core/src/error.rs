//! The one error type of `mikp-core`.

/// Everything that can go wrong in `mikp-core` when the caller's data is bad.
///
/// Numerical non-convergence is never an error: solvers report it in their result.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The robot description is invalid: `element` names the offending link or joint
    /// (for example `joint 'elbow'`), `reason` says what is wrong with it.
    #[error("invalid model: {element}: {reason}")]
    Model {
        /// The element at fault, as `link 'name'`, `joint 'name'` or `robot`.
        element: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The caller's [`Interrupt`](crate::problem::Interrupt) stopped a computation that has no
    /// partial result to return (a plan).
    #[error("interrupted")]
    Interrupted,
    /// The URDF text could not be parsed as XML (or is not UTF-8).
    #[error("cannot read URDF: {0}")]
    Urdf(String),
    /// A file could not be opened or read (missing, a directory, no permission): `path` is the
    /// file asked for, `source` the operating system's error.
    #[error("cannot read {}: {source}", .path.display())]
    Io {
        /// The file asked for.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A link name that the model does not have.
    #[error("unknown link '{name}'{}", suggestion_text(.suggestions))]
    UnknownLink {
        /// The name asked for.
        name: String,
        /// The closest link names of the model, best first (may be empty).
        suggestions: Vec<String>,
    },
    /// A joint name that the model does not have.
    #[error("unknown joint '{name}'{}", suggestion_text(.suggestions))]
    UnknownJoint {
        /// The name asked for.
        name: String,
        /// The closest joint names of the model, best first (may be empty).
        suggestions: Vec<String>,
    },
    /// An input has the wrong length or shape.
    #[error("{what}: expected {expected}, got {found}")]
    DimensionMismatch {
        /// Which input.
        what: String,
        /// The expected length or shape.
        expected: String,
        /// The length or shape that was given.
        found: String,
    },
    /// An input holds NaN or infinite values where finite ones are needed.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input.
        what: String,
        /// The first offending value.
        value: f64,
    },
    /// A 4x4 matrix that is not a rigid transform (orthonormal rotation, last row `0 0 0 1`).
    #[error("{what} is not a rigid transform: {reason}")]
    InvalidPose {
        /// Which input.
        what: String,
        /// Why it is not rigid.
        reason: String,
    },
    /// A buffer sized by the caller (a sample count, the rows of a batch) does not fit in
    /// memory: `what` names the argument, `bytes` is what it would need (see [`crate::buffer`]).
    #[error("{what} would need {bytes} bytes, more than can be allocated")]
    Allocation {
        /// The caller's argument that sized the buffer.
        what: String,
        /// The bytes the buffer would need.
        bytes: u128,
    },
    /// An argument out of its domain: `argument` names it, `reason` says what is wrong (the
    /// message reads "`argument` `reason`").
    #[error("{argument} {reason}")]
    BadArgument {
        /// The argument, as the caller named it (`tolerance`, `weight of target 'hand'`).
        argument: String,
        /// What is wrong with it, with the value given.
        reason: String,
    },
    /// A configuration that must lie within the joint limits does not (a plan's start, a
    /// library posture).
    #[error("{what}: joint '{joint}' = {value} is outside its limits [{lower}, {upper}]")]
    JointLimit {
        /// Which configuration (`q0`, `posture 'stand'`).
        what: String,
        /// The first joint outside its limits.
        joint: String,
        /// Its value.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// Stability (or anything built on the centre of mass) asked of a robot without mass.
    #[error("stability needs mass: the robot's total mass is zero")]
    NoMass,
    /// The contacts admit no static equilibrium under the friction model
    /// ([`crate::stability::equilibrium`]): the region of the centre of mass is empty.
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(crate::stability::EmptyRegion),
}

/// `Result` with [`Error`] as the default error type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

fn suggestion_text(suggestions: &[String]) -> String {
    if suggestions.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", suggestions.iter().map(|s| format!("'{s}'")).collect::<Vec<_>>().join(", "))
    }
}

impl Error {
    /// [`Error::BadArgument`] for `argument`.
    pub fn bad_argument(argument: &str, reason: impl Into<String>) -> Self {
        Error::BadArgument { argument: argument.into(), reason: reason.into() }
    }

    pub(crate) fn model(element: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Model { element: element.into(), reason: reason.into() }
    }
}

/// The names among `candidates` closest to `name` (edit distance, case-insensitive),
/// at most three, for "did you mean" messages.
pub(crate) fn close_matches<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Vec<String> {
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = candidates
        .map(|c| {
            let cl = c.to_lowercase();
            let d = if cl.contains(&lower) || lower.contains(&cl) { 0 } else { levenshtein(&lower, &cl) };
            (d, c)
        })
        .filter(|(d, c)| *d <= (c.len().max(name.len()) / 2).max(2))
        .collect();
    scored.sort();
    scored.into_iter().take(3).map(|(_, c)| c.to_string()).collect()
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_matches_ranks_typos_first() {
        let names = ["panda_link8", "panda_link7", "panda_hand", "base"];
        let m = close_matches("panda_lnk8", names.iter().copied());
        assert_eq!(m[0], "panda_link8");
        assert!(close_matches("zzzzzzzzzzzzzz", names.iter().copied()).is_empty());
    }
}
