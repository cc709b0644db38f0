"""``python -m drivers.viper --config /etc/placebot/placebot.toml``: the Viper s850 arm node.

Exit codes: 0 after SIGTERM/SIGINT, 2 for a bad configuration."""

from __future__ import annotations

import argparse
import logging
import sys

from drivers.node_settings import NodeConfigError
from drivers.viper.config import load_viper_config


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drivers.viper", description="the Viper s850 arm node (Zenoh)")
    ap.add_argument("--config", default=None, help="the daemon's TOML file ([viper], [zenoh], [arm] node)")
    ap.add_argument("--log-level", default="INFO", choices=["DEBUG", "INFO", "WARNING", "ERROR"])
    args = ap.parse_args(argv)
    logging.basicConfig(level=args.log_level, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    try:
        config, zenoh_settings = load_viper_config(args.config)
    except NodeConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from drivers.viper.node import ViperNode

    node = ViperNode(config, zenoh_settings).start()
    return node.run()


if __name__ == "__main__":
    raise SystemExit(main())
