"""The placing-area families: racks, pen-holder, hook and stemware-holder.

Geometric fit is checked exactly: the volume of the boolean intersection (manifold) of a probe
solid (a disc standing in a slot, a glass hanging from the rails, ...) with the area's union
surface must be zero, and moving the probe into the part that should hold it must make it
positive.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from placebot.geometry.convex import ConvexPart
from placebot.geometry.primitives import annular_sectors, box_between, cylinder, frustum, polyline_rods, rod
from placebot.geometry.transforms import make_pose, rot_y
from placebot.shapes.areas import hook as hook_mod
from placebot.shapes.areas import pen_holder as pen_mod
from placebot.shapes.areas import racks
from placebot.shapes.areas import stemware_holder as stem_mod
from placebot.shapes.base import Shape, ShapeFamily
from placebot.shapes.errors import ShapeParamsError

FAMILIES: dict[str, ShapeFamily] = {
    "rack-1": racks.Rack1(),
    "rack-2": racks.Rack2(),
    "rack-3": racks.Rack3(),
    "pen-holder": pen_mod.PenHolder(),
    "hook": hook_mod.Hook(),
    "stemware-holder": stem_mod.StemwareHolder(),
}
RACKS = ("rack-1", "rack-2", "rack-3")
MAX_PARTS = {"rack-1": 80, "rack-2": 80, "rack-3": 80, "pen-holder": 40, "hook": 40, "stemware-holder": 40}
ZERO_M3 = 1e-10  # intersection volumes below this are numerical noise [m^3]

# the objects' dimensions [m] (the study's plate, glass, ...)
PLATE_RADIUS_M, PLATE_EXTENT_M = 0.125, 0.022  # extent along the plate normal: the rim height
DISC_RADIUS_M, DISC_HOLE_M, DISC_THICKNESS_M = 0.06, 0.0075, 0.0012
STEM_RADIUS_M, FOOT_RADIUS_M, FOOT_THICKNESS_M = 0.004, 0.035, 0.004
GLASS_HEIGHT_M, GLASS_RIM_M, STEM_LENGTH_M = 0.16, 0.055, 0.08


@pytest.fixture(scope="module")
def shapes() -> dict[str, Shape]:
    return {n: f.build() for n, f in FAMILIES.items()}


def _mesh(part: ConvexPart) -> trimesh.Trimesh:
    return trimesh.Trimesh(part.vertices, part.faces, process=False)


def overlap_m3(target: Shape | ConvexPart, probe: list[ConvexPart]) -> float:
    """Volume [m^3] of the intersection of the probe parts with the target's solid."""
    tm = target.surface if isinstance(target, Shape) else _mesh(target)
    total = 0.0
    for part in probe:
        inter = trimesh.boolean.intersection([tm, _mesh(part)], engine="manifold")
        total += 0.0 if inter.is_empty else float(inter.volume)
    return total


