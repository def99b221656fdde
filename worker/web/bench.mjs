// The planner in WebAssembly under Node, side by side with the native build on the same
// instances: per instance the in-process time of both (parse + ground + search, no process
// start-up), their ratio, and whether both found the same plan.
//
//   cargo build --release -p pddl-art-web --target wasm32-unknown-unknown
//   wasm-bindgen --target nodejs --out-dir target/wasm-node \
//       target/wasm32-unknown-unknown/release/pddl_art_web.wasm
//   cargo build --release --bin pddl-art
//   node worker/web/bench.mjs ../shared/benchmarks/instances.tsv [--optimal] [--runs N]
//
// Options: --wasm DIR (default target/wasm-node), --native BIN (default target/release/pddl-art).
import { readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import { performance } from "node:perf_hooks";

const args = process.argv.slice(2);
const flag = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const list = args.find((a) => !a.startsWith("--") && !args[args.indexOf(a) - 1]?.startsWith("--"));
if (!list) {
  console.error("usage: node worker/web/bench.mjs INSTANCES.tsv [--optimal] [--runs N]");
  process.exit(23);
}
const optimal = args.includes("--optimal");
const runs = Number(flag("--runs", "1"));
const wasmDir = resolve(flag("--wasm", "target/wasm-node"));
const native = resolve(flag("--native", "target/release/pddl-art"));
const engine = createRequire(import.meta.url)(join(wasmDir, "pddl_art_web.js"));

const base = dirname(resolve(list));
const instances = readFileSync(list, "utf8")
  .split("\n")
  .filter((l) => l.trim() && !l.startsWith("#"))
  .map((l) => l.split("\t"))
  .filter((c) => c.length >= 3);

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};

console.log(`# wasm (Node ${process.version}) vs native, ${optimal ? "optimal" : "satisficing"}, ${runs} run(s), medians`);
console.log("| instance | wasm s | native s | ratio | same plan |");
console.log("|---|---|---|---|---|");
const ratios = [];
let same = 0;
for (const [, df, pf] of instances) {
  const domain = readFileSync(resolve(base, df), "utf8");
  const problem = readFileSync(resolve(base, pf), "utf8");
  const wasmTimes = [];
  const nativeTimes = [];
  let wasmPlan, nativePlan;
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    const out = JSON.parse(engine.plan(domain, problem, optimal, 0));
    wasmTimes.push((performance.now() - t0) / 1000);
    wasmPlan = JSON.stringify(out.plan);
    const cli = ["plan", resolve(base, df), resolve(base, pf), "--json", ...(optimal ? ["--optimal"] : [])];
    let text;
    try {
      text = execFileSync(native, cli, { encoding: "utf8", maxBuffer: 1 << 26 });
    } catch (e) {
      text = e.stdout;
    }
    const nat = JSON.parse(text);
    nativeTimes.push(nat.time_s.total);
    nativePlan = JSON.stringify(nat.plan);
  }
  const w = median(wasmTimes);
  const n = median(nativeTimes);
  const ratio = w / Math.max(n, 1e-9);
  ratios.push(ratio);
  const eq = wasmPlan === nativePlan;
  if (eq) same++;
  console.log(`| ${pf} | ${w.toFixed(4)} | ${n.toFixed(4)} | ${ratio.toFixed(2)} | ${eq ? "yes" : "NO"} |`);
}
console.log(`\nmedian wasm/native ratio ${median(ratios).toFixed(2)}; same plan on ${same}/${instances.length}`);
