# ipp with Docker Compose, from the top of the checkout:
#   docker compose -f deploy/compose.yaml up -d server   # the server, on 127.0.0.1:50051
#   mkdir -p results
#   IPP_UID=$(id -u) IPP_GID=$(id -g) docker compose -f deploy/compose.yaml run --rm mission
# The mission flies three simulated minutes of the maze against the server
# and writes its results into results/compose-maze/ of the checkout.
name: ipp
services:
  server:
    image: ipp:0.1.0
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: ["ipp-server", "--config", "/etc/ipp/server.yaml"]
    configs:
      - source: server_settings
        target: /etc/ipp/server.yaml
    # On the host's loopback only: this server asks for no tokens and speaks
    # no TLS. The mission reaches it over Compose's own network.
    ports:
      - "127.0.0.1:50051:50051"
    read_only: true
    # Longer than server.yaml's drain_period_s and shutdown_deadline_s.
    stop_grace_period: 30s
    restart: unless-stopped
  mission:
    image: ipp:0.1.0
    profiles: ["mission"]
    depends_on:
      server:
        condition: service_healthy
    # Its own health is its exit code: the image's check asks for a server.
    healthcheck:
      disable: true
    # The owner of the results on the host (Docker would create a missing
    # results/ as root).
    user: "${IPP_UID:-10001}:${IPP_GID:-10001}"
    environment:
      MPLCONFIGDIR: /tmp
    command:
      - ipp
      - --server
      - server:50051
      - mission
      - run
      - /opt/ipp/share/ipp/missions/maze-exploration.yaml
      - --duration-s
      - "180"
      - --out
      - /home/ipp/results/compose-maze
    volumes:
      - ../results:/home/ipp/results
configs:
  server_settings:
    file: ./kubernetes/server.yaml
