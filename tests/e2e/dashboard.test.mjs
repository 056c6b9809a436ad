// The dashboard against the real server: loads clean, plots get telemetry, a gain change
// changes the joint's behaviour, an LCNN swap shows in the grid and the rendered view, errors
// appear beside their control, and the keyboard drives the clock. Screenshots go to E2E_OUT.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { Server, launchBrowser, openDashboard, screenshotPath, until, sleep, TESTDATA } from './harness.mjs';

let server;
let browser;
let page;
let problems;
let session;

before(async () => {
  server = await new Server().start();
  session = await server.api('POST', '/api/sessions', { name: 'e2e walk', seed: 4 });
  browser = await launchBrowser();
  ({ page, problems } = await openDashboard(browser, server));
});

after(async () => {
  await browser?.close();
  const code = await server?.close();
  assert.equal(code, 0, 'the server stopped cleanly');
});

const telemetry = () => page.evaluate(() => window.hexapodLab.state.telemetry);

test('the page loads with no console errors and follows the newest session', async () => {
  await until(() => page.evaluate(() => window.hexapodLab.state.telemetry?.t_s > 0.5), 'telemetry in the page');
  assert.equal(await page.locator('#session-select').inputValue(), session.id);
  await until(async () => (await page.locator('#conn').textContent()).startsWith('connected'), 'the connection badge');
  assert.equal(await page.locator('#conn').getAttribute('data-state'), 'connected');
  await sleep(1500);
  assert.deepEqual(problems, [], `no console errors or page errors: ${JSON.stringify(problems)}`);
});

test('plots and the gait strip receive telemetry, history stays bounded', async () => {
  const stats = await until(async () => {
    const s = await page.evaluate(() => window.hexapodLab.plots());
    return s.points.angle > 50 && s.frames > 5 ? s : null;
  }, 'plot points');
  for (const name of ['angle', 'torque', 'force', 'body']) assert.ok(stats.points[name] > 50, `${name} plot has data`);
  assert.ok(stats.ringLength <= 3000, 'ring bounded');
  const gait = await page.evaluate(() => window.hexapodLab.gait());
  assert.ok(gait.samples > 50, 'gait strip has samples');
  // The metrics panel shows live numbers.
  await until(async () => /m$/.test(await page.locator('[data-m="distance"]').textContent()), 'metrics');
  await sleep(2500);  // a few seconds of history in the plots and the gait strip
  await page.screenshot({ path: screenshotPath('dashboard-watch'), fullPage: true });
});

test('changing a gain changes the joint\'s behaviour in telemetry', async () => {
  // leg1.hip1 (index 3) with Kp = Ki = Kd = 0 puts out no torque at all; before, it works.
  await until(async () => Math.abs((await telemetry()).joints.torque_nm[3]) > 0.01, 'a working leg1.hip1');
  await page.click('#tab-tune');
  await page.click('button.joint-cell[data-joint="leg1.hip1"]');
  await page.check('input[name="scope"][value="joint"]');
  await until(async () => (await page.locator('#g-kp').inputValue()) !== '', 'the joint\'s gains in the editor');
  const before = Number(await page.locator('#g-kp').inputValue());
  assert.ok(before > 0, 'preset Kp shown');
  await page.fill('#g-kp', '0');
  await page.fill('#g-ki', '0');
  await page.fill('#g-kd', '0');
  await page.click('#gains-apply');
  // The server answers once the gains are applied (at a step boundary); from then on every
  // telemetry sample has zero torque on leg1.hip1 and the other joints work on.
  await until(async () => (await server.api('GET', `/api/sessions/${session.id}/joints`)).joints[3].controller.gains.kp === 0,
    'the server applied the gains');
  const applied = (await server.api('GET', `/api/sessions/${session.id}/state`)).t_s;
  const samples = [];
  while (samples.length < 10) {
    const s = await telemetry();
    if (s.t_s > applied && s.t_s !== samples.at(-1)?.t_s) samples.push(s);
    await sleep(40);
  }
  for (const s of samples) assert.ok(s.joints.torque_nm[3] === 0, `leg1.hip1 torque ${s.joints.torque_nm[3]} at t=${s.t_s}`);
  assert.ok(samples.some((s) => Math.abs(s.joints.torque_nm[4]) > 0.01), 'leg1.hip2 still works');
  await until(async () => (await page.locator('button.joint-cell[data-joint="leg1.hip1"] .cell-torque').textContent()).startsWith('0.00'),
    'the grid shows the zero torque');
  // The event log names the change.
  await page.click('#tab-watch');
  await until(async () => (await page.locator('#event-log li[data-event="gains"]').count()) > 0, 'the gains event in the log');
  // Put the preset's PID back for the next tests.
  await server.api('PUT', `/api/sessions/${session.id}/joints/leg1.hip1/controller`, { kind: 'pid' });
});

