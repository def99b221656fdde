#!/usr/bin/env bash
# Builds the app (app/build.sh), the proxy and the CLI (debug, exactly as the workspace's
# tests build them, so after CI's native tests nothing is rebuilt; the CLI records the demos
# the upload tests use), installs the e2e's npm dependencies if they are missing, and runs
# the browser tests (headless Debian Chromium at /usr/bin/chromium, or $CHROMIUM) against
# them. Extra arguments go to `node --test` (e.g. --test-name-pattern=mistakes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"

app/build.sh
cargo test --workspace --no-run --locked --quiet
bin="${CARGO_TARGET_DIR:-$root/target}/debug"
export PDDL_ART_PROXY="${PDDL_ART_PROXY:-$bin/pddl-art-proxy}"
export PDDL_ART_CLI="${PDDL_ART_CLI:-$bin/pddl-art}"

cd e2e
if [[ ! -d node_modules/playwright-core || ! -d node_modules/@axe-core/playwright ]]; then
  if [[ -f package-lock.json ]]; then
    npm ci --no-audit --no-fund
  else
    npm install --no-audit --no-fund
  fi
fi
node --test --test-concurrency=1 "$@" ./*.test.mjs
