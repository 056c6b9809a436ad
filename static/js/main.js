// Boots the dashboard: signs in when the server needs a token, wires the panels, the tabs, the
// connection badge and the keyboard shortcuts. Panels talk through bus.js, not to each other.

import { api, onUnauthorized, ApiError } from './api.js';
import { currentToken, setToken } from './auth.js';
import { $, showError } from './dom.js';
import { emit, on } from './bus.js';
import { state } from './state.js';
import { loadPalette } from './palette.js';
import { initSessions, refreshList, selectSession, togglePlay, step, reset, nudgeSpeed } from './sessions.js';
import { initView, viewStats, cameraActions } from './view.js';
import { initPlots, plotStats } from './plots.js';
import { initGaitStrip, gaitStats } from './gait-strip.js';
import { initMetrics } from './metrics.js';
import { initTune } from './tune.js';
import { initJobs, refreshJobs, jobsStats } from './jobs.js';
import { resultStats } from './job-results.js';
import { currentHz } from './session-stream.js';

const TABS = ['watch', 'tune', 'jobs'];

function showTab(name, focus = false) {
  for (const t of TABS) {
    const tab = $(`#tab-${t}`);
    const selected = t === name;
    tab.setAttribute('aria-selected', String(selected));
    tab.tabIndex = selected ? 0 : -1;
    $(`#panel-${t}`).hidden = !selected;
    if (selected && focus) tab.focus();
  }
  document.body.dataset.tab = name;
  if (name === 'jobs') refreshJobs();
  emit('tab', name);
}

function initTabs() {
  for (const t of TABS) {
    const tab = $(`#tab-${t}`);
    tab.addEventListener('click', () => showTab(t));
    // The ARIA tabs pattern: arrows move between tabs, Home/End to the ends.
    tab.addEventListener('keydown', (ev) => {
      const i = TABS.indexOf(t);
      const next = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: TABS.length - 1 }[ev.key];
      if (next === undefined) return;
      ev.preventDefault();
      showTab(TABS[(next + TABS.length) % TABS.length], true);
    });
  }
}

function initConnectionBadge() {
  const badge = $('#conn');
  on('connection', ({ state: s, delayMs, idle }) => {
    badge.dataset.state = s;
    badge.textContent = idle ? 'no session'
      : s === 'reconnecting' ? `reconnecting${delayMs ? ` in ${(delayMs / 1000).toFixed(1)} s` : '…'}`
        : s === 'connected' ? `connected · ${currentHz()} Hz` : s;
  });
}

function typingIn(target) {
  return target.closest?.('input, select, textarea, [contenteditable], dialog') !== null;
}

function initKeyboard() {
  document.addEventListener('keydown', (ev) => {
    if (ev.ctrlKey || ev.metaKey || ev.altKey || typingIn(ev.target)) return;
    const onButton = ev.target.closest?.('button, a, summary');
    const actions = {
      ' ': () => togglePlay(),
      s: () => step(),
      r: () => reset(),
      '+': () => nudgeSpeed(1),
      '=': () => nudgeSpeed(1),
      '-': () => nudgeSpeed(-1),
      1: () => showTab('watch', true),
      2: () => showTab('tune', true),
      3: () => showTab('jobs', true),
      f: () => cameraActions.follow(),
      t: () => cameraActions.top(),
      o: () => cameraActions.orbit(),
      p: () => toggleBigText(),
      '?': () => $('#help').showModal(),
    };
    const fn = actions[ev.key.length === 1 ? ev.key.toLowerCase() : ev.key];
    // Space on a focused button is that button's click, not play/pause.
    if (!fn || (ev.key === ' ' && onButton)) return;
    ev.preventDefault();
    fn();
  });
  $('#help-btn').addEventListener('click', () => $('#help').showModal());
}

function toggleBigText(force) {
  const on_ = force ?? !document.documentElement.classList.contains('big');
  document.documentElement.classList.toggle('big', on_);
  $('#big-text').setAttribute('aria-pressed', String(on_));
  try {
    localStorage.setItem('hexapod.big', on_ ? '1' : '');
  } catch {
    /* storage disabled */
  }
  window.dispatchEvent(new Event('resize'));
}

// --- sign-in

let signingIn = null;

/** Resolves once /api/me answers: at once without tokens, after the prompt with them. */
function signIn() {
  if (signingIn) return signingIn;
  signingIn = new Promise((resolve) => {
    const dialog = $('#signin');
    const form = $('#signin-form');
    const input = $('#signin-token');
    const error = $('#signin-error');
    const attempt = async () => {
      try {
        const me = await api.me();
        if (dialog.open) dialog.close();
        signingIn = null;
        resolve(me);
      } catch (err) {
        if (err instanceof ApiError && err.status === 401) {
          if (currentToken()) showError(error, 'That token is not known to this server.');
          setToken('');
          if (!dialog.open) dialog.showModal();
          input.focus();
        } else {
          showError(error, err);
          if (!dialog.open) dialog.showModal();
        }
      }
    };
    form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      setToken(input.value.trim());
      input.value = '';
      attempt();
    });
    // Escape must not leave a page that cannot work without a token.
    dialog.addEventListener('cancel', (ev) => ev.preventDefault());
    attempt();
  });
  return signingIn;
}

function showMe(me) {
  state.me = me;
  $('#who').textContent = `${me.name} · ${me.role}`;
  $('#sign-out').hidden = !currentToken();
  document.body.dataset.role = me.role;
  emit('me', me);
}

async function boot() {
  await loadPalette();
  initTabs();
  initConnectionBadge();
  initSessions();
  initView();
  initPlots();
  initGaitStrip();
  initMetrics();
  initTune();
  initJobs();
  initKeyboard();
  $('#big-text').addEventListener('click', () => toggleBigText());
  try {
    if (localStorage.getItem('hexapod.big')) toggleBigText(true);
  } catch {
    /* storage disabled */
  }
  $('#sign-out').addEventListener('click', () => {
    setToken('');
    location.reload();
  });
  onUnauthorized(() => signIn().then(showMe));

  showMe(await signIn());
  const sessions = await refreshList();
  // #session=ID reopens a session after a reload; otherwise the newest one.
  const fromHash = new URLSearchParams(location.hash.slice(1)).get('session');
  const pick = sessions.find((s) => s.id === fromHash) ?? sessions[sessions.length - 1];
  if (pick) selectSession(pick.id);
  refreshJobs();
  document.body.dataset.ready = 'true';
}

// Read-only numbers for the console, the end-to-end tests and the soak script: what the plots,
// the view and the job list hold. Nothing in the page depends on it.
window.hexapodLab = Object.freeze({
  state,
  plots: plotStats,
  view: viewStats,
  gait: gaitStats,
  jobs: jobsStats,
  result: resultStats,
});

boot().catch((err) => {
  console.error('dashboard failed to start', err);
  showError($('#session-error'), err);
});
