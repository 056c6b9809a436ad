"""Checks server responses and WebSocket messages against api/openapi.yaml and api/schemas/.

For the integration tests (Debian's python3 with python3-yaml and python3-jsonschema):

    from openapi_check import check_response, check_http, validate

    r = requests.post(base + "/api/sessions", json={})
    check_response("POST", "/api/sessions", r.status_code, r.json())
    check_http(r)                      # the same, method, path and body taken from the response
    validate("ws_server_message.json", json.loads(ws.recv()))

Every check raises AssertionError with a readable message naming the operation, the place in the
document and what is wrong. The schema files are JSON Schema draft 7 (what the server's valijson
reads); the schemas written inline in openapi.yaml keep to the same keywords, so everything is
validated with Draft7Validator. "$ref"s resolve into the schema files by file name, as the
server resolves them.
"""

import functools
import json
import pathlib
import re
import urllib.parse
import warnings

import jsonschema
import yaml

try:  # jsonschema >= 4.18 resolves through `referencing`; Debian 12 has 4.10 (RefResolver)
    from referencing import Registry, Resource
    from referencing.jsonschema import DRAFT7
except ImportError:
    Registry = Resource = DRAFT7 = None

API_DIR = pathlib.Path(__file__).resolve().parents[2] / "api"
OPENAPI_PATH = API_DIR / "openapi.yaml"
SCHEMA_DIR = API_DIR / "schemas"

# The codes each status may carry (api/schemas/error.json).
ERROR_CODES_BY_STATUS = {
    400: {"bad_request", "invalid_json", "validation_failed"},
    401: {"unauthorized"},
    403: {"forbidden"},
    404: {"not_found"},
    405: {"method_not_allowed"},
    409: {"conflict"},
    413: {"payload_too_large"},
    415: {"unsupported_media_type"},
    429: {"too_many_requests"},
    431: {"bad_request"},  # request headers over the limit
    500: {"internal"},
    503: {"unavailable"},
}

_HTTP_METHODS = ("get", "put", "post", "delete", "patch", "head", "options")
_RFC3339 = re.compile(
    r"^\d{4}-\d{2}-\d{2}[Tt]\d{2}:\d{2}:\d{2}(\.\d+)?([Zz]|[+-]\d{2}:\d{2})$")

_format_checker = jsonschema.FormatChecker()


@_format_checker.checks("date-time")
def _is_rfc3339(value):
    # Our own check: jsonschema's needs a package Debian does not install by default.
    return not isinstance(value, str) or bool(_RFC3339.match(value))


@functools.lru_cache(maxsize=None)
def openapi():
    """The parsed api/openapi.yaml."""
    with open(OPENAPI_PATH, encoding="utf-8") as f:
        return yaml.safe_load(f)


@functools.lru_cache(maxsize=None)
def _store():
    """Every schema file, by file URI and by bare file name, plus openapi.yaml itself."""
    store = {OPENAPI_PATH.as_uri(): openapi()}
    for path in sorted(SCHEMA_DIR.glob("*.json")):
        with open(path, encoding="utf-8") as f:
            try:
                doc = json.load(f)
            except json.JSONDecodeError as e:
                raise AssertionError(f"{path}: not valid JSON: {e}") from None
        store[path.as_uri()] = doc
        store[path.name] = doc
    return store


def schema_file(name):
    """The parsed schema file api/schemas/NAME (NAME may also be "schemas/NAME" or a path)."""
    name = pathlib.PurePath(str(name)).name
    try:
        return _store()[name]
    except KeyError:
        raise AssertionError(f"no schema file api/schemas/{name}") from None


@functools.lru_cache(maxsize=None)
def _registry():
    """The schema files for jsonschema >= 4.18's `referencing` (None with older jsonschema)."""
    if Registry is None:
        return None
    return Registry().with_resources(
        (uri, Resource(contents=doc, specification=DRAFT7))
        for uri, doc in _store().items() if uri.startswith("file:"))


def _validator(root):
    """A Draft7Validator for a root schema whose "$ref"s are all absolute file URIs."""
    if _registry() is not None:
        return jsonschema.Draft7Validator(root, registry=_registry(),
                                          format_checker=_format_checker)
    resolver = jsonschema.RefResolver(base_uri="", referrer=root, store=_store())
    return jsonschema.Draft7Validator(root, resolver=resolver, format_checker=_format_checker)


