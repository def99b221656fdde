//! Subsequence dynamic time warping over end-effector trajectories; no I/O.
//!
//! PDDL-ART localises each executed action in the demonstration (equation (1) of the paper):
//! both the demonstration and the execution are expressed relative to the initial pose of the
//! action's object ([`relative_to`]), and the execution trajectory, matched whole, is searched
//! for in the demonstration with open begin and end ([`subsequence_dtw`]). The matched
//! interval's boundaries are the keyframes.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads, so the crate runs the
//! same natively and in a browser's Web Worker.
//!
//! ```
//! use dtw::{Weights, subsequence_dtw};
//! use test_support::synthetic_workload;
//!
//! let (demo, query) = synthetic_workload(2_000, 100, 7);
//! let m = subsequence_dtw(&demo, &query, &Weights::default()).unwrap();
//! assert!(m.start <= m.end && m.end < demo.len());
//! assert_eq!(m.path.first(), Some(&(m.start, 0)));
//! assert_eq!(m.path.last(), Some(&(m.end, query.len() - 1)));
//! ```

pub mod error;
pub mod matching;
pub mod sample;

pub use error::{DtwError, Sequence};
pub use matching::{Match, Weights, subsequence_dtw};
pub use sample::{Sample, relative_to, transform_sample};
