// Accessibility: axe-core (through @axe-core/playwright) finds no serious or critical
// problem on the page idle and after a finished offline run, at 1280x800 and at 390x844
// (a phone). Every test fails on any console or page error too.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { AxeBuilder } from '@axe-core/playwright';
import { appFixture, choose, openApp, runToTheEnd, shot } from './harness.mjs';


const app = appFixture('pddl-art-e2e-a11y-');

/** The serious and critical findings on `page`, one line each (rule, impact, where). */
async function findings(page) {
  const { violations } = await new AxeBuilder({ page }).analyze();
  return violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .flatMap((v) => v.nodes.map((n) => `${v.id} (${v.impact}): ${n.target.join(' ')}: ${n.failureSummary.replace(/\s+/g, ' ')}`));
}

for (const [width, height] of [
  [1280, 800],
  [390, 844],
]) {
  test(`no serious or critical accessibility findings at ${width}x${height}, idle and after a run`, async () => {
    const { page, problems } = await openApp(app.context, app.base);
    await page.setViewportSize({ width, height });
    await page.locator('#start:enabled').waitFor({ timeout: 20000 });
    assert.deepEqual(await findings(page), [], 'idle');
    await choose(page, { task: 'check-oil', seed: 0, provider: 'builtin', method: 'pddl-art' });
    await runToTheEnd(page);
    await page.locator('#timeline').waitFor({ timeout: 30000 });
    await shot(page, `a11y-${width}x${height}`);
    assert.deepEqual(await findings(page), [], 'after a run');
    // The check can fail: a planted image without a text alternative is found.
    await page.evaluate(() => document.body.append(Object.assign(document.createElement('img'), { src: 'data:,' })));
    assert.ok((await findings(page)).some((f) => f.startsWith('image-alt')), 'axe finds a planted problem');
    assert.deepEqual(problems, []);
    await page.close();
  });
}
