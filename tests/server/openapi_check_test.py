"""Self-test of openapi_check.py and of api/openapi.yaml + api/schemas/ themselves.

Run: /usr/bin/python3 tests/server/openapi_check_test.py   (ctest: api_openapi_check)

- every schema file is a valid draft-7 schema; the files this API owns keep the server's rules
  ($schema draft 7, $id = file name, additionalProperties false, every field described);
- every "$ref" in openapi.yaml and the schema files resolves;
- every example (openapi.yaml media types and parameters, the schema files' "examples") is valid
  (Redocly's example rules are off in redocly.yaml because they cannot follow draft-7 ids);
- hand-written valid documents pass and invalid ones fail with a message naming the place.
"""

import copy
import json
import pathlib
import re
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import jsonschema  # noqa: E402

import openapi_check as oc  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
TESTDATA = REPO / "tests" / "testdata"

# Files of this API description; job_spec.json and job_*.json belong to the job specs.
API_FILES = [
    "control.json", "controller.json", "error.json", "gains.json", "gait.json", "gait_full.json",
    "job.json", "joint.json", "joint_selector.json", "model.json", "model_file.json",
    "session.json", "session_config.json", "speed.json", "telemetry.json", "terrain.json",
    "ws_client_message.json", "ws_job_message.json", "ws_server_message.json",
]
# Request bodies the server validates (and WebSocket client messages).
REQUEST_FILES = ["session_config.json", "control.json", "gains.json", "controller.json",
                 "gait.json", "model_file.json", "terrain.json", "ws_client_message.json"]

GAINS = {"kp": 14.0, "ki": 98.3, "kd": 0.6338, "torque_limit": 23.55, "integral_limit": 0.03968}
JOINT_NAMES = [f"leg{leg}.{kind}" for leg in range(6) for kind in ("hip1", "hip2", "knee")]
GAIT = {
    "stance_start": {"hip1_deg": 20, "hip2_deg": 20, "knee_deg": 20},
    "stance_end": {"hip1_deg": -20, "hip2_deg": 20, "knee_deg": 20},
    "swing_mid": {"hip1_deg": 0, "hip2_deg": 60, "knee_deg": 60},
    "stance_mid_hip1_deg": 0, "tolerance_deg": 2, "first_swing": "A",
}


def session(**state):
    doc = {
        "id": "s-1", "name": "walk", "owner": "alice", "created_at": "2025-03-01T12:00:00Z",
        "config": {"name": "walk", "preset": "default", "seed": 1, "solver": "step",
                   "start": "stand", "terrain": {"kind": "flat"}, "walk": True, "speed": 1,
                   "paused": False, "recording_s": 20},
        "state": {"status": "running", "speed": 1, "time_s": 1.5, "steps": 300, "fallen": False,
                  "divergence": None, "watchers": 0},
    }
    doc["state"].update(state)
    return doc


def joint(i, controller=None):
    return {"name": JOINT_NAMES[i], "index": i, "leg": i // 3,
            "kind": ("hip1", "hip2", "knee")[i % 3],
            "controller": controller or {"kind": "pid", "gains": GAINS},
            "angle_deg": 1.0, "target_deg": 2.0, "torque_nm": -0.5}


def telemetry():
    return {
        "type": "telemetry", "t_s": 1.5, "steps": 300, "wall_ms": 1765600000000.5,
        "body": {"position_m": [0, 0.1, 0.26], "rpy_deg": [0, 0, 0], "height_m": 0.26},
        "joints": {"angle_deg": [1.0] * 18, "target_deg": [2.0] * 18, "torque_nm": [0.0] * 18,
                   "controller": ["pid"] * 17 + ["lcnn"]},
        "feet": {"fz_n": [20.0] * 6, "contact": [True] * 6, "phase": ["stance", "swing"] * 3},
        "metrics": {"distance_m": 0.1, "speed_m_per_min": 4.0, "cycle_period_s": 1.2,
                    "fallen": False},
    }


def job(**fields):
    doc = {"id": "j-1", "owner": "alice", "kind": "sweep", "spec": {"kind": "sweep"},
           "state": "queued", "progress": 0, "message": "", "created_at": "2025-03-01T12:00:00Z",
           "started_at": None, "finished_at": None, "error": None, "artifacts": [], "models": []}
    doc.update(fields)
    return doc


