#!/usr/bin/env bash
# Installs the Debian packages skyline needs when they are missing: libusb for open3d
# (`import open3d` fails without libusb-1.0.so.0). Runs apt-get only when root.
set -euo pipefail
if ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then
  exit 0
fi
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null
else
  echo "skyline: libusb-1.0-0 is missing; install it (e.g. sudo apt-get install libusb-1.0-0) for open3d" >&2
fi
