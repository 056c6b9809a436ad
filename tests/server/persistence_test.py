"""A restart with the same data directory keeps sessions, jobs, models and results; a kill -9
during a running job neither loses it nor changes its result."""

import json
import os
import signal
import time
import unittest

from harness import Client, Server, TESTDATA


class RestartTest(unittest.TestCase):
    def test_graceful_restart_keeps_everything(self):
        server = Server().start()
        try:
            c = Client(server)
            s = c.post("/api/sessions", {"name": "kept", "seed": 3}).json()
            with open(os.path.join(TESTDATA, "leg1_hip1_lcnn.json")) as f:
                model = c.post("/api/models", json.load(f)).json()
            job = c.post("/api/jobs", {"kind": "simulate", "seconds": 1}).json()
            done = c.wait_job(job["id"])
            self.assertEqual(done["state"], "succeeded")
            result = c.get(f"/api/jobs/{job['id']}/result").json()
            self.assertEqual(server.stop(signal.SIGTERM), 0, server.log())
            self.assertIn("event=stopped", server.log())

            server.start()
            c = Client(server)
            sessions = c.get("/api/sessions").json()["sessions"]
            kept = [x for x in sessions if x["id"] == s["id"]]
            self.assertEqual(len(kept), 1)
            self.assertEqual(kept[0]["config"]["seed"], 3)
            self.assertEqual(kept[0]["state"]["status"], "paused", "restored sessions wait")
            self.assertEqual(c.get(f"/api/models/{model['id']}").json()["sha256"], model["sha256"])
            self.assertEqual(c.get(f"/api/jobs/{job['id']}").json()["state"], "succeeded")
            self.assertEqual(c.get(f"/api/jobs/{job['id']}/result").json(), result)
            for a in done["artifacts"]:
                self.assertEqual(
                    c.get(f"/api/jobs/{job['id']}/artifacts/{a['name']}").status_code, 200)
        finally:
            server.close()

    def test_kill_9_during_a_running_job(self):
        spec = {"kind": "evolve", "problem": "rastrigin", "dims": 10, "a": 10,
                "optimizer": "cmaes", "generations": 3000, "seeds": {"first": 1, "last": 12}}
        # The reference: the same spec, uninterrupted.
        reference = Server().start()
        try:
            c = Client(reference)
            ref = c.wait_job(c.post("/api/jobs", spec).json()["id"], timeout=600)
            self.assertEqual(ref["state"], "succeeded", ref)
            ref_result = c.get(f"/api/jobs/{ref['id']}/result").json()
        finally:
            reference.close()

        server = Server().start()
        try:
            c = Client(server)
            job = c.post("/api/jobs", spec).json()
            c.wait_job(job["id"], states=("running",), timeout=60)
            time.sleep(0.5)
            server.kill9()
            server.start()
            c = Client(server)
            after = c.get(f"/api/jobs/{job['id']}").json()
            self.assertIn(after["state"], ("queued", "running", "succeeded"), after)
            done = c.wait_job(job["id"], timeout=600)
            self.assertEqual(done["state"], "succeeded", done)
            result = c.get(f"/api/jobs/{job['id']}/result").json()
            result.pop("timing", None)
            ref_result.pop("timing", None)
            self.assertEqual(result, ref_result, "the rerun gives the uninterrupted result")
        finally:
            server.close()

    def test_kill_9_during_a_robot_evolution_resumes_from_its_checkpoint(self):
        # Two joints standing, a checkpoint every 2 generations (about 0.1 s each here): killed
        # once the checkpoint has 10, well before the end.
        spec = {"kind": "evolve", "task": "stand", "joints": ["leg1.hip1", "leg1.hip2"],
                "seconds": 2, "generations": 60, "checkpoint_every": 2, "seed": 5,
                "stop_at_target": False, "picture": False}
        reference = Server().start()
        try:
            c = Client(reference)
            ref = c.wait_job(c.post("/api/jobs", spec).json()["id"], timeout=600)
            self.assertEqual(ref["state"], "succeeded", ref)
            ref_history = c.get(f"/api/jobs/{ref['id']}/artifacts/history.csv").content
            ref_model = c.get(f"/api/jobs/{ref['id']}/artifacts/leg1.hip1.json").content
            ref_result = c.get(f"/api/jobs/{ref['id']}/result").json()
        finally:
            reference.close()

        server = Server().start()
        try:
            c = Client(server)
            job = c.post("/api/jobs", spec).json()
            checkpoint = os.path.join(server.data_dir, "jobs", job["id"], "checkpoint.json")

            def checkpointed():  # the checkpoint's generation; it is replaced atomically
                try:
                    with open(checkpoint) as f:
                        return json.load(f)["generation"]
                except FileNotFoundError:
                    return 0

            deadline = time.time() + 300
            while checkpointed() < 10 and time.time() < deadline:
                time.sleep(0.02)
            server.kill9()
            generation = checkpointed()
            self.assertGreaterEqual(generation, 10, "no checkpoint: " + server.log())
            self.assertLess(generation, spec["generations"], "killed before the end")

            server.start()
            c = Client(server)
            # Every progress message of the resumed session says where it continued from.
            resumed = f"(resumed at generation {generation})"
            seen = []
            deadline = time.time() + 600
            while time.time() < deadline:
                now = c.get(f"/api/jobs/{job['id']}").json()
                seen.append(now["message"])
                if resumed in now["message"] or now["state"] in ("succeeded", "failed"):
                    break
                time.sleep(0.05)
            self.assertTrue(any(resumed in m for m in seen), seen[-5:])
            done = c.wait_job(job["id"], timeout=600)
            self.assertEqual(done["state"], "succeeded", done)
            history = c.get(f"/api/jobs/{job['id']}/artifacts/history.csv").content
            self.assertEqual(history, ref_history, "the resumed run ends as the uninterrupted one")
            self.assertEqual(c.get(f"/api/jobs/{job['id']}/artifacts/leg1.hip1.json").content,
                             ref_model)
            result = c.get(f"/api/jobs/{job['id']}/result").json()
            for r in (result, ref_result):
                r.pop("timing", None)
            self.assertEqual(result, ref_result)
            # The evolved models are in the model library, by joint.
            joints = sorted(c.get(f"/api/models/{m}").json()["joint"] for m in done["models"])
            self.assertEqual(joints, ["leg1.hip1", "leg1.hip2"])
        finally:
            server.close()


if __name__ == "__main__":
    unittest.main(verbosity=2)
