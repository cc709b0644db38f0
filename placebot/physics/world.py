"""A headless PyBullet world holding shapes as compound convex bodies.

Each convex part becomes one convex-hull child of a compound collision shape (written once per
process as one multi-object OBJ file, since PyBullet builds hulls from files). Dynamic bodies get the exact
mass, centre of mass and principal inertia of the union of their parts, not Bullet's
bounding-box estimate. PyBullet reports and resets a body's *inertial* frame; this module
converts to and from the shape's model frame, so callers only see ``T_world_model``.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from placebot.geometry.transforms import invert, make_pose, matrix_from_quat, quat_from_matrix
from placebot.physics._pybullet import connect_direct, pb
from placebot.physics.config import PhysicsConfig
from placebot.physics.errors import PhysicsError
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)

_PART_DIR: Path | None = None


def _part_dir() -> Path:
    global _PART_DIR
    if _PART_DIR is None:
        _PART_DIR = Path(tempfile.mkdtemp(prefix="placebot-parts-"))
        atexit.register(shutil.rmtree, _PART_DIR, True)
    return _PART_DIR


def _parts_file(shape: Shape) -> str:
    """One OBJ file holding every convex part as its own ``o`` object, named by a digest of
    the geometry. PyBullet turns each object of such a file into one convex-hull child of a
    compound shape, with no limit on their number (``createCollisionShapeArray`` silently
    keeps only the first 16)."""
    h = hashlib.sha1()
    for part in shape.parts:
        h.update(np.ascontiguousarray(part.vertices, dtype=np.float64).tobytes())
    path = _part_dir() / f"{h.hexdigest()[:24]}.obj"
    if not path.exists():
        lines, base = [], 1
        for k, part in enumerate(shape.parts):
            lines.append(f"o part_{k:03d}")
            lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in part.vertices]
            lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in part.faces]
            base += len(part.vertices)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text("\n".join(lines) + "\n")
        tmp.replace(path)
    return str(path)


@dataclass(frozen=True)
class Body:
    """A body in a world: its PyBullet id and the model-to-inertial transform."""

    uid: int
    T_model_inertial: np.ndarray
    T_inertial_model: np.ndarray
    mass_kg: float


class PhysicsWorld:
    """One PyBullet DIRECT client. Use as a context manager; ``close()`` frees it."""

    def __init__(self, config: PhysicsConfig | None = None) -> None:
        self.config = config or PhysicsConfig()
        self.cid = connect_direct()
        if self.cid < 0:
            raise PhysicsError("could not start a PyBullet DIRECT client")
        pb.resetSimulation(physicsClientId=self.cid)
        pb.setGravity(0.0, 0.0, -self.config.gravity_m_s2, physicsClientId=self.cid)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.config.time_step_s,
            numSolverIterations=self.config.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            physicsClientId=self.cid,
        )
        self._shape_cache: dict[int, int] = {}

    def __enter__(self) -> PhysicsWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self.cid >= 0:
            pb.disconnect(physicsClientId=self.cid)
            self.cid = -1

    def _collision_shape(self, shape: Shape) -> int:
        key = id(shape)
        if key not in self._shape_cache:
            sid = pb.createCollisionShape(
                pb.GEOM_MESH, fileName=_parts_file(shape), meshScale=[1.0, 1.0, 1.0], physicsClientId=self.cid
            )
            if sid < 0:
                raise PhysicsError(f"PyBullet could not build the collision shape of {shape.name!r}")
            self._shape_cache[key] = sid
        return self._shape_cache[key]

    def _set_contact_dynamics(self, uid: int) -> None:
        c = self.config
        pb.changeDynamics(
            uid,
            -1,
            lateralFriction=c.friction,
            rollingFriction=c.rolling_friction,
            spinningFriction=c.spinning_friction,
            restitution=c.restitution,
            linearDamping=c.linear_damping,
            angularDamping=c.angular_damping,
            collisionMargin=c.collision_margin_m,
            physicsClientId=self.cid,
        )

    def add_static(self, shape: Shape, T_world_model: np.ndarray | None = None) -> Body:
        """Add ``shape`` as a fixed body (mass 0) at ``T_world_model``."""
        T = np.eye(4) if T_world_model is None else T_world_model
        uid = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=self._collision_shape(shape),
            basePosition=T[:3, 3].tolist(),
            baseOrientation=quat_from_matrix(T[:3, :3]).tolist(),
            physicsClientId=self.cid,
        )
        self._set_contact_dynamics(uid)
        return Body(uid, np.eye(4), np.eye(4), 0.0)

    def add_dynamic(self, shape: Shape, T_world_model: np.ndarray | None = None) -> Body:
        """Add ``shape`` as a free rigid body with its exact mass and inertia."""
        evals, evecs = np.linalg.eigh(shape.inertia_kg_m2)
        if np.linalg.det(evecs) < 0:
            evecs[:, 0] = -evecs[:, 0]
        T_model_inertial = make_pose(evecs, shape.com_m)
        uid = pb.createMultiBody(
            baseMass=shape.mass_kg,
            baseCollisionShapeIndex=self._collision_shape(shape),
            baseInertialFramePosition=shape.com_m.tolist(),
            baseInertialFrameOrientation=quat_from_matrix(evecs).tolist(),
            physicsClientId=self.cid,
        )
        pb.changeDynamics(uid, -1, localInertiaDiagonal=np.maximum(evals, 1e-12).tolist(), physicsClientId=self.cid)
        self._set_contact_dynamics(uid)
        body = Body(uid, T_model_inertial, invert(T_model_inertial), shape.mass_kg)
        self.set_pose(body, np.eye(4) if T_world_model is None else T_world_model)
        return body

    def remove(self, body: Body) -> None:
        """Take ``body`` out of the world, with its contact caches."""
        pb.removeBody(body.uid, physicsClientId=self.cid)

    def set_pose(self, body: Body, T_world_model: np.ndarray) -> None:
        """Teleport ``body`` to ``T_world_model`` at rest."""
        T = T_world_model @ body.T_model_inertial
        pb.resetBasePositionAndOrientation(
            body.uid, T[:3, 3].tolist(), quat_from_matrix(T[:3, :3]).tolist(), physicsClientId=self.cid
        )
        pb.resetBaseVelocity(body.uid, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=self.cid)

    def set_velocity(self, body: Body, linear_m_s: np.ndarray, angular_rad_s: np.ndarray) -> None:
        """Set the centre of mass's linear [m/s] and the angular [rad/s] velocity, world frame."""
        pb.resetBaseVelocity(
            body.uid, list(map(float, linear_m_s)), list(map(float, angular_rad_s)), physicsClientId=self.cid
        )

    def pose(self, body: Body) -> np.ndarray:
        """``T_world_model`` of ``body``."""
        pos, quat = pb.getBasePositionAndOrientation(body.uid, physicsClientId=self.cid)
        return make_pose(matrix_from_quat(quat), pos) @ body.T_inertial_model

    def velocity(self, body: Body) -> tuple[np.ndarray, np.ndarray]:
        """Linear velocity of the centre of mass [m/s] and angular velocity [rad/s], world frame."""
        v, w = pb.getBaseVelocity(body.uid, physicsClientId=self.cid)
        return np.asarray(v), np.asarray(w)

    def set_collision_group(self, body: Body, group: int, mask: int) -> None:
        pb.setCollisionFilterGroupMask(body.uid, -1, group, mask, physicsClientId=self.cid)

    def step(self) -> None:
        pb.stepSimulation(physicsClientId=self.cid)

    def min_distance(self, a: Body, b: Body, max_distance_m: float) -> float:
        """Signed distance [m] between the true surfaces of two bodies (negative: penetration),
        or ``inf`` beyond ``max_distance_m``: exact GJK/EPA on the convex parts, with Bullet's
        collision margins (which inflate each hull) taken back out."""
        margins = 2.0 * self.config.collision_margin_m
        pts = pb.getClosestPoints(a.uid, b.uid, max_distance_m - margins, physicsClientId=self.cid)
        if not pts:
            return float("inf")
        return float(min(p[8] for p in pts)) + margins
