"""docker/compose.yaml against docker/Dockerfile and `hexapod serve`, without a Docker engine.

The compose file's structure (python3-yaml), that it and the Dockerfile agree (port, data
volume, tokens secret path, environment defaults), that every serve option they pass exists,
and what docker/entrypoint.sh turns a container's command and environment into (a stub
`hexapod` on PATH prints its arguments).
Usage: HEXAPOD=path/to/hexapod python3 tests/docker/compose_test.py
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import unittest

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DOCKER = os.path.join(ROOT, "docker")
ENTRYPOINT = os.path.join(DOCKER, "entrypoint.sh")


def dockerfile_instructions(path):
    """(INSTRUCTION, arguments) pairs, comments dropped and continuation lines joined."""
    out, pending = [], ""
    with open(path, encoding="utf-8") as f:
        lines = f.readlines()
    for line in lines:
        stripped = line.strip()
        if not pending and (not stripped or stripped.startswith("#")):
            continue
        if stripped.startswith("#"):  # a comment inside a continued instruction
            continue
        if stripped.endswith("\\"):
            pending += stripped[:-1] + " "
            continue
        text = pending + stripped
        pending = ""
        word, _, rest = text.partition(" ")
        out.append((word.upper(), rest.strip()))
    return out


def runtime_stage(instructions):
    """The instructions of the last stage (what the image is)."""
    last = max(i for i, (word, _) in enumerate(instructions) if word == "FROM")
    return instructions[last:]


def env_defaults(stage):
    env = {}
    for word, rest in stage:
        if word == "ENV":
            for item in shlex.split(rest):
                key, _, value = item.partition("=")
                env[key] = value
    return env


def memory_bytes(text):
    units = {"b": 1, "k": 2**10, "m": 2**20, "g": 2**30}
    match = re.fullmatch(r"(\d+(?:\.\d+)?)([bkmg])?b?", str(text).lower())
    if not match:
        raise ValueError(f"not a memory size: {text!r}")
    return float(match.group(1)) * units[match.group(2) or "b"]


class ComposeFile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(os.path.join(DOCKER, "compose.yaml"), encoding="utf-8") as f:
            cls.compose = yaml.safe_load(f)
        cls.service = cls.compose["services"]["hexapod"]
        cls.stage = runtime_stage(dockerfile_instructions(os.path.join(DOCKER, "Dockerfile")))
        cls.env = env_defaults(cls.stage)

    def one(self, word):
        found = [rest for w, rest in self.stage if w == word]
        self.assertEqual(len(found), 1, f"one {word} in the runtime stage")
        return found[0]

    def test_only_known_top_level_keys(self):
        self.assertLessEqual(set(self.compose), {"name", "services", "secrets", "volumes"})
        self.assertEqual(list(self.compose["services"]), ["hexapod"])

    def test_build_points_at_the_dockerfile_and_the_project_root(self):
        build = self.service["build"]
        context = os.path.normpath(os.path.join(DOCKER, build["context"]))
        self.assertEqual(context, ROOT)
        self.assertTrue(os.path.isfile(os.path.join(context, build["dockerfile"])))

    def test_port_matches_expose_and_the_servers_port(self):
        ports = self.service["ports"]
        self.assertEqual(len(ports), 1)
        host, container = str(ports[0]).rsplit(":", 1)
        self.assertEqual(container, self.one("EXPOSE"))
        self.assertEqual(container, self.env["HEXAPOD_PORT"])
        self.assertEqual(host.split(":")[-1], "8080")

    def test_data_is_a_named_volume_at_the_images_volume(self):
        volumes = self.service["volumes"]
        self.assertEqual(len(volumes), 1)
        name, target = volumes[0].split(":")
        self.assertIn(name, self.compose["volumes"], "a named volume, declared at the top")
        self.assertFalse(name.startswith((".", "/")), "not a bind mount")
        self.assertEqual(f'["{target}"]', self.one("VOLUME"))

    def test_tokens_come_from_a_file_secret_where_the_image_reads_them(self):
        self.assertEqual(self.service["secrets"], ["hexapod_tokens"])
        secret = self.compose["secrets"]["hexapod_tokens"]
        self.assertEqual(secret["file"], "./tokens.txt")
        self.assertEqual(self.env["HEXAPOD_TOKENS"], "/run/secrets/hexapod_tokens")
        with open(os.path.join(DOCKER, ".gitignore"), encoding="utf-8") as f:
            self.assertIn("tokens.txt", f.read().split(), "real tokens are never committed")

    def test_restart_and_resource_limits(self):
        self.assertEqual(self.service["restart"], "unless-stopped")
        limits = self.service["deploy"]["resources"]["limits"]
        self.assertGreater(float(limits["cpus"]), 0)
        # 50 sessions at ~3.1 MB each plus llvmpipe's ~80 MB must fit (docs/performance.md).
        self.assertGreaterEqual(memory_bytes(limits["memory"]), 10e6 + 80e6 + 50 * 3.1e6)
        reserved = self.service["deploy"]["resources"]["reservations"]["memory"]
        self.assertLess(memory_bytes(reserved), memory_bytes(limits["memory"]))

    def test_environment_repeats_the_images_defaults_and_the_entrypoint_reads_it(self):
        env = self.service["environment"]
        with open(ENTRYPOINT, encoding="utf-8") as f:
            read = set(re.findall(r"\$\{(HEXAPOD_[A-Z_]+)", f.read()))
        for key, value in env.items():
            self.assertIn(key, read, f"{key}: the entrypoint does not read it")
            self.assertEqual(str(value), self.env[key], f"{key}: differs from the Dockerfile")
        self.assertEqual(self.env["LP_NUM_THREADS"], "0")

    def test_command_options_exist_in_serve(self):
        command = self.service["command"]
        self.assertEqual(command[0], "serve")
        serve_help = subprocess.run([os.environ["HEXAPOD"], "serve", "--help"], check=True,
                                    capture_output=True, text=True).stdout
        with open(ENTRYPOINT, encoding="utf-8") as f:
            entry_options = re.findall(r"given (--[a-z-]+)", f.read())
        self.assertGreater(len(entry_options), 5)
        for option in [a for a in command if a.startswith("--")] + entry_options:
            self.assertRegex(serve_help, rf"\s{re.escape(option)}\b", option)

    def test_image_runs_unprivileged_with_a_health_check(self):
        user = self.one("USER")
        self.assertNotIn(user.split(":")[0], ("root", "0"))
        health = self.one("HEALTHCHECK")
        self.assertIn("/api/health", health)
        self.assertIn("${HEXAPOD_PORT}", health)
        self.assertEqual(self.one("ENTRYPOINT"), '["/usr/local/bin/hexapod-entrypoint"]')
        self.assertIn("cap_drop", self.service)

    def test_build_stage_uses_the_one_dependency_script(self):
        everything = dockerfile_instructions(os.path.join(DOCKER, "Dockerfile"))
        runs = [rest for word, rest in everything if word == "RUN"]
        self.assertTrue(any("HEXAPOD_DEPS=build ./.ci/install-deps" in r for r in runs))
        self.assertTrue(any("cmake --install" in r for r in runs))
        copies = [rest for word, rest in self.stage if word == "COPY"]
        self.assertIn("--from=build /opt/hexapod/ /usr/local/", copies)
        runtime_runs = " ".join(rest for word, rest in self.stage if word == "RUN")
        self.assertNotIn("-dev", runtime_runs, "no development packages at runtime")


class Entrypoint(unittest.TestCase):
    """docker/entrypoint.sh with a stub hexapod that prints its arguments, one per line."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.bin = os.path.join(self.tmp.name, "bin")
        os.mkdir(self.bin)
        stub = os.path.join(self.bin, "hexapod")
        with open(stub, "w", encoding="utf-8") as f:
            f.write('#!/bin/sh\nfor a in "$@"; do printf "%s\\n" "$a"; done\n')
        os.chmod(stub, 0o755)
        self.tokens = os.path.join(self.tmp.name, "tokens.txt")
        with open(self.tokens, "w", encoding="utf-8") as f:
            f.write("t teacher abcdefghijklmnop\n")

    def tearDown(self):
        self.tmp.cleanup()

    def run_entrypoint(self, *args, env=None, prefix=(), script=ENTRYPOINT):
        full_env = {"PATH": self.bin + ":/usr/bin:/bin", "HEXAPOD_TOKENS": self.tokens}
        full_env.update(env or {})
        return subprocess.run([*prefix, "/bin/sh", script, *args], env=full_env,
                              capture_output=True, text=True, timeout=30)

    def args(self, *args, env=None):
        r = self.run_entrypoint(*args, env=env)
        self.assertEqual(r.returncode, 0, r.stderr)
        return r.stdout.splitlines()

    def test_serve_gets_the_container_defaults(self):
        self.assertEqual(self.args(), [
            "serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", "--threads", "2",
            "--job-workers", "1", "--job-threads", "1", "--max-sessions", "50",
            "--tokens", self.tokens])

    def test_environment_sets_the_counts(self):
        got = self.args("serve", env={"HEXAPOD_JOB_WORKERS": "3", "HEXAPOD_JOB_THREADS": "4",
                                      "HEXAPOD_PORT": "9000"})
        self.assertEqual(got[got.index("--job-workers") + 1], "3")
        self.assertEqual(got[got.index("--job-threads") + 1], "4")
        self.assertEqual(got[got.index("--port") + 1], "9000")

    def test_options_on_the_command_line_win_and_are_not_repeated(self):
        got = self.args("serve", "--port", "9001", "--job-workers=2", "--max-sessions-per-student",
                        "3")
        self.assertEqual(got.count("--port"), 1)
        self.assertEqual(got[got.index("--port") + 1], "9001")
        self.assertIn("--job-workers=2", got)
        self.assertNotIn("--job-workers", got)
        self.assertEqual(got[1:4], ["--port", "9001", "--job-workers=2"])

    def test_other_commands_pass_through_unchanged(self):
        self.assertEqual(self.args("tokens", "--students", "30", "--teacher", "ms lee"),
                         ["tokens", "--students", "30", "--teacher", "ms lee"])

    def test_insecure_means_no_tokens(self):
        got = self.args("serve", "--insecure", env={"HEXAPOD_TOKENS": "/nonexistent"})
        self.assertNotIn("--tokens", got)

    def test_a_missing_tokens_file_stops_with_advice(self):
        r = self.run_entrypoint(env={"HEXAPOD_TOKENS": "/nonexistent/tokens"})
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stdout, "", "hexapod was not started")
        self.assertIn("cannot read the tokens file /nonexistent/tokens", r.stderr)
        self.assertIn("hexapod tokens --students 30 --teacher NAME", r.stderr)

    def test_an_unreadable_tokens_file_says_to_change_its_owner(self):
        os.chmod(self.tokens, 0o600)
        os.chmod(self.tmp.name, 0o755)
        os.chmod(self.bin, 0o755)
        # As root every file is readable: drop to nobody as the container's user would be.
        prefix = (["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
                  if os.geteuid() == 0 else [])
        if not prefix:
            os.chmod(self.tokens, 0)
        # A copy the other user can read wherever the source tree is.
        script = os.path.join(self.tmp.name, "entrypoint.sh")
        shutil.copy(ENTRYPOINT, script)
        os.chmod(script, 0o755)
        r = self.run_entrypoint(prefix=prefix, script=script)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("It exists: make it readable by this uid", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
