import numpy as np
import pytest

from placebot.geometry.errors import PoseError
from placebot.geometry.transforms import make_pose, rot_x, rot_y
from placebot.physics.config import PhysicsConfig, StabilityConfig
from placebot.physics.errors import PhysicsConfigError, PhysicsError
from placebot.physics.stability import simulate_placements
from placebot.physics.world import PhysicsWorld
from placebot.shapes.registry import get_shape

GAP = 0.0005


def _on_flat(R, verts):
    """A pose with rotation R whose lowest vertex is GAP above the table top (z = 0)."""
    return make_pose(R, [0.0, 0.0, -(verts @ R.T)[:, 2].min() + GAP])


@pytest.fixture(scope="module")
def flat():
    return get_shape("flat", "area")


def test_box_flat_stable_edge_unstable(test_box, flat):
    v = test_box.parts[0].vertices
    poses = np.stack(
        [
            _on_flat(np.eye(3), v),  # upright on its 6x4 face
            _on_flat(rot_y(np.pi / 2), v),  # lying on its side
            _on_flat(rot_y(np.deg2rad(45.0)), v),  # balanced on an edge: it topples
            _on_flat(rot_x(np.deg2rad(20.0)), v),  # tilted on an edge: it falls back flat
        ]
    )
    r = simulate_placements(test_box, flat, poses)
    assert r.stable.tolist() == [True, True, False, False]
    assert r.settled[:2].all()
    assert r.translation_m[0] < 1e-3 and np.degrees(r.rotation_rad[0]) < 0.5
    assert np.degrees(r.rotation_rad[3]) > 15.0
    # the resting box sits on the table: its bottom within the margins of z = 0
    rest_bottom = (v @ r.rest_poses[0][:3, :3].T)[:, 2].min() + r.rest_poses[0][2, 3]
    assert 0.0 <= rest_bottom < 0.001


def test_batched_equals_alone_and_deterministic(test_box, flat):
    v = test_box.parts[0].vertices
    poses = np.stack([_on_flat(rot_y(a), v) for a in np.linspace(0.0, 1.2, 7)])
    together = simulate_placements(test_box, flat, poses, StabilityConfig(batch_size=4))
    again = simulate_placements(test_box, flat, poses, StabilityConfig(batch_size=4))
    for name in ("rest_poses", "translation_m", "rotation_rad", "stable", "settled", "sim_time_s"):
        assert np.array_equal(getattr(together, name), getattr(again, name)), name
    one_by_one = simulate_placements(test_box, flat, poses, StabilityConfig(batch_size=1))
    assert np.array_equal(one_by_one.rest_poses, together.rest_poses)
    for i in range(len(poses)):
        alone = simulate_placements(test_box, flat, poses[i : i + 1])
        assert np.array_equal(alone.rest_poses[0], together.rest_poses[i])
        assert alone.stable[0] == together.stable[i]


def test_free_fall_is_unstable_and_stops_early(test_box, flat):
    r = simulate_placements(test_box, flat, make_pose(t=[0.0, 0.0, 0.3]))
    assert not r.stable[0] and not r.settled[0]
    # aborts once it has fallen 3 x 2 cm: sqrt(2 * 0.06 / g) = 0.11 s
    assert r.sim_time_s[0] < 0.2


def test_a_placement_still_moving_at_the_cap_is_unstable(test_box, flat):
    # dropped 30 cm with tolerances wide enough to pass: it lands at 0.25 s and is still coming
    # to rest at the 0.35 s cap, so it has not settled and is not a placement
    cfg = StabilityConfig(
        max_time_s=0.35,
        min_time_s=0.3,
        perturb_second_after_s=0.05,
        perturb=False,
        translation_tol_m=0.5,
        rotation_tol_deg=60.0,
    )
    pose = make_pose(t=[0.0, 0.0, 0.3])
    r = simulate_placements(test_box, flat, pose, cfg)
    assert not r.settled[0] and not r.stable[0]
    assert r.translation_m[0] < 0.5  # within the tolerance: only the settling rule says no
    judged_where_it_stands = simulate_placements(test_box, flat, pose, cfg.replace(require_settled=False))
    assert judged_where_it_stands.stable[0]
    assert StabilityConfig().max_time_s == 5.0 and StabilityConfig().require_settled
    with pytest.raises(PhysicsConfigError, match="StabilityConfig.require_settled must be true or false, got 1"):
        StabilityConfig(require_settled=1)


def test_bad_placements_are_rejected(test_box, flat):
    bad = make_pose(t=[0.0, np.nan, 0.1])
    with pytest.raises(PoseError, match="placement 0 has non-finite entries"):
        simulate_placements(test_box, flat, bad)
    with pytest.raises(PhysicsError, match=r"placements must have shape \(N,4,4\) or \(4,4\), got \(3, 3\)"):
        simulate_placements(test_box, flat, np.eye(3))
    assert len(simulate_placements(test_box, flat, np.zeros((0, 4, 4)))) == 0


def test_config_validation():
    with pytest.raises(PhysicsConfigError, match="PhysicsConfig.friction must be a finite number >= 0, got -0.1"):
        PhysicsConfig(friction=-0.1)
    with pytest.raises(
        PhysicsConfigError, match=r"^PhysicsConfig.time_step_s must be a finite number in \(0, 0.01\] \[s\], got 0.05$"
    ):
        PhysicsConfig(time_step_s=0.05)
    with pytest.raises(
        PhysicsConfigError, match=r"StabilityConfig.translation_tol_m must be a finite number > 0 \[m\], got nan"
    ):
        StabilityConfig(translation_tol_m=float("nan"))
    with pytest.raises(PhysicsConfigError, match="min_time_s"):
        StabilityConfig(min_time_s=5.0, max_time_s=1.0)
    with pytest.raises(PhysicsConfigError, match="batch_size must be an integer >= 1"):
        StabilityConfig(batch_size=0)


def test_exact_inertia_and_distance(test_box, flat):
    with PhysicsWorld() as w:
        a = w.add_static(flat)
        b = w.add_dynamic(test_box, make_pose(t=[0.0, 0.0, 0.01]))
        assert np.isclose(w.min_distance(b, a, 1.0), 0.01, atol=1e-5)
        w.set_pose(b, make_pose(t=[0.0, 0.0, -0.005]))
        assert np.isclose(w.min_distance(b, a, 1.0), -0.005, atol=1e-4)
        assert np.allclose(w.pose(b), make_pose(t=[0.0, 0.0, -0.005]), atol=1e-12)
    m = test_box.mass_kg
    ex, ey, ez = 0.06, 0.04, 0.10
    assert np.allclose(
        np.diag(test_box.inertia_kg_m2), [m * (ey**2 + ez**2) / 12, m * (ex**2 + ez**2) / 12, m * (ex**2 + ey**2) / 12]
    )


def test_every_convex_part_is_simulated():
    # PyBullet's createCollisionShapeArray keeps only 16 children; the bowl has many more
    import pybullet as pb

    bowl = get_shape("bowl", "object")
    assert len(bowl.parts) > 16
    with PhysicsWorld() as w:
        b = w.add_dynamic(bowl)
        assert len(pb.getCollisionShapeData(b.uid, -1, physicsClientId=w.cid)) == len(bowl.parts)


def test_upside_down_bowl_rests_on_its_rim(flat):
    bowl = get_shape("bowl", "object")
    verts = np.concatenate([p.vertices for p in bowl.parts])
    r = simulate_placements(bowl, flat, _on_flat(rot_x(np.pi), verts))
    assert r.stable[0] and r.translation_m[0] < 0.002
