//! The pddl-art browser page (leptos CSR), mounted from the repository's `index.html` by
//! app/build.sh's output. It links [`protocol`], `scene` and `render` (the 3D view on a
//! WebGL2 canvas) only; the engine runs in the Web Worker (`app/worker.js` over
//! `worker/web`), and frames' poses travel as data.

mod highlight;
mod link;
mod model;
// The list is fetched in the browser only.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
mod models;
// Natively the page only compiles, and the 3D view's drawing path (the camera control, the
// scene it composes) is the browser's alone: it would read as dead code there.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
mod orbit;
mod page;
mod painter;
mod pddl_view;
mod playback;
mod predicates;
mod share;
mod state_view;
mod timeline;
mod upload;
mod versions;
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
mod view3d;
mod viewer;

#[cfg(target_arch = "wasm32")]
fn main() {
    link::mark("pddl-art:page-start");
    if let Some(boot) = leptos::prelude::document().get_element_by_id("boot") {
        boot.remove();
    }
    leptos::mount::mount_to_body(page::App);
}

/// Natively the page only compiles (for clippy and the model's tests): it runs in a browser.
#[cfg(not(target_arch = "wasm32"))]
#[allow(clippy::print_stderr)] // The one line a native run can say.
fn main() {
    let _mount = page::App;
    eprintln!("the pddl-art page runs in a browser: build it with app/build.sh");
    std::process::exit(2);
}
