"""Rewrite the JSON Schema blocks of docs/protocol.md from the code (the message models'
generated schemas): ``.venv/bin/python scripts/protocol_schemas.py [NAME ...]`` (default: every
block). tests/test_protocol.py checks that the document and the code agree."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from placebot.devices.arm_protocol import ARM_SCHEMAS
from placebot.service.schemas import SERVICE_SCHEMAS

DOC = Path(__file__).resolve().parents[1] / "docs" / "protocol.md"


def main(names: list[str]) -> int:
    code = {f"daemon_{k}": v for k, v in SERVICE_SCHEMAS.items()} | {f"arm_{k}": v for k, v in ARM_SCHEMAS.items()}
    text = DOC.read_text(encoding="utf-8")
    for name in names or list(code):
        if name not in code:
            print(f"unknown schema {name!r}; valid: {', '.join(code)}", file=sys.stderr)
            return 2
        block = re.compile(r"(<!-- schema: " + name + r" -->\s*```json\n)(.*?)(```)", re.DOTALL)
        body = json.dumps(code[name], indent=2, ensure_ascii=False) + "\n"
        text, n = block.subn(lambda m, body=body: m.group(1) + body + m.group(3), text)
        if n != 1:
            print(f"docs/protocol.md has {n} blocks '<!-- schema: {name} -->'; expected 1", file=sys.stderr)
            return 2
    DOC.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
