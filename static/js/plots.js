// Live plots (uPlot, copied from npm into static/vendor/ by .ci/install-deps): the chosen joint's
// angle against its target, its torque, every foot's vertical force, body height and forward
// speed.
//
// Memory stays flat however long the page runs: samples go into one preallocated ring
// (ring.js, 3000 samples = 30 s at 100 Hz) and the plots get views of it. Drawing is decoupled
// from telemetry: messages only mark the plots dirty, a requestAnimationFrame loop redraws at
// most 30 times a second, and nothing is drawn while the tab is hidden. The time each redraw
// takes is kept (plotStats) for the soak measurement.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { RingColumns } from './ring.js';
import { on } from './bus.js';
import { JOINT_NAMES } from './state.js';

const CAPACITY = 3000;
const MIN_FRAME_MS = 1000 / 30;
const SPEED_WINDOW_S = 0.5;
// Column layout of the ring.
const C_T = 0;
const C_ANGLE = 1;           // 18 columns
const C_TARGET = C_ANGLE + 18;
const C_TORQUE = C_TARGET + 18;
const C_FZ = C_TORQUE + 18;  // 6 columns
const C_HEIGHT = C_FZ + 6;
const C_Y = C_HEIGHT + 1;
const C_SPEED = C_Y + 1;
const COLUMNS = C_SPEED + 1;

export const LEG_COLOURS = ['#4e79a7', '#f28e2b', '#59a14f', '#e15759', '#b07aa1', '#9c755f'];

const ring = new RingColumns(CAPACITY, COLUMNS);
const sample = new Float64Array(COLUMNS);
const plots = {};
let joint = 3;            // leg1.hip1: the study's joint
let windowS = 10;
let dirty = false;
let lastDraw = 0;
let lastT = -1;
const frameMs = new Float64Array(600);
let frameCount = 0;
let samplesIn = 0;

/** Redraw timing and what the plots hold, for tests and the soak script. */
export function plotStats() {
  const n = Math.min(frameCount, frameMs.length);
  const times = Array.from(frameMs.subarray(0, n)).sort((a, b) => a - b);
  const pct = (q) => (n ? times[Math.min(n - 1, Math.floor(q * n))] : 0);
  const points = {};
  for (const [name, p] of Object.entries(plots)) points[name] = p.data[0]?.length ?? 0;
  return {
    samplesIn, ringLength: ring.length, frames: frameCount, points,
    frameMsMean: n ? times.reduce((a, b) => a + b, 0) / n : 0,
    frameMsP95: pct(0.95), frameMsMax: n ? times[n - 1] : 0,
  };
}

function makePlot(container, series, extra = {}) {
  const width = Math.max(240, container.clientWidth || 400);
  const opts = {
    width,
    height: extra.height ?? 190,
    legend: { live: false },
    cursor: { drag: { x: false, y: false } },
    scales: { x: { time: false }, ...(extra.scales ?? {}) },
    axes: extra.axes ?? [{ label: 't (s)', size: 36 }, { size: 52 }],
    series: [{ label: 't' }, ...series],
  };
  const data = [new Float64Array(0), ...series.map(() => new Float64Array(0))];
  return new uPlot(opts, data, container);
}

