// Rendered frames (docs/api.md "Rendered frames"): the view keeps drawing new frames from the
// session's binary messages, follows the camera controls, and frame numbers and simulated times
// only move forward. A server that sends no frames fails this test with the view's own message.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { Server, launchBrowser, openDashboard, screenshotPath, until, sleep } from './harness.mjs';

let server;
let browser;
let page;
let problems;

before(async () => {
  server = await new Server().start();
  await server.api('POST', '/api/sessions', { name: 'frames', seed: 2 });
  browser = await launchBrowser();
  ({ page, problems } = await openDashboard(browser, server, { viewport: { width: 1280, height: 800 } }));
});

after(async () => {
  await browser?.close();
  assert.equal(await server?.close(), 0, 'the server stopped cleanly');
});

const view = () => page.evaluate(() => window.hexapodLab.view());

/** A cheap fingerprint of the canvas, to tell a new picture from the same one redrawn. */
const fingerprint = () => page.evaluate(() => {
  const c = document.getElementById('view-canvas');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let h = 0;
  for (let i = 0; i < d.length; i += 97) h = (h * 31 + d[i]) >>> 0;
  return h;
});

test('frames keep updating', async () => {
  const first = await until(async () => {
    const v = await view();
    return v.drawn >= 3 || v.overlay === 'no-frames' ? v : null;
  }, 'the first frames', 15000);
  assert.notEqual(first.overlay, 'no-frames',
    `the server sends no frames: the view says "${await page.locator('#view-message').textContent()}"`);
  assert.equal(first.bad, 0, 'every frame parsed (HXF1 header, JPEG)');
  assert.ok(first.width >= 64 && first.height >= 48, `frame size ${first.width}×${first.height}`);
  const fp0 = await fingerprint();
  await sleep(3000);
  const later = await view();
  const frames = later.drawn - first.drawn;
  // 15 fps asked for; on a loaded 2-core machine at least a third of that, and never backwards.
  assert.ok(frames >= 15, `${frames} new frames drawn in 3 s`);
  assert.ok(later.lastFrame > first.lastFrame, 'frame numbers increase');
  assert.ok(later.lastT > first.lastT, `simulated time moves (${first.lastT} → ${later.lastT})`);
  assert.notEqual(await fingerprint(), fp0, 'the picture changed');
  assert.equal(await page.locator('#view-overlay').isHidden(), true, 'no overlay over live frames');
  assert.match(await page.locator('#view-info').textContent(), /frame \d+ · t [\d.]+ s · \d+×\d+/);
  await page.screenshot({ path: screenshotPath('frames-follow') });
});

test('camera controls: top, orbit by dragging, zoom by wheel, follow', async () => {
  await page.click('#cam-top');
  assert.equal(await page.locator('#cam-top').getAttribute('aria-pressed'), 'true');
  let before = (await view()).drawn;
  await until(async () => (await view()).drawn > before + 5, 'frames from the top camera');
  await page.screenshot({ path: screenshotPath('frames-top') });

  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 - 40, { steps: 8 });
  await page.mouse.up();
  let v = await view();
  assert.equal(v.camera.mode, 'orbit');
  assert.notEqual(v.camera.azimuth_deg, 30, 'dragging turned the camera');
  const distance = v.camera.distance_m;
  await page.mouse.wheel(0, 300);
  await until(async () => (await view()).camera.distance_m > distance, 'the wheel zooms out');
  before = (await view()).drawn;
  await until(async () => (await view()).drawn > before + 5, 'frames from the orbit camera');
  await page.screenshot({ path: screenshotPath('frames-orbit') });

  // Keyboard on the focused view: arrows orbit.
  await page.focus('#view');
  const az = (await view()).camera.azimuth_deg;
  await page.keyboard.press('ArrowRight');
  v = await view();
  assert.notEqual(v.camera.azimuth_deg, az);

  await page.click('#cam-follow');
  assert.equal((await view()).camera.mode, 'follow');
  before = (await view()).drawn;
  await until(async () => (await view()).drawn > before + 5, 'frames after going back to follow');
  assert.deepEqual(problems, [], `no console errors: ${JSON.stringify(problems)}`);
});

test('frames off, then on again', async () => {
  await page.selectOption('#view-fps', '0');
  await sleep(800);
  const off = (await view()).received;
  await sleep(1500);
  assert.ok((await view()).received - off <= 1, 'no frames while off');
  assert.equal(await page.locator('#view-overlay').getAttribute('data-kind'), 'off');
  await page.selectOption('#view-fps', '15');
  await until(async () => (await view()).received > off + 5, 'frames again');
});

/** A page whose session stream passes through `route` (playwright's WebSocket routing): the real
 *  server's telemetry, with frames replaced as an older server would behave. */
async function pageWithoutFrames(refuse) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  await context.routeWebSocket(/\/stream/, (ws) => {
    const upstream = ws.connectToServer();
    ws.onMessage((m) => {
      const msg = typeof m === 'string' ? JSON.parse(m) : null;
      if (msg?.type === 'frames') {
        // A server from before frames: ws_client_message.json had no "frames" type.
        if (refuse) {
          ws.send(JSON.stringify({ type: 'error', id: msg.id, error: { code: 'validation_failed',
            message: '/type: must be one of subscribe, control, gains, controller, gait',
            details: [{ path: '/type', message: 'must be one of subscribe, control, gains, controller, gait' }] } }));
        }
        return;
      }
      upstream.send(m);
    });
    upstream.onMessage((m) => {
      if (typeof m === 'string') ws.send(m);  // binary frames are dropped
    });
  });
  const p = await context.newPage();
  const errors = [];
  p.on('pageerror', (e) => errors.push(e.message));
  p.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  await p.goto(server.url + '/');
  await p.waitForSelector('body[data-ready="true"]');
  return { p, context, errors };
}

test('without frames the view says so plainly and everything else works', async () => {
  for (const refuse of [true, false]) {
    const { p, context, errors } = await pageWithoutFrames(refuse);
    await until(async () => (await p.locator('#view-overlay').getAttribute('data-kind')) === 'no-frames',
      `the no-frames state (${refuse ? 'refused' : 'silent'})`, 15000);
    const text = await p.locator('#view-message').textContent();
    assert.match(text, /No frames from this server yet/);
    if (refuse) assert.match(text, /validation_failed/);
    await until(() => p.evaluate(() => window.hexapodLab.plots().points.angle > 20), 'plots still fed');
    if (refuse) await p.screenshot({ path: screenshotPath('frames-none') });
    assert.deepEqual(errors, []);
    await context.close();
  }
});
