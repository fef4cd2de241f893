# docker compose -f docker/compose.yaml up --build
# (docker compose is not run here: no Docker engine, no podman-compose. The
# image itself is built and run with podman by tests/it/container.rs.)
services:
  stepstare:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: stepstare:latest
    ports:
      - "8080:8080"
    environment:
      STEPSTARE_LISTEN: "0.0.0.0:8080"
      STEPSTARE_DATABASE: "sqlite:///data/stepstare.db"
      STEPSTARE_LOG_FORMAT: "json"
      STEPSTARE_CORS_ORIGINS: ""
      # STEPSTARE_API_TOKEN: "change-me"
    volumes:
      - stepstare-data:/data
    healthcheck:
      test: ["CMD", "/usr/local/bin/stepstare", "healthcheck", "--url", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 5s
    restart: unless-stopped

  # --- `docker compose -f docker/compose.yaml --profile replicas up --build`:
  # PostgreSQL, two replicas sharing it, and nginx balancing between them.
  postgres:
    profiles: ["replicas"]
    image: postgres:16
    environment:
      POSTGRES_USER: stepstare
      POSTGRES_PASSWORD: stepstare
      POSTGRES_DB: stepstare
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U stepstare -d stepstare"]
      interval: 5s
      timeout: 3s
      retries: 10

  replica-a: &replica
    profiles: ["replicas"]
    image: stepstare:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      STEPSTARE_LISTEN: "0.0.0.0:8080"
      STEPSTARE_DATABASE: "postgres://stepstare:stepstare@postgres:5432/stepstare"
      STEPSTARE_LOG_FORMAT: "json"
    depends_on:
      postgres:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "/usr/local/bin/stepstare", "healthcheck", "--url", "http://127.0.0.1:8080/readyz"]
      interval: 10s
      timeout: 3s
      retries: 3
    restart: unless-stopped

  replica-b: *replica

  balancer:
    profiles: ["replicas"]
    image: nginx:1.27
    ports:
      - "8090:80"
    volumes:
      - ./nginx.conf:/etc/nginx/conf.d/default.conf:ro
    depends_on:
      - replica-a
      - replica-b

volumes:
  stepstare-data:
  postgres-data:
