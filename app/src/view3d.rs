//! The 3D view: the renderer crate on a WebGL2 canvas on the page's thread, drawing the
//! shown track's frame at the timeline's cursor with the end effector's path and the
//! selected action's objects highlighted. Drag to orbit, wheel to zoom, Shift-drag or
//! right-drag to pan. The canvas is sized to its box at the device pixel ratio, redrawn
//! only when something it shows changes (one draw per animation frame at most), and a lost
//! WebGL context is survived by making a new renderer when the context is restored.

use leptos::prelude::*;
use protocol::track::is_drawable;
use protocol::{Track, Tracks};
use scene::{Pose, Primitive, Scene, Shape};

use crate::orbit::Orbit;
use crate::playback::Lane;
use crate::viewer::Viewer;

/// The highlight colour of the selected action's objects.
const HIGHLIGHT_RGB: [f32; 3] = [1.0, 0.62, 0.05];
/// The end effector's path: past and future positions, and the sphere size.
const PATH_PAST_RGB: [f32; 3] = [0.10, 0.30, 0.85];
const PATH_FUTURE_RGB: [f32; 3] = [0.55, 0.70, 0.95];
const PATH_RADIUS_M: f32 = 0.006;
/// The most spheres drawn along the path.
const PATH_MAX_POINTS: usize = 160;

/// Where the view's renderer stands, in words for the page.
#[derive(Clone, Debug, PartialEq)]
pub enum ViewStatus {
    /// WebGL2 is being set up.
    Starting,
    /// Drawing with the adapter named.
    Ready(String),
    /// The WebGL context was lost; waiting for the browser to restore it.
    Lost,
    /// No renderer: why.
    Failed(String),
}

/// Whether a primitive's label names one of `objects` (a door is `<place> door`).
fn is_about(label: Option<&str>, objects: &[&str]) -> bool {
    let Some(label) = label else { return false };
    objects.iter().any(|o| {
        label.eq_ignore_ascii_case(o)
            || label.strip_suffix(" door").is_some_and(|place| place.eq_ignore_ascii_case(o))
    })
}

fn tint(rgba: [f32; 4]) -> [f32; 4] {
    let mix = |c: f32, h: f32| c * 0.35 + h * 0.65;
    [
        mix(rgba[0], HIGHLIGHT_RGB[0]),
        mix(rgba[1], HIGHLIGHT_RGB[1]),
        mix(rgba[2], HIGHLIGHT_RGB[2]),
        rgba[3],
    ]
}

/// The scene the view draws: `track`'s frame `frame` seen by `camera`, the primitives of
/// `highlighted` objects tinted, and the end effector's path as small spheres (darker up
/// to the cursor). None past the track's end.
pub fn compose(
    track: &Track,
    frame: usize,
    camera: scene::Camera,
    highlighted: &[&str],
) -> Option<Scene> {
    let mut scene = track.scene_at(frame, camera)?;
    // What the renderer would refuse (a size or pose that is not a number) is left out,
    // so one odd primitive never blanks the view.
    scene.objects.retain(is_drawable);
    for p in &mut scene.objects {
        if is_about(p.label.as_deref(), highlighted) {
            p.color_rgba = tint(p.color_rgba);
        }
    }
    let n = track.ee_path_m.len();
    let stride = n.div_ceil(PATH_MAX_POINTS).max(1);
    for (k, at) in track.ee_path_m.iter().enumerate().step_by(stride) {
        if !at.iter().all(|x| x.is_finite()) {
            continue;
        }
        let rgb = if k <= frame { PATH_PAST_RGB } else { PATH_FUTURE_RGB };
        scene.objects.push(
            Primitive::new(
                Shape::Sphere { radius_m: PATH_RADIUS_M },
                Pose::from_translation(*at),
                rgb,
            )
            .with_label("end-effector path"),
        );
    }
    Some(scene)
}

