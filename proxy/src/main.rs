//! `pddl-art-proxy`: the VLM proxy binary (reads keys from the environment, serves `app`).

use std::collections::BTreeMap;
use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::Context;
use clap::Parser;
use pddl_art_proxy::{AppState, Config, app, default_origins, model_route::offered_models};
use tracing_subscriber::filter::{LevelFilter, Targets};
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// Holds the VLM API keys and relays OpenAI-shaped chat requests to OpenAI, Anthropic,
/// Gemini and OpenAI-compatible servers. Keys come from OPENAI_API_KEY, ANTHROPIC_API_KEY,
/// GEMINI_API_KEY (and *_BASE_URL); PDDL_ART_PROXY_TOKEN sets a bearer token.
#[derive(Parser)]
#[command(name = "pddl-art-proxy", version)]
struct Args {
    /// Address to listen on (port 0 picks a free port; the bound address is printed).
    /// A host name is resolved: `localhost:8080` listens on loopback.
    #[arg(long, default_value = "127.0.0.1:8080", value_parser = pddl_art_proxy::config::parse_listen)]
    listen: SocketAddr,
    /// TOML file with more endpoints (`[[endpoint]]` name, base_url, key_env, models) and
    /// `[limits]`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// A web origin allowed to call the proxy from a browser (repeatable; default: the
    /// proxy's own origin).
    #[arg(long = "allow-origin")]
    allow_origin: Vec<String>,
    /// A folder with the browser app (index.html, worker.js, hashed .wasm/.js/.css and their
    /// .br/.gz variants) to serve beside the API; without it only the API is served.
    #[arg(long = "app-dir", value_name = "DIR")]
    app_dir: Option<PathBuf>,
    /// The SQLite file that keeps shared runs (POST /api/runs, /r/ID), created with its
    /// folder if missing [default: $XDG_DATA_HOME/pddl-art/runs.sqlite3, else
    /// $HOME/.local/share/pddl-art/runs.sqlite3].
    #[arg(long = "runs-db", value_name = "PATH", conflicts_with = "no_share")]
    runs_db: Option<PathBuf>,
    /// Turn sharing off: /api/runs and /r/ID answer 404 and no database is opened.
    #[arg(long = "no-share")]
    no_share: bool,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let filter = std::env::var("RUST_LOG")
        .ok()
        .and_then(|v| v.parse::<Targets>().ok())
        .unwrap_or_else(|| Targets::new().with_default(LevelFilter::INFO));
    tracing_subscriber::registry()
        .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr))
        .with(filter)
        .init();

    let env: BTreeMap<String, String> = std::env::vars().collect();
    let toml_text = match &args.config {
        Some(path) => Some(
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?,
        ),
        None => None,
    };
    let mut config = Config::from_sources(&env, toml_text.as_deref())?;
    config.app_dir = args.app_dir;
    config.runs_db = match (args.no_share, args.runs_db) {
        (true, _) => None,
        (false, Some(path)) => Some(path),
        // Without a home there is no default place: the proxy serves, without sharing.
        (false, None) => pddl_art_proxy::runs_store::default_path(&env)
            .inspect_err(|error| tracing::warn!("{error}; sharing is disabled"))
            .ok(),
    };
    config.check_listen(args.listen)?;
    for note in &config.notes {
        tracing::info!("{note}");
    }
    let listener = tokio::net::TcpListener::bind(args.listen)
        .await
        .with_context(|| format!("binding {}", args.listen))?;
    let addr = listener.local_addr()?;
    let origins =
        if args.allow_origin.is_empty() { default_origins(addr) } else { args.allow_origin };
    let offered = offered_models(&config);
    if offered.is_empty() {
        tracing::warn!(
            "no provider is configured: set OPENAI_API_KEY, ANTHROPIC_API_KEY, GEMINI_API_KEY or OPENAI_BASE_URL"
        );
    }
    tracing::info!(offered = ?offered, origins = ?origins, token = config.token.is_some(), "starting");
    let state = AppState::new(config, &origins)?;
    if let Some(files) = state.app_files() {
        tracing::info!(app_dir = %files.root().display(), "serving the app's files");
    }
    match state.runs() {
        Some(runs) => tracing::info!(runs_db = %runs.path().display(), "keeping shared runs"),
        None => tracing::info!("sharing is disabled"),
    }

    let mut stdout = std::io::stdout();
    writeln!(stdout, "pddl-art-proxy listening on http://{addr}")?;
    stdout.flush()?;

    let limits = state.config().limits.clone();
    pddl_art_proxy::serve::serve(listener, app(state), &limits, async {
        let _ = tokio::signal::ctrl_c().await;
    })
    .await?;
    Ok(())
}