def disc(centre: np.ndarray, normal: np.ndarray, radius: float, thickness: float, segments: int = 32) -> ConvexPart:
    """A solid disc (cylinder) centred on ``centre`` with its axis along ``normal``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    helper = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    R = np.stack([x, np.cross(n, x), n], axis=1)
    T = make_pose(R, np.asarray(centre, float) - 0.5 * thickness * n)
    return cylinder(radius, thickness, segments, T, "probe_disc")


def part_named(shape: Shape, name: str) -> ConvexPart:
    return next(p for p in shape.parts if p.name == name)


# --- every area -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(FAMILIES))
def test_builds_with_valid_parts(shapes, name):
    s = shapes[name]
    assert s.name == name and s.kind == "area" and s.density_kg_m3 is None
    assert s.frame and s.description
    assert 1 <= len(s.parts) <= MAX_PARTS[name]
    for p in s.parts:
        assert p.name
        assert p.vertices.shape[1] == 3 and np.all(np.isfinite(p.vertices))
        assert p.volume_m3 > 1e-9  # outward-oriented, not degenerate
        hull = trimesh.Trimesh(p.vertices, p.faces, process=False)
        assert hull.is_watertight and hull.is_convex
    assert len({p.name for p in s.parts}) == len(s.parts)


@pytest.mark.parametrize("name", list(FAMILIES))
def test_one_connected_watertight_solid(shapes, name):
    m = shapes[name].surface
    assert m.is_watertight
    assert len(m.split(only_watertight=False)) == 1
    assert m.volume > 0


@pytest.mark.parametrize("name", [n for n in FAMILIES if n != "hook"])
def test_stands_on_z0_centred(shapes, name):
    b = shapes[name].bounds
    assert b[0, 2] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(b[0, :2], -b[1, :2], atol=1e-9)  # footprint centred on the origin


def test_registered_under_the_study_names():
    from placebot.shapes.registry import get_family

    for name, fam in FAMILIES.items():
        assert type(get_family(name, "area")) is type(fam)


def test_params_are_json_ready(shapes):
    import json

    for s in shapes.values():
        json.dumps(s.to_json())


@pytest.mark.parametrize(
    "name, overrides, field",
    [
        ("rack-1", {"slot_count": 0}, "slot_count"),
        ("rack-1", {"slot_count": 2.5}, "slot_count"),
        ("rack-1", {"slot_count": 20}, "slot_count"),
        ("rack-1", {"slot_pitch_m": -0.03}, "slot_pitch_m"),
        ("rack-1", {"slot_pitch_m": 0.006}, "slot_pitch_m"),
        ("rack-1", {"grid_wire_radius_m": 0.001}, "grid_wire_radius_m"),
        ("rack-1", {"length_m": float("nan")}, "length_m"),
        ("rack-1", {"peg_row_y_m": 0.2}, "peg_row_y_m"),
        ("rack-1", {"peg_lean_deg": 45.0}, "peg_lean_deg"),
        ("rack-1", {"rim_z_m": 0.02}, "rim_z_m"),
        ("rack-1", {"frame_z_m": 0.002}, "frame_z_m"),
        ("rack-2", {"runner_width_m": 0.002}, "runner_width_m"),
        ("rack-2", {"fence_z_m": 0.01}, "fence_z_m"),
        ("rack-2", {"fence_post_count": 1}, "fence_post_count"),
        ("rack-3", {"prong_row_y_m": 0.2}, "prong_row_y_m"),
        ("rack-3", {"prong_count": 0}, "prong_count"),
        ("rack-3", {"prong_radius_m": 0.001}, "prong_radius_m"),
        ("pen-holder", {"outer_radius_m": 0.0}, "outer_radius_m"),
        ("pen-holder", {"wall_thickness_m": 0.039}, "wall_thickness_m"),
        ("pen-holder", {"base_thickness_m": 0.2}, "base_thickness_m"),
        ("pen-holder", {"sectors": 4}, "sectors"),
        ("hook", {"rod_radius_m": 0.001}, "rod_radius_m"),
        ("hook", {"knob_radius_m": 0.008}, "knob_radius_m"),
        ("hook", {"rod_tilt_deg": 60.0}, "rod_tilt_deg"),
        ("hook", {"rod_base_z_m": 0.06}, "rod_base_z_m"),
        ("hook", {"plate_thickness_m": -0.01}, "plate_thickness_m"),
        ("stemware-holder", {"rail_gap_m": 0.0}, "rail_gap_m"),
        ("stemware-holder", {"post_y_m": 0.02}, "post_y_m"),
        ("stemware-holder", {"base_width_m": 0.1}, "base_width_m"),
        ("stemware-holder", {"rail_top_z_m": 0.015}, "rail_top_z_m"),
    ],
)
def test_bad_params_name_the_field(name, overrides, field):
    with pytest.raises(ShapeParamsError, match=field):
        FAMILIES[name].make_params(overrides)


@pytest.mark.parametrize("name", list(FAMILIES))
def test_unknown_param_name(name):
    with pytest.raises(ShapeParamsError, match="colour_m"):
        FAMILIES[name].make_params({"colour_m": 1.0})


@pytest.mark.parametrize("name", list(FAMILIES))
def test_overrides_rebuild(name):
    fam = FAMILIES[name]
    s = fam.build(fam.make_params({}))
    assert len(s.parts) == len(fam.build().parts)


# --- racks --------------------------------------------------------------------------------------


def test_racks_differ(shapes):
    sigs = [(len(shapes[n].parts), tuple(np.round(shapes[n].bounds.ravel(), 4))) for n in RACKS]
    assert len(set(sigs)) == 3
    widths = [shapes[n].params["slot_clear_width_m"] for n in RACKS]
    assert len(set(np.round(widths, 4))) == 3
    assert shapes["rack-2"].params["peg_lean_deg"] == pytest.approx(8.0)
    assert {"prong_0", "prong_1", "prong_2"} <= set(shapes["rack-3"].regions)


@pytest.mark.parametrize("name", RACKS)
def test_rack_footprint_and_grid(shapes, name):
    s, p = shapes[name], FAMILIES[name].default_params()
    np.testing.assert_allclose(s.bounds[1, :2], [p.length_m / 2, p.width_m / 2], atol=1e-9)
    gt = racks.grid_top_z(p)
    assert 0.015 <= gt <= 0.06  # a few cm above the surface
    ys = racks.grid_wires_y(p)
    assert np.any(np.isclose(ys, 0.0)) and np.allclose(np.diff(ys), p.grid_pitch_m)
    grid_tops = [q.bounds[1, 2] for q in s.parts if q.name.startswith("grid_")]
    np.testing.assert_allclose(grid_tops, gt, atol=1e-9)
    assert max(q.bounds[1, 2] for q in s.parts) < 0.18  # no tall parts


def test_slot_widths_measured_on_the_pegs(shapes):
    # rack-1: vertical pegs, clear slot 5 cm (a 2.6 cm deep plate stands in it with 2.4 cm play)
    s = shapes["rack-1"]
    xs = sorted(q.bounds[:, 0].tolist() for q in s.parts if q.name.startswith("peg+"))
    gaps = [b[0] - a[1] for a, b in zip(xs, xs[1:])]
    assert len(gaps) == 4 and all(0.049 <= g <= 0.051 for g in gaps)
    # rack-3: U dividers, clear slot 4.5 cm
    s = shapes["rack-3"]
    xs = sorted(q.bounds[:, 0].tolist() for q in s.parts if q.name.startswith("divider_") and q.name.endswith("_00"))
    gaps = [b[0] - a[1] for a, b in zip(xs, xs[1:])]
    assert len(gaps) == 4 and all(0.043 <= g <= 0.047 for g in gaps)
    # rack-2: leaning pegs, 4.7 cm clear horizontally, lean 8 deg measured on the axis
    s, p = shapes["rack-2"], FAMILIES["rack-2"].default_params()
    assert racks.slot_clear_width_m(p) == pytest.approx(0.047)
    pegs = [q for q in s.parts if q.name.startswith("peg+")]
    n = racks.slot_normal(p)
    centres = sorted(float(q.vertices.mean(axis=0) @ n) for q in pegs)
    perp_gap = np.diff(centres) - 2 * p.peg_radius_m
    assert np.all(perp_gap > PLATE_EXTENT_M + 0.005)
    v = pegs[0].vertices - pegs[0].vertices.mean(axis=0)
    axis = np.linalg.svd(v, full_matrices=False)[2][0]  # the peg's long axis
    axis = axis if axis[2] > 0 else -axis
    assert math.degrees(math.atan2(-axis[0], axis[2])) == pytest.approx(8.0, abs=2.0)


@pytest.mark.parametrize("name", RACKS)
def test_plate_stands_in_every_slot(shapes, name):
    """A 25 cm disc as thick as the plate is deep fits each slot on the grid, and is held by the pegs."""
    s, p = shapes[name], FAMILIES[name].default_params()
    n = racks.slot_normal(p)
    clear = racks.slot_clear_width_m(p) * math.cos(math.radians(p.peg_lean_deg))
    for i in range(p.slot_count):
        c = racks.slot_plate_centre(p, i, PLATE_RADIUS_M, PLATE_EXTENT_M) + [0.0, 0.0, 0.001]
        assert s.regions["slots"].contains(c)[0]
        assert overlap_m3(s, [disc(c, n, PLATE_RADIUS_M, PLATE_EXTENT_M)]) < ZERO_M3
        # tipping towards either neighbouring peg row, it meets the pegs: the slot holds it
        shift = (clear - PLATE_EXTENT_M) / 2 + 0.003
        for sign in (-1.0, 1.0):
            assert overlap_m3(s, [disc(c + sign * shift * n, n, PLATE_RADIUS_M, PLATE_EXTENT_M)]) > 1e-8
        # it rests on the grid wires
        assert overlap_m3(s, [disc(c - [0.0, 0.0, 0.003], n, PLATE_RADIUS_M, PLATE_EXTENT_M)]) > 1e-9
    # the slot positions agree with the helper and the params
    np.testing.assert_allclose(s.params["slot_centres_x_m"], racks.slot_centres_x(p))
    assert not s.regions["slots"].contains([0.1, 0.0, 0.15])[0]


def _upside_down_probes(gt: float, x: float, y: float) -> dict[str, list[ConvexPart]]:
    """Convex envelopes of an upside-down bowl, mug and martini glass standing on z = gt."""
    T = make_pose(t=[x, y, gt + 0.001])
    return {
        "bowl": [frustum(0.08, 0.045, 0.06, 32, T, "bowl")],
        "mug": [cylinder(0.04, 0.10, 32, T, "mug")],
        "martini": [frustum(GLASS_RIM_M, FOOT_RADIUS_M, GLASS_HEIGHT_M, 32, T, "martini")],
    }


@pytest.mark.parametrize("name", RACKS)
def test_upside_down_on_the_grid(shapes, name):
    s, p = shapes[name], FAMILIES[name].default_params()
    grid = s.regions["grid"]
    gt = racks.grid_top_z(p)
    x = (grid.lo_m[0] + grid.hi_m[0]) / 2
    for y in (0.0,) if name == "rack-3" else (-0.04, 0.0, 0.04):
        for what, probe in _upside_down_probes(gt, x, y).items():
            assert overlap_m3(s, probe) < ZERO_M3, (what, y)
            assert grid.contains(probe[0].vertices.mean(axis=0))[0]
            # lowered by 2 mm it would sink into the wires: it rests on them
            sunk = [q.transformed(make_pose(t=[0.0, 0.0, -0.003])) for q in probe]
            assert overlap_m3(s, sunk) > 0.0
    assert not grid.contains([-0.1, 0.0, gt + 0.05])[0]


def test_rack3_mug_over_a_prong(shapes):
    s, p = shapes["rack-3"], FAMILIES["rack-3"].default_params()
    gt = racks.grid_top_z(p)
    pr = racks.prong_positions(p)
    assert np.all(np.diff(pr[:, 0]) > 0) and np.all(np.abs(pr[:, 1]) == p.prong_row_y_m)
    for k, (x, y) in enumerate(pr):
        wall = annular_sectors(0.036, 0.04, gt + 0.001, gt + 0.10, 16, "mug_wall", overlap_rad=1e-3)
        wall = [q.transformed(make_pose(t=[x, y, 0.0])) for q in wall]
        bottom = cylinder(0.04, 0.006, 16, make_pose(t=[x, y, gt + 0.095]), "mug_bottom")
        assert overlap_m3(s, [*wall, bottom]) < ZERO_M3
        assert s.regions[f"prong_{k}"].contains([x, y, gt + 0.06])[0]
        assert not s.regions[f"prong_{k}"].contains([x + 0.03, y, gt + 0.06])[0]
        # a mug's handle (reaching 6.8 cm from its axis) clears the other prongs
        others = np.delete(pr, k, axis=0)
        assert np.min(np.linalg.norm(others - [x, y], axis=1)) > 0.068 + p.prong_radius_m
        assert s.regions["grid"].contains([x, y, gt + 0.05])[0]
    assert s.params["prong_top_z_m"] < gt + 0.095  # the prong fits inside a 10 cm mug


# --- pen-holder ---------------------------------------------------------------------------------


def test_pen_holder_dimensions_and_region(shapes):
    s, p = shapes["pen-holder"], FAMILIES["pen-holder"].default_params()
    assert s.params["inner_radius_m"] == pytest.approx(0.037)
    assert p.sectors == 16 and len(s.parts) == 17
    np.testing.assert_allclose(s.bounds, [[-0.04, -0.04, 0.0], [0.04, 0.04, 0.11]], atol=1e-9)
    cup = s.regions["cup"]
    assert cup.radius_m == pytest.approx(0.037 * math.cos(math.pi / 16))
    assert (cup.z_min_m, cup.z_max_m) == pytest.approx((0.005, 0.11))
    assert cup.contains(np.array([[0.0, 0.0, 0.055], [0.03, 0.0, 0.01], [0.0, 0.0, 0.11]])).all()
    assert not cup.contains(np.array([[0.0, 0.0, 0.115], [0.039, 0.0, 0.05], [0.0, 0.0, 0.002]])).any()
    # the cup is hollow down to its base: a cylinder filling the region's inside does not touch it
    inside = cylinder(cup.radius_m - 0.0005, 0.11 - 0.0055, 32, make_pose(t=[0, 0, 0.0055]))
    assert overlap_m3(s, [inside]) < ZERO_M3
    # ... and the base is closed
    assert overlap_m3(s, [cylinder(0.01, 0.004, 16, make_pose(t=[0, 0, 0.002]))]) > 0.0


def test_long_thin_object_leans_in_the_pen_holder(shapes):
    """A 4 mm spoon-like rod from the inner bottom edge over the opposite rim fits, and rests on both."""
    s = shapes["pen-holder"]
    a = s.regions["cup"].radius_m
    r = 0.004
    bottom = np.array([-(a - r - 0.001), 0.0, 0.005 + r + 0.001])
    over_rim = np.array([a - r - 0.0015, 0.0, 0.11])
    u = (over_rim - bottom) / np.linalg.norm(over_rim - bottom)
    probe = [rod(bottom, bottom + 0.18 * u, r, 16, "spoon")]
    assert overlap_m3(s, probe) < ZERO_M3
    assert s.regions["cup"].contains(bottom)[0]
    moved = [q.transformed(make_pose(t=0.004 * u + [0.003, 0.0, 0.0])) for q in probe]
    assert overlap_m3(s, moved) > 0.0  # pushed towards the rim, it meets it


# --- hook ---------------------------------------------------------------------------------------


def test_hook_frame_and_rod(shapes):
    s, p = shapes["hook"], FAMILIES["hook"].default_params()
    np.testing.assert_allclose(s.bounds[0], [0.0, -0.03, -0.05], atol=1e-9)
    assert s.bounds[1, 2] == pytest.approx(0.05) and s.bounds[1, 1] == pytest.approx(0.03)
    start, tip = np.array(s.params["rod_start_m"]), np.array(s.params["rod_tip_m"])
    np.testing.assert_allclose(start, [0.01, 0.0, 0.0])
    d = tip - start
    assert np.linalg.norm(d) == pytest.approx(0.09)
    assert math.degrees(math.atan2(d[2], d[0])) == pytest.approx(10.0)
    u = d / np.linalg.norm(d)

    def radius(part: ConvexPart) -> float:
        w = part.vertices - start
        return float(np.linalg.norm(w - np.outer(w @ u, u), axis=1).max())

    assert radius(part_named(s, "rod")) < DISC_HOLE_M - 0.001
    assert radius(part_named(s, "rod")) == pytest.approx(p.rod_radius_m)
    assert radius(part_named(s, "knob")) <= 0.005 + 1e-12
    # the rod reaches the tip and nothing sticks out beyond it
    assert float(np.max((s.surface.vertices - start) @ u)) == pytest.approx(0.09)
    region = s.regions["rod"]
    assert region.radius_m == pytest.approx(p.rod_radius_m + 0.008)
    along = start + np.linspace(0.0, 1.0, 7)[:, None] * d
    assert region.contains(along).all()
    assert not region.contains(np.array([[0.05, 0.0, -0.03], [0.15, 0.0, 0.03], [0.0, 0.0, 0.03]])).any()


def _hanging_disc(p: hook_mod.HookParams, s_along: float, gap: float = 0.0005) -> tuple[list[ConvexPart], np.ndarray]:
    """A disc hanging through its hole on the rod at ``s_along`` [m] from the wall face: its
    plane vertical (normal along x), the hole's top ``gap`` above the rod."""
    u, q = hook_mod.rod_axis(p), hook_mod.rod_start(p) + s_along * hook_mod.rod_axis(p)
    rod_half_height = p.rod_radius_m / u[0] + 0.5 * DISC_THICKNESS_M * u[2] / u[0]
    hole_apothem = DISC_HOLE_M * math.cos(math.pi / 16)
    c = q + [0.0, 0.0, rod_half_height + gap - hole_apothem]
    ring = annular_sectors(DISC_HOLE_M, DISC_RADIUS_M, -DISC_THICKNESS_M / 2, DISC_THICKNESS_M / 2, 16, "disc")
    T = make_pose(rot_y(math.pi / 2), c)  # ring axis z -> x
    return [r.transformed(T) for r in ring], c


