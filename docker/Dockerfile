# syntax=docker/dockerfile:1
# The UniSaT Mission Server image. Build from the repository root:
#   docker build -f docker/Dockerfile -t unisat:0.1.0 .
# or, without a Docker daemon, `make image` (scripts/image.sh: buildah, then a smoke test)
# or `docker compose -f docker/compose.yaml up --build`. The build stage runs
# scripts/build-release.sh, the same script CI runs without Docker (tests/docker/test_packaging.sh
# checks that this file builds only through it and that the runtime packages exist).

# ---- build: the release binary and the browser app, installed into /opt/unisat -------------
FROM debian:12 AS build
# scripts/setup.sh's packages without the test-only ones (catch2, sqlite3, wrk, curl,
# chromium, python3, python3-yaml, gdal-bin); Node.js and npm from Debian; ca-certificates
# for npm's registry over TLS.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential cmake libeigen3-dev nlohmann-json3-dev libspdlog-dev libboost-dev \
      libsqlite3-dev libzstd-dev zlib1g-dev lld nodejs npm ca-certificates \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# The npm packages first, as locked: this layer is rebuilt only when the lock file changes.
# Behind a TLS-intercepting (corporate) proxy, pass its CA bundle as the build secret
# `extra-ca` (`docker build --secret id=extra-ca,src=/path/ca.pem ...`, `buildah bud --secret
# ...` in scripts/image.sh): npm then trusts it for this step only, and the file is in no
# layer. Without the secret (or with an empty one) npm uses its own CAs.
COPY web/package.json web/package-lock.json web/
RUN --mount=type=secret,id=extra-ca \
    if [ -s /run/secrets/extra-ca ]; then export NODE_EXTRA_CA_CERTS=/run/secrets/extra-ca; fi \
 && cd web && npm ci --no-audit --no-fund --loglevel=error
# Only what the build reads (no build trees or node_modules of the host, without needing a
# .dockerignore).
COPY CMakeLists.txt ./
COPY engine engine/
COPY api api/
COPY db db/
# server/ without mavlink/: the MAVLink bridge is a Node.js process the operator runs beside
# the server (docs/autopilot.md); the image does not ship it.
COPY server/CMakeLists.txt server/
COPY server/cli server/cli/
COPY server/http server/http/
COPY server/runtime server/runtime/
COPY server/telemetry server/telemetry/
COPY data/scenarios data/scenarios/
COPY scripts/build-release.sh scripts/
COPY web/CMakeLists.txt web/build.mjs web/
COPY web/src web/src/
RUN bash scripts/build-release.sh /opt/unisat

# ---- runtime: the binary, its shared libraries, curl for the health check -------------------
FROM debian:12-slim AS runtime
# The Debian packages of `ldd unisat` (sqlite3, zstd, zlib, spdlog, fmt, the C++ runtime), and curl.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libsqlite3-0 libzstd1 zlib1g libspdlog1.10 libfmt9 libstdc++6 libgcc-s1 libc6 curl \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/unisat /opt/unisat
# A fixed uid, so that a bind-mounted database folder or tokens file can be given to it.
RUN groupadd --system --gid 10001 unisat \
 && useradd --system --uid 10001 --gid unisat --home-dir /var/lib/unisat --no-create-home \
      --shell /usr/sbin/nologin unisat \
 && install -d -o unisat -g unisat -m 0750 /var/lib/unisat
USER unisat:unisat
WORKDIR /var/lib/unisat
# The SQLite database (and its -wal and -shm files).
VOLUME ["/var/lib/unisat"]
EXPOSE 8080
# /healthz needs no token. The check assumes the CMD's port 8080.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD curl -fsS -o /dev/null http://127.0.0.1:8080/healthz || exit 1
# SIGTERM (docker stop) stops it cleanly: running missions finish their tick, are stored and
# marked interrupted. The binary is PID 1 and takes SIGTERM itself (sigwait).
STOPSIGNAL SIGTERM
ENTRYPOINT ["/opt/unisat/bin/unisat"]
# Listening on 0.0.0.0 (needed behind Docker's port mapping) is refused without --tokens: the
# tokens file must be mounted at /run/secrets/unisat-tokens.json (compose.yaml's secret).
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/var/lib/unisat/unisat.db", "--tokens", "/run/secrets/unisat-tokens.json"]