def model():
    return {"id": "m-1", "name": "leg1.hip1", "owner": "alice", "joint": "leg1.hip1",
            "inputs": 9, "clusters": 16, "source": "job:j-1", "sha256": "a" * 64,
            "created_at": "2025-03-01T12:00:00+01:00", "bytes": 30000}


def error(code, details=None):
    return {"error": {"code": code, "message": "something", "details": details}}


def walk(node, path=()):
    """Every (path, dict) in a JSON/YAML tree."""
    if isinstance(node, dict):
        yield path, node
        for k, v in node.items():
            yield from walk(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, path + (i,))


class SchemaFilesTest(unittest.TestCase):
    def test_every_file_is_a_valid_draft7_schema(self):
        files = sorted(oc.SCHEMA_DIR.glob("*.json"))
        self.assertGreaterEqual(len(files), len(API_FILES))
        for path in files:
            with self.subTest(file=path.name):
                doc = json.loads(path.read_text(encoding="utf-8"))
                jsonschema.Draft7Validator.check_schema(doc)

    def test_api_files_follow_the_servers_rules(self):
        for name in API_FILES:
            with self.subTest(file=name):
                doc = oc.schema_file(name)
                self.assertEqual(doc.get("$schema"), "http://json-schema.org/draft-07/schema#")
                self.assertEqual(doc.get("$id"), name)
                self.assertTrue(doc.get("description"), "top-level description")
                for path, node in walk(doc):
                    # Every object schema with properties is closed; every property described
                    # (directly or through its $ref'd schema).
                    # (The message files' top level is open: each "type" branch is closed.)
                    if "properties" in node and isinstance(node["properties"], dict) and \
                            node.get("type") == "object" and \
                            not (path == () and name.startswith("ws_")):
                        self.assertIs(node.get("additionalProperties"), False, f"{name} {path}")
                    if path and path[-1] == "properties" and isinstance(node, dict):
                        parent = doc
                        for p in path[:-1]:
                            parent = parent[p]
                        if parent.get("type") != "object":
                            continue  # a conditional's "properties" (if/then), not a definition
                        for prop, sub in node.items():
                            self.assertTrue(
                                isinstance(sub, dict) and ("description" in sub or "$ref" in sub),
                                f"{name}: {'/'.join(map(str, path))}/{prop} has no description")

    def test_request_schemas_are_closed(self):
        for name in REQUEST_FILES:
            with self.subTest(file=name):
                doc = oc.schema_file(name)
                self.assertEqual(doc.get("type"), "object")
                if name not in ("ws_client_message.json",):  # closed per message type
                    self.assertIs(doc.get("additionalProperties"), False)

    def test_every_ref_resolves(self):
        sources = [(oc.OPENAPI_PATH.as_uri(), oc.openapi())]
        sources += [((oc.SCHEMA_DIR / p.name).as_uri(), oc.schema_file(p.name))
                    for p in sorted(oc.SCHEMA_DIR.glob("*.json"))]
        for base, doc in sources:
            for path, node in walk(doc):
                ref = node.get("$ref")
                if not isinstance(ref, str):
                    continue
                with self.subTest(base=base.rsplit("/", 1)[-1], ref=ref):
                    target = oc.resolve_ref(base, ref)  # AssertionError when broken
                    self.assertIsInstance(target, (dict, bool))

    def test_schema_examples_are_valid(self):
        for name in API_FILES:
            for i, example in enumerate(oc.schema_file(name).get("examples", [])):
                with self.subTest(file=name, example=i):
                    oc.validate(name, example)

    def test_model_file_from_training_is_valid(self):
        model_file = json.loads((TESTDATA / "leg1_hip1_lcnn.json").read_text())
        oc.validate("model_file.json", model_file)


