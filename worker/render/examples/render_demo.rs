//! Renders the table-top test scene to a PNG: `cargo run -p render --example render_demo -- out.png [WIDTH HEIGHT]`.

#[cfg(target_arch = "wasm32")]
fn main() {
    // The demo writes a file, so it only does something natively.
}

#[cfg(not(target_arch = "wasm32"))]
#[allow(clippy::print_stdout)]
fn main() -> anyhow::Result<()> {
    use std::time::Instant;

    use anyhow::{Context, bail};

    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        bail!("usage: render_demo OUT.png [WIDTH HEIGHT]");
    };
    let width_px: u32 = args.next().map_or(Ok(512), |w| w.parse()).context("WIDTH")?;
    let height_px: u32 = args.next().map_or(Ok(384), |h| h.parse()).context("HEIGHT")?;

    let started = Instant::now();
    let mut renderer = render::Renderer::new_headless()?;
    let created_secs = started.elapsed().as_secs_f64();
    let scene = test_support::table_top_scene(width_px, height_px);

    let started = Instant::now();
    let image = renderer.render(&scene)?;
    let first_secs = started.elapsed().as_secs_f64();
    let started = Instant::now();
    renderer.render(&scene)?;
    let second_secs = started.elapsed().as_secs_f64();

    std::fs::write(&path, image.to_png()?).with_context(|| format!("writing {path}"))?;
    println!("adapter: {}", renderer.adapter_summary());
    println!("samples per pixel: {}", renderer.sample_count());
    println!(
        "device {:.0} ms, first render {:.0} ms, second render {:.0} ms",
        created_secs * 1e3,
        first_secs * 1e3,
        second_secs * 1e3
    );
    println!("wrote {path} ({width_px}x{height_px})");
    Ok(())
}
