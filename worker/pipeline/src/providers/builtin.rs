//! The built-in offline provider, the embedded default: deterministic, no network, no
//! model. It answers every stage from the demonstration's data instead of images: PDDLGen
//! by inducing the domain and problem from the annotated segments (`induce`), the
//! initial-state check by evaluating the geometric vocabulary on the first sample, the
//! plan-vs-task check against the demonstrated steps, and predicate evaluation on the
//! states at the matched demo and execution samples. Every reply is in the stages' contract,
//! so it runs through the same parser and lands in the record like a VLM's.
//!
//! The annotated segments are grading data, not part of the [`Demo`] the pipeline hands its
//! providers: this provider is given them explicitly ([`BuiltinProvider::new`]).

use demo::format::{PoseRecord, Source, StepSpan};
use demo::{Annotations, Demo};
use pddl::{GroundAtom, Literal};
use vlm::{BoxFuture, ToolSet};

use crate::providers::{Context, Provider, ProviderError, Reply};
use crate::question::{FrameRef, Question};

/// The built-in provider's label.
pub const BUILTIN_LABEL: &str =
    "builtin (offline: answers from the demonstration's data, no model)";

/// Answers from the demonstration's data and its annotated segments. It remembers the states
/// it computed (of the demo, and of the latest execution) so that evaluating every action's
/// predicates does not re-evaluate the vocabulary on whole trajectories.
#[derive(Debug)]
pub struct BuiltinProvider {
    /// The demonstration's annotated segments (grading data, given explicitly).
    annotations: Annotations,
    cache: std::sync::Mutex<StateCache>,
}

#[derive(Debug, Default)]
struct StateCache {
    /// The demo's states, keyed by its trajectory's digest.
    demo: Option<(u64, std::sync::Arc<Vec<induce::State>>)>,
    /// The latest execution's states, keyed by its samples' digest.
    execution: Option<(u64, std::sync::Arc<Vec<induce::State>>)>,
}

impl BuiltinProvider {
    /// A provider that learns from the demonstration's `annotations` (its annotated action
    /// segments, which the demo the pipeline hands it does not hold), with nothing cached.
    pub fn new(annotations: Annotations) -> BuiltinProvider {
        BuiltinProvider { annotations, cache: std::sync::Mutex::default() }
    }

    fn demo_states(
        &self,
        demo: &Demo,
        scene: Option<&scene::SceneSpec>,
    ) -> Result<std::sync::Arc<Vec<induce::State>>, induce::InduceError> {
        let key = trajectory_key(demo);
        if let Ok(c) = self.cache.lock()
            && let Some((k, s)) = &c.demo
            && *k == key
        {
            return Ok(s.clone());
        }
        let states = std::sync::Arc::new(induce::states(demo, &self.annotations, scene)?);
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
    ) -> Result<std::sync::Arc<Vec<induce::State>>, induce::InduceError> {
        let key = sim::digest(&run.samples);
        if let Ok(c) = self.cache.lock()
            && let Some((k, s)) = &c.execution
            && *k == key
        {
            return Ok(s.clone());
        }
        let (exec_demo, exec_steps) = execution_as_demo(demo, scene, run);
        let states = std::sync::Arc::new(induce::states(&exec_demo, &exec_steps, Some(scene))?);
        if let Ok(mut c) = self.cache.lock() {
            c.execution = Some((key, states.clone()));
        }
        Ok(states)
    }
}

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

/// Why the built-in provider does not answer NL2PLAN's questions.
pub const NL2PLAN_DECLINED: &str = "NL2PLAN is a text-only baseline, and the built-in provider answers from the demonstration's data, which NL2PLAN must not see (it has no language model to read the text with): run NL2PLAN with a model provider";

fn sample_of(f: &FrameRef) -> usize {
    match *f {
        FrameRef::Demo { sample, .. } | FrameRef::Execution { sample } => sample,
    }
}

impl BuiltinProvider {
    fn answer(&self, question: &Question, context: &Context<'_>) -> Result<String, ProviderError> {
        let unsupported = |e: induce::InduceError| {
            ProviderError::Unsupported(format!("the built-in provider cannot answer: {e}"))
        };
        match question {
            Question::Generate { .. } | Question::Correct { .. } => {
                // Its draft is its best answer; a correction re-derives it from the data.
                let induced = induce::induce(context.demo, &self.annotations, context.scene)
                    .map_err(unsupported)?;
                Ok(fence(&induced.domain, &induced.problem))
            }
            Question::InitialState { problem, .. } => {
                let states = self.demo_states(context.demo, context.scene).map_err(unsupported)?;
                let Some(first) = states.first() else { return Ok(verdict(&[])) };
                Ok(verdict(&initial_state_mismatches(problem, first)))
            }
            Question::PlanSemantics { plan, .. } => {
                Ok(verdict(&plan_mismatches(plan, &self.annotations)))
            }
            Question::DirectPlan { chain_of_thought, .. } => {
                // What the demonstration's annotated segments show, in order.
                let steps = &self.annotations.steps;
                if steps.is_empty() {
                    return Err(ProviderError::Unsupported("the built-in provider needs the demo's annotated action segments to name its steps".into()));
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
                let demo_states =
                    self.demo_states(context.demo, context.scene).map_err(unsupported)?;
                let exec_states =
                    self.execution_states(context.demo, scene, run).map_err(unsupported)?;
                let value = |states: &[induce::State], f: &FrameRef, atom: &GroundAtom| {
                    states.get(sample_of(f)).map(|s| s.holds_atom(atom))
                };
                let mut mismatches = Vec::new();
                for (atoms, when, k) in [(preconditions, "before", 0), (effects, "after", 1)] {
                    for atom in atoms {
                        let Some(literal) = geometric(atom) else { continue };
                        let (d, e) = (
                            value(&demo_states, &demo[k], &literal.atom),
                            value(&exec_states, &execution[k], &literal.atom),
                        );
                        if let (Some(d), Some(e)) = (d, e)
                            && d != e
                        {
                            let negated = !literal.positive;
                            mismatches.push(format!(
                                "{literal} {when}: {} in the execution, {} in the demonstration",
                                e != negated,
                                d != negated
                            ));
                        }
                    }
                }
                Ok(verdict(&mismatches))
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
        BUILTIN_LABEL.into()
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        _tools: &'a mut dyn ToolSet,
        context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        let result = self.answer(question, &context).map(|text| Reply { text, ..Reply::default() });
        Box::pin(async move { result })
    }
}