class OpenApiDocumentTest(unittest.TestCase):
    def test_operations_are_complete(self):
        ids = set()
        for template, item in oc.openapi()["paths"].items():
            self.assertTrue(template.startswith("/api/"), template)
            for method in oc._HTTP_METHODS:
                op = item.get(method)
                if op is None:
                    continue
                with self.subTest(op=f"{method.upper()} {template}"):
                    self.assertNotIn(op["operationId"], ids)
                    ids.add(op["operationId"])
                    self.assertTrue(op.get("tags"))
                    self.assertIn("default", op["responses"])
                    body = op.get("requestBody")
                    if body:
                        # The server validates request bodies with a schema file.
                        ref = body["content"]["application/json"]["schema"]["$ref"]
                        self.assertRegex(ref, r"^schemas/[a-z0-9_]+\.json$")
                        self.assertTrue((oc.API_DIR / ref).is_file(), ref)
        self.assertEqual(len(ids), 30)

    def test_openapi_examples_are_valid(self):
        count = 0
        for path, node in walk(oc.openapi()):
            if "schema" not in node or not isinstance(node["schema"], dict):
                continue
            examples = []
            if "example" in node:
                examples.append(node["example"])
            for ex in (node.get("examples") or {}).values():
                examples.append(oc._resolve_local(ex)["value"])
            schema = node["schema"]
            if schema.get("type") == "string" and "$ref" not in schema:
                continue  # CSV, YAML, files
            for i, example in enumerate(examples):
                with self.subTest(at="/".join(map(str, path)), example=i):
                    oc.validate_schema(schema, example)
                    count += 1
        self.assertGreater(count, 20)

    def test_error_codes_match_error_json(self):
        codes = set(oc.schema_file("error.json")["definitions"]["code"]["enum"])
        self.assertEqual(codes, set().union(*oc.ERROR_CODES_BY_STATUS.values()))

    def test_served_paths_match_the_brief(self):
        paths = oc.openapi()["paths"]
        for p in ["/api/health", "/api/version", "/api/openapi.yaml", "/api/me", "/api/sessions",
                  "/api/sessions/{id}", "/api/sessions/{id}/control", "/api/sessions/{id}/joints",
                  "/api/sessions/{id}/joints/{selector}/gains",
                  "/api/sessions/{id}/joints/{selector}/controller", "/api/sessions/{id}/gait",
                  "/api/sessions/{id}/state", "/api/sessions/{id}/recording.csv",
                  "/api/sessions/{id}/stream", "/api/jobs", "/api/jobs/{id}",
                  "/api/jobs/{id}/cancel", "/api/jobs/{id}/result",
                  "/api/jobs/{id}/artifacts/{name}", "/api/jobs/{id}/events", "/api/models",
                  "/api/models/{id}", "/api/models/{id}/file"]:
            self.assertIn(p, paths)


