//! Recognition: the demonstrated steps found from what a model could see, without the
//! demo's annotations. The demonstration's scene is rebuilt in the simulator with the objects
//! where the first sample shows them, and the robot's action library Λ is asked, state by
//! state, which steps it can carry out there (`(action arg ...)` over the task's action names
//! and the names Λ takes). Each candidate's tool path is previewed (kinematically, exactly
//! what executing it would record) and searched for in the demonstration from where the
//! previous step ended, by subsequence DTW. The best-matching candidate is taken, executed,
//! and the search goes on from the end of its match, until the rest of the demonstration is
//! still.
//!
//! What it reads: the trajectory (end effector, gripper, tracked object poses), the task's
//! action names, the scene's name (to rebuild it) and Λ's answers. Not the annotations, not
//! the grading.

use demo::align::demo_sample;
use demo::format::StepSpan;
use demo::scene_as_demonstrated;
use demo::{Annotations, Demo};
use dtw::{Sample, Weights, subsequence_dtw};
use scene::SceneSpec;
use sim::execute::Exact;
use sim::math::Pose;
use sim::refine::ACTIONS;
use sim::{Step, Stepper, World};

/// The largest DTW cost per sample (metres-equivalent) of a recognised step: above it no
/// candidate resembles what the demonstration does next.
pub const MAX_STEP_COST: f64 = 0.08;

/// The rest of the demonstration counts as still when the tool stays within this cost
/// (metres-equivalent) of where it is.
const STILL_COST: f32 = 0.02;

/// What each step adds to the cost it accounts for (metres-equivalent, summed over samples):
/// the price of explaining the demonstration with one more step, so that a motion is not
/// cut into several steps that each fit a little better (a detour read as a move to
/// something else).
pub const STEP_PENALTY: f64 = 0.6;

/// At most this many steps are recognised (a bound for any input).
pub const MAX_STEPS: usize = 400;

/// One recognised step.
#[derive(Clone, Debug, PartialEq)]
pub struct Recognized {
    /// The step, `(action arg ...)`.
    pub step: String,
    /// The demonstration's samples it matched, `[first, last]`.
    pub demo: [usize; 2],
    /// Its DTW cost per sample (with the demonstration skipped before it, held still).
    pub cost_per_sample: f64,
    /// The best other candidate and its cost, when there was one.
    pub runner_up: Option<(String, f64)>,
}

/// What recognition found.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Recognition {
    /// The steps, in order, with their segments.
    pub steps: Vec<Recognized>,
    /// What it could not explain, in words (empty when the whole demonstration was).
    pub notes: Vec<String>,
}

impl Recognition {
    /// The recognised steps as action segments, the form the learner reads.
    pub fn segments(&self) -> Annotations {
        let steps = self
            .steps
            .iter()
            .map(|r| StepSpan { step: r.step.clone(), start: r.demo[0], end: r.demo[1] })
            .collect();
        Annotations { steps }
    }

    /// The recognised steps, `(action arg ...)`, in order.
    pub fn plan(&self) -> Vec<String> {
        self.steps.iter().map(|r| r.step.clone()).collect()
    }
}

/// Why recognition cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RecognizeError {
    /// The demonstration's trajectory is empty.
    #[error("the demonstration's trajectory is empty")]
    EmptyTrajectory,
    /// The demonstration names no built-in scene, so Λ cannot execute candidate steps.
    #[error(
        "the demonstration names no built-in scene (`task.scene` in demo.json), so the robot's \
         action library cannot execute candidate steps to recognise the demonstrated ones: \
         without a scene the built-in provider cannot find the steps (use a model provider)"
    )]
    NoScene,
    /// None of the task's action names is one Λ knows.
    #[error("none of the task's actions ({0}) is one the robot's action library knows")]
    NoKnownActions(String),
    /// The scene could not be built in the simulator.
    #[error("the scene cannot be simulated: {0}")]
    World(String),
    /// A number in the trajectory is not finite or not usable.
    #[error("trajectory sample {0}: a pose is not finite")]
    BadSample(usize),
}

fn tool_sample((pose, gripper): &(Pose, f32)) -> Sample {
    let p = sim::sample::pose7(pose);
    Sample {
        position_m: [p[0], p[1], p[2]],
        rotation_xyzw: [p[3], p[4], p[5], p[6]],
        gripper: *gripper,
    }
}

