"""The object and area library: add (checks, decomposition, grasps, cache), list, show,
remove; bad meshes rejected with clear errors and nothing half-written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from placebot.cli.main import main
from placebot.library.config import LibraryConfig
from placebot.library.entry import AddRequest
from placebot.library.errors import LibraryError, MeshRejectedError
from placebot.library.store import Library
from placebot.shapes.errors import UnknownShapeError
from placebot.shapes.grasp_set import hits_gripper_body
from placebot.shapes.library_shape import ENTRY_FILES, GRASPS, LIBRARY_ENV
from placebot.shapes.registry import all_names, get_shape

FAST = {"coacd_mcts_iterations": 8, "coacd_resolution": 300, "coacd_mcts_nodes": 8, "preview_px": 96}
"""CoACD settings small enough for a test (the defaults take tens of seconds)."""


def handled_box(path: Path) -> Path:
    """A 6 x 4 x 8 cm box with a 1 cm bar handle standing off one side: not convex."""
    body = trimesh.creation.box(extents=(0.06, 0.04, 0.08))
    bar = trimesh.creation.box(extents=(0.01, 0.012, 0.06))
    bar.apply_translation((0.045, 0.0, 0.0))
    top = trimesh.creation.box(extents=(0.03, 0.012, 0.01))
    top.apply_translation((0.035, 0.0, 0.025))
    bot = top.copy()
    bot.apply_translation((0.0, 0.0, -0.05))
    m = trimesh.boolean.union([body, bar, top, bot], engine="manifold")
    m.export(path)
    return path


@pytest.fixture(scope="module")
def lib(tmp_path_factory) -> Library:
    root = tmp_path_factory.mktemp("library")
    return Library(LibraryConfig(dir=root, **FAST))


@pytest.fixture(scope="module")
def added(lib, tmp_path_factory) -> dict:
    src = handled_box(tmp_path_factory.mktemp("meshes") / "handled.obj")
    return lib.add(AddRequest(name="handled", mesh=src, mass_kg=0.2))


def test_add_stores_every_file_and_the_manifest(lib, added):
    d = lib.root / "handled"
    for f in ENTRY_FILES + (GRASPS,):
        assert (d / f).is_file() and (d / f).stat().st_size > 0, f
    m = json.loads((d / "manifest.json").read_text())
    assert m == added
    assert m["decomposition"]["method"] == "CoACD"
    assert m["decomposition"]["settings"]["mcts_iterations"] == 8
    assert m["decomposition"]["parts"] >= 2
    assert m["mass"]["mass_kg"] == pytest.approx(0.2)
    assert m["mass"]["how"] == "mass given"
    assert m["grasps"]["count"] >= 4
    assert (d / "preview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in lib.root.iterdir() if p.name.startswith(".")] == []


def test_library_shape_reads_the_cache(lib, added, monkeypatch):
    monkeypatch.setenv(LIBRARY_ENV, str(lib.root))
    import placebot.library.decompose as dec

    monkeypatch.setattr(dec, "decompose", lambda *a, **k: pytest.fail("decomposed again"))
    s = get_shape("handled", "object")
    assert s.source == "library:handled" and len(s.parts) == added["decomposition"]["parts"]
    assert s.mass_kg == pytest.approx(0.2)
    assert s.params["digest"] == added["digest"]
    assert "handled" in all_names("object") and "handled" not in all_names("area")
    assert len(s.grasps) == added["grasps"]["count"] and s.grasp.name == "ap00"
    for g in s.grasps:
        assert 0.0 < g.width_m <= 0.05
        assert not hits_gripper_body(s.parts, g.T_object_tcp)
    with pytest.raises(UnknownShapeError, match=r"library entry 'handled' is an object, not an area"):
        get_shape("handled", "area")
    with pytest.raises(UnknownShapeError, match=r"unknown object name 'nope'.*library objects: 'handled'"):
        get_shape("nope", "object")


def test_add_is_deterministic(lib, added, tmp_path):
    other = Library(LibraryConfig(dir=tmp_path / "again", **FAST))
    src = handled_box(tmp_path / "handled.obj")
    m = other.add(AddRequest(name="handled", mesh=src, mass_kg=0.2))
    assert m["digest"] == added["digest"]
    for f in ENTRY_FILES[1:] + (GRASPS,):
        assert (other.root / "handled" / f).read_bytes() == (lib.root / "handled" / f).read_bytes(), f


def test_name_taken_list_show_remove(tmp_path, capsys):
    root = tmp_path / "lib"
    src = tmp_path / "box.stl"
    trimesh.creation.box(extents=(0.03, 0.04, 0.1)).export(src)
    base = ["library", "--library-dir", str(root)]
    assert main(base + ["add", "tall-box", "--mesh", str(src), "--density", "500"]) == 0
    assert "added tall-box" in capsys.readouterr().out
    assert main(base + ["add", "tall-box", "--mesh", str(src)]) == 2
    err = capsys.readouterr().err
    assert "the library already has an entry 'tall-box'; remove it first" in err
    assert main(base + ["list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == ["tall-box"]
    assert rows[0]["mass"]["mass_kg"] == pytest.approx(500 * 0.03 * 0.04 * 0.1)
    assert rows[0]["decomposition"]["method"].startswith("convex hull")
    assert main(base + ["show", "tall-box"]) == 0
    assert "digest" in capsys.readouterr().out
    assert main(base + ["remove", "tall-box"]) == 0
    assert not (root / "tall-box").exists()
    assert main(base + ["show", "tall-box"]) == 2
    assert "no library entry 'tall-box'" in capsys.readouterr().err
    assert main(base + ["add", "plate", "--mesh", str(src)]) == 2
    assert "'plate' is a database shape's name" in capsys.readouterr().err
    assert main(base + ["add", "Bad Name", "--mesh", str(src)]) == 2
    assert "library name 'Bad Name' is not valid" in capsys.readouterr().err


def test_an_area_and_the_up_axis(tmp_path):
    lib = Library(LibraryConfig(dir=tmp_path / "lib", **FAST))
    src = tmp_path / "slab.ply"
    trimesh.creation.box(extents=(0.3, 0.02, 0.2)).export(src)  # y is the file's up
    m = lib.add(AddRequest(name="slab", mesh=src, kind="area", up_axis="y"))
    assert m["kind"] == "area" and m["mass"] == {} and m["grasps"] == {}
    ext = np.ptp(np.array(m["bounds_m"]), axis=0)
    assert ext == pytest.approx([0.3, 0.2, 0.02])
    with pytest.raises(LibraryError, match="an area is static"):
        AddRequest(name="slab2", mesh=src, kind="area", mass_kg=1.0)


def _rejected(tmp_path: Path, name: str, data: bytes | trimesh.Trimesh, match: str, **cfg) -> None:
    root = tmp_path / "lib"
    lib = Library(LibraryConfig(dir=root, **(FAST | cfg)))
    path = tmp_path / name
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        data.export(path)
    with pytest.raises(MeshRejectedError, match=match):
        lib.add(AddRequest(name="bad", mesh=path))
    assert not root.exists() or list(root.iterdir()) == []  # nothing half-written


def test_rejects_a_corrupt_mesh(tmp_path):
    _rejected(tmp_path, "junk.stl", b"solid x\n this is not an stl \x00\x01\x02", r"corrupt")


def test_rejects_an_empty_mesh(tmp_path):
    _rejected(tmp_path, "empty.obj", b"", r"mesh file '.*empty.obj' is empty \(0 bytes\)")
    _rejected(tmp_path, "nothing.obj", b"# just a comment\nv 0 0 0\n", r"is corrupt or empty: it holds no triangles")


def test_rejects_a_non_manifold_mesh(tmp_path):
    a = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    fin = trimesh.Trimesh(
        np.vstack([a.vertices, [[0.0, 0.0, 0.1]]]),
        np.vstack([a.faces, [[int(a.edges_unique[0][0]), int(a.edges_unique[0][1]), len(a.vertices)]]]),
        process=False,
    )
    _rejected(tmp_path, "fin.obj", fin, r"is non-manifold: 1 edges are shared by more than two triangles")


def test_repairs_a_hole_and_rejects_an_open_sheet(tmp_path):
    box = trimesh.creation.box(extents=(0.03, 0.03, 0.05))
    holed = trimesh.Trimesh(box.vertices, box.faces[1:], process=False)
    lib = Library(LibraryConfig(dir=tmp_path / "ok", **FAST))
    src = tmp_path / "holed.obj"
    holed.export(src)
    m = lib.add(AddRequest(name="holed", mesh=src))
    assert any(r.startswith("filled holes") for r in m["source"]["repairs"])
    # two triangles missing that share one corner: the holes touch there, no simple loop to fill
    f = box.faces
    i, j = next((i, j) for i in range(len(f)) for j in range(i) if len(set(f[i]) & set(f[j])) == 1)
    pinched = trimesh.Trimesh(box.vertices, np.delete(f, [i, j], axis=0), process=False)
    _rejected(tmp_path, "pinched.obj", pinched, r"is not closed: 6 open edges, and filling its holes did not close it")


def test_rejects_enormous_meshes(tmp_path):
    big = trimesh.creation.icosphere(subdivisions=4, radius=0.05)  # 5120 triangles
    _rejected(
        tmp_path, "many.obj", big, r"too large: 5120 triangles, the library takes at most 1000", max_triangles=1000
    )
    _rejected(
        tmp_path,
        "huge.obj",
        trimesh.creation.box(extents=(80.0, 60.0, 40.0)),
        r"is too large: 80 m across at scale 1; an object may be at most 1 m across \(millimetres\? try --scale 0.001\)",
    )
    _rejected(
        tmp_path,
        "bytes.obj",
        b"v 0 0 0\n" * 200_000,
        r"too large: 1.6 MB, the library takes at most 1 MB",
        max_file_mb=1,
    )


def test_rejects_a_mass_out_of_range(tmp_path):
    lib = Library(LibraryConfig(dir=tmp_path / "lib", **FAST))
    src = tmp_path / "brick.obj"
    trimesh.creation.box(extents=(0.2, 0.2, 0.2)).export(src)
    with pytest.raises(MeshRejectedError, match=r"would weigh 8 kg .* the library takes 0.001-5 kg"):
        lib.add(AddRequest(name="brick", mesh=src))
    assert not (tmp_path / "lib").exists()


def test_rejects_an_object_the_gripper_cannot_hold(tmp_path):
    lib = Library(LibraryConfig(dir=tmp_path / "lib", **FAST))
    src = tmp_path / "cube.obj"
    trimesh.creation.box(extents=(0.08, 0.08, 0.08)).export(src)
    with pytest.raises(MeshRejectedError, match=r"cannot be held by the 5 cm gripper: no antipodal grasp fits"):
        lib.add(AddRequest(name="cube", mesh=src, mass_kg=0.3))
