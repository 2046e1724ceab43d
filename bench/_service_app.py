"""The service plus a minimal FastAPI "hello" endpoint and a WebSocket echo, in one app (the
stack's floor for HTTP and for the stream)."""
from fastapi import WebSocket, WebSocketDisconnect

from server import create_app as _create


def create_app():
    app = _create()

    @app.get("/hello", include_in_schema=False)
    async def hello():
        return {"hello": "world"}

    @app.websocket("/echo")
    async def echo(ws: WebSocket):
        await ws.accept()
        try:
            while True:
                msg = await ws.receive()
                if msg["type"] == "websocket.disconnect":
                    return
                if msg.get("text") is not None:
                    await ws.send_text(msg["text"])
                else:
                    await ws.send_bytes(msg.get("bytes") or b"")
        except (WebSocketDisconnect, RuntimeError):
            return

    return app