/// The objects of step `selected` of `tracks` (its arguments).
fn highlighted(tracks: &Tracks, selected: Option<usize>) -> Vec<String> {
    selected
        .and_then(|k| tracks.steps.get(k))
        .map(|s| s.arguments().into_iter().map(str::to_owned).collect())
        .unwrap_or_default()
}

/// The scene for the viewer's current state and an image of `size_px`.
fn current_scene(viewer: Viewer, orbit: Orbit, size_px: (u32, u32)) -> Option<Scene> {
    viewer.tracks.with_untracked(|tracks| {
        let tracks = tracks.as_ref()?;
        let lane: Lane = viewer.lane.get_untracked();
        let track = lane.track(tracks)?;
        let objects = highlighted(tracks, viewer.selected.get_untracked());
        let names: Vec<&str> = objects.iter().map(String::as_str).collect();
        compose(track, viewer.frame.get_untracked(), orbit.camera(size_px.0, size_px.1), &names)
    })
}

/// The 3D view.
#[component]
pub fn View3d(
    /// The viewer's state.
    viewer: Viewer,
) -> impl IntoView {
    let status = RwSignal::new(ViewStatus::Starting);
    let orbit = RwSignal::new(None::<Orbit>);
    let size_px = RwSignal::new((0u32, 0u32));
    let drawn = RwSignal::new(0u64);
    let canvas_ref = NodeRef::<leptos::html::Canvas>::new();
    // A new run's tracks: back to the scene file's camera.
    Effect::new(move |_| {
        let camera = viewer.tracks.with(|t| t.as_ref().map(|t| t.camera));
        orbit.set(camera.as_ref().map(Orbit::of_camera));
    });
    // Save PNG: each press asks the next draw for a picture of the canvas.
    let snapshot = RwSignal::new(0u64);
    gpu::mount(viewer, canvas_ref, status, orbit, size_px, drawn, snapshot);

    let message = move || match (status.get(), viewer.tracks.with(Option::is_some)) {
        (ViewStatus::Failed(reason), _) => Some(format!("The 3D view cannot draw: {reason}")),
        (ViewStatus::Lost, _) => {
            Some("The graphics context was lost; waiting for the browser to restore it…".into())
        }
        (ViewStatus::Starting, _) => Some("Starting WebGL2…".into()),
        (ViewStatus::Ready(_), false) => Some(viewer.waiting.get().unwrap_or_else(|| {
            "Run a task: its demonstration and the final plan's execution appear here.".into()
        })),
        (ViewStatus::Ready(_), true) => None,
    };
    let label = move || {
        let what = viewer.lane.get().word();
        let step = viewer.tracks.with(|t| {
            let t = t.as_ref()?;
            let s = t.steps.get(viewer.selected.get()?)?;
            Some(format!("; highlighted: the objects of {}", s.step))
        });
        format!(
            "3D view of the {} at frame {}{}",
            what.to_lowercase(),
            viewer.frame.get() + 1,
            step.unwrap_or_default()
        )
    };
    let renderer_name = move || match status.get() {
        ViewStatus::Ready(name) => name,
        _ => String::new(),
    };
    let reset = move |_| {
        let camera = viewer.tracks.with_untracked(|t| t.as_ref().map(|t| t.camera));
        orbit.set(camera.as_ref().map(Orbit::of_camera));
    };
    view! {
        <div class="view3d">
            <canvas
                id="view3d-canvas"
                node_ref=canvas_ref
                role="img"
                aria-label=label
                data-renderer=renderer_name
                data-drawn=move || drawn.get().to_string()
                data-status=move || match status.get() {
                    ViewStatus::Starting => "starting",
                    ViewStatus::Ready(_) => "ready",
                    ViewStatus::Lost => "lost",
                    ViewStatus::Failed(_) => "failed",
                }
            ></canvas>
            {move || message().map(|m| view! { <p class="view3d-message" role="status">{m}</p> })}
            <div class="view3d-tools">
                <button type="button" id="view3d-reset" on:click=reset
                    disabled=move || viewer.tracks.with(Option::is_none)>
                    "Reset camera"
                </button>
                <button type="button" id="view3d-png" on:click=move |_| snapshot.update(|n| *n += 1)
                    disabled=move || viewer.tracks.with(Option::is_none)
                    || !matches!(status.get(), ViewStatus::Ready(_))>
                    "Save PNG"
                </button>
                <span class="hint">"Drag: orbit · wheel: zoom · Shift-drag or right-drag: pan"</span>
            </div>
        </div>
    }
}

/// The WebGL2 side (the browser only; natively the view only compiles).
#[cfg(target_arch = "wasm32")]
mod gpu {
    use std::cell::RefCell;
    use std::rc::Rc;

    use leptos::prelude::*;
    use render::Renderer;
    use wasm_bindgen::JsCast;
    use wasm_bindgen::closure::Closure;

    use super::{Orbit, ViewStatus, current_scene};
    use crate::viewer::{Viewer, measure_drawn};

    /// What the view keeps between draws.
    #[derive(Default)]
    struct Gl {
        renderer: Option<Renderer>,
        /// A draw is scheduled for the next animation frame.
        pending: bool,
        /// Increments with each renderer made, so a late one of a lost context is dropped.
        generation: u64,
        /// The pointer's last position while dragging, and whether it pans.
        drag: Option<(i32, i32, bool)>,
        /// The canvas, once mounted (a PNG is taken of it right after a draw).
        canvas: Option<web_sys::HtmlCanvasElement>,
        /// The next draw saves a PNG.
        snapshot: bool,
    }

    type Shared = Rc<RefCell<Gl>>;

    /// Sets up the canvas once it is mounted: the renderer, its size, the pointer, and the
    /// redraws.
    pub fn mount(
        viewer: Viewer,
        canvas_ref: NodeRef<leptos::html::Canvas>,
        status: RwSignal<ViewStatus>,
        orbit: RwSignal<Option<Orbit>>,
        size_px: RwSignal<(u32, u32)>,
        drawn: RwSignal<u64>,
        snapshot: RwSignal<u64>,
    ) {
        let gl: Shared = Rc::default();
        let listeners: StoredValue<Vec<Listener>, LocalStorage> = StoredValue::new_local(vec![]);
        let observer: StoredValue<Option<web_sys::ResizeObserver>, LocalStorage> =
            StoredValue::new_local(None);
        let schedule = {
            let gl = gl.clone();
            Rc::new(move || schedule_draw(&gl, viewer, status, orbit, size_px, drawn))
        };
        // Redraw when anything shown changes.
        {
            let schedule = schedule.clone();
            Effect::new(move |_| {
                viewer.tracks.track();
                viewer.lane.track();
                viewer.frame.track();
                viewer.selected.track();
                orbit.track();
                size_px.track();
                if matches!(status.get(), ViewStatus::Ready(_)) {
                    schedule();
                }
            });
        }
        // Save PNG: the next draw's picture (the drawing buffer is gone once the frame is
        // shown, so it is read right after the draw).
        {
            let schedule = schedule.clone();
            let gl = gl.clone();
            Effect::new(move |previous: Option<u64>| {
                let n = snapshot.get();
                if previous.is_some_and(|p| p != n) {
                    gl.borrow_mut().snapshot = true;
                    schedule();
                }
                n
            });
        }
        let mounted = StoredValue::new(false);
        Effect::new(move |_| {
            let Some(canvas) = canvas_ref.get() else { return };
            if mounted.get_value() {
                return;
            }
            mounted.set_value(true);
            let canvas: web_sys::HtmlCanvasElement = canvas;
            gl.borrow_mut().canvas = Some(canvas.clone());
            observer.set_value(observe_size(&canvas, size_px));
            listeners.set_value(pointer_and_context(&canvas, gl.clone(), status, orbit, size_px));
            start_renderer(canvas, gl.clone(), status);
        });
        on_cleanup(move || {
            observer.update_value(|o| {
                if let Some(o) = o.take() {
                    o.disconnect();
                }
            });
            listeners.update_value(|l| l.clear());
        });
    }

