//! The built-in offline provider, the embedded default: deterministic, no network, no
//! model. It answers every stage from the demonstration's data instead of images: PDDLGen
//! by inducing the domain and problem from the demonstration's action segments (`induce`),
//! the initial-state check by evaluating the geometric vocabulary on the first sample, the
//! plan-vs-task check against the demonstrated steps, and predicate evaluation on the
//! states at the matched demo and execution samples. Every reply is in the stages' contract,
//! so it runs through the same parser and lands in the record like a VLM's.
//!
//! Where the segments come from is what makes its numbers mean something:
//! - [`BuiltinProvider::recognizing`] (`builtin`, the default) finds them itself, from what a
//!   model could see: it executes candidate steps with the robot's action library in the
//!   demo's scene and matches their tool paths to the trajectory (`induce::recognize`). Its
//!   vocabulary knows the places only from the demo's trajectory (`induce::learn_places`),
//!   and judges executions by what it learned there.
//! - [`BuiltinProvider::oracle`] (`oracle`) is handed the demo's annotated segments, grading
//!   data the pipeline never sees, and says so in its label: an upper bound and a
//!   regression test, not a method to compare.

use demo::format::{PoseRecord, Source, StepSpan};
use demo::{Annotations, Demo};
use pddl::{GroundAtom, Literal};
use vlm::{BoxFuture, ToolSet};

use crate::checks::predicate_table::{self, When};
use crate::providers::{Context, Provider, ProviderError, Reply};
use crate::question::{FrameRef, Question};

/// The built-in provider's label.
pub const BUILTIN_LABEL: &str = "builtin (offline, no model: finds the demonstrated steps by executing candidate steps with the robot's action library and matching them to the trajectory, and learns the places from the trajectory, not from the scene's geometry)";

/// The oracle's label.
pub const ORACLE_LABEL: &str = "oracle (offline: reads the demo's annotated action segments, grading data no method sees; an upper bound, not a method)";

/// Answers from the demonstration's data and its action segments (recognised, or the
/// annotated ones for the oracle). It remembers what it computed (the segments, the states
/// of the demo and of the latest execution) so that evaluating every action's predicates
/// does not re-evaluate the vocabulary on whole trajectories.
#[derive(Debug)]
pub struct BuiltinProvider {
    segments: Segments,
    cache: std::sync::Mutex<StateCache>,
}

/// Where the action segments come from.
#[derive(Debug)]
enum Segments {
    /// The demonstration's annotated segments (grading data, given explicitly): the oracle.
    Annotated(std::sync::Arc<Annotations>),
    /// Recognised from the demonstration and the action library.
    Recognized,
}

#[derive(Debug, Default)]
struct StateCache {
    /// The recognised segments, keyed by the demo's trajectory.
    recognized: Option<(Key, Result<std::sync::Arc<Annotations>, String>)>,
    /// The places learned from the demo, keyed by its trajectory.
    places: Option<(Key, std::sync::Arc<induce::LearnedPlaces>)>,
    /// The demo's states, keyed by its trajectory.
    demo: Option<(Key, std::sync::Arc<Vec<induce::State>>)>,
    /// The latest execution's states, keyed by its samples.
    execution: Option<(Key, std::sync::Arc<Vec<induce::State>>)>,
}

impl BuiltinProvider {
    /// The built-in provider: it recognises the demonstrated steps itself.
    pub fn recognizing() -> BuiltinProvider {
        BuiltinProvider { segments: Segments::Recognized, cache: std::sync::Mutex::default() }
    }

    /// The oracle: learns from the demonstration's `annotations` (its annotated action
    /// segments, which the demo the pipeline hands it does not hold).
    pub fn oracle(annotations: Annotations) -> BuiltinProvider {
        BuiltinProvider {
            segments: Segments::Annotated(std::sync::Arc::new(annotations)),
            cache: std::sync::Mutex::default(),
        }
    }

    /// Whether it reads the annotations.
    pub fn is_oracle(&self) -> bool {
        matches!(self.segments, Segments::Annotated(_))
    }

