//! Why a trajectory match could not be computed.

use std::fmt;

use crate::matching::{MAX_ABS_VALUE, MAX_WEIGHT};

/// Which input trajectory a sample index refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sequence {
    /// The demonstration, searched for the best-matching segment.
    Demo,
    /// The query, matched as a whole.
    Query,
}

impl fmt::Display for Sequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Sequence::Demo => "demo",
            Sequence::Query => "query",
        })
    }
}

/// An input [`subsequence_dtw`](crate::subsequence_dtw) rejects. Samples are checked in
/// order (the whole demonstration, then the query) and the first bad one is reported.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DtwError {
    /// The demonstration has no samples, so there is nothing to search.
    #[error("the demonstration trajectory is empty")]
    EmptyDemo,
    /// The query has no samples, so there is nothing to match.
    #[error("the query trajectory is empty")]
    EmptyQuery,
    /// A sample holds NaN or an infinity in its position, rotation or gripper value.
    #[error("{sequence} sample {index} has a non-finite value")]
    NonFinite {
        /// The trajectory holding the sample.
        sequence: Sequence,
        /// The sample's index in that trajectory.
        index: usize,
    },
    /// A sample holds a value larger in magnitude than [`MAX_ABS_VALUE`], which could make
    /// costs overflow.
    #[error("{sequence} sample {index} has a value beyond ±{MAX_ABS_VALUE:e}")]
    OutOfRange {
        /// The trajectory holding the sample.
        sequence: Sequence,
        /// The sample's index in that trajectory.
        index: usize,
    },
    /// A sample's rotation quaternion has (almost) zero length and names no orientation.
    #[error("{sequence} sample {index} has a zero-length rotation quaternion")]
    ZeroRotation {
        /// The trajectory holding the sample.
        sequence: Sequence,
        /// The sample's index in that trajectory.
        index: usize,
    },
    /// A weight is negative, not finite, or larger than [`MAX_WEIGHT`].
    #[error("weights must be finite, non-negative and at most {MAX_WEIGHT:e}")]
    InvalidWeights,
    /// The demonstration has more samples than 32-bit indices can name.
    #[error("the demonstration has {len} samples; at most 4294967295 are supported")]
    DemoTooLong {
        /// The demonstration's length.
        len: usize,
    },
}