/// The candidate steps: every action of the task that Λ knows, over the names Λ takes (the
/// scene's objects and places), in a fixed order.
fn candidates(demo: &Demo, scene: &SceneSpec) -> Result<Vec<Step>, RecognizeError> {
    let names: Vec<&str> = scene
        .objects
        .iter()
        .map(|o| o.name.as_str())
        .chain(scene.places.iter().map(|p| p.name.as_str()))
        .collect();
    let mut out = Vec::new();
    let mut known = 0;
    for action in &demo.meta.task.actions {
        let action = action.to_ascii_lowercase();
        let Some((_, arity)) = ACTIONS.iter().find(|(a, _)| *a == action) else { continue };
        known += 1;
        let mut args = vec![0usize; *arity];
        'tuples: loop {
            out.push(Step {
                name: action.clone(),
                args: args.iter().map(|&i| names[i].to_string()).collect(),
            });
            // The next tuple of name indices (odometer order); done after the last.
            for k in (0..args.len()).rev() {
                args[k] += 1;
                if args[k] < names.len() {
                    continue 'tuples;
                }
                args[k] = 0;
            }
            break;
        }
    }
    if known == 0 {
        return Err(RecognizeError::NoKnownActions(demo.meta.task.actions.join(", ")));
    }
    Ok(out)
}

/// How well a candidate's tool path explains the demonstration from sample `from`.
#[derive(Clone, Debug)]
struct Fit {
    cost_per_sample: f64,
    /// The demonstration samples it accounts for (the skipped ones and the path's).
    samples: f64,
    end: usize,
    start: usize,
}

/// Matches `path` in `demo[from..]`: a subsequence DTW over a window a few times the path's
/// length, the skipped samples before the match costed as the tool held still where it is.
fn fit(demo: &[Sample], from: usize, path: &[Sample], weights: &Weights) -> Option<Fit> {
    let here = path.first()?;
    let window_end = demo.len().min(from + 3 * path.len() + 90);
    let window = demo.get(from..window_end).filter(|w| !w.is_empty())?;
    let m = subsequence_dtw(window, path, weights).ok()?;
    let gap: f32 = window[..m.start].iter().map(|d| weights.cost(d, here)).sum();
    let samples = (path.len() + m.start) as f64;
    Some(Fit {
        cost_per_sample: (f64::from(m.cost) + f64::from(gap) + STEP_PENALTY) / samples,
        samples,
        start: from + m.start,
        end: from + m.end,
    })
}

/// Whether the tool stays where it is (within [`STILL_COST`]) for the rest of the demo.
fn still_from(demo: &[Sample], from: usize, weights: &Weights) -> bool {
    let Some(here) = demo.get(from) else { return true };
    demo[from..].iter().all(|d| weights.cost(d, here) <= STILL_COST)
}

/// The candidates Λ can carry out in the stepper's world (indices into `candidates`), each
/// with its fit from `from`, cheapest first (ties in the candidates' fixed order).
fn ranked(
    stepper: &Stepper<'_>,
    candidates: &[Step],
    samples: &[Sample],
    from: usize,
    weights: &Weights,
) -> Vec<(Fit, usize)> {
    let mut out: Vec<(Fit, usize)> = Vec::new();
    for (k, step) in candidates.iter().enumerate() {
        let Ok(path) = stepper.preview(step) else { continue };
        let path: Vec<Sample> = path.iter().map(tool_sample).collect();
        if let Some(f) = fit(samples, from, &path, weights) {
            out.push((f, k));
        }
    }
    out.sort_by(|a, b| a.0.cost_per_sample.total_cmp(&b.0.cost_per_sample));
    out
}

/// Candidates whose cost is within this factor of the best one's are compared by looking
/// one step ahead.
const AMBIGUOUS_FACTOR: f64 = 2.0;

/// At most this many candidates are looked ahead from.
const LOOKAHEAD: usize = 3;

/// After one step in a fork: the fork, and the candidates ranked there from where the step's
/// match ended (`None`: the demonstration is still after it), to be reused when the step is
/// taken.
struct Fork {
    world: World,
    ranked: Option<(usize, Ranked)>,
}