    /// The action segments of `demo`: the annotated ones, or those recognised in `scene`.
    pub fn segments(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
    ) -> Result<std::sync::Arc<Annotations>, ProviderError> {
        if let Segments::Annotated(a) = &self.segments {
            return Ok(a.clone());
        }
        let identity = demo_identity(demo);
        if let Ok(mut c) = self.cache.lock()
            && let Some((k, r)) = &mut c.recognized
            && let Some(key) = same(k, identity, || trajectory_key(demo))
        {
            *k = key;
            return r.clone().map_err(ProviderError::Unsupported);
        }
        let key = Key { identity, digest: trajectory_key(demo) };
        let found = match scene {
            None => Err(induce::RecognizeError::NoScene.to_string()),
            Some(scene) => {
                induce::recognize(demo, scene).map_err(|e| e.to_string()).and_then(recognized)
            }
        };
        if let Ok(mut c) = self.cache.lock() {
            c.recognized = Some((key, found.clone()));
        }
        found.map_err(ProviderError::Unsupported)
    }

    /// Recognises the demo's steps into the cache (unless they are there, or this is the
    /// oracle), awaiting the host's turn between steps and stopping when the run is
    /// cancelled. A recognition that fails is cached as its error, which the question's
    /// answer reports.
    async fn recognize_pausing(&self, context: &Context<'_>) -> Result<(), ProviderError> {
        let (Segments::Recognized, Some(scene)) = (&self.segments, context.scene) else {
            return Ok(());
        };
        let demo = context.demo;
        let identity = demo_identity(demo);
        if let Ok(mut c) = self.cache.lock()
            && let Some((k, _)) = &mut c.recognized
            && let Some(key) = same(k, identity, || trajectory_key(demo))
        {
            *k = key;
            return Ok(());
        }
        let found = match induce::Recognizer::new(demo, scene) {
            Err(e) => Err(e.to_string()),
            Ok(mut r) => loop {
                match r.step() {
                    Ok(true) => {}
                    Ok(false) => break recognized(r.finish()),
                    Err(e) => break Err(e.to_string()),
                }
                context.pause.pause().await;
                if context.cancel.is_some_and(|c| c.is_cancelled()) {
                    return Err(ProviderError::Cancelled);
                }
            },
        };
        if let Ok(mut c) = self.cache.lock() {
            c.recognized = Some((Key { identity, digest: trajectory_key(demo) }, found));
        }
        Ok(())
    }

    /// What the built-in provider knows of the places: learned from the demo's trajectory and
    /// its recognised steps (`None` for the oracle, which reads the scene's geometry).
    fn learned_places(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
    ) -> Result<Option<std::sync::Arc<induce::LearnedPlaces>>, ProviderError> {
        if self.is_oracle() {
            return Ok(None);
        }
        let identity = demo_identity(demo);
        if let Ok(mut c) = self.cache.lock()
            && let Some((k, p)) = &mut c.places
            && let Some(key) = same(k, identity, || trajectory_key(demo))
        {
            *k = key;
            return Ok(Some(p.clone()));
        }
        let key = Key { identity, digest: trajectory_key(demo) };
        let segments = self.segments(demo, scene)?;
        let places =
            std::sync::Arc::new(induce::learn_places(demo, &segments).map_err(unsupported)?);
        if let Ok(mut c) = self.cache.lock() {
            c.places = Some((key, places.clone()));
        }
        Ok(Some(places))
    }

    /// Its draft of the demo's PDDL: induced from the segments, with the places learned
    /// from the demo (the oracle: with the scene's).
    pub fn draft(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
    ) -> Result<induce::Induced, ProviderError> {
        self.draft_hinted(demo, scene, &induce::Hints::default())
    }

    /// [`BuiltinProvider::draft`], told what feedback on the last draft said.
    fn draft_hinted(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
        hints: &induce::Hints,
    ) -> Result<induce::Induced, ProviderError> {
        let segments = self.segments(demo, scene)?;
        let learned = self.learned_places(demo, scene)?;
        induce::induce_hinted(demo, &segments, places_of(learned.as_deref(), scene), hints)
            .map_err(unsupported)
    }

