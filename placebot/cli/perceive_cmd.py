"""``placebot perceive``: capture one frame from the camera node, say what it sees, and write
pictures (the disparity, the segments, the completed models over the image)."""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

from placebot.cli.base import Command
from placebot.errors import PlacebotError

log = logging.getLogger(__name__)


class PerceiveCommand(Command):
    name = "perceive"
    help = "capture a stereo frame from the camera node, segment and complete what it sees, write pictures"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--config", default=None, help="the daemon's TOML file ([zenoh], [camera], [perception], [areas])"
        )
        parser.add_argument(
            "--connect", action="append", default=None, metavar="ENDPOINT", help="connect here (default: zenoh.listen)"
        )
        parser.add_argument("--area", default=None, help="locate this configured area around its configured pose")
        parser.add_argument(
            "--out", default=None, metavar="DIR", help="write disparity.png, segments.png, completed.png here"
        )
        parser.add_argument(
            "--timeout-s", type=float, default=None, help="capture timeout (default camera.capture_timeout_s)"
        )

    def run(self, args: argparse.Namespace) -> int:
        from placebot.devices.zenoh_camera import ZenohCamera
        from placebot.io.atomic import check_writable_dir
        from placebot.io.toml_file import read_toml
        from placebot.perception.config import camera_config, perception_config
        from placebot.perception.errors import PerceptionError
        from placebot.perception.locate import capture, locate_area
        from placebot.perception.pictures import write_pictures
        from placebot.perception.scene import complete_segment, scene_json, see
        from placebot.service.config import load_config
        from placebot.service.zenoh_session import client_settings, open_session
        from placebot.shapes.registry import AREA_NAMES

        daemon = load_config(args.config)
        doc = read_toml(Path(args.config), PerceptionError) if args.config else {}
        cam_cfg, cfg = camera_config(doc.get("camera")), perception_config(doc.get("perception"))
        out = check_writable_dir(args.out) if args.out else None
        session = open_session(client_settings(daemon, args.connect))
        try:
            cam = ZenohCamera(session, prefix=daemon.zenoh.prefix, node=cam_cfg.node)
            frame = capture(cam, args.timeout_s or cam_cfg.capture_timeout_s)
        finally:
            session.close()
        T_bc = cam_cfg.pose()
        if args.area:
            area = daemon.area(args.area)
            located = locate_area(frame, area.shape, area.T_base_area, cam_cfg, cfg)
            scene, fits, report = located.scene, [located.fit], located.to_json()
        else:
            scene = see(frame, T_bc, cfg)
            for seg in scene.segments[:3]:
                complete_segment(scene, seg, AREA_NAMES, T_bc[:3, 3], cfg)
            fits = [c.best for c in scene.completions.values() if c.best is not None]
            report = scene_json(scene)
        print(json.dumps(report, indent=1))
        if out is not None:
            if frame.intrinsics is None:
                raise PlacebotError("the frame carries no intrinsics: no pictures")
            for p in write_pictures(out, scene, fits, T_bc, frame.intrinsics):
                print(f"wrote {p}")
        return 0
