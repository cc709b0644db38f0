#!/bin/sh
# Installs the system libraries placebot's Python wheels need (Open3D loads libusb-1.0).
# As root it uses apt-get; otherwise it prints the command to run and fails.
set -eu
missing=""
ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || missing="$missing libusb-1.0-0"
# python3-venv is needed to create .venv on Debian's own python3
if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then missing="$missing python3-venv"; fi
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing system packages:$missing"
    apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q $missing >/dev/null
else
    echo "placebot needs system packages:$missing" >&2
    echo "run: sudo apt-get install -y$missing" >&2
    exit 1
fi
