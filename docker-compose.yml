# PostgreSQL, a one-shot migration, the API under its own supervisor of workers, and nginx in
# front of it (deploy/nginx.conf), the only service published on the host.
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
      # The client's address is the proxy's X-Forwarded-For, believed from the proxy only;
      # every connection comes from the proxy, which caps them per client instead.
      XRL_FORWARDED_ALLOW_IPS: 172.30.0.10
      XRL_MAX_CONNECTIONS_PER_ADDRESS: "0"
    expose:
      - "8000"
    networks:
      default:
        ipv4_address: 172.30.0.20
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

  proxy:
    image: nginx:1.26
    # Its pid file and buffered bodies under the prefix (deploy/nginx.conf): the same command
    # tests/deploy/test_proxy.py runs with Debian's nginx.
    command: ["nginx", "-p", "/var/cache/nginx/", "-e", "stderr", "-c", "/etc/nginx/xrl.conf",
              "-g", "daemon off;"]
    volumes:
      - ./deploy/nginx.conf:/etc/nginx/xrl.conf:ro
    ports:
      - "8000:8000"
    networks:
      default:
        ipv4_address: 172.30.0.10
    depends_on:
      api:
        condition: service_healthy
    restart: unless-stopped

# Fixed addresses, so that the API believes X-Forwarded-For from the proxy's address only
# and the proxy's upstream needs no name lookup (deploy/nginx.conf).
networks:
  default:
    ipam:
      config:
        - subnet: 172.30.0.0/24

volumes:
  pgdata:
