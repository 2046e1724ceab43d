"""Size limits (413), the binary (msgpack) batches, the committed OpenAPI document."""
from __future__ import annotations

import json

import msgpack
import numpy as np

from envcore import geodesy
from server import codec


def _bin(a):
    a = np.ascontiguousarray(a, dtype="<f8")
    return {"dtype": "<f8", "shape": list(a.shape), "data": a.tobytes()}


def test_msgpack_batch_equals_json(client):
    rng = np.random.default_rng(1)
    rs = rng.normal(size=(500, 3)) * 7e6
    raw = msgpack.packb({"r_ecef_m": _bin(rs)}, use_bin_type=True)
    r = client.post("/v1/geodesy/ecef-to-geodetic", content=raw, headers={
        "content-type": "application/msgpack", "accept": "application/msgpack"})
    assert r.status_code == 200 and r.headers["content-type"] == "application/msgpack"
    out = codec.unpack(r.content)
    lat, lon, h = geodesy.ecef_to_geodetic(rs)
    np.testing.assert_array_equal(out["lat_deg"], lat)
    np.testing.assert_array_equal(out["alt_m"], h)
    # plain msgpack lists are accepted as well, JSON answer by default
    raw = msgpack.packb({"r_ecef_m": rs[:3].tolist()})
    r = client.post("/v1/geodesy/ecef-to-geodetic", content=raw,
                    headers={"content-type": "application/msgpack"})
    np.testing.assert_array_equal(r.json()["lat_deg"], lat[:3])


def test_msgpack_garbage_is_a_4xx(client, expect_error):
    r = client.post("/v1/geodesy/ecef-to-geodetic", content=b"\xc1\xff\x00",
                    headers={"content-type": "application/msgpack"})
    expect_error(r, 422, "InputError", "body")
    bad = msgpack.packb({"r_ecef_m": {"dtype": "<f8", "shape": [2, 3], "data": b"123"}})
    r = client.post("/v1/geodesy/ecef-to-geodetic", content=bad,
                    headers={"content-type": "application/msgpack"})
    expect_error(r, 422, "InputError")
    bad = msgpack.packb({"r_ecef_m": {"dtype": "|O", "shape": [1], "data": b"1"}})
    r = client.post("/v1/geodesy/ecef-to-geodetic", content=bad,
                    headers={"content-type": "application/msgpack"})
    expect_error(r, 422, "InputError")


def test_oversized_body_is_413(tmp_path, expect_error):
    from fastapi.testclient import TestClient

    from server import Settings, create_app
    app = create_app(Settings(data_dir=str(tmp_path), max_body_bytes=10_000, max_points=100))
    with TestClient(app) as c:
        big = json.dumps({"r_ecef_m": [[7e6, 0, 0]] * 1000})
        body = expect_error(c.post("/v1/geodesy/ecef-to-geodetic", content=big,
                                   headers={"content-type": "application/json"}), 413,
                            "PayloadTooLarge")
        assert body["valid_range"] == [0, 10_000]

        def chunks():  # no Content-Length: counted as it arrives
            for _ in range(100):
                yield b" " * 1000
        expect_error(c.post("/v1/geodesy/ecef-to-geodetic", content=chunks(),
                            headers={"content-type": "application/json"}), 413,
                     "PayloadTooLarge")
        too_many = {"lat_deg": [1.0] * 101, "lon_deg": 0.0}
        body = expect_error(c.post("/v1/geodesy/geodetic-to-ecef", json=too_many), 413,
                            "PayloadTooLarge", "lat_deg")
        assert body["valid_range"] == [0, 100]
        ok = {"lat_deg": [1.0] * 100, "lon_deg": 0.0}
        assert c.post("/v1/geodesy/geodetic-to-ecef", json=ok).status_code == 200


def test_openapi_committed_equals_app():
    from server.openapi import PATH, document
    committed = json.loads(PATH.read_text())
    assert committed == document(), ("clients/openapi.json is stale: regenerate it with "
                                     "`.venv/bin/python -m server.openapi`")


def test_openapi_documents_binary_bodies_and_error_schema(app):
    doc = app.openapi()
    post = doc["paths"]["/v1/atmosphere"]["post"]
    assert set(post["requestBody"]["content"]) == {"application/json", "application/msgpack"}
    assert post["responses"]["422"]["content"]["application/json"]["schema"]["$ref"].endswith(
        "ErrorBody")
    assert "HTTPValidationError" not in json.dumps(doc)
