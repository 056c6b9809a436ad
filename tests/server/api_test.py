"""The REST API and the session WebSocket against the real server on 127.0.0.1: every endpoint's
happy path and its errors, every response checked against api/openapi.yaml (harness.Client)."""

import asyncio
import json
import os
import time
import unittest

import websockets

import openapi_check
from harness import (Client, ServerTestCase, TESTDATA, raw_http, run, watch_until_done,
                     ws_messages)


def model_document():
    with open(os.path.join(TESTDATA, "leg1_hip1_lcnn.json")) as f:
        return json.load(f)


class SystemTest(ServerTestCase):
    def test_health_version_openapi_me(self):
        c = Client(self.server)
        h = c.get("/api/health").json()
        self.assertEqual(h["status"], "ok")
        self.assertGreaterEqual(h["uptime_s"], 0)
        v = c.get("/api/version").json()
        self.assertEqual(v["schema_version"], 1)
        r = c.get("/api/openapi.yaml")
        self.assertEqual(r.status_code, 200)
        self.assertIn("openapi: 3.1", r.text)
        with open(os.path.join(os.path.dirname(openapi_check.__file__), "..", "..", "api",
                               "openapi.yaml")) as f:
            self.assertEqual(r.text, f.read(), "the served spec is the repository's")
        self.assertEqual(c.get("/api/me").json(), {"name": "local", "role": "teacher"})

    def test_unknown_endpoint_and_method(self):
        c = Client(self.server)
        r = c.get("/api/nothing-here")
        self.assertEqual(r.status_code, 404)
        self.assertEqual(r.json()["error"]["code"], "not_found")
        r = c.delete("/api/health")
        self.assertEqual(r.status_code, 405)
        self.assertEqual(r.json()["error"]["code"], "method_not_allowed")

    def test_static_files_and_traversal(self):
        c = Client(self.server)
        r = c.get("/")
        self.assertEqual(r.status_code, 200)
        self.assertIn("text/html", r.headers["Content-Type"])
        for path in ["/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2fetc/passwd",
                     "/.hidden", "/static/../../CMakeLists.txt", "/%00", "/a\\..\\b"]:
            raw = raw_http(self.server.port,
                           f"GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
            status = raw.split(b"\r\n", 1)[0]
            self.assertIn(b" 404 ", status + b" ", f"{path} -> {status!r}")
            self.assertNotIn(b"root:", raw)

    def test_malformed_http_gets_400(self):
        cases = {
            "no Host": b"GET /api/health HTTP/1.1\r\n\r\n",
            "two Hosts": b"GET /api/health HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n",
            "gzip TE": b"POST /api/sessions HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: gzip\r\n\r\n",
            "chunked twice": b"POST /api/sessions HTTP/1.1\r\nHost: a\r\n"
                             b"Transfer-Encoding: chunked, chunked\r\n\r\n0\r\n\r\n",
            "chunked on 1.0": b"POST /api/sessions HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n"
                              b"0\r\n\r\n",
            "garbage": b"HELLO\r\n\r\n",
            "bad chunk": b"POST /api/sessions HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked"
                         b"\r\n\r\n0\r\na",
        }
        for name, data in cases.items():
            raw = raw_http(self.server.port, data, timeout=3)
            self.assertTrue(raw.startswith(b"HTTP/1.1 400") or raw.startswith(b"HTTP/1.0 400"),
                            f"{name}: {raw[:80]!r}")
        # Byte by byte, the request that trips Beast's assertion in debug builds.
        import socket
        with socket.create_connection(("127.0.0.1", self.server.port), timeout=3) as s:
            for b in b"POST /api/sessions HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n0\r\na":
                s.send(bytes([b]))
            s.shutdown(socket.SHUT_WR)
            try:
                s.recv(100)
            except OSError:
                pass
        self.assertEqual(Client(self.server).get("/api/health").status_code, 200, "still alive")

    def test_huge_body_and_headers(self):
        c = Client(self.server)
        r = c.post("/api/sessions", data=b"{" + b" " * (2 << 20) + b"}",
                   headers={"Content-Type": "application/json"})
        self.assertEqual(r.status_code, 413)
        self.assertEqual(r.json()["error"]["code"], "payload_too_large")
        raw = raw_http(self.server.port, b"GET /api/health HTTP/1.1\r\nHost: a\r\nX-Big: " +
                       b"a" * 20000 + b"\r\n\r\n")
        self.assertTrue(raw.startswith(b"HTTP/1.1 431"), raw[:60])

    def test_keep_alive(self):
        c = Client(self.server)
        for _ in range(20):
            self.assertEqual(c.get("/api/health").status_code, 200)


class SessionTest(ServerTestCase):
    def create(self, c, **config):
        r = c.post("/api/sessions", config)
        self.assertEqual(r.status_code, 201, r.text)
        return r.json()

    def test_create_list_get_delete(self):
        c = Client(self.server)
        s = self.create(c, name="walker", seed=7, paused=True)
        self.assertEqual(s["name"], "walker")
        self.assertEqual(s["config"]["seed"], 7)
        self.assertEqual(s["config"]["preset"], "default")
        self.assertEqual(s["state"]["status"], "paused")
        ids = [x["id"] for x in c.get("/api/sessions").json()["sessions"]]
        self.assertIn(s["id"], ids)
        self.assertEqual(c.get(f"/api/sessions/{s['id']}").json()["id"], s["id"])
        self.assertEqual(c.delete(f"/api/sessions/{s['id']}").status_code, 204)
        r = c.get(f"/api/sessions/{s['id']}")
        self.assertEqual(r.status_code, 404)
        self.assertEqual(c.delete(f"/api/sessions/{s['id']}").status_code, 404)

    def test_bad_configs(self):
        c = Client(self.server)
        r = c.post("/api/sessions", data=b"{not json", headers={"Content-Type": "application/json"})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["error"]["code"], "invalid_json")
        for body, field in [({"seed": "seven"}, "seed"), ({"speed": 50}, "speed"),
                            ({"solver": "fast"}, "solver"), ({"bogus": 1}, "bogus"),
                            ({"terrain": {"kind": "boxes", "height_m": 7}}, "height_m"),
                            ({"preset": "nope"}, "preset"), ([], "")]:
            r = c.post("/api/sessions", body)
            self.assertEqual(r.status_code, 400, body)
            e = r.json()["error"]
            self.assertEqual(e["code"], "validation_failed", body)
            self.assertIn(field, json.dumps(e), body)

    def test_runs_in_real_time_and_controls(self):
        c = Client(self.server)
        s = self.create(c)
        sid = s["id"]
        time.sleep(1.0)
        t1 = c.get(f"/api/sessions/{sid}").json()["state"]["time_s"]
        self.assertGreater(t1, 0.6)
        self.assertLess(t1, 1.6)
        st = c.post(f"/api/sessions/{sid}/control", {"action": "pause"}).json()
        time.sleep(0.2)
        t_paused = c.get(f"/api/sessions/{sid}").json()["state"]["time_s"]
        time.sleep(0.3)
        self.assertEqual(c.get(f"/api/sessions/{sid}").json()["state"]["time_s"], t_paused)
        self.assertEqual(c.get(f"/api/sessions/{sid}").json()["state"]["status"], "paused")
        c.post(f"/api/sessions/{sid}/control", {"action": "step", "steps": 10})
        time.sleep(0.3)
        st = c.get(f"/api/sessions/{sid}").json()["state"]
        self.assertAlmostEqual(st["time_s"], t_paused + 0.05, places=6)
        c.post(f"/api/sessions/{sid}/control", {"action": "reset"})
        time.sleep(0.2)
        self.assertEqual(c.get(f"/api/sessions/{sid}").json()["state"]["time_s"], 0.0)
        c.post(f"/api/sessions/{sid}/control", {"action": "speed", "speed": "max"})
        c.post(f"/api/sessions/{sid}/control", {"action": "play"})
        time.sleep(1.0)
        fast = c.get(f"/api/sessions/{sid}").json()["state"]
        self.assertEqual(fast["speed"], "max")
        self.assertGreater(fast["time_s"], 3.0, "as fast as possible is many times real time")
        c.post(f"/api/sessions/{sid}/control", {"action": "speed", "speed": 0.5})
        for bad in [{"action": "fly"}, {"action": "step", "steps": 0},
                    {"action": "speed", "speed": 11}, {"action": "speed"}]:
            r = c.post(f"/api/sessions/{sid}/control", bad)
            self.assertEqual(r.status_code, 400, bad)
        self.assertEqual(c.post("/api/sessions/feedfeedfeedfeed/control",
                                {"action": "play"}).status_code, 404)
        c.delete(f"/api/sessions/{sid}")

    def test_joints_gains_controller_gait_state_recording(self):
        c = Client(self.server)
        sid = self.create(c)["id"]
        joints = c.get(f"/api/sessions/{sid}/joints").json()["joints"]
        self.assertEqual(len(joints), 18)
        self.assertEqual(joints[4]["name"], "leg1.hip2")
        self.assertEqual(joints[4]["controller"]["kind"], "pid")

        # Gains on a leg; then check they are what the joints report.
        r = c.put(f"/api/sessions/{sid}/joints/leg2/gains", {"kp": 50, "ki": 10, "kd": 0.2})
        self.assertEqual([j["name"] for j in r.json()["joints"]], ["leg2.hip1", "leg2.hip2", "leg2.knee"])
        joints = c.get(f"/api/sessions/{sid}/joints").json()["joints"]
        self.assertEqual(joints[7]["controller"]["gains"]["kp"], 50)
        r = c.put(f"/api/sessions/{sid}/joints/knee/gains", {"kp": 30, "ki": 1, "kd": 0.1})
        self.assertEqual(len(r.json()["joints"]), 6)
        for bad in [{"kp": -1, "ki": 0, "kd": 0}, {"kp": 1e9, "ki": 0, "kd": 0}, {"kp": 1},
                    {"kp": "x", "ki": 0, "kd": 0}]:
            self.assertEqual(c.put(f"/api/sessions/{sid}/joints/all/gains", bad).status_code, 400, bad)
        self.assertEqual(c.put(f"/api/sessions/{sid}/joints/leg9.hip1/gains",
                               {"kp": 1, "ki": 0, "kd": 0}).status_code, 404)

        # An LCNN from the model library on Leg-1 Hip-1, then back to PID.
        model = c.post("/api/models", model_document()).json()
        r = c.put(f"/api/sessions/{sid}/joints/leg1.hip1/controller",
                  {"kind": "lcnn", "model_id": model["id"]})
        self.assertEqual(r.status_code, 200, r.text)
        self.assertEqual(r.json()["joints"][0]["controller"], {"kind": "lcnn", "model_id": model["id"]})
        time.sleep(0.3)
        state = c.get(f"/api/sessions/{sid}/state").json()
        self.assertEqual(state["joints"]["controller"][3], "lcnn")
        self.assertEqual(state["joints"]["controller"][4], "pid")
        r = c.put(f"/api/sessions/{sid}/joints/leg1.hip1/controller",
                  {"kind": "lcnn", "model_id": "0000000000000000"})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(r.json()["error"]["details"][0]["path"], "/model_id")
        r = c.put(f"/api/sessions/{sid}/joints/leg1.hip1/controller", {"kind": "pid"})
        self.assertEqual(r.json()["joints"][0]["controller"]["kind"], "pid")
        time.sleep(0.3)
        self.assertEqual(c.get(f"/api/sessions/{sid}/state").json()["joints"]["controller"][3], "pid")

        # Gait: partial update keeps the rest.
        gait = c.get(f"/api/sessions/{sid}/gait").json()
        r = c.put(f"/api/sessions/{sid}/gait", {"tolerance_deg": 3.0})
        self.assertEqual(r.json()["tolerance_deg"], 3.0)
        self.assertEqual(r.json()["swing_mid"], gait["swing_mid"])
        self.assertEqual(c.put(f"/api/sessions/{sid}/gait", {"tolerance_deg": -1}).status_code, 400)
        self.assertEqual(c.put(f"/api/sessions/{sid}/gait", {"stance_start": [200, 0, 0]}).status_code, 400)

        # The recording has the CLI's columns.
        time.sleep(0.5)
        csv = c.get(f"/api/sessions/{sid}/recording.csv")
        self.assertEqual(csv.status_code, 200)
        header, *rows = csv.text.strip().split("\n")
        self.assertTrue(header.startswith("t_s,"), header[:50])
        self.assertGreater(len(rows), 50)
        self.assertEqual(len(rows[-1].split(",")), len(header.split(",")))
        c.delete(f"/api/sessions/{sid}")


