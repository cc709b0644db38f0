"""The simulated camera's renderer in a child process: a replica of the cell in a PyBullet
client of its own, posed from a snapshot of the stepping cell and rendered there, so that
rendering (about a second of one core per frame) never holds the simulation's interpreter
lock and the arm keeps real time.
"""

from __future__ import annotations

import multiprocessing as mp
from typing import Any

from sim_backend.config import SimSetup

_CTX = mp.get_context("spawn")
STARTUP_TIMEOUT_S = 600.0
RENDER_TIMEOUT_S = 300.0
NICENESS = 5
"""The child runs this much nicer than the cell: on a busy machine the arm keeps its real time."""


def _serve(conn: Any, setup: SimSetup) -> None:  # pragma: no cover - runs in the child
    import os

    os.nice(NICENESS)
    from placebot.shapes.registry import get_shape
    from sim_backend.calibration_board import held_shape
    from sim_backend.camera_node import apply_state, labels, painted_bodies
    from sim_backend.cell import SimCell
    from sim_backend.stereo_camera import render_stereo, whiten

    a = setup.area
    obj, area = held_shape(setup.sim.object), get_shape(a.shape, "area")
    replica = SimCell(setup.sim, obj, area, a.T_base_area, area_name=a.name)
    whiten(replica.client_id)
    albedo_of = painted_bodies(replica)
    conn.send(("ready", labels(replica)))
    try:
        while True:
            msg = conn.recv()
            if msg is None:
                break
            state, seq = msg
            try:
                apply_state(replica, state)
                cap = render_stereo(replica.client_id, setup.camera, state["time_s"], seq, albedo_of)
                conn.send(("ok", cap))
            except Exception as exc:
                conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        replica.close()


class RenderWorker:
    """The child process; :meth:`render` blocks the calling thread (not the interpreter)."""

    def __init__(self, setup: SimSetup) -> None:
        self._conn, child = _CTX.Pipe()
        self._proc = _CTX.Process(target=_serve, args=(child, setup), name="sim-camera-render", daemon=True)
        self._proc.start()
        child.close()
        if not self._conn.poll(STARTUP_TIMEOUT_S):
            self.close()
            raise RuntimeError(f"the camera's render process did not start within {STARTUP_TIMEOUT_S:g} s")
        _, self.labels = self._conn.recv()

    def render(self, state: dict[str, Any], seq: int) -> Any:
        try:
            self._conn.send((state, seq))
            if not self._conn.poll(RENDER_TIMEOUT_S):
                raise RuntimeError(f"the camera's render process gave no frame within {RENDER_TIMEOUT_S:g} s")
            kind, value = self._conn.recv()
        except (EOFError, OSError) as exc:
            raise RuntimeError(f"the camera's render process ended: {exc}") from exc
        if kind != "ok":
            raise RuntimeError(value)
        return value

    def close(self) -> None:
        """End the child at once (a frame being rendered is dropped)."""
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join(timeout=5.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join(timeout=5.0)
        self._conn.close()
