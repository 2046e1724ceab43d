"""The seeded WebSocket fuzzer (bench/_wsfuzz.py) against both streams: every malformed,
oversized, out-of-order, mistyped or binary-garbage message gets an error message (or, above
the transport limit, the documented close code 1009), the server stays up and the bystander
clients (a vehicle stream and a scene subscriber) see no error."""
import os

import pytest

MESSAGES = int(os.environ.get("FUZZ_WS_MESSAGES", "4000"))   # per seed
LIMIT = 65536                 # ENVCORE_MAX_WS_MESSAGE_BYTES of the fuzzed service
TRANSPORT = 4 * LIMIT         # uvicorn's ws_max_size, as `envcore serve` sets it


@pytest.fixture(scope="module")
def fuzzed(tmp_path_factory):
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("wsfuzz"),
                    env={"ENVCORE_MAX_WS_MESSAGE_BYTES": str(LIMIT)},
                    args=("--ws-max-size", str(TRANSPORT))) as srv:
        yield srv


@pytest.mark.parametrize("seed", [1, 2])
def test_ws_fuzz(fuzzed, seed, capsys):
    from bench import _wsfuzz
    res = _wsfuzz.run(fuzzed.ws_url, fuzzed.url, seed=seed, messages=MESSAGES,
                      max_message_bytes=LIMIT, transport_limit=TRANSPORT)
    st = res["stats"]
    with capsys.disabled():
        print(f"\nws fuzz seed {seed}: {st['stream_messages']} stream messages "
              f"({st['samples']} samples, {st['stream_errors']} errors), "
              f"{st['scene_messages']} scene messages ({st['scene_errors']} errors), "
              f"closes {st['closes']}, {st['disconnects']} abrupt disconnects, bystander "
              f"{res['bystander_samples']} samples / {res['bystander_scene_states']} scene "
              f"states, {res['elapsed_s']:.1f} s")
    assert not res["problems"], "\n".join(res["problems"][:20])
    assert st["stream_errors"] > 0 and st["samples"] > 0 and st["scene_errors"] > 0
    assert set(st["closes"]) <= _wsfuzz.DOCUMENTED_CLOSE, st["closes"]
    assert st["closes"].get(1009) == 1 and st["closes"].get(4404) == 3
    log = fuzzed.log()
    assert "Traceback" not in log, log[-3000:]


def test_the_same_seed_sends_the_same_messages():
    import random

    from bench import _wsfuzz
    ra, rb = random.Random(5), random.Random(5)
    a = [_wsfuzz.stream_message(ra, i, 100)[0] for i in range(200)]
    b = [_wsfuzz.stream_message(rb, i, 100)[0] for i in range(200)]
    assert a == b
