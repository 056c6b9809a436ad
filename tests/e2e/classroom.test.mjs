// A classroom server (--tokens): the page asks for a token, refuses a wrong one, keeps the right
// one in sessionStorage for REST and the WebSocket (?access_token=), a student sees only their own
// sessions and jobs, and a teacher sees everyone's with the owner.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { Server, launchBrowser, openDashboard, screenshotPath, until } from './harness.mjs';

const TEACHER = 'Yk3v9QwZt8p2LmNa7rBc';
const STUDENT = 'd8Hq2ZrT5vWm1KxPe4Uj';
let server;
let browser;
let mine;
let theirs;

before(async () => {
  server = await new Server({ tokens: [['ms_lee', 'teacher', TEACHER], ['anna', 'student', STUDENT]] }).start();
  theirs = await server.api('POST', '/api/sessions', { name: 'teacher demo' }, { token: TEACHER });
  mine = await server.api('POST', '/api/sessions', { name: 'anna walk' }, { token: STUDENT });
  await server.api('POST', '/api/jobs', { kind: 'step_response', seconds: 0.5 }, { token: STUDENT });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  assert.equal(await server?.close(), 0, 'the server stopped cleanly');
});

/** Opens the page, which must stop at the sign-in prompt (openDashboard waits for ready). */
async function openSignedOut() {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const problems = [];
  // The 401s are the point of these tests; anything else logged is a failure.
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of 401/.test(m.text())) problems.push(m.text());
  });
  page.on('pageerror', (e) => problems.push(e.message));
  // Chromium's "Failed to load resource" line has no URL; this one names it.
  page.on('response', (r) => {
    if (r.status() === 404) problems.push(`404 for ${r.url()}`);
  });
  await page.goto(server.url + '/');
  try {
    await page.waitForSelector('#signin[open]', { timeout: 20000 });
  } catch (err) {
    const state = await page.evaluate(() => ({ ready: document.body.dataset.ready, error: document.getElementById('session-error').textContent }));
    throw new Error(`no sign-in prompt: ${JSON.stringify({ state, problems })}\n${err.message}`);
  }
  return { page, problems, context };
}

async function signIn(page, token) {
  await page.fill('#signin-token', token);
  await page.click('#signin-form button[type="submit"]');
}

/** Waits for the page to finish starting after a sign-in, saying why when it does not. */
async function ready(page, problems) {
  try {
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  } catch (err) {
    throw new Error(`the dashboard did not start after signing in: ${JSON.stringify(problems)}\n${err.message}`);
  }
}

test('a student signs in with a token and sees only their own session and job', async () => {
  const { page, problems, context } = await openSignedOut();
  await page.screenshot({ path: screenshotPath('classroom-signin') });
  await signIn(page, 'not-a-known-token-123');
  await until(async () => /not known/.test(await page.locator('#signin-error').textContent()), 'the wrong token refused');
  await signIn(page, STUDENT);
  await ready(page, problems);
  assert.equal(await page.locator('#who').textContent(), 'anna · student');
  assert.equal(await page.evaluate(() => sessionStorage.getItem('hexapod.token')), STUDENT);
  const options = await page.locator('#session-select option').allTextContents();
  assert.ok(options.some((o) => o.startsWith('anna walk')), `own session listed: ${options}`);
  assert.ok(!options.some((o) => o.startsWith('teacher demo')), 'the teacher\'s session is not');
  // The stream authenticates with ?access_token=.
  await until(async () => (await page.locator('#conn').getAttribute('data-state')) === 'connected', 'the WebSocket connected');
  await until(() => page.evaluate((id) => window.hexapodLab.state.telemetry && window.hexapodLab.state.sessionId === id, mine.id), 'telemetry');
  await page.click('#tab-jobs');
  await until(async () => (await page.locator('#job-rows tr').count()) === 1, 'the student\'s one job');
  assert.equal(await page.locator('.job-list').evaluate((t) => t.classList.contains('show-owner')), false, 'no owner column for a student');
  // A reload keeps the token (sessionStorage) and signs in silently.
  await page.reload();
  await ready(page, problems);
  assert.equal(await page.locator('#signin').evaluate((d) => d.open), false);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a teacher sees every session and job with its owner', async () => {
  const { page, problems, context } = await openSignedOut();
  await signIn(page, TEACHER);
  await ready(page, problems);
  assert.equal(await page.locator('#who').textContent(), 'ms_lee · teacher');
  const options = await page.locator('#session-select option').allTextContents();
  assert.ok(options.some((o) => o.startsWith('anna walk — anna')), `the student's session with its owner: ${options}`);
  assert.ok(options.some((o) => o.startsWith('teacher demo')), 'and the teacher\'s own');
  await page.selectOption('#session-select', mine.id);
  await until(async () => (await page.locator('#session-owner').textContent()) === 'owner: anna', 'the owner beside the session');
  await page.click('#tab-jobs');
  await until(async () => (await page.locator('#job-rows tr').count()) === 1, 'the student\'s job');
  assert.equal(await page.locator('#job-rows td.owner-col').first().textContent(), 'anna');
  assert.equal(await page.locator('.job-list').evaluate((t) => t.classList.contains('show-owner')), true);
  await page.screenshot({ path: screenshotPath('classroom-teacher-jobs') });
  assert.deepEqual(problems, []);
  await context.close();
});
