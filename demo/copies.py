"""Many demonstration files out of one: the same streams under another container comment, so each has a sha256 of
its own (a new video to an inbox) and the same work to plan. For batch tests and throughput benchmarks."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from schemas import Scene, Subtask


def distinct_copies(video: Path, folder: Path, n: int, tag: str = "video") -> list[Path]:
    """``n`` remuxed copies of ``video`` in ``folder`` (``<tag>_00.mp4`` …), each with other bytes."""
    import av

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        dst = folder / f"{tag}_{i:02d}.mp4"
        with av.open(str(video)) as src, av.open(str(dst), "w") as sink:
            sink.metadata["comment"] = f"{tag} {i}"
            streams = {s.index: sink.add_stream_from_template(s) for s in src.streams}
            for packet in src.demux():
                if packet.dts is not None:
                    packet.stream = streams[packet.stream.index]
                    sink.mux(packet)
        out.append(dst)
    return out


def short_demo(out: Path, steps: Sequence[Subtask], texts: Sequence[str], scene: Scene | None = None) -> Path:
    """A narrated demonstration of ``steps`` (one spoken sentence each, piper; hand motion; H.264 + AAC) at
    320×240, 8 fps, in ``out``; ``scene`` defaults to the default pipeline's."""
    from demo.audio import synthesize_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene

    scene = scene or load_scene()
    narration = synthesize_narration(steps, texts, scene, narration_id=out.stem)
    render_demo(narration, out, scene=scene, source="piper", options=DemoOptions(fps=8, width=320, height=240))
    return out
