# The mission server in Docker. From the repository root:
#   install -m 0600 /dev/null docker/unisat-tokens.json  # write the tokens into it (below)
#   sudo chown 10001:10001 docker/unisat-tokens.json     # readable by the image's user
#   docker compose -f docker/compose.yaml up -d --build
#   curl -s http://127.0.0.1:8080/healthz
# Tokens: {"tokens": [{"name": "ops", "token": "at least 16 characters", "role": "viewer" |
# "operator" | "admin"}]} (docs/api.md, Auth). Inside the container the server listens on
# 0.0.0.0, which it refuses to do without tokens. Compose mounts a file secret as it is on the
# host (its owner and mode included), hence the chown to uid 10001 (user `unisat`).
# The port is published on the host's loopback only: put a TLS reverse proxy in front to
# serve other machines. The database is in the named volume `unisat-data`
# (/var/lib/unisat/unisat.db); `docker compose down` keeps it, `down -v` deletes it.
name: unisat

services:
  unisat:
    image: unisat:0.1.0
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - unisat-data:/var/lib/unisat
    secrets:
      - source: unisat-tokens
        target: unisat-tokens.json  # /run/secrets/unisat-tokens.json, as the image's CMD says
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      start_period: 10s
      retries: 3
    restart: unless-stopped
    # docker stop sends SIGTERM; the running missions finish their tick and are stored.
    stop_grace_period: 30s
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true

volumes:
  unisat-data:

secrets:
  unisat-tokens:
    # Relative to this folder; UNISAT_TOKENS=/etc/unisat/tokens.json keeps it out of the clone.
    file: ${UNISAT_TOKENS:-./unisat-tokens.json}