class CheckResponseTest(unittest.TestCase):
    def assertFails(self, fn, *args, contains=()):
        with self.assertRaises(AssertionError) as ctx:
            fn(*args)
        for text in contains:
            self.assertIn(text, str(ctx.exception))
        return str(ctx.exception)

    def test_valid_responses(self):
        c = oc.check_response
        c("GET", "/api/health", 200,
          {"status": "ok", "uptime_s": 1.5, "sessions": 0, "jobs_running": 0, "jobs_queued": 0})
        c("GET", "/api/version", 200, {"version": "0.1.0", "git": "abc", "schema_version": 1})
        c("GET", "/api/me", 200, {"name": "local", "role": "teacher"})
        c("GET", "/api/openapi.yaml", 200, "openapi: 3.1.0\n", "application/yaml")
        c("POST", "/api/sessions", 201, session())
        c("GET", "/api/sessions", 200, {"sessions": [session(), session(status="paused")]})
        c("GET", "/api/sessions/{id}", 200,
          session(status="diverged", speed="max",
                  divergence={"t_s": 1.2, "reason": "NaN in leg2.tibia"}))
        c("DELETE", "/api/sessions/{id}", 204, None)
        c("POST", "/api/sessions/{id}/control", 200, session(speed=0.1))
        c("GET", "/api/sessions/{id}/joints", 200, {"joints": [joint(i) for i in range(18)]})
        c("PUT", "/api/sessions/{id}/joints/{selector}/gains", 200,
          {"joints": [joint(3, {"kind": "pid", "gains": {"kp": 1, "ki": 0, "kd": 0}})]})
        c("PUT", "/api/sessions/{id}/joints/{selector}/controller", 200,
          {"joints": [joint(3, {"kind": "lcnn", "model_id": "m-1"})]})
        c("GET", "/api/sessions/{id}/gait", 200, GAIT)
        c("PUT", "/api/sessions/{id}/gait", 200, GAIT)
        c("GET", "/api/sessions/{id}/state", 200, telemetry())
        c("GET", "/api/sessions/{id}/recording.csv", 200, b"t_s,body_x_m\n0,0\n", "text/csv")
        c("POST", "/api/jobs", 202, job())
        c("GET", "/api/jobs", 200, {"jobs": [job(), job(
            state="succeeded", progress=1, started_at="2025-03-01T12:00:01Z",
            finished_at="2025-03-01T12:00:09.25Z", models=["m-1"],
            artifacts=[{"name": "result.json", "content_type": "application/json",
                        "role": "data", "bytes": 10}])]})
        c("GET", "/api/jobs/{id}", 200, job(state="failed", error="diverged at 1 s"))
        c("POST", "/api/jobs/{id}/cancel", 200, job(state="cancelled"))
        c("GET", "/api/jobs/{id}/result", 200, {"anything": [1, 2]})
        c("GET", "/api/jobs/{id}/artifacts/{name}", 200, b"\x89PNG", "image/png")
        c("GET", "/api/models", 200, {"models": [model()]})
        c("POST", "/api/models", 201, model())
        c("GET", "/api/models/{id}", 200, model())
        c("DELETE", "/api/models/{id}", 204, None)
        c("GET", "/api/models/{id}/file", 200,
          json.loads((TESTDATA / "leg1_hip1_lcnn.json").read_text()))

    def test_valid_errors(self):
        c = oc.check_response
        c("POST", "/api/sessions", 400,
          error("validation_failed", [{"path": "/seed", "message": "-1 is less than 0"}]))
        c("POST", "/api/sessions", 400, error("invalid_json", [{"path": "", "message": "byte 3"}]))
        c("GET", "/api/sessions/{id}/stream", 400, error("bad_request"))
        c("GET", "/api/me", 401, error("unauthorized"))
        c("DELETE", "/api/models/{id}", 403, error("forbidden"))
        c("GET", "/api/sessions/{id}", 404, error("not_found", {"id": "s-9"}))
        # A method the path does not have, a path that does not exist: the error document.
        c("PUT", "/api/sessions/{id}", 405,
          error("method_not_allowed", {"allow": ["GET", "DELETE"]}))
        c("GET", "/api/nothing/here", 404, error("not_found"))
        c("POST", "/api/jobs/{id}/cancel", 409, error("conflict", {"state": "succeeded"}))
        c("POST", "/api/models", 413, error("payload_too_large"))
        c("POST", "/api/jobs", 415, error("unsupported_media_type"))
        c("POST", "/api/jobs", 429, error("too_many_requests", {"limit": 2}))
        c("GET", "/api/health", 500, error("internal"))
        c("GET", "/api/health", 503, error("unavailable"))

    def test_concrete_paths_and_other_parameter_names(self):
        oc.check_response("GET", "/api/sessions/s-7c1e", 200, session())
        oc.check_response("GET", "/api/sessions/{session_id}", 200, session())
        oc.check_response("POST", "/api/jobs/j-1/cancel", 200, job())
        oc.check_response("GET", "http://127.0.0.1:8080/api/jobs/j-1?x=1", 200, job())
        oc.check_response("PUT", "/api/sessions/s-1/joints/leg1.hip1/gains", 200,
                          {"joints": [joint(3)]})
        self.assertEqual(oc.find_path("/api/jobs/j-1/artifacts/sweep.csv"),
                         "/api/jobs/{id}/artifacts/{name}")

    def test_invalid_responses(self):
        c = oc.check_response
        bad = session()
        del bad["owner"]
        bad["state"]["speed"] = 20
        msg = self.assertFails(c, "GET", "/api/sessions/{id}", 200, bad,
                               contains=("GET /api/sessions/{id} 200", "'owner' is a required",
                                         "at /state/speed"))
        self.assertIn("20 is greater than the maximum of 10", msg)

        bad = session()
        bad["config"]["terrain"] = {"kind": "flat", "slope_deg": 3}
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, bad,
                         contains=("/config/terrain",))
        bad = session()
        del bad["config"]["seed"]  # the config must come with defaults filled in
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, bad, contains=("'seed'",))
        bad = session()
        bad["created_at"] = "yesterday"
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, bad, contains=("/created_at",))
        bad = session()
        bad["extra"] = 1
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, bad, contains=("'extra'",))

        t = telemetry()
        t["joints"]["angle_deg"] = [0.0] * 17
        self.assertFails(c, "GET", "/api/sessions/{id}/state", 200, t,
                         contains=("/joints/angle_deg",))
        t = telemetry()
        t["feet"]["phase"][0] = "flying"
        self.assertFails(c, "GET", "/api/sessions/{id}/state", 200, t,
                         contains=("/feet/phase/0",))
        j = joint(0, {"kind": "lcnn"})
        self.assertFails(c, "GET", "/api/sessions/{id}/joints", 200, {"joints": [j]},
                         contains=("/joints/0/controller",))
        self.assertFails(c, "GET", "/api/sessions/{id}/joints", 200, {"joints": []},
                         contains=("/joints",))
        g = copy.deepcopy(GAIT)
        g["stance_start"] = [20, 20, 20]  # responses use the object form
        self.assertFails(c, "GET", "/api/sessions/{id}/gait", 200, g, contains=("/stance_start",))
        del g["stance_start"]
        self.assertFails(c, "GET", "/api/sessions/{id}/gait", 200, g, contains=("stance_start",))

        self.assertFails(c, "GET", "/api/jobs/{id}", 200, job(state="done"), contains=("/state",))
        self.assertFails(c, "GET", "/api/jobs/{id}", 200, job(progress=1.5),
                         contains=("/progress",))
        self.assertFails(c, "GET", "/api/jobs/{id}", 200,
                         job(artifacts=[{"name": "../x", "content_type": "text/csv",
                                         "role": "data", "bytes": 1}]),
                         contains=("/artifacts/0/name",))
        m = model()
        m["inputs"] = 7
        self.assertFails(c, "GET", "/api/models/{id}", 200, m, contains=("/inputs",))
        m = model()
        m["source"] = "somewhere"
        self.assertFails(c, "GET", "/api/models/{id}", 200, m, contains=("/source",))

    def test_invalid_errors(self):
        c = oc.check_response
        self.assertFails(c, "GET", "/api/sessions/{id}", 404, error("forbidden"),
                         contains=("does not fit status 404",))
        self.assertFails(c, "POST", "/api/sessions", 400, error("validation_failed"),
                         contains=("/error/details",))
        self.assertFails(c, "POST", "/api/sessions", 400, error("validation_failed", []),
                         contains=("/error/details",))
        self.assertFails(c, "POST", "/api/sessions", 400, error("bad_request", [1]),
                         contains=("/error/details",))
        self.assertFails(c, "GET", "/api/sessions/{id}", 404, {"error": "not found"},
                         contains=("/error",))
        self.assertFails(c, "GET", "/api/sessions/{id}", 404,
                         {"error": {"code": "gone", "message": "x", "details": None}},
                         contains=("/error/code",))

    def test_undocumented_things_fail(self):
        c = oc.check_response
        self.assertFails(c, "GET", "/api/nothing", 200, {}, contains=("no such path",))
        self.assertFails(c, "PATCH", "/api/sessions/{id}", 200, {},
                         contains=("not an operation",))
        self.assertFails(c, "PATCH", "/api/sessions/{id}", 405, error("not_found"),
                         contains=("does not fit status 405",))
        self.assertFails(c, "GET", "/api/nothing", 404, {"error": "no"}, contains=("/error",))
        self.assertFails(c, "DELETE", "/api/sessions/{id}", 204, {"x": 1},
                         contains=("without a body",))
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, None, contains=("got no body",))
        self.assertFails(c, "GET", "/api/sessions/{id}/recording.csv", 200, "x",
                         "application/json", contains=("not documented",))
        self.assertFails(c, "GET", "/api/sessions/{id}", 200, session(), "text/html",
                         contains=("not documented",))
        self.assertFails(c, "GET", "/api/sessions/{id}/recording.csv", 200, {"a": 1},
                         contains=("got a JSON document",))


