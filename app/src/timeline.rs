//! The timeline under the 3D view: the demonstration and the execution as two lanes on one
//! time axis, keyframes marked, each action's DTW interval on the demonstration lane and its
//! executed frames on the execution lane, a cursor; play/pause, speed, frame steps, the
//! previous/next action, looping the selected action. Keys on the page (not while typing in
//! a field): Space plays or pauses, Left/Right step a frame (Shift: 10), `[`/`]` select
//! the previous/next action.

use leptos::ev;
use leptos::prelude::*;
use protocol::Tracks;
use wasm_bindgen::JsCast;

use crate::playback::{self, Lane};
use crate::viewer::Viewer;

/// A time as a share of the axis, as CSS (`12.5%`).
fn percent(t_s: f32, axis_s: f32) -> String {
    let share = t_s / axis_s;
    let share = if axis_s > 0.0 && share.is_finite() { share.clamp(0.0, 1.0) } else { 0.0 };
    format!("{:.3}%", share * 100.0)
}

/// The shared time axis: the longer track's duration (at least a moment).
fn axis_s(tracks: &Tracks) -> f32 {
    let d = |t: Option<&protocol::Track>| t.map_or(0.0, |t| t.duration_s());
    d(tracks.demo.as_ref()).max(d(tracks.execution.as_ref())).max(0.1)
}

/// Where step interval `[a, b]` (frames) of `track` sits on an axis `axis_s` long: its left
/// edge and width, as CSS shares (none: a frame is not on the track, or it is backwards).
fn interval_place(
    track: &protocol::Track,
    [a, b]: [usize; 2],
    axis_s: f32,
) -> Option<(String, String)> {
    let (ta, tb) = (*track.times_s.get(a)?, *track.times_s.get(b)?);
    (ta <= tb).then(|| (percent(ta, axis_s), percent(tb - ta, axis_s)))
}

/// The frame of `track` under a pointer at `x_px` over a lane whose box starts at
/// `left_px` and is `width_px` wide, on an axis `axis_s` long.
fn frame_at(track: &protocol::Track, x_px: f64, left_px: f64, width_px: f64, axis_s: f32) -> usize {
    let share = if width_px > 0.0 { (x_px - left_px) / width_px } else { 0.0 };
    let share = if share.is_finite() { share.clamp(0.0, 1.0) } else { 0.0 };
    track.frame_at_time(share as f32 * axis_s).min(track.len().saturating_sub(1))
}

/// Whether a key pressed with focus on `target` is the page's own (typing in a field, or
/// Space on a button or link, which activates it).
fn is_for_the_element(target: Option<web_sys::EventTarget>, key: &str) -> bool {
    let Some(element) = target.and_then(|t| t.dyn_into::<web_sys::Element>().ok()) else {
        return false;
    };
    let tag = element.tag_name().to_ascii_uppercase();
    let editable = element.get_attribute("contenteditable").is_some_and(|v| v != "false");
    matches!(tag.as_str(), "INPUT" | "SELECT" | "TEXTAREA")
        || editable
        || (key == " " && matches!(tag.as_str(), "BUTTON" | "A" | "SUMMARY"))
}

/// The timeline.
#[component]
pub fn Timeline(
    /// The viewer's state.
    viewer: Viewer,
) -> impl IntoView {
    let keys = window_event_listener(ev::keydown, move |e: web_sys::KeyboardEvent| {
        if e.ctrl_key() || e.alt_key() || e.meta_key() || e.default_prevented() {
            return;
        }
        if viewer.tracks.with_untracked(Option::is_none) {
            return;
        }
        let key = e.key();
        if is_for_the_element(e.target(), &key) {
            return;
        }
        if let Some(action) = playback::key_action(&key, e.shift_key()) {
            e.prevent_default();
            viewer.apply(action);
        }
    });
    on_cleanup(move || keys.remove());

    let has_tracks = move || viewer.tracks.with(Option::is_some);
    view! {
        <div class="timeline" hidden=move || !has_tracks()>
            {move || controls(viewer)}
            {move || lanes(viewer)}
        </div>
    }
}

