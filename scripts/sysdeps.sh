#!/bin/sh
# Installs the system libraries placebot's Python wheels need (Open3D loads libusb-1.0).
# As root it uses apt-get; otherwise it prints the command to run and fails.
set -eu
missing=""
ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || missing="$missing libusb-1.0-0"
# python3-venv is needed to create .venv on Debian's own python3
if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then missing="$missing python3-venv"; fi
# Optional: libdc1394 for the Bumblebee2 camera node (drivers/bumblebee2). Its absence never
# fails the set-up: the camera node then exits with "no IEEE-1394 camera found".
optional=""
ldconfig -p 2>/dev/null | grep -q 'libdc1394.so' || optional="libdc1394-25"
[ -z "$missing" ] && [ -z "$optional" ] && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    apt-get update -q >/dev/null || true
    if [ -n "$missing" ]; then
        echo "installing system packages:$missing"
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing >/dev/null
    fi
    if [ -n "$optional" ]; then
        if apt-cache show "$optional" >/dev/null 2>&1 &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$optional" >/dev/null 2>&1; then
            echo "installed $optional (the Bumblebee2 camera node's libdc1394)"
        else
            echo "note: $optional is not available here; the Bumblebee2 camera node will report no camera" >&2
        fi
    fi
elif [ -n "$missing" ]; then
    echo "placebot needs system packages:$missing" >&2
    echo "run: sudo apt-get install -y$missing" >&2
    exit 1
else
    echo "note: for the Bumblebee2 camera node run: sudo apt-get install -y $optional" >&2
fi