class SchemaTestCase(unittest.TestCase):
    """ok(): a document fits a schema file; bad(): it fails naming the JSON path `where`."""

    def ok(self, name, doc):
        oc.validate(name, doc)

    def bad(self, name, doc, where):
        with self.assertRaises(AssertionError) as ctx:
            oc.validate(name, doc)
        self.assertIn(f"at {where}", str(ctx.exception))


class RequestSchemaTest(SchemaTestCase):
    """What the server must accept and refuse (the same files valijson reads)."""

    def test_session_config(self):
        self.ok("session_config.json", {})
        self.ok("session_config.json", session()["config"])
        self.ok("session_config.json", {"terrain": {"kind": "boxes", "height_m": 0.05},
                                        "speed": "max", "seed": 4294967295})
        self.bad("session_config.json", {"name": "x" * 65}, "/name")
        self.bad("session_config.json", {"seed": -1}, "/seed")
        self.bad("session_config.json", {"seed": 1.5}, "/seed")
        self.bad("session_config.json", {"solver": "world"}, "/solver")
        self.bad("session_config.json", {"speed": 0.05}, "/speed")
        self.bad("session_config.json", {"speed": "fast"}, "/speed")
        self.bad("session_config.json", {"walk": "yes"}, "/walk")
        self.bad("session_config.json", {"colour": "red"}, "(the document)")
        self.bad("session_config.json", {"terrain": {"kind": "lava"}}, "/terrain/kind")
        self.bad("session_config.json", {"terrain": {"kind": "boxes", "height_m": 0}},
                 "/terrain/height_m")
        self.bad("session_config.json", {"terrain": {"kind": "slope", "slope_deg": 31}},
                 "/terrain/slope_deg")
        self.bad("session_config.json", {"terrain": {"kind": "slope", "cell_m": 1}}, "/terrain")
        self.bad("session_config.json", {"terrain": {"height_m": 0.1}}, "/terrain")

    def test_control(self):
        for doc in ({"action": "play"}, {"action": "pause"}, {"action": "reset"},
                    {"action": "step"}, {"action": "step", "steps": 10000},
                    {"action": "speed", "speed": 10}, {"action": "speed", "speed": "max"}):
            self.ok("control.json", doc)
        self.bad("control.json", {}, "(the document)")
        self.bad("control.json", {"action": "jump"}, "/action")
        self.bad("control.json", {"action": "step", "steps": 0}, "/steps")
        self.bad("control.json", {"action": "step", "steps": 10001}, "/steps")
        self.bad("control.json", {"action": "speed"}, "(the document)")
        self.bad("control.json", {"action": "speed", "speed": 11}, "/speed")
        self.bad("control.json", {"action": "play", "steps": 3}, "(the document)")
        self.bad("control.json", {"action": "step", "speed": 1}, "(the document)")

    def test_gains_and_controller(self):
        self.ok("gains.json", {"kp": 0, "ki": 1000, "kd": 50})
        self.ok("gains.json", GAINS)
        self.bad("gains.json", {"kp": 1, "ki": 1}, "(the document)")
        self.bad("gains.json", {"kp": 1001, "ki": 1, "kd": 1}, "/kp")
        self.bad("gains.json", {"kp": 1, "ki": -1, "kd": 1}, "/ki")
        self.bad("gains.json", {"kp": 1, "ki": 1, "kd": 51}, "/kd")
        self.bad("gains.json", {"kp": 1, "ki": 1, "kd": 1, "torque_limit": 0}, "/torque_limit")
        self.bad("gains.json", {"kp": 1, "ki": 1, "kd": 1, "integral_limit": 101},
                 "/integral_limit")
        self.bad("gains.json", {"kp": "1", "ki": 1, "kd": 1}, "/kp")
        self.ok("controller.json", {"kind": "pid"})
        self.ok("controller.json", {"kind": "pid", "gains": GAINS})
        self.ok("controller.json", {"kind": "lcnn", "model_id": "m-1"})
        self.bad("controller.json", {"kind": "lcnn"}, "(the document)")
        self.bad("controller.json", {"kind": "lcnn", "model_id": "m-1", "gains": GAINS},
                 "(the document)")
        self.bad("controller.json", {"kind": "pid", "model_id": "m-1"}, "(the document)")
        self.bad("controller.json", {"kind": "lcnn", "model_id": "../x"}, "/model_id")
        self.bad("controller.json", {"kind": "mpc"}, "/kind")

    def test_gait(self):
        self.ok("gait.json", {})
        self.ok("gait.json", GAIT)
        self.ok("gait.json", {"stance_start": [20, 5, 10], "first_swing": "B"})
        self.bad("gait.json", {"stance_start": [20, 5]}, "/stance_start")
        self.bad("gait.json", {"swing_mid": {"hip1_deg": 0, "hip2_deg": 60}}, "/swing_mid")
        self.bad("gait.json", {"stance_end": [0, 0, 181]}, "/stance_end")
        self.bad("gait.json", {"tolerance_deg": 0}, "/tolerance_deg")
        self.bad("gait.json", {"tolerance_deg": 46}, "/tolerance_deg")
        self.bad("gait.json", {"first_swing": "C"}, "/first_swing")
        self.bad("gait.json", {"speed": 1}, "(the document)")

    def test_joint_selector(self):
        for s in ["leg0.hip1", "leg5.knee", "leg1", "leg1.*", "hip1", "hip2", "knee", "all"]:
            oc.validate("joint_selector.json", s)
        for s in ["leg6", "leg1.foot", "legs", "ALL", "leg1.hip1.x", "", "../all"]:
            with self.assertRaises(AssertionError):
                oc.validate("joint_selector.json", s)

    def test_model_file(self):
        good = json.loads((TESTDATA / "leg1_hip1_lcnn.json").read_text())
        self.ok("model_file.json", good)
        six = copy.deepcopy(good)  # a 6-input model: 43 rows, 6 scaling entries
        six["architecture"]["inputs"] = 6
        six["params"] = six["params"][:43]
        six["scaling"]["in_offset"] = six["scaling"]["in_offset"][:6]
        six["scaling"]["in_scale"] = six["scaling"]["in_scale"][:6]
        self.ok("model_file.json", six)
        no_prov = copy.deepcopy(good)
        del no_prov["provenance"]
        self.ok("model_file.json", no_prov)

        def broken(change, where):
            doc = copy.deepcopy(good)
            change(doc)
            self.bad("model_file.json", doc, where)
        broken(lambda d: d.update(format="onnx"), "/format")
        broken(lambda d: d.update(version=2), "/version")
        broken(lambda d: d.update(joint="leg7.hip1"), "/joint")
        broken(lambda d: d.pop("scaling"), "(the document)")
        broken(lambda d: d["architecture"].update(inputs=7), "/architecture/inputs")
        broken(lambda d: d["architecture"].update(clusters=0), "/architecture/clusters")
        broken(lambda d: d["architecture"].update(slope=3.5), "/architecture/slope")
        broken(lambda d: d["params"].pop(), "/params")
        broken(lambda d: d["params"][0].__setitem__(0, "x"), "/params/0/0")
        broken(lambda d: d["scaling"]["in_scale"].__setitem__(2, 0), "/scaling/in_scale/2")
        broken(lambda d: d["scaling"]["in_offset"].pop(), "/scaling/in_offset")
        broken(lambda d: d["scaling"].update(out_scale=0), "/scaling/out_scale")
        broken(lambda d: d["provenance"].update(data_sha256="xyz"), "/provenance/data_sha256")
        broken(lambda d: d.update(comment="hi"), "(the document)")


