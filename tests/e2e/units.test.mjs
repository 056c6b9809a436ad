// The dashboard's pure modules, in Node (no browser): the job forms' defaults and ranges against
// api/schemas/job_*.json (the only place defaults are written down, docs/jobs.md), the gain
// bounds against gains.json, the frame header of docs/api.md, the ring buffers' bounded memory,
// the CSV reader and the palette reader.

import test from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { SOURCE_DIR } from './harness.mjs';

const js = (name) => import(path.join(SOURCE_DIR, 'static', 'js', name));
const schema = (name) => JSON.parse(readFileSync(path.join(SOURCE_DIR, 'api', 'schemas', name), 'utf8'));

/** A form's properties: its kind's, or its branch's (evolve: rastrigin; evolve_robot: task). */
function properties(form, def) {
  const kind = def.kind ?? form;
  const s = schema(`job_${kind}.json`);
  if (kind !== 'evolve') return s.properties;
  return (form === 'evolve_robot' ? s.definitions.task : s.definitions.rastrigin).properties;
}

function resolveRange(prop, kind) {
  // Properties that $ref job_common.json take their ranges from there.
  if (prop.$ref?.startsWith('job_common.json#/definitions/')) {
    const def = schema('job_common.json').definitions[prop.$ref.split('/').pop()];
    return { ...def, ...prop };
  }
  if (prop.$ref === '#/definitions/seeds' && kind === 'evolve') return { ...schema('job_evolve.json').definitions.seeds, ...prop };
  return prop;
}

test('every job form field exists in its schema with the schema default and range', async () => {
  const { JOB_KINDS } = await js('job-specs.js');
  const kinds = schema('job_spec.json').properties.kind.enum;
  assert.deepEqual([...new Set(Object.entries(JOB_KINDS).map(([k, d]) => d.kind ?? k))].sort(), [...kinds].sort(),
    'a form for every job kind');
  assert.equal(JOB_KINDS.evolve_robot?.kind, 'evolve', 'a form for evolve\'s task branch too');
  for (const [kind, def] of Object.entries(JOB_KINDS)) {
    const props = properties(kind, def);
    for (const f of def.fields) {
      const prop = props[f.name];
      assert.ok(prop, `${kind}.${f.name} is in job_${kind}.json`);
      const p = resolveRange(prop, kind);
      if (f.when?.study === 'trainsize' && f.name === 'clusters') {
        assert.equal(f.default, 16, 'study trainsize: the one cluster count defaults to 16 (its description)');
      } else if (f.when?.study === 'clusters' && f.name === 'clusters') {
        assert.deepEqual(f.default, [8, 12, 16, 20], 'study clusters: the description\'s default');
      } else if (p.default !== undefined) {
        assert.deepEqual(f.default, p.default, `${kind}.${f.name} default`);
      }
      const range = p.items && f.type === 'numbers' ? p.items : p;
      for (const k of ['minimum', 'maximum', 'exclusiveMinimum', 'exclusiveMaximum']) {
        const mine = { minimum: f.min, maximum: f.max, exclusiveMinimum: f.exclusiveMin, exclusiveMaximum: f.exclusiveMax }[k];
        if (range[k] !== undefined && mine !== undefined) assert.equal(mine, range[k], `${kind}.${f.name} ${k}`);
        if (mine !== undefined && f.type !== 'grid' && f.type !== 'seeds') {
          assert.equal(range[k], mine, `${kind}.${f.name} ${k} is the schema's`);
        }
      }
      if (f.options) assert.deepEqual([...f.options].sort(), [...(p.enum ?? [])].sort(), `${kind}.${f.name} options`);
    }
    for (const [name, prop] of Object.entries(props)) {
      if (prop.default === undefined || name === 'kind' || name === 'drive' || name === 'joints' || name === 'gait' || name === 'terrain') continue;
      if (kind === 'simulate' && ['quick_iterations', 'dt_s', 'contact_threshold_n', 'every'].includes(name)) continue;
      assert.ok(def.fields.some((f) => f.name === name), `${kind}: the form offers ${name}`);
    }
  }
});

test('gain bounds are gains.json\'s', async () => {
  const { GAIN_BOUNDS } = await js('tune.js');
  const props = schema('gains.json').properties;
  for (const [k, b] of Object.entries(GAIN_BOUNDS)) {
    assert.equal(b.max, props[k].maximum, `${k} maximum`);
    if (b.min !== undefined) assert.equal(b.min, props[k].minimum, `${k} minimum`);
    if (b.exclusiveMin !== undefined) assert.equal(b.exclusiveMin, props[k].exclusiveMinimum, `${k} exclusiveMinimum`);
  }
});

test('the cubic gain sliders round-trip within their precision', async () => {
  const { toSlider, fromSlider } = await js('tune.js');
  assert.equal(toSlider(0, 1000), 0);
  assert.equal(toSlider(1000, 1000), 1000);
  for (const v of [0.5, 14, 98.3, 600]) {
    const back = fromSlider(toSlider(v, 1000), 1000);
    assert.ok(Math.abs(back - v) / v < 0.03, `${v} → ${back}`);  // one slider step
  }
});

