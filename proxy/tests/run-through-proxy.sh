#!/usr/bin/env bash
# `pddl-art run` with a model provider, end to end through the real pddl-art-proxy, the way a
# user with a key runs it (`pddl-art run check-oil --provider anthropic/claude-sonnet-4-5`),
# with the upstream replaced by a fake model on loopback (proxy/examples/fake_model.rs, test
# data): the fake answers each question with the built-in provider's reply for that stage,
# taken from an offline run of the same task, in Anthropic's wire format. Checks that the
# model run finds the offline run's plan, that frames reached the "model" as images, and that
# the fake key never reaches the engine's outputs. Then the same for the text-only NL2PLAN
# baseline (`--method nl2plan`, OpenAI's wire format), from its scripted fixture's run. Extra arguments go to cargo (e.g.
# --locked). Needs a renderer (Mesa's lavapipe in CI). Nothing leaves 127.0.0.1.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"

# shellcheck source=proxy/tests/servers.sh
source proxy/tests/servers.sh

# The binaries and examples as the workspace's tests build them (after `cargo test
# --workspace` nothing is rebuilt; building single packages would unify other features).
cargo test --workspace --no-run "$@"
bin="${CARGO_TARGET_DIR:-target}/debug"
task=check-oil

# The offline run whose replies the fake model gives.
"$bin/pddl-art" run "$task" --seed 0 --out "$work/offline" >"$work/offline.out" 2>"$work/offline.log"

"$bin/examples/fake_model" "$work/offline/run.json" >"$work/model.out" 2>"$work/model.log" &
model_pid=$!
pids+=("$model_pid")
model="$(listening_url "$work/model.out" "$model_pid")"

# NL2PLAN's scripted run (test data), whose replies a second fake model gives.
"$bin/pddl-art" run "$task" --seed 0 --method nl2plan \
  --provider scripted:worker/pipeline/tests/fixtures/nl2plan-check-oil.json \
  --out "$work/nl2plan-scripted" >"$work/nl2plan-scripted.out" 2>"$work/nl2plan-scripted.log"
"$bin/examples/fake_model" "$work/nl2plan-scripted/run.json" >"$work/text-model.out" 2>"$work/text-model.log" &
text_model_pid=$!
pids+=("$text_model_pid")
text_model="$(listening_url "$work/text-model.out" "$text_model_pid")"

key="sk-ant-FAKE-run-through-proxy-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
env -i PATH="$PATH" RUST_LOG=info \
  ANTHROPIC_API_KEY="$key" ANTHROPIC_BASE_URL="$model" \
  OPENAI_API_KEY="$key" OPENAI_BASE_URL="$text_model/v1" \
  "$bin/pddl-art-proxy" --listen 127.0.0.1:0 >"$work/proxy.out" 2>"$work/proxy.log" &
pids+=($!)
proxy="$(listening_url "$work/proxy.out" "${pids[-1]}")"
echo "run-through-proxy: fake model $model, proxy $proxy"

"$bin/pddl-art" run "$task" --seed 0 --provider anthropic/claude-sonnet-4-5 \
  --base-url "$proxy/v1" --out "$work/model-run" >"$work/run.out" 2>"$work/run.log"

# The same plan as offline, found through the proxy and the "model".
diff "$work/offline/plan" "$work/model-run/plan"
grep -q '"provider": "anthropic/claude-sonnet-4-5 via' "$work/model-run/run.json" || {
  echo "error: the record does not name the model provider" >&2
  exit 1
}
# The key stays in the proxy.
if grep -rq "$key" "$work/model-run" "$work/run.out" "$work/run.log"; then
  echo "error: the API key reached the engine's outputs" >&2
  exit 1
fi
kill "$model_pid"
wait "$model_pid" 2>/dev/null || true
pids=("${pids[@]:1}")
grep -q "^stage generate: 1 request(s), [1-9][0-9]* image(s)" "$work/model.out" || {
  echo "error: the draft question did not reach the model with frames" >&2
  cat "$work/model.out" >&2
  exit 1
}
grep -q "^stage evaluate_predicates: [1-9]" "$work/model.out" || {
  echo "error: no predicate question reached the model" >&2
  exit 1
}
sed -n '2,$p' "$work/model.out"

# The bench with a model provider: predicate evaluation sees the execution's frames as well
# as the demo's (4 images per question: demo before and after, execution before and after).
"$bin/examples/fake_model" "$work/offline/run.json" "${model##*:}" >"$work/bench-model.out" 2>"$work/bench-model.log" &
model_pid=$!
pids=("$model_pid" "${pids[@]}")
listening_url "$work/bench-model.out" "$model_pid" >/dev/null
"$bin/pddl-art" bench --tasks "$task" --methods pddl-art --trials 1 --provider anthropic/claude-sonnet-4-5 \
  --base-url "$proxy/v1" --out "$work/bench" >"$work/bench.out" 2>"$work/bench.log"
kill "$model_pid"
wait "$model_pid" 2>/dev/null || true
pids=("${pids[@]:1}")
read -r asked shown < <(sed -n 's/^stage evaluate_predicates: \([0-9]*\) request(s), \([0-9]*\) image(s)$/\1 \2/p' "$work/bench-model.out")
if [ -z "${asked:-}" ] || [ "$asked" -eq 0 ] || [ "$shown" -ne $((4 * asked)) ]; then
  echo "error: the bench's predicate questions did not carry the demo's and the execution's frames (${asked:-0} questions, ${shown:-0} images)" >&2
  cat "$work/bench-model.out" "$work/bench.log" >&2
  exit 1
fi
echo "run-through-proxy: bench: $asked predicate question(s) with $shown image(s)"

"$bin/pddl-art" run "$task" --seed 0 --method nl2plan --provider openai/gpt-4o \
  --base-url "$proxy/v1" --out "$work/nl2plan-run" >"$work/nl2plan-run.out" 2>"$work/nl2plan-run.log"
diff "$work/nl2plan-scripted/plan" "$work/nl2plan-run/plan"
diff "$work/nl2plan-scripted/domain.pddl" "$work/nl2plan-run/domain.pddl"
if grep -rq "$key" "$work/nl2plan-run" "$work/nl2plan-run.out" "$work/nl2plan-run.log"; then
  echo "error: the API key reached the engine's outputs" >&2
  exit 1
fi
kill "$text_model_pid"
wait "$text_model_pid" 2>/dev/null || true
grep -q "^stage nl2plan_action: [1-9][0-9]* request(s), 0 image(s)" "$work/text-model.out" || {
  echo "error: NL2PLAN's action questions did not reach the model, text only" >&2
  cat "$work/text-model.out" >&2
  exit 1
}
if grep "^stage" "$work/text-model.out" | grep -vq ", 0 image(s)"; then
  echo "error: an NL2PLAN question carried images" >&2
  exit 1
fi
sed -n '2,$p' "$work/text-model.out"
echo "run-through-proxy: ok ($(wc -l <"$work/model-run/plan") plan lines with PDDL-ART, $(wc -l <"$work/nl2plan-run/plan") with NL2PLAN)"
