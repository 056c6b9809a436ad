#!/usr/bin/env bash
# Builds docker/Dockerfile and checks the image without a Docker engine, with Debian's buildah
# (vfs storage, chroot isolation) on a Debian 12 base this script makes with debootstrap:
#   1. base     debootstrap --variant=minbase bookworm, imported as localhost/hexapod-base:bookworm
#   2. build    buildah build -f docker/Dockerfile (both stages on that base), nice -n 19
#   3. image    user, volume, port, healthcheck, env; no missing library, no compiler, no -dev
#   4. serve    the image's entrypoint with a tokens file from the image's own `hexapod tokens`
#               mounted as the compose secret and a host directory as /data; then /api/health,
#               the HEALTHCHECK command, the dashboard, 401 without a token, a student's session
#               (state, a step, a rendered frame, its CSV), the teacher's LCNN swapped into it,
#               a sweep job with its gnuplot picture, a live backup (docs/teaching.md's command),
#               a graceful stop (SIGTERM), a restart on the same data that still has it all, the
#               backup restored into a fresh data directory; the server benchmark inside.
# It takes 15-60 min (the build stage compiles the project), so CI does not run it.
# Usage: docker/buildah-check.sh [--no-build] [--clean]
#   --no-build  check the image the last run built      --clean  delete WORK afterwards
#   WORK (default /var/tmp/hexapod-buildah): storage, base rootfs, logs; PORT (default 18080)
#   JOBS (default 2): compile jobs in the build stage; CONTEXT (default: this checkout): the
#   source tree to build, e.g. an export of one commit; DOCKERFILE (default:
#   CONTEXT/docker/Dockerfile); HOST_CA (default: $NODE_EXTRA_CA_CERTS):
#   a CA bundle the build stage's npm must trust, on a network behind a TLS-inspecting proxy
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
context=$(cd "${CONTEXT:-$root}" && pwd)
dockerfile=${DOCKERFILE:-$context/docker/Dockerfile}
work=${WORK:-/var/tmp/hexapod-buildah}
port=${PORT:-18080}
jobs=${JOBS:-2}
base=localhost/hexapod-base:bookworm
image=localhost/hexapod-lab:check
build=1 clean=0
for arg in "$@"; do
  case $arg in
    --no-build) build=0 ;;
    --clean) clean=1 ;;
    *) echo "usage: $0 [--no-build] [--clean]" >&2; exit 2 ;;
  esac
done
mkdir -p "$work"
bah=(buildah --root "$work/storage" --runroot "$work/run" --storage-driver vfs)
log() { printf '[%s] %s\n' "$(date +%H:%M:%S)" "$*"; }
failures=0 passes=0
check() {  # check NAME COMMAND...: counts and prints a pass or a failure
  local name=$1
  shift
  if "$@"; then passes=$((passes + 1)); log "ok    $name"; else failures=$((failures + 1)); log "FAIL  $name"; fi
}

ctr= server_pid= buildah_pid=
cleanup() {
  [[ -n $server_pid ]] && kill -TERM "$server_pid" 2>/dev/null || true
  [[ -n $buildah_pid ]] && wait "$buildah_pid" 2>/dev/null || true
  [[ -n $ctr ]] && "${bah[@]}" rm "$ctr" >/dev/null 2>&1 || true
  if [[ $clean = 1 ]]; then rm -rf "$work"; fi
}
trap cleanup EXIT

