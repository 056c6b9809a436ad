// A tiny publish/subscribe hub between panels: the session stream publishes telemetry, events
// and the current session; panels subscribe to what they show. Keeps panels from importing each
// other.

const topics = new Map();

export function on(topic, fn) {
  if (!topics.has(topic)) topics.set(topic, new Set());
  topics.get(topic).add(fn);
  return () => topics.get(topic).delete(fn);
}

export function emit(topic, payload) {
  const fns = topics.get(topic);
  if (!fns) return;
  for (const fn of fns) {
    try {
      fn(payload);
    } catch (err) {
      // One broken panel must not stop the others from getting telemetry.
      console.error(`handler for ${topic} failed`, err);
    }
  }
}
