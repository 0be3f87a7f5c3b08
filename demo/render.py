"""Render a narrated "human demonstration" video: a hand assembling the gearset, no robot, narration as audio.

``render_demo(narration, out)`` writes ``out`` (MP4: H.264 video + AAC narration) and the ground-truth
sidecar ``out.with_suffix(".json")`` (:class:`~demo.values.DemoTruth`). Both appear only complete.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from demo.motion import MotionPlan, Placement, plan_motion
from demo.mux import Progress, write_mp4
from demo.values import DemoError, DemoTruth, Narration

if TYPE_CHECKING:
    import mujoco

    from schemas.scene import Scene


@dataclass(frozen=True)
class DemoOptions:
    """Video settings: frame rate, size, and the camera (a camera of the gearset world or a viewpoint of the scene,
    :func:`sim.model.demonstration_cameras`)."""

    fps: int = 24
    width: int = 640
    height: int = 480
    camera: str = "demo"


@dataclass(frozen=True)
class DemoWorld:
    """The compiled demonstration world and the hand's motion through it."""

    model: mujoco.MjModel
    plan: MotionPlan
    parts: tuple[str, ...]


def camera_names(scene: Scene) -> tuple[str, ...]:
    """The cameras a demonstration can be rendered from: the gearset world's own and the scene's viewpoints."""
    from sim.model import demonstration_cameras

    return tuple(c.name for c in demonstration_cameras(scene))


def sidecar_path(video: Path) -> Path:
    """Where the ground truth of ``video`` is written: same folder and stem, ``.json``."""
    return video.with_suffix(".json")


def build_demo_world(narration: Narration, scene: Scene) -> DemoWorld:
    """Compile the gearset (no robot) with the hand, settle the goal poses, plan the motion to the narration."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from demo.scene import REST, add_hand, part_grip, placement, settle_goals
    from sim.model import build_spec, demonstration_cameras

    spec = build_spec(scene, with_robot=False, cameras=demonstration_cameras(scene))
    add_hand(spec)
    spec.visual.quality.offsamples = 0
    for light in spec.lights:
        light.castshadow = False
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    parts = tuple(p for p in scene.ids("part"))
    starts = {p: placement(data, p) for p in parts}
    goals = settle_goals(model, narration.steps, scene)
    grips = {s.part: part_grip(scene, s.part, starts[s.part]) for s in narration.steps}
    plan = plan_motion(
        narration.steps,
        narration.sentences,
        narration.duration_s,
        starts=starts,
        goals=goals,
        grips=grips,
        rest=REST,
    )
    return DemoWorld(model=model, plan=plan, parts=parts)


def render_frames(world: DemoWorld, times: np.ndarray, options: DemoOptions) -> Iterator[np.ndarray]:
    """RGB frames (H×W×3 uint8) of the demonstration at the given times, from ``options.camera``."""
    import mujoco

    from demo.scene import set_hand

    model = world.model
    if options.width > model.vis.global_.offwidth or options.height > model.vis.global_.offheight:
        model.vis.global_.offwidth = max(options.width, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(options.height, model.vis.global_.offheight)
    cams = [model.camera(i).name for i in range(model.ncam)]
    if options.camera not in cams:
        raise DemoError(f"unknown camera {options.camera!r}; valid: {cams}")
    data = mujoco.MjData(model)
    addr = {p: int(model.joint(f"{p}_free").qposadr[0]) for p in world.parts}
    renderer = mujoco.Renderer(model, options.height, options.width)
    try:
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        for t in times:
            parts, hand = world.plan.at(float(t))
            data.qpos[:] = model.qpos0
            for part, pose in parts.items():
                _set_free(data.qpos, addr[part], pose)
            set_hand(model, data, hand)
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            renderer.update_scene(data, camera=options.camera)
            yield renderer.render()
    finally:
        renderer.close()


def render_demo(
    narration: Narration,
    out: Path,
    *,
    scene: Scene | None = None,
    source: str = "",
    options: DemoOptions | None = None,
    progress: Progress | None = None,
) -> DemoTruth:
    """Render ``narration`` as a demonstration video at ``out`` plus its sidecar; returns the ground truth."""
    if scene is None:
        from specs import load_scene

        scene = load_scene()
    options = options or DemoOptions()
    if options.fps <= 0 or options.width < 16 or options.height < 16:
        raise DemoError(f"bad video settings {options}; need fps > 0 and a size of at least 16×16")
    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise DemoError(f"output {str(out)!r} must end in .mp4")
    world = build_demo_world(narration, scene)
    n_frames = max(1, round(narration.duration_s * options.fps))
    truth = DemoTruth(
        id=narration.id,
        language=narration.language,
        video=out.name,
        duration_s=round(n_frames / options.fps, 3),
        fps=options.fps,
        width=options.width,
        height=options.height,
        camera=options.camera,
        source=source or narration.id,
        tts_engine=narration.tts_engine,
        steps=narration.steps,
        sentences=narration.sentences,
        step_timings=world.plan.timings(),
    )
    times = np.arange(n_frames) / options.fps
    frames = render_frames(world, times, options)
    write_mp4(
        out,
        frames,
        n_frames=n_frames,
        fps=options.fps,
        audio=narration.audio,
        sample_rate=narration.sample_rate,
        progress=progress,
    )
    _write_atomic(sidecar_path(out), truth.model_dump_json(indent=2) + "\n")
    return truth


def _set_free(qpos: np.ndarray, adr: int, pose: Placement) -> None:
    qpos[adr : adr + 3] = pose.pos
    qpos[adr + 3 : adr + 7] = pose.quat


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