/// The cost per sample of `first` followed by the best step after it, tried in a fork of
/// `world` (`first`'s own cost when the demonstration is still after it, or when nothing
/// fits after it, doubled), and the fork after `first`.
fn with_next(
    world: &World,
    first: (&Fit, &Step),
    candidates: &[Step],
    samples: &[Sample],
    weights: &Weights,
) -> (f64, Option<Fork>) {
    let (fit, step) = first;
    let mut fork = world.fork();
    let mut stepper = Stepper::resume(&mut fork);
    if !matches!(stepper.run(step, &mut Exact), Ok(Ok(()))) {
        return (f64::INFINITY, None);
    }
    let from = fit.end.max(fit.start + 1);
    if still_from(samples, from, weights) {
        return (fit.cost_per_sample, Some(Fork { world: fork, ranked: None }));
    }
    let next = ranked(&stepper, candidates, samples, from, weights);
    let score = match next.first() {
        Some((n, _)) => {
            (fit.cost_per_sample * fit.samples + n.cost_per_sample * n.samples)
                / (fit.samples + n.samples)
        }
        None => 2.0 * fit.cost_per_sample,
    };
    (score, Some(Fork { world: fork, ranked: Some((from, next)) }))
}

/// Candidates (indices into the candidate list) with their fits, best first.
type Ranked = Vec<(Fit, usize)>;

/// The candidates ranked in `world`'s state (see [`ranked`]; `known`, when a lookahead
/// ranked them in this state already), close calls decided by how well the demonstration
/// goes on after each (see [`with_next`]), with the forks in which the close calls' steps
/// were run.
fn choose(
    world: &mut World,
    known: Option<Ranked>,
    candidates: &[Step],
    samples: &[Sample],
    from: usize,
    weights: &Weights,
) -> (Ranked, Vec<(usize, Fork)>) {
    let stepper = Stepper::resume(world);
    let mut ranked = match known {
        Some(r) => r,
        None => ranked(&stepper, candidates, samples, from, weights),
    };
    let mut forks = Vec::new();
    let Some(best) = ranked.first().map(|(f, _)| f.cost_per_sample) else { return (ranked, forks) };
    let close = ranked
        .iter()
        .take(LOOKAHEAD)
        .take_while(|(f, _)| f.cost_per_sample <= AMBIGUOUS_FACTOR * best)
        .count();
    if best > MAX_STEP_COST || close < 2 {
        return (ranked, forks);
    }
    let mut scored: Vec<(f64, usize)> = Vec::with_capacity(close);
    for (k, (f, c)) in ranked.iter().take(close).enumerate() {
        let (score, fork) =
            with_next(stepper.world(), (f, &candidates[*c]), candidates, samples, weights);
        forks.extend(fork.map(|f| (*c, f)));
        scored.push((score, k));
    }
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let head: Vec<(Fit, usize)> = scored.iter().map(|(_, k)| ranked[*k].clone()).collect();
    ranked.splice(0..close, head);
    (ranked, forks)
}

/// How many times recognition may go back one step from a dead end.
const MAX_BACKTRACKS: usize = 20;

/// The state before a step, to go back to.
struct Checkpoint {
    world: World,
    from: usize,
    alternatives: Vec<(Fit, usize)>,
}

/// Recognition one step at a time, so that the caller may do other work between steps (a
/// browser's worker reads its messages): [`Recognizer::step`] until it returns false, then
/// [`Recognizer::finish`]. [`recognize`] drives it to the end.
pub struct Recognizer {
    samples: Vec<Sample>,
    candidates: Vec<Step>,
    weights: Weights,
    world: World,
    out: Recognition,
    from: usize,
    /// The state before the latest step, with the alternatives not yet tried there: a dead
    /// end goes back one step and takes the next one (at most [`MAX_BACKTRACKS`] times).
    checkpoint: Option<Checkpoint>,
    backtracks: usize,
    /// Candidates ranked at the current state, when a backtrack has ranked them already.
    pending: Option<Vec<(Fit, usize)>>,
    /// Candidates ranked at the current state from a sample, when the lookahead that chose
    /// the latest step ranked them there (they are ranked again only from elsewhere).
    known: Option<(usize, Ranked)>,
    done: bool,
}

impl Recognizer {
    /// Starts recognising the steps `demo` shows, executing candidates in `scene` (the
    /// built-in scene the demo names, normally [`crate::scene_of`]; its objects are placed
    /// where the demo's first sample shows them).
    pub fn new(demo: &Demo, scene: &SceneSpec) -> Result<Recognizer, RecognizeError> {
        if demo.trajectory.is_empty() {
            return Err(RecognizeError::EmptyTrajectory);
        }
        let samples: Vec<Sample> = demo.trajectory.iter().map(demo_sample).collect();
        if let Some(k) = samples.iter().position(|s| {
            s.position_m.iter().chain(&s.rotation_xyzw).any(|x| !x.is_finite())
                || !s.gripper.is_finite()
        }) {
            return Err(RecognizeError::BadSample(k));
        }
        let candidates = candidates(demo, scene)?;
        let scene = scene_as_demonstrated(scene, demo);
        let mut world = World::new(&scene).map_err(|e| RecognizeError::World(e.to_string()))?;
        Stepper::new(&mut world);
        Ok(Recognizer {
            samples,
            candidates,
            weights: Weights::default(),
            world,
            out: Recognition::default(),
            from: 0,
            checkpoint: None,
            backtracks: 0,
            pending: None,
            known: None,
            done: false,
        })
    }

