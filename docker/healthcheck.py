"""The image's HEALTHCHECK: GET /healthz on the service's own port; exit 0 when it answers 200.

Standard library only (the slim image has no curl). ``python healthcheck.py [URL]``.
"""
import json
import os
import sys
import urllib.request


def main(argv) -> int:
    url = argv[1] if len(argv) > 1 else \
        f"http://127.0.0.1:{os.environ.get('ENVCORE_PORT', '8000')}/healthz"
    try:
        with urllib.request.urlopen(url, timeout=4) as r:
            ok = r.status == 200 and json.load(r).get("status") == "ok"
    except Exception as exc:  # noqa: BLE001 - any failure is "unhealthy"
        print(f"unhealthy: {exc}", file=sys.stderr)
        return 1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
