// Tune: the 18-joint grid (6 legs × hip1, hip2, knee) with each joint's controller (colour from
// palette.json), angle and torque; a gains editor (inputs and sliders with gains.json's bounds)
// applied to one joint, its leg, its kind on every leg, or all (the API's selectors); swapping to
// and from an LCNN model of the library (or an uploaded one); and the gait table editor.

import { api } from './api.js';
import { $, $$, h, fmt, showError, withButton, toast } from './dom.js';
import { on } from './bus.js';
import { state, JOINT_KINDS, LEGS, LEG_NAMES, JOINT_NAMES } from './state.js';

/** gains.json's bounds (kept here because the browser has no access to api/schemas; the e2e
 *  schema test checks they agree). */
export const GAIN_BOUNDS = {
  kp: { min: 0, max: 1000 },
  ki: { min: 0, max: 1000 },
  kd: { min: 0, max: 50 },
  torque_limit: { exclusiveMin: 0, max: 1000 },
  integral_limit: { exclusiveMin: 0, max: 100 },
};

// The sliders are cubic: useful gains span 0.1 … 1000, and a linear slider would give Kp 14
// and Kp 0 the same pixel. The number input beside each slider stays exact.
const SLIDER_STEPS = 1000;
export function toSlider(value, max) {
  return Math.round(SLIDER_STEPS * Math.cbrt(Math.max(0, Math.min(max, value)) / max));
}
export function fromSlider(pos, max) {
  const v = max * (pos / SLIDER_STEPS) ** 3;
  return Number(v.toPrecision(v < 1 ? 2 : 3));
}

let selected = 'leg1.hip1';
let editing = false;
// Controller kinds from the newest telemetry: always current, whereas a joints list fetched
// just before a swap may arrive just after it.
let liveKinds = null;
const cells = new Map();   // joint name → {button, angle, torque, badge}
let latest = null;
let el;

export function initTune() {
  el = {
    grid: $('#joint-grid tbody'),
    name: $('#edit-joint'),
    controller: $('#edit-controller'),
    gainsForm: $('#gains-form'),
    apply: $('#gains-apply'),
    models: $('#model-select'),
    swapLcnn: $('#swap-lcnn'),
    swapPid: $('#swap-pid'),
    upload: $('#model-upload'),
    gaitForm: $('#gait-form'),
    gaitApply: $('#gait-apply'),
    gaitReload: $('#gait-reload'),
  };
  buildGrid();
  for (const g of ['kp', 'ki', 'kd']) {
    const num = $(`#g-${g}`);
    const range = $(`#g-${g}-range`);
    range.min = '0';
    range.max = String(SLIDER_STEPS);
    range.step = '1';
    range.addEventListener('input', () => {
      num.value = String(fromSlider(Number(range.value), GAIN_BOUNDS[g].max));
    });
    num.addEventListener('input', () => {
      range.value = String(toSlider(Number(num.value), GAIN_BOUNDS[g].max));
    });
  }
  el.models.addEventListener('change', () => {
    el.models.dataset.touched = '1';
  });
  for (const r of $$('input[name="scope"]')) r.addEventListener('change', renderScope);
  // A reload of the joints (someone's change, an event) must not overwrite what the user is
  // typing: the form refills only while it holds no edits.
  el.gainsForm.addEventListener('input', () => {
    editing = true;
  });
  el.gainsForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    applyGains();
  });
  el.swapLcnn.addEventListener('click', swapToLcnn);
  el.swapPid.addEventListener('click', swapToPid);
  el.upload.addEventListener('change', uploadModel);
  el.gaitForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    applyGait();
  });
  el.gaitReload.addEventListener('click', loadGait);

  on('telemetry', (t) => {
    latest = t;
    liveKinds = t.joints.controller;
  });
  setInterval(renderLive, 200);
  on('session-changed', () => {
    state.joints = null;
    latest = null;
    liveKinds = null;
    renderGrid();
    loadJoints();
    loadGait();
  });
  on('event', (ev) => {
    // "all" back to the preset's PIDs is one event per joint: one reload for the burst.
    if (ev.event === 'gains' || ev.event === 'controller_swap') loadJointsSoon();
    if (ev.event === 'gait') fillGait(ev.gait);
  });
  on('models-changed', loadModels);
  selectJoint(selected);
  loadModels();
}

function buildGrid() {
  el.grid.replaceChildren();
  for (const leg of LEGS) {
    const row = h('tr', {}, h('th', { scope: 'row' }, `leg${leg}`, h('small', {}, LEG_NAMES[leg])));
    for (const kind of JOINT_KINDS) {
      const name = `leg${leg}.${kind}`;
      const badge = h('span', { class: 'ctl-badge', 'data-kind': 'pid' }, 'PID');
      const angle = h('span', { class: 'cell-angle' }, '–');
      const torque = h('span', { class: 'cell-torque' }, '');
      const button = h('button', {
        type: 'button', class: 'joint-cell', 'data-joint': name, 'data-controller': 'pid',
        'aria-pressed': 'false', onclick: () => selectJoint(name), onkeydown: gridKeys,
      }, h('span', { class: 'cell-name' }, kind), badge, angle, torque);
      cells.set(name, { button, angle, torque, badge });
      row.append(h('td', {}, button));
    }
    el.grid.append(row);
  }
}

