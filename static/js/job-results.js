// Result views of a job: its state and timings, every artifact to download, and per kind a
// view of what it found — the sweep heat map, step-response plots, the training curve and the
// predicted-vs-PID picture, study tables, evolution curves (live from progress while running,
// from evolve.csv once done), and "use this model" for models a job made.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { api } from './api.js';
import { currentToken } from './auth.js';
import { h, fmt, showError, withButton, toast } from './dom.js';
import { emit } from './bus.js';
import { state } from './state.js';
import { parseCsv } from './csv.js';
import { LEG_COLOURS } from './plots.js';
import { parseProgressMessage } from './progress-message.js';

const SEED_SERIES = 10;   // evolution curves drawn one per seed for the first seeds, then the median
let plots = [];           // uPlot instances of the shown result, destroyed on the next one
let urls = [];            // object URLs of pictures, revoked likewise (memory stays flat)
let livePlot = null;
let liveJob = null;
let shownJob = null;
let renderToken = 0;
// Result plots follow their figure's width (window resize, projector mode).
const figurePlots = new WeakMap();
const resizer = new ResizeObserver((entries) => {
  for (const e of entries) {
    const p = figurePlots.get(e.target);
    const w = Math.floor(e.contentRect.width);
    if (p && w > 0 && Math.abs(p.width - w) > 2) p.setSize({ width: w, height: p.height });
  }
});

export function resultStats() {
  return {
    job: shownJob,
    plots: plots.map((p) => ({ title: p.root.dataset.title, series: p.series.length - 1, points: p.data[0]?.length ?? 0 })),
    live: livePlot ? { points: livePlot.data[0]?.length ?? 0 } : null,
  };
}

function cleanup() {
  resizer.disconnect();
  for (const p of plots) p.destroy();
  plots = [];
  for (const u of urls) URL.revokeObjectURL(u);
  urls = [];
  if (livePlot) livePlot.destroy();
  livePlot = null;
  liveJob = null;
}

function root() {
  return document.getElementById('job-result');
}

/** Tick labels that stay readable on a log axis (uPlot's default prints 1e-5 as "0"). */
export function tickLabel(v) {
  if (v === null || !Number.isFinite(v)) return '';  // uPlot passes null for skipped ticks
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 0.01 && a < 1e5 ? String(Number(v.toPrecision(3))) : v.toExponential(0);
}

/** Log-axis labels: uPlot's splits include 2×, 3×, … of each decade; label the decades only,
 *  every second or third of them when there are more than eight. */
function logTicks(u, splits) {
  const exp = (v) => (v > 0 ? Math.log10(v) : NaN);
  const isDecade = (v) => Math.abs(exp(v) - Math.round(exp(v))) < 1e-9;
  const decades = splits.filter((v) => v !== null && isDecade(v)).length;
  const step = Math.max(1, Math.ceil(decades / 8));
  return splits.map((v) => (v !== null && isDecade(v) && Math.round(exp(v)) % step === 0 ? tickLabel(v) : ''));
}

function addPlot(container, title, series, data, extra = {}) {
  const fig = h('figure', { class: 'result-plot' }, h('figcaption', {}, title));
  const div = h('div', { class: 'plot' });
  fig.append(div);
  container.append(fig);
  const logY = extra.scales?.y?.distr === 3;
  const yAxis = { label: extra.yLabel ?? '', size: 64, values: logY ? logTicks : stepTicks };
  const xAxis = { label: extra.xLabel ?? '' };
  // Generations and epochs are whole numbers: no ticks between them.
  if (extra.xInteger) xAxis.incrs = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 1e5, 1e6];
  const opts = {
    // Measured once the figure is in its grid cell, so the plot fits its column.
    width: Math.max(260, Math.floor(fig.clientWidth || container.clientWidth || 560)),
    height: extra.height ?? 240,
    legend: { live: false },
    scales: { x: { time: false }, ...(extra.scales ?? {}) },
    axes: extra.axes ?? [xAxis, yAxis],
    series: [{ label: extra.xLabel ?? 'x' }, ...series],
  };
  if (extra.mode) opts.mode = extra.mode;
  const p = new uPlot(opts, data, div);
  p.root.dataset.title = title;
  plots.push(p);
  figurePlots.set(fig, p);
  resizer.observe(fig);
  return p;
}

