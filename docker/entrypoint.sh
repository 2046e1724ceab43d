#!/bin/sh
# The image's entry point (tests/reliability/test_docker.py runs it too).
#   serve [args]      the HTTP/WebSocket service (envcore serve; ENVCORE_* settings)
#   dashboard [args]  the service with the 3D dashboard and the plots page on one port
#   anything else     run as a command (e.g. `envcore fly --server http://envcore:8000`)
# The image sets ENVCORE_HOST=0.0.0.0 and ENVCORE_DATA_DIR=/data (the volume).
set -eu
: "${ENVCORE_DATA_DIR:=/data}"
export ENVCORE_DATA_DIR
if ! mkdir -p "$ENVCORE_DATA_DIR" 2>/dev/null || [ ! -w "$ENVCORE_DATA_DIR" ]; then
    echo "entrypoint: the environment store $ENVCORE_DATA_DIR is not writable by uid $(id -u)" >&2
    exit 1
fi
cmd=${1:-serve}
[ $# -gt 0 ] && shift
case "$cmd" in
serve)     exec envcore serve "$@" ;;
dashboard) exec envcore dashboard "$@" ;;
*)         exec "$cmd" "$@" ;;
esac
