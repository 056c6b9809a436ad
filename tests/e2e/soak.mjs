#!/usr/bin/env node
// Memory and plotting soak (not a ctest: it runs for minutes). Keeps the dashboard on one walking
// session at 50 Hz telemetry (and 15 fps frames, as a user would watch it) and prints, every
// interval, the page's JS heap (CDP Performance.getMetrics, before and after a forced GC), DOM
// node count, telemetry samples received and the plots' redraw times (mean, p95, max of the
// last 600 redraws). Flat "heap after GC" and a steady redraw time are the pass criteria of
// issue 8.
//
//   HEXAPOD=build/server/hexapod node tests/e2e/soak.mjs [--minutes 10] [--every 30] [--no-frames]

import { Server, launchBrowser, openDashboard, sleep } from './harness.mjs';

const arg = (name, dflt) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? Number(process.argv[i + 1]) : dflt;
};
const minutes = arg('minutes', 10);
const every = arg('every', 30);
const frames = !process.argv.includes('--no-frames');

const server = await new Server().start();
const session = await server.api('POST', '/api/sessions', { name: 'soak', seed: 3 });
const browser = await launchBrowser();
const { page, problems } = await openDashboard(browser, server, { viewport: { width: 1440, height: 900 } });
if (!frames) await page.selectOption('#view-fps', '0');
await page.selectOption('#ctl-hz', '50');
const cdp = await page.context().newCDPSession(page);
await cdp.send('Performance.enable');
await cdp.send('HeapProfiler.enable');

async function metrics() {
  const { metrics: m } = await cdp.send('Performance.getMetrics');
  const get = (n) => m.find((x) => x.name === n)?.value ?? NaN;
  return { used: get('JSHeapUsedSize'), total: get('JSHeapTotalSize'), nodes: get('Nodes'), listeners: get('JSEventListeners') };
}

const mb = (b) => (b / 1048576).toFixed(2);
const rows = [];
const start = Date.now();
let lastSamples = 0;
let resets = 0;
console.log(`soak: ${minutes} min, 50 Hz telemetry, frames ${frames ? '15 fps' : 'off'}, server ${server.url}`);
console.log('   t_s  heap_MB  heap_after_gc_MB  total_MB  nodes  listeners  samples/s  redraws  redraw_ms_mean  p95   max   frames_drawn');
for (let k = 0; ; k++) {
  const elapsed = (Date.now() - start) / 1000;
  const before = await metrics();
  await cdp.send('HeapProfiler.collectGarbage');
  const after = await metrics();
  const p = await page.evaluate(() => window.hexapodLab.plots());
  const v = await page.evaluate(() => window.hexapodLab.view());
  const rate = k === 0 ? 0 : (p.samplesIn - lastSamples) / every;
  lastSamples = p.samplesIn;
  const row = { t: elapsed, heap: before.used, heapGc: after.used, total: after.total, nodes: after.nodes,
    listeners: after.listeners, rate, redraws: p.frames, mean: p.frameMsMean, p95: p.frameMsP95, max: p.frameMsMax, drawn: v.drawn };
  rows.push(row);
  console.log(`${elapsed.toFixed(0).padStart(6)}  ${mb(row.heap).padStart(7)}  ${mb(row.heapGc).padStart(16)}  ${mb(row.total).padStart(8)}  ${String(row.nodes).padStart(5)}  ${String(row.listeners).padStart(9)}  ${rate.toFixed(1).padStart(9)}  ${String(row.redraws).padStart(7)}  ${row.mean.toFixed(2).padStart(14)}  ${row.p95.toFixed(2).padStart(4)}  ${row.max.toFixed(1).padStart(5)}  ${String(row.drawn).padStart(12)}`);
  if (elapsed >= minutes * 60) break;
  // A walk that diverges stops its telemetry: reset it so the page keeps receiving 50 Hz.
  const s = await server.api('GET', `/api/sessions/${session.id}`);
  if (s.state.status !== 'running') {
    resets++;
    await server.api('POST', `/api/sessions/${session.id}/control`, { action: 'reset' });
    if (s.state.status !== 'running') await server.api('POST', `/api/sessions/${session.id}/control`, { action: 'play' }).catch(() => {});
  }
  await sleep(Math.max(0, (k + 1) * every * 1000 - (Date.now() - start)));
}

// Summary: growth of the retained heap between the first minute and the end.
const settled = rows.find((r) => r.t >= 60) ?? rows[0];
const last = rows[rows.length - 1];
const heaps = rows.slice(1).map((r) => r.heapGc);
console.log('\nsummary');
console.log(`  heap after GC: ${mb(settled.heapGc)} MB at ${settled.t.toFixed(0)} s → ${mb(last.heapGc)} MB at ${last.t.toFixed(0)} s `
  + `(min ${mb(Math.min(...heaps))}, max ${mb(Math.max(...heaps))} MB)`);
console.log(`  DOM nodes: ${settled.nodes} → ${last.nodes}; listeners: ${settled.listeners} → ${last.listeners}`);
console.log(`  telemetry: ${(last.rate).toFixed(1)} samples/s at the end; ${resets} session resets`);
console.log(`  redraw time (last 600 redraws at the end): mean ${last.mean.toFixed(2)} ms, p95 ${last.p95.toFixed(2)} ms, max ${last.max.toFixed(1)} ms`);
console.log(`  redraws: ${last.redraws} in ${last.t.toFixed(0)} s (${(last.redraws / last.t).toFixed(1)}/s); frames drawn: ${last.drawn}`);
console.log(`  console problems: ${problems.length ? JSON.stringify(problems.slice(0, 5)) : 'none'}`);
await browser.close();
await server.close();
