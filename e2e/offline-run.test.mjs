// The browser app end to end: the proxy serves dist/ (app/build.sh's output), headless
// Chromium (Debian's, through playwright-core) opens it at 1280x800, and every test fails on
// any console error or page error.
//
//   node --test e2e/           (e2e/run.sh builds first)
//   E2E_SCREENSHOTS=/tmp/shots node --test e2e/   also saves screenshots there
import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  PDDL_ART_STAGES,
  appFixture,
  choose,
  openApp as open,
  runToTheEnd,
  shot,
  stageStates,
} from './harness.mjs';


const app = appFixture('pddl-art-e2e-');

const openApp = () => open(app.context, app.base);

test('offline PDDL-ART run on check-oil shows every stage, the final PDDL and a 5-step plan', async () => {
  const started = Date.now();
  const { page, problems } = await openApp();
  await shot(page, '1-loading');
  await page.getByRole('heading', { name: 'Inputs' }).waitFor({ timeout: 20000 });
  await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await shot(page, '2-inputs');
  await runToTheEnd(page);
  await shot(page, '3-finished');

  const states = await stageStates(page);
  assert.deepEqual(Object.keys(states), PDDL_ART_STAGES);
  for (const stage of PDDL_ART_STAGES) {
    assert.equal(states[stage], 'passed', `${stage}: ${states[stage]}`);
  }
  const plan = await page.$$eval('#plan li', (items) => items.map((li) => li.textContent.trim()));
  assert.equal(plan.length, 5, plan.join('\n'));
  assert.equal(plan[0], '(move_to dipstick)');
  assert.match(await page.textContent('#domain'), /^\(define \(domain check-oil\)/);
  assert.match(await page.textContent('#problem-pddl'), /^\(define \(problem /);
  const links = await page.$$eval('.downloads a', (as) => as.map((a) => [a.download, a.href]));
  assert.deepEqual(links.map(([name]) => name), ['domain.pddl', 'problem.pddl', 'plan', 'run.json']);
  for (const [, href] of links) assert.match(href, /^blob:/);
  const download = page.waitForEvent('download');
  await page.click('.downloads a[download="plan"]');
  const file = await (await download).path();
  const { readFile } = await import('node:fs/promises');
  assert.equal((await readFile(file, 'utf8')).trim().split('\n').length, 5);

  await page.setViewportSize({ width: 390, height: 844 });
  await shot(page, '6-finished-narrow');
  await page.setViewportSize({ width: 1280, height: 800 });

  assert.deepEqual(problems, []);
  const marks = await page.evaluate(() =>
    performance.getEntriesByType('mark').map((m) => [m.name, Math.round(m.startTime)]),
  );
  console.log(`check-oil in the page: ${Date.now() - started} ms; marks ${JSON.stringify(marks)}`);
  await page.close();
});

test('a live run draws its stages as they pass, before the run ends', async () => {
  // The page redraws the stage list at most every 200 ms during a run (and at once at its
  // end): a stage shown passed while no plan is shown yet is a live redraw.
  const { page, problems } = await openApp();
  await choose(page, { task: 'cooking-prep-2', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await page.click('#start');
  await page.waitForFunction(
    () => !document.querySelector('#plan')
      && document.querySelector('li[data-stage="syntax"]')?.dataset.state === 'passed',
    null,
    { timeout: 60000, polling: 20 },
  );
  await page.locator('#plan').waitFor({ timeout: 90000 });
  assert.deepEqual(problems, []);
  await page.close();
});

test('a simulated-mistakes run (oil-cap, seed 1: a syntax slip) shows a correction and still ends with a plan', async () => {
  const { page, problems } = await openApp();
  await choose(page, { task: 'oil-cap', seed: 1, provider: 'builtin-mistakes', method: 'pddl-art' });
  await runToTheEnd(page);
  await shot(page, '4-mistakes-finished');
  const states = await stageStates(page);
  const corrected = Object.entries(states).filter(([, s]) => s === 'corrected');
  assert.ok(corrected.length >= 1, JSON.stringify(states));
  const [stage] = corrected[0];
  const details = await page.textContent(`li[data-stage="${stage}"] .details`);
  assert.match(details, /correction asked/);
  assert.match(details, /version 1: corrects/);
  assert.match(await page.textContent('.run-status'), /Finished \([1-9]\d* corrections?\)/);
  assert.ok((await page.textContent('#plan')).trim().length > 0);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a method the provider declines (NL2PLAN offline) is a readable error, not a crash', async () => {
  const { page, problems } = await openApp();
  await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'nl2plan' });
  await page.click('#start');
  const alert = page.locator('#problem');
  await alert.waitFor({ timeout: 30000 });
  await shot(page, '5-declined');
  assert.match(await alert.textContent(), /\S+: \S+/);
  await page.locator('#start:enabled').waitFor();
  assert.deepEqual(problems, []);
  await page.close();
});

test('cancel mid-run returns to idle, and the next run works', async () => {
  const { page, problems } = await openApp();
  await choose(page, { task: 'cooking-prep-2', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await page.click('#start');
  await page.locator('#cancel:enabled').waitFor();
  await page.locator('li[data-state="running"]').first().waitFor({ timeout: 30000 });
  const cancelled = Date.now();
  await page.click('#cancel');
  const alert = page.locator('#problem');
  await alert.waitFor({ timeout: 10000 });
  assert.match(await alert.textContent(), /^Cancelled: /);
  await page.locator('#start:enabled').waitFor({ timeout: 20000 });
  const idle = Date.now() - cancelled;
  await shot(page, '7-cancelled');
  assert.equal(await page.locator('#plan').count(), 0);
  await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await runToTheEnd(page);
  assert.equal(await page.locator('#plan li').count(), 5);
  assert.deepEqual(problems, []);
  console.log(`cancel to idle (Start enabled again): ${idle} ms`);
  await page.close();
});

test('a worker of another build is refused with the reason shown', async () => {
  const page = await app.context.newPage();
  const problems = [];
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  // A stale worker: answers the hello as a worker of another build does.
  const stale = `onmessage = () => postMessage(JSON.stringify({ refused: { reason:
    'the page is build \`new\` and the worker build \`old\` (a cached worker?): reload the page' } }));`;
  const route = (r) => r.fulfill({ contentType: 'text/javascript', body: stale });
  await app.context.route('**/worker.js', route);
  try {
    await page.goto(app.base, { waitUntil: 'domcontentloaded' });
    const alert = page.getByRole('alert');
    await alert.waitFor({ timeout: 20000 });
    assert.match(await alert.textContent(), /The engine cannot start.*a cached worker\?\): reload the page/s);
    await shot(page, '8-refused');
  } finally {
    await app.context.unroute('**/worker.js', route);
  }
  assert.deepEqual(problems, []);
  await page.close();
});
