"""The eight object families: geometry, canonical frames, mass, grasps and parameter checks."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import trimesh

from placebot.geometry.primitives import rod
from placebot.shapes.base import MAX_GRIPPER_OPENING_M, Shape, ShapeFamily
from placebot.shapes.errors import ShapeParamsError
from placebot.shapes.objects.bowl import Bowl
from placebot.shapes.objects.candy_cane import CandyCane
from placebot.shapes.objects.disc import Disc
from placebot.shapes.objects.martini import Martini
from placebot.shapes.objects.mug import Mug
from placebot.shapes.objects.plate import Plate
from placebot.shapes.objects.spoon import Spoon
from placebot.shapes.objects.tuning_fork import TuningFork
from placebot.shapes.registry import OBJECT_NAMES

FAMILIES: dict[str, ShapeFamily] = {
    "plate": Plate(),
    "mug": Mug(),
    "martini": Martini(),
    "bowl": Bowl(),
    "candy-cane": CandyCane(),
    "disc": Disc(),
    "spoon": Spoon(),
    "tuning-fork": TuningFork(),
}

# documented bounding boxes [m] of the default shapes: (min xyz, max xyz)
EXPECTED_BOUNDS = {
    "plate": ((-0.125, -0.125, 0.0), (0.125, 0.125, 0.022)),
    "mug": ((-0.04, -0.04, 0.0), (0.04 + 0.028, 0.04, 0.10)),  # handle stands 2.8 cm off the wall on +x
    "martini": ((-0.055, -0.055, 0.0), (0.055, 0.055, 0.16)),
    "bowl": ((-0.08, -0.08, 0.0), (0.08, 0.08, 0.06)),
    "candy-cane": ((-0.006, -0.006, 0.0), (0.046, 0.006, 0.146)),  # crook of 2 cm radius toward +x
    "disc": ((-0.06, -0.06, 0.0), (0.06, 0.06, 0.0012)),
    "spoon": ((-0.02, -0.00875, 0.0), (0.02, 0.0015, 0.18)),  # bowl below the handle's plane, open to +y
    "tuning-fork": ((-0.0095, -0.004, 0.0), (0.0095, 0.004, 0.19)),
}
BOUNDS_TOL_M = 0.003

MASS_RANGE_KG = {
    "plate": (0.3, 0.8),
    "mug": (0.2, 0.45),
    "martini": (0.1, 0.3),
    "bowl": (0.2, 0.6),
    "candy-cane": (0.01, 0.06),
    "disc": (0.010, 0.025),
    "spoon": (0.02, 0.08),
    "tuning-fork": (0.03, 0.15),
}

# the spec's grasps: approach direction (TCP z) and closing axis (TCP y, either sign) in the object frame
GRASP_AXES = {
    "plate": ((-1, 0, 0), (0, 0, 1)),
    "mug": ((0, 0, -1), (1, 0, 0)),
    "martini": ((-1, 0, 0), (0, 1, 0)),
    "bowl": ((0, 0, -1), (1, 0, 0)),
    "candy-cane": ((-1, 0, 0), (0, 1, 0)),
    "disc": ((-1, 0, 0), (0, 0, 1)),
    "spoon": ((-1, 0, 0), (0, 1, 0)),
    "tuning-fork": ((-1, 0, 0), (0, 1, 0)),
}

# for each family: a positive field to break, and a cross-field violation naming a field
BAD_PARAMS = {
    "plate": ("radius_m", {"base_radius_m": 0.12}, "base_radius_m"),
    "mug": ("outer_radius_m", {"handle_thickness_m": 0.005}, "handle_thickness_m"),
    "martini": ("stem_radius_m", {"bowl_thickness_m": 0.001}, "bowl_thickness_m"),
    "bowl": ("rim_radius_m", {"foot_radius_m": 0.05}, "bottom_radius_m"),
    "candy-cane": ("radius_m", {"crook_radius_m": 0.015}, "crook_radius_m"),
    "disc": ("outer_radius_m", {"thickness_m": 0.001}, "thickness_m"),
    "spoon": ("bowl_width_m", {"handle_thickness_m": 0.001}, "handle_thickness_m"),
    "tuning-fork": ("handle_radius_m", {"tine_gap_m": 0.0005}, "tine_gap_m"),
}

MIN_PART_WIDTH_M = 0.0012


@cache
def shape(name: str) -> Shape:
    return FAMILIES[name].build()


@cache
def samples(name: str, count: int = 20000, seed: int = 0) -> np.ndarray:
    return shape(name).sample_surface(count, seed=seed)


def min_width_m(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The convex part's smallest extent along any of its face normals [m]."""
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    n = np.cross(b - a, c - a)
    n = n[np.linalg.norm(n, axis=1) > 1e-15]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    proj = vertices @ n.T
    return float((proj.max(axis=0) - proj.min(axis=0)).min())