// --- the progress curve while a job runs

export function liveProgress(job, log) {
  if (shownJob !== job.id) return;
  const box = document.getElementById('live-box');
  if (!box) return;
  const status = box.querySelector('.live-status');
  status.textContent = `${job.state} · ${Math.round(job.progress * 100)} % · ${job.message}`;
  if (job.kind !== 'evolve' || !log?.length) return;
  const parsed = log.map((e) => ({ ...parseProgressMessage(e.message), ...e }));
  const withBest = parsed.filter((e) => e.best !== null);
  let data;
  let series;
  let axes;
  if (withBest.length) {
    const xs = withBest.map((e, i) => e.generation ?? i + 1);
    const task = Boolean(job.spec?.task);
    data = [Float64Array.from(xs), Float64Array.from(withBest, (e) => (task ? e.best : Math.max(e.best, 1e-12)))];
    series = [{ label: 'best so far', stroke: '#d62728', width: 2 }];
    axes = [{ label: 'generation' }, task ? { label: 'best fitness', size: 64 } : { label: 'best value (log)', size: 64, values: logTicks }];
  } else {
    // This server's evolve progress carries no best value ("k/N seeds"): draw progress over
    // time so the curve still moves; the per-generation curves come from evolve.csv at the end.
    const t0 = parsed[0].t;
    data = [Float64Array.from(parsed, (e) => (e.t - t0) / 1000), Float64Array.from(parsed, (e) => e.progress * 100)];
    series = [{ label: 'progress %', stroke: '#1f77b4', width: 2 }];
    axes = [{ label: 'seconds' }, { label: 'progress %', size: 60 }];
    box.querySelector('.live-note').textContent = 'The server\'s progress messages carry no best value yet; the fitness curves appear when the job finishes.';
  }
  const logY = withBest.length > 0 && !job.spec?.task;  // Rastrigin's f spans decades; fitness does not
  if (!livePlot || liveJob !== job.id || livePlot.series.length !== data.length || livePlot.root.dataset.logy !== String(logY)) {
    if (livePlot) livePlot.destroy();
    const div = box.querySelector('.plot');
    div.replaceChildren();
    livePlot = new uPlot({
      width: Math.max(280, Math.min(720, box.clientWidth || 560)),
      height: 200,
      legend: { live: false },
      scales: { x: { time: false }, y: logY ? { distr: 3 } : {} },
      axes,
      series: [{ label: 'x' }, ...series],
    }, data, div);
    livePlot.root.dataset.logy = String(logY);
    liveJob = job.id;
  } else {
    livePlot.setData(data);
  }
}

// --- the whole result

export async function renderResult(job, log) {
  const token = ++renderToken;
  cleanup();
  shownJob = job.id;
  const box = root();
  box.replaceChildren();
  document.getElementById('result-title').textContent = `Result of ${job.kind} job ${job.id}`;
  box.append(h('p', { class: 'job-meta' },
    h('span', { class: 'state-pill', 'data-state': job.state }, job.state),
    ` owner ${job.owner} · created ${job.created_at}${job.finished_at ? ` · finished ${job.finished_at}` : ''}`));
  if (job.error) box.append(h('p', { class: 'error-msg', role: 'alert' }, job.error));
  box.append(h('details', {}, h('summary', {}, 'Spec'), h('pre', {}, JSON.stringify(job.spec, null, 2))));

  if (job.state === 'queued' || job.state === 'running') {
    box.append(h('div', { id: 'live-box', class: 'live-box' },
      h('p', { class: 'live-status' }, `${job.state} · ${Math.round(job.progress * 100)} %`),
      h('p', { class: 'live-note muted' }),
      h('div', { class: 'plot' })));
    liveProgress(job, log);
    return;
  }
  if (job.state !== 'succeeded') return;

  box.append(artifactList(job));
  let result = null;
  try {
    result = await api.jobResult(job.id);
  } catch (err) {
    box.append(h('p', { class: 'error-msg', role: 'alert' }, `result: ${err.message}`));
  }
  if (token !== renderToken) return;
  const view = h('div', { class: 'result-view', 'data-kind': job.kind });
  box.append(view);
  try {
    await (VIEWS[job.kind] ?? genericView)(job, result, view);
  } catch (err) {
    if (token === renderToken) view.append(h('p', { class: 'error-msg', role: 'alert' }, `cannot show the result: ${err.message}`));
  }
  // A newer render (another job clicked, or this one's finish) may have begun meanwhile.
  if (token !== renderToken) return;
  if (job.models.length) box.append(useModelBox(job));
}

