"""libdc1394 (Debian ``libdc1394-25``) through ctypes: enough of its API to stream a Bumblebee2
in Format7 mode 3. There is no maintained Python binding, and OpenCV's wheels have no DC1394
capture backend. The library is loaded when a camera is opened, never on import.

Only the leading fields of libdc1394 2.x's ``dc1394camera_t`` and ``dc1394video_frame_t``
are declared (the ones read here: GUID, vendor, model; the image pointer and its size).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import time

import numpy as np

from drivers.bumblebee2 import registers
from drivers.bumblebee2.source import CameraNotFoundError, CaptureError, FrameSource, RawFrame, SourceInfo

log = logging.getLogger(__name__)

LIBRARY_NAMES = ("libdc1394.so.25", "libdc1394.so.22", "libdc1394.so")
SUCCESS = 0
ISO_SPEED_400 = 2
VIDEO_MODE_FORMAT7_3 = 91  # DC1394_VIDEO_MODE_FORMAT7_0 is 88
COLOR_CODING = {"MONO16": 357, "RAW16": 362}
USE_MAX_AVAIL = -2
CAPTURE_FLAGS_DEFAULT = 0x04
CAPTURE_POLICY_POLL = 673
ON, OFF = 1, 0


class _CameraId(ctypes.Structure):
    _fields_ = [("unit", ctypes.c_uint16), ("guid", ctypes.c_uint64)]


class _CameraList(ctypes.Structure):
    _fields_ = [("num", ctypes.c_uint32), ("ids", ctypes.POINTER(_CameraId))]


class _Camera(ctypes.Structure):
    _fields_ = [
        ("guid", ctypes.c_uint64),
        ("unit", ctypes.c_int),
        ("unit_spec_ID", ctypes.c_uint32),
        ("unit_sw_version", ctypes.c_uint32),
        ("unit_sub_sw_version", ctypes.c_uint32),
        ("command_registers_base", ctypes.c_uint32),
        ("unit_directory", ctypes.c_uint32),
        ("unit_dependent_directory", ctypes.c_uint32),
        ("advanced_features_csr", ctypes.c_uint64),
        ("PIO_control_csr", ctypes.c_uint64),
        ("SIO_control_csr", ctypes.c_uint64),
        ("strobe_control_csr", ctypes.c_uint64),
        ("format7_csr", ctypes.c_uint64 * 8),
        ("iidc_version", ctypes.c_int),
        ("vendor", ctypes.c_char_p),
        ("model", ctypes.c_char_p),
    ]


class _Frame(ctypes.Structure):
    _fields_ = [
        ("image", ctypes.POINTER(ctypes.c_ubyte)),
        ("size", ctypes.c_uint32 * 2),
        ("position", ctypes.c_uint32 * 2),
        ("color_coding", ctypes.c_int),
        ("color_filter", ctypes.c_int),
        ("yuv_byte_order", ctypes.c_uint32),
        ("data_depth", ctypes.c_uint32),
        ("stride", ctypes.c_uint32),
        ("video_mode", ctypes.c_int),
        ("total_bytes", ctypes.c_uint64),
        ("image_bytes", ctypes.c_uint32),
        ("padding_bytes", ctypes.c_uint32),
        ("packet_size", ctypes.c_uint32),
        ("packets_per_frame", ctypes.c_uint32),
        ("timestamp", ctypes.c_uint64),
    ]


def load_library() -> ctypes.CDLL:
    """libdc1394, or :class:`CameraNotFoundError` naming the package to install."""
    names = list(LIBRARY_NAMES)
    found = ctypes.util.find_library("dc1394")
    if found:
        names.insert(0, found)
    for name in names:
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        _declare(lib)
        return lib
    raise CameraNotFoundError(
        "no IEEE-1394 camera found: libdc1394 is not installed (Debian: apt-get install libdc1394-25; "
        f"tried {', '.join(names)})"
    )


def _declare(lib: ctypes.CDLL) -> None:
    p = ctypes.c_void_p
    lib.dc1394_new.restype = p
    lib.dc1394_free.argtypes = [p]
    lib.dc1394_camera_enumerate.argtypes = [p, ctypes.POINTER(ctypes.POINTER(_CameraList))]
    lib.dc1394_camera_free_list.argtypes = [ctypes.POINTER(_CameraList)]
    lib.dc1394_camera_new.restype = ctypes.POINTER(_Camera)
    lib.dc1394_camera_new.argtypes = [p, ctypes.c_uint64]
    lib.dc1394_camera_free.argtypes = [ctypes.POINTER(_Camera)]
    cam = ctypes.POINTER(_Camera)
    # the header's dc1394_get/set_control_register are inline wrappers of these
    regs = ctypes.POINTER(ctypes.c_uint32)
    lib.dc1394_get_control_registers.argtypes = [cam, ctypes.c_uint64, regs, ctypes.c_uint32]
    lib.dc1394_set_control_registers.argtypes = [cam, ctypes.c_uint64, regs, ctypes.c_uint32]
    lib.dc1394_video_set_iso_speed.argtypes = [cam, ctypes.c_int]
    lib.dc1394_video_set_mode.argtypes = [cam, ctypes.c_int]
    i32 = ctypes.c_int32
    lib.dc1394_format7_set_roi.argtypes = [cam, ctypes.c_int, ctypes.c_int, i32, i32, i32, i32, i32]
    lib.dc1394_capture_setup.argtypes = [cam, ctypes.c_uint32, ctypes.c_uint32]
    lib.dc1394_video_set_transmission.argtypes = [cam, ctypes.c_int]
    lib.dc1394_capture_dequeue.argtypes = [cam, ctypes.c_int, ctypes.POINTER(ctypes.POINTER(_Frame))]
    lib.dc1394_capture_enqueue.argtypes = [cam, ctypes.POINTER(_Frame)]
    lib.dc1394_capture_stop.argtypes = [cam]


class Dc1394Source(FrameSource):
    """The first camera libdc1394 finds (or the one with ``guid``, hex), in Format7 mode 3 with
    the coding its SENSOR_BOARD_INFO calls for and the interleave order ``first``."""

    def __init__(self, guid: str | None = None, first: str = "right", dma_buffers: int = 4) -> None:
        self.guid, self.first, self.dma_buffers = guid, first, dma_buffers
        self._lib: ctypes.CDLL | None = None
        self._ctx: int | None = None
        self._cam = None
        self._streaming = False

    def _check(self, err: int, call: str) -> None:
        if err != SUCCESS:
            raise CaptureError(f"libdc1394 {call} failed with error {err}")

    def _register(self, offset: int) -> int:
        assert self._lib is not None
        v = ctypes.c_uint32()
        self._check(self._lib.dc1394_get_control_registers(self._cam, offset, ctypes.byref(v), 1), f"read 0x{offset:x}")
        return v.value

    def _set_register(self, offset: int, value: int) -> None:
        assert self._lib is not None
        v = ctypes.c_uint32(value)
        self._check(
            self._lib.dc1394_set_control_registers(self._cam, offset, ctypes.byref(v), 1), f"write 0x{offset:x}"
        )

    def open(self) -> SourceInfo:
        lib = self._lib = load_library()
        self._ctx = lib.dc1394_new()
        if not self._ctx:
            raise CameraNotFoundError("no IEEE-1394 camera found: libdc1394 cannot open the 1394 bus (no /dev/fw*?)")
        lst = ctypes.POINTER(_CameraList)()
        if lib.dc1394_camera_enumerate(self._ctx, ctypes.byref(lst)) != SUCCESS or not lst or lst.contents.num == 0:
            self.close()
            raise CameraNotFoundError("no IEEE-1394 camera found on the bus")
        guids = [lst.contents.ids[i].guid for i in range(lst.contents.num)]
        lib.dc1394_camera_free_list(lst)
        want = int(self.guid, 16) if self.guid else guids[0]
        if want not in guids:
            self.close()
            raise CameraNotFoundError(
                f"no IEEE-1394 camera found with GUID {self.guid}; on the bus: {', '.join(f'{g:016x}' for g in guids)}"
            )
        self._cam = lib.dc1394_camera_new(self._ctx, want)
        if not self._cam:
            self.close()
            raise CameraNotFoundError(f"no IEEE-1394 camera found: libdc1394 cannot open GUID {want:016x}")
        c = self._cam.contents
        sensor = registers.decode_sensor_info(self._register(registers.SENSOR_BOARD_INFO))
        tile = registers.decode_bayer_tile(self._register(registers.BAYER_TILE_MAPPING)) if sensor.color else None
        self._set_register(registers.IMAGE_DATA_FORMAT, registers.image_data_format(self.first))
        self._check(lib.dc1394_video_set_iso_speed(self._cam, ISO_SPEED_400), "video_set_iso_speed")
        self._check(lib.dc1394_video_set_mode(self._cam, VIDEO_MODE_FORMAT7_3), "video_set_mode FORMAT7_3")
        self._check(
            lib.dc1394_format7_set_roi(
                self._cam,
                VIDEO_MODE_FORMAT7_3,
                COLOR_CODING[sensor.coding],
                USE_MAX_AVAIL,
                0,
                0,
                sensor.width,
                sensor.height,
            ),
            "format7_set_roi",
        )
        self._check(lib.dc1394_capture_setup(self._cam, self.dma_buffers, CAPTURE_FLAGS_DEFAULT), "capture_setup")
        self._check(lib.dc1394_video_set_transmission(self._cam, ON), "video_set_transmission on")
        self._streaming = True
        model = (c.model or b"?").decode(errors="replace")
        self.info = SourceInfo(
            f"{c.guid:016x}", model, str(c.guid & 0xFFFFFFFF), sensor.width, sensor.height, tile, self.first
        )
        log.info(
            "IEEE-1394 camera GUID %s, model %s %s, serial %s: %dx%d %s, Bayer tile %s, %s camera first",
            self.info.guid,
            (c.vendor or b"?").decode(errors="replace"),
            model,
            self.info.serial,
            sensor.width,
            sensor.height,
            sensor.coding,
            tile or "none (mono)",
            self.first,
        )
        return self.info

    def grab(self, timeout_s: float) -> RawFrame:
        assert self._lib is not None, "the camera is not open"
        frame = ctypes.POINTER(_Frame)()
        deadline = time.monotonic() + timeout_s
        while True:
            self._check(
                self._lib.dc1394_capture_dequeue(self._cam, CAPTURE_POLICY_POLL, ctypes.byref(frame)), "capture_dequeue"
            )
            if frame:
                break
            if time.monotonic() > deadline:
                raise CaptureError(f"no frame from the camera within {timeout_s} s")
            time.sleep(0.002)
        stamp = time.time()
        n = frame.contents.image_bytes
        data = np.ctypeslib.as_array(frame.contents.image, shape=(n,)).copy()
        self._lib.dc1394_capture_enqueue(self._cam, frame)
        return RawFrame(stamp, data.reshape(self.info.height, 2 * self.info.width))

    def close(self) -> None:
        lib = self._lib
        if lib is None:
            return
        had_camera = bool(self._cam)
        if self._cam:
            if self._streaming:
                lib.dc1394_video_set_transmission(self._cam, OFF)
                lib.dc1394_capture_stop(self._cam)
                self._streaming = False
            lib.dc1394_camera_free(self._cam)
            self._cam = None
        if self._ctx:
            lib.dc1394_free(self._ctx)
            self._ctx = None
        if had_camera:
            log.info("IEEE-1394 camera stopped and freed")
