//! Stage 2, per-action cross-validation: each executed step's demo segment by subsequence
//! DTW (equation 1), and the question that asks for its preconditions and effects to be
//! evaluated on the demo keyframes v_a, v_b and on the execution before and after it.

use demo::{Demo, Segment};

use crate::checks::symbolic::Symbolic;
use crate::question::{FrameRef, Question, TaskText};

/// The largest DTW cost per sample (metres-equivalent) of a match that counts: above it no
/// demonstrated motion resembles the executed step (not even its second half: a step the
/// demonstration never does), and the step is not cross-validated.
pub const MAX_MATCH_COST: f64 = demo::align::MAX_MATCH_COST;

/// The demo frame at or before `sample` (`before`), or at or after it.
pub fn demo_frame(demo: &Demo, sample: usize, before: bool) -> Option<FrameRef> {
    let pick = if before {
        demo.frames.iter().rev().find(|f| f.sample <= sample).or(demo.frames.first())
    } else {
        demo.frames.iter().find(|f| f.sample >= sample).or(demo.frames.last())
    };
    pick.map(|f| FrameRef::Demo { index: f.index, sample: f.sample })
}

/// Why the executed steps cannot be matched to the demonstration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SegmentError {
    /// DTW alignment failed.
    #[error(transparent)]
    Align(#[from] demo::AlignError),
    /// The demo has no frames to show a segment's boundaries.
    #[error("the demo has no frames")]
    NoFrames,
    /// The execution and the plan disagree on the number of steps.
    #[error("{segments} executed steps were matched, but the plan has {steps}")]
    StepCount {
        /// Segments found (one per executed step).
        segments: usize,
        /// Steps of the plan's symbolic trajectory.
        steps: usize,
    },
}

/// The predicate questions of the executed steps, with their demo `segments`
/// ([`demo::Aligner`]'s, in step order).
pub fn questions(
    task: &TaskText,
    demo: &Demo,
    segments: Vec<Segment>,
    symbolic: &Symbolic,
) -> Result<Vec<(Segment, Question)>, SegmentError> {
    if segments.len() != symbolic.steps.len() {
        return Err(SegmentError::StepCount {
            segments: segments.len(),
            steps: symbolic.steps.len(),
        });
    }
    segments
        .into_iter()
        .zip(&symbolic.steps)
        .enumerate()
        .map(|(k, (seg, sym))| {
            let a = demo_frame(demo, seg.demo[0], true).ok_or(SegmentError::NoFrames)?;
            let b = demo_frame(demo, seg.demo[1], false).ok_or(SegmentError::NoFrames)?;
            let question = Question::EvaluatePredicates {
                task: task.clone(),
                step: k + 1,
                action: sym.step.clone(),
                preconditions: sym.preconditions.clone(),
                effects: sym.effects.clone(),
                demo: [a, b],
                execution: [
                    FrameRef::Execution { sample: seg.execution[0] },
                    FrameRef::Execution { sample: seg.execution[1] },
                ],
            };
            Ok((seg, question))
        })
        .collect()
}