function artifactList(job) {
  const list = h('ul', { class: 'artifacts' });
  for (const a of job.artifacts) {
    const href = api.artifactUrl(job.id, a.name);
    const link = h('a', { href, download: a.name, 'data-artifact': a.name },
      `${a.name}`, h('small', {}, ` ${a.role}, ${humanBytes(a.bytes)}`));
    // With a classroom token a plain link would be refused (no Authorization header): fetch it
    // and hand the browser the bytes instead.
    link.addEventListener('click', async (ev) => {
      if (!currentToken()) return;
      ev.preventDefault();
      try {
        const blob = await api.artifactBlob(job.id, a.name);
        const url = URL.createObjectURL(blob);
        const tmp = h('a', { href: url, download: a.name });
        document.body.append(tmp);
        tmp.click();
        tmp.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10000);
      } catch (err) {
        showError(link, err);
      }
    });
    list.append(h('li', {}, link));
  }
  return h('section', { class: 'artifact-box' }, h('h3', {}, 'Downloads'), list);
}

function humanBytes(n) {
  return n < 1024 ? `${n} B` : n < 1048576 ? `${(n / 1024).toFixed(1)} KiB` : `${(n / 1048576).toFixed(1)} MiB`;
}

async function picture(job, name, alt) {
  if (!job.artifacts.some((a) => a.name === name)) return null;
  const blob = await api.artifactBlob(job.id, name);
  const url = URL.createObjectURL(blob);
  urls.push(url);
  return h('img', { class: 'result-picture', src: url, alt, 'data-artifact': name });
}

async function csv(job, name) {
  if (!job.artifacts.some((a) => a.name === name)) return null;
  return parseCsv(await api.artifactText(job.id, name));
}

/** The result's scalar values as a table (every kind has some: counts, errors, metrics). */
function scalarTable(obj, caption) {
  const rows = [];
  for (const [k, v] of Object.entries(obj ?? {})) {
    if (k === 'run' || k === 'job' || k === 'timing') continue;
    if (v === null || typeof v !== 'object') rows.push(h('tr', {}, h('th', { scope: 'row' }, k), h('td', {}, typeof v === 'number' ? fmtNum(v) : String(v))));
  }
  if (!rows.length) return null;
  return h('table', { class: 'kv' }, h('caption', {}, caption), h('tbody', {}, rows));
}

function fmtNum(v) {
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toPrecision(4);
}

function genericView(job, result, view) {
  const t = scalarTable(result, 'Result');
  if (t) view.append(t);
  if (result?.timing) view.append(h('p', { class: 'muted' }, `ran in ${fmt(result.timing.wall_s, 1)} s`));
}

