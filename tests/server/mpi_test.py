"""The server hands sweep and evolve jobs to an MPI launch (`hexapod serve --mpi-launch`,
docs/cluster.md): through the real REST API, a job on 3 ranks of OpenMPI's mpirun (on this
machine: --oversubscribe, --allow-run-as-root) gives the in-process job's result and artifacts,
reports progress, can be cancelled (the launch ends, the checkpoint stays), names a worker rank
that died, and resumes on MPI after a server restart. Bad configurations are refused at start."""

import atexit
import glob
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import openapi_check
from harness import HEXAPOD, Client, Server, TESTDATA, run, watch_until_done

LAUNCH = "mpirun --allow-run-as-root --oversubscribe -np 3"
PIDS = tempfile.mkdtemp(prefix="hexapod-mpi-pids-")
atexit.register(shutil.rmtree, PIDS, True)
os.environ["HEXAPOD_MPI_PID_DIR"] = PIDS  # every rank of every launch writes rank-N.pid here

# Two started joints (one from an uploaded model), sep-CMA-ES, short stands.
EVOLVE = {"kind": "evolve", "task": "stand", "optimizer": "cmaes", "joints": ["leg1.hip1", "leg2.knee"],
          "population": 8, "generations": 6, "seconds": 1, "seed": 2, "checkpoint_every": 1,
          "stop_at_target": False}
SWEEP = {"kind": "sweep", "kp": {"start": 1, "stop": 10, "step": 1},
         "ki": {"start": 0.5, "stop": 5, "step": 0.5}, "seconds": 2}


def upload_model(c):
    with open(os.path.join(TESTDATA, "leg1_hip1_lcnn.json")) as f:
        r = c.post("/api/models", json.load(f))
    assert r.status_code == 201, r.text
    return r.json()["id"]


def finished(c, spec, timeout=300):
    r = c.post("/api/jobs", spec)
    assert r.status_code == 202, r.text
    return c.wait_job(r.json()["id"], timeout=timeout)


def artifact(c, job, name):
    r = c.get(f"/api/jobs/{job['id']}/artifacts/{name}")
    assert r.status_code == 200, (name, r.status_code)
    return r.content


def without_wall(doc):
    doc = dict(doc)
    doc.pop("wall_s", None)
    doc.pop("timing", None)
    return doc


def launches_of(job_dir):
    """Processes (the launcher or a rank) whose command line names the job's directory."""
    found = []
    for cmdline in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            with open(cmdline, "rb") as f:
                if job_dir.encode() in f.read():
                    found.append(cmdline.split("/")[2])
        except OSError:
            pass
    return found


class MpiJobTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.plain = Server().start()
        cls.mpi = Server(extra_args=["--mpi-launch", LAUNCH]).start()

    @classmethod
    def tearDownClass(cls):
        logs = {}
        for s in (cls.plain, cls.mpi):
            code = s.stop()
            logs[code] = s.log()
            s.close()
        for code, log in logs.items():
            if code != 0:
                raise AssertionError(f"a server exited with {code}:\n{log}")

    def spec_with_model(self, c):
        return {**EVOLVE, "init": [f"model:{upload_model(c)}"]}

    def test_evolve_job_on_mpi_equals_the_in_process_job(self):
        p, m = Client(self.plain), Client(self.mpi)
        ref = finished(p, self.spec_with_model(p))
        self.assertEqual(ref["state"], "succeeded", ref)

        spec = self.spec_with_model(m)
        job = m.post("/api/jobs", spec).json()
        msgs = run(watch_until_done(m.ws_path(f"/api/jobs/{job['id']}/events"), timeout=300))
        for msg in msgs:
            openapi_check.validate("ws_job_message.json", msg)
        done = msgs[-1]["job"]
        self.assertEqual(done["state"], "succeeded", done)
        # The child's progress lines became the job's progress (its generations, between 0 and 1).
        progress = [(msg["progress"], msg["message"]) for msg in msgs if msg["type"] == "progress"]
        within = {m for f, m in progress if 0 < f < 1 and not m.startswith("starting on MPI")}
        self.assertGreaterEqual(len(within), 2, progress)

        # The same result (but for the model ids the specs name) and the same artifacts, plus
        # the launch's log.
        result = m.get(f"/api/jobs/{job['id']}/result").json()
        ref_result = p.get(f"/api/jobs/{ref['id']}/result").json()
        self.assertEqual(result["job"]["spec"]["init"], spec["init"])
        for r in (result, ref_result):
            r["job"]["spec"].pop("init")
        self.assertEqual(without_wall(result), without_wall(ref_result))
        names = [a["name"] for a in done["artifacts"]]
        self.assertEqual(names, [a["name"] for a in ref["artifacts"]] + ["mpi.log"])
        log = [a for a in done["artifacts"] if a["name"] == "mpi.log"][0]
        self.assertEqual((log["role"], log["content_type"]), ("log", "text/plain"))
        launch_log = artifact(m, done, "mpi.log")
        self.assertIn(b"$ " + shutil.which("mpirun").encode(), launch_log)
        self.assertIn(b"running the evolve job on 2 MPI worker ranks", launch_log)
        for a in ref["artifacts"]:
            mine, theirs = artifact(m, done, a["name"]), artifact(p, ref, a["name"])
            if a["name"] in ("summary.json", "checkpoint.json", "result.json"):
                mine, theirs = json.loads(mine), json.loads(theirs)
                if a["name"] == "result.json":
                    for r in (mine, theirs):
                        r["job"]["spec"].pop("init")
                self.assertEqual(without_wall(mine), without_wall(theirs), a["name"])
            else:
                self.assertEqual(mine, theirs, a["name"])
        # The evolved networks are stored models, as for an in-process job.
        self.assertEqual(len(done["models"]), 2)

    def test_sweep_job_on_mpi_equals_the_in_process_job(self):
        p, m = Client(self.plain), Client(self.mpi)
        ref, done = finished(p, SWEEP), finished(m, SWEEP)
        self.assertEqual(done["state"], "succeeded", done)
        result = m.get(f"/api/jobs/{done['id']}/result").json()
        self.assertEqual(result["pairs"], 100)
        self.assertEqual(without_wall(result),
                         without_wall(p.get(f"/api/jobs/{ref['id']}/result").json()))
        self.assertEqual(artifact(m, done, "sweep.csv"), artifact(p, ref, "sweep.csv"))
        self.assertEqual(artifact(m, done, "sweep.png"), artifact(p, ref, "sweep.png"))

    def test_other_kinds_stay_in_the_server(self):
        m = Client(self.mpi)
        done = finished(m, {"kind": "simulate", "seconds": 1})
        self.assertEqual(done["state"], "succeeded", done)
        self.assertNotIn("mpi.log", [a["name"] for a in done["artifacts"]])

    def test_cancel_ends_the_launch_and_keeps_the_checkpoint(self):
        m = Client(self.mpi)
        job = m.post("/api/jobs", {**EVOLVE, "generations": 2000}).json()
        job_dir = os.path.join(self.mpi.data_dir, "jobs", job["id"])
        deadline = time.time() + 120
        while time.time() < deadline and not os.path.exists(os.path.join(job_dir, "checkpoint.json")):
            time.sleep(0.05)
        self.assertTrue(launches_of(job_dir), "the launch runs")
        self.assertEqual(m.post(f"/api/jobs/{job['id']}/cancel").status_code, 200)
        done = m.wait_job(job["id"], timeout=60)
        self.assertEqual(done["state"], "cancelled", done)
        self.assertEqual(launches_of(job_dir), [], "no launcher or rank is left")
        with open(os.path.join(job_dir, "checkpoint.json")) as f:
            self.assertGreaterEqual(json.load(f)["generation"], 1)

    def test_a_dead_worker_fails_the_job_naming_the_rank(self):
        m = Client(self.mpi)
        for f in glob.glob(os.path.join(PIDS, "*.pid")):
            os.remove(f)
        job = m.post("/api/jobs", {**EVOLVE, "generations": 2000}).json()
        job_dir = os.path.join(self.mpi.data_dir, "jobs", job["id"])
        pid_file = os.path.join(PIDS, "rank-2.pid")
        deadline = time.time() + 120
        while time.time() < deadline and not (
                os.path.exists(pid_file) and os.path.exists(os.path.join(job_dir, "checkpoint.json"))):
            time.sleep(0.05)
        with open(pid_file) as f:
            victim = int(f.read().split()[0])
        os.kill(victim, signal.SIGKILL)
        done = m.wait_job(job["id"], timeout=60)
        self.assertEqual(done["state"], "failed", done)
        self.assertIn(f"worker rank 2 (pid {victim} on ", done["error"])
        self.assertIn("died", done["error"])
        self.assertEqual(launches_of(job_dir), [], "no launcher or rank is left")

    def test_a_restart_resumes_the_launch_from_its_checkpoint(self):
        p = Client(self.plain)
        spec = {**EVOLVE, "generations": 14, "seed": 7}
        ref = finished(p, spec)
        server = Server(extra_args=["--mpi-launch", LAUNCH]).start()
        try:
            c = Client(server)
            job = c.post("/api/jobs", spec).json()
            checkpoint = os.path.join(server.data_dir, "jobs", job["id"], "checkpoint.json")

            def generation():
                try:
                    with open(checkpoint) as f:
                        return json.load(f)["generation"]
                except (FileNotFoundError, json.JSONDecodeError):
                    return 0

            deadline = time.time() + 120
            while generation() < 3 and time.time() < deadline:
                time.sleep(0.05)
            self.assertEqual(server.stop(signal.SIGTERM), 0, server.log())
            at = generation()
            self.assertGreaterEqual(at, 3)
            self.assertLess(at, spec["generations"], "stopped before the end")
            server.start()
            c = Client(server)
            done = c.wait_job(job["id"], timeout=300)
            self.assertEqual(done["state"], "succeeded", done)
            self.assertEqual(artifact(c, done, "history.csv"), artifact(p, ref, "history.csv"))
            self.assertIn(b"--resume", artifact(c, done, "mpi.log"), "the second launch resumed")
        finally:
            server.close()


class MpiConfigTest(unittest.TestCase):
    def refused(self, *args):
        with tempfile.TemporaryDirectory() as data:
            r = subprocess.run([HEXAPOD, "serve", "--port", "0", "--data", data] + list(args),
                               capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2, r.stderr)
        return r.stderr

    def test_bad_configurations_are_refused_at_start(self):
        self.assertIn("--mpi-launch: 'no-such-mpirun' is not an executable program on PATH",
                      self.refused("--mpi-launch", "no-such-mpirun -np 3"))
        self.assertIn("--mpi-hostfile /no/such/hosts: cannot read it",
                      self.refused("--mpi-launch", LAUNCH, "--mpi-hostfile", "/no/such/hosts"))
        self.assertIn("--mpi-hostfile needs --mpi-launch", self.refused("--mpi-hostfile", "/etc/hosts"))
        self.assertIn("unterminated", self.refused("--mpi-launch", "mpirun -np '3"))


if __name__ == "__main__":
    unittest.main(verbosity=2)
