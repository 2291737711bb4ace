# The xrl-explain service: slim Python 3.11, CPU-only PyTorch, a non-root user.
FROM python:3.11-slim

ARG TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

RUN useradd --create-home --uid 10001 xrl
WORKDIR /app

# The pinned CPU build of torch first, so the project's own torch==2.13.0 is already met
# and pip never pulls the multi-GB CUDA build.
RUN pip install --index-url "$TORCH_INDEX_URL" torch==2.13.0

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
