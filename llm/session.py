"""The model servers of one run: start what ``local:…`` names, measure what ``api_base`` points at.

A flow calls :func:`serving` with the backends its stages use; inside the ``with`` every backend that needs
it has an :class:`llm.endpoints.Endpoint` (where it answers, how fast), and every local server it started is
stopped when the ``with`` ends — also when the flow fails or is interrupted.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import ExitStack, contextmanager

from llm.endpoints import Endpoint, measure
from llm.local import LocalServer, gguf_path, is_local

OFFLINE = "offline"


def _announce(line: str) -> None:
    print(f"video2bt: model: {line}", file=sys.stderr, flush=True)


@contextmanager
def serving(
    backends: Iterable[str | None],
    api_base: str | None = None,
    *,
    announce: Callable[[str], None] = _announce,
) -> Iterator[Mapping[str, Endpoint]]:
    """Endpoints by backend name for the run's ``backends``: a ``local:…`` GGUF is served on 127.0.0.1 for
    the ``with``'s duration and measured; any other model with an ``api_base`` is measured there; offline
    stages and cloud models (no ``api_base``) get none and use the fixed timeouts."""
    endpoints: dict[str, Endpoint] = {}
    with ExitStack() as servers:
        for backend in dict.fromkeys(b for b in backends if b and b != OFFLINE):
            if is_local(backend):
                path = gguf_path(backend)
                announce(f"starting a local server for {path.name} …")
                server = servers.enter_context(LocalServer(path))
                # xllamacpp is started without a vision projector: the model reads text only
                endpoint = measure(server.litellm_model, server.api_base).model_copy(update={"vision": False})
            elif api_base:
                endpoint = measure(backend, api_base)
            else:
                continue
            announce(endpoint.describe())
            endpoints[backend] = endpoint
        yield endpoints
