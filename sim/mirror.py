"""A client's copy of the Franka simulator's MuJoCo world, kept in step over the control channel.

The simulator process owns the physics; a client that wants to *see* it (perception's camera, the study's
disturber, the ground truth that scores a run) fetches the compiled model once (``{"model": true}``) and
then the positions of every body (``{"state": true}``) whenever it looks. The mirror never steps physics:
it is a camera's view of the cell, not a robot sensor, and the plant drives the arm only through franky.
"""

from __future__ import annotations

import base64
import json
import socket
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene
from sim.errors import SimError
from sim.franky_tool import has_blades, is_coupled, set_coupled

Pose = tuple[NDArray[np.float64], NDArray[np.float64]]


class ControlClient:
    """One JSON-lines connection to ``video2bt franka-sim``'s control channel."""

    def __init__(self, host: str, port: int, timeout: float = 30.0) -> None:
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout)
        except OSError as exc:
            raise SimError(
                f"no Franka simulator control channel at {host}:{port} ({exc}); start `video2bt franka-sim` "
                "or give its --control-port"
            ) from None
        self._file = self._sock.makefile("rwb")
        self.address = f"{host}:{port}"

    def ask(self, request: dict[str, Any]) -> dict[str, Any]:
        """Send one request, return its answer; an ``error`` answer raises :class:`SimError` with its text."""
        try:
            self._file.write(json.dumps(request).encode() + b"\n")
            self._file.flush()
            line = self._file.readline()
        except OSError as exc:
            raise SimError(f"the simulator's control channel at {self.address} failed: {exc}") from None
        if not line:
            raise SimError(f"the simulator at {self.address} closed its control channel (did it stop?)")
        answer: dict[str, Any] = json.loads(line)
        if "error" in answer:
            raise SimError(f"simulator: {answer['error']}")
        return answer

    def close(self) -> None:
        """Close the connection."""
        self._file.close()
        self._sock.close()


class MirrorWorld:
    """The simulator's model and the latest synced state: ``model``, ``data``, ``time``, named poses."""

    def __init__(self, client: ControlClient, scene: Scene) -> None:
        import mujoco

        self._mj = mujoco
        self.client = client
        self.scene = scene
        blob = base64.b64decode(client.ask({"model": True})["mjb"])
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "franky_world.mjb"
            path.write_bytes(blob)
            self.model = mujoco.MjModel.from_binary_path(str(path))
        self.data = mujoco.MjData(self.model)
        self.syncs = 0
        self.sync()

    @property
    def time(self) -> float:
        """Simulated seconds of the simulator's clock at the last sync."""
        return float(self.data.time)

    def sync(self) -> None:
        """Copy the simulator's positions now and recompute kinematics and contacts."""
        state = self.client.ask({"state": True})
        qpos = np.asarray(state["qpos"], float)
        if qpos.shape != (self.model.nq,):
            raise SimError(f"the simulator sent {qpos.shape[0]} positions, its model has {self.model.nq}")
        self.data.qpos[:] = qpos
        self.data.time = float(state["time"])
        if has_blades(self.model) and bool(state.get("coupled")) != is_coupled(self.model):
            set_coupled(self.model, bool(state.get("coupled")))
        self._mj.mj_forward(self.model, self.data)
        self.syncs += 1

    def body_pose(self, name: str) -> Pose:
        """(position, quaternion w x y z) of a body at the last sync."""
        body = self.data.body(self._body(name))
        return body.xpos.copy(), body.xquat.copy()

    def set_body_pose(self, name: str, pos: Sequence[float], quat: Sequence[float] | None = None) -> None:
        """Move a free part inside the simulator (a disturbance), then sync."""
        request: dict[str, Any] = {"set_pose": name, "position": [float(v) for v in pos]}
        if quat is not None:
            request["quat"] = [float(v) for v in quat]
        self.client.ask(request)
        self.sync()

    def couple(self, on: bool) -> None:
        """Lock (``on``) or park the wide gripper's blades: the tool changer's output line."""
        self.client.ask({"couple": bool(on)})

    def _body(self, name: str) -> int:
        bid = int(self._mj.mj_name2id(self.model, self._mj.mjtObj.mjOBJ_BODY, name))
        if bid < 0:
            raise SimError(f"the simulator's world has no body {name!r}")
        return bid

    def close(self) -> None:
        """Close the control connection."""
        self.client.close()
