#!/usr/bin/env bash
# Debian packages pushrec needs beyond PyPI: an off-screen OpenGL (EGL, with OSMesa as a
# fallback) for MuJoCo's renderer (render=true), and headless Chromium for the test that loads
# the MLflow UI (tests/test_tracking.py). Does nothing when they are already there.
set -euo pipefail
have() { ldconfig -p 2>/dev/null | grep -q "$1"; }
missing=()
have libEGL.so.1 || missing+=(libegl1)
have libGL.so.1 || missing+=(libgl1)
have libOSMesa.so || missing+=(libosmesa6)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
if [ ${#missing[@]} -eq 0 ]; then
  echo "system dependencies: present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "system dependencies: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
