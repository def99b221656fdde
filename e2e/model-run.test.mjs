// A model provider in the page, end to end through the real proxy: the proxy is configured
// with one endpoint whose upstream is a fake model on loopback (proxy/examples/fake_model.rs,
// TEST DATA, not a model: it answers each question with the built-in provider's reply for
// that stage, taken from the CLI's offline run of the same task). The page lists the model
// from the proxy's /v1/models, the worker calls the proxy's /v1 with fetch, the page draws
// the frames the model is shown, and the run finds the offline run's plan. The key stays in
// the proxy. Fails on any console or page error.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import {
  PDDL_ART_STAGES,
  choose,
  cleanup,
  downloadText,
  launch,
  openApp,
  root,
  scratch,
  shot,
  stageStates,
  startProxy,
} from './harness.mjs';

const bin = path.dirname(process.env.PDDL_ART_CLI ?? path.join(root, 'target/debug/pddl-art'));
const cli = process.env.PDDL_ART_CLI ?? path.join(bin, 'pddl-art');
const fakeModel = process.env.PDDL_ART_FAKE_MODEL ?? path.join(bin, 'examples/fake_model');
const key = `sk-fake-e2e-${Math.random().toString(16).slice(2)}`;

let dir;
let model;
let modelOut = '';
let proxy;
let base;
let context;

before(async () => {
  dir = await scratch('pddl-art-e2e-model-');
  const offline = path.join(dir, 'offline');
  execFileSync(cli, ['run', 'check-oil', '--seed', '0', '--out', offline], { stdio: 'pipe' });
  model = spawn(fakeModel, [path.join(offline, 'run.json')], { stdio: ['ignore', 'pipe', 'pipe'] });
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`the fake model did not start:\n${modelOut}`)), 15000);
    model.stdout.on('data', (chunk) => {
      modelOut += chunk;
      const m = modelOut.match(/listening on (http:\/\/127\.0\.0\.1:\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    model.on('exit', (code) => reject(new Error(`the fake model exited (${code}):\n${modelOut}`)));
  });
  const config = [
    '[[endpoint]]',
    'name = "fake"',
    `base_url = "${url}/v1"`,
    'models = ["vision-test"]',
    'key_env = "FAKE_MODEL_KEY"',
  ].join('\n');
  ({ child: proxy, url: base } = await startProxy(dir, {}, { config, env: { FAKE_MODEL_KEY: key } }));
  context = await launch(path.join(dir, 'profile'));
});

after(async () => {
  await context?.close();
  proxy?.kill();
  model?.kill();
  await cleanup(dir);
});

/** The fake model's per-stage counts, printed when it is stopped. */
async function stopModel() {
  const exited = new Promise((resolve) => model.on('exit', resolve));
  model.kill('SIGTERM');
  await exited;
  model = undefined;
  return modelOut;
}

test('a model through the proxy is offered, sees frames the page drew, and finds the plan', async () => {
  const { page, problems } = await openApp(context, base);
  await page.locator('#provider option[value="fake/vision-test"]').waitFor({ state: 'attached', timeout: 20000 });
  await choose(page, { task: 'check-oil', seed: 0, provider: 'fake/vision-test', method: 'pddl-art' });
  assert.match(await page.textContent('#provider-note'), /sees the frames/);
  await shot(page, '40-model-chosen');
  // A run in progress, held at its first stage-2 question: the worker's call to the proxy
  // waits until the screenshot is taken (Playwright's routing sees the worker's fetch).
  let release;
  const released = new Promise((resolve) => { release = resolve; });
  let held;
  const heldRequest = new Promise((resolve) => { held = resolve; });
  await context.route((u) => u.pathname.startsWith('/v1/') && u.pathname !== '/v1/models', async (route) => {
    if ((route.request().postData() ?? '').includes('pddl-art prompt: evaluate_predicates')) {
      held();
      await released;
    }
    await route.continue();
  });
  await page.click('#start');
  await heldRequest;
  await page.locator('li[data-stage="cross_validation"][data-state="running"]').waitFor();
  await page.waitForFunction(() => /Model calls: \d+, the latest asks: evaluate predicates/.test(document.querySelector('#notes')?.textContent ?? ''));
  assert.equal(await page.locator('li[data-stage="execution"]').getAttribute('data-state'), 'passed');
  assert.equal(await page.locator('#plan').count(), 0, 'no result while the run is held');
  await shot(page, '44-model-in-progress');
  release();
  await page.locator('#plan').waitFor({ timeout: 90000 });
  await context.unrouteAll();
  await shot(page, '41-model-finished');
  // Each stage opens to its exchanges: the draft question with the keyframes shown.
  const exchange = page.locator('li[data-stage="generate"] details.exchange').first();
  assert.match(await page.textContent('li[data-stage="generate"]'), /asked: generate, \d+ frame\(s\) shown/);
  await exchange.locator('summary').click();
  await exchange.locator('pre').waitFor();
  assert.match(await exchange.textContent(), /Frames shown\s+demo frame \d+/);
  assert.match(await exchange.textContent(), /Reply\s+[\s\S]*\(define \(domain/);
  await shot(page, '42-model-exchange');
  // The messages themselves, as the model got them: the prompt's text and the frames.
  const messages = page.locator('li[data-stage="generate"] details.messages');
  await messages.locator('summary').click();
  const frames = messages.locator('img.sent-frame');
  await frames.first().waitFor();
  assert.match(await messages.textContent(), /pddl-art prompt: generate/);
  assert.ok((await frames.count()) > 0, 'the frames sent are shown');
  await frames.first().scrollIntoViewIfNeeded();
  await page.waitForFunction(() => {
    const img = document.querySelector('li[data-stage="generate"] img.sent-frame');
    return img && img.complete && img.naturalWidth > 0;
  });
  await shot(page, '43-model-messages');

  const states = await stageStates(page);
  assert.deepEqual(Object.keys(states), PDDL_ART_STAGES);
  assert.ok(Object.values(states).every((s) => s === 'passed' || s === 'corrected'), JSON.stringify(states));
  const steps = (text) => text.split('\n').filter((l) => l.startsWith('('));
  const offlinePlan = steps(await readFile(path.join(dir, 'offline', 'plan'), 'utf8'));
  assert.equal(offlinePlan.length, 5);
  assert.deepEqual(steps(await downloadText(page, 'plan')), offlinePlan);
  const notes = await page.textContent('#notes');
  assert.match(notes, /Rendering frames: (\d+) of \1/);
  // Each model call is said as it starts: one line that counts up.
  assert.match(notes, /Model calls: \d+, the latest asks: [a-z ]+/);
  assert.equal((notes.match(/Model calls: /g) ?? []).length, 1);
  assert.match(notes, /fake\/vision-test via http:\/\/127\.0\.0\.1:\d+\/v1/);
  // The key never reaches the page or the record.
  const record = await downloadText(page, 'run.json');
  assert.ok(!record.includes(key) && !(await page.content()).includes(key));
  // The model run has no inputs link: a model's replies are not reproducible.
  assert.equal(await page.locator('#inputs-link').count(), 0);
  assert.deepEqual(problems, []);
  await page.close();

  const counts = await stopModel();
  const generate = counts.match(/^stage generate: 1 request\(s\), (\d+) image\(s\)/m);
  assert.ok(generate && Number(generate[1]) > 0, `the draft question came with frames:\n${counts}`);
  assert.match(counts, /^stage evaluate_predicates: [1-9]/m);
});
