# The service with Docker Compose (or podman-compose), from the repository
# root:
#   docker compose -f docker/compose.yaml up --build
#       one server, profiles in SQLite on the volume stepstare-data, on
#       http://127.0.0.1:8080
#   docker compose -f docker/compose.yaml --profile replicas up --build
#       also PostgreSQL and two servers sharing it, on :8081 and :8082
#       (put your own load balancer in front; deploy/kubernetes has the
#       same topology behind a Service)
# Both are run by tests/it/compose.rs with podman-compose.
# STEPSTARE_IMAGE names another image than the one built here;
# STEPSTARE_HOST_PORT, STEPSTARE_REPLICA_A_PORT and STEPSTARE_REPLICA_B_PORT
# move the published ports. Published on 127.0.0.1 only: set the address
# to publish further.
services:
  stepstare:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: ${STEPSTARE_IMAGE:-stepstare:latest}
    ports:
      - "127.0.0.1:${STEPSTARE_HOST_PORT:-8080}:8080"
    environment:
      STEPSTARE_DATABASE: "sqlite:///data/stepstare.db"
      # STEPSTARE_API_TOKEN: "change-me"
    read_only: true
    volumes:
      - stepstare-data:/data
    restart: unless-stopped

  postgres:
    profiles: ["replicas"]
    # The official image; docker/local-images.sh makes one of the same name
    # and interface from Debian's package where no registry answers.
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: stepstare
      POSTGRES_PASSWORD: try-it-out-only
      POSTGRES_DB: stepstare
    volumes:
      - postgres-data:/var/lib/postgresql/data
    restart: unless-stopped

  replica-a: &replica
    profiles: ["replicas"]
    image: ${STEPSTARE_IMAGE:-stepstare:latest}
    ports:
      - "127.0.0.1:${STEPSTARE_REPLICA_A_PORT:-8081}:8080"
    environment:
      STEPSTARE_DATABASE: "postgres://stepstare:try-it-out-only@postgres:5432/stepstare"
    read_only: true
    depends_on:
      - postgres
    # The server exits when the database does not answer at start-up; the
    # restart policy tries again until it does.
    restart: unless-stopped

  replica-b:
    <<: *replica
    ports:
      - "127.0.0.1:${STEPSTARE_REPLICA_B_PORT:-8082}:8080"

volumes:
  stepstare-data:
  postgres-data:
