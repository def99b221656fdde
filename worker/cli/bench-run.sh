#!/usr/bin/env bash
# The offline PDDL-ART run of a built-in task end to end, as a user types it (issue 13's
# target: cooking prep II in 5 s on 2 cores with software rendering), and the same with
# --write-demo (every demo frame rendered and written). Prints a table of medians.
#
#   cargo build --release --bin pddl-art
#   worker/cli/bench-run.sh [TASK] [RUNS]        (default: cooking-prep-2 5)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${PDDL_ART_CLI:-$root/target/release/pddl-art}"
task="${1:-cooking-prep-2}"
runs="${2:-5}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

# Seconds of one run, its exit code checked.
one() {
  local start end
  start=$(date +%s.%N)
  "$bin" run "$task" --out "$scratch/out" "$@" >"$scratch/stdout" 2>"$scratch/stderr" \
    || { echo "run failed:" >&2; cat "$scratch/stderr" >&2; exit 1; }
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { print b - a }'
}
median() { sort -g | awk '{ v[NR] = $1 } END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.2f", m }'; }

plain=$(for _ in $(seq "$runs"); do one; done | median)
steps=$(head -1 "$scratch/stdout")
demo=$(one --write-demo | median)
frames=$(find "$scratch/out/demo/frames" -name '*.png' | wc -l)
echo "# pddl-art run $task --provider builtin, $(nproc) cores, $runs runs (median)"
echo "| run | s | |"
echo "|---|---|---|"
echo "| offline run (no frames rendered) | $plain | $steps |"
echo "| with --write-demo (1 run) | $demo | $frames frames rendered and written |"