test('a refused gain is explained next to Apply', async () => {
  await page.click('#tab-tune');
  await page.fill('#g-kp', '2000');   // gains.json: at most 1000
  await page.click('#gains-apply');
  const error = page.locator('#gains-apply + .error-msg, .gains .actions .error-msg').first();
  await until(async () => /validation_failed/.test(await error.textContent()), 'the server\'s error beside Apply');
  assert.match(await error.textContent(), /kp/);
  assert.equal(await page.locator('#g-kp').getAttribute('aria-invalid'), 'true');
  // The browser logs the 400 itself; that one was asked for.
  problems.splice(0, problems.length, ...problems.filter((p) => !/status of 400/.test(p)));
  await page.fill('#g-kp', '14');
});

/** Pixels of the rendered view that look like the LCNN colour (orange: red high, blue low). */
async function orangePixels() {
  return page.evaluate(() => {
    const c = document.getElementById('view-canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      if (r > 170 && g > 80 && g < 175 && b < 90 && r - b > 120) n++;
    }
    return n;
  });
}

test('swapping a joint to an LCNN model shows in the grid and the rendered view', async () => {
  await page.click('#tab-watch');
  await page.click('#cam-top');   // the whole robot from above: every segment is in the picture
  const framesAvailable = await until(async () => {
    const v = await page.evaluate(() => window.hexapodLab.view());
    return v.drawn > 3 || v.overlay === 'no-frames' ? v : null;
  }, 'frames or the no-frames state');
  await sleep(1000);
  const orangeBefore = framesAvailable.drawn > 3 ? await orangePixels() : 0;

  await page.click('#tab-tune');
  await page.click('button.joint-cell[data-joint="leg1.hip1"]');
  await page.setInputFiles('#model-upload', path.join(TESTDATA, 'leg1_hip1_lcnn.json'));
  await until(async () => (await page.locator('#model-select option').count()) > 0
    && (await page.locator('#model-select').inputValue()) !== '', 'the uploaded model in the list');
  const modelId = await page.locator('#model-select').inputValue();
  const models = await server.api('GET', '/api/models');
  assert.ok(models.models.some((m) => m.id === modelId && m.joint === 'leg1.hip1'), 'stored through the API');
  await page.check('input[name="scope"][value="joint"]');
  await page.click('#swap-lcnn');
  const cell = page.locator('button.joint-cell[data-joint="leg1.hip1"]');
  await until(async () => (await cell.getAttribute('data-controller')) === 'lcnn', 'the grid cell turns LCNN');
  assert.equal(await cell.locator('.ctl-badge').textContent(), 'LCNN');
  assert.equal(await page.locator('button.joint-cell[data-joint="leg1.hip2"]').getAttribute('data-controller'), 'pid');
  // The cell uses palette.json's LCNN colour.
  const border = await cell.evaluate((e) => getComputedStyle(e).borderLeftColor);
  const lcnnVar = await page.evaluate(() => getComputedStyle(document.documentElement).getPropertyValue('--colour-lcnn').trim());
  const hex = (rgb) => '#' + rgb.match(/\d+/g).slice(0, 3).map((x) => Number(x).toString(16).padStart(2, '0')).join('');
  assert.equal(hex(border), lcnnVar.toLowerCase());
  await until(async () => (await telemetry()).joints.controller[3] === 'lcnn', 'telemetry says lcnn');
  assert.match(await page.locator('#edit-controller').textContent(), /LCNN/);
  await page.screenshot({ path: screenshotPath('dashboard-tune-lcnn') });

  await page.click('#tab-watch');
  assert.ok(framesAvailable.drawn > 3,
    `the rendered view must show the swap, but this server sends no frames (${framesAvailable.overlay})`);
  const orangeAfter = await until(async () => {
    const n = await orangePixels();
    return n > orangeBefore + 40 ? n : null;
  }, 'LCNN-coloured segments in the rendered view', 10000, 250);
  assert.ok(orangeAfter > orangeBefore + 40, `orange pixels ${orangeBefore} → ${orangeAfter}`);
  await page.screenshot({ path: screenshotPath('dashboard-view-lcnn') });
  await page.click('#cam-follow');
});