    /// An event listener, removed when dropped.
    struct Listener {
        target: web_sys::EventTarget,
        name: &'static str,
        callback: Closure<dyn FnMut(web_sys::Event)>,
    }

    impl Drop for Listener {
        fn drop(&mut self) {
            let _ = self.target.remove_event_listener_with_callback(
                self.name,
                self.callback.as_ref().unchecked_ref(),
            );
        }
    }

    fn listen(
        target: &web_sys::EventTarget,
        name: &'static str,
        passive: bool,
        f: impl FnMut(web_sys::Event) + 'static,
    ) -> Option<Listener> {
        let callback = Closure::<dyn FnMut(web_sys::Event)>::new(f);
        let options = web_sys::AddEventListenerOptions::new();
        options.set_passive(passive);
        target
            .add_event_listener_with_callback_and_add_event_listener_options(
                name,
                callback.as_ref().unchecked_ref(),
                &options,
            )
            .ok()?;
        Some(Listener { target: target.clone(), name, callback })
    }

    fn start_renderer(
        canvas: web_sys::HtmlCanvasElement,
        gl: Shared,
        status: RwSignal<ViewStatus>,
    ) {
        let generation = {
            let mut g = gl.borrow_mut();
            g.renderer = None;
            g.generation += 1;
            g.generation
        };
        status.set(ViewStatus::Starting);
        leptos::task::spawn_local(async move {
            match Renderer::from_canvas(canvas).await {
                Ok(renderer) => {
                    let name = renderer.adapter_summary();
                    let mut g = gl.borrow_mut();
                    if g.generation != generation {
                        return;
                    }
                    g.renderer = Some(renderer);
                    drop(g);
                    crate::link::mark("pddl-art:view3d-ready");
                    status.set(ViewStatus::Ready(name));
                }
                Err(e) => status.set(ViewStatus::Failed(e.to_string())),
            }
        });
    }

    fn device_pixel_ratio() -> f64 {
        web_sys::window().map_or(1.0, |w| w.device_pixel_ratio()).clamp(0.5, 4.0)
    }

    /// Follows the canvas's box: its size in device pixels.
    fn observe_size(
        canvas: &web_sys::HtmlCanvasElement,
        size_px: RwSignal<(u32, u32)>,
    ) -> Option<web_sys::ResizeObserver> {
        let measure = {
            let canvas = canvas.clone();
            move || {
                // The content box (no border), in device pixels.
                let dpr = device_pixel_ratio();
                let px = |css: i32| (f64::from(css) * dpr).round().clamp(1.0, 4096.0) as u32;
                let size = (px(canvas.client_width()), px(canvas.client_height()));
                if size_px.get_untracked() != size {
                    size_px.set(size);
                }
            }
        };
        measure();
        let callback =
            Closure::<dyn FnMut(js_sys::Array)>::new(move |_entries: js_sys::Array| measure());
        let observer = web_sys::ResizeObserver::new(callback.as_ref().unchecked_ref()).ok()?;
        observer.observe(canvas);
        // The observer lives as long as the page's view; its callback with it.
        callback.forget();
        Some(observer)
    }

    fn schedule_draw(
        gl: &Shared,
        viewer: Viewer,
        status: RwSignal<ViewStatus>,
        orbit: RwSignal<Option<Orbit>>,
        size_px: RwSignal<(u32, u32)>,
        drawn: RwSignal<u64>,
    ) {
        {
            let mut g = gl.borrow_mut();
            if g.pending {
                return;
            }
            g.pending = true;
        }
        let gl = gl.clone();
        request_animation_frame(move || {
            gl.borrow_mut().pending = false;
            let (Some(orbit), size) = (orbit.get_untracked(), size_px.get_untracked()) else {
                return;
            };
            if size.0 == 0 || size.1 == 0 {
                return;
            }
            let Some(scene) = current_scene(viewer, orbit, size) else { return };
            let mut g = gl.borrow_mut();
            let Some(renderer) = g.renderer.as_mut() else { return };
            match renderer.draw_to_canvas(&scene) {
                Ok(()) => {
                    if std::mem::take(&mut g.snapshot)
                        && let Some(canvas) = &g.canvas
                    {
                        save_png(canvas);
                    }
                    drop(g);
                    measure_drawn();
                    drawn.update(|n| *n += 1);
                }
                Err(e) => {
                    // A lost context is said by its own event; anything else is shown.
                    g.renderer = None;
                    drop(g);
                    status.set(ViewStatus::Failed(e.to_string()));
                }
            }
        });
    }

