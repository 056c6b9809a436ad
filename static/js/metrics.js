// Running gait metrics (telemetry.metrics and the body pose) and a short log of session events.
// The metrics are written into the DOM at most 5 times a second: people cannot read faster,
// and 50 Hz DOM writes would cost more than the plots.

import { on } from './bus.js';
import { fmt } from './dom.js';

const MAX_EVENTS = 40;
let latest = null;
let cells;
let log;

export function initMetrics() {
  cells = {};
  for (const dd of document.querySelectorAll('#metrics [data-m]')) cells[dd.dataset.m] = dd;
  log = document.getElementById('event-log');
  on('telemetry', (t) => {
    latest = t;
  });
  on('event', addEvent);
  on('session-changed', () => {
    latest = null;
    log.replaceChildren();
    for (const c of Object.values(cells)) c.textContent = '–';
  });
  setInterval(render, 200);
}

function render() {
  const t = latest;
  if (!t) return;
  latest = null;
  const m = t.metrics;
  cells.t.textContent = `${fmt(t.t_s, 2)} s`;
  cells.distance.textContent = `${fmt(m.distance_m, 3)} m`;
  cells.speed.textContent = `${fmt(m.speed_m_per_min, 2)} m/min`;
  cells.cycle.textContent = m.cycle_period_s > 0 ? `${fmt(m.cycle_period_s, 2)} s` : '–';
  cells.height.textContent = `${fmt(t.body.height_m * 100, 1)} cm`;
  cells.yaw.textContent = `${fmt(t.body.rpy_deg[2], 1)}°`;
  cells.fallen.textContent = m.fallen ? 'yes' : 'no';
  cells.fallen.dataset.bad = String(m.fallen);
  // wall_ms is the server's clock: meaningful when page and server share a machine.
  cells.latency.textContent = `${Math.max(0, Date.now() - t.wall_ms).toFixed(0)} ms`;
}

function describe(ev) {
  switch (ev.event) {
    case 'phase': return null;  // many per second; the gait strip shows them
    case 'controller_swap': return `${ev.joints.join(', ')} → LCNN ${ev.model_id}`;
    case 'gains': return `gains of ${ev.joints.length === 18 ? 'all joints' : ev.joints.join(', ')}: kp ${ev.gains.kp}, ki ${ev.gains.ki}, kd ${ev.gains.kd}`;
    case 'speed': return `speed ${ev.speed}`;
    case 'diverged': return `diverged: ${ev.reason}`;
    case 'gait': return `gait table changed (tolerance ${ev.gait.tolerance_deg}°)`;
    default: return ev.event;
  }
}

function addEvent(ev) {
  const text = describe(ev);
  if (!text) return;
  const li = document.createElement('li');
  li.dataset.event = ev.event;
  li.textContent = `${fmt(ev.t_s, 2)} s  ${text}${ev.by ? ` (${ev.by})` : ''}`;
  log.prepend(li);
  while (log.childElementCount > MAX_EVENTS) log.lastElementChild.remove();
}
