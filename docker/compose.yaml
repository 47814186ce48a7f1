# The server scaled out behind an nginx cache, over one shared cloud cache:
#   docker compose -f docker/compose.yaml up --scale server=3
# then open http://localhost:8080/ or stream with the client service, which
# writes its frames to docker/out as the user who runs it:
#   mkdir -p docker/out
#   MCVR_UID=$(id -u) MCVR_GID=$(id -g) docker compose -f docker/compose.yaml run --rm client
# Clouds are immutable and content-addressed, so the replicas need no
# coordination beyond the cache's single-flight lock files (CACHE/locks):
# whichever replica takes a volume's lock first preprocesses it, the others
# wait for its file and then serve it.
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: mcvr
    # Every client reaches a replica through nginx, with nginx's address:
    # the per-client shares are nginx's to keep, not the replicas'. nginx
    # asks for its upstream by the name "mcvr" (nginx.conf).
    command: ["serve", "--data", "/usr/share/mcvr/data", "--cache", "/var/cache/mcvr",
              "--bind", "0.0.0.0", "--port", "8080",
              "--client-connections", "0", "--client-rate", "0",
              "--allow-host", "mcvr"]
    volumes:
      - clouds:/var/cache/mcvr
    expose:
      - "8080"
    stop_signal: SIGTERM        # graceful: in-flight chunks finish

  nginx:
    image: nginx:1.22
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
      - nginx-cache:/var/cache/nginx
    ports:
      - "8080:8080"
    depends_on:
      - server

  client:
    image: mcvr
    profiles: ["client"]
    user: "${MCVR_UID:-10001}:${MCVR_GID:-10001}"
    entrypoint: ["mcvr-client"]
    command: ["view", "http://nginx:8080/api/v1/volumes/engine", "--size", "512x512",
              "--azimuth", "30", "--elevation", "20", "--out", "/out"]
    volumes:
      - ./out:/out
    depends_on:
      - nginx

volumes:
  clouds:
  nginx-cache:
