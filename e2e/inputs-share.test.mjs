// The app's other ways in and out: a demo recorded by the CLI uploaded as a folder and as a
// .zip and run; a damaged upload and its defects; a run shared through the proxy and opened
// read-only in a fresh browser; an inputs link that replays a run; a run record opened from
// a file; an oversized share and its 413. Every test fails on any console or page error.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cp, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import {
  PDDL_ART_STAGES,
  appFixture,
  choose,
  cleanup,
  downloadText,
  launch,
  openApp,
  root,
  runToTheEnd,
  scratch,
  shot,
  stageStates,
  startProxy,
} from './harness.mjs';

const cli = process.env.PDDL_ART_CLI ?? path.join(root, 'target/debug/pddl-art');

let demo;
let zip;

// The demo the upload tests use, recorded by the CLI as a folder and as a .zip.
const app = appFixture('pddl-art-e2e-share-', async (dir) => {
  demo = path.join(dir, 'check-oil-demo');
  zip = path.join(dir, 'check-oil-demo.zip');
  for (const out of [demo, zip]) {
    execFileSync(cli, ['demo', 'record', 'check-oil', '--seed', '1', '--out', out], { stdio: 'pipe' });
  }
});

async function chooseUpload(page, input, file) {
  await page.locator('#start:enabled').waitFor({ timeout: 20000 });
  await page.check('#source-upload');
  await page.setInputFiles(input, file);
  await page.locator('#upload-status', { hasText: /MiB/ }).waitFor({ timeout: 20000 });
}

test('a demo recorded by the CLI runs from a folder and from its .zip', async () => {
  const { page, problems } = await openApp(app.context, app.base);
  await chooseUpload(page, '#pick-folder', demo);
  assert.match(await page.textContent('#upload-status'), /^check-oil-demo: \d+ files, [\d.]+ MiB$/);
  await shot(page, '10-upload-chosen');
  await runToTheEnd(page);
  await shot(page, '11-upload-finished');
  const states = await stageStates(page);
  assert.deepEqual(Object.keys(states), PDDL_ART_STAGES);
  assert.ok(Object.values(states).every((s) => s === 'passed' || s === 'corrected'), JSON.stringify(states));
  const fromFolder = await downloadText(page, 'plan');
  assert.equal(fromFolder.trim().split('\n').length, 5, fromFolder);
  // No inputs link for an upload: its run is not reproducible from a task id.
  assert.equal(await page.locator('#inputs-link').count(), 0);

  await chooseUpload(page, '#pick-zip', zip);
  assert.match(await page.textContent('#upload-status'), /^check-oil-demo\.zip, [\d.]+ MiB$/);
  await runToTheEnd(page);
  assert.equal(await downloadText(page, 'plan'), fromFolder);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a damaged upload shows its defect with file and JSON path', async () => {
  const damaged = path.join(app.dir, 'damaged');
  await cp(demo, damaged, { recursive: true });
  const file = path.join(damaged, 'demo.json');
  const json = JSON.parse(await readFile(file, 'utf8'));
  json.frames.count = 'many';
  await writeFile(file, JSON.stringify(json, null, 2));
  const { page, problems } = await openApp(app.context, app.base);
  await chooseUpload(page, '#pick-folder', damaged);
  await page.click('#start');
  const alert = page.locator('#problem');
  await alert.waitFor({ timeout: 30000 });
  await shot(page, '12-damaged-upload');
  const text = await alert.textContent();
  assert.match(text, /^Demonstration defect: /, text);
  assert.match(text, /demo\.json/, text);
  assert.match(text, /frames\.count/, text);
  await page.locator('#start:enabled').waitFor();

  // A file that is not a demo is refused before anything is read.
  await page.setInputFiles('#pick-zip', { name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('hi') });
  await page.locator('#problem', { hasText: /notes\.txt alone is not a demo/ }).waitFor();
  assert.deepEqual(problems, []);
  await page.close();
});

