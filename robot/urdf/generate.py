"""Write the Viper s850 URDFs of this folder from the DH table and the joint limits.

    .venv/bin/python robot/urdf/generate.py            # (re)write the three files here
    .venv/bin/python robot/urdf/generate.py --check    # exit 1 if a file here is not up to date

Writes ``viper_s850.urdf`` (the arm, flange frame ``tool0``), ``gripper.urdf`` (the parallel
gripper alone, root ``gripper_base``, frame ``tcp``) and ``viper_s850_gripper.urdf`` (the arm
with the gripper fixed on its flange). The geometry comes from
:data:`placebot.motion.kinematics.VIPER_S850_DH` and the limits from
:data:`placebot.motion.limits.VIPER_S850_JOINT_LIMITS`; see README.md here for the frames, the
DH-to-URDF mapping and which figures are approximations.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from placebot.io.atomic import write_text_atomic
from placebot.motion.kinematics import VIPER_S850_DH, DHTable, dh_transform
from placebot.motion.limits import VIPER_S850_JOINT_LIMITS, JointLimits

HERE = Path(__file__).resolve().parent

# Approximate link masses [kg] (the arm weighs about 28 kg; the split is an estimate, not a
# published figure) and joint efforts [N m] (not published; used by simulation only).
ARM_LINK_MASSES_KG = {
    "base_link": 7.0,
    "link_1": 6.5,
    "link_2": 5.5,
    "link_3": 3.5,
    "link_4": 2.5,
    "link_5": 1.2,
    "link_6": 0.3,
}
ARM_EFFORT_NM = (150.0, 150.0, 75.0, 25.0, 25.0, 15.0)

# The gripper (a parallel-plate gripper opening up to 5 cm; dimensions and masses are estimates).
TCP_Z_M = 0.12  # tool0 -> tcp along the flange z axis [m]
GRIPPER_BODY_SIZE_M = (0.05, 0.10, 0.07)  # x, y (the fingers' travel), z (out of the flange) [m]
FINGER_SIZE_M = (0.02, 0.008, 0.07)  # width x, thickness y, length z [m]
FINGER_TRAVEL_M = 0.025  # each finger, from closed (0) to open
FINGER_VELOCITY_M_S = 0.05
FINGER_EFFORT_N = 20.0
GRIPPER_BODY_MASS_KG = 0.5
FINGER_MASS_KG = 0.04


@dataclass(frozen=True)
class Prim:
    """A primitive shape in its link's frame: ``kind`` 'box' (size x, y, z [m]) or 'cylinder'
    (radius, length [m], along its own z), at ``xyz`` [m] with URDF ``rpy`` [rad]."""

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def volume_m3(self) -> float:
        if self.kind == "box":
            return self.size[0] * self.size[1] * self.size[2]
        r, h = self.size
        return math.pi * r * r * h

    def inertia_own(self, mass_kg: float) -> np.ndarray:
        """Inertia (3,3) [kg m^2] of a solid of this shape about its centre, in its own axes."""
        if self.kind == "box":
            x, y, z = self.size
            return mass_kg / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        r, h = self.size
        side = mass_kg * (3 * r * r + h * h) / 12.0
        return np.diag([side, side, mass_kg * r * r / 2.0])


def cylinder(radius_m: float, p0: tuple[float, float, float], p1: tuple[float, float, float]) -> Prim:
    """A cylinder of ``radius_m`` [m] from point ``p0`` to ``p1`` [m] along a coordinate axis."""
    a, b = np.array(p0, float), np.array(p1, float)
    axis = np.flatnonzero(np.abs(b - a) > 0)
    if len(axis) != 1:
        raise ValueError(f"cylinder from {p0} to {p1} is not along a coordinate axis")
    rpy = {0: (0.0, math.pi / 2, 0.0), 1: (-math.pi / 2, 0.0, 0.0), 2: (0.0, 0.0, 0.0)}[int(axis[0])]
    c = (a + b) / 2
    return Prim("cylinder", (radius_m, float(np.abs(b - a).max())), (float(c[0]), float(c[1]), float(c[2])), rpy)


def box(size_m: tuple[float, float, float], center_m: tuple[float, float, float]) -> Prim:
    return Prim("box", size_m, center_m)


# Collision (and visual) geometry per link, in the URDF link frames (see README.md): roughly
# 0.1 m-diameter links sized to the real arm.
ARM_GEOMETRY: dict[str, tuple[Prim, ...]] = {
    "base_link": (cylinder(0.10, (0, 0, 0), (0, 0, 0.16)),),
    "link_1": (
        cylinder(0.08, (0, 0, 0.165), (0, 0, 0.30)),  # turret column
        cylinder(0.085, (0.075, -0.09, 0.335), (0.075, 0.09, 0.335)),
    ),  # shoulder housing, along J2
    "link_2": (cylinder(0.06, (0, 0, 0), (0.365, 0, 0)),),  # upper arm, shoulder to elbow
    "link_3": (
        cylinder(0.07, (0, 0, -0.07), (0, 0, 0.07)),  # elbow housing, along J3
        cylinder(0.06, (0.09, -0.07, 0), (0.09, 0.14, 0)),
    ),  # forearm root, along J4
    "link_4": (cylinder(0.05, (0, 0, 0.145), (0, 0, 0.33)),),  # forearm, to the wrist
    "link_5": (cylinder(0.045, (0, 0, -0.045), (0, 0, 0.045)),),  # wrist housing, along J5
    "link_6": (cylinder(0.04, (0, 0, 0.045), (0, 0, 0.08)),),  # flange rotor, along J6, to the flange
}
GRIPPER_BODY: tuple[Prim, ...] = (box(GRIPPER_BODY_SIZE_M, (0.0, 0.0, GRIPPER_BODY_SIZE_M[2] / 2)),)


def finger(side: int) -> tuple[Prim, ...]:
    """The finger plate of the left (+1, moving along +y) or right (-1) finger in its link frame:
    its inner face on the link frame's y = 0 plane, from the gripper body to the fingertip."""
    w, t, length = FINGER_SIZE_M
    z0 = GRIPPER_BODY_SIZE_M[2]
    return (box((w, t, length), (0.0, side * t / 2, z0 + length / 2)),)