fn controls(viewer: Viewer) -> impl IntoView {
    let steps = move || viewer.tracks.with(|t| t.as_ref().map_or(vec![], |t| t.steps.clone()));
    let status = move || {
        let len = viewer.len();
        let frame = viewer.frame.get();
        let lane = viewer.lane.get();
        let t_s = viewer.tracks.with(|t| {
            t.as_ref()
                .and_then(|t| lane.track(t))
                .and_then(|t| t.times_s.get(frame).copied())
                .unwrap_or(0.0)
        });
        format!("{}: frame {} of {len}, {t_s:.2} s", lane.word(), (frame + 1).min(len.max(1)))
    };
    view! {
        <div class="timeline-controls" role="toolbar" aria-label="Playback">
            <button type="button" id="tl-previous-action" title="Previous action ([)"
                aria-label="Previous action" on:click=move |_| viewer.select_neighbour(false)>
                "« Action"
            </button>
            <button type="button" id="tl-back" title="Back one frame (Left; Shift: 10)"
                aria-label="Back one frame" on:click=move |_| viewer.apply(playback::KeyAction::Step(-1))>
                "‹ Frame"
            </button>
            <button type="button" id="tl-play" title="Play or pause (Space)"
                aria-label=move || if viewer.playing.get() { "Pause" } else { "Play" }
                aria-pressed=move || viewer.playing.get().to_string()
                on:click=move |_| viewer.toggle_play()>
                {move || if viewer.playing.get() { "Pause" } else { "Play" }}
            </button>
            <button type="button" id="tl-forward" title="Forward one frame (Right; Shift: 10)"
                aria-label="Forward one frame" on:click=move |_| viewer.apply(playback::KeyAction::Step(1))>
                "Frame ›"
            </button>
            <button type="button" id="tl-next-action" title="Next action (])"
                aria-label="Next action" on:click=move |_| viewer.select_neighbour(true)>
                "Action »"
            </button>
            <label class="inline">
                "Speed "
                <select id="tl-speed" on:change=move |e| {
                    if let Ok(s) = event_target_value(&e).parse::<f32>() {
                        viewer.speed.set(s);
                    }
                }>
                    {playback::SPEEDS.iter().map(|&s| view! {
                        <option value=s.to_string() prop:selected=move || viewer.speed.get() == s>
                            {format!("{s}×")}
                        </option>
                    }).collect::<Vec<_>>()}
                </select>
            </label>
            <label class="inline">
                <input type="checkbox" id="tl-loop"
                    prop:checked=move || viewer.looping.get()
                    on:change=move |e| viewer.looping.set(event_target_checked(&e)) />
                " Loop the action"
            </label>
            <label class="inline">
                "Action "
                <select id="tl-action" on:change=move |e| {
                    viewer.select(event_target_value(&e).parse::<usize>().ok());
                }>
                    <option value="" prop:selected=move || viewer.selected.get().is_none()>"none"</option>
                    {move || steps().into_iter().enumerate().map(|(k, s)| view! {
                        <option value=k.to_string() prop:selected=move || viewer.selected.get() == Some(k)>
                            {format!("{}. {}", k + 1, s.step)}
                        </option>
                    }).collect::<Vec<_>>()}
                </select>
            </label>
            <span class="tl-status" id="tl-status" aria-live="off">{status}</span>
        </div>
    }
}

fn lanes(viewer: Viewer) -> impl IntoView {
    let Some(tracks) = viewer.tracks.get() else { return ().into_any() };
    let axis = axis_s(&tracks);
    let lane_rows = [Lane::Demo, Lane::Execution]
        .into_iter()
        .map(|lane| lane_row(viewer, &tracks, lane, axis))
        .collect::<Vec<_>>();
    let value_text = move || {
        let lane = viewer.lane.get();
        format!("{} frame {} of {}", lane.word(), viewer.frame.get() + 1, viewer.len())
    };
    view! {
        <div
            class="lanes"
            id="timeline"
            role="slider"
            tabindex="0"
            aria-label="Timeline position (Left/Right: a frame, Shift: 10; Space: play)"
            aria-valuemin="0"
            aria-valuemax=move || viewer.len().saturating_sub(1).to_string()
            aria-valuenow=move || viewer.frame.get().to_string()
            aria-valuetext=value_text
            data-frame=move || viewer.frame.get().to_string()
            data-lane=move || viewer.lane.get().id()
            data-selected=move || viewer.selected.get().map(|k| k.to_string()).unwrap_or_default()
        >
            {lane_rows}
        </div>
        {tracks.notes.iter().map(|n| view! { <p class="hint view-note">{n.clone()}</p> }).collect::<Vec<_>>()}
    }
    .into_any()
}

/// The frame of `track` under the pointer at `client_x` over `body`.
fn frame_under(
    body: &web_sys::Element,
    client_x: i32,
    track: &protocol::Track,
    axis: f32,
) -> usize {
    let rect = body.get_bounding_client_rect();
    frame_at(track, f64::from(client_x), rect.left(), rect.width(), axis)
}

