"""Write the OpenAPI document to clients/openapi.json: ``python -m server.openapi``.

The document depends only on the code of the service, so the committed copy stays equal to
``create_app().openapi()`` (tests check it). Its request bodies and tidying: server/docs.py.
"""
from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

PATH = Path(__file__).resolve().parent.parent / "clients" / "openapi.json"


def document() -> dict[str, Any]:
    from .app import create_app
    from .settings import Settings
    with tempfile.TemporaryDirectory() as tmp:
        return create_app(Settings(data_dir=tmp)).openapi()


def text() -> str:
    return json.dumps(document(), indent=1, sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else PATH
    out.write_text(text())
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
