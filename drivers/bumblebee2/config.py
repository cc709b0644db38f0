"""The Bumblebee2 node's configuration: the ``[bumblebee2]`` table of the daemon's TOML file,
every key with a safe default. The intrinsics are nominal (the 3.8 mm lens at 1024x768,
f = (W/2)/tan(66 deg/2)); the daemon rectifies with the calibration files, not with these."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from drivers.node_settings import NodeConfigError, NodeZenoh, load_tables, node_zenoh

NOMINAL_F_PX = 512.0 / math.tan(math.radians(33.0))


class Bumblebee2Config(BaseModel):
    """``camera``: the node's name under the prefix; ``source``: ``dc1394`` (the camera) or
    ``replay`` (``replay_path``, an ``.npz`` recording); ``guid``: the camera to open (hex;
    default the first found); ``first``: which camera's bytes come first in each 16-bit pixel
    (written to IMAGE_DATA_FORMAT); ``stream_rate_hz``: the ``stereo`` publication's rate;
    ``capture_timeout_s`` [s]; nominal ``fx``, ``fy``, ``cx``, ``cy`` [px] and ``baseline_m``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    camera: str = Field(default="camera", pattern=r"^[A-Za-z0-9_\-]+$")
    source: Literal["dc1394", "replay"] = "dc1394"
    replay_path: str | None = None
    guid: str | None = Field(default=None, pattern=r"^[0-9a-fA-F]{1,16}$")
    first: Literal["right", "left"] = "right"
    stream_rate_hz: float = Field(default=10.0, gt=0, le=48)
    capture_timeout_s: float = Field(default=2.0, gt=0, le=60)
    dma_buffers: int = Field(default=4, ge=2, le=64)
    fx: float = Field(default=NOMINAL_F_PX, gt=0)
    fy: float = Field(default=NOMINAL_F_PX, gt=0)
    cx: float = 511.5
    cy: float = 383.5
    baseline_m: float = Field(default=0.12, gt=0)


def load_bumblebee2_config(path: str | Path | None) -> tuple[Bumblebee2Config, NodeZenoh]:
    doc = load_tables(path)
    try:
        cfg = Bumblebee2Config.model_validate(doc.get("bumblebee2", {}))
    except ValidationError as exc:
        e = exc.errors()[0]
        loc = ".".join(str(x) for x in e["loc"])
        hint = f"; valid keys: {', '.join(Bumblebee2Config.model_fields)}" if e["type"] == "extra_forbidden" else ""
        raise NodeConfigError(f"[bumblebee2] {loc}: {e['msg']}{hint}") from exc
    if cfg.source == "replay" and not cfg.replay_path:
        raise NodeConfigError("[bumblebee2] source = 'replay' needs replay_path, the recording to play")
    return cfg, node_zenoh(doc)
