"""The long fuzz (``make fuzz``, also in ``make bench``): schemathesis with 1000 examples per
operation and phase against the committed OpenAPI document, and 20,000 WebSocket messages for
each of two seeds on both streams. tests/reliability runs the short versions (150 examples,
4,000 messages per seed). What is checked: bench/_apifuzz.py and bench/_wsfuzz.py.

``python -m bench fuzz`` prints a table of requests per operation (by status class) and the
WebSocket figures; it raises (and ``make fuzz`` fails) on any failure.
"""
from __future__ import annotations

import os
import tempfile

from ._table import print_table

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "1000"))
WS_MESSAGES = int(os.environ.get("FUZZ_WS_MESSAGES", "20000"))


def main() -> None:
    from server.testing import LiveServer

    from . import _apifuzz, _wsfuzz
    res = _apifuzz.run(max_examples=EXAMPLES, seed=20261212, timeout_s=3 * 3600)
    rows = _apifuzz.table_rows(res)
    print_table(f"schemathesis, {EXAMPLES} examples per operation and phase (seed "
                f"{res['seed']}): {res['cases']} cases in {res['elapsed_s']:.0f} s",
                ["operation", "requests", "2xx", "4xx", "5xx", "by status"], rows,
                note="requests counted from the service's access log; 4xx are the documented "
                     "rejections (error schema checked by schemathesis); "
                     f"failures: {len(res['failures'])}, errors: {len(res['errors'])}")
    ws_rows, problems = [], []
    limit = 65536
    with tempfile.TemporaryDirectory(prefix="bench-wsfuzz-") as tmp:
        with LiveServer(tmp, env={"ENVCORE_MAX_WS_MESSAGE_BYTES": str(limit)},
                        args=("--ws-max-size", str(4 * limit))) as srv:
            for seed in (1, 2):
                r = _wsfuzz.run(srv.ws_url, srv.url, seed=seed, messages=WS_MESSAGES,
                                max_message_bytes=limit, transport_limit=4 * limit)
                st = r["stats"]
                ws_rows.append([seed, st["stream_messages"], st["samples"],
                                st["stream_errors"], st["scene_messages"], st["scene_errors"],
                                " ".join(f"{k}:{v}" for k, v in sorted(st["closes"].items())),
                                st["disconnects"], r["bystander_samples"],
                                len(r["problems"]), f"{r['elapsed_s']:.0f}"])
                problems += r["problems"]
            tracebacks = srv.log().count("Traceback")
    print_table("WebSocket fuzz (both streams; bystander vehicle and scene subscriber)",
                ["seed", "stream msgs", "samples", "errors", "scene msgs", "scene errors",
                 "closes", "abrupt disconnects", "bystander samples", "problems", "s"],
                ws_rows, note=f"server tracebacks: {tracebacks}")
    if res["failures"] or res["errors"] or res["exit_code"] or problems or tracebacks:
        print(res["output_full"][-200_000:])          # every failing case with its curl line
        print(res["server_log_errors"])
        raise RuntimeError(f"fuzz failures: {res['failures'][:3]} {problems[:5]}\n"
                           f"{res['output'][-3000:]}")


if __name__ == "__main__":
    main()
