#!/usr/bin/env bash
# Installs the Debian packages reldyn builds and tests with. Only missing packages are
# installed; works as root or through sudo. Usage: scripts/install-deps.sh
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev liburdfdom-headers-dev
  libmujoco-dev libqhull-dev libgl-dev
  libegl-dev libegl-mesa0 libgl1-mesa-dri ffmpeg
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-matplotlib python3-pytest python3-pykdl python3-yaml
  libopencv-dev
  python3-distributed
  doxygen
  qemu-user
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi
echo "install-deps: installing ${missing[*]}"
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
