// The current session's WebSocket: telemetry, events and frames in; subscribe and frames
// commands out. Everything it receives is published on the bus for the panels.

import { StreamClient, WsState } from './ws-client.js';
import { emit } from './bus.js';
import { state } from './state.js';
import { api } from './api.js';

let client = null;
let telemetryHz = 50;
const pending = new Map();  // command id → what it was, to route its error

export function currentHz() {
  return telemetryHz;
}

/** Opens the stream of session `id` (closing any other). */
export function openStream(id) {
  closeStream();
  if (!id) return;
  client = new StreamClient(`/api/sessions/${encodeURIComponent(id)}/stream`, {
    params: { telemetry_hz: telemetryHz },
    // 1001 is both "the session was deleted" and "the server is stopping": reconnect unless the
    // session is really gone. (The list, not GET /api/sessions/ID: a 404 would be logged as an
    // error by the browser.) While the server is down the check throws and retries go on.
    finalCodes: [1000, 1008],
    canReconnect: async () => (await api.listSessions()).some((s) => s.id === id),
    onState: (s, detail) => emit('connection', { state: s, ...detail }),
    onJson: (msg) => route(msg),
    onBinary: (buf) => emit('frame', buf),
  }).start();
}

export function closeStream() {
  if (client) client.stop();
  client = null;
  pending.clear();
  emit('connection', { state: WsState.CLOSED, idle: true });
}

/** Sends a command on the stream; `purpose` names it for the error routing. */
export function sendCommand(message, purpose = message.type) {
  if (!client) return null;
  const id = client.send(message);
  if (id !== null) {
    pending.set(id, purpose);
    // The server answers each command once; cap the table anyway so a silent server cannot
    // grow it.
    if (pending.size > 256) pending.delete(pending.keys().next().value);
  }
  return id;
}

export function setTelemetryHz(hz) {
  telemetryHz = hz;
  if (client) {
    client.params.telemetry_hz = hz;  // a reconnect asks for the new rate too
    if (client.isOpen) emit('connection', { state: client.state });  // the badge shows the rate
  }
  sendCommand({ type: 'subscribe', telemetry_hz: hz });
}

/** Sends the view's frames command ({type: 'frames', ...}); the view sends it again after
 *  every (re)connection, since the server's frame settings are per connection. */
export function requestFrames(command) {
  if (command) sendCommand(command, 'frames');
}

function route(msg) {
  switch (msg.type) {
    case 'hello':
      state.robot = msg.robot;
      state.session = msg.session;
      emit('hello', msg);
      emit('session', msg.session);
      break;
    case 'telemetry':
      state.telemetry = msg;
      emit('telemetry', msg);
      break;
    case 'event':
      emit('event', msg);
      break;
    case 'ack': {
      const purpose = pending.get(msg.id);
      pending.delete(msg.id);
      state.session = msg.session;
      emit('session', msg.session);
      emit('ack', { purpose, msg });
      break;
    }
    case 'error': {
      const purpose = pending.get(msg.id) ?? 'stream';
      pending.delete(msg.id);
      emit('ws-error', { purpose, error: msg.error });
      break;
    }
    default:
      break;  // a newer server's message type: ignore, as the protocol asks
  }
}
