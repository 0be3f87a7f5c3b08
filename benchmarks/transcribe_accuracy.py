"""Transcription accuracy on the shared narrations, primed with the scene vocabulary and unprimed.

Prints one JSON object: per language the mean WER (en, de) / CER (zh), detected-language accuracy,
the share of sentence starts matched by a segment start within 0.7 s, and the real-time factor.

    .venv/bin/python benchmarks/transcribe_accuracy.py [--narrations DIR] [--only primed|unprimed]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
# run as a script, this folder comes first on sys.path and benchmarks/perception.py would shadow the package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != ROOT / "benchmarks"]


def narrations_dir(explicit: str | None) -> Path:
    """``--narrations``, else ``$VIDEO2BT_SHARED/narrations``, else ``../shared/narrations`` beside the repo."""
    if explicit:
        return Path(explicit)
    shared = os.environ.get("VIDEO2BT_SHARED")
    return (Path(shared) if shared else ROOT.parent / "shared") / "narrations"


def evaluate(folder: Path, prime: bool, beam_size: int = 5) -> dict[str, Any]:
    """Transcribe every narration in ``folder`` and score it against its YAML ground truth."""
    import yaml

    from frontend.media import decode_audio
    from frontend.text_metrics import error_rate
    from frontend.transcribe import TranscribeOptions, transcribe_audio

    per_language: dict[str, list[float]] = {}
    language_ok = starts_ok = sentences = 0
    audio_s = wall_s = 0.0
    items = []
    for spec in sorted(folder.glob("*.yaml")):
        truth = yaml.safe_load(spec.read_text(encoding="utf-8"))
        audio = decode_audio(spec.with_suffix(".wav"))
        began = time.perf_counter()
        transcript = transcribe_audio(audio, TranscribeOptions(prime=prime, beam_size=beam_size))
        wall_s += time.perf_counter() - began
        audio_s += len(audio) / 16000
        reference = " ".join(s["text"] for s in truth["sentences"])
        rate = error_rate(reference, transcript.text, truth["language"])
        per_language.setdefault(truth["language"], []).append(rate)
        language_ok += transcript.language == truth["language"]
        seg_starts = [s.start for s in transcript.segments]
        for sentence in truth["sentences"]:
            sentences += 1
            starts_ok += any(abs(t - sentence["start_s"]) <= 0.7 for t in seg_starts)
        items.append({"id": truth["id"], "error": round(rate, 4), "text": transcript.text})
    return {
        "mean_error": {lang: round(sum(v) / len(v), 4) for lang, v in sorted(per_language.items())},
        "metric": {"en": "WER", "de": "WER", "zh": "CER"},
        "language_correct": f"{language_ok}/{len(items)}",
        "starts_within_0.7s": round(starts_ok / max(sentences, 1), 4),
        "rtf": round(wall_s / max(audio_s, 1e-9), 4),
        "items": items,
    }


def main() -> int:
    """Run the evaluation(s) and print one JSON object."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--narrations")
    parser.add_argument("--only", choices=["primed", "unprimed"])
    parser.add_argument("--beam", type=int, default=5, help="beam size (the product's default is 5)")
    args = parser.parse_args()
    folder = narrations_dir(args.narrations)
    if not folder.is_dir():
        print(json.dumps({"error": f"no narrations at {folder}"}))
        return 1
    result: dict[str, Any] = {"narrations": str(folder), "cpu_count": os.cpu_count(), "beam": args.beam}
    for mode in ("primed", "unprimed"):
        if args.only in (None, mode):
            result[mode] = evaluate(folder, prime=mode == "primed", beam_size=args.beam)
    result["load_avg_1min"] = round(os.getloadavg()[0], 2)
    print(json.dumps(result, ensure_ascii=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
