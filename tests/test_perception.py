"""placebot.perception: stereo, the cloud, the table, segments and model completion, on scenes
rendered by the simulated Bumblebee2 (real TinyRenderer, OpenCV and Open3D)."""

import numpy as np
import pytest

from placebot.devices.camera import StereoFrame, StereoIntrinsics
from placebot.geometry.primitives import box_between
from placebot.geometry.transforms import make_pose, rot_z
from placebot.perception.config import PerceptionConfig, camera_config, perception_config
from placebot.perception.errors import CalibrationError, NoPointsError, PerceptionConfigError
from placebot.perception.icp import icp_upright
from placebot.perception.models import default_model
from placebot.perception.scene import complete_segment, region_segment, see
from placebot.perception.segments import voxel_indices
from placebot.perception.stereo import read_calibration, rectify
from placebot.perception.table import fit_table
from placebot.shapes.base import Shape
from placebot.shapes.registry import get_shape
from sim_backend.camera_scene import still_scene

CAM = camera_config({})
SMALL_CAM = camera_config({"width_px": 324, "height_px": 244})  # enough to see a 10 cm box or none
FAST = PerceptionConfig(fit_parameters=False)
RACK_AT = make_pose(None, [0.5, 0.0, 0.0])  # the configured pose


def test_perception_config_names_the_key():
    with pytest.raises(PerceptionConfigError, match=r"^PerceptionConfig\.block_size must be odd, got 4$"):
        perception_config({"block_size": 4})
    with pytest.raises(
        PerceptionConfigError, match=r"^PerceptionConfig\.num_disparities must be an integer in \[16, 512\]"
    ):
        perception_config({"num_disparities": 100})


def test_voxel_down_sampling_is_deterministic():
    p = np.random.default_rng(1).random((5000, 3)) * 0.1
    i = voxel_indices(p, 0.01)
    assert np.array_equal(i, voxel_indices(p, 0.01)) and len(i) == len(np.unique(np.floor(p / 0.01), axis=0))


def test_the_table_plane_is_found_among_clutter():
    rng = np.random.default_rng(2)
    table = np.c_[rng.uniform(0, 1, (3000, 2)), rng.normal(0.002, 0.001, 3000)]
    slab = np.c_[rng.uniform(0.2, 0.6, (3000, 2)), np.full(3000, 0.03)]  # a 3 cm slab is not the table
    plane = fit_table(np.vstack([table, slab]), FAST)
    assert plane.normal[2] > 0.999 and abs(plane.d + 0.002) < 0.001 and plane.inliers > 2800
    with pytest.raises(NoPointsError, match=r"the table is not seen: 0 points near z = 0 \(need 50\)"):
        fit_table(slab, FAST)


def test_upright_icp_recovers_a_pose():
    m = default_model("stemware-holder", 3000, 0)
    T_true = make_pose(rot_z(np.radians(7.0)), [0.52, 0.03, 0.0])
    obs = m.points[::3] @ T_true[:3, :3].T + T_true[:3, 3]
    r = icp_upright(obs, m.tree, m.normals, make_pose(None, [0.5, 0.0, 0.0]), 0.05, 40)
    assert np.allclose(r.T_base_model, T_true, atol=1e-4) and r.fitness == 1.0


def test_a_raw_frame_needs_a_calibration(tmp_path):
    img = np.zeros((8, 8), np.uint8)
    raw = StereoFrame(0.0, img, img, rectified=False, intrinsics=StereoIntrinsics(100, 100, 4, 4, 0.12))
    with pytest.raises(CalibrationError, match=r"raw \(unrectified\) images and no stereo calibration"):
        rectify(raw, None)
    with pytest.raises(CalibrationError, match="does not exist"):
        read_calibration(tmp_path / "stereo.yaml")
    (tmp_path / "bad.yaml").write_text(
        "%YAML:1.0\n---\nK1: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: d\n  data: [1.0]\n"
    )
    with pytest.raises(CalibrationError, match="lacks D1, K2, D2, R, T"):
        read_calibration(tmp_path / "bad.yaml")


def perceive_rack_region(items, cam=CAM):
    scene = still_scene(items)
    try:
        cap = scene.render(cam)
    finally:
        scene.close()
    s = see(cap.frame, cam.pose(), FAST)
    seg = region_segment(s, RACK_AT, default_model("rack-1", FAST.model_points, FAST.seed), FAST.search_margin_m, FAST)
    return s, seg


@pytest.mark.slow
def test_a_rack_moved_5_cm_is_found_within_1_cm():
    T_true = make_pose(rot_z(np.radians(4.0)), [0.55, 0.0, 0.0])
    s, seg = perceive_rack_region([("rack", get_shape("rack-1", "area"), T_true)])
    comp = complete_segment(s, seg, ("rack-1",), CAM.pose()[:3, 3], FAST)
    assert comp.known, comp.reason
    T = comp.best.T_base_model
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.01
    assert abs(np.degrees(np.arctan2(T[1, 0], T[0, 0])) - 4.0) < 3.0
    assert comp.best.fitness >= FAST.min_fitness and comp.best.rmse_m <= FAST.max_rmse_m


@pytest.mark.slow
def test_an_empty_table_gives_no_area():
    s, seg = perceive_rack_region([], SMALL_CAM)
    assert seg is None and s.table.normal[2] > 0.999 and abs(s.table.d) < 0.005


@pytest.mark.slow
def test_an_object_not_in_the_database_is_unknown():
    box = Shape("box", "area", (box_between((-0.05, -0.05, 0.0), (0.05, 0.05, 0.15), "box"),), {}, "")
    s, seg = perceive_rack_region([("box", box, make_pose(None, [0.5, 0.02, 0.0]))], SMALL_CAM)
    comp = complete_segment(s, seg, ("rack-1",), CAM.pose()[:3, 3], FAST)
    assert not comp.known and comp.best is None
    assert comp.reason.startswith("the best model, rack-1, explains ")
    assert comp.to_json()["model"] == "unknown" and comp.to_json()["closest"] == "rack-1"


def test_the_shipped_file_has_the_camera_and_perception_defaults():
    from pathlib import Path

    from placebot.service.config import load_config

    shipped = load_config(Path(__file__).resolve().parents[1] / "config" / "placebot.toml")
    assert shipped.camera == camera_config({}) and shipped.perception == PerceptionConfig()