class StreamTest(ServerTestCase):
    def test_hello_telemetry_rate_events_and_commands(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {}).json()["id"]

        async def scenario():
            url = c.ws_path(f"/api/sessions/{sid}/stream?telemetry_hz=50")
            async with websockets.connect(url) as ws:
                hello = json.loads(await ws.recv())
                openapi_check.validate("ws_server_message.json", hello)
                self.assertEqual(hello["type"], "hello")
                self.assertEqual(len(hello["robot"]["joints"]), 18)
                counts, phases, t0 = {}, 0, time.monotonic()
                while time.monotonic() - t0 < 2.0:
                    m = json.loads(await ws.recv())
                    openapi_check.validate("ws_server_message.json", m)
                    counts[m["type"]] = counts.get(m["type"], 0) + 1
                    phases += m.get("event") == "phase"
                # 50 Hz for 2 s: never more than asked; fewer only when the machine is loaded
                # (the simulation then makes fewer new steps), so the lower bound is loose.
                self.assertGreater(counts.get("telemetry", 0), 20)
                self.assertLess(counts.get("telemetry", 0), 115)
                self.assertGreater(phases, 2, "legs change phase while walking")
                # Commands: a gains change with an id gets an ack and an event.
                await ws.send(json.dumps({"type": "gains", "id": 7, "joint": "leg0.knee",
                                          "gains": {"kp": 20, "ki": 5, "kd": 0.1}}))
                await ws.send(json.dumps({"type": "subscribe", "telemetry_hz": 5}))
                await ws.send(json.dumps({"type": "control", "id": "x", "action": "fly"}))
                await ws.send("not json")
                seen = []
                t0 = time.monotonic()
                while time.monotonic() - t0 < 1.5:
                    m = json.loads(await ws.recv())
                    openapi_check.validate("ws_server_message.json", m)
                    seen.append(m)
                acks = [m for m in seen if m["type"] == "ack"]
                errors = [m for m in seen if m["type"] == "error"]
                self.assertIn(7, [a["id"] for a in acks])
                self.assertIn("x", [e["id"] for e in errors])
                self.assertTrue(any(e["error"]["code"] == "invalid_json" for e in errors))
                self.assertTrue(any(m.get("event") == "gains" for m in seen))
                tele = [m for m in seen if m["type"] == "telemetry"]
                self.assertLess(len(tele), 14, "the new 5 Hz rate applies")

        run(scenario())
        joints = c.get(f"/api/sessions/{sid}/joints").json()["joints"]
        self.assertEqual(joints[2]["controller"]["gains"]["kp"], 20)
        c.delete(f"/api/sessions/{sid}")

    def test_bad_stream_requests(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {"paused": True}).json()["id"]

        async def refused(path):
            try:
                async with websockets.connect(c.ws_path(path)):
                    return None
            except websockets.exceptions.InvalidStatusCode as e:
                return e.status_code

        self.assertEqual(run(refused("/api/sessions/ffffffffffffffff/stream")), 404)
        self.assertEqual(run(refused(f"/api/sessions/{sid}/stream?telemetry_hz=500")), 400)
        self.assertEqual(run(refused("/api/nope/stream")), 404)
        c.delete(f"/api/sessions/{sid}")

    def test_slow_client_never_stalls_the_simulation(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {}).json()["id"]

        async def scenario():
            # A client that connects at 200 Hz and reads nothing for 3 s.
            ws = await websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream?telemetry_hz=200"),
                                          max_queue=1, read_limit=2**12)
            t0 = c.get(f"/api/sessions/{sid}").json()["state"]["time_s"]
            w0 = time.monotonic()
            await asyncio.sleep(3.0)
            t1 = c.get(f"/api/sessions/{sid}").json()["state"]["time_s"]
            elapsed = time.monotonic() - w0
            self.assertGreater((t1 - t0) / elapsed, 0.9, "the session kept real time")
            # What it reads next is recent, not 3 s old.
            latest = None
            deadline = time.monotonic() + 2
            while time.monotonic() < deadline:
                m = json.loads(await asyncio.wait_for(ws.recv(), 2))
                if m["type"] == "telemetry":
                    latest = m
                    if m["t_s"] > t1 - 0.5:
                        break
            self.assertIsNotNone(latest)
            self.assertGreater(latest["t_s"], t1 - 0.5)
            await ws.close()

        run(scenario())
        c.delete(f"/api/sessions/{sid}")

    def test_deleting_a_session_closes_its_stream(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {}).json()["id"]

        async def scenario():
            async with websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream")) as ws:
                await ws.recv()
                c.delete(f"/api/sessions/{sid}")
                events = []
                try:
                    while True:
                        m = json.loads(await asyncio.wait_for(ws.recv(), 5))
                        events.append(m)
                except websockets.exceptions.ConnectionClosed as e:
                    self.assertEqual(e.code, 1001)
                closed = [m for m in events if m.get("event") == "closed"]
                self.assertEqual(len(closed), 1, events)
                self.assertEqual(closed[0]["reason"], "deleted")
                self.assertEqual(closed[0]["by"], "local")

        run(scenario())