def test_disc_hangs_through_its_hole(shapes):
    s, p = shapes["hook"], FAMILIES["hook"].default_params()
    for s_along in (0.01, 0.045, 0.08):
        probe, c = _hanging_disc(p, s_along)
        assert overlap_m3(s, probe) < ZERO_M3
        assert s.regions["rod"].contains(c)[0]
        lowered, _ = _hanging_disc(p, s_along, gap=-0.001)
        assert overlap_m3(s, lowered) > 0.0  # it rests on the rod
    # the hole passes over the knob (threading the disc on from the tip)
    u, tip = hook_mod.rod_axis(p), hook_mod.rod_tip(p)
    ring = annular_sectors(DISC_HOLE_M, DISC_RADIUS_M, -DISC_THICKNESS_M / 2, DISC_THICKNESS_M / 2, 16, "disc")
    R = np.stack([np.cross([0.0, 1.0, 0.0], u), [0.0, 1.0, 0.0], u], axis=1)  # ring axis along the rod
    T = make_pose(R, tip - 0.5 * p.knob_length_m * u)
    assert overlap_m3(s, [r.transformed(T) for r in ring]) < ZERO_M3


def test_candy_cane_hangs_by_its_crook(shapes):
    s, p = shapes["hook"], FAMILIES["hook"].default_params()
    tube, opening = 0.006, 0.0125  # shaft radius, crook inner radius
    u = hook_mod.rod_axis(p)
    q = hook_mod.rod_start(p) + 0.05 * u
    rod_top = q[2] + p.rod_radius_m / u[0] + tube * u[2] / u[0]
    rho = opening + tube  # crook centreline radius
    centre = np.array([q[0], 0.0, rod_top + 0.0005 - opening])
    a = np.linspace(0.0, math.pi, 17)
    arc = centre + rho * np.stack([np.zeros_like(a), np.cos(a), np.sin(a)], axis=1)
    shaft = np.array([arc[0], arc[0] - [0.0, 0.0, 0.12]])
    probe = polyline_rods(arc, tube, 12, "crook") + [rod(shaft[0], shaft[1], tube, 12, "shaft")]
    assert overlap_m3(s, probe) < ZERO_M3
    inner_top = centre + [0.0, 0.0, opening]
    assert s.regions["rod"].contains(inner_top)[0]
    # the hanging cane's centre of mass (about the shaft's middle, under the crook) is below the rod
    below = s.regions["below_rod"]
    assert below.contains(np.array([[q[0], 0.0, q[2] - 0.07], [q[0], rho, q[2] - 0.05]])).all()
    assert not below.contains(np.array([[q[0], 0.0, q[2] + 0.01], [0.005, 0.0, -0.05], [q[0], 0.0, -0.2]])).any()
    assert not below.contains(inner_top)[0]
    assert overlap_m3(s, [box_between(below.lo_m, below.hi_m, "below_rod")]) < ZERO_M3  # free space
    lowered = [r.transformed(make_pose(t=[0.0, 0.0, -0.002])) for r in probe]
    assert overlap_m3(s, lowered) > 0.0  # it rests on the rod


