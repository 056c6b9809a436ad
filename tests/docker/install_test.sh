#!/usr/bin/env bash
# `cmake --install` into a scratch prefix gives a binary that serves the dashboard from
# PREFIX/share/hexapod/static (what docker/Dockerfile's runtime stage ships), uPlot included.
# Usage: BUILD_DIR=build bash tests/docker/install_test.sh
set -euo pipefail

: "${BUILD_DIR:?set BUILD_DIR to the build tree}"
BUILD_DIR=$(realpath "$BUILD_DIR")  # the prelude moves into a scratch directory
root=$(cd "$(dirname "$0")/../.." && pwd)
needs_hexapod=no  # the installed copy is the one under test
. "$(dirname "$0")/../cli/lib.sh"

prefix=$tmp/prefix
run_cmd cmake --install "$BUILD_DIR" --prefix "$prefix"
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
start_server "$prefix/bin/hexapod" --data "$tmp/data"
check "the installed server starts" test -s port.txt
check "it logs the installed static root" grep -q "static=\"$static\"" serve.err
get() {  # get PATH OUT: HTTP status on stdout, body in OUT
  python3 - "$(cat port.txt)" "$1" "$2" <<'PY'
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
stop_server
finish
