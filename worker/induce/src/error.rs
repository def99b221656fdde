//! Why PDDL could not be induced from a demonstration.

/// Why the inducer cannot work on a demonstration.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum InduceError {
    /// The demonstration carries no action-segment annotations.
    #[error(
        "the demonstration has no action-segment annotations (`source.steps` in demo.json): \
         the built-in offline provider learns each action from its annotated segments, so \
         annotate the demo's steps (`(action arg ...)` with their sample ranges) or use a VLM provider"
    )]
    NoAnnotations,
    /// The trajectory has no samples.
    #[error("the demonstration's trajectory is empty")]
    EmptyTrajectory,
    /// An annotated step is not `(action arg ...)`.
    #[error("annotated step {step} (`{text}`) is not `(action arg ...)`")]
    BadStep {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        text: String,
    },
    /// A name cannot be written in PDDL.
    #[error(
        "annotated step {step}: `{name}` is not a PDDL name (a letter, then letters, digits, `_` or `-`)"
    )]
    BadName {
        /// The step, from 1.
        step: usize,
        /// The name.
        name: String,
    },
    /// An annotated step's sample range does not fit the trajectory.
    #[error(
        "annotated step {step} (`{text}`) covers samples {start}..={end}, but the trajectory has {len} samples"
    )]
    BadRange {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        text: String,
        /// Its first sample.
        start: usize,
        /// Its last sample.
        end: usize,
        /// The trajectory's length.
        len: usize,
    },
    /// The same action is annotated with different numbers of arguments.
    #[error(
        "action `{action}` is annotated with {first} argument(s) and, at step {step}, with {other}"
    )]
    InconsistentArity {
        /// The action.
        action: String,
        /// Its first arity.
        first: usize,
        /// The step with the other arity, from 1.
        step: usize,
        /// The other arity.
        other: usize,
    },
    /// The demonstration names more objects and places than the inducer indexes.
    #[error("the demonstration names more than {limit} distinct objects and places")]
    TooManyObjects {
        /// The most this inducer handles.
        limit: usize,
    },
}
