"""Choosing the grasp per placement (placebot/motion/planning/grasp_choice.py) with the real
planner: placements the object's own grasp cannot carry out, the order grasps are tried in,
and the reasons given when none works."""

import numpy as np
import pytest

from placebot.geometry.transforms import make_pose, rot_x, rot_z
from placebot.motion.collision.scene import CollisionScene
from placebot.motion.errors import PlaceConfigError, PlanningError
from placebot.motion.planning.config import PlaceConfig
from placebot.motion.planning.grasp_choice import grasp_order, plan_with_any_grasp
from placebot.motion.planning.place import PlacePlanner
from placebot.motion.robot_model import VIPER_S850_READY_Q, RobotModel
from placebot.shapes.registry import get_shape

T_BASE_FLAT = make_pose(t=[0.6, 0.0, 0.03])


@pytest.fixture(scope="module")
def planner():
    return PlacePlanner(RobotModel())


def _check_plan(planner, plan, area, obj, T_area_object):
    """The chosen grasp's plan is collision-free at its samples and ends with the object at the placement."""
    g = obj.grasp_named(plan.grasp_name)
    T_goal = T_BASE_FLAT @ T_area_object @ g.T_object_tcp
    assert np.allclose(plan.T_base_tcp_goal, T_goal, atol=1e-9) and plan.grasp_width_m == g.width_m
    scene = CollisionScene(planner.robot, area, obj)
    scene.set_area_pose(T_BASE_FLAT)
    scene.set_grasp(g.T_object_tcp, g.width_m)
    scene.set_placed_pose(T_BASE_FLAT @ T_area_object)
    for q in plan.segment("approach").samples.q[::25]:
        assert scene.check(q, "carry") == []


def test_a_plate_lying_flat_needs_a_tilted_rim_grasp(planner):
    plate, flat = get_shape("plate", "object"), get_shape("flat", "area")
    T = make_pose(t=[0.0, 0.0, 0.0005])  # face up, 0.5 mm above the board
    with pytest.raises(PlanningError, match=r"^descent: unreachable: the placement puts the tool out of reach"):
        planner.plan(VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, T)  # its own grasp: the rim from the side
    plan = plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, T)
    assert plan.grasp_name.startswith("rim-az") and "-t+" in plan.grasp_name  # tilted over the rim, from above
    assert plan.T_base_tcp_goal[2, 2] < -0.5  # the tool points down
    _check_plan(planner, plan, flat, plate, T)
    assert plan.to_json()["grasp"] == plan.grasp_name


def test_an_upside_down_bowl_is_held_by_its_foot(planner):
    bowl, flat = get_shape("bowl", "object"), get_shape("flat", "area")
    T = make_pose(rot_x(np.pi) @ rot_z(0.3), [0.0, 0.0, bowl.bounds[1, 2] + 0.0005])
    plan = plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_BASE_FLAT, flat, bowl, T)
    assert plan.grasp_name.startswith("foot-az")
    _check_plan(planner, plan, flat, bowl, T)


def test_grasp_order_tool_down_first_and_every_tilt_early():
    plate = get_shape("plate", "object")
    order = grasp_order(np.eye(4), plate.grasps)  # face up: the steepest grasps point most nearly down
    names = [plate.grasps[i].name for i in order]
    assert sorted(order) == list(range(len(plate.grasps)))
    z = [float(np.asarray(plate.grasps[i].T_object_tcp)[2, 2]) for i in order]
    first_turn = z[: len(set(np.round(z, 2)))]
    assert first_turn == sorted(first_turn)  # one of each tilt, most nearly down first ...
    assert len({n.split("-t")[-1] if "-t" in n else "0" for n in names[: len(first_turn)]}) == len(first_turn)
    assert names[0].endswith("-t+75")  # ... then the next azimuth of each


def test_when_no_grasp_works_the_reasons_are_counted(planner):
    plate, flat = get_shape("plate", "object"), get_shape("flat", "area")
    far = make_pose(t=[1.2, 0.0, 0.0])  # 1.8 m from the base: nothing reaches it
    with pytest.raises(
        PlanningError,
        match=r"^descent: unreachable: none of the 56 grasp\(s\) of 'plate' puts the tool "
        r"within reach of the placement$",
    ):
        plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, far)
    # standing on its rim 1 cm into the board: every grasp within reach fails on the descent
    sunk = make_pose(rot_x(np.pi / 2), [0.0, 0.0, plate.bounds[1, 0] - 0.01])
    assert np.isclose((sunk[:3, :3] @ plate.surface.vertices.T + sunk[:3, 3:]).T[:, 2].min(), -0.01, atol=1e-3)
    one = PlacePlanner(planner.robot, PlaceConfig(max_grasps=3))
    with pytest.raises(PlanningError) as e:
        plan_with_any_grasp(one, VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, sunk)
    msg = str(e.value)
    assert msg.startswith("grasp rim") and "(and 2 other grasp(s) failed: " in msg
    assert "within reach not tried (max_grasps 3)" in msg
    with pytest.raises(PlaceConfigError, match=r"^object 'plate' has no grasps to choose from$"):
        plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, far, ())
    with pytest.raises(PlaceConfigError, match=r"^grasps must be Grasp objects"):
        plan_with_any_grasp(planner, VIPER_S850_READY_Q, T_BASE_FLAT, flat, plate, far, ("rim",))
    with pytest.raises(PlaceConfigError, match=r"^PlaceConfig.max_grasps must be an integer >= 1, got 0$"):
        PlaceConfig(max_grasps=0)
