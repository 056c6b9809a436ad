// The classroom token. A server started with --tokens answers 401 to every API call without
// one; the page then asks for a token and keeps it in sessionStorage: it survives a reload but
// not closing the tab, which is what a shared classroom computer wants.

const KEY = 'hexapod.token';

export function currentToken() {
  try {
    return sessionStorage.getItem(KEY) || '';
  } catch {
    return '';  // storage disabled (privacy mode): the page still works without tokens
  }
}

export function setToken(token) {
  try {
    if (token) sessionStorage.setItem(KEY, token);
    else sessionStorage.removeItem(KEY);
  } catch {
    /* see currentToken */
  }
}

/** Headers for fetch(): the bearer token when there is one. */
export function authHeaders() {
  const token = currentToken();
  return token ? { Authorization: `Bearer ${token}` } : {};
}