def resolve_ref(base_uri, ref):
    """The schema that "$ref": REF names, seen from the document at BASE_URI."""
    uri, fragment = urllib.parse.urldefrag(urllib.parse.urljoin(base_uri, ref))
    try:
        node = _store()[uri]
    except KeyError:
        raise AssertionError(f"{ref} (from {base_uri}): no such file") from None
    for part in filter(None, fragment.split("/")):
        part = urllib.parse.unquote(part).replace("~1", "/").replace("~0", "~")
        try:
            node = node[int(part) if isinstance(node, list) else part]
        except (KeyError, IndexError, ValueError):
            raise AssertionError(f"{ref} (from {base_uri}): no {fragment!r} there") from None
    return node


def _absolute(node):
    """A schema written in openapi.yaml with its local refs inlined and file refs made absolute."""
    if isinstance(node, list):
        return [_absolute(v) for v in node]
    if not isinstance(node, dict):
        return node
    ref = node.get("$ref")
    if isinstance(ref, str):
        if ref.startswith("#"):
            return _absolute(resolve_ref(OPENAPI_PATH.as_uri(), ref))
        return {**node, "$ref": urllib.parse.urljoin(OPENAPI_PATH.as_uri(), ref)}
    return {k: _absolute(v) for k, v in node.items()}


def _pointer(path):
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in path)


def _short(doc, limit=600):
    text = json.dumps(doc, ensure_ascii=False, sort_keys=True)
    return text if len(text) <= limit else text[:limit] + "…"


def _clip(text, limit=300):
    return text if len(text) <= limit else text[:limit] + "…"


def _leaf_errors(error):
    """The most specific errors under one error (if/then and allOf nest them)."""
    if not error.context:
        return [error]
    out = []
    for e in error.context:
        out.extend(_leaf_errors(e))
    return out


def _errors(root, doc):
    validator = _validator(root)
    lines = []
    for error in sorted(validator.iter_errors(doc), key=lambda e: list(map(str, e.absolute_path))):
        where = _pointer(error.absolute_path) or "(the document)"
        if not error.context:
            lines.append(f"  at {where}: {_clip(error.message)}")
            continue
        # oneOf/anyOf: say which alternatives failed and why.
        lines.append(f"  at {where}: {error.validator} failed: {_clip(error.message)}")
        for leaf in _leaf_errors(error):
            leaf_where = _pointer(leaf.absolute_path) or "(the document)"
            lines.append(f"    - at {leaf_where}: {_clip(leaf.message)}")
    return list(dict.fromkeys(lines))  # unique, in order


def validate(schema_name, doc):
    """Validates doc against api/schemas/SCHEMA_NAME (e.g. "ws_server_message.json")."""
    schema_file(schema_name)  # exists?
    name = pathlib.PurePath(str(schema_name)).name
    problems = _errors({"$ref": (SCHEMA_DIR / name).as_uri()}, doc)
    if problems:
        raise AssertionError(f"document does not match {name}:\n" + "\n".join(problems) +
                             f"\n  document: {_short(doc)}")


def validate_schema(schema, doc):
    """Validates doc against a schema written in openapi.yaml (e.g. a response's schema)."""
    problems = _errors(_absolute(schema), doc)
    if problems:
        raise AssertionError("document does not match its schema:\n" + "\n".join(problems) +
                             f"\n  document: {_short(doc)}")


def _template_regex(template):
    parts = re.split(r"(\{[^/{}]+\})", template)
    return re.compile("^" + "".join("[^/]+" if p.startswith("{") else re.escape(p)
                                    for p in parts if p) + "$")


def find_path(path):
    """The openapi.yaml path template for a template (any parameter names) or a concrete path."""
    paths = openapi()["paths"]
    path = urllib.parse.urlsplit(path).path if "://" in path or "?" in path else path
    if path in paths:
        return path
    normal = re.sub(r"\{[^/{}]+\}", "{}", path)
    for template in paths:
        if re.sub(r"\{[^/{}]+\}", "{}", template) == normal:
            return template
    matches = [t for t in paths if _template_regex(t).match(path)]
    if matches:
        # The most specific: most literal characters (/api/jobs/{id}/cancel over /api/jobs/{id}).
        return max(matches, key=lambda t: len(re.sub(r"\{[^/{}]+\}", "", t)))
    raise AssertionError(f"{path}: no such path in api/openapi.yaml (paths: "
                         f"{', '.join(sorted(paths))})")


