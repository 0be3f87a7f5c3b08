"""``video2bt franka-sim``: franky-sim's FR3 with the gearset, served on 127.0.0.1, and a local control channel.

A client drives the arm exactly as a real FR3 (``franky.Robot(host)``, the Franka network protocol; arm on
TCP 1337, gripper on 1338). franky-sim's UDP state socket binds every interface: run it inside a private
network namespace when others share the machine (the tests do). The control channel is what a real cell
has no equivalent of: line-delimited JSON on 127.0.0.1, one request per line, one answer per line —

- ``{"pose": NAME}`` → ``{"position": [x, y, z], "quat": [w, x, y, z]}``, the body's pose in the physics;
- ``{"set_pose": NAME, "position": [...], "quat": [...]}`` → ``{"ok": true}``: a free part is moved there
  (a disturbance, applied between two physics steps);
- ``{"state": true}`` → ``{"time": t, "qpos": [...], "coupled": bool}``: the whole physics state's positions
  (and whether the wide gripper's blades are on the fingers), for a mirror of
  the model to render from (:class:`sim.mirror.MirrorWorld`; a camera in the cell, not a robot sensor);
- ``{"model": true}`` → ``{"mjb": BASE64}``: the compiled model, once, for that mirror;
- ``{"couple": true|false}``: lock the wide gripper's blades to the fingers or park them
  (:class:`sim.franky_tool.ToolChanger`, the tool changer's output line);
- ``{"reset": true}``: every free part back where the world started, the blades parked (the arm
  is the client's to move home first: only franky moves it);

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
from sim.franky_hand import squeeze_as_commanded
from sim.franky_tool import ToolChanger, has_blades, is_coupled, set_coupled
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
    changer: ToolChanger = field(default_factory=ToolChanger)
    initial: InitialState | None = None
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
                    answer = answer_request(line, model, data, self.changer, self.initial)
                    _send(sock, json.dumps(answer).encode() + b"\n")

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


REQUESTS = (
    "{'pose': NAME}, {'set_pose': NAME, 'position': [x, y, z], 'quat': [w,x,y,z]}, {'state': true}, "
    "{'model': true}, {'couple': true|false}, {'reset': true}"
)


def _send(sock: socket.socket, payload: bytes) -> None:
    """Write a whole answer: blocking for this write only (a model is megabytes; a state line is small)."""
    sock.settimeout(10.0)
    try:
        sock.sendall(payload)
    finally:
        sock.setblocking(False)


@dataclass(frozen=True)
class InitialState:
    """The free bodies' positions and the equality switches when the world started (for ``reset``; the
    wide gripper's blades go back to the rack)."""

    qpos: tuple[tuple[int, tuple[float, ...]], ...]
    eq_active: tuple[int, ...]

    @classmethod
    def of(cls, model: mujoco.MjModel, data: mujoco.MjData) -> InitialState:
        """Record the free joints' ``qpos`` and ``eq_active`` now."""
        import mujoco

        free = int(mujoco.mjtJoint.mjJNT_FREE)
        joints = [j for j in range(model.njnt) if int(model.jnt_type[j]) == free]
        qpos = tuple(
            (j, tuple(float(v) for v in data.qpos[model.jnt_qposadr[j] : model.jnt_qposadr[j] + 7])) for j in joints
        )
        return cls(qpos=qpos, eq_active=tuple(int(v) for v in data.eq_active))

    def restore(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Put every free body back and the switches as they were."""
        import mujoco

        for j, q in self.qpos:
            adr, dof = int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j])
            data.qpos[adr : adr + 7] = q
            data.qvel[dof : dof + 6] = 0.0
        data.eq_active[:] = self.eq_active
        if has_blades(model):
            set_coupled(model, False)
        mujoco.mj_forward(model, data)


def answer_request(
    line: bytes,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    changer: ToolChanger | None = None,
    initial: InitialState | None = None,
) -> dict[str, Any]:
    """One control request → its answer (never raises: a bad request gets ``{"error": …}``)."""
    import mujoco

    try:
        request = json.loads(line)
    except ValueError:
        return {"error": f"not JSON: {line[:80]!r}; send one JSON object per line"}
    if not isinstance(request, dict) or not ({"pose", "set_pose", "state", "model", "couple", "reset"} & set(request)):
        return {"error": f"requests are {REQUESTS}"}
    if "reset" in request:
        if initial is None:
            return {"error": "this simulator kept no initial state to reset to"}
        initial.restore(model, data)
        return {"ok": True}
    if "state" in request:
        coupled = is_coupled(model) if has_blades(model) else False
        return {"time": float(data.time), "qpos": [float(v) for v in data.qpos], "coupled": coupled}
    if "model" in request:
        return {"mjb": model_bytes(model)}
    if "couple" in request:
        if changer is None:
            return {"error": "this simulator has no tool changer"}
        return changer.couple(model, data, bool(request["couple"]))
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


def model_bytes(model: mujoco.MjModel) -> str:
    """The compiled model as MJB, base64 (meshes included: a client needs no asset files)."""
    import base64

    import mujoco
    import numpy as np

    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return base64.b64encode(buffer.tobytes()).decode("ascii")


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
        squeeze_as_commanded(sim.add_robot())
        add_gearset(sim.scene, sim.worldbody, gearset_elements(scene))
        with SimulationServer(sim, hostname_candidates=[host]) as server:
            if has_blades(sim.model):
                set_coupled(sim.model, False)
            port = control.open()
            control.initial = InitialState.of(sim.model, sim.data)
            try:
                ready(ServerAddress(host=host, control_port=port))
                while not stop.is_set():
                    control.poll(sim.model, sim.data)
                    server.run_once(realtime=True)
            except KeyboardInterrupt:
                pass
            finally:
                control.close()
