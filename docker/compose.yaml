# docker compose -f docker/compose.yaml up --build
# (Not runnable on the project's machines: they have no Docker engine.)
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

volumes:
  stepstare-data:
