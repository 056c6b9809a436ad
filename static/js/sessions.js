// The session bar: list and switch sessions, create one (preset, seed, solver, start pose,
// terrain), delete, and drive its clock (play/pause, single step, reset, speed, telemetry rate).
// Commands go over REST so their errors come back with the call and show beside the button.

import { api } from './api.js';
import { h, showError, withButton, toast } from './dom.js';
import { emit, on } from './bus.js';
import { state } from './state.js';
import { openStream, closeStream, setTelemetryHz } from './session-stream.js';

const SPEEDS = ['0.1', '0.25', '0.5', '1', '2', '5', '10', 'max'];
const CLOCK_EVENTS = new Set(['play', 'pause', 'reset', 'speed', 'fall', 'diverged']);
const el = {};

export function initSessions() {
  for (const id of ['session-select', 'session-new', 'session-delete', 'session-form',
    'session-cancel', 'ctl-play', 'ctl-step', 'ctl-steps', 'ctl-reset', 'ctl-speed', 'ctl-hz',
    'session-status', 'session-owner', 'session-error', 'session-create']) {
    el[id] = document.getElementById(id);
  }
  el['session-select'].addEventListener('change', () => selectSession(el['session-select'].value));
  el['session-new'].addEventListener('click', () => toggleForm());
  el['session-cancel'].addEventListener('click', () => toggleForm(false));
  el['session-form'].addEventListener('submit', (ev) => {
    ev.preventDefault();
    createFromForm();
  });
  el['session-form'].elements.terrain_kind.addEventListener('change', showTerrainFields);
  showTerrainFields();
  el['session-delete'].addEventListener('click', deleteCurrent);
  el['ctl-play'].addEventListener('click', togglePlay);
  el['ctl-step'].addEventListener('click', step);
  el['ctl-reset'].addEventListener('click', reset);
  el['ctl-speed'].addEventListener('change', () => setSpeed(el['ctl-speed'].value));
  el['ctl-hz'].addEventListener('change', () => setTelemetryHz(Number(el['ctl-hz'].value)));

  on('session', renderSession);
  on('event', (ev) => {
    if (ev.event === 'closed') {
      const why = ev.reason === 'deleted' ? `deleted${ev.by ? ` by ${ev.by}` : ''}` : ev.reason ?? 'closed';
      toast(`The session was ${why}.`, 'warn');
      refreshList();
    } else if (CLOCK_EVENTS.has(ev.event)) {
      // Someone (another tab, a teacher, a script) changed the clock: show the new state.
      refreshSession();
    }
  });
}

function toggleForm(show = el['session-form'].hidden) {
  el['session-form'].hidden = !show;
  el['session-new'].setAttribute('aria-expanded', String(show));
  if (show) el['session-form'].elements.name.focus();
}

function showTerrainFields() {
  const kind = el['session-form'].elements.terrain_kind.value;
  for (const label of el['session-form'].querySelectorAll('[data-terrain]')) {
    label.hidden = !label.dataset.terrain.split(' ').includes(kind);
  }
}

/** The form as a session_config.json document: only the terrain parameters of the chosen kind
 *  (the schema refuses the others). */
export function configFromForm(form) {
  const f = form.elements;
  const num = (name) => Number(f[name].value);
  const kind = f.terrain_kind.value;
  const terrain = { kind };
  if (kind === 'boxes' || kind === 'heightfield') {
    terrain.height_m = num('height_m');
    terrain.seed = num('terrain_seed');
  }
  if (kind === 'boxes') {
    terrain.density_per_m2 = num('density_per_m2');
    terrain.box_size_m = num('box_size_m');
  }
  if (kind === 'heightfield') terrain.cell_m = num('cell_m');
  if (kind === 'slope') terrain.slope_deg = num('slope_deg');
  const config = {
    preset: f.preset.value,
    seed: num('seed'),
    solver: f.solver.value,
    start: f.start.value,
    terrain,
    walk: f.walk.checked,
    paused: f.paused.checked,
    recording_s: num('recording_s'),
  };
  if (f.name.value.trim()) config.name = f.name.value.trim();
  return config;
}

async function createFromForm() {
  const button = el['session-create'];
  const created = await withButton(button, () => api.createSession(configFromForm(el['session-form'])));
  if (!created) return;
  toggleForm(false);
  await refreshList(created.id);
  selectSession(created.id);
}

/** Reloads the session list, keeping (or choosing) the selection. */
export async function refreshList(prefer) {
  let sessions;
  try {
    sessions = await api.listSessions();
  } catch (err) {
    showError(el['session-select'], err);
    return [];
  }
  showError(el['session-select'], null);
  const select = el['session-select'];
  const keep = prefer ?? state.sessionId;
  const teacher = state.me?.role === 'teacher';
  const mine = state.me?.name;
  select.replaceChildren(h('option', { value: '' }, sessions.length ? '(choose a session)' : '(none yet)'));
  for (const s of sessions) {
    // A teacher sees every student's session: the owner is part of its label.
    const owner = teacher && s.owner !== mine ? ` — ${s.owner}` : '';
    select.append(h('option', { value: s.id }, `${s.name}${owner} (${s.state.status})`));
  }
  if (keep && sessions.some((s) => s.id === keep)) select.value = keep;
  else if (state.sessionId && !sessions.some((s) => s.id === state.sessionId)) selectSession('');
  return sessions;
}

