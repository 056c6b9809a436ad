"""Starts the real `hexapod serve` on 127.0.0.1 (a free port) and talks to it with real HTTP and
WebSocket clients. Used by the server integration tests; Debian's python3 with python3-requests
and python3-websockets."""

import asyncio
import json
import os
import signal
import socket
import subprocess
import tempfile
import time
import unittest

import requests
import websockets

import openapi_check

HEXAPOD = os.environ.get("HEXAPOD", "hexapod")
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TESTDATA = os.path.join(SOURCE_DIR, "tests", "testdata")
# The states a job ends in.
JOB_DONE = ("succeeded", "failed", "cancelled")


class Server:
    """One server process with its own data directory (kept across restart())."""

    def __init__(self, data_dir=None, tokens=None, extra_args=()):
        self._tmp = tempfile.TemporaryDirectory(prefix="hexapod-server-")
        self.data_dir = data_dir or os.path.join(self._tmp.name, "data")
        self.tokens = tokens
        self.extra_args = list(extra_args)
        self.proc = None
        self.port = None
        self.log_path = os.path.join(self._tmp.name, "server.log")

    def start(self):
        port_file = os.path.join(self._tmp.name, "port")
        if os.path.exists(port_file):
            os.remove(port_file)
        args = [HEXAPOD, "serve", "--port", "0", "--data", self.data_dir, "--port-file", port_file,
                "--job-threads", "2"] + self.extra_args
        if self.tokens:
            path = os.path.join(self._tmp.name, "tokens.txt")
            with open(path, "w") as f:
                for name, role, token in self.tokens:
                    f.write(f"{name} {role} {token}\n")
            args += ["--tokens", path]
        self._log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(args, stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.time() + 20
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("server exited with %d:\n%s" % (self.proc.returncode, self.log()))
            if os.path.exists(port_file):
                self.port = int(open(port_file).read())
                return self
            time.sleep(0.05)
        raise RuntimeError("server did not start:\n" + self.log())

    def stop(self, sig=signal.SIGTERM, timeout=30):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError("server did not stop within %ds:\n%s" % (timeout, self.log()))
        code = self.proc.returncode if self.proc else None
        self.proc = None
        self._log.close()
        return code

    def kill9(self):
        self.proc.kill()
        self.proc.wait()
        self.proc = None
        self._log.close()

    def log(self):
        try:
            return open(self.log_path, encoding="utf-8", errors="replace").read()[-6000:]
        except OSError:
            return ""

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    @property
    def ws_url(self):
        return f"ws://127.0.0.1:{self.port}"

    def close(self):
        try:
            if self.proc:
                self.stop()
        finally:
            self._tmp.cleanup()


class Client:
    """requests with a base URL and an optional bearer token."""

    def __init__(self, server, token=None):
        self.server = server
        self.http = requests.Session()
        if token:
            self.http.headers["Authorization"] = "Bearer " + token
        self.token = token

    def request(self, method, path, check=True, **kw):
        """Every /api/ response is checked against api/openapi.yaml unless check=False."""
        kw.setdefault("timeout", 30)
        r = self.http.request(method, self.server.url + path, **kw)
        if check and path.startswith("/api/"):
            openapi_check.check_http(r, path.split("?")[0])
        return r

    def get(self, path, **kw):
        return self.request("GET", path, **kw)

    def post(self, path, body=None, **kw):
        if body is not None:
            kw["json"] = body
        return self.request("POST", path, **kw)

    def put(self, path, body=None, **kw):
        if body is not None:
            kw["json"] = body
        return self.request("PUT", path, **kw)

    def delete(self, path, **kw):
        return self.request("DELETE", path, **kw)

    def wait_job(self, job_id, states=JOB_DONE, timeout=120):
        deadline = time.time() + timeout
        while time.time() < deadline:
            job = self.get(f"/api/jobs/{job_id}").json()
            if job["state"] in states:
                return job
            time.sleep(0.1)
        raise AssertionError(f"job {job_id} not in {states} after {timeout}s: {job}")

    def ws_path(self, path):
        url = self.server.ws_url + path
        if self.token:
            url += ("&" if "?" in url else "?") + "access_token=" + self.token
        return url


def run(coro):
    return asyncio.run(coro)


async def ws_messages(url, count=None, seconds=None, send=(), max_size=2**22):
    """Connects, sends `send` (dicts), collects text messages until `count` or `seconds`."""
    out = []
    async with websockets.connect(url, max_size=max_size) as ws:
        for m in send:
            await ws.send(json.dumps(m))
        deadline = time.monotonic() + (seconds or 30)
        while time.monotonic() < deadline and (count is None or len(out) < count):
            try:
                msg = await asyncio.wait_for(ws.recv(), timeout=max(0.01, deadline - time.monotonic()))
            except asyncio.TimeoutError:
                break
            out.append(json.loads(msg) if isinstance(msg, str) else msg)
    return out


async def watch_until_done(url, timeout=120):
    """A job's events (its /events WebSocket) up to the state message that ends it; `timeout`
    is the longest wait for one message."""
    out = []
    async with websockets.connect(url) as ws:
        while True:
            m = json.loads(await asyncio.wait_for(ws.recv(), timeout))
            out.append(m)
            if m["type"] == "state" and m["job"]["state"] in JOB_DONE:
                return out


class ServerTestCase(unittest.TestCase):
    """One server for the whole class; tests use their own sessions and jobs."""

    tokens = None
    extra_args = ()

    @classmethod
    def setUpClass(cls):
        cls.server = Server(tokens=cls.tokens, extra_args=cls.extra_args).start()

    @classmethod
    def tearDownClass(cls):
        code = cls.server.stop()
        log = cls.server.log()
        cls.server.close()
        if code != 0:
            raise AssertionError(f"server exited with {code}:\n{log}")


def raw_http(port, data, timeout=5):
    """Sends raw bytes, returns what the server answered before closing (or timing out)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        try:
            s.sendall(data)
            s.shutdown(socket.SHUT_WR)  # an incomplete request ends here, not at a timeout
        except OSError:
            pass  # the server answered and closed before reading it all
        chunks = []
        try:
            while True:
                b = s.recv(65536)
                if not b:
                    break
                chunks.append(b)
        except socket.timeout:
            pass
    return b"".join(chunks)