class StreamLimitsTest(ServerTestCase):
    def test_message_size_and_command_rate(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {"paused": True}).json()["id"]

        async def too_big():
            async with websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream")) as ws:
                await ws.recv()  # hello
                await ws.send(json.dumps({"type": "subscribe", "telemetry_hz": 5,
                                          "pad": "x" * 70000}))
                try:
                    while True:
                        await asyncio.wait_for(ws.recv(), 5)
                except websockets.exceptions.ConnectionClosed as e:
                    return e.code

        self.assertEqual(run(too_big()), 1009, "a message over 64 KiB closes with 'too big'")

        async def flood():
            async with websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream")) as ws:
                await ws.recv()
                for i in range(300):
                    await ws.send(json.dumps({"type": "subscribe", "telemetry_hz": 5, "id": i}))
                acks = limited = 0
                while acks + limited < 300:
                    m = json.loads(await asyncio.wait_for(ws.recv(), 10))
                    acks += m["type"] == "ack"
                    limited += m["type"] == "error" and m["error"]["code"] == "too_many_requests"
                return acks, limited

        acks, limited = run(flood())
        self.assertGreaterEqual(acks, 100, "the burst is served")
        self.assertGreater(limited, 0, "beyond the burst, commands are refused, not queued")
        c.delete(f"/api/sessions/{sid}")


