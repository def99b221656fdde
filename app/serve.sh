#!/usr/bin/env bash
# The app on a fresh machine, in one command: installs what is missing (the wasm target,
# wasm-bindgen-cli at the Cargo.lock version, wasm-opt from npm `binaryen`), builds the app
# in release (app/build.sh), builds the proxy, and serves the app with it on
# http://127.0.0.1:8080 (or PDDL_ART_LISTEN). No API key is needed: the offline provider is
# the default; with OPENAI_API_KEY, ANTHROPIC_API_KEY or GEMINI_API_KEY set, the proxy
# offers those models too.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"

app/build.sh
cargo build --release -p pddl-art-proxy
exec target/release/pddl-art-proxy --app-dir dist --listen "${PDDL_ART_LISTEN:-127.0.0.1:8080}"
