"""The Bumblebee2's registers that the capture reads and writes (Point Grey's IEEE-1394
register reference, as read by open-source drivers), decoded here as pure functions.

- ``SENSOR_BOARD_INFO`` (0x1F28): the low nibble names the sensor, colour or mono and its
  resolution (0xC colour 1024x768, 0xD mono 1024x768, 0xE colour 1280x960, 0xF mono
  1280x960; 0x8-0xB the 640x480 and 800x600 sensors, by the same even/odd rule, *unverified*).
  Colour sensors stream RAW16, mono ones MONO16.
- ``BAYER_TILE_MAPPING`` (0x1040): four ASCII letters, e.g. 0x47524247 "GRBG"; "YYYY" is mono.
- ``IMAGE_DATA_FORMAT`` (0x1048): bit 31 enables the setting, bit 0 the byte order of 16-bit
  pixels, which is the order of the interleaved cameras: 1 (the camera's default) sends the
  right camera's byte first, 0 the left's.
"""

from __future__ import annotations

from dataclasses import dataclass

SENSOR_BOARD_INFO = 0x1F28
BAYER_TILE_MAPPING = 0x1040
IMAGE_DATA_FORMAT = 0x1048

_SENSORS: dict[int, tuple[bool, int, int]] = {
    0x8: (True, 640, 480),
    0x9: (False, 640, 480),
    0xA: (True, 800, 600),
    0xB: (False, 800, 600),
    0xC: (True, 1024, 768),
    0xD: (False, 1024, 768),
    0xE: (True, 1280, 960),
    0xF: (False, 1280, 960),
}


class RegisterError(ValueError):
    """A register holds a value this driver does not know (the message gives it in hex)."""


@dataclass(frozen=True)
class Sensor:
    """What SENSOR_BOARD_INFO says: colour or mono, and the image size [px] of one camera."""

    color: bool
    width: int
    height: int

    @property
    def coding(self) -> str:
        """The Format7 colour coding of the interleaved pair."""
        return "RAW16" if self.color else "MONO16"


def decode_sensor_info(value: int) -> Sensor:
    nib = value & 0xF
    if nib not in _SENSORS:
        raise RegisterError(
            f"SENSOR_BOARD_INFO 0x{value:08x}: sensor code 0x{nib:x} is not a Bumblebee2 sensor; known: "
            + ", ".join(f"0x{k:x}" for k in _SENSORS)
        )
    return Sensor(*_SENSORS[nib])


def decode_bayer_tile(value: int) -> str | None:
    """The tile's four letters, None for a mono sensor ("YYYY")."""
    text = value.to_bytes(4, "big").decode("ascii", "replace")
    if text == "YYYY":
        return None
    if text not in ("RGGB", "GRBG", "GBRG", "BGGR"):
        raise RegisterError(f"BAYER_TILE_MAPPING 0x{value:08x} ({text!r}) is not a Bayer tile or 'YYYY'")
    return text


def encode_bayer_tile(tile: str | None) -> int:
    return int.from_bytes((tile or "YYYY").encode("ascii"), "big")


def image_data_format(first: str) -> int:
    """The IMAGE_DATA_FORMAT value that sends camera ``first`` ("right" or "left") in the even bytes."""
    if first not in ("right", "left"):
        raise ValueError(f"first must be 'right' or 'left', got {first!r}")
    return 0x80000001 if first == "right" else 0x80000000
