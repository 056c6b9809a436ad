// The live rendered view: binary frame messages (frames.js) drawn on a canvas, with camera
// controls (drag to orbit, wheel to zoom, follow / top buttons, arrow keys when focused).
//
// The server renders only while someone asks, at most at the rate asked, latest-wins per client;
// the page does the same on its side: while one JPEG is decoding, newer frames replace the
// waiting one instead of queueing, so a slow machine shows fewer frames, never late ones.
//
// A server without frames (an older build, or frames not wired yet) either refuses the frames
// command or just never sends one; either way the view says so plainly instead of staying black.

import { parseFrame, FORMAT_JPEG } from './frames.js';
import { on } from './bus.js';
import { requestFrames } from './session-stream.js';
import { state } from './state.js';

const NO_FRAMES_AFTER_MS = 4000;
const CAMERA_SEND_MS = 100;   // camera updates while dragging: at most 10 commands per second

const camera = { mode: 'follow', azimuth_deg: 30, elevation_deg: 25, distance_m: 1.6 };
const stats = {
  received: 0, drawn: 0, bad: 0, lastFrame: -1, lastT: NaN, width: 0, height: 0,
  fps: 0, refused: null,
};
let el;
let fps = 15;
let decoding = false;
let waiting = null;      // the newest frame not yet decoded
let fpsWindow = [];
let cameraTimer = null;
let lastCameraSend = 0;
let noFramesTimer = null;

export function viewStats() {
  return { ...stats, camera: { ...camera }, overlay: el?.overlay.dataset.kind };
}

export function initView() {
  el = {
    view: document.getElementById('view'),
    canvas: document.getElementById('view-canvas'),
    overlay: document.getElementById('view-overlay'),
    message: document.getElementById('view-message'),
    info: document.getElementById('view-info'),
    follow: document.getElementById('cam-follow'),
    top: document.getElementById('cam-top'),
    orbit: document.getElementById('cam-orbit'),
    fps: document.getElementById('view-fps'),
  };
  el.ctx = el.canvas.getContext('2d');
  el.follow.addEventListener('click', () => setMode('follow'));
  el.top.addEventListener('click', () => setMode('top'));
  el.orbit.addEventListener('click', () => setMode('orbit'));
  el.fps.addEventListener('change', () => {
    fps = Number(el.fps.value);
    sendFrames();
    if (fps === 0) overlay('off', 'Frames are off. Choose a frame rate to watch the robot.');
  });
  installPointer();
  el.view.addEventListener('keydown', onKey);

  on('frame', onFrame);
  on('session-changed', (id) => {
    stats.received = stats.drawn = stats.bad = 0;
    stats.lastFrame = -1;
    stats.refused = null;
    waiting = null;
    fpsWindow = [];
    el.ctx.clearRect(0, 0, el.canvas.width, el.canvas.height);
    el.info.textContent = '';
    overlay(id ? 'waiting' : 'idle', id ? 'Connecting…' : 'Choose or create a session to watch it.');
  });
  on('connection', ({ state: s }) => {
    clearTimeout(noFramesTimer);
    if (s !== 'connected') {
      if (state.sessionId && stats.received === 0) overlay('waiting', s === 'reconnecting' ? 'Reconnecting…' : 'Connecting…');
      return;
    }
    sendFrames();
    if (fps > 0 && stats.received === 0) {
      overlay('waiting', 'Waiting for the first frame…');
      noFramesTimer = setTimeout(checkNoFrames, NO_FRAMES_AFTER_MS);
    }
  });
  on('ws-error', ({ purpose, error }) => {
    if (purpose !== 'frames') return;
    stats.refused = error;
    if (stats.received === 0) {
      overlay('no-frames', 'No frames from this server yet: it refused the frames command '
        + `(${error.code}: ${error.message}). Telemetry, plots and the gait strip still work.`);
    }
  });
  window.addEventListener('resize', debounce(sendFrames, 400));
}

/** The size to ask for: the view's width on screen (4:3), within the protocol's bounds. */
function frameSize() {
  const w = Math.round(Math.min(1280, Math.max(320, el.view.clientWidth || 640)) / 16) * 16;
  return { width: w, height: Math.min(720, Math.round(w * 3 / 4)) };
}

function framesCommand() {
  if (!fps) return { type: 'frames', enabled: false };
  const cam = { mode: camera.mode };
  if (camera.mode === 'orbit') {
    cam.azimuth_deg = camera.azimuth_deg;
    cam.elevation_deg = camera.elevation_deg;
    cam.distance_m = camera.distance_m;
  }
  return { type: 'frames', enabled: true, fps, ...frameSize(), quality: 80, camera: cam };
}

function sendFrames() {
  if (!state.sessionId) return;
  lastCameraSend = performance.now();
  requestFrames(framesCommand());
}

/** Camera changes while dragging arrive at pointer rate; send the latest at most every 100 ms. */
function sendCameraSoon() {
  const wait = CAMERA_SEND_MS - (performance.now() - lastCameraSend);
  if (wait <= 0) {
    sendFrames();
    return;
  }
  clearTimeout(cameraTimer);
  cameraTimer = setTimeout(sendFrames, wait);
}

function setMode(mode) {
  camera.mode = mode;
  for (const [b, m] of [[el.follow, 'follow'], [el.top, 'top'], [el.orbit, 'orbit']]) {
    b.setAttribute('aria-pressed', String(m === mode));
  }
  sendFrames();
}

export const cameraActions = {
  follow: () => setMode('follow'),
  top: () => setMode('top'),
  orbit: () => setMode('orbit'),
};

function orbitBy(dAz, dEl) {
  if (camera.mode !== 'orbit') setMode('orbit');
  camera.azimuth_deg = ((camera.azimuth_deg + dAz) % 360 + 540) % 360 - 180;
  camera.elevation_deg = Math.max(-10, Math.min(89, camera.elevation_deg + dEl));
  sendCameraSoon();
}

function zoomBy(factor) {
  if (camera.mode !== 'orbit') setMode('orbit');
  camera.distance_m = Math.max(0.3, Math.min(20, camera.distance_m * factor));
  sendCameraSoon();
}

function installPointer() {
  let drag = null;
  el.view.addEventListener('pointerdown', (ev) => {
    if (ev.button !== 0) return;
    drag = { x: ev.clientX, y: ev.clientY };
    el.view.setPointerCapture(ev.pointerId);
    el.view.classList.add('dragging');
  });
  el.view.addEventListener('pointermove', (ev) => {
    if (!drag) return;
    const dx = ev.clientX - drag.x;
    const dy = ev.clientY - drag.y;
    drag = { x: ev.clientX, y: ev.clientY };
    orbitBy(-dx * 0.4, dy * 0.3);
  });
  const end = () => {
    drag = null;
    el.view.classList.remove('dragging');
  };
  el.view.addEventListener('pointerup', end);
  el.view.addEventListener('pointercancel', end);
  el.view.addEventListener('wheel', (ev) => {
    ev.preventDefault();  // the page must not scroll while zooming the view
    zoomBy(Math.exp(Math.sign(ev.deltaY) * 0.1));
  }, { passive: false });
}

function onKey(ev) {
  const moves = { ArrowLeft: [-10, 0], ArrowRight: [10, 0], ArrowUp: [0, 5], ArrowDown: [0, -5] };
  if (moves[ev.key]) {
    orbitBy(...moves[ev.key]);
  } else if (ev.key === '+' || ev.key === '=') {
    zoomBy(0.9);
  } else if (ev.key === '-' || ev.key === '_') {
    zoomBy(1.1);
  } else {
    return;
  }
  ev.preventDefault();
  ev.stopPropagation();  // the page's shortcuts (speed on + / −) must not fire too
}

function checkNoFrames() {
  if (stats.received > 0 || fps === 0 || !state.sessionId) return;
  overlay('no-frames', `No frames from this server yet (none arrived in ${NO_FRAMES_AFTER_MS / 1000} s). `
    + 'This server may not render; telemetry, plots and the gait strip still work.');
}

function overlay(kind, message) {
  el.overlay.dataset.kind = kind;
  el.overlay.hidden = kind === 'live';
  el.message.textContent = message;
}

function onFrame(buffer) {
  if (fps === 0) return;  // turned off: frames already on their way are not drawn
  let frame;
  try {
    frame = parseFrame(buffer);
  } catch (err) {
    stats.bad++;
    if (stats.bad === 1) console.warn(String(err));
    return;
  }
  if (frame.format !== FORMAT_JPEG) {
    stats.bad++;
    return;
  }
  // Numbers restart from 0 on every connection; only an older frame of this one is dropped.
  if (frame.frame <= stats.lastFrame && stats.received > 0 && frame.frame !== 0) return;
  stats.received++;
  stats.lastFrame = frame.frame;
  waiting = frame;
  if (!decoding) decodeNext();
}

async function decodeNext() {
  const frame = waiting;
  waiting = null;
  if (!frame) return;
  decoding = true;
  try {
    const bitmap = await createImageBitmap(new Blob([frame.image], { type: 'image/jpeg' }));
    if (el.canvas.width !== bitmap.width || el.canvas.height !== bitmap.height) {
      el.canvas.width = bitmap.width;
      el.canvas.height = bitmap.height;
    }
    el.ctx.drawImage(bitmap, 0, 0);
    bitmap.close();
    stats.drawn++;
    stats.lastT = frame.t_s;
    stats.width = frame.width;
    stats.height = frame.height;
    const now = performance.now();
    fpsWindow.push(now);
    while (fpsWindow.length && now - fpsWindow[0] > 2000) fpsWindow.shift();
    stats.fps = fpsWindow.length / 2;
    el.info.textContent = `frame ${frame.frame} · t ${frame.t_s.toFixed(2)} s · ${frame.width}×${frame.height} · ${stats.fps.toFixed(0)} fps`;
    if (el.overlay.dataset.kind !== 'live' && fps > 0) overlay('live', '');
  } catch {
    stats.bad++;
  } finally {
    decoding = false;
    if (waiting) decodeNext();
  }
}

function debounce(fn, ms) {
  let t;
  return (...args) => {
    clearTimeout(t);
    t = setTimeout(() => fn(...args), ms);
  };
}
