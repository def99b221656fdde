// An offline PDDL-ART run (built-in provider) in WebAssembly under Node, recording and
// rendering excluded: the target is cooking prep II under 4 s in wasm.
//
//   cargo build --release -p pddl-art-web --target wasm32-unknown-unknown
//   wasm-bindgen --target nodejs --out-dir target/wasm-node \
//       target/wasm32-unknown-unknown/release/pddl_art_web.wasm
//   node worker/web/bench-pipeline.mjs [--runs N] [--wasm DIR]
import { join, resolve } from "node:path";
import { createRequire } from "node:module";
import { performance } from "node:perf_hooks";

const args = process.argv.slice(2);
const flag = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const runs = Number(flag("--runs", "5"));
const engine = createRequire(import.meta.url)(join(resolve(flag("--wasm", "target/wasm-node")), "pddl_art_web.js"));
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};

console.log(`# offline PDDL-ART run, wasm (Node ${process.version}), ${runs} runs, medians`);
console.log("| task | plan steps | s | record kB |");
console.log("|---|---|---|---|");
for (const task of ["check-oil", "oil-change", "cooking-prep-2"]) {
  const run = new engine.OfflineRun(task, 0);
  let out;
  const times = [];
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    out = JSON.parse(run.run());
    times.push((performance.now() - t0) / 1000);
  }
  if (out.stopped) throw new Error(`${task}: ${out.stopped}`);
  console.log(`| ${task} | ${out.plan.length} | ${median(times).toFixed(3)} | ${(out.record_bytes / 1000).toFixed(0)} |`);
  run.free();
}
