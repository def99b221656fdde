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
// Options: --wasm DIR (default target/wasm-node), --native BIN (default target/release/pddl-art),
// --time-limit S (default 60): a run over S seconds is stopped (the wasm one runs in a worker
// thread, which is terminated; the native one is killed) and its row says `timeout`. An
// instance where either side timed out has no ratio, and is counted apart.
import { readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { execFileSync } from "node:child_process";
import { performance } from "node:perf_hooks";
import { Worker } from "node:worker_threads";

const args = process.argv.slice(2);
const flag = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const list = args.find((a) => !a.startsWith("--") && !args[args.indexOf(a) - 1]?.startsWith("--"));
if (!list) {
  console.error("usage: node worker/web/bench.mjs INSTANCES.tsv [--optimal] [--runs N] [--time-limit S]");
  process.exit(23);
}
const optimal = args.includes("--optimal");
const runs = Number(flag("--runs", "1"));
const limitS = Number(flag("--time-limit", "60"));
if (!(runs >= 1) || !(limitS > 0)) {
  console.error("--runs must be at least 1 and --time-limit positive");
  process.exit(23);
}
const wasmDir = resolve(flag("--wasm", "target/wasm-node"));
const native = resolve(flag("--native", "target/release/pddl-art"));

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

// The wasm planner runs in a worker thread, so that a run over the limit can be stopped.
// The thread is kept from one instance to the next (its compiled code stays warm, as in a
// page's Web Worker), and replaced only after a run was stopped. A plan resolves to
// { seconds, plan } or { timeout: true }; the time is measured inside the thread, around
// the call alone.
const workerSource = `
const { parentPort, workerData } = require("node:worker_threads");
const { performance } = require("node:perf_hooks");
const engine = require(workerData.module);
parentPort.on("message", ({ domain, problem, optimal }) => {
  const t0 = performance.now();
  const out = JSON.parse(engine.plan(domain, problem, optimal, 0));
  parentPort.postMessage({ seconds: (performance.now() - t0) / 1000, plan: JSON.stringify(out.plan) });
});
`;
const module = join(wasmDir, "pddl_art_web.js");
let worker = null;
const wasmPlan = (domain, problem) =>
  new Promise((done, fail) => {
    worker ??= new Worker(workerSource, { eval: true, workerData: { module } });
    const w = worker;
    const finish = () => {
      clearTimeout(timer);
      w.off("message", onMessage);
      w.off("error", onError);
    };
    const onMessage = (m) => {
      finish();
      done(m);
    };
    const onError = (e) => {
      finish();
      worker = null;
      fail(e);
    };
    const timer = setTimeout(() => {
      finish();
      worker = null;
      w.terminate();
      done({ timeout: true });
    }, limitS * 1000);
    w.on("message", onMessage);
    w.on("error", onError);
    w.postMessage({ domain, problem, optimal });
  });

const nativePlan = (df, pf) => {
  const cli = ["plan", resolve(base, df), resolve(base, pf), "--json", ...(optimal ? ["--optimal"] : [])];
  let text;
  try {
    text = execFileSync(native, cli, { encoding: "utf8", maxBuffer: 1 << 26, timeout: limitS * 1000, killSignal: "SIGKILL" });
  } catch (e) {
    if (e.signal) return { timeout: true };
    text = e.stdout; // A nonzero exit (no plan) still prints the JSON object.
  }
  const nat = JSON.parse(text);
  return { seconds: nat.time_s.total, plan: JSON.stringify(nat.plan) };
};

console.log(
  `# wasm (Node ${process.version}) vs native, ${optimal ? "optimal" : "satisficing"}, ${runs} run(s), medians, ${limitS} s limit`,
);
console.log("| instance | wasm s | native s | ratio | same plan |");
console.log("|---|---|---|---|---|");
const ratios = [];
let same = 0;
let timedOut = 0;
for (const [, df, pf] of instances) {
  const domain = readFileSync(resolve(base, df), "utf8");
  const problem = readFileSync(resolve(base, pf), "utf8");
  const wasmTimes = [];
  const nativeTimes = [];
  let wasm = {};
  let nat = {};
  for (let r = 0; r < runs && !wasm.timeout && !nat.timeout; r++) {
    wasm = await wasmPlan(domain, problem);
    nat = nativePlan(df, pf);
    if (!wasm.timeout) wasmTimes.push(wasm.seconds);
    if (!nat.timeout) nativeTimes.push(nat.seconds);
  }
  if (wasm.timeout || nat.timeout) {
    timedOut++;
    const w = wasm.timeout ? "timeout" : median(wasmTimes).toFixed(4);
    const n = nat.timeout ? "timeout" : median(nativeTimes).toFixed(4);
    console.log(`| ${pf} | ${w} | ${n} | - | - |`);
    continue;
  }
  const w = median(wasmTimes);
  const n = median(nativeTimes);
  const ratio = w / Math.max(n, 1e-9);
  ratios.push(ratio);
  const eq = wasm.plan === nat.plan;
  if (eq) same++;
  console.log(`| ${pf} | ${w.toFixed(4)} | ${n.toFixed(4)} | ${ratio.toFixed(2)} | ${eq ? "yes" : "NO"} |`);
}
const summary = ratios.length ? `median wasm/native ratio ${median(ratios).toFixed(2)}` : "no instance finished on both sides";
console.log(`\n${summary}; same plan on ${same}/${ratios.length}; over the ${limitS} s limit on either side: ${timedOut}`);
await worker?.terminate();
