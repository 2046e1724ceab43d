#!/bin/sh
# The steps of the image (docker/Dockerfile runs exactly these; tests/reliability/test_docker.py
# runs the same script in CI, where no Docker engine runs).
#
#   build.sh project-wheels DIR  wheels of envcore (with its C extension, envcore._ckernels,
#                                built here: the builder stage has build-essential) and envclient
#   build.sh wheels DIR          the above, plus wheels of every dependency (builder stage)
#   build.sh verify-wheels DIR   the envcore wheel holds its compiled kernel, its data files and
#                                the dashboard's assets
#   build.sh install DIR         install from DIR only (no index), create the user `envcore`
#                                (uid 10001) and the store /data it owns (runtime stage, as root)
set -eu
cmd=${1:?usage: build.sh project-wheels|wheels|verify-wheels|install DIR}
dir=${2:?usage: build.sh $cmd DIR}
here=$(cd "$(dirname "$0")/.." && pwd)
PY=${PYTHON:-python3}
EXTRAS="server,web,de405"

case "$cmd" in
project-wheels)
    mkdir -p "$dir"
    "$PY" -m pip wheel --quiet --no-deps --wheel-dir "$dir" "$here" "$here/clients/python"
    ;;
wheels)
    "$0" project-wheels "$dir"
    # the dependencies, resolved against the project's own wheels
    "$PY" -m pip wheel --quiet --wheel-dir "$dir" --find-links "$dir" \
        "envcore[$EXTRAS]" "envclient[jsbsim]"
    "$0" verify-wheels "$dir"
    ;;
verify-wheels)
    "$PY" - "$dir" <<'PYEOF'
import sys, zipfile, pathlib
d = pathlib.Path(sys.argv[1])
wheels = sorted(d.glob("envcore-*.whl"))
assert wheels, f"no envcore wheel in {d}"
names = zipfile.ZipFile(wheels[-1]).namelist()
need = {"compiled kernel": lambda n: n.startswith("envcore/_ckernels") and n.endswith(".so"),
        "data files": lambda n: n.startswith("envcore/data/"),
        "dashboard assets": lambda n: n.startswith("web/assets/"),
        "service": lambda n: n == "server/app.py",
        "command line": lambda n: n == "envcli/__main__.py",
        "type marker": lambda n: n == "envcore/py.typed"}
missing = [k for k, f in need.items() if not any(f(n) for n in names)]
assert not missing, f"{wheels[-1].name} lacks: {missing}"
assert sorted(d.glob("envclient-*.whl")), f"no envclient wheel in {d}"
print(f"{wheels[-1].name}: compiled kernel, {sum(n.startswith('envcore/data/') for n in names)} "
      "data files, dashboard assets, the envcore command, py.typed")
PYEOF
    ;;
install)
    "$PY" -m pip install --quiet --no-cache-dir --no-index --find-links "$dir" \
        "envcore[$EXTRAS]" "envclient[jsbsim]"
    "$PY" -c "import envcore._ckernels, envcore, envcli, server, web, envclient.jsbsim; print('envcore', envcore.__version__, 'with its compiled kernels')"
    if [ "$(id -u)" = 0 ] && ! id envcore >/dev/null 2>&1; then
        useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin envcore
        mkdir -p /data && chown envcore /data
    fi
    ;;
*)
    echo "build.sh: unknown step $cmd" >&2
    exit 2
    ;;
esac
