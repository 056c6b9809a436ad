#!/usr/bin/env bash
# `cmake --install` into a scratch prefix gives a binary that serves the dashboard from
# PREFIX/share/hexapod/static (what docker/Dockerfile's runtime stage ships), uPlot included.
# Usage: BUILD_DIR=build bash tests/docker/install_test.sh
set -euo pipefail

: "${BUILD_DIR:?set BUILD_DIR to the build tree}"
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
server_pid=
cleanup() {
  if [[ -n $server_pid ]]; then kill "$server_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

passed=0
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/install.log "$tmp"/serve.err; do [[ -s $f ]] && sed 's/^/  /' "$f" >&2; done
  echo "$passed passed, 1 failed"
  exit 1
}
check() {
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else fail "$name"; fi
}

prefix=$tmp/prefix
rc=0
cmake --install "$BUILD_DIR" --prefix "$prefix" >"$tmp/install.log" 2>&1 || rc=$?
check "cmake --install succeeds" test "$rc" -eq 0
check "PREFIX/bin/hexapod is installed" test -x "$prefix/bin/hexapod"
static=$prefix/share/hexapod/static
check "the dashboard is in PREFIX/share/hexapod/static" test -f "$static/index.html"
check "uPlot (static/vendor, git-ignored) is installed" \
  cmp -s "$static/vendor/uplot/uPlot.esm.js" "$root/static/vendor/uplot/uPlot.esm.js"
check "no hidden files are installed" test -z "$(find "$static" -name '.*')"
check "every source file of static/ is installed" \
  test "$(cd "$root/static" && find . -type f ! -name '.*' | sort)" = "$(cd "$static" && find . -type f | sort)"
check "the installed binary runs" "$prefix/bin/hexapod" --version

# A marker only in the installed copy: the page served must be that one, not the source tree's.
echo '<!-- installed copy -->' >>"$static/index.html"
"$prefix/bin/hexapod" serve --port 0 --port-file "$tmp/port" --data "$tmp/data" \
  >"$tmp/serve.out" 2>"$tmp/serve.err" &
server_pid=$!
for _ in $(seq 1 100); do [[ -s $tmp/port ]] && break; sleep 0.1; done
check "the installed server starts" test -s "$tmp/port"
check "it logs the installed static root" grep -q "static=\"$static\"" "$tmp/serve.err"
get() {  # get PATH OUT: HTTP status on stdout, body in OUT
  python3 - "$(cat "$tmp/port")" "$1" "$2" <<'PY'
import sys, urllib.request, urllib.error
port, path, out = sys.argv[1:]
try:
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=10) as r:
        status, body = r.status, r.read()
except urllib.error.HTTPError as e:
    status, body = e.code, e.read()
open(out, "wb").write(body)
print(status)
PY
}
check "GET / is 200" test "$(get / "$tmp/index.html")" = 200
check "GET / is the installed index.html" grep -q '<!-- installed copy -->' "$tmp/index.html"
check "GET /vendor/uplot/uPlot.esm.js is 200" \
  test "$(get /vendor/uplot/uPlot.esm.js "$tmp/uplot.js")" = 200
check "uPlot is served whole" cmp -s "$tmp/uplot.js" "$static/vendor/uplot/uPlot.esm.js"
check "GET /api/health is 200" test "$(get /api/health "$tmp/health.json")" = 200
kill "$server_pid"
wait "$server_pid" || true
server_pid=
echo "$passed passed, 0 failed"
