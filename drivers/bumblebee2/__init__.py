"""The Point Grey Bumblebee2 stereo camera: IEEE-1394 capture through libdc1394 (ctypes,
:mod:`drivers.bumblebee2.dc1394`), the camera's registers (:mod:`drivers.bumblebee2.registers`),
de-interleaving and debayering (:mod:`drivers.bumblebee2.images`), a replay backend for CI
(:mod:`drivers.bumblebee2.replay`) and the Zenoh camera node (:mod:`drivers.bumblebee2.node`).
Importing this package never loads libdc1394; only opening a camera does."""