const VIEWS = {
  async sweep(job, result, view) {
    if (result?.best) view.append(scalarTable(result.best, 'Lowest error'));
    genericView(job, result, view);
    const img = await picture(job, 'sweep.png', 'Heat map of the squared error over the (Kp, Ki) grid');
    if (img) view.append(h('figure', {}, img, h('figcaption', {}, 'sum of squared error over the grid')));
  },

  async step_response(job, result, view) {
    genericView(job, result, view);
    const data = await csv(job, 'step_response.csv');
    if (data) {
      const c = data.columns;
      const target = new Float64Array(data.rows).fill(job.spec.target_deg ?? 45);
      addPlot(view, 'Angle and target (°)', [
        { label: 'angle', stroke: '#1f5fbf', width: 2 },
        { label: 'target', stroke: '#888', dash: [6, 4] },
      ], [c.t_s, c.angle_deg, target], { xLabel: 't (s)', yLabel: '°' });
      addPlot(view, 'Torque and its P, I, D terms (N·m)', [
        { label: 'torque', stroke: '#000', width: 2 },
        { label: 'P', stroke: '#d62728' }, { label: 'I', stroke: '#2ca02c' }, { label: 'D', stroke: '#9467bd' },
      ], [c.t_s, c.torque_nm, c.p_nm, c.i_nm, c.d_nm], { xLabel: 't (s)', yLabel: 'N·m' });
    }
  },

  async train(job, result, view) {
    for (const [joint, r] of Object.entries(result?.joints ?? {})) {
      view.append(h('h3', {}, joint), scalarTable(
        { train_mse: r.train_mse, test_mse: r.test_mse, train_rows: r.train_rows, test_rows: r.test_rows }, `${joint}: errors`));
      const curve = await csv(job, r.curve);
      if (curve) {
        const c = curve.columns;
        addPlot(view, `${joint}: training curve (MSE, log scale)`, [
          { label: 'train', stroke: '#1f77b4', width: 2 },
          { label: 'test', stroke: '#ff7f0e', width: 2 },
        ], [c.epoch, floorLog(c.train_mse), floorLog(c.test_mse)], { xLabel: 'epoch', xInteger: true, yLabel: 'MSE', scales: { y: { distr: 3 } } });
      }
    }
    for (const [joint, r] of Object.entries(result?.joints ?? {})) {
      const pred = r.predictions ? await csv(job, r.predictions) : null;
      if (pred?.rows) addScatter(view, joint, pred, r.predictions_rows ?? 'test');
    }
    const img = await picture(job, 'train.png', 'Training curve and test set: predicted against PID torque');
    if (img) view.append(h('figure', {}, img, h('figcaption', {}, 'training curve and predicted vs PID torque on the test set')));
  },

  async study(job, result, view) {
    const rows = result?.results ?? [];
    const key = result?.study === 'trainsize' ? 'train_rows' : 'clusters';
    view.append(h('table', { class: 'study' },
      h('caption', {}, `LCNN error against ${key === 'clusters' ? 'the cluster count' : 'the training rows'} (mean ± std over seeds)`),
      h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, key), h('th', { scope: 'col' }, 'train MSE'), h('th', { scope: 'col' }, 'test MSE'))),
      h('tbody', {}, rows.map((r) => h('tr', {},
        h('th', { scope: 'row' }, String(r[key])),
        h('td', {}, `${fmtNum(r.train_mse_mean)} ± ${fmtNum(r.train_mse_std)}`),
        h('td', {}, `${fmtNum(r.test_mse_mean)} ± ${fmtNum(r.test_mse_std)}`))))));
    if (rows.length > 1) {
      addPlot(view, 'Mean error (log scale)', [
        { label: 'train', stroke: '#1f77b4', width: 2, points: { show: true } },
        { label: 'test', stroke: '#ff7f0e', width: 2, points: { show: true } },
      ], [Float64Array.from(rows, (r) => r[key]), floorLog(Float64Array.from(rows, (r) => r.train_mse_mean)),
        floorLog(Float64Array.from(rows, (r) => r.test_mse_mean))], { xLabel: key, yLabel: 'MSE', scales: { y: { distr: 3 } } });
    }
  },

  async evolve(job, result, view) {
    if (job.spec?.task) {
      await robotEvolution(job, result, view);
      return;
    }
    if (result?.summary) view.append(scalarTable(result.summary, 'Best values over the seeds'));
    const data = await csv(job, 'evolve.csv');
    if (data && data.rows) {
      const { seed, generation, best } = data.columns;
      const bySeed = new Map();
      for (let i = 0; i < data.rows; i++) {
        if (!bySeed.has(seed[i])) bySeed.set(seed[i], []);
        bySeed.get(seed[i]).push(i);
      }
      const gens = Math.max(...[...bySeed.values()].map((ix) => ix.length));
      const x = Float64Array.from({ length: gens }, (_, g) => g + 1);
      const seeds = [...bySeed.keys()];
      const series = [];
      const cols = [x];
      for (const s of seeds.slice(0, SEED_SERIES)) {
        const ix = bySeed.get(s);
        const y = new Float64Array(gens).fill(NaN);
        for (const i of ix) y[generation[i] - 1] = Math.max(best[i], 1e-12);
        series.push({ label: `seed ${s}`, stroke: LEG_COLOURS[series.length % LEG_COLOURS.length], width: 1 });
        cols.push(y);
      }
      // The median over every seed (runs that stopped early keep their last value).
      const median = new Float64Array(gens);
      const lastOf = seeds.map(() => NaN);
      const column = new Float64Array(seeds.length);
      const pos = seeds.map(() => 0);
      for (let g = 0; g < gens; g++) {
        seeds.forEach((s, k) => {
          const ix = bySeed.get(s);
          while (pos[k] < ix.length && generation[ix[pos[k]]] <= g + 1) lastOf[k] = best[ix[pos[k]++]];
          column[k] = lastOf[k];
        });
        const sorted = Array.from(column).filter(Number.isFinite).sort((a, b) => a - b);
        median[g] = sorted.length ? Math.max(sorted[sorted.length >> 1], 1e-12) : NaN;
      }
      series.push({ label: 'median', stroke: '#000', width: 2.5 });
      cols.push(median);
      addPlot(view, `Best value so far per generation (${seeds.length} seed${seeds.length > 1 ? 's' : ''}, log scale)`,
        series, cols, { xLabel: 'generation', xInteger: true, yLabel: 'f', scales: { y: { distr: 3 } }, height: 280 });
    }
    const img = await picture(job, 'evolve.png', 'Best value per generation, one line per seed');
    if (img) view.append(h('details', {}, h('summary', {}, 'The runner\'s picture'), img));
  },

  async terrain_suite(job, result, view) {
    genericView(job, result, view);
    if (Array.isArray(result?.summary)) {
      const keys = Object.keys(result.summary[0] ?? {}).filter((k) => typeof result.summary[0][k] !== 'object');
      view.append(h('table', { class: 'study' }, h('caption', {}, 'Per height'),
        h('thead', {}, h('tr', {}, keys.map((k) => h('th', { scope: 'col' }, k)))),
        h('tbody', {}, result.summary.map((r) => h('tr', {}, keys.map((k) => h('td', {}, typeof r[k] === 'number' ? fmtNum(r[k]) : String(r[k]))))))));
    }
    const img = await picture(job, 'terrain_suite.png', 'Pass rate and median speed against terrain height');
    if (img) view.append(h('figure', {}, img));
  },

  async record(job, result, view) {
    genericView(job, result, view);
    const ref = `job:${job.id}/record.csv`;
    view.append(h('p', {}, h('button', { type: 'button', onclick: () => emit('train-on', ref) }, 'Train an LCNN on this recording'),
      ' ', h('code', {}, ref)));
  },

  async simulate(job, result, view) {
    genericView(job, result, view);
  },
};