    /// Recognises the next step (or goes back one from a dead end); whether there is more
    /// to do.
    pub fn step(&mut self) -> Result<bool, RecognizeError> {
        if self.done || still_from(&self.samples, self.from, &self.weights) {
            self.done = true;
            return Ok(false);
        }
        if self.out.steps.len() >= MAX_STEPS {
            self.out.notes.push(format!("stopped after {MAX_STEPS} steps"));
            self.done = true;
            return Ok(false);
        }
        let (samples, candidates, weights, from) =
            (&self.samples, &self.candidates, &self.weights, self.from);
        let known = self.known.take().filter(|(at, _)| *at == from).map(|(_, r)| r);
        let (mut ranked, forks) = match self.pending.take() {
            Some(r) => (r, Vec::new()),
            None => choose(&mut self.world, known, candidates, samples, from, weights),
        };
        let dead_end = match ranked.first() {
            None => Some(format!(
                "from sample {from} on, the robot's action library can carry out none of the task's actions"
            )),
            Some((f, c)) if f.cost_per_sample > MAX_STEP_COST => Some(format!(
                "from sample {from} on, no step the robot can carry out resembles the demonstration \
                 (the closest, {}, costs {:.3} per sample)",
                candidates[*c], f.cost_per_sample
            )),
            Some(_) => None,
        };
        if let Some(note) = dead_end {
            if let Some(c) = self.checkpoint.take().filter(|c| {
                self.backtracks < MAX_BACKTRACKS
                    && c.alternatives
                        .first()
                        .is_some_and(|(f, _)| f.cost_per_sample <= MAX_STEP_COST)
            }) {
                self.backtracks += 1;
                self.world = c.world;
                self.from = c.from;
                self.out.steps.pop();
                self.pending = Some(c.alternatives);
                return Ok(true);
            }
            self.out.notes.push(note);
            self.done = true;
            return Ok(false);
        }
        let (best, chosen) = ranked.remove(0);
        let step = &self.candidates[chosen];
        // The lookahead ran the chosen step in a fork already: go on from there.
        let after = match forks.into_iter().find(|(c, _)| *c == chosen) {
            Some((_, fork)) => {
                self.known = fork.ranked;
                fork.world
            }
            None => {
                let mut w = self.world.fork();
                let mut stepper = Stepper::resume(&mut w);
                match stepper.run(step, &mut Exact) {
                    Ok(Ok(())) => {}
                    Ok(Err(refusal)) => {
                        self.out.notes.push(format!("{step} previewed but was refused: {refusal}"));
                        self.done = true;
                        return Ok(false);
                    }
                    Err(e) => return Err(RecognizeError::World(e.to_string())),
                }
                w
            }
        };
        let before = std::mem::replace(&mut self.world, after);
        let runner_up =
            ranked.first().map(|(f, c)| (self.candidates[*c].to_string(), f.cost_per_sample));
        self.out.steps.push(Recognized {
            step: step.to_string(),
            demo: [best.start, best.end],
            cost_per_sample: best.cost_per_sample,
            runner_up,
        });
        self.checkpoint = Some(Checkpoint { world: before, from, alternatives: ranked });
        // The next step starts where this one's match ended (at least one sample on).
        self.from = best.end.max(from + 1);
        Ok(true)
    }

    /// What was recognised.
    pub fn finish(mut self) -> Recognition {
        if self.backtracks > 0 {
            self.out.notes.push(format!("went back {} time(s) from a dead end", self.backtracks));
        }
        self.out
    }
}

/// Recognises the steps `demo` shows, executing candidates in `scene` (the built-in scene
/// the demo names, normally [`crate::scene_of`]).
pub fn recognize(demo: &Demo, scene: &SceneSpec) -> Result<Recognition, RecognizeError> {
    let mut r = Recognizer::new(demo, scene)?;
    while r.step()? {}
    Ok(r.finish())
}
