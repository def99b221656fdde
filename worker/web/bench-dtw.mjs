// Subsequence DTW in WebAssembly under Node: cells (demo samples x query samples) per second
// on the same synthetic workloads as the native criterion bench (`cargo bench -p dtw`), to
// compare the two (the target: wasm within 2x of native).
//
//   cargo build --release -p pddl-art-web --features bench --target wasm32-unknown-unknown
//   wasm-bindgen --target nodejs --out-dir target/wasm-node \
//       target/wasm32-unknown-unknown/release/pddl_art_web.wasm
//   node worker/web/bench-dtw.mjs [--runs N] [--wasm DIR]
import { join, resolve } from "node:path";
import { createRequire } from "node:module";
import { performance } from "node:perf_hooks";

const args = process.argv.slice(2);
const flag = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const runs = Number(flag("--runs", "10"));
const wasmDir = resolve(flag("--wasm", "target/wasm-node"));
const engine = createRequire(import.meta.url)(join(wasmDir, "pddl_art_web.js"));

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};

console.log(`# subsequence DTW, wasm (Node ${process.version}), ${runs} runs, medians`);
console.log("| workload | ms | M cells/s |");
console.log("|---|---|---|");
for (const [n, m] of [[20000, 400], [100000, 100]]) {
  const work = new engine.DtwWorkload(n, m, 1);
  work.run(); // warm-up (compilation)
  const times = [];
  let cells = 0;
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    const out = JSON.parse(work.run());
    times.push(performance.now() - t0);
    if (out.error) throw new Error(out.error);
    cells = out.cells;
  }
  const ms = median(times);
  console.log(`| n${n}_m${m} | ${ms.toFixed(2)} | ${(cells / ms / 1000).toFixed(1)} |`);
  work.free();
}
