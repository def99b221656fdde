// What every e2e file shares: the proxy serving dist/ (app/build.sh's output) on a free
// loopback port with its own shared-runs database, headless Debian Chromium through
// playwright-core at 1280x800, pages that collect every console error and page error, and
// screenshots when E2E_SCREENSHOTS names a folder.
import assert from 'node:assert/strict';
import { after, before } from 'node:test';
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { mkdir, mkdtemp, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const proxyBin = process.env.PDDL_ART_PROXY ?? path.join(root, 'target/release/pddl-art-proxy');
const dist = process.env.PDDL_ART_DIST ?? path.join(root, 'dist');
const shots = process.env.E2E_SCREENSHOTS;

export const PDDL_ART_STAGES = [
  'generate',
  'syntax',
  'feasibility',
  'initial_state',
  'plan_semantics',
  'execution',
  'cross_validation',
];

export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  // The page's 3D view starts WebGL2 on every load (SwiftShader here).
  '--enable-unsafe-swiftshader',
];

/** A folder under the system's temporary folder, removed by `cleanup`. */
export async function scratch(prefix) {
  return mkdtemp(path.join(tmpdir(), prefix));
}

/**
 * Starts the proxy serving dist/ with a fresh runs database in `dir`; `limits` become its
 * config's `[limits]` table, `config` (TOML text, such as `[[endpoint]]` tables) is added to
 * the config, and `env` is the whole environment besides PATH (no key of the user's leaks
 * in). Resolves to { child, url }.
 */
export async function startProxy(dir, limits = {}, { config: extra = '', env = {} } = {}) {
  assert.ok(existsSync(path.join(dist, 'index.html')), 'dist/ is missing: run app/build.sh');
  assert.ok(existsSync(proxyBin), `${proxyBin} is missing: cargo build --release -p pddl-art-proxy`);
  const args = ['--listen', '127.0.0.1:0', '--app-dir', dist, '--runs-db', path.join(dir, 'runs.sqlite3')];
  if (Object.keys(limits).length > 0 || extra) {
    const config = path.join(dir, 'proxy.toml');
    const lines = Object.entries(limits).map(([k, v]) => `${k} = ${v}`);
    const table = lines.length > 0 ? `[limits]\n${lines.join('\n')}\n` : '';
    await writeFile(config, `${extra}\n${table}`);
    args.push('--config', config);
  }
  return new Promise((resolve, reject) => {
    const child = spawn(proxyBin, args, {
      stdio: ['ignore', 'pipe', 'pipe'],
      env: { PATH: process.env.PATH, ...env },
    });
    let out = '';
    let err = '';
    const timer = setTimeout(() => reject(new Error(`the proxy did not start:\n${out}\n${err}`)), 15000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/listening on (http:\/\/127\.0\.0\.1:\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, url: m[1] });
      }
    });
    child.stderr.on('data', (chunk) => {
      err += chunk;
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`the proxy exited (${code}):\n${out}\n${err}`));
    });
  });
}

/** A persistent Chromium context with its profile in `dir`. */
export async function launch(dir) {
  if (shots) await mkdir(shots, { recursive: true });
  return chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1280, height: 800 },
    acceptDownloads: true,
    args: CHROMIUM_ARGS,
  });
}

/** A fresh page of `context` at `url` whose console errors and page errors are collected. */
export async function openApp(context, url) {
  const page = await context.newPage();
  const problems = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console error: ${msg.text()}`);
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  page.on('worker', (worker) => {
    worker.on('console', (msg) => {
      if (msg.type() === 'error') problems.push(`worker console error: ${msg.text()}`);
    });
  });
  await page.goto(url, { waitUntil: 'domcontentloaded' });
  return { page, problems };
}

export async function shot(page, name) {
  if (shots) await page.screenshot({ path: path.join(shots, `${name}.png`), fullPage: true });
}

/** Waits for the worker's Ready and the task list, then fills the inputs. */
export async function choose(page, { task, seed, provider, method }) {
  await page.locator('#start:enabled').waitFor({ timeout: 20000 });
  await page.locator(`#task option[value="${task}"]`).waitFor({ state: 'attached' });
  await page.selectOption('#task', task);
  await page.fill('#seed', String(seed));
  await page.selectOption('#provider', provider);
  await page.selectOption('#method', method);
}

export async function runToTheEnd(page) {
  await page.click('#start');
  await page.locator('#plan').waitFor({ timeout: 90000 });
}

export async function stageStates(page) {
  return page.$$eval('li[data-stage]', (items) =>
    Object.fromEntries(items.map((li) => [li.dataset.stage, li.dataset.state])),
  );
}

/** The text of a download link's Blob (`domain.pddl`, `plan`, `run.json`). */
export async function downloadText(page, name) {
  return page.evaluate(async (n) => {
    const a = document.querySelector(`.downloads a[download="${n}"]`);
    return (await fetch(a.href)).text();
  }, name);
}

export async function cleanup(...dirs) {
  for (const dir of dirs) if (dir) await rm(dir, { recursive: true, force: true });
}

/**
 * One proxy and one browser for a test file: `before` makes a scratch folder, runs
 * `prepare(dir)` if given, and starts the proxy (its runs database in the folder) and a
 * browser context; `after` stops both and removes the folder. The returned object's `dir`,
 * `base` (the proxy's URL) and `context` are set once `before` has run.
 */
export function appFixture(prefix, prepare) {
  const app = { dir: undefined, base: undefined, context: undefined, proxy: undefined };
  before(async () => {
    app.dir = await scratch(prefix);
    if (prepare) await prepare(app.dir);
    ({ child: app.proxy, url: app.base } = await startProxy(app.dir));
    app.context = await launch(path.join(app.dir, 'profile'));
  });
  after(async () => {
    await app.context?.close();
    app.proxy?.kill();
    await cleanup(app.dir);
  });
  return app;
}
