#!/bin/sh
# The image's entrypoint. `serve` (the default command) gets the container's settings unless the
# command line names them: listen on every interface at HEXAPOD_PORT, data in /data (the volume),
# tokens from HEXAPOD_TOKENS (compose's secret), I/O threads, job workers and threads per job from
# HEXAPOD_* (sized for a small host in the Dockerfile). Any other command runs as `hexapod ARGS`,
# e.g. `docker run --rm IMAGE tokens --students 30 --teacher ms_lee`.
set -eu

if [ "${1:-serve}" != serve ]; then
  exec hexapod "$@"
fi
[ $# -gt 0 ] && shift

given() {  # given OPTION ARGS...: is OPTION among ARGS (as "--opt value" or "--opt=value")?
  opt=$1
  shift
  for arg in "$@"; do
    case $arg in "$opt" | "$opt"=*) return 0 ;; esac
  done
  return 1
}

given --host "$@" || set -- "$@" --host 0.0.0.0
given --port "$@" || set -- "$@" --port "${HEXAPOD_PORT:-8080}"
given --data "$@" || set -- "$@" --data /data
given --threads "$@" || set -- "$@" --threads "${HEXAPOD_THREADS:-2}"
given --job-workers "$@" || set -- "$@" --job-workers "${HEXAPOD_JOB_WORKERS:-1}"
given --job-threads "$@" || set -- "$@" --job-threads "${HEXAPOD_JOB_THREADS:-1}"
given --max-sessions "$@" || set -- "$@" --max-sessions "${HEXAPOD_MAX_SESSIONS:-50}"

# No tokens means no authentication, which the server allows off loopback only with --insecure.
if ! given --tokens "$@" && ! given --insecure "$@"; then
  tokens=${HEXAPOD_TOKENS:-/run/secrets/hexapod_tokens}
  if [ ! -r "$tokens" ]; then
    echo "hexapod-entrypoint: cannot read the tokens file $tokens as uid $(id -u)." >&2
    if [ -e "$tokens" ]; then
      echo "  It exists: make it readable by this uid, e.g. sudo chown $(id -u) tokens.txt" >&2
    else
      echo "  Make one with 'hexapod tokens --students 30 --teacher NAME' and pass it as the" >&2
      echo "  hexapod_tokens secret (docker/compose.yaml, docs/teaching.md)." >&2
    fi
    exit 2
  fi
  set -- "$@" --tokens "$tokens"
fi
exec hexapod serve "$@"
