import path from 'node:path';
import { writeFile } from 'node:fs/promises';
import { cleanup, launch, openApp, scratch, startProxy } from './harness.mjs';
const dir = await scratch('prof-');
const { child, url } = await startProxy(dir);
const context = await launch(path.join(dir, 'profile'));
try {
  const { page: p } = await openApp(context, url);
  await p.locator('#start:enabled').waitFor({ timeout: 30000 });
  await p.selectOption('#task', 'cooking-prep-2');
  await p.evaluate(() => {
    window.__busy = []; new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__busy.push([e.startTime, e.duration]); }).observe({ type: 'longtask', buffered: false });
  });
  const cdp = await context.newCDPSession(p);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 200 });
  await cdp.send('Profiler.start');
  await p.click('#start');
  await p.locator('#plan').waitFor({ timeout: 120000 });
  const { profile } = await cdp.send('Profiler.stop');
  await writeFile('/tmp/prof/page.cpuprofile', JSON.stringify(profile));
  const r = await p.evaluate(() => {
    const of = (n) => performance.getEntriesByName(n).at(-1)?.startTime;
    const s = of('pddl-art:run-start'), f = of('pddl-art:run-finished');
    const busy = window.__busy.filter(([t]) => t >= s && t <= f).reduce((a, [, d]) => a + d, 0);
    return { run: f - s, busy, n: window.__busy.length, details: document.querySelectorAll('.details li').length, notes: document.querySelectorAll('#notes li').length };
  });
  console.log(JSON.stringify(r));
} finally { await context.close(); child.kill(); await cleanup(dir); }
