// Reads the numbers a job's progress message may carry. The API documents messages such as
// "generation 40/300, best 0.93" (ws_job_message.json's example); an evolve job's best value is
// read from there to draw its fitness curve live.

/** "generation 40/300, best 0.93" → {generation: 40, best: 0.93}; absent parts are null. */
export function parseProgressMessage(message) {
  const best = /best\s*[=:]?\s*([-+]?\d*\.?\d+(?:[eE][-+]?\d+)?)/.exec(message ?? '');
  const gen = /generation\s+(\d+)/.exec(message ?? '');
  return { generation: gen ? Number(gen[1]) : null, best: best ? Number(best[1]) : null };
}
