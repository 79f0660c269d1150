#!/usr/bin/env bash
# Installs every Debian 12 package that symx needs to build, test and run its main job.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libmujoco-dev libqhull-dev          # MuJoCo 2.2; its CMake config names libqhull_r headers
  libtorch-dev libopenblas0-pthread   # LibTorch 1.13 (CPU); OpenBLAS, else matmuls use reference BLAS
  libeigen3-dev libyaml-cpp-dev
  libboost-dev libboost-filesystem-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  libcli11-dev libspdlog-dev libfmt-dev
  libosmesa6-dev ffmpeg               # symx render: MuJoCo offscreen into OSMesa (dlopened), video encoding
  libegl1 libegl-mesa0 libgl1-mesa-dri  # symx render --gl egl: EGL (glvnd, dlopened), Mesa's EGL and its llvmpipe driver
  python3-torch python3-numpy python3-matplotlib
  pybind11-dev python3-pybind11 python3-pytest   # the symx Python module (python/) and its tests
  clang libclang-rt-14-dev            # the fuzz targets (libFuzzer) of scripts/fuzz.sh
  libopenmpi-dev openmpi-bin          # mpirun -n N symx run|train (docs/scale-out.md; optional at build time)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: must run as root to install packages (try: sudo $0)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