    /// Downloads the canvas's picture as `pddl-art-view.png` (read now, encoded later).
    fn save_png(canvas: &web_sys::HtmlCanvasElement) {
        let saved = Closure::once_into_js(move |blob: Option<web_sys::Blob>| {
            let Some(url) = blob.and_then(|b| web_sys::Url::create_object_url_with_blob(&b).ok())
            else {
                return;
            };
            let anchor = document()
                .create_element("a")
                .ok()
                .and_then(|a| a.dyn_into::<web_sys::HtmlElement>().ok());
            if let Some(a) = anchor {
                let _ = a.set_attribute("href", &url);
                let _ = a.set_attribute("download", "pddl-art-view.png");
                a.click();
            }
            set_timeout(move || crate::link::revoke(&url), std::time::Duration::from_secs(60));
        });
        let _ = canvas.to_blob(saved.unchecked_ref());
    }

    /// Orbit, zoom and pan with the pointer; the WebGL context's loss and restoration.
    fn pointer_and_context(
        canvas: &web_sys::HtmlCanvasElement,
        gl: Shared,
        status: RwSignal<ViewStatus>,
        orbit: RwSignal<Option<Orbit>>,
        size_px: RwSignal<(u32, u32)>,
    ) -> Vec<Listener> {
        let target: &web_sys::EventTarget = canvas.as_ref();
        let mut out = Vec::new();
        let down = {
            let gl = gl.clone();
            let canvas = canvas.clone();
            move |e: web_sys::Event| {
                let Some(e) = e.dyn_ref::<web_sys::PointerEvent>() else { return };
                let pan = e.shift_key() || e.button() == 2 || e.button() == 1;
                gl.borrow_mut().drag = Some((e.client_x(), e.client_y(), pan));
                let _ = canvas.set_pointer_capture(e.pointer_id());
                e.prevent_default();
            }
        };
        let moved = {
            let gl = gl.clone();
            move |e: web_sys::Event| {
                let Some(e) = e.dyn_ref::<web_sys::PointerEvent>() else { return };
                let mut g = gl.borrow_mut();
                let Some((x, y, pan)) = g.drag else { return };
                let (nx, ny) = (e.client_x(), e.client_y());
                g.drag = Some((nx, ny, pan));
                drop(g);
                let (dx, dy) = ((nx - x) as f32, (ny - y) as f32);
                if dx == 0.0 && dy == 0.0 {
                    return;
                }
                let dpr = device_pixel_ratio() as f32;
                let height = size_px.get_untracked().1;
                orbit.update(|o| {
                    if let Some(o) = o {
                        *o = if pan {
                            o.panned(dx * dpr, dy * dpr, height)
                        } else {
                            o.rotated(dx, dy)
                        };
                    }
                });
            }
        };
        let up = {
            let gl = gl.clone();
            move |_e: web_sys::Event| gl.borrow_mut().drag = None
        };
        let wheel = move |e: web_sys::Event| {
            let Some(e) = e.dyn_ref::<web_sys::WheelEvent>() else { return };
            if orbit.get_untracked().is_none() {
                return;
            }
            e.prevent_default();
            let scale = match e.delta_mode() {
                1 => 16.0,
                2 => 400.0,
                _ => 1.0,
            };
            let delta = (e.delta_y() * scale) as f32;
            orbit.update(|o| {
                if let Some(o) = o {
                    *o = o.zoomed(delta);
                }
            });
        };
        let lost = {
            let gl = gl.clone();
            move |e: web_sys::Event| {
                // Without preventDefault the browser never restores the context.
                e.prevent_default();
                let mut g = gl.borrow_mut();
                g.renderer = None;
                g.generation += 1;
                drop(g);
                status.set(ViewStatus::Lost);
            }
        };
        let restored = {
            let gl = gl.clone();
            let canvas = canvas.clone();
            move |_e: web_sys::Event| start_renderer(canvas.clone(), gl.clone(), status)
        };
        let context_menu = |e: web_sys::Event| e.prevent_default();
        out.extend(listen(target, "pointerdown", false, down));
        out.extend(listen(target, "pointermove", true, moved));
        out.extend(listen(target, "pointerup", true, up.clone()));
        out.extend(listen(target, "pointercancel", true, up));
        out.extend(listen(target, "wheel", false, wheel));
        out.extend(listen(target, "contextmenu", false, context_menu));
        out.extend(listen(target, "webglcontextlost", false, lost));
        out.extend(listen(target, "webglcontextrestored", true, restored));
        out
    }
}

