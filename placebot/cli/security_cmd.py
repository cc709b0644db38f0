"""``placebot security init --out DIR``: the cell's CA and a certificate per node."""

from __future__ import annotations

import argparse
from pathlib import Path

from placebot.cli.base import Command

DEFAULT_NODES = ("daemon", "arm", "camera", "operator")


class SecurityCommand(Command):
    name = "security"
    help = "the cell's security: `init` makes a CA and a certificate per node for mutual TLS"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="action", required=True)
        init = sub.add_parser("init", help="create DIR/ca.pem and DIR/NODE.pem, DIR/NODE.key for each node")
        init.add_argument("--out", required=True, help="the folder to write (security.certs_dir)")
        init.add_argument(
            "--node",
            action="append",
            default=None,
            metavar="NAME",
            help=f"a node's identity (repeatable; default: {', '.join(DEFAULT_NODES)}); 'daemon' is always made",
        )
        init.add_argument(
            "--host",
            action="append",
            default=[],
            metavar="NAME_OR_IP",
            help="another host name or address the certificates are valid for (repeatable)",
        )

    def run(self, args: argparse.Namespace) -> int:
        from placebot.security.certs import init_cell

        out = Path(args.out)
        written = init_cell(out, args.node or DEFAULT_NODES, args.host)
        for p in written:
            print(p)
        print(f"set [security] certs_dir = {str(out.resolve())!r} and use tls/ endpoints; keep {out / 'ca.key'} safe")
        return 0
