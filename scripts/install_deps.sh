#!/usr/bin/env bash
# Installs the Debian 12 packages codex needs to build, test and run its examples. Installs only what
# is missing, so it is cheap to call before every build. Runs apt as root, or through sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang libclang-rt-dev
  libeigen3-dev libfcl-dev libccd-dev libnlopt-dev libnlopt-cxx-dev libqhull-dev libassimp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev nlohmann-json3-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  libcurl4-openssl-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev libpng-dev
  python3-dev pybind11-dev python3-numpy python3-pytest
  libopenmpi-dev openmpi-bin
  libompl-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "codex: these Debian packages are missing and neither root nor sudo is available: ${missing[*]}" >&2
  exit 1
fi
echo "codex: installing Debian packages: ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