test('a frame header of docs/api.md round-trips and bad frames are refused', async () => {
  const { parseFrame, buildFrame, FRAME_HEADER_BYTES } = await js('frames.js');
  const jpeg = Uint8Array.from([0xff, 0xd8, 1, 2, 3, 0xff, 0xd9]);
  const buf = buildFrame({ frame: 2 ** 40 + 7, t_s: 12.345, width: 640, height: 480 }, jpeg);
  assert.equal(buf.byteLength, FRAME_HEADER_BYTES + jpeg.length);
  const bytes = new Uint8Array(buf);
  assert.deepEqual([...bytes.subarray(0, 4)], [...Buffer.from('HXF1')]);
  assert.equal(new DataView(buf).getUint32(4, true), 32);
  const f = parseFrame(buf);
  assert.equal(f.frame, 2 ** 40 + 7);
  assert.equal(f.t_s, 12.345);
  assert.equal(f.width, 640);
  assert.equal(f.height, 480);
  assert.equal(f.format, 1);
  assert.deepEqual([...f.image], [...jpeg]);
  assert.throws(() => parseFrame(new ArrayBuffer(10)), /shorter than the header/);
  const bad = buf.slice(0);
  new Uint8Array(bad)[0] = 0x58;
  assert.throws(() => parseFrame(bad), /bad magic/);
  const longer = buf.slice(0);
  new DataView(longer).setUint32(4, 1000, true);
  assert.throws(() => parseFrame(longer), /bad header length/);
});

test('ring buffers keep their capacity and order however much is pushed', async () => {
  const { RingColumns, RingCodes } = await js('ring.js');
  const r = new RingColumns(5, 2);
  for (let i = 0; i < 23; i++) r.push([i, -i]);
  assert.equal(r.length, 5);
  const [a, b] = r.toArrays();
  assert.deepEqual([...a], [18, 19, 20, 21, 22]);
  assert.deepEqual([...b], [-18, -19, -20, -21, -22]);
  assert.equal(r.back(0, 0), 22);
  assert.equal(r.back(0, 4), 18);
  assert.ok(Number.isNaN(r.back(0, 5)));
  const before = r.data[0];
  for (let i = 0; i < 1000; i++) r.push([i, i]);
  assert.equal(r.data[0], before, 'no reallocation');
  const c = new RingCodes(3, 1);
  for (let i = 0; i < 7; i++) c.push(i, [i % 3]);
  const seen = [];
  c.forEach((t) => seen.push(t));
  assert.deepEqual(seen, [4, 5, 6]);
});

test('the CSV reader reads the runners\' number tables', async () => {
  const { parseCsv } = await js('csv.js');
  const d = parseCsv('seed,generation,best\n1,1,3.5\n1,2,1e-3\n2,1,\n');
  assert.deepEqual(d.header, ['seed', 'generation', 'best']);
  assert.equal(d.rows, 3);
  assert.deepEqual([...d.columns.best].slice(0, 2), [3.5, 0.001]);
  assert.ok(Number.isNaN(d.columns.best[2]));
});

test('the palette reader understands the renderer\'s palette.json and a flat one', async () => {
  const { controllerColours } = await js('palette.js');
  assert.equal(controllerColours({ pid: '#111111', lcnn: '#222222' }).lcnn, '#222222');
  const renderer = {
    version: 1,
    colours: { blue: { hex: '#3b7dd8' }, orange: { hex: '#f28e2b' } },
    controller: { pid: 'blue', lcnn: 'orange' },
  };
  assert.deepEqual(
    { pid: controllerColours(renderer).pid, lcnn: controllerColours(renderer).lcnn },
    { pid: '#3b7dd8', lcnn: '#f28e2b' });
  const byName = { colours: { pid: { hex: '#3b7dd8' }, lcnn: { hex: '#f28e2b' } }, controller: { pid: 'pid', lcnn: 'lcnn' } };
  assert.equal(controllerColours(byName).lcnn, '#f28e2b');
  // The file the page reads parses and names both colours.
  const file = JSON.parse(readFileSync(path.join(SOURCE_DIR, 'static', 'palette.json'), 'utf8'));
  const colours = controllerColours(file);
  assert.match(colours.pid, /^#[0-9a-f]{6}$/i);
  assert.match(colours.lcnn, /^#[0-9a-f]{6}$/i);
  assert.notEqual(colours.pid, colours.lcnn);
});

test('evolve progress messages: best and generation are read when present', async () => {
  const { parseProgressMessage } = await import(path.join(SOURCE_DIR, 'static', 'js', 'progress-message.js'));
  assert.deepEqual(parseProgressMessage('generation 40/300, best 0.93'), { generation: 40, best: 0.93 });
  assert.deepEqual(parseProgressMessage('3/20 seeds'), { generation: null, best: null });
  assert.deepEqual(parseProgressMessage('generation 7/9, best 1.5e-07'), { generation: 7, best: 1.5e-7 });
});
