#!/usr/bin/env bash
# docker/: the Dockerfile lints clean with dockerfilelint (tools/node), the linter does catch a
# bad Dockerfile (so a silent no-op cannot pass), and the shell scripts parse.
# Usage: bash tests/docker/lint_test.sh
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
lint=$root/tools/node/node_modules/.bin/dockerfilelint
needs_hexapod=no
. "$(dirname "$0")/../cli/lib.sh"

check "dockerfilelint is installed (.ci/install-deps)" test -x "$lint"
run_cmd "$lint" "$root/docker/Dockerfile"
check "docker/Dockerfile: dockerfilelint exits 0" test "$rc" -eq 0
check "docker/Dockerfile: no issues" grep -q 'Issues: None found' out.txt

# An untagged base and an apt-get install without -y: the linter must flag both.
printf 'FROM debian\nRUN apt-get update && apt-get install curl\n' >Dockerfile
run_cmd "$lint" Dockerfile
check "a bad Dockerfile fails the lint" test "$rc" -ne 0
check "the lint names the missing tag" grep -q 'Base Image Missing' out.txt

for f in docker/entrypoint.sh; do
  check "$f parses (sh -n)" sh -n "$root/$f"
done
for f in docker/buildah-check.sh; do
  check "$f parses (bash -n)" bash -n "$root/$f"
done
finish
