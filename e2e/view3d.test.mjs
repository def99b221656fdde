// The 3D view and the timeline end to end: after an offline check-oil run the canvas draws
// the demonstration through WebGL2 (SwiftShader in headless Chromium: the renderer string is
// asserted, so a blank canvas cannot pass), the picture is not blank and changes with the
// frame, Space and the arrow keys drive the timeline, `[`/`]` select actions, scrubbing is
// timed (performance measures), and a lost WebGL context is survived. 1280x800; every test
// fails on any console error or page error.
//
//   node --test e2e/view3d.test.mjs   (after app/build.sh and the proxy's release build)
//   E2E_SCREENSHOTS=/tmp/shots ...    also saves screenshots there
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { appFixture, choose, openApp, runToTheEnd, shot } from './harness.mjs';

const shots = process.env.E2E_SCREENSHOTS;


const app = appFixture('pddl-art-e2e-view3d-');

const canvas = '#view3d-canvas';

/** The canvas as the screen shows it: RGBA pixels of an element screenshot, decoded in the page. */
async function canvasPixels(page, name) {
  const png = await page.locator(canvas).screenshot(shots ? { path: path.join(shots, `${name}.png`) } : {});
  return decodePng(page, png);
}

/** A PNG's RGBA pixels, decoded in the page. */
function decodePng(page, png) {
  return page.evaluate(async (b64) => {
    const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
    const bitmap = await createImageBitmap(blob);
    const c = new OffscreenCanvas(bitmap.width, bitmap.height);
    const ctx = c.getContext('2d');
    ctx.drawImage(bitmap, 0, 0);
    return { width: bitmap.width, height: bitmap.height, data: Array.from(ctx.getImageData(0, 0, bitmap.width, bitmap.height).data) };
  }, png.toString('base64'));
}

/** The share of pixels that differ from the background (the scene's clear colour, sRGB). */
function drawnShare({ data }) {
  const bg = [209, 219, 230];
  let drawn = 0;
  for (let i = 0; i < data.length; i += 4) {
    const d = Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]);
    if (d > 24) drawn += 1;
  }
  return drawn / (data.length / 4);
}

/** The share of pixels that differ between two pictures of the same size. */
function changedShare(a, b) {
  assert.equal(a.data.length, b.data.length);
  let changed = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    const d = Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]);
    if (d > 24) changed += 1;
  }
  return changed / (a.data.length / 4);
}

const frame = (page) => page.$eval('#timeline', (el) => Number(el.dataset.frame));
const drawn = (page) => page.$eval(canvas, (el) => Number(el.dataset.drawn));

/** Presses `key` and waits until the view has drawn what it asks for. */
async function pressAndDraw(page, key) {
  const before = await drawn(page);
  await page.keyboard.press(key);
  await page.waitForFunction(
    ([sel, n]) => Number(document.querySelector(sel).dataset.drawn) > n,
    [canvas, before],
    { timeout: 10000 },
  );
}