def _resolve_local(node):
    while isinstance(node, dict) and "$ref" in node and node["$ref"].startswith("#/"):
        target = openapi()
        for part in node["$ref"][2:].split("/"):
            target = target[part.replace("~1", "/").replace("~0", "~")]
        node = target
    return node


def find_operation(method, path):
    """(template, operation object) for METHOD PATH; AssertionError when not described."""
    template = find_path(path)
    item = openapi()["paths"][template]
    op = item.get(method.lower())
    if op is None:
        allowed = [m.upper() for m in _HTTP_METHODS if m in item]
        raise AssertionError(f"{method.upper()} {template}: not an operation of api/openapi.yaml "
                             f"(methods: {', '.join(allowed)})")
    return template, op


def find_response(method, path, status):
    """(name, response object) for a status: its own entry, an NXX range, or default."""
    template, op = find_operation(method, path)
    responses = op.get("responses", {})
    for key in (str(status), f"{str(status)[0]}XX", "default"):
        if key in responses:
            return f"{method.upper()} {template} {status}", _resolve_local(responses[key])
    raise AssertionError(f"{method.upper()} {template}: status {status} is not documented "
                         f"(documented: {', '.join(responses)})")


def response_schema(method, path, status, content_type="application/json"):
    """The schema of a response body (None when the response has no such content)."""
    _, response = find_response(method, path, status)
    media = (response.get("content") or {}).get(content_type)
    return None if media is None else media.get("schema", {})


def check_response(method, path_template, status, body_json, content_type=None):
    """Checks one HTTP response against api/openapi.yaml.

    method: "GET", "POST", ...; path_template: the path as written in openapi.yaml (parameter
    names may differ, e.g. "/api/sessions/{session}") or a concrete path ("/api/sessions/s-1");
    status: the HTTP status; body_json: the parsed JSON body, or None for no body. For a response
    documented without JSON (CSV, YAML, artifacts) pass the text or bytes and, optionally, the
    response's content_type, which must then be documented. Error bodies must also carry a code
    that fits the status.
    """
    try:
        name, response = find_response(method, path_template, status)
    except AssertionError:
        # A path or method the API does not have: 404 or 405 with the error document.
        if status not in (404, 405):
            raise
        name = f"{method.upper()} {path_template} {status}"
        response = {"content": {"application/json": {
            "schema": {"$ref": "#/components/schemas/Error"}}}}
    content = response.get("content") or {}
    if not content:
        if body_json not in (None, b"", ""):
            raise AssertionError(f"{name}: documented without a body, got {_short(body_json)}")
        return
    if content_type is not None:
        base = content_type.split(";")[0].strip().lower()
        if base not in content and "*/*" not in content:
            raise AssertionError(f"{name}: content type {content_type!r} is not documented "
                                 f"(documented: {', '.join(content)})")
    if "application/json" not in content:
        if isinstance(body_json, (dict, list)) and "*/*" not in content:
            raise AssertionError(f"{name}: documented as {', '.join(content)}, got a JSON document")
        return
    if content_type is not None and not content_type.lower().startswith("application/json"):
        raise AssertionError(f"{name}: documented as application/json, got {content_type!r}")
    if body_json is None:
        raise AssertionError(f"{name}: a JSON body is documented, got no body")
    schema = content["application/json"].get("schema", {})
    problems = _errors(_absolute(schema), body_json)
    if problems:
        raise AssertionError(f"{name}: response does not match api/openapi.yaml:\n" +
                             "\n".join(problems) + f"\n  body: {_short(body_json)}")
    if status >= 400 and isinstance(body_json, dict) and isinstance(body_json.get("error"), dict):
        code = body_json["error"].get("code")
        allowed = ERROR_CODES_BY_STATUS.get(status)
        if allowed is not None and code not in allowed:
            raise AssertionError(f"{name}: error code {code!r} does not fit status {status} "
                                 f"(expected {' or '.join(sorted(allowed))})")


def check_http(response, path_template=None):
    """check_response for a `requests` Response: method, path, status and body from it."""
    request = response.request
    path = path_template or urllib.parse.urlsplit(request.url).path
    content_type = response.headers.get("Content-Type")
    body = None
    if response.content:
        if content_type and content_type.lower().startswith("application/json"):
            try:
                body = response.json()
            except ValueError as e:
                raise AssertionError(f"{request.method} {path} {response.status_code}: body is "
                                     f"not JSON ({e}): {response.text[:300]!r}") from None
        else:
            body = response.content
    check_response(request.method, path, response.status_code, body, content_type)
    return body
