# The shell tests' shared prelude: sourced (`. "$(dirname "$0")/lib.sh"`) after `set -euo
# pipefail`. Runs the test in a scratch directory removed on exit, and gives:
#   check NAME COMMAND...  COMMAND must succeed, or the test stops naming NAME (with the last
#                          run's stdout and stderr);
#   run ARGS...            hexapod ARGS, stdout in out.txt, stderr in err.txt, exit code in $rc;
#   run_cmd CMD ARGS...    the same for any command (e.g. mpirun … hexapod …);
#   rows FILE              a CSV's rows, header excluded;
#   finish                 the summary line, last.
# HEXAPOD names the binary (absolute once sourced).

: "${HEXAPOD:?set HEXAPOD to the hexapod binary}"
HEXAPOD=$(realpath "$HEXAPOD")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

passed=0
fail() {
  echo "FAIL: $*" >&2
  local f
  for f in out.txt err.txt; do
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
run_cmd() {
  rc=0
  "$@" >out.txt 2>err.txt || rc=$?
}
run() { run_cmd "$HEXAPOD" "$@"; }
rows() { echo $(($(wc -l <"$1") - 1)); }
finish() { echo "$passed passed, 0 failed"; }
