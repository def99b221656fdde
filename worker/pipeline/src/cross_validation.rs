//! Stage 2, per-action cross-validation: each executed step's demo segment by subsequence
//! DTW (equation 1), and the question that asks for its preconditions and effects to be
//! evaluated on the demo keyframes v_a, v_b and on the execution before and after it.

use demo::{Demo, Segment};
use sim::Execution;
use sim::scene::SceneSpec;

use crate::question::{FrameRef, Question, TaskText};
use crate::symbolic::Symbolic;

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

/// The segments and predicate questions of every executed step.
pub fn questions(
    task: &TaskText,
    demo: &Demo,
    scene: &SceneSpec,
    execution: &Execution,
    symbolic: &Symbolic,
) -> Result<Vec<(Segment, Question)>, demo::AlignError> {
    let segments = demo::align(demo, scene, execution, &dtw::Weights::default())?;
    Ok(segments
        .into_iter()
        .zip(&symbolic.steps)
        .enumerate()
        .filter_map(|(k, (seg, sym))| {
            let (a, b) =
                (demo_frame(demo, seg.demo[0], true)?, demo_frame(demo, seg.demo[1], false)?);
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
            Some((seg, question))
        })
        .collect())
}