# --- stemware-holder ----------------------------------------------------------------------------


def test_stemware_rails(shapes):
    s, p = shapes["stemware-holder"], FAMILIES["stemware-holder"].default_params()
    lo, hi = part_named(s, "rail-").bounds, part_named(s, "rail+").bounds
    assert hi[0, 1] - lo[1, 1] == pytest.approx(0.014)  # the gap
    assert hi[1, 1] - hi[0, 1] == pytest.approx(0.012) and lo[1, 1] - lo[0, 1] == pytest.approx(0.012)
    assert hi[1, 2] == pytest.approx(0.24) and lo[1, 2] == pytest.approx(0.24)
    assert hi[1, 0] - hi[0, 0] == pytest.approx(0.30)
    assert 2 * STEM_RADIUS_M < p.rail_gap_m < 2 * FOOT_RADIUS_M - 2 * p.rail_width_m
    gap = s.regions["gap"]
    assert gap.contains(np.array([[0.0, 0.0, 0.235], [0.14, 0.0, 0.245], [-0.14, 0.006, 0.231]])).all()
    assert not gap.contains(np.array([[0.0, 0.01, 0.235], [0.0, 0.0, 0.26], [0.0, 0.0, 0.2]])).any()
    hanging = s.regions["hanging"]
    assert hanging.contains(np.array([[0.0, 0.0, 0.15], [0.12, 0.05, 0.02]])).all()
    assert hanging.lo_m[2] == pytest.approx(p.base_thickness_m) and hanging.hi_m[2] == pytest.approx(0.23)
    assert not hanging.contains(np.array([[0.0, 0.0, 0.235], [0.0, 0.0, 0.005]])).any()


