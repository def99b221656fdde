#!/usr/bin/env bash
# Issue 13's hostile cases, each run as a user would from a shell under an address-space
# limit, printed as a table: the exit code against the one expected, peak memory and time.
# The tests (worker/cli/tests, worker/record/tests/demo_reader_fuzz.rs, proxy/tests) hold
# each case; this is the table for a human.
#
#   cargo build --release --bin pddl-art
#   worker/cli/hostile.sh [BENCHMARKS]   (BENCHMARKS: ../shared/benchmarks, for the overrun case)
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${PDDL_ART_CLI:-$root/target/release/pddl-art}"
benchmarks="${1:-}"
as_limit_kib=$((8 * 1024 * 1024)) # 8 GiB of address space for every case
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
command -v /usr/bin/time >/dev/null || { echo "needs GNU time (/usr/bin/time)" >&2; exit 2; }

echo "| case | exit (expected) | peak MiB | s |"
echo "|---|---|---|---|"
# case NAME EXPECTED COMMAND...
case_() {
  local name="$1" expected="$2"
  shift 2
  (ulimit -v "$as_limit_kib"; /usr/bin/time -f "%x %M %e" -o "$work/time" "$@" >"$work/out" 2>"$work/err" </dev/null)
  read -r code kib secs < <(tail -1 "$work/time") || true
  code="${code:-?}"
  local mark=""
  [ "$code" = "$expected" ] || mark=" **unexpected**"
  printf '| %s | %s (%s)%s | %d | %s |\n' "$name" "$code" "$expected" "$mark" "$((${kib:-0} / 1024))" "${secs:-?}"
}

# --- grounding and parsing ---------------------------------------------------------------
python3 - "$work" <<'EOF'
import sys, os
w = sys.argv[1]
def write(name, text):
    open(os.path.join(w, name), "w").write(text)
write("boom-d.pddl", "(define (domain boom) (:predicates (p ?x) (q ?x ?y ?z))\n (:action a :parameters (?x ?y ?z) :precondition (and (p ?x) (p ?y) (p ?z)) :effect (q ?x ?y ?z)))\n")
objs = [f"o{k}" for k in range(5000)]
write("boom-p.pddl", "(define (problem boom) (:domain boom) (:objects %s) (:init %s) (:goal (q o1 o2 o3)))\n" % (" ".join(objs), " ".join(f"(p {o})" for o in objs)))
write("big-d.pddl", "(define (domain big) (:predicates (p ?x) (g ?x)) (:action a :parameters (?x) :precondition (p ?x) :effect (g ?x)))\n")
n = 3_000_000
write("big-p.pddl", "(define (problem big) (:domain big) (:objects %s) (:init %s) (:goal (g o1)))\n" % (" ".join(f"o{k}" for k in range(n)), " ".join(f"(p o{k})" for k in range(n))))
write("utf8-d.pddl", "(define (domain u) (:predicates (caf\xe9 ?x)))\n")
open(os.path.join(w, "latin1-d.pddl"), "wb").write(b"(define (domain u) (:predicates (caf\xe9 ?x) (caf\xe8 ?x)))\n")
open(os.path.join(w, "nul-d.pddl"), "wb").write(b"(define (domain u) (:predicates (p\x00q ?x)))\n")
open(os.path.join(w, "bom-d.pddl"), "wb").write(b"\xef\xbb\xbf(define (domain u) (:predicates (p ?x)))\n")
EOF
case_ "3-parameter action over 5,000 objects, --time-limit 20" 30 "$bin" plan "$work/boom-d.pddl" "$work/boom-p.pddl" --time-limit 20
case_ "the same, --memory-limit 1000" 31 "$bin" plan "$work/boom-d.pddl" "$work/boom-p.pddl" --memory-limit 1000
case_ "the same, default limits (4096 MiB)" 31 "$bin" plan "$work/boom-d.pddl" "$work/boom-p.pddl"
case_ "3,000,000 objects on one line (64 MB), --time-limit 1" 30 "$bin" plan "$work/big-d.pddl" "$work/big-p.pddl" --time-limit 1
case_ "the same, --memory-limit 200" 31 "$bin" plan "$work/big-d.pddl" "$work/big-p.pddl" --memory-limit 200
if [ -n "$benchmarks" ] && [ -f "$benchmarks/zenotravel/p10.pddl" ]; then
  case_ "benchmark zenotravel p10 --optimal --time-limit 10" 30 "$bin" plan "$benchmarks/zenotravel/domain.pddl" "$benchmarks/zenotravel/p10.pddl" --optimal --time-limit 10
fi

# --- names -------------------------------------------------------------------------------
case_ "invalid UTF-8 in a name (check)" 20 "$bin" check "$work/latin1-d.pddl"
case_ "a NUL byte in a name (check)" 20 "$bin" check "$work/nul-d.pddl"
case_ "a UTF-8 byte-order mark (check)" 0 "$bin" check "$work/bom-d.pddl"

# --- demos -------------------------------------------------------------------------------
"$bin" demo record check-oil --seed 0 --fps 0.5 --out "$work/good" >/dev/null 2>&1
damaged() { # NAME: a copy of the good demo to damage
  rm -rf "$work/$1"
  cp -r "$work/good" "$work/$1"
  echo "$work/$1"
}
d=$(damaged count)
python3 - "$d/demo.json" <<'EOF'
import json, sys
p = sys.argv[1]; m = json.load(open(p)); m["frames"]["count"] = 1e12; json.dump(m, open(p, "w"))
EOF
case_ "demo: frames.count 1e12" 52 "$bin" demo check "$d"
d=$(damaged zero) && rm "$d/trajectory.jsonl" && ln -s /dev/zero "$d/trajectory.jsonl"
case_ "demo: trajectory.jsonl a link to /dev/zero" 52 "$bin" demo check "$d"
d=$(damaged fifo) && rm "$d/trajectory.jsonl" && mkfifo "$d/trajectory.jsonl"
case_ "demo: trajectory.jsonl a FIFO" 52 timeout 20 "$bin" demo check "$d"
d=$(damaged frame) && truncate -s 3G "$d/frames/000000.png"
case_ "demo: a 3 GiB frame (sparse)" 52 "$bin" demo check "$d"
d=$(damaged outside) && rm "$d/trajectory.jsonl" && ln -s /etc/passwd "$d/trajectory.jsonl"
case_ "demo: trajectory.jsonl a link outside the folder" 52 "$bin" demo check "$d"
python3 - "$work/bomb.zip" <<'EOF'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("demo.json", b"{" + b" " * (2 << 30) + b"}")
EOF
case_ "demo: a zip member inflating to 2 GiB" 52 "$bin" demo check "$work/bomb.zip"

# --- outputs -----------------------------------------------------------------------------
mkdir -p "$work/mine" && echo "my domain" >"$work/mine/domain.pddl" && echo "my plan" >"$work/mine/plan"
case_ "run --out a folder holding the user's domain.pddl and plan" 21 "$bin" run check-oil --out "$work/mine"
echo "my notes" >"$work/notes.zip"
case_ "demo record --out an existing non-demo file" 21 "$bin" demo record check-oil --out "$work/notes.zip"

# --- models ------------------------------------------------------------------------------
case_ "run with a model at an unreachable server" 40 "$bin" run check-oil --provider openai/gpt-4o --base-url http://127.0.0.1:9/v1 --out "$work/model"
