"""The walkthrough in docs/api.md stays true: its end-to-end script runs against a real server."""

import os
import subprocess
import tempfile
import unittest

from harness import SOURCE_DIR, ServerTestCase


class EvolveScriptTest(ServerTestCase):
    def test_evolve_job_script(self):
        script = os.path.join(SOURCE_DIR, "docs", "examples", "api", "evolve_job.py")
        with tempfile.TemporaryDirectory() as tmp:
            picture = os.path.join(tmp, "evolve.png")
            r = subprocess.run(["/usr/bin/python3", script, "--url", self.server.url,
                                "--out", picture], capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("succeeded", r.stdout)
            self.assertIn("100 % of seeds below", r.stdout, "CMA-ES solves Rastrigin n=2")
            with open(picture, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")


if __name__ == "__main__":
    unittest.main(verbosity=2)