/** Arrow keys move between the joint cells (a grid is one tab stop's worth of keyboard work). */
function gridKeys(ev) {
  const i = JOINT_NAMES.indexOf(ev.currentTarget.dataset.joint);
  const moves = { ArrowLeft: -1, ArrowRight: 1, ArrowUp: -3, ArrowDown: 3 };
  if (!(ev.key in moves)) return;
  ev.preventDefault();
  const j = i + moves[ev.key];
  if (j >= 0 && j < 18) cells.get(JOINT_NAMES[j]).button.focus();
}

function selectJoint(name) {
  selected = name;
  editing = false;
  for (const [n, c] of cells) c.button.setAttribute('aria-pressed', String(n === name));
  el.name.textContent = name;
  renderScope();
  fillEditor();
}

/** The API selector for the chosen scope. */
export function selectorFor(joint, scope) {
  const [leg, kind] = joint.split('.');
  return { joint, leg, kind, all: 'all' }[scope];
}

function currentScope() {
  return $('input[name="scope"]:checked').value;
}

function renderScope() {
  const [leg, kind] = selected.split('.');
  $('[data-scope-label="joint"]').textContent = `(${selected})`;
  $('[data-scope-label="leg"]').textContent = `(${leg})`;
  $('[data-scope-label="kind"]').textContent = `(${kind})`;
}

let reloadTimer = null;
function loadJointsSoon() {
  clearTimeout(reloadTimer);
  reloadTimer = setTimeout(loadJoints, 150);
}

async function loadJoints() {
  const id = state.sessionId;
  if (!id) return;
  try {
    const joints = await api.joints(id);
    if (id !== state.sessionId) return;
    state.joints = joints;
    renderGrid();
    fillEditor();
  } catch (err) {
    showError(el.grid.closest('table'), err);
  }
}

function modelName(id) {
  const m = state.models.find((x) => x.id === id);
  return m ? m.name : id;
}

function renderGrid() {
  for (const [name, c] of cells) {
    const j = state.joints?.find((x) => x.name === name);
    const kind = liveKinds?.[JOINT_NAMES.indexOf(name)] ?? j?.controller.kind ?? 'pid';
    c.button.dataset.controller = kind;
    c.badge.dataset.kind = kind;
    c.badge.textContent = kind === 'lcnn' ? 'LCNN' : 'PID';
    const ctl = j?.controller.kind === kind ? j.controller : null;
    c.badge.title = !ctl ? '' : kind === 'lcnn' ? `LCNN model ${modelName(ctl.model_id)}`
      : `PID kp ${ctl.gains.kp}, ki ${ctl.gains.ki}, kd ${ctl.gains.kd}`;
    c.button.setAttribute('aria-label', `${name}: ${kind === 'lcnn' ? 'LCNN' : 'PID'}`);
  }
}

function renderLive() {
  const t = latest;
  if (!t) return;
  latest = null;
  for (let i = 0; i < 18; i++) {
    const c = cells.get(JOINT_NAMES[i]);
    c.angle.textContent = `${fmt(t.joints.angle_deg[i], 1)}°`;
    c.torque.textContent = `${fmt(t.joints.torque_nm[i], 2)} N·m`;
    const kind = t.joints.controller[i];
    // Telemetry carries the kind of every joint: the grid follows swaps made elsewhere (another
    // tab, a teacher, a script) even before the joints list is reloaded.
    if (c.button.dataset.controller !== kind) {
      c.button.dataset.controller = kind;
      c.badge.dataset.kind = kind;
      c.badge.textContent = kind === 'lcnn' ? 'LCNN' : 'PID';
      loadJointsSoon();
    }
  }
}

function fillEditor() {
  const j = state.joints?.find((x) => x.name === selected);
  const ctl = j?.controller;
  el.controller.dataset.kind = ctl?.kind ?? '';
  el.controller.textContent = !ctl ? '–' : ctl.kind === 'lcnn'
    ? `LCNN: ${modelName(ctl.model_id)}` : 'PID';
  if (ctl?.kind === 'pid' && !editing) {
    const g = ctl.gains;
    for (const k of ['kp', 'ki', 'kd']) {
      $(`#g-${k}`).value = g[k];
      $(`#g-${k}-range`).value = String(toSlider(g[k], GAIN_BOUNDS[k].max));
    }
    $('#g-tl').value = g.torque_limit ?? '';
    $('#g-il').value = g.integral_limit ?? '';
  }
  // Offer the models trained for this joint first.
  const opts = [...el.models.options];
  const match = opts.find((o) => o.dataset.joint === selected);
  if (match && !el.models.dataset.touched) el.models.value = match.value;
}

/** The gains form as a gains.json document. Limits are sent when filled in: a request replaces
 *  every gain, and a limit left out means none. */
export function gainsFromForm(form) {
  const f = form.elements;
  const gains = { kp: Number(f.kp.value), ki: Number(f.ki.value), kd: Number(f.kd.value) };
  if (f.torque_limit.value !== '') gains.torque_limit = Number(f.torque_limit.value);
  if (f.integral_limit.value !== '') gains.integral_limit = Number(f.integral_limit.value);
  return gains;
}

