// Jobs from the dashboard: a small evolve job (Rastrigin) submitted from the form runs to
// completion with its progress shown and its curves drawn; so does a small robot evolution, whose
// model goes on a session's joint; a refused spec is explained at the
// field; a record → train pipeline offers "use this model", which puts the trained LCNN on a
// session's joint.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { Server, launchBrowser, openDashboard, screenshotPath, until } from './harness.mjs';

let server;
let browser;
let page;
let problems;

before(async () => {
  server = await new Server().start();
  browser = await launchBrowser();
  ({ page, problems } = await openDashboard(browser, server));
  await page.click('#tab-jobs');
});

after(async () => {
  await browser?.close();
  assert.equal(await server?.close(), 0, 'the server stopped cleanly');
});

async function waitJob(kind, timeoutMs = 120000) {
  return until(async () => {
    const jobs = (await server.api('GET', '/api/jobs')).jobs.filter((j) => j.kind === kind);
    const j = jobs[0];
    return j && ['succeeded', 'failed', 'cancelled'].includes(j.state) ? j : null;
  }, `a finished ${kind} job`, timeoutMs, 250);
}

/** "Use this model" in the result view: the job's model goes on the session's leg1.hip1 (the
 *  joint the model was made for, which the box proposes). */
async function useModel(session, modelId) {
  const box = page.locator('.use-model');
  await until(async () => (await box.locator('select[aria-label="Session"] option').count()) > 0, 'sessions offered');
  await box.locator('select[aria-label="Session"]').selectOption(session.id);
  assert.equal(await box.locator('input[aria-label="Joints"]').inputValue(), 'leg1.hip1');
  await box.locator('button').click();
  await until(async () => {
    const joints = (await server.api('GET', `/api/sessions/${session.id}/joints`)).joints;
    return joints[3].controller.kind === 'lcnn' && joints[3].controller.model_id === modelId;
  }, `leg1.hip1 runs model ${modelId}`);
}

test('a small evolve job launched from the form runs to completion with its curve drawn', async () => {
  await page.selectOption('#job-kind', 'evolve');
  await page.selectOption('#jf-optimizer', 'cmaes');
  await page.fill('#jf-generations', '80');
  await page.fill('input[name="seeds.first"]', '1');
  await page.fill('input[name="seeds.last"]', '4');
  await page.click('#job-submit');
  // The job appears in the list with a progress bar at once.
  const row = page.locator('#job-rows tr[data-job]').first();
  await until(async () => (await row.count()) > 0, 'the job in the list');
  assert.equal(await row.locator('progress').count(), 1);
  const job = await waitJob('evolve');
  assert.equal(job.state, 'succeeded', `job ${job.id}: ${job.error}`);
  assert.equal(job.spec.generations, 80);
  assert.deepEqual(job.spec.seeds, { first: 1, last: 4 });
  assert.equal(job.spec.optimizer, 'cmaes');
  await until(async () => (await row.getAttribute('data-state')) === 'succeeded', 'the row says succeeded');
  assert.equal(await row.locator('progress').getAttribute('value'), '100');
  // The result view: the evolution curves from evolve.csv, one line per seed and the median.
  const result = await until(async () => {
    const r = await page.evaluate(() => window.hexapodLab.result());
    return r.job === job.id && r.plots.length ? r : null;
  }, 'the evolution curves');
  const curve = result.plots[0];
  assert.match(curve.title, /per generation/);
  assert.equal(curve.series, 5, 'four seeds and the median');
  assert.ok(curve.points >= 2, `${curve.points} generations drawn`);
  const uplot = page.locator('.result-view .uplot canvas');
  assert.ok((await uplot.count()) > 0, 'the curve is on a canvas');
  // Every artifact can be downloaded.
  for (const name of job.artifacts.map((a) => a.name)) {
    const link = page.locator(`.artifacts a[data-artifact="${name}"]`);
    assert.equal(await link.count(), 1, `download link for ${name}`);
    const res = await server.api('GET', await link.getAttribute('href'), undefined, { raw: true });
    assert.equal(res.status, 200, name);
  }
  await page.evaluate(() => document.getElementById('toasts').replaceChildren());
  await page.screenshot({ path: screenshotPath('jobs-evolve'), fullPage: true });
  assert.deepEqual(problems, [], `no console errors: ${JSON.stringify(problems)}`);
});