test('keyboard: Space pauses and plays, S steps, tabs by number', async () => {
  // A clean, running session first: the LCNN walk before may have fallen or diverged.
  await server.api('PUT', `/api/sessions/${session.id}/joints/all/controller`, { kind: 'pid' });
  await server.api('POST', `/api/sessions/${session.id}/control`, { action: 'reset' });
  await server.api('POST', `/api/sessions/${session.id}/control`, { action: 'play' });
  await until(() => page.evaluate(() => window.hexapodLab.state.session?.state.status === 'running'), 'the page sees it running');
  await page.click('#tab-watch');
  await page.locator('body').focus();
  await page.evaluate(() => document.activeElement.blur());
  await page.keyboard.press('Space');
  await until(async () => (await server.api('GET', `/api/sessions/${session.id}`)).state.status === 'paused', 'paused by Space');
  const t0 = (await server.api('GET', `/api/sessions/${session.id}`)).state.steps;
  await page.keyboard.press('s');
  await until(async () => (await server.api('GET', `/api/sessions/${session.id}`)).state.steps === t0 + 1, 'one step by S');
  await page.keyboard.press('Space');
  await until(async () => (await server.api('GET', `/api/sessions/${session.id}`)).state.status === 'running',
    'running again', 20000, 100, async () => page.evaluate(() => ({
      page: window.hexapodLab.state.session?.state, error: document.getElementById('session-error').textContent,
      active: document.activeElement?.id || document.activeElement?.tagName })));
  await page.keyboard.press('3');
  assert.equal(await page.locator('#tab-jobs').getAttribute('aria-selected'), 'true');
  await page.keyboard.press('1');
  assert.equal(await page.locator('#panel-watch').isVisible(), true);
});

test('speed and reset from the session bar', async () => {
  const get = () => server.api('GET', `/api/sessions/${session.id}`);
  await page.selectOption('#ctl-speed', '2');
  await until(async () => (await get()).state.speed === 2, 'speed 2×');
  await page.selectOption('#ctl-speed', '1');
  await until(async () => (await get()).state.speed === 1, 'speed 1×');
  await until(async () => (await get()).state.time_s > 1, 'a second of walking');
  await page.click('#ctl-reset');
  await until(async () => (await get()).state.time_s < 1, 'reset to t = 0');
  assert.equal((await get()).state.status, 'running', 'a running session keeps running');
});

test('the gait table: tolerance applied, an out-of-range one refused with the reason', async () => {
  await page.click('#tab-tune');
  await until(async () => (await page.locator('#gait-form input[name="tolerance_deg"]').inputValue()) !== '', 'the gait table loaded');
  await page.fill('#gait-form input[name="tolerance_deg"]', '3');
  await page.click('#gait-apply');
  await until(async () => (await server.api('GET', `/api/sessions/${session.id}/gait`)).tolerance_deg === 3, 'tolerance 3° on the server');
  await page.fill('#gait-form input[name="tolerance_deg"]', '90');   // gait.json: at most 45
  await page.click('#gait-apply');
  const error = page.locator('#gait-apply ~ .error-msg').first();
  await until(async () => /validation_failed/.test(await error.textContent()), 'the refusal beside Apply gait');
  assert.equal((await server.api('GET', `/api/sessions/${session.id}/gait`)).tolerance_deg, 3, 'nothing changed');
  problems.splice(0, problems.length, ...problems.filter((p) => !/status of 400/.test(p)));
  await page.click('#gait-reload');
  await until(async () => (await page.locator('#gait-form input[name="tolerance_deg"]').inputValue()) === '3', 'reloaded');
  await page.click('#tab-watch');
});

