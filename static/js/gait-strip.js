// The gait strip: one row per leg, stance drawn dark and swing light along the last seconds of
// telemetry (feet.phase), so the tripod pattern — legs 0, 2, 4 against 1, 3, 5 — is visible at a
// glance. History is a fixed ring of phase codes; each redraw paints runs of equal phase as one
// rectangle.

import { RingCodes } from './ring.js';
import { on } from './bus.js';
import { LEG_NAMES } from './state.js';

const CODES = { stance: 1, swing: 2, stand: 3 };
const WINDOW_S = 10;
const ring = new RingCodes(2400, 6);   // ≥ 10 s at 200 Hz
const codes = new Uint8Array(6);
let canvas;
let ctx;
let dirty = false;
let lastT = -1;
let colours;

export function gaitStats() {
  return { samples: ring.length };
}

export function initGaitStrip() {
  canvas = document.getElementById('gait-strip');
  ctx = canvas.getContext('2d');
  document.getElementById('gait-window').textContent = String(WINDOW_S);
  const css = getComputedStyle(document.documentElement);
  colours = {
    1: css.getPropertyValue('--stance').trim() || '#2f4b7c',
    2: css.getPropertyValue('--swing').trim() || '#ffd166',
    3: css.getPropertyValue('--stand').trim() || '#bbb',
    text: css.getPropertyValue('--text').trim() || '#222',
    grid: css.getPropertyValue('--border').trim() || '#ccc',
  };
  new ResizeObserver(() => {
    canvas.width = Math.max(200, Math.floor(canvas.clientWidth * devicePixelRatio));
    canvas.height = Math.floor(canvas.clientHeight * devicePixelRatio);
    dirty = true;
  }).observe(canvas);
  on('telemetry', (t) => {
    if (t.t_s < lastT) ring.clear();
    lastT = t.t_s;
    for (let l = 0; l < 6; l++) codes[l] = CODES[t.feet.phase[l]] ?? 0;
    ring.push(t.t_s, codes);
    dirty = true;
  });
  on('session-changed', () => {
    ring.clear();
    lastT = -1;
    dirty = true;
  });
  const loop = () => {
    requestAnimationFrame(loop);
    if (dirty && !document.hidden && canvas.offsetParent !== null) {
      dirty = false;
      draw();
    }
  };
  requestAnimationFrame(loop);
}

function draw() {
  const W = canvas.width;
  const H = canvas.height;
  const dpr = devicePixelRatio;
  // Labels follow the page's text size (projector mode makes it larger).
  const rem = parseFloat(getComputedStyle(document.documentElement).fontSize) || 15;
  const labelW = 6.2 * rem * dpr;
  const rowH = H / 6;
  ctx.clearRect(0, 0, W, H);
  ctx.font = `${Math.min(rowH / dpr - 4, 0.8 * rem) * dpr}px system-ui, sans-serif`;
  ctx.textBaseline = 'middle';
  for (let l = 0; l < 6; l++) {
    ctx.fillStyle = colours.text;
    ctx.fillText(`${l} ${LEG_NAMES[l]}`, 4 * dpr, (l + 0.5) * rowH);
  }
  if (!ring.length) return;
  const tEnd = lastT;
  const tStart = tEnd - WINDOW_S;
  const xOf = (t) => labelW + ((t - tStart) / WINDOW_S) * (W - labelW);
  // Runs of equal phase per leg become one rectangle each.
  for (let l = 0; l < 6; l++) {
    let runStart = null;
    let runCode = 0;
    let prevT = null;
    const flush = (tTo) => {
      if (runStart === null || !runCode) return;
      const x0 = Math.max(labelW, xOf(runStart));
      const x1 = xOf(tTo);
      if (x1 <= x0) return;
      ctx.fillStyle = colours[runCode];
      ctx.fillRect(x0, l * rowH + 2 * dpr, x1 - x0, rowH - 4 * dpr);
    };
    ring.forEach((t, i) => {
      const c = ring.codes[l][i];
      if (c !== runCode) {
        flush(t);
        runStart = t;
        runCode = c;
      }
      prevT = t;
    });
    flush(prevT);
  }
  // Second marks.
  ctx.strokeStyle = colours.grid;
  ctx.lineWidth = 1;
  for (let s = Math.ceil(tStart); s <= tEnd; s++) {
    const x = Math.round(xOf(s)) + 0.5;
    if (x < labelW) continue;
    ctx.beginPath();
    ctx.moveTo(x, 0);
    ctx.lineTo(x, H);
    ctx.stroke();
  }
}
