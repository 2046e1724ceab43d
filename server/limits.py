"""Request-size limit as plain ASGI middleware (cheap: no per-request objects on GETs).

A declared ``Content-Length`` above the limit is refused before the body is read; a chunked
body is counted as it arrives and refused the moment it passes the limit. Either way the answer
is 413 with the service's error body.
"""
from __future__ import annotations

import json

from starlette.exceptions import HTTPException


class BodyTooLarge(HTTPException):
    """Raised from ``receive`` once a body passes the limit (FastAPI re-raises HTTPExceptions,
    so body parsing cannot turn it into a 400)."""

    def __init__(self):
        super().__init__(413, "request body too large")


def _body_413(limit: int) -> bytes:
    return json.dumps({"type": "PayloadTooLarge",
                       "detail": f"request body exceeds {limit} bytes (ENVCORE_MAX_BODY_BYTES); "
                                 "split the batch or use the binary (msgpack) form",
                       "field": "body", "index": None, "valid_range": [0, limit]}).encode()


class BodyLimitMiddleware:
    def __init__(self, app, max_body_bytes: int):
        self.app = app
        self.limit = max_body_bytes

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or scope["method"] in ("GET", "HEAD", "OPTIONS", "DELETE"):
            return await self.app(scope, receive, send)
        for k, v in scope["headers"]:
            if k == b"content-length":
                try:
                    if int(v) > self.limit:
                        return await self._refuse(send)
                except ValueError:
                    pass
                break
        seen = 0
        started = False

        async def counting_receive():
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise BodyTooLarge()
            return msg

        async def tracking_send(msg):
            nonlocal started
            if msg["type"] == "http.response.start":
                started = True
            await send(msg)

        try:
            await self.app(scope, counting_receive, tracking_send)
        except BodyTooLarge:
            if not started:
                await self._refuse(send)

    async def _refuse(self, send):
        payload = _body_413(self.limit)
        await send({"type": "http.response.start", "status": 413,
                    "headers": [(b"content-type", b"application/json"),
                                (b"content-length", str(len(payload)).encode()),
                                (b"connection", b"close")]})
        await send({"type": "http.response.body", "body": payload})
