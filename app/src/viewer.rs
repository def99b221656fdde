//! The 3D view's and the timeline's shared state: the run's [`Tracks`], the lane and frame
//! shown, playback, and the selected plan step (which other parts of the page may set too).
//! [`ViewerPanel`] mounts both views.

use std::sync::Arc;

use leptos::prelude::*;
use protocol::Tracks;

use crate::playback::{self, KeyAction, Lane};

/// The viewer's signals (`Copy`: pass it to every part that reads or sets them).
#[derive(Clone, Copy)]
pub struct Viewer {
    /// The latest run's tracks (none: no run has finished yet).
    pub tracks: RwSignal<Option<Arc<Tracks>>>,
    /// The selected plan step (index into `Tracks::steps`); the view highlights its objects.
    pub selected: RwSignal<Option<usize>>,
    /// The lane shown.
    pub lane: RwSignal<Lane>,
    /// The frame shown on the lane.
    pub frame: RwSignal<usize>,
    /// Whether playback runs.
    pub playing: RwSignal<bool>,
    /// The playback speed (one of [`playback::SPEEDS`]).
    pub speed: RwSignal<f32>,
    /// Whether playback loops over the selected step's interval.
    pub looping: RwSignal<bool>,
    /// What the view says while it has no tracks (`None`: the default invitation to run).
    pub waiting: RwSignal<Option<String>>,
    /// Playback's clock on the lane, seconds.
    clock_s: StoredValue<f32>,
    /// Increments when playback starts, so an older playback loop ends.
    generation: StoredValue<u64>,
}

impl Viewer {
    /// A viewer with nothing to show.
    pub fn new() -> Viewer {
        Viewer {
            tracks: RwSignal::new(None),
            selected: RwSignal::new(None),
            lane: RwSignal::new(Lane::Demo),
            frame: RwSignal::new(0),
            playing: RwSignal::new(false),
            speed: RwSignal::new(1.0),
            looping: RwSignal::new(false),
            waiting: RwSignal::new(None),
            clock_s: StoredValue::new(0.0),
            generation: StoredValue::new(0),
        }
    }

    /// Shows a run's tracks from the start of the demonstration (or of the execution, when
    /// there is no demonstration to draw).
    pub fn load(self, tracks: Tracks) {
        let lane = if tracks.demo.is_some() { Lane::Demo } else { Lane::Execution };
        self.playing.set(false);
        self.selected.set(None);
        self.lane.set(lane);
        self.frame.set(0);
        self.clock_s.set_value(0.0);
        self.waiting.set(None);
        // A step the final PDDL cannot apply, or the robot cannot execute, is where the view
        // opens, its false preconditions or physical reason named in the state panel; an
        // execution that stops opens on the execution lane where it stopped.
        let opening = playback::opening(&tracks);
        self.tracks.set(Some(Arc::new(tracks)));
        match opening {
            Some(playback::Opening::Inapplicable(step)) => self.select(Some(step)),
            Some(playback::Opening::Refused { step, at }) => {
                self.selected.set(Some(step));
                self.seek(Lane::Execution, at);
            }
            None => {}
        }
    }

    /// Shows nothing (a new run starts).
    pub fn clear(self) {
        self.playing.set(false);
        self.selected.set(None);
        self.waiting.set(None);
        self.tracks.set(None);
    }

    /// The number of frames on the lane shown (tracked: for the views).
    pub fn len(self) -> usize {
        self.tracks
            .with(|t| t.as_ref().and_then(|t| self.lane.get().track(t)).map_or(0, |t| t.len()))
    }

    /// The number of frames on `lane` (untracked: for event handlers).
    fn len_of(self, lane: Lane) -> usize {
        self.tracks
            .with_untracked(|t| t.as_ref().and_then(|t| lane.track(t)).map_or(0, |t| t.len()))
    }

    fn time_of(self, lane: Lane, frame: usize) -> f32 {
        self.tracks.with_untracked(|t| {
            t.as_ref()
                .and_then(|t| lane.track(t))
                .and_then(|t| t.times_s.get(frame).copied())
                .unwrap_or(0.0)
        })
    }

    /// Shows `frame` of `lane` (a user's seek: marked for the scrubbing measurements).
    pub fn seek(self, lane: Lane, frame: usize) {
        let frame = frame.min(self.len_of(lane).saturating_sub(1));
        mark_seek();
        if self.lane.get_untracked() != lane {
            self.lane.set(lane);
        }
        self.clock_s.set_value(self.time_of(lane, frame));
        self.frame.set(frame);
    }

    /// Shows `lane` at the frame shown at time `t_s` (a shared run's address).
    pub fn seek_time(self, lane: Lane, t_s: f32) {
        let frame = self.tracks.with_untracked(|t| {
            t.as_ref().and_then(|t| lane.track(t)).map(|track| track.frame_at_time(t_s))
        });
        if let Some(frame) = frame {
            self.seek(lane, frame);
        }
    }