test('a robot evolution from its form: fitness curves and its model for a session joint', async () => {
  const session = await server.api('POST', '/api/sessions', { name: 'for the evolved model' });
  await page.selectOption('#job-kind', 'evolve_robot');
  await page.selectOption('#jf-task', 'stand');
  await page.fill('#jf-joints', 'leg1.hip1');
  await page.selectOption('#jf-optimizer', 'de');
  assert.ok(await page.locator('[data-field="population"]').isVisible(), 'DE shows its population');
  assert.ok(await page.locator('[data-field="crossover"]').isHidden(), 'the study GA\'s crossover is hidden');
  await page.fill('#jf-population', '6');
  await page.fill('#jf-generations', '5');
  await page.fill('#jf-seconds', '0.5');
  await page.uncheck('#jf-stop_at_target');
  await page.click('#job-submit');
  const job = await until(async () => {
    const j = (await server.api('GET', '/api/jobs')).jobs.find((x) => x.kind === 'evolve' && x.spec.task);
    return j && ['succeeded', 'failed', 'cancelled'].includes(j.state) ? j : null;
  }, 'the finished robot evolution', 120000, 250);
  assert.equal(job.state, 'succeeded', `job ${job.id}: ${job.error}`);
  assert.equal(job.spec.task, 'stand');
  assert.equal(job.spec.joints, 'leg1.hip1');
  assert.equal(job.spec.population, 6);
  assert.ok(job.spec.target === undefined || job.spec.target === null, 'an empty target is not sent');
  assert.deepEqual(job.spec.init, []);
  assert.equal(job.models.length, 1, 'one evolved model');
  await page.click(`#job-rows tr[data-job="${job.id}"] button.link`);
  const result = await until(async () => {
    const r = await page.evaluate(() => window.hexapodLab.result());
    return r.job === job.id && r.plots.length >= 2 ? r : null;
  }, 'the fitness curves');
  const fitness = result.plots.find((p) => /Fitness per generation/.test(p.title));
  assert.ok(fitness, JSON.stringify(result.plots));
  assert.equal(fitness.series, 2, 'best so far and the generation mean');
  assert.equal(fitness.points, 5, 'one point per generation');
  assert.ok(result.plots.some((p) => /per joint/.test(p.title)), 'the per-joint fitness');
  await useModel(session, job.models[0]);
  await page.locator('#panel-jobs').screenshot({ path: screenshotPath('jobs-evolve-robot') });
  assert.deepEqual(problems, [], `no console errors: ${JSON.stringify(problems)}`);
});

test('a refused job spec is explained at its field', async () => {
  await page.selectOption('#job-kind', 'sweep');
  await page.fill('input[name="kp.step"]', '0');   // job_common grid_axis: step > 0
  await page.click('#job-submit');
  const slot = page.locator('[data-field="kp"] .error-msg');
  await until(async () => (await slot.isVisible()) && (await slot.textContent()).length > 0, 'the error at the Kp grid');
  problems.splice(0, problems.length, ...problems.filter((p) => !/status of 400/.test(p)));
  await page.click('#job-defaults');
});

test('record, train from the recording, then "use this model" on a session joint', async () => {
  const session = await server.api('POST', '/api/sessions', { name: 'for the model' });
  await page.selectOption('#job-kind', 'record');
  await page.fill('#jf-seconds', '3');
  await page.click('#job-submit');
  const record = await waitJob('record');
  assert.equal(record.state, 'succeeded', record.error);
  await page.click(`#job-rows tr[data-job="${record.id}"] button.link`);
  await page.click('text=Train an LCNN on this recording');
  assert.equal(await page.locator('#job-kind').inputValue(), 'train');
  assert.equal(await page.locator('#jf-data').inputValue(), `job:${record.id}/record.csv`);
  await page.fill('#jf-epochs', '200');
  await page.fill('#jf-clusters', '4');
  await page.click('#job-submit');
  const train = await waitJob('train');
  assert.equal(train.state, 'succeeded', train.error);
  assert.equal(train.models.length, 1);
  // The training curve is drawn and the model can be put on the session's joint.
  await until(async () => {
    const r = await page.evaluate(() => window.hexapodLab.result());
    return r.job === train.id && r.plots.some((p) => /training curve/.test(p.title) && p.points > 10);
  }, 'the training curve');
  // The predicted-vs-PID scatter: one point per test row (the predictions artifact).
  // (drawn after the curve, once its CSV has arrived)
  const scatter = await until(async () => (await page.evaluate(() => window.hexapodLab.result()))
    .plots.find((p) => /predicted against PID/.test(p.title)), 'the predicted-vs-PID scatter');
  const testRows = (await server.api('GET', `/api/jobs/${train.id}/result`)).joints['leg1.hip1'].test_rows;
  assert.equal(scatter.points, testRows);
  await useModel(session, train.models[0]);
  await page.locator('#panel-jobs').screenshot({ path: screenshotPath('jobs-train') });
  assert.deepEqual(problems, [], `no console errors: ${JSON.stringify(problems)}`);
});
