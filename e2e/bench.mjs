// The app's budgets, measured in headless Chromium against the proxy serving dist/, printed
// as a table (issue 11's budgets). Run after app/build.sh and the proxy's release build:
//
//   node e2e/bench.mjs            (or e2e/run.sh's build first, then this)
//
// Sizes are app/sizes.sh's (dist/'s gzip files); times come from the page's performance marks
// (pddl-art:controls-ready, :worker-ready, :run-start, :run-finished) and paint entries.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { cleanup, launch, openApp, root, scratch, startProxy } from './harness.mjs';

const dist = process.env.PDDL_ART_DIST ?? path.join(root, 'dist');
const rows = [];
const row = (what, value, budget, ok) => rows.push({ what, value, budget, ok: ok ? 'yes' : 'NO' });

// The size budgets are app/sizes.sh's (CI's check): its table's rows, in this one.
const sizes = spawnSync(path.join(root, 'app/sizes.sh'), [dist], { encoding: 'utf8' });
if (sizes.status !== 0 && sizes.status !== 1) {
  throw new Error(`app/sizes.sh failed (${sizes.status}): ${sizes.stderr}`);
}
for (const line of sizes.stdout.split('\n').slice(2).filter((l) => l.startsWith('|'))) {
  const [what, value, budget, met] = line.split('|').slice(1, 5).map((c) => c.trim().replace(/\s+/g, ' '));
  row(`${what} (gzip)`, value, budget, met === 'yes');
}

const dir = await scratch('pddl-art-bench-');
const { child, url } = await startProxy(dir);
const context = await launch(path.join(dir, 'profile'));
try {
  const { page: p, problems } = await openApp(context, url);
  await p.locator('#start:enabled').waitFor({ timeout: 30000 });
  const marks = await p.evaluate(() => {
    const m = Object.fromEntries(performance.getEntriesByType('mark').map((e) => [e.name, e.startTime]));
    const paint = performance.getEntriesByType('paint').find((e) => e.name === 'first-contentful-paint');
    return { ...m, fcp: paint?.startTime };
  });
  const ms = (v) => (v === undefined ? 'n/a' : `${Math.round(v)} ms`);
  row('first contentful paint', ms(marks.fcp), '<= 300 ms', marks.fcp <= 300);
  const controls = marks['pddl-art:controls-ready'];
  row('controls usable', ms(controls), '<= 1500 ms', controls <= 1500);
  const ready = marks['pddl-art:worker-ready'];
  row('worker ready', ms(ready), '<= 2000 ms', ready <= 2000);

  await p.selectOption('#task', 'cooking-prep-2');
  await p.click('#start');
  await p.locator('#plan').waitFor({ timeout: 120000 });
  const run = await p.evaluate(() => {
    const of = (n) => performance.getEntriesByName(n).at(-1)?.startTime;
    return of('pddl-art:run-finished') - of('pddl-art:run-start');
  });
  row('offline PDDL-ART run of cooking prep II', ms(run), '<= 3000 ms', run <= 3000);

  // Scrubbing: 30 seeks of 10 frames on the demo track, each from the seek to its frame drawn
  // (the page's pddl-art:scrub measures).
  await p.locator('#timeline').waitFor({ timeout: 30000 });
  await p.focus('#timeline');
  await p.evaluate(() => performance.clearMeasures('pddl-art:scrub'));
  const drawn = () => p.$eval('#view3d-canvas', (el) => Number(el.dataset.drawn));
  for (let k = 0; k < 30; k += 1) {
    const before = await drawn();
    await p.keyboard.press(k < 15 ? 'Shift+ArrowRight' : 'Shift+ArrowLeft');
    await p.waitForFunction((n) => Number(document.querySelector('#view3d-canvas').dataset.drawn) > n, before);
  }
  const scrub = await p.evaluate(() => performance.getEntriesByName('pddl-art:scrub').map((m) => m.duration));
  scrub.sort((a, b) => a - b);
  const p95 = scrub.length ? scrub[Math.min(scrub.length - 1, Math.floor(scrub.length * 0.95))] : undefined;
  row(`scrubbing p95 (${scrub.length} seeks)`, ms(p95), '<= 50 ms', p95 <= 50);

  await p.click('#start');
  await p.locator('li[data-state="running"]').first().waitFor({ timeout: 30000 });
  const t0 = Date.now();
  await p.click('#cancel');
  await p.locator('#start:enabled').waitFor({ timeout: 20000 });
  const cancel = Date.now() - t0;
  row('cancel acknowledged (Start usable again)', `${cancel} ms`, '<= 500 ms', cancel <= 500);
  if (problems.length) console.error(problems.join('\n'));
} finally {
  await context.close();
  child.kill();
  await cleanup(dir);
}

const head = { what: 'budget', value: 'measured', budget: 'target', ok: 'met' };
const cols = Object.keys(head);
const width = (k) => Math.max(head[k].length, ...rows.map((r) => String(r[k]).length));
const line = (r) => `| ${cols.map((c) => String(r[c]).padEnd(width(c))).join(' | ')} |`;
console.log(line(head));
console.log(`|${cols.map((c) => '-'.repeat(width(c) + 2)).join('|')}|`);
for (const r of rows) console.log(line(r));