function markProblems(form, err) {
  for (const input of form.querySelectorAll('input')) input.removeAttribute('aria-invalid');
  for (const p of err?.problems ?? []) {
    const name = p.path.split('/')[1];
    const input = name && form.elements[name];
    if (input?.setAttribute) input.setAttribute('aria-invalid', 'true');
  }
}

async function applyGains() {
  if (!state.sessionId) {
    showError(el.apply, 'Choose a session first.');
    return;
  }
  const selector = selectorFor(selected, currentScope());
  markProblems(el.gainsForm, null);
  const res = await withButton(el.apply, async () => {
    try {
      return await api.setGains(state.sessionId, selector, gainsFromForm(el.gainsForm));
    } catch (err) {
      markProblems(el.gainsForm, err);
      throw err;
    }
  });
  if (res) {
    editing = false;
    toast(`Gains applied to ${selector} (${res.joints.length} joint${res.joints.length > 1 ? 's' : ''}).`);
    mergeJoints(res.joints);
  }
}

function mergeJoints(changed) {
  if (!state.joints) return;
  for (const j of changed) state.joints[j.index] = j;
  renderGrid();
  fillEditor();
}

async function swapToLcnn() {
  if (!state.sessionId) {
    showError(el.swapLcnn, 'Choose a session first.');
    return;
  }
  const modelId = el.models.value;
  if (!modelId) {
    showError(el.swapLcnn, 'Choose a model (or upload one) first.');
    return;
  }
  const selector = selectorFor(selected, currentScope());
  const res = await withButton(el.swapLcnn, () =>
    api.setController(state.sessionId, selector, { kind: 'lcnn', model_id: modelId }));
  if (res) mergeJoints(res.joints);
}

async function swapToPid() {
  if (!state.sessionId) {
    showError(el.swapPid, 'Choose a session first.');
    return;
  }
  const selector = selectorFor(selected, currentScope());
  const res = await withButton(el.swapPid, () =>
    api.setController(state.sessionId, selector, { kind: 'pid' }));
  if (res) mergeJoints(res.joints);
}

export async function loadModels(preferId) {
  try {
    state.models = await api.listModels();
  } catch (err) {
    showError(el.models, err);
    return;
  }
  showError(el.models, null);
  const keep = preferId ?? el.models.value;
  el.models.replaceChildren();
  if (!state.models.length) el.models.append(new Option('(no models yet: upload one or train one)', ''));
  for (const m of state.models) {
    const opt = new Option(`${m.name} — for ${m.joint}, ${m.clusters} clusters, ${m.owner}`, m.id);
    opt.dataset.joint = m.joint;
    el.models.append(opt);
  }
  if (keep && state.models.some((m) => m.id === keep)) el.models.value = keep;
  renderGrid();
  fillEditor();
}

async function uploadModel() {
  const file = el.upload.files[0];
  if (!file) return;
  showError(el.upload, null);
  try {
    const text = await file.text();
    const model = await api.uploadModel(text, file.name.replace(/\.json$/i, '').slice(0, 64));
    toast(`Model "${model.name}" stored (${model.clusters} clusters, for ${model.joint}).`);
    el.models.dataset.touched = '1';
    await loadModels(model.id);
  } catch (err) {
    showError(el.upload, err);
  } finally {
    el.upload.value = '';
  }
}

// --- gait table

const POINTS = ['stance_start', 'stance_end', 'swing_mid'];
const ANGLES = ['hip1_deg', 'hip2_deg', 'knee_deg'];

async function loadGait() {
  const id = state.sessionId;
  if (!id) return;
  try {
    const gait = await api.gait(id);
    if (id === state.sessionId) fillGait(gait);
    showError(el.gaitApply, null);
  } catch (err) {
    showError(el.gaitApply, err);
  }
}

function fillGait(gait) {
  const f = el.gaitForm.elements;
  for (const p of POINTS) for (const a of ANGLES) f[`${p}.${a}`].value = gait[p][a];
  f.stance_mid_hip1_deg.value = gait.stance_mid_hip1_deg;
  f.tolerance_deg.value = gait.tolerance_deg;
  f.first_swing.value = gait.first_swing;
}

export function gaitFromForm(form) {
  const f = form.elements;
  const gait = {};
  for (const p of POINTS) {
    gait[p] = {};
    for (const a of ANGLES) gait[p][a] = Number(f[`${p}.${a}`].value);
  }
  gait.stance_mid_hip1_deg = Number(f.stance_mid_hip1_deg.value);
  gait.tolerance_deg = Number(f.tolerance_deg.value);
  gait.first_swing = f.first_swing.value;
  return gait;
}

async function applyGait() {
  if (!state.sessionId) {
    showError(el.gaitApply, 'Choose a session first.');
    return;
  }
  const res = await withButton(el.gaitApply, () => api.setGait(state.sessionId, gaitFromForm(el.gaitForm)));
  if (res) {
    fillGait(res);
    toast('Gait table applied.');
  }
}
