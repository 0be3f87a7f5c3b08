"""What a local model costs planning on this machine. Prints one JSON object.

Serves a GGUF (default ``local:smollm2``, SmolLM2-135M) with llama.cpp on 127.0.0.1 as the ``plan`` command
does, measures its speed with the same probe, then interprets ``--items`` shared narrations' ground-truth
sentences (a transcript made from the YAML: the speech recognition is not what is measured here) through
the real model backend, side by side with the offline planner on the same transcripts. Reports tokens/s
(generation and prompt), seconds per interpret call, the model/offline time ratio, and how many answers
were refused.

    .venv/bin/python benchmarks/local_model.py [--model local:smollm2] [--items 5] [--threads N]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="local:smollm2")
    parser.add_argument("--items", type=int, default=5)
    parser.add_argument("--threads", type=int)
    parser.add_argument(
        "--narrations", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "narrations"
    )
    args = parser.parse_args()
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

    import yaml

    from llm.endpoints import measure
    from llm.local import LocalServer, gguf_path
    from planning.interpret import interpret_offline, transcript_of
    from planning.model import ModelBackend
    from specs import load_domain, load_scene

    scene, domain = load_scene(), load_domain()
    docs = [yaml.safe_load(p.read_text(encoding="utf-8")) for p in sorted(args.narrations.glob("*.yaml"))]
    docs = [d for d in docs if isinstance(d, dict) and "sentences" in d][: args.items]
    transcripts = [transcript_of([s["text"] for s in d["sentences"]], d["language"]) for d in docs]
    start = time.perf_counter()
    with LocalServer(gguf_path(args.model), threads=args.threads) as server:
        started_s = time.perf_counter() - start
        endpoint = measure(server.litellm_model, server.api_base)
        model_s, offline_s, refused, answers = [], [], 0, 0
        for transcript in transcripts:
            backend = ModelBackend(args.model, accept_draft=True, endpoint=endpoint)
            t = time.perf_counter()
            plan = backend.interpret(transcript, scene, domain)
            model_s.append(time.perf_counter() - t)
            refused += len(plan.rejected)
            answers += 1 + len(plan.rejected) - sum(r.outcome == "drafted" for r in plan.rejected)
            t = time.perf_counter()
            interpret_offline(transcript, scene, domain)
            offline_s.append(time.perf_counter() - t)
    print(
        json.dumps(
            {
                "model": args.model,
                "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
                "server_start_s": round(started_s, 2),
                "tokens_per_s": round(endpoint.tokens_per_s or 0.0, 1),
                "prompt_tokens_per_s": round(endpoint.prompt_tokens_per_s or 0.0, 1),
                "items": len(transcripts),
                "interpret_call_s_median": round(statistics.median(model_s), 2),
                "interpret_call_s_max": round(max(model_s), 2),
                "offline_interpret_s_median": round(statistics.median(offline_s), 4),
                "model_over_offline": round(statistics.median(model_s) / max(statistics.median(offline_s), 1e-6), 1),
                "answers": answers,
                "answers_refused": refused,
            }
        )
    )


if __name__ == "__main__":
    main()
