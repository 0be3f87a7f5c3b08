"""Local GGUF models: naming them, and a real llama.cpp server (xllamacpp) with SmolLM2 answering litellm."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

from llm import complete
from llm.errors import LLMError
from llm.local import LocalServer, gguf_path, is_local
from llm.session import serving


def test_local_names_resolve_to_a_gguf_or_say_what_is_wrong(tmp_path: Path) -> None:
    assert is_local("local:smollm2") and not is_local("openai/gpt-4o") and not is_local(None)
    assert gguf_path("local:smollm2").read_bytes()[:4] == b"GGUF"
    with pytest.raises(LLMError, match=r"no GGUF file at .*missing\.gguf.*local:smollm2"):
        gguf_path(f"local:{tmp_path / 'missing.gguf'}")
    fake = tmp_path / "model.gguf"
    fake.write_text("not a model")
    with pytest.raises(LLMError, match="is not a GGUF model file"):
        gguf_path(f"local:{fake}")


@pytest.mark.slow
def test_a_real_local_server_answers_litellm_under_a_schema_on_loopback_only() -> None:
    with LocalServer(gguf_path("local:smollm2")) as server:
        assert server.api_base.startswith("http://127.0.0.1:")
        schema = {
            "type": "json_schema",
            "json_schema": {
                "name": "colour",
                "strict": True,
                "schema": {
                    "type": "object",
                    "properties": {"colour": {"type": "string", "enum": ["red", "green", "blue"]}},
                    "required": ["colour"],
                    "additionalProperties": False,
                },
            },
        }
        text = complete(
            server.litellm_model,
            [{"role": "user", "content": "Name a colour of the sky as JSON."}],
            schema,
            api_base=server.api_base,
            api_key="no-key",
            max_tokens=24,
            timeout_s=120,
        )
        import json

        assert json.loads(text)["colour"] in {"red", "green", "blue"}  # the grammar holds it to the enum
        # bound to loopback only: another address of this host is refused
        outside = _non_loopback_address()
        if outside is not None:
            with socket.socket() as s, pytest.raises(OSError):
                s.settimeout(2)
                s.connect((outside, server.port))
        port = server.port
    with socket.socket() as s, pytest.raises(OSError):
        s.connect(("127.0.0.1", port))  # stopped with the ``with``


@pytest.mark.slow
def test_serving_a_local_model_measures_it_and_stops_it() -> None:
    said: list[str] = []
    with serving(["local:smollm2"], announce=said.append) as endpoints:
        endpoint = endpoints["local:smollm2"]
        assert endpoint.model == "openai/SmolLM2-135M-Instruct.Q4_1" and endpoint.vision is False
        assert endpoint.tokens_per_s and endpoint.tokens_per_s > 0
        port = int(str(endpoint.api_base).rsplit(":", 1)[1].split("/")[0])
    with socket.socket() as s, pytest.raises(OSError):
        s.connect(("127.0.0.1", port))
    assert "starting a local server" in said[0] and "tokens/s" in said[1]


def _non_loopback_address() -> str | None:
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("10.255.255.255", 1))  # no packet is sent; this picks the outward interface
            address = str(s.getsockname()[0])
    except OSError:
        return None
    return None if address.startswith("127.") else address


@pytest.mark.slow
def test_model_serve_prints_what_to_pass_answers_and_stops_on_ctrl_c() -> None:
    import os
    import re
    import signal
    import subprocess
    import sys
    import time

    env = os.environ | {"PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "model", "serve", "local:smollm2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        lines = [proc.stdout.readline() for _ in range(2)]
        use = re.search(r"use: --model (openai/\S+) --api-base (http://127\.0\.0\.1:\d+/v1)", lines[1])
        assert use, lines
        assert "tokens/s" in lines[0]
        text = complete(use.group(1), [{"role": "user", "content": "Say OK."}], api_base=use.group(2),
                        max_tokens=4, timeout_s=120)  # fmt: skip
        assert text.strip()
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        assert proc.wait(timeout=10) == 0
        assert time.monotonic() - start < 5
    finally:
        if proc.poll() is None:
            proc.kill()