export function selectSession(id) {
  if (id === state.sessionId) return;
  state.sessionId = id || null;
  state.session = null;
  state.telemetry = null;
  state.joints = null;
  el['session-select'].value = id || '';
  try {
    if (id) history.replaceState(null, '', `#session=${encodeURIComponent(id)}`);
    else history.replaceState(null, '', location.pathname);
  } catch {
    /* non-http origins: the hash is a convenience only */
  }
  emit('session-changed', state.sessionId);
  if (id) openStream(id);
  else closeStream();
  renderSession(null);
}

function renderSession(session) {
  const has = Boolean(state.sessionId);
  for (const id of ['session-delete', 'ctl-play', 'ctl-step', 'ctl-reset', 'ctl-speed']) {
    el[id].disabled = !has;
  }
  const status = session?.state.status ?? (has ? 'connecting' : 'none');
  el['session-status'].dataset.status = status;
  el['session-status'].textContent = session
    ? `${status}${session.state.fallen ? ', fallen' : ''} · ${session.state.watchers} watching`
    : (has ? 'connecting…' : '–');
  el['session-owner'].textContent = session && state.me?.role === 'teacher' ? `owner: ${session.owner}` : '';
  const running = status === 'running';
  el['ctl-play'].textContent = running ? '❚❚ Pause' : '▶ Play';
  el['ctl-play'].setAttribute('aria-pressed', String(running));
  if (session) {
    const sp = String(session.state.speed);
    if (SPEEDS.includes(sp)) el['ctl-speed'].value = sp;
    if (session.state.divergence) {
      showError(el['session-error'], `diverged at ${session.state.divergence.t_s.toFixed(2)} s: ${session.state.divergence.reason} — reset to go on`);
    }
  }
}

// Sessions being deleted from this page: their last events must not ask for them again (a GET
// racing the DELETE would answer 404).
const deleting = new Set();

async function refreshSession() {
  const id = state.sessionId;
  if (!id || deleting.has(id)) return;
  try {
    const session = await api.getSession(id);
    if (id !== state.sessionId) return;
    state.session = session;
    renderSession(session);
  } catch (err) {
    showError(el['session-error'], err);
  }
}

// What the clock will be once the commands in flight are applied. Keys can be pressed faster
// than answers come back (Space, S, Space): toggling from the last answer would send pause
// twice.
let intent = null;
let inFlight = 0;
const INTENT = { play: 'running', pause: 'paused', step: 'paused' };

/** Runs a control command; the answer (the session after it) updates the bar. */
async function control(button, body) {
  if (!state.sessionId) return;
  if (INTENT[body.action]) intent = INTENT[body.action];
  inFlight++;
  let session;
  try {
    session = await withButton(button, () => api.control(state.sessionId, body), el['session-error']);
  } finally {
    inFlight--;
  }
  if (inFlight === 0) intent = null;
  if (session && inFlight === 0) {
    state.session = session;
    renderSession(session);
  }
}

export function togglePlay() {
  const running = (intent ?? state.session?.state.status) === 'running';
  return control(el['ctl-play'], { action: running ? 'pause' : 'play' });
}

export function step() {
  const steps = Math.max(1, Math.min(10000, Math.round(Number(el['ctl-steps'].value) || 1)));
  return control(el['ctl-step'], { action: 'step', steps });
}

export function reset() {
  emit('reset-local');
  return control(el['ctl-reset'], { action: 'reset' });
}

export function setSpeed(value) {
  const speed = value === 'max' ? 'max' : Number(value);
  return control(el['ctl-speed'], { action: 'speed', speed });
}

/** +1 faster, −1 slower, along the speed menu. */
export function nudgeSpeed(dir) {
  if (!state.sessionId) return;
  const i = SPEEDS.indexOf(el['ctl-speed'].value);
  const j = Math.max(0, Math.min(SPEEDS.length - 1, i + dir));
  if (j === i) return;
  el['ctl-speed'].value = SPEEDS[j];
  setSpeed(SPEEDS[j]);
}

async function deleteCurrent() {
  const id = state.sessionId;
  if (!id) return;
  const name = state.session?.name ?? id;
  if (!window.confirm(`Delete session "${name}"? Its simulation stops.`)) return;
  deleting.add(id);
  const ok = await withButton(el['session-delete'], () => api.deleteSession(id).then(() => true), el['session-error']);
  if (!ok) {
    deleting.delete(id);
    return;
  }
  selectSession('');
  refreshList();
}