fn lane_row(viewer: Viewer, tracks: &Tracks, lane: Lane, axis: f32) -> AnyView {
    let Some(track) = lane.track(tracks).cloned() else {
        return view! {
            <div class="lane empty" data-lane=lane.id()>
                <span class="lane-name">{lane.word()}</span>
                <div class="lane-body"><span class="lane-none">"none"</span></div>
            </div>
        }
        .into_any();
    };
    let track = std::sync::Arc::new(track);
    let ticks = track
        .keyframes
        .iter()
        .filter_map(|&k| track.times_s.get(k))
        .map(|&t| view! { <span class="keyframe" style:left=percent(t, axis) aria-hidden="true"></span> })
        .collect::<Vec<_>>();
    let intervals = tracks
        .steps
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            let [a, b] = lane.interval(s)?;
            let (left, width) = interval_place(&track, [a, b], axis)?;
            let title = format!("{}. {} (frames {a}-{b})", k + 1, s.step);
            Some(view! {
                <span
                    class="interval"
                    class:selected=move || viewer.selected.get() == Some(k)
                    data-step=k.to_string()
                    style:left=left
                    style:width=width
                    title=title
                >
                    {(k + 1).to_string()}
                </span>
            })
        })
        .collect::<Vec<_>>();
    let cursor_track = track.clone();
    let cursor_left = move || {
        let t = cursor_track.times_s.get(viewer.frame.get()).copied().unwrap_or(0.0);
        percent(t, axis)
    };
    let dragging = StoredValue::new(false);
    let seek_at = {
        let track = track.clone();
        move |e: &web_sys::PointerEvent| {
            let Some(body) = e.current_target().and_then(|t| t.dyn_into::<web_sys::Element>().ok())
            else {
                return;
            };
            viewer.playing.set(false);
            viewer.seek(lane, frame_under(&body, e.client_x(), &track, axis));
        }
    };
    let seek_down = seek_at.clone();
    view! {
        <div class="lane" data-lane=lane.id() class:active=move || viewer.lane.get() == lane>
            <span class="lane-name">{lane.word()}</span>
            <div
                class="lane-body"
                on:pointerdown=move |e: web_sys::PointerEvent| {
                    let step = e
                        .target()
                        .and_then(|t| t.dyn_into::<web_sys::Element>().ok())
                        .and_then(|el| el.get_attribute("data-step"))
                        .and_then(|s| s.parse::<usize>().ok());
                    if let Some(body) = e.current_target().and_then(|t| t.dyn_into::<web_sys::Element>().ok()) {
                        let _ = body.set_pointer_capture(e.pointer_id());
                    }
                    dragging.set_value(true);
                    seek_down(&e);
                    if step.is_some() {
                        viewer.select(step);
                    }
                }
                on:pointermove=move |e: web_sys::PointerEvent| {
                    if dragging.get_value() && e.buttons() & 1 == 1 {
                        seek_at(&e);
                    }
                }
                on:pointerup=move |_| dragging.set_value(false)
                on:pointercancel=move |_| dragging.set_value(false)
            >
                {ticks}
                {intervals}
                {move || (viewer.lane.get() == lane).then(|| view! {
                    <span class="cursor" style:left=cursor_left.clone() aria-hidden="true"></span>
                })}
            </div>
        </div>
    }
    .into_any()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(n: usize) -> protocol::Track {
        let mut b = protocol::Track::builder();
        for k in 0..n {
            b.push(k, k as f32 / 10.0, [0.0; 3], vec![]);
        }
        b.finish(&[])
    }

    #[test]
    fn times_are_shares_of_the_axis() {
        assert_eq!(percent(1.0, 4.0), "25.000%");
        assert_eq!(percent(9.0, 4.0), "100.000%");
        assert_eq!(percent(-1.0, 4.0), "0.000%");
        assert_eq!(percent(1.0, 0.0), "0.000%");
        assert_eq!(percent(f32::NAN, 4.0), "0.000%");
    }

    #[test]
    fn the_axis_is_the_longer_track() {
        let mut tracks = Tracks {
            camera: scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48),
            demo: Some(track(21)),
            execution: Some(track(41)),
            steps: vec![],
            notes: vec![],
            states: None,
        };
        assert!((axis_s(&tracks) - 4.0).abs() < 1e-6);
        tracks.execution = None;
        assert!((axis_s(&tracks) - 2.0).abs() < 1e-6);
        tracks.demo = Some(track(0));
        assert_eq!(axis_s(&tracks), 0.1, "an empty track still has an axis");
    }

    #[test]
    fn intervals_sit_at_their_times() {
        let t = track(21); // 0 s to 2 s
        assert_eq!(interval_place(&t, [5, 10], 4.0), Some(("12.500%".into(), "12.500%".into())));
        assert_eq!(interval_place(&t, [7, 7], 4.0), Some(("17.500%".into(), "0.000%".into())));
        assert_eq!(interval_place(&t, [10, 5], 4.0), None, "backwards");
        assert_eq!(interval_place(&t, [5, 21], 4.0), None, "past the track");
        assert_eq!(interval_place(&track(0), [0, 0], 4.0), None);
    }

    #[test]
    fn the_pointer_picks_the_frame_under_it() {
        let t = track(21); // 0 s to 2 s, on an axis of 4 s
        assert_eq!(frame_at(&t, 100.0, 100.0, 400.0, 4.0), 0);
        assert_eq!(frame_at(&t, 150.0, 100.0, 400.0, 4.0), 5);
        assert_eq!(frame_at(&t, 450.0, 100.0, 400.0, 4.0), 20, "past the track: its last frame");
        assert_eq!(frame_at(&t, 0.0, 100.0, 400.0, 4.0), 0, "left of the lane");
        assert_eq!(frame_at(&t, 150.0, 100.0, 0.0, 4.0), 0, "a lane without width");
        assert_eq!(frame_at(&t, f64::NAN, 100.0, 400.0, 4.0), 0);
        assert_eq!(frame_at(&track(0), 150.0, 100.0, 400.0, 4.0), 0);
    }
}