    fn demo_states(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
    ) -> Result<std::sync::Arc<Vec<induce::State>>, ProviderError> {
        let identity = demo_identity(demo);
        if let Ok(mut c) = self.cache.lock()
            && let Some((k, s)) = &mut c.demo
            && let Some(key) = same(k, identity, || trajectory_key(demo))
        {
            *k = key;
            return Ok(s.clone());
        }
        let key = Key { identity, digest: trajectory_key(demo) };
        let segments = self.segments(demo, scene)?;
        let learned = self.learned_places(demo, scene)?;
        let places = places_of(learned.as_deref(), scene);
        let states =
            std::sync::Arc::new(induce::states_with(demo, &segments, places).map_err(unsupported)?);
        if let Ok(mut c) = self.cache.lock() {
            c.demo = Some((key, states.clone()));
        }
        Ok(states)
    }

    fn execution_states(
        &self,
        demo: &Demo,
        scene: &scene::SceneSpec,
        run: &sim::Execution,
    ) -> Result<std::sync::Arc<Vec<induce::State>>, ProviderError> {
        // Executions come and go within a run (each correction executes anew, possibly into
        // the memory of the last one), so they are always compared by digest.
        let key = Key { identity: (0, 0, 0), digest: execution_key(&run.samples) };
        if let Ok(c) = self.cache.lock()
            && let Some((k, s)) = &c.execution
            && *k == key
        {
            return Ok(s.clone());
        }
        let (exec_demo, exec_steps) = execution_as_demo(demo, scene, run);
        // The execution is judged by what the demo showed of the places.
        let learned = self.learned_places(demo, Some(scene))?;
        let places = places_of(learned.as_deref(), Some(scene));
        let states = std::sync::Arc::new(
            induce::states_with(&exec_demo, &exec_steps, places).map_err(unsupported)?,
        );
        if let Ok(mut c) = self.cache.lock() {
            c.execution = Some((key, states.clone()));
        }
        Ok(states)
    }
}

/// Each action of `domain` by name, its text with whitespace collapsed.
fn action_texts(domain: &str) -> std::collections::BTreeMap<String, String> {
    crate::mistakes::repair::parts(domain)
        .into_iter()
        .filter_map(|(part, span)| match part {
            crate::mistakes::repair::Part::Action(name) => {
                let text = domain.get(span)?.split_whitespace().collect::<Vec<_>>().join(" ");
                Some((name, text))
            }
            _ => None,
        })
        .collect()
}

/// What `feedback` tells the inducer: the action of a step the robot could not execute.
fn hints_from(feedback: &crate::checks::feedback::Feedback) -> induce::Hints {
    use crate::checks::feedback::Feedback;
    let mut hints = induce::Hints::default();
    if let Feedback::Execution { failure, .. } = feedback
        && let Ok(step) = GroundAtom::parse_lowercase(&failure.action)
    {
        hints.tolerant.push(step.name);
    }
    hints
}

/// The places the vocabulary knows: those learned from the demo, else the scene's (the
/// oracle's).
fn places_of<'a>(
    learned: Option<&'a induce::LearnedPlaces>,
    scene: Option<&'a scene::SceneSpec>,
) -> induce::Places<'a> {
    learned.map_or(induce::Places::from_scene(scene), induce::Places::Learned)
}

/// The segments of a recognition that found steps.
fn recognized(r: induce::Recognition) -> Result<std::sync::Arc<Annotations>, String> {
    if r.steps.is_empty() {
        return Err(format!(
            "the built-in provider recognised no step in the demonstration{}",
            r.notes.first().map(|n| format!(": {n}")).unwrap_or_default()
        ));
    }
    Ok(std::sync::Arc::new(r.segments()))
}

fn unsupported(e: induce::InduceError) -> ProviderError {
    ProviderError::Unsupported(format!("the built-in provider cannot answer: {e}"))
}

/// Where a demo's samples are in memory, how many there are, and the bits of the first and
/// last sample's time and tool position: the cache's fast path. A run asks about one demo,
/// held in place for the whole run; anything else is compared by its digest.
type Identity = (usize, usize, u64);

/// A cache key: the identity, and the digest computed once when the identity is new.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Key {
    identity: Identity,
    digest: u64,
}

/// Whether `cached` is the key of the samples at `identity` (`digest` computes theirs, only
/// when the identity differs).
fn same(cached: &Key, identity: Identity, digest: impl FnOnce() -> u64) -> Option<Key> {
    if cached.identity == identity {
        return Some(*cached);
    }
    let d = digest();
    (cached.digest == d).then_some(Key { identity, digest: d })
}