class IdleExpiryTest(ServerTestCase):
    extra_args = ("--session-idle-minutes", "0.05")  # 3 s

    def test_idle_sessions_expire_watched_ones_do_not(self):
        c = Client(self.server)
        idle = c.post("/api/sessions", {"paused": True}).json()["id"]
        watched = c.post("/api/sessions", {"paused": True}).json()["id"]

        async def watch(seconds):
            async with websockets.connect(c.ws_path(f"/api/sessions/{watched}/stream")) as ws:
                await ws.recv()
                await asyncio.sleep(seconds)

        run(watch(10))
        self.assertEqual(c.get(f"/api/sessions/{idle}").status_code, 404, "expired")
        self.assertEqual(c.get(f"/api/sessions/{watched}").status_code, 200, "watched: kept")


def parse_frame(data):
    """Header fields of a binary frame message (docs/api.md) and the JPEG's own size."""
    import struct
    magic, header_len, number, t_s, width, height, fmt = struct.unpack_from("<4sIQdHHB", data)
    jpeg = data[header_len:]
    assert magic == b"HXF1" and header_len == 32 and fmt == 1, (magic, header_len, fmt)
    assert jpeg[:2] == b"\xff\xd8", "a JPEG starts with SOI"
    i = 2  # walk the JPEG markers to its frame header (SOF0/SOF2) for the encoded size
    while i < len(jpeg):
        marker, length = jpeg[i + 1], struct.unpack(">H", jpeg[i + 2:i + 4])[0]
        if marker in (0xC0, 0xC2):
            jh, jw = struct.unpack(">HH", jpeg[i + 5:i + 9])
            return number, t_s, width, height, jw, jh
        i += 2 + length
    raise AssertionError("no SOF marker in the JPEG")


