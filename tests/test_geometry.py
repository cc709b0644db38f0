import numpy as np
import pytest

from placebot.geometry.convex import ConvexPart
from placebot.geometry.errors import GeometryError, PoseError
from placebot.geometry.primitives import annular_sectors, box, cylinder, revolved_shell, rod
from placebot.geometry.transforms import (
    invert,
    make_pose,
    matrix_from_quat,
    quat_from_matrix,
    rot_x,
    rot_y,
    rot_z,
    rotation_angle,
    validate_pose,
)


def test_validate_pose_accepts_rigid_and_rejects_bad():
    T = make_pose(rot_z(0.3) @ rot_x(1.0), [0.1, 0.2, 0.3])
    assert np.array_equal(validate_pose(T), T)
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(PoseError, match=r"placement has non-finite entries \(NaN or inf\); expected finite numbers"):
        validate_pose(bad, "placement")
    with pytest.raises(PoseError, match=r"pose has shape \(3, 3\); expected a 4x4 homogeneous matrix"):
        validate_pose(np.eye(3))
    scaled = T.copy()
    scaled[:3, :3] *= 2
    with pytest.raises(PoseError, match="rotation is not rigid"):
        validate_pose(scaled)
    mirrored = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(PoseError, match="determinant"):
        validate_pose(mirrored)
    with pytest.raises(PoseError, match="last row"):
        validate_pose(np.vstack([T[:3], [0, 0, 1, 1]]))
    with pytest.raises(PoseError, match="not numeric"):
        validate_pose([["a"] * 4] * 4)


def test_quaternion_round_trip_and_inverse(rng):
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = matrix_from_quat(q)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.allclose(matrix_from_quat(quat_from_matrix(R)), R, atol=1e-12)
        T = make_pose(R, rng.normal(size=3))
        assert np.allclose(invert(T) @ T, np.eye(4), atol=1e-12)
    assert np.isclose(rotation_angle(np.eye(3), rot_y(0.7)), 0.7)


def test_primitives_volumes():
    assert np.isclose(box((0.1, 0.2, 0.3)).volume_m3, 0.006)
    # a 64-gon cylinder is within 0.2 % of the true volume
    c = cylinder(0.05, 0.1, segments=64)
    assert abs(c.volume_m3 - np.pi * 0.05**2 * 0.1) / (np.pi * 0.05**2 * 0.1) < 0.002
    r = rod([0, 0, 0], [0.1, 0.1, 0], 0.005, segments=32)
    assert np.isclose(r.volume_m3, np.pi * 0.005**2 * np.sqrt(0.02), rtol=0.01)
    ring = annular_sectors(0.01, 0.02, 0.0, 0.001, 32)
    assert len(ring) == 32
    assert np.isclose(sum(p.volume_m3 for p in ring), np.pi * (0.02**2 - 0.01**2) * 0.001, rtol=0.01)
    shell = revolved_shell(np.array([[0.02, 0.0], [0.04, 0.02]]), 0.002, 16)
    assert len(shell) == 16 and all(p.volume_m3 > 0 for p in shell)


def test_convex_part_rejects_degenerate_input():
    with pytest.raises(GeometryError, match="needs at least 4 points"):
        ConvexPart.from_points(np.zeros((3, 3)), "tri")
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    with pytest.raises(GeometryError, match="degenerate"):
        ConvexPart.from_points(flat, "flat")
    with pytest.raises(GeometryError, match="non-finite"):
        ConvexPart.from_points(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]), "nan")


def test_faces_point_outward():
    p = box((0.1, 0.1, 0.1))
    v = p.vertices
    n = np.cross(v[p.faces[:, 1]] - v[p.faces[:, 0]], v[p.faces[:, 2]] - v[p.faces[:, 0]])
    assert np.all(np.einsum("ij,ij->i", n, v[p.faces[:, 0]]) > 0)
