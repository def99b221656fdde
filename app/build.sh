#!/usr/bin/env bash
# Builds the browser app into dist/: the page (app) and the engine's worker (pddl-art-web),
# both wasm32 in the `wasm-release` profile with the same PDDL_ART_BUILD_ID, bound by
# wasm-bindgen (--target web), shrunk by npm binaryen's wasm-opt (installed when npm is
# there), content-hashed (except index.html and worker.js, which the proxy serves no-cache),
# and precompressed.
# Serve it with: target/release/pddl-art-proxy --app-dir dist
#
# PDDL_ART_PROFILING=1 keeps the wasm's function names (and skips wasm-opt), so that a
# profile of the page or the worker (Chromium's DevTools) names Rust functions.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"
profile=wasm-release
target=wasm32-unknown-unknown
out="${CARGO_TARGET_DIR:-target}/$target/$profile"
dist="$root/dist"

# --- tools ------------------------------------------------------------------------------
if command -v rustup >/dev/null; then
  rustup target list --installed | grep -qx "$target" || rustup target add "$target"
fi
want_bindgen="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)"
have_bindgen="$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)"
if [[ "$have_bindgen" != "$want_bindgen" ]]; then
  echo "installing wasm-bindgen-cli $want_bindgen (found: ${have_bindgen:-none}; a few minutes)" >&2
  cargo install wasm-bindgen-cli --version "=$want_bindgen"
fi
# wasm-opt from npm binaryen only (Debian's binaryen 108 corrupts the output); without npm
# the app is built without it (and app/sizes.sh will say the worker is over its budget).
wasm_opt="$root/node_modules/.bin/wasm-opt"
if [[ ! -x "$wasm_opt" && -z "${PDDL_ART_PROFILING:-}" ]] && command -v npm >/dev/null; then
  echo "installing wasm-opt (npm binaryen@132)" >&2
  npm install --no-save --no-package-lock --no-audit --no-fund --prefix "$root" binaryen@132 >&2
fi

# --- build id: changes with the sources (commit, tracked changes, untracked files) -------
build_id_input() {
  if git rev-parse --git-dir >/dev/null 2>&1; then
    git rev-parse HEAD 2>/dev/null || true
    git diff HEAD -- . ':!dist' 2>/dev/null || true
    git ls-files --others --exclude-standard -z | xargs -0 -r sha256sum 2>/dev/null || true
  else
    find app worker proxy assets Cargo.toml Cargo.lock index.html -type f -print0 | sort -z \
      | xargs -0 sha256sum
  fi
}
PDDL_ART_BUILD_ID="$(build_id_input | sha256sum | cut -c1-12)"
export PDDL_ART_BUILD_ID
echo "build id: $PDDL_ART_BUILD_ID" >&2

# --- compile (both binaries in one cargo run: one build id, one profile) -----------------
cargo build --profile "$profile" --target "$target" -p app -p pddl-art-web

stage="$root/dist.new"
rm -rf "$stage"
mkdir -p "$stage"
bindgen=(wasm-bindgen --target web --no-typescript)
profiling="${PDDL_ART_PROFILING:-}"
if [[ -n "$profiling" ]]; then
  bindgen+=(--keep-debug)
fi
"${bindgen[@]}" --out-dir "$stage" --out-name app "$out/app.wasm"
"${bindgen[@]}" --out-dir "$stage" --out-name pddl_art_web \
  "$out/pddl_art_web.wasm"

if [[ -n "$profiling" ]]; then
  echo "PDDL_ART_PROFILING: function names kept, no wasm-opt (not for serving)" >&2
elif [[ -x "$wasm_opt" ]]; then
  # Page and worker at once (each wasm-opt is one thread): about half the wall time.
  opts=()
  for wasm in "$stage/app_bg.wasm" "$stage/pddl_art_web_bg.wasm"; do
    "$wasm_opt" -Oz --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int \
      --enable-sign-ext --enable-reference-types --enable-multivalue --enable-mutable-globals \
      "$wasm" -o "$wasm.opt" &
    opts+=($!)
  done
  for pid in "${opts[@]}"; do
    wait "$pid"
  done
  for wasm in "$stage/app_bg.wasm" "$stage/pddl_art_web_bg.wasm"; do
    mv "$wasm.opt" "$wasm"
  done
else
  echo "no node_modules/.bin/wasm-opt: skipping wasm-opt (npm install binaryen@132 to use it)" >&2
fi

# --- content hashes ---------------------------------------------------------------------
hash_of() { sha256sum "$1" | cut -c1-16; }
# rename FILE to STEM-HASH.EXT and print the new base name
hashed() {
  local file="$1" base ext stem h
  base="$(basename "$file")"
  ext="${base##*.}"
  stem="${base%.*}"
  h="$(hash_of "$file")"
  mv "$file" "$(dirname "$file")/$stem-$h.$ext"
  echo "$stem-$h.$ext"
}
# Each JS glue file names its wasm (`new URL('NAME_bg.wasm', import.meta.url)`): hash the
# wasm, rewrite the glue, then hash the glue.
app_wasm="$(hashed "$stage/app_bg.wasm")"
sed -i "s/app_bg\.wasm/$app_wasm/g" "$stage/app.js"
app_js="$(hashed "$stage/app.js")"
web_wasm="$(hashed "$stage/pddl_art_web_bg.wasm")"
sed -i "s/pddl_art_web_bg\.wasm/$web_wasm/g" "$stage/pddl_art_web.js"
web_js="$(hashed "$stage/pddl_art_web.js")"
cp app/app.css "$stage/app.css"
app_css="$(hashed "$stage/app.css")"

sed -e "s#/app\.js#/$app_js#g" -e "s#/app\.css#/$app_css#g" index.html >"$stage/index.html"
sed -e "s#\./pddl_art_web\.js#./$web_js#g" app/worker.js >"$stage/worker.js"
for name in "$app_js" "$app_css"; do
  grep -q "$name" "$stage/index.html" || { echo "index.html does not name $name" >&2; exit 1; }
done
grep -q "$web_js" "$stage/worker.js" || { echo "worker.js does not name $web_js" >&2; exit 1; }

# --- precompressed siblings ---------------------------------------------------------------
for file in "$stage"/*; do
  gzip -k -9 -f "$file"
  if command -v brotli >/dev/null; then brotli -k -f -q 11 "$file"; fi
done

rm -rf "$dist"
mv "$stage" "$dist"

# --- sizes ----------------------------------------------------------------------------------
printf '%-40s %12s %12s\n' file raw gzip
total_raw=0
total_gz=0
for file in "$dist"/*; do
  case "$file" in *.gz|*.br) continue ;; esac
  raw=$(stat -c %s "$file")
  gz=$(stat -c %s "$file.gz")
  total_raw=$((total_raw + raw))
  total_gz=$((total_gz + gz))
  printf '%-40s %12s %12s\n' "$(basename "$file")" "$raw" "$gz"
done
printf '%-40s %12s %12s\n' total "$total_raw" "$total_gz"
echo "built $dist (build id $PDDL_ART_BUILD_ID); serve it with: target/release/pddl-art-proxy --app-dir dist" >&2
