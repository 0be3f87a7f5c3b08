"""``video2bt franka-sim``: franky-sim's FR3 with the gearset, served on 127.0.0.1, and a local control channel.

A client drives the arm exactly as a real FR3 (``franky.Robot(host)``, the Franka network protocol; arm on
TCP 1337, gripper on 1338). franky-sim's UDP state socket binds every interface: run it inside a private
network namespace when others share the machine (the tests do). The control channel is what a real cell
has no equivalent of: line-delimited JSON on 127.0.0.1, one request per line, one answer per line —

- ``{"pose": NAME}`` → ``{"position": [x, y, z], "quat": [w, x, y, z]}``, the body's pose in the physics;
- ``{"set_pose": NAME, "position": [...], "quat": [...]}`` → ``{"ok": true}``: a free part is moved there
  (a disturbance, applied between two physics steps);

anything else → ``{"error": "…"}`` naming what is valid.
"""

from __future__ import annotations

import json
import select
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from schemas.scene import Scene
from sim.errors import SimError
from sim.franky_world import FRANKA_EXTRA, add_gearset, gearset_elements

if TYPE_CHECKING:
    import mujoco

ARM_PORT, GRIPPER_PORT = 1337, 1338
"""The ports libfranka uses; franky-sim listens on them."""


@dataclass(frozen=True)
class ServerAddress:
    """Where the simulator listens."""

    host: str
    control_port: int
    arm_port: int = ARM_PORT
    gripper_port: int = GRIPPER_PORT

    def describe(self) -> str:
        """One line for the user."""
        return (
            f"FR3 simulator for franky on {self.host} (arm {self.arm_port}, gripper {self.gripper_port}); "
            f"control channel 127.0.0.1:{self.control_port}; Ctrl-C stops it"
        )


@dataclass
class ControlChannel:
    """The JSON-lines control socket, polled between physics steps (never blocks the 1 kHz loop)."""

    port: int
    _listener: socket.socket | None = field(default=None, init=False)
    _clients: dict[socket.socket, bytes] = field(default_factory=dict, init=False)

    def open(self) -> int:
        """Bind 127.0.0.1:``port`` (0: a free one); returns the port."""
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(("127.0.0.1", self.port))
        except OSError as exc:
            sock.close()
            busy = f"control port 127.0.0.1:{self.port} is not free ({exc}); pick another --control-port"
            raise SimError(busy) from None
        sock.listen()
        sock.setblocking(False)
        self._listener = sock
        self.port = int(sock.getsockname()[1])
        return self.port

    def poll(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Accept connections and answer every complete request line that has arrived."""
        assert self._listener is not None
        readable, _, _ = select.select([self._listener, *self._clients], [], [], 0)
        for sock in readable:
            if sock is self._listener:
                conn, _ = self._listener.accept()
                conn.setblocking(False)
                self._clients[conn] = b""
                continue
            chunk = sock.recv(65536)
            if not chunk:
                self._drop(sock)
                continue
            buffer = self._clients[sock] + chunk
            *lines, rest = buffer.split(b"\n")
            self._clients[sock] = rest
            for line in lines:
                if line.strip():
                    answer = answer_request(line, model, data)
                    sock.sendall(json.dumps(answer).encode() + b"\n")

    def _drop(self, sock: socket.socket) -> None:
        self._clients.pop(sock, None)
        sock.close()

    def close(self) -> None:
        """Close every socket."""
        for sock in list(self._clients):
            self._drop(sock)
        if self._listener is not None:
            self._listener.close()
            self._listener = None


def answer_request(line: bytes, model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, Any]:
    """One control request → its answer (never raises: a bad request gets ``{"error": …}``)."""
    import mujoco

    try:
        request = json.loads(line)
    except ValueError:
        return {"error": f"not JSON: {line[:80]!r}; send one JSON object per line"}
    if not isinstance(request, dict) or not ({"pose", "set_pose"} & set(request)):
        return {"error": "requests are {'pose': NAME} or {'set_pose': NAME, 'position': [x, y, z], 'quat': [w,x,y,z]}"}
    name = str(request.get("pose") or request.get("set_pose"))
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if bid < 0:
        return {"error": f"no body {name!r}; free bodies: {free_bodies(model)}"}
    if "pose" in request:
        return {"position": [float(v) for v in data.xpos[bid]], "quat": [float(v) for v in data.xquat[bid]]}
    adr = model.body_jntadr[bid]
    if model.body_jntnum[bid] != 1 or model.jnt_type[adr] != mujoco.mjtJoint.mjJNT_FREE:
        return {"error": f"{name!r} is fixed in the world; only free parts can be moved"}
    try:
        position = [float(v) for v in request["position"]][:3]
        quat = [float(v) for v in request.get("quat", (1.0, 0.0, 0.0, 0.0))][:4]
    except (KeyError, TypeError, ValueError):
        return {"error": "set_pose needs 'position': [x, y, z] (metres) and optionally 'quat': [w, x, y, z]"}
    if len(position) != 3 or len(quat) != 4:
        return {"error": "set_pose needs 3 position and 4 quaternion values"}
    qadr, vadr = int(model.jnt_qposadr[adr]), int(model.jnt_dofadr[adr])
    data.qpos[qadr : qadr + 7] = [*position, *quat]
    data.qvel[vadr : vadr + 6] = 0.0
    mujoco.mj_forward(model, data)
    return {"ok": True}


def free_bodies(model: mujoco.MjModel) -> list[str]:
    """Bodies on a free joint: the parts a disturbance can move."""
    import mujoco

    free = int(mujoco.mjtJoint.mjJNT_FREE)
    return sorted(
        model.body(i).name
        for i in range(1, model.nbody)
        if model.body_jntnum[i] == 1 and int(model.jnt_type[model.body_jntadr[i]]) == free
    )


def serve(
    scene: Scene,
    host: str = "127.0.0.1",
    control_port: int = 0,
    *,
    ready: Callable[[ServerAddress], None] = lambda address: None,
    stop: threading.Event | None = None,
) -> None:
    """Run the FR3 simulator with ``scene``'s gearset until ``stop`` is set or Ctrl-C (blocks)."""
    try:
        from franky_sim import SimulationServer
        from franky_sim.mujoco_simulator import MujocoSimulator
    except ImportError as exc:
        raise SimError(f"the Franka simulator is not installed ({exc.name}): {FRANKA_EXTRA}") from None
    stop = stop or threading.Event()
    control = ControlChannel(control_port)
    with MujocoSimulator(enable_visualization=False) as sim:
        sim.add_robot()
        add_gearset(sim.scene, sim.worldbody, gearset_elements(scene))
        with SimulationServer(sim, hostname_candidates=[host]) as server:
            port = control.open()
            try:
                ready(ServerAddress(host=host, control_port=port))
                while not stop.is_set():
                    control.poll(sim.model, sim.data)
                    server.run_once(realtime=True)
            except KeyboardInterrupt:
                pass
            finally:
                control.close()
