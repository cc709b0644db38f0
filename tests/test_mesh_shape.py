import numpy as np
import pytest
import trimesh

from placebot.shapes.errors import MeshLoadError
from placebot.shapes.mesh_shape import load_mesh_shape
from placebot.shapes.registry import get_shape


def test_convex_mesh_is_one_part(tmp_path):
    p = tmp_path / "brick.stl"
    trimesh.creation.box((0.1, 0.05, 0.03)).export(p)
    s = load_mesh_shape(p, "object")
    assert len(s.parts) == 1 and s.kind == "object" and s.name == "brick"
    assert np.isclose(s.volume_m3, 0.1 * 0.05 * 0.03)
    assert np.isclose(s.mass_kg, 1000.0 * 0.1 * 0.05 * 0.03)


def test_concave_mesh_is_decomposed(tmp_path):
    a = trimesh.creation.box((0.10, 0.02, 0.02), transform=trimesh.transformations.translation_matrix([0.04, 0, 0]))
    b = trimesh.creation.box((0.02, 0.02, 0.10), transform=trimesh.transformations.translation_matrix([0, 0, 0.04]))
    ell = trimesh.boolean.union([a, b], engine="manifold")
    p = tmp_path / "ell.obj"
    ell.export(p)
    s = get_shape(str(p), "area")
    assert s.kind == "area" and len(s.parts) >= 2
    assert all(part.volume_m3 > 0 for part in s.parts)
    # the parts cover the L: the union's volume is close to the mesh's
    assert abs(s.volume_m3 - ell.volume) / ell.volume < 0.1


def test_bad_mesh_files(tmp_path):
    with pytest.raises(MeshLoadError, match=r"mesh file '.*missing.obj' does not exist"):
        load_mesh_shape(tmp_path / "missing.obj")
    empty = tmp_path / "empty.ply"
    empty.write_bytes(b"")
    with pytest.raises(MeshLoadError, match=r"mesh file '.*empty.ply' is empty"):
        load_mesh_shape(empty)
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"\x00\x01garbage" * 3)
    with pytest.raises(MeshLoadError, match=r"junk.stl"):
        load_mesh_shape(junk)
    with pytest.raises(MeshLoadError, match=r"unsupported mesh format '.step'; accepted: .obj, .stl, .ply"):
        load_mesh_shape(tmp_path / "part.step")
    flat = tmp_path / "flat.obj"
    flat.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(MeshLoadError, match="flat"):
        load_mesh_shape(flat)
