"""The TypeScript client (clients/typescript): `npm test` builds it with tsc and runs its
node:test suite against a live service it starts itself (and checks that the committed types
are generated from clients/openapi.json)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest


def _skip(reason: str):
    """Skip here; in CI (CI=true) a missing tool is a failure, never a silent skip."""
    if os.environ.get("CI") == "true":
        pytest.fail(reason)
    pytest.skip(reason)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TSDIR = os.path.join(ROOT, "clients", "typescript")


def test_typescript_client():
    if shutil.which("node") is None or shutil.which("npm") is None:
        _skip("node/npm not on this machine")
    if not os.path.isdir(os.path.join(TSDIR, "node_modules", "typescript")):
        _skip("clients/typescript/node_modules missing: run `make setup` (npm ci)")
    env = dict(os.environ, ENVCORE_PYTHON=sys.executable)
    proc = subprocess.run(["npm", "test", "--silent"], cwd=TSDIR, capture_output=True,
                          text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "# fail 0" in proc.stdout
