#!/usr/bin/env bash
# Installs the Debian 12 packages rbcflow needs, skipping those already present.
# Run as root (or with sudo). Nothing is downloaded except Debian packages.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev libhdf5-dev hdf5-tools libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libvtk9-dev libegl-dev libegl-mesa0 libgl1-mesa-dri xvfb xauth ffmpeg
  libglfw3-dev libimgui-dev libstb-dev xdotool
  libopenmpi-dev openmpi-bin chromium python3-h5py python3-numpy
  clang libclang-rt-14-dev libomp-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "deps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "deps.sh: all packages present"
fi
