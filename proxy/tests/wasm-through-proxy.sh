#!/usr/bin/env bash
# The engine's HTTP client in headless Chromium through the real pddl-art-proxy to a fake
# upstream: builds and starts the fake upstream (proxy/examples/fake_upstream.rs, all three
# provider formats) and the proxy on free loopback ports, with fake keys, a bearer token and
# the test page's origin allowed, then runs vlm-http's browser tests (worker/vlm-http/tests/web.rs)
# with PDDL_ART_TEST_PROXY_URL set, and stops both servers. Extra arguments go to both cargo
# commands (e.g. --locked). Needs chromium, chromedriver and wasm-bindgen-test-runner
# (.ci/setup installs them). Nothing leaves 127.0.0.1.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"

# shellcheck source=proxy/tests/servers.sh
source proxy/tests/servers.sh

# A loopback port nothing listens on (the test page's; the runner binds it itself).
free_port() {
  local port
  for _ in $(seq 1 100); do
    port=$((20000 + RANDOM % 40000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
      echo "$port"
      return 0
    fi
  done
  echo "error: no free port found" >&2
  return 1
}

# The proxy and the fake upstream as the workspace's tests build them (after `cargo test
# --workspace` nothing is rebuilt).
cargo test --workspace --no-run "$@"
bin="${CARGO_TARGET_DIR:-target}/debug"

"$bin/examples/fake_upstream" >"$work/upstream.out" 2>"$work/upstream.log" &
pids+=($!)
upstream="$(listening_url "$work/upstream.out" "${pids[-1]}")"

page_port="$(free_port)"
token="wasm-test-$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')"
env -i PATH="$PATH" RUST_LOG=info \
  PDDL_ART_PROXY_TOKEN="$token" \
  OPENAI_API_KEY=sk-fake-openai-wasm-test OPENAI_BASE_URL="$upstream/v1" \
  ANTHROPIC_API_KEY=sk-ant-fake-wasm-test ANTHROPIC_BASE_URL="$upstream" \
  GEMINI_API_KEY=fake-gemini-wasm-test GEMINI_BASE_URL="$upstream" \
  "$bin/pddl-art-proxy" --listen 127.0.0.1:0 --allow-origin "http://127.0.0.1:$page_port" \
  >"$work/proxy.out" 2>"$work/proxy.log" &
pids+=($!)
proxy="$(listening_url "$work/proxy.out" "${pids[-1]}")"
echo "wasm-through-proxy: fake upstream $upstream, proxy $proxy, test page http://127.0.0.1:$page_port"

PDDL_ART_TEST_PROXY_URL="$proxy" PDDL_ART_TEST_PROXY_TOKEN="$token" \
  WASM_BINDGEN_TEST_ADDRESS="127.0.0.1:$page_port" \
  cargo test -p vlm-http --target wasm32-unknown-unknown "$@"

# The page's calls went through the proxy (not skipped for want of the URL).
grep -q "chat stream finished" "$work/proxy.log" || {
  echo "error: the browser tests did not reach the proxy" >&2
  exit 1
}
echo "wasm-through-proxy: ok"
