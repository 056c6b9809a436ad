// Small DOM helpers shared by the panels: element creation, and showing an API error right next
// to the control that caused it (an element with role="alert" so screen readers announce it).

export function $(selector, root = document) {
  return root.querySelector(selector);
}

export function $$(selector, root = document) {
  return [...root.querySelectorAll(selector)];
}

/** h('button', {class: 'x', onclick: fn}, 'text', child) — attributes starting with "on" become
 *  listeners (never inline handlers), the rest attributes; children are strings or nodes. */
export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs ?? {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (v === true) el.setAttribute(k, '');
    else el.setAttribute(k, String(v));
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

/** The error slot that belongs to a control: the control itself when it is an error area
 *  (class error-msg), the element its data-error-slot names, or one created right after it. */
function errorSlot(control) {
  if (control.classList.contains('error-msg')) return control;  // an error area of its own
  const id = control.dataset.errorSlot;
  if (id) {
    const el = document.getElementById(id);
    if (el) return el;
  }
  let slot = control.nextElementSibling;
  if (!slot || !slot.classList.contains('error-msg')) {
    slot = h('p', { class: 'error-msg', role: 'alert' });
    control.after(slot);
  }
  return slot;
}

/** Shows err (an ApiError, an Error or a string) next to control; null clears it. The server's
 *  validation problems are listed with their JSON pointers, since they name the bad field. */
export function showError(control, err) {
  const slot = errorSlot(control);
  slot.replaceChildren();
  slot.hidden = !err;
  if (!err) {
    if (slot !== control) control.removeAttribute('aria-invalid');
    return;
  }
  const message = typeof err === 'string' ? err : err.message;
  slot.append(h('span', { class: 'error-code' }, err.code ? `${err.code}: ` : ''), message);
  const problems = err.problems ?? [];
  if (problems.length > 1) {
    slot.append(h('ul', {}, problems.map((p) => h('li', {}, `${p.path || '(body)'}: ${p.message}`))));
  }
  if (slot !== control) control.setAttribute('aria-invalid', 'true');
}

/** Runs an async action for a button: disables it meanwhile and shows any error beside it. */
export async function withButton(button, action, errorTarget = button) {
  showError(errorTarget, null);
  button.disabled = true;
  try {
    return await action();
  } catch (err) {
    showError(errorTarget, err);
    return undefined;
  } finally {
    button.disabled = false;
  }
}

export function fmt(x, digits = 2) {
  return Number.isFinite(x) ? x.toFixed(digits) : '–';
}

/** A brief message in the page's live region (announced, then fades). */
export function toast(message, kind = 'info') {
  const region = document.getElementById('toasts');
  if (!region) return;
  const el = h('div', { class: `toast toast-${kind}` }, message);
  region.append(el);
  while (region.childElementCount > 3) region.firstElementChild.remove();
  setTimeout(() => el.remove(), 5000);
}
