// Jobs: a form per kind (job-specs.js), the job list with state and progress bars kept live by
// each unfinished job's events WebSocket, and the result view of the chosen job
// (job-results.js).

import { api } from './api.js';
import { $, h, showError, withButton, toast } from './dom.js';
import { emit, on } from './bus.js';
import { JOB_KINDS, rangeText, fieldActive } from './job-specs.js';
import { StreamClient } from './ws-client.js';
import { renderResult, liveProgress } from './job-results.js';

const MAX_STREAMS = 8;     // job event sockets open at once (a teacher may see many jobs)
const POLL_MS = 4000;      // the rest are polled while any is unfinished
const FINISHED = new Set(['succeeded', 'failed', 'cancelled']);

const jobs = new Map();      // id → job document
const streams = new Map();   // id → StreamClient
const progressLog = new Map(); // id → [{t, progress, message}] (bounded), for live curves
let selectedJob = null;
let pollTimer = null;
let el;

export function jobsStats() {
  return { jobs: jobs.size, streams: streams.size, selected: selectedJob };
}

export function initJobs() {
  el = {
    kind: $('#job-kind'),
    help: $('#job-kind-help'),
    form: $('#job-form'),
    fields: $('#job-fields'),
    submit: $('#job-submit'),
    defaults: $('#job-defaults'),
    rows: $('#job-rows'),
    refresh: $('#jobs-refresh'),
    table: $('.job-list'),
  };
  for (const [kind, def] of Object.entries(JOB_KINDS)) el.kind.append(new Option(def.label, kind));
  el.kind.value = 'evolve';
  el.kind.addEventListener('change', () => buildForm());
  el.defaults.addEventListener('click', () => buildForm());
  el.form.addEventListener('submit', (ev) => {
    ev.preventDefault();
    submit();
  });
  el.refresh.addEventListener('click', () => refreshJobs());
  buildForm();
  on('me', (me) => {
    el.table.classList.toggle('show-owner', me?.role === 'teacher');
  });
  on('train-on', (ref) => {
    el.kind.value = 'train';
    buildForm({ data: ref });
    el.kind.focus();
  });
}

// --- the form

function recordRefs() {
  const refs = [];
  for (const j of jobs.values()) {
    if (j.kind === 'record' && j.state === 'succeeded') refs.push(`job:${j.id}/record.csv`);
  }
  return refs;
}

function inputFor(f, value) {
  const id = `jf-${f.id ?? f.name}`;
  const common = { id, name: f.id ?? f.name, 'aria-describedby': `${id}-hint` };
  const numAttrs = (isInt) => ({
    type: 'number', step: isInt ? '1' : 'any',
    min: f.min ?? undefined, max: f.max ?? undefined,
  });
  switch (f.type) {
    case 'number':
    case 'integer':
      return h('input', { ...common, ...numAttrs(f.type === 'integer'), value: value ?? '' });
    case 'bool':
      return h('input', { ...common, type: 'checkbox', checked: Boolean(value) });
    case 'select': {
      const s = h('select', common, f.options.map((o) => h('option', { value: String(o) }, String(o))));
      s.value = String(value);
      return s;
    }
    case 'grid':
      return h('span', { class: 'multi', role: 'group', 'aria-label': f.label },
        ['start', 'stop', 'step'].map((k) => h('label', { class: 'sub' }, k,
          h('input', { type: 'number', step: 'any', min: 0, name: `${f.name}.${k}`, value: value[k] }))));
    case 'seeds':
      return h('span', { class: 'multi', role: 'group', 'aria-label': f.label },
        ['first', 'last'].map((k) => h('label', { class: 'sub' }, k,
          h('input', { type: 'number', step: '1', min: 0, name: `${f.name}.${k}`, value: value[k] }))));
    case 'numbers':
      return h('input', { ...common, type: 'text', inputmode: 'decimal', value: value.join(', ') });
    case 'refs':
      return h('input', { ...common, type: 'text', value: value.join(', '), placeholder: 'model:ID, job:ID/leg1.hip1.json' });
    case 'ref': {
      const refs = recordRefs();
      const listId = `${id}-list`;
      return h('span', { class: 'multi' },
        h('input', { ...common, type: 'text', list: listId, value: value ?? refs[0] ?? '', placeholder: 'job:ID/record.csv', required: true }),
        h('datalist', { id: listId }, refs.map((r) => h('option', { value: r }))));
    }
    default:
      return h('input', { ...common, type: 'text', value: value ?? '', pattern: f.pattern ?? undefined });
  }
}