test('the 3D view draws check-oil with WebGL2 and the timeline follows the keys', async () => {
  const { page, problems } = await openApp(app.context, app.base);
  await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
  await runToTheEnd(page);
  await page.locator('#timeline').waitFor({ timeout: 60000 });
  await page.waitForFunction((sel) => Number(document.querySelector(sel)?.dataset.drawn) > 0, canvas, { timeout: 30000 });

  // WebGL2 through SwiftShader: the renderer the view uses, and the browser's own name for it.
  const renderer = await page.$eval(canvas, (el) => el.dataset.renderer);
  const unmasked = await page.evaluate(() => {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl?.getExtension('WEBGL_debug_renderer_info');
    return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl?.getParameter(gl.RENDERER);
  });
  console.log(`view3d renderer: ${renderer}; WebGL2: ${unmasked}`);
  assert.match(renderer, /swiftshader/i);
  assert.match(unmasked, /swiftshader/i);
  const size = await page.$eval(canvas, (el) => [el.width, el.height, el.clientWidth, el.clientHeight, devicePixelRatio]);
  assert.equal(size[0], Math.round(size[2] * size[4]), `drawing buffer at the device pixel ratio: ${size}`);
  await shot(page, 'view3d-1-finished');

  await page.focus('#timeline');
  assert.equal(await frame(page), 0);
  const first = await canvasPixels(page, 'view3d-2-frame0');
  const share = drawnShare(first);
  console.log(`frame 0: ${(share * 100).toFixed(1)}% of the canvas drawn`);
  assert.ok(share > 0.05, `the canvas is nearly blank: ${share}`);

  await pressAndDraw(page, 'Shift+ArrowRight');
  assert.equal(await frame(page), 10);
  await pressAndDraw(page, 'ArrowRight');
  assert.equal(await frame(page), 11);
  await pressAndDraw(page, 'ArrowLeft');
  assert.equal(await frame(page), 10);
  const max = await page.$eval('#timeline', (el) => Number(el.getAttribute('aria-valuemax')));
  assert.ok(max > 60, `the demo track has ${max + 1} frames`);

  // Scrubbing: 40 seeks of 10 frames (forward, and back and forth at the end of a short
  // track), each measured from the seek to its frame drawn.
  await page.evaluate(() => performance.clearMeasures('pddl-art:scrub'));
  for (let k = 0; k < 40; k += 1) {
    const at = await frame(page);
    await pressAndDraw(page, at + 10 <= max ? 'Shift+ArrowRight' : 'Shift+ArrowLeft');
  }
  const n = await frame(page);
  assert.ok(n >= Math.min(410, max - 20), `frame ${n} after 40 seeks (last frame ${max})`);
  const later = await canvasPixels(page, `view3d-3-frame${n}`);
  const changed = changedShare(first, later);
  console.log(`frame ${n}: ${(changed * 100).toFixed(2)}% of the pixels differ from frame 0`);
  assert.ok(changed > 0.002, `frame ${n} looks like frame 0 (${changed})`);
  const scrub = await page.evaluate(() => performance.getEntriesByName('pddl-art:scrub').map((m) => m.duration));
  scrub.sort((a, b) => a - b);
  const p95 = scrub[Math.min(scrub.length - 1, Math.floor(scrub.length * 0.95))];
  console.log(`scrubbing: ${scrub.length} seeks, p50 ${scrub[Math.floor(scrub.length / 2)].toFixed(1)} ms, p95 ${p95.toFixed(1)} ms`);
  assert.ok(scrub.length >= 30, `${scrub.length} scrub measures`);
  assert.ok(p95 <= 50, `scrubbing p95 ${p95} ms`);

  // Space plays and pauses.
  const before = await frame(page);
  await page.keyboard.press('Space');
  assert.equal(await page.getAttribute('#tl-play', 'aria-pressed'), 'true');
  await page.waitForFunction((f) => Number(document.querySelector('#timeline').dataset.frame) > f + 3, before, { timeout: 10000 });
  await page.keyboard.press('Space');
  assert.equal(await page.getAttribute('#tl-play', 'aria-pressed'), 'false');
  const paused = await frame(page);
  await page.waitForTimeout(300);
  assert.equal(await frame(page), paused, 'paused playback stays');

  // `]` and `[` walk the plan's actions; the cursor goes to each one's DTW interval.
  const selected = () => page.$eval('#timeline', (el) => el.dataset.selected);
  await page.keyboard.press(']');
  assert.equal(await selected(), '0');
  const start0 = await frame(page);
  await page.keyboard.press(']');
  assert.equal(await selected(), '1');
  assert.ok((await frame(page)) > start0, 'the second action starts later in the demonstration');
  await page.keyboard.press('[');
  assert.equal(await selected(), '0');
  assert.equal(await frame(page), start0);
  assert.equal(await page.$eval('#tl-action', (s) => s.value), '0');
  assert.equal(await page.locator('.lane[data-lane="demo"] .interval').count(), 5);
  assert.equal(await page.locator('.interval.selected').count(), 2, 'selected on both lanes');
  await pressAndDraw(page, 'ArrowRight');
  await canvasPixels(page, 'view3d-4-selected');

  // Selection is one thing: a plan step chosen in the plan is selected in the stages, the
  // predicate table and the timeline; chosen in the table, everywhere again.
  await page.click('#plan li:nth-child(3) .step-link');
  assert.equal(await selected(), '2');
  assert.equal(await page.getAttribute('#plan li:nth-child(3) .step-link', 'aria-pressed'), 'true');
  // In the stages: the step's segment line and its predicate question's exchange.
  assert.equal(await page.locator('li[data-stage="cross_validation"] .step-link.selected').count(), 2);
  assert.equal(await page.locator('#predicates tbody.selected').getAttribute('data-step'), '2');
  const rows = await page.locator('#predicates tbody[data-step="2"] tr').count();
  assert.ok(rows >= 2, `step 3 has ${rows} predicate rows`);
  assert.match(await page.textContent('#predicates tbody[data-step="2"]'), /\(pull_out dipstick\).*same on both/s);
  // The state at the cursor follows the selection: before step 3, what it changes, the goals.
  assert.equal(await page.textContent('#state-title'), 'State: Before step 3 (pull_out dipstick)');
  assert.match(await page.textContent('#state-at .state-change'), /\(holding dipstick\)|\(rests_at dipstick dipstick_tube\)/);
  assert.ok((await page.locator('#state-goals .goal.holds').count()) >= 1);
  assert.equal(await page.locator('#state-goals .goal.unmet').count(), 0);
  await page.click('#predicates tbody[data-step="0"] .step-link');
  assert.equal(await selected(), '0');
  assert.equal(await page.getAttribute('#plan li:nth-child(1) .step-link', 'aria-pressed'), 'true');
  await shot(page, 'view3d-4b-selected-everywhere');

  // The execution lane: click into it.
  const lane = page.locator('.lane[data-lane="execution"] .lane-body');
  const box = await lane.boundingBox();
  await page.mouse.click(box.x + box.width * 0.3, box.y + box.height / 2);
  assert.equal(await page.$eval('#timeline', (el) => el.dataset.lane), 'execution');
  await page.waitForFunction((sel) => document.querySelector(sel).dataset.status === 'ready', canvas);
  await shot(page, 'view3d-5-execution');

  // Orbit and zoom change the picture.
  const beforeOrbit = await canvasPixels(page, 'view3d-6-before-orbit');
  const c = await page.locator(canvas).boundingBox();
  const drawnBefore = await drawn(page);
  await page.mouse.move(c.x + c.width / 2, c.y + c.height / 2);
  await page.mouse.down();
  await page.mouse.move(c.x + c.width / 2 + 120, c.y + c.height / 2 + 20, { steps: 4 });
  await page.mouse.up();
  await page.mouse.wheel(0, -300);
  await page.waitForFunction(([sel, d]) => Number(document.querySelector(sel).dataset.drawn) > d, [canvas, drawnBefore]);
  await page.waitForTimeout(100);
  const orbited = await canvasPixels(page, 'view3d-7-orbited');
  assert.ok(changedShare(beforeOrbit, orbited) > 0.01, 'orbiting changes the picture');

  // Save PNG: the picture shown, at the canvas's drawing-buffer size, not blank.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#view3d-png')]);
  assert.equal(download.suggestedFilename(), 'pddl-art-view.png');
  const png = await readFile(await download.path());
  assert.equal(png.subarray(1, 4).toString('latin1'), 'PNG');
  const [w, h] = [png.readUInt32BE(16), png.readUInt32BE(20)];
  assert.deepEqual([w, h], await page.$eval(canvas, (el) => [el.width, el.height]));
  const saved = await decodePng(page, png);
  // The scene on its background: neither a cleared buffer (all background) nor an unread
  // one (transparent black, no background at all).
  const savedShare = drawnShare(saved);
  assert.ok(savedShare > 0.05 && savedShare < 0.95, `the saved PNG is not the view: ${savedShare} of it drawn`);

  // A lost WebGL context is survived: the view says so, then draws again when it is restored.
  await page.evaluate((sel) => {
    window.__lose = document.querySelector(sel).getContext('webgl2').getExtension('WEBGL_lose_context');
    window.__lose.loseContext();
  }, canvas);
  await page.waitForFunction((sel) => document.querySelector(sel).dataset.status === 'lost', canvas);
  await page.evaluate(() => window.__lose.restoreContext());
  await page.waitForFunction((sel) => document.querySelector(sel).dataset.status === 'ready', canvas, { timeout: 20000 });
  await pressAndDraw(page, 'ArrowRight');
  const restored = await canvasPixels(page, 'view3d-8-restored');
  assert.ok(drawnShare(restored) > 0.05, 'the restored context draws');

  assert.deepEqual(problems, []);
  await page.close();
});