/** Predicted against PID torque, one point per row (x sorted: uPlot wants ascending x), and the
 *  diagonal where they would agree. */
function addScatter(view, joint, pred, rows) {
  const pairs = [];
  const { pid_torque_nm: pid, lcnn_torque_nm: lcnn } = pred.columns;
  for (let i = 0; i < pred.rows; i++) pairs.push([pid[i], lcnn[i]]);
  pairs.sort((a, b) => a[0] - b[0]);
  const x = Float64Array.from(pairs, (p) => p[0]);
  addPlot(view, `${joint}: predicted against PID torque (${pairs.length} ${rows} rows, N·m)`, [
    { label: 'LCNN', stroke: '#1f77b4', paths: () => null, points: { show: true, space: 0, size: 3, fill: '#1f77b4' } },
    { label: 'predicted = PID', stroke: '#888', dash: [6, 4] },
  ], [x, Float64Array.from(pairs, (p) => p[1]), x], { xLabel: 'PID torque (N·m)', yLabel: 'LCNN (N·m)' });
}

/** An evolve job with a task: the best and mean fitness per generation, the best robot's
 *  fitness per joint, and the summary. */
async function robotEvolution(job, result, view) {
  const keep = ['best_fitness', 'min_joint_fitness', 'reached_target', 'distance_m', 'fell', 'diverged',
    'evaluations', 'generations_done', 'wall_s', 'seed'];
  const summary = Object.fromEntries(keep.filter((k) => result?.[k] !== undefined).map((k) => [k, result[k]]));
  const t = scalarTable(summary, `Best robot (${job.spec.task})`);
  if (t) view.append(t);
  const data = await csv(job, 'history.csv');
  if (data?.rows) {
    const c = data.columns;
    addPlot(view, 'Fitness per generation', [
      { label: 'best so far', stroke: '#d62728', width: 2 },
      { label: 'generation mean', stroke: '#1f77b4', width: 1.5 },
    ], [c.generation, c.best, c.mean], { xLabel: 'generation', yLabel: 'fitness', xInteger: true });
    const joints = data.header.filter((k) => /^leg\d/.test(k));
    if (joints.length) {
      // A leg's colour (legs 0..5, as the gait strip), its joints told apart by dashes.
      const kinds = ['hip1', 'hip2', 'knee'];
      addPlot(view, 'The best robot\'s fitness per joint', joints.map((k) => {
        const [leg, kind] = [Number(k[3]), kinds.indexOf(k.slice(5))];
        return { label: k, stroke: LEG_COLOURS[leg % LEG_COLOURS.length], width: 1, dash: kind > 0 ? [4 * kind, 3] : undefined };
      }), [c.generation, ...joints.map((k) => c[k])], { xLabel: 'generation', yLabel: 'fitness', height: 280, xInteger: true });
    }
  }
  const img = await picture(job, 'history.png', 'Best and mean fitness per generation; per-joint fitness of the best robot');
  if (img) view.append(h('details', {}, h('summary', {}, 'The runner\'s picture'), img));
}

