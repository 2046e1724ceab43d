# The envcore environment service (and its dashboard) in a slim image.
#
#   docker compose -f docker/compose.yaml up          (README, "Operating")
#   docker build -f docker/Dockerfile -t envcore .    (from the repository root)
#
# Builder: python slim + build-essential, so envcore's optional C extension
# (envcore/_ckernels.c, setup.py) is compiled into the wheel; the runtime image gets wheels
# only (no compiler). Every step is docker/build.sh, the script CI runs
# (tests/reliability/test_docker.py), so what CI checks is what the image does.
ARG PYTHON=3.11

FROM python:${PYTHON}-slim AS builder
RUN apt-get update \
 && apt-get install -y --no-install-recommends build-essential \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY pyproject.toml setup.py README.md LICENSE ./
COPY envcore ./envcore
COPY envcli ./envcli
COPY server ./server
COPY web ./web
COPY clients/python ./clients/python
COPY docker/build.sh ./docker/build.sh
RUN sh docker/build.sh wheels /wheels

FROM python:${PYTHON}-slim
COPY --from=builder /wheels /wheels
COPY docker/build.sh docker/entrypoint.sh docker/healthcheck.py /app/
RUN sh /app/build.sh install /wheels && rm -rf /wheels
ENV ENVCORE_HOST=0.0.0.0 \
    ENVCORE_PORT=8000 \
    ENVCORE_DATA_DIR=/data \
    PYTHONUNBUFFERED=1
USER envcore
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=40s --retries=3 \
    CMD ["python", "/app/healthcheck.py"]
ENTRYPOINT ["/app/entrypoint.sh"]
CMD ["serve"]