export function initPlots() {
  const select = document.getElementById('plot-joint');
  for (const [i, name] of JOINT_NAMES.entries()) {
    select.append(new Option(name, String(i), i === joint, i === joint));
  }
  select.addEventListener('change', () => {
    joint = Number(select.value);
    dirty = true;
  });
  const win = document.getElementById('plot-window');
  win.addEventListener('change', () => {
    windowS = Number(win.value);
    dirty = true;
  });

  plots.angle = makePlot(document.getElementById('plot-angle'), [
    { label: 'angle', stroke: '#1f5fbf', width: 2 },
    { label: 'target', stroke: '#888', width: 1.5, dash: [6, 4] },
  ]);
  plots.torque = makePlot(document.getElementById('plot-torque'), [
    { label: 'torque', stroke: '#c4461a', width: 2 },
  ]);
  plots.force = makePlot(document.getElementById('plot-force'),
    LEG_COLOURS.map((c, l) => ({ label: `leg${l}`, stroke: c, width: 1.5 })));
  plots.body = makePlot(document.getElementById('plot-body'), [
    { label: 'height (m)', stroke: '#2a7f62', width: 2, scale: 'm' },
    { label: 'speed (m/s)', stroke: '#7b3fa0', width: 1.5, scale: 'mps' },
  ], {
    scales: { m: {}, mps: {} },
    axes: [{ label: 't (s)', size: 36 }, { scale: 'm', size: 52 },
      { scale: 'mps', side: 1, size: 52, grid: { show: false } }],
  });

  const resize = new ResizeObserver((entries) => {
    for (const entry of entries) {
      const p = Object.values(plots).find((q) => q.root.parentElement === entry.target);
      const w = Math.floor(entry.contentRect.width);
      if (p && w > 0 && Math.abs(p.width - w) > 2) p.setSize({ width: w, height: p.height });
    }
  });
  for (const p of Object.values(plots)) resize.observe(p.root.parentElement);

  on('telemetry', addSample);
  on('session-changed', clear);
  on('reset-local', clear);
  requestAnimationFrame(loop);
}

function clear() {
  ring.clear();
  lastT = -1;
  dirty = true;
}

function addSample(t) {
  // A reset restarts the clock: old history would draw a line back in time.
  if (t.t_s < lastT) ring.clear();
  lastT = t.t_s;
  sample[C_T] = t.t_s;
  const j = t.joints;
  for (let i = 0; i < 18; i++) {
    sample[C_ANGLE + i] = j.angle_deg[i];
    sample[C_TARGET + i] = j.target_deg[i];
    sample[C_TORQUE + i] = j.torque_nm[i];
  }
  for (let l = 0; l < 6; l++) sample[C_FZ + l] = t.feet.fz_n[l];
  sample[C_HEIGHT] = t.body.height_m;
  sample[C_Y] = t.body.position_m[1];
  sample[C_SPEED] = forwardSpeed(t.t_s, t.body.position_m[1]);
  ring.push(sample);
  samplesIn++;
  dirty = true;
}

/** +Y speed over the last half second of samples (telemetry is at most 200 Hz, so a short
 *  backwards scan). */
function forwardSpeed(tNow, yNow) {
  for (let i = 0; i < ring.length; i++) {
    const tb = ring.back(C_T, i);
    if (tNow - tb >= SPEED_WINDOW_S) return (yNow - ring.back(C_Y, i)) / (tNow - tb);
  }
  if (ring.length === 0) return 0;
  const tb = ring.back(C_T, ring.length - 1);
  return tNow > tb ? (yNow - ring.back(C_Y, ring.length - 1)) / (tNow - tb) : 0;
}

function loop(now) {
  requestAnimationFrame(loop);
  if (!dirty || document.hidden || now - lastDraw < MIN_FRAME_MS) return;
  const panel = document.getElementById('panel-watch');
  if (panel.hidden) return;  // plots catch up when the Watch tab shows again
  lastDraw = now;
  dirty = false;
  const t0 = performance.now();
  draw();
  // uPlot paints in a microtask queued by setData; this one runs after it, so the time
  // includes the painting, not only the bookkeeping.
  queueMicrotask(() => {
    frameMs[frameCount % frameMs.length] = performance.now() - t0;
    frameCount++;
  });
}

function draw() {
  const cols = ring.toArrays();
  const t = cols[C_T];
  // Only the chosen history window goes to the plots.
  let start = 0;
  if (t.length) {
    const from = t[t.length - 1] - windowS;
    let lo = 0;
    let hi = t.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (t[mid] < from) lo = mid + 1;
      else hi = mid;
    }
    start = lo;
  }
  const v = (c) => cols[c].subarray(start);
  const x = v(C_T);
  plots.angle.setData([x, v(C_ANGLE + joint), v(C_TARGET + joint)]);
  plots.torque.setData([x, v(C_TORQUE + joint)]);
  plots.force.setData([x, v(C_FZ), v(C_FZ + 1), v(C_FZ + 2), v(C_FZ + 3), v(C_FZ + 4), v(C_FZ + 5)]);
  plots.body.setData([x, v(C_HEIGHT), v(C_SPEED)]);
}
