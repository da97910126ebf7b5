//! Errors of trajectory construction: bad key points or a bad trajectory file.

/// What is wrong with the input; every message says what to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// Fewer than two key points.
    #[error("{got} key point(s): interpolation needs at least two")]
    TooFewPoints {
        /// How many were given.
        got: usize,
    },
    /// Key times that do not strictly increase.
    #[error(
        "key time {index} ({time}) is not after the previous one ({previous}): times must strictly increase"
    )]
    TimesNotIncreasing {
        /// Index of the offending key point (0-based).
        index: usize,
        /// Its time.
        time: f64,
        /// The previous key point's time.
        previous: f64,
    },
    /// A NaN or infinite value.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which value, for example "key point 3, joint 2".
        what: String,
    },
    /// Vectors of different lengths where they must match.
    #[error("{what}: {got} values where {expected} are needed")]
    WrongLength {
        /// Which vector.
        what: String,
        /// Its length.
        got: usize,
        /// The length needed.
        expected: usize,
    },
    /// End conditions the method cannot meet.
    #[error("{0}")]
    Unsupported(String),
    /// A trajectory file that is not valid.
    #[error("invalid trajectory: {0}")]
    Invalid(String),
}
