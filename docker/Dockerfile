# Hexapod Lab's classroom server (docs/teaching.md), in two stages on Debian 12:
#   build    the project's one dependency script (.ci/install-deps, build mode), a Release build
#            without the tests, `cmake --install` into /opt/hexapod
#   runtime  the runtime libraries, /usr/local/bin/hexapod and its dashboard
#            (/usr/local/share/hexapod/static), running as the unprivileged user hexapod
# From the project root:  docker build -f docker/Dockerfile -t hexapod-lab .
# BASE_IMAGE:BUILD_TAG and BASE_IMAGE:RUNTIME_TAG: Debian 12 images (debian:12, debian:12-slim);
# docker/buildah-check.sh passes one it made itself with debootstrap for both.
ARG BASE_IMAGE=debian
ARG BUILD_TAG=12
ARG RUNTIME_TAG=12-slim

FROM ${BASE_IMAGE}:${BUILD_TAG} AS build
ARG JOBS=2
ENV DEBIAN_FRONTEND=noninteractive
# Only behind a TLS-inspecting proxy: a CA file for npm, mounted into the build by the caller
# (docker/buildah-check.sh passes the host's). Unset, Node uses its own CAs.
ARG NODE_EXTRA_CA_CERTS
WORKDIR /src
# Dependencies first, in their own layer: it changes only with the script or the npm lock.
COPY .ci/install-deps .ci/install-deps
COPY tools/node/package.json tools/node/package-lock.json tools/node/
RUN HEXAPOD_DEPS=build ./.ci/install-deps \
 && rm -rf /var/lib/apt/lists/* /root/.npm
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHEXAPOD_BUILD_TESTS=OFF \
 && cmake --build /build -j "${JOBS}" \
 && cmake --install /build --prefix /opt/hexapod --strip \
 && /opt/hexapod/bin/hexapod --version
# The runtime stage's libraries, read off the binary: the Debian package of every library it
# links (objdump's NEEDED), so a new dependency (e.g. MPI) comes along without editing a list.
RUN objdump -p /opt/hexapod/bin/hexapod | awk '$1 == "NEEDED" {print $2}' \
      | xargs -I{} dpkg -S "*/$(gcc -print-multiarch)/{}" | cut -d: -f1 | sort -u \
      >/opt/runtime-packages.txt \
 && echo "runtime packages:" $(cat /opt/runtime-packages.txt)

FROM ${BASE_IMAGE}:${RUNTIME_TAG} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# The libraries the binary links (today libode8 libosmesa6 libturbojpeg0 libpng16-16 libssl3
# libspdlog1.10 libfmt9 libsqlite3-0 and the C++ runtime), gnuplot with a font for the jobs' PNG
# pictures; curl for the HEALTHCHECK and sqlite3 for live backups (docs/teaching.md), both small.
COPY --from=build /opt/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends $(cat /tmp/runtime-packages.txt) \
      gnuplot-nox fonts-dejavu-core curl sqlite3 \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt
# A fixed uid, so a host can own the tokens file and volume backups for it (docs/teaching.md).
RUN groupadd --system --gid 10001 hexapod \
 && useradd --system --uid 10001 --gid hexapod --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin hexapod \
 && install -d -o hexapod -g hexapod -m 0750 /data
COPY --from=build /opt/hexapod/ /usr/local/
COPY docker/entrypoint.sh /usr/local/bin/hexapod-entrypoint

# Sized for a small host (2 cores, docker/compose.yaml's limits): two I/O threads; one job at a
# time on one thread, so the live sessions and the frame renderer keep the other core;
# llvmpipe rasterises on the render thread (LP_NUM_THREADS=0) instead of one thread per core.
# Caches (fontconfig, Mesa) go to /tmp, not into the data volume that teachers back up.
ENV LP_NUM_THREADS=0 \
    XDG_CACHE_HOME=/tmp/cache \
    HEXAPOD_PORT=8080 \
    HEXAPOD_TOKENS=/run/secrets/hexapod_tokens \
    HEXAPOD_THREADS=2 \
    HEXAPOD_JOB_WORKERS=1 \
    HEXAPOD_JOB_THREADS=1 \
    HEXAPOD_MAX_SESSIONS=50

LABEL org.opencontainers.image.title="Hexapod Lab" \
      org.opencontainers.image.description="Hexapod Lab classroom server: simulation, jobs, dashboard"
VOLUME ["/data"]
EXPOSE 8080
USER 10001:10001
WORKDIR /data
# (No --start-period: the server listens within a second, and dockerfilelint 1.8 rejects it.)
HEALTHCHECK --interval=30s --timeout=5s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${HEXAPOD_PORT}/api/health" >/dev/null || exit 1
ENTRYPOINT ["/usr/local/bin/hexapod-entrypoint"]
CMD ["serve"]