function buildForm(overrides = {}) {
  const kind = el.kind.value;
  const def = JOB_KINDS[kind];
  el.help.textContent = def.help;
  el.fields.replaceChildren();
  for (const f of def.fields) {
    const value = overrides[f.name] ?? f.default;
    const input = inputFor(f, value);
    const hint = rangeText(f);
    const wrap = h('div', { class: `field field-${f.type}`, 'data-field': f.id ?? f.name, 'data-name': f.name },
      f.type === 'bool'
        ? h('label', { class: 'check' }, input, ` ${f.label}`)
        : [h('label', { for: input.id ?? undefined }, f.label), input],
      h('small', { id: `jf-${f.id ?? f.name}-hint`, class: 'muted' }, hint ? `range ${hint}` : ''),
      h('p', { class: 'error-msg', role: 'alert', hidden: true }));
    el.fields.append(wrap);
  }
  el.fields.addEventListener('change', updateWhen);
  updateWhen();
}

function formValues() {
  const out = {};
  const fe = el.form.elements;
  for (const f of JOB_KINDS[el.kind.value].fields) {
    const key = f.id ?? f.name;
    switch (f.type) {
      case 'bool': out[key] = fe[key].checked; break;
      case 'select': out[key] = typeof f.default === 'number' ? Number(fe[key].value) : fe[key].value; break;
      default: break;
    }
  }
  return out;
}

function updateWhen() {
  const values = formValues();
  for (const f of JOB_KINDS[el.kind.value].fields) {
    const wrap = el.fields.querySelector(`[data-field="${f.id ?? f.name}"]`);
    wrap.hidden = !fieldActive(f, values);
  }
}

/** The form as a job spec; throws {field, message} for input the schema would refuse anyway
 *  (an empty number), so the message appears at the field without a round trip. */
export function specFromForm() {
  const def = JOB_KINDS[el.kind.value];
  const fe = el.form.elements;
  const spec = { kind: def.kind ?? el.kind.value, ...(def.fixed ?? {}) };
  const values = formValues();
  const number = (name, isInt, field) => {
    const raw = fe[name].value.trim();
    if (raw === '') throw { field, message: 'a number is needed' };
    const v = Number(raw);
    if (!Number.isFinite(v) || (isInt && !Number.isInteger(v))) throw { field, message: `${raw} is not ${isInt ? 'an integer' : 'a number'}` };
    return v;
  };
  for (const f of def.fields) {
    if (!fieldActive(f, values)) continue;
    const key = f.id ?? f.name;
    if (f.optional && fe[key].value.trim() === '') continue;  // the schema's default
    switch (f.type) {
      case 'number': spec[f.name] = number(key, false, key); break;
      case 'integer': spec[f.name] = number(key, true, key); break;
      case 'bool': spec[f.name] = fe[key].checked; break;
      case 'select': spec[f.name] = values[key]; break;
      case 'grid': {
        const g = {};
        for (const k of ['start', 'stop', 'step']) g[k] = number(`${f.name}.${k}`, false, key);
        // One point is a plain number in the schema; start = stop is that too.
        spec[f.name] = g.start === g.stop ? g.start : g;
        break;
      }
      case 'seeds':
        spec[f.name] = { first: number(`${f.name}.first`, true, key), last: number(`${f.name}.last`, true, key) };
        break;
      case 'numbers': {
        const parts = fe[key].value.split(/[\s,;]+/).filter(Boolean);
        if (!parts.length) throw { field: key, message: 'at least one value is needed' };
        spec[f.name] = parts.map((p) => {
          const v = Number(p);
          if (!Number.isFinite(v) || (f.integer && !Number.isInteger(v))) throw { field: key, message: `${p} is not ${f.integer ? 'an integer' : 'a number'}` };
          return v;
        });
        break;
      }
      case 'refs':
        spec[f.name] = fe[key].value.split(/[\s,;]+/).filter(Boolean);
        break;
      case 'ref': {
        const v = fe[key].value.trim();
        if (!v) throw { field: key, message: 'choose a recording (run a record job first)' };
        spec[f.name] = f.list ? [v] : v;
        break;
      }
      default: {
        const v = fe[key].value.trim();
        if (v) spec[f.name] = v;
        else if (f.required) throw { field: key, message: 'required' };
      }
    }
  }
  return spec;
}

function fieldError(key, message) {
  const wrap = el.fields.querySelector(`[data-field="${key}"]`);
  if (!wrap) return false;
  const slot = wrap.querySelector('.error-msg');
  slot.textContent = message;
  slot.hidden = false;
  wrap.classList.add('invalid');
  return true;
}

function clearFieldErrors() {
  for (const wrap of el.fields.querySelectorAll('.field')) {
    wrap.classList.remove('invalid');
    const slot = wrap.querySelector('.error-msg');
    slot.hidden = true;
    slot.textContent = '';
  }
}

async function submit() {
  clearFieldErrors();
  showError(el.submit, null);
  let spec;
  try {
    spec = specFromForm();
  } catch (e) {
    fieldError(e.field, e.message);
    return;
  }
  const job = await withButton(el.submit, async () => {
    try {
      return await api.createJob(spec);
    } catch (err) {
      // The server's problems name JSON pointers (/kp/step): put each at its field.
      let placed = 0;
      for (const p of err.problems) {
        const name = p.path.split('/')[1];
        const field = el.fields.querySelector(`[data-name="${name}"]:not([hidden])`);
        if (field && fieldError(field.dataset.field, p.message)) placed++;
      }
      if (placed === err.problems.length && placed > 0) return null;
      throw err;
    }
  });
  if (!job) return;
  toast(`Job ${shortId(job.id)} (${job.kind}) queued.`);
  jobs.set(job.id, job);
  renderList();
  selectJob(job.id);
  watch(job);
}

// --- the list

export async function refreshJobs() {
  let list;
  try {
    list = await api.listJobs();
  } catch (err) {
    showError(el.refresh, err);
    return;
  }
  showError(el.refresh, null);
  const seen = new Set();
  for (const j of list) {
    seen.add(j.id);
    const old = jobs.get(j.id);
    jobs.set(j.id, j);
    if (!FINISHED.has(j.state)) watch(j);
    else if (old && !FINISHED.has(old.state)) finished(j);
  }
  for (const id of [...jobs.keys()]) if (!seen.has(id)) jobs.delete(id);
  renderList();
  schedulePoll();
}

function schedulePoll() {
  clearTimeout(pollTimer);
  const unfinished = [...jobs.values()].some((j) => !FINISHED.has(j.state) && !streams.has(j.id));
  if (unfinished) pollTimer = setTimeout(refreshJobs, POLL_MS);
}

function shortId(id) {
  return id.length > 8 ? id.slice(0, 8) : id;
}