class WebSocketMessageTest(SchemaTestCase):
    def test_server_messages(self):
        hello = {"type": "hello", "schema_version": 1, "session": session(),
                 "robot": {"joints": JOINT_NAMES, "legs": 6,
                           "joint_kinds": ["hip1", "hip2", "knee"]},
                 "settings": {"telemetry_hz": 20}}
        s = "ws_server_message.json"
        self.ok(s, hello)
        self.ok(s, telemetry())
        for event in [
            {"event": "phase", "leg": 0, "phase": "stand"},
            {"event": "phase", "leg": 5, "phase": "swing"},
            {"event": "fall"}, {"event": "diverged", "reason": "NaN"},
            {"event": "controller_swap", "joints": ["leg1.hip1"], "controller": "lcnn",
             "model_id": "m-1", "by": "alice"},
            {"event": "gains", "joints": JOINT_NAMES, "controller": "pid", "gains": GAINS},
            {"event": "gains", "joints": ["leg0.knee"], "gains": GAINS},
            {"event": "closed", "reason": "deleted", "by": "alice"},
            {"event": "closed", "reason": "expired"},
            {"event": "reset"}, {"event": "play", "by": "bob"}, {"event": "pause"},
            {"event": "speed", "speed": "max"}, {"event": "gait", "gait": GAIT},
        ]:
            with self.subTest(event=event["event"]):
                self.ok(s, {"type": "event", "t_s": 1.0, **event})
        self.ok(s, {"type": "ack", "id": 7, "session": session()})
        self.ok(s, {"type": "ack", "id": None, "session": session(status="paused")})
        self.ok(s, {"type": "ack", "id": {"any": ["json"]}, "session": session()})
        self.ok(s, {"type": "error", "error": error("invalid_json",
                                                    [{"path": "", "message": "x"}])["error"]})
        self.ok(s, {"type": "error", "id": 3, "error": error("conflict")["error"]})

        bad_hello = copy.deepcopy(hello)
        bad_hello["robot"]["joints"] = JOINT_NAMES[:17]
        self.bad(s, bad_hello, "/robot/joints")
        bad_hello = copy.deepcopy(hello)
        bad_hello["schema_version"] = 2
        self.bad(s, bad_hello, "/schema_version")
        self.bad(s, {"type": "frame"}, "/type")
        self.bad(s, {"telemetry_hz": 3}, "(the document)")
        t = telemetry()
        t["body"]["rpy_deg"] = [0, 0]
        self.bad(s, t, "/body/rpy_deg")
        t = telemetry()
        t["metrics"]["fallen"] = None
        self.bad(s, t, "/metrics/fallen")
        self.bad(s, {"type": "event", "event": "explode", "t_s": 1}, "/event")
        self.bad(s, {"type": "event", "event": "diverged", "t_s": 1}, "(the document)")
        self.bad(s, {"type": "event", "event": "closed", "t_s": 1}, "(the document)")
        self.bad(s, {"type": "event", "event": "phase", "t_s": 1, "leg": 6, "phase": "swing"},
                 "/leg")
        self.bad(s, {"type": "event", "event": "phase", "t_s": 1, "leg": 1}, "(the document)")
        self.bad(s, {"type": "event", "event": "controller_swap", "t_s": 1, "joints": ["leg1.hip1"],
                     "controller": "pid", "model_id": "m-1"}, "/controller")
        self.bad(s, {"type": "event", "event": "gains", "t_s": 1, "joints": [], "gains": GAINS},
                 "/joints")
        self.bad(s, {"type": "event", "event": "fall"}, "(the document)")
        self.bad(s, {"type": "ack", "id": 1}, "(the document)")
        self.bad(s, {"type": "ack", "id": 1, "session": {"id": "s-1"}}, "/session")
        self.bad(s, {"type": "ack", "id": 1, "session": session(), "joints": []}, "(the document)")
        self.bad(s, {"type": "error", "id": 1, "error": {"code": "oops", "message": "m",
                                                          "details": None}}, "/error/code")

    def test_client_messages(self):
        c = "ws_client_message.json"
        for doc in ({"type": "subscribe", "telemetry_hz": 1},
                    {"type": "subscribe", "telemetry_hz": 200, "id": "a"},
                    {"type": "control", "action": "play"},
                    {"type": "control", "id": 1, "action": "step", "steps": 5},
                    {"type": "control", "action": "speed", "speed": 0.1},
                    {"type": "gains", "joint": "all", "gains": {"kp": 1, "ki": 2, "kd": 0}},
                    {"type": "controller", "joint": "leg1.*", "controller": {"kind": "pid"}},
                    {"type": "controller", "joint": "knee",
                     "controller": {"kind": "lcnn", "model_id": "m-1"}},
                    {"type": "gait", "gait": {"tolerance_deg": 3}, "id": [1]}):
            with self.subTest(doc=doc):
                self.ok(c, doc)
        self.bad(c, {"type": "subscribe", "telemetry_hz": 0.5}, "/telemetry_hz")
        self.bad(c, {"type": "subscribe", "telemetry_hz": 201}, "/telemetry_hz")
        self.bad(c, {"type": "subscribe"}, "(the document)")
        self.bad(c, {"type": "control", "action": "play", "speed": 1}, "(the document)")
        self.bad(c, {"type": "control", "action": "speed"}, "(the document)")
        self.bad(c, {"type": "control", "action": "step", "steps": 0}, "/steps")
        self.bad(c, {"type": "gains", "joint": "leg9", "gains": GAINS}, "/joint")
        self.bad(c, {"type": "gains", "joint": "all", "gains": {"kp": 1}}, "/gains")
        self.bad(c, {"type": "controller", "joint": "all", "controller": {"kind": "lcnn"}},
                 "/controller")
        self.bad(c, {"type": "gait", "gait": {"first_swing": "Z"}}, "/gait/first_swing")
        self.bad(c, {"type": "gait", "gait": {}, "extra": 1}, "(the document)")
        self.bad(c, {"type": "camera"}, "/type")
        self.bad(c, {"action": "play"}, "(the document)")

    def test_job_messages(self):
        j = "ws_job_message.json"
        self.ok(j, {"type": "progress", "progress": 0.5, "message": "half", "state": "running"})
        self.ok(j, {"type": "state", "job": job(state="succeeded", progress=1)})
        self.bad(j, {"type": "progress", "progress": 2, "message": "", "state": "running"},
                 "/progress")
        self.bad(j, {"type": "progress", "progress": 1, "message": "", "state": "succeeded"},
                 "/state")
        self.bad(j, {"type": "state", "job": {"id": "j-1"}}, "/job")
        self.ok(j, {"type": "error", "id": None,
                    "error": error("bad_request")["error"]})
        self.bad(j, {"type": "error", "error": {"code": "bad_request"}}, "/error")
        self.bad(j, {"type": "done"}, "/type")


if __name__ == "__main__":
    unittest.main(verbosity=1)
