"""The service plus a minimal FastAPI "hello" endpoint, in one app (the stack's floor)."""
from server import create_app as _create


def create_app():
    app = _create()

    @app.get("/hello", include_in_schema=False)
    async def hello():
        return {"hello": "world"}

    return app