# --- tools ----------------------------------------------------------------------------------------
need=()
command -v buildah >/dev/null || need+=(buildah)
command -v debootstrap >/dev/null || need+=(debootstrap)
command -v curl >/dev/null || need+=(curl)
if [[ ${#need[@]} -gt 0 ]]; then
  log "installing ${need[*]}"
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  "${sudo[@]}" apt-get update -q >/dev/null
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends \
    "${need[@]}" >/dev/null
fi
[[ $(id -u) -eq 0 ]] || { echo "$0: debootstrap and buildah's vfs storage need root" >&2; exit 1; }
log "$(buildah --version); $(debootstrap --version 2>/dev/null | head -1)"

# The Debian mirror this machine's apt uses (deb822 URIs: or one-line deb entries).
mirror_for() {  # mirror_for debian|debian-security
  { cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources \
      2>/dev/null || true; } | grep -oE "https?://[^ ]+/$1/?( |$)" | head -1 | tr -d ' ' |
    sed 's#/$##' || true
}
mirror=$(mirror_for debian)
mirror=${mirror:-http://deb.debian.org/debian}
security=$(mirror_for debian-security)
security=${security:-${mirror%/debian}/debian-security}

# --- 1. the base image ----------------------------------------------------------------------------
if ! "${bah[@]}" inspect --type image "$base" >/dev/null 2>&1; then
  log "debootstrap bookworm from $mirror"
  start=$SECONDS
  rm -rf "$work/rootfs"
  debootstrap --variant=minbase bookworm "$work/rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    { tail -20 "$work/debootstrap.log"; exit 1; }
  cat >"$work/rootfs/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
  rm -rf "$work/rootfs/var/cache/apt/archives/"*.deb "$work/rootfs/var/lib/apt/lists/"*
  tar --numeric-owner -C "$work/rootfs" -cf "$work/rootfs.tar" .
  c=$("${bah[@]}" from scratch)
  "${bah[@]}" add "$c" "$work/rootfs.tar" / >/dev/null
  "${bah[@]}" config --env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    --cmd /bin/bash "$c"
  "${bah[@]}" commit --quiet --rm "$c" "$base" >/dev/null
  rm -rf "$work/rootfs" "$work/rootfs.tar"
  log "base $base made in $((SECONDS - start)) s"
else
  log "base $base exists"
fi

# --- 2. the image ---------------------------------------------------------------------------------
if [[ $build = 1 ]]; then
  log "buildah build -f $dockerfile $context (log: $work/build.log)"
  start=$SECONDS
  ca_args=()
  host_ca=${HOST_CA:-${NODE_EXTRA_CA_CERTS:-}}
  if [[ -n $host_ca && -f $host_ca ]]; then
    log "  npm in the build stage trusts $host_ca (NODE_EXTRA_CA_CERTS)"
    ca_args=(-v "$host_ca:/run/host-ca.crt:ro" --build-arg NODE_EXTRA_CA_CERTS=/run/host-ca.crt)
  fi
  rc=0
  nice -n 19 "${bah[@]}" build --isolation chroot --format docker --layers "${ca_args[@]}" \
    --build-arg BASE_IMAGE=localhost/hexapod-base --build-arg BUILD_TAG=bookworm \
    --build-arg RUNTIME_TAG=bookworm --build-arg JOBS="$jobs" \
    -f "$dockerfile" -t "$image" "$context" >"$work/build.log" 2>&1 || rc=$?
  # The steps and what the build stage said about itself, without the compiler's lines.
  grep -E '^(\[[0-9]/[0-9]\] )?(STEP|COMMIT)|^--> Using cache|^Successfully|^hexapod [0-9]|^runtime packages:|^installing:|Error|error:' \
    "$work/build.log" | grep -v -- '-- Installing:' | cut -c1-160 || true
  if [[ $rc -ne 0 ]]; then
    tail -40 "$work/build.log"
    log "build failed (exit $rc)"
    exit 1
  fi
  log "image built in $((SECONDS - start)) s"
fi
"${bah[@]}" inspect --type image "$image" >"$work/inspect.json"

# --- 3. the image's configuration and contents ----------------------------------------------------
image_size=$("${bah[@]}" images --format '{{.Size}}' "$image" | head -1)
log "image $image: $image_size"
check "image config: user 10001, /data volume, 8080/tcp, /api/health check, LP_NUM_THREADS=0" \
  python3 - "$work/inspect.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
c = d["Docker"]["config"]
env = dict(e.split("=", 1) for e in c["Env"])
problems = []
if c.get("User") != "10001:10001": problems.append(f"User {c.get('User')}")
if "/data" not in (c.get("Volumes") or {}): problems.append("no /data volume")
if "8080/tcp" not in (c.get("ExposedPorts") or {}): problems.append("no 8080/tcp")
hc = (c.get("Healthcheck") or {}).get("Test") or []
if not any("/api/health" in t for t in hc): problems.append(f"healthcheck {hc}")
if env.get("LP_NUM_THREADS") != "0": problems.append("LP_NUM_THREADS")
if c.get("Entrypoint") != ["/usr/local/bin/hexapod-entrypoint"]: problems.append("entrypoint")
print("  healthcheck:", " ".join(hc), "| env:", " ".join(f"{k}={v}" for k, v in env.items()
                                                      if k.startswith(("HEXAPOD", "LP_"))))
if problems: print("  problems:", problems); sys.exit(1)
PY
ctr=$("${bah[@]}" from --name hexapod-check-$$ "$image")
in_image() { "${bah[@]}" run --isolation chroot "$ctr" -- "$@"; }
check "runs as uid 10001 by default" test "$(in_image id -u)" = 10001
version=$(in_image hexapod --version)
log "  $version"
check "hexapod --version names a commit" grep -Eq '^hexapod [0-9]+\.[0-9]+\.[0-9]+ \([0-9a-f]{12}' \
  <<<"$version"
check "every library hexapod needs is in the image" \
  test -z "$(in_image sh -c 'ldd /usr/local/bin/hexapod | grep "not found" || true')"
check "no compiler, no cmake, no -dev package in the runtime image" \
  test -z "$(in_image sh -c 'command -v cc c++ g++ cmake; dpkg-query -W -f "\${Package}\n" | grep -- "-dev$" || true')"
check "gnuplot and the dashboard are installed" \
  in_image sh -c 'command -v gnuplot >/dev/null && test -f /usr/local/share/hexapod/static/index.html &&
                  test -f /usr/local/share/hexapod/static/vendor/uplot/uPlot.esm.js'

# --- 4. the server inside -------------------------------------------------------------------------
rm -rf "$work/data" "$work/data-restored" "$work/secrets"
mkdir -p "$work/data" "$work/data-restored" "$work/secrets"
chown 10001:10001 "$work/data"
# The class list comes from the image itself, to standard output, as docs/teaching.md shows.
tokens=$work/secrets/hexapod_tokens
(umask 077 && in_image hexapod tokens --students 3 --teacher teacher1 >"$tokens")
chown 10001:10001 "$tokens"
check "the image's hexapod tokens wrote 4 entries" \
  test "$(grep -cE '^[a-z0-9]+ +(teacher|student) +[A-Za-z0-9_-]{24}$' "$tokens")" -eq 4
student=$(awk '$1 == "student02" {print $3}' "$tokens")
teacher=$(awk '$1 == "teacher1" {print $3}' "$tokens")

start_server() {  # start_server LOG [DATA]: the image's entrypoint in the background, as compose would
  "${bah[@]}" run --isolation chroot -v "$tokens:/run/secrets/hexapod_tokens:ro" \
    -v "${2:-$work/data}:/data" -e HEXAPOD_PORT="$port" "$ctr" -- /usr/local/bin/hexapod-entrypoint \
    serve >"$1" 2>&1 &
  buildah_pid=$!
  server_pid=
  for _ in $(seq 1 150); do
    # buildah runs the command a few processes down; SIGTERM must reach hexapod itself.
    server_pid=$(descendant "$buildah_pid" hexapod)
    [[ -n $server_pid ]] && curl -fs -o /dev/null "http://127.0.0.1:$port/api/health" && return 0
    kill -0 "$buildah_pid" 2>/dev/null || break
    sleep 0.2
  done
  cat "$1"
  return 1
}
descendant() {  # descendant PID NAME: the first process called NAME below PID
  local pid
  for pid in $(ps -o pid= --ppid "$1"); do
    if [[ $(ps -o comm= -p "$pid") = "$2" ]]; then echo "$pid"; return; fi
    descendant "$pid" "$2"
  done
}
stop_server() {
  kill -TERM "$server_pid"
  local rc=0
  wait "$buildah_pid" || rc=$?
  server_pid= buildah_pid=
  return $rc
}
api() {  # api METHOD PATH [TOKEN [BODY]]: prints the HTTP status, then the body
  local args=(-sS -o "$work/body" -w '%{http_code}' -X "$1" "http://127.0.0.1:$port$2")
  [[ -n ${3:-} ]] && args+=(-H "Authorization: Bearer $3")
  [[ -n ${4:-} ]] && args+=(-H 'Content-Type: application/json' -d "$4")
  curl "${args[@]}"
}
json() { python3 -c "import json,sys; d=json.load(open('$work/body')); print($1)"; }

log "starting the server: hexapod-entrypoint serve (port $port, tokens as the compose secret)"
check "the server starts and answers /api/health" start_server "$work/serve1.log"
log "  $(grep -m1 -o 'event=started.*' "$work/serve1.log" | cut -c1-200)"
status=$(api GET /api/health)
log "  GET /api/health -> $status $(cat "$work/body")"
check "/api/health is 200 ok" test "$status:$(json 'd["status"]')" = 200:ok
check "the image's HEALTHCHECK command passes" "${bah[@]}" run --isolation chroot -e HEXAPOD_PORT="$port" "$ctr" -- sh -c \
  "$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['Docker']['config']['Healthcheck']['Test'][1])" "$work/inspect.json")"
check "it listens on all interfaces with tokens, static from the installed share dir" \
  grep -q 'listen=http://0.0.0.0:.* auth=tokens static="/usr/local/share/hexapod/static"' \
  "$work/serve1.log"
check "the dashboard is served" test "$(api GET /)" = 200
check "its uPlot is served" test "$(api GET /vendor/uplot/uPlot.esm.js)" = 200
check "no token: 401" test "$(api GET /api/sessions)" = 401

status=$(api POST /api/sessions "$student" '{"name": "check walk", "seed": 4}')
log "  POST /api/sessions (student02) -> $status $(head -c 160 "$work/body")..."
check "a student's session is created (201)" test "$status" = 201
id=$(json 'd["id"]')
check "it belongs to student02" test "$(json 'd["owner"]')" = student02
sleep 2
status=$(api GET "/api/sessions/$id/state" "$student")
t1=$(json 'd["t_s"]')
log "  GET /api/sessions/$id/state -> $status t_s=$t1 height=$(json 'd["body"]["height_m"]')"
check "its state after 2 s shows the simulated clock running" \
  python3 -c "import sys; t = float(sys.argv[1]); sys.exit(0 if 1.0 < t < 10 else 1)" "$t1"
check "pause" test "$(api POST "/api/sessions/$id/control" "$student" '{"action": "pause"}')" = 200
api GET "/api/sessions/$id/state" "$student" >/dev/null
t2=$(json 'd["t_s"]')
status=$(api POST "/api/sessions/$id/control" "$student" '{"action": "step", "steps": 10}')
api GET "/api/sessions/$id/state" "$student" >/dev/null
t3=$(json 'd["t_s"]')
log "  paused at t_s=$t2, control step 10 -> $status, t_s=$t3"
check "10 steps advance the paused clock by 10 x 5 ms" \
  python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(0 if abs(b - a - 0.05) < 1e-6 else 1)" "$t2" "$t3"
status=$(api GET "/api/sessions/$id/frame.jpg?width=640&height=480" "$student")
check "a rendered frame (OSMesa in the image) is a JPEG" test "$status:$(head -c 3 "$work/body" | od -An -tx1 | tr -d ' ')" = 200:ffd8ff
log "  frame.jpg -> $status, $(stat -c %s "$work/body") bytes"
check "the session's recording CSV has rows" \
  test "$(api GET "/api/sessions/$id/recording.csv" "$student"):$(($(wc -l <"$work/body") > 10))" = 200:1
check "the teacher sees the student's session" \
  test "$(api GET /api/sessions "$teacher"):$(json '[s["owner"] for s in d["sessions"]]')" = "200:['student02']"

status=$(curl -sS -o "$work/body" -w '%{http_code}' -X POST "http://127.0.0.1:$port/api/models?name=hip1%20net" \
  -H "Authorization: Bearer $teacher" -H 'Content-Type: application/json' \
  --data-binary @"$root/tests/testdata/leg1_hip1_lcnn.json")
model=$(json 'd["id"]')
log "  POST /api/models (teacher1, the class library) -> $status $model"
check "the teacher's model is stored" test "$status:$(json 'd["owner"]')" = 201:teacher1
check "the student swaps it into leg1.hip1" test "$(api PUT "/api/sessions/$id/joints/leg1.hip1/controller" \
  "$student" "{\"kind\": \"lcnn\", \"model_id\": \"$model\"}")" = 200
status=$(api POST /api/jobs "$student" "$(cat "$root/docs/examples/jobs/sweep.json")")
job=$(json 'd["id"]')
log "  POST /api/jobs (sweep) -> $status $job"
for _ in $(seq 1 300); do
  api GET "/api/jobs/$job" "$student" >/dev/null
  state=$(json 'd["state"]')
  [[ $state = succeeded || $state = failed || $state = cancelled ]] && break
  sleep 0.5
done
log "  job $job: $state, artifacts $(json '[a["name"] for a in d["artifacts"]]'), message $(json 'd["message"]')"
check "the sweep job succeeds" test "$state" = succeeded
check "its gnuplot picture is a PNG" \
  test "$(api GET "/api/jobs/$job/artifacts/sweep.png" "$student"):$(head -c 4 "$work/body" | od -An -c | tr -d ' ')" = 200:211PNG

# docs/teaching.md's live backup, word for word, while the server runs.
live_backup='sqlite3 /data/hexapod.db ".backup /tmp/hexapod.db" &&
    tar -c -C /tmp hexapod.db -C /data jobs models && rm /tmp/hexapod.db'
grep -qF "$live_backup" "$root/docs/teaching.md" || log "  (docs/teaching.md's backup command differs)"
backup_live() {  # as `docker compose exec -T hexapod sh -c …`: the server container's mounts
  # (buildah 1.28 ignores a lone -v onto the image's VOLUME /data; with the secret's -v too, as
  # the server runs, both apply.)
  "${bah[@]}" run --isolation chroot -v "$tokens:/run/secrets/hexapod_tokens:ro" \
    -v "$work/data:/data" "$ctr" -- sh -c "$live_backup" >"$work/backup.tar"
}
check "a live backup (sqlite3 .backup + jobs, models) while it runs" backup_live
log "  backup: $(tar -tf "$work/backup.tar" | grep -c .) entries, $(stat -c %s "$work/backup.tar") bytes"
check "the backup holds the database, the job's picture and the model" \
  bash -c "tar -tf '$work/backup.tar' | grep -qx hexapod.db &&
           tar -tf '$work/backup.tar' | grep -q 'jobs/$job/sweep.png' &&
           tar -tf '$work/backup.tar' | grep -q 'models/$model.json'"
check "SIGTERM stops the server cleanly (exit 0)" stop_server
check "it logged event=stopped" grep -q 'event=stopped' "$work/serve1.log"
check "the data directory holds hexapod.db owned by uid 10001" \
  test "$(stat -c %u "$work/data/hexapod.db")" = 10001

log "restarting on the same data"
check "the server starts again" start_server "$work/serve2.log"
check "it restored the session" grep -q 'sessions_restored=1' "$work/serve2.log"
check "the student's session is still there" \
  test "$(api GET "/api/sessions/$id" "$student"):$(json 'd["name"]')" = "200:check walk"
check "and the job's result" test "$(api GET "/api/jobs/$job" "$student"):$(json 'd["state"]')" = 200:succeeded
check "and the model" test "$(api GET "/api/models/$model" "$student")" = 200
check "SIGTERM stops it again" stop_server

log "restoring the live backup into a fresh data directory"
tar -C "$work/data-restored" -xf "$work/backup.tar"
chown -R 10001:10001 "$work/data-restored"
check "the server starts on the restored data" start_server "$work/serve3.log" "$work/data-restored"
check "the restored server has the session" \
  test "$(api GET "/api/sessions/$id" "$student"):$(json 'd["name"]')" = "200:check walk"
check "the job and its picture" \
  test "$(api GET "/api/jobs/$job/artifacts/sweep.png" "$student")" = 200
check "the model" test "$(api GET "/api/models/$model" "$student")" = 200
check "SIGTERM stops it" stop_server

# --- 5. capacity on this machine, measured inside the image --------------------------------------
log "hexapod bench inside the image (20 sessions x 50 Hz for 10 s, 100 frames; shared machine)"
if in_image hexapod bench --json --seconds 2 --lcnn-epochs 0 --server-sessions 20 \
     --server-seconds 10 --render-frames 100 >"$work/bench.json" 2>"$work/bench.err"; then
  python3 - "$work/bench.json" <<'PY' || true
import json, sys
d = json.load(open(sys.argv[1]))
def walk(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items(): yield from walk(v, f"{path}.{k}" if path else k)
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield path, x
for path, v in walk(d):
    if path.startswith(("server.", "render.")) or path.endswith(("full_us", "physics_us")):
        print(f"  {path} = {v:.6g}")
PY
  passes=$((passes + 1))
  log "ok    hexapod bench runs in the image"
else
  failures=$((failures + 1))
  tail -5 "$work/bench.err"
  log "FAIL  hexapod bench runs in the image"
fi

log "$passes passed, $failures failed"
[[ $failures -eq 0 ]]
