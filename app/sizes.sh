#!/usr/bin/env bash
# The app's size budgets (issue 11) on a built dist/ (app/build.sh, with wasm-opt: npm
# binaryen, as app/serve.sh and CI install it): the page's wasm, the worker's wasm and the
# text files (JS, CSS, HTML), each as the gzip files the proxy serves. Prints a table;
# exits 1 when a budget is exceeded, 2 when dist/ is not a complete build.
#
#   app/sizes.sh [DIST]     (default: dist/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dist="${1:-$root/dist}"
if [[ ! -f "$dist/index.html" ]]; then
  echo "error: $dist has no index.html: build it with app/build.sh" >&2
  exit 2
fi

# The total size of the gzip files in $dist whose names (without .gz) match the pattern;
# an error when a file matching it has no gzip sibling, or (with `required`) when none does.
gz_total() {
  local total=0 found=0 file name
  for file in "$dist"/*; do
    name="$(basename "$file")"
    case "$name" in *.gz | *.br) continue ;; esac
    # shellcheck disable=SC2053 # the pattern is a glob on purpose
    [[ "$name" == $1 ]] || continue
    if [[ ! -f "$file.gz" ]]; then
      echo "error: $file has no .gz beside it (the proxy serves that): rebuild with app/build.sh" >&2
      exit 2
    fi
    total=$((total + $(stat -c %s "$file.gz")))
    found=$((found + 1))
  done
  if [[ "${2:-}" == required && "$found" -eq 0 ]]; then
    echo "error: $dist has no file named $1: rebuild with app/build.sh" >&2
    exit 2
  fi
  echo "$total"
}

page="$(gz_total 'app_bg*.wasm' required)"
worker="$(gz_total 'pddl_art_web_bg*.wasm' required)"
js="$(gz_total '*.js')"
css="$(gz_total '*.css')"
html="$(gz_total '*.html' required)"

failed=0
row() { # what, bytes, budget kB
  local kb=$((($2 + 1023) / 1024)) met=yes
  if (($2 > $3 * 1024)); then
    met=NO
    failed=1
  fi
  printf '| %-24s | %7s kB | <= %5s kB | %-3s |\n' "$1" "$kb" "$3" "$met"
}
printf '| %-24s | %10s | %11s | %-3s |\n' budget 'gzip' target met
printf '|%s|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..26})" "$(printf -- '-%.0s' {1..12})" \
  "$(printf -- '-%.0s' {1..13})" '-----'
row 'page wasm' "$page" 1536
row 'worker wasm' "$worker" 1536
row 'JS + CSS + HTML' "$((js + css + html))" 120
if ((failed)); then
  echo "error: over budget (was $dist built with wasm-opt? npm install binaryen@132, then app/build.sh)" >&2
  exit 1
fi