    /// Moves the cursor by `delta` frames.
    pub fn step(self, delta: i64) {
        let lane = self.lane.get_untracked();
        let len = self.len_of(lane);
        self.seek(lane, playback::stepped(self.frame.get_untracked(), delta, len));
    }

    /// The selected step's interval on the lane shown.
    pub fn selected_interval(self) -> Option<[usize; 2]> {
        let k = self.selected.get_untracked()?;
        let lane = self.lane.get_untracked();
        self.tracks.with_untracked(|t| lane.interval(t.as_ref()?.steps.get(k)?))
    }

    /// Selects step `step` (none: no step) and moves the cursor to its start on the lane
    /// shown, if it has an interval there.
    pub fn select(self, step: Option<usize>) {
        self.selected.set(step);
        if let Some([start, _]) = self.selected_interval() {
            self.seek(self.lane.get_untracked(), start);
        }
    }

    /// Selects the previous (`forward` false) or next step.
    pub fn select_neighbour(self, forward: bool) {
        let n = self.tracks.with_untracked(|t| t.as_ref().map_or(0, |t| t.steps.len()));
        self.select(playback::neighbour_action(self.selected.get_untracked(), n, forward));
    }

    /// Plays or pauses.
    pub fn toggle_play(self) {
        if self.playing.get_untracked() {
            self.playing.set(false);
            return;
        }
        let lane = self.lane.get_untracked();
        if self.len_of(lane) == 0 {
            return;
        }
        // At the end, playing starts again from the beginning.
        let end = self.tracks.with_untracked(|t| {
            t.as_ref().and_then(|t| lane.track(t)).map_or(0.0, |t| t.duration_s())
        });
        if self.selected_interval().is_none() && self.clock_s.get_value() >= end {
            self.clock_s.set_value(0.0);
        }
        self.generation.update_value(|g| *g += 1);
        self.playing.set(true);
        play_loop(self, self.generation.get_value(), None);
    }

    /// Does what `action` asks.
    pub fn apply(self, action: KeyAction) {
        match action {
            KeyAction::TogglePlay => self.toggle_play(),
            KeyAction::Step(delta) => {
                self.playing.set(false);
                self.step(delta);
            }
            KeyAction::PreviousAction => self.select_neighbour(false),
            KeyAction::NextAction => self.select_neighbour(true),
        }
    }

    /// Advances playback by `dt_s` seconds of wall time.
    fn tick(self, dt_s: f32) {
        let lane = self.lane.get_untracked();
        let looped = if self.looping.get_untracked() { self.selected_interval() } else { None };
        let speed = self.speed.get_untracked();
        let next = self.tracks.with_untracked(|t| {
            let track = lane.track(t.as_ref()?)?;
            let (clock, go_on) =
                playback::advance(track, self.clock_s.get_value(), dt_s, speed, looped);
            Some((clock, go_on, track.frame_at_time(clock)))
        });
        let Some((clock, go_on, frame)) = next else {
            self.playing.set(false);
            return;
        };
        self.clock_s.set_value(clock);
        if self.frame.get_untracked() != frame {
            self.frame.set(frame);
        }
        if !go_on {
            self.playing.set(false);
        }
    }
}

impl Default for Viewer {
    fn default() -> Viewer {
        Viewer::new()
    }
}

/// Playback: one tick per animation frame while `generation` is the viewer's and it plays.
fn play_loop(viewer: Viewer, generation: u64, last_ms: Option<f64>) {
    request_animation_frame(move || {
        if !viewer.playing.get_untracked() || viewer.generation.get_value() != generation {
            return;
        }
        let now = now_ms();
        if let Some(last) = last_ms {
            viewer.tick(((now - last) / 1000.0) as f32);
        }
        play_loop(viewer, generation, Some(now));
    });
}

fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

/// The name of the mark a seek leaves (`performance.mark`).
pub const SEEK_MARK: &str = "pddl-art:seek";
/// The name of the measure from a seek to its frame drawn (`performance.measure`).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // Drawn in the browser only.
pub const SCRUB_MEASURE: &str = "pddl-art:scrub";

thread_local! {
    static SEEK_PENDING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn mark_seek() {
    crate::link::mark(SEEK_MARK);
    SEEK_PENDING.with(|p| p.set(true));
}

/// After a frame is drawn: the time from the seek that asked for it, as a measure.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // Drawn in the browser only.
pub fn measure_drawn() {
    if !SEEK_PENDING.with(|p| p.replace(false)) {
        return;
    }
    if let Some(performance) = web_sys::window().and_then(|w| w.performance()) {
        let _ = performance.measure_with_start_mark(SCRUB_MEASURE, SEEK_MARK);
    }
}

/// The 3D view and its timeline.
#[component]
pub fn ViewerPanel(
    /// The viewer's state.
    viewer: Viewer,
) -> impl IntoView {
    view! {
        <crate::view3d::View3d viewer=viewer />
        <crate::timeline::Timeline viewer=viewer />
        <crate::state_view::StatePanel viewer=viewer />
    }
}
