# shellcheck shell=bash
# The shell tests' shared prelude: sourced (`. "$(dirname "$0")/lib.sh"`) after `set -euo
# pipefail`. Runs the test in a scratch directory removed on exit, and gives:
#   check NAME COMMAND...  COMMAND must succeed, or the test stops naming NAME (with the last
#                          run's stdout and stderr, and a server's stderr);
#   run ARGS...            hexapod ARGS, stdout in out.txt, stderr in err.txt, exit code in $rc;
#   run_cmd CMD ARGS...    the same for any command (e.g. mpirun … hexapod …);
#   rows FILE              a CSV's rows, header excluded;
#   on_exit CMD ARGS...    CMD ARGS runs when the test exits, however it ends, before the scratch
#                          directory goes (later registrations run later);
#   start_server BIN ARGS  `BIN serve --port 0 --port-file port.txt ARGS` in the background, its
#                          stdout in serve.out, stderr in serve.err, pid in $server_pid; returns
#                          once port.txt is written (at most 10 s): check it;
#   stop_server            stops that server (SIGTERM, then waits; fails if it is gone already);
#                          a server still running when the test exits is stopped then;
#   finish                 the summary line, last.
# HEXAPOD names the binary (absolute once sourced). A test that runs no $HEXAPOD sets
# needs_hexapod=no before sourcing.

if [[ ${needs_hexapod:-yes} != no ]]; then
  : "${HEXAPOD:?set HEXAPOD to the hexapod binary}"
  HEXAPOD=$(realpath "$HEXAPOD")
fi
tmp=$(mktemp -d)
exit_hooks=()
on_exit() { exit_hooks+=("$(printf '%q ' "$@")"); }
# The EXIT trap: every hook (one that fails does not stop the others), then the scratch
# directory. The test's exit status stays the one it exited with.
run_exit_hooks() {
  local hook
  for hook in "${exit_hooks[@]}"; do eval "$hook" || true; done
  rm -rf "$tmp"
}
trap run_exit_hooks EXIT
cd "$tmp" || exit 1

passed=0
fail() {
  echo "FAIL: $*" >&2
  local f
  for f in out.txt err.txt serve.err; do
    if [[ -s $f ]]; then sed "s/^/  $f: /" "$f" | tail -n 40 >&2; fi
  done
  echo "$passed passed, 1 failed"
  exit 1
}
check() {
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else fail "$name"; fi
}
# shellcheck disable=SC2034  # $rc is for the test that sources this
run_cmd() {
  rc=0
  "$@" >out.txt 2>err.txt || rc=$?
}
run() { run_cmd "$HEXAPOD" "$@"; }
rows() { echo $(($(wc -l <"$1") - 1)); }

server_pid=
start_server() {
  rm -f port.txt
  "$1" serve --port 0 --port-file port.txt "${@:2}" >serve.out 2>serve.err &
  server_pid=$!
  local _
  for _ in $(seq 1 100); do [[ -s port.txt ]] && break; sleep 0.1; done
}
stop_server() {
  [[ -n $server_pid ]] || return 0
  local pid=$server_pid
  server_pid=
  kill "$pid"
  wait "$pid" || true
}
on_exit stop_server

finish() { echo "$passed passed, 0 failed"; }