class FramesTest(ServerTestCase):
    def test_frames_stream_at_the_rate_and_size_asked(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {}).json()["id"]

        async def scenario():
            async with websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream?telemetry_hz=5"),
                                          max_size=2**22) as ws:
                await ws.send(json.dumps({"type": "frames", "id": 1, "enabled": True, "fps": 10,
                                          "width": 320, "height": 240, "quality": 70,
                                          "camera": {"mode": "orbit", "azimuth_deg": 30}}))
                frames, t0 = [], time.monotonic()
                while time.monotonic() - t0 < 2.0:
                    m = await ws.recv()
                    if isinstance(m, bytes):
                        frames.append(parse_frame(m))
                    else:
                        openapi_check.validate("ws_server_message.json", json.loads(m))
                self.assertGreater(len(frames), 4, "frames flow (10 fps asked, 2 s)")
                self.assertLess(len(frames), 25, "never more than asked")
                numbers = [f[0] for f in frames]
                self.assertEqual(numbers, list(range(numbers[0], numbers[0] + len(numbers))))
                for number, t_s, w, h, jw, jh in frames:
                    self.assertEqual((w, h, jw, jh), (320, 240, 320, 240))
                times = [f[1] for f in frames]
                self.assertEqual(times, sorted(times), "frames advance in simulated time")
                await ws.send(json.dumps({"type": "frames", "enabled": False}))
                await asyncio.sleep(0.3)
                while True:  # drain what was in flight
                    try:
                        await asyncio.wait_for(ws.recv(), 0.2)
                    except asyncio.TimeoutError:
                        break
                late = 0
                t0 = time.monotonic()
                while time.monotonic() - t0 < 1.0:
                    try:
                        late += isinstance(await asyncio.wait_for(ws.recv(), 0.5), bytes)
                    except asyncio.TimeoutError:
                        pass
                self.assertEqual(late, 0, "frames off means no frames")
                await ws.send(json.dumps({"type": "frames", "id": 2, "enabled": True,
                                          "width": 5000, "height": 240}))
                while True:
                    m = await asyncio.wait_for(ws.recv(), 5)
                    if isinstance(m, str) and json.loads(m).get("id") == 2:
                        self.assertEqual(json.loads(m)["type"], "error")
                        break

        run(scenario())
        c.delete(f"/api/sessions/{sid}")

    def test_a_client_that_does_not_read_gets_the_latest_frame(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {}).json()["id"]

        async def scenario():
            async with websockets.connect(c.ws_path(f"/api/sessions/{sid}/stream?telemetry_hz=1"),
                                          max_size=2**22, max_queue=1, read_limit=2**10) as ws:
                await ws.send(json.dumps({"type": "frames", "enabled": True, "fps": 30,
                                          "width": 1280, "height": 720, "quality": 95}))
                await asyncio.sleep(4.0)  # read nothing: frames pile up nowhere
                t_now = c.get(f"/api/sessions/{sid}").json()["state"]["time_s"]
                numbers = []  # of the frames read until a recent one arrives
                newest = None
                deadline = time.monotonic() + 3
                while time.monotonic() < deadline:
                    m = await asyncio.wait_for(ws.recv(), 3)
                    if isinstance(m, bytes):
                        number, t_s, *_ = parse_frame(m)
                        numbers.append(number)
                        newest = (number, t_s)
                        if t_s > t_now - 0.5:
                            break
                self.assertIsNotNone(newest)
                self.assertGreater(newest[1], t_now - 0.5, "what comes next is recent")
                # Had every frame been queued, reaching a recent one would mean reading them all,
                # in order; latest-wins leaves only what the socket buffers held, then a jump.
                self.assertLess(len(numbers), newest[0] / 2, f"frames read: {numbers}")
                self.assertTrue(any(b - a > 1 for a, b in zip(numbers, numbers[1:])) or
                                numbers[0] > 1, f"no frame was dropped: {numbers}")

        run(scenario())
        st = c.get(f"/api/sessions/{sid}").json()["state"]
        self.assertEqual(st["status"], "running")
        c.delete(f"/api/sessions/{sid}")

    def test_frame_jpg(self):
        c = Client(self.server)
        sid = c.post("/api/sessions", {"paused": True}).json()["id"]
        r = c.get(f"/api/sessions/{sid}/frame.jpg?width=400&height=300&camera=top")
        self.assertEqual(r.status_code, 200)
        self.assertEqual(r.headers["Content-Type"], "image/jpeg")
        header = b"HXF1" + (32).to_bytes(4, "little") + bytes(8) + bytes(8) + \
            (400).to_bytes(2, "little") + (300).to_bytes(2, "little") + b"\x01" + bytes(3)
        self.assertEqual(parse_frame(header + r.content)[4:], (400, 300))
        self.assertEqual(c.get(f"/api/sessions/{sid}/frame.jpg?width=9999").status_code, 400)
        self.assertEqual(c.get("/api/sessions/ffffffffffffffff/frame.jpg").status_code, 404)
        c.delete(f"/api/sessions/{sid}")


