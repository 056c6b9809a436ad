// End-to-end harness: starts the real `hexapod serve` on a free loopback port with a fresh data
// directory (as tests/server/harness.py does) and drives Debian's Chromium headless through
// playwright-core. Used by the *.test.mjs files (node:test) and by soak.mjs.
//
// Environment: HEXAPOD (the server binary), E2E_OUT (where screenshots go; the build's test
// output directory under ctest), CHROMIUM (default: `command -v chromium`).

import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, existsSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

const here = path.dirname(fileURLToPath(import.meta.url));
export const SOURCE_DIR = path.resolve(here, '..', '..');
export const TESTDATA = path.join(SOURCE_DIR, 'tests', 'testdata');
export const OUT_DIR = process.env.E2E_OUT || path.join(SOURCE_DIR, 'build', 'tests', 'e2e');

// playwright-core lives in tools/node (installed by .ci/install-deps from its lock file).
const require = createRequire(path.join(SOURCE_DIR, 'tools', 'node', 'package.json'));
const { chromium } = require('playwright-core');

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export class Server {
  constructor({ tokens = null, extraArgs = [] } = {}) {
    this.tmp = mkdtempSync(path.join(tmpdir(), 'hexapod-e2e-'));
    this.dataDir = path.join(this.tmp, 'data');
    this.tokens = tokens;
    this.extraArgs = extraArgs;
    this.logPath = path.join(this.tmp, 'server.log');
  }

  async start() {
    const binary = process.env.HEXAPOD || 'hexapod';
    const portFile = path.join(this.tmp, 'port');
    rmSync(portFile, { force: true });
    const args = ['serve', '--port', String(this.fixedPort ?? 0), '--data', this.dataDir, '--port-file', portFile,
      '--job-threads', '2', ...this.extraArgs];
    if (this.tokens) {
      const file = path.join(this.tmp, 'tokens.txt');
      writeFileSync(file, this.tokens.map((t) => t.join(' ')).join('\n') + '\n');
      args.push('--tokens', file);
    }
    const { openSync } = await import('node:fs');
    const log = openSync(this.logPath, 'a');
    this.proc = spawn(binary, args, { stdio: ['ignore', log, log] });
    this.exited = new Promise((resolve) => this.proc.on('exit', (code, sig) => resolve({ code, sig })));
    const deadline = Date.now() + 20000;
    while (Date.now() < deadline) {
      if (this.proc.exitCode !== null) throw new Error(`server exited with ${this.proc.exitCode}:\n${this.log()}`);
      if (existsSync(portFile)) {
        const text = readFileSync(portFile, 'utf8').trim();
        if (text) {
          this.port = Number(text);
          return this;
        }
      }
      await sleep(50);
    }
    throw new Error(`server did not start:\n${this.log()}`);
  }

  get url() {
    return `http://127.0.0.1:${this.port}`;
  }

  log() {
    try {
      return readFileSync(this.logPath, 'utf8').slice(-6000);
    } catch {
      return '';
    }
  }

  /** SIGTERM, wait; returns the exit code (0 for a graceful stop). */
  async stop() {
    if (!this.proc || this.proc.exitCode !== null) return this.proc?.exitCode ?? null;
    this.proc.kill('SIGTERM');
    const timer = setTimeout(() => this.proc.kill('SIGKILL'), 30000);
    const { code } = await this.exited;
    clearTimeout(timer);
    return code;
  }

  /** Stops and starts again on the same port with the same data directory (a restart). */
  async restart() {
    const code = await this.stop();
    this.fixedPort = this.port;
    await this.start();
    return code;
  }

  async close() {
    const code = await this.stop();
    if (!process.env.HEXAPOD_E2E_KEEP) rmSync(this.tmp, { recursive: true, force: true });
    return code;
  }

  /** JSON REST call (the tests arrange state through the API as a script would). */
  async api(method, p, body, { token, raw = false, contentType = 'application/json' } = {}) {
    const headers = {};
    if (token) headers.Authorization = `Bearer ${token}`;
    if (body !== undefined) headers['Content-Type'] = contentType;
    const res = await fetch(this.url + p, {
      method, headers, body: body === undefined ? undefined : typeof body === 'string' ? body : JSON.stringify(body),
    });
    if (raw) return res;
    const text = await res.text();
    const doc = text ? JSON.parse(text) : null;
    if (!res.ok) throw new Error(`${method} ${p}: ${res.status} ${text}`);
    return doc;
  }
}

export function chromiumPath() {
  if (process.env.CHROMIUM) return process.env.CHROMIUM;
  try {
    return execFileSync('sh', ['-c', 'command -v chromium'], { encoding: 'utf8' }).trim();
  } catch {
    throw new Error('Debian\'s chromium is not installed (apt-get install chromium; .ci/install-deps does it)');
  }
}

/** Debian's Chromium, headless (notes/pitfalls.md's flags). playwright-core's launch() gives
 *  every browser a fresh temporary profile itself (it refuses --user-data-dir). */
export async function launchBrowser() {
  return chromium.launch({
    executablePath: chromiumPath(),
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run',
      '--enable-precise-memory-info',
      // A background tab must keep drawing: the soak measures plotting, not throttling.
      '--disable-background-timer-throttling', '--disable-renderer-backgrounding',
      '--disable-backgrounding-occluded-windows'],
  });
}

/** A page on the dashboard, collecting console errors and page errors for the assertions. */
export async function openDashboard(browser, server, { viewport = { width: 1440, height: 900 }, hash = '' } = {}) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const problems = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  // Chromium's "Failed to load resource" line has no URL; this one names it, and for a file the
  // server says why it found none (its log's static_not_found line).
  page.on('response', (r) => {
    if (r.status() !== 404) return;
    const file = new URL(r.url()).pathname;
    const why = server.log().split('\n').filter((l) => l.includes('static_not_found') && l.includes(file));
    problems.push(`404 for ${r.url()}${why.length ? ` (server: ${why.at(-1).trim()})` : ''}`);
  });
  page.on('dialog', (d) => d.accept());  // "delete this session?" and the like
  await page.goto(`${server.url}/${hash}`);
  try {
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  } catch (err) {
    throw new Error(`the dashboard did not start: ${JSON.stringify(problems)}\n${err.message}`);
  }
  return { page, context, problems };
}

export function screenshotPath(name) {
  mkdirSync(OUT_DIR, { recursive: true });
  return path.join(OUT_DIR, `${name}.png`);
}

/** Polls fn() (in Node) until it returns a truthy value; returns it or throws with `what`. */
export async function until(fn, what, timeoutMs = 20000, everyMs = 100, explain = null) {
  const deadline = Date.now() + timeoutMs;
  let last;
  while (Date.now() < deadline) {
    last = await fn();
    if (last) return last;
    await sleep(everyMs);
  }
  const why = explain ? ` — ${JSON.stringify(await explain())}` : '';
  throw new Error(`timed out after ${timeoutMs} ms waiting for ${what} (last: ${JSON.stringify(last)})${why}`);
}

export { sleep };