def test_stemware_free_space(shapes):
    """Nothing but the rails bounds the gap, and nothing at all is in the hanging space."""
    s = shapes["stemware-holder"]
    for name in ("gap", "hanging"):
        r = s.regions[name]
        probe = box_between(np.add(r.lo_m, 1e-4), np.subtract(r.hi_m, 1e-4), name)
        assert overlap_m3(s, [probe]) < ZERO_M3
    # open ends: the stem slides in along x from beyond either end
    stem = rod([-0.2, 0.0, 0.235], [0.2, 0.0, 0.235], STEM_RADIUS_M, 16)
    assert overlap_m3(s, [stem]) < ZERO_M3


def _hanging_glass(p: stem_mod.StemwareHolderParams, x: float, drop: float = -0.0005) -> list[ConvexPart]:
    """An upside-down martini glass hanging by its foot on the rails (foot ``-drop`` above them)."""
    top = p.rail_top_z_m - drop
    foot = cylinder(FOOT_RADIUS_M, FOOT_THICKNESS_M, 32, make_pose(t=[x, 0.0, top]), "foot")
    stem_bottom = top - STEM_LENGTH_M
    stem = cylinder(STEM_RADIUS_M, STEM_LENGTH_M + 0.001, 16, make_pose(t=[x, 0.0, stem_bottom]), "stem")
    bowl_h = GLASS_HEIGHT_M - STEM_LENGTH_M - FOOT_THICKNESS_M
    bowl = frustum(GLASS_RIM_M, STEM_RADIUS_M, bowl_h, 32, make_pose(t=[x, 0.0, stem_bottom - bowl_h]), "bowl")
    return [foot, stem, bowl]


def test_martini_hangs_from_the_rails(shapes):
    s, p = shapes["stemware-holder"], FAMILIES["stemware-holder"].default_params()
    for x in (-0.12, 0.0, 0.12):
        glass = _hanging_glass(p, x)
        assert overlap_m3(s, glass) < ZERO_M3
        assert s.regions["hanging"].contains(glass[2].vertices.mean(axis=0))[0]
        assert s.regions["gap"].contains([x, 0.0, p.rail_top_z_m - 0.005])[0]
        assert glass[2].bounds[0, 2] > p.base_thickness_m + 0.05  # it hangs clear of the base
        sunk = _hanging_glass(p, x, drop=0.001)[:1]
        for rail in ("rail-", "rail+"):
            assert overlap_m3(part_named(s, rail), sunk) > 0.0  # the foot rests on both rails
