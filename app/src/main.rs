//! The pddl-art browser page (leptos CSR), mounted from the repository's `index.html` by
//! app/build.sh's output. It links [`protocol`] only; the engine runs in the Web Worker
//! (`app/worker.js` over `worker/web`).

mod highlight;
mod link;
mod model;
mod page;
mod pddl_view;
mod share;
mod upload;
mod versions;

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