test('a shared run opens read-only in a fresh browser with byte-identical PDDL, and keeps the version shown', async () => {
  const { page, problems } = await openApp(app.context, app.base);
  await choose(page, { task: 'oil-cap', seed: 1, provider: 'builtin-mistakes', method: 'pddl-art' });
  await runToTheEnd(page);
  const domain = await downloadText(page, 'domain.pddl');
  const problem = await downloadText(page, 'problem.pddl');
  const versions = await page.$$eval('#version option', (os) => os.map((o) => o.value));
  assert.ok(versions.length >= 2, `versions: ${versions}`);
  await page.click('#share');
  const link = page.locator('#share-link');
  await link.waitFor({ timeout: 10000 });
  const url = await link.getAttribute('href');
  assert.match(url, new RegExp(`^${app.base}/r/[0-9a-f]{32}$`));
  assert.deepEqual(problems, []);
  await page.close();

  const fresh = await launch(path.join(app.dir, 'fresh-profile'));
  try {
    const { page: other, problems: otherProblems } = await openApp(fresh, url);
    await other.locator('#read-only').waitFor({ timeout: 20000 });
    await other.locator('#plan').waitFor();
    // The 3D view of a shared run: its demo recorded again from its inputs, the record's
    // plan executed again, every step on the timeline.
    await other.locator('#timeline').waitFor({ timeout: 30000 });
    assert.equal(await other.locator('.lane[data-lane="demo"] .interval').count(), 6);
    assert.equal(await other.locator('.view-note').count(), 0);
    assert.equal(await downloadText(other, 'domain.pddl'), domain);
    assert.equal(await downloadText(other, 'problem.pddl'), problem);
    const states = await stageStates(other);
    assert.ok(Object.values(states).includes('corrected'), JSON.stringify(states));
    // The time shown, the version shown and the stage opened go into the address.
    await other.click('#tl-forward');
    await other.click('#tl-forward');
    await other.click('#tl-forward');
    const frameShown = await other.$eval('#timeline', (el) => el.dataset.frame);
    assert.equal(frameShown, '3');
    await other.selectOption('#version', versions[0]);
    await other.click('li[data-stage="syntax"] .stage-head');
    await other.waitForFunction(() => location.hash.includes('v=') && location.hash.includes('stage=syntax'));
    const kept = await other.evaluate(() => location.href);
    assert.match(kept, /#t=\d+\.\d\d&stage=syntax&v=0$/);
    assert.doesNotMatch(kept, /#t=0\.00/);
    await shot(other, '13-shared-read-only');
    const again = await fresh.newPage();
    await again.goto(kept);
    await again.locator('#read-only').waitFor({ timeout: 20000 });
    assert.equal(await again.inputValue('#version'), versions[0]);
    assert.equal(await again.getAttribute('li[data-stage="syntax"] .stage-head', 'aria-pressed'), 'true');
    assert.match(await again.textContent('#domain-title'), /version 0/);
    await again.locator('#timeline').waitFor({ timeout: 30000 });
    await again.waitForFunction((f) => document.querySelector('#timeline')?.dataset.frame === f, frameShown);
    // "Open as a new run" takes its inputs.
    await again.click('#fork');
    assert.equal(await again.locator('#read-only').count(), 0);
    await again.locator('#task option[value="oil-cap"]').waitFor({ state: 'attached' });
    assert.equal(await again.inputValue('#task'), 'oil-cap');
    assert.equal(await again.inputValue('#provider'), 'builtin-mistakes');
    assert.deepEqual(otherProblems, []);
  } finally {
    await fresh.close();
  }
});

test('an inputs link replays an offline run, and an engine mismatch is said', async () => {
  const { page, problems } = await openApp(app.context, app.base);
  await choose(page, { task: 'check-oil', seed: 2, provider: 'builtin', method: 'pddl-art' });
  await runToTheEnd(page);
  const plan = await downloadText(page, 'plan');
  const href = await page.getAttribute('#inputs-link', 'href');
  assert.match(href, /\?task=check-oil&seed=2&style=human&provider=builtin&method=pddl-art&engine=/);
  await page.goto(href);
  await page.locator('#plan').waitFor({ timeout: 90000 });
  assert.equal(await downloadText(page, 'plan'), plan);
  assert.equal(await page.locator('#notice').count(), 0);

  await page.goto(`${app.base}/?task=check-oil&seed=2&engine=0.0.0-old`);
  await page.locator('#plan').waitFor({ timeout: 90000 });
  assert.match(await page.textContent('#notice'), /made with engine 0\.0\.0-old; this page runs engine /);
  assert.equal(await downloadText(page, 'plan'), plan);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a run record opens from a file, and a file that is not one is refused in words', async () => {
  const { page, problems } = await openApp(app.context, app.base);
  await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await runToTheEnd(page);
  const record = await downloadText(page, 'run.json');
  const file = path.join(app.dir, 'run.json');
  await writeFile(file, record);
  const fresh = await openApp(app.context, app.base);
  await fresh.page.locator('#start:enabled').waitFor({ timeout: 20000 });
  await fresh.page.setInputFiles('#open-record', file);
  await fresh.page.locator('#read-only').waitFor();
  assert.match(await fresh.page.textContent('#read-only'), /run\.json, replayed from its record/);
  await fresh.page.locator('#timeline').waitFor({ timeout: 30000 });
  assert.equal(await fresh.page.locator('.lane[data-lane="demo"] .interval').count(), 5);
  assert.equal(await downloadText(fresh.page, 'plan'), await downloadText(page, 'plan'));
  await fresh.page.setInputFiles('#open-record', { name: 'x.json', mimeType: 'application/json', buffer: Buffer.from('{"format": "pddl-art-demo", "version": 1}') });
  await fresh.page.locator('#problem', { hasText: /x\.json: this is a `pddl-art-demo` file/ }).waitFor();
  assert.deepEqual([...problems, ...fresh.problems], []);
  await page.close();
  await fresh.page.close();
});

test('an oversized share gets the proxy\'s readable 413', async () => {
  const smallDir = await scratch('pddl-art-e2e-413-');
  const small = await startProxy(smallDir, { share_body_limit_bytes: 2000 });
  try {
    const { page, problems } = await openApp(app.context, small.url);
    await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
    await runToTheEnd(page);
    await page.click('#share');
    const alert = page.locator('#share-problem');
    await alert.waitFor({ timeout: 10000 });
    await shot(page, '14-share-413');
    assert.match(await alert.textContent(), /^the proxy answered 413: .*2000/);
    assert.deepEqual(problems.filter((p) => !/status of 413/.test(p)), []);
    await page.close();
  } finally {
    small.child.kill();
    await cleanup(smallDir);
  }
});