fn demo_identity(demo: &Demo) -> Identity {
    let mut h = scene::Fnv1a64::new();
    for p in [demo.trajectory.first(), demo.trajectory.last()].into_iter().flatten() {
        h.write_u64(p.t_s.to_bits());
        p.ee.xyz_m.iter().for_each(|x| h.write_u64(x.to_bits()));
    }
    (demo.trajectory.as_ptr() as usize, demo.trajectory.len(), h.finish())
}

/// A digest of an execution's samples (the numbers `sim::digest` covers), to key cached
/// states: asked for on every question about an execution, so a word at a time (FxHash's
/// rotate, xor and multiply) where `sim::digest`, the recordings' reference, goes a byte at
/// a time (a quarter of the work).
fn execution_key(samples: &[sim::Sample]) -> u64 {
    let mut h = samples.len() as u64;
    sim::each_number_bits(samples, |bits| {
        h = (h.rotate_left(5) ^ u64::from(bits)).wrapping_mul(FX);
    });
    h
}

/// FxHash's multiplier.
const FX: u64 = 0x517c_c1b7_2722_0a95;

/// A digest of a demo's trajectory (times, poses, gripper), to key cached states.
fn trajectory_key(demo: &Demo) -> u64 {
    let mut h = scene::Fnv1a64::new();
    let mut eat = |x: f64| h.write_u64(x.to_bits());
    eat(demo.trajectory.len() as f64);
    for p in &demo.trajectory {
        eat(p.t_s);
        p.ee.xyz_m.iter().chain(&p.ee.xyzw).for_each(|x| eat(*x));
        eat(p.gripper);
        for o in p.objects.values() {
            o.xyz_m.iter().for_each(|x| eat(*x));
        }
    }
    h.finish()
}

fn fence(domain: &str, problem: &str) -> String {
    format!("```pddl\n{domain}\n```\n\n```pddl\n{problem}\n```\n")
}

fn verdict(mismatches: &[String]) -> String {
    serde_json::json!({ "mismatches": mismatches }).to_string()
}

/// The literal `text` (`(name arg ...)`, or `(not (name ...))`) if it is one and uses the
/// geometric vocabulary.
fn geometric(text: &str) -> Option<Literal> {
    Literal::parse(text).ok().filter(|l| is_geometric(&l.atom))
}

/// Whether `atom`'s predicate is one of the geometric vocabulary's (in any case).
fn is_geometric(atom: &GroundAtom) -> bool {
    induce::Predicate::ALL.iter().any(|p| p.name().eq_ignore_ascii_case(&atom.name))
}

/// The execution's trajectory as a demo (same metadata) and, alongside, the execution's steps
/// as its annotated segments, so that the vocabulary is evaluated the same way on both.
pub fn execution_as_demo(
    demo: &Demo,
    scene: &scene::SceneSpec,
    run: &sim::Execution,
) -> (Demo, Annotations) {
    let doors = demo::door_names(scene);
    let mut pose = PoseRecord::from_pose7;
    let trajectory = run
        .samples
        .iter()
        .map(|s| demo::trajectory_point(scene, &doors, f64::from(s.t_s), s, &mut pose))
        .collect();
    let mut meta = demo.meta.clone();
    meta.keyframes.clear();
    meta.source = Source { kind: "execution".into(), ..Source::default() };
    let steps =
        run.steps.iter().map(|s| StepSpan { step: s.step.clone(), start: s.start, end: s.end });
    (Demo { meta, trajectory, frames: Vec::new() }, Annotations { steps: steps.collect() })
}

/// Why the built-in provider leaves an atom of a predicate table not judged.
pub const NOT_GEOMETRIC: &str = "not a predicate of the built-in provider's geometric vocabulary: it judges only what the trajectories show";

/// Why the built-in provider does not answer the chain-of-thought baseline.
pub const COT_DECLINED: &str = "the chain-of-thought baseline is a language model reasoning over the task before it plans; the built-in provider has no model to reason with (n/a offline): run it with a model provider";

