// The job forms: for each kind, its fields with the defaults and ranges of api/schemas/job_*.json
// (the schemas' `default`s are the CLI's; the browser cannot read api/schemas, so they are
// repeated here and tests/e2e/schema_defaults.test.mjs checks every one against the schema).
//
// Field types: number, integer, select, bool, grid (start/stop/step or one number), seeds
// ({first, last}), numbers (a comma list), ref (a job artifact or model reference), refs (a comma
// list of them), text. `optional` numbers may be left empty (the schema's default applies).
// `when` shows a field only for some values of another field (one value or a list). `kind` names
// the job kind when the form is one branch of it (evolve_robot: an evolve job with a task).

export const JOB_KINDS = {
  sweep: {
    label: 'Gain sweep',
    help: 'The study\'s (Kp, Ki) sweep on one lifted limb: one step response per pair, drawn as a heat map. The default grid is 102 × 102 pairs (minutes); a coarser step is quicker.',
    fields: [
      { name: 'kp', label: 'Kp grid (N·m/rad)', type: 'grid', default: { start: 0.1, stop: 10.2, step: 0.1 }, min: 0 },
      { name: 'ki', label: 'Ki grid (N·m/(rad·s))', type: 'grid', default: { start: 0.1, stop: 10.2, step: 0.1 }, min: 0 },
      { name: 'kd', label: 'Kd (N·m·s/rad)', type: 'number', default: 0.1, min: 0 },
      { name: 'seconds', label: 'Seconds per pair', type: 'number', default: 6, exclusiveMin: 0, max: 3600 },
      { name: 'target_deg', label: 'Target (°)', type: 'number', default: 45, min: -170, max: 170 },
      { name: 'picture', label: 'Draw the heat map', type: 'bool', default: true },
    ],
  },
  step_response: {
    label: 'Step response',
    help: 'One PID step response on the lifted limb, with its P, I and D terms.',
    fields: [
      { name: 'kp', label: 'Kp', type: 'number', default: 6, min: 0 },
      { name: 'ki', label: 'Ki', type: 'number', default: 9, min: 0 },
      { name: 'kd', label: 'Kd', type: 'number', default: 0.1, min: 0 },
      { name: 'seconds', label: 'Seconds', type: 'number', default: 6, exclusiveMin: 0, max: 3600 },
      { name: 'target_deg', label: 'Target (°)', type: 'number', default: 45, min: -170, max: 170 },
      { name: 'tolerance_deg', label: 'Tolerance (°)', type: 'number', default: 2, exclusiveMin: 0, exclusiveMax: 90 },
      { name: 'gravity', label: 'Gravity', type: 'bool', default: true },
      { name: 'csv', label: 'Write the CSV (needed for the plots)', type: 'bool', default: true },
      { name: 'picture', label: 'Draw the picture', type: 'bool', default: true },
    ],
  },
  terrain_suite: {
    label: 'Terrain suite',
    help: 'Seeded walks over terrain of rising height: pass rate and speed per height.',
    fields: [
      { name: 'heights_m', label: 'Heights (m, comma-separated)', type: 'numbers', default: [0, 0.01, 0.02, 0.03, 0.05], min: 0, max: 1 },
      { name: 'seeds', label: 'Seeds per height', type: 'integer', default: 10, min: 1, max: 100000 },
      { name: 'first_seed', label: 'First seed', type: 'integer', default: 1, min: 0, max: 4294967295 },
      { name: 'seconds', label: 'Seconds per walk', type: 'number', default: 30, min: 0.005, max: 3600 },
      { name: 'terrain', label: 'Terrain', type: 'select', default: 'boxes', options: ['boxes', 'heightfield'] },
      { name: 'density_per_m2', label: 'Boxes per m²', type: 'number', default: 2, exclusiveMin: 0, max: 50, when: { terrain: 'boxes' } },
      { name: 'box_size_m', label: 'Box size (m)', type: 'number', default: 0.2, min: 0.02, max: 2, when: { terrain: 'boxes' } },
      { name: 'cell_m', label: 'Cell (m)', type: 'number', default: 0.25, min: 0.1, max: 10, when: { terrain: 'heightfield' } },
      { name: 'preset', label: 'Preset', type: 'select', default: 'default', options: ['default', 'study'] },
      { name: 'picture', label: 'Draw the picture', type: 'bool', default: true },
    ],
  },
  record: {
    label: 'Record training data',
    help: 'A PID walk (or stand, or stand-up from lying) recorded as LCNN training data (every joint\'s inputs and torque): the input of train and study jobs.',
    fields: [
      { name: 'seconds', label: 'Seconds', type: 'number', default: 20, min: 0.005, max: 3600 },
      { name: 'seed', label: 'Seed', type: 'integer', default: 1, min: 0, max: 4294967295 },
      { name: 'preset', label: 'Preset', type: 'select', default: 'default', options: ['default', 'study'] },
      { name: 'start', label: 'Start pose', type: 'select', default: 'stand', options: ['stand', 'lying'] },
      { name: 'walk', label: 'Walk', type: 'bool', default: true },
    ],
  },
  train: {
    label: 'Train an LCNN',
    help: 'Fits an LCNN to recorded PID torques: the training curve, a predicted-vs-PID scatter, and a model for the library.',
    fields: [
      { name: 'data', label: 'Recording', type: 'ref', default: null, required: true, list: true },
      { name: 'joint', label: 'Joints (leg1.hip1, leg1, hip1, all)', type: 'text', default: 'leg1.hip1', required: true, pattern: '^(all|hip1|hip2|knee|leg[0-5]|leg[0-5]\\.(hip1|hip2|knee|\\*))$' },
      { name: 'clusters', label: 'Clusters', type: 'integer', default: 16, min: 1, max: 1024 },
      { name: 'epochs', label: 'Epochs', type: 'integer', default: 5000, min: 0, max: 10000000 },
      { name: 'inputs', label: 'Inputs', type: 'select', default: 6, options: [6, 9] },
      { name: 'seed', label: 'Seed', type: 'integer', default: 1, min: 0 },
      { name: 'test_fraction', label: 'Test fraction', type: 'number', default: 0.2, min: 0, exclusiveMax: 1 },
      { name: 'learning_rate', label: 'Learning rate', type: 'number', default: 0.005, exclusiveMin: 0 },
      { name: 'picture', label: 'Draw the picture', type: 'bool', default: true },
    ],
  },
  study: {
    label: 'LCNN study',
    help: 'LCNN error against the cluster count or the training-set size, over seeds.',
    fields: [
      { name: 'study', label: 'Study', type: 'select', default: 'clusters', options: ['clusters', 'trainsize'], required: true },
      { name: 'data', label: 'Recording', type: 'ref', default: null, required: true },
      { name: 'joint', label: 'Joint', type: 'text', default: 'leg1.hip1', pattern: '^leg[0-5]\\.(hip1|hip2|knee)$' },
      { name: 'seeds', label: 'Seeds per setting', type: 'integer', default: 10, min: 1, max: 10000 },
      { name: 'epochs', label: 'Epochs', type: 'integer', default: 1000, min: 0, max: 10000000 },
      { name: 'inputs', label: 'Inputs', type: 'select', default: 6, options: [6, 9] },
      { name: 'test_fraction', label: 'Test fraction', type: 'number', default: 0.2, min: 0, exclusiveMax: 1 },
      { name: 'clusters', label: 'Cluster counts (comma-separated)', type: 'numbers', integer: true, default: [8, 12, 16, 20], min: 1, max: 1024, when: { study: 'clusters' } },
      { name: 'train_rows', label: 'Training rows', type: 'integer', default: 1000, min: 1, when: { study: 'clusters' } },
      { name: 'clusters', label: 'Clusters', type: 'integer', default: 16, min: 1, max: 1024, when: { study: 'trainsize' }, id: 'clusters_one' },
      { name: 'sizes', label: 'Training sizes (rows, comma-separated)', type: 'numbers', integer: true, default: [1000, 2000, 3000], min: 1, when: { study: 'trainsize' } },
    ],
  },
  evolve: {
    label: 'Evolve (Rastrigin)',
    help: 'Optimisers (the study\'s GA, CMA-ES, differential evolution) on Rastrigin\'s function, one run per seed, with their best value per generation.',
    fixed: { problem: 'rastrigin' },
    fields: [
      { name: 'optimizer', label: 'Optimiser', type: 'select', default: 'study-ga', options: ['study-ga', 'cmaes', 'de'] },
      { name: 'dims', label: 'Dimensions', type: 'integer', default: 2, min: 1, max: 1000 },
      { name: 'a', label: 'A', type: 'number', default: 2, exclusiveMin: 0 },
      { name: 'generations', label: 'Generations', type: 'integer', default: 3000, min: 1, max: 10000000 },
      { name: 'seeds', label: 'Seeds', type: 'seeds', default: { first: 1, last: 20 } },
      { name: 'max_evaluations', label: 'Evaluation cap (0: none)', type: 'integer', default: 0, min: 0 },
      { name: 'rotation_seed', label: 'Rotation seed (0: not rotated)', type: 'integer', default: 0, min: 0 },
      { name: 'picture', label: 'Draw the picture', type: 'bool', default: true },
    ],
  },
  // The evolve kind's other branch (job_evolve.json definitions/task): the robot's own LCNNs.
  evolve_robot: {
    kind: 'evolve',
    label: 'Evolve LCNN controllers (stand / walk)',
    help: 'Evolves the robot\'s LCNN joint controllers in full-robot simulations: every candidate is one robot, simulated for the seconds below (0: 5 standing, 20 walking). The models it finds are in the library afterwards ("use this model"). Minutes to hours: try 10 generations first.',
    fields: [
      { name: 'task', label: 'Task', type: 'select', default: 'stand', options: ['stand', 'walk'], required: true },
      { name: 'controller', label: 'Controller', type: 'select', default: 'lcnn', options: ['lcnn'] },
      { name: 'joints', label: 'Joints (all, leg1, hip1, leg1.hip1)', type: 'text', default: 'all', pattern: '^(all|hip1|hip2|knee|leg[0-5]|leg[0-5]\\.(hip1|hip2|knee|\\*))$' },
      { name: 'optimizer', label: 'Optimiser', type: 'select', default: 'study-ga', options: ['study-ga', 'cmaes', 'de'] },
      { name: 'generations', label: 'Generations', type: 'integer', default: 3000, min: 1, max: 10000000 },
      { name: 'seconds', label: 'Seconds per robot (0: the task\'s)', type: 'number', default: 0, min: 0, max: 3600 },
      { name: 'seed', label: 'Seed', type: 'integer', default: 1, min: 0 },
      { name: 'init', label: 'Starting models (model:ID, comma-separated; empty: random)', type: 'refs', default: [] },
      { name: 'target', label: 'Target (empty: 0.9 standing, 0.5 of the PID walk)', type: 'number', default: null, optional: true, min: 0, max: 1000000 },
      { name: 'walk_fitness', label: 'Walking fitness', type: 'select', default: 'distance', options: ['distance', 'upright'], when: { task: 'walk' } },
      { name: 'stop_at_target', label: 'Stop at the target', type: 'bool', default: true },
      { name: 'crossover', label: 'Crossover', type: 'select', default: 'blend', options: ['blend', 'mean', 'column', 'row', 'any'], when: { optimizer: 'study-ga' } },
      { name: 'population', label: 'Population (0: the optimiser\'s)', type: 'integer', default: 0, min: 0, max: 100000, when: { optimizer: ['cmaes', 'de'] } },
      { name: 'init_spread', label: 'Start spread', type: 'number', default: 0.5, min: 0, max: 1000000 },
      { name: 'checkpoint_every', label: 'Checkpoint every (generations)', type: 'integer', default: 25, min: 0, max: 10000000 },
      { name: 'picture', label: 'Draw the picture', type: 'bool', default: true },
    ],
  },
  simulate: {
    label: 'Simulate a walk',
    help: 'One walk (or stand) with its gait metrics and per-step CSV.',
    fields: [
      { name: 'seconds', label: 'Seconds', type: 'number', default: 40, min: 0.005, max: 3600 },
      { name: 'preset', label: 'Preset', type: 'select', default: 'default', options: ['default', 'study'] },
      { name: 'seed', label: 'Seed', type: 'integer', default: 1, min: 0, max: 4294967295 },
      { name: 'solver', label: 'Solver', type: 'select', default: 'step', options: ['step', 'quick'] },
      { name: 'start', label: 'Start pose', type: 'select', default: 'stand', options: ['stand', 'lying'] },
      { name: 'walk', label: 'Walk', type: 'bool', default: true },
      { name: 'csv', label: 'Record the CSV', type: 'bool', default: true },
    ],
  },
};

/** A field's range as a sentence part, e.g. "0 … 1000" or "> 0". */
export function rangeText(f) {
  const lo = f.min !== undefined ? `${f.min}` : f.exclusiveMin !== undefined ? `> ${f.exclusiveMin}` : null;
  const hi = f.max !== undefined ? `${f.max}` : f.exclusiveMax !== undefined ? `< ${f.exclusiveMax}` : null;
  if (lo !== null && hi !== null) return f.exclusiveMin !== undefined || f.exclusiveMax !== undefined ? `${lo}, ${hi}` : `${lo} … ${hi}`;
  if (lo !== null) return f.min !== undefined ? `≥ ${lo}` : lo;
  if (hi !== null) return f.max !== undefined ? `≤ ${hi}` : hi;
  return '';
}

/** Is field f shown for the current values? */
export function fieldActive(f, values) {
  if (!f.when) return true;
  return Object.entries(f.when).every(([k, v]) => (Array.isArray(v) ? v.includes(values[k]) : values[k] === v));
}
