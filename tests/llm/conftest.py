"""A tiny OpenAI-compatible HTTP server on 127.0.0.1 that behaves as real servers misbehave.

``OpenAIStub`` answers ``/v1/chat/completions`` either by forwarding to a real server (``upstream``: e.g. a
llama.cpp server with SmolLM2) or with a canned answer; it can refuse the ``json_schema`` response format
with HTTP 500 (what llama-cpp-python's server does), refuse images (llama.cpp without a projector), and turn
slow after its first answers. Every request body is kept in ``requests``.
"""

from __future__ import annotations

import json
import threading
import time
import urllib.request
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

CANNED = json.dumps({"subtasks": [{"skill": "insert", "part": "gear1", "target": "shaft1"}]})


class OpenAIStub:
    """See the module docstring; ``slow_after``: answers after the first N wait ``slow_s`` seconds."""

    def __init__(
        self,
        *,
        upstream: str | None = None,
        refuse_json_schema: bool = False,
        refuse_images: bool = False,
        slow_after: int | None = None,
        slow_s: float = 0.0,
        answer: str = CANNED,
    ) -> None:
        self.upstream, self.answer = upstream, answer
        self.refuse_json_schema, self.refuse_images = refuse_json_schema, refuse_images
        self.slow_after, self.slow_s = slow_after, slow_s
        self.requests: list[dict[str, Any]] = []
        self.refused: list[str] = []
        self._lock = threading.Lock()
        stub = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:  # quiet
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))) or b"{}")
                status, payload = stub.handle(body)
                data = json.dumps(payload).encode()
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (a timeout): that is the point of a slow stub

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.server.daemon_threads = True
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    @property
    def api_base(self) -> str:
        return f"http://127.0.0.1:{self.server.server_address[1]}/v1"

    def handle(self, body: dict[str, Any]) -> tuple[int, dict[str, Any]]:
        with self._lock:
            self.requests.append(body)
            n = len(self.requests)
        fmt = body.get("response_format") or {}
        if self.refuse_json_schema and fmt.get("type") == "json_schema":
            self.refused.append("json_schema")
            # llama-cpp-python's server: a validation error of its request model, as HTTP 500
            return 500, {"error": {"message": "1 validation error: response_format.type Input should be 'text' or "
                                   "'json_object'", "type": "internal_server_error"}}  # fmt: skip
        images = any(
            isinstance(p, dict) and p.get("type") == "image_url"
            for m in body.get("messages", [])
            if isinstance(m.get("content"), list)
            for p in m["content"]
        )
        if self.refuse_images and images:
            self.refused.append("images")
            return 500, {"error": {"message": "image input is not supported - hint: if this is unexpected, you "
                                   "may need to provide the mmproj", "type": "server_error"}}  # fmt: skip
        if self.slow_after is not None and n > self.slow_after:
            time.sleep(self.slow_s)
        if self.upstream:
            request = urllib.request.Request(
                self.upstream.rstrip("/") + "/chat/completions",
                data=json.dumps(body).encode(),
                headers={"Content-Type": "application/json"},
            )
            with urllib.request.urlopen(request, timeout=600) as response:
                return 200, json.loads(response.read())
        return 200, {
            "id": f"stub-{n}",
            "object": "chat.completion",
            "created": int(time.time()),
            "model": body.get("model", "stub"),
            "choices": [
                {"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": self.answer}}
            ],
            "usage": {"prompt_tokens": 10, "completion_tokens": 8, "total_tokens": 18},
        }

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()


@pytest.fixture
def stub() -> Iterator[type[OpenAIStub]]:
    """Make stubs (``stub(refuse_json_schema=True, …)``); all are shut down after the test."""
    made: list[OpenAIStub] = []

    class Made(OpenAIStub):
        def __init__(self, **kwargs: Any) -> None:
            super().__init__(**kwargs)
            made.append(self)

    yield Made
    for s in made:
        s.close()
