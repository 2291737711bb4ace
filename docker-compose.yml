# PostgreSQL, a one-shot migration, and the API under uvicorn's process manager.
# Secrets come from the environment or an .env file beside this one (see .env.example).
name: xrl-explain

services:
  db:
    image: postgres:15
    environment:
      POSTGRES_USER: xrl
      POSTGRES_DB: xrl
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD (see .env.example)}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U xrl -d xrl"]
      interval: 5s
      timeout: 3s
      retries: 20

  migrate:
    build: .
    command: ["alembic", "upgrade", "head"]
    environment:
      XRL_DATABASE_URL: postgresql+psycopg://xrl:${POSTGRES_PASSWORD}@db:5432/xrl
    depends_on:
      db:
        condition: service_healthy
    restart: "no"

  api:
    build: .
    command: ["xrl", "serve", "--host", "0.0.0.0", "--port", "8000", "--workers", "4"]
    environment:
      XRL_DATABASE_URL: postgresql+psycopg://xrl:${POSTGRES_PASSWORD}@db:5432/xrl
      XRL_API_KEYS: ${XRL_API_KEYS:?set XRL_API_KEYS (see .env.example)}
      XRL_LOG_FORMAT: json
    ports:
      - "8000:8000"
    depends_on:
      db:
        condition: service_healthy
      migrate:
        condition: service_completed_successfully
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz', timeout=3)"]
      interval: 10s
      timeout: 5s
      retries: 6
      start_period: 20s
    restart: unless-stopped

volumes:
  pgdata:
