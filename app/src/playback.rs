//! The timeline's state and rules, without a browser: which track is shown and at which
//! frame, what a key does, selecting the previous or next action, and playback advancing
//! the clock (looping over the selected action's interval). Tested natively.

use protocol::{StepSpan, Track, Tracks};

/// Frames one press of Shift with an arrow key moves.
pub const BIG_STEP: i64 = 10;
/// The playback speeds offered.
pub const SPEEDS: [f32; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// Which recording the view shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lane {
    /// The demonstration.
    #[default]
    Demo,
    /// The final plan's execution in the scenario.
    Execution,
}

impl Lane {
    /// The lane's name in words.
    pub fn word(self) -> &'static str {
        match self {
            Lane::Demo => "Demonstration",
            Lane::Execution => "Execution",
        }
    }

    /// The id used in the page (`data-lane`, element ids).
    pub fn id(self) -> &'static str {
        match self {
            Lane::Demo => "demo",
            Lane::Execution => "execution",
        }
    }

    /// The lane's track in `tracks`.
    pub fn track(self, tracks: &Tracks) -> Option<&Track> {
        match self {
            Lane::Demo => tracks.demo.as_ref(),
            Lane::Execution => tracks.execution.as_ref(),
        }
    }

    /// A step's interval on this lane (frames, inclusive).
    pub fn interval(self, step: &StepSpan) -> Option<[usize; 2]> {
        match self {
            Lane::Demo => step.demo,
            Lane::Execution => step.execution,
        }
    }
}

/// What a key on the page asks of the timeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyAction {
    /// Play or pause.
    TogglePlay,
    /// Move the cursor by this many frames.
    Step(i64),
    /// Select the previous action.
    PreviousAction,
    /// Select the next action.
    NextAction,
}

/// The timeline's action for `key` (a `KeyboardEvent.key`), with Shift held or not.
pub fn key_action(key: &str, shift: bool) -> Option<KeyAction> {
    let big = if shift { BIG_STEP } else { 1 };
    match key {
        " " | "Spacebar" => Some(KeyAction::TogglePlay),
        "ArrowLeft" => Some(KeyAction::Step(-big)),
        "ArrowRight" => Some(KeyAction::Step(big)),
        "[" => Some(KeyAction::PreviousAction),
        "]" => Some(KeyAction::NextAction),
        _ => None,
    }
}

/// `frame` moved by `delta` frames, kept within a track of `len` frames.
pub fn stepped(frame: usize, delta: i64, len: usize) -> usize {
    let last = len.saturating_sub(1);
    let moved = i64::try_from(frame).unwrap_or(i64::MAX).saturating_add(delta);
    usize::try_from(moved.max(0)).unwrap_or(usize::MAX).min(last)
}

/// The action selected after `[` (`forward` false) or `]` from `selected`, of `n_steps`:
/// `]` with none selected picks the first, `[` the last; the ends stay where they are.
pub fn neighbour_action(selected: Option<usize>, n_steps: usize, forward: bool) -> Option<usize> {
    if n_steps == 0 {
        return None;
    }
    let last = n_steps - 1;
    Some(match (selected, forward) {
        (None, true) => 0,
        (None, false) => last,
        (Some(k), true) => (k + 1).min(last),
        (Some(k), false) => k.saturating_sub(1).min(last),
    })
}

/// The clock after `dt_s` of playback at `speed` on `track` from `t_s`, looping over
/// `looped` (frames, inclusive) when given: the new time and whether playback goes on (it
/// stops at the track's end). A clock, step or speed that is not a number counts as the
/// start, no time and normal speed.
pub fn advance(
    track: &Track,
    t_s: f32,
    dt_s: f32,
    speed: f32,
    looped: Option<[usize; 2]>,
) -> (f32, bool) {
    let dt_s = if dt_s.is_finite() { dt_s.clamp(0.0, 0.25) } else { 0.0 };
    let speed = if speed.is_finite() { speed.clamp(0.05, 16.0) } else { 1.0 };
    let t_s = if t_s.is_finite() { t_s } else { 0.0 };
    let next = t_s + dt_s * speed;
    let time = |k: usize| track.times_s.get(k).copied();
    if let Some([a, b]) = looped
        && let (Some(start), Some(end)) = (time(a), time(b))
        && end > start
    {
        if next < start || next > end {
            return (start, true);
        }
        return (next, true);
    }
    let end = track.duration_s();
    if next >= end { (end, false) } else { (next, true) }
}

/// Where a run's view opens when something failed: the step the final PDDL cannot apply
/// (its false preconditions are in the state panel), else the step the robot could not
/// execute, with the cursor where the execution stopped (its last frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opening {
    /// Select this step, at its start on the lane shown.
    Inapplicable(usize),
    /// Select this step and show the execution's frame `at`.
    Refused {
        /// The step (from 0).
        step: usize,
        /// The execution's frame where it stopped.
        at: usize,
    },
}