class ModelTest(ServerTestCase):
    def test_upload_list_get_file_delete(self):
        c = Client(self.server)
        doc = model_document()
        m = c.post("/api/models?name=my%20hip", doc)
        self.assertEqual(m.status_code, 201, m.text)
        m = m.json()
        self.assertEqual(m["name"], "my hip")
        self.assertEqual(m["joint"], "leg1.hip1")
        self.assertEqual(m["source"], "upload")
        self.assertIn(m["id"], [x["id"] for x in c.get("/api/models").json()["models"]])
        self.assertEqual(c.get(f"/api/models/{m['id']}").json()["sha256"], m["sha256"])
        f = c.get(f"/api/models/{m['id']}/file").json()
        self.assertEqual(f["params"], doc["params"], "the stored weights are the uploaded ones")
        self.assertEqual(f["joint"], doc["joint"])
        self.assertEqual(c.delete(f"/api/models/{m['id']}").status_code, 204)
        self.assertEqual(c.get(f"/api/models/{m['id']}").status_code, 404)

    def test_corrupt_models_are_refused_and_nothing_is_stored(self):
        c = Client(self.server)
        before = len(c.get("/api/models").json()["models"])
        good = model_document()
        bad_docs = [{"format": "something else"}, {**good, "version": 99}]
        truncated = json.loads(json.dumps(good))
        truncated["params"] = truncated["params"][:-1]  # no longer fits the architecture
        non_finite = json.loads(json.dumps(good))
        non_finite["scaling"]["out_scale"] = 0
        bad_docs += [truncated, non_finite, {**good, "joint": "leg7.hip1"}]
        for doc in bad_docs:
            r = c.post("/api/models", doc)
            self.assertEqual(r.status_code, 400, json.dumps(doc)[:200])
            self.assertEqual(r.json()["error"]["code"], "validation_failed")
        r = c.post("/api/models", data=b'{"format": ', headers={"Content-Type": "application/json"})
        self.assertEqual(r.status_code, 400)
        self.assertEqual(len(c.get("/api/models").json()["models"]), before)