/// Why the built-in provider does not answer NL2PLAN's questions.
pub const NL2PLAN_DECLINED: &str = "NL2PLAN is a text-only baseline, and the built-in provider answers from the demonstration's data, which NL2PLAN must not see (it has no language model to read the text with): run NL2PLAN with a model provider";

fn sample_of(f: &FrameRef) -> usize {
    match *f {
        FrameRef::Demo { sample, .. } | FrameRef::Execution { sample } => sample,
    }
}

impl BuiltinProvider {
    fn answer(&self, question: &Question, context: &Context<'_>) -> Result<String, ProviderError> {
        match question {
            Question::Generate { .. } => {
                let induced = self.draft(context.demo, context.scene)?;
                Ok(fence(&induced.domain, &induced.problem))
            }
            Question::Correct { feedback, domain, .. } => {
                // A correction re-derives the draft from the data; a step the robot could not
                // execute has its action learned again, tolerating one odd observation, and
                // an action an earlier correction learned so stays so.
                let (demo, scene) = (context.demo, context.scene);
                let mut hints = hints_from(feedback);
                let strict = self.draft(demo, scene)?;
                let names: Vec<String> = strict.actions.iter().map(|a| a.name.clone()).collect();
                let (before, current) = (action_texts(&strict.domain), action_texts(domain));
                // Only a domain that differs from the draft can hold an earlier correction.
                let tolerant = if current == before {
                    before.clone()
                } else {
                    let all = induce::Hints { tolerant: names.clone() };
                    action_texts(&self.draft_hinted(demo, scene, &all)?.domain)
                };
                for n in names {
                    let earlier = current.get(&n).is_some_and(|c| tolerant.get(&n) == Some(c))
                        && tolerant.get(&n) != before.get(&n);
                    if earlier && !hints.tolerant.contains(&n) {
                        hints.tolerant.push(n);
                    }
                }
                let induced = if hints.tolerant.is_empty() {
                    strict
                } else {
                    self.draft_hinted(demo, scene, &hints)?
                };
                Ok(fence(&induced.domain, &induced.problem))
            }
            Question::InitialState { problem, .. } => {
                let states = self.demo_states(context.demo, context.scene)?;
                let Some(first) = states.first() else { return Ok(verdict(&[])) };
                Ok(verdict(&initial_state_mismatches(problem, first)))
            }
            Question::PlanSemantics { plan, .. } => {
                let segments = self.segments(context.demo, context.scene)?;
                Ok(verdict(&plan_mismatches(plan, &segments)))
            }
            Question::DirectPlan { chain_of_thought: true, .. } if !self.is_oracle() => {
                Err(ProviderError::Unsupported(COT_DECLINED.into()))
            }
            Question::DirectPlan { chain_of_thought, .. } => {
                // The demonstrated steps, in order.
                let segments = self.segments(context.demo, context.scene)?;
                let steps = &segments.steps;
                if steps.is_empty() {
                    return Err(ProviderError::Unsupported(
                        "the built-in provider found no demonstrated step to name".into(),
                    ));
                }
                let plan: Vec<String> = steps.iter().map(|s| step_text(&s.step)).collect();
                let why = if *chain_of_thought {
                    format!("The demonstration's {} annotated segments, in order:\n", plan.len())
                } else {
                    String::new()
                };
                Ok(format!("{why}```plan\n{}\n```\n", plan.join("\n")))
            }
            Question::Nl2Plan { .. } => Err(ProviderError::Unsupported(NL2PLAN_DECLINED.into())),
            Question::EvaluatePredicates { preconditions, effects, demo, execution, .. } => {
                let (Some(run), Some(scene)) = (context.execution, context.scene) else {
                    return Err(ProviderError::Unsupported("the built-in provider needs the execution and the scene to evaluate predicates".into()));
                };
                let demo_states = self.demo_states(context.demo, context.scene)?;
                let exec_states = self.execution_states(context.demo, scene, run)?;
                let value = |states: &[induce::State], f: &FrameRef, atom: &GroundAtom| {
                    states.get(sample_of(f)).map(|s| s.holds_atom(atom))
                };
                // One row per asked atom: the geometric ones evaluated on both trajectories,
                // the others (memory, or unknown to the vocabulary) left not judged.
                let mut rows = predicate_table::blank(preconditions, effects);
                for row in &mut rows {
                    let Some(atom) = geometric(&row.atom).map(|l| l.atom) else {
                        row.reason = NOT_GEOMETRIC.into();
                        continue;
                    };
                    let k = usize::from(row.when == When::After);
                    row.demo = value(&demo_states, &demo[k], &atom);
                    row.execution = value(&exec_states, &execution[k], &atom);
                }
                Ok(predicate_table::table_reply(&rows))
            }
        }
    }
}

