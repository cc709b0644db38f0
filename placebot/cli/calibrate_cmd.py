"""``placebot calibrate``: the calibration tool (calibration/README.md).

- ``board``: the board to print, as a PNG;
- ``stereo --views DIR``: intrinsics, extrinsics and rectification from recorded view pairs
  (``NAME_left.png``, ``NAME_right.png``); writes ``stereo.yaml``, ``left.yaml``, ``right.yaml``,
  ``coverage.png`` and ``report.json`` into ``--out``;
- ``hand-eye``: eye-to-hand with the board in the gripper; drives the arm through generated poses
  over Zenoh (the arm node's trajectory keys, the camera node's capture) and captures the board at
  each, or, with ``--views DIR``, reads recorded views with their ``NAME.json`` (joints or tool
  pose); writes the stereo files with the hand-eye result, ``hand_eye.json`` (residuals per pose)
  and the ``[camera]`` keys (``camera.toml`` in ``--out``, or into ``--write-config FILE``).

Exit codes: 0 calibrated, 2 bad input or degenerate views (the message says what to do).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np

from placebot.calibration.board import BoardSpec
from placebot.calibration.errors import BoardError
from placebot.cli.base import Command

DEFAULT_OUT = "calibration_out"


def _board_args(p: argparse.ArgumentParser) -> None:
    d = BoardSpec()
    p.add_argument("--chessboard", action="store_true", help="a plain chessboard instead of ChArUco (stereo only)")
    p.add_argument("--squares", default=f"{d.squares_x}x{d.squares_y}", help="squares along x and y (default 7x5)")
    p.add_argument("--square-mm", type=float, default=d.square_m * 1e3, help="side of a square [mm] (default 40)")
    p.add_argument("--marker-mm", type=float, default=d.marker_m * 1e3, help="side of a marker [mm] (default 30)")
    p.add_argument("--dictionary", default=d.dictionary, help="ArUco dictionary (default DICT_4X4_50)")


def board_of(args: argparse.Namespace) -> BoardSpec:
    from placebot.calibration.board import board_from_dict

    try:
        sx, sy = (int(v) for v in args.squares.lower().split("x"))
    except ValueError as exc:
        raise BoardError(f"--squares must be like 7x5 (squares along x and y), got {args.squares!r}") from exc
    table = {
        "kind": "chessboard" if args.chessboard else "charuco",
        "squares_x": sx,
        "squares_y": sy,
        "square_m": args.square_mm / 1e3,
        "marker_m": args.marker_mm / 1e3,
        "dictionary": args.dictionary,
    }
    return board_from_dict(table, "the board options")


class CalibrateCommand(Command):
    name = "calibrate"
    help = "calibrate the stereo camera (stereo) and its pose in the robot's base frame (hand-eye)"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="what", required=True, metavar="{board,stereo,hand-eye}")
        b = sub.add_parser("board", help="write the calibration board to print, as a PNG")
        _board_args(b)
        b.add_argument("--out", default="board.png", help="the PNG file (default board.png)")
        b.add_argument("--dpi", type=float, default=300.0, help="print resolution [dots per inch] (default 300)")
        s = sub.add_parser("stereo", help="stereo calibration from recorded view pairs")
        _board_args(s)
        s.add_argument("--views", required=True, help="folder of NAME_left.png / NAME_right.png pairs")
        s.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
        s.add_argument("--min-corners", type=int, default=8, help="a view must show this many corners (default 8)")
        h = sub.add_parser("hand-eye", help="eye-to-hand calibration, the board in the gripper")
        _board_args(h)
        h.add_argument("--config", default=None, help="the daemon's TOML configuration (zenoh, arm, camera, sim area)")
        h.add_argument("--connect", action="append", default=None, help="Zenoh endpoint to connect to (repeatable)")
        h.add_argument("--views", default=None, help="manual mode: recorded views with NAME.json (joints or pose)")
        h.add_argument("--stereo", default=None, help="the stereo calibration (needed for raw, unrectified images)")
        h.add_argument("--rectified", action="store_true", help="manual mode: the images are rectified (use P1)")
        h.add_argument("--poses", type=int, default=20, help="poses to visit (default 20)")
        h.add_argument("--seed", type=int, default=0, help="seed of the generated poses (default 0)")
        h.add_argument("--area", default=None, help="the placing area in the cell, for collisions (default [sim] area)")
        h.add_argument("--record", default=None, help="also record the captured views in this folder")
        h.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
        h.add_argument("--write-config", default=None, help="write the [camera] keys into this TOML file")

    def run(self, args: argparse.Namespace) -> int:
        if not logging.getLogger().isEnabledFor(logging.INFO):
            logging.getLogger("calibration").setLevel(logging.INFO)
        return {"board": self._board, "stereo": self._stereo, "hand-eye": self._hand_eye}[args.what](args)

    def _board(self, args: argparse.Namespace) -> int:
        from placebot.calibration.coverage import encode_png
        from placebot.io.atomic import write_bytes_atomic

        board = board_of(args)
        px_per_m = args.dpi / 0.0254
        img = board.image(px_per_m, margin_px=round(0.01 * px_per_m))
        write_bytes_atomic(args.out, encode_png(np.stack([img] * 3, axis=-1)))
        w, h = board.size_m
        print(
            f"{args.out}: {board.kind} {board.squares_x}x{board.squares_y}, {w * 1e3:g} x {h * 1e3:g} mm at {args.dpi:g} dpi"
        )
        return 0

    def _stereo(self, args: argparse.Namespace) -> int:
        from calibration.outputs import write_stereo_run
        from calibration.recorded import read_pairs
        from placebot.calibration.stereo_views import stereo_from_pairs
        from placebot.calibration.views import ViewFilter

        board = board_of(args)
        run = stereo_from_pairs(read_pairs(args.views), board, ViewFilter(min_corners=args.min_corners), progress=True)
        path = write_stereo_run(args.out, run.calibration, board, run.verdicts, run.coverage)
        cal = run.calibration
        for v in run.verdicts:
            if not v.kept:
                print(f"rejected {v.name}: {v.reason}")
        print(
            f"{run.kept} of {len(run.verdicts)} views kept; RMS {cal.rms_px:.3f} px (left {cal.left.rms_px:.3f}, right "
            f"{cal.right.rms_px:.3f}); baseline {cal.baseline_m * 1e3:.2f} mm; fx {cal.left.K[0, 0]:.2f} px"
        )
        print(f"wrote {path} (and left.yaml, right.yaml, coverage.png, report.json in {Path(path).parent})")
        return 0

    def _hand_eye(self, args: argparse.Namespace) -> int:
        from calibration.outputs import write_hand_eye_run
        from placebot.calibration.files.stereo_yaml import read_stereo_yaml

        board = board_of(args)
        stereo_file = read_stereo_yaml(args.stereo) if args.stereo else None
        if args.views is not None:
            run, cal, made = self._manual(args, board, stereo_file)
        else:
            run, cal, made = self._live(args, board, stereo_file)
        stereo_path, toml_path = write_hand_eye_run(
            args.out, cal, made, board, run.result, run.verdicts, args.write_config
        )
        print(f"{'view':<12}{'translation mm':>16}{'rotation deg':>14}{'reprojection px':>17}")
        for r in run.result.residuals:
            print(f"{r.name:<12}{r.translation_mm:>16.3f}{r.rotation_deg:>14.3f}{r.reprojection_px:>17.3f}")
        for v in run.verdicts:
            if not v.kept:
                print(f"rejected {v.name}: {v.reason}")
        T = run.result.T_base_camera
        print(f"T_base_camera: position {np.round(T[:3, 3], 4).tolist()} m; RMS {run.result.rms_px:.3f} px")
        print(f"wrote {stereo_path}, {toml_path} and hand_eye.json")
        return 0

    @staticmethod
    def _manual(args, board, stereo_file):
        from calibration.hand_eye_run import solve_views
        from calibration.recorded import read_pose_views
        from placebot.calibration.errors import DegenerateInputError
        from placebot.calibration.views import ViewFilter
        from placebot.motion.robot_model import RobotModel

        if stereo_file is None:
            raise DegenerateInputError("manual hand-eye needs the camera's intrinsics: give --stereo FILE")
        cal = stereo_file.calibration
        K, D = (cal.P1[:3, :3], np.zeros(5)) if args.rectified else (cal.left.K, cal.left.D)
        views = read_pose_views(args.views, RobotModel())
        return solve_views(views, board, K, D, ViewFilter()), cal, stereo_file.calibrated_at

    @staticmethod
    def _live(args, board, stereo_file):
        from calibration.hand_eye_run import CellLinks, drive_and_capture, frame_intrinsics, ideal_stereo, solve_views
        from calibration.outputs import utc_now
        from placebot.calibration.held_board import BoardMount
        from placebot.calibration.poses import PoseGoals
        from placebot.calibration.views import ViewFilter
        from placebot.devices.camera_protocol import CameraKeys
        from placebot.devices.zenoh_arm import ZenohArm
        from placebot.errors import PlacebotError
        from placebot.motion.collision.scene import CollisionScene
        from placebot.motion.robot_model import RobotModel
        from placebot.service.zenoh_session import client_settings, open_session
        from placebot.shapes.registry import get_shape
        from sim_backend.config import load_sim_setup

        setup = load_sim_setup(args.config)
        daemon, camera = setup.daemon, setup.camera
        mount = BoardMount(board=board)
        robot = RobotModel()
        area = daemon.area(args.area) if args.area else setup.area
        scene = CollisionScene(robot, get_shape(area.shape, "area"), mount.shape())
        scene.set_area_pose(area.T_base_area)
        scene.set_grasp(mount.T_board_tcp(), mount.thickness_m)
        session = open_session(client_settings(daemon, args.connect))
        try:
            arm = ZenohArm(
                session, daemon.zenoh.prefix, daemon.arm.node, joint_state_timeout_s=5.0, trajectory_margin_s=30.0
            )
            if not arm.wait_alive(10.0):
                raise PlacebotError(
                    f"the arm node {daemon.zenoh.prefix}/{daemon.arm.node} is not alive (start it first)"
                )
            links = CellLinks(
                session,
                arm,
                CameraKeys(prefix=daemon.zenoh.prefix, camera=camera.node),
                max(camera.capture_timeout_s, 60.0),
            )
            goals = PoseGoals(count=args.poses, seed=args.seed)
            stereo = stereo_file.calibration if stereo_file else None
            views, first = drive_and_capture(links, robot, scene, camera.pose(), mount, goals, stereo, args.record)
            K, D = frame_intrinsics(first, stereo)
            run = solve_views(views, board, K, D, ViewFilter())
            arm.close()
        finally:
            session.close()
        if stereo_file is not None:
            return run, stereo_file.calibration, stereo_file.calibrated_at
        size = (first.left.shape[1], first.left.shape[0])
        if first.intrinsics is None:  # frame_intrinsics refused this already
            raise PlacebotError("the camera sent a rectified frame without intrinsics")
        return run, ideal_stereo(first.intrinsics, size), utc_now()
