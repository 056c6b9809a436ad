// The dashboard's one WebSocket client. Every stream the page opens (a session's telemetry and
// frames, a job's progress) goes through this class, so reconnection, the access token and the
// visible connection state behave the same everywhere.
//
// Why a class of its own: browsers give a bare WebSocket that dies on the first network hiccup or
// server restart. This one reconnects with capped exponential backoff (plus jitter, so a
// classroom of tabs does not hammer a restarted server in lock-step) and reports its state to
// listeners, which the header's connection badge shows.

import { currentToken } from './auth.js';

/** Connection states, in the words the badge shows. */
export const WsState = Object.freeze({
  CONNECTING: 'connecting',
  OPEN: 'connected',
  RECONNECTING: 'reconnecting',
  CLOSED: 'closed',
});

/** ws(s)://host/path with ?access_token= when the page holds a token (browsers cannot send an
 *  Authorization header on a WebSocket upgrade; the server accepts the query parameter). */
export function wsUrl(path, params = {}) {
  const url = new URL(path, window.location.href);
  url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
  for (const [k, v] of Object.entries(params)) url.searchParams.set(k, String(v));
  const token = currentToken();
  if (token) url.searchParams.set('access_token', token);
  return url.toString();
}

export class StreamClient {
  /**
   * @param {string} path  e.g. /api/sessions/ID/stream
   * @param {object} options
   *   params: query parameters; reconnect: reconnect after an unexpected close (default true);
   *   finalCodes: close codes after which reconnecting is pointless (default 1000, 1001, 1008);
   *   canReconnect(code): async, asked before each reconnect (e.g. "does the session still
   *     exist?": 1001 means both "deleted" and "the server is restarting");
   *   onJson(msg), onBinary(ArrayBuffer), onState(state, detail), onOpen()
   */
  constructor(path, options = {}) {
    this.path = path;
    this.params = options.params ?? {};
    this.reconnect = options.reconnect ?? true;
    this.finalCodes = new Set(options.finalCodes ?? [1000, 1001, 1008]);
    this.onJson = options.onJson ?? (() => {});
    this.onBinary = options.onBinary ?? (() => {});
    this.onState = options.onState ?? (() => {});
    this.onOpen = options.onOpen ?? (() => {});
    this.canReconnect = options.canReconnect ?? (async () => true);
    this.state = WsState.CLOSED;
    this.attempt = 0;
    this.socket = null;
    this.timer = null;
    this.stopped = false;
    this.nextId = 1;
  }

  start() {
    this.stopped = false;
    this.#connect();
    return this;
  }

  /** Closes for good (no reconnect). */
  stop() {
    this.stopped = true;
    clearTimeout(this.timer);
    if (this.socket) {
      this.socket.onclose = null;
      this.socket.close(1000);
      this.socket = null;
    }
    this.#setState(WsState.CLOSED, {});
  }

  get isOpen() {
    return this.socket?.readyState === WebSocket.OPEN;
  }

  /** Sends a JSON command; returns its correlation id (echoed in the server's ack or error), or
   *  null when the socket is not open (the caller decides whether that matters). */
  send(message) {
    if (!this.isOpen) return null;
    const id = this.nextId++;
    this.socket.send(JSON.stringify({ ...message, id }));
    return id;
  }

  #setState(state, detail) {
    this.state = state;
    this.onState(state, detail);
  }

  #connect() {
    clearTimeout(this.timer);
    this.#setState(this.attempt === 0 ? WsState.CONNECTING : WsState.RECONNECTING,
                   { attempt: this.attempt });
    let socket;
    try {
      socket = new WebSocket(wsUrl(this.path, this.params));
    } catch (err) {
      this.#scheduleReconnect({ reason: String(err) });
      return;
    }
    socket.binaryType = 'arraybuffer';
    this.socket = socket;
    socket.onopen = () => {
      this.attempt = 0;
      this.#setState(WsState.OPEN, {});
      this.onOpen();
    };
    socket.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        let msg;
        try {
          msg = JSON.parse(ev.data);
        } catch {
          return;  // the protocol promises JSON text; ignore anything else rather than crash
        }
        this.onJson(msg);
      } else {
        this.onBinary(ev.data);
      }
    };
    socket.onclose = async (ev) => {
      this.socket = null;
      if (this.stopped) return;
      const closed = () => this.#setState(WsState.CLOSED, { code: ev.code, reason: ev.reason });
      if (!this.reconnect || this.finalCodes.has(ev.code)) {
        closed();
        return;
      }
      let again = true;
      try {
        again = await this.canReconnect(ev.code);
      } catch {
        again = true;  // cannot tell (server down): keep trying
      }
      if (this.stopped) return;
      if (again) this.#scheduleReconnect({ code: ev.code, reason: ev.reason });
      else closed();
    };
    // onerror is always followed by onclose, which does the work; a handler keeps the console
    // free of "uncaught" noise.
    socket.onerror = () => {};
  }

  #scheduleReconnect(detail) {
    this.attempt += 1;
    const base = Math.min(10000, 500 * 2 ** Math.min(this.attempt - 1, 5));
    const delay = base / 2 + Math.random() * base / 2;
    this.#setState(WsState.RECONNECTING, { ...detail, attempt: this.attempt, delayMs: delay });
    this.timer = setTimeout(() => this.#connect(), delay);
  }
}
