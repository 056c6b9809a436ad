"""Classroom access with a tokens file: bearer tokens on REST and WebSocket, students confined to
their own sessions and jobs, teachers seeing all, per-token limits; and the loopback rule."""

import asyncio
import json
import subprocess
import unittest

import websockets

from harness import HEXAPOD, Client, ServerTestCase, run

TEACHER = ("ms_lee", "teacher", "T" * 8 + "teacher-token-1")
ANNA = ("anna", "student", "A" * 8 + "student-token-1")
BEN = ("ben", "student", "B" * 8 + "student-token-2")


class TokenTest(ServerTestCase):
    tokens = [TEACHER, ANNA, BEN]
    extra_args = ("--max-sessions-per-student", "2", "--max-jobs-per-student", "1")

    def test_tokens_are_required(self):
        anyone = Client(self.server)
        self.assertEqual(anyone.get("/api/health").status_code, 200, "health stays public")
        self.assertEqual(anyone.get("/api/openapi.yaml").status_code, 200)
        for path in ["/api/sessions", "/api/jobs", "/api/models", "/api/me"]:
            r = anyone.get(path)
            self.assertEqual(r.status_code, 401, path)
            self.assertEqual(r.json()["error"]["code"], "unauthorized")
        wrong = Client(self.server, token="x" * 24)
        self.assertEqual(wrong.get("/api/sessions").status_code, 401)
        self.assertEqual(Client(self.server, ANNA[2]).get("/api/me").json(),
                         {"name": "anna", "role": "student"})

    def test_students_see_only_their_own(self):
        anna, ben, teacher = (Client(self.server, t[2]) for t in (ANNA, BEN, TEACHER))
        s = anna.post("/api/sessions", {"paused": True}).json()
        self.assertEqual(s["owner"], "anna")
        self.assertEqual(ben.get(f"/api/sessions/{s['id']}").status_code, 404)
        self.assertEqual(ben.delete(f"/api/sessions/{s['id']}").status_code, 404)
        self.assertEqual(ben.post(f"/api/sessions/{s['id']}/control", {"action": "play"}).status_code, 404)
        self.assertNotIn(s["id"], [x["id"] for x in ben.get("/api/sessions").json()["sessions"]])
        self.assertIn(s["id"], [x["id"] for x in teacher.get("/api/sessions").json()["sessions"]])
        self.assertEqual(teacher.get(f"/api/sessions/{s['id']}").json()["owner"], "anna")

        async def stream_status(client, token):
            url = f"{self.server.ws_url}/api/sessions/{s['id']}/stream"
            if token:
                url += "?access_token=" + token
            try:
                async with websockets.connect(url) as ws:
                    return json.loads(await ws.recv())["type"]
            except websockets.exceptions.InvalidStatusCode as e:
                return e.status_code

        self.assertEqual(run(stream_status(anna, ANNA[2])), "hello")
        self.assertEqual(run(stream_status(ben, BEN[2])), 404)
        self.assertEqual(run(stream_status(None, None)), 401)
        self.assertEqual(run(stream_status(teacher, TEACHER[2])), "hello")

        job = anna.post("/api/jobs", {"kind": "simulate", "seconds": 1}).json()
        self.assertEqual(ben.get(f"/api/jobs/{job['id']}").status_code, 404)
        self.assertEqual(ben.post(f"/api/jobs/{job['id']}/cancel").status_code, 404)
        self.assertEqual(teacher.get(f"/api/jobs/{job['id']}").json()["owner"], "anna")
        anna.wait_job(job["id"])
        anna.delete(f"/api/sessions/{s['id']}")

    def test_per_token_limits(self):
        ben = Client(self.server, BEN[2])
        ids = [ben.post("/api/sessions", {"paused": True}).json()["id"] for _ in range(2)]
        r = ben.post("/api/sessions", {"paused": True})
        self.assertEqual(r.status_code, 429)
        self.assertEqual(r.json()["error"]["code"], "too_many_requests")
        for i in ids:
            ben.delete(f"/api/sessions/{i}")
        self.assertEqual(ben.post("/api/sessions", {"paused": True}).status_code, 201)
        job = ben.post("/api/jobs", {"kind": "simulate", "seconds": 300}).json()
        r = ben.post("/api/jobs", {"kind": "simulate", "seconds": 1})
        self.assertEqual(r.status_code, 429)
        ben.post(f"/api/jobs/{job['id']}/cancel")
        ben.wait_job(job["id"])
        self.assertEqual(ben.post("/api/jobs", {"kind": "simulate", "seconds": 1}).status_code, 202)


class LoopbackRuleTest(unittest.TestCase):
    def test_non_loopback_needs_tokens_or_insecure(self):
        r = subprocess.run([HEXAPOD, "serve", "--host", "0.0.0.0", "--port", "0"],
                           capture_output=True, text=True, timeout=20)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--tokens", r.stderr)

    def test_bad_tokens_file(self):
        import tempfile
        with tempfile.NamedTemporaryFile("w", suffix=".txt") as f:
            f.write("anna student short\n")
            f.flush()
            r = subprocess.run([HEXAPOD, "serve", "--port", "0", "--tokens", f.name],
                               capture_output=True, text=True, timeout=20)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(":1:", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