test('sessions: create one from the form, switch, delete', async () => {
  await page.click('#session-new');
  await page.fill('#session-form input[name="name"]', 'boxes run');
  await page.selectOption('#session-form select[name="terrain_kind"]', 'boxes');
  await page.fill('#session-form input[name="height_m"]', '0.02');
  await page.selectOption('#session-form select[name="solver"]', 'quick');
  await page.click('#session-create');
  const created = await until(async () => {
    const list = (await server.api('GET', '/api/sessions')).sessions;
    return list.find((s) => s.name === 'boxes run');
  }, 'the new session');
  assert.equal(created.config.terrain.kind, 'boxes');
  assert.equal(created.config.terrain.height_m, 0.02);
  assert.equal(created.config.solver, 'quick');
  await until(async () => (await page.locator('#session-select').inputValue()) === created.id, 'switched to it');
  await until(() => page.evaluate(() => window.hexapodLab.state.telemetry?.t_s > 0.2), 'its telemetry');
  await page.click('#session-delete');
  await until(async () => !(await server.api('GET', '/api/sessions')).sessions.some((s) => s.id === created.id), 'deleted');
  await page.selectOption('#session-select', session.id);
  await until(() => page.evaluate((id) => window.hexapodLab.state.sessionId === id && window.hexapodLab.state.telemetry, session.id), 'back on the first session');
  assert.deepEqual(problems, [], `no console errors along the way: ${JSON.stringify(problems)}`);
});

test('a projector-sized window and a small laptop both lay out without overflow', async () => {
  for (const [w, hgt, big] of [[1280, 720, false], [1920, 1080, true]]) {
    await page.setViewportSize({ width: w, height: hgt });
    if (big) await page.click('#big-text');
    await sleep(500);
    const overflow = await page.evaluate(() => {
      const W = document.documentElement.clientWidth;
      const wide = [...document.querySelectorAll('body *')].filter((e) => e.offsetParent !== null && e.getBoundingClientRect().right > W + 0.5);
      return { px: document.documentElement.scrollWidth - W, wide: wide.slice(0, 5).map((e) => `${e.tagName.toLowerCase()}#${e.id}.${e.className}`) };
    });
    assert.ok(overflow.px <= 0, `no horizontal scroll at ${w}×${hgt}: ${JSON.stringify(overflow)}`);
    await page.screenshot({ path: screenshotPath(`dashboard-${w}x${hgt}${big ? '-projector' : ''}`) });
  }
  await page.click('#big-text');
});

test('the stream reconnects after a server restart and shows its state meanwhile', async () => {
  const badge = page.locator('#conn');
  await until(async () => (await badge.getAttribute('data-state')) === 'connected', 'connected before');
  assert.equal(await server.stop(), 0, 'graceful stop');
  await until(async () => (await badge.getAttribute('data-state')) === 'reconnecting', 'the badge says reconnecting');
  assert.match(await badge.textContent(), /reconnecting/);
  server.fixedPort = server.port;
  await server.start();
  await until(async () => (await badge.getAttribute('data-state')) === 'connected', 'connected again', 30000);
  // Sessions come back paused at t = 0 after a restart: the bar says so, and Play resumes it.
  await until(async () => (await page.locator('#session-status').getAttribute('data-status')) === 'paused', 'paused after the restart');
  await page.click('#ctl-play');
  await until(() => page.evaluate(() => window.hexapodLab.state.telemetry?.t_s > 0.3), 'telemetry again');
  // Refused connections while the server was down, and the 503s a stopping server answers
  // requests already on an open connection with, are logged by the browser itself.
  const unexpected = problems.filter((p) => !/ERR_CONNECTION_REFUSED|WebSocket connection to .* failed|status of 503/.test(p));
  assert.deepEqual(unexpected, [], `no other console errors: ${JSON.stringify(unexpected)}`);
});
