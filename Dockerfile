# The xrl-explain service: slim Python 3.11, the package without extras (every network is
# served on ONNX Runtime: no PyTorch, no MuJoCo), a non-root user.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

RUN useradd --create-home --uid 10001 xrl
WORKDIR /app

COPY pyproject.toml setup.py README.md alembic.ini ./
COPY xrl_core ./xrl_core
COPY service ./service
COPY migrations ./migrations
RUN pip install -e . && chown -R xrl /app

USER xrl
EXPOSE 8000
# Secrets (XRL_API_KEYS, the database password in XRL_DATABASE_URL) come from the
# environment at run time, never from the image.
CMD ["xrl", "serve", "--host", "0.0.0.0", "--port", "8000", "--workers", "4"]