/** Tick labels with as many decimals as the tick step needs (a fitness near 0.996 that moves by
 *  1e-4 would otherwise read 0.996 on every tick). */
function stepTicks(u, splits) {
  const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : 0;
  const decimals = step > 0 ? Math.min(12, Math.max(0, -Math.floor(Math.log10(step) + 1e-9))) : 3;
  return splits.map((v) => (Math.abs(v) >= 1e5 || (v !== 0 && Math.abs(v) < 1e-4 && decimals > 8) ? v.toExponential(2) : v.toFixed(decimals)));
}

function floorLog(a) {
  return Float64Array.from(a, (v) => (Number.isFinite(v) ? Math.max(v, 1e-12) : NaN));
}

/** "Use this model": put one of the job's models on a joint (or a leg, a kind, all) of a
 *  session. */
function useModelBox(job) {
  const sessionSel = h('select', { 'aria-label': 'Session' });
  const modelSel = h('select', { 'aria-label': 'Model' });
  const joint = h('input', { type: 'text', 'aria-label': 'Joints', size: 10 });
  const button = h('button', { type: 'button', class: 'btn-primary' }, 'Use this model');
  const box = h('section', { class: 'use-model' }, h('h3', {}, 'Use this model'),
    h('div', { class: 'form-grid' },
      h('label', {}, 'Model ', modelSel),
      h('label', {}, 'Session ', sessionSel),
      h('label', {}, 'Joints ', joint)),
    button);
  const fill = async () => {
    const [sessions, models] = await Promise.all([api.listSessions(), api.listModels()]);
    state.models = models;
    for (const id of job.models) {
      const m = models.find((x) => x.id === id);
      modelSel.append(h('option', { value: id, 'data-joint': m?.joint ?? '' }, m ? `${m.name} (${m.joint})` : id));
    }
    for (const s of sessions) sessionSel.append(h('option', { value: s.id }, `${s.name} (${s.owner})`));
    if (state.sessionId) sessionSel.value = state.sessionId;
    joint.value = modelSel.selectedOptions[0]?.dataset.joint ?? 'leg1.hip1';
    if (!sessions.length) showError(button, 'Create a session first (the session bar above).');
  };
  modelSel.addEventListener('change', () => {
    joint.value = modelSel.selectedOptions[0]?.dataset.joint || joint.value;
  });
  button.addEventListener('click', () => withButton(button, async () => {
    if (!sessionSel.value) throw new Error('Choose a session.');
    const res = await api.setController(sessionSel.value, joint.value.trim(), { kind: 'lcnn', model_id: modelSel.value });
    toast(`${res.joints.map((j) => j.name).join(', ')} now run${res.joints.length === 1 ? 's' : ''} the LCNN.`);
  }));
  fill().catch((err) => showError(button, err));
  return box;
}