/// The failure a run's view opens on (none: nothing failed).
pub fn opening(tracks: &Tracks) -> Option<Opening> {
    let inapplicable =
        tracks.states.as_ref().and_then(|s| s.steps.iter().position(|s| !s.unsatisfied.is_empty()));
    if let Some(step) = inapplicable {
        return Some(Opening::Inapplicable(step));
    }
    let step = tracks.steps.iter().position(|s| s.refused.is_some())?;
    let at = tracks.execution.as_ref().map_or(0, |t| t.len().saturating_sub(1));
    Some(Opening::Refused { step, at })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(n: usize) -> Track {
        let mut b = Track::builder();
        for k in 0..n {
            b.push(k * 2, k as f32 / 15.0, [0.0; 3], vec![]);
        }
        b.finish(&[])
    }

    #[test]
    fn keys_map_to_actions() {
        assert_eq!(key_action(" ", false), Some(KeyAction::TogglePlay));
        assert_eq!(key_action("ArrowRight", false), Some(KeyAction::Step(1)));
        assert_eq!(key_action("ArrowRight", true), Some(KeyAction::Step(10)));
        assert_eq!(key_action("ArrowLeft", true), Some(KeyAction::Step(-10)));
        assert_eq!(key_action("[", false), Some(KeyAction::PreviousAction));
        assert_eq!(key_action("]", false), Some(KeyAction::NextAction));
        assert_eq!(key_action("a", false), None);
    }

    #[test]
    fn steps_stay_on_the_track() {
        assert_eq!(stepped(0, -1, 5), 0);
        assert_eq!(stepped(0, 1, 5), 1);
        assert_eq!(stepped(3, 10, 5), 4);
        assert_eq!(stepped(9, -10, 5), 0);
        assert_eq!(stepped(2, i64::MAX, 5), 4);
        assert_eq!(stepped(0, 1, 0), 0);
    }

    #[test]
    fn brackets_walk_the_actions() {
        assert_eq!(neighbour_action(None, 3, true), Some(0));
        assert_eq!(neighbour_action(None, 3, false), Some(2));
        assert_eq!(neighbour_action(Some(0), 3, true), Some(1));
        assert_eq!(neighbour_action(Some(2), 3, true), Some(2));
        assert_eq!(neighbour_action(Some(0), 3, false), Some(0));
        assert_eq!(neighbour_action(Some(7), 3, false), Some(2));
        assert_eq!(neighbour_action(None, 0, true), None);
    }

    #[test]
    fn playback_runs_to_the_end_or_loops_the_interval() {
        let t = track(31); // 2 s
        let (at, on) = advance(&t, 0.0, 0.1, 2.0, None);
        assert!((at - 0.2).abs() < 1e-6 && on);
        let (at, on) = advance(&t, 1.95, 0.1, 1.0, None);
        assert_eq!((at, on), (2.0, false));
        // Loop over frames 15..=20 (1.0 s to 1.333 s).
        let (at, on) = advance(&t, 1.3, 0.1, 1.0, Some([15, 20]));
        assert_eq!((at, on), (1.0, true));
        let (at, _) = advance(&t, 0.0, 0.1, 1.0, Some([15, 20]));
        assert_eq!(at, 1.0, "playback jumps into the interval");
        let (at, _) = advance(&t, 1.1, 0.1, 1.0, Some([15, 20]));
        assert!((at - 1.2).abs() < 1e-6);
        let (at, _) = advance(&t, 0.0, f32::NAN, f32::NAN, Some([40, 50]));
        assert_eq!(at, 0.0, "a bad interval or clock is ignored");
        let (at, on) = advance(&t, 1.0, 0.1, 1.0, Some([20, 15]));
        assert!((at - 1.1).abs() < 1e-6 && on, "a backwards interval is not looped");
        assert_eq!(
            advance(&Track::default(), 0.0, 0.1, 1.0, None),
            (0.0, false),
            "no frames: stop"
        );
        let (at, on) = advance(&t, f32::NAN, 0.1, 1.0, None);
        assert!((at - 0.1).abs() < 1e-6 && on, "a clock that is not a number starts again");
    }

    #[test]
    fn a_failure_is_where_the_view_opens() {
        let span = |refused: Option<&str>| StepSpan {
            step: "(a)".into(),
            demo: None,
            execution: None,
            refused: refused.map(str::to_owned),
        };
        let mut tracks = Tracks {
            camera: scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48),
            demo: None,
            execution: Some(track(12)),
            steps: vec![span(None), span(Some("out of reach"))],
            notes: vec![],
            states: None,
        };
        assert_eq!(opening(&tracks), Some(Opening::Refused { step: 1, at: 11 }));
        let unsatisfied = protocol::StepState {
            unsatisfied: vec!["(hand_empty)".into()],
            ..protocol::StepState::default()
        };
        tracks.states = Some(protocol::PlanStates {
            steps: vec![protocol::StepState::default(), unsatisfied],
            ..protocol::PlanStates::default()
        });
        assert_eq!(opening(&tracks), Some(Opening::Inapplicable(1)), "the symbolic failure first");
        tracks.states = None;
        tracks.steps = vec![span(None)];
        assert_eq!(opening(&tracks), None);
    }
}