function renderList() {
  const sorted = [...jobs.values()].sort((a, b) => (a.created_at < b.created_at ? 1 : -1));
  el.rows.replaceChildren();
  for (const j of sorted) {
    const pct = Math.round(j.progress * 100);
    const open = h('button', {
      type: 'button', class: 'link', 'aria-pressed': String(j.id === selectedJob),
      onclick: () => selectJob(j.id), title: j.id,
    }, shortId(j.id));
    const actions = !FINISHED.has(j.state)
      ? h('button', { type: 'button', class: 'btn-quiet', onclick: (ev) => cancel(j.id, ev.currentTarget) }, 'Cancel')
      : '';
    el.rows.append(h('tr', { 'data-job': j.id, 'data-state': j.state, class: j.id === selectedJob ? 'selected' : '' },
      h('td', {}, open),
      h('td', {}, j.kind),
      h('td', { class: 'owner-col' }, j.owner),
      h('td', {}, h('span', { class: 'state-pill', 'data-state': j.state }, j.state)),
      h('td', { class: 'progress-cell' },
        h('progress', { max: 100, value: pct, 'aria-label': `${j.kind} ${j.id} progress` }),
        h('span', { class: 'progress-text' }, `${pct} %${j.message ? ` · ${j.message}` : ''}`)),
      h('td', {}, actions)));
  }
}

async function cancel(id, button) {
  const job = await withButton(button, () => api.cancelJob(id));
  if (job) {
    jobs.set(id, job);
    renderList();
  }
}

/** Opens the job's events socket (if there is room): progress until its final state. */
function watch(job) {
  if (streams.has(job.id) || FINISHED.has(job.state)) return;
  if (streams.size >= MAX_STREAMS) {
    schedulePoll();
    return;
  }
  const id = job.id;
  const client = new StreamClient(`/api/jobs/${encodeURIComponent(id)}/events`, {
    onJson: (msg) => {
      const j = jobs.get(id);
      if (msg.type === 'progress' && j) {
        j.progress = msg.progress;
        j.message = msg.message;
        j.state = msg.state;
        logProgress(id, msg);
        updateRow(j);
        if (selectedJob === id) liveProgress(j, progressLog.get(id));
      } else if (msg.type === 'state') {
        jobs.set(id, msg.job);
        client.stop();
        streams.delete(id);
        finished(msg.job);
        renderList();
      }
    },
    onState: (s, detail) => {
      // The server closes with 1000 after the final state; a close before it (a restart) is
      // retried by the client, which the list shows as reconnecting.
      if (s === 'closed' && streams.get(id) === client) {
        streams.delete(id);
        if (!FINISHED.has(jobs.get(id)?.state)) refreshJobs();
      }
      const row = el.rows.querySelector(`tr[data-job="${id}"]`);
      if (row) row.dataset.stream = s;
      void detail;
    },
  });
  streams.set(id, client);
  client.start();
}

function logProgress(id, msg) {
  if (!progressLog.has(id)) progressLog.set(id, []);
  const log = progressLog.get(id);
  log.push({ t: performance.now(), progress: msg.progress, message: msg.message });
  if (log.length > 2000) log.splice(0, log.length - 2000);
  // Logs of jobs nobody looks at any more are dropped, keeping memory bounded.
  if (progressLog.size > 20) progressLog.delete(progressLog.keys().next().value);
}

function updateRow(j) {
  const row = el.rows.querySelector(`tr[data-job="${j.id}"]`);
  if (!row) {
    renderList();
    return;
  }
  const pct = Math.round(j.progress * 100);
  row.dataset.state = j.state;
  row.querySelector('progress').value = pct;
  row.querySelector('.progress-text').textContent = `${pct} %${j.message ? ` · ${j.message}` : ''}`;
  const pill = row.querySelector('.state-pill');
  pill.dataset.state = j.state;
  pill.textContent = j.state;
}

function finished(job) {
  toast(`Job ${shortId(job.id)} (${job.kind}) ${job.state}.`, job.state === 'succeeded' ? 'info' : 'warn');
  if (job.models.length) emit('models-changed');
  if (selectedJob === job.id) renderResult(job, progressLog.get(job.id));
}

function selectJob(id) {
  selectedJob = id;
  for (const row of el.rows.querySelectorAll('tr')) {
    row.classList.toggle('selected', row.dataset.job === id);
    row.querySelector('button.link')?.setAttribute('aria-pressed', String(row.dataset.job === id));
  }
  const job = jobs.get(id);
  if (job) renderResult(job, progressLog.get(id));
}

export function jobById(id) {
  return jobs.get(id);
}