def test_the_families_are_the_studys_eight_objects() -> None:
    assert tuple(FAMILIES) == OBJECT_NAMES
    for name, fam in FAMILIES.items():
        assert fam.name == name
        assert fam.kind == "object"


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_builds_with_defaults_and_is_described(name: str) -> None:
    s = shape(name)
    assert s.name == name
    assert s.kind == "object"
    assert s.params == FAMILIES[name].params_json()
    assert s.frame and s.description
    assert s.density_kg_m3 is not None and s.density_kg_m3 > 0
    assert 1 <= len(s.parts) <= 61


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_parts_are_valid_convex_solids_no_thinner_than_1_2_mm(name: str) -> None:
    for part in shape(name).parts:
        assert part.name
        assert np.all(np.isfinite(part.vertices))
        assert part.volume_m3 > 0.0  # outward-oriented, non-degenerate
        mesh = trimesh.Trimesh(part.vertices, part.faces, process=False)
        assert mesh.is_watertight and mesh.is_convex
        assert min_width_m(part.vertices, part.faces) >= MIN_PART_WIDTH_M - 1e-9, part.name


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_canonical_frame_lowest_point_at_zero_and_documented_bounds(name: str) -> None:
    s = shape(name)
    assert s.bounds[0, 2] == pytest.approx(0.0, abs=1e-6)
    assert min(p.vertices[:, 2].min() for p in s.parts) >= -1e-6
    lo, hi = EXPECTED_BOUNDS[name]
    np.testing.assert_allclose(s.bounds[0], lo, atol=BOUNDS_TOL_M)
    np.testing.assert_allclose(s.bounds[1], hi, atol=BOUNDS_TOL_M)
    # the principal axis is z: the centre of mass is on it, except off-centre by design along +x
    # (the mug's handle, the cane's crook) and along -y (the spoon's bowl sags below its handle)
    if name not in ("mug", "candy-cane"):
        assert abs(s.com_m[0]) < 1e-3
    else:
        assert s.com_m[0] > 0.0
    if name != "spoon":
        assert abs(s.com_m[1]) < 1e-3
    else:
        assert s.com_m[1] < 0.0


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_surface_is_one_watertight_body(name: str) -> None:
    surf = shape(name).surface
    assert surf.is_watertight
    assert len(surf.split(only_watertight=False)) == 1
    assert surf.volume > 0


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_mass_is_plausible(name: str) -> None:
    lo, hi = MASS_RANGE_KG[name]
    s = shape(name)
    assert lo <= s.mass_kg <= hi
    assert s.mass_kg == pytest.approx(s.density_kg_m3 * s.volume_m3)
    assert np.all(np.linalg.eigvalsh(s.inertia_kg_m2) > 0)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_grasp_is_a_proper_pose_along_the_specified_axes(name: str) -> None:
    g = shape(name).grasp
    assert g is not None
    assert 0.0 < g.width_m <= MAX_GRIPPER_OPENING_M
    T = np.asarray(g.T_object_tcp)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
    assert np.linalg.det(R) == pytest.approx(1.0)
    approach, closing = GRASP_AXES[name]
    np.testing.assert_allclose(R[:, 2], approach, atol=1e-9)
    assert abs(R[:, 1] @ np.asarray(closing, float)) == pytest.approx(1.0)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_grasp_pinches_material_that_fits_between_the_fingers(name: str) -> None:
    """Surface points near the TCP (within a 4 mm finger patch) lie within the opening."""
    s = shape(name)
    T = np.asarray(s.grasp.T_object_tcp)
    p_tcp = (samples(name) - T[:3, 3]) @ T[:3, :3]  # points in the TCP frame
    # the finger patch, between the fully opened fingers
    patch = (
        (np.abs(p_tcp[:, 0]) <= 0.004)
        & (np.abs(p_tcp[:, 2]) <= 0.004)
        & (np.abs(p_tcp[:, 1]) <= MAX_GRIPPER_OPENING_M / 2)
    )
    assert patch.sum() >= 10, "no material at the grasp"
    assert np.abs(p_tcp[patch, 1]).max() < s.grasp.width_m / 2


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_surface_sampling_is_deterministic_per_seed(name: str) -> None:
    s = shape(name)
    a = s.sample_surface(500, seed=1)
    b = s.sample_surface(500, seed=1)
    c = s.sample_surface(500, seed=2)
    assert a.shape == (500, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    # samples lie on the shape: inside its bounds
    assert np.all(a >= s.bounds[0] - 1e-6) and np.all(a <= s.bounds[1] + 1e-6)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_bad_params_raise_naming_the_field(name: str) -> None:
    fam = FAMILIES[name]
    field, cross, cross_field = BAD_PARAMS[name]
    for bad in (-1.0, 0.0, float("nan"), "3 cm"):
        with pytest.raises(ShapeParamsError, match=field):
            fam.make_params({field: bad})
    with pytest.raises(ShapeParamsError, match="colour_m"):
        fam.make_params({"colour_m": 0.01})
    with pytest.raises(ShapeParamsError, match=cross_field):
        fam.make_params(cross)


@pytest.mark.parametrize(
    ("name", "overrides"),
    [
        ("plate", {"radius_m": 0.1, "base_radius_m": 0.06, "rim_height_m": 0.018}),
        ("mug", {"height_m": 0.12, "outer_radius_m": 0.045, "handle_top_z_m": 0.1}),
        ("martini", {"stem_length_m": 0.06, "rim_radius_m": 0.05}),
        ("bowl", {"rim_radius_m": 0.07, "height_m": 0.05, "profile_segments": 2}),
        ("candy-cane", {"shaft_length_m": 0.15, "crook_radius_m": 0.025}),
        ("disc", {"outer_radius_m": 0.04, "hole_radius_m": 0.005, "thickness_m": 0.002}),
        ("spoon", {"handle_length_m": 0.09, "bowl_length_m": 0.045, "bowl_width_m": 0.03}),
        ("spoon", {"sectors": 10, "handle_steps": 2}),
        ("tuning-fork", {"tine_length_m": 0.08, "tine_gap_m": 0.01}),
    ],
)
def test_other_parameters_build_one_solid_standing_on_z0(name: str, overrides: dict) -> None:
    fam = FAMILIES[name]
    p = fam.make_params(overrides)
    s = fam.build(p)
    assert s.params == {**fam.params_json(), **overrides}
    assert s.bounds[0, 2] == pytest.approx(0.0, abs=1e-6)
    assert s.surface.is_watertight
    assert len(s.surface.split(only_watertight=False)) == 1
    assert s.mass_kg > 0


@pytest.mark.parametrize(
    ("name", "overrides", "field"),
    [
        ("plate", {"rim_thickness_m": 0.0045}, "rim_thickness_m"),  # would poke out below the base
        ("plate", {"sectors": 4}, "sectors"),
        ("mug", {"handle_top_z_m": 0.099}, "handle_top_z_m"),  # above the rim
        ("mug", {"wall_thickness_m": 0.001}, "wall_thickness_m"),
        ("martini", {"stem_radius_m": 0.03}, "rim_radius_m"),  # the stem wider than half the rim
        ("bowl", {"foot_width_m": 0.04}, "foot_width_m"),
        ("bowl", {"profile_segments": 1}, "profile_segments"),
        ("candy-cane", {"grasp_height_m": 0.115}, "grasp_height_m"),  # in the crook, not on the shaft
        ("disc", {"hole_radius_m": 0.058}, "hole_radius_m"),
        ("spoon", {"neck_width_m": 0.05}, "neck_width_m"),
        ("tuning-fork", {"grasp_height_m": 0.1}, "grasp_height_m"),  # on the tines, not the handle
        ("tuning-fork", {"yoke_sectors": True}, "yoke_sectors"),
    ],
)
def test_inconsistent_params_raise_naming_the_field(name: str, overrides: dict, field: str) -> None:
    with pytest.raises(ShapeParamsError, match=field):
        FAMILIES[name].make_params(overrides)


def test_candy_cane_crook_clears_a_2_4_cm_rod() -> None:
    p = FAMILIES["candy-cane"].default_params()
    assert p.crook_opening_m >= 0.024
    s = shape("candy-cane")
    c = np.asarray(p.crook_centre_m)
    # a 2.4 cm rod along y through the crook's centre (polygon circumscribing the circle) misses the cane
    probe = rod(c - [0, 0.05, 0], c + [0, 0.05, 0], 0.012, segments=24, circumscribe=True)
    probe_mesh = trimesh.Trimesh(probe.vertices, probe.faces, process=False)
    inter = trimesh.boolean.intersection([s.surface, probe_mesh], engine="manifold")
    assert inter.is_empty or abs(inter.volume) < 1e-12
    # ... while a 3 cm rod does not fit: the opening is a real crook, not a wide arc
    probe3 = rod(c - [0, 0.05, 0], c + [0, 0.05, 0], 0.015, segments=24)
    inter3 = trimesh.boolean.intersection(
        [s.surface, trimesh.Trimesh(probe3.vertices, probe3.faces, process=False)], engine="manifold"
    )
    assert not inter3.is_empty and inter3.volume > 1e-8
    # the crook curls toward +x in the x-z plane and its tail points down
    pts = samples("candy-cane")
    top = pts[pts[:, 2] > p.shaft_length_m + 0.5 * p.crook_radius_m]
    assert top[:, 0].min() > -p.radius_m - 1e-3 and top[:, 0].max() > p.crook_radius_m
    tail = pts[(pts[:, 0] > 2 * p.crook_radius_m - p.radius_m) & (pts[:, 2] < p.shaft_length_m)]
    assert tail[:, 2].min() == pytest.approx(p.shaft_length_m - p.tail_length_m, abs=1e-3)


def test_candy_cane_crook_smaller_than_the_rod_clearance_is_rejected() -> None:
    with pytest.raises(ShapeParamsError, match="crook"):
        FAMILIES["candy-cane"].make_params({"crook_radius_m": 0.017})


def test_disc_hole_is_open() -> None:
    pts = samples("disc")
    r = np.linalg.norm(pts[:, :2], axis=1)
    assert r.min() >= 0.007
    assert r.min() <= 0.0076  # the hole's wall is sampled: the hole is 1.5 cm across
    assert r.max() == pytest.approx(0.06, abs=5e-4)
    assert shape("disc").bounds[1, 2] - shape("disc").bounds[0, 2] == pytest.approx(0.0012)


def test_open_objects_open_toward_plus_z() -> None:
    """Mug, bowl and martini glass: nothing covers their axis above the floor of the cavity."""
    for name, floor_z in (("mug", 0.006), ("bowl", 0.009), ("martini", 0.0888)):
        pts = samples(name)
        near_axis = np.linalg.norm(pts[:, :2], axis=1) < 0.003
        assert near_axis.sum() > 0
        assert pts[near_axis, 2].max() <= floor_z + 4e-3, name


def test_spoon_bowl_is_concave_toward_plus_y() -> None:
    p = FAMILIES["spoon"].default_params()
    pts = samples("spoon")
    bowl = pts[pts[:, 2] > p.handle_length_m + 0.005]
    centre = np.abs(bowl[:, 2] - (p.handle_length_m + p.bowl_length_m / 2)) < 0.005
    middle = centre & (np.abs(bowl[:, 0]) < 0.003)
    edge = centre & (np.abs(bowl[:, 0]) > 0.016)
    # the middle of the bowl sags toward -y, its sides rise toward +y
    assert bowl[middle, 1].max() < bowl[edge, 1].max() - 0.005
    assert bowl[middle, 1].min() == pytest.approx(-p.bowl_depth_m - p.bowl_thickness_m / 2, abs=1e-3)


def test_tuning_fork_tines_are_separated_by_the_gap() -> None:
    p = FAMILIES["tuning-fork"].default_params()
    pts = samples("tuning-fork")
    tines = pts[pts[:, 2] > p.yoke_centre_z_m + 0.005]
    assert np.all(np.abs(tines[:, 0]) >= p.tine_gap_m / 2 - 1e-6)
    assert (tines[:, 0] > 0).any() and (tines[:, 0] < 0).any()
    assert tines[:, 2].max() == pytest.approx(0.19, abs=3e-3)
