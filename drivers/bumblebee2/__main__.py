"""``python -m drivers.bumblebee2 --config /etc/placebot/placebot.toml``: the camera node.

Exit codes: 0 after SIGTERM/SIGINT, 1 when the camera fails while streaming, 2 for a bad
configuration, 3 when no IEEE-1394 camera is found (libdc1394 missing, no camera on the bus)."""

from __future__ import annotations

import argparse
import logging
import sys

from drivers.bumblebee2.config import load_bumblebee2_config
from drivers.bumblebee2.source import CameraNotFoundError
from drivers.node_settings import NodeConfigError

EXIT_NO_CAMERA = 3


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drivers.bumblebee2", description="the Bumblebee2 camera node (Zenoh)")
    ap.add_argument("--config", default=None, help="the daemon's TOML file ([bumblebee2], [zenoh])")
    ap.add_argument("--log-level", default="INFO", choices=["DEBUG", "INFO", "WARNING", "ERROR"])
    args = ap.parse_args(argv)
    logging.basicConfig(level=args.log_level, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    try:
        config, zenoh_settings = load_bumblebee2_config(args.config)
    except NodeConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from drivers.bumblebee2.node import Bumblebee2Node
    from drivers.bumblebee2.source import FrameSource

    source: FrameSource
    if config.source == "replay":
        from drivers.bumblebee2.replay import ReplaySource

        assert config.replay_path is not None  # load_bumblebee2_config checks it
        source = ReplaySource(config.replay_path, config.stream_rate_hz)
    else:
        from drivers.bumblebee2.dc1394 import Dc1394Source

        source = Dc1394Source(config.guid, config.first, config.dma_buffers)
    try:
        node = Bumblebee2Node(config, zenoh_settings, source).start()
    except CameraNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_NO_CAMERA
    return node.run()


if __name__ == "__main__":
    raise SystemExit(main())