/// Natively the view only compiles (the page's model is tested natively).
#[cfg(not(target_arch = "wasm32"))]
mod gpu {
    use leptos::prelude::*;

    use super::{Orbit, ViewStatus};
    use crate::viewer::Viewer;

    /// Nothing to draw with outside a browser.
    pub fn mount(
        _viewer: Viewer,
        _canvas_ref: NodeRef<leptos::html::Canvas>,
        status: RwSignal<ViewStatus>,
        _orbit: RwSignal<Option<Orbit>>,
        _size_px: RwSignal<(u32, u32)>,
        _drawn: RwSignal<u64>,
        _snapshot: RwSignal<u64>,
    ) {
        status.set(ViewStatus::Failed("the 3D view draws in a browser only".into()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(label: &str) -> Primitive {
        Primitive::new(
            Shape::Box { half_extents_m: [0.1; 3] },
            Pose::from_translation([0.0; 3]),
            [0.2; 3],
        )
        .with_label(label)
    }

    fn track() -> Track {
        let mut b = Track::builder();
        for k in 0..400 {
            let x = k as f32 * 0.001;
            b.push(
                k,
                k as f32 / 15.0,
                [x, 0.0, 0.5],
                vec![cube("cup"), cube("cabinet door"), cube("table")],
            );
        }
        b.finish(&[])
    }

    fn camera() -> scene::Camera {
        scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48)
    }

    #[test]
    fn the_selected_actions_objects_are_tinted_and_the_path_is_drawn() {
        let scene = compose(&track(), 10, camera(), &["cup", "cabinet"]).unwrap();
        let tinted: Vec<bool> =
            scene.objects[..3].iter().map(|p| p.color_rgba != cube("x").color_rgba).collect();
        assert_eq!(tinted, [true, true, false]);
        let path: Vec<&Primitive> = scene.objects[3..].iter().collect();
        assert!(
            path.len() <= PATH_MAX_POINTS && path.len() >= PATH_MAX_POINTS / 2,
            "{}",
            path.len()
        );
        assert!(path.iter().all(|p| p.label.as_deref() == Some("end-effector path")));
        assert_eq!(path[0].color_rgba[..3], PATH_PAST_RGB);
        assert_eq!(path.last().unwrap().color_rgba[..3], PATH_FUTURE_RGB);
        assert!(compose(&track(), 400, camera(), &[]).is_none());
        assert!(render_free_checks(&scene));
    }

    /// The scene is drawable: every primitive's pose is finite.
    fn render_free_checks(scene: &Scene) -> bool {
        scene.objects.iter().all(|p| p.world_from_shape.translation_m.iter().all(|x| x.is_finite()))
    }

    #[test]
    fn labels_match_objects_and_their_doors_only() {
        assert!(is_about(Some("Cup"), &["cup"]));
        assert!(is_about(Some("cabinet door"), &["cabinet"]));
        assert!(!is_about(Some("cupboard"), &["cup"]));
        assert!(!is_about(None, &["cup"]));
        assert!(!is_about(Some("cup"), &[]));
    }
}
