"""An independent check of the stability labels in MuJoCo, on the same convex parts.

PyBullet labels the dataset; this module re-simulates placements in MuJoCo (a different
contact model: soft, convex-hull collisions, its own solver) with the same friction, mass,
inertia, time cap and thresholds, so that labels which are an artifact of one engine show up
as disagreements. MuJoCo is optional (``pip install mujoco``); it is imported on first use.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from placebot.geometry.transforms import quat_from_matrix, rotation_angle
from placebot.physics.config import StabilityConfig
from placebot.physics.errors import PhysicsError
from placebot.physics.stability import _check_poses, perturbation_kicks
from placebot.shapes.base import Shape

log = logging.getLogger(__name__)

TIME_STEP_S = 0.0005
SOLREF = "0.004 1"  # stiff contacts (4 ms time constant, critically damped): sub-mm sinking


@dataclass(frozen=True)
class MujocoResult:
    rest_poses: np.ndarray
    translation_m: np.ndarray
    rotation_rad: np.ndarray
    stable: np.ndarray


def _import_mujoco():  # noqa: ANN202
    try:
        import mujoco
    except ImportError as exc:
        raise PhysicsError("the MuJoCo cross-check needs the 'mujoco' package: pip install mujoco") from exc
    return mujoco


def _mesh_xml(prefix: str, shape: Shape) -> list[str]:
    out = []
    for k, p in enumerate(shape.parts):
        verts = " ".join(f"{v:.9g}" for v in p.vertices.ravel())
        out.append(f'<mesh name="{prefix}{k}" vertex="{verts}"/>')
    return out


def model_xml(obj: Shape, area: Shape, copies: int, config: StabilityConfig) -> str:
    """An MJCF model: the area fixed in the world and ``copies`` free copies of the object,
    each colliding with the area only."""
    ph = config.physics
    friction = f"{ph.friction} {ph.spinning_friction} {ph.rolling_friction}"
    condim = 6 if ph.rolling_friction > 0 else (4 if ph.spinning_friction > 0 else 3)
    evals, evecs = np.linalg.eigh(obj.inertia_kg_m2)
    if np.linalg.det(evecs) < 0:
        evecs[:, 0] = -evecs[:, 0]
    q = quat_from_matrix(evecs)  # x y z w
    quat = f"{q[3]:.12g} {q[0]:.12g} {q[1]:.12g} {q[2]:.12g}"
    com = " ".join(f"{c:.12g}" for c in obj.com_m)
    diag = " ".join(f"{max(e, 1e-12):.12g}" for e in evals)
    assets = _mesh_xml("a", area) + _mesh_xml("o", obj)
    area_geoms = [
        f'<geom type="mesh" mesh="a{k}" contype="0" conaffinity="1" friction="{friction}" condim="{condim}" solref="{SOLREF}"/>'
        for k in range(len(area.parts))
    ]
    bodies = []
    for c in range(copies):
        geoms = "".join(
            f'<geom type="mesh" mesh="o{k}" contype="1" conaffinity="0" friction="{friction}" solref="{SOLREF}" condim="{condim}"/>'
            for k in range(len(obj.parts))
        )
        bodies.append(
            f'<body name="obj{c}" pos="{100 + 5 * c} 100 100"><freejoint/>'
            f'<inertial pos="{com}" quat="{quat}" mass="{obj.mass_kg:.12g}" diaginertia="{diag}"/>{geoms}</body>'
        )
    return (
        '<mujoco><compiler inertiafromgeom="false"/>'
        f'<option timestep="{TIME_STEP_S}" gravity="0 0 {-config.physics.gravity_m_s2}" cone="elliptic" '
        'impratio="10" integrator="implicitfast"><flag multiccd="enable"/></option>'
        f"<asset>{''.join(assets)}</asset>"
        f"<worldbody>{''.join(area_geoms)}{''.join(bodies)}</worldbody></mujoco>"
    )


def simulate_placements_mujoco(
    obj: Shape, area: Shape, T_area_object: np.ndarray, config: StabilityConfig | None = None, batch: int = 16
) -> MujocoResult:
    """Simulate each placement as :func:`placebot.physics.stability.simulate_placements` does
    (a release at rest, then, for those that stayed, a release with the same two nudges) and
    judge it with the same thresholds."""
    mujoco = _import_mujoco()
    cfg = config or StabilityConfig()
    poses = _check_poses(T_area_object)
    n = len(poses)
    if n == 0:
        e = np.zeros(0)
        return MujocoResult(np.zeros((0, 4, 4)), e, e, np.zeros(0, dtype=bool))
    k = min(batch, n)
    model = mujoco.MjModel.from_xml_string(model_xml(obj, area, k, cfg))
    data = mujoco.MjData(model)
    rest, trans, rot, stable = _mujoco_pass(mujoco, model, data, k, obj, poses, None, cfg)
    if cfg.perturb and stable.any():
        idx = np.flatnonzero(stable)
        stable[idx] = _mujoco_pass(mujoco, model, data, k, obj, poses[idx], perturbation_kicks(poses[idx], cfg), cfg)[3]
    return MujocoResult(rest, trans, rot, stable)


def _mujoco_pass(
    mujoco,
    model,
    data,
    k: int,
    obj: Shape,
    poses: np.ndarray,  # noqa: ANN001
    kicks: tuple[np.ndarray, np.ndarray] | None,
    cfg: StabilityConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = len(poses)
    rest = np.repeat(np.eye(4)[None], n, axis=0)
    trans, rot, stable = np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool)
    steps = int(np.ceil(cfg.max_time_s / TIME_STEP_S))
    check = max(1, int(round(0.01 / TIME_STEP_S)))
    rot_tol = np.deg2rad(cfg.rotation_tol_deg)
    com0 = np.einsum("nij,j->ni", poses[:, :3, :3], obj.com_m) + poses[:, :3, 3]
    for start in range(0, n, k):
        idx = list(range(start, min(start + k, n)))
        mujoco.mj_resetData(model, data)
        for c in range(k):
            adr = 7 * c
            if c >= len(idx):
                data.qpos[adr : adr + 3] = (100 + 5 * c, 100, 100)
                continue
            T = poses[idx[c]]
            q = quat_from_matrix(T[:3, :3])
            data.qpos[adr : adr + 3] = T[:3, 3]
            data.qpos[adr + 3 : adr + 7] = (q[3], q[0], q[1], q[2])
            if kicks is not None:
                data.qvel[6 * c : 6 * c + 3] = kicks[0][idx[c]]  # no spin: origin and COM move alike
        mujoco.mj_forward(model, data)  # xipos[b]: body b's centre of mass (body 0 is the world)
        aborted = np.zeros(len(idx), dtype=bool)
        kick_step = int(round(cfg.perturb_second_after_s / TIME_STEP_S))
        for s in range(steps):
            if kicks is not None and s == kick_step:
                for c, i in enumerate(idx):
                    data.qvel[6 * c : 6 * c + 3] += kicks[1][i]
            mujoco.mj_step(model, data)
            if s % check == 0 or s == steps - 1:
                for c, i in enumerate(idx):
                    if (
                        not aborted[c]
                        and np.linalg.norm(data.xipos[c + 1] - com0[i]) > cfg.abort_factor * cfg.translation_tol_m
                    ):
                        aborted[c] = True
                if aborted.all():
                    break
        for c, i in enumerate(idx):
            p = np.array(data.qpos[7 * c : 7 * c + 3])
            R9 = np.zeros(9)
            mujoco.mju_quat2Mat(R9, np.array(data.qpos[7 * c + 3 : 7 * c + 7]))
            R = R9.reshape(3, 3)
            rest[i][:3, :3], rest[i][:3, 3] = R, p
            trans[i] = np.linalg.norm(R @ obj.com_m + p - com0[i])
            rot[i] = float(rotation_angle(poses[i][:3, :3], R))
            stable[i] = (not aborted[c]) and trans[i] <= cfg.translation_tol_m and rot[i] <= rot_tol
    return rest, trans, rot, stable
