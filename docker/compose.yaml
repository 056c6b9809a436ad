# Hexapod Lab for a classroom (docs/teaching.md): one server, its data in a named volume, the
# tokens file as a secret. From this directory:
#   hexapod tokens --students 30 --teacher ms_lee --out tokens.txt   # or with the image, below
#   sudo chown 10001:10001 tokens.txt     # the container's user must read it (mode stays 0600)
#   docker compose up -d --build          # then http://THIS-HOST:8080/
# tokens.txt is git-ignored (docker/.gitignore); the server reads it at start: restart after a
# change (docker compose restart).
name: hexapod-lab

services:
  hexapod:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: hexapod-lab:latest
    restart: unless-stopped
    ports:
      - "8080:8080"
    volumes:
      - hexapod-data:/data
    secrets:
      - hexapod_tokens              # mounted at /run/secrets/hexapod_tokens (HEXAPOD_TOKENS)
    environment:
      # docker/Dockerfile's defaults for a 2-core host, spelled out to be changed here: on a
      # bigger host raise the job workers (jobs at once) and threads per job with the cpus limit.
      HEXAPOD_THREADS: "2"
      HEXAPOD_JOB_WORKERS: "1"
      HEXAPOD_JOB_THREADS: "1"
      HEXAPOD_MAX_SESSIONS: "50"
    # Extra `hexapod serve` options (docs/api.md); the entrypoint adds host, port, data, tokens.
    command: ["serve", "--max-sessions-per-student", "3", "--max-jobs-per-student", "2"]
    # SIGTERM stops gracefully: running jobs checkpoint and rerun at the next start.
    stop_grace_period: 30s
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    deploy:
      resources:
        # docs/performance.md: 10 MB idle, ~3.1 MB per session with 20 s recording; llvmpipe
        # ~80 MB once (notes): 50 sessions ≈ 250 MB. 1 GiB leaves room for jobs and frames.
        limits:
          cpus: "2"
          memory: 1g
        reservations:
          memory: 256m
    logging:
      driver: json-file
      options:
        max-size: "10m"
        max-file: "5"

secrets:
  hexapod_tokens:
    file: ./tokens.txt

volumes:
  hexapod-data:
