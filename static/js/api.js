// REST client: one function per call the dashboard makes, all through request(), which turns
// the server's {"error": {code, message, details}} into an ApiError that views show next to the
// control that caused it.

import { authHeaders } from './auth.js';

export class ApiError extends Error {
  constructor(status, body) {
    const e = body?.error ?? {};
    super(e.message || `HTTP ${status}`);
    this.status = status;
    this.code = e.code || (status === 0 ? 'network' : 'http_' + status);
    this.details = e.details ?? null;
  }

  /** The problems of a validation error as [{path, message}] (empty otherwise). */
  get problems() {
    return Array.isArray(this.details) ? this.details : [];
  }
}

/** Listeners told about every 401, so the sign-in prompt can appear wherever it happened. */
const unauthorizedListeners = new Set();
export function onUnauthorized(fn) {
  unauthorizedListeners.add(fn);
}

export async function request(method, path, body, { raw = false, contentType } = {}) {
  const headers = { ...authHeaders() };
  let payload;
  if (body !== undefined) {
    headers['Content-Type'] = contentType ?? 'application/json';
    payload = typeof body === 'string' ? body : JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, { method, headers, body: payload });
  } catch (err) {
    throw new ApiError(0, { error: { code: 'network', message: `cannot reach the server (${err.message})` } });
  }
  if (res.status === 401) unauthorizedListeners.forEach((fn) => fn());
  if (!res.ok) {
    let doc = null;
    try {
      doc = await res.json();
    } catch {
      /* not JSON: keep the status */
    }
    throw new ApiError(res.status, doc);
  }
  if (raw) return res;
  if (res.status === 204) return null;
  return res.json();
}

const enc = encodeURIComponent;

export const api = {
  me: () => request('GET', '/api/me'),
  version: () => request('GET', '/api/version'),

  listSessions: () => request('GET', '/api/sessions').then((d) => d.sessions),
  createSession: (config) => request('POST', '/api/sessions', config),
  getSession: (id) => request('GET', `/api/sessions/${enc(id)}`),
  deleteSession: (id) => request('DELETE', `/api/sessions/${enc(id)}`),
  control: (id, body) => request('POST', `/api/sessions/${enc(id)}/control`, body),
  joints: (id) => request('GET', `/api/sessions/${enc(id)}/joints`).then((d) => d.joints),
  setGains: (id, selector, gains) =>
    request('PUT', `/api/sessions/${enc(id)}/joints/${enc(selector)}/gains`, gains),
  setController: (id, selector, controller) =>
    request('PUT', `/api/sessions/${enc(id)}/joints/${enc(selector)}/controller`, controller),
  gait: (id) => request('GET', `/api/sessions/${enc(id)}/gait`),
  setGait: (id, gait) => request('PUT', `/api/sessions/${enc(id)}/gait`, gait),

  listJobs: () => request('GET', '/api/jobs').then((d) => d.jobs),
  createJob: (spec) => request('POST', '/api/jobs', spec),
  getJob: (id) => request('GET', `/api/jobs/${enc(id)}`),
  cancelJob: (id) => request('POST', `/api/jobs/${enc(id)}/cancel`),
  jobResult: (id) => request('GET', `/api/jobs/${enc(id)}/result`),
  artifactUrl: (id, name) => `/api/jobs/${enc(id)}/artifacts/${enc(name)}`,
  artifactText: (id, name) =>
    request('GET', `/api/jobs/${enc(id)}/artifacts/${enc(name)}`, undefined, { raw: true })
      .then((r) => r.text()),
  artifactBlob: (id, name) =>
    request('GET', `/api/jobs/${enc(id)}/artifacts/${enc(name)}`, undefined, { raw: true })
      .then((r) => r.blob()),

  listModels: () => request('GET', '/api/models').then((d) => d.models),
  uploadModel: (text, name) =>
    request('POST', '/api/models' + (name ? `?name=${enc(name)}` : ''), text),
  deleteModel: (id) => request('DELETE', `/api/models/${enc(id)}`),
};
