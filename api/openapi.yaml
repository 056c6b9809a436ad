openapi: 3.1.0
info:
  title: Hexapod Lab API
  version: 0.1.0
  summary: Interactive hexapod simulations, batch jobs and LCNN models over HTTP and WebSocket.
  description: |
    The API of `hexapod serve`: many interactive simulations ("sessions") of the 18-joint
    torque-driven hexapod, batch jobs (the job specs of `hexapod run SPEC.json`), and stored LCNN
    controller models. This file is the authoritative description; the server serves it at
    `GET /api/openapi.yaml`. Request body schemas are the JSON Schema (draft 7) files in
    `api/schemas/`, which the server embeds and validates every request body against before use.

    ## Conventions

    - All documents are JSON (UTF-8). A request with a body must send
      `Content-Type: application/json` (`curl --json`), else 415 `unsupported_media_type`: this
      also keeps other web pages from posting to a server on loopback without a preflight.
      `POST /api/sessions` accepts an empty body (the same as `{}`); operations without a request
      body ignore any body sent.
    - Unknown keys in a body are errors (400 `validation_failed`), so are wrong types and values
      out of range. Unknown query parameters are ignored.
    - Ids (`{id}`) are opaque URL-safe strings (`^[A-Za-z0-9_-]{1,64}$`). An id that names no
      resource you may see, or is malformed, is 404 `not_found`.
    - Times are RFC 3339 in UTC (`2025-03-01T12:00:00.123Z`). Units are SI with angles in
      degrees; the unit is in every key's name (`_m`, `_s`, `_deg`, `_nm`, `_n`).
    - Joints are `leg{0..5}.{hip1,hip2,knee}`, flat index `leg·3 + {0, 1, 2}`; per-joint arrays
      have 18 entries in that order, per-foot arrays 6 (legs 0 front-left, 1 front-right, 2 right,
      3 rear-right, 4 rear-left, 5 left).
    - Paths under `/api/` that match no operation are 404 `not_found`; a known path with another
      method is 405 `method_not_allowed` with an `Allow` header. Everything outside `/api/` is the
      dashboard's static files.

    ## Access

    - Without a tokens file (`hexapod serve` without `--tokens`) the server listens on loopback
      only, needs no credentials, and every caller is the user `local` with role `teacher`.
    - With `--tokens FILE` every call except `GET /api/health`, `GET /api/version` and
      `GET /api/openapi.yaml` needs `Authorization: Bearer TOKEN`; WebSocket upgrades may pass
      `?access_token=TOKEN` instead (browsers cannot set headers on a WebSocket). A missing,
      malformed or unknown token is 401 `unauthorized` with `WWW-Authenticate: Bearer`.
    - Roles: a `student` sees and changes only their own sessions and jobs; another user's
      session or job is 404 `not_found` to a student, never 403, so ids do not leak. A `teacher`
      sees and changes everyone's. Models: a user sees (lists, reads, downloads, runs) their own
      models and every teacher's, the class library; another student's model is 404 to a student.
      Only a model's owner or a teacher may delete it (a student deleting a teacher's model: 403
      `forbidden`).
    - WebSocket upgrades whose `Origin` header is present and is not this server's own origin
      (scheme, host and port of the request's `Host`) are refused with 403 `forbidden`.

    ## Errors

    Every error is `{"error": {"code", "message", "details"}}` (schemas/error.json):

    | status | code | when |
    |---|---|---|
    | 400 | `invalid_json` | the body is not JSON; `details`: `[{"path": "", "message"}]` |
    | 400 | `validation_failed` | the body does not match its schema (or names an unknown model, or a job spec fails its kind's checks); `details`: every problem as `{path, message}`, `path` a JSON pointer |
    | 400 | `bad_request` | anything else malformed (e.g. a plain GET on a WebSocket endpoint) |
    | 401 | `unauthorized` | no or bad token |
    | 403 | `forbidden` | the caller may see the resource but not do this |
    | 404 | `not_found` | no such resource (or not yours, for students) |
    | 405 | `method_not_allowed` | `details`: `{"allow": [methods]}` |
    | 409 | `conflict` | the resource's state forbids it (play a diverged session, cancel a finished job, result of an unfinished job) |
    | 413 | `payload_too_large` | body over 1 MiB |
    | 415 | `unsupported_media_type` | a body without `Content-Type: application/json` |
    | 429 | `too_many_requests` | a limit: live sessions per user (default 3 for a student, 20 for a teacher) or on the whole server (50), unfinished (queued or running) jobs per user (2 / 8); `details`: `{"limit": N}` |
    | 431 | `bad_request` | request headers over 8 KiB |
    | 500 | `internal` | a bug; the message says what failed |
    | 503 | `unavailable` | the server is shutting down |

    ## Sessions

    A session owns one simulation on a simulation thread. Its clock runs paced to wall time times
    its speed (0.1×–10×) or as fast as possible (`"max"`), pauses, and single-steps. Commands
    (control, gains, controller swaps, gait) are applied at the start of the next step, never in
    the middle of one; the response is sent once they have been applied. A session that no one
    has requested or watched for the server's idle timeout (`--session-idle-minutes`, default 30)
    is deleted (404 afterwards).

    ## Session stream (WebSocket)

    `GET /api/sessions/{id}/stream` upgrades to a WebSocket. The server sends JSON text messages
    (schemas/ws_server_message.json), told apart by `type`:

    - `hello` — first, once: `schema_version` (1), the `session`, the `robot` (`joints`: the 18
      names in index order, `legs`: 6, `joint_kinds`: `["hip1", "hip2", "knee"]`) and this
      connection's `settings` (`telemetry_hz`: the upgrade's `?telemetry_hz=`, default 20, until
      the client subscribes).
    - `telemetry` — the document of `GET /api/sessions/{id}/state` (schemas/telemetry.json), at
      most `telemetry_hz` times per second and only when there is a newer snapshot than the last
      one sent (none while paused, one after each single step or reset). Telemetry queues are
      bounded: a slow client loses old telemetry (latest wins) and never stalls the simulation.
    - `event` — `event` is one of `phase` (`leg`, `phase`: one event per leg that changed),
      `fall`, `diverged` (`reason`), `controller_swap` (`joints`, `controller: "lcnn"`,
      `model_id`), `gains` (`joints`, `controller: "pid"`, `gains`: joints put on or kept on a
      PID), `reset`, `play`, `pause`, `speed` (`speed`), `gait` (`gait`), `closed` (the session
      was deleted or expired; the stream closes next with 1001); always `t_s`, and optionally
      `by` (the user whose command caused it). Events caused by REST calls are sent too.
      Events, acks and errors are never dropped; a client that cannot keep up with them is
      closed (1008).
    - `ack` — a command of this connection was applied: `id` (the command's, or null) and
      `session` (the session after the command).
    - `error` — a command was refused, nothing changed, the connection stays open: `id` (when
      the command had one) and `error` (`code`, `message`, `details` as in REST).

    The client sends JSON text messages (schemas/ws_client_message.json), each optionally with an
    `id` (any JSON value, echoed): `{"type": "subscribe", "telemetry_hz": 1..200}`,
    `{"type": "control", "action", "steps"?, "speed"?}` (control.json's fields),
    `{"type": "gains", "joint": SELECTOR, "gains": GAINS}`,
    `{"type": "controller", "joint": SELECTOR, "controller": CONTROLLER}`,
    `{"type": "gait", "gait": GAIT}`. Each is answered by exactly one `ack` or `error`, in order.
    Commands beyond 50 per second on one connection (bursts of 100) are refused with
    `too_many_requests`.

    Binary messages are reserved for rendered camera frames (a later version): clients must
    ignore binary messages; binary messages from a client get an `error` (`bad_request`).

    Close codes: 1000 normal; 1001 the session was deleted or expired, or the server is shutting
    down; 1008 policy (a client too slow for events); 1009 a client message over 64 KiB;
    1011 internal error.

    ## Jobs

    `POST /api/jobs` takes the job spec of `hexapod run SPEC.json` (schemas/job_spec.json, one
    kind per spec: simulate, sweep, step_response, terrain_suite, record, train, study, evolve)
    and returns 202 with the queued job. A bounded worker pool runs jobs in submission order.
    References in a spec to inputs on the server are `"job:ID/ARTIFACT"` (an artifact of a job
    you may see) and `"model:ID"` (a stored model). Model artifacts of a succeeded job are stored
    as models (`source: "job:ID"`), listed in the job's `models`. `GET /api/jobs/{id}/events` is a
    WebSocket of progress (schemas/ws_job_message.json). Jobs, results, artifacts and models
    survive a server restart; a job that was running is resumed from its checkpoint or marked
    failed with the reason.
servers:
  - url: http://127.0.0.1:8080
    description: A local `hexapod serve` (the default host and port).
security:
  - bearerAuth: []
tags:
  - name: meta
    description: Health, version, this description, and who the caller is.
  - name: sessions
    description: 'Interactive simulations: create, control, tune joints and gait, read state and recordings.'
  - name: streaming
    description: WebSocket streams of session telemetry and events, and of job progress.
  - name: jobs
    description: Batch jobs (the job specs of `hexapod run`), their results and artifacts.
  - name: models
    description: Stored LCNN controller models, trained or evolved by jobs or uploaded.

paths:
  /api/health:
    get:
      operationId: getHealth
      tags: [meta]
      summary: Liveness and load
      description: Always 200 while the server runs. Needs no token.
      security: []
      responses:
        '200':
          description: The server is up.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
              example:
                status: ok
                uptime_s: 3600.5
                sessions: 3
                jobs_running: 1
                jobs_queued: 0
        default:
          $ref: '#/components/responses/Error'

  /api/version:
    get:
      operationId: getVersion
      tags: [meta]
      summary: Build version
      description: The build that serves (the same as `hexapod --version`). Needs no token.
      security: []
      responses:
        '200':
          description: The version.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Version'
              example:
                version: 0.1.0
                git: c40aaf5b33af
                schema_version: 1
        default:
          $ref: '#/components/responses/Error'

  /api/openapi.yaml:
    get:
      operationId: getOpenapi
      tags: [meta]
      summary: This API description
      description: The text of api/openapi.yaml as built into the server. Needs no token.
      security: []
      responses:
        '200':
          description: OpenAPI 3.1 YAML.
          content:
            application/yaml:
              schema:
                type: string
        default:
          $ref: '#/components/responses/Error'

  /api/me:
    get:
      operationId: getMe
      tags: [meta]
      summary: Who the caller is
      description: The caller's name and role (without a tokens file always `local`, `teacher`).
      responses:
        '200':
          description: The caller.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Me'
              example:
                name: local
                role: teacher
        '401':
          $ref: '#/components/responses/Unauthorized'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions:
    get:
      operationId: listSessions
      tags: [sessions]
      summary: List sessions
      description: The caller's own sessions; a teacher sees everyone's. Oldest first.
      responses:
        '200':
          description: The sessions.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SessionList'
        '401':
          $ref: '#/components/responses/Unauthorized'
        default:
          $ref: '#/components/responses/Error'
    post:
      operationId: createSession
      tags: [sessions]
      summary: Create a session
      description: |
        Builds a simulation from the config (every key optional; an empty body is `{}`) and
        starts it running (or paused with `"paused": true`). 429 when the caller already has as
        many live sessions as their limit allows.
      requestBody:
        required: false
        content:
          application/json:
            schema:
              $ref: 'schemas/session_config.json'
            examples:
              defaults:
                summary: All defaults
                value: {}
              terrain:
                summary: Paused, on boxes, at half speed
                value:
                  name: rough ground
                  terrain: { kind: boxes, height_m: 0.03, seed: 4 }
                  speed: 0.5
                  paused: true
      responses:
        '201':
          description: Created.
          headers:
            Location:
              $ref: '#/components/headers/Location'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Session'
              example:
                id: s-7c1e
                name: s-7c1e
                owner: local
                created_at: '2025-03-01T12:00:00.123Z'
                config: { name: s-7c1e, preset: default, seed: 1, solver: step, start: stand, terrain: { kind: flat }, walk: true, speed: 1, paused: false, recording_s: 20 }
                state: { status: running, speed: 1, time_s: 0, steps: 0, fallen: false, divergence: null, watchers: 0 }
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '429':
          $ref: '#/components/responses/TooManyRequests'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: getSession
      tags: [sessions]
      summary: Get a session
      responses:
        '200':
          description: The session.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Session'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'
    delete:
      operationId: deleteSession
      tags: [sessions]
      summary: Delete a session
      description: Stops the simulation and closes its streams (close code 1001).
      responses:
        '204':
          description: Deleted.
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/control:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    post:
      operationId: controlSession
      tags: [sessions]
      summary: Play, pause, step, reset or set the speed
      description: |
        See schemas/control.json for what each action does. The response is the session once the
        command has been applied (for `step`: once the steps have run). `play` and `step` on a
        diverged session are 409 `conflict`.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/control.json'
            examples:
              play:
                value: { action: play }
              step:
                summary: Ten single steps (pauses a running session first)
                value: { action: step, steps: 10 }
              slow:
                value: { action: speed, speed: 0.25 }
              max:
                value: { action: speed, speed: max }
      responses:
        '200':
          description: The session after the command.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Session'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/joints:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: listJoints
      tags: [sessions]
      summary: All 18 joints
      description: Every joint in index order with its controller and latest angle, target and torque.
      responses:
        '200':
          description: The joints.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JointList'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/joints/{selector}/gains:
    parameters:
      - $ref: '#/components/parameters/SessionId'
      - $ref: '#/components/parameters/Selector'
    put:
      operationId: setJointGains
      tags: [sessions]
      summary: Set PID gains
      description: |
        Replaces the gains of every selected joint (limits left out are off), at the next step
        boundary. A PID keeps its integral; a selected joint that runs an LCNN is put on a fresh
        PID with these gains. One `gains` event names the joints.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/gains.json'
            example: { kp: 40, ki: 50, kd: 0.2, torque_limit: 20 }
      responses:
        '200':
          description: The changed joints, in index order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JointList'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/joints/{selector}/controller:
    parameters:
      - $ref: '#/components/parameters/SessionId'
      - $ref: '#/components/parameters/Selector'
    put:
      operationId: setJointController
      tags: [sessions]
      summary: Swap controllers
      description: |
        Puts every selected joint on a PID (with the given gains, or the session preset's) or on
        a stored LCNN model, at the next step boundary (see schemas/controller.json: a PID that
        stays a PID keeps its integral). An unknown `model_id` (or a model the caller may not see)
        is 400 `validation_failed` with path `/model_id`.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/controller.json'
            examples:
              lcnn:
                value: { kind: lcnn, model_id: m-3f9a2c }
              preset_pid:
                summary: Back to the preset's PID
                value: { kind: pid }
              pid:
                value: { kind: pid, gains: { kp: 14, ki: 98.3, kd: 0.6338 } }
      responses:
        '200':
          description: The changed joints, in index order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JointList'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/gait:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: getGait
      tags: [sessions]
      summary: The gait table
      responses:
        '200':
          description: The whole table, points as objects.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/GaitTable'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'
    put:
      operationId: setGait
      tags: [sessions]
      summary: Change the gait table
      description: |
        Keys left out keep their current values. The new table takes effect from the next step;
        the gait's stage is kept. A table whose stance midpoint is out of the leg's reach is 400
        `validation_failed`.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/gait.json'
            examples:
              higher:
                summary: A higher body
                value: { stance_start: [20, 5, 10], stance_end: [-20, 5, 10] }
              tolerance:
                value: { tolerance_deg: 3 }
      responses:
        '200':
          description: The whole new table.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/GaitTable'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/state:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: getState
      tags: [sessions]
      summary: A state snapshot
      description: The latest snapshot, the same document as the stream's `telemetry` message.
      responses:
        '200':
          description: The snapshot.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Telemetry'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/recording.csv:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: getRecording
      tags: [sessions]
      summary: The recording as CSV
      description: |
        The session's recent past in the columns and number format of `hexapod simulate --csv`
        (docs/data.md: `t_s`, body pose, centre of mass, every joint's angle, target and torque,
        every foot's force, contact and phase): a header row, then one row per step covering the
        last `recording_s` seconds (the session config's, default 20, at most 120) of simulated
        time since the last reset, oldest row first. Rows become visible in chunks, so the newest
        up to 50 steps may be missing. With `recording_s` 0 the body is empty.
      responses:
        '200':
          description: CSV with a header row.
          headers:
            Content-Disposition:
              description: '`attachment; filename="session-ID.csv"`'
              schema:
                type: string
          content:
            text/csv:
              schema:
                type: string
              example: |
                t_s,body_x_m,body_y_m,body_z_m,body_roll_deg,body_pitch_deg,body_yaw_deg,...
                0,0,0,0.26,0,0,0,...
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/frame.jpg:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: getFrame
      tags: [sessions]
      summary: One rendered frame of the session now
      description: |
        The session's current step rendered offscreen (OSMesa) and encoded as JPEG, with the
        same drawing as the streamed frames (docs/render.md). Works on a paused session.
      parameters:
        - name: width
          in: query
          description: Frame width in pixels, 64..1280 (default 640).
          schema: { type: integer, minimum: 64, maximum: 1280, default: 640 }
        - name: height
          in: query
          description: Frame height in pixels, 48..720 (default 480).
          schema: { type: integer, minimum: 48, maximum: 720, default: 480 }
        - name: quality
          in: query
          description: JPEG quality, 10..95 (default 80).
          schema: { type: integer, minimum: 10, maximum: 95, default: 80 }
        - name: camera
          in: query
          description: Camera mode (defaults of camera.json for its other values).
          schema: { type: string, enum: [follow, orbit, fixed, top], default: follow }
      responses:
        '200':
          description: The JPEG.
          content:
            image/jpeg:
              schema:
                type: string
                format: binary
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '503':
          description: This server cannot render (no OSMesa context could be created).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        default:
          $ref: '#/components/responses/Error'

  /api/sessions/{id}/stream:
    parameters:
      - $ref: '#/components/parameters/SessionId'
    get:
      operationId: streamSession
      tags: [streaming]
      summary: Live telemetry, events and commands (WebSocket)
      description: |
        Upgrades to a WebSocket (RFC 6455). Messages from the server: schemas/ws_server_message.json
        (`hello`, `telemetry`, `event`, `ack`, `error`) as text, and rendered frames as binary
        messages once the client sends `frames` (a 32-byte little-endian header — magic `HXF1`,
        header length 32 (uint32), frame number (uint64), simulated time (float64), width and
        height (uint16 each), format 1 = JPEG (uint8), 3 reserved bytes — then the JPEG; each
        client keeps only the latest frame); from the client:
        schemas/ws_client_message.json (`subscribe`, `control`, `gains`, `controller`, `gait`).
        The protocol is described in this API's introduction ("Session stream"). A plain GET
        without the upgrade headers is 400 `bad_request`.
      security:
        - bearerAuth: []
        - accessToken: []
      parameters:
        - $ref: '#/components/parameters/AccessToken'
        - name: telemetry_hz
          in: query
          required: false
          description: The initial telemetry rate, 1..200 (default 20; else 400 `validation_failed`).
          schema:
            type: number
            minimum: 1
            maximum: 200
      responses:
        '101':
          description: Switching Protocols; the WebSocket is open and `hello` follows.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WsServerMessage'
              examples:
                telemetry:
                  summary: A telemetry message
                  value:
                    type: telemetry
                    t_s: 12.345
                    steps: 2469
                    wall_ms: 1765612345678.9
                    body: { position_m: [0.01, 1.52, 0.26], rpy_deg: [0.3, -0.8, 1.2], height_m: 0.26 }
                    joints:
                      angle_deg: [12.1, 20.3, 19.8, -5.2, 58.1, 59.0, 11.9, 20.1, 20.2, -5.0, 57.7, 58.8, 12.2, 20.0, 19.9, -5.1, 58.0, 59.1]
                      target_deg: [20, 20, 20, 0, 60, 60, 20, 20, 20, 0, 60, 60, 20, 20, 20, 0, 60, 60]
                      torque_nm: [3.2, 18.5, 2.1, -1.0, 4.2, 1.1, 3.1, 18.2, 2.0, -1.1, 4.0, 1.0, 3.3, 18.4, 2.2, -0.9, 4.1, 1.2]
                      controller: [pid, pid, pid, lcnn, pid, pid, pid, pid, pid, pid, pid, pid, pid, pid, pid, pid, pid, pid]
                    feet: { fz_n: [25.1, 0, 24.8, 0, 25.3, 0], contact: [true, false, true, false, true, false], phase: [stance, swing, stance, swing, stance, swing] }
                    metrics: { distance_m: 1.52, speed_m_per_min: 7.9, cycle_period_s: 1.21, fallen: false }
                event:
                  summary: A phase event
                  value: { type: event, event: phase, t_s: 12.3, leg: 1, phase: swing }
                swap:
                  summary: A controller swap
                  value: { type: event, event: controller_swap, t_s: 4.2, joints: [leg1.hip1], controller: lcnn, model_id: m-3f9a2c, by: alice }
                error:
                  value: { type: error, id: 2, error: { code: validation_failed, message: '/telemetry_hz: 500 is greater than the maximum of 200', details: [ { path: /telemetry_hz, message: 500 is greater than the maximum of 200 } ] } }
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs:
    get:
      operationId: listJobs
      tags: [jobs]
      summary: List jobs
      description: The caller's own jobs; a teacher sees everyone's. Newest first.
      responses:
        '200':
          description: The jobs.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobList'
        '401':
          $ref: '#/components/responses/Unauthorized'
        default:
          $ref: '#/components/responses/Error'
    post:
      operationId: createJob
      tags: [jobs]
      summary: Submit a job
      description: |
        Validates the spec (schema, the kind's own checks, references) and queues it. Problems
        are 400 `validation_failed`. 429 when the caller already has as many unfinished (queued
        or running) jobs as their limit allows.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/job_spec.json'
            examples:
              simulate:
                summary: A 40 s walk with the defaults
                value: { kind: simulate }
              evolve:
                summary: CMA-ES on 10-dimensional Rastrigin
                value: { kind: evolve, problem: rastrigin, optimizer: cmaes, dims: 10, generations: 300 }
      responses:
        '202':
          description: Accepted and queued.
          headers:
            Location:
              $ref: '#/components/headers/Location'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '429':
          $ref: '#/components/responses/TooManyRequests'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getJob
      tags: [jobs]
      summary: Get a job
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      operationId: cancelJob
      tags: [jobs]
      summary: Cancel a job
      description: |
        A queued job becomes `cancelled` at once. A running job is asked to stop: the response
        shows it still `running` (message `cancelling`) and it becomes `cancelled` at its next
        check (an evolve job writes a checkpoint first); follow `/events` or poll. Cancelling a
        running job again is harmless (200). A job already succeeded, failed or cancelled is 409
        `conflict`. No request body.
      responses:
        '200':
          description: The job after the request.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs/{id}/result:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: getJobResult
      tags: [jobs]
      summary: The result document
      description: |
        The job's result JSON (its `result.json` artifact; the document `hexapod run` writes for
        the same spec). 409 `conflict` unless the job has succeeded.
      responses:
        '200':
          description: The result; its shape depends on the job's kind.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobResult'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs/{id}/artifacts/{name}:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - $ref: '#/components/parameters/ArtifactName'
    get:
      operationId: getJobArtifact
      tags: [jobs]
      summary: Download an artifact
      description: |
        One of the files listed in the job's `artifacts`, in any state, served with the artifact's
        `content_type`. A name that is not listed (including any path such as `../x`) is 404.
      responses:
        '200':
          description: The file.
          headers:
            Content-Disposition:
              description: '`attachment; filename="NAME"`'
              schema:
                type: string
          content:
            '*/*':
              schema:
                type: string
                contentMediaType: application/octet-stream
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/jobs/{id}/events:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      operationId: streamJobEvents
      tags: [streaming]
      summary: Job progress (WebSocket)
      description: |
        Upgrades to a WebSocket of schemas/ws_job_message.json: on connect one `progress` message
        with the current values (for a job already finished: only the final message), then
        `progress` as the runner reports it (at most about 10 per second), then, once the job has
        succeeded, failed or been cancelled, `{"type": "state", "job": JOB}`, and the server
        closes (1000). The stream takes no commands: a client message is answered with an `error`
        message (`bad_request`). A plain GET is 400 `bad_request`.
      security:
        - bearerAuth: []
        - accessToken: []
      parameters:
        - $ref: '#/components/parameters/AccessToken'
      responses:
        '101':
          description: Switching Protocols; progress messages follow.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/WsJobMessage'
              example: { type: progress, progress: 0.25, message: 'generation 75/300, best 0.93', state: running }
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/models:
    get:
      operationId: listModels
      tags: [models]
      summary: List models
      description: The caller's models and every teacher's (a teacher sees all). Newest first.
      responses:
        '200':
          description: The models.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ModelList'
        '401':
          $ref: '#/components/responses/Unauthorized'
        default:
          $ref: '#/components/responses/Error'
    post:
      operationId: uploadModel
      tags: [models]
      summary: Upload a model
      description: |
        Stores an LCNN model file (what `hexapod train` writes) after checking it against
        schemas/model_file.json and the codec's own checks (400 `validation_failed`). The server
        stores the document re-serialised (JSON with one-space indent); `sha256` and `bytes`
        describe the stored file. Each upload makes a new model, even of the same file.
      parameters:
        - name: name
          in: query
          required: false
          description: The model's name (1 to 64 characters, else 400 `validation_failed`); default `JOINT (N clusters)`.
          schema:
            type: string
            minLength: 1
            maxLength: 64
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: 'schemas/model_file.json'
      responses:
        '201':
          description: Stored.
          headers:
            Location:
              $ref: '#/components/headers/Location'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Model'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        default:
          $ref: '#/components/responses/Error'

  /api/models/{id}:
    parameters:
      - $ref: '#/components/parameters/ModelId'
    get:
      operationId: getModel
      tags: [models]
      summary: Get a model's description
      responses:
        '200':
          description: The model.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Model'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'
    delete:
      operationId: deleteModel
      tags: [models]
      summary: Delete a model
      description: |
        Only the owner or a teacher (others: 403 `forbidden`). Sessions already running the model
        keep their loaded copy; new swaps to it are refused.
      responses:
        '204':
          description: Deleted.
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

  /api/models/{id}/file:
    parameters:
      - $ref: '#/components/parameters/ModelId'
    get:
      operationId: getModelFile
      tags: [models]
      summary: Download the model file
      description: The stored model file (its SHA-256 is the model's `sha256`).
      responses:
        '200':
          description: The model file.
          headers:
            Content-Disposition:
              description: '`attachment; filename="model-ID.json"`'
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: 'schemas/model_file.json'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        default:
          $ref: '#/components/responses/Error'

components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: |
        `Authorization: Bearer TOKEN`, a token of the server's tokens file (`--tokens FILE`: name,
        role teacher|student, token). Without a tokens file no credentials are needed.
    accessToken:
      type: apiKey
      in: query
      name: access_token
      description: WebSocket upgrades only (browsers cannot set headers there) — `?access_token=TOKEN`.

  parameters:
    SessionId:
      name: id
      in: path
      required: true
      description: The session's id.
      schema:
        $ref: 'schemas/session.json#/definitions/id'
    JobId:
      name: id
      in: path
      required: true
      description: The job's id.
      schema:
        $ref: 'schemas/job.json#/definitions/id'
    ModelId:
      name: id
      in: path
      required: true
      description: The model's id.
      schema:
        type: string
        pattern: '^[A-Za-z0-9_-]{1,64}$'
    Selector:
      name: selector
      in: path
      required: true
      description: |
        The joints: a joint (`leg1.hip1`), a leg (`leg1`, or `leg1.*` as in the CLI), a joint kind
        on all legs (`hip1`, `hip2`, `knee`) or `all`. Anything else is 404 `not_found`.
      schema:
        $ref: 'schemas/joint_selector.json'
      examples:
        joint:
          value: leg1.hip1
        leg:
          value: leg1
        kind:
          value: knee
        all:
          value: all
    ArtifactName:
      name: name
      in: path
      required: true
      description: The artifact's file name, as in the job's `artifacts`.
      schema:
        type: string
        pattern: '^[A-Za-z0-9_-][A-Za-z0-9._-]{0,127}$'
    AccessToken:
      name: access_token
      in: query
      required: false
      description: The bearer token, for WebSocket clients that cannot send an Authorization header.
      schema:
        type: string

  headers:
    Location:
      description: Path of the created resource, e.g. `/api/sessions/s-7c1e`.
      schema:
        type: string
    WwwAuthenticate:
      description: '`Bearer`'
      schema:
        type: string

  responses:
    Error:
      description: An error (any status not listed for the operation, e.g. 405, 500, 503).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
    BadRequest:
      description: '`invalid_json`, `validation_failed` (details: the problems) or `bad_request`.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          examples:
            validation_failed:
              value:
                error:
                  code: validation_failed
                  message: '/kp: 2000 is greater than the maximum of 1000'
                  details: [ { path: /kp, message: 2000 is greater than the maximum of 1000 } ]
            invalid_json:
              value:
                error:
                  code: invalid_json
                  message: 'request body: not valid JSON (syntax error at byte 7)'
                  details: [ { path: '', message: syntax error at byte 7 } ]
    Unauthorized:
      description: '`unauthorized`: no token, or not a token of the tokens file.'
      headers:
        WWW-Authenticate:
          $ref: '#/components/headers/WwwAuthenticate'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: { code: unauthorized, message: a bearer token is required, details: null }
    Forbidden:
      description: '`forbidden`: visible, but not the caller''s to change (or a cross-origin WebSocket).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: { code: forbidden, message: only the owner or a teacher may delete model m-3f9a2c, details: null }
    NotFound:
      description: '`not_found`: no such resource, or (for a student) another user''s.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: { code: not_found, message: "no session 's-7c1e'", details: null }
    Conflict:
      description: '`conflict`: the resource''s state does not allow this now.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: { code: conflict, message: job j-41d0 has already succeeded, details: { state: succeeded } }
    PayloadTooLarge:
      description: '`payload_too_large`: the body is over the limit (1 MiB).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
    UnsupportedMediaType:
      description: '`unsupported_media_type`: the body is not sent as `application/json`.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
    TooManyRequests:
      description: '`too_many_requests`: a per-user limit (live sessions, unfinished jobs); details `{"limit": N}`.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error: { code: too_many_requests, message: alice already has 4 live sessions (the limit), details: { limit: 4 } }

  schemas:
    Error:
      $ref: 'schemas/error.json'
    SessionConfig:
      $ref: 'schemas/session_config.json'
    Terrain:
      $ref: 'schemas/terrain.json'
    Speed:
      $ref: 'schemas/speed.json'
    Session:
      $ref: 'schemas/session.json'
    Control:
      $ref: 'schemas/control.json'
    Gains:
      $ref: 'schemas/gains.json'
    ControllerChoice:
      $ref: 'schemas/controller.json'
    JointSelector:
      $ref: 'schemas/joint_selector.json'
    Joint:
      $ref: 'schemas/joint.json'
    Gait:
      $ref: 'schemas/gait.json'
    GaitTable:
      $ref: 'schemas/gait_full.json'
    Telemetry:
      $ref: 'schemas/telemetry.json'
    WsServerMessage:
      $ref: 'schemas/ws_server_message.json'
    WsClientMessage:
      $ref: 'schemas/ws_client_message.json'
    Job:
      $ref: 'schemas/job.json'
    JobSpec:
      $ref: 'schemas/job_spec.json'
    WsJobMessage:
      $ref: 'schemas/ws_job_message.json'
    Model:
      $ref: 'schemas/model.json'
    ModelFile:
      $ref: 'schemas/model_file.json'
    Health:
      type: object
      additionalProperties: false
      required: [status, uptime_s, sessions, jobs_running, jobs_queued]
      properties:
        status:
          description: Always `ok`.
          type: string
          const: ok
        uptime_s:
          description: Seconds since the server started.
          type: number
          minimum: 0
        sessions:
          description: Live sessions (all users).
          type: integer
          minimum: 0
        jobs_running:
          description: Jobs running now (all users).
          type: integer
          minimum: 0
        jobs_queued:
          description: Jobs waiting for a worker (all users).
          type: integer
          minimum: 0
    Version:
      type: object
      additionalProperties: false
      required: [version, git, schema_version]
      properties:
        version:
          description: The project version, e.g. `0.1.0`.
          type: string
        git:
          description: The commit built (12 hex digits, `-dirty` when the tree had changes), or `unknown`.
          type: string
        schema_version:
          description: Version of the API's documents and the WebSocket protocol (the `hello` message's).
          type: integer
          const: 1
    Me:
      type: object
      additionalProperties: false
      required: [name, role]
      properties:
        name:
          description: The user's name from the tokens file (`local` without one).
          type: string
        role:
          description: teacher sees and changes everything; student only their own sessions and jobs.
          type: string
          enum: [teacher, student]
    SessionList:
      type: object
      additionalProperties: false
      required: [sessions]
      properties:
        sessions:
          description: The sessions the caller may see, oldest first.
          type: array
          items:
            $ref: 'schemas/session.json'
    JointList:
      type: object
      additionalProperties: false
      required: [joints]
      properties:
        joints:
          description: Joints in index order (all 18, or the changed ones).
          type: array
          minItems: 1
          maxItems: 18
          items:
            $ref: 'schemas/joint.json'
    JobList:
      type: object
      additionalProperties: false
      required: [jobs]
      properties:
        jobs:
          description: The jobs the caller may see, newest first.
          type: array
          items:
            $ref: 'schemas/job.json'
    JobResult:
      description: A job's result document (kind-specific; the file `result.json` of `hexapod run`).
      type: object
    ModelList:
      type: object
      additionalProperties: false
      required: [models]
      properties:
        models:
          description: The models the caller may see, newest first.
          type: array
          items:
            $ref: 'schemas/model.json'