/// Geometric `:init` atoms of `problem` that are false at the first sample, and geometric
/// atoms true there (over the problem's objects) that `:init` leaves out.
fn initial_state_mismatches(problem: &str, first: &induce::State) -> Vec<String> {
    let stated = init_atoms(problem);
    let mut out = Vec::new();
    for a in &stated {
        if is_geometric(a) && !first.holds_atom(a) {
            out.push(format!("{a} is stated in :init but does not hold in the first frame"));
        }
    }
    let objects = problem_objects(problem);
    for a in &first.atoms {
        let text = a.to_string();
        let known = a.args.iter().all(|x| objects.iter().any(|o| o.eq_ignore_ascii_case(x)));
        if known && !stated.iter().any(|s| s.to_string().eq_ignore_ascii_case(&text)) {
            out.push(format!("{text} holds in the first frame but is missing from :init"));
        }
    }
    out
}

/// A demonstrated or planned step as plans write it: `(action arg ...)`, lowercase. Text
/// that is not a step is kept as written, lowercased, its whitespace collapsed.
fn step_text(text: &str) -> String {
    match GroundAtom::parse_lowercase(text) {
        Ok(step) => step.to_string(),
        Err(_) => text.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase(),
    }
}

/// The ground atoms of a problem's `:init`, lowercased.
fn init_atoms(problem: &str) -> Vec<GroundAtom> {
    let a = pddl::parse_problem(problem);
    a.value
        .init_atoms()
        .map(|atom| GroundAtom {
            name: atom.pred.to_string().to_ascii_lowercase(),
            args: atom.args.iter().map(|t| t.to_string().to_ascii_lowercase()).collect(),
        })
        .collect()
}

/// The problem's objects (and the domain constants it may use are not known here).
fn problem_objects(problem: &str) -> Vec<String> {
    let a = pddl::parse_problem(problem);
    a.value.objects.iter().map(|o| o.name.to_string()).collect()
}

/// Demonstrated steps (the annotated segments) the plan leaves out (compared as multisets of
/// grounded steps; the order may differ where the task allows it).
fn plan_mismatches(plan: &[String], annotations: &Annotations) -> Vec<String> {
    let mut remaining: Vec<String> = plan.iter().map(|s| step_text(s)).collect();
    let mut out = Vec::new();
    for s in &annotations.steps {
        let step = step_text(&s.step);
        match remaining.iter().position(|p| *p == step) {
            Some(k) => {
                remaining.remove(k);
            }
            None => out.push(format!("the demonstration does {step}, which the plan never does")),
        }
    }
    out
}

impl Provider for BuiltinProvider {
    fn label(&self) -> String {
        match self.segments {
            Segments::Annotated(_) => ORACLE_LABEL.into(),
            Segments::Recognized => BUILTIN_LABEL.into(),
        }
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        _tools: &'a mut dyn ToolSet,
        context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        Box::pin(async move {
            if !matches!(question, Question::Nl2Plan { .. }) {
                self.recognize_pausing(&context).await?;
            }
            self.answer(question, &context).map(|text| Reply { text, ..Reply::default() })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks::feedback::Feedback;

    #[test]
    fn a_step_the_robot_could_not_execute_makes_its_action_tolerant_and_nothing_else_does() {
        let failure = sim::Failure {
            step: 33,
            action: "(grasp butter)".into(),
            reason: sim::Refusal::NotAtObject { object: "butter".into() },
        };
        let feedback = Feedback::Execution { failure, plan: vec!["(grasp butter)".into()] };
        assert_eq!(hints_from(&feedback).tolerant, ["grasp"]);
        let other = Feedback::PlannerFailed { reason: "no plan".into() };
        assert_eq!(hints_from(&other), induce::Hints::default());
    }
}