class JobTest(ServerTestCase):
    def test_simulate_job_result_artifacts_events(self):
        c = Client(self.server)
        r = c.post("/api/jobs", {"kind": "simulate", "seconds": 2, "csv": True})
        self.assertEqual(r.status_code, 202, r.text)
        job = r.json()
        self.assertIn(job["state"], ("queued", "running"))

        async def events():
            return await ws_messages(c.ws_path(f"/api/jobs/{job['id']}/events"), seconds=60,
                                     count=None)

        msgs = run(watch_until_done(c.ws_path(f"/api/jobs/{job['id']}/events")))
        for m in msgs:
            openapi_check.validate("ws_job_message.json", m)
        self.assertEqual(msgs[-1]["type"], "state")
        self.assertEqual(msgs[-1]["job"]["state"], "succeeded")
        done = c.get(f"/api/jobs/{job['id']}").json()
        self.assertEqual(done["progress"], 1.0)
        result = c.get(f"/api/jobs/{job['id']}/result").json()
        self.assertGreater(result["distance_m"], 0.05, "it walked")
        self.assertFalse(result["fell"])
        names = [a["name"] for a in done["artifacts"]]
        self.assertIn("result.json", names)
        for a in done["artifacts"]:
            r = c.get(f"/api/jobs/{job['id']}/artifacts/{a['name']}")
            self.assertEqual(r.status_code, 200)
            self.assertEqual(len(r.content), a["bytes"])
        self.assertEqual(c.get(f"/api/jobs/{job['id']}/artifacts/nope.csv").status_code, 404)
        self.assertEqual(c.get(f"/api/jobs/{job['id']}/artifacts/..%2Fhexapod.db").status_code, 404)
        self.assertIn(job["id"], [j["id"] for j in c.get("/api/jobs").json()["jobs"]])
        self.assertEqual(c.post(f"/api/jobs/{job['id']}/cancel").status_code, 409)

    def test_bad_specs(self):
        c = Client(self.server)
        for spec in [{}, {"kind": "dance"}, {"kind": "simulate", "seconds": -1},
                     {"kind": "simulate", "seconds": "long"}, {"kind": "sweep", "kd": -1}, {"kind": "simulate", "bogus": 1},
                     {"kind": "train", "data": ["/etc/passwd"], "joint": "leg1.hip1"},
                     {"kind": "train", "data": ["job:ffff/data.csv"], "joint": "leg1.hip1"}]:
            r = c.post("/api/jobs", spec)
            self.assertEqual(r.status_code, 400, f"{spec}: {r.text}")
            self.assertEqual(r.json()["error"]["code"], "validation_failed")
        self.assertEqual(c.get("/api/jobs/ffffffffffffffff").status_code, 404)
        self.assertEqual(c.get("/api/jobs/ffffffffffffffff/result").status_code, 404)

    def test_cancel_a_running_job(self):
        c = Client(self.server)
        job = c.post("/api/jobs", {"kind": "simulate", "seconds": 600}).json()
        c.wait_job(job["id"], states=("running",), timeout=30)
        r = c.post(f"/api/jobs/{job['id']}/cancel")
        self.assertEqual(r.status_code, 200)
        done = c.wait_job(job["id"], timeout=30)
        self.assertEqual(done["state"], "cancelled")
        r = c.get(f"/api/jobs/{job['id']}/result")
        self.assertEqual(r.status_code, 409)

    def test_record_then_train_on_its_artifact(self):
        c = Client(self.server)
        rec = c.post("/api/jobs", {"kind": "record", "seconds": 4}).json()
        rec = c.wait_job(rec["id"])
        self.assertEqual(rec["state"], "succeeded", rec)
        data = [a["name"] for a in rec["artifacts"] if a["role"] == "data"][0]
        train = c.post("/api/jobs", {"kind": "train", "data": [f"job:{rec['id']}/{data}"],
                                     "joint": "leg1.hip1", "epochs": 30, "clusters": 4})
        self.assertEqual(train.status_code, 202, train.text)
        train = c.wait_job(train.json()["id"])
        self.assertEqual(train["state"], "succeeded", train)
        self.assertEqual(len(train["models"]), 1)
        model = c.get(f"/api/models/{train['models'][0]}").json()
        self.assertEqual(model["source"], f"job:{train['id']}")
        self.assertEqual(model["joint"], "leg1.hip1")


if __name__ == "__main__":
    unittest.main(verbosity=2)