def _f(v: float, digits: int | None = None) -> str:
    """A number for the URDF: exact (``repr``), or rounded to ``digits`` decimals; no negative zero."""
    v = float(v) if digits is None else round(float(v), digits)
    return repr(v + 0.0)


def _g(v: float) -> str:
    return f"{float(v) + 0.0:.9g}"


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw [rad] of a rotation: ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    sp = -R[2, 0]
    if abs(sp) > 1 - 1e-12:  # pitch +-pi/2: roll and yaw turn about one axis; put it all in roll
        return math.atan2(-R[1, 2], R[1, 1]), math.copysign(math.pi / 2, sp), 0.0
    return math.atan2(R[2, 1], R[2, 2]), math.asin(max(-1.0, min(1.0, sp))), math.atan2(R[1, 0], R[0, 0])


def _clean(x: float) -> float:
    return 0.0 if abs(x) < 1e-12 else x


def _origin(T: np.ndarray) -> str:
    xyz = " ".join(_f(_clean(v)) for v in T[:3, 3])
    rpy = " ".join(_f(_clean(v)) for v in rpy_from_matrix(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _prim_origin(p: Prim) -> str:
    return f'<origin xyz="{" ".join(_f(v, 12) for v in p.xyz)}" rpy="{" ".join(_f(v) for v in p.rpy)}"/>'


def _geometry(p: Prim) -> str:
    if p.kind == "box":
        return f'<box size="{" ".join(_f(v, 12) for v in p.size)}"/>'
    return f'<cylinder radius="{_f(p.size[0], 12)}" length="{_f(p.size[1], 12)}"/>'


def _rot(rpy: tuple[float, float, float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, spi, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, spi], [0, 1, 0], [-spi, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def inertial(prims: tuple[Prim, ...], mass_kg: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass (3,) [m] and inertia about it (3,3) [kg m^2], in the link frame, of
    ``mass_kg`` [kg] spread over the primitives in proportion to their volumes (overlaps are
    counted twice: an approximation, as are the masses)."""
    vols = np.array([p.volume_m3 for p in prims])
    masses = mass_kg * vols / vols.sum()
    centres = np.array([p.xyz for p in prims])
    com = (masses[:, None] * centres).sum(axis=0) / mass_kg
    inertia = np.zeros((3, 3))
    for p, m, c in zip(prims, masses, centres):
        R = _rot(p.rpy)
        d = c - com
        inertia += R @ p.inertia_own(m) @ R.T + m * (d @ d * np.eye(3) - np.outer(d, d))
    return com, inertia


def _link(name: str, prims: tuple[Prim, ...], mass_kg: float, material: str) -> list[str]:
    com, I = inertial(prims, mass_kg)
    I = np.where(np.abs(I) < 1e-12, 0.0, I)
    out = [
        f'  <link name="{name}">',
        "    <inertial>",
        f'      <origin xyz="{" ".join(_f(v, 9) for v in com)}" rpy="0.0 0.0 0.0"/>',
        f'      <mass value="{_g(mass_kg)}"/>',
        (
            f'      <inertia ixx="{_g(I[0, 0])}" ixy="{_g(I[0, 1])}" ixz="{_g(I[0, 2])}" '
            f'iyy="{_g(I[1, 1])}" iyz="{_g(I[1, 2])}" izz="{_g(I[2, 2])}"/>'
        ),
        "    </inertial>",
    ]
    for p in prims:
        out += [
            "    <visual>",
            f"      {_prim_origin(p)}",
            f"      <geometry>{_geometry(p)}</geometry>",
            f'      <material name="{material}"/>',
            "    </visual>",
        ]
    for p in prims:
        out += [
            "    <collision>",
            f"      {_prim_origin(p)}",
            f"      <geometry>{_geometry(p)}</geometry>",
            "    </collision>",
        ]
    out.append("  </link>")
    return out


FRAME_LINK_MASS_KG = 0.001  # a frame link (tool0, tcp) weighs 1 g: without an <inertial>, PyBullet gives it 1 kg


def _frame_link(name: str) -> list[str]:
    """A massless frame, as a link of 1 g (a tiny cube's inertia) that PyBullet keeps as it is."""
    i = _g(FRAME_LINK_MASS_KG * (2 * 0.01**2) / 12.0)
    return [
        f'  <link name="{name}">',
        "    <inertial>",
        '      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>',
        f'      <mass value="{_g(FRAME_LINK_MASS_KG)}"/>',
        f'      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>',
        "    </inertial>",
        "  </link>",
    ]


def _fixed(name: str, parent: str, child: str, T: np.ndarray) -> list[str]:
    return [
        f'  <joint name="{name}" type="fixed">',
        f"    {_origin(T)}",
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        "  </joint>",
    ]


_MATERIALS = [
    '  <material name="viper_grey"><color rgba="0.85 0.85 0.82 1.0"/></material>',
    '  <material name="gripper_dark"><color rgba="0.25 0.25 0.28 1.0"/></material>',
    '  <material name="finger_steel"><color rgba="0.6 0.62 0.65 1.0"/></material>',
]


def joint_origins(table: DHTable = VIPER_S850_DH) -> list[np.ndarray]:
    """Fixed origins (7 poses (4,4)) of joints 1..6 and of the flange frame ``tool0``.

    URDF link i is DH frame i-1 turned by ``theta_i`` about its z axis (the axis of joint i), so
    joint i's origin in link i-1 is the previous DH link's constant part
    ``Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1})`` (the identity for joint 1) followed by
    ``Rz(theta_offset_i)``; the joint then turns by ``q_i`` about z. ``tool0`` is the last DH
    link's constant part followed by ``Tz(flange_m)``.
    """
    a, d, al, off = table.arrays
    out = []
    prev = np.eye(4)
    for i in range(6):
        out.append(prev @ dh_transform(0.0, 0.0, 0.0, off[i]))
        prev = dh_transform(a[i], d[i], al[i], 0.0)
    flange = np.eye(4)
    flange[2, 3] = table.flange_m
    out.append(prev @ flange)
    return out


def _arm(limits: JointLimits, table: DHTable) -> list[str]:
    origins = joint_origins(table)
    links = ["base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6"]
    out: list[str] = []
    out += _link("base_link", ARM_GEOMETRY["base_link"], ARM_LINK_MASSES_KG["base_link"], "viper_grey")
    for i in range(6):
        child = links[i + 1]
        out += _link(child, ARM_GEOMETRY[child], ARM_LINK_MASSES_KG[child], "viper_grey")
        out += [
            f'  <joint name="{limits.names[i]}" type="revolute">',
            f"    {_origin(origins[i])}",
            f'    <parent link="{links[i]}"/>',
            f'    <child link="{child}"/>',
            '    <axis xyz="0 0 1"/>',
            (
                f'    <limit lower="{_f(limits.lower[i])}" upper="{_f(limits.upper[i])}" '
                f'effort="{_g(ARM_EFFORT_NM[i])}" velocity="{_f(limits.velocity[i])}"/>'
            ),
            "  </joint>",
        ]
    out += _frame_link("tool0")
    out += _fixed("flange", "link_6", "tool0", origins[6])
    return out


def _gripper(base: str = "gripper_base") -> list[str]:
    out: list[str] = []
    out += _link(base, GRIPPER_BODY, GRIPPER_BODY_MASS_KG, "gripper_dark")
    tcp = np.eye(4)
    tcp[2, 3] = TCP_Z_M
    out += _frame_link("tcp")
    out += _fixed("tcp_joint", base, "tcp", tcp)
    for side, name in ((1, "left"), (-1, "right")):
        out += _link(f"finger_{name}", finger(side), FINGER_MASS_KG, "finger_steel")
        out += [
            f'  <joint name="finger_{name}_joint" type="prismatic">',
            '    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>',
            f'    <parent link="{base}"/>',
            f'    <child link="finger_{name}"/>',
            f'    <axis xyz="0 {side} 0"/>',
            (
                f'    <limit lower="0.0" upper="{_f(FINGER_TRAVEL_M)}" effort="{_g(FINGER_EFFORT_N)}" '
                f'velocity="{_f(FINGER_VELOCITY_M_S)}"/>'
            ),
            "  </joint>",
        ]
    return out


def _document(name: str, comment: str, body: list[str]) -> str:
    head = [
        '<?xml version="1.0"?>',
        f"<!-- {comment} Written by robot/urdf/generate.py; do not edit by hand. -->",
        f'<robot name="{name}">',
    ]
    return "\n".join(head + _MATERIALS + body + ["</robot>"]) + "\n"


def arm_urdf(limits: JointLimits = VIPER_S850_JOINT_LIMITS, table: DHTable = VIPER_S850_DH) -> str:
    """The arm alone: ``base_link`` .. ``link_6`` and the flange frame ``tool0``."""
    return _document(
        "viper_s850", "Adept Viper s850 from its DH table (controller joint convention).", _arm(limits, table)
    )


def gripper_urdf() -> str:
    """The parallel gripper alone: ``gripper_base`` (mounts on ``tool0``), ``tcp``, two fingers."""
    return _document(
        "parallel_gripper", "Parallel-plate gripper, opening 0..0.05 m, tcp 0.12 m out of the flange.", _gripper()
    )


def arm_gripper_urdf(limits: JointLimits = VIPER_S850_JOINT_LIMITS, table: DHTable = VIPER_S850_DH) -> str:
    """The arm with the gripper fixed on its flange (``tool0`` = ``gripper_base``)."""
    return _document(
        "viper_s850_gripper",
        "Adept Viper s850 with the parallel gripper on its flange.",
        _arm(limits, table) + _fixed("gripper_mount", "tool0", "gripper_base", np.eye(4)) + _gripper(),
    )


FILES = {"viper_s850.urdf": arm_urdf, "gripper.urdf": gripper_urdf, "viper_s850_gripper.urdf": arm_gripper_urdf}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=HERE, help="folder to write to (default: this one)")
    ap.add_argument("--check", action="store_true", help="only check the files are up to date")
    args = ap.parse_args(argv)
    stale = []
    for name, make in FILES.items():
        text = make()
        path = args.out / name
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(name)
        else:
            write_text_atomic(path, text)
    if stale:
        sys.stderr.write(f"out of date in {args.out}: {', '.join(stale)}; run robot/urdf/generate.py\n")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
